//! Dense fallback for small models.
//!
//! Below a few hundred DOFs a full eigen-decomposition is cheaper and
//! simpler than any Krylov method. Singular M rules out the usual
//! `M^{-1/2}KM^{-1/2}` reduction, so the same spectral transformation as the
//! sparse path is used: with `C = K − σM = LLᵀ` (σ < 0, positive definite),
//! `L⁻¹ M L⁻ᵀ u = θu` has θ = 1/(λ − σ) ≥ 0, massless directions give θ = 0
//! (infinite λ) and are discarded, and `x = L⁻ᵀu/√θ` is M-normalised.

use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::SparseColMatRef;
use faer::{Mat, Par, Side};

use super::error::ModalError;

/// θ below this fraction of the largest θ counts as an infinite eigenvalue.
const INFINITE: f64 = 1e-13;

/// All finite modes of `(K, M)`: eigenvectors (ascending λ) and their θ;
/// the caller recomputes λ by Rayleigh–Ritz.
pub(crate) fn dense_modes(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    shift: f64,
    par: Par,
) -> Result<(Mat<f64>, Vec<f64>), ModalError> {
    let (kd, md) = (k.to_dense(), m.to_dense());
    let n = kd.nrows();
    let c = &kd - faer::Scale(shift) * &md;
    let llt = c.llt(Side::Lower).map_err(|e| {
        let faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } = e;
        ModalError::Singular {
            dof: index,
            shift,
            pivot: 0.0,
        }
    })?;
    let l = llt.L();
    let mut s = md.clone();
    solve_lower_triangular_in_place(l, s.as_mut(), par);
    let mut s = s.transpose().to_owned();
    solve_lower_triangular_in_place(l, s.as_mut(), par);
    let s = Mat::from_fn(n, n, |i, j| 0.5 * (s[(i, j)] + s[(j, i)]));
    let e = s.self_adjoint_eigen(Side::Lower).map_err(|e| {
        ModalError::InvalidInput(format!("dense eigen-decomposition failed: {e:?}"))
    })?;
    let theta = e.S().column_vector();
    let tmax = (0..n).map(|i| theta[i]).fold(0.0, f64::max);
    // ascending θ; largest θ = lowest λ comes last
    let finite: Vec<usize> = (0..n)
        .rev()
        .filter(|&i| theta[i] > INFINITE * tmax)
        .collect();
    let mut x = Mat::from_fn(n, finite.len(), |r, c| {
        e.U()[(r, finite[c])] / theta[finite[c]].sqrt()
    });
    solve_upper_triangular_in_place(l.transpose(), x.as_mut(), par);
    Ok((x, finite.iter().map(|&i| theta[i]).collect()))
}
