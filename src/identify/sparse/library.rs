//! The probe terms of the sparse regression (SPEC expression syntax), and the paper's own
//! terms kept beside them.
use crate::numerics::sign;

/// A generic probe term: its name ([`ProbeTerm::name`], SPEC expression syntax, what the
/// proposal writes) and its value at a sample ([`ProbeTerm::value`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProbeTerm {
    X,
    X3,
    XAbsX,
    X2,
    AbsX,
    V3,
    AbsV,
    V2,
    XV,
    AbsXV,
    X2SignV,
    AbsXSignV,
    AAbsX,
    T,
    TV,
    /// sin(2π·f·t) at the fixed line f, Hz.
    Sin(f64),
    /// cos(2π·f·t) at the fixed line f, Hz.
    Cos(f64),
}

/// The terms without a frequency, in the regression's column order.
const PLAIN: [ProbeTerm; 15] = {
    use ProbeTerm::*;
    [X, X3, XAbsX, X2, AbsX, V3, AbsV, V2, XV, AbsXV, X2SignV, AbsXSignV, AAbsX, T, TV]
};

/// Generic probe terms for the sparse regression; with a fixed line at `line` Hz, its sine
/// and cosine last.
pub fn probe_terms(line: Option<f64>) -> Vec<ProbeTerm> {
    let mut t = PLAIN.to_vec();
    if let Some(f) = line {
        t.push(ProbeTerm::Sin(f));
        t.push(ProbeTerm::Cos(f));
    }
    t
}

/// Angular frequency 2π·f, rad/s.
fn omega(f: f64) -> f64 {
    2.0 * std::f64::consts::PI * f
}

/// 2π·f as the term's name writes it (7 decimals), read back as a number: the column is the
/// term the proposal writes (and the custom effect then evaluates), to the bit.
fn written_omega(f: f64) -> f64 {
    format!("{:.7}", omega(f)).parse().unwrap_or(0.0)
}

impl ProbeTerm {
    /// The term in SPEC expression syntax (shown, serialised and proposed).
    pub fn name(&self) -> String {
        use ProbeTerm::*;
        match self {
            X => "x".into(),
            X3 => "x^3".into(),
            XAbsX => "x*abs(x)".into(),
            X2 => "x^2".into(),
            AbsX => "abs(x)".into(),
            V3 => "v^3".into(),
            AbsV => "abs(v)".into(),
            V2 => "v^2".into(),
            XV => "x*v".into(),
            AbsXV => "abs(x)*v".into(),
            X2SignV => "x^2*sign(v)".into(),
            AbsXSignV => "abs(x)*sign(v)".into(),
            AAbsX => "a*abs(x)".into(),
            T => "t".into(),
            TV => "t*v".into(),
            Sin(f) => format!("sin({:.7}*t)", omega(*f)),
            Cos(f) => format!("cos({:.7}*t)", omega(*f)),
        }
    }

    /// The term with x measured from `centre` (m; [`stroke_centre`]), as the proposal writes
    /// it: `abs(x-0.015)`, `(x-0.015)^2`; plain [`ProbeTerm::name`] when the centre is 0.
    pub fn name_about(&self, centre: f64) -> String {
        let c = written_centre(centre);
        if c == 0.0 {
            return self.name();
        }
        let shifted = if c > 0.0 { format!("x-{}", format_centre(c)) } else { format!("x+{}", format_centre(-c)) };
        let name = self.name();
        if name == "x" {
            return format!("({shifted})");
        }
        // Every x of the names is `abs(x)`, `x*`, `x^` or `*x`.
        name.replace("abs(x)", &format!("abs({shifted})"))
            .replace("x*", &format!("({shifted})*"))
            .replace("x^", &format!("({shifted})^"))
            .replace("*x", &format!("*({shifted})"))
    }

    /// The term at displacement `x`, velocity `v`, acceleration `a` and time `t` from the
    /// test's start.
    pub fn value(&self, x: f64, v: f64, a: f64, t: f64) -> f64 {
        use ProbeTerm::*;
        match self {
            X => x,
            X3 => x * x * x,
            XAbsX => x * x.abs(),
            X2 => x * x,
            AbsX => x.abs(),
            V3 => v * v * v,
            AbsV => v.abs(),
            V2 => v * v,
            XV => x * v,
            AbsXV => x.abs() * v,
            X2SignV => x * x * sign(v),
            AbsXSignV => x.abs() * sign(v),
            AAbsX => a * x.abs(),
            T => t,
            TV => t * v,
            Sin(f) => (written_omega(*f) * t).sin(),
            Cos(f) => (written_omega(*f) * t).cos(),
        }
    }
}

/// The centre the probe terms measure x from: the middle of the stroke over the samples
/// given, or 0 when that is within [`CENTRED`] of the half stroke (a centred rig: the terms
/// stay as a person writes them). A stroke off centre makes x·|x| ≈ x² and |x| ≈ x, columns
/// that cancel in giant pairs; measured from the middle they are odd and even again.
pub fn stroke_centre(x: impl Iterator<Item = f64>) -> f64 {
    let (lo, hi) = x.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0;
    }
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    if mid.abs() <= CENTRED * half {
        0.0
    } else {
        written_centre(mid)
    }
}

/// A stroke whose middle is within this fraction of its half stroke from 0 is centred.
pub const CENTRED: f64 = 0.05;

fn format_centre(c: f64) -> String {
    format!("{c:.6}")
}

/// The centre as the term's name writes it (6 decimals of a metre), read back: the column is
/// the term the custom effect evaluates, to the bit.
fn written_centre(c: f64) -> f64 {
    format_centre(c).parse().unwrap_or(0.0)
}

/// The paper's own terms (eq. 14: ẍ, ẋ, ẋ|ẋ|, sign ẋ, a constant), always in the regression
/// and never thresholded, so a probe term does not stand in for a readjusted b, C1, C2, f0.
pub const KEPT: usize = 5;

/// Kept term `j` (< [`KEPT`]) at velocity `v`, acceleration `a`.
pub fn kept_value(j: usize, v: f64, a: f64) -> f64 {
    match j {
        0 => a,
        1 => v,
        2 => v * v.abs(),
        3 => crate::effects::smooth_sign(v),
        _ => 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effects::expression::Expression;

    /// The name a proposal writes is the column it was fitted on: parsed by the lab's own
    /// parser and evaluated, every term about every centre gives the column's value.
    #[test]
    fn each_name_evaluates_to_its_column() {
        for centre in [0.0, 0.015, -0.0123456789, 1e-9] {
            let c = written_centre(centre);
            for term in probe_terms(Some(3.0)) {
                let name = term.name_about(centre);
                let e = Expression::parse(&name).unwrap_or_else(|err| panic!("{name}: {err:?}"));
                for (x, v, a, t) in [(0.02, 0.3, -4.0, 0.7), (-0.004, -0.05, 9.0, 2.5), (0.011, 0.0, 0.0, 0.0)] {
                    let vals: Vec<f64> = e
                        .var_names()
                        .iter()
                        .map(|n| match n.as_str() {
                            "x" => x,
                            "v" => v,
                            "a" => a,
                            _ => t,
                        })
                        .collect();
                    let want = term.value(x - c, v, a, t);
                    assert!((e.eval(&vals) - want).abs() <= 1e-12 * want.abs().max(1.0), "{name} at x = {x}: {} vs {want}", e.eval(&vals));
                }
            }
        }
    }

    #[test]
    fn a_centred_stroke_keeps_plain_x() {
        assert_eq!(stroke_centre([-0.02, 0.0201].into_iter()), 0.0);
        assert_eq!(stroke_centre([-0.005, 0.035].into_iter()), 0.015);
        assert_eq!(ProbeTerm::AbsX.name_about(0.015), "abs(x-0.015000)");
        assert_eq!(ProbeTerm::X2SignV.name_about(-0.01), "(x+0.010000)^2*sign(v)");
    }
}
