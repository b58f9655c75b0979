//! Exact periodic steady state (design.md, "Dynamic response"): the excitation's Fourier series
//! F(t) = F̄ + Σₕ Re(Cₕ e^{ihΩt}) through the modal frequency response of unit-generalised-mass
//! modes, Hᵢ(Ω) = 1/(ωᵢ² − Ω² + 2iζᵢωᵢΩ):
//!
//! qᵢ(t) = φᵢᵀF̄/ωᵢ² + Σₕ Re(Hᵢ(hΩ) φᵢᵀCₕ e^{ihΩt}),
//!
//! with q̇ and q̈ from the factors ihΩ and −(hΩ)². No start-up transient: this is the limit of a
//! long transient run with the same modes and damping.

use super::normal_modes::Modes;
use super::transient::{to_row, Damping, ModalBasis, Response, ResponseError, StaticCorrection};
use crate::excitation::route::LoadPoint;
use crate::excitation::{Excitation, FourierSeries};
use faer::Mat;
use nalgebra::{Complex, Vector3};
use std::f64::consts::PI;

/// Harmonics of a pumping excitation whose condition does not truncate its waveform.
pub const DEFAULT_HARMONICS: usize = 50;

/// Settings of a periodic steady-state run.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOptions {
    /// Use the lowest `modes` modes; `None`: all.
    pub modes: Option<usize>,
    pub damping: Damping,
    pub outputs: Vec<u32>,
    /// Periods sampled (from t = 0).
    pub periods: usize,
    pub samples_per_period: usize,
    /// Static flexibility for the static error and the residual correction.
    pub statics: Option<StaticCorrection>,
}

/// The steady state under `series` at `loads`, sampled at `samples_per_period` points per period
/// over `periods` periods (both ends included).
pub fn periodic(
    modes: &Modes,
    loads: &[LoadPoint],
    series: &FourierSeries,
    options: &PeriodicOptions,
) -> Result<Response, ResponseError> {
    let f = series.frequency;
    if !(f.is_finite() && f > 0.0) {
        return Err(ResponseError::BadParameter {
            name: "frequency",
            value: f,
            expected: "a positive fundamental frequency in Hz",
        });
    }
    for (name, value) in [
        ("periods", options.periods),
        ("samples_per_period", options.samples_per_period),
    ] {
        if value == 0 {
            return Err(ResponseError::BadParameter {
                name,
                value: 0.0,
                expected: "a positive count",
            });
        }
    }
    let basis = ModalBasis::new(
        modes,
        options.modes,
        &options.damping,
        loads,
        &options.outputs,
        options.statics.as_ref(),
    )?;
    let n = basis.modes();
    let big_omega = 2.0 * PI * f;
    let pm = basis.modal_forces(to_row(&series.mean, loads.len())?.as_ref());
    let mean: Vec<f64> = (0..n)
        .map(|i| pm[(0, i)] / (basis.omega[i] * basis.omega[i]))
        .collect();
    // Modal complex amplitude of each harmonic: Hᵢ(hΩ)·φᵢᵀCₕ.
    let harmonics: Vec<Vec<Complex<f64>>> = series
        .coefficients
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let re: Vec<Vector3<f64>> = c.iter().map(|c| c.map(|x| x.re)).collect();
            let im: Vec<Vector3<f64>> = c.iter().map(|c| c.map(|x| x.im)).collect();
            let (pr, pi) = (
                basis.modal_forces(to_row(&re, loads.len())?.as_ref()),
                basis.modal_forces(to_row(&im, loads.len())?.as_ref()),
            );
            let w = big_omega * (k + 1) as f64;
            Ok((0..n)
                .map(|i| {
                    let (wi, z) = (basis.omega[i], basis.zeta[i]);
                    Complex::new(pr[(0, i)], pi[(0, i)])
                        / Complex::new(wi * wi - w * w, 2.0 * z * wi * w)
                })
                .collect())
        })
        .collect::<Result<_, ResponseError>>()?;
    let period = 1.0 / f;
    let samples = options.periods * options.samples_per_period + 1;
    let times: Vec<f64> = (0..samples)
        .map(|j| period * j as f64 / options.samples_per_period as f64)
        .collect();
    let (mut q, mut v, mut a) = (
        Mat::<f64>::zeros(samples, n),
        Mat::<f64>::zeros(samples, n),
        Mat::<f64>::zeros(samples, n),
    );
    let mut forces = Mat::zeros(samples, 3 * loads.len());
    for (j, &t) in times.iter().enumerate() {
        for i in 0..n {
            q[(j, i)] = mean[i];
        }
        for (k, h) in harmonics.iter().enumerate() {
            let w = big_omega * (k + 1) as f64;
            let e = Complex::from_polar(1.0, w * t);
            for i in 0..n {
                let x = h[i] * e;
                q[(j, i)] += x.re;
                v[(j, i)] += (x * Complex::new(0.0, w)).re;
                a[(j, i)] -= w * w * x.re;
            }
        }
        for (l, x) in series.value(t).iter().enumerate() {
            for e in 0..3 {
                forces[(j, 3 * l + e)] = x[e];
            }
        }
    }
    let q: Vec<f64> = (0..n).flat_map(|i| q.col(i).iter().copied()).collect();
    Ok(Response::from_modal(
        times,
        &options.outputs,
        &basis,
        Some(period),
        q,
        [v.as_ref(), a.as_ref()],
        forces.as_ref(),
    ))
}

/// The steady state under a pumping excitation, its Fourier series truncated at the condition's
/// harmonics (or [`DEFAULT_HARMONICS`]).
pub fn run_periodic(
    modes: &Modes,
    excitation: &Excitation,
    options: &PeriodicOptions,
) -> Result<Response, ResponseError> {
    match excitation {
        Excitation::Pumping(p) => {
            let n = p.condition().harmonics.unwrap_or(DEFAULT_HARMONICS);
            periodic(modes, excitation.load_points(), &p.fourier(n), options)
        }
        Excitation::Table(_) => Err(ResponseError::NotPeriodic),
    }
}
