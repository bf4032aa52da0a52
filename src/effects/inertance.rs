//! `inertance`: the fluid flywheel in the helical channel, F = b·ẍ (eqs. 1–6).
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, InlineLaw, Kinematics, Law, ParamSpec};

pub struct Inertance;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "inertance";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Inertance (fluid flywheel)",
    params: &[ParamSpec { name: "b", unit: "kg", description: "inertance", lower: 0.0, upper: 1.0e5 }],
    explanation: "Oil pushed by the piston must run round the helical channel at S1/S2 times the piston \
        speed, so a small mass of fluid behaves like a large mass at the terminals: b = m/(1+(h/2πr4)²)·(S1/S2)² (eq. 2). \
        The force is proportional to the relative acceleration of the terminals (eq. 1).",
    fingerprint: "For a sine the force is in antiphase with x: a straight line of slope −b·ω² in the \
        force–displacement loop; it grows with the square of frequency and dominates the high-frequency tests.",
    reference: "Shen et al. 2016, eqs. 1–2; Swift et al., Int. J. Control 86 (2013) 2035.",
    replaces: None,
    candidate: true,
};

impl Effect for Inertance {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, ch: &Channel) -> Vec<f64> {
        vec![ch.derived.b]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn confounded_with(&self) -> Option<(&'static str, &'static str)> {
        Some(("fixture mass", "both give a force proportional to ẍ: a moving fixture mass is counted in b"))
    }
    fn car_term(&self, p: &[f64]) -> CarTerm {
        CarTerm::Inertance(p[0])
    }
}

impl DeviceLaw for Inertance {
    fn linear(&self) -> &[bool] {
        &[true]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        InlineLaw::Acceleration.force(p[0], k)
    }
    fn inline_law(&self) -> Option<InlineLaw> {
        Some(InlineLaw::Acceleration)
    }
}
