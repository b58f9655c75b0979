//! Single-sided amplitude spectrum of a uniformly sampled record (docs/theory.md,
//! "Post-processing"): mean removed, optionally Hann-windowed, real FFT (`realfft`), scaled so
//! that a sine of amplitude A on a bin reads A.
//!
//! With N samples x_n, window w_n and X_k = Σ (x_n − x̄) w_n e^{−2πikn/N}, the amplitude at
//! f_k = k/(NΔt), k = 0 … ⌊N/2⌋, is
//!
//! A_k = c_k |X_k| / Σw_n,  c_k = 2 except c_0 = 1 and, for even N, c_{N/2} = 1,
//!
//! (Σw_n = N for the rectangular window; Σw_n = N/2 for the periodic Hann window
//! w_n = ½(1 − cos 2πn/N): its amplitude correction is the factor 2 of its coherent gain ½.)

use super::steady::{uniform_step, Steady};
use super::PostError;
use crate::solve::transient::{Quantity, Response};
use realfft::RealFftPlanner;
use std::f64::consts::PI;
use std::fmt::Write as _;

/// The data window applied before the transform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// Periodic Hann: low leakage for records that are not a whole number of periods (transient
    /// runs); on a whole number of periods it still reads exact amplitudes on the harmonic bins
    /// (each line spreads to its two neighbours only), so it is the default.
    #[default]
    Hann,
    /// No window: exact lines for an exactly periodic record over a whole number of periods,
    /// strong leakage otherwise.
    Rectangular,
}

impl Window {
    fn weight(self, n: usize, len: usize) -> f64 {
        match self {
            Window::Hann => 0.5 * (1.0 - (2.0 * PI * n as f64 / len as f64).cos()),
            Window::Rectangular => 1.0,
        }
    }
}

/// What to transform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpectrumOptions {
    pub quantity: Quantity,
    pub window: Window,
}

impl Default for SpectrumOptions {
    fn default() -> Self {
        SpectrumOptions {
            quantity: Quantity::Displacement,
            window: Window::Hann,
        }
    }
}

/// An amplitude spectrum: frequencies (Hz, increasing) and amplitudes (the record's unit).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    pub frequency_hz: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// The window it was computed with; `None` for a spectrum read from a file (its bins are
    /// taken as they are).
    pub window: Option<Window>,
}

impl Spectrum {
    /// The spectrum of `values` sampled every `dt` seconds.
    pub fn of_samples(values: &[f64], dt: f64, window: Window) -> Result<Self, PostError> {
        let len = values.len();
        if len < 4 {
            return Err(PostError::TooShort(len));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PostError::BadParameter {
                name: "dt",
                value: dt,
                expected: "a positive sampling step",
            });
        }
        let mean = values.iter().sum::<f64>() / len as f64;
        let weights: Vec<f64> = (0..len).map(|n| window.weight(n, len)).collect();
        let gain: f64 = weights.iter().sum();
        let mut input: Vec<f64> = values
            .iter()
            .zip(&weights)
            .map(|(x, w)| (x - mean) * w)
            .collect();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(len);
        let mut output = fft.make_output_vec();
        fft.process(&mut input, &mut output)
            .expect("the buffers come from the plan, so their lengths are right");
        let bins = output.len();
        let amplitude = output
            .iter()
            .enumerate()
            .map(|(k, x)| {
                let edge = k == 0 || (len.is_multiple_of(2) && k == bins - 1);
                (if edge { 1.0 } else { 2.0 }) * x.norm() / gain
            })
            .collect();
        let df = 1.0 / (len as f64 * dt);
        Ok(Spectrum {
            frequency_hz: (0..bins).map(|k| k as f64 * df).collect(),
            amplitude,
            window: Some(window),
        })
    }

    /// The spectrum of `options.quantity` at output grid `point`, direction 0..3, over the
    /// steady window (see [`Steady::of`]); the sampling must be uniform.
    pub fn of_response(
        r: &Response,
        point: u32,
        direction: usize,
        options: &SpectrumOptions,
    ) -> Result<Self, PostError> {
        let s = Steady::of(r, options.quantity, point, direction)?;
        if s.values.len() < 4 {
            return Err(PostError::TooShort(s.values.len()));
        }
        let dt = uniform_step(s.times)?;
        Spectrum::of_samples(s.values, dt, options.window)
    }

    /// The bin width (Hz), when the bins are uniform.
    pub fn bin_hz(&self) -> f64 {
        match self.frequency_hz.as_slice() {
            [a, b, ..] => b - a,
            _ => 0.0,
        }
    }
}

/// CSV text of the spectra of every output: `frequency_hz,<p>.ux,<p>.uy,<p>.uz,…` (`.v…`, `.a…`
/// for velocity and acceleration, as in the time-history CSV), one row per frequency.
pub fn spectra_csv(r: &Response, options: &SpectrumOptions) -> Result<String, PostError> {
    let prefix = match options.quantity {
        Quantity::Displacement => 'u',
        Quantity::Velocity => 'v',
        Quantity::Acceleration => 'a',
    };
    let mut columns = Vec::new();
    let mut out = String::from("frequency_hz");
    for (&p, name) in r.points.iter().zip(&r.names) {
        for (d, c) in ['x', 'y', 'z'].iter().enumerate() {
            columns.push(Spectrum::of_response(r, p, d, options)?);
            let _ = write!(out, ",{name}.{prefix}{c}");
        }
    }
    out.push('\n');
    if let Some(first) = columns.first() {
        for (k, f) in first.frequency_hz.iter().enumerate() {
            let _ = write!(out, "{f:e}");
            for s in &columns {
                let _ = write!(out, ",{:e}", s.amplitude[k]);
            }
            out.push('\n');
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cosine on bin 3 of 16 samples: exact amplitude with both windows, and the Hann window
    /// puts half of it on each neighbour.
    #[test]
    fn a_line_on_a_bin_reads_its_amplitude() {
        let n = 16;
        let x: Vec<f64> = (0..n)
            .map(|j| 1.5 + 0.7 * (2.0 * PI * 3.0 * j as f64 / n as f64 + 0.4).cos())
            .collect();
        let rect = Spectrum::of_samples(&x, 0.5, Window::Rectangular).unwrap();
        assert_eq!(rect.amplitude.len(), 9);
        assert!((rect.frequency_hz[3] - 3.0 / 8.0).abs() < 1e-15);
        assert!((rect.amplitude[3] - 0.7).abs() < 1e-14);
        assert!(rect.amplitude[0].abs() < 1e-14 && rect.amplitude[2].abs() < 1e-14);
        let hann = Spectrum::of_samples(&x, 0.5, Window::Hann).unwrap();
        assert!((hann.amplitude[3] - 0.7).abs() < 1e-14);
        assert!((hann.amplitude[2] - 0.35).abs() < 1e-14);
        assert!((hann.amplitude[4] - 0.35).abs() < 1e-14);
        assert!(hann.amplitude[6].abs() < 1e-14);
    }

    /// The Nyquist line of an even record is not doubled: x = A(−1)ⁿ reads A.
    #[test]
    fn the_nyquist_line_is_single() {
        let x: Vec<f64> = (0..8)
            .map(|j| if j % 2 == 0 { 2.0 } else { -2.0 })
            .collect();
        let s = Spectrum::of_samples(&x, 1.0, Window::Rectangular).unwrap();
        assert!((s.amplitude[4] - 2.0).abs() < 1e-14);
        assert!((s.frequency_hz[4] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn too_short_or_bad_step_is_an_error() {
        assert_eq!(
            Spectrum::of_samples(&[1.0, 2.0, 3.0], 0.1, Window::Hann),
            Err(PostError::TooShort(3))
        );
        assert!(Spectrum::of_samples(&[1.0; 8], 0.0, Window::Hann).is_err());
    }
}
