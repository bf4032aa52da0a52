//! The paper's figures and tables as one-click scenarios.
use super::{Scenario, Section};
use serde::Serialize;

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
        s.car.tracks = crate::car::audit::PAPER_CALIBRATED_TRACKS;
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
