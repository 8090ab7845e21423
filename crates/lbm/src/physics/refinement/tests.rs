//! Checks of the level hierarchy (issue 17): conservation, decay across interfaces,
//! a vortex through an interface. Measured numbers: docs/validation.md, "Grid
//! refinement".

use super::{level_viscosity, Hierarchy, LevelBox};
use crate::{Bgk, Collision, Lattice, Trt, D3Q19};
use std::f64::consts::PI;

/// Unshifted post-collision populations of the equilibrium of (ρ, u) plus the
/// first-order (Chapman–Enskog) non-equilibrium part after collision,
/// −3(τ − 1) w ρ (c_a c_b − δ_ab/3) ∂_a u_b, with `grad` in lattice units of the
/// level (∂ per cell of that level): the hierarchy's initial state is the one the
/// first update streams.
fn chapman_enskog<L: Lattice>(rho: f64, u: [f64; 3], grad: [[f64; 3]; 3], tau: f64) -> Vec<f32> {
    let usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    (0..L::Q)
        .map(|i| {
            let c = L::C[i].map(|v| v as f64);
            let w = L::W[i];
            let cu = c[0] * u[0] + c[1] * u[1] + c[2] * u[2];
            let feq = w * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * usq);
            let mut qs = 0.0;
            for a in 0..3 {
                for b in 0..3 {
                    let d = if a == b { 1.0 / 3.0 } else { 0.0 };
                    qs += (c[a] * c[b] - d) * grad[a][b];
                }
            }
            (feq - 3.0 * (tau - 1.0) * w * rho * qs) as f32
        })
        .collect()
}

fn operators<C>(levels: usize, make: impl Fn(f64) -> C) -> Vec<C> {
    (0..levels)
        .map(|l| make(level_viscosity(NU_MASS, l)))
        .collect()
}

const NU_MASS: f64 = 0.02;

/// Relative mass change and largest momentum change per unit mass after `steps`
/// level-0 steps of a shear flow u_x = U sin(2πz/n) (plus a density bump) through
/// the refined boxes.
fn mass_drift<C: Collision>(n: usize, boxes: &[LevelBox], cols: &[C], steps: u64) -> (f64, f64) {
    let mut h = Hierarchy::<D3Q19>::new([n; 3], boxes).unwrap();
    let k = 2.0 * PI / n as f64;
    h.set_equilibrium_with(|_, p| {
        let bump = 0.01
            * (-((p[0] - 0.3 * n as f64).powi(2) + (p[1] - 0.5 * n as f64).powi(2)) / 4.0).exp();
        (
            (1.0 + bump) as f32,
            [(0.05 * (k * p[2]).sin()) as f32, 0.01, 0.0],
        )
    })
    .unwrap();
    let (m0, p0) = h.totals();
    for _ in 0..steps {
        h.step(cols);
    }
    let (m1, p1) = h.totals();
    let dp = (0..3).map(|a| (p1[a] - p0[a]).abs()).fold(0.0, f64::max);
    ((m1 - m0).abs() / m0, dp / m0)
}

#[test]
fn mass_is_conserved_through_a_refined_box() {
    // Issue 17: < 1e-6 of the mass over 10,000 level-0 steps, a shear flow through a
    // box with faces, edges and corners. The transfer conserves mass to round-off
    // (every packet delivered once, docs/lbm-refinement.md); a lost edge packet gives
    // ~1e-3 within a few hundred steps.
    let boxes = [LevelBox::new([3, 3, 3], [6, 6, 6])];
    let cols = operators(2, |nu| {
        Trt::from_viscosity(nu)
            .unwrap()
            .with_smagorinsky(0.15)
            .unwrap()
    });
    let (dm, dp) = mass_drift(12, &boxes, &cols, 10_000);
    eprintln!("2 levels, TRT+Smagorinsky, 10000 steps: mass {dm:.2e}, momentum {dp:.2e}");
    assert!(dm < 1e-6, "mass drift {dm:e}");
    assert!(dp < 1e-6, "momentum drift {dp:e}");
}

#[test]
fn mass_is_conserved_with_three_levels() {
    let boxes = [
        LevelBox::new([4; 3], [8; 3]),
        LevelBox::new([10; 3], [12; 3]),
    ];
    let cols = operators(3, |nu| Bgk::from_viscosity(nu).unwrap());
    let (dm, dp) = mass_drift(16, &boxes, &cols, 500);
    eprintln!("3 levels, BGK, 500 steps: mass {dm:.2e}, momentum {dp:.2e}");
    assert!(dm < 1e-6, "mass drift {dm:e}");
    assert!(dp < 1e-6, "momentum drift {dp:e}");
}

#[test]
fn uniform_flow_stays_uniform_across_levels() {
    let mut h =
        Hierarchy::<D3Q19>::new([12, 10, 8], &[LevelBox::new([3, 2, 2], [6, 6, 4])]).unwrap();
    h.set_equilibrium_with(|_, _| (1.0, [0.05, -0.02, 0.01]))
        .unwrap();
    let cols = operators(2, |nu| Bgk::from_viscosity(nu).unwrap());
    for _ in 0..20 {
        h.step(&cols);
    }
    let mut worst = 0.0f32;
    h.for_each_cell(|_, _, _, rho, u| {
        worst = worst
            .max((rho - 1.0).abs())
            .max((u[0] - 0.05).abs())
            .max((u[1] + 0.02).abs())
            .max((u[2] - 0.01).abs());
    });
    eprintln!("uniform flow: largest deviation {worst:e}");
    assert!(worst < 1e-6, "{worst}");
}

/// Shear wave u_along = U sin(k x_axis) on an n × n × 1 level-0 grid, relative L2
/// velocity error after one viscous decay time 1/(νk²), on the levels given.
fn shear_wave(n: usize, boxes: &[LevelBox], along: usize, axis: usize) -> f64 {
    decay(n, boxes, 1.0, |k, p| {
        let u0 = 0.01;
        let (s, c) = (k * p[axis]).sin_cos();
        let mut u = [0.0; 3];
        u[along] = u0 * s;
        let mut grad = [[0.0; 3]; 3];
        grad[axis][along] = u0 * k * c;
        (1.0, u, grad)
    })
}

/// Sets every level to the Chapman–Enskog post-collision state of `field(centre)` =
/// (ρ, u, ∇u per level-0 cell) for BGK at level-0 viscosity `nu0`, and returns the
/// levels' operators.
fn start_chapman_enskog(
    h: &mut Hierarchy<D3Q19>,
    nu0: f64,
    field: impl Fn([f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]),
) -> Vec<Bgk> {
    h.set_populations_with(|l, p| {
        let (rho, u, grad) = field(p);
        let s = 1.0 / (1u64 << l) as f64;
        let tau = 3.0 * level_viscosity(nu0, l) + 0.5;
        chapman_enskog::<D3Q19>(rho, u, grad.map(|r| r.map(|v| v * s)), tau)
    })
    .unwrap();
    (0..h.levels())
        .map(|l| Bgk::from_viscosity(level_viscosity(nu0, l)).unwrap())
        .collect()
}

#[test]
fn shear_waves_decay_across_an_interface() {
    // Issue 17: across a static interface the error is no larger than on the uniform
    // coarse grid, and second order (≥ 1.8) when both levels refine. The box is the
    // middle half in x over all y: u_y(x) crosses its faces (gradient normal to
    // them), u_z(y) runs along them (gradient along them), u_x(y) flows through
    // them varying along them (first order before the curvature terms of the
    // transfer, docs/validation.md, "Grid refinement").
    for (name, along, axis) in [("u_y(x)", 1, 0), ("u_z(y)", 2, 1), ("u_x(y)", 0, 1)] {
        let mut e = Vec::new();
        for n in [16usize, 32] {
            let b = [LevelBox::new([n / 4, 0, 0], [n / 2, n, 1])];
            let (uniform, two) = (
                shear_wave(n, &[], along, axis),
                shear_wave(n, &b, along, axis),
            );
            eprintln!("{name} n={n}: L2 uniform coarse {uniform:.3e}, two levels {two:.3e}");
            assert!(two <= uniform, "{name} n={n}: {two:e} > {uniform:e}");
            e.push(two);
        }
        let p = (e[0] / e[1]).log2();
        eprintln!("{name}: order {p:.2}");
        assert!(p >= 1.8, "{name}: order {p:.2}");
    }
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let boxes = [LevelBox::new([3, 3, 3], [6, 6, 6])];
            let mut h = Hierarchy::<D3Q19>::new([12; 3], &boxes).unwrap();
            h.set_equilibrium_with(|_, p| (1.0, [(0.05 * (0.5 * p[2]).sin()) as f32, 0.01, 0.0]))
                .unwrap();
            let cols = operators(2, |nu| {
                Trt::from_viscosity(nu)
                    .unwrap()
                    .with_smagorinsky(0.15)
                    .unwrap()
            });
            for _ in 0..20 {
                h.step(&cols);
            }
            (0..h.levels())
                .map(|l| {
                    h.grid(l)
                        .raw_populations()
                        .iter()
                        .map(|v| v.to_bits())
                        .collect::<Vec<u32>>()
                })
                .collect::<Vec<_>>()
        })
    };
    assert!(run(1) == run(2));
}

/// The hierarchy after one e-folding of `field` (see [`decay`]), with the wavenumber k
/// and the analytic decay factor d of the velocity.
fn decayed(
    n: usize,
    boxes: &[LevelBox],
    rate: f64,
    field: impl Fn(f64, [f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]),
) -> (Hierarchy<D3Q19>, f64, f64) {
    let nu0 = 0.05;
    let mut h = Hierarchy::<D3Q19>::new([n, n, 1], boxes).unwrap();
    let k = 2.0 * PI / n as f64;
    let cols = start_chapman_enskog(&mut h, nu0, |p| field(k, p));
    let steps = (1.0 / (rate * nu0 * k * k)).round() as u64;
    for _ in 0..steps {
        h.step(&cols);
    }
    (h, k, (-rate * nu0 * k * k * steps as f64).exp())
}

/// Relative L2 velocity error after one e-folding of a decaying 2D field on an
/// n × n × 1 level-0 grid: `field(k, p)` = (ρ, u, ∇u) at t = 0 (∇u per level-0 cell),
/// decaying as exp(−rate ν k² t).
fn decay(
    n: usize,
    boxes: &[LevelBox],
    rate: f64,
    field: impl Fn(f64, [f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]),
) -> f64 {
    let (h, k, d) = decayed(n, boxes, rate, &field);
    let (mut num, mut den) = (0.0, 0.0);
    h.for_each_cell(|_, p, vol, _, u| {
        let (_, ua, _) = field(k, p);
        for a in 0..3 {
            num += vol * (u[a] as f64 - ua[a] * d).powi(2);
            den += vol * (ua[a] * d).powi(2);
        }
    });
    (num / den).sqrt()
}

/// The 2D Taylor–Green vortex (u_x = −U cos kx sin ky, u_y = U sin kx cos ky, its
/// pressure in ρ), U = 0.05·16/n so the Mach number falls with the grid.
fn taylor_green(n: usize) -> impl Fn(f64, [f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let u0 = 0.05 * 16.0 / n as f64;
    move |k: f64, p: [f64; 3]| {
        let (sx, cx) = (k * p[0]).sin_cos();
        let (sy, cy) = (k * p[1]).sin_cos();
        let u = [-u0 * cx * sy, u0 * sx * cy, 0.0];
        let mut g = [[0.0; 3]; 3];
        g[0][0] = u0 * k * sx * sy;
        g[1][0] = -u0 * k * cx * cy;
        g[0][1] = u0 * k * cx * cy;
        g[1][1] = -u0 * k * sx * sy;
        let pr = -u0 * u0 / 4.0 * ((2.0 * k * p[0]).cos() + (2.0 * k * p[1]).cos());
        (1.0 + 3.0 * pr, u, g)
    }
}

#[test]
fn taylor_green_across_a_square_box_is_second_order() {
    // Issue 17: order ≥ 1.8 when both levels refine; the box (middle half in x and
    // y) has faces and corners that every streamline crosses.
    let e: Vec<f64> = [16usize, 32]
        .iter()
        .map(|&n| {
            let b = [LevelBox::new([n / 4, n / 4, 0], [n / 2, n / 2, 1])];
            let two = decay(n, &b, 2.0, taylor_green(n));
            eprintln!("Taylor-Green n={n}: two levels {two:.3e}");
            two
        })
        .collect();
    let p = (e[0] / e[1]).log2();
    eprintln!("Taylor-Green: order {p:.2}");
    assert!(p >= 1.8, "order {p:.2}");
}

#[test]
#[ignore]
fn study_orders() {
    let ux_y = |k: f64, p: [f64; 3]| {
        let u0 = 0.01;
        let (s, c) = (k * p[1]).sin_cos();
        let mut g = [[0.0; 3]; 3];
        g[1][0] = u0 * k * c;
        (1.0, [u0 * s, 0.0, 0.0], g)
    };
    for n in [16usize, 32, 64] {
        let b = [LevelBox::new([n / 4, 0, 0], [n / 2, n, 1])];
        eprintln!(
            "u_x(y) n={n}: uniform {:.3e} two {:.3e}",
            decay(n, &[], 1.0, ux_y),
            decay(n, &b, 1.0, ux_y)
        );
    }
    for n in [16usize, 32, 64] {
        let tg = taylor_green(n);
        let b = [LevelBox::new([n / 4, n / 4, 0], [n / 2, n / 2, 1])];
        let all = [LevelBox::new([0, 0, 0], [n, n, 1])];
        eprintln!(
            "TG n={n}: uniform {:.3e} two {:.3e} fine-everywhere {:.3e}",
            decay(n, &[], 2.0, &tg),
            decay(n, &b, 2.0, &tg),
            decay(n, &all, 2.0, &tg)
        );
    }
}

/// A vortex of stream function ψ = A R exp(−r²/2R²) (zero circulation, peak
/// vorticity 2A/R, in cyclostrophic balance) convected at U along x through an
/// n × n × 1 periodic level 0 with `boxes`, from x = n/8 to 7n/8. Returns ω over the
/// peak vorticity at the start on the level-0 view (the mean of the children where
/// refined), 0 within 4R of the convected centre.
fn vortex_residue(n: usize, boxes: &[LevelBox]) -> Vec<f64> {
    let (u0, a, r) = (0.05, 0.02, n as f64 / 16.0);
    let nu0 = 0.005;
    let x0 = n as f64 / 8.0;
    let y0 = n as f64 / 2.0;
    let wrap = |d: f64| d - n as f64 * (d / n as f64).round();
    let mut h = Hierarchy::<D3Q19>::new([n, n, 1], boxes).unwrap();
    let cols = start_chapman_enskog(&mut h, nu0, |p| {
        let (dx, dy) = (wrap(p[0] - x0), wrap(p[1] - y0));
        let e = (-(dx * dx + dy * dy) / (2.0 * r * r)).exp();
        let u = [u0 - a * dy / r * e, a * dx / r * e, 0.0];
        let mut g = [[0.0; 3]; 3];
        g[0][0] = a * dx * dy / r.powi(3) * e;
        g[1][0] = -a / r * e * (1.0 - dy * dy / (r * r));
        g[0][1] = a / r * e * (1.0 - dx * dx / (r * r));
        g[1][1] = -g[0][0];
        (1.0 - 1.5 * a * a * e * e, u, g)
    });
    let steps = (0.75 * n as f64 / u0).round() as u64;
    for _ in 0..steps {
        h.step(&cols);
    }
    let mut sum = vec![[0.0f64; 3]; n * n];
    h.for_each_cell(|_, p, vol, _, u| {
        let k = p[0] as usize + n * p[1] as usize;
        sum[k][0] += vol * u[0] as f64;
        sum[k][1] += vol * u[1] as f64;
        sum[k][2] += vol;
    });
    let u: Vec<[f64; 2]> = sum.iter().map(|s| [s[0] / s[2], s[1] / s[2]]).collect();
    let at = |x: usize, y: usize| u[x % n + n * (y % n)];
    let xc = x0 + u0 * steps as f64;
    let mut w = vec![0.0; n * n];
    for y in 0..n {
        for x in 0..n {
            let (dx, dy) = (wrap(x as f64 + 0.5 - xc), wrap(y as f64 + 0.5 - y0));
            if dx * dx + dy * dy >= 16.0 * r * r {
                w[x + n * y] = (0.5 * (at(x + 1, y)[1] - at(x + n - 1, y)[1])
                    - 0.5 * (at(x, y + 1)[0] - at(x, y + n - 1)[0]))
                    / (2.0 * a / r);
            }
        }
    }
    w
}

#[test]
fn a_convected_vortex_leaves_little_behind_an_interface() {
    // Issue 17: the spurious vorticity a vortex leaves after crossing both faces of a
    // refined box (corners included) below 1 % of its peak vorticity: the difference
    // from the same run on the uniform coarse grid beyond 4R, where both hold only
    // the vortex's own tail (itself ~1 % of the peak there).
    let n = 64;
    let b = [LevelBox::new([n / 4, n / 4, 0], [n / 2, n / 2, 1])];
    let (uniform, two) = (vortex_residue(n, &[]), vortex_residue(n, &b));
    let max = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0f64, |m, x| m.max(x.abs()));
    let tail = max(&mut uniform.iter().copied());
    let spurious = max(&mut uniform.iter().zip(&two).map(|(u, t)| t - u));
    eprintln!(
        "convected vortex beyond 4R, over the peak: tail {tail:.2e}, spurious {spurious:.2e}"
    );
    assert!(spurious < 0.01, "{spurious:e}");
}

/// Where the Taylor–Green error of a square box sits (issue 17: it is 6–10 times the
/// uniform coarse grid's): the squared error after one e-folding split by region of
/// the level-0 plane (within 2 level-0 cells of a box corner, of a face, inside the
/// box, outside it), each region's share of the total and its own RMS error over its
/// RMS analytic speed; and the same split for the uniform coarse run.
#[test]
#[ignore]
fn study_taylor_green_error_map() {
    for n in [16usize, 32, 64] {
        let (lo, hi) = ((n / 4) as f64, (3 * n / 4) as f64);
        let region = |p: [f64; 3]| {
            let dx = (p[0] - lo).abs().min((p[0] - hi).abs());
            let dy = (p[1] - lo).abs().min((p[1] - hi).abs());
            let inside = p[0] > lo && p[0] < hi && p[1] > lo && p[1] < hi;
            let near_x = dx < 2.0 && p[1] > lo - 2.0 && p[1] < hi + 2.0;
            let near_y = dy < 2.0 && p[0] > lo - 2.0 && p[0] < hi + 2.0;
            match (near_x && near_y, near_x || near_y, inside) {
                (true, _, _) => 0,
                (_, true, _) => 1,
                (_, _, true) => 2,
                _ => 3,
            }
        };
        for boxes in [
            vec![],
            vec![LevelBox::new([n / 4, n / 4, 0], [n / 2, n / 2, 1])],
        ] {
            let field = taylor_green(n);
            let (h, k, d) = decayed(n, &boxes, 2.0, &field);
            let (mut num, mut den, mut vol_r) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
            let mut worst = (0.0f64, [0.0; 3], 0usize);
            // Projection on the analytic mode: the amplitude ratio and what is left.
            let (mut uu, mut ua2, mut u2) = (0.0f64, 0.0f64, 0.0f64);
            let mut rho_dev = 0.0f64;
            h.for_each_cell(|l, p, vol, rho, u| {
                let (ra, ua, _) = field(k, p);
                rho_dev += vol * ((rho as f64 - 1.0) - (ra - 1.0) * d * d).powi(2);
                let r = region(p);
                let mut e2 = 0.0;
                for a in 0..3 {
                    uu += vol * u[a] as f64 * ua[a] * d;
                    ua2 += vol * (ua[a] * d).powi(2);
                    u2 += vol * (u[a] as f64).powi(2);
                    e2 += (u[a] as f64 - ua[a] * d).powi(2);
                    den[r] += vol * (ua[a] * d).powi(2);
                }
                num[r] += vol * e2;
                vol_r[r] += vol;
                if e2 > worst.0 {
                    worst = (e2, p, l);
                }
            });
            let total: f64 = num.iter().sum();
            let dtot: f64 = den.iter().sum();
            let names = ["corners", "faces", "inside", "outside"];
            let parts: Vec<String> = (0..4)
                .map(|r| {
                    format!(
                        "{} {:.0} % of e² (area {:.0} %, own L2 {:.2e})",
                        names[r],
                        100.0 * num[r] / total,
                        100.0 * vol_r[r] / (n * n) as f64,
                        (num[r] / den[r].max(1e-300)).sqrt()
                    )
                })
                .collect();
            let amp = uu / ua2;
            // |u − amp ua|² = u² − 2 amp uu + amp² ua²
            let left = ((u2 - 2.0 * amp * uu + amp * amp * ua2) / ua2)
                .max(0.0)
                .sqrt();
            eprintln!(
                "TG n={n} {}: amplitude ratio − 1 = {:.3e}, L2 off the mode {left:.3e}, \
                 density L2 {:.3e}",
                if boxes.is_empty() {
                    "uniform"
                } else {
                    "two levels"
                },
                amp - 1.0,
                (rho_dev / (n * n) as f64).sqrt()
            );
            eprintln!(
                "TG n={n} {}: L2 {:.3e}; {}; worst cell level {} at ({:.2}, {:.2}), |e| {:.2e} of U {:.2e}",
                if boxes.is_empty() { "uniform" } else { "two levels" },
                (total / dtot).sqrt(),
                parts.join("; "),
                worst.2,
                worst.1[0],
                worst.1[1],
                worst.0.sqrt(),
                0.05 * 16.0 / n as f64 * d
            );
        }
    }
}
