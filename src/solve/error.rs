//! Errors of the modal solver.
//!
//! Every failure mode that a caller can act on has its own variant with the
//! data needed to explain it to a user (for example the *original* DOF index
//! of a singular pivot, so the CLI can name the unrestrained node and
//! direction).

/// Why [`solve_modes`](super::solve_modes) could not deliver a verified result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// The input matrices or options are inconsistent (shapes, patterns, bounds).
    #[error("invalid input: {0}")]
    InvalidInput(String),

    /// `K − σM` has a zero (or, where positive definiteness was expected, a
    /// non-positive) pivot.
    ///
    /// `dof` is the index in the caller's numbering (the fill-reducing
    /// permutation is undone). With the default negative shift this means the
    /// pencil itself is singular: a DOF (or mechanism) without stiffness *and*
    /// without mass, typically a missing restraint on a massless DOF. With a
    /// user-given shift it can also mean the shift hits an eigenvalue.
    #[error(
        "K - sigma*M is singular at dof {dof} (sigma = {shift:e}, scaled pivot = {pivot:e}); \
         the DOF (or a mechanism through it) has neither stiffness nor mass"
    )]
    Singular {
        /// DOF in the caller's (unpermuted) numbering.
        dof: usize,
        /// Shift σ of the failing factorization.
        shift: f64,
        /// The offending pivot of the Jacobi-scaled matrix (unit diagonal).
        pivot: f64,
    },

    /// METIS or faer refused the ordering/symbolic analysis.
    #[error("ordering/symbolic analysis failed: {0}")]
    Ordering(String),

    /// Lanczos did not converge the wanted modes within the iteration budget.
    #[error(
        "Lanczos did not converge: {converged} of {wanted} modes after {iterations} block steps"
    )]
    NotConverged {
        /// Modes converged so far.
        converged: usize,
        /// Modes wanted.
        wanted: usize,
        /// Block Lanczos steps taken.
        iterations: usize,
    },

    /// The caller's cancel flag was set (Ctrl-C in the REPL).
    #[error("interrupted after {iterations} Lanczos block steps")]
    Interrupted {
        /// Block Lanczos steps taken.
        iterations: usize,
    },

    /// A returned mode failed the final residual check with the true K and M.
    #[error("mode {mode} (lambda = {eigenvalue:e}) failed the residual check: {residual:e} > {tolerance:e}")]
    ResidualCheck {
        /// Index of the mode in the ascending list.
        mode: usize,
        /// Its eigenvalue λ = ω².
        eigenvalue: f64,
        /// Its residual (see [`ModalSolution::residuals`](super::ModalSolution::residuals)).
        residual: f64,
        /// The tolerance it had to meet.
        tolerance: f64,
    },

    /// The Sturm sequence count disagrees with the modes found and the
    /// disagreement could not be repaired.
    #[error("Sturm check failed at sigma = {shift:e}: {expected} eigenvalues expected below, {found} found")]
    SturmMismatch {
        /// Shift of the count.
        shift: f64,
        /// Eigenvalues below `shift` by inertia.
        expected: usize,
        /// Modes found below `shift`.
        found: usize,
    },
}
