//! Joint fit of one model to all tests of a campaign (shared parameters).
//!
//! - [`prepare`]: x, ẋ, ẍ of each test by a [`Differentiator`] (Savitzky–Golay by default),
//!   noise, a thinned fit grid, the run-in for links.
//! - [`linear`]: parameters the force is linear in (b, C2, C1, f0, offset, …) solved by bounded
//!   linear least squares (nalgebra QR, an active set for the bounds).
//! - [`lm`]: Levenberg–Marquardt over the others (variable projection). With a connection
//!   effect every device parameter is fitted by LM on the simulated force.
//! - [`report`]: errors over all samples, standard errors, held-out errors.
//!
//! Fits run on an evenly thinned copy of each test (≤ [`FIT_MAX_SAMPLES`], ≥
//! [`FIT_MIN_PER_PERIOD`] per period); reported errors are over all samples.
pub mod linear;
pub mod lm;
pub mod prepare;
pub mod report;

pub use super::derivatives::Differentiator;
pub use linear::linear_mask;
pub use lm::{solve, solve_with, trial_values, Jacobian, Solution};
pub use prepare::{
    model_force, prepare, prepare_one, prepare_one_with, prepare_with, Prepared, Series, REVERSAL_BAND, RUN_IN, RUN_IN_HARMONICS,
};
pub use report::{
    add_heldout, add_heldout_with, effective_samples, force_amplitude, per_test_values, report, report_forces, report_forces_laps, Folds,
    HELDOUT_ITERATIONS, HELDOUT_SECANT_ITERATIONS, HELDOUT_SECANT_TOLERANCE,
};

pub const FIT_MAX_SAMPLES: usize = 4000;
pub const FIT_MIN_PER_PERIOD: f64 = 400.0;
/// |correlation| above which two fitted parameters are reported as not separately identifiable.
pub const CORRELATION_WARNING: f64 = 0.95;
