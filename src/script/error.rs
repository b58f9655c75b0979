//! Script errors: how registered functions raise them and how they are shown to people.
//!
//! Functions raise `Box<EvalAltResult>` without a position; Rhai attaches the call's line and
//! column. [`render`] turns an error into `file:LINE:COL: message`, the offending source line with
//! a caret, and the chain of script-function calls that led there.

use rhai::{EvalAltResult, ParseErrorType, Position};
use std::collections::HashMap;
use std::fmt::{Display, Write as _};

/// A function was called with an argument it cannot use: names the function, the argument and
/// what was expected, so the message alone tells how to fix the call.
pub fn bad_argument(
    function: &str,
    argument: &str,
    expected: &str,
    got: impl Display,
) -> Box<EvalAltResult> {
    format!("{function}: argument `{argument}` must be {expected}, got {got}").into()
}

/// A function could not do its work (a file that does not read, a deck with an error).
pub fn failed(function: &str, message: impl Display) -> Box<EvalAltResult> {
    format!("{function}: {message}").into()
}

/// The texts an error's positions refer to: the input that was evaluated and, for an error inside
/// a script function, the input that defined the function (in the REPL, an earlier line).
#[derive(Debug, Default)]
pub struct Sources {
    inputs: Vec<(String, String)>,
    /// Script function name → index of the input that defined it last.
    functions: HashMap<String, usize>,
}

impl Sources {
    /// Adds an evaluated text under the name errors show for it (`script.rhai`, `repl:3`); returns
    /// its index.
    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> usize {
        self.inputs.push((name.into(), text.into()));
        self.inputs.len() - 1
    }

    /// Records that input `index` defines the script function `name`.
    pub fn define(&mut self, name: &str, index: usize) {
        self.functions.insert(name.to_string(), index);
    }

    fn input(&self, index: usize) -> (&str, &str) {
        self.inputs
            .get(index)
            .map_or(("<script>", ""), |(n, t)| (n.as_str(), t.as_str()))
    }
}

/// Formats `err` raised while evaluating input `main` of `sources`.
pub fn render(err: &EvalAltResult, sources: &Sources, main: usize) -> String {
    // Walk into the script-function calls; the innermost error is where it went wrong.
    let mut calls = Vec::new();
    let mut at = main;
    let mut e = err;
    loop {
        match e {
            EvalAltResult::ErrorInFunctionCall(name, _, inner, pos) => {
                calls.push((name.as_str(), at, *pos));
                at = sources.functions.get(name).copied().unwrap_or(at);
                e = inner;
            }
            EvalAltResult::ErrorInModule(name, inner, pos) => {
                calls.push((name.as_str(), at, *pos));
                e = inner;
            }
            _ => break,
        }
    }
    let (file, text) = sources.input(at);
    let mut out = format!("{}: {}\n", location(file, e.position()), message(e));
    if let (Some(line), Some(col)) = (e.position().line(), e.position().position()) {
        if let Some(src) = text.lines().nth(line - 1) {
            let caret: String = src
                .chars()
                .take(col - 1)
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            let _ = writeln!(out, "{line:>5} | {src}\n      | {caret}^");
        }
    }
    for (name, input, pos) in calls.iter().rev() {
        let (file, _) = sources.input(*input);
        let _ = writeln!(out, "  in `{name}`, called at {}", location(file, *pos));
    }
    out
}

fn location(file: &str, pos: Position) -> String {
    match (pos.line(), pos.position()) {
        (Some(l), Some(c)) => format!("{file}:{l}:{c}"),
        (Some(l), None) => format!("{file}:{l}"),
        _ => file.to_string(),
    }
}

/// The message without Rhai's ` (line 3, position 9)` suffix, which [`render`] shows its own way.
fn message(e: &EvalAltResult) -> String {
    match e {
        EvalAltResult::ErrorRuntime(value, _) if value.is_string() => value.to_string(),
        EvalAltResult::ErrorTooManyOperations(_) => format!(
            "stopped after {} operations (the limit): an endless loop?",
            super::MAX_OPERATIONS
        ),
        EvalAltResult::ErrorTerminated(reason, _) => reason.to_string(),
        EvalAltResult::ErrorParsing(ParseErrorType::VariableUndefined(name), _) => {
            format!("undefined variable `{name}`")
        }
        EvalAltResult::ErrorParsing(kind, _) => format!("syntax error: {kind}"),
        other => {
            let text = other.to_string();
            let suffix = format!(" ({})", other.position());
            match text.strip_suffix(&suffix) {
                Some(t) if !other.position().is_none() => t.to_string(),
                _ => text,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caret_points_at_the_column_under_tabs() {
        let mut sources = Sources::default();
        let main = sources.add("s.rhai", "let a = 1;\n\tlet b = nope(a);\n");
        let err: EvalAltResult =
            EvalAltResult::ErrorRuntime("nope: broken".into(), Position::new(2, 10));
        let text = render(&err, &sources, main);
        assert_eq!(
            text,
            "s.rhai:2:10: nope: broken\n    2 | \tlet b = nope(a);\n      | \t        ^\n"
        );
    }
}
