//! The runner (argmin's executor): loop, termination, cache of repeated designs, cancel,
//! progress to one [`Observer`]. Evaluation itself is the [`Executor`]'s job, so the same
//! runner drives serial, threaded (rayon) and Web-Worker-pool evaluation.
use super::{deb_cmp, Evaluation, Problem, Solver};
use crate::InputError;
use rustc_hash::FxHashMap as HashMap;
use serde::{Deserialize, Serialize};

/// Reported once per generation (CLI prints it, the worker posts it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    pub algo: String,
    /// Generations done.
    pub generation: usize,
    pub generations: usize,
    /// Problem evaluations actually run (cache misses).
    pub evaluations: usize,
    /// Designs the solver asked for (the budget: pop × generations).
    pub requested: usize,
    /// Designs answered from the cache (repeats across or within generations).
    pub cache_hits: usize,
    /// Best-so-far objective (elitist) and whether that design meets the constraints.
    pub best_objective: f64,
    pub best_feasible: bool,
    pub best_design: Vec<f64>,
    /// Mean objective of this generation's designs (finite ones).
    pub mean_objective: f64,
    pub elapsed_s: f64,
    /// Time left at the rate so far.
    pub eta_s: f64,
}

/// The outcome of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptResult {
    pub algo: String,
    pub best_design: Vec<f64>,
    pub best: Evaluation,
    pub objective: f64,
    pub feasible: bool,
    pub generations: usize,
    pub evaluations: usize,
    pub requested: usize,
    pub cache_hits: usize,
    pub seconds: f64,
    /// Best-so-far objective per generation.
    pub history: Vec<f64>,
    /// Mean objective of each generation's designs.
    pub mean_history: Vec<f64>,
    pub cancelled: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// One observer for every front end. Returning [`Control::Stop`] cancels the run.
pub trait Observer {
    fn observe(&mut self, progress: &Progress) -> Control;
}

impl<F: FnMut(&Progress) -> Control> Observer for F {
    fn observe(&mut self, progress: &Progress) -> Control {
        self(progress)
    }
}

/// Evaluates a batch of designs, in order. Must not change the values (only where they run).
pub trait Executor {
    fn evaluate(&self, problem: &dyn Problem, xs: &[Vec<f64>]) -> Vec<Evaluation>;
}

/// One after another on this thread (wasm, tests).
pub struct Serial;

impl Executor for Serial {
    fn evaluate(&self, problem: &dyn Problem, xs: &[Vec<f64>]) -> Vec<Evaluation> {
        problem.evaluate_batch(xs)
    }
}

/// rayon threads (native only): the batch is cut into chunks, one `evaluate_batch` each.
#[cfg(not(target_arch = "wasm32"))]
#[derive(Default)]
pub struct Parallel {
    /// Designs per task; `None`: about two tasks per thread.
    pub chunk: Option<usize>,
}

#[cfg(not(target_arch = "wasm32"))]
impl Executor for Parallel {
    fn evaluate(&self, problem: &dyn Problem, xs: &[Vec<f64>]) -> Vec<Evaluation> {
        use rayon::prelude::*;
        if xs.is_empty() {
            return Vec::new();
        }
        let threads = rayon::current_num_threads().max(1);
        let chunk = self.chunk.unwrap_or_else(|| xs.len().div_ceil(2 * threads)).max(1);
        let parts: Vec<Vec<Evaluation>> = xs.par_chunks(chunk).map(|c| problem.evaluate_batch(c)).collect();
        parts.into_iter().flatten().collect()
    }
}

/// The cache key: the design's exact bits (the QGA decodes bit strings to a grid, so a
/// repeated chromosome gives the identical design).
fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

struct Pending {
    /// Every design the solver asked for, by its key (the key is the design's bits).
    keys: Vec<Vec<u64>>,
    /// Which of them to evaluate, in order: all without a cache, else those not cached, each
    /// at its first occurrence in this generation.
    to_eval: Vec<usize>,
}

impl Pending {
    /// The designs to evaluate, rebuilt from their keys (bit for bit).
    fn designs(&self) -> Vec<Vec<f64>> {
        self.to_eval.iter().map(|&j| self.keys[j].iter().map(|&b| f64::from_bits(b)).collect()).collect()
    }
}

/// Drives a [`Solver`] through generations. Use [`Runner::run`] with an [`Executor`], or,
/// where evaluation happens elsewhere (a Web Worker pool), the step API:
/// `while let Some(xs) = runner.ask() { let evals = …; let p = runner.tell(evals, elapsed)?; }`.
pub struct Runner {
    solver: Box<dyn Solver>,
    generations: usize,
    use_cache: bool,
    cache: HashMap<Vec<u64>, Evaluation>,
    pending: Option<Pending>,
    generation: usize,
    evaluations: usize,
    requested: usize,
    cache_hits: usize,
    history: Vec<f64>,
    mean_history: Vec<f64>,
    cancelled: bool,
    elapsed: f64,
}

impl Runner {
    pub fn new(solver: Box<dyn Solver>, generations: usize, cache: bool) -> Self {
        Self {
            solver,
            generations,
            use_cache: cache,
            cache: HashMap::default(),
            pending: None,
            generation: 0,
            evaluations: 0,
            requested: 0,
            cache_hits: 0,
            history: Vec::new(),
            mean_history: Vec::new(),
            cancelled: false,
            elapsed: 0.0,
        }
    }

    pub fn is_done(&self) -> bool {
        self.cancelled || self.generation >= self.generations
    }

    /// Stops before the next generation; the result keeps the best so far.
    pub fn cancel(&mut self) {
        self.cancelled = true;
        self.pending = None;
    }

    /// The designs of the next generation that need evaluating (repeats and cached designs
    /// left out; the list may be empty, then `tell` an empty list). `None` when done. Asking
    /// again before `tell` returns the same designs.
    pub fn ask(&mut self) -> Option<Vec<Vec<f64>>> {
        if self.is_done() {
            return None;
        }
        if let Some(p) = &self.pending {
            return Some(p.designs());
        }
        let xs = self.solver.ask();
        let keys: Vec<Vec<u64>> = xs.iter().map(|x| key(x)).collect();
        if self.use_cache && self.cache.is_empty() {
            // The whole run's designs at most (growing the table took 9 % of the GA's time in
            // wasm); capped so that a huge budget does not reserve memory it may never use.
            self.cache.reserve((keys.len() * self.generations).min(1 << 16));
        }
        let (to_eval, out) = if self.use_cache {
            let mut seen: HashMap<&[u64], ()> = HashMap::default();
            seen.reserve(keys.len());
            let mut to_eval = Vec::new();
            let mut out = Vec::new();
            for (j, (x, k)) in xs.into_iter().zip(&keys).enumerate() {
                if !self.cache.contains_key(k) && seen.insert(k.as_slice(), ()).is_none() {
                    to_eval.push(j);
                    out.push(x);
                }
            }
            (to_eval, out)
        } else {
            ((0..xs.len()).collect(), xs)
        };
        self.pending = Some(Pending { keys, to_eval });
        Some(out)
    }

    /// Evaluations of the designs of the last [`ask`](Self::ask), in order; `elapsed_s` is the
    /// caller's clock since the run started (the runner keeps no clock: wasm has none).
    pub fn tell(&mut self, evals: Vec<Evaluation>, elapsed_s: f64) -> Result<Progress, InputError> {
        let p = self.pending.take().ok_or_else(|| InputError::new("tell", "no designs were asked for"))?;
        if evals.len() != p.to_eval.len() {
            let n = p.to_eval.len();
            self.pending = Some(p);
            return Err(InputError::new("tell", format!("{} evaluations for {} designs", evals.len(), n)));
        }
        self.evaluations += evals.len();
        self.requested += p.keys.len();
        let full: Vec<Evaluation> = if !self.use_cache {
            evals
        } else {
            self.cache_hits += p.keys.len() - p.to_eval.len();
            let mut fresh: Vec<Option<Evaluation>> = vec![None; p.keys.len()];
            for (&j, e) in p.to_eval.iter().zip(evals) {
                fresh[j] = Some(e);
            }
            // The new evaluations go into the cache under the keys already made (moved, not
            // rebuilt); repeats and cached designs are looked up.
            let mut full = Vec::with_capacity(p.keys.len());
            for (k, e) in p.keys.into_iter().zip(fresh) {
                match e {
                    Some(e) => {
                        full.push(e.clone());
                        self.cache.insert(k, e);
                    }
                    None => full.push(self.cache[&k].clone()),
                }
            }
            full
        };
        let finite: Vec<f64> = full.iter().map(|e| e.objective).filter(|v| v.is_finite()).collect();
        let mean = if finite.is_empty() { f64::NAN } else { finite.iter().sum::<f64>() / finite.len() as f64 };
        self.solver.tell(&full);
        self.generation += 1;
        self.elapsed = elapsed_s;
        let (design, best) = self.best();
        self.history.push(best.objective);
        self.mean_history.push(mean);
        let rate = elapsed_s / self.generation as f64;
        Ok(Progress {
            algo: self.solver.name().into(),
            generation: self.generation,
            generations: self.generations,
            evaluations: self.evaluations,
            requested: self.requested,
            cache_hits: self.cache_hits,
            best_objective: best.objective,
            best_feasible: best.feasible(),
            best_design: design,
            mean_objective: mean,
            elapsed_s,
            eta_s: rate * self.generations.saturating_sub(self.generation) as f64,
        })
    }

    fn best(&self) -> (Vec<f64>, Evaluation) {
        match self.solver.best() {
            Some((x, e)) => (x.to_vec(), e.clone()),
            None => (Vec::new(), Evaluation::failed()),
        }
    }

    pub fn generation(&self) -> usize {
        self.generation
    }

    /// The result so far (the final one once [`is_done`](Self::is_done)).
    pub fn result(&self) -> OptResult {
        let (best_design, best) = self.best();
        OptResult {
            algo: self.solver.name().into(),
            objective: best.objective,
            feasible: best.feasible(),
            best_design,
            best,
            generations: self.generation,
            evaluations: self.evaluations,
            requested: self.requested,
            cache_hits: self.cache_hits,
            seconds: self.elapsed,
            history: self.history.clone(),
            mean_history: self.mean_history.clone(),
            cancelled: self.cancelled,
        }
    }

    /// The whole loop with an executor; `now` is a clock in seconds.
    pub fn run(&mut self, problem: &dyn Problem, exec: &dyn Executor, observer: &mut dyn Observer, now: &dyn Fn() -> f64) -> OptResult {
        let t0 = now();
        while let Some(xs) = self.ask() {
            let evals = exec.evaluate(problem, &xs);
            let progress = self.tell(evals, now() - t0).expect("an executor returns one evaluation per design");
            if observer.observe(&progress) == Control::Stop {
                self.cancel();
            }
        }
        self.result()
    }
}

/// Native convenience: builds the runner from settings and runs it, threaded or serial.
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native(
    settings: &super::OptimizeSettings,
    problem: &dyn Problem,
    parallel: bool,
    observer: &mut dyn Observer,
) -> Result<OptResult, InputError> {
    let mut runner = settings.runner(&problem.bounds())?;
    let t0 = std::time::Instant::now();
    let now = move || t0.elapsed().as_secs_f64();
    Ok(if parallel { runner.run(problem, &Parallel::default(), observer, &now) } else { runner.run(problem, &Serial, observer, &now) })
}

/// Index of the best evaluation under Deb's rules.
pub(crate) fn argbest(evals: &[Evaluation]) -> Option<usize> {
    (0..evals.len()).min_by(|&a, &b| deb_cmp(&evals[a], &evals[b]))
}
