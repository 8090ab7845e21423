//! Flow-solver throughput benchmark, reported in the bench.json schema of
//! CONVENTIONS.md. The roofline is this machine's in-place update bandwidth measured
//! in the same run (read-modify-write of one large f32 array, bytes read + written),
//! since that is the access pattern of AA streaming.

use crate::collision::cumulant::CumulantParams;
use crate::collision::Collision;
use crate::{Bgk, Cumulant, F16s, Grid, Lattice, LbmError, Storage, Trt, D3Q19, D3Q27};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// What to measure.
#[derive(Clone, Debug, Default)]
pub struct BenchOptions {
    /// Small grid and few steps (finishes in well under 20 s; the grid may then fit
    /// in the last-level cache, so the numbers are a smoke test, not a roofline).
    pub quick: bool,
    /// Cells per side of the cubic grid; default 256 (full: 1.3 GB for D3Q19 FP32, well above the 480 MB L3 of the reference machine) or 96 (quick).
    pub cells_per_side: Option<usize>,
}

/// One kernel's throughput.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BenchRun {
    /// "D3Q19" or "D3Q27"
    pub lattice: String,
    /// collision operator name ("bgk", "trt", "trt+smagorinsky", …)
    pub collision: String,
    /// population storage ("fp32", "fp16")
    pub precision: String,
    /// cells in the grid
    pub cells: usize,
    /// million lattice cell updates per second
    pub mlups: f64,
    /// bytes moved per cell update (Q populations read and written)
    pub bytes_per_update: usize,
    /// mlups × bytes_per_update / bandwidth
    pub fraction_of_roofline: f64,
}

/// The bench.json document.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BenchReport {
    /// in-place (read-modify-write) memory bandwidth of this machine, GB/s (1e9 B/s):
    /// the best of `bandwidth_samples_gbs`
    pub bandwidth_gbs: f64,
    /// every probe of the run, in order: one before each kernel and one after the last
    pub bandwidth_samples_gbs: Vec<f64>,
    /// rayon worker threads used
    pub threads: usize,
    /// one entry per kernel measured
    pub runs: Vec<BenchRun>,
}

/// The in-place bandwidth probe: `a[i] = a[i]·s + t` over one large array. It is
/// sampled before every kernel and once after the last, and the report takes the best
/// sample: on a shared host one probe read 20.8 GB/s where others in the same hour
/// read 33–39, which made kernels look faster than the memory. The best sample makes
/// every fraction of the roofline a lower bound. Each sample allocates its array and
/// frees it before the kernel's grid exists, so the bench needs no more memory than
/// its largest grid (about 1 s of page clearing per sample at 256³).
struct Probe {
    len: usize,
    passes: usize,
    samples: Vec<f64>,
}

impl Probe {
    fn new(len: usize, passes: usize) -> Self {
        Probe {
            len,
            passes,
            samples: Vec::new(),
        }
    }

    /// Best-of-`passes` bandwidth in GB/s, recorded.
    fn sample(&mut self) {
        let mut a = crate::memory::filled_vec(self.len, 1.0f32);
        let mut best = f64::INFINITY;
        for _ in 0..self.passes {
            let t0 = Instant::now();
            a.par_chunks_mut(1 << 16).for_each(|c| {
                for v in c.iter_mut() {
                    *v = *v * 0.999_9 + 1e-4;
                }
            });
            best = best.min(t0.elapsed().as_secs_f64());
        }
        std::hint::black_box(&a);
        self.samples.push((2 * 4 * self.len) as f64 / best / 1e9);
    }

    fn best(&self) -> f64 {
        self.samples.iter().copied().fold(0.0, f64::max)
    }
}

fn measure<L: Lattice, S: Storage, C: Collision>(
    n: usize,
    col: &C,
    label: &str,
    min_seconds: f64,
    min_bursts: usize,
    probe: &mut Probe,
) -> Result<BenchRun, LbmError> {
    probe.sample();
    let mut g = Grid::<L, S>::new([n, n, n])?;
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                // A gentle non-uniform flow so no lane works on exact zeros.
                let u = 0.02 * ((x + 2 * y + 3 * z) % 7) as f32 / 7.0;
                g.set_equilibrium([x, y, z], 1.0, [u, 0.5 * u, 0.0])?;
            }
        }
    }
    for _ in 0..2 {
        g.step(col);
    }
    // Other processes share the cores: time bursts of two steps (one AA pair) and
    // keep the fastest, the one least disturbed; the bandwidth probe does the same.
    // A floor on the number of bursts as well as on the time gives the slow kernels
    // as many chances as the fast: with 2 s alone the cumulant at 256³ got 3 bursts
    // and BGK 10, and its best came out between 35 and 58 MLUPS from run to run. The
    // probe it is compared with takes the best of 110 passes; 24 bursts or more keep
    // the two samplings comparable (D3Q19 BGK at 256³: best of 10 bursts 170–177
    // MLUPS, of 35 bursts 208, same build, same minutes).
    let mut best = f64::INFINITY;
    let mut bursts = 0;
    let t0 = Instant::now();
    while bursts < min_bursts || t0.elapsed().as_secs_f64() < min_seconds {
        let tb = Instant::now();
        g.step(col);
        g.step(col);
        best = best.min(tb.elapsed().as_secs_f64());
        bursts += 1;
    }
    crate::DivergenceCheck::default().check(&g)?;
    let mlups = (g.cells() as f64 * 2.0) / best / 1e6;
    let bpu = Grid::<L, S>::bytes_per_update();
    Ok(BenchRun {
        lattice: L::NAME.to_string(),
        collision: label.to_string(),
        precision: S::NAME.to_string(),
        cells: g.cells(),
        mlups,
        bytes_per_update: bpu,
        // Set from the best probe once every kernel has run.
        fraction_of_roofline: f64::NAN,
    })
}

/// Measures every lattice × collision × precision kernel on a periodic cube of fluid,
/// with a bandwidth probe before each and after the last (see `Probe`).
pub fn run(opts: BenchOptions) -> Result<BenchReport, LbmError> {
    let n = opts
        .cells_per_side
        .unwrap_or(if opts.quick { 96 } else { 256 });
    if !(8..=1024).contains(&n) {
        return Err(LbmError::InvalidParameter {
            name: "bench cells_per_side",
            value: n as f64,
            fix: "use 8 to 1024 cells per side",
        });
    }
    // The probe array is as large as the biggest population set (D3Q27 FP32) so both
    // see the same memory level.
    let probe_len = (27 * n * n * n).max(1 << 22);
    let mut probe = Probe::new(probe_len, if opts.quick { 5 } else { 10 });
    let (secs, bursts) = if opts.quick { (0.3, 3) } else { (4.0, 24) };
    let bgk = Bgk::new(0.56)?;
    let trt = Trt::from_viscosity(0.02)?;
    let les = Trt::from_viscosity(1e-4)?.with_smagorinsky(0.16)?;
    // The production LES operator (Geier 2017 rates, third-order limiter) near τ = ½.
    let cumulant = Cumulant::new(CumulantParams::fourth_order(1.99)).map_err(|_| {
        LbmError::InvalidParameter {
            name: "bench cumulant omega",
            value: 1.99,
            fix: "internal: the bench's cumulant parameters must validate",
        }
    })?;
    let mut runs = vec![
        measure::<D3Q19, f32, _>(n, &bgk, "bgk", secs, bursts, &mut probe)?,
        measure::<D3Q19, f32, _>(n, &trt, "trt", secs, bursts, &mut probe)?,
        measure::<D3Q19, f32, _>(n, &les, "trt+smagorinsky", secs, bursts, &mut probe)?,
        measure::<D3Q19, F16s, _>(n, &bgk, "bgk", secs, bursts, &mut probe)?,
        measure::<D3Q19, F16s, _>(n, &trt, "trt", secs, bursts, &mut probe)?,
        measure::<D3Q27, f32, _>(n, &bgk, "bgk", secs, bursts, &mut probe)?,
        measure::<D3Q27, f32, _>(n, &trt, "trt", secs, bursts, &mut probe)?,
        measure::<D3Q27, f32, _>(n, &cumulant, "cumulant", secs, bursts, &mut probe)?,
        measure::<D3Q27, F16s, _>(n, &bgk, "bgk", secs, bursts, &mut probe)?,
        measure::<D3Q27, F16s, _>(n, &trt, "trt", secs, bursts, &mut probe)?,
    ];
    probe.sample();
    let bandwidth = probe.best();
    for r in &mut runs {
        r.fraction_of_roofline = r.mlups * 1e6 * r.bytes_per_update as f64 / (bandwidth * 1e9);
    }
    runs.shrink_to_fit();
    Ok(BenchReport {
        bandwidth_gbs: bandwidth,
        bandwidth_samples_gbs: probe.samples,
        threads: rayon::current_num_threads(),
        runs,
    })
}
