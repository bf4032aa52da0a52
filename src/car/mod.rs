//! Full car with the fluid inerter (eqs. 15–20, Table 2) on the random road (eq. 25).
//!
//! 11 second-order DOF, 22 states: body heave z_a, pitch φ, roll θ (eqs. 15–17), four unsprung
//! masses Z_i (eq. 19) and four inerter nodes Z_bi (eq. 20). Per corner (Fig. 7): main spring
//! k1 wheel–body, in parallel with (deputy spring k2 ∥ damper c) in series with the inerter.
//! Corners: 1 front left, 2 front right, 3 rear left, 4 rear right (signs of eq. 18).
//!
//! The inerter node has no mass of its own, so the suspension force F_i0 depends on positions
//! and velocities only; the body accelerations follow explicitly and the node equation gives
//! Z̈_bi through b. The integrator carries Z_bi as the inerter stroke y_i = Z_bi − Z_i0 (a change
//! of variables): then b·ÿ_i = k2(Z_i − Z_bi) + c(Ż_i − Ż_bi) − F_nl(ẏ_i), which is where the
//! friction sticks or slips (see [`FrictionLaw`]).
//!
//! [`evaluate`] gives the metrics (fast, no time series); [`simulate`] adds time series and
//! PSDs for plots; `*_with_progress` report the fraction done. [`frequency`] computes the
//! linear car exactly in the frequency domain; [`audit`] sets the lab beside Table 4.
use crate::InputError;
use serde::{Deserialize, Serialize};

pub mod audit;
mod dynamics;
pub mod frequency;
pub mod inerter;
pub mod road;
pub mod spectral;

pub use inerter::{FrictionLaw, InerterLaw};
pub use road::{Road, RoadOptions, Tracks};

/// Corner names, in the paper's order (eq. 18).
pub const CORNERS: [&str; 4] = ["front left", "front right", "rear left", "rear right"];

/// The suspension elements of one corner (Fig. 7), the same at all four.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuspensionDesign {
    /// Main spring stiffness k1, N/m.
    pub k1: f64,
    /// Deputy spring stiffness k2, N/m.
    pub k2: f64,
    /// Damper coefficient c, N·s/m.
    pub c: f64,
}

impl SuspensionDesign {
    /// The initial design (Section 3.1, from ref. [33]).
    pub const INITIAL: Self = Self { k1: 23.8e3, k2: 8.9e3, c: 887.0 };
    /// The paper's QGA optimum (Table 3).
    pub const TABLE3: Self = Self { k1: 20.1e3, k2: 10.2e3, c: 607.0 };

    pub fn validate(&self) -> Result<(), InputError> {
        for (name, v) in [("k1", self.k1), ("k2", self.k2), ("c", self.c)] {
            if !v.is_finite() || !(0.0..=1e7).contains(&v) {
                return Err(InputError::new(name, format!("{v} is not in [0, 1e7]")));
            }
        }
        Ok(())
    }
}

impl Default for SuspensionDesign {
    fn default() -> Self {
        Self::INITIAL
    }
}

/// Vehicle parameters (Table 2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Vehicle {
    /// Vehicle body mass m_a, kg.
    pub body_mass: f64,
    /// Unsprung mass, front (m1, m2), kg.
    pub unsprung_front: f64,
    /// Unsprung mass, rear (m3, m4), kg.
    pub unsprung_rear: f64,
    /// Tread d, m.
    pub tread: f64,
    /// Front axle to centroid l_f, m.
    pub lf: f64,
    /// Rear axle to centroid l_r, m.
    pub lr: f64,
    /// Roll moment of inertia I_x, kg·m².
    pub ix: f64,
    /// Pitch moment of inertia I_y, kg·m².
    pub iy: f64,
    /// Tire stiffness k_t, N/m.
    pub kt: f64,
}

impl Default for Vehicle {
    /// Table 2.
    fn default() -> Self {
        Self {
            body_mass: 770.0,
            unsprung_front: 37.0,
            unsprung_rear: 33.0,
            tread: 1.36,
            lf: 0.955,
            lr: 1.380,
            ix: 293.0,
            iy: 1074.0,
            kt: 192e3,
        }
    }
}

impl Vehicle {
    /// Names, units and meanings of the fields, for tables and the page.
    pub const INPUTS: [(&'static str, &'static str, &'static str); 9] = [
        ("body_mass", "kg", "vehicle body mass m_a"),
        ("unsprung_front", "kg", "unsprung mass front m1, m2"),
        ("unsprung_rear", "kg", "unsprung mass rear m3, m4"),
        ("tread", "m", "tread d"),
        ("lf", "m", "front axle to centroid l_f"),
        ("lr", "m", "rear axle to centroid l_r"),
        ("ix", "kg·m²", "roll moment of inertia I_x"),
        ("iy", "kg·m²", "pitch moment of inertia I_y"),
        ("kt", "N/m", "tire stiffness k_t"),
    ];

    pub fn validate(&self) -> Result<(), InputError> {
        let v = self;
        for (name, x) in [
            ("body_mass", v.body_mass),
            ("unsprung_front", v.unsprung_front),
            ("unsprung_rear", v.unsprung_rear),
            ("tread", v.tread),
            ("lf", v.lf),
            ("lr", v.lr),
            ("ix", v.ix),
            ("iy", v.iy),
            ("kt", v.kt),
        ] {
            if !x.is_finite() || x <= 0.0 || x > 1e8 {
                return Err(InputError::new(name, format!("{x} must be a positive number")));
            }
        }
        Ok(())
    }

    /// Unsprung mass of corner i (0-based).
    pub fn unsprung(&self, i: usize) -> f64 {
        if i < 2 {
            self.unsprung_front
        } else {
            self.unsprung_rear
        }
    }

    /// Lever of corner i in pitch: Z_i0 = z_a + lever·φ + side·θ (eq. 18).
    pub fn pitch_lever(&self, i: usize) -> f64 {
        if i < 2 {
            -self.lf
        } else {
            self.lr
        }
    }

    /// Lever of corner i in roll (eq. 18): −d/2 left, +d/2 right.
    pub fn roll_lever(&self, i: usize) -> f64 {
        if i % 2 == 0 {
            -0.5 * self.tread
        } else {
            0.5 * self.tread
        }
    }

    /// Delay of the rear wheels behind the front ones at speed V: (l_f + l_r)/V.
    pub fn wheelbase_delay(&self, speed: f64) -> f64 {
        (self.lf + self.lr) / speed
    }
}

/// Constraint limits (Section 4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Limits {
    /// Limit on 3σ suspension deflection [f_d], m.
    pub deflection: f64,
    /// Limit on 3σ dynamic tire load G, N.
    pub tire_load: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { deflection: 0.08, tire_load: 2500.0 }
    }
}

/// The three cars of Table 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CarConfig {
    /// Ideal inerter (b only), initial design.
    Linear,
    /// The paper's nonlinear inerter (b, C1, C2, f0), initial design.
    Nonlinear,
    /// The nonlinear inerter with Table 3's k1, k2, c.
    Optimized,
}

impl CarConfig {
    pub const ALL: [CarConfig; 3] = [CarConfig::Linear, CarConfig::Nonlinear, CarConfig::Optimized];

    pub fn parse(s: &str) -> Result<Self, InputError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "linear" => Ok(Self::Linear),
            "nonlinear" => Ok(Self::Nonlinear),
            "optimized" | "optimised" => Ok(Self::Optimized),
            other => Err(InputError::new("config", format!("'{other}' is not one of linear, nonlinear, optimized"))),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Nonlinear => "nonlinear",
            Self::Optimized => "optimized",
        }
    }

    pub fn inerter(self) -> InerterLaw {
        match self {
            Self::Linear => InerterLaw::ideal(inerter::PAPER_B),
            Self::Nonlinear | Self::Optimized => InerterLaw::paper(),
        }
    }

    pub fn design(self) -> SuspensionDesign {
        match self {
            Self::Linear | Self::Nonlinear => SuspensionDesign::INITIAL,
            Self::Optimized => SuspensionDesign::TABLE3,
        }
    }

    /// `base` with this configuration's inerter.
    pub fn scenario(self, base: &CarScenario) -> CarScenario {
        CarScenario { inerter: self.inerter(), ..base.clone() }
    }
}

/// Everything that defines one car run except k1, k2, c.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CarScenario {
    pub vehicle: Vehicle,
    pub inerter: InerterLaw,
    pub friction: FrictionLaw,
    pub road: RoadOptions,
    /// Length of the record the statistics are taken over, s.
    pub duration: f64,
    /// Simulated before the record starts (transient from rest), s.
    pub warmup: f64,
    /// Integrator step, s (fixed-step RK4). 2 ms: tire mode ≈ 12 Hz gets ≈ 40 steps per period.
    pub dt: f64,
    /// Sample rate of the time series [`simulate`] returns, Hz.
    pub series_rate: f64,
    pub limits: Limits,
}

impl Default for CarScenario {
    fn default() -> Self {
        Self {
            vehicle: Vehicle::default(),
            inerter: InerterLaw::paper(),
            friction: FrictionLaw::default(),
            road: RoadOptions::default(),
            duration: 25.0,
            warmup: 0.0,
            dt: DEFAULT_DT,
            series_rate: 100.0,
            limits: Limits::default(),
        }
    }
}

/// Default integrator step, s (see `tests/car_convergence.rs` for the evidence).
pub const DEFAULT_DT: f64 = 2e-3;

/// Longest run accepted (warmup + duration), s: bounds memory (road ≈ 32 bytes per road step).
pub const MAX_RUN_SECONDS: f64 = 4000.0;

impl CarScenario {
    /// The scenario of one Table-4 configuration on the default (literal eq. 25) road.
    pub fn for_config(config: CarConfig) -> Self {
        config.scenario(&CarScenario::default())
    }

    /// Total simulated time, s.
    pub fn run_seconds(&self) -> f64 {
        self.warmup + self.duration
    }

    pub fn validate(&self) -> Result<(), InputError> {
        self.vehicle.validate()?;
        self.inerter.validate()?;
        self.friction.validate()?;
        self.road.validate()?;
        let pos = |name: &str, v: f64, lo: f64, hi: f64| -> Result<(), InputError> {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(InputError::new(name, format!("{v} is not in [{lo}, {hi}]")))
            }
        };
        pos("duration", self.duration, 1e-3, MAX_RUN_SECONDS)?;
        pos("warmup", self.warmup, 0.0, MAX_RUN_SECONDS)?;
        pos("dt", self.dt, 1e-6, 0.02)?;
        pos("series_rate", self.series_rate, 1.0, 1e5)?;
        pos("limits.deflection", self.limits.deflection, 0.0, 1e3)?;
        pos("limits.tire_load", self.limits.tire_load, 0.0, 1e9)?;
        if self.run_seconds() > MAX_RUN_SECONDS {
            return Err(InputError::new("duration", format!("warmup + duration must not exceed {MAX_RUN_SECONDS} s")));
        }
        if self.duration < 10.0 * self.dt {
            return Err(InputError::new("duration", "must be at least 10 integrator steps"));
        }
        Ok(())
    }
}

/// RMS of the body accelerations (Table 4's rows).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rms {
    /// Body vertical (heave) acceleration, m/s².
    pub heave: f64,
    /// Pitch angular acceleration, rad/s².
    pub pitch: f64,
    /// Roll angular acceleration, rad/s².
    pub roll: f64,
}

impl Rms {
    pub fn as_array(&self) -> [f64; 3] {
        [self.heave, self.pitch, self.roll]
    }
    pub fn from_array(a: [f64; 3]) -> Self {
        Self { heave: a[0], pitch: a[1], roll: a[2] }
    }
}

/// Per-corner constraint quantities.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CornerMetrics {
    /// 3σ of the suspension deflection Z_i0 − Z_i, m.
    pub deflection_3sigma: f64,
    /// 3σ of the dynamic tire load k_t(Q_i − Z_i), N.
    pub tire_load_3sigma: f64,
    /// Fraction of the record the inerter was stuck by its friction (0 for a friction-free one).
    pub stuck_fraction: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CarMetrics {
    pub rms: Rms,
    /// Worst corner's 3σ suspension deflection, m (limit 8 cm).
    pub deflection_3sigma: f64,
    /// Worst corner's 3σ dynamic tire load, N (limit 2500 N).
    pub tire_load_3sigma: f64,
    /// Both worst-corner values within their limits.
    pub constraints_ok: bool,
    /// Corners 1–4 (front left, front right, rear left, rear right).
    pub corners: [CornerMetrics; 4],
    /// Index (0-based) of the corner with the largest deflection.
    pub worst_deflection_corner: usize,
    /// Index (0-based) of the corner with the largest tire load.
    pub worst_tire_load_corner: usize,
    /// Integrator steps taken.
    pub steps: u64,
}

impl CarMetrics {
    /// Builds the worst-corner fields and pass/fail from the corners.
    pub fn from_corners(rms: Rms, corners: [CornerMetrics; 4], limits: &Limits, steps: u64) -> Self {
        let argmax = |f: &dyn Fn(&CornerMetrics) -> f64| (0..4).max_by(|&a, &b| f(&corners[a]).total_cmp(&f(&corners[b]))).unwrap_or(0);
        let wd = argmax(&|c| c.deflection_3sigma);
        let wt = argmax(&|c| c.tire_load_3sigma);
        let d = corners[wd].deflection_3sigma;
        let t = corners[wt].tire_load_3sigma;
        Self {
            rms,
            deflection_3sigma: d,
            tire_load_3sigma: t,
            constraints_ok: d <= limits.deflection && t <= limits.tire_load,
            corners,
            worst_deflection_corner: wd,
            worst_tire_load_corner: wt,
            steps,
        }
    }
}

/// Decimated time series for plots (Figs. 9–11).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeSeries {
    /// Time from the start of the record, s.
    pub t: Vec<f64>,
    /// Body vertical acceleration, m/s².
    pub heave: Vec<f64>,
    /// Pitch angular acceleration, rad/s².
    pub pitch: Vec<f64>,
    /// Roll angular acceleration, rad/s².
    pub roll: Vec<f64>,
    /// Suspension deflection per corner, m.
    pub deflection: [Vec<f64>; 4],
    /// Dynamic tire load per corner, N.
    pub tire_load: [Vec<f64>; 4],
    /// Road displacement per wheel Q_i, m.
    pub road: [Vec<f64>; 4],
    /// Inerter stroke velocity ẏ_i = Ż_bi − Ż_i0 per corner, m/s.
    pub inerter_speed: [Vec<f64>; 4],
}

/// One-sided power spectral densities (Welch, Hann) of the full-rate record.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Psd {
    /// Hz.
    pub freq: Vec<f64>,
    /// (m/s²)²/Hz.
    pub heave: Vec<f64>,
    /// (rad/s²)²/Hz.
    pub pitch: Vec<f64>,
    /// (rad/s²)²/Hz.
    pub roll: Vec<f64>,
}

/// A run with its time series and spectra.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CarRun {
    pub metrics: CarMetrics,
    pub series: TimeSeries,
    pub psd: Psd,
}

/// What can stop a car run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CarError {
    /// A scenario or design value out of range.
    Input(InputError),
    /// The inerter model cannot be put into the car (unsupported effect, missing b).
    BadInerter(String),
    /// The integration blew up (step too large for the dynamics, or absurd parameters).
    Diverged { t: f64, message: String },
    /// The road does not fit the scenario (too short, other options).
    Road(String),
    /// A linear-only analysis was asked of a nonlinear inerter.
    NotLinear(String),
}

impl std::fmt::Display for CarError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CarError::Input(e) => write!(f, "{e}"),
            CarError::BadInerter(m) => write!(f, "inerter: {m}"),
            CarError::Diverged { t, message } => write!(f, "the car simulation diverged at t = {t:.3} s: {message}"),
            CarError::Road(m) => write!(f, "road: {m}"),
            CarError::NotLinear(m) => write!(f, "linear analysis: {m}"),
        }
    }
}

impl std::error::Error for CarError {}

impl From<InputError> for CarError {
    fn from(e: InputError) -> Self {
        CarError::Input(e)
    }
}

/// Metrics of one run: no time series, fast (the optimiser's inner call).
pub fn evaluate(sc: &CarScenario, road: &Road, design: &SuspensionDesign) -> Result<CarMetrics, CarError> {
    dynamics::run(sc, road, design, None, &mut |_| {}).map(|r| r.0)
}

/// A run with decimated time series and PSDs, for plots.
pub fn simulate(sc: &CarScenario, road: &Road, design: &SuspensionDesign) -> Result<CarRun, CarError> {
    simulate_with_progress(sc, road, design, &mut |_| {})
}

/// [`simulate`] reporting the fraction done (0..1) now and then.
pub fn simulate_with_progress(
    sc: &CarScenario,
    road: &Road,
    design: &SuspensionDesign,
    progress: &mut dyn FnMut(f64),
) -> Result<CarRun, CarError> {
    let decim = ((1.0 / (sc.series_rate * sc.dt)).round() as usize).max(1);
    let (metrics, rec) = dynamics::run(sc, road, design, Some(decim), progress)?;
    let rec = rec.expect("recorder requested");
    let fs = 1.0 / sc.dt;
    let (freq, heave) = spectral::welch_psd(&rec.full[0], fs, spectral::segment_for(rec.full[0].len(), fs));
    let (_, pitch) = spectral::welch_psd(&rec.full[1], fs, spectral::segment_for(rec.full[1].len(), fs));
    let (_, roll) = spectral::welch_psd(&rec.full[2], fs, spectral::segment_for(rec.full[2].len(), fs));
    // Plots need no more than 50 Hz (tire mode ≈ 12 Hz).
    let keep = freq.iter().take_while(|&&f| f <= 50.0).count();
    let psd =
        Psd { freq: freq[..keep].to_vec(), heave: heave[..keep].to_vec(), pitch: pitch[..keep].to_vec(), roll: roll[..keep].to_vec() };
    Ok(CarRun { metrics, series: rec.series, psd })
}

/// One configuration of Table 4 on a road made for `base`: scenario, design and metrics.
pub fn evaluate_config(base: &CarScenario, road: &Road, config: CarConfig) -> Result<CarMetrics, CarError> {
    evaluate(&config.scenario(base), road, &config.design())
}
