//! Mass, centre of gravity and inertia tensor of homogeneous solids: a cuboid, and any
//! closed, outward-oriented triangle mesh (e.g. a load from an STL file).
//!
//! **Mesh method** (exact for the polyhedron, no quadrature error). Pick a reference
//! point r (the vertex mean, so large coordinates do not cancel). Each triangle (a, b, c)
//! relative to r spans a tetrahedron with r whose signed volume is V_t = a·(b×c)/6,
//! positive when the triangle faces away from r. By the divergence theorem the solid is
//! the signed sum of these tetrahedra, so any volume integral is the signed sum of the
//! tetrahedra's integrals. For a tetrahedron with vertices v_0 = 0, v_1, v_2, v_3, the
//! affine map from the unit simplex and the Dirichlet integral ∫x^i y^j z^k dV =
//! i! j! k!/(i+j+k+3)! over the unit simplex give
//!
//! - ∫ dV = V_t,
//! - ∫ x dV = V_t (v_1 + v_2 + v_3)/4,
//! - ∫ x xᵀ dV = V_t/20 · (Σ_k v_k v_kᵀ + s sᵀ), s = v_1 + v_2 + v_3.
//!
//! (Check on the unit simplex: ∫x² = 1/60 = (1/6)/20·(1 + 1), ∫xy = 1/120 =
//! (1/6)/20·(0 + 1).) Summing gives V, the first moment and the second-moment matrix
//! C = ∫ x xᵀ dV about r; the CG is r + first/V, C is shifted to the CG by
//! C_cg = C − V d dᵀ (d = first/V), and the inertia tensor is ρ (tr(C_cg) 𝟙 − C_cg),
//! i.e. I_xx = ρ∫(y² + z²) dV and the off-diagonal −I_xy = −ρ∫xy dV, the sign convention
//! of docs/conventions.md.

use crate::error::DynamicsError;
use crate::rigid_body::RigidBody;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use thiserror::Error;

/// Mass properties of a homogeneous solid, in the frame its geometry was given in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// mass, kg
    pub mass: f64,
    /// centre of gravity in the geometry's frame, m
    pub cg: Vector3<f64>,
    /// inertia tensor about the CG along the geometry's axes, kg·m², with the sign
    /// convention of docs/conventions.md (off-diagonal −I_xy, I_xy = ∫xy dm)
    pub inertia_about_cg: Matrix3<f64>,
}

/// Why mass properties could not be computed; each names the field and the fix.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MassPropertiesError {
    /// Density or mass not a positive finite number.
    #[error("{field} = {value} is invalid: it must be finite and > 0")]
    NonPositive {
        /// `density`, `mass`, `lx`, `ly` or `lz`
        field: &'static str,
        /// the rejected value (kg/m³, kg or m)
        value: f64,
    },
    /// The mesh has no triangles.
    #[error("the mesh has no triangles: give a closed surface")]
    EmptyMesh,
    /// A vertex coordinate is NaN or infinite.
    #[error("mesh vertex {vertex} has a non-finite coordinate {value}: fix the mesh file")]
    NonFiniteVertex {
        /// index of the vertex
        vertex: usize,
        /// the rejected coordinate, m
        value: f64,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("mesh triangle {triangle} refers to vertex {index}, but only {n_vertices} are given")]
    VertexIndexOutOfRange {
        /// index of the triangle
        triangle: usize,
        /// the out-of-range vertex index
        index: u32,
        /// number of vertices
        n_vertices: usize,
    },
    /// Some edge is not shared by exactly two triangles traversing it in opposite
    /// directions: the surface is open, or its triangles are not consistently oriented.
    #[error(
        "the mesh is not a closed, consistently oriented surface: edge ({from}, {to}) is \
         traversed {forward} time(s) in that direction and {backward} time(s) backwards \
         (need 1 and 1); merge duplicate vertices, fill holes, or flip the odd triangles"
    )]
    NotClosedOriented {
        /// first vertex of the offending edge
        from: u32,
        /// second vertex of the offending edge
        to: u32,
        /// number of triangles traversing from → to
        forward: usize,
        /// number of triangles traversing to → from
        backward: usize,
    },
    /// The volume sum overflowed: coordinates far too large (wrong units?).
    #[error(
        "the mesh volume is not finite ({volume}): vertex coordinates are too large; \
         give them in metres (scale the STL)"
    )]
    VolumeOverflow {
        /// the non-finite volume, m³
        volume: f64,
    },
    /// The enclosed signed volume is not positive.
    #[error(
        "inverted normals (signed volume {volume:e} m³): the triangles must be ordered \
         counter-clockwise seen from outside; reverse every triangle's vertex order"
    )]
    InvertedNormals {
        /// the signed volume found, m³
        volume: f64,
    },
}

impl MassProperties {
    /// A homogeneous cuboid of `mass` (kg) with edges `lx, ly, lz` (m) along the axes,
    /// centred on the origin: I = m/12 diag(ly² + lz², lx² + lz², lx² + ly²).
    pub fn from_cuboid(mass: f64, lx: f64, ly: f64, lz: f64) -> Result<Self, MassPropertiesError> {
        for (field, value) in [("mass", mass), ("lx", lx), ("ly", ly), ("lz", lz)] {
            positive(field, value)?;
        }
        let k = mass / 12.0;
        Ok(Self {
            mass,
            cg: Vector3::zeros(),
            inertia_about_cg: Matrix3::from_diagonal(&Vector3::new(
                k * (ly * ly + lz * lz),
                k * (lx * lx + lz * lz),
                k * (lx * lx + ly * ly),
            )),
        })
    }

    /// A homogeneous cuboid of `density` (kg/m³) with edges `lx, ly, lz` (m).
    pub fn from_cuboid_density(
        density: f64,
        lx: f64,
        ly: f64,
        lz: f64,
    ) -> Result<Self, MassPropertiesError> {
        positive("density", density)?;
        Self::from_cuboid(density * lx * ly * lz, lx, ly, lz)
    }

    /// A homogeneous solid bounded by a closed triangle mesh: `vertices` in m (any
    /// frame), `triangles` as vertex indices ordered counter-clockwise seen from outside
    /// (outward normals, the STL convention), `density` in kg/m³. See the module doc for
    /// the method. Refuses an empty mesh, a non-finite vertex, an index out of range, an
    /// open or inconsistently oriented surface, and a non-positive enclosed volume.
    pub fn from_triangle_mesh(
        vertices: &[Vector3<f64>],
        triangles: &[[u32; 3]],
        density: f64,
    ) -> Result<Self, MassPropertiesError> {
        positive("density", density)?;
        if triangles.is_empty() {
            return Err(MassPropertiesError::EmptyMesh);
        }
        for (vertex, v) in vertices.iter().enumerate() {
            if let Some(&value) = v.iter().find(|c| !c.is_finite()) {
                return Err(MassPropertiesError::NonFiniteVertex { vertex, value });
            }
        }
        check_closed_oriented(vertices.len(), triangles)?;

        let reference = vertices.iter().sum::<Vector3<f64>>() / vertices.len() as f64;
        let mut six_volume = 0.0;
        let mut first_24 = Vector3::zeros(); // 24 × ∫x dV
        let mut second_120 = Matrix3::zeros(); // 120 × ∫x xᵀ dV
        for t in triangles {
            let [a, b, c] = t.map(|i| vertices[i as usize] - reference);
            let d = a.dot(&b.cross(&c)); // 6 V_t
            let s = a + b + c;
            six_volume += d;
            first_24 += s * d;
            second_120 +=
                (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose()) * d;
        }
        let volume = six_volume / 6.0;
        if !volume.is_finite() {
            return Err(MassPropertiesError::VolumeOverflow { volume });
        }
        if volume <= 0.0 {
            return Err(MassPropertiesError::InvertedNormals { volume });
        }
        let offset = first_24 / (24.0 * volume);
        let c_cg = second_120 / 120.0 - offset * offset.transpose() * volume;
        let inertia = (Matrix3::identity() * c_cg.trace() - c_cg) * density;
        Ok(Self {
            mass: density * volume,
            cg: reference + offset,
            // Symmetrise: the sums are symmetric up to rounding, and RigidBody checks it.
            inertia_about_cg: (inertia + inertia.transpose()) * 0.5,
        })
    }

    /// Volume, m³, for a solid of density `density` (kg/m³): mass / density.
    pub fn volume(&self, density: f64) -> f64 {
        self.mass / density
    }

    /// The validated [`RigidBody`] (body frame: origin at the CG, the geometry's axes).
    pub fn to_rigid_body(&self) -> Result<RigidBody, DynamicsError> {
        RigidBody::new(self.mass, self.inertia_about_cg)
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), MassPropertiesError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MassPropertiesError::NonPositive { field, value })
    }
}

/// The divergence theorem needs a closed surface; consistent orientation makes the
/// signed volumes add up. Both hold iff every directed edge occurs once and its reverse
/// once (a watertight 2-manifold).
fn check_closed_oriented(
    n_vertices: usize,
    triangles: &[[u32; 3]],
) -> Result<(), MassPropertiesError> {
    let mut directed: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * triangles.len());
    for (triangle, t) in triangles.iter().enumerate() {
        if let Some(&index) = t.iter().find(|&&i| i as usize >= n_vertices) {
            return Err(MassPropertiesError::VertexIndexOutOfRange {
                triangle,
                index,
                n_vertices,
            });
        }
        for (p, q) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *directed.entry((p, q)).or_insert(0) += 1;
        }
    }
    let mut bad: Option<(u32, u32, usize, usize)> = None;
    for (&(p, q), &forward) in &directed {
        let backward = directed.get(&(q, p)).copied().unwrap_or(0);
        if forward != 1 || backward != 1 {
            // Report the smallest offending edge so the message is deterministic.
            match bad {
                Some((bp, bq, _, _)) if (bp, bq) < (p, q) => {}
                _ => bad = Some((p, q, forward, backward)),
            }
        }
    }
    match bad {
        None => Ok(()),
        Some((from, to, forward, backward)) => Err(MassPropertiesError::NotClosedOriented {
            from,
            to,
            forward,
            backward,
        }),
    }
}
