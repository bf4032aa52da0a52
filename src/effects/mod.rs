//! The inerter's force model as a sum of named physical effects (eq. 14 and beyond).
//!
//! Each effect is one file: its parameters (units, bounds), a prior from the channel geometry,
//! its force law, its fingerprint in the force–displacement / force–velocity loops, a short
//! physical explanation and a reference. Adding an effect = adding a file and one line in
//! [`REGISTRY`].
//!
//! Where an effect acts is its [`Law`], matched exhaustively by [`Model`]:
//! - `Device`: a force of the device terminal's motion, summed (eq. 14); may carry internal
//!   state along the test (`thermal`: oil temperature), integrated from the test's start.
//!   Custom effects ([`custom`]) are device forces too.
//! - `Link`: the connection between actuator and device (`series_stiffness`, `backlash`); the
//!   device terminal y then obeys the device law and the model is simulated along the measured
//!   displacement x (at most one link per model: a new one replaces the old).
//! - `Lag`: the force channel is late (`delay`), F_meas(t) = F(t − τ).
//! - `Additive`: what the load cell adds whatever the motion (`offset`).
//!
//! A [`Model`] is a list of effects plus the channel geometry some laws need (Re, De, heat
//! capacity); its parameters are laid out flat, effect by effect, in the order of the list.
//! [`Model::force_series`] gives the measured force along a displacement history.
use crate::inerter::{Derived, Geometry};
use crate::numerics::{max, min};
use crate::InputError;
pub use evidence::EvidenceCtx;
use serde::{Deserialize, Serialize};

pub mod backlash;
pub mod coulomb;
pub mod custom;
pub mod dean;
pub mod delay;
pub mod evidence;
pub mod friction_transition;
pub mod inertance;
pub mod offset;
pub mod quadratic;
pub mod quadratic_as_printed;
pub mod series_stiffness;
pub mod stribeck;
pub mod thermal;
pub mod turbulent;
pub mod viscous;

/// One parameter of an effect.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ParamSpec {
    /// Unique across all effects; used by `--set NAME=VALUE` and in fit results.
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    /// Bounds the fitter respects.
    pub lower: f64,
    pub upper: f64,
}

/// Where an effect acts (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Law {
    Device,
    Link,
    Lag,
    Additive,
}

/// What an effect is, for people: shown in the page and the CLI.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct EffectInfo {
    /// Stable id (SPEC's effect table).
    pub id: &'static str,
    pub title: &'static str,
    pub params: &'static [ParamSpec],
    /// One paragraph of physics.
    pub explanation: &'static str,
    /// How it shows in the force–displacement and force–velocity loops.
    pub fingerprint: &'static str,
    pub reference: &'static str,
    /// Id of the effect this one replaces when added (e.g. `stribeck` replaces `coulomb`).
    pub replaces: Option<&'static str>,
    /// Whether the diagnosis tries it as a missing effect (false for `offset`, always fitted,
    /// and for `quadratic_as_printed`, which is not physics).
    pub candidate: bool,
}

/// Kinematics of the device's moving terminal at one sample (SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// Time from the test's first sample, s.
    pub t: f64,
    /// Displacement x, m.
    pub x: f64,
    /// Velocity ẋ, m/s.
    pub v: f64,
    /// Acceleration ẍ, m/s².
    pub a: f64,
    /// Main frequency of the test, Hz (0 when unknown).
    pub f: f64,
}

/// Channel constants some force laws need (from the geometry, eqs. 2–6, 12–13).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    pub geometry: Geometry,
    pub derived: Derived,
    /// Heat capacity of the oil in the channel, J/K: fluid mass × c_p (c_p = [`OIL_SPECIFIC_HEAT`]).
    pub heat_capacity: f64,
}

/// Specific heat of mineral oil, J/(kg·K).
pub const OIL_SPECIFIC_HEAT: f64 = 1900.0;
/// Bulk modulus of mineral oil, Pa (used for the `series_stiffness` prior).
pub const OIL_BULK_MODULUS: f64 = 1.5e9;

impl Channel {
    /// Channel of `g`; Table 1 if `g` cannot be built.
    pub fn new(g: &Geometry) -> Channel {
        let (geometry, derived) = match g.derive() {
            Ok(d) => (*g, d),
            Err(_) => (Geometry::default(), Geometry::default().derive().expect("Table 1 geometry is valid")),
        };
        Channel { geometry, derived, heat_capacity: derived.fluid_mass * OIL_SPECIFIC_HEAT }
    }

    /// Reynolds number of the channel flow at piston speed `v`: Re = ρ·(S1/S2)·|ẋ|·2r3/μ (eq. 12).
    pub fn reynolds(&self, v: f64) -> f64 {
        let g = &self.geometry;
        g.rho * self.derived.velocity_ratio * v.abs() * 2.0 * g.r3 / g.mu
    }

    /// Piston speed at which the channel flow reaches Reynolds number `re`.
    pub fn speed_at_reynolds(&self, re: f64) -> f64 {
        re / self.reynolds(1.0)
    }

    /// Force on the piston of a channel pressure drop with Darcy friction factor `f` at piston
    /// speed `v` (sign of v): S1·f·(l/2r3)·ρu²/2, u = (S1/S2)·ẋ.
    pub fn darcy_force(&self, f: f64, v: f64) -> f64 {
        let g = &self.geometry;
        let u = self.derived.velocity_ratio * v;
        self.derived.s1 * f * self.derived.channel_length / (2.0 * g.r3) * 0.5 * g.rho * u * u.abs()
    }
}

impl Default for Channel {
    fn default() -> Self {
        Channel::new(&Geometry::default())
    }
}

/// What a force law may look at besides its own parameters.
#[derive(Clone, Copy)]
pub struct Ctx<'a> {
    pub channel: &'a Channel,
    /// Values of the parameters named by [`Effect::reads`] (0 when the model lacks them).
    pub dep: &'a [f64],
    /// This effect's internal state at this sample; in [`Effect::state_series`], its state at
    /// the test's first sample (0, or what [`Effect::carry`] brings from the test before).
    pub state: f64,
}

/// One named physical effect.
pub trait Effect: Sync + Send {
    fn info(&self) -> &EffectInfo;
    /// Parameter values the channel geometry predicts (same order as `info().params`).
    fn prior(&self, channel: &Channel) -> Vec<f64>;
    /// Force contribution at one sample, N (`Device` and `Additive` effects).
    fn force(&self, p: &[f64], k: &Kinematics, cx: &Ctx) -> f64;
    /// The law as p[0]·φ(kinematics) with φ one of the [`InlineLaw`]s (no state, no reads), if
    /// it is one: the link integrator evaluates those inline instead of by a dynamic call per
    /// sample. `force` must then be `InlineLaw::force` itself (tested for every effect).
    fn inline_law(&self) -> Option<InlineLaw> {
        None
    }
    /// `out[i] += force(p, k_i, cx with state[i])` along one test, k_i from the samples (t
    /// from t[0]). One dynamic call per test: each effect's copy of this default loop calls
    /// its own `force` directly, so the law is inlined (per-sample trait calls were ~30 % of
    /// a wasm diagnosis). The same bits as calling `force` per sample.
    #[allow(clippy::too_many_arguments)]
    fn add_force_series(
        &self,
        p: &[f64],
        cx: &Ctx,
        state: Option<&[f64]>,
        t: &[f64],
        x: &[f64],
        v: &[f64],
        a: &[f64],
        freq: f64,
        out: &mut [f64],
    ) {
        let n = out.len().min(t.len()).min(x.len()).min(v.len()).min(a.len());
        let t0 = t.first().copied().unwrap_or(0.0);
        for i in 0..n {
            let k = Kinematics { t: t[i] - t0, x: x[i], v: v[i], a: a[i], f: freq };
            let c = Ctx { state: state.map_or(0.0, |s| s[i]), ..*cx };
            out[i] += self.force(p, &k, &c);
        }
    }
    fn law(&self) -> Law {
        Law::Device
    }
    /// Which parameters the force is linear in, jointly and without a constant term (the
    /// fitter solves those by linear least squares). Empty = none.
    fn linear(&self) -> &[bool] {
        &[]
    }
    /// Names of other effects' parameters this law reads (e.g. `thermal` reads `c2`).
    fn reads(&self) -> &'static [&'static str] {
        &[]
    }
    /// Whether the effect has internal state along a test.
    fn has_state(&self) -> bool {
        false
    }
    /// Internal state along a test from `cx.state` at its first sample, from the actuator
    /// motion; `out[i]` is passed back as `Ctx::state` at sample i.
    fn state_series(&self, _p: &[f64], _cx: &Ctx, _t: &[f64], _v: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    /// Fraction of the state at the end of one test still there at the start of the next (the
    /// tests in the order loaded, [`TestInfo::before`]); 0: every test starts fresh.
    fn carry(&self, _p: &[f64]) -> f64 {
        0.0
    }
    /// The state at the end of test `m` from `cx.state` at its start, for the test after it (a
    /// law may answer cheaper than [`Effect::state_series`], e.g. from the speed moments).
    fn state_after(&self, p: &[f64], cx: &Ctx, m: &Motion) -> f64 {
        let mut s = vec![0.0; m.t.len()];
        self.state_series(p, cx, &m.t, &m.v, &mut s);
        s.last().copied().unwrap_or(cx.state)
    }
    /// `Link` effects: force through the link at deflection e = x − y and rate ė, with
    /// ∂F/∂e and ∂F/∂ė; `mass` is the device's inertance (for contact damping).
    fn connection(&self, _p: &[f64], _e: f64, _ed: f64, _mass: f64) -> (f64, f64, f64) {
        (0.0, 0.0, 0.0)
    }
    /// `Link` effects with internal state: a Maxwell arm (spring km, N/m, in series with a
    /// damper km·τ) parallel to the link, as (km, τ in s); its deflection q obeys q̇ = ė − q/τ
    /// (q = 0 at the start) and adds km·q to the force through the link. The integrator
    /// advances q implicitly with its step ([`simulate_connection`]). None: no internal state.
    fn maxwell_arm(&self, _p: &[f64]) -> Option<(f64, f64)> {
        None
    }
    /// `Lag` effects: lag of the force channel behind the displacement channel, s.
    fn delay(&self, _p: &[f64]) -> f64 {
        0.0
    }
    /// `Lag` effects: time constant of a first-order low-pass on the force channel, s.
    fn lowpass(&self, _p: &[f64]) -> f64 {
        0.0
    }
    /// Joint start points for this effect's parameters, from their current values `p`, that
    /// the fitter's one-at-a-time scan cannot reach: parameters that trade against each other
    /// along a valley (e.g. `delay`: the same total lag as a pure delay or as a low-pass).
    fn joint_trials(&self, _p: &[f64]) -> Vec<Vec<f64>> {
        Vec::new()
    }
    /// The effect's own words for the diagnosis when it is tried as a candidate: what the data
    /// show and what the fit found ("consistent with", never the mechanism as fact), `p` its
    /// fitted parameters. None: the diagnosis's generic text (fitted values and fingerprint).
    fn evidence(&self, _p: &[f64], _ev: &EvidenceCtx) -> Option<String> {
        None
    }
    /// Whether every model carries it, chosen or not (`offset`: a load-cell zero is always
    /// fitted so it is not mistaken for physics, SPEC).
    fn always_fitted(&self) -> bool {
        false
    }
    /// Something outside the model that force–displacement data cannot tell apart from this
    /// effect, and why (SPEC: such pairs are reported, not silently traded).
    fn confounded_with(&self) -> Option<(&'static str, &'static str)> {
        None
    }
    /// At parameters `p`, the library effect whose law this one then is, and why (backlash
    /// with no gap is a series spring): the diagnosis reports the two as indistinguishable.
    fn same_law_as(&self, _p: &[f64]) -> Option<(&'static str, &'static str)> {
        None
    }
    /// Whether the page lists it among the effects a user may add (false: a variant kept for a
    /// demonstration, as eq. 14 printed).
    fn listed(&self) -> bool {
        true
    }
    /// How the effect enters the full car's inerter law (eq. 20) at parameters `p`.
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("the full car's inerter law (eq. 20) has no term for it".into())
    }
}

/// What one effect contributes to the full car's inerter law (eq. 20),
/// F = b·ÿ + C2·ẏ + C1·ẏ·|ẏ| + friction(ẏ); `car::InerterLaw::from_model` folds them.
#[derive(Clone, Debug, PartialEq)]
pub enum CarTerm {
    /// Inertance b, kg (eq. 1).
    Inertance(f64),
    /// Viscous damping C2, N·s/m (eq. 13).
    Viscous(f64),
    /// Quadratic damping C1, N·s²/m², force C1·ẏ·|ẏ| (eq. 13).
    Quadratic(f64),
    /// Friction (f0 + (fs − f0)·exp(−|ẏ/vs|^exponent))·sign(ẏ) (eq. 8 when fs = f0).
    /// `smoothing`: the speed over which the bench model rounds sign(ẏ) (tanh); the car's
    /// stick–slip law has no such speed, so the two agree for |ẏ| ≫ smoothing.
    Friction { f0: f64, fs: f64, vs: f64, exponent: f64, smoothing: f64 },
    /// A property of the measurement (load-cell zero, channel lag), not of the device: left out.
    MeasurementOnly,
    /// Not in the car's law; the reason, for the user.
    Unsupported(String),
}

/// Every effect the lab knows, by id.
pub static REGISTRY: &[&dyn Effect] = &[
    &inertance::Inertance,
    &viscous::Viscous,
    &quadratic::Quadratic,
    &coulomb::Coulomb,
    &offset::Offset,
    &stribeck::Stribeck,
    &friction_transition::FrictionTransition,
    &series_stiffness::SeriesStiffness,
    &backlash::Backlash,
    &turbulent::Turbulent,
    &thermal::Thermal,
    &dean::Dean,
    &delay::Delay,
    &quadratic_as_printed::QuadraticAsPrinted,
];

/// The paper's model, eq. 14, with the load-cell offset.
pub const PAPER: [&str; 5] = ["inertance", "viscous", "quadratic", "coulomb", "offset"];

pub fn lookup(id: &str) -> Option<&'static dyn Effect> {
    REGISTRY.iter().copied().find(|e| e.info().id == id)
}

/// The simplest `Device` laws, F = c·φ(ẍ, ẋ), evaluated by [`DevicePlan::force`] without a
/// dynamic call: in the link integrator, per Newton iteration, the paper's four terms took
/// 2.8 s of the bench's 16.8-s wasm diagnosis against 1.1 s natively (call_indirect, the
/// context built on wasm's shadow stack; profiles of 2026-12-20). Inline, the same bits, that
/// diagnosis took 10.5–11.6 s in Node against 15.6–16.6 s (two runs each, same session).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InlineLaw {
    /// c·ẍ (inertance, eq. 2).
    Acceleration,
    /// c·ẋ (viscous damping, eq. 13).
    Velocity,
    /// c·ẋ·|ẋ| (quadratic damping, eq. 12).
    VelocitySquared,
    /// c·tanh(ẋ/v_s) (Coulomb friction, eq. 8, [`smooth_sign`]).
    SmoothSign,
}

impl InlineLaw {
    #[inline(always)]
    pub fn force(self, c: f64, k: &Kinematics) -> f64 {
        match self {
            InlineLaw::Acceleration => c * k.a,
            InlineLaw::Velocity => c * k.v,
            InlineLaw::VelocitySquared => c * k.v * k.v.abs(),
            InlineLaw::SmoothSign => c * smooth_sign(k.v),
        }
    }
}

struct DeviceTerm<'a> {
    /// The law's [`InlineLaw`] and coefficient p[0], if it has one.
    inline: Option<(InlineLaw, f64)>,
    effect: &'a dyn Effect,
    params: &'a [f64],
    dep: [f64; MAX_READS],
    nd: usize,
    state: Option<&'a [f64]>,
}

/// [`Model::device_plan`].
pub struct DevicePlan<'a> {
    terms: Vec<DeviceTerm<'a>>,
    channel: &'a Channel,
}

impl DevicePlan<'_> {
    fn ctx<'b>(&'b self, t: &'b DeviceTerm, state: f64) -> Ctx<'b> {
        Ctx { channel: self.channel, dep: &t.dep[..t.nd], state }
    }

    /// Force of the `Device` laws at kinematics `k`, their states at sample `i`.
    #[inline]
    pub fn force(&self, k: &Kinematics, i: usize) -> f64 {
        let mut f = 0.0;
        for t in &self.terms {
            f += match t.inline {
                Some((law, c)) => law.force(c, k),
                None => t.effect.force(t.params, k, &self.ctx(t, t.state.map_or(0.0, |s| s[i]))),
            };
        }
        f
    }

    /// Adds the `Device` laws' force along a whole test to `out` ([`Effect::add_force_series`]),
    /// effect by effect; per sample the same sum, in the same order, as [`DevicePlan::force`].
    #[allow(clippy::too_many_arguments)]
    pub fn add_force_series(&self, t: &[f64], x: &[f64], v: &[f64], a: &[f64], freq: f64, out: &mut [f64]) {
        let n = out.len();
        for d in &self.terms {
            d.effect.add_force_series(d.params, &self.ctx(d, 0.0), d.state.map(|s| &s[..n]), t, x, v, a, freq, out);
        }
    }
}

/// What one test gives the force laws besides the kinematics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TestInfo<'a> {
    /// Main frequency of the test, Hz (`f` of custom effects).
    pub freq: f64,
    /// The motion of the tests run before this one on the rig, in the order they were loaded
    /// (empty: a test on its own). Stateful laws that carry their state from test to test
    /// ([`Effect::carry`]) integrate through these first.
    pub before: &'a [Motion],
    /// The measured force on the same samples as the kinematics, if there is one (empty when
    /// simulating): the link integrator places its sub-steps from it, so that where they go
    /// does not move with the parameters being fitted.
    pub measured: &'a [f64],
}

/// A test's actuator motion as stateful laws see it: time (s) and velocity ẋ (m/s), with its
/// speed moments for laws that follow cycle-averaged power.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Motion {
    pub t: Vec<f64>,
    pub v: Vec<f64>,
    /// [duration, ∫|ẋ| dt, ∫ẋ² dt, ∫|ẋ|³ dt] over the record, each sample held to the next.
    pub moments: [f64; 4],
}

impl Motion {
    pub fn new(t: Vec<f64>, v: Vec<f64>) -> Motion {
        let moments = speed_moments(&t, &v);
        Motion { t, v, moments }
    }
}

/// [duration, ∫|ẋ| dt, ∫ẋ² dt, ∫|ẋ|³ dt] of a record, each sample held to the next.
pub fn speed_moments(t: &[f64], v: &[f64]) -> [f64; 4] {
    let mut m = [0.0; 4];
    for i in 0..t.len().saturating_sub(1) {
        let (h, a) = (t[i + 1] - t[i], v[i].abs());
        m[0] += h;
        m[1] += h * a;
        m[2] += h * a * a;
        m[3] += h * a * a * a;
    }
    m
}

/// A device model: an ordered list of effects, the flat layout of their parameters and the
/// channel geometry the laws see.
#[derive(Clone)]
pub struct Model {
    effects: Vec<&'static dyn Effect>,
    /// Custom effects this model knows by name (in use or not): `with`, `parse_with` and the
    /// diagnosis's candidates find them here.
    known: Vec<&'static dyn Effect>,
    /// Per effect, offset of its parameters in the flat vector.
    offs: Vec<usize>,
    /// Per effect, what the hot loops need without a virtual call (law, parameter range, the
    /// flat indexes of the parameters it reads): filled with `offs`.
    slots: Vec<Slot>,
    channel: Channel,
}

/// Most parameters of other effects a law may read ([`Effect::reads`]).
pub const MAX_READS: usize = 4;

/// One effect's place in a [`Model`], looked up once when the model is built.
#[derive(Clone, Copy, Debug)]
struct Slot {
    law: Law,
    off: usize,
    len: usize,
    /// Flat index of each parameter read, `usize::MAX` when the model lacks it (reads 0).
    deps: [usize; MAX_READS],
    nd: usize,
}

impl Slot {
    #[inline]
    fn params<'a>(&self, params: &'a [f64]) -> &'a [f64] {
        &params[self.off..self.off + self.len]
    }
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.ids()).finish()
    }
}

impl Model {
    /// Parses `paper,turbulent`-style lists. Effects [`Effect::always_fitted`] (`offset`) are
    /// always included (SPEC). An effect
    /// that replaces another removes it. Duplicates are ignored.
    pub fn parse(list: &str) -> Result<Model, InputError> {
        Model::parse_with(list, &[])
    }

    /// As [`Model::parse`], with user-written effects (`NAME=EXPR` definitions, see
    /// [`custom`]) that the list may name and that the diagnosis tries as candidates.
    pub fn parse_with(list: &str, customs: &[String]) -> Result<Model, InputError> {
        let mut known: Vec<&'static dyn Effect> = Vec::new();
        for c in customs.iter().filter(|c| !c.trim().is_empty()) {
            let e = custom::define(c)?;
            if known.iter().any(|k| k.info().id == e.info().id) {
                return Err(InputError::new("custom", format!("two custom effects are named '{}'", e.info().id)));
            }
            known.push(e);
        }
        let mut ids: Vec<&str> = Vec::new();
        for raw in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            if raw == "paper" {
                ids.extend(PAPER);
            } else if lookup(raw).is_some() || known.iter().any(|k| k.info().id == raw) {
                ids.push(raw);
            } else {
                let mut names: Vec<&str> = REGISTRY.iter().map(|e| e.info().id).collect();
                names.extend(known.iter().map(|k| k.info().id));
                return Err(InputError::new(
                    "effects",
                    format!("unknown effect '{raw}' (known: paper, {}; write your own with --custom NAME=EXPR)", names.join(", ")),
                ));
            }
        }
        for e in REGISTRY.iter().filter(|e| e.always_fitted()) {
            if !ids.contains(&e.info().id) {
                ids.push(e.info().id);
            }
        }
        Ok(Model::build(&ids, known, Channel::default()))
    }

    /// Builds a model from known ids (unknown ids are skipped), applying `replaces`; a second
    /// `Link` effect replaces the first. Table 1 geometry.
    pub fn from_ids(ids: &[&str]) -> Model {
        Model::build(ids, Vec::new(), Channel::default())
    }

    /// A library effect, or a custom one this model knows, by id.
    pub fn known_effect(&self, id: &str) -> Option<&'static dyn Effect> {
        lookup(id).or_else(|| self.known.iter().copied().find(|k| k.info().id == id))
    }

    fn build(ids: &[&str], known: Vec<&'static dyn Effect>, channel: Channel) -> Model {
        let probe = Model { effects: Vec::new(), known, offs: Vec::new(), slots: Vec::new(), channel };
        let mut effects: Vec<&'static dyn Effect> = Vec::new();
        for id in ids {
            let Some(e) = probe.known_effect(id) else { continue };
            if effects.iter().any(|f| f.info().id == e.info().id) {
                continue;
            }
            if let Some(old) = e.info().replaces {
                // Two refinements of one law (`stribeck`, `friction_transition`) replace each other too.
                effects.retain(|f| f.info().id != old && f.info().replaces != Some(old));
            }
            if effects.iter().any(|f| f.info().replaces == Some(e.info().id)) {
                continue; // already replaced by a later refinement
            }
            if e.law() == Law::Link {
                effects.retain(|f| f.law() != Law::Link);
            }
            effects.push(e);
        }
        let mut m = Model { effects, ..probe };
        m.resolve_deps();
        m
    }

    fn resolve_deps(&mut self) {
        let names = self.param_names();
        let mut at = 0;
        self.offs = self
            .effects
            .iter()
            .map(|e| {
                let o = at;
                at += e.info().params.len();
                o
            })
            .collect();
        self.slots = self
            .effects
            .iter()
            .zip(&self.offs)
            .map(|(e, &off)| {
                let reads = e.reads();
                assert!(reads.len() <= MAX_READS, "{} reads more than {MAX_READS} parameters", e.info().id);
                let mut deps = [usize::MAX; MAX_READS];
                for (d, r) in deps.iter_mut().zip(reads) {
                    *d = names.iter().position(|n| n == r).unwrap_or(usize::MAX);
                }
                Slot { law: e.law(), off, len: e.info().params.len(), deps, nd: reads.len() }
            })
            .collect();
    }

    /// The same effects seeing geometry `g` (Re, De, heat capacity, priors).
    pub fn with_geometry(&self, g: &Geometry) -> Model {
        Model { channel: Channel::new(g), ..self.clone() }
    }

    pub fn channel(&self) -> &Channel {
        &self.channel
    }

    /// The model with one more effect (a library id or a custom effect it knows).
    pub fn with(&self, id: &str) -> Model {
        let mut ids = self.ids();
        ids.push(id);
        Model::build(&ids, self.known.clone(), self.channel)
    }

    /// The model with a custom effect defined by `text` added (and known).
    pub fn with_custom(&self, text: &str) -> Result<Model, InputError> {
        let e = custom::define(text)?;
        let mut known = self.known.clone();
        known.retain(|k| k.info().id != e.info().id);
        known.push(e);
        let mut ids = self.ids();
        ids.push(e.info().id);
        Ok(Model::build(&ids, known, self.channel))
    }

    /// The model without effect `id` (an effect always fitted, `offset`, stays).
    pub fn without(&self, id: &str) -> Model {
        let ids: Vec<&str> = self.effects.iter().filter(|e| e.info().id != id || e.always_fitted()).map(|e| e.info().id).collect();
        Model::build(&ids, self.known.clone(), self.channel)
    }

    pub fn ids(&self) -> Vec<&'static str> {
        self.effects.iter().map(|e| e.info().id).collect()
    }

    pub fn effects(&self) -> &[&'static dyn Effect] {
        &self.effects
    }

    /// Custom effects this model knows (in use or not).
    pub fn customs(&self) -> &[&'static dyn Effect] {
        &self.known
    }

    /// Effects that can be tried on top of this model (library candidates and known customs).
    pub fn candidates(&self) -> Vec<&'static str> {
        REGISTRY
            .iter()
            .chain(self.known.iter())
            .filter(|e| e.info().candidate)
            .map(|e| e.info().id)
            .filter(|id| !self.contains(id))
            .filter(|id| self.with(id).ids() != self.ids())
            .collect()
    }

    pub fn contains(&self, id: &str) -> bool {
        self.effects.iter().any(|e| e.info().id == id)
    }

    /// Flat parameter layout: (effect id, spec) in order.
    pub fn param_specs(&self) -> Vec<(&'static str, ParamSpec)> {
        self.effects.iter().flat_map(|e| e.info().params.iter().map(move |p| (e.info().id, *p))).collect()
    }

    pub fn param_names(&self) -> Vec<&'static str> {
        self.param_specs().into_iter().map(|(_, p)| p.name).collect()
    }

    /// Offset of each effect's parameters in the flat vector.
    pub fn offsets(&self) -> &[usize] {
        &self.offs
    }

    /// Parameters predicted by the geometry the model sees (argument kept for callers that
    /// pass their own derived values: b, C1, C2 are taken from it).
    pub fn prior(&self, derived: &Derived) -> Vec<f64> {
        let ch = if *derived == self.channel.derived { self.channel } else { Channel { derived: *derived, ..self.channel } };
        self.effects.iter().flat_map(|e| e.prior(&ch)).collect()
    }

    /// Sets `name` in a flat parameter vector.
    pub fn set_param(&self, params: &mut [f64], name: &str, value: f64) -> Result<(), InputError> {
        let i = self
            .param_names()
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| InputError::new(name, format!("not a parameter of this model (has: {})", self.param_names().join(", "))))?;
        if !value.is_finite() {
            return Err(InputError::new(name, "must be a finite number"));
        }
        params[i] = value;
        Ok(())
    }

    /// The link effect, if any, with its parameter offset.
    pub fn connection(&self) -> Option<(&'static dyn Effect, usize)> {
        self.effects.iter().zip(&self.slots).find(|(_, sl)| sl.law == Law::Link).map(|(e, sl)| (*e, sl.off))
    }

    /// Whether the force depends on the history (state, link or lag), not only on the
    /// kinematics of the same sample.
    pub fn has_memory(&self) -> bool {
        self.effects.iter().any(|e| {
            e.has_state()
                || match e.law() {
                    Law::Link | Law::Lag => true,
                    Law::Device | Law::Additive => false,
                }
        })
    }

    #[inline]
    fn dep_values(&self, i: usize, params: &[f64], buf: &mut [f64; MAX_READS]) -> usize {
        let sl = &self.slots[i];
        for (b, &k) in buf.iter_mut().zip(&sl.deps[..sl.nd]) {
            *b = if k == usize::MAX { 0.0 } else { params[k] };
        }
        sl.nd
    }

    fn ctx<'a>(&'a self, buf: &'a [f64; MAX_READS], nd: usize, state: f64) -> Ctx<'a> {
        Ctx { channel: &self.channel, dep: &buf[..nd], state }
    }

    /// Memoryless force at one sample: the `Device` laws with their state at its initial
    /// value, plus the `Additive` ones (no link, no lag).
    pub fn force(&self, params: &[f64], k: &Kinematics) -> f64 {
        let mut f = 0.0;
        let mut buf = [0.0; MAX_READS];
        for (i, (e, sl)) in self.effects.iter().zip(&self.slots).enumerate() {
            match sl.law {
                Law::Device | Law::Additive => {
                    let nd = self.dep_values(i, params, &mut buf);
                    f += e.force(sl.params(params), k, &self.ctx(&buf, nd, 0.0));
                }
                Law::Link | Law::Lag => {}
            }
        }
        f
    }

    /// State series of every stateful effect for one test (None for the others), started from
    /// what [`Effect::carry`] brings through the tests before it (`test.before`), else 0.
    pub fn states(&self, params: &[f64], test: &TestInfo, t: &[f64], v: &[f64]) -> Vec<Option<Vec<f64>>> {
        let mut buf = [0.0; MAX_READS];
        self.effects
            .iter()
            .zip(&self.slots)
            .enumerate()
            .map(|(i, (e, sl))| {
                if !e.has_state() {
                    return None;
                }
                let p = sl.params(params);
                let nd = self.dep_values(i, params, &mut buf);
                let kappa = e.carry(p);
                let mut start = 0.0;
                if kappa != 0.0 {
                    for m in test.before {
                        start = kappa * e.state_after(p, &self.ctx(&buf, nd, start), m);
                    }
                }
                let mut out = vec![0.0; t.len()];
                e.state_series(p, &self.ctx(&buf, nd, start), t, v, &mut out);
                Some(out)
            })
            .collect()
    }

    /// Force of effect number `j` alone at sample `i` of a test whose states are `states`.
    pub fn effect_force(&self, j: usize, params: &[f64], k: &Kinematics, states: &[Option<Vec<f64>>], i: usize) -> f64 {
        let e = self.effects[j];
        let mut buf = [0.0; MAX_READS];
        let nd = self.dep_values(j, params, &mut buf);
        let state = states[j].as_ref().map(|s| s[i]).unwrap_or(0.0);
        e.force(self.slots[j].params(params), k, &self.ctx(&buf, nd, state))
    }

    /// The `Device` laws of one test looked up once (parameter slices, dependencies, state
    /// series), in the model's order: what does not change along the test is not looked up
    /// again per sample (the link integrator evaluates them a few times per step).
    pub fn device_plan<'a>(&'a self, params: &'a [f64], states: &'a [Option<Vec<f64>>]) -> DevicePlan<'a> {
        let mut terms = Vec::new();
        for (j, (e, sl)) in self.effects.iter().zip(&self.slots).enumerate() {
            if sl.law == Law::Device {
                let mut dep = [0.0; MAX_READS];
                let nd = self.dep_values(j, params, &mut dep);
                let p = sl.params(params);
                let inline = e.inline_law().filter(|_| !e.has_state() && nd == 0).map(|law| (law, p[0]));
                terms.push(DeviceTerm { inline, effect: *e, params: p, dep, nd, state: states[j].as_deref() });
            }
        }
        DevicePlan { terms, channel: &self.channel }
    }

    /// Total lag of the force channel, s.
    pub fn delay(&self, params: &[f64]) -> f64 {
        self.effects.iter().zip(&self.slots).filter(|(_, sl)| sl.law == Law::Lag).map(|(e, sl)| e.delay(sl.params(params))).sum()
    }

    /// Total first-order low-pass time constant of the force channel, s.
    pub fn lowpass(&self, params: &[f64]) -> f64 {
        self.effects.iter().zip(&self.slots).filter(|(_, sl)| sl.law == Law::Lag).map(|(e, sl)| e.lowpass(sl.params(params))).sum()
    }

    /// What the force channel does to a force history: the low-pass, then the delay (the
    /// `Lag` effects; a linear operation, so it applies to basis columns as well).
    pub fn apply_lag(&self, params: &[f64], t: &[f64], f: &mut [f64]) {
        self.apply_lag_resolved(params, t, &[], f, &mut |_, _| 0.0);
    }

    /// [`Model::apply_lag`] with the force between samples where the velocity `v` reverses:
    /// `at(i, s)` is the force at fraction s ∈ (0, 1) of the interval (t[i−1], t[i]). A friction
    /// step falls between samples; the first-order hold would filter it as a ramp over the whole
    /// interval, wrong when τ_f is shorter than the sample step ([`lowpass_in_time_resolved`]).
    /// Empty `v`: no interval is resolved.
    pub fn apply_lag_resolved(&self, params: &[f64], t: &[f64], v: &[f64], f: &mut [f64], at: &mut dyn FnMut(usize, f64) -> f64) {
        let tf = self.lowpass(params);
        if tf > 0.0 {
            let n = f.len();
            lowpass_in_time_resolved(t, f, tf, &mut |i, buf| {
                if v.len() != n || v[i - 1] * v[i] > 0.0 {
                    return false;
                }
                let k = buf.len() - 1;
                for (j, b) in buf.iter_mut().enumerate().take(k).skip(1) {
                    *b = at(i, j as f64 / k as f64);
                }
                true
            });
        }
        let tau = self.delay(params);
        if tau != 0.0 {
            shift_in_time(t, f, tau);
        }
    }

    /// Additive measurement force (offset), N.
    pub fn measurement_offset(&self, params: &[f64]) -> f64 {
        let k = Kinematics::default();
        let none: Vec<Option<Vec<f64>>> = vec![None; self.effects.len()];
        (0..self.effects.len()).filter(|&j| self.slots[j].law == Law::Additive).map(|j| self.effect_force(j, params, &k, &none, 0)).sum()
    }

    /// Measured force along one test's displacement history (x, ẋ, ẍ given; uniform or not),
    /// written to `out`: device laws with their states, simulated through the link if there is
    /// one, lagged, plus the additive terms. The history starts at rest state (ΔT = 0 or as
    /// carried in from `test.before`, the link relaxed at the first sample's force); the laws
    /// see time from the first sample.
    #[allow(clippy::too_many_arguments)]
    pub fn force_series(&self, params: &[f64], test: &TestInfo, t: &[f64], x: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        let n = t.len();
        if n == 0 {
            return;
        }
        let states = self.states(params, test, t, v);
        match self.connection() {
            None => {
                // Effect by effect over the whole test (per sample the sum of DevicePlan::force,
                // so the same bits).
                let (t, x, v, a, out) = (&t[..n], &x[..n], &v[..n], &a[..n], &mut out[..n]);
                out.fill(0.0);
                let plan = self.device_plan(params, &states);
                plan.add_force_series(t, x, v, a, test.freq, out);
                // Between samples the device law is evaluated where ẋ reverses (friction steps).
                self.apply_lag_resolved(params, t, v, out, &mut |i, s| {
                    plan.force(&kinematics_between(t, x, v, a, i, s, t[0], test.freq), i)
                });
            }
            Some((conn, o)) => {
                let cp = &params[o..o + conn.info().params.len()];
                simulate_connection(self, params, &states, conn, cp, test, t, x, v, a, out);
                self.apply_lag(params, t, out);
            }
        }
        let off = self.measurement_offset(params);
        if off != 0.0 {
            out.iter_mut().for_each(|f| *f += off);
        }
    }

    /// The first sample of a test where the force at `params` is not finite (a custom
    /// expression dividing by zero, ln of a negative number, …): (time, x, v, a).
    pub fn first_non_finite(
        &self,
        params: &[f64],
        test: &TestInfo,
        t: &[f64],
        x: &[f64],
        v: &[f64],
        a: &[f64],
    ) -> Option<(f64, f64, f64, f64)> {
        let mut out = vec![0.0; t.len()];
        self.force_series(params, test, t, x, v, a, &mut out);
        out.iter().position(|f| !f.is_finite()).map(|i| (t[i] - t[0], x[i], v[i], a[i]))
    }
}

/// First-order low-pass τ·ẏ + y = f, exact for f linear between samples (first-order hold),
/// started at y = f(t0).
pub fn lowpass_in_time(t: &[f64], f: &mut [f64], tau: f64) {
    lowpass_in_time_resolved(t, f, tau, &mut |_, _| false);
}

/// Sub-steps of an interval resolved by [`lowpass_in_time_resolved`].
pub const LAG_SUBSTEPS: usize = 16;

/// [`lowpass_in_time`] where `inner(i, buf)` may give the input inside the interval
/// (t[i−1], t[i]): it fills `buf[1..K]` (K = [`LAG_SUBSTEPS`], buf[j] at fraction j/K) and
/// returns true; the hold is then linear between those points.
pub fn lowpass_in_time_resolved(t: &[f64], f: &mut [f64], tau: f64, inner: &mut dyn FnMut(usize, &mut [f64]) -> bool) {
    if f.len() < 2 {
        return;
    }
    // One exact first-order-hold step of length h from input u0 to u1.
    let step = |y: f64, u0: f64, u1: f64, h: f64| {
        let e = (-h / tau).exp();
        e * y + (1.0 - e) * u0 + (u1 - u0) * (1.0 - tau * (1.0 - e) / h)
    };
    let mut buf = [0.0; LAG_SUBSTEPS + 1];
    let mut y = f[0];
    let mut prev = f[0];
    for i in 1..f.len() {
        let h = t[i] - t[i - 1];
        let u = f[i];
        if inner(i, &mut buf) {
            buf[0] = prev;
            buf[LAG_SUBSTEPS] = u;
            let hs = h / LAG_SUBSTEPS as f64;
            for w in buf.windows(2) {
                y = step(y, w[0], w[1], hs);
            }
        } else {
            y = step(y, prev, u, h);
        }
        prev = u;
        f[i] = y;
    }
}

/// Kinematics at fraction s of the interval (t[i−1], t[i]): ẋ and ẍ linear, x the cubic
/// Hermite through x and ẋ at both ends; time from `t0`.
#[allow(clippy::too_many_arguments)]
pub fn kinematics_between(t: &[f64], x: &[f64], v: &[f64], a: &[f64], i: usize, s: f64, t0: f64, freq: f64) -> Kinematics {
    let h = t[i] - t[i - 1];
    let (s2, s3) = (s * s, s * s * s);
    let xs =
        (2.0 * s3 - 3.0 * s2 + 1.0) * x[i - 1] + (s3 - 2.0 * s2 + s) * h * v[i - 1] + (3.0 * s2 - 2.0 * s3) * x[i] + (s3 - s2) * h * v[i];
    Kinematics { t: t[i - 1] + s * h - t0, x: xs, v: v[i - 1] + s * (v[i] - v[i - 1]), a: a[i - 1] + s * (a[i] - a[i - 1]), f: freq }
}

/// Replaces f(t) by f(t − τ) (linear interpolation on the record's own times; held at the ends).
pub fn shift_in_time(t: &[f64], f: &mut [f64], tau: f64) {
    let n = t.len();
    if n < 2 {
        return;
    }
    let src = f.to_vec();
    let mut j = 0usize;
    for i in 0..n {
        let ts = t[i] - tau;
        f[i] = if ts <= t[0] {
            src[0]
        } else if ts >= t[n - 1] {
            src[n - 1]
        } else {
            while j + 1 < n - 1 && t[j + 1] < ts {
                j += 1;
            }
            while j > 0 && t[j] > ts {
                j -= 1;
            }
            let w = (ts - t[j]) / (t[j + 1] - t[j]);
            src[j] * (1.0 - w) + src[j + 1] * w
        };
    }
}

/// ω·h below which one BDF2 step resolves the link's resonance; backward Euler above.
const LINK_RESOLVED: f64 = 0.3;
/// Largest ratio of a step to the one before it for variable-step BDF2 (zero-stable below
/// 1 + √2); larger ratios take a backward-Euler step.
const BDF2_MAX_RATIO: f64 = 2.0;

/// State of the link integrator: deflection e, its rate ė, the Maxwell arm's deflection q.
#[derive(Clone, Copy, Debug, Default)]
struct LinkState {
    e: f64,
    u: f64,
    q: f64,
    /// ü, the rate of u at this state (from the step that reached it; 0 at the start).
    ud: f64,
}

/// The deflection at which a link carries force `f` (Newton from `e`, steps ≤ 1 mm), ė = 0.
fn link_deflection(conn: &dyn Effect, cp: &[f64], f: f64, mass: f64, mut e: f64) -> f64 {
    for _ in 0..80 {
        let (fc, fe, _) = conn.connection(cp, e, 0.0, mass);
        let de = (f - fc) / max(fe, 1e-3);
        e += de.clamp(-1e-3, 1e-3);
        if de.abs() < 1e-15 {
            break;
        }
    }
    e
}

/// The device terminal y = x − e behind a connection: M·ÿ + G(ẏ) = F_c(e, ė) + km·q, where M
/// is the inertance (the law's coefficient of ÿ), G the rest of the device law and q the
/// deflection of the link's Maxwell arm, if any ([`Effect::maxwell_arm`]: q̇ = ė − q/τ).
/// Written for the deflection e with the actuator's ẋ, ẍ as input (M·ë = M·ẍ + G(ẋ − ė) − F),
/// so measured displacement noise enters only through the smoothed derivatives, as in the
/// memoryless model. Variable-step BDF2 or backward Euler (both L-stable, so stiff friction
/// and stiff contacts do not ring), Newton on ė with a bisection guard; q, linear, is advanced
/// implicitly with the same step. Sample intervals are cut into sub-steps (the kinematics
/// between samples as [`kinematics_between`]): all of them when simulating, those
/// [`fine_intervals`] marks from the measured force when fitting. Windows placed at the
/// model's own contact events instead (commit 49e919d) moved with the parameters, so the force
/// jumped with them and the fit of mystery-g stalled at 0.0101 against a floor of 0.0020.
#[allow(clippy::too_many_arguments)]
fn simulate_connection(
    m: &Model,
    params: &[f64],
    states: &[Option<Vec<f64>>],
    conn: &dyn Effect,
    cp: &[f64],
    test: &TestInfo,
    t: &[f64],
    x: &[f64],
    v: &[f64],
    a: &[f64],
    out: &mut [f64],
) {
    let n = t.len();
    // Device force G (inertia left out) at sample i with link deflection e and rate u.
    let plan = m.device_plan(params, states);
    let g = |i: usize, tr: f64, xa: f64, va: f64, e: f64, u: f64| {
        plan.force(&Kinematics { t: tr, x: xa - e, v: va - u, a: 0.0, f: test.freq }, i)
    };
    let gs = |i: usize, e: f64, u: f64| g(i, t[i] - t[0], x[i], v[i], e, u);
    let unit = Kinematics { t: 0.0, x: x[0], v: v[0], a: 1.0, f: test.freq };
    let mass = (plan.force(&unit, 0) - gs(0, 0.0, 0.0)).max(0.0);
    let (km, tau) = conn.maxwell_arm(cp).unwrap_or((0.0, f64::INFINITY));
    let force = |s: &LinkState| conn.connection(cp, s.e, s.u, mass).0 + km * s.q;
    // Start: device moves with the actuator; the link carries the device force (quasi-static).
    let e0 = link_deflection(conn, cp, mass * a[0] + gs(0, 0.0, 0.0), mass, 0.0);
    // The link's stiffness at the test's force level (the largest rigid-drive force, sampled
    // along the test), Maxwell arm included: the integrator is chosen from it once per test,
    // not from the current state, so the force is continuous in the parameters.
    let stride = (n / 256).max(1);
    let f_level = (0..n).step_by(stride).fold(0.0f64, |f, i| f.max((mass * a[i] + gs(i, 0.0, 0.0)).abs()));
    let k_link = [f_level, -f_level]
        .into_iter()
        .map(|f| conn.connection(cp, link_deflection(conn, cp, f, mass, e0), 0.0, mass).1)
        .fold(0.0f64, f64::max)
        + km;
    let omega = if mass > 0.0 { (k_link / mass).sqrt() } else { f64::INFINITY };
    // dG/dẏ (ẏ = ẋ − ė, the device's velocity) by a difference, kept from step to step and
    // taken again only where ẏ has moved by more than a tenth of the friction smoothing speed
    // and by more than SLOPE_REUSE of itself since: Newton needs a slope, not an exact one (its
    // bracket guards it), and away from a reversal the law's slope changes slowly with ẏ.
    let slope = std::cell::Cell::new((f64::NAN, 0.0));
    // One implicit solve y⁺ = Y0 + β·ẏ⁺ (for e, ė and q) at the actuator kinematics (tr, xa, va,
    // aa) of sample i, Newton from `guess`.
    #[allow(clippy::too_many_arguments)]
    let solve =
        |e0: f64, u0: f64, q0: f64, beta: f64, guess: f64, span_u: f64, i: usize, tr: f64, xa: f64, va: f64, aa: f64| -> LinkState {
            // q⁺ = q0 + β·(u⁺ − q⁺/τ), linear in u⁺.
            let relax = 1.0 / (1.0 + beta / tau);
            let resid = |un: f64| -> (f64, f64) {
                let en = e0 + beta * un;
                let (fc, fe, fed) = conn.connection(cp, en, un, mass);
                let qn = (q0 + beta * un) * relax;
                let gw = g(i, tr, xa, va, en, un);
                let (at, mut gd) = slope.get();
                let yd = va - un;
                if !((yd - at).abs() <= max(0.1 * FRICTION_SMOOTHING_SPEED, SLOPE_REUSE * yd.abs())) {
                    let du = 1e-7 * (1.0 + va.abs() + un.abs());
                    gd = (gw - g(i, tr, xa, va, en, un + du)) / du;
                    slope.set((yd, gd));
                }
                let fu = beta * fe + fed + km * beta * relax;
                (mass * (un - u0) - beta * (mass * aa + gw - fc - km * qn), mass + beta * (gd + fu))
            };
            let un = solve_monotone(resid, guess, (va.abs() + span_u.abs()) * 2.0 + 1e-3);
            LinkState { e: e0 + beta * un, u: un, q: (q0 + beta * un) * relax, ud: (un - u0) / beta }
        };
    // The kinematics at fraction s of interval i (s = 1: the sample itself).
    let kin_at = |i: usize, s: f64| -> (f64, f64, f64, f64) {
        if s >= 1.0 {
            (t[i] - t[0], x[i], v[i], a[i])
        } else {
            let kn = kinematics_between(t, x, v, a, i, s, t[0], test.freq);
            (kn.t, kn.x, kn.v, kn.a)
        }
    };
    // One step of length h from `cur` (the step before it from `prev`, of length hp; hp = 0:
    // none) over fractions (s0, s1] of interval i; `sub`: a sub-step of a cut interval.
    #[allow(clippy::too_many_arguments)]
    let step = |cur: &LinkState, prev: &LinkState, hp: f64, h: f64, i: usize, s0: f64, s1: f64, sub: bool| -> LinkState {
        let (tr, xa, va, aa) = kin_at(i, s1);
        let resolved = omega * h < LINK_RESOLVED;
        if sub && resolved {
            // Sub-steps (impacts, the ringing after them): TR-BDF2 (Bank et al. 1985, γ = 2 − √2),
            // a trapezoidal stage to t + γh, then BDF2 through t, t + γh, t + h. L-stable and
            // second order like BDF2, with a quarter of its phase error at the same step
            // (ω·h = 0.146: frequency 0.9991 against 0.9931 of the true one) for two solves: a
            // Hertz contact ringing at 100 Hz through 60 ms of contact kept BDF2's phase error
            // (backlash_hertz at the rig's own law: 287 N rms at 5 Hz with 0.25 ms BDF2
            // sub-steps, 78 N at 0.125 ms, 40 N with TR-BDF2 at 0.25 ms; measured 2026-12-20).
            const G: f64 = 2.0 - std::f64::consts::SQRT_2;
            let b1 = 0.5 * G * h;
            let (tg, xg, vg, ag) = kin_at(i, s0 + G * (s1 - s0));
            let qd = cur.u - cur.q / tau;
            let guess = cur.u + b1 * cur.ud;
            let mid = solve(cur.e + b1 * cur.u, cur.u + b1 * cur.ud, cur.q + b1 * qd, b1, guess, cur.u, i, tg, xg, vg, ag);
            let ca = 1.0 / (G * (2.0 - G));
            let cb = (1.0 - G) * (1.0 - G) * ca;
            let b2 = (1.0 - G) / (2.0 - G) * h;
            let guess = cur.u + (mid.u - cur.u) / G;
            let mut out =
                solve(ca * mid.e - cb * cur.e, ca * mid.u - cb * cur.u, ca * mid.q - cb * cur.q, b2, guess, cur.u, i, tr, xa, va, aa);
            // ud from the stage's own relation (exact at convergence).
            out.ud = (out.u - (ca * mid.u - cb * cur.u)) / b2;
            return out;
        }
        // BDF2 (variable step, ratio w = h/hp) where the step resolves the link's resonance,
        // backward Euler elsewhere (first step, large step changes, stiff links: it damps what
        // a step cannot resolve instead of ringing): y⁺ = Y0 + β·ẏ⁺ for e, ė and q.
        let bdf2 = resolved && hp > 0.0 && h <= BDF2_MAX_RATIO * hp;
        let (c0, c1, beta) = if bdf2 {
            let w = h / hp;
            let d = 1.0 + 2.0 * w;
            ((1.0 + w) * (1.0 + w) / d, w * w / d, h * (1.0 + w) / d)
        } else {
            (1.0, 0.0, h)
        };
        // Newton from the linear extrapolation of ė (within a step's change of it).
        let guess = if hp > 0.0 { cur.u + (cur.u - prev.u) * min(h / hp, 1.0) } else { cur.u };
        solve(c0 * cur.e - c1 * prev.e, c0 * cur.u - c1 * prev.u, c0 * cur.q - c1 * prev.q, beta, guess, cur.u, i, tr, xa, va, aa)
    };
    let mut cur = LinkState { e: e0, ..Default::default() };
    let (mut prev, mut hp) = (cur, 0.0);
    out[0] = force(&cur);
    // Sub-steps: in every interval when simulating (nothing measured: the truth, resolved);
    // when fitting, in the intervals the measured force marks ([`fine_intervals`]), the same
    // for every parameter vector. None where one step already resolves the link.
    let h_mean = (t[n - 1] - t[0]) / (n - 1).max(1) as f64;
    let substeps = |length: f64| ((h_mean / length).ceil() as usize).clamp(1, 64);
    let (fine, k_sub) = if omega * h_mean <= LINK_OMEGA_STEP {
        (vec![false; n], 1)
    } else if test.measured.len() == n {
        (fine_intervals(test.measured, t, v), substeps(LINK_SUBSTEP))
    } else {
        (vec![true; n], substeps(LINK_SUBSTEP_SIMULATED))
    };
    for i in 1..n {
        let h = t[i] - t[i - 1];
        let k = if fine[i] { k_sub } else { 1 };
        let hs = h / k as f64;
        for j in 1..=k {
            let s1 = if j == k { 1.0 } else { j as f64 / k as f64 };
            let next = step(&cur, &prev, hp, hs, i, (j - 1) as f64 / k as f64, s1, k > 1);
            (prev, cur, hp) = (cur, next, hs);
        }
        out[i] = force(&cur);
    }
}

/// Longest sub-step in the intervals the measured force marks, when fitting a link, s
/// ([`fine_intervals`]): 5 sub-steps at 1 kHz, 10 at 500 Hz (from the sample rate, not from the
/// parameters). Measured on the second generator at 1 kHz (2026-12-19): 4 sub-steps against 8
/// gave backlash_hertz 0.0084 against 0.0070, series_zener 0.0027 against 0.0026, at half the
/// cost; with TR-BDF2 sub-steps (2026-12-20) backlash_hertz (paper,backlash,friction_transition)
/// 0.00176 with 4, 0.00163 with 5, 0.00158 with 6, 0.00159 with 8 (noise floor 0.00113).
pub const LINK_SUBSTEP: f64 = 2.0e-4;
/// Longest sub-step when a link is simulated (no measured force), s: every interval is cut,
/// so the data the lab makes are the law resolved, not the fit's discretisation of it.
pub const LINK_SUBSTEP_SIMULATED: f64 = 1.25e-4;
/// Relative change of the device's velocity within which the link integrator's Newton reuses
/// the device law's slope dG/dẏ.
const SLOPE_REUSE: f64 = 0.05;
/// ω·h at or below which the link integrator takes one step per interval (ω the link's
/// resonance with the inertance at the test's force level, h the mean sample interval).
pub const LINK_OMEGA_STEP: f64 = 0.05;
/// |F| below this fraction of the test's largest measured force marks an interval where a gap
/// may be crossed or a contact made ([`fine_intervals`]).
pub const FINE_FORCE_BAND: f64 = 0.15;
/// How long after a marked sample the intervals stay sub-stepped, s: the impact and the
/// ringing that follows, which single steps would damp. A series link of 3e7 N/m at ζ ≈ 0.1
/// rings at 45 Hz for 0.17 s before it has decayed to 1 %. The lab's own 500 Hz campaigns
/// (tests/identify_diagnosis.rs) refitted to 1.48× (series stiffness) and 2.49× (backlash) their
/// noise with 50 ms and 4 sub-steps, to 1.04× and 1.18× with 0.2 s and 8 (measured 2026-12-19).
pub const FINE_RING: f64 = 0.2;

/// Which sample intervals (i−1, i) the link integrator cuts into sub-steps while fitting, from
/// the measured force alone, so that the discretisation does not move with the parameters
/// being fitted (windows placed at the model's own contact events did, and the fit stalled:
/// commit 49e919d). Marked: the start (the link starts relaxed, not in its periodic state);
/// where the force is near zero (|F| < [`FINE_FORCE_BAND`] of its largest: a gap being crossed,
/// a contact made, a bounce); where the actuator's velocity reverses (friction steps); each with
/// the [`FINE_RING`] s after it. Non-finite samples (a run-in with no record behind it) count as
/// near zero.
pub fn fine_intervals(measured: &[f64], t: &[f64], v: &[f64]) -> Vec<bool> {
    let n = t.len().min(measured.len()).min(v.len());
    let amp = measured[..n].iter().filter(|f| f.is_finite()).fold(0.0f64, |m, f| max(m, f.abs()));
    let near = |f: f64| !(f.abs() >= FINE_FORCE_BAND * amp);
    let mut fine = vec![false; n];
    let mut until = t.first().map_or(f64::NEG_INFINITY, |t0| t0 + FINE_RING);
    for i in 1..n {
        if near(measured[i]) || near(measured[i - 1]) || (v[i] > 0.0) != (v[i - 1] > 0.0) {
            until = t[i] + FINE_RING;
        }
        fine[i] = t[i] <= until;
    }
    fine
}

/// Root of an increasing function r(w) (value, slope): Newton from `w0`, kept inside the
/// bracket its own iterates build (steps limited to ±`span` until both sides are known),
/// bisection when Newton leaves it; to a step of 1e-10·(1 + |w|).
fn solve_monotone(r: impl Fn(f64) -> (f64, f64), w0: f64, span: f64) -> f64 {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut w = w0;
    for _ in 0..100 {
        let (f, d) = r(w);
        if f == 0.0 {
            return w;
        }
        if f > 0.0 {
            hi = w;
        } else {
            lo = w;
        }
        let mut next = if d > 0.0 { w - f / d } else { f64::NAN };
        if !next.is_finite() || (next - w).abs() > span {
            next = w - span.copysign(f);
        }
        if !(next > lo && next < hi) {
            next = if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { w - span.copysign(f) };
        }
        if (next - w).abs() <= 1e-10 * (1.0 + w.abs()) || (hi - lo) <= 1e-14 * (1.0 + w.abs()) {
            return next;
        }
        w = next;
    }
    w
}

/// sign(v) regularised as tanh(v/v_s): smooth, odd, |error| < 1e-4·f0 beyond 5·v_s.
/// v_s = 1e-4 m/s is 0.25 % of the slowest bench speed in the paper (4 mm/s, Fig. 4).
pub const FRICTION_SMOOTHING_SPEED: f64 = 1e-4;

pub fn smooth_sign(v: f64) -> f64 {
    // Identical to tanh(v/v_s); the libm call is skipped where it is ±1 (|v| > 1.9 mm/s).
    crate::numerics::tanh(v / FRICTION_SMOOTHING_SPEED)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inerter::Geometry;

    #[test]
    fn every_inline_law_is_its_effects_force_bit_for_bit() {
        let ch = Channel::default();
        let inline: Vec<_> = REGISTRY.iter().filter_map(|e| e.inline_law().map(|l| (*e, l))).collect();
        assert_eq!(inline.len(), 4, "inertance, viscous, quadratic, coulomb");
        for (e, law) in inline {
            assert!(!e.has_state() && e.reads().is_empty(), "{}", e.info().id);
            let mut p = e.prior(&ch);
            for (j, &c) in [0.0, 1.3, -7.5e3, 4.01e3].iter().enumerate() {
                p[0] = c;
                for i in 0..500 {
                    let s = (i as f64 * 0.37 + j as f64).sin();
                    let k = Kinematics { t: i as f64 * 1e-3, x: 0.02 * s, v: 3e-3 * s * s.abs().powf(3.0 * s.abs()), a: -9.0 * s, f: 2.5 };
                    let cx = Ctx { channel: &ch, dep: &[], state: 0.0 };
                    assert_eq!(e.force(&p, &k, &cx).to_bits(), law.force(c, &k).to_bits(), "{} at {k:?}", e.info().id);
                }
            }
        }
        // The plan evaluates them inline, in the same order, the others by their dynamic call.
        let m = Model::parse("paper,turbulent").unwrap();
        let params = m.prior(&Geometry::default().derive().unwrap());
        let states = vec![None; m.effects.len()];
        let plan = m.device_plan(&params, &states);
        assert_eq!((plan.terms.len(), plan.terms.iter().filter(|t| t.inline.is_some()).count()), (5, 4));
        let k = Kinematics { t: 0.1, x: 0.003, v: -2e-4, a: 0.7, f: 1.0 };
        assert_eq!(plan.force(&k, 0), m.force(&params, &k));
    }

    #[test]
    fn paper_model_has_eq14_parameters_with_geometry_prior() {
        let m = Model::parse("paper").unwrap();
        assert_eq!(m.param_names(), vec!["b", "c2", "c1", "f0", "f_off"]);
        let d = Geometry::default().derive().unwrap();
        let p = m.prior(&d);
        assert!((p[0] - d.b).abs() < 1e-9 && (p[1] - d.c2).abs() < 1e-9 && (p[2] - d.c1).abs() < 1e-9);
        assert_eq!(p[3], 400.0);
    }

    #[test]
    fn eq14_force_by_hand() {
        let m = Model::parse("paper").unwrap();
        let p = [370.0, 4000.0, 790.0, 400.0, 5.0];
        let k = Kinematics { t: 0.0, x: 0.0, v: -0.1, a: 2.0, f: 0.0 };
        let expect = 370.0 * 2.0 + 4000.0 * -0.1 + 790.0 * -0.1 * 0.1 - 400.0 + 5.0;
        assert!((m.force(&p, &k) - expect).abs() < 1e-6);
    }

    #[test]
    fn unknown_effect_is_refused_and_offset_always_fitted() {
        assert!(Model::parse("paper,nonsense").unwrap_err().reason.contains("nonsense"));
        assert_eq!(Model::parse("inertance").unwrap().ids(), vec!["inertance", "offset"]);
    }

    #[test]
    fn an_effect_always_fitted_is_in_every_model_and_survives_without() {
        let always: Vec<&str> = REGISTRY.iter().filter(|e| e.always_fitted()).map(|e| e.info().id).collect();
        assert_eq!(always, vec!["offset"]);
        let m = Model::parse("inertance,viscous").unwrap();
        assert!(m.contains("offset") && m.without("offset").contains("offset"));
        assert_eq!(m.without("viscous").ids(), vec!["inertance", "offset"]);
    }

    #[test]
    fn a_custom_effect_is_named_fitted_like_any_effect_and_kept_through_with_and_without() {
        let m = Model::parse_with("paper,gas", &["gas=k*x+k3*x^3".to_string()]).unwrap();
        assert_eq!(m.ids(), vec!["inertance", "viscous", "quadratic", "coulomb", "offset", "gas"]);
        assert!(m.param_names().contains(&"gas.k3"));
        let base = m.without("gas");
        assert!(!base.contains("gas") && base.candidates().contains(&"gas"));
        assert_eq!(base.with("gas").ids(), m.ids());
        let mut p = m.prior(&m.channel().derived);
        m.set_param(&mut p, "gas.k", 1000.0).unwrap();
        let k = Kinematics { t: 0.0, x: 0.01, v: 0.0, a: 0.0, f: 1.0 };
        let without = base.force(&p[..p.len() - 2], &k);
        assert!((m.force(&p, &k) - without - 10.0).abs() < 1e-9);
        assert!(Model::parse_with("paper,gas", &[]).unwrap_err().reason.contains("--custom"));
        assert!(Model::parse_with("paper", &["gas=k*x".into(), "gas=q*v".into()]).is_err());
    }

    fn sine(n: usize, f: f64, amp: f64, rate: f64) -> [Vec<f64>; 4] {
        let w = 2.0 * std::f64::consts::PI * f;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
        let x = t.iter().map(|t| amp * (w * t).sin()).collect();
        let v = t.iter().map(|t| amp * w * (w * t).cos()).collect();
        let a = t.iter().map(|t| -amp * w * w * (w * t).sin()).collect();
        [t, x, v, a]
    }

    /// Fitting, the link is sub-stepped only where the measured force marks it: that must give
    /// what sub-stepping every interval gives (a test that fails if the windows miss the
    /// impacts: marking only the reversals is far further off), and the force must move
    /// smoothly with the gap (windows placed at the model's own events made it jump). A 1 Hz
    /// backlash test, 0.2 mm gap, 1e8 N/m, ζ = 0.2 (the prior; the contact rings at 83 Hz).
    #[test]
    fn link_sub_steps_come_from_the_data_resolve_the_impacts_and_keep_the_force_smooth_in_the_parameters() {
        let [t, x, v, a] = sine(2001, 1.0, 0.02, 1000.0);
        let m = Model::parse("paper,backlash").unwrap();
        let mut p = m.prior(&Geometry::default().derive().unwrap());
        m.set_param(&mut p, "delta", 2e-4).unwrap();
        let mut sim = vec![0.0; t.len()];
        m.force_series(&p, &TestInfo::default(), &t, &x, &v, &a, &mut sim);
        let rms = |f: &[f64]| (f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64).sqrt();
        let dist = |f: &[f64], g: &[f64]| rms(&f.iter().zip(g).map(|(a, b)| a - b).collect::<Vec<_>>());
        let fitted = |p: &[f64], measured: &[f64]| {
            let mut f = vec![0.0; t.len()];
            m.force_series(p, &TestInfo { measured, ..TestInfo::default() }, &t, &x, &v, &a, &mut f);
            f
        };
        let fine = fine_intervals(&sim, &t, &v);
        let share = fine.iter().filter(|&&b| b).count() as f64 / t.len() as f64;
        assert!(share > 0.2 && share < 0.9, "sub-stepped share {share}");
        // Every interval marked (non-finite "measured" samples count as near zero), only the
        // start and the reversals (a measured force far from zero), and the data's windows.
        let every = fitted(&p, &vec![f64::NAN; t.len()]);
        let reversals = fitted(&p, &vec![1e9; t.len()]);
        let windowed = fitted(&p, &sim);
        let (w, r) = (dist(&windowed, &every), dist(&reversals, &every));
        assert!(w < 0.002 * rms(&sim), "windows off by {w} N rms against {} N", rms(&sim));
        assert!(r > 10.0 * w, "reversals only {r} N rms against windows {w} N");
        // Gap swept in steps of 0.1 µm: each step changes the force by about the same amount.
        let j = m.param_names().iter().position(|n| *n == "delta").unwrap();
        let forces: Vec<Vec<f64>> = (0..12)
            .map(|k| {
                let mut q = p.clone();
                q[j] = 2e-4 + k as f64 * 1e-7;
                fitted(&q, &sim)
            })
            .collect();
        let steps: Vec<f64> = forces.windows(2).map(|w| dist(&w[0], &w[1])).collect();
        let mut sorted = steps.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        assert!(median > 0.0 && sorted[sorted.len() - 1] < 3.0 * median, "force steps along δ: {steps:?}");
        eprintln!("share {share:.2}, windows {w:.3} N, reversals only {r:.1} N, of {:.0} N rms; steps {steps:.3?}", rms(&sim));
    }

    #[test]
    fn a_very_stiff_series_spring_changes_nothing_and_a_soft_one_raises_apparent_inertance() {
        let [t, x, v, a] = sine(3001, 10.0, 0.005, 1000.0);
        let base = Model::parse("paper").unwrap();
        let p = base.prior(&Geometry::default().derive().unwrap());
        let mut f0 = vec![0.0; t.len()];
        base.force_series(&p, &TestInfo::default(), &t, &x, &v, &a, &mut f0);
        let m = base.with("series_stiffness");
        let mut q = m.prior(&Geometry::default().derive().unwrap());
        m.set_param(&mut q, "ks", 1e10).unwrap();
        m.set_param(&mut q, "cs", 0.0).unwrap();
        let mut f1 = vec![0.0; t.len()];
        m.force_series(&q, &TestInfo::default(), &t, &x, &v, &a, &mut f1);
        let amp = |f: &[f64]| f[1000..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let rms = |f: &[f64]| (f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64).sqrt();
        let diff: Vec<f64> = f0.iter().zip(&f1).map(|(a, b)| a - b).collect();
        // Equal but for single samples at friction reversals (the connection sticks for a step).
        assert!(rms(&diff) < 0.02 * rms(&f0), "{} {}", rms(&diff), rms(&f0));
        // ks = 2·b·ω²: b_eq = b/(1 − bω²/ks) ≈ 2b, the inertia force roughly doubles.
        let b = p[0];
        let ks = 2.0 * b * (2.0 * std::f64::consts::PI * 10.0f64).powi(2);
        m.set_param(&mut q, "ks", ks).unwrap();
        m.force_series(&q, &TestInfo::default(), &t, &x, &v, &a, &mut f1);
        assert!(amp(&f1) > 1.5 * amp(&f0), "{} {}", amp(&f1), amp(&f0));
    }

    #[test]
    fn delay_shifts_the_force_and_thermal_lowers_the_damping_over_a_test() {
        let [t, x, v, a] = sine(2001, 5.0, 0.01, 1000.0);
        let m = Model::parse("paper,delay").unwrap();
        let mut p = m.prior(&Geometry::default().derive().unwrap());
        let mut f0 = vec![0.0; t.len()];
        m.force_series(&p, &TestInfo::default(), &t, &x, &v, &a, &mut f0);
        m.set_param(&mut p, "tau", 0.003).unwrap();
        let mut f1 = vec![0.0; t.len()];
        m.force_series(&p, &TestInfo::default(), &t, &x, &v, &a, &mut f1);
        for i in 10..t.len() {
            assert!((f1[i] - f0[i - 3]).abs() < 1e-9);
        }
        let m = Model::parse("paper,thermal").unwrap();
        let mut p = m.prior(&Geometry::default().derive().unwrap());
        m.set_param(&mut p, "beta", 0.5).unwrap();
        let st = m.states(&p, &TestInfo::default(), &t, &v);
        let dt = st.iter().flatten().next().unwrap();
        assert!(dt[0] == 0.0 && dt[2000] > dt[1000] && dt[1000] > 0.0);
    }

    #[test]
    fn every_effect_is_documented_with_bounded_params() {
        for e in REGISTRY {
            let i = e.info();
            assert!(!i.explanation.is_empty() && !i.fingerprint.is_empty() && !i.reference.is_empty(), "{}", i.id);
            for p in i.params {
                assert!(p.lower < p.upper, "{}.{}", i.id, p.name);
            }
        }
        // Parameter names are unique, except between an effect and the one it replaces, or two
        // that replace the same one (they never sit in one model).
        for a in REGISTRY {
            for b in REGISTRY {
                let (ia, ib) = (a.info(), b.info());
                let siblings = ia.replaces.is_some() && ia.replaces == ib.replaces;
                if ia.id >= ib.id || ia.replaces == Some(ib.id) || ib.replaces == Some(ia.id) || siblings {
                    continue;
                }
                for p in ia.params {
                    assert!(ib.params.iter().all(|q| q.name != p.name), "{} and {} share {}", ia.id, ib.id, p.name);
                }
            }
        }
    }
}
