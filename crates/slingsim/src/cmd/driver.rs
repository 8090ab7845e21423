//! The one time loop of every run, quasi-steady or coupled (`run`, `sweep`, `check`,
//! `run --resume`): per coupling step the aerodynamic model's forces and the dynamics
//! sub-steps, then the observation (event series, cable tensions), the history row at
//! the output stride with a non-finite value named by its column, the checkpoint at
//! its cadence and the progress; at the end the summary. What differs between the
//! models is behind [`AeroModel`].

use std::time::Instant;

use cables::SlingOutput;
use dynamics::{BodyState, ForceModel, Integrator, RigidBody};

use super::loop_state::{CoupledResume, CoupledView, LoopCarry, LoopView, Resume};
use super::simulate::{summarise, Outcome, RowSink, RunSeries, SimOptions};
use crate::case::Case;
use crate::events;
use crate::output::history::{self, HistoryRow};

/// The time steps of a run, as its aerodynamic model sets them.
#[derive(Debug, Clone, Copy)]
pub struct StepPlan {
    /// Coupling step (the step of the history and of the checkpoints), s.
    pub dt: f64,
    /// Dynamics sub-steps per coupling step.
    pub substeps: u32,
    /// Coupling steps of the whole run.
    pub run_steps: u64,
}

/// The aerodynamic model as the time loop drives it. The quasi-steady table is a live
/// force, evaluated at every integrator stage like gravity and the sling; a flow
/// solver is stepped once per coupling step and its wrench held (frozen) over the
/// dynamics sub-steps.
pub trait AeroModel {
    /// Name in the summary (`aero_model`).
    fn name(&self) -> &str;
    /// The run's time steps.
    fn plan(&self) -> StepPlan;
    /// Takes back the model's part of a checkpoint at coupling step `step` (a flow),
    /// before the loop goes on; a checkpoint that does not fit is refused.
    fn restore(&mut self, step: u64, coupled: Option<CoupledResume>) -> anyhow::Result<()>;
    /// The share of a fresh run's work done by [`Self::start`] (a flow's hold: its
    /// steps over all flow steps), so that progress counts the hold too.
    fn hold_share(&self) -> f64 {
        0.0
    }
    /// Before the release of a fresh run (a flow: the hold while its wake develops);
    /// `progress` takes the fraction of it done.
    fn start(&mut self, _progress: &mut dyn FnMut(f64)) -> Result<(), String> {
        Ok(())
    }
    /// Whether a checkpoint right after [`Self::start`] is worth writing (a hold can be
    /// hours of a long run).
    fn checkpoint_after_start(&self) -> bool {
        false
    }
    /// Readies the coupling step from `t` (after `step` steps) with the body at
    /// `state` (a flow: one flow step, whose wrench is then held).
    fn prepare_step(&mut self, _step: u64, _t: f64, _state: &BodyState) -> Result<(), String> {
        Ok(())
    }
    /// The forces held over the sub-steps of the coupling step.
    fn frozen(&self) -> &dyn ForceModel;
    /// A force evaluated at every integrator stage after gravity and the sling.
    fn live(&self) -> Option<&dyn ForceModel>;
    /// Body-frame aerodynamic force and moment about the CG (N, N·m) of the history
    /// row at `t`, the body at `state`.
    fn row_loads(&self, t: f64, state: &BodyState) -> ([f64; 3], [f64; 3]);
    /// After the observation and row of step `step` (a flow: its snapshots).
    fn after_step(&mut self, _step: u64, _t: f64, _state: &BodyState) -> Result<(), String> {
        Ok(())
    }
    /// The model's part of a checkpoint after step `step` at `t` (a flow: checked for
    /// divergence first, so a diverging flow never becomes the last good checkpoint).
    fn checkpoint_part(&mut self, _step: u64, _t: f64) -> Result<Option<CoupledView<'_>>, String> {
        Ok(None)
    }
    /// After the loop: `moved` coupling steps in `loop_wall` s (a flow logs its
    /// throughput).
    fn finish(&self, _moved: u64, _loop_wall: f64) {}
}

/// The series and maxima the loop records at every step (from step 0).
struct Record {
    ts: Vec<f64>,
    trailing: Vec<f64>,
    folded: Vec<f64>,
    max_tension: f64,
    /// Reused by every step's sling evaluation, so observing allocates nothing.
    sling_out: SlingOutput,
    tensions: Vec<f64>,
}

impl Record {
    /// Records the state at `t`: trailing angle, folded relative yaw, tensions (into
    /// `self.tensions`) and the maximum tension; returns the trailing angle, deg.
    fn observe(&mut self, case: &Case, upwind: f64, t: f64, s: &BodyState) -> f64 {
        let sus = case.suspension_world(t, s);
        let tr = events::trailing_deg(s.position_world.into(), sus.into());
        let (yaw, _, _) = s.euler_zyx();
        self.ts.push(t);
        self.trailing.push(tr);
        self.folded
            .push(events::folded_relative_yaw_deg(yaw, upwind));
        // Evaluation fails only for a body-count mismatch, excluded when the case was
        // built; NaN tensions would then show in the history rather than be hidden.
        self.tensions.clear();
        match case
            .sling
            .evaluate_into(t, std::slice::from_ref(s), &mut self.sling_out)
        {
            Ok(()) => self
                .tensions
                .extend(self.sling_out.cables.iter().map(|c| c.tension)),
            Err(_) => self.tensions.resize(case.sling.cable_count(), f64::NAN),
        }
        self.max_tension = self
            .tensions
            .iter()
            .copied()
            .fold(self.max_tension, f64::max);
        tr
    }
}

/// The history row of the state `s` at `t` with trailing angle `tr`.
fn make_row(aero: &dyn AeroModel, t: f64, s: &BodyState, tr: f64, tensions: &[f64]) -> HistoryRow {
    let (yaw, pitch, roll) = s.euler_zyx();
    let q = s.attitude.quaternion();
    let (f, m) = aero.row_loads(t, s);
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
        tensions: tensions.to_vec(),
    }
}

/// The first non-finite value of `row`, as "column = value".
fn non_finite(row: &HistoryRow) -> Option<String> {
    let bad = row.values().position(|v| !v.is_finite())?;
    let names = history::header(row.tensions.len());
    Some(format!(
        "{} = {} is not finite",
        names[bad],
        row.values().nth(bad).unwrap_or(f64::NAN)
    ))
}

/// Runs `case` with the aerodynamic model `aero`: rows to `sink`, progress (fraction
/// done, 0–1) about 200 times; continues from `resume` (a checkpoint) when given, with
/// no row for its step written again. `started` is when the run began (its model
/// built), for the summary's wall time. An error here is a checkpoint that does not
/// fit; a run that stops (divergence, unwritable output) returns its [`Outcome`] with
/// the error.
pub fn drive(
    case: &Case,
    aero: &mut dyn AeroModel,
    sink: &mut dyn RowSink,
    opts: &SimOptions,
    progress: &mut dyn FnMut(f64),
    resume: Option<Resume>,
    started: Instant,
) -> anyhow::Result<Outcome> {
    let plan = aero.plan();
    let dt = plan.dt;
    let substeps = plan.substeps.max(1);
    let h = dt / f64::from(substeps);
    let n_steps = opts
        .max_steps
        .map_or(plan.run_steps, |m| m.min(plan.run_steps));
    let stride = case.file.run.output_stride(dt);
    let checkpoint_every = sink.checkpoint_every();
    let bodies: [RigidBody; 1] = [case.body.clone()];
    let mut states = [case.initial];
    let mut integrator = Integrator::new(case.step.scheme, 1);
    let gravity = case.gravity();
    let upwind = case.air.upwind_heading();
    let cap = n_steps as usize + 1;
    let mut rec = Record {
        ts: Vec::with_capacity(cap),
        trailing: Vec::with_capacity(cap),
        folded: Vec::with_capacity(cap),
        max_tension: 0.0,
        sling_out: SlingOutput {
            wrenches: Vec::new(),
            cables: Vec::new(),
            apex: None,
            potential_energy: 0.0,
        },
        tensions: Vec::with_capacity(case.sling.cable_count()),
    };
    let mut start = 0;
    let fresh = resume.is_none();
    if let Some(mut r) = resume {
        let [state] = r.carry.states[..] else {
            anyhow::bail!(
                "the checkpoint holds {} body states, the case has 1; restart the run",
                r.carry.states.len()
            );
        };
        aero.restore(r.step, r.coupled.take())?;
        states = [state];
        integrator = r.carry.integrator;
        rec.max_tension = r.carry.max_tension;
        (rec.ts, rec.trailing, rec.folded) = (r.ts, r.trailing, r.folded);
        // Keep the loop free of per-step allocations after a resume too.
        for v in [&mut rec.ts, &mut rec.trailing, &mut rec.folded] {
            v.reserve(cap.saturating_sub(v.len()));
        }
        start = r.step;
    }

    let mut rows = Vec::new();
    let mut error: Option<String> = None;
    // The row (at the output stride) and the model's per-step work after step `n`.
    let mut record = |n: u64,
                      t: f64,
                      s: &BodyState,
                      aero: &mut dyn AeroModel,
                      rec: &mut Record,
                      sink: &mut dyn RowSink,
                      error: &mut Option<String>| {
        let tr = rec.observe(case, upwind, t, s);
        if n.is_multiple_of(stride) || n == n_steps {
            let row = make_row(aero, t, s, tr, &rec.tensions);
            if let Some(what) = non_finite(&row) {
                *error = Some(format!("diverged at t = {t:.6} s: {what}"));
            }
            if let Err(e) = sink.row(&row) {
                *error = Some(format!("cannot write history: {e}"));
            }
            if opts.keep_rows {
                rows.push(row);
            }
        }
        if error.is_none() {
            if let Err(e) = aero.after_step(n, t, s) {
                *error = Some(e);
            }
        }
    };
    let checkpoint = |n: u64,
                      t: f64,
                      aero: &mut dyn AeroModel,
                      integrator: &Integrator,
                      states: &[BodyState; 1],
                      rec: &Record,
                      sink: &mut dyn RowSink|
     -> Result<(), String> {
        let coupled = aero.checkpoint_part(n, t)?;
        let view = LoopView {
            step: n,
            time: t,
            carry: LoopCarry {
                integrator,
                states,
                max_tension: rec.max_tension,
            },
            ts: &rec.ts,
            trailing: &rec.trailing,
            folded: &rec.folded,
            coupled,
        };
        sink.checkpoint(&view)
            .map_err(|e| format!("cannot write checkpoint: {e}"))
    };

    // A resumed run, even one resumed from the checkpoint right after the hold (step
    // 0), has no hold left: it neither repeats it nor counts it in the progress.
    let share = if fresh { aero.hold_share() } else { 0.0 };
    if fresh {
        match aero.start(&mut |f| progress(share * f)) {
            Ok(()) => {
                record(0, 0.0, &states[0], aero, &mut rec, sink, &mut error);
                if checkpoint_every > 0 && error.is_none() && aero.checkpoint_after_start() {
                    if let Err(e) = checkpoint(0, 0.0, aero, &integrator, &states, &rec, sink) {
                        error = Some(e);
                    }
                }
            }
            // The summary and whatever was written still come out, as for a
            // divergence later on.
            Err(e) => error = Some(e),
        }
    }
    let report_every = (n_steps / 200).max(1);
    let loop_started = Instant::now();
    let mut steps_done = start;
    'outer: for n in start + 1..=n_steps {
        if error.is_some() {
            break;
        }
        let t_start = (n - 1) as f64 * dt;
        if let Err(e) = aero.prepare_step(n - 1, t_start, &states[0]) {
            error = Some(e);
            break;
        }
        for k in 0..substeps {
            let t = t_start + f64::from(k) * h;
            let stepped = match aero.live() {
                Some(a) => {
                    let live: [&dyn ForceModel; 3] = [&gravity, &case.sling, a];
                    integrator.step(t, h, &bodies, &mut states, aero.frozen(), &live)
                }
                None => {
                    let live: [&dyn ForceModel; 2] = [&gravity, &case.sling];
                    integrator.step(t, h, &bodies, &mut states, aero.frozen(), &live)
                }
            };
            if let Err(e) = stepped {
                error = Some(format!("diverged at t = {:.6} s: {e}", t + h));
                break 'outer;
            }
        }
        steps_done = n;
        // Time from the step count, not by accumulation, so it is exact and repeatable.
        let t = n as f64 * dt;
        record(n, t, &states[0], aero, &mut rec, sink, &mut error);
        if checkpoint_every > 0 && error.is_none() && (n % checkpoint_every == 0 || n == n_steps) {
            if let Err(e) = checkpoint(n, t, aero, &integrator, &states, &rec, sink) {
                error = Some(e);
            }
        }
        if n % report_every == 0 {
            progress(share + (1.0 - share) * n as f64 / n_steps as f64);
        }
    }
    aero.finish(steps_done - start, loop_started.elapsed().as_secs_f64());
    let wall_s = started.elapsed().as_secs_f64();
    let t_end = steps_done as f64 * dt;
    let summary = summarise(
        case,
        &RunSeries {
            t: &rec.ts,
            trailing_deg: &rec.trailing,
            folded_yaw_deg: &rec.folded,
        },
        rec.max_tension,
        steps_done,
        t_end,
        wall_s,
        aero.name(),
        error.clone(),
    );
    Ok(Outcome {
        rows,
        summary,
        error,
    })
}

/// Runs any case through [`drive`] with the aerodynamic model it names: the flow
/// solver for `aero.model = "lbm"` ([`super::coupled::simulate_coupled`]), the
/// quasi-steady table otherwise ([`super::simulate::simulate_from`]); both continue
/// from `resume` when given.
pub fn simulate_any(
    case: &Case,
    sink: &mut dyn RowSink,
    opts: &SimOptions,
    progress: &mut dyn FnMut(f64),
    resume: Option<Resume>,
) -> anyhow::Result<Outcome> {
    match &case.file.aero {
        crate::case::AeroSpec::Lbm(s) => {
            super::coupled::simulate_coupled(case, s, sink, opts, progress, resume)
        }
        _ => super::simulate::simulate_from(case, sink, opts, progress, resume),
    }
}
