//! Static gain `G(0) = D - C A^-1 B`, with integrators reported per channel.

use nalgebra::DMatrix;

use crate::error::Result;
use crate::linalg::{norm2, CONDITION_LIMIT};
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
fn solve_gain(sys: &StateSpace, scale: f64) -> Option<DMatrix<f64>> {
    if sys.nx() == 0 {
        return Some(sys.d.clone());
    }
    let sv = sys.a.singular_values();
    let threshold = scale.max(sv.max()) / CONDITION_LIMIT;
    if sv.min() <= threshold {
        return None;
    }
    let x = sys.a.clone().lu().solve(&sys.b)?;
    Some(&sys.d - &sys.c * x)
}

impl StateSpace {
    /// Static gain. Where `A` is singular each channel is reduced to its
    /// minimal realisation first, so that an integrator that a channel does
    /// not see does not hide its finite gain.
    pub fn dcgain(&self) -> Result<StaticGain> {
        let (ny, nu) = (self.ny(), self.nu());
        let scale = norm2(&self.a);
        let gain = match solve_gain(self, scale) {
            Some(g) => (0..ny)
                .map(|i| (0..nu).map(|j| Some(g[(i, j)])).collect())
                .collect(),
            None => (0..ny)
                .map(|i| {
                    (0..nu)
                        .map(|j| {
                            let siso = self.select_unchecked(&[j], &[i]);
                            let (c, _) = siso.controllable_part(DEFAULT_TOL);
                            let (m, _) = c.observable_part(DEFAULT_TOL);
                            solve_gain(&m, scale).map(|g| g[(0, 0)])
                        })
                        .collect()
                })
                .collect(),
        };
        Ok(StaticGain {
            gain,
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
        })
    }
}
