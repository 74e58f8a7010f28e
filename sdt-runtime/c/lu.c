/* LU factorisation with partial pivoting, solves with the factors, and the
   1-norm condition estimate of Hager and Higham on them
   (sdt-runtime/src/lu.rs): the loop solve of a generated eval and the Pade
   denominator of the matrix exponential. a is n x n, b n x k, row-major. */
#include "sdt_runtime.h"

/* |a|_1, the largest absolute column sum (each column summed top down, as
   the Rust runtime's row-by-row accumulation does). */
SDT_KERNEL double sdt_lu_norm1(const double *a, int n)
{
    double norm = 0.0;
    int i, j;
    for (j = 0; j < n; ++j) {
        double s = 0.0;
        for (i = 0; i < n; ++i) {
            s += fabs(a[i * n + j]);
        }
        if (s > norm) {
            norm = s;
        }
    }
    return norm;
}

/* P a = L U in place (L unit lower triangular below the diagonal, U on and
   above it; piv[k] the row exchanged with row k at step k). Returns
   SDT_SINGULAR if a pivot is zero. */
SDT_KERNEL int sdt_lu_factor(double *a, int n, int *piv)
{
    int status = SDT_OK;
    int i, j, k;
    for (k = 0; k < n; ++k) {
        int p = k;
        double big = fabs(a[k * n + k]);
        double pivot, inv;
        for (i = k + 1; i < n; ++i) {
            if (fabs(a[i * n + k]) > big) {
                big = fabs(a[i * n + k]);
                p = i;
            }
        }
        piv[k] = p;
        if (p != k) {
            for (j = 0; j < n; ++j) {
                double x = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = x;
            }
        }
        pivot = a[k * n + k];
        if (pivot == 0.0) {
            status = SDT_SINGULAR;
            continue;
        }
        inv = 1.0 / pivot;
        for (i = k + 1; i < n; ++i) {
            double l = a[i * n + k] * inv;
            a[i * n + k] = l;
            if (l != 0.0) {
                for (j = k + 1; j < n; ++j) {
                    a[i * n + j] -= l * a[k * n + j];
                }
            }
        }
    }
    return status;
}

/* A x = b in place (b, n x k, becomes x) with the factors of sdt_lu_factor. */
SDT_KERNEL void sdt_lu_solve_factored(const double *lu, const int *piv, int n, double *b, int k)
{
    int i, j, m, c;
    /* The exchanges first: the rows of L were exchanged with those of A. */
    for (m = 0; m < n; ++m) {
        if (piv[m] != m) {
            for (j = 0; j < k; ++j) {
                double x = b[m * k + j];
                b[m * k + j] = b[piv[m] * k + j];
                b[piv[m] * k + j] = x;
            }
        }
    }
    /* Row after row (the factors read along their rows, contiguous): the
       same operations in the same order as column after column. */
    for (i = 1; i < n; ++i) {
        for (m = 0; m < i; ++m) {
            double l = lu[i * n + m];
            if (l != 0.0) {
                for (j = 0; j < k; ++j) {
                    b[i * k + j] -= l * b[m * k + j];
                }
            }
        }
    }
    for (i = n - 1; i >= 0; --i) {
        double inv;
        for (j = i + 1; j < n; ++j) {
            double u = lu[i * n + j];
            if (u != 0.0) {
                for (c = 0; c < k; ++c) {
                    b[i * k + c] -= u * b[j * k + c];
                }
            }
        }
        inv = 1.0 / lu[i * n + i];
        for (c = 0; c < k; ++c) {
            b[i * k + c] *= inv;
        }
    }
}

/* A x = b in place for one right-hand side b (n entries), with the factors
   of sdt_lu_factor: dot products along the rows of L and U, dense and
   vectorised (the condition estimate's solves). */
SDT_KERNEL void sdt_lu_solve_vector(const double *lu, const int *piv, int n, double *b)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (piv[i] != i) {
            double x = b[i];
            b[i] = b[piv[i]];
            b[piv[i]] = x;
        }
    }
    for (i = 1; i < n; ++i) {
        double d = sdt_dot(&lu[i * n], b, i);
        b[i] -= d;
    }
    for (i = n - 1; i >= 0; --i) {
        double d = sdt_dot(&lu[i * n + i + 1], &b[i + 1], n - 1 - i);
        b[i] = (b[i] - d) / lu[i * n + i];
    }
}

/* A^T x = b in place for one right-hand side, with the factors of
   sdt_lu_factor (A^T = U^T L^T P). */
SDT_KERNEL void sdt_lu_solve_transposed(const double *lu, const int *piv, int n, double *b)
{
    int i, j;
    /* U^T y = b, then L^T z = y, each unknown eliminated from the others
       along a row of the factors (contiguous). */
    for (j = 0; j < n; ++j) {
        const double y = b[j] / lu[j * n + j];
        b[j] = y;
        for (i = j + 1; i < n; ++i) {
            b[i] -= lu[j * n + i] * y;
        }
    }
    for (j = n - 1; j >= 0; --j) {
        const double z = b[j];
        for (i = 0; i < j; ++i) {
            b[i] -= lu[j * n + i] * z;
        }
    }
    /* x = P^T z: the exchanges in reverse order. */
    for (i = n - 1; i >= 0; --i) {
        if (piv[i] != i) {
            double x = b[i];
            b[i] = b[piv[i]];
            b[piv[i]] = x;
        }
    }
}

/* A^T x = b in place (b, n x k, becomes x) with the factors of
   sdt_lu_factor (A^T = U^T L^T P): the transposed solves of the
   sensitivities of a generated eval, every right-hand side at once. */
SDT_KERNEL void sdt_lu_solve_transposed_factored(const double *lu, const int *piv, int n, double *b, int k)
{
    int i, j, c;
    /* U^T y = b: unknown j is final once the rows before it are
       eliminated; it is then eliminated from the rows after it along row j
       of U (contiguous), as in the one-vector solve. */
    for (j = 0; j < n; ++j) {
        const double inv = 1.0 / lu[j * n + j];
        for (c = 0; c < k; ++c) {
            b[j * k + c] *= inv;
        }
        for (i = j + 1; i < n; ++i) {
            const double u = lu[j * n + i];
            if (u != 0.0) {
                for (c = 0; c < k; ++c) {
                    b[i * k + c] -= u * b[j * k + c];
                }
            }
        }
    }
    /* L^T z = y (unit upper triangular), from the last unknown up, along
       row j of L. */
    for (j = n - 1; j >= 0; --j) {
        for (i = 0; i < j; ++i) {
            const double l = lu[j * n + i];
            if (l != 0.0) {
                for (c = 0; c < k; ++c) {
                    b[i * k + c] -= l * b[j * k + c];
                }
            }
        }
    }
    /* x = P^T z: the exchanges in reverse order. */
    for (i = n - 1; i >= 0; --i) {
        if (piv[i] != i) {
            for (c = 0; c < k; ++c) {
                double x = b[i * k + c];
                b[i * k + c] = b[piv[i] * k + c];
                b[piv[i] * k + c] = x;
            }
        }
    }
}

/* |x|_1. */
static double sdt_lu_vector_norm1(const double *x, int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; ++i) {
        s += fabs(x[i]);
    }
    return s;
}

/* The first index of the largest |z_i|. */
static int sdt_lu_argmax_abs(const double *z, int n)
{
    int i, j = 0;
    for (i = 1; i < n; ++i) {
        if (fabs(z[i]) > fabs(z[j])) {
            j = i;
        }
    }
    return j;
}

/* An estimate of |A^-1|_1 from the factors of sdt_lu_factor (Hager's
   method as refined by Higham, LAPACK dlacn2): a lower bound, exact for
   most matrices and rarely below a third of the truth, for at most 13
   solves with A and A^T. work: SDT_LU_WORK(n) doubles. */
SDT_KERNEL double sdt_lu_inverse_norm1_estimate(const double *lu, const int *piv, int n, double *work)
{
    /* Iterations of the estimator (LAPACK dlacn2's ITMAX). */
    const int iterations = 5;
    double *x = work, *sign = work + n, *z = work + 2 * n;
    double nf, est, alt;
    int i, iter, j, last;
    if (n == 0) {
        return 0.0;
    }
    nf = (double)n;
    for (i = 0; i < n; ++i) {
        x[i] = 1.0 / nf;
    }
    sdt_lu_solve_vector(lu, piv, n, x);
    est = sdt_lu_vector_norm1(x, n);
    if (n == 1) {
        return est;
    }
    /* The sign vector of the last solution, and the index of the unit
       vector to try next. */
    for (i = 0; i < n; ++i) {
        sign[i] = x[i] >= 0.0 ? 1.0 : -1.0;
        z[i] = sign[i];
    }
    sdt_lu_solve_transposed(lu, piv, n, z);
    j = sdt_lu_argmax_abs(z, n);
    for (iter = 0; iter < iterations; ++iter) {
        double old, new_est;
        int repeated = 1;
        for (i = 0; i < n; ++i) {
            x[i] = 0.0;
        }
        x[j] = 1.0;
        sdt_lu_solve_vector(lu, piv, n, x);
        old = est;
        new_est = sdt_lu_vector_norm1(x, n);
        est = new_est > est ? new_est : est;
        for (i = 0; i < n; ++i) {
            double s = x[i] >= 0.0 ? 1.0 : -1.0;
            repeated &= s == sign[i];
            sign[i] = s;
        }
        /* A repeated sign vector: converged; no growth: cycling. */
        if (repeated || new_est <= old) {
            break;
        }
        for (i = 0; i < n; ++i) {
            z[i] = sign[i];
        }
        sdt_lu_solve_transposed(lu, piv, n, z);
        last = j;
        j = sdt_lu_argmax_abs(z, n);
        if (fabs(z[last]) == fabs(z[j])) {
            break;
        }
    }
    /* Higham's alternative vector, against the cancellation the sign
       vectors miss: x_i = (-1)^i (1 + i / (n - 1)), estimate
       2 |A^-1 x|_1 / (3 n). */
    for (i = 0; i < n; ++i) {
        double m = 1.0 + (double)i / (nf - 1.0);
        x[i] = i % 2 == 0 ? m : -m;
    }
    sdt_lu_solve_vector(lu, piv, n, x);
    alt = 2.0 * sdt_lu_vector_norm1(x, n) / (3.0 * nf);
    return alt > est ? alt : est;
}

/* Solves a x = b in place (b, n x k, becomes x) by LU with partial
   pivoting; a is overwritten by its factors, piv (n ints) by the pivots.
   The estimate of the 1-norm condition number |a|_1 |a^-1|_1 into *cond
   (infinite if a pivot is zero); returns SDT_SINGULAR if a pivot is zero
   or the estimate exceeds SDT_CONDITION_LIMIT (also when it is not a
   number), else SDT_OK. work: SDT_LU_WORK(n) doubles. */
SDT_KERNEL int sdt_lu_solve_cond(double *a, int n, double *b, int k, int *piv, double *work, double *cond)
{
    const double norm = sdt_lu_norm1(a, n);
    const int status = sdt_lu_factor(a, n, piv);
    sdt_lu_solve_factored(a, piv, n, b, k);
    if (status != SDT_OK) {
        *cond = HUGE_VAL;
        return status;
    }
    *cond = norm * sdt_lu_inverse_norm1_estimate(a, piv, n, work);
    return *cond <= SDT_CONDITION_LIMIT ? SDT_OK : SDT_SINGULAR;
}

/* sdt_lu_solve_cond without the estimate: the status alone. */
SDT_KERNEL int sdt_lu_solve(double *a, int n, double *b, int k, int *piv, double *work)
{
    double cond;
    return sdt_lu_solve_cond(a, n, b, k, piv, work, &cond);
}
