//! Modal frequency response (design.md, "Dynamic response"): the steady-state complex amplitude
//! at the outputs of harmonic loads F e^{iΩt} at nodes, for Ω over a frequency range,
//!
//! u(Ω) = Σᵢ φᵢ φᵢᵀF / (ωᵢ² − Ω² + 2iζᵢωᵢΩ)  [+ R F, the residual flexibility of the modes left
//! out, when the static correction is on],
//!
//! the unit-generalised-mass modal FRF (Chopra, *Dynamics of Structures*, §13.1; the same Hᵢ as
//! the periodic steady state). With Rayleigh damping and all modes this is the direct solution of
//! (K − Ω²M + iΩC) u = F, C = αM + βK.

use super::normal_modes::Modes;
use super::transient::{
    rotate_series, write_file, Damping, ModalBasis, ResponseError, StaticCorrection,
};
use crate::excitation::route::LoadPoint;
use faer::Mat;
use nalgebra::{Complex, Matrix3, Vector3};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

/// A harmonic load F e^{iΩt} at a grid: complex amplitude per basic direction (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicLoad {
    pub node: u32,
    pub force: Vector3<Complex<f64>>,
}

/// Settings of a frequency response.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfOptions {
    /// Use the lowest `modes` modes; `None`: all.
    pub modes: Option<usize>,
    pub damping: Damping,
    /// Range (Hz) and number of intervals: `steps + 1` frequencies, both ends included.
    pub from_hz: f64,
    pub to_hz: f64,
    pub steps: usize,
    pub outputs: Vec<u32>,
    pub statics: Option<StaticCorrection>,
}

/// Complex response amplitudes at output grids over frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Frf {
    pub frequencies_hz: Vec<f64>,
    pub points: Vec<u32>,
    pub names: Vec<String>,
    /// Natural frequencies (Hz) of the modes used.
    pub natural_hz: Vec<f64>,
    /// `response[point][direction][frequency]`: complex displacement amplitude (m per load).
    pub response: Vec<[Vec<Complex<f64>>; 3]>,
    /// `global` or the body the translations are resolved in.
    pub frame: String,
    /// Relative static error of the modal model at the outputs for the load (its real or
    /// imaginary part, the larger); `None` without the static flexibility.
    pub static_error: Option<f64>,
}

/// The frequency response to `loads` (each grid at most once).
pub fn frf(
    modes: &Modes,
    loads: &[HarmonicLoad],
    options: &FrfOptions,
) -> Result<Frf, ResponseError> {
    let (a, b, steps) = (options.from_hz, options.to_hz, options.steps);
    if !(a.is_finite() && a >= 0.0) {
        return Err(ResponseError::BadParameter {
            name: "from_hz",
            value: a,
            expected: "a frequency ≥ 0 Hz",
        });
    }
    if !(b.is_finite() && b > a) {
        return Err(ResponseError::BadParameter {
            name: "to_hz",
            value: b,
            expected: "a frequency above from_hz",
        });
    }
    if steps == 0 {
        return Err(ResponseError::BadParameter {
            name: "steps",
            value: 0.0,
            expected: "a positive number of frequency intervals",
        });
    }
    let points: Vec<LoadPoint> = loads.iter().map(|l| LoadPoint::node(l.node)).collect();
    let basis = ModalBasis::new(
        modes,
        options.modes,
        &options.damping,
        &points,
        &options.outputs,
        options.statics.as_ref(),
    )?;
    let n = basis.modes();
    let part = |f: fn(&Complex<f64>) -> f64| -> Mat<f64> {
        Mat::from_fn(1, 3 * loads.len(), |_, c| f(&loads[c / 3].force[c % 3]))
    };
    let (fr, fi) = (part(|c| c.re), part(|c| c.im));
    let (pr, pi) = (
        basis.modal_forces(fr.as_ref()),
        basis.modal_forces(fi.as_ref()),
    );
    let p: Vec<Complex<f64>> = (0..n)
        .map(|i| Complex::new(pr[(0, i)], pi[(0, i)]))
        .collect();
    // Quasi-static residual R F (frequency independent), zero when the correction is off.
    let residual = |f: &Mat<f64>| {
        basis
            .residual(&f.row(0).iter().copied().collect::<Vec<_>>())
            .unwrap_or_else(|| vec![0.0; 3 * options.outputs.len()])
    };
    let (rr, ri) = (residual(&fr), residual(&fi));
    let frequencies_hz: Vec<f64> = (0..=steps)
        .map(|k| a + (b - a) * k as f64 / steps as f64)
        .collect();
    let outputs = options.outputs.len();
    let mut response: Vec<[Vec<Complex<f64>>; 3]> = (0..outputs)
        .map(|_| std::array::from_fn(|_| Vec::with_capacity(frequencies_hz.len())))
        .collect();
    let mut q = vec![Complex::new(0.0, 0.0); n];
    for &f in &frequencies_hz {
        let w = 2.0 * PI * f;
        for i in 0..n {
            let (wi, z) = (basis.omega[i], basis.zeta[i]);
            q[i] = p[i] / Complex::new(wi * wi - w * w, 2.0 * z * wi * w);
        }
        for (o, store) in response.iter_mut().enumerate() {
            for (d, s) in store.iter_mut().enumerate() {
                let r = 3 * o + d;
                let u: Complex<f64> = (0..n).map(|i| q[i] * basis.at_outputs[(r, i)]).sum();
                s.push(u + Complex::new(rr[r], ri[r]));
            }
        }
    }
    let norm = |m: &Mat<f64>| m.row(0).iter().map(|x| x * x).sum::<f64>();
    let larger = if norm(&fr) >= norm(&fi) { fr } else { fi };
    let static_error = basis.static_error(&larger.row(0).iter().copied().collect::<Vec<_>>());
    Ok(Frf {
        frequencies_hz,
        points: options.outputs.clone(),
        names: options.outputs.iter().map(u32::to_string).collect(),
        natural_hz: basis.omega.iter().map(|w| w / (2.0 * PI)).collect(),
        response,
        frame: "global".into(),
        static_error,
    })
}

impl Frf {
    /// Gives the outputs the names the user used for them (one per output).
    pub fn with_names(mut self, names: Vec<String>) -> Self {
        debug_assert_eq!(names.len(), self.points.len());
        self.names = names;
        self
    }

    /// The translations resolved in the frame with axes (columns, basic components) `axes`.
    pub fn in_frame(mut self, axes: &Matrix3<f64>, name: &str) -> Self {
        rotate_series(&mut self.response, axes);
        self.frame = name.to_string();
        self
    }

    /// The complex amplitudes at output `point` in direction 0..3.
    pub fn series(&self, point: u32, direction: usize) -> Option<&[Complex<f64>]> {
        let i = self.points.iter().position(|&p| p == point)?;
        self.response[i].get(direction).map(Vec::as_slice)
    }

    /// |u| at each frequency.
    pub fn magnitude(&self, point: u32, direction: usize) -> Option<Vec<f64>> {
        Some(
            self.series(point, direction)?
                .iter()
                .map(|c| c.norm())
                .collect(),
        )
    }

    /// arg u in degrees, (−180, 180], at each frequency.
    pub fn phase_deg(&self, point: u32, direction: usize) -> Option<Vec<f64>> {
        Some(
            self.series(point, direction)?
                .iter()
                .map(|c| c.arg().to_degrees())
                .collect(),
        )
    }

    /// CSV text: `f,<p>.ux_mag,<p>.ux_phase,…` (m, degrees) per output p and direction, one row
    /// per frequency (Hz).
    pub fn csv_text(&self) -> String {
        let mut out = String::from("f");
        for p in &self.names {
            for d in ['x', 'y', 'z'] {
                let _ = write!(out, ",{p}.u{d}_mag,{p}.u{d}_phase");
            }
        }
        out.push('\n');
        for (k, f) in self.frequencies_hz.iter().enumerate() {
            let _ = write!(out, "{f}");
            for store in &self.response {
                for s in store {
                    let _ = write!(out, ",{:e},{}", s[k].norm(), s[k].arg().to_degrees());
                }
            }
            out.push('\n');
        }
        out
    }

    /// Writes [`Frf::csv_text`] atomically.
    pub fn to_csv(&self, path: &Path) -> Result<(), ResponseError> {
        write_file(path, self.csv_text().as_bytes())
    }
}
