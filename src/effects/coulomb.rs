//! `coulomb`: seal friction between piston rod and cylinder, F = f0·sign(ẋ) (eq. 8).
//! sign is regularised as tanh(ẋ/v_s), v_s = 1e-4 m/s ([`super::smooth_sign`]).
use super::{Channel, Ctx, DeviceLaw, Effect, EffectInfo, InlineLaw, Kinematics, Law, ParamSpec};

pub struct Coulomb;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "coulomb";

/// Friction amplitude measured in Fig. 4 (0.1 Hz triangle wave).
pub const PAPER_F0: f64 = 400.0;

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Coulomb friction (seals)",
    params: &[ParamSpec { name: "f0", unit: "N", description: "friction amplitude", lower: 0.0, upper: 1.0e5 }],
    explanation: "The piston and rod seals rub on the cylinder with a force of constant size that always opposes \
        the sliding (eq. 8). The paper reads f0 = 400 N from the square-wave force of a slow triangle test (Fig. 4). \
        The lab smooths sign(ẋ) as tanh(ẋ/0.1 mm/s).",
    fingerprint: "A jump of 2·f0 at each velocity reversal: a rectangle in the force–displacement loop, a step \
        through the origin in the force–velocity loop; dominant in the slow tests.",
    reference: "Shen et al. 2016, eq. 8 and Fig. 4.",
    replaces: None,
    candidate: true,
};

impl Effect for Coulomb {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![PAPER_F0]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn car_term(&self, p: &[f64]) -> super::CarTerm {
        let f0 = super::evidence::own(&INFO, p, "f0");
        super::CarTerm::Friction { f0, fs: f0, vs: 0.0, exponent: 2.0, smoothing: super::FRICTION_SMOOTHING_SPEED }
    }
}

impl DeviceLaw for Coulomb {
    fn linear(&self) -> &[bool] {
        &[true]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        InlineLaw::SmoothSign.force(p[0], k)
    }
    fn inline_law(&self) -> Option<InlineLaw> {
        Some(InlineLaw::SmoothSign)
    }
}
