//! A minimal driver: grid + domain boundaries + obstacles + collision, stepping with
//! the boundary pass, the sponge layers and the divergence check, and returning the
//! per-step force on every obstacle.

use crate::drivers::divergence::DivergenceCheck;
use crate::kernel::collision::Collision;
use crate::kernel::grid::Grid;
use crate::kernel::lattice::{opposite, Lattice};
use crate::kernel::storage::Storage;
use crate::physics::boundary::rules::{self, coords, EvalContext, Rule, RuleKind};
use crate::physics::boundary::{DomainBoundaries, FaceKind, SubstitutionHook};
use crate::physics::forces::{cross, link_momentum, ForceTorque};
use crate::physics::geometry::GridSpec;
use crate::physics::obstacle::Obstacle;
use crate::{CellFlag, LbmError, MacroFields};
use rayon::prelude::*;

/// One sponge cell: linear index, relaxation rate, target velocity before the ramp.
#[derive(Clone, Copy, Debug)]
struct SpongeCell {
    cell: usize,
    sigma: f32,
    target: [f32; 3],
    /// Bit i set when direction i is missing (upstream cell not fluid): its stored
    /// slot then holds the outgoing post-collision population of direction ī.
    missing: u32,
}

/// A flow around obstacles in a box closed by [`DomainBoundaries`].
pub struct FlowCase<L: Lattice, C: Collision, S: Storage = f32> {
    /// The lattice state (flags painted by [`FlowCase::new`]).
    pub grid: Grid<L, S>,
    /// The collision operator.
    pub collision: C,
    /// Divergence detection, run every `check.every` steps.
    pub check: DivergenceCheck,
    boundaries: DomainBoundaries,
    obstacles: Vec<Obstacle>,
    rules: Vec<Rule>,
    /// Per obstacle, indices into `rules` of its links, in link order.
    obstacle_rules: Vec<Vec<usize>>,
    hook: SubstitutionHook,
    sponge: Vec<SpongeCell>,
    /// Per rule, (value, plain bounce-back) of the step in progress; kept between
    /// steps only so that a step allocates nothing (resized with `rules`).
    evaluated: Vec<(f32, f32)>,
}

impl<L: Lattice, C: Collision, S: Storage> FlowCase<L, C, S> {
    /// Paints the face layers and the obstacles' solid cells into `grid`'s flags,
    /// builds the boundary rules and sets every fluid cell to the equilibrium of
    /// ρ = 1 and the (ramped, at step 0) inlet velocity. `spec` must describe the
    /// same grid (its dims); obstacles must have been built on it for lattice `L`.
    pub fn new(
        mut grid: Grid<L, S>,
        spec: &GridSpec,
        collision: C,
        boundaries: DomainBoundaries,
        obstacles: Vec<Obstacle>,
    ) -> Result<Self, LbmError> {
        collision.check_lattice::<L>()?;
        let dims = grid.dims();
        if spec.n != dims {
            return Err(LbmError::InvalidParameter {
                name: "GridSpec.n",
                value: spec.n[0] as f64,
                fix: "build the GridSpec with the same nx, ny, nz as the Grid",
            });
        }
        for a in 0..3 {
            let lo = boundaries.faces[2 * a] == FaceKind::Periodic;
            let hi = boundaries.faces[2 * a + 1] == FaceKind::Periodic;
            if lo != hi {
                return Err(LbmError::InvalidParameter {
                    name: "DomainBoundaries.faces (periodic pair)",
                    value: a as f64,
                    fix: "make both faces of an axis periodic or neither",
                });
            }
            if !lo && dims[a] < 3 {
                return Err(LbmError::InvalidParameter {
                    name: "grid cells along a bounded axis",
                    value: dims[a] as f64,
                    fix: "give a non-periodic axis at least 3 cells (two face layers + fluid)",
                });
            }
        }
        // Paint faces from the lowest priority up so that walls own edges and corners.
        let mut order: Vec<usize> = (0..6).collect();
        order.sort_by_key(|&f| boundaries.faces[f].priority());
        for &f in &order {
            let Some(flag) = boundaries.faces[f].flag() else {
                continue;
            };
            let a = f / 2;
            let layer = if f % 2 == 0 { 0 } else { dims[a] - 1 };
            for cell in 0..grid.cells() {
                let p = coords(dims, cell);
                if p[a] == layer {
                    grid.set_flag(p, flag)?;
                }
            }
        }
        for ob in &obstacles {
            for &c in &ob.solid_cells {
                grid.set_flag(coords(dims, c), CellFlag::SOLID)?;
            }
        }
        let rules = rules::build::<L>(dims, grid.flags(), &boundaries, &obstacles);
        let mut obstacle_rules = vec![Vec::new(); obstacles.len()];
        for (r, rule) in rules.iter().enumerate() {
            if let RuleKind::Bouzidi { obstacle, .. } = rule.kind {
                obstacle_rules[obstacle as usize].push(r);
            }
        }
        // Rules come out sorted by (cell, dir), which is the link order too
        // (link direction k = opposite(dir) is monotone within a cell pair).
        for (o, list) in obstacle_rules.iter_mut().enumerate() {
            list.sort_by_key(|&r| match rules[r].kind {
                RuleKind::Bouzidi { link, .. } => link,
                _ => 0,
            });
            debug_assert!(list.len() <= obstacles[o].links.len());
        }
        let entries: Vec<(usize, u8)> = rules.iter().map(|r| (r.cell, r.dir)).collect();
        let hook = SubstitutionHook::new(dims[0], dims[1], &entries);
        let inlet = boundaries.inlet();
        let free = |p: [usize; 3]| boundaries.inlet_velocity(dims, p.map(|v| v as f32));
        let mut sponge = Vec::new();
        for f in 0..6 {
            let FaceKind::PressureOutlet(sp) = boundaries.faces[f] else {
                continue;
            };
            if sp.width == 0 {
                continue;
            }
            if !(sp.strength > 0.0 && sp.strength <= 1.0) {
                return Err(LbmError::InvalidParameter {
                    name: "Sponge.strength",
                    value: sp.strength as f64,
                    fix: "give a relaxation rate in (0, 1]",
                });
            }
            let a = f / 2;
            for cell in 0..grid.cells() {
                let p = coords(dims, cell);
                let d = if f % 2 == 0 { p[a] } else { dims[a] - 1 - p[a] };
                if d >= 1 && d <= sp.width && grid.flags()[cell].is_fluid() {
                    let x = (sp.width + 1 - d) as f32 / sp.width as f32;
                    let mut missing = 0u32;
                    for i in 1..L::Q {
                        let up = rules::neighbour(dims, p, L::C[i], -1);
                        if !grid.flags()[up].is_fluid() {
                            missing |= 1 << i;
                        }
                    }
                    sponge.push(SpongeCell {
                        cell,
                        sigma: sp.strength * x * x,
                        target: free(p),
                        missing,
                    });
                }
            }
        }
        sponge.sort_by_key(|s| s.cell);
        sponge.dedup_by_key(|s| s.cell);
        let r0 = inlet.map(|(_, i)| i.ramp(0)).unwrap_or(1.0);
        for cell in 0..grid.cells() {
            if grid.flags()[cell].is_fluid() {
                let p = coords(dims, cell);
                grid.set_equilibrium(p, 1.0, free(p).map(|v| v * r0))?;
            }
        }
        // The vector spans of the painted grid, once, here rather than in step 1.
        grid.refresh_rows();
        Ok(FlowCase {
            grid,
            collision,
            check: DivergenceCheck::default(),
            boundaries,
            obstacles,
            rules,
            obstacle_rules,
            hook,
            sponge,
            evaluated: Vec::new(),
        })
    }

    /// The obstacles, in the order given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Mutable access, e.g. to set a body's motion before the next step.
    pub fn obstacles_mut(&mut self) -> &mut [Obstacle] {
        &mut self.obstacles
    }

    /// The domain boundaries.
    pub fn boundaries(&self) -> &DomainBoundaries {
        &self.boundaries
    }

    /// The parts a moving body rewrites between steps (see [`crate::physics::moving_body`]).
    #[allow(clippy::type_complexity)]
    pub(crate) fn moving_parts(
        &mut self,
    ) -> (
        &mut Grid<L, S>,
        &mut Vec<Obstacle>,
        &mut Vec<Rule>,
        &mut Vec<Vec<usize>>,
        &mut SubstitutionHook,
    ) {
        (
            &mut self.grid,
            &mut self.obstacles,
            &mut self.rules,
            &mut self.obstacle_rules,
            &mut self.hook,
        )
    }

    /// Number of boundary rules (missing populations rebuilt per step).
    pub fn rule_count(&self) -> usize {
        self.rules.len()
    }

    /// Number of cells damped by sponge layers.
    pub fn sponge_cells(&self) -> usize {
        self.sponge.len()
    }

    /// One time step; returns the force and torque on each obstacle exchanged in it
    /// (lattice units). Runs the divergence check every `check.every` steps.
    pub fn step(&mut self) -> Result<Vec<ForceTorque>, LbmError> {
        let t = self.grid.steps();
        let inlet = self.boundaries.inlet().map(|(_, i)| i);
        let ramp = inlet.map(|i| i.ramp(t)).unwrap_or(1.0);
        let dims = self.grid.dims();
        let ctx = EvalContext {
            dims,
            ramp,
            obstacles: &self.obstacles,
        };
        let grid = &self.grid;
        // Into the kept buffer: collect_into_vec reuses its allocation (a moving body
        // may have changed the rule count since the last step; it resizes then).
        self.rules
            .par_iter()
            .map(|r| rules::evaluate(r, grid, &ctx))
            .collect_into_vec(&mut self.evaluated);
        let evaluated = &self.evaluated;
        let mut out = Vec::with_capacity(self.obstacles.len());
        for (o, list) in self.obstacle_rules.iter().enumerate() {
            let ob = &self.obstacles[o];
            let mut ft = ForceTorque::default();
            for &r in list {
                let rule = &self.rules[r];
                let RuleKind::Bouzidi { link, .. } = rule.kind else {
                    continue;
                };
                let i = rule.dir as usize;
                let k = opposite(i);
                let w = L::W[i];
                let (value, gbb) = evaluated[r];
                let (arm, uw) = ob.wall_point(&ob.links[link as usize], L::C[k], dims);
                let f = link_momentum(L::C[k], uw, gbb as f64 + w, value as f64 + w);
                let m = cross(arm, f);
                for a in 0..3 {
                    ft.force[a] += f[a];
                    ft.torque[a] += m[a];
                }
            }
            out.push(ft);
        }
        for (v, e) in self.hook.values.iter_mut().zip(evaluated) {
            *v = e.0;
        }
        self.grid.step_with_hook(&self.collision, &self.hook);
        self.apply_sponge(inlet.map(|i| i.ramp(t + 1)).unwrap_or(1.0))?;
        let every = self.check.every.max(1) as u64;
        if self.grid.steps() % every == 0 {
            self.check.validate()?;
            self.check_divergence()?;
        }
        Ok(out)
    }

    /// Runs the divergence check now; a divergence names the remedy that fits this
    /// case's collision operator.
    pub fn check_divergence(&self) -> Result<(), LbmError> {
        self.check.check_for(&self.grid, self.collision.name())
    }

    /// Runs `steps` steps; the per-step forces of every obstacle (outer index: step).
    /// Stops at the first divergence with its step and cell.
    pub fn run(&mut self, steps: u64) -> Result<Vec<Vec<ForceTorque>>, LbmError> {
        let mut hist = Vec::with_capacity(steps as usize);
        for _ in 0..steps {
            hist.push(self.step()?);
        }
        Ok(hist)
    }

    /// Shifted populations g_i = f_i − w_i of a fluid cell as the next collision will
    /// see them: the stored values with the boundary rules applied (the stored slot of
    /// a missing population holds only the plain bounce-back value until the kernel
    /// substitutes it). Lattice units, lattice.rs order.
    pub fn shifted_populations(&self, cell: [usize; 3]) -> Result<Vec<f32>, LbmError> {
        let idx = self.grid.index(cell)?;
        let mut g = Vec::with_capacity(L::Q);
        for i in 0..L::Q {
            g.push(self.grid.shifted_population_at(idx, i)?);
        }
        let inlet = self.boundaries.inlet().map(|(_, i)| i);
        let ctx = EvalContext {
            dims: self.grid.dims(),
            ramp: inlet.map(|i| i.ramp(self.grid.steps())).unwrap_or(1.0),
            obstacles: &self.obstacles,
        };
        let lo = self.rules.partition_point(|r| r.cell < idx);
        for r in self.rules[lo..].iter().take_while(|r| r.cell == idx) {
            g[r.dir as usize] = rules::evaluate(r, &self.grid, &ctx).0;
        }
        Ok(g)
    }

    /// Density and velocity (lattice units, Guo half-force shift included) of a cell,
    /// boundary rules applied (see [`FlowCase::shifted_populations`]).
    pub fn macroscopic(&self, cell: [usize; 3]) -> Result<(f32, [f32; 3]), LbmError> {
        let g = self.shifted_populations(cell)?;
        let mut d = 0.0f32;
        let mut j = [0.0f32; 3];
        for i in 0..L::Q {
            d += g[i];
            for a in 0..3 {
                j[a] += g[i] * L::C[i][a] as f32;
            }
        }
        let h = self.grid.body_force().unwrap_or([0.0; 3]);
        let rho = 1.0 + d;
        Ok((rho, std::array::from_fn(|a| (j[a] + 0.5 * h[a]) / rho)))
    }

    /// ρ and u of every cell with the boundary rules applied: the fields the next
    /// collision sees, next to inlets, outlets, free-slip walls and bodies too.
    pub fn macro_fields(&self) -> MacroFields {
        let mut m = self.grid.macro_fields();
        let dims = self.grid.dims();
        let mut last = usize::MAX;
        for r in &self.rules {
            if r.cell != last {
                last = r.cell;
                // In range by construction (the rules were built on this grid).
                if let Ok((rho, u)) = self.macroscopic(coords(dims, r.cell)) {
                    (m.rho[r.cell], m.u[r.cell]) = (rho, u);
                }
            }
        }
        m
    }

    fn apply_sponge(&mut self, ramp: f32) -> Result<(), LbmError> {
        self.grid.par_rewrite_cells(
            &self.sponge,
            |s| s.cell,
            |s, g| {
                let u = s.target.map(|v| v * ramp);
                let usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                for (i, gi) in g.iter_mut().enumerate() {
                    // A missing direction's slot holds the population of the opposite
                    // direction (halfway bounce-back); relax it towards that equilibrium.
                    let d = if s.missing & (1 << i) != 0 {
                        opposite(i)
                    } else {
                        i
                    };
                    let c = L::C[d];
                    let cu = c[0] as f32 * u[0] + c[1] as f32 * u[1] + c[2] as f32 * u[2];
                    let geq = L::w32(d) * (3.0 * cu + 4.5 * cu * cu - 1.5 * usq);
                    *gi += s.sigma * (geq - *gi);
                }
            },
        )
    }
}
