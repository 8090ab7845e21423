//! Large-eddy runs of bluff boxes with D3Q27 and the cumulant operator (Geier 2017
//! parametrised, limited: the coupled cases' closure) in a free-slip test section with a
//! velocity inlet and a sponge outlet:
//! - the paper's CONEX box (Table 2 proportions L × W × H = 0.23368 × 0.16764 ×
//!   0.17145 m, narrow side forward) at Re = U W/ν = 2·10⁵, C_D = D/(q∞ S) with
//!   S = (W·H + L·H)/2 (docs/conventions.md);
//! - a cube face-on at Re = U D/ν = 10⁵ against Hoerner, *Fluid-Dynamic Drag* (1965),
//!   ch. 3: C_D = 1.05 on the face area.

use lbm::physics::boundary::{DomainBoundaries, FaceKind, Inlet, Profile, Sponge};
use lbm::physics::geometry::{Cuboid, GridSpec, Pose};
use lbm::{Collision, Cumulant, FlowCase, Grid, Obstacle, D3Q27};
use nalgebra::{UnitQuaternion, Vector3};
use std::time::Instant;

const L: f64 = 0.23368;
const W: f64 = 0.16764;
const H: f64 = 0.17145;

/// A box in a test section, lengths in units of the reference length `r` that
/// `cells` cells span.
struct Section {
    /// Box size along the wind, across, high, in r.
    size: [f64; 3],
    cells: usize,
    re: f64,
    /// Lattice inlet speed.
    u: f64,
    /// Inlet plane to the front face, rear face to the outlet, and the square
    /// cross-section's side, in r.
    upstream: f64,
    downstream: f64,
    width: f64,
    /// Reference area for the coefficient, in r².
    area: f64,
}

/// Runs `steps` steps and returns the drag coefficient per step.
fn box_run(s: &Section, steps: u64) -> Vec<f64> {
    let t0 = Instant::now();
    let dx = 1.0 / s.cells as f64;
    let nu = s.u * s.cells as f64 / s.re;
    let col = Cumulant::les_from_viscosity(nu).unwrap();
    let nx = ((s.upstream + s.size[0] + s.downstream) / dx).round() as usize + 2;
    let ny = (s.width / dx).round() as usize + 2;
    let nz = ny;
    let dims = [nx, ny, nz];
    let spec = GridSpec::new(dims, dx, Vector3::zeros()).unwrap();
    // Front face `upstream` behind the inlet plane (x = ½ cell), centred across.
    let centre = Vector3::new(
        0.5 * dx + s.upstream + 0.5 * s.size[0],
        0.5 * (ny - 1) as f64 * dx,
        0.5 * (nz - 1) as f64 * dx,
    );
    let pose = Pose::new(centre, UnitQuaternion::identity()).unwrap();
    let half = Vector3::new(0.5 * s.size[0], 0.5 * s.size[1], 0.5 * s.size[2]);
    let body = Cuboid::new(half, pose).unwrap();
    let ob = Obstacle::new::<D3Q27>(&spec, &body, &centre);
    let inlet = Inlet {
        profile: Profile::Uniform([s.u as f32, 0.0, 0.0]),
        ramp_steps: 200,
    };
    let b = DomainBoundaries::tunnel(inlet, Sponge::default(), FaceKind::FreeSlip, false);
    let grid = Grid::<D3Q27>::new(dims).unwrap();
    let mut case = FlowCase::new(grid, &spec, col, b, vec![ob]).unwrap();
    case.check.every = 10;
    let h = match case.run(steps) {
        Ok(h) => h,
        Err(e) => {
            let mut lo = [usize::MAX; 3];
            let mut hi = [0; 3];
            let mut n = 0;
            for z in 0..nz {
                for y in 0..ny {
                    for x in 0..nx {
                        if !case.grid.flag([x, y, z]).unwrap().is_fluid() {
                            continue;
                        }
                        let (r, u) = case.grid.macroscopic([x, y, z]).unwrap();
                        let sp = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                        if !(r.is_finite() && sp < 0.3) {
                            n += 1;
                            for (a, v) in [x, y, z].into_iter().enumerate() {
                                lo[a] = lo[a].min(v);
                                hi[a] = hi[a].max(v);
                            }
                        }
                    }
                }
            }
            panic!("{e}: {n} bad cells in {lo:?}..{hi:?}");
        }
    };
    // q∞ S in lattice units: ρ = 1, areas in cells².
    let q_s = 0.5 * s.u * s.u * s.area * (s.cells * s.cells) as f64;
    let cd: Vec<f64> = h.iter().map(|f| f[0].force[0] / q_s).collect();
    println!(
        "box LES {} cells across, {nx}×{ny}×{nz}, Re {:.3e}, u {}, {steps} steps, \
         collision {}: {:.1} s, final C_D = {:.3}",
        s.cells,
        s.re,
        s.u,
        case.collision.name(),
        t0.elapsed().as_secs_f64(),
        cd.last().copied().unwrap_or(f64::NAN)
    );
    cd
}

/// The CONEX box with `cells` across W: 2 W upstream, 3 W downstream, 4 W × 4 W
/// cross-section (blockage W·H/(16 W²) ≈ 6 %).
fn conex(cells: usize) -> Section {
    Section {
        size: [L / W, 1.0, H / W],
        cells,
        re: 2.0e5,
        u: 0.05,
        upstream: 2.0,
        downstream: 3.0,
        width: 4.0,
        area: 0.5 * (W * H + L * H) / (W * W),
    }
}

/// Mean and standard error of the mean of `x`, the error from batch means (eight
/// batches, so correlated samples do not shrink it).
fn mean_and_error(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let k = 8;
    let b = x.len() / k;
    let means: Vec<f64> = (0..k)
        .map(|i| x[i * b..(i + 1) * b].iter().sum::<f64>() / b as f64)
        .collect();
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (k - 1) as f64;
    (mean, (var / k as f64).sqrt())
}

#[test]
fn box_les_smoke_stays_finite_with_positive_drag() {
    // 8 cells across W, 300 steps (the inlet ramp takes 200): the divergence check
    // must pass, and once the stream has reached the box the drag on a bluff body
    // must be positive (a sign or momentum-exchange error flips it).
    let cd = box_run(&conex(8), 300);
    assert!(cd.iter().all(|c| c.is_finite()));
    let tail = &cd[250..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    println!("mean C_D over steps 250–300: {mean:.3}");
    assert!(mean > 0.0, "{mean}");
}

#[test]
#[ignore = "16 cells across W, 10⁴ steps: minutes on 2 cores; run with --ignored"]
fn box_les_mean_drag() {
    // Reported, not tuned: mean C_D over the second half of the run; a face-on box is
    // ≈ 0.88 on this S = (WH + LH)/2 (Hoerner's 1.05 on the frontal area).
    let cd = box_run(&conex(16), 10_000);
    let tail = &cd[5000..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    println!("box LES mean C_D (steps 5000–10000) = {mean:.3}");
    assert!(mean.is_finite() && mean > 0.0);
}

/// Hoerner's face-on cube, C_D = 1.05 within 7 % (issue 16), at `CUBE_CELLS` cells
/// across (default 16: the coupled workstation cases have 17 across W). Section as
/// the coupled cases': 2.5 D upstream, 8 D long, 7 D square (blockage 2 %, free-slip
/// sides), lattice speed 0.05, Re 10⁵. Statistics over flow times 10–`CUBE_TIMES`
/// (default 30) after the 200-step ramp.
#[test]
#[ignore = "a 3-D LES, minutes per resolution; run with --ignored (CUBE_CELLS, CUBE_TIMES)"]
fn cube_face_on_drag_against_hoerner() {
    let var = |k: &str, default: usize| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let cells = var("CUBE_CELLS", 16);
    let times = var("CUBE_TIMES", 30);
    let s = Section {
        size: [1.0; 3],
        cells,
        re: 1.0e5,
        u: 0.05,
        upstream: 2.5,
        downstream: 4.5,
        width: 7.0,
        area: 1.0,
    };
    let flow_time = cells as f64 / s.u;
    let steps = (times as f64 * flow_time).ceil() as u64 + 200;
    let cd = box_run(&s, steps);
    let from = (10.0 * flow_time) as usize + 200;
    let (mean, err) = mean_and_error(&cd[from..]);
    let rms = (cd[from..].iter().map(|c| (c - mean).powi(2)).sum::<f64>()
        / (cd.len() - from) as f64)
        .sqrt();
    println!(
        "cube face-on, {cells} cells across: mean C_D {mean:.4} ± {err:.4} (rms {rms:.4}) over \
         flow times 10–{times}: {:+.1} % of Hoerner's 1.05",
        100.0 * (mean / 1.05 - 1.0)
    );
    assert!(
        (mean - 1.05).abs() / 1.05 < 0.07,
        "C_D = {mean:.4} (Hoerner 1.05, 7 %)"
    );
}
