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

/// The lab's link integrator (src/effects/mod.rs, implicit BDF2 sub-stepped near events)
/// against the rig's RK4 at 40 steps per sample, on the exact law: a Zener series compliance
/// (`series_stiffness` with its Maxwell arm at the rig's ks, km, τ = cm/km), the rig's friction
/// smoothing set to the lab's so that only the integrators differ. SYNTHETIC, noise-free force
/// against the lab's prediction from the noisy displacement (1 µm) through the fit's own
/// preparation (derivatives, run-in). The 12 and 15 Hz tests are left out: the rig records them
/// 0.25 s after starting from rest, before its link ringing has died out (measured 6 and 21 N
/// rms there, 0.6–2.4 N on the others).
#[test]
fn the_lab_integrator_follows_the_rigs_zener_link() {
    use inerter_lab::effects::Model;
    use inerter_lab::identify::{fit, measurement::Measurement, Campaign};
    let mut laws = rig::Laws::paper();
    laws.seed = 16;
    laws.sign_speed = inerter_lab::effects::FRICTION_SMOOTHING_SPEED;
    laws.connection = rig::Connection::Zener { ks: 2e7, km: 6e6, cm: 1.8e4 };
    let tests: Vec<rig::SineTest> = rig::short_protocol().into_iter().filter(|t| t.freq <= 8.0).collect();
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(laws.seed);
    let recs: Vec<_> = tests.iter().map(|t| rig::simulate_test(&laws, t, 0.0, 1.0, &mut rng)).collect();
    let c = Campaign::new(
        recs.iter().map(|r| Measurement::from_arrays(&format!("{}hz", r.test.freq), r.t.clone(), r.x_meas.clone(), r.f_meas.clone()).unwrap()).collect(),
    );
    let model = Model::parse("paper,series_stiffness").unwrap();
    let mut p = model.prior(&model.channel().derived);
    for (n, v) in [("f0", rig::PAPER_F0), ("f_off", laws.offset), ("ks", 2e7), ("cs", 0.0), ("km", 6e6), ("tau_m", 1.8e4 / 6e6)] {
        model.set_param(&mut p, n, v).unwrap();
    }
    let prep = fit::prepare(&c);
    let forces = fit::model_force(&model, &p, &prep, true);
    for ((s, f), r) in prep.iter().zip(&forces).zip(&recs) {
        let ss: f64 = (0..s.full.len()).map(|k| (r.f_true[k + s.lo] - f[k]).powi(2)).sum();
        let rms = (ss / s.full.len() as f64).sqrt();
        println!("{} Hz: lab − rig (noise-free) {rms:.2} N rms", r.test.freq);
        assert!(rms < 0.6 * laws.force_noise, "{} Hz: the lab's integration of the rig's Zener law is {rms:.2} N rms off", r.test.freq);
    }
    // Without the Maxwell arm (the Kelvin link of the same ks) the lab misses by far more.
    model.set_param(&mut p, "km", 0.0).unwrap();
    let kelvin = fit::model_force(&model, &p, &prep, true);
    let (s, r) = (&prep[4], &recs[4]);
    let rms = ((0..s.full.len()).map(|k| (r.f_true[k + s.lo] - kelvin[4][k]).powi(2)).sum::<f64>() / s.full.len() as f64).sqrt();
    assert!(rms > 10.0 * laws.force_noise, "8 Hz without the arm: {rms:.1} N");
}
