//! The flow solver as the time loop's aerodynamic model ([`AeroModel`]): held while the
//! wake develops, stepped once per coupling step, its wrench frozen over the dynamics
//! sub-steps; its checkpoint part and closing throughput line.

use std::time::Instant;

use dynamics::{BodyState, ForceModel, FrozenWrenches, Wrench};
use lbm::physics::units::UnitSystem;
use lbm::ForceTorque;
use nalgebra::Vector3;

use super::flow::{case_with, CoupledFlow};
use super::plan::FlowPlan;
use super::resume::check_coupled_carry;
use crate::case::lbm_settings::LbmSettings;
use crate::case::Case;
use crate::cmd::driver::{AeroModel, StepPlan};
use crate::cmd::loop_state::{CoupledCarry, CoupledResume, CoupledView, COUPLED_SECTIONS_VERSION};
use crate::frames::r_gw;
use crate::output::snapshots::Snapshots;

/// The flow solver as the time loop's aerodynamic model: held while the wake
/// develops, then stepped once per coupling step with the body where the dynamics put
/// it; its wrench is held (frozen) over the dynamics sub-steps.
pub struct CoupledAero<'a> {
    case: &'a Case,
    settings: &'a LbmSettings,
    plan: FlowPlan,
    flow: Box<dyn CoupledFlow>,
    /// Lattice force of the last flow step (for the pair average).
    prev: Option<ForceTorque>,
    /// The body-frame wrench (N, N·m) of the last flow step, held over its sub-steps
    /// and written in the history row it brought the body to.
    frozen: FrozenWrenches,
    snapshots: Option<Snapshots>,
    /// The snapshot PNGs' |ω| scale, 1/s, once chosen (carried by the checkpoint).
    vorticity_max: Option<f64>,
    hold: Hold,
}

impl<'a> CoupledAero<'a> {
    /// The flow of `case` built, not yet held; snapshots into `output_dir` at the
    /// case's `[output]` cadence (none without a folder).
    pub fn new(
        case: &'a Case,
        settings: &'a LbmSettings,
        output_dir: Option<&std::path::Path>,
    ) -> anyhow::Result<Self> {
        let plan = FlowPlan::new(case, settings)?;
        let flow = case_with(case, settings, &plan)?;
        let snapshots = match output_dir {
            Some(dir) => Snapshots::new(dir, &case.file.output, plan.units.dt)?,
            None => None,
        };
        Ok(CoupledAero {
            case,
            settings,
            plan,
            flow,
            prev: None,
            frozen: FrozenWrenches(vec![Wrench::zero()]),
            snapshots,
            vorticity_max: None,
            hold: Hold::Ran {
                steps: 0,
                wall: 0.0,
                ok: false,
            },
        })
    }

    /// The flow plan (grid, steps).
    pub fn flow_plan(&self) -> &FlowPlan {
        &self.plan
    }

    fn wrench(&self) -> Wrench {
        self.frozen.0[0]
    }
}

impl AeroModel for CoupledAero<'_> {
    fn name(&self) -> &str {
        "lbm"
    }

    fn plan(&self) -> StepPlan {
        StepPlan {
            dt: self.plan.units.dt,
            substeps: self.plan.substeps,
            run_steps: self.plan.run_steps,
        }
    }

    fn restore(&mut self, step: u64, coupled: Option<CoupledResume>) -> anyhow::Result<()> {
        let Some(c) = coupled else {
            anyhow::bail!(
                "the checkpoint holds no flow field (it is not of a coupled run); restart the run"
            );
        };
        // Every check before the flow is overwritten: a refused checkpoint leaves this
        // run as built.
        check_coupled_carry(&c.carry, &self.plan)?;
        self.flow.restore(&c.state, &c.populations, &c.flags)?;
        self.prev = c
            .carry
            .previous_force
            .map(|[force, torque]| ForceTorque { force, torque });
        self.frozen.0[0] = c.carry.wrench;
        self.vorticity_max = c.carry.vorticity_max;
        self.hold = Hold::Resumed(step);
        let dt = self.plan.units.dt;
        tracing::info!(
            "flow restored at coupling step {step} (t = {} s)",
            step as f64 * dt
        );
        // A resumed run's snapshots continue the stopped run's series and colour scale.
        if let Some(snap) = self.snapshots.as_mut() {
            snap.resume(step, dt, self.vorticity_max)?;
        }
        Ok(())
    }

    fn hold_share(&self) -> f64 {
        let (hold, run) = (self.plan.hold_steps, self.plan.run_steps);
        hold as f64 / (hold + run).max(1) as f64
    }

    fn start(&mut self, progress: &mut dyn FnMut(f64)) -> Result<(), String> {
        let steps = self.plan.hold_steps;
        let th = Instant::now();
        let held = self.flow.hold(steps, progress);
        let wall = th.elapsed().as_secs_f64();
        self.hold = Hold::Ran {
            steps,
            wall,
            ok: held.is_ok(),
        };
        match held {
            Ok(()) => {
                tracing::info!("wake developed: {steps} steps in {wall:.1} s");
                Ok(())
            }
            Err(e) => Err(format!(
                "flow solver stopped while the body was held (before the release, {steps} hold steps): {e:#}"
            )),
        }
    }

    fn checkpoint_after_start(&self) -> bool {
        true
    }

    /// One flow step from t to t + dt with the body at its state at t; an error names
    /// the coupling step and time (and, for a diverged flow, the lattice step and cell).
    fn prepare_step(&mut self, step: u64, t: f64, st: &BodyState) -> Result<(), String> {
        let ft = self
            .flow
            .moving_step(self.case, &self.plan, st)
            .map_err(|e| {
                format!(
                    "flow solver stopped in coupling step {} (t = {t:.6} s): {e}",
                    step + 1
                )
            })?;
        let avg = match (self.settings.average_pairs, self.prev) {
            (true, Some(p)) => ForceTorque {
                force: std::array::from_fn(|a| 0.5 * (p.force[a] + ft.force[a])),
                torque: std::array::from_fn(|a| 0.5 * (p.torque[a] + ft.torque[a])),
            },
            _ => ft,
        };
        self.prev = Some(ft);
        self.frozen.0[0] = to_body(&avg, &self.plan.units, st);
        Ok(())
    }

    fn frozen(&self) -> &dyn ForceModel {
        &self.frozen
    }

    fn live(&self) -> Option<&dyn ForceModel> {
        None
    }

    fn row_loads(&self, _t: f64, _st: &BodyState) -> ([f64; 3], [f64; 3]) {
        let w = self.wrench();
        (w.force_body.into(), w.moment_body.into())
    }

    fn after_step(&mut self, step: u64, t: f64, st: &BodyState) -> Result<(), String> {
        let Some(snap) = self
            .snapshots
            .as_mut()
            .filter(|x| step.is_multiple_of(x.stride))
        else {
            return Ok(());
        };
        let written = self
            .flow
            .snapshot(self.case, &self.plan, st, (step, t), snap)
            .map_err(|e| format!("cannot write the flow snapshot at t = {t:.6} s: {e:#}"));
        self.vorticity_max = snap.vorticity_max();
        written
    }

    fn checkpoint_part(&mut self, step: u64, t: f64) -> Result<Option<CoupledView<'_>>, String> {
        // A flow that is already diverging must not become the "last good" checkpoint.
        self.flow.check().map_err(|e| {
            format!(
                "flow solver stopped at coupling step {step} (t = {t:.6} s), before its checkpoint: {e}"
            )
        })?;
        let state = self.flow.save_state();
        let flags = self.flow.flag_bytes();
        Ok(Some(CoupledView {
            carry: CoupledCarry {
                version: COUPLED_SECTIONS_VERSION,
                cells: self.plan.spec.n,
                dt_flow: self.plan.units.dt,
                substeps: self.plan.substeps,
                previous_force: self.prev.map(|p| [p.force, p.torque]),
                wrench: self.frozen.0[0],
                vorticity_max: self.vorticity_max,
            },
            state,
            populations: self.flow.populations(),
            flags,
        }))
    }

    fn finish(&self, moved: u64, loop_wall: f64) {
        tracing::info!(
            "{}",
            throughput_line(
                self.plan.spec.cells() as f64,
                &self.hold,
                (moved, loop_wall),
                self.plan.units.dt,
                rayon::current_num_threads()
            )
        );
    }
}

/// Lattice force/torque (G, about the CG) → body-frame wrench in N, N·m.
fn to_body(ft: &ForceTorque, units: &UnitSystem, st: &BodyState) -> Wrench {
    let f_g = Vector3::from(ft.force_n(units));
    let m_g = Vector3::from(ft.torque_nm(units));
    let r = r_gw();
    Wrench::new(st.world_to_body(&(r * f_g)), st.world_to_body(&(r * m_g)))
}

/// How a coupled run began: the hold ran (`ok`: to its end), or the flow came back
/// from a checkpoint at coupling step n.
enum Hold {
    Ran { steps: u64, wall: f64, ok: bool },
    Resumed(u64),
}

/// The closing throughput line of a coupled run over `cells` lattice nodes: `moved`
/// coupling steps (flow steps of `dt` s) in a wall time, after `hold`.
fn throughput_line(
    cells: f64,
    hold: &Hold,
    (moved, loop_wall): (u64, f64),
    dt: f64,
    threads: usize,
) -> String {
    // A rate only for a completed interval of nonzero length: a stopped hold or a loop
    // with no step done has no rate to state.
    let rate = |steps: u64, wall: f64| {
        (steps > 0 && wall > 0.0).then(|| cells * steps as f64 / wall / 1e6)
    };
    let held = match *hold {
        Hold::Ran {
            steps,
            wall,
            ok: true,
        } => match rate(steps, wall) {
            Some(r) => format!("held {r:.2} MLUPS"),
            None => format!("held {steps} steps"),
        },
        Hold::Ran {
            wall, ok: false, ..
        } => format!("the hold stopped after {wall:.1} s"),
        Hold::Resumed(start) => format!("resumed at step {start}"),
    };
    match rate(moved, loop_wall) {
        Some(r) => format!(
            "coupled: {moved} moving steps in {loop_wall:.1} s ({r:.2} MLUPS; {held}), {:.3} core-h per simulated second",
            loop_wall / (moved as f64 * dt) * threads as f64 / 3600.0
        ),
        None => format!("coupled: {moved} moving steps ({held})"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn throughput_line_states_only_measured_rates() {
        // Issue 18: a run whose flow diverged in its hold printed "0 moving steps in
        // 0.0 s (0.00 MLUPS; held 33688228428000.00 MLUPS), 150.556 core-h per
        // simulated second". A rate needs a completed interval of nonzero length.
        let cells = 1.0e6;
        let failed = Hold::Ran {
            steps: 1900,
            wall: 0.0,
            ok: false,
        };
        let line = throughput_line(cells, &failed, (0, 0.0), 1e-4, 2);
        assert!(
            !line.contains("MLUPS") && !line.contains("core-h"),
            "{line}"
        );
        assert!(line.contains("hold stopped"), "{line}");
        // A finished run: 100 steps of 1e6 cells in 2 s is 50 MLUPS; 2 s wall for
        // 100 × 1e-4 s simulated on 2 threads is 400 core-s = 0.111 core-h per
        // simulated second; the hold's 500 steps in 1 s are 500 MLUPS.
        let done = Hold::Ran {
            steps: 500,
            wall: 1.0,
            ok: true,
        };
        let line = throughput_line(cells, &done, (100, 2.0), 1e-4, 2);
        assert!(
            line.contains("100 moving steps in 2.0 s (50.00 MLUPS")
                && line.contains("0.111 core-h per simulated second")
                && line.contains("held 500.00 MLUPS"),
            "{line}"
        );
        // Resumed, then stopped in the first step: no rates, the resume point named.
        let line = throughput_line(cells, &Hold::Resumed(40), (0, 0.3), 1e-4, 2);
        assert!(
            !line.contains("MLUPS") && !line.contains("core-h") && line.contains("step 40"),
            "{line}"
        );
    }
}
