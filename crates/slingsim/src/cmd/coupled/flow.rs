//! The lattice flow of a coupled run with the load as its one moving body, erased over
//! the collision operator (and lattice) behind [`CoupledFlow`], and the tunnel's
//! boundaries (shared with `static`).

use dynamics::BodyState;
use lbm::physics::boundary::{DomainBoundaries, FaceKind, Inlet, Profile, Sponge};
use lbm::{
    Collision, FlowCase, FlowState, ForceTorque, Grid, Lattice, MacroFields, MovingBody, Obstacle,
    Refill,
};

use super::plan::FlowPlan;
use crate::case::lbm_settings::{LbmSettings, RefillName, Sides};
use crate::case::Case;
use crate::cmd::lbm_collision::{with_collision, WithCollision};
use crate::frames::r_gw;
use crate::output::snapshots::{FlowView, Snapshots};

/// The flow of one coupled run, erased over the collision operator (and lattice).
pub(super) trait CoupledFlow {
    /// `steps` flow steps with the body held; `progress` takes the fraction done.
    fn hold(&mut self, steps: u64, progress: &mut dyn FnMut(f64)) -> anyhow::Result<()>;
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
    fn hold(&mut self, steps: u64, progress: &mut dyn FnMut(f64)) -> anyhow::Result<()> {
        let every = (steps / 200).max(1);
        for n in 1..=steps {
            self.case.step()?;
            if n % every == 0 {
                progress(n as f64 / steps as f64);
            }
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

pub(super) fn case_with(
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

/// The body is the flow's only obstacle, number 0 ([`build`]).
pub(super) const BODY_OBSTACLE: usize = 0;
