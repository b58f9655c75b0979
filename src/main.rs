//! The `boomdyn` command line.

use anyhow::{Context, Result};
use boomdyn::io::bdf;
use boomdyn::script::run;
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
    /// Run a Rhai script.
    Run {
        /// The script (.rhai).
        script: PathBuf,
        /// Define a constant in the script's scope: an integer or float when the value parses as
        /// one, otherwise a string. Repeatable.
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = run::parse_set)]
        set: Vec<(String, run::Constant)>,
    },
    /// Interactive session (reads stdin line by line when it is not a terminal).
    Repl,
}

fn check(deck: &std::path::Path) -> Result<()> {
    let read = bdf::read(deck).with_context(|| format!("cannot check {}", deck.display()))?;
    println!("{}", deck.display());
    print!("{}", read.model.summary());
    for w in &read.warnings {
        println!("warning: {w}");
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check { deck } => check(deck),
        Command::Run { script, set } => {
            // Printed as rendered: it starts with `script.rhai:LINE:COL:`, as compilers do.
            if let Err(e) = run::run_file(script, set.clone()) {
                eprintln!("{e}");
                return ExitCode::FAILURE;
            }
            Ok(())
        }
        Command::Repl => boomdyn::repl::run(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
