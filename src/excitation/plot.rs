//! SVG line plots of load histories (one line per chosen load point and component).

use super::{Excitation, ExcitationError};
use plotters::prelude::*;

/// One plotted line: load point index in [`Excitation::load_points`] and component (0 = fx,
/// 1 = fy, 2 = fz).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Line {
    pub point: usize,
    pub component: usize,
}

/// The SVG text of the force history of `lines` at `times` (at least two), 1000 × 600 px.
pub fn svg(exc: &Excitation, lines: &[Line], times: &[f64]) -> Result<String, ExcitationError> {
    let samples: Vec<Vec<f64>> = times
        .iter()
        .map(|&t| {
            let f = exc.forces_at(t);
            lines.iter().map(|l| f[l.point][l.component]).collect()
        })
        .collect();
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let (mut lo, mut hi) = samples
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    // A constant line still gets a visible range.
    let pad = ((hi - lo) * 0.05)
        .max(hi.abs().max(lo.abs()) * 1e-3)
        .max(1e-9);
    lo -= pad;
    hi += pad;
    let mut text = String::new();
    let draw_error = |e: &dyn std::fmt::Display| ExcitationError::Plot(e.to_string());
    {
        let root = SVGBackend::with_string(&mut text, (1000, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_error(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption("pipe loads", ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(|e| draw_error(&e))?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc("force (N)")
            .draw()
            .map_err(|e| draw_error(&e))?;
        let names = ["fx", "fy", "fz"];
        for (k, l) in lines.iter().enumerate() {
            let colour = Palette99::pick(k).to_rgba();
            let label = format!("{}.{}", exc.load_points()[l.point], names[l.component]);
            chart
                .draw_series(LineSeries::new(
                    times.iter().zip(&samples).map(|(&t, s)| (t, s[k])),
                    colour.stroke_width(2),
                ))
                .map_err(|e| draw_error(&e))?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| draw_error(&e))?;
        root.present().map_err(|e| draw_error(&e))?;
    }
    Ok(text)
}
