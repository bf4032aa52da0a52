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
}

impl Default for Scenario {
    fn default() -> Self {
        Self { v: VERSION, section: Section::Designer, geometry: Geometry::default(), bench: BenchScenario::default() }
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
        Value::Array(a) => a.iter().map(scalar_text).collect::<Vec<_>>().join(","),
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
            let elem_is_num = a.first().map(|e| e.is_number()).unwrap_or(true);
            let items: Result<Vec<Value>, String> = text
                .split(',')
                .filter(|s| !s.is_empty())
                .map(|s| {
                    if elem_is_num {
                        s.parse::<f64>()
                            .ok()
                            .and_then(serde_json::Number::from_f64)
                            .map(Value::Number)
                            .ok_or_else(|| "not a list of numbers".to_string())
                    } else {
                        Ok(Value::String(s.to_string()))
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
