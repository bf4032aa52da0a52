//! `series_stiffness`: a spring ks parallel a damper cs between the actuator and the device:
//! F = ks·(x − y) + cs·(ẋ − ẏ), the device terminal y obeying the device law (eq. 14).
use super::{CarTerm, Channel, Ctx, Effect, EffectInfo, EvidenceCtx, Kinematics, Law, ParamSpec, OIL_BULK_MODULUS};

pub struct SeriesStiffness;

static INFO: EffectInfo = EffectInfo {
    id: "series_stiffness",
    title: "Series stiffness (oil compressibility, hose and mount compliance)",
    params: &[
        ParamSpec { name: "ks", unit: "N/m", description: "series stiffness", lower: 1.0e4, upper: 1.0e10 },
        ParamSpec { name: "cs", unit: "N·s/m", description: "damping parallel to the series spring", lower: 0.0, upper: 1.0e6 },
    ],
    explanation: "Oil is not incompressible (bulk modulus ≈ 1.5 GPa, less with entrained air), and the mounts, rod \
        ends and load cell give a little. This compliance sits in series with the inertance: the device and the spring \
        form a resonator, so the apparent inertance grows with frequency, b_eq ≈ b/(1 − b·ω²/ks), and above \
        ω = sqrt(ks/b) the device would look like a spring. The prior is the oil column's stiffness K·S1²/(S2·l).",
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
    fn law(&self) -> Law {
        Law::Link
    }
    fn prior(&self, ch: &Channel) -> Vec<f64> {
        let d = &ch.derived;
        vec![OIL_BULK_MODULUS * d.s1 * d.s1 / (d.s2 * d.channel_length), 0.0]
    }
    fn force(&self, _p: &[f64], _k: &Kinematics, _cx: &Ctx) -> f64 {
        0.0
    }
    fn connection(&self, p: &[f64], e: f64, ed: f64, _mass: f64) -> (f64, f64, f64) {
        (p[0] * e + p[1] * ed, p[0], p[1])
    }
    fn evidence(&self, p: &[f64], ev: &EvidenceCtx) -> Option<String> {
        let ks = p[0];
        Some(match ev.trend {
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
        })
    }
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("a spring in series with b between strut and device, which eq. 20's inerter node does not have".into())
    }
}
