//! Sequentially thresholded least squares (STLSQ, Brunton, Proctor & Kutz, PNAS 2016).
use super::library::KEPT;
use super::PROBE_THRESHOLD;
use nalgebra::{DMatrix, DVector};

/// STLSQ on one set of rows: indexes of surviving probe terms (after the [`KEPT`] columns)
/// and their coefficients.
pub fn stlsq(cols: &[Vec<f64>], y: &[f64], rows: &[usize]) -> Vec<(usize, f64)> {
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
