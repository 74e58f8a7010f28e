//! Points of the parameter box: seeded Latin hypercube samples and
//! cartesian grids, in physical values (SI, radians for angles).
//!
//! The sampler is a Latin hypercube: each parameter's range is cut into `n`
//! equal intervals and every interval holds exactly one sample, whatever the
//! dimension and whatever `n`. A Sobol sequence balances its points only at
//! powers of two and needs a table of direction numbers per dimension; the
//! Latin hypercube needs neither, and its one-dimensional projections (what a
//! worst case over a dominant parameter depends on) are stratified exactly.
//! The samples are uniform in the physical value, not in the LFT variable
//! (`tan(theta / 4)` for an angle): an angle range is covered evenly in
//! radians.

use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};

use crate::error::{Error, Result};
use crate::lft::{Lft, Parameter};

/// A list of points of the parameter box: `values[k][i]` is the physical
/// value of parameter `names[i]` at point `k` (SI, radians for angles).
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterPoints {
    /// Parameter names, in the model's block order.
    pub names: Vec<String>,
    /// One row per point, one physical value per parameter.
    pub values: Vec<Vec<f64>>,
}

impl ParameterPoints {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Point `k` as `(name, value)` pairs, the form [`Lft::eval`] takes.
    /// Panics if `k` is out of range (an index the caller owns).
    pub fn pairs(&self, k: usize) -> Vec<(&str, f64)> {
        self.names
            .iter()
            .map(String::as_str)
            .zip(self.values[k].iter().copied())
            .collect()
    }
}

/// `n` Latin hypercube samples of the box of `params`, seeded: the same
/// seed gives the same points. Each parameter's range `[lo, hi]` is cut into
/// `n` intervals of equal width; a random permutation per parameter gives
/// each sample its interval, and a uniform draw its place inside.
pub fn latin_hypercube(params: &[&Parameter], n: usize, seed: u64) -> ParameterPoints {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut values = vec![vec![0.0; params.len()]; n];
    for (i, p) in params.iter().enumerate() {
        let mut strata: Vec<usize> = (0..n).collect();
        strata.shuffle(&mut rng);
        let width = (p.hi() - p.lo()) / n as f64;
        for (row, &s) in values.iter_mut().zip(&strata) {
            let u: f64 = rng.gen_range(0.0..1.0);
            // Clamped: lo + (s + u) width can round past hi by one ulp.
            row[i] = (p.lo() + (s as f64 + u) * width).clamp(p.lo(), p.hi());
        }
    }
    ParameterPoints {
        names: params.iter().map(|p| p.name().to_string()).collect(),
        values,
    }
}

/// One axis of a grid: `count` equally spaced values from `lo` to `hi`
/// (both included; `count = 1` gives `lo`), physical units.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    /// Parameter name.
    pub name: String,
    /// First value (physical units, rad for an angle).
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values, at least 1.
    pub count: usize,
}

impl GridAxis {
    /// The values along the axis.
    pub fn values(&self) -> Vec<f64> {
        if self.count == 1 {
            return vec![self.lo];
        }
        let step = (self.hi - self.lo) / (self.count - 1) as f64;
        (0..self.count)
            .map(|k| {
                if k + 1 == self.count {
                    self.hi
                } else {
                    self.lo + k as f64 * step
                }
            })
            .collect()
    }
}

/// The cartesian product of `axes` over the parameters of `lft`, the
/// parameters without an axis at their nominal value. The first axis varies
/// slowest. Errors name the axis: a name that is not a parameter of the
/// model, a parameter given two axes, a count of 0, bounds that are not
/// finite or lie outside the parameter's range.
pub fn grid(lft: &Lft, axes: &[GridAxis]) -> Result<ParameterPoints> {
    let params = lft.parameters();
    let mut index = Vec::with_capacity(axes.len());
    for (k, axis) in axes.iter().enumerate() {
        let err = |reason: String| Error::Argument {
            context: format!(
                "grid axis {}={}:{}:{}",
                axis.name, axis.lo, axis.hi, axis.count
            ),
            reason,
        };
        let Some(i) = params.iter().position(|p| p.name() == axis.name) else {
            return Err(err(format!(
                "`{}` is not a parameter of this model (parameters: {})",
                axis.name,
                params
                    .iter()
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        };
        if axes[..k].iter().any(|a| a.name == axis.name) {
            return Err(err("the parameter has two grid axes".into()));
        }
        if axis.count == 0 {
            return Err(err("the count must be at least 1".into()));
        }
        let p = params[i];
        for x in [axis.lo, axis.hi] {
            // The same check as the evaluation will make, said here once.
            p.normalise(x).map_err(|e| err(e.to_string()))?;
        }
        index.push(i);
    }
    let nominal: Vec<f64> = params.iter().map(|p| p.nominal()).collect();
    let mut values = vec![nominal];
    for (axis, &i) in axes.iter().zip(&index) {
        let along = axis.values();
        values = values
            .iter()
            .flat_map(|row| {
                along.iter().map(move |&x| {
                    let mut r = row.clone();
                    r[i] = x;
                    r
                })
            })
            .collect();
    }
    Ok(ParameterPoints {
        names: params.iter().map(|p| p.name().to_string()).collect(),
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lft::Range;

    /// Every one of the `n` intervals of every parameter holds exactly one
    /// sample (the defining property), the values stay in the box, the seed
    /// reproduces the points, and an angle is stratified in radians.
    #[test]
    fn latin_hypercube_stratifies_each_parameter() {
        let pi = std::f64::consts::PI;
        let m = Parameter::new("m", 100.0, Range::Percent(20.0)).unwrap();
        let t = Parameter::angle("theta", 0.0, Range::Interval(-pi, pi)).unwrap();
        let k = Parameter::new("k", 3.0, Range::Interval(1.0, 7.0)).unwrap();
        let params = [&m, &t, &k];
        let n = 37;
        let s = latin_hypercube(&params, n, 11);
        assert_eq!(s.len(), n);
        assert_eq!(s.names, ["m", "theta", "k"]);
        for (i, p) in params.iter().enumerate() {
            let mut seen = vec![0; n];
            for row in &s.values {
                let x = row[i];
                assert!(x >= p.lo() && x <= p.hi(), "{x}");
                let cell = ((x - p.lo()) / (p.hi() - p.lo()) * n as f64) as usize;
                seen[cell.min(n - 1)] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "{}: {seen:?}", p.name());
        }
        assert_eq!(latin_hypercube(&params, n, 11), s);
        assert_ne!(latin_hypercube(&params, n, 12), s);
    }

    #[test]
    fn grid_axis_values_include_both_ends() {
        let a = GridAxis {
            name: "x".into(),
            lo: 0.1,
            hi: 0.7,
            count: 4,
        };
        let v = a.values();
        assert_eq!(v.len(), 4);
        assert_eq!((v[0], v[3]), (0.1, 0.7));
        assert!((v[1] - 0.3).abs() < 1e-15 && (v[2] - 0.5).abs() < 1e-15);
        let one = GridAxis { count: 1, ..a };
        assert_eq!(one.values(), vec![0.1]);
    }
}
