//! `series_stiffness`: a spring ks parallel a damper cs between the actuator and the device, and
//! parallel to both a Maxwell arm (spring km in series with a damper km·τ_m): with e = x − y,
//! F = ks·e + cs·ė + km·q, q̇ = ė − q/τ_m (q the arm spring's deflection), the device terminal y
//! obeying the device law (eq. 14). km = 0 (the prior) is SPEC's Kelvin–Voigt link,
//! F = ks·(x − y) + cs·(ẋ − ẏ); km > 0 a standard linear solid (Zener), whose complex
//! stiffness is ks + iω·cs + km·iωτ_m/(1 + iωτ_m): an elastomer mount or a hose whose damping
//! relaxes with frequency.
use super::{CarTerm, Channel, Effect, EffectInfo, EvidenceCtx, Law, LinkLaw, ParamSpec, OIL_BULK_MODULUS};

pub struct SeriesStiffness;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "series_stiffness";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Series stiffness (oil compressibility, hose and mount compliance)",
    params: &[
        ParamSpec { name: "ks", unit: "N/m", description: "series stiffness", lower: 1.0e4, upper: 1.0e10 },
        ParamSpec { name: "cs", unit: "N·s/m", description: "damping parallel to the series spring", lower: 0.0, upper: 1.0e6 },
        ParamSpec {
            name: "km",
            unit: "N/m",
            description: "spring of the Maxwell arm parallel to the series spring",
            lower: 0.0,
            upper: 1.0e10,
        },
        ParamSpec {
            name: "tau_m",
            unit: "s",
            description: "relaxation time of the Maxwell arm (its damper km·τ_m)",
            lower: 1.0e-3,
            upper: 0.5,
        },
    ],
    explanation: "Oil is not incompressible (bulk modulus ≈ 1.5 GPa, less with entrained air), and the mounts, rod \
        ends and load cell give a little. This compliance sits in series with the inertance: the device and the spring \
        form a resonator, so the apparent inertance grows with frequency, b_eq ≈ b/(1 − b·ω²/ks), and above \
        ω = sqrt(ks/b) the device would look like a spring. The prior is the oil column's stiffness K·S1²/(S2·l). \
        An elastomer mount or a hose may add a Maxwell arm (spring km relaxing through a damper over τ_m, a standard \
        linear solid): stiffer and lossier near ω = 1/τ_m; the prior has none (km = 0).",
    fingerprint: "The inertance read from each sine test rises with frequency; the force–displacement line of the fast \
        tests rotates further than b·ω² predicts and friction corners get rounded (the spring winds up before the seal slips).",
    reference: "Swift et al., Int. J. Control 86 (2013) 2035 (fluid inerter compliance); Wang & Su, Vehicle System \
        Dynamics 46 (2008) 575 (elastic effects in inerters).",
    replaces: None,
    candidate: true,
};

impl Effect for SeriesStiffness {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, ch: &Channel) -> Vec<f64> {
        let d = &ch.derived;
        vec![OIL_BULK_MODULUS * d.s1 * d.s1 / (d.s2 * d.channel_length), 0.0, 0.0, 0.01]
    }
    fn law(&self) -> Law<'_> {
        Law::Link(self)
    }
    fn evidence(&self, p: &[f64], ev: &EvidenceCtx) -> Option<String> {
        let ks = p[0];
        Some(
            match ev.trend {
                Some((l, h)) => {
                    let b = ev.param("b");
                    format!(
                    "Harmonic balance reads the inertance as {:.0} kg at {:.1} Hz but {:.0} kg at {:.1} Hz, while the current model gives {:.0} → {:.0} kg: \
                     consistent with a spring ks = {ks:.3e} N/m in series with b, which makes the apparent inertance b/(1 − b·ω²/ks) rise with frequency (resonance near {:.0} Hz).",
                    l.b_measured,
                    l.freq,
                    h.b_measured,
                    h.freq,
                    l.b_model,
                    h.b_model,
                    (ks / b.max(1e-9)).sqrt() / (2.0 * std::f64::consts::PI)
                )
                }
                None => format!("The fit finds a series stiffness ks = {ks:.3e} N/m."),
            } + &arm(p),
        )
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("a spring in series with b between strut and device, which eq. 20's inerter node does not have".into())
    }
}

impl LinkLaw for SeriesStiffness {
    fn connection(&self, p: &[f64], e: f64, ed: f64, _mass: f64) -> (f64, f64, f64) {
        (p[0] * e + p[1] * ed, p[0], p[1])
    }
    /// The Maxwell arm (km, τ_m), also at km = 0: its deflection is then integrated but adds
    /// no force (0·q: the Kelvin–Voigt link's force, bit for bit), and the force's derivative
    /// in km there is the arm's own q (relaxing over τ_m), as the one-sided limit km → 0⁺ is.
    /// Older parameter lists [ks, cs] have none.
    fn maxwell_arm(&self, p: &[f64]) -> Option<(f64, f64)> {
        match p {
            [_, _, km, tau, ..] => Some((*km, *tau)),
            _ => None,
        }
    }
}

/// The evidence's words for a fitted Maxwell arm (empty without one).
fn arm(p: &[f64]) -> String {
    match SeriesStiffness.maxwell_arm(p).filter(|(km, _)| *km > 0.0) {
        Some((km, tau)) => format!(
            " With it a Maxwell arm km = {km:.3e} N/m relaxing over τ_m = {:.2} ms (a standard linear solid: the link is stiffer by up to km and most lossy near {:.0} Hz).",
            1e3 * tau,
            1.0 / (2.0 * std::f64::consts::PI * tau)
        ),
        None => String::new(),
    }
}
