//! The classic baseline the lab is held to on data it did not make (real measurements, the
//! second generator's strokes): zero-phase Butterworth, central differences and plain least
//! squares on eq. 14's terms, written here and not taken from the library.
#![allow(dead_code)]
use inerter_lab::effects::smooth_sign;
use inerter_lab::identify::fit::prepare;
use inerter_lab::identify::{Campaign, Measurement};
use nalgebra::{DMatrix, DVector};

/// Second-order Butterworth low-pass at `fc` Hz (bilinear transform), run forwards then
/// backwards (zero phase), the ends padded by reflection.
pub fn filtfilt(x: &[f64], fc: f64, rate: f64) -> Vec<f64> {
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
pub fn baseline(c: &Campaign, fc: f64, physical: bool) -> (f64, Vec<f64>) {
    let mut rows: Vec<[f64; 5]> = Vec::new();
    let mut f = Vec::new();
    // The samples the lab's NRMSE counts (the interior of its derivative window, off the
    // reversals), or fewer where the filter settles longer.
    let prepared = prepare(c);
    for (m, s) in c.tests.iter().zip(&prepared) {
        let rate = measurement_rate(m);
        let xs = filtfilt(&m.x, fc, rate);
        let h = 1.0 / rate;
        let skip = (rate / fc) as usize + 1;
        assert_eq!(s.whole.t.len(), m.t.len());
        for i in s.lo.max(skip)..(s.lo + s.full.len()).min(m.t.len() - skip) {
            // Samples the lab's NRMSE leaves out (where |ẋ| is within its noise, at reversals
            // and dwells: friction's sign cannot be read there) are left out here too.
            if s.whole.w[i] == 0.0 {
                continue;
            }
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

pub fn measurement_rate(m: &Measurement) -> f64 {
    (m.t.len() - 1) as f64 / (m.t[m.t.len() - 1] - m.t[0])
}

/// The generic term library a sparse-regression user would fit instead (issue 23's second
/// yardstick): eq. 14's terms (ẍ, ẋ, ẋ|ẋ|, sign ẋ as the lab smooths it), then x, x², x³, ẋ³,
/// x·ẋ and |ẋ|·x with x centred on each test's mean, and one constant per test; ẋ and ẍ from x
/// filtered at `fc` as in [`baseline`], plain least squares over all tests jointly on the same
/// samples. Pooled NRMSE and the number of columns.
pub fn generic(c: &Campaign, fc: f64) -> (f64, usize) {
    const TERMS: usize = 10;
    let nt = c.tests.len();
    let mut rows: Vec<f64> = Vec::new();
    let mut f = Vec::new();
    let prepared = prepare(c);
    for (k, (m, s)) in c.tests.iter().zip(&prepared).enumerate() {
        let rate = measurement_rate(m);
        let xs = filtfilt(&m.x, fc, rate);
        let h = 1.0 / rate;
        let skip = (rate / fc) as usize + 1;
        let range = s.lo.max(skip)..(s.lo + s.full.len()).min(m.t.len() - skip);
        let mean = range.clone().map(|i| xs[i]).sum::<f64>() / range.len().max(1) as f64;
        for i in range {
            if s.whole.w[i] == 0.0 {
                continue;
            }
            let v = (xs[i + 1] - xs[i - 1]) / (2.0 * h);
            let a = (xs[i + 1] - 2.0 * xs[i] + xs[i - 1]) / (h * h);
            let x = xs[i] - mean;
            rows.extend_from_slice(&[a, v, v * v.abs(), smooth_sign(v), x, x * x, x * x * x, v * v * v, x * v, v.abs() * x]);
            rows.extend((0..nt).map(|j| if j == k { 1.0 } else { 0.0 }));
            f.push(m.force[i]);
        }
    }
    let cols = TERMS + nt;
    let a = DMatrix::from_row_slice(f.len(), cols, &rows);
    // Columns scaled to unit norm (x³ and ẍ differ by ten decades), then least squares.
    let scale: Vec<f64> = a.column_iter().map(|c| c.norm().max(1e-300)).collect();
    let an = DMatrix::from_fn(a.nrows(), cols, |r, j| a[(r, j)] / scale[j]);
    let b = DVector::from_vec(f);
    let sol = an.clone().svd(true, true).solve(&b, 1e-13).unwrap();
    (((&an * &sol - &b).norm_squared() / b.norm_squared()).sqrt(), cols)
}
