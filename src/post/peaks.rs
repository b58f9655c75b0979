//! Spectral peaks and what they belong to (docs/theory.md, "Post-processing"): the largest local
//! maxima of an amplitude spectrum, refined between bins for the window used, each labelled with
//! the nearest pumping harmonic k·f and the nearest natural frequency of the response's modes.
//!
//! Refinement (Grandke, *Interpolation algorithms for discrete Fourier transforms of weighted
//! signals*, IEEE Trans. Instrum. Meas. 32(2), 1983): for a single line between bins k and k ± 1,
//! the ratio α = A_{k±1}/A_k of the larger neighbour to the maximum gives the offset δ ∈ [0, ½]
//! toward that neighbour and the amplitude lost on the bin, 1/G(δ):
//!
//! - Hann: δ = (2α − 1)/(α + 1), G(δ) = sin(πδ) / (πδ(1 − δ²));
//! - rectangular: δ = α/(1 + α), G(δ) = sin(πδ) / (πδ).
//!
//! A spectrum read from a file (window unknown) is taken at its bins.

use super::spectrum::{Spectrum, SpectrumOptions, Window};
use super::table::{Cell, Table};
use super::PostError;
use crate::solve::transient::Response;
use std::f64::consts::PI;

/// Local maxima below this fraction of the largest amplitude are rounding noise, not peaks.
const NOISE: f64 = 1e-9;

/// The pumping harmonic nearest to a peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Order k ≥ 1.
    pub k: u32,
    /// k·f (Hz).
    pub frequency_hz: f64,
}

/// The natural frequency nearest to a peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestMode {
    /// Mode number, 1-based as in Nastran tables.
    pub mode: usize,
    pub frequency_hz: f64,
    /// (f_peak − f_mode)/f_mode.
    pub relative_difference: f64,
}

/// A spectral peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    pub frequency_hz: f64,
    pub amplitude: f64,
    /// `None` when the response has no pumping period.
    pub harmonic: Option<Harmonic>,
    /// `None` when the response has no modes.
    pub mode: Option<NearestMode>,
}

/// Which peaks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakOptions {
    /// How many (the largest).
    pub count: usize,
    /// Ignore peaks above this frequency.
    pub max_hz: Option<f64>,
}

/// The `count` largest local maxima of `spectrum` (bins 1 … len − 2, at most `max_hz`) as
/// (frequency, amplitude), refined between bins when the window is known; largest first.
pub fn largest_maxima(spectrum: &Spectrum, options: &PeakOptions) -> Vec<(f64, f64)> {
    let a = &spectrum.amplitude;
    let largest = a.iter().copied().fold(0.0, f64::max);
    let limit = options.max_hz.unwrap_or(f64::INFINITY);
    let mut found: Vec<(f64, f64)> = (1..a.len().saturating_sub(1))
        .filter(|&k| {
            a[k] > a[k - 1]
                && a[k] >= a[k + 1]
                && a[k] > NOISE * largest
                && spectrum.frequency_hz[k] <= limit
        })
        .map(|k| refine(spectrum, k))
        .collect();
    found.sort_by(|x, y| y.1.total_cmp(&x.1));
    found.truncate(options.count);
    found
}

/// Frequency and amplitude of the line whose maximum is bin `k` (see the module documentation).
fn refine(s: &Spectrum, k: usize) -> (f64, f64) {
    let (a, f) = (&s.amplitude, &s.frequency_hz);
    let Some(window) = s.window else {
        return (f[k], a[k]);
    };
    let side = if a[k + 1] >= a[k - 1] { 1.0 } else { -1.0 };
    let alpha = a[if side > 0.0 { k + 1 } else { k - 1 }] / a[k];
    let (delta, gain) = match window {
        Window::Hann => {
            let d = ((2.0 * alpha - 1.0) / (alpha + 1.0)).clamp(0.0, 0.5);
            (d, sinc(d) / (1.0 - d * d))
        }
        Window::Rectangular => {
            let d = (alpha / (1.0 + alpha)).clamp(0.0, 0.5);
            (d, sinc(d))
        }
    };
    (f[k] + side * delta * s.bin_hz(), a[k] / gain)
}

/// sin(πx)/(πx).
fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        (PI * x).sin() / (PI * x)
    }
}

/// Labels a peak at `frequency_hz` with the nearest harmonic k ≥ 1 of 1/`period` and the
/// nearest of `natural_hz`.
pub fn attribute(
    frequency_hz: f64,
    amplitude: f64,
    period: Option<f64>,
    natural_hz: &[f64],
) -> Peak {
    let harmonic = period.filter(|p| *p > 0.0).map(|p| {
        let f = 1.0 / p;
        let k = (frequency_hz / f).round().max(1.0);
        Harmonic {
            k: k as u32,
            frequency_hz: k * f,
        }
    });
    let mode = natural_hz
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1 - frequency_hz)
                .abs()
                .total_cmp(&(b.1 - frequency_hz).abs())
        })
        .map(|(i, &fm)| NearestMode {
            mode: i + 1,
            frequency_hz: fm,
            relative_difference: (frequency_hz - fm) / fm,
        });
    Peak {
        frequency_hz,
        amplitude,
        harmonic,
        mode,
    }
}

/// The largest peaks of the spectrum of output `point`, direction 0..3, labelled with the
/// response's pumping harmonics and natural frequencies; largest first.
pub fn peaks(
    r: &Response,
    point: u32,
    direction: usize,
    spectrum: &SpectrumOptions,
    options: &PeakOptions,
) -> Result<Vec<Peak>, PostError> {
    let s = Spectrum::of_response(r, point, direction, spectrum)?;
    Ok(largest_maxima(&s, options)
        .into_iter()
        .map(|(f, a)| attribute(f, a, r.period, &r.natural_hz))
        .collect())
}

/// The columns of a peak table (and the keys of the maps scripts get).
pub const PEAK_COLUMNS: [&str; 8] = [
    "peak",
    "frequency_hz",
    "amplitude",
    "harmonic",
    "harmonic_hz",
    "mode",
    "mode_hz",
    "mode_difference_pct",
];

/// A table of `peaks`, one row each: rank, frequency, amplitude, harmonic k and k·f, nearest
/// mode, its frequency and the difference in % of it.
pub fn peak_table(title: impl Into<String>, peaks: &[Peak]) -> Table {
    let mut t = Table::new(title, &PEAK_COLUMNS);
    for (i, p) in peaks.iter().enumerate() {
        let (k, kf) = p.harmonic.map_or((Cell::Empty, Cell::Empty), |h| {
            (Cell::Int(h.k.into()), Cell::Number(h.frequency_hz))
        });
        let (m, mf, md) = p.mode.map_or((Cell::Empty, Cell::Empty, Cell::Empty), |m| {
            (
                Cell::Int(m.mode as i64),
                Cell::Number(m.frequency_hz),
                Cell::Number(100.0 * m.relative_difference),
            )
        });
        t.push(vec![
            Cell::Int(i as i64 + 1),
            Cell::Number(p.frequency_hz),
            Cell::Number(p.amplitude),
            k,
            kf,
            m,
            mf,
            md,
        ]);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attribution_picks_the_nearest_harmonic_and_mode() {
        // Paper 000, §4: the X peak at 1.6 Hz is 6 × 0.267 Hz, next to the 9th mode (1.66 Hz).
        let natural = [0.2, 0.3, 0.54, 0.7, 0.9, 1.1, 1.3, 1.45, 1.66, 1.75, 1.86];
        let p = attribute(1.6, 1.0, Some(1.0 / 0.267), &natural);
        let h = p.harmonic.unwrap();
        assert_eq!(h.k, 6);
        assert!((h.frequency_hz - 1.602).abs() < 1e-12);
        let m = p.mode.unwrap();
        assert_eq!((m.mode, m.frequency_hz), (9, 1.66));
        assert!((m.relative_difference - (1.6 - 1.66) / 1.66).abs() < 1e-15);
        // Below half the pumping frequency the nearest harmonic is still the first.
        assert_eq!(
            attribute(0.05, 1.0, Some(1.0 / 0.267), &[])
                .harmonic
                .unwrap()
                .k,
            1
        );
        assert_eq!(attribute(0.05, 1.0, None, &[]).mode, None);
    }

    /// A line a fraction of a bin off: the refined frequency and amplitude are those of the line.
    #[test]
    fn refinement_recovers_an_off_bin_line() {
        let (n, dt) = (4096, 0.01);
        let df = 1.0 / (n as f64 * dt);
        for window in [Window::Hann, Window::Rectangular] {
            for offset in [0.0, 0.13, 0.37, 0.5] {
                let f = (200.0 + offset) * df;
                let x: Vec<f64> = (0..n)
                    .map(|j| 0.8 * (2.0 * PI * f * j as f64 * dt + 1.0).sin())
                    .collect();
                let s = Spectrum::of_samples(&x, dt, window).unwrap();
                let opts = PeakOptions {
                    count: 1,
                    max_hz: None,
                };
                let (fp, ap) = largest_maxima(&s, &opts)[0];
                assert!(
                    (fp - f).abs() < 0.01 * df,
                    "{window:?} {offset}: {fp} vs {f}"
                );
                assert!((ap / 0.8 - 1.0).abs() < 2e-3, "{window:?} {offset}: {ap}");
            }
        }
    }
}
