//! The full-car equations (15–20) and their fixed-step RK4 integration.
//!
//! Allocation-free inner loop on plain arrays. RK4 is written in its second-order
//! (Nyström) arrangement: positions advance with the stage accelerations directly, which is
//! algebraically the classical RK4 on the 22 states with fewer operations.
use super::road::lerp;
use super::{CarError, CarMetrics, CarScenario, CornerMetrics, FrictionLaw, Rms, Road, SuspensionDesign, TimeSeries};

/// 11 second-order DOF: body (heave z_a, pitch φ, roll θ), wheels Z_i, inerter strokes y_i = Z_bi − Z_i0.
#[derive(Clone, Copy, Default, Debug)]
pub(crate) struct Dof {
    pub body: [f64; 3],
    pub wheel: [f64; 4],
    pub stroke: [f64; 4],
}

impl Dof {
    #[inline(always)]
    fn all(&self) -> impl Iterator<Item = f64> + '_ {
        self.body.iter().chain(&self.wheel).chain(&self.stroke).copied()
    }
}

/// x + a·y + b·z, component-wise.
#[inline(always)]
fn comb(x: &Dof, a: f64, y: &Dof, b: f64, z: &Dof) -> Dof {
    let mut o = Dof::default();
    for i in 0..3 {
        o.body[i] = x.body[i] + a * y.body[i] + b * z.body[i];
    }
    for i in 0..4 {
        o.wheel[i] = x.wheel[i] + a * y.wheel[i] + b * z.wheel[i];
        o.stroke[i] = x.stroke[i] + a * y.stroke[i] + b * z.stroke[i];
    }
    o
}

/// Loop-invariant coefficients.
pub(crate) struct Coef {
    /// Corner levers of eq. 18: Z_i0 = z_a + pl_i·φ + rl_i·θ.
    pub pl: [f64; 4],
    pub rl: [f64; 4],
    pub k1: f64,
    pub k2: f64,
    pub c: f64,
    pub kt: f64,
    pub inv_mw: [f64; 4],
    pub inv_ma: f64,
    pub inv_iy: f64,
    pub inv_ix: f64,
    pub inv_b: f64,
    pub c1: f64,
    pub c2: f64,
    /// Sliding friction f0, static friction, Stribeck excess, 1/v_s², 1/v_s and exponent δ.
    pub fc: f64,
    pub fstat: f64,
    pub dfs: f64,
    pub inv_vs2: f64,
    pub inv_vs: f64,
    pub delta: f64,
}

impl Coef {
    pub fn new(sc: &CarScenario, d: &SuspensionDesign) -> Self {
        let v = &sc.vehicle;
        let law = &sc.inerter;
        Self {
            pl: std::array::from_fn(|i| v.pitch_lever(i)),
            rl: std::array::from_fn(|i| v.roll_lever(i)),
            k1: d.k1,
            k2: d.k2,
            c: d.c,
            kt: v.kt,
            inv_mw: std::array::from_fn(|i| 1.0 / v.unsprung(i)),
            inv_ma: 1.0 / v.body_mass,
            inv_iy: 1.0 / v.iy,
            inv_ix: 1.0 / v.ix,
            inv_b: 1.0 / law.b,
            c1: law.c1,
            c2: law.c2,
            fc: law.f0,
            fstat: law.f_static,
            dfs: law.f_static - law.f0,
            inv_vs2: if law.v_stribeck > 0.0 { 1.0 / (law.v_stribeck * law.v_stribeck) } else { 0.0 },
            inv_vs: if law.v_stribeck > 0.0 { 1.0 / law.v_stribeck } else { 0.0 },
            delta: law.stribeck_exponent,
        }
    }

    /// Sliding friction magnitude at stroke speed u (Coulomb, or Stribeck when STRIBECK):
    /// [`InerterLaw::sliding_friction`](super::InerterLaw::sliding_friction).
    #[inline(always)]
    fn slide<const STRIBECK: bool>(&self, u: f64) -> f64 {
        if STRIBECK {
            let z = if self.delta == 2.0 { u * u * self.inv_vs2 } else { (u.abs() * self.inv_vs).powf(self.delta) };
            self.fc + self.dfs * (-z).exp()
        } else {
            self.fc
        }
    }
}

/// The friction term of the node equation; `slot` is per-corner state frozen within a step.
pub(crate) trait Friction {
    /// Whether corners stick (mode logic after each step).
    const SWITCHED: bool;
    /// ÿ = (F_s − C2·u − C1·u|u| − friction)/b, or 0 for a stuck corner.
    fn stroke_acc(&self, p: &Coef, fs: f64, u: f64, slot: f64) -> f64;
}

/// No friction (ideal or purely viscous inerters).
pub(crate) struct NoFriction;
impl Friction for NoFriction {
    const SWITCHED: bool = false;
    #[inline(always)]
    fn stroke_acc(&self, p: &Coef, fs: f64, u: f64, _slot: f64) -> f64 {
        (fs - p.c2 * u - p.c1 * u * u.abs()) * p.inv_b
    }
}

/// Stick–slip: slot = 0 stuck, ±1 slipping in that direction.
pub(crate) struct StickSlip<const STRIBECK: bool>;
impl<const STRIBECK: bool> Friction for StickSlip<STRIBECK> {
    const SWITCHED: bool = true;
    #[inline(always)]
    fn stroke_acc(&self, p: &Coef, fs: f64, u: f64, slot: f64) -> f64 {
        // slot² is 1 slipping, 0 stuck (then u = 0 and ÿ = 0).
        (fs - p.c2 * u - p.c1 * u * u.abs() - slot * p.slide::<STRIBECK>(u)) * p.inv_b * (slot * slot)
    }
}

/// Regularised friction: sign(u) → clamp(u/v_s, −1, 1).
pub(crate) struct Smooth<const STRIBECK: bool> {
    inv_vs: f64,
}
impl<const STRIBECK: bool> Friction for Smooth<STRIBECK> {
    const SWITCHED: bool = false;
    #[inline(always)]
    fn stroke_acc(&self, p: &Coef, fs: f64, u: f64, _slot: f64) -> f64 {
        let sg = (u * self.inv_vs).clamp(-1.0, 1.0);
        (fs - p.c2 * u - p.c1 * u * u.abs() - sg * p.slide::<STRIBECK>(u)) * p.inv_b
    }
}

/// Accelerations of the 11 DOF (eqs. 15–20) at positions q, velocities v, road Q.
#[inline(always)]
pub(crate) fn accel<F: Friction>(p: &Coef, fr: &F, q: &Dof, v: &Dof, road: &[f64; 4], slot: &[f64; 4], out: &mut Dof) {
    let (za, ph, th) = (q.body[0], q.body[1], q.body[2]);
    let (dza, dph, dth) = (v.body[0], v.body[1], v.body[2]);
    let (mut fz, mut fp, mut fr_) = (0.0, 0.0, 0.0);
    for i in 0..4 {
        let z0 = za + p.pl[i] * ph + p.rl[i] * th; // eq. 18
        let dz0 = dza + p.pl[i] * dph + p.rl[i] * dth;
        let d = q.wheel[i] - z0; // Z_i − Z_i0
        let dd = v.wheel[i] - dz0;
        let u = v.stroke[i]; // Ż_bi − Ż_i0
                             // k2(Z_i − Z_bi) + c(Ż_i − Ż_bi), Z_bi = Z_i0 + y_i. Eq. 20's F30 line prints
                             // c(Ż1 − Żb3), a typo: every corner uses its own wheel, c(Ż3 − Żb3).
        let fs = p.k2 * (d - q.stroke[i]) + p.c * (dd - u);
        let f = p.k1 * d + fs; // F_i0, eq. 20
        out.wheel[i] = (p.kt * (road[i] - q.wheel[i]) - f) * p.inv_mw[i]; // eq. 19
        out.stroke[i] = fr.stroke_acc(p, fs, u, slot[i]); // eq. 20, node
        fz += f;
        fp += p.pl[i] * f;
        fr_ += p.rl[i] * f;
    }
    out.body = [fz * p.inv_ma, fp * p.inv_iy, fr_ * p.inv_ix]; // eqs. 15–17
}

/// One classical RK4 step of length h (Nyström arrangement); returns the acceleration at the
/// start of the step (a1), which the statistics use.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rk4_step<F: Friction>(
    p: &Coef,
    fr: &F,
    q: &mut Dof,
    v: &mut Dof,
    h: f64,
    r0: &[f64; 4],
    rh: &[f64; 4],
    r1: &[f64; 4],
    slot: &[f64; 4],
) -> Dof {
    let (hh, h2) = (0.5 * h, h * h);
    let mut a1 = Dof::default();
    let mut a2 = Dof::default();
    let mut a3 = Dof::default();
    let mut a4 = Dof::default();
    accel(p, fr, q, v, r0, slot, &mut a1);
    let q2 = comb(q, hh, v, 0.0, v);
    let v2 = comb(v, hh, &a1, 0.0, &a1);
    accel(p, fr, &q2, &v2, rh, slot, &mut a2);
    let q3 = comb(q, hh, v, 0.25 * h2, &a1);
    let v3 = comb(v, hh, &a2, 0.0, &a2);
    accel(p, fr, &q3, &v3, rh, slot, &mut a3);
    let q4 = comb(q, h, v, 0.5 * h2, &a2);
    let v4 = comb(v, h, &a3, 0.0, &a3);
    accel(p, fr, &q4, &v4, r1, slot, &mut a4);
    let s = comb(&a1, 1.0, &a2, 1.0, &a3); // a1 + a2 + a3
    let nq = comb(q, h, v, h2 / 6.0, &s);
    let s2 = comb(&s, 1.0, &a2, 1.0, &a3); // a1 + 2a2 + 2a3
    let nv = comb(v, h / 6.0, &s2, h / 6.0, &a4);
    *q = nq;
    *v = nv;
    a1
}

/// Stick–slip mode changes after a step (see [`FrictionLaw::StickSlip`]).
#[inline(always)]
fn update_modes<const STRIBECK: bool>(p: &Coef, q: &Dof, v: &mut Dof, u_old: &[f64; 4], slot: &mut [f64; 4], h: f64) {
    for i in 0..4 {
        let z0 = q.body[0] + p.pl[i] * q.body[1] + p.rl[i] * q.body[2];
        let dz0 = v.body[0] + p.pl[i] * v.body[1] + p.rl[i] * v.body[2];
        // Force the branch k2 ∥ c puts on a stuck inerter (ẏ = 0).
        let g = p.k2 * (q.wheel[i] - z0 - q.stroke[i]) + p.c * (v.wheel[i] - dz0);
        let u = v.stroke[i];
        if slot[i] == 0.0 {
            if g.abs() > p.fstat {
                slot[i] = g.signum(); // breaks free, ẏ still 0
            }
        } else if u * slot[i] <= 0.0 {
            // The stroke speed reached zero within the step.
            if g.abs() <= p.fstat {
                slot[i] = 0.0;
                v.stroke[i] = 0.0;
            } else {
                // Reverses: restart the remainder of the step from ẏ = 0 with the new sign.
                let s = g.signum();
                let den = u_old[i] - u;
                let theta = if den != 0.0 { (u_old[i] / den).clamp(0.0, 1.0) } else { 0.0 };
                v.stroke[i] = (1.0 - theta) * h * (g - s * p.slide::<STRIBECK>(0.0)) * p.inv_b;
                slot[i] = s;
            }
        }
    }
}

/// Receives every recorded sample (the statistics window).
pub(crate) trait Recorder {
    fn sample(&mut self, j: usize, a: &Dof, v: &Dof, road: &[f64; 4], defl: &[f64; 4], tire: &[f64; 4]);
}

struct NoRecorder;
impl Recorder for NoRecorder {
    #[inline(always)]
    fn sample(&mut self, _: usize, _: &Dof, _: &Dof, _: &[f64; 4], _: &[f64; 4], _: &[f64; 4]) {}
}

/// Full-rate accelerations (for PSDs) and decimated series (for plots).
pub(crate) struct Recording {
    pub series: TimeSeries,
    pub full: [Vec<f64>; 3],
    decim: usize,
    dt: f64,
}

impl Recorder for Recording {
    fn sample(&mut self, j: usize, a: &Dof, v: &Dof, road: &[f64; 4], defl: &[f64; 4], tire: &[f64; 4]) {
        for k in 0..3 {
            self.full[k].push(a.body[k]);
        }
        if j % self.decim == 0 {
            let s = &mut self.series;
            s.t.push(j as f64 * self.dt);
            s.heave.push(a.body[0]);
            s.pitch.push(a.body[1]);
            s.roll.push(a.body[2]);
            for i in 0..4 {
                s.deflection[i].push(defl[i]);
                s.tire_load[i].push(tire[i]);
                s.road[i].push(road[i]);
                s.inerter_speed[i].push(v.stroke[i]);
            }
        }
    }
}

/// Running sums over the record.
#[derive(Default)]
struct Stats {
    n: u64,
    acc2: [f64; 3],
    defl: [f64; 4],
    defl2: [f64; 4],
    tire: [f64; 4],
    tire2: [f64; 4],
    stuck: [u64; 4],
}

/// Road samples per block of steps (buffer of 2·BLOCK + 1 half-step values).
const BLOCK: usize = 1024;

fn integrate<F: Friction, R: Recorder, const STRIBECK: bool>(
    p: &Coef,
    fr: &F,
    sc: &CarScenario,
    road: &Road,
    rec: &mut R,
    stuck_speed: f64,
    progress: &mut dyn FnMut(f64),
) -> Result<Stats, CarError> {
    let h = sc.dt;
    let n_warm = (sc.warmup / h).round() as usize;
    let n_rec = (sc.duration / h).round() as usize;
    let n_total = n_warm + n_rec;
    let (mut q, mut v) = (Dof::default(), Dof::default());
    // At rest the inerters are stuck (friction holds); without friction slot = 1 (always free).
    let mut slot = [if F::SWITCHED { 0.0 } else { 1.0 }; 4];
    let mut buf = vec![[0.0f64; 4]; 2 * BLOCK + 1];
    let ratio = 0.5 * h / road.dt(); // road steps per half integrator step
    let mut st = Stats::default();
    let mut k = 0usize;
    while k < n_total {
        let nb = BLOCK.min(n_total - k);
        for (m, b) in buf.iter_mut().enumerate().take(2 * nb + 1) {
            let pos = (2 * k + m) as f64 * ratio;
            for (w, x) in b.iter_mut().enumerate() {
                *x = lerp(&road.wheels[w], pos);
            }
        }
        for s in 0..nb {
            let (r0, rh, r1) = (&buf[2 * s], &buf[2 * s + 1], &buf[2 * s + 2]);
            let (q0, v0) = (q, v);
            let u_old = v.stroke;
            let a1 = rk4_step(p, fr, &mut q, &mut v, h, r0, rh, r1, &slot);
            if k + s >= n_warm {
                // Sample at the start of the step: state (q0, v0), acceleration a1.
                let mut defl = [0.0; 4];
                let mut tire = [0.0; 4];
                for i in 0..4 {
                    let z0 = q0.body[0] + p.pl[i] * q0.body[1] + p.rl[i] * q0.body[2];
                    defl[i] = z0 - q0.wheel[i];
                    tire[i] = p.kt * (r0[i] - q0.wheel[i]);
                    st.defl[i] += defl[i];
                    st.defl2[i] += defl[i] * defl[i];
                    // The tire load follows the road's kinks (Q is piecewise linear, rough up to
                    // the road step): its statistics are the time average over the step of the
                    // piecewise-linear k_t(Q − Z) through t, t + h/2, t + h (Z at h/2 by cubic
                    // Hermite), not the value at the kinks, which would read ≈ 0.4 % high.
                    let zh = 0.5 * (q0.wheel[i] + q.wheel[i]) + 0.125 * h * (v0.wheel[i] - v.wheel[i]);
                    let (f0, fh, f1) = (tire[i], p.kt * (rh[i] - zh), p.kt * (r1[i] - q.wheel[i]));
                    st.tire[i] += 0.25 * (f0 + 2.0 * fh + f1);
                    st.tire2[i] += (f0 * f0 + f0 * fh + 2.0 * fh * fh + fh * f1 + f1 * f1) / 6.0;
                    let stuck = if F::SWITCHED { slot[i] == 0.0 } else { v0.stroke[i].abs() < stuck_speed };
                    st.stuck[i] += stuck as u64;
                }
                for j in 0..3 {
                    st.acc2[j] += a1.body[j] * a1.body[j];
                }
                rec.sample(k + s - n_warm, &a1, &v0, r0, &defl, &tire);
                st.n += 1;
            }
            if F::SWITCHED {
                update_modes::<STRIBECK>(p, &q, &mut v, &u_old, &mut slot, h);
            }
        }
        k += nb;
        if !q.all().chain(v.all()).all(|x| x.is_finite() && x.abs() < 1e6) {
            return Err(CarError::Diverged {
                t: k as f64 * h - sc.warmup,
                message: format!("state left ±1e6 or became non-finite; the step dt = {} s is likely too large for these parameters", h),
            });
        }
        progress(k as f64 / n_total as f64);
    }
    Ok(st)
}

/// Runs the car; `decim = Some(m)` records series every m-th sample.
pub(crate) fn run(
    sc: &CarScenario,
    road: &Road,
    d: &SuspensionDesign,
    decim: Option<usize>,
    progress: &mut dyn FnMut(f64),
) -> Result<(CarMetrics, Option<Recording>), CarError> {
    sc.validate()?;
    d.validate()?;
    if road.options != sc.road {
        return Err(CarError::Road("the road was generated for other road options (speed, gain, tracks, seed or step)".into()));
    }
    if (road.rear_delay - Road::rear_delay_for(&sc.road, &sc.vehicle)).abs() > 1e-12 {
        return Err(CarError::Road("the road was generated for another wheelbase".into()));
    }
    if road.duration() + 1e-9 < sc.run_seconds() {
        return Err(CarError::Road(format!("the road covers {:.3} s, the run needs {:.3} s", road.duration(), sc.run_seconds())));
    }
    let p = Coef::new(sc, d);
    let law = &sc.inerter;
    let stribeck = law.f_static != law.f0;
    let n_rec = (sc.duration / sc.dt).round() as usize;
    let mut recording = decim.map(|m| Recording {
        series: TimeSeries::default(),
        full: std::array::from_fn(|_| Vec::with_capacity(n_rec)),
        decim: m.max(1),
        dt: sc.dt,
    });
    macro_rules! go {
        ($fr:expr, $stb:expr, $vs:expr) => {
            match recording.as_mut() {
                Some(r) => integrate::<_, _, $stb>(&p, &$fr, sc, road, r, $vs, progress),
                None => integrate::<_, _, $stb>(&p, &$fr, sc, road, &mut NoRecorder, $vs, progress),
            }
        };
    }
    let st = if !law.has_friction() {
        go!(NoFriction, false, 0.0)?
    } else {
        match sc.friction {
            FrictionLaw::StickSlip if stribeck => go!(StickSlip::<true>, true, 0.0)?,
            FrictionLaw::StickSlip => go!(StickSlip::<false>, false, 0.0)?,
            FrictionLaw::Smooth { v_s } => {
                // Linearised rate of the stroke in the ramp: (max friction/v_s + C2 + c)/b.
                let rate = (law.f_static.max(law.f0) / v_s + law.c2 + d.c) / law.b;
                if rate * sc.dt > 2.5 {
                    return Err(CarError::Input(crate::InputError::new(
                        "dt",
                        format!("smooth friction with v_s = {v_s} m/s is stiff (rate {rate:.0} 1/s): needs dt ≤ {:.2e} s", 2.5 / rate),
                    )));
                }
                if stribeck {
                    go!(Smooth::<true> { inv_vs: 1.0 / v_s }, true, v_s)?
                } else {
                    go!(Smooth::<false> { inv_vs: 1.0 / v_s }, false, v_s)?
                }
            }
        }
    };
    let n = st.n.max(1) as f64;
    let rms = Rms::from_array(std::array::from_fn(|j| (st.acc2[j] / n).sqrt()));
    let sd = |s: f64, s2: f64| (s2 / n - (s / n) * (s / n)).max(0.0).sqrt();
    let corners: [CornerMetrics; 4] = std::array::from_fn(|i| CornerMetrics {
        deflection_3sigma: 3.0 * sd(st.defl[i], st.defl2[i]),
        tire_load_3sigma: 3.0 * sd(st.tire[i], st.tire2[i]),
        stuck_fraction: st.stuck[i] as f64 / n,
    });
    let steps = ((sc.warmup / sc.dt).round() as u64) + n_rec as u64;
    let m = CarMetrics::from_corners(rms, corners, &sc.limits, steps);
    if !m.rms.as_array().iter().all(|x| x.is_finite()) {
        return Err(CarError::Diverged { t: sc.duration, message: "non-finite statistics".into() });
    }
    Ok((m, recording))
}
