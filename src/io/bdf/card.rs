//! A logical card (name plus data fields gathered over its continuation lines) and typed
//! access to its fields with errors that say where the field is.

use super::error::BdfError;
use super::number::{int_overflows, parse_int, parse_real, real_overflows};
use crate::model::{Components, Value};
use std::path::Path;

/// One data field: its text (trimmed), physical line and position in that line (2..9).
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    pub text: &'a str,
    pub line: u32,
    pub pos: u8,
}

/// A card as the lexer hands it over: name and data fields, blanks included.
#[derive(Debug)]
pub struct Card<'a> {
    pub file: &'a Path,
    pub name: String,
    pub line: u32,
    pub fields: Vec<Field<'a>>,
    /// First line of the card that had tabs (expanded to 8-column stops by the lexer).
    pub tab_line: Option<u32>,
}

pub type CardResult<T> = Result<T, BdfError>;

impl<'a> Card<'a> {
    /// Number of data fields up to the last non-blank one.
    pub fn len(&self) -> usize {
        self.fields
            .iter()
            .rposition(|f| !f.text.is_empty())
            .map_or(0, |i| i + 1)
    }

    pub fn text_at(&self, i: usize) -> &'a str {
        self.fields.get(i).map_or("", |f| f.text)
    }

    pub fn is_blank(&self, i: usize) -> bool {
        self.text_at(i).is_empty()
    }

    fn id_text(&self) -> String {
        self.text_at(0).to_string()
    }

    /// An error about field `i`.
    pub fn field_error(
        &self,
        i: usize,
        name: &'static str,
        message: impl Into<String>,
    ) -> BdfError {
        let mut message = message.into();
        let (line, field) = match (self.fields.get(i), self.fields.last()) {
            (Some(f), _) => (f.line, f.pos as usize),
            // Beyond the card's last line: the field belongs on a continuation line that is not
            // there. Lines are padded to their full width, so the last field ends its line.
            (None, Some(last)) => {
                let width = (last.pos as usize).saturating_sub(1).max(1);
                let beyond = i - self.fields.len();
                message.push_str(&format!(
                    " (the card ends on line {}: continuation line {} with this field is missing)",
                    last.line,
                    beyond / width + 1
                ));
                (last.line, beyond % width + 2)
            }
            (None, None) => (self.line, i + 2),
        };
        BdfError::Field {
            file: self.file.to_path_buf(),
            line: line as usize,
            card: self.name.clone(),
            id: if i == 0 {
                String::new()
            } else {
                self.id_text()
            },
            field,
            name,
            message,
        }
    }

    /// An error about the card as a whole.
    pub fn card_error(&self, message: impl Into<String>) -> BdfError {
        BdfError::Card {
            file: self.file.to_path_buf(),
            line: self.line as usize,
            card: self.name.clone(),
            id: self.id_text(),
            message: message.into(),
        }
    }

    /// Refuses data beyond `n` fields (a wrong field count).
    pub fn at_most(&self, n: usize) -> CardResult<()> {
        let len = self.len();
        if len > n {
            return Err(self.field_error(
                len - 1,
                "extra",
                format!("{} has at most {n} data fields, found {len}", self.name),
            ));
        }
        Ok(())
    }

    pub fn opt_int(&self, i: usize, name: &'static str) -> CardResult<Option<i64>> {
        let t = self.text_at(i);
        if t.is_empty() {
            return Ok(None);
        }
        parse_int(t).map(Some).ok_or_else(|| {
            let what = if int_overflows(t) {
                "is out of range for an integer"
            } else {
                "is not an integer"
            };
            self.field_error(i, name, format!("\"{t}\" {what}"))
        })
    }

    /// An optional id: a non-negative integer that fits 32 bits (0 allowed).
    pub fn opt_id(&self, i: usize, name: &'static str) -> CardResult<Option<u32>> {
        match self.opt_int(i, name)? {
            None => Ok(None),
            Some(v) => u32::try_from(v).map(Some).map_err(|_| {
                self.field_error(i, name, format!("{v} is not a valid id (0 to 4294967295)"))
            }),
        }
    }

    /// A required id ≥ 1.
    pub fn id(&self, i: usize, name: &'static str) -> CardResult<u32> {
        match self.opt_id(i, name)? {
            Some(0) => Err(self.field_error(i, name, "id must be positive")),
            Some(v) => Ok(v),
            None => Err(self.field_error(i, name, "required id is missing")),
        }
    }

    /// An id that defaults to 0 when blank (coordinate systems, CD, CP).
    pub fn id_or_zero(&self, i: usize, name: &'static str) -> CardResult<u32> {
        Ok(self.opt_id(i, name)?.unwrap_or(0))
    }

    pub fn opt_real(&self, i: usize, name: &'static str) -> CardResult<Option<f64>> {
        let t = self.text_at(i);
        if t.is_empty() {
            return Ok(None);
        }
        parse_real(t).map(Some).ok_or_else(|| {
            let what = if real_overflows(t) {
                "is out of range for a real number (magnitude above 1.8E+308)"
            } else {
                "is not a real number"
            };
            self.field_error(i, name, format!("\"{t}\" {what}"))
        })
    }

    pub fn real(&self, i: usize, name: &'static str) -> CardResult<f64> {
        self.opt_real(i, name)?
            .ok_or_else(|| self.field_error(i, name, "required real number is missing"))
    }

    pub fn real_or(&self, i: usize, name: &'static str, default: f64) -> CardResult<f64> {
        Ok(self.opt_real(i, name)?.unwrap_or(default))
    }

    /// An optional character field, upper-cased.
    pub fn opt_text(&self, i: usize) -> Option<String> {
        let t = self.text_at(i);
        (!t.is_empty()).then(|| t.to_ascii_uppercase())
    }

    /// Component digits 1..6 ("123456"); blank or "0" is none.
    pub fn components(&self, i: usize, name: &'static str) -> CardResult<Components> {
        let t = self.text_at(i);
        let mut mask = 0u8;
        for ch in t.bytes() {
            match ch {
                b'1'..=b'6' => {
                    let bit = 1 << (ch - b'1');
                    if mask & bit != 0 {
                        return Err(self.field_error(
                            i,
                            name,
                            format!("component {} repeated in \"{t}\"", ch as char),
                        ));
                    }
                    mask |= bit;
                }
                b'0' if t.len() == 1 => {}
                _ => {
                    return Err(self.field_error(
                        i,
                        name,
                        format!("\"{t}\" is not a list of components 1-6"),
                    ))
                }
            }
        }
        Ok(Components(mask))
    }

    /// A scalar component: 0 (or blank) for scalar points, 1..6 for grids.
    pub fn scalar_component(&self, i: usize, name: &'static str) -> CardResult<u8> {
        match self.opt_int(i, name)? {
            None => Ok(0),
            Some(c @ 0..=6) => Ok(c as u8),
            Some(c) => Err(self.field_error(i, name, format!("{c} is not a component (0-6)"))),
        }
    }

    /// The field as a loosely typed value (integers without a decimal point, reals, text).
    pub fn value(&self, i: usize) -> Value {
        classify(self.text_at(i))
    }
}

/// Classifies free text as a [`Value`].
pub fn classify(t: &str) -> Value {
    if t.is_empty() {
        Value::Blank
    } else if let Some(v) = parse_int(t) {
        Value::Int(v)
    } else if let Some(v) = parse_real(t) {
        Value::Real(v)
    } else {
        Value::Text(t.to_string())
    }
}
