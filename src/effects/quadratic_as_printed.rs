//! `quadratic_as_printed`: eq. 14 taken literally, F = C1·ẋ². Not a physical effect: it is
//! here so the page can show why it is wrong (its mean over a cycle is C1·⟨ẋ²⟩ ≠ 0).
//! It replaces `quadratic` when chosen and is never suggested by the diagnosis.
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law};

pub struct QuadraticAsPrinted;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "quadratic_as_printed";

/// `model` with C1·ẋ² as printed in eq. 14 in place of its `quadratic`, if it has one (the bench's
/// "as printed" toggle); unchanged otherwise.
pub fn in_place_of_quadratic(model: &super::Model) -> super::Model {
    if model.contains(super::quadratic::ID) {
        model.with(ID)
    } else {
        model.clone()
    }
}

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Quadratic as printed in eq. 14 (C1·ẋ², unphysical)",
    params: super::quadratic::PARAMS,
    explanation: "Eq. 14 prints C1·ẋ². Because ẋ² ≥ 0 this force pushes the same way on both strokes: over a sine \
        cycle of speed amplitude V it adds a mean force C1·V²/2 and does no net dissipation. A minor loss must oppose \
        the flow, so the physical form is C1·ẋ·|ẋ|.",
    fingerprint: "The force–velocity loop is a parabola symmetric about ẋ = 0; the whole force record is lifted by C1·V²/2.",
    reference: "Shen et al. 2016, eq. 14 (as printed).",
    replaces: Some(super::quadratic::ID),
    candidate: false,
};

impl Effect for QuadraticAsPrinted {
    fn listed(&self) -> bool {
        false
    }
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    /// C1 of eq. 13, as `quadratic` (the same parameter).
    fn prior(&self, ch: &Channel) -> Vec<f64> {
        super::quadratic::Quadratic.prior(ch)
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("C1·ẏ² pushes the same way on both strokes; the car uses the physical C1·ẏ·|ẏ| (`quadratic`)".into())
    }
}

impl DeviceLaw for QuadraticAsPrinted {
    fn linear(&self) -> &[bool] {
        &[true]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        p[0] * k.v * k.v
    }
}
