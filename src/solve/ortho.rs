//! Block orthonormalisation in the M-inner product.
//!
//! Lanczos vectors must stay M-orthogonal to working precision, or Ritz
//! values repeat ("ghosts", the duplicates seen with faer's vector-by-vector
//! Lanczos, notes §2.4). Full re-orthogonalisation is done as *block*
//! classical Gram–Schmidt applied twice (CGS2; "twice is enough", Giraud,
//! Langou & Rozložník 2005; for a Lanczos image the first pass need only
//! cover the vectors the recurrence couples it to, [`FirstPass::Local`]),
//! so the work is matrix–matrix products (GEMM-bound, not the memory-bound dot/axpy loop of MGS), followed by an
//! SVQB orthonormalisation of the block (Stathopoulos & Wu 2002) whose
//! eigen-decomposition of the block Gram matrix reveals rank deficiency (a
//! converged invariant subspace) instead of dividing by a tiny pivot as
//! Cholesky-QR would. Singular M is fine: only `M·x` is ever needed, and
//! vectors with no mass component simply have zero M-norm.

use std::ops::Range;

use faer::linalg::matmul::matmul;
use faer::sparse::SparseColMatRef;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

use super::block_product::symmetric_times_into;
use super::workspace::Workspace;

/// Relative M-norm below which a direction is considered already contained
/// in the span of the bases (or of the other block columns).
const DROP: f64 = 1e-10;

/// `x ↦ Mx` with the parallelism of the solve.
///
/// A diagonal M (lumped shell and beam masses) is also kept as its diagonal:
/// its images are then formed row by row when needed, and no basis needs
/// its M-image stored ([`Basis::mv`]), which for the 3M-DOF shell benchmark
/// is 1.6 GB of Lanczos storage.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mass<'a> {
    pub m: SparseColMatRef<'a, usize, f64>,
    pub diagonal: Option<&'a [f64]>,
    pub par: Par,
}

/// The diagonal of `m` when it has no nonzero entry off it.
pub(crate) fn diagonal_of(m: SparseColMatRef<'_, usize, f64>) -> Option<Vec<f64>> {
    let mut d = vec![0.0; m.ncols()];
    for (j, dj) in d.iter_mut().enumerate() {
        for (i, &v) in m.row_idx_of_col(j).zip(m.val_of_col(j)) {
            if i == j {
                *dj += v;
            } else if v != 0.0 {
                return None;
            }
        }
    }
    Some(d)
}

impl Mass<'_> {
    /// Whether bases must carry their M-images (M is not diagonal).
    pub fn needs_images(&self) -> bool {
        self.diagonal.is_none()
    }

    #[cfg(test)]
    pub fn apply(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        super::block_product::symmetric_times(self.m, x, self.par)
    }

    /// `M x` in a block of `ws`.
    pub fn image(&self, x: MatRef<'_, f64>, ws: &mut Workspace) -> Mat<f64> {
        let mut y = ws.block(x.ncols());
        self.image_into(x, &mut y, ws);
        y
    }

    /// `y ← M x`.
    fn image_into(&self, x: MatRef<'_, f64>, y: &mut Mat<f64>, ws: &mut Workspace) {
        match self.diagonal {
            Some(d) => {
                for j in 0..x.ncols() {
                    let (xj, yj) = (x.col(j), y.col_mut(j));
                    for ((yi, &xi), &di) in yj.iter_mut().zip(xj.iter()).zip(d) {
                        *yi = di * xi;
                    }
                }
            }
            None => symmetric_times_into(self.m, x, y.as_mut(), self.par, &mut ws.panels),
        }
    }
}

/// M-orthonormal columns `v` with their image `mv = M v` (unless M is
/// diagonal, [`Mass::needs_images`]), so that the projections of
/// [`orthonormalize`] take their coefficients `(M v)ᵀ w` without a product
/// of M with the block.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Basis<'a> {
    pub v: MatRef<'a, f64>,
    pub mv: Option<MatRef<'a, f64>>,
}

/// Result of [`orthonormalize`]: `w = Σ_b bases[b]·coef[b] + q·r` with
/// `qᵀMq = I` and `q` M-orthogonal to every basis.
#[derive(Debug)]
pub(crate) struct Orthonormalized {
    pub q: Mat<f64>,
    pub mq: Mat<f64>,
    pub coef: Vec<Mat<f64>>,
    pub r: Mat<f64>,
}

/// What the first Gram–Schmidt pass of [`orthonormalize`] projects against.
#[derive(Debug, Clone)]
pub(crate) enum FirstPass {
    /// Every basis (CGS2): a block of unknown make-up.
    Full,
    /// Only `columns` of `bases[basis]`: the vectors a Lanczos image `A q`
    /// is coupled to by the recurrence. Its components along the other
    /// basis vectors are zero in exact arithmetic and of rounding size in
    /// practice, so the full second pass is the re-orthogonalisation.
    Local { basis: usize, columns: Range<usize> },
}

/// Growth of the rounding left along the bases by [`svqb`]'s scaling up to
/// which the clean-up pass is skipped: a Gram–Schmidt pass leaves
/// components of about ε‖u‖ along the bases, `u` the block entering it, so
/// the block stays orthogonal to them to about 100 ε.
const CLEANUP_GROWTH: f64 = 100.0;

/// M-orthonormalises the block `w` against `bases` (each with M-orthonormal
/// columns, mutually M-orthogonal) by two block classical Gram–Schmidt
/// passes — the first against all bases or, for a Lanczos image, only the
/// coupled vectors ([`FirstPass`]), the second against all — then within
/// itself by SVQB, then — when SVQB's scaling amplified what the last pass
/// left along the bases by more than [`CLEANUP_GROWTH`], i.e. when most of
/// `w` lay in their span — once more against the bases. Directions whose
/// M-norm falls below `DROP` times their original norm are dropped (`q`
/// may have fewer columns than `w`).
///
/// The coefficients are taken as `(M b)ᵀ w` from the bases' images, so `M w`
/// is formed once, for the final block (for a diagonal M, whose bases carry
/// no images, it is formed for each pass: a scaling of the rows). The
/// original and entering norms follow from the coefficients and the final
/// norm (Pythagoras in the M-inner product).
///
/// `q` and `mq` are formed in the storage of `w` and of a block of `ws`.
pub(crate) fn orthonormalize(
    mut w: Mat<f64>,
    bases: &[Basis<'_>],
    first: FirstPass,
    mass: Mass<'_>,
    ws: &mut Workspace,
) -> Orthonormalized {
    let par = mass.par;
    let mut mw = ws.block(w.ncols());
    let mut coef = match first {
        FirstPass::Full => project_out(&mut w, &mut mw, bases, mass, ws),
        FirstPass::Local { basis, columns } => {
            let b = bases[basis];
            let coupled = Basis {
                v: b.v.get(.., columns.clone()),
                mv: b.mv.map(|mv| mv.get(.., columns.clone())),
            };
            let h = project_out(&mut w, &mut mw, &[coupled], mass, ws);
            let mut coef: Vec<Mat<f64>> = bases
                .iter()
                .map(|b| Mat::zeros(b.v.ncols(), w.ncols()))
                .collect();
            coef[basis].get_mut(columns, ..).copy_from(&h[0]);
            coef
        }
    };
    let last = project_out(&mut w, &mut mw, bases, mass, ws);
    mass.image_into(w.as_ref(), &mut mw, ws);
    for (c, h) in coef.iter_mut().zip(&last) {
        *c += h;
    }
    let p = w.ncols();
    let (projected, entering) = (column_squares(&coef, p), column_squares(&last, p));
    let first = svqb(&mut w, &mut mw, &projected, &entering, par);
    if first.growth <= CLEANUP_GROWTH {
        return Orthonormalized {
            q: w,
            mq: mw,
            coef,
            r: first.r,
        };
    }
    let (mut q, mut mq, r1) = (w, mw, first.r);
    let h = project_out(&mut q, &mut mq, bases, mass, ws);
    mass.image_into(q.as_ref(), &mut mq, ws);
    for (c, h) in coef.iter_mut().zip(&h) {
        matmul(c.as_mut(), Accum::Add, h.as_ref(), r1.as_ref(), 1.0, par);
    }
    let projected = column_squares(&h, q.ncols());
    let second = svqb(&mut q, &mut mq, &projected, &projected, par);
    Orthonormalized {
        q,
        mq,
        coef,
        r: &second.r * &r1,
    }
}

/// One block-CGS pass: `h_b = bᵀMw` for every basis, then `w ← w − Σ b h_b`.
/// `h_b` is `(M b)ᵀ w` when the basis carries its image, else `bᵀ(M w)`
/// with `M w` formed in `mw` (M is then diagonal).
fn project_out(
    w: &mut Mat<f64>,
    mw: &mut Mat<f64>,
    bases: &[Basis<'_>],
    mass: Mass<'_>,
    ws: &mut Workspace,
) -> Vec<Mat<f64>> {
    let par = mass.par;
    if bases.iter().any(|b| b.v.ncols() > 0 && b.mv.is_none()) {
        debug_assert!(
            !mass.needs_images(),
            "a basis carries its M-image when M is not diagonal"
        );
        mass.image_into(w.as_ref(), mw, ws);
    }
    let h: Vec<Mat<f64>> = bases
        .iter()
        .map(|b| {
            let mut h = Mat::zeros(b.v.ncols(), w.ncols());
            if b.v.ncols() > 0 {
                let (left, right) = match b.mv {
                    Some(mv) => (mv, w.as_ref()),
                    None => (b.v, mw.as_ref()),
                };
                matmul(
                    h.as_mut(),
                    Accum::Replace,
                    left.transpose(),
                    right,
                    1.0,
                    par,
                );
            }
            h
        })
        .collect();
    for (b, h) in bases.iter().zip(&h) {
        if b.v.ncols() > 0 {
            matmul(w.as_mut(), Accum::Add, b.v, h.as_ref(), -1.0, par);
        }
    }
    h
}

/// `Σ_b Σ_i h_b[i, j]²` for each column `j`: the squared M-norm a block
/// lost to the bases.
fn column_squares(h: &[Mat<f64>], cols: usize) -> Vec<f64> {
    (0..cols)
        .map(|j| h.iter().map(|h| h.col(j).squared_norm_l2()).sum())
        .collect()
}

/// Result of [`svqb`].
struct Svqb {
    r: Mat<f64>,
    /// Bound of the factor by which the transform scales a column measured
    /// against its norm entering the last projection:
    /// `max_j entering_j·d_j / √λ_min`.
    growth: f64,
}

/// SVQB: `G = wᵀMw`, scaled to unit diagonal, `G = UΛUᵀ`; replaces `w` by
/// `q = w D U Λ^{-1/2}` (kept directions only) and `mw` by `Mq`, in place,
/// and returns `r` with `w ≈ q r` and the growth of what the last
/// projection left. `projected` and `entering` are the squared M-norms the
/// columns lost to all projections and to the last one: the original norm
/// of column j is `√(projected_j + G_jj)`, the norm entering the last
/// projection `√(entering_j + G_jj)`.
fn svqb(
    w: &mut Mat<f64>,
    mw: &mut Mat<f64>,
    projected: &[f64],
    entering: &[f64],
    par: Par,
) -> Svqb {
    let p = w.ncols();
    let g = transpose_times(w.as_ref(), mw.as_ref(), par);
    let d: Vec<f64> = (0..p)
        .map(|j| {
            let nj = g[(j, j)].max(0.0).sqrt();
            let original = (projected[j] + g[(j, j)].max(0.0)).sqrt();
            if nj > DROP * original && nj > 0.0 {
                1.0 / nj
            } else {
                0.0
            }
        })
        .collect();
    let gs = Mat::from_fn(p, p, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]) * d[i] * d[j]);
    let (u, lambda) = match gs.self_adjoint_eigen(Side::Lower) {
        Ok(e) => {
            let s = e.S().column_vector();
            (e.U().to_owned(), (0..p).map(|i| s[i]).collect::<Vec<_>>())
        }
        Err(_) => (Mat::zeros(p, 0), vec![]),
    };
    let keep: Vec<usize> = (0..lambda.len())
        .filter(|&i| lambda[i] > DROP * DROP)
        .collect();
    let k = keep.len();
    // transform: w -> q = w * Z, Z = D U_k Λ_k^{-1/2}; r = Λ_k^{1/2} U_kᵀ D^{-1}
    let z = Mat::from_fn(p, k, |i, c| d[i] * u[(i, keep[c])] / lambda[keep[c]].sqrt());
    let r = Mat::from_fn(k, p, |c, j| {
        if d[j] > 0.0 {
            lambda[keep[c]].sqrt() * u[(j, keep[c])] / d[j]
        } else {
            0.0
        }
    });
    for block in [&mut *w, &mut *mw] {
        if k > 0 {
            change_basis_in_place(block.as_mut(), z.as_ref(), par);
        }
        block.truncate(block.nrows(), k);
    }
    let lambda_min = keep
        .iter()
        .map(|&i| lambda[i])
        .fold(f64::INFINITY, f64::min);
    let scaled = (0..p)
        .map(|j| (entering[j] + g[(j, j)].max(0.0)).sqrt() * d[j])
        .fold(0.0, f64::max);
    let growth = if k > 0 {
        scaled / lambda_min.sqrt()
    } else {
        0.0
    };
    Svqb { r, growth }
}

/// `aᵀb` with the solver's parallelism (faer's `*` operator takes its global
/// setting, which is every core: its worker threads then spin between
/// products, on a machine whose second core is not free).
pub(crate) fn transpose_times(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut g = Mat::zeros(a.ncols(), b.ncols());
    matmul(g.as_mut(), Accum::Replace, a.transpose(), b, 1.0, par);
    g
}

/// Rows per chunk of [`change_basis_in_place`] (a chunk of the block and of
/// its product stay in cache).
const CHUNK_ROWS: usize = 1024;

/// `V ← V S` in place for `V` n × d and `S` d × k, k ≤ d: the first k
/// columns of `v` are overwritten. Each row of the product depends on the
/// same row of `V` only, so it is formed a chunk of rows at a time, and no
/// second n-row block is needed.
pub(crate) fn change_basis_in_place(mut v: MatMut<'_, f64>, s: MatRef<'_, f64>, par: Par) {
    let (n, k) = (v.nrows(), s.ncols());
    debug_assert!(k <= v.ncols() && s.nrows() == v.ncols());
    let mut chunk = Mat::zeros(CHUNK_ROWS.min(n), k);
    let mut start = 0;
    while start < n {
        let rows = CHUNK_ROWS.min(n - start);
        let mut c = chunk.get_mut(..rows, ..);
        let input = v.as_ref().get(start..start + rows, ..);
        matmul(c.as_mut(), Accum::Replace, input, s, 1.0, par);
        v.as_mut()
            .get_mut(start..start + rows, ..k)
            .copy_from(c.as_ref());
        start += rows;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    fn diag_mass(n: usize) -> SparseColMat<usize, f64> {
        // singular mass: every third DOF massless
        let t: Vec<_> = (0..n)
            .map(|i| Triplet::new(i, i, if i % 3 == 0 { 0.0 } else { 1.0 + i as f64 }))
            .collect();
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
    }

    /// Runs `check` with the same M as a sparse matrix (bases carry
    /// images) and as its diagonal.
    fn with_both_mass_forms(n: usize, check: impl Fn(Mass<'_>, usize)) {
        let m = diag_mass(n);
        let d = diagonal_of(m.as_ref()).expect("diagonal");
        for diagonal in [None, Some(&d[..])] {
            let mass = Mass {
                m: m.as_ref(),
                diagonal,
                par: Par::Seq,
            };
            check(mass, n);
        }
    }

    #[test]
    fn cgs2_svqb_gives_m_orthonormal_block_and_drops_dependent_columns() {
        with_both_mass_forms(60, orthonormalizes_and_drops_dependent_columns);
    }

    #[test]
    fn a_local_first_pass_still_leaves_the_block_orthogonal_to_every_basis_vector() {
        // a Lanczos-like image: 1e-9 outside the coupled columns (the
        // recurrence's rounding) and a new direction of a tenth of it
        with_both_mass_forms(60, |mass, n| local_first_pass(mass, n, 1e-9, 0.1));
    }

    #[test]
    fn a_block_mostly_in_the_span_outside_the_coupled_columns_is_cleaned_up() {
        // the full pass removes nearly all of it (growth ~1e7): only the
        // clean-up pass brings the remainder to working precision
        with_both_mass_forms(60, |mass, n| local_first_pass(mass, n, 1.0, 1e-7));
    }

    /// `w = B c + s F`, with `c` large along the coupled columns 5..8 of `B`
    /// and `outside` along the others, `F` M-orthonormal to `B`, projected
    /// with a local first pass: `q` must be M-orthonormal and M-orthogonal
    /// to all of `B` to working precision, and `w = B coef + q r`.
    fn local_first_pass(mass: Mass<'_>, n: usize, outside: f64, fresh_scale: f64) {
        let mut ws = Workspace::new(n);
        let start = Mat::from_fn(n, 8, |i, j| {
            ((i * 7 + j * 13) % 11) as f64 - 5.0 + 0.01 * i as f64
        });
        let b = orthonormalize(start, &[], FirstPass::Full, mass, &mut ws);
        assert_eq!(b.q.ncols(), 8);
        let base = Basis {
            v: b.q.as_ref(),
            mv: mass.needs_images().then(|| b.mq.as_ref()),
        };
        let coef = Mat::from_fn(8, 2, |i, j| {
            if i >= 5 {
                3.0 + (i + j) as f64
            } else {
                outside * (1.0 + (i * j) as f64)
            }
        });
        let raw = Mat::from_fn(n, 2, |i, j| ((i * 5 + j * 3) % 13) as f64);
        let fresh = orthonormalize(raw, &[base], FirstPass::Full, mass, &mut ws).q;
        let w = &b.q * &coef + &fresh * faer::Scale(fresh_scale);
        let o = orthonormalize(
            w.clone(),
            &[base],
            FirstPass::Local {
                basis: 0,
                columns: 5..8,
            },
            mass,
            &mut ws,
        );
        assert_eq!(o.q.ncols(), 2);
        let mq = mass.apply(o.q.as_ref());
        assert!((&o.mq - &mq).norm_max() < 1e-12);
        let cross = b.q.transpose() * &mq;
        assert!(cross.norm_max() < 1e-14, "{}", cross.norm_max());
        let gram = o.q.transpose() * &mq - Mat::<f64>::identity(2, 2);
        assert!(gram.norm_max() < 1e-14, "{}", gram.norm_max());
        let rec = &b.q * &o.coef[0] + &o.q * &o.r;
        let mdiff = mass.apply((&rec - &w).as_ref());
        let err = ((&rec - &w).transpose() * &mdiff).norm_max().sqrt();
        assert!(err < 1e-12 * w.norm_max(), "reconstruction error {err}");
    }

    #[test]
    fn a_mass_with_an_off_diagonal_entry_has_no_diagonal_form() {
        let t = [
            Triplet::new(0, 0, 2.0),
            Triplet::new(1, 1, 3.0),
            Triplet::new(0, 1, 0.0),
            Triplet::new(1, 0, 0.0),
        ];
        let stored_zeros = SparseColMat::try_new_from_triplets(2, 2, &t).unwrap();
        assert_eq!(diagonal_of(stored_zeros.as_ref()), Some(vec![2.0, 3.0]));
        let t = [t[0], t[1], Triplet::new(0, 1, 0.5), Triplet::new(1, 0, 0.5)];
        let coupled = SparseColMat::try_new_from_triplets(2, 2, &t).unwrap();
        assert_eq!(diagonal_of(coupled.as_ref()), None);
    }

    fn orthonormalizes_and_drops_dependent_columns(mass: Mass<'_>, n: usize) {
        let basis0 = Mat::from_fn(n, 4, |i, j| ((i * 7 + j * 13) % 11) as f64 - 5.0);
        let mut ws = Workspace::new(n);
        let b = orthonormalize(basis0, &[], FirstPass::Full, mass, &mut ws);
        let base = Basis {
            v: b.q.as_ref(),
            mv: mass.needs_images().then(|| b.mq.as_ref()),
        };
        assert_eq!(b.q.ncols(), 4);
        // block with a column that is a combination of the basis and one duplicate
        let mut w = Mat::from_fn(n, 3, |i, j| ((i * 3 + j * 5) % 7) as f64 + 0.1 * i as f64);
        for i in 0..n {
            w[(i, 1)] = b.q[(i, 0)] - 2.0 * b.q[(i, 2)];
            w[(i, 2)] = 3.0 * w[(i, 0)];
        }
        let o = orthonormalize(w.clone(), &[base], FirstPass::Full, mass, &mut ws);
        // the returned image is M q
        assert!((&o.mq - mass.apply(o.q.as_ref())).norm_max() < 1e-12);
        assert_eq!(o.q.ncols(), 1);
        let mq = mass.apply(o.q.as_ref());
        let g = o.q.transpose() * &mq;
        assert!((g[(0, 0)] - 1.0).abs() < 1e-14);
        let cross = b.q.transpose() * &mq;
        assert!(cross.norm_max() < 1e-14);
        // reconstruction w = B coef + q r
        let rec = &b.q * &o.coef[0] + &o.q * &o.r;
        let mdiff = mass.apply((&rec - &w).as_ref());
        let err = ((&rec - &w).transpose() * &mdiff).norm_max().sqrt();
        assert!(err < 1e-12 * w.norm_max(), "reconstruction error {err}");
    }
}
