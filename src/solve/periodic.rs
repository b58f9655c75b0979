//! Exact periodic steady state (design.md, "Dynamic response"): the excitation's Fourier series
//! F(t) = F̄ + Σₕ Re(Cₕ e^{ihΩt}) through the modal frequency response of unit-generalised-mass
//! modes, Hᵢ(Ω) = 1/(ωᵢ² − Ω² + 2iζᵢωᵢΩ):
//!
//! qᵢ(t) = φᵢᵀF̄/ωᵢ² + Σₕ Re(Hᵢ(hΩ) φᵢᵀCₕ e^{ihΩt}),
//!
//! with q̇ and q̈ from the factors ihΩ and −(hΩ)². No start-up transient: this is the limit of a
//! long transient run with the same modes and damping.

use super::normal_modes::Modes;
use super::transient::{Damping, ModalBasis, Response, ResponseError};
use crate::excitation::route::LoadPoint;
use crate::excitation::{Excitation, FourierSeries};
use nalgebra::Complex;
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
    )?;
    let n = basis.omega.len();
    let big_omega = 2.0 * PI * f;
    let mean: Vec<f64> = basis
        .modal_forces(&series.mean)?
        .iter()
        .zip(&basis.omega)
        .map(|(p, w)| p / (w * w))
        .collect();
    // Modal complex amplitude of each harmonic: Hᵢ(hΩ)·φᵢᵀCₕ.
    let harmonics: Vec<Vec<Complex<f64>>> = series
        .coefficients
        .iter()
        .enumerate()
        .map(|(k, c)| {
            if c.len() != loads.len() {
                return Err(ResponseError::LoadCount {
                    points: loads.len(),
                    forces: c.len(),
                });
            }
            let w = big_omega * (k + 1) as f64;
            Ok((0..n)
                .map(|i| {
                    let p: Complex<f64> = c
                        .iter()
                        .zip(&basis.at_loads)
                        .map(|(c, phi)| c.x * phi[i].x + c.y * phi[i].y + c.z * phi[i].z)
                        .sum();
                    let (wi, z) = (basis.omega[i], basis.zeta[i]);
                    p / Complex::new(wi * wi - w * w, 2.0 * z * wi * w)
                })
                .collect())
        })
        .collect::<Result<_, _>>()?;
    let period = 1.0 / f;
    let samples = options.periods * options.samples_per_period;
    let mut response = Response::empty(&options.outputs, &basis, Some(period), samples + 1);
    for j in 0..=samples {
        let t = period * j as f64 / options.samples_per_period as f64;
        let (mut q, mut v, mut a) = (mean.clone(), vec![0.0; n], vec![0.0; n]);
        for (k, h) in harmonics.iter().enumerate() {
            let w = big_omega * (k + 1) as f64;
            let e = Complex::from_polar(1.0, w * t);
            for i in 0..n {
                let x = h[i] * e;
                q[i] += x.re;
                v[i] += (x * Complex::new(0.0, w)).re;
                a[i] -= w * w * x.re;
            }
        }
        response.push(t, &basis, &q, &v, &a);
    }
    Ok(response)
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
