//! The `boomdyn` command line.

use anyhow::{Context, Result};
use boomdyn::io::bdf;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check { deck } => check(deck),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
