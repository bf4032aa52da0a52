//! Optimiser section (eqs. 21–24): the library's ask/tell [`Runner`] on the page thread (it only
//! proposes designs and keeps the cache), evaluations spread over a pool of Web Workers, one
//! per core. Evaluations are pure functions of the design, so the result equals the native
//! CLI's for the same seed wherever wasm and native arithmetic agree.
use super::{dom, scenario_changed, with_app};
use crate::optimize::{car_problem, Evaluation, OptResult, Progress, Runner};
use crate::plot::Chart;
use crate::scenario::{CarSettings, OptimizeScenario};
use crate::web::plot::{self, Series};
use crate::web::protocol::{IdentifiedInerter, Request, Response};
use crate::InputError;
use std::cell::RefCell;
use std::collections::VecDeque;

/// Chunks per pool worker and generation. The designs' costs differ (stick–slip switching, a
/// diverging design stops early): with one fixed half per worker, one of two workers idled up
/// to 90 ms of a 230 ms generation (paper-size QGA, Chromium, 2026-12-20). Small chunks handed
/// out as the workers answer balance the load, as rayon's work stealing does natively. The
/// last chunk of a generation leaves the other worker idle for about half a chunk: 16 chunks
/// (about 3 designs, 12 ms) instead of 6 (8 designs, 32 ms) cut that from about 9 % to 3 % of a
/// 180-ms generation. Alternating runs could not show it through this VM's spread (6: 38.9,
/// 36.5, 37.9, 31.7 s; 16: 34.9, 28.7, 36.9, 36.8, 32.8, 40.0 s; the CLI 31.1 and 18.2 s in
/// between, 2026-12-20).
const CHUNKS_PER_WORKER: usize = 16;
/// Chunks kept posted to each worker, so that it starts the next while the page handles its
/// answer.
const IN_FLIGHT: usize = 2;
/// The convergence plot is redrawn at most this often (ms) while a run goes on: the page's
/// thread shares the cores with the pool.
const REDRAW_MS: f64 = 250.0;

/// One optimisation in progress.
struct Job {
    run: u32,
    runner: Runner,
    settings: CarSettings,
    identified: Option<IdentifiedInerter>,
    recheck: usize,
    started_ms: f64,
    /// When the convergence plot was last drawn.
    drawn_ms: f64,
    /// Chunks of the generation not yet posted: (slot, designs).
    queue: VecDeque<(usize, Vec<Vec<f64>>)>,
    /// Slots of the generation being evaluated, one per chunk.
    slots: Vec<Option<Vec<Evaluation>>>,
    /// (best J, mean J, best is within the limits) per generation.
    history: Vec<(f64, f64, bool)>,
}

#[derive(Default)]
struct Pool {
    workers: Vec<super::workers::WorkerHandle>,
    job: Option<Job>,
    next_run: u32,
}

thread_local! {
    static POOL: RefCell<Pool> = RefCell::new(Pool::default());
}

fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map(|p| p.now()).unwrap_or(0.0)
}

fn pool_size() -> usize {
    let n = web_sys::window().map(|w| w.navigator().hardware_concurrency()).unwrap_or(2.0);
    (n as usize).clamp(1, 8)
}

fn ensure_pool() {
    let have = POOL.with(|p| p.borrow().workers.len());
    let want = pool_size();
    for member in have..want {
        let on_response = move |resp: Response| match resp {
            Response::Evaluations { id, run, evals } => on_evaluations(member, run, id as usize, evals),
            Response::Error { error, .. } => fail(&error),
            _ => {}
        };
        let on_error = || {
            fail(&InputError::new("optimize", "an evaluation worker stopped; the pool was restarted, run again"));
            POOL.with(|p| {
                for w in p.borrow_mut().workers.drain(..) {
                    w.terminate();
                }
            });
        };
        match super::workers::WorkerHandle::spawn(on_response, on_error) {
            Ok(w) => POOL.with(|p| p.borrow_mut().workers.push(w)),
            Err(_) => {
                dom::set_text("optimize-status", "Could not start the evaluation workers.");
                return;
            }
        }
    }
    dom::set_text("optimize-workers", &format!("{want}"));
}

/// Posts each request to its pool worker.
fn post_all(requests: Vec<(usize, Request)>) {
    for (i, req) in requests {
        if let Some(w) = POOL.with(|p| p.borrow().workers.get(i).cloned()) {
            w.post(&req);
        }
    }
}

impl Job {
    /// The next queued chunk as a request for pool worker `member`.
    fn next_request(&mut self, member: usize) -> Option<(usize, Request)> {
        let (slot, xs) = self.queue.pop_front()?;
        let (run, settings, identified) = (self.run, self.settings.clone(), self.identified.clone());
        Some((member, Request::Evaluate { id: slot as u32, run, settings, identified, xs }))
    }
}

pub fn bind() {
    for id in ["optimize-algo", "optimize-pop", "optimize-gens", "optimize-seed", "optimize-recheck"] {
        dom::on(id, "change", |_| {
            if let Err(e) = read_inputs().map(|s| with_app(|app| app.scenario.optimize = s)) {
                dom::set_text("optimize-status", &format!("Not accepted: {e}"));
            } else {
                dom::set_text("optimize-status", "");
                scenario_changed();
            }
        });
    }
    dom::on("optimize-run", "click", |_| start());
    dom::on("optimize-cancel", "click", |_| cancel());
    dom::on("optimize-send", "click", |_| {
        let best = with_app(|app| app.optimize_best);
        if let Some(d) = best {
            super::car::design(d);
            with_app(|app| app.scenario.section = crate::scenario::Section::Car);
            super::show_section();
            scenario_changed();
            super::car::run();
        }
    });
    dom::on("optimize-export-png", "click", |_| super::export::canvas_png("optimize-plot", "inerter-convergence.png"));
    dom::on("optimize-export-csv", "click", |_| {
        if let Some(r) = with_app(|app| app.optimize_history.clone()) {
            let g: Vec<f64> = (1..=r.0.len()).map(|i| i as f64).collect();
            let csv = super::export::columns_csv(&["generation", "best_objective", "mean_objective"], &[&g, &r.0, &r.1]);
            super::export::text_file(&format!("# inerter-lab optimisation history (eq. 24)\n{csv}"), "text/csv", "inerter-convergence.csv");
        }
    });
    dom::on("optimize-paper-size", "click", |_| {
        with_app(|app| {
            app.scenario.optimize.pop = 100;
            app.scenario.optimize.gens = 200;
        });
        load();
        scenario_changed();
    });
}

pub fn load() {
    let s = with_app(|app| app.scenario.optimize.clone());
    dom::set_value("optimize-algo", s.algo.id());
    dom::set_value("optimize-pop", &s.pop.to_string());
    dom::set_value("optimize-gens", &s.gens.to_string());
    dom::set_value("optimize-seed", &s.seed.to_string());
    dom::set_value("optimize-recheck", &s.recheck.to_string());
}

fn read_inputs() -> Result<OptimizeScenario, InputError> {
    let int = |id: &str, name: &str| -> Result<usize, InputError> {
        let t = dom::input_value(id);
        t.trim().parse::<usize>().map_err(|_| InputError::new(name, format!("'{t}' is not a whole number")))
    };
    let s = OptimizeScenario {
        algo: dom::input_value("optimize-algo").parse()?,
        pop: int("optimize-pop", "pop")?,
        gens: int("optimize-gens", "gens")?,
        seed: int("optimize-seed", "seed")? as u64,
        recheck: int("optimize-recheck", "recheck")?,
    };
    s.settings()?;
    Ok(s)
}

fn start() {
    if POOL.with(|p| p.borrow().job.is_some()) {
        return;
    }
    let opt = match read_inputs() {
        Ok(s) => s,
        Err(e) => return dom::set_text("optimize-status", &format!("Not run: {e}")),
    };
    let (mut settings, identified) = with_app(|app| {
        app.scenario.optimize = opt.clone();
        let id = app.measure.report.as_ref().map(IdentifiedInerter::from_fit);
        (app.scenario.car.clone(), id)
    });
    scenario_changed();
    // One seed for road and optimiser, as `inerter-lab optimize --seed`.
    settings.seed = opt.seed;
    if let Err(e) = settings.car_scenario(crate::car::InerterLaw::paper()) {
        return dom::set_text("optimize-status", &format!("Not run: {e}"));
    }
    let runner = match opt.settings().and_then(|s| s.runner(&car_problem::bounds())) {
        Ok(r) => r,
        Err(e) => return dom::set_text("optimize-status", &format!("Not run: {e}")),
    };
    ensure_pool();
    let run = POOL.with(|p| {
        let mut p = p.borrow_mut();
        p.next_run += 1;
        let run = p.next_run;
        p.job = Some(Job {
            run,
            runner,
            settings,
            identified,
            recheck: opt.recheck,
            started_ms: now_ms(),
            drawn_ms: f64::NEG_INFINITY,
            queue: VecDeque::new(),
            slots: Vec::new(),
            history: Vec::new(),
        });
        run
    });
    dom::set_attr("optimize-progress", "value", "0");
    dom::set_attr("optimize-progress", "data-generation", "0");
    dom::set_hidden("optimize-cancel", false);
    dom::set_hidden("optimize-result", true);
    dom::set_text("optimize-status", &format!("Run {run}: starting {} evaluation workers…", pool_size()));
    next_generation();
}

/// Asks the runner for the next generation, cuts it into chunks and posts the first
/// [`IN_FLIGHT`] to each pool worker; finishes when done.
fn next_generation() {
    let dispatch = POOL.with(|p| {
        let mut p = p.borrow_mut();
        let n = p.workers.len().max(1);
        let job = p.job.as_mut()?;
        let xs = job.runner.ask()?;
        let chunk = xs.len().div_ceil(n * CHUNKS_PER_WORKER).max(1);
        job.queue = xs.chunks(chunk).map(|c| c.to_vec()).enumerate().collect();
        job.slots = vec![None; job.queue.len()];
        let mut requests = Vec::new();
        for _ in 0..IN_FLIGHT {
            requests.extend((0..n).filter_map(|member| job.next_request(member)));
        }
        Some(requests)
    });
    match dispatch {
        None => finish(),
        // Every design cached: tell an empty generation.
        Some(requests) if requests.is_empty() => tell(Vec::new()),
        Some(requests) => post_all(requests),
    }
}

/// Pool worker `member` answered chunk `slot`: post it the next chunk; tell the runner when
/// the generation is complete.
fn on_evaluations(member: usize, run: u32, slot: usize, evals: Vec<Evaluation>) {
    let step = POOL.with(|p| {
        let mut p = p.borrow_mut();
        let job = p.job.as_mut().filter(|j| j.run == run)?;
        *job.slots.get_mut(slot)? = Some(evals);
        let next = job.next_request(member);
        let complete = job.slots.iter().all(|s| s.is_some());
        Some((next, complete.then(|| job.slots.drain(..).flatten().flatten().collect::<Vec<_>>())))
    });
    if let Some((next, complete)) = step {
        post_all(next.into_iter().collect());
        if let Some(all) = complete {
            tell(all);
        }
    }
}

fn tell(evals: Vec<Evaluation>) {
    let progress = POOL.with(|p| {
        let mut p = p.borrow_mut();
        let job = p.job.as_mut()?;
        let elapsed = (now_ms() - job.started_ms) / 1000.0;
        let r = job.runner.tell(evals, elapsed);
        if let Ok(pr) = &r {
            job.history.push((pr.best_objective, pr.mean_objective, pr.best_feasible));
        }
        Some(r)
    });
    match progress {
        Some(Ok(pr)) => {
            show_progress(&pr);
            next_generation();
        }
        Some(Err(e)) => fail(&e),
        None => {}
    }
}

fn show_progress(p: &Progress) {
    let frac = p.generation as f64 / p.generations.max(1) as f64;
    dom::set_attr("optimize-progress", "value", &format!("{frac}"));
    dom::set_attr("optimize-progress", "data-generation", &p.generation.to_string());
    let due = POOL.with(|pool| {
        let mut pool = pool.borrow_mut();
        let job = pool.job.as_mut()?;
        let now = now_ms();
        // The last generation is drawn by `finish`.
        let due = now - job.drawn_ms >= REDRAW_MS;
        if due {
            job.drawn_ms = now;
        }
        Some(due)
    });
    let design = car_problem::design(&p.best_design);
    dom::set_text(
        "optimize-status",
        &format!(
            "{} generation {}/{} — best J {:.4}{} (k1 {:.0}, k2 {:.0}, c {:.0}); {} evaluations + {} cached; {:.1} s, about {:.0} s left",
            p.algo,
            p.generation,
            p.generations,
            p.best_objective,
            if p.best_feasible { "" } else { " (violates a limit)" },
            design.k1,
            design.k2,
            design.c,
            p.evaluations,
            p.cache_hits,
            p.elapsed_s,
            p.eta_s
        ),
    );
    if due == Some(true) {
        draw_convergence();
    }
}

fn draw_convergence() {
    let h = POOL.with(|p| p.borrow().job.as_ref().map(|j| j.history.clone())).unwrap_or_default();
    let g: Vec<f64> = (1..=h.len()).map(|i| i as f64).collect();
    let best: Vec<f64> = h.iter().map(|x| x.0).collect();
    let mean: Vec<f64> = h.iter().map(|x| x.1).collect();
    // Deb's rules rank a design outside the limits by its violation, so while the best still
    // violates a limit its J may rise as the violation falls.
    let title = if h.last().map(|x| x.2).unwrap_or(true) {
        "Convergence (eq. 24)"
    } else {
        "Convergence (eq. 24) — best still violates a 3σ limit: ranked by violation, J may rise"
    };
    plot::show(
        "optimize-plot",
        Chart::new(title, "generation", "objective J (eq. 24)").with(Series::line("best", &g, &best, plot::BLUE)).with(Series::line(
            "population mean",
            &g,
            &mean,
            plot::ORANGE,
        )),
        false,
    );
    dom::set_hidden("optimize-empty", true);
}

fn cancel() {
    let done = POOL.with(|p| {
        let mut p = p.borrow_mut();
        p.job.as_mut().map(|j| j.runner.cancel()).is_some()
    });
    if done {
        dom::set_text("optimize-status", "Cancelled: summarising the best design so far…");
        finish();
    }
}

/// The run is over: ask the main worker for the summary (metrics, Table 3, re-check).
fn finish() {
    // The last generations may not be drawn yet (REDRAW_MS).
    if POOL.with(|p| p.borrow().job.is_some()) {
        draw_convergence();
    }
    let Some(job) = POOL.with(|p| p.borrow_mut().job.take()) else { return };
    let result: OptResult = job.runner.result();
    dom::set_hidden("optimize-cancel", true);
    dom::set_text(
        "optimize-status",
        &format!("{} generations in {:.1} s; re-checking on {} fresh roads…", result.generations, result.seconds, job.recheck),
    );
    let (settings, identified, recheck) = (job.settings, job.identified, job.recheck);
    super::send(super::Job::Optimize, |id| Request::OptimizeSummary { id, settings, identified, result, recheck });
}

fn fail(e: &InputError) {
    POOL.with(|p| p.borrow_mut().job = None);
    dom::set_hidden("optimize-cancel", true);
    dom::set_text("optimize-status", &format!("Stopped: {e}"));
}

pub fn progress(fraction: f64, message: &str) {
    dom::set_text("optimize-status", &format!("Summary {:.0} % — {message}", 100.0 * fraction));
}

pub fn show_error(e: &InputError) {
    fail(e);
}

pub fn show(s: car_problem::CarOptimization) {
    dom::set_hidden("optimize-result", false);
    dom::set_text(
        "optimize-status",
        &format!(
            "Done{}: {} generations, {} evaluations ({} cached) in {:.1} s.",
            if s.run.cancelled { " (cancelled)" } else { "" },
            s.run.generations,
            s.run.evaluations,
            s.run.cache_hits,
            s.run.seconds
        ),
    );
    dom::set_text("optimize-k1", &format!("{:.0}", s.best.k1));
    dom::set_text("optimize-k2", &format!("{:.0}", s.best.k2));
    dom::set_text("optimize-c", &format!("{:.1}", s.best.c));
    dom::set_text("optimize-j", &format!("{:.4}", s.objective));
    dom::set_text("optimize-j3", &format!("{:.4}{}", s.table3_objective, if s.table3_feasible { "" } else { " (violates a limit)" }));
    let pct = |x: f64, x0: f64| format!("{:+.1} %", 100.0 * (x / x0 - 1.0));
    for (q, i) in [("heave", 0usize), ("pitch", 1), ("roll", 2)] {
        let (b, i0, t3) = (s.metrics.rms.as_array()[i], s.initial.rms.as_array()[i], s.table3.rms.as_array()[i]);
        dom::set_text(&format!("optimize-{q}-initial"), &format!("{i0:.4}"));
        dom::set_text(&format!("optimize-{q}-best"), &format!("{b:.4} ({})", pct(b, i0)));
        dom::set_text(&format!("optimize-{q}-table3"), &format!("{t3:.4} ({})", pct(t3, i0)));
    }
    dom::set_text("optimize-defl", &format!("{:.2} cm", s.metrics.deflection_3sigma * 100.0));
    dom::set_text("optimize-tire", &format!("{:.0} N", s.metrics.tire_load_3sigma));
    dom::set_text("optimize-ok", if s.metrics.constraints_ok { "limits met" } else { "violates a 3σ limit (best violation found)" });
    dom::set_text(
        "optimize-recheck-text",
        &match &s.recheck {
            Some(r) => format!(
                "On {} fresh roads: J = {:.4} ± {:.4} (worst {:.4}); better than the initial design on {} of them; limits met on all: {}.",
                r.roads.len(),
                r.mean_objective,
                r.sd_objective,
                r.worst_objective,
                r.improved_on,
                if r.all_feasible { "yes" } else { "no" }
            ),
            None => "No re-check asked for.".into(),
        },
    );
    with_app(|app| {
        app.optimize_best = Some(s.best);
        app.optimize_history = Some((s.run.history.clone(), s.run.mean_history.clone()));
    });
}
