//! The inerter's force model as a sum of named physical effects (eq. 14 and beyond).
//!
//! Each effect is one file: its parameters (units, bounds), a prior from the channel geometry,
//! its force law, its fingerprint in the force–displacement / force–velocity loops, a short
//! physical explanation and a reference. Adding an effect = adding a file and one line in
//! [`REGISTRY`].
//!
//! A [`Model`] is a list of effects; its parameters are laid out flat, effect by effect, in
//! the order of the list. [`Model::force_series`] gives the device force along a prescribed
//! (measured or simulated) displacement history.
use crate::inerter::Derived;
use crate::InputError;
use serde::Serialize;

pub mod coulomb;
pub mod inertance;
pub mod offset;
pub mod quadratic;
pub mod quadratic_as_printed;
pub mod viscous;

/// One parameter of an effect.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ParamSpec {
    /// Unique across all effects; used by `--set NAME=VALUE` and in fit results.
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    /// Bounds the fitter respects.
    pub lower: f64,
    pub upper: f64,
}

/// What an effect is, for people: shown in the page and the CLI.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct EffectInfo {
    /// Stable id (SPEC's effect table).
    pub id: &'static str,
    pub title: &'static str,
    pub params: &'static [ParamSpec],
    /// One paragraph of physics.
    pub explanation: &'static str,
    /// How it shows in the force–displacement and force–velocity loops.
    pub fingerprint: &'static str,
    pub reference: &'static str,
    /// Id of the effect this one replaces when added (e.g. `stribeck` replaces `coulomb`).
    pub replaces: Option<&'static str>,
}

/// Kinematics of the device's moving terminal at one sample (SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    pub t: f64,
    /// Displacement x, m.
    pub x: f64,
    /// Velocity ẋ, m/s.
    pub v: f64,
    /// Acceleration ẍ, m/s².
    pub a: f64,
}

/// One named physical effect.
pub trait Effect: Sync + Send {
    fn info(&self) -> &'static EffectInfo;
    /// Parameter values the channel geometry predicts (same order as `info().params`).
    fn prior(&self, derived: &Derived) -> Vec<f64>;
    /// Force contribution at one sample, N, for a memoryless effect; `p` are this effect's params.
    fn force(&self, p: &[f64], k: &Kinematics) -> f64;
}

/// Every effect the lab knows, by id.
pub static REGISTRY: &[&dyn Effect] = &[
    &inertance::Inertance,
    &viscous::Viscous,
    &quadratic::Quadratic,
    &coulomb::Coulomb,
    &offset::Offset,
    &quadratic_as_printed::QuadraticAsPrinted,
];

/// The paper's model, eq. 14, with the load-cell offset.
pub const PAPER: [&str; 5] = ["inertance", "viscous", "quadratic", "coulomb", "offset"];

pub fn lookup(id: &str) -> Option<&'static dyn Effect> {
    REGISTRY.iter().copied().find(|e| e.info().id == id)
}

/// A device model: an ordered list of effects and the flat layout of their parameters.
#[derive(Clone)]
pub struct Model {
    effects: Vec<&'static dyn Effect>,
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.ids()).finish()
    }
}

impl Model {
    /// Parses `paper,turbulent`-style lists. `offset` is always included (SPEC). An effect
    /// that replaces another removes it. Duplicates are ignored.
    pub fn parse(list: &str) -> Result<Model, InputError> {
        let mut ids: Vec<&str> = Vec::new();
        for raw in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            if raw == "paper" {
                ids.extend(PAPER);
            } else if lookup(raw).is_some() {
                ids.push(lookup(raw).unwrap().info().id);
            } else {
                let known: Vec<&str> = REGISTRY.iter().map(|e| e.info().id).collect();
                return Err(InputError::new("effects", format!("unknown effect '{raw}' (known: paper, {})", known.join(", "))));
            }
        }
        if !ids.contains(&"offset") {
            ids.push("offset");
        }
        Ok(Model::from_ids(&ids))
    }

    /// Builds a model from known ids (unknown ids are skipped), applying `replaces`.
    pub fn from_ids(ids: &[&str]) -> Model {
        let mut effects: Vec<&'static dyn Effect> = Vec::new();
        for id in ids {
            let Some(e) = lookup(id) else { continue };
            if effects.iter().any(|f| f.info().id == e.info().id) {
                continue;
            }
            if let Some(old) = e.info().replaces {
                effects.retain(|f| f.info().id != old);
            }
            if effects.iter().any(|f| f.info().replaces == Some(e.info().id)) {
                continue; // already replaced by a later refinement
            }
            effects.push(e);
        }
        Model { effects }
    }

    /// The model with one more effect.
    pub fn with(&self, id: &str) -> Model {
        let mut ids = self.ids();
        ids.push(id);
        Model::from_ids(&ids)
    }

    pub fn ids(&self) -> Vec<&'static str> {
        self.effects.iter().map(|e| e.info().id).collect()
    }

    pub fn effects(&self) -> &[&'static dyn Effect] {
        &self.effects
    }

    pub fn contains(&self, id: &str) -> bool {
        self.effects.iter().any(|e| e.info().id == id)
    }

    /// Flat parameter layout: (effect id, spec) in order.
    pub fn param_specs(&self) -> Vec<(&'static str, ParamSpec)> {
        self.effects.iter().flat_map(|e| e.info().params.iter().map(move |p| (e.info().id, *p))).collect()
    }

    pub fn param_names(&self) -> Vec<&'static str> {
        self.param_specs().into_iter().map(|(_, p)| p.name).collect()
    }

    /// Parameters predicted by the geometry.
    pub fn prior(&self, derived: &Derived) -> Vec<f64> {
        self.effects.iter().flat_map(|e| e.prior(derived)).collect()
    }

    /// Sets `name` in a flat parameter vector.
    pub fn set_param(&self, params: &mut [f64], name: &str, value: f64) -> Result<(), InputError> {
        let i = self
            .param_names()
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| InputError::new(name, format!("not a parameter of this model (has: {})", self.param_names().join(", "))))?;
        if !value.is_finite() {
            return Err(InputError::new(name, "must be a finite number"));
        }
        params[i] = value;
        Ok(())
    }

    /// Device force at one sample: the sum of the effects (eq. 14).
    pub fn force(&self, params: &[f64], k: &Kinematics) -> f64 {
        let mut at = 0;
        let mut f = 0.0;
        for e in &self.effects {
            let n = e.info().params.len();
            f += e.force(&params[at..at + n], k);
            at += n;
        }
        f
    }

    /// Device force along a displacement history (x, ẋ, ẍ given), written to `out`.
    pub fn force_series(&self, params: &[f64], t: &[f64], x: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        for i in 0..t.len() {
            out[i] = self.force(params, &Kinematics { t: t[i], x: x[i], v: v[i], a: a[i] });
        }
    }
}

/// sign(v) regularised as tanh(v/v_s): smooth, odd, |error| < 1e-4·f0 beyond 5·v_s.
/// v_s = 1e-4 m/s is 0.25 % of the slowest bench speed in the paper (4 mm/s, Fig. 4).
pub const FRICTION_SMOOTHING_SPEED: f64 = 1e-4;

pub fn smooth_sign(v: f64) -> f64 {
    (v / FRICTION_SMOOTHING_SPEED).tanh()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inerter::Geometry;

    #[test]
    fn paper_model_has_eq14_parameters_with_geometry_prior() {
        let m = Model::parse("paper").unwrap();
        assert_eq!(m.param_names(), vec!["b", "c2", "c1", "f0", "f_off"]);
        let d = Geometry::default().derive().unwrap();
        let p = m.prior(&d);
        assert!((p[0] - d.b).abs() < 1e-9 && (p[1] - d.c2).abs() < 1e-9 && (p[2] - d.c1).abs() < 1e-9);
        assert_eq!(p[3], 400.0);
    }

    #[test]
    fn eq14_force_by_hand() {
        let m = Model::parse("paper").unwrap();
        let p = [370.0, 4000.0, 790.0, 400.0, 5.0];
        let k = Kinematics { t: 0.0, x: 0.0, v: -0.1, a: 2.0 };
        let expect = 370.0 * 2.0 + 4000.0 * -0.1 + 790.0 * -0.1 * 0.1 - 400.0 + 5.0;
        assert!((m.force(&p, &k) - expect).abs() < 1e-6);
    }

    #[test]
    fn unknown_effect_is_refused_and_offset_always_fitted() {
        assert!(Model::parse("paper,nonsense").unwrap_err().reason.contains("nonsense"));
        assert_eq!(Model::parse("inertance").unwrap().ids(), vec!["inertance", "offset"]);
    }

    #[test]
    fn every_effect_is_documented_with_bounded_params() {
        for e in REGISTRY {
            let i = e.info();
            assert!(!i.explanation.is_empty() && !i.fingerprint.is_empty() && !i.reference.is_empty(), "{}", i.id);
            for p in i.params {
                assert!(p.lower < p.upper, "{}.{}", i.id, p.name);
            }
        }
        // Parameter names are unique, except between an effect and the one it replaces
        // (they never sit in one model).
        for a in REGISTRY {
            for b in REGISTRY {
                let (ia, ib) = (a.info(), b.info());
                if ia.id >= ib.id || ia.replaces == Some(ib.id) || ib.replaces == Some(ia.id) {
                    continue;
                }
                for p in ia.params {
                    assert!(ib.params.iter().all(|q| q.name != p.name), "{} and {} share {}", ia.id, ib.id, p.name);
                }
            }
        }
    }
}
