//! Which differentiation a campaign's records get (`--derivatives auto|savitzky-golay[:N]|
//! butterworth:HZ`), and the `auto` choice read from the data:
//! - a record whose displacement is one sine (what remains after the least-squares sine at its
//!   main frequency is at most [`SINE_DISTORTION`] of it, noise taken out) gets the
//!   Savitzky–Golay window tuned to that sine ([`derivatives::derivatives`]: unbiased there);
//! - any other waveform (trapezoidal or bang-bang strokes, random motion, a triangle) gets a
//!   zero-phase Butterworth whose cutoff is twice the highest frequency at which the record's
//!   acceleration stands [`KNEE_RATIO`] above its noise ([`acceleration_knee`]): a window tuned to
//!   a slow main frequency would smear every acceleration step.
use super::butterworth;
use super::derivatives::sine_residual;
use super::derivatives::{self, Derivatives, Differentiator, AUTO, BUTTERWORTH, SAVITZKY_GOLAY};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A displacement is "a sine" when the rest after its best sine is at most this fraction of the
/// sine's rms (noise removed in quadrature); the Savitzky–Golay window's own bias tolerance.
pub const SINE_DISTORTION: f64 = derivatives::SG_BIAS_TOLERANCE;
/// The acceleration spectrum's knee: the highest frequency where it is this many times the
/// spectrum its noise alone would give (10 dB).
pub const KNEE_RATIO: f64 = 10.0;
/// Butterworth cutoff = this × the knee (the 4th-order zero-phase gain there is 0.996).
pub const CUTOFF_PER_KNEE: f64 = 2.0;

/// How x, ẋ, ẍ are read from the displacement (PySINDy's `differentiation_method`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum DerivativeMethod {
    /// Chosen per record from the data (module docs).
    #[default]
    Auto,
    /// `None`: the window tuned to the record's main frequency, its sine gain divided out;
    /// `Some(w)`: a plain window of w samples (odd).
    SavitzkyGolay(Option<usize>),
    /// Zero-phase 4th-order Butterworth at this cutoff (Hz), then central differences.
    Butterworth(f64),
}

impl fmt::Display for DerivativeMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DerivativeMethod::Auto => write!(f, "{AUTO}"),
            DerivativeMethod::SavitzkyGolay(None) => write!(f, "{SAVITZKY_GOLAY}"),
            DerivativeMethod::SavitzkyGolay(Some(w)) => write!(f, "{SAVITZKY_GOLAY}:{w}"),
            DerivativeMethod::Butterworth(hz) => write!(f, "{BUTTERWORTH}:{hz}"),
        }
    }
}

impl std::str::FromStr for DerivativeMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let s = s.trim();
        let (name, arg) = match s.split_once(':') {
            Some((n, a)) => (n.trim(), Some(a.trim())),
            None => (s, None),
        };
        let expected = format!("expected {AUTO}, {SAVITZKY_GOLAY}[:WINDOW] or {BUTTERWORTH}:CUTOFF_HZ, got '{s}'");
        match (name.to_ascii_lowercase().as_str(), arg) {
            (AUTO, None) => Ok(DerivativeMethod::Auto),
            (SAVITZKY_GOLAY, None) => Ok(DerivativeMethod::SavitzkyGolay(None)),
            (SAVITZKY_GOLAY, Some(a)) => match a.parse::<usize>() {
                Ok(w) if w >= 7 && w % 2 == 1 => Ok(DerivativeMethod::SavitzkyGolay(Some(w))),
                _ => Err(format!("the Savitzky–Golay window is an odd number of samples ≥ 7, got '{a}'")),
            },
            (BUTTERWORTH, Some(a)) => match a.parse::<f64>() {
                Ok(hz) if hz.is_finite() && hz > 0.0 => Ok(DerivativeMethod::Butterworth(hz)),
                _ => Err(format!("the Butterworth cutoff is a positive number of Hz, got '{a}'")),
            },
            (BUTTERWORTH, None) => Err(format!("{BUTTERWORTH} needs its cutoff: {BUTTERWORTH}:HZ (e.g. {BUTTERWORTH}:100)")),
            _ => Err(expected),
        }
    }
}

impl TryFrom<String> for DerivativeMethod {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

impl From<DerivativeMethod> for String {
    fn from(m: DerivativeMethod) -> String {
        m.to_string()
    }
}

impl Differentiator for DerivativeMethod {
    fn name(&self) -> &'static str {
        match self {
            DerivativeMethod::Auto => AUTO,
            DerivativeMethod::SavitzkyGolay(_) => SAVITZKY_GOLAY,
            DerivativeMethod::Butterworth(_) => BUTTERWORTH,
        }
    }
    fn derivatives(&self, x: &[f64], rate: f64, freq: f64) -> Derivatives {
        match *self {
            DerivativeMethod::Auto => auto(x, rate, freq),
            DerivativeMethod::SavitzkyGolay(None) => {
                let mut d = derivatives::derivatives(x, rate, freq);
                d.note = format!("{SAVITZKY_GOLAY}, {} samples, tuned to {freq:.3} Hz (as asked)", 2 * d.half_width + 1);
                d
            }
            DerivativeMethod::SavitzkyGolay(Some(w)) => {
                let mut d = derivatives::savitzky_golay(x, 1.0 / rate, w / 2);
                d.note = format!("{SAVITZKY_GOLAY}, {} samples (as asked)", 2 * d.half_width + 1);
                d
            }
            DerivativeMethod::Butterworth(hz) => butterworth_or_refusal(x, rate, freq, hz, "as asked".into()),
        }
    }
}

/// Butterworth at `hz`, or (a cutoff at or above the Nyquist frequency) the tuned
/// Savitzky–Golay window with the reason in its note.
fn butterworth_or_refusal(x: &[f64], rate: f64, freq: f64, hz: f64, why: String) -> Derivatives {
    match butterworth::derivatives(x, rate, hz) {
        Some(mut d) => {
            d.note = format!("{BUTTERWORTH} at {} Hz, zero phase ({why})", hz3(hz));
            d
        }
        None => {
            let mut d = derivatives::derivatives(x, rate, freq);
            d.note = format!(
                "{SAVITZKY_GOLAY}, {} samples: a Butterworth cutoff of {hz} Hz is not below the Nyquist frequency {:.4} Hz",
                2 * d.half_width + 1,
                0.5 * rate
            );
            d
        }
    }
}

/// The `auto` choice (module docs).
fn auto(x: &[f64], rate: f64, freq: f64) -> Derivatives {
    let sigma = derivatives::noise_sd(x);
    let distortion = sine_distortion(x, rate, freq, sigma);
    if distortion <= SINE_DISTORTION {
        let mut d = derivatives::derivatives(x, rate, freq);
        d.note = format!(
            "{SAVITZKY_GOLAY}, {} samples (auto: the displacement is a {freq:.3} Hz sine to {:.2} %)",
            2 * d.half_width + 1,
            100.0 * distortion
        );
        return d;
    }
    let knee = acceleration_knee(x, rate, sigma);
    let cutoff = (CUTOFF_PER_KNEE * knee).clamp(4.0 * freq, butterworth::MAX_CUTOFF_FRACTION * rate);
    butterworth_or_refusal(
        x,
        rate,
        freq,
        cutoff,
        format!(
            "auto: the displacement is {:.1} % off a {} Hz sine; its acceleration stands above the noise up to {} Hz",
            100.0 * distortion,
            hz3(freq),
            hz3(knee)
        ),
    )
}

/// A frequency to three significant digits (19.5, 254, 0.101).
fn hz3(f: f64) -> String {
    let digits = if f >= 100.0 {
        0
    } else if f >= 10.0 {
        1
    } else if f >= 1.0 {
        2
    } else {
        3
    };
    format!("{f:.digits$}")
}

/// rms of what the least-squares sine at `freq` (with a constant) leaves of `x`, the noise
/// `sigma` removed in quadrature, per rms of that sine.
pub fn sine_distortion(x: &[f64], rate: f64, freq: f64, sigma: f64) -> f64 {
    let (rest, sine) = sine_residual(x, rate, freq);
    if sine <= 0.0 {
        return f64::INFINITY;
    }
    (rest * rest - sigma * sigma).max(0.0).sqrt() / sine
}

/// The highest frequency (Hz) at which the spectrum of x's second difference (∝ ẍ) stands
/// [`KNEE_RATIO`] above what white displacement noise gives: σ_x² from the 4th differences, or
/// the level of the top of the band when that is higher (quantised or coloured sensor noise).
/// Differencing first keeps the main frequency's window leakage below the noise. Spectra are
/// averaged over 8 bins before the comparison.
pub fn acceleration_knee(x: &[f64], rate: f64, sigma: f64) -> f64 {
    let n = x.len();
    let d2: Vec<f64> = x.windows(3).map(|w| w[0] - 2.0 * w[1] + w[2]).collect();
    let seg = (n / 8).next_power_of_two().clamp(256, 8192);
    let seg = if seg > d2.len() { (d2.len() / 2).next_power_of_two().max(16) } else { seg };
    let (freq, psd) = crate::car::spectral::welch_psd(&d2, rate, seg);
    if freq.len() < 32 {
        return 0.0;
    }
    // |H|² of the second difference: 16·sin⁴(πf/rate).
    let h2 = |f: f64| 16.0 * (std::f64::consts::PI * f / rate).sin().powi(4);
    let top: Vec<f64> = freq.iter().zip(&psd).filter(|(f, _)| **f >= 0.3 * rate && **f <= 0.45 * rate).map(|(f, p)| p / h2(*f)).collect();
    let top_level = if top.is_empty() { 0.0 } else { super::noise::median(top) };
    let white = (2.0 * sigma * sigma / rate).max(top_level);
    let group = 8;
    let mut knee = 0.0;
    for (fs, ps) in freq[1..].chunks(group).zip(psd[1..].chunks(group)) {
        let f = fs.iter().sum::<f64>() / fs.len() as f64;
        if f > 0.45 * rate {
            break;
        }
        let p = ps.iter().sum::<f64>() / ps.len() as f64;
        let noise = fs.iter().map(|&f| white * h2(f)).sum::<f64>() / fs.len() as f64;
        if p > KNEE_RATIO * noise {
            knee = fs[fs.len() - 1];
        }
    }
    knee
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn parses_and_prints_every_form() {
        for s in ["auto", "savitzky-golay", "savitzky-golay:31", "butterworth:100", "butterworth:12.5"] {
            let m: DerivativeMethod = s.parse().unwrap();
            assert_eq!(m.to_string(), s);
            let j = serde_json::to_string(&m).unwrap();
            assert_eq!(serde_json::from_str::<DerivativeMethod>(&j).unwrap(), m);
        }
        for bad in ["", "butterworth", "butterworth:-3", "butterworth:x", "savitzky-golay:8", "savitzky-golay:5", "spline"] {
            assert!(bad.parse::<DerivativeMethod>().is_err(), "{bad}");
        }
    }

    fn noisy(x: impl Fn(f64) -> f64, rate: f64, n: usize, sd: f64) -> Vec<f64> {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let nd = Normal::new(0.0, sd).unwrap();
        (0..n).map(|i| x(i as f64 / rate) + nd.sample(&mut rng)).collect()
    }

    #[test]
    fn auto_keeps_the_tuned_window_on_a_sine_and_filters_other_waveforms() {
        let rate = 1000.0;
        let sine = noisy(|t| 0.02 * (2.0 * PI * 0.5 * t).sin() + 0.004, rate, 8000, 1e-6);
        let d = DerivativeMethod::Auto.derivatives(&sine, rate, 0.5);
        assert_eq!(d.method, SAVITZKY_GOLAY, "{}", d.note);
        // A triangle (the paper's 0.1-Hz friction test) is 12 % off its sine.
        let tri = |t: f64| 0.02 * (2.0 / PI) * (2.0 * PI * 0.25 * t).sin().asin();
        let x = noisy(tri, rate, 8000, 1e-6);
        let d = DerivativeMethod::Auto.derivatives(&x, rate, 0.25);
        assert_eq!(d.method, BUTTERWORTH, "{}", d.note);
        let c = d.cutoff_hz.unwrap();
        assert!(c > 4.0 * 0.25 && c <= 100.0, "{c}");
    }

    #[test]
    fn the_knee_follows_the_signal_band_not_the_main_frequency() {
        // x = slow sine + a 20 Hz component well above the noise: the knee is at ≥ 20 Hz.
        let rate = 1000.0;
        let x = noisy(|t| 0.01 * (2.0 * PI * 0.5 * t).sin() + 1e-4 * (2.0 * PI * 20.0 * t).sin(), rate, 16000, 1e-6);
        let k = acceleration_knee(&x, rate, derivatives::noise_sd(&x));
        assert!((20.0..40.0).contains(&k), "knee {k}");
        // Without the 20 Hz part the knee is far lower.
        let x = noisy(|t| 0.01 * (2.0 * PI * 0.5 * t).sin(), rate, 16000, 1e-6);
        let k = acceleration_knee(&x, rate, derivatives::noise_sd(&x));
        assert!(k < 10.0, "knee {k}");
    }
}
