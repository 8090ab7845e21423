//! Rigid-body motion against analytic solutions and conservation laws.

use dynamics::{
    state_derivative, BodyState, ForceModel, FrozenWrenches, Gravity, Integrator, Matrix3, NoForce,
    RigidBody, Scheme, UnitQuaternion, Vector3, Wrench, STANDARD_GRAVITY,
};

#[allow(clippy::too_many_arguments)]
fn run(
    scheme: Scheme,
    dt: f64,
    steps: usize,
    body: &RigidBody,
    state: BodyState,
    frozen: &dyn ForceModel,
    live: &dyn ForceModel,
    mut each: impl FnMut(&BodyState),
) -> BodyState {
    let bodies = [body.clone()];
    let mut states = [state];
    let mut integ = Integrator::new(scheme, 1);
    for n in 0..steps {
        integ
            .step(n as f64 * dt, dt, &bodies, &mut states, frozen, live)
            .unwrap();
        each(&states[0]);
    }
    states[0]
}

/// An asymmetric body with all three products of inertia non-zero.
fn full_tensor_body() -> RigidBody {
    RigidBody::from_moments(12.0, 2.0, 3.0, 4.5, 0.3, -0.2, 0.4).unwrap()
}

#[test]
fn free_fall_matches_half_g_t_squared() {
    let body = RigidBody::cuboid(3.0, 1.0, 0.5, 0.4).unwrap();
    let (dt, steps) = (0.01, 200);
    let t = dt * steps as f64;
    for scheme in Scheme::ALL {
        let end = run(
            scheme,
            dt,
            steps,
            &body,
            BodyState::default(),
            &NoForce,
            &Gravity::standard(),
            |_| {},
        );
        let z = end.position_world.z;
        // Every scheme but explicit Euler integrates a quadratic trajectory exactly;
        // ab1 lags by exactly ½ g t Δt (x_n = g Δt² n(n−1)/2). 1e-12 relative: rounding
        // of 200 steps.
        let expected = if scheme == Scheme::Ab1 {
            0.5 * STANDARD_GRAVITY * t * t - 0.5 * STANDARD_GRAVITY * t * dt
        } else {
            0.5 * STANDARD_GRAVITY * t * t
        };
        assert!(
            ((z - expected) / expected).abs() < 1e-12,
            "{scheme}: z = {z}, expected {expected}"
        );
        assert!(
            (end.velocity_world().z - STANDARD_GRAVITY * t).abs() < 1e-11,
            "{scheme}"
        );
        assert!(
            end.position_world.xy().norm() < 1e-14,
            "{scheme}: drifted sideways"
        );
    }
}

#[test]
fn constant_body_force_from_rest_gives_uniform_acceleration() {
    let body = full_tensor_body();
    let f = Vector3::new(3.0, -2.0, 1.0);
    let frozen = FrozenWrenches(vec![Wrench::new(f, Vector3::zeros())]);
    let (dt, steps) = (0.005, 400);
    let t = dt * steps as f64;
    for scheme in [
        Scheme::Rk4Frozen,
        Scheme::Rk4,
        Scheme::Rk4Live,
        Scheme::Ab5,
        Scheme::Symplectic,
    ] {
        let end = run(
            scheme,
            dt,
            steps,
            &body,
            BodyState::default(),
            &frozen,
            &NoForce,
            |_| {},
        );
        let expected = f / body.mass() * (0.5 * t * t);
        // No rotation is excited, so x = ½ (F/m) t² exactly; 1e-12 for rounding.
        assert!(
            (end.position_world - expected).norm() < 1e-12 * expected.norm(),
            "{scheme}"
        );
        assert!(end.omega_body.norm() == 0.0, "{scheme}");
    }
}

#[test]
fn constant_torque_about_principal_axis_spins_up_linearly() {
    let body = RigidBody::from_moments(5.0, 2.0, 3.0, 4.0, 0.0, 0.0, 0.0).unwrap();
    let m = 1.5;
    let frozen = FrozenWrenches(vec![Wrench::new(
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, m),
    )]);
    let (dt, steps) = (1e-3, 2000);
    let t = dt * steps as f64;
    for scheme in [
        Scheme::Rk4Frozen,
        Scheme::Rk4,
        Scheme::Ab5,
        Scheme::Symplectic,
    ] {
        let end = run(
            scheme,
            dt,
            steps,
            &body,
            BodyState::default(),
            &frozen,
            &NoForce,
            |_| {},
        );
        let rate = m / 4.0 * t;
        let yaw = 0.5 * m / 4.0 * t * t;
        // r(t) is linear: exact up to rounding (1e-12). The yaw angle ψ = ½(M/I)t² enters
        // the quaternion through cos/sin(ψ/2): RK4/AB5 truncation ~ (rΔt)⁴ per unit time
        // stays far below 1e-9 rad; the symplectic drift integrates ψ with the mid-step
        // rate, exact for a linear rate.
        assert!(
            (end.omega_body.z - rate).abs() < 1e-12,
            "{scheme}: r = {}",
            end.omega_body.z
        );
        let expected = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        assert!(
            end.attitude.angle_to(&expected) < 1e-9,
            "{scheme}: {}",
            end.attitude.angle_to(&expected)
        );
    }
}

#[test]
fn torque_free_asymmetric_body_conserves_energy_and_world_angular_momentum() {
    let body = full_tensor_body();
    let start = BodyState::new(
        Vector3::zeros(),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.3, 1.0, -0.4),
        UnitQuaternion::from_euler_angles(0.2, -0.3, 0.5),
    );
    let e0 = start.kinetic_energy(&body);
    let l0 = start.angular_momentum_world(&body);
    let mut max_norm_err: f64 = 0.0;
    // rk4 at Δt = 1e-3 s (|ω|Δt ≈ 1e-3): the truncation error per step ~ (|ω|Δt)⁵ ≈ 1e-15,
    // so 1e4 steps stay well inside the required 1e-9 relative.
    let end = run(
        Scheme::Rk4,
        1e-3,
        10_000,
        &body,
        start,
        &NoForce,
        &NoForce,
        |s| {
            max_norm_err = max_norm_err.max((s.attitude.quaternion().norm() - 1.0).abs());
        },
    );
    let de = (end.kinetic_energy(&body) - e0).abs() / e0;
    let dl = (end.angular_momentum_world(&body) - l0).norm() / l0.norm();
    assert!(de < 1e-9, "energy drift {de:e}");
    assert!(dl < 1e-9, "angular momentum drift {dl:e}");
    assert!(
        max_norm_err < 1e-12,
        "quaternion norm error {max_norm_err:e}"
    );
    // The free CG moves uniformly: X = V t in W.
    let v_world = start.velocity_world();
    assert!((end.position_world - v_world * 10.0).norm() < 1e-9);

    // The split rotation is a product of exact rotations that each keep R·L_B: world
    // angular momentum is conserved to rounding (measured 6e-13 after 5e4 sub-rotations;
    // bound 1e-11), energy only to O(Δt²) but bounded (measured 2e-10).
    let end = run(
        Scheme::Symplectic,
        1e-3,
        10_000,
        &body,
        start,
        &NoForce,
        &NoForce,
        |_| {},
    );
    let dl = (end.angular_momentum_world(&body) - l0).norm() / l0.norm();
    let de = (end.kinetic_energy(&body) - e0).abs() / e0;
    assert!(dl < 1e-11, "symplectic angular momentum drift {dl:e}");
    // 1e-9: ~5× the measured 2.1e-10, so a change that makes the split scheme's energy
    // error grow (a wrong sub-step order, a lost half kick) fails, while reordering of
    // rounding by an optimisation cannot reach it.
    assert!(de < 1e-9, "symplectic energy error {de:e}");
}

#[test]
fn quaternion_stays_unit_for_every_scheme() {
    let body = full_tensor_body();
    let start = BodyState::new(
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(2.0, -1.0, 3.0),
        UnitQuaternion::identity(),
    );
    for scheme in Scheme::ALL {
        let mut worst: f64 = 0.0;
        run(scheme, 2e-3, 2000, &body, start, &NoForce, &NoForce, |s| {
            worst = worst.max((s.attitude.quaternion().norm() - 1.0).abs());
        });
        // Renormalised after every step: only rounding remains.
        assert!(worst < 1e-12, "{scheme}: |q| − 1 = {worst:e}");
    }
}

/// Largest |p| or |r| (the off-axis rates) of a spin about principal axis `axis`.
fn max_wobble(axis: usize, seconds: f64) -> f64 {
    let body = RigidBody::from_moments(1.0, 1.0, 2.0, 3.0, 0.0, 0.0, 0.0).unwrap();
    let mut omega = Vector3::repeat(1e-6);
    omega[axis] = 2.0;
    let start = BodyState::new(
        Vector3::zeros(),
        Vector3::zeros(),
        omega,
        UnitQuaternion::identity(),
    );
    let mut worst: f64 = 0.0;
    run(
        Scheme::Rk4,
        1e-3,
        (seconds / 1e-3) as usize,
        &body,
        start,
        &NoForce,
        &NoForce,
        |s| {
            for k in (0..3).filter(|&k| k != axis) {
                worst = worst.max(s.omega_body[k].abs());
            }
        },
    );
    worst
}

#[test]
fn intermediate_axis_spin_is_unstable_major_and_minor_are_stable() {
    // I = (1, 2, 3), spin 2 rad/s about y: linear theory grows the wobble like e^{λt},
    // λ = ω √((I2−I1)(I3−I2)/(I1 I3)) = 1.155 /s, ×1e5 in 10 s (measured: the 1e-6 seed
    // reaches 4e-2). We require > ×1e3.
    assert!(
        max_wobble(1, 10.0) > 1e-3,
        "intermediate axis did not tumble"
    );
    // About the minor (x) and major (z) axes the wobble is a bounded precession whose
    // amplitude ratio is at most √(I ratios) ≈ 1.7; 10× the 1e-6 seed is a safe bound.
    for axis in [0, 2] {
        let w = max_wobble(axis, 20.0);
        assert!(w < 1e-5, "axis {axis}: wobble grew to {w:e}");
    }
}

#[test]
fn body_world_transforms_round_trip_and_point_kinematics() {
    let q = UnitQuaternion::from_euler_angles(0.7, -0.4, 2.1);
    let s = BodyState::new(
        Vector3::new(1.0, 2.0, 3.0),
        Vector3::new(0.5, -0.2, 0.1),
        Vector3::new(0.0, 0.0, 2.0),
        q,
    );
    let v = Vector3::new(0.3, -1.2, 2.5);
    // Pure rotations: round trips exact to a few ulps.
    assert!((s.world_to_body(&s.body_to_world(&v)) - v).norm() < 1e-14);
    assert!((s.rotation_matrix() * v - s.body_to_world(&v)).norm() < 1e-14);
    let r = s.rotation_matrix();
    assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
    assert!((r.determinant() - 1.0).abs() < 1e-14);
    // A point 1 m along x_B on a body spinning at r = 2 rad/s about z_B moves at
    // R (v + ω × r) = R (v + (0, 2, 0)).
    let p = Vector3::new(1.0, 0.0, 0.0);
    let expected = r * (s.velocity_body + Vector3::new(0.0, 2.0, 0.0));
    assert!((s.point_velocity_world(&p) - expected).norm() < 1e-14);
    assert!((s.point_world(&p) - (s.position_world + r * p)).norm() < 1e-14);
}

#[test]
fn euler_zyx_round_trips_and_matches_rz_ry_rx() {
    for &(yaw, pitch, roll) in &[
        (0.3, 0.2, -0.1),
        (-2.9, 1.3, 3.0),
        (1.57, -0.9, 0.0),
        (0.0, 0.0, 0.0),
        (3.1, -1.5, -2.0),
    ] {
        let q = dynamics::from_euler_zyx(yaw, pitch, roll);
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        let ry = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch);
        let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), roll);
        assert!(q.angle_to(&(rz * ry * rx)) < 1e-12);
        let (y2, p2, r2) = dynamics::euler_zyx(&q);
        assert!(
            (y2 - yaw).abs() < 1e-12 && (p2 - pitch).abs() < 1e-12 && (r2 - roll).abs() < 1e-12,
            "({yaw},{pitch},{roll}) -> ({y2},{p2},{r2})"
        );
    }
    // Pitch nose up positive: the nose (x_B) points up, i.e. towards −z_W.
    let q = dynamics::from_euler_zyx(0.0, 0.3, 0.0);
    assert!((q * Vector3::x()).z < 0.0);
    // Roll right side down positive: y_B tilts towards +z_W.
    let q = dynamics::from_euler_zyx(0.0, 0.0, 0.3);
    assert!((q * Vector3::y()).z > 0.0);
    // Gimbal lock: still a consistent decomposition.
    let q = dynamics::from_euler_zyx(0.4, std::f64::consts::FRAC_PI_2, 0.1);
    let (y, p, r) = dynamics::euler_zyx(&q);
    assert!(dynamics::from_euler_zyx(y, p, r).angle_to(&q) < 1e-6);
}

#[test]
fn eq1_rows_equal_the_tensor_form_for_a_full_tensor() {
    // Products of inertia as docs/conventions.md: I = [[Ixx,−Ixy,−Ixz],[−Ixy,Iyy,−Iyz],[−Ixz,−Iyz,Izz]].
    let (ixx, iyy, izz, ixy, ixz, iyz) = (2.3, 3.1, 4.2, 0.37, -0.21, 0.44);
    let m = 7.5;
    let body = RigidBody::from_moments(m, ixx, iyy, izz, ixy, ixz, iyz).unwrap();
    let (u, v, w) = (1.3, -0.7, 0.4);
    let (p, q, r) = (0.9, -1.7, 0.6);
    let (e0, e1, e2, e3) = (0.8f64, 0.2, -0.5, 0.3);
    let n = (e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3).sqrt();
    let (e0, e1, e2, e3) = (e0 / n, e1 / n, e2 / n, e3 / n);
    let f = Vector3::new(4.0, -3.0, 2.5);
    let mm = Vector3::new(-1.1, 0.8, 2.2);
    let y = dynamics::StateVector::from_column_slice(&[
        0.0, 0.0, 0.0, u, v, w, p, q, r, e0, e1, e2, e3,
    ]);
    let d = state_derivative(&body, &y, &Wrench::new(f, mm));
    let (pd, qd, rd) = (d[6], d[7], d[8]);
    // Eq. 1 rotational rows, transcribed literally.
    let rows = [
        (
            pd * ixx - qd * ixy - rd * ixz,
            mm.x + q * r * (iyy - izz) + (q * q - r * r) * iyz - p * r * ixy + p * q * ixz,
        ),
        (
            -pd * ixy + qd * iyy - rd * iyz,
            mm.y + p * r * (izz - ixx) + (r * r - p * p) * ixz - p * q * iyz + q * r * ixy,
        ),
        (
            -pd * ixz - qd * iyz + rd * izz,
            mm.z + p * q * (ixx - iyy) + (p * p - q * q) * ixy - q * r * ixz + p * r * iyz,
        ),
    ];
    for (k, (lhs, rhs)) in rows.iter().enumerate() {
        assert!((lhs - rhs).abs() < 1e-12, "row {k}: {lhs} vs {rhs}");
    }
    // Translational rows in the corrected form (Coriolis terms not divided by m).
    assert!((d[3] - (f.x / m + r * v - q * w)).abs() < 1e-13);
    assert!((d[4] - (f.y / m + p * w - r * u)).abs() < 1e-13);
    assert!((d[5] - (f.z / m + q * u - p * v)).abs() < 1e-13);
    // Quaternion rows of eq. 1.
    assert!((d[9] - 0.5 * (-e1 * p - e2 * q - e3 * r)).abs() < 1e-14);
    assert!((d[10] - 0.5 * (e0 * p - e3 * q + e2 * r)).abs() < 1e-14);
    assert!((d[11] - 0.5 * (e3 * p + e0 * q - e1 * r)).abs() < 1e-14);
    assert!((d[12] - 0.5 * (-e2 * p + e1 * q + e0 * r)).abs() < 1e-14);
    // Ẋ = R(q) (u, v, w).
    let att = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(e0, e1, e2, e3));
    let xd = att * Vector3::new(u, v, w);
    assert!((Vector3::new(d[0], d[1], d[2]) - xd).norm() < 1e-14);
}

#[test]
fn several_bodies_advance_independently() {
    let a = RigidBody::cuboid(2.0, 1.0, 0.5, 0.3).unwrap();
    let b = full_tensor_body();
    let bodies = [a.clone(), b.clone()];
    let frozen = FrozenWrenches(vec![
        Wrench::new(Vector3::new(1.0, 0.0, 0.0), Vector3::zeros()),
        Wrench::new(Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)),
    ]);
    let mut states = [BodyState::default(), BodyState::default()];
    let mut integ = Integrator::new(Scheme::Ab5, 2);
    for n in 0..100 {
        integ
            .step(
                n as f64 * 0.01,
                0.01,
                &bodies,
                &mut states,
                &frozen,
                &Gravity::standard(),
            )
            .unwrap();
    }
    // Each must equal the same body integrated alone.
    for (i, body) in bodies.iter().enumerate() {
        let alone = FrozenWrenches(vec![frozen.0[i]]);
        let mut s = [BodyState::default()];
        let mut one = Integrator::new(Scheme::Ab5, 1);
        for n in 0..100 {
            one.step(
                n as f64 * 0.01,
                0.01,
                std::slice::from_ref(body),
                &mut s,
                &alone,
                &Gravity::standard(),
            )
            .unwrap();
        }
        assert_eq!(s[0], states[i], "body {i}");
    }
}

/// The force-family semantics: `rk4-live` re-evaluates only the live family at the stages,
/// `rk4-frozen` neither, `rk4` both. A spring placed in the live family must therefore
/// give `rk4-live` = `rk4`, and in the frozen family `rk4-live` = `rk4-frozen`.
#[test]
fn rk4_live_re_evaluates_only_the_live_family() {
    use dynamics::verification::LinearSpring;
    let body = RigidBody::new(40.0, Matrix3::identity()).unwrap();
    let start = BodyState::at_rest(Vector3::new(1.0, 0.0, 0.0));
    let spring = LinearSpring { k: 1000.0 };
    let go = |scheme, frozen: &dyn ForceModel, live: &dyn ForceModel| {
        run(scheme, 0.01, 300, &body, start, frozen, live, |_| {})
    };
    assert_eq!(
        go(Scheme::Rk4Live, &NoForce, &spring),
        go(Scheme::Rk4, &spring, &NoForce)
    );
    assert_eq!(
        go(Scheme::Rk4Live, &spring, &NoForce),
        go(Scheme::Rk4Frozen, &spring, &NoForce)
    );
    assert_eq!(
        go(Scheme::Rk4Frozen, &NoForce, &spring),
        go(Scheme::Rk4Frozen, &spring, &NoForce)
    );
    assert_ne!(
        go(Scheme::Rk4, &spring, &NoForce),
        go(Scheme::Rk4Frozen, &spring, &NoForce)
    );
}
