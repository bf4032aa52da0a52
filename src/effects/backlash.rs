//! `backlash`: free play of total width δ in the connection; in contact a stiff spring k_bl
//! with damping 2·ζ·sqrt(k_bl·b), the damping ratio ζ fitted (a rod end's rubber or a metal
//! seat damp very differently), the damper bounded by the spring force so the contact force
//! starts at 0 on impact and never pulls (continuous, as in Hunt & Crossley 1975). Replaces
//! `series_stiffness`.
use super::{Channel, Ctx, Effect, EffectInfo, Kinematics, Law, ParamSpec};

pub struct Backlash;

static INFO: EffectInfo = EffectInfo {
    id: "backlash",
    title: "Backlash (free play in the mounts)",
    params: &[
        ParamSpec { name: "delta", unit: "m", description: "total free play δ", lower: 0.0, upper: 5.0e-3 },
        ParamSpec { name: "k_bl", unit: "N/m", description: "contact stiffness", lower: 1.0e5, upper: 1.0e10 },
        ParamSpec { name: "zeta_bl", unit: "", description: "damping ratio of the contact (against b)", lower: 0.0, upper: 2.0 },
    ],
    explanation: "A worn rod-end bearing or a loose mount lets the actuator travel a gap δ before it pushes the device. \
        While the gap is open no force is transmitted; the inertance coasts on and is braked only by its own friction \
        and damping, then the gap closes with a knock. The contact's stiffness and damping are fitted. The effect is \
        largest where the force reverses quickly.",
    fingerprint: "A flat step (force near zero) at each force reversal, followed by a spike or ringing when contact is \
        made again; the force–displacement loop is cut by a horizontal band of width δ.",
    reference: "Wang & Su, Vehicle System Dynamics 46 (2008) 575 (backlash in ball-screw inerters); Hunt & Crossley, \
        J. Appl. Mech. 42 (1975) 440; Nordin & Gutman, Automatica 38 (2002) 1633.",
    replaces: Some("series_stiffness"),
    candidate: true,
};

impl Effect for Backlash {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn law(&self) -> Law {
        Law::Link
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.0, 1.0e8, 0.2]
    }
    fn force(&self, _p: &[f64], _k: &Kinematics, _cx: &Ctx) -> f64 {
        0.0
    }
    fn connection(&self, p: &[f64], e: f64, ed: f64, mass: f64) -> (f64, f64, f64) {
        contact(p, e, ed, mass)
    }
    fn evidence(&self, p: &[f64], ev: &super::EvidenceCtx) -> Option<String> {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        let amps: Vec<f64> = ev.tests.iter().map(|s| s.f.iter().fold(0.0f64, |m, v| m.max(v.abs()))).collect();
        let (near, far) = ev.split_residual(|k, i| ev.tests[k].f[i].abs() < 0.1 * amps[k]);
        Some(format!(
            "Where the force passes through zero the current model misses by {near:.0} N on average, against {far:.0} N elsewhere: \
             {}. The fit finds a free play δ = {:.3} mm with contact stiffness {:.2e} N/m.",
            if near > far {
                "consistent with the force dropping out while a gap is crossed"
            } else {
                "the misfit is not concentrated there, as a gap being crossed would make it"
            },
            1e3 * get("delta"),
            get("k_bl")
        ))
    }
    fn car_term(&self, _p: &[f64]) -> super::CarTerm {
        super::CarTerm::Unsupported("free play between strut and device, which eq. 20's inerter node does not have".into())
    }
    /// No gap (δ < 1 µm): the contact is a spring in series with the device.
    fn same_law_as(&self, p: &[f64]) -> Option<(&'static str, &'static str)> {
        (p[0] < 1e-6).then_some((
            "series_stiffness",
            "backlash fitted with no gap is a spring in series with the device: series stiffness and a gap-free contact are the same law",
        ))
    }
}

/// Force through the gap at deflection e and rate ė, with ∂F/∂e and ∂F/∂ė (`mass`: b).
pub fn contact(p: &[f64], e: f64, ed: f64, mass: f64) -> (f64, f64, f64) {
    let half = 0.5 * p[0];
    let k = p[1];
    let c = 2.0 * p[2] * (k * mass.max(1.0)).sqrt();
    // Penetration s·pen ≥ 0 on either side; the damper may neither pull nor exceed the
    // spring (|c·ṗ| ≤ k·pen), so the contact force starts at 0 on impact instead of jumping.
    let (pen, s) = if e > half {
        (e - half, 1.0)
    } else if e < -half {
        (-half - e, -1.0)
    } else {
        return (0.0, 0.0, 0.0);
    };
    let (fs, fd) = (k * pen, c * s * ed);
    if fd > fs {
        (s * 2.0 * fs, 2.0 * k, 0.0)
    } else if fd < -fs {
        (0.0, 0.0, 0.0)
    } else {
        (s * (fs + fd), k, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One impact of the mass b at speed v0 on the contact (no gap): the rebound speed falls
    /// as ζ grows; with light damping it follows the Kelvin–Voigt restitution
    /// e = exp(−ζπ/sqrt(1 − ζ²)) (the bound |c·ṗ| ≤ k·p acts only at the ends of the contact).
    #[test]
    fn restitution_falls_with_damping_and_matches_kelvin_voigt_when_light() {
        let m = 370.0;
        let restitution = |zeta: f64| {
            let p = [0.0, 1e8, zeta];
            let (mut x, mut v) = (0.0f64, 0.1f64);
            let h = 1e-7;
            for _ in 0..2_000_000 {
                let f = contact(&p, x, v, m).0;
                v -= f / m * h;
                x += v * h;
                if x < 0.0 {
                    return -v / 0.1;
                }
            }
            0.0
        };
        let light = restitution(0.02);
        let kv = (-0.02 * std::f64::consts::PI / (1.0f64 - 0.0004).sqrt()).exp();
        assert!((light - kv).abs() < 0.03, "ζ = 0.02: {light} vs Kelvin–Voigt {kv}");
        let (e1, e2, e3) = (restitution(0.05), restitution(0.2), restitution(0.6));
        assert!(e1 > e2 && e2 > e3 && e3 >= 0.0, "{e1} {e2} {e3}");
    }

    #[test]
    fn no_force_in_the_gap_and_continuous_at_contact() {
        let p = [2e-4, 1e8, 0.3];
        assert_eq!(contact(&p, 0.5e-4, 0.3, 370.0).0, 0.0);
        assert!(contact(&p, 1.0e-4 + 1e-12, 0.3, 370.0).0.abs() < 1e-2, "no jump at impact");
        assert!(contact(&p, -1.5e-4, 0.0, 370.0).0 < 0.0, "pushes back on either side");
    }
}
