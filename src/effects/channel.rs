//! The channel constants some force laws need (from the geometry, eqs. 2–6, 12–13).
use crate::inerter::{Derived, Geometry};
use serde::{Deserialize, Serialize};

/// Channel constants some force laws need (from the geometry, eqs. 2–6, 12–13).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    pub geometry: Geometry,
    pub derived: Derived,
    /// Heat capacity of the oil in the channel, J/K: fluid mass × c_p (c_p = [`OIL_SPECIFIC_HEAT`]).
    pub heat_capacity: f64,
}

/// Specific heat of mineral oil, J/(kg·K).
pub const OIL_SPECIFIC_HEAT: f64 = 1900.0;
/// Bulk modulus of mineral oil, Pa (used for the `series_stiffness` prior).
pub const OIL_BULK_MODULUS: f64 = 1.5e9;

impl Channel {
    /// Channel of `g`; Table 1 if `g` cannot be built.
    pub fn new(g: &Geometry) -> Channel {
        let (geometry, derived) = match g.derive() {
            Ok(d) => (*g, d),
            Err(_) => (Geometry::default(), Geometry::default().derive().expect("Table 1 geometry is valid")),
        };
        Channel { geometry, derived, heat_capacity: derived.fluid_mass * OIL_SPECIFIC_HEAT }
    }

    /// Reynolds number of the channel flow at piston speed `v`: Re = ρ·(S1/S2)·|ẋ|·2r3/μ (eq. 12).
    pub fn reynolds(&self, v: f64) -> f64 {
        let g = &self.geometry;
        g.rho * self.derived.velocity_ratio * v.abs() * 2.0 * g.r3 / g.mu
    }

    /// Piston speed at which the channel flow reaches Reynolds number `re`.
    pub fn speed_at_reynolds(&self, re: f64) -> f64 {
        re / self.reynolds(1.0)
    }

    /// Force on the piston of a channel pressure drop with Darcy friction factor `f` at piston
    /// speed `v` (sign of v): S1·f·(l/2r3)·ρu²/2, u = (S1/S2)·ẋ.
    pub fn darcy_force(&self, f: f64, v: f64) -> f64 {
        let g = &self.geometry;
        let u = self.derived.velocity_ratio * v;
        self.derived.s1 * f * self.derived.channel_length / (2.0 * g.r3) * 0.5 * g.rho * u * u.abs()
    }
}

impl Default for Channel {
    fn default() -> Self {
        Channel::new(&Geometry::default())
    }
}
