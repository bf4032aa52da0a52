//! `turbulent`: non-laminar channel flow. Darcy friction factor 64/Re below Re_c (the laminar
//! loss that `viscous` already models, eq. 9), Blasius 0.316·Re^−0.25 above; the effect is the
//! excess over laminar, k_tu·S1·(f − 64/Re)·(l/2r3)·ρu²/2, u = (S1/S2)·ẋ (eq. 12), Re = ρu·2r3/μ.
//! The switch is blended over ±5 % of Re_c (logistic) so the fit sees a smooth law.
use super::{Channel, Ctx, Effect, EffectInfo, Kinematics, ParamSpec};
use crate::inerter::geometry::REYNOLDS_CRITICAL;

pub struct Turbulent;

static INFO: EffectInfo = EffectInfo {
    id: "turbulent",
    title: "Turbulent channel flow (high Reynolds number)",
    params: &[
        ParamSpec { name: "re_c", unit: "", description: "critical Reynolds number of the channel", lower: 300.0, upper: 2.0e4 },
        ParamSpec { name: "k_tu", unit: "", description: "scale of the turbulent excess loss (1 = Blasius)", lower: 0.0, upper: 50.0 },
    ],
    explanation: "Eq. 9 assumes laminar (Hagen–Poiseuille) flow. Above a critical Reynolds number (≈ 2300 in a straight \
        pipe) the flow in the channel becomes turbulent and the friction factor follows Blasius' law 0.316·Re^−0.25 instead \
        of 64/Re, so the loss grows like ẋ^1.75 instead of ẋ. With Table 1 the channel reaches Re = 2300 at a piston speed of \
        about 0.3 m/s, inside the paper's fast tests; the paper names non-laminar flow as one reason its model fits worse there.",
    fingerprint: "Nothing in the slow tests; in the fast tests the force–velocity loop steepens beyond a knee at the \
        transition speed and the equivalent damping c_eq jumps up for the tests whose peak speed passes it.",
    reference: "Shen et al. 2016, Section 2.3; Blasius (1913); White, Fluid Mechanics (2011), §6.4.",
    replaces: None,
    candidate: true,
};

/// Excess Darcy friction factor over laminar at Reynolds number `re`, blended at `re_c`.
pub fn excess_friction_factor(re: f64, re_c: f64) -> f64 {
    if re <= 1.0 {
        return 0.0;
    }
    let s = 1.0 / (1.0 + (-(re - re_c) / (0.05 * re_c)).exp());
    (s * (0.316 * re.powf(-0.25) - 64.0 / re)).max(0.0)
}

impl Effect for Turbulent {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn linear(&self) -> &[bool] {
        &[false, true]
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![REYNOLDS_CRITICAL, 1.0]
    }
    fn force(&self, p: &[f64], k: &Kinematics, cx: &Ctx) -> f64 {
        let re = cx.channel.reynolds(k.v);
        p[1] * cx.channel.darcy_force(excess_friction_factor(re, p[0]), k.v)
    }
}
