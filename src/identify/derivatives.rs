//! Velocity and acceleration from noisy displacement: Savitzky–Golay differentiation (local
//! least-squares polynomial of degree [`SG_ORDER`], evaluated at the sample; shifted windows at
//! the ends, with a sine term there when the window spans a quarter period). The window is the
//! widest (at most 2·[`SG_MAX_HALF_WIDTH`] + 1 samples) whose gain on a sine at the test
//! frequency is within [`SG_BIAS_TOLERANCE`] of exact; that known gain is then divided out, so
//! x, ẋ, ẍ of a sine are unbiased (the inertance read from ẍ is not shrunk) while the noise is
//! averaged over as many samples as possible.
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

pub const SG_ORDER: usize = 4;
pub const SG_BIAS_TOLERANCE: f64 = 0.03;
pub const SG_MAX_HALF_WIDTH: usize = 50;

/// Smoothed displacement, velocity and acceleration of one record.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Derivatives {
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    /// Half-width m of the window (2m + 1 samples).
    pub half_width: usize,
    /// Noise gain of the ẍ estimate: sd(ẍ) = gain_a · sd(x).
    pub gain_a: f64,
    pub gain_v: f64,
    /// [`SAVITZKY_GOLAY`] or [`BUTTERWORTH`].
    #[serde(default)]
    pub method: String,
    /// The Butterworth cutoff, Hz.
    #[serde(default)]
    pub cutoff_hz: Option<f64>,
    /// What was used and why, in a sentence (the fit report's per-test `derivatives`).
    #[serde(default)]
    pub note: String,
}

/// Names of the differentiation methods (`--derivatives`).
pub const SAVITZKY_GOLAY: &str = "savitzky-golay";
pub const BUTTERWORTH: &str = "butterworth";
pub const AUTO: &str = "auto";

/// How x, ẋ, ẍ are read from a sampled displacement (PySINDy's `differentiation_method`):
/// the fit takes any ([`crate::identify::fit::prepare_with`]); the lab's are the
/// [`crate::identify::DerivativeMethod`]s.
pub trait Differentiator: Send + Sync {
    fn name(&self) -> &'static str;
    /// x, ẋ, ẍ of a record sampled at `rate` Hz whose main frequency is `freq` Hz, with the
    /// noise gains of ẋ and ẍ (sd per sd of x).
    fn derivatives(&self, x: &[f64], rate: f64, freq: f64) -> Derivatives;
}

/// Coefficients for derivatives 0, 1, 2 at position `q` of a window of `w` samples, order `p`
/// (per sample step h = 1).
fn coefficients(w: usize, p: usize, q: f64) -> [Vec<f64>; 3] {
    let a = DMatrix::from_fn(w, p + 1, |j, k| (j as f64 - q).powi(k as i32));
    let ata = a.transpose() * &a;
    let inv = ata.try_inverse().unwrap_or_else(|| DMatrix::identity(p + 1, p + 1));
    let pinv = inv * a.transpose(); // (p+1) × w
    let row = |d: usize, fact: f64| -> Vec<f64> {
        if d > p {
            vec![0.0; w]
        } else {
            (0..w).map(|j| fact * pinv[(d, j)]).collect()
        }
    };
    [row(0, 1.0), row(1, 1.0), row(2, 2.0)]
}

/// Gains of the central SG smoother, first and second derivative on a sine of ω·h rad/sample,
/// relative to exact (1 = no bias).
pub fn sine_gains(m: usize, p: usize, wh: f64) -> [f64; 3] {
    let c = coefficients(2 * m + 1, p, m as f64);
    let (mut d0, mut d1, mut d2) = (0.0, 0.0, 0.0);
    for j in 0..2 * m + 1 {
        let s = (j as f64 - m as f64) * wh;
        d0 += c[0][j] * s.cos();
        d1 += c[1][j] * s.sin();
        d2 += c[2][j] * s.cos();
    }
    [d0, d1 / wh, d2 / (-wh * wh)]
}

fn sine_error(m: usize, p: usize, wh: f64) -> f64 {
    sine_gains(m, p, wh).iter().map(|g| (g - 1.0).abs()).fold(0.0, f64::max)
}

/// Half-width chosen for a test at `freq` Hz sampled at `rate` Hz with `n` samples.
pub fn choose_half_width(rate: f64, freq: f64, n: usize) -> usize {
    let wh = 2.0 * std::f64::consts::PI * freq / rate;
    let cap = SG_MAX_HALF_WIDTH.min(n.saturating_sub(1) / 2).max(SG_ORDER / 2 + 1);
    let mut best = SG_ORDER / 2 + 1;
    for m in best..=cap {
        if sine_error(m, SG_ORDER, wh) <= SG_BIAS_TOLERANCE {
            best = m;
        } else {
            break;
        }
    }
    best
}

/// Savitzky–Golay x, ẋ, ẍ of a record sampled at `rate` whose main frequency is `freq`, the
/// window chosen by [`choose_half_width`] and the sine gain at `freq` divided out.
pub fn derivatives(x: &[f64], rate: f64, freq: f64) -> Derivatives {
    let m = choose_half_width(rate, freq, x.len());
    let mut d = savitzky_golay(x, 1.0 / rate, m);
    let g = sine_gains(d.half_width, SG_ORDER.min(2 * d.half_width), 2.0 * std::f64::consts::PI * freq / rate);
    if g.iter().all(|g| (g - 1.0).abs() <= 2.0 * SG_BIAS_TOLERANCE) {
        d.x.iter_mut().for_each(|v| *v /= g[0]);
        d.v.iter_mut().for_each(|v| *v /= g[1]);
        d.a.iter_mut().for_each(|v| *v /= g[2]);
        d.gain_v /= g[1];
        d.gain_a /= g[2];
    }
    sine_ends(x, &mut d, 2.0 * std::f64::consts::PI * freq / rate, rate);
    d
}

/// Shifted-window estimates at the ends: where the window spans ≥ a quarter period the
/// polynomial is biased on the sine (and no gain can be divided out there), so the local
/// basis there is {1, s, s², sin ωs, cos ωs}: exact on the test's sine and on ramps. The
/// start matters: connection simulations begin from its ẋ, ẍ.
fn sine_ends(x: &[f64], d: &mut Derivatives, wh: f64, rate: f64) {
    let m = d.half_width;
    let w = 2 * m + 1;
    let n = x.len();
    if n < w || wh * (w - 1) as f64 <= 0.5 * std::f64::consts::PI || wh >= 1.0 {
        return;
    }
    let coef = |q: f64| -> Option<[Vec<f64>; 3]> {
        let a = DMatrix::from_fn(w, 5, |j, k| {
            let s = j as f64 - q;
            match k {
                0 => 1.0,
                1 => s / m as f64,
                2 => (s / m as f64).powi(2),
                3 => (wh * s).sin(),
                _ => (wh * s).cos(),
            }
        });
        let inv = (a.transpose() * &a).try_inverse()?;
        let pinv = inv * a.transpose();
        let mf = m as f64;
        Some([
            (0..w).map(|j| pinv[(0, j)] + pinv[(4, j)]).collect(),
            (0..w).map(|j| pinv[(1, j)] / mf + pinv[(3, j)] * wh).collect(),
            (0..w).map(|j| 2.0 * pinv[(2, j)] / (mf * mf) - pinv[(4, j)] * wh * wh).collect(),
        ])
    };
    let apply = |c: &[Vec<f64>; 3], from: usize, i: usize, d: &mut Derivatives| {
        let s = |k: usize| (0..w).map(|j| c[k][j] * x[from + j]).sum::<f64>();
        d.x[i] = s(0);
        d.v[i] = s(1) * rate;
        d.a[i] = s(2) * rate * rate;
    };
    for q in 0..m {
        let Some(c) = coef(q as f64) else { return };
        apply(&c, 0, q, d);
        let Some(c) = coef((w - 1 - q) as f64) else { return };
        apply(&c, n - w, n - 1 - q, d);
    }
}

/// Savitzky–Golay x, ẋ, ẍ of a uniformly sampled record (step `h`), half-width `m`.
pub fn savitzky_golay(x: &[f64], h: f64, m: usize) -> Derivatives {
    let n = x.len();
    let m = m.min(n.saturating_sub(1) / 2).max(1);
    let w = 2 * m + 1;
    let p = SG_ORDER.min(w - 1);
    let mut out = Derivatives {
        x: vec![0.0; n],
        v: vec![0.0; n],
        a: vec![0.0; n],
        half_width: m,
        method: SAVITZKY_GOLAY.to_string(),
        ..Derivatives::default()
    };
    if n < w {
        return out;
    }
    let centre = coefficients(w, p, m as f64);
    out.gain_v = centre[1].iter().map(|c| c * c).sum::<f64>().sqrt() / h;
    out.gain_a = centre[2].iter().map(|c| c * c).sum::<f64>().sqrt() / (h * h);
    let apply = |c: &[Vec<f64>; 3], from: usize, i: usize, out: &mut Derivatives| {
        let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
        for j in 0..w {
            let xv = x[from + j];
            s0 += c[0][j] * xv;
            s1 += c[1][j] * xv;
            s2 += c[2][j] * xv;
        }
        out.x[i] = s0;
        out.v[i] = s1 / h;
        out.a[i] = s2 / (h * h);
    };
    for i in m..n - m {
        apply(&centre, i - m, i, &mut out);
    }
    for q in 0..m {
        let c = coefficients(w, p, q as f64);
        apply(&c, 0, q, &mut out);
        let c = coefficients(w, p, (w - 1 - q) as f64);
        apply(&c, n - w, n - 1 - q, &mut out);
    }
    out
}

/// Least squares x ≈ c + a·cos ωt + b·sin ωt over the samples `(0..n).step_by(stride)` by the
/// normal equations, given their (count, Σx, Σx²): (residual sum of squares, [c, a, b]); None
/// when the equations are singular.
fn sine_fit(
    t: &[f64],
    x: &[f64],
    stride: usize,
    w: f64,
    uniform: bool,
    (count, sx, sxx): (f64, f64, f64),
) -> Option<(f64, nalgebra::Vector3<f64>)> {
    let (mut sc, mut ss, mut scc, mut scs, mut sss, mut sxc, mut sxs) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    crate::numerics::phasors(t, stride, w, uniform, |i, c, s| {
        sc += c;
        ss += s;
        scc += c * c;
        scs += c * s;
        sss += s * s;
        sxc += x[i] * c;
        sxs += x[i] * s;
    });
    let m = nalgebra::Matrix3::new(count, sc, ss, sc, scc, scs, ss, scs, sss);
    let r = nalgebra::Vector3::new(sx, sxc, sxs);
    let inv = m.try_inverse()?;
    Some((sxx - (r.transpose() * inv * r)[0], inv * r))
}

/// (rms of what the least-squares sine at `freq` with a constant leaves of `x`, rms of that
/// sine) on a uniform grid at `rate` ([`sine_fit`] over every sample).
pub fn sine_residual(x: &[f64], rate: f64, freq: f64) -> (f64, f64) {
    let n = x.len();
    if n < 4 {
        return (0.0, 0.0);
    }
    let t: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let moments = (n as f64, x.iter().sum(), x.iter().map(|v| v * v).sum());
    match sine_fit(&t, x, 1, 2.0 * std::f64::consts::PI * freq, true, moments) {
        Some((rss, c)) => ((rss.max(0.0) / n as f64).sqrt(), 0.5f64.sqrt() * c[1].hypot(c[2])),
        None => (0.0, 0.0),
    }
}

/// Main frequency of a record, Hz: the frequency of the least-squares sine (with a constant)
/// that fits the record best, searched on a log grid from 0.05 cycles per record to an eighth
/// of the sample rate, then refined by golden section. Works on records shorter than one
/// period (a 1-s record of a 0.3-Hz test), where counting crossings cannot.
pub fn main_frequency(t: &[f64], x: &[f64]) -> f64 {
    let n = x.len();
    if n < 8 {
        return main_frequency_by_crossings(t, x);
    }
    let duration = (t[n - 1] - t[0]).max(1e-12);
    let rate = (n - 1) as f64 / duration;
    let stride = (n / 3000).max(1);
    let uniform = crate::numerics::is_uniform(t);
    let (mut sx, mut sxx, mut count) = (0.0, 0.0, 0.0);
    for i in (0..n).step_by(stride) {
        sx += x[i];
        sxx += x[i] * x[i];
        count += 1.0;
    }
    let moments = (count, sx, sxx);
    let rss = |f: f64| sine_fit(t, x, stride, 2.0 * std::f64::consts::PI * f, uniform, moments).map_or(f64::INFINITY, |(rss, _)| rss);
    let (lo, hi) = ((0.05 / duration).ln(), (rate / 8.0).ln());
    let grid = 400;
    let mut best = (f64::INFINITY, 0usize);
    let fs: Vec<f64> = (0..=grid).map(|k| (lo + (hi - lo) * k as f64 / grid as f64).exp()).collect();
    for (k, &f) in fs.iter().enumerate() {
        let e = rss(f);
        if e < best.0 {
            best = (e, k);
        }
    }
    let (mut a, mut b) = (fs[best.1.saturating_sub(1)], fs[(best.1 + 1).min(grid)]);
    let g = 0.618_033_988_75;
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (rss(c), rss(d));
    for _ in 0..60 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = rss(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = rss(d);
        }
    }
    0.5 * (a + b)
}

/// Main frequency from the spacing of mean crossings, both directions (hysteresis 20 % of the
/// amplitude); fewer than two crossings give 1/(2·duration).
pub fn main_frequency_by_crossings(t: &[f64], x: &[f64]) -> f64 {
    let n = x.len();
    let duration = (t[n - 1] - t[0]).max(1e-12);
    let mean = x.iter().sum::<f64>() / n as f64;
    let amp = x.iter().fold(0.0f64, |a, v| a.max((v - mean).abs()));
    let band = 0.2 * amp;
    let mut crossings = Vec::new();
    let mut side = 0i8; // last side visited beyond the band
    for i in 0..n {
        let d = x[i] - mean;
        if d < -band {
            if side == 1 {
                crossings.push(t[i]);
            }
            side = -1;
        } else if d > band {
            if side == -1 {
                crossings.push(t[i]);
            }
            side = 1;
        }
    }
    if crossings.len() >= 2 {
        (crossings.len() - 1) as f64 / (2.0 * (crossings[crossings.len() - 1] - crossings[0]))
    } else {
        0.5 / duration
    }
}

/// Robust sd of white noise on a smooth record: MAD of the 4th differences (var 70·σ²), which
/// ignores steps and the smooth signal (error ~ (ωh)⁴ of its amplitude).
pub fn noise_sd(y: &[f64]) -> f64 {
    if y.len() < 8 {
        return 0.0;
    }
    let mut d: Vec<f64> = y.windows(5).map(|w| (w[0] - 4.0 * w[1] + 6.0 * w[2] - 4.0 * w[3] + w[4]).abs()).collect();
    let k = d.len() / 2;
    d.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    1.4826 * d[k] / 70f64.sqrt()
}

/// Least-squares solve of a small dense system (used by the fitter too).
pub fn solve_spd(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    a.clone().cholesky().map(|c| c.solve(b)).or_else(|| a.clone().lu().solve(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_a_quartic_and_accurate_on_a_sine() {
        let h = 1e-3;
        let x: Vec<f64> = (0..200).map(|i| (i as f64 * h).powi(4)).collect();
        let d = savitzky_golay(&x, h, 10);
        for i in [0, 5, 100, 199] {
            let t = i as f64 * h;
            assert!((d.a[i] - 12.0 * t * t).abs() < 1e-6, "{i}: {} vs {}", d.a[i], 12.0 * t * t);
            assert!((d.v[i] - 4.0 * t.powi(3)).abs() < 1e-8);
        }
        let f = 15.0;
        let m = choose_half_width(1000.0, f, 1000);
        assert!(m >= 16, "m = {m}");
        let w = 2.0 * std::f64::consts::PI * f;
        let x: Vec<f64> = (0..1000).map(|i| (w * i as f64 * h).sin()).collect();
        let d = derivatives(&x, 1000.0, f);
        let amp = d.a[200..800].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!((amp / (w * w) - 1.0).abs() < 1e-3, "{}", amp / (w * w));
    }

    #[test]
    fn frequency_and_noise_estimates() {
        let t: Vec<f64> = (0..5000).map(|i| i as f64 * 1e-3).collect();
        let x: Vec<f64> = t.iter().map(|t| (2.0 * std::f64::consts::PI * 3.0 * t).sin()).collect();
        assert!((main_frequency(&t, &x) - 3.0).abs() < 0.01);
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let nd = Normal::new(0.0, 2.0).unwrap();
        let y: Vec<f64> = x.iter().map(|v| 1000.0 * v + 400.0 * v.signum() + nd.sample(&mut rng)).collect();
        let s = noise_sd(&y);
        assert!((s - 2.0).abs() < 0.15, "{s}");
    }
}
