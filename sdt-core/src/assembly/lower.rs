//! Lowering of the description's quantities to block values: a number
//! stays a number, an expression over parameters becomes an LFT built with
//! the LFT arithmetic (one occurrence of a parameter per appearance in the
//! expression, before the model's minimal reduction).

use crate::blocks::{Mat3, Vec3};
use crate::error::Result;
use crate::lft::{Lft, Value};
use crate::spec::expr::{Expr, Op};
use crate::spec::scope::{Quantity, Scope};
use crate::spec::ValueSpec;

/// The block value of `q`.
pub(crate) fn value(scope: &Scope, q: &Quantity) -> Result<Value> {
    lower(scope, q.expr(), q.key())
}

/// The block value of a field of the description read at `key` (for the
/// parts of the description that are not typed yet: joints, closures).
pub(crate) fn spec_value(scope: &Scope, v: &ValueSpec, key: &str) -> Result<Value> {
    value(scope, &scope.quantity(v, key)?)
}

/// A 3-vector of quantities.
pub(crate) fn vec3(scope: &Scope, q: &[Quantity; 3]) -> Result<Vec3> {
    Ok([
        value(scope, &q[0])?,
        value(scope, &q[1])?,
        value(scope, &q[2])?,
    ])
}

/// A 6-vector of quantities.
pub(crate) fn vec6(scope: &Scope, q: &[Quantity; 6]) -> Result<[Value; 6]> {
    let mut out: [Value; 6] = std::array::from_fn(|_| Value::Number(0.0));
    for (o, x) in out.iter_mut().zip(q) {
        *o = value(scope, x)?;
    }
    Ok(out)
}

/// A 3x3 matrix of quantities (rows).
pub(crate) fn mat3(scope: &Scope, q: &[[Quantity; 3]; 3]) -> Result<Mat3> {
    Ok([
        vec3(scope, &q[0])?,
        vec3(scope, &q[1])?,
        vec3(scope, &q[2])?,
    ])
}

fn lower(scope: &Scope, e: &Expr, key: &str) -> Result<Value> {
    let wrap = |r: Result<Lft>| -> Result<Value> {
        Value::from_lft(r.map_err(|err| scope.error(key, err.to_string()))?)
    };
    Ok(match e {
        Expr::Number(x) => Value::Number(*x),
        Expr::Name(n) => match scope.parameter(n) {
            Some(p) => Value::from(p),
            None => return Err(scope.error(key, format!("internal: `{n}` is not a parameter"))),
        },
        Expr::Neg(a) => lower(scope, a, key)?.negated()?,
        Expr::Binary(op, a, b) => {
            let (x, y) = (
                lower(scope, a, key)?.to_lft()?,
                lower(scope, b, key)?.to_lft()?,
            );
            wrap(match op {
                Op::Add => (x + y).build(),
                Op::Sub => (x - y).build(),
                Op::Mul => (x * y).build(),
                Op::Div => (x / y).build(),
            })?
        }
        Expr::Pow(a, k) => {
            let base = lower(scope, a, key)?.to_lft()?;
            let mut acc = Lft::scalar(1.0)?;
            for _ in 0..k.unsigned_abs() {
                acc = wrap((&acc * &base).build())?.to_lft()?;
            }
            if *k < 0 {
                acc = wrap((1.0 / acc).build())?.to_lft()?;
            }
            wrap(Ok(acc))?
        }
        Expr::Call(f, _) => {
            return Err(scope.error(
                key,
                format!("internal: {}() of a parameter left after folding", f.name()),
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::ModelSpec;

    #[test]
    fn parameters_become_lfts_with_the_expression_s_value() {
        let spec = ModelSpec::from_toml(
            r#"
name = "t"
[constants]
L = 2.0
[params.m]
nominal = 10
percent = 10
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
        let s = Scope::new(&spec, "t.toml").unwrap();
        let v = spec_value(&s, &ValueSpec::Text("2 * m + L^2".into()), "k").unwrap();
        let Value::Lft(l) = &v else { panic!("{v:?}") };
        assert_eq!(l.eval(&[("m", 11.0)]).unwrap().d()[(0, 0)], 26.0);
        let inv = spec_value(&s, &ValueSpec::Text("m^-2".into()), "k")
            .unwrap()
            .to_lft()
            .unwrap();
        assert!((inv.eval(&[("m", 9.5)]).unwrap().d()[(0, 0)] - 9.5f64.powi(-2)).abs() < 1e-15);
        let neg = spec_value(&s, &ValueSpec::Text("-(m - L)".into()), "k")
            .unwrap()
            .to_lft()
            .unwrap();
        assert_eq!(neg.eval(&[("m", 9.0)]).unwrap().d()[(0, 0)], -7.0);
        assert_eq!(
            spec_value(&s, &ValueSpec::Text("L / 4".into()), "k").unwrap(),
            Value::Number(0.5)
        );
    }
}
