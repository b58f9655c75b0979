//! Modal transient response (design.md, "Dynamic response").
//!
//! Modal superposition on the unit-generalised-mass modes of [`Modes`]: each modal equation
//! q̈ᵢ + 2ζᵢωᵢq̇ᵢ + ωᵢ²qᵢ = pᵢ(t), pᵢ = φᵢᵀF, is integrated **exactly** for a load that is linear
//! between the time samples (the piecewise-exact method of Nigam & Jennings, *Calculation of
//! response spectra from strong-motion earthquake records*, BSSA 59(2), 1969; A. K. Chopra,
//! *Dynamics of Structures*, §5.2 "Methods based on interpolation of excitation"). Over a step
//! Δt with p(τ) = a + bτ the solution is the particular solution
//! u_p(τ) = (a + bτ)/ω² − 2ζb/ω³ plus the free vibration of w = u − u_p from w₀ = uᵢ − u_p(0),
//! ẇ₀ = u̇ᵢ − b/ω²:
//!
//! w(Δt) = e^{−ζωΔt}[(cos ω_DΔt + ζ/√(1−ζ²)·sin ω_DΔt) w₀ + sin ω_DΔt/ω_D · ẇ₀],
//! ẇ(Δt) = e^{−ζωΔt}[−ω/√(1−ζ²)·sin ω_DΔt · w₀ + (cos ω_DΔt − ζ/√(1−ζ²)·sin ω_DΔt) ẇ₀],
//!
//! ω_D = ω√(1−ζ²) — Chopra's Table 5.2.1 coefficients rearranged. There is no stability limit
//! and no period elongation; the only error is the linear interpolation of the load.

use crate::excitation::route::LoadPoint;
use crate::excitation::Excitation;
use crate::solve::normal_modes::Modes;
use crate::solve::static_solve::Flexibility;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

/// What goes wrong computing a response.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResponseError {
    #[error("output point {0} is not a grid of the model")]
    UnknownOutput(u32),
    #[error("load point `{0}` is not a grid id of the model")]
    UnknownLoadPoint(String),
    #[error("{points} load points but {forces} force vectors")]
    LoadCount { points: usize, forces: usize },
    #[error("`{name}` must be {expected}, got {value}")]
    BadParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("{got} damping ratios for {modes} modes")]
    DampingCount { got: usize, modes: usize },
    #[error("mode {mode} has damping ratio {ratio}: modal damping must be in [0, 1)")]
    BadDamping { mode: usize, ratio: f64 },
    #[error(
        "mode {mode} has eigenvalue {eigenvalue:e} (a rigid-body or mechanism mode): the modal \
         response needs ω > 0"
    )]
    RigidMode { mode: usize, eigenvalue: f64 },
    #[error("the model has no modes to superpose")]
    NoModes,
    #[error(
        "a periodic steady state needs a periodic excitation (a pumping excitation, not a table)"
    )]
    NotPeriodic,
    #[error("damping table: {0}")]
    BadDampingTable(String),
    #[error("the static flexibility was computed for other load points or outputs")]
    FlexibilityMismatch,
    #[error("{path}: {message}")]
    Io { path: String, message: String },
}

/// Modal damping.
#[derive(Debug, Clone, PartialEq)]
pub enum Damping {
    /// One ratio ζ for every mode.
    Ratio(f64),
    /// ζᵢ per mode (mode order, as many as modes used).
    PerMode(Vec<f64>),
    /// Rayleigh C = αM + βK: ζᵢ = α/(2ωᵢ) + βωᵢ/2.
    Rayleigh { alpha: f64, beta: f64 },
    /// Ratio by natural frequency (like Nastran's TABDMP1 with TYPE = CRIT): points (f Hz, ζ) with
    /// increasing f, linear in between, the end values beyond the ends.
    Table(Vec<[f64; 2]>),
}

impl Damping {
    /// The ratio of each of the `omegas`, checked to be in [0, 1).
    pub fn ratios(&self, omegas: &[f64]) -> Result<Vec<f64>, ResponseError> {
        let z: Vec<f64> = match self {
            Damping::Ratio(z) => vec![*z; omegas.len()],
            Damping::PerMode(z) => {
                if z.len() < omegas.len() {
                    return Err(ResponseError::DampingCount {
                        got: z.len(),
                        modes: omegas.len(),
                    });
                }
                z[..omegas.len()].to_vec()
            }
            Damping::Rayleigh { alpha, beta } => omegas
                .iter()
                .map(|w| alpha / (2.0 * w) + beta * w / 2.0)
                .collect(),
            Damping::Table(points) => {
                check_table(points)?;
                omegas
                    .iter()
                    .map(|w| table_ratio(points, w / (2.0 * PI)))
                    .collect()
            }
        };
        for (i, &ratio) in z.iter().enumerate() {
            if !(ratio.is_finite() && (0.0..1.0).contains(&ratio)) {
                return Err(ResponseError::BadDamping { mode: i + 1, ratio });
            }
        }
        Ok(z)
    }
}

/// A damping table needs at least one point, finite frequencies ≥ 0 strictly increasing, and
/// ratios in [0, 1).
fn check_table(points: &[[f64; 2]]) -> Result<(), ResponseError> {
    let bad = |message: String| Err(ResponseError::BadDampingTable(message));
    if points.is_empty() {
        return bad("it has no points".into());
    }
    for (i, &[f, z]) in points.iter().enumerate() {
        if !(f.is_finite() && f >= 0.0) {
            return bad(format!("point {}: frequency {f} Hz is not ≥ 0", i + 1));
        }
        if !(z.is_finite() && (0.0..1.0).contains(&z)) {
            return bad(format!("point {}: ratio {z} is not in [0, 1)", i + 1));
        }
        if i > 0 && f <= points[i - 1][0] {
            return bad(format!(
                "point {}: frequency {f} Hz does not increase (previous {} Hz)",
                i + 1,
                points[i - 1][0]
            ));
        }
    }
    Ok(())
}

/// ζ at `f` Hz: linear between the table's points, constant beyond its ends.
fn table_ratio(points: &[[f64; 2]], f: f64) -> f64 {
    let i = points.partition_point(|p| p[0] <= f);
    if i == 0 {
        return points[0][1];
    }
    if i == points.len() {
        return points[i - 1][1];
    }
    let ([f0, z0], [f1, z1]) = (points[i - 1], points[i]);
    z0 + (z1 - z0) * (f - f0) / (f1 - f0)
}

/// The static flexibility of the model for a run and whether to add the residual correction.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticCorrection {
    /// Unit-load static responses between the run's load points and outputs.
    pub flexibility: Arc<Flexibility>,
    /// Add the residual flexibility of the modes left out (`residual: true`); otherwise the
    /// flexibility only measures the truncation error.
    pub apply: bool,
}

/// The modes used for a response: circular frequencies, damping, the mode shapes at the load
/// points and at the outputs (basic X Y Z), and the residual flexibility when known.
#[derive(Debug, Clone)]
pub(crate) struct ModalBasis {
    pub omega: Vec<f64>,
    pub zeta: Vec<f64>,
    /// 3·loads × modes: row 3l + e is φ at load point l in direction e.
    pub at_loads: Mat<f64>,
    /// 3·outputs × modes.
    pub at_outputs: Mat<f64>,
    /// Static flexibility S (3·outputs × 3·loads) and residual R = S − Φ_O Ω⁻² Φ_Lᵀ.
    statics: Option<(Mat<f64>, Mat<f64>)>,
    /// Add R·F(t) to the displacements.
    correct: bool,
}

impl ModalBasis {
    pub fn new(
        modes: &Modes,
        count: Option<usize>,
        damping: &Damping,
        loads: &[LoadPoint],
        outputs: &[u32],
        statics: Option<&StaticCorrection>,
    ) -> Result<Self, ResponseError> {
        let n = count
            .unwrap_or(modes.eigenvalues.len())
            .min(modes.eigenvalues.len());
        if n == 0 {
            return Err(ResponseError::NoModes);
        }
        let omega = modes.eigenvalues[..n]
            .iter()
            .enumerate()
            .map(|(i, &l)| {
                if l > 0.0 && l.is_finite() {
                    Ok(l.sqrt())
                } else {
                    Err(ResponseError::RigidMode {
                        mode: i + 1,
                        eigenvalue: l,
                    })
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let zeta = damping.ratios(&omega)?;
        // Grid translations straight from the reduced vectors (no copy of a whole mode).
        let point = |id: u32| modes.dofs.point_of(id).filter(|&p| p < modes.dofs.n_grids);
        let load_ids = loads
            .iter()
            .map(|p| {
                p.name()
                    .parse::<u32>()
                    .ok()
                    .filter(|&id| point(id).is_some())
                    .ok_or_else(|| ResponseError::UnknownLoadPoint(p.name().to_string()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(&id) = outputs.iter().find(|&&id| point(id).is_none()) {
            return Err(ResponseError::UnknownOutput(id));
        }
        let shapes = |ids: &[u32]| {
            let mut m = Mat::<f64>::zeros(3 * ids.len(), n);
            for i in 0..n {
                let phi = modes
                    .solution
                    .vectors
                    .col(i)
                    .try_as_col_major()
                    .expect("owned matrices are column-major")
                    .as_slice();
                for (k, &id) in ids.iter().enumerate() {
                    let s = modes
                        .dofs
                        .grid_displacement(point(id).expect("checked grid"), phi);
                    for d in 0..3 {
                        m[(3 * k + d, i)] = s[d];
                    }
                }
            }
            m
        };
        let (at_loads, at_outputs) = (shapes(&load_ids), shapes(outputs));
        let correct = statics.is_some_and(|c| c.apply);
        let statics = statics
            .map(|c| {
                let s = &c.flexibility;
                if s.loads != load_ids || s.outputs != outputs {
                    return Err(ResponseError::FlexibilityMismatch);
                }
                let flex = Mat::from_fn(3 * outputs.len(), 3 * load_ids.len(), |r, c| s.get(r, c));
                let residual = Mat::from_fn(flex.nrows(), flex.ncols(), |r, c| {
                    flex[(r, c)]
                        - (0..n)
                            .map(|i| at_outputs[(r, i)] * at_loads[(c, i)] / (omega[i] * omega[i]))
                            .sum::<f64>()
                });
                Ok((flex, residual))
            })
            .transpose()?;
        Ok(ModalBasis {
            omega,
            zeta,
            at_loads,
            at_outputs,
            correct,
            statics,
        })
    }

    pub fn modes(&self) -> usize {
        self.omega.len()
    }

    /// Modal forces of load samples: `forces` (samples × 3·loads) times Φ_L → samples × modes.
    pub fn modal_forces(&self, forces: MatRef<'_, f64>) -> Mat<f64> {
        let mut p = Mat::zeros(forces.nrows(), self.modes());
        self.modal_forces_into(forces, p.as_mut());
        p
    }

    /// [`Self::modal_forces`] written into `p` (samples × modes).
    pub fn modal_forces_into(&self, forces: MatRef<'_, f64>, p: MatMut<'_, f64>) {
        matmul(
            p,
            Accum::Replace,
            forces,
            self.at_loads.as_ref(),
            1.0,
            Par::Seq,
        );
    }

    /// Physical translations at the outputs of modal values (samples × modes) as per-output
    /// X, Y, Z series; with `forces` (samples × 3·loads) the residual correction R·F is added
    /// when on. Blocks of rows through one small buffer: no samples × outputs temporary.
    pub fn physical(
        &self,
        modal: MatRef<'_, f64>,
        forces: Option<MatRef<'_, f64>>,
    ) -> Vec<[Vec<f64>; 3]> {
        const BLOCK: usize = 1024;
        let (rows, cols) = (modal.nrows(), self.at_outputs.nrows());
        let mut out: Vec<[Vec<f64>; 3]> = (0..cols / 3)
            .map(|_| std::array::from_fn(|_| Vec::with_capacity(rows)))
            .collect();
        let mut u = Mat::<f64>::zeros(BLOCK.min(rows), cols);
        let residual = match (forces, &self.statics, self.correct) {
            (Some(f), Some((_, r)), true) => Some((f, r)),
            _ => None,
        };
        for start in (0..rows).step_by(BLOCK) {
            let len = BLOCK.min(rows - start);
            let mut block = u.as_mut().subrows_mut(0, len);
            matmul(
                block.as_mut(),
                Accum::Replace,
                modal.subrows(start, len),
                self.at_outputs.transpose(),
                1.0,
                Par::Seq,
            );
            if let Some((f, r)) = residual {
                matmul(
                    block.as_mut(),
                    Accum::Add,
                    f.subrows(start, len),
                    r.transpose(),
                    1.0,
                    Par::Seq,
                );
            }
            for (o, series) in out.iter_mut().enumerate() {
                for (d, s) in series.iter_mut().enumerate() {
                    s.extend(block.as_ref().col(3 * o + d).iter().copied());
                }
            }
        }
        out
    }

    /// R·f at the outputs (3·outputs) for a load pattern f (3·loads), when the correction is on.
    pub fn residual(&self, f: &[f64]) -> Option<Vec<f64>> {
        let (_, r) = self.statics.as_ref().filter(|_| self.correct)?;
        Some(
            (0..r.nrows())
                .map(|i| (0..f.len()).map(|j| r[(i, j)] * f[j]).sum())
                .collect(),
        )
    }

    /// Whether the static flexibility is known.
    pub fn has_statics(&self) -> bool {
        self.statics.is_some()
    }

    /// Whether displacements include the residual correction.
    pub fn corrected(&self) -> bool {
        self.correct
    }

    /// Relative static error at the outputs of the modes used (with the correction when on), for
    /// the load pattern `f` (3·loads): ‖u_modal − u_static‖ / ‖u_static‖; `None` without the
    /// flexibility or for a load with no static response.
    pub fn static_error(&self, f: &[f64]) -> Option<f64> {
        let (s, r) = self.statics.as_ref()?;
        let row = |m: &Mat<f64>, i: usize| (0..f.len()).map(|j| m[(i, j)] * f[j]).sum::<f64>();
        let (mut error, mut exact) = (0.0, 0.0);
        for i in 0..s.nrows() {
            let (e, res) = (row(s, i), row(r, i));
            // Modal static part Φ_O Ω⁻² Φ_Lᵀ f = S f − R f, plus R f when corrected.
            let got = if self.correct {
                (e - res) + res
            } else {
                e - res
            };
            error += (got - e).powi(2);
            exact += e * e;
        }
        (exact > 0.0).then(|| (error / exact).sqrt())
    }
}

/// Which response quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Displacement,
    Velocity,
    Acceleration,
}

impl Quantity {
    fn prefix(self) -> char {
        match self {
            Quantity::Displacement => 'u',
            Quantity::Velocity => 'v',
            Quantity::Acceleration => 'a',
        }
    }
}

/// Time histories at output grids: translations in basic X, Y, Z (or in a body frame, see
/// [`Response::in_frame`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    pub times: Vec<f64>,
    /// Output grid ids.
    pub points: Vec<u32>,
    /// The name of each output as the user gave it (a named point such as `tip`, or the id).
    pub names: Vec<String>,
    /// Natural frequencies (Hz) of the modes in the response, lowest first.
    pub natural_hz: Vec<f64>,
    /// Pumping period of the excitation, when known (sets the default steady window).
    pub period: Option<f64>,
    /// `displacement[point][direction][time]`.
    pub displacement: Vec<[Vec<f64>; 3]>,
    pub velocity: Vec<[Vec<f64>; 3]>,
    pub acceleration: Vec<[Vec<f64>; 3]>,
    /// Frame of the translations: `global`, or the name of the body they are resolved in.
    pub frame: String,
    /// Relative static error of the modal model at the outputs for the run's largest load sample
    /// (docs/theory.md, "Static solution and residual flexibility"); `None` when the static
    /// flexibility was not computed.
    pub static_error: Option<f64>,
    /// Whether the displacements include the residual-flexibility correction.
    pub residual: bool,
    /// Modal coordinates, for the full-field reconstruction (VTK).
    pub modal: ModalHistory,
}

/// The modal displacements of a response: q of mode i at sample j is `q[i·samples + j]`.
#[derive(Debug, Clone)]
pub struct ModalHistory {
    pub modes: usize,
    pub q: Vec<f64>,
    /// The mode shapes the response was computed with, when the caller shares them (scripts
    /// do): what the full-field reconstruction needs.
    pub shapes: Option<Arc<Modes>>,
}

impl PartialEq for ModalHistory {
    fn eq(&self, other: &Self) -> bool {
        let same = match (&self.shapes, &other.shapes) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        same && self.modes == other.modes && self.q == other.q
    }
}

impl ModalHistory {
    /// q of every mode at sample `j`.
    pub fn at(&self, j: usize) -> Vec<f64> {
        let samples = self.q.len() / self.modes.max(1);
        (0..self.modes).map(|i| self.q[i * samples + j]).collect()
    }
}

/// Periods in the default steady window.
pub const STEADY_PERIODS: f64 = 5.0;

impl Response {
    /// The response from modal displacements (samples × modes, column-major in `q`),
    /// velocities and accelerations and the load samples (samples × 3·loads, for the residual
    /// correction and the static error).
    pub(crate) fn from_modal(
        times: Vec<f64>,
        outputs: &[u32],
        basis: &ModalBasis,
        period: Option<f64>,
        q: Vec<f64>,
        [v, a]: [MatRef<'_, f64>; 2],
        forces: MatRef<'_, f64>,
    ) -> Self {
        let (nt, n) = (times.len(), basis.modes());
        let qm = MatRef::from_column_major_slice(&q, nt, n);
        let static_error = basis.has_statics().then(|| {
            let norm = |r: usize| forces.row(r).iter().map(|x| x * x).sum::<f64>();
            let largest = (0..forces.nrows()).max_by(|&i, &j| norm(i).total_cmp(&norm(j)));
            largest.and_then(|r| {
                basis.static_error(&forces.row(r).iter().copied().collect::<Vec<f64>>())
            })
        });
        Response {
            points: outputs.to_vec(),
            names: outputs.iter().map(u32::to_string).collect(),
            natural_hz: basis.omega.iter().map(|w| w / (2.0 * PI)).collect(),
            period,
            displacement: basis.physical(qm, Some(forces)),
            velocity: basis.physical(v, None),
            acceleration: basis.physical(a, None),
            frame: "global".into(),
            static_error: static_error.flatten(),
            residual: basis.corrected(),
            modal: ModalHistory {
                modes: n,
                q,
                shapes: None,
            },
            times,
        }
    }

    /// Gives the outputs the names the user used for them (one per output).
    pub fn with_names(mut self, names: Vec<String>) -> Self {
        debug_assert_eq!(names.len(), self.points.len());
        self.names = names;
        self
    }

    /// The translations resolved in the frame whose axes (columns, basic components) are `axes`,
    /// called `name`: each vector u becomes axesᵀ·u.
    pub fn in_frame(mut self, axes: &Matrix3<f64>, name: &str) -> Self {
        for store in [
            &mut self.displacement,
            &mut self.velocity,
            &mut self.acceleration,
        ] {
            rotate_series(store, axes);
        }
        self.frame = name.to_string();
        self
    }

    /// The grid id of the output called `name` (its name or its id as text).
    pub fn output(&self, name: &str) -> Option<u32> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.points[i])
            .or_else(|| name.parse().ok().filter(|id| self.points.contains(id)))
    }

    /// The series of `quantity` at output `point`, direction 0..3 (X, Y, Z); `None` for an
    /// unknown point or direction.
    pub fn series(&self, quantity: Quantity, point: u32, direction: usize) -> Option<&[f64]> {
        let i = self.points.iter().position(|&p| p == point)?;
        let store = match quantity {
            Quantity::Displacement => &self.displacement,
            Quantity::Velocity => &self.velocity,
            Quantity::Acceleration => &self.acceleration,
        };
        store[i].get(direction).map(Vec::as_slice)
    }

    /// First sample of the steady window: the last [`STEADY_PERIODS`] periods when the period is
    /// known and the record is longer, else the whole record.
    pub fn steady_start(&self) -> usize {
        match (self.period, self.times.last()) {
            (Some(p), Some(&end)) if end - self.times[0] > STEADY_PERIODS * p => {
                let from = end - STEADY_PERIODS * p;
                self.times.partition_point(|&t| t < from - 1e-9 * p)
            }
            _ => 0,
        }
    }

    /// (max − min)/2 of the displacement at `point` in `direction` (0..3) over the steady window.
    pub fn amplitude(&self, point: u32, direction: usize) -> Option<f64> {
        let s = &self.series(Quantity::Displacement, point, direction)?[self.steady_start()..];
        let (lo, hi) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
        (!s.is_empty()).then_some((hi - lo) / 2.0)
    }

    /// CSV text: `t,<p>.ux,<p>.uy,<p>.uz,…` per output p, then `.vx…`/`.ax…` columns for the other
    /// `quantities` requested, one row per time.
    pub fn csv_text(&self, quantities: &[Quantity]) -> String {
        let mut out = String::from("t");
        for &q in quantities {
            for p in &self.names {
                for d in ['x', 'y', 'z'] {
                    let _ = write!(out, ",{p}.{}{d}", q.prefix());
                }
            }
        }
        out.push('\n');
        for (j, t) in self.times.iter().enumerate() {
            let _ = write!(out, "{t}");
            for &q in quantities {
                for i in 0..self.points.len() {
                    for d in 0..3 {
                        let s = self.series(q, self.points[i], d).expect("own point");
                        let _ = write!(out, ",{:e}", s[j]);
                    }
                }
            }
            out.push('\n');
        }
        out
    }

    /// Writes the displacements as CSV (see [`Response::csv_text`]) atomically.
    pub fn to_csv(&self, path: &Path) -> Result<(), ResponseError> {
        self.write_csv(path, &[Quantity::Displacement])
    }

    /// Writes the `quantities` as CSV atomically.
    pub fn write_csv(&self, path: &Path, quantities: &[Quantity]) -> Result<(), ResponseError> {
        write_file(path, self.csv_text(quantities).as_bytes())
    }
}

/// Each output's X, Y, Z series replaced by its components along the columns of `axes`.
pub(crate) fn rotate_series<T>(store: &mut [[Vec<T>; 3]], axes: &Matrix3<f64>)
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    for s in store.iter_mut() {
        let rotated: [Vec<T>; 3] = std::array::from_fn(|k| {
            (0..s[0].len())
                .map(|j| s[0][j] * axes[(0, k)] + s[1][j] * axes[(1, k)] + s[2][j] * axes[(2, k)])
                .collect()
        });
        *s = rotated;
    }
}

/// Writes `bytes` atomically, the error naming the file.
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ResponseError> {
    crate::io::atomic_write(path, bytes).map_err(|e| ResponseError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Initial state of a transient run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Start {
    /// q = q̇ = 0.
    #[default]
    Rest,
    /// The static response to the mean load: qᵢ = φᵢᵀF̄/ωᵢ², q̇ = 0 (plus the residual correction
    /// when on, which is quasi-static anyway).
    Static,
}

/// Settings of a modal transient run.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientOptions {
    /// Use the lowest `modes` modes; `None`: all.
    pub modes: Option<usize>,
    pub dt: f64,
    pub duration: f64,
    pub damping: Damping,
    /// Output grid ids.
    pub outputs: Vec<u32>,
    pub start: Start,
    /// Static flexibility for the static error and the residual correction.
    pub statics: Option<StaticCorrection>,
}

/// One exact step of q̈ + 2ζωq̇ + ω²q = p for p linear from `p0` to `p1` over `dt` (see the module
/// documentation): returns (q, q̇) at the end.
pub fn exact_step(omega: f64, zeta: f64, dt: f64, q: f64, v: f64, p0: f64, p1: f64) -> (f64, f64) {
    let w2 = omega * omega;
    let b = (p1 - p0) / dt;
    let up0 = p0 / w2 - 2.0 * zeta * b / (w2 * omega);
    let (w0, wd0) = (q - up0, v - b / w2);
    let s = (1.0 - zeta * zeta).sqrt();
    let wd = omega * s;
    let e = (-zeta * omega * dt).exp();
    let (sn, cs) = (wd * dt).sin_cos();
    let w1 = e * ((cs + zeta / s * sn) * w0 + sn / wd * wd0);
    let wd1 = e * (-omega / s * sn * w0 + (cs - zeta / s * sn) * wd0);
    (up0 + b * dt / w2 + w1, b / w2 + wd1)
}

/// The exact step as a linear recurrence (q₁, q̇₁) = A (q₀, q̇₀) + B (p₀, p₁) for a fixed Δt:
/// [`exact_step`] is linear in its state and loads, so its columns are its values for unit
/// inputs (Chopra's Table 5.2.1 coefficients).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCoefficients {
    /// Rows (q₁, q̇₁); columns q₀, q̇₀, p₀, p₁.
    pub c: [[f64; 4]; 2],
}

impl StepCoefficients {
    pub fn new(omega: f64, zeta: f64, dt: f64) -> Self {
        let unit = |k: usize| {
            let mut x = [0.0; 4];
            x[k] = 1.0;
            exact_step(omega, zeta, dt, x[0], x[1], x[2], x[3])
        };
        let cols = [unit(0), unit(1), unit(2), unit(3)];
        StepCoefficients {
            c: [cols.map(|c| c.0), cols.map(|c| c.1)],
        }
    }

    /// (q₁, q̇₁) from (q₀, q̇₀) and the loads at both ends.
    #[inline]
    pub fn step(&self, q: f64, v: f64, p0: f64, p1: f64) -> (f64, f64) {
        let [a, b] = &self.c;
        (
            a[0] * q + a[1] * v + a[2] * p0 + a[3] * p1,
            b[0] * q + b[1] * v + b[2] * p0 + b[3] * p1,
        )
    }
}

/// Modal transient response to the forces `forces(t)` at `loads` (grid ids as load points); the
/// forces are sampled every `dt` and taken linear in between. A static start uses the mean of
/// the samples over the run (trapezoidal rule).
pub fn transient(
    modes: &Modes,
    loads: &[LoadPoint],
    forces: &dyn Fn(f64) -> Vec<Vector3<f64>>,
    period: Option<f64>,
    options: &TransientOptions,
) -> Result<Response, ResponseError> {
    integrate(modes, loads, forces, None, period, options)
}

/// [`transient`] with the mean load for a static start given (the exact mean of a periodic
/// excitation) or taken from the samples.
fn integrate(
    modes: &Modes,
    loads: &[LoadPoint],
    forces: &dyn Fn(f64) -> Vec<Vector3<f64>>,
    mean: Option<Vec<Vector3<f64>>>,
    period: Option<f64>,
    options: &TransientOptions,
) -> Result<Response, ResponseError> {
    let times = Excitation::sample_times(options.duration, options.dt).map_err(|_| {
        let (name, value) = if options.dt.is_finite() && options.dt > 0.0 {
            ("duration", options.duration)
        } else {
            ("dt", options.dt)
        };
        ResponseError::BadParameter {
            name,
            value,
            expected: "a positive number of seconds (at most 10 million steps)",
        }
    })?;
    let basis = ModalBasis::new(
        modes,
        options.modes,
        &options.damping,
        loads,
        &options.outputs,
        options.statics.as_ref(),
    )?;
    let f = sample_forces(&times, loads.len(), forces)?;
    let (nt, n) = (times.len(), basis.modes());
    let mut pa = vec![0.0; nt * n];
    basis.modal_forces_into(
        f.as_ref(),
        MatMut::from_column_major_slice_mut(&mut pa, nt, n),
    );
    let q0: Vec<f64> = match options.start {
        Start::Rest => vec![0.0; n],
        Start::Static => {
            let mean = match mean {
                Some(m) => to_row(&m, loads.len())?,
                None => trapezoid_mean(&times, f.as_ref()),
            };
            let pm = basis.modal_forces(mean.as_ref());
            (0..n)
                .map(|i| pm[(0, i)] / (basis.omega[i] * basis.omega[i]))
                .collect()
        }
    };
    // The modal forces become the accelerations in place: q̈ = p − 2ζωq̇ − ω²q. Modes go
    // through the recurrence LANES at a time: independent chains hide the step's latency.
    let (mut q, mut v) = (vec![0.0; nt * n], vec![0.0; nt * n]);
    const LANES: usize = 4;
    for (g, ((qg, vg), pg)) in q
        .chunks_mut(LANES * nt)
        .zip(v.chunks_mut(LANES * nt))
        .zip(pa.chunks_mut(LANES * nt))
        .enumerate()
    {
        let modes: Vec<usize> = (g * LANES..(g * LANES + LANES).min(n)).collect();
        let steps: Vec<StepCoefficients> = modes
            .iter()
            .map(|&i| StepCoefficients::new(basis.omega[i], basis.zeta[i], options.dt))
            .collect();
        let mut state: Vec<(f64, f64)> = modes.iter().map(|&i| (q0[i], 0.0)).collect();
        for (k, &i) in modes.iter().enumerate() {
            qg[k * nt] = q0[i];
        }
        for j in 1..nt {
            for (k, (x, y)) in state.iter_mut().enumerate() {
                let c = k * nt + j;
                (*x, *y) = steps[k].step(*x, *y, pg[c - 1], pg[c]);
                qg[c] = *x;
                vg[c] = *y;
            }
        }
        for (k, &i) in modes.iter().enumerate() {
            let (w, z) = (basis.omega[i], basis.zeta[i]);
            let col = k * nt..(k + 1) * nt;
            for ((a, &x), &y) in pg[col.clone()]
                .iter_mut()
                .zip(&qg[col.clone()])
                .zip(&vg[col])
            {
                *a -= 2.0 * z * w * y + w * w * x;
            }
        }
    }
    Ok(Response::from_modal(
        times,
        &options.outputs,
        &basis,
        period,
        q,
        [
            MatRef::from_column_major_slice(&v, nt, n),
            MatRef::from_column_major_slice(&pa, nt, n),
        ],
        f.as_ref(),
    ))
}

/// Load samples at `times`, samples × 3·points.
fn sample_forces(
    times: &[f64],
    points: usize,
    forces: &dyn Fn(f64) -> Vec<Vector3<f64>>,
) -> Result<Mat<f64>, ResponseError> {
    let mut f = Mat::zeros(times.len(), 3 * points);
    for (j, &t) in times.iter().enumerate() {
        let row = forces(t);
        if row.len() != points {
            return Err(ResponseError::LoadCount {
                points,
                forces: row.len(),
            });
        }
        for (l, x) in row.iter().enumerate() {
            for e in 0..3 {
                f[(j, 3 * l + e)] = x[e];
            }
        }
    }
    Ok(f)
}

/// Forces per load point as one row (1 × 3·points).
pub(crate) fn to_row(forces: &[Vector3<f64>], points: usize) -> Result<Mat<f64>, ResponseError> {
    if forces.len() != points {
        return Err(ResponseError::LoadCount {
            points,
            forces: forces.len(),
        });
    }
    Ok(Mat::from_fn(1, 3 * points, |_, c| forces[c / 3][c % 3]))
}

/// Time average of the samples (rows) by the trapezoidal rule; the only row for one sample.
fn trapezoid_mean(times: &[f64], f: MatRef<'_, f64>) -> Mat<f64> {
    let span = times.last().copied().unwrap_or(0.0) - times[0];
    Mat::from_fn(1, f.ncols(), |_, c| {
        if times.len() < 2 || span <= 0.0 {
            return f[(0, c)];
        }
        times
            .windows(2)
            .enumerate()
            .map(|(j, w)| 0.5 * (w[1] - w[0]) * (f[(j, c)] + f[(j + 1, c)]))
            .sum::<f64>()
            / span
    })
}

/// Modal transient response to an excitation (its load points are grid ids). A static start
/// of a pumping excitation uses the exact mean of its waveform.
pub fn run_transient(
    modes: &Modes,
    excitation: &Excitation,
    options: &TransientOptions,
) -> Result<Response, ResponseError> {
    let mean = match excitation {
        Excitation::Pumping(p) => Some(p.fourier(0).mean),
        Excitation::Table(_) => None,
    };
    integrate(
        modes,
        excitation.load_points(),
        &|t| excitation.forces_at(t),
        mean,
        excitation.period(),
        options,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The recurrence coefficients reproduce the exact step for any state and loads, and the
    /// undamped free step is the rotation (cos ωΔt, sin ωΔt/ω; −ω sin ωΔt, cos ωΔt).
    #[test]
    fn step_coefficients_are_the_exact_step() {
        let (w, dt) = (7.3, 0.013);
        for z in [0.0, 0.02, 0.4] {
            let c = StepCoefficients::new(w, z, dt);
            for (q, v, p0, p1) in [
                (1.0, 0.0, 0.0, 0.0),
                (0.3, -2.0, 5.0, -1.0),
                (0.0, 0.0, 4.0, 4.0),
            ] {
                let (a, b) = exact_step(w, z, dt, q, v, p0, p1);
                let (x, y) = c.step(q, v, p0, p1);
                assert!(
                    (a - x).abs() < 1e-14 && (b - y).abs() < 1e-13,
                    "{z}: {a} {x} {b} {y}"
                );
            }
        }
        let c = StepCoefficients::new(w, 0.0, dt);
        let (s, k) = (w * dt).sin_cos();
        let expected = [[k, s / w], [-w * s, k]];
        for (row, want) in c.c.iter().zip(&expected) {
            assert!((row[0] - want[0]).abs() < 1e-14 && (row[1] - want[1]).abs() < 1e-14);
        }
        // A constant load held from its static state stays there: q = p/ω².
        let (x, y) = c.step(2.0 / (w * w), 0.0, 2.0, 2.0);
        assert!((x - 2.0 / (w * w)).abs() < 1e-16 && y.abs() < 1e-14);
    }

    #[test]
    fn table_ratio_is_linear_inside_and_constant_outside() {
        let t = [[1.0, 0.01], [2.0, 0.03], [4.0, 0.02]];
        assert_eq!(table_ratio(&t, 0.2), 0.01);
        assert_eq!(table_ratio(&t, 9.0), 0.02);
        assert!((table_ratio(&t, 1.5) - 0.02).abs() < 1e-15);
        assert!((table_ratio(&t, 3.0) - 0.025).abs() < 1e-15);
        assert_eq!(table_ratio(&t, 2.0), 0.03);
        assert_eq!(table_ratio(&[[3.0, 0.05]], 1.0), 0.05);
        assert!(check_table(&t).is_ok());
    }
}
