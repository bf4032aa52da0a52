//! `delay`: the force channel lags the displacement channel: a first-order low-pass τ_f (an
//! anti-alias or amplifier filter) and a pure delay τ (acquisition skew), F_meas = LP(F)(t − τ).
//! A measurement effect, not physics of the device.
use super::{CarTerm, Channel, Effect, EffectInfo, EvidenceCtx, LagLaw, Law, ParamSpec};

pub struct Delay;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "delay";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Lag between force and displacement channels",
    params: &[
        ParamSpec { name: "tau", unit: "s", description: "pure delay of the force channel τ", lower: -0.02, upper: 0.02 },
        ParamSpec { name: "tau_f", unit: "s", description: "first-order low-pass of the force channel τ_f", lower: 0.0, upper: 0.01 },
    ],
    explanation: "Force and displacement come through different amplifiers and filters, and are sometimes sampled by \
        different cards. A lag τ of the force record shifts every harmonic by ω·τ: on the inertia force b·ẍ it shows as an \
        apparent damping b·ω²·τ that grows with the square of frequency, which no device damping does. A first-order \
        filter (τ_f) lags like a delay at low frequency but also rounds the friction steps.",
    fingerprint: "The force–displacement line of the fast tests opens into a thin ellipse even with no damping; the \
        equivalent damping c_eq from harmonic balance rises like ω²; friction steps arrive τ after the velocity reversal \
        (and are rounded over τ_f).",
    reference: "Bendat & Piersol, Random Data (2010), ch. 11 (channel time skew); Shen et al. 2016, Fig. 6.",
    replaces: None,
    candidate: true,
};

impl Effect for Delay {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.0, 0.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Lag(self)
    }
    fn evidence(&self, p: &[f64], ev: &EvidenceCtx) -> Option<String> {
        let tau = p[0];
        let fmax = ev.max_freq();
        let b = ev.param("b");
        let b = if b.is_finite() { b } else { 0.0 };
        let trend = match ev.trend {
            Some((l, h)) => format!(
                "The equivalent damping c_eq goes from {:.0} N·s/m at {:.1} Hz to {:.0} N·s/m at {:.1} Hz (model: {:.0} → {:.0}); a lag adds b·ω²·τ, which grows with the square of frequency. ",
                l.c_measured, l.freq, h.c_measured, h.freq, l.c_model, h.c_model
            ),
            None => String::new(),
        };
        // A low-pass τ_f lags like a delay of τ_f where ω·τ_f ≪ 1.
        let (tau_f, w) = (p[1], 2.0 * std::f64::consts::PI * fmax);
        let lag = tau + (w * tau_f).atan() / w.max(1e-12);
        Some(format!(
            "{trend}The force record lags the displacement by τ = {:.2} ms (pure delay) and τ_f = {:.2} ms (first-order low-pass): {:.1}° of phase at {fmax:.1} Hz, \
             worth an apparent damping of {:.0} N·s/m there. A lag like this is consistent with the acquisition (filters, channel skew) rather than the device.",
            1e3 * tau,
            1e3 * tau_f,
            360.0 * fmax * lag,
            b * w * w * lag
        ))
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::MeasurementOnly
    }
}

impl LagLaw for Delay {
    fn delay(&self, p: &[f64]) -> f64 {
        p[0]
    }
    fn lowpass(&self, p: &[f64]) -> f64 {
        p[1]
    }
    /// At low frequency τ and τ_f lag alike (phase ω·(τ + τ_f)): the fit can settle on either
    /// end of that valley; only friction steps tell them apart. Start from both ends and the middle.
    fn joint_trials(&self, p: &[f64]) -> Vec<Vec<f64>> {
        let lag = p[0] + p[1];
        if lag <= 0.0 {
            return Vec::new();
        }
        vec![vec![lag, 0.0], vec![0.0, lag], vec![0.5 * lag, 0.5 * lag]]
    }
}

#[cfg(test)]
mod tests {
    use crate::effects::{lowpass_in_time, lowpass_in_time_resolved};

    #[test]
    fn a_step_between_samples_is_filtered_from_where_it_happens() {
        // Unit step at t* = 10.4 ms on a 1 kHz grid, τ_f = 0.3 ms: after it y = 1 − exp(−(t − t*)/τ).
        let (tau, ts) = (3e-4, 0.0104);
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 1e-3).collect();
        let u = |t: f64| if t >= ts { 1.0 } else { 0.0 };
        let exact = |t: f64| if t >= ts { 1.0 - (-(t - ts) / tau).exp() } else { 0.0 };
        let mut hold: Vec<f64> = t.iter().map(|&t| u(t)).collect();
        let mut resolved = hold.clone();
        lowpass_in_time(&t, &mut hold, tau);
        lowpass_in_time_resolved(&t, &mut resolved, tau, &mut |i, buf| {
            let k = buf.len() - 1;
            for (j, b) in buf.iter_mut().enumerate() {
                *b = u(t[i - 1] + j as f64 / k as f64 * (t[i] - t[i - 1]));
            }
            true
        });
        // The sample right after the step: the hold ramps the step over the whole interval.
        assert!((hold[11] - exact(t[11])).abs() > 0.1, "hold {} vs {}", hold[11], exact(t[11]));
        for i in 0..20 {
            // Sub-steps of 62.5 µs: within 1/16 of the interval the step is still a ramp.
            assert!((resolved[i] - exact(t[i])).abs() < 0.03, "{i}: resolved {} vs exact {}", resolved[i], exact(t[i]));
        }
    }

    #[test]
    fn the_low_pass_has_the_first_order_gain_and_phase_on_a_sine() {
        // |H| = 1/sqrt(1 + (ωτ)²), phase −atan(ωτ): check the steady state at 15 Hz, τ = 1 ms.
        let (f, tau, rate) = (15.0, 1e-3, 1000.0);
        let w = 2.0 * std::f64::consts::PI * f;
        let t: Vec<f64> = (0..3000).map(|i| i as f64 / rate).collect();
        let mut y: Vec<f64> = t.iter().map(|t| (w * t).sin()).collect();
        lowpass_in_time(&t, &mut y, tau);
        let (g, ph) = (1.0 / (1.0 + (w * tau).powi(2)).sqrt(), (w * tau).atan());
        for i in 2000..3000 {
            let want = g * (w * t[i] - ph).sin();
            assert!((y[i] - want).abs() < 2e-3, "{i}: {} vs {want}", y[i]);
        }
    }
}
