//! Minimal realisation by orthogonal staircase reductions (controllability,
//! then observability on the dual), with a stated rank tolerance.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::state_space::StateSpace;
use crate::error::Result;
use crate::linalg::{balancing_scales, eigenvalues, left_svd, norm2};

/// Default relative rank tolerance of the staircase: a singular value below
/// `DEFAULT_TOL * max(|A|_2, |B|_2, |C|_2)` of the balanced model is zero.
pub const DEFAULT_TOL: f64 = 1e-10;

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
    /// Controllable part: returns the reduced model and the eigenvalues of
    /// the removed part. `tol` is the relative rank tolerance.
    pub(crate) fn controllable_part(&self, tol: f64) -> Result<(StateSpace, Vec<Complex64>)> {
        const WHAT: &str = "minimal realisation (controllability staircase)";
        let n = self.nx();
        // Relative to the whole model, so that a round-off coupling is not taken for a real one.
        let abs_tol = tol
            * norm2(&self.a, WHAT)?
                .max(norm2(&self.b, WHAT)?)
                .max(norm2(&self.c, WHAT)?);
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
        let (reduced, removed) = dual.controllable_part(tol)?;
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

    /// Minimal realisation: removes the uncontrollable, then the
    /// unobservable states. `tol` is the relative rank tolerance of the
    /// staircase ([`DEFAULT_TOL`] if `None`). A model that loses states is
    /// returned in staircase coordinates, which mix the states: they are
    /// named `x1..`; a model that is already minimal keeps its states and
    /// their names.
    ///
    /// The staircase runs on the model balanced by an exact diagonal
    /// similarity ([`crate::linalg::balancing_scales`]): in the `(q, dq/dt)`
    /// coordinates of a structural model `|A|` is about `w_max^2` (`1e8` for
    /// a beam's 16 kHz mode), and a rank tolerance relative to it would take
    /// the input couplings of every mode below ~1e2 rad/s for zero, or keep
    /// exactly uncoupled modes; balanced, `|A|` is about `w_max`.
    pub fn minreal(&self, tol: Option<f64>) -> Result<MinimalRealisation> {
        let tol = tol.unwrap_or(DEFAULT_TOL);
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
        let (controllable, mut removed_poles) = balanced.controllable_part(tol)?;
        let (system, unobservable) = controllable.observable_part(tol)?;
        removed_poles.extend(unobservable);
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
