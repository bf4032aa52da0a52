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
    fn sin_cos_is_sin_and_cos_bit_for_bit() {
        // Small, medium (the bench's 2π·f·t) and huge arguments (Payne–Hanek reduction).
        let mut x = -1e3;
        while x < 1e3 {
            let (s, c) = sin_cos(x);
            assert_eq!((s.to_bits(), c.to_bits()), (x.sin().to_bits(), x.cos().to_bits()), "x = {x}");
            x += 0.0137;
        }
        for x in [0.0, -0.0, 1e-300, 1e9, 1e22, -3.5e300] {
            assert_eq!(sin_cos(x), (x.sin(), x.cos()));
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }
}
