//! The `Device` laws of one test looked up once ([`DevicePlan`]), the four laws of eq. 14 evaluated
//! inline ([`InlineLaw`]), and the smoothed sign of the seal friction (eq. 8).
use super::{Channel, Ctx, DeviceLaw, Kinematics, MAX_READS};

/// The simplest `Device` laws, F = c·φ(ẍ, ẋ), evaluated by [`DevicePlan::force`] without a
/// dynamic call: in the link integrator, per Newton iteration, the paper's four terms took
/// 2.8 s of the bench's 16.8-s wasm diagnosis against 1.1 s natively (call_indirect, the
/// context built on wasm's shadow stack; profiles of 2026-12-20). Inline, the same bits, that
/// diagnosis took 10.5–11.6 s in Node against 15.6–16.6 s (two runs each, same session).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InlineLaw {
    /// c·ẍ (inertance, eq. 2).
    Acceleration,
    /// c·ẋ (viscous damping, eq. 13).
    Velocity,
    /// c·ẋ·|ẋ| (quadratic damping, eq. 12).
    VelocitySquared,
    /// c·tanh(ẋ/v_s) (Coulomb friction, eq. 8, [`smooth_sign`]).
    SmoothSign,
}

impl InlineLaw {
    #[inline(always)]
    pub fn force(self, c: f64, k: &Kinematics) -> f64 {
        match self {
            InlineLaw::Acceleration => c * k.a,
            InlineLaw::Velocity => c * k.v,
            InlineLaw::VelocitySquared => c * k.v * k.v.abs(),
            InlineLaw::SmoothSign => c * smooth_sign(k.v),
        }
    }
}

pub(super) struct DeviceTerm<'a> {
    /// The law's [`InlineLaw`] and coefficient p[0], if it has one.
    pub(super) inline: Option<(InlineLaw, f64)>,
    pub(super) law: &'a dyn DeviceLaw,
    pub(super) params: &'a [f64],
    pub(super) dep: [f64; MAX_READS],
    pub(super) nd: usize,
    pub(super) state: Option<&'a [f64]>,
}

/// [`Model::device_plan`].
pub struct DevicePlan<'a> {
    pub(super) terms: Vec<DeviceTerm<'a>>,
    pub(super) channel: &'a Channel,
}

impl DevicePlan<'_> {
    fn ctx<'b>(&'b self, t: &'b DeviceTerm, state: f64) -> Ctx<'b> {
        Ctx { channel: self.channel, dep: &t.dep[..t.nd], state, test: 0, freq: 0.0 }
    }

    /// Force of the `Device` laws at kinematics `k`, their states at sample `i`.
    #[inline]
    pub fn force(&self, k: &Kinematics, i: usize) -> f64 {
        let mut f = 0.0;
        for t in &self.terms {
            f += match t.inline {
                Some((law, c)) => law.force(c, k),
                None => t.law.force(t.params, k, &self.ctx(t, t.state.map_or(0.0, |s| s[i]))),
            };
        }
        f
    }

    /// ∂G/∂θ at kinematics `k` (states at sample `i`) for each `(term, parameter, step)` of
    /// `which`, written to `out`: an inline law's shape φ (F = c·φ), the others by a forward
    /// difference of their own law alone (the link integrator's sensitivities).
    pub fn force_gradient(&self, k: &Kinematics, i: usize, which: &[(usize, usize, f64)], out: &mut [f64]) {
        let mut buf = [0.0; 32];
        for (o, &(ti, local, h)) in out.iter_mut().zip(which) {
            let t = &self.terms[ti];
            *o = match t.inline {
                Some((law, _)) => law.force(1.0, k),
                None => {
                    let cx = self.ctx(t, t.state.map_or(0.0, |s| s[i]));
                    let n = t.params.len();
                    buf[..n].copy_from_slice(t.params);
                    buf[local] += h;
                    (t.law.force(&buf[..n], k, &cx) - t.law.force(t.params, k, &cx)) / h
                }
            };
        }
    }

    /// Adds the `Device` laws' force along a whole test to `out` ([`DeviceLaw::add_force_series`]),
    /// effect by effect; per sample the same sum, in the same order, as [`DevicePlan::force`].
    #[allow(clippy::too_many_arguments)]
    pub fn add_force_series(&self, t: &[f64], x: &[f64], v: &[f64], a: &[f64], freq: f64, out: &mut [f64]) {
        let n = out.len();
        for d in &self.terms {
            d.law.add_force_series(d.params, &self.ctx(d, 0.0), d.state.map(|s| &s[..n]), t, x, v, a, freq, out);
        }
    }
}

/// sign(v) regularised as tanh(v/v_s): smooth, odd, |error| < 1e-4·f0 beyond 5·v_s.
/// v_s = 1e-4 m/s is 0.25 % of the slowest bench speed in the paper (4 mm/s, Fig. 4).
pub const FRICTION_SMOOTHING_SPEED: f64 = 1e-4;

pub fn smooth_sign(v: f64) -> f64 {
    // Identical to tanh(v/v_s); the libm call is skipped where it is ±1 (|v| > 1.9 mm/s).
    crate::numerics::tanh(v / FRICTION_SMOOTHING_SPEED)
}
