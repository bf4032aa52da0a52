//! `inerter-lab optimize` (SPEC): k1, k2, c by QGA, GA or DE (eqs. 21–24), evaluations on
//! rayon threads, progress on stderr; `--compare N` runs all three over N seeds.
use super::{table, CliError, Report};
use inerter_lab::car::{CarScenario, Tracks};
use inerter_lab::optimize::car_problem::{self, mean_sd, CarOptimization, CarProblem};
use inerter_lab::optimize::{run_native, Algo, Control, OptimizeSettings, Progress};
use inerter_lab::InputError;
use serde_json::{json, Value};

#[derive(clap::Args)]
pub struct Args {
    /// qga, ga or de
    #[arg(long, default_value = "qga")]
    algo: String,
    #[arg(long, default_value_t = 100)]
    pop: usize,
    #[arg(long, default_value_t = 200)]
    gens: usize,
    /// Seeds both the road and the optimiser.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long = "road-gain", default_value_t = 1.0)]
    road_gain: f64,
    #[arg(long, default_value = "independent")]
    tracks: String,
    #[arg(long, default_value_t = 25.0)]
    duration: f64,
    /// Vehicle speed V, m/s.
    #[arg(long, default_value_t = 20.0)]
    speed: f64,
    /// Fresh road seeds on which the optimum is re-checked against the initial design.
    #[arg(long, default_value_t = 5)]
    recheck: usize,
    /// Run qga, ga and de with optimiser seeds seed..seed+N on the same road (same budget).
    #[arg(long)]
    compare: Option<usize>,
    /// Evaluate on this thread only (timing comparisons).
    #[arg(long)]
    serial: bool,
    /// Do not cache repeated designs.
    #[arg(long = "no-cache")]
    no_cache: bool,
}

fn scenario(a: &Args) -> Result<CarScenario, InputError> {
    let mut sc = CarScenario::default();
    sc.duration = a.duration;
    sc.road.gain = a.road_gain;
    sc.road.seed = a.seed;
    sc.road.speed = a.speed;
    sc.road.tracks = Tracks::parse(&a.tracks)?;
    if !(a.road_gain.is_finite() && a.road_gain > 0.0) {
        return Err(InputError::new("road-gain", format!("{} must be a positive number", a.road_gain)));
    }
    sc.validate()?;
    Ok(sc)
}

fn car_err(e: inerter_lab::car::CarError) -> CliError {
    match e {
        inerter_lab::car::CarError::Input(i) => CliError::Input(i),
        other => CliError::Other(other.to_string()),
    }
}

fn progress_printer(quiet: bool) -> impl FnMut(&Progress) -> Control {
    move |p: &Progress| {
        let every = (p.generations / 20).max(1);
        if !quiet && (p.generation % every == 0 || p.generation == p.generations || p.generation == 1) {
            eprintln!(
                "{} gen {:>4}/{}  best J {:.5}{}  mean {:.4}  evals {} (+{} cached)  {:.1} s, ~{:.0} s left",
                p.algo,
                p.generation,
                p.generations,
                p.best_objective,
                if p.best_feasible { "" } else { " (infeasible)" },
                p.mean_objective,
                p.evaluations,
                p.cache_hits,
                p.elapsed_s,
                p.eta_s
            );
        }
        Control::Continue
    }
}

fn rms_json(r: &inerter_lab::car::Rms) -> Value {
    json!({"heave": r.heave, "pitch": r.pitch, "roll": r.roll})
}

/// `json`: the global `--json` flag; progress goes to stderr only without it.
pub fn run(a: Args, json: bool) -> Result<Report, CliError> {
    let algo: Algo = a.algo.parse()?;
    let sc = scenario(&a)?;
    let settings = OptimizeSettings { algo, pop: a.pop, gens: a.gens, seed: a.seed, cache: !a.no_cache, ..Default::default() };
    settings.validate()?;
    let t0 = std::time::Instant::now();
    let problem = CarProblem::new(&sc).map_err(car_err)?;
    if let Some(n) = a.compare {
        return compare(&a, &settings, &problem, n, json);
    }
    let quiet = json;
    if !quiet && !problem.baseline.constraints_ok {
        eprintln!(
            "note: the initial design violates a 3σ limit on this road (deflection {:.1} cm, tire load {:.0} N); designs are ranked by Deb's rules",
            problem.baseline.deflection_3sigma * 100.0,
            problem.baseline.tire_load_3sigma
        );
    }
    let result = run_native(&settings, &problem, !a.serial, &mut progress_printer(quiet))?;
    let s = car_problem::summarize(&problem, result, a.recheck).map_err(car_err)?;
    Ok(report(&a, &s, t0.elapsed().as_secs_f64()))
}

fn report(a: &Args, s: &CarOptimization, total: f64) -> Report {
    let pct = |x: f64, x0: f64| 100.0 * (1.0 - x / x0);
    let (m, i) = (&s.metrics, &s.initial);
    let json = json!({
        "algo": s.run.algo,
        "pop": a.pop,
        "gens": a.gens,
        "seed": a.seed,
        "best": {"k1": s.best.k1, "k2": s.best.k2, "c": s.best.c},
        "objective": s.objective,
        "feasible": s.run.feasible,
        "rms": rms_json(&m.rms),
        "deflection_3sigma": m.deflection_3sigma,
        "tire_load_3sigma": m.tire_load_3sigma,
        "constraints_ok": m.constraints_ok,
        "initial": {"rms": rms_json(&i.rms), "deflection_3sigma": i.deflection_3sigma, "tire_load_3sigma": i.tire_load_3sigma},
        "improvement_percent": {"heave": pct(m.rms.heave, i.rms.heave), "pitch": pct(m.rms.pitch, i.rms.pitch), "roll": pct(m.rms.roll, i.rms.roll)},
        "table3": {"objective": s.table3_objective, "rms": rms_json(&s.table3.rms), "constraints_ok": s.table3_feasible,
                   "deflection_3sigma": s.table3.deflection_3sigma, "tire_load_3sigma": s.table3.tire_load_3sigma},
        "recheck": s.recheck,
        "evaluations": s.run.evaluations,
        "requested": s.run.requested,
        "cache_hits": s.run.cache_hits,
        "generations": s.run.generations,
        "seconds": s.run.seconds,
        "total_seconds": total,
        "history": s.run.history,
        "mean_history": s.run.mean_history,
    });
    let f = |v: f64, d: usize| format!("{v:.d$}");
    let mut rows = vec![
        ("algorithm".into(), s.run.algo.clone(), format!("pop {} × gens {}, seed {}", a.pop, a.gens, a.seed)),
        ("k1".into(), f(s.best.k1 / 1e3, 2), "kN/m   (Table 3: 20.1)".into()),
        ("k2".into(), f(s.best.k2 / 1e3, 2), "kN/m   (Table 3: 10.2)".into()),
        ("c".into(), f(s.best.c, 0), "N·s/m  (Table 3: 607)".into()),
        ("J (eq. 24)".into(), f(s.objective, 4), format!("initial 1, Table 3 {:.4} on this road", s.table3_objective)),
        ("RMS heave".into(), f(m.rms.heave, 4), format!("m/s²    initial {:.4}, {:+.1} %", i.rms.heave, -pct(m.rms.heave, i.rms.heave))),
        ("RMS pitch".into(), f(m.rms.pitch, 4), format!("rad/s²  initial {:.4}, {:+.1} %", i.rms.pitch, -pct(m.rms.pitch, i.rms.pitch))),
        ("RMS roll".into(), f(m.rms.roll, 4), format!("rad/s²  initial {:.4}, {:+.1} %", i.rms.roll, -pct(m.rms.roll, i.rms.roll))),
        ("3σ deflection".into(), f(m.deflection_3sigma * 100.0, 2), "cm (limit 8)".into()),
        ("3σ tire load".into(), f(m.tire_load_3sigma, 0), "N (limit 2500)".into()),
        (
            "constraints".into(),
            if m.constraints_ok { "ok" } else { "VIOLATED" }.into(),
            if s.run.feasible {
                String::new()
            } else {
                "no design met both 3σ limits: Deb's rules minimised the violation, not J (try --road-gain 0.1)".into()
            },
        ),
        ("evaluations".into(), s.run.evaluations.to_string(), format!("of {} asked, {} from cache", s.run.requested, s.run.cache_hits)),
        ("seconds".into(), f(s.run.seconds, 1), format!("optimisation; {total:.1} s in all")),
    ];
    if let Some(r) = &s.recheck {
        rows.push((
            "re-check".into(),
            f(r.mean_objective, 4),
            format!(
                "mean J ± {:.4} on {} fresh roads (worst {:.4}; better than initial on {}; constraints {})",
                r.sd_objective,
                r.roads.len(),
                r.worst_objective,
                r.improved_on,
                if r.all_feasible { "ok" } else { "violated on some" }
            ),
        ));
    }
    Report { json, table: table(&rows) }
}

/// The three algorithms, optimiser seeds seed..seed+n, same road and budget.
fn compare(a: &Args, base: &OptimizeSettings, problem: &CarProblem, n: usize, quiet: bool) -> Result<Report, CliError> {
    if n == 0 || n > 1000 {
        return Err(InputError::new("compare", format!("{n} seeds: use 1..=1000")).into());
    }
    let table3 = problem.metrics(&inerter_lab::car::SuspensionDesign::TABLE3).map_err(car_err)?;
    let j3 = car_problem::objective(&table3, &problem.baseline);
    let mut algos = Vec::new();
    let mut rows = vec![(
        "algorithm".into(),
        "mean J ± sd".into(),
        format!("{n} seeds, budget {} designs each (pop {} × gens {}); Table 3 design: J = {j3:.4}", a.pop * a.gens, a.pop, a.gens),
    )];
    for algo in Algo::ALL {
        let mut js = Vec::new();
        let mut runs = Vec::new();
        for k in 0..n as u64 {
            let s = OptimizeSettings { algo, seed: a.seed + k, ..base.clone() };
            let r = run_native(&s, problem, !a.serial, &mut |_: &Progress| Control::Continue)?;
            if !quiet {
                eprintln!(
                    "{} seed {}: J {:.5}{} at k1 {:.0}, k2 {:.0}, c {:.0}; {} evals, {:.1} s",
                    algo.id(),
                    s.seed,
                    r.objective,
                    if r.feasible { "" } else { " (infeasible)" },
                    r.best_design[0],
                    r.best_design[1],
                    r.best_design[2],
                    r.evaluations,
                    r.seconds
                );
            }
            js.push(r.objective);
            runs.push(r);
        }
        let (m, sd) = mean_sd(&js);
        let feasible = runs.iter().filter(|r| r.feasible).count();
        let (viol, _) = mean_sd(&runs.iter().map(|r| r.best.violation).collect::<Vec<_>>());
        let note = if feasible == n { String::new() } else { format!("; only {feasible} of {n} feasible, mean violation {viol:.4}") };
        let evals = runs.iter().map(|r| r.evaluations as f64).sum::<f64>() / n as f64;
        let secs = runs.iter().map(|r| r.seconds).sum::<f64>() / n as f64;
        let best = js.iter().cloned().fold(f64::INFINITY, f64::min);
        let worst = js.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        rows.push((
            algo.id().into(),
            format!("{m:.5} ± {sd:.5}"),
            format!("best {best:.5}, worst {worst:.5}; {evals:.0} evaluations, {secs:.1} s per run{note}"),
        ));
        algos.push(json!({
            "algo": algo.id(),
            "objectives": js,
            "feasible_runs": feasible,
            "violations": runs.iter().map(|r| r.best.violation).collect::<Vec<_>>(),
            "mean": m,
            "sd": sd,
            "best": best,
            "worst": worst,
            "evaluations_mean": evals,
            "seconds_mean": secs,
            "designs": runs.iter().map(|r| json!({"k1": r.best_design[0], "k2": r.best_design[1], "c": r.best_design[2]})).collect::<Vec<_>>(),
            "histories": runs.iter().map(|r| r.history.clone()).collect::<Vec<_>>(),
        }));
    }
    let json = json!({
        "compare": {"seeds": (0..n as u64).map(|k| a.seed + k).collect::<Vec<_>>(), "road_seed": a.seed, "pop": a.pop, "gens": a.gens,
                    "budget": a.pop * a.gens, "table3_objective": j3, "algos": algos}
    });
    Ok(Report { json, table: table(&rows) })
}
