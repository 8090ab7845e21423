//! Coefficient tables: validation errors, shipped tables, interpolation.

use aero::{BoxReference, CoefficientTable, TableError, MAX_GAP_DEG};

fn shipped(name: &str) -> CoefficientTable {
    let path = format!("{}/../../data/tables/{name}", env!("CARGO_MANIFEST_DIR"));
    CoefficientTable::from_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// A valid 0–90° table every 10°, with `edit` applied to the text.
fn table_text(edit: impl Fn(String) -> String) -> String {
    let mut s = String::from("# provenance line\nyaw_deg,cd,cy,cn,cd_rms,st\n");
    for b in (0..=90).step_by(10) {
        let r = (b as f64).to_radians();
        s += &format!(
            "{b},{:.6},{:.6},{:.6},0.01,0.12\n",
            1.0 + 0.2 * (2.0 * r).sin().powi(2),
            0.1 * (2.0 * r).sin(),
            -0.05 * (4.0 * r).sin()
        );
    }
    edit(s)
}

fn parse(text: &str) -> Result<CoefficientTable, TableError> {
    CoefficientTable::from_csv_str("test.csv", text)
}

#[test]
fn valid_table_with_comments_and_extra_columns_is_read() {
    let t = parse(&table_text(|s| s)).unwrap();
    assert_eq!(t.yaw_nodes_deg().len(), 10);
    assert!(t.column("cl").is_none());
}

#[test]
fn every_shipped_table_is_valid() {
    for name in [
        "box-lbm.csv",
        "box-provisional.csv",
        "box-drag-only.csv",
        "box-unstable.csv",
    ] {
        let t = shipped(name);
        assert_eq!(t.yaw_nodes_deg().first(), Some(&0.0));
        assert_eq!(t.yaw_nodes_deg().last(), Some(&90.0));
    }
}

#[test]
fn provisional_table_matches_hoerner_cube_values_rescaled_to_the_reference_area() {
    // Hoerner (1965): cube C_D 1.05 face-on, 0.80 at 45°, on the face area. Table rule
    // (docs/aero.md A2): face-on values scale by face area / S; 45° is unscaled. The
    // file holds 5 decimals, hence the 1e-5 tolerance.
    let b = BoxReference::paper_conex();
    let s = b.reference_area();
    let t = shipped("box-provisional.csv");
    let c0 = t.coefficients_deg(0.0).cd;
    let c45 = t.coefficients_deg(45.0).cd;
    let c90 = t.coefficients_deg(90.0).cd;
    assert!((c0 - 1.05 * b.width * b.height / s).abs() < 1e-5, "{c0}");
    assert!((c45 - 0.80).abs() < 1e-5, "{c45}");
    assert!((c90 - 1.05 * b.length * b.height / s).abs() < 1e-5, "{c90}");
    // BS drag exceeds NS drag by the face-area ratio L/W = 1.394 (the trailing-angle jump).
    assert!((c90 / c0 - b.length / b.width).abs() < 1e-4);
}

#[test]
fn unstable_table_pushes_narrow_side_towards_broad_side() {
    // dC_N/dβ = 0.1·2 = 0.2 /rad at 0° (file holds 0.1 sin 2β at 5° nodes). The monotone
    // cubic's slope at the odd end is the first secant, 0.1 sin(10°)/5° per degree, which
    // is 0.2·sin(10°)/(10°·π/180) = 0.1990 /rad: within 1 %.
    let t = shipped("box-unstable.csv");
    let (_, d0) = t.coefficients_and_slopes_deg(0.0);
    let per_rad = d0.cn.to_degrees();
    assert!((per_rad - 0.2).abs() < 0.002, "{per_rad}");
    let (_, d90) = t.coefficients_and_slopes_deg(90.0);
    assert!(d90.cn.to_degrees() < -0.19);
    for b in 1..90 {
        assert!(
            t.coefficients_deg(b as f64).cn > 0.0,
            "C_N must push towards BS at {b}°"
        );
    }
}

/// The numeric `yaw_deg, cd, cy, cn, cd_rms, cy_rms, cn_rms` of a shipped table's rows
/// (the rms columns as NaN where the file has none), and its `#` lines.
fn raw_rows(name: &str) -> (Vec<[f64; 7]>, Vec<String>) {
    let text = std::fs::read_to_string(format!(
        "{}/../../data/tables/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let comments = text
        .lines()
        .filter(|l| l.starts_with('#'))
        .map(str::to_string)
        .collect();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n);
    let idx = ["yaw_deg", "cd", "cy", "cn", "cd_rms", "cy_rms", "cn_rms"].map(col);
    let rows = lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            idx.map(|i| i.map_or(f64::NAN, |i| v[i].parse().unwrap()))
        })
        .collect();
    (rows, comments)
}

#[test]
fn interpolation_reproduces_every_node_exactly() {
    for (name, nodes) in [("box-provisional.csv", 19), ("box-lbm.csv", 7)] {
        let t = shipped(name);
        let (rows, _) = raw_rows(name);
        for v in &rows {
            let c = t.coefficients_deg(v[0]);
            // The odd coefficients at 0° and 90° are read as exactly 0 (the mirror
            // symmetry; the reader's SYMMETRY_TOLERANCE bounds what it accepts there).
            let end = v[0] == 0.0 || v[0] == 90.0;
            let (cy, cn) = if end { (0.0, 0.0) } else { (v[2], v[3]) };
            // Exact: the Hermite basis is 1/0 at t = 0 and the cubic is evaluated there.
            assert_eq!((c.cd, c.cy, c.cn), (v[1], cy, cn), "{name} node {}", v[0]);
        }
        assert_eq!(rows.len(), nodes, "{name}");
    }
}

/// The issue-7 checks on the shipped `slingsim static` table of the CONEX box: C_N and
/// C_Y vanish at 0° and 90° within their rms (the measured unsteadiness of the
/// averaging window: a mean further from 0 than one rms would mean a biased average or
/// a broken mirror symmetry of the grid), written as measured (the reader zeroes them
/// because they are within the rms: 0° C_Y −0.0005 ± 0.0117, C_N −0.0004 ± 0.0009;
/// 90° C_Y −0.0240 ± 0.0371, C_N +0.0029 ± 0.0127), and the header records how the
/// table was made.
#[test]
fn lbm_table_odd_coefficients_vanish_at_0_and_90_within_their_rms() {
    let (rows, comments) = raw_rows("box-lbm.csv");
    for v in rows.iter().filter(|v| v[0] == 0.0 || v[0] == 90.0) {
        assert!(v[2].abs() <= v[5], "C_Y({}°) = {} ± {}", v[0], v[2], v[5]);
        assert!(v[3].abs() <= v[6], "C_N({}°) = {} ± {}", v[0], v[3], v[6]);
        assert!(v[4] > 0.0 && v[5] > 0.0 && v[6] > 0.0, "rms at {}°", v[0]);
        assert!(
            v[2] != 0.0 && v[3] != 0.0,
            "written as measured at {}°",
            v[0]
        );
    }
    let t = shipped("box-lbm.csv");
    for b in [0.0, 90.0] {
        let c = t.coefficients_deg(b);
        assert_eq!((c.cy, c.cn), (0.0, 0.0), "read as 0 at {b}°");
    }
    let head = comments.join("\n");
    for part in [
        "slingsim static",
        "cells per L",
        "Re(L)",
        "Smagorinsky",
        "budget",
    ] {
        assert!(head.contains(part), "box-lbm.csv header lacks `{part}`");
    }
}

#[test]
fn interpolation_has_a_continuous_first_derivative_everywhere_including_the_folds() {
    // Compare one-sided slopes at every node and at the symmetry folds (0°, ±90°, 180°):
    // they must agree to 1e-11 /deg (provisional table). At b ± 1e-9° the two slopes differ by the curvature
    // × 2e-9° plus rounding (measured worst 2.8e-12 /deg); a real kink in the spline is
    // ≥ 1e-4 /deg, so ~3.6× the measured value separates the two by seven decades. Between nodes, a central difference
    // of the value must match the analytic slope to O(h²) = 1e-6 with h = 1e-3°.
    // box-lbm.csv's C_Y turns steeply at its 30° maximum (0.33 to −0.10 by 45°): its
    // curvature there, ~6e-3 /deg², gives a one-sided slope difference of 1.2e-11 /deg
    // over the 2e-9° (measured), so it is allowed 1e-10: still six decades below a kink.
    for (name, tol) in [("box-provisional.csv", 1e-11), ("box-lbm.csv", 1e-10)] {
        slopes_are_continuous(&shipped(name), tol);
    }
}

fn slopes_are_continuous(t: &CoefficientTable, tol: f64) {
    let eps = 1e-9;
    let mut points: Vec<f64> = t.yaw_nodes_deg().to_vec();
    points.extend([-90.0, 180.0, 270.0, -180.0, 135.0, -45.0]);
    for &b in &points {
        let (_, lo) = t.coefficients_and_slopes_deg(b - eps);
        let (_, hi) = t.coefficients_and_slopes_deg(b + eps);
        for (l, h, name) in [
            (lo.cd, hi.cd, "cd"),
            (lo.cy, hi.cy, "cy"),
            (lo.cn, hi.cn, "cn"),
        ] {
            assert!(
                (l - h).abs() < tol,
                "{name} slope jumps at {b}°: {l} vs {h}"
            );
        }
    }
    let h = 1e-3;
    for k in -400..400 {
        let b = k as f64 * 0.9 + 0.31;
        let (_, d) = t.coefficients_and_slopes_deg(b);
        let p = t.coefficients_deg(b + h);
        let m = t.coefficients_deg(b - h);
        assert!(((p.cn - m.cn) / (2.0 * h) - d.cn).abs() < 1e-6, "cn at {b}");
        assert!(((p.cd - m.cd) / (2.0 * h) - d.cd).abs() < 1e-6, "cd at {b}");
    }
}

#[test]
fn extension_obeys_the_box_symmetries() {
    // C_D even, C_Y and C_N odd about 0° and 90°; exact because folding maps the angles
    // exactly (up to the rounding of 180 − β, so 1e-12).
    for name in ["box-lbm.csv", "box-provisional.csv"] {
        let t = shipped(name);
        for k in 0..90 {
            let b = k as f64 * 1.7 + 0.2;
            let c = t.coefficients_deg(b);
            let m = t.coefficients_deg(-b);
            let r = t.coefficients_deg(180.0 - b);
            assert!((c.cd - m.cd).abs() < 1e-12 && (c.cd - r.cd).abs() < 1e-12);
            assert!((c.cy + m.cy).abs() < 1e-12 && (c.cy + r.cy).abs() < 1e-12);
            assert!((c.cn + m.cn).abs() < 1e-12 && (c.cn + r.cn).abs() < 1e-12);
        }
    }
}

fn assert_names(e: &TableError, parts: &[&str]) {
    let msg = e.to_string();
    for p in parts {
        assert!(msg.contains(p), "error `{msg}` should mention `{p}`");
    }
}

// The gap test's 20° step must exceed the allowed maximum.
const _: () = assert!(MAX_GAP_DEG < 20.0);

#[test]
fn gap_larger_than_the_maximum_is_rejected_naming_line_and_column() {
    // Drop the 40° row: 30° → 50° is a 20° gap > 15°. Line 7: comment, header, rows
    // 0,10,20,30 are lines 3–6, the 50° row is line 7.
    let e = parse(&table_text(|s| {
        s.lines()
            .filter(|l| !l.starts_with("40,"))
            .collect::<Vec<_>>()
            .join("\n")
    }))
    .unwrap_err();
    assert!(matches!(e, TableError::Gap { line: 7, .. }), "{e:?}");
    assert_names(&e, &["test.csv:7", "yaw_deg", "30", "50"]);
}

#[test]
fn non_monotonic_angles_are_rejected() {
    let e = parse(&table_text(|s| s.replace("\n20,", "\n5,"))).unwrap_err();
    assert!(
        matches!(e, TableError::NotIncreasing { line: 5, .. }),
        "{e:?}"
    );
    assert_names(&e, &["test.csv:5", "yaw_deg", "sort"]);
}

#[test]
fn nan_and_text_values_are_rejected_naming_the_column() {
    let text = table_text(|s| s);
    let line6: Vec<&str> = text.lines().nth(5).unwrap().split(',').collect();
    let with_nan = text.replace(
        &line6.join(","),
        &[line6[0], line6[1], "NaN", line6[3], line6[4], line6[5]].join(","),
    );
    let e = parse(&with_nan).unwrap_err();
    assert!(
        matches!(
            e,
            TableError::NotFinite {
                line: 6,
                index: 3,
                ..
            }
        ),
        "{e:?}"
    );
    assert_names(&e, &["test.csv:6", "`cy`", "col 3"]);
    let with_text = text.replace(
        &line6.join(","),
        &[line6[0], line6[1], line6[2], "abc", line6[4], line6[5]].join(","),
    );
    let e = parse(&with_text).unwrap_err();
    assert_names(&e, &["test.csv:6", "`cn`", "abc"]);
}

#[test]
fn missing_required_column_is_rejected() {
    let e = parse(&table_text(|s| s.replace(",cn,", ",cx,"))).unwrap_err();
    assert!(
        matches!(e, TableError::MissingColumn { column: "cn", .. }),
        "{e:?}"
    );
    assert_names(&e, &["test.csv:2", "`cn`"]);
}

#[test]
fn empty_tables_are_rejected() {
    for text in ["", "# only a comment\n", "yaw_deg,cd,cy,cn\n"] {
        let e = parse(text).unwrap_err();
        assert!(matches!(e, TableError::Empty { .. }), "{text:?}: {e:?}");
        assert_names(&e, &["test.csv"]);
    }
}

#[test]
fn table_not_covering_0_to_90_is_rejected() {
    let e = parse(&table_text(|s| s.replace("\n0,", "\n1,"))).unwrap_err();
    assert!(
        matches!(e, TableError::Coverage { which: "start", .. }),
        "{e:?}"
    );
    let e = parse(&table_text(|s| {
        s.lines()
            .filter(|l| !l.starts_with("90,"))
            .collect::<Vec<_>>()
            .join("\n")
    }))
    .unwrap_err();
    assert!(
        matches!(
            e,
            TableError::Coverage {
                which: "end",
                line: 11,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn odd_coefficient_not_zero_at_a_symmetry_angle_is_rejected() {
    // C_Y(0°) = 0.3 cannot be: the y-mirror makes C_Y odd about 0°.
    let e = parse(&table_text(|s| {
        s.replace("\n0,1.000000,0.000000", "\n0,1.000000,0.300000")
    }))
    .unwrap_err();
    assert!(matches!(e, TableError::Symmetry { line: 3, .. }), "{e:?}");
    assert_names(&e, &["test.csv:3", "`cy`", "mirror"]);
}

/// A 0–90° table every 10° with a `cy_rms` column (as `slingsim static` writes) whose
/// 0° row holds C_Y = `cy0` ± `rms0`.
fn table_with_cy_at_0(cy0: f64, rms0: f64) -> String {
    let mut s = String::from("yaw_deg,cd,cy,cn,cy_rms\n");
    for b in (0..=90).step_by(10) {
        let (cy, rms) = match b {
            0 => (cy0, rms0),
            90 => (0.0, 0.01),
            _ => (0.1, 0.01),
        };
        s += &format!("{b},1.0,{cy},0.0,{rms}\n");
    }
    s
}

#[test]
fn odd_coefficient_within_its_rms_at_a_symmetry_angle_is_read_as_zero() {
    // 0.03 ± 0.04: zero within what the run resolved, so read as exactly 0.
    let t = parse(&table_with_cy_at_0(0.03, 0.04)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(t.coefficients_deg(0.0).cy, 0.0);
    assert_eq!(t.coefficients_deg(10.0).cy, 0.1);
    // 0.03 ± 0.01: above its rms and above the 0.02 floor.
    let e = parse(&table_with_cy_at_0(0.03, 0.01)).unwrap_err();
    assert!(
        matches!(e, TableError::Symmetry { tolerance, .. } if tolerance == 0.02),
        "{e:?}"
    );
    // 0.05 ± 0.04: the rms is the bound, and the message says so.
    let e = parse(&table_with_cy_at_0(0.05, 0.04)).unwrap_err();
    assert!(
        matches!(e, TableError::Symmetry { tolerance, .. } if tolerance == 0.04),
        "{e:?}"
    );
    assert_names(&e, &["test.csv:2", "`cy`", "`cy_rms`"]);
    // A negative rms is malformed, not a wider tolerance.
    let e = parse(&table_with_cy_at_0(0.0, -0.04)).unwrap_err();
    assert!(
        matches!(e, TableError::NegativeRms { line: 2, .. }),
        "{e:?}"
    );
    assert_names(&e, &["test.csv:2", "`cy_rms`", "negative"]);
}

#[test]
fn row_with_wrong_field_count_is_rejected() {
    let e = parse(&table_text(|s| s.replace("\n30,", "\n30,1,"))).unwrap_err();
    assert!(matches!(e, TableError::Csv { .. }), "{e:?}");
    assert_names(&e, &["test.csv:6"]);
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let e = CoefficientTable::from_path("/nonexistent/table.csv").unwrap_err();
    assert_names(&e, &["/nonexistent/table.csv"]);
}
