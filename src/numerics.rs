//! Cheaper forms of transcendental functions for hot loops, each exact or with a stated bound.
//!
//! In wasm32 `f64::tanh`, `exp`, `powf` are software (Rust's port of musl's libm) and cost a
//! call each; natively they come from glibc. What is here skips the call where the answer is
//! known exactly, so native and wasm results stay bit for bit what they were.

/// Beyond this |x|, tanh(x) is ±1 exactly in f64: 1 − tanh x = 2/(e^{2x} + 1) < 2e^{−2x}, and at
/// x = 19.1 that is 5.1e−17 < 2^{−54} (half an ulp below 1), so tanh rounds to 1. Both libms
/// return exactly ±1 there (musl: `1 − 0/x` above 20; glibc above 22, correctly rounded below).
pub const TANH_SATURATION: f64 = 19.1;

/// tanh(x), identical to `x.tanh()` for every x (NaN included): ±1 without the libm call where
/// the result rounds to ±1 (|x| > [`TANH_SATURATION`]).
#[inline]
pub fn tanh(x: f64) -> f64 {
    if x.abs() > TANH_SATURATION {
        1.0f64.copysign(x)
    } else {
        x.tanh()
    }
}

/// `a.max(b)` without wasm32's libcall: wasm's `f64.max` propagates NaN where Rust's `max`
/// ignores it, so LLVM calls compiler-builtins' `fmax` for every `f64::max` there (2 % of a wasm
/// diagnosis, in the link integrator). The same value as `a.max(b)`: NaN only if both are.
/// (For a = ±0 = b it returns b; `f64::max` leaves the sign of such a zero unspecified.)
#[inline(always)]
pub fn max(a: f64, b: f64) -> f64 {
    if a > b || b.is_nan() {
        a
    } else {
        b
    }
}

/// `a.min(b)` without wasm32's libcall ([`max`]).
#[inline(always)]
pub fn min(a: f64, b: f64) -> f64 {
    if a < b || b.is_nan() {
        a
    } else {
        b
    }
}

/// sign(u): 1, −1, or 0 at 0 (and at NaN). One definition for the custom effects' `sign(…)`
/// and the sparse proposal's probe terms, which the proposal writes as custom expressions: the
/// term evaluated and the term regressed on are the same function.
pub fn sign(u: f64) -> f64 {
    if u > 0.0 {
        1.0
    } else if u < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// (sin x, cos x), the same bits as `(x.sin(), x.cos())` on each platform, in one argument
/// reduction: natively LLVM already fuses the pair into glibc's `sincos`; in wasm32 the two libm
/// calls stay separate, so this calls `libm::sincos`, the same FreeBSD/musl kernels (`k_sin`,
/// `k_cos` after `rem_pio2`) that std's `sin` and `cos` run there.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(target_arch = "wasm32")]
    {
        libm::sincos(x)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        x.sin_cos()
    }
}

/// The first argument at which [`sin_cos`] is not std's `sin` and `cos` (bit for bit on a grid
/// of −1000 to 1000 by 0.0137, the bench's 2π·f·t; equal at signed zero, tiny and huge
/// arguments, Payne–Hanek reduction), None when there is none: the check the native and the
/// wasm tests both run.
pub fn sin_cos_mismatch() -> Option<f64> {
    let mut x = -1e3;
    while x < 1e3 {
        let (s, c) = sin_cos(x);
        if (s.to_bits(), c.to_bits()) != (x.sin().to_bits(), x.cos().to_bits()) {
            return Some(x);
        }
        x += 0.0137;
    }
    [0.0, -0.0, 1e-300, 1e9, 1e22, -3.5e300].into_iter().find(|&x| sin_cos(x) != (x.sin(), x.cos()))
}

/// Whether samples `t` lie on one uniform grid (each within 1e-9 of a step of where the grid
/// puts it): then [`phasors`] may rotate instead of calling sin/cos per sample.
pub fn is_uniform(t: &[f64]) -> bool {
    let n = t.len();
    if n < 3 {
        return true;
    }
    let h = (t[n - 1] - t[0]) / (n - 1) as f64;
    h > 0.0 && t.iter().enumerate().all(|(i, &ti)| (ti - (t[0] + i as f64 * h)).abs() <= 1e-9 * h)
}

/// Samples between exact re-anchorings of the rotating phasor in [`phasors`].
pub const PHASOR_ANCHOR: usize = 256;

/// Calls `f(i, cos φ, sin φ)` for i in `(0..t.len()).step_by(stride)`, φ = ω·(t_i − t_0).
/// On a uniform grid (`uniform`, see [`is_uniform`]) the phasor is rotated by one complex
/// multiply per sample and re-anchored with an exact [`sin_cos`] every [`PHASOR_ANCHOR`]
/// samples: it differs from `sin_cos` per sample by less than 16·ε·(1 + ω·(t_last − t_0))
/// (tested), the size of the rounding in t_i itself; else one
/// `sin_cos` per sample. Harmonic sums over long records (line scans, the main frequency)
/// spent most of their time in sin/cos.
#[inline]
pub fn phasors(t: &[f64], stride: usize, w: f64, uniform: bool, mut f: impl FnMut(usize, f64, f64)) {
    let n = t.len();
    if n == 0 {
        return;
    }
    let stride = stride.max(1);
    let t0 = t[0];
    if !uniform || n < 3 {
        for i in (0..n).step_by(stride) {
            let (s, c) = sin_cos(w * (t[i] - t0));
            f(i, c, s);
        }
        return;
    }
    let h = (t[n - 1] - t0) / (n - 1) as f64;
    let (sr, cr) = sin_cos(w * h * stride as f64);
    let (mut c, mut s) = (1.0, 0.0);
    for (k, i) in (0..n).step_by(stride).enumerate() {
        if k % PHASOR_ANCHOR == 0 {
            (s, c) = sin_cos(w * (t[i] - t0));
        }
        f(i, c, s);
        (c, s) = (c * cr - s * sr, s * cr + c * sr);
    }
}

/// Largest |exponent| [`pow_fast`] takes by repeated multiplication.
const POW_INTEGER_MAX: f64 = 64.0;

/// x^e for x > 0, within [`POW_FAST_TOLERANCE`] (relative) of `x.powf(e)` (tested), for the
/// GA's random operators, where the bits do not matter: `powi` for an integer |e| ≤ 64, else
/// e^(e·ln x). In wasm32 `powf` is FreeBSD's `e_pow` in software, twice the cost of `ln` and
/// `exp` together (Node, 2026-12-20: 35 against 16 ns a call); natively glibc's pow.
#[inline]
pub fn pow_fast(x: f64, e: f64) -> f64 {
    if e.fract() == 0.0 && e.abs() <= POW_INTEGER_MAX {
        x.powi(e as i32)
    } else {
        (e * x.ln()).exp()
    }
}

/// What [`pow_fast`] may differ from `powf` by, relative, where |e·ln x| ≤ 40 (beyond, both
/// under- or overflow alike for the GA's operators: integer exponents −(η+1) of spread factors
/// ≥ 1, roots 1/(η+1) of numbers in [0, 2]).
pub const POW_FAST_TOLERANCE: f64 = 1e-13;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturated_tanh_is_the_libm_tanh_bit_for_bit() {
        // x from the threshold to 60 in steps of 2^40 ulps (≈ 0.004–0.016), and far beyond: the libm gives ±1.
        let mut x = TANH_SATURATION;
        while x < 60.0 {
            assert_eq!(x.tanh().to_bits(), 1.0f64.to_bits(), "tanh({x}) is not 1");
            assert_eq!((-x).tanh().to_bits(), (-1.0f64).to_bits());
            x = f64::from_bits(x.to_bits() + (1 << 40));
        }
        for x in [60.0, 1e3, 1e100, f64::MAX, f64::INFINITY] {
            assert_eq!(tanh(x), x.tanh());
            assert_eq!(tanh(-x), (-x).tanh());
        }
        // Below the threshold the libm is called: identical by construction; spot checks.
        for x in [0.0, -0.0, 1e-300, 0.3, 0.55, 1.0, 5.0, 19.0, -19.09] {
            assert_eq!(tanh(x).to_bits(), x.tanh().to_bits());
        }
        assert!(tanh(f64::NAN).is_nan());
    }

    #[test]
    fn max_and_min_are_f64_max_and_min() {
        let xs = [-f64::INFINITY, -3.5, -1e-300, 0.0, 1e-300, 2.0, 7.25, f64::INFINITY, f64::NAN];
        for &a in &xs {
            for &b in &xs {
                let (m, n) = (max(a, b), min(a, b));
                assert!(m == a.max(b) || (m.is_nan() && a.max(b).is_nan()), "max({a}, {b}) = {m}");
                assert!(n == a.min(b) || (n.is_nan() && a.min(b).is_nan()), "min({a}, {b}) = {n}");
            }
        }
        assert_eq!(max(f64::NAN, 1.0), 1.0);
        assert_eq!(min(1.0, f64::NAN), 1.0);
    }

    #[test]
    fn sin_cos_is_sin_and_cos_bit_for_bit() {
        assert_eq!(sin_cos_mismatch(), None);
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }

    #[test]
    fn rotated_phasors_stay_within_rounding_of_sin_cos_and_fall_back_off_grid() {
        let t: Vec<f64> = (0..20_000).map(|i| 0.25 + i as f64 * 1e-3).collect();
        assert!(is_uniform(&t));
        for (w, stride) in
            [(2.0 * std::f64::consts::PI * 49.97, 1), (2.0 * std::f64::consts::PI * 0.31, 3), (2.0 * std::f64::consts::PI * 399.0, 1)]
        {
            let mut worst = 0.0f64;
            let mut seen = 0;
            phasors(&t, stride, w, true, |i, c, s| {
                let (se, ce) = (w * (t[i] - t[0])).sin_cos();
                worst = worst.max((c - ce).abs()).max((s - se).abs());
                seen += 1;
            });
            assert_eq!(seen, t.len().div_ceil(stride));
            let bound = 16.0 * f64::EPSILON * (1.0 + w * (t[t.len() - 1] - t[0]));
            assert!(worst < bound, "ω = {w}: {worst} > {bound}");
        }
        let mut jittered = t.clone();
        jittered[7] += 1e-6;
        assert!(!is_uniform(&jittered));
        let w = 2.0 * std::f64::consts::PI * 10.0;
        phasors(&jittered, 1, w, false, |i, c, s| {
            assert_eq!((s, c), sin_cos(w * (jittered[i] - jittered[0])));
        });
    }

    #[test]
    fn pow_fast_is_powf_within_its_tolerance() {
        let mut worst = 0.0f64;
        for i in 0..2000 {
            let x = 1e-6 + 2.0 * i as f64 / 2000.0;
            for e in [1.0 / 16.0, 1.0 / 21.0, 0.5, 1.0, 16.0, 21.0, -16.0, -21.0, 2.5, -0.75, 64.0] {
                let (got, want) = (pow_fast(x, e), x.powf(e));
                if want.is_finite() && want != 0.0 && (e * x.ln()).abs() <= 40.0 {
                    worst = worst.max(((got - want) / want).abs());
                }
            }
        }
        assert!(worst <= POW_FAST_TOLERANCE, "worst relative difference {worst:e}");
        assert_eq!(pow_fast(3.0, 2.0), 9.0);
        assert_eq!(pow_fast(0.0, 3.0), 0.0);
    }
}
