//! Tab completion and signature hints for the REPL.
//!
//! Outside strings, a word completes to a script function, a variable or a keyword; after a `.`
//! to a function or property (methods are functions taking the value first). Inside a string
//! literal, what completes depends on the call the string is an argument of: posture names for
//! `set_posture(m, "…`, named points for `m.point("…`, `amplitude("…` and `outputs: ["…`,
//! joints for `solve_linkage(m, "…`, function names for `help("…`, and file paths otherwise.
//! Point, posture and joint names come from the models held in the session's variables. A
//! leading `:` completes the REPL commands, and `:load ` a file path.

use crate::script::model::ModelHandle;
use rhai::{Engine, Scope};
use std::cell::RefCell;
use std::collections::{BTreeSet, HashMap};
use std::path::Path;

const KEYWORDS: [&str; 17] = [
    "let", "const", "fn", "if", "else", "for", "in", "while", "loop", "return", "true", "false",
    "import", "try", "catch", "break", "continue",
];

/// The REPL's own commands (without the colon).
const COMMANDS: [&str; 4] = ["help", "vars", "load", "quit"];

/// Names from the session's models.
#[derive(Debug, Default)]
struct SessionNames {
    variables: BTreeSet<String>,
    points: BTreeSet<String>,
    postures: BTreeSet<String>,
    joints: BTreeSet<String>,
}

/// Everything the completer and the hinter know.
#[derive(Debug, Default)]
pub struct Completions {
    /// Script functions (boomdyn's and Rhai's standard library).
    functions: BTreeSet<String>,
    /// Property names (`m.x` style getters).
    properties: BTreeSet<String>,
    /// Function name → its signatures, as `help(name)` shows them.
    signatures: HashMap<String, Vec<String>>,
    session: RefCell<SessionNames>,
}

/// What the text before a string literal says about it.
#[derive(Debug, PartialEq)]
enum Context {
    /// An argument of a call of this function (innermost open parenthesis).
    Call(String),
    /// An element of an array that is the value of this map key (`outputs: [`).
    Key(String),
    Other,
}

impl Completions {
    /// Reads the function names and signatures from `engine`'s metadata.
    pub fn new(engine: &Engine) -> Self {
        let mut c = Completions::default();
        for (name, ours) in engine
            .collect_fn_metadata(
                None,
                |info| Some((info.metadata.name.to_string(), false)),
                true,
            )
            .into_iter()
            .chain(engine.collect_fn_metadata(
                None,
                |info| Some((info.metadata.name.to_string(), true)),
                false,
            ))
        {
            if let Some(prop) = name.strip_prefix("get$") {
                c.properties.insert(prop.to_string());
            } else if rhai::is_valid_identifier(&name) && !name.starts_with("set$") {
                if ours && !c.signatures.contains_key(&name) {
                    if let Some(s) = signatures(engine, &name) {
                        c.signatures.insert(name.clone(), s);
                    }
                }
                c.functions.insert(name);
            }
        }
        c
    }

    /// Refreshes the names of variables and of the points, postures and joints of every model
    /// held in `scope`; called after each input.
    pub fn update(&self, scope: &Scope) {
        let mut names = SessionNames::default();
        for (name, _, value) in scope.iter() {
            names.variables.insert(name.to_string());
            if let Some(m) = value.read_lock::<ModelHandle>() {
                let loaded = m.read();
                if let Some(k) = &loaded.kinematics {
                    names.points.extend(k.spec.points.keys().cloned());
                    names.postures.extend(k.spec.postures.keys().cloned());
                    names
                        .joints
                        .extend(k.joint_names().iter().map(|s| s.to_string()));
                }
            }
        }
        *self.session.borrow_mut() = names;
    }

    /// Candidates for the word ending at `pos` in `line`: where the replaced word starts and the
    /// full replacements, sorted.
    pub fn complete(&self, line: &str, pos: usize) -> (usize, Vec<String>) {
        let before = &line[..pos];
        // REPL commands, and the file of `:load`.
        if let Some(command) = before.strip_prefix(':') {
            if let Some(path) = command.strip_prefix("load ") {
                let path = path.trim_start();
                let (start, found) = complete_path(path);
                return (pos - path.len() + start, found);
            }
            let found = COMMANDS
                .iter()
                .filter(|c| c.starts_with(command))
                .map(|c| format!(":{c}"))
                .collect();
            return (0, found);
        }
        if let Some(quote) = open_string(before) {
            let prefix = &before[quote + 1..];
            let session = self.session.borrow();
            let names: Vec<&String> = match context(&before[..quote]) {
                Context::Call(f) if f == "set_posture" => session.postures.iter().collect(),
                Context::Call(f) if f == "solve_linkage" => session.joints.iter().collect(),
                Context::Call(f) if f == "help" => self.functions.iter().collect(),
                Context::Call(f)
                    if matches!(
                        f.as_str(),
                        "point" | "amplitude" | "spectrum" | "peaks" | "shape"
                    ) =>
                {
                    session.points.iter().collect()
                }
                Context::Key(k) if k == "outputs" => session.points.iter().collect(),
                Context::Key(k) if k == "postures" => session.postures.iter().collect(),
                _ => {
                    let (start, paths) = complete_path(prefix);
                    return (quote + 1 + start, paths);
                }
            };
            return (quote + 1, starting_with(names, prefix));
        }
        let start = before
            .char_indices()
            .rev()
            .take_while(|(_, c)| c.is_alphanumeric() || *c == '_')
            .last()
            .map_or(pos, |(i, _)| i);
        let word = &before[start..];
        let after_dot = before[..start].trim_end().ends_with('.');
        if word.is_empty() && !after_dot {
            return (pos, Vec::new());
        }
        let session = self.session.borrow();
        let candidates: Vec<&String> = if after_dot {
            self.functions.iter().chain(&self.properties).collect()
        } else {
            self.functions.iter().chain(&session.variables).collect()
        };
        let mut found = starting_with(candidates, word);
        if !after_dot {
            found.extend(
                KEYWORDS
                    .iter()
                    .filter(|k| k.starts_with(word))
                    .map(|k| k.to_string()),
            );
        }
        found.sort();
        found.dedup();
        (start, found)
    }

    /// The signature of the function whose call the cursor is in, shown after the input.
    pub fn hint(&self, line: &str, pos: usize) -> Option<String> {
        if pos < line.len() {
            return None;
        }
        let outside = open_string(line).map_or(line, |q| &line[..q]);
        let Context::Call(name) = context(outside) else {
            return None;
        };
        let s = self.signatures.get(&name)?;
        let more = match s.len() {
            1 => String::new(),
            n => format!("  (+{} more: help(\"{name}\"))", n - 1),
        };
        Some(format!("   {}{more}", s[0]))
    }
}

/// The signatures of `help(name)`: its lines up to the first blank one, without the topic.
fn signatures(engine: &Engine, name: &str) -> Option<Vec<String>> {
    let text = engine.eval::<String>(&format!("help({name:?})")).ok()?;
    let lines: Vec<String> = text
        .lines()
        .take_while(|l| !l.trim().is_empty())
        .map(|l| l.split("    [").next().unwrap_or(l).to_string())
        .collect();
    (!lines.is_empty()).then_some(lines)
}

fn starting_with<'a>(names: impl IntoIterator<Item = &'a String>, prefix: &str) -> Vec<String> {
    names
        .into_iter()
        .filter(|n| n.starts_with(prefix))
        .cloned()
        .collect()
}

/// The byte index of the `"` that opens a string still open at the end of `text`.
fn open_string(text: &str) -> Option<usize> {
    let mut open = None;
    let mut escaped = false;
    for (i, c) in text.char_indices() {
        match (open, c) {
            (Some(_), _) if escaped => escaped = false,
            (Some(_), '\\') => escaped = true,
            (Some(_), '"') => open = None,
            (None, '"') => open = Some(i),
            _ => {}
        }
    }
    open
}

/// The innermost bracket still open at the end of `text` (strings skipped), read as a call or
/// a map key's array.
fn context(text: &str) -> Context {
    let mut stack: Vec<(char, usize)> = Vec::new();
    let (mut in_string, mut escaped) = (false, false);
    for (i, c) in text.char_indices() {
        if in_string {
            match c {
                _ if escaped => escaped = false,
                '\\' => escaped = true,
                '"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match c {
            '"' => in_string = true,
            '(' | '[' | '{' => stack.push((c, i)),
            ')' | ']' | '}' => {
                stack.pop();
            }
            _ => {}
        }
    }
    let Some(&(bracket, at)) = stack.last() else {
        return Context::Other;
    };
    let head = text[..at].trim_end();
    let word: String = {
        let rev: String = head
            .chars()
            .rev()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        rev.chars().rev().collect()
    };
    match bracket {
        '(' if !word.is_empty() => Context::Call(word),
        '[' => match head.strip_suffix(':') {
            Some(key) => {
                let key: String = key
                    .trim_end()
                    .chars()
                    .rev()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect::<String>()
                    .chars()
                    .rev()
                    .collect();
                Context::Key(key)
            }
            None => Context::Other,
        },
        _ => Context::Other,
    }
}

/// Files and directories starting with `prefix` (a path typed inside a string): where the
/// replaced file name starts within `prefix`, and the names, directories with a trailing `/`.
fn complete_path(prefix: &str) -> (usize, Vec<String>) {
    let split = prefix.rfind('/').map_or(0, |i| i + 1);
    let (dir, file) = prefix.split_at(split);
    let dir_path = if dir.is_empty() {
        Path::new(".")
    } else {
        Path::new(dir)
    };
    let Ok(entries) = std::fs::read_dir(dir_path) else {
        return (split, Vec::new());
    };
    let mut names: Vec<String> = entries
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_str()?.to_string();
            // Hidden files only when asked for.
            if !name.starts_with(file) || (name.starts_with('.') && !file.starts_with('.')) {
                return None;
            }
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            Some(if is_dir { name + "/" } else { name })
        })
        .collect();
    names.sort();
    (split, names)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_open_bracket_tells_what_a_string_is_for() {
        assert_eq!(
            context("set_posture(m, "),
            Context::Call("set_posture".into())
        );
        assert_eq!(context("m.point("), Context::Call("point".into()));
        assert_eq!(
            context("run_periodic(m, exc, #{ modes: modes, outputs: ["),
            Context::Key("outputs".into())
        );
        assert_eq!(
            context("f(\"(\", g(1), "),
            Context::Call("f".into()),
            "brackets inside strings and closed calls are skipped"
        );
        assert_eq!(context("let a = [1, "), Context::Other);
        assert_eq!(open_string("load_model(\"mod"), Some(11));
        assert_eq!(open_string("f(\"a\\\"b\", \"c"), Some(10));
        assert_eq!(open_string("f(\"a\")"), None);
    }
}
