//! Checkpoint and restart of coupled (lattice Boltzmann) runs through the binary
//! (docs/checkpoint.md): a coupled run stopped and resumed, or killed and resumed, writes
//! the same history.csv bytes and summary as the uninterrupted run; damaged or foreign
//! checkpoints are refused with their reason; a diverging flow stops naming step, time
//! and cell and leaves the last good checkpoint and readable output. Exact equality is
//! the only tolerance: the flow and the dynamics are deterministic, so any state lost
//! in the checkpoint (populations, AA parity, the body's voxelisation and wall rules, the
//! pair-averaged force, the AB history) shows as a changed byte.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Output;

/// The quick coupled case on the tiny grid of common (34 × 26 × 26: 8 cells per body
/// length, the box ≈ 270 solid cells), a 10 ms hold, flow dt = 2.61e-4 s; history every
/// 4 flow steps, checkpoints every 8. `TINY` follows `TINY_COUPLED` on the command line.
const TINY: [&str; 5] = [
    "aero.hold_time=0.01",
    "run.output_every=0.001",
    "run.checkpoint_every=0.002",
    "run.duration=0.03",
    "initial.yaw_deg=10",
];

fn quick() -> PathBuf {
    cases().join("conex-25mph-lbm-quick.toml")
}

fn run(out: &Path, set: &[&str]) -> Output {
    run_with(&quick(), out, &[TINY_COUPLED, &TINY, set].concat())
}

/// Full run (115 flow steps) vs one stopped at 51 steps (off the 4-step output cadence,
/// so its last row must go) and resumed to the end.
fn stop_and_resume_matches(name: &str, scheme: &str) {
    let dir = scratch(name);
    let (full, part) = (dir.join("full"), dir.join("part"));
    ok(run(&full, &[scheme]));
    ok(run(&part, &[scheme, "run.duration=0.0133"]));
    assert!(part.join("checkpoint.bin").exists());
    ok(resume(&part, &["run.duration=0.03"]));
    assert_same_run(&full, &part);
    let s = summary(&full);
    assert_eq!(s["steps"], 115, "{s}");
    assert_eq!(s["aero_model"], "lbm");
    // The flow did push the box (so the equality above covers a live flow force): the
    // mean over the rows after release is a drag along −x_B (measured −6.1 N for ab5;
    // start-up pressure waves make single rows swing, even to positive values).
    let fx = column(&full, "fx_aero");
    let mean = fx[1..].iter().sum::<f64>() / (fx.len() - 1) as f64;
    assert!(
        mean < -1.0,
        "mean fx_aero = {mean} N: drag along -x_B expected"
    );
}

/// The checkpoint written right after the hold is at coupling step 0: a run killed
/// before its next checkpoint resumes from it, and must go on from the held flow, not
/// hold it a second time (it did: the history changed from the second row on).
#[test]
fn coupled_resume_from_the_checkpoint_after_the_hold_does_not_hold_again() {
    let dir = scratch("coupled_resume_after_hold");
    let (full, part) = (dir.join("full"), dir.join("part"));
    ok(run(&full, &["run.duration=0.005"]));
    // One flow step (the shortest run), then back to its step-0 checkpoint, as if the
    // run had been killed before the step-1 checkpoint replaced it.
    ok(run(&part, &["run.duration=0.00001"]));
    std::fs::copy(
        part.join("checkpoint.prev.bin"),
        part.join("checkpoint.bin"),
    )
    .unwrap();
    ok(resume(&part, &["run.duration=0.005"]));
    assert_same_run(&full, &part);
}

/// AB5 (the quick case's scheme) carries four past derivatives across the checkpoint.
#[test]
fn coupled_stop_and_resume_is_bit_identical_ab5() {
    stop_and_resume_matches("coupled-resume-ab5", "integrator.scheme=ab5");
}

#[test]
fn coupled_stop_and_resume_is_bit_identical_rk4_live() {
    stop_and_resume_matches("coupled-resume-rk4", "integrator.scheme=rk4-live");
}

/// SIGKILL after two checkpoints: history.csv is whole lines, and the resumed run
/// equals the uninterrupted one.
#[test]
fn coupled_sigkill_mid_run_then_resume_completes_identically() {
    let dir = scratch("coupled-resume-kill");
    let killed = dir.join("killed");
    let sets = [TINY_COUPLED, &TINY, &["run.duration=0.1"]].concat();
    run_and_kill_after_checkpoint(&quick(), &killed, &sets, (2, 20, 300));
    let rows = assert_history_parses(&killed);
    assert!((2..97).contains(&rows), "{rows} rows at the kill");

    ok(resume(&killed, &[]));
    let full = dir.join("full");
    ok(run(&full, &["run.duration=0.1"]));
    assert_same_run(&full, &killed);
}

fn flip_byte_at(path: &Path, frac: f64) {
    let mut b = std::fs::read(path).unwrap();
    let k = (b.len() as f64 * frac) as usize;
    b[k] ^= 0x40;
    std::fs::write(path, b).unwrap();
}

#[test]
fn coupled_damaged_or_foreign_checkpoint_is_refused_with_its_reason() {
    let dir = scratch("coupled-resume-damaged");
    let full = dir.join("full");
    ok(run(&full, &[]));
    let part_of = |name: &str| {
        let p = dir.join(name);
        ok(run(&p, &["run.duration=0.0133"]));
        p
    };

    // A flipped population byte in the current file: the previous checkpoint (step 48)
    // is used, with a warning, and the run is still the same run.
    let one = part_of("one");
    flip_byte_at(&one.join("checkpoint.bin"), 0.5);
    let o = ok(resume(&one, &["run.duration=0.03"]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("checksum mismatch") && err.contains("checkpoint.prev.bin at step 48"),
        "{err}"
    );
    assert_same_run(&full, &one);

    // Both damaged: refused in one line naming the damage, history untouched.
    let both = part_of("both");
    let before = std::fs::read(both.join("history.csv")).unwrap();
    flip_byte_at(&both.join("checkpoint.bin"), 0.3);
    flip_byte_at(&both.join("checkpoint.prev.bin"), 0.7);
    let o = resume(&both, &["run.duration=0.03"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("checksum mismatch") && err.contains("restart the run"),
        "{err}"
    );
    assert_eq!(std::fs::read(both.join("history.csv")).unwrap(), before);

    // Another grid: the case copy edited to 9 cells per length is refused by name.
    let copy = one.join("case.toml");
    let text = std::fs::read_to_string(&copy).unwrap();
    assert!(text.contains("cells_per_length = 8"), "{text}");
    std::fs::write(
        &copy,
        text.replace("cells_per_length = 8", "cells_per_length = 9"),
    )
    .unwrap();
    let o = resume(&one, &["run.duration=0.04"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("aero.cells_per_length: 8 in the checkpoint, 9 now"),
        "{err}"
    );
}

/// `check` on a coupled case reports the flow's cost and the checkpoint size, not the
/// quasi-steady loop's "run cost" (which times steps without any flow).
#[test]
fn check_of_a_coupled_case_reports_flow_cost_and_checkpoint_size() {
    let q = quick();
    let mut args = vec!["check", q.to_str().unwrap()];
    for s in TINY_COUPLED.iter().chain(&TINY) {
        args.extend(["--set", s]);
    }
    let o = ok(slingsim(&args, &[]));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains("run cost"), "{out}");
    assert!(out.contains("lbm cost:"), "{out}");
    // 34·26·26 = 22 984 cells: the case's cumulant runs D3Q27, and 27 populations of
    // 4 bytes over the padded stride (23 984 cells) are 2.47 MiB.
    assert!(
        out.contains("MiB per file on disk (populations 2.5 MiB"),
        "{out}"
    );
}

/// A flow made to blow up (no LES model, BGK at τ − ½ = 1e-5, Mach 0.2, no-slip tunnel
/// walls; measured: diverges in coupling step ≈ 357 of this grid, at an inlet-corner
/// cell) stops naming the coupling step, time, lattice step and cell; the checkpoint
/// before it is kept (a resume from it meets the same divergence at the same step,
/// so it was good and is exact), history.csv parses and summary.json says why it stopped.
#[test]
fn coupled_divergence_stops_naming_step_and_cell_and_keeps_last_good_checkpoint() {
    let dir = scratch("coupled-resume-diverge");
    let out = dir.join("d");
    let blow = [
        "aero.hold_time=0.002",
        "aero.lattice_speed=0.115",
        "aero.smagorinsky=0",
        "aero.collision=bgk",
        "aero.sides=tunnel",
        "run.duration=0.12",
    ];
    let o = run(&out, &blow);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .find(|l| l.contains("flow solver stopped"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        line.contains("coupling step")
            && line.contains("(t = ")
            && line.contains("flow diverged by step")
            && line.contains("at cell (")
            && line.contains("output so far kept"),
        "{line}"
    );
    let stopped = summary(&out)["stopped"].as_str().unwrap().to_string();
    assert!(line.contains(&stopped), "{stopped} vs {line}");
    assert!(assert_history_parses(&out) > 10);
    assert!(out.join("checkpoint.bin").exists());
    // The same divergence from the kept checkpoint: same message, same step.
    let o = resume(&out, &[]);
    assert!(!o.status.success());
    let again = String::from_utf8_lossy(&o.stderr);
    assert!(again.contains(&stopped), "{again}\nvs\n{stopped}");
}
