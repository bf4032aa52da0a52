//! `delay`: the force channel lags the displacement channel, F_meas(t) = F(t − τ). A
//! measurement effect (anti-alias filters, acquisition skew), not physics of the device.
use super::{Channel, Ctx, Effect, EffectInfo, Kinematics, ParamSpec, Law};

pub struct Delay;

static INFO: EffectInfo = EffectInfo {
    id: "delay",
    title: "Delay between force and displacement channels",
    params: &[ParamSpec { name: "tau", unit: "s", description: "lag of the force channel τ", lower: -0.02, upper: 0.02 }],
    explanation: "Force and displacement come through different amplifiers and filters, and are sometimes sampled by \
        different cards. A lag τ of the force record shifts every harmonic by ω·τ: on the inertia force b·ẍ it shows as an \
        apparent damping b·ω²·τ that grows with the square of frequency, which no device damping does.",
    fingerprint: "The force–displacement line of the fast tests opens into a thin ellipse even with no damping; the \
        equivalent damping c_eq from harmonic balance rises like ω²; friction steps arrive τ after the velocity reversal.",
    reference: "Bendat & Piersol, Random Data (2010), ch. 11 (channel time skew); Shen et al. 2016, Fig. 6.",
    replaces: None,
    candidate: true,
};

impl Effect for Delay {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn law(&self) -> Law {
        Law::Lag
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.0]
    }
    fn force(&self, _p: &[f64], _k: &Kinematics, _cx: &Ctx) -> f64 {
        0.0
    }
    fn delay(&self, p: &[f64]) -> f64 {
        p[0]
    }
}
