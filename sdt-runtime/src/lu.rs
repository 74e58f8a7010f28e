//! LU factorisation with partial pivoting, solves with the factors, and the
//! 1-norm condition estimate of Hager and Higham on them: the loop solve of
//! a generated `eval` and the Pade denominator of the matrix exponential.
//!
//! Matrices are row-major slices: `a[i * n + j]` is row `i`, column `j` of
//! an `n x n` matrix, `b[i * k + j]` of an `n x k` right-hand side. The
//! const-generic functions of the crate root (`lu_factor`, `lu_solve`, ...)
//! are thin wrappers over these.

use super::{dot, Status, CONDITION_LIMIT};

/// Iterations of the condition estimator (LAPACK dlacn2's `ITMAX`).
const ESTIMATOR_ITERATIONS: usize = 5;

/// Length of the `work` slice of [`inverse_norm1_estimate`] and
/// [`lu_solve_cond`] for order `n`: three vectors.
pub const fn work_len(n: usize) -> usize {
    3 * n
}

/// `|a|_1`, the largest absolute column sum of the `n x n` matrix `a`;
/// `sums[..n]` is work space.
pub fn norm1(a: &[f64], n: usize, sums: &mut [f64]) -> f64 {
    let sums = &mut sums[..n];
    sums.fill(0.0);
    for row in a[..n * n].chunks_exact(n.max(1)) {
        for (s, x) in sums.iter_mut().zip(row) {
            *s += x.abs();
        }
    }
    sums.iter().fold(0.0, |m, &s| if s > m { s } else { m })
}

/// Exchanges rows `p` and `k` (`p != k`) of a row-major matrix of `width`
/// columns.
#[inline]
fn swap_rows(a: &mut [f64], width: usize, p: usize, k: usize) {
    let (lo, hi) = if p < k { (p, k) } else { (k, p) };
    let (top, bottom) = a.split_at_mut(hi * width);
    top[lo * width..(lo + 1) * width].swap_with_slice(&mut bottom[..width]);
}

/// `P a = L U` in place for the `n x n` matrix `a` (`L` unit lower
/// triangular below the diagonal, `U` on and above it; `piv[k]` the row
/// exchanged with row `k` at step `k`). Returns [`Status::SINGULAR`] if a
/// pivot is zero.
#[inline]
pub fn lu_factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> Status {
    let mut status = Status::OK;
    let a = &mut a[..n * n];
    for k in 0..n {
        let mut p = k;
        let mut big = a[k * n + k].abs();
        for i in k + 1..n {
            if a[i * n + k].abs() > big {
                big = a[i * n + k].abs();
                p = i;
            }
        }
        piv[k] = p;
        if p != k {
            swap_rows(a, n, p, k);
        }
        let pivot = a[k * n + k];
        if pivot == 0.0 {
            status = Status::SINGULAR;
            continue;
        }
        let inv = 1.0 / pivot;
        let (top, bottom) = a.split_at_mut((k + 1) * n);
        let row_k = &top[k * n..];
        for row_i in bottom.chunks_exact_mut(n) {
            let l = row_i[k] * inv;
            row_i[k] = l;
            if l != 0.0 {
                for (x, u) in row_i[k + 1..].iter_mut().zip(&row_k[k + 1..]) {
                    *x -= l * u;
                }
            }
        }
    }
    status
}

/// `A x = b` in place (`b`, `n x k`, becomes `x`) with the factors of
/// [`lu_factor`].
#[inline]
pub fn lu_solve_factored(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64], k: usize) {
    let b = &mut b[..n * k];
    // The exchanges first: the rows of L were exchanged with those of A.
    for r in 0..n {
        if piv[r] != r {
            swap_rows(b, k, piv[r], r);
        }
    }
    // Row after row (the factors read along their rows, contiguous): the
    // same operations in the same order as column after column.
    for i in 1..n {
        let (top, bottom) = b.split_at_mut(i * k);
        let bi = &mut bottom[..k];
        for r in 0..i {
            let l = lu[i * n + r];
            if l != 0.0 {
                for (x, y) in bi.iter_mut().zip(&top[r * k..(r + 1) * k]) {
                    *x -= l * y;
                }
            }
        }
    }
    for i in (0..n).rev() {
        let (top, bottom) = b.split_at_mut((i + 1) * k);
        let bi = &mut top[i * k..];
        for j in i + 1..n {
            let u = lu[i * n + j];
            if u != 0.0 {
                let bj = &bottom[(j - i - 1) * k..(j - i) * k];
                for (x, y) in bi.iter_mut().zip(bj) {
                    *x -= u * y;
                }
            }
        }
        let inv = 1.0 / lu[i * n + i];
        for x in bi.iter_mut() {
            *x *= inv;
        }
    }
}

/// `A x = b` in place for one right-hand side `b[..n]`, with the factors of
/// [`lu_factor`]: dot products along the rows of `L` and `U`, dense and
/// vectorised (the condition estimate's solves; [`lu_solve_factored`]
/// skips zero multipliers and vectorises along the right-hand sides).
#[inline]
pub fn lu_solve_vector(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    for k in 0..n {
        if piv[k] != k {
            b.swap(piv[k], k);
        }
    }
    for i in 1..n {
        let d = dot(&lu[i * n..i * n + i], &b[..i]);
        b[i] -= d;
    }
    for i in (0..n).rev() {
        let d = dot(&lu[i * n + i + 1..(i + 1) * n], &b[i + 1..n]);
        b[i] = (b[i] - d) / lu[i * n + i];
    }
}

/// `A^T x = b` in place for one right-hand side `b[..n]`, with the factors
/// of [`lu_factor`] (`A^T = U^T L^T P`).
#[inline]
pub fn lu_solve_transposed(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    // U^T y = b, then L^T z = y, each unknown eliminated from the others
    // along a row of the factors (contiguous).
    for j in 0..n {
        let y = b[j] / lu[j * n + j];
        b[j] = y;
        for i in j + 1..n {
            b[i] -= lu[j * n + i] * y;
        }
    }
    for j in (0..n).rev() {
        let z = b[j];
        for i in 0..j {
            b[i] -= lu[j * n + i] * z;
        }
    }
    // x = P^T z: the exchanges in reverse order.
    for i in (0..n).rev() {
        if piv[i] != i {
            b.swap(piv[i], i);
        }
    }
}

/// `A^T x = b` in place (`b`, `n x k`, becomes `x`) with the factors of
/// [`lu_factor`] (`A^T = U^T L^T P`): the transposed solves of the
/// sensitivities of a generated `eval` (the left factor
/// `[B2; D12] (I - Delta D22)^-1`), every right-hand side at once.
#[inline]
pub fn lu_solve_transposed_factored(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64], k: usize) {
    let b = &mut b[..n * k];
    // U^T y = b: unknown j is final once the rows before it are eliminated;
    // it is then eliminated from the rows after it along row j of U
    // (contiguous), as in the one-vector solve.
    for j in 0..n {
        let inv = 1.0 / lu[j * n + j];
        let (top, bottom) = b.split_at_mut((j + 1) * k);
        let bj = &mut top[j * k..];
        for x in bj.iter_mut() {
            *x *= inv;
        }
        for i in j + 1..n {
            let u = lu[j * n + i];
            if u != 0.0 {
                for (x, y) in bottom[(i - j - 1) * k..(i - j) * k]
                    .iter_mut()
                    .zip(bj.iter())
                {
                    *x -= u * y;
                }
            }
        }
    }
    // L^T z = y (unit upper triangular), from the last unknown up, along
    // row j of L.
    for j in (0..n).rev() {
        let (top, bottom) = b.split_at_mut(j * k);
        let bj = &bottom[..k];
        for i in 0..j {
            let l = lu[j * n + i];
            if l != 0.0 {
                for (x, y) in top[i * k..(i + 1) * k].iter_mut().zip(bj) {
                    *x -= l * y;
                }
            }
        }
    }
    // x = P^T z: the exchanges in reverse order.
    for i in (0..n).rev() {
        if piv[i] != i {
            swap_rows(b, k, piv[i], i);
        }
    }
}

/// `|x|_1`.
fn vector_norm1(x: &[f64]) -> f64 {
    x.iter().map(|v| v.abs()).sum()
}

/// An estimate of `|A^-1|_1` from the factors of [`lu_factor`] (Hager's
/// method as refined by Higham, LAPACK dlacn2): a lower bound, exact for
/// most matrices and rarely below a third of the truth, for a few solves
/// with `A` and `A^T` (at most `2 ESTIMATOR_ITERATIONS + 3`, `O(n^2)` each).
/// `work` holds [`work_len`]`(n)` values.
#[inline]
pub fn inverse_norm1_estimate(lu: &[f64], n: usize, piv: &[usize], work: &mut [f64]) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let (x, rest) = work[..3 * n].split_at_mut(n);
    let (sign, z) = rest.split_at_mut(n);
    let nf = n as f64;
    x.fill(1.0 / nf);
    lu_solve_vector(lu, n, piv, x);
    let mut est = vector_norm1(x);
    if n == 1 {
        return est;
    }
    // The sign vector of the last solution, and the index of the unit
    // vector to try next.
    for i in 0..n {
        sign[i] = if x[i] >= 0.0 { 1.0 } else { -1.0 };
    }
    z.copy_from_slice(sign);
    lu_solve_transposed(lu, n, piv, z);
    let mut j = argmax_abs(z);
    for _ in 0..ESTIMATOR_ITERATIONS {
        x.fill(0.0);
        x[j] = 1.0;
        lu_solve_vector(lu, n, piv, x);
        let old = est;
        let new = vector_norm1(x);
        est = if new > est { new } else { est };
        let mut repeated = true;
        for i in 0..n {
            let s = if x[i] >= 0.0 { 1.0 } else { -1.0 };
            repeated &= s == sign[i];
            sign[i] = s;
        }
        // A repeated sign vector: converged; no growth: cycling.
        if repeated || new <= old {
            break;
        }
        z.copy_from_slice(sign);
        lu_solve_transposed(lu, n, piv, z);
        let last = j;
        j = argmax_abs(z);
        if z[last].abs() == z[j].abs() {
            break;
        }
    }
    // Higham's alternative vector, against the cancellation the sign
    // vectors miss: x_i = (-1)^i (1 + i / (n - 1)), estimate 2 |A^-1 x|_1 / (3 n).
    for i in 0..n {
        let m = 1.0 + i as f64 / (nf - 1.0);
        x[i] = if i % 2 == 0 { m } else { -m };
    }
    lu_solve_vector(lu, n, piv, x);
    let alt = 2.0 * vector_norm1(x) / (3.0 * nf);
    if alt > est {
        alt
    } else {
        est
    }
}

/// The first index of the largest `|z_i|`.
fn argmax_abs(z: &[f64]) -> usize {
    let mut j = 0;
    for i in 1..z.len() {
        if z[i].abs() > z[j].abs() {
            j = i;
        }
    }
    j
}

/// Solves `a x = b` in place (`a` is `n x n`, `b` is `n x k` and becomes
/// `x`) by LU with partial pivoting; `a` is overwritten by its factors,
/// `piv[..n]` by the exchanges, `work` ([`work_len`]`(n)` values) is work
/// space. Returns the estimate of the 1-norm condition number
/// `|a|_1 |a^-1|_1` (infinite if a pivot is zero) and [`Status::SINGULAR`]
/// if a pivot is zero or the estimate exceeds [`CONDITION_LIMIT`] (the
/// results are then inaccurate or not finite), else [`Status::OK`].
#[inline]
pub fn lu_solve_cond(
    a: &mut [f64],
    n: usize,
    b: &mut [f64],
    k: usize,
    piv: &mut [usize],
    work: &mut [f64],
) -> (f64, Status) {
    let norm = norm1(a, n, work);
    let status = lu_factor(a, n, piv);
    lu_solve_factored(a, n, piv, b, k);
    if !status.is_ok() {
        return (f64::INFINITY, status);
    }
    let cond = norm * inverse_norm1_estimate(a, n, piv, work);
    // A NaN estimate (entries that are not finite) counts as ill-conditioned.
    if cond <= CONDITION_LIMIT {
        (cond, Status::OK)
    } else {
        (cond, Status::SINGULAR)
    }
}
