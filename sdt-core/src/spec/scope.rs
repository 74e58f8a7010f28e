//! Names in scope while a model description is read: constants (folded to
//! numbers in order) and parameters; reads value fields into
//! [`Quantity`]s (constants folded, parameters kept by name) and evaluates
//! them at parameter points. Turning a quantity into an LFT is the
//! assembly's work (`assembly::lower`): the description stays numbers and
//! names.

use indexmap::IndexMap;

use super::expr::{self, Expr, Op};
use super::{ModelSpec, ParamSpec, ValueSpec};
use crate::blocks::Angle;
use crate::codegen::identifiers::{self, Problem};
use crate::error::{Error, Result};
use crate::lft::{Parameter, Range};

/// A numeric field read from the description: its key path and its
/// expression, with every constant folded in, so that the only names left
/// are (non-angle) parameters. A field that depends on no parameter is a
/// [`Expr::Number`].
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    key: String,
    expr: Expr,
}

impl Quantity {
    /// A constant quantity at `key`.
    pub fn number(key: &str, x: f64) -> Quantity {
        Quantity {
            key: key.to_string(),
            expr: Expr::Number(x),
        }
    }

    /// The key path of the field (`bodies.hub.mass`).
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The folded expression: numbers, parameter names and operators.
    pub fn expr(&self) -> &Expr {
        &self.expr
    }

    /// The value when it depends on no parameter.
    pub(crate) fn as_number(&self) -> Option<f64> {
        match self.expr {
            Expr::Number(x) => Some(x),
            _ => None,
        }
    }

    /// The parameters it depends on, each once, in order of appearance.
    pub(crate) fn parameter_names(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for n in self.expr.names() {
            if !out.contains(&n) {
                out.push(n);
            }
        }
        out
    }
}

/// Constants and parameters of a model, with the file name for errors.
#[derive(Debug, Clone)]
pub struct Scope {
    file: String,
    constants: IndexMap<String, f64>,
    params: IndexMap<String, Parameter>,
    /// Constants and parameters whose definition is in error: a use of one
    /// is refused without repeating the unknown-name message.
    broken: Vec<String>,
}

/// Parameter values at which a description is evaluated (physical units);
/// a parameter not listed takes its nominal value.
pub type Point<'a> = [(&'a str, f64)];

/// The largest magnitude of a numeric field after folding: beyond it, the
/// products of the assembly (a mass times a squared distance, ...)
/// overflow or lose every significant digit.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// Echoed expressions are cut at this many characters.
pub(crate) const ECHO_LEN: usize = 200;

/// The end of the reason of an error that only follows from another: the
/// use of a constant or parameter whose definition is in error.
const CONSEQUENCE: &str = " cannot be used: its definition is in error";

/// Whether `e` only follows from an error reported at the definition of a
/// constant or parameter (validation leaves it out).
pub(crate) fn is_consequence(e: &Error) -> bool {
    matches!(e, Error::Spec { reason, .. } if reason.ends_with(CONSEQUENCE))
}

const FUNCTIONS: [&str; 5] = ["pi", "sqrt", "sin", "cos", "tan"];

impl Scope {
    /// Evaluates the constants in order and builds the parameters; the
    /// first error found (see [`Scope::build`] for all of them).
    pub fn new(spec: &ModelSpec, file: &str) -> Result<Scope> {
        let (scope, errors) = Scope::build(spec, file);
        match Error::collect(errors) {
            Some(e) => Err(e),
            None => Ok(scope),
        }
    }

    /// Evaluates the constants in order and builds the parameters, with
    /// every error found; a constant or parameter in error is left out.
    pub fn build(spec: &ModelSpec, file: &str) -> (Scope, Vec<Error>) {
        let mut scope = Scope {
            file: file.to_string(),
            constants: IndexMap::new(),
            params: IndexMap::new(),
            broken: Vec::new(),
        };
        let mut errors = Vec::new();
        for (name, v) in &spec.constants {
            let key = format!("constants.{name}");
            let r = scope
                .check_new_name(name, &key, false)
                .and_then(|()| scope.number(v, &key));
            match r {
                Ok(x) => {
                    scope.constants.insert(name.clone(), x);
                }
                Err(e) => {
                    errors.push(e);
                    scope.broken.push(name.clone());
                }
            }
        }
        for (name, p) in &spec.params {
            let key = format!("params.{name}");
            match scope.define(name, p, &key) {
                Ok(parameter) => {
                    scope.params.insert(name.clone(), parameter);
                }
                Err(e) => {
                    errors.push(e);
                    scope.broken.push(name.clone());
                }
            }
        }
        (scope, errors)
    }

    fn define(&self, name: &str, p: &ParamSpec, key: &str) -> Result<Parameter> {
        self.check_new_name(name, key, true)?;
        let nominal = self.number(&p.nominal, &format!("{key}.nominal"));
        let range = match (&p.range, &p.percent, &p.plus_minus) {
            (Some([lo, hi]), None, None) => {
                let lo = self.number(lo, &format!("{key}.range[0]"));
                let hi = self.number(hi, &format!("{key}.range[1]"));
                match (lo, hi) {
                    (Ok(lo), Ok(hi)) if lo > hi => {
                        return Err(self.error(
                            &format!("{key}.range"),
                            format!("range [{lo}, {hi}] is reversed: the lower bound comes first"),
                        ))
                    }
                    (Ok(lo), Ok(hi)) if lo == hi => {
                        return Err(self.error(
                            &format!("{key}.range"),
                            format!("range [{lo}, {hi}] has zero width (use a constant)"),
                        ))
                    }
                    (lo, hi) => Ok(Range::Interval(lo?, hi?)),
                }
            }
            (None, Some(pc), None) => self
                .number(pc, &format!("{key}.percent"))
                .map(Range::Percent),
            (None, None, Some(d)) => self
                .number(d, &format!("{key}.plus_minus"))
                .map(Range::PlusMinus),
            _ => {
                return Err(self.error(key, "give exactly one of `range`, `percent`, `plus_minus`"))
            }
        };
        let (nominal, range) = match (nominal, range) {
            (Ok(n), Ok(r)) => (n, r),
            (n, r) => {
                let errors = [n.err(), r.err()].into_iter().flatten().collect();
                return Err(Error::collect(errors).expect("one of them failed"));
            }
        };
        let built = if p.angle {
            Parameter::angle(name, nominal, range)
        } else {
            Parameter::new(name, nominal, range)
        };
        let parameter = built.map_err(|e| {
            let reason = strip_parameter_prefix(&e);
            let error = self.error(key, reason.clone());
            match parameter_field(p, &reason) {
                Some(f) => error.with_field(f),
                None => error,
            }
        })?;
        for (bound, x) in [("lower", parameter.lo()), ("upper", parameter.hi())] {
            if x.abs() > MAX_MAGNITUDE {
                return Err(self.error(
                    key,
                    format!("the {bound} bound {x:e} exceeds {MAX_MAGNITUDE:e} in magnitude"),
                ));
            }
        }
        Ok(parameter)
    }

    fn check_new_name(&self, name: &str, key: &str, parameter: bool) -> Result<()> {
        let problem = identifiers::problem(name);
        if let Some(Problem::Grammar(reason)) = &problem {
            return Err(self.error(key, reason.as_str()));
        }
        if FUNCTIONS.contains(&name) {
            return Err(self.error(key, format!("`{name}` is a reserved name")));
        }
        if let (true, Some(Problem::Keyword(lang))) = (parameter, &problem) {
            return Err(self.error(
                key,
                format!("`{name}` is a {lang} keyword: parameter names become identifiers of the generated code"),
            ));
        }
        if self.constants.contains_key(name) || self.params.contains_key(name) {
            return Err(self.error(key, format!("`{name}` is defined twice")));
        }
        Ok(())
    }

    /// An error at `key` of this model file.
    pub fn error(&self, key: &str, reason: impl Into<String>) -> Error {
        Error::spec(self.file.clone(), key, reason)
    }

    /// A block's refusal (`Error::Block`'s reason) as an error at `key`,
    /// about the entry of that table the reason starts with.
    pub fn block_error(&self, key: &str, reason: String) -> Error {
        Error::from_block_reason(&self.file, key, reason)
    }

    /// `value`, which validation requires at `key`; an error rather than a
    /// panic should a caller skip validation.
    pub fn required<'a, T>(&self, value: &'a Option<T>, key: &str) -> Result<&'a T> {
        value
            .as_ref()
            .ok_or_else(|| self.error(key, "missing (required for this kind)"))
    }

    /// `BODY.POINT` at `key` split into its two names (checked by validation).
    pub(crate) fn body_point<'a>(&self, text: &'a str, key: &str) -> Result<(&'a str, &'a str)> {
        crate::spec::validate::split_point(text).ok_or_else(|| {
            self.error(key, format!("`{text}` is not of the form BODY.POINT"))
                .with_name(text)
        })
    }

    /// The parameters, in declaration order.
    pub fn parameters(&self) -> impl Iterator<Item = &Parameter> {
        self.params.values()
    }

    fn parse(&self, v: &ValueSpec, key: &str) -> Result<Expr> {
        match v {
            ValueSpec::Number(x) => Ok(Expr::Number(*x)),
            ValueSpec::Text(t) => expr::parse(t).map_err(|e| {
                self.error(
                    key,
                    format!("cannot read `{}`: {e}", crate::names::echo(t, ECHO_LEN)),
                )
            }),
        }
    }

    /// The parameter `name` (declared in `[params]`).
    pub fn parameter(&self, name: &str) -> Option<&Parameter> {
        self.params.get(name)
    }

    /// A numeric field that must not depend on a parameter.
    pub fn number(&self, v: &ValueSpec, key: &str) -> Result<f64> {
        self.quantity(v, key)?
            .as_number()
            .ok_or_else(|| self.error(key, "must be a constant (it depends on a parameter)"))
    }

    /// A numeric field (may depend on parameters other than angles), with
    /// its constants folded: finite and at most [`MAX_MAGNITUDE`] in
    /// magnitude at the nominal and, for a field with one occurrence of one
    /// parameter (monotone between its bounds), at both bounds.
    pub(crate) fn quantity(&self, v: &ValueSpec, key: &str) -> Result<Quantity> {
        let q = Quantity {
            key: key.to_string(),
            expr: self.fold(&self.parse(v, key)?, key)?,
        };
        self.at(&q, &[])?;
        let names = q.expr.names();
        if let [name] = names.as_slice() {
            if let Some(p) = self.params.get(*name) {
                for x in [p.lo(), p.hi()] {
                    self.at(&q, &[(name, x)])?;
                }
            }
        }
        Ok(q)
    }

    /// The number quantity `q` takes at parameter values `at` (the
    /// parameters not listed at their nominal): finite and at most
    /// [`MAX_MAGNITUDE`] in magnitude.
    pub fn at(&self, q: &Quantity, at: &Point) -> Result<f64> {
        let x = self.eval_at(&q.expr, at);
        self.magnitude(x, &q.key).map(|()| x)
    }

    /// A folded number: finite and at most [`MAX_MAGNITUDE`] in magnitude.
    fn magnitude(&self, x: f64, key: &str) -> Result<()> {
        if !x.is_finite() {
            return Err(self.error(key, format!("{x} is not a finite number")));
        }
        if x.abs() > MAX_MAGNITUDE {
            return Err(self.error(key, format!("{x:e} exceeds {MAX_MAGNITUDE:e} in magnitude")));
        }
        Ok(())
    }

    /// A vector of `n` numeric fields.
    pub(crate) fn quantities(&self, v: &[ValueSpec], n: usize, key: &str) -> Result<Vec<Quantity>> {
        if v.len() != n {
            return Err(self.error(key, format!("expected {n} values, got {}", v.len())));
        }
        let mut out = Vec::with_capacity(n);
        let mut errors = Vec::new();
        for (i, x) in v.iter().enumerate() {
            match self.quantity(x, &format!("{key}[{i}]")) {
                Ok(q) => out.push(q),
                Err(e) => errors.push(e),
            }
        }
        match Error::collect(errors) {
            Some(e) => Err(e),
            None => Ok(out),
        }
    }

    /// A vector of `n` constant fields.
    pub fn numbers(&self, v: &[ValueSpec], n: usize, key: &str) -> Result<Vec<f64>> {
        if v.len() != n {
            return Err(self.error(key, format!("expected {n} values, got {}", v.len())));
        }
        v.iter()
            .enumerate()
            .map(|(i, x)| self.number(x, &format!("{key}[{i}]")))
            .collect()
    }

    /// A joint angle: a constant, or `p`, `-p`, `p + c`, `-p + c` (also `p - c`, `c + p`) with `p` an angle parameter.
    pub fn angle(&self, v: &ValueSpec, key: &str) -> Result<Angle> {
        let e = self.parse(v, key)?;
        let refuse = || {
            self.error(key, "an angle must be a constant or p, -p, p + c, -p + c with p an angle parameter and c a constant")
        };
        let param = |e: &Expr| -> Result<Option<(Parameter, bool)>> {
            let (name, negated) = match e {
                Expr::Name(n) => (n, false),
                Expr::Neg(inner) => match inner.as_ref() {
                    Expr::Name(n) => (n, true),
                    _ => return Ok(None),
                },
                _ => return Ok(None),
            };
            match self.params.get(name.as_str()) {
                Some(p) if p.is_angle() => Ok(Some((p.clone(), negated))),
                Some(_) => Err(self
                    .error(
                        key,
                        format!(
                            "`{name}` is not an angle parameter (declare it with angle = true)"
                        ),
                    )
                    .with_name(name.as_str())),
                None => Ok(None),
            }
        };
        if e.names().iter().all(|n| !self.params.contains_key(*n)) {
            return Ok(Angle::Fixed(self.number(v, key)?));
        }
        if let Some((parameter, negated)) = param(&e)? {
            return Ok(Angle::Param {
                parameter,
                negated,
                offset: 0.0,
            });
        }
        let Expr::Binary(op @ (Op::Add | Op::Sub), a, b) = &e else {
            return Err(refuse());
        };
        let constant = |x: &Expr| -> Option<f64> {
            match self.fold(x, key) {
                Ok(Expr::Number(x)) => Some(x),
                _ => None,
            }
        };
        let (parameter, negated, offset) = match (param(a)?, param(b)?, *op) {
            (Some((p, n)), None, Op::Add) => (p, n, constant(b).ok_or_else(refuse)?),
            (Some((p, n)), None, Op::Sub) => (p, n, -constant(b).ok_or_else(refuse)?),
            (None, Some((p, n)), Op::Add) => (p, n, constant(a).ok_or_else(refuse)?),
            _ => return Err(refuse()),
        };
        self.magnitude(offset, key)?;
        Ok(Angle::Param {
            parameter,
            negated,
            offset,
        })
    }

    /// `e` with its constants folded: the names left are non-angle
    /// parameters; an unknown name, an angle parameter outside a joint
    /// angle, a function of a parameter or a non-finite constant part is
    /// an error at `key`.
    fn fold(&self, e: &Expr, key: &str) -> Result<Expr> {
        let finite = |r: f64, what: &dyn Fn() -> String| -> Result<Expr> {
            if r.is_finite() {
                Ok(Expr::Number(r))
            } else {
                Err(self.error(key, what()))
            }
        };
        Ok(match e {
            Expr::Number(x) => Expr::Number(*x),
            Expr::Name(n) if n == "pi" => Expr::Number(std::f64::consts::PI),
            Expr::Name(n) => {
                if let Some(x) = self.constants.get(n.as_str()) {
                    Expr::Number(*x)
                } else if let Some(p) = self.params.get(n.as_str()) {
                    if p.is_angle() {
                        return Err(self
                            .error(
                                key,
                                format!("angle parameter `{n}` can only be a joint angle"),
                            )
                            .with_name(n.as_str()));
                    }
                    Expr::Name(n.clone())
                } else if self.broken.contains(n) {
                    return Err(self
                        .error(key, format!("`{n}`{CONSEQUENCE}"))
                        .with_name(n.as_str()));
                } else {
                    let known = self
                        .constants
                        .keys()
                        .chain(self.params.keys())
                        .map(String::as_str)
                        .chain(FUNCTIONS);
                    return Err(self
                        .error(
                            key,
                            format!(
                                "unknown name `{}` (not a constant or parameter){}",
                                crate::names::echo(n, ECHO_LEN),
                                crate::names::did_you_mean(n, known)
                            ),
                        )
                        .with_name(n.as_str()));
                }
            }
            Expr::Neg(a) => match self.fold(a, key)? {
                Expr::Number(x) => Expr::Number(-x),
                a => Expr::Neg(Box::new(a)),
            },
            Expr::Binary(op, a, b) => match (self.fold(a, key)?, self.fold(b, key)?) {
                (Expr::Number(x), Expr::Number(y)) => finite(binary(*op, x, y), &|| {
                    format!(
                        "the expression gives {} (division by zero?)",
                        binary(*op, x, y)
                    )
                })?,
                (a, b) => Expr::Binary(*op, Box::new(a), Box::new(b)),
            },
            Expr::Pow(a, k) => match self.fold(a, key)? {
                Expr::Number(x) => finite(x.powi(*k), &|| format!("{x}^{k} is not finite"))?,
                a => Expr::Pow(Box::new(a), *k),
            },
            Expr::Call(f, a) => match self.fold(a, key)? {
                Expr::Number(x) => {
                    finite(f.apply(x), &|| format!("{}({x}) is not finite", f.name()))?
                }
                _ => {
                    return Err(self.error(
                        key,
                        format!(
                            "{}() of a parameter is not rational: its argument must be constant",
                            f.name()
                        ),
                    ))
                }
            },
        })
    }

    /// The number a folded expression takes with the parameters at `at`
    /// (the others at their nominal); not checked for finiteness.
    fn eval_at(&self, e: &Expr, at: &Point) -> f64 {
        match e {
            Expr::Number(x) => *x,
            Expr::Name(n) => at
                .iter()
                .find(|(name, _)| name == n)
                .map(|(_, x)| *x)
                .or_else(|| self.params.get(n.as_str()).map(Parameter::nominal))
                .unwrap_or(f64::NAN),
            Expr::Neg(a) => -self.eval_at(a, at),
            Expr::Binary(op, a, b) => binary(*op, self.eval_at(a, at), self.eval_at(b, at)),
            Expr::Pow(a, k) => self.eval_at(a, at).powi(*k),
            Expr::Call(f, a) => f.apply(self.eval_at(a, at)),
        }
    }
}

/// `x op y`.
fn binary(op: Op, x: f64, y: f64) -> f64 {
    match op {
        Op::Add => x + y,
        Op::Sub => x - y,
        Op::Mul => x * y,
        Op::Div => x / y,
    }
}

/// `parameter `x`: reason` without the prefix, for key-path errors.
/// The entry of the parameter's table that a [`crate::lft::Parameter`]
/// error is about: `Parameter::new` names the value it refuses first
/// (`nominal 1e400 is not finite`, `percent = -3 must be positive`, `range
/// [2, 1] is reversed`), among the entries the description gives.
fn parameter_field(p: &ParamSpec, reason: &str) -> Option<&'static str> {
    [
        ("nominal", true),
        ("range", p.range.is_some()),
        ("percent", p.percent.is_some()),
        ("plus_minus", p.plus_minus.is_some()),
        ("angle", p.angle),
    ]
    .into_iter()
    .find(|(k, given)| *given && reason.strip_prefix(k).is_some_and(|r| r.starts_with(' ')))
    .map(|(k, _)| k)
}

fn strip_parameter_prefix(e: &Error) -> String {
    match e {
        Error::Parameter { reason, .. } => reason.clone(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scope() -> Scope {
        let spec = ModelSpec::from_toml(
            r#"
name = "t"
[constants]
L = 2.0
half = "L / 2"
[params.m]
nominal = "10 * half"
percent = 10
[params.theta]
nominal = 0.0
range = ["-pi", "pi"]
angle = true
[bodies.b]
kind = "rigid"
[base]
body = "b"
point = "O"
free = true
"#,
            "t.toml",
        )
        .unwrap();
        Scope::new(&spec, "t.toml").unwrap()
    }

    #[test]
    fn constants_fold_and_parameters_stay_names() {
        let s = scope();
        assert_eq!(
            s.number(&ValueSpec::Text("half * 3 + sqrt(4)".into()), "k")
                .unwrap(),
            5.0
        );
        let q = s
            .quantity(&ValueSpec::Text("2 * m + L^2".into()), "k")
            .unwrap();
        // The constant part is folded: 2 m + 4.
        assert_eq!(
            q.expr(),
            &Expr::Binary(
                Op::Add,
                Box::new(Expr::Binary(
                    Op::Mul,
                    Box::new(Expr::Number(2.0)),
                    Box::new(Expr::Name("m".into()))
                )),
                Box::new(Expr::Number(4.0))
            )
        );
        assert_eq!(q.parameter_names(), ["m"]);
        assert_eq!(s.at(&q, &[("m", 11.0)]).unwrap(), 26.0);
        assert_eq!(s.at(&q, &[]).unwrap(), 24.0);
        assert_eq!(
            s.parameters().map(|p| p.name()).collect::<Vec<_>>(),
            ["m", "theta"]
        );
        let inv = s.quantity(&ValueSpec::Text("m^-2".into()), "k").unwrap();
        assert!((s.at(&inv, &[("m", 9.5)]).unwrap() - 9.5f64.powi(-2)).abs() < 1e-15);
        // One occurrence of one parameter: checked at both bounds (m in [9, 11]).
        let e = s
            .quantity(&ValueSpec::Text("1 / (m - 9)".into()), "k")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "t.toml: k: inf is not a finite number");
    }

    #[test]
    fn angles_accept_only_the_four_forms() {
        let s = scope();
        let a = |t: &str| s.angle(&ValueSpec::Text(t.into()), "joints.j.angle");
        assert!(
            matches!(a("theta").unwrap(), Angle::Param { negated: false, offset, .. } if offset == 0.0)
        );
        assert!(
            matches!(a("-theta + pi / 2").unwrap(), Angle::Param { negated: true, offset, .. } if (offset - std::f64::consts::FRAC_PI_2).abs() < 1e-15)
        );
        assert!(matches!(a("theta - 1").unwrap(), Angle::Param { offset, .. } if offset == -1.0));
        let e = a("theta + 1e200").unwrap_err().to_string();
        assert_eq!(
            e,
            "t.toml: joints.j.angle: 1e200 exceeds 1e100 in magnitude"
        );
        assert!(matches!(a("L / 4").unwrap(), Angle::Fixed(x) if x == 0.5));
        for bad in ["2 * theta", "theta + m", "theta * theta", "m"] {
            let e = a(bad).unwrap_err().to_string();
            assert!(e.starts_with("t.toml: joints.j.angle: "), "{bad}: {e}");
        }
        assert!(s.quantity(&ValueSpec::Text("theta".into()), "k").is_err());
        assert!(s.quantity(&ValueSpec::Text("sin(m)".into()), "k").is_err());
        assert!(s
            .quantity(&ValueSpec::Text("nope + 1".into()), "k")
            .unwrap_err()
            .to_string()
            .contains("unknown name `nope`"));
        assert!(s.number(&ValueSpec::Text("1 / 0".into()), "k").is_err());
    }
}
