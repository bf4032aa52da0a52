//! A device model: an ordered list of effects with their parameters laid out flat (eq. 14 and
//! beyond), and the measured force it gives along a displacement history.
use super::link::{simulate_connection, TangentRole};

mod channel;
mod tangents;
use super::plan::DeviceTerm;
use super::{
    custom, kinematics_between, lookup, Channel, Ctx, DevicePlan, Effect, Kinematics, Law, LawKind, LinkLaw, ParamSpec, TestInfo, PAPER,
    REGISTRY,
};
use crate::inerter::{Derived, Geometry};
use crate::InputError;

/// A device model: an ordered list of effects, the flat layout of their parameters and the
/// channel geometry the laws see.
#[derive(Clone)]
pub struct Model {
    pub(super) effects: Vec<&'static dyn Effect>,
    /// Custom effects this model knows by name (in use or not): `with`, `parse_with` and the
    /// diagnosis's candidates find them here.
    pub(super) known: Vec<&'static dyn Effect>,
    /// Per effect, offset of its parameters in the flat vector.
    pub(super) offs: Vec<usize>,
    /// Per effect, what the hot loops need without a virtual call (its law, parameter range,
    /// the flat indexes of the parameters it reads): filled with `offs`.
    pub(super) slots: Vec<Slot>,
    pub(super) channel: Channel,
    /// Tests of the campaign it is fitted to ([`Model::for_tests`]): per-test effects have
    /// `tests − 1` sets of parameters. 1 until sized.
    pub(super) tests: usize,
}

/// Most parameters of other effects a law may read ([`DeviceLaw::reads`](super::DeviceLaw::reads)).
pub const MAX_READS: usize = 4;

/// One effect's place in a [`Model`], looked up once when the model is built.
#[derive(Clone, Copy, Debug)]
pub(super) struct Slot {
    /// [`Effect::law`], looked up once: its kind and the law to call.
    law: Law<'static>,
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
        Ok(Model::build(&ids, known, Channel::default(), 1))
    }

    /// Builds a model from known ids (unknown ids are skipped), applying `replaces`; a second
    /// `Link` effect replaces the first. Table 1 geometry.
    pub fn from_ids(ids: &[&str]) -> Model {
        Model::build(ids, Vec::new(), Channel::default(), 1)
    }

    /// The same effects laid out for a campaign of `tests` tests: a per-test effect
    /// ([`Effect::per_test`]) gets a set of parameters for each test after the first.
    pub fn for_tests(&self, tests: usize) -> Model {
        let tests = tests.max(1);
        if tests == self.tests {
            return self.clone();
        }
        let mut m = Model { tests, ..self.clone() };
        m.resolve_deps();
        m
    }

    /// Tests of the campaign the parameters are laid out for ([`Model::for_tests`]).
    pub fn tests(&self) -> usize {
        self.tests
    }

    /// Parameters of effect number `j` in the flat vector (its spec's count, times tests − 1
    /// for a per-test effect).
    pub fn param_count(&self, j: usize) -> usize {
        self.slots[j].len
    }

    /// Flat indexes of the parameters that belong to test `k` alone when the model has a
    /// per-test effect: its set of each per-test effect, and for the first test, whose zero is
    /// the shared one, the always-fitted additive parameters (`offset`'s f_off). None without
    /// a per-test effect.
    pub fn per_test_params(&self, k: usize) -> Vec<usize> {
        if k >= self.tests || !self.effects.iter().any(|e| e.per_test()) {
            return Vec::new();
        }
        if k == 0 {
            return self
                .effects
                .iter()
                .zip(&self.slots)
                .filter(|(e, sl)| e.always_fitted() && sl.law.kind() == LawKind::Additive)
                .flat_map(|(_, sl)| sl.off..sl.off + sl.len)
                .collect();
        }
        self.effects
            .iter()
            .zip(&self.slots)
            .filter(|(e, _)| e.per_test())
            .flat_map(|(e, sl)| {
                let np = e.info().params.len();
                (0..np).map(move |q| sl.off + (k - 1) * np + q)
            })
            .collect()
    }

    /// A library effect, or a custom one this model knows, by id.
    pub fn known_effect(&self, id: &str) -> Option<&'static dyn Effect> {
        lookup(id).or_else(|| self.known.iter().copied().find(|k| k.info().id == id))
    }

    fn build(ids: &[&str], known: Vec<&'static dyn Effect>, channel: Channel, tests: usize) -> Model {
        let probe = Model { effects: Vec::new(), known, offs: Vec::new(), slots: Vec::new(), channel, tests };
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
            if e.law().kind() == LawKind::Link {
                effects.retain(|f| f.law().kind() != LawKind::Link);
            }
            effects.push(e);
        }
        let mut m = Model { effects, ..probe };
        m.resolve_deps();
        m
    }

    /// Parameters of effect `e` in this model's layout.
    fn count_of(&self, e: &dyn Effect) -> usize {
        let np = e.info().params.len();
        if e.per_test() {
            np * (self.tests - 1)
        } else {
            np
        }
    }

    fn resolve_deps(&mut self) {
        let names = self.param_names();
        let mut at = 0;
        self.offs = self
            .effects
            .iter()
            .map(|e| {
                let o = at;
                at += self.count_of(*e);
                o
            })
            .collect();
        self.slots = self
            .effects
            .iter()
            .zip(&self.offs)
            .map(|(e, &off)| {
                let law = e.law();
                let reads = law.reads();
                assert!(reads.len() <= MAX_READS, "{} reads more than {MAX_READS} parameters", e.info().id);
                let mut deps = [usize::MAX; MAX_READS];
                for (d, r) in deps.iter_mut().zip(reads) {
                    *d = names.iter().position(|n| n == r).unwrap_or(usize::MAX);
                }
                Slot { law, off, len: self.count_of(*e), deps, nd: reads.len() }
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
        Model::build(&ids, self.known.clone(), self.channel, self.tests)
    }

    /// The model with a custom effect defined by `text` added (and known).
    pub fn with_custom(&self, text: &str) -> Result<Model, InputError> {
        let id = custom::define(text)?.info().id;
        Ok(self.knowing(text)?.with(id))
    }

    /// The model knowing one more custom effect, defined by `text` (replacing one of its name),
    /// not using it (a candidate).
    pub fn knowing(&self, text: &str) -> Result<Model, InputError> {
        let e = custom::define(text)?;
        let mut known = self.known.clone();
        known.retain(|k| k.info().id != e.info().id);
        known.push(e);
        Ok(Model::build(&self.ids(), known, self.channel, self.tests))
    }

    /// The model without effect `id` (an effect always fitted, `offset`, stays).
    pub fn without(&self, id: &str) -> Model {
        let ids: Vec<&str> = self.effects.iter().filter(|e| e.info().id != id || e.always_fitted()).map(|e| e.info().id).collect();
        Model::build(&ids, self.known.clone(), self.channel, self.tests)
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
            .filter(|id| {
                let w = self.with(id);
                w.ids() != self.ids() && w.param_names().len() > self.param_names().len()
            })
            .collect()
    }

    pub fn contains(&self, id: &str) -> bool {
        self.effects.iter().any(|e| e.info().id == id)
    }

    /// Flat parameter layout: (effect id, spec) in order.
    /// A per-test effect's parameters come once per test after the first, `NAMEK` for test K.
    pub fn param_specs(&self) -> Vec<(&'static str, ParamSpec)> {
        let mut out = Vec::new();
        for e in &self.effects {
            let (id, params) = (e.info().id, e.info().params);
            if e.per_test() {
                for k in 2..=self.tests {
                    out.extend(params.iter().map(|p| (id, ParamSpec { name: super::per_test::name(p.name, k), ..*p })));
                }
            } else {
                out.extend(params.iter().map(|p| (id, *p)));
            }
        }
        out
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
        self.effects
            .iter()
            .flat_map(|e| {
                let p = e.prior(&ch);
                let times = if e.per_test() { self.tests - 1 } else { 1 };
                std::iter::repeat_n(p, times).flatten()
            })
            .collect()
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

    /// The link effect's law, if any, with the range of its parameters in the flat vector.
    pub fn connection(&self) -> Option<(&'static dyn LinkLaw, std::ops::Range<usize>)> {
        self.slots.iter().find_map(|sl| match sl.law {
            Law::Link(l) => Some((l, sl.off..sl.off + sl.len)),
            Law::Device(_) | Law::Lag(_) | Law::Additive(_) => None,
        })
    }

    /// Whether the force depends on the history (state, link or lag), not only on the
    /// kinematics of the same sample.
    pub fn has_memory(&self) -> bool {
        self.slots.iter().any(|sl| sl.law.has_memory())
    }

    #[inline]
    fn dep_values(&self, i: usize, params: &[f64], buf: &mut [f64; MAX_READS]) -> usize {
        let sl = &self.slots[i];
        for (b, &k) in buf.iter_mut().zip(&sl.deps[..sl.nd]) {
            *b = if k == usize::MAX { 0.0 } else { params[k] };
        }
        sl.nd
    }

    fn ctx<'a>(&'a self, buf: &'a [f64; MAX_READS], nd: usize, state: f64, test: usize) -> Ctx<'a> {
        Ctx { channel: &self.channel, dep: &buf[..nd], state, test, freq: 0.0 }
    }

    /// Memoryless force at one sample of the first test: the `Device` laws with their state at
    /// its initial value, plus the `Additive` ones (no link, no lag).
    pub fn force(&self, params: &[f64], k: &Kinematics) -> f64 {
        let mut f = 0.0;
        let mut buf = [0.0; MAX_READS];
        for (i, sl) in self.slots.iter().enumerate() {
            match sl.law {
                Law::Device(d) | Law::Additive(d) => {
                    let nd = self.dep_values(i, params, &mut buf);
                    f += d.force(sl.params(params), k, &self.ctx(&buf, nd, 0.0, 0));
                }
                Law::Link(_) | Law::Lag(_) => {}
            }
        }
        f
    }

    /// State series of every stateful effect for one test (None for the others), started from
    /// what [`DeviceLaw::carry`](super::DeviceLaw::carry) brings through the tests before it
    /// (`test.before`), else 0.
    pub fn states(&self, params: &[f64], test: &TestInfo, t: &[f64], v: &[f64]) -> Vec<Option<Vec<f64>>> {
        let mut buf = [0.0; MAX_READS];
        self.slots
            .iter()
            .enumerate()
            .map(|(i, sl)| {
                let e = match sl.law {
                    Law::Device(d) | Law::Additive(d) if d.has_state() => d,
                    Law::Device(_) | Law::Additive(_) | Law::Link(_) | Law::Lag(_) => return None,
                };
                let p = sl.params(params);
                let nd = self.dep_values(i, params, &mut buf);
                let kappa = e.carry(p);
                let mut start = 0.0;
                if kappa != 0.0 {
                    for m in test.before {
                        start = kappa * e.state_after(p, &self.ctx(&buf, nd, start, 0), m);
                    }
                }
                let mut out = vec![0.0; t.len()];
                e.state_series(p, &Ctx { freq: test.freq, ..self.ctx(&buf, nd, start, test.index()) }, t, v, &mut out);
                Some(out)
            })
            .collect()
    }

    /// Force of effect number `j` alone at sample `i` of test number `test` whose states are
    /// `states` (0 for a link or a lag: they have no force of their own).
    pub fn effect_force(&self, j: usize, params: &[f64], k: &Kinematics, states: &[Option<Vec<f64>>], i: usize, test: usize) -> f64 {
        let e = match self.slots[j].law {
            Law::Device(d) | Law::Additive(d) => d,
            Law::Link(_) | Law::Lag(_) => return 0.0,
        };
        let mut buf = [0.0; MAX_READS];
        let nd = self.dep_values(j, params, &mut buf);
        let state = states[j].as_ref().map(|s| s[i]).unwrap_or(0.0);
        e.force(self.slots[j].params(params), k, &self.ctx(&buf, nd, state, test))
    }

    /// The `Device` laws of one test looked up once (parameter slices, dependencies, state
    /// series), in the model's order: what does not change along the test is not looked up
    /// again per sample (the link integrator evaluates them a few times per step).
    pub fn device_plan<'a>(&'a self, params: &'a [f64], states: &'a [Option<Vec<f64>>]) -> DevicePlan<'a> {
        let mut terms = Vec::new();
        for (j, sl) in self.slots.iter().enumerate() {
            if let Law::Device(e) = sl.law {
                let mut dep = [0.0; MAX_READS];
                let nd = self.dep_values(j, params, &mut dep);
                let p = sl.params(params);
                let inline = e.inline_law().filter(|_| !e.has_state() && nd == 0).map(|law| (law, p[0]));
                terms.push(DeviceTerm { inline, law: e, params: p, dep, nd, state: states[j].as_deref() });
            }
        }
        DevicePlan { terms, channel: &self.channel }
    }

    /// Additive measurement force (offset) of test number `test`, N.
    pub fn measurement_offset(&self, params: &[f64], test: usize) -> f64 {
        let k = Kinematics::default();
        let none: Vec<Option<Vec<f64>>> = vec![None; self.effects.len()];
        (0..self.effects.len())
            .filter(|&j| self.slots[j].law.kind() == LawKind::Additive)
            .map(|j| self.effect_force(j, params, &k, &none, 0, test))
            .sum()
    }

    /// Measured force along one test's displacement history (x, ẋ, ẍ given; uniform or not),
    /// written to `out`: device laws with their states, simulated through the link if there is
    /// one, lagged, plus the additive terms. The history starts at rest state (ΔT = 0 or as
    /// carried in from `test.before`, the link relaxed at the first sample's force); the laws
    /// see time from the first sample.
    #[allow(clippy::too_many_arguments)]
    pub fn force_series(&self, params: &[f64], test: &TestInfo, t: &[f64], x: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        self.force_series_with(params, test, [t, x, v, a], out, None);
    }

    fn force_series_with(
        &self,
        params: &[f64],
        test: &TestInfo,
        [t, x, v, a]: [&[f64]; 4],
        out: &mut [f64],
        tangents: Option<(&[(TangentRole, f64)], &mut [Vec<f64>])>,
    ) {
        let n = t.len();
        if n == 0 {
            return;
        }
        let states = self.states(params, test, t, v);
        // The sensitivities (a link's only) take the force channel's lag and gain as the force does.
        let (roles, sens): (Option<&[(TangentRole, f64)]>, &mut [Vec<f64>]) = match tangents {
            Some((roles, sens)) => (Some(roles), sens),
            None => (None, &mut []),
        };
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
            Some((conn, r)) => {
                let cp = &params[r];
                simulate_connection(self, params, &states, conn, cp, test, t, x, v, a, out, roles.map(|ro| (ro, &mut *sens)));
                for f in std::iter::once(&mut *out).chain(sens.iter_mut().map(|c| &mut c[..])) {
                    self.apply_lag(params, t, f);
                }
            }
        }
        let gain = self.gain(params, test.index());
        if gain != 1.0 {
            for f in std::iter::once(&mut *out).chain(sens.iter_mut().map(|c| &mut c[..])) {
                f.iter_mut().for_each(|f| *f *= gain);
            }
        }
        let off = self.measurement_offset(params, test.index());
        if off != 0.0 {
            out.iter_mut().for_each(|f| *f += off);
        }
    }

    /// The first sample of a test where the force at `params` is not finite (a custom
    /// expression dividing by zero, ln of a negative number, …) or beyond [`MAX_FORCE`]:
    /// (time, x, v, a).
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
        out.iter().position(|f| !(f.abs() <= MAX_FORCE)).map(|i| (t[i] - t[0], x[i], v[i], a[i]))
    }
}

/// Largest force a fit can use, N: beyond it the squares of the residuals overflow f64
/// (1.8e308), so a custom expression reaching it at its start values (`-1 - min(a, k)/1e-300`)
/// is refused like one that is not finite.
pub const MAX_FORCE: f64 = 1e150;
