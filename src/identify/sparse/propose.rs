//! The proposal: STLSQ on all rows, kept where it is stable over bootstrap resamples of the
//! tests, written as a ready custom effect.
use super::library::{kept_value, probe_terms, stroke_centre, KEPT};
use super::stlsq::{independent, least_squares, stlsq};
use super::{MAX_CANCELLATION, MAX_TERMS, PROBE_BOOTSTRAP, PROBE_STABILITY, SIGNIFICANCE};
use crate::identify::fit::Prepared;
use serde::{Deserialize, Serialize};

/// A custom effect the probe regression proposes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Proposal {
    /// Ready for `--custom` / the page's editor.
    pub definition: String,
    pub terms: Vec<String>,
    /// Share of bootstrap resamples of the tests in which each term survived.
    pub stability: Vec<f64>,
    /// Each term's coefficient (its start value in `definition`), standard error, and RMS
    /// over the measured force's RMS.
    pub coefficients: Vec<f64>,
    pub std_errors: Vec<f64>,
    pub force_shares: Vec<f64>,
    /// NRMSE of the model with the proposal fitted jointly (filled by the diagnosis).
    pub nrmse: Option<f64>,
}

/// Sparse regression of the residual on probe terms, stable over bootstrap resamples of the
/// tests: the proposed custom effect, or None when no term survives. Collinear probe columns
/// are left out first; of the stable terms the [`MAX_TERMS`] largest (by RMS) are refitted
/// by least squares beside the kept paper terms.
///
/// x is measured from the sensor's zero and, on a stroke off centre, from the stroke's middle
/// too ([`stroke_centre`]): a law may act about either (a one-sided spring about the device's
/// zero; a seal or a gas spring about the middle of the stroke). Of the two proposals the one
/// with fewer terms is kept, on a tie the one whose terms cancel less (smaller sum of force
/// shares): from the wrong origin the same force takes more terms, in cancelling pairs.
pub fn propose(tests: &[Prepared], res: &[Vec<f64>], line: Option<f64>, taken: &[&str]) -> Option<Proposal> {
    let centre = stroke_centre(tests.iter().flat_map(|s| s.full.x.iter().zip(&s.full.w).filter(|(_, w)| **w > 0.0).map(|(x, _)| *x)));
    let at_zero = propose_about(tests, res, line, taken, 0.0);
    if centre == 0.0 {
        return at_zero;
    }
    let at_centre = propose_about(tests, res, line, taken, centre);
    let size = |p: &Proposal| (p.terms.len(), p.force_shares.iter().sum::<f64>());
    match (at_zero, at_centre) {
        (Some(z), Some(c)) => {
            let (sz, sc) = (size(&z), size(&c));
            Some(if sc.0 < sz.0 || (sc.0 == sz.0 && sc.1 < sz.1) { c } else { z })
        }
        (z, c) => z.or(c),
    }
}

/// [`propose`] with x measured from `centre` (m).
fn propose_about(tests: &[Prepared], res: &[Vec<f64>], line: Option<f64>, taken: &[&str], centre: f64) -> Option<Proposal> {
    let terms = probe_terms(line);
    // Rows: used samples, at most ~4000 per test (evenly thinned). Columns: the kept paper
    // terms, then the probes.
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); KEPT + terms.len()];
    let mut y = Vec::new();
    let mut force = Vec::new();
    let mut test_rows: Vec<Vec<usize>> = Vec::new();
    for (s, r) in tests.iter().zip(res) {
        let stride = (s.full.len() / 4000).max(1);
        let mut rows = Vec::new();
        for i in (0..s.full.len()).step_by(stride) {
            if s.full.w[i] == 0.0 {
                continue;
            }
            let (x, v, a, t) = (s.full.x[i] - centre, s.full.v[i], s.full.a[i], s.full.t[i] - s.full.t[0]);
            for (j, c) in cols.iter_mut().enumerate() {
                c.push(if j < KEPT { kept_value(j, v, a) } else { terms[j - KEPT].value(x, v, a, t) });
            }
            rows.push(y.len());
            y.push(r[i]);
            force.push(s.full.f[i]);
        }
        test_rows.push(rows);
    }
    if y.len() < 50 {
        return None;
    }
    let all: Vec<usize> = (0..y.len()).collect();
    let usable = independent(&cols, &all);
    let full = stlsq(&cols, &y, &all, &usable);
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
        for (j, _) in stlsq(&cols, &y, &rows, &usable) {
            counts[j] += 1;
        }
    }
    let rms = |c: &[f64]| (c.iter().map(|v| v * v).sum::<f64>() / c.len() as f64).sqrt();
    let mut stable: Vec<(usize, f64)> =
        full.into_iter().filter(|(j, _)| counts[*j] as f64 >= PROBE_STABILITY * PROBE_BOOTSTRAP as f64).collect();
    crate::sorting::sort_by_f64_desc(&mut stable, |s| s.1.abs() * rms(&cols[KEPT + s.0]));
    stable.truncate(MAX_TERMS);
    crate::sorting::sort_by_f64(&mut stable, |s| s.0 as f64);
    // Refit the terms kept, beside the paper's: coefficients and standard errors; a term
    // within SIGNIFICANCE standard errors of zero goes (the noise alone proposes such terms).
    let kept: Vec<usize> = (0..KEPT).filter(|j| usable.contains(j)).collect();
    let mut terms_kept: Vec<usize> = stable.iter().map(|s| s.0).collect();
    if terms_kept.is_empty() {
        return None;
    }
    let stable: Vec<(usize, f64, f64)> = loop {
        let active: Vec<usize> = kept.iter().copied().chain(terms_kept.iter().map(|j| KEPT + j)).collect();
        let (coef, se) = least_squares(&cols, &y, &all, &active)?;
        let fitted: Vec<(usize, f64, f64)> =
            terms_kept.iter().enumerate().map(|(i, &j)| (j, coef[kept.len() + i], se[kept.len() + i])).collect();
        let significant: Vec<usize> = fitted.iter().filter(|(_, c, e)| c.abs() >= SIGNIFICANCE * e).map(|f| f.0).collect();
        if significant.len() == terms_kept.len() {
            break fitted;
        }
        if significant.is_empty() {
            return None;
        }
        terms_kept = significant;
    };
    // Terms that cancel each other (module docs of MAX_CANCELLATION): no proposal.
    let sum: Vec<f64> = (0..y.len()).map(|r| stable.iter().map(|(j, c, _)| c * cols[KEPT + j][r]).sum()).collect();
    let separate: f64 = stable.iter().map(|(j, c, _)| c.abs() * rms(&cols[KEPT + j])).sum();
    if separate > MAX_CANCELLATION * rms(&sum) {
        return None;
    }
    let force_rms = rms(&force).max(1e-300);
    let mut name = "probe".to_string();
    let mut k = 2;
    while taken.contains(&name.as_str()) {
        name = format!("probe{k}");
        k += 1;
    }
    let expr: Vec<String> =
        stable.iter().enumerate().map(|(i, (j, _, _))| format!("p{}*{}", i + 1, terms[*j].name_about(centre))).collect();
    let starts: Vec<String> = stable.iter().enumerate().map(|(i, (_, c, _))| format!("p{}~{:.4e}", i + 1, c)).collect();
    Some(Proposal {
        definition: format!("{name}={}, {}", expr.join("+"), starts.join(", ")),
        terms: stable.iter().map(|(j, _, _)| terms[*j].name_about(centre)).collect(),
        stability: stable.iter().map(|(j, _, _)| counts[*j] as f64 / PROBE_BOOTSTRAP as f64).collect(),
        coefficients: stable.iter().map(|s| s.1).collect(),
        std_errors: stable.iter().map(|s| s.2).collect(),
        force_shares: stable.iter().map(|(j, c, _)| c.abs() * rms(&cols[KEPT + j]) / force_rms).collect(),
        nrmse: None,
    })
}
