//! Trim: the steady state of load and sling at the case's airspeed (the frame moving
//! with the carrier, so the load is at rest: v = ω = 0) where gravity, the sling and the
//! quasi-steady aerodynamics balance in force and moment.
//!
//! Six unknowns (CG position, attitude as a world rotation vector about a guess), six
//! equations (world force and moment), solved by Levenberg–Marquardt (a Newton step
//! damped towards gradient descent while it fails to reduce the residual) with a
//! central-difference Jacobian, from the hanging state leaned back by the drag's angle.
//! Yaw on a point apex has no sling stiffness; the aerodynamic yaw moment fixes it, and
//! where nothing does (still air) the damped step leaves it where it started.

use dynamics::{from_euler_zyx, BodyState};
use nalgebra::{Matrix6, UnitQuaternion, Vector3, Vector6};

use super::Model;
use crate::events;

/// Converged when the unbalanced force is below this fraction of the weight (and the
/// moment below it times weight × d).
pub const TOLERANCE: f64 = 1e-10;

/// A trim with the load within this angle of the suspension point's horizontal is
/// refused: the load would fly level with its hook, the table's attitudes (measured at
/// α = 0) no longer describe it, and the trailing angle is no longer a sling angle.
pub const MAX_TRIM_TRAILING_DEG: f64 = 85.0;

/// One steady state.
#[derive(Debug, Clone)]
pub struct Trim {
    /// The steady state (v = ω = 0).
    pub state: BodyState,
    /// Trailing angle (CONVENTIONS), deg.
    pub trailing_deg: f64,
    /// Z-Y-X Euler angles (yaw, pitch, roll), deg.
    pub euler_deg: [f64; 3],
    /// Yaw relative to the wind, folded into [0°, 90°] (0 narrow side forward), deg.
    pub beta_folded_deg: f64,
    /// Tensions of the legs (and pendant), N.
    pub tensions: Vec<f64>,
    /// Unbalanced force / weight at the solution.
    pub residual: f64,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Static yaw stiffness ∂N/∂ψ about the sling line with the rest held, N·m/rad: < 0
    /// turns the load back (weathercock stable), > 0 away from this trim.
    pub yaw_stiffness: f64,
}

impl Trim {
    /// Whether the yaw moment turns the load back towards this trim (or is neutral to
    /// rounding, as on a point apex in still air).
    pub fn statically_stable_in_yaw(&self, model: &Model<'_>) -> bool {
        let (d, _) = model.scales();
        let weight = model.case.body.mass() * model.case.g.max(1e-12);
        self.yaw_stiffness <= 1e-8 * weight * d
    }
}

/// The trim at narrow side forward, and what trims instead when that is not statically
/// stable in yaw or does not exist.
#[derive(Debug, Clone)]
pub struct TrimReport {
    /// The narrow-side-forward trim, or why there is none.
    pub ns: Result<Trim, String>,
    /// A statically stable trim at another yaw (the smallest folded yaw found), when the
    /// NS trim is missing or statically unstable.
    pub instead: Option<Trim>,
    /// One line for the reader.
    pub note: String,
}

/// Residual scaling: weight and characteristic length.
fn scales(model: &Model<'_>) -> (f64, f64) {
    let (d, _) = model.scales();
    let weight = model.case.body.mass() * model.case.g;
    (weight.max(1e-9 * model.case.body.mass()), d)
}

/// The state at unknowns `z` (δp / d, φ) about the guess.
fn state_at(p0: &Vector3<f64>, q0: &UnitQuaternion<f64>, d: f64, z: &Vector6<f64>) -> BodyState {
    let q = UnitQuaternion::from_scaled_axis(Vector3::new(z[3], z[4], z[5])) * q0;
    BodyState::new(
        p0 + Vector3::new(z[0], z[1], z[2]) * d,
        Vector3::zeros(),
        Vector3::zeros(),
        q,
    )
}

fn residual(model: &Model<'_>, s: &BodyState, weight: f64, d: f64) -> Vector6<f64> {
    let w = model.wrench_world(s);
    let mut r = w / weight;
    for k in 3..6 {
        r[k] /= d;
    }
    r
}

/// The starting guess at yaw `beta` (rad) from the wind: hanging below the suspension
/// point at that yaw, leaned aft by the angle whose tangent is the drag over the weight.
fn guess(model: &Model<'_>, beta: f64) -> BodyState {
    let case = model.case;
    let heading = case.air.upwind_heading();
    let q = from_euler_zyx(heading + beta, 0.0, 0.0);
    let s0 = model.suspension(&case.rest);
    let below = s0 + Vector3::z() * (case.rest.position_world - s0).norm();
    let hanging = BodyState::new(below, Vector3::zeros(), Vector3::zeros(), q);
    let f = model.wrench_world(&hanging);
    let weight = case.body.mass() * case.g;
    // The sling pulls up at rest; the aerodynamic force is what is left horizontally.
    let horizontal = Vector3::new(f[0], f[1], 0.0);
    if horizontal.norm() < 1e-12 * weight.max(1e-12) {
        return hanging;
    }
    let angle = horizontal.norm().atan2(weight.max(1e-12));
    // Rotate about the horizontal axis that carries the load along the push.
    let axis = Vector3::z().cross(&horizontal).normalize();
    let rot = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(axis), angle);
    BodyState::new(
        s0 + rot * (below - s0),
        Vector3::zeros(),
        Vector3::zeros(),
        rot * q,
    )
}

/// Solves for a trim starting at yaw `beta` (rad) from the wind.
pub fn solve_from(model: &Model<'_>, beta: f64) -> Result<Trim, String> {
    let (weight, d) = scales(model);
    let start = guess(model, beta);
    let (mut p0, mut q0) = (start.position_world, start.attitude);
    let zero = Vector6::zeros();
    let mut s = state_at(&p0, &q0, d, &zero);
    let mut r = residual(model, &s, weight, d);
    let mut mu = 1e-3;
    let h = 1e-7;
    let mut iterations = 0;
    while r.amax() > TOLERANCE {
        iterations += 1;
        if iterations > 200 {
            return Err(format!(
                "no trim found from yaw {:.1}° (unbalanced load {:.2e} of the weight after 200 iterations)",
                beta.to_degrees(),
                r.amax()
            ));
        }
        let mut j = Matrix6::zeros();
        for k in 0..6 {
            let mut dz = Vector6::zeros();
            dz[k] = h;
            let rp = residual(model, &state_at(&p0, &q0, d, &dz), weight, d);
            let rm = residual(model, &state_at(&p0, &q0, d, &(-dz)), weight, d);
            j.set_column(k, &((rp - rm) / (2.0 * h)));
        }
        let jtj = j.transpose() * j;
        let g = j.transpose() * r;
        let mut accepted = false;
        for _ in 0..30 {
            let mut m = jtj;
            for k in 0..6 {
                m[(k, k)] += mu * (jtj[(k, k)] + 1e-12);
            }
            let Some(step) = m.lu().solve(&(-g)) else {
                mu *= 10.0;
                continue;
            };
            // At most a tenth of the sling length and 0.2 rad per iteration.
            let n = step.amax();
            let step = if n > 0.1 { step * (0.1 / n) } else { step };
            let trial = state_at(&p0, &q0, d, &step);
            let rt = residual(model, &trial, weight, d);
            if rt.norm() < r.norm() {
                s = trial;
                r = rt;
                p0 = s.position_world;
                q0 = s.attitude;
                mu = (mu / 3.0).max(1e-12);
                accepted = true;
                break;
            }
            mu *= 4.0;
        }
        if !accepted {
            return Err(format!(
                "no trim found from yaw {:.1}° (the damped Newton step stalled at an unbalanced load of {:.2e} of the weight)",
                beta.to_degrees(),
                r.amax()
            ));
        }
    }
    let sus = model.suspension(&s);
    let trailing = events::trailing_deg(s.position_world.into(), sus.into());
    let drop = (s.position_world - sus).z;
    let lean = (s.position_world - sus)
        .xy()
        .norm()
        .atan2(drop)
        .to_degrees();
    if drop <= 0.0 || lean >= MAX_TRIM_TRAILING_DEG {
        return Err(format!(
            "no trim with the load below its suspension point: the sling leans {lean:.1}° from the vertical (limit {MAX_TRIM_TRAILING_DEG}°)"
        ));
    }
    let (yaw, pitch, roll) = s.euler_zyx();
    // Yaw stiffness about the sling line, the rest of the state held.
    let line = (s.position_world - sus).normalize();
    let eps = 1e-6;
    let turned = |a: f64| {
        let mut t = s;
        t.attitude = UnitQuaternion::from_scaled_axis(line * a) * s.attitude;
        model.wrench_world(&t)
    };
    let mz = |w: Vector6<f64>| Vector3::new(w[3], w[4], w[5]).dot(&line);
    let yaw_stiffness = (mz(turned(eps)) - mz(turned(-eps))) / (2.0 * eps);
    Ok(Trim {
        state: s,
        trailing_deg: trailing,
        euler_deg: [yaw.to_degrees(), pitch.to_degrees(), roll.to_degrees()],
        beta_folded_deg: events::folded_relative_yaw_deg(yaw, model.case.air.upwind_heading()),
        tensions: model.tensions(&s),
        residual: r.amax(),
        iterations,
        yaw_stiffness,
    })
}

/// Yaw guesses (deg from the wind) for the other trims: the table's own spacing.
const OTHER_YAWS_DEG: [f64; 6] = [15.0, 30.0, 45.0, 60.0, 75.0, 90.0];

/// The NS trim and, when it is missing or statically unstable in yaw, the statically
/// stable trim with the smallest folded yaw that a start at 15°, 30°, … 90° reaches.
pub fn trim(model: &Model<'_>) -> TrimReport {
    let ns = solve_from(model, 0.0);
    let ns_ok = ns
        .as_ref()
        .is_ok_and(|t| t.statically_stable_in_yaw(model) && t.beta_folded_deg < 1.0);
    if ns_ok {
        return TrimReport {
            ns,
            instead: None,
            note: "narrow side forward".into(),
        };
    }
    let instead = OTHER_YAWS_DEG
        .iter()
        .filter_map(|b| solve_from(model, b.to_radians()).ok())
        .filter(|t| t.statically_stable_in_yaw(model))
        .min_by(|a, b| a.beta_folded_deg.total_cmp(&b.beta_folded_deg));
    let where_instead = match &instead {
        Some(t) if t.beta_folded_deg > 89.0 => {
            "the load trims broad side forward (β = 90°) instead".to_string()
        }
        Some(t) => format!(
            "the load trims at β = {:.1}° from the wind instead",
            t.beta_folded_deg
        ),
        None => "no statically stable trim at any yaw".to_string(),
    };
    let note = match &ns {
        Ok(t) if t.beta_folded_deg >= 1.0 => format!(
            "the trim from narrow side forward turned to β = {:.1}°; {where_instead}",
            t.beta_folded_deg
        ),
        Ok(t) => format!(
            "narrow side forward is statically unstable in yaw (∂N/∂ψ = {:+.3e} N·m/rad); {where_instead}",
            t.yaw_stiffness
        ),
        Err(e) => format!("{e}; {where_instead}"),
    };
    TrimReport { ns, instead, note }
}
