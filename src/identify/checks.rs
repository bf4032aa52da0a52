//! Structure checks on the residual, each stated with its limit: the level (NRMSE against the
//! floor), whiteness against the noise's own colour (the residual's ACF against the ACF of the
//! cycle differences, which hold the same noise), and independence of x, ẋ, ẍ (share of the
//! residual's variance that bin means on each explain, beyond what noise gives). `adequate`
//! needs all of them.
use super::fit::Prepared;
use super::noise::NoiseFloor;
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
/// One stated check of the residual.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    pub name: String,
    pub statistic: f64,
    pub limit: f64,
    pub pass: bool,
    pub what: String,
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
pub(super) fn binned(u: &[f64], z: &[f64], n_over_neff: f64) -> (f64, f64, f64) {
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

/// x, v, a and the residual in noise units, pooled over the used samples of every test.
pub(super) fn pooled(tests: &[Prepared], res: &[Vec<f64>], floor: &NoiseFloor) -> ([Vec<f64>; 3], Vec<f64>) {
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

pub(super) fn parity(odd: f64, even: f64) -> String {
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
pub(super) fn per_test_share(res: &[Vec<f64>], col: impl Fn(usize, usize) -> f64, tests: &[Prepared]) -> f64 {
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

/// Structure checks of a residual (the verdict's "adequate" needs every check to pass).
pub fn checks(tests: &[Prepared], res: &[Vec<f64>], floor: &NoiseFloor, diffs: &[Option<Vec<f64>>], nrmse: f64, n_eff: f64) -> Vec<Check> {
    let mut out = vec![level(floor, nrmse)];
    out.extend(whiteness(tests, res, diffs));
    out.extend(independence(tests, res, floor, n_eff));
    out
}

/// The level: NRMSE against the noise floor.
fn level(floor: &NoiseFloor, nrmse: f64) -> Check {
    Check {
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
    }
}

/// Whiteness against the noise's own colour: per test, the residual's ACF against the ACF
/// of its cycle differences (noise only), each with Bartlett's variance (1 + 2Σρ²)/n of the
/// noise; 3.5 sd keeps the chance of a false alarm over ~100 lag-test pairs near 5 %. None
/// when no test has cycle differences.
fn whiteness(tests: &[Prepared], res: &[Vec<f64>], diffs: &[Option<Vec<f64>>]) -> Option<Check> {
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
    let (z, lag, file) = worst?;
    Some(Check {
        name: "whiteness".into(),
        statistic: z,
        limit: 1.0,
        pass: z <= 1.0,
        what: format!(
            "the residual's autocorrelation against the noise's own (from cycle differences), lags 1–{ACF_LAGS}: largest gap {z:.2}× the {WHITENESS_SD}-sd band (lag {lag}, {file}); at most 1 passes"
        ),
    })
}

/// Independence of x, ẋ, ẍ.
fn independence(tests: &[Prepared], res: &[Vec<f64>], floor: &NoiseFloor, n_eff: f64) -> Vec<Check> {
    let (u, z) = pooled(tests, res, floor);
    let n = z.len() as f64;
    let ratio = (n / n_eff.max(1.0)).max(1.0);
    let total_z: f64 = z.iter().map(|v| v * v).sum::<f64>() / n.max(1.0);
    let mut out = Vec::new();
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

#[cfg(test)]
mod tests {
    use super::super::test_support::{floor_of, gauss, residual, sine_tests};
    use super::*;

    #[test]
    fn acf_by_hand() {
        // 1, −1, 1, −1: mean 0, c0 = 4, lag 1: 3·(−1)/4, lag 2: 2/4.
        assert_eq!(acf(&[1.0, -1.0, 1.0, -1.0], 2), vec![-0.75, 0.5]);
        // Fewer than lags + 2 samples: no estimate; lags + 2 are enough.
        assert_eq!(acf(&[1.0, -1.0, 1.0], 2), vec![0.0, 0.0]);
        assert_eq!(acf(&[1.0, -1.0, 1.0, -1.0], 3), vec![0.0; 3]);
        // 1, −1, 1, −1, 1: mean 0.2, c0 = 4.8; lags 1–3: −3.84, 2.72, −1.92 over c0.
        let r = acf(&[1.0, -1.0, 1.0, -1.0, 1.0], 3);
        assert!(r.iter().zip([-0.8, 2.72 / 4.8, -0.4]).all(|(a, b)| (a - b).abs() < 1e-12), "{r:?}");
        // Mean removed: 0, 2, 0, 2 is the same sequence shifted.
        assert_eq!(acf(&[0.0, 2.0, 0.0, 2.0], 2), vec![-0.75, 0.5]);
    }

    /// u at the centre of each of the 24 bins, `c` times, plus −1 once and +1 twice (so the
    /// outer bins hold c + 1 and c + 2: the odd/even sums take the smaller count of a pair).
    fn bins_u(c: usize) -> Vec<f64> {
        let mut u: Vec<f64> = (0..BINS).flat_map(|b| std::iter::repeat_n((b as f64 + 0.5) / 12.0 - 1.0, c)).collect();
        u.extend([-1.0, 1.0, 1.0]);
        u
    }

    #[test]
    fn binned_step_and_constant_by_hand() {
        let (c, r) = (10, 2.0);
        let u = bins_u(c);
        let n = u.len() as f64;
        // z = sign(u): every bin mean ±1, explained = n, chance = 24·r; pairs differ by 2.
        let sign: Vec<f64> = u.iter().map(|u| u.signum()).collect();
        let odd = 2.0 * (c + 1) as f64 + 11.0 * 2.0 * c as f64;
        assert_eq!(binned(&u, &sign, r), ((n - 24.0 * r) / n, odd, 0.0));
        // z = 1: the same energy, even.
        let one = vec![1.0; u.len()];
        assert_eq!(binned(&u, &one, r), ((n - 24.0 * r) / n, 0.0, odd));
        // Chance counts the bins that hold samples: u = ±1 fills two.
        let two: Vec<f64> = (0..100).map(|i| if i % 2 == 0 { -1.0 } else { 1.0 }).collect();
        assert_eq!(binned(&two, &two, r).0, (100.0 - 2.0 * r) / 100.0);
        // Chance larger than what the means explain: no share.
        assert_eq!(binned(&u, &sign, n).0, 0.0);
        // Nothing to bin on.
        assert_eq!(binned(&vec![0.0; u.len()], &one, r), (0.0, 0.0, 0.0));
        assert_eq!(binned(&u, &[], r), (0.0, 0.0, 0.0));
    }

    #[test]
    fn parity_needs_three_times_the_other() {
        assert_eq!(parity(3.0, 1.0), "odd");
        assert_eq!(parity(2.9, 1.0), "mixed");
        assert_eq!(parity(1.0, 3.0), "even");
        assert_eq!(parity(1.0, 2.9), "mixed");
        assert_eq!(parity(0.0, 0.0), "odd");
    }

    #[test]
    fn per_test_share_counts_what_differs_between_tests() {
        let tests = sine_tests(&[("a.csv", 2.0, 2.0), ("b.csv", 2.0, 2.0)]);
        let col = |_: usize, i: usize| ((i % 7) as f64) - 3.0;
        let share = |gain: [f64; 2]| per_test_share(&residual(&tests, |k, i| gain[k] * col(k, i)), col, &tests);
        // Opposite coefficients: all of it differs; the same coefficient: none (the model takes it).
        assert!((share([1.0, -1.0]) - 1.0).abs() < 1e-12);
        assert!(share([1.0, 1.0]).abs() < 1e-12);
        // 2 and 0: per test explains 4·cc, common (2cc)²/2cc = 2cc, of 4·cc in all.
        assert!((share([2.0, 0.0]) - 0.5).abs() < 1e-12);
        // Unused samples do not count, whatever the residual holds there.
        let mut res = residual(&tests, |k, i| [1.0, 1.0][k] * col(k, i));
        let mut t2 = tests.clone();
        t2[0].full.w[5] = 0.0;
        res[0][5] = 1e6;
        assert!(per_test_share(&res, col, &t2) < 1e-9);
        // No column: nothing explained.
        assert_eq!(per_test_share(&res, |_, _| 0.0, &tests), 0.0);
    }

    /// The whiteness statistic written out from its definition (per test: |ρ_r − ρ_d| over
    /// 3.5 sd, sd² = B/n_r + B/n_d, B = 1 + 2Σρ_d²; the largest over tests and lags).
    fn whiteness_by_definition(res: &[Vec<f64>], diffs: &[Vec<f64>]) -> f64 {
        let mut worst = 0.0f64;
        for (r, d) in res.iter().zip(diffs) {
            let (ar, ad) = (acf(r, ACF_LAGS), acf(d, ACF_LAGS));
            let b = 1.0 + 2.0 * ad.iter().map(|p| p * p).sum::<f64>();
            let sd = (b / r.len() as f64 + b / d.len() as f64).sqrt();
            worst = ar.iter().zip(&ad).fold(worst, |w, (x, y)| w.max((x - y).abs() / (WHITENESS_SD * sd)));
        }
        worst
    }

    #[test]
    fn whiteness_against_the_noise_colour() {
        let tests = sine_tests(&[("a.csv", 2.0, 2.0), ("b.csv", 3.0, 2.0)]);
        let white: Vec<Vec<f64>> = tests.iter().enumerate().map(|(k, s)| gauss(s.full.len(), 1.0, 10 + k as u64)).collect();
        let diffs: Vec<Vec<f64>> = tests.iter().enumerate().map(|(k, s)| gauss(s.full.len() / 2, 1.0, 20 + k as u64)).collect();
        // Residual coloured (AR(1), 0.9) in the second test only.
        let mut coloured = white.clone();
        for i in 1..coloured[1].len() {
            coloured[1][i] += 0.9 * coloured[1][i - 1];
        }
        let some: Vec<Option<Vec<f64>>> = diffs.iter().cloned().map(Some).collect();
        let used = |r: &Vec<Vec<f64>>| -> Vec<Vec<f64>> {
            r.iter().zip(&tests).map(|(r, s)| r.iter().zip(&s.full.w).filter(|(_, w)| **w > 0.0).map(|(v, _)| *v).collect()).collect()
        };
        let w = whiteness(&tests, &white, &some).unwrap();
        assert!(w.pass && w.statistic <= 1.0, "{w:?}");
        assert!((w.statistic - whiteness_by_definition(&used(&white), &diffs)).abs() < 1e-12);
        let c = whiteness(&tests, &coloured, &some).unwrap();
        assert!(!c.pass && c.statistic > 3.0, "{c:?}");
        assert!((c.statistic - whiteness_by_definition(&used(&coloured), &diffs)).abs() < 1e-12);
        assert!(c.what.contains("lag 1, b.csv"), "{}", c.what);
        assert_eq!((c.name.as_str(), c.limit), ("whiteness", 1.0));
        // Without cycle differences there is nothing to compare with.
        assert!(whiteness(&tests, &coloured, &[None, None]).is_none());
    }

    #[test]
    fn independence_finds_a_residual_that_follows_x() {
        let tests = sine_tests(&[("a.csv", 2.0, 2.0), ("b.csv", 3.0, 2.0)]);
        let floor = floor_of(&tests, 1.0);
        let noise: Vec<Vec<f64>> = tests.iter().enumerate().map(|(k, s)| gauss(s.full.len(), 1.0, 30 + k as u64)).collect();
        let n_eff = tests.iter().map(|s| s.full.len() as f64).sum::<f64>();
        let quiet = independence(&tests, &noise, &floor, n_eff);
        let names: Vec<&str> = quiet.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["independent of x", "independent of v", "independent of a"]);
        assert!(quiet.iter().all(|c| c.pass && c.statistic < 0.05), "{quiet:?}");
        assert!(quiet[1].what.contains("on ẋ") && quiet[2].what.contains("on ẍ"), "{}", quiet[1].what);
        // Add a cubic in x of about one noise sd: x (and ẍ, which is −ω²x on a sine) fail.
        let res: Vec<Vec<f64>> =
            noise.iter().zip(&tests).map(|(r, s)| r.iter().zip(&s.full.x).map(|(r, x)| r + 2.0 * (x / 0.01).powi(3)).collect()).collect();
        let loud = independence(&tests, &res, &floor, n_eff);
        assert!(!loud[0].pass && loud[0].statistic > 0.5, "{loud:?}");
        // Its statistic is the binned share in noise-variance units.
        let (u, z) = pooled(&tests, &res, &floor);
        let total = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
        let ratio = (z.len() as f64 / n_eff).max(1.0);
        assert!((loud[0].statistic - binned(&u[0], &z, ratio).0 * total).abs() < 1e-12);
        // Fewer independent samples: chance explains more, the share falls.
        let fewer = independence(&tests, &res, &floor, n_eff / 50.0);
        assert!(fewer[0].statistic < loud[0].statistic);
        // The whole list: the level, whiteness (when there are cycle differences), x, ẋ, ẍ.
        let all = checks(&tests, &res, &floor, &[None, None], 0.011, n_eff);
        let names: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["level", "independent of x", "independent of v", "independent of a"]);
        let diffs = vec![Some(gauss(900, 1.0, 1)), Some(gauss(900, 1.0, 2))];
        assert_eq!(checks(&tests, &res, &floor, &diffs, 0.011, n_eff)[1].name, "whiteness");
    }
}
