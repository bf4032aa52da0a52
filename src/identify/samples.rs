//! Built-in sample campaigns ("mystery devices"), all SYNTHETIC: the paper's protocol
//! (`bench::paper_protocol()`, Section 2.3) run on the bench simulator with the Table 1 device
//! plus one hidden effect (or none), with seeded sensor noise. Nothing here is a measurement.
use super::{Campaign, Measurement};
use crate::bench::{self, BenchTest, Noise};
use crate::effects::{self, Model};
use crate::inerter::Geometry;
use serde::{Deserialize, Serialize};

/// Sensor noise of the samples: force sd, N; displacement sd, m.
pub const FORCE_NOISE: f64 = 5.0;
pub const DISPLACEMENT_NOISE: f64 = 1e-6;

/// What a sample campaign is and how it was made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleInfo {
    /// Stable name (URLs, `inerter-lab campaign NAME`).
    pub name: String,
    pub title: String,
    /// Always true: these are simulated.
    pub synthetic: bool,
    /// How it was made, without giving the answer away.
    pub how_made: String,
    /// The hidden effect and its parameters (for the page's "reveal" and for checks).
    pub hidden_effect: Option<String>,
    pub hidden_params: Vec<(String, f64)>,
    pub answer: String,
    pub tests: usize,
    pub samples: usize,
}

struct Recipe {
    name: &'static str,
    hidden: Option<&'static str>,
    params: &'static [(&'static str, f64)],
    note: &'static str,
    seed: u64,
}

const RECIPES: &[Recipe] = &[
    Recipe {
        name: "mystery-a",
        hidden: Some(effects::stribeck::ID),
        params: &[("fs", 650.0), ("vs", 0.004)],
        note: "seals that stick",
        seed: 11,
    },
    Recipe { name: "mystery-b", hidden: None, params: &[], note: "exactly the paper's model (eq. 14, Table 1, f0 = 400 N)", seed: 12 },
    Recipe {
        name: "mystery-c",
        hidden: Some(effects::series_stiffness::ID),
        params: &[("ks", 3.0e7), ("cs", 2.0e4)],
        note: "a compliant mount",
        seed: 13,
    },
    Recipe {
        name: "mystery-d",
        hidden: Some(effects::turbulent::ID),
        params: &[("re_c", 2000.0), ("k_tu", 0.6)],
        note: "turbulent channel flow",
        seed: 14,
    },
    Recipe { name: "mystery-e", hidden: Some(effects::delay::ID), params: &[("tau", 4e-4)], note: "a skewed force channel", seed: 15 },
    Recipe {
        name: "mystery-f",
        hidden: Some(effects::thermal::ID),
        params: &[("beta", 0.3), ("tau_th", 300.0)],
        note: "an oil that thins fast as it heats (β exaggerated ~10× so it shows in short tests)",
        seed: 16,
    },
    Recipe {
        name: "mystery-g",
        hidden: Some(effects::backlash::ID),
        params: &[("delta", 3e-4), ("k_bl", 1e8), ("zeta_bl", 0.3)],
        note: "a loose rod end",
        seed: 17,
    },
    Recipe {
        name: "mystery-h",
        hidden: Some(effects::dean::ID),
        params: &[("k_de", 0.5)],
        note: "curved-channel secondary flow",
        seed: 18,
    },
];

/// Device model and parameters of a recipe (Table 1 prior + the hidden effect).
pub fn device(hidden: Option<&str>, set: &[(&str, f64)]) -> (Model, Vec<f64>) {
    let mut ids: Vec<&str> = crate::effects::PAPER.to_vec();
    if let Some(h) = hidden {
        ids.push(h);
    }
    let m = Model::from_ids(&ids);
    let mut p = m.prior(&Geometry::default().derive().expect("Table 1"));
    for (n, v) in set {
        m.set_param(&mut p, n, *v).expect("recipe parameter");
    }
    (m, p)
}

/// Simulates a campaign: `tests` (name, bench test) on the device with `hidden`, seeded noise.
pub fn simulate_campaign(
    tests: &[(String, BenchTest)],
    hidden: Option<&str>,
    set: &[(&str, f64)],
    noise: (f64, f64),
    seed: u64,
) -> Vec<(String, Measurement, Vec<String>)> {
    let (model, p) = device(hidden, set);
    let names = model.param_names();
    let ptext: Vec<String> = names.iter().zip(&p).map(|(n, v)| format!("{n}={v}")).collect();
    tests
        .iter()
        .enumerate()
        .map(|(i, (name, test))| {
            let nz = Noise { force: noise.0, displacement: noise.1, seed: seed * 1000 + i as u64 };
            let rec = bench::simulate(test, &model, &p, &nz).expect("valid protocol test");
            let file = format!("{name}.csv");
            let comments = vec![
                "SYNTHETIC bench test, not a measurement: simulated by inerter-lab's bench simulator".to_string(),
                format!("test: {}, {} s at {} Hz", test.label(), test.effective_duration(), test.rate),
                format!("device effects: {}", model.ids().join(",")),
                format!("device parameters: {}", ptext.join(" ")),
                format!("noise: force sd {} N, displacement sd {} m, seed {}", noise.0, noise.1, nz.seed),
            ];
            let m = Measurement::from_arrays(&file, rec.t, rec.x, rec.force).expect("simulated record is valid");
            (file, Measurement { comments: comments.clone(), ..m }, comments)
        })
        .collect()
}

fn protocol() -> Vec<(String, BenchTest)> {
    bench::paper_protocol().into_iter().map(|p| (p.name.to_string(), p.test)).collect()
}

fn info(r: &Recipe) -> SampleInfo {
    let tests = protocol();
    let samples = tests.iter().map(|(_, t)| t.samples()).sum();
    let answer = match r.hidden {
        Some(h) => {
            let ps: Vec<String> = r.params.iter().map(|(n, v)| format!("{n} = {v}")).collect();
            format!("hidden effect: {h} ({}; {})", r.note, ps.join(", "))
        }
        None => format!("no hidden effect: {}", r.note),
    };
    SampleInfo {
        name: r.name.to_string(),
        title: format!("Mystery device {} (synthetic)", r.name.trim_start_matches("mystery-").to_uppercase()),
        synthetic: true,
        how_made: format!(
            "SYNTHETIC: the paper's bench protocol (triangle 0.1 Hz, sines 0.1–15 Hz, Section 2.3) simulated by the lab's bench \
             simulator on the Table 1 inerter (eq. 14, f0 = 400 N) with possibly one extra effect, force noise {FORCE_NOISE} N sd, \
             displacement noise {} µm sd, seed {}. Diagnose it, then reveal the answer.",
            DISPLACEMENT_NOISE * 1e6,
            r.seed
        ),
        hidden_effect: r.hidden.map(str::to_string),
        hidden_params: r.params.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        answer,
        tests: tests.len(),
        samples,
    }
}

/// The built-in sample campaigns.
pub fn list() -> Vec<SampleInfo> {
    RECIPES.iter().map(info).collect()
}

/// (file name, CSV text) of each test of sample `name`, in the measurement format.
pub fn files(name: &str) -> Option<Vec<(String, String)>> {
    let r = RECIPES.iter().find(|r| r.name == name)?;
    let sim = simulate_campaign(&protocol(), r.hidden, r.params, (FORCE_NOISE, DISPLACEMENT_NOISE), r.seed);
    let about = info(r);
    Some(
        sim.into_iter()
            .map(|(file, m, mut comments)| {
                comments.push(about.answer.clone());
                let rec = bench::BenchRecord { t: m.t, x: m.x, force: m.force, ..Default::default() };
                let mut buf = Vec::new();
                bench::write_csv(&rec, &comments, &mut buf).expect("write to memory");
                (file, String::from_utf8(buf).expect("utf-8"))
            })
            .collect(),
    )
}

/// Sample `name` as a campaign (parsed from its CSV text, exactly as a user would load it).
pub fn campaign(name: &str) -> Option<Campaign> {
    let files = files(name)?;
    Some(Campaign::new(files.iter().map(|(f, text)| super::parse_measurement(f, text).expect("sample parses")).collect()))
}

/// A campaign for tests and benchmarks: the paper protocol's tests at `rate` Hz with durations
/// scaled by `duration_scale`, device with `hidden`.
pub fn custom(hidden: Option<&str>, set: &[(&str, f64)], rate: f64, duration_scale: f64, noise: (f64, f64), seed: u64) -> Campaign {
    let tests: Vec<(String, BenchTest)> =
        protocol().into_iter().map(|(n, t)| (n, BenchTest { rate, duration: t.effective_duration() * duration_scale, ..t })).collect();
    Campaign::new(simulate_campaign(&tests, hidden, set, noise, seed).into_iter().map(|(_, m, _)| m).collect())
}
