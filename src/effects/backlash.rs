//! `backlash`: free play of total width δ in the connection; in contact a stiff spring k_bl
//! with damping 2·ζ·sqrt(k_bl·b), ζ = [`CONTACT_DAMPING_RATIO`], bounded by the spring force
//! (no force jump at impact). Replaces `series_stiffness`.
use super::{Channel, Ctx, Effect, EffectInfo, Kinematics, ParamSpec, Law};

pub struct Backlash;

/// Damping ratio of the contact (against the inertance b).
pub const CONTACT_DAMPING_RATIO: f64 = 0.2;

static INFO: EffectInfo = EffectInfo {
    id: "backlash",
    title: "Backlash (free play in the mounts)",
    params: &[
        ParamSpec { name: "delta", unit: "m", description: "total free play δ", lower: 0.0, upper: 5.0e-3 },
        ParamSpec { name: "k_bl", unit: "N/m", description: "contact stiffness", lower: 1.0e5, upper: 1.0e10 },
    ],
    explanation: "A worn rod-end bearing or a loose mount lets the actuator travel a gap δ before it pushes the device. \
        While the gap is open no force is transmitted; the inertance coasts on and is braked only by its own friction \
        and damping, then the gap closes with a knock. The effect is largest where the force reverses quickly.",
    fingerprint: "A flat step (force near zero) at each force reversal, followed by a spike or ringing when contact is \
        made again; the force–displacement loop is cut by a horizontal band of width δ.",
    reference: "Wang & Su, Vehicle System Dynamics 46 (2008) 575 (backlash in ball-screw inerters); Nordin & Gutman, \
        Automatica 38 (2002) 1633.",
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
        vec![0.0, 1.0e8]
    }
    fn force(&self, _p: &[f64], _k: &Kinematics, _cx: &Ctx) -> f64 {
        0.0
    }
    fn connection(&self, p: &[f64], e: f64, ed: f64, mass: f64) -> (f64, f64, f64) {
        let half = 0.5 * p[0];
        let k = p[1];
        let c = 2.0 * CONTACT_DAMPING_RATIO * (k * mass.max(1.0)).sqrt();
        // Penetration s·pen ≥ 0 on either side; the damper may neither pull nor exceed the
        // spring (|c·ṗ| ≤ k·pen), so the contact force starts at 0 on impact (continuous, as in
        // Hunt & Crossley 1975) instead of jumping by c·ṗ.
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
}
