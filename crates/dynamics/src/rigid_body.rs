//! Mass properties of one rigid body, validated once at construction.

use crate::error::DynamicsError;
use crate::mass_properties::{MassProperties, MassPropertiesError};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Mass properties of a rigid body whose body frame B has its origin at the CG.
///
/// The inertia tensor is stored in B with the sign convention of docs/conventions.md:
/// `I = [[Ixx, −Ixy, −Ixz], [−Ixy, Iyy, −Iyz], [−Ixz, −Iyz, Izz]]`, products of inertia
/// `Ixy = ∫xy dm`. Fields are private so every instance is physically valid.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    mass: f64,
    inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
    principal_moments: Vector3<f64>,
    principal_axes: Matrix3<f64>,
}

/// Relative tolerance for symmetry and the triangle inequality: a thin plate sits exactly
/// on I_z = I_x + I_y, so equality must pass despite rounding of the user's numbers.
const REL_TOL: f64 = 1e-10;

impl RigidBody {
    /// Builds a body from its mass (kg) and full inertia tensor in B about the CG (kg·m²).
    ///
    /// Rejects a non-positive or non-finite mass, a non-finite or asymmetric tensor, a
    /// tensor that is not positive definite (the smallest eigenvalue is reported), and
    /// principal moments that violate the triangle inequality.
    pub fn new(mass: f64, inertia: Matrix3<f64>) -> Result<Self, DynamicsError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(DynamicsError::InvalidMass { mass });
        }
        for row in 0..3 {
            for col in 0..3 {
                let value = inertia[(row, col)];
                if !value.is_finite() {
                    return Err(DynamicsError::NonFiniteInertia { row, col, value });
                }
            }
        }
        let scale = inertia.abs().max().max(f64::MIN_POSITIVE);
        for (row, col) in [(0, 1), (0, 2), (1, 2)] {
            let (upper, lower) = (inertia[(row, col)], inertia[(col, row)]);
            if (upper - lower).abs() > REL_TOL * scale {
                return Err(DynamicsError::InertiaNotSymmetric {
                    row,
                    col,
                    upper,
                    lower,
                });
            }
        }
        let sym = (inertia + inertia.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let moments = Vector3::new(
            eig.eigenvalues[order[0]],
            eig.eigenvalues[order[1]],
            eig.eigenvalues[order[2]],
        );
        if moments[0] <= 0.0 {
            return Err(DynamicsError::InertiaNotPositiveDefinite {
                eigenvalue: moments[0],
            });
        }
        // Sorted ascending, only the largest can exceed the sum of the other two.
        if moments[0] + moments[1] < moments[2] * (1.0 - REL_TOL) {
            return Err(DynamicsError::InertiaTriangleInequality {
                i1: moments[0],
                i2: moments[1],
                i3: moments[2],
            });
        }
        let mut axes = Matrix3::from_columns(&[
            eig.eigenvectors.column(order[0]).into_owned(),
            eig.eigenvectors.column(order[1]).into_owned(),
            eig.eigenvectors.column(order[2]).into_owned(),
        ]);
        if axes.determinant() < 0.0 {
            axes.set_column(2, &(-axes.column(2)));
        }
        let inertia_inv = sym
            .try_inverse()
            .ok_or(DynamicsError::InertiaNotPositiveDefinite {
                eigenvalue: moments[0],
            })?;
        Ok(Self {
            mass,
            inertia: sym,
            inertia_inv,
            principal_moments: moments,
            principal_axes: axes,
        })
    }

    /// Builds a body from moments and products of inertia (kg·m²) in B about the CG,
    /// with products `Ixy = ∫xy dm` (they enter the tensor with a minus sign).
    pub fn from_moments(
        mass: f64,
        ixx: f64,
        iyy: f64,
        izz: f64,
        ixy: f64,
        ixz: f64,
        iyz: f64,
    ) -> Result<Self, DynamicsError> {
        Self::new(
            mass,
            Matrix3::new(ixx, -ixy, -ixz, -ixy, iyy, -iyz, -ixz, -iyz, izz),
        )
    }

    /// A homogeneous cuboid of mass `mass` (kg) and edges `lx, ly, lz` (m) along B's axes.
    ///
    /// Built by [`MassProperties::from_cuboid`], the crate's one cuboid-inertia formula,
    /// so a zero, negative or non-finite mass or edge is refused: a bad mass as
    /// [`DynamicsError::InvalidMass`], a bad edge as [`DynamicsError::InvalidSetting`]
    /// naming `lx`, `ly` or `lz`. (A zero edge, a flat plate, is a limit no load reaches;
    /// give its moments with [`RigidBody::from_moments`] if one is really wanted.)
    pub fn cuboid(mass: f64, lx: f64, ly: f64, lz: f64) -> Result<Self, DynamicsError> {
        MassProperties::from_cuboid(mass, lx, ly, lz)
            .map_err(|e| match e {
                MassPropertiesError::NonPositive {
                    field: "mass",
                    value,
                } => DynamicsError::InvalidMass { mass: value },
                MassPropertiesError::NonPositive { field, value } => {
                    DynamicsError::InvalidSetting {
                        field,
                        value: value.to_string(),
                        reason: "a cuboid edge must be finite and > 0, m",
                    }
                }
                // from_cuboid checks only positivity today; keep any future reason readable.
                other => DynamicsError::InvalidSetting {
                    field: "cuboid",
                    value: other.to_string(),
                    reason: "the cuboid's mass properties could not be computed",
                },
            })?
            .to_rigid_body()
    }

    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Inertia tensor in B about the CG, kg·m² (symmetric, positive definite).
    pub fn inertia(&self) -> &Matrix3<f64> {
        &self.inertia
    }

    /// Inverse of the inertia tensor in B, 1/(kg·m²).
    pub fn inertia_inv(&self) -> &Matrix3<f64> {
        &self.inertia_inv
    }

    /// Principal moments of inertia, ascending, kg·m².
    pub fn principal_moments(&self) -> &Vector3<f64> {
        &self.principal_moments
    }

    /// Principal axes as the columns of a proper rotation matrix, in B (column k belongs
    /// to `principal_moments()[k]`).
    pub fn principal_axes(&self) -> &Matrix3<f64> {
        &self.principal_axes
    }
}
