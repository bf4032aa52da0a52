//! `friction_transition`: seal friction whose reversal takes a finite speed range,
//! F = f0·tanh(ẋ/v_tr), the width v_tr fitted (eq. 8 regularised). Replaces `coulomb`, which is
//! the same law with v_tr fixed at the lab's 0.1 mm/s ([`super::FRICTION_SMOOTHING_SPEED`]).
use super::{Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law, ParamSpec};

pub struct FrictionTransition;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "friction_transition";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Friction with a finite reversal width",
    params: &[
        ParamSpec { name: "f0", unit: "N", description: "friction amplitude", lower: 0.0, upper: 1.0e5 },
        ParamSpec {
            name: "v_tr",
            unit: "m/s",
            description: "speed over which the friction reverses (tanh width)",
            lower: 2.0e-5,
            upper: 5.0e-3,
        },
    ],
    explanation: "A seal does not flip from −f0 to +f0 the instant the rod stops: the lip deforms before it slides \
        (pre-sliding) and the oil film carries part of the load, so the friction passes through zero over a range of \
        speed. The law is eq. 8 rounded as f0·tanh(ẋ/v_tr) with the width v_tr fitted; `coulomb` is the same law with \
        v_tr fixed at the lab's 0.1 mm/s. The width shows only where the piston's speed lingers near zero: while it \
        coasts across a free play, behind a compliant mount, at the turn of a slow test.",
    fingerprint: "In the force–velocity loop the friction step through the origin has a finite slope f0/v_tr \
        instead of a jump; the misfit of eq. 8 sits where the piston moves slower than a few v_tr.",
    reference: "Andersson, Söderberg, Björklund, Tribology International 40 (2007) 580 (tanh-regularised friction \
        laws); Shen et al. 2016, eq. 8.",
    replaces: Some(super::coulomb::ID),
    candidate: true,
};

impl Effect for FrictionTransition {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        // Starts as `coulomb`: the paper's f0 with the lab's smoothing width.
        vec![super::coulomb::PAPER_F0, super::FRICTION_SMOOTHING_SPEED]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn evidence(&self, p: &[f64], ev: &super::EvidenceCtx) -> Option<String> {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        let (f0, w) = (get("f0"), get("v_tr"));
        let slow = 3.0 * w.max(super::FRICTION_SMOOTHING_SPEED);
        let (near, far) = ev.split_residual(|k, i| ev.tests[k].v[i].abs() < slow);
        Some(format!(
            "Where the actuator moves slower than {:.2} mm/s the current model misses by {near:.0} N on average, against {far:.0} N elsewhere. \
             The fit finds the friction f0 = {f0:.0} N reversing over v_tr = {:.2} mm/s ({:.1}× the lab's fixed 0.1 mm/s), \
             consistent with seals that deform before they slide; where a link lets the piston coast, its own speed, not the actuator's, \
             sets where this shows.",
            1e3 * slow,
            1e3 * w,
            w / super::FRICTION_SMOOTHING_SPEED
        ))
    }
    fn car_term(&self, p: &[f64]) -> super::CarTerm {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        let f0 = get("f0");
        super::CarTerm::Friction { f0, fs: f0, vs: 0.0, exponent: 2.0, smoothing: get("v_tr") }
    }
}

impl DeviceLaw for FrictionTransition {
    fn linear(&self) -> &[bool] {
        &[true, false]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        p[0] * crate::numerics::tanh(k.v / p[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effects::{coulomb::Coulomb, Channel};

    /// At its prior the law is `coulomb` bit for bit; its slope through the origin is f0/v_tr,
    /// and it is within 1e−4·f0 of f0·sign(ẋ) beyond 5·v_tr (tanh(5) = 1 − 9.1e−5).
    #[test]
    fn at_the_lab_width_it_is_coulomb_and_its_width_is_the_tanh_width() {
        let ch = Channel::default();
        let cx = Ctx { channel: &ch, dep: &[], state: 0.0, test: 0, freq: 0.0 };
        let prior = FrictionTransition.prior(&ch);
        for i in -400..=400 {
            let v = 1e-6 * i as f64 * (1.0 + (i as f64).abs());
            let k = Kinematics { t: 0.0, x: 0.0, v, a: 0.0, f: 1.0 };
            assert_eq!(FrictionTransition.force(&prior, &k, &cx), Coulomb.force(&prior[..1], &k, &cx), "v = {v}");
        }
        let (f0, w) = (350.0, 6e-4);
        let at = |v: f64| FrictionTransition.force(&[f0, w], &Kinematics { t: 0.0, x: 0.0, v, a: 0.0, f: 1.0 }, &cx);
        let h = 1e-9;
        assert!(((at(h) - at(-h)) / (2.0 * h) / (f0 / w) - 1.0).abs() < 1e-6);
        for v in [5.0 * w, 10.0 * w, 0.1] {
            assert!((f0 - at(v)).abs() < 1e-4 * f0 && at(v) <= f0, "v = {v}");
            assert_eq!(at(-v), -at(v));
        }
    }
}
