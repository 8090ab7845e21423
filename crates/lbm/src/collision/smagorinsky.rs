//! Smagorinsky eddy viscosity computed locally from the non-equilibrium stress, so the
//! LES needs no finite differences (Hou et al. 1996). With Π = Σ c c (f − f^eq) and
//! Π = −2ρc_s²τS (Chapman–Enskog), ν_t = (C_s Δ)²|S|, |S| = √(2S:S), the total
//! relaxation time solves τ² − τ₀τ − C_s²√2|Π|/(2ρc_s⁴) = 0:
//! τ = ½(τ₀ + √(τ₀² + 18√2 C_s²|Π|/ρ)), with Δ = one cell.
//! The Guo force correction of Π (O(F·u)) is neglected.

use super::{equilibrium_parts, CellState, Slots};
use crate::lattice::Lattice;
use crate::simd::Real;
use crate::unroll::for_each_dir;
use crate::LbmError;

/// Smagorinsky model with constant C_s (dimensionless; 0.1–0.17 usual for LES).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Smagorinsky {
    cs: f32,
    /// 18√2 C_s², precomputed
    k: f32,
}

impl Smagorinsky {
    /// C_s = 0: no eddy viscosity (τ = τ₀ exactly, since √(τ₀²) = τ₀ in IEEE
    /// arithmetic), for an operator's LES variant run without the model.
    pub(crate) const OFF: Smagorinsky = Smagorinsky { cs: 0.0, k: 0.0 };

    /// Model with constant `cs`; errors unless 0 < C_s ≤ 0.5.
    pub fn new(cs: f64) -> Result<Self, LbmError> {
        if !(cs.is_finite() && cs > 0.0 && cs <= 0.5) {
            return Err(LbmError::InvalidParameter {
                name: "Smagorinsky constant C_s",
                value: cs,
                fix: "use 0 < C_s ≤ 0.5 (0.1–0.17 is usual)",
            });
        }
        Ok(Smagorinsky {
            cs: cs as f32,
            k: (18.0 * std::f64::consts::SQRT_2 * cs * cs) as f32,
        })
    }

    /// The constant C_s.
    pub fn cs(&self) -> f32 {
        self.cs
    }

    /// Total relaxation time τ₀ + τ_t for molecular τ₀, from the populations `f` and
    /// their cell state `s` (ρ, u, 1/ρ). Every `get` here precedes the operator's
    /// writes, so it may run on the AA slots ([`Slots`]).
    #[inline(always)]
    pub(crate) fn tau<L: Lattice, V: Real, A: Slots<V>>(
        &self,
        tau0: f32,
        f: &A,
        s: &CellState<V>,
    ) -> V {
        // Π_ab = Σ_i c_ia c_ib (f_i − f_i^eq); a pair contributes 2 c_a c_b neq⁺, with
        // neq⁺ = ½(g_i + g_ī) − f^eq,even_i.
        let half = V::splat(0.5);
        let z = V::splat(-0.0);
        let mut p = [z; 6]; // xx yy zz xy xz yz
        for_each_dir!(L::Q, i => {
            if i % 2 == 1 {
                let c = L::C[i];
                let (e, _) = equilibrium_parts::<L, V>(i, s);
                let n = half.mul_add(f.get(i) + f.get(i + 1), -e);
                let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
                for (k, &(a, b)) in pairs.iter().enumerate() {
                    let cc = c[a] * c[b];
                    if cc == 1 {
                        p[k] = p[k] + n;
                    } else if cc == -1 {
                        p[k] = p[k] - n;
                    }
                }
            }
        });
        let two = V::splat(2.0);
        let q2 = p[0] * p[0]
            + p[1] * p[1]
            + p[2] * p[2]
            + two * (p[3] * p[3] + p[4] * p[4] + p[5] * p[5]);
        // The pair sums above count each pair once: |Π| = 2·√q2.
        let pi = two * q2.sqrt();
        let t0 = V::splat(tau0);
        V::splat(0.5) * (t0 + (t0 * t0 + V::splat(self.k) * pi * s.inv_rho).sqrt())
    }
}
