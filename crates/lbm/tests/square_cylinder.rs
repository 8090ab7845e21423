//! A square cylinder in a uniform stream, 2-D on a thin periodic span: laminar shedding
//! at Re 100 against Sohankar, Norberg & Davidson (1998) and Sharma & Eswaran (2004),
//! and the wake-symmetry checks of a spanning prism.
//!
//! Domain (lattice units, dx = 1) at Re 100: inlet plane 8 D in front of the cylinder
//! centre, outlet plane 16 D behind it, free-slip planes 10 D either side (blockage
//! D/H = 5 %, the references' value), periodic span of `nz` cells; uniform inlet,
//! sponge outlet. The LES closures are compared on the same prism at Re 21 400.
//! The faces of the cylinder lie halfway between nodes (q = ½ on every link) and its
//! centre on the centre line of the section, so the grid is mirror-symmetric about
//! y = y_c. Coefficients per unit span: C = 2F/(ρ U² D n_z).

use lbm::physics::boundary::{DomainBoundaries, FaceKind, Inlet, Profile, Sponge};
use lbm::physics::geometry::{Cuboid, GridSpec, Pose};
use lbm::{Collision, FlowCase, ForceTorque, Grid, Lattice, Obstacle, Trt, D3Q19};
use nalgebra::{UnitQuaternion, Vector3};
use std::time::Instant;

/// Geometry of one run.
#[derive(Clone, Copy, Debug)]
struct Setup {
    /// Cells across the cylinder.
    d: usize,
    /// Span (periodic), cells.
    nz: usize,
    /// Inlet speed, lattice units.
    u: f64,
    /// Reynolds number U D/ν (molecular).
    re: f64,
    /// Inlet ramp, steps.
    ramp: u64,
    /// Inlet plane to the centre, and the centre to the outlet plane, in D.
    up: usize,
    down: usize,
    /// Section width between the free-slip planes, in D (blockage 1/width).
    width: usize,
    /// Cross-stream kick at the end of the ramp, in U (0: none, the wake left to
    /// round-off).
    kick: f64,
}

impl Setup {
    fn dims(&self) -> [usize; 3] {
        [
            (self.up + self.down) * self.d + 2,
            self.width * self.d + 2,
            self.nz,
        ]
    }
    fn nu(&self) -> f64 {
        self.u * self.d as f64 / self.re
    }
    /// Cylinder centre (lattice coordinates): `up` D behind the inlet plane x = ½,
    /// on the section's centre line y = (ny − 1)/2.
    fn centre(&self) -> Vector3<f64> {
        let n = self.dims();
        Vector3::new(
            0.5 + (self.up * self.d) as f64,
            0.5 * (n[1] - 1) as f64,
            0.0,
        )
    }
}

/// The flow case: a cuboid of D × D cross-section spanning the periodic z axis
/// (longer than the span: the part outside the grid is the periodic image).
fn case<L: Lattice, C: Collision>(s: &Setup, col: C) -> FlowCase<L, C> {
    let dims = s.dims();
    let spec = GridSpec::new(dims, 1.0, Vector3::zeros())
        .unwrap()
        .with_periodic([false, false, true]);
    let c = s.centre();
    let half = 0.5 * s.d as f64;
    let body = Cuboid::new(
        Vector3::new(half, half, s.nz as f64),
        Pose::new(c, UnitQuaternion::identity()).unwrap(),
    )
    .unwrap();
    let ob = Obstacle::new::<L>(&spec, &body, &c);
    let inlet = Inlet {
        profile: Profile::Uniform([s.u as f32, 0.0, 0.0]),
        ramp_steps: s.ramp,
    };
    let b = DomainBoundaries::tunnel(inlet, Sponge::default(), FaceKind::FreeSlip, true);
    let grid = Grid::<L>::new(dims).unwrap();
    FlowCase::new(grid, &spec, col, b, vec![ob]).unwrap()
}

/// Adds a cross-stream velocity `dv` (lattice units) to every fluid cell of the near
/// wake on one side of the centre line (x from the rear face to 3 D behind it, y from
/// the centre line to one D above it), keeping each cell's density: a deliberate
/// asymmetry that starts the shedding within a few periods instead of waiting for
/// round-off to grow.
fn kick<L: Lattice, C: Collision>(case: &mut FlowCase<L, C>, s: &Setup, dv: f32) {
    let c = s.centre();
    let d = s.d as f64;
    let x0 = (c.x + 0.5 * d).ceil() as usize;
    let x1 = (c.x + 3.0 * d) as usize;
    let y0 = c.y.ceil() as usize;
    let y1 = (c.y + d) as usize;
    for z in 0..s.nz {
        for y in y0..=y1 {
            for x in x0..=x1 {
                let p = [x, y, z];
                if !case.grid.flag(p).unwrap().is_fluid() {
                    continue;
                }
                let (rho, u) = case.grid.macroscopic(p).unwrap();
                case.grid
                    .set_equilibrium(p, rho, [u[0], u[1] + dv, u[2]])
                    .unwrap();
            }
        }
    }
}

/// What one shedding run gives.
#[derive(Debug)]
struct Shedding {
    st: f64,
    /// Strouhal number of the lift spectrum's peak (Hann window over the steps after
    /// `from`, evaluated every 0.001 in St from 0.02 to 0.6): the robust one for a
    /// turbulent lift whose crossings are irregular.
    st_peak: f64,
    cd: f64,
    cl_rms: f64,
    cl_amp: f64,
    mean_cl: f64,
    mean_cz: f64,
    cycles: usize,
    window: (usize, usize),
    wall_s: f64,
}

/// Per-step (C_D, C_L, C_Z) from the force history.
fn coefficients(h: &[Vec<ForceTorque>], s: &Setup) -> Vec<[f64; 3]> {
    let k = 2.0 / (s.u * s.u * (s.d * s.nz) as f64);
    h.iter()
        .map(|f| [f[0].force[0] * k, f[0].force[1] * k, f[0].force[2] * k])
        .collect()
}

/// Strouhal number from the lift signal over whole cycles: upward crossings of the
/// lift through its mean after step `from`. The lift is first averaged over a centred
/// window of half a flow time D/U (zero phase shift; a TRT lift carries a few-step
/// oscillation as large as the shedding), and a crossing counts only once the
/// averaged lift has been below its mean by half its rms since the last one. The
/// window runs from the first to the last crossing, and C_D, C_L statistics are taken
/// over the same window, unaveraged.
fn shedding(c: &[[f64; 3]], s: &Setup, from: usize) -> Option<Shedding> {
    let raw: Vec<f64> = c[from..].iter().map(|v| v[1]).collect();
    let half = ((s.d as f64 / (4.0 * s.u)).round() as usize).min(raw.len() / 4);
    let tail: Vec<f64> = (0..raw.len())
        .map(|k| {
            let w = &raw[k.saturating_sub(half)..(k + half + 1).min(raw.len())];
            w.iter().sum::<f64>() / w.len() as f64
        })
        .collect();
    let n = tail.len() as f64;
    let m = tail.iter().sum::<f64>() / n;
    let band = 0.5 * (tail.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt();
    let mut ups = Vec::new();
    let mut armed = false;
    for k in 1..tail.len() {
        let (a, b) = (tail[k - 1] - m, tail[k] - m);
        armed |= a < -band;
        if armed && a < 0.0 && b >= 0.0 {
            ups.push(k as f64 - 1.0 + a / (a - b));
            armed = false;
        }
    }
    if ups.len() < 3 {
        return None;
    }
    let cycles = ups.len() - 1;
    let period = (ups[cycles] - ups[0]) / cycles as f64;
    let (a, b) = (from + ups[0].ceil() as usize, from + ups[cycles] as usize);
    let w = &c[a..=b];
    let n = w.len() as f64;
    let mean = |k: usize| w.iter().map(|v| v[k]).sum::<f64>() / n;
    let mean_cl = mean(1);
    let cl_rms = (w.iter().map(|v| (v[1] - mean_cl).powi(2)).sum::<f64>() / n).sqrt();
    let cl_amp = 0.5
        * (w.iter().map(|v| v[1]).fold(f64::MIN, f64::max)
            - w.iter().map(|v| v[1]).fold(f64::MAX, f64::min));
    Some(Shedding {
        st: s.d as f64 / (period * s.u),
        st_peak: spectral_peak(&raw, s),
        cd: mean(0),
        cl_rms,
        cl_amp,
        mean_cl,
        mean_cz: mean(2),
        cycles,
        window: (a, b),
        wall_s: 0.0,
    })
}

/// St of the largest peak of the Hann-windowed periodogram of `x` (one sample per step).
fn spectral_peak(x: &[f64], s: &Setup) -> f64 {
    let n = x.len();
    let m = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|k| {
            let hann = 0.5 * (1.0 - (std::f64::consts::TAU * k as f64 / (n - 1) as f64).cos());
            (x[k] - m) * hann
        })
        .collect();
    let power = |st: f64| {
        let f = st * s.u / s.d as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (k, v) in w.iter().enumerate() {
            let (sn, cs) = (std::f64::consts::TAU * f * k as f64).sin_cos();
            re += v * cs;
            im -= v * sn;
        }
        re * re + im * im
    };
    (20..=600)
        .map(|i| i as f64 * 1e-3)
        .map(|st| (st, power(st)))
        .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a })
        .0
}

/// Runs `steps` steps with the setup's kick at the end of the ramp and measures the
/// shedding over the steps after `from`.
fn run<L: Lattice, C: Collision>(s: &Setup, col: C, steps: u64, from: usize) -> Shedding {
    let t0 = Instant::now();
    let mut case = case::<L, C>(s, col);
    let name = case.collision.name();
    let mut hist = case.run(s.ramp).unwrap();
    if s.kick != 0.0 {
        kick(&mut case, s, (s.kick * s.u) as f32);
    }
    hist.extend(case.run(steps - s.ramp).unwrap());
    let c = coefficients(&hist, s);
    let mut r = shedding(&c, s, from).unwrap_or_else(|| {
        let tail = &c[from..];
        let lo = tail.iter().map(|v| v[1]).fold(f64::MAX, f64::min);
        let hi = tail.iter().map(|v| v[1]).fold(f64::MIN, f64::max);
        panic!("no shedding after step {from}: C_L in [{lo:.3e}, {hi:.3e}]")
    });
    r.wall_s = t0.elapsed().as_secs_f64();
    let dims = s.dims();
    println!(
        "square cylinder D = {} cells, {}×{}×{}, Re {}, u = {}, τ = {:.4}, {}, {steps} steps \
         ({:.0} s): St = {:.4} (spectral peak {:.3}), C_D = {:.4}, C_L rms {:.4}, amplitude {:.4}, mean C_L {:.2e}, \
         mean C_Z {:.2e}, {} cycles in steps {}..{}",
        s.d,
        dims[0],
        dims[1],
        dims[2],
        s.re,
        s.u,
        3.0 * s.nu() + 0.5,
        name,
        r.wall_s,
        r.st,
        r.st_peak,
        r.cd,
        r.cl_rms,
        r.cl_amp,
        r.mean_cl,
        r.mean_cz,
        r.cycles,
        r.window.0,
        r.window.1
    );
    r
}

fn env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Re 100, D = 20 cells (482 × 402 × 1), u = 0.1, TRT. References: St 0.146, C_D 1.48
/// (Sohankar, Norberg & Davidson 1998); St 0.149, C_D 1.49 (Sharma & Eswaran 2004);
/// the tolerances: 3 % on St, 5 % on C_D around Sohankar's values.
#[test]
#[ignore = "D = 20 cells, 30000 steps: 90 s on 2 shared cores; run with --ignored"]
fn square_cylinder_re100() {
    let s = Setup {
        d: env("SQCYL_CELLS", 20),
        nz: 1,
        u: env("SQCYL_U", 0.1),
        re: 100.0,
        ramp: 1000,
        up: 8,
        down: 16,
        width: 20,
        kick: 0.1,
    };
    let steps: u64 = env("SQCYL_STEPS", 30_000);
    let from: usize = env("SQCYL_FROM", 15_000);
    let col = Trt::from_viscosity(s.nu()).unwrap();
    let r = run::<D3Q19, _>(&s, col, steps, from);
    assert!(
        (r.st - 0.146).abs() / 0.146 < 0.03,
        "St = {:.4} (ref 0.146)",
        r.st
    );
    assert!(
        (r.cd - 1.48).abs() / 1.48 < 0.05,
        "C_D = {:.4} (ref 1.48)",
        r.cd
    );
}

/// The LES closures on the square prism at Re 21 400 (Lyn, Einav, Rodi & Park 1995:
/// St 0.132 ± 0.004; C_D 2.1 from the same authors' and Lee's 1975 measurements),
/// a measurement, not a pass/fail check: the numbers go to docs/validation.md.
/// Defaults: D = 10 cells, periodic span 2 D, 5 D upstream, 12 D downstream, 10 D
/// across (blockage 10 %), u = 0.1, 14000 steps, statistics after step 4000.
/// `PRISM_LES` = smagorinsky | wale | vreman | none | cumulant (D3Q27), `PRISM_CS`
/// the constant (0.1), `PRISM_CELLS`, `PRISM_SPAN` (cells), `PRISM_RE`,
/// `PRISM_STEPS`, `PRISM_FROM`, `PRISM_KICK` (in U, 0.1; 0 leaves the wake to
/// round-off, the locking question).
#[test]
#[ignore = "a 3-D LES, minutes per closure; run with --ignored and PRISM_* set"]
fn square_prism_les_closures() {
    use lbm::kernel::collision::{GradientClosure, GradientModel};
    use lbm::{Cumulant, D3Q27};
    let d = env("PRISM_CELLS", 10);
    let s = Setup {
        d,
        nz: env("PRISM_SPAN", 2 * d),
        u: env("PRISM_U", 0.1),
        re: env("PRISM_RE", 21_400.0),
        ramp: 1000,
        up: 5,
        down: 12,
        width: 10,
        kick: env("PRISM_KICK", 0.1),
    };
    let steps: u64 = env("PRISM_STEPS", 14_000);
    let from: usize = env("PRISM_FROM", 4_000);
    let cs: f64 = env("PRISM_CS", 0.1);
    let les: String = env("PRISM_LES", "smagorinsky".to_string());
    let trt = Trt::from_viscosity(s.nu()).unwrap();
    let gradient = |m| trt.with_gradient_closure(GradientClosure::new(m, cs).unwrap());
    let r = match les.as_str() {
        "smagorinsky" => run::<D3Q19, _>(&s, trt.with_smagorinsky(cs).unwrap(), steps, from),
        "wale" => run::<D3Q19, _>(&s, gradient(GradientModel::Wale), steps, from),
        "vreman" => run::<D3Q19, _>(&s, gradient(GradientModel::Vreman), steps, from),
        "none" => run::<D3Q19, _>(&s, trt, steps, from),
        "cumulant" => {
            let c = Cumulant::les_from_viscosity(s.nu()).unwrap();
            run::<D3Q27, _>(&s, c, steps, from)
        }
        other => panic!("PRISM_LES = {other}: not a closure"),
    };
    println!(
        "prism {les} C_s {cs}: St {:.3} from the lift spectrum ({:+.1} % of 0.132; from \
         crossings {:.4}), C_D {:.3} ({:+.1} % of 2.1), mean C_L {:.3} (C_L rms {:.3})",
        r.st_peak,
        100.0 * (r.st_peak / 0.132 - 1.0),
        r.st,
        r.cd,
        100.0 * (r.cd / 2.1 - 1.0),
        r.mean_cl,
        r.cl_rms
    );
    assert!(r.st.is_finite() && r.cd.is_finite() && r.cd > 0.0);
}
