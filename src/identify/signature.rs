//! What the residual follows: which of x, ẋ, ẍ, the travel since the last reversal, t, the
//! test, a fixed frequency, the force itself, odd or even, in words with the kind of term that
//! would fit it. The sparse regression over probe terms ([`super::sparse`]) proposes that term
//! as a custom effect.
use super::checks::{binned, parity, per_test_share, pooled};
use super::fit::Prepared;
use super::noise::{used, NoiseFloor};
use super::sparse::Proposal;
use serde::{Deserialize, Serialize};

/// A variable the residual follows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Follows {
    /// "x", "v", "a", "travel" (since the last reversal of ẋ, signed by the direction), "t",
    /// "test" (a constant per test), "force" (scales with the force per test), or "fixed_frequency".
    pub variable: String,
    /// Share of the residual variance it explains (0..1).
    pub share: f64,
    /// "odd", "even" or "mixed" (x, v, a and travel only).
    pub parity: Option<String>,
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

/// Knee of the travel's signed log scale, m: transitions within a tenth of a millimetre of a
/// reversal (friction, pre-sliding) get bins of their own.
pub const TRAVEL_KNEE: f64 = 1e-4;

/// The travel since the last reversal of ẋ, signed by the direction of motion, on a signed log
/// scale ([`TRAVEL_KNEE`]), pooled over the used samples as [`pooled`] pools x, ẋ, ẍ. A force
/// with memory of the path (hysteresis: a rubber mount, pre-sliding friction) follows it more
/// than it follows x or ẋ. Before the first reversal the travel counts from the first sample.
fn travel(tests: &[Prepared], res: &[Vec<f64>]) -> Vec<f64> {
    let mut out = Vec::new();
    for (s, r) in tests.iter().zip(res) {
        let g = &s.full;
        let (Some(&x0), Some(&v0)) = (g.x.first(), g.v.first()) else { continue };
        let (mut dir, mut from) = (v0.signum(), x0);
        for i in 0..r.len().min(g.len()) {
            let v = g.v[i];
            if v != 0.0 && v.signum() != dir {
                dir = v.signum();
                from = g.x[i];
            }
            if g.w[i] != 0.0 {
                out.push(dir * (1.0 + (g.x[i] - from).abs() / TRAVEL_KNEE).ln());
            }
        }
    }
    out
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
    let (share, odd, even) = binned(&travel(tests, res), &z, ratio);
    follows.push(Follows { variable: "travel".into(), share, parity: Some(parity(odd, even)) });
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
    crate::sorting::sort_by_f64_desc(&mut follows, |f| f.share);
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

/// Whether the residual shows signed memory of its path: the travel since the last reversal
/// leads what it follows (with the share [`describe`] needs to name anything), and not only
/// evenly (the same either way after a reversal, which no hysteresis loop is). Then the
/// diagnosis tries the custom effects with state of [`crate::effects::custom::TEMPLATES`],
/// each odd in the travel.
pub fn shows_memory(s: &Signature) -> bool {
    s.follows.first().is_some_and(|f| f.variable == "travel" && f.share >= LEADS && f.parity.as_deref() != Some("even"))
}

/// Least share of the residual variance the leading variable must explain to be named.
const LEADS: f64 = 0.05;

fn describe(follows: &[Follows], line: Option<f64>, tf: f64, ts: f64) -> (String, String) {
    let Some(top) = follows.first().filter(|f| f.share >= LEADS) else {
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
                "travel" => "the travel since the last reversal",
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
        ("travel", Some("even")) => "consistent with a force that follows the travel since the last reversal but not its direction (the same after a reversal either way: a contact re-made or a free play taken up at each reversal), which no memoryless term holds; the hysteresis templates, odd in the travel, do not hold it either".to_string(),
        ("travel", _) => format!(
            "consistent with a force with memory of the path since the last reversal (hysteresis: a rubber mount, pre-sliding friction), which no memoryless term holds: try a custom effect with state, e.g. {} (templates: {})",
            crate::effects::custom::TEMPLATES[0].1,
            crate::effects::custom::TEMPLATES.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
        ),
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

#[cfg(test)]
mod tests {
    use super::super::test_support::{floor_of, gauss, residual, sine_tests};
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn pearson_by_hand() {
        assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-15);
        assert!((pearson(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-15);
        assert!((pearson(&[1.0, 2.0, 3.0, 4.0], &[1.0, 3.0, 2.0, 4.0]) - 0.8).abs() < 1e-15);
        assert_eq!(pearson(&[1.0, 2.0], &[2.0, 1.0]), 0.0);
        assert_eq!(pearson(&[1.0, 1.0, 1.0], &[2.0, 1.0, 3.0]), 0.0);
        assert_eq!(pearson(&[2.0, 1.0, 3.0], &[1.0, 1.0, 1.0]), 0.0);
    }

    #[test]
    fn line_power_is_the_squared_amplitude() {
        let tests = sine_tests(&[("a.csv", 2.0, 3.0)]);
        let s = &tests[0];
        let r: Vec<f64> = s.full.t.iter().map(|t| 3.0 * (2.0 * PI * 40.0 * t + 0.3).sin()).collect();
        for uniform in [true, false] {
            let p = line_power(s, &r, 40.0, uniform);
            // 1.9 s hold 75.96 cycles: within 1 % (leakage), nothing 7 Hz away.
            assert!((p - 9.0).abs() < 0.09, "{p}");
            assert!(line_power(s, &r, 47.0, uniform) < 0.05);
        }
        let mut none = s.clone();
        none.full.w.iter_mut().for_each(|w| *w = 0.0);
        assert_eq!(line_power(&none, &r, 40.0, true), 0.0);
    }

    #[test]
    fn a_hum_at_a_harmonic_of_one_test_is_found_in_the_others() {
        // 50 Hz is the 10th harmonic of the 5 Hz test: only the 3 Hz test sees it.
        let tests = sine_tests(&[("a.csv", 5.0, 2.5), ("b.csv", 3.0, 2.5)]);
        let noise: Vec<Vec<f64>> = tests.iter().enumerate().map(|(k, s)| gauss(s.full.len(), 1.0, 40 + k as u64)).collect();
        let hum = |k: usize, i: usize| noise[k][i] + 3.0 * (2.0 * PI * 50.0 * tests[k].full.t[i] + k as f64).sin();
        let uniform = [true, true];
        let (f, share) = fixed_line(&tests, &residual(&tests, hum), &uniform).unwrap();
        // Refined to a twentieth of the scan's half-cell step.
        assert!((f - 50.0).abs() < 0.006, "{f}");
        assert!((share - 4.5 / 5.5).abs() < 0.05, "{share}"); // amplitude 3: 4.5 of 1 + 4.5
                                                              // Half the samples unused: the share is of the used ones.
        let mut half = tests.clone();
        half.iter_mut().for_each(|s| {
            let n = s.full.len();
            s.full.w[n / 2..].iter_mut().for_each(|w| *w = 0.0)
        });
        let (_, share) = fixed_line(&half, &residual(&half, hum), &uniform).unwrap();
        assert!((share - 4.5 / 5.5).abs() < 0.05, "{share}"); // amplitude 3: 4.5 of 1 + 4.5
        assert!(fixed_line(&tests, &noise, &uniform).is_none());
        // A line in one test of two that see it is no common line.
        let tests = sine_tests(&[("a.csv", 2.0, 2.5), ("b.csv", 3.0, 2.5)]);
        let one = |k: usize, i: usize| noise[k][i] + if k == 0 { 2.0 * (2.0 * PI * 50.0 * tests[k].full.t[i]).sin() } else { 0.0 };
        assert!(fixed_line(&tests, &residual(&tests, one), &uniform).is_none());
        // Nor is one whose variance in a test is under 5 % of that test's (noise sd 3: 9).
        let weak = |k: usize, i: usize| 3.0 * noise[k][i] + [3.0, 0.6][k] * (2.0 * PI * 50.0 * tests[k].full.t[i]).sin();
        assert!(fixed_line(&tests, &residual(&tests, weak), &uniform).is_none());
        let strong = |k: usize, i: usize| 3.0 * noise[k][i] + 3.0 * (2.0 * PI * 50.0 * tests[k].full.t[i]).sin();
        assert!(fixed_line(&tests, &residual(&tests, strong), &uniform).is_some());
    }

    /// Sine tests of (file, Hz) for 2.5 s at `rate`, their clock starting at `t0` s.
    fn tests_at(specs: &[(&str, f64)], rate: f64, t0: f64) -> Vec<Prepared> {
        let tests = specs
            .iter()
            .map(|&(file, freq)| {
                let t: Vec<f64> = (0..(2.5 * rate) as usize).map(|i| t0 + i as f64 / rate).collect();
                let x: Vec<f64> = t.iter().map(|t| 0.01 * (2.0 * PI * freq * t).sin()).collect();
                crate::identify::Measurement::from_arrays(file, t, x.clone(), x.iter().map(|x| 1e4 * x).collect()).unwrap()
            })
            .collect();
        crate::identify::fit::prepare(&crate::identify::Campaign { tests, ..Default::default() })
    }

    #[test]
    fn a_line_is_sought_below_a_fifth_of_the_rate_and_clear_of_harmonics() {
        // 800 Hz sampling: lines up to 320 Hz; one at 330 Hz is not sought.
        let tests = tests_at(&[("a.csv", 3.0), ("b.csv", 2.0)], 800.0, 0.0);
        let hum = |f0: f64| residual(&tests, |k, i| 2.0 * (2.0 * PI * f0 * tests[k].full.t[i]).sin() + 0.1 * ((i * 7 + k) % 5) as f64);
        assert!((fixed_line(&tests, &hum(300.0), &[true, true]).unwrap().0 - 300.0).abs() < 0.01);
        assert!(fixed_line(&tests, &hum(330.0), &[true, true]).is_none());
        // A clock that starts at 10 s: the resolution is that of the 2.4 s records. 50.5 Hz is
        // 0.5 Hz from the 5 Hz test's 10th harmonic, within 1.5 cells: that test does not see
        // it, so a line in the 3 Hz test alone is the common line.
        let tests = tests_at(&[("a.csv", 5.0), ("b.csv", 3.0)], 1000.0, 10.0);
        let noise: Vec<Vec<f64>> = tests.iter().enumerate().map(|(k, s)| gauss(s.full.len(), 1.0, 70 + k as u64)).collect();
        let one = residual(&tests, |k, i| noise[k][i] + if k == 1 { 2.0 * (2.0 * PI * 50.5 * tests[k].full.t[i]).sin() } else { 0.0 });
        let (f, _) = fixed_line(&tests, &one, &[true, true]).unwrap();
        assert!((f - 50.5).abs() < 0.01, "{f}");
        // 51.2 Hz is 1.2 Hz (about 3 cells of 0.42 Hz) from that harmonic: the 5 Hz test sees
        // it and lacks it, so it is no common line.
        let near = residual(&tests, |k, i| noise[k][i] + if k == 1 { 2.0 * (2.0 * PI * 51.2 * tests[k].full.t[i]).sin() } else { 0.0 });
        assert!(fixed_line(&tests, &near, &[true, true]).is_none());
    }

    #[test]
    fn pooled_in_noise_units_on_a_log_speed() {
        let mut tests = sine_tests(&[("a.csv", 2.0, 2.0)]);
        tests[0].full.w.iter_mut().for_each(|w| *w = 1.0);
        tests[0].full.w[0] = 0.0;
        let res = residual(&tests, |_, i| i as f64);
        let (u, z) = pooled(&tests, &res, &floor_of(&tests, 2.0));
        let n = tests[0].full.len();
        assert_eq!((u[0].len(), z.len()), (n - 1, n - 1));
        let (x, v, a) = (tests[0].full.x[1], tests[0].full.v[1], tests[0].full.a[1]);
        assert_eq!((u[0][0], u[2][0], z[0], z[1]), (x, a, 0.5, 1.0));
        assert!((u[1][0] - v.signum() * (1.0 + v.abs() / 1e-3).ln()).abs() < 1e-15);
    }

    fn signature_of(law: impl Fn(&Prepared, usize, usize) -> f64) -> Signature {
        let tests = sine_tests(&[("a.csv", 2.0, 2.0), ("b.csv", 3.0, 2.0)]);
        let noise: Vec<Vec<f64>> = tests.iter().enumerate().map(|(k, s)| gauss(s.full.len(), 1.0, 50 + k as u64)).collect();
        let res = residual(&tests, |k, i| noise[k][i] + law(&tests[k], k, i));
        let force: Vec<Vec<f64>> = tests.iter().map(|s| s.full.x.iter().map(|x| 1e4 * x).collect()).collect();
        let n_eff = tests.iter().map(|s| s.full.len() as f64).sum::<f64>();
        signature(&tests, &res, &floor_of(&tests, 1.0), &force, n_eff)
    }

    fn top(s: &Signature) -> (&str, Option<&str>) {
        (s.follows[0].variable.as_str(), s.follows[0].parity.as_deref())
    }

    #[test]
    fn what_the_residual_follows_and_its_parity() {
        let sign = |k: usize| if k == 0 { 1.0 } else { -1.0 };
        let x3 = signature_of(|s, _, i| 2.0 * (s.full.x[i] / 0.01).powi(3));
        assert_eq!(top(&x3), ("x", Some("odd")));
        assert!(x3.term_kind.contains("spring-like") && x3.words.contains("the displacement x ("), "{x3:?}");
        let x2 = signature_of(|s, _, i| 2.0 * (s.full.x[i] / 0.01).powi(2) - 1.0);
        assert_eq!(top(&x2), ("x", Some("even")));
        assert!(x2.term_kind.contains("even in x"));
        let friction = signature_of(|s, _, i| 2.0 * s.full.v[i].signum());
        assert_eq!(top(&friction).0, "v");
        assert_eq!(friction.follows.iter().find(|f| f.variable == "v").unwrap().parity.as_deref(), Some("odd"));
        let zero = signature_of(|_, k, _| 2.0 * sign(k));
        assert_eq!(top(&zero), ("test", None));
        assert!(zero.term_kind.contains("load-cell zero") && zero.words.contains("differs from test to test"));
        let drift = signature_of(|s, k, i| 2.0 * sign(k) * (s.full.t[i] - 1.0));
        assert_eq!(top(&drift).0, "t");
        assert!(drift.term_kind.contains("drift") && drift.words.contains("time within each test"), "{}", drift.words);
        let gain = signature_of(|s, k, i| 0.05 * sign(k) * 1e4 * s.full.x[i]);
        assert_eq!(top(&gain).0, "force");
        assert!(gain.term_kind.contains("gain") && gain.words.contains("the force itself"), "{}", gain.words);
        // Shares in (0, 1], largest first.
        for s in [&x3, &x2, &friction, &zero, &drift, &gain] {
            assert!(s.follows.windows(2).all(|w| w[0].share >= w[1].share));
            assert!(s.follows[0].share > 0.3 && s.follows[0].share <= 1.0, "{:?}", s.follows);
        }
    }

    #[test]
    fn only_signed_memory_calls_for_the_templates() {
        let f = |p: &str| Follows { variable: "travel".into(), share: 0.5, parity: Some(p.into()) };
        let with = |top: Follows| Signature { follows: vec![top], ..Default::default() };
        assert!(shows_memory(&with(f("odd"))) && shows_memory(&with(f("mixed"))));
        assert!(!shows_memory(&with(f("even"))), "an even dependence on the travel is no hysteresis loop");
        assert!(!shows_memory(&with(Follows { share: 0.04, ..f("odd") })), "below the share that names anything");
        assert!(!shows_memory(&with(Follows { variable: "x".into(), ..f("odd") })));
        let (_, even) = describe(&[f("even")], None, 0.0, 0.0);
        assert!(!even.contains("templates:") && even.contains("direction"), "{even}");
        let (_, odd) = describe(&[f("odd")], None, 0.0, 0.0);
        assert!(odd.contains("templates: bouc_wen, dahl, lugre"), "{odd}");
    }

    #[test]
    fn noise_alone_follows_nothing() {
        let s = signature_of(|_, _, _| 0.0);
        assert!(s.follows.iter().all(|f| f.share < 0.05), "{:?}", s.follows);
        assert!(s.words.contains("follows none") && s.term_kind.contains("memory"), "{}", s.words);
        assert_eq!(s.fixed_frequency, None);
    }

    #[test]
    fn harmonics_relative_to_the_first() {
        let s = signature_of(|s, _, i| {
            let w = 2.0 * PI * s.freq * s.full.t[i];
            20.0 * w.sin() + 10.0 * (3.0 * w).cos()
        });
        assert_eq!(s.harmonics.len(), 7);
        // Within leakage (the records are not whole cycles long).
        assert!((s.harmonics[0] - 1.0).abs() < 1e-12 && (s.harmonics[2] - 0.5).abs() < 0.03, "{:?}", s.harmonics);
        assert!(s.harmonics[1] < 0.06 && s.harmonics[3] < 0.06, "{:?}", s.harmonics);
    }

    #[test]
    fn the_excess_error_grows_with_frequency() {
        let tests = sine_tests(&[("a.csv", 1.0, 3.0), ("b.csv", 2.0, 3.0), ("c.csv", 4.0, 3.0), ("d.csv", 6.0, 3.0)]);
        let res: Vec<Vec<f64>> = tests.iter().enumerate().map(|(k, s)| gauss(s.full.len(), s.freq, 60 + k as u64)).collect();
        let force: Vec<Vec<f64>> = tests.iter().map(|s| vec![0.0; s.full.len()]).collect();
        let s = signature(&tests, &res, &floor_of(&tests, 1.0), &force, 1e9);
        assert!(s.trend_with_frequency > 0.9 && s.trend_with_speed > 0.9, "{} {}", s.trend_with_frequency, s.trend_with_speed);
        // A floor above each test's residual variance by 1, 2, 3, 4 N²: the excess falls with frequency.
        let floor = crate::identify::noise::NoiseFloor {
            tests: tests
                .iter()
                .zip(&res)
                .enumerate()
                .map(|(k, (s, r))| {
                    let sd = (r.iter().map(|v| v * v).sum::<f64>() / used(s) + (k + 1) as f64).sqrt();
                    crate::identify::noise::TestNoise {
                        file: s.file.clone(),
                        sigma_cycles: Some(sd),
                        sigma_highpass: sd,
                        periods: 1,
                        offset: 0.0,
                    }
                })
                .collect(),
            ..floor_of(&tests, 1.0)
        };
        let above = signature(&tests, &res, &floor, &force, 1e9);
        assert!(above.trend_with_frequency < -0.9, "{}", above.trend_with_frequency);
        // The words name the frequency trend (the first of the two past 0.7).
        let follows = [Follows { variable: "x".into(), share: 0.5, parity: Some("odd".into()) }];
        let (words, _) = describe(&follows, None, s.trend_with_frequency, s.trend_with_speed);
        assert!(words.contains("grows with the test frequency"), "{words}");
        assert!(describe(&follows, None, -0.8, 0.0).0.contains("falls with the test frequency"));
        assert!(describe(&follows, None, 0.7, 0.8).0.contains("grows with the peak speed"));
        assert!(describe(&follows, None, 0.0, -0.71).0.contains("falls with the peak speed"));
        assert!(!describe(&follows, None, 0.7, -0.7).0.contains("excess"));
    }

    #[test]
    fn describe_names_the_top_three_above_five_percent() {
        let f = |v: &str, share: f64, p: Option<&str>| Follows { variable: v.into(), share, parity: p.map(Into::into) };
        let follows = [f("fixed_frequency", 0.6, None), f("v", 0.2, Some("mixed")), f("a", 0.1, Some("even")), f("t", 0.06, None)];
        let (words, kind) = describe(&follows, Some(49.5), 0.0, 0.0);
        assert_eq!(
            words,
            "the residual follows a fixed frequency, 49.50 Hz, in every test that is not at a harmonic of it (60 %); the velocity ẋ (20 %, mixed); the acceleration ẍ (10 %, even)"
        );
        assert!(kind.contains("at 49.50 Hz"), "{kind}");
        let (words, _) = describe(&[f("x", 0.05, Some("odd")), f("t", 0.049, None)], None, 0.0, 0.0);
        assert_eq!(words, "the residual follows the displacement x (5 %, odd)");
        assert!(describe(&[f("x", 0.049, Some("odd"))], None, 0.0, 0.0).0.contains("follows none"));
        for (v, p, says) in [
            ("x", Some("mixed"), "position-dependent"),
            ("v", Some("even"), "even in ẋ"),
            ("v", Some("odd"), "another shape in ẋ"),
            ("a", None, "inertia-like"),
        ] {
            assert!(describe(&[f(v, 0.5, p)], None, 0.0, 0.0).1.contains(says), "{v} {p:?}");
        }
    }
}
