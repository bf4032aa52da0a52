//! The lab's `backlash` contact law (src/effects/backlash.rs) holds the second generator's
//! Hertz contact with Hunt–Crossley damping (tests/common/rig.rs, written independently;
//! SYNTHETIC campaign `backlash_hertz`) exactly, at n_bl = 1.5, ζ = 0 and
//! k_bl = k_h·P_REF^0.5: the refit's misfit on that campaign is then not the law's.
#[path = "common/rig.rs"]
mod rig;

use inerter_lab::effects::backlash::{contact, P_REF};

#[test]
fn the_lab_law_holds_the_rigs_hertz_hunt_crossley_contact() {
    let (delta, k_h, alpha) = (2e-4, 2e10, 10.0);
    let p = [delta, k_h * P_REF.sqrt(), 0.0, 1.5, alpha];
    let half = 0.5 * delta;
    for i in 0..=300 {
        let e = -4e-4 + 8e-4 * i as f64 / 300.0;
        for ed in [-0.5, -0.12, -0.05, -1e-3, 0.0, 2e-3, 0.08, 0.3] {
            let rig = if e > half {
                rig::hertz_hunt_crossley(e - half, ed, k_h, alpha)
            } else if e < -half {
                -rig::hertz_hunt_crossley(-half - e, -ed, k_h, alpha)
            } else {
                0.0
            };
            let lab = contact(&p, e, ed, 370.4).0;
            assert!((lab - rig).abs() <= 1e-9 * rig.abs().max(1.0), "e {e:e} ė {ed}: lab {lab}, rig {rig}");
        }
    }
}
