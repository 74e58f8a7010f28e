//! Zero-order hold by the matrix exponential (Pade 13, scaling and squaring),
//! on row-major slices with caller-provided work space; the const-generic
//! [`expm`](crate::expm) and [`zero_order_hold`](crate::zero_order_hold) of
//! the crate root are thin wrappers over these.

use super::{check_step, lu, Status, CONDITION_LIMIT};

/// Length of the `work` slice of [`expm`] for order `n`: eight `n x n`
/// matrices (its `lu_work` holds [`lu::work_len`]`(n)` values).
pub const fn work_len(n: usize) -> usize {
    8 * n * n
}

/// `c = a b` for square matrices of order `n`.
#[inline]
fn matmul(a: &[f64], b: &[f64], c: &mut [f64], n: usize) {
    c[..n * n].fill(0.0);
    for i in 0..n {
        for k in 0..n {
            let aik = a[i * n + k];
            if aik != 0.0 {
                let ci = &mut c[i * n..(i + 1) * n];
                for (x, y) in ci.iter_mut().zip(&b[k * n..(k + 1) * n]) {
                    *x += aik * y;
                }
            }
        }
    }
}

/// Pade-13 coefficients (Higham 2005).
const PADE13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// Largest 1-norm that the degree-13 Pade approximant takes without loss
/// (Higham 2005).
const THETA13: f64 = 5.371920351148152;

/// `out = exp(m)` for the `n x n` matrix `m` by scaling and squaring with
/// the degree-13 Pade approximant (Higham 2005); at most 64 squarings.
/// `work` holds [`work_len`]`(n)` values, `lu_work` [`lu::work_len`]`(n)`,
/// `piv` `n`. The status is
/// [`Status::SINGULAR`] when the exponential is ill-conditioned or out of
/// reach: `|m_s|_1 > CONDITION_LIMIT`, `m_s` the leading `lead x lead`
/// block (`lead = n` for a plain matrix; the relative condition number
/// of `exp` is at least that norm), or `|m|_1 > 2^64 THETA13` (beyond
/// the squarings); [`Status::NOT_FINITE`] when the result is not finite.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn expm(
    m: &[f64],
    n: usize,
    lead: usize,
    out: &mut [f64],
    work: &mut [f64],
    lu_work: &mut [f64],
    piv: &mut [usize],
) -> Status {
    let nn = n * n;
    let (a, rest) = work[..8 * nn].split_at_mut(nn);
    let (a2, rest) = rest.split_at_mut(nn);
    let (a4, rest) = rest.split_at_mut(nn);
    let (a6, rest) = rest.split_at_mut(nn);
    let (u1, rest) = rest.split_at_mut(nn);
    let (v1, rest) = rest.split_at_mut(nn);
    let (u2, v) = rest.split_at_mut(nn);
    let (mut norm, mut lead_norm) = (0.0f64, 0.0f64);
    for j in 0..n {
        let (mut s, mut s_lead) = (0.0, 0.0);
        for i in 0..n {
            s += m[i * n + j].abs();
            if i < lead && j < lead {
                s_lead += m[i * n + j].abs();
            }
        }
        norm = norm.max(s);
        lead_norm = lead_norm.max(s_lead);
    }
    let mut status = Status::OK;
    if lead_norm > CONDITION_LIMIT {
        status |= Status::SINGULAR;
    }
    let mut s = 0u32;
    let mut scale = 1.0f64;
    for _ in 0..64 {
        if norm * scale > THETA13 {
            scale *= 0.5;
            s += 1;
        }
    }
    if norm * scale > THETA13 {
        status |= Status::SINGULAR;
    }
    for (x, y) in a.iter_mut().zip(&m[..nn]) {
        *x = y * scale;
    }
    matmul(a, a, a2, n);
    matmul(a2, a2, a4, n);
    matmul(a4, a2, a6, n);
    let b = &PADE13;
    for e in 0..nn {
        u1[e] = b[13] * a6[e] + b[11] * a4[e] + b[9] * a2[e];
        v1[e] = b[12] * a6[e] + b[10] * a4[e] + b[8] * a2[e];
    }
    matmul(a6, u1, u2, n);
    matmul(a6, v1, v, n);
    for i in 0..n {
        for j in 0..n {
            let e = i * n + j;
            u2[e] += b[7] * a6[e] + b[5] * a4[e] + b[3] * a2[e];
            v[e] += b[6] * a6[e] + b[4] * a4[e] + b[2] * a2[e];
        }
        u2[i * n + i] += b[1];
        v[i * n + i] += b[0];
    }
    // U = A U2 into u1; (V - U) R = V + U with V - U into v1, V + U into u2.
    let u = u1;
    matmul(a, u2, u, n);
    let (p, q) = (v1, u2);
    for e in 0..nn {
        p[e] = v[e] - u[e];
        q[e] = v[e] + u[e];
    }
    status |= lu::lu_solve_cond(p, n, q, n, piv, lu_work).1;
    // Squarings, alternating between q and a2.
    let (mut r, mut spare) = (q, a2);
    for k in 0..64 {
        if k < s {
            matmul(r, r, spare, n);
            core::mem::swap(&mut r, &mut spare);
        }
    }
    out[..nn].copy_from_slice(r);
    status |= Status::finite(&out[..nn]);
    status
}

/// Zero-order hold of `(a, b)` (`nx x nx` and `nx x nu`, row-major) with
/// step `dt` (s): `exp([[A, B], [0, 0]] dt)` holds `Ad` and `Bd`, written
/// into `ad` and `bd`. `m` and `e` hold `(nx + nu)^2` values each, `work`,
/// `lu_work` and `piv` those of [`expm`] for order `nx + nu`. [`Status::BAD_ARGUMENT`] (`ad`,
/// `bd` untouched) unless `dt` is positive and finite; [`Status::SINGULAR`]
/// if `|A dt|_1` exceeds [`CONDITION_LIMIT`] (see [`expm`]);
/// [`Status::NOT_FINITE`] if a result is not finite.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn zero_order_hold(
    a: &[f64],
    b: &[f64],
    nx: usize,
    nu: usize,
    dt: f64,
    ad: &mut [f64],
    bd: &mut [f64],
    m: &mut [f64],
    e: &mut [f64],
    work: &mut [f64],
    lu_work: &mut [f64],
    piv: &mut [usize],
) -> Status {
    let bad = check_step(dt);
    if !bad.is_ok() {
        return bad;
    }
    let n = nx + nu;
    let m = &mut m[..n * n];
    m.fill(0.0);
    for i in 0..nx {
        for j in 0..nx {
            m[i * n + j] = a[i * nx + j] * dt;
        }
        for j in 0..nu {
            m[i * n + nx + j] = b[i * nu + j] * dt;
        }
    }
    let status = expm(m, n, nx, e, work, lu_work, piv);
    for i in 0..nx {
        for j in 0..nx {
            ad[i * nx + j] = e[i * n + j];
        }
        for j in 0..nu {
            bd[i * nu + j] = e[i * n + nx + j];
        }
    }
    status | Status::finite(&ad[..nx * nx]) | Status::finite(&bd[..nx * nu])
}
