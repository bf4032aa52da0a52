//! Axis ticks and number formatting: nice steps (1, 2, 5 × 10^k), labels without trailing
//! zeros, a common ×10^k factor for very large or very small values, decades on log axes.

/// A "nice" step (1, 2, 2.5 or 5 × 10^k) giving about `count` intervals over `span`.
pub fn nice_step(span: f64, count: usize) -> f64 {
    let raw = span.abs() / count.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 2.5 {
        2.5
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Tick values: multiples of a nice step inside [lo, hi], about `count` of them.
pub fn ticks(lo: f64, hi: f64, count: usize) -> (Vec<f64>, f64) {
    let step = nice_step(hi - lo, count);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let v = (first..=last.min(first + 50)).map(|k| k as f64 * step).map(|t| if t.abs() < step * 1e-9 { 0.0 } else { t }).collect();
    (v, step)
}

/// The power of ten (a multiple of 3) factored out of an axis whose values are all very large
/// (≥ 10⁵) or very small (< 10⁻³); 0 when plain numbers read well.
pub fn axis_exponent(lo: f64, hi: f64) -> i32 {
    let mag = lo.abs().max(hi.abs());
    if !(mag.is_finite() && mag > 0.0) || (1e-3..1e5).contains(&mag) {
        return 0;
    }
    3 * (mag.log10() / 3.0).floor() as i32
}

/// A tick label: `v / 10^exponent` with as many decimals as the step needs, no trailing zeros,
/// a true minus sign.
pub fn tick_label(v: f64, step: f64, exponent: i32) -> String {
    let scale = 10f64.powi(exponent);
    let (v, step) = (v / scale, step / scale);
    // As many decimals as the step has (2.5 → 1), so neighbouring ticks never read the same.
    let decimals = if step > 0.0 && step.is_finite() {
        (0..12)
            .find(|d| {
                let m = step * 10f64.powi(*d);
                (m - m.round()).abs() < 1e-6 * m.max(1.0)
            })
            .unwrap_or(12) as usize
    } else {
        3
    };
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if s == "-0" {
        s = "0".into();
    }
    s.replace('-', "−")
}

/// "×10³" for an axis factor.
pub fn exponent_note(exponent: i32) -> String {
    format!("×10{}", superscript(exponent))
}

/// 10^k written with superscript digits: the label of a decade on a log axis.
pub fn decade_label(k: i32) -> String {
    match k {
        0 => "1".into(),
        1 => "10".into(),
        _ => format!("10{}", superscript(k)),
    }
}

fn superscript(k: i32) -> String {
    k.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// A value for a readout (hover, tables): 4 significant digits, the same ×10^k rule.
pub fn readout(v: f64) -> String {
    if !v.is_finite() {
        return "—".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    let e = axis_exponent(v, v);
    let step = 10f64.powi(mag - 3);
    let s = tick_label(v, step, e);
    if e == 0 {
        s
    } else {
        format!("{s}{}", exponent_note(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_have_no_trailing_zeros() {
        let (t, step) = ticks(-20.0, 20.0, 4);
        let l: Vec<String> = t.iter().map(|v| tick_label(*v, step, 0)).collect();
        assert_eq!(l, ["−20", "−10", "0", "10", "20"]);
        let (t, step) = ticks(0.0, 1.0, 4);
        let l: Vec<String> = t.iter().map(|v| tick_label(*v, step, 0)).collect();
        assert_eq!(l, ["0", "0.25", "0.5", "0.75", "1"]);
        assert_eq!(tick_label(10000.0, 5000.0, 0), "10000");
        assert_eq!(tick_label(600.0, 100.0, 0), "600");
        assert_eq!(tick_label(2.5, 2.5, 0), "2.5");
        assert_eq!(tick_label(5.0, 2.5, 0), "5");
    }

    #[test]
    fn large_and_small_axes_take_a_factor() {
        assert_eq!(axis_exponent(0.0, 250000.0), 3);
        assert_eq!(axis_exponent(0.0, 2.0e-5), -6);
        assert_eq!(axis_exponent(-3000.0, 3000.0), 0);
        assert_eq!(tick_label(250000.0, 50000.0, 3), "250");
        assert_eq!(exponent_note(-6), "×10⁻⁶");
        assert_eq!(decade_label(-3), "10⁻³");
        assert_eq!(readout(1234.567), "1235");
        assert_eq!(readout(0.012345), "0.01235");
    }

    #[test]
    fn tick_count_follows_the_request() {
        for n in [2usize, 4, 8] {
            let (t, _) = ticks(0.0, 37.0, n);
            assert!(t.len() >= n / 2 + 1 && t.len() <= 2 * n + 1, "{n}: {t:?}");
        }
    }
}
