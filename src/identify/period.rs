//! What kind of test a record is and its period, read from the displacement itself (issue 23):
//! the best sine ([`super::derivatives::main_frequency`]) is the strongest harmonic, which on
//! a periodic record need not be the fundamental (a 1 Hz stroke with a stronger 3 Hz
//! component; a periodic multisine), and on random motion has no cycles at all. The period is
//! the first lag at which the record repeats itself: the peak of its autocorrelation (YIN's
//! difference function, de Cheveigné & Kawahara, JASA 111, 2002), found on an anti-aliased
//! decimated copy and refined on the full-rate record.
use super::derivatives::sine_residual;
use super::noise::lagrange4;
use rustfft::num_complex::Complex;
use rustfft::{algorithm::Radix4, Fft, FftDirection};
use serde::{Deserialize, Serialize};

/// What the motion of a test is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestKind {
    /// Repeats at the main sine's period, and that sine holds most of it.
    #[default]
    Sine,
    /// Repeats at a period the autocorrelation found (a whole multiple of the main sine's, or
    /// the main sine's when that sine holds less than half of the motion).
    Periodic,
    /// Repeats at no lag within half the record.
    NonPeriodic,
}

/// A record's kind and period.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Periodicity {
    pub kind: TestKind,
    /// s; exactly 1/main frequency when the record repeats at the main sine's period; None
    /// when non-periodic.
    pub period: Option<f64>,
    /// The autocorrelation at the period (at the best lag when non-periodic): the share of the
    /// motion that repeats, 2·cov/(var + var) of x(t) and x(t + T), each part centred; NaN when
    /// not measured (a record under two periods of its main sine).
    pub acf_peak: f64,
}

/// The least autocorrelation of a periodic record: under 10 % of the motion may fail to
/// repeat (YIN's absolute threshold 0.1 on the normalised difference).
pub const PERIODIC_CORRELATION: f64 = 0.9;
/// A longer lag is the period only when it repeats 1 % more of the motion than a shorter
/// peak: components under 1 % of the variance (a tenth of the amplitude) are not worth a
/// period several times longer, and the estimate's own scatter is far below it.
pub const LONGER_PERIOD_GAIN: f64 = 0.01;
/// Whole periods a record must hold to be checked (the lag T must fit twice: x(t), x(t + T)
/// over at least one period), as the noise floor's cycle differences need.
pub const MIN_PERIODS: f64 = 2.0;
/// The decimated copy's length: the autocorrelation by FFT of 2× this stays a few ms.
pub const ACF_MAX_SAMPLES: usize = 4096;
/// Samples per main period the decimated copy keeps: its low-pass (a quarter of its rate)
/// then passes the main frequency at gain 0.996 (half the cutoff, `butterworth`).
const SAMPLES_PER_MAIN_PERIOD: f64 = 8.0;
/// The best sine holds more than this share of the variance for a record to be called a sine.
const SINE_SHARE: f64 = 0.5;

impl Periodicity {
    /// A sine at `main_freq` taken as it is, not checked (a record under two of its periods).
    pub fn sine(main_freq: f64) -> Periodicity {
        Periodicity { kind: TestKind::Sine, period: Some(1.0 / main_freq), acf_peak: f64::NAN }
    }
    /// The period's repeats per second: exactly `main_freq` when the period is the main
    /// sine's (so a sine's cycles are computed as they always were), None when non-periodic.
    pub fn frequency(&self, main_freq: f64) -> Option<f64> {
        self.period.map(|p| if p == 1.0 / main_freq { main_freq } else { 1.0 / p })
    }
    /// In words, for the report of a test whose main frequency is `main_freq`.
    pub fn note(&self, main_freq: f64) -> String {
        let acf = if self.acf_peak.is_finite() {
            format!("autocorrelation {:.4}", self.acf_peak)
        } else {
            "under two periods: not checked by autocorrelation".to_string()
        };
        match (self.kind, self.period) {
            (TestKind::Sine, _) if self.acf_peak.is_finite() => sine_note(main_freq),
            (TestKind::Sine, _) => format!("{}; {acf}", sine_note(main_freq)),
            (TestKind::Periodic, Some(p)) if p == 1.0 / main_freq => {
                format!("periodic, period {} s (the main sine's, which holds under half of the motion), {acf}", sig4(p))
            }
            (TestKind::Periodic, Some(p)) => {
                format!("periodic, period {} s ({:.2}× the main sine's period), {acf}", sig4(p), p * main_freq)
            }
            _ => format!(
                "non-periodic: no lag within half the record repeats {:.0} % of the motion (best {acf}): no cycles, the noise floor is the high-pass estimate",
                100.0 * PERIODIC_CORRELATION
            ),
        }
    }
}

/// The note of a sine checked to repeat at its main sine's period.
pub fn sine_note(main_freq: f64) -> String {
    format!("sine, period {} s (the main sine's)", sig4(1.0 / main_freq))
}

/// Four significant digits (1.000, 0.3333, 10.00; 9.99999 is 10.00).
fn sig4(v: f64) -> String {
    let digits = |v: f64| (3 - v.abs().log10().floor() as i32).clamp(0, 8) as usize;
    let d = digits(v);
    let rounded: f64 = format!("{v:.d$}").parse().unwrap_or(v);
    let d = d.min(digits(rounded));
    format!("{v:.d$}")
}

/// The kind and period of a record `x(t)` (uniform `t`) whose best sine is at `main_freq`:
/// the first autocorrelation peak past the main lobe that repeats at least
/// [`PERIODIC_CORRELATION`] of the motion and within [`LONGER_PERIOD_GAIN`] of the best one,
/// over lags up to half the record. A period within half a Rayleigh bin (1/(2·duration) in
/// frequency) of the main sine's is the main sine's, 1/main_freq exactly: the record cannot
/// tell them apart, and a sine's cycles stay exactly as they were. A record holding
/// under [`MIN_PERIODS`] main periods cannot be checked: a sine keeps its period, anything
/// else is non-periodic.
pub fn periodicity(t: &[f64], x: &[f64], main_freq: f64) -> Periodicity {
    let n = x.len();
    let non_periodic = |acf_peak: f64| Periodicity { kind: TestKind::NonPeriodic, period: None, acf_peak };
    let duration = if n < 8 { f64::NAN } else { t[n - 1] - t[0] };
    if duration.is_nan() || duration <= 0.0 || main_freq.is_nan() || main_freq <= 0.0 {
        return non_periodic(f64::NAN);
    }
    let rate = (n - 1) as f64 / duration;
    let main_period = 1.0 / main_freq;
    let (rest, sine) = sine_residual(x, rate, main_freq);
    let is_sine = sine * sine > SINE_SHARE * (sine * sine + rest * rest);
    // n samples hold n sample intervals of motion, as the cycle differences count periods.
    let span = n as f64 / rate;
    if span < MIN_PERIODS * main_period {
        return if is_sine { Periodicity::sine(main_freq) } else { non_periodic(f64::NAN) };
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let centred: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let q = decimation(n, rate, main_freq);
    let y: Vec<f64> = if q > 1 {
        // Zero-phase low-pass at a quarter of the decimated rate: |H|² = 1/(1 + 2⁸) = 0.4 % at
        // its Nyquist frequency, so little folds back.
        let low = super::butterworth::filtfilt(&centred, rate, rate / (4.0 * q as f64)).unwrap_or_else(|| centred.clone());
        low.into_iter().step_by(q).collect()
    } else {
        centred.clone()
    };
    // Lags up to half the record: x(t) and x(t + T) overlap over at least one period.
    let max_lag = (n / (2 * q)).min(y.len().saturating_sub(2));
    let r = repeat_shares(&y, max_lag);
    // Past the main lobe: the first lag where the record no longer resembles itself.
    let Some(start) = r.iter().position(|&v| v <= 0.0) else { return non_periodic(f64::NAN) };
    let peaks: Vec<usize> = (start.max(1)..=max_lag).filter(|&l| r[l] >= r[l - 1] && (l == max_lag || r[l] > r[l + 1])).collect();
    let best = peaks.iter().map(|&l| r[l]).fold(f64::NEG_INFINITY, f64::max);
    if best.is_nan() || best < PERIODIC_CORRELATION {
        return non_periodic(if best.is_finite() { best } else { f64::NAN });
    }
    let lag = peaks.into_iter().find(|&l| r[l] >= best - LONGER_PERIOD_GAIN).expect("the best peak is one");
    // Parabolic interpolation of the peak between its neighbours.
    let offset = if lag < max_lag { vertex(r[lag - 1], r[lag], r[lag + 1]) } else { 0.0 };
    let coarse = (lag as f64 + offset) * q as f64 / rate;
    if (1.0 / coarse - main_freq).abs() <= 0.5 / span {
        let kind = if is_sine { TestKind::Sine } else { TestKind::Periodic };
        return Periodicity { kind, period: Some(main_period), acf_peak: repeat_share(&centred, main_period * rate) };
    }
    // On the full-rate record: the whole-sample lag that repeats the most within a decimated
    // step of the coarse one (whole samples: the later value's noise is not smoothed by an
    // interpolation, which would favour half-sample lags), then the parabola through it and
    // its neighbours; at most half the record.
    let top = ((n / 2) as f64).min(coarse * rate + q as f64).floor() as usize;
    let bottom = ((coarse * rate - q as f64).ceil().max(2.0) as usize).min(top);
    let at = |l: usize| repeat_share(&centred, l as f64);
    let (l, peak) = (bottom..=top).map(|l| (l, at(l))).fold((bottom, f64::NEG_INFINITY), |b, (l, v)| if v > b.1 { (l, v) } else { b });
    let (a, c) = (at(l - 1), if l < n / 2 { at(l + 1) } else { f64::NAN });
    let shift = if c.is_finite() { vertex(a, peak, c) } else { 0.0 };
    Periodicity { kind: TestKind::Periodic, period: Some((l as f64 + shift) / rate), acf_peak: peak }
}

/// Where the parabola through (−1, a), (0, b), (1, c) peaks, within half a step (0 when it
/// does not bend down).
fn vertex(a: f64, b: f64, c: f64) -> f64 {
    let den = a - 2.0 * b + c;
    if den < 0.0 {
        (0.5 * (a - c) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

/// Every how many samples the autocorrelation's copy keeps: down to [`ACF_MAX_SAMPLES`], but
/// never under [`SAMPLES_PER_MAIN_PERIOD`] per main period.
fn decimation(n: usize, rate: f64, main_freq: f64) -> usize {
    let by_length = n.div_ceil(ACF_MAX_SAMPLES);
    let by_main = (rate / (SAMPLES_PER_MAIN_PERIOD * main_freq)).floor().max(1.0) as usize;
    by_length.min(by_main).max(1)
}

/// The autocorrelation of `y` at lags 0..=`max_lag` samples, each as 2·cov/(var a + var b) of
/// a = y[..n−L] and b = y[L..] (each centred: an offset or a linear drift does not lower
/// it); the lagged products Σ y_i·y_{i+L} by FFT (zero-padded to ≥ 2n: no wrap-around).
fn repeat_shares(y: &[f64], max_lag: usize) -> Vec<f64> {
    let n = y.len();
    let m = (2 * n).next_power_of_two();
    let mut buf: Vec<Complex<f64>> = (0..m).map(|i| Complex::new(if i < n { y[i] } else { 0.0 }, 0.0)).collect();
    Radix4::new(m, FftDirection::Forward).process(&mut buf);
    buf.iter_mut().for_each(|c| *c = Complex::new(c.norm_sqr(), 0.0));
    Radix4::new(m, FftDirection::Inverse).process(&mut buf);
    let (mut s1, mut s2) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    for i in 0..n {
        s1[i + 1] = s1[i] + y[i];
        s2[i + 1] = s2[i] + y[i] * y[i];
    }
    (0..=max_lag.min(n - 1))
        .map(|l| {
            let k = (n - l) as f64;
            let (ma, mb) = (s1[n - l] / k, (s1[n] - s1[l]) / k);
            let va = s2[n - l] / k - ma * ma;
            let vb = (s2[n] - s2[l]) / k - mb * mb;
            let cov = buf[l].re / m as f64 / k - ma * mb;
            if va + vb > 0.0 {
                2.0 * cov / (va + vb)
            } else {
                0.0
            }
        })
        .collect()
}

/// [`repeat_shares`]'s measure at a fractional lag of `lag` samples on the full record, the
/// later value by cubic interpolation.
fn repeat_share(x: &[f64], lag: f64) -> f64 {
    let n = x.len();
    let k = lag.floor() as usize;
    let w = lagrange4(lag - k as f64);
    if k < 1 || k + 3 > n {
        return f64::NAN;
    }
    let (mut sa, mut sb, mut saa, mut sbb, mut sab) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let count = n - k - 2;
    for i in 0..count {
        let a = x[i];
        let b: f64 = (0..4).map(|j| w[j] * x[i + k - 1 + j]).sum();
        sa += a;
        sb += b;
        saa += a * a;
        sbb += b * b;
        sab += a * b;
    }
    let c = count as f64;
    let (ma, mb) = (sa / c, sb / c);
    let (va, vb) = (saa / c - ma * ma, sbb / c - mb * mb);
    if va + vb > 0.0 {
        2.0 * (sab / c - ma * mb) / (va + vb)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::super::derivatives::main_frequency;
    use super::super::test_support::{fundamental_under_its_third_harmonic, gauss};
    use super::*;
    use std::f64::consts::PI;

    fn grid(rate: f64, secs: f64) -> Vec<f64> {
        (0..(rate * secs).round() as usize).map(|i| i as f64 / rate).collect()
    }

    #[test]
    fn a_sine_keeps_the_main_sines_period_bit_for_bit() {
        for (f, secs) in [(3.0, 3.0), (2.3, 3.0), (0.5, 6.0), (15.0, 1.0), (0.5, 4.0)] {
            let t = grid(1000.0, secs);
            let e = gauss(t.len(), 1e-6, 7);
            let x: Vec<f64> = t.iter().zip(&e).map(|(t, e)| 0.01 * (2.0 * PI * f * t).sin() + e).collect();
            let main = main_frequency(&t, &x);
            let p = periodicity(&t, &x, main);
            println!("{f} Hz: {p:?}");
            assert_eq!((p.kind, p.period), (TestKind::Sine, Some(1.0 / main)), "{f} Hz");
            assert_eq!(p.frequency(main), Some(main));
            assert!(p.acf_peak > 0.999, "{p:?}");
        }
        // Under two periods: a sine is taken as it is.
        let t = grid(1000.0, 1.5);
        let x: Vec<f64> = t.iter().map(|t| (2.0 * PI * t).sin()).collect();
        let p = periodicity(&t, &x, main_frequency(&t, &x));
        assert!(p.kind == TestKind::Sine && p.acf_peak.is_nan(), "{p:?}");
    }

    #[test]
    fn four_significant_digits() {
        let all: Vec<String> = [1.0, 0.333_333, 9.999_999_3, 0.099_999_997, 9.948_1, 12.5].map(sig4).to_vec();
        assert_eq!(all, ["1.000", "0.3333", "10.00", "0.1000", "9.948", "12.50"]);
    }

    #[test]
    fn a_strong_third_harmonic_does_not_hide_the_period() {
        let (t, x) = fundamental_under_its_third_harmonic(0.02, 11);
        let main = main_frequency(&t, &x);
        assert!((main - 3.0).abs() < 0.01, "{main}");
        let p = periodicity(&t, &x, main);
        println!("{p:?}: {}", p.note(main));
        assert_eq!(p.kind, TestKind::Periodic);
        assert!((p.period.unwrap() - 1.0).abs() < 1e-3 && p.acf_peak > 0.99, "{p:?}");
        assert!(
            p.note(main).starts_with("periodic, period 1.000 s (3.00× the main sine's period), autocorrelation 0.999"),
            "{}",
            p.note(main)
        );
    }

    #[test]
    fn band_limited_random_motion_is_non_periodic() {
        let rate = 1000.0;
        let t = grid(rate, 20.0);
        let x = super::super::butterworth::filtfilt(&gauss(t.len(), 1.0, 5), rate, 5.0).unwrap();
        let main = main_frequency(&t, &x);
        let p = periodicity(&t, &x, main);
        println!("main {main:.3} Hz: {p:?}: {}", p.note(main));
        assert!(p.kind == TestKind::NonPeriodic && p.period.is_none() && p.acf_peak < PERIODIC_CORRELATION, "{p:?}");
        assert!(p.note(main).starts_with("non-periodic"));
    }

    #[test]
    fn a_trapezoidal_stroke_repeats_at_its_period() {
        // 0.5 Hz: ramps of 0.4 s between holds of 0.6 s, at 2 kHz for 12 s.
        let (rate, period) = (2000.0, 2.0);
        let t = grid(rate, 12.0);
        let stroke = |t: f64| {
            let u = t.rem_euclid(period);
            match u {
                u if u < 0.4 => u / 0.4,
                u if u < 1.0 => 1.0,
                u if u < 1.4 => 1.0 - (u - 1.0) / 0.4,
                _ => 0.0,
            }
        };
        let e = gauss(t.len(), 1e-3, 3);
        let x: Vec<f64> = t.iter().zip(&e).map(|(&t, e)| 0.02 * (stroke(t) + e)).collect();
        let main = main_frequency(&t, &x);
        let p = periodicity(&t, &x, main);
        println!("main {main:.4} Hz: {p:?}: {}", p.note(main));
        assert!(matches!(p.kind, TestKind::Sine | TestKind::Periodic), "{p:?}");
        assert!((p.period.unwrap() - period).abs() < 2e-3, "{p:?}");
        // The same stroke with a second one of twice the rate on top every other period.
        let x2: Vec<f64> = t.iter().zip(&x).map(|(&t, x)| x + if t.rem_euclid(4.0) < 2.0 { 0.0 } else { 0.03 * stroke(2.0 * t) }).collect();
        let main2 = main_frequency(&t, &x2);
        let p2 = periodicity(&t, &x2, main2);
        println!("main {main2:.4} Hz: {p2:?}: {}", p2.note(main2));
        assert!(p2.kind == TestKind::Periodic && (p2.period.unwrap() - 4.0).abs() < 4e-3, "{p2:?}");
    }
}
