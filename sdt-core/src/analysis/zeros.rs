//! Invariant and transmission zeros: the finite eigenvalues of the
//! Rosenbrock system pencil
//!
//! ```text
//! P(s) = [[A - s I, B], [C, D]],
//! ```
//!
//! the values of `s` where `P(s)` loses rank, computed by the reduction of
//! Emami-Naeini and Van Dooren (Automatica 18(4), 1982) to a regular pencil
//! with the same finite eigenvalues. The system may be non-square.
//!
//! 1. `reduce(A, B, C, D)`: orthogonal transformations of the rows of `D`
//!    (`U^T D = [D1; 0]`, `D1` of full row rank `sigma`) and of the states
//!    (`C2 V = [0, S]`, `C2` the rows of `U^T C` under the zero block of `D`,
//!    `S` of full column rank `rho`, states split `x = V [x1; x2]`): a
//!    kernel vector of the pencil has `S x2 = 0`, so `x2 = 0`, and the
//!    smaller system `(A11, B1, [A21; C11], [B2; D1])` has the same finite
//!    zeros; repeated until `D` has full row rank. A state space left empty
//!    (`rho = n`) has no finite zero.
//! 2. The same on the dual `(A^T, C^T, B^T, D^T)`: now `D` has full row rank
//!    and full column rank, so the pencil is square and regular.
//! 3. An orthogonal column compression `[C D] W = [0, Df]` (`Df` square,
//!    invertible) leaves `[A B] W = [Af, *]`, `[I 0] W = [Bf, *]`, and the
//!    finite zeros are the generalised eigenvalues of `(Af, Bf)`, `Bf`
//!    square and invertible.
//!
//! faer 0.22 and nalgebra have no generalised (QZ) eigensolver, so step 3
//! takes the eigenvalues of `Bf^-1 Af`, refusing an ill-conditioned `Bf`
//! (condition number above [`CONDITION_LIMIT`]): `Bf` is a block of an
//! orthogonal matrix, well conditioned unless a zero lies near infinity.
//!
//! Rank decisions (steps 1 and 2) count singular values above
//! `tol * max(|A|_2, |B|_2, |C|_2, |D|_2)` after the inputs and outputs are
//! scaled so that the columns of `[B; D]` and the rows of `[C D]` have the
//! norm of `A` (a change of units of the channels, which leaves the zeros
//! unchanged but makes one relative tolerance meaningful for all of them).

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::linalg::{condition_number, eigenvalues, left_svd, norm2, CONDITION_LIMIT};
use crate::linsys::StateSpace;

/// Default relative rank tolerance of the pencil reduction (as the default
/// of [`StateSpace::minreal`]): a singular value below `DEFAULT_ZERO_TOL`
/// times the norm of the scaled system matrix is zero.
pub const DEFAULT_ZERO_TOL: f64 = 1e-10;

const CTX: &str = "zeros (Rosenbrock pencil reduction)";

/// A system `(A, B, C, D)` during the reduction (no channel names).
#[derive(Debug, Clone)]
struct Quad {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
}

impl Quad {
    fn dual(&self) -> Quad {
        Quad {
            a: self.a.transpose(),
            b: self.c.transpose(),
            c: self.b.transpose(),
            d: self.d.transpose(),
        }
    }
}

/// Rank of `m` (count of singular values above `tol`, absolute) and the
/// square orthogonal `U` of its left singular vectors.
fn rank_basis(m: &DMatrix<f64>, tol: f64) -> Result<(DMatrix<f64>, usize)> {
    let (u, s) = left_svd(m, CTX)?;
    Ok((u, s.iter().filter(|&&x| x > tol).count()))
}

/// The columns `cols` of `m`, in that order.
fn columns(m: &DMatrix<f64>, cols: impl Iterator<Item = usize>) -> DMatrix<f64> {
    let idx: Vec<usize> = cols.collect();
    crate::linalg::select_cols(m, &idx)
}

/// Step 1 of the module documentation: a system with the same finite zeros
/// whose `D` has full row rank, or `None` when the system has no finite
/// zero (every state deflated). `tol` is absolute.
fn reduce(mut q: Quad, tol: f64) -> Result<Option<Quad>> {
    loop {
        let (n, m, p) = (q.a.nrows(), q.b.ncols(), q.c.nrows());
        if p == 0 {
            return Ok(Some(q));
        }
        // Row compression of D: U^T D = [D1; 0], D1 of full row rank.
        let (u, sigma) = rank_basis(&q.d, tol)?;
        let c = u.transpose() * &q.c;
        let d = u.transpose() * &q.d;
        let (c1, d1) = (
            c.rows(0, sigma).clone_owned(),
            d.rows(0, sigma).clone_owned(),
        );
        if sigma == p || n == 0 {
            return Ok(Some(Quad {
                a: q.a,
                b: q.b,
                c: c1,
                d: d1,
            }));
        }
        // Column compression of C2 (the rows under the zero block of D):
        // C2 V = [0, S], S of full column rank rho; V = [null part, range part].
        let c2 = c.rows(sigma, p - sigma).clone_owned();
        let (w, rho) = rank_basis(&c2.transpose(), tol)?;
        if rho == 0 {
            return Ok(Some(Quad {
                a: q.a,
                b: q.b,
                c: c1,
                d: d1,
            }));
        }
        let nu = n - rho;
        if nu == 0 {
            return Ok(None);
        }
        let v = columns(&w, (rho..n).chain(0..rho));
        let at = v.transpose() * &q.a * &v;
        let bt = v.transpose() * &q.b;
        let ct = &c1 * &v;
        // In these coordinates C2 x = S x2 with S of full column rank, so a
        // vector in the kernel of the pencil has x2 = 0; the rows of S, used
        // as pivots (a unimodular transformation, which keeps the finite
        // zeros), clear the x2 columns. Left: the pencil of the system
        // (A11, B1, [A21; C11], [B2; D1]) of nu states.
        let mut c_new = DMatrix::zeros(rho + sigma, nu);
        c_new
            .rows_mut(0, rho)
            .copy_from(&at.view((nu, 0), (rho, nu)));
        c_new.rows_mut(rho, sigma).copy_from(&ct.columns(0, nu));
        let mut d_new = DMatrix::zeros(rho + sigma, m);
        d_new.rows_mut(0, rho).copy_from(&bt.rows(nu, rho));
        d_new.rows_mut(rho, sigma).copy_from(&d1);
        q = Quad {
            a: at.view((0, 0), (nu, nu)).clone_owned(),
            b: bt.rows(0, nu).clone_owned(),
            c: c_new,
            d: d_new,
        };
    }
}

/// Scales of the inputs and outputs: the columns of `[B; D]`, then the rows
/// of `[C D]` (inputs scaled) get the norm `|A|_F` (1 when `A` is empty or
/// zero, and channels that are zero are left as they are).
fn equilibrated(sys: &StateSpace) -> Quad {
    let target = sys.a.norm();
    let target = if target > 0.0 { target } else { 1.0 };
    let (mut b, mut c, mut d) = (sys.b.clone(), sys.c.clone(), sys.d.clone());
    for j in 0..b.ncols() {
        let size = (b.column(j).norm_squared() + d.column(j).norm_squared()).sqrt();
        if size > 0.0 && size.is_finite() {
            b.column_mut(j).scale_mut(target / size);
            d.column_mut(j).scale_mut(target / size);
        }
    }
    for i in 0..c.nrows() {
        let size = (c.row(i).norm_squared() + d.row(i).norm_squared()).sqrt();
        if size > 0.0 && size.is_finite() {
            c.row_mut(i).scale_mut(target / size);
            d.row_mut(i).scale_mut(target / size);
        }
    }
    Quad {
        a: sys.a.clone(),
        b,
        c,
        d,
    }
}

/// Sorted by modulus, then by imaginary part (a conjugate pair: the
/// negative imaginary part first).
fn sort_zeros(z: &mut [Complex64]) {
    z.sort_by(|x, y| {
        x.norm()
            .total_cmp(&y.norm())
            .then(x.im.total_cmp(&y.im))
            .then(x.re.total_cmp(&y.re))
    });
}

impl StateSpace {
    /// Invariant zeros of this realisation (1/s): the finite `s` where the
    /// Rosenbrock pencil `[[A - sI, B], [C, D]]` drops below its normal
    /// rank, by the reduction of Emami-Naeini and Van Dooren (module
    /// documentation) with the relative rank tolerance `tol`
    /// ([`DEFAULT_ZERO_TOL`] if `None`). Any number of inputs and outputs.
    ///
    /// They are the transmission zeros plus the decoupling zeros (the poles
    /// of uncontrollable or unobservable states, e.g. the rigid-body states
    /// of a free base seen from acceleration outputs): see
    /// [`zeros`](Self::zeros) for the transmission zeros alone.
    /// Sorted by modulus, then imaginary part.
    ///
    /// Errors: `tol` not finite or `<= 0`; non-finite data; an SVD or
    /// eigenvalue iteration that fails; an ill-conditioned final pencil
    /// (`Bf` of condition number above [`CONDITION_LIMIT`]).
    pub fn invariant_zeros(&self, tol: Option<f64>) -> Result<Vec<Complex64>> {
        let tol = tol.unwrap_or(DEFAULT_ZERO_TOL);
        if !(tol > 0.0 && tol.is_finite()) {
            return Err(Error::Argument {
                context: CTX.into(),
                reason: format!("the rank tolerance must be finite and > 0, got {tol}"),
            });
        }
        if let Some((matrix, i, j, x)) = self.first_non_finite() {
            return Err(Error::numerical(
                CTX,
                format!("{matrix}[{i}][{j}] is not finite ({x})"),
            ));
        }
        if self.nx() == 0 {
            return Ok(Vec::new());
        }
        let q = equilibrated(self);
        let scale = norm2(&q.a, CTX)?
            .max(norm2(&q.b, CTX)?)
            .max(norm2(&q.c, CTX)?)
            .max(norm2(&q.d, CTX)?);
        let abs_tol = tol * scale;
        let Some(first) = reduce(q, abs_tol)? else {
            return Ok(Vec::new());
        };
        let Some(second) = reduce(first.dual(), abs_tol)? else {
            return Ok(Vec::new());
        };
        let nf = second.a.nrows();
        if nf == 0 {
            return Ok(Vec::new());
        }
        let (p, m) = second.d.shape();
        if p != m {
            // D has full row rank here and full column rank from step 1; a
            // rectangular D would mean the rank decisions disagree.
            return Err(Error::numerical(
                CTX,
                format!(
                    "the reduced pencil is not square (D is {p}x{m} after the reduction): the \
                     rank decisions at the tolerance {tol:e} are inconsistent; try another \
                     tolerance"
                ),
            ));
        }
        // [C D] W = [0, Df]: W from the left singular vectors of [C D]^T,
        // its null space first.
        let mut cd = DMatrix::zeros(p, nf + m);
        cd.columns_mut(0, nf).copy_from(&second.c);
        cd.columns_mut(nf, m).copy_from(&second.d);
        let (u, _) = left_svd(&cd.transpose(), CTX)?;
        let w = columns(&u, (p..nf + m).chain(0..p));
        let mut ab = DMatrix::zeros(nf, nf + m);
        ab.columns_mut(0, nf).copy_from(&second.a);
        ab.columns_mut(nf, m).copy_from(&second.b);
        let af = (&ab * &w).columns(0, nf).clone_owned();
        let bf = w.view((0, 0), (nf, nf)).clone_owned();
        let cond = condition_number(&bf, CTX)?;
        if !(cond <= CONDITION_LIMIT) {
            return Err(Error::numerical(
                CTX,
                format!(
                    "the reduced pencil (Af, Bf) has Bf of condition number {cond:.3e} (above \
                     {CONDITION_LIMIT:e}): a zero near infinity cannot be resolved"
                ),
            ));
        }
        let lu = bf.lu();
        let m_std = lu.solve(&af).ok_or_else(|| {
            Error::numerical(CTX, "the reduced pencil (Af, Bf) has a singular Bf")
        })?;
        let mut z = eigenvalues(&m_std, CTX)?;
        sort_zeros(&mut z);
        Ok(z)
    }

    /// Transmission zeros (1/s): the invariant zeros of a minimal
    /// realisation ([`minreal`](Self::minreal) with its default tolerance,
    /// then [`invariant_zeros`](Self::invariant_zeros) with
    /// [`DEFAULT_ZERO_TOL`]), i.e. the zeros of the transfer matrix. Sorted
    /// by modulus, then imaginary part. Errors as those two.
    pub fn zeros(&self) -> Result<Vec<Complex64>> {
        self.minreal(None)?.system.invariant_zeros(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::test_util::{random_stable, random_transform, rng, uniform};

    /// Largest distance from a zero of `a` to the nearest of `b` (same
    /// count), relative to `max(1, |z|)`.
    fn match_error(a: &[Complex64], b: &[Complex64]) -> f64 {
        assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
        let mut used = vec![false; b.len()];
        let mut worst: f64 = 0.0;
        for z in a {
            let (k, dist) = b
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, y)| (k, (z - y).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            used[k] = true;
            worst = worst.max(dist / z.norm().max(1.0));
        }
        worst
    }

    fn random_system(seed: u64, n: usize, m: usize, p: usize) -> StateSpace {
        let mut r = rng(seed);
        let a = random_stable(&mut r, n, -0.2);
        StateSpace::new(
            a,
            uniform(&mut r, n, m),
            uniform(&mut r, p, n),
            uniform(&mut r, p, m),
        )
        .unwrap()
    }

    #[test]
    fn square_invertible_d_gives_eig_of_a_minus_b_dinv_c() {
        // det P(s) = det(D) det(sI - (A - B D^-1 C)) for invertible D.
        for (seed, n, m) in [(1, 8, 2), (2, 12, 3), (3, 5, 1)] {
            let g = random_system(seed, n, m, m);
            let d_inv = g.d.clone().try_inverse().unwrap();
            let closed = &g.a - &g.b * d_inv * &g.c;
            let expected = eigenvalues(&closed, "test").unwrap();
            let z = g.invariant_zeros(None).unwrap();
            let err = match_error(&z, &expected);
            assert!(err < 1e-10, "seed {seed}: {err:e}");
        }
    }

    #[test]
    fn zeros_are_invariant_under_state_transformation() {
        // Square with D = 0 (n - m zeros generically, CB invertible) and
        // square with D != 0 (n zeros).
        for (seed, n, m, p, zero_d) in [(10, 10, 2, 2, true), (11, 9, 3, 3, false)] {
            let mut g = random_system(seed, n, m, p);
            if zero_d {
                g.d.fill(0.0);
            }
            let z1 = g.invariant_zeros(None).unwrap();
            let expected = if zero_d { n - m } else { n };
            assert_eq!(z1.len(), expected, "seed {seed}");
            let mut r = rng(seed + 100);
            let (t, t_inv) = random_transform(&mut r, n);
            let z2 = g.transformed(&t, &t_inv).invariant_zeros(None).unwrap();
            let err = match_error(&z1, &z2);
            assert!(err < 1e-9, "seed {seed}: {err:e}");
        }
        // Generic non-square systems have no zeros.
        assert!(random_system(12, 8, 2, 4)
            .invariant_zeros(None)
            .unwrap()
            .is_empty());
        assert!(random_system(13, 8, 4, 2)
            .invariant_zeros(None)
            .unwrap()
            .is_empty());
    }

    #[test]
    fn siso_zeros_are_the_numerator_roots() {
        // Controllable canonical form of
        // G(s) = (2 s^3 - 3 s^2 + s + 6) / (s^4 + 2 s^3 + 5 s^2 + 3 s + 1):
        // the numerator 2 (s + 1)(s^2 - 2.5 s + 3) has roots -1 and
        // 1.25 +- j sqrt(3 - 1.5625).
        let den = [1.0, 3.0, 5.0, 2.0]; // a0, a1, a2, a3
        let num = [6.0, 1.0, -3.0, 2.0]; // b0, b1, b2, b3
        let mut a = DMatrix::zeros(4, 4);
        for i in 0..3 {
            a[(i, i + 1)] = 1.0;
        }
        for j in 0..4 {
            a[(3, j)] = -den[j];
        }
        let mut b = DMatrix::zeros(4, 1);
        b[(3, 0)] = 1.0;
        let c = DMatrix::from_row_slice(1, 4, &num);
        let g = StateSpace::new(a, b, c, DMatrix::zeros(1, 1)).unwrap();
        let im = (3.0f64 - 1.5625).sqrt();
        let expected = [
            Complex64::new(-1.0, 0.0),
            Complex64::new(1.25, im),
            Complex64::new(1.25, -im),
        ];
        let z = g.zeros().unwrap();
        assert!(match_error(&z, &expected) < 1e-12, "{z:?}");
        // With a feedthrough the numerator gets degree 4: d den + num.
        let mut h = g.clone();
        h.d[(0, 0)] = 0.5;
        // 0.5 s^4 + 3 s^3 - 0.5 s^2 + 2.5 s + 6.5: check P(z) = 0 at each zero.
        let zh = h.zeros().unwrap();
        assert_eq!(zh.len(), 4);
        let poly = [6.5, 2.5, -0.5, 3.0, 0.5];
        for z in &zh {
            let value: Complex64 = poly
                .iter()
                .rev()
                .fold(Complex64::new(0.0, 0.0), |acc, &k| acc * z + k);
            let size: f64 = poly
                .iter()
                .enumerate()
                .map(|(k, c)| c.abs() * z.norm().powi(k as i32))
                .sum();
            assert!(value.norm() < 1e-13 * size, "{z}: {value}");
        }
    }

    #[test]
    fn decoupling_zeros_are_invariant_but_not_transmission_zeros() {
        // An unobservable state at -3 (C does not see it) adds the invariant
        // zero -3; the transfer 1/(s+1) has no zero.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -3.0]);
        let b = DMatrix::from_column_slice(2, 1, &[1.0, 1.0]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let g = StateSpace::new(a, b, c, DMatrix::zeros(1, 1)).unwrap();
        let z = g.invariant_zeros(None).unwrap();
        assert_eq!(z.len(), 1);
        assert!((z[0] - Complex64::new(-3.0, 0.0)).norm() < 1e-14);
        assert!(g.zeros().unwrap().is_empty());
        assert!(g.invariant_zeros(Some(0.0)).is_err());
        assert!(StateSpace::gain(DMatrix::identity(2, 2))
            .unwrap()
            .zeros()
            .unwrap()
            .is_empty());
    }
}
