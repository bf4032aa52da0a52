//! The scenario: everything a user set, as one versioned serde struct. The URL fragment is its
//! encoding: `#v=1&section=bench&geometry.r3=0.006&bench.test=sine-12hz`, only values that
//! differ from the defaults, dotted paths into the struct, so a teacher can edit it by hand.
//! Sections added later extend this struct with `#[serde(default)]` fields; old links keep working.
use crate::bench::{BenchTest, Wave};
use crate::inerter::Geometry;
use serde::{Deserialize, Serialize};
use serde_json::Value;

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
    /// `paper` (b, C1, C2, f0 of the bench inerter), `ideal` (b only) or `identified` (the
    /// measurement section's fit, when there is one).
    pub inerter: String,
    /// Vehicle speed V, m/s.
    pub speed: f64,
    /// Road gain (1 = eq. 25 literally).
    pub gain: f64,
    /// `independent`, `identical` or `four`.
    pub tracks: String,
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
            inerter: "paper".into(),
            speed: 20.0,
            gain: 1.0,
            tracks: "independent".into(),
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
        sc.road.tracks = crate::car::Tracks::parse(&self.tracks)?;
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
    /// `qga`, `ga` or `de`.
    pub algo: String,
    pub pop: usize,
    pub gens: usize,
    pub seed: u64,
    /// Fresh roads the best design is re-checked on.
    pub recheck: usize,
}

impl Default for OptimizeScenario {
    fn default() -> Self {
        Self { algo: "qga".into(), pop: 100, gens: 200, seed: 1, recheck: 5 }
    }
}

impl OptimizeScenario {
    pub fn settings(&self) -> Result<crate::optimize::OptimizeSettings, crate::InputError> {
        let s = crate::optimize::OptimizeSettings { algo: self.algo.parse()?, pop: self.pop, gens: self.gens, seed: self.seed, ..Default::default() };
        s.validate()?;
        if self.recheck > 100 {
            return Err(crate::InputError::new("recheck", "at most 100 fresh roads"));
        }
        Ok(s)
    }
}

/// A one-click scenario that reproduces one of the paper's figures or tables.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Preset {
    pub name: &'static str,
    pub what: &'static str,
    pub scenario: Scenario,
}

/// The paper's figures and tables as scenarios (the page lists them as links).
pub fn presets() -> Vec<Preset> {
    let with = |f: &dyn Fn(&mut Scenario)| {
        let mut s = Scenario::default();
        f(&mut s);
        s
    };
    let calibrated = |s: &mut Scenario| {
        s.car.gain = crate::car::audit::PAPER_CALIBRATED_GAIN;
        s.car.tracks = crate::car::audit::PAPER_CALIBRATED_TRACKS.as_str().into();
    };
    vec![
        Preset { name: "Table 1", what: "the designed inerter: b, C1, C2 from the channel geometry", scenario: Scenario::default() },
        Preset {
            name: "Fig. 4",
            what: "10 mm triangle wave at 0.1 Hz: the square-wave force that gives f0",
            scenario: with(&|s| {
                s.section = Section::Bench;
                s.bench.test = "triangle-0.1hz".into();
            }),
        },
        Preset {
            name: "Fig. 6, 0.5 Hz",
            what: "force of the nonlinear model at 0.5 Hz, 20 mm",
            scenario: with(&|s| {
                s.section = Section::Bench;
                s.bench.test = "sine-0.5hz".into();
            }),
        },
        Preset {
            name: "Fig. 6, 12 Hz",
            what: "force of the nonlinear model at 12 Hz, 5 mm",
            scenario: with(&|s| {
                s.section = Section::Bench;
                s.bench.test = "sine-12hz".into();
            }),
        },
        Preset {
            name: "Eq. 14 as printed",
            what: "C1·ẋ² taken literally at 15 Hz: the lifted force record",
            scenario: with(&|s| {
                s.section = Section::Bench;
                s.bench.test = "sine-15hz".into();
                s.bench.as_printed = true;
            }),
        },
        Preset {
            name: "Mystery device",
            what: "a synthetic bench campaign with a hidden effect: find it",
            scenario: with(&|s| {
                s.section = Section::Measure;
                s.measure.sample = "mystery-a".into();
            }),
        },
        Preset {
            name: "Table 4, literal road",
            what: "the full car on eq. 25 taken literally (unit-intensity noise)",
            scenario: with(&|s| s.section = Section::Car),
        },
        Preset {
            name: "Table 4, paper-calibrated road",
            what: "the full car on eq. 25 scaled to best reproduce Table 4's linear and nonlinear columns",
            scenario: with(&|s| {
                s.section = Section::Car;
                calibrated(s);
            }),
        },
        Preset {
            name: "Table 3",
            what: "the QGA optimisation of k1, k2, c (100 × 200) on the paper-calibrated road",
            scenario: with(&|s| {
                s.section = Section::Optimize;
                calibrated(s);
            }),
        },
    ]
}

/// What went wrong reading a fragment; the page shows it and opens what it could.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Notice {
    pub message: String,
}

impl Scenario {
    /// Checks values a user could have typed into a link. Returns the first problem.
    pub fn validate(&self) -> Result<(), crate::InputError> {
        self.geometry.validate()?;
        self.bench.bench_test().validate()?;
        crate::effects::Model::parse(&self.bench.effects)?;
        if !self.measure.effects.is_empty() || !self.measure.customs.is_empty() {
            crate::effects::Model::parse_with(if self.measure.effects.is_empty() { "paper" } else { &self.measure.effects }, &self.measure.customs)?;
        }
        if !["paper", "ideal", "identified"].contains(&self.car.inerter.as_str()) {
            return Err(crate::InputError::new("car.inerter", "must be paper, ideal or identified"));
        }
        self.car.car_scenario(crate::car::InerterLaw::paper())?;
        self.optimize.settings()?;
        if !self.measure.sample.is_empty() && !crate::identify::samples::list().iter().any(|s| s.name == self.measure.sample) {
            return Err(crate::InputError::new("measure.sample", format!("no built-in campaign named '{}'", self.measure.sample)));
        }
        Ok(())
    }

    /// Encodes as a URL fragment (without `#`): only values differing from the defaults.
    pub fn to_fragment(&self) -> String {
        let cur = serde_json::to_value(self).expect("scenario serialises");
        let def = serde_json::to_value(Scenario::default()).expect("default serialises");
        let mut pairs = vec![format!("v={VERSION}")];
        flatten_diff("", &cur, &def, &mut pairs);
        pairs.join("&")
    }

    /// Decodes a fragment. Never fails: a damaged or hostile fragment gives the defaults (or
    /// as much as could be read) and notices saying what was ignored.
    pub fn from_fragment(fragment: &str) -> (Scenario, Vec<Notice>) {
        let mut notices = Vec::new();
        let frag = fragment.strip_prefix('#').unwrap_or(fragment);
        if frag.is_empty() {
            return (Scenario::default(), notices);
        }
        if frag.len() > MAX_FRAGMENT_LEN {
            notices.push(Notice {
                message: format!("The link is {} characters long (limit {MAX_FRAGMENT_LEN}); defaults opened.", frag.len()),
            });
            return (Scenario::default(), notices);
        }
        let mut value = serde_json::to_value(Scenario::default()).expect("default serialises");
        for pair in frag.split('&').filter(|p| !p.is_empty()) {
            let (k, raw) = pair.split_once('=').unwrap_or((pair, ""));
            let key = percent_decode(k);
            let text = percent_decode(raw);
            if key == "v" {
                match text.parse::<u32>() {
                    Ok(VERSION) => {}
                    Ok(other) => notices.push(Notice {
                        message: format!("The link is scenario version {other}; this lab reads version {VERSION}. Settings were read where they still mean the same."),
                    }),
                    Err(_) => notices.push(Notice { message: "The link's version is not a number; read as the current version.".into() }),
                }
                continue;
            }
            if let Err(msg) = set_path(&mut value, &key, &text) {
                notices.push(Notice { message: format!("Ignored '{}': {msg}", shorten(&key)) });
            }
        }
        let scenario: Scenario = match serde_json::from_value(value) {
            Ok(s) => s,
            Err(e) => {
                notices.push(Notice { message: format!("The link could not be read ({e}); defaults opened.") });
                return (Scenario::default(), notices);
            }
        };
        if let Err(e) = scenario.validate() {
            notices.push(Notice { message: format!("The link asks for an impossible setting ({e}); defaults opened.") });
            return (Scenario::default(), notices);
        }
        (scenario, notices)
    }
}

fn shorten(s: &str) -> String {
    let mut t: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        t.push('…');
    }
    t
}

fn flatten_diff(prefix: &str, cur: &Value, def: &Value, out: &mut Vec<String>) {
    match (cur, def) {
        (Value::Object(c), Value::Object(d)) => {
            for (k, v) in c {
                if k == "v" && prefix.is_empty() {
                    continue;
                }
                let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                flatten_diff(&path, v, d.get(k).unwrap_or(&Value::Null), out);
            }
        }
        _ if cur == def => {}
        _ => out.push(format!("{}={}", percent_encode(prefix), percent_encode(&scalar_text(cur)))),
    }
}

fn scalar_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        // A comma inside an element is escaped so the list splits back the same.
        Value::Array(a) => a.iter().map(|e| scalar_text(e).replace('%', "%25").replace(',', "%2C")).collect::<Vec<_>>().join(","),
        other => other.to_string(),
    }
}

/// Sets a dotted path in `root` to `text`, parsed as the type of the value already there.
fn set_path(root: &mut Value, path: &str, text: &str) -> Result<(), String> {
    let mut slot = root;
    for part in path.split('.') {
        slot = match slot {
            Value::Object(map) => map.get_mut(part).ok_or_else(|| "not a setting of this lab".to_string())?,
            _ => return Err("not a setting of this lab".into()),
        };
    }
    *slot = match &*slot {
        Value::Number(n) if n.is_u64() || n.is_i64() => {
            // Whole-number settings (seeds, population sizes) stay whole numbers.
            let x: u64 = text.trim().parse().map_err(|_| "not a whole number ≥ 0".to_string())?;
            Value::Number(x.into())
        }
        Value::Number(_) => {
            let x: f64 = text.trim().parse().map_err(|_| "not a number".to_string())?;
            if !x.is_finite() {
                return Err("not a finite number".into());
            }
            serde_json::Number::from_f64(x).map(Value::Number).ok_or("not a finite number")?
        }
        Value::Bool(_) => Value::Bool(match text {
            "1" | "true" | "yes" => true,
            "0" | "false" | "no" => false,
            _ => return Err("not true or false".into()),
        }),
        Value::String(_) => Value::String(text.to_string()),
        Value::Array(a) => {
            // Lists of numbers have a numeric default element; every list without one (file
            // names) is a list of text.
            let elem_is_num = a.first().map(|e| e.is_number()).unwrap_or(false);
            let items: Result<Vec<Value>, String> = text
                .split(',')
                .filter(|s| !s.is_empty())
                .map(|s| {
                    let s = percent_decode(s);
                    if elem_is_num {
                        s.parse::<f64>()
                            .ok()
                            .and_then(serde_json::Number::from_f64)
                            .map(Value::Number)
                            .ok_or_else(|| "not a list of numbers".to_string())
                    } else {
                        Ok(Value::String(s))
                    }
                })
                .collect();
            Value::Array(items?)
        }
        Value::Object(_) => return Err("is a group, give one of its fields".into()),
        Value::Null => Value::String(text.to_string()),
    };
    Ok(())
}

fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'~' | b',' => out.push(b as char),
            _ => out.push_str(&format!("%{b:02X}")),
        }
    }
    out
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = |c: u8| (c as char).to_digit(16);
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(if bytes[i] == b'+' { b' ' } else { bytes[i] });
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_encodes_to_version_only() {
        assert_eq!(Scenario::default().to_fragment(), "v=1");
        assert_eq!(Scenario::from_fragment("#v=1"), (Scenario::default(), vec![]));
    }

    #[test]
    fn edited_scenario_round_trips_and_is_human_readable() {
        let mut s = Scenario::default();
        s.section = Section::Bench;
        s.geometry.r3 = 0.004;
        s.bench.test = "sine-12hz".into();
        s.bench.effects = "paper,coulomb".into();
        s.bench.as_printed = true;
        let f = s.to_fragment();
        assert!(f.contains("geometry.r3=0.004"), "{f}");
        assert!(f.contains("section=bench"), "{f}");
        let (back, notices) = Scenario::from_fragment(&f);
        assert!(notices.is_empty(), "{notices:?}");
        assert_eq!(back, s);
    }

    #[test]
    fn hand_edited_link_works() {
        let (s, n) = Scenario::from_fragment("#v=1&geometry.r3=0.0045&section=designer");
        assert!(n.is_empty());
        assert_eq!(s.geometry.r3, 0.0045);
    }

    #[test]
    fn hostile_or_damaged_fragments_open_defaults_with_a_notice() {
        for frag in [
            "#v=1&geometry.r3=<script>alert(1)</script>",
            "#v=1&geometry.r1=0.5",             // impossible: r1 > r2
            "#v=1&section=%3Cimg%20src%3Dx%3E", // not a section
            "#v=1&geometry.r3=1e999",
            "#v=1&geometry=3",
            "#v=1&nonsense.deep.path=1",
            "#%%%%&&&==",
        ] {
            let (s, n) = Scenario::from_fragment(frag);
            assert!(!n.is_empty(), "{frag} gave no notice");
            assert!(s.validate().is_ok(), "{frag}");
            assert_eq!(s.geometry, Geometry::default(), "{frag}");
        }
        let long = format!("#v=1&{}", "a".repeat(MAX_FRAGMENT_LEN + 1));
        assert_eq!(Scenario::from_fragment(&long).0, Scenario::default());
    }

    #[test]
    fn whole_number_settings_read_from_a_link() {
        let (s, n) = Scenario::from_fragment("#v=1&optimize.pop=10&optimize.gens=5&car.seed=7&car.duration=5");
        assert!(n.is_empty(), "{n:?}");
        assert_eq!((s.optimize.pop, s.optimize.gens, s.car.seed, s.car.duration), (10, 5, 7, 5.0));
        let (_, n) = Scenario::from_fragment("#v=1&optimize.pop=2.5");
        assert!(n[0].message.contains("whole number"), "{n:?}");
    }

    #[test]
    fn presets_are_valid_and_reopen_from_their_links() {
        let p = presets();
        assert!(p.len() >= 8);
        for preset in p {
            assert!(preset.scenario.validate().is_ok(), "{}", preset.name);
            let (back, n) = Scenario::from_fragment(&preset.scenario.to_fragment());
            assert!(n.is_empty() && back == preset.scenario, "{}", preset.name);
        }
    }

    #[test]
    fn other_version_is_read_with_a_notice() {
        let (s, n) = Scenario::from_fragment("#v=0&geometry.r3=0.004");
        assert_eq!(s.geometry.r3, 0.004);
        assert_eq!(n.len(), 1);
        assert!(n[0].message.contains("version 0"));
    }

    #[test]
    fn percent_coding_round_trips() {
        for s in ["a b&c=d#%", "µ·ẋ", "paper,turbulent"] {
            assert_eq!(percent_decode(&percent_encode(s)), s);
        }
    }
}
