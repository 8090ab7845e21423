//! Single-relaxation-time (BGK) collision with optional Smagorinsky eddy viscosity.

use super::{cell_state, check_tau, equilibrium_parts, guo_parts, Collision, Smagorinsky};
use crate::lattice::Lattice;
use crate::simd::Real;
use crate::unroll::for_each_dir;
use crate::LbmError;

/// BGK: g_i ← g_i + ω(g_i^eq − g_i) + (1 − ω/2) S_i, ω = 1/τ, ν = (τ − ½)/3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bgk {
    tau: f32,
    omega: f32,
    smagorinsky: Option<Smagorinsky>,
}

impl Bgk {
    /// BGK with relaxation time `tau` (lattice units); errors unless τ > ½.
    pub fn new(tau: f64) -> Result<Self, LbmError> {
        check_tau(tau)?;
        Ok(Bgk {
            tau: tau as f32,
            omega: (1.0 / tau) as f32,
            smagorinsky: None,
        })
    }

    /// BGK for kinematic viscosity `nu` (lattice units, cells²/step).
    pub fn from_viscosity(nu: f64) -> Result<Self, LbmError> {
        Self::new(super::tau_from_viscosity(nu)?)
    }

    /// Adds the Smagorinsky eddy viscosity with constant `cs`.
    pub fn with_smagorinsky(mut self, cs: f64) -> Result<Self, LbmError> {
        self.smagorinsky = Some(Smagorinsky::new(cs)?);
        Ok(self)
    }

    /// Molecular relaxation time τ (lattice units).
    pub fn tau(&self) -> f32 {
        self.tau
    }
}

impl Collision for Bgk {
    fn name(&self) -> &'static str {
        if self.smagorinsky.is_some() {
            "bgk+smagorinsky"
        } else {
            "bgk"
        }
    }

    #[inline(always)]
    fn collide<L: Lattice, V: Real>(&self, f: &mut L::Pops<V>, force: Option<[f32; 3]>) {
        let s = cell_state::<L, V>(f, force);
        let omega = match &self.smagorinsky {
            None => {
                // One pass: each pair relaxes as soon as its equilibrium is known;
                // g + ω(g^eq − g) as one FMA after the (nearly exact) difference.
                let omega = V::splat(self.omega);
                for_each_dir!(L::Q, i => {
                    if i == 0 {
                        let (e0, _) = equilibrium_parts::<L, V>(0, &s);
                        f[0] = omega.mul_add(e0 - f[0], f[0]);
                    } else if i % 2 == 1 {
                        let (e, o) = equilibrium_parts::<L, V>(i, &s);
                        let (a, b) = (f[i], f[i + 1]);
                        f[i] = omega.mul_add((e + o) - a, a);
                        f[i + 1] = omega.mul_add((e - o) - b, b);
                    }
                });
                omega
            }
            Some(m) => {
                // The eddy viscosity needs the whole non-equilibrium stress first.
                let zero = V::splat(0.0);
                let mut eq_e = L::splat(zero);
                let mut eq_o = L::splat(zero);
                let mut neq = L::splat(zero);
                for_each_dir!(L::Q, i => {
                    if i % 2 == 1 {
                        let (e, o) = equilibrium_parts::<L, V>(i, &s);
                        eq_e[i] = e;
                        eq_o[i] = o;
                        neq[i] = V::splat(0.5) * (f[i] + f[i + 1]) - e;
                    }
                });
                let omega = V::splat(1.0) / m.tau::<L, V>(self.tau, &neq, s.rho);
                for_each_dir!(L::Q, i => {
                    if i % 2 == 1 {
                        let (a, b) = (f[i], f[i + 1]);
                        f[i] = a + omega * ((eq_e[i] + eq_o[i]) - a);
                        f[i + 1] = b + omega * ((eq_e[i] - eq_o[i]) - b);
                    }
                });
                let (e0, _) = equilibrium_parts::<L, V>(0, &s);
                f[0] = f[0] + omega * (e0 - f[0]);
                omega
            }
        };
        if let Some(fb) = force {
            let k = V::splat(1.0) - V::splat(0.5) * omega;
            for_each_dir!(L::Q, i => {
                if i == 0 {
                    let (se, _) = guo_parts::<L, V>(0, &s, fb);
                    f[0] = f[0] + k * se;
                } else if i % 2 == 1 {
                    let (se, so) = guo_parts::<L, V>(i, &s, fb);
                    f[i] = f[i] + k * (se + so);
                    f[i + 1] = f[i + 1] + k * (se - so);
                }
            });
        }
    }
}
