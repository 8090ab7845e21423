//! The `slingsim` binary: parses the command line and runs it through the library
//! ([`slingsim::cli`]); a failure is one line on stderr and a non-zero exit.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = slingsim::cli::Cli::parse();
    slingsim::cmd::init_logging();
    match slingsim::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // `{:#}` joins the context chain on one line, as the CLI contract requires.
            let line = format!("{e:#}").replace('\n', " ");
            eprintln!("slingsim: error: {line}");
            ExitCode::FAILURE
        }
    }
}
