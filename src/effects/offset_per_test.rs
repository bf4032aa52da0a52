//! `offset_per_test`: a load-cell zero of its own for every test after the first (the amplifier
//! re-tared, the fixture re-mounted between tests). The first test's zero is `offset`'s f_off,
//! always fitted; this effect adds f_off_tK, test K's zero minus it (K = 2, 3, … in the order
//! the tests were loaded). The model lays its parameter out once per test after the first
//! ([`super::Effect::per_test`]), so a campaign of n tests has n − 1 of them.
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law, ParamSpec};

pub struct OffsetPerTest;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "offset_per_test";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Load-cell zero per test",
    params: &[ParamSpec {
        name: "f_off_t",
        unit: "N",
        description: "this test's load-cell zero minus the first test's (f_off of offset)",
        lower: -1.0e5,
        upper: 1.0e5,
    }],
    explanation: "Rigs are often re-tared between tests, or the specimen is re-mounted, and the load cell then reads a \
        different zero in each test. One constant for the whole campaign leaves each test's difference in the residual as a \
        step from file to file, which no physical effect explains. This effect fits one more constant per test after the \
        first; its value says nothing about the device. A test held out is predicted with its own zero fitted on it alone \
        (one constant against thousands of samples), as a rig's tare before each test would give it.",
    fingerprint: "Each test's loop shifted up or down by its own amount; the residual's mean differs from test to test and \
        is constant within each.",
    reference: "ISO 376 (force-measuring instruments: zero and its drift between series); standard bench practice.",
    replaces: None,
    candidate: true,
};

impl Effect for OffsetPerTest {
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
    fn per_test(&self) -> bool {
        true
    }
    fn evidence(&self, p: &[f64], _ev: &super::EvidenceCtx) -> Option<String> {
        let spread = super::per_test::largest(p);
        Some(format!(
            "The residual's mean steps from test to test and stays within each, consistent with a load-cell zero re-set \
             between tests: the fit finds {} zeros differing from the first test's by up to {spread:.1} N.",
            p.len()
        ))
    }
}

impl DeviceLaw for OffsetPerTest {
    fn linear(&self) -> &[bool] {
        &[true]
    }
    /// `p` holds one zero per test after the first; the first test has none of its own.
    fn force(&self, p: &[f64], _k: &Kinematics, cx: &Ctx) -> f64 {
        match cx.test {
            0 => 0.0,
            k => p.get(k - 1).copied().unwrap_or(0.0),
        }
    }
}
