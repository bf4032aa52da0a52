//! The inerter's force model as a sum of named physical effects (eq. 14 and beyond).
//!
//! Each effect is one file: its parameters (units, bounds), a prior from the channel geometry,
//! its force law, its fingerprint in the force–displacement / force–velocity loops, a short
//! physical explanation and a reference. Adding an effect = adding a file and one line in
//! [`REGISTRY`].
//!
//! Where an effect acts is its [`Law`], which carries the law itself ([`DeviceLaw`],
//! [`LinkLaw`], [`LagLaw`]), matched exhaustively by [`Model`]:
//! - `Device`: a force of the device terminal's motion, summed (eq. 14); may carry internal
//!   state along the test (`thermal`: oil temperature), integrated from the test's start.
//!   Custom effects ([`custom`]) are device forces too.
//! - `Link`: the connection between actuator and device (`series_stiffness`, `backlash`); the
//!   device terminal y then obeys the device law and the model is simulated along the measured
//!   displacement x (at most one link per model: a new one replaces the old).
//! - `Lag`: the force channel is late (`delay`), F_meas(t) = F(t − τ), or scaled per test
//!   (`gain_per_test`).
//! - `Additive`: what the load cell adds whatever the motion (`offset`, `offset_per_test`).
//!
//! A [`Model`] is a list of effects plus the channel geometry some laws need (Re, De, heat
//! capacity); its parameters are laid out flat, effect by effect, in the order of the list.
//! [`Model::force_series`] gives the measured force along a displacement history.
pub use evidence::EvidenceCtx;

pub mod asymmetry;
pub mod backlash;
pub mod channel;
pub mod coulomb;
pub mod custom;
pub mod dean;
pub mod delay;
pub mod effect;
pub mod evidence;
pub mod expression;
pub mod friction_transition;
pub mod gain_per_test;
pub mod inertance;
pub mod kinematics;
pub mod lag;
pub mod link;
pub mod model;
pub mod offset;
pub mod offset_per_test;
pub mod per_test;
pub mod plan;
pub mod quadratic;
pub mod quadratic_as_printed;
pub mod series_stiffness;
pub mod spring;
pub mod stribeck;
pub mod thermal;
pub mod turbulent;
pub mod viscous;

pub use channel::{Channel, OIL_BULK_MODULUS, OIL_SPECIFIC_HEAT};
pub use effect::{CarTerm, Ctx, DeviceLaw, Effect, EffectInfo, LagLaw, Law, LawKind, LinkLaw, ParamSpec};
pub use kinematics::{kinematics_between, speed_moments, Kinematics, Motion, TestInfo};
pub use lag::{lowpass_in_time, lowpass_in_time_resolved, shift_in_time, LAG_SUBSTEPS};
pub use link::{parameter_step, TangentRole};
pub use link::{fine_intervals, FINE_FORCE_BAND, FINE_RING, LINK_OMEGA_STEP, LINK_SUBSTEP, LINK_SUBSTEP_SIMULATED};
pub use model::{Model, MAX_READS};
pub use plan::{smooth_sign, DevicePlan, InlineLaw, FRICTION_SMOOTHING_SPEED};

/// Every effect the lab knows, by id.
pub static REGISTRY: &[&dyn Effect] = &[
    &inertance::Inertance,
    &viscous::Viscous,
    &quadratic::Quadratic,
    &coulomb::Coulomb,
    &offset::Offset,
    &offset_per_test::OffsetPerTest,
    &gain_per_test::GainPerTest,
    &stribeck::Stribeck,
    &friction_transition::FrictionTransition,
    &series_stiffness::SeriesStiffness,
    &backlash::Backlash,
    &turbulent::Turbulent,
    &thermal::Thermal,
    &dean::Dean,
    &delay::Delay,
    &asymmetry::Asymmetry,
    &spring::Spring,
    &quadratic_as_printed::QuadraticAsPrinted,
];

/// The paper's model, eq. 14, with the load-cell offset.
pub const PAPER: [&str; 5] = [inertance::ID, viscous::ID, quadratic::ID, coulomb::ID, offset::ID];

pub fn lookup(id: &str) -> Option<&'static dyn Effect> {
    REGISTRY.iter().copied().find(|e| e.info().id == id)
}

#[cfg(test)]
mod tests;
