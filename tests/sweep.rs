//! Sweeps (issue 8) on the three-body boom: every row is the periodic steady-state amplitude that
//! `run_periodic` gives for its posture and condition, three shards plus `boomdyn merge` give the
//! table of one run byte for byte, and a restarted sweep reads finished parts instead of
//! recomputing them.

use boomdyn::script::new_engine;
use rhai::{Array, Engine, Map};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

#[path = "fixtures/three_body.rs"]
mod three_body;

/// The fixture with the chassis and turntable held (SPC1 on grids 1 and 11, so that the modes
/// have no rigid-body motion), a `[pipe]` from the chassis to the tip and a second posture,
/// "level" (each added only where the fixture does not have it already).
fn write_model(dir: &Path) -> PathBuf {
    let deck = dir.join("three_body.bdf");
    let mut text = three_body::DECK.to_string();
    if !text.contains("\nSPC") {
        text = text.replace("ENDDATA", "SPC1,1,123456,1,11\nENDDATA");
    }
    std::fs::write(&deck, text).unwrap();
    let mut toml = three_body::BOOM_TOML.to_string();
    if !toml.contains("[pipe]") {
        toml += "\n[pipe]\nnodes = [2, 12, 23, 33]\nradius = 0.0625\n";
    }
    toml += "\n[postures.level]\nslew = 0.0\nabsolute = [10.0, 0.0]\n";
    std::fs::write(dir.join("boom.toml"), toml).unwrap();
    deck
}

fn engine() -> Engine {
    new_engine(Arc::new(AtomicBool::new(false)))
}

/// 2 postures × 1 pressure × 2 frequencies at the tip, 6 modes.
const SWEEP: &str = r#"#{ postures: ["raised", "level"], pressures_mpa: [7.0],
    frequencies_hz: [0.267, 0.35], outputs: ["tip"], modes: 6, damping: 0.02, harmonics: 8 }"#;

fn number(m: &Map, key: &str) -> f64 {
    m[key].as_float().unwrap()
}

#[test]
fn every_row_is_the_periodic_amplitude_of_its_posture_and_condition() {
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let script = format!(
        r#"
        let m = load_model({deck:?});
        set_posture(m, "raised");
        let before = posture(m);
        let t = sweep(m, {SWEEP});
        let after = posture(m);
        // The same conditions one by one through the single-condition functions.
        let single = [];
        for name in ["raised", "level"] {{
            set_posture(m, name);
            let modes = run_modal(m, #{{ count: 6 }});
            for f in [0.267, 0.35] {{
                let exc = load_excitation(m, #{{ pressure_mpa: 7.0, frequency_hz: f, harmonics: 8 }});
                let r = run_periodic(m, exc, #{{ modes: modes, damping: 0.02, outputs: ["tip"] }});
                single.push([r.amplitude("tip", "x"), r.amplitude("tip", "y"), r.amplitude("tip", "z")]);
            }}
        }}
        #{{ rows: t.rows(), single: single, before: before.tip, after: after.tip, text: `${{t}}` }}
        "#
    );
    let out: Map = engine().eval(&script).unwrap();
    let rows = out["rows"].clone().cast::<Array>();
    let single = out["single"].clone().cast::<Array>();
    assert_eq!(rows.len(), 4);
    let labels = [
        ("raised", 0.267),
        ("raised", 0.35),
        ("level", 0.267),
        ("level", 0.35),
    ];
    for ((row, want), (posture, f)) in rows.iter().zip(&single).zip(labels) {
        let row = row.clone().cast::<Map>();
        let want = want.clone().cast::<Array>();
        assert_eq!(row["posture"].to_string(), posture);
        assert_eq!(number(&row, "frequency_hz"), f);
        assert_eq!(number(&row, "pressure_mpa"), 7.0);
        assert_eq!(row["output"].to_string(), "tip");
        for (k, dir) in ["x", "y", "z"].iter().enumerate() {
            let (got, want) = (number(&row, dir), want[k].as_float().unwrap());
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1e-30),
                "{posture} {f} Hz {dir}: {got} vs {want}"
            );
        }
        // The pumping loads lie in the boom plane (XZ turned by the slew): the tip moves in it,
        // and without slew ("level") not at all across it.
        assert!(number(&row, "z") > 1e-6, "{row:?}");
        if posture == "level" {
            assert!(number(&row, "y") < 1e-12 * number(&row, "z"), "{row:?}");
        } else {
            assert!(number(&row, "y") > 1e-6, "{row:?}");
        }
    }
    // The sweep left the model in the posture it found it in.
    let (before, after) = (
        out["before"].clone().cast::<Array>(),
        out["after"].clone().cast::<Array>(),
    );
    for (b, a) in before.iter().zip(&after) {
        assert_eq!(b.as_float().unwrap(), a.as_float().unwrap());
    }
    let text = out["text"].to_string();
    assert!(
        text.contains("4 conditions computed, 0 read from parts"),
        "{text}"
    );
    assert!(text.contains("| raised "), "{text}");
}

fn boomdyn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_boomdyn"))
}

fn run(script: &Path, out: &Path, shard: Option<&str>) -> std::process::Output {
    let mut cmd = boomdyn();
    cmd.arg("run")
        .arg(script)
        .arg("--set")
        .arg(format!("out={}", out.display()));
    if let Some(s) = shard {
        cmd.args(["--shard", s]);
    }
    cmd.output().unwrap()
}

fn parts(out: &Path) -> Vec<String> {
    let root = out.join("parts/sweep");
    let mut names = Vec::new();
    for hash in std::fs::read_dir(&root).unwrap().flatten() {
        if hash.path().is_dir() {
            for f in std::fs::read_dir(hash.path()).unwrap().flatten() {
                names.push(f.file_name().to_string_lossy().into_owned());
            }
        }
    }
    names.sort();
    names
}

#[test]
fn three_shards_and_a_merge_give_the_table_of_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let script = dir.path().join("sweep.rhai");
    let options = SWEEP.replace("harmonics: 8 }", "harmonics: 8, out_dir: out }");
    std::fs::write(
        &script,
        format!("let m = load_model({deck:?});\nlet t = sweep(m, {options});\nprint(t);\n"),
    )
    .unwrap();
    let whole = dir.path().join("whole");
    let out = run(&script, &whole, None);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let sharded = dir.path().join("sharded");
    // 4 conditions in 3 blocks: [0], [1], [2, 3].
    let expected_parts = [
        vec!["c00000.csv"],
        vec!["c00001.csv"],
        vec!["c00002.csv", "c00003.csv"],
    ];
    let mut seen: Vec<String> = Vec::new();
    for (k, new) in expected_parts.iter().enumerate() {
        let shard = format!("{}/3", k + 1);
        let out = run(&script, &sharded, Some(&shard));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        seen.extend(new.iter().map(|s| s.to_string()));
        seen.sort();
        assert_eq!(parts(&sharded), seen, "after shard {shard}");
        assert!(
            !sharded.join("sweep.csv").exists(),
            "a shard writes only parts"
        );
        if k == 0 {
            // Merging before every shard has finished names what is missing.
            let merge = boomdyn().arg("merge").arg(&sharded).output().unwrap();
            let err = String::from_utf8_lossy(&merge.stderr);
            assert!(!merge.status.success());
            assert!(
                err.contains("3 of 4 conditions missing") && err.contains("\"raised\""),
                "{err}"
            );
        }
    }
    let merge = boomdyn().arg("merge").arg(&sharded).output().unwrap();
    assert!(
        merge.status.success(),
        "{}",
        String::from_utf8_lossy(&merge.stderr)
    );
    for file in ["sweep.csv", "sweep.md"] {
        let a = std::fs::read_to_string(whole.join(file)).unwrap();
        let b = std::fs::read_to_string(sharded.join(file)).unwrap();
        assert_eq!(a, b, "{file}");
    }
    let csv = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.starts_with(
        "posture,pressure_mpa,frequency_hz,output,amplitude_x,amplitude_y,amplitude_z\n"
    ));
}

#[test]
fn a_restarted_sweep_reads_finished_parts_instead_of_recomputing_them() {
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let out_dir = dir.path().join("out");
    let run_sweep = |options: &str| -> String {
        let script = format!(
            "let m = load_model({deck:?});\nlet t = sweep(m, {});\n`${{t}}`",
            options.replace(
                "harmonics: 8 }",
                &format!("harmonics: 8, out_dir: {out_dir:?} }}")
            )
        );
        engine().eval::<String>(&script).unwrap()
    };
    let first = run_sweep(SWEEP);
    assert!(first.contains("4 conditions computed, 0 read"), "{first}");
    let hashes: Vec<PathBuf> = std::fs::read_dir(out_dir.join("parts/sweep"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    assert_eq!(hashes.len(), 1, "{hashes:?}");
    let hash = &hashes[0];
    // A run killed before condition 2 finished.
    let lost = hash.join("c00002.csv");
    let lost_text = std::fs::read_to_string(&lost).unwrap();
    std::fs::remove_file(&lost).unwrap();
    let kept = hash.join("c00001.csv");
    let kept_time = std::fs::metadata(&kept).unwrap().modified().unwrap();
    let table = std::fs::read_to_string(out_dir.join("sweep.csv")).unwrap();

    let second = run_sweep(SWEEP);
    assert!(
        second.contains("1 conditions computed, 3 read from parts"),
        "{second}"
    );
    assert_eq!(
        std::fs::metadata(&kept).unwrap().modified().unwrap(),
        kept_time
    );
    assert_eq!(std::fs::read_to_string(&lost).unwrap(), lost_text);
    assert_eq!(
        std::fs::read_to_string(out_dir.join("sweep.csv")).unwrap(),
        table
    );

    // Other parameters are another sweep: nothing is reused.
    let third = run_sweep(&SWEEP.replace("damping: 0.02", "damping: 0.03"));
    assert!(third.contains("4 conditions computed, 0 read"), "{third}");
}

#[test]
fn sweep_arguments_are_checked_with_the_function_and_argument_named() {
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let engine = engine();
    let err = |options: &str| -> String {
        let script = format!("let m = load_model({deck:?});\nsweep(m, {options})");
        engine
            .eval::<rhai::Dynamic>(&script)
            .unwrap_err()
            .to_string()
    };
    let e = err(&SWEEP.replace("frequencies_hz: [0.267, 0.35]", "frequencies_hz: 0.267"));
    assert!(
        e.contains("sweep: argument `frequencies_hz` must be an array"),
        "{e}"
    );
    let e = err(&SWEEP.replace("\"level\"", "\"sideways\""));
    assert!(e.contains("sweep") && e.contains("sideways"), "{e}");
    let e = err(&SWEEP.replace("modes: 6", "mode: 6"));
    assert!(e.contains("sweep: argument `mode`"), "{e}");
    let e = err(&SWEEP.replace("[7.0]", "[]"));
    assert!(e.contains("pressures_mpa must not be empty"), "{e}");

    // A sharded run must have somewhere to put its part.
    let mut sharded = new_engine(Arc::new(AtomicBool::new(false)));
    boomdyn::script::sweep::set_shard(&mut sharded, "1/2".parse().unwrap());
    let script = format!("let m = load_model({deck:?});\nsweep(m, {SWEEP})");
    let e = sharded
        .eval::<rhai::Dynamic>(&script)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--shard 1/2") && e.contains("out_dir"), "{e}");
}

/// The library entry stops before solving anything when its cancel flag is set (the REPL's
/// Ctrl-C), and runs when it is clear.
#[test]
fn a_cancelled_sweep_stops_with_interrupted() {
    use boomdyn::io::boom_toml::BoomToml;
    use boomdyn::kinematics::Kinematics;
    use boomdyn::solve::sweep::{run, Plan, SweepError, SweepOutput, SweepPosture, SweepSpec};
    use boomdyn::solve::transient::Damping;
    let dir = tempfile::tempdir().unwrap();
    let deck = write_model(dir.path());
    let mut model = boomdyn::io::bdf::read(&deck).unwrap().model;
    let file = dir.path().join("boom.toml");
    let spec = BoomToml::parse(&file, &std::fs::read_to_string(&file).unwrap()).unwrap();
    let kin = Kinematics::new(&file, spec, &mut model).unwrap();
    let posture = kin.named("raised").unwrap();
    let spec = SweepSpec {
        name: "sweep".into(),
        postures: vec![SweepPosture {
            label: "raised".into(),
            posture,
        }],
        pressures_mpa: vec![7.0],
        frequencies_hz: vec![0.267],
        outputs: vec![SweepOutput {
            node: 33,
            name: "tip".into(),
        }],
        modes: 6,
        damping: Damping::Ratio(0.02),
        harmonics: None,
    };
    let cancel = AtomicBool::new(true);
    let plan = Plan {
        cancel: Some(&cancel),
        ..Default::default()
    };
    let err = run(&model, &kin, &spec, &plan, &|_| {}).unwrap_err();
    assert!(matches!(err, SweepError::Interrupted), "{err}");
    cancel.store(false, std::sync::atomic::Ordering::Relaxed);
    let table = run(&model, &kin, &spec, &plan, &|_| {}).unwrap();
    assert_eq!((table.rows.len(), table.computed, table.reused), (1, 1, 0));
}
