//! What an effect says for itself when the diagnosis tries it ([`super::Effect::evidence`]).
//!
//! Plain data the diagnosis hands over (the identification module builds it; this module does
//! not depend on it): the candidate model with its fitted parameters, each test's measured
//! force beside the current model's, and the harmonic-balance readings of the slowest and the
//! fastest sine test. The words say what the data show and that they are "consistent with" the
//! effect; they never state the mechanism as fact.
use super::{EffectInfo, Model};

/// One test as the evidence sees it (the interior samples, SI units).
pub struct EvidenceTest<'a> {
    pub file: &'a str,
    /// Main frequency, Hz.
    pub freq: f64,
    pub t: &'a [f64],
    pub v: &'a [f64],
    /// Measured force, N.
    pub f: &'a [f64],
    /// The current model's force (without the candidate), N.
    pub base: &'a [f64],
    /// Measured equivalent damping c_eq (harmonic balance) in the first and the last cycle,
    /// N·s/m; None with fewer than three cycles.
    pub c_eq_first_last: Option<(f64, f64)>,
}

/// Harmonic-balance reading of one sine test (measured, and the current model's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    pub freq: f64,
    pub b_measured: f64,
    pub b_model: f64,
    pub c_measured: f64,
    pub c_model: f64,
}

/// What [`super::Effect::evidence`] may look at.
pub struct EvidenceCtx<'a> {
    /// The current model with the candidate added, and its fitted flat parameters.
    pub model: &'a Model,
    pub params: &'a [f64],
    pub tests: &'a [EvidenceTest<'a>],
    /// Lowest- and highest-frequency sine tests with a reading (None with fewer than two).
    pub trend: Option<(Reading, Reading)>,
}

impl EvidenceCtx<'_> {
    /// Fitted value of any parameter of the candidate model by name (NaN when absent).
    pub fn param(&self, name: &str) -> f64 {
        self.model.param_names().iter().position(|n| *n == name).map(|i| self.params[i]).unwrap_or(f64::NAN)
    }

    /// Mean |measured − current model| where `pick(k, i)` holds (sample i of `tests[k]`),
    /// and elsewhere, N.
    pub fn split_residual(&self, pick: impl Fn(usize, usize) -> bool) -> (f64, f64) {
        let (mut a, mut na, mut b, mut nb) = (0.0, 0usize, 0.0, 0usize);
        for (k, s) in self.tests.iter().enumerate() {
            for i in 0..s.f.len().min(s.base.len()) {
                let r = (s.f[i] - s.base[i]).abs();
                if pick(k, i) {
                    a += r;
                    na += 1;
                } else {
                    b += r;
                    nb += 1;
                }
            }
        }
        (a / na.max(1) as f64, b / nb.max(1) as f64)
    }

    /// Peak |ẋ| over all tests, m/s.
    pub fn fastest_speed(&self) -> f64 {
        self.tests.iter().flat_map(|s| s.v.iter()).fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// Highest main frequency over all tests, Hz.
    pub fn max_freq(&self) -> f64 {
        self.tests.iter().map(|s| s.freq).fold(0.0f64, f64::max)
    }

    /// "c_eq goes from … to …; the current model gives … → …. " (empty without a trend).
    pub fn damping_trend(&self) -> String {
        match self.trend {
            Some((l, h)) => format!(
                "The equivalent damping c_eq from harmonic balance goes from {:.0} N·s/m at {:.1} Hz to {:.0} N·s/m at {:.1} Hz; the current model gives {:.0} → {:.0}. ",
                l.c_measured, l.freq, h.c_measured, h.freq, l.c_model, h.c_model
            ),
            None => String::new(),
        }
    }
}

/// Value of the effect's own parameter `name` in its slice `p` (NaN when it has none).
pub fn own(info: &EffectInfo, p: &[f64], name: &str) -> f64 {
    info.params.iter().position(|s| s.name == name).and_then(|i| p.get(i).copied()).unwrap_or(f64::NAN)
}
