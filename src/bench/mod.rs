//! Bench test simulator (Section 2.3): a prescribed displacement on the INSTRON-style rig,
//! the device force from an effect [`Model`], optional sensor noise, written in the lab's
//! measurement CSV format so it doubles as a data generator.
use crate::effects::Model;
use crate::InputError;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::io::Write;

pub mod protocol;
pub use protocol::{paper_protocol, ProtocolTest};

/// `inerter-lab bench --json` (the contract's "Command line" table): what was simulated.
#[derive(Clone, Debug, Serialize)]
pub struct BenchOutput {
    pub samples: usize,
    /// s, and Hz.
    pub duration: f64,
    pub rate: f64,
    /// Half the peak-to-peak force of the last period, N; the peak speed, m/s.
    pub force_amplitude: f64,
    pub peak_speed: f64,
    pub effects: Vec<String>,
    pub params: std::collections::BTreeMap<String, f64>,
    /// Where the CSV was written (None: standard output).
    pub out: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Wave {
    Sine,
    Triangle,
}

impl std::str::FromStr for Wave {
    type Err = InputError;
    fn from_str(s: &str) -> Result<Self, InputError> {
        match s.to_ascii_lowercase().as_str() {
            "sine" | "sin" => Ok(Wave::Sine),
            "triangle" | "tri" => Ok(Wave::Triangle),
            _ => Err(InputError::new("wave", format!("'{s}' is not a wave (sine or triangle)"))),
        }
    }
}

/// Fraction of the period over which a triangle wave's corners are rounded (constant
/// acceleration blend): a real actuator cannot reverse instantly, and an ideal corner would
/// put an infinite b·ẍ into the force record.
pub const TRIANGLE_CORNER_FRACTION: f64 = 0.02;

/// A bench test: displacement x(t) = amp·wave(2π·freq·t).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BenchTest {
    pub wave: Wave,
    /// Hz
    pub freq: f64,
    /// Displacement amplitude, m.
    pub amp: f64,
    /// s; 0 means "two periods, at least 1 s".
    pub duration: f64,
    /// Sample rate, Hz.
    pub rate: f64,
}

impl Default for BenchTest {
    fn default() -> Self {
        Self { wave: Wave::Sine, freq: 0.5, amp: 0.02, duration: 0.0, rate: 1000.0 }
    }
}

/// Largest number of samples one simulated test may have (memory guard for page and CLI).
pub const MAX_SAMPLES: usize = 2_000_000;

impl BenchTest {
    pub fn validate(&self) -> Result<(), InputError> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(InputError::new(name, format!("must be a positive finite number (got {v})")))
            }
        };
        positive("freq", self.freq)?;
        positive("amp", self.amp)?;
        positive("rate", self.rate)?;
        if !(self.duration.is_finite() && self.duration >= 0.0) {
            return Err(InputError::new("duration", "must be zero (automatic) or positive"));
        }
        if self.rate < 8.0 * self.freq {
            return Err(InputError::new(
                "rate",
                format!("{} Hz is too slow for a {} Hz test (need ≥ 8 samples per period)", self.rate, self.freq),
            ));
        }
        if self.samples() > MAX_SAMPLES {
            return Err(InputError::new("duration", format!("{} samples is more than the limit of {MAX_SAMPLES}", self.samples())));
        }
        Ok(())
    }

    pub fn effective_duration(&self) -> f64 {
        if self.duration > 0.0 {
            self.duration
        } else {
            (2.0 / self.freq).max(1.0)
        }
    }

    pub fn samples(&self) -> usize {
        (self.effective_duration() * self.rate).round() as usize + 1
    }

    /// Peak piston speed of the prescribed motion, m/s.
    pub fn peak_speed(&self) -> f64 {
        match self.wave {
            Wave::Sine => 2.0 * PI * self.freq * self.amp,
            Wave::Triangle => triangle_plateau_speed(self.amp, self.freq),
        }
    }

    /// Exact displacement, velocity and acceleration at time t.
    pub fn kinematics(&self, t: f64) -> (f64, f64, f64) {
        let w = 2.0 * PI * self.freq;
        match self.wave {
            Wave::Sine => {
                let (s, c) = crate::numerics::sin_cos(w * t);
                (self.amp * s, self.amp * w * c, -self.amp * w * w * s)
            }
            Wave::Triangle => triangle(self.amp, self.freq, t),
        }
    }

    pub fn label(&self) -> String {
        let wave = match self.wave {
            Wave::Sine => "sine",
            Wave::Triangle => "triangle",
        };
        format!("{wave} {} Hz, {} mm", fmt_num(self.freq), fmt_num(self.amp * 1000.0))
    }
}

fn fmt_num(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Plateau speed of the rounded triangle: the half-period stroke 2A = V·(T/2 − t_b/2).
pub fn triangle_plateau_speed(amp: f64, freq: f64) -> f64 {
    4.0 * amp * freq / (1.0 - TRIANGLE_CORNER_FRACTION)
}

/// Rounded triangle wave of amplitude `amp`, starting at x = 0 moving up (like a sine).
fn triangle(amp: f64, freq: f64, t: f64) -> (f64, f64, f64) {
    let period = 1.0 / freq;
    let tb = TRIANGLE_CORNER_FRACTION * period;
    let v = triangle_plateau_speed(amp, freq);
    let acc = 2.0 * v / tb;
    // Phase measured from the top corner's centre (x = +A, v = 0), which is at T/4.
    let mut s = (t - 0.25 * period).rem_euclid(period);
    let mut sign = 1.0;
    if s >= 0.5 * period {
        // Second half: mirror image (bottom corner at T/2 after the top).
        s -= 0.5 * period;
        sign = -1.0;
    }
    // From the top corner: decelerating blend (−acc) for tb/2, then plateau at −V, then the
    // blend into the bottom corner at T/2.
    let half = 0.5 * period;
    let (x, vel, a) = if s < 0.5 * tb {
        (amp - 0.5 * acc * s * s, -acc * s, -acc)
    } else if s <= half - 0.5 * tb {
        let x_edge = amp - 0.5 * acc * (0.5 * tb).powi(2);
        (x_edge - v * (s - 0.5 * tb), -v, 0.0)
    } else {
        let r = half - s; // time left to the bottom corner
        (-amp + 0.5 * acc * r * r, -acc * r, acc)
    };
    (sign * x, sign * vel, sign * a)
}

/// Sensor noise for synthetic measurements.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Noise {
    /// Standard deviation of force noise, N.
    pub force: f64,
    /// Standard deviation of displacement noise, m.
    pub displacement: f64,
    pub seed: u64,
}

/// One simulated (or measured) bench record.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BenchRecord {
    pub t: Vec<f64>,
    /// Displacement as the sensor reads it (with noise), m.
    pub x: Vec<f64>,
    /// Exact velocity of the prescribed motion, m/s (not in the CSV).
    pub v: Vec<f64>,
    /// Exact acceleration, m/s² (not in the CSV).
    pub a: Vec<f64>,
    /// Force as the load cell reads it (with noise), N.
    pub force: Vec<f64>,
}

/// Simulates `test` on the device `model` with parameters `params`.
pub fn simulate(test: &BenchTest, model: &Model, params: &[f64], noise: &Noise) -> Result<BenchRecord, InputError> {
    test.validate()?;
    let n = test.samples();
    let mut rec = BenchRecord {
        t: Vec::with_capacity(n),
        x: Vec::with_capacity(n),
        v: Vec::with_capacity(n),
        a: Vec::with_capacity(n),
        force: vec![0.0; n],
    };
    rec.t.extend((0..n).map(|i| i as f64 / test.rate));
    match test.wave {
        // x = A·sin ωt from a rotating phasor ([`crate::numerics::phasors`], within 16·ε·(1 + ωt)
        // of sin/cos): sin/cos per sample were 13 % of a native simulation, more in wasm32.
        Wave::Sine => {
            let (amp, w) = (test.amp, 2.0 * PI * test.freq);
            crate::numerics::phasors(&rec.t, 1, w, true, |_, c, s| {
                rec.x.push(amp * s);
                rec.v.push(amp * w * c);
                rec.a.push(-amp * w * w * s);
            });
        }
        Wave::Triangle => {
            for &t in &rec.t {
                let (x, v, a) = test.kinematics(t);
                rec.x.push(x);
                rec.v.push(v);
                rec.a.push(a);
            }
        }
    }
    let info = crate::effects::TestInfo { freq: test.freq, before: &[], measured: &[] };
    if model.connection().is_some() {
        // A rig records a test already running: the link is run in over whole periods (at
        // least RUN_IN s) of the same motion first, so it starts in its periodic state.
        let period = 1.0 / test.freq;
        let m = ((crate::effects::link::RUN_IN / period).ceil().max(1.0) * period * test.rate).round() as usize;
        let shift = (m as f64 / test.rate / period).ceil() * period;
        let mut ext = [Vec::with_capacity(m + n), Vec::with_capacity(m + n), Vec::with_capacity(m + n), Vec::with_capacity(m + n)];
        for i in 0..m {
            let t = (i as f64 - m as f64) / test.rate;
            let (x, v, a) = test.kinematics(t + shift);
            for (e, val) in ext.iter_mut().zip([t, x, v, a]) {
                e.push(val);
            }
        }
        for i in 0..n {
            for (e, val) in ext.iter_mut().zip([rec.t[i], rec.x[i], rec.v[i], rec.a[i]]) {
                e.push(val);
            }
        }
        let mut f = vec![0.0; m + n];
        model.force_series(params, &info, &ext[0], &ext[1], &ext[2], &ext[3], &mut f);
        rec.force.copy_from_slice(&f[m..]);
    } else {
        model.force_series(params, &info, &rec.t, &rec.x, &rec.v, &rec.a, &mut rec.force);
    }
    if noise.force > 0.0 || noise.displacement > 0.0 {
        let mut rng = rand::rngs::StdRng::seed_from_u64(noise.seed);
        let nf = Normal::new(0.0, noise.force.max(0.0)).map_err(|e| InputError::new("noise", e.to_string()))?;
        let nx = Normal::new(0.0, noise.displacement.max(0.0)).map_err(|e| InputError::new("x-noise", e.to_string()))?;
        for i in 0..n {
            rec.force[i] += nf.sample(&mut rng);
            rec.x[i] += nx.sample(&mut rng);
        }
    }
    Ok(rec)
}

/// Writes a record in the measurement CSV format (SPEC), with `#` comment lines first.
pub fn write_csv<W: std::io::Write>(rec: &BenchRecord, comments: &[String], out: W) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(out);
    for c in comments {
        for line in c.lines() {
            writeln!(out, "# {line}")?;
        }
    }
    writeln!(out, "time_s,displacement_m,force_N")?;
    for i in 0..rec.t.len() {
        writeln!(out, "{:.6},{:.9e},{:.6e}", rec.t[i], rec.x[i], rec.force[i])?;
    }
    out.flush()
}

/// Half the peak-to-peak force over the last full period: the paper's "force amplitude"
/// (Fig. 5) read off a simulated record. Measured records, with noise and spikes, are read
/// by quantiles instead (the identification's `force_amplitude`).
pub fn half_peak_to_peak_last_period(rec: &BenchRecord, test: &BenchTest) -> f64 {
    let per = (test.rate / test.freq).round() as usize;
    let n = rec.force.len();
    let from = n.saturating_sub(per + 1);
    let (lo, hi) = rec.force[from..].iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &f| (lo.min(f), hi.max(f)));
    0.5 * (hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inerter::Geometry;

    fn paper_params(m: &Model) -> Vec<f64> {
        m.prior(&Geometry::default().derive().unwrap())
    }

    #[test]
    fn triangle_wave_is_continuous_with_right_amplitude_and_speed() {
        let test = BenchTest { wave: Wave::Triangle, freq: 0.1, amp: 0.01, duration: 20.0, rate: 1000.0 };
        let v = triangle_plateau_speed(0.01, 0.1);
        let mut prev = test.kinematics(0.0);
        let mut max_x: f64 = 0.0;
        for i in 1..20000 {
            let k = test.kinematics(i as f64 / 1000.0);
            assert!((k.0 - prev.0).abs() <= v * 1e-3 * 1.0001, "jump at sample {i}");
            // Numerical derivative agrees with the velocity given.
            assert!(((k.0 - prev.0) * 1000.0 - 0.5 * (k.1 + prev.1)).abs() < 1e-6);
            max_x = max_x.max(k.0.abs());
            prev = k;
        }
        assert!((max_x - 0.01).abs() < 1e-9);
        assert!(test.kinematics(0.0).0.abs() < 1e-12 && test.kinematics(0.0).1 > 0.0);
    }

    #[test]
    fn slow_triangle_gives_the_square_wave_of_fig4() {
        // ±(f0 + C2·v + C1·v²) with the plateau speed v ≈ 4·A·f = 4 mm/s: ≈ ±416 N.
        let test = BenchTest { wave: Wave::Triangle, freq: 0.1, amp: 0.01, duration: 20.0, rate: 1000.0 };
        let m = Model::parse("paper").unwrap();
        let p = paper_params(&m);
        let rec = simulate(&test, &m, &p, &Noise::default()).unwrap();
        let d = Geometry::default().derive().unwrap();
        let v = triangle_plateau_speed(0.01, 0.1);
        let level = 400.0 + d.c2 * v + d.c1 * v * v;
        assert!((level - 416.3).abs() < 0.5, "level {level}");
        // On the plateaux (away from corners) the force is flat at ±level.
        let (mut n_up, mut n_down) = (0, 0);
        for i in 0..rec.t.len() {
            if (rec.v[i].abs() - v).abs() < 1e-12 && rec.a[i] == 0.0 {
                let want = level * rec.v[i].signum();
                assert!((rec.force[i] - want).abs() < 1e-6, "t={} F={} want {want}", rec.t[i], rec.force[i]);
                if want > 0.0 {
                    n_up += 1
                } else {
                    n_down += 1
                }
            }
        }
        assert!(n_up > 8000 && n_down > 8000);
    }

    #[test]
    fn sine_amplitude_matches_hand_calculation() {
        // Hand calculation for 10 mm at 8 Hz: F(t) = −bAω² sin + C2·Aω cos + C1 V²cos|cos| + f0 sign(cos);
        // the peak is found by a fine scan of one period, independent of the simulator.
        let g = Geometry::default().derive().unwrap();
        for &(f, a) in &[(0.5, 0.02), (8.0, 0.01), (15.0, 0.005)] {
            let w = 2.0 * PI * f;
            let hand = (0..100_000)
                .map(|i| {
                    let th = 2.0 * PI * i as f64 / 100_000.0;
                    let c = th.cos();
                    -g.b * a * w * w * th.sin() + g.c2 * a * w * c + g.c1 * (a * w).powi(2) * c * c.abs() + 400.0 * c.signum()
                })
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let test = BenchTest { wave: Wave::Sine, freq: f, amp: a, duration: 4.0 / f, rate: 20000.0 };
            let m = Model::parse("paper").unwrap();
            let rec = simulate(&test, &m, &paper_params(&m), &Noise::default()).unwrap();
            let sim = half_peak_to_peak_last_period(&rec, &test);
            assert!((sim - hand).abs() / hand < 2e-3, "{f} Hz: sim {sim} hand {hand}");
        }
    }

    #[test]
    fn noise_is_seeded_and_has_the_stated_size() {
        let test = BenchTest { freq: 1.0, duration: 10.0, ..Default::default() };
        let m = Model::parse("paper").unwrap();
        let p = paper_params(&m);
        let clean = simulate(&test, &m, &p, &Noise::default()).unwrap();
        let noise = Noise { force: 5.0, displacement: 0.0, seed: 7 };
        let a = simulate(&test, &m, &p, &noise).unwrap();
        let b = simulate(&test, &m, &p, &noise).unwrap();
        assert_eq!(a, b);
        let sd = (a.force.iter().zip(&clean.force).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.t.len() as f64).sqrt();
        assert!((sd - 5.0).abs() < 0.2, "sd {sd}");
    }

    #[test]
    fn bad_tests_are_refused() {
        assert_eq!(BenchTest { freq: 0.0, ..Default::default() }.validate().unwrap_err().input, "freq");
        assert_eq!(BenchTest { freq: 400.0, ..Default::default() }.validate().unwrap_err().input, "rate");
        assert_eq!(BenchTest { duration: 1e6, ..Default::default() }.validate().unwrap_err().input, "duration");
    }
}
