//! The link integrator: the device terminal behind a `Link` effect (series stiffness, backlash),
//! simulated along the measured displacement.
use super::super::{kinematics_between, DevicePlan, Kinematics, LinkLaw, Model, TestInfo, FRICTION_SMOOTHING_SPEED};
use super::tangent::{device_kinematics, SolvePartials, TangentRole, Tangents};
use crate::numerics::{max, min};

/// ω·h below which one BDF2 step resolves the link's resonance; backward Euler above.
const LINK_RESOLVED: f64 = 0.3;
/// Largest ratio of a step to the one before it for variable-step BDF2 (zero-stable below
/// 1 + √2); larger ratios take a backward-Euler step.
const BDF2_MAX_RATIO: f64 = 2.0;

/// State of the link integrator: deflection e, its rate ė, the Maxwell arm's deflection q.
#[derive(Clone, Copy, Debug, Default)]
struct LinkState {
    e: f64,
    u: f64,
    q: f64,
    /// ü, the rate of u at this state (from the step that reached it; 0 at the start).
    ud: f64,
}

/// The deflection at which a link carries force `f` (Newton from `e`, steps ≤ 1 mm), ė = 0.
fn link_deflection(conn: &dyn LinkLaw, cp: &[f64], f: f64, mass: f64, mut e: f64) -> f64 {
    for _ in 0..80 {
        let (fc, fe, _) = conn.connection(cp, e, 0.0, mass);
        let de = (f - fc) / max(fe, 1e-3);
        e += de.clamp(-1e-3, 1e-3);
        if de.abs() < 1e-15 {
            break;
        }
    }
    e
}

/// The device terminal y = x − e behind a connection: M·ÿ + G(ẏ) = F_c(e, ė) + km·q, where M
/// is the inertance (the law's coefficient of ÿ), G the rest of the device law and q the
/// deflection of the link's Maxwell arm, if any ([`LinkLaw::maxwell_arm`]: q̇ = ė − q/τ).
/// Written for the deflection e with the actuator's ẋ, ẍ as input (M·ë = M·ẍ + G(ẋ − ė) − F),
/// so measured displacement noise enters only through the smoothed derivatives, as in the
/// memoryless model. Variable-step BDF2 or backward Euler (both L-stable, so stiff friction
/// and stiff contacts do not ring), Newton on ė with a bisection guard; q, linear, is advanced
/// implicitly with the same step. Sample intervals are cut into sub-steps (the kinematics
/// between samples as [`kinematics_between`]): all of them when simulating, those
/// [`fine_intervals`] marks from the measured force when fitting. Windows placed at the
/// model's own contact events instead (commit 49e919d) moved with the parameters, so the force
/// jumped with them and the fit of mystery-g stalled at 0.0101 against a floor of 0.0020.
#[allow(clippy::too_many_arguments)]
pub(in crate::effects) fn simulate_connection(
    m: &Model,
    params: &[f64],
    states: &[Option<Vec<f64>>],
    conn: &dyn LinkLaw,
    cp: &[f64],
    test: &TestInfo,
    t: &[f64],
    x: &[f64],
    v: &[f64],
    a: &[f64],
    out: &mut [f64],
    tangents: Option<(&[(TangentRole, f64)], &mut [Vec<f64>])>,
) {
    let n = t.len();
    let li = LinkIntegrator::new(m.device_plan(params, states), conn, cp, test.freq, [t, x, v, a]);
    // Start: device moves with the actuator; the link carries the device force (quasi-static).
    let e0 = link_deflection(conn, cp, li.mass * a[0] + li.gs(0, 0.0, 0.0), li.mass, 0.0);
    let omega = li.omega(e0);
    let mut cur = LinkState { e: e0, ..Default::default() };
    let (mut prev, mut hp) = (cur, 0.0);
    out[0] = li.force(&cur);
    let (mut tg, sens) = match tangents {
        Some((roles, sens)) => {
            let mut tg = Tangents::new(roles);
            li.start_tangents(&mut tg, &cur);
            li.force_tangent(&mut tg, &cur, sens, 0);
            (Some(tg), sens)
        }
        None => (None, &mut [][..]),
    };
    // Sub-steps: in every interval when simulating (nothing measured: the truth, resolved);
    // when fitting, in the intervals the measured force marks ([`fine_intervals`]), the same
    // for every parameter vector. None where one step already resolves the link.
    let h_mean = (t[n - 1] - t[0]) / (n - 1).max(1) as f64;
    let substeps = |length: f64| ((h_mean / length).ceil() as usize).clamp(1, 64);
    let (fine, k_sub) = if omega * h_mean <= LINK_OMEGA_STEP {
        (vec![false; n], 1)
    } else if test.measured.len() == n {
        (fine_intervals(test.measured, t, v), substeps(LINK_SUBSTEP))
    } else {
        (vec![true; n], substeps(LINK_SUBSTEP_SIMULATED))
    };
    for i in 1..n {
        let h = t[i] - t[i - 1];
        let k = if fine[i] { k_sub } else { 1 };
        let hs = h / k as f64;
        for j in 1..=k {
            let s1 = if j == k { 1.0 } else { j as f64 / k as f64 };
            let next = li.step(omega, &cur, &prev, hp, hs, i, (j - 1) as f64 / k as f64, s1, k > 1, tg.as_mut());
            (prev, cur, hp) = (cur, next, hs);
            if let Some(tg) = tg.as_mut() {
                tg.advance();
            }
        }
        out[i] = li.force(&cur);
        if let Some(tg) = tg.as_mut() {
            li.force_tangent(tg, &cur, sens, i);
        }
    }
}

/// The actuator's kinematics at one instant: time from the test's start, x, ẋ, ẍ.
type Actuator = (f64, f64, f64, f64);

/// What [`simulate_connection`] integrates along one test: the device law G (inertia left
/// out) looked up once, the link's law, and the actuator's samples.
struct LinkIntegrator<'a> {
    plan: DevicePlan<'a>,
    conn: &'a dyn LinkLaw,
    cp: &'a [f64],
    freq: f64,
    /// t, x, ẋ, ẍ of the actuator.
    txva: [&'a [f64]; 4],
    /// The inertance M, the law's coefficient of ÿ.
    mass: f64,
    /// The Maxwell arm (km, τ); (0, ∞) without one.
    km: f64,
    tau: f64,
    /// dG/dẏ (ẏ = ẋ − ė, the device's velocity) by a difference, kept from step to step and
    /// taken again only where ẏ has moved by more than a tenth of the friction smoothing speed
    /// and by more than SLOPE_REUSE of itself since: Newton needs a slope, not an exact one (its
    /// bracket guards it), and away from a reversal the law's slope changes slowly with ẏ.
    slope: std::cell::Cell<(f64, f64)>,
}

impl<'a> LinkIntegrator<'a> {
    fn new(plan: DevicePlan<'a>, conn: &'a dyn LinkLaw, cp: &'a [f64], freq: f64, txva: [&'a [f64]; 4]) -> LinkIntegrator<'a> {
        let [_, x, v, _] = txva;
        let (km, tau) = conn.maxwell_arm(cp).unwrap_or((0.0, f64::INFINITY));
        let mut li = LinkIntegrator { plan, conn, cp, freq, txva, mass: 0.0, km, tau, slope: std::cell::Cell::new((f64::NAN, 0.0)) };
        let unit = Kinematics { t: 0.0, x: x[0], v: v[0], a: 1.0, f: freq };
        li.mass = (li.plan.force(&unit, 0) - li.gs(0, 0.0, 0.0)).max(0.0);
        li
    }

    /// Device force G (inertia left out) at sample i with link deflection e and rate u.
    #[allow(clippy::too_many_arguments)]
    fn g(&self, i: usize, tr: f64, xa: f64, va: f64, e: f64, u: f64) -> f64 {
        self.plan.force(&Kinematics { t: tr, x: xa - e, v: va - u, a: 0.0, f: self.freq }, i)
    }

    /// [`LinkIntegrator::g`] at sample i itself.
    fn gs(&self, i: usize, e: f64, u: f64) -> f64 {
        let [t, x, v, _] = self.txva;
        self.g(i, t[i] - t[0], x[i], v[i], e, u)
    }

    /// The force through the link (and its Maxwell arm).
    fn force(&self, s: &LinkState) -> f64 {
        self.conn.connection(self.cp, s.e, s.u, self.mass).0 + self.km * s.q
    }

    /// The link's resonance with the inertance at the test's force level (the largest
    /// rigid-drive force, sampled along the test), Maxwell arm included, from the start
    /// deflection `e0`: the integrator is chosen from it once per test, not from the current
    /// state, so the force is continuous in the parameters.
    fn omega(&self, e0: f64) -> f64 {
        let [_, _, _, a] = self.txva;
        let (conn, cp, mass) = (self.conn, self.cp, self.mass);
        let n = a.len();
        let stride = (n / 256).max(1);
        let f_level = (0..n).step_by(stride).fold(0.0f64, |f, i| f.max((mass * a[i] + self.gs(i, 0.0, 0.0)).abs()));
        let k_link = [f_level, -f_level]
            .into_iter()
            .map(|f| conn.connection(cp, link_deflection(conn, cp, f, mass, e0), 0.0, mass).1)
            .fold(0.0f64, f64::max)
            + self.km;
        if mass > 0.0 {
            (k_link / mass).sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// One implicit solve y⁺ = Y0 + β·ẏ⁺ (for e, ė and q, Y0 = (e0, u0, q0)) at the actuator
    /// kinematics `ak` of sample i, Newton from `guess`.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        e0: f64,
        u0: f64,
        q0: f64,
        beta: f64,
        guess: f64,
        span_u: f64,
        i: usize,
        ak: Actuator,
        tg: Option<&mut Tangents>,
    ) -> LinkState {
        let (tr, xa, va, aa) = ak;
        let (conn, cp, mass, km) = (self.conn, self.cp, self.mass, self.km);
        // q⁺ = q0 + β·(u⁺ − q⁺/τ), linear in u⁺.
        let relax = 1.0 / (1.0 + beta / self.tau);
        let resid = |un: f64| -> (f64, f64) {
            let en = e0 + beta * un;
            let (fc, fe, fed) = conn.connection(cp, en, un, mass);
            let qn = (q0 + beta * un) * relax;
            let gw = self.g(i, tr, xa, va, en, un);
            let (at, mut gd) = self.slope.get();
            let yd = va - un;
            if !((yd - at).abs() <= max(0.1 * FRICTION_SMOOTHING_SPEED, SLOPE_REUSE * yd.abs())) {
                let du = 1e-7 * (1.0 + va.abs() + un.abs());
                gd = (gw - self.g(i, tr, xa, va, en, un + du)) / du;
                self.slope.set((yd, gd));
            }
            let fu = beta * fe + fed + km * beta * relax;
            (mass * (un - u0) - beta * (mass * aa + gw - fc - km * qn), mass + beta * (gd + fu))
        };
        let un = solve_monotone(resid, guess, (va.abs() + span_u.abs()) * 2.0 + 1e-3);
        let out = LinkState { e: e0 + beta * un, u: un, q: (q0 + beta * un) * relax, ud: (un - u0) / beta };
        if let Some(tg) = tg {
            self.solve_tangent(tg, &out, (e0, u0, q0), beta, relax, i, ak);
        }
        out
    }

    /// ∂F_c/∂θ of the link's law at (e, ė) for a link role (parameter `local`, step h), F_c
    /// being `fc` there.
    fn link_partial(&self, local: usize, h: f64, e: f64, u: f64, fc: f64) -> f64 {
        let (buf, n) = self.bumped(local, h);
        (self.conn.connection(&buf[..n], e, u, self.mass).0 - fc) / h
    }

    /// The link's parameters with parameter `local` moved by h (in a buffer, and their count).
    fn bumped(&self, local: usize, h: f64) -> ([f64; 16], usize) {
        let mut buf = [0.0; 16];
        let n = self.cp.len();
        buf[..n].copy_from_slice(self.cp);
        buf[local] += h;
        (buf, n)
    }

    /// ∂F_c/∂b of the link's law at (e, ė) (the contact's damping scales with the inertance).
    fn mass_partial(&self, e: f64, u: f64, fc: f64) -> f64 {
        let dm = 1e-7 * self.mass.max(1e-3);
        (self.conn.connection(self.cp, e, u, self.mass + dm).0 - fc) / dm
    }

    /// What the tangents need that does not change along the test (∂b/∂θ, ∂km/∂θ, ∂τ/∂θ), and
    /// the start state's: the quasi-static deflection F_c(e0) = b·ẍ0 + G0 differentiated.
    fn start_tangents(&self, tg: &mut Tangents, start: &LinkState) {
        let [_, x, v, a] = self.txva;
        let unit = Kinematics { t: 0.0, x: x[0], v: v[0], a: 1.0, f: self.freq };
        let rest = Kinematics { a: 0.0, ..unit };
        let mut g1 = vec![0.0; tg.device.len()];
        self.plan.force_gradient(&unit, 0, &tg.device, &mut g1);
        self.plan.force_gradient(&rest, 0, &tg.device, &mut tg.grad);
        let arm = |cp: &[f64]| self.conn.maxwell_arm(cp).unwrap_or((0.0, f64::INFINITY));
        let (fc, fe, _) = self.conn.connection(self.cp, start.e, 0.0, self.mass);
        let fm = self.mass_partial(start.e, 0.0, fc);
        // The inertance as the law gives it (b is clamped at 0 from below, not above: at b = 0
        // its derivative is the one-sided one, b → 0⁺, or an LM would never leave b = 0).
        let raw_mass = self.plan.force(&unit, 0) - self.gs(0, 0.0, 0.0);
        for r in 0..tg.roles.len() {
            let df0 = match (tg.roles[r].0, tg.device_at[r]) {
                (TangentRole::Device { .. }, Some(d)) => {
                    tg.dmass[r] = if raw_mass >= 0.0 { g1[d] - tg.grad[d] } else { 0.0 };
                    tg.dmass[r] * a[0] + tg.grad[d] - fm * tg.dmass[r]
                }
                (TangentRole::Link { local }, _) => {
                    let h = tg.roles[r].1;
                    let (buf, n) = self.bumped(local, h);
                    let (km1, tau1) = arm(&buf[..n]);
                    let (km0, tau0) = arm(self.cp);
                    tg.dkm[r] = (km1 - km0) / h;
                    tg.dtau[r] = if tau0.is_finite() && tau1.is_finite() { (tau1 - tau0) / h } else { 0.0 };
                    -self.link_partial(local, h, start.e, 0.0, fc)
                }
                (TangentRole::Device { .. }, None) => unreachable!("device roles are indexed"),
            };
            let de = if fe > 0.0 { df0 / fe } else { 0.0 };
            tg.cur[r] = [de, 0.0, 0.0, 0.0];
            tg.prev[r] = tg.cur[r];
        }
    }

    /// ∂F/∂θ of the force through the link at state `s` (sample i) into `sens[·][i]`:
    /// F = F_c(e, ė; b) + km·q.
    fn force_tangent(&self, tg: &mut Tangents, s: &LinkState, sens: &mut [Vec<f64>], i: usize) {
        let (fc, fe, fed) = self.conn.connection(self.cp, s.e, s.u, self.mass);
        let fm = if tg.device.is_empty() { 0.0 } else { self.mass_partial(s.e, s.u, fc) };
        for (r, col) in sens.iter_mut().enumerate() {
            let c = tg.cur[r];
            let own = match tg.roles[r].0 {
                TangentRole::Device { .. } => fm * tg.dmass[r],
                TangentRole::Link { local } => self.link_partial(local, tg.roles[r].1, s.e, s.u, fc) + tg.dkm[r] * s.q,
            };
            col[i] = fe * c[0] + fed * c[1] + self.km * c[2] + own;
        }
    }

    /// The tangent of a converged solve `out` (from Y0 = (e0, u0, q0), whose tangent is
    /// `tg.y0`) into `tg.next`: R(u⁺) = b·(u⁺ − u0) − β·(b·ẍ + G(x − e⁺, ẋ − u⁺) − F_c(e⁺, u⁺) − km·q⁺)
    /// with e⁺ = e0 + β·u⁺ and q⁺ = (q0 + β·u⁺)·relax, so du⁺ = −(R_e0·de0 + R_u0·du0 + R_q0·dq0 + R_θ)/R_u.
    #[allow(clippy::too_many_arguments)]
    fn solve_tangent(
        &self,
        tg: &mut Tangents,
        out: &LinkState,
        (_e0, u0, q0): (f64, f64, f64),
        beta: f64,
        relax: f64,
        i: usize,
        ak: Actuator,
    ) {
        let (tr, xa, va, aa) = ak;
        let (en, un, qn, mass, km) = (out.e, out.u, out.q, self.mass, self.km);
        let (fc, fe, fed) = self.conn.connection(self.cp, en, un, mass);
        let gw = self.g(i, tr, xa, va, en, un);
        let de = 1e-9;
        let du = 1e-7 * (1.0 + va.abs() + un.abs());
        let g_e = (self.g(i, tr, xa, va, en + de, un) - gw) / de;
        let g_u = (self.g(i, tr, xa, va, en, un + du) - gw) / du;
        let p = SolvePartials {
            r_u: mass - beta * (beta * g_e + g_u - beta * fe - fed - km * beta * relax),
            r_e0: -beta * (g_e - fe),
            r_u0: -mass,
            r_q0: beta * km * relax,
        };
        if !tg.device.is_empty() {
            self.plan.force_gradient(&device_kinematics(tr, xa, va, en, un, self.freq), i, &tg.device, &mut tg.grad);
        }
        let fm = if tg.device.is_empty() { 0.0 } else { self.mass_partial(en, un, fc) };
        let held = q0 + beta * un;
        for r in 0..tg.roles.len() {
            let y = tg.y0[r];
            let (r_th, relax_th) = match (tg.roles[r].0, tg.device_at[r]) {
                (TangentRole::Device { .. }, Some(d)) => {
                    let dm = tg.dmass[r];
                    (dm * (un - u0) - beta * (dm * aa + tg.grad[d] - fm * dm), 0.0)
                }
                (TangentRole::Link { local }, _) => {
                    let relax_th = if self.tau.is_finite() { relax * relax * beta / (self.tau * self.tau) * tg.dtau[r] } else { 0.0 };
                    let fth = self.link_partial(local, tg.roles[r].1, en, un, fc);
                    (beta * (fth + tg.dkm[r] * qn + km * held * relax_th), relax_th)
                }
                (TangentRole::Device { .. }, None) => unreachable!("device roles are indexed"),
            };
            let dun = -(p.r_e0 * y[0] + p.r_u0 * y[1] + p.r_q0 * y[2] + r_th) / p.r_u;
            tg.next[r] = [y[0] + beta * dun, dun, (y[2] + beta * dun) * relax + held * relax_th, (dun - y[1]) / beta];
        }
    }

    /// The kinematics at fraction s of interval i (s = 1: the sample itself).
    fn kin_at(&self, i: usize, s: f64) -> Actuator {
        let [t, x, v, a] = self.txva;
        if s >= 1.0 {
            (t[i] - t[0], x[i], v[i], a[i])
        } else {
            let kn = kinematics_between(t, x, v, a, i, s, t[0], self.freq);
            (kn.t, kn.x, kn.v, kn.a)
        }
    }

    /// One step of length h from `cur` (the step before it from `prev`, of length hp; hp = 0:
    /// none) over fractions (s0, s1] of interval i; `sub`: a sub-step of a cut interval.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        omega: f64,
        cur: &LinkState,
        prev: &LinkState,
        hp: f64,
        h: f64,
        i: usize,
        s0: f64,
        s1: f64,
        sub: bool,
        mut tg: Option<&mut Tangents>,
    ) -> LinkState {
        let resolved = omega * h < LINK_RESOLVED;
        if sub && resolved {
            return self.tr_bdf2(cur, h, i, s0, s1, tg);
        }
        // BDF2 (variable step, ratio w = h/hp) where the step resolves the link's resonance,
        // backward Euler elsewhere (first step, large step changes, stiff links: it damps what
        // a step cannot resolve instead of ringing): y⁺ = Y0 + β·ẏ⁺ for e, ė and q.
        let bdf2 = resolved && hp > 0.0 && h <= BDF2_MAX_RATIO * hp;
        let (c0, c1, beta) = if bdf2 {
            let w = h / hp;
            let d = 1.0 + 2.0 * w;
            ((1.0 + w) * (1.0 + w) / d, w * w / d, h * (1.0 + w) / d)
        } else {
            (1.0, 0.0, h)
        };
        // Newton from the linear extrapolation of ė (within a step's change of it).
        let guess = if hp > 0.0 { cur.u + (cur.u - prev.u) * min(h / hp, 1.0) } else { cur.u };
        let (e0, u0, q0) = (c0 * cur.e - c1 * prev.e, c0 * cur.u - c1 * prev.u, c0 * cur.q - c1 * prev.q);
        if let Some(tg) = tg.as_mut() {
            tg.y0_multistep(c0, c1);
        }
        self.solve(e0, u0, q0, beta, guess, cur.u, i, self.kin_at(i, s1), tg)
    }

    /// A sub-step (impacts, the ringing after them): TR-BDF2 (Bank et al. 1985, γ = 2 − √2), a
    /// trapezoidal stage to t + γh, then BDF2 through t, t + γh, t + h. L-stable and second
    /// order like BDF2, with a quarter of its phase error at the same step (ω·h = 0.146:
    /// frequency 0.9991 against 0.9931 of the true one) for two solves: a Hertz contact ringing
    /// at 100 Hz through 60 ms of contact kept BDF2's phase error (backlash_hertz at the rig's
    /// own law: 287 N rms at 5 Hz with 0.25 ms BDF2 sub-steps, 78 N at 0.125 ms, 40 N with
    /// TR-BDF2 at 0.25 ms; measured 2026-12-20).
    fn tr_bdf2(&self, cur: &LinkState, h: f64, i: usize, s0: f64, s1: f64, mut tg: Option<&mut Tangents>) -> LinkState {
        const G: f64 = 2.0 - std::f64::consts::SQRT_2;
        let end = self.kin_at(i, s1);
        let b1 = 0.5 * G * h;
        let stage = self.kin_at(i, s0 + G * (s1 - s0));
        let qd = cur.u - cur.q / self.tau;
        let guess = cur.u + b1 * cur.ud;
        if let Some(tg) = tg.as_mut() {
            // Y0 = (e + b1·ė, ė + b1·ë, q + b1·(ė − q/τ)), τ itself a link parameter.
            for r in 0..tg.y0.len() {
                let c = tg.cur[r];
                let dqd = c[1] - c[2] / self.tau + cur.q / (self.tau * self.tau) * tg.dtau[r];
                tg.y0[r] = [c[0] + b1 * c[1], c[1] + b1 * c[3], c[2] + b1 * dqd];
            }
        }
        let mid = self.solve(cur.e + b1 * cur.u, cur.u + b1 * cur.ud, cur.q + b1 * qd, b1, guess, cur.u, i, stage, tg.as_deref_mut());
        let ca = 1.0 / (G * (2.0 - G));
        let cb = (1.0 - G) * (1.0 - G) * ca;
        let b2 = (1.0 - G) / (2.0 - G) * h;
        let guess = cur.u + (mid.u - cur.u) / G;
        if let Some(tg) = tg.as_mut() {
            std::mem::swap(&mut tg.mid, &mut tg.next);
            for ((y, m), c) in tg.y0.iter_mut().zip(&tg.mid).zip(&tg.cur) {
                *y = [ca * m[0] - cb * c[0], ca * m[1] - cb * c[1], ca * m[2] - cb * c[2]];
            }
        }
        let mut out = self.solve(ca * mid.e - cb * cur.e, ca * mid.u - cb * cur.u, ca * mid.q - cb * cur.q, b2, guess, cur.u, i, end, tg);
        // ud from the stage's own relation (exact at convergence; its tangent likewise).
        out.ud = (out.u - (ca * mid.u - cb * cur.u)) / b2;
        out
    }
}

/// Least duration of the run-in before a record for models with a link, s. 0.3 s was one
/// period at 3 Hz, after which a Hertz gap's ringing (≈ 100 Hz, ζ ≈ 0.01) still left the first
/// period of the record 19 N rms off the link's periodic state (5 N the next ones; 2026-12-20).
pub const RUN_IN: f64 = 0.6;

/// Longest sub-step in the intervals the measured force marks, when fitting a link, s
/// ([`fine_intervals`]): 5 sub-steps at 1 kHz, 10 at 500 Hz (from the sample rate, not from the
/// parameters). Measured on the second generator at 1 kHz (2026-12-19): 4 sub-steps against 8
/// gave backlash_hertz 0.0084 against 0.0070, series_zener 0.0027 against 0.0026, at half the
/// cost; with TR-BDF2 sub-steps (2026-12-20) backlash_hertz (paper,backlash,friction_transition)
/// 0.00176 with 4, 0.00163 with 5, 0.00158 with 6, 0.00159 with 8 (noise floor 0.00113).
pub const LINK_SUBSTEP: f64 = 2.0e-4;
/// Longest sub-step when a link is simulated (no measured force), s: every interval is cut,
/// so the data the lab makes are the law resolved, not the fit's discretisation of it.
pub const LINK_SUBSTEP_SIMULATED: f64 = 1.25e-4;
/// Relative change of the device's velocity within which the link integrator's Newton reuses
/// the device law's slope dG/dẏ.
const SLOPE_REUSE: f64 = 0.05;
/// ω·h at or below which the link integrator takes one step per interval (ω the link's
/// resonance with the inertance at the test's force level, h the mean sample interval).
pub const LINK_OMEGA_STEP: f64 = 0.05;
/// |F| below this fraction of the test's largest measured force marks an interval where a gap
/// may be crossed or a contact made ([`fine_intervals`]).
pub const FINE_FORCE_BAND: f64 = 0.15;
/// How long after a marked sample the intervals stay sub-stepped, s: the impact and the
/// ringing that follows, which single steps would damp. A series link of 3e7 N/m at ζ ≈ 0.1
/// rings at 45 Hz for 0.17 s before it has decayed to 1 %. The lab's own 500 Hz campaigns
/// (tests/identify_diagnosis.rs) refitted to 1.48× (series stiffness) and 2.49× (backlash) their
/// noise with 50 ms and 4 sub-steps, to 1.04× and 1.18× with 0.2 s and 8 (measured 2026-12-19).
pub const FINE_RING: f64 = 0.2;

/// Which sample intervals (i−1, i) the link integrator cuts into sub-steps while fitting, from
/// the measured force alone, so that the discretisation does not move with the parameters
/// being fitted (windows placed at the model's own contact events did, and the fit stalled:
/// commit 49e919d). Marked: the start (the link starts relaxed, not in its periodic state);
/// where the force is near zero (|F| < [`FINE_FORCE_BAND`] of its largest: a gap being crossed,
/// a contact made, a bounce); where the actuator's velocity reverses (friction steps); each with
/// the [`FINE_RING`] s after it. Non-finite samples (a run-in with no record behind it) count as
/// near zero.
pub fn fine_intervals(measured: &[f64], t: &[f64], v: &[f64]) -> Vec<bool> {
    let n = t.len().min(measured.len()).min(v.len());
    let amp = measured[..n].iter().filter(|f| f.is_finite()).fold(0.0f64, |m, f| max(m, f.abs()));
    let near = |f: f64| !(f.abs() >= FINE_FORCE_BAND * amp);
    let mut fine = vec![false; n];
    let mut until = t.first().map_or(f64::NEG_INFINITY, |t0| t0 + FINE_RING);
    for i in 1..n {
        if near(measured[i]) || near(measured[i - 1]) || (v[i] > 0.0) != (v[i - 1] > 0.0) {
            until = t[i] + FINE_RING;
        }
        fine[i] = t[i] <= until;
    }
    fine
}

/// Root of an increasing function r(w) (value, slope): Newton from `w0`, kept inside the
/// bracket its own iterates build (steps limited to ±`span` until both sides are known),
/// bisection when Newton leaves it; to a step of 1e-10·(1 + |w|).
fn solve_monotone(r: impl Fn(f64) -> (f64, f64), w0: f64, span: f64) -> f64 {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut w = w0;
    for _ in 0..100 {
        let (f, d) = r(w);
        if f == 0.0 {
            return w;
        }
        if f > 0.0 {
            hi = w;
        } else {
            lo = w;
        }
        let mut next = if d > 0.0 { w - f / d } else { f64::NAN };
        if !next.is_finite() || (next - w).abs() > span {
            next = w - span.copysign(f);
        }
        if !(next > lo && next < hi) {
            next = if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { w - span.copysign(f) };
        }
        if (next - w).abs() <= 1e-10 * (1.0 + w.abs()) || (hi - lo) <= 1e-14 * (1.0 + w.abs()) {
            return next;
        }
        w = next;
    }
    w
}
