//! Single values of a component over the steady window: peak |u|, rms about the mean, and the
//! summary table of a response (amplitude, peak, rms and dominant frequency per output and
//! direction).

use super::peaks::{largest_maxima, PeakOptions};
use super::spectrum::{Spectrum, SpectrumOptions};
use super::steady::Steady;
use super::table::{Cell, Table};
use super::PostError;
use crate::solve::transient::{Quantity, Response};

/// max |x|.
pub fn peak_of(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// √(mean (x − x̄)²); 0 for no samples.
pub fn rms_of(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// max |u| of the displacement at output `point`, direction 0..3, over the steady window.
pub fn peak(r: &Response, point: u32, direction: usize) -> Result<f64, PostError> {
    Ok(peak_of(
        Steady::of(r, Quantity::Displacement, point, direction)?.values,
    ))
}

/// The rms about the mean of the displacement at output `point`, direction 0..3, over the
/// steady window (a whole number of periods when the record allows, see [`Steady::of`]).
pub fn rms(r: &Response, point: u32, direction: usize) -> Result<f64, PostError> {
    Ok(rms_of(
        Steady::of(r, Quantity::Displacement, point, direction)?.values,
    ))
}

/// Per output and direction: amplitude ((max − min)/2), peak |u|, rms, and the frequency of the
/// largest spectral peak (Hann window) with its harmonic and nearest mode.
pub fn summary(r: &Response) -> Result<Table, PostError> {
    let title = format!(
        "Response: {} outputs, {} samples over {:.4} s; steady window from t = {:.4} s",
        r.points.len(),
        r.times.len(),
        r.times.last().copied().unwrap_or(0.0),
        r.times.get(r.steady_start()).copied().unwrap_or(0.0),
    );
    let mut t = Table::new(
        title,
        &[
            "output",
            "dir",
            "amplitude",
            "peak",
            "rms",
            "dominant_hz",
            "harmonic",
            "mode",
        ],
    );
    for (&point, name) in r.points.iter().zip(&r.names) {
        for (d, dir) in ["x", "y", "z"].iter().enumerate() {
            let s = Steady::of(r, Quantity::Displacement, point, d)?;
            let dominant = match Spectrum::of_response(r, point, d, &SpectrumOptions::default()) {
                Ok(s) => largest_maxima(
                    &s,
                    &PeakOptions {
                        count: 1,
                        max_hz: None,
                    },
                )
                .first()
                .map(|&(f, a)| super::peaks::attribute(f, a, r.period, &r.natural_hz)),
                // A record too short or not uniform still gets its time-domain values.
                Err(PostError::TooShort(_) | PostError::NonUniform { .. }) => None,
                Err(e) => return Err(e),
            };
            let (f, k, m) = dominant.map_or((Cell::Empty, Cell::Empty, Cell::Empty), |p| {
                (
                    Cell::Number(p.frequency_hz),
                    p.harmonic.map_or(Cell::Empty, |h| Cell::Int(h.k.into())),
                    p.mode.map_or(Cell::Empty, |m| Cell::Int(m.mode as i64)),
                )
            });
            t.push(vec![
                Cell::Text(name.clone()),
                Cell::Text(dir.to_string()),
                r.amplitude(point, d).map_or(Cell::Empty, Cell::Number),
                Cell::Number(peak_of(s.values)),
                Cell::Number(rms_of(s.values)),
                f,
                k,
                m,
            ]);
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn rms_of_a_sine_over_whole_periods() {
        // 7 periods in 1008 samples: the crests fall on samples 36, 180, …
        let n = 1008;
        let x: Vec<f64> = (0..n)
            .map(|j| 3.0 + 2.0 * (2.0 * PI * 7.0 * j as f64 / n as f64).sin())
            .collect();
        assert!((rms_of(&x) - 2.0 / 2f64.sqrt()).abs() < 1e-12);
        assert!((peak_of(&x) - 5.0).abs() < 1e-12);
    }
}
