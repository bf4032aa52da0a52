//! Custom effects written by the user (SPEC "Custom effects"): `NAME=EXPR[, p~start]…`, a force in
//! N of `x` (m), `v` (m/s), `a` (m/s²), `t` (s from the test's start), `f` (the test's main
//! frequency, Hz); every other identifier is a parameter to fit, reported as `NAME.PARAM`.
//!
//! The expression is parsed and evaluated by [`super::expression`] with exactly SPEC's operators
//! (`+ - * / ^`, `abs sign tanh exp ln sqrt sin cos min max`). Before it is parsed, a scan of the
//! text enforces the limits (length, nesting, parameter count), the character set and the names,
//! so every refusal names a position. Parameters in which the force is linear (jointly, with no
//! constant term; checked numerically) are solved by least squares, the others by LM.
//!
//! **With internal state** (effects with memory: hysteresis, pre-sliding friction):
//! `NAME=FORCE; z'=RATE[, p~start]…`. FORCE may read the state `z` besides the inputs; RATE is
//! dz/dt and reads only `z`, `v` and parameters (the laws of Bouc–Wen, Dahl and LuGre need no
//! more). z starts at 0, is run in over one period (a rig records a running test) and is
//! integrated along the measured ẋ by RK4 ([`STATE_SUBSTEPS`] steps per sample interval, ẋ
//! linear between samples). Parameters of RATE are never solved linearly (they move z).
//! [`TEMPLATES`] holds the three classic laws.
//!
//! A custom effect is an [`Effect`] like the library's: it is interned (one leaked copy per
//! distinct text), so a [`Model`](super::Model) can hold it as `&'static dyn Effect`.
use super::expression::Expression;
use super::{lookup, Channel, Ctx, DeviceLaw, Effect, EffectInfo, Kinematics, Law, ParamSpec};
use crate::InputError;
use std::collections::HashMap;
use std::sync::Mutex;

/// Longest accepted definition, characters.
pub const MAX_LENGTH: usize = 400;
/// Deepest accepted parenthesis nesting.
pub const MAX_DEPTH: usize = 16;
/// Most parameters one custom effect may have.
pub const MAX_PARAMS: usize = 8;
/// Bound of a parameter without a start value; one with start s is bounded by s ± 1e4·|s|.
pub const FREE_BOUND: f64 = 1.0e12;

/// SPEC's functions; each is followed by `(` (the parser's list, [`super::expression`]).
pub use super::expression::FUNCTIONS;
/// The inputs an expression may read.
pub const INPUTS: [&str; 5] = ["x", "v", "a", "t", "f"];
/// The state of a stateful definition (`…; z'=RATE`), read by FORCE and RATE.
pub const STATE: &str = "z";
/// What RATE may read besides parameters.
pub const STATE_INPUTS: [&str; 2] = ["z", "v"];
/// RK4 steps per sample interval of the state equation.
pub const STATE_SUBSTEPS: usize = 2;

pub use templates::{TEMPLATES, TEMPLATE_PHYSICS};

/// Where each of the expression's variables (alphabetical) comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Source {
    X,
    V,
    A,
    T,
    F,
    Z,
    Param(usize),
}

/// A user-written effect (see the module doc).
pub struct CustomEffect {
    /// The definition as given, trimmed (what the URL and exports carry).
    pub text: String,
    /// The expression alone.
    pub expression: String,
    info: EffectInfo,
    linear: &'static [bool],
    start: Vec<f64>,
    sources: Vec<Source>,
    expr: Expression,
    /// RATE of a stateful definition, with where its variables come from.
    rate: Option<(Expression, Vec<Source>)>,
    /// Per parameter: RATE reads it (it moves z).
    in_rate: Vec<bool>,
}

impl std::fmt::Debug for CustomEffect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CustomEffect({})", self.text)
    }
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

static INTERNED: Mutex<Option<HashMap<String, &'static CustomEffect>>> = Mutex::new(None);

/// Parses `NAME=EXPR[, p~start]…` (interned: the same text gives the same effect).
pub fn define(text: &str) -> Result<&'static CustomEffect, InputError> {
    let text = text.trim();
    {
        let g = INTERNED.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(e) = g.as_ref().and_then(|m| m.get(text)) {
            return Ok(e);
        }
    }
    let e: &'static CustomEffect = Box::leak(Box::new(parse(text)?));
    let mut g = INTERNED.lock().unwrap_or_else(|e| e.into_inner());
    Ok(*g.get_or_insert_with(HashMap::new).entry(text.to_string()).or_insert(e))
}

fn err(pos: usize, reason: impl Into<String>) -> InputError {
    InputError::new(format!("custom effect, position {}", pos + 1), reason)
}

/// Identifier and number tokens of the expression, with their char offsets (`base` added).
struct Token<'a> {
    at: usize,
    text: &'a str,
    ident: bool,
}

fn tokens(s: &str, base: usize) -> Result<Vec<Token<'_>>, InputError> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut depth = 0usize;
    let mut opens = Vec::new();
    while i < b.len() {
        let c = b[i] as char;
        if c.is_ascii_alphabetic() || c == '_' {
            let j = (i..b.len()).find(|&j| !(b[j].is_ascii_alphanumeric() || b[j] == b'_')).unwrap_or(b.len());
            out.push(Token { at: base + i, text: &s[i..j], ident: true });
            i = j;
        } else if c.is_ascii_digit() || c == '.' {
            let j = super::expression::number_end(b, i);
            let num = &s[i..j];
            match num.parse::<f64>() {
                Ok(v) if v.is_finite() => {}
                Ok(_) => return Err(err(base + i, format!("the number {num} is too large"))),
                Err(_) => return Err(err(base + i, format!("'{num}' is not a number"))),
            }
            if j < b.len() && (b[j].is_ascii_alphabetic() || b[j] == b'_') {
                return Err(err(base + j, format!("'{num}' runs into a name: write a '*' between a number and a name")));
            }
            out.push(Token { at: base + i, text: num, ident: false });
            i = j;
        } else {
            match c {
                '(' => {
                    depth += 1;
                    opens.push(base + i);
                    if depth > MAX_DEPTH {
                        return Err(err(base + i, format!("parentheses nested deeper than {MAX_DEPTH}")));
                    }
                }
                ')' => {
                    if depth == 0 {
                        return Err(err(base + i, "')' without a matching '('"));
                    }
                    depth -= 1;
                    opens.pop();
                }
                '+' | '-' | '*' | '/' | '^' | ',' | ' ' | '\t' => {}
                _ => {
                    let ch = s[i..].chars().next().unwrap_or('?');
                    return Err(err(
                        base + i,
                        format!("the character '{ch}' is not allowed (use numbers, names, + - * / ^, parentheses and commas)"),
                    ));
                }
            }
            i += 1;
        }
    }
    if let Some(&open) = opens.last() {
        return Err(err(open, "'(' is never closed"));
    }
    Ok(out)
}

/// Splits at commas outside parentheses.
fn split_top(s: &str) -> Vec<(usize, &str)> {
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0i32, 0usize);
    for (i, c) in s.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                parts.push((start, &s[start..i]));
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push((start, &s[start..]));
    parts
}

fn valid_name(n: &str) -> bool {
    let mut c = n.chars();
    c.next().is_some_and(|c| c.is_ascii_lowercase()) && c.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

fn parse(text: &str) -> Result<CustomEffect, InputError> {
    if text.chars().count() > MAX_LENGTH {
        return Err(err(MAX_LENGTH, format!("longer than {MAX_LENGTH} characters")));
    }
    if !text.is_ascii() {
        let (i, ch) = text.char_indices().find(|(_, c)| !c.is_ascii()).unwrap_or((0, '?'));
        return Err(err(text[..i].chars().count(), format!("the character '{ch}' is not allowed")));
    }
    let eq = text.find('=').ok_or_else(|| err(0, "write NAME=EXPRESSION, e.g. gas=k*x+k3*x^3"))?;
    let name = text[..eq].trim();
    if !valid_name(name) {
        return Err(err(0, format!("'{name}' is not a valid name: a lower-case letter, then letters, digits or _")));
    }
    if name == "paper" || lookup(name).is_some() {
        return Err(err(0, format!("'{name}' is a library effect: choose another name")));
    }
    let body = &text[eq + 1..];
    let parts = split_top(body);
    let (expr_at, head) = (eq + 1 + parts[0].0, parts[0].1);
    // `FORCE; z'=RATE`: a stateful definition.
    let (expr_text, rate_part) = match head.find(';') {
        Some(i) => {
            let rest = &head[i + 1..];
            let lead = rest.len() - rest.trim_start().len();
            let r = rest.trim_start();
            let Some(after) = r.strip_prefix("z'").map(str::trim_start).and_then(|a| a.strip_prefix('=')) else {
                return Err(err(expr_at + i + 1 + lead, "after ';' write the state equation z'=RATE, e.g. z'=v-beta*abs(v)*z"));
            };
            let at = expr_at + i + 1 + lead + (r.len() - after.len());
            (&head[..i], Some((at, after)))
        }
        None => (head, None),
    };
    if expr_text.trim().is_empty() {
        return Err(err(eq + 1, "the expression is empty"));
    }
    let stateful = rate_part.is_some();
    let mut params: Vec<String> = Vec::new();
    let collect = |params: &mut Vec<String>, toks: &[Token], inputs: &[&str], what: &str| -> Result<bool, InputError> {
        let mut reads_z = false;
        for tk in toks {
            if !tk.ident {
                continue;
            }
            let next_paren = text[tk.at + tk.text.len()..].trim_start().starts_with('(');
            if FUNCTIONS.contains(&tk.text) {
                if !next_paren {
                    return Err(err(tk.at, format!("the function {} needs parentheses: {}(…)", tk.text, tk.text)));
                }
            } else if next_paren {
                return Err(err(tk.at, format!("unknown function '{}' (known: {})", tk.text, FUNCTIONS.join(", "))));
            } else if stateful && tk.text == STATE {
                reads_z = true;
            } else if inputs.contains(&tk.text) {
            } else if INPUTS.contains(&tk.text) {
                return Err(err(tk.at, format!("{what} may read only z, v and parameters, not '{}'", tk.text)));
            } else {
                if !valid_name(tk.text) {
                    return Err(err(tk.at, format!("parameter '{}' must be lower-case letters, digits and _", tk.text)));
                }
                if !params.iter().any(|p| p == tk.text) {
                    params.push(tk.text.to_string());
                }
            }
        }
        Ok(reads_z)
    };
    let force_reads_z = collect(&mut params, &tokens(expr_text, expr_at)?, &INPUTS, "the force")?;
    if let Some((at, rate)) = rate_part {
        if rate.trim().is_empty() {
            return Err(err(at, "the state equation is empty"));
        }
        collect(&mut params, &tokens(rate, at)?, &STATE_INPUTS, "the state equation z'")?;
        if !force_reads_z {
            return Err(err(expr_at, "the force does not read the state z (write it as a function of z)"));
        }
    }
    let mut in_rate = vec![false; params.len()];
    if params.is_empty() {
        return Err(err(expr_at, "the expression has no parameter to fit (every name other than x, v, a, t, f is a parameter)"));
    }
    if params.len() > MAX_PARAMS {
        return Err(err(expr_at, format!("{} parameters; at most {MAX_PARAMS}", params.len())));
    }
    // Start values `p~value`.
    let mut start: Vec<Option<f64>> = vec![None; params.len()];
    for &(at, part) in &parts[1..] {
        let at = eq + 1 + at;
        let (p, v) = part.split_once('~').ok_or_else(|| err(at, format!("'{}' is not a start value: write PARAM~VALUE", part.trim())))?;
        let p = p.trim();
        let k = params.iter().position(|q| q == p).ok_or_else(|| err(at, format!("'{p}' is not a parameter of the expression")))?;
        let v: f64 = v.trim().parse().map_err(|_| err(at, format!("'{}' is not a number", v.trim())))?;
        if !v.is_finite() {
            return Err(err(at, "the start value must be finite"));
        }
        start[k] = Some(v);
    }
    let expr = Expression::parse(expr_text).map_err(|e| err(expr_at + e.at, format!("cannot read the expression: {}", e.reason)))?;
    let source = |n: &str| match n {
        "x" => Source::X,
        "v" => Source::V,
        "a" => Source::A,
        "t" => Source::T,
        "f" => Source::F,
        "z" if stateful => Source::Z,
        p => Source::Param(params.iter().position(|q| q == p).unwrap_or(0)),
    };
    let sources: Vec<Source> = expr.var_names().iter().map(|n| source(n)).collect();
    let rate = match rate_part {
        Some((at, r)) => {
            let re = Expression::parse(r).map_err(|e| err(at + e.at, format!("cannot read the state equation: {}", e.reason)))?;
            let src: Vec<Source> = re.var_names().iter().map(|n| source(n)).collect();
            for s in &src {
                if let Source::Param(j) = s {
                    in_rate[*j] = true;
                }
            }
            Some((re, src))
        }
        None => None,
    };

    let specs: Vec<ParamSpec> = params
        .iter()
        .zip(&start)
        .map(|(p, s)| {
            let (lower, upper) = match s {
                Some(s) if *s != 0.0 => (s - 1.0e4 * s.abs(), s + 1.0e4 * s.abs()),
                _ => (-FREE_BOUND, FREE_BOUND),
            };
            ParamSpec { name: leak(format!("{name}.{p}")), unit: "", description: "parameter of a custom effect", lower, upper }
        })
        .collect();
    let template = TEMPLATES.iter().position(|(_, t)| *t == text.trim()).map(|k| TEMPLATE_PHYSICS[k]);
    let mut e = CustomEffect {
        text: text.to_string(),
        expression: expr_text.trim().to_string(),
        info: EffectInfo {
            id: leak(name.to_string()),
            title: template.map_or_else(|| leak(format!("Custom: {}", expr_text.trim())), |t| t.0),
            params: Box::leak(specs.into_boxed_slice()),
            explanation: template.map_or("An effect written by the user; no physics is claimed for it beyond the expression.", |t| t.1),
            fingerprint: if template.is_some() {
                "A loop in the force against x whose width follows the travel since each reversal."
            } else {
                "Whatever the expression makes it."
            },
            reference: template.map_or("User-defined (SPEC, Custom effects).", |t| t.2),
            replaces: None,
            candidate: true,
        },
        linear: &[],
        start: Vec::new(),
        sources,
        expr,
        rate,
        in_rate,
    };
    e.check_influence(&start)
        .map_err(|p| err(expr_at, format!("the force does not depend on the parameter '{p}' (it cannot be fitted)")))?;
    // Linear parameters get start 0 (the least-squares solve does not need one), others 1.
    let lin = e.detect_linear(&start);
    e.start = start.iter().zip(&lin).map(|(s, l)| s.unwrap_or(if *l { 0.0 } else { 1.0 })).collect();
    e.linear = Box::leak(lin.into_boxed_slice());
    Ok(e)
}

/// `e` at parameters `p`, kinematics `k` and state `z`, its variables read as `src` says;
/// NaN where it is not finite.
fn eval(e: &Expression, src: &[Source], p: &[f64], k: &Kinematics, z: f64) -> f64 {
    let mut vals = [0.0f64; MAX_PARAMS + INPUTS.len() + 1];
    for (slot, s) in vals.iter_mut().zip(src) {
        *slot = match s {
            Source::X => k.x,
            Source::V => k.v,
            Source::A => k.a,
            Source::T => k.t,
            Source::F => k.f,
            Source::Z => z,
            Source::Param(j) => p[*j],
        };
    }
    match e.eval(&vals[..src.len()]) {
        v if v.is_finite() => v,
        _ => f64::NAN,
    }
}

/// (c, s) of the least-squares sine c·cos(ω(t − t₀)) + s·sin(ω(t − t₀)) at `freq` through v.
fn sine_of(t: &[f64], v: &[f64], freq: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * freq;
    let (mut cc, mut cs, mut ss, mut cv, mut sv) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (ti, vi) in t.iter().zip(v) {
        let (sn, cn) = (w * (ti - t[0])).sin_cos();
        cc += cn * cn;
        cs += cn * sn;
        ss += sn * sn;
        cv += cn * vi;
        sv += sn * vi;
    }
    let det = cc * ss - cs * cs;
    if det.abs() <= 1e-12 * (cc * ss).max(1e-300) {
        return (v.first().copied().unwrap_or(0.0), 0.0);
    }
    ((cv * ss - sv * cs) / det, (sv * cc - cv * cs) / det)
}

/// A state value for the numerical checks at probe `i` (nonzero: a law of z·|ẋ| must move).
fn probe_state(i: usize) -> f64 {
    0.3 + 0.5 * (i as f64 * 0.707_107).fract()
}

/// Kinematics spread over a bench test's range (x ±10 mm, ẋ ±0.2 m/s, ẍ up to ±33 m/s²),
/// deterministic, for the numerical checks of an expression.
fn probes(n: usize) -> Vec<Kinematics> {
    (0..n)
        .map(|i| {
            let s = (i as f64 * 1.618_034).fract() * 2.0 - 1.0;
            let c = (i as f64 * 2.414_213 + 0.3).fract() * 2.0 - 1.0;
            Kinematics { t: 0.37 + 0.9 * i as f64, x: 0.01 * s, v: 0.2 * c, a: 30.0 * s * c + 3.0, f: 0.5 + i as f64 }
        })
        .collect()
}

impl CustomEffect {
    fn force_at(&self, p: &[f64], k: &Kinematics, z: f64) -> f64 {
        eval(&self.expr, &self.sources, p, k, z)
    }

    /// z at `t1` from z at `t0`: [`STATE_SUBSTEPS`] RK4 steps, ẋ linear from `v0` to `v1`.
    fn step(&self, p: &[f64], mut z: f64, t0: f64, t1: f64, v0: f64, v1: f64) -> f64 {
        let h = (t1 - t0) / STATE_SUBSTEPS as f64;
        let dv = (v1 - v0) / STATE_SUBSTEPS as f64;
        for s in 0..STATE_SUBSTEPS {
            let (va, vb) = (v0 + s as f64 * dv, v0 + (s + 1) as f64 * dv);
            let vm = 0.5 * (va + vb);
            let k1 = self.rate_at(p, z, va);
            let k2 = self.rate_at(p, z + 0.5 * h * k1, vm);
            let k3 = self.rate_at(p, z + 0.5 * h * k2, vm);
            let k4 = self.rate_at(p, z + h * k3, vb);
            z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        z
    }

    /// dz/dt of a stateful definition at state z and ẋ = v (0 without one).
    fn rate_at(&self, p: &[f64], z: f64, v: f64) -> f64 {
        match &self.rate {
            Some((e, src)) => eval(e, src, p, &Kinematics { v, ..Kinematics::default() }, z),
            None => 0.0,
        }
    }

    /// Parameters the force is linear in, jointly and with no constant term, checked on random
    /// kinematics with the nonlinear parameters at their starts (the fitter's contract, see
    /// `DeviceLaw::linear`): each parameter affine along its own axis, then the set of those jointly
    /// homogeneous (zero force at zero, additive); if the joint test fails every parameter is LM.
    fn detect_linear(&self, start: &[Option<f64>]) -> Vec<bool> {
        let n = start.len();
        let probes = probes(12);
        let base: Vec<f64> = start.iter().map(|s| s.unwrap_or(1.0)).collect();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
        // Per parameter: affine along its own axis (a parameter of the state equation moves z:
        // never linear).
        let mut lin: Vec<bool> = (0..n)
            .map(|j| {
                !self.in_rate[j]
                    && probes.iter().enumerate().all(|(i, k)| {
                        let at = |s: f64| {
                            let mut q = base.clone();
                            q[j] = s;
                            self.force_at(&q, k, probe_state(i))
                        };
                        let (f0, f1, f2, f3) = (at(0.0), at(1.3), at(2.6), at(-0.7));
                        f0.is_finite() && f1.is_finite() && close(f2 - f1, f1 - f0) && close(f3 - f0, -0.7 / 1.3 * (f1 - f0))
                    })
            })
            .collect();
        // Jointly: the linear set at zero gives zero force, and the force is additive over it.
        let joint = probes.iter().enumerate().all(|(i, k)| {
            let z = probe_state(i);
            let mut zero = base.clone();
            let mut one = base.clone();
            let mut two = base.clone();
            for j in 0..n {
                if lin[j] {
                    zero[j] = 0.0;
                    one[j] = 0.7 + j as f64;
                    two[j] = 2.0 * (0.7 + j as f64);
                }
            }
            close(self.force_at(&zero, k, z), 0.0) && close(self.force_at(&two, k, z), 2.0 * self.force_at(&one, k, z))
        });
        if !joint {
            lin.iter_mut().for_each(|l| *l = false);
        }
        lin
    }

    /// Err(name) of the first parameter that changes the force at none of the probe points.
    fn check_influence(&self, start: &[Option<f64>]) -> Result<(), String> {
        let base: Vec<f64> = start.iter().map(|s| s.unwrap_or(1.0)).collect();
        let probes = probes(16);
        for (j, spec) in self.info.params.iter().enumerate() {
            // A parameter counts if it moves the force or, in a stateful law, the state's rate.
            let value = |q: &[f64], i: usize, k: &Kinematics| [self.force_at(q, k, probe_state(i)), self.rate_at(q, probe_state(i), k.v)];
            let moved = probes.iter().enumerate().any(|(i, k)| {
                let f0 = value(&base, i, k);
                [2.0, -1.5, 0.3].iter().any(|m| {
                    let mut q = base.clone();
                    q[j] = if q[j] == 0.0 { *m } else { q[j] * m };
                    let f1 = value(&q, i, k);
                    f0.iter().zip(&f1).any(|(a, b)| a.is_finite() && b.is_finite() && a != b || (a.is_finite() != b.is_finite()))
                })
            });
            if !moved {
                return Err(spec.name.split_once('.').map(|(_, b)| b).unwrap_or(spec.name).to_string());
            }
        }
        Ok(())
    }

    /// The parameter names without the `NAME.` prefix.
    pub fn short_params(&self) -> Vec<&str> {
        self.info.params.iter().map(|p| p.name.split_once('.').map(|(_, b)| b).unwrap_or(p.name)).collect()
    }
}

impl Effect for CustomEffect {
    fn info(&self) -> &EffectInfo {
        &self.info
    }
    fn prior(&self, _ch: &Channel) -> Vec<f64> {
        self.start.clone()
    }
    fn law(&self) -> Law<'_> {
        Law::Device(self)
    }
    fn car_term(&self, _p: &[f64]) -> super::CarTerm {
        super::CarTerm::Unsupported(
            "a custom expression is fitted to bench data only; the car's inerter law (eq. 20) has no place for it".into(),
        )
    }
}

impl DeviceLaw for CustomEffect {
    fn linear(&self) -> &[bool] {
        self.linear
    }
    fn force(&self, p: &[f64], k: &Kinematics, cx: &Ctx) -> f64 {
        self.force_at(p, k, cx.state)
    }
    fn has_state(&self) -> bool {
        self.rate.is_some()
    }
    /// z along the test: RK4 along ẋ, linear between samples. The state is run in over one
    /// period (`cx.freq`) from `cx.state` (0), as a rig records a running test: over the test's
    /// first period when it has one, else over a period of the sine at `cx.freq` fitted to its
    /// ẋ, played before its first sample. Without a frequency it starts at `cx.state`.
    fn state_series(&self, p: &[f64], cx: &Ctx, t: &[f64], v: &[f64], out: &mut [f64]) {
        let n = out.len().min(t.len()).min(v.len());
        let mut z = cx.state;
        if cx.freq > 0.0 && n > 1 {
            match (1..n).find(|&i| t[i] - t[0] >= 1.0 / cx.freq) {
                Some(end) => z = (1..=end).fold(z, |z, i| self.step(p, z, t[i - 1], t[i], v[i - 1], v[i])),
                None => {
                    let (w, (c, s)) = (2.0 * std::f64::consts::PI * cx.freq, sine_of(&t[..n], &v[..n], cx.freq));
                    let sine = |tt: f64| c * (w * (tt - t[0])).cos() + s * (w * (tt - t[0])).sin();
                    let h = (t[n - 1] - t[0]) / (n - 1) as f64;
                    let steps = (1.0 / (cx.freq * h)).ceil() as usize;
                    for k in (1..=steps).rev() {
                        let (ta, tb) = (t[0] - k as f64 * h, t[0] - (k - 1) as f64 * h);
                        z = self.step(p, z, ta, tb, sine(ta), sine(tb));
                    }
                }
            }
        }
        for i in 0..n {
            if i > 0 {
                z = self.step(p, z, t[i - 1], t[i], v[i - 1], v[i]);
            }
            out[i] = z;
        }
    }
}

mod templates;
#[cfg(test)]
mod tests;
