//! The lab on REAL measurements (tests/data/brfd-ds3: a banded rotary friction damper with
//! free play, ten sine tests at 1024 Hz; see its SOURCE.md, CC BY-SA 4.0). There is no hidden
//! truth here: the lab is held to a classic baseline computed in this test on the same files
//! (zero-phase Butterworth, central differences, plain least squares on eq. 14's terms) and to
//! honesty, never to numbers of its own.
use inerter_lab::effects::{smooth_sign, Model};
use inerter_lab::identify::fit::prepare;
use inerter_lab::identify::{self, parse_measurement, Campaign, Measurement};
use nalgebra::{DMatrix, DVector};

fn campaign() -> Campaign {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/brfd-ds3/steady");
    let mut names: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    names.sort();
    let tests = names
        .iter()
        .map(|p| parse_measurement(&p.file_name().unwrap().to_string_lossy(), &std::fs::read_to_string(p).unwrap()).unwrap())
        .collect();
    Campaign { tests }
}

/// Second-order Butterworth low-pass at `fc` Hz (bilinear transform), run forwards then
/// backwards (zero phase), the ends padded by reflection.
fn filtfilt(x: &[f64], fc: f64, rate: f64) -> Vec<f64> {
    let k = (std::f64::consts::PI * fc / rate).tan();
    let q = std::f64::consts::FRAC_1_SQRT_2;
    let norm = 1.0 / (1.0 + k / q + k * k);
    let (b0, b1, b2) = (k * k * norm, 2.0 * k * k * norm, k * k * norm);
    let (a1, a2) = (2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm);
    let pass = |u: &[f64]| -> Vec<f64> {
        let (mut x1, mut x2, mut y1, mut y2) = (u[0], u[0], u[0], u[0]);
        u.iter()
            .map(|&x0| {
                let y0 = b0 * x0 + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
                (x2, x1, y2, y1) = (x1, x0, y1, y0);
                y0
            })
            .collect()
    };
    let pad = (3.0 * rate / fc) as usize;
    let n = x.len();
    let mut ext: Vec<f64> = (1..=pad).rev().map(|i| 2.0 * x[0] - x[i.min(n - 1)]).collect();
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[(n - 1).saturating_sub(i)]));
    let mut y = pass(&ext);
    y.reverse();
    let mut y = pass(&y);
    y.reverse();
    y[pad..pad + n].to_vec()
}

/// The classic baseline: x filtered at `fc`, ẋ and ẍ by central differences, least squares of
/// the force on eq. 14's terms (ẍ, ẋ, ẋ|ẋ|, sign ẋ as the lab smooths it) and a constant, over
/// all tests jointly, the ends (a filter settling time) left out. With `physical`, b, C2, C1
/// and f0 are held ≥ 0 as the lab's own bounds hold them (an inertance, dampers and a friction
/// that give no energy): the least squares over every set of them at zero, the best feasible
/// one. Pooled NRMSE √(Σr²/Σf²) and the coefficients (b, C2, C1, f0, constant).
fn baseline(c: &Campaign, fc: f64, physical: bool) -> (f64, Vec<f64>) {
    let mut rows: Vec<[f64; 5]> = Vec::new();
    let mut f = Vec::new();
    // The samples the lab's NRMSE counts (the interior of its derivative window), or fewer
    // where the filter settles longer.
    let prepared = prepare(c);
    for (m, s) in c.tests.iter().zip(&prepared) {
        let rate = measurement_rate(m);
        let xs = filtfilt(&m.x, fc, rate);
        let h = 1.0 / rate;
        let skip = (rate / fc) as usize + 1;
        assert_eq!(s.whole.t.len(), m.t.len());
        for i in s.lo.max(skip)..(s.lo + s.full.len()).min(m.t.len() - skip) {
            let v = (xs[i + 1] - xs[i - 1]) / (2.0 * h);
            let a = (xs[i + 1] - 2.0 * xs[i] + xs[i - 1]) / (h * h);
            rows.push([a, v, v * v.abs(), smooth_sign(v), 1.0]);
            f.push(m.force[i]);
        }
    }
    let b = DVector::from_vec(f);
    let mut best: Option<(f64, Vec<f64>)> = None;
    for zeros in 0..if physical { 16 } else { 1 } {
        let free: Vec<usize> = (0..5).filter(|&j| j == 4 || zeros & (1 << j) == 0).collect();
        let a = DMatrix::from_fn(rows.len(), free.len(), |r, j| rows[r][free[j]]);
        let sol = a.clone().svd(true, true).solve(&b, 1e-12).unwrap();
        let mut coef = vec![0.0; 5];
        free.iter().zip(sol.iter()).for_each(|(&j, &c)| coef[j] = c);
        if physical && coef[..4].iter().any(|c| *c < 0.0) {
            continue;
        }
        let nrmse = ((&a * &sol - &b).norm_squared() / b.norm_squared()).sqrt();
        if best.as_ref().is_none_or(|b| nrmse < b.0) {
            best = Some((nrmse, coef));
        }
    }
    best.unwrap()
}

fn measurement_rate(m: &Measurement) -> f64 {
    (m.t.len() - 1) as f64 / (m.t[m.t.len() - 1] - m.t[0])
}

#[test]
fn the_paper_fit_is_at_or_below_the_classic_baseline() {
    let c = campaign();
    assert_eq!(c.tests.len(), 10);
    assert!(c.tests.iter().all(|m| (measurement_rate(m) - 1024.0).abs() < 1e-3));
    let lab = identify::fit(&c, &Model::parse("paper").unwrap(), None);
    println!("lab: NRMSE {:.4}, {:?}", lab.nrmse, lab.params.iter().map(|p| (p.name.clone(), p.value)).collect::<Vec<_>>());
    // The baseline at its best over the cut-offs a user of it would try.
    for fc in [5.0, 10.0, 20.0, 50.0, 100.0] {
        let (physical, pc) = baseline(&c, fc, true);
        let (free, fcoef) = baseline(&c, fc, false);
        let e = |c: &[f64]| c.iter().map(|c| format!("{c:.3e}")).collect::<Vec<_>>().join(" ");
        println!(
            "Butterworth {fc} Hz + least squares: {physical:.4} with b, C2, C1, f0 ≥ 0 [{}]; {free:.4} unbounded [{}]",
            e(&pc),
            e(&fcoef)
        );
        assert!(lab.nrmse <= physical * (1.0 + 1e-9), "lab {:.4} above the classic baseline {physical:.4} at {fc} Hz", lab.nrmse);
        // Below the lab only by leaving physics: a negative inertance or damping.
        if free < lab.nrmse {
            assert!(fcoef[..4].iter().any(|c| *c < 0.0), "an unbounded baseline below the lab with physical values: {fcoef:?}");
        }
    }
}

/// The diagnosis of the real campaign is honest: not adequate above its floor, its first
/// suggestion lowers the held-out error, and a proposal (if any) is one a person would write.
#[test]
fn the_diagnosis_of_real_data_is_honest() {
    let c = campaign();
    let d = identify::diagnose(&c, &Model::parse("paper").unwrap(), None, &mut |_, _| {});
    println!("{:?}: NRMSE {:.4} (held out {:.4}), floor {:.5}", d.status, d.fit.nrmse, d.fit.heldout_nrmse, d.noise_floor);
    for s in &d.suggestions {
        println!("  {}: NRMSE {:.4}, held out {:.4}, ΔBIC {:.0}", s.effect, s.nrmse, s.heldout_nrmse, s.delta_bic);
    }
    let level = identify::verdict::LEVEL_FACTOR;
    assert!(!d.adequate || d.fit.nrmse <= level * d.noise_floor, "adequate at {:.4} against the floor {:.5}", d.fit.nrmse, d.noise_floor);
    if let Some(s) = d.suggestions.first() {
        assert!(s.heldout_nrmse < d.fit.heldout_nrmse, "{} does not lower the held-out error", s.effect);
        assert!(!s.adequate_after || s.nrmse <= level * d.noise_floor);
    }
    if let Some(p) = d.signature.as_ref().and_then(|s| s.proposal.as_ref()) {
        assert!(p.terms.len() <= 4 && p.force_shares.iter().all(|s| *s <= 3.0), "{p:?}");
    }
}
