//! The box's dimensions and the reference quantities of docs/conventions.md.

use crate::error::GeometryError;

/// A rectangular box's dimensions along the body axes, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxReference {
    /// Extent along x_B (the "nose" axis), m.
    pub length: f64,
    /// Extent along y_B, m.
    pub width: f64,
    /// Extent along z_B, m.
    pub height: f64,
}

impl BoxReference {
    /// A box of the given length (x_B), width (y_B) and height (z_B), m; each must be a
    /// finite length > 0.
    pub fn new(length: f64, width: f64, height: f64) -> Result<Self, GeometryError> {
        for (field, value) in [("length", length), ("width", width), ("height", height)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(GeometryError::NotPositive { field, value });
            }
        }
        Ok(Self {
            length,
            width,
            height,
        })
    }

    /// The paper's 1/11-scale CONEX model (Table 2): 0.23368 × 0.16764 × 0.17145 m.
    pub fn paper_conex() -> Self {
        Self {
            length: 0.23368,
            width: 0.16764,
            height: 0.17145,
        }
    }

    /// Reference area S = (W·H + L·H)/2, the mean of the front and side faces, m².
    pub fn reference_area(&self) -> f64 {
        0.5 * (self.width * self.height + self.length * self.height)
    }

    /// Reference length ℓ = (L + W)/2, m.
    pub fn reference_length(&self) -> f64 {
        0.5 * (self.length + self.width)
    }
}
