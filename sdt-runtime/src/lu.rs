//! LU factorisation with partial pivoting, solves with the factors, and the
//! 1-norm condition estimate of Hager and Higham on them: the loop solve of
//! a generated `eval` and the Pade denominator of the matrix exponential.

use super::{dot, Status, CONDITION_LIMIT};

/// Iterations of the condition estimator (LAPACK dlacn2's `ITMAX`).
const ESTIMATOR_ITERATIONS: usize = 5;

/// `|a|_1`, the largest absolute column sum.
pub fn norm1<const S: usize>(a: &[[f64; S]; S]) -> f64 {
    let mut sums = [0.0f64; S];
    for row in a {
        for (s, x) in sums.iter_mut().zip(row) {
            *s += x.abs();
        }
    }
    sums.iter().fold(0.0, |m, &s| if s > m { s } else { m })
}

/// `P a = L U` in place (`L` unit lower triangular below the diagonal,
/// `U` on and above it; `piv[k]` the row exchanged with row `k` at step
/// `k`). Returns [`Status::SINGULAR`] if a pivot is zero.
pub fn lu_factor<const S: usize>(a: &mut [[f64; S]; S], piv: &mut [usize; S]) -> Status {
    let mut status = Status::OK;
    for k in 0..S {
        let mut p = k;
        let mut big = a[k][k].abs();
        for i in k + 1..S {
            if a[i][k].abs() > big {
                big = a[i][k].abs();
                p = i;
            }
        }
        piv[k] = p;
        if p != k {
            a.swap(p, k);
        }
        let pivot = a[k][k];
        if pivot == 0.0 {
            status = Status::SINGULAR;
            continue;
        }
        let inv = 1.0 / pivot;
        for i in k + 1..S {
            let l = a[i][k] * inv;
            a[i][k] = l;
            if l != 0.0 {
                for j in k + 1..S {
                    a[i][j] -= l * a[k][j];
                }
            }
        }
    }
    status
}

/// `A x = b` in place (`b` becomes `x`) with the factors of [`lu_factor`].
pub fn lu_solve_factored<const S: usize, const K: usize>(
    lu: &[[f64; S]; S],
    piv: &[usize; S],
    b: &mut [[f64; K]; S],
) {
    // The exchanges first: the rows of L were exchanged with those of A.
    for k in 0..S {
        if piv[k] != k {
            b.swap(piv[k], k);
        }
    }
    // Row after row (the factors read along their rows, contiguous): the
    // same operations in the same order as column after column.
    for i in 1..S {
        for k in 0..i {
            let l = lu[i][k];
            if l != 0.0 {
                for j in 0..K {
                    b[i][j] -= l * b[k][j];
                }
            }
        }
    }
    for i in (0..S).rev() {
        for j in i + 1..S {
            let u = lu[i][j];
            if u != 0.0 {
                for c in 0..K {
                    b[i][c] -= u * b[j][c];
                }
            }
        }
        let inv = 1.0 / lu[i][i];
        for c in 0..K {
            b[i][c] *= inv;
        }
    }
}

/// `A x = b` in place for one right-hand side, with the factors of
/// [`lu_factor`]: dot products along the rows of `L` and `U`, dense and
/// vectorised (the condition estimate's solves; [`lu_solve_factored`]
/// skips zero multipliers and vectorises along the right-hand sides).
pub fn lu_solve_vector<const S: usize>(lu: &[[f64; S]; S], piv: &[usize; S], b: &mut [f64; S]) {
    for k in 0..S {
        if piv[k] != k {
            b.swap(piv[k], k);
        }
    }
    for i in 1..S {
        let d = dot(&lu[i][..i], &b[..i]);
        b[i] -= d;
    }
    for i in (0..S).rev() {
        let d = dot(&lu[i][i + 1..], &b[i + 1..]);
        b[i] = (b[i] - d) / lu[i][i];
    }
}

/// `A^T x = b` in place for one right-hand side, with the factors of
/// [`lu_factor`] (`A^T = U^T L^T P`).
pub fn lu_solve_transposed<const S: usize>(lu: &[[f64; S]; S], piv: &[usize; S], b: &mut [f64; S]) {
    // U^T y = b, then L^T z = y, each unknown eliminated from the others
    // along a row of the factors (contiguous).
    for j in 0..S {
        let y = b[j] / lu[j][j];
        b[j] = y;
        for i in j + 1..S {
            b[i] -= lu[j][i] * y;
        }
    }
    for j in (0..S).rev() {
        let z = b[j];
        for i in 0..j {
            b[i] -= lu[j][i] * z;
        }
    }
    // x = P^T z: the exchanges in reverse order.
    for i in (0..S).rev() {
        if piv[i] != i {
            b.swap(piv[i], i);
        }
    }
}

/// `|x|_1`.
fn vector_norm1<const S: usize>(x: &[f64; S]) -> f64 {
    x.iter().map(|v| v.abs()).sum()
}

/// An estimate of `|A^-1|_1` from the factors of [`lu_factor`] (Hager's
/// method as refined by Higham, LAPACK dlacn2): a lower bound, exact for
/// most matrices and rarely below a third of the truth, for a few solves
/// with `A` and `A^T` (at most `2 ESTIMATOR_ITERATIONS + 3`, `O(S^2)` each).
pub fn inverse_norm1_estimate<const S: usize>(lu: &[[f64; S]; S], piv: &[usize; S]) -> f64 {
    if S == 0 {
        return 0.0;
    }
    let n = S as f64;
    let mut x = [1.0 / n; S];
    lu_solve_vector(lu, piv, &mut x);
    let mut est = vector_norm1(&x);
    if S == 1 {
        return est;
    }
    // The sign vector of the last solution, and the index of the unit
    // vector to try next.
    let mut sign = [0.0f64; S];
    for i in 0..S {
        sign[i] = if x[i] >= 0.0 { 1.0 } else { -1.0 };
    }
    let mut z = sign;
    lu_solve_transposed(lu, piv, &mut z);
    let mut j = argmax_abs(&z);
    for _ in 0..ESTIMATOR_ITERATIONS {
        x = [0.0; S];
        x[j] = 1.0;
        lu_solve_vector(lu, piv, &mut x);
        let old = est;
        let new = vector_norm1(&x);
        est = if new > est { new } else { est };
        let mut repeated = true;
        for i in 0..S {
            let s = if x[i] >= 0.0 { 1.0 } else { -1.0 };
            repeated &= s == sign[i];
            sign[i] = s;
        }
        // A repeated sign vector: converged; no growth: cycling.
        if repeated || new <= old {
            break;
        }
        z = sign;
        lu_solve_transposed(lu, piv, &mut z);
        let last = j;
        j = argmax_abs(&z);
        if z[last].abs() == z[j].abs() {
            break;
        }
    }
    // Higham's alternative vector, against the cancellation the sign
    // vectors miss: x_i = (-1)^i (1 + i / (n - 1)), estimate 2 |A^-1 x|_1 / (3 n).
    for i in 0..S {
        let m = 1.0 + i as f64 / (n - 1.0);
        x[i] = if i % 2 == 0 { m } else { -m };
    }
    lu_solve_vector(lu, piv, &mut x);
    let alt = 2.0 * vector_norm1(&x) / (3.0 * n);
    if alt > est {
        alt
    } else {
        est
    }
}

/// The first index of the largest `|z_i|`.
fn argmax_abs<const S: usize>(z: &[f64; S]) -> usize {
    let mut j = 0;
    for i in 1..S {
        if z[i].abs() > z[j].abs() {
            j = i;
        }
    }
    j
}

/// Solves `a x = b` in place (`b` becomes `x`) by LU with partial
/// pivoting; `a` is overwritten by its factors. Returns the estimate of
/// the 1-norm condition number `|a|_1 |a^-1|_1` (infinite if a pivot is
/// zero) and [`Status::SINGULAR`] if a pivot is zero or the estimate
/// exceeds [`CONDITION_LIMIT`] (the results are then inaccurate or not
/// finite), else [`Status::OK`].
pub fn lu_solve_cond<const S: usize, const K: usize>(
    a: &mut [[f64; S]; S],
    b: &mut [[f64; K]; S],
) -> (f64, Status) {
    let norm = norm1(a);
    let mut piv = [0usize; S];
    let status = lu_factor(a, &mut piv);
    lu_solve_factored(a, &piv, b);
    if !status.is_ok() {
        return (f64::INFINITY, status);
    }
    let cond = norm * inverse_norm1_estimate(a, &piv);
    // A NaN estimate (entries that are not finite) counts as ill-conditioned.
    if cond <= CONDITION_LIMIT {
        (cond, Status::OK)
    } else {
        (cond, Status::SINGULAR)
    }
}

/// [`lu_solve_cond`] without the estimate: the status alone.
pub fn lu_solve<const S: usize, const K: usize>(
    a: &mut [[f64; S]; S],
    b: &mut [[f64; K]; S],
) -> Status {
    lu_solve_cond(a, b).1
}
