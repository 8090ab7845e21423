use lbm::{Bgk, Collision, Grid, Lattice, Storage, Trt, D3Q19};
fn time<L: Lattice, S: Storage, C: Collision>(n: usize, col: &C, label: &str) {
    let mut g = Grid::<L, S>::new([n, n, n]).unwrap();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let u = 0.02 * ((x + 2 * y + 3 * z) % 7) as f32 / 7.0;
                g.set_equilibrium([x, y, z], 1.0, [u, 0.5 * u, 0.0])
                    .unwrap();
            }
        }
    }
    let steps = (4e8 / (n * n * n) as f64) as usize / 2 * 2 + 2;
    let mut best = f64::MAX;
    for _ in 0..3 {
        let t = std::time::Instant::now();
        for _ in 0..steps {
            g.step(col);
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    let ns = best * 1e9 / (steps * n * n * n) as f64;
    println!("{label} n={n}: {:.2} ns/cell {:.1} MLUPS", ns, 1e3 / ns);
}
fn main() {
    let t: usize = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    rayon::ThreadPoolBuilder::new()
        .num_threads(t)
        .build_global()
        .unwrap();
    let n: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    time::<D3Q19, f32, _>(n, &Bgk::new(0.56).unwrap(), "bgk");
    time::<D3Q19, f32, _>(n, &Trt::from_viscosity(0.02).unwrap(), "trt");
}
