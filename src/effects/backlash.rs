//! `backlash`: free play of total width δ in the connection; in contact a spring of
//! stiffness law k_bl·P_REF·(pen/P_REF)^n_bl (n_bl = 1: the stiff linear spring of SPEC, the
//! prior; n_bl = 1.5: Hertz's law for steel bodies in point contact), damped two ways: a
//! damper 2·ζ·sqrt(k_bl·b)·ṗen bounded by the spring force (ζ fitted: a rod end's rubber or a
//! metal seat damp very differently), and Hunt & Crossley's (1975) spring force times
//! (1 + α·ṗen), the literature's form for impacts between metal parts (restitution
//! e ≈ 1 − (2/3)·α·v_impact). Either way the contact force starts at 0 on impact and never
//! pulls. The prior (n_bl = 1, α_bl = 0) is the linear spring–damper exactly. Replaces
//! `series_stiffness`.
use super::{Channel, Effect, EffectInfo, Law, LinkLaw, ParamSpec};

pub struct Backlash;

/// The effect's stable id (the contract's effect table); named only here.
pub const ID: &str = "backlash";

static INFO: EffectInfo = EffectInfo {
    id: ID,
    title: "Backlash (free play in the mounts)",
    params: &[
        ParamSpec { name: "delta", unit: "m", description: "total free play δ", lower: 0.0, upper: 5.0e-3 },
        ParamSpec { name: "k_bl", unit: "N/m", description: "contact stiffness", lower: 1.0e5, upper: 1.0e10 },
        ParamSpec { name: "zeta_bl", unit: "", description: "damping ratio of the contact (against b)", lower: 0.0, upper: 2.0 },
        ParamSpec {
            name: "n_bl",
            unit: "",
            description: "exponent of the contact's stiffness law (1 linear, 1.5 Hertz)",
            lower: 1.0,
            upper: 2.0,
        },
        ParamSpec { name: "alpha_bl", unit: "s/m", description: "Hunt–Crossley damping of the contact", lower: 0.0, upper: 100.0 },
    ],
    explanation: "A worn rod-end bearing or a loose mount lets the actuator travel a gap δ before it pushes the device. \
        While the gap is open no force is transmitted; the inertance coasts on and is braked only by its own friction \
        and damping, then the gap closes with a knock. The contact's stiffness, the exponent of its stiffness law \
        (1 for a spring, 1.5 for two steel surfaces meeting at a point, Hertz) and its damping are fitted. The effect \
        is largest where the force reverses quickly.",
    fingerprint: "A flat step (force near zero) at each force reversal, followed by a spike or ringing when contact is \
        made again; the force–displacement loop is cut by a horizontal band of width δ.",
    reference: "Wang & Su, Vehicle System Dynamics 46 (2008) 575 (backlash in ball-screw inerters); Hunt & Crossley, \
        J. Appl. Mech. 42 (1975) 440; Nordin & Gutman, Automatica 38 (2002) 1633.",
    replaces: Some(super::series_stiffness::ID),
    candidate: true,
};

impl Effect for Backlash {
    fn info(&self) -> &EffectInfo {
        &INFO
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        vec![0.0, 1.0e8, 0.2, 1.0, 0.0]
    }
    fn law(&self) -> Law<'_> {
        Law::Link(self)
    }
    fn evidence(&self, p: &[f64], ev: &super::EvidenceCtx) -> Option<String> {
        let get = |n: &str| super::evidence::own(&INFO, p, n);
        let amps: Vec<f64> = ev.tests.iter().map(|s| s.f.iter().fold(0.0f64, |m, v| m.max(v.abs()))).collect();
        let (near, far) = ev.split_residual(|k, i| ev.tests[k].f[i].abs() < 0.1 * amps[k]);
        Some(format!(
            "Where the force passes through zero the current model misses by {near:.0} N on average, against {far:.0} N elsewhere: \
             {}. The fit finds a free play δ = {:.3} mm with contact stiffness {:.2e} N/m at {:.0} µm, stiffness-law exponent {:.2}{}.",
            if near > far {
                "consistent with the force dropping out while a gap is crossed"
            } else {
                "the misfit is not concentrated there, as a gap being crossed would make it"
            },
            1e3 * get("delta"),
            get("k_bl"),
            1e6 * P_REF,
            get("n_bl"),
            if get("alpha_bl") > 0.0 {
                format!(
                    " and Hunt–Crossley damping α = {:.2} s/m (restitution ≈ {:.2} at 0.1 m/s)",
                    get("alpha_bl"),
                    restitution_hc(get("alpha_bl"), 0.1)
                )
            } else {
                String::new()
            }
        ))
    }
    fn car_term(&self, _p: &[f64]) -> super::CarTerm {
        super::CarTerm::Unsupported("free play between strut and device, which eq. 20's inerter node does not have".into())
    }
    /// No gap (δ < 1 µm) and a linear spring (n_bl within 1 % of 1: the force at 10× P_REF
    /// off by < 2.3 %; α_bl < 0.1 s/m: restitution at 0.1 m/s changed by < 1 %): the contact is
    /// a spring in series with the device. A gap-free Hertz contact stiffens with load, which
    /// series_stiffness does not.
    fn same_law_as(&self, p: &[f64]) -> Option<(&'static str, &'static str)> {
        (p[0] < 1e-6 && p[3] < 1.01 && p[4] < 0.1).then_some((
            super::series_stiffness::ID,
            "backlash fitted with no gap is a spring in series with the device: series stiffness and a gap-free contact are the same law",
        ))
    }
}

impl LinkLaw for Backlash {
    fn connection(&self, p: &[f64], e: f64, ed: f64, mass: f64) -> (f64, f64, f64) {
        contact(p, e, ed, mass)
    }
}

/// Penetration at which `k_bl` is the contact's secant stiffness, m: near the middle (in log)
/// of the 5–200 µm that 0.5–20 kN press into contacts of 1e8 N/m (the prior) or into Hertz
/// contacts of steel, so that k_bl and n_bl change the law at different loads and do not
/// trade against each other along a valley.
pub const P_REF: f64 = 3.0e-5;

/// Force through the gap at deflection e and rate ė, with ∂F/∂e and ∂F/∂ė (`mass`: b).
/// p = [δ, k_bl, ζ, n_bl, α_bl]; the first three alone (older parameter lists) give n = 1, α = 0.
pub fn contact(p: &[f64], e: f64, ed: f64, mass: f64) -> (f64, f64, f64) {
    let half = 0.5 * p[0];
    // Penetration pen ≥ 0 on side s, its rate ṗ = s·ė; F = s·F_pen, and the derivatives of F
    // in (e, ė) equal those of F_pen in (pen, ṗ). Inside the gap nothing else is computed (the
    // link integrator asks there most of the time).
    let (pen, s) = if e > half {
        (e - half, 1.0)
    } else if e < -half {
        (-half - e, -1.0)
    } else {
        return (0.0, 0.0, 0.0);
    };
    let k = p[1];
    let c = 2.0 * p[2] * (k * crate::numerics::max(mass, 1.0)).sqrt();
    let n = p.get(3).copied().unwrap_or(1.0);
    let alpha = p.get(4).copied().unwrap_or(0.0);
    let pd = s * ed;
    // Spring k·P_REF·(pen/P_REF)^n and its slope (n = 1 exactly linear).
    let (fs, ks) = if n == 1.0 {
        (k * pen, k)
    } else {
        // pow_fast: wasm's software powf took 6 % of a diagnosis there (within 1e-13 of it).
        let r = crate::numerics::pow_fast(pen / P_REF, n - 1.0);
        (k * pen * r, n * k * r)
    };
    // Hunt–Crossley fs·(1 + α·ṗ); the bounded damper |c·ṗ| ≤ fs, so the contact force starts at
    // 0 on impact instead of jumping; the sum never pulls.
    let hc = 1.0 + alpha * pd;
    let fd = c * pd;
    let (f, fp, fpd) = if fd > fs {
        (fs * hc + fs, ks * hc + ks, fs * alpha)
    } else if fd < -fs {
        (fs * hc - fs, ks * hc - ks, fs * alpha)
    } else {
        (fs * hc + fd, ks * hc, fs * alpha + c)
    };
    if f <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    (s * f, fp, fpd)
}

/// Coefficient of restitution of a Hunt–Crossley contact (any exponent n, any stiffness) hit
/// at speed v: the rebound speed w solves α·v − ln(1 + α·v) = −α·w − ln(1 − α·w) (from
/// m·ṗ·dṗ/(1 + α·ṗ) = −k·pen^n·dpen over the approach and the rebound); e = w/v, ≈ 1 − (2/3)·α·v.
pub fn restitution_hc(alpha: f64, v: f64) -> f64 {
    let a = alpha * v;
    if a <= 0.0 {
        return 1.0;
    }
    let lhs = a - a.ln_1p();
    // −u − ln(1 − u) rises from 0 (u = 0) to ∞ (u → 1): bisection.
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..100 {
        let u = 0.5 * (lo + hi);
        if -u - (-u).ln_1p() < lhs {
            lo = u;
        } else {
            hi = u;
        }
    }
    0.5 * (lo + hi) / a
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

    /// One impact of the mass m at speed v0 into the contact (no gap), integrated by RK4 with a
    /// step far below the contact time: (rebound speed, contact duration).
    fn impact(p: &[f64], m: f64, v0: f64) -> (f64, f64) {
        let (mut x, mut v, mut t) = (0.0f64, v0, 0.0);
        let h = 2e-8;
        let acc = |x: f64, v: f64| -contact(p, x, v, m).0 / m;
        loop {
            let (k1x, k1v) = (v, acc(x, v));
            let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
            let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
            let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
            let xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            let vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            if xn < 0.0 {
                // Exit between the steps, linearly.
                return (-vn, t + h * x / (x - xn));
            }
            (x, v, t) = (xn, vn, t + h);
            assert!(t < 1.0, "no rebound");
        }
    }

    /// The prior (n = 1, α = 0) is SPEC's linear spring–damper exactly, as written before the
    /// exponent and Hunt–Crossley damping were added, with the same derivatives.
    #[test]
    fn the_prior_is_the_linear_spring_damper() {
        let m = 370.0f64;
        let prior = Backlash.prior(&Channel::default());
        assert_eq!(&prior[3..], &[1.0, 0.0]);
        for (delta, k, zeta) in [(2e-4, 1e8f64, 0.3), (0.0, 3e7, 0.05), (1e-3, 5e9, 1.5)] {
            let c = 2.0 * zeta * (k * m).sqrt();
            for i in 0..400 {
                let e = -2e-3 + 1e-5 * i as f64;
                for ed in [-0.3, -0.01, 0.0, 0.02, 0.5] {
                    let (pen, s) = if e > 0.5 * delta {
                        (e - 0.5 * delta, 1.0)
                    } else if e < -0.5 * delta {
                        (-0.5 * delta - e, -1.0)
                    } else {
                        (0.0, 0.0)
                    };
                    let (fs, fd) = (k * pen, c * s * ed);
                    let want = if s == 0.0 || fd < -fs {
                        (0.0, 0.0, 0.0)
                    } else if fd > fs {
                        (s * 2.0 * fs, 2.0 * k, 0.0)
                    } else {
                        (s * (fs + fd), k, c)
                    };
                    let got = contact(&[delta, k, zeta, 1.0, 0.0], e, ed, m);
                    assert_eq!(got, want, "e {e} ė {ed}");
                }
            }
        }
    }

    /// ∂F/∂e and ∂F/∂ė against central differences (away from the kinks), Hertz and Hunt–Crossley on.
    #[test]
    fn derivatives_match_differences() {
        let p = [2e-4, 1e8, 0.1, 1.5, 8.0];
        for (e, ed) in [(1.5e-4, 0.01), (-1.3e-4, 0.05), (1.2e-4, -0.02), (3e-4, 0.2), (-4e-4, -0.3)] {
            let (_, fe, fed) = contact(&p, e, ed, 370.0);
            let (he, hd) = (1e-10, 1e-7);
            let ne = (contact(&p, e + he, ed, 370.0).0 - contact(&p, e - he, ed, 370.0).0) / (2.0 * he);
            let nd = (contact(&p, e, ed + hd, 370.0).0 - contact(&p, e, ed - hd, 370.0).0) / (2.0 * hd);
            assert!((fe - ne).abs() <= 1e-5 * fe.abs().max(1.0), "e {e} ė {ed}: ∂F/∂e {fe} vs {ne}");
            assert!((fed - nd).abs() <= 1e-5 * fed.abs().max(1.0), "e {e} ė {ed}: ∂F/∂ė {fed} vs {nd}");
        }
    }

    /// Hunt & Crossley (1975): with damping fs·(1 + α·ṗen) alone the rebound speed obeys the
    /// energy relation α·v − ln(1 + α·v) = −α·w − ln(1 − α·w), whatever the exponent and the
    /// stiffness, so e ≈ 1 − (2/3)·α·v for small α·v (the literature's reference).
    #[test]
    fn hunt_crossley_restitution() {
        let m = 370.4;
        for (n, k) in [(1.0, 1e8), (1.5, 1e8), (1.5, 4e8), (2.0, 3e7)] {
            for (alpha, v) in [(1.0, 0.05), (10.0, 0.01), (10.0, 0.1), (3.0, 0.3)] {
                let (w, _) = impact(&[0.0, k, 0.0, n, alpha], m, v);
                let e = w / v;
                let want = restitution_hc(alpha, v);
                assert!((e - want).abs() < 2e-3, "n {n} k {k:e} α {alpha} v {v}: e {e}, energy relation {want}");
                if alpha * v <= 0.1 {
                    assert!((e - (1.0 - 2.0 / 3.0 * alpha * v)).abs() < 0.01, "n {n} α {alpha} v {v}: e {e}");
                }
            }
        }
        // The relation's own small-α·v limit.
        assert!((restitution_hc(0.1, 0.1) - (1.0 - 2.0 / 3.0 * 0.01)).abs() < 1e-4);
    }

    /// Hertz's impact (n = 1.5, no damping): elastic (e = 1), with contact time
    /// 2.9432·p_max/v and p_max = (5·m·v²/(4·k_h))^(2/5), k_h = k_bl·P_REF^(−1/2) (Johnson,
    /// Contact Mechanics, 1985, §11.4); a linear spring (n = 1) lasts π·sqrt(m/k) at any speed.
    #[test]
    fn hertz_impact_duration() {
        let m = 370.4;
        for (k, v) in [(1e8, 0.1), (1e8, 0.01), (5e8, 0.3)] {
            let (w, tc) = impact(&[0.0, k, 0.0, 1.5, 0.0], m, v);
            let k_h = k * P_REF.powf(-0.5);
            let p_max = (5.0 * m * v * v / (4.0 * k_h)).powf(0.4);
            let want = 2.9432 * p_max / v;
            assert!((w / v - 1.0).abs() < 1e-4, "k {k:e} v {v}: e = {}", w / v);
            assert!((tc / want - 1.0).abs() < 2e-3, "k {k:e} v {v}: contact {tc:e} s, Hertz {want:e} s");
            let (_, tl) = impact(&[0.0, k, 0.0, 1.0, 0.0], m, v);
            let pi = std::f64::consts::PI * (m / k).sqrt();
            assert!((tl / pi - 1.0).abs() < 1e-3, "linear: {tl:e} vs {pi:e}");
        }
    }
}
