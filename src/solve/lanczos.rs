//! Shift-invert block Lanczos in the M-inner product with thick restart,
//! locking and full re-orthogonalisation (two block Gram–Schmidt passes,
//! the first against the vectors the recurrence couples the image to, the
//! second against all: [`FirstPass::Local`]).
//!
//! The operator is `A = (K − σM)⁻¹M`, self-adjoint in the (semi-)inner
//! product `⟨x, y⟩ = xᵀMy`; its eigenvalues `θ = 1/(λ − σ)` put the wanted
//! modes (the lowest λ above σ) at the top of the spectrum, well separated
//! (spectral transformation, Ericsson & Ruhe 1980). Working in the
//! M-inner product needs no factor of M, so a singular (lumped, massless
//! DOFs) M is fine: every vector the iteration creates is an image of `A`,
//! which has no component in the infinite-eigenvalue directions, and the
//! returned vectors are additionally *purified* by one implicit operator step
//! (`x = Ay/θ`, Ericsson & Ruhe 1980 §4; Nour-Omid, Parlett, Ericsson &
//! Jensen 1987), which costs nothing: `Ay = θy + Q_{j+1} B_j s_j`.
//!
//! A block size p ≥ 2 (Grimes, Lewis & Simon 1994) finds eigenvalues of
//! multiplicity ≤ p directly; higher multiplicities (3D symmetric models
//! have 3- and 6-fold ones) are caught by the Sturm count in the driver,
//! which calls [`BlockLanczos::fresh_start`] to continue from a new random
//! block deflated against the locked modes.
//!
//! State and invariants (`V` = basis, `X` = locked):
//! `A V = V T + Q B Eᵀ` with `VᵀMV = I`, `QᵀMQ = I`, `QᵀMV = 0`,
//! `XᵀM[V Q] = 0`, `E` selecting the last block of `V`. `T = VᵀMAV` is kept
//! in full (not just block tridiagonal): with full re-orthogonalisation the
//! coefficients are available anyway, and after a thick restart (Wu & Simon
//! 2000) `T` is a diagonal plus coupling, which the full form absorbs. The
//! Ritz residual of `(θ, y = Vs)` is `‖B Eᵀs‖₂` (Parlett 1998, ch. 13).

use std::cell::RefCell;

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Side};

use super::error::ModalError;
use super::factor::ShiftedFactor;
use super::ortho::{change_basis_in_place, orthonormalize, Basis, FirstPass, Mass};
use super::workspace::Workspace;

/// θ ratio from which converged leading Ritz values are locked at once
/// followed by a fresh restart (see [`BlockLanczos::converge`]).
pub(crate) const SCALE_GAP: f64 = 1e3;

/// Why [`BlockLanczos::converge`] stopped early.
#[derive(Debug)]
pub(crate) enum Stop {
    /// Step budget exhausted with this many modes converged.
    Budget(usize),
    /// The progress callback asked to stop.
    Interrupted,
    /// A re-factorization failed.
    Failed(ModalError),
}

/// Counts and applies `A = (K − σM)⁻¹M`.
#[derive(Debug)]
pub(crate) struct ShiftInvert<'a> {
    /// `None` between [`BlockLanczos::release_operator`] and
    /// [`BlockLanczos::resume`].
    factor: Option<ShiftedFactor<'a>>,
    mass: Mass<'a>,
    applications: usize,
}

impl<'a> ShiftInvert<'a> {
    pub fn new(factor: ShiftedFactor<'a>, mass: Mass<'a>) -> Self {
        Self {
            factor: Some(factor),
            mass,
            applications: 0,
        }
    }

    fn factor(&self) -> &ShiftedFactor<'a> {
        self.factor
            .as_ref()
            .expect("the driver installs an operator before iterating")
    }

    /// `(K − σM)⁻¹ mx` for a block `mx = Mx`, in a block of `ws`.
    fn solve(&mut self, mx: MatRef<'_, f64>, ws: &mut Workspace) -> Mat<f64> {
        let mut w = ws.block(mx.ncols());
        w.copy_from(mx);
        self.solve_in_place(w, ws)
    }

    /// `A x`, forming `M x` in the block that is then solved.
    fn apply(&mut self, x: MatRef<'_, f64>, ws: &mut Workspace) -> Mat<f64> {
        let mx = self.mass.image(x, ws);
        self.solve_in_place(mx, ws)
    }

    fn solve_in_place(&mut self, mut w: Mat<f64>, ws: &mut Workspace) -> Mat<f64> {
        self.factor()
            .solve_in_place_with(w.as_mut(), self.mass.par, &mut ws.panels);
        self.applications += w.ncols();
        w
    }
}

/// Deterministic start vectors (SplitMix64): reproducible runs, no
/// dependency on a random-number crate.
#[derive(Debug)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Ritz pairs of the current basis, θ descending.
#[derive(Debug)]
struct Ritz {
    theta: Vec<f64>,
    vectors: Mat<f64>,
    residual: Vec<f64>,
}

/// The block Lanczos iteration; see the module documentation.
#[derive(Debug)]
pub(crate) struct BlockLanczos<'a> {
    op: ShiftInvert<'a>,
    block: usize,
    tol: f64,
    locked: Mat<f64>,
    /// M · locked (no columns when M is diagonal: formed when needed).
    locked_mass: Mat<f64>,
    purified: Mat<f64>,
    locked_theta: Vec<f64>,
    basis: Mat<f64>,
    /// M · basis (the first `dim` columns are valid; none when M is diagonal).
    basis_mass: Mat<f64>,
    dim: usize,
    t: Mat<f64>,
    next: Mat<f64>,
    /// M · next (no columns when M is diagonal).
    next_mass: Mat<f64>,
    /// `C` of `A V = V T + Q C` (`Q` = `next`): nonzero in the last block's
    /// columns after a block step, in every kept column after a thick restart.
    coupling: Mat<f64>,
    /// The block temporaries of the steps (a `RefCell` because it is used
    /// while the basis views borrow `self`).
    ws: RefCell<Workspace>,
    /// Set when the basis was given up ([`Self::release_basis`]): the next
    /// [`Self::converge`] restarts from a random block.
    released: bool,
    rng: SplitMix64,
    /// Bytes the basis and its M-images may take when they grow beyond
    /// their least size ([`basis_columns`]).
    basis_memory: usize,
    /// Block steps taken so far.
    pub steps: usize,
    /// Restarts (thick, scale-gap and Sturm-driven).
    pub restarts: usize,
}

impl<'a> BlockLanczos<'a> {
    pub fn new(op: ShiftInvert<'a>, block: usize, tol: f64, basis_memory: usize) -> Self {
        let n = op.factor_dim();
        let mut this = Self {
            op,
            block: block.max(1),
            tol,
            basis_memory,
            locked: Mat::zeros(n, 0),
            locked_mass: Mat::zeros(n, 0),
            purified: Mat::zeros(n, 0),
            locked_theta: vec![],
            basis: Mat::zeros(n, 0),
            basis_mass: Mat::zeros(n, 0),
            dim: 0,
            t: Mat::zeros(0, 0),
            next: Mat::zeros(n, 0),
            next_mass: Mat::zeros(n, 0),
            coupling: Mat::zeros(0, 0),
            ws: RefCell::new(Workspace::new(n)),
            released: false,
            rng: SplitMix64(0x5EED_B00D),
            steps: 0,
            restarts: 0,
        };
        this.fresh_start();
        this
    }

    /// Operator applications (columns solved) so far.
    pub fn applications(&self) -> usize {
        self.op.applications
    }

    /// The current operator factorization.
    pub fn factor(&self) -> &ShiftedFactor<'a> {
        self.op.factor()
    }

    /// Gives up the basis, its images and the step temporaries once the
    /// wanted modes are locked, so that the verification and the Sturm
    /// count have that memory; the locked modes stay. A later
    /// [`Self::converge`] (more modes wanted) restarts from a random block
    /// deflated against them.
    pub fn release_basis(&mut self) {
        let n = self.n();
        self.dim = 0;
        self.basis = Mat::zeros(n, 0);
        self.basis_mass = Mat::zeros(n, 0);
        self.t = Mat::zeros(0, 0);
        self.next = Mat::zeros(n, 0);
        self.next_mass = Mat::zeros(n, 0);
        self.coupling = Mat::zeros(0, 0);
        self.ws.get_mut().clear();
        self.released = true;
    }

    /// Gives up the operator factorization, the basis storage and the
    /// locked modes — the iteration's whole memory but for θ — so that the
    /// driver's Sturm count can factor into the same memory: the driver
    /// holds the locked modes' Ritz vectors from its verification, which
    /// span them. Only [`Self::resume`] goes on.
    pub fn release_operator(&mut self) -> ShiftedFactor<'a> {
        self.release_basis();
        let n = self.n();
        self.locked = Mat::zeros(n, 0);
        self.locked_mass = Mat::zeros(n, 0);
        self.purified = Mat::zeros(n, 0);
        self.op
            .factor
            .take()
            .expect("the operator is released once per Sturm count")
    }
    /// Whether the operator is installed (not released).
    pub fn has_operator(&self) -> bool {
        self.op.factor.is_some()
    }

    /// Installs `factor` as the operator (at the shift of the one
    /// released) and restarts as [`Self::fresh_start`] does.
    /// Goes on after [`Self::release_operator`]: `factor` (at the released
    /// shift) is the operator again, the M-orthonormal Ritz vectors `x` of
    /// the locked modes, with their `theta`, are locked again, and the
    /// iteration restarts as [`Self::fresh_start`] does.
    pub fn resume(&mut self, factor: ShiftedFactor<'a>, x: Mat<f64>, theta: Vec<f64>) {
        self.op.factor = Some(factor);
        if self.images() {
            let ws = self.ws.get_mut();
            self.locked_mass = self.op.mass.image(x.as_ref(), ws);
        }
        self.purified = x.clone();
        self.locked = x;
        self.locked_theta = theta;
        self.fresh_start();
    }

    /// Locked modes: purified vectors (M-normalised to first order) and θ.
    pub fn locked(&self) -> (MatRef<'_, f64>, &[f64]) {
        (self.purified.as_ref(), &self.locked_theta)
    }

    fn n(&self) -> usize {
        self.locked.nrows()
    }

    /// Discards the unconverged basis and restarts from a random block
    /// M-orthogonal to the locked modes. This is the deflated restart the
    /// driver uses when the Sturm count reports missing modes: a Krylov space
    /// that lacks a direction of a multiple eigenvalue never acquires it in
    /// exact arithmetic, a new random block does.
    pub fn fresh_start(&mut self) {
        self.dim = 0;
        let (q, mq) = self.random_block(self.block, None);
        self.coupling = Mat::zeros(q.ncols(), 0);
        self.set_next(q, mq);
        self.released = false;
        self.restarts += 1;
    }

    /// Installs the next block, the previous one going back to the
    /// workspace; its M-image is kept only when M is not diagonal.
    fn set_next(&mut self, q: Mat<f64>, mq: Mat<f64>) {
        let images = self.images();
        let ws = self.ws.get_mut();
        ws.give(std::mem::replace(&mut self.next, q));
        if images {
            ws.give(std::mem::replace(&mut self.next_mass, mq));
        } else {
            ws.give(mq);
        }
    }

    /// `A·random`, M-orthonormalised against the locked modes, the basis and
    /// `extra`. Applying `A` puts the vectors into the range of `A` (no
    /// components in massless directions). Fewer columns come back when the
    /// space is exhausted.
    fn random_block(&mut self, cols: usize, extra: Option<Basis<'_>>) -> (Mat<f64>, Mat<f64>) {
        let ws = self.ws.get_mut();
        let mut z = ws.block(cols);
        for j in 0..cols {
            z.col_mut(j)
                .iter_mut()
                .for_each(|v| *v = self.rng.uniform());
        }
        let w = self.op.apply(z.as_ref(), ws);
        ws.give(z);
        let mut bases = vec![self.locked_basis(), self.current_basis(self.dim)];
        if let Some(e) = extra {
            bases.push(e);
        }
        let o = orthonormalize(
            w,
            &bases,
            FirstPass::Full,
            self.op.mass,
            &mut self.ws.borrow_mut(),
        );
        (o.q, o.mq)
    }

    /// Basis size with `left` of `want` modes still to find ([`basis_columns`]).
    fn capacity(&self, left: usize, want: usize) -> usize {
        let images = if self.images() { 2 } else { 1 };
        let column_bytes = self.n() * images * std::mem::size_of::<f64>();
        basis_columns(left, want, self.block, column_bytes, self.basis_memory)
    }

    /// Whether the basis and the locked modes keep their M-images (M not
    /// diagonal).
    fn images(&self) -> bool {
        self.op.mass.needs_images()
    }

    /// The locked modes with their M-images.
    fn locked_basis(&self) -> Basis<'_> {
        Basis {
            v: self.locked.as_ref(),
            mv: self.images().then(|| self.locked_mass.as_ref()),
        }
    }

    /// The first `cols` basis vectors with their M-images.
    fn current_basis(&self, cols: usize) -> Basis<'_> {
        Basis {
            v: self.basis.get(.., ..cols),
            mv: self.images().then(|| self.basis_mass.get(.., ..cols)),
        }
    }

    /// The basis and, when M is not diagonal, its M-images.
    fn basis_stores(&mut self) -> impl Iterator<Item = &mut Mat<f64>> {
        let images = self.images();
        [
            Some(&mut self.basis),
            images.then_some(&mut self.basis_mass),
        ]
        .into_iter()
        .flatten()
    }

    /// Grows the basis storage to hold `cols` columns ([`Self::converge`]
    /// asks for the whole capacity at once: growing by one block per step
    /// copied, and page-faulted, the whole basis every step).
    fn ensure_storage(&mut self, cols: usize) {
        if self.basis.ncols() < cols {
            let (n, dim) = (self.n(), self.dim);
            for store in self.basis_stores() {
                let mut grown = Mat::zeros(n, cols);
                grown.get_mut(.., ..dim).copy_from(store.get(.., ..dim));
                *store = grown;
            }
            let mut t = Mat::zeros(cols, cols);
            t.get_mut(..self.dim, ..self.dim)
                .copy_from(self.t.get(..self.dim, ..self.dim));
            self.t = t;
        }
    }

    /// One block step: append the next block, apply `A`, re-orthogonalise,
    /// extend `T`, and produce the following block (refilled with random
    /// directions where the new block is rank deficient, GLS 1994 §3).
    fn expand(&mut self) {
        let pc = self.next.ncols();
        let j = self.dim;
        debug_assert!(
            self.basis.ncols() >= j + pc,
            "converge reserves the capacity"
        );
        self.basis.get_mut(.., j..j + pc).copy_from(&self.next);
        if self.images() {
            self.basis_mass
                .get_mut(.., j..j + pc)
                .copy_from(&self.next_mass);
        }
        let w = if self.images() {
            self.op.solve(self.next_mass.as_ref(), self.ws.get_mut())
        } else {
            self.op.apply(self.next.as_ref(), self.ws.get_mut())
        };
        // VᵀMAq = Cᵀ (A V = V T + Q C): the image is coupled only to the
        // basis vectors where C is nonzero — the previous block after a
        // block step, every kept vector after a thick restart — and to q
        let coupled = (0..j)
            .find(|&i| self.coupling.col(i).iter().any(|&c| c != 0.0))
            .unwrap_or(j);
        let o = orthonormalize(
            w,
            &[self.locked_basis(), self.current_basis(j + pc)],
            FirstPass::Local {
                basis: 1,
                columns: coupled..j + pc,
            },
            self.op.mass,
            &mut self.ws.borrow_mut(),
        );
        // the coefficients against the locked modes are dropped: that is the deflation
        let h = &o.coef[1];
        for c in 0..pc {
            for i in 0..j + pc {
                self.t[(i, j + c)] = h[(i, c)];
                self.t[(j + c, i)] = h[(i, c)];
            }
        }
        for a in 0..pc {
            for b in 0..a {
                let s = 0.5 * (h[(j + a, b)] + h[(j + b, a)]);
                self.t[(j + a, j + b)] = s;
                self.t[(j + b, j + a)] = s;
            }
        }
        self.dim = j + pc;
        let (mut q, mut mq, mut r) = (o.q, o.mq, o.r);
        let missing = self.block.saturating_sub(q.ncols());
        if missing > 0 {
            let (qr, mqr) = self.random_block(
                missing,
                Some(Basis {
                    v: q.as_ref(),
                    mv: Some(mq.as_ref()),
                }),
            );
            let ws = self.ws.get_mut();
            for (store, extra) in [(&mut q, qr), (&mut mq, mqr)] {
                let joined = concat(store.as_ref(), extra.as_ref());
                ws.give(std::mem::replace(store, joined));
                ws.give(extra);
            }
            let mut padded = Mat::zeros(q.ncols(), pc);
            padded.get_mut(..r.nrows(), ..).copy_from(&r);
            r = padded;
        }
        // the old C is now the block of T between the old basis and this block
        let mut coupling = Mat::zeros(q.ncols(), self.dim);
        coupling.get_mut(.., j..).copy_from(&r);
        self.set_next(q, mq);
        self.coupling = coupling;
    }

    fn ritz(&self) -> Ritz {
        let d = self.dim;
        let t = Mat::from_fn(d, d, |i, j| 0.5 * (self.t[(i, j)] + self.t[(j, i)]));
        let (u, s) = match t.self_adjoint_eigen(Side::Lower) {
            Ok(e) => {
                let s = e.S().column_vector();
                (e.U().to_owned(), (0..d).map(|i| s[i]).collect::<Vec<_>>())
            }
            // faer's dense EVD does not fail on finite symmetric input; an
            // empty result makes the caller see no convergence and hit its budget
            Err(_) => (Mat::zeros(d, 0), vec![]),
        };
        let k = s.len();
        let vectors = Mat::from_fn(d, k, |i, c| u[(i, k - 1 - c)]);
        let theta: Vec<f64> = (0..k).map(|c| s[k - 1 - c]).collect();
        let r = &self.coupling * &vectors;
        let residual = (0..k).map(|c| r.col(c).norm_l2()).collect();
        Ritz {
            theta,
            vectors,
            residual,
        }
    }

    fn converged(&self, ritz: &Ritz, i: usize) -> bool {
        ritz.residual[i] <= self.tol * ritz.theta[i].abs()
    }

    /// Moves Ritz pairs `lock` to the locked set (purifying them) and
    /// compresses the basis to the Ritz vectors `keep` (thick restart), in
    /// place: the locked columns are appended to storage reserved by
    /// [`Self::converge`], and the basis is multiplied by the kept Ritz
    /// coefficients chunk by chunk of rows.
    fn lock_and_compress(&mut self, ritz: &Ritz, lock: &[usize], keep: &[usize]) {
        let (d, par, images) = (self.dim, self.op.mass.par, self.images());
        if !lock.is_empty() {
            let s = Mat::from_fn(d, lock.len(), |i, c| ritz.vectors[(i, lock[c])]);
            let v = self.basis.get(.., ..d);
            let y = append_columns(&mut self.locked, lock.len());
            matmul(y, Accum::Replace, v, s.as_ref(), 1.0, par);
            if images {
                let mv = self.basis_mass.get(.., ..d);
                let my = append_columns(&mut self.locked_mass, lock.len());
                matmul(my, Accum::Replace, mv, s.as_ref(), 1.0, par);
            }
            let nl = self.locked.ncols() - lock.len();
            let mut yp = append_columns(&mut self.purified, lock.len());
            yp.copy_from(self.locked.get(.., nl..));
            if self.next.ncols() > 0 {
                // Ay = θy + Q C s  =>  purified x = Ay/θ = y + Q (C s)/θ
                let mut c = &self.coupling * &s;
                for (col, &l) in lock.iter().enumerate() {
                    let inv = 1.0 / ritz.theta[l];
                    c.col_mut(col).iter_mut().for_each(|x| *x *= inv);
                }
                matmul(yp, Accum::Add, self.next.as_ref(), c.as_ref(), 1.0, par);
            }
            self.locked_theta
                .extend(lock.iter().map(|&l| ritz.theta[l]));
        }
        let s = Mat::from_fn(d, keep.len(), |i, c| ritz.vectors[(i, keep[c])]);
        for store in self.basis_stores() {
            change_basis_in_place(store.get_mut(.., ..d), s.as_ref(), par);
        }
        self.dim = keep.len();
        let d = self.dim;
        self.t.get_mut(..d, ..d).fill(0.0);
        for (i, &kp) in keep.iter().enumerate() {
            self.t[(i, i)] = ritz.theta[kp];
        }
        // thick restart: A(VS) = (VS)Θ + Q (C S)
        self.coupling = &self.coupling * &s;
    }

    /// Iterates until the `want` algebraically largest θ (locked included)
    /// have converged and are locked, then gives up the basis
    /// ([`Self::release_basis`]). Returns early, with fewer locked, if
    /// the Krylov space is exhausted (all finite eigenpairs found).
    ///
    /// Converged leading Ritz values separated from the rest by a θ ratio of
    /// `SCALE_GAP` or more (rigid-body modes at a small negative shift have
    /// θ ≈ 1/|σ|, far above the elastic ones) are locked at once and the
    /// iteration restarts from the next Ritz vectors: rounding errors in `T`
    /// scale with the largest θ in the basis, so keeping them would limit the
    /// attainable accuracy of the elastic modes.
    ///
    /// At such a scale gap `reshift` is offered the lowest unlocked Ritz
    /// value λ̂; if it returns a new factorization the iteration continues
    /// with that operator. The driver uses this to leave the tiny default
    /// shift once the rigid-body modes are locked: the attainable relative
    /// residual of the other modes is about ε‖K − σM‖/|σ|, so a shift
    /// 1e-10 of the spectrum's scale would cap them near 1e-7.
    pub fn converge(
        &mut self,
        want: usize,
        budget: usize,
        progress: &mut dyn FnMut(usize, usize) -> bool,
        reshift: &mut dyn FnMut(f64) -> Result<Option<ShiftedFactor<'a>>, ModalError>,
    ) -> Result<(), Stop> {
        if self.released {
            self.fresh_start();
        }
        // the locked modes grow in place (appending by copying held two copies)
        let images = self.images();
        let stores = [
            Some(&mut self.locked),
            images.then_some(&mut self.locked_mass),
            Some(&mut self.purified),
        ];
        for store in stores.into_iter().flatten() {
            store.reserve(store.nrows(), want);
        }
        loop {
            let nl = self.locked.ncols();
            if want <= nl {
                return Ok(());
            }
            let r = want - nl;
            if self.next.ncols() == 0 {
                // exhausted: the basis is an invariant subspace, Ritz pairs are exact
                if self.dim > 0 {
                    let ritz = self.ritz();
                    let take = r.min(ritz.theta.len());
                    let lock: Vec<usize> = (0..take).collect();
                    let keep: Vec<usize> = (take..ritz.theta.len()).collect();
                    self.lock_and_compress(&ritz, &lock, &keep);
                    if take == r {
                        continue;
                    }
                }
                return Ok(());
            }
            let cap = self.capacity(r, want);
            let pc = self.next.ncols();
            if self.dim > 0 && self.dim + pc > cap {
                let ritz = self.ritz();
                let top = r.min(ritz.theta.len());
                let lock: Vec<usize> = (0..top).filter(|&i| self.converged(&ritz, i)).collect();
                let keep_n = (r - lock.len() + self.block)
                    .max(cap / 2)
                    .min(cap.saturating_sub(pc));
                let keep: Vec<usize> = (0..ritz.theta.len())
                    .filter(|i| !lock.contains(i))
                    .take(keep_n)
                    .collect();
                self.lock_and_compress(&ritz, &lock, &keep);
                self.restarts += 1;
                continue;
            }
            self.ensure_storage(cap);
            self.expand();
            self.steps += 1;
            let ritz = self.ritz();
            let k = ritz.theta.len();
            let lead = (0..k).take_while(|&i| self.converged(&ritz, i)).count();
            if !progress(self.steps, nl + lead.min(r)) {
                return Err(Stop::Interrupted);
            }
            if lead >= r {
                // nothing is kept: the driver gives the basis up next (for
                // its verification and Sturm count), so compressing it to the
                // other Ritz vectors would be wasted (0.4 s at 500k DOFs)
                let lock: Vec<usize> = (0..r).collect();
                self.lock_and_compress(&ritz, &lock, &[]);
                self.release_basis();
                return Ok(());
            }
            if let Some(split) = (1..=lead)
                .rev()
                .find(|&i| i < k && ritz.theta[i - 1].abs() > SCALE_GAP * ritz.theta[i].abs())
            {
                let lock: Vec<usize> = (0..split).collect();
                let next: Vec<usize> = (split..k).take(self.block).collect();
                self.lock_and_compress(&ritz, &lock, &next);
                let sigma = self.op.factor().shift();
                if let Some(factor) =
                    reshift(sigma + 1.0 / ritz.theta[split]).map_err(Stop::Failed)?
                {
                    let new_sigma = factor.shift();
                    for t in &mut self.locked_theta {
                        *t = 1.0 / (sigma + 1.0 / *t - new_sigma);
                    }
                    self.op.factor = Some(factor);
                }
                let mut start = self.ws.get_mut().block(self.dim);
                start.copy_from(self.basis.get(.., ..self.dim));
                self.dim = 0;
                let o = orthonormalize(
                    start,
                    &[self.locked_basis()],
                    FirstPass::Full,
                    self.op.mass,
                    &mut self.ws.borrow_mut(),
                );
                self.coupling = Mat::zeros(o.q.ncols(), 0);
                self.set_next(o.q, o.mq);
                self.restarts += 1;
                continue;
            }
            if self.steps >= budget {
                return Err(Stop::Budget(nl + lead));
            }
        }
    }
}

/// Columns of the Lanczos basis with `left` of `want` modes still to find,
/// in blocks of `block`. At least twice `left`, four blocks beyond it and
/// eight blocks; more, up to twice `want` or eight blocks beyond it, while
/// the basis (`column_bytes` a column, M-images included) fits in `budget`,
/// so that it is not cut as modes lock. At 20 modes and blocks of 6 the
/// extra columns (72 instead of 48) took hex100k from 150 operator
/// applications to 132, as many as 96 columns took, and hex500k from 132
/// to 120; 72 columns cut as modes locked took 138 (docs/performance.md).
/// Where the budget does not reach (the 3M-DOF shell: 48 columns, 1.15 GB)
/// the least size is kept, as before. Small models simply exhaust the
/// space earlier: SVQB drops the directions that no longer exist.
fn basis_columns(
    left: usize,
    want: usize,
    block: usize,
    column_bytes: usize,
    budget: usize,
) -> usize {
    let blocks = |cols: usize| cols.div_ceil(block) * block;
    let least = blocks((2 * left).max(left + 4 * block).max(8 * block));
    let most = blocks((2 * want).max(want + 8 * block));
    let affordable = budget / column_bytes.max(1) / block * block;
    affordable.min(most).max(least)
}

impl ShiftInvert<'_> {
    fn factor_dim(&self) -> usize {
        self.mass.m.nrows()
    }
}

/// `store` grown by `cols` columns (in place within its capacity); the new
/// columns, zeroed.
fn append_columns(store: &mut Mat<f64>, cols: usize) -> MatMut<'_, f64> {
    let (n, old) = (store.nrows(), store.ncols());
    store.resize_with(n, old + cols, |_, _| 0.0);
    store.get_mut(.., old..)
}

fn concat(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::zeros(a.nrows(), a.ncols() + b.ncols());
    c.get_mut(.., ..a.ncols()).copy_from(a);
    c.get_mut(.., a.ncols()..).copy_from(b);
    c
}

#[cfg(test)]
mod tests {
    use super::basis_columns;

    #[test]
    fn basis_grows_beyond_its_least_size_only_within_the_budget() {
        const GIB: usize = 1 << 30;
        // hex100k: 98,784 rows with M-images, 1.6 MB a column
        let hex100k = 98_784 * 2 * 8;
        assert_eq!(basis_columns(20, 20, 6, hex100k, GIB), 72);
        // not cut as modes lock
        assert_eq!(basis_columns(2, 20, 6, hex100k, GIB), 72);
        // the 3M-DOF shell (lumped M, no images): 24 MB a column, 44 fit
        let shell3m = 3_000_180 * 8;
        assert_eq!(basis_columns(20, 20, 6, shell3m, GIB), 48);
        // a budget between the least and the most: whole blocks that fit
        assert_eq!(basis_columns(20, 20, 6, hex100k, 60 * hex100k + 1), 60);
        // many modes: twice their count; the least size shrinks as they lock
        assert_eq!(basis_columns(100, 100, 6, hex100k, GIB), 204);
        assert_eq!(basis_columns(100, 100, 6, hex100k, 0), 204);
        assert_eq!(basis_columns(50, 100, 6, hex100k, 0), 102);
        assert_eq!(basis_columns(50, 100, 6, hex100k, 150 * hex100k), 150);
        // few modes: eight blocks at least, eight blocks beyond them at most
        assert_eq!(basis_columns(1, 1, 6, hex100k, 0), 48);
        assert_eq!(basis_columns(1, 1, 6, hex100k, GIB), 54);
    }
}
