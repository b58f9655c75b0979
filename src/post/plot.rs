//! The SVG picture of a response, laid out like Figure 12 of papers/000: one row per direction
//! (X, Y, Z), the displacement history of every output on the left and its amplitude spectrum
//! (steady window) on the right, with the natural frequencies of the response's modes drawn as
//! vertical lines.

use super::spectrum::{Spectrum, Window};
use super::PostError;
use crate::solve::transient::{Quantity, Response};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// The colour of the natural-frequency lines.
pub const MODE_COLOUR: RGBColor = RGBColor(90, 120, 160);

/// Picture settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotOptions {
    pub window: Window,
    /// Upper end of the frequency axis; `None`: 1.2 × the highest natural frequency, at most the
    /// Nyquist frequency (the Nyquist frequency when the response has no modes).
    pub max_hz: Option<f64>,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            window: Window::Hann,
            max_hz: None,
        }
    }
}

/// (min, max) of `values` padded by 5 %, with a visible range for a constant line.
pub(super) fn range<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
        (lo.min(x), hi.max(x))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05)
        .max(hi.abs().max(lo.abs()) * 1e-3)
        .max(1e-12);
    (lo - pad, hi + pad)
}

/// The SVG text, 1400 × 1050 px.
pub fn svg(r: &Response, options: &PlotOptions) -> Result<String, PostError> {
    if r.times.len() < 2 {
        return Err(PostError::TooShort(r.times.len()));
    }
    // The spectra first, so that a bad record fails before drawing.
    let spectra: Vec<[Spectrum; 3]> = r
        .points
        .iter()
        .map(|&p| -> Result<[Spectrum; 3], PostError> {
            let s = |d| {
                Spectrum::of_response(
                    r,
                    p,
                    d,
                    &super::spectrum::SpectrumOptions {
                        quantity: Quantity::Displacement,
                        window: options.window,
                    },
                )
            };
            Ok([s(0)?, s(1)?, s(2)?])
        })
        .collect::<Result<_, _>>()?;
    let nyquist = spectra
        .first()
        .and_then(|s| s[0].frequency_hz.last().copied())
        .unwrap_or(1.0);
    let max_hz = match options.max_hz {
        Some(f) if f.is_finite() && f > 0.0 => f,
        Some(f) => {
            return Err(PostError::BadParameter {
                name: "max_hz",
                value: f,
                expected: "a positive frequency",
            })
        }
        None => r
            .natural_hz
            .last()
            .map_or(nyquist, |&f| (1.2 * f).min(nyquist)),
    };
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (1400, 1050)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let panels = root.split_evenly((3, 2));
        for (d, dir) in ["X", "Y", "Z"].iter().enumerate() {
            history(&panels[2 * d], r, d, dir)?;
            spectrum_panel(&panels[2 * d + 1], r, &spectra, d, dir, max_hz)?;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(text)
}

pub(super) fn plot_error(e: impl std::fmt::Display) -> PostError {
    PostError::Plot(e.to_string())
}

/// Displacement against time, one line per output, with a legend.
fn history(
    area: &DrawingArea<SVGBackend, Shift>,
    r: &Response,
    d: usize,
    dir: &str,
) -> Result<(), PostError> {
    let series: Vec<&[f64]> = r
        .points
        .iter()
        .filter_map(|&p| r.series(Quantity::Displacement, p, d))
        .collect();
    let (lo, hi) = range(series.iter().flat_map(|s| s.iter()));
    let (t0, t1) = (r.times[0], r.times[r.times.len() - 1]);
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{dir}: displacement"), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(75)
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("u (m)")
        .draw()
        .map_err(plot_error)?;
    for (k, (s, name)) in series.iter().zip(&r.names).enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(
                r.times.iter().copied().zip(s.iter().copied()),
                colour.stroke_width(1),
            ))
            .map_err(plot_error)?
            .label(format!("{name}.u{}", dir.to_lowercase()))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(plot_error)?;
    Ok(())
}

/// Amplitude against frequency up to `max_hz`, one line per output, natural frequencies marked.
fn spectrum_panel(
    area: &DrawingArea<SVGBackend, Shift>,
    r: &Response,
    spectra: &[[Spectrum; 3]],
    d: usize,
    dir: &str,
    max_hz: f64,
) -> Result<(), PostError> {
    let visible = |s: &Spectrum| -> Vec<(f64, f64)> {
        s.frequency_hz
            .iter()
            .copied()
            .zip(s.amplitude.iter().copied())
            .take_while(|&(f, _)| f <= max_hz)
            .collect()
    };
    let lines: Vec<Vec<(f64, f64)>> = spectra.iter().map(|s| visible(&s[d])).collect();
    let top = lines
        .iter()
        .flatten()
        .map(|p| p.1)
        .fold(0.0, f64::max)
        .max(1e-12)
        * 1.05;
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{dir}: amplitude spectrum"), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..max_hz, 0.0..top)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("f (Hz)")
        .y_desc("amplitude (m)")
        .draw()
        .map_err(plot_error)?;
    for &f in r.natural_hz.iter().filter(|&&f| f <= max_hz) {
        chart
            .draw_series(LineSeries::new(
                [(f, 0.0), (f, top)],
                MODE_COLOUR.mix(0.7).stroke_width(1),
            ))
            .map_err(plot_error)?;
    }
    for (k, line) in lines.into_iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(line, colour.stroke_width(1)))
            .map_err(plot_error)?;
    }
    Ok(())
}

/// Writes [`svg`] to `path` atomically.
pub fn write_svg(r: &Response, path: &Path, options: &PlotOptions) -> Result<(), PostError> {
    super::write_text(path, &svg(r, options)?)
}
