//! The REPL (issue 8): completion and hints straight from the completer, piped sessions, and on a
//! pseudo-terminal (util-linux `script`) history across two sessions, Ctrl-C during a running
//! evaluation and Tab completion. Also the functions a REPL user finds a model's parts with: `points`, `m.point`,
//! `joints`, `postures`, `groups`, `exc.summary()`.

use boomdyn::repl::Completions;
use boomdyn::script::new_engine;
use rhai::{Array, Engine, Map, Scope};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

#[path = "fixtures/three_body.rs"]
mod three_body;

/// The fixture with its boom 2 as a HyperMesh component and a `[pipe]` (unless it has one).
fn write_model(dir: &Path) -> PathBuf {
    let deck = dir.join("three_body.bdf");
    let text = three_body::DECK
        .replace("CBAR,31,", "$HMNAME COMP 3 \"boom2\"\nCBAR,31,")
        .replace("CBUSH,901,", "$HMNAME COMP 0 \"\"\nCBUSH,901,");
    std::fs::write(&deck, text).unwrap();
    let mut toml = three_body::BOOM_TOML.to_string();
    if !toml.contains("[pipe]") {
        toml += "\n[pipe]\nnodes = [2, 12, 23, 33]\nradius = 0.0625\n";
    }
    std::fs::write(dir.join("boom.toml"), toml).unwrap();
    deck
}

fn engine() -> Engine {
    new_engine(Arc::new(AtomicBool::new(false)))
}

#[test]
fn completion_gives_functions_variables_postures_points_and_paths() {
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let engine = engine();
    let c = Completions::new(&engine);
    assert_eq!(
        c.complete("run_tr", 6),
        (0, vec!["run_transient".to_string()])
    );
    let (start, found) = c.complete("let r = run_p", 13);
    assert_eq!((start, found), (8, vec!["run_periodic".to_string()]));
    // Methods after a dot.
    let (start, found) = c.complete("modes.freq", 10);
    assert_eq!((start, found), (6, vec!["frequencies".to_string()]));

    let mut scope = Scope::new();
    engine
        .run_with_scope(&mut scope, &format!("let model = load_model({deck:?});"))
        .unwrap();
    c.update(&scope);
    assert_eq!(c.complete("mod", 3).1, ["model"]);
    assert_eq!(
        c.complete("load_", 5).1,
        ["load_excitation", "load_model", "load_points"]
    );
    let line = "set_posture(model, \"ra";
    assert_eq!(
        c.complete(line, line.len()),
        (20, vec!["raised".to_string()])
    );
    let line = "model.point(\"";
    assert_eq!(c.complete(line, line.len()), (13, vec!["tip".to_string()]));
    let line = "run_periodic(model, exc, #{ modes: modes, outputs: [\"t";
    assert_eq!(c.complete(line, line.len()).1, ["tip"]);
    let line = "solve_linkage(model, \"boom";
    assert_eq!(c.complete(line, line.len()).1, ["boom1", "boom2"]);
    // Any other string is a path.
    let line = format!("load_model(\"{}/thr", dir.path().display());
    let (start, found) = c.complete(&line, line.len());
    assert_eq!(found, ["three_body.bdf"]);
    assert_eq!(&line[start..], "thr");
    let line = format!("load_model(\"{}/", dir.path().display());
    assert_eq!(
        c.complete(&line, line.len()).1,
        ["boom.toml", "three_body.bdf"]
    );

    // REPL commands and the file of :load.
    assert_eq!(c.complete(":q", 2), (0, vec![":quit".to_string()]));
    let line = format!(":load {}/boo", dir.path().display());
    let (start, found) = c.complete(&line, line.len());
    assert_eq!(
        (&line[start..], found),
        ("boo", vec!["boom.toml".to_string()])
    );

    // The hint is the signature of the call being typed.
    let hint = c.hint("run_modal(model, ", 17).unwrap();
    assert!(
        hint.contains("run_modal(m: Model, opts: map) -> Modes"),
        "{hint}"
    );
    assert!(c.hint("1 + 2", 5).is_none());
}

fn boomdyn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_boomdyn"))
}

#[test]
fn piped_session_keeps_earlier_variables_after_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let input = format!(
        "let m = load_model({deck:?});\nlet p = points(m);\nm.point(\"nose\")\np.tip + m.point(\"tip\").node\n"
    );
    let mut child = boomdyn()
        .arg("repl")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(stdout.trim(), "66", "stderr: {stderr}");
    assert!(
        stderr.contains("repl#3:1:")
            && stderr.contains(
                "point: argument `name` must be one of the boom.toml's points (tip), got \"nose\""
            ),
        "{stderr}"
    );
    assert!(
        !out.status.success(),
        "a failed input makes a piped session fail"
    );
}

/// Runs `boomdyn repl` on a pseudo-terminal (util-linux `script`), typing `keys` with a pause
/// after each, and returns what the terminal showed. `None` when `script` is not installed.
fn terminal_session(history: &Path, keys: &[(&str, u64)]) -> Option<String> {
    let command = format!("{} repl", env!("CARGO_BIN_EXE_boomdyn"));
    let mut child = Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .env("BOOMDYN_HISTORY", history)
        .env("TERM", "xterm")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .ok()?;
    let mut stdin = child.stdin.take().unwrap();
    for (text, pause_ms) in keys {
        stdin.write_all(text.as_bytes()).unwrap();
        stdin.flush().unwrap();
        std::thread::sleep(Duration::from_millis(*pause_ms));
    }
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the REPL did not end"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    Some(String::from_utf8_lossy(&out.stdout).into_owned())
}

#[test]
fn history_survives_a_restart_on_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let history = dir.path().join("history");
    let Some(first) = terminal_session(&history, &[("6 * 7 + 1\r", 500), ("\x04", 300)]) else {
        eprintln!("skipped: util-linux `script` is not installed");
        return;
    };
    assert!(first.contains("43"), "{first}");
    let saved = std::fs::read_to_string(&history).unwrap();
    assert!(saved.contains("6 * 7 + 1"), "{saved}");
    // Up arrow, Enter: the previous session's input runs again.
    let second =
        terminal_session(&history, &[("\x1b[A", 300), ("\r", 500), ("\x04", 300)]).unwrap();
    assert!(second.contains("43"), "{second}");
}

#[test]
fn ctrl_c_stops_a_running_evaluation_and_keeps_the_session() {
    let dir = tempfile::tempdir().unwrap();
    let history = dir.path().join("history");
    let keys = [
        ("let x = 5;\r", 300),
        ("let s = 0; loop { s += 1; }\r", 700),
        ("\x03", 700),
        ("x + 1\r", 500),
        // Tab completes on the terminal too; Ctrl-C at the prompt drops the line.
        ("run_tr", 200),
        ("\t", 300),
        ("\x03", 300),
        ("\x04", 300),
    ];
    let Some(out) = terminal_session(&history, &keys) else {
        eprintln!("skipped: util-linux `script` is not installed");
        return;
    };
    let stop = out
        .find("interrupted (Ctrl-C)")
        .unwrap_or_else(|| panic!("{out}"));
    assert!(
        !out.contains("operations (the limit)"),
        "the loop ran into the limit: {out}"
    );
    // After the interruption the session still knows x.
    assert!(
        out[stop..].contains("\n6\r") || out[stop..].contains("\r\n6"),
        "{out}"
    );
    assert!(out[stop..].contains("boomdyn> run_transient"), "{out}");
}

#[test]
fn points_joints_postures_and_groups_describe_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let script = format!(
        r#"
        let m = load_model({deck:?});
        set_posture(m, "raised");
        #{{ points: points(m), tip: m.point("tip"), joints: joints(m), postures: postures(m),
            groups: groups(m), strokes: posture(m).strokes, at: posture(m).tip }}
        "#
    );
    let out: Map = engine().eval(&script).unwrap();
    let points = out["points"].clone().cast::<Map>();
    assert_eq!(points["tip"].as_int().unwrap(), 33);
    let tip = out["tip"].clone().cast::<Map>();
    assert_eq!(tip["node"].as_int().unwrap(), 33);
    let (got, want) = (
        tip["position"].clone().cast::<Array>(),
        out["at"].clone().cast::<Array>(),
    );
    // Tip of the raised posture from the angles alone: booms of 3 m at 45° and 20°, slew 30°.
    let (a1, a2, psi) = (45f64.to_radians(), 20f64.to_radians(), 30f64.to_radians());
    let r = 3.0 * a1.cos() + 3.0 * a2.cos();
    let expected = [
        r * psi.cos(),
        r * psi.sin(),
        1.0 + 3.0 * a1.sin() + 3.0 * a2.sin(),
    ];
    for k in 0..3 {
        let g = got[k].as_float().unwrap();
        assert_eq!(g, want[k].as_float().unwrap());
        assert!((g - expected[k]).abs() < 1e-9, "{g} vs {}", expected[k]);
    }
    let joints = out["joints"].clone().cast::<Array>();
    let strokes = out["strokes"].clone().cast::<Array>();
    assert_eq!(joints.len(), 2);
    for (j, (name, rel, abs, hinge)) in joints.iter().zip([
        ("boom1", 45.0, 45.0, [12, 21]),
        ("boom2", -25.0, 20.0, [23, 31]),
    ]) {
        let j = j.clone().cast::<Map>();
        assert_eq!(j["name"].to_string(), name);
        assert!((j["relative"].as_float().unwrap() - rel).abs() < 1e-9);
        assert!((j["absolute"].as_float().unwrap() - abs).abs() < 1e-9);
        let h = j["hinge"].clone().cast::<Array>();
        assert_eq!([h[0].as_int().unwrap(), h[1].as_int().unwrap()], hinge);
    }
    let j2 = joints[1].clone().cast::<Map>();
    assert_eq!(
        j2["stroke"].as_float().unwrap(),
        strokes[1].as_float().unwrap()
    );
    assert_eq!(j2["cylinder"].as_int().unwrap(), 902);
    assert_eq!(
        (
            j2["min_deg"].as_float().unwrap(),
            j2["max_deg"].as_float().unwrap()
        ),
        (-30.0, 50.0)
    );
    let postures = out["postures"].clone().cast::<Array>();
    let names: Vec<String> = postures.iter().map(|p| p.to_string()).collect();
    assert!(names.contains(&"raised".to_string()), "{names:?}");
    assert_eq!(
        names.len(),
        three_body::BOOM_TOML.matches("[postures.").count()
    );
    let groups = out["groups"].clone().cast::<Map>();
    let boom2 = groups["boom2"].clone().cast::<Map>();
    assert_eq!(boom2["id"].as_int().unwrap(), 3);
    assert_eq!(boom2["elements"].as_int().unwrap(), 2, "CBAR 31 and 32");
}

#[test]
fn excitation_summary_lists_the_peak_force_of_every_load_point() {
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let script = format!(
        r#"
        let m = load_model({deck:?});
        let exc = load_excitation(m, #{{ pressure_mpa: 7.0, frequency_hz: 0.25 }});
        let s = exc.stage_forces();
        [exc.summary(), s.pumping, s.reversing]
        "#
    );
    let out: Array = engine().eval(&script).unwrap();
    let text = out[0].to_string();
    assert!(text.contains("7 MPa, 0.25 Hz"), "{text}");
    assert!(text.contains("period 4.0000 s"), "{text}");
    let stage = |k: usize| -> Vec<f64> {
        out[k]
            .clone()
            .cast::<Array>()
            .iter()
            .map(|f| {
                let f = f.clone().cast::<Array>();
                f.iter()
                    .map(|x| x.as_float().unwrap().powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect()
    };
    let (pumping, reversing) = (stage(1), stage(2));
    // The exact waveform moves between the two stages' forces (weights 0 … 1), so the peak |F|
    // is the larger stage's.
    for (i, node) in ["2", "12", "23", "33"].iter().enumerate() {
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(node))
            .unwrap_or_else(|| panic!("no line for {node}: {text}"));
        let peak: f64 = line.split_whitespace().last().unwrap().parse().unwrap();
        let want = pumping[i].max(reversing[i]);
        assert!(
            (peak - want).abs() <= 1e-4 * want,
            "{node}: {peak} vs {want}"
        );
    }
}

#[test]
fn ctrl_c_stops_a_running_modal_solve_and_keeps_the_session() {
    let dir = tempfile::tempdir().unwrap();
    let history = dir.path().join("history");
    let deck = concat!(env!("CARGO_MANIFEST_DIR"), "/models/cpt56/cpt56.bdf");
    let load = format!("let m = load_model({deck:?}); let x = 5;\r");
    // 400 modes of the truck take about 25 s: Ctrl-C lands in the Lanczos.
    let keys = [
        (load.as_str(), 1500),
        ("let modes = run_modal(m, #{ count: 400 });\r", 5000),
        ("\x03", 1500),
        ("x + 1\r", 500),
        ("\x04", 300),
    ];
    let start = Instant::now();
    let Some(out) = terminal_session(&history, &keys) else {
        eprintln!("skipped: util-linux `script` is not installed");
        return;
    };
    let stop = out
        .find("interrupted after")
        .unwrap_or_else(|| panic!("the solve was not interrupted: {out}"));
    assert!(
        out[stop..].contains("\n6\r") || out[stop..].contains("\r\n6"),
        "{out}"
    );
    // Well before the solve would have ended on its own.
    assert!(
        start.elapsed() < Duration::from_secs(25),
        "{:?}",
        start.elapsed()
    );
}
