//! `slingsim`: helicopter sling-load simulation (LBM flow + 6-DOF + cables), as a
//! library the `slingsim` binary is a thin front end of.
//!
//! The case model is in [`case`], the commands and the run driver in [`cmd`] (one
//! module per subcommand, the time loop they share in [`cmd::simulate`]), output
//! writers in [`output`], checkpoints in [`checkpoint`], run events in [`events`], the lattice frame in [`frames`],
//! plotting setup in [`plot`] and [`field_plot`]; [`cli`] is the command line. Every
//! command returns `anyhow::Result`; tests call these functions directly.

pub mod case;
pub mod checkpoint;
pub mod cli;
pub mod cmd;
pub mod envelope;
pub mod events;
pub mod field_plot;
pub mod frames;
pub mod output;
pub mod plot;
