//! Post-processing in scripts: methods on `Response` (spectrum, peaks, peak, rms, summary,
//! comparison with a measured spectrum, spectrum CSV, SVG plot) and the `Table` type they print
//! and write.

use super::error::{bad_argument, failed};
use super::options::{to_number, Options};
use super::response::{direction, output_of, ResponseHandle};
use super::Registry;
use crate::post::lines::{write_svg as write_lines, Panel, Series};
use crate::post::measured::compare_measured as compare;
use crate::post::peaks::{peak_table, peaks as find_peaks, PeakOptions};
use crate::post::plot::{write_svg, PlotOptions};
use crate::post::spectrum::{spectra_csv, Spectrum, SpectrumOptions, Window};
use crate::post::stats;
use crate::post::table::{Cell, Table};
use crate::solve::transient::Quantity;
use rhai::plugin::*;
use rhai::{Array, Dynamic, Map, INT};
use std::path::Path;

pub(super) fn register(registry: &mut Registry) {
    registry.register_type::<Table>("Table");
    registry.add_topic(
        "post",
        "post-processing of a Response: spectra, peaks, peak, rms, summary, measured spectra, CSV, SVG",
        exported_module!(api),
    );
}

/// The options only the post-processing functions read.
impl Options<'_> {
    fn text(&self, key: &str) -> Result<Option<String>, Box<EvalAltResult>> {
        self.map
            .get(key)
            .map(|v| {
                v.clone()
                    .into_string()
                    .map_err(|_| self.wrong(key, "a string", v))
            })
            .transpose()
    }

    fn window(&self) -> Result<Window, Box<EvalAltResult>> {
        match self.text("window")?.as_deref() {
            None | Some("hann") => Ok(Window::Hann),
            Some("none" | "rectangular") => Ok(Window::Rectangular),
            Some(other) => Err(bad_argument(
                self.function,
                "window",
                "\"hann\" or \"none\"",
                format!("\"{other}\""),
            )),
        }
    }

    fn spectrum(&self) -> Result<SpectrumOptions, Box<EvalAltResult>> {
        let quantity = match self.text("quantity")?.as_deref() {
            None | Some("displacement") => Quantity::Displacement,
            Some("velocity") => Quantity::Velocity,
            Some("acceleration") => Quantity::Acceleration,
            Some(other) => {
                return Err(bad_argument(
                    self.function,
                    "quantity",
                    "\"displacement\", \"velocity\" or \"acceleration\"",
                    format!("\"{other}\""),
                ))
            }
        };
        Ok(SpectrumOptions {
            quantity,
            window: self.window()?,
        })
    }

    fn max_hz(&self) -> Result<Option<f64>, Box<EvalAltResult>> {
        match self.number("max_hz")? {
            Some(f) if !(f.is_finite() && f > 0.0) => Err(self.wrong(
                "max_hz",
                "a positive frequency in Hz",
                &Dynamic::from_float(f),
            )),
            f => Ok(f),
        }
    }
}

/// A peak count given as a script integer.
fn count(function: &str, n: INT) -> Result<usize, Box<EvalAltResult>> {
    usize::try_from(n)
        .ok()
        .filter(|&n| n > 0)
        .ok_or_else(|| bad_argument(function, "n", "a positive number of peaks", n))
}

/// The rows of a table as maps from column name to value (`()` where a value does not apply).
fn table_rows(t: &Table) -> Array {
    t.rows
        .iter()
        .map(|row| {
            let map: Map = t
                .columns
                .iter()
                .zip(row)
                .map(|(c, cell)| {
                    let v = match cell {
                        Cell::Text(s) => Dynamic::from(s.clone()),
                        Cell::Int(i) => Dynamic::from_int(*i),
                        Cell::Number(x) => Dynamic::from_float(*x),
                        Cell::Empty => Dynamic::UNIT,
                    };
                    (c.as_str().into(), v)
                })
                .collect();
            map.into()
        })
        .collect()
}

/// The output id and direction (0..3) of a call on `point` and `dir`.
fn target(
    function: &'static str,
    r: &ResponseHandle,
    point: &Dynamic,
    dir: &str,
) -> Result<(u32, usize), Box<EvalAltResult>> {
    Ok((output_of(function, &r.0, point)?, direction(function, dir)?))
}

fn spectrum_map(
    function: &'static str,
    r: &ResponseHandle,
    point: Dynamic,
    dir: &str,
    opts: &Map,
) -> Result<Map, Box<EvalAltResult>> {
    let o = Options::new(function, opts, &["window", "quantity"])?;
    let (id, d) = target(function, r, &point, dir)?;
    let s = Spectrum::of_response(&r.0, id, d, &o.spectrum()?).map_err(|e| failed(function, e))?;
    let array = |v: &[f64]| -> Dynamic {
        v.iter()
            .map(|&x| Dynamic::from_float(x))
            .collect::<Array>()
            .into()
    };
    let mut m = Map::new();
    m.insert("frequency_hz".into(), array(&s.frequency_hz));
    m.insert("amplitude".into(), array(&s.amplitude));
    Ok(m)
}

fn peaks_of(
    function: &'static str,
    r: &ResponseHandle,
    point: Dynamic,
    dir: &str,
    n: INT,
    opts: &Map,
) -> Result<Table, Box<EvalAltResult>> {
    let o = Options::new(function, opts, &["window", "quantity", "max_hz"])?;
    let (id, d) = target(function, r, &point, dir)?;
    let options = PeakOptions {
        count: count(function, n)?,
        max_hz: o.max_hz()?,
    };
    let peaks =
        find_peaks(&r.0, id, d, &o.spectrum()?, &options).map_err(|e| failed(function, e))?;
    let name = &r.0.names[r.0.points.iter().position(|&p| p == id).unwrap_or(0)];
    Ok(peak_table(format!("peaks of {name}.{dir}"), &peaks))
}

fn write_spectra(r: &ResponseHandle, path: &str, opts: &Map) -> Result<(), Box<EvalAltResult>> {
    const F: &str = "spectrum_csv";
    let o = Options::new(F, opts, &["window", "quantity"])?;
    let text = spectra_csv(&r.0, &o.spectrum()?).map_err(|e| failed(F, e))?;
    crate::post::write_text(Path::new(path), &text).map_err(|e| failed(F, e))
}

fn plot_to(r: &ResponseHandle, path: &str, opts: &Map) -> Result<(), Box<EvalAltResult>> {
    const F: &str = "plot";
    let o = Options::new(F, opts, &["window", "max_hz"])?;
    let options = PlotOptions {
        window: o.window()?,
        max_hz: o.max_hz()?,
    };
    write_svg(&r.0, Path::new(path), &options).map_err(|e| failed(F, e))
}

/// The panels of `line_plot`: one map or an array of maps
/// `#{ title, x_label, y_label, series: [#{ name, x: [...], y: [...] }, …] }`.
fn panels(value: &Dynamic) -> Result<Vec<Panel>, Box<EvalAltResult>> {
    const F: &str = "line_plot";
    let list: Array = match value.clone().try_cast::<Array>() {
        Some(a) => a,
        None => vec![value.clone()],
    };
    let text = |m: &Map, key: &str| m.get(key).map(|v| v.to_string()).unwrap_or_default();
    let numbers = |v: Option<&Dynamic>, key: &str| -> Result<Vec<f64>, Box<EvalAltResult>> {
        v.and_then(|v| {
            v.read_lock::<Array>()
                .map(|a| a.iter().map(to_number).collect())
        })
        .flatten()
        .ok_or_else(|| bad_argument(F, key, "an array of numbers", "another value"))
    };
    list.iter()
        .map(|p| {
            let map = p.read_lock::<Map>().ok_or_else(|| {
                bad_argument(
                    F,
                    "panels",
                    "a map #{ title, x_label, y_label, series } or an array of them",
                    p,
                )
            })?;
            let o = Options::new(F, &map, &["title", "x_label", "y_label", "series"])?;
            let series = o
                .array("series")?
                .ok_or_else(|| bad_argument(F, "series", "an array of #{ name, x, y }", "nothing"))?
                .iter()
                .map(|s| {
                    let s = s
                        .read_lock::<Map>()
                        .ok_or_else(|| bad_argument(F, "series", "maps #{ name, x, y }", s))?;
                    Options::new(F, &s, &["name", "x", "y"])?;
                    let (x, y) = (numbers(s.get("x"), "x")?, numbers(s.get("y"), "y")?);
                    if x.len() != y.len() {
                        return Err(bad_argument(
                            F,
                            "y",
                            &format!("as many values as x ({})", x.len()),
                            y.len(),
                        ));
                    }
                    Ok(Series {
                        name: text(&s, "name"),
                        points: x.into_iter().zip(y).collect(),
                    })
                })
                .collect::<Result<_, _>>()?;
            Ok(Panel {
                title: text(&map, "title"),
                x_label: text(&map, "x_label"),
                y_label: text(&map, "y_label"),
                series,
            })
        })
        .collect()
}

#[export_module]
mod api {
    use super::*;

    /// Single-sided amplitude spectrum of the displacement at output `point` ("tip" or a node
    /// id) in direction "x", "y" or "z" over the steady window (mean removed, Hann window with
    /// its amplitude correction): `#{ frequency_hz: [...], amplitude: [...] }`, amplitudes in m.
    /// The sampling must be uniform.
    ///
    /// ```rhai
    /// let s = r.spectrum("tip", "z");
    /// print(s.frequency_hz[1]);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn spectrum(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
    ) -> Result<Map, Box<EvalAltResult>> {
        spectrum_map("spectrum", r, point, dir, &Map::new())
    }

    /// The spectrum with options: `window` ("hann", the default, or "none" for an exactly
    /// periodic record over whole periods), `quantity` ("displacement", "velocity",
    /// "acceleration").
    ///
    /// ```rhai
    /// let s = r.spectrum("tip", "z", #{ window: "none" });
    /// ```
    #[rhai_fn(name = "spectrum", pure, return_raw)]
    pub fn spectrum_with(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
        opts: Map,
    ) -> Result<Map, Box<EvalAltResult>> {
        spectrum_map("spectrum", r, point, dir, &opts)
    }

    /// The `n` largest peaks of the spectrum, largest first, as maps: `peak` (rank),
    /// `frequency_hz` and `amplitude` (refined between bins), `harmonic` (nearest k ≥ 1 of the
    /// pumping frequency) and `harmonic_hz` (k·f), `mode` (nearest natural frequency, 1-based),
    /// `mode_hz` and `mode_difference_pct` ((f − f_mode)/f_mode in %); `()` where the response
    /// has no pumping period or no modes.
    ///
    /// ```rhai
    /// for p in r.peaks("tip", "z", 3) { print(`${p.frequency_hz} Hz: k = ${p.harmonic}, mode ${p.mode}`); }
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn peaks(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
        n: INT,
    ) -> Result<Array, Box<EvalAltResult>> {
        Ok(table_rows(&peaks_of(
            "peaks",
            r,
            point,
            dir,
            n,
            &Map::new(),
        )?))
    }

    /// The peaks with options: `window`, `quantity` (as for `spectrum`), `max_hz` (ignore peaks
    /// above it).
    ///
    /// ```rhai
    /// let p = r.peaks("tip", "y", 5, #{ max_hz: 4.0 });
    /// ```
    #[rhai_fn(name = "peaks", pure, return_raw)]
    pub fn peaks_with(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
        n: INT,
        opts: Map,
    ) -> Result<Array, Box<EvalAltResult>> {
        Ok(table_rows(&peaks_of("peaks", r, point, dir, n, &opts)?))
    }

    /// The peaks of `peaks` as a `Table` for printing (`print(t)` shows Markdown) or CSV.
    ///
    /// ```rhai
    /// let t = r.peaks_table("tip", "z", 3);
    /// print(t);
    /// t.to_csv("out/tip_z_peaks.csv");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn peaks_table(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
        n: INT,
    ) -> Result<Table, Box<EvalAltResult>> {
        peaks_of("peaks_table", r, point, dir, n, &Map::new())
    }

    /// The peak table with the options of `peaks`.
    ///
    /// ```rhai
    /// print(r.peaks_table("tip", "z", 5, #{ window: "none", max_hz: 4.0 }));
    /// ```
    #[rhai_fn(name = "peaks_table", pure, return_raw)]
    pub fn peaks_table_with(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
        n: INT,
        opts: Map,
    ) -> Result<Table, Box<EvalAltResult>> {
        peaks_of("peaks_table", r, point, dir, n, &opts)
    }

    /// max |u| of the displacement at output `point` in direction "x", "y" or "z" over the
    /// steady window (m, the mean included).
    ///
    /// ```rhai
    /// let u = r.peak("tip", "z");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn peak(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
    ) -> Result<f64, Box<EvalAltResult>> {
        const F: &str = "peak";
        let (id, d) = target(F, r, &point, dir)?;
        stats::peak(&r.0, id, d).map_err(|e| failed(F, e))
    }

    /// The rms about the mean of the displacement at output `point` in direction "x", "y" or
    /// "z" over the steady window (m).
    ///
    /// ```rhai
    /// let u = r.rms("tip", "z");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn rms(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
    ) -> Result<f64, Box<EvalAltResult>> {
        const F: &str = "rms";
        let (id, d) = target(F, r, &point, dir)?;
        stats::rms(&r.0, id, d).map_err(|e| failed(F, e))
    }

    /// A `Table` with one row per output and direction: amplitude ((max − min)/2), peak |u|,
    /// rms, the dominant frequency (largest spectral peak) with its harmonic and nearest mode.
    ///
    /// ```rhai
    /// print(r.summary());
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn summary(r: &mut ResponseHandle) -> Result<Table, Box<EvalAltResult>> {
        stats::summary(&r.0).map_err(|e| failed("summary", e))
    }

    /// Compares the peak frequencies with a measured spectrum (CSV with columns `frequency_hz`
    /// and `amplitude`), as Table 7 of the source paper: the `peaks` largest peaks of each
    /// (default 5), sorted by frequency and paired in order, with |f_meas − f_sim|/f_sim in %.
    /// Options: `point` and `dir` (required), `peaks`, `window`, `max_hz` (ignore peaks above).
    ///
    /// ```rhai
    /// let t = r.compare_measured("test/tip_y.csv", #{ point: "tip", dir: "y", peaks: 5, max_hz: 1.2 });
    /// print(t);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn compare_measured(
        r: &mut ResponseHandle,
        path: &str,
        opts: Map,
    ) -> Result<Table, Box<EvalAltResult>> {
        const F: &str = "compare_measured";
        let o = Options::new(F, &opts, &["point", "dir", "peaks", "window", "max_hz"])?;
        let point = opts.get("point").cloned().ok_or_else(|| {
            bad_argument(
                F,
                "point",
                "an output of the response (required)",
                "nothing",
            )
        })?;
        let dir = o
            .text("dir")?
            .ok_or_else(|| bad_argument(F, "dir", "\"x\", \"y\" or \"z\" (required)", "nothing"))?;
        let (id, d) = target(F, r, &point, &dir)?;
        let options = PeakOptions {
            count: o.positive("peaks", 5)?,
            max_hz: o.max_hz()?,
        };
        let spectrum = SpectrumOptions {
            quantity: Quantity::Displacement,
            window: o.window()?,
        };
        compare(&r.0, id, d, Path::new(path), &spectrum, &options).map_err(|e| failed(F, e))
    }

    /// Writes the displacement spectra of every output as CSV,
    /// `frequency_hz,<p>.ux,<p>.uy,<p>.uz,…`, one row per frequency (atomically).
    ///
    /// ```rhai
    /// r.spectrum_csv("out/tip_spectrum.csv");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn spectrum_csv(r: &mut ResponseHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        write_spectra(r, path, &Map::new())
    }

    /// The spectrum CSV with the options of `spectrum` (`window`, `quantity`; columns `.v…`
    /// or `.a…` for velocity or acceleration).
    ///
    /// ```rhai
    /// r.spectrum_csv("out/tip_spectrum.csv", #{ window: "none" });
    /// ```
    #[rhai_fn(name = "spectrum_csv", pure, return_raw)]
    pub fn spectrum_csv_with(
        r: &mut ResponseHandle,
        path: &str,
        opts: Map,
    ) -> Result<(), Box<EvalAltResult>> {
        write_spectra(r, path, &opts)
    }

    /// Draws line charts of any series as SVG, panels stacked: `panels` is one map or an array
    /// of maps `#{ title, x_label, y_label, series: [#{ name, x: [...], y: [...] }, …] }`.
    ///
    /// ```rhai
    /// line_plot("out/curve.svg", #{ title: "boom1", x_label: "angle (deg)", y_label: "stroke (m)",
    ///                               series: [#{ name: "stroke", x: [0.0, 45.0, 90.0], y: [1.7, 2.8, 3.6] }] });
    /// ```
    #[rhai_fn(return_raw)]
    pub fn line_plot(path: &str, panels_spec: Dynamic) -> Result<(), Box<EvalAltResult>> {
        let p = panels(&panels_spec)?;
        write_lines(&p, Path::new(path)).map_err(|e| failed("line_plot", e))
    }

    /// Draws an SVG: per direction X, Y, Z the displacement history of every output (left) and
    /// its amplitude spectrum over the steady window (right), natural frequencies as vertical
    /// lines; the frequency axis ends at 1.2 × the highest natural frequency.
    ///
    /// ```rhai
    /// r.plot("out/tip.svg");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn plot(r: &mut ResponseHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        plot_to(r, path, &Map::new())
    }

    /// The SVG with options: `window` ("hann" or "none"), `max_hz` (end of the frequency axis).
    ///
    /// ```rhai
    /// r.plot("out/tip.svg", #{ max_hz: 8.0 });
    /// ```
    #[rhai_fn(name = "plot", pure, return_raw)]
    pub fn plot_with(
        r: &mut ResponseHandle,
        path: &str,
        opts: Map,
    ) -> Result<(), Box<EvalAltResult>> {
        plot_to(r, path, &opts)
    }

    /// The table as Markdown (its title, then the rows; numbers to 5 significant digits).
    ///
    /// ```rhai
    /// print(r.summary().to_markdown());
    /// ```
    #[rhai_fn(pure)]
    pub fn to_markdown(t: &mut Table) -> String {
        t.to_markdown()
    }

    /// The table as Markdown, for `print`.
    ///
    /// ```rhai
    /// print(r.peaks_table("tip", "z", 3));
    /// ```
    #[rhai_fn(name = "to_string", pure)]
    pub fn table_to_string(t: &mut Table) -> String {
        t.to_markdown()
    }

    /// Writes the table as CSV (header of column names, numbers in full precision), atomically.
    ///
    /// ```rhai
    /// r.summary().to_csv("out/summary.csv");
    /// ```
    #[rhai_fn(name = "to_csv", pure, return_raw)]
    pub fn table_to_csv(t: &mut Table, path: &str) -> Result<(), Box<EvalAltResult>> {
        t.write_csv(Path::new(path))
            .map_err(|e| failed("to_csv", e))
    }

    /// The rows as maps from column name to value (`()` where a value does not apply).
    ///
    /// ```rhai
    /// let first = r.summary().rows()[0];
    /// print(first.amplitude);
    /// ```
    #[rhai_fn(pure)]
    pub fn rows(t: &mut Table) -> Array {
        table_rows(t)
    }
}
