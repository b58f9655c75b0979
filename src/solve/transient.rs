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
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::Path;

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
        };
        for (i, &ratio) in z.iter().enumerate() {
            if !(ratio.is_finite() && (0.0..1.0).contains(&ratio)) {
                return Err(ResponseError::BadDamping { mode: i + 1, ratio });
            }
        }
        Ok(z)
    }
}

/// The modes used for a response: circular frequencies, damping, the modal participation of the
/// loads (φᵢ at each load point, basic X Y Z) and the mode shapes at the outputs.
#[derive(Debug, Clone)]
pub(crate) struct ModalBasis {
    pub omega: Vec<f64>,
    pub zeta: Vec<f64>,
    /// `at_loads[point][mode]`: translations of mode `mode` at load point `point`.
    pub at_loads: Vec<Vec<Vector3<f64>>>,
    /// `at_outputs[point][mode]`.
    pub at_outputs: Vec<Vec<Vector3<f64>>>,
}

impl ModalBasis {
    pub fn new(
        modes: &Modes,
        count: Option<usize>,
        damping: &Damping,
        loads: &[LoadPoint],
        outputs: &[u32],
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
        let shapes = |node: u32| -> Option<Vec<Vector3<f64>>> {
            (0..n)
                .map(|i| {
                    modes
                        .shape_at(i, node)
                        .map(|s| Vector3::new(s[0], s[1], s[2]))
                })
                .collect()
        };
        let at_loads = loads
            .iter()
            .map(|p| {
                p.name()
                    .parse::<u32>()
                    .ok()
                    .and_then(shapes)
                    .ok_or_else(|| ResponseError::UnknownLoadPoint(p.name().to_string()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let at_outputs = outputs
            .iter()
            .map(|&id| shapes(id).ok_or(ResponseError::UnknownOutput(id)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ModalBasis {
            omega,
            zeta,
            at_loads,
            at_outputs,
        })
    }

    /// Modal forces pᵢ = φᵢᵀF of the forces at the load points.
    pub fn modal_forces(&self, forces: &[Vector3<f64>]) -> Result<Vec<f64>, ResponseError> {
        if forces.len() != self.at_loads.len() {
            return Err(ResponseError::LoadCount {
                points: self.at_loads.len(),
                forces: forces.len(),
            });
        }
        Ok((0..self.omega.len())
            .map(|i| {
                forces
                    .iter()
                    .zip(&self.at_loads)
                    .map(|(f, phi)| f.dot(&phi[i]))
                    .sum()
            })
            .collect())
    }

    /// Physical translations at each output from modal values `q`.
    pub fn physical(&self, q: &[f64]) -> Vec<Vector3<f64>> {
        self.at_outputs
            .iter()
            .map(|phi| phi.iter().zip(q).map(|(p, &q)| p * q).sum())
            .collect()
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

/// Time histories at output grids: translations in basic X, Y, Z.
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
}

/// Periods in the default steady window.
pub const STEADY_PERIODS: f64 = 5.0;

impl Response {
    pub(crate) fn empty(
        points: &[u32],
        basis: &ModalBasis,
        period: Option<f64>,
        samples: usize,
    ) -> Self {
        let series = || {
            points
                .iter()
                .map(|_| std::array::from_fn(|_| Vec::with_capacity(samples)))
                .collect()
        };
        Response {
            times: Vec::with_capacity(samples),
            points: points.to_vec(),
            names: points.iter().map(u32::to_string).collect(),
            natural_hz: basis
                .omega
                .iter()
                .map(|w| w / (2.0 * std::f64::consts::PI))
                .collect(),
            period,
            displacement: series(),
            velocity: series(),
            acceleration: series(),
        }
    }

    pub(crate) fn push(&mut self, t: f64, basis: &ModalBasis, q: &[f64], v: &[f64], a: &[f64]) {
        self.times.push(t);
        for (values, store) in [
            (q, &mut self.displacement),
            (v, &mut self.velocity),
            (a, &mut self.acceleration),
        ] {
            for (x, s) in basis.physical(values).iter().zip(store.iter_mut()) {
                for k in 0..3 {
                    s[k].push(x[k]);
                }
            }
        }
    }

    /// Gives the outputs the names the user used for them (one per output).
    pub fn with_names(mut self, names: Vec<String>) -> Self {
        debug_assert_eq!(names.len(), self.points.len());
        self.names = names;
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
        crate::io::atomic_write(path, self.csv_text(quantities).as_bytes()).map_err(|e| {
            ResponseError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            }
        })
    }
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

/// Modal transient response to the forces `forces(t)` at `loads` (grid ids as load points), from
/// rest; the forces are sampled every `dt` and taken linear in between.
pub fn transient(
    modes: &Modes,
    loads: &[LoadPoint],
    forces: &dyn Fn(f64) -> Vec<Vector3<f64>>,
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
    )?;
    let n = basis.omega.len();
    let accel = |p: &[f64], q: &[f64], v: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let (w, z) = (basis.omega[i], basis.zeta[i]);
                p[i] - 2.0 * z * w * v[i] - w * w * q[i]
            })
            .collect()
    };
    let mut response = Response::empty(&options.outputs, &basis, period, times.len());
    let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
    let mut p = basis.modal_forces(&forces(times[0]))?;
    response.push(times[0], &basis, &q, &v, &accel(&p, &q, &v));
    for w in times.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let p1 = basis.modal_forces(&forces(t1))?;
        for i in 0..n {
            (q[i], v[i]) = exact_step(
                basis.omega[i],
                basis.zeta[i],
                t1 - t0,
                q[i],
                v[i],
                p[i],
                p1[i],
            );
        }
        p = p1;
        response.push(t1, &basis, &q, &v, &accel(&p, &q, &v));
    }
    Ok(response)
}

/// Modal transient response to an excitation (its load points are grid ids), from rest.
pub fn run_transient(
    modes: &Modes,
    excitation: &Excitation,
    options: &TransientOptions,
) -> Result<Response, ResponseError> {
    transient(
        modes,
        excitation.load_points(),
        &|t| excitation.forces_at(t),
        excitation.period(),
        options,
    )
}
