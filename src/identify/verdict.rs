//! Is the model adequate, and if not, what does the residual follow? The parts by role (every
//! name re-exported here, so `identify::verdict::X` paths keep working):
//!
//! - [`super::noise`]: the noise floor by cycles (Pintelon & Schoukens, *System Identification*,
//!   2012, ch. 2), the high-pass estimate as a cross-check.
//! - [`super::checks`]: the stated checks of the residual (level, whiteness against the noise's
//!   own colour, independence of x, ẋ, ẍ); `adequate` needs all of them.
//! - [`super::signature`]: which of x, ẋ, ẍ, t, the test, a fixed frequency, the force itself
//!   the residual follows, odd or even.
//! - [`super::sparse`]: a sparse regression (STLSQ, Brunton, Proctor & Kutz, PNAS 2016) over
//!   generic probe terms, stable over bootstrap resamples of the tests, whose surviving terms
//!   are proposed as a ready custom effect.
pub use super::checks::{checks, Check, ACF_LAGS, BINS, LEVEL_FACTOR, STRUCTURE_SHARE, WHITENESS_SD};
pub use super::noise::{cycle_differences, noise_floor, residuals, NoiseFloor, TestNoise};
pub use super::signature::{signature, Follows, Signature};
pub use super::sparse::{propose, Proposal, PROBE_BOOTSTRAP, PROBE_STABILITY, PROBE_THRESHOLD};
