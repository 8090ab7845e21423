//! `slingsim`: helicopter sling-load simulation (LBM flow + 6-DOF + cables).
//!
//! One module per subcommand under `cmd/`; case files in `case/`, output writers in
//! `output/`, run events in `events.rs`, shared plotting setup in `plot.rs`. Every
//! command returns `anyhow::Result`; `main` prints a failure as one line on stderr and
//! exits non-zero.

mod case;
mod checkpoint;
mod cmd;
mod envelope;
mod events;
mod field_plot;
mod output;
mod plot;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Command-line interface (stable names: CONVENTIONS.md, "Command line").
#[derive(Debug, Parser)]
#[command(name = "slingsim", version, about = "Helicopter sling-load simulation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands; add new ones here and in `cmd/`.
#[derive(Debug, Subcommand)]
enum Command {
    /// Verification studies (e.g. the paper's integrator study).
    Study(cmd::study::StudyArgs),
    /// Validate a case: print every problem, then derived numbers (Re, frequencies, Δt
    /// margin, run cost). Exits 0 only when the case can run.
    Check {
        /// Case file (TOML).
        case: PathBuf,
        /// Override a field: key.path=value (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run a case: writes history.csv, summary.json, history.png, case.toml and
    /// checkpoints; `run --resume DIR [--set run.duration=T]` continues or extends one.
    Run(cmd::run::RunArgs),
    /// Run a case at several speeds (and parameter values) in parallel: sweep.csv, sweep.png.
    Sweep(cmd::sweep::SweepArgs),
    /// Static CFD sweep: the body held fixed at each yaw (and pitch) in the case's lbm
    /// tunnel flow, forces averaged over whole shedding cycles: static.csv, static.png.
    Static(cmd::static_sweep::StaticArgs),
    /// Flow-solver throughput (MLUPS) against this machine's measured bandwidth:
    /// bench.json, bench.png.
    Bench(cmd::bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    cmd::init_logging();
    let result = match cli.command {
        Command::Study(args) => cmd::study::run(args),
        Command::Check { case, set } => cmd::check::check(&case, &set),
        Command::Run(args) => cmd::run::run(&args),
        Command::Sweep(args) => cmd::sweep::sweep(&args),
        Command::Static(args) => cmd::static_sweep::run(&args),
        Command::Bench(args) => cmd::bench::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // `{:#}` joins the context chain on one line, as the CLI contract requires.
            let line = format!("{e:#}").replace('\n', " ");
            eprintln!("slingsim: error: {line}");
            ExitCode::FAILURE
        }
    }
}
