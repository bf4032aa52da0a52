//! Power spectral densities by Welch's method (Hann window, 50 % overlap); the transform of
//! each segment is rustfft's radix-4 FFT (segments are powers of two). Built directly, not by
//! rustfft's planner (nor realfft's, which calls it): the planner links every algorithm it
//! might choose, 0.2 MB of the page's wasm, for one it does not need.
use rustfft::num_complex::Complex;
use rustfft::{algorithm::Radix4, Fft, FftDirection};
use std::f64::consts::PI;

/// A Welch segment length for a record of `n` samples at `fs`: ≈ 4 s (0.25 Hz resolution),
/// a power of two, at most n.
pub fn segment_for(n: usize, fs: f64) -> usize {
    let want = (4.0 * fs).max(16.0) as usize;
    let mut seg = want.next_power_of_two();
    while seg > n.max(16) {
        seg >>= 1;
    }
    seg.max(16)
}

/// One-sided PSD (units²/Hz) of `x` sampled at `fs` by Welch's method; returns (freq, psd).
/// The mean of each segment is removed. Σ psd·Δf ≈ variance.
pub fn welch_psd(x: &[f64], fs: f64, seg: usize) -> (Vec<f64>, Vec<f64>) {
    let seg = seg.next_power_of_two();
    if x.len() < seg || seg < 4 {
        return (Vec::new(), Vec::new());
    }
    let w: Vec<f64> = (0..seg).map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg as f64).cos()).collect();
    let wss: f64 = w.iter().map(|v| v * v).sum();
    let half = seg / 2;
    let mut acc = vec![0.0; half + 1];
    let fft = Radix4::new(seg, FftDirection::Forward);
    let mut buf = vec![Complex::new(0.0, 0.0); seg];
    let mut scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    let mut count = 0usize;
    let mut start = 0;
    while start + seg <= x.len() {
        let s = &x[start..start + seg];
        let mean = s.iter().sum::<f64>() / seg as f64;
        for i in 0..seg {
            buf[i] = Complex::new((s[i] - mean) * w[i], 0.0);
        }
        fft.process_with_scratch(&mut buf, &mut scratch);
        for (a, c) in acc.iter_mut().zip(&buf[..=half]) {
            *a += c.norm_sqr();
        }
        count += 1;
        start += half;
    }
    let scale = 1.0 / (fs * wss * count as f64);
    let freq = (0..=half).map(|k| k as f64 * fs / seg as f64).collect();
    let psd = acc.iter().enumerate().map(|(k, a)| if k == 0 || k == half { a * scale } else { 2.0 * a * scale }).collect();
    (freq, psd)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lab's former hand-written transform (in-place radix-2, forward, e^{−i2πkn/N}), kept
    /// here only as the reference the crate's results are checked against.
    fn radix2_fft(re: &mut [f64], im: &mut [f64]) {
        let n = re.len();
        assert!(n.is_power_of_two() && im.len() == n);
        let mut j = 0;
        for i in 1..n {
            let mut bit = n >> 1;
            while j & bit != 0 {
                j ^= bit;
                bit >>= 1;
            }
            j |= bit;
            if i < j {
                re.swap(i, j);
                im.swap(i, j);
            }
        }
        let mut len = 2;
        while len <= n {
            let ang = -2.0 * PI / len as f64;
            let (wr, wi) = (ang.cos(), ang.sin());
            for start in (0..n).step_by(len) {
                let (mut cr, mut ci) = (1.0, 0.0);
                for k in 0..len / 2 {
                    let (a, b) = (start + k, start + k + len / 2);
                    let (xr, xi) = (re[b] * cr - im[b] * ci, re[b] * ci + im[b] * cr);
                    re[b] = re[a] - xr;
                    im[b] = im[a] - xi;
                    re[a] += xr;
                    im[a] += xi;
                    let t = cr * wr - ci * wi;
                    ci = cr * wi + ci * wr;
                    cr = t;
                }
            }
            len <<= 1;
        }
    }

    #[test]
    fn reference_fft_of_a_cosine() {
        let n = 64;
        let mut re: Vec<f64> = (0..n).map(|i| (2.0 * PI * 5.0 * i as f64 / n as f64).cos()).collect();
        let mut im = vec![0.0; n];
        radix2_fft(&mut re, &mut im);
        assert!((re[5] - 32.0).abs() < 1e-9 && (re[59] - 32.0).abs() < 1e-9);
        assert!(re.iter().enumerate().all(|(k, v)| k == 5 || k == 59 || v.abs() < 1e-9));
    }

    /// The crate's spectrum equals the former radix-2 transform's, bin by bin (to rounding), on
    /// a fixed pseudo-random record (a linear congruential sequence, the same on every platform)
    /// plus a tone, at the segment lengths Welch uses.
    #[test]
    fn the_crates_fft_equals_the_former_radix2_transform() {
        let mut state: u64 = 12345;
        let x: Vec<f64> = (0..1024)
            .map(|i| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5 + (2.0 * PI * 0.037 * i as f64).sin()
            })
            .collect();
        for n in [16, 256, 1024] {
            let fft = Radix4::new(n, FftDirection::Forward);
            let mut spectrum: Vec<Complex<f64>> = x[..n].iter().map(|&v| Complex::new(v, 0.0)).collect();
            fft.process(&mut spectrum);
            let (mut re, mut im) = (x[..n].to_vec(), vec![0.0; n]);
            radix2_fft(&mut re, &mut im);
            let scale = re.iter().zip(&im).map(|(a, b)| a.hypot(*b)).fold(0.0, f64::max);
            for (k, c) in spectrum.iter().enumerate() {
                assert!(
                    (c.re - re[k]).abs() <= 1e-12 * scale && (c.im - im[k]).abs() <= 1e-12 * scale,
                    "n {n} bin {k}: {c} vs {} {}",
                    re[k],
                    im[k]
                );
            }
        }
    }

    #[test]
    fn welch_of_a_sine_integrates_to_its_variance() {
        let fs = 100.0;
        let x: Vec<f64> = (0..20000).map(|i| 2.0 * (2.0 * PI * 3.0 * i as f64 / fs).sin()).collect();
        let (f, p) = welch_psd(&x, fs, 1024);
        let df = f[1] - f[0];
        let var: f64 = p.iter().sum::<f64>() * df;
        assert!((var - 2.0).abs() < 0.02, "{var}");
        let kmax = (0..p.len()).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap();
        assert!((f[kmax] - 3.0).abs() < 0.1);
    }
}
