//! What every run produces (rows to a [`RowSink`], an [`Outcome`], the [`Summary`] by
//! one rule) and the quasi-steady aerodynamic model of the shared time loop
//! ([`super::driver`]).

use std::time::Instant;

use dynamics::{BodyState, ForceModel, NoForce};

use super::driver::{drive, AeroModel, StepPlan};
use super::loop_state::CoupledResume;
pub use super::loop_state::{LoopCarry, LoopView, Resume};
use crate::case::aero_force::{as_arrays, AeroForce};
use crate::case::Case;
use crate::events;
use crate::output::history::HistoryRow;
use crate::output::summary::{AveragingWindow, Summary};

/// What one run produced.
pub struct Outcome {
    /// History rows (only when asked to keep them).
    pub rows: Vec<HistoryRow>,
    /// The headline numbers.
    pub summary: Summary,
    /// The divergence that stopped the run, if any (one line, naming time and field).
    pub error: Option<String>,
}

/// Where history rows go as they are produced.
pub trait RowSink {
    /// Takes one row; an error stops the run.
    fn row(&mut self, row: &HistoryRow) -> std::io::Result<()>;
    /// Coupling steps between checkpoints (0: none); the loop also offers one after
    /// its last step, so a finished run can be extended.
    fn checkpoint_every(&self) -> u64 {
        0
    }
    /// Saves the loop after a step (called after that step's history row, if any);
    /// an error stops the run.
    fn checkpoint(&mut self, _state: &LoopView<'_>) -> Result<(), String> {
        Ok(())
    }
    /// The run's output folder, where a coupled run writes its flow snapshots
    /// (`[output] snapshot_every`); `None`: no snapshots (sweeps, cost estimates).
    fn output_dir(&self) -> Option<&std::path::Path> {
        None
    }
}

/// A sink that drops rows (sweeps, cost estimates).
pub struct Discard;

impl RowSink for Discard {
    fn row(&mut self, _row: &HistoryRow) -> std::io::Result<()> {
        Ok(())
    }
}

/// Options of one simulation.
pub struct SimOptions {
    /// Keep the rows in memory (for the plot).
    pub keep_rows: bool,
    /// Stop after this many coupling steps (None: the case's duration).
    pub max_steps: Option<u64>,
}

/// Runs a quasi-steady `case` through the time loop ([`drive`]), handing each output
/// row to `sink` and reporting progress (fraction done, 0–1) about 200 times.
pub fn simulate(
    case: &Case,
    sink: &mut dyn RowSink,
    opts: &SimOptions,
    progress: &mut dyn FnMut(f64),
) -> anyhow::Result<Outcome> {
    simulate_from(case, sink, opts, progress, None)
}

/// As [`simulate`], continuing from `resume` (a checkpoint) when given: no row for
/// its step is written again, the loop goes on at step `resume.step + 1`.
pub fn simulate_from(
    case: &Case,
    sink: &mut dyn RowSink,
    opts: &SimOptions,
    progress: &mut dyn FnMut(f64),
    resume: Option<Resume>,
) -> anyhow::Result<Outcome> {
    let started = Instant::now();
    drive(
        case,
        &mut QuasiSteady::new(case),
        sink,
        opts,
        progress,
        resume,
        started,
    )
}

/// The quasi-steady model as the time loop's aerodynamics: the case's table look-up,
/// evaluated live at every integrator stage like gravity and the cables.
pub struct QuasiSteady<'a> {
    case: &'a Case,
    aero: AeroForce<'a>,
}

impl<'a> QuasiSteady<'a> {
    /// The model of `case` (its `aero` table and air).
    pub fn new(case: &'a Case) -> Self {
        QuasiSteady {
            case,
            aero: AeroForce {
                model: &*case.aero,
                air: case.air,
            },
        }
    }
}

impl AeroModel for QuasiSteady<'_> {
    fn name(&self) -> &str {
        self.case.aero.name()
    }

    fn plan(&self) -> StepPlan {
        let dt = self.case.step.dt;
        StepPlan {
            dt,
            substeps: self.case.step.substeps,
            run_steps: self.case.file.run.steps(dt),
        }
    }

    fn restore(&mut self, _step: u64, _coupled: Option<CoupledResume>) -> anyhow::Result<()> {
        // Nothing beyond the dynamics: a table has no state.
        Ok(())
    }

    fn frozen(&self) -> &dyn ForceModel {
        &NoForce
    }

    fn live(&self) -> Option<&dyn ForceModel> {
        Some(&self.aero)
    }

    fn row_loads(&self, t: f64, state: &BodyState) -> ([f64; 3], [f64; 3]) {
        as_arrays(&self.aero.loads(t, state))
    }
}

#[cfg(test)]
mod tests {
    //! The time loop's per-step work must not allocate: a counting global allocator (for
    //! this test binary only) counts allocations made by the current thread.
    use super::*;
    use cables::SlingOutput;
    use dynamics::Integrator;
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    struct Counting;

    thread_local! {
        // Const-initialised with no destructor, so the allocator may touch it at any time.
        static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    }

    // SAFETY: forwards to the system allocator unchanged; only counts calls.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            ALLOCATIONS.with(|c| c.set(c.get() + 1));
            System.alloc(layout)
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            System.dealloc(ptr, layout)
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            ALLOCATIONS.with(|c| c.set(c.get() + 1));
            System.realloc(ptr, layout, new_size)
        }
    }

    #[global_allocator]
    static GLOBAL: Counting = Counting;

    fn allocations() -> u64 {
        ALLOCATIONS.with(Cell::get)
    }

    #[test]
    fn summary_after_a_failure_states_no_rate_for_an_empty_interval() {
        // Issue 18: a run stopped before its first step reported rates from zero-length
        // intervals. No simulated time (or no measured wall time): no rate, null in JSON.
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/conex-25mph.toml");
        let case = Case::load(&path, &[]).expect("shipped case loads");
        let series = RunSeries {
            t: &[0.0],
            trailing_deg: &[0.0],
            folded_yaw_deg: &[0.0],
        };
        let stopped = Some("diverged".to_string());
        let s = summarise(&case, &series, 3.7, 0, 0.0, 12.0, "lbm", stopped.clone());
        assert_eq!(s.speed_vs_real_time, None);
        let json = serde_json::to_value(&s).unwrap();
        assert!(json["speed_vs_real_time"].is_null(), "{json}");
        let s = summarise(&case, &series, 3.7, 10, 0.01, 0.0, "lbm", stopped);
        assert_eq!(s.speed_vs_real_time, None);
        let s = summarise(&case, &series, 3.7, 10, 0.5, 2.0, "lbm", None);
        assert_eq!(s.speed_vs_real_time, Some(0.25));
    }

    #[test]
    fn the_shared_time_loop_allocates_nothing_per_step() {
        // The driver itself (observe, events series, rows, checkpoints off): 1000 and
        // 3000 steps of the shipped quasi-steady case with one history row at the end
        // must make the same number of allocations. One per step (the coupled loop's
        // old Vec-returning sling evaluation) adds 2000 and fails it.
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/conex-25mph.toml");
        let ov = [crate::case::Override::parse("run.output_every=1000").unwrap()];
        let case = Case::load(&path, &ov).expect("shipped case loads");
        let count = |steps: u64| {
            let opts = SimOptions {
                keep_rows: false,
                max_steps: Some(steps),
            };
            let before = allocations();
            let o = simulate(&case, &mut Discard, &opts, &mut |_| {}).expect("runs");
            assert_eq!((o.summary.steps, o.error), (steps, None));
            allocations() - before
        };
        let (short, long) = (count(1000), count(3000));
        assert_eq!(
            short, long,
            "{short} allocations in 1000 steps, {long} in 3000"
        );
    }

    #[test]
    fn conex_steps_and_observations_allocate_nothing_after_warm_up() {
        // The shipped quasi-steady CONEX case: live sling (4 legs) and live table aero at
        // every RK4 stage. After a few warm-up steps (buffers sized), 2000 steps and their
        // per-step sling observations must make exactly zero heap allocations; one
        // allocation per step (the old Vec-returning sling evaluation made ~10 per stage)
        // fails it.
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/conex-25mph.toml");
        let case = Case::load(&path, &[]).expect("shipped case loads");
        let bodies = [case.body.clone()];
        let mut states = [case.initial];
        let mut integrator = Integrator::new(case.step.scheme, 1);
        let gravity = case.gravity();
        let aero = AeroForce {
            model: &*case.aero,
            air: case.air,
        };
        let live: [&dyn ForceModel; 3] = [&gravity, &case.sling, &aero];
        let mut out = SlingOutput {
            wrenches: Vec::new(),
            cables: Vec::new(),
            apex: None,
            potential_energy: 0.0,
        };
        let dt = case.step.dt;
        let mut step = |n: u64, states: &mut [BodyState; 1], out: &mut SlingOutput| {
            let t = n as f64 * dt;
            integrator
                .step(t, dt, &bodies, states, &NoForce, &live)
                .expect("step");
            case.sling
                .evaluate_into(t + dt, &states[..], out)
                .expect("evaluate");
        };
        for n in 0..5 {
            step(n, &mut states, &mut out);
        }
        let before = allocations();
        for n in 5..2005 {
            step(n, &mut states, &mut out);
        }
        let made = allocations() - before;
        assert_eq!(made, 0, "{made} allocations in 2000 steps");
        // And the count is live: a step through the allocating API is seen.
        let before = allocations();
        let _ = case.sling.evaluate(0.0, &states).expect("evaluate");
        assert!(allocations() > before, "the counting allocator saw nothing");
        assert_eq!(out.cables.len(), 4);
        assert!(out.cables.iter().all(|c| c.tension > 0.0));
    }
}

/// Per-step series the run events are computed from (same length, one entry per step).
pub struct RunSeries<'a> {
    /// simulated time after release, s
    pub t: &'a [f64],
    /// trailing angle, deg
    pub trailing_deg: &'a [f64],
    /// yaw relative to the wind folded into [0°, 90°], deg
    pub folded_yaw_deg: &'a [f64],
}

/// The run summary (NS→BS event, mean trailing angle, totals): one rule for every
/// aerodynamic model, so quasi-steady and coupled runs report alike.
#[allow(clippy::too_many_arguments)]
pub fn summarise(
    case: &Case,
    series: &RunSeries<'_>,
    max_tension: f64,
    steps_done: u64,
    t_end: f64,
    wall_s: f64,
    aero_model: &str,
    stopped: Option<String>,
) -> Summary {
    let transition = events::ns_bs_transition(series.t, series.folded_yaw_deg);
    let stop = transition.unwrap_or(t_end);
    let mean = if case.swing_period.is_finite() {
        events::mean_trailing(series.t, series.trailing_deg, case.swing_period, stop)
    } else {
        None
    };
    Summary {
        case: case.stem.clone(),
        speed_ms: case.air.speed,
        mean_trailing_deg: mean.map(|m| m.mean_deg),
        averaging_window: mean.map(|m| AveragingWindow {
            start_s: m.start_s,
            end_s: m.end_s,
            swing_period_s: m.period_s,
            rule: "from one analytic swing period after release, over the largest whole number (≥ 1) of periods before the NS→BS transition or the end of the run".into(),
        }),
        ns_bs_transition_s: transition,
        max_tension_n: max_tension,
        steps: steps_done,
        simulated_s: t_end,
        wall_s,
        speed_vs_real_time: (t_end > 0.0 && wall_s > 0.0).then(|| t_end / wall_s),
        scheme: case.step.scheme.name().to_string(),
        aero_model: aero_model.to_string(),
        stopped,
    }
}
