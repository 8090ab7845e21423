//! The flow solver's lattice frame G (m): the world frame W turned 180° about y_W, so
//! the air moves along +x_G (the inlet at the −x_G face): x_G = −x_W (downstream),
//! y_G = y_W, z_G = −z_W (up). The turn is its own inverse, so the same map takes G
//! back to W; every W ↔ G conversion goes through here.

use std::ops::Neg;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// W → G (and G → W) as a matrix.
pub fn r_gw() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0))
}

/// W → G (and G → W) as a rotation of attitudes.
pub fn q_gw() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI)
}

/// The components of a vector turned from one frame into the other (output arrays).
pub fn turn<T: Copy + Neg<Output = T>>(v: [T; 3]) -> [T; 3] {
    [-v[0], v[1], -v[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_turn_is_its_own_inverse_and_one_map() {
        let v = Vector3::new(1.5, -2.0, 0.25);
        assert_eq!(r_gw() * (r_gw() * v), v);
        assert!(((q_gw() * q_gw()).angle()).abs() < 1e-12);
        let by_q = q_gw() * v;
        let by_r = r_gw() * v;
        assert!((by_q - by_r).norm() < 1e-12, "{by_q} {by_r}");
        assert_eq!(turn([by_r.x, by_r.y, by_r.z]), [v.x, v.y, v.z]);
    }
}
