//! The time loop shared by `run`, `sweep` and `check`: gravity, sling and aerodynamics
//! as the live force family, the dynamics integrator with sub-steps, per-step events,
//! history rows at the output cadence.

use std::time::Instant;

use cables::SlingOutput;
use dynamics::{BodyState, ForceModel, Integrator, NoForce};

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

/// Runs `case`, handing each output row to `sink` and reporting progress (fraction
/// done, 0–1) every few hundred steps.
pub fn simulate(
    case: &Case,
    sink: &mut dyn RowSink,
    opts: &SimOptions,
    progress: &mut dyn FnMut(f64),
) -> Outcome {
    simulate_from(case, sink, opts, progress, None)
}

/// As [`simulate`], continuing from `resume` (a checkpoint) when given: no row for
/// t = 0 is written, the loop goes on at step `resume.step + 1`.
pub fn simulate_from(
    case: &Case,
    sink: &mut dyn RowSink,
    opts: &SimOptions,
    progress: &mut dyn FnMut(f64),
    resume: Option<Resume>,
) -> Outcome {
    let started = Instant::now();
    let dt = case.step.dt;
    let substeps = case.step.substeps.max(1);
    let h = dt / f64::from(substeps);
    let n_steps = opts
        .max_steps
        .map_or(case.file.run.steps(dt), |m| m.min(case.file.run.steps(dt)));
    let stride = case.file.run.output_stride(dt);
    let bodies = [case.body.clone()];
    let mut states = [case.initial];
    let mut integrator = Integrator::new(case.step.scheme, 1);
    let start = resume.as_ref().map_or(0, |r| r.step);
    let gravity = case.gravity();
    let aero = AeroForce {
        model: &*case.aero,
        air: case.air,
    };
    // The quasi-steady model is a table look-up, so it is evaluated live (every stage),
    // like gravity and the cables; a flow solver would be the frozen family instead.
    let live: [&dyn ForceModel; 3] = [&gravity, &case.sling, &aero];
    let upwind = case.air.upwind_heading();

    let cap = n_steps as usize + 1;
    let mut ts = Vec::with_capacity(cap);
    let mut trailing = Vec::with_capacity(cap);
    let mut folded = Vec::with_capacity(cap);
    let mut rows = Vec::new();
    let mut max_tension = 0.0f64;
    let mut error = None;
    if let Some(r) = resume {
        if let [s] = r.carry.states[..] {
            states = [s];
        }
        integrator = r.carry.integrator;
        max_tension = r.carry.max_tension;
        (ts, trailing, folded) = (r.ts, r.trailing, r.folded);
        // Keep the loop free of per-step allocations after a resume too.
        for v in [&mut ts, &mut trailing, &mut folded] {
            v.reserve(cap.saturating_sub(v.len()));
        }
    }
    let checkpoint_every = sink.checkpoint_every();

    // Reused by every step's observation, so the time loop allocates only for history
    // rows (at the output cadence), never per step.
    let mut sling_out = SlingOutput {
        wrenches: Vec::new(),
        cables: Vec::new(),
        apex: None,
        potential_energy: 0.0,
    };
    let mut tensions: Vec<f64> = Vec::with_capacity(case.sling.cable_count());
    // Records the per-step series and fills `tensions`; returns the trailing angle.
    let mut observe = |t: f64,
                       s: &BodyState,
                       ts: &mut Vec<f64>,
                       trailing: &mut Vec<f64>,
                       folded: &mut Vec<f64>,
                       tensions: &mut Vec<f64>|
     -> f64 {
        let sus = case.suspension_world(t, s);
        let tr = events::trailing_deg(s.position_world.into(), sus.into());
        let (yaw, _, _) = s.euler_zyx();
        ts.push(t);
        trailing.push(tr);
        folded.push(events::folded_relative_yaw_deg(yaw, upwind));
        // Evaluation fails only for a body-count mismatch, excluded when the case was
        // built; NaN tensions would then show in the history rather than be hidden.
        tensions.clear();
        match case
            .sling
            .evaluate_into(t, std::slice::from_ref(s), &mut sling_out)
        {
            Ok(()) => tensions.extend(sling_out.cables.iter().map(|c| c.tension)),
            Err(_) => tensions.resize(case.sling.cable_count(), f64::NAN),
        }
        tr
    };
    let make_row = |t: f64, s: &BodyState, tr: f64, tensions: Vec<f64>| -> HistoryRow {
        let (yaw, pitch, roll) = s.euler_zyx();
        let q = s.attitude.quaternion();
        let (f, m) = as_arrays(&aero.loads(t, s));
        HistoryRow {
            t,
            position_world: s.position_world.into(),
            velocity_body: s.velocity_body.into(),
            omega_body: s.omega_body.into(),
            quaternion: [q.w, q.i, q.j, q.k],
            euler_deg: [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()],
            trailing_deg: tr,
            force_aero_body: f,
            moment_aero_body: m,
            tensions,
        }
    };

    if start == 0 {
        let tr0 = observe(
            0.0,
            &states[0],
            &mut ts,
            &mut trailing,
            &mut folded,
            &mut tensions,
        );
        max_tension = tensions.iter().copied().fold(max_tension, f64::max);
        let row0 = make_row(0.0, &states[0], tr0, tensions.clone());
        if let Err(e) = sink.row(&row0) {
            error = Some(format!("cannot write history: {e}"));
        }
        if opts.keep_rows {
            rows.push(row0);
        }
    }
    let report_every = (n_steps / 200).max(1);
    let mut steps_done = start;
    'outer: for n in start + 1..=n_steps {
        if error.is_some() {
            break;
        }
        let t_start = (n - 1) as f64 * dt;
        for k in 0..substeps {
            let t = t_start + f64::from(k) * h;
            if let Err(e) = integrator.step(t, h, &bodies, &mut states, &NoForce, &live) {
                error = Some(format!("diverged at t = {:.6} s: {e}", t + h));
                break 'outer;
            }
        }
        steps_done = n;
        // Time from the step count, not by accumulation, so it is exact and repeatable.
        let t = n as f64 * dt;
        let tr = observe(
            t,
            &states[0],
            &mut ts,
            &mut trailing,
            &mut folded,
            &mut tensions,
        );
        max_tension = tensions.iter().copied().fold(max_tension, f64::max);
        if n % stride == 0 || n == n_steps {
            let row = make_row(t, &states[0], tr, tensions.clone());
            if let Some(bad) = row.values().position(|v| !v.is_finite()) {
                let names = crate::output::history::header(row.tensions.len());
                error = Some(format!(
                    "diverged at t = {t:.6} s: {} = {} is not finite",
                    names[bad],
                    row.values().nth(bad).unwrap_or(f64::NAN)
                ));
            }
            if let Err(e) = sink.row(&row) {
                error = Some(format!("cannot write history: {e}"));
            }
            if opts.keep_rows {
                rows.push(row);
            }
        }
        if checkpoint_every > 0 && error.is_none() && (n % checkpoint_every == 0 || n == n_steps) {
            let view = LoopView {
                step: n,
                time: t,
                carry: LoopCarry {
                    integrator: &integrator,
                    states: &states,
                    max_tension,
                },
                ts: &ts,
                trailing: &trailing,
                folded: &folded,
                coupled: None,
            };
            if let Err(e) = sink.checkpoint(&view) {
                error = Some(format!("cannot write checkpoint: {e}"));
            }
        }
        if n % report_every == 0 {
            progress(n as f64 / n_steps as f64);
        }
    }
    let wall_s = started.elapsed().as_secs_f64();
    let t_end = steps_done as f64 * dt;
    let summary = summarise(
        case,
        &RunSeries {
            t: &ts,
            trailing_deg: &trailing,
            folded_yaw_deg: &folded,
        },
        max_tension,
        steps_done,
        t_end,
        wall_s,
        case.aero.name(),
        error.clone(),
    );
    Outcome {
        rows,
        summary,
        error,
    }
}

#[cfg(test)]
mod tests {
    //! The time loop's per-step work must not allocate: a counting global allocator (for
    //! this test binary only) counts allocations made by the current thread.
    use super::*;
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
