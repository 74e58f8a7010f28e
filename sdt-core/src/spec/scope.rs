//! Names in scope while a model description is read: constants (folded to
//! numbers in order) and parameters; turns value fields into block data.

use indexmap::IndexMap;

use super::expr::{self, Expr, Op};
use super::{ModelSpec, ParamSpec, ValueSpec};
use crate::blocks::Angle;
use crate::error::{Error, Result};
use crate::lft::{Lft, Parameter, Range, Value};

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
pub const ECHO_LEN: usize = 200;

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
            match scope.parameter(name, p, &key) {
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

    fn parameter(&self, name: &str, p: &ParamSpec, key: &str) -> Result<Parameter> {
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
        let parameter = built.map_err(|e| self.error(key, strip_parameter_prefix(&e)))?;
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
        if let Some(reason) = crate::names::grammar_problem(name) {
            return Err(self.error(key, reason));
        }
        if FUNCTIONS.contains(&name) {
            return Err(self.error(key, format!("`{name}` is a reserved name")));
        }
        if let (true, Some(lang)) = (parameter, crate::names::keyword_of(name)) {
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
        Error::Spec {
            file: self.file.clone(),
            key: key.to_string(),
            reason: reason.into(),
        }
    }

    /// `value`, which validation requires at `key`; an error rather than a
    /// panic should a caller skip validation.
    pub fn required<'a, T>(&self, value: &'a Option<T>, key: &str) -> Result<&'a T> {
        value
            .as_ref()
            .ok_or_else(|| self.error(key, "missing (required for this kind)"))
    }

    /// `BODY.POINT` at `key` split into its two names (checked by validation).
    pub fn body_point<'a>(&self, text: &'a str, key: &str) -> Result<(&'a str, &'a str)> {
        crate::spec::validate::split_point(text)
            .ok_or_else(|| self.error(key, format!("`{text}` is not of the form BODY.POINT")))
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

    /// A field that must not depend on a parameter.
    pub fn number(&self, v: &ValueSpec, key: &str) -> Result<f64> {
        match self.value(v, key)? {
            Value::Number(x) => Ok(x),
            Value::Lft(_) => Err(self.error(key, "must be a constant (it depends on a parameter)")),
        }
    }

    /// A numeric field (may depend on parameters other than angles): finite
    /// and at most [`MAX_MAGNITUDE`] in magnitude (at the nominal and, when
    /// known, at the bounds over the parameter box).
    pub fn value(&self, v: &ValueSpec, key: &str) -> Result<Value> {
        let value = self.eval(&self.parse(v, key)?, key, None)?;
        self.magnitude(value.nominal()?, key)?;
        if let Some((lo, hi)) = value.bounds() {
            self.magnitude(lo, key)?;
            self.magnitude(hi, key)?;
        }
        Ok(value)
    }

    /// The number a numeric field takes at parameter values `at` (the
    /// parameters not listed at their nominal).
    pub fn value_at(&self, v: &ValueSpec, key: &str, at: &Point) -> Result<f64> {
        match self.eval(&self.parse(v, key)?, key, Some(at))? {
            Value::Number(x) => self.magnitude(x, key).map(|()| x),
            Value::Lft(_) => Err(self.error(key, "internal: a parameter left at a point")),
        }
    }

    /// The parameters a numeric field depends on (none if it does not parse).
    pub fn params_of(&self, v: &ValueSpec) -> Vec<&Parameter> {
        let ValueSpec::Text(t) = v else {
            return Vec::new();
        };
        let Ok(e) = expr::parse(t) else {
            return Vec::new();
        };
        let mut out: Vec<&Parameter> = Vec::new();
        for n in e.names() {
            if let Some(p) = self.params.get(n) {
                if !out.iter().any(|q| q.name() == p.name()) {
                    out.push(p);
                }
            }
        }
        out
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
    pub fn values(&self, v: &[ValueSpec], n: usize, key: &str) -> Result<Vec<Value>> {
        if v.len() != n {
            return Err(self.error(key, format!("expected {n} values, got {}", v.len())));
        }
        v.iter()
            .enumerate()
            .map(|(i, x)| self.value(x, &format!("{key}[{i}]")))
            .collect()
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
                Some(_) => Err(self.error(
                    key,
                    format!("`{name}` is not an angle parameter (declare it with angle = true)"),
                )),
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
            x.names()
                .iter()
                .all(|n| !self.params.contains_key(*n))
                .then(|| self.eval(x, key, None).ok())
                .flatten()
                .and_then(|v| {
                    if let Value::Number(x) = v {
                        Some(x)
                    } else {
                        None
                    }
                })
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

    /// The value of `e`; with `at`, parameters are replaced by numbers (the
    /// listed values, else their nominal) and the value is a number.
    fn eval(&self, e: &Expr, key: &str, at: Option<&Point>) -> Result<Value> {
        let lft = |v: Value| v.to_lft();
        let wrap = |r: Result<Lft>| -> Result<Value> {
            Value::from_lft(r.map_err(|err| self.error(key, err.to_string()))?)
        };
        Ok(match e {
            Expr::Number(x) => Value::Number(*x),
            Expr::Name(n) if n == "pi" => Value::Number(std::f64::consts::PI),
            Expr::Name(n) => {
                if let Some(x) = self.constants.get(n.as_str()) {
                    Value::Number(*x)
                } else if let Some(p) = self.params.get(n.as_str()) {
                    if p.is_angle() {
                        return Err(self.error(
                            key,
                            format!("angle parameter `{n}` can only be a joint angle"),
                        ));
                    }
                    match at {
                        Some(at) => Value::Number(
                            at.iter()
                                .find(|(name, _)| name == n)
                                .map_or(p.nominal(), |(_, x)| *x),
                        ),
                        None => Value::from(p),
                    }
                } else if self.broken.contains(n) {
                    return Err(self.error(key, format!("`{n}`{CONSEQUENCE}")));
                } else {
                    let known = self
                        .constants
                        .keys()
                        .chain(self.params.keys())
                        .map(String::as_str)
                        .chain(FUNCTIONS);
                    return Err(self.error(
                        key,
                        format!(
                            "unknown name `{}` (not a constant or parameter){}",
                            crate::names::echo(n, ECHO_LEN),
                            crate::names::did_you_mean(n, known)
                        ),
                    ));
                }
            }
            Expr::Neg(a) => match self.eval(a, key, at)? {
                Value::Number(x) => Value::Number(-x),
                v => wrap(lft(v)?.scaled(-1.0))?,
            },
            Expr::Binary(op, a, b) => match (self.eval(a, key, at)?, self.eval(b, key, at)?) {
                (Value::Number(x), Value::Number(y)) => {
                    let r = match op {
                        Op::Add => x + y,
                        Op::Sub => x - y,
                        Op::Mul => x * y,
                        Op::Div => x / y,
                    };
                    if !r.is_finite() {
                        return Err(self
                            .error(key, format!("the expression gives {r} (division by zero?)")));
                    }
                    Value::Number(r)
                }
                (x, y) => {
                    let (x, y) = (lft(x)?, lft(y)?);
                    wrap(match op {
                        Op::Add => (x + y).build(),
                        Op::Sub => (x - y).build(),
                        Op::Mul => (x * y).build(),
                        Op::Div => (x / y).build(),
                    })?
                }
            },
            Expr::Pow(a, k) => match self.eval(a, key, at)? {
                Value::Number(x) => {
                    let r = x.powi(*k);
                    if !r.is_finite() {
                        return Err(self.error(key, format!("{x}^{k} is not finite")));
                    }
                    Value::Number(r)
                }
                v => {
                    let base = lft(v)?;
                    let mut acc = Lft::scalar(1.0)?;
                    for _ in 0..k.unsigned_abs() {
                        acc = wrap((&acc * &base).build())?.to_lft()?;
                    }
                    if *k < 0 {
                        acc = wrap((1.0 / acc).build())?.to_lft()?;
                    }
                    wrap(Ok(acc))?
                }
            },
            Expr::Call(f, a) => match self.eval(a, key, at)? {
                Value::Number(x) => {
                    let r = f.apply(x);
                    if !r.is_finite() {
                        return Err(self.error(key, format!("{}({x}) is not finite", f.name())));
                    }
                    Value::Number(r)
                }
                Value::Lft(_) => {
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
}

/// `parameter `x`: reason` without the prefix, for key-path errors.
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
    fn constants_fold_and_parameters_become_lfts() {
        let s = scope();
        assert_eq!(
            s.number(&ValueSpec::Text("half * 3 + sqrt(4)".into()), "k")
                .unwrap(),
            5.0
        );
        let v = s
            .value(&ValueSpec::Text("2 * m + L^2".into()), "k")
            .unwrap();
        let Value::Lft(l) = &v else { panic!("{v:?}") };
        assert_eq!(l.eval(&[("m", 11.0)]).unwrap().d()[(0, 0)], 26.0);
        assert_eq!(
            s.parameters().map(|p| p.name()).collect::<Vec<_>>(),
            ["m", "theta"]
        );
        let inv = s
            .value(&ValueSpec::Text("m^-2".into()), "k")
            .unwrap()
            .to_lft()
            .unwrap();
        assert!((inv.eval(&[("m", 9.5)]).unwrap().d()[(0, 0)] - 9.5f64.powi(-2)).abs() < 1e-15);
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
        assert!(s.value(&ValueSpec::Text("theta".into()), "k").is_err());
        assert!(s.value(&ValueSpec::Text("sin(m)".into()), "k").is_err());
        assert!(s
            .value(&ValueSpec::Text("nope + 1".into()), "k")
            .unwrap_err()
            .to_string()
            .contains("unknown name `nope`"));
        assert!(s.number(&ValueSpec::Text("1 / 0".into()), "k").is_err());
    }
}
