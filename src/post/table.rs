//! A small table of results (peaks, summaries, comparisons): printed as Markdown in the REPL and
//! reports, written as CSV, read by scripts as rows of named values.

use super::PostError;
use std::fmt::{self, Write as _};
use std::path::Path;

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Text(String),
    Int(i64),
    Number(f64),
    /// A value that does not apply (a harmonic of a response without a pumping period).
    Empty,
}

impl Cell {
    /// Up to 5 significant digits, scientific outside 10⁻³ … 10⁵.
    fn readable(&self) -> String {
        match self {
            Cell::Text(t) => t.clone(),
            Cell::Int(i) => i.to_string(),
            Cell::Number(x) if *x == 0.0 => "0".into(),
            Cell::Number(x) if (1e-3..1e5).contains(&x.abs()) => {
                let decimals = (4 - x.abs().log10().floor() as i32).max(0) as usize;
                format!("{x:.decimals$}")
            }
            Cell::Number(x) => format!("{x:.4e}"),
            Cell::Empty => "–".into(),
        }
    }

    /// Full precision; text quoted when it holds a comma or a quote.
    fn csv(&self) -> String {
        match self {
            Cell::Text(t) if t.contains([',', '"', '\n']) => {
                format!("\"{}\"", t.replace('"', "\"\""))
            }
            Cell::Text(t) => t.clone(),
            Cell::Int(i) => i.to_string(),
            Cell::Number(x) => format!("{x:e}"),
            Cell::Empty => String::new(),
        }
    }
}

/// Named columns, rows of cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub title: String,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn new(title: impl Into<String>, columns: &[&str]) -> Self {
        Table {
            title: title.into(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row (as many cells as columns).
    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
    }

    /// The title, then a Markdown table with readable numbers.
    pub fn to_markdown(&self) -> String {
        let cells: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| r.iter().map(Cell::readable).collect())
            .collect();
        let widths: Vec<usize> = (0..self.columns.len())
            .map(|j| {
                cells
                    .iter()
                    .map(|r| r[j].chars().count())
                    .chain([self.columns[j].chars().count(), 3])
                    .max()
                    .unwrap_or(3)
            })
            .collect();
        let line = |out: &mut String, items: &[String]| {
            out.push('|');
            for (item, &w) in items.iter().zip(&widths) {
                let pad = w - item.chars().count();
                let _ = write!(out, " {item}{} |", " ".repeat(pad));
            }
            out.push('\n');
        };
        let mut out = String::new();
        if !self.title.is_empty() {
            let _ = writeln!(out, "{}\n", self.title);
        }
        line(&mut out, &self.columns);
        let rule: Vec<String> = widths.iter().map(|&w| "-".repeat(w)).collect();
        line(&mut out, &rule);
        for r in &cells {
            line(&mut out, r);
        }
        out
    }

    /// CSV text: a header of the column names, one line per row, numbers in full precision.
    pub fn csv_text(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(Cell::csv).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// Writes [`Table::csv_text`] to `path` atomically.
    pub fn write_csv(&self, path: &Path) -> Result<(), PostError> {
        super::write_text(path, &self.csv_text())
    }
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_markdown())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_csv() {
        let mut t = Table::new("peaks of tip z", &["k", "frequency_hz", "note"]);
        t.push(vec![
            Cell::Int(2),
            Cell::Number(0.534),
            Cell::Text("a, b".into()),
        ]);
        t.push(vec![Cell::Int(10), Cell::Number(1.25e-7), Cell::Empty]);
        assert_eq!(
            t.to_markdown(),
            "peaks of tip z\n\n\
             | k   | frequency_hz | note |\n\
             | --- | ------------ | ---- |\n\
             | 2   | 0.53400      | a, b |\n\
             | 10  | 1.2500e-7    | –    |\n"
        );
        assert_eq!(
            t.csv_text(),
            "k,frequency_hz,note\n2,5.34e-1,\"a, b\"\n10,1.25e-7,\n"
        );
    }
}
