//! `quadratic`: inlet/outlet minor losses, F = C1·ẋ·|ẋ| (eqs. 11–13).
//!
//! Eq. 14 prints C1·ẋ², which is even in ẋ: it would push the same way on the in- and the
//! out-stroke and so give the device a non-zero mean force over a cycle. A loss opposes the
//! motion, so the lab uses C1·ẋ·|ẋ| (see `quadratic_as_printed` for the printed form).
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, InlineLaw, Kinematics, Law, ParamSpec};

pub struct Quadratic;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "quadratic";

pub(super) static PARAMS: &[ParamSpec] =
    &[ParamSpec { name: "c1", unit: "N·s²/m²", description: "quadratic damping coefficient C1", lower: 0.0, upper: 1.0e6 }];

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Quadratic (inlet/outlet losses)",
    params: PARAMS,
    explanation: "Flow entering and leaving the channel loses 0.5 and 1.0 dynamic heads ρu²/2 (eq. 11). With u = (S1/S2)·ẋ \
        (eq. 12) the force on the piston is C1·ẋ·|ẋ|, C1 = 3ρS1³/(4S2²) (eq. 13). The paper prints C1·ẋ² (eq. 14), which does not \
        change sign with the motion; the lab uses ẋ·|ẋ|.",
    fingerprint: "Force–velocity loop bends away from a straight line (S-shape, steeper at high speed); force–displacement \
        ellipse becomes more rectangular at the fast tests.",
    reference: "Shen et al. 2016, eqs. 11–13; Massey, Mechanics of Fluids (1997).",
    replaces: None,
    candidate: true,
};

impl Effect for Quadratic {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, ch: &Channel) -> Vec<f64> {
        vec![ch.derived.c1]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn car_term(&self, p: &[f64]) -> CarTerm {
        CarTerm::Quadratic(p[0])
    }
}

impl DeviceLaw for Quadratic {
    fn linear(&self) -> &[bool] {
        &[true]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        InlineLaw::VelocitySquared.force(p[0], k)
    }
    fn inline_law(&self) -> Option<InlineLaw> {
        Some(InlineLaw::VelocitySquared)
    }
}
