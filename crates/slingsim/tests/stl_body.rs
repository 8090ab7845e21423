//! STL bodies end to end: cases/conex-25mph-stl.toml (the Table 2 box as a 12-triangle
//! mesh with the paper's mass and inertia) against cases/conex-25mph.toml, and a
//! coupled (lattice Boltzmann) run with the STL shape against the same run with the box.

mod common;

use std::path::Path;

use common::*;

/// The `[body]` table of the STL case, with the mesh path absolute (for a case
/// written elsewhere).
fn stl_body() -> String {
    let mesh = cases().join("data/conex-box.stl");
    format!(
        "[body]\nshape = \"stl\"\nmesh = \"{}\"\nmass = 1.490\ninertia = {{ ixx = 11.04e-3, iyy = 7.77e-3, izz = 10.49e-3 }}\ncg_offset = [0.0, 0.0, 0.0]\n\n",
        mesh.display()
    )
}

/// `text` with its `[body]` table (up to the next comment block) replaced by `body`.
fn with_body(text: &str, body: &str) -> String {
    let a = text.find("[body]").unwrap();
    let b = a + text[a..].find("# Sling geometry").unwrap();
    format!("{}{}{}", &text[..a], body, &text[b..])
}

fn rows(dir: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// Largest difference between two histories' first `n` rows, relative to each
/// column's largest magnitude (so angles, positions and tensions compare alike).
fn max_relative_difference(a: &[Vec<f64>], b: &[Vec<f64>], n: usize) -> f64 {
    assert!(
        a.len() >= n && b.len() >= n,
        "{} / {} rows",
        a.len(),
        b.len()
    );
    let cols = a[0].len();
    assert_eq!(cols, b[0].len());
    (0..cols)
        .map(|c| {
            let scale = a[..n].iter().map(|r| r[c].abs()).fold(1e-30, f64::max);
            a[..n]
                .iter()
                .zip(&b[..n])
                .map(|(x, y)| (x[c] - y[c]).abs() / scale)
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn check_line(case: &Path, starts: &str) -> String {
    let o = slingsim(&["check", case.to_str().unwrap()], &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .find(|l| l.trim_start().starts_with(starts))
        .unwrap_or_else(|| panic!("no `{starts}` line"))
        .to_string()
}

#[test]
fn stl_case_resolves_and_runs_like_the_box_case() {
    let boxed = cases().join("conex-25mph.toml");
    let stl = cases().join("conex-25mph-stl.toml");
    // Same Reynolds number (ℓ), reference area and rest state as `check` prints them.
    for line in ["Reynolds", "aerodynamic model", "rest:"] {
        assert_eq!(check_line(&boxed, line), check_line(&stl, line));
    }
    let body = check_line(&stl, "body:");
    assert!(
        body.contains("12 triangles") && body.contains("1.490000 kg"),
        "{body}"
    );

    let dir = scratch("stl-vs-box");
    let (a, b) = (dir.join("box"), dir.join("stl"));
    for (case, out) in [(&boxed, &a), (&stl, &b)] {
        ok(run_with(case, out, &["run.duration=1.0"]));
    }
    let (ra, rb) = (rows(&a), rows(&b));
    // The STL's corners are f32 (≤ 6e-8 relative off Table 2), so the reference area
    // and the leg-to-box check differ in the 8th digit; the loads differ by that and
    // the first second of swing carries it linearly. Measured: 2.3e-8 of each column's
    // range; 5e-8 allowed (a wrong reference dimension or moment centre is ≥ 1e-3).
    let d = max_relative_difference(&ra, &rb, 100);
    println!("STL vs box, first 100 rows: max relative difference {d:e}");
    assert!(d < 5e-8, "{d:e}");
    assert_eq!(column(&a, "t")[..100], column(&b, "t")[..100]);
}

#[test]
fn coupled_run_with_the_stl_shape_matches_the_box_shape() {
    let quick = std::fs::read_to_string(cases().join("conex-25mph-lbm-quick.toml")).unwrap();
    let dir = scratch("stl-coupled");
    let boxed = write(&dir, "box.toml", &quick);
    let stl = write(&dir, "stl.toml", &with_body(&quick, &stl_body()));
    let mut fx = Vec::new();
    for (case, out) in [(&boxed, dir.join("box")), (&stl, dir.join("stl"))] {
        ok(run_with(
            case,
            &out,
            &[
                TINY_COUPLED,
                &[
                    "aero.hold_time=0.02",
                    "run.duration=0.01",
                    "run.output_every=0.001",
                ],
            ]
            .concat(),
        ));
        assert_eq!(summary(&out)["aero_model"], "lbm");
        fx.push(rows(&out));
    }
    assert!(fx[0].len() >= 10 && fx[1].len() == fx[0].len());
    assert!(fx[1].iter().flatten().all(|v| v.is_finite()));
    // The mesh gives the box's solid cells and links (case::body tests), but the
    // lattice's dx follows the body length, which the STL's f32 corners shorten by
    // 2e-8 relative, so the two runs are not on exactly the same grid: the f32 flow
    // rounds differently and the two lattice forces differ by f32 rounding of the
    // drag (~1e-6 of it), not of each component. Against its own range a column the
    // symmetry keeps near zero shows that as a large fraction (mx_aero: 4e-7 N·m of a
    // 7e-6 N·m range, 6e-2), so each column is compared on the scale of its kind:
    // forces on the largest drag |fx|, moments on drag × body length L, positions on
    // L, velocities on U, rates on U/L, the quaternion on 1, angles on 1 rad,
    // tensions on the weight m g, t on its own range. Measured: 1.1e-6 (fy_aero);
    // 3e-6 allowed. Different solid cells or links would differ by ≥ 1e-3 of the drag.
    let (l, u, weight) = (0.23368, 25.0 * 0.44704, 1.490 * 9.80665);
    let header = header(&dir.join("box"));
    let k = header.iter().position(|h| h == "fx_aero").unwrap();
    let drag = fx[0].iter().map(|r| r[k].abs()).fold(0.0, f64::max);
    let scale = |name: &str, own: f64| match name {
        "t" => own,
        "x" | "y" | "z" => l,
        "u" | "v" | "w" => u,
        "p" | "q" | "r" => u / l,
        n if n.starts_with('e') => 1.0,
        n if n.ends_with("_deg") => 1f64.to_degrees(),
        n if n.starts_with('f') => drag,
        n if n.starts_with('m') => drag * l,
        n if n.starts_with("tension") => weight,
        n => panic!("history column {n} has no scale here"),
    };
    let (mut worst, mut at) = (0.0f64, "");
    for (c, name) in header.iter().enumerate() {
        let own = fx[0].iter().map(|r| r[c].abs()).fold(1e-30, f64::max);
        let s = scale(name, own);
        for (a, b) in fx[0].iter().zip(&fx[1]) {
            let d = (a[c] - b[c]).abs() / s;
            if d > worst {
                (worst, at) = (d, name);
            }
        }
    }
    let d = max_relative_difference(&fx[0], &fx[1], fx[0].len());
    let fxa = column(&dir.join("stl"), "fx_aero");
    let fxb = column(&dir.join("box"), "fx_aero");
    let mean = |v: &[f64]| v[1..].iter().sum::<f64>() / (v.len() - 1) as f64;
    println!(
        "coupled STL vs box: largest difference {worst:e} of its kind's scale ({at}); {d:e} of a column's own range; mean fx_aero {} vs {} N",
        mean(&fxa),
        mean(&fxb)
    );
    assert!(worst < 3e-6, "{at}: {worst:e} of its scale");
    // The mean drag agrees to 7e-8 relative (measured); 2e-7 allowed.
    assert!(mean(&fxa) < 0.0, "{fxa:?}");
    assert!(
        (mean(&fxa) - mean(&fxb)).abs() < 2e-7 * mean(&fxb).abs(),
        "{} vs {}",
        mean(&fxa),
        mean(&fxb)
    );
}

/// Column names of history.csv in `dir`.
fn header(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect()
}
