//! `viscous`: laminar Hagen–Poiseuille loss in the channel, F = C2·ẋ (eqs. 9–13).
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, InlineLaw, Kinematics, Law, ParamSpec};

pub struct Viscous;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "viscous";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Viscous (laminar channel loss)",
    params: &[ParamSpec { name: "c2", unit: "N·s/m", description: "viscous damping coefficient C2", lower: 0.0, upper: 1.0e6 }],
    explanation: "In laminar flow the pressure drop along the channel is proportional to the flow (Hagen–Poiseuille, eq. 9). \
        Acting on the piston area S1 it gives a force proportional to piston speed: C2 = 8μlS1²/(r3²S2) (eq. 13).",
    fingerprint: "An ellipse in the force–displacement loop whose height grows with ω·X; a straight line through \
        the origin in the force–velocity loop.",
    reference: "Shen et al. 2016, eqs. 9–10, 13.",
    replaces: None,
    candidate: true,
};

impl Effect for Viscous {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, ch: &Channel) -> Vec<f64> {
        vec![ch.derived.c2]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn car_term(&self, p: &[f64]) -> CarTerm {
        CarTerm::Viscous(p[0])
    }
}

impl DeviceLaw for Viscous {
    fn linear(&self) -> &[bool] {
        &[true]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        InlineLaw::Velocity.force(p[0], k)
    }
    fn inline_law(&self) -> Option<InlineLaw> {
        Some(InlineLaw::Velocity)
    }
}
