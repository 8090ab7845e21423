//! The state the time loop carries from one step to the next, as a checkpoint sees it
//! (borrowed, [`LoopView`]) and as a resumed run gets it back ([`Resume`]); a coupled
//! (lattice Boltzmann) run adds its flow ([`CoupledView`], [`CoupledResume`]).

use dynamics::{BodyState, Integrator, Wrench};
use lbm::FlowState;
use serde::{Deserialize, Serialize};

/// Version of the coupled run's checkpoint sections (`coupled`, `flow.*`); a
/// checkpoint with another version is refused.
pub const COUPLED_SECTIONS_VERSION: u32 = 1;

/// Everything the loop carries from one step to the next, borrowed for a checkpoint.
pub struct LoopView<'a> {
    /// Completed coupling steps.
    pub step: u64,
    /// Simulated time after them, s (`step × dt`).
    pub time: f64,
    /// The loop's scalar state (integrator with its history, body states, maxima).
    pub carry: LoopCarry<'a>,
    /// Per-step time series (from step 0) the events are computed from: t, s.
    pub ts: &'a [f64],
    /// Trailing angle at each step, deg.
    pub trailing: &'a [f64],
    /// Folded relative yaw at each step, deg.
    pub folded: &'a [f64],
    /// The flow of a coupled run (None for the quasi-steady loop).
    pub coupled: Option<CoupledView<'a>>,
}

/// A coupled run's scalar carry-over (JSON section `coupled`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoupledCarry {
    /// [`COUPLED_SECTIONS_VERSION`] when written.
    pub version: u32,
    /// Lattice nodes along x, y, z of the flow grid.
    pub cells: [usize; 3],
    /// Flow (coupling) step, s.
    pub dt_flow: f64,
    /// Dynamics sub-steps per flow step.
    pub substeps: u32,
    /// Lattice force of the last flow step (lattice units, grid axes, about the CG),
    /// averaged with the next one when `aero.average_pairs` is on: [force, torque].
    pub previous_force: Option<[[f64; 3]; 2]>,
    /// The body-frame wrench held over the last flow step (N, N·m), as in its history row.
    pub wrench: Wrench,
    /// Top of the snapshot PNGs' |ω| colour scale (1/s) once the first snapshot has
    /// chosen it, so the frames after a resume share the stopped run's scale. Absent
    /// (and not written) without snapshots; an older checkpoint without it resumes
    /// with the scale picked again from its first frame after the resume.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vorticity_max: Option<f64>,
}

/// The flow of a coupled run, borrowed for a checkpoint.
pub struct CoupledView<'a> {
    /// Scalar carry-over.
    pub carry: CoupledCarry,
    /// Flow state besides populations and flags (JSON section `flow.state`).
    pub state: FlowState,
    /// Raw population storage (f32 section `flow.populations`).
    pub populations: &'a [f32],
    /// Cell flags (byte section `flow.flags`).
    pub flags: Vec<u8>,
}

/// [`CoupledView`] read back from a checkpoint.
pub struct CoupledResume {
    /// Scalar carry-over.
    pub carry: CoupledCarry,
    /// Flow state besides populations and flags.
    pub state: FlowState,
    /// Raw population storage.
    pub populations: Vec<f32>,
    /// Cell flags.
    pub flags: Vec<u8>,
}

/// The loop's scalar state, borrowed (serialised as JSON into a checkpoint).
#[derive(Serialize)]
pub struct LoopCarry<'a> {
    /// The integrator, with its Adams–Bashforth history.
    pub integrator: &'a Integrator,
    /// Body states.
    pub states: &'a [BodyState],
    /// Largest cable tension so far, N.
    pub max_tension: f64,
}

/// [`LoopCarry`] read back from a checkpoint.
#[derive(Deserialize)]
pub struct OwnedCarry {
    /// The integrator, with its Adams–Bashforth history.
    pub integrator: Integrator,
    /// Body states.
    pub states: Vec<BodyState>,
    /// Largest cable tension so far, N.
    pub max_tension: f64,
}

/// The loop's state after `step` steps, to continue a checkpointed run.
pub struct Resume {
    /// Completed coupling steps.
    pub step: u64,
    /// Scalar state.
    pub carry: OwnedCarry,
    /// Per-step series from step 0, `step + 1` values each (see [`LoopView`]).
    pub ts: Vec<f64>,
    /// Trailing angle, deg.
    pub trailing: Vec<f64>,
    /// Folded relative yaw, deg.
    pub folded: Vec<f64>,
    /// The flow of a coupled run.
    pub coupled: Option<CoupledResume>,
}
