//! Static gain `G(0) = D - C A^-1 B`, with integrators reported per channel.

use nalgebra::DMatrix;

use crate::error::Result;
use crate::linalg::{non_finite_result, norm2, singular_values, CONDITION_LIMIT};
use crate::linsys::realisation::DEFAULT_TOL;
use crate::linsys::StateSpace;

/// Static gain of a model: `gain[i][j]` is `G_ij(0)`, or `None` where the
/// channel `j -> i` contains an integrator (a pole at `s = 0` that is both
/// controllable from input `j` and observable at output `i`).
#[derive(Debug, Clone, PartialEq)]
pub struct StaticGain {
    /// `ny x nu`, row-major; `None` marks an integrating channel.
    pub gain: Vec<Vec<Option<f64>>>,
    /// Input channel names.
    pub inputs: Vec<String>,
    /// Output channel names.
    pub outputs: Vec<String>,
}

impl StaticGain {
    /// The channels `(output, input)` that integrate.
    pub fn integrators(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for (i, row) in self.gain.iter().enumerate() {
            for (j, g) in row.iter().enumerate() {
                if g.is_none() {
                    out.push((i, j));
                }
            }
        }
        out
    }

    /// The gain as a matrix, if no channel integrates.
    pub fn matrix(&self) -> Option<DMatrix<f64>> {
        let ny = self.gain.len();
        let nu = self.gain.first().map_or(0, Vec::len);
        let mut m = DMatrix::zeros(ny, nu);
        for i in 0..ny {
            for j in 0..nu {
                m[(i, j)] = self.gain[i][j]?;
            }
        }
        Some(m)
    }
}

/// `D - C A^-1 B`, or `None` if `A` is singular: its smallest singular value
/// is at most `scale / CONDITION_LIMIT` (`scale` at least `|A|_2`).
///
/// A channel's minimal realisation is judged on the scale of the whole
/// model's `A`: an integrator that a change of coordinates has left at
/// `lambda ~ eps |A|` is then still an integrator, where the condition
/// number of the reduced `A` alone (1 for a 1x1 matrix) would have taken it
/// for a pole and returned a gain of order `1 / eps`.
fn solve_gain(sys: &StateSpace, scale: f64) -> Result<Option<DMatrix<f64>>> {
    if sys.nx() == 0 {
        return Ok(Some(sys.d.clone()));
    }
    let sv = singular_values(&sys.a, "static gain (singular values of A)")?;
    let (largest, smallest) = (sv[0], sv[sv.len() - 1]);
    if smallest <= scale.max(largest) / CONDITION_LIMIT {
        return Ok(None);
    }
    Ok(sys
        .a
        .clone()
        .lu()
        .solve(&sys.b)
        .map(|x| &sys.d - &sys.c * x))
}

impl StateSpace {
    /// Static gain. Where `A` is singular each channel is reduced to its
    /// minimal realisation first, so that an integrator that a channel does
    /// not see does not hide its finite gain.
    pub fn dcgain(&self) -> Result<StaticGain> {
        let (ny, nu) = (self.ny(), self.nu());
        let scale = norm2(&self.a, "static gain (2-norm of A)")?;
        let gain: Vec<Vec<Option<f64>>> = match solve_gain(self, scale)? {
            Some(g) => (0..ny)
                .map(|i| (0..nu).map(|j| Some(g[(i, j)])).collect())
                .collect(),
            None => (0..ny)
                .map(|i| {
                    (0..nu)
                        .map(|j| {
                            let siso = self.select_unchecked(&[j], &[i]);
                            let (c, _) = siso.controllable_part(DEFAULT_TOL)?;
                            let (m, _) = c.observable_part(DEFAULT_TOL)?;
                            Ok(solve_gain(&m, scale)?.map(|g| g[(0, 0)]))
                        })
                        .collect::<Result<_>>()
                })
                .collect::<Result<_>>()?,
        };
        // Finite data can still overflow in C A^-1 B (e.g. entries near 1e200).
        for (i, row) in gain.iter().enumerate() {
            for (j, g) in row.iter().enumerate() {
                if let Some(g) = g.filter(|g| !g.is_finite()) {
                    return Err(non_finite_result(
                        "static gain",
                        &self.outputs[i],
                        &self.inputs[j],
                        g,
                    ));
                }
            }
        }
        Ok(StaticGain {
            gain,
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Error;

    fn siso(a: f64, b: f64, c: f64) -> StateSpace {
        let m = |x: f64| DMatrix::from_element(1, 1, x);
        StateSpace::new(m(a), m(b), m(c), m(0.0)).unwrap()
    }

    /// `G(0) = -c b / a`: 6 for (a, b, c) = (-2, 4, 3); with a = -1e-300
    /// (well conditioned: a 1x1 matrix) and b = c = 1e10 it is 1e320, which
    /// used to come back as `inf` and is now an error naming the channels.
    #[test]
    fn a_static_gain_that_overflows_is_an_error() {
        let g = siso(-2.0, 4.0, 3.0).dcgain().unwrap();
        assert_eq!(g.gain, vec![vec![Some(6.0)]]);
        let e = siso(-1e-300, 1e10, 1e10).dcgain().unwrap_err();
        assert!(matches!(e, Error::Numerical { .. }), "{e}");
        assert_eq!(
            e.to_string(),
            "static gain: the entry (output `y(1)`, input `u(1)`) is not finite (inf): the \
             computation overflowed the range of f64"
        );
    }
}
