//! `inerter-lab bench`: simulate a bench test, write it in the measurement CSV format.
use super::{parse_sets, table, CliError, Report};
use inerter_lab::bench::{self, BenchTest, Noise, Wave};
use inerter_lab::effects::Model;
use inerter_lab::inerter::Geometry;
use inerter_lab::InputError;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Displacement wave form
    #[arg(long, default_value = "sine")]
    wave: String,
    /// Test frequency, Hz
    #[arg(long, allow_hyphen_values = true)]
    freq: f64,
    /// Displacement amplitude, m
    #[arg(long, allow_hyphen_values = true)]
    amp: f64,
    /// Effects of the simulated device (ids or `paper`, comma separated)
    #[arg(long, default_value = "paper")]
    effects: String,
    /// A user-written effect NAME=EXPR (SPEC "Custom effects"), simulated when --effects names
    /// it; its parameters are NAME.PARAM (set them with --set). Repeatable.
    #[arg(long = "custom", value_name = "NAME=EXPR")]
    custom: Vec<String>,
    /// Override a parameter, e.g. --set f0=350 (repeatable)
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Test length, s (default: two periods, at least 1 s)
    #[arg(long, default_value_t = 0.0)]
    duration: f64,
    /// Sample rate, Hz
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Standard deviation of force-sensor noise, N
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Standard deviation of displacement-sensor noise, m
    #[arg(long = "x-noise", default_value_t = 0.0)]
    x_noise: f64,
    /// Noise seed
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write the CSV here (default: stdout, unless --json)
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

/// `as_json`: the global `--json` flag (without it and without `--out`, the CSV goes to stdout).
pub fn run(a: Args, as_json: bool) -> Result<Report, CliError> {
    let wave: Wave = a.wave.parse()?;
    let test = BenchTest { wave, freq: a.freq, amp: a.amp, duration: a.duration, rate: a.rate };
    test.validate()?;
    for (name, v) in [("noise", a.noise), ("x-noise", a.x_noise)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(InputError::new(name, "must be zero or positive").into());
        }
    }
    let model = Model::parse_with(&a.effects, &a.custom)?;
    let derived = Geometry::default().derive()?;
    let mut params = model.prior(&derived);
    for (name, v) in parse_sets(&a.set)? {
        model.set_param(&mut params, &name, v)?;
    }
    let noise = Noise { force: a.noise, displacement: a.x_noise, seed: a.seed };
    let rec = bench::simulate(&test, &model, &params, &noise)?;
    let names = model.param_names();
    let param_text: Vec<String> = names.iter().zip(&params).map(|(n, v)| format!("{n}={v}")).collect();
    let comments = vec![
        "SYNTHETIC bench test, not a measurement: simulated by inerter-lab bench".to_string(),
        format!("test: {}, {} s at {} Hz", test.label(), test.effective_duration(), test.rate),
        format!("device effects: {}", model.ids().join(",")),
        format!("device parameters: {}", param_text.join(" ")),
        format!("noise: force sd {} N, displacement sd {} m, seed {}", a.noise, a.x_noise, a.seed),
    ];
    let amplitude = bench::half_peak_to_peak_last_period(&rec, &test);
    match &a.out {
        Some(path) => {
            let f = std::fs::File::create(path).map_err(|e| InputError::new(path.display().to_string(), e.to_string()))?;
            bench::write_csv(&rec, &comments, f)?;
        }
        None if !as_json => {
            bench::write_csv(&rec, &comments, std::io::stdout().lock())?;
            return Ok(Report { json: json!({}), table: String::new() });
        }
        None => {}
    }
    let json = inerter_lab::identify::output::to_json(&bench::BenchOutput {
        samples: rec.t.len(),
        duration: test.effective_duration(),
        rate: test.rate,
        force_amplitude: amplitude,
        peak_speed: test.peak_speed(),
        effects: model.ids().iter().map(|s| s.to_string()).collect(),
        params: names.iter().zip(&params).map(|(n, v)| (n.to_string(), *v)).collect(),
        out: a.out.as_ref().map(|p| p.display().to_string()),
    });
    let rows = vec![
        ("test".to_string(), test.label(), String::new()),
        ("samples".to_string(), rec.t.len().to_string(), String::new()),
        ("force amplitude".to_string(), format!("{amplitude:.2}"), "N".to_string()),
        ("written to".to_string(), a.out.map(|p| p.display().to_string()).unwrap_or_default(), String::new()),
    ];
    Ok(Report { json, table: table(&rows) })
}
