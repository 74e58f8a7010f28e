//! Scalar data that may depend on parameters, and matrices built from them.

use nalgebra::DMatrix;

use super::model::Lft;
use super::param::Parameter;
use crate::error::{Error, Result};

/// A scalar datum of a block (mass, inertia entry, coordinate, frequency,
/// ...): a number, or an expression of parameters held as a 1x1 static LFT.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number (SI units).
    Number(f64),
    /// A parameter-dependent expression (1x1, no states).
    Lft(Box<Lft>),
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Number(x)
    }
}

impl From<&Parameter> for Value {
    /// The parameter's LFT variable (for an angle, `tan(theta / 4)`: angles
    /// enter blocks through the rotation builders, not as plain values).
    fn from(p: &Parameter) -> Self {
        Value::Lft(Box::new(Lft::parameter(p)))
    }
}

impl Value {
    /// A parameter-dependent value from a 1x1 static LFT.
    pub fn from_lft(lft: Lft) -> Result<Value> {
        if lft.nu() != 1 || lft.ny() != 1 || lft.nx() != 0 {
            return Err(Error::dimension(
                "a scalar value",
                format!(
                    "a {}x{} LFT with {} states is not a static scalar",
                    lft.ny(),
                    lft.nu(),
                    lft.nx()
                ),
            ));
        }
        Ok(if lft.blocks().is_empty() {
            Value::Number(lft.augmented().d()[(0, 0)])
        } else {
            Value::Lft(Box::new(lft))
        })
    }

    /// The value at the nominal parameters.
    pub fn nominal(&self) -> Result<f64> {
        match self {
            Value::Number(x) => Ok(*x),
            Value::Lft(l) => Ok(l.nominal()?.d()[(0, 0)]),
        }
    }

    /// The smallest and largest values over the parameter box, when they are
    /// known exactly (a number, or an expression affine in one parameter);
    /// `None` otherwise.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        match self {
            Value::Number(x) => Some((*x, *x)),
            Value::Lft(l) => {
                let [b] = l.blocks() else { return None };
                if b.occurrences != 1 || b.parameter.is_angle() {
                    return None;
                }
                // Affine in one parameter with one occurrence: monotone, extremes at the ends.
                let at = |v: f64| {
                    l.eval(&[(b.parameter.name(), v)])
                        .ok()
                        .map(|s| s.d()[(0, 0)])
                };
                let (lo, hi) = (at(b.parameter.lo())?, at(b.parameter.hi())?);
                Some((lo.min(hi), lo.max(hi)))
            }
        }
    }

    /// `-v`.
    pub fn negated(&self) -> Result<Value> {
        match self {
            Value::Number(x) => Ok(Value::Number(-x)),
            Value::Lft(l) => Value::from_lft(l.scaled(-1.0)?),
        }
    }

    /// Whether the value depends on no parameter.
    pub fn is_number(&self) -> bool {
        matches!(self, Value::Number(_))
    }

    /// As a 1x1 static LFT.
    pub fn to_lft(&self) -> Result<Lft> {
        match self {
            Value::Number(x) => Lft::scalar(*x),
            Value::Lft(l) => Ok((**l).clone()),
        }
    }
}

/// A static matrix LFT from its entries (row-major, equal row lengths):
/// numbers are folded into one constant, each parameter-dependent entry
/// adds `e_i v_ij f_j^T`, and the Delta block is reduced at the end.
pub fn matrix(entries: &[Vec<Value>]) -> Result<Lft> {
    let rows = entries.len();
    let cols = entries.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 || entries.iter().any(|r| r.len() != cols) {
        return Err(Error::dimension(
            "matrix of values",
            format!(
                "{rows} rows of lengths {:?}",
                entries.iter().map(Vec::len).collect::<Vec<_>>()
            ),
        ));
    }
    let mut constant = DMatrix::zeros(rows, cols);
    let mut terms: Vec<(usize, usize, &Lft)> = Vec::new();
    for (i, row) in entries.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            match v {
                Value::Number(x) => constant[(i, j)] = *x,
                Value::Lft(l) => terms.push((i, j, l)),
            }
        }
    }
    let mut out = Lft::constant(constant)?;
    for (i, j, l) in terms {
        let mut e = DMatrix::zeros(rows, 1);
        e[i] = 1.0;
        let mut f = DMatrix::zeros(1, cols);
        f[j] = 1.0;
        out = (out + Lft::constant(e)? * l * Lft::constant(f)?).build()?;
    }
    if out.blocks().is_empty() {
        return Ok(out);
    }
    Ok(out.reduce(None)?.model)
}

/// The numbers of a matrix of values at the nominal parameters.
pub(crate) fn nominal_matrix(entries: &[Vec<Value>]) -> Result<DMatrix<f64>> {
    let rows = entries.len();
    let cols = entries.first().map_or(0, Vec::len);
    let mut m = DMatrix::zeros(rows, cols);
    for (i, row) in entries.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            m[(i, j)] = v.nominal()?;
        }
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lft::Range;

    #[test]
    fn matrix_of_values_folds_numbers_and_counts_occurrences() {
        let p = Parameter::new("x", 2.0, Range::PlusMinus(1.0)).unwrap();
        let x = Value::from(&p);
        let minus_x = Value::from_lft((-Lft::parameter(&p)).build().unwrap()).unwrap();
        // Skew matrix of [x, 0, 0]: rank 2 in x, so 2 occurrences.
        let z = Value::Number(0.0);
        let skew = matrix(&[
            vec![z.clone(), z.clone(), z.clone()],
            vec![z.clone(), z.clone(), minus_x.clone()],
            vec![z.clone(), x.clone(), z.clone()],
        ])
        .unwrap();
        assert_eq!(skew.occurrences(), vec![("x".to_string(), 2)]);
        let at = skew.eval(&[("x", 2.5)]).unwrap();
        assert_eq!(at.d()[(1, 2)], -2.5);
        assert_eq!(at.d()[(2, 1)], 2.5);
        // A rank-1 pattern needs 1.
        let r1 = matrix(&[vec![x.clone(), x.clone()], vec![x.clone(), x.clone()]]).unwrap();
        assert_eq!(r1.delta_size(), 1);
        assert_eq!(x.bounds(), Some((1.0, 3.0)));
        assert_eq!(minus_x.bounds(), Some((-3.0, -1.0)));
        assert!(matrix(&[vec![x.clone()], vec![]]).is_err());
    }
}
