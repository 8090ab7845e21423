//! Diagnosis runs of the velocity inlet on the README main job's geometry
//! (`cases/conex-25mph-lbm-quick.toml`: the CONEX box 11 cells long, 6 L × 4 L × 4 L,
//! lattice speed 0.1, τ − ½ ≈ 2e-5): divergence and inflow quietness per operator and
//! side kind. Findings: docs/lbm-boundaries.md ("Inlet divergence at LES viscosities").

use lbm::kernel::collision::{GradientClosure, GradientModel};
use lbm::physics::boundary::{DomainBoundaries, FaceKind, Inlet, Profile, Sponge};
use lbm::physics::geometry::{Cuboid, GridSpec, Pose};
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
    /// At the end: largest |u| over the fluid, and the smallest and largest ρ.
    umax: f64,
    rho_range: (f64, f64),
    /// At the end, over the core (three cells or more from every face, ahead of the
    /// sponge): largest |u − U|/U and |ρ − 1|.
    core: (f64, f64),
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
    let m = case.macro_fields();
    let fluid: Vec<bool> = case.grid.flags().iter().map(|f| f.is_fluid()).collect();
    let z = dims[2] / 2;
    let w = vorticity_plane(&m.u, &fluid, dims, z);
    let front = g.centre[0] - g.half[0];
    let (x0, x1) = (env("INLET_X0", 3.5), env("INLET_X1", front - cells));
    let mut inflow = Vec::new();
    let mut peak = 0.0f64;
    for y in 1 + wall_rows..dims[1] - 1 - wall_rows {
        for x in 1..dims[0] - 1 {
            let v = w[x + dims[0] * y];
            let (px, py) = (x as f64, y as f64);
            if px >= x0 && px <= x1 {
                if std::env::var("INLET_DUMP").is_ok() && v > 5e-3 {
                    println!("    dump x {x} y {y} |w| {v:.3e}");
                }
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
                umax: f64::NAN,
                rho_range: (f64::NAN, f64::NAN),
                core: (f64::NAN, f64::NAN),
            };
        }
        done += n;
        if every > 0 && done % every == 0 && with_body {
            let (p99, peak) = quietness(&case, g, cells, wall_rows);
            quiet.push((done, p99, peak));
        }
    }
    let m = case.macro_fields();
    let fluid = case.grid.flags().iter().map(|f| f.is_fluid());
    let [nx, ny, nz] = g.dims;
    let in_core = |i: usize| {
        let (x, y, z) = (i % nx, (i / nx) % ny, i / (nx * ny));
        let inside = |v: usize, n: usize| v >= 3 && v + 4 <= n;
        inside(x, nx - Sponge::default().width) && inside(y, ny) && inside(z, nz)
    };
    let (mut umax, mut lo, mut hi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    let mut core = (0.0f64, 0.0f64);
    for (i, ((v, &r), fl)) in m.u.iter().zip(&m.rho).zip(fluid).enumerate() {
        if fl {
            let v = v.map(|c| c as f64);
            umax = umax.max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
            lo = lo.min(r as f64);
            hi = hi.max(r as f64);
            if in_core(i) {
                let du = [v[0] - u as f64, v[1], v[2]];
                let du = (du[0] * du[0] + du[1] * du[1] + du[2] * du[2]).sqrt() / u as f64;
                core = (core.0.max(du), core.1.max((r as f64 - 1.0).abs()));
            }
        }
    }
    Outcome {
        result: Ok(()),
        steps: done,
        quiet,
        umax,
        rho_range: (lo, hi),
        core,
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
/// INLET_U, INLET_NU, INLET_STEPS, INLET_RAMP, INLET_BODY; INLET_X0 and INLET_X1 move
/// the inflow region, INLET_DUMP prints its cells with |ω| > 5e-3).
#[test]
#[ignore]
fn inlet_diagnosis() {
    let cells = env("INLET_CELLS", 11.0);
    let dom: Vec<f64> = std::env::var("INLET_DOMAIN")
        .unwrap_or_else(|_| "6,4,4".into())
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let g = geometry(cells, [dom[0], dom[1], dom[2]]);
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
        "wale" | "vreman" => {
            let m = if op == "wale" {
                GradientModel::Wale
            } else {
                GradientModel::Vreman
            };
            let c = Trt::from_viscosity(nu)
                .unwrap()
                .with_gradient_closure(GradientClosure::new(m, cs).unwrap());
            run::<D3Q19, _>(c, &g, cells, sides, u, ramp, body, steps, every)
        }
        _ => {
            let mut c = Trt::from_viscosity(nu).unwrap();
            if cs > 0.0 {
                c = c.with_smagorinsky(cs).unwrap();
            }
            run::<D3Q19, _>(c, &g, cells, sides, u, ramp, body, steps, every)
        }
    };
    let name = format!("{op} cs {cs} {sides:?} u {u} nu {nu:.3e} dims {:?}", g.dims);
    println!(
        "{}, {:.1} s",
        report(&name, &o, u),
        t0.elapsed().as_secs_f64()
    );
    for (s, p, k) in &o.quiet {
        println!(
            "  step {s}: inflow p99 |w| {p:.3e}, body peak {k:.3e}, ratio {:.4}",
            p / k
        );
    }
}

/// Issue 16: an empty free-slip channel with the coupled cases' inlet (uniform,
/// ramped over 526 steps as in the quick case, sponge outlet) at the quick case's
/// τ − ½ = 1.8e-5 and lattice speed 0.1, 11 cells per L, 3 L × 2 L × 2 L, TRT +
/// Smagorinsky. With ω⁻ from Λ = 3/16 alone (≈ 1e-4 here) C_s 0.1 diverged at step 480
/// and 0.15 at step 500, at inlet cells (x = 1). The exact solution is the uniform
/// inflow. Bounds: |u| ≤ 1.3 U anywhere; in the core 10 % of U (the inflow's own
/// steady error, 4.7 % here, 5.5 % with BGK, is issue 16's quietness question, not
/// this test's) and |ρ − 1| ≤ 3u² = 0.03, the sponge outlet's pressure offset
/// (measured 0.012; docs/validation.md, "Inlet stability matrix").
#[test]
fn empty_channel_with_trt_les_stays_bounded_at_the_quick_case_viscosity() {
    let cells = 11.0;
    let g = geometry(cells, [3.0, 2.0, 2.0]);
    let u = 0.1;
    for cs in [0.1, 0.15] {
        let col = Trt::from_viscosity(NU_QUICK)
            .unwrap()
            .with_smagorinsky(cs)
            .unwrap();
        let o = run::<D3Q19, _>(col, &g, cells, FaceKind::FreeSlip, u, 526, false, 1200, 0);
        let line = report(&format!("C_s {cs}"), &o, u);
        println!("{line}");
        assert!(bounded(&o, u), "{line}");
    }
}

/// One line on a run's end state.
fn report(name: &str, o: &Outcome, u: f32) -> String {
    format!(
        "{name}: {:?} after {} steps, max |u|/U {:.3}, ρ {:.4}…{:.4}, core |u − U|/U {:.4}, |ρ − 1| {:.4}",
        o.result,
        o.steps,
        o.umax / u as f64,
        o.rho_range.0,
        o.rho_range.1,
        o.core.0,
        o.core.1
    )
}

/// The empty channel's bounds (above): finite, |u| ≤ 1.3 U anywhere, the core within
/// 10 % of U and 3u² of ρ = 1.
fn bounded(o: &Outcome, u: f32) -> bool {
    let u = u as f64;
    o.result.is_ok() && o.umax < 1.3 * u && o.core.0 < 0.1 && o.core.1 < 3.0 * u * u
}

/// One cell of the stability matrix: the empty channel (no body) with the quick
/// case's inflow ramp, 5000 steps, no quietness samples.
fn matrix_run<L: Lattice, C: Collision>(
    col: C,
    g: &Geometry,
    cells: f64,
    sides: FaceKind,
    u: f32,
) -> Outcome {
    run::<L, C>(col, g, cells, sides, u, 526, false, 5000, 0)
}

/// Issue 16's stability matrix: every shipped operator (C_s 0.1 for the eddy-viscosity
/// closures, none for the cumulant) in an empty channel with the coupled cases' inlet
/// and both side kinds (free-slip, no-slip tunnel walls: the inlet's edges and
/// corners), 5000 steps at the quick case's viscosity and lattice speeds 0.1 and 0.2
/// (the largest `aero.lattice_speed` the case check accepts). Passes if none diverges
/// and the flow keeps the bounds of the empty-channel test above. About 15 minutes on
/// two shared cores. It fails as of 2026-12-23: TRT + Smagorinsky with no-slip sides
/// at u = 0.2, TRT + WALE and TRT + Vreman with no-slip sides at 0.1 and free-slip at
/// 0.2 diverge, and no-slip walls speed the core up beyond the free-slip bound
/// (where, when and by how much: docs/validation.md, "Inlet stability matrix").
#[test]
#[ignore]
fn every_operator_runs_the_inlet_for_5000_steps() {
    let cells = 11.0;
    let g = geometry(cells, [3.0, 2.0, 2.0]);
    let nu = NU_QUICK;
    let trt = || Trt::from_viscosity(nu).unwrap();
    let gradient = |m| trt().with_gradient_closure(GradientClosure::new(m, 0.1).unwrap());
    let mut failed = Vec::new();
    for u in [0.1f32, 0.2] {
        for sides in [FaceKind::FreeSlip, FaceKind::NoSlip] {
            let go = |name: &str, o: Outcome| {
                let line = report(&format!("u {u} {sides:?} {name}"), &o, u);
                println!("{line}");
                bounded(&o, u).then_some(()).ok_or(line)
            };
            let runs = [
                go(
                    "trt+smagorinsky",
                    matrix_run::<D3Q19, _>(
                        trt().with_smagorinsky(0.1).unwrap(),
                        &g,
                        cells,
                        sides,
                        u,
                    ),
                ),
                go(
                    "trt+wale",
                    matrix_run::<D3Q19, _>(gradient(GradientModel::Wale), &g, cells, sides, u),
                ),
                go(
                    "trt+vreman",
                    matrix_run::<D3Q19, _>(gradient(GradientModel::Vreman), &g, cells, sides, u),
                ),
                go(
                    "bgk+smagorinsky",
                    matrix_run::<D3Q19, _>(
                        Bgk::from_viscosity(nu)
                            .unwrap()
                            .with_smagorinsky(0.1)
                            .unwrap(),
                        &g,
                        cells,
                        sides,
                        u,
                    ),
                ),
                go(
                    "cumulant",
                    matrix_run::<D3Q27, _>(
                        Cumulant::les_from_viscosity(nu).unwrap(),
                        &g,
                        cells,
                        sides,
                        u,
                    ),
                ),
            ];
            failed.extend(runs.into_iter().filter_map(Result::err));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}
