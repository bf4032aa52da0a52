//! A second, independent bench-data generator (all output SYNTHETIC) for inerter-lab's
//! identification tests. It shares no code with `src/effects`, `src/bench` or `src/inerter`:
//! the device constants come from Table 1 through eqs. 2-6 and 13 written out again here, the
//! device is integrated by its own fixed-step RK4 under a prescribed actuator displacement, and
//! the laws are deliberately not the lab's where a real rig could differ:
//! exact Coulomb sign (rigid drive) or tanh(v/0.5 mm/s) (compliant drive) instead of the lab's
//! tanh(v/0.1 mm/s); Tustin's exponential breakaway instead of a Gaussian Stribeck curve;
//! a Hertzian k·pen^1.5 contact with Hunt-Crossley damping in the free play instead of a linear
//! spring-damper; a sharp laminar → Blasius switch instead of a logistic blend; the Mishra-Gupta
//! (Ito-type) Dean correlation instead of White's; a Zener (standard linear solid) series
//! compliance instead of a Kelvin-Voigt one; thermal thinning whose heat (friction included) is
//! carried from one test to the next; a first-order low-pass force channel instead of a pure
//! delay; and what no library effect holds (gas spring k·x + k3·x³, 50 Hz mains hum,
//! position-dependent seal friction, a load-cell gain that differs per test). Tests are
//! recorded after a run-in, so stateful connections are in their periodic state at t = 0.
#![allow(dead_code)]

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Table 1 of Shen et al. 2016 (SI units).
#[derive(Clone, Copy, Debug)]
pub struct Table1 {
    pub r1: f64,
    pub r2: f64,
    pub r3: f64,
    pub r4: f64,
    pub h: f64,
    pub n: f64,
    pub rho: f64,
    pub l0: f64,
    pub mu: f64,
}

pub const TABLE1: Table1 = Table1 { r1: 0.012, r2: 0.028, r3: 0.005, r4: 0.1, h: 0.012, n: 14.0, rho: 800.0, l0: 0.1, mu: 0.027 };

/// Friction amplitude read from the paper's 0.1 Hz triangle test (Section 2.3, Fig. 4), N.
pub const PAPER_F0: f64 = 400.0;

/// Device constants derived from Table 1.
#[derive(Clone, Copy, Debug)]
pub struct Device {
    pub t: Table1,
    pub s1: f64,
    pub s2: f64,
    pub l: f64,
    pub m: f64,
    pub b: f64,
    pub c1: f64,
    pub c2: f64,
}

impl Device {
    pub fn from_table1(t: Table1) -> Device {
        let s1 = PI * (t.r2 * t.r2 - t.r1 * t.r1); // eq. 3
        let s2 = PI * t.r3 * t.r3; // eq. 4
        let l = t.n * (t.h * t.h + (2.0 * PI * t.r4).powi(2)).sqrt() + 2.0 * t.l0; // eq. 6
        let m = t.rho * s2 * l; // eq. 5
        let b = m / (1.0 + (t.h / (2.0 * PI * t.r4)).powi(2)) * (s1 / s2).powi(2); // eq. 2
        let c1 = 3.0 * t.rho * s1.powi(3) / (4.0 * s2 * s2); // eq. 13, ẋ² term
        let c2 = 8.0 * t.mu * l * s1 * s1 / (t.r3 * t.r3 * s2); // eq. 13, ẋ term
        Device { t, s1, s2, l, m, b, c1, c2 }
    }

    /// Channel Reynolds number at piston speed v: u = (S1/S2)·v (eq. 12), diameter 2·r3.
    pub fn reynolds(&self, v: f64, mu: f64) -> f64 {
        self.t.rho * (self.s1 / self.s2) * v.abs() * 2.0 * self.t.r3 / mu
    }
}

/// How the actuator is connected to the device piston (mass b).
#[derive(Clone, Copy, Debug)]
pub enum Connection {
    /// Rigid: the piston follows the actuator exactly.
    Rigid,
    /// Zener series compliance: spring ks parallel to a Maxwell branch (spring km in series
    /// with damper cm), the whole in series with the device.
    Zener { ks: f64, km: f64, cm: f64 },
    /// Free play of total width delta; in contact Hertz k_h·pen^1.5·(1 + alpha·ṗen), never pulling
    /// (Hunt & Crossley 1975).
    HertzGap { delta: f64, k_h: f64, alpha: f64 },
}

/// Thermal thinning μ = μ0·exp(−β·ΔT); C_th dΔT/dt = P − C_th·ΔT/τ, P the power of all losses
/// (channel, minor losses and seal friction). ΔT is carried from test to test; between tests
/// the rig stands still for `pause` s and cools.
#[derive(Clone, Copy, Debug)]
pub struct Thermal {
    pub beta: f64,
    pub c_th: f64,
    pub tau: f64,
    pub pause: f64,
}

/// A Bouc–Wen hysteretic element ([`Laws::bouc_wen`]).
#[derive(Clone, Copy, Debug)]
pub struct BoucWen {
    /// Force per unit z, N/m.
    pub k: f64,
    /// 1/m^n.
    pub beta: f64,
    pub gamma: f64,
    pub n: f64,
}

impl BoucWen {
    /// dz/dt at z and terminal velocity v.
    fn rate(&self, z: f64, v: f64) -> f64 {
        let az = z.abs();
        v - self.beta * v.abs() * az.powf(self.n - 1.0) * z - self.gamma * v * az.powf(self.n)
    }
}

/// The laws of one simulated rig.
#[derive(Clone, Debug)]
pub struct Laws {
    pub device: Device,
    /// Sliding (Coulomb) friction, N.
    pub f0: f64,
    /// Tustin breakaway: friction (f0 + (fs − f0)·exp(−|v|/vs))·sign v; (fs N, vs m/s).
    pub breakaway: Option<(f64, f64)>,
    /// Smoothing speed of sign(v) when the piston has its own dynamics (compliant drive), m/s.
    pub sign_speed: f64,
    /// Sharp laminar → Blasius switch at this critical Reynolds number.
    pub blasius_above: Option<f64>,
    /// Mishra-Gupta Dean factor φ = 1 + k·0.033·(log10 De)^4, De = Re·sqrt(r3/r4); Some(k).
    pub dean_mishra_gupta: Option<f64>,
    pub connection: Connection,
    pub thermal: Option<Thermal>,
    /// First-order low-pass on the force channel, time constant s.
    pub lowpass: Option<f64>,
    /// Gas spring (accumulator) on the piston: (k N/m, k3 N/m³).
    pub gas: Option<(f64, f64)>,
    /// A hysteretic (Bouc–Wen) mount beside the device, rigid connection only: force k·z with
    /// ż = ẋ − β·|ẋ|·|z|^(n−1)·z − γ·ẋ·|z|^n (Wen 1976, A = 1); z starts at 0 before the run-in.
    pub bouc_wen: Option<BoucWen>,
    /// Valving that damps one direction more: viscous c₊ = C2 + dc, c₋ = C2 − dc and quadratic
    /// C1 ± dc1 for ẋ ≷ 0, each written as the mean plus a step at ẋ = 0 (dc N·s/m, dc1 N·s²/m²).
    pub asymmetric: Option<(f64, f64)>,
    /// Mains hum on the force channel: (amplitude N, frequency Hz).
    pub hum: Option<(f64, f64)>,
    /// Position-dependent seal friction: the friction amplitude times (1 + kx·y²), kx 1/m²
    /// (a seal that binds towards the ends of the stroke).
    pub friction_position: Option<f64>,
    /// Load-cell gain of each test in turn (a gain re-set between tests), 1 when None.
    pub gain_per_test: Option<Vec<f64>>,
    /// Load-cell zero offset, N.
    pub offset: f64,
    /// The zero re-set before each test in turn: added to `offset`, N (None: one zero for all).
    pub offset_per_test: Option<Vec<f64>>,
    /// Sensor noise: force sd N, displacement sd m.
    pub force_noise: f64,
    pub disp_noise: f64,
    pub seed: u64,
    /// Record a running test (true: a run-in of max(1 period, 0.25 s) before t = 0, so the
    /// connection and filter states are periodic) or one started at t = 0 with the piston at the
    /// actuator's position and velocity (false).
    pub run_in: bool,
}

impl Laws {
    /// The paper's device (eq. 14 with ẋ·|ẋ|) with 5 N / 1 µm sensor noise and a 12 N offset.
    pub fn paper() -> Laws {
        Laws {
            device: Device::from_table1(TABLE1),
            f0: PAPER_F0,
            breakaway: None,
            sign_speed: 5e-4,
            blasius_above: None,
            dean_mishra_gupta: None,
            connection: Connection::Rigid,
            thermal: None,
            lowpass: None,
            gas: None,
            bouc_wen: None,
            asymmetric: None,
            hum: None,
            friction_position: None,
            gain_per_test: None,
            offset: 12.0,
            offset_per_test: None,
            force_noise: 5.0,
            disp_noise: 1e-6,
            seed: 9,
            run_in: true,
        }
    }

    /// Run-in before a record, s: max(1 period, 0.25 s) on a rigid drive; max(3 periods, 0.5 s)
    /// behind a compliant connection, whose state must be periodic at t = 0. One period was
    /// not enough for the Hertz gap: the ringing after the first impacts (≈ 100 Hz, ζ ≈ 0.01)
    /// left the first period of the 3 Hz test 42 N rms off its periodic state (2.6 N the
    /// second, 0.2 N the third; measured 2026-12-20).
    pub fn run_in_seconds(&self, test: &dyn Prescribed) -> f64 {
        let period = 1.0 / test.main_freq();
        match self.connection {
            Connection::Rigid => period.max(0.25),
            Connection::Zener { .. } | Connection::HertzGap { .. } => (3.0 * period).max(0.5),
        }
    }

    /// One line per law that departs from the paper, for the CSV comments.
    pub fn describe(&self) -> Vec<String> {
        let d = &self.device;
        let mut v = vec![format!(
            "device (Table 1 via eqs. 2-6, 13): b={:.2} kg, C1={:.2} N s2/m2, C2={:.2} N s/m, f0={} N; force = b*a + C2*v + C1*v*|v| + friction",
            d.b, d.c1, d.c2, self.f0
        )];
        v.push(match self.connection {
            Connection::Rigid => "connection rigid; friction f0*sign(v) exact".into(),
            Connection::Zener { ks, km, cm } => format!(
                "connection: Zener series compliance ks={ks:e} N/m parallel to (km={km:e} N/m in series with cm={cm:e} N s/m); piston mass b; friction f0*tanh(v/{} m/s)",
                self.sign_speed
            ),
            Connection::HertzGap { delta, k_h, alpha } => format!(
                "connection: free play delta={delta:e} m, Hertz contact {k_h:e}*pen^1.5*(1+{alpha}*dpen/dt) (Hunt-Crossley, never pulling); piston mass b; friction f0*tanh(v/{} m/s)",
                self.sign_speed
            ),
        });
        if let Some((fs, vs)) = self.breakaway {
            v.push(format!("Tustin breakaway friction (f0+({fs}-f0)*exp(-|v|/{vs}))*sign(v)"));
        }
        if let Some(re) = self.blasius_above {
            v.push(format!("channel friction factor 64/Re, switching sharply to Blasius 0.316*Re^-0.25 at Re={re}"));
        }
        if let Some(k) = self.dean_mishra_gupta {
            v.push(format!("Dean: laminar loss times 1+{k}*0.033*(log10 De)^4 (Mishra-Gupta 1979), De=Re*sqrt(r3/r4)"));
        }
        if let Some(th) = self.thermal {
            v.push(format!(
                "thermal: mu=mu0*exp(-{}*dT), C_th={} J/K, cooling tau={} s, heat from all losses, carried between tests ({} s pause)",
                th.beta, th.c_th, th.tau, th.pause
            ));
        }
        if let Some(tau) = self.lowpass {
            v.push(format!("force channel: first-order low-pass, time constant {tau:e} s"));
        }
        if let Some((dc, dc1)) = self.asymmetric {
            v.push(format!("damping differs by direction: C2 ± {dc} N·s/m, C1 ± {dc1} N·s²/m² for ẋ ≷ 0"));
        }
        if let Some((k, k3)) = self.gas {
            v.push(format!("gas spring (not a library effect): {k:e}*x + {k3:e}*x^3"));
        }
        if let Some(bw) = self.bouc_wen {
            v.push(format!(
                "hysteretic mount (Bouc-Wen, not a library effect): {:e}*z, dz/dt = v - {}*|v|*|z|^({}-1)*z - {}*v*|z|^{}",
                bw.k, bw.beta, bw.n, bw.gamma, bw.n
            ));
        }
        if let Some((a, f)) = self.hum {
            v.push(format!("mains hum (not a library effect): {a} N at {f} Hz on the force channel"));
        }
        if let Some(kx) = self.friction_position {
            v.push(format!("position-dependent friction (not a library effect): friction times (1 + {kx}*x^2)"));
        }
        if let Some(g) = &self.gain_per_test {
            v.push(format!("load-cell gain per test (not a library effect): {g:?}"));
        }
        if let Some(o) = &self.offset_per_test {
            v.push(format!("load-cell zero re-set per test, added to the offset in turn: {o:?} N"));
        }
        v.push(
            if self.run_in {
                match self.connection {
                    Connection::Rigid => "recorded after a run-in of max(1 period, 0.25 s) (periodic connection state)",
                    _ => "recorded after a run-in of max(3 periods, 0.5 s) (periodic connection state)",
                }
            } else {
                "recorded from the start: piston at the actuator's position and velocity at t = 0"
            }
            .to_string(),
        );
        v.push(format!(
            "sensors: force noise N(0,{} N), displacement noise N(0,{} m), seed {}, load-cell offset {} N",
            self.force_noise, self.disp_noise, self.seed, self.offset
        ));
        v
    }

    /// Friction at piston speed v; `smooth` when the piston has its own dynamics.
    fn friction(&self, v: f64, y: f64, smooth: bool) -> f64 {
        let s = if smooth { (v / self.sign_speed).tanh() } else { sign(v) };
        let amp = match self.breakaway {
            Some((fs, vs)) => self.f0 + (fs - self.f0) * (-v.abs() / vs).exp(),
            None => self.f0,
        };
        amp * s * self.friction_position.map_or(1.0, |kx| 1.0 + kx * y * y)
    }

    /// Channel (Poiseuille or Blasius) loss at piston speed v and oil temperature rise dT, N.
    fn channel(&self, v: f64, dt: f64) -> f64 {
        let d = &self.device;
        let ratio = self.thermal.map_or(1.0, |th| (-th.beta * dt).exp());
        let mu = d.t.mu * ratio;
        let re = d.reynolds(v, mu);
        if let Some(re_c) = self.blasius_above {
            if re >= re_c {
                // Darcy-Weisbach: Δp = f·(l/2r3)·ρu²/2, force Δp·S1.
                let u = d.s1 / d.s2 * v.abs();
                let f = 0.316 * re.powf(-0.25);
                return sign(v) * d.s1 * f * d.l / (2.0 * d.t.r3) * 0.5 * d.t.rho * u * u;
            }
        }
        let phi = match self.dean_mishra_gupta {
            Some(k) => {
                let de = re * (d.t.r3 / d.t.r4).sqrt();
                if de > 1.0 {
                    1.0 + k * 0.033 * de.log10().powi(4)
                } else {
                    1.0
                }
            }
            None => 1.0,
        };
        d.c2 * ratio * phi * v
    }

    /// Dissipative force of the device (everything but inertia and the gas spring).
    fn loss(&self, v: f64, y: f64, dt: f64, smooth: bool) -> f64 {
        let one_way = self.asymmetric.map_or(0.0, |(dc, dc1)| {
            // c₊·v for v > 0 and c₋·v for v < 0 written per direction, not as |v| terms.
            let (c, c1) = if v > 0.0 { (dc, dc1) } else { (-dc, -dc1) };
            c * v + c1 * v * v.abs()
        });
        self.channel(v, dt) + self.device.c1 * v * v.abs() + self.friction(v, y, smooth) + one_way
    }

    fn gas_force(&self, y: f64) -> f64 {
        self.gas.map_or(0.0, |(k, k3)| k * y + k3 * y.powi(3))
    }
}

pub fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Hertz contact with Hunt-Crossley damping: k·pen^1.5·(1 + α·ṗen) for pen > 0, never pulling.
pub fn hertz_hunt_crossley(pen: f64, pen_rate: f64, k: f64, alpha: f64) -> f64 {
    if pen <= 0.0 {
        return 0.0;
    }
    (k * pen.powf(1.5) * (1.0 + alpha * pen_rate)).max(0.0)
}

/// One sine test of the protocol: x = amp·sin(2π·freq·t).
#[derive(Clone, Copy, Debug)]
pub struct SineTest {
    pub freq: f64,
    pub amp: f64,
    pub duration: f64,
}

/// What the actuator prescribes in one test: x, ẋ, ẍ at time t, how long the test is recorded
/// and at what rate, and its main frequency (for the run-in).
pub trait Prescribed {
    fn at(&self, t: f64) -> (f64, f64, f64);
    fn rate(&self) -> f64;
    fn duration(&self) -> f64;
    fn main_freq(&self) -> f64;
    /// A few words for the CSV comment and the file name.
    fn describe(&self) -> String;
    fn slug(&self) -> String;
}

impl Prescribed for SineTest {
    fn at(&self, t: f64) -> (f64, f64, f64) {
        let om = 2.0 * PI * self.freq;
        let (s, c) = (om * t).sin_cos();
        (self.amp * s, self.amp * om * c, -self.amp * om * om * s)
    }
    fn rate(&self) -> f64 {
        RATE
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn main_freq(&self) -> f64 {
        self.freq
    }
    fn describe(&self) -> String {
        format!("sine {} mm at {} Hz", self.amp * 1e3, self.freq)
    }
    fn slug(&self) -> String {
        format!("{}hz", self.freq)
    }
}

/// How a non-sine stroke moves about its centre.
#[derive(Clone, Copy, Debug)]
pub enum StrokeWave {
    /// Back and forth over `stroke` m: bang-bang acceleration ±`a_max` up to `v_max`, a coast,
    /// bang-bang down to rest, a `dwell` s at each end (a positioning axis or a rig's
    /// trapezoidal velocity profile). Acceleration steps at every phase change.
    Trapezoid { stroke: f64, v_max: f64, a_max: f64, dwell: f64 },
    /// Band-limited random motion: `components` sines at frequencies drawn uniformly in
    /// [lo, hi] Hz with random phases, scaled to `rms` m (smooth, exact derivatives).
    Random { rms: f64, lo: f64, hi: f64, components: usize, seed: u64 },
}

/// A test that is not a sine: `wave` about the centre `offset` (a rig rarely centres its stroke
/// at 0), sampled at `rate` Hz for `duration` s.
#[derive(Clone, Debug)]
pub struct Stroke {
    pub wave: StrokeWave,
    pub offset: f64,
    pub rate: f64,
    pub duration: f64,
    /// (amplitude, ω, phase) of the random wave's sines, drawn once from its seed.
    components: Vec<(f64, f64, f64)>,
}

impl Stroke {
    pub fn new(wave: StrokeWave, offset: f64, rate: f64, duration: f64) -> Stroke {
        let mut components = Vec::new();
        if let StrokeWave::Random { rms, lo, hi, components: k, seed } = wave {
            use rand::RngExt;
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
            let raw: Vec<(f64, f64)> = (0..k).map(|_| (2.0 * PI * rng.random_range(lo..hi), rng.random_range(0.0..2.0 * PI))).collect();
            // Each sine of amplitude A has mean square A²/2: equal amplitudes giving `rms`.
            let a = rms * (2.0 / k as f64).sqrt();
            components = raw.into_iter().map(|(w, ph)| (a, w, ph)).collect();
        }
        Stroke { wave, offset, rate, duration, components }
    }
    /// (position from the start, velocity, acceleration) at `tau` s into one move of length
    /// `stroke` under the trapezoidal velocity profile; and the move's duration.
    fn trapezoid_move(stroke: f64, v_max: f64, a_max: f64, tau: f64) -> ((f64, f64, f64), f64) {
        // Peak speed: v_max, or the triangle profile's √(a·stroke) when the stroke is short.
        let v = v_max.min((a_max * stroke).sqrt());
        let ta = v / a_max;
        let tc = (stroke - v * ta) / v;
        let total = 2.0 * ta + tc;
        let tau = tau.clamp(0.0, total);
        let r = if tau < ta {
            (0.5 * a_max * tau * tau, a_max * tau, a_max)
        } else if tau < ta + tc {
            (0.5 * v * ta + v * (tau - ta), v, 0.0)
        } else {
            let u = total - tau;
            (stroke - 0.5 * a_max * u * u, a_max * u, -a_max)
        };
        (r, total)
    }
}

impl Prescribed for Stroke {
    fn at(&self, t: f64) -> (f64, f64, f64) {
        match self.wave {
            StrokeWave::Trapezoid { stroke, v_max, a_max, dwell } => {
                let (_, mv) = Stroke::trapezoid_move(stroke, v_max, a_max, 0.0);
                let cycle = 2.0 * (mv + dwell);
                let ph = t.rem_euclid(cycle);
                let half = 0.5 * stroke;
                if ph < mv + dwell {
                    let ((p, v, a), _) = Stroke::trapezoid_move(stroke, v_max, a_max, ph);
                    (self.offset - half + p, v, a)
                } else {
                    let ((p, v, a), _) = Stroke::trapezoid_move(stroke, v_max, a_max, ph - mv - dwell);
                    (self.offset + half - p, -v, -a)
                }
            }
            StrokeWave::Random { .. } => self.components.iter().fold((self.offset, 0.0, 0.0), |(x, v, a), &(amp, w, ph)| {
                let (s, c) = (w * t + ph).sin_cos();
                (x + amp * s, v + amp * w * c, a - amp * w * w * s)
            }),
        }
    }
    fn rate(&self) -> f64 {
        self.rate
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn main_freq(&self) -> f64 {
        match self.wave {
            StrokeWave::Trapezoid { stroke, v_max, a_max, dwell } => 0.5 / (Stroke::trapezoid_move(stroke, v_max, a_max, 0.0).1 + dwell),
            StrokeWave::Random { lo, hi, .. } => 0.5 * (lo + hi),
        }
    }
    fn describe(&self) -> String {
        let what = match self.wave {
            StrokeWave::Trapezoid { stroke, v_max, a_max, dwell } => {
                format!("trapezoidal velocity strokes of {} mm, {} m/s, bang-bang ±{} m/s², {} s dwell", stroke * 1e3, v_max, a_max, dwell)
            }
            StrokeWave::Random { rms, lo, hi, components, .. } => {
                format!("band-limited random motion, {} mm rms, {components} sines in {lo}-{hi} Hz", rms * 1e3)
            }
        };
        format!("{what}, centred at {} mm", self.offset * 1e3)
    }
    fn slug(&self) -> String {
        match self.wave {
            StrokeWave::Trapezoid { .. } => "trapezoid".into(),
            StrokeWave::Random { .. } => "random".into(),
        }
    }
}

/// A short version of the paper's protocol (Section 2.3: 20 mm at 0.1/0.3/0.5 Hz, 10 mm at
/// 3/5/8 Hz, 5 mm at 10/12/15 Hz): a subset of 7 frequencies, about 2-6 periods each (the slow
/// tests 1.7-2 s), 6.7 s in all, in ascending frequency as a rig would run them.
pub fn short_protocol() -> Vec<SineTest> {
    vec![
        SineTest { freq: 0.3, amp: 0.020, duration: 1.7 },
        SineTest { freq: 0.5, amp: 0.020, duration: 2.0 },
        SineTest { freq: 3.0, amp: 0.010, duration: 1.0 },
        SineTest { freq: 5.0, amp: 0.010, duration: 0.6 },
        SineTest { freq: 8.0, amp: 0.010, duration: 0.5 },
        SineTest { freq: 12.0, amp: 0.005, duration: 0.5 },
        SineTest { freq: 15.0, amp: 0.005, duration: 0.4 },
    ]
}

/// Sample rate of the written files, Hz, and the RK4 steps per sample.
pub const RATE: f64 = 1000.0;
pub const SUBSTEPS: usize = 40;

/// RK4 steps per sample at `rate` Hz: the step of RATE·SUBSTEPS Hz, or finer.
pub fn substeps(rate: f64) -> usize {
    ((RATE * SUBSTEPS as f64) / rate).ceil().max(1.0) as usize
}

/// One simulated test, noise-free and measured.
pub struct TestRecord {
    pub t: Vec<f64>,
    pub x_true: Vec<f64>,
    pub f_true: Vec<f64>,
    pub x_meas: Vec<f64>,
    pub f_meas: Vec<f64>,
    /// Temperature rise at the end of the test, K.
    pub dt_end: f64,
}

// State: piston position y, piston velocity w, temperature rise dT, Maxwell spring extension q,
// low-pass output ff, Bouc–Wen z.
type State = [f64; 6];

/// Force through the connection (what the load cell carries before its channel) and the state
/// derivative.
fn rhs(laws: &Laws, test: &dyn Prescribed, t: f64, s: &State) -> (f64, State) {
    let (x, xd, xdd) = test.at(t);
    let b = laws.device.b;
    let (f, y, w, dy, dw, dq) = match laws.connection {
        Connection::Rigid => {
            let hyst = laws.bouc_wen.map_or(0.0, |bw| bw.k * s[5]);
            (b * xdd + laws.loss(xd, x, s[2], false) + laws.gas_force(x) + hyst, x, xd, 0.0, 0.0, 0.0)
        }
        Connection::Zener { ks, km, cm } => {
            let f = ks * (x - s[0]) + km * s[3];
            let dq = (xd - s[1]) - km * s[3] / cm;
            let dw = (f - laws.loss(s[1], s[0], s[2], true) - laws.gas_force(s[0])) / b;
            (f, s[0], s[1], s[1], dw, dq)
        }
        Connection::HertzGap { delta, k_h, alpha } => {
            let e = x - s[0];
            let ed = xd - s[1];
            let half = 0.5 * delta;
            let f = if e > half {
                hertz_hunt_crossley(e - half, ed, k_h, alpha)
            } else if e < -half {
                -hertz_hunt_crossley(-half - e, -ed, k_h, alpha)
            } else {
                0.0
            };
            let dw = (f - laws.loss(s[1], s[0], s[2], true) - laws.gas_force(s[0])) / b;
            (f, s[0], s[1], s[1], dw, 0.0)
        }
    };
    let ddt = match laws.thermal {
        Some(th) => laws.loss(w, y, s[2], !matches!(laws.connection, Connection::Rigid)) * w / th.c_th - s[2] / th.tau,
        None => 0.0,
    };
    let dff = laws.lowpass.map_or(0.0, |tau| (f - s[4]) / tau);
    assert!(laws.bouc_wen.is_none() || matches!(laws.connection, Connection::Rigid), "the Bouc–Wen mount needs a rigid connection");
    let dz = laws.bouc_wen.map_or(0.0, |bw| bw.rate(s[5], w));
    (f, [dy, dw, ddt, dq, dff, dz])
}

fn rk4(laws: &Laws, test: &dyn Prescribed, t: f64, s: &State, h: f64) -> State {
    let add = |a: &State, k: &State, c: f64| -> State {
        let mut r = *a;
        for i in 0..6 {
            r[i] += c * k[i];
        }
        r
    };
    let (_, k1) = rhs(laws, test, t, s);
    let (_, k2) = rhs(laws, test, t + 0.5 * h, &add(s, &k1, 0.5 * h));
    let (_, k3) = rhs(laws, test, t + 0.5 * h, &add(s, &k2, 0.5 * h));
    let (_, k4) = rhs(laws, test, t + h, &add(s, &k3, h));
    let mut r = *s;
    for i in 0..6 {
        r[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    r
}

/// Simulates one test, recording from t = 0 (after a run-in when `laws.run_in`); `dt0` is the
/// temperature rise carried in; `gain` the load-cell gain. The sensors sample at the test's
/// rate; the RK4 step is 1/(RATE·SUBSTEPS) s whatever the rate (a whole number per sample).
pub fn simulate_test(laws: &Laws, test: &dyn Prescribed, dt0: f64, gain: f64, rng: &mut rand::rngs::StdRng) -> TestRecord {
    let rate = test.rate();
    let substeps = substeps(rate);
    let h = 1.0 / (rate * substeps as f64);
    let lead_samples = if laws.run_in { (laws.run_in_seconds(test) * rate).ceil() as usize } else { 0 };
    let n = (test.duration() * rate).round() as usize;
    let t0 = -(lead_samples as f64) / rate;
    let (x0, xd0, _) = test.at(t0);
    let mut s: State = [x0, xd0, dt0, 0.0, 0.0, 0.0];
    s[4] = rhs(laws, test, t0, &s).0;
    let nf = Normal::new(0.0, laws.force_noise.max(1e-300)).unwrap();
    let nx = Normal::new(0.0, laws.disp_noise.max(1e-300)).unwrap();
    let mut rec = TestRecord {
        t: Vec::with_capacity(n),
        x_true: Vec::with_capacity(n),
        f_true: Vec::with_capacity(n),
        x_meas: Vec::with_capacity(n),
        f_meas: Vec::with_capacity(n),
        dt_end: 0.0,
    };
    for k in 0..(lead_samples + n) {
        let t = t0 + k as f64 / rate;
        if k >= lead_samples {
            let tk = (k - lead_samples) as f64 / rate;
            let (f, _) = rhs(laws, test, t, &s);
            let f_ch = if laws.lowpass.is_some() { s[4] } else { f };
            let hum = laws.hum.map_or(0.0, |(a, hz)| a * (2.0 * PI * hz * tk + 0.7).sin());
            let x = test.at(t).0;
            let f_clean = gain * f_ch + laws.offset + hum;
            let (ef, ex) = if laws.force_noise > 0.0 { (nf.sample(rng), nx.sample(rng)) } else { (0.0, 0.0) };
            rec.t.push(tk);
            rec.x_true.push(x);
            rec.f_true.push(f_clean);
            rec.x_meas.push(x + if laws.disp_noise > 0.0 { ex } else { 0.0 });
            rec.f_meas.push(f_clean + ef);
        }
        if k + 1 < lead_samples + n {
            for j in 0..substeps {
                s = rk4(laws, test, t + j as f64 * h, &s, h);
            }
        }
    }
    rec.dt_end = s[2];
    rec
}

/// A written campaign.
pub struct Campaign {
    pub files: Vec<String>,
    pub records: Vec<TestRecord>,
    pub force_noise: f64,
    pub samples: usize,
    /// RMS of the measured force over all samples, N.
    pub rms_force: f64,
    /// The NRMSE the force noise alone gives: sd·sqrt(N)/‖F‖ = sd / RMS(F).
    pub true_floor: f64,
}

/// Simulates `tests` in order on `laws` and writes one measurement CSV per test (SPEC
/// "Measurement files") into a fresh temp directory named after `name`.
pub fn write_campaign<T: Prescribed>(name: &str, laws: &Laws, tests: &[T]) -> Campaign {
    let dir = std::env::temp_dir().join(format!("inerter-lab-rig2-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut rng = rand::rngs::StdRng::seed_from_u64(laws.seed);
    let mut dt = 0.0;
    let mut files = Vec::new();
    let mut records = Vec::new();
    let (mut ss, mut count) = (0.0, 0usize);
    for (i, test) in tests.iter().enumerate() {
        if let (Some(th), true) = (laws.thermal, i > 0) {
            dt *= (-th.pause / th.tau).exp();
        }
        let gain = laws.gain_per_test.as_ref().map_or(1.0, |g| g[i % g.len()]);
        let zero = laws.offset_per_test.as_ref().map_or(0.0, |o| o[i % o.len()]);
        let rezeroed = Laws { offset: laws.offset + zero, ..laws.clone() };
        let rec = simulate_test(&rezeroed, test, dt, gain, &mut rng);
        dt = rec.dt_end;
        let mut text = String::new();
        let _ = writeln!(
            text,
            "# SYNTHETIC bench test made by inerter-lab's second generator (tests/common/rig.rs; own RK4, no code shared with src/effects or src/bench)"
        );
        let _ = writeln!(
            text,
            "# campaign {name}, test {} of {}: {}, {} s recorded, {} Hz sampling, RK4 step {:.1} us",
            i + 1,
            tests.len(),
            test.describe(),
            test.duration(),
            test.rate(),
            1e6 / (test.rate() * substeps(test.rate()) as f64)
        );
        for line in laws.describe() {
            let _ = writeln!(text, "# {line}");
        }
        if laws.thermal.is_some() {
            let _ = writeln!(text, "# oil temperature rise at the end of this test: {:.3} K", rec.dt_end);
        }
        text.push_str("time_s,displacement_m,force_N\n");
        for k in 0..rec.t.len() {
            let _ = writeln!(text, "{:.6},{:.9e},{:.4}", rec.t[k], rec.x_meas[k], rec.f_meas[k]);
            ss += rec.f_meas[k] * rec.f_meas[k];
            count += 1;
        }
        let path: PathBuf = dir.join(format!("{name}-{:02}-{}.csv", i + 1, test.slug()));
        std::fs::write(&path, text).expect("write csv");
        files.push(path.display().to_string());
        records.push(rec);
    }
    let rms_force = (ss / count as f64).sqrt();
    Campaign { files, records, force_noise: laws.force_noise, samples: count, rms_force, true_floor: laws.force_noise / rms_force }
}
