//! Comparison with a measured spectrum (Table 7 of papers/000: the frequencies of the first
//! peaks of test and simulation and their difference in %).
//!
//! The measured spectrum is a CSV file with a header naming the columns `frequency_hz` and
//! `amplitude` (any order; other columns are ignored; lines starting with `#` are comments), one
//! row per frequency, frequencies increasing. The `count` largest local maxima of each spectrum
//! are taken, each set is sorted by frequency, and the i-th simulated peak is paired with the
//! i-th measured one, as the paper's table pairs "peak 1 … 5". The difference is
//! |f_measured − f_simulated| / f_simulated · 100 %, the definition that reproduces the Y row of
//! Table 7 (the Z row of the published table is shifted by one column).

use super::peaks::{largest_maxima, PeakOptions};
use super::spectrum::{Spectrum, SpectrumOptions};
use super::table::{Cell, Table};
use super::PostError;
use crate::solve::transient::Response;
use std::path::Path;

/// Reads a measured spectrum (see the module documentation); errors name the file and line.
pub fn read_spectrum(path: &Path) -> Result<Spectrum, PostError> {
    let text = std::fs::read_to_string(path).map_err(|e| PostError::io(path, e))?;
    parse_spectrum(&text, &path.display().to_string())
}

/// [`read_spectrum`] on text in memory; `file` names it in errors.
pub fn parse_spectrum(text: &str, file: &str) -> Result<Spectrum, PostError> {
    let err = |line: u64, message: String| PostError::Measured {
        file: file.to_string(),
        line,
        message,
    };
    // Numbers only, so a plain split: the line numbers stay exact around comments.
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i as u64 + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let fields = |l: &str| -> Vec<String> {
        l.split(',')
            .map(|f| f.trim().trim_matches('"').to_string())
            .collect()
    };
    let (header_line, header) = lines
        .next()
        .map(|(i, l)| (i, fields(l)))
        .ok_or_else(|| err(1, "no header (columns frequency_hz, amplitude)".into()))?;
    let column = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            err(
                header_line,
                format!("no column `{name}` in the header (columns frequency_hz, amplitude)"),
            )
        })
    };
    let (jf, ja) = (column("frequency_hz")?, column("amplitude")?);
    let (mut frequency_hz, mut amplitude) = (Vec::new(), Vec::new());
    let mut last_line = header_line;
    for (line, text) in lines {
        last_line = line;
        let record = fields(text);
        let number = |j: usize, name: &str| -> Result<f64, PostError> {
            let field = record.get(j).map_or("", String::as_str);
            match field.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(err(
                    line,
                    format!("field `{name}`: `{field}` is not a finite number"),
                )),
            }
        };
        let (f, a) = (number(jf, "frequency_hz")?, number(ja, "amplitude")?);
        if let Some(&prev) = frequency_hz.last() {
            if f <= prev {
                return Err(err(
                    line,
                    format!("frequency_hz {f} does not increase (previous row: {prev})"),
                ));
            }
        }
        if a < 0.0 {
            return Err(err(line, format!("amplitude {a} is negative")));
        }
        frequency_hz.push(f);
        amplitude.push(a);
    }
    if frequency_hz.len() < 3 {
        return Err(err(
            last_line,
            format!(
                "{} rows: a spectrum needs at least 3 to have a peak",
                frequency_hz.len()
            ),
        ));
    }
    Ok(Spectrum {
        frequency_hz,
        amplitude,
        window: None,
    })
}

/// A simulated peak and the measured peak paired with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakPair {
    pub simulated_hz: f64,
    pub measured_hz: f64,
    pub simulated_amplitude: f64,
    pub measured_amplitude: f64,
    /// |f_measured − f_simulated| / f_simulated · 100.
    pub difference_pct: f64,
}

/// Pairs two sets of (frequency, amplitude) peaks in order of frequency (see the module
/// documentation); as many pairs as the smaller set has peaks.
pub fn pair_peaks(simulated: &[(f64, f64)], measured: &[(f64, f64)]) -> Vec<PeakPair> {
    let by_frequency = |p: &[(f64, f64)]| {
        let mut p = p.to_vec();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        p
    };
    by_frequency(simulated)
        .into_iter()
        .zip(by_frequency(measured))
        .map(|((fs, a_s), (fm, am))| PeakPair {
            simulated_hz: fs,
            measured_hz: fm,
            simulated_amplitude: a_s,
            measured_amplitude: am,
            difference_pct: 100.0 * (fm - fs).abs() / fs,
        })
        .collect()
}

/// The peaks of output `point`, direction 0..3, against those of the measured spectrum in
/// `path`, as a table: peak, simulated_hz, measured_hz, difference_pct and both amplitudes.
pub fn compare_measured(
    r: &Response,
    point: u32,
    direction: usize,
    path: &Path,
    spectrum: &SpectrumOptions,
    options: &PeakOptions,
) -> Result<Table, PostError> {
    let measured = read_spectrum(path)?;
    let simulated = Spectrum::of_response(r, point, direction, spectrum)?;
    let pairs = pair_peaks(
        &largest_maxima(&simulated, options),
        &largest_maxima(&measured, options),
    );
    let name = r
        .points
        .iter()
        .position(|&p| p == point)
        .map_or_else(|| point.to_string(), |i| r.names[i].clone());
    let mut t = Table::new(
        format!(
            "peak frequencies of {name}.{} against {}",
            ["x", "y", "z"].get(direction).unwrap_or(&"?"),
            path.display()
        ),
        &[
            "peak",
            "simulated_hz",
            "measured_hz",
            "difference_pct",
            "simulated_amplitude",
            "measured_amplitude",
        ],
    );
    for (i, p) in pairs.iter().enumerate() {
        t.push(vec![
            Cell::Int(i as i64 + 1),
            Cell::Number(p.simulated_hz),
            Cell::Number(p.measured_hz),
            Cell::Number(p.difference_pct),
            Cell::Number(p.simulated_amplitude),
            Cell::Number(p.measured_amplitude),
        ]);
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 7 of papers/000, Y row: simulation and experiment peak frequencies (Hz) and the
    /// published differences (%).
    #[test]
    fn differences_reproduce_table_7() {
        let sim = [0.193, 0.266, 0.533, 0.80, 0.966];
        let exp = [0.187, 0.242, 0.476, 0.672, 0.938];
        let published = [3.1, 9.0, 10.7, 16.0, 2.9];
        // Given largest first in a different order: pairing is by frequency.
        let s: Vec<(f64, f64)> = sim.iter().rev().map(|&f| (f, 1.0)).collect();
        let m: Vec<(f64, f64)> = exp.iter().map(|&f| (f, 1.0)).collect();
        let pairs = pair_peaks(&s, &m);
        assert_eq!(pairs.len(), 5);
        for (p, (&f, &d)) in pairs.iter().zip(sim.iter().zip(&published)) {
            assert_eq!(p.simulated_hz, f);
            assert!((p.difference_pct - d).abs() <= 0.05, "{p:?} vs {d}");
        }
    }

    #[test]
    fn malformed_files_name_the_line() {
        let e = parse_spectrum("frequency_hz,amplitude\n0.1,1\n0.2,x\n", "m.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.csv:3: field `amplitude`: `x` is not a finite number"
        );
        let e = parse_spectrum("# test\nf,amplitude\n0.1,1\n", "m.csv").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("m.csv:2: no column `frequency_hz`"),
            "{e}"
        );
        let e = parse_spectrum("# c\nfrequency_hz,amplitude\n0.1,1\n\n# c\n0.2\n", "m.csv")
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.csv:6: field `amplitude`: `` is not a finite number"
        );
        let e = parse_spectrum("frequency_hz,amplitude\n0.1,1\n0.2,2\n", "m.csv").unwrap_err();
        assert!(e.to_string().starts_with("m.csv:3: 2 rows"), "{e}");
        let e =
            parse_spectrum("frequency_hz,amplitude\n0.2,1\n0.1,2\n0.3,1\n", "m.csv").unwrap_err();
        assert!(
            e.to_string().starts_with("m.csv:3: frequency_hz 0.1"),
            "{e}"
        );
        let s = parse_spectrum(
            "amplitude,frequency_hz,note\n1,0.1,a\n# gap\n3,0.2,b\n2,0.3,c\n",
            "m.csv",
        )
        .unwrap();
        assert_eq!(s.frequency_hz, [0.1, 0.2, 0.3]);
        assert_eq!(s.amplitude, [1.0, 3.0, 2.0]);
    }
}
