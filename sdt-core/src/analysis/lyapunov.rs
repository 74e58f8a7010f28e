//! Continuous Lyapunov and Sylvester equations by the Bartels-Stewart method.
//!
//! `A X + X B = C` is reduced with the real Schur forms `A = U Ta U^T` and
//! `B^T = V Tb V^T` (orthogonal `U`, `V`; quasi-upper-triangular `Ta`, `Tb`
//! with 1x1 and 2x2 diagonal blocks) to
//!
//! ```text
//! Ta Y + Y Tb^T = U^T C V,        X = U Y V^T.
//! ```
//!
//! Writing the block `(i, j)` of this equation,
//!
//! ```text
//! Ta_ii Y_ij + Y_ij Tb_jj^T = C_ij - sum_{k>i} Ta_ik Y_kj - sum_{l>j} Y_il Tb_jl^T,
//! ```
//!
//! shows that the blocks can be found from the bottom-right corner, each one
//! from a Sylvester equation of size at most 2x2, i.e. a linear system of
//! order at most 4 (`(I ⊗ Ta_ii + Tb_jj ⊗ I) vec Y_ij = vec R_ij`). That
//! system is singular exactly when `lambda_i(A) + mu_j(B) = 0`, so the
//! solvers first compare every such sum with the scale of the data and
//! refuse (with an error naming the eigenvalues) when one is negligible.
//! The cost is `O(n^3)`: the two Schur forms and `n^3` flops of substitution.

use nalgebra::linalg::FullPivLU;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::linalg::{real_schur, RealSchur};

/// Relative tolerance on the eigenvalue sums: `|lambda_i + mu_j|` at or below
/// `SEPARATION_TOL * (|A|_F + |B|_F)` means the equation has no unique
/// solution (numerically); the solution would be at least `1e10` times larger
/// than the data, with few significant digits.
pub const SEPARATION_TOL: f64 = 1e-10;

/// Refuses when some `lambda_i + mu_j` is negligible against `scale`;
/// `what` names the eigenvalues and `hint` the likely cause in the message.
fn check_separation(
    context: &str,
    lambdas: &[Complex64],
    mus: &[Complex64],
    scale: f64,
    what: &str,
    hint: &str,
) -> Result<()> {
    let tol = SEPARATION_TOL * scale.max(f64::MIN_POSITIVE);
    let mut worst: Option<(f64, Complex64, Complex64)> = None;
    for &l in lambdas {
        for &m in mus {
            let s = (l + m).norm();
            if worst.is_none_or(|(w, _, _)| s < w) {
                worst = Some((s, l, m));
            }
        }
    }
    match worst {
        Some((s, l, m)) if s <= tol => Err(Error::numerical(
            context,
            format!(
                "no unique solution: {what} {} and {} sum to {s:.3e}, at or below the tolerance \
                 {tol:.3e} ({SEPARATION_TOL:e} times the norm of the data); {hint}",
                fmt_complex(l),
                fmt_complex(m)
            ),
        )),
        _ => Ok(()),
    }
}

/// `re+imj` with 3 significant digits after the point.
pub(crate) fn fmt_complex(z: Complex64) -> String {
    if z.im >= 0.0 {
        format!("{:.3e}+{:.3e}j", z.re, z.im)
    } else {
        format!("{:.3e}-{:.3e}j", z.re, -z.im)
    }
}

/// Solves `P Y + Y R^T = C` for a block of at most 2x2 (`P` is `p x p`,
/// `R` is `r x r`, `p, r <= 2`) as the linear system
/// `(I_r ⊗ P + R ⊗ I_p) vec Y = vec C` with full pivoting.
fn solve_small_sylvester(
    p: &DMatrix<f64>,
    r: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let (np, nr) = (p.nrows(), r.nrows());
    let size = np * nr;
    // vec index of Y[a, b] is a + np * b (column-major).
    let mut k = DMatrix::<f64>::zeros(size, size);
    for b in 0..nr {
        for a in 0..np {
            let row = a + np * b;
            for s in 0..np {
                k[(row, s + np * b)] += p[(a, s)]; // (P Y)[a, b] = sum_s P[a, s] Y[s, b]
            }
            for s in 0..nr {
                k[(row, a + np * s)] += r[(b, s)]; // (Y R^T)[a, b] = sum_s Y[a, s] R[b, s]
            }
        }
    }
    let rhs = DVector::from_column_slice(c.as_slice());
    let y = FullPivLU::new(k).solve(&rhs)?;
    if y.iter().all(|v| v.is_finite()) {
        Some(DMatrix::from_column_slice(np, nr, y.as_slice()))
    } else {
        None
    }
}

/// Solves `Ta Y + Y Tb^T = C` for quasi-upper-triangular `Ta`, `Tb` by block
/// back-substitution (columns from the right, rows from the bottom). With
/// `symmetric` (`Ta = Tb`, `C = C^T`) only the blocks `i >= j` are solved and
/// mirrored, which halves the work.
fn solve_quasi_triangular(
    ta: &RealSchur,
    tb: &RealSchur,
    c: &DMatrix<f64>,
    symmetric: bool,
    context: &str,
) -> Result<DMatrix<f64>> {
    let (m, n) = c.shape();
    let mut y = DMatrix::<f64>::zeros(m, n);
    for (jb, cols) in tb.blocks.iter().enumerate().rev() {
        let first_row_block = if symmetric { jb } else { 0 };
        for rows in ta.blocks[first_row_block..].iter().rev() {
            let (i0, ni, j0, nj) = (rows.start, rows.len(), cols.start, cols.len());
            // R_ij = C_ij - Ta[i, >i] Y[>i, j] - Y[i, >j] Tb[j, >j]^T
            let mut rhs = c.view((i0, j0), (ni, nj)).clone_owned();
            if rows.end < m {
                let after = m - rows.end;
                rhs -= ta.t.view((i0, rows.end), (ni, after)) * y.view((rows.end, j0), (after, nj));
            }
            if cols.end < n {
                let after = n - cols.end;
                rhs -= y.view((i0, cols.end), (ni, after))
                    * tb.t.view((j0, cols.end), (nj, after)).transpose();
            }
            let p = ta.t.view((i0, i0), (ni, ni)).clone_owned();
            let r = tb.t.view((j0, j0), (nj, nj)).clone_owned();
            let block = solve_small_sylvester(&p, &r, &rhs).ok_or_else(|| {
                Error::numerical(
                    context,
                    format!("singular {ni}x{nj} diagonal block at ({i0}, {j0}) of the Schur form"),
                )
            })?;
            y.view_mut((i0, j0), (ni, nj)).copy_from(&block);
            if symmetric {
                y.view_mut((j0, i0), (nj, ni)).copy_from(&block.transpose());
            }
        }
    }
    Ok(y)
}

fn check_square(context: &str, name: &str, m: &DMatrix<f64>) -> Result<()> {
    if m.is_square() {
        Ok(())
    } else {
        Err(Error::dimension(
            context,
            format!("{name} is {}x{}, not square", m.nrows(), m.ncols()),
        ))
    }
}

/// Solves the continuous Lyapunov equation `A X + X A^T + Q = 0` for `X`
/// (Bartels-Stewart on the real Schur form of `A`).
///
/// `A` is `n x n` (1/s for a state matrix) and `Q` is `n x n` symmetric; `X`
/// is symmetric, in the units of `Q` times seconds. With `Q = B B^T` and a
/// Hurwitz `A`, `X` is the controllability Gramian.
///
/// The solution is unique iff no two eigenvalues of `A` (possibly the same
/// one twice) sum to zero. An unstable `A` without such a pair is solved
/// (the `X` is then indefinite); a marginally stable `A` (eigenvalue at 0 or
/// on the imaginary axis) or one with eigenvalues mirrored about the
/// imaginary axis is refused: `|lambda_i + lambda_j| <=`
/// [`SEPARATION_TOL`]` * |A|_F` is an error naming the eigenvalues.
/// A `Q` that is not symmetric to `1e-12 |Q|_F` is an error; the result is
/// symmetrised exactly.
pub fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    const CTX: &str = "Lyapunov equation A X + X A^T + Q = 0";
    check_square(CTX, "A", a)?;
    if q.shape() != a.shape() {
        return Err(Error::dimension(
            CTX,
            format!("Q is {:?} but A is {:?}", q.shape(), a.shape()),
        ));
    }
    if let Some(bad) = q.iter().find(|x| !x.is_finite()) {
        return Err(Error::numerical(
            CTX,
            format!("Q has a non-finite entry ({bad})"),
        ));
    }
    let asym = (q - q.transpose()).norm();
    if asym > 1e-12 * q.norm() {
        return Err(Error::numerical(
            CTX,
            format!(
                "Q is not symmetric (|Q - Q^T|_F = {asym:.3e}, |Q|_F = {:.3e})",
                q.norm()
            ),
        ));
    }
    if a.is_empty() {
        return Ok(DMatrix::zeros(0, 0));
    }
    let schur = real_schur(a, CTX)?;
    let eig = schur.eigenvalues();
    check_separation(
        CTX,
        &eig,
        &eig,
        a.norm(),
        "the eigenvalues of A",
        "a unique solution needs lambda_i + lambda_j != 0 for every pair of eigenvalues \
         (A is marginally stable, e.g. has an integrator or an undamped mode, or is unstable \
         with eigenvalues mirrored about the imaginary axis)",
    )?;
    // T Y + Y T^T = -U^T Q U with Y = U^T X U.
    let u = &schur.q;
    let c = -(u.transpose() * q * u);
    let y = solve_quasi_triangular(&schur, &schur, &c, true, CTX)?;
    let x = u * y * u.transpose();
    finite_solution(CTX, (&x + x.transpose()) * 0.5)
}

/// The solution if it is finite: finite data can overflow in the
/// substitution (eigenvalue sums far below the data, e.g. `A = -1e-300 I`).
fn finite_solution(context: &str, x: DMatrix<f64>) -> Result<DMatrix<f64>> {
    match x.iter().find(|v| !v.is_finite()) {
        None => Ok(x),
        Some(bad) => Err(Error::numerical(
            context,
            format!(
                "the solution overflowed the range of f64 (an entry is {bad}): the eigenvalue \
                 sums are too small for the size of the data"
            ),
        )),
    }
}

/// Solves the Sylvester equation `A X + X B = C` for `X` (Bartels-Stewart on
/// the real Schur forms of `A` and `B^T`).
///
/// `A` is `m x m`, `B` is `n x n`, `C` and `X` are `m x n`. The solution is
/// unique iff no eigenvalue of `A` plus an eigenvalue of `B` is zero; a sum
/// below [`SEPARATION_TOL`]` * (|A|_F + |B|_F)` is an error naming the
/// eigenvalues.
pub fn sylvester(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    const CTX: &str = "Sylvester equation A X + X B = C";
    check_square(CTX, "A", a)?;
    check_square(CTX, "B", b)?;
    if c.shape() != (a.nrows(), b.nrows()) {
        return Err(Error::dimension(
            CTX,
            format!(
                "C is {:?}, expected ({}, {}) for A {:?} and B {:?}",
                c.shape(),
                a.nrows(),
                b.nrows(),
                a.shape(),
                b.shape()
            ),
        ));
    }
    if let Some(bad) = c.iter().find(|x| !x.is_finite()) {
        return Err(Error::numerical(
            CTX,
            format!("C has a non-finite entry ({bad})"),
        ));
    }
    if c.is_empty() {
        return Ok(DMatrix::zeros(c.nrows(), c.ncols()));
    }
    let sa = real_schur(a, CTX)?;
    let sb = real_schur(&b.transpose(), CTX)?;
    check_separation(
        CTX,
        &sa.eigenvalues(),
        &sb.eigenvalues(),
        a.norm() + b.norm(),
        "the eigenvalue of A and the eigenvalue of B",
        "a unique solution needs lambda_i(A) + mu_j(B) != 0 for every pair",
    )?;
    // A = U Ta U^T, B = V Tb^T V^T: Ta Y + Y Tb^T = U^T C V with Y = U^T X V.
    let rhs = sa.q.transpose() * c * &sb.q;
    let y = solve_quasi_triangular(&sa, &sb, &rhs, false, CTX)?;
    finite_solution(CTX, &sa.q * y * sb.q.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::test_util::{random_stable, random_transform, rng, uniform};

    /// `|A X + X A^T + Q|_F / |Q|_F`.
    fn residual(a: &DMatrix<f64>, x: &DMatrix<f64>, q: &DMatrix<f64>) -> f64 {
        (a * x + x * a.transpose() + q).norm() / q.norm()
    }

    #[test]
    fn random_stable_residual_below_1e_12() {
        let mut r = rng(7);
        for n in [5, 30, 100] {
            let a = random_stable(&mut r, n, -0.5);
            let eig = real_schur(&a, "test").unwrap().eigenvalues();
            assert!(
                eig.iter().any(|z| z.im.abs() > 1e-3),
                "n = {n}: no complex pair"
            );
            let m = uniform(&mut r, n, n);
            let q = &m * m.transpose();
            let x = lyapunov(&a, &q).unwrap();
            let res = residual(&a, &x, &q);
            assert!(res < 1e-12, "n = {n}: relative residual {res:e}");
            assert_eq!(x, x.transpose(), "n = {n}: not exactly symmetric");
        }
    }

    #[test]
    fn one_state_closed_form() {
        // a x + x a + q = 0  =>  x = q / (-2 a)
        let x = lyapunov(
            &DMatrix::from_element(1, 1, -3.0),
            &DMatrix::from_element(1, 1, 2.0),
        )
        .unwrap();
        assert!((x[(0, 0)] - 1.0 / 3.0).abs() <= 1e-16);
    }

    #[test]
    fn damped_oscillator_gramian_closed_form() {
        // xd = [[0, 1], [-k, -c]] x + [0; 1] u: controllability Gramian
        // diag(1 / (2 c k), 1 / (2 c)), with complex poles (c^2 < 4 k).
        let (k, c) = (4.0, 0.3);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k, -c]);
        let q = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let x = lyapunov(&a, &q).unwrap();
        let exact =
            DMatrix::from_row_slice(2, 2, &[1.0 / (2.0 * c * k), 0.0, 0.0, 1.0 / (2.0 * c)]);
        assert!((&x - &exact).norm() <= 1e-14 * exact.norm(), "{x}");
    }

    #[test]
    fn unstable_mirrored_and_marginal_are_errors() {
        let mut r = rng(11);
        let (t, t_inv) = random_transform(&mut r, 3);
        let q = DMatrix::identity(3, 3);
        let cases = [
            // eigenvalues 1 and -1 (unstable, mirrored about the imaginary axis)
            (
                "mirrored",
                DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, -1.0, -2.0])),
            ),
            // undamped oscillator at 2 rad/s
            (
                "undamped",
                DMatrix::from_row_slice(3, 3, &[0., 1., 0., -4., 0., 0., 0., 0., -1.]),
            ),
            // double integrator (defective eigenvalue 0)
            (
                "integrator",
                DMatrix::from_row_slice(3, 3, &[0., 1., 0., 0., 0., 0., 0., 0., -1.]),
            ),
        ];
        for (name, a) in cases {
            let hidden = &t * a * &t_inv;
            let err = lyapunov(&hidden, &q).expect_err(name).to_string();
            assert!(err.contains("no unique solution"), "{name}: {err}");
        }
    }

    #[test]
    fn unstable_without_mirrored_pair_is_solved() {
        // x = q / (-2 a) holds for a > 0 too: the solution is unique (indefinite).
        let x = lyapunov(
            &DMatrix::from_element(1, 1, 2.0),
            &DMatrix::from_element(1, 1, 1.0),
        )
        .unwrap();
        assert!((x[(0, 0)] + 0.25).abs() <= 1e-16);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let a = DMatrix::from_element(2, 2, -1.0) - DMatrix::identity(2, 2);
        let asym = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
        assert!(lyapunov(&a, &asym).is_err());
        assert!(lyapunov(&a, &DMatrix::identity(3, 3)).is_err());
        let mut nan = DMatrix::identity(2, 2);
        nan[(0, 1)] = f64::NAN;
        assert!(lyapunov(&nan, &DMatrix::identity(2, 2)).is_err());
        assert!(lyapunov(&a, &nan).is_err());
        assert_eq!(
            lyapunov(&DMatrix::zeros(0, 0), &DMatrix::zeros(0, 0))
                .unwrap()
                .shape(),
            (0, 0)
        );
    }

    #[test]
    fn sylvester_residual_on_rectangular_problem() {
        let mut r = rng(3);
        let a = random_stable(&mut r, 12, -0.2);
        let b = random_stable(&mut r, 7, -0.3);
        let c = uniform(&mut r, 12, 7);
        let x = sylvester(&a, &b, &c).unwrap();
        let res = (&a * &x + &x * &b - &c).norm() / c.norm();
        assert!(res < 1e-13, "relative residual {res:e}");
        // A and -A share all eigenvalues: A X - X A = C is singular.
        assert!(sylvester(&a, &(-&a), &uniform(&mut r, 12, 12)).is_err());
    }

    /// Finite data whose solution overflows: `A = -1e-300 I` (eigenvalue
    /// sums 2e-300, above the separation tolerance 1e-310) and `Q = 1e10 I`
    /// give `X = 5e309 I`, an error instead of `inf`; and the Schur form of
    /// hostile matrices stops at its bound, within 10 s.
    #[test]
    fn overflowing_solutions_and_hostile_matrices_are_errors() {
        let a = DMatrix::identity(3, 3) * -1e-300;
        let q = DMatrix::identity(3, 3) * 1e10;
        let e = lyapunov(&a, &q).unwrap_err().to_string();
        assert!(e.starts_with("Lyapunov equation"), "{e}");
        let e = sylvester(&a, &a, &q).unwrap_err().to_string();
        assert!(e.starts_with("Sylvester equation"), "{e}");
        // Half the value stays finite: X = 5e307 I.
        let x = lyapunov(&a, &(q * 1e-2)).unwrap();
        assert!((x[(0, 0)] - 5e307).abs() <= 1e-15 * 5e307, "{}", x[(0, 0)]);
        let wide = DMatrix::from_fn(6, 6, |i, j| {
            let e = -300.0 + 500.0 * ((7 * i + 3 * j) % 11) as f64 / 10.0;
            10f64.powf(e) * if (i + j) % 2 == 0 { 1.0 } else { -1.0 }
        });
        let r = crate::linalg::tests::within(std::time::Duration::from_secs(10), move || {
            real_schur(&wide, "the Schur test").map(|s| s.eigenvalues())
        });
        match r {
            Ok(ev) => assert!(ev.iter().all(|z| z.is_finite()), "{ev:?}"),
            Err(e) => assert!(e.to_string().starts_with("the Schur test: "), "{e}"),
        }
    }
}
