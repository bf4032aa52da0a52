//! The inerter law in the car (eq. 20's right-hand side) and how its friction is integrated.
//!
//! F = b·(Z̈_bi − Z̈_i0) + C2·ẏ + C1·ẏ·|ẏ| + friction(ẏ), ẏ = Ż_bi − Ż_i0.
//! Eq. 20 prints C1·ẏ² (as eq. 14); the lab uses C1·ẏ·|ẏ| so the loss opposes the motion
//! (see `effects::quadratic`). Each bench effect says itself how it enters this law
//! ([`Effect::car_term`](crate::effects::Effect::car_term)); [`InerterLaw::from_model`] folds them.
use crate::effects::{coulomb::PAPER_F0, CarTerm, Channel, Model, REGISTRY};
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
    /// Stribeck velocity v_s, m/s: sliding friction f0 + (f_static − f0)·exp(−|ẏ/v_s|^δ).
    /// 0 = plain Coulomb.
    pub v_stribeck: f64,
    /// Stribeck shape exponent δ (2 Gaussian, 1 Tustin's exponential; `effects::stribeck`).
    pub stribeck_exponent: f64,
}

impl Default for InerterLaw {
    fn default() -> Self {
        Self::paper()
    }
}

impl InerterLaw {
    /// Ideal inerter F = b·(Z̈_bi − Z̈_i0) (the `linear` car).
    pub fn ideal(b: f64) -> Self {
        Self { b, c1: 0.0, c2: 0.0, f0: 0.0, f_static: 0.0, v_stribeck: 0.0, stribeck_exponent: 2.0 }
    }

    /// The paper's nonlinear fluid inerter (eq. 14 with Section 2.3's values).
    pub fn paper() -> Self {
        Self { b: PAPER_B, c1: PAPER_C1, c2: PAPER_C2, f0: PAPER_F0, f_static: PAPER_F0, v_stribeck: 0.0, stribeck_exponent: 2.0 }
    }

    /// Sliding friction at stroke speed ẏ, N: f0 + (f_static − f0)·exp(−|ẏ/v_s|^δ) (eq. 8 when
    /// f_static = f0); at ẏ = 0 the breakaway level f_static.
    pub fn sliding_friction(&self, u: f64) -> f64 {
        if self.f_static == self.f0 || self.v_stribeck <= 0.0 {
            return self.f0;
        }
        self.f0 + (self.f_static - self.f0) * (-(u / self.v_stribeck).abs().powf(self.stribeck_exponent)).exp()
    }

    /// Force of the slipping inerter at relative acceleration ÿ and stroke speed ẏ ≠ 0:
    /// b·ÿ + C2·ẏ + C1·ẏ·|ẏ| + sign(ẏ)·friction(ẏ) (eq. 20's right-hand side). At ẏ = 0 the
    /// inerter is stuck: its friction carries whatever force up to f_static the rest of the car
    /// puts on it, which this law alone cannot tell; it returns b·ÿ there.
    pub fn force(&self, acc: f64, u: f64) -> f64 {
        let friction = if u == 0.0 { 0.0 } else { u.signum() * self.sliding_friction(u) };
        self.b * acc + self.c2 * u + self.c1 * u * u.abs() + friction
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
        chk("stribeck_exponent", self.stribeck_exponent, 0.1, 10.0)?;
        // f_static below f0 is allowed: a friction that rises from the breakaway level with
        // speed (the `stribeck` effect's bounds allow it); the stuck inerter holds f_static.
        if self.f_static != self.f0 && self.v_stribeck <= 0.0 {
            return Err(InputError::new("inerter.v_stribeck", "static friction other than f0 needs a Stribeck velocity > 0"));
        }
        Ok(())
    }

    /// The car's inerter from a device model and its flat parameter vector (e.g. a fit to bench
    /// measurements): each effect's [`Effect::car_term`](crate::effects::Effect::car_term) summed. Measurement effects (`offset`,
    /// `delay`) are left out; an effect the car's law has no term for is refused with its reason.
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
        let mut friction: Option<&str> = None;
        for (e, &o) in model.effects().iter().zip(model.offsets()) {
            let info = e.info();
            match e.car_term(&params[o..o + info.params.len()]) {
                CarTerm::Inertance(b) => {
                    law.b += b;
                    has_b = true;
                }
                CarTerm::Viscous(c2) => law.c2 += c2,
                CarTerm::Quadratic(c1) => law.c1 += c1,
                CarTerm::Friction { f0, fs, vs, exponent, smoothing: _ } => {
                    if let Some(other) = friction {
                        return Err(CarError::BadInerter(format!(
                            "effects '{other}' and '{}' are both friction laws; the car takes one",
                            info.id
                        )));
                    }
                    friction = Some(info.id);
                    (law.f0, law.f_static, law.v_stribeck, law.stribeck_exponent) = (f0.abs(), fs.abs(), vs, exponent);
                    if law.f_static == law.f0 {
                        law.v_stribeck = 0.0;
                    }
                }
                CarTerm::MeasurementOnly => {}
                CarTerm::Unsupported(why) => {
                    let (supported, ignored) = car_effects();
                    return Err(CarError::BadInerter(format!(
                        "effect '{}' is not supported in the full-car model: {why} (supported: {}; {} are ignored as measurement effects)",
                        info.id,
                        supported.join(", "),
                        ignored.join(" and ")
                    )));
                }
            }
        }
        if !has_b {
            return Err(CarError::BadInerter(
                "the model has no inertance b: the inerter node Z_bi has nothing to accelerate (eq. 20)".into(),
            ));
        }
        law.validate()?;
        Ok(law)
    }
}

/// Library effects the car takes (at their priors), and those it ignores as measurement effects.
fn car_effects() -> (Vec<&'static str>, Vec<&'static str>) {
    let ch = Channel::default();
    let (mut supported, mut ignored) = (Vec::new(), Vec::new());
    for e in REGISTRY {
        match e.car_term(&e.prior(&ch)) {
            CarTerm::Unsupported(_) => {}
            CarTerm::MeasurementOnly => ignored.push(e.info().id),
            _ => supported.push(e.info().id),
        }
    }
    (supported, ignored)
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

    /// The integrator's node equation (dynamics.rs) solves F_s = law.force(ÿ, ẏ) for ÿ: what
    /// the car integrates is [`InerterLaw::force`], which tests/effect_laws.rs holds against the
    /// bench model.
    #[test]
    fn the_integrated_node_equation_is_the_law_s_force() {
        use super::super::dynamics::{Coef, Friction, StickSlip};
        use super::super::{CarScenario, SuspensionDesign};
        let laws = [
            InerterLaw::paper(),
            InerterLaw { f_static: 650.0, v_stribeck: 4e-3, ..InerterLaw::paper() },
            InerterLaw { f_static: 650.0, v_stribeck: 4e-3, stribeck_exponent: 1.0, ..InerterLaw::paper() },
            InerterLaw { f_static: 250.0, v_stribeck: 2e-2, stribeck_exponent: 0.7, ..InerterLaw::paper() },
        ];
        for law in laws {
            let sc = CarScenario { inerter: law, ..CarScenario::default() };
            let p = Coef::new(&sc, &SuspensionDesign::INITIAL);
            for fs in [-900.0, -120.0, 0.0, 35.0, 1400.0] {
                for u in [-1.3, -0.02, -3e-3, -1e-4, 1e-5, 2e-3, 0.05, 0.9] {
                    let slot = f64::signum(u);
                    let acc = if law.f_static != law.f0 {
                        StickSlip::<true>.stroke_acc(&p, fs, u, slot)
                    } else {
                        StickSlip::<false>.stroke_acc(&p, fs, u, slot)
                    };
                    let back = law.force(acc, u);
                    assert!((back - fs).abs() < 1e-9 * (1.0 + fs.abs() + law.f_static), "{law:?} F_s={fs} u={u}: {back}");
                }
                // Stuck (slot 0): no relative acceleration.
                assert_eq!(StickSlip::<true>.stroke_acc(&p, fs, 0.0, 0.0), 0.0);
            }
        }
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
