//! Structure checks on the residual, each stated with its limit: the level (NRMSE against the
//! floor), whiteness against the noise's own colour (the residual's ACF against the ACF of the
//! cycle differences, which hold the same noise), and independence of x, ẋ, ẍ (share of the
//! residual's variance that bin means on each explain, beyond what noise gives). `adequate`
//! needs all of them.
use super::fit::Prepared;
use super::noise::NoiseFloor;
use super::signature::pooled;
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
