//! The scenario: everything a user set, as one versioned serde struct. The URL fragment is its
//! encoding: `#v=1&section=bench&geometry.r3=0.006&bench.test=sine-12hz`, only values that
//! differ from the defaults, dotted paths into the struct, so a teacher can edit it by hand.
//! Sections added later extend this struct with `#[serde(default)]` fields; old links keep working.
use crate::bench::{BenchTest, Wave};
use crate::inerter::Geometry;
use serde::{Deserialize, Serialize};

/// Current scenario format version. Bump when a field changes meaning; keep `migrate` honest.
pub const VERSION: u32 = 1;

/// Longest fragment accepted (characters); longer ones are refused as damaged.
pub const MAX_FRAGMENT_LEN: usize = 16 * 1024;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    pub v: u32,
    /// Which section of the page is open.
    pub section: Section,
    pub geometry: Geometry,
    pub bench: BenchScenario,
    pub measure: MeasureScenario,
    pub car: CarSettings,
    pub optimize: OptimizeScenario,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            v: VERSION,
            section: Section::Designer,
            geometry: Geometry::default(),
            bench: BenchScenario::default(),
            measure: MeasureScenario::default(),
            car: CarSettings::default(),
            optimize: OptimizeScenario::default(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Section {
    Designer,
    Bench,
    Measure,
    Car,
    Optimize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BenchScenario {
    /// A protocol test name (`sine-12hz`) or `custom` (then wave/freq/amp apply).
    pub test: String,
    pub wave: Wave,
    pub freq: f64,
    pub amp: f64,
    /// Effects of the "nonlinear" model, as for `--effects`.
    pub effects: String,
    /// Show eq. 14's printed C1·ẋ² instead of C1·ẋ·|ẋ|.
    pub as_printed: bool,
}

impl Default for BenchScenario {
    fn default() -> Self {
        Self { test: "sine-0.5hz".into(), wave: Wave::Sine, freq: 0.5, amp: 0.02, effects: "paper".into(), as_printed: false }
    }
}

impl BenchScenario {
    /// The bench test this scenario names.
    pub fn bench_test(&self) -> BenchTest {
        match crate::bench::protocol::find(&self.test) {
            Some(p) => p.test,
            None => BenchTest { wave: self.wave, freq: self.freq, amp: self.amp, duration: 0.0, rate: 1000.0 },
        }
    }
}

/// Measurement section: which data and which model. User files are not in the URL, only
/// their names (so a reopened link can say what to load again).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeasureScenario {
    /// A built-in sample campaign, by name (empty: none).
    pub sample: String,
    /// The current model, as for `--effects` (empty: the paper's model).
    pub effects: String,
    /// Names of user files that were loaded when the link was made.
    pub files: Vec<String>,
    /// User-written effects, `NAME=EXPR[, p~start]` (SPEC "Custom effects"); `effects` may name them.
    pub customs: Vec<String>,
    /// How ẋ, ẍ are read from the displacement (`--derivatives`; `auto` by default).
    pub derivatives: crate::identify::DerivativeMethod,
}

/// The car's inerter (in links and JSON: `paper`, `ideal`, `identified`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InerterChoice {
    /// b, C1, C2 and f0 of the bench inerter (Table 1, eq. 14).
    Paper,
    /// b only.
    Ideal,
    /// The Measurements section's fit, when there is one.
    Identified,
}

impl InerterChoice {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Ideal => "ideal",
            Self::Identified => "identified",
        }
    }
    pub fn parse(s: &str) -> Result<Self, crate::InputError> {
        match s.trim() {
            "paper" => Ok(Self::Paper),
            "ideal" => Ok(Self::Ideal),
            "identified" => Ok(Self::Identified),
            o => Err(crate::InputError::new("car.inerter", format!("'{o}' is not one of paper, ideal, identified"))),
        }
    }
}

/// Suspension section: the design, the vehicle, the inerter and the road (SPEC "Full car").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CarSettings {
    /// Main spring k1, N/m.
    pub k1: f64,
    /// Deputy spring k2, N/m.
    pub k2: f64,
    /// Damper c, N·s/m.
    pub c: f64,
    pub vehicle: crate::car::Vehicle,
    pub inerter: InerterChoice,
    /// Vehicle speed V, m/s.
    pub speed: f64,
    /// Road gain (1 = eq. 25 literally).
    pub gain: f64,
    pub tracks: crate::car::Tracks,
    pub seed: u64,
    /// Record length, s.
    pub duration: f64,
}

impl Default for CarSettings {
    fn default() -> Self {
        let d = crate::car::SuspensionDesign::INITIAL;
        Self {
            k1: d.k1,
            k2: d.k2,
            c: d.c,
            vehicle: crate::car::Vehicle::default(),
            inerter: InerterChoice::Paper,
            speed: 20.0,
            gain: 1.0,
            tracks: crate::car::Tracks::Independent,
            seed: 1,
            duration: 25.0,
        }
    }
}

impl CarSettings {
    pub fn design(&self) -> crate::car::SuspensionDesign {
        crate::car::SuspensionDesign { k1: self.k1, k2: self.k2, c: self.c }
    }

    /// The car scenario these settings describe, with `inerter` as the car's inerter.
    pub fn car_scenario(&self, inerter: crate::car::InerterLaw) -> Result<crate::car::CarScenario, crate::InputError> {
        let mut sc = crate::car::CarScenario { inerter, vehicle: self.vehicle, duration: self.duration, ..Default::default() };
        sc.road.speed = self.speed;
        sc.road.gain = self.gain;
        sc.road.tracks = self.tracks;
        sc.road.seed = self.seed;
        sc.validate()?;
        self.design().validate()?;
        Ok(sc)
    }
}

/// Optimiser section (eqs. 21–24). The road is the Suspension section's (gain, tracks, speed,
/// duration); its seed is `seed`, as in `inerter-lab optimize --seed`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptimizeScenario {
    pub algo: crate::optimize::Algo,
    pub pop: usize,
    pub gens: usize,
    pub seed: u64,
    /// Fresh roads the best design is re-checked on.
    pub recheck: usize,
}

impl Default for OptimizeScenario {
    fn default() -> Self {
        Self { algo: crate::optimize::Algo::Qga, pop: 100, gens: 200, seed: 1, recheck: 5 }
    }
}

impl OptimizeScenario {
    pub fn settings(&self) -> Result<crate::optimize::OptimizeSettings, crate::InputError> {
        let s =
            crate::optimize::OptimizeSettings { algo: self.algo, pop: self.pop, gens: self.gens, seed: self.seed, ..Default::default() };
        s.validate()?;
        if self.recheck > 100 {
            return Err(crate::InputError::new("recheck", "at most 100 fresh roads"));
        }
        Ok(s)
    }
}

mod fragment;
mod presets;
pub use fragment::Notice;
pub use presets::{presets, Preset};

impl Scenario {
    /// Checks values a user could have typed into a link. Returns the first problem.
    pub fn validate(&self) -> Result<(), crate::InputError> {
        self.geometry.validate()?;
        self.bench.bench_test().validate()?;
        crate::effects::Model::parse(&self.bench.effects)?;
        if !self.measure.effects.is_empty() || !self.measure.customs.is_empty() {
            let list = if self.measure.effects.is_empty() { "paper" } else { &self.measure.effects };
            crate::effects::Model::parse_with(list, &self.measure.customs)?;
        }
        self.car.car_scenario(crate::car::InerterLaw::paper())?;
        self.optimize.settings()?;
        if !self.measure.sample.is_empty() && !crate::identify::samples::list().iter().any(|s| s.name == self.measure.sample) {
            return Err(crate::InputError::new("measure.sample", format!("no built-in campaign named '{}'", self.measure.sample)));
        }
        Ok(())
    }
}
