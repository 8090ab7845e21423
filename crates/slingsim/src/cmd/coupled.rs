//! The two-way coupled run (`aero.model = "lbm"`): the lattice Boltzmann flow around
//! the moving load gives, once per flow step, the frozen aerodynamic wrench; gravity
//! and the sling are the live family; the dynamics sub-cycles inside the flow step.
//!
//! Frames: the lattice frame G is W turned by 180° about y_W ([`crate::frames`]).
//!
//! Time: the flow step dt_f = u_lat dx/U comes from the unit system; the dynamics step
//! is dt_f/n with n the smallest whole number keeping it ≤ `integrator.dt /
//! integrator.substeps` (the case's own stable dynamics step). The body is first held
//! at its initial state for `hold_time` while the wake develops (the inlet ramps up
//! over `ramp_time`); t = 0 of the history is the release, where the integrator (and
//! an Adams–Bashforth history) starts.
//!
//! The flow is the time loop's aerodynamic model, [`CoupledAero`], driven by the same
//! loop as the quasi-steady runs ([`super::driver`]); its checkpoints add the flow
//! (docs/checkpoint.md, sections `coupled` and `flow.*`) and `run --resume` continues
//! from one, skipping the hold.

use std::time::Instant;

use dynamics::{BodyState, ForceModel, FrozenWrenches, Wrench};
use lbm::boundary::{DomainBoundaries, FaceKind, Inlet, Profile, Sponge};
use lbm::geometry::{GridSpec, Pose};
use lbm::units::{memory_bytes, PopulationPrecision, UnitSystem};
use lbm::{
    Collision, FlowCase, FlowShape, FlowState, ForceTorque, Grid, Lattice, MacroFields, MovingBody,
    Obstacle, Refill, Storage,
};
use nalgebra::Vector3;

use super::driver::{drive, AeroModel, StepPlan};
use super::lbm_collision::{lattice_of, with_collision, WithCollision};
use super::loop_state::{CoupledCarry, CoupledResume, CoupledView, COUPLED_SECTIONS_VERSION};
use super::simulate::{Outcome, Resume, RowSink, SimOptions};
use crate::case::lbm_settings::{LbmSettings, RefillName, Sides};
use crate::case::{AeroSpec, Case};
use crate::frames::{q_gw, r_gw};
use crate::output::snapshots::{FlowView, Snapshots};

/// The flow domain and time steps a coupled case implies.
#[derive(Debug, Clone)]
pub struct FlowPlan {
    /// Lattice units (reference length: the body length).
    pub units: UnitSystem,
    /// Lattice nodes (face layers included) and their placement in G.
    pub spec: GridSpec,
    /// Flow steps with the body held, before the release.
    pub hold_steps: u64,
    /// Inlet ramp, flow steps.
    pub ramp_steps: u64,
    /// Flow (coupling) steps after the release.
    pub run_steps: u64,
    /// Dynamics sub-steps per flow step.
    pub substeps: u32,
    /// Population and flag memory, bytes.
    pub memory_bytes: u64,
}

impl FlowPlan {
    /// Derives the domain and steps from the case (its rest CG fixes the domain).
    pub fn new(case: &Case, s: &LbmSettings) -> anyhow::Result<Self> {
        let l = case.geometry.length();
        let nu = case.air.mu / case.air.rho;
        let units = UnitSystem::from_physical(
            l,
            s.cells_per_length,
            case.air.speed,
            nu,
            case.air.rho,
            s.lattice_speed,
        )
        .map_err(|e| anyhow::anyhow!("aero (lbm units): {e}"))?;
        let dx = units.dx;
        // Fluid nodes plus the two face layers per axis.
        let n: [usize; 3] =
            std::array::from_fn(|a| (s.domain_lengths[a] * l / dx).ceil() as usize + 2);
        let c_g = r_gw() * case.rest.position_world;
        // Node i sits at origin + i·dx; the inlet plane is halfway between nodes 0 and 1.
        let origin = Vector3::new(
            c_g.x - s.upstream_lengths * l - 0.5 * dx,
            c_g.y - 0.5 * (n[1] - 1) as f64 * dx,
            c_g.z - 0.5 * (n[2] - 1) as f64 * dx,
        );
        let spec = GridSpec::new(n, dx, origin)?;
        let dt = units.dt;
        let hold_steps = (s.hold_time / dt).round() as u64;
        let ramp_steps = (s.ramp_time.unwrap_or(0.5 * s.hold_time) / dt).round() as u64;
        let run_steps = (case.file.run.duration / dt).ceil() as u64;
        let h_max = case.step.substep_dt();
        let substeps = ((dt / h_max).ceil() as u32).max(1);
        let cells = spec.cells() as u64;
        Ok(FlowPlan {
            memory_bytes: memory_bytes(cells, lattice_of(s).1, PopulationPrecision::Fp32),
            units,
            spec,
            hold_steps,
            ramp_steps,
            run_steps,
            substeps,
        })
    }

    /// Pose of the body's lattice shape (its origin: the box centre or the STL origin)
    /// in G and the CG in G (m) for a dynamics state.
    pub(crate) fn pose(&self, case: &Case, st: &BodyState) -> (Pose, Vector3<f64>) {
        let centre_w = st.point_world(&case.geometry.origin_from_cg());
        let att = q_gw() * st.attitude;
        let pose = Pose {
            position: r_gw() * centre_w,
            attitude: att,
        };
        (pose, r_gw() * st.position_world)
    }

    /// The lines `check` prints for a coupled case, with a measured cost estimate
    /// (a few flow steps on the real grid, body held and moving).
    pub fn report(&self, case: &Case, s: &LbmSettings) -> anyhow::Result<Vec<String>> {
        let u = &self.units;
        let n = self.spec.n;
        let mut out = vec![
            format!(
                "  lbm: {} × {} × {} = {} cells ({}, f32), {:.1} MiB; dx = {:.4e} m ({} cells per body length)",
                n[0], n[1], n[2], self.spec.cells(), lattice_of(s).0, self.memory_bytes as f64 / 1048576.0, u.dx, s.cells_per_length
            ),
            format!(
                "  lbm: lattice speed {} (Mach {:.3}), τ = {:.5} (ν_lat = {:.3e}, Re = {:.0}){}",
                u.lattice_speed,
                u.mach_lattice,
                u.tau,
                u.nu_lattice,
                u.reynolds,
                s.describe_closure()
            ),
            format!(
                "  lbm: flow dt = {:.4e} s, {} hold + {} run steps, {} dynamics sub-steps per flow step (h = {:.3e} s)",
                u.dt, self.hold_steps, self.run_steps, self.substeps, u.dt / f64::from(self.substeps)
            ),
        ];
        for w in &u.warnings {
            out.push(format!("  lbm warning: {w}"));
        }
        // Timing sample: 10 held and 10 moving steps.
        let mut sample = case_with(case, s, self)?;
        let st = case.initial;
        let t0 = Instant::now();
        let k = 10;
        sample.hold(k)?;
        let held = t0.elapsed().as_secs_f64() / k as f64;
        let t1 = Instant::now();
        let mut moved = st;
        for _ in 0..k {
            moved.position_world.x -= 0.05 * self.units.dx;
            sample.moving_step(case, self, &moved)?;
        }
        let moving = t1.elapsed().as_secs_f64() / k as f64;
        let total = held * self.hold_steps as f64 + moving * self.run_steps as f64;
        out.push(format!(
            "  lbm cost: {:.2} ms per step held, {:.2} ms moving ({:+.0} %), {:.1} MLUPS; estimated {:.0} s wall ({:.2} core-h per simulated second on {} threads)",
            held * 1e3,
            moving * 1e3,
            100.0 * (moving / held - 1.0),
            self.spec.cells() as f64 / moving / 1e6,
            total,
            moving * (1.0 / self.units.dt) * rayon::current_num_threads() as f64 / 3600.0,
            rayon::current_num_threads()
        ));
        // Checkpoint size: the sections as a checkpoint of this flow writes them; the
        // body's voxelisation (JSON) is the sample's, the series those of the run's end.
        let pops = sample.populations().len() as u64 * 4;
        let state = serde_json::to_vec(&sample.save_state()).map_or(0, |v| v.len()) as u64;
        let series = 24 * (self.run_steps + 1);
        let bytes = pops + self.spec.cells() as u64 + state + series;
        let every = case.file.run.checkpoint_stride(self.units.dt);
        let cadence = if every > 0 {
            format!(
                "every {every} flow steps ({:.4} s simulated) and at the end",
                every as f64 * self.units.dt
            )
        } else {
            "none (run.checkpoint_every = 0: the run cannot be resumed)".into()
        };
        out.push(format!(
            "  checkpoint: ~{:.1} MiB per file on disk (populations {:.1} MiB, flags and body {:.2} MiB, series {:.2} MiB at the end), two files kept; {cadence}",
            bytes as f64 / 1048576.0,
            pops as f64 / 1048576.0,
            (self.spec.cells() as u64 + state) as f64 / 1048576.0,
            series as f64 / 1048576.0
        ));
        Ok(out)
    }
}

/// The flow of one coupled run, erased over the collision operator (and lattice).
trait CoupledFlow {
    fn hold(&mut self, steps: u64) -> anyhow::Result<()>;
    /// One flow step with the body at `st`; lattice force of the step (G, about CG).
    fn moving_step(
        &mut self,
        case: &Case,
        plan: &FlowPlan,
        st: &BodyState,
    ) -> anyhow::Result<ForceTorque>;
    /// Writes the flow snapshot of `step_time` (flow step after the release, time in
    /// s), the body at `st`.
    fn snapshot(
        &self,
        case: &Case,
        plan: &FlowPlan,
        st: &BodyState,
        step_time: (u64, f64),
        out: &mut Snapshots,
    ) -> anyhow::Result<()>;
    /// The divergence check now (read-only), so a checkpoint never holds a flow the
    /// periodic check would only catch later.
    fn check(&self) -> anyhow::Result<()>;
    /// The flow's mutable state besides populations and flags (lbm `FlowState`).
    fn save_state(&mut self) -> FlowState;
    /// Raw population storage.
    fn populations(&self) -> &[f32];
    /// Cell flags as bytes.
    fn flag_bytes(&self) -> Vec<u8>;
    /// Puts back a saved state into this flow, built again from the same case.
    fn restore(
        &mut self,
        state: &FlowState,
        populations: &[f32],
        flags: &[u8],
    ) -> anyhow::Result<()>;
}

struct Flow<L: Lattice, C: Collision> {
    case: FlowCase<L, C>,
    body: MovingBody,
}

impl<L: Lattice, C: Collision> CoupledFlow for Flow<L, C> {
    fn hold(&mut self, steps: u64) -> anyhow::Result<()> {
        for _ in 0..steps {
            self.case.step()?;
        }
        Ok(())
    }

    fn moving_step(
        &mut self,
        case: &Case,
        plan: &FlowPlan,
        st: &BodyState,
    ) -> anyhow::Result<ForceTorque> {
        let (pose, cg) = plan.pose(case, st);
        let v = r_gw() * st.velocity_world();
        let w = r_gw() * st.omega_world();
        self.body
            .set_state(&mut self.case, pose, cg, v, w, plan.units.dt)?;
        Ok(self.body.step(&mut self.case)?)
    }

    fn snapshot(
        &self,
        case: &Case,
        plan: &FlowPlan,
        st: &BodyState,
        (step, t): (u64, f64),
        out: &mut Snapshots,
    ) -> anyhow::Result<()> {
        let (pose, cg) = plan.pose(case, st);
        let surface = case.geometry.lattice_surface(pose, plan.spec.dx)?;
        let fluid: Vec<bool> = self
            .case
            .grid
            .flags()
            .iter()
            .map(|f| f.is_fluid())
            .collect();
        // FlowCase's own ρ, u: with the boundary rules applied, which the grid's raw
        // values beside the inlet, outlet and body are not.
        let mut fields = MacroFields {
            rho: vec![1.0; fluid.len()],
            u: vec![[0.0; 3]; fluid.len()],
        };
        for (idx, _) in fluid.iter().enumerate().filter(|f| *f.1) {
            (fields.rho[idx], fields.u[idx]) = self.case.macroscopic(plan.spec.coords(idx))?;
        }
        let view = FlowView {
            spec: &plan.spec,
            units: &plan.units,
            fields: &fields,
            fluid: &fluid,
            surface: &surface,
            cg,
            rho_speed: (case.air.rho, case.air.speed),
        };
        out.write(step, t, &view)
    }

    fn check(&self) -> anyhow::Result<()> {
        Ok(self.case.check_divergence()?)
    }

    fn save_state(&mut self) -> FlowState {
        self.case.save_state(&[&self.body])
    }

    fn populations(&self) -> &[f32] {
        self.case.raw_populations()
    }

    fn flag_bytes(&self) -> Vec<u8> {
        self.case.flag_bytes()
    }

    fn restore(
        &mut self,
        state: &FlowState,
        populations: &[f32],
        flags: &[u8],
    ) -> anyhow::Result<()> {
        Ok(self
            .case
            .restore_state(state, populations, flags, &mut [&mut self.body])?)
    }
}

/// The tunnel of the settings: uniform inlet of `lattice_speed` along +x_G ramped over
/// `ramp_steps`, sponge outlet, no-slip or free-slip sides (shared with `static`).
pub(crate) fn domain_boundaries(
    s: &LbmSettings,
    lattice_speed: f64,
    ramp_steps: u64,
) -> DomainBoundaries {
    let inlet = Inlet {
        profile: Profile::Uniform([lattice_speed as f32, 0.0, 0.0]),
        ramp_steps,
    };
    let sides = match s.sides {
        Sides::Tunnel => FaceKind::NoSlip,
        Sides::FreeField => FaceKind::FreeSlip,
    };
    let sponge = Sponge {
        width: s.sponge_cells,
        ..Sponge::default()
    };
    DomainBoundaries::tunnel(inlet, sponge, sides, false)
}

fn build<L: Lattice, C: Collision + 'static>(
    case: &Case,
    s: &LbmSettings,
    plan: &FlowPlan,
    col: C,
) -> anyhow::Result<Box<dyn CoupledFlow>> {
    let (pose, cg) = plan.pose(case, &case.initial);
    let shape = case.geometry.lattice_shape(pose)?;
    let ob = Obstacle::new::<L>(&plan.spec, &*shape, &cg);
    let bounds = domain_boundaries(s, plan.units.lattice_speed, plan.ramp_steps);
    let grid = Grid::<L>::new(plan.spec.n)?;
    let flow = FlowCase::new(grid, &plan.spec, col, bounds, vec![ob])?;
    let refill = match s.refill {
        RefillName::Equilibrium => Refill::Equilibrium,
        RefillName::Extrapolated => Refill::ExtrapolatedNonEquilibrium,
    };
    let body = MovingBody::new(plan.spec, shape, BODY_OBSTACLE, cg, refill);
    Ok(Box::new(Flow { case: flow, body }))
}

fn case_with(
    case: &Case,
    s: &LbmSettings,
    plan: &FlowPlan,
) -> anyhow::Result<Box<dyn CoupledFlow>> {
    /// [`build`] with the case's operator.
    struct Build<'a> {
        case: &'a Case,
        s: &'a LbmSettings,
        plan: &'a FlowPlan,
    }
    impl WithCollision for Build<'_> {
        type Output = Box<dyn CoupledFlow>;
        fn call<L: Lattice, C: Collision + 'static>(
            self,
            collision: C,
        ) -> anyhow::Result<Self::Output> {
            build::<L, C>(self.case, self.s, self.plan, collision)
        }
    }
    with_collision(s, plan.units.nu_lattice, Build { case, s, plan })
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

/// The coupling step (the flow step, s) and the number of coupling steps of a coupled
/// case; `None` for a quasi-steady case (whose step is `integrator.dt`).
pub fn coupling_steps(case: &Case) -> anyhow::Result<Option<(f64, u64)>> {
    match &case.file.aero {
        AeroSpec::Lbm(s) => {
            let plan = FlowPlan::new(case, s)?;
            Ok(Some((plan.units.dt, plan.run_steps)))
        }
        _ => Ok(None),
    }
}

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

    fn start(&mut self) -> Result<(), String> {
        let steps = self.plan.hold_steps;
        let th = Instant::now();
        let held = self.flow.hold(steps);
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

/// Refuses the coupled sections of a checkpoint written for another flow grid, time
/// step or sub-stepping (a different build's flow plan), or another section version.
pub fn check_coupled_carry(c: &CoupledCarry, plan: &FlowPlan) -> anyhow::Result<()> {
    if c.version != COUPLED_SECTIONS_VERSION {
        anyhow::bail!(
            "the checkpoint's coupled sections are version {}, this build reads {COUPLED_SECTIONS_VERSION}: resume with the slingsim that wrote it, or restart the run",
            c.version
        );
    }
    if c.cells != plan.spec.n
        || c.dt_flow.to_bits() != plan.units.dt.to_bits()
        || c.substeps != plan.substeps
    {
        anyhow::bail!(
            "the checkpoint's flow is a {:?} grid with flow dt = {:e} s and {} sub-steps, this case gives {:?}, {:e} s and {}: it was written for another grid; restart the run",
            c.cells, c.dt_flow, c.substeps, plan.spec.n, plan.units.dt, plan.substeps
        );
    }
    Ok(())
}

/// The body is the flow's only obstacle, number 0 ([`build`]).
const BODY_OBSTACLE: usize = 0;

/// Refuses a checkpoint's `flow.state` that does not fit the flow this case builds
/// (lattice of its collision, f32 storage, the plan's grid, one moving body), naming
/// the mismatch; checkable before the flow is built or any output is touched.
pub fn check_flow_state(state: &FlowState, plan: &FlowPlan, s: &LbmSettings) -> anyhow::Result<()> {
    let (lattice, q) = lattice_of(s);
    state.check_fits(&FlowShape {
        lattice,
        q,
        storage: <f32 as Storage>::NAME,
        dims: plan.spec.n,
        obstacles: 1,
        bodies: &[BODY_OBSTACLE],
    })?;
    Ok(())
}

/// Runs a coupled case through the time loop ([`drive`]): hold, release, the coupled
/// steps (or, with `resume`, the steps from a checkpoint); history rows and
/// checkpoints to `sink`, the flow's throughput in the log.
pub fn simulate_coupled(
    case: &Case,
    s: &LbmSettings,
    sink: &mut dyn RowSink,
    opts: &SimOptions,
    progress: &mut dyn FnMut(f64),
    resume: Option<Resume>,
) -> anyhow::Result<Outcome> {
    let started = Instant::now();
    let mut aero = CoupledAero::new(case, s, sink.output_dir())?;
    let plan = aero.flow_plan();
    tracing::info!(
        cells = plan.spec.cells(),
        dt_flow = plan.units.dt,
        hold_steps = plan.hold_steps,
        run_steps = opts
            .max_steps
            .map_or(plan.run_steps, |m| m.min(plan.run_steps)),
        substeps = plan.substeps,
        "coupled lbm run"
    );
    drive(case, &mut aero, sink, opts, progress, resume, started)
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
