//! `inerter-lab car` (SPEC). Owned by the full-car work.
use super::{table, CliError, Report};
use inerter_lab::car::{self, audit, CarConfig, CarError, CarScenario, Road, SuspensionDesign, Tracks, CORNERS};
use inerter_lab::InputError;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// linear (ideal inerter), nonlinear (paper's law) or optimized (Table 3 k1, k2, c)
    #[arg(long, default_value = "nonlinear")]
    config: String,
    /// Main spring stiffness k1, N/m
    #[arg(long, allow_hyphen_values = true)]
    k1: Option<f64>,
    /// Deputy spring stiffness k2, N/m
    #[arg(long, allow_hyphen_values = true)]
    k2: Option<f64>,
    /// Damper coefficient c, N·s/m
    #[arg(long, allow_hyphen_values = true)]
    c: Option<f64>,
    /// Vehicle speed V, m/s
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true)]
    speed: f64,
    /// Length of the record, s
    #[arg(long, default_value_t = 25.0, allow_hyphen_values = true)]
    duration: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Multiplies eq. 25's road (default 1 = literal; see --calibrated)
    #[arg(long = "road-gain", allow_hyphen_values = true)]
    road_gain: Option<f64>,
    /// independent, identical or four
    #[arg(long)]
    tracks: Option<String>,
    /// Use the "paper-calibrated" road (gain and tracks that best reproduce Table 4)
    #[arg(long)]
    calibrated: bool,
    /// Integrator step, s
    #[arg(long, allow_hyphen_values = true)]
    dt: Option<f64>,
    /// Simulated time before the record starts, s
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    warmup: f64,
    /// Paper audit: Table 4 beside the lab for all three configs over --seeds seeds
    #[arg(long)]
    audit: bool,
    /// With --audit: also search the road gain and tracks that best reproduce Table 4
    #[arg(long)]
    calibrate: bool,
    /// Number of seeds for --audit (seed, seed+1, …)
    #[arg(long, default_value_t = 8)]
    seeds: u64,
}

fn car_err(e: CarError) -> CliError {
    match e {
        CarError::Input(i) => CliError::Input(i),
        CarError::BadInerter(m) => CliError::Input(InputError::new("inerter", m)),
        other => CliError::Other(other.to_string()),
    }
}

fn scenario(a: &Args) -> Result<(CarScenario, CarConfig, SuspensionDesign), CliError> {
    let config = CarConfig::parse(&a.config)?;
    let mut sc = CarScenario::for_config(config);
    sc.road.speed = a.speed;
    sc.road.seed = a.seed;
    sc.duration = a.duration;
    sc.warmup = a.warmup;
    if let Some(dt) = a.dt {
        sc.dt = dt;
    }
    if a.calibrated {
        if a.road_gain.is_some() || a.tracks.is_some() {
            return Err(InputError::new("calibrated", "sets the road gain and tracks; do not combine with --road-gain or --tracks").into());
        }
        sc.road = audit::paper_calibrated(sc.road);
    }
    if let Some(g) = a.road_gain {
        sc.road.gain = g;
    }
    if let Some(t) = &a.tracks {
        sc.road.tracks = Tracks::parse(t)?;
    }
    let mut d = config.design();
    if let Some(v) = a.k1 {
        d.k1 = v;
    }
    if let Some(v) = a.k2 {
        d.k2 = v;
    }
    if let Some(v) = a.c {
        d.c = v;
    }
    d.validate()?;
    sc.validate()?;
    Ok((sc, config, d))
}

pub fn run(a: Args) -> Result<Report, CliError> {
    let (sc, config, d) = scenario(&a)?;
    if a.audit {
        return run_audit(&a, &sc);
    }
    let road = Road::generate(&sc);
    let m = car::evaluate(&sc, &road, &d).map_err(car_err)?;
    let paper = audit::TABLE4.map(|row| row[CarConfig::ALL.iter().position(|c| *c == config).unwrap_or(1)]);
    let json = json!({
        "config": config,
        "design": d,
        "inerter": sc.inerter,
        "friction": sc.friction,
        "road": sc.road,
        "duration": sc.duration,
        "dt": sc.dt,
        "rms": m.rms,
        "deflection_3sigma": m.deflection_3sigma,
        "tire_load_3sigma": m.tire_load_3sigma,
        "constraints_ok": m.constraints_ok,
        "limits": sc.limits,
        "worst_deflection_corner": CORNERS[m.worst_deflection_corner],
        "worst_tire_load_corner": CORNERS[m.worst_tire_load_corner],
        "corners": m.corners.iter().enumerate().map(|(i, c)| json!({
            "corner": CORNERS[i], "deflection_3sigma": c.deflection_3sigma,
            "tire_load_3sigma": c.tire_load_3sigma, "stuck_fraction": c.stuck_fraction})).collect::<Vec<_>>(),
        "paper_table4": {"heave": paper[0], "pitch": paper[1], "roll": paper[2]},
        "steps": m.steps,
    });
    let r = |n: &str, v: String, u: &str| (n.to_string(), v, u.to_string());
    let mut rows = vec![
        r("config", config.as_str().into(), ""),
        r("k1, k2, c", format!("{:.0}, {:.0}, {:.0}", d.k1, d.k2, d.c), "N/m, N/m, N·s/m"),
        r("road gain, tracks", format!("{}, {}", sc.road.gain, sc.road.tracks.as_str()), ""),
        r("RMS vertical body acceleration", format!("{:.4}", m.rms.heave), &format!("m/s²   (paper {:.4})", paper[0])),
        r("RMS pitch angular acceleration", format!("{:.4}", m.rms.pitch), &format!("rad/s² (paper {:.4})", paper[1])),
        r("RMS roll angular acceleration", format!("{:.4}", m.rms.roll), &format!("rad/s² (paper {:.4})", paper[2])),
    ];
    for (i, c) in m.corners.iter().enumerate() {
        rows.push(r(
            &format!("{}: 3σ deflection / tire load", CORNERS[i]),
            format!("{:.4} / {:.0}", c.deflection_3sigma, c.tire_load_3sigma),
            &format!("m / N   (stuck {:.0} %)", 100.0 * c.stuck_fraction),
        ));
    }
    rows.push(r(
        "worst 3σ deflection",
        format!("{:.4}", m.deflection_3sigma),
        &format!("m ({}; limit {})", CORNERS[m.worst_deflection_corner], sc.limits.deflection),
    ));
    rows.push(r(
        "worst 3σ tire load",
        format!("{:.0}", m.tire_load_3sigma),
        &format!("N ({}; limit {})", CORNERS[m.worst_tire_load_corner], sc.limits.tire_load),
    ));
    rows.push(r("constraints", if m.constraints_ok { "pass" } else { "FAIL" }.into(), ""));
    Ok(Report { json, table: table(&rows) })
}

fn run_audit(a: &Args, sc: &CarScenario) -> Result<Report, CliError> {
    if a.seeds == 0 || a.seeds > 1000 {
        return Err(InputError::new("seeds", "must be in 1..=1000").into());
    }
    let seeds: Vec<u64> = (0..a.seeds).map(|k| a.seed + k).collect();
    let calibration = if a.calibrate { Some(audit::calibrate_paper_road(sc, &seeds, &mut |_| {}).map_err(car_err)?) } else { None };
    let mut audits = vec![("as given", audit::paper_audit(sc, &seeds, &mut |_| {}).map_err(car_err)?)];
    let cal_road = match &calibration {
        Some(c) => car::RoadOptions { gain: c.gain, tracks: c.tracks, ..sc.road },
        None => audit::paper_calibrated(sc.road),
    };
    if cal_road != sc.road {
        let csc = CarScenario { road: cal_road, ..sc.clone() };
        audits.push(("paper-calibrated", audit::paper_audit(&csc, &seeds, &mut |_| {}).map_err(car_err)?));
    }
    let mut t = String::new();
    for (label, au) in &audits {
        t.push_str(&format!(
            "== road {label}: gain {:.4}, tracks {}, {} seeds × {} s; fit error (linear+nonlinear) {:.1} %\n",
            au.road.gain,
            au.road.tracks.as_str(),
            au.seeds.len(),
            au.duration,
            au.fit_error_pct
        ));
        t.push_str(&format!("{:<28} {:>26} {:>26} {:>26}\n", "", "linear", "nonlinear", "optimized"));
        for row in &au.rows {
            let cell = |c: &audit::AuditCell| format!("{:.4}±{:.4} ({:+.1}% vs {:.4})", c.lab.mean, c.lab.std, c.deviation_pct, c.paper);
            t.push_str(&format!(
                "{:<28} {:>26} {:>26} {:>26}\n",
                row.quantity,
                cell(&row.cells[0]),
                cell(&row.cells[1]),
                cell(&row.cells[2])
            ));
        }
        for c in &au.constraints {
            t.push_str(&format!(
                "{:<10} 3σ deflection {:.4}±{:.4} m, 3σ tire load {:.0}±{:.0} N, limits met on {:.0} % of seeds, inerter stuck {:.0} % of the time\n",
                c.config.as_str(),
                c.deflection_3sigma.mean,
                c.deflection_3sigma.std,
                c.tire_load_3sigma.mean,
                c.tire_load_3sigma.std,
                100.0 * c.constraints_ok_fraction,
                100.0 * c.stuck_fraction.mean
            ));
        }
        for c in &au.claims {
            t.push_str(&format!(
                "claim: {:<62} lab {:+6.1} ± {:4.1} %  direction {}  size {}\n",
                c.text,
                c.lab_pct.mean,
                c.lab_pct.std,
                if c.direction_reproduced { "yes" } else { "no" },
                if c.size_reproduced { "yes" } else { "no" }
            ));
        }
    }
    if let Some(c) = &calibration {
        t.push_str(&format!("calibration: best gain {:.4}, tracks {}, fit error {:.1} %\n", c.gain, c.tracks.as_str(), c.fit_error_pct));
        for f in &c.by_tracks {
            match (f.gain, f.fit_error_pct, f.linear_only_gain) {
                (Some(g), Some(e), Some(l)) => t.push_str(&format!(
                    "  {:<12} gain {:.4}  fit error {:.1} %  (linear column alone: gain {:.4})\n",
                    f.tracks.as_str(),
                    g,
                    e,
                    l
                )),
                _ => t.push_str(&format!("  {:<12} cannot reproduce all three rows (no roll)\n", f.tracks.as_str())),
            }
        }
    }
    let json = json!({
        "audits": audits.iter().map(|(l, a)| json!({"label": l, "audit": a})).collect::<Vec<_>>(),
        "calibration": calibration,
        "preset": {"gain": audit::PAPER_CALIBRATED_GAIN, "tracks": audit::PAPER_CALIBRATED_TRACKS},
    });
    Ok(Report { json, table: t })
}
