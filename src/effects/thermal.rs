//! `thermal`: the oil thins as it heats. μ = μ0·exp(−β·ΔT), dΔT/dt = P/C_th − ΔT/τ_th with
//! P = C2·(μ/μ0)·ẋ² + C1·|ẋ|³ + f0·|ẋ| the power the device dissipates (fluid damping and seal
//! friction, eqs. 13–14: all of it ends as heat in the oil), C_th the heat capacity of the
//! channel oil (geometry), τ_th = C_th/h the cooling time. The effect is the change of the
//! laminar force, C2·ẋ·(exp(−β·ΔT) − 1).
//!
//! Where the heat at a record's start comes from (both priors 0: SPEC's law, ΔT = 0 at the
//! start of each test):
//! - Carried from the test before: a rig runs its tests one after another and the oil keeps
//!   exp(−pause/τ_th) of its rise over the pause. The pause is not in the files, so the kept
//!   fraction κ (`carry_th`, 0…1) is fitted: in the order loaded a test starts at
//!   κ·ΔT_end of the test before ([`DeviceLaw::carry`]), the first at 0.
//! - The run-in: a rig records a test already running (as the lab assumes for links), and
//!   the oil heats over that time t_ri (`run_in_th`, fitted, one value for the campaign).
//!
//! Identifiable apart from β: κ sets a level of C2 per test that falls along the campaign
//! whatever the test, t_ri one that follows the test's own power, β·P/C_th the drift within a
//! test; τ_th only where the tests and pauses last a fair part of it (else it runs to its
//! bound, and κ says what cooling there was). A fitted start temperature per test was
//! rejected: one parameter per test, trading with C2 test by test, and nothing to predict a
//! test it was not fitted to.
use super::{Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law, Motion, ParamSpec, TestInfo};

pub struct Thermal;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "thermal";

/// Steps of the cycle-averaged heat balance ([`averaged`]).
const AVERAGED_STEPS: usize = 16;

/// ΔT after `dur` s of a motion with speed moments `m` ([`super::speed_moments`]; repeated
/// if longer than the record) from `dt0`: the heat balance with the power averaged over the
/// record (the heat of whole periods does not depend on their phase), its C2 part thinned by
/// exp(−β·ΔT) along the way (Heun steps).
fn averaged(p: &[f64], cx: &Ctx, m: &[f64; 4], dt0: f64, dur: f64) -> f64 {
    if !(dur > 0.0 && m[0] > 0.0) {
        return dt0;
    }
    let (beta, tau) = (p[0], p[1]);
    let (c2, c1, f0) = (cx.dep[0], cx.dep[1], cx.dep[2]);
    let cth = cx.channel.heat_capacity.max(1e-9);
    let (laminar, rest) = (c2 * m[2] / m[0], (c1 * m[3] + f0 * m[1]) / m[0]);
    let h = dur / AVERAGED_STEPS as f64;
    let decay = (-h / tau).exp();
    let gain = tau / cth * (1.0 - decay);
    let mut dt = dt0;
    for _ in 0..AVERAGED_STEPS {
        let p0 = laminar * (-beta * dt).exp() + rest;
        let guess = dt * decay + p0 * gain;
        let p1 = laminar * (-beta * guess).exp() + rest;
        dt = dt * decay + 0.5 * (p0 + p1) * gain;
    }
    dt
}

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Thermal thinning of the oil",
    params: &[
        ParamSpec { name: "beta", unit: "1/K", description: "viscosity–temperature coefficient β", lower: 0.0, upper: 2.0 },
        ParamSpec { name: "tau_th", unit: "s", description: "cooling time constant C_th/h", lower: 0.1, upper: 1.0e5 },
        ParamSpec {
            name: "carry_th",
            unit: "1",
            description: "fraction κ of the temperature rise at a test's end still in the oil at the next test's start (order loaded)",
            lower: 0.0,
            upper: 1.0,
        },
        ParamSpec {
            name: "run_in_th",
            unit: "s",
            description: "time each test ran before its recording started (run-in), heating the oil",
            lower: 0.0,
            upper: 60.0,
        },
    ],
    explanation: "All the damping and friction work turns into heat in the oil. Mineral oil loses about half its viscosity per \
        25–30 K (β ≈ 0.025/K), so as a test goes on the laminar loss C2 falls. The heat capacity is that of the oil in the \
        channel (fluid mass × 1900 J/(kg·K)); heat leaves through the walls with time constant τ_th. Tests run one after \
        another, so a fraction κ of the heat at the end of one test may still be there when the next starts (fitted; 0 = \
        each test starts cold), and a test recorded while already running has heated the oil over its run-in (fitted; \
        0 = recorded from the first stroke). The paper suspects this heating for its worse fit at high frequency.",
    fingerprint: "The loop shrinks from cycle to cycle within one test: the force–velocity slope and the equivalent \
        damping fall over the test, most in the long and fast tests; a test starts cold again, or, when heat is carried \
        from test to test, with a damping the lower the later it comes in the campaign.",
    reference: "Shen et al. 2016, Section 2.3; Reynolds viscosity law (exponential), e.g. Seeton, Tribol. Lett. 22 (2006) 67.",
    replaces: None,
    candidate: true,
};

impl Effect for Thermal {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.025, 300.0, 0.0, 0.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn evidence(&self, p: &[f64], ev: &super::EvidenceCtx) -> Option<String> {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        // Test with the largest fall of measured damping from first to last cycle.
        let mut best: Option<(&str, f64, f64, f64)> = None;
        for s in ev.tests {
            if let Some((a, b)) = s.c_eq_first_last {
                let drop = (a - b) / a.abs().max(1e-9);
                if best.is_none_or(|x| drop > x.3) {
                    best = Some((s.file, a, b, drop));
                }
            }
        }
        // The model's oil temperature along the campaign, tests in the order loaded: at the
        // start of the last test and at the end of the hottest one.
        let motion: Vec<Motion> = ev.tests.iter().map(|s| Motion::new(s.t.to_vec(), s.v.to_vec())).collect();
        let (mut warmest, mut last_start) = (0.0f64, 0.0);
        for (k, s) in ev.tests.iter().enumerate() {
            let st = ev.model.states(ev.params, &TestInfo { freq: s.freq, before: &motion[..k], measured: &[] }, s.t, s.v);
            if let Some(dt) = st.into_iter().flatten().next() {
                warmest = warmest.max(dt.last().copied().unwrap_or(0.0));
                last_start = dt.first().copied().unwrap_or(0.0);
            }
        }
        let drift = match best {
            Some((f, a, b, d)) => format!(
                "In {f} the measured damping c_eq falls from {a:.0} N·s/m in the first cycle to {b:.0} N·s/m in the last ({:.1} %), while the current model stays the same from cycle to cycle. ",
                100.0 * d
            ),
            None => String::new(),
        };
        let span: f64 = ev.tests.iter().map(|s| s.t.last().copied().unwrap_or(0.0) - s.t.first().copied().unwrap_or(0.0)).sum();
        let tau = get("tau_th");
        let cooling = if tau > 10.0 * span {
            format!("a cooling time of {tau:.0} s (longer than the tests resolve)")
        } else {
            format!("a cooling time of {tau:.0} s")
        };
        let (kappa, run_in) = (get("carry_th"), get("run_in_th"));
        let carried = if kappa >= 0.005 && ev.tests.len() > 1 {
            format!(
                "{:.0} % of the heat at the end of one test still in the oil at the start of the next (tests in the order loaded)",
                100.0 * kappa
            )
        } else {
            "no heat carried from one test to the next".to_string()
        };
        let run_in =
            if run_in >= 0.005 { format!(", and a run-in of {run_in:.2} s heating the oil before each record") } else { String::new() };
        let temperature = if last_start >= 0.005 {
            format!(
                "The model's oil starts the last test {last_start:.2} K and ends the hottest {warmest:.2} K above the campaign's start."
            )
        } else {
            format!("The model's oil ends the hottest test {warmest:.2} K warmer than it started.")
        };
        Some(format!(
            "{drift}This is consistent with oil that thins as it heats: the fit finds β = {:.3}/K, {cooling}, {carried}{run_in}. {temperature}",
            get("beta"),
        ))
    }
    fn car_term(&self, _p: &[f64]) -> super::CarTerm {
        super::CarTerm::Unsupported("its state (the oil's temperature along a test) is not integrated in the car".into())
    }
}

impl DeviceLaw for Thermal {
    fn reads(&self) -> &'static [&'static str] {
        &["c2", "c1", "f0"]
    }
    fn has_state(&self) -> bool {
        true
    }
    /// ΔT along the test (K) from `cx.state` at its start (after the run-in), explicit in time
    /// (τ_th ≥ 0.1 s ≫ a sample).
    fn state_series(&self, p: &[f64], cx: &Ctx, t: &[f64], v: &[f64], out: &mut [f64]) {
        let (beta, tau) = (p[0], p[1]);
        let (c2, c1, f0) = (cx.dep[0], cx.dep[1], cx.dep[2]);
        let cth = cx.channel.heat_capacity.max(1e-9);
        let mut dt = if p[3] > 0.0 { averaged(p, cx, &super::speed_moments(t, v), cx.state, p[3]) } else { cx.state };
        let (mut h_last, mut decay) = (f64::NAN, 1.0);
        for i in 0..t.len() {
            out[i] = dt;
            if i + 1 < t.len() {
                // Exact decay over the step with the power held.
                let h = t[i + 1] - t[i];
                if h != h_last {
                    (h_last, decay) = (h, (-h / tau).exp());
                }
                let power = c2 * (-beta * dt).exp() * v[i] * v[i] + c1 * v[i].abs().powi(3) + f0 * v[i].abs();
                dt = dt * decay + power / cth * tau * (1.0 - decay);
            }
        }
    }
    /// ΔT at the test's end for the next test: run-in and record by the cycle-averaged balance.
    fn state_after(&self, p: &[f64], cx: &Ctx, m: &Motion) -> f64 {
        averaged(p, cx, &m.moments, cx.state, p[3] + m.moments[0])
    }
    fn carry(&self, p: &[f64]) -> f64 {
        p[2]
    }
    fn force(&self, p: &[f64], k: &Kinematics, cx: &Ctx) -> f64 {
        cx.dep[0] * k.v * ((-p[0] * cx.state).exp() - 1.0)
    }
}

#[cfg(test)]
mod tests {
    use crate::effects::{Model, Motion, TestInfo};

    /// 1 s of a 5 Hz, 10 mm sine at 1 kHz: (t, ẋ).
    fn motion() -> Motion {
        let w = 2.0 * std::f64::consts::PI * 5.0;
        let t: Vec<f64> = (0..1001).map(|i| i as f64 / 1000.0).collect();
        let v = t.iter().map(|t| 0.01 * w * (w * t).cos()).collect();
        Motion::new(t, v)
    }

    fn model(set: &[(&str, f64)]) -> (Model, Vec<f64>) {
        let m = Model::parse("paper,thermal").unwrap();
        let mut p = m.prior(&m.channel().derived);
        m.set_param(&mut p, "beta", 0.05).unwrap();
        for (n, v) in set {
            m.set_param(&mut p, n, *v).unwrap();
        }
        (m, p)
    }

    fn dt(m: &Model, p: &[f64], before: &[Motion], s: &Motion) -> Vec<f64> {
        m.states(p, &TestInfo { freq: 5.0, before, measured: &[] }, &s.t, &s.v).into_iter().flatten().next().unwrap()
    }

    #[test]
    fn the_priors_are_spec_s_law_every_test_starting_cold() {
        let (m, p) = model(&[]);
        let s = motion();
        let alone = dt(&m, &p, &[], &s);
        let after = dt(&m, &p, &[s.clone(), s.clone()], &s);
        assert_eq!(alone, after);
        assert!(alone[0] == 0.0 && alone[1000] > 0.0);
    }

    #[test]
    fn a_test_starts_with_the_carried_fraction_of_the_heat_before_it() {
        let (m, p) = model(&[("carry_th", 0.8)]);
        let s = motion();
        let first = dt(&m, &p, &[], &s);
        let second = dt(&m, &p, std::slice::from_ref(&s), &s);
        let third = dt(&m, &p, &[s.clone(), s.clone()], &s);
        // The end seen from the next test is the cycle-averaged balance: within 1 %.
        assert!((second[0] / (0.8 * first[1000]) - 1.0).abs() < 0.01, "{} {}", second[0], first[1000]);
        assert!((third[0] / (0.8 * second[1000]) - 1.0).abs() < 0.01, "{} {}", third[0], second[1000]);
        assert!(third[0] > second[0] && second[1000] > first[1000]);
    }

    #[test]
    fn a_run_in_heats_as_the_same_motion_before_the_record_would() {
        let (m, p) = model(&[("run_in_th", 0.4)]);
        let (m0, p0) = model(&[]);
        let s = motion();
        let fresh = dt(&m0, &p0, &[], &s);
        let run_in = dt(&m, &p, &[], &s);
        // The record's first 0.4 s (two whole periods) played before it.
        assert!((run_in[0] / fresh[400] - 1.0).abs() < 0.01, "{} {}", run_in[0], fresh[400]);
        // A run-in longer than the record repeats it.
        let (m2, p2) = model(&[("run_in_th", 2.0)]);
        let long = dt(&m2, &p2, &[], &s);
        assert!(long[0] > 1.9 * fresh[1000] && long[0] < 2.0 * fresh[1000], "{} {}", long[0], fresh[1000]);
    }

    #[test]
    fn friction_work_heats_the_oil_too() {
        let (m, mut p) = model(&[("c2", 0.0), ("c1", 0.0), ("tau_th", 1e5)]);
        let s = motion();
        let f0 = 400.0;
        m.set_param(&mut p, "f0", f0).unwrap();
        let d = dt(&m, &p, &[], &s);
        // Five whole periods: ∫ f0·|ẋ| dt = f0 · 4·amplitude · 5.
        let expect = f0 * 4.0 * 0.01 * 5.0 / m.channel().heat_capacity;
        assert!((d[1000] / expect - 1.0).abs() < 0.01, "{} {}", d[1000], expect);
    }
}
