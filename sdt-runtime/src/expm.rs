//! Zero-order hold by the matrix exponential (Pade 13, scaling and squaring).

use super::{check_step, lu_solve, StateSpace, Status, CONDITION_LIMIT};

/// `c = a b` for square matrices.
fn matmul<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..N {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..N {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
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

/// `exp(m)` by scaling and squaring with the degree-13 Pade approximant
/// (Higham 2005); at most 64 squarings. The status is
/// [`Status::SINGULAR`] when the exponential is ill-conditioned or out of
/// reach: `|m_s|_1 > CONDITION_LIMIT`, `m_s` the leading `lead x lead`
/// block (`lead = N` for a plain matrix; the relative condition number
/// of `exp` is at least that norm), or `|m|_1 > 2^64 THETA13` (beyond
/// the squarings); [`Status::NOT_FINITE`] when the result is not finite.
pub fn expm<const N: usize>(m: &[[f64; N]; N], lead: usize) -> ([[f64; N]; N], Status) {
    let (mut norm, mut lead_norm) = (0.0f64, 0.0f64);
    for j in 0..N {
        let (mut s, mut s_lead) = (0.0, 0.0);
        for i in 0..N {
            s += m[i][j].abs();
            if i < lead && j < lead {
                s_lead += m[i][j].abs();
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
    let mut a = *m;
    for row in a.iter_mut() {
        for x in row.iter_mut() {
            *x *= scale;
        }
    }
    let a2 = matmul(&a, &a);
    let a4 = matmul(&a2, &a2);
    let a6 = matmul(&a4, &a2);
    let b = &PADE13;
    let mut u1 = [[0.0; N]; N];
    let mut v1 = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            u1[i][j] = b[13] * a6[i][j] + b[11] * a4[i][j] + b[9] * a2[i][j];
            v1[i][j] = b[12] * a6[i][j] + b[10] * a4[i][j] + b[8] * a2[i][j];
        }
    }
    let mut u2 = matmul(&a6, &u1);
    let mut v = matmul(&a6, &v1);
    for i in 0..N {
        for j in 0..N {
            u2[i][j] += b[7] * a6[i][j] + b[5] * a4[i][j] + b[3] * a2[i][j];
            v[i][j] += b[6] * a6[i][j] + b[4] * a4[i][j] + b[2] * a2[i][j];
        }
        u2[i][i] += b[1];
        v[i][i] += b[0];
    }
    let u = matmul(&a, &u2);
    // (V - U) R = V + U
    let mut p = [[0.0; N]; N];
    let mut q = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            p[i][j] = v[i][j] - u[i][j];
            q[i][j] = v[i][j] + u[i][j];
        }
    }
    status |= lu_solve(&mut p, &mut q);
    let mut r = q;
    for k in 0..64 {
        if k < s {
            r = matmul(&r, &r);
        }
    }
    status |= Status::finite(r.as_flattened());
    (r, status)
}

/// Zero-order hold of `ss` with step `dt`: `exp([[A, B], [0, 0]] dt)` holds
/// `Ad` and `Bd`; `c`, `d` are copied. [`Status::BAD_ARGUMENT`] (`out`
/// untouched) unless `dt` is positive and finite and `N` is `NX + NU`;
/// [`Status::SINGULAR`] if `|A dt|_1` exceeds [`CONDITION_LIMIT`] (see
/// [`expm`]); [`Status::NOT_FINITE`] if a result is not finite.
pub fn zero_order_hold<const NX: usize, const NU: usize, const NY: usize, const N: usize>(
    ss: &StateSpace<NX, NU, NY>,
    dt: f64,
    out: &mut StateSpace<NX, NU, NY>,
) -> Status {
    if N != NX + NU {
        return Status::BAD_ARGUMENT;
    }
    let bad = check_step(dt);
    if !bad.is_ok() {
        return bad;
    }
    *out = *ss;
    let mut m = [[0.0; N]; N];
    for i in 0..NX {
        for j in 0..NX {
            m[i][j] = ss.a[i][j] * dt;
        }
        for j in 0..NU {
            m[i][NX + j] = ss.b[i][j] * dt;
        }
    }
    let (e, status) = expm(&m, NX);
    for i in 0..NX {
        for j in 0..NX {
            out.a[i][j] = e[i][j];
        }
        for j in 0..NU {
            out.b[i][j] = e[i][NX + j];
        }
    }
    status | out.finite()
}
