//! Every script in scripts/ runs on the bundled models (issue 8), each in a fresh directory so
//! that its out/ is its own; the sweep's table is compared with the checked-in baseline
//! tests/baselines/sweep_conditions.csv.
//!
//! Baseline tolerance: 1e-6 relative to the largest amplitude of the same direction in the
//! table (plus 1e-12 m). The solver's own round-off between machines and thread counts is below
//! 1e-9; a change that moves any amplitude by more than a millionth of its direction's scale is
//! a change of results and needs a new baseline (`BOOMDYN_BLESS=1 cargo test --test scripts`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `scripts/<name>.rhai` from a temporary directory that sees the repository's models.
fn run(name: &str) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(repo().join("models"), dir.path().join("models")).unwrap();
    let script = repo().join("scripts").join(format!("{name}.rhai"));
    let out = Command::new(env!("CARGO_BIN_EXE_boomdyn"))
        .arg("run")
        .arg(&script)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{name}: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    (dir, stdout)
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join("out").join(file))
        .unwrap_or_else(|e| panic!("out/{file}: {e}"))
}

#[test]
fn standard_postures_writes_modes_spectra_plots_and_the_summary() {
    let (dir, _) = run("standard_postures");
    let csv = read(dir.path(), "standard_postures.csv");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    for (row, posture) in rows
        .iter()
        .zip(["horizontal", "small_arched", "big_arched"])
    {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[0], posture);
        // The largest Z peak of a periodic response lies on a pumping harmonic.
        let peak: f64 = cells[8].parse().unwrap();
        let k: f64 = cells[9].parse().unwrap();
        assert!((peak - k * 0.267).abs() < 1e-6, "{row}");
        for name in ["posture.svg", "tip.svg", "tip.csv", "tip_spectrum.csv"] {
            assert!(dir
                .path()
                .join("out")
                .join(format!("{posture}_{name}"))
                .is_file());
        }
    }
}

#[test]
fn sweep_conditions_matches_its_baseline() {
    let (dir, _) = run("sweep_conditions");
    let got = read(dir.path(), "sweep_conditions.csv");
    let baseline_path = repo().join("tests/baselines/sweep_conditions.csv");
    if std::env::var_os("BOOMDYN_BLESS").is_some() {
        std::fs::write(&baseline_path, &got).unwrap();
    }
    let baseline = std::fs::read_to_string(&baseline_path).unwrap();
    let parse = |text: &str| -> Vec<Vec<String>> {
        text.lines()
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let (got, want) = (parse(&got), parse(&baseline));
    assert_eq!(got[0], want[0], "header");
    assert_eq!(got.len(), want.len(), "rows");
    assert_eq!(
        got.len(),
        1 + 3 * 2 * 7,
        "3 postures × 2 pressures × 7 frequencies"
    );
    let amplitude_columns: Vec<usize> = (0..want[0].len())
        .filter(|&c| want[0][c].starts_with("amplitude"))
        .collect();
    for &c in &amplitude_columns {
        let scale = want[1..]
            .iter()
            .map(|r| r[c].parse::<f64>().unwrap().abs())
            .fold(0.0, f64::max);
        for (g, w) in got[1..].iter().zip(&want[1..]) {
            assert_eq!(g[..4], w[..4], "condition");
            let (a, b): (f64, f64) = (g[c].parse().unwrap(), w[c].parse().unwrap());
            assert!(
                (a - b).abs() <= 1e-6 * scale + 1e-12,
                "{} {}: {a} vs baseline {b}",
                w[..4].join(" "),
                want[0][c]
            );
        }
    }
    let tables = read(dir.path(), "sweep_conditions_tables.md");
    assert_eq!(tables.matches("direction (m)").count(), 3);
    // Figure 13: three panels, one line per posture and pressure each.
    let svg = read(dir.path(), "sweep_conditions.svg");
    assert_eq!(svg.matches("big_arched, 10.0 MPa").count(), 3);
}

#[test]
fn rig_frequencies_lists_the_four_postures_against_table_5() {
    let (dir, _) = run("rig_frequencies");
    let csv = read(dir.path(), "rig_frequencies.csv");
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let f: f64 = r[2].parse().unwrap();
        assert!(f > 0.3 && f < 3.0, "{r:?}");
    }
}

#[test]
fn compare_measured_pairs_five_peaks_per_direction() {
    let (dir, _) = run("compare_measured");
    for d in ["y", "z"] {
        let csv = read(dir.path(), &format!("compare_measured_{d}.csv"));
        assert_eq!(csv.lines().count(), 6, "{csv}");
    }
}

#[test]
fn linkage_study_tabulates_every_joint() {
    let (dir, _) = run("linkage_study");
    let md = read(dir.path(), "linkage_study.md");
    assert_eq!(md.lines().count(), 2 + 5, "{md}");
    assert_eq!(
        read(dir.path(), "linkage_study.svg")
            .matches("boom5")
            .count(),
        2
    );
    let csv = read(dir.path(), "linkage_boom1.csv");
    // Strokes increase with the angle on boom 1's linkage and the lever arm is positive.
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 37);
    assert!(rows.windows(2).all(|w| w[1][1] > w[0][1] && w[1][2] > 0.0));
}

#[test]
fn motion_conditions_reach_the_table_3_postures() {
    let (dir, _) = run("motion_conditions");
    let md = read(dir.path(), "motion_conditions.md");
    // Final relative angles of ground, wall, roof: the absolute angles of Table 3 as differences.
    for row in [
        "| ground | [75.0, -60.0, -30.0, -60.0]",
        "| wall | [75.0, -30.0, -45.0, -45.0]",
        "| roof | [75.0, 0.0, -30.0, -90.0]",
    ] {
        assert!(md.contains(row), "{row} in\n{md}");
    }
    // Per manoeuvre: the flexible peak cylinder-1 force above the rigid one, the residual
    // vibration decaying, at the modal solver's frequency of the final posture within 2 %.
    let number = |s: &str| s.trim().parse::<f64>().unwrap();
    let rows: Vec<&str> = md.lines().skip(2).filter(|l| l.starts_with('|')).collect();
    assert_eq!(rows.len(), 4, "{md}");
    for row in rows {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let pair = |i: usize| -> (f64, f64) {
            let (a, b) = cells[i].split_once('/').unwrap();
            (number(a), number(b))
        };
        let (rigid, flexible) = pair(3);
        let (early, late) = pair(5);
        let (residual, modal) = pair(6);
        assert!(flexible > rigid, "{row}");
        assert!(late < 0.6 * early, "{row}");
        assert!((residual / modal - 1.0).abs() < 0.02, "{row}");
    }
}
