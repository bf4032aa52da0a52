//! Inertance designer: helical-channel geometry → b, C1, C2 (eqs. 2–6, 13) and flow numbers.
use crate::InputError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Table 1 parameters of the fluid inerter. Field names are the CLI flag names.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Geometry {
    /// Radius of the piston rod r1, m.
    pub r1: f64,
    /// Inner radius of the hydraulic cylinder r2, m.
    pub r2: f64,
    /// Radius of the helical channel r3, m.
    pub r3: f64,
    /// Helix radius of the channel r4, m.
    pub r4: f64,
    /// Pitch of the helical channel h, m.
    pub pitch: f64,
    /// Circle number (turns) of the helical channel n.
    pub turns: f64,
    /// Length of each transition section l0 (inlet and outlet), m.
    pub l0: f64,
    /// Oil density ρ, kg/m³.
    pub rho: f64,
    /// Dynamic viscosity μ, Pa·s.
    pub mu: f64,
}

impl Default for Geometry {
    /// Table 1.
    fn default() -> Self {
        Self { r1: 0.012, r2: 0.028, r3: 0.005, r4: 0.1, pitch: 0.012, turns: 14.0, l0: 0.1, rho: 800.0, mu: 0.027 }
    }
}

/// Quantities derived from the geometry (all SI).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Derived {
    /// Inertance b, kg (eq. 2).
    pub b: f64,
    /// Quadratic damping coefficient C1 = 3ρS1³/(4S2²), N·s²/m² (eq. 13).
    pub c1: f64,
    /// Viscous damping coefficient C2 = 8μlS1²/(r3²S2), N·s/m (eq. 13).
    pub c2: f64,
    /// Effective piston area S1, m² (eq. 3).
    pub s1: f64,
    /// Channel cross-section S2, m² (eq. 4).
    pub s2: f64,
    /// Channel length l, m (eq. 6).
    pub channel_length: f64,
    /// Fluid mass in the channel m, kg (eq. 5).
    pub fluid_mass: f64,
    /// Channel velocity ratio u/ẋ = S1/S2 (eq. 12).
    pub velocity_ratio: f64,
}

/// Flow state in the channel at a given piston speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChannelFlow {
    /// Piston speed ẋ, m/s.
    pub piston_speed: f64,
    /// Mean channel velocity u = (S1/S2)·ẋ, m/s (eq. 12).
    pub channel_velocity: f64,
    /// Reynolds number Re = ρ·u·2r3/μ.
    pub reynolds: f64,
    /// Dean number De = Re·sqrt(r3/r4).
    pub dean: f64,
}

/// Relative change of [b, C1, C2] for one input changed down and up (see [`Geometry::sensitivity`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivity {
    pub input: &'static str,
    pub minus: Option<[f64; 3]>,
    pub plus: Option<[f64; 3]>,
}

/// Laminar–turbulent transition of pipe flow, the usual engineering value.
pub const REYNOLDS_CRITICAL: f64 = 2300.0;

impl Geometry {
    /// Names of the inputs, in the CLI's order, with units (for tables and the page).
    pub const INPUTS: [(&'static str, &'static str, &'static str); 9] = [
        ("r1", "m", "radius of piston rod"),
        ("r2", "m", "inner radius of the cylinder"),
        ("r3", "m", "radius of the helical channel"),
        ("r4", "m", "helix radius of the channel"),
        ("pitch", "m", "pitch of the helical channel h"),
        ("turns", "", "circle number of the helical channel n"),
        ("l0", "m", "length of each transition section"),
        ("rho", "kg/m³", "oil density"),
        ("mu", "Pa·s", "viscosity of the fluid"),
    ];

    pub fn get(&self, name: &str) -> Option<f64> {
        Some(match name {
            "r1" => self.r1,
            "r2" => self.r2,
            "r3" => self.r3,
            "r4" => self.r4,
            "pitch" => self.pitch,
            "turns" => self.turns,
            "l0" => self.l0,
            "rho" => self.rho,
            "mu" => self.mu,
            _ => return None,
        })
    }

    pub fn set(&mut self, name: &str, value: f64) -> Result<(), InputError> {
        let slot = match name {
            "r1" => &mut self.r1,
            "r2" => &mut self.r2,
            "r3" => &mut self.r3,
            "r4" => &mut self.r4,
            "pitch" => &mut self.pitch,
            "turns" => &mut self.turns,
            "l0" => &mut self.l0,
            "rho" => &mut self.rho,
            "mu" => &mut self.mu,
            _ => return Err(InputError::new(name, "unknown geometry parameter")),
        };
        *slot = value;
        Ok(())
    }

    /// Refuses geometry that cannot be built, naming the input and the reason.
    pub fn validate(&self) -> Result<(), InputError> {
        for (name, _, what) in Self::INPUTS {
            let v = self.get(name).unwrap();
            if !v.is_finite() {
                return Err(InputError::new(name, format!("{what} must be a finite number")));
            }
            let may_be_zero = name == "l0";
            if v < 0.0 || (v == 0.0 && !may_be_zero) {
                return Err(InputError::new(name, format!("{what} must be positive (got {v})")));
            }
        }
        if self.r1 >= self.r2 {
            return Err(InputError::new(
                "r1",
                format!("piston rod radius {} m must be smaller than the cylinder radius r2 = {} m", self.r1, self.r2),
            ));
        }
        if self.r3 >= self.r4 {
            return Err(InputError::new(
                "r3",
                format!("channel radius {} m must be smaller than the helix radius r4 = {} m", self.r3, self.r4),
            ));
        }
        // Adjacent turns of a channel of diameter 2·r3 overlap unless the pitch exceeds it.
        if 2.0 * self.r3 > self.pitch {
            return Err(InputError::new(
                "r3",
                format!(
                    "channel diameter 2·r3 = {} m is larger than the pitch h = {} m: adjacent turns would overlap",
                    2.0 * self.r3,
                    self.pitch
                ),
            ));
        }
        Ok(())
    }

    /// b, C1, C2 and the intermediate quantities (eqs. 2–6, 13). Validates first.
    pub fn derive(&self) -> Result<Derived, InputError> {
        self.validate()?;
        let s1 = PI * (self.r2 * self.r2 - self.r1 * self.r1); // eq. 3
        let s2 = PI * self.r3 * self.r3; // eq. 4
        let helix_circumference = 2.0 * PI * self.r4;
        let channel_length = self.turns * self.pitch.hypot(helix_circumference) + 2.0 * self.l0; // eq. 6
        let fluid_mass = self.rho * s2 * channel_length; // eq. 5
        let area_ratio = s1 / s2;
        let helix_slope = self.pitch / helix_circumference;
        let b = fluid_mass / (1.0 + helix_slope * helix_slope) * area_ratio * area_ratio; // eq. 2
        let c1 = 3.0 * self.rho * s1.powi(3) / (4.0 * s2 * s2); // eq. 13, ẋ² term
        let c2 = 8.0 * self.mu * channel_length * s1 * s1 / (self.r3 * self.r3 * s2); // eq. 13, ẋ term
        Ok(Derived { b, c1, c2, s1, s2, channel_length, fluid_mass, velocity_ratio: area_ratio })
    }

    /// Channel flow at piston speed `piston_speed` (m/s, sign ignored).
    pub fn flow(&self, derived: &Derived, piston_speed: f64) -> ChannelFlow {
        let channel_velocity = derived.velocity_ratio * piston_speed.abs();
        let reynolds = self.rho * channel_velocity * 2.0 * self.r3 / self.mu;
        ChannelFlow { piston_speed: piston_speed.abs(), channel_velocity, reynolds, dean: reynolds * (self.r3 / self.r4).sqrt() }
    }

    /// How b, C1 and C2 change (relative, 0.1 = +10 %) when each input alone is changed by
    /// −`fraction` and +`fraction`; `None` where the changed geometry is impossible (e.g. the
    /// channel would outgrow the pitch). The designer's sensitivity strip.
    pub fn sensitivity(&self, fraction: f64) -> Result<Vec<Sensitivity>, InputError> {
        let base = self.derive()?;
        let rel = |g: Geometry| g.derive().ok().map(|d| [d.b / base.b - 1.0, d.c1 / base.c1 - 1.0, d.c2 / base.c2 - 1.0]);
        Ok(Self::INPUTS
            .iter()
            .map(|(name, _, _)| {
                let v = self.get(name).unwrap_or(f64::NAN);
                let with = |f: f64| {
                    let mut g = *self;
                    g.set(name, v * (1.0 + f)).ok().and_then(|_| rel(g))
                };
                Sensitivity { input: name, minus: with(-fraction), plus: with(fraction) }
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        ((a - b) / b).abs() <= rel
    }

    #[test]
    fn table1_gives_the_papers_b_c1_c2() {
        let d = Geometry::default().derive().unwrap();
        assert!(close(d.b, 370.4, 1e-3), "b = {}", d.b);
        assert!(close(d.c1, 790.6, 1e-3), "C1 = {}", d.c1);
        assert!(close(d.c2, 4001.6, 1e-3), "C2 = {}", d.c2);
    }

    #[test]
    fn intermediate_quantities_by_hand() {
        let d = Geometry::default().derive().unwrap();
        // S1 = π(0.028² − 0.012²) = 6.4e-4·π; S2 = 2.5e-5·π.
        assert!(close(d.s1, 6.4e-4 * PI, 1e-12));
        assert!(close(d.s2, 2.5e-5 * PI, 1e-12));
        assert!(close(d.velocity_ratio, 25.6, 1e-12));
        // l = 14·sqrt(0.012² + (0.2π)²) + 0.2
        assert!(close(d.channel_length, 14.0 * (0.012f64.powi(2) + (0.2 * PI).powi(2)).sqrt() + 0.2, 1e-12));
    }

    #[test]
    fn reynolds_and_dean_by_hand() {
        let g = Geometry::default();
        let d = g.derive().unwrap();
        // Table 1 at a piston speed of 0.1 m/s, worked by hand:
        //   S1/S2 = (28² − 12²)/5² = 640/25 = 25.6, so u = 25.6 · 0.1 = 2.56 m/s (eq. 12);
        //   Re = ρ·u·2r3/μ = 800 · 2.56 · 0.010 / 0.027 = 20.48/0.027 = 758.518…;
        //   De = Re·sqrt(r3/r4) = 758.518 · sqrt(0.005/0.100) = 758.518 · 0.2236068 = 169.610.
        let f = g.flow(&d, -0.1); // the sign of the speed does not matter
        assert!(close(f.channel_velocity, 2.56, 1e-12), "u = {}", f.channel_velocity);
        assert!((f.reynolds - 758.518).abs() < 1e-3, "Re = {}", f.reynolds);
        assert!((f.dean - 169.610).abs() < 1e-3, "De = {}", f.dean);
        // Laminar by the usual criterion up to ẋ = 2300/758.518 · 0.1 = 0.3032 m/s.
        assert!(g.flow(&d, 0.303).reynolds < REYNOLDS_CRITICAL && g.flow(&d, 0.304).reynolds > REYNOLDS_CRITICAL);
    }

    #[test]
    fn impossible_geometry_is_refused_naming_the_input() {
        let bad = |name: &str, v: f64| {
            let mut g = Geometry::default();
            g.set(name, v).unwrap();
            g.derive().unwrap_err()
        };
        assert_eq!(bad("r1", 0.03).input, "r1");
        assert_eq!(bad("r3", -1.0).input, "r3");
        assert_eq!(bad("mu", f64::NAN).input, "mu");
        assert_eq!(bad("r3", 0.2).input, "r3");
        let e = bad("r3", 0.007); // 14 mm channel in a 12 mm pitch
        assert!(e.reason.contains("overlap"), "{e}");
        assert!(bad("turns", 0.0).reason.contains("positive"));
    }
}
