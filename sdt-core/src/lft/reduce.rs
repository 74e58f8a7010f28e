//! Reduction of an LFT: per-block controllability/observability staircase.
//!
//! Each repeated block `w_i = delta_i z_i` is treated as the "state" of a
//! one-dimensional system whose "dynamics" is `D22[i, i]` and whose other
//! inputs and outputs are every other channel (states, `u`, other blocks).
//! An orthogonal change of coordinates `w_i = Q w~_i`, `z~_i = Q^T z_i`
//! commutes with `delta_i I`; in staircase coordinates the uncontrollable
//! part obeys `w~_u = delta_i M_uu w~_u`, hence `w~_u = 0` whenever the LFT is
//! well posed, and can be dropped exactly (dually for the unobservable part).
//! The same argument on the state block (with `1/s` in place of `delta`) is
//! the minimal realisation.

use std::ops::Range;

use nalgebra::DMatrix;

use super::model::{DeltaBlock, Lft};
use crate::error::Result;
use crate::linalg::{norm2, submatrix};
use crate::linsys::realisation::{controllable_staircase, DEFAULT_TOL};
use crate::linsys::StateSpace;

/// Occurrences of one parameter before and after a reduction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockReduction {
    /// Parameter name.
    pub name: String,
    /// Occurrences before.
    pub before: usize,
    /// Occurrences after (0: the model no longer depends on it).
    pub after: usize,
}

/// Result of [`Lft::reduce`] and [`Lft::minreal`].
#[derive(Debug, Clone)]
pub struct LftReduction {
    /// The reduced model (same input-output behaviour for every parameter value).
    pub model: Lft,
    /// Per parameter, in the original block order.
    pub blocks: Vec<BlockReduction>,
    /// States before.
    pub states_before: usize,
    /// States after.
    pub states_after: usize,
}

/// The constant matrix with its partition: group 0 is the states, groups
/// 1.. the Delta blocks; rows `[x; y; z]`, columns `[x; u; w]`.
struct Partitioned {
    m: DMatrix<f64>,
    nu: usize,
    ny: usize,
    /// Sizes: states first, then one per block.
    sizes: Vec<usize>,
    /// Frobenius norm of `m` before any reduction: the scale of the rank
    /// tolerance (orthogonal changes of coordinates keep the norm, and
    /// dropping rows and columns only lowers it).
    scale: f64,
}

impl Partitioned {
    /// The rows of group `g` in `m` (states: `xd`; a block: its `z`).
    fn rows(&self, g: usize) -> Range<usize> {
        let start = if g == 0 {
            0
        } else {
            self.sizes[0] + self.ny + self.sizes[1..g].iter().sum::<usize>()
        };
        start..start + self.sizes[g]
    }

    /// The columns of group `g` in `m` (states: `x`; a block: its `w`).
    fn cols(&self, g: usize) -> Range<usize> {
        let start = if g == 0 {
            0
        } else {
            self.sizes[0] + self.nu + self.sizes[1..g].iter().sum::<usize>()
        };
        start..start + self.sizes[g]
    }

    /// Controllability (`dual = false`) or observability reduction of group `g`; returns whether it shrank.
    fn reduce_group(&mut self, g: usize, tol: f64, dual: bool) -> bool {
        let r = self.sizes[g];
        if r == 0 {
            return false;
        }
        let (row_range, col_range) = (self.rows(g), self.cols(g));
        let outside = |range: &Range<usize>, n: usize| -> Vec<usize> {
            (0..n).filter(|i| !range.contains(i)).collect()
        };
        let rows: Vec<usize> = row_range.clone().collect();
        let cols: Vec<usize> = col_range.clone().collect();
        let a = submatrix(&self.m, &rows, &cols);
        let (a, b) = if dual {
            let other_rows = outside(&row_range, self.m.nrows());
            (
                a.transpose(),
                submatrix(&self.m, &other_rows, &cols).transpose(),
            )
        } else {
            let other_cols = outside(&col_range, self.m.ncols());
            (a, submatrix(&self.m, &rows, &other_cols))
        };
        // Relative to the whole constant matrix: a block whose coupling is
        // round-off compared with the model is not coupled.
        let abs_tol = tol * self.scale.max(norm2(&a));
        let (q, kept) = controllable_staircase(&a, &b, abs_tol);
        if kept == r {
            return false;
        }
        // z~ = Q^T z (rows), w = Q w~ (columns).
        let block_rows = q.transpose() * crate::linalg::select_rows(&self.m, &rows);
        for (k, &i) in rows.iter().enumerate() {
            self.m.set_row(i, &block_rows.row(k));
        }
        let block_cols = crate::linalg::select_cols(&self.m, &cols) * &q;
        for (k, &j) in cols.iter().enumerate() {
            self.m.set_column(j, &block_cols.column(k));
        }
        let keep_rows = outside(&(row_range.start + kept..row_range.end), self.m.nrows());
        let keep_cols = outside(&(col_range.start + kept..col_range.end), self.m.ncols());
        self.m = submatrix(&self.m, &keep_rows, &keep_cols);
        self.sizes[g] = kept;
        true
    }
}

impl Lft {
    /// Reduces the Delta structure: removes, block by block, the
    /// occurrences that are uncontrollable or unobservable, until nothing
    /// changes. `tol` is the relative rank tolerance (default
    /// [`DEFAULT_TOL`]). States are kept as they are, with their names.
    pub fn reduce(&self, tol: Option<f64>) -> Result<LftReduction> {
        self.reduce_groups(tol.unwrap_or(DEFAULT_TOL), false)
    }

    /// [`reduce`](Self::reduce) plus the removal of uncontrollable or
    /// unobservable states (minimal realisation of the LFT). If states are
    /// removed, the remaining ones mix the original states and are named
    /// `x1..`; otherwise they keep their names.
    pub fn minreal(&self, tol: Option<f64>) -> Result<LftReduction> {
        self.reduce_groups(tol.unwrap_or(DEFAULT_TOL), true)
    }

    fn reduce_groups(&self, tol: f64, states: bool) -> Result<LftReduction> {
        let m = self.m();
        let mut p = Partitioned {
            scale: m.norm(),
            m,
            nu: self.nu,
            ny: self.ny,
            sizes: std::iter::once(self.nx())
                .chain(self.blocks.iter().map(|b| b.occurrences))
                .collect(),
        };
        let first = if states { 0 } else { 1 };
        // A reduction of one group can make another reducible: iterate to a fixed point.
        for _pass in 0..8 {
            let mut changed = false;
            for g in first..p.sizes.len() {
                changed |= p.reduce_group(g, tol, false);
                changed |= p.reduce_group(g, tol, true);
            }
            if !changed {
                break;
            }
        }
        let n = p.sizes[0];
        let nw: usize = p.sizes[1..].iter().sum();
        let (ni, no) = (self.nu + nw, self.ny + nw);
        let m = &p.m;
        let mut kept_inputs: Vec<String> = self.inputs().to_vec();
        kept_inputs.extend(std::iter::repeat_n(String::new(), nw));
        let mut kept_outputs: Vec<String> = self.outputs().to_vec();
        kept_outputs.extend(std::iter::repeat_n(String::new(), nw));
        let sys = StateSpace::from_parts(
            m.view((0, 0), (n, n)).clone_owned(),
            m.view((0, n), (n, ni)).clone_owned(),
            m.view((n, 0), (no, n)).clone_owned(),
            m.view((n, n), (no, ni)).clone_owned(),
            kept_inputs,
            kept_outputs,
        );
        // The state group is transformed only when it shrinks: otherwise the
        // states are the original ones, with their names; after a staircase
        // they mix the original states and are named x1.. (from_parts).
        let sys = if n == self.nx() {
            sys.states_named(self.sys.states.clone())
        } else {
            sys
        };
        let report = self
            .blocks
            .iter()
            .zip(&p.sizes[1..])
            .map(|(b, &after)| BlockReduction {
                name: b.parameter.name().to_string(),
                before: b.occurrences,
                after,
            })
            .collect();
        let blocks = self
            .blocks
            .iter()
            .zip(&p.sizes[1..])
            .filter(|(_, &r)| r > 0)
            .map(|(b, &r)| DeltaBlock {
                parameter: b.parameter.clone(),
                occurrences: r,
            })
            .collect();
        let model = Lft {
            sys,
            nu: self.nu,
            ny: self.ny,
            blocks,
        }
        .renamed_delta();
        Ok(LftReduction {
            model,
            blocks: report,
            states_before: self.nx(),
            states_after: n,
        })
    }
}
