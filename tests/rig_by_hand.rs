//! The second generator (`tests/common/rig.rs`, SYNTHETIC) checked by hand: its constants,
//! its clean force at a sine's peak velocity, its channel laws, its Hertz contact against
//! Hunt–Crossley and its linear links against their transfer functions. What
//! tests/second_generator.rs holds the lab to is only as good as these.
#[path = "common/rig.rs"]
mod rig;

use rig::{Connection, Laws};
use std::f64::consts::PI;

/// Table 1 through eqs. 2-6 and 13 gives the paper's b = 370, C1 = 790, C2 = 4001 (to the
/// figures the paper prints; hand values b = 370.4, C1 = 790.6, C2 = 4001.6).
#[test]
fn table1_constants_by_hand() {
    let d = rig::Device::from_table1(rig::TABLE1);
    for (got, want, what) in [(d.b, 370.4, "b"), (d.c1, 790.6, "C1"), (d.c2, 4001.6, "C2")] {
        assert!((got / want - 1.0).abs() < 5e-4, "{what} = {got}, hand value {want}");
    }
}

/// Clean device, no noise: at a sine's peak velocity (x = 0, ẍ = 0) the force is f0 + C2·v + C1·v²
/// plus the offset, with the hand constants, to 0.1 %.
#[test]
fn clean_force_at_peak_velocity_by_hand() {
    let mut laws = Laws::paper();
    laws.force_noise = 0.0;
    laws.disp_noise = 0.0;
    laws.offset = 0.0;
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(1);
    for test in [rig::SineTest { freq: 2.5, amp: 0.01, duration: 0.5 }, rig::SineTest { freq: 12.5, amp: 0.005, duration: 0.2 }] {
        let rec = rig::simulate_test(&laws, &test, 0.0, 1.0, &mut rng);
        let v = 2.0 * PI * test.freq * test.amp; // at t = 0
        let want = 400.0 + 4001.6 * v + 790.6 * v * v;
        assert_eq!(rec.t[0], 0.0);
        assert!((rec.f_meas[0] / want - 1.0).abs() < 1e-3, "{} Hz: force {} at v = {v}, by hand {want}", test.freq, rec.f_meas[0]);
        // Half a period later the velocity is reversed: the force is odd.
        let k = (0.5 / test.freq * rig::RATE).round() as usize;
        assert!((rec.f_meas[k] / -want - 1.0).abs() < 1e-3, "{} Hz half a period on: {}", test.freq, rec.f_meas[k]);
    }
}

/// The channel laws at a sine's peak velocity, by hand: below Re_c = 3000 the paper's laminar
/// C2·v; above it the Blasius factor, i.e. C2·v·(0.316·Re^−0.25)/(64/Re) (the ratio of Darcy
/// factors); the Mishra-Gupta Dean factor 1 + k·0.033·(log10 De)^4 on C2·v. Re = ρ·(S1/S2)·v·2r3/μ
/// with S1/S2 = 25.6 exactly for Table 1.
#[test]
fn channel_laws_at_peak_velocity_by_hand() {
    let quiet = |f: &dyn Fn(&mut Laws)| {
        let mut l = Laws::paper();
        l.force_noise = 0.0;
        l.disp_noise = 0.0;
        l.offset = 0.0;
        f(&mut l);
        l
    };
    let re = |v: f64| 800.0 * 25.6 * v * 0.01 / 0.027;
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(1);
    let turb = quiet(&|l| l.blasius_above = Some(3000.0));
    let dean = quiet(&|l| l.dean_mishra_gupta = Some(0.25));
    for (laws, freq, amp, factor) in [
        (&turb, 3.0, 0.01, &(|_v: f64| 1.0) as &dyn Fn(f64) -> f64),
        (&turb, 15.0, 0.005, &|v: f64| 0.316 * re(v).powf(-0.25) / (64.0 / re(v))),
        (&dean, 8.0, 0.01, &|v: f64| 1.0 + 0.25 * 0.033 * (re(v) * 0.05f64.sqrt()).log10().powi(4)),
    ] {
        let rec = rig::simulate_test(laws, &rig::SineTest { freq, amp, duration: 0.2 }, 0.0, 1.0, &mut rng);
        let v = 2.0 * PI * freq * amp;
        let want = 400.0 + 4001.6 * v * factor(v) + 790.6 * v * v;
        assert!((rec.f_meas[0] / want - 1.0).abs() < 1e-3, "{freq} Hz: {} vs by hand {want} (Re {:.0})", rec.f_meas[0], re(v));
    }
}

/// One impact of a free mass on the Hertz/Hunt-Crossley contact (RK4 as in the generator):
/// the rebound speed obeys the exact Hunt-Crossley energy relation
/// α·v_in − ln(1 + α·v_in) = −α·v_out − ln(1 − α·v_out) (from m·v·dv/(1 + α·v) = −k·pen^1.5·dpen),
/// so e ≈ 1 − (2/3)·α·v_in for small α·v_in.
#[test]
fn hertz_contact_restitution_matches_hunt_crossley() {
    let (m, k, alpha) = (370.4, 2e10, 1.5);
    for v_in in [0.05, 0.1, 0.3] {
        // pen, pen rate; dt small against the contact period.
        let (mut p, mut w) = (0.0f64, v_in);
        let h = 2e-7;
        let acc = |p: f64, w: f64| -rig::hertz_hunt_crossley(p, w, k, alpha) / m;
        let mut steps = 0;
        loop {
            let (k1p, k1w) = (w, acc(p, w));
            let (k2p, k2w) = (w + 0.5 * h * k1w, acc(p + 0.5 * h * k1p, w + 0.5 * h * k1w));
            let (k3p, k3w) = (w + 0.5 * h * k2w, acc(p + 0.5 * h * k2p, w + 0.5 * h * k2w));
            let (k4p, k4w) = (w + h * k3w, acc(p + h * k3p, w + h * k3w));
            p += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
            w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            steps += 1;
            if p < 0.0 || steps > 10_000_000 {
                break;
            }
        }
        let v_out = -w;
        let lhs = alpha * v_in - (1.0 + alpha * v_in).ln();
        let rhs = -alpha * v_out - (1.0 - alpha * v_out).ln();
        assert!((rhs / lhs - 1.0).abs() < 1e-3, "v_in {v_in}: relation {lhs} vs {rhs}");
        let e = v_out / v_in;
        assert!(e < 1.0, "v_in {v_in}: e = {e}");
        if alpha * v_in <= 0.15 {
            assert!((e - (1.0 - 2.0 / 3.0 * alpha * v_in)).abs() < 0.01, "v_in {v_in}: e = {e}");
        }
    }
}

#[path = "common/complex.rs"]
mod complex;
use complex::{cdiv, cmul, Cx};

/// `laws` made linear (friction, C1, noise and offset off), simulated by the generator's RK4
/// after its run-in, must reach the steady state F = H(ω)·X of the transfer function `h`, to
/// 1e-5 of |F|, at 2.5, 8 and 12.5 Hz (periods of whole samples at 1 kHz).
fn check_linear_steady_state(mut l: Laws, h: &dyn Fn(f64) -> Cx) {
    l.f0 = 0.0;
    l.device.c1 = 0.0;
    l.force_noise = 0.0;
    l.disp_noise = 0.0;
    l.offset = 0.0;
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(1);
    for (freq, amp) in [(2.5, 0.01), (8.0, 0.01), (12.5, 0.005)] {
        let test = rig::SineTest { freq, amp, duration: 1.0 };
        let r = rig::simulate_test(&l, &test, 0.0, 1.0, &mut rng);
        let om = 2.0 * PI * freq;
        // x = amp·sin ωt = Im(amp·e^{iωt}), so F = Re(H·amp)·sin ωt + Im(H·amp)·cos ωt.
        let f = cmul(h(om), (amp, 0.0));
        // Sin/cos components over the last whole periods (from 0.5 s on).
        let periods = (0.5 * freq).floor();
        let n = (periods / freq * rig::RATE).round() as usize;
        let start = r.t.len() - n;
        let (mut a, mut b) = (0.0, 0.0);
        for i in start..r.t.len() {
            a += 2.0 / n as f64 * r.f_true[i] * (om * r.t[i]).sin();
            b += 2.0 / n as f64 * r.f_true[i] * (om * r.t[i]).cos();
        }
        let mag = (f.0 * f.0 + f.1 * f.1).sqrt();
        assert!(
            ((a - f.0).powi(2) + (b - f.1).powi(2)).sqrt() < 1e-5 * mag,
            "{freq} Hz: sim ({a:.1}, {b:.1}), transfer function ({:.1}, {:.1})",
            f.0,
            f.1
        );
    }
}

/// Zener series compliance: H = K·Z/(K + Z), K = ks + km·iωτ/(1 + iωτ), τ = cm/km, Z = −b·ω² + iω·C2.
#[test]
fn zener_compliance_matches_its_transfer_function() {
    let mut l = Laws::paper();
    let (ks, km, cm) = (2e7, 6e6, 1.8e4);
    l.connection = Connection::Zener { ks, km, cm };
    let (b, c2) = (l.device.b, l.device.c2);
    check_linear_steady_state(l, &|om| {
        let maxwell = cdiv((0.0, km * om * cm / km), (1.0, om * cm / km));
        let k = (ks + maxwell.0, maxwell.1);
        let z = (-b * om * om, om * c2);
        cdiv(cmul(k, z), (k.0 + z.0, k.1 + z.1))
    });
}

/// First-order low-pass force channel on the rigid device: H = Z/(1 + iωτ).
#[test]
fn lowpass_channel_matches_its_transfer_function() {
    let mut l = Laws::paper();
    let tau = 3e-4;
    l.lowpass = Some(tau);
    let (b, c2) = (l.device.b, l.device.c2);
    check_linear_steady_state(l, &|om| cdiv((-b * om * om, om * c2), (1.0, om * tau)));
}
