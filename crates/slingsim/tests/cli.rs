//! The command line: shipped cases check and run, `--set`, overwrite protection,
//! output files and columns, and sweeps.

mod common;

use common::*;

#[test]
fn shipped_cases_pass_check() {
    for name in ["conex-25mph", "conex-40mph", "pendulum", "spring-mass"] {
        let case = cases().join(format!("{name}.toml"));
        let o = slingsim(&["check", case.to_str().unwrap()], &[]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{name}: {}{}",
            out,
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            out.contains("Reynolds number") && out.contains("ok: the case can run"),
            "{out}"
        );
    }
}

/// The 25 mph case: Re = ρUℓ/μ = 1.225 · 11.176 · 0.20066 / 1.81e-5 = 151 777, and the
/// sling was sized for the paper's 2 s pitch period (compound pendulum).
#[test]
fn check_prints_reynolds_number_and_swing_period() {
    let case = cases().join("conex-25mph.toml");
    let o = slingsim(&["check", case.to_str().unwrap()], &[]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("ρUℓ/μ = 151777"), "{out}");
    assert!(out.contains("swing period 2.0000 s"), "{out}");
}

#[test]
fn run_writes_history_summary_and_plot_and_refuses_to_overwrite() {
    let dir = scratch("overwrite");
    let case = write(&dir, "c.toml", &conex_case("box-lbm.csv", 11.176, 1.0));
    let out = dir.join("run");
    let args = [
        "run",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let o = slingsim(&args, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "t,x,y,z,u,v,w,p,q,r,e0,e1,e2,e3,roll_deg,pitch_deg,yaw_deg,trailing_deg,fx_aero,fy_aero,fz_aero,mx_aero,my_aero,mz_aero,tension_1,tension_2,tension_3,tension_4"
    );
    // 1 s at 0.01 s cadence: rows at t = 0, 0.01, …, 1.
    assert_eq!(text.lines().count(), 1 + 101);
    let s = summary(&out);
    for key in [
        "mean_trailing_deg",
        "ns_bs_transition_s",
        "max_tension_n",
        "steps",
        "wall_s",
        "averaging_window",
    ] {
        assert!(s.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(s["steps"].as_u64(), Some(1000));
    assert!(std::fs::metadata(out.join("history.png")).unwrap().len() > 10_000);

    let again = slingsim(&args, &[]);
    assert_eq!(again.status.code(), Some(1));
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(err.contains("--force"), "{err}");
    let mut forced = args.to_vec();
    forced.push("--force");
    assert!(slingsim(&forced, &[]).status.success());
}

/// `--set` reaches the run: a different speed changes the drag and so the mean trailing
/// angle, and a different duration the step count.
#[test]
fn set_overrides_fields() {
    let dir = scratch("set");
    let case = write(&dir, "c.toml", &conex_case("box-drag-only.csv", 10.0, 6.0));
    let mut means = Vec::new();
    for (k, speed) in ["10", "20"].iter().enumerate() {
        let out = dir.join(format!("run{k}"));
        let set = format!("air.speed={speed}");
        ok(run_with(&case, &out, &[&set, "run.duration=5"]));
        let s = summary(&out);
        assert_eq!(s["steps"].as_u64(), Some(5000));
        assert!((s["speed_ms"].as_f64().unwrap() - speed.parse::<f64>().unwrap()).abs() < 1e-12);
        means.push(s["mean_trailing_deg"].as_f64().unwrap());
    }
    // Drag ∝ U²: about 4× the tangent at twice the speed.
    let ratio = means[1].to_radians().tan() / means[0].to_radians().tan();
    assert!((ratio - 4.0).abs() < 0.2, "tan ratio {ratio}");
}

/// The pendulum case swings with the period of a 1.025 m simple pendulum at 10°
/// amplitude, 2π √(ℓ/g)(1 + θ₀²/16) = 2.0354 s: measured from the downward zero
/// crossings of x over the run (tolerance 0.3 %: the box's inertia, 0.04 %, the cable
/// stretch, 0.01 %, and the 5 ms sampling interpolated linearly).
#[test]
fn pendulum_case_has_the_simple_pendulum_period() {
    let dir = scratch("pendulum");
    let out = dir.join("run");
    let case = cases().join("pendulum.toml");
    run_ok(&case, &out);
    let t = column(&out, "t");
    let x = column(&out, "x");
    let mut crossings = Vec::new();
    for k in 1..x.len() {
        if x[k - 1] < 0.0 && x[k] >= 0.0 {
            crossings.push(t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]));
        }
    }
    assert!(crossings.len() >= 4, "{crossings:?}");
    let period = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
    let expected = 2.0
        * std::f64::consts::PI
        * (1.025f64 / 9.80665).sqrt()
        * (1.0 + 10f64.to_radians().powi(2) / 16.0);
    assert!(
        (period / expected - 1.0).abs() < 3e-3,
        "period {period} vs {expected}"
    );
}

/// The spring–mass case is the paper's x = cos(5 t): after 10 s (≈ 8 periods) RK4 at
/// Δt = 1 ms has a phase error ~ (ωΔt)⁴ ω t/120 ≈ 3e-13 rad, so z(t) matches to 1e-6 m
/// (what is left is the body's rotation-free but not exactly 1-D start: none; 1e-6 is
/// the output's relative rounding margin).
#[test]
fn spring_mass_case_follows_the_analytic_cosine() {
    let dir = scratch("spring");
    let out = dir.join("run");
    let case = cases().join("spring-mass.toml");
    run_ok(&case, &out);
    let t = column(&out, "t");
    let z = column(&out, "z");
    let worst = t
        .iter()
        .zip(&z)
        .map(|(t, z)| (z - (5.0 * t).cos()).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "max |z − cos 5t| = {worst}");
}

#[test]
fn sweep_writes_one_row_per_point_with_params() {
    let dir = scratch("sweep");
    let case = write(&dir, "c.toml", &conex_case("box-drag-only.csv", 10.0, 6.5));
    let out = dir.join("sweep");
    let o = slingsim(
        &[
            "sweep",
            case.to_str().unwrap(),
            "--speeds",
            "5:15:5",
            "--param",
            "body.mass=1.0:2.0:1.0",
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "speed,mean_trailing_deg,ns_bs_transition_s,max_tension_n,body.mass,error"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    // Heavier load trails less at the same speed: tan θ = D/(m g).
    let mean = |speed: &str, mass: &str| -> f64 {
        rows.iter().find(|r| r[0] == speed && r[4] == mass).unwrap()[1]
            .parse()
            .unwrap()
    };
    assert!(mean("15", "2") < mean("15", "1"));
    assert!(mean("15", "1") > mean("5", "1"));
    assert!(out.join("sweep.png").exists());
}

/// A non-finite state stops the run with one line naming the time and the field, and
/// what was written stays: the history's header and first row, and the summary.
#[test]
fn divergence_stops_with_one_line_and_keeps_the_output() {
    let dir = scratch("divergence");
    let out = dir.join("run");
    let case = cases().join("spring-mass.toml");
    // 1e305 m/s: the cable length |d|² overflows in the first step.
    let o = run_with(&case, &out, &["initial.velocity_body=[0.0, 0.0, 1e305]"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr).trim_end().to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("diverged at t = 0.001000 s") && err.contains("velocity_body"),
        "{err}"
    );
    let text = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(text.lines().count(), 2, "header and the t = 0 row");
    let s = summary(&out);
    assert!(s["stopped"].as_str().unwrap().contains("diverged"));
}

/// The default initial state is the sling's static equilibrium: released there in still
/// air, the load stays put, with the legs straight to the gimbal and with a pendant
/// between hook and apex (massless apex solved by the cables crate). 1 µm: the Newton
/// solve stops at a force residual of 1e-10 × weight, i.e. ~1e-10 m at these stiffnesses;
/// 1 µm leaves room for the apex solver's own tolerance.
#[test]
fn load_released_at_the_computed_rest_state_stays_there() {
    let dir = scratch("rest");
    let case = write(&dir, "c.toml", &conex_case("box-drag-only.csv", 0.0, 1.0));
    for (k, extra) in [
        &[][..],
        &["sling.apex.pendant={ length = 0.5, stiffness = 20000.0, damping = 100.0 }"][..],
    ]
    .iter()
    .enumerate()
    {
        let out = dir.join(format!("run{k}"));
        ok(run_with(
            &case,
            &out,
            &[&["initial.yaw_deg=0"][..], extra].concat(),
        ));
        let z = column(&out, "z");
        let x = column(&out, "x");
        let dz = z.iter().fold(0.0f64, |a, v| a.max((v - z[0]).abs()));
        let dx = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(
            dz < 1e-6 && dx < 1e-9,
            "case {k}: moved dz = {dz} m, dx = {dx} m"
        );
        // Straight below the gimbal: 0.988 m, plus the stretched pendant in case 1.
        let depth = if k == 0 { 0.9883 } else { 0.9883 + 0.5 };
        assert!(
            (z[0] - depth).abs() < 5e-3,
            "case {k}: rest depth {} m",
            z[0]
        );
    }
}

/// The CONEX sling was sized for the paper's ≈ 2 s pitch period (§V.B.2) as a compound
/// pendulum about the gimbal. Released 3° aft in still air it must swing with that
/// period: 2π√((Iyy + m d²)/(m g d)) (1 + θ²/16) = 2.0003 s at d = 0.98835 m. Tolerance
/// 0.2 %: the legs stretch with the swing's tension changes (2.5 mm static) and the
/// zero crossings of the 10 ms samples are interpolated linearly.
#[test]
fn conex_sling_swings_with_the_papers_two_second_period() {
    let dir = scratch("conex-period");
    let out = dir.join("run");
    let case = cases().join("conex-25mph.toml");
    ok(run_with(
        &case,
        &out,
        &[
            "aero.model=none",
            "air.speed_mph=0",
            "initial.yaw_deg=0",
            "initial.trailing_deg=3",
            "run.duration=12",
        ],
    ));
    let t = column(&out, "t");
    let x = column(&out, "x");
    let mut up = Vec::new();
    for k in 1..x.len() {
        if x[k - 1] < 0.0 && x[k] >= 0.0 {
            up.push(t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]));
        }
    }
    assert!(up.len() >= 5, "{up:?}");
    let period = (up.last().unwrap() - up[0]) / (up.len() - 1) as f64;
    let expected = 2.0 * (1.0 + 3f64.to_radians().powi(2) / 16.0);
    assert!(
        (period / expected - 1.0).abs() < 2e-3,
        "period {period} s vs {expected} s"
    );
}
