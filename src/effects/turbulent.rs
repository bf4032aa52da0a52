//! `turbulent`: non-laminar channel flow. Below Re_c the channel loss is the laminar C2·ẋ that
//! `viscous` fits (eqs. 9–10, 13); above it the Darcy friction factor follows Blasius,
//! 0.316·Re^−0.25, and the channel loss is k_tu·S1·f·(l/2r3)·ρu²/2, u = (S1/S2)·ẋ (eq. 12),
//! Re = ρu·2r3/μ. The effect is the change from the *fitted* laminar loss to that:
//! s(Re)·(k_tu·F_Blasius(ẋ) − C2·ẋ), s a logistic switch at Re_c whose width (a fraction of
//! Re_c) is fitted too: a real channel's transition is neither a step nor a fixed blend.
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, EvidenceCtx, Kinematics, Law, ParamSpec};
use crate::inerter::geometry::REYNOLDS_CRITICAL;

pub struct Turbulent;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "turbulent";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Turbulent channel flow (high Reynolds number)",
    params: &[
        ParamSpec { name: "re_c", unit: "", description: "critical Reynolds number of the channel", lower: 300.0, upper: 2.0e4 },
        ParamSpec { name: "k_tu", unit: "", description: "scale of the turbulent channel loss (1 = Blasius)", lower: 0.0, upper: 50.0 },
        ParamSpec { name: "w_tu", unit: "", description: "width of the transition, fraction of Re_c", lower: 0.003, upper: 0.5 },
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

/// Blasius' friction factor of turbulent pipe flow (smooth wall, 4e3 < Re < 1e5).
/// Re^−1/4 as 1/√√Re: two correctly rounded roots instead of a `powf` call (software in
/// wasm32), within 4 ulps of `powf` (tested).
pub fn blasius_friction_factor(re: f64) -> f64 {
    0.316 / re.sqrt().sqrt()
}

/// Logistic switch from laminar (0) to turbulent (1) at `re_c`, width `w`·re_c.
pub fn transition(re: f64, re_c: f64, w: f64) -> f64 {
    let z = (re - re_c) / (w * re_c);
    if z > 40.0 {
        1.0
    } else if z < -40.0 {
        0.0
    } else {
        1.0 / (1.0 + (-z).exp())
    }
}

impl Effect for Turbulent {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![REYNOLDS_CRITICAL, 1.0, 0.05]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn evidence(&self, p: &[f64], ev: &EvidenceCtx) -> Option<String> {
        let ch = ev.model.channel();
        let re = ch.reynolds(ev.fastest_speed());
        let (rc, k_tu) = (p[0], p[1]);
        Some(format!(
            "{}The channel Reynolds number reaches {re:.0} in the fastest test; consistent with a laminar–turbulent transition, which the fit puts at Re_c = {rc:.0} \
             (piston speed {:.2} m/s) with {k_tu:.2}× Blasius' excess loss.",
            ev.damping_trend(),
            ch.speed_at_reynolds(rc)
        ))
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("a loss set by the channel's Reynolds number, while eq. 20 carries only C2·ẏ + C1·ẏ·|ẏ|".into())
    }
}

impl DeviceLaw for Turbulent {
    /// Reads the fitted laminar loss C2, so c2 is fitted by LM with it.
    fn reads(&self) -> &'static [&'static str] {
        &["c2"]
    }
    fn force(&self, p: &[f64], k: &Kinematics, cx: &Ctx) -> f64 {
        let re = cx.channel.reynolds(k.v);
        if re <= 1.0 {
            return 0.0;
        }
        let s = transition(re, p[0], p[2]);
        if s == 0.0 {
            return 0.0;
        }
        s * (p[1] * cx.channel.darcy_force(blasius_friction_factor(re), k.v) - cx.dep[0] * k.v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blasius_by_square_roots_is_powf_within_4_ulps() {
        let mut re = 1.0f64;
        while re < 1e9 {
            let (a, b) = (blasius_friction_factor(re), 0.316 * re.powf(-0.25));
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * b, "Re = {re}: {a} vs {b}");
            re *= 1.0137;
        }
    }

    #[test]
    fn blasius_against_the_moody_chart_value() {
        // Smooth pipe at Re = 1e4: f = 0.0316 (Blasius; Moody's smooth curve reads 0.0309).
        assert!((blasius_friction_factor(1e4) - 0.0316).abs() < 5e-5);
    }

    #[test]
    fn above_the_transition_the_channel_loss_is_blasius_and_below_it_is_laminar() {
        let ch = Channel::default();
        let v_c = ch.speed_at_reynolds(2300.0);
        let k = |v: f64| Kinematics { v, ..Default::default() };
        let c2 = ch.derived.c2;
        let cx = Ctx { channel: &ch, dep: &[c2], state: 0.0, test: 0, freq: 0.0 };
        let p = [2300.0, 1.0, 0.01];
        assert!(Turbulent.force(&p, &k(0.5 * v_c), &cx).abs() < 1e-9 * c2);
        // Well above: laminar C2·v + effect = the Blasius loss (the laminar part is replaced).
        let v = 2.0 * v_c;
        let total = c2 * v + Turbulent.force(&p, &k(v), &cx);
        let re = ch.reynolds(v);
        assert!((total - ch.darcy_force(blasius_friction_factor(re), v)).abs() < 1e-9 * total.abs());
        // Odd in v.
        assert!((Turbulent.force(&p, &k(-v), &cx) + Turbulent.force(&p, &k(v), &cx)).abs() < 1e-9);
        // 64/Re is the laminar law: the Darcy force of 64/Re equals C2·v (eq. 13's laminar term).
        let lam = ch.darcy_force(64.0 / ch.reynolds(0.1), 0.1);
        assert!((lam - c2 * 0.1).abs() < 1e-6 * lam, "{lam} vs {}", c2 * 0.1);
    }
}
