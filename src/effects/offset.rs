//! `offset`: load-cell zero offset, a constant force (always fitted).
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law, ParamSpec};

pub struct Offset;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "offset";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Load-cell offset",
    params: &[ParamSpec { name: "f_off", unit: "N", description: "constant force offset", lower: -1.0e5, upper: 1.0e5 }],
    explanation: "A load cell rarely reads exactly zero at rest (tare, preload of the fixture, gravity on the rod). \
        A constant is always fitted so it is not mistaken for a physical effect.",
    fingerprint: "The whole loop shifted up or down; mean force over a cycle not zero.",
    reference: "Standard practice in bench identification.",
    replaces: None,
    candidate: false,
};

impl Effect for Offset {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Additive(self)
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::MeasurementOnly
    }
    fn always_fitted(&self) -> bool {
        true
    }
}

impl DeviceLaw for Offset {
    fn linear(&self) -> &[bool] {
        &[true]
    }
    fn force(&self, p: &[f64], _k: &Kinematics, _cx: &Ctx) -> f64 {
        p[0]
    }
}
