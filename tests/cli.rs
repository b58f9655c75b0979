//! The command line: `boomdyn run` and the REPL on piped input.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

mod shared_data;

/// The one-degree-of-freedom CROD + CONM2 deck of the validation corpus.
fn sdof_deck() -> String {
    shared_data::validation_dir()
        .join("sdof_crod_conm2/sdof_crod.bdf")
        .display()
        .to_string()
}

fn boomdyn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_boomdyn"))
}

/// Pipes `input` into `boomdyn repl`.
fn repl(input: &str) -> Output {
    let mut child = boomdyn()
        .arg("repl")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start boomdyn repl");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn run_script(dir: &Path, script: &str, args: &[&str]) -> Output {
    let path = dir.join("script.rhai");
    std::fs::write(&path, script).unwrap();
    boomdyn()
        .current_dir(dir)
        .args(["run", "script.rhai"])
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn piped_repl_prints_the_value_of_an_expression() {
    let out = repl("1 + 2\n");
    assert_eq!(text(&out.stdout), "3\n");
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn piped_repl_summary_contains_the_grid_count() {
    let sdof = sdof_deck();
    let out = repl(&format!("load_model({sdof:?}).summary()\n"));
    let stdout = text(&out.stdout);
    assert!(
        stdout
            .lines()
            .any(|l| l.split_whitespace().eq(["GRID", "2"])),
        "{stdout}\n{}",
        text(&out.stderr)
    );
    assert!(stdout.contains("CROD"), "{stdout}");
}

#[test]
fn piped_repl_reads_multi_line_input_while_brackets_are_open() {
    let out = repl("let a = [1,\n  2,\n  3];\nfn twice(x) {\n  x * 2\n}\ntwice(a.len())\n");
    assert_eq!(text(&out.stdout), "6\n", "{}", text(&out.stderr));
}

#[test]
fn piped_repl_keeps_earlier_variables_after_an_error() {
    let out = repl("let a = 21;\nno_such_function(a)\na * 2\n");
    assert_eq!(text(&out.stdout), "42\n");
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("repl#2:1:1: Function not found: no_such_function"),
        "{stderr}"
    );
    assert!(
        !out.status.success(),
        "a failed input makes piped input fail"
    );
}

#[test]
fn piped_repl_prints_strings_plainly_and_maps_readably() {
    let out = repl("\"a \\\"quoted\\\" word\"\n#{ b: [1, 2], a: \"x\" }\n");
    assert_eq!(
        text(&out.stdout),
        "a \"quoted\" word\n#{a: \"x\", b: [1, 2]}\n"
    );
}

#[test]
fn piped_repl_commands_load_vars_and_quit() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("lib.rhai");
    std::fs::write(&script, "let loaded = 21;\nfn twice(x) { x * 2 }\n").unwrap();
    let out = repl(&format!(
        ":load {}\ntwice(loaded)\n:vars\n:quit\n1 + 1\n",
        script.display()
    ));
    let stdout = text(&out.stdout);
    assert_eq!(stdout, "42\nloaded: i64 = 21\n", "{}", text(&out.stderr));
}

#[test]
fn piped_repl_help_lists_functions() {
    let out = repl("help()\nhelp(\"load_model\")\n");
    let stdout = text(&out.stdout);
    for needle in [
        "load_model(path)",
        "save_model(m, path)",
        "m.summary()",
        "to_json(value)",
        "help(), help(name)",
        "load_model(path: string) -> Model",
    ] {
        assert!(stdout.contains(needle), "{needle} missing in\n{stdout}");
    }
}

#[test]
fn run_defines_set_values_as_integer_float_and_string_constants() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_script(
        dir.path(),
        "print(`${type_of(n)} ${n + 1}`);\nprint(`${type_of(p)} ${p * 2.0}`);\nprint(`${type_of(name)} ${name}`);\n",
        &["--set", "n=3", "--set", "p=1.25", "--set", "name=abc"],
    );
    assert_eq!(
        text(&out.stdout),
        "i64 4\nf64 2.5\nstring abc\n",
        "{}",
        text(&out.stderr)
    );
    assert!(out.status.success());
}

#[test]
fn run_reports_file_line_and_column_of_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_script(
        dir.path(),
        "let m = 1;\n// a comment\nlet x = m.frequencies();\n",
        &[],
    );
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.starts_with("script.rhai:3:11: Function not found: frequencies (i64)\n"),
        "{stderr}"
    );
    assert!(
        stderr.contains("    3 | let x = m.frequencies();\n      |           ^"),
        "{stderr}"
    );
}

#[test]
fn run_stops_an_endless_loop_with_the_operation_limit() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_script(dir.path(), "let i = 0;\nwhile true { i += 1; }\n", &[]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("script.rhai:2:14: stopped after 50000000 operations (the limit)"),
        "{stderr}"
    );
}

#[test]
fn run_refuses_to_overwrite_the_input_deck() {
    let sdof = sdof_deck();
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(&sdof, dir.path().join("deck.bdf")).unwrap();
    let before = std::fs::read(dir.path().join("deck.bdf")).unwrap();
    let out = run_script(
        dir.path(),
        "let m = load_model(\"deck.bdf\");\nsave_model(m, \"deck.bdf\");\n",
        &[],
    );
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.starts_with("script.rhai:2:1: save_model: refusing to overwrite"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(dir.path().join("deck.bdf")).unwrap(), before);
}

#[test]
fn run_rejects_a_set_without_a_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_script(dir.path(), "1", &["--set", "n"]);
    assert_eq!(out.status.code(), Some(2), "a usage error");
    assert!(text(&out.stderr).contains("expected name=value"));
}
