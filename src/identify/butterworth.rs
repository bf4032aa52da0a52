//! Zero-phase Butterworth differentiation, the classic practice of inverse-dynamics
//! identification (IDIM): x low-passed forwards and backwards by a 4th-order Butterworth (two
//! biquads, bilinear transform; coefficients from the `biquad` crate), then ẋ, ẍ by central
//! differences. The forward-backward pass has no phase lag and |H|² of the 4th order, so the
//! gain at the cutoff is 1/2 and at half the cutoff 0.996. Ends are padded by odd reflection
//! (as scipy's filtfilt), and the first `half_width` samples at each end are left out by the fit.
use super::derivatives::Derivatives;
use biquad::{Biquad, Coefficients, DirectForm2Transposed, Type};

/// Q of the two sections of a 4th-order Butterworth: 1/(2·cos((2k−1)π/8)), k = 1, 2.
const SECTION_Q: [f64; 2] = [0.541_196_100_146_197, 1.306_562_964_876_376_4];

/// The highest cutoff accepted, as a fraction of the sample rate: central differences read ẍ
/// with a gain sinc²(ωh/2), 0.92 at a tenth of the rate, so a higher cutoff passes nothing new.
pub const MAX_CUTOFF_FRACTION: f64 = 0.1;

/// Cutoff periods padded at each end (odd reflection) and left out by the fit.
const END_PERIODS: f64 = 1.5;

/// x low-passed forwards then backwards at `cutoff` Hz (sampled at `rate` Hz); None when the
/// cutoff is outside (0, rate/2).
pub fn filtfilt(x: &[f64], rate: f64, cutoff: f64) -> Option<Vec<f64>> {
    let n = x.len();
    if n < 4 || !(cutoff > 0.0 && cutoff < 0.5 * rate) {
        return None;
    }
    let sections: Vec<Coefficients<f64>> = SECTION_Q
        .iter()
        .map(|&q| Coefficients::from_normalized_params(Type::LowPass, 2.0 * cutoff / rate, q).ok())
        .collect::<Option<_>>()?;
    let pad = ((END_PERIODS * 2.0 * rate / cutoff).ceil() as usize).min(n - 1);
    // Odd reflection about each end: 2·x0 − x[k], which continues slope as well as level.
    let mut y: Vec<f64> = Vec::with_capacity(n + 2 * pad);
    y.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
    y.extend_from_slice(x);
    y.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
    let pass = |y: &mut [f64]| {
        // Shifted by the first value, the zero initial state is the steady state there (DC gain 1).
        let y0 = y[0];
        let mut f: Vec<DirectForm2Transposed<f64>> = sections.iter().map(|&c| DirectForm2Transposed::new(c)).collect();
        for v in y.iter_mut() {
            *v = f.iter_mut().fold(*v - y0, |u, s| s.run(u)) + y0;
        }
    };
    pass(&mut y);
    y.reverse();
    pass(&mut y);
    y.reverse();
    Some(y[pad..pad + n].to_vec())
}

/// x, ẋ, ẍ by [`filtfilt`] at `cutoff` and central differences, with the noise gains of ẋ and ẍ
/// read from the operator's impulse response; None when the cutoff is out of range.
pub fn derivatives(x: &[f64], rate: f64, cutoff: f64) -> Option<Derivatives> {
    let n = x.len();
    let xs = filtfilt(x, rate, cutoff)?;
    let (v, a) = central_differences(&xs, rate);
    // Noise gains: the response to a unit impulse in the middle of a record long enough for
    // the filter's memory (sd(ẋ) = σ_x·‖h_v‖ for white noise of sd σ_x).
    let len = (2 * (40.0 * rate / cutoff).ceil() as usize + 1).clamp(65, 1 << 16);
    let mut imp = vec![0.0; len];
    imp[len / 2] = 1.0;
    let hi = filtfilt(&imp, rate, cutoff)?;
    let (hv, ha) = central_differences(&hi, rate);
    let norm = |h: &[f64]| h.iter().map(|v| v * v).sum::<f64>().sqrt();
    let half_width = ((END_PERIODS * rate / cutoff).ceil() as usize).min(n.saturating_sub(1) / 2);
    Some(Derivatives {
        x: xs,
        v,
        a,
        half_width,
        gain_a: norm(&ha),
        gain_v: norm(&hv),
        method: super::derivatives::BUTTERWORTH.to_string(),
        cutoff_hz: Some(cutoff),
        note: String::new(),
    })
}

/// ẋ, ẍ of a smooth sampled record by central differences (one-sided at the two ends).
fn central_differences(x: &[f64], rate: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mut v = vec![0.0; n];
    let mut a = vec![0.0; n];
    if n < 3 {
        return (v, a);
    }
    for i in 1..n - 1 {
        v[i] = 0.5 * (x[i + 1] - x[i - 1]) * rate;
        a[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) * rate * rate;
    }
    v[0] = (x[1] - x[0]) * rate;
    v[n - 1] = (x[n - 1] - x[n - 2]) * rate;
    a[0] = a[1];
    a[n - 1] = a[n - 2];
    (v, a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn zero_phase_gain_of_a_fourth_order_butterworth() {
        let rate = 1000.0;
        let fc = 50.0;
        for (f, want) in [(5.0, 1.0), (25.0, 1.0 / (1.0 + 0.5f64.powi(8))), (50.0, 0.5), (100.0, 1.0 / (1.0 + 2f64.powi(8)))] {
            let x: Vec<f64> = (0..4000).map(|i| (2.0 * PI * f * i as f64 / rate).sin()).collect();
            let y = filtfilt(&x, rate, fc).unwrap();
            // Gain and phase from the projection on sin and cos over the interior.
            let (mut s, mut c, mut ss) = (0.0, 0.0, 0.0);
            for i in 500..3500 {
                let w = 2.0 * PI * f * i as f64 / rate;
                s += y[i] * w.sin();
                c += y[i] * w.cos();
                ss += w.sin() * w.sin();
            }
            assert!((s / ss - want).abs() < 2e-3, "{f} Hz: gain {} want {want}", s / ss);
            assert!((c / ss).abs() < 2e-3, "{f} Hz: phase lag {}", c / ss);
        }
    }

    #[test]
    fn derivatives_of_a_sine_and_of_a_ramp_at_the_ends() {
        let rate = 1000.0;
        let f = 2.0;
        let w = 2.0 * PI * f;
        let x: Vec<f64> = (0..3000).map(|i| 0.01 * (w * i as f64 / rate).sin() + 0.003 * i as f64 / rate).collect();
        let d = derivatives(&x, rate, 40.0).unwrap();
        for i in (d.half_width..3000 - d.half_width).step_by(97) {
            let t = i as f64 / rate;
            assert!((d.v[i] - (0.01 * w * (w * t).cos() + 0.003)).abs() < 1e-3 * 0.01 * w, "v at {i}");
            assert!((d.a[i] + 0.01 * w * w * (w * t).sin()).abs() < 2e-3 * 0.01 * w * w, "a at {i}");
        }
        // Noise gains: white noise of sd 1 gives sd(ẍ) ≈ gain_a.
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let nd = Normal::new(0.0, 1.0).unwrap();
        let e: Vec<f64> = (0..20000).map(|_| nd.sample(&mut rng)).collect();
        let de = derivatives(&e, rate, 40.0).unwrap();
        let sd = |v: &[f64]| (v.iter().map(|v| v * v).sum::<f64>() / v.len() as f64).sqrt();
        let inner = de.half_width..20000 - de.half_width;
        assert!((sd(&de.a[inner.clone()]) / de.gain_a - 1.0).abs() < 0.05, "{} vs {}", sd(&de.a[inner.clone()]), de.gain_a);
        assert!((sd(&de.v[inner]) / de.gain_v - 1.0).abs() < 0.05);
    }

    #[test]
    fn refuses_a_cutoff_beyond_nyquist() {
        assert!(filtfilt(&[0.0; 100], 1000.0, 600.0).is_none());
        assert!(filtfilt(&[0.0; 100], 1000.0, 0.0).is_none());
    }
}
