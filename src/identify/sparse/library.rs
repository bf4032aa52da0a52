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
