//! Sparse generalized symmetric eigen-solver `Kφ = λMφ` for modal analysis.
//!
//! # Algorithm
//!
//! 1. **Analysis** ([`SymbolicPencil`]): union pattern of K and M,
//!    fill-reducing ordering (AMD or METIS nested dissection), faer's
//!    symbolic Cholesky — once, reused by every factorization below and by
//!    later solves with the same patterns.
//! 2. **Spectral transformation** (Ericsson & Ruhe 1980): factor
//!    `K − σM = LDLᵀ` (Jacobi-scaled, see [`factor`](self)) at a shift σ below
//!    the wanted modes — by default slightly negative so rigid-body modes
//!    (λ = 0) are regular — and iterate with `A = (K − σM)⁻¹M`.
//! 3. **Block Lanczos in the M-inner product** with full CGS2
//!    re-orthogonalisation (GEMM-bound), thick restart and locking
//!    (Grimes, Lewis & Simon 1994; Wu & Simon 2000; Parlett 1998), convergence
//!    by the Ritz residual estimate, purification of the converged vectors.
//!    Models with at most [`ModalOptions::dense_threshold`] DOFs use a dense
//!    decomposition of the same transformed problem instead.
//! 4. **Rayleigh–Ritz with K and M** on the converged vectors.
//! 5. **Sturm check**: LDLᵀ of `K − σ_cut M` at a cut just above the highest
//!    returned λ (and at the range bounds); its negative pivots count the
//!    eigenvalues below (Sylvester). Missing modes — typically members of a
//!    cluster larger than the block — trigger a deflated restart from a new
//!    random block until the counts agree.
//! 6. **Residual check** with the true K and M on every returned mode;
//!    failing it is an error, never a silent result.
//!
//! References: T. Ericsson, A. Ruhe, *The spectral transformation Lanczos
//! method for the numerical solution of large sparse generalized symmetric
//! eigenvalue problems*, Math. Comp. 35 (1980); R. Grimes, J. Lewis,
//! H. Simon, *A shifted block Lanczos algorithm for solving sparse symmetric
//! generalized eigenproblems*, SIAM J. Matrix Anal. Appl. 15 (1994);
//! B. Parlett, *The Symmetric Eigenvalue Problem*, SIAM 1998; K. Wu,
//! H. Simon, *Thick-restart Lanczos method for large symmetric eigenvalue
//! problems*, SIAM J. Matrix Anal. Appl. 22 (2000); A. Stathopoulos, K. Wu,
//! *A block orthogonalization procedure with constant synchronization
//! requirements*, SIAM J. Sci. Comput. 23 (2002).

mod block_product;
pub mod component_modes;
mod dense;
mod error;
mod factor;
pub mod frf;
mod lanczos;
mod modal;
pub mod normal_modes;
mod options;
mod ordering;
mod ortho;
mod panels;
pub mod periodic;
pub mod static_solve;
mod supernodal_solve;
pub mod sweep;
pub mod transient;
mod verify;
mod workspace;

pub use error::ModalError;
pub use factor::SymbolicPencil;
pub use modal::{
    solve_modes, solve_modes_with, ModalPhase, ModalProgress, ModalSolution, ModalStats,
    PhaseSeconds, SturmCheck,
};
pub use options::{ModalOptions, OrderingChoice};
pub use ordering::OrderingKind;
