//! The script engine through its library API: documentation of every registered function, help,
//! limits, cancellation, error rendering, to_json, and that inputs are never overwritten.

use boomdyn::script::{new_engine, render, Sources};
use rhai::{Dynamic, Engine, EvalAltResult};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

mod shared_data;

/// The one-degree-of-freedom CROD + CONM2 deck of the validation corpus.
fn sdof_deck() -> String {
    shared_data::validation_dir()
        .join("sdof_crod_conm2/sdof_crod.bdf")
        .display()
        .to_string()
}

fn engine() -> Engine {
    new_engine(Arc::new(AtomicBool::new(false)))
}

/// (name, doc comment) of every function boomdyn registers (Rhai's standard library excluded).
fn registered_functions(engine: &Engine) -> Vec<(String, String)> {
    engine.collect_fn_metadata(
        None,
        |info| {
            Some((
                info.metadata.name.to_string(),
                info.metadata.comments.join("\n"),
            ))
        },
        false,
    )
}

fn eval_string(engine: &Engine, script: &str) -> String {
    engine
        .eval::<String>(script)
        .unwrap_or_else(|e| panic!("{script}: {e}"))
}

#[test]
fn every_registered_function_has_a_doc_comment_with_an_example() {
    let functions = registered_functions(&engine());
    assert!(functions.len() >= 8, "{functions:?}");
    let undocumented: Vec<&str> = functions
        .iter()
        .filter(|(_, doc)| {
            let text = doc.replace("///", "");
            text.trim().is_empty() || !text.contains("```rhai")
        })
        .map(|(name, _)| name.as_str())
        .collect();
    assert!(
        undocumented.is_empty(),
        "registered without a doc comment and a ```rhai example: {undocumented:?}"
    );
}

#[test]
fn help_lists_every_registered_function() {
    let engine = engine();
    let listing = eval_string(&engine, "help()");
    for (name, _) in registered_functions(&engine) {
        let shown = name
            .strip_prefix("get$")
            .or_else(|| name.strip_prefix("set$"))
            .map_or(format!("{name}("), |p| format!(".{p}"));
        assert!(
            listing.contains(&shown),
            "help() does not list {name}:\n{listing}"
        );
    }
    for topic in ["model:", "json:", "help:"] {
        assert!(listing.contains(topic), "{listing}");
    }
}

/// docs/script-reference.md is the engine's `help_markdown()`; regenerate it with
/// `BOOMDYN_BLESS=1 cargo test --test script_engine script_reference`.
#[test]
fn script_reference_in_docs_is_current() {
    let engine = engine();
    let text = eval_string(&engine, "help_markdown()");
    for (name, _) in registered_functions(&engine) {
        let name = name
            .strip_prefix("get$")
            .or_else(|| name.strip_prefix("set$"))
            .unwrap_or(&name)
            .to_string();
        assert!(text.contains(&format!("### `{name}`")), "{name} missing");
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/script-reference.md");
    if std::env::var_os("BOOMDYN_BLESS").is_some() {
        std::fs::write(path, &text).unwrap();
    }
    let doc = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        doc == text,
        "docs/script-reference.md is out of date: BOOMDYN_BLESS=1 cargo test --test script_engine script_reference"
    );
}

#[test]
fn help_of_load_model_shows_signature_doc_and_example() {
    let text = eval_string(&engine(), r#"help("load_model")"#);
    assert!(
        text.starts_with("load_model(path: string) -> Model"),
        "{text}"
    );
    assert!(text.contains("relative to the current directory"), "{text}");
    assert!(text.contains("```rhai\nlet m = load_model("), "{text}");
}

#[test]
fn help_of_an_unknown_name_suggests_similar_ones() {
    let err = engine().eval::<String>(r#"help("model")"#).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("no function named \"model\""), "{text}");
    assert!(text.contains("load_model"), "{text}");
}

#[test]
fn to_json_of_a_map() {
    let text = eval_string(
        &engine(),
        r#"to_json(#{ mode: 1, frequency_hz: 2.5, tags: ["boom", "tip"], none: () })"#,
    );
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        value,
        serde_json::json!({"mode": 1, "frequency_hz": 2.5, "tags": ["boom", "tip"], "none": null})
    );
}

#[test]
fn to_json_refuses_nan_and_says_where() {
    let err = engine()
        .eval::<String>("to_json(#{ f: [1.0, 0.0 / 0.0] })")
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("to_json: the value at .f[1] is NaN"),
        "{err}"
    );
}

#[test]
fn an_endless_loop_stops_at_the_operation_limit() {
    let engine = engine();
    let script = "let i = 0;\nloop { i += 1; }";
    let err = engine.run(script).unwrap_err();
    assert!(
        matches!(*err, EvalAltResult::ErrorTooManyOperations(_)),
        "{err}"
    );
    let mut sources = Sources::default();
    let main = sources.add("loop.rhai", script);
    let text = render(&err, &sources, main);
    assert!(
        text.starts_with("loop.rhai:2:8: stopped after 50000000 operations (the limit)"),
        "{text}"
    );
}

#[test]
fn the_cancel_flag_interrupts_a_running_script() {
    let cancel = Arc::new(AtomicBool::new(true));
    let engine = new_engine(cancel.clone());
    let err = engine.run("loop {}").unwrap_err();
    assert!(matches!(*err, EvalAltResult::ErrorTerminated(..)), "{err}");
    cancel.store(false, Ordering::Relaxed);
    assert_eq!(engine.eval::<i64>("1 + 1").unwrap(), 2);
}

#[test]
fn an_error_inside_a_script_function_shows_the_call_chain() {
    let script = "fn inner(x) {\n    x.no_such_method()\n}\nfn outer(x) { inner(x) }\nouter(1);\n";
    let err = engine().run(script).unwrap_err();
    let mut sources = Sources::default();
    let main = sources.add("chain.rhai", script);
    let text = render(&err, &sources, main);
    let expected = "\
chain.rhai:2:7: Function not found: no_such_method (i64)
    2 |     x.no_such_method()
      |       ^
  in `inner`, called at chain.rhai:4:15
  in `outer`, called at chain.rhai:5:1
";
    assert_eq!(text, expected);
}

#[test]
fn a_bad_argument_names_the_function_and_what_it_expects() {
    let sdof = sdof_deck();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.bdf");
    let script = format!(
        "let m = load_model({sdof:?});\nsave_model(m, {:?}, \"tiny\");",
        out.display().to_string()
    );
    let err = engine().run(&script).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains(r#"save_model: argument `format` must be "free" or "large", got "tiny""#),
        "{text}"
    );
    assert_eq!(err.position().line(), Some(2));
}

fn copy_of_the_sdof_deck(dir: &Path) -> PathBuf {
    let sdof = sdof_deck();
    let deck = dir.join("sdof_crod.bdf");
    std::fs::copy(&sdof, &deck).unwrap();
    deck
}

#[test]
fn save_model_refuses_to_overwrite_the_input_deck() {
    let dir = tempfile::tempdir().unwrap();
    let deck = copy_of_the_sdof_deck(dir.path());
    let before = std::fs::read(&deck).unwrap();
    // Another spelling of the same file must not get around the check.
    let other_spelling = dir.path().join(".").join("sdof_crod.bdf");
    let script = format!(
        "let m = load_model({:?});\nsave_model(m, {:?});",
        deck.display().to_string(),
        other_spelling.display().to_string()
    );
    let err = engine().run(&script).unwrap_err();
    assert!(
        err.to_string()
            .contains("refusing to overwrite the input deck"),
        "{err}"
    );
    assert_eq!(std::fs::read(&deck).unwrap(), before);
}

#[test]
fn save_model_refuses_to_overwrite_an_included_file() {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.bdf");
    let inc = dir.path().join("grids.inc");
    std::fs::write(&main, "BEGIN BULK\nINCLUDE 'grids.inc'\nENDDATA\n").unwrap();
    std::fs::write(&inc, "GRID,1,,0.,0.,0.\n").unwrap();
    let script = format!(
        "let m = load_model({:?});\nsave_model(m, {:?});",
        main.display().to_string(),
        inc.display().to_string()
    );
    let err = engine().run(&script).unwrap_err();
    assert!(
        err.to_string()
            .contains("refusing to overwrite the input deck"),
        "{err}"
    );
    assert!(err.to_string().contains("grids.inc"), "{err}");
    assert_eq!(std::fs::read_to_string(&inc).unwrap(), "GRID,1,,0.,0.,0.\n");
}

#[test]
fn save_model_writes_a_deck_that_reads_back_equal() {
    let dir = tempfile::tempdir().unwrap();
    let deck = copy_of_the_sdof_deck(dir.path());
    for format in ["free", "large"] {
        let out = dir.path().join("out").join(format!("{format}.bdf"));
        let script = format!(
            "let m = load_model({:?});\nsave_model(m, {:?}, {format:?});",
            deck.display().to_string(),
            out.display().to_string()
        );
        engine().run(&script).unwrap();
        let original = boomdyn::io::bdf::read(&deck).unwrap().model;
        let written = boomdyn::io::bdf::read(&out).unwrap().model;
        assert_eq!(written, original, "{format}");
    }
}

#[test]
fn a_model_prints_as_one_line_and_summarises_its_cards() {
    let sdof = sdof_deck();
    let engine = engine();
    let script = format!("let m = load_model({sdof:?}); `${{m}}`");
    assert_eq!(
        eval_string(&engine, &script),
        "Model(sdof_crod.bdf: 2 nodes, 1 elements, 1 masses, 0 rigid elements)"
    );
    let summary: Dynamic = engine
        .eval(&format!("load_model({sdof:?}).summary()"))
        .unwrap();
    let summary = summary.to_string();
    assert!(
        summary
            .lines()
            .any(|l| l.split_whitespace().eq(["GRID", "2"])),
        "{summary}"
    );
}
