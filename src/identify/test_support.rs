//! Synthetic prepared tests for the verdict's unit tests (noise floor, checks, signature):
//! the motion a check looks at, with the residual given separately. SYNTHETIC: sines of
//! 10 mm at 1 kHz, force 1e4·x; nothing here is a measurement.
use super::fit::{prepare, Prepared};
use super::noise::{NoiseFloor, TestNoise};
use super::{Campaign, Measurement};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;

/// One prepared sine test per (file, Hz, seconds), sampled at 1 kHz.
pub fn sine_tests(specs: &[(&str, f64, f64)]) -> Vec<Prepared> {
    let tests = specs
        .iter()
        .map(|&(file, freq, secs)| {
            let t: Vec<f64> = (0..(secs * 1000.0).round() as usize).map(|i| i as f64 * 1e-3).collect();
            let x: Vec<f64> = t.iter().map(|t| 0.01 * (2.0 * PI * freq * t).sin()).collect();
            Measurement::from_arrays(file, t, x.clone(), x.iter().map(|x| 1e4 * x).collect()).unwrap()
        })
        .collect();
    prepare(&Campaign { tests, ..Default::default() })
}

/// Seeded Gaussian noise of sd `sd`.
pub fn gauss(n: usize, sd: f64, seed: u64) -> Vec<f64> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let nd = Normal::new(0.0, sd).unwrap();
    (0..n).map(|_| nd.sample(&mut rng)).collect()
}

/// A residual per test: `law(test index, sample index)` on the used samples of `full`, 0 elsewhere.
pub fn residual(tests: &[Prepared], law: impl Fn(usize, usize) -> f64) -> Vec<Vec<f64>> {
    tests.iter().enumerate().map(|(k, s)| (0..s.full.len()).map(|i| if s.full.w[i] > 0.0 { law(k, i) } else { 0.0 }).collect()).collect()
}

/// A noise floor of σ = `sigma` N in every test (cycles and high-pass agreeing).
pub fn floor_of(tests: &[Prepared], sigma: f64) -> NoiseFloor {
    let t = |s: &Prepared| TestNoise { file: s.file.clone(), sigma_cycles: Some(sigma), sigma_highpass: sigma, periods: 1, offset: 0.0 };
    NoiseFloor { nrmse: 0.01, cycles: 0.01, highpass: 0.01, tests: tests.iter().map(t).collect(), note: String::new() }
}

/// x = 10 mm·(sin 2πt + 2·sin 6πt + noise of sd `noise`) at 1 kHz for 6 s: a 1-s period whose
/// best sine is its 3-Hz harmonic.
pub fn fundamental_under_its_third_harmonic(noise: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..6000).map(|i| i as f64 * 1e-3).collect();
    let e = gauss(t.len(), noise, seed);
    let x = t.iter().zip(&e).map(|(t, e)| 0.01 * ((2.0 * PI * t).sin() + 2.0 * (6.0 * PI * t).sin() + e)).collect();
    (t, x)
}
