//! The scenario's URL fragment: `v=1&section=bench&geometry.r3=0.006`, only values that
//! differ from the defaults, dotted paths into the struct, percent-encoded (the
//! `percent-encoding` crate) so any text survives the round trip.
use super::{Scenario, MAX_FRAGMENT_LEN, VERSION};
use percent_encoding::{percent_decode_str, utf8_percent_encode, AsciiSet, NON_ALPHANUMERIC};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// What went wrong reading a fragment; the page shows it and opens what it could.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Notice {
    pub message: String,
}

impl Scenario {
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
                    // Elements were escaped once more (only % and ,) inside the decoded value:
                    // undo that alone, so a '+' in an element (a custom effect) stays a '+'.
                    let s = percent_decode_str(s).decode_utf8_lossy().into_owned();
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

/// Kept as typed: letters, digits and `- _ . ~ ,` (commas separate list items).
const KEEP: &AsciiSet = &NON_ALPHANUMERIC.remove(b'-').remove(b'_').remove(b'.').remove(b'~').remove(b',');

fn percent_encode(s: &str) -> String {
    utf8_percent_encode(s, KEEP).to_string()
}

/// Decodes %XX; a `+` typed by hand is a space (the encoder writes `+` as %2B).
fn percent_decode(s: &str) -> String {
    percent_decode_str(&s.replace('+', " ")).decode_utf8_lossy().into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inerter::Geometry;
    use crate::scenario::Section;

    #[test]
    fn default_encodes_to_version_only() {
        assert_eq!(Scenario::default().to_fragment(), "v=1");
        assert_eq!(Scenario::from_fragment("#v=1"), (Scenario::default(), vec![]));
    }

    #[test]
    fn custom_effects_round_trip_with_their_operators_and_commas() {
        let mut s = Scenario::default();
        s.measure.effects = "paper,gas".into();
        s.measure.customs = vec!["gas=k*x+k3*x^3, k3~1e7".into(), "hum=hs*sin(314.159*t)+hc*cos(314.159*t)".into()];
        let f = s.to_fragment();
        let (back, notices) = Scenario::from_fragment(&f);
        assert!(notices.is_empty(), "{notices:?} for {f}");
        assert_eq!(back.measure.customs, s.measure.customs, "{f}");
    }

    #[test]
    fn the_derivative_method_round_trips_and_a_bad_one_is_a_notice() {
        let mut s = Scenario::default();
        s.measure.derivatives = crate::identify::DerivativeMethod::Butterworth(40.0);
        let f = s.to_fragment();
        assert!(f.contains("measure.derivatives=butterworth%3A40"), "{f}");
        let (back, notices) = Scenario::from_fragment(&f);
        assert!(notices.is_empty(), "{notices:?} for {f}");
        assert_eq!(back.measure.derivatives, s.measure.derivatives);
        assert!(!Scenario::default().to_fragment().contains("derivatives"), "auto is the default: not in the link");
        let (bad, notices) = Scenario::from_fragment("v=1&measure.derivatives=butterworth%3A-3");
        assert_eq!(bad.measure.derivatives, crate::identify::DerivativeMethod::Auto);
        assert!(!notices.is_empty(), "a bad method is said");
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
