//! A candidate's evidence in words a student reads: the effect's own part from its file
//! ([`effects::Effect::evidence`]) on the plain data it reads, the general part (the error
//! before and after, and where it falls) the same for every effect.
use super::fit::Prepared;
use super::plots::Equivalent;
use super::FitReport;
use crate::effects::{self, Model};

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x * x;
        n += 1;
    }
    if n == 0 {
        0.0
    } else {
        (s / n as f64).sqrt()
    }
}

/// Words a student reads: what the data show and what the fit found, with numbers. The
/// effect's own part comes from [`effects::Effect::evidence`] (its file); the general part —
/// the error before and after, and where it falls — is the same for every effect.
#[allow(clippy::too_many_arguments)]
pub(super) fn evidence(
    id: &str,
    tests: &[Prepared],
    base: &FitReport,
    cand: &FitReport,
    base_f: &[Vec<f64>],
    cand_f: &[Vec<f64>],
    base_eq: &[Equivalent],
    cm: &Model,
    p: &[f64],
) -> String {
    // Where the error falls most.
    let mut gains: Vec<(String, f64, f64)> = tests
        .iter()
        .zip(base_f.iter().zip(cand_f))
        .map(|(s, (b, c))| {
            (s.file.clone(), rms(s.full.f.iter().zip(b).map(|(m, v)| m - v)), rms(s.full.f.iter().zip(c).map(|(m, v)| m - v)))
        })
        .collect();
    crate::sorting::sort_by_f64_desc(&mut gains, |g| g.1 - g.2);
    let top: Vec<String> = gains.iter().take(2).map(|(f, a, b)| format!("{f} ({a:.1} → {b:.1} N RMS)")).collect();
    let general = format!(
        "Adding it lowers the NRMSE from {:.4} to {:.4} (noise floor {:.4}); the misfit it removes is mostly in {}.",
        base.nrmse,
        cand.nrmse,
        base.noise_floor,
        top.join(" and ")
    );
    let specific = evidence_ctx(tests, base_f, base_eq, cm, p, |ev| {
        let (j, e) = cm.effects().iter().enumerate().find(|(_, e)| e.info().id == id)?;
        let o = cm.offsets()[j];
        e.evidence(&p[o..o + cm.param_count(j)], ev)
    })
    .unwrap_or_else(|| {
        // Generic: the fitted values against the geometry's (a custom effect's: its start), and
        // the effect's fingerprint.
        let from = if cm.customs().iter().any(|e| e.info().id == id) { "start" } else { "geometry" };
        let parts: Vec<String> = cand
            .params
            .iter()
            .filter(|q| q.effect == id)
            .map(|q| format!("{} = {:.4} {} ({from}: {:.4})", q.name, q.value, q.unit, q.prior))
            .collect();
        let fingerprint = cm.effects().iter().find(|e| e.info().id == id).map(|e| e.info().fingerprint).unwrap_or("");
        format!("The fit finds {}. {fingerprint}", parts.join(", "))
    });
    format!("{specific} {general}")
}

/// The plain data an effect's evidence reads ([`effects::evidence::EvidenceCtx`]), handed to `f`.
fn evidence_ctx<T>(
    tests: &[Prepared],
    base_f: &[Vec<f64>],
    base_eq: &[Equivalent],
    cm: &Model,
    p: &[f64],
    f: impl FnOnce(&effects::evidence::EvidenceCtx) -> T,
) -> T {
    use effects::evidence::{EvidenceCtx, EvidenceTest, Reading};
    let views: Vec<EvidenceTest> = tests
        .iter()
        .zip(base_f)
        .map(|(s, bf)| {
            let cyc = super::plots::diagnostics_cycles(s, bf);
            EvidenceTest {
                file: &s.file,
                freq: s.freq,
                t: &s.full.t,
                v: &s.full.v,
                f: &s.full.f,
                base: bf,
                c_eq_first_last: (cyc.len() >= 3).then(|| (cyc[0].c_eq_measured, cyc[cyc.len() - 1].c_eq_measured)),
            }
        })
        .collect();
    // Sine tests sorted by frequency for b_eq/c_eq trends.
    let mut order: Vec<usize> = (0..tests.len()).filter(|&i| base_eq[i].b_measured.is_finite()).collect();
    crate::sorting::sort_by_f64(&mut order, |&i| tests[i].freq);
    let reading = |i: usize| Reading {
        freq: tests[i].freq,
        b_measured: base_eq[i].b_measured,
        b_model: base_eq[i].b_model,
        c_measured: base_eq[i].c_measured,
        c_model: base_eq[i].c_model,
    };
    let trend = match (order.first().copied(), order.last().copied()) {
        (Some(l), Some(h)) if l != h => Some((reading(l), reading(h))),
        _ => None,
    };
    f(&EvidenceCtx { model: cm, params: p, tests: &views, trend })
}
