//! Checkpoint and restart through the binary (docs/checkpoint.md): a stopped or killed
//! run resumed with `run --resume DIR` gives byte for byte the history and summary of
//! the uninterrupted run; damaged checkpoints fall back or are refused; an edited case
//! is refused naming the field. Exact equality is the only tolerance: the loop is
//! deterministic, so any lost state (AB history, apex warm start, event series) shows
//! as a changed byte.

mod common;

use common::*;
use std::path::{Path, PathBuf};

/// The CONEX box at 25 mph (quasi-steady, provisional table), 6 s: long enough for a
/// mean trailing angle over two swing periods, so the restored event series matter.
/// The provisional table, not the shipped box-lbm.csv, because the box stays narrow
/// side forward with it: box-lbm.csv turns it broad side forward at 1.6 s, before any
/// whole swing period, and leaves `mean_trailing_deg` null.
fn conex(dir: &Path) -> PathBuf {
    write(
        dir,
        "conex.toml",
        &conex_case("box-provisional.csv", 11.176, 6.0),
    )
}

/// Full run vs a run stopped at 2.345 s (off the 0.01 s output cadence, so its last
/// row must be dropped on resume), extended to 4.1 s, then to 6 s.
fn stop_and_resume_matches(name: &str, scheme: &[&str]) {
    let dir = scratch(name);
    let case = conex(&dir);
    let mut set = vec!["run.checkpoint_every=1"];
    set.extend(scheme);
    let (full, part) = (dir.join("full"), dir.join("part"));
    ok(run_with(&case, &full, &set));
    let mut short = set.clone();
    short.push("run.duration=2.345");
    ok(run_with(&case, &part, &short));
    assert!(part.join("checkpoint.bin").exists() && part.join("case.toml").exists());
    ok(resume(&part, &["run.duration=4.1"]));
    ok(resume(&part, &["run.duration=6"]));
    assert_same_run(&full, &part);
    let s = summary(&full);
    assert_eq!(s["steps"], 6000);
    assert!(s["mean_trailing_deg"].is_f64(), "{s}");
}

#[test]
fn stop_and_resume_is_bit_identical_rk4() {
    stop_and_resume_matches("resume-rk4", &[]);
}

/// AB5 carries four past derivatives; a resume that lost them would restart the
/// scheme and change the next steps.
#[test]
fn stop_and_resume_is_bit_identical_ab5_history_survives() {
    // ab5 needs dt/3 on this sling (check's stability rule).
    stop_and_resume_matches(
        "resume-ab5",
        &["integrator.scheme=ab5", "integrator.substeps=3"],
    );
}

/// SIGKILL after a checkpoint: history.csv is whole lines, and the resumed run equals
/// the uninterrupted one. 400 s of CONEX (≈ 2–5 s of wall time here); the test takes
/// ≈ 10 s on the loaded 2-core machine.
#[test]
fn sigkill_mid_run_then_resume_completes_identically() {
    let dir = scratch("resume-kill");
    let case = write(
        &dir,
        "long.toml",
        &conex_case("box-provisional.csv", 11.176, 400.0),
    );
    let set = ["run.checkpoint_every=5"];
    let killed = dir.join("killed");
    run_and_kill_after_checkpoint(&case, &killed, &set, (5, 30, 120));
    let rows = assert_history_parses(&killed);
    assert!(rows > 1000 && rows < 40_001, "{rows} rows at the kill");

    ok(resume(&killed, &[]));
    let full = dir.join("full");
    ok(run_with(&case, &full, &set));
    assert_same_run(&full, &killed);
}

fn flip_middle_byte(path: &Path) {
    let mut b = std::fs::read(path).unwrap();
    let mid = b.len() / 2;
    b[mid] ^= 0x40;
    std::fs::write(path, b).unwrap();
}

#[test]
fn damaged_checkpoint_falls_back_to_previous_or_is_refused() {
    let dir = scratch("resume-damaged");
    let case = conex(&dir);
    let set = ["run.checkpoint_every=1"];
    let full = dir.join("full");
    ok(run_with(&case, &full, &set));
    let part_of = |name: &str| {
        let p = dir.join(name);
        ok(run_with(&case, &p, &[set[0], "run.duration=2.345"]));
        p
    };

    // Current damaged: resumes from the previous one (step 2000) with a warning, and is
    // still the same run.
    let one = part_of("one");
    flip_middle_byte(&one.join("checkpoint.bin"));
    let o = ok(resume(&one, &["run.duration=6"]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("checksum mismatch") && err.contains("checkpoint.prev.bin at step 2000"),
        "{err}"
    );
    assert_same_run(&full, &one);

    // Both damaged: refused in one line, files untouched.
    let both = part_of("both");
    let before = std::fs::read(both.join("history.csv")).unwrap();
    flip_middle_byte(&both.join("checkpoint.bin"));
    flip_middle_byte(&both.join("checkpoint.prev.bin"));
    let o = resume(&both, &["run.duration=6"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("checksum mismatch") && err.contains("restart the run"),
        "{err}"
    );
    assert_eq!(std::fs::read(both.join("history.csv")).unwrap(), before);
}

#[test]
fn edited_case_or_other_changes_are_refused_naming_the_field() {
    let dir = scratch("resume-mismatch");
    let case = conex(&dir);
    let part = dir.join("part");
    ok(run_with(&case, &part, &["run.duration=2.345"]));
    let copy = part.join("case.toml");
    let text = std::fs::read_to_string(&copy).unwrap();
    assert!(text.contains("mass = 1.49\n"), "{text}");
    std::fs::write(&copy, text.replace("mass = 1.49\n", "mass = 1.6\n")).unwrap();
    let o = resume(&part, &["run.duration=6"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("body.mass: 1.49 in the checkpoint, 1.6 now") && err.contains("run.duration"),
        "{err}"
    );
    std::fs::write(&copy, &text).unwrap();

    let o = resume(&part, &["air.speed=20"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("only run.duration"),
        "{err}"
    );

    // Nothing left to run: the duration must go beyond the checkpoint.
    let o = resume(&part, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("does not go beyond"),
        "{err}"
    );

    // A run without checkpoints cannot be resumed.
    let off = dir.join("off");
    ok(run_with(
        &case,
        &off,
        &["run.checkpoint_every=0", "run.duration=1"],
    ));
    let o = resume(&off, &["run.duration=2"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("nothing to resume"),
        "{err}"
    );

    // The coefficient table's contents are part of the case.
    let table = dir.join("table.csv");
    std::fs::copy(tables().join("box-provisional.csv"), &table).unwrap();
    let own = write(
        &dir,
        "own.toml",
        &conex_case("box-provisional.csv", 11.176, 2.0).replace(
            tables().join("box-provisional.csv").to_str().unwrap(),
            table.to_str().unwrap(),
        ),
    );
    let t = dir.join("t");
    ok(run_with(&own, &t, &[]));
    let csv = std::fs::read_to_string(&table).unwrap();
    std::fs::write(&table, csv + "\n").unwrap();
    let o = resume(&t, &["run.duration=3"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("files.aero.table"),
        "{err}"
    );

    // A fresh --force run removes the old run's checkpoints.
    let p = dir.join("p2");
    ok(run_with(&case, &p, &["run.duration=1"]));
    assert!(p.join("checkpoint.bin").exists());
    let o = slingsim(
        &[
            "run",
            case.to_str().unwrap(),
            "--out",
            p.to_str().unwrap(),
            "--force",
            "--set",
            "run.checkpoint_every=0",
        ],
        &[],
    );
    ok(o);
    assert!(!p.join("checkpoint.bin").exists());
}

/// The STL mesh is part of the case: a resume after the mesh file was edited (here
/// scaled by 2, which changed the max tension from 3.86 to 6.70 N in the report of
/// issue 18) is refused naming `files.body.mesh`, and the same run resumes once the
/// mesh is put back.
#[test]
fn edited_stl_mesh_is_refused_on_resume() {
    let dir = scratch("resume-mesh");
    let mesh = dir.join("box.stl");
    std::fs::copy(cases().join("data/conex-box.stl"), &mesh).unwrap();
    let text = std::fs::read_to_string(cases().join("conex-25mph-stl.toml"))
        .unwrap()
        .replace("data/conex-box.stl", mesh.to_str().unwrap())
        .replace(
            "\"../data/tables/",
            &format!("\"{}/", tables().to_str().unwrap()),
        );
    let case = write(&dir, "stl.toml", &text);
    let part = dir.join("part");
    ok(run_with(&case, &part, &["run.duration=0.5"]));
    let original = std::fs::read_to_string(&mesh).unwrap();
    let scaled: String = original
        .lines()
        .map(|l| match l.trim().strip_prefix("vertex ") {
            Some(v) => {
                let xyz: Vec<String> = v
                    .split_whitespace()
                    .map(|x| (2.0 * x.parse::<f64>().unwrap()).to_string())
                    .collect();
                format!("      vertex {}\n", xyz.join(" "))
            }
            None => format!("{l}\n"),
        })
        .collect();
    std::fs::write(&mesh, scaled).unwrap();
    let o = resume(&part, &["run.duration=1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("files.body.mesh"),
        "{err}"
    );
    std::fs::write(&mesh, original).unwrap();
    ok(resume(&part, &["run.duration=1"]));
}
