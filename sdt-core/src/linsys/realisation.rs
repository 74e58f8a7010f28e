//! Minimal realisation by orthogonal staircase reductions (controllability,
//! then observability on the dual), with a stated rank tolerance.

use nalgebra::DMatrix;
use num_complex::Complex64;

use super::state_space::StateSpace;
use crate::error::Result;
use crate::linalg::norm2;

/// Default relative rank tolerance of the staircase: a singular value below
/// `DEFAULT_TOL * max(|A|_2, |B|_2, |C|_2)` is zero.
pub const DEFAULT_TOL: f64 = 1e-10;

/// Orthogonal basis `U` (square) whose first `r` columns span the range of
/// `z` up to the absolute tolerance `tol` (a singular value `<= tol` counts
/// as zero); returns `(U, r)`.
///
/// The singular values and vectors come from a one-sided Jacobi SVD of `z`
/// and the basis is completed by Householder reflections. nalgebra's SVD is
/// not used here: when singular vectors are requested it returns wrong
/// values and vectors for some matrices (nalgebra 0.33.3; e.g. a 3x2 rank-one
/// block gives a `U` whose leading column is not in the range of `z`), which
/// made the staircase miss uncontrollable states.
fn range_basis(z: &DMatrix<f64>, tol: f64) -> (DMatrix<f64>, usize) {
    let rows = z.nrows();
    let w = jacobi_orthogonalise(z);
    let norms: Vec<f64> = w.column_iter().map(|c| c.norm()).collect();
    let mut order: Vec<usize> = (0..norms.len()).collect();
    order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
    let rank = order.iter().filter(|&&i| norms[i] > tol).count().min(rows);
    // Left singular vectors of the kept singular values (orthonormal to
    // working precision), completed to an orthogonal basis.
    let u_r = DMatrix::from_fn(rows, rank, |i, j| w[(i, order[j])] / norms[order[j]]);
    (complete_basis(&u_r), rank)
}

/// One-sided (Hestenes) Jacobi: `z V` for the orthogonal `V` that makes the
/// columns mutually orthogonal; their norms are the singular values of `z`.
fn jacobi_orthogonalise(z: &DMatrix<f64>) -> DMatrix<f64> {
    let mut w = z.clone();
    let (rows, cols) = w.shape();
    for _sweep in 0..60 {
        let mut rotated = false;
        for p in 0..cols {
            for q in p + 1..cols {
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for i in 0..rows {
                    let (x, y) = (w[(i, p)], w[(i, q)]);
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                // The rotation that zeroes the (p, q) entry of W^T W.
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for i in 0..rows {
                    let (x, y) = (w[(i, p)], w[(i, q)]);
                    w[(i, p)] = c * x - s * y;
                    w[(i, q)] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    w
}

/// A square orthogonal matrix whose first columns span those of `u`
/// (`rows x r`, orthonormal columns): the product of the Householder
/// reflections that triangularise `u`.
fn complete_basis(u: &DMatrix<f64>) -> DMatrix<f64> {
    let (rows, r) = u.shape();
    let mut work = u.clone();
    let mut q = DMatrix::<f64>::identity(rows, rows);
    for k in 0..r {
        let mut v: Vec<f64> = (k..rows).map(|i| work[(i, k)]).collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if v[0] >= 0.0 { -norm } else { norm };
        v[0] -= alpha;
        let vnorm2: f64 = v.iter().map(|x| x * x).sum();
        if vnorm2 == 0.0 {
            continue;
        }
        // H = I - 2 v v^T / (v^T v) on rows k.. of `work`, and q <- q H.
        for j in k..r {
            let dot: f64 = (k..rows).map(|i| v[i - k] * work[(i, j)]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in k..rows {
                work[(i, j)] -= f * v[i - k];
            }
        }
        for i in 0..rows {
            let dot: f64 = (k..rows).map(|l| q[(i, l)] * v[l - k]).sum();
            let f = 2.0 * dot / vnorm2;
            for l in k..rows {
                q[(i, l)] -= f * v[l - k];
            }
        }
    }
    q
}

/// Orthogonal controllability staircase of the pair `(a, b)`.
///
/// Returns `(Q, nc)`: with `x = Q x~`, `Q^T a Q = [[Acc, Acu], [0, Auu]]` and
/// `Q^T b = [Bc; 0]`, where `Acc` is `nc x nc`. `tol` is absolute.
pub(crate) fn controllable_staircase(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    tol: f64,
) -> (DMatrix<f64>, usize) {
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
        let (u, r) = range_basis(&z, tol);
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
    (q, off)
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

fn eigenvalues(m: &DMatrix<f64>) -> Vec<Complex64> {
    if m.is_empty() {
        return Vec::new();
    }
    m.clone().complex_eigenvalues().iter().copied().collect()
}

impl StateSpace {
    /// Controllable part: returns the reduced model and the eigenvalues of
    /// the removed part. `tol` is the relative rank tolerance.
    pub(crate) fn controllable_part(&self, tol: f64) -> (StateSpace, Vec<Complex64>) {
        let n = self.nx();
        // Relative to the whole model, so that a round-off coupling is not taken for a real one.
        let abs_tol = tol * norm2(&self.a).max(norm2(&self.b)).max(norm2(&self.c));
        let (q, nc) = controllable_staircase(&self.a, &self.b, abs_tol);
        if nc == n {
            return (self.clone(), Vec::new());
        }
        let t = self.transformed(&q, &q.transpose());
        let removed = eigenvalues(&t.a.view((nc, nc), (n - nc, n - nc)).clone_owned());
        (t.keep_states(&(0..nc).collect::<Vec<_>>()), removed)
    }

    /// Observable part, by duality.
    pub(crate) fn observable_part(&self, tol: f64) -> (StateSpace, Vec<Complex64>) {
        let dual = StateSpace::from_parts(
            self.a.transpose(),
            self.c.transpose(),
            self.b.transpose(),
            self.d.transpose(),
            self.outputs.clone(),
            self.inputs.clone(),
        );
        let (reduced, removed) = dual.controllable_part(tol);
        let back = StateSpace::from_parts(
            reduced.a.transpose(),
            reduced.c.transpose(),
            reduced.b.transpose(),
            reduced.d.transpose(),
            self.inputs.clone(),
            self.outputs.clone(),
        );
        (back, removed)
    }

    /// Minimal realisation: removes the uncontrollable, then the
    /// unobservable states. `tol` is the relative rank tolerance of the
    /// staircase ([`DEFAULT_TOL`] if `None`).
    pub fn minreal(&self, tol: Option<f64>) -> Result<MinimalRealisation> {
        let tol = tol.unwrap_or(DEFAULT_TOL);
        let (controllable, mut removed_poles) = self.controllable_part(tol);
        let (system, unobservable) = controllable.observable_part(tol);
        removed_poles.extend(unobservable);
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
            let (u, r) = range_basis(&z, 1e-10 * z.norm().max(1.0));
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
