//! Model problems with closed-form (or structurally known) spectra.
#![allow(dead_code)]

use boomdyn::solve::{ModalOptions, ModalSolution};
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;

pub type Sp = SparseColMat<usize, f64>;

pub fn sparse(n: usize, t: &[Triplet<usize, usize, f64>]) -> Sp {
    SparseColMat::try_new_from_triplets(n, n, t).unwrap()
}

/// Spring–mass chain, `n` masses `m`, springs `k`; `fixed` adds a spring to
/// the wall at DOF 0. Massless nodes: `mass(i) = 0`.
pub fn chain(n: usize, k: f64, mass: impl Fn(usize) -> f64, fixed: bool) -> (Sp, Sp) {
    let mut tk = vec![];
    let mut tm = vec![];
    for e in 0..n - 1 {
        for (a, b, v) in [(e, e, k), (e + 1, e + 1, k), (e, e + 1, -k), (e + 1, e, -k)] {
            tk.push(Triplet::new(a, b, v));
        }
    }
    if fixed {
        tk.push(Triplet::new(0, 0, k));
    }
    for i in 0..n {
        tm.push(Triplet::new(i, i, mass(i)));
    }
    (sparse(n, &tk), sparse(n, &tm))
}

/// λ_j = 4k/m sin²((2j−1)π/(2(2n+1))), fixed–free chain.
pub fn chain_fixed_free_exact(n: usize, k: f64, m: f64) -> Vec<f64> {
    (1..=n)
        .map(|j| {
            let s = ((2 * j - 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64)).sin();
            4.0 * k / m * s * s
        })
        .collect()
}

/// λ_j = 4k/m sin²(jπ/(2n)), j = 0..n−1, free–free chain.
pub fn chain_free_free_exact(n: usize, k: f64, m: f64) -> Vec<f64> {
    (0..n)
        .map(|j| {
            let s = (j as f64 * std::f64::consts::PI / (2.0 * n as f64)).sin();
            4.0 * k / m * s * s
        })
        .collect()
}

/// Q1 Laplacian on the unit square/cube (Dirichlet), consistent mass, built
/// as tensor products of 1D linear elements (notes Appendix A).
pub fn q1(dim: usize, n1: usize) -> (Sp, Sp) {
    let h = 1.0 / (n1 as f64 + 1.0);
    let k1 = |o: i64| if o == 0 { 2.0 / h } else { -1.0 / h };
    let m1 = |o: i64| if o == 0 { 4.0 * h / 6.0 } else { h / 6.0 };
    let n = n1.pow(dim as u32);
    let noffs = 3usize.pow(dim as u32);
    let (mut tk, mut tm) = (Vec::with_capacity(n * noffs), Vec::with_capacity(n * noffs));
    let mut c = vec![0i64; dim];
    let mut nb = vec![0i64; dim];
    let mut off = vec![0i64; dim];
    for lin in 0..n {
        let mut r = lin;
        for ca in c.iter_mut() {
            *ca = (r % n1) as i64;
            r /= n1;
        }
        'o: for oc in 0..noffs {
            let mut r = oc;
            for a in 0..dim {
                off[a] = (r % 3) as i64 - 1;
                r /= 3;
                nb[a] = c[a] + off[a];
                if nb[a] < 0 || nb[a] >= n1 as i64 {
                    continue 'o;
                }
            }
            let mval: f64 = off.iter().map(|&o| m1(o)).product();
            let mut kval = 0.0;
            for a in 0..dim {
                let mut t = k1(off[a]);
                for (b, &ob) in off.iter().enumerate() {
                    if b != a {
                        t *= m1(ob);
                    }
                }
                kval += t;
            }
            let j = nb
                .iter()
                .rev()
                .fold(0usize, |acc, &x| acc * n1 + x as usize);
            tk.push(Triplet::new(lin, j, kval));
            tm.push(Triplet::new(lin, j, mval));
        }
    }
    (sparse(n, &tk), sparse(n, &tm))
}

/// Exact eigenvalues of [`q1`], ascending (lowest `count`), from the 1D
/// discrete eigenvalues μ_k = 6/h² (1 − cos kπh)/(2 + cos kπh).
pub fn q1_exact(dim: usize, n1: usize, count: usize) -> Vec<f64> {
    let h = 1.0 / (n1 as f64 + 1.0);
    let mu: Vec<f64> = (1..=n1.min(12))
        .map(|k| {
            let c = (k as f64 * std::f64::consts::PI * h).cos();
            6.0 / (h * h) * (1.0 - c) / (2.0 + c)
        })
        .collect();
    let mut all = vec![];
    let m = mu.len();
    for i in 0..m {
        for j in 0..m {
            if dim == 2 {
                all.push(mu[i] + mu[j]);
            } else {
                for k in 0..m {
                    all.push(mu[i] + mu[j] + mu[k]);
                }
            }
        }
    }
    all.sort_by(f64::total_cmp);
    all.truncate(count);
    all
}

/// Euler–Bernoulli cantilever (EI = ρA = L = 1), cubic Hermite elements,
/// clamped at x = 0; DOFs (w, θ) per free node.
pub fn cantilever(ne: usize) -> (Sp, Sp) {
    let l = 1.0 / ne as f64;
    let l2 = l * l;
    let ke = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l2, -6.0 * l, 2.0 * l2],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l2, -6.0 * l, 4.0 * l2],
    ];
    let me = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l2, 13.0 * l, -3.0 * l2],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l2, -22.0 * l, 4.0 * l2],
    ];
    let (kf, mf) = (1.0 / (l * l2), l / 420.0);
    let (mut tk, mut tm) = (vec![], vec![]);
    for e in 0..ne {
        let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
        for a in 0..4 {
            for b in 0..4 {
                if dofs[a] >= 2 && dofs[b] >= 2 {
                    tk.push(Triplet::new(dofs[a] - 2, dofs[b] - 2, kf * ke[a][b]));
                    tm.push(Triplet::new(dofs[a] - 2, dofs[b] - 2, mf * me[a][b]));
                }
            }
        }
    }
    (sparse(2 * ne, &tk), sparse(2 * ne, &tm))
}

/// β_k L of a clamped–free beam (cos β cosh β = −1).
pub const CANTILEVER_BETA: [f64; 8] = [
    1.875_104_068_711_961,
    4.694_091_132_974_175,
    7.854_757_438_237_613,
    10.995_540_734_875_47,
    14.137_168_391_046_47,
    17.278_759_532_088_24,
    20.420_352_251_041_25,
    23.561_944_901_806_45,
];

/// Free–free 3D truss on an `nx × ny × nz` node grid (unit spacing), bars
/// along cube edges, face and body diagonals (a rigid truss: exactly six
/// zero modes), EA = 1, lumped unit nodal masses.
pub fn free_truss(nx: usize, ny: usize, nz: usize) -> (Sp, Sp) {
    let id = |x: usize, y: usize, z: usize| (z * ny + y) * nx + x;
    let nn = nx * ny * nz;
    let mut tk = vec![];
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                for dz in 0..2usize {
                    for dy in 0..2usize {
                        for dx in 0..2usize {
                            if dx + dy + dz == 0 {
                                continue;
                            }
                            // every pair of corners of each unit cube, counted once
                            let (x2, y2, z2) = (x + dx, y + dy, z + dz);
                            if x2 >= nx || y2 >= ny || z2 >= nz {
                                continue;
                            }
                            add_bar(
                                &mut tk,
                                id(x, y, z),
                                id(x2, y2, z2),
                                [dx as f64, dy as f64, dz as f64],
                            );
                        }
                    }
                }
                // the other diagonals of faces/cubes starting at this node
                if x + 1 < nx && y + 1 < ny {
                    add_bar(&mut tk, id(x + 1, y, z), id(x, y + 1, z), [-1.0, 1.0, 0.0]);
                }
                if x + 1 < nx && z + 1 < nz {
                    add_bar(&mut tk, id(x + 1, y, z), id(x, y, z + 1), [-1.0, 0.0, 1.0]);
                }
                if y + 1 < ny && z + 1 < nz {
                    add_bar(&mut tk, id(x, y + 1, z), id(x, y, z + 1), [0.0, -1.0, 1.0]);
                }
                if x + 1 < nx && y + 1 < ny && z + 1 < nz {
                    add_bar(
                        &mut tk,
                        id(x + 1, y, z),
                        id(x, y + 1, z + 1),
                        [-1.0, 1.0, 1.0],
                    );
                    add_bar(
                        &mut tk,
                        id(x, y + 1, z),
                        id(x + 1, y, z + 1),
                        [1.0, -1.0, 1.0],
                    );
                    add_bar(
                        &mut tk,
                        id(x + 1, y + 1, z),
                        id(x, y, z + 1),
                        [-1.0, -1.0, 1.0],
                    );
                }
            }
        }
    }
    let tm: Vec<_> = (0..3 * nn).map(|i| Triplet::new(i, i, 1.0)).collect();
    (sparse(3 * nn, &tk), sparse(3 * nn, &tm))
}

fn add_bar(t: &mut Vec<Triplet<usize, usize, f64>>, a: usize, b: usize, d: [f64; 3]) {
    let len2: f64 = d.iter().map(|x| x * x).sum();
    let kb = 1.0 / len2.sqrt();
    for i in 0..3 {
        for j in 0..3 {
            let v = kb * d[i] * d[j] / len2;
            t.push(Triplet::new(3 * a + i, 3 * a + j, v));
            t.push(Triplet::new(3 * b + i, 3 * b + j, v));
            t.push(Triplet::new(3 * a + i, 3 * b + j, -v));
            t.push(Triplet::new(3 * b + i, 3 * a + j, -v));
        }
    }
}

/// Options forcing the Lanczos path.
pub fn lanczos_opts(count: usize) -> ModalOptions {
    ModalOptions {
        count: Some(count),
        dense_threshold: 0,
        ..Default::default()
    }
}

pub fn max_rel_err(got: &[f64], exact: &[f64]) -> f64 {
    assert_eq!(got.len(), exact.len(), "got {got:?}\nexact {exact:?}");
    got.iter()
        .zip(exact)
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max)
}

/// ‖ΦᵀMΦ − I‖_max.
pub fn m_orthonormality(m: &Sp, s: &ModalSolution) -> f64 {
    let mx = m * &s.vectors;
    let g = s.vectors.transpose() * &mx;
    (&g - Mat::<f64>::identity(g.nrows(), g.ncols())).norm_max()
}

pub fn quiet(_: boomdyn::solve::ModalProgress) {}
