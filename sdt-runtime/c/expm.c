/* Zero-order hold by the matrix exponential (sdt-runtime/src/expm.rs;
   Pade 13, scaling and squaring). */
#include "sdt_runtime.h"

/* Largest 1-norm that the degree-13 Pade approximant takes without loss
   (Higham 2005). */
#define SDT_EXPM_THETA13 5.371920351148152

/* c = a b for n x n matrices (c distinct from a and b). */
static void sdt_expm_matmul(const double *restrict a, const double *restrict b, double *restrict c, int n)
{
    int i, j, k;
    for (i = 0; i < n * n; ++i) {
        c[i] = 0.0;
    }
    for (i = 0; i < n; ++i) {
        for (k = 0; k < n; ++k) {
            const double aik = a[i * n + k];
            if (aik != 0.0) {
                for (j = 0; j < n; ++j) {
                    c[i * n + j] += aik * b[k * n + j];
                }
            }
        }
    }
}

/* r = exp(m) (n x n) by scaling and squaring with the degree-13 Pade
   approximant (Higham 2005); at most 64 squarings. The status is
   SDT_SINGULAR when the exponential is ill-conditioned or out of reach:
   |m_s|_1 > SDT_CONDITION_LIMIT, m_s the leading lead x lead block
   (lead = n for a plain matrix; the relative condition number of exp is
   at least that norm), or |m|_1 > 2^64 THETA13 (beyond the squarings);
   SDT_NOT_FINITE when the result is not finite. r may be m (m is read
   before r is written). work: SDT_EXPM_WORK(n) doubles, iwork: n ints. */
SDT_KERNEL int sdt_expm(const double *m, int n, int lead, double *r, double *work, int *iwork)
{
    /* Pade-13 coefficients (Higham 2005). */
    static const double pade13[14] = {
        64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
        1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
        33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0};
    const double *b = pade13;
    const int nn = n * n;
    double *a = work, *a2 = a + nn, *a4 = a2 + nn, *a6 = a4 + nn;
    double *u1 = a6 + nn, *v1 = u1 + nn, *u2 = v1 + nn, *v = u2 + nn;
    double *lu_work = v + nn;
    double norm = 0.0, lead_norm = 0.0, scale = 1.0;
    int status = SDT_OK, s = 0, i, j, k;
    for (j = 0; j < n; ++j) {
        double sum = 0.0, sum_lead = 0.0;
        for (i = 0; i < n; ++i) {
            sum += fabs(m[i * n + j]);
            if (i < lead && j < lead) {
                sum_lead += fabs(m[i * n + j]);
            }
        }
        norm = fmax(norm, sum);
        lead_norm = fmax(lead_norm, sum_lead);
    }
    if (lead_norm > SDT_CONDITION_LIMIT) {
        status |= SDT_SINGULAR;
    }
    for (k = 0; k < 64; ++k) {
        if (norm * scale > SDT_EXPM_THETA13) {
            scale *= 0.5;
            s += 1;
        }
    }
    if (norm * scale > SDT_EXPM_THETA13) {
        status |= SDT_SINGULAR;
    }
    for (i = 0; i < nn; ++i) {
        a[i] = m[i] * scale;
    }
    sdt_expm_matmul(a, a, a2, n);
    sdt_expm_matmul(a2, a2, a4, n);
    sdt_expm_matmul(a4, a2, a6, n);
    for (i = 0; i < nn; ++i) {
        u1[i] = b[13] * a6[i] + b[11] * a4[i] + b[9] * a2[i];
        v1[i] = b[12] * a6[i] + b[10] * a4[i] + b[8] * a2[i];
    }
    sdt_expm_matmul(a6, u1, u2, n);
    sdt_expm_matmul(a6, v1, v, n);
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            u2[i * n + j] += b[7] * a6[i * n + j] + b[5] * a4[i * n + j] + b[3] * a2[i * n + j];
            v[i * n + j] += b[6] * a6[i * n + j] + b[4] * a4[i * n + j] + b[2] * a2[i * n + j];
        }
        u2[i * n + i] += b[1];
        v[i * n + i] += b[0];
    }
    /* u = a u2 into u1; (V - U) R = V + U with p = V - U in a2 and
       q = V + U in r, which becomes R. */
    sdt_expm_matmul(a, u2, u1, n);
    for (i = 0; i < nn; ++i) {
        a2[i] = v[i] - u1[i];
        r[i] = v[i] + u1[i];
    }
    status |= sdt_lu_solve(a2, n, r, n, iwork, lu_work);
    for (k = 0; k < 64; ++k) {
        if (k < s) {
            sdt_expm_matmul(r, r, a6, n);
            for (i = 0; i < nn; ++i) {
                r[i] = a6[i];
            }
        }
    }
    return status | sdt_status_finite(r, nn);
}

/* Zero-order hold of (a, b) (nx x nx, nx x nu) with step dt (s):
   exp([[A, B], [0, 0]] dt) holds Ad and Bd, written to ad and bd (which
   may be a and b). SDT_BAD_ARGUMENT (nothing written) unless dt is
   positive and finite; SDT_SINGULAR if |A dt|_1 exceeds
   SDT_CONDITION_LIMIT (see sdt_expm); SDT_NOT_FINITE if a result is not
   finite. work: SDT_ZERO_ORDER_HOLD_WORK(nx, nu) doubles, iwork: nx + nu
   ints. */
SDT_KERNEL int sdt_zero_order_hold(const double *a, const double *b, int nx, int nu, double dt, double *ad, double *bd, double *work, int *iwork)
{
    const int n = nx + nu;
    /* [[A, B], [0, 0]] dt, then its exponential in its place. */
    double *m = work;
    int status, i, j;
    const int bad = sdt_check_step(dt);
    if (bad != SDT_OK) {
        return bad;
    }
    for (i = 0; i < n * n; ++i) {
        m[i] = 0.0;
    }
    for (i = 0; i < nx; ++i) {
        for (j = 0; j < nx; ++j) {
            m[i * n + j] = a[i * nx + j] * dt;
        }
        for (j = 0; j < nu; ++j) {
            m[i * n + nx + j] = b[i * nu + j] * dt;
        }
    }
    status = sdt_expm(m, n, nx, m, m + n * n, iwork);
    for (i = 0; i < nx; ++i) {
        for (j = 0; j < nx; ++j) {
            ad[i * nx + j] = m[i * n + j];
        }
        for (j = 0; j < nu; ++j) {
            bd[i * nu + j] = m[i * n + nx + j];
        }
    }
    return status | sdt_status_finite(ad, nx * nx) | sdt_status_finite(bd, nx * nu);
}
