//! `thermal`: the oil thins as it heats. μ = μ0·exp(−β·ΔT), dΔT/dt = P/C_th − ΔT/τ_th with
//! P = C2·(μ/μ0)·ẋ² + C1·|ẋ|³ the power of the fluid damping (eqs. 13–14), C_th the heat capacity
//! of the channel oil (geometry), τ_th = C_th/h the cooling time; ΔT = 0 at each test's start.
//! The effect is the change of the laminar force, C2·ẋ·(exp(−β·ΔT) − 1).
use super::{Channel, Ctx, Effect, EffectInfo, Kinematics, ParamSpec};

pub struct Thermal;

static INFO: EffectInfo = EffectInfo {
    id: "thermal",
    title: "Thermal thinning of the oil",
    params: &[
        ParamSpec { name: "beta", unit: "1/K", description: "viscosity–temperature coefficient β", lower: 0.0, upper: 2.0 },
        ParamSpec { name: "tau_th", unit: "s", description: "cooling time constant C_th/h", lower: 0.1, upper: 1.0e5 },
    ],
    explanation: "All the damping work turns into heat in the oil. Mineral oil loses about half its viscosity per \
        25–30 K (β ≈ 0.025/K), so as a test goes on the laminar loss C2 falls. The heat capacity is that of the oil in the \
        channel (fluid mass × 1900 J/(kg·K)); heat leaves through the walls with time constant τ_th. The paper suspects this \
        heating for its worse fit at high frequency.",
    fingerprint: "The loop shrinks from cycle to cycle within one test: the force–velocity slope and the equivalent \
        damping fall over the test, most in the long and fast tests; a fresh test starts cold again.",
    reference: "Shen et al. 2016, Section 2.3; Reynolds viscosity law (exponential), e.g. Seeton, Tribol. Lett. 22 (2006) 67.",
    replaces: None,
    candidate: true,
};

impl Effect for Thermal {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn reads(&self) -> &'static [&'static str] {
        &["c2", "c1"]
    }
    fn has_state(&self) -> bool {
        true
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.025, 300.0]
    }
    /// ΔT along the test (K), explicit in time (τ_th ≥ 0.1 s ≫ a sample).
    fn state_series(&self, p: &[f64], cx: &Ctx, t: &[f64], v: &[f64], out: &mut [f64]) {
        let (beta, tau) = (p[0], p[1]);
        let (c2, c1) = (cx.dep[0], cx.dep[1]);
        let cth = cx.channel.heat_capacity.max(1e-9);
        let mut dt = 0.0;
        for i in 0..t.len() {
            out[i] = dt;
            if i + 1 < t.len() {
                let h = t[i + 1] - t[i];
                let power = c2 * (-beta * dt).exp() * v[i] * v[i] + c1 * v[i].abs().powi(3);
                // Exact decay over the step with the power held.
                let decay = (-h / tau).exp();
                dt = dt * decay + power / cth * tau * (1.0 - decay);
            }
        }
    }
    fn force(&self, p: &[f64], k: &Kinematics, cx: &Ctx) -> f64 {
        cx.dep[0] * k.v * ((-p[0] * cx.state).exp() - 1.0)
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
        // The model's oil temperature at the end of the hottest test.
        let warmest = ev
            .tests
            .iter()
            .map(|s| ev.model.states(ev.params, s.t, s.v))
            .map(|st| st.into_iter().flatten().flat_map(|v| v.last().copied()).fold(0.0f64, f64::max))
            .fold(0.0f64, f64::max);
        let drift = match best {
            Some((f, a, b, d)) => format!(
                "In {f} the measured damping c_eq falls from {a:.0} N·s/m in the first cycle to {b:.0} N·s/m in the last ({:.1} %), while the current model stays the same from cycle to cycle. ",
                100.0 * d
            ),
            None => String::new(),
        };
        Some(format!(
            "{drift}This is consistent with oil that thins as it heats: the fit finds β = {:.3}/K and a cooling time of {:.0} s, the model's oil ending the hottest test {warmest:.2} K warmer.",
            get("beta"),
            get("tau_th")
        ))
    }
    fn car_term(&self, _p: &[f64]) -> super::CarTerm {
        super::CarTerm::Unsupported("its state (the oil's temperature along a test) is not integrated in the car".into())
    }
}
