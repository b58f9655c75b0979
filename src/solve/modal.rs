//! The modal driver: shift selection, Sturm bounds, Lanczos or dense
//! solve, Rayleigh–Ritz, Sturm verification with deflated restarts, final
//! residual check.

use std::time::Instant;

use faer::sparse::{SparseColMat, SparseColMatRef};
use faer::Mat;

use super::block_product::without_zeros;
use super::dense::dense_modes;
use super::error::ModalError;
use super::factor::{ShiftedFactor, SymbolicPencil};
use super::lanczos::{BlockLanczos, ShiftInvert, Stop, SCALE_GAP};
use super::options::ModalOptions;
use super::ordering::OrderingKind;
use super::ortho::{diagonal_of, Mass};
use super::verify::{norm_1, Check, Norms, RitzModes};

/// Default negative shift σ = −`DEFAULT_SHIFT`·ρ, ρ = tr K / tr M.
///
/// ρ is a mass-weighted mean of the spectrum (for M = I it *is* the mean
/// eigenvalue), so ρ·1e-10 lies far below the first elastic eigenvalue of
/// any realistic model (booms: λ₁/ρ ≈ 1e-9…1e-12 only for extremely slender
/// ones) — the wanted θ = 1/(λ − σ) are then as well separated as with σ = 0
/// — while `K − σM` stays positive definite with scaled pivots ≳ 1e-10 for
/// rigid-body modes, four orders above [`ModalOptions::pivot_tolerance`].
const DEFAULT_SHIFT: f64 = 1e-10;

/// If the default shift gives a tiny pivot the factorization is retried once
/// with a shift this many times larger: a pivot that only reflected a too
/// small shift grows with it, one of a singular pencil (no stiffness and no
/// mass) does not, which then is reported as [`ModalError::Singular`].
const SHIFT_RETRY: f64 = 1e3;

/// After the modes at the default shift are locked, the operator moves to
/// σ = −`RESHIFT`·λ̂ (λ̂ the lowest unlocked Ritz value): far enough below
/// λ̂ for a well-conditioned operator, close enough for θ separation.
const RESHIFT: f64 = 0.1;

/// Number of Sturm-driven restarts before giving up.
const MAX_STURM_ROUNDS: usize = 12;

/// What the solver is doing (for a progress bar).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModalPhase {
    /// Ordering and symbolic factorization.
    Analysis,
    /// A numeric factorization of `K − σM`.
    Factorization,
    /// A block Lanczos step.
    Lanczos,
    /// Dense eigen-decomposition (small models).
    Dense,
    /// Sturm sequence count at a cut.
    Sturm,
    /// Rayleigh–Ritz and residual check with K and M.
    Verification,
}

/// Progress report passed to the callback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModalProgress {
    /// Current phase.
    pub phase: ModalPhase,
    /// Block Lanczos steps so far.
    pub iteration: usize,
    /// Modes converged so far.
    pub converged: usize,
    /// Modes currently wanted (grows if the Sturm check finds missing modes).
    pub wanted: usize,
}

/// Sturm sequence verification of the returned set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SturmCheck {
    /// Upper cut σ_cut (just above the highest returned λ, or the range's
    /// upper bound).
    pub shift: f64,
    /// Eigenvalues in [lower bound, σ_cut) by inertia of `K − σM` (negative
    /// pivots at σ_cut minus those at the lower bound).
    pub expected: usize,
    /// Returned modes in that interval; equal to `expected` on success.
    pub found: usize,
}

/// Wall-clock seconds per phase.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseSeconds {
    /// Ordering and symbolic analysis.
    pub analysis: f64,
    /// Numeric factorizations for the operator and the range bounds.
    pub factorization: f64,
    /// Lanczos iteration (or dense eigen-decomposition).
    pub lanczos: f64,
    /// Factorizations at Sturm cuts.
    pub sturm: f64,
    /// Rayleigh–Ritz and residuals.
    pub verification: f64,
    /// Everything.
    pub total: f64,
}

/// Work counters of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalStats {
    /// Numeric LDLᵀ factorizations.
    pub factorizations: usize,
    /// Columns passed through `(K − σM)⁻¹M`.
    pub operator_applications: usize,
    /// Block Lanczos steps.
    pub lanczos_steps: usize,
    /// Thick, scale-gap and Sturm-driven restarts.
    pub restarts: usize,
    /// Stored entries of one factor (see [`SymbolicPencil::factor_entries`]).
    pub factor_nnz: usize,
    /// Ordering used.
    pub ordering: OrderingKind,
    /// Operator shift σ.
    pub shift: f64,
    /// Whether the dense fallback was used.
    pub dense: bool,
    /// Time per phase.
    pub seconds: PhaseSeconds,
}

/// Verified modes, ascending.
#[derive(Debug, Clone)]
pub struct ModalSolution {
    /// λ = ω² ascending; rigid-body modes come out as |λ| ≈ 0 (possibly
    /// tiny negative numbers).
    pub eigenvalues: Vec<f64>,
    /// n × modes, M-orthonormal (φᵢᵀMφⱼ = δᵢⱼ, unit generalised mass).
    pub vectors: Mat<f64>,
    /// Per mode: ‖Kφ − λMφ‖₂/‖Kφ‖₂ where ‖Kφ‖₂ ≥ 1e-6‖K‖₁‖φ‖₂ (resolvable
    /// above rounding noise); otherwise (rigid-body modes, λ ≈ 0) the
    /// normwise backward error ‖Kφ − λMφ‖₂ / ((‖K‖₁ + |λ|‖M‖₁)‖φ‖₂).
    pub residuals: Vec<f64>,
    /// The Sturm check that verified completeness.
    pub sturm: SturmCheck,
    /// Work counters and timings.
    pub stats: ModalStats,
}

/// Lowest modes of `K φ = λ M φ` (see [`ModalOptions`] for the selection).
///
/// `K` and `M` are stored with both triangles, constraints eliminated; `M`
/// positive semidefinite (lumped, consistent, massless DOFs allowed), `K`
/// positive semidefinite. The symbolic analysis is done here; to reuse it
/// across value changes call [`SymbolicPencil::new`] once and
/// [`solve_modes_with`].
///
/// Shift rule without [`ModalOptions::shift`]: the range's lower bound when
/// eigenvalues lie below it (the factorization of its Sturm count is
/// reused); else σ = 0 if K is positive definite; else (free structures)
/// σ = −1e-10·tr K/tr M, so rigid-body modes come out as λ ≈ 0, followed —
/// once they are locked — by a re-factorization at σ = −0.1·λ̂ (λ̂ the lowest
/// remaining Ritz value), because at the tiny shift the other modes could
/// only reach a relative residual of about ε‖K − σM‖/|σ|.
pub fn solve_modes(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    opts: &ModalOptions,
    progress: &dyn Fn(ModalProgress),
) -> Result<ModalSolution, ModalError> {
    progress(ModalProgress {
        phase: ModalPhase::Analysis,
        iteration: 0,
        converged: 0,
        wanted: 0,
    });
    let pencil = SymbolicPencil::new(k.as_ref(), m.as_ref(), opts.ordering, opts.metis_min_dofs)?;
    solve_modes_with(&pencil, k, m, opts, progress)
}

/// [`solve_modes`] with a prepared (possibly reused) symbolic analysis; `k`
/// and `m` must have the patterns it was built from.
pub fn solve_modes_with(
    pencil: &SymbolicPencil,
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    opts: &ModalOptions,
    progress: &dyn Fn(ModalProgress),
) -> Result<ModalSolution, ModalError> {
    let start = Instant::now();
    pencil.check_patterns(k.as_ref(), m.as_ref())?;
    let diagonal = diagonal_of(m.as_ref());
    let mass_products = MassProducts {
        pruned: diagonal
            .is_none()
            .then(|| without_zeros(m.as_ref()))
            .flatten(),
        diagonal,
    };
    let mut solver = Solver::new(
        pencil,
        k.as_ref(),
        m.as_ref(),
        &mass_products,
        opts,
        progress,
    )?;
    let mut solution = solver.run()?;
    solution.stats.seconds.analysis = pencil.seconds();
    solution.stats.seconds.total = start.elapsed().as_secs_f64() + pencil.seconds();
    Ok(solution)
}

/// Where the candidate modes come from.
enum Engine<'a> {
    Dense((Mat<f64>, ShiftedFactor<'a>)),
    Lanczos(Box<BlockLanczos<'a>>),
}

/// M for the products of the iteration (the factorizations need the
/// patterns the symbolic analysis was made for): a diagonal M as its
/// diagonal ([`Mass::diagonal`]), otherwise M without its stored zeros when
/// it has many ([`without_zeros`]; two thirds of a consistent solid mass).
/// K is multiplied only in the verification, a few panels of modes, and is
/// not copied: a shell K is a third zeros, and its copy without them held
/// 1.9 GB at 3M DOFs.
struct MassProducts {
    pruned: Option<SparseColMat<usize, f64>>,
    diagonal: Option<Vec<f64>>,
}

struct Solver<'a> {
    pencil: &'a SymbolicPencil,
    k: SparseColMatRef<'a, usize, f64>,
    m: SparseColMatRef<'a, usize, f64>,
    mass_products: &'a MassProducts,
    opts: &'a ModalOptions,
    progress: &'a dyn Fn(ModalProgress),
    rho: f64,
    stats: ModalStats,
}

impl<'a> Solver<'a> {
    /// K and M for products.
    fn products(
        &self,
    ) -> (
        SparseColMatRef<'a, usize, f64>,
        SparseColMatRef<'a, usize, f64>,
    ) {
        let m = self
            .mass_products
            .pruned
            .as_ref()
            .map_or(self.m, |p| p.as_ref());
        (self.k, m)
    }

    fn new(
        pencil: &'a SymbolicPencil,
        k: SparseColMatRef<'a, usize, f64>,
        m: SparseColMatRef<'a, usize, f64>,
        mass_products: &'a MassProducts,
        opts: &'a ModalOptions,
        progress: &'a dyn Fn(ModalProgress),
    ) -> Result<Self, ModalError> {
        validate(opts)?;
        let (mut tr_k, mut tr_m) = (0.0, 0.0);
        for j in 0..k.ncols() {
            let diag = |a: SparseColMatRef<'_, usize, f64>| {
                a.col_range(j)
                    .zip(a.row_idx_of_col_raw(j))
                    .filter(|&(_, &i)| i == j)
                    .map(|(p, _)| a.val()[p])
                    .sum::<f64>()
            };
            let (kj, mj) = (diag(k), diag(m));
            if kj < 0.0 || mj < 0.0 || !kj.is_finite() || !mj.is_finite() {
                return Err(ModalError::InvalidInput(format!(
                    "dof {j}: diagonal K = {kj:e}, M = {mj:e}; both must be finite and >= 0"
                )));
            }
            tr_k += kj;
            tr_m += mj;
        }
        if tr_m <= 0.0 {
            return Err(ModalError::InvalidInput(
                "M has no mass (zero trace)".into(),
            ));
        }
        let rho = if tr_k > 0.0 { tr_k / tr_m } else { 1.0 };
        let stats = ModalStats {
            factorizations: 0,
            operator_applications: 0,
            lanczos_steps: 0,
            restarts: 0,
            factor_nnz: pencil.factor_entries(),
            ordering: pencil.ordering(),
            shift: 0.0,
            dense: pencil.n() <= opts.dense_threshold,
            seconds: PhaseSeconds::default(),
        };
        Ok(Self {
            pencil,
            k,
            m,
            mass_products,
            opts,
            progress,
            rho,
            stats,
        })
    }

    fn report(&self, phase: ModalPhase, converged: usize, wanted: usize) {
        (self.progress)(ModalProgress {
            phase,
            iteration: self.stats.lanczos_steps,
            converged,
            wanted,
        });
    }

    fn factor(&mut self, shift: f64, sturm: bool) -> Result<ShiftedFactor<'a>, ModalError> {
        self.factor_into(shift, sturm, Vec::new())
    }

    /// [`Self::factor`] into the storage of a factor no longer needed.
    fn factor_into(
        &mut self,
        shift: f64,
        sturm: bool,
        buffer: Vec<f64>,
    ) -> Result<ShiftedFactor<'a>, ModalError> {
        self.report(
            if sturm {
                ModalPhase::Sturm
            } else {
                ModalPhase::Factorization
            },
            0,
            0,
        );
        let t = Instant::now();
        let f = self
            .pencil
            .factor_into(self.k, self.m, shift, self.opts.par, buffer);
        self.stats.factorizations += 1;
        let dt = t.elapsed().as_secs_f64();
        if sturm {
            self.stats.seconds.sturm += dt;
        } else {
            self.stats.seconds.factorization += dt;
        }
        f
    }

    /// Factor at a shift that must give a positive definite matrix.
    fn factor_definite(&mut self, shift: f64) -> Result<ShiftedFactor<'a>, ModalError> {
        let f = self.factor(shift, false)?;
        let (pivot, dof) = f.min_pivot();
        if pivot <= self.opts.pivot_tolerance {
            return Err(ModalError::Singular { dof, shift, pivot });
        }
        Ok(f)
    }

    /// The default operator shift: σ = 0 when K itself is positive definite
    /// (supported structures), otherwise the small negative shift with its
    /// singularity retry.
    ///
    /// σ = 0 first because forming `K − σM` rounds every entry at ε|kᵢⱼ|;
    /// on slender beams (ρ/λ₁ ≈ 1e11) that alone moves λ₁ by ~5e-6
    /// (measured on the 400-element cantilever: 4.8e-6 at any σ ≠ 0, 3e-12
    /// at σ = 0). A free structure fails this attempt (tiny pivot), costing one
    /// extra factorization.
    fn default_operator(&mut self) -> Result<ShiftedFactor<'a>, ModalError> {
        if let Ok(f) = self.factor_definite(0.0) {
            return Ok(f);
        }
        let sigma = -DEFAULT_SHIFT * self.rho;
        match self.factor_definite(sigma) {
            Err(ModalError::Singular { .. }) => self.factor_definite(sigma * SHIFT_RETRY),
            other => other,
        }
    }

    /// Inertia at `shift`, nudged upwards if the shift (numerically) hits an
    /// eigenvalue; returns the count and the factor with the shift used.
    fn sturm_count(
        &mut self,
        shift: f64,
        cut: bool,
    ) -> Result<(usize, ShiftedFactor<'a>), ModalError> {
        self.sturm_count_into(shift, cut, Vec::new())
    }

    /// [`Self::sturm_count`] factoring into `buffer`
    /// ([`SymbolicPencil::factor_into`]).
    fn sturm_count_into(
        &mut self,
        shift: f64,
        cut: bool,
        mut buffer: Vec<f64>,
    ) -> Result<(usize, ShiftedFactor<'a>), ModalError> {
        let step = 1e-9 * shift.abs().max(1e-12 * self.rho);
        let mut last = None;
        for attempt in 0..4 {
            let s = shift + step * attempt as f64;
            match self.factor_into(s, cut, std::mem::take(&mut buffer)) {
                Ok(f) if f.min_abs_pivot().0.abs() > self.opts.pivot_tolerance => {
                    return Ok((f.negative_pivots(), f))
                }
                Ok(f) => {
                    let (pivot, dof) = f.min_abs_pivot();
                    last = Some(ModalError::Singular {
                        dof,
                        shift: s,
                        pivot,
                    });
                    buffer = f.into_values();
                }
                Err(e) => last = Some(e),
            }
        }
        Err(last.unwrap_or(ModalError::InvalidInput("no Sturm count".into())))
    }

    fn run(&mut self) -> Result<ModalSolution, ModalError> {
        let opts = self.opts;
        let lo = opts.range.0.filter(|&v| v > 0.0);
        let hi = opts.range.1;
        let lower = lo.map(|l| self.sturm_count(l, false)).transpose()?;
        let nu_lo = lower.as_ref().map_or(0, |(c, _)| *c);
        let upper = hi
            .map(|h| self.sturm_count(h, false).map(|(c, f)| (c, f.shift())))
            .transpose()?;
        let needed = upper.map(|(c, _)| c.saturating_sub(nu_lo));
        if let (Some(0), Some((_, h))) = (needed, upper) {
            return Ok(self.empty(h));
        }
        let want0 = match (opts.count, needed) {
            (Some(c), Some(nd)) => c.min(nd),
            (Some(c), None) => c,
            (None, Some(nd)) => nd,
            (None, None) => unreachable!("validated"),
        };
        let limited = opts.count.is_some_and(|c| needed.is_none_or(|nd| c < nd));
        let lo_eff = lower.as_ref().map(|(_, f)| f.shift());

        let operator = if self.stats.dense {
            self.default_operator()?
        } else if let Some(s) = opts.shift {
            let f = self.factor(s, false)?;
            let (pivot, dof) = f.min_abs_pivot();
            if pivot.abs() <= opts.pivot_tolerance {
                return Err(ModalError::Singular {
                    dof,
                    shift: s,
                    pivot,
                });
            }
            if f.negative_pivots() != nu_lo {
                return Err(ModalError::InvalidInput(format!(
                    "shift {s:e} has {} eigenvalues below it, {nu_lo} expected: the shift must lie below the wanted modes",
                    f.negative_pivots()
                )));
            }
            f
        } else if nu_lo > 0 {
            lower.map(|(_, f)| f).expect("lower bound factor")
        } else {
            self.default_operator()?
        };
        self.stats.shift = operator.shift();

        let t_iter = Instant::now();
        let mass = Mass {
            m: self.products().1,
            diagonal: self.mass_products.diagonal.as_deref(),
            par: opts.par,
        };
        let mut engine = if self.stats.dense {
            self.report(ModalPhase::Dense, 0, want0);
            let (x, theta) = dense_modes(self.k, self.m, operator.shift(), opts.par)?;
            // same two-stage shift as the Lanczos path: modes far below the
            // rest (rigid-body modes) are resolved at the tiny shift, the
            // others need a shift of their own scale (see BlockLanczos::converge)
            let gap = (1..theta.len()).find(|&i| theta[i - 1] > SCALE_GAP * theta[i]);
            let target = gap.map(|g| -RESHIFT * (operator.shift() + 1.0 / theta[g]));
            match target {
                Some(t) if t < operator.shift() => {
                    let f = self.factor_definite(t)?;
                    let (x, _) = dense_modes(self.k, self.m, t, opts.par)?;
                    self.stats.shift = t;
                    Engine::Dense((x, f))
                }
                _ => Engine::Dense((x, operator)),
            }
        } else {
            Engine::Lanczos(Box::new(BlockLanczos::new(
                ShiftInvert::new(operator, mass),
                opts.block_size,
                opts.tolerance,
                opts.basis_memory,
            )))
        };
        let default_shift = opts.shift.is_none() && nu_lo == 0 && self.stats.shift < 0.0;
        self.stats.seconds.lanczos += t_iter.elapsed().as_secs_f64();

        let norms = Norms {
            k: norm_1(self.k),
            m: norm_1(self.m),
        };
        let ct = opts.cluster_tolerance;
        let slack = |v: f64| 1e-12 * v.abs();
        let mut want = want0;
        for _round in 0..MAX_STURM_ROUNDS {
            let t_iter = Instant::now();
            if let Engine::Lanczos(l) = &mut engine {
                let progress = self.progress;
                let current = l.factor().shift();
                let result = l.converge(
                    want,
                    opts.max_iterations,
                    &mut |it, conv| {
                        progress(ModalProgress {
                            phase: ModalPhase::Lanczos,
                            iteration: it,
                            converged: conv,
                            wanted: want,
                        });
                        !cancelled(opts)
                    },
                    &mut |lambda_next| {
                        // leave the tiny default shift once the modes near it
                        // (rigid-body modes) are locked; see BlockLanczos::converge
                        let target = -RESHIFT * lambda_next;
                        if default_shift && lambda_next > 0.0 && target < current {
                            self.factor_definite(target).map(Some)
                        } else {
                            Ok(None)
                        }
                    },
                );
                self.stats.lanczos_steps = l.steps;
                self.stats.restarts = l.restarts;
                self.stats.operator_applications = l.applications();
                self.stats.shift = l.factor().shift();
                match result {
                    // the verification and the Sturm count get the basis's memory
                    Ok(()) => l.release_basis(),
                    Err(Stop::Budget(converged)) => {
                        return Err(ModalError::NotConverged {
                            converged,
                            wanted: want,
                            iterations: l.steps,
                        })
                    }
                    Err(Stop::Failed(e)) => return Err(e),
                    Err(Stop::Interrupted) => {
                        return Err(ModalError::Interrupted {
                            iterations: l.steps,
                        })
                    }
                }
            }
            self.stats.seconds.lanczos += t_iter.elapsed().as_secs_f64();

            self.report(ModalPhase::Verification, 0, want);
            let t_ver = Instant::now();
            let (nk, nm) = self.products();
            let (factor, candidates, theta) = match &engine {
                Engine::Dense((x, f)) => (f, x.as_ref(), None),
                Engine::Lanczos(l) => (l.factor(), l.locked().0, Some(l.locked().1)),
            };
            let check = Check {
                k: nk,
                m: nm,
                norms,
                tolerance: opts.residual_tolerance,
                par: opts.par,
            };
            let modes = check.ritz_modes(factor, candidates, theta);
            self.stats.seconds.verification += t_ver.elapsed().as_secs_f64();
            let eligible: Vec<usize> = (0..modes.lambda.len())
                .filter(|&i| {
                    let l = modes.lambda[i];
                    lo_eff.is_none_or(|lo| l >= lo - slack(lo))
                        && hi.is_none_or(|h| l < h + slack(h))
                })
                .collect();
            let exhausted = match &engine {
                Engine::Dense(_) => true,
                Engine::Lanczos(l) => l.locked().1.len() < want,
            };
            let (cut, below_cut) = if limited {
                let c = opts.count.unwrap_or_default();
                if eligible.len() < c {
                    if exhausted {
                        // fewer finite modes than asked for: verify what exists
                        let top = eligible.last().map_or(0.0, |&i| modes.lambda[i]);
                        let cut = top + ct * top.abs() + ct * 1e-6 * self.rho;
                        (cut, self.cut_count(cut, &mut engine)?)
                    } else {
                        want += c - eligible.len();
                        continue;
                    }
                } else {
                    let top = modes.lambda[eligible[c - 1]];
                    let cut = top + ct * top.abs() + ct * 1e-6 * self.rho;
                    (cut, self.cut_count(cut, &mut engine)?)
                }
            } else {
                let (c, h) = upper.expect("range without count has an upper bound");
                (h, c)
            };
            let selected: Vec<usize> = eligible
                .into_iter()
                .filter(|&i| modes.lambda[i] < cut)
                .collect();
            let expected = below_cut.saturating_sub(nu_lo);
            let found = selected.len();
            if found == expected {
                return self.finish(
                    modes,
                    &selected,
                    SturmCheck {
                        shift: cut,
                        expected,
                        found,
                    },
                );
            }
            if found > expected || exhausted {
                return Err(ModalError::SturmMismatch {
                    shift: cut,
                    expected,
                    found,
                });
            }
            // modes are missing (typically members of a cluster larger than
            // the block size): deflated restart from a new random block
            if let Engine::Lanczos(l) = &mut engine {
                if l.has_operator() {
                    l.fresh_start();
                } else {
                    // the count took the iteration's memory: its locked modes come back
                    // as the verified Ritz vectors, which span them
                    let sigma = self.stats.shift;
                    let theta = modes.lambda.iter().map(|&l| 1.0 / (l - sigma)).collect();
                    let factor = self.factor(sigma, false)?;
                    l.resume(factor, modes.x, theta);
                }
                want = l.locked().1.len() + (expected - found);
            }
        }
        Err(ModalError::SturmMismatch {
            shift: f64::NAN,
            expected: want,
            found: 0,
        })
    }

    /// The Sturm count at the cut above the returned modes. The Lanczos
    /// iteration releases its operator and its locked modes first and the
    /// count factors into that memory: peak memory holds one factor, not two,
    /// and one copy of the modes (the rare deflated restart after a mismatch
    /// refactors the operator and locks the verified modes again).
    fn cut_count(&mut self, cut: f64, engine: &mut Engine<'a>) -> Result<usize, ModalError> {
        let buffer = match engine {
            Engine::Lanczos(l) => l.release_operator().into_values(),
            Engine::Dense(_) => Vec::new(),
        };
        Ok(self.sturm_count_into(cut, true, buffer)?.0)
    }

    fn finish(
        &mut self,
        modes: RitzModes,
        selected: &[usize],
        sturm: SturmCheck,
    ) -> Result<ModalSolution, ModalError> {
        let t = Instant::now();
        let mut residuals = Vec::with_capacity(selected.len());
        for (mode, &i) in selected.iter().enumerate() {
            let r = modes.residual[i];
            if r.is_nan() || r > self.opts.residual_tolerance {
                return Err(ModalError::ResidualCheck {
                    mode,
                    eigenvalue: modes.lambda[i],
                    residual: r,
                    tolerance: self.opts.residual_tolerance,
                });
            }
            residuals.push(r);
        }
        let all = selected.iter().copied().eq(0..modes.x.ncols());
        let vectors = if all {
            modes.x
        } else {
            Mat::from_fn(modes.x.nrows(), selected.len(), |r, c| {
                modes.x[(r, selected[c])]
            })
        };
        self.stats.seconds.verification += t.elapsed().as_secs_f64();
        Ok(ModalSolution {
            eigenvalues: selected.iter().map(|&i| modes.lambda[i]).collect(),
            vectors,
            residuals,
            sturm,
            stats: self.stats,
        })
    }

    fn empty(&self, shift: f64) -> ModalSolution {
        ModalSolution {
            eigenvalues: vec![],
            vectors: Mat::zeros(self.pencil.n(), 0),
            residuals: vec![],
            sturm: SturmCheck {
                shift,
                expected: 0,
                found: 0,
            },
            stats: self.stats,
        }
    }
}

fn validate(opts: &ModalOptions) -> Result<(), ModalError> {
    let bad = |s: &str| Err(ModalError::InvalidInput(s.into()));
    if opts.count == Some(0) {
        return bad("count must be at least 1");
    }
    if opts.count.is_none() && opts.range.1.is_none() {
        return bad("give a mode count or an upper eigenvalue bound");
    }
    if let (Some(a), Some(b)) = opts.range {
        if a >= b {
            return bad("range lower bound must be below the upper bound");
        }
    }
    let positive = |v: f64| v > 0.0 && v.is_finite();
    if opts.block_size == 0 || !positive(opts.tolerance) || !positive(opts.residual_tolerance) {
        return bad("block_size, tolerance and residual_tolerance must be positive");
    }
    Ok(())
}

/// Whether the caller's cancel flag is set.
fn cancelled(opts: &ModalOptions) -> bool {
    opts.cancel
        .as_ref()
        .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
}
