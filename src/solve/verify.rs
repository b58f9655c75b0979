//! Final Rayleigh–Ritz and the residual measure with the true K and M.
//!
//! The candidates (purified Lanczos vectors or dense eigenvectors) are
//! re-projected once more so that the returned vectors are M-orthonormal to
//! working precision, eigenvalues are Rayleigh quotients (error quadratic in
//! the vector error) and any mixing inside a cluster is resolved. Nearly dependent candidate directions are
//! dropped here, so a duplicate can never be returned twice. For Lanczos
//! candidates the projection takes the iteration's θ and needs no solve; the
//! residuals with K and M decide whether that was accurate enough
//! ([`Check::ritz_modes`]).

use faer::linalg::matmul::matmul;
use faer::sparse::SparseColMatRef;
use faer::{Accum, ColRef, Mat, MatRef, Par, Side};

use super::block_product::{symmetric_times_into, PanelScratch};
use super::factor::ShiftedFactor;
use super::ortho::transpose_times;
use super::panels::PANEL;

/// A mode is judged by ‖Kφ − λMφ‖/‖Kφ‖ when ‖Kφ‖ is at least this fraction
/// of ‖K‖₁‖φ‖, i.e. when ‖Kφ‖ stands ≥ 10⁶ above the rounding noise
/// `ε‖K‖‖φ‖` of a product with K; below (rigid-body modes, the lowest modes
/// of very slender beams) the relative residual measures noise and the
/// normwise backward error is used instead.
const RESOLVABLE: f64 = 1e-6;

/// Modes of the pencil restricted to a candidate subspace, with their
/// residuals (see [`residual`]).
#[derive(Debug)]
pub(crate) struct RitzModes {
    pub lambda: Vec<f64>,
    pub x: Mat<f64>,
    pub residual: Vec<f64>,
}

/// ‖K‖₁ and ‖M‖₁ ([`norm_1`]), the scales of the residual measure.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Norms {
    pub k: f64,
    pub m: f64,
}

/// Rayleigh–Ritz on the span of `x`, eigenvalues ascending.
///
/// Done in the shift-inverted form — `Xᵀ M (K − σM)⁻¹ M X s = θ XᵀMX s`,
/// λ = σ + 1/θ — rather than with `XᵀKX`: on badly scaled models (slender
/// beams with rotational DOFs) `Kx` for a smooth mode suffers cancellation of
/// order ε·k_ii/λ per entry, which limited λ₁ of a 400-element cantilever
/// to ~1e-7, while the backward-stable solve keeps θ accurate to working
/// precision (notes §2.3). `K` is only used to report the residuals.
///
/// With `theta`, the candidates' θ as the Lanczos iteration converged them
/// (`(K − σM)⁻¹ M x_j = θ_j x_j + r_j`, ‖r_j‖ at its tolerance), the projection
/// `Xᵀ M (K − σM)⁻¹ M X` is taken as `½(G Θ + Θ G)`, `G = XᵀMX`, exact to
/// first order in the r_j, and no solve is needed (the solves took 0.4 s of
/// the 5–6 s modal solve at 100k DOFs). Without, it costs one solve per
/// candidate: the dense engine's θ come from a matrix formed with the
/// factor's inverse and lose the accuracy of a solve on badly scaled models,
/// and [`Check::ritz_modes`] falls back to solving when the residuals of the
/// Lanczos θ miss the tolerance. The solves and the residual products go a panel of
/// modes at a time: of the n-row blocks only `x`, `Mx` and the Ritz vectors
/// are held whole.
fn rayleigh_ritz(
    check: &Check<'_>,
    factor: &ShiftedFactor<'_>,
    x: MatRef<'_, f64>,
    theta: Option<&[f64]>,
) -> RitzModes {
    let Check {
        k, m, norms, par, ..
    } = *check;
    let (n, c) = (x.nrows(), x.ncols());
    let mut scratch = PanelScratch::default();
    let mut mx = Mat::zeros(n, c);
    symmetric_times_into(m, x, mx.as_mut(), par, &mut scratch);
    let sym = |g: Mat<f64>| Mat::from_fn(c, c, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
    let gm = sym(transpose_times(x, mx.as_ref(), par));
    let h = match theta {
        Some(t) => Mat::from_fn(c, c, |i, j| 0.5 * (t[i] + t[j]) * gm[(i, j)]),
        None => {
            let mut h = Mat::zeros(c, c);
            let mut w = Mat::zeros(n, PANEL.min(c));
            for start in (0..c).step_by(PANEL) {
                let cols = PANEL.min(c - start);
                let mut panel = w.get_mut(.., ..cols);
                panel.copy_from(mx.get(.., start..start + cols));
                factor.solve_in_place_with(panel.as_mut(), par, &mut scratch);
                let hp = h.get_mut(.., start..start + cols);
                matmul(hp, Accum::Replace, mx.transpose(), panel.as_ref(), 1.0, par);
            }
            sym(h)
        }
    };
    let (z, kept) = match gm.self_adjoint_eigen(Side::Lower) {
        Ok(e) => {
            let s = e.S().column_vector();
            let smax = (0..c).map(|i| s[i]).fold(0.0, f64::max);
            let keep: Vec<usize> = (0..c).filter(|&i| s[i] > 1e-10 * smax).collect();
            let z = Mat::from_fn(c, keep.len(), |i, j| {
                e.U()[(i, keep[j])] / s[keep[j]].sqrt()
            });
            (z, keep.len())
        }
        Err(_) => (Mat::zeros(c, 0), 0),
    };
    let s = sym(z.transpose() * &h * &z);
    let (u, theta) = match s.self_adjoint_eigen(Side::Lower) {
        Ok(e) => {
            let ev = e.S().column_vector();
            (
                e.U().to_owned(),
                (0..kept).map(|i| ev[i]).collect::<Vec<_>>(),
            )
        }
        Err(_) => (Mat::zeros(kept, 0), vec![]),
    };
    // θ ascending -> λ ascending is θ descending, positive θ only (λ above σ)
    let order: Vec<usize> = (0..theta.len()).rev().filter(|&i| theta[i] > 0.0).collect();
    let y = &z * Mat::from_fn(kept, order.len(), |i, j| u[(i, order[j])]);
    let lambda: Vec<f64> = order
        .iter()
        .map(|&i| factor.shift() + 1.0 / theta[i])
        .collect();
    let r = y.ncols();
    let mut xs = Mat::zeros(n, r);
    if r > 0 {
        matmul(xs.as_mut(), Accum::Replace, x, y.as_ref(), 1.0, par);
    }
    let mut residuals = Vec::with_capacity(r);
    let (mut kxp, mut mxp) = (Mat::zeros(n, PANEL.min(r)), Mat::zeros(n, PANEL.min(r)));
    for start in (0..r).step_by(PANEL) {
        let cols = PANEL.min(r - start);
        let (mut kx, mut mxs) = (kxp.get_mut(.., ..cols), mxp.get_mut(.., ..cols));
        let xp = xs.get(.., start..start + cols);
        symmetric_times_into(k, xp, kx.as_mut(), par, &mut scratch);
        let yp = y.get(.., start..start + cols);
        matmul(mxs.as_mut(), Accum::Replace, mx.as_ref(), yp, 1.0, par);
        residuals.extend((0..cols).map(|c| {
            let l = lambda[start + c];
            residual(kx.as_ref().col(c), mxs.as_ref().col(c), xp.col(c), l, norms)
        }));
    }
    RitzModes {
        lambda,
        x: xs,
        residual: residuals,
    }
}

/// The pencil the candidates are checked against, and how.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Check<'a> {
    pub k: SparseColMatRef<'a, usize, f64>,
    pub m: SparseColMatRef<'a, usize, f64>,
    pub norms: Norms,
    /// Largest residual a returned mode may have.
    pub tolerance: f64,
    pub par: Par,
}

impl Check<'_> {
    /// [`rayleigh_ritz`] with the candidates' θ when given, and with solves
    /// instead if any residual then misses the tolerance: the residual,
    /// formed with K and M, decides whether the iteration's θ were good
    /// enough.
    pub fn ritz_modes(
        &self,
        factor: &ShiftedFactor<'_>,
        x: MatRef<'_, f64>,
        theta: Option<&[f64]>,
    ) -> RitzModes {
        let modes = rayleigh_ritz(self, factor, x, theta);
        let missed = |r: &f64| r.is_nan() || *r > self.tolerance;
        if theta.is_some() && modes.residual.iter().any(missed) {
            rayleigh_ritz(self, factor, x, None)
        } else {
            modes
        }
    }
}

/// `max_j Σ_i |a_ij|`, an upper bound of ‖A‖₂ for symmetric A that, unlike
/// the Frobenius norm, does not grow with the model size.
pub(crate) fn norm_1(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.col_range(j).map(|p| a.val()[p].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Residual of the mode `(λ, x)` from `Kx` and `Mx` (see `RESOLVABLE` for
/// which measure applies).
fn residual(
    kx: ColRef<'_, f64>,
    mx: ColRef<'_, f64>,
    x: ColRef<'_, f64>,
    lambda: f64,
    norms: Norms,
) -> f64 {
    let (norm_k, norm_m) = (norms.k, norms.m);
    let r = kx - faer::Scale(lambda) * mx;
    let (nr, nk, nx) = (r.norm_l2(), kx.norm_l2(), x.norm_l2());
    if nk >= RESOLVABLE * norm_k * nx {
        nr / nk
    } else {
        nr / ((norm_k + lambda.abs() * norm_m) * nx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::factor::SymbolicPencil;
    use crate::solve::options::OrderingChoice;
    use faer::sparse::{SparseColMat, Triplet};

    /// Fixed–fixed chain of N masses 2 on N + 1 unit springs: λ_j = (2 − 2cos(jπ/(N+1)))/2,
    /// φ_j ∝ sin(ijπ/(N+1)); factored at SHIFT.
    const N: usize = 60;
    const MASS: f64 = 2.0;
    const SHIFT: f64 = -0.01;

    fn lambda(j: usize) -> f64 {
        let a = j as f64 * std::f64::consts::PI / (N + 1) as f64;
        (2.0 - 2.0 * a.cos()) / MASS
    }

    /// θ = 1/(λ − σ) of mode j.
    fn theta(j: usize) -> f64 {
        1.0 / (lambda(j) - SHIFT)
    }

    /// (φ_j + ε φ_{j+10})·(1 + 1e-3 j), φ M-normalised: off its mode by ε, and off unit
    /// M-norm as purified Lanczos vectors are (to first order).
    fn candidate(j: usize, eps: f64, i: usize) -> f64 {
        let phi = |j: usize| {
            let a = ((i + 1) * j) as f64 * std::f64::consts::PI / (N + 1) as f64;
            a.sin() * (2.0 / ((N + 1) as f64 * MASS)).sqrt()
        };
        (phi(j) + eps * phi(j + 10)) * (1.0 + 1e-3 * j as f64)
    }

    /// `f` with the chain's check, its factor and the candidates for modes 1 to 5.
    fn with_chain<R>(
        eps: f64,
        f: impl FnOnce(&Check<'_>, &ShiftedFactor<'_>, MatRef<'_, f64>) -> R,
    ) -> R {
        let mut tk = vec![];
        for i in 0..N {
            tk.push(Triplet::new(i, i, 2.0));
            if i + 1 < N {
                tk.push(Triplet::new(i, i + 1, -1.0));
                tk.push(Triplet::new(i + 1, i, -1.0));
            }
        }
        let tm: Vec<_> = (0..N).map(|i| Triplet::new(i, i, MASS)).collect();
        let k = SparseColMat::try_new_from_triplets(N, N, &tk).unwrap();
        let m = SparseColMat::try_new_from_triplets(N, N, &tm).unwrap();
        let pencil = SymbolicPencil::new(k.as_ref(), m.as_ref(), OrderingChoice::Amd, 0).unwrap();
        let factor = pencil
            .factor(k.as_ref(), m.as_ref(), SHIFT, Par::Seq)
            .unwrap();
        let check = Check {
            k: k.as_ref(),
            m: m.as_ref(),
            norms: Norms {
                k: norm_1(k.as_ref()),
                m: norm_1(m.as_ref()),
            },
            tolerance: 1e-8,
            par: Par::Seq,
        };
        let x = Mat::from_fn(N, 5, |i, j| candidate(j + 1, eps, i));
        f(&check, &factor, x.as_ref())
    }

    /// The projection from the candidates' θ is the solved one to first order: with
    /// candidates 1e-6 off their modes and off unit M-norm, both give λ to second order, and
    /// agree with each other.
    #[test]
    fn the_candidates_theta_give_the_solved_projection() {
        let eps = 1e-6;
        // a converged Ritz value: the candidate's Rayleigh quotient of (K − σM)⁻¹M
        let ritz = |j: usize| (theta(j) + eps * eps * theta(j + 10)) / (1.0 + eps * eps);
        let t: Vec<f64> = (1..=5).map(ritz).collect();
        let (given, solved) = with_chain(eps, |check, factor, x| {
            let given = rayleigh_ritz(check, factor, x, Some(&t));
            (given, rayleigh_ritz(check, factor, x, None))
        });
        for j in 0..5 {
            let exact = lambda(j + 1);
            let (a, b) = (given.lambda[j], solved.lambda[j]);
            assert!(
                (a - exact).abs() <= 1e-10 * exact,
                "mode {j}: {a} against {exact}"
            );
            assert!(
                (a - b).abs() <= 1e-11 * exact,
                "mode {j}: {a} against solved {b}"
            );
        }
    }

    /// θ the residuals refute (1e-6 off) are replaced by solving: the result is the exact
    /// spectrum, though the θ alone miss the tolerance.
    #[test]
    fn theta_that_miss_the_residual_tolerance_are_solved_again() {
        let wrong: Vec<f64> = (1..=5).map(|j| theta(j) * (1.0 + 1e-6)).collect();
        let (given, checked) = with_chain(0.0, |check, factor, x| {
            let given = rayleigh_ritz(check, factor, x, Some(&wrong));
            (given, check.ritz_modes(factor, x, Some(&wrong)))
        });
        assert!(
            given.residual.iter().all(|&r| r > 1e-8),
            "{:?}",
            given.residual
        );
        for j in 0..5 {
            let exact = lambda(j + 1);
            let l = checked.lambda[j];
            assert!(
                (l - exact).abs() <= 1e-12 * exact,
                "mode {j}: {l} against {exact}"
            );
            assert!(
                checked.residual[j] <= 1e-12,
                "mode {j}: {}",
                checked.residual[j]
            );
        }
    }
}
