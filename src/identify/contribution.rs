//! One effect's share of the force along a test, from a fitted model: what a person looks at
//! to see what an effect does on their own data.
//!
//! - `Device` and `Additive` effects: the effect's own force law along the test (eq. 14's
//!   terms b·ẍ, C2·ẋ, C1·ẋ², f0·sgn ẋ, …, with their internal state), passed through the force
//!   channel's lag when the model has one (a linear operation). Without a link these shares
//!   add up to the model's force exactly.
//! - `Link` and `Lag` effects have no force of their own: their share is the model's force
//!   with the effect minus the force of the same model without it (same fitted values for
//!   every other parameter). With a link, the `Device` shares are taken at the actuator's
//!   motion and no longer add up to the force (the link changes what reaches the load cell).
use super::fit::{model_force, Prepared};
use super::FitReport;
use crate::effects::{Kinematics, Law, LawKind, Model};
use serde::{Deserialize, Serialize};

/// How a share was computed (said on the page's cards).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Share {
    /// The effect's own force law along the test.
    Alone,
    /// The model's force with the effect minus without it.
    WithMinusWithout,
}

/// One effect's share along a test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contribution {
    pub effect: String,
    pub share: Share,
    /// N, on the test's interior samples (the grid of [`Contributions::t`]).
    pub force: Vec<f64>,
}

/// Every effect's share of the model's force on one test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contributions {
    pub file: String,
    /// Time of the test's interior samples, s (as recorded).
    pub t: Vec<f64>,
    pub measured: Vec<f64>,
    /// The model's force, N.
    pub model: Vec<f64>,
    /// Whether the `Alone` shares add up to `model` (true unless the model has a link).
    pub shares_add_up: bool,
    pub effects: Vec<Contribution>,
}

impl Contributions {
    pub fn of(&self, effect: &str) -> Option<&Contribution> {
        self.effects.iter().find(|c| c.effect == effect)
    }
}

/// The model's parameter values in its flat order, taken by name from a fit report of it;
/// `None` if the report lacks one (a report of another model).
pub fn params_from(model: &Model, report: &FitReport) -> Option<Vec<f64>> {
    model.param_names().iter().map(|n| report.param(n)).collect()
}

/// Each effect's share of the force of `model` (seeing the geometry it was fitted with) at the
/// fitted `params` along `test` (see the module doc for the definitions).
pub fn contributions(model: &Model, params: &[f64], test: &Prepared) -> Contributions {
    let total = model_force(model, params, std::slice::from_ref(test), true).swap_remove(0);
    let g = &test.whole;
    let (lo, n) = (test.lo, test.full.len());
    let interior = |f: Vec<f64>| f[lo..lo + n].to_vec();
    let states = model.states(params, &test.info(), &g.t, &g.v);
    let linked = model.connection().is_some();
    let t0 = g.t.first().copied().unwrap_or(0.0);
    let mut effects = Vec::new();
    for (j, e) in model.effects().iter().enumerate() {
        let id = e.info().id;
        let share = match e.law() {
            Law::Device(_) | Law::Additive(_) => {
                let mut f: Vec<f64> = (0..g.len())
                    .map(|i| {
                        let k = Kinematics { t: g.t[i] - t0, x: g.x[i], v: g.v[i], a: g.a[i], f: test.freq };
                        model.effect_force(j, params, &k, &states, i, test.index)
                    })
                    .collect();
                if e.law().kind() == LawKind::Device && !linked {
                    // Through the lag as force_series does: resolved where ẋ reverses.
                    model.apply_lag_resolved(params, &g.t, &g.v, &mut f, &mut |i, s| {
                        let k = crate::effects::kinematics_between(&g.t, &g.x, &g.v, &g.a, i, s, t0, test.freq);
                        model.effect_force(j, params, &k, &states, i, test.index)
                    });
                    let gain = model.gain(params, test.index);
                    f.iter_mut().for_each(|v| *v *= gain);
                }
                Contribution { effect: id.to_string(), share: Share::Alone, force: interior(f) }
            }
            Law::Link(_) | Law::Lag(_) => {
                let without = model.without(id);
                let names = model.param_names();
                let p: Vec<f64> =
                    without.param_names().iter().map(|w| names.iter().position(|n| n == w).map(|i| params[i]).unwrap_or(0.0)).collect();
                let other = model_force(&without, &p, std::slice::from_ref(test), true).swap_remove(0);
                let force = total.iter().zip(&other).map(|(a, b)| a - b).collect();
                Contribution { effect: id.to_string(), share: Share::WithMinusWithout, force }
            }
        };
        effects.push(share);
    }
    Contributions {
        file: test.file.clone(),
        t: test.full.t.clone(),
        measured: test.full.f.clone(),
        model: total,
        shares_add_up: !linked,
        effects,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::{fit, samples};

    fn test_of(hidden: Option<&str>, set: &[(&str, f64)]) -> Prepared {
        let c = samples::custom(hidden, set, 1000.0, 0.3, (1.0, 1e-6), 5);
        fit::prepare_one(&c.tests[2])
    }

    #[test]
    fn device_shares_add_up_to_the_models_force() {
        let s = test_of(None, &[]);
        for list in ["paper", "paper,thermal", "paper,delay", "paper,turbulent"] {
            let model = Model::parse(list).unwrap();
            let mut p = model.prior(&model.channel().derived);
            // A load-cell offset, so the Additive share is not zero.
            model.set_param(&mut p, "f_off", 12.5).unwrap();
            let c = contributions(&model, &p, &s);
            assert!(c.shares_add_up);
            assert_eq!(c.effects.len(), model.effects().len());
            let scale = c.model.iter().fold(0.0f64, |m, f| m.max(f.abs()));
            assert!(scale > 100.0, "{list}: force {scale} N");
            for i in 0..c.t.len() {
                let sum: f64 = c.effects.iter().filter(|e| e.share == Share::Alone).map(|e| e.force[i]).sum();
                assert!((sum - c.model[i]).abs() <= 1e-9 * scale, "{list} at {i}: {sum} vs {}", c.model[i]);
            }
            // The inertance's share is b·ẍ (before the lag: compare where there is none).
            if list != "paper,delay" {
                let b = p[model.param_names().iter().position(|n| *n == "b").unwrap()];
                let inert = &c.of("inertance").unwrap().force;
                let k = c.t.len() / 2;
                assert!((inert[k] - b * s.full.a[k]).abs() <= 1e-9 * scale, "{list}: b·ẍ");
            }
        }
    }

    #[test]
    fn a_link_share_is_with_minus_without() {
        let s = test_of(Some("series_stiffness"), &[]);
        let model = Model::parse("paper,series_stiffness").unwrap();
        let mut p = model.prior(&model.channel().derived);
        model.set_param(&mut p, "ks", 2.0e6).unwrap();
        let c = contributions(&model, &p, &s);
        assert!(!c.shares_add_up);
        let link = c.of("series_stiffness").unwrap();
        assert_eq!(link.share, Share::WithMinusWithout);
        let without = model.without("series_stiffness");
        let names = model.param_names();
        let pw: Vec<f64> = without.param_names().iter().map(|w| p[names.iter().position(|n| n == w).unwrap()]).collect();
        let f_without = &fit::model_force(&without, &pw, std::slice::from_ref(&s), true)[0];
        for i in (0..c.t.len()).step_by(97) {
            assert!((c.model[i] - f_without[i] - link.force[i]).abs() < 1e-9 * (1.0 + c.model[i].abs()));
        }
        // The link changes the force (a compliant mount lowers the peak), so its share is not nil.
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        assert!(rms(&link.force) > 1e-3 * rms(&c.model), "link share {} vs force {}", rms(&link.force), rms(&c.model));
    }

    #[test]
    fn params_are_taken_by_name_from_a_report() {
        let c = samples::custom(None, &[], 1000.0, 0.2, (1.0, 1e-6), 3);
        let model = Model::parse("paper").unwrap();
        let rep = crate::identify::fit(&c, &model, None);
        let p = params_from(&model, &rep).unwrap();
        assert_eq!(p, rep.values());
        assert!(params_from(&model.with("thermal"), &rep).is_none(), "a report of another model");
    }
}
