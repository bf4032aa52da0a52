//! `asymmetry`: damping that differs between the two directions (compression and rebound
//! valving, a check valve, a seal that lips one way): F = d_c·|ẋ| + d_c1·ẋ².
//!
//! With c₊, c₋ the viscous coefficients for ẋ > 0 and ẋ < 0, c₊·ẋ or c₋·ẋ is C2·ẋ + d_c·|ẋ|
//! with C2 = (c₊ + c₋)/2 and d_c = (c₊ − c₋)/2; the same for the quadratic loss (eq. 11) with
//! d_c1. Friction that differs by direction (f₊ ≠ f₋) adds (f₊ − f₋)/2 at every sample away
//! from a reversal: the load-cell offset, which is always fitted, already holds it.
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law, ParamSpec};

pub struct Asymmetry;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "asymmetry";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Direction-dependent damping",
    params: &[
        ParamSpec {
            name: "d_c",
            unit: "N·s/m",
            description: "half the difference of the viscous damping, ẋ > 0 minus ẋ < 0",
            lower: -1.0e6,
            upper: 1.0e6,
        },
        ParamSpec {
            name: "d_c1",
            unit: "N·s²/m²",
            description: "half the difference of the quadratic damping, ẋ > 0 minus ẋ < 0",
            lower: -1.0e7,
            upper: 1.0e7,
        },
    ],
    explanation: "Valves, check valves and lip seals often pass the flow more easily one way than the other, so the device \
        damps compression and rebound differently. Written as the mean damping (C2, C1) plus half the difference, \
        d_c·|ẋ| + d_c1·ẋ²: even in ẋ, which no symmetric law can give.",
    fingerprint: "The force–velocity loop is steeper on one side of ẋ = 0 than on the other; the force–displacement \
        loop is taller on one stroke than on the return.",
    reference: "Dixon, The Shock Absorber Handbook (2007), ch. 5 (asymmetric valving).",
    replaces: None,
    candidate: true,
};

impl Effect for Asymmetry {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.0, 0.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("the car's inerter law is symmetric in ẏ".into())
    }
    fn evidence(&self, p: &[f64], _ev: &super::EvidenceCtx) -> Option<String> {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        let (dc, dc1) = (get("d_c"), get("d_c1"));
        Some(format!(
            "The residual is even in ẋ (the same sign on the stroke and the return), consistent with damping that differs by direction: \
             the fit finds the damping {} by {:.0} N·s/m and the quadratic loss {} by {:.0} N·s²/m² for ẋ > 0 against ẋ < 0.",
            if dc >= 0.0 { "higher" } else { "lower" },
            2.0 * dc.abs(),
            if dc1 >= 0.0 { "higher" } else { "lower" },
            2.0 * dc1.abs()
        ))
    }
}

impl DeviceLaw for Asymmetry {
    fn linear(&self) -> &[bool] {
        &[true, true]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        p[0] * k.v.abs() + p[1] * k.v * k.v
    }
}
