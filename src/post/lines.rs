//! Line charts of any series a script computes (stroke–angle curves, sweep amplitudes against
//! pumping frequency as Figure 13 of papers/000): panels stacked vertically, one line per series.

use super::plot::{plot_error, range};
use super::PostError;
use plotters::prelude::*;
use std::path::Path;

/// One line: its legend name and its (x, y) points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// One chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Width and height of one panel (px).
const PANEL_SIZE: (u32, u32) = (1100, 380);

/// The SVG text of `panels`, stacked; every panel needs at least one point.
pub fn svg(panels: &[Panel]) -> Result<String, PostError> {
    if panels.is_empty() {
        return Err(PostError::BadParameter {
            name: "panels",
            value: 0.0,
            expected: "at least one panel",
        });
    }
    for p in panels {
        let points = p.series.iter().flat_map(|s| &s.points);
        if points.clone().next().is_none() {
            return Err(PostError::Plot(format!(
                "panel `{}` has no points",
                p.title
            )));
        }
        if points
            .clone()
            .any(|(x, y)| !(x.is_finite() && y.is_finite()))
        {
            return Err(PostError::Plot(format!(
                "panel `{}` has a point that is not finite",
                p.title
            )));
        }
    }
    let mut text = String::new();
    {
        let size = (PANEL_SIZE.0, PANEL_SIZE.1 * panels.len() as u32);
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        for (area, panel) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
            let (x0, x1) = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| &p.0)),
            );
            let (y0, y1) = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| &p.1)),
            );
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(80)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(plot_error)?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .draw()
                .map_err(plot_error)?;
            for (k, s) in panel.series.iter().enumerate() {
                let colour = Palette99::pick(k).to_rgba();
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        colour.stroke_width(2),
                    ))
                    .map_err(plot_error)?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(plot_error)?;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(text)
}

/// Writes [`svg`] to `path` atomically.
pub fn write_svg(panels: &[Panel], path: &Path) -> Result<(), PostError> {
    super::write_text(path, &svg(panels)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panels_and_legends_are_drawn_and_bad_data_refused() {
        let line = |name: &str, k: f64| Series {
            name: name.into(),
            points: (0..10).map(|i| (i as f64, k * i as f64)).collect(),
        };
        let panel = |title: &str| Panel {
            title: title.into(),
            x_label: "f (Hz)".into(),
            y_label: "amplitude (m)".into(),
            series: vec![line("horizontal 7 MPa", 1.0), line("big arched 7 MPa", 2.0)],
        };
        let text = svg(&[panel("X"), panel("Y"), panel("Z")]).unwrap();
        for label in ["horizontal 7 MPa", "big arched 7 MPa", "f (Hz)"] {
            assert_eq!(text.matches(label).count(), 3, "{label}");
        }
        let mut bad = panel("bad");
        bad.series[0].points[3].1 = f64::NAN;
        assert!(svg(&[bad]).unwrap_err().to_string().contains("not finite"));
        assert!(svg(&[]).is_err());
    }
}
