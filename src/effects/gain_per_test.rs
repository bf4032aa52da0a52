//! `gain_per_test`: a force-channel gain of its own for every test after the first (the
//! amplifier re-ranged or re-calibrated between tests). The first test's gain is the one the
//! device's parameters are read in; this effect adds g_tK, test K's gain relative to it minus 1,
//! so that test K reads (1 + g_tK) times the force the model gives (after the link and the lag,
//! before the load-cell zero). Laid out once per test after the first ([`super::Effect::per_test`]).
use super::{CarTerm, Channel, Effect, EffectInfo, LagLaw, Law, ParamSpec};

pub struct GainPerTest;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "gain_per_test";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Force-channel gain per test",
    params: &[ParamSpec {
        name: "g_t",
        unit: "",
        description: "this test's force-channel gain relative to the first test's, minus 1",
        lower: -0.5,
        upper: 0.5,
    }],
    explanation: "A load cell's amplifier may be re-ranged, or its calibration re-entered, between tests; each test then \
        reads the force by a slightly different factor. One model for the campaign leaves each test's difference in the \
        residual as a copy of the force itself, larger in the tests with larger forces, which no physical effect explains. \
        This effect fits one gain per test after the first; it says nothing about the device. A test held out is predicted \
        with its own gain fitted on it alone.",
    fingerprint: "Each test's loop scaled by its own factor about the zero; the residual is proportional to the model force, \
        with a factor that differs from test to test.",
    reference: "ISO 376 (force-measuring instruments: calibration and its reproducibility between series).",
    replaces: None,
    candidate: true,
};

impl Effect for GainPerTest {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Lag(self)
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::MeasurementOnly
    }
    fn per_test(&self) -> bool {
        true
    }
    fn evidence(&self, p: &[f64], _ev: &super::EvidenceCtx) -> Option<String> {
        let spread = super::per_test::largest(p);
        Some(format!(
            "The residual follows the force itself by a factor that differs between tests, consistent with a force channel \
             re-ranged between tests: the fit finds {} gains differing from the first test's by up to {:.2} %.",
            p.len(),
            100.0 * spread
        ))
    }
}

impl LagLaw for GainPerTest {
    fn delay(&self, _p: &[f64]) -> f64 {
        0.0
    }
    fn lowpass(&self, _p: &[f64]) -> f64 {
        0.0
    }
    /// `p` holds one gain per test after the first; the first test reads 1.
    fn gain(&self, p: &[f64], test: usize) -> f64 {
        match test {
            0 => 1.0,
            k => 1.0 + p.get(k - 1).copied().unwrap_or(0.0),
        }
    }
}
