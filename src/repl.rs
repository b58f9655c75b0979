//! `boomdyn repl`: the interactive session. Variables and script functions persist from one input
//! to the next; an error in one input leaves what earlier inputs defined intact. On a terminal it
//! uses rustyline (history, line editing, multi-line input); with piped input it reads stdin line
//! by line with the same evaluation and the same multi-line rule, so sessions can be scripted and
//! tested (`echo '1 + 2' | boomdyn repl` prints `3`).

mod completion;

pub use completion::Completions;

use crate::script::{apply_limits, new_engine, render, Sources};
use anyhow::{bail, Context, Result};
use rhai::{Array, Dynamic, Engine, EvalAltResult, LexError, Map, ParseErrorType, Scope, AST};
use rustyline::completion::{Completer, Pair};
use rustyline::error::ReadlineError;
use rustyline::highlight::Highlighter;
use rustyline::hint::{Hint, Hinter};
use rustyline::history::DefaultHistory;
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{Cmd, Editor, EventHandler, Helper};
use rustyline::{KeyCode, KeyEvent, Modifiers};
use std::borrow::Cow;
use std::io::{BufRead, IsTerminal};
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

const COMMANDS: &str = "\
REPL commands:
  :help               this list (help() lists the script functions)
  :vars               the variables defined so far
  :load script.rhai   evaluate a script here; its variables and functions stay
  :quit               leave (also Ctrl-D)
Input continues on the next line while a bracket or string is open; an empty line ends it.
Alt-Enter inserts a line break. Ctrl-C stops a running evaluation.
Tab completes functions, methods and variables; inside a string, postures (set_posture),
points (m.point, outputs), joints (solve_linkage) and file names. A call shows its signature.";

/// Runs the REPL on the terminal, or on piped stdin. Piped input fails (non-zero exit) when any
/// input failed, so a CI job that pipes a session into the REPL notices.
pub fn run() -> Result<()> {
    let cancel = Arc::new(AtomicBool::new(false));
    let mut session = Session::new(new_engine(cancel.clone()), cancel.clone());
    if std::io::stdin().is_terminal() {
        interrupt::install(cancel);
        interactive(&mut session)
    } else {
        piped(&mut session, std::io::stdin().lock())?;
        match session.failures {
            0 => Ok(()),
            1 => bail!("1 input failed"),
            n => bail!("{n} inputs failed"),
        }
    }
}

/// What an input asks the loop to do next.
#[derive(PartialEq)]
enum Flow {
    Continue,
    Quit,
}

/// The state that persists between inputs.
struct Session {
    engine: Engine,
    scope: Scope<'static>,
    /// Script functions defined so far; statements are dropped after each input.
    functions: AST,
    sources: Sources,
    cancel: Arc<AtomicBool>,
    /// Inputs evaluated so far, to name them (`repl#3`) in error messages.
    inputs: usize,
    failures: usize,
}

impl Session {
    fn new(engine: Engine, cancel: Arc<AtomicBool>) -> Self {
        Session {
            engine,
            scope: Scope::new(),
            functions: AST::empty(),
            sources: Sources::default(),
            cancel,
            inputs: 0,
            failures: 0,
        }
    }

    fn handle(&mut self, input: &str) -> Flow {
        let trimmed = input.trim();
        if trimmed.is_empty() {
            return Flow::Continue;
        }
        if let Some(command) = trimmed.strip_prefix(':') {
            return self.command(command);
        }
        self.inputs += 1;
        self.evaluate(format!("repl#{}", self.inputs), input.to_string());
        Flow::Continue
    }

    fn command(&mut self, command: &str) -> Flow {
        let (name, arg) = command
            .split_once(char::is_whitespace)
            .map_or((command, ""), |(n, a)| (n, a.trim()));
        match name {
            "quit" | "q" | "exit" => return Flow::Quit,
            "help" | "h" => println!("{COMMANDS}"),
            "vars" => self.print_vars(),
            "load" if !arg.is_empty() => match std::fs::read_to_string(arg) {
                Ok(text) => self.evaluate(arg.to_string(), text),
                Err(e) => self.fail(&format!(":load {arg}: cannot read: {e}")),
            },
            "load" => self.fail(":load needs a file: :load script.rhai"),
            _ => self.fail(&format!("unknown command :{name} (:help lists them)")),
        }
        Flow::Continue
    }

    fn fail(&mut self, message: &str) {
        eprintln!("{message}");
        self.failures += 1;
    }

    fn print_vars(&self) {
        if self.scope.is_empty() {
            println!("(no variables yet)");
        }
        for (name, constant, value) in self.scope.iter() {
            // One line per variable: a table (`modes`) shows its first line.
            let full = compact(&self.engine, &value);
            let mut text = full.lines().next().unwrap_or_default().to_string();
            if text.chars().count() > 100 || text.len() < full.trim_end().len() {
                text = text.chars().take(97).collect::<String>() + "...";
            }
            let kind = if constant { "const " } else { "" };
            println!(
                "{kind}{name}: {} = {text}",
                self.engine.map_type_name(value.type_name())
            );
        }
    }

    /// Compiles and runs one input in the persistent scope and prints its value or its error.
    fn evaluate(&mut self, name: String, text: String) {
        let index = self.sources.add(name, text.clone());
        self.cancel.store(false, Ordering::Relaxed);
        let result = self
            .engine
            .compile_with_scope(&self.scope, &text)
            .map_err(Box::<EvalAltResult>::from)
            .and_then(|ast| {
                let defined: Vec<String> =
                    ast.iter_functions().map(|f| f.name.to_string()).collect();
                for f in &defined {
                    self.sources.define(f, index);
                }
                self.functions += ast;
                let result = self
                    .engine
                    .eval_ast_with_scope::<Dynamic>(&mut self.scope, &self.functions);
                self.functions.clear_statements();
                result
            });
        match result {
            Ok(value) if value.is_unit() => {}
            Ok(value) => println!("{}", show(&self.engine, &value)),
            Err(e) => {
                eprint!("{}", render(&e, &self.sources, index));
                self.failures += 1;
            }
        }
    }
}

/// Decides whether an input is complete, with a parse-only engine (no strict variables, so that it
/// needs no scope) that has the same limits as the evaluating one.
struct Completeness {
    parser: Engine,
}

impl Completeness {
    fn new() -> Self {
        let mut parser = Engine::new_raw();
        apply_limits(&mut parser);
        Completeness { parser }
    }

    /// Keep reading while the parser ran out of input: an open bracket, block or string. An empty
    /// last line always ends the input, so a real syntax error is shown instead of waiting.
    fn needs_more(&self, text: &str) -> bool {
        if text.trim().is_empty() || text.trim_start().starts_with(':') {
            return false;
        }
        if text.trim_end_matches([' ', '\t']).ends_with('\n') {
            return false;
        }
        let last_line = text.split('\n').count();
        match self.parser.compile(text) {
            Ok(_) => false,
            Err(e) => match e.err_type() {
                ParseErrorType::UnexpectedEOF
                | ParseErrorType::BadInput(LexError::UnterminatedString) => true,
                // `[1, 2` reports a missing `]` where the input ends.
                ParseErrorType::MissingToken(..) => {
                    e.position().line().is_none_or(|l| l >= last_line)
                }
                _ => false,
            },
        }
    }
}

#[derive(Helper)]
struct InputHelper {
    completeness: Completeness,
    completions: Rc<Completions>,
}

impl Completer for InputHelper {
    type Candidate = Pair;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        _: &rustyline::Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Pair>)> {
        let (start, names) = self.completions.complete(line, pos);
        let pairs = names
            .into_iter()
            .map(|n| Pair {
                display: n.clone(),
                replacement: n,
            })
            .collect();
        Ok((start, pairs))
    }
}

/// A signature shown after the input; it is not text to insert (→ does not accept it).
struct SignatureHint(String);

impl Hint for SignatureHint {
    fn display(&self) -> &str {
        &self.0
    }
    fn completion(&self) -> Option<&str> {
        None
    }
}

impl Hinter for InputHelper {
    type Hint = SignatureHint;

    fn hint(&self, line: &str, pos: usize, _: &rustyline::Context<'_>) -> Option<SignatureHint> {
        self.completions.hint(line, pos).map(SignatureHint)
    }
}

impl Highlighter for InputHelper {
    /// Hints dimmed, so they do not read as typed text.
    fn highlight_hint<'h>(&self, hint: &'h str) -> Cow<'h, str> {
        Cow::Owned(format!("\x1b[2m{hint}\x1b[0m"))
    }
}

impl Validator for InputHelper {
    fn validate(&self, ctx: &mut ValidationContext<'_>) -> rustyline::Result<ValidationResult> {
        Ok(if self.completeness.needs_more(ctx.input()) {
            ValidationResult::Incomplete
        } else {
            ValidationResult::Valid(None)
        })
    }
}

fn interactive(session: &mut Session) -> Result<()> {
    let config = rustyline::Config::builder()
        .max_history_size(10_000)?
        .history_ignore_dups(true)?
        .auto_add_history(false)
        .build();
    let mut editor: Editor<InputHelper, DefaultHistory> = Editor::with_config(config)?;
    let completions = Rc::new(Completions::new(&session.engine));
    editor.set_helper(Some(InputHelper {
        completeness: Completeness::new(),
        completions: completions.clone(),
    }));
    editor.bind_sequence(
        KeyEvent(KeyCode::Enter, Modifiers::ALT),
        EventHandler::Simple(Cmd::Newline),
    );
    let history = history_path();
    if let Some(path) = &history {
        // A first session has no history yet.
        let _ = editor.load_history(path);
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
    }
    println!(
        "boomdyn {} — :help for commands, help() for functions",
        env!("CARGO_PKG_VERSION")
    );
    let mut history_warned = false;
    loop {
        match editor.readline("boomdyn> ") {
            Ok(input) => {
                editor.add_history_entry(input.as_str())?;
                // Appended entry by entry so that a session ended by a second Ctrl-C keeps them.
                if let Some(path) = &history {
                    if let Err(e) = editor.append_history(path) {
                        if !history_warned {
                            eprintln!("warning: cannot save history to {}: {e}", path.display());
                            history_warned = true;
                        }
                    }
                }
                if session.handle(&input) == Flow::Quit {
                    break;
                }
                completions.update(&session.scope);
            }
            Err(ReadlineError::Interrupted) => continue,
            Err(ReadlineError::Eof) => break,
            Err(e) => return Err(e).context("reading input"),
        }
    }
    Ok(())
}

fn piped(session: &mut Session, input: impl BufRead) -> Result<()> {
    let completeness = Completeness::new();
    let mut buffer = String::new();
    for line in input.lines() {
        let line = line.context("reading standard input")?;
        if !buffer.is_empty() {
            buffer.push('\n');
        }
        buffer.push_str(&line);
        if completeness.needs_more(&buffer) {
            continue;
        }
        let flow = session.handle(&buffer);
        buffer.clear();
        if flow == Flow::Quit {
            return Ok(());
        }
    }
    session.handle(&buffer);
    Ok(())
}

/// `$BOOMDYN_HISTORY`, else `$XDG_STATE_HOME/boomdyn/history`, else
/// `~/.local/state/boomdyn/history` (the XDG default). Relative XDG paths are ignored, as the
/// XDG specification asks.
fn history_path() -> Option<PathBuf> {
    let var = |name| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(path) = var("BOOMDYN_HISTORY") {
        return Some(path);
    }
    let state = var("XDG_STATE_HOME")
        .filter(|p| p.is_absolute())
        .or_else(|| var("HOME").map(|h| h.join(".local/state")))?;
    Some(state.join("boomdyn/history"))
}

/// A result as people read it: a string as its text, arrays and maps laid out over lines when
/// they do not fit on one.
fn show(engine: &Engine, value: &Dynamic) -> String {
    if value.is_string() {
        return value.to_string();
    }
    pretty(engine, value, 0)
}

const WIDTH: usize = 80;

fn pretty(engine: &Engine, value: &Dynamic, indent: usize) -> String {
    let one_line = compact(engine, value);
    if indent + one_line.len() <= WIDTH || !(value.is_array() || value.is_map()) {
        return one_line;
    }
    let pad = " ".repeat(indent + 2);
    let items: Vec<String> = if let Some(array) = value.read_lock::<Array>() {
        array
            .iter()
            .map(|v| format!("{pad}{}", pretty(engine, v, indent + 2)))
            .collect()
    } else if let Some(map) = value.read_lock::<Map>() {
        map.iter()
            .map(|(k, v)| format!("{pad}{}: {}", key(k), pretty(engine, v, indent + 2)))
            .collect()
    } else {
        return one_line;
    };
    let (open, close) = if value.is_map() {
        ("#{", "}")
    } else {
        ("[", "]")
    };
    format!(
        "{open}\n{},\n{}{close}",
        items.join(",\n"),
        " ".repeat(indent)
    )
}

/// A value on one line in Rhai syntax (strings quoted), so it can be pasted back.
fn compact(engine: &Engine, value: &Dynamic) -> String {
    if value.is_string() {
        format!("{:?}", value.to_string())
    } else if let Ok(c) = value.as_char() {
        format!("{c:?}")
    } else if let Some(array) = value.read_lock::<Array>() {
        let items: Vec<String> = array.iter().map(|v| compact(engine, v)).collect();
        format!("[{}]", items.join(", "))
    } else if let Some(map) = value.read_lock::<Map>() {
        let items: Vec<String> = map
            .iter()
            .map(|(k, v)| format!("{}: {}", key(k), compact(engine, v)))
            .collect();
        format!("#{{{}}}", items.join(", "))
    } else if value.is_variant() {
        // A registered type prints through its own `to_string` (Model → "Model(…)").
        let mut scope = Scope::new();
        scope.push("value", value.clone());
        engine
            .eval_with_scope::<String>(&mut scope, "to_string(value)")
            .unwrap_or_else(|_| engine.map_type_name(value.type_name()).to_string())
    } else {
        value.to_string()
    }
}

fn key(k: &str) -> String {
    if rhai::is_valid_identifier(k) {
        k.to_string()
    } else {
        format!("{k:?}")
    }
}

/// Ctrl-C while a script runs sets the engine's cancel flag (the script stops at its next
/// operation with "interrupted"); a second Ctrl-C before it stops, for example inside a long
/// solver call, ends the program. At the prompt rustyline reads Ctrl-C as a key instead.
#[cfg(unix)]
mod interrupt {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, OnceLock};

    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

    extern "C" fn on_sigint(_: libc::c_int) {
        if let Some(flag) = FLAG.get() {
            if flag.swap(true, Ordering::SeqCst) {
                // SAFETY: _exit is async-signal-safe.
                unsafe { libc::_exit(130) }
            }
        }
    }

    pub fn install(flag: Arc<AtomicBool>) {
        if FLAG.set(flag).is_ok() {
            let handler: extern "C" fn(libc::c_int) = on_sigint;
            // SAFETY: the handler only touches an atomic and calls _exit.
            unsafe {
                libc::signal(libc::SIGINT, handler as libc::sighandler_t);
            }
        }
    }
}

#[cfg(not(unix))]
mod interrupt {
    /// Without a SIGINT hook Ctrl-C ends the program, as it does outside the REPL.
    pub fn install(_: std::sync::Arc<std::sync::atomic::AtomicBool>) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_brackets_and_strings_ask_for_more() {
        let c = Completeness::new();
        assert!(c.needs_more("let a = [1, 2,"));
        assert!(c.needs_more("fn f(x) {"));
        assert!(c.needs_more("let s = `two\nline"));
        assert!(!c.needs_more("let a = [1, 2];"));
        assert!(
            !c.needs_more("let a = [1, 2,\n"),
            "an empty line ends the input"
        );
        assert!(
            !c.needs_more("let a = ;"),
            "a syntax error is shown at once"
        );
        assert!(!c.needs_more(":vars"));
    }

    #[test]
    fn long_maps_are_laid_out_over_lines() {
        let engine = Engine::new();
        let v: Dynamic = engine
            .eval("#{ name: \"a\", list: [1, 2, 3], long_field_name_one: 1.5, long_field_name_two: 2.5 }")
            .unwrap();
        assert_eq!(
            show(&engine, &v),
            "#{\n  list: [1, 2, 3],\n  long_field_name_one: 1.5,\n  long_field_name_two: 2.5,\n  name: \"a\",\n}"
        );
        assert_eq!(
            show(&engine, &Dynamic::from("plain \"text\"")),
            "plain \"text\""
        );
    }
}
