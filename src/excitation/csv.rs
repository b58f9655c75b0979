//! The wide load CSV of design.md: `t,<p>.fx,<p>.fy,<p>.fz,…`, one row per time, forces in N.

use super::route::LoadPoint;
use super::{ExcitationError, LoadTable};
use std::fmt::Write as _;
use std::path::Path;

const COMPONENTS: [&str; 3] = ["fx", "fy", "fz"];

/// The CSV text of `rows` (time, then three forces per load point).
pub fn to_csv_text(points: &[LoadPoint], rows: impl Iterator<Item = (f64, Vec<f64>)>) -> String {
    let mut text = String::from("t");
    for p in points {
        for c in COMPONENTS {
            let _ = write!(text, ",{p}.{c}");
        }
    }
    text.push('\n');
    for (t, forces) in rows {
        // `{}` prints the shortest text that reads back as the same f64.
        let _ = write!(text, "{t}");
        for f in forces {
            let _ = write!(text, ",{f}");
        }
        text.push('\n');
    }
    text
}

/// Reads a wide load CSV. Columns may come in any order after `t`; every load point needs its
/// three columns. Errors name the file, the line and the column.
pub fn read(path: &Path) -> Result<LoadTable, ExcitationError> {
    let text = std::fs::read_to_string(path).map_err(|e| ExcitationError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse(&text, &path.display().to_string())
}

/// [`read`] on text already in memory; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<LoadTable, ExcitationError> {
    let err = |line: u64, column: Option<&str>, message: String| ExcitationError::Csv {
        file: file.to_string(),
        line,
        column: column.map(str::to_string),
        message,
    };
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| err(1, None, e.to_string()))?
        .clone();
    if header.get(0) != Some("t") {
        return Err(err(
            1,
            header.get(0),
            "the first column must be the time `t`".into(),
        ));
    }
    // Column index of each (point, component), in the order points first appear.
    let mut points: Vec<LoadPoint> = Vec::new();
    let mut columns: Vec<[Option<usize>; 3]> = Vec::new();
    for (j, name) in header.iter().enumerate().skip(1) {
        let parsed = name.rsplit_once('.').and_then(|(p, c)| {
            let k = COMPONENTS.iter().position(|x| *x == c)?;
            Some((LoadPoint::named(p)?, k))
        });
        let Some((point, k)) = parsed else {
            return Err(err(
                1,
                Some(name),
                "a load column is named `<point>.fx`, `.fy` or `.fz`".into(),
            ));
        };
        let i = match points.iter().position(|p| *p == point) {
            Some(i) => i,
            None => {
                points.push(point);
                columns.push([None; 3]);
                points.len() - 1
            }
        };
        if columns[i][k].replace(j).is_some() {
            return Err(err(1, Some(name), "the column appears twice".into()));
        }
    }
    if points.is_empty() {
        return Err(err(1, None, "no load columns after `t`".into()));
    }
    for (p, cols) in points.iter().zip(&columns) {
        if let Some(k) = cols.iter().position(Option::is_none) {
            return Err(err(
                1,
                Some(&format!("{p}.{}", COMPONENTS[k])),
                "the column is missing (every load point needs .fx, .fy and .fz)".into(),
            ));
        }
    }
    let mut times = Vec::new();
    let mut forces = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            err(line, None, e.to_string())
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let number = |j: usize| -> Result<f64, ExcitationError> {
            let field = record.get(j).unwrap_or("");
            match field.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(err(
                    line,
                    header.get(j),
                    format!("`{field}` is not a finite number"),
                )),
            }
        };
        let t = number(0)?;
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(err(
                    line,
                    Some("t"),
                    format!("time {t} does not increase (previous row: {prev})"),
                ));
            }
        }
        let mut row = Vec::with_capacity(3 * points.len());
        for cols in &columns {
            for j in cols.iter().flatten() {
                row.push(number(*j)?);
            }
        }
        times.push(t);
        forces.push(row);
    }
    if times.is_empty() {
        return Err(err(2, None, "no data rows".into()));
    }
    Ok(LoadTable {
        points,
        times,
        forces,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_in_any_order_and_errors_with_line_and_column() {
        let table = parse("t, 7.fz,7.fx,7.fy\n0,3,1,2\n0.5,6,4,5\n", "a.csv").unwrap();
        assert_eq!(table.forces[1], vec![4.0, 5.0, 6.0]);
        let e = parse("t,7.fx,7.fy\n0,1,2\n", "a.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.csv:1: column `7.fz`: the column is missing (every load point needs .fx, .fy and .fz)"
        );
        let e = parse("t,7.fx,7.fy,7.fz\n0,1,2,3\n1,1,x,3\n", "a.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.csv:3: column `7.fy`: `x` is not a finite number"
        );
        let e = parse("t,7.fx,7.fy,7.fz\n0,1,2,3\n0,1,2,3\n", "a.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.csv:3: column `t`: time 0 does not increase (previous row: 0)"
        );
        let e = parse("t,7.fx,7.fy,7.fz\n0,1,2\n", "a.csv").unwrap_err();
        assert!(e.to_string().starts_with("a.csv:2: "), "{e}");
        let e = parse("time,7.fx\n", "a.csv").unwrap_err();
        assert!(e.to_string().contains("column `time`"), "{e}");
    }
}
