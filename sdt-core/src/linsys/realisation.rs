//! Minimal realisation by orthogonal staircase reductions (controllability,
//! then observability on the dual), with a stated rank tolerance.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::state_space::StateSpace;
use crate::error::Result;
use crate::linalg::{balancing_scales, eigenvalues, left_svd, norm1, norm2, real_schur, submatrix};

/// Default relative tolerance of [`StateSpace::minreal`]: a singular value
/// of the staircase below `DEFAULT_TOL * max(|A|_2, |B|_2, |C|_2)` of the
/// balanced model is zero, and so is a mode's coupling below `DEFAULT_TOL`
/// times its reference (`modal_minimal`).
pub const DEFAULT_TOL: f64 = 1e-10;

/// Largest condition number `|S|_1 |S^-1|_1` of the block diagonalisation
/// the modal stage of [`StateSpace::minreal`] works in: the kept model is
/// `S^-1 A S` and its response carries rounding errors of about
/// `cond(S) eps` (2e-12 here), far inside what a minimal realisation
/// promises. Beyond it the staircase runs on the whole model.
const MODAL_COND_LIMIT: f64 = 1e4;

/// Orthogonal basis `U` (square) whose first `r` columns span the range of
/// `z` up to the absolute tolerance `tol` (a singular value `<= tol` counts
/// as zero); returns `(U, r)`. Errors (naming `what`) if the SVD fails or
/// `z` is not finite.
fn range_basis(z: &DMatrix<f64>, tol: f64, what: &str) -> Result<(DMatrix<f64>, usize)> {
    let (u, singular_values) = left_svd(z, what)?;
    let rank = singular_values.iter().filter(|&&s| s > tol).count();
    Ok((u, rank))
}

/// Orthogonal controllability staircase of the pair `(a, b)`.
///
/// Returns `(Q, nc)`: with `x = Q x~`, `Q^T a Q = [[Acc, Acu], [0, Auu]]` and
/// `Q^T b = [Bc; 0]`, where `Acc` is `nc x nc`. `tol` is absolute; `what`
/// names the reduction in errors (a failed SVD, non-finite data).
pub(crate) fn controllable_staircase(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    tol: f64,
    what: &str,
) -> Result<(DMatrix<f64>, usize)> {
    let n = a.nrows();
    let mut q = DMatrix::<f64>::identity(n, n);
    let mut at = a.clone();
    let mut bt = b.clone();
    let mut off = 0;
    let mut prev: Option<(usize, usize)> = None; // columns of the previous step's block
    while off < n {
        let z = match prev {
            None => bt.rows(off, n - off).clone_owned(),
            Some((start, width)) => at.view((off, start), (n - off, width)).clone_owned(),
        };
        if z.ncols() == 0 {
            break;
        }
        let (u, r) = range_basis(&z, tol, what)?;
        if r == 0 {
            break;
        }
        let ut = u.transpose();
        let rows = &ut * at.rows(off, n - off);
        at.rows_mut(off, n - off).copy_from(&rows);
        let cols = at.columns(off, n - off) * &u;
        at.columns_mut(off, n - off).copy_from(&cols);
        let brows = &ut * bt.rows(off, n - off);
        bt.rows_mut(off, n - off).copy_from(&brows);
        let qcols = q.columns(off, n - off) * &u;
        q.columns_mut(off, n - off).copy_from(&qcols);
        prev = Some((off, r));
        off += r;
    }
    Ok((q, off))
}

/// Relative distance below which two eigenvalues count as one for the
/// decomposition of [`StateSpace::minreal`]: a parallel sum is minimal when
/// each term is only if their spectra are disjoint (two integrators driven
/// by one input are each controllable, their difference is not), so terms
/// with eigenvalues this close are decided together, by the staircase.
const SAME_EIGENVALUE: f64 = 1e-3;

/// Merges the sets `sets` (each with its eigenvalues) whose eigenvalues
/// are within [`SAME_EIGENVALUE`] relative, or `floor` absolute, of each
/// other; returns the merged sets as lists of indices into `sets`, in
/// order of their first member.
fn merge_close(eigs: &[Vec<Complex64>], floor: f64) -> Vec<Vec<usize>> {
    connected_sets(eigs.len(), |i, j| {
        eigs[i].iter().any(|a| {
            eigs[j]
                .iter()
                .any(|b| (a - b).norm() <= SAME_EIGENVALUE * a.norm().max(b.norm()) + floor)
        })
    })
}

/// The connected components of the graph on `0..m` whose edges are the
/// pairs `i < j` with `linked(i, j)` (union-find), each component's members
/// in increasing order, components ordered by their first member.
fn connected_sets(m: usize, linked: impl Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    let mut root: Vec<usize> = (0..m).collect();
    for i in 0..m {
        for j in i + 1..m {
            if linked(i, j) {
                let (ri, rj) = (find(&mut root, i), find(&mut root, j));
                root[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut sets: Vec<Vec<usize>> = Vec::new();
    let mut index = vec![usize::MAX; m];
    for i in 0..m {
        let r = find(&mut root, i);
        if index[r] == usize::MAX {
            index[r] = sets.len();
            sets.push(Vec::new());
        }
        sets[index[r]].push(i);
    }
    sets
}

/// The states of `a` grouped into the connected parts of its graph (`i`
/// and `j` linked when `a[i][j]` or `a[j][i]` is not exactly zero), each
/// part's states in increasing order, parts ordered by their first state.
/// A model in modal coordinates splits into its modes: exactly, with no
/// rounding mixing the couplings of one mode into another's.
fn decoupled_parts(a: &DMatrix<f64>) -> Vec<Vec<usize>> {
    connected_sets(a.nrows(), |i, j| a[(i, j)] != 0.0 || a[(j, i)] != 0.0)
}

/// Modal stage of [`StateSpace::minreal`] on the balanced model `sys`:
/// real Schur form `A = Q T Q^T`, then the Bavely-Stewart splitting of `T`
/// ([`sdt_runtime::block_diagonal::split`], the frequency response's) into
/// diagonal groups with disjoint spectra, `S^-1 T S` block diagonal. The
/// model is then the parallel sum of the groups, and its controllable
/// (observable) subspace the direct sum of theirs: each group is decided
/// on its own, with its own scale, instead of by one rank tolerance for
/// modes whose couplings differ by many orders of magnitude.
///
/// A group of one mode (a real eigenvalue, or a 2x2 block with a complex
/// pair: it has no smaller real invariant subspace) is uncontrollable when
/// its rows `B_g = W_g B` (`W_g` the group's rows of `S^-1 Q^T`) satisfy
/// `|B_g| <= tol |W_g| |B|`, unobservable when `|C V_g| <= tol |C| |V_g|`
/// (`V_g` its columns of `Q S`; Frobenius norms): the size the product
/// would have for a generic direction, so invariant to the scale of the
/// group's coordinates, of `B` and of `C`, and the level the rounding of
/// `W_g` and of the product reaches for an exactly uncoupled mode. A group
/// of several modes (repeated or close eigenvalues the splitting could not
/// separate, or a complex pair too close to a double eigenvalue to be
/// one) gets the staircase, on the group alone, with the part's absolute
/// tolerance (that of the staircase on the whole part).
///
/// Returns the kept model (block diagonal in the new coordinates, states
/// named `x1..`; `sys` itself when nothing is removed) and the removed
/// poles, or `None` when the stage does not apply (fewer than two Schur
/// blocks, a Schur iteration that did not converge, nothing split, a
/// splitting worse conditioned than [`MODAL_COND_LIMIT`]): the staircase
/// then runs on the whole model.
fn modal_minimal(sys: &StateSpace, tol: f64) -> Result<Option<(StateSpace, Vec<Complex64>)>> {
    const WHAT: &str = "minimal realisation (modal stage)";
    let (n, nu, ny) = (sys.nx(), sys.nu(), sys.ny());
    // Non-finite data are the staircase's to report.
    if n == 0 || !sys.is_finite() {
        return Ok(None);
    }
    let Ok(schur) = real_schur(&sys.a, WHAT) else {
        return Ok(None);
    };
    let qb = schur.q.transpose() * &sys.b;
    let cq = &sys.c * &schur.q;
    // Row-major copies for the splitting: `b = [Q^T B | I]` (its rows are
    // transformed by `S^-1`), `c = [C Q; I]` (its columns by `S`).
    let (nb, nc) = (nu + n, ny + n);
    let mut t: Vec<f64> = (0..n * n).map(|k| schur.t[(k / n, k % n)]).collect();
    let mut b = vec![0.0; n * nb];
    for i in 0..n {
        for j in 0..nu {
            b[i * nb + j] = qb[(i, j)];
        }
        b[i * nb + nu + i] = 1.0;
    }
    let mut c = vec![0.0; nc * n];
    for j in 0..n {
        for i in 0..ny {
            c[i * n + j] = cq[(i, j)];
        }
        c[(ny + j) * n + j] = 1.0;
    }
    let mut work = vec![0.0; n * n];
    let mut groups = vec![(0usize, 0usize); n];
    let count = sdt_runtime::block_diagonal::split(
        &mut t,
        &mut b,
        &mut c,
        n,
        nb,
        nc,
        &mut work,
        &mut groups,
    );
    // One mode: 1 state, or one 2x2 Schur block whose complex pair is
    // well determined. A pair whose imaginary parts are below
    // `1e3 sqrt(eps)` of the block's size is a rounding perturbation of a
    // repeated eigenvalue (a double integrator with -5.6e-17 where the
    // exact model has a zero: `+-7e-9 i`), for the staircase to decide.
    let one_mode = |start: usize, size: usize| {
        if size == 1 {
            return true;
        }
        if size != 2 || t[(start + 1) * n + start] == 0.0 {
            return false;
        }
        let at = |i: usize, j: usize| t[(start + i) * n + start + j];
        let (a, b, c, d) = (at(0, 0), at(0, 1), at(1, 0), at(1, 1));
        // lambda = (a + d)/2 +- j sqrt(-((a - d)/2)^2 - b c).
        let im2 = -(0.25 * (a - d) * (a - d) + b * c);
        let size2 = a * a + b * b + c * c + d * d;
        im2 > 1e6 * f64::EPSILON * size2
    };
    if count == 1 && !one_mode(0, n) {
        return Ok(None);
    }
    let s = DMatrix::from_fn(n, n, |i, j| c[(ny + i) * n + j]);
    let s_inv = DMatrix::from_fn(n, n, |i, j| b[i * nb + nu + j]);
    let cond = norm1(&s) * norm1(&s_inv);
    if cond.is_nan() || cond > MODAL_COND_LIMIT {
        return Ok(None);
    }
    let (b_norm, c_norm) = (sys.b.norm(), sys.c.norm());
    let staircase_tol = sys.staircase_tol(tol)?;
    let mut kept: Vec<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> = Vec::new();
    let mut removed_poles = Vec::new();
    // Groups with a common eigenvalue (rounding apart: the splitting
    // separates equal eigenvalues that T does not couple) are decided
    // together.
    let group_eigs: Vec<Vec<Complex64>> = groups[..count]
        .iter()
        .map(|&(start, size)| {
            let ag = DMatrix::from_fn(size, size, |i, j| t[(start + i) * n + start + j]);
            eigenvalues(&ag, WHAT)
        })
        .collect::<Result<_>>()?;
    let t_norm = t.iter().map(|x| x * x).sum::<f64>().sqrt();
    for set in merge_close(&group_eigs, 1e3 * f64::EPSILON * t_norm) {
        let idx: Vec<usize> = set
            .iter()
            .flat_map(|&g| groups[g].0..groups[g].0 + groups[g].1)
            .collect();
        let k = idx.len();
        let ag = DMatrix::from_fn(k, k, |i, j| t[idx[i] * n + idx[j]]);
        let bg = DMatrix::from_fn(k, nu, |i, j| b[idx[i] * nb + j]);
        let cg = DMatrix::from_fn(ny, k, |i, j| c[i * n + idx[j]]);
        let (start, size) = groups[set[0]];
        if set.len() == 1 && one_mode(start, size) {
            let w_norm = s_inv.rows(start, size).norm();
            let v_norm = s.columns(start, size).norm();
            let (b_ref, c_ref) = (w_norm * b_norm, v_norm * c_norm);
            if bg.norm() > tol * b_ref && cg.norm() > tol * c_ref {
                kept.push((ag, bg, cg));
            } else {
                removed_poles.extend(group_eigs[set[0]].iter().copied());
            }
            continue;
        }
        // The staircase on the group alone, with the part's tolerance (as
        // the staircase on the whole part would have).
        let group = StateSpace::from_parts(
            ag,
            bg,
            cg,
            DMatrix::zeros(ny, nu),
            sys.inputs.clone(),
            sys.outputs.clone(),
        );
        let (controllable, uncontrollable) = group.controllable_part_at(staircase_tol)?;
        let (minimal, unobservable) = controllable.observable_part_at(staircase_tol)?;
        removed_poles.extend(uncontrollable);
        removed_poles.extend(unobservable);
        if minimal.nx() > 0 {
            kept.push((minimal.a, minimal.b, minimal.c));
        }
    }
    if removed_poles.is_empty() {
        return Ok(Some((sys.clone(), removed_poles)));
    }
    let parts: Vec<StateSpace> = kept
        .into_iter()
        .map(|(a, b, c)| {
            StateSpace::from_parts(
                a,
                b,
                c,
                sys.d.clone(),
                sys.inputs.clone(),
                sys.outputs.clone(),
            )
        })
        .collect();
    let reduced = sys.parallel_sum(&parts);
    Ok(Some((reduced, removed_poles)))
}

/// Result of [`StateSpace::minreal`].
#[derive(Debug, Clone)]
pub struct MinimalRealisation {
    /// The minimal model (same input-output behaviour).
    pub system: StateSpace,
    /// Number of states removed.
    pub removed: usize,
    /// Eigenvalues (1/s) of the removed uncontrollable or unobservable parts.
    pub removed_poles: Vec<Complex64>,
}

impl StateSpace {
    /// `tol` times the largest of `|A|_2, |B|_2, |C|_2`: the absolute rank
    /// tolerance of the staircase (relative to the whole model, so that a
    /// round-off coupling is not taken for a real one).
    fn staircase_tol(&self, tol: f64) -> Result<f64> {
        const WHAT: &str = "minimal realisation (controllability staircase)";
        Ok(tol
            * norm2(&self.a, WHAT)?
                .max(norm2(&self.b, WHAT)?)
                .max(norm2(&self.c, WHAT)?))
    }

    /// Controllable part: returns the reduced model and the eigenvalues of
    /// the removed part. `tol` is the relative rank tolerance.
    pub(crate) fn controllable_part(&self, tol: f64) -> Result<(StateSpace, Vec<Complex64>)> {
        self.controllable_part_at(self.staircase_tol(tol)?)
    }

    /// [`controllable_part`](Self::controllable_part) with the absolute
    /// rank tolerance `abs_tol`.
    fn controllable_part_at(&self, abs_tol: f64) -> Result<(StateSpace, Vec<Complex64>)> {
        const WHAT: &str = "minimal realisation (controllability staircase)";
        let n = self.nx();
        let (q, nc) = controllable_staircase(&self.a, &self.b, abs_tol, WHAT)?;
        if nc == n {
            return Ok((self.clone(), Vec::new()));
        }
        let t = self.transformed(&q, &q.transpose());
        let removed = eigenvalues(
            &t.a.view((nc, nc), (n - nc, n - nc)).clone_owned(),
            "minimal realisation (poles of the removed part)",
        )?;
        Ok((t.keep_states(&(0..nc).collect::<Vec<_>>()), removed))
    }

    /// Observable part, by duality.
    pub(crate) fn observable_part(&self, tol: f64) -> Result<(StateSpace, Vec<Complex64>)> {
        self.observable_part_at(self.staircase_tol(tol)?)
    }

    /// [`observable_part`](Self::observable_part) with the absolute rank
    /// tolerance `abs_tol`.
    fn observable_part_at(&self, abs_tol: f64) -> Result<(StateSpace, Vec<Complex64>)> {
        let dual = StateSpace::from_parts(
            self.a.transpose(),
            self.c.transpose(),
            self.b.transpose(),
            self.d.transpose(),
            self.outputs.clone(),
            self.inputs.clone(),
        )
        .states_named(self.states.clone())
        .units_set(self.output_units.clone(), self.input_units.clone());
        let (reduced, removed) = dual.controllable_part_at(abs_tol)?;
        let back = StateSpace::from_parts(
            reduced.a.transpose(),
            reduced.c.transpose(),
            reduced.b.transpose(),
            reduced.d.transpose(),
            self.inputs.clone(),
            self.outputs.clone(),
        )
        .states_named(reduced.states)
        .units_from(self);
        Ok((back, removed))
    }

    /// Minimal realisation of a model whose states `A` does not split into
    /// uncoupled parts ([`minreal`](Self::minreal)): balanced, then the
    /// modal stage ([`modal_minimal`]), or the staircase where that stage
    /// does not apply. Returns the kept model (its own states when nothing
    /// is removed) and the removed poles.
    fn minimal_part(&self, tol: f64) -> Result<(StateSpace, Vec<Complex64>)> {
        // Entries at the rounding level of `A` (a double integrator's
        // -5.6e-17 left by a channel inversion) must not drive the scales:
        // balancing them against the entries of order |A| would scale by
        // 2^26 and promote a rounding-level output coupling above the
        // rank tolerance.
        let negligible = 16.0 * f64::EPSILON * self.a.amax();
        let scales = balancing_scales(&self.a.map(|x| if x.abs() <= negligible { 0.0 } else { x }));
        let t = DMatrix::from_diagonal(&DVector::from_vec(scales.clone()));
        let t_inv = DMatrix::from_diagonal(&DVector::from_iterator(
            scales.len(),
            scales.iter().map(|s| 1.0 / s),
        ));
        let balanced = self
            .transformed(&t, &t_inv)
            .states_named(self.states.clone());
        let (system, removed_poles) = match modal_minimal(&balanced, tol)? {
            Some(modal) => modal,
            None => {
                let (controllable, mut removed_poles) = balanced.controllable_part(tol)?;
                let (system, unobservable) = controllable.observable_part(tol)?;
                removed_poles.extend(unobservable);
                (system, removed_poles)
            }
        };
        if system.nx() == self.nx() {
            return Ok((self.clone(), removed_poles));
        }
        Ok((system, removed_poles))
    }

    /// The parallel sum of `parts` (block diagonal `A`, stacked `B` rows,
    /// concatenated `C` columns), with the channels, units and `D` of
    /// `self`; states named `x1..`.
    fn parallel_sum(&self, parts: &[StateSpace]) -> StateSpace {
        let n: usize = parts.iter().map(StateSpace::nx).sum();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, self.nu());
        let mut c = DMatrix::zeros(self.ny(), n);
        let mut off = 0;
        for part in parts {
            let k = part.nx();
            a.view_mut((off, off), (k, k)).copy_from(&part.a);
            b.rows_mut(off, k).copy_from(&part.b);
            c.columns_mut(off, k).copy_from(&part.c);
            off += k;
        }
        StateSpace::from_parts(
            a,
            b,
            c,
            self.d.clone(),
            self.inputs.clone(),
            self.outputs.clone(),
        )
        .units_from(self)
    }

    /// Minimal realisation: removes the uncontrollable and the
    /// unobservable states. `tol` is the relative tolerance of the modal
    /// test and of the staircase ([`DEFAULT_TOL`] if `None`). A model that
    /// loses states is returned in new coordinates (modal, block diagonal,
    /// or the staircase's), which mix the states: they are named `x1..`; a
    /// model that is already minimal keeps its states and their names.
    ///
    /// Three stages. The states that no entry of `A` couples are split
    /// into parallel parts (exactly: a model in modal coordinates splits
    /// into its modes), each reduced on its own. In each part, the real
    /// Schur form split into diagonal groups of disjoint spectra decides
    /// every group of one mode by its own couplings against its own
    /// scale (`modal_minimal`): a global rank tolerance cannot tell the
    /// small but real coupling of a mode at 1 rad/s from the exactly zero
    /// one of a mode beside a 2e4 rad/s mode. The staircase decides the
    /// groups of several modes (repeated or close eigenvalues), or the
    /// whole part where the splitting does not apply.
    ///
    /// Each part is balanced by an exact diagonal
    /// similarity ([`crate::linalg::balancing_scales`]): in the `(q, dq/dt)`
    /// coordinates of a structural model `|A|` is about `w_max^2` (`1e8` for
    /// a beam's 16 kHz mode), and a rank tolerance relative to it would take
    /// the input couplings of every mode below ~1e2 rad/s for zero, or keep
    /// exactly uncoupled modes; balanced, `|A|` is about `w_max`.
    pub fn minreal(&self, tol: Option<f64>) -> Result<MinimalRealisation> {
        let tol = tol.unwrap_or(DEFAULT_TOL);
        let parts = decoupled_parts(&self.a);
        // Parts with a common eigenvalue are decided together.
        let parts = if parts.len() < 2 {
            parts
        } else {
            let mut eigs = Vec::with_capacity(parts.len());
            for states in &parts {
                eigs.push(eigenvalues(
                    &submatrix(&self.a, states, states),
                    "minimal realisation (eigenvalues of the uncoupled parts)",
                )?);
            }
            let floor = 1e3 * f64::EPSILON * self.a.amax();
            merge_close(&eigs, floor)
                .into_iter()
                .map(|set| {
                    let mut states: Vec<usize> =
                        set.iter().flat_map(|&p| parts[p].iter().copied()).collect();
                    states.sort_unstable();
                    states
                })
                .collect()
        };
        let (system, removed_poles) = if parts.len() < 2 {
            self.minimal_part(tol)?
        } else {
            // Parallel subsystems (no entry of A couples them): the
            // controllable and observable subspaces are the direct sums of
            // theirs, and each is reduced with its own scales.
            let mut removed_poles = Vec::new();
            let mut kept = Vec::with_capacity(parts.len());
            for states in &parts {
                let (part, removed) = self.keep_states(states).minimal_part(tol)?;
                removed_poles.extend(removed);
                kept.push(part);
            }
            (self.parallel_sum(&kept), removed_poles)
        };
        if system.nx() == self.nx() {
            // Minimal already: the model itself, states and names kept.
            return Ok(MinimalRealisation {
                system: self.clone(),
                removed: 0,
                removed_poles,
            });
        }
        let system = system.finite_result("minimal realisation")?;
        Ok(MinimalRealisation {
            removed: self.nx() - system.nx(),
            system,
            removed_poles,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    /// `range_basis` on random blocks of known rank (including nearly
    /// rank-one blocks, where nalgebra's SVD with vectors fails): `U`
    /// orthogonal, the rank found, the first `r` columns spanning the range
    /// and the others orthogonal to it.
    #[test]
    fn range_basis_of_blocks_of_known_rank() {
        let mut rng = StdRng::seed_from_u64(7);
        let mut cases = vec![
            (DMatrix::from_element(3, 5, 1.0), 1),
            (DMatrix::from_element(4, 2, 1.0), 1),
            (
                DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 2.0, 2.0, -1.0, -1.0, 2.0, 1.0, -1.0]),
                3,
            ),
            (DMatrix::zeros(3, 2), 0),
        ];
        for _ in 0..300 {
            let rows = rng.gen_range(1..8);
            let cols = rng.gen_range(1..6);
            let rank = rng.gen_range(0..=rows.min(cols));
            let l = DMatrix::from_fn(rows, rank, |_, _| rng.gen_range(-1.0..1.0));
            let r = DMatrix::from_fn(rank, cols, |_, _| rng.gen_range(-1.0..1.0));
            cases.push((l * r, rank));
        }
        // Rank one up to a perturbation far below the tolerance: a random
        // column and a multiple of it.
        for _ in 0..300 {
            let rows = rng.gen_range(2..8);
            let c0 = DMatrix::from_fn(rows, 1, |_, _| rng.gen_range(-1.0..1.0));
            let mut z = DMatrix::zeros(rows, 2);
            z.set_column(0, &c0.column(0));
            z.set_column(1, &(c0.column(0) * 0.7));
            z[(0, 1)] += 1e-15;
            cases.push((z, 1));
        }
        for (z, rank) in cases {
            let (u, r) = range_basis(&z, 1e-10 * z.norm().max(1.0), "test").unwrap();
            let rows = z.nrows();
            assert_eq!(r, rank, "{z}");
            let orth = (u.transpose() * &u - DMatrix::identity(rows, rows)).amax();
            assert!(orth < 1e-14, "U not orthogonal: {orth:e}");
            let ut_z = u.transpose() * &z;
            let below = ut_z.rows(r, rows - r).amax();
            assert!(below < 1e-13 * z.norm().max(1.0), "{below:e}");
        }
    }
}

/// The generated structural models of the minimal realisation.
#[cfg(test)]
mod structural_tests {
    use super::*;
    use crate::linalg::{select_cols, select_rows};
    use rand::{rngs::StdRng, Rng, SeedableRng};

    /// Coupling of a generated mode.
    #[derive(Clone, Copy, PartialEq)]
    enum Coupling {
        /// Random input and output coupling.
        Full,
        /// Exactly zero input coupling.
        NoInput,
        /// Exactly zero output coupling.
        NoOutput,
        /// Input or output coupling 1e-6 of the others': real, to be kept.
        Weak,
    }

    /// A lightly damped structural model in `(q, dq/dt)` coordinates.
    struct Structural {
        /// Natural frequencies (rad/s).
        w: Vec<f64>,
        /// Damping ratios.
        zeta: Vec<f64>,
        /// Input coupling of the modal coordinates (modes x inputs).
        b: DMatrix<f64>,
        /// Displacement and velocity output coupling (outputs x modes).
        cq: DMatrix<f64>,
        cv: DMatrix<f64>,
        d: DMatrix<f64>,
        coupling: Vec<Coupling>,
    }

    impl Structural {
        /// `x = [q; dq/dt]` with `q = P eta`, `eta` the modal coordinates
        /// and `P` orthogonal (mass-normalised modes of a model whose mass
        /// matrix is the identity): `A = [[0, I], [-P W^2 P^T, -P 2 Z W
        /// P^T]]`, `B = [0; P B_eta]`, `C = [C_q P^T, C_v P^T]`. With
        /// `P = I` the zero couplings are exact; mixed, they are zero up to
        /// the rounding of the products.
        fn model(&self, p: &DMatrix<f64>) -> StateSpace {
            let m = self.w.len();
            let k =
                DMatrix::from_diagonal(&DVector::from_iterator(m, self.w.iter().map(|w| w * w)));
            let damping = DMatrix::from_diagonal(&DVector::from_iterator(
                m,
                self.w.iter().zip(&self.zeta).map(|(w, z)| 2.0 * z * w),
            ));
            let mut a = DMatrix::zeros(2 * m, 2 * m);
            a.view_mut((0, m), (m, m)).fill_with_identity();
            a.view_mut((m, 0), (m, m))
                .copy_from(&(-(p * k * p.transpose())));
            a.view_mut((m, m), (m, m))
                .copy_from(&(-(p * damping * p.transpose())));
            let mut b = DMatrix::zeros(2 * m, self.b.ncols());
            b.view_mut((m, 0), (m, self.b.ncols()))
                .copy_from(&(p * &self.b));
            let ny = self.cq.nrows();
            let mut c = DMatrix::zeros(ny, 2 * m);
            c.view_mut((0, 0), (ny, m))
                .copy_from(&(&self.cq * p.transpose()));
            c.view_mut((0, m), (ny, m))
                .copy_from(&(&self.cv * p.transpose()));
            StateSpace::new(a, b, c, self.d.clone()).unwrap()
        }

        /// The modes whose coupling is in `keep`.
        fn only(&self, keep: &[Coupling]) -> Structural {
            let idx: Vec<usize> = (0..self.w.len())
                .filter(|&k| keep.contains(&self.coupling[k]))
                .collect();
            Structural {
                w: idx.iter().map(|&k| self.w[k]).collect(),
                zeta: idx.iter().map(|&k| self.zeta[k]).collect(),
                b: select_rows(&self.b, &idx),
                cq: select_cols(&self.cq, &idx),
                cv: select_cols(&self.cv, &idx),
                d: self.d.clone(),
                coupling: idx.iter().map(|&k| self.coupling[k]).collect(),
            }
        }

        /// Poles `-zeta w +- j w sqrt(1 - zeta^2)` of the modes in `which`.
        fn poles(&self, which: &[Coupling]) -> Vec<Complex64> {
            let mut out = Vec::new();
            for k in 0..self.w.len() {
                if which.contains(&self.coupling[k]) {
                    let (w, z) = (self.w[k], self.zeta[k]);
                    out.push(Complex64::new(-z * w, w * (1.0 - z * z).sqrt()));
                    out.push(Complex64::new(-z * w, -w * (1.0 - z * z).sqrt()));
                }
            }
            out
        }

        /// Closed-form frequency response at `w` rad/s (the independent
        /// reference): `D + sum_k (C_q,k + j w C_v,k) B_k / (w_k^2 - w^2 +
        /// 2 j zeta_k w_k w)`.
        fn response(&self, w: f64) -> DMatrix<Complex64> {
            let mut g = self.d.map(|x| Complex64::new(x, 0.0));
            for k in 0..self.w.len() {
                let (wk, z) = (self.w[k], self.zeta[k]);
                let den = Complex64::new(wk * wk - w * w, 2.0 * z * wk * w);
                for i in 0..g.nrows() {
                    let ci = Complex64::new(self.cq[(i, k)], w * self.cv[(i, k)]);
                    for j in 0..g.ncols() {
                        g[(i, j)] += ci * self.b[(k, j)] / den;
                    }
                }
            }
            g
        }
    }

    /// Seeded model: 4 to 15 modes, their frequencies log-uniform from 1 to
    /// `w_max` rad/s in as many bands (neighbours at least a factor
    /// `w_max^(1/30)` apart: 1.39 for 2e4), shuffled; damping ratios from 1e-3 to
    /// 2e-2; 1 to 3 random inputs and outputs, displacement and velocity
    /// outputs, random D; half the modes (rounded down) with exactly zero
    /// input or output coupling (each at random), one or two (two from 8
    /// modes) with a weak input or output coupling (1e-6 of the others),
    /// the rest fully coupled.
    fn generated(seed: u64, w_max: f64) -> Structural {
        let mut rng = StdRng::seed_from_u64(seed);
        let m = rng.gen_range(4..=15usize);
        let (nu, ny) = (rng.gen_range(1..=3usize), rng.gen_range(1..=3usize));
        let mut w: Vec<f64> = (0..m)
            .map(|k| w_max.powf((k as f64 + 0.25 + 0.5 * rng.gen::<f64>()) / m as f64))
            .collect();
        let mut order: Vec<usize> = (0..m).collect();
        for k in (1..m).rev() {
            w.swap(k, rng.gen_range(0..=k));
            order.swap(k, rng.gen_range(0..=k));
        }
        let zeta = (0..m).map(|_| rng.gen_range(1e-3..2e-2)).collect();
        let uniform =
            |rng: &mut StdRng, r, c| DMatrix::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0));
        let mut b = uniform(&mut rng, m, nu);
        let mut cq = uniform(&mut rng, ny, m);
        let mut cv = uniform(&mut rng, ny, m);
        let d = uniform(&mut rng, ny, nu);
        let weak = if m >= 8 { 2 } else { 1 };
        let mut coupling = vec![Coupling::Full; m];
        for (rank, &k) in order.iter().enumerate() {
            let input = rng.gen_bool(0.5);
            coupling[k] = if rank < m / 2 {
                if input {
                    b.row_mut(k).fill(0.0);
                    Coupling::NoInput
                } else {
                    cq.column_mut(k).fill(0.0);
                    cv.column_mut(k).fill(0.0);
                    Coupling::NoOutput
                }
            } else if rank < m / 2 + weak {
                if input {
                    b.row_mut(k).scale_mut(1e-6);
                } else {
                    cq.column_mut(k).scale_mut(1e-6);
                    cv.column_mut(k).scale_mut(1e-6);
                }
                Coupling::Weak
            } else {
                Coupling::Full
            };
        }
        Structural {
            w,
            zeta,
            b,
            cq,
            cv,
            d,
            coupling,
        }
    }

    /// Coordinates of a generated model.
    #[derive(Clone, Copy)]
    enum Coordinates {
        /// `[q; dq/dt]` in modal coordinates (`P = I`).
        Modal,
        /// Modal, the states permuted at random and each mode's two states
        /// scaled by a random power of two from `2^-10` to `2^10` (its
        /// couplings into B and C by that factor and its inverse), each
        /// state by a further `2^-2` to `2^2`: an exact change of
        /// coordinates, the zero couplings stay exact. (Larger ratios
        /// between the two states of a mode would bring an entry of `A`
        /// below `16 eps |A|`, which the balancing takes for rounding: a
        /// double integrator's -5.6e-17 beside its 1.)
        Scrambled,
        /// `q = P eta` with `P` a random orthogonal matrix.
        Mixed,
    }

    /// The model of `s` in the coordinates `coords` (seeded by `seed`).
    fn in_coordinates(s: &Structural, coords: Coordinates, seed: u64) -> StateSpace {
        let m = s.w.len();
        let mut rng = StdRng::seed_from_u64(1000 + seed);
        match coords {
            Coordinates::Modal => s.model(&DMatrix::identity(m, m)),
            Coordinates::Mixed => {
                let p = DMatrix::from_fn(m, m, |_, _| rng.gen_range(-1.0..1.0))
                    .qr()
                    .q();
                s.model(&p)
            }
            Coordinates::Scrambled => {
                let modal = s.model(&DMatrix::identity(m, m));
                let n = 2 * m;
                let mut perm: Vec<usize> = (0..n).collect();
                for k in (1..n).rev() {
                    perm.swap(k, rng.gen_range(0..=k));
                }
                let mode_scale: Vec<i32> = (0..m).map(|_| rng.gen_range(-10..=10)).collect();
                let state_scale: Vec<f64> = (0..n)
                    .map(|i| 2f64.powi(mode_scale[i % m] + rng.gen_range(-2..=2)))
                    .collect();
                let scale: Vec<f64> = perm.iter().map(|&k| state_scale[k]).collect();
                // x_modal[perm[i]] = scale[i] x[i].
                let a = DMatrix::from_fn(n, n, |i, j| {
                    modal.a[(perm[i], perm[j])] * scale[j] / scale[i]
                });
                let b = DMatrix::from_fn(n, modal.nu(), |i, j| modal.b[(perm[i], j)] / scale[i]);
                let c = DMatrix::from_fn(modal.ny(), n, |i, j| modal.c[(i, perm[j])] * scale[j]);
                StateSpace::new(a, b, c, modal.d.clone()).unwrap()
            }
        }
    }

    /// Dense complex solve of `C (j w I - A)^-1 B + D`.
    fn dense_response(sys: &StateSpace, w: f64) -> DMatrix<Complex64> {
        let n = sys.nx();
        let to_c = |m: &DMatrix<f64>| m.map(|x| Complex64::new(x, 0.0));
        let s = DMatrix::<Complex64>::identity(n, n) * Complex64::new(0.0, w) - to_c(&sys.a);
        let x = s.lu().solve(&to_c(&sys.b)).expect("regular at j w");
        to_c(&sys.c) * x + to_c(&sys.d)
    }

    /// Greedy matching: the largest relative distance of a pole of `got`
    /// to its nearest unused pole of `want` (infinite when the counts differ).
    fn pole_distance(got: &[Complex64], want: &[Complex64]) -> f64 {
        if got.len() != want.len() {
            return f64::INFINITY;
        }
        let mut used = vec![false; want.len()];
        let mut worst = 0.0f64;
        for p in got {
            let (k, d) = want
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, q)| (k, (p - q).norm() / q.norm()))
                .fold(
                    (usize::MAX, f64::INFINITY),
                    |a, b| if b.1 < a.1 { b } else { a },
                );
            used[k] = true;
            worst = worst.max(d);
        }
        worst
    }

    /// The checks of one generated model; `Err` describes the first failure.
    fn check_generated(
        seed: u64,
        w_max: f64,
        coords: Coordinates,
        tol: f64,
    ) -> std::result::Result<(), String> {
        let s = generated(seed, w_max);
        let m = s.w.len();
        let model = in_coordinates(&s, coords, seed);
        let r = model.minreal(None).map_err(|e| e.to_string())?;
        let uncoupled = [Coupling::NoInput, Coupling::NoOutput];
        let removed_poles = s.poles(&uncoupled);
        if r.removed != removed_poles.len() {
            return Err(format!(
                "{m} modes: removed {} states instead of {}",
                r.removed,
                removed_poles.len()
            ));
        }
        let d = pole_distance(&r.removed_poles, &removed_poles);
        if d > tol {
            return Err(format!("removed poles off by {d:e} (relative)"));
        }
        // At the kept modes and between them (geometric means).
        let kept = s.only(&[Coupling::Full, Coupling::Weak]);
        let mut wk = kept.w.clone();
        wk.sort_by(f64::total_cmp);
        let mut freqs = wk.clone();
        freqs.extend(wk.windows(2).map(|p| (p[0] * p[1]).sqrt()));
        for &w in &freqs {
            let want = s.response(w);
            let e = (dense_response(&r.system, w) - &want).norm() / want.norm();
            if e > tol {
                return Err(format!("response at {w} rad/s off by {e:e} (relative)"));
            }
        }
        // The minimal model: nothing removed, states and names kept.
        let minimal = in_coordinates(&kept, coords, seed + 1);
        let rm = minimal.minreal(None).map_err(|e| e.to_string())?;
        if rm.removed != 0 || rm.system.a != minimal.a || rm.system.states != minimal.states {
            return Err(format!(
                "the minimal model of {} states lost {}",
                minimal.nx(),
                rm.removed
            ));
        }
        Ok(())
    }

    /// The failures of `check_generated` over `seeds`, one line each.
    fn failures(
        seeds: std::ops::Range<u64>,
        w_max: f64,
        coords: impl Fn(u64) -> Coordinates,
        tol: f64,
    ) -> Vec<String> {
        seeds
            .filter_map(|seed| {
                check_generated(seed, w_max, coords(seed), tol)
                    .err()
                    .map(|e| format!("seed {seed}: {e}"))
            })
            .collect()
    }

    /// 40 generated structural models (see [`generated`]) with modes from
    /// 1 to 2e4 rad/s, in modal coordinates (even seeds) or scrambled
    /// (odd seeds: [`Coordinates::Scrambled`]): exactly the uncoupled modes
    /// removed, their poles to 1e-9 relative, the weakly coupled ones kept,
    /// the frequency response at and between the kept modes equal to the
    /// closed form to 1e-9 relative, and the minimal model kept as it is.
    #[test]
    fn minreal_removes_exactly_the_uncoupled_modes_of_generated_structures() {
        let coords = |seed: u64| {
            if seed.is_multiple_of(2) {
                Coordinates::Modal
            } else {
                Coordinates::Scrambled
            }
        };
        let failed = failures(0..40, 2e4, coords, 1e-9);
        assert!(
            failed.is_empty(),
            "{} of 40 seeds failed:\n{}",
            failed.len(),
            failed.join("\n")
        );
    }

    /// The same checks in coordinates mixed by a random orthogonal `P`
    /// (the zero couplings then zero up to the rounding of forming
    /// `P W^2 P^T`), modes from 1 to 100 rad/s: forming the stiffness
    /// perturbs it by about `eps w_max^2`, which moves and couples a mode
    /// at 1 rad/s by `eps w_max^2 / w^2` relative (2e-12 here; 1e-7 at
    /// 2e4 rad/s, where no tolerance can tell such a model's slow
    /// "uncoupled" modes from the weak ones); its resonance amplifies that
    /// by up to `1 / (2 zeta)`: 1e-8 relative.
    #[test]
    fn minreal_removes_the_uncoupled_modes_of_generated_structures_in_mixed_coordinates() {
        let failed = failures(0..20, 100.0, |_| Coordinates::Mixed, 1e-8);
        assert!(
            failed.is_empty(),
            "{} of 20 seeds failed:\n{}",
            failed.len(),
            failed.join("\n")
        );
    }

    /// Two modes of one frequency and damping driven by one input and seen
    /// by one output (a parallel sum of equal terms: each is minimal, the
    /// sum is not), beside a third mode: one of the pair is removed, in
    /// modal coordinates (two uncoupled parts with one eigenvalue) and
    /// mixed by an orthogonal `P` (one part, the splitting's groups with one
    /// eigenvalue); the response equals the closed form to 1e-9.
    #[test]
    fn minreal_decides_modes_of_one_eigenvalue_together() {
        let s = Structural {
            w: vec![3.0, 3.0, 40.0],
            zeta: vec![0.01, 0.01, 0.02],
            b: DMatrix::from_row_slice(3, 1, &[1.0, -0.5, 0.7]),
            cq: DMatrix::from_row_slice(1, 3, &[0.3, 0.8, -0.2]),
            cv: DMatrix::from_row_slice(1, 3, &[0.1, -0.4, 0.6]),
            d: DMatrix::zeros(1, 1),
            coupling: vec![Coupling::Full; 3],
        };
        for coords in [Coordinates::Modal, Coordinates::Mixed] {
            let model = in_coordinates(&s, coords, 3);
            let r = model.minreal(None).unwrap();
            assert_eq!(r.removed, 2);
            let want = Complex64::new(-0.03, 3.0 * (1.0 - 1e-4f64).sqrt());
            let d = pole_distance(&r.removed_poles, &[want, want.conj()]);
            assert!(d < 1e-9, "{d:e}");
            for w in [1.0, 3.0, 10.0, 40.0, 100.0] {
                let want = s.response(w);
                let e = (dense_response(&r.system, w) - &want).norm() / want.norm();
                assert!(e < 1e-9, "{w}: {e:e}");
            }
        }
    }
}
