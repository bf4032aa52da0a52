//! The force channel of a model: the `Lag` laws' delay, low-pass and gain, applied to a force
//! history.
use super::super::{lowpass_in_time_resolved, shift_in_time, Law};
use super::Model;

impl Model {
    /// Total lag of the force channel, s.
    pub fn delay(&self, params: &[f64]) -> f64 {
        self.slots
            .iter()
            .filter_map(|sl| match sl.law {
                Law::Lag(l) => Some(l.delay(sl.params(params))),
                Law::Device(_) | Law::Link(_) | Law::Additive(_) => None,
            })
            .sum()
    }

    /// Total first-order low-pass time constant of the force channel, s.
    pub fn lowpass(&self, params: &[f64]) -> f64 {
        self.slots
            .iter()
            .filter_map(|sl| match sl.law {
                Law::Lag(l) => Some(l.lowpass(sl.params(params))),
                Law::Device(_) | Law::Link(_) | Law::Additive(_) => None,
            })
            .sum()
    }

    /// Gain of the force channel in test number `test` (the `Lag` laws' product, 1 without).
    pub fn gain(&self, params: &[f64], test: usize) -> f64 {
        self.slots
            .iter()
            .filter_map(|sl| match sl.law {
                Law::Lag(l) => Some(l.gain(sl.params(params), test)),
                Law::Device(_) | Law::Link(_) | Law::Additive(_) => None,
            })
            .product()
    }

    /// What the force channel does to a force history: the low-pass, then the delay (the
    /// `Lag` effects; a linear operation, so it applies to basis columns as well); the gain
    /// ([`Model::gain`]) is applied by the callers that know the test.
    pub fn apply_lag(&self, params: &[f64], t: &[f64], f: &mut [f64]) {
        self.apply_lag_resolved(params, t, &[], f, &mut |_, _| 0.0);
    }

    /// [`Model::apply_lag`] with the force between samples where the velocity `v` reverses:
    /// `at(i, s)` is the force at fraction s ∈ (0, 1) of the interval (t[i−1], t[i]). A friction
    /// step falls between samples; the first-order hold would filter it as a ramp over the whole
    /// interval, wrong when τ_f is shorter than the sample step ([`lowpass_in_time_resolved`]).
    /// Empty `v`: no interval is resolved.
    pub fn apply_lag_resolved(&self, params: &[f64], t: &[f64], v: &[f64], f: &mut [f64], at: &mut dyn FnMut(usize, f64) -> f64) {
        let tf = self.lowpass(params);
        if tf > 0.0 {
            let n = f.len();
            lowpass_in_time_resolved(t, f, tf, &mut |i, buf| {
                if v.len() != n || v[i - 1] * v[i] > 0.0 {
                    return false;
                }
                let k = buf.len() - 1;
                for (j, b) in buf.iter_mut().enumerate().take(k).skip(1) {
                    *b = at(i, j as f64 / k as f64);
                }
                true
            });
        }
        let tau = self.delay(params);
        if tau != 0.0 {
            shift_in_time(t, f, tau);
        }
    }
}
