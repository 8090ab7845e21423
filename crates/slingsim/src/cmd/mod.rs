//! One module per subcommand (plus the time loop they share).

pub mod bench;
pub mod check;
pub mod coupled;
pub mod driver;
pub mod envelope;
mod lbm_collision;
pub mod loop_state;
pub mod progress;
pub mod run;
pub mod simulate;
pub mod static_sweep;
pub mod study;
pub mod sweep;

/// Sets up tracing to stderr (level from RUST_LOG, default info; colours only on a
/// terminal).
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .try_init();
}
