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
use crate::error::{Error, Result};
use crate::linalg::{balancing_scales, checked_inverse, norm2, submatrix};
use crate::linsys::realisation::{controllable_staircase, DEFAULT_TOL};
use crate::linsys::StateSpace;

/// Size (relative to the norm of a group's own rows of the constant matrix,
/// or its columns for the dual) below which a group of its coupling
/// columns is round-off of the assembly, a thousand times the machine
/// epsilon.
pub(crate) const ROUNDOFF: f64 = 1e3 * f64::EPSILON;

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
    /// Why the reduction was refused and the model returned as it was: its
    /// response differed from the original's beyond rounding at a check
    /// point (a rank decision cut a genuine coupling). `None` when kept.
    pub refused: Option<String>,
}

/// The constant matrix with its partition: group 0 is the states, groups
/// 1.. the Delta blocks; rows `[x; y; z]`, columns `[x; u; w]`.
struct Partitioned<'a> {
    /// The model's matrix, formed once a group shrinks; until then every
    /// entry is read from `of` (a reduction that removes nothing, the
    /// common case of an assembly step, so costs no copy of the model).
    formed: Option<DMatrix<f64>>,
    of: &'a Lft,
    nu: usize,
    ny: usize,
    /// Sizes: states first, then one per block.
    sizes: Vec<usize>,
}

impl Partitioned<'_> {
    fn nrows(&self) -> usize {
        self.formed
            .as_ref()
            .map_or(self.of.nx() + self.of.sys.ny(), |m| m.nrows())
    }

    fn ncols(&self) -> usize {
        self.formed
            .as_ref()
            .map_or(self.of.nx() + self.of.sys.nu(), |m| m.ncols())
    }

    /// The entries `(rows, cols)` of the matrix.
    fn entries(&self, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
        match &self.formed {
            Some(m) => submatrix(m, rows, cols),
            None => {
                let (s, n) = (&self.of.sys, self.of.nx());
                DMatrix::from_fn(rows.len(), cols.len(), |r, c| {
                    let (i, j) = (rows[r], cols[c]);
                    match (i < n, j < n) {
                        (true, true) => s.a[(i, j)],
                        (true, false) => s.b[(i, j - n)],
                        (false, true) => s.c[(i - n, j)],
                        (false, false) => s.d[(i - n, j - n)],
                    }
                })
            }
        }
    }

    /// The matrix, formed from the model on first use.
    fn matrix(&mut self) -> &mut DMatrix<f64> {
        let of = self.of;
        self.formed.get_or_insert_with(|| of.m())
    }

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

    /// Controllability (`dual = false`) or observability reduction of group
    /// `g`; returns whether it shrank. `what` names the group in errors.
    fn reduce_group(&mut self, g: usize, tol: f64, dual: bool, what: &str) -> Result<bool> {
        let r = self.sizes[g];
        if r == 0 {
            return Ok(false);
        }
        let (row_range, col_range) = (self.rows(g), self.cols(g));
        let outside = |range: &Range<usize>, n: usize| -> Vec<usize> {
            (0..n).filter(|i| !range.contains(i)).collect()
        };
        let rows: Vec<usize> = row_range.clone().collect();
        let cols: Vec<usize> = col_range.clone().collect();
        let a = self.entries(&rows, &cols);
        let (a, b) = if dual {
            let other_rows = outside(&row_range, self.nrows());
            (a.transpose(), self.entries(&other_rows, &cols).transpose())
        } else {
            let other_cols = outside(&col_range, self.ncols());
            let b = self.entries(&rows, &other_cols);
            (a, b)
        };
        // The controllable subspace of (a, b) does not change when the
        // columns of b are scaled, and the scale of one group of channels
        // (the states, the inputs or outputs, another block) is unrelated
        // to another's: the states of a flexible body bring omega^2 (up to
        // 1e8 s^-2 for a 0.75 m aluminium bar) into b, ten orders above a
        // joint's rotation entries, and a tolerance relative to them
        // dropped genuine occurrences of the joint angle. So each group of
        // columns of b is scaled to norm 1 (its entries keep their relative
        // sizes, so round-off within a group stays round-off), and the
        // tolerance is relative to that and to a. A group that is round-off
        // compared with the block's own channels (below ROUNDOFF times
        // their norm) is no coupling: it is zeroed.
        // Groups of M's columns (rows for the dual): [x | u | w_1 | w_2 ...]
        // ([xd | y | z_1 | ...]); the block's own group is not in b, whose
        // column for M's index i >= own.end is i - own.len().
        let own = if dual { &row_range } else { &col_range };
        let n_io = if dual { self.ny } else { self.nu };
        let mut lengths = vec![self.sizes[0], n_io];
        lengths.extend(&self.sizes[1..]);
        let decide = |a: &DMatrix<f64>, mut b: DMatrix<f64>| -> Result<(DMatrix<f64>, usize)> {
            // Round-off of the assembly in a coupling of this block is
            // relative to the block's own channels `[a | b]` (its rows of M
            // for controllability, its columns for the dual), not to the
            // whole matrix: a block's channels carry the arbitrary scale of
            // `balanced_loop` and of the blocks' own units, and omega^2
            // (1e8 s^-2) in the states' rows made the whole-matrix floor
            // 1e-5, above a drive torque's genuine coupling (2e-6) into the
            // occurrences of a joint angle.
            let floor = ROUNDOFF * (a.norm_squared() + b.norm_squared()).sqrt();
            let mut start = 0;
            for &len in &lengths {
                let group = start..start + len;
                start += len;
                if group.start == own.start || len == 0 {
                    continue;
                }
                let shift = if group.start >= own.end { own.len() } else { 0 };
                let cols = group.start - shift..group.end - shift;
                let norm = b.columns_range(cols.clone()).norm();
                let factor = if norm <= floor { 0.0 } else { 1.0 / norm };
                b.columns_range_mut(cols).scale_mut(factor);
            }
            let abs_tol = tol * norm2(a, what)?.max(1.0);
            controllable_staircase(a, &b, abs_tol, what)
        };
        // The rank decisions are made on the balanced pair
        // `(T^-1 a T, T^-1 b)`, `T = diag(t)` in powers of two (exact): the
        // same controllable subspace up to the diagonal change of
        // coordinates, which commutes with `delta I` (and with `1/s` for the
        // states). Unbalanced, the omega^2 of a structural model (1e8 s^-2)
        // set the scale `|a|` of the tolerance and cut the couplings of the
        // slow states (a nominal response off by a factor of 375).
        // Only the states are balanced: the Delta channels of an assembled
        // model are balanced already (`balanced_loop`), and balancing a
        // block's pair once more amplifies the round-off couplings of the
        // assembly into its small rows, which then look genuine (the
        // flexible four-bar kept 32 occurrences of its angle instead of 24,
        // with the same response).
        let t = if g == 0 {
            balancing_scales(&a)
        } else {
            vec![1.0; r]
        };
        let (mut a_bal, mut b_bal) = (a, b);
        for (k, &tk) in t.iter().enumerate() {
            a_bal.column_mut(k).scale_mut(tk);
            a_bal.row_mut(k).scale_mut(1.0 / tk);
            b_bal.row_mut(k).scale_mut(1.0 / tk);
        }
        let (q_bal, kept_bal) = decide(&a_bal, b_bal)?;
        if kept_bal == r {
            return Ok(false);
        }
        // The change of coordinates of the original group is `S Q`, with
        // `S = T` (columns of `w`) for controllability and `S = T^-1` for
        // the dual (the dual pair is the transpose), and its inverse
        // `Q^T S^-1`. (The orthogonal staircase of the unbalanced pair,
        // even where it keeps as many states, spanned a wrong subspace on
        // the three-panel array: a response off by a factor of 150.)
        let (q, kept) = (q_bal, kept_bal);
        let s: Vec<f64> = if dual {
            t.iter().map(|tk| 1.0 / tk).collect()
        } else {
            t
        };
        // z~ = Q^T S^-1 z (rows), w = S Q w~ (columns).
        let m = self.matrix();
        let mut block_rows = crate::linalg::select_rows(m, &rows);
        for (k, sk) in s.iter().enumerate() {
            block_rows.row_mut(k).scale_mut(1.0 / sk);
        }
        let block_rows = q.transpose() * block_rows;
        for (k, &i) in rows.iter().enumerate() {
            m.set_row(i, &block_rows.row(k));
        }
        let mut block_cols = crate::linalg::select_cols(m, &cols);
        for (k, &sk) in s.iter().enumerate() {
            block_cols.column_mut(k).scale_mut(sk);
        }
        let block_cols = block_cols * &q;
        for (k, &j) in cols.iter().enumerate() {
            m.set_column(j, &block_cols.column(k));
        }
        let keep_rows = outside(&(row_range.start + kept..row_range.end), m.nrows());
        let keep_cols = outside(&(col_range.start + kept..col_range.end), m.ncols());
        *m = submatrix(m, &keep_rows, &keep_cols);
        self.sizes[g] = kept;
        Ok(true)
    }
}

impl Lft {
    /// The same LFT with its Delta channels scaled so that the loop matrix
    /// `D22` is balanced: `w = T w~`, `z~ = T^-1 z` with `T` diagonal in
    /// powers of two (exact in floating point), which commutes with
    /// `Delta` and so changes nothing in the model. Osborne's iteration
    /// makes each occurrence's off-diagonal row and column sums of `D22`
    /// about equal. A flexible body brings `omega^2` (1e4 to 1e8) into
    /// some couplings and order-1 entries into others: unscaled, `I - D22
    /// Delta` of a well-posed model could show a condition number above
    /// 1e12 at points of the box, and be refused as ill-posed.
    pub(crate) fn balanced_loop(&self) -> Lft {
        let nw = self.delta_size();
        let (nu, ny) = (self.nu, self.ny);
        let mut out = self.clone();
        for _sweep in 0..32 {
            let mut changed = false;
            for k in 0..nw {
                let d = &out.sys.d;
                let (mut col, mut row) = (0.0f64, 0.0f64);
                for i in 0..nw {
                    if i != k {
                        col += d[(ny + i, nu + k)].abs();
                        row += d[(ny + k, nu + i)].abs();
                    }
                }
                if !(col > 0.0 && row > 0.0 && col.is_finite() && row.is_finite()) {
                    continue;
                }
                // t_k = 2^e with 4^e close to row / col: column k of w
                // times t_k, row k of z divided by it.
                let e = (0.5 * (row / col).log2()).round() as i32;
                if e == 0 {
                    continue;
                }
                let f = 2f64.powi(e);
                changed = true;
                out.sys.b.column_mut(nu + k).scale_mut(f);
                out.sys.d.column_mut(nu + k).scale_mut(f);
                out.sys.c.row_mut(ny + k).scale_mut(1.0 / f);
                out.sys.d.row_mut(ny + k).scale_mut(1.0 / f);
            }
            if !changed {
                break;
            }
        }
        out
    }

    /// Reduces the Delta structure: removes, block by block, the
    /// occurrences that are uncontrollable or unobservable, until nothing
    /// changes. `tol` is the relative rank tolerance (default
    /// [`DEFAULT_TOL`]). States are kept as they are, with their names.
    ///
    /// Each rank decision is judged against the block's own channels (the
    /// states' after a diagonal balancing of `A`), each group of couplings
    /// scaled to norm 1. The reduced model is then checked against the
    /// original at three parameter points and four frequencies; if they
    /// differ beyond rounding (1e-6 relative), the original is returned
    /// unreduced and [`LftReduction::refused`] says why.
    pub fn reduce(&self, tol: Option<f64>) -> Result<LftReduction> {
        self.reduce_groups(tol.unwrap_or(DEFAULT_TOL), false, None)
    }

    /// [`reduce`](Self::reduce) of the occurrences of the parameters
    /// `names` only, at the default tolerance: the step of an assembly that
    /// has just brought them in. The other blocks, reduced when they came
    /// in, are left as they are (an interconnection with invertible maps
    /// and loop closures on external channels keeps them minimal, and the
    /// assembled model's final [`reduce`](Self::reduce) visits every block
    /// anyway), so the cost is that of the new blocks, not of the whole
    /// accumulated Delta. A parameter without a block is ignored; the
    /// guard of [`reduce`](Self::reduce) applies (a refused reduction
    /// returns the model as it was).
    /// Takes the model by value: when nothing reduces (the common case of
    /// an assembly step) it is returned as it is, without a copy.
    pub(crate) fn reduce_blocks(self, names: &[&str]) -> Result<Lft> {
        if !self
            .blocks
            .iter()
            .any(|b| names.contains(&b.parameter.name()))
        {
            return Ok(self);
        }
        Ok(
            match self.reduced_groups(DEFAULT_TOL, false, Some(names))? {
                Some(r) => r.model,
                None => self,
            },
        )
    }

    /// [`reduce`](Self::reduce) plus the removal of uncontrollable or
    /// unobservable states (minimal realisation of the LFT). If states are
    /// removed, the remaining ones mix the original states and are named
    /// `x1..`; otherwise they keep their names.
    ///
    /// A parameter on which the model does not depend at all is then
    /// removed with its block (its occurrences go to 0): the staircase
    /// removes occurrences that are uncontrollable or unobservable one
    /// block at a time, and cannot see a dependence that cancels in a sum
    /// of loops (four wheels at one spin rate whose momenta cancel). The
    /// test ([`inert_blocks`](Self::inert_blocks)) moves each parameter
    /// across its range at three points of the others, and the result
    /// passes the guard of [`reduce`](Self::reduce) against the original.
    pub fn minreal(&self, tol: Option<f64>) -> Result<LftReduction> {
        let tol = tol.unwrap_or(DEFAULT_TOL);
        let first = self.reduce_groups(tol, true, None)?;
        if first.refused.is_some() {
            return Ok(first);
        }
        let inert = first.model.inert_blocks();
        if inert.is_empty() {
            return Ok(first);
        }
        let fixed: Vec<f64> = inert
            .iter()
            .map(|&k| first.model.blocks[k].parameter.nominal_delta())
            .collect();
        let lean = first.model.close_blocks(&inert, &fixed)?;
        let second = lean.reduce_groups(tol, true, None)?;
        if second.refused.is_some() || self.differs_from(&second.model).is_some() {
            return Ok(first);
        }
        let after = |name: &str| {
            second
                .blocks
                .iter()
                .find(|b| b.name == name)
                .map_or(0, |b| b.after)
        };
        Ok(LftReduction {
            blocks: first
                .blocks
                .iter()
                .map(|b| BlockReduction {
                    after: after(&b.name),
                    ..b.clone()
                })
                .collect(),
            states_before: self.nx(),
            states_after: second.model.nx(),
            refused: None,
            model: second.model,
        })
    }

    /// The blocks of the parameters on which the model does not depend.
    ///
    /// At three points of the other parameters (spread over the box as in
    /// the guard), their blocks are closed, which leaves an LFT in the one
    /// parameter `delta`: `[A B; C D] = H + N12 X N21`, `X = delta (I - N22
    /// delta)^-1`, `H` the model at the centre of the parameter's range.
    /// The parameter is inert where every entry of `N12 X N21` is below
    /// [`INERT_TOL`] of `|row i of N12| |X| |column j of N21|`, the most it
    /// could be: what is left is the rounding of terms that cancel (four
    /// wheels' momenta), where a genuine dependence reaches the order of
    /// that bound (it equals it for a single occurrence); or where the
    /// entry's change is below [`INERT_ROUNDING`] of the smaller of its row
    /// and column norms in `H` (the parameter's channels are themselves
    /// residues of a cancellation, which the first test cannot see). A point where the
    /// model cannot be evaluated decides nothing, and the parameter is
    /// kept. The model's dependence on a parameter is rational, so equality
    /// at points off its zeros means independence.
    fn inert_blocks(&self) -> Vec<usize> {
        let nb = self.blocks.len();
        let point = |p: usize| check_point(nb, p);
        let is_inert = |k: usize| -> bool {
            let others: Vec<usize> = (0..nb).filter(|&i| i != k).collect();
            (0..CHECK_POINTS).all(|p| {
                let deltas = point(p);
                let values: Vec<f64> = others.iter().map(|&i| deltas[i]).collect();
                let Ok(one) = self.close_blocks(&others, &values) else {
                    return false;
                };
                let (nx, nu, ny, r) = (one.nx(), one.nu, one.ny, one.delta_size());
                let s = &one.sys;
                // N12 = [B2; D12] (rows x, y), N21 = [C2 D21] (columns x, u).
                let mut n12 = DMatrix::zeros(nx + ny, r);
                n12.rows_mut(0, nx).copy_from(&s.b.columns(nu, r));
                n12.rows_mut(nx, ny).copy_from(&s.d.view((0, nu), (ny, r)));
                let mut n21 = DMatrix::zeros(r, nx + nu);
                n21.columns_mut(0, nx).copy_from(&s.c.rows(ny, r));
                n21.columns_mut(nx, nu)
                    .copy_from(&s.d.view((ny, 0), (r, nu)));
                let Ok(x) = checked_inverse(&one.loop_matrix(&[deltas[k]])) else {
                    return false;
                };
                let x = x * deltas[k];
                let change = &n12 * &x * &n21;
                let x_norm = x.norm();
                // H = [A B; C D] at the centre, its row and column norms.
                let mut h = DMatrix::zeros(nx + ny, nx + nu);
                h.view_mut((0, 0), (nx, nx)).copy_from(&s.a);
                h.view_mut((0, nx), (nx, nu)).copy_from(&s.b.columns(0, nu));
                h.view_mut((nx, 0), (ny, nx)).copy_from(&s.c.rows(0, ny));
                h.view_mut((nx, nx), (ny, nu))
                    .copy_from(&s.d.view((0, 0), (ny, nu)));
                (0..nx + nu).all(|j| {
                    let col = n21.column(j).norm();
                    let h_col = h.column(j).norm();
                    (0..nx + ny).all(|i| {
                        let change = change[(i, j)].abs();
                        change <= INERT_TOL * n12.row(i).norm() * x_norm * col
                            || change <= INERT_ROUNDING * h.row(i).norm().min(h_col)
                    })
                })
            })
        };
        (0..nb).filter(|&k| is_inert(k)).collect()
    }

    /// The reduction of the states (with `states`) and of the blocks of
    /// the parameters `only` (every block with `None`).
    fn reduce_groups(&self, tol: f64, states: bool, only: Option<&[&str]>) -> Result<LftReduction> {
        let reduced = self.reduced_groups(tol, states, only)?;
        Ok(reduced.unwrap_or_else(|| self.unchanged(None)))
    }

    /// The reduction that keeps this model as it is (every block and state
    /// kept), with the reason a found reduction was `refused`, if any.
    fn unchanged(&self, refused: Option<String>) -> LftReduction {
        LftReduction {
            model: self.clone(),
            blocks: self
                .blocks
                .iter()
                .map(|b| BlockReduction {
                    name: b.parameter.name().to_string(),
                    before: b.occurrences,
                    after: b.occurrences,
                })
                .collect(),
            states_before: self.nx(),
            states_after: self.nx(),
            refused,
        }
    }

    /// The reduction of [`reduce_groups`](Self::reduce_groups), `None` when
    /// no group shrinks (the model is then its own reduction: rebuilding it
    /// from the partitioned matrix would be two passes over it for nothing).
    fn reduced_groups(
        &self,
        tol: f64,
        states: bool,
        only: Option<&[&str]>,
    ) -> Result<Option<LftReduction>> {
        let s = &self.sys;
        let all = s.a.iter().chain(&s.b).chain(&s.c).chain(&s.d);
        if let Some(bad) = all.into_iter().find(|x| !x.is_finite()) {
            return Err(Error::numerical(
                "LFT reduction",
                format!("the model's constant matrix has a non-finite entry ({bad})"),
            ));
        }
        let what: Vec<String> = std::iter::once("LFT reduction of the states".to_string())
            .chain(self.blocks.iter().map(|b| {
                format!(
                    "LFT reduction of the occurrences of `{}`",
                    b.parameter.name()
                )
            }))
            .collect();
        let mut p = Partitioned {
            formed: None,
            of: self,
            nu: self.nu,
            ny: self.ny,
            sizes: std::iter::once(self.nx())
                .chain(self.blocks.iter().map(|b| b.occurrences))
                .collect(),
        };
        let first = if states { 0 } else { 1 };
        // A reduction of one group can make another reducible: iterate to a fixed point.
        let mut shrunk = false;
        for _pass in 0..8 {
            let mut changed = false;
            for (g, what) in what.iter().enumerate().skip(first) {
                let visited = match only {
                    Some(names) => g > 0 && names.contains(&self.blocks[g - 1].parameter.name()),
                    None => true,
                };
                if !visited {
                    continue;
                }
                changed |= p.reduce_group(g, tol, false, what)?;
                changed |= p.reduce_group(g, tol, true, what)?;
            }
            shrunk |= changed;
            if !changed {
                break;
            }
        }
        if !shrunk {
            return Ok(None);
        }
        let n = p.sizes[0];
        let nw: usize = p.sizes[1..].iter().sum();
        let (ni, no) = (self.nu + nw, self.ny + nw);
        // A group shrank, so the matrix has been formed.
        let m = &*p.matrix();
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
        )
        .finite_result("LFT reduction")?
        .units_from(&self.sys);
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
        // The reduction keeps the response for every Delta: the nominal
        // feed-through with it.
        let model = Lft {
            sys,
            nu: self.nu,
            ny: self.ny,
            blocks,
            nominal_d: self.nominal_d.clone(),
        }
        .renamed_delta();
        let changed = n < self.nx() || model.delta_size() < self.delta_size();
        if changed {
            if let Some(reason) = self.differs_from(&model) {
                return Ok(Some(self.unchanged(Some(reason))));
            }
        }
        Ok(Some(LftReduction {
            model,
            blocks: report,
            states_before: self.nx(),
            states_after: n,
            refused: None,
        }))
    }

    /// The guard of a reduction: the responses of `self` and of `reduced`
    /// (the same parameters, some possibly gone) at [`CHECK_POINTS`]
    /// normalised parameter points and [`CHECK_FREQUENCIES`], normwise
    /// relative to the original's over each point. Returns why they differ
    /// beyond [`CHECK_TOL`], or `None`. A point where the original cannot be
    /// evaluated (ill-posed, a pole on the axis) is skipped.
    fn differs_from(&self, reduced: &Lft) -> Option<String> {
        for p in 0..CHECK_POINTS {
            let deltas = check_point(self.blocks.len(), p);
            let Ok(g) = self.eval_normalised(&deltas) else {
                continue;
            };
            let Ok(fg) = g.freqresp(&CHECK_FREQUENCIES) else {
                continue;
            };
            let kept: Vec<f64> = self
                .blocks
                .iter()
                .zip(&deltas)
                .filter(|(b, _)| {
                    reduced
                        .blocks
                        .iter()
                        .any(|k| k.parameter.name() == b.parameter.name())
                })
                .map(|(_, &d)| d)
                .collect();
            let fh = match reduced
                .eval_normalised(&kept)
                .and_then(|h| h.freqresp(&CHECK_FREQUENCIES))
            {
                Ok(fh) => fh,
                Err(e) => {
                    return Some(format!(
                        "the reduced model cannot be evaluated where the original can ({e})"
                    ))
                }
            };
            let scale = fg.response.iter().map(|x| x.norm()).fold(0.0, f64::max);
            let diff = fg
                .response
                .iter()
                .zip(&fh.response)
                .map(|(x, y)| (x - y).norm())
                .fold(0.0, f64::max);
            if diff > CHECK_TOL * scale || !diff.is_finite() {
                return Some(format!(
                    "the reduced response differs from the original's by {:e} (relative) at normalised parameters {deltas:?}",
                    diff / scale
                ));
            }
        }
        None
    }
}

/// Parameter points of the guard of [`Lft::reduce`].
const CHECK_POINTS: usize = 3;

/// Point `p` of the guard (and of the inert-parameter test), normalised
/// values of `blocks` blocks: deterministic, spread over the box, distinct
/// per block, never 0 (the centre).
fn check_point(blocks: usize, p: usize) -> Vec<f64> {
    (0..blocks)
        .map(|i| (((3 * i + 7 * p + 2) % 11) as f64) / 5.5 - 0.95)
        .collect()
}

/// Frequencies of the guard of [`Lft::reduce`], rad/s (a cut coupling
/// changes the rational response almost everywhere).
const CHECK_FREQUENCIES: [f64; 4] = [0.31, 3.7, 47.0, 590.0];

/// Relative difference beyond rounding at which the guard refuses a
/// reduction (a genuine cut was 0.44; rounding is below 1e-9).
const CHECK_TOL: f64 = 1e-6;

/// Fraction of the bound on what a parameter can change in an entry of the
/// model below which the change is rounding ([`Lft::inert_blocks`]): the
/// rounding of terms that cancel is about `1e-16` of the bound, a genuine
/// dependence of its order.
const INERT_TOL: f64 = 1e-10;

/// Fraction of the smaller of an entry's row and column norms (of the
/// model at the centre) below which a parameter's change of the entry is
/// rounding ([`Lft::inert_blocks`]): a thousand units of rounding, where
/// the parameter's channels themselves are residues of a cancellation.
const INERT_ROUNDING: f64 = 1e3 * f64::EPSILON;

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use crate::blocks::jointed_body::with_revolute_joint;
    use crate::blocks::rigid::{rigid_body, RigidBodyData};
    use crate::blocks::{diag3, vec3, Angle, UnitAxis};
    use crate::lft::{Parameter, Range, Value};
    use crate::linalg::tests::within;

    /// A clamped hub with its centre of mass at 1e200 m and a jointed arm:
    /// the model file that made every command spin inside the SVD of the
    /// Delta reduction. Whatever refuses it (validation, a block, the
    /// reduction), it is refused within the time limit.
    const HUB_AT_1E200: &str = r#"
name = "far"
[params.q]
nominal = 0.3
range = [-1, 1]
angle = true
[bodies.hub]
kind = "rigid"
mass = 10
inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
com = [1e200, 0, 0]
points = { B = [0, 0, 0], S = [1, 0, 0] }
[bodies.arm]
kind = "rigid"
mass = 1
inertia = [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
com = [0.5, 0, 0]
points = { A = [0, 0, 0] }
[joints.j]
kind = "revolute"
parent = "hub.S"
child = "arm.A"
axis = [0, 0, 1]
angle = "q"
[base]
body = "hub"
point = "B"
free = false
[[inputs]]
name = "Cm"
torque = "j"
[[outputs]]
name = "qdd"
joint_accel = "j"
"#;

    #[test]
    fn a_model_with_a_centre_of_mass_at_1e200_is_refused_not_spun_on() {
        let r = within(Duration::from_secs(20), || {
            let spec = crate::spec::ModelSpec::from_toml(HUB_AT_1E200, "far.toml")?;
            crate::assembly::build(&spec, "far.toml", std::path::Path::new("."))
        });
        let e = r.expect_err("a centre of mass at 1e200 m is refused");
        assert!(e.to_string().starts_with("far.toml: "), "{e}");
    }

    /// The same body through the blocks, without validation: its LFT
    /// overflows (1e200^2 m^2 in the inertia at the joint) and the joint's
    /// Delta reduction refuses the non-finite matrix, naming itself, within
    /// the time limit (it used to spin in nalgebra's unbounded SVD).
    #[test]
    fn the_delta_reduction_refuses_an_overflowed_body() {
        let r = within(Duration::from_secs(20), || {
            let body = RigidBodyData {
                mass: Value::Number(1.0),
                inertia: diag3(0.1, 0.1, 0.1),
                com: vec3(1e200, 0.0, 0.0),
                ports: vec![("A".into(), vec3(0.0, 0.0, 0.0))],
            };
            let lft = rigid_body("arm", &body, Some(0))?;
            let q = Parameter::angle("q", 0.3, Range::Interval(-1.0, 1.0))?;
            let angle = Angle::Param {
                parameter: q,
                negated: false,
                offset: 0.0,
            };
            let (axis, _) = UnitAxis::new(nalgebra::Vector3::z(), "axis")?;
            with_revolute_joint("j", &lft, &axis, &angle, &nalgebra::Matrix3::identity())
        });
        let e = r.expect_err("an overflowed body is refused");
        let text = e.to_string();
        assert!(
            matches!(e, crate::Error::Numerical { .. })
                && text.starts_with("LFT reduction")
                && text.contains("non-finite"),
            "{text}"
        );
    }
}
