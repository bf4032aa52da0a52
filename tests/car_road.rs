//! The road of eq. 25: the PSD it implies, increments, track relations.
use inerter_lab::car::{spectral, Road, RoadOptions, Tracks, Vehicle};
use std::f64::consts::PI;

#[test]
fn road_psd_matches_eq25() {
    let o = RoadOptions { seed: 3, ..Default::default() };
    let r = Road::generate_for(&o, &Vehicle::default(), 800.0);
    let fs = 1.0 / o.dt;
    // The samples' spectrum is eq. 25's up to (πf·dt/sin πf·dt)²: < 1 % below 50 Hz.
    for f in [0.1, 1.0, 10.0, 50.0] {
        let k = Road::psd_samples(&o, f) / Road::psd_eq25(&o, f);
        assert!((k - 1.0).abs() < 0.01, "{f} Hz: {k}");
    }
    // 33-s segments: the 1/f² spectrum leaks through the window near DC with short ones.
    for w in [0, 1] {
        let (f, p) = spectral::welch_psd(&r.wheels[w], fs, 32768);
        let band = |lo: f64, hi: f64, theory: &dyn Fn(f64) -> f64| {
            let (mut a, mut b) = (0.0, 0.0);
            for (fk, pk) in f.iter().zip(&p) {
                if *fk >= lo && *fk <= hi {
                    a += pk;
                    b += theory(*fk);
                }
            }
            a / b
        };
        for fc in [0.5, 1.0, 2.0, 5.0, 12.0, 30.0, 80.0, 200.0, 450.0] {
            let ratio = band(0.8 * fc, 1.2 * fc, &|x| Road::psd_samples(&o, x));
            assert!((ratio - 1.0).abs() < 0.1, "wheel {w}, {fc} Hz: measured/theory = {ratio}");
        }
        let wide = band(1.0, 50.0, &|x| Road::psd_eq25(&o, x));
        assert!((wide - 1.0).abs() < 0.03, "wheel {w}, 1–50 Hz against eq. 25: {wide}");
    }
}

#[test]
fn increments_have_the_unit_intensity_variance() {
    // Over one road step, Var[Q(t+dt) − Q(t)] = (2π)²·G0·V·dt (+ O(2π f_cut dt)).
    let o = RoadOptions { seed: 11, gain: 0.3, ..Default::default() };
    let r = Road::generate_for(&o, &Vehicle::default(), 200.0);
    let q = &r.wheels[0];
    let n = q.len() - 1;
    let var = q.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / n as f64;
    let want = (2.0 * PI).powi(2) * o.g0 * o.speed * o.dt * o.gain * o.gain;
    // 200 000 increments: relative standard error ≈ sqrt(2/n) = 0.3 %.
    assert!((var / want - 1.0).abs() < 0.015, "{var} vs {want}");
}

#[test]
fn left_and_right_are_independent_and_four_has_no_delay() {
    let v = Vehicle::default();
    let r = Road::generate_for(&RoadOptions::default(), &v, 200.0);
    let inc = |x: &Vec<f64>| x.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>();
    let (a, b) = (inc(&r.wheels[0]), inc(&r.wheels[1]));
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let corr = dot(&a, &b) / (dot(&a, &a) * dot(&b, &b)).sqrt();
    assert!(corr.abs() < 0.01, "left/right increment correlation {corr}");
    let four = Road::generate_for(&RoadOptions { tracks: Tracks::Four, ..Default::default() }, &v, 10.0);
    assert_eq!(four.rear_delay, 0.0);
    assert!(four.wheels[2][100] != 0.0);
}
