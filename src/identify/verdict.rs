//! Is the model adequate, and if not, what does the residual follow?
//!
//! - **Noise floor by cycles** (Pintelon & Schoukens, *System Identification*, 2012, ch. 2):
//!   the tests are periodic, so whatever the model misses repeats from cycle to cycle while the
//!   noise does not. The difference of the residual with itself k periods later (k chosen so
//!   k·period falls on a sample, else interpolated) holds noise only; its robust variance
//!   gives σ per test. The high-pass estimate (4th differences of the force, displacement
//!   noise carried through b·ẍ and C2·ẋ) stays as a cross-check; their disagreement is a
//!   finding (drift or heating makes cycles differ; impacts fool the high-pass).
//! - **Structure checks** on the residual, each stated with its limit: the level (NRMSE
//!   against the floor), whiteness against the noise's own colour (the residual's ACF against
//!   the ACF of the cycle differences, which hold the same noise), and independence of x, ẋ, ẍ
//!   (share of the residual's variance that bin means on each explain, beyond what noise
//!   gives). `adequate` needs all of them.
//! - **Signature**: which of x, ẋ, ẍ, t, the test, a fixed frequency, the force itself the
//!   residual follows, odd or even, and a sparse regression (STLSQ, Brunton, Proctor & Kutz,
//!   PNAS 2016) over generic probe terms, stable over bootstrap resamples of the tests, whose
//!   surviving terms are proposed as a ready custom effect.
use super::fit::Prepared;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// NRMSE within this factor of the floor passes the level check (error variance ≤ 1.44× noise).
pub const LEVEL_FACTOR: f64 = 1.2;
/// A variable's bin means may explain at most this share of the noise variance (beyond chance).
pub const STRUCTURE_SHARE: f64 = 0.1;
/// Bins per variable for the independence check.
pub const BINS: usize = 24;
/// Lags of the whiteness comparison, and its band in standard deviations.
pub const ACF_LAGS: usize = 20;
pub const WHITENESS_SD: f64 = 3.5;
/// A probe term must contribute at least this fraction of the residual RMS (STLSQ threshold).
pub const PROBE_THRESHOLD: f64 = 0.08;
/// Bootstrap resamples of the tests for the probe regression, and the share a term must survive.
pub const PROBE_BOOTSTRAP: usize = 16;
pub const PROBE_STABILITY: f64 = 0.75;

/// Noise of one test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestNoise {
    pub file: String,
    /// σ of the residual's cycle-to-cycle variation, N (None: fewer than two cycles).
    pub sigma_cycles: Option<f64>,
    /// σ from the high-pass estimate, N.
    pub sigma_highpass: f64,
    /// Periods between the compared samples, and the fractional sample offset interpolated.
    pub periods: usize,
    pub offset: f64,
}

impl TestNoise {
    /// The σ the verdict uses (see [`NoiseFloor::nrmse`]).
    pub fn sigma(&self) -> f64 {
        self.sigma_cycles.map_or(self.sigma_highpass, |c| c.min(self.sigma_highpass))
    }
}

/// The noise floor, as an NRMSE, by both estimates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseFloor {
    /// What the verdict uses: per test the smaller of the cycle and high-pass estimates (each is
    /// fooled only upwards: by disturbances not locked to the motion, by impacts), the
    /// high-pass alone where a test has fewer than two cycles.
    pub nrmse: f64,
    /// From cycles (the high-pass for tests with fewer than two cycles; NaN if no test has
    /// two), and from the high-pass alone.
    pub cycles: f64,
    pub highpass: f64,
    pub tests: Vec<TestNoise>,
    /// What the two estimates say together, in words.
    pub note: String,
}

/// One stated check of the residual.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    pub name: String,
    pub statistic: f64,
    pub limit: f64,
    pub pass: bool,
    pub what: String,
}

/// A variable the residual follows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Follows {
    /// "x", "v", "a", "t", "test" (a constant per test), "force" (scales with the force per test),
    /// or "fixed_frequency".
    pub variable: String,
    /// Share of the residual variance it explains (0..1).
    pub share: f64,
    /// "odd", "even" or "mixed" (x, v, a only).
    pub parity: Option<String>,
}

/// A custom effect the probe regression proposes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Proposal {
    /// Ready for `--custom` / the page's editor.
    pub definition: String,
    pub terms: Vec<String>,
    /// Share of bootstrap resamples of the tests in which each term survived.
    pub stability: Vec<f64>,
    /// NRMSE of the model with the proposal fitted jointly (filled by the diagnosis).
    pub nrmse: Option<f64>,
}

/// What the residual follows (SPEC `signature`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Signature {
    /// Largest first.
    pub follows: Vec<Follows>,
    /// Residual amplitude at 1…7× the test frequency, relative to the first (pooled).
    pub harmonics: Vec<f64>,
    /// A line at one frequency, Hz, common to the tests and not a harmonic of them.
    pub fixed_frequency: Option<f64>,
    /// Correlation of each test's excess error with its frequency and with its peak speed.
    pub trend_with_frequency: f64,
    pub trend_with_speed: f64,
    /// In words, and the kind of term that would fit it ("consistent with", never a mechanism).
    pub words: String,
    pub term_kind: String,
    pub proposal: Option<Proposal>,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let k = v.len() / 2;
    v.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    v[k]
}

/// Median of χ²₁ (robust variance of Gaussian samples = median(d²)/this).
const MEDIAN_CHI2_1: f64 = 0.454_936_4;

/// Cubic Lagrange weights at u ∈ [0, 1) on the nodes −1, 0, 1, 2.
pub(crate) fn lagrange4(u: f64) -> [f64; 4] {
    [
        -u * (u - 1.0) * (u - 2.0) / 6.0,
        (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0,
        -(u + 1.0) * u * (u - 2.0) / 2.0,
        (u + 1.0) * u * (u - 1.0) / 6.0,
    ]
}

/// Cycle differences of residual `r` (on `s.full`): d_i = r_i − r(t_i + k·T), the later value
/// by cubic interpolation when k·T is not a whole number of samples (error ~ h⁴·r'''' even for
/// a large smooth residual), normalised to the noise σ (white-noise variance factor 1 + Σw²).
/// Returns (σ, the differences for the whiteness check, periods k, fractional offset). The
/// whiteness check takes the nearest-sample differences (r_i − r_{i+round(kP)}): interpolation
/// would correlate neighbouring differences (Σ w_k·w_{k+1}) and look like colour.
pub fn cycle_differences(s: &Prepared, r: &[f64]) -> Option<(f64, Vec<f64>, usize, f64)> {
    let n = r.len();
    let per = s.rate / s.freq;
    let cycles = (n as f64 / per).floor() as usize;
    if cycles < 2 || per < 4.0 {
        return None;
    }
    // k·T closest to a whole number of samples.
    let (k, lag, u) = (1..cycles)
        .map(|k| {
            let l = k as f64 * per;
            let u = l - l.floor();
            (k, l.floor() as usize, u)
        })
        .min_by(|a, b| (a.2.min(1.0 - a.2)).total_cmp(&b.2.min(1.0 - b.2)))?;
    let exact = u.min(1.0 - u) < 1e-6;
    let (lag, u) = if exact && u > 0.5 { (lag + 1, 0.0) } else { (lag, u) };
    let wts = if exact { [0.0, 1.0, 0.0, 0.0] } else { lagrange4(u) };
    let factor = 1.0 + wts.iter().map(|w| w * w).sum::<f64>();
    let mut d = Vec::new();
    let mut nearest = Vec::new();
    let near = if u > 0.5 { lag + 1 } else { lag };
    for i in 0..n {
        let j = i + lag;
        if j + 2 >= n || j < 1 || s.full.w[i] == 0.0 || (j - 1..=j + 2).any(|q| s.full.w[q] == 0.0) {
            continue;
        }
        let other: f64 = (0..4).map(|q| wts[q] * r[j - 1 + q]).sum();
        d.push((r[i] - other) / factor.sqrt());
        nearest.push((r[i] - r[i + near]) / std::f64::consts::SQRT_2);
    }
    if d.len() < 20 {
        return None;
    }
    let sigma = (median(d.iter().map(|v| v * v).collect()) / MEDIAN_CHI2_1).sqrt();
    Some((sigma, nearest, k, u))
}

/// Residuals of each test on its `full` grid, zero where the sample is not used.
pub fn residuals(tests: &[Prepared], forces: &[Vec<f64>]) -> Vec<Vec<f64>> {
    tests
        .iter()
        .zip(forces)
        .map(|(s, f)| (0..s.full.len()).map(|i| if s.full.w[i] > 0.0 { s.full.f[i] - f[i] } else { 0.0 }).collect())
        .collect()
}

fn sum_sq_force(s: &Prepared) -> f64 {
    (0..s.full.len()).map(|i| (s.full.w[i] * s.full.f[i]).powi(2)).sum()
}

fn used(s: &Prepared) -> f64 {
    s.full.w.iter().map(|w| w * w).sum::<f64>().max(1.0)
}

/// Noise floor of a fit whose residuals are `res`; `highpass` is each test's high-pass σ, N.
pub fn noise_floor(tests: &[Prepared], res: &[Vec<f64>], highpass: &[f64]) -> (NoiseFloor, Vec<Option<Vec<f64>>>) {
    let (mut num, mut num_c, mut num_h, mut den) = (0.0, 0.0, 0.0, 0.0);
    let mut per_test = Vec::new();
    let mut diffs = Vec::new();
    for ((s, r), &hp) in tests.iter().zip(res).zip(highpass) {
        let n = used(s);
        let ff = sum_sq_force(s);
        den += ff;
        num_h += n * hp * hp;
        let c = cycle_differences(s, r);
        let sigma_c = c.as_ref().map(|c| c.0);
        num_c += n * sigma_c.unwrap_or(hp).powi(2);
        // The smaller of the two: cycles count disturbances not locked to the motion as noise,
        // the high-pass counts impacts and friction steps as noise; neither errs low.
        let sigma = sigma_c.map_or(hp, |c| c.min(hp));
        num += n * sigma * sigma;
        per_test.push(TestNoise {
            file: s.file.clone(),
            sigma_cycles: sigma_c,
            sigma_highpass: hp,
            periods: c.as_ref().map(|c| c.2).unwrap_or(0),
            offset: c.as_ref().map(|c| c.3).unwrap_or(0.0),
        });
        diffs.push(c.map(|c| c.1));
    }
    let nrmse = (num / den.max(1e-300)).sqrt();
    let any_cycles = per_test.iter().any(|t| t.sigma_cycles.is_some());
    let cycles = if any_cycles { (num_c / den.max(1e-300)).sqrt() } else { f64::NAN };
    let highpass = (num_h / den.max(1e-300)).sqrt();
    // Compare on the tests that have both.
    let (mut a, mut b) = (0.0, 0.0);
    for t in &per_test {
        if let Some(c) = t.sigma_cycles {
            a += c * c;
            b += t.sigma_highpass * t.sigma_highpass;
        }
    }
    let ratio = if b > 0.0 { (a / b).sqrt() } else { f64::NAN };
    let note = if !ratio.is_finite() {
        "no test has two whole cycles: the floor is the high-pass estimate only".to_string()
    } else if ratio > 1.3 {
        format!(
            "the residual varies from cycle to cycle {ratio:.2}× more than the high-pass noise: consistent with drift within tests (heating, wear) or a disturbance not locked to the motion"
        )
    } else if ratio < 1.0 / 1.3 {
        format!(
            "the high-pass noise is {:.2}× the cycle-to-cycle variation: consistent with sharp periodic events (impacts, friction steps) that a high-pass counts as noise",
            1.0 / ratio
        )
    } else {
        format!("the cycle-to-cycle and high-pass estimates agree ({ratio:.2}×)")
    };
    (NoiseFloor { nrmse, cycles, highpass, tests: per_test, note }, diffs)
}

fn acf(x: &[f64], lags: usize) -> Vec<f64> {
    let n = x.len();
    if n < lags + 2 {
        return vec![0.0; lags];
    }
    let m = x.iter().sum::<f64>() / n as f64;
    let c0: f64 = x.iter().map(|v| (v - m).powi(2)).sum::<f64>().max(1e-300);
    (1..=lags).map(|k| x.windows(k + 1).map(|w| (w[0] - m) * (w[k] - m)).sum::<f64>() / c0).collect()
}

/// Binned means of `z` (noise units) on a variable pooled over the tests: share of the
/// variance explained beyond chance, and odd / even energies (symmetric bins). `n_over_neff`:
/// samples per effectively independent sample (each bin mean of noise alone then explains
/// about that much).
fn binned(u: &[f64], z: &[f64], n_over_neff: f64) -> (f64, f64, f64) {
    let umax = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if umax <= 0.0 || z.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let mut sum = vec![0.0; BINS];
    let mut cnt = vec![0.0; BINS];
    for (&ui, &zi) in u.iter().zip(z) {
        let b = (((ui / umax + 1.0) * 0.5 * BINS as f64).floor() as usize).min(BINS - 1);
        sum[b] += zi;
        cnt[b] += 1.0;
    }
    let total: f64 = z.iter().map(|v| v * v).sum::<f64>().max(1e-300);
    let mean: Vec<f64> = (0..BINS).map(|b| if cnt[b] > 0.0 { sum[b] / cnt[b] } else { 0.0 }).collect();
    let explained: f64 = (0..BINS).map(|b| cnt[b] * mean[b] * mean[b]).sum();
    let nonempty = cnt.iter().filter(|c| **c > 0.0).count() as f64;
    // Under noise alone each bin mean has variance σ²·(n/n_eff)/count: chance explains ≈ bins·n/n_eff.
    let chance = nonempty * n_over_neff;
    let (mut odd, mut even) = (0.0, 0.0);
    for b in 0..BINS / 2 {
        let (p, q) = (BINS - 1 - b, b);
        let c = cnt[p].min(cnt[q]);
        odd += c * (mean[p] - mean[q]).powi(2) / 2.0;
        even += c * (mean[p] + mean[q]).powi(2) / 2.0;
    }
    (((explained - chance) / total).max(0.0), odd, even)
}

fn parity(odd: f64, even: f64) -> String {
    if odd >= 3.0 * even {
        "odd".into()
    } else if even >= 3.0 * odd {
        "even".into()
    } else {
        "mixed".into()
    }
}

/// Share of the residual explained by one column with a coefficient of its own in each test,
/// beyond what one coefficient common to all tests explains (that part the model's own
/// parameters could take): what *differs* between tests.
fn per_test_share(res: &[Vec<f64>], col: impl Fn(usize, usize) -> f64, tests: &[Prepared]) -> f64 {
    let (mut expl, mut tot) = (0.0, 0.0);
    let (mut all_cc, mut all_cr) = (0.0, 0.0);
    for (k, (s, r)) in tests.iter().zip(res).enumerate() {
        let (mut cc, mut cr, mut rr) = (0.0, 0.0, 0.0);
        for i in 0..r.len() {
            if s.full.w[i] == 0.0 {
                continue;
            }
            let c = col(k, i);
            cc += c * c;
            cr += c * r[i];
            rr += r[i] * r[i];
        }
        if cc > 0.0 {
            expl += cr * cr / cc;
        }
        all_cc += cc;
        all_cr += cr;
        tot += rr;
    }
    let common = if all_cc > 0.0 { all_cr * all_cr / all_cc } else { 0.0 };
    ((expl - common) / tot.max(1e-300)).max(0.0)
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    if a.len() < 3 {
        return 0.0;
    }
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa <= 0.0 || sbb <= 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}

/// Amplitude of `r` at frequency `f` over the test (least squares on sin/cos). `uniform`:
/// `s.full.t` is on one grid ([`crate::numerics::is_uniform`]), so the phasor is rotated.
fn line_power(s: &Prepared, r: &[f64], f: f64, uniform: bool) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f;
    let (mut sc, mut ss) = (0.0, 0.0);
    let mut n = 0.0;
    let m = r.len().min(s.full.t.len());
    crate::numerics::phasors(&s.full.t[..m], 1, w, uniform, |i, c, si| {
        if s.full.w[i] != 0.0 {
            sc += r[i] * c;
            ss += r[i] * si;
            n += 1.0;
        }
    });
    if n == 0.0 {
        0.0
    } else {
        4.0 * (sc * sc + ss * ss) / (n * n)
    }
}

/// A line common to the tests at a frequency that is no harmonic of theirs (mains hum,
/// a pump, a fan): (Hz, share of residual variance at it, pooled over the tests that see it).
/// A test does not see a frequency within 1.5 resolution cells of one of its own harmonics
/// (up to 12×: its own structure would pass for a line): such a test is left out there, and a
/// line must stand in every other test, at least half of them (50 Hz is the 10th harmonic of a
/// 5 Hz test, and the second generator's hum campaign went unnamed while any test's harmonic
/// excluded a frequency for all of them).
/// `uniform`: per test, whether `full.t` is on one grid ([`crate::numerics::is_uniform`]).
fn fixed_line(tests: &[Prepared], res: &[Vec<f64>], uniform: &[bool]) -> Option<(f64, f64)> {
    let max_f = tests.iter().map(|s| s.rate / 2.5).fold(f64::INFINITY, f64::min).min(400.0);
    let durations: Vec<f64> =
        tests.iter().map(|s| s.full.t.last().copied().unwrap_or(0.0) - s.full.t.first().copied().unwrap_or(0.0)).collect();
    let resolution = 1.0 / durations.iter().cloned().fold(f64::INFINITY, f64::min).max(0.1);
    let step = (resolution / 2.0).max(0.05);
    // Per test: samples used and residual variance (the same at every frequency).
    let used_var: Vec<(f64, f64)> = tests
        .iter()
        .zip(res)
        .map(|(s, r)| {
            let n = s.full.w.iter().filter(|w| **w > 0.0).count().max(1) as f64;
            (n, r.iter().map(|v| v * v).sum::<f64>() / n)
        })
        .collect();
    let sees = |s: &Prepared, f: f64| !(1..=12).any(|h| (f - h as f64 * s.freq).abs() < 1.5 * resolution);
    let least = tests.len().div_ceil(2).max(1);
    // Pooled share at f over the tests that see it; None when fewer than `least` do, or when
    // `everywhere` and one of them lacks the line.
    let share_at = |f: f64, everywhere: bool| -> Option<f64> {
        let (mut p, mut tot, mut seen) = (0.0, 0.0, 0);
        for (((s, r), &u), &(n, var)) in tests.iter().zip(res).zip(uniform).zip(&used_var) {
            if !sees(s, f) {
                continue;
            }
            let pw = line_power(s, r, f, u) / 2.0; // variance of a sinusoid = amplitude²/2
            if everywhere && pw <= 0.05 * var {
                return None; // a line must be in every test that sees it
            }
            p += pw * n;
            tot += var * n;
            seen += 1;
        }
        (seen >= least).then(|| p / tot.max(1e-300))
    };
    let mut best: Option<(f64, f64)> = None;
    let mut f = 2.0;
    while f < max_f {
        if let Some(share) = share_at(f, true) {
            if best.is_none_or(|b| share > b.1) {
                best = Some((f, share));
            }
        }
        f += step;
    }
    // Refine around the best with a finer step.
    let (f0, _) = best?;
    let mut refined = best?;
    let mut g = f0 - step;
    while g <= f0 + step {
        if let Some(share) = share_at(g, false) {
            if share > refined.1 {
                refined = (g, share);
            }
        }
        g += step / 20.0;
    }
    (refined.1 >= 0.2).then_some(refined)
}

/// Structure checks of a residual (the verdict's "adequate" needs every check to pass).
pub fn checks(tests: &[Prepared], res: &[Vec<f64>], floor: &NoiseFloor, diffs: &[Option<Vec<f64>>], nrmse: f64, n_eff: f64) -> Vec<Check> {
    let mut out = vec![Check {
        name: "level".into(),
        statistic: nrmse / floor.nrmse.max(1e-300),
        limit: LEVEL_FACTOR,
        pass: nrmse <= LEVEL_FACTOR * floor.nrmse,
        what: format!(
            "NRMSE {nrmse:.5} against the noise floor {:.5}: {:.2}× (at most {LEVEL_FACTOR}× passes: model error at most {:.0} % of the noise variance)",
            floor.nrmse,
            nrmse / floor.nrmse.max(1e-300),
            (LEVEL_FACTOR * LEVEL_FACTOR - 1.0) * 100.0
        ),
    }];
    // Whiteness against the noise's own colour: per test, the residual's ACF against the ACF
    // of its cycle differences (noise only), each with Bartlett's variance (1 + 2Σρ²)/n of the
    // noise; 3.5 sd keeps the chance of a false alarm over ~100 lag-test pairs near 5 %.
    let mut worst: Option<(f64, usize, String)> = None;
    for ((s, r), d) in tests.iter().zip(res).zip(diffs) {
        let Some(d) = d else { continue };
        let rr: Vec<f64> = r.iter().zip(&s.full.w).filter(|(_, w)| **w > 0.0).map(|(v, _)| *v).collect();
        let (ar, ad) = (acf(&rr, ACF_LAGS), acf(d, ACF_LAGS));
        let bartlett = 1.0 + 2.0 * ad.iter().map(|p| p * p).sum::<f64>();
        let sd = (bartlett / rr.len().max(1) as f64 + bartlett / d.len().max(1) as f64).sqrt();
        for k in 0..ACF_LAGS {
            let z = (ar[k] - ad[k]).abs() / (WHITENESS_SD * sd);
            if worst.as_ref().is_none_or(|w| z > w.0) {
                worst = Some((z, k + 1, s.file.clone()));
            }
        }
    }
    if let Some((z, lag, file)) = worst {
        out.push(Check {
            name: "whiteness".into(),
            statistic: z,
            limit: 1.0,
            pass: z <= 1.0,
            what: format!(
                "the residual's autocorrelation against the noise's own (from cycle differences), lags 1–{ACF_LAGS}: largest gap {z:.2}× the {WHITENESS_SD}-sd band (lag {lag}, {file}); at most 1 passes"
            ),
        });
    }
    // Independence of x, ẋ, ẍ.
    let (u, z) = pooled(tests, res, floor);
    let n = z.len() as f64;
    let ratio = (n / n_eff.max(1.0)).max(1.0);
    let total_z: f64 = z.iter().map(|v| v * v).sum::<f64>() / n.max(1.0);
    for (name, col) in [("x", 0usize), ("v", 1), ("a", 2)] {
        let (share, _, _) = binned(&u[col], &z, ratio);
        // share of the residual variance → in noise variance units
        let of_noise = share * total_z;
        out.push(Check {
            name: format!("independent of {name}"),
            statistic: of_noise,
            limit: STRUCTURE_SHARE,
            pass: of_noise <= STRUCTURE_SHARE,
            what: format!(
                "bin means of the residual on {} explain {:.1} % of the noise variance beyond chance (at most {:.0} % passes)",
                match name {
                    "x" => "x",
                    "v" => "ẋ",
                    _ => "ẍ",
                },
                100.0 * of_noise,
                100.0 * STRUCTURE_SHARE
            ),
        });
    }
    out
}

/// x, v, a and the residual in noise units, pooled over the used samples of every test.
fn pooled(tests: &[Prepared], res: &[Vec<f64>], floor: &NoiseFloor) -> ([Vec<f64>; 3], Vec<f64>) {
    let mut u: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut z = Vec::new();
    for ((s, r), tn) in tests.iter().zip(res).zip(&floor.tests) {
        let sigma = tn.sigma().max(1e-12);
        for i in 0..r.len() {
            if s.full.w[i] == 0.0 {
                continue;
            }
            u[0].push(s.full.x[i]);
            // Velocity on a signed log scale (1 mm/s knee): what happens at low speed (friction
            // near reversals) gets bins of its own instead of sharing the central one.
            let v = s.full.v[i];
            u[1].push(v.signum() * (1.0 + v.abs() / 1e-3).ln());
            u[2].push(s.full.a[i]);
            z.push(r[i] / sigma);
        }
    }
    (u, z)
}

/// What the residual follows (see the module doc). `model_force` per test on `full`.
pub fn signature(tests: &[Prepared], res: &[Vec<f64>], floor: &NoiseFloor, model_force: &[Vec<f64>], n_eff: f64) -> Signature {
    let (u, z) = pooled(tests, res, floor);
    let n = z.len() as f64;
    let ratio = (n / n_eff.max(1.0)).max(1.0);
    let mut follows = Vec::new();
    for (name, col) in [("x", 0usize), ("v", 1), ("a", 2)] {
        let (share, odd, even) = binned(&u[col], &z, ratio);
        follows.push(Follows { variable: name.into(), share, parity: Some(parity(odd, even)) });
    }
    let t_share =
        per_test_share(res, |k, i| tests[k].full.t[i] - 0.5 * (tests[k].full.t[0] + tests[k].full.t[tests[k].full.len() - 1]), tests);
    follows.push(Follows { variable: "t".into(), share: t_share, parity: None });
    let c_share = per_test_share(res, |_, _| 1.0, tests);
    follows.push(Follows { variable: "test".into(), share: c_share, parity: None });
    let f_share = per_test_share(res, |k, i| model_force[k][i], tests);
    follows.push(Follows { variable: "force".into(), share: f_share, parity: None });
    let uniform: Vec<bool> = tests.iter().map(|s| crate::numerics::is_uniform(&s.full.t)).collect();
    let line = fixed_line(tests, res, &uniform);
    if let Some((_, share)) = line {
        follows.push(Follows { variable: "fixed_frequency".into(), share, parity: None });
    }
    follows.sort_by(|a, b| b.share.total_cmp(&a.share));
    // Harmonics of the test frequency, pooled (relative to the first).
    let mut harmonics = vec![0.0; 7];
    for ((s, r), &u) in tests.iter().zip(res).zip(&uniform) {
        for (h, slot) in harmonics.iter_mut().enumerate() {
            *slot += line_power(s, r, (h + 1) as f64 * s.freq, u).sqrt();
        }
    }
    let h1 = harmonics[0].max(1e-300);
    harmonics.iter_mut().for_each(|h| *h /= h1);
    // Excess error per test against frequency and peak speed.
    let mut excess = Vec::new();
    let mut freq = Vec::new();
    let mut speed = Vec::new();
    for ((s, r), tn) in tests.iter().zip(res).zip(&floor.tests) {
        let n = used(s);
        let sigma = tn.sigma();
        excess.push(r.iter().map(|v| v * v).sum::<f64>() / n - sigma * sigma);
        freq.push(s.freq);
        speed.push(s.full.v.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    }
    let trend_with_frequency = pearson(&excess, &freq);
    let trend_with_speed = pearson(&excess, &speed);
    let (words, term_kind) = describe(&follows, line.map(|l| l.0), trend_with_frequency, trend_with_speed);
    Signature {
        follows,
        harmonics,
        fixed_frequency: line.map(|l| l.0),
        trend_with_frequency,
        trend_with_speed,
        words,
        term_kind,
        proposal: None,
    }
}

fn describe(follows: &[Follows], line: Option<f64>, tf: f64, ts: f64) -> (String, String) {
    let Some(top) = follows.first().filter(|f| f.share >= 0.05) else {
        return (
            "the residual follows none of x, ẋ, ẍ, t, the test or a fixed frequency clearly".into(),
            "a term with memory (history-dependent), or noise that is not stationary".into(),
        );
    };
    let pct = |f: &Follows| format!("{:.0} %", 100.0 * f.share);
    let mut parts: Vec<String> = follows
        .iter()
        .filter(|f| f.share >= 0.05)
        .take(3)
        .map(|f| {
            let line_words =
                format!("a fixed frequency, {:.2} Hz, in every test that is not at a harmonic of it", line.unwrap_or(f64::NAN));
            let what = match f.variable.as_str() {
                "x" => "the displacement x",
                "v" => "the velocity ẋ",
                "a" => "the acceleration ẍ",
                "t" => "time within each test",
                "test" => "a constant that differs from test to test",
                "force" => "the force itself, by a different factor in each test",
                _ => line_words.as_str(),
            };
            let par = f.parity.as_ref().map(|p| format!(", {p}")).unwrap_or_default();
            format!("{what} ({}{par})", pct(f))
        })
        .collect();
    if tf.abs() > 0.7 {
        parts.push(format!("the excess error {} with the test frequency (r = {tf:+.2})", if tf > 0.0 { "grows" } else { "falls" }));
    } else if ts.abs() > 0.7 {
        parts.push(format!("the excess error {} with the peak speed (r = {ts:+.2})", if ts > 0.0 { "grows" } else { "falls" }));
    }
    let words = format!("the residual follows {}", parts.join("; "));
    let kind = match (top.variable.as_str(), top.parity.as_deref()) {
        ("x", Some("odd")) => "consistent with a spring-like force odd in x (k·x, k3·x³: a gas charge or an end stop)".to_string(),
        ("x", Some("even")) => "consistent with a force even in x (x², |x|: a one-sided preload, or friction that depends on position when it also changes sign with ẋ)".to_string(),
        ("x", _) => "consistent with a position-dependent force (terms in x, x², x³, possibly times sign(ẋ))".to_string(),
        ("v", Some("odd")) => "consistent with a friction or damping law of another shape in ẋ (a friction that changes with speed near reversals, ẋ³, ẋ·|ẋ|^n, tanh)".to_string(),
        ("v", _) => "consistent with a force even in ẋ (ẋ², |ẋ|), which no passive loss gives: check the sign conventions (eq. 14 as printed)".to_string(),
        ("a", _) => "consistent with an inertia-like term that differs between tests (a mass or compliance effect)".to_string(),
        ("t", _) => "consistent with a drift within each test (heating, a creeping zero)".to_string(),
        ("test", _) => "consistent with a load-cell zero that changes between tests".to_string(),
        ("force", _) => "consistent with a force-channel gain that differs between tests (amplifier range, calibration)".to_string(),
        _ => format!(
            "consistent with a disturbance at {:.2} Hz picked up by the force channel (mains, a pump): a·sin(2π·f0·t) + c·cos(2π·f0·t)",
            line.unwrap_or(f64::NAN)
        ),
    };
    (words, kind)
}

/// Generic probe terms (SPEC expression syntax) for the sparse regression.
fn probe_terms(line: Option<f64>) -> Vec<String> {
    let mut t: Vec<String> = [
        "x",
        "x^3",
        "x*abs(x)",
        "x^2",
        "abs(x)",
        "v^3",
        "abs(v)",
        "v^2",
        "x*v",
        "abs(x)*v",
        "x^2*sign(v)",
        "abs(x)*sign(v)",
        "a*abs(x)",
        "t",
        "t*v",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    if let Some(f) = line {
        let w = 2.0 * std::f64::consts::PI * f;
        t.push(format!("sin({w:.7}*t)"));
        t.push(format!("cos({w:.7}*t)"));
    }
    t
}

fn probe_value(term: &str, x: f64, v: f64, a: f64, t: f64) -> f64 {
    let sg = |u: f64| {
        if u > 0.0 {
            1.0
        } else if u < 0.0 {
            -1.0
        } else {
            0.0
        }
    };
    match term {
        "x" => x,
        "x^3" => x * x * x,
        "x*abs(x)" => x * x.abs(),
        "x^2" => x * x,
        "abs(x)" => x.abs(),
        "v^3" => v * v * v,
        "abs(v)" => v.abs(),
        "v^2" => v * v,
        "x*v" => x * v,
        "abs(x)*v" => x.abs() * v,
        "x^2*sign(v)" => x * x * sg(v),
        "abs(x)*sign(v)" => x.abs() * sg(v),
        "a*abs(x)" => a * x.abs(),
        "t" => t,
        "t*v" => t * v,
        s => {
            // sin(W*t) / cos(W*t)
            let w: f64 = s[4..s.len() - 3].parse().unwrap_or(0.0);
            if s.starts_with("sin") {
                (w * t).sin()
            } else {
                (w * t).cos()
            }
        }
    }
}

/// The paper's own terms (eq. 14: ẍ, ẋ, ẋ|ẋ|, sign ẋ, a constant), always in the regression
/// and never thresholded, so a probe term does not stand in for a readjusted b, C1, C2, f0.
const KEPT: usize = 5;

fn kept_value(j: usize, v: f64, a: f64) -> f64 {
    match j {
        0 => a,
        1 => v,
        2 => v * v.abs(),
        3 => crate::effects::smooth_sign(v),
        _ => 1.0,
    }
}

/// STLSQ on one set of rows: indexes of surviving probe terms (after the [`KEPT`] columns)
/// and their coefficients.
fn stlsq(cols: &[Vec<f64>], y: &[f64], rows: &[usize]) -> Vec<(usize, f64)> {
    let k = cols.len();
    let rms_y = (rows.iter().map(|&i| y[i] * y[i]).sum::<f64>() / rows.len().max(1) as f64).sqrt().max(1e-300);
    let scale: Vec<f64> = cols.iter().map(|c| (rows.iter().map(|&i| c[i] * c[i]).sum::<f64>() / rows.len().max(1) as f64).sqrt()).collect();
    let mut active: Vec<usize> = (0..k).filter(|&j| scale[j] > 0.0).collect();
    for _ in 0..10 {
        if active.iter().all(|&j| j < KEPT) {
            return Vec::new();
        }
        let m = active.len();
        let a = DMatrix::from_fn(rows.len(), m, |r, j| cols[active[j]][rows[r]] / scale[active[j]]);
        let b = DVector::from_iterator(rows.len(), rows.iter().map(|&i| y[i]));
        let Ok(sol) = a.clone().svd(true, true).solve(&b, 1e-10) else { return Vec::new() };
        let keep: Vec<usize> = (0..m).filter(|&j| active[j] < KEPT || sol[j].abs() >= PROBE_THRESHOLD * rms_y).map(|j| active[j]).collect();
        if keep.len() == active.len() {
            return active.iter().enumerate().filter(|(_, &c)| c >= KEPT).map(|(j, &c)| (c - KEPT, sol[j] / scale[c])).collect();
        }
        active = keep;
    }
    Vec::new()
}

/// Sparse regression of the residual on probe terms, stable over bootstrap resamples of the
/// tests: the proposed custom effect, or None when no term survives.
pub fn propose(tests: &[Prepared], res: &[Vec<f64>], line: Option<f64>, taken: &[&str]) -> Option<Proposal> {
    let terms = probe_terms(line);
    // Rows: used samples, at most ~4000 per test (evenly thinned). Columns: the kept paper
    // terms, then the probes.
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); KEPT + terms.len()];
    let mut y = Vec::new();
    let mut test_rows: Vec<Vec<usize>> = Vec::new();
    for (s, r) in tests.iter().zip(res) {
        let stride = (s.full.len() / 4000).max(1);
        let mut rows = Vec::new();
        for i in (0..s.full.len()).step_by(stride) {
            if s.full.w[i] == 0.0 {
                continue;
            }
            let (x, v, a, t) = (s.full.x[i], s.full.v[i], s.full.a[i], s.full.t[i] - s.full.t[0]);
            for (j, c) in cols.iter_mut().enumerate() {
                c.push(if j < KEPT { kept_value(j, v, a) } else { probe_value(&terms[j - KEPT], x, v, a, t) });
            }
            rows.push(y.len());
            y.push(r[i]);
        }
        test_rows.push(rows);
    }
    if y.len() < 50 {
        return None;
    }
    let all: Vec<usize> = (0..y.len()).collect();
    let full = stlsq(&cols, &y, &all);
    if full.is_empty() {
        return None;
    }
    // Bootstrap over tests (deterministic LCG so the verdict is reproducible).
    let nt = tests.len();
    let mut counts = vec![0usize; terms.len()];
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..PROBE_BOOTSTRAP {
        let mut rows = Vec::new();
        for _ in 0..nt {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let k = ((seed >> 33) as usize) % nt;
            rows.extend(&test_rows[k]);
        }
        for (j, _) in stlsq(&cols, &y, &rows) {
            counts[j] += 1;
        }
    }
    let stable: Vec<(usize, f64)> =
        full.into_iter().filter(|(j, _)| counts[*j] as f64 >= PROBE_STABILITY * PROBE_BOOTSTRAP as f64).collect();
    if stable.is_empty() {
        return None;
    }
    let mut name = "probe".to_string();
    let mut k = 2;
    while taken.contains(&name.as_str()) {
        name = format!("probe{k}");
        k += 1;
    }
    let expr: Vec<String> = stable.iter().enumerate().map(|(i, (j, _))| format!("p{}*{}", i + 1, terms[*j])).collect();
    let starts: Vec<String> = stable.iter().enumerate().map(|(i, (_, c))| format!("p{}~{:.4e}", i + 1, c)).collect();
    Some(Proposal {
        definition: format!("{name}={}, {}", expr.join("+"), starts.join(", ")),
        terms: stable.iter().map(|(j, _)| terms[*j].clone()).collect(),
        stability: stable.iter().map(|(j, _)| counts[*j] as f64 / PROBE_BOOTSTRAP as f64).collect(),
        nrmse: None,
    })
}
