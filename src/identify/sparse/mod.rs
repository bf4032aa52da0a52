//! Sparse regression (STLSQ, Brunton, Proctor & Kutz, PNAS 2016) of the residual over generic
//! probe terms, stable over bootstrap resamples of the tests, whose surviving terms are
//! proposed as a ready custom effect.
//!
//! - [`library`]: the probe terms ([`ProbeTerm`], each named and evaluated in one place) and
//!   the paper's own terms kept in every regression.
//! - [`stlsq`]: sequentially thresholded least squares on one set of rows.
//! - [`propose`](mod@propose): the bootstrap over tests and the [`Proposal`].
pub mod library;
pub mod propose;
pub mod stlsq;

pub use library::{probe_terms, ProbeTerm};
pub use propose::{propose, Proposal};

/// A probe term must contribute at least this fraction of the residual RMS (STLSQ threshold).
pub const PROBE_THRESHOLD: f64 = 0.08;
/// Bootstrap resamples of the tests for the probe regression, and the share a term must survive.
pub const PROBE_BOOTSTRAP: usize = 16;
pub const PROBE_STABILITY: f64 = 0.75;
