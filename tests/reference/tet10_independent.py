# Independent reference for the tet10 validation case (../shared/validation/nastran/tet10_modal_frequency_response):
# a from-scratch NumPy 10-node tetrahedron (degree-6 collapsed Gauss rule) with several mass lumpings.
# Prints the % deviation of each from the Nastran frequencies. Needs numpy and scipy (pip install numpy scipy).
import numpy as np, scipy.linalg as sl, itertools
g = {2154:(-.375018,-.071002,12.025),2136:(-.344288,.0727013,12.0375),2487:(-.33584,-.033702,12.0071),
2534:(-.360372,.0720874,11.9835),2191:(-.296663,.0035972,11.9893),2161:(-.313558,.216405,12.05),
2503:(-.332027,.214316,11.95),2486:(-.305111,.110001,12.0196),2485:(-.314345,.108957,11.9696),
2259:(-.322793,.215361,12.),2128:(-.229769,.102652,11.95),2260:(-.220535,.103696,12.),
2488:(-.212087,-.002707,11.9696),2551:(-.127511,-.009012,11.95)}
els=[[2154,2161,2191,2503,2136,2486,2487,2534,2259,2485],[2191,2161,2551,2503,2486,2260,2488,2485,2259,2128]]
E,nu,rho=1.705e7,.31,4.14413e-4
ids=sorted(g); idx={n:i for i,n in enumerate(ids)}; N=len(ids)
lam=E*nu/((1+nu)*(1-2*nu)); mu=E/(2*(1+nu))
D=np.zeros((6,6)); D[:3,:3]=lam; D[range(3),range(3)]+=2*mu; D[range(3,6),range(3,6)]=mu
edges=[(0,1),(1,2),(2,0),(0,3),(1,3),(2,3)]
def shape(L):
    n=np.zeros(10); dL=np.zeros((10,4))
    for a in range(4): n[a]=L[a]*(2*L[a]-1); dL[a,a]=4*L[a]-1
    for e,(i,j) in enumerate(edges): n[4+e]=4*L[i]*L[j]; dL[4+e,i]=4*L[j]; dL[4+e,j]=4*L[i]
    return n,dL
# Keast/degree-5 rule via Grundmann-Moeller? use a simple high-order product: use 'quadpy'-free: collapsed Gauss
def tetrule(order=6):
    x,w=np.polynomial.legendre.leggauss(order); pts=[];ws=[]
    for (a,wa),(b,wb),(c,wc) in itertools.product(zip(x,w),repeat=3):
        u=(a+1)/2; v=(b+1)/2*(1-u); t=(c+1)/2*(1-u-(b+1)/2*(1-u))
        jac=(1-u)*(1-u-v)/8
        pts.append((1-u-v-t,u,v,t)); ws.append(wa*wb*wc*jac)
    return pts,ws
P,W=tetrule()
def elem(X, lump):
    K=np.zeros((30,30)); M=np.zeros((10,10))
    for L,w in zip(P,W):
        n,dL=shape(L)
        # dx/dL: x = sum n_a X_a; with L0=1-L1-L2-L3 -> natural coords L1..L3
        dN=dL[:,1:]-dL[:,[0]]  # 10x3 wrt (L1,L2,L3)
        J=X.T@dN  # 3x3
        detJ=np.linalg.det(J); G=dN@np.linalg.inv(J)  # 10x3 grads
        B=np.zeros((6,30))
        for a in range(10):
            gx,gy,gz=G[a]
            B[0,3*a]=gx;B[1,3*a+1]=gy;B[2,3*a+2]=gz
            B[3,3*a]=gy;B[3,3*a+1]=gx;B[4,3*a+1]=gz;B[4,3*a+2]=gy;B[5,3*a]=gz;B[5,3*a+2]=gx
        K+=B.T@D@B*w*abs(detJ); M+=rho*np.outer(n,n)*w*abs(detJ)
    if lump=='consistent': m=M
    elif lump=='hrz': d=np.diag(M); m=np.diag(d*M.sum()/d.sum())
    elif lump=='equal': m=np.eye(10)*M.sum()/10
    elif lump=='midonly': m=np.diag([0]*4+[M.sum()/6]*6)
    elif lump.startswith('c'):  # corner fraction
        f=float(lump[1:]); m=np.diag([f*M.sum()/4]*4+[(1-f)*M.sum()/6]*6)
    Mx=np.kron(m,np.eye(3)); return K,Mx
def run(lump):
    K=np.zeros((3*N,3*N)); M=np.zeros((3*N,3*N))
    for el in els:
        X=np.array([g[n] for n in el]); k,m=elem(X,lump)
        dofs=[3*idx[n]+i for n in el for i in range(3)]
        K[np.ix_(dofs,dofs)]+=k; M[np.ix_(dofs,dofs)]+=m
    fixed=[3*idx[n]+i for n in (2128,2260,2488,2551) for i in range(3)]
    free=[i for i in range(3*N) if i not in fixed]
    w2=sl.eigh(K[np.ix_(free,free)],M[np.ix_(free,free)],eigvals_only=True)
    return np.sqrt(np.abs(w2[:10]))/2/np.pi
nas=np.array([87278.52,91000.03,102378.9,266860.9,283121.7,343508.6,489763.8,501412.0,526921.8,740855.1])
for l in ['consistent', 'hrz', 'equal'] + ['c%.3f' % f for f in (0.001, 0.02, 0.05, 0.08)]:
    f=run(l); print(l, np.round((f/nas-1)*100,2))
