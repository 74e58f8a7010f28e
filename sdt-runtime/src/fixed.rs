//! The const-generic kernels the generated code calls: thin wrappers that
//! lend fixed-size arrays (and stack work space) to the slice kernels of
//! [`lu`](crate::lu) and [`expm`](crate::expm::expm).

use super::{check_step, expm as ex, lu, FixedStateSpace, Status};

/// `|a|_1`, the largest absolute column sum.
pub fn norm1<const S: usize>(a: &[[f64; S]; S]) -> f64 {
    let mut sums = [0.0f64; S];
    lu::norm1(a.as_flattened(), S, &mut sums)
}

/// `P a = L U` in place (`L` unit lower triangular below the diagonal,
/// `U` on and above it; `piv[k]` the row exchanged with row `k` at step
/// `k`). Returns [`Status::SINGULAR`] if a pivot is zero.
pub fn lu_factor<const S: usize>(a: &mut [[f64; S]; S], piv: &mut [usize; S]) -> Status {
    lu::lu_factor(a.as_flattened_mut(), S, piv)
}

/// `A x = b` in place (`b` becomes `x`) with the factors of [`lu_factor`].
pub fn lu_solve_factored<const S: usize, const K: usize>(
    lu: &[[f64; S]; S],
    piv: &[usize; S],
    b: &mut [[f64; K]; S],
) {
    lu::lu_solve_factored(lu.as_flattened(), S, piv, b.as_flattened_mut(), K)
}

/// `A x = b` in place for one right-hand side, with the factors of
/// [`lu_factor`] (dense dot products along the rows of the factors).
pub fn lu_solve_vector<const S: usize>(lu: &[[f64; S]; S], piv: &[usize; S], b: &mut [f64; S]) {
    lu::lu_solve_vector(lu.as_flattened(), S, piv, b)
}

/// `A^T x = b` in place for one right-hand side, with the factors of
/// [`lu_factor`] (`A^T = U^T L^T P`).
pub fn lu_solve_transposed<const S: usize>(lu: &[[f64; S]; S], piv: &[usize; S], b: &mut [f64; S]) {
    lu::lu_solve_transposed(lu.as_flattened(), S, piv, b)
}

/// `A^T x = b` in place (`b` becomes `x`) with the factors of
/// [`lu_factor`], every right-hand side at once.
pub fn lu_solve_transposed_factored<const S: usize, const K: usize>(
    lu: &[[f64; S]; S],
    piv: &[usize; S],
    b: &mut [[f64; K]; S],
) {
    lu::lu_solve_transposed_factored(lu.as_flattened(), S, piv, b.as_flattened_mut(), K)
}

/// An estimate of `|A^-1|_1` from the factors of [`lu_factor`] (Hager and
/// Higham, LAPACK dlacn2; see [`lu::inverse_norm1_estimate`]).
pub fn inverse_norm1_estimate<const S: usize>(lu: &[[f64; S]; S], piv: &[usize; S]) -> f64 {
    let mut work = [[0.0f64; S]; 3];
    lu::inverse_norm1_estimate(lu.as_flattened(), S, piv, work.as_flattened_mut())
}

/// Solves `a x = b` in place (`b` becomes `x`) by LU with partial
/// pivoting; `a` is overwritten by its factors. Returns the estimate of
/// the 1-norm condition number `|a|_1 |a^-1|_1` (infinite if a pivot is
/// zero) and [`Status::SINGULAR`] if a pivot is zero or the estimate
/// exceeds [`CONDITION_LIMIT`](crate::CONDITION_LIMIT) (the results are
/// then inaccurate or not finite), else [`Status::OK`].
pub fn lu_solve_cond<const S: usize, const K: usize>(
    a: &mut [[f64; S]; S],
    b: &mut [[f64; K]; S],
) -> (f64, Status) {
    let mut piv = [0usize; S];
    lu_solve_cond_pivots(a, b, &mut piv)
}

/// [`lu_solve_cond`] with the row exchanges kept in `piv` (the factors
/// stay in `a`): a caller that solves again with the same matrix (its
/// transpose, for the sensitivities) uses them with
/// [`lu_solve_factored`] or [`lu_solve_transposed_factored`].
pub fn lu_solve_cond_pivots<const S: usize, const K: usize>(
    a: &mut [[f64; S]; S],
    b: &mut [[f64; K]; S],
    piv: &mut [usize; S],
) -> (f64, Status) {
    let mut work = [[0.0f64; S]; 3];
    lu::lu_solve_cond(
        a.as_flattened_mut(),
        S,
        b.as_flattened_mut(),
        K,
        piv,
        work.as_flattened_mut(),
    )
}

/// [`lu_solve_cond_pivots`] without the estimate: the status alone (the
/// factors in `a`, the exchanges in `piv`).
pub fn lu_solve_pivots<const S: usize, const K: usize>(
    a: &mut [[f64; S]; S],
    b: &mut [[f64; K]; S],
    piv: &mut [usize; S],
) -> Status {
    lu_solve_cond_pivots(a, b, piv).1
}

/// [`lu_solve_cond`] without the estimate: the status alone.
pub fn lu_solve<const S: usize, const K: usize>(
    a: &mut [[f64; S]; S],
    b: &mut [[f64; K]; S],
) -> Status {
    lu_solve_cond(a, b).1
}

/// `exp(m)` by scaling and squaring with the degree-13 Pade approximant
/// (see [`expm::expm`](crate::expm::expm) for `lead` and the status).
pub fn expm<const N: usize>(m: &[[f64; N]; N], lead: usize) -> ([[f64; N]; N], Status) {
    let mut out = [[0.0f64; N]; N];
    let mut work = [[[0.0f64; N]; N]; 8];
    let mut lu_work = [[0.0f64; N]; 3];
    let mut piv = [0usize; N];
    let status = ex::expm(
        m.as_flattened(),
        N,
        lead,
        out.as_flattened_mut(),
        work.as_flattened_mut().as_flattened_mut(),
        lu_work.as_flattened_mut(),
        &mut piv,
    );
    (out, status)
}

/// Zero-order hold of `ss` with step `dt` (s): `exp([[A, B], [0, 0]] dt)`
/// holds `Ad` and `Bd`; `c`, `d` are copied. [`Status::BAD_ARGUMENT`]
/// (`out` untouched) unless `dt` is positive and finite and `N` is
/// `NX + NU`; [`Status::SINGULAR`] if `|A dt|_1` exceeds
/// [`CONDITION_LIMIT`](crate::CONDITION_LIMIT) (see [`expm`]);
/// [`Status::NOT_FINITE`] if a result is not finite.
pub fn zero_order_hold<const NX: usize, const NU: usize, const NY: usize, const N: usize>(
    ss: &FixedStateSpace<NX, NU, NY>,
    dt: f64,
    out: &mut FixedStateSpace<NX, NU, NY>,
) -> Status {
    if N != NX + NU {
        return Status::BAD_ARGUMENT;
    }
    let bad = check_step(dt);
    if !bad.is_ok() {
        return bad;
    }
    *out = *ss;
    let mut m = [[0.0f64; N]; N];
    let mut e = [[0.0f64; N]; N];
    let mut work = [[[0.0f64; N]; N]; 8];
    let mut lu_work = [[0.0f64; N]; 3];
    let mut piv = [0usize; N];
    let status = ex::zero_order_hold(
        ss.a.as_flattened(),
        ss.b.as_flattened(),
        NX,
        NU,
        dt,
        out.a.as_flattened_mut(),
        out.b.as_flattened_mut(),
        m.as_flattened_mut(),
        e.as_flattened_mut(),
        work.as_flattened_mut().as_flattened_mut(),
        lu_work.as_flattened_mut(),
        &mut piv,
    );
    status | out.finite()
}
