//! Standard test functions with known optima, behind the same [`Problem`] trait as the car:
//! for tests, benchmarks and anyone checking the solvers without running a car.
use super::{Bound, Evaluation, Problem};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A test function: objective, constraints g_i(x) ≤ 0, bounds and the known optimum.
pub struct TestFunction {
    pub name: &'static str,
    pub bounds: Vec<Bound>,
    pub f: fn(&[f64]) -> f64,
    pub g: fn(&[f64]) -> Vec<f64>,
    /// Known global minimum value.
    pub optimum: f64,
    /// The minimisers (one or several).
    pub argmin: Vec<Vec<f64>>,
}

fn none(_: &[f64]) -> Vec<f64> {
    Vec::new()
}

fn cube(n: usize, lo: f64, hi: f64) -> Vec<Bound> {
    (0..n).map(|i| Bound::new(format!("x{i}"), lo, hi)).collect()
}

impl TestFunction {
    /// Σ (x_i − 0.3)², on [−5, 5]ⁿ (shifted so the optimum is not the box centre).
    pub fn sphere(n: usize) -> Self {
        Self {
            name: "sphere",
            bounds: cube(n, -5.0, 5.0),
            f: |x| x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum(),
            g: none,
            optimum: 0.0,
            argmin: vec![vec![0.3; n]],
        }
    }

    /// Σ 100 (x_{i+1} − x_i²)² + (1 − x_i)², on [−2, 2]ⁿ; minimum 0 at (1, …, 1).
    pub fn rosenbrock(n: usize) -> Self {
        Self {
            name: "rosenbrock",
            bounds: cube(n, -2.0, 2.0),
            f: |x| x.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum(),
            g: none,
            optimum: 0.0,
            argmin: vec![vec![1.0; n]],
        }
    }

    /// 10n + Σ x_i² − 10 cos(2π x_i), on [−5.12, 5.12]ⁿ; minimum 0 at the origin, many local minima.
    pub fn rastrigin(n: usize) -> Self {
        Self {
            name: "rastrigin",
            bounds: cube(n, -5.12, 5.12),
            f: |x| 10.0 * x.len() as f64 + x.iter().map(|v| v * v - 10.0 * (2.0 * PI * v).cos()).sum::<f64>(),
            g: none,
            optimum: 0.0,
            argmin: vec![vec![0.0; n]],
        }
    }

    /// Branin on [−5, 10] × [0, 15]: three global minima, 0.397887.
    pub fn branin() -> Self {
        Self {
            name: "branin",
            bounds: vec![Bound::new("x", -5.0, 10.0), Bound::new("y", 0.0, 15.0)],
            f: |x| {
                let (a, b, c, r, s, t) = (1.0, 5.1 / (4.0 * PI * PI), 5.0 / PI, 6.0, 10.0, 1.0 / (8.0 * PI));
                a * (x[1] - b * x[0] * x[0] + c * x[0] - r).powi(2) + s * (1.0 - t) * x[0].cos() + s
            },
            g: none,
            optimum: 0.397887357729738,
            argmin: vec![vec![-PI, 12.275], vec![PI, 2.275], vec![9.42478, 2.475]],
        }
    }

    /// (x − 2)² + (y − 1)² subject to x + y ≤ 2, on [−3, 3]²: the constraint is active,
    /// minimum 0.5 at (1.5, 0.5). Tests the feasibility rules.
    pub fn constrained() -> Self {
        Self {
            name: "constrained",
            bounds: cube(2, -3.0, 3.0),
            f: |x| (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
            g: |x| vec![x[0] + x[1] - 2.0],
            optimum: 0.5,
            argmin: vec![vec![1.5, 0.5]],
        }
    }

    /// Distance from `x` to the nearest minimiser.
    pub fn distance_to_argmin(&self, x: &[f64]) -> f64 {
        self.argmin.iter().map(|m| m.iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt()).fold(f64::INFINITY, f64::min)
    }
}

impl Problem for TestFunction {
    fn bounds(&self) -> Vec<Bound> {
        self.bounds.clone()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::new((self.f)(x), (self.g)(x))
    }
}

/// Wraps a problem and counts its evaluations (tests of the cache).
pub struct Counting<P> {
    pub inner: P,
    pub count: AtomicUsize,
}

impl<P> Counting<P> {
    pub fn new(inner: P) -> Self {
        Self { inner, count: AtomicUsize::new(0) }
    }
    pub fn count(&self) -> usize {
        self.count.load(Ordering::Relaxed)
    }
}

impl<P: Problem> Problem for Counting<P> {
    fn bounds(&self) -> Vec<Bound> {
        self.inner.bounds()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        self.count.fetch_add(1, Ordering::Relaxed);
        self.inner.evaluate(x)
    }
}
