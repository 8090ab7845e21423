//! The command line (stable names: docs/conventions.md, "Command line"): the parsed
//! arguments and the dispatch to each command's library function.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

use crate::cmd;

/// Command-line interface.
#[derive(Debug, Parser)]
#[command(name = "slingsim", version, about = "Helicopter sling-load simulation")]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands; add new ones here and in `cmd/`.
#[derive(Debug, Subcommand)]
pub enum Command {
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
    /// Safe airspeed envelope: trim, linear modes and time-domain checks per speed (and
    /// parameter value) against [limits]: envelope.csv, envelope.png, the safe speed.
    Envelope(cmd::envelope::EnvelopeArgs),
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Study(args) => cmd::study::run(args),
        Command::Check { case, set } => cmd::check::check(&case, &set),
        Command::Run(args) => cmd::run::run(&args),
        Command::Sweep(args) => cmd::sweep::sweep(&args),
        Command::Static(args) => cmd::static_sweep::run(&args),
        Command::Bench(args) => cmd::bench::run(&args),
        Command::Envelope(args) => cmd::envelope::envelope(&args),
    }
}
