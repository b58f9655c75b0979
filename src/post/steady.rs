//! The steady window of a response component: the samples that the spectrum, peak and rms are
//! taken over (the last [`STEADY_PERIODS`](crate::solve::transient::STEADY_PERIODS) pumping
//! periods, or the whole record, as [`Response::steady_start`] chooses).

use super::PostError;
use crate::solve::transient::{Quantity, Response};

/// Samples of one component over the steady window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steady<'a> {
    pub times: &'a [f64],
    pub values: &'a [f64],
}

impl<'a> Steady<'a> {
    /// `quantity` at output grid `point`, direction 0..3 (X, Y, Z), over the steady window.
    ///
    /// When the window closes a whole number of pumping periods (its last sample lies a multiple
    /// of the period after its first, as in a periodic steady state sampled with both ends), the
    /// last sample repeats the first of a periodic signal and is left out, so that the samples
    /// are one exact period of the discrete Fourier transform.
    pub fn of(
        r: &'a Response,
        quantity: Quantity,
        point: u32,
        direction: usize,
    ) -> Result<Self, PostError> {
        let series = r
            .series(quantity, point, direction)
            .ok_or(PostError::NoSeries { point, direction })?;
        let start = r.steady_start();
        let mut n = series.len().min(r.times.len());
        if let (Some(period), true) = (r.period, n > start + 1) {
            let span = r.times[n - 1] - r.times[start];
            let whole = (span / period).round();
            let step = span / (n - 1 - start) as f64;
            if whole >= 1.0 && (span - whole * period).abs() <= 1e-6 * step {
                n -= 1;
            }
        }
        Ok(Steady {
            times: &r.times[start..n],
            values: &series[start..n],
        })
    }
}

/// The step of uniformly spaced `times` (each step within 10⁻⁶ of the mean step); an error names
/// the first step that is not.
pub fn uniform_step(times: &[f64]) -> Result<f64, PostError> {
    if times.len() < 2 {
        return Err(PostError::TooShort(times.len()));
    }
    let mean = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    if !(mean.is_finite() && mean > 0.0) {
        return Err(PostError::NonUniform {
            index: 1,
            step: times[1] - times[0],
            mean,
        });
    }
    match times
        .windows(2)
        .position(|w| ((w[1] - w[0]) - mean).abs() > 1e-6 * mean)
    {
        Some(i) => Err(PostError::NonUniform {
            index: i + 1,
            step: times[i + 1] - times[i],
            mean,
        }),
        None => Ok(mean),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_uniform_step_is_named() {
        assert!((uniform_step(&[0.0, 0.1, 0.2, 0.3]).unwrap() - 0.1).abs() < 1e-15);
        let err = uniform_step(&[0.0, 0.1, 0.25, 0.3]).unwrap_err();
        assert!(
            matches!(err, PostError::NonUniform { index: 2, .. }),
            "{err}"
        );
    }
}
