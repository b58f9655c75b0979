//! The `boomdyn` command line.

use anyhow::{Context, Result};
use boomdyn::io::bdf;
use boomdyn::script::run;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "boomdyn",
    version,
    about = "Vibration analysis of truck-mounted concrete pump booms"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Read a bulk-data deck, check every reference and print its summary.
    Check {
        /// The deck (.bdf, .dat, .fem, …).
        deck: PathBuf,
    },
    /// Normal modes (SOL 103) of a deck: the deck's EIGRL/EIGR unless --count is given.
    Modes {
        deck: PathBuf,
        /// Number of modes (overrides the EIGRL/EIGR ND).
        #[arg(long)]
        count: Option<usize>,
        /// Print the result as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Write the mode shapes for ParaView (.vtu).
        #[arg(long)]
        vtk: Option<PathBuf>,
        /// Write the frequency table as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Build a model from a generator spec (TOML) and write it as bulk data, with the boom.toml
    /// beside it for a boom.
    Generate {
        spec: PathBuf,
        /// The deck to write (free field).
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// Run a Rhai script.
    Run {
        /// The script (.rhai).
        script: PathBuf,
        /// Define a constant in the script's scope: an integer or float when the value parses as
        /// one, otherwise a string. Repeatable.
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = run::parse_set)]
        set: Vec<(String, run::Constant)>,
        /// Do only shard K of N of every sweep() in the script (conditions split into N
        /// contiguous blocks); the parts go to the sweep's out_dir for `boomdyn merge`.
        #[arg(long, value_name = "K/N")]
        shard: Option<boomdyn::solve::sweep::Shard>,
    },
    /// Merge the parts of the sharded sweeps in OUT_DIR (OUT_DIR/parts/) into OUT_DIR/<name>.csv
    /// and OUT_DIR/<name>.md.
    Merge {
        /// The out_dir the sweep wrote its parts to.
        out_dir: PathBuf,
    },
    /// Interactive session (reads stdin line by line when it is not a terminal).
    Repl,
}

fn check(deck: &std::path::Path) -> Result<()> {
    let read = bdf::read(deck).with_context(|| format!("cannot check {}", deck.display()))?;
    println!("{}", deck.display());
    print!("{}", read.model.summary());
    let mp = boomdyn::fe::mass_properties::mass_properties(&read.model);
    println!(
        "mass: {:.6e} (x) {:.6e} (y) {:.6e} (z); centre of gravity: ({:.6e}, {:.6e}, {:.6e})",
        mp.mass[0], mp.mass[1], mp.mass[2], mp.cg[0], mp.cg[1], mp.cg[2]
    );
    for w in &read.warnings {
        println!("warning: {w}");
    }
    Ok(())
}

fn modes(
    deck: &Path,
    count: Option<usize>,
    json: bool,
    vtk: Option<&Path>,
    csv: Option<&Path>,
) -> Result<()> {
    use boomdyn::solve::normal_modes::{normal_modes, ModesRequest};
    let read = bdf::read(deck).with_context(|| format!("cannot read {}", deck.display()))?;
    for w in &read.warnings {
        eprintln!("warning: {w}");
    }
    let bar = indicatif::ProgressBar::new_spinner();
    let progress = |p: boomdyn::solve::ModalProgress| {
        bar.set_message(format!(
            "{:?}: step {}, {}/{} modes converged",
            p.phase, p.iteration, p.converged, p.wanted
        ));
        bar.tick();
    };
    let request = ModesRequest {
        count,
        ..Default::default()
    };
    let m = normal_modes(&read.model, &request, &progress)
        .with_context(|| format!("normal modes of {}", deck.display()))?;
    bar.finish_and_clear();
    for w in &m.dofs.report.warnings {
        eprintln!("warning: {w}");
    }
    if !m.dofs.report.auto_spc.is_empty() {
        eprintln!(
            "AUTOSPC fixed {} components without stiffness{}",
            m.dofs.report.auto_spc.len(),
            if m.dropped_mass > 0.0 {
                format!(" (dropping translational mass {:.6e})", m.dropped_mass)
            } else {
                String::new()
            }
        );
    }
    if json {
        let modes: Vec<serde_json::Value> = (0..m.eigenvalues.len())
            .map(|i| {
                serde_json::json!({
                    "mode": i + 1,
                    "frequency_hz": m.frequencies_hz[i],
                    "eigenvalue": m.eigenvalues[i],
                    "generalized_mass": m.generalized_mass[i],
                })
            })
            .collect();
        let out = serde_json::json!({
            "dof": m.n_dof,
            "modes": modes,
            "sturm": {"expected": m.solution.sturm.expected, "found": m.solution.sturm.found},
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("{}: {} free degrees of freedom", deck.display(), m.n_dof);
        println!(
            " mode    frequency (Hz)      eigenvalue   gen. mass   eff. mass Tx      Ty      Tz"
        );
        let total: [f64; 3] =
            std::array::from_fn(|d| m.effective_mass.iter().map(|e| e[d]).sum::<f64>());
        for i in 0..m.eigenvalues.len() {
            let e = m.effective_mass[i];
            println!(
                "{:>5} {:>17.6} {:>15.6e} {:>11.4e}   {:>10.3e} {:>7.3e} {:>7.3e}",
                i + 1,
                m.frequencies_hz[i],
                m.eigenvalues[i],
                m.generalized_mass[i],
                e[0],
                e[1],
                e[2]
            );
        }
        println!(
            "effective mass of these modes: {:.6e} (Tx) {:.6e} (Ty) {:.6e} (Tz)",
            total[0], total[1], total[2]
        );
        let st = &m.solution.stats;
        println!(
            "Sturm check at {:.6e}: {} expected, {} found; factor entries {}, {} operator applications, {:.2} s",
            m.solution.sturm.shift, m.solution.sturm.expected, m.solution.sturm.found, st.factor_nnz, st.operator_applications, st.seconds.total
        );
    }
    if let Some(path) = csv {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "mode",
            "frequency_hz",
            "eigenvalue",
            "generalized_mass",
            "eff_mass_tx",
            "eff_mass_ty",
            "eff_mass_tz",
            "eff_mass_rx",
            "eff_mass_ry",
            "eff_mass_rz",
        ])?;
        for i in 0..m.eigenvalues.len() {
            let mut row = vec![
                (i + 1).to_string(),
                m.frequencies_hz[i].to_string(),
                m.eigenvalues[i].to_string(),
                m.generalized_mass[i].to_string(),
            ];
            row.extend(m.effective_mass[i].iter().map(|v| v.to_string()));
            w.write_record(&row)?;
        }
        boomdyn::io::atomic_write(path, &w.into_inner()?)?;
    }
    if let Some(path) = vtk {
        let fields: Vec<boomdyn::io::vtk::PointField> = (0..m.eigenvalues.len())
            .map(|i| boomdyn::io::vtk::PointField {
                name: format!("mode_{:03}_{:.4}Hz", i + 1, m.frequencies_hz[i]),
                components: 3,
                values: m.shape(i).iter().flat_map(|d| [d[0], d[1], d[2]]).collect(),
            })
            .collect();
        boomdyn::io::vtk::write_vtu(&read.model, &fields, path)?;
    }
    Ok(())
}

fn generate(spec: &Path, output: &Path) -> Result<()> {
    if output.exists() && std::fs::canonicalize(output).ok() == std::fs::canonicalize(spec).ok() {
        anyhow::bail!("refusing to overwrite the spec {}", spec.display());
    }
    let generated = boomdyn::generate::generate_from_file(spec, None)?;
    let model = &generated.model;
    bdf::write(model, output, bdf::Format::Free)
        .with_context(|| format!("cannot write {}", output.display()))?;
    println!(
        "{}: {} grids, {} elements",
        output.display(),
        model.nodes.len(),
        model.elements.len()
    );
    if let Some(text) = &generated.boom_toml {
        let path = output.with_file_name("boom.toml");
        boomdyn::io::atomic_write(&path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("{}", path.display());
    }
    Ok(())
}

fn merge(out_dir: &Path) -> Result<()> {
    let written = boomdyn::solve::sweep::merge(out_dir)
        .with_context(|| format!("cannot merge the sweep parts in {}", out_dir.display()))?;
    for path in written {
        println!("{}", path.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check { deck } => check(deck),
        Command::Modes {
            deck,
            count,
            json,
            vtk,
            csv,
        } => modes(deck, *count, *json, vtk.as_deref(), csv.as_deref()),
        Command::Run { script, set, shard } => {
            // Printed as rendered: it starts with `script.rhai:LINE:COL:`, as compilers do.
            if let Err(e) = run::run_file(script, set.clone(), *shard) {
                eprintln!("{e}");
                return ExitCode::FAILURE;
            }
            Ok(())
        }
        Command::Repl => boomdyn::repl::run(),
        Command::Merge { out_dir } => merge(out_dir),
        Command::Generate { spec, output } => generate(spec, output),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
