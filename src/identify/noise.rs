//! The noise floor by cycles (Pintelon & Schoukens, *System Identification*, 2012, ch. 2):
//! on a periodic test whatever the model misses repeats from cycle to cycle while the noise
//! does not. The difference of the residual with itself k periods later (the record's own
//! period, [`super::period`]; k chosen so k·period falls on a sample, else interpolated) holds
//! noise only; its robust variance gives σ per test. A non-periodic test has no cycles. The high-pass estimate (4th differences of the force, displacement
//! noise carried through b·ẍ and C2·ẋ) stays as a cross-check; their disagreement is a
//! finding (drift or heating makes cycles differ; impacts fool the high-pass).
use super::fit::Prepared;
use super::period::TestKind;
use serde::{Deserialize, Serialize};

/// Noise of one test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestNoise {
    pub file: String,
    /// σ of the residual's cycle-to-cycle variation, N (None: fewer than two cycles, or a
    /// non-periodic record).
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

/// Median of `v` (NaN when empty).
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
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

/// Cycle differences of residual `r` (on `s.full`): d_i = r_i − r(t_i + k·T), T the record's
/// period ([`Prepared::cycle_frequency`]; None for a non-periodic record), the later value
/// by cubic interpolation when k·T is not a whole number of samples (error ~ h⁴·r'''' even for
/// a large smooth residual), normalised to the noise σ (white-noise variance factor 1 + Σw²).
/// Returns (σ, the differences for the whiteness check, periods k, fractional offset). The
/// whiteness check takes the nearest-sample differences (r_i − r_{i+round(kP)}): interpolation
/// would correlate neighbouring differences (Σ w_k·w_{k+1}) and look like colour.
pub fn cycle_differences(s: &Prepared, r: &[f64]) -> Option<(f64, Vec<f64>, usize, f64)> {
    let n = r.len();
    let per = s.rate / s.cycle_frequency()?;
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

/// Samples a test uses (Σw², at least 1).
pub(super) fn used(s: &Prepared) -> f64 {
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
    let non_periodic = tests.iter().filter(|s| s.periodicity.kind == TestKind::NonPeriodic).count();
    let note = if !ratio.is_finite() && non_periodic > 0 {
        "non-periodic record(s): the floor is the high-pass estimate only".to_string()
    } else if !ratio.is_finite() {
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
    let note = if ratio.is_finite() && non_periodic > 0 {
        format!("{note}; {non_periodic} non-periodic record(s) take the high-pass estimate")
    } else {
        note
    };
    (NoiseFloor { nrmse, cycles, highpass, tests: per_test, note }, diffs)
}

#[cfg(test)]
mod tests {
    use super::super::period::Periodicity;
    use super::super::test_support::{fundamental_under_its_third_harmonic, gauss, residual, sine_tests};
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn median_and_cubic_weights() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 3.0);
        assert!(median(vec![]).is_nan());
        assert_eq!(lagrange4(0.0), [0.0, 1.0, 0.0, 0.0]);
        // Exact on a cubic through the nodes −1, 0, 1, 2.
        for u in [0.3, 0.5, 0.9] {
            let w = lagrange4(u);
            let p = |q: f64| q * q * q - 2.0 * q + 1.0;
            let at: f64 = (0..4).map(|q| w[q] * p(q as f64 - 1.0)).sum();
            assert!((at - p(u)).abs() < 1e-12, "{u}: {at}");
        }
    }

    /// A residual that repeats every period (amplitude 5 N) plus white noise of 0.5 N.
    fn periodic_plus_noise(s: &Prepared, seed: u64) -> Vec<f64> {
        let e = gauss(s.full.len(), 0.5, seed);
        (0..s.full.len()).map(|i| 5.0 * (2.0 * PI * s.freq * s.full.t[i]).sin().powi(3) + e[i]).collect()
    }

    #[test]
    fn cycle_differences_hold_the_noise_only() {
        // 3 Hz at 1 kHz: 3 periods are 1000 samples exactly.
        let tests = sine_tests(&[("a.csv", 3.0, 3.0), ("b.csv", 2.3, 3.0)]);
        let (sigma, nearest, k, u) = cycle_differences(&tests[0], &periodic_plus_noise(&tests[0], 1)).unwrap();
        assert!(k == 3 && u < 1e-6, "{k} {u}"); // the estimated frequency is 3 Hz within 1e-8
        assert!((sigma - 0.5).abs() < 0.03, "{sigma}");
        let sd = (nearest.iter().map(|d| d * d).sum::<f64>() / nearest.len() as f64).sqrt();
        assert!((sd - 0.5).abs() < 0.03, "{sd}");
        // 2.3 Hz: 5 periods are 2173.9 samples, the later value interpolated.
        let per = tests[1].rate / tests[1].freq;
        let (sigma, nearest, k, u) = cycle_differences(&tests[1], &periodic_plus_noise(&tests[1], 2)).unwrap();
        assert_eq!(k, 5);
        assert!((u - (5.0 * per).fract()).abs() < 1e-9 && u > 0.5, "{u}");
        assert!((sigma - 0.5).abs() < 0.03, "{sigma}");
        let sd = (nearest.iter().map(|d| d * d).sum::<f64>() / nearest.len() as f64).sqrt();
        assert!((sd - 0.5).abs() < 0.05, "{sd}");
    }

    #[test]
    fn no_cycle_differences_without_two_cycles_or_samples() {
        let short = sine_tests(&[("a.csv", 1.0, 1.5)]);
        assert!(cycle_differences(&short[0], &periodic_plus_noise(&short[0], 3)).is_none());
        let mut fast = sine_tests(&[("a.csv", 3.0, 3.0)]).remove(0);
        let r = periodic_plus_noise(&fast, 4);
        fast.freq = 300.0; // 3.3 samples a period
        fast.periodicity = super::super::period::Periodicity::sine(300.0);
        assert!(cycle_differences(&fast, &r).is_none());
        let mut sparse = sine_tests(&[("a.csv", 3.0, 3.0)]).remove(0);
        let r = periodic_plus_noise(&sparse, 5);
        sparse.full.w.iter_mut().skip(1019).for_each(|w| *w = 0.0);
        assert!(cycle_differences(&sparse, &r).is_none());
    }

    #[test]
    fn residuals_and_used_samples() {
        let mut tests = sine_tests(&[("a.csv", 3.0, 1.0)]);
        tests[0].full.w[3] = 0.0;
        let force = vec![tests[0].full.f.iter().map(|f| f - 1.0).collect::<Vec<f64>>()];
        let r = &residuals(&tests, &force)[0];
        assert_eq!((r[3], r[4]), (0.0, if tests[0].full.w[4] > 0.0 { 1.0 } else { 0.0 }));
        assert_eq!(used(&tests[0]), tests[0].full.w.iter().map(|w| w * w).sum::<f64>());
        tests[0].full.w.iter_mut().for_each(|w| *w = 0.0);
        assert_eq!(used(&tests[0]), 1.0);
        let t = TestNoise { file: "a".into(), sigma_cycles: Some(2.0), sigma_highpass: 1.0, periods: 1, offset: 0.0 };
        assert_eq!(t.sigma(), 1.0);
        assert_eq!(TestNoise { sigma_cycles: Some(0.5), ..t.clone() }.sigma(), 0.5);
        assert_eq!(TestNoise { sigma_cycles: None, ..t }.sigma(), 1.0);
    }

    #[test]
    fn the_floor_takes_the_smaller_estimate_and_says_how_they_compare() {
        let tests = sine_tests(&[("a.csv", 3.0, 3.0), ("b.csv", 2.0, 3.0)]);
        let res = residual(&tests, |k, i| periodic_plus_noise(&tests[k], 6 + k as u64)[i]);
        let ff: f64 = tests.iter().map(|s| (0..s.full.len()).map(|i| (s.full.w[i] * s.full.f[i]).powi(2)).sum::<f64>()).sum();
        let by_hand = |floor: &NoiseFloor, pick: &dyn Fn(&TestNoise) -> f64| {
            (tests.iter().zip(&floor.tests).map(|(s, t)| used(s) * pick(t).powi(2)).sum::<f64>() / ff).sqrt()
        };
        // High-pass 4× the cycles' 0.5 N: the floor takes the cycles, the note the impacts.
        let (f, diffs) = noise_floor(&tests, &res, &[2.0, 2.0]);
        assert_eq!(diffs.iter().filter(|d| d.is_some()).count(), 2);
        assert!((f.nrmse - by_hand(&f, &|t| t.sigma())).abs() < 1e-15);
        assert!((f.cycles - by_hand(&f, &|t| t.sigma_cycles.unwrap())).abs() < 1e-15);
        assert!((f.highpass - by_hand(&f, &|_| 2.0)).abs() < 1e-15);
        assert!(f.tests.iter().all(|t| (t.sigma() - 0.5).abs() < 0.05 && t.periods > 0), "{:?}", f.tests);
        assert_eq!((f.tests[0].periods, f.tests[0].file.as_str()), (3, "a.csv"));
        let ratio = |f: &NoiseFloor| {
            let c2: f64 = f.tests.iter().map(|t| t.sigma_cycles.unwrap().powi(2)).sum();
            (c2 / f.tests.iter().map(|t| t.sigma_highpass.powi(2)).sum::<f64>()).sqrt()
        };
        assert!(f.note.starts_with(&format!("the high-pass noise is {:.2}× the cycle-to-cycle", 1.0 / ratio(&f))), "{}", f.note);
        // High-pass below the cycles: the floor takes the high-pass, the note the drift.
        let (f, _) = noise_floor(&tests, &res, &[0.25, 0.25]);
        assert!((f.nrmse - f.highpass).abs() < 1e-15 && f.cycles > 1.9 * f.highpass);
        assert!(f.note.starts_with(&format!("the residual varies from cycle to cycle {:.2}× more", ratio(&f))), "{}", f.note);
        let (f, _) = noise_floor(&tests, &res, &[0.5, 0.5]);
        assert!(f.note.contains("agree"), "{}", f.note);
        // Under two cycles: the high-pass alone.
        let short = sine_tests(&[("a.csv", 1.0, 1.5)]);
        let (f, diffs) = noise_floor(&short, &residual(&short, |_, _| 1.0), &[0.3]);
        assert!(f.cycles.is_nan() && diffs[0].is_none() && f.tests[0].periods == 0 && f.tests[0].offset == 0.0);
        assert!(f.note.contains("no test has two whole cycles") && (f.nrmse - f.highpass).abs() < 1e-15);
    }

    #[test]
    fn cycles_of_the_records_own_period_hold_the_noise_only() {
        // sin 2πt + 2·sin 6πt (its best sine the 3-Hz harmonic): force = 1e4·x + 50·ẋ + noise
        // of σ = 0.5 N, the model misses a periodic 20·(x/30 mm)³ N (period 1 s, not 1/3 s).
        let sigma = 0.5;
        let (t, x) = fundamental_under_its_third_harmonic(1e-4, 21);
        let e = gauss(t.len(), sigma, 22);
        let w = 2.0 * PI;
        let v = |t: f64| 0.01 * w * ((w * t).cos() + 6.0 * (3.0 * w * t).cos());
        let xt = |t: f64| 0.01 * ((w * t).sin() + 2.0 * (3.0 * w * t).sin());
        let force = (0..t.len()).map(|i| 1e4 * xt(t[i]) + 50.0 * v(t[i]) + e[i]).collect();
        let m = super::super::Measurement::from_arrays("harmonic.csv", t, x, force).unwrap();
        let s = super::super::fit::prepare_one(&m);
        assert!((s.freq - 3.0).abs() < 0.01 && s.periodicity.kind == TestKind::Periodic, "{} {:?}", s.freq, s.periodicity);
        let g = &s.full;
        let model = |i: usize| 1e4 * xt(g.t[i]) + 50.0 * v(g.t[i]) - 20.0 * (xt(g.t[i]) / 0.03).powi(3);
        let r = residual(std::slice::from_ref(&s), |_, i| g.f[i] - model(i)).remove(0);
        let (now, _, k, _) = cycle_differences(&s, &r).unwrap();
        // The old way: the main sine's period, 1/3 s.
        let old_way = Prepared { periodicity: Periodicity::sine(s.freq), ..s.clone() };
        let (old, _, k_old, _) = cycle_differences(&old_way, &r).unwrap();
        println!("period {:?}: σ {now:.4} N over {k} periods; at 1/freq σ {old:.4} N over {k_old}", s.periodicity.period);
        assert!((now / sigma - 1.0).abs() < 0.15, "{now}");
        assert!(old > 2.0 * sigma, "{old}");
        // Random motion has no cycles: the floor is the high-pass, and the note says why.
        let t: Vec<f64> = (0..8000).map(|i| i as f64 * 1e-3).collect();
        let x = super::super::butterworth::filtfilt(&gauss(t.len(), 0.01, 23), 1000.0, 5.0).unwrap();
        let force = x.iter().map(|x| 1e4 * x).collect();
        let random = super::super::fit::prepare_one(&super::super::Measurement::from_arrays("random.csv", t, x, force).unwrap());
        assert_eq!(random.periodicity.kind, TestKind::NonPeriodic);
        let noise = gauss(random.full.len(), 0.3, 24);
        let res = residual(std::slice::from_ref(&random), |_, i| noise[i]);
        assert!(cycle_differences(&random, &res[0]).is_none());
        let (f, _) = noise_floor(std::slice::from_ref(&random), &res, &[0.3]);
        assert_eq!(f.note, "non-periodic record(s): the floor is the high-pass estimate only");
        assert!(f.tests[0].sigma_cycles.is_none() && (f.nrmse - f.highpass).abs() < 1e-15);
    }
}
