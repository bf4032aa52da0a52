//! Sparse regression (STLSQ, Brunton, Proctor & Kutz, PNAS 2016) of the residual over generic
//! probe terms, stable over bootstrap resamples of the tests, whose surviving terms are
//! proposed as a ready custom effect.
//!
//! - [`library`]: the probe terms ([`ProbeTerm`], each named and evaluated in one place) and
//!   the paper's own terms kept in every regression.
//! - [`stlsq`]: the columns freed of collinear ones, sequentially thresholded least squares on
//!   one set of rows, and the plain least squares of the terms kept.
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
/// A proposal has at most this many terms (what a person would write and a fit can pin down).
pub const MAX_TERMS: usize = 4;
/// A scaled column with less than this fraction of its norm outside the span of the columns
/// before it is collinear with them and left out (a condition number of about 1/this).
pub const COLLINEAR: f64 = 0.01;
/// A proposed term's coefficient must be at least this many standard errors from zero.
pub const SIGNIFICANCE: f64 = 3.0;
/// The terms of a proposal may cancel each other at most this much: the sum of their RMS over
/// the RMS of their sum. Terms that each carry a large force but together a small one (x·|x|
/// against x² on a stroke off centre) are not what a person would write; independent terms
/// give at most √(terms), 2 for 4.
pub const MAX_CANCELLATION: f64 = 3.0;
