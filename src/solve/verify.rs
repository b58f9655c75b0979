//! Final Rayleigh–Ritz and the residual measure with the true K and M.
//!
//! The candidates (purified Lanczos vectors or dense eigenvectors) are
//! re-projected once more so that the returned vectors are M-orthonormal to
//! working precision, eigenvalues are Rayleigh quotients (error quadratic in
//! the vector error) and any mixing inside a cluster is resolved. Nearly dependent candidate directions are
//! dropped here, so a duplicate can never be returned twice.

use faer::linalg::matmul::matmul;
use faer::sparse::SparseColMatRef;
use faer::{Accum, Mat, MatRef, Par, Side};

use super::block_product::{symmetric_times_into, PanelScratch};
use super::factor::ShiftedFactor;
use super::panels::PANEL;

/// A mode is judged by ‖Kφ − λMφ‖/‖Kφ‖ when ‖Kφ‖ is at least this fraction
/// of ‖K‖₁‖φ‖, i.e. when ‖Kφ‖ stands ≥ 10⁶ above the rounding noise
/// `ε‖K‖‖φ‖` of a product with K; below (rigid-body modes, the lowest modes
/// of very slender beams) the relative residual measures noise and the
/// normwise backward error is used instead.
const RESOLVABLE: f64 = 1e-6;

/// Modes of the pencil restricted to a candidate subspace.
#[derive(Debug)]
pub(crate) struct RitzModes {
    pub lambda: Vec<f64>,
    pub x: Mat<f64>,
    pub kx: Mat<f64>,
    pub mx: Mat<f64>,
}

/// Rayleigh–Ritz on the span of `x`, eigenvalues ascending.
///
/// Done in the shift-inverted form — `Xᵀ M (K − σM)⁻¹ M X s = θ XᵀMX s`,
/// λ = σ + 1/θ — rather than with `XᵀKX`: on badly scaled models (slender
/// beams with rotational DOFs) `Kx` for a smooth mode suffers cancellation of
/// order ε·k_ii/λ per entry, which limited λ₁ of a 400-element cantilever
/// to ~1e-7, while the backward-stable solve keeps θ accurate to working
/// precision (notes §2.3). Costs one solve per candidate, a panel of
/// candidates at a time (the solved block is not kept). `K` is only used to
/// report the residuals.
pub(crate) fn rayleigh_ritz(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    factor: &ShiftedFactor<'_>,
    x: MatRef<'_, f64>,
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
    let gm = sym(x.transpose() * &mx);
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
    let mut xs = Mat::zeros(n, y.ncols());
    let mut mxs = Mat::zeros(n, y.ncols());
    if y.ncols() > 0 {
        matmul(xs.as_mut(), Accum::Replace, x, y.as_ref(), 1.0, par);
        matmul(
            mxs.as_mut(),
            Accum::Replace,
            mx.as_ref(),
            y.as_ref(),
            1.0,
            par,
        );
    }
    drop(mx);
    let mut kx = Mat::zeros(n, xs.ncols());
    symmetric_times_into(k, xs.as_ref(), kx.as_mut(), par, &mut scratch);
    RitzModes {
        lambda: order
            .iter()
            .map(|&i| factor.shift() + 1.0 / theta[i])
            .collect(),
        kx,
        x: xs,
        mx: mxs,
    }
}

/// `max_j Σ_i |a_ij|`, an upper bound of ‖A‖₂ for symmetric A that, unlike
/// the Frobenius norm, does not grow with the model size.
pub(crate) fn norm_1(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.col_range(j).map(|p| a.val()[p].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Residual of mode `j` (see `RESOLVABLE` for which measure applies).
pub(crate) fn residual(modes: &RitzModes, j: usize, norm_k: f64, norm_m: f64) -> f64 {
    let lambda = modes.lambda[j];
    let r = modes.kx.col(j) - faer::Scale(lambda) * modes.mx.col(j);
    let (nr, nk, nx) = (
        r.norm_l2(),
        modes.kx.col(j).norm_l2(),
        modes.x.col(j).norm_l2(),
    );
    if nk >= RESOLVABLE * norm_k * nx {
        nr / nk
    } else {
        nr / ((norm_k + lambda.abs() * norm_m) * nx)
    }
}
