//! The Jacobian of the full nonlinear state derivative about a reference state, by
//! central differences in minimal coordinates.
//!
//! Minimal coordinates x = (δp_W, V_W, ω_W, φ_W) ∈ R¹²: CG displacement, CG velocity and
//! angular velocity in world axes, and the attitude as a world rotation vector,
//! q = Exp(φ) ⊗ q_ref. A 13-component state with the quaternion would carry the
//! constraint |q| = 1 as a spurious zero eigenvalue; three rotation parameters carry none.
//! Their rates from eq. 1's state derivative: Ẋ as given, V̇_W = R (u̇ + ω_B × v_B)
//! (= F_W / m), ω̇_W = R ω̇_B, φ̇ = J_l⁻¹(φ) ω_W (J_l the left Jacobian of SO(3)).
//!
//! Each coordinate is scaled (d for positions, d√(g/d) for velocities, √(g/d) for rates,
//! 1 for angles) so the entries are O(1) and one relative step suits all of them.

use dynamics::BodyState;
use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

use super::Model;

/// Minimal state dimension.
pub const N: usize = 12;
/// A minimal state or its rate.
pub type Minimal = SVector<f64, N>;
/// A matrix on minimal states.
pub type MinimalMatrix = SMatrix<f64, N, N>;

/// Two Jacobians agree when their largest entry difference is below this fraction of the
/// largest entry (scaled coordinates): central-difference truncation is O(h²) ≈ 1e-10 at
/// the default step and rounding O(ε/h) ≈ 1e-11, so a disagreement at 1e-6 means the
/// difference crossed a kink (a cable going slack, a damper clamping) and is not a slope.
pub const AGREEMENT: f64 = 1e-6;

/// Relative steps tried in turn (scaled coordinates); each is checked against twice itself.
const STEPS: [f64; 4] = [1e-5, 1e-6, 1e-4, 1e-7];

/// The linearised dynamics ẋ = A x about a reference state.
#[derive(Debug, Clone)]
pub struct Linearisation {
    /// The reference (trim) state.
    pub reference: BodyState,
    /// Jacobian in scaled coordinates, A_s = S⁻¹ A S (same eigenvalues as A).
    pub scaled: MinimalMatrix,
    /// Relative step used.
    pub step: f64,
    /// Largest entry difference between the steps h and 2h, relative to the largest entry.
    pub difference: f64,
    /// Whether that difference met [`AGREEMENT`].
    pub converged: bool,
    /// Norm of the scaled state rate at the reference (0 at an exact trim).
    pub residual: f64,
}

/// J_l⁻¹(φ) = I − ½[φ]× + (1/θ² − (1 + cos θ)/(2θ sin θ)) [φ]×², θ = |φ|.
fn left_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let th = phi.norm();
    let k = phi.cross_matrix();
    // Series of the coefficient below θ = 1e-3: 1/12 + θ²/720, exact to rounding there.
    let c = if th < 1e-3 {
        1.0 / 12.0 + th * th / 720.0
    } else {
        1.0 / (th * th) - (1.0 + th.cos()) / (2.0 * th * th.sin())
    };
    Matrix3::identity() - 0.5 * k + c * k * k
}

/// The state at minimal coordinates `x` (physical units) about `reference`.
pub fn state_at(reference: &BodyState, x: &Minimal) -> BodyState {
    let phi = Vector3::new(x[9], x[10], x[11]);
    let q = UnitQuaternion::from_scaled_axis(phi) * reference.attitude;
    let v_w = reference.velocity_world() + Vector3::new(x[3], x[4], x[5]);
    let w_w = reference.omega_world() + Vector3::new(x[6], x[7], x[8]);
    BodyState::new(
        reference.position_world + Vector3::new(x[0], x[1], x[2]),
        q.inverse_transform_vector(&v_w),
        q.inverse_transform_vector(&w_w),
        q,
    )
}

/// The minimal-coordinate rate ẋ at `x` (physical units), from eq. 1's derivative.
pub fn rate(model: &Model<'_>, reference: &BodyState, x: &Minimal) -> Minimal {
    let s = state_at(reference, x);
    let d = model.derivative(&s);
    let u_dot = Vector3::new(d[3], d[4], d[5]);
    let w_dot = Vector3::new(d[6], d[7], d[8]);
    let v_w_dot = s.attitude * (u_dot + s.omega_body.cross(&s.velocity_body));
    let w_w_dot = s.attitude * w_dot;
    let phi = Vector3::new(x[9], x[10], x[11]);
    let phi_dot = left_jacobian_inverse(&phi) * s.omega_world();
    let mut out = Minimal::zeros();
    out.fixed_rows_mut::<3>(0)
        .copy_from(&Vector3::new(d[0], d[1], d[2]));
    out.fixed_rows_mut::<3>(3).copy_from(&v_w_dot);
    out.fixed_rows_mut::<3>(6).copy_from(&w_w_dot);
    out.fixed_rows_mut::<3>(9).copy_from(&phi_dot);
    out
}

/// Coordinate scales for `model`.
pub fn scales(model: &Model<'_>) -> Minimal {
    let (d, w0) = model.scales();
    let mut s = Minimal::zeros();
    for i in 0..3 {
        s[i] = d;
        s[3 + i] = d * w0;
        s[6 + i] = w0;
        s[9 + i] = 1.0;
    }
    s
}

/// Scaled central-difference Jacobian with relative step `h`.
fn jacobian(model: &Model<'_>, reference: &BodyState, scale: &Minimal, h: f64) -> MinimalMatrix {
    let mut a = MinimalMatrix::zeros();
    for j in 0..N {
        let mut dx = Minimal::zeros();
        dx[j] = h * scale[j];
        let plus = rate(model, reference, &dx);
        let minus = rate(model, reference, &(-dx));
        let col = (plus - minus).component_div(scale) / (2.0 * h);
        a.set_column(j, &col);
    }
    a
}

/// Linearises `model` about `reference`: the Jacobian at step h is accepted when it agrees
/// with the one at 2h to [`AGREEMENT`]; steps are tried from 1e-5 (the optimum ε^(1/3)
/// of a central difference) down to 1e-7 and up to 1e-4. When none agrees, the closest
/// pair's smaller step is kept and `converged` is false (the caller reports it).
pub fn linearise(model: &Model<'_>, reference: &BodyState) -> Linearisation {
    let scale = scales(model);
    let residual = rate(model, reference, &Minimal::zeros())
        .component_div(&scale)
        .norm();
    let mut best: Option<(f64, f64, MinimalMatrix)> = None;
    for &h in &STEPS {
        let a1 = jacobian(model, reference, &scale, h);
        let a2 = jacobian(model, reference, &scale, 2.0 * h);
        let size = a1.amax().max(1.0);
        let diff = (a1 - a2).amax() / size;
        if best.as_ref().is_none_or(|b| diff < b.1) {
            best = Some((h, diff, a1));
        }
        if diff <= AGREEMENT {
            break;
        }
    }
    let (step, difference, scaled) = best.expect("at least one step is tried");
    Linearisation {
        reference: *reference,
        scaled,
        step,
        difference,
        converged: difference <= AGREEMENT,
        residual,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_jacobian_inverse_undoes_the_rotation_rate() {
        // φ(t) = t·a: the rotation Exp(φ) spins at ω_W = a exactly, so J_l⁻¹(φ) a = a
        // (a ∥ φ); for a ⊥ φ the two branches (series, closed form) must meet at 1e-3.
        let a = Vector3::new(0.3, -0.2, 0.5);
        let m = left_jacobian_inverse(&(a * 0.7));
        assert!((m * a - a).norm() < 1e-15);
        let p = Vector3::new(1e-3 * (1.0 - 1e-12), 0.0, 0.0);
        let q = Vector3::new(1e-3 * (1.0 + 1e-12), 0.0, 0.0);
        let d = (left_jacobian_inverse(&p) - left_jacobian_inverse(&q)).amax();
        assert!(d < 1e-14, "{d}");
        // Against a numerical derivative of Exp: ω_W = (d/dt Exp(φ + t v)) Exp(φ)ᵀ.
        let phi = Vector3::new(0.4, -0.9, 0.2);
        let v = Vector3::new(-0.1, 0.3, 0.7);
        let h = 1e-6;
        let r = |t: f64| {
            UnitQuaternion::from_scaled_axis(phi + v * t)
                .to_rotation_matrix()
                .into_inner()
        };
        let w = (r(h) - r(-h)) / (2.0 * h) * r(0.0).transpose();
        let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        assert!((left_jacobian_inverse(&phi) * omega - v).norm() < 1e-8);
    }
}
