/* Householder reduction of (A, B, C) to upper Hessenberg form
   (sdt-runtime/src/hessenberg.rs). */
#include "sdt_runtime.h"

/* Overwrites h (holding A, nx x nx) with H = Q^T A Q upper Hessenberg, b
   (nx x nu) with Q^T B and c (ny x nx) with C Q, Q orthogonal (never
   formed: each Householder reflector is applied to h, b and c as it is
   made). work: SDT_HESSENBERG_WORK(nx, nu) doubles. */
SDT_KERNEL void sdt_hessenberg_reduce(double *restrict h, double *restrict b, double *restrict c, int nx, int nu, int ny, double *restrict work)
{
    double *restrict v = work;
    double *restrict s = work + nx;
    double *restrict sb = work + 2 * nx;
    int i, j, k, q;
    for (k = 0; k + 2 < nx; ++k) {
        double norm2 = 0.0, x0, tail, norm, alpha, beta;
        for (i = k + 1; i < nx; ++i) {
            norm2 += h[i * nx + k] * h[i * nx + k];
        }
        x0 = h[(k + 1) * nx + k];
        tail = norm2 - x0 * x0;
        if (tail == 0.0) {
            continue;
        }
        norm = sqrt(norm2);
        alpha = x0 >= 0.0 ? -norm : norm;
        for (i = 0; i < nx; ++i) {
            v[i] = i > k ? h[i * nx + k] : 0.0;
        }
        v[k + 1] = x0 - alpha;
        beta = 2.0 / (tail + v[k + 1] * v[k + 1]);
        /* H <- P H (rows k+1..), Q^T B <- P Q^T B; row by row, so that the
           inner loops run along contiguous rows. */
        for (j = k; j < nx; ++j) {
            s[j] = 0.0;
        }
        for (j = 0; j < nu; ++j) {
            sb[j] = 0.0;
        }
        /* The loops along rows go four entries at a time (a fixed inner
           count, which a plain -O2 vectorises), then the rest. */
        for (i = k + 1; i < nx; ++i) {
            const double vi = v[i];
            const double *hi = &h[i * nx];
            for (j = k; j + 4 <= nx; j += 4) {
                for (q = 0; q < 4; ++q) {
                    s[j + q] += vi * hi[j + q];
                }
            }
            for (; j < nx; ++j) {
                s[j] += vi * hi[j];
            }
            for (j = 0; j < nu; ++j) {
                sb[j] += vi * b[i * nu + j];
            }
        }
        for (i = k + 1; i < nx; ++i) {
            const double f = beta * v[i];
            double *hi = &h[i * nx];
            for (j = k; j + 4 <= nx; j += 4) {
                for (q = 0; q < 4; ++q) {
                    hi[j + q] -= f * s[j + q];
                }
            }
            for (; j < nx; ++j) {
                hi[j] -= f * s[j];
            }
            for (j = 0; j < nu; ++j) {
                b[i * nu + j] -= f * sb[j];
            }
        }
        /* H <- H P (columns k+1..), C Q <- C Q P */
        for (i = 0; i < nx + ny; ++i) {
            double *row = i < nx ? &h[i * nx] : &c[(i - nx) * nx];
            const double t = beta * sdt_dot(&row[k + 1], &v[k + 1], nx - k - 1);
            for (j = k + 1; j + 4 <= nx; j += 4) {
                for (q = 0; q < 4; ++q) {
                    row[j + q] -= t * v[j + q];
                }
            }
            for (; j < nx; ++j) {
                row[j] -= t * v[j];
            }
        }
        h[(k + 1) * nx + k] = alpha;
        for (i = k + 2; i < nx; ++i) {
            h[i * nx + k] = 0.0;
        }
    }
}
