//! Uniform gravity acting at the CG.

use super::ForceModel;
use crate::rigid_body::RigidBody;
use crate::state::BodyState;
use crate::wrench::Wrench;
use nalgebra::Vector3;

/// Standard gravity, m/s² (docs/conventions.md default).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Uniform gravitational field; acts at the CG, so it exerts no moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity {
    /// gravitational acceleration in the world frame, m/s² (+z is down: (0, 0, +g))
    pub g_world: Vector3<f64>,
}

impl Gravity {
    /// Standard gravity 9.80665 m/s² along +z_W (down).
    pub fn standard() -> Self {
        Self::down(STANDARD_GRAVITY)
    }

    /// Gravity of magnitude `g` (m/s²) along +z_W (down).
    pub fn down(g: f64) -> Self {
        Self {
            g_world: Vector3::new(0.0, 0.0, g),
        }
    }
}

impl Default for Gravity {
    fn default() -> Self {
        Self::standard()
    }
}

impl ForceModel for Gravity {
    fn add_wrenches(
        &self,
        _t: f64,
        bodies: &[RigidBody],
        states: &[BodyState],
        out: &mut [Wrench],
    ) {
        for ((body, state), w) in bodies.iter().zip(states).zip(out.iter_mut()) {
            w.force_body += state.world_to_body(&(self.g_world * body.mass()));
        }
    }
}
