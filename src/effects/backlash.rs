//! `backlash`: free play of total width δ in the connection; in contact a Hunt–Crossley law
//! F = k_bl·p0·(p/p0)^n·(1 + α·ṗ) on the penetration p beyond the gap (p0 = [`REFERENCE_PENETRATION`],
//! so k_bl is a stiffness in N/m at p0; n = 1 a linear spring, 1.5 a Hertzian contact), never
//! pulling (the force is clipped at 0 when the rebound would make it negative). The damping
//! vanishes with the penetration, so the force is continuous at impact (Hunt & Crossley 1975).
//! Replaces `series_stiffness`.
use super::{Channel, Ctx, Effect, EffectInfo, Kinematics, Law, ParamSpec};

pub struct Backlash;

/// Reference penetration of the contact stiffness, m.
pub const REFERENCE_PENETRATION: f64 = 1.0e-4;

static INFO: EffectInfo = EffectInfo {
    id: "backlash",
    title: "Backlash (free play in the mounts)",
    params: &[
        ParamSpec { name: "delta", unit: "m", description: "total free play δ", lower: 0.0, upper: 5.0e-3 },
        ParamSpec { name: "k_bl", unit: "N/m", description: "contact stiffness at 0.1 mm penetration", lower: 1.0e5, upper: 1.0e11 },
        ParamSpec { name: "n_bl", unit: "", description: "contact exponent (1 linear, 1.5 Hertz)", lower: 1.0, upper: 2.5 },
        ParamSpec { name: "alpha_bl", unit: "s/m", description: "Hunt–Crossley damping α", lower: 0.0, upper: 200.0 },
    ],
    explanation: "A worn rod-end bearing or a loose mount lets the actuator travel a gap δ before it pushes the device. \
        While the gap is open no force is transmitted; the inertance coasts on and is braked only by its own friction \
        and damping, then the gap closes with a knock. The contact is a stiff spring whose exponent and damping are fitted \
        (Hunt–Crossley: the energy lost per impact grows with the impact speed). The effect is largest where the force \
        reverses quickly.",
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
        vec![0.0, 1.0e8, 1.0, 1.0]
    }
    fn force(&self, _p: &[f64], _k: &Kinematics, _cx: &Ctx) -> f64 {
        0.0
    }
    fn connection(&self, p: &[f64], e: f64, ed: f64, _mass: f64) -> (f64, f64, f64) {
        contact(p, e, ed)
    }
}

/// Force through the gap at deflection e and rate ė, with ∂F/∂e and ∂F/∂ė.
pub fn contact(p: &[f64], e: f64, ed: f64) -> (f64, f64, f64) {
    let (half, k, n, alpha) = (0.5 * p[0], p[1], p[2], p[3]);
    let (pen, s) = if e > half {
        (e - half, 1.0)
    } else if e < -half {
        (-half - e, -1.0)
    } else {
        return (0.0, 0.0, 0.0);
    };
    let p0 = REFERENCE_PENETRATION;
    let spring = k * p0 * (pen / p0).powf(n);
    let dspring = k * n * (pen / p0).powf(n - 1.0);
    let rate = s * ed; // penetration rate
    let damp = 1.0 + alpha * rate;
    if damp <= 0.0 {
        return (0.0, 0.0, 0.0); // rebounding faster than the contact can follow: no pull
    }
    (s * spring * damp, dspring * damp, spring * alpha)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One impact of a mass m at speed v0 on the contact (no gap): the coefficient of
    /// restitution of Hunt–Crossley with n = 1.5 is e ≈ 1 − (2/3)·α·v0 for small α·v0
    /// (Hunt & Crossley 1975; Marhefka & Orin 1999), independent of the stiffness.
    #[test]
    fn restitution_follows_hunt_crossley() {
        let m = 370.0;
        for (alpha, v0) in [(0.2, 0.1), (1.0, 0.05)] {
            let p = [0.0, 1e8, 1.5, alpha];
            let (mut x, mut v) = (0.0f64, v0);
            let h = 1e-7;
            let mut out = 0.0;
            for _ in 0..4_000_000 {
                // e = x: the mass pushes into the contact while x > 0.
                let f = contact(&p, x, v).0;
                let a = -f / m;
                v += a * h;
                x += v * h;
                if x < 0.0 {
                    out = -v;
                    break;
                }
            }
            let e = out / v0;
            let want = 1.0 - 2.0 / 3.0 * alpha * v0;
            assert!((e - want).abs() < 0.01, "α {alpha} v0 {v0}: restitution {e} vs {want}");
        }
    }

    #[test]
    fn no_force_in_the_gap_and_continuous_at_contact() {
        let p = [2e-4, 1e8, 1.5, 5.0];
        assert_eq!(contact(&p, 0.5e-4, 0.3).0, 0.0);
        assert!(contact(&p, 1.0e-4 + 1e-12, 0.3).0.abs() < 1e-3, "no jump at impact");
        let (f, fe, fed) = contact(&p, 1.5e-4, 0.01);
        let d = 1e-10;
        assert!((contact(&p, 1.5e-4 + d, 0.01).0 - f - fe * d).abs() < 1e-6 * f.abs());
        assert!((contact(&p, 1.5e-4, 0.01 + 1e-6).0 - f - fed * 1e-6).abs() < 1e-6 * f.abs());
        assert!(contact(&p, -1.5e-4, 0.0).0 < 0.0, "pushes back on either side");
    }
}
