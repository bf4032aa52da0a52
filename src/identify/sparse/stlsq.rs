//! Sequentially thresholded least squares (STLSQ, Brunton, Proctor & Kutz, PNAS 2016), on
//! columns first freed of collinear ones, and the plain least squares of the terms kept.
use super::library::KEPT;
use super::{COLLINEAR, PROBE_THRESHOLD};
use nalgebra::{DMatrix, DVector};

fn rms(c: &[f64], rows: &[usize]) -> f64 {
    (rows.iter().map(|&i| c[i] * c[i]).sum::<f64>() / rows.len().max(1) as f64).sqrt()
}

/// Columns (indexes into `cols`) that are not collinear with those before them, the [`KEPT`]
/// columns first: Gram–Schmidt in column order on the scaled columns, a column dropped when
/// less than [`COLLINEAR`] of its norm is outside the span of those kept (on a stroke with
/// x ≥ 0, |x| is x and x·|x| is x²: one of each pair goes).
pub fn independent(cols: &[Vec<f64>], rows: &[usize]) -> Vec<usize> {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut kept = Vec::new();
    for (j, c) in cols.iter().enumerate() {
        let s = rms(c, rows);
        if s <= 0.0 {
            continue;
        }
        let mut u: Vec<f64> = rows.iter().map(|&i| c[i] / s).collect();
        for q in &basis {
            let d: f64 = u.iter().zip(q).map(|(a, b)| a * b).sum();
            u.iter_mut().zip(q).for_each(|(a, b)| *a -= d * b);
        }
        let norm = u.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm >= COLLINEAR * (rows.len() as f64).sqrt() {
            u.iter_mut().for_each(|a| *a /= norm);
            basis.push(u);
            kept.push(j);
        }
    }
    kept
}

/// Least squares of `y` on the columns `active` over `rows`: coefficients and their standard
/// errors (σ²(AᵀA)⁻¹ with σ² = RSS/(n − p): samples taken as independent, so a lower bound
/// where the residual is coloured). None when singular.
pub fn least_squares(cols: &[Vec<f64>], y: &[f64], rows: &[usize], active: &[usize]) -> Option<(Vec<f64>, Vec<f64>)> {
    let (n, m) = (rows.len(), active.len());
    if n <= m {
        return None;
    }
    let a = DMatrix::from_fn(n, m, |r, j| cols[active[j]][rows[r]]);
    let b = DVector::from_iterator(n, rows.iter().map(|&i| y[i]));
    let ata = a.transpose() * &a;
    let inv = ata.clone().try_inverse()?;
    let sol = inv.clone() * (a.transpose() * &b);
    let rss = (&a * &sol - &b).norm_squared();
    let s2 = rss / (n - m) as f64;
    Some((sol.iter().copied().collect(), (0..m).map(|j| (s2 * inv[(j, j)]).max(0.0).sqrt()).collect()))
}

/// STLSQ on one set of rows over the columns `usable` (the [`KEPT`] ones among them never
/// thresholded): indexes of surviving probe terms (after the [`KEPT`] columns) and their
/// coefficients.
pub fn stlsq(cols: &[Vec<f64>], y: &[f64], rows: &[usize], usable: &[usize]) -> Vec<(usize, f64)> {
    let rms_y = (rows.iter().map(|&i| y[i] * y[i]).sum::<f64>() / rows.len().max(1) as f64).sqrt().max(1e-300);
    let scale: Vec<f64> = cols.iter().map(|c| rms(c, rows)).collect();
    let mut active: Vec<usize> = usable.iter().copied().filter(|&j| scale[j] > 0.0).collect();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collinear_columns_go_and_least_squares_has_its_errors() {
        // x ≥ 0 throughout: |x| is x, x·|x| is x².
        let x: Vec<f64> = (0..200).map(|i| 0.01 + 0.01 * (i as f64 * 0.1).sin()).collect();
        let rows: Vec<usize> = (0..x.len()).collect();
        let mut cols: Vec<Vec<f64>> = (0..KEPT).map(|j| rows.iter().map(|i| ((i * (j + 7)) % 13) as f64).collect()).collect();
        cols.push(x.clone());
        cols.push(x.iter().map(|x| x.abs()).collect());
        cols.push(x.iter().map(|x| x * x).collect());
        cols.push(x.iter().map(|x| x * x.abs()).collect());
        cols.push(vec![0.0; x.len()]);
        let ind = independent(&cols, &rows);
        assert_eq!(ind, vec![0, 1, 2, 3, 4, KEPT, KEPT + 2]);
        // y = 3 + 2·x² exactly: the coefficients back, errors ~0.
        let y: Vec<f64> = x.iter().map(|x| 2.0 * x * x).collect();
        let (c, se) = least_squares(&cols, &y, &rows, &[KEPT + 2]).unwrap();
        assert!((c[0] - 2.0).abs() < 1e-9 && se[0] < 1e-9, "{c:?} {se:?}");
        // With noise the error is the textbook one: σ/√Σx² for one column.
        let e: Vec<f64> = (0..x.len()).map(|i| if i % 2 == 0 { 1e-5 } else { -1e-5 }).collect();
        let y: Vec<f64> = x.iter().zip(&e).map(|(x, e)| 2.0 * x + e).collect();
        let (c, se) = least_squares(&cols, &y, &rows, &[KEPT]).unwrap();
        let sxx: f64 = x.iter().map(|x| x * x).sum();
        let rss: f64 = x.iter().zip(&y).map(|(x, y)| (y - c[0] * x).powi(2)).sum();
        assert!((se[0] - (rss / 199.0 / sxx).sqrt()).abs() < 1e-12 * se[0].max(1.0));
        assert!(least_squares(&cols, &y, &rows[..1], &[KEPT, KEPT + 2]).is_none());
        assert!(least_squares(&cols, &y, &rows, &[KEPT, KEPT + 1]).is_none());
    }
}
