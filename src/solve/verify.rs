//! Final Rayleigh–Ritz and the residual measure with the true K and M.
//!
//! The candidates (purified Lanczos vectors or dense eigenvectors) are
//! re-projected once more so that the returned vectors are M-orthonormal to
//! working precision, eigenvalues are Rayleigh quotients (error quadratic in
//! the vector error) and any mixing inside a cluster is resolved. Nearly dependent candidate directions are
//! dropped here, so a duplicate can never be returned twice.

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
/// precision (notes §2.3). Costs one solve per candidate. `K` is only used to
/// report the residuals. The solves and the residual products go a panel of
/// modes at a time: of the n-row blocks only `x`, `Mx` and the Ritz vectors
/// are held whole.
pub(crate) fn rayleigh_ritz(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    factor: &ShiftedFactor<'_>,
    x: MatRef<'_, f64>,
    norms: Norms,
    par: Par,
) -> RitzModes {
    let (n, c) = (x.nrows(), x.ncols());
    let mut scratch = PanelScratch::default();
    let mut mx = Mat::zeros(n, c);
    symmetric_times_into(m, x, mx.as_mut(), par, &mut scratch);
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
    drop(w);
    let sym = |g: Mat<f64>| Mat::from_fn(c, c, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
    let gm = sym(transpose_times(x, mx.as_ref(), par));
    let h = sym(h);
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
