//! Splits deck files into cards: small, large (`*`) and free (comma) field formats, explicit
//! (`+`, `*`) and implicit (blank first field) continuations, `INCLUDE`, comments,
//! `$HMNAME COMP` names, and the executive / case control / bulk sections.

use super::card::{Card, Field};
use super::error::BdfError;
use std::path::{Path, PathBuf};

/// Which part of the deck a line belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    Executive,
    CaseControl,
    Bulk,
}

/// Receives what the lexer finds, in order.
pub trait CardSink {
    fn card(&mut self, card: &Card<'_>) -> Result<(), BdfError>;
    fn header_line(&mut self, section: Section, line: &str);
    /// `$HMNAME COMP <id> "<name>"`: the elements that follow belong to that component.
    fn component(&mut self, id: u32, name: &str);
    fn warning(&mut self, message: String);
}

/// Reads a file, rejecting binary data; tolerates Latin-1 in comments.
pub fn load_text(path: &Path) -> Result<String, BdfError> {
    let bytes = std::fs::read(path).map_err(|e| BdfError::Io {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    reject_binary(path, &bytes)?;
    Ok(match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => e.into_bytes().iter().map(|&b| b as char).collect(),
    })
}

/// Refuses data with a NUL byte: that is a binary file, not bulk data text.
pub fn reject_binary(path: &Path, bytes: &[u8]) -> Result<(), BdfError> {
    match bytes.iter().position(|&b| b == 0) {
        None => Ok(()),
        Some(pos) => Err(BdfError::Line {
            file: path.to_path_buf(),
            line: bytes[..pos].iter().filter(|&&b| b == b'\n').count() + 1,
            message: "binary data (NUL byte): this is not a bulk data text file".into(),
        }),
    }
}

/// The section a main deck starts in: bulk data unless it has a `BEGIN BULK` line.
pub fn initial_section(text: &str) -> Section {
    let mut has_cend = false;
    for line in text.lines() {
        let l = line.trim_start();
        if starts_with_ci(l, "CEND") {
            has_cend = true;
        }
        if is_begin_bulk(l) {
            return if has_cend {
                Section::Executive
            } else {
                Section::CaseControl
            };
        }
    }
    Section::Bulk
}

fn starts_with_ci(s: &str, prefix: &str) -> bool {
    s.len() >= prefix.len() && s.as_bytes()[..prefix.len()].eq_ignore_ascii_case(prefix.as_bytes())
}

fn is_begin_bulk(l: &str) -> bool {
    let l = l.trim_start();
    starts_with_ci(l, "BEGIN") && {
        let rest = l[5..].trim_start();
        starts_with_ci(rest, "BULK") || starts_with_ci(rest, "SUPER") || rest.is_empty()
    }
}

/// Lexes one file (and, recursively, its INCLUDEs). Returns true once ENDDATA is reached.
pub struct Lexer<'s> {
    sink: &'s mut dyn CardSink,
    /// Files being read, outermost first (for cyclic INCLUDE detection).
    stack: Vec<PathBuf>,
    pub section: Section,
    /// Lines of the current file whose tabs were expanded (sorted).
    tabbed: Vec<u32>,
    /// Every file read, in the order first opened (canonical paths).
    pub visited: Vec<PathBuf>,
}

impl<'s> Lexer<'s> {
    pub fn new(sink: &'s mut dyn CardSink, section: Section) -> Self {
        Lexer {
            sink,
            stack: Vec::new(),
            section,
            tabbed: Vec::new(),
            visited: Vec::new(),
        }
    }

    pub fn lex_file(&mut self, path: &Path, text: &str) -> Result<bool, BdfError> {
        let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        if !self.visited.contains(&canonical) {
            self.visited.push(canonical.clone());
        }
        self.stack.push(canonical);
        let expanded;
        let (text, tabbed) = if text.contains('\t') {
            let (t, lines) = expand_tabs(text);
            expanded = t;
            (expanded.as_str(), lines)
        } else {
            (text, Vec::new())
        };
        let outer_tabbed = std::mem::replace(&mut self.tabbed, tabbed);
        let result = self.lex_lines(path, text);
        self.tabbed = outer_tabbed;
        self.stack.pop();
        result
    }

    fn lex_lines(&mut self, path: &Path, text: &str) -> Result<bool, BdfError> {
        let mut pending = Pending {
            card: Card {
                file: path,
                name: String::new(),
                line: 0,
                fields: Vec::with_capacity(32),
                tab_line: None,
            },
            live: false,
        };
        let mut lines = text.lines().enumerate().map(|(i, l)| (i as u32 + 1, l));
        while let Some((ln, raw)) = lines.next() {
            let line = raw.strip_suffix('\r').unwrap_or(raw);
            if let Some(comment) = line.strip_prefix('$') {
                self.comment(comment);
                continue;
            }
            if self.section != Section::Bulk {
                self.header(path, ln, line, &mut lines)?;
                continue;
            }
            let content = line.split('$').next().unwrap_or("");
            if content.trim().is_empty() {
                continue;
            }
            let head = content.trim_start();
            if starts_with_ci(head, "INCLUDE")
                && !head[7..].starts_with(|c: char| c.is_ascii_alphanumeric())
            {
                self.flush(&mut pending)?;
                self.include(path, ln, head, &mut lines)?;
                continue;
            }
            if starts_with_ci(head, "ENDDATA") {
                self.flush(&mut pending)?;
                return Ok(true);
            }
            if is_begin_bulk(head) {
                self.sink.warning(format!(
                    "{}:{ln}: second BEGIN BULK ignored",
                    path.display()
                ));
                continue;
            }
            self.bulk_line(path, ln, content, &mut pending)?;
        }
        self.flush(&mut pending)?;
        Ok(false)
    }

    fn flush(&mut self, pending: &mut Pending<'_>) -> Result<(), BdfError> {
        if !pending.live {
            return Ok(());
        }
        pending.live = false;
        self.sink.card(&pending.card)
    }

    fn comment(&mut self, comment: &str) {
        let Some(rest) = comment.strip_prefix("HMNAME") else {
            return;
        };
        let rest = rest.trim_start();
        let Some(rest) = rest.strip_prefix("COMP") else {
            return;
        };
        let rest = rest.trim_start();
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        let Ok(id) = digits.parse::<u32>() else {
            return;
        };
        let after = &rest[digits.len()..];
        if let Some(start) = after.find('"') {
            if let Some(len) = after[start + 1..].find('"') {
                self.sink.component(id, &after[start + 1..start + 1 + len]);
            }
        }
    }

    fn header<'t>(
        &mut self,
        path: &Path,
        ln: u32,
        line: &'t str,
        lines: &mut impl Iterator<Item = (u32, &'t str)>,
    ) -> Result<(), BdfError> {
        let head = line.trim_start();
        if is_begin_bulk(head) {
            self.section = Section::Bulk;
            return Ok(());
        }
        if starts_with_ci(head, "INCLUDE") {
            return self.include(path, ln, head, lines);
        }
        self.sink.header_line(self.section, line);
        if self.section == Section::Executive && head.trim_end().eq_ignore_ascii_case("CEND") {
            self.section = Section::CaseControl;
        }
        Ok(())
    }

    /// `INCLUDE 'file'`, the quoted name possibly continued over several lines.
    fn include<'t>(
        &mut self,
        path: &Path,
        ln: u32,
        head: &'t str,
        lines: &mut impl Iterator<Item = (u32, &'t str)>,
    ) -> Result<(), BdfError> {
        let err = |message: String| BdfError::Line {
            file: path.to_path_buf(),
            line: ln as usize,
            message,
        };
        let mut spec = head[7..].trim().to_string();
        let quote = spec.chars().next();
        let name = match quote {
            Some(q @ ('\'' | '"')) => {
                while spec[1..].find(q).is_none() {
                    match lines.next() {
                        Some((_, more)) => spec.push_str(more.trim()),
                        None => return Err(err("INCLUDE: file name has no closing quote".into())),
                    }
                }
                let end = spec[1..].find(q).expect("closing quote found") + 1;
                spec[1..end].to_string()
            }
            _ => spec.split_whitespace().next().unwrap_or("").to_string(),
        };
        if name.is_empty() {
            return Err(err("INCLUDE without a file name".into()));
        }
        let target = path.parent().unwrap_or(Path::new(".")).join(&name);
        let canonical = std::fs::canonicalize(&target).map_err(|e| {
            err(format!(
                "INCLUDE '{name}': cannot open {}: {e}",
                target.display()
            ))
        })?;
        if self.stack.contains(&canonical) {
            return Err(err(format!(
                "INCLUDE '{name}' is cyclic: {} is already being read",
                target.display()
            )));
        }
        // A directory, device or pipe is no deck (and reading /dev/zero or a FIFO never ends).
        if !std::fs::metadata(&canonical).is_ok_and(|m| m.is_file()) {
            return Err(err(format!(
                "INCLUDE '{name}': {} is not a regular file",
                target.display()
            )));
        }
        let text = load_text(&target).map_err(|e| match e {
            BdfError::Io { message, .. } => err(format!(
                "INCLUDE '{name}': cannot read {}: {message}",
                target.display()
            )),
            other => other,
        })?;
        if self.lex_file(&target, &text)? {
            self.sink.warning(format!(
                "{}: ENDDATA inside an included file ends only that file",
                target.display()
            ));
        }
        Ok(())
    }

    fn bulk_line<'t>(
        &mut self,
        path: &'t Path,
        ln: u32,
        content: &'t str,
        pending: &mut Pending<'t>,
    ) -> Result<(), BdfError> {
        let err = |message: String| BdfError::Line {
            file: path.to_path_buf(),
            line: ln as usize,
            message,
        };
        let free = content.contains(',');
        let tab = (!free && self.tabbed.binary_search(&ln).is_ok()).then_some(ln);
        if !content.is_ascii() {
            return Err(err("non-ASCII character in a bulk data line".into()));
        }
        let (first, rest): (&str, &str) = if free {
            content.split_once(',').unwrap_or((content, ""))
        } else {
            (
                &content[..content.len().min(8)],
                content.get(8..).unwrap_or(""),
            )
        };
        let first = first.trim();
        let continuation = first.is_empty() || first.starts_with('+') || first.starts_with('*');
        let large = if continuation {
            first.starts_with('*')
        } else {
            first.ends_with('*')
        };
        if continuation {
            if !pending.live {
                return Err(err(format!(
                    "continuation line \"{}\" with no card before it",
                    content.trim_end()
                )));
            }
            let card = &mut pending.card;
            push_fields(&mut card.fields, rest, free, large, ln);
            card.tab_line = card.tab_line.or(tab);
            Ok(())
        } else {
            self.flush(pending)?;
            let name = first.trim_end_matches('*');
            if !name.starts_with(|c: char| c.is_ascii_alphabetic())
                || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            {
                return Err(err(format!("\"{first}\" is not a card name")));
            }
            // The card's buffers are reused from card to card: no allocation per card.
            let card = &mut pending.card;
            card.name.clear();
            card.name
                .extend(name.chars().map(|c| c.to_ascii_uppercase()));
            card.line = ln;
            card.fields.clear();
            card.tab_line = tab;
            push_fields(&mut card.fields, rest, free, large, ln);
            pending.live = true;
            Ok(())
        }
    }
}

/// The card being gathered over its continuation lines.
struct Pending<'t> {
    card: Card<'t>,
    live: bool,
}

/// Expands tabs in fixed-field bulk lines to 8-column stops (comments and free-field lines
/// keep theirs: a tab there is plain white space). Returns the text and the expanded lines.
fn expand_tabs(text: &str) -> (String, Vec<u32>) {
    let mut out = String::with_capacity(text.len() + 64);
    let mut lines = Vec::new();
    for (i, line) in text.split_inclusive('\n').enumerate() {
        // Only the data before a `$` comment decides: a tab or comma in the comment is text.
        let data = line.split('$').next().unwrap_or("");
        if !data.contains('\t') || data.contains(',') {
            out.push_str(line);
            continue;
        }
        lines.push(i as u32 + 1);
        let mut col = 0;
        for ch in line.chars() {
            if ch == '\t' {
                let next = (col / 8 + 1) * 8;
                out.extend(std::iter::repeat_n(' ', next - col));
                col = next;
            } else {
                out.push(ch);
                col += 1;
            }
        }
    }
    (out, lines)
}

/// Appends one physical line's data fields, padded to the line's full width (8 small, 4 large)
/// so that field positions over continuations match Nastran's numbering. Columns 73-80 (the
/// continuation id) and anything beyond are ignored, as Nastran does.
fn push_fields<'t>(fields: &mut Vec<Field<'t>>, rest: &'t str, free: bool, large: bool, ln: u32) {
    let per_line = if large { 4 } else { 8 };
    if free {
        let tokens: Vec<&str> = rest.split(',').collect();
        // A long free-field line runs on: after each line's worth of data comes a
        // continuation field, which is skipped.
        for (chunk_no, chunk) in tokens.chunks(per_line + 1).enumerate() {
            let data = &chunk[..chunk.len().min(per_line)];
            if chunk_no > 0 && data.iter().all(|t| t.trim().is_empty()) {
                continue;
            }
            for k in 0..per_line {
                let text = data.get(k).map_or("", |t| t.trim());
                fields.push(Field {
                    text,
                    line: ln,
                    pos: k as u8 + 2,
                });
            }
        }
    } else {
        let width = if large { 16 } else { 8 };
        for k in 0..per_line {
            let start = (k * width).min(rest.len());
            let end = ((k + 1) * width).min(rest.len());
            fields.push(Field {
                text: rest[start..end].trim(),
                line: ln,
                pos: k as u8 + 2,
            });
        }
    }
}
