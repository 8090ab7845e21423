// TEMPORARY A/B timing tool, never commit. abt N FILTER REPS
use lbm::collision::cumulant::CumulantParams;
use lbm::{Bgk, Collision, Cumulant, F16s, Grid, Lattice, Storage, Trt, D3Q19, D3Q27};
use rayon::prelude::*;
use std::time::Instant;

fn bw(len: usize) -> f64 {
    let mut a = lbm::memory::filled_vec(len, 1.0f32);
    let mut best = f64::INFINITY;
    for _ in 0..6 {
        let t0 = Instant::now();
        a.par_chunks_mut(1 << 16).for_each(|c| {
            for v in c.iter_mut() {
                *v = *v * 0.9999 + 1e-4;
            }
        });
        best = best.min(t0.elapsed().as_secs_f64());
    }
    std::hint::black_box(&a);
    8.0 * len as f64 / best / 1e9
}

fn t<L: Lattice, S: Storage, C: Collision>(
    d: [usize; 3],
    col: &C,
    label: &str,
    filter: &str,
    secs: f64,
) {
    let name = format!("{} {label} {}", L::NAME, S::NAME);
    if !name.starts_with(filter) {
        return;
    }
    let mut g = Grid::<L, S>::new(d).unwrap();
    for z in 0..d[2] {
        for y in 0..d[1] {
            for x in 0..d[0] {
                let u = 0.02 * ((x + 2 * y + 3 * z) % 7) as f32 / 7.0;
                g.set_equilibrium([x, y, z], 1.0, [u, 0.5 * u, 0.0])
                    .unwrap();
            }
        }
    }
    g.step(col);
    g.step(col);
    let mut best = f64::INFINITY;
    let (mut be, mut bo) = (f64::INFINITY, f64::INFINITY);
    let t0 = Instant::now();
    let mut k = 0;
    while k < 3 || t0.elapsed().as_secs_f64() < secs {
        let tb = Instant::now();
        g.step(col);
        let te = tb.elapsed().as_secs_f64();
        g.step(col);
        let to = tb.elapsed().as_secs_f64() - te;
        be = be.min(te);
        bo = bo.min(to);
        best = best.min(te + to);
        k += 1;
    }
    println!(
        "  even {:.1} MLUPS, odd {:.1} MLUPS",
        g.cells() as f64 / be / 1e6,
        g.cells() as f64 / bo / 1e6
    );
    let mlups = g.cells() as f64 * 2.0 / best / 1e6;
    println!(
        "{name}: {mlups:.1} MLUPS  {:.1} GB/s",
        mlups * Grid::<L, S>::bytes_per_update() as f64 / 1e3
    );
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let d: Vec<usize> = a
        .get(1)
        .map(|v| v.split('x').map(|p| p.parse().unwrap()).collect())
        .unwrap_or(vec![256]);
    let d = if d.len() == 3 {
        [d[0], d[1], d[2]]
    } else {
        [d[0]; 3]
    };
    let n = d[0];
    let f = a.get(2).cloned().unwrap_or_default();
    let secs: f64 = a.get(3).and_then(|v| v.parse().ok()).unwrap_or(2.0);
    if f == "hash" {
        let d = [64usize, 16, 16];
        for (name, col) in [
            ("trt", Trt::from_viscosity(0.02).unwrap()),
            (
                "trt+smag",
                Trt::from_viscosity(1e-4)
                    .unwrap()
                    .with_smagorinsky(0.16)
                    .unwrap(),
            ),
        ] {
            for force in [None, Some([1e-5f32, -2e-5, 3e-6])] {
                let mut g = Grid::<D3Q19, f32>::new(d).unwrap();
                for z in 0..d[2] {
                    for y in 0..d[1] {
                        for x in 0..d[0] {
                            let u = 0.05 * (((x * 7 + y * 3 + z * 5) % 11) as f32 / 11.0 - 0.5);
                            g.set_equilibrium([x, y, z], 1.0 + 0.3 * u, [u, -0.5 * u, 0.2 * u])
                                .unwrap();
                        }
                    }
                }
                g.set_body_force(force).unwrap();
                for _ in 0..21 {
                    g.step(&col);
                }
                let mut h: u64 = 1469598103934665603;
                for c in 0..g.cells() {
                    for i in 0..19 {
                        h = (h ^ g.shifted_population_at(c, i).unwrap().to_bits() as u64)
                            .wrapping_mul(1099511628211);
                    }
                }
                println!("{name} force={} hash {h:016x}", force.is_some());
            }
        }
        return;
    }
    if f == "ri" {
        for _ in 0..4 {
            println!(
                "bw {:.1} | soa19pf {:.1} | rowint19 {:.1} pf {:.1} pfnext {:.1} | aosoa19 {:.1}",
                bw(19 * n * n * n),
                multi_stream(n, 19, true, 16),
                row_interleaved(n, 19, 16, 0),
                row_interleaved(n, 19, 16, 1),
                row_interleaved(n, 19, 16, 2),
                row_interleaved(n, 19, 16, 3),
            );
        }
        return;
    }
    if f == "ms" {
        for q in [1usize, 4, 9, 19, 27] {
            println!(
                "streams {q}: {:.1} GB/s  pf {:.1}",
                multi_stream(n, q, false, 16),
                multi_stream(n, q, true, 16)
            );
        }
        return;
    }
    if f.is_empty() || f == "bw" {
        println!("bw {:.1} GB/s", bw((19 * d[0] * d[1] * d[2]).max(1 << 22)));
    }
    let bgk = Bgk::new(0.56).unwrap();
    let trt = Trt::from_viscosity(0.02).unwrap();
    let cum = Cumulant::new(CumulantParams::fourth_order(1.99)).unwrap();
    t::<D3Q19, f32, _>(d, &bgk, "bgk", &f, secs);
    t::<D3Q19, f32, _>(d, &trt, "trt", &f, secs);
    let les = Trt::from_viscosity(1e-4)
        .unwrap()
        .with_smagorinsky(0.16)
        .unwrap();
    t::<D3Q19, f32, _>(d, &les, "trt+smag", &f, secs);
    t::<D3Q19, F16s, _>(d, &bgk, "bgk", &f, secs);
    t::<D3Q27, f32, _>(d, &bgk, "bgk", &f, secs);
    t::<D3Q27, f32, _>(d, &cum, "cumulant", &f, secs);
}

#[allow(dead_code)]
pub fn multi_stream(n: usize, q: usize, pf: bool, pad: usize) -> f64 {
    use std::arch::x86_64::*;
    let cells = n * n * n;
    let stride = cells + pad;
    let mut a = lbm::memory::filled_vec(q * stride, 1.0f32);
    #[derive(Clone, Copy)]
    struct P(*mut f32);
    unsafe impl Send for P {}
    unsafe impl Sync for P {}
    let base = P(a.as_mut_ptr());
    let mut best = f64::INFINITY;
    for _ in 0..6 {
        let t0 = Instant::now();
        (0..n * n).into_par_iter().for_each(|r| unsafe {
            let b = base;
            let s = _mm256_set1_ps(0.9999);
            let t = _mm256_set1_ps(1e-4);
            let mut x = 0;
            while x < n {
                for i in 0..q {
                    let p = b.0.add(i * stride + r * n + x);
                    if pf && x % 16 == 0 {
                        _mm_prefetch::<_MM_HINT_T0>(p.add(64) as *const i8);
                    }
                    let v = _mm256_loadu_ps(p);
                    _mm256_storeu_ps(p, _mm256_fmadd_ps(v, s, t));
                }
                x += 8;
            }
        });
        best = best.min(t0.elapsed().as_secs_f64());
    }
    std::hint::black_box(&a);
    8.0 * (q * cells) as f64 / best / 1e9
}

#[allow(dead_code)]
pub fn row_interleaved(n: usize, q: usize, pad: usize, mode: u8) -> f64 {
    use std::arch::x86_64::*;
    let rl = n + pad;
    let mut a = lbm::memory::filled_vec(q * rl * n * n, 1.0f32);
    #[derive(Clone, Copy)]
    struct P(*mut f32);
    unsafe impl Send for P {}
    unsafe impl Sync for P {}
    let base = P(a.as_mut_ptr());
    let mut best = f64::INFINITY;
    for _ in 0..6 {
        let t0 = Instant::now();
        (0..n * n).into_par_iter().for_each(|r| unsafe {
            let b = base;
            let s = _mm256_set1_ps(0.9999);
            let t = _mm256_set1_ps(1e-4);
            let row = b.0.add(r * q * rl);
            let mut x = 0;
            while x < n {
                for i in 0..q {
                    let p = if mode == 3 {
                        row.add((x / 8 * q + i) * 8)
                    } else {
                        row.add(i * rl + x)
                    };
                    if mode == 1 && x % 16 == 0 {
                        _mm_prefetch::<_MM_HINT_T0>(p.add(64) as *const i8);
                    }
                    if mode == 2 || mode == 3 {
                        let k = (x / 8 * q + i) * 16;
                        if k < q * rl {
                            _mm_prefetch::<_MM_HINT_T0>(row.add(q * rl + k) as *const i8);
                        }
                    }
                    let v = _mm256_loadu_ps(p);
                    _mm256_storeu_ps(p, _mm256_fmadd_ps(v, s, t));
                }
                x += 8;
            }
        });
        best = best.min(t0.elapsed().as_secs_f64());
    }
    std::hint::black_box(&a);
    8.0 * (q * n * n * n) as f64 / best / 1e9
}
