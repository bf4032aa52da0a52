//! Axis ranges and ticks (linear and log).
use super::format;

pub(super) fn axis_value(v: f64, log: bool) -> Option<f64> {
    if !v.is_finite() {
        return None;
    }
    if log {
        (v > 0.0).then(|| v.log10())
    } else {
        Some(v)
    }
}

/// Range of the values in axis space, padded by 5 %.
pub(super) fn span(values: impl Iterator<Item = f64>, log: bool, include_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter_map(|v| axis_value(v, log)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if include_zero && !log {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let d = if log { 0.5 } else { 0.5 + 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (if include_zero && lo == 0.0 { 0.0 } else { lo - pad }, hi + pad)
}

/// Ticks of an axis in axis space with their labels, about `count` of them.
pub(super) fn axis_ticks(lo: f64, hi: f64, log: bool, count: usize) -> (Vec<(f64, String)>, i32) {
    if log {
        let (k0, k1) = (lo.ceil() as i32, hi.floor() as i32);
        let decades = (k1 - k0 + 1).max(0) as usize;
        if decades >= 2 {
            let every = decades.div_ceil(count.max(1)).max(1);
            return ((k0..=k1).filter(|k| (k - k0) as usize % every == 0).map(|k| (k as f64, format::decade_label(k))).collect(), 0);
        }
        // Less than two decades shown: m × 10^k, the densest of 1-2-5, 1-3 and 1 that gives
        // at most `count` ticks (but at least two); a narrow range with fewer than two 1-2-5
        // ticks takes every integer mantissa.
        let ticks_of = |mantissas: &[f64]| {
            let mut t = Vec::new();
            for k in (lo.floor() as i32)..=(hi.ceil() as i32) {
                for &m in mantissas {
                    let v = m * 10f64.powi(k);
                    let a = v.log10();
                    if a >= lo && a <= hi {
                        t.push((a, format::readout(v)));
                    }
                }
            }
            t
        };
        let sets: [&[f64]; 3] = [&[1.0, 2.0, 5.0], &[1.0, 3.0], &[1.0]];
        let all: Vec<_> = sets.iter().map(|m| ticks_of(m)).collect();
        if all[0].len() < 2 {
            let dense = ticks_of(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
            return (if dense.len() >= 2 { dense } else { all.into_iter().next().unwrap() }, 0);
        }
        let fit = all.iter().position(|t| t.len() >= 2 && t.len() <= count.max(2));
        let pick = fit.unwrap_or_else(|| all.iter().rposition(|t| t.len() >= 2).unwrap_or(0));
        return (all.into_iter().nth(pick).unwrap(), 0);
    }
    let e = format::axis_exponent(lo, hi);
    // At least two ticks: one alone gives no scale (a short plot asks for few).
    let (mut t, mut step) = format::ticks(lo, hi, count);
    for more in count + 1..count + 6 {
        if t.len() >= 2 {
            break;
        }
        (t, step) = format::ticks(lo, hi, more);
    }
    (t.into_iter().map(|v| (v, format::tick_label(v, step, e))).collect(), e)
}
