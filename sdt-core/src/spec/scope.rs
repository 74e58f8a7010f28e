//! Names in scope while a model description is read: constants (folded to
//! numbers in order) and parameters; turns value fields into block data.

use indexmap::IndexMap;

use super::expr::{self, Expr, Op};
use super::{ModelSpec, ValueSpec};
use crate::blocks::Angle;
use crate::error::{Error, Result};
use crate::lft::{Lft, Parameter, Range, Value};

/// Constants and parameters of a model, with the file name for errors.
#[derive(Debug, Clone)]
pub struct Scope {
    file: String,
    constants: IndexMap<String, f64>,
    params: IndexMap<String, Parameter>,
}

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

const FUNCTIONS: [&str; 5] = ["pi", "sqrt", "sin", "cos", "tan"];

impl Scope {
    /// Evaluates the constants in order and builds the parameters.
    pub fn new(spec: &ModelSpec, file: &str) -> Result<Scope> {
        let mut scope = Scope {
            file: file.to_string(),
            constants: IndexMap::new(),
            params: IndexMap::new(),
        };
        for (name, v) in &spec.constants {
            let key = format!("constants.{name}");
            scope.check_new_name(name, &key)?;
            let x = scope.number(v, &key)?;
            scope.constants.insert(name.clone(), x);
        }
        for (name, p) in &spec.params {
            let key = format!("params.{name}");
            scope.check_new_name(name, &key)?;
            let nominal = scope.number(&p.nominal, &format!("{key}.nominal"))?;
            let range = match (&p.range, &p.percent, &p.plus_minus) {
                (Some([lo, hi]), None, None) => Range::Interval(
                    scope.number(lo, &format!("{key}.range[0]"))?,
                    scope.number(hi, &format!("{key}.range[1]"))?,
                ),
                (None, Some(pc), None) => {
                    Range::Percent(scope.number(pc, &format!("{key}.percent"))?)
                }
                (None, None, Some(d)) => {
                    Range::PlusMinus(scope.number(d, &format!("{key}.plus_minus"))?)
                }
                _ => {
                    return Err(
                        scope.error(&key, "give exactly one of `range`, `percent`, `plus_minus`")
                    )
                }
            };
            let built = if p.angle {
                Parameter::angle(name, nominal, range)
            } else {
                Parameter::new(name, nominal, range)
            };
            let parameter = built.map_err(|e| scope.error(&key, strip_parameter_prefix(&e)))?;
            scope.params.insert(name.clone(), parameter);
        }
        Ok(scope)
    }

    fn check_new_name(&self, name: &str, key: &str) -> Result<()> {
        if !is_identifier(name) {
            return Err(self.error(key, format!("`{name}` is not an identifier")));
        }
        if FUNCTIONS.contains(&name) {
            return Err(self.error(key, format!("`{name}` is a reserved name")));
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
            ValueSpec::Number(x) if x.is_finite() => Ok(Expr::Number(*x)),
            ValueSpec::Number(x) => Err(self.error(key, format!("{x} is not a finite number"))),
            ValueSpec::Text(t) => {
                expr::parse(t).map_err(|e| self.error(key, format!("cannot read `{t}`: {e}")))
            }
        }
    }

    /// A field that must not depend on a parameter.
    pub fn number(&self, v: &ValueSpec, key: &str) -> Result<f64> {
        match self.eval(&self.parse(v, key)?, key)? {
            Value::Number(x) => Ok(x),
            Value::Lft(_) => Err(self.error(key, "must be a constant (it depends on a parameter)")),
        }
    }

    /// A numeric field (may depend on parameters other than angles).
    pub fn value(&self, v: &ValueSpec, key: &str) -> Result<Value> {
        self.eval(&self.parse(v, key)?, key)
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
                .then(|| self.eval(x, key).ok())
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
        Ok(Angle::Param {
            parameter,
            negated,
            offset,
        })
    }

    fn eval(&self, e: &Expr, key: &str) -> Result<Value> {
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
                    Value::from(p)
                } else {
                    return Err(self.error(
                        key,
                        format!("unknown name `{n}` (not a constant or parameter)"),
                    ));
                }
            }
            Expr::Neg(a) => match self.eval(a, key)? {
                Value::Number(x) => Value::Number(-x),
                v => wrap(lft(v)?.scaled(-1.0))?,
            },
            Expr::Binary(op, a, b) => match (self.eval(a, key)?, self.eval(b, key)?) {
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
            Expr::Pow(a, k) => match self.eval(a, key)? {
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
            Expr::Call(f, a) => match self.eval(a, key)? {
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
