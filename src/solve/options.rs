//! User-facing knobs of the modal solver.

use faer::Par;

/// Fill-reducing ordering for the sparse LDLᵀ factorization.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OrderingChoice {
    /// AMD below [`ModalOptions::metis_min_dofs`] DOFs; above, both AMD and
    /// METIS (each on the graph of grid points) are analysed symbolically
    /// and the one with the smaller factor wins (symbolic analysis is cheap next to the numeric factorizations,
    /// and which one wins depends on whether the model is beam-, shell- or
    /// solid-like).
    #[default]
    Auto,
    /// faer's approximate minimum degree.
    Amd,
    /// METIS nested dissection (`METIS_NodeND`).
    Metis,
}

/// Options of [`solve_modes`](super::solve_modes).
///
/// The selection mirrors Nastran `EIGRL`: the result is the lowest
/// `count` eigenvalues λ = ω² inside `range` (both optional, at least one of
/// `count` or an upper bound must be given).
#[derive(Debug, Clone)]
pub struct ModalOptions {
    /// Number of modes wanted (the lowest ones in `range`). `None` means all
    /// modes in `range` (then an upper bound is required). A degenerate
    /// cluster straddling the `count` boundary is returned whole, so the
    /// result can be longer than `count`; the Sturm check always refers to
    /// the returned set.
    pub count: Option<usize>,
    /// Eigenvalue bounds (λ₁, λ₂) = ((2πf₁)², (2πf₂)²); a lower bound ≤ 0 is
    /// treated as "none" so that rigid-body modes (λ ≈ 0, possibly computed
    /// as tiny negative numbers) are included.
    pub range: (Option<f64>, Option<f64>),
    /// Operator shift σ of the shift-invert Lanczos. `None` selects it
    /// automatically (see [`solve_modes`](super::solve_modes)). A given shift is
    /// used exactly (no perturbation); it must lie below the wanted modes.
    pub shift: Option<f64>,
    /// Lanczos convergence: Ritz residual ‖Ay − θy‖_M ≤ tolerance·|θ| (default 1e-9; docs/performance.md).
    pub tolerance: f64,
    /// Final check: every returned mode must have a residual (see
    /// [`ModalSolution::residuals`](super::ModalSolution::residuals)) below this.
    pub residual_tolerance: f64,
    /// Budget of block Lanczos steps over the whole solve.
    pub max_iterations: usize,
    /// Block size of the Lanczos (≥ 1). Blocks find degenerate pairs/triples
    /// directly; larger multiplicities are completed by the Sturm-driven restart.
    pub block_size: usize,
    /// Bytes the Lanczos basis (with its M-images) may take when it grows
    /// beyond its least size, max(2k, k + 4 blocks, 8 blocks) columns for the
    /// k modes still to find, up to max(2n, n + 8 blocks) for n modes in all
    /// (fewer operator applications); default 1 GiB.
    pub basis_memory: usize,
    /// Problems with at most this many DOFs are solved densely.
    pub dense_threshold: usize,
    /// Fill-reducing ordering.
    pub ordering: OrderingChoice,
    /// DOF count from which `Auto` considers METIS.
    pub metis_min_dofs: usize,
    /// A pivot of the Jacobi-scaled `K − σM` (unit diagonal) with magnitude
    /// at or below this is treated as singular (the analogue of Nastran's
    /// `MAXRATIO` = 1/`pivot_tolerance`). Slender beams legitimately reach
    /// 1e-13, hence the small default.
    pub pivot_tolerance: f64,
    /// Relative gap used to place the Sturm cut above the highest returned λ
    /// and to decide which eigenvalues form one cluster.
    pub cluster_tolerance: f64,
    /// Parallelism for factorizations, solves and GEMMs.
    pub par: Par,
    /// Set by the caller to stop the solve (checked after every Lanczos block step).
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for ModalOptions {
    fn default() -> Self {
        Self {
            count: Some(10),
            range: (None, None),
            shift: None,
            tolerance: 1e-9,
            residual_tolerance: 1e-8,
            max_iterations: 2000,
            block_size: 6,
            basis_memory: 1 << 30,
            dense_threshold: 200,
            ordering: OrderingChoice::Auto,
            metis_min_dofs: 10_000,
            pivot_tolerance: 1e-14,
            cluster_tolerance: 1e-6,
            par: Par::Seq,
            cancel: None,
        }
    }
}
