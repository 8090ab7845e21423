//! Six-degree-of-freedom rigid-body dynamics for slingsim.
//!
//! The equations are the paper's eq. 1 (body-frame velocities and rates, scalar-first
//! unit quaternion body→world, inertial position), with the translational rows in their
//! correct form u̇ = F_x/m + r v − q w (see docs/conventions.md). Forces enter as two
//! families ([`ForceModel`]): a *frozen* one (e.g. the flow solver's wrench, which the
//! coupled code can afford to evaluate only once per step) and a *live* one (gravity,
//! cables: cheap, re-evaluable at every Runge–Kutta stage). The [`Integrator`] offers the
//! schemes of the paper's integrator study (§III.A, eq. 5, Table 1) plus a symplectic
//! kick–drift–kick scheme; see `docs/dynamics.md`.
//!
//! Frames: W is inertial, x forward, y right, z down; B is body-fixed at the CG.

#![warn(missing_docs)]

pub mod attitude;
pub mod equations;
pub mod error;
pub mod exact_json;
pub mod forces;
pub mod integrators;
pub mod mass_properties;
pub mod rigid_body;
pub mod scheme;
pub mod state;
pub mod step_settings;
pub mod verification;
pub mod wrench;

pub use attitude::{attitude_from_components, euler_zyx, from_euler_zyx};
pub use equations::{state_derivative, StateVector, STATE_LEN};
pub use error::DynamicsError;
pub use exact_json::{from_exact_json, to_exact_json};
pub use forces::{ForceModel, FrozenWrenches, Gravity, NoForce, STANDARD_GRAVITY};
pub use integrators::Integrator;
pub use mass_properties::{MassProperties, MassPropertiesError};
pub use rigid_body::RigidBody;
pub use scheme::Scheme;
pub use state::BodyState;
pub use step_settings::StepSettings;
pub use wrench::Wrench;

/// Re-export of the nalgebra types used in this crate's public API.
pub use nalgebra::{Matrix3, UnitQuaternion, Vector3};
