//! Shared helpers of the slingsim integration tests: a valid base case, scratch
//! folders, and running the binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository's coefficient tables.
pub fn tables() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/tables")
}

/// The repository's shipped cases.
pub fn cases() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases")
}

/// A fresh scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("slingsim-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The CONEX box of the paper's Table 2 on the four-leg gimbal sling of
/// cases/conex-25mph.toml, with `table` (a file in data/tables) and speed in m/s.
pub fn conex_case(table: &str, speed: f64, duration: f64) -> String {
    let table = tables().join(table);
    format!(
        r#"
[body]
shape = "box"
length = 0.23368
width = 0.16764
height = 0.17145
mass = 1.490
inertia = {{ ixx = 11.04e-3, iyy = 7.77e-3, izz = 10.49e-3 }}

[sling.apex]
hook = {{ kind = "fixed", point = [0.0, 0.0, 0.0] }}
[[sling.legs]]
length = 0.91154
stiffness = 1500.0
damping = 50.0
load = {{ kind = "body", point = [0.11684, 0.08382, -0.085725] }}
[[sling.legs]]
length = 0.91154
stiffness = 1500.0
damping = 50.0
load = {{ kind = "body", point = [0.11684, -0.08382, -0.085725] }}
[[sling.legs]]
length = 0.91154
stiffness = 1500.0
damping = 50.0
load = {{ kind = "body", point = [-0.11684, -0.08382, -0.085725] }}
[[sling.legs]]
length = 0.91154
stiffness = 1500.0
damping = 50.0
load = {{ kind = "body", point = [-0.11684, 0.08382, -0.085725] }}

[air]
speed = {speed}

[aero]
model = "quasi-steady"
table = "{table}"

[integrator]
scheme = "rk4"
dt = 1e-3

[initial]
yaw_deg = 2.0

[run]
duration = {duration}
output_every = 0.01
"#,
        table = table.display()
    )
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs the slingsim binary with `args` and extra environment variables.
pub fn slingsim(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_slingsim"));
    c.args(args).env("RUST_LOG", "warn");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("cannot start slingsim")
}

/// A value of `summary.json` in `dir`.
pub fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// One column of `history.csv` in `dir`.
pub fn column(dir: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

/// The tiny coupled grid of the lattice Boltzmann tests, as `--set` values: the quick
/// coupled case (cases/conex-25mph-lbm-quick.toml) at 8 cells per body length in a
/// 4 × 3 × 3 L box, 34 × 26 × 26 cells, the inlet 1.5 L upstream of the body. Hold
/// time and duration are each test's own.
pub const TINY_COUPLED: &[&str] = &[
    "aero.cells_per_length=8",
    "aero.domain_lengths=[4.0, 3.0, 3.0]",
    "aero.upstream_lengths=1.5",
];

/// `o`, after failing the test with its stderr unless the command succeeded.
pub fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// Runs `slingsim run CASE --out OUT --set S ...` with one `--set` per entry of
/// `sets`, in order; the caller checks the outcome.
pub fn run_with(case: &Path, out: &Path, sets: &[&str]) -> Output {
    let mut args = vec![
        "run",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    slingsim(&args, &[])
}

/// Runs `slingsim run --resume DIR --set S ...`; the caller checks the outcome.
pub fn resume(dir: &Path, sets: &[&str]) -> Output {
    let mut args = vec!["run", "--resume", dir.to_str().unwrap()];
    for s in sets {
        args.extend(["--set", s]);
    }
    slingsim(&args, &[])
}

/// summary.json in `dir` without the wall-clock fields, which no two runs share.
pub fn summary_without_timing(dir: &Path) -> serde_json::Value {
    let mut s = summary(dir);
    let m = s.as_object_mut().unwrap();
    m.remove("wall_s").unwrap();
    m.remove("speed_vs_real_time").unwrap();
    s
}

/// The runs in `a` and `b` wrote the same history.csv bytes and the same summary
/// (wall-clock fields aside).
pub fn assert_same_run(a: &Path, b: &Path) {
    let (ha, hb) = (
        std::fs::read(a.join("history.csv")).unwrap(),
        std::fs::read(b.join("history.csv")).unwrap(),
    );
    assert_eq!(ha.len(), hb.len(), "history.csv lengths differ");
    assert!(ha == hb, "history.csv differs");
    assert_eq!(summary_without_timing(a), summary_without_timing(b));
}

/// Runs `slingsim run CASE --out OUT` and fails the test with its stderr unless it
/// succeeded.
pub fn run_ok(case: &Path, out: &Path) -> Output {
    let o = slingsim(
        &[
            "run",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// Every line of history.csv in `dir` is whole and parses as numbers, with the
/// header's width; returns the number of rows.
pub fn assert_history_parses(dir: &Path) -> usize {
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert!(text.ends_with('\n'), "partial last line");
    let width = text.lines().next().unwrap().split(',').count();
    for l in text.lines().skip(1) {
        let v: Vec<f64> = l.split(',').map(|f| f.parse().unwrap()).collect();
        assert_eq!(v.len(), width, "{l}");
    }
    text.lines().count() - 1
}

/// Starts `slingsim run CASE --out OUT --set S ...`, waits (polling every `poll_ms`)
/// until its second checkpoint file (`checkpoint.prev.bin`) exists, lets it run
/// `settle_ms` more, and kills it with SIGKILL. Fails the test if the run ends on its
/// own first or writes no second checkpoint within `limit_s` seconds.
pub fn run_and_kill_after_checkpoint(
    case: &Path,
    out: &Path,
    sets: &[&str],
    (poll_ms, settle_ms, limit_s): (u64, u64, u64),
) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_slingsim"));
    c.args([
        "run",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    for s in sets {
        c.args(["--set", s]);
    }
    let mut child = c
        .env("RUST_LOG", "warn")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !out.join("checkpoint.prev.bin").exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run finished before it could be killed"
        );
        assert!(
            started.elapsed().as_secs() < limit_s,
            "no checkpoint written"
        );
        std::thread::sleep(std::time::Duration::from_millis(poll_ms));
    }
    std::thread::sleep(std::time::Duration::from_millis(settle_ms));
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(
        status.signal(),
        Some(9),
        "the run ended on its own: {status}"
    );
}
