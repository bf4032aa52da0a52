//! The inerter law in the car (eq. 20's right-hand side) and how its friction is integrated.
//!
//! F = b·(Z̈_bi − Z̈_i0) + C2·ẏ + C1·ẏ·|ẏ| + friction(ẏ), ẏ = Ż_bi − Ż_i0.
//! Eq. 20 prints C1·ẏ² (as eq. 14); the lab uses C1·ẏ·|ẏ| so the loss opposes the motion
//! (see `effects::quadratic`).
use crate::effects::{coulomb::PAPER_F0, Model};
use crate::InputError;
use serde::{Deserialize, Serialize};

use super::CarError;

/// Bench inerter of Section 2.3 (Table 1): b = 370 kg, C1 = 790 N·s²/m², C2 = 4001 N·s/m; its
/// friction f0 = 400 N is the Coulomb effect's [`PAPER_F0`] (Fig. 4).
pub const PAPER_B: f64 = 370.0;
pub const PAPER_C1: f64 = 790.0;
pub const PAPER_C2: f64 = 4001.0;

/// The inerter's force law as the car sees it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct InerterLaw {
    /// Inertance b, kg (eq. 1).
    pub b: f64,
    /// Quadratic damping C1, N·s²/m², force C1·ẏ·|ẏ| (eq. 13).
    pub c1: f64,
    /// Viscous damping C2, N·s/m (eq. 13).
    pub c2: f64,
    /// Sliding (Coulomb) friction f0, N (eq. 8).
    pub f0: f64,
    /// Static friction, N: the force the stuck inerter holds before it slips. Equals f0 for
    /// Coulomb friction; larger with Stribeck friction.
    pub f_static: f64,
    /// Stribeck velocity v_s, m/s: sliding friction f0 + (f_static − f0)·exp(−(ẏ/v_s)²).
    /// 0 = plain Coulomb.
    pub v_stribeck: f64,
}

impl Default for InerterLaw {
    fn default() -> Self {
        Self::paper()
    }
}

impl InerterLaw {
    /// Ideal inerter F = b·(Z̈_bi − Z̈_i0) (the `linear` car).
    pub fn ideal(b: f64) -> Self {
        Self { b, c1: 0.0, c2: 0.0, f0: 0.0, f_static: 0.0, v_stribeck: 0.0 }
    }

    /// The paper's nonlinear fluid inerter (eq. 14 with Section 2.3's values).
    pub fn paper() -> Self {
        Self { b: PAPER_B, c1: PAPER_C1, c2: PAPER_C2, f0: PAPER_F0, f_static: PAPER_F0, v_stribeck: 0.0 }
    }

    /// No friction and no quadratic loss: the car is a linear system.
    pub fn is_linear(&self) -> bool {
        self.c1 == 0.0 && self.f0 == 0.0 && self.f_static == 0.0
    }

    pub fn has_friction(&self) -> bool {
        self.f0 > 0.0 || self.f_static > 0.0
    }

    pub fn validate(&self) -> Result<(), InputError> {
        let chk = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(InputError::new(format!("inerter.{name}"), format!("{v} is not in [{lo}, {hi}]")))
            }
        };
        // The node Z_bi has no mass but b: without inertance eq. 20 has no Z̈_bi to solve for.
        chk("b", self.b, 1.0, 1e6)?;
        chk("c1", self.c1, 0.0, 1e7)?;
        chk("c2", self.c2, 0.0, 1e7)?;
        chk("f0", self.f0, 0.0, 1e6)?;
        chk("f_static", self.f_static, 0.0, 1e6)?;
        chk("v_stribeck", self.v_stribeck, 0.0, 10.0)?;
        if self.f_static < self.f0 {
            return Err(InputError::new(
                "inerter.f_static",
                format!("static friction {} is below the sliding friction f0 = {}", self.f_static, self.f0),
            ));
        }
        if self.f_static > self.f0 && self.v_stribeck <= 0.0 {
            return Err(InputError::new("inerter.v_stribeck", "static friction above f0 needs a Stribeck velocity > 0"));
        }
        Ok(())
    }

    /// The car's inerter from a device model and its flat parameter vector (e.g. a fit to bench
    /// measurements). Supported effects: `inertance` (b), `viscous` (c2), `quadratic` (c1),
    /// `coulomb` (f0), `stribeck` (fc, fs, vs). `offset` (load-cell zero) and `delay` are
    /// properties of the measurement, not of the device, and are left out. Anything else is
    /// refused with the reason.
    pub fn from_model(model: &Model, params: &[f64]) -> Result<InerterLaw, CarError> {
        let names = model.param_names();
        if params.len() != names.len() {
            return Err(CarError::BadInerter(format!(
                "{} parameters given, the model [{}] has {}",
                params.len(),
                model.ids().join(", "),
                names.len()
            )));
        }
        let mut law = InerterLaw::ideal(0.0);
        let mut has_b = false;
        let mut at = 0;
        for e in model.effects() {
            let info = e.info();
            let p = &params[at..at + info.params.len()];
            at += info.params.len();
            let by = |cands: &[&str]| -> Option<f64> {
                info.params.iter().position(|s| cands.iter().any(|c| c.eq_ignore_ascii_case(s.name))).map(|i| p[i])
            };
            match info.id {
                "inertance" => {
                    law.b = by(&["b"]).unwrap_or(p[0]);
                    has_b = true;
                }
                "viscous" => law.c2 = by(&["c2"]).unwrap_or(p[0]),
                "quadratic" => law.c1 = by(&["c1"]).unwrap_or(p[0]),
                "coulomb" => {
                    law.f0 = by(&["f0"]).unwrap_or(p[0]);
                    law.f_static = law.f0;
                }
                "stribeck" => {
                    let (fc, fs, vs) = (by(&["fc", "f_c", "f0"]), by(&["fs", "f_s"]), by(&["vs", "v_s", "v_stribeck"]));
                    match (fc, fs, vs) {
                        (Some(fc), Some(fs), Some(vs)) => {
                            law.f0 = fc;
                            law.f_static = fs.max(fc);
                            law.v_stribeck = vs;
                        }
                        _ => {
                            let got: Vec<&str> = info.params.iter().map(|s| s.name).collect();
                            return Err(CarError::BadInerter(format!("stribeck parameters not recognised (expected fc, fs, vs; got {})", got.join(", "))));
                        }
                    }
                }
                "offset" | "delay" => {} // measurement effects
                other => {
                    return Err(CarError::BadInerter(format!(
                        "effect '{other}' is not supported in the full-car model (supported: inertance, viscous, quadratic, coulomb, stribeck; offset and delay are ignored as measurement effects)"
                    )))
                }
            }
        }
        if !has_b {
            return Err(CarError::BadInerter(
                "the model has no inertance b: the inerter node Z_bi has nothing to accelerate (eq. 20)".into(),
            ));
        }
        law.f0 = law.f0.abs();
        law.f_static = law.f_static.abs().max(law.f0);
        law.validate()?;
        Ok(law)
    }
}

/// How the friction's sign(ẏ) is integrated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum FrictionLaw {
    /// Stick–slip (default). Each corner is stuck (ẏ = 0, the inerter a rigid link; it holds
    /// up to f_static) or slipping with friction of a fixed sign. The mode is frozen within an
    /// RK4 step, so every step integrates a smooth system; after the step a stroke velocity
    /// that reached zero sticks if |k2(Z_i−Z_bi) + c(Ż_i−Ż_bi)| ≤ f_static, else slips the other
    /// way; a stuck corner breaks free once that force exceeds f_static. No smoothing parameter.
    #[default]
    StickSlip,
    /// Regularised: sign(ẏ) replaced by clamp(ẏ/v_s, −1, 1). Stiff for small v_s
    /// (rate ≈ f0/(b·v_s)); needs dt ≲ 2.5·b·v_s/f0. For checking the stick–slip law.
    Smooth { v_s: f64 },
}

impl FrictionLaw {
    pub fn validate(&self) -> Result<(), InputError> {
        if let FrictionLaw::Smooth { v_s } = self {
            if !v_s.is_finite() || *v_s <= 0.0 || *v_s > 10.0 {
                return Err(InputError::new("friction.v_s", format!("{v_s} is not in (0, 10] m/s")));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_model_maps_by_parameter_name() {
        let m = Model::parse("paper").unwrap();
        let law = InerterLaw::from_model(&m, &[370.0, 4001.0, 790.0, 400.0, 12.0]).unwrap();
        assert_eq!(law, InerterLaw::paper());
        let ideal = InerterLaw::from_model(&Model::parse("inertance").unwrap(), &[300.0, 5.0]).unwrap();
        assert!(ideal.is_linear() && ideal.b == 300.0);
    }

    #[test]
    fn unsupported_or_massless_inerters_are_refused() {
        let m = Model::parse("inertance,quadratic_as_printed").unwrap();
        let e = InerterLaw::from_model(&m, &vec![1.0; m.param_names().len()]).unwrap_err();
        assert!(e.to_string().contains("quadratic_as_printed"), "{e}");
        let m = Model::parse("viscous,coulomb").unwrap();
        let e = InerterLaw::from_model(&m, &[4000.0, 400.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("no inertance"), "{e}");
    }
}
