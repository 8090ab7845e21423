//! Lattice Boltzmann large-eddy flow solver on Cartesian grids: lattices, collision,
//! in-place streaming, boundaries, bodies, forces, field output. Knows geometry and
//! velocities, not cables.
//!
//! Start at [`Grid`]: create it for a [`Lattice`] (D3Q19, D3Q27) and a [`Storage`]
//! (f32 or [`F16s`]), set flags, initial state and body force, then call
//! [`Grid::step`] or [`Grid::run`] with a [`Collision`] operator ([`Bgk`], [`Trt`], [`Cumulant`] on D3Q27).
//! Design and measured speed: docs/lbm.md.

// Index loops over directions and lanes mirror the formulas; rust-version 1.80
// predates `is_multiple_of`.
#![allow(clippy::needless_range_loop, clippy::manual_is_multiple_of)]

mod unroll;

pub mod bench;
pub mod boundary;
pub mod collision;
pub mod divergence;
pub mod error;
pub mod flags;
mod flow_case;
pub mod forces;
pub mod geometry;
pub mod grid;
pub mod half_float;
pub mod lattice;
pub mod memory;
pub mod moving_body;
pub mod obstacle;
pub mod output;
pub mod reference;
pub mod refinement;
pub mod simd;
pub mod snapshot;
pub mod storage;
mod stream_aa;
pub mod units;

#[cfg(test)]
mod validation;

pub use collision::{Bgk, Collision, Cumulant, PerCell, Smagorinsky, Trt};
pub use divergence::DivergenceCheck;
pub use error::LbmError;
pub use flags::{BoundaryHook, CellFlag, NoHook};
pub use flow_case::FlowCase;
pub use forces::ForceTorque;
pub use grid::{Grid, MacroFields};
pub use lattice::{Lattice, D3Q19, D3Q27};
pub use moving_body::{MovingBody, Refill};
pub use obstacle::Obstacle;
pub use snapshot::{FlowShape, FlowState, MovingBodyState};
pub use storage::{F16s, Storage};
