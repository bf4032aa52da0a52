//! `inerter_lab::numerics` compiled to wasm32 and run in Node (wasm-bindgen-test): the fast
//! forms give the same bits as std's libm there (Rust's port of musl), as they do natively.
#![cfg(target_arch = "wasm32")]
use inerter_lab::numerics::{sin_cos, tanh, TANH_SATURATION};
use wasm_bindgen_test::*;

#[wasm_bindgen_test]
fn sin_cos_is_std_sin_and_cos_bit_for_bit_in_wasm() {
    let mut x = -1e3;
    while x < 1e3 {
        let (s, c) = sin_cos(x);
        assert_eq!((s.to_bits(), c.to_bits()), (x.sin().to_bits(), x.cos().to_bits()), "x = {x}");
        x += 0.0137;
    }
    for x in [0.0, -0.0, 1e-300, 1e9, 1e22, -3.5e300] {
        assert_eq!(sin_cos(x), (x.sin(), x.cos()));
    }
}

#[wasm_bindgen_test]
fn saturated_tanh_is_std_tanh_bit_for_bit_in_wasm() {
    let mut x = TANH_SATURATION;
    while x < 60.0 {
        assert_eq!(x.tanh().to_bits(), 1.0f64.to_bits(), "tanh({x}) is not 1");
        assert_eq!(tanh(-x).to_bits(), (-x).tanh().to_bits());
        x = f64::from_bits(x.to_bits() + (1 << 40));
    }
    for x in [0.0, 0.3, 1.0, 19.0, 1e300, f64::INFINITY] {
        assert_eq!(tanh(x).to_bits(), x.tanh().to_bits());
    }
}
