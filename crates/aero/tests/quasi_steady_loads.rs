//! Quasi-steady loads: directions, magnitudes, symmetries and frame invariance.

use aero::{
    AeroInput, AeroLoads, Aerodynamics, BoxReference, CoefficientTable, NoAero, QuasiSteady,
    WindAngles,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

const RHO: f64 = 1.225;
const MU: f64 = 1.81e-5;
/// 35 mph, the paper's static-test tunnel speed, m/s.
const U: f64 = 35.0 * 0.44704;

fn shipped(name: &str) -> CoefficientTable {
    let path = format!("{}/../../data/tables/{name}", env!("CARGO_MANIFEST_DIR"));
    CoefficientTable::from_path(&path).unwrap()
}

/// A table using every column, each with the parity its symmetry demands (not physical:
/// an ideal box has C_L = C_m = C_roll = 0 by its top/bottom mirror), so that the mirror
/// tests below exercise all six coefficients.
fn six_column_table() -> CoefficientTable {
    let mut s = String::from("yaw_deg,cd,cy,cn,cl,cm,croll\n");
    for b in (0..=90).step_by(5) {
        let r = (b as f64).to_radians();
        s += &format!(
            "{b},{},{},{},{},{},{}\n",
            1.0 + 0.2 * (2.0 * r).sin().powi(2),
            0.1 * (2.0 * r).sin() - 0.06 * (4.0 * r).sin(),
            0.03 * (2.0 * r).sin() - 0.05 * (4.0 * r).sin(),
            0.05 * (2.0 * r).cos(),
            0.04 * r.cos(),
            0.03 * r.sin()
        );
    }
    CoefficientTable::from_csv_str("six.csv", &s).unwrap()
}

fn model(table: CoefficientTable) -> QuasiSteady {
    QuasiSteady::new(table, BoxReference::paper_conex())
}

fn level(yaw_deg: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_deg.to_radians())
}

fn input(attitude: UnitQuaternion<f64>, velocity: Vector3<f64>, wind: Vector3<f64>) -> AeroInput {
    AeroInput {
        attitude,
        velocity_world: velocity,
        omega_body: Vector3::new(0.3, -0.2, 0.5),
        wind_world: wind,
        rho: RHO,
        mu: MU,
    }
}

fn tunnel() -> Vector3<f64> {
    Vector3::new(-U, 0.0, 0.0)
}

fn close(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) -> bool {
    (a - b).norm() <= tol * (1.0 + b.norm())
}

#[test]
fn level_box_sees_relative_yaw_equal_to_its_heading() {
    for psi in [-170.0, -60.0, 0.0, 30.0, 90.0, 135.0] {
        let w = WindAngles::from_input(&input(level(psi), Vector3::zeros(), tunnel()));
        // 1e-12 rad: rounding of one rotation and one atan2.
        assert!((w.beta.to_degrees() - psi).abs() < 1e-10, "{psi}");
        assert!(w.alpha.abs() < 1e-12);
    }
    // Folded yaw: NS at 0°/180°, BS at ±90°; 1e-10° rounding.
    for (psi, folded) in [(-170.0, 10.0), (135.0, 45.0), (100.0, 80.0), (-30.0, 30.0)] {
        let w = WindAngles::from_input(&input(level(psi), Vector3::zeros(), tunnel()));
        assert!((w.folded_yaw_deg() - folded).abs() < 1e-10, "{psi}");
    }
    // Nose up 10° into a horizontal wind: the air strikes the bottom, α = +10°.
    let up = UnitQuaternion::from_euler_angles(0.0, 10f64.to_radians(), 0.0);
    let w = WindAngles::from_input(&input(up, Vector3::zeros(), tunnel()));
    assert!((w.alpha.to_degrees() - 10.0).abs() < 1e-10 && w.beta.abs() < 1e-12);
}

#[test]
fn pure_drag_acts_along_the_relative_wind_with_magnitude_q_s_cd_and_no_moment() {
    // Analytic: F_W = ½ρ|V|² S C_D V̂ with C_D = 1, M = 0. Relative tolerance 1e-12:
    // a rotation round trip and a few products in f64.
    let m = model(shipped("box-drag-only.csv"));
    let s = BoxReference::paper_conex().reference_area();
    for psi in [0.0, 17.0, 45.0, 90.0, 133.0, -71.0] {
        for v_body in [Vector3::zeros(), Vector3::new(1.0, -2.0, 0.0)] {
            let q_att = level(psi);
            let inp = input(q_att, v_body, tunnel());
            let rel = tunnel() - v_body;
            let expected = 0.5 * RHO * rel.norm_squared() * s * rel.normalize();
            let l = m.loads(0.0, &inp);
            let f_world = q_att * l.force_body;
            assert!(
                close(&f_world, &expected, 1e-12),
                "{psi}: {f_world} vs {expected}"
            );
            assert!(l.moment_body.norm() < 1e-12 * expected.norm());
        }
    }
    // The 35 mph NS magnitude: q∞ = 149.95 Pa, S = 0.034403 m², D = 5.159 N for C_D = 1.
    let d = m
        .loads(0.0, &input(level(0.0), Vector3::zeros(), tunnel()))
        .force_body
        .norm();
    assert!((d - 5.1587).abs() < 1e-3, "{d}");
}

#[test]
fn level_box_side_force_is_along_plus_y_world_and_yaw_moment_about_z() {
    // CONVENTIONS: D along −x_W, Y along +y_W, N about +z_W for a level box in the tunnel.
    let t = shipped("box-provisional.csv");
    let m = model(t.clone());
    let b = BoxReference::paper_conex();
    let (s, l) = (b.reference_area(), b.reference_length());
    let q = 0.5 * RHO * U * U;
    for psi in [10.0, 20.0, 65.0, -30.0] {
        let c = t.coefficients_deg(psi);
        let att = level(psi);
        let loads = m.loads(0.0, &input(att, Vector3::zeros(), tunnel()));
        let f = att * loads.force_body;
        let n = att * loads.moment_body;
        let f_expected = q * s * Vector3::new(-c.cd, c.cy, 0.0);
        let n_expected = q * s * l * Vector3::new(0.0, 0.0, c.cn);
        // 1e-12 relative: rounding only.
        assert!(close(&f, &f_expected, 1e-12), "{psi}: {f} vs {f_expected}");
        assert!(close(&n, &n_expected, 1e-12), "{psi}: {n} vs {n_expected}");
    }
    // The provisional C_N = −0.05 sin 4β is restoring at 20°: nose pushed left (N < 0).
    let n20 = m
        .loads(0.0, &input(level(20.0), Vector3::zeros(), tunnel()))
        .moment_body
        .z;
    assert!(n20 < 0.0);
}

/// The shipped CONEX table (box-lbm.csv, `slingsim static`) has C_N > 0 at every node
/// from 15° to 75° (+0.017 … +0.131, each ≥ 3 of its rms): through the model, a level
/// box yawed towards either side is turned further from narrow side forward and back
/// towards broad side forward, which is why the CONEX cases transition (README).
#[test]
fn lbm_table_yaw_moment_turns_the_box_from_narrow_to_broad_side_forward() {
    let m = model(shipped("box-lbm.csv"));
    let n = |psi: f64| {
        m.loads(0.0, &input(level(psi), Vector3::zeros(), tunnel()))
            .moment_body
            .z
    };
    for psi in [5.0, 20.0, 45.0, 70.0, 85.0] {
        assert!(n(psi) > 0.0, "N({psi}°) = {}", n(psi));
        assert!(n(-psi) < 0.0 && n(180.0 - psi) < 0.0, "mirrors of {psi}°");
    }
}

/// Loads at air velocity `v` and at its mirror image `p·v` must be mirror images:
/// F' = P F (vector), M' = −P M (pseudovector, det P = −1).
fn assert_mirror(m: &QuasiSteady, p: Matrix3<f64>, v: Vector3<f64>) {
    let a = m.loads_for_air_velocity_body(v, RHO);
    let b = m.loads_for_air_velocity_body(p * v, RHO);
    // 1e-12 relative: the folds map angles exactly up to rounding of 180 − β.
    assert!(
        close(&b.force_body, &(p * a.force_body), 1e-12),
        "F at {v}: {} vs {}",
        b.force_body,
        p * a.force_body
    );
    assert!(
        close(&b.moment_body, &(-p * a.moment_body), 1e-12),
        "M at {v}"
    );
}

fn air_directions() -> Vec<Vector3<f64>> {
    let mut v = Vec::new();
    for k in 0..24 {
        let beta = (k as f64 * 15.0 + 3.0).to_radians();
        for alpha_deg in [0.0, 12.0, -35.0] {
            let a: f64 = f64::to_radians(alpha_deg);
            // Air velocity for yaw β and elevation α (WindAngles definitions).
            v.push(U * Vector3::new(-beta.cos() * a.cos(), beta.sin() * a.cos(), -a.sin()));
        }
    }
    v
}

#[test]
fn loads_at_minus_beta_are_the_y_mirror_image() {
    let m = model(six_column_table());
    let p = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    for v in air_directions() {
        let w = WindAngles::from_air_velocity_body(p * v);
        assert!((w.beta + WindAngles::from_air_velocity_body(v).beta).abs() < 1e-12);
        assert_mirror(&m, p, v);
    }
}

#[test]
fn loads_at_180_minus_beta_are_the_x_mirror_image() {
    let m = model(six_column_table());
    let p = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
    for v in air_directions() {
        assert_mirror(&m, p, v);
    }
    // Stated in coefficients: C_Y(180° − β) = −C_Y(β), C_N(180° − β) = −C_N(β), C_D even.
    let t = shipped("box-provisional.csv");
    let (a, b) = (t.coefficients_deg(25.0), t.coefficients_deg(155.0));
    assert_eq!((a.cd, a.cy, a.cn), (b.cd, -b.cy, -b.cn));
}

#[test]
fn rotating_box_and_air_together_leaves_body_loads_unchanged() {
    // Body-frame loads depend only on the body-frame relative wind: rotate attitude,
    // wind and CG velocity by the same R and nothing changes (1e-12 relative).
    let m = model(six_column_table());
    let att = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
    let vel = Vector3::new(0.5, -1.0, 0.3);
    let wind = Vector3::new(-U, 2.0, -0.5);
    let base = m.loads(0.0, &input(att, vel, wind));
    for r in [
        UnitQuaternion::from_euler_angles(0.0, 0.0, 1.1),
        UnitQuaternion::from_euler_angles(0.0, 0.0, -2.9),
        UnitQuaternion::from_euler_angles(0.4, 1.0, -0.3),
    ] {
        let rotated = m.loads(0.0, &input(r * att, r * vel, r * wind));
        assert!(close(&rotated.force_body, &base.force_body, 1e-12));
        assert!(close(&rotated.moment_body, &base.moment_body, 1e-12));
    }
}

#[test]
fn a_box_moving_with_the_air_feels_nothing_and_motion_is_galilean() {
    let m = model(shipped("box-provisional.csv"));
    let att = UnitQuaternion::from_euler_angles(0.2, 0.1, 0.6);
    let with_air = m.loads(0.0, &input(att, tunnel(), tunnel()));
    assert_eq!(with_air, AeroLoads::zero());
    // Moving at −wind through still air ≡ standing in the wind (same relative velocity).
    let moving = m.loads(0.0, &input(att, -tunnel(), Vector3::zeros()));
    let standing = m.loads(0.0, &input(att, Vector3::zeros(), tunnel()));
    assert!(close(&moving.force_body, &standing.force_body, 1e-14));
    assert!(close(&moving.moment_body, &standing.moment_body, 1e-14));
}

#[test]
fn moment_about_an_offset_cg_adds_r_cross_f() {
    let t = six_column_table();
    let r = Vector3::new(0.01, -0.02, 0.03);
    let centred = model(t.clone());
    let offset = model(t).with_centre_offset(r);
    let inp = input(level(33.0), Vector3::zeros(), tunnel());
    let a = centred.loads(0.0, &inp);
    let b = offset.loads(0.0, &inp);
    assert_eq!(a.force_body, b.force_body);
    assert!(close(
        &b.moment_body,
        &(a.moment_body + r.cross(&a.force_body)),
        1e-14
    ));
}

#[test]
fn degenerate_winds_give_finite_loads() {
    let m = model(shipped("box-provisional.csv"));
    // Wind straight down z_B: β undefined, only drag survives (cos²α = 0 exactly).
    let l = m.loads_for_air_velocity_body(Vector3::new(0.0, 0.0, U), RHO);
    assert!(l
        .force_body
        .iter()
        .chain(l.moment_body.iter())
        .all(|x| x.is_finite()));
    assert!(l.force_body.x == 0.0 && l.force_body.y == 0.0 && l.force_body.z > 0.0);
    assert_eq!(l.moment_body, Vector3::zeros());
    // Zero relative speed: exactly zero, no NaN from normalising a zero vector.
    assert_eq!(
        m.loads_for_air_velocity_body(Vector3::zeros(), RHO),
        AeroLoads::zero()
    );
}

#[test]
fn no_aero_gives_zero_loads() {
    let l = NoAero.loads(1.0, &input(level(40.0), Vector3::zeros(), tunnel()));
    assert_eq!(l, AeroLoads::zero());
    assert_eq!(NoAero.name(), "none");
}

#[test]
fn geometry_rejects_non_positive_dimensions() {
    let e = BoxReference::new(0.2, -0.1, 0.1).unwrap_err();
    assert!(e.to_string().contains("width"));
    assert!(BoxReference::new(f64::NAN, 0.1, 0.1).is_err());
    // Table 2 box: S = (W·H + L·H)/2 = 0.034403 m², ℓ = 0.20066 m.
    let b = BoxReference::paper_conex();
    assert!((b.reference_area() - 0.034403157).abs() < 1e-9);
    assert!((b.reference_length() - 0.20066).abs() < 1e-12);
}
