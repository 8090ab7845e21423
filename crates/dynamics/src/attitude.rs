//! Quaternion construction and Z-Y-X Euler angles (yaw ψ, pitch θ, roll φ).

use crate::error::DynamicsError;
use nalgebra::{Quaternion, UnitQuaternion};

/// Builds the body→world attitude from raw scalar-first components (e0, e1, e2, e3),
/// normalising them. A zero or non-finite quaternion is an error.
pub fn attitude_from_components(
    e0: f64,
    e1: f64,
    e2: f64,
    e3: f64,
) -> Result<UnitQuaternion<f64>, DynamicsError> {
    let q = Quaternion::new(e0, e1, e2, e3);
    let norm = q.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(DynamicsError::ZeroQuaternion { norm });
    }
    Ok(UnitQuaternion::new_unchecked(q / norm))
}

/// Attitude from Z-Y-X Euler angles in radians: R = Rz(yaw)·Ry(pitch)·Rx(roll), pitch nose
/// up positive, roll right side down positive (docs/conventions.md).
///
/// Infallible for finite angles, which is how the tests and internal callers use it; a NaN
/// or infinite angle gives a NaN quaternion, so angles that come from input (a case file,
/// a command line) must go through [`try_from_euler_zyx`], which refuses them.
pub fn from_euler_zyx(yaw: f64, pitch: f64, roll: f64) -> UnitQuaternion<f64> {
    let (sy, cy) = (0.5 * yaw).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sr, cr) = (0.5 * roll).sin_cos();
    UnitQuaternion::new_unchecked(Quaternion::new(
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    ))
}

/// [`from_euler_zyx`] for angles from input: a NaN or infinite `yaw`, `pitch` or `roll`
/// (radians) is an error naming it instead of a NaN "unit" quaternion.
pub fn try_from_euler_zyx(
    yaw: f64,
    pitch: f64,
    roll: f64,
) -> Result<UnitQuaternion<f64>, DynamicsError> {
    for (field, value) in [("yaw", yaw), ("pitch", pitch), ("roll", roll)] {
        if !value.is_finite() {
            return Err(DynamicsError::InvalidSetting {
                field,
                value: value.to_string(),
                reason: "Euler angles must be finite (radians)",
            });
        }
    }
    Ok(from_euler_zyx(yaw, pitch, roll))
}

/// Z-Y-X Euler angles (yaw, pitch, roll) in radians of a body→world attitude; yaw and roll
/// in (−π, π], pitch in [−π/2, π/2]. At pitch = ±90° (gimbal lock) roll is set to 0 and
/// the whole rotation about the vertical is reported as yaw.
pub fn euler_zyx(attitude: &UnitQuaternion<f64>) -> (f64, f64, f64) {
    let r = attitude.to_rotation_matrix();
    let m = r.matrix();
    let sin_pitch = (-m[(2, 0)]).clamp(-1.0, 1.0);
    let pitch = sin_pitch.asin();
    if sin_pitch.abs() > 1.0 - 1e-12 {
        // Gimbal lock: only yaw − sign·roll is defined.
        let yaw = (-m[(0, 1)]).atan2(m[(1, 1)]);
        return (yaw, pitch, 0.0);
    }
    let yaw = m[(1, 0)].atan2(m[(0, 0)]);
    let roll = m[(2, 1)].atan2(m[(2, 2)]);
    (yaw, pitch, roll)
}
