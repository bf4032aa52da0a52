//! The arithmetic of custom effects (SPEC "Custom effects"): `+ - * / ^`, parentheses,
//! numbers, names and SPEC's functions, parsed by recursive descent into postfix code and
//! evaluated on a fixed stack (no allocation per evaluation: a fit evaluates it at every sample
//! of every iteration).
//!
//! Precedence as in mathematics: `^` binds tightest and groups to the right (`2^3^2` = 2^9),
//! then unary minus (`-x^2` = −(x²)), then `* /`, then `+ -`, both left to right. exmex, which
//! parsed these before, read `-x^2` as (−x)²; it also pulled in the regex crate, 0.5 MB of the
//! page's wasm for a grammar this small.

/// Deepest value stack an expression may need (SPEC's length and nesting limits stay far below).
pub const STACK: usize = 64;

#[derive(Clone, Copy, Debug)]
enum Op {
    Num(f64),
    Var(usize),
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Min,
    Max,
    Call(fn(f64) -> f64),
}

/// A parsed expression: postfix code over its variables, named in alphabetical order.
#[derive(Clone, Debug)]
pub struct Expression {
    code: Vec<Op>,
    names: Vec<String>,
}

/// A parse error: the byte offset in the expression and the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct ParseError {
    pub at: usize,
    pub reason: String,
}

/// SPEC's functions: the eight of [`UNARY`], then `min` and `max` of two arguments.
pub const FUNCTIONS: [&str; 10] = ["abs", "sign", "tanh", "exp", "ln", "sqrt", "sin", "cos", "min", "max"];

/// SPEC's one-argument functions.
const UNARY: [(&str, fn(f64) -> f64); 8] = [
    ("abs", f64::abs),
    ("sign", crate::numerics::sign),
    ("tanh", f64::tanh),
    ("exp", f64::exp),
    ("ln", f64::ln),
    ("sqrt", f64::sqrt),
    ("sin", f64::sin),
    ("cos", f64::cos),
];

#[derive(Clone, Copy, Debug, PartialEq)]
enum Tok<'a> {
    Num(f64),
    Name(&'a str),
    Sym(u8),
    End,
}

struct Parser<'a> {
    s: &'a str,
    toks: Vec<(usize, Tok<'a>)>,
    i: usize,
    code: Vec<Op>,
    names: Vec<&'a str>,
}

/// Where the number literal starting at `i` ends: digits and points, then an exponent
/// (`e`, `E`, an optional sign, digits) if one follows.
pub fn number_end(b: &[u8], i: usize) -> usize {
    let mut j = i;
    while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
        j += 1;
    }
    if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
        let mut k = j + 1;
        if k < b.len() && (b[k] == b'+' || b[k] == b'-') {
            k += 1;
        }
        if k < b.len() && b[k].is_ascii_digit() {
            while k < b.len() && b[k].is_ascii_digit() {
                k += 1;
            }
            j = k;
        }
    }
    j
}

fn lex(s: &str) -> Result<Vec<(usize, Tok<'_>)>, ParseError> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let j = (i..b.len()).find(|&j| !(b[j].is_ascii_alphanumeric() || b[j] == b'_')).unwrap_or(b.len());
            out.push((i, Tok::Name(&s[i..j])));
            i = j;
        } else if c.is_ascii_digit() || c == b'.' {
            let j = number_end(b, i);
            let v = s[i..j].parse::<f64>().map_err(|_| ParseError { at: i, reason: format!("'{}' is not a number", &s[i..j]) })?;
            out.push((i, Tok::Num(v)));
            i = j;
        } else if b"+-*/^(),".contains(&c) {
            out.push((i, Tok::Sym(c)));
            i += 1;
        } else {
            let ch = s[i..].chars().next().unwrap_or('?');
            return Err(ParseError { at: i, reason: format!("the character '{ch}' is not allowed") });
        }
    }
    out.push((s.len(), Tok::End));
    Ok(out)
}

impl<'a> Parser<'a> {
    fn peek(&self) -> (usize, Tok<'a>) {
        self.toks[self.i]
    }
    fn eat(&mut self, sym: u8) -> bool {
        if self.peek().1 == Tok::Sym(sym) {
            self.i += 1;
            true
        } else {
            false
        }
    }
    fn fail<T>(&self, what: &str) -> Result<T, ParseError> {
        let (at, t) = self.peek();
        let found = match t {
            Tok::End => "the end".to_string(),
            Tok::Num(_) | Tok::Name(_) => {
                format!("'{}'", self.s[at..].split(|c: char| !c.is_ascii_alphanumeric() && c != '_' && c != '.').next().unwrap_or(""))
            }
            Tok::Sym(c) => format!("'{}'", c as char),
        };
        Err(ParseError { at, reason: format!("expected {what}, found {found}") })
    }
    fn expect(&mut self, sym: u8) -> Result<(), ParseError> {
        if self.eat(sym) {
            Ok(())
        } else {
            self.fail(&format!("'{}'", sym as char))
        }
    }
    /// One left-grouping level: `operand (op operand)*` for the two operators of `ops`.
    fn left_grouping(&mut self, ops: [(u8, Op); 2], operand: fn(&mut Self) -> Result<(), ParseError>) -> Result<(), ParseError> {
        operand(self)?;
        'next: loop {
            for (sym, op) in ops {
                if self.eat(sym) {
                    operand(self)?;
                    self.code.push(op);
                    continue 'next;
                }
            }
            return Ok(());
        }
    }
    /// expr := term (('+' | '-') term)*
    fn expr(&mut self) -> Result<(), ParseError> {
        self.left_grouping([(b'+', Op::Add), (b'-', Op::Sub)], Self::term)
    }
    /// term := unary (('*' | '/') unary)*
    fn term(&mut self) -> Result<(), ParseError> {
        self.left_grouping([(b'*', Op::Mul), (b'/', Op::Div)], Self::unary)
    }
    /// unary := ('-' | '+') unary | power
    fn unary(&mut self) -> Result<(), ParseError> {
        if self.eat(b'-') {
            self.unary()?;
            self.code.push(Op::Neg);
            Ok(())
        } else if self.eat(b'+') {
            self.unary()
        } else {
            self.power()
        }
    }
    /// power := atom ('^' unary)?  (right-grouping: the exponent may itself be a power)
    fn power(&mut self) -> Result<(), ParseError> {
        self.atom()?;
        if self.eat(b'^') {
            self.unary()?;
            self.code.push(Op::Pow);
        }
        Ok(())
    }
    /// atom := number | name | function '(' expr [',' expr] ')' | '(' expr ')'
    fn atom(&mut self) -> Result<(), ParseError> {
        let (at, t) = self.peek();
        match t {
            Tok::Num(v) => {
                self.i += 1;
                self.code.push(Op::Num(v));
            }
            Tok::Sym(b'(') => {
                self.i += 1;
                self.expr()?;
                self.expect(b')')?;
            }
            Tok::Name(n) if n == "min" || n == "max" => {
                self.i += 1;
                self.expect(b'(')?;
                self.expr()?;
                self.expect(b',')?;
                self.expr()?;
                self.expect(b')')?;
                self.code.push(if n == "min" { Op::Min } else { Op::Max });
            }
            Tok::Name(n) => {
                self.i += 1;
                if let Some(&(_, f)) = UNARY.iter().find(|(name, _)| *name == n) {
                    self.expect(b'(')?;
                    self.expr()?;
                    self.expect(b')')?;
                    self.code.push(Op::Call(f));
                } else if self.peek().1 == Tok::Sym(b'(') {
                    return Err(ParseError { at, reason: format!("unknown function '{n}'") });
                } else {
                    let k = match self.names.iter().position(|m| *m == n) {
                        Some(k) => k,
                        None => {
                            self.names.push(n);
                            self.names.len() - 1
                        }
                    };
                    self.code.push(Op::Var(k));
                }
            }
            _ => return self.fail("a number, a name or '('"),
        }
        Ok(())
    }
}

impl Expression {
    pub fn parse(s: &str) -> Result<Expression, ParseError> {
        let mut p = Parser { s, toks: lex(s)?, i: 0, code: Vec::new(), names: Vec::new() };
        p.expr()?;
        if p.peek().1 != Tok::End {
            return p.fail("an operator or the end");
        }
        // Variables renumbered in alphabetical order.
        let mut order: Vec<usize> = (0..p.names.len()).collect();
        order.sort_unstable_by_key(|&k| p.names[k]); // names are distinct
        let mut rank = vec![0; order.len()];
        for (r, &k) in order.iter().enumerate() {
            rank[k] = r;
        }
        let code: Vec<Op> = p.code.iter().map(|op| if let Op::Var(k) = op { Op::Var(rank[*k]) } else { *op }).collect();
        let e = Expression { code, names: order.iter().map(|&k| p.names[k].to_string()).collect() };
        if e.depth() > STACK {
            return Err(ParseError { at: 0, reason: format!("the expression needs more than {STACK} intermediate values") });
        }
        Ok(e)
    }

    /// The variables in alphabetical order: [`Expression::eval`] takes their values so.
    pub fn var_names(&self) -> &[String] {
        &self.names
    }

    /// The deepest the value stack goes.
    fn depth(&self) -> usize {
        let (mut d, mut most) = (0usize, 0usize);
        for op in &self.code {
            match op {
                Op::Num(_) | Op::Var(_) => d += 1,
                Op::Neg | Op::Call(_) => {}
                _ => d -= 1,
            }
            most = most.max(d);
        }
        most
    }

    /// The value with the variables at `vals` (alphabetical order; missing ones read as 0).
    pub fn eval(&self, vals: &[f64]) -> f64 {
        let mut st = [0.0f64; STACK];
        let mut n = 0;
        for op in &self.code {
            match *op {
                Op::Num(v) => {
                    st[n] = v;
                    n += 1;
                }
                Op::Var(k) => {
                    st[n] = vals.get(k).copied().unwrap_or(0.0);
                    n += 1;
                }
                Op::Neg => st[n - 1] = -st[n - 1],
                Op::Call(f) => st[n - 1] = f(st[n - 1]),
                bin => {
                    n -= 1;
                    let (a, b) = (st[n - 1], st[n]);
                    st[n - 1] = match bin {
                        Op::Add => a + b,
                        Op::Sub => a - b,
                        Op::Mul => a * b,
                        Op::Div => a / b,
                        Op::Pow => a.powf(b),
                        Op::Min => a.min(b),
                        Op::Max => a.max(b),
                        _ => unreachable!("operands handled above"),
                    };
                }
            }
        }
        st[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str, vals: &[f64]) -> f64 {
        Expression::parse(s).unwrap().eval(vals)
    }

    #[test]
    fn precedence_and_grouping_are_those_of_mathematics() {
        assert_eq!(ev("1+2*3", &[]), 7.0);
        assert_eq!(ev("(1+2)*3", &[]), 9.0);
        assert_eq!(ev("2^3^2", &[]), 512.0, "^ groups to the right");
        assert_eq!(ev("-2^2", &[]), -4.0, "unary minus below ^");
        assert_eq!(ev("2^-1", &[]), 0.5);
        assert_eq!(ev("8/4/2", &[]), 1.0, "/ left to right");
        assert_eq!(ev("8-4-2", &[]), 2.0, "- left to right");
        assert_eq!(ev("6/2*3", &[]), 9.0);
        assert_eq!(ev("--3", &[]), 3.0);
        assert_eq!(ev("min(3, 2) + max(-1, 4*2)", &[]), 10.0);
        assert_eq!(ev("sign(-0.5)*abs(-3) + sign(0)", &[]), -3.0);
        assert!((ev("ln(exp(2.5)) + sqrt(16) + tanh(0) + sin(0) + cos(0)", &[]) - 7.5).abs() < 1e-12);
        assert_eq!(ev("1.5e3 + 2E-3", &[]), 1500.002);
    }

    #[test]
    fn every_listed_function_is_parsed_and_nothing_else() {
        for f in FUNCTIONS {
            let args = if f == "min" || f == "max" { "(x, 1)" } else { "(x)" };
            let e = Expression::parse(&format!("{f}{args}")).unwrap_or_else(|e| panic!("{f}: {e:?}"));
            assert!(e.var_names() == ["x"], "{f} is a function, not a variable");
        }
        assert_eq!(UNARY.len() + 2, FUNCTIONS.len());
        assert!(UNARY.iter().all(|(n, _)| FUNCTIONS.contains(n)));
        assert!(Expression::parse("atan(x)").unwrap_err().reason.contains("unknown function"));
    }

    #[test]
    fn variables_are_numbered_alphabetically() {
        let e = Expression::parse("k*x + k3*x^3 + a").unwrap();
        assert_eq!(e.var_names(), &["a", "k", "k3", "x"]);
        assert_eq!(e.eval(&[1.0, 2.0, 3.0, 2.0]), 1.0 + 4.0 + 24.0);
    }

    #[test]
    fn bad_expressions_are_refused_with_a_position() {
        for (s, at) in [("x*", 2), ("x+*y", 2), ("(x", 2), ("x)", 1), ("foo(x)", 0), ("min(x)", 5), ("2 3", 2), ("x#", 1), ("abs x", 4)] {
            let e = Expression::parse(s).unwrap_err();
            assert_eq!(e.at, at, "{s}: {e:?}");
        }
        let deep = format!("{}1{}", "(1+".repeat(70), ")".repeat(70));
        assert!(Expression::parse(&deep).unwrap_err().reason.contains("intermediate values"));
    }
}
