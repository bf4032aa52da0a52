//! `dean`: secondary flow in the curved (helical) channel raises the laminar loss: the
//! geometry's C2·ẋ (eq. 13) times the curved-pipe factor φ(De), De = Re·sqrt(r3/r4), with
//! White's correlation φ = 1/(1 − (1 − (11.6/De)^0.45)^(1/0.45)) for De > 11.6. The effect is
//! the excess k_de·(φ − 1)·C2·ẋ (k_de = 1: White's correlation on the nominal geometry).
use super::{CarTerm, Channel, Ctx, DeviceLaw, Effect, EffectInfo, EvidenceCtx, Kinematics, Law, ParamSpec};

pub struct Dean;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "dean";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Dean flow (curved-channel secondary flow)",
    params: &[ParamSpec {
        name: "k_de",
        unit: "",
        description: "scale of the curved-pipe excess loss (1 = White)",
        lower: 0.0,
        upper: 50.0,
    }],
    explanation: "In a curved pipe the fast core of the flow is thrown outwards and two counter-rotating vortices form \
        (Dean vortices). They thin the boundary layer on the outer wall and raise the friction above Hagen–Poiseuille's \
        (eq. 9) by a factor φ that depends on the Dean number De = Re·sqrt(r3/r4). For the helix of Table 1 \
        sqrt(r3/r4) ≈ 0.22, so at the paper's fast tests De reaches several hundred and φ ≈ 2–3.",
    fingerprint: "The damping per unit speed grows with speed, roughly like sqrt(ẋ) at high De: the force–velocity loop \
        bends upward between the straight line of `viscous` and the parabola of `quadratic`; slow tests unchanged.",
    reference: "Dean, Phil. Mag. 5 (1928) 673; White, Proc. R. Soc. A 123 (1929) 645; Berger, Talbot & Yao, Annu. Rev. \
        Fluid Mech. 15 (1983) 461.",
    replaces: None,
    candidate: true,
};

/// White's curved-pipe friction ratio φ(De) (laminar), 1 below De = 11.6.
pub fn white_factor(de: f64) -> f64 {
    if de <= 11.6 {
        return 1.0;
    }
    1.0 / (1.0 - (1.0 - (11.6 / de).powf(0.45)).powf(1.0 / 0.45))
}

impl Effect for Dean {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![1.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn evidence(&self, p: &[f64], ev: &EvidenceCtx) -> Option<String> {
        let ch = ev.model.channel();
        let de = ch.reynolds(ev.fastest_speed()) * (ch.geometry.r3 / ch.geometry.r4).sqrt();
        Some(format!(
            "{}The Dean number reaches {de:.0} in the fastest test, where the curved-pipe factor φ(De) = {:.2}; consistent with secondary flow in the helix, \
             the fit scaling White's excess loss by k_de = {:.2}.",
            ev.damping_trend(),
            white_factor(de),
            p[0]
        ))
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("a loss set by the channel's Dean number, while eq. 20 carries only C2·ẏ + C1·ẏ·|ẏ|".into())
    }
}

impl DeviceLaw for Dean {
    fn linear(&self) -> &[bool] {
        &[true]
    }
    fn force(&self, p: &[f64], k: &Kinematics, cx: &Ctx) -> f64 {
        let g = &cx.channel.geometry;
        let de = cx.channel.reynolds(k.v) * (g.r3 / g.r4).sqrt();
        p[0] * (white_factor(de) - 1.0) * cx.channel.derived.c2 * k.v
    }
}
