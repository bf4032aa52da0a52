//! What the force channel does to a force history (the `Lag` effects): a first-order low-pass
//! and a delay, F_meas(t) = F(t − τ).

/// First-order low-pass τ·ẏ + y = f, exact for f linear between samples (first-order hold),
/// started at y = f(t0).
pub fn lowpass_in_time(t: &[f64], f: &mut [f64], tau: f64) {
    lowpass_in_time_resolved(t, f, tau, &mut |_, _| false);
}

/// Sub-steps of an interval resolved by [`lowpass_in_time_resolved`].
pub const LAG_SUBSTEPS: usize = 16;

/// [`lowpass_in_time`] where `inner(i, buf)` may give the input inside the interval
/// (t[i−1], t[i]): it fills `buf[1..K]` (K = [`LAG_SUBSTEPS`], buf[j] at fraction j/K) and
/// returns true; the hold is then linear between those points.
pub fn lowpass_in_time_resolved(t: &[f64], f: &mut [f64], tau: f64, inner: &mut dyn FnMut(usize, &mut [f64]) -> bool) {
    if f.len() < 2 {
        return;
    }
    // One exact first-order-hold step of length h from input u0 to u1.
    let step = |y: f64, u0: f64, u1: f64, h: f64| {
        let e = (-h / tau).exp();
        e * y + (1.0 - e) * u0 + (u1 - u0) * (1.0 - tau * (1.0 - e) / h)
    };
    let mut buf = [0.0; LAG_SUBSTEPS + 1];
    let mut y = f[0];
    let mut prev = f[0];
    for i in 1..f.len() {
        let h = t[i] - t[i - 1];
        let u = f[i];
        if inner(i, &mut buf) {
            buf[0] = prev;
            buf[LAG_SUBSTEPS] = u;
            let hs = h / LAG_SUBSTEPS as f64;
            for w in buf.windows(2) {
                y = step(y, w[0], w[1], hs);
            }
        } else {
            y = step(y, prev, u, h);
        }
        prev = u;
        f[i] = y;
    }
}

/// Replaces f(t) by f(t − τ) (linear interpolation on the record's own times; held at the ends).
pub fn shift_in_time(t: &[f64], f: &mut [f64], tau: f64) {
    let n = t.len();
    if n < 2 {
        return;
    }
    let src = f.to_vec();
    let mut j = 0usize;
    for i in 0..n {
        let ts = t[i] - tau;
        f[i] = if ts <= t[0] {
            src[0]
        } else if ts >= t[n - 1] {
            src[n - 1]
        } else {
            while j + 1 < n - 1 && t[j + 1] < ts {
                j += 1;
            }
            while j > 0 && t[j] > ts {
                j -= 1;
            }
            let w = (ts - t[j]) / (t[j + 1] - t[j]);
            src[j] * (1.0 - w) + src[j + 1] * w
        };
    }
}
