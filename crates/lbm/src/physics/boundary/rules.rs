//! The per-link boundary rules of a domain with obstacles: built once from the cell
//! flags, evaluated before every step from the stored (pre-step) populations.

use super::kinds::{DomainBoundaries, FaceKind, FREE_SLIP, INLET, OUTLET};
use crate::kernel::flags::CellFlag;
use crate::kernel::grid::Grid;
use crate::kernel::lattice::{opposite, Lattice};
use crate::kernel::storage::Storage;
use crate::physics::obstacle::Obstacle;
use std::collections::HashMap;

/// How one missing population is rebuilt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum RuleKind {
    /// Moving-wall bounce-back with the free-stream inlet velocity `u` (before the
    /// ramp; [`DomainBoundaries::inlet_velocity`] at the link midpoint).
    Inlet { u: [f32; 3] },
    /// Equilibrium at ρ = 1 with the velocity of cell `interior`.
    Outlet { interior: usize },
    /// Specular reflection: the population `source_dir` stored at cell `source`
    /// (that cell's bounce-back slot, holding the post-collision value that left
    /// towards the wall).
    FreeSlip { source: usize, source_dir: u8 },
    /// Bouzidi linear interpolated bounce-back for link `link` of obstacle
    /// `obstacle`; `far` is the second fluid node x_f + c_i (None: halfway fallback).
    Bouzidi {
        obstacle: u32,
        link: u32,
        far: Option<usize>,
    },
}

/// One missing population: direction `dir` (pointing into the fluid) of fluid cell
/// `cell` (linear index).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rule {
    pub cell: usize,
    pub dir: u8,
    pub kind: RuleKind,
}

/// Linear index of the periodic neighbour of `p` at offset `s`·`c`.
pub(crate) fn neighbour(dims: [usize; 3], p: [usize; 3], c: [i32; 3], s: i32) -> usize {
    let w =
        |v: usize, d: i32, n: usize| ((v as i64 + (s * d) as i64).rem_euclid(n as i64)) as usize;
    let x = w(p[0], c[0], dims[0]);
    let y = w(p[1], c[1], dims[1]);
    let z = w(p[2], c[2], dims[2]);
    x + dims[0] * (y + dims[1] * z)
}

pub(crate) fn coords(dims: [usize; 3], cell: usize) -> [usize; 3] {
    let r = cell / dims[0];
    [cell % dims[0], r % dims[1], r / dims[1]]
}

/// Which faces (index 0…5) cell `s` lies on, for the axes where `c` is non-zero.
fn faces_of(dims: [usize; 3], b: &DomainBoundaries, s: [usize; 3], c: [i32; 3]) -> Vec<usize> {
    let mut out = Vec::new();
    for a in 0..3 {
        if c[a] == 0 || dims[a] < 3 {
            continue;
        }
        if s[a] == 0 && b.faces[2 * a] != FaceKind::Periodic {
            out.push(2 * a);
        }
        if s[a] == dims[a] - 1 && b.faces[2 * a + 1] != FaceKind::Periodic {
            out.push(2 * a + 1);
        }
    }
    out
}

/// Inward unit normal of face `f`.
pub(crate) fn inward_normal(f: usize) -> [i32; 3] {
    let mut n = [0; 3];
    n[f / 2] = if f % 2 == 0 { 1 } else { -1 };
    n
}

fn find_dir<L: Lattice>(c: [i32; 3]) -> Option<usize> {
    L::C.iter().position(|&d| d == c)
}

/// Every rule of the grid, sorted by (cell, direction). Links into `SOLID` cells
/// that belong to no obstacle keep the kernel's halfway bounce-back (no rule).
pub(crate) fn build<L: Lattice>(
    dims: [usize; 3],
    flags: &[CellFlag],
    b: &DomainBoundaries,
    obstacles: &[Obstacle],
) -> Vec<Rule> {
    let mut body: HashMap<(usize, u8), (u32, u32)> = HashMap::new();
    for (o, ob) in obstacles.iter().enumerate() {
        for (l, link) in ob.links.iter().enumerate() {
            body.insert((link.fluid_cell, link.direction), (o as u32, l as u32));
        }
    }
    let fluid = |i: usize| flags[i].is_fluid();
    let mut rules = Vec::new();
    for cell in 0..flags.len() {
        if !fluid(cell) {
            continue;
        }
        let p = coords(dims, cell);
        for i in 1..L::Q {
            let ci = L::C[i];
            let s = neighbour(dims, p, ci, -1);
            if fluid(s) {
                continue;
            }
            let k = opposite(i) as u8;
            let kind = if let Some(&(obstacle, link)) = body.get(&(cell, k)) {
                let far = neighbour(dims, p, ci, 1);
                Some(RuleKind::Bouzidi {
                    obstacle,
                    link,
                    far: fluid(far).then_some(far),
                })
            } else {
                let sp = coords(dims, s);
                let faces = faces_of(dims, b, sp, ci);
                let inlet = || {
                    faces
                        .iter()
                        .find(|&&f| matches!(b.faces[f], FaceKind::VelocityInlet(_)))
                        .map(|_| {
                            let mid = std::array::from_fn(|a| p[a] as f32 - 0.5 * ci[a] as f32);
                            RuleKind::Inlet {
                                u: b.inlet_velocity(dims, mid),
                            }
                        })
                };
                let outlet = || {
                    faces
                        .iter()
                        .find(|&&f| matches!(b.faces[f], FaceKind::PressureOutlet(_)))
                        .map(|&f| {
                            let inner = neighbour(dims, p, inward_normal(f), 1);
                            RuleKind::Outlet {
                                interior: if fluid(inner) { inner } else { cell },
                            }
                        })
                };
                match flags[s] {
                    f if f == INLET => inlet(),
                    f if f == OUTLET => outlet(),
                    f if f == FREE_SLIP => {
                        let mut cj = ci;
                        let mut ct = ci;
                        for &f in &faces {
                            if b.faces[f] == FaceKind::FreeSlip {
                                cj[f / 2] = -ci[f / 2];
                                ct[f / 2] = 0;
                            }
                        }
                        let y = neighbour(dims, p, ct, -1);
                        let reflected = match find_dir::<L>(cj) {
                            Some(j) if j != opposite(i) && fluid(y) => {
                                let yp = coords(dims, y);
                                let wall = neighbour(dims, yp, cj, 1);
                                (!fluid(wall)).then_some(RuleKind::FreeSlip {
                                    source: y,
                                    source_dir: opposite(j) as u8,
                                })
                            }
                            _ => None,
                        };
                        // A link through the edge where a free-slip wall meets an inlet
                        // or outlet: its mirror image comes through that face, so it
                        // takes that face's rule (bounce-back would lose its flux).
                        reflected.or_else(inlet).or_else(outlet)
                    }
                    _ => None,
                }
            };
            if let Some(kind) = kind {
                rules.push(Rule {
                    cell,
                    dir: i as u8,
                    kind,
                });
            }
        }
    }
    rules
}

/// What a rule evaluation needs besides the grid.
pub(crate) struct EvalContext<'a> {
    pub dims: [usize; 3],
    pub ramp: f32,
    pub obstacles: &'a [Obstacle],
}

/// Shifted population, 0 for an index outside the grid (impossible by construction).
#[inline]
fn g<L: Lattice, S: Storage>(grid: &Grid<L, S>, cell: usize, i: usize) -> f32 {
    grid.shifted_population_at(cell, i).unwrap_or(0.0)
}

/// Density and velocity of a cell from its stored populations (lattice units).
pub(crate) fn cell_rho_u<L: Lattice, S: Storage>(
    grid: &Grid<L, S>,
    cell: usize,
) -> (f32, [f32; 3]) {
    // One coordinate computation for all Q loads (this runs for every outlet link).
    let Ok(f) = grid.shifted_populations(coords(grid.dims(), cell)) else {
        return (1.0, [0.0; 3]);
    };
    let mut d = 0.0f32;
    let mut j = [0.0f32; 3];
    for i in 0..L::Q {
        let v = f[i];
        d += v;
        for a in 0..3 {
            j[a] += v * L::C[i][a] as f32;
        }
    }
    let rho = 1.0 + d;
    (rho, j.map(|v| v / rho))
}

#[inline]
fn dot(c: [i32; 3], u: [f32; 3]) -> f32 {
    c[0] as f32 * u[0] + c[1] as f32 * u[1] + c[2] as f32 * u[2]
}

/// The replacement shifted population of `rule` and the bounce-back value it started
/// from (the stored g_i, i.e. f*_ī − w of the same cell one step before).
pub(crate) fn evaluate<L: Lattice, S: Storage>(
    rule: &Rule,
    grid: &Grid<L, S>,
    ctx: &EvalContext<'_>,
) -> (f32, f32) {
    let i = rule.dir as usize;
    let w = L::w32(i);
    let ci = L::C[i];
    let gbb = g(grid, rule.cell, i);
    let value = match rule.kind {
        RuleKind::Inlet { u } => gbb + 6.0 * w * dot(ci, u.map(|v| v * ctx.ramp)),
        RuleKind::Outlet { interior } => {
            let (_, u) = cell_rho_u(grid, interior);
            let cu = dot(ci, u);
            let usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            // Equilibrium of ρ = 1 and the interior velocity: no non-equilibrium part
            // is carried back in, which keeps it stable at τ → ½ (anti-bounce-back
            // −g_bb + 2w(4.5(c·u)² − 1.5u²) diverged in the corners of the LES
            // tunnel); the sponge in front of it removes what would reflect.
            w * (3.0 * cu + 4.5 * cu * cu - 1.5 * usq)
        }
        RuleKind::FreeSlip { source, source_dir } => g(grid, source, source_dir as usize),
        RuleKind::Bouzidi {
            obstacle,
            link,
            far,
        } => {
            let ob = &ctx.obstacles[obstacle as usize];
            let l = &ob.links[link as usize];
            let k = opposite(i);
            let (_, uw) = ob.wall_point(l, L::C[k], ctx.dims);
            let term = 6.0 * w * dot(ci, uw.map(|v| v as f32));
            let q = l.q as f32;
            match far {
                None => gbb + term,
                Some(_) if q < 0.5 => {
                    2.0 * q * gbb + (1.0 - 2.0 * q) * g(grid, rule.cell, k) + term
                }
                Some(far) => {
                    let inv = 1.0 / (2.0 * q);
                    inv * gbb + (2.0 * q - 1.0) * inv * g(grid, far, i) + inv * term
                }
            }
        }
    };
    (value, gbb)
}
