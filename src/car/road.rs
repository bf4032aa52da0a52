//! Random road, eq. 25: Q̇ = −2π f_cut Q + 2π·sqrt(G0·V)·w(t), with w unit-intensity white noise
//! (E[w(t)w(s)] = δ(t − s)).
//!
//! Taken literally (SPEC): one N(0,1)/sqrt(dt_road) sample of w per road step, held over the
//! step, Q advanced exactly over the step. The road has its own fixed step (1 ms) so that
//! changing the integrator step does not change the road. Between road steps Q is linear
//! (exact to O(2π f_cut·dt_road) ≈ 6e-5 relative). Eq. 25 implies the one-sided PSD
//! G_Q(f) = 2·G0·V/(f² + f_cut²) (× gain²) — see [`Road::psd_eq25`].
//!
//! The usual form of this filter (e.g. ISO 8608 models) carries the reference spatial frequency
//! n0 = 0.1 m⁻¹: 2π·n0·sqrt(G_q(n0)·V); eq. 25 prints no n0. The road gain is that factor's slot.
use super::{CarScenario, Vehicle};
use crate::InputError;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the four wheel tracks are related.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Tracks {
    /// Left and right independent; each rear wheel follows its front wheel (default).
    Independent,
    /// Left = right (no roll input); rear follows front.
    Identical,
    /// Four independent tracks (no wheelbase delay).
    Four,
}

impl Tracks {
    pub const ALL: [Tracks; 3] = [Tracks::Independent, Tracks::Identical, Tracks::Four];

    pub fn parse(s: &str) -> Result<Self, InputError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "independent" => Ok(Self::Independent),
            "identical" => Ok(Self::Identical),
            "four" => Ok(Self::Four),
            o => Err(InputError::new("tracks", format!("'{o}' is not one of independent, identical, four"))),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Independent => "independent",
            Self::Identical => "identical",
            Self::Four => "four",
        }
    }

    /// Number of independent noise tracks.
    pub fn count(self) -> usize {
        match self {
            Self::Identical => 1,
            Self::Independent => 2,
            Self::Four => 4,
        }
    }

    /// Noise track driving wheel i, and whether the wheel sees it delayed by the wheelbase.
    pub fn source(self, wheel: usize) -> (usize, bool) {
        match self {
            Self::Identical => (0, wheel >= 2),
            Self::Independent => (wheel % 2, wheel >= 2),
            Self::Four => (wheel, false),
        }
    }
}

/// Road settings (eq. 25 and the options SPEC adds).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RoadOptions {
    /// Vehicle speed V, m/s.
    pub speed: f64,
    /// Roughness coefficient G0, m³/cycle.
    pub g0: f64,
    /// Cut-off frequency f_cut, Hz.
    pub f_cut: f64,
    /// Multiplies Q (1 = eq. 25 literally).
    pub gain: f64,
    pub tracks: Tracks,
    pub seed: u64,
    /// Road step, s: one white-noise sample per step.
    pub dt: f64,
}

impl Default for RoadOptions {
    fn default() -> Self {
        Self { speed: 20.0, g0: 5e-6, f_cut: 0.01, gain: 1.0, tracks: Tracks::Independent, seed: 1, dt: 1e-3 }
    }
}

impl RoadOptions {
    pub fn validate(&self) -> Result<(), InputError> {
        let chk = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(InputError::new(name, format!("{v} is not in [{lo}, {hi}]")))
            }
        };
        chk("speed", self.speed, 0.1, 100.0)?;
        chk("road.g0", self.g0, 0.0, 1.0)?;
        chk("road.f_cut", self.f_cut, 0.0, 100.0)?;
        chk("road-gain", self.gain, 0.0, 1e3)?;
        chk("road.dt", self.dt, 1e-5, 0.01)?;
        Ok(())
    }

    /// Amplitude of the noise term, 2π·sqrt(G0·V)·gain, m/√s.
    pub fn noise_amplitude(&self) -> f64 {
        2.0 * PI * (self.g0 * self.speed).sqrt() * self.gain
    }
}

/// One realisation of the road under the four wheels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Road {
    pub options: RoadOptions,
    /// Rear delay behind the front, s ((l_f + l_r)/V; 0 with four tracks).
    pub rear_delay: f64,
    /// Q_1..Q_4 (front left, front right, rear left, rear right) at t = j·dt, m.
    pub wheels: [Vec<f64>; 4],
}

/// Independent, reproducible stream per noise track (the front-left track is the same whatever
/// the track option).
fn track_rng(seed: u64, track: usize) -> StdRng {
    // splitmix64 of (seed, track)
    let mut z = seed ^ (0x9E37_79B9_7F4A_7C15u64.wrapping_mul(track as u64 + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    StdRng::seed_from_u64(z ^ (z >> 31))
}

impl Road {
    /// The road for a scenario: long enough for warmup + duration.
    pub fn generate(sc: &CarScenario) -> Road {
        Self::generate_for(&sc.road, &sc.vehicle, sc.run_seconds())
    }

    /// A road of `seconds` for these options and this vehicle's wheelbase. Non-finite or
    /// negative lengths give an empty road (evaluation then reports it too short).
    pub fn generate_for(o: &RoadOptions, vehicle: &Vehicle, seconds: f64) -> Road {
        let dt = if o.dt.is_finite() && o.dt > 0.0 { o.dt } else { RoadOptions::default().dt };
        let len = seconds / dt;
        let n = if len.is_finite() && len > 0.0 { (len.ceil() as usize + 2).min((super::MAX_RUN_SECONDS / dt) as usize + 2) } else { 0 };
        let tracks: Vec<Vec<f64>> = (0..o.tracks.count()).map(|k| Self::track(o, dt, n, k)).collect();
        let shift = Self::rear_delay_steps(o, vehicle);
        let wheels: [Vec<f64>; 4] = std::array::from_fn(|w| {
            let (src, delayed) = o.tracks.source(w);
            if delayed {
                // Flat approach before the rough road reaches the rear wheels.
                (0..n).map(|j| if j < shift { 0.0 } else { tracks[src][j - shift] }).collect()
            } else {
                tracks[src].clone()
            }
        });
        Road { options: *o, rear_delay: shift as f64 * dt, wheels }
    }

    /// Rear delay in whole road steps: (l_f + l_r)/V rounded to the road step, so the rear
    /// road is the front road itself, kink for kink (a fractional shift would resample and
    /// smooth it). At 20 m/s and 1 ms: 117 steps for 116.75 ms (wheelbase +0.2 %).
    /// 0 with four independent tracks.
    pub fn rear_delay_steps(o: &RoadOptions, vehicle: &Vehicle) -> usize {
        if o.tracks == Tracks::Four {
            return 0;
        }
        let k = (vehicle.wheelbase_delay(o.speed) / o.dt).round();
        if k.is_finite() && k > 0.0 {
            k as usize
        } else {
            0
        }
    }

    /// The rear delay the generated road has, s.
    pub fn rear_delay_for(o: &RoadOptions, vehicle: &Vehicle) -> f64 {
        Self::rear_delay_steps(o, vehicle) as f64 * o.dt
    }

    /// One noise track: Q_0 = 0, w held over each step, exact step of eq. 25.
    fn track(o: &RoadOptions, dt: f64, n: usize, k: usize) -> Vec<f64> {
        let mut rng = track_rng(o.seed, k);
        let a = 2.0 * PI * o.f_cut;
        let g = o.noise_amplitude();
        let phi = (-a * dt).exp();
        // ∫0^dt e^{−a s} ds, → dt as a → 0.
        let integ = if a * dt > 1e-12 { (1.0 - phi) / a } else { dt };
        let beta = g * integ / dt.sqrt(); // w = N(0,1)/sqrt(dt)
        let mut q = Vec::with_capacity(n);
        let mut x = 0.0;
        for _ in 0..n {
            q.push(x);
            let z: f64 = rng.sample(StandardNormal);
            x = phi * x + beta * z;
        }
        q
    }

    /// Road step, s.
    pub fn dt(&self) -> f64 {
        self.options.dt
    }

    /// Time covered, s.
    pub fn duration(&self) -> f64 {
        (self.wheels[0].len().saturating_sub(1)) as f64 * self.options.dt
    }

    /// Q of wheel i (0-based) at time t, linear between road steps.
    pub fn at(&self, wheel: usize, t: f64) -> f64 {
        lerp(&self.wheels[wheel], t / self.options.dt)
    }

    /// One-sided PSD of each wheel's Q that eq. 25 implies, m²/Hz: 2·gain²·G0·V/(f² + f_cut²).
    pub fn psd_eq25(o: &RoadOptions, f: f64) -> f64 {
        2.0 * o.gain * o.gain * o.g0 * o.speed / (f * f + o.f_cut * o.f_cut)
    }

    /// One-sided PSD of the road samples Q_j themselves (an AR(1) sequence, aliasing included),
    /// m²/Hz: 2·dt·β²/(1 − 2φ·cos 2πf·dt + φ²). Equals eq. 25's [`Road::psd_eq25`] up to a
    /// factor (πf·dt/sin πf·dt)² (+ O(f_cut/f)): within 1 % below 55 Hz at dt = 1 ms.
    pub fn psd_samples(o: &RoadOptions, f: f64) -> f64 {
        let a = 2.0 * PI * o.f_cut;
        let phi = (-a * o.dt).exp();
        let integ = if a * o.dt > 1e-12 { (1.0 - phi) / a } else { o.dt };
        let beta = o.noise_amplitude() * integ / o.dt.sqrt();
        2.0 * o.dt * beta * beta / (1.0 - 2.0 * phi * (2.0 * PI * f * o.dt).cos() + phi * phi)
    }
}

#[inline]
pub(crate) fn lerp(x: &[f64], pos: f64) -> f64 {
    if x.is_empty() || pos <= 0.0 {
        return x.first().copied().unwrap_or(0.0);
    }
    let i = pos as usize;
    if i + 1 >= x.len() {
        return *x.last().unwrap();
    }
    let f = pos - i as f64;
    x[i] + f * (x[i + 1] - x[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_and_track_options_share_the_front_tracks() {
        let v = Vehicle::default();
        let o = RoadOptions::default();
        let a = Road::generate_for(&o, &v, 2.0);
        let b = Road::generate_for(&o, &v, 2.0);
        assert_eq!(a, b);
        // Four independent tracks: the front wheels keep the default's two tracks (same seed,
        // same track index); the rear wheels get tracks 2 and 3 of their own, not the front
        // ones delayed, so they differ from the default's rear wheels and from each other.
        let c = Road::generate_for(&RoadOptions { tracks: Tracks::Four, ..o }, &v, 2.0);
        assert_eq!(a.wheels[0], c.wheels[0]);
        assert_eq!(a.wheels[1], c.wheels[1]);
        let shift = Road::rear_delay_steps(&o, &v);
        assert!(shift > 0 && a.wheels[2][..shift].iter().all(|&q| q == 0.0), "default rear wheels start flat");
        for w in 2..4 {
            assert_ne!(a.wheels[w], c.wheels[w], "wheel {w}");
            assert!(c.wheels[w][1..shift].iter().all(|&q| q != 0.0), "wheel {w} is rough from the start with four tracks");
        }
        for (i, j) in [(0, 1), (0, 2), (1, 3), (2, 3)] {
            assert_ne!(c.wheels[i], c.wheels[j], "wheels {i} and {j} share a track");
        }
        let d = Road::generate_for(&RoadOptions { seed: 2, ..o }, &v, 2.0);
        assert_ne!(a.wheels[0], d.wheels[0]);
    }

    #[test]
    fn rear_is_front_delayed_by_wheelbase_over_speed() {
        let v = Vehicle::default();
        let r = Road::generate_for(&RoadOptions::default(), &v, 3.0);
        let tau = 0.117; // (0.955 + 1.380)/20 = 0.11675 s in whole 1-ms road steps
        assert!((r.rear_delay - tau).abs() < 1e-12);
        for &t in &[0.5, 1.0, 1.7777, 2.5] {
            assert!((r.at(2, t) - r.at(0, t - tau)).abs() < 1e-9);
            assert!((r.at(3, t) - r.at(1, t - tau)).abs() < 1e-9);
        }
        assert_eq!(r.at(2, 0.05), 0.0);
        let id = Road::generate_for(&RoadOptions { tracks: Tracks::Identical, ..Default::default() }, &v, 1.0);
        assert_eq!(id.wheels[0], id.wheels[1]);
    }

    #[test]
    fn gain_scales_the_road() {
        let v = Vehicle::default();
        let a = Road::generate_for(&RoadOptions::default(), &v, 1.0);
        let b = Road::generate_for(&RoadOptions { gain: 0.1, ..Default::default() }, &v, 1.0);
        for (x, y) in a.wheels[1].iter().zip(&b.wheels[1]) {
            assert!((0.1 * x - y).abs() <= 1e-15 + 1e-12 * x.abs());
        }
    }
}
