//! The flow domain and time steps a coupled case implies (the driver's [`StepPlan`]
//! side: the coupling step is the flow step), and the report `check` prints of them.
//!
//! [`StepPlan`]: crate::cmd::driver::StepPlan

use std::time::Instant;

use dynamics::BodyState;
use lbm::physics::geometry::{GridSpec, Pose};
use lbm::physics::units::{memory_bytes, PopulationPrecision, UnitSystem, UnitWarning};
use nalgebra::Vector3;

use super::flow::case_with;
use crate::case::lbm_settings::{CollisionName, LbmSettings, LesName};
use crate::case::{AeroSpec, Case};
use crate::cmd::lbm_collision::lattice_of;
use crate::frames::{q_gw, r_gw};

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
        // τ near ½ is what an LES or the cumulant is for: the warning (which advises
        // one) is for the plain operators only.
        let plain = s.collision != CollisionName::Cumulant && s.closure() == LesName::None;
        for w in &u.warnings {
            if plain || !matches!(w, UnitWarning::TauNearHalf { .. }) {
                out.push(format!("  lbm warning: {w}"));
            }
        }
        // Timing sample: 10 held and 10 moving steps.
        let mut sample = case_with(case, s, self)?;
        let st = case.initial;
        let t0 = Instant::now();
        let k = 10;
        sample.hold(k, &mut |_| {})?;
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
