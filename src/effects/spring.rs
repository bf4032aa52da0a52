//! `spring`: a stiffness in parallel with the device (a gas-charged accumulator, an end-stop
//! spring, the rubber of a mount): F = k·x + k2·x² + k3·x³.
//!
//! A gas spring stiffens as the gas is compressed, k·u + k3·u³ about the middle u = x − x₀ of its
//! stroke; expanded in the measured x that is a cubic in x, which k, k2 and k3 hold for any x₀
//! (the constant goes to the offset). A preload (the gas force at rest) is a constant force:
//! on force data it is the load-cell offset, which is always fitted.
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law, ParamSpec};

pub struct Spring;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "spring";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Parallel spring (gas or mechanical)",
    params: &[
        ParamSpec { name: "k_sp", unit: "N/m", description: "linear stiffness", lower: -1.0e8, upper: 1.0e8 },
        ParamSpec {
            name: "k2_sp",
            unit: "N/m²",
            description: "quadratic stiffness (a stiffening centred off x = 0)",
            lower: -1.0e11,
            upper: 1.0e11,
        },
        ParamSpec { name: "k3_sp", unit: "N/m³", description: "cubic stiffening", lower: -1.0e13, upper: 1.0e13 },
    ],
    explanation: "Many fluid dampers and inerters carry a gas-charged accumulator to keep the oil from cavitating; its gas \
        pushes with a force that grows as the stroke compresses it. End-stop springs and rubber mounts add stiffness too. \
        None of it is in eq. 14, whose forces follow ẋ and ẍ only.",
    fingerprint: "The force–displacement loop tilts (a force in phase with x); at one frequency a spring looks like a negative \
        inertance (k·x = −k/ω²·ẍ on a sine), so it is told apart only across frequencies; curvature at the stroke ends for k3.",
    reference: "Dixon, The Shock Absorber Handbook (2007), ch. 4 (gas springs).",
    replaces: None,
    candidate: true,
};

impl Effect for Spring {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.0, 0.0, 0.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("the car's suspension has its own springs k1, k2; a spring inside the inerter is not in eq. 20".into())
    }
    fn evidence(&self, p: &[f64], _ev: &super::EvidenceCtx) -> Option<String> {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        Some(format!(
            "The residual follows the displacement x, consistent with a spring beside the device: the fit finds k = {:.4e} N/m, \
             k2 = {:.3e} N/m², k3 = {:.3e} N/m³.",
            get("k_sp"),
            get("k2_sp"),
            get("k3_sp")
        ))
    }
}

impl DeviceLaw for Spring {
    fn linear(&self) -> &[bool] {
        &[true, true, true]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        k.x * (p[0] + k.x * (p[1] + k.x * p[2]))
    }
}
