//! `stribeck`: static friction above sliding friction, F = (f0 + (fs − f0)·exp(−|ẋ/vs|^δ))·sign(ẋ),
//! the Stribeck shape exponent δ fitted (δ = 2 Gaussian, δ = 1 Tustin's exponential).
//! Replaces `coulomb` (f0 keeps its meaning: the sliding level of eq. 8). sign as in `coulomb`.
use super::{smooth_sign, Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law, ParamSpec};

pub struct Stribeck;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "stribeck";

/// Where exp(−r^δ) < e^−42 = 5.7e−19: below that the Stribeck excess (fs − f0)·e is under
/// 1e−18 of fs, and 1 − e rounds to 1, so e = 0 is taken without the `powf` and `exp` calls
/// (software in wasm32; 11 % of a wasm diagnosis). Equal to the full law within
/// 5.7e−19·|fs − f0| (tested); most samples of a fast test are there.
const STRIBECK_NEGLIGIBLE: f64 = 42.0;

thread_local! {
    /// The last δ and its speed ratio 42^(1/δ): one `powf` per fitted δ, not per sample.
    static CUT: std::cell::Cell<(f64, f64)> = const { std::cell::Cell::new((f64::NAN, f64::INFINITY)) };
}

/// r above which exp(−r^δ) < e^−42.
fn negligible_above(delta: f64) -> f64 {
    CUT.with(|c| {
        let (d, r) = c.get();
        if d == delta {
            r
        } else {
            let r = STRIBECK_NEGLIGIBLE.powf(1.0 / delta);
            c.set((delta, r));
            r
        }
    })
}

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Stribeck friction (static above sliding)",
    params: &[
        ParamSpec { name: "f0", unit: "N", description: "sliding (Coulomb) friction", lower: 0.0, upper: 1.0e5 },
        ParamSpec { name: "fs", unit: "N", description: "static (breakaway) friction", lower: 0.0, upper: 1.0e5 },
        ParamSpec { name: "vs", unit: "m/s", description: "Stribeck speed", lower: 1.0e-3, upper: 0.2 },
        ParamSpec { name: "d_st", unit: "", description: "Stribeck shape exponent δ", lower: 0.5, upper: 3.0 },
    ],
    explanation: "A seal at rest sticks: the lubricant film is squeezed out and the force needed to start sliding \
        (fs) is larger than the force to keep sliding (f0). As the speed grows the film builds up again and the friction \
        falls from fs to f0 over a speed of the order vs (the Stribeck curve). Eq. 8 is the limit fs = f0.",
    fingerprint: "Spikes of the force just after each velocity reversal, largest in the slow tests; in the force–velocity \
        loop the friction step through the origin has 'horns' of height fs − f0 that decay within ±vs.",
    reference: "Armstrong-Hélouvry, Dupont, Canudas de Wit, Automatica 30 (1994) 1083 (shape exponent 0.5–2); Tustin, \
        J. IEE 94 (1947) 143; Shen et al. 2016, eq. 8.",
    replaces: Some(super::coulomb::ID),
    candidate: true,
};

impl Effect for Stribeck {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        // No geometry prior: start from the paper's f0 with no excess.
        vec![super::coulomb::PAPER_F0, super::coulomb::PAPER_F0, 5e-3, 2.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn evidence(&self, p: &[f64], ev: &super::EvidenceCtx) -> Option<String> {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        let (vs, fs, f0) = (get("vs"), get("fs"), get("f0"));
        let (near, far) = ev.split_residual(|k, i| ev.tests[k].v[i].abs() < 3.0 * vs);
        Some(format!(
            "Near each velocity reversal (|ẋ| < {:.1} mm/s) the current model misses by {near:.0} N on average, against {far:.0} N elsewhere: \
             {}. The fit finds a breakaway friction fs = {fs:.0} N {} the sliding friction f0 = {f0:.0} N, fading within vs = {:.1} mm/s.",
            3e3 * vs,
            if near > far { "consistent with seals that stick" } else { "the misfit is not concentrated at the reversals, as seals that stick would make it" },
            if fs >= f0 { "above" } else { "below" },
            1e3 * vs
        ))
    }
    fn car_term(&self, p: &[f64]) -> super::CarTerm {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        super::CarTerm::Friction {
            f0: get("f0"),
            fs: get("fs"),
            vs: get("vs"),
            exponent: get("d_st"),
            smoothing: super::FRICTION_SMOOTHING_SPEED,
        }
    }
}

impl DeviceLaw for Stribeck {
    fn linear(&self) -> &[bool] {
        &[true, true, false, false]
    }
    fn force(&self, p: &[f64], k: &Kinematics, _cx: &Ctx) -> f64 {
        let r = (k.v / p[2]).abs();
        let e = if r >= negligible_above(p[3]) { 0.0 } else { (-r.powf(p[3])).exp() };
        (p[0] * (1.0 - e) + p[1] * e) * smooth_sign(k.v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effects::Channel;

    #[test]
    fn the_skipped_excess_is_below_its_stated_bound() {
        let (f0, fs, vs) = (400.0, 650.0, 4e-3);
        let ch = Channel::default();
        let cx = Ctx { channel: &ch, dep: &[], state: 0.0, test: 0, freq: 0.0 };
        for delta in [0.5, 0.77, 1.0, 1.5, 2.0, 3.0] {
            let cut = negligible_above(delta);
            assert!((cut.powf(delta) - STRIBECK_NEGLIGIBLE).abs() < 1e-9, "δ = {delta}");
            for i in 0..4000 {
                let v = 1e-5 * 1.004f64.powi(i);
                let k = Kinematics { t: 0.0, x: 0.0, v, a: 0.0, f: 1.0 };
                let got = Stribeck.force(&[f0, fs, vs, delta], &k, &cx);
                let e = (-(v / vs).powf(delta)).exp();
                let full = (f0 * (1.0 - e) + fs * e) * smooth_sign(v);
                assert!((got - full).abs() <= 5.7e-19 * (fs - f0) + 1e-12 * full.abs(), "δ = {delta}, v = {v}: {got} vs {full}");
                if v / vs < cut {
                    assert_eq!(got, full, "δ = {delta}, v = {v}: below the cut the law is unchanged");
                }
            }
        }
    }
}
