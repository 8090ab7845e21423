//! Diagnosis runs of the velocity inlet on the README main job's geometry
//! (`cases/conex-25mph-lbm-quick.toml`: the CONEX box 11 cells long, 6 L × 4 L × 4 L,
//! lattice speed 0.1, τ − ½ ≈ 2e-5): divergence and inflow quietness per operator and
//! side kind. Findings: docs/lbm-boundaries.md ("Inlet divergence at LES viscosities").

use lbm::boundary::{DomainBoundaries, FaceKind, Inlet, Profile, Sponge};
use lbm::geometry::{Cuboid, GridSpec, Pose};
use lbm::{
    Bgk, Collision, Cumulant, FlowCase, Grid, Lattice, LbmError, Obstacle, Trt, D3Q19, D3Q27,
};
use nalgebra::{UnitQuaternion, Vector3};
use std::time::Instant;

/// The CONEX box, m (Table 2): L × W × H, narrow side (W × H) forward.
const BOX: [f64; 3] = [0.23368, 0.16764, 0.17145];

/// The quick case's grid: `cells` cells per body length, the domain 6 L × 4 L × 4 L
/// plus the face layers, the box centre 2 L behind the inlet plane and centred across
/// (as `FlowPlan::new` places it).
struct Geometry {
    dims: [usize; 3],
    /// Box centre and half extents, lattice units.
    centre: [f64; 3],
    half: [f64; 3],
}

fn geometry(cells: f64, lengths: [f64; 3]) -> Geometry {
    let dims = std::array::from_fn(|a| (lengths[a] * cells).ceil() as usize + 2);
    let centre = [
        0.5 + 2.0 * cells,
        0.5 * (dims[1] - 1) as f64,
        0.5 * (dims[2] - 1) as f64,
    ];
    let half = std::array::from_fn(|a| 0.5 * BOX[a] / BOX[0] * cells);
    Geometry { dims, centre, half }
}

/// What one run found.
#[derive(Debug)]
struct Outcome {
    result: Result<(), LbmError>,
    steps: u64,
    /// (step, 99th percentile of |ω| in the inflow region, peak |ω| next to the body).
    quiet: Vec<(u64, f64, f64)>,
}

/// Vorticity magnitude on plane `z` (central differences; 0 where a neighbour is not
/// fluid), row-major over (x, y).
fn vorticity_plane(u: &[[f32; 3]], fluid: &[bool], dims: [usize; 3], z: usize) -> Vec<f64> {
    let [nx, ny, _] = dims;
    let idx = |x: usize, y: usize, z: usize| x + nx * (y + ny * z);
    let mut w = vec![0.0; nx * ny];
    for y in 1..ny - 1 {
        for x in 1..nx - 1 {
            let nb = [
                idx(x + 1, y, z),
                idx(x - 1, y, z),
                idx(x, y + 1, z),
                idx(x, y - 1, z),
                idx(x, y, z + 1),
                idx(x, y, z - 1),
            ];
            if !fluid[idx(x, y, z)] || nb.iter().any(|&n| !fluid[n]) {
                continue;
            }
            let d = |a: usize, c: usize| 0.5 * (u[nb[2 * a]][c] - u[nb[2 * a + 1]][c]) as f64;
            let wx = d(1, 2) - d(2, 1);
            let wy = d(2, 0) - d(0, 2);
            let wz = d(0, 1) - d(1, 0);
            w[x + nx * y] = (wx * wx + wy * wy + wz * wz).sqrt();
        }
    }
    w
}

fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let k = ((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1);
    v[k]
}

/// (99th percentile of |ω| over the inflow region, peak |ω| next to the body) on the
/// mid plane. Inflow region: x from three cells behind the inlet plane to one body
/// length before the box, every row except the `wall_rows` next to a no-slip wall
/// (their boundary layer is the wall's, not inflow noise). Next to the body: within
/// two cells of the box.
fn quietness<L: Lattice, C: Collision>(
    case: &FlowCase<L, C>,
    g: &Geometry,
    cells: f64,
    wall_rows: usize,
) -> (f64, f64) {
    let dims = g.dims;
    let m = case.grid.macro_fields();
    let fluid: Vec<bool> = case.grid.flags().iter().map(|f| f.is_fluid()).collect();
    let z = dims[2] / 2;
    let w = vorticity_plane(&m.u, &fluid, dims, z);
    let front = g.centre[0] - g.half[0];
    let (x0, x1) = (3.5, front - cells);
    let mut inflow = Vec::new();
    let mut peak = 0.0f64;
    for y in 1 + wall_rows..dims[1] - 1 - wall_rows {
        for x in 1..dims[0] - 1 {
            let v = w[x + dims[0] * y];
            let (px, py) = (x as f64, y as f64);
            if px >= x0 && px <= x1 {
                inflow.push(v);
            }
            let near = (px - g.centre[0]).abs() <= g.half[0] + 2.0
                && (py - g.centre[1]).abs() <= g.half[1] + 2.0;
            if near {
                peak = peak.max(v);
            }
        }
    }
    (percentile(inflow, 0.99), peak)
}

/// Builds and runs the quick-case flow: uniform inlet `u` along +x ramped over
/// `ramp` steps, sponge outlet, `sides` on ±y and ±z, the box (if `with_body`),
/// `steps` steps checked every 50, quietness measured every `every` steps.
#[allow(clippy::too_many_arguments)]
fn run<L: Lattice, C: Collision>(
    col: C,
    g: &Geometry,
    cells: f64,
    sides: FaceKind,
    u: f32,
    ramp: u64,
    with_body: bool,
    steps: u64,
    every: u64,
) -> Outcome {
    let spec = GridSpec::new(g.dims, 1.0, Vector3::zeros()).unwrap();
    let c = Vector3::from(g.centre);
    let obstacles = if with_body {
        let pose = Pose::new(c, UnitQuaternion::identity()).unwrap();
        let body = Cuboid::new(Vector3::from(g.half), pose).unwrap();
        vec![Obstacle::new::<L>(&spec, &body, &c)]
    } else {
        Vec::new()
    };
    let inlet = Inlet {
        profile: Profile::Uniform([u, 0.0, 0.0]),
        ramp_steps: ramp,
    };
    let b = DomainBoundaries::tunnel(inlet, Sponge::default(), sides, false);
    let grid = Grid::<L>::new(g.dims).unwrap();
    let mut case = FlowCase::new(grid, &spec, col, b, obstacles).unwrap();
    case.check.every = env("INLET_CHECK", 50.0) as u32;
    let wall_rows = if sides == FaceKind::NoSlip { 3 } else { 0 };
    let mut quiet = Vec::new();
    let mut done = 0;
    while done < steps {
        let n = 50.min(steps - done);
        if let Err(e) = case.run(n) {
            return Outcome {
                result: Err(e),
                steps: case.grid.steps(),
                quiet,
            };
        }
        done += n;
        if every > 0 && done % every == 0 && with_body {
            let (p99, peak) = quietness(&case, g, cells, wall_rows);
            quiet.push((done, p99, peak));
        }
    }
    Outcome {
        result: Ok(()),
        steps: done,
        quiet,
    }
}

/// The quick case's lattice viscosity: Re = U L/ν = 1.79e5 (25 mph, L = 0.234 m, ISA
/// air) at U = 0.1 and L = 11 cells.
const NU_QUICK: f64 = 0.1 * 11.0 / 1.79e5;

fn env(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Diagnosis runs (INLET_OP = trt|bgk|cumulant, INLET_CS, INLET_SIDES = free|tunnel,
/// INLET_U, INLET_NU, INLET_STEPS, INLET_RAMP, INLET_BODY).
#[test]
#[ignore]
fn inlet_diagnosis() {
    let cells = env("INLET_CELLS", 11.0);
    let g = geometry(cells, [6.0, 4.0, 4.0]);
    let sides = if std::env::var("INLET_SIDES").as_deref() == Ok("tunnel") {
        FaceKind::NoSlip
    } else {
        FaceKind::FreeSlip
    };
    let u = env("INLET_U", 0.1) as f32;
    let nu = env("INLET_NU", NU_QUICK);
    let cs = env("INLET_CS", 0.2);
    let steps = env("INLET_STEPS", 1100.0) as u64;
    let ramp = env("INLET_RAMP", 526.0) as u64;
    let body = env("INLET_BODY", 1.0) > 0.0;
    let every = env("INLET_EVERY", 250.0) as u64;
    let t0 = Instant::now();
    let op = std::env::var("INLET_OP").unwrap_or_else(|_| "trt".into());
    let o = match op.as_str() {
        "bgk" => {
            let mut c = Bgk::from_viscosity(nu).unwrap();
            if cs > 0.0 {
                c = c.with_smagorinsky(cs).unwrap();
            }
            run::<D3Q19, _>(c, &g, cells, sides, u, ramp, body, steps, every)
        }
        "cumulant" => run::<D3Q27, _>(
            Cumulant::les_from_viscosity(nu).unwrap(),
            &g,
            cells,
            sides,
            u,
            ramp,
            body,
            steps,
            every,
        ),
        _ => {
            let mut c = Trt::from_viscosity(nu).unwrap();
            if cs > 0.0 {
                c = c.with_smagorinsky(cs).unwrap();
            }
            run::<D3Q19, _>(c, &g, cells, sides, u, ramp, body, steps, every)
        }
    };
    println!(
        "{op} cs {cs} {sides:?} u {u} nu {nu:.3e} dims {:?}: {:?} after {} steps, {:.1} s",
        g.dims,
        o.result,
        o.steps,
        t0.elapsed().as_secs_f64()
    );
    for (s, p, k) in &o.quiet {
        println!(
            "  step {s}: inflow p99 |w| {p:.3e}, body peak {k:.3e}, ratio {:.4}",
            p / k
        );
    }
}
