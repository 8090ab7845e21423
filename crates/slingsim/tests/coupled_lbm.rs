//! The two-way coupled run (`aero.model = "lbm"`) end to end on a tiny grid: it runs,
//! writes the quasi-steady outputs, and its frozen aerodynamic force has the drag's
//! direction and order of magnitude (frames and units of the lattice→body mapping).

mod common;

use std::path::PathBuf;

use common::*;

/// Runs the quick coupled case on the tiny grid (`TINY_COUPLED`) into a fresh
/// `name` folder, the body held 0.1 s (five flow-through times L/U of the box, to set
/// up the wake) and then `extra` (duration, output cadence, collision); fails the
/// test unless the run succeeds. Returns the folder.
fn tiny_run(name: &str, extra: &[&str]) -> PathBuf {
    let case = cases().join("conex-25mph-lbm-quick.toml");
    let dir = scratch(name);
    let o = run_with(
        &case,
        &dir,
        &[TINY_COUPLED, &["aero.hold_time=0.1"], extra].concat(),
    );
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    dir
}

#[test]
fn coupled_lbm_run_gives_a_bluff_body_drag_in_body_axes() {
    // TRT + Smagorinsky (D3Q19): the shipped cases run the cumulant, tested below.
    let dir = tiny_run(
        "coupled-lbm-tiny",
        &[
            "run.duration=0.02",
            "run.output_every=0.001",
            "aero.collision=trt",
            "aero.smagorinsky=0.2",
        ],
    );
    let s = summary(&dir);
    assert_eq!(s["aero_model"], "lbm");
    let fx = column(&dir, "fx_aero");
    let t = column(&dir, "t");
    assert!(fx.len() >= 5 && t[0] == 0.0);
    // Narrow side forward with 2° yaw: body x is (nearly) upstream, +x_W, and the air
    // moves along −x_W, so the drag is along −x_B. C_D on the front area W·H: a
    // sharp-edged box has ~1 (Hoerner), the 11-cell quick case gives 0.9–1.2; on this
    // 8-cell grid, in a short box whose start-up pressure waves still slosh (the
    // force swings by a factor ~5 over a few ms), only the mean over the 20 ms after
    // release and the band 0.3–3 are claimed: a wrong frame flips the sign, a wrong
    // unit factor is off by orders of magnitude.
    let (w, h, u, rho) = (0.16764, 0.17145, 25.0 * 0.44704, 1.225);
    let q_s = 0.5 * rho * u * u * w * h;
    let mean = fx[1..].iter().sum::<f64>() / (fx.len() - 1) as f64;
    let cd = -mean / q_s;
    println!(
        "tiny coupled run: mean C_D = {cd:.3} over {} rows",
        fx.len() - 1
    );
    assert!((0.3..3.0).contains(&cd), "C_D = {cd} (mean fx = {mean} N)");
}

#[test]
fn coupled_lbm_runs_with_the_d3q27_cumulant() {
    // `aero.collision = "cumulant"` switches the flow to D3Q27 and the fast-kernel
    // cumulant operator. The same tiny grid as above, a short hold and a few coupled
    // steps: the run must finish with finite, drag-directed (negative fx_aero) rows.
    let dir = tiny_run(
        "coupled-lbm-cumulant",
        &[
            "aero.collision=cumulant",
            "run.duration=0.005",
            "run.output_every=0.001",
        ],
    );
    let fx = column(&dir, "fx_aero");
    assert!(fx.len() >= 3, "{} rows", fx.len());
    assert!(fx.iter().all(|v| v.is_finite()));
    // After the hold the wake exists: the mean force is drag, along −x_B.
    let mean = fx[1..].iter().sum::<f64>() / (fx.len() - 1) as f64;
    println!("tiny coupled cumulant run: mean fx_aero = {mean:.3} N");
    assert!(mean < 0.0, "mean fx_aero = {mean} N");
}

#[test]
fn sweep_of_a_coupled_case_runs_the_flow_at_each_point() {
    // Issue 18: `sweep` on an `aero.model = "lbm"` case ran the quasi-steady loop
    // with no aerodynamics (static tension 3.699 N, no trailing angle). Each point must
    // be the coupled run itself: its max tension equals, bit for bit, that of `run` on
    // the same case; the cost estimate comes first and each point logs its progress.
    let case = cases().join("conex-25mph-lbm-quick.toml");
    let dir = scratch("coupled-sweep");
    let sets = [
        TINY_COUPLED,
        &[
            "aero.hold_time=0.01",
            "run.duration=0.01",
            "run.output_every=0.001",
        ],
    ]
    .concat();
    let run = dir.join("run");
    ok(run_with(&case, &run, &sets));
    let out = dir.join("sweep");
    let mut args = vec![
        "sweep",
        case.to_str().unwrap(),
        "--speeds",
        "25",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in &sets {
        args.extend(["--set", s]);
    }
    let o = ok(slingsim(&args, &[("RUST_LOG", "info")]));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stdout.contains("lbm cost:"), "{stdout}");
    assert!(stderr.contains("point 1/1"), "{stderr}");
    let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == "max_tension_n").unwrap();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let swept: f64 = row[k].parse().unwrap();
    let ran = summary(&run)["max_tension_n"].as_f64().unwrap();
    assert_eq!(swept, ran, "sweep {swept} N, run {ran} N");
}

#[test]
fn static_off_a_terminal_logs_progress_lines() {
    // Issue 18: `static` with its stderr not a terminal printed nothing for minutes.
    // Off a terminal (the test's pipe) it must log, per attitude, the flow times done,
    // the current mean coefficients and an ETA, as `run` logs its progress.
    let case = cases().join("conex-25mph-lbm-quick.toml");
    let out = scratch("static-progress");
    let mut args = vec![
        "static",
        case.to_str().unwrap(),
        "--yaw",
        "10",
        "--max-flow-times",
        "3",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in TINY_COUPLED {
        args.extend(["--set", s]);
    }
    let o = ok(slingsim(&args, &[("RUST_LOG", "info")]));
    let stderr = String::from_utf8_lossy(&o.stderr);
    // The attitude's first report comes in the inlet ramp; its last one has the means.
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("yaw 10 pitch 0") && l.contains("flow times done"))
        .collect();
    assert!(lines.len() >= 2, "progress lines:\n{stderr}");
    let last = lines[lines.len() - 1];
    assert!(
        last.contains("3.0 of ≤ 3 flow times done")
            && last.contains("(mean since the ramp)")
            && last.contains("ETA"),
        "{last}"
    );
}
