/* Diagonal balancing of the state matrix (sdt-runtime/src/balance.rs;
   Parlett and Reinsch, EISPACK balanc without permutations):
   A <- D^-1 A D, B <- D^-1 B, C <- C D with D a diagonal of powers of two
   (exact in floating point), so that each row and column of A have
   similar norms. A structural model in (q, dq/dt) coordinates has |A|
   about w_max^2 for poles of size w_max; balanced, about w_max, which
   keeps the rounding errors of the reductions in scale with the poles. */
#include "sdt_runtime.h"

/* The power of two *f that brings column norm col * f and row norm
   row / f together; 1 if it reduces their sum by 5 % at least, else 0. */
static int sdt_balance_factor(double col, double row, double *f)
{
    double c = col, sum = col + row;
    int n;
    if (!(col > 0.0 && row > 0.0 && col - col == 0.0 && row - row == 0.0)) {
        return 0;
    }
    *f = 1.0;
    for (n = 0; n < 64; ++n) {
        if (c >= row / 2.0) {
            break;
        }
        *f *= 2.0;
        c *= 4.0;
    }
    for (n = 0; n < 64; ++n) {
        if (c < row * 2.0) {
            break;
        }
        *f /= 2.0;
        c /= 4.0;
    }
    return (c + row) / *f < 0.95 * sum;
}

/* a <- D^-1 a D in place for the n x n row-major a, the diagonal of D
   (powers of two) into d[0..n); the caller scales B by D^-1 and C by D.
   At most 32 sweeps (each halves or doubles a factor at most 64 times). */
SDT_KERNEL void sdt_balance_row_major(double *a, int n, double *d)
{
    int sweep, i, j;
    for (i = 0; i < n; ++i) {
        d[i] = 1.0;
    }
    for (sweep = 0; sweep < 32; ++sweep) {
        int converged = 1;
        for (i = 0; i < n; ++i) {
            double col = 0.0, row = 0.0, f;
            for (j = 0; j < n; ++j) {
                if (j != i) {
                    col += fabs(a[j * n + i]);
                    row += fabs(a[i * n + j]);
                }
            }
            if (!sdt_balance_factor(col, row, &f)) {
                continue;
            }
            converged = 0;
            d[i] *= f;
            for (j = 0; j < n; ++j) {
                a[i * n + j] /= f;
            }
            for (j = 0; j < n; ++j) {
                a[j * n + i] *= f;
            }
        }
        if (converged) {
            return;
        }
    }
}

/* Balances (a, b, c) in place (nx x nx, nx x nu, ny x nx); the transfer
   function is unchanged. d: nx doubles, the diagonal of D. */
SDT_KERNEL void sdt_balance(double *a, double *b, double *c, int nx, int nu, int ny, double *d)
{
    int i, j;
    sdt_balance_row_major(a, nx, d);
    for (i = 0; i < nx; ++i) {
        for (j = 0; j < nu; ++j) {
            b[i * nu + j] /= d[i];
        }
    }
    for (i = 0; i < ny; ++i) {
        for (j = 0; j < nx; ++j) {
            c[i * nx + j] *= d[j];
        }
    }
}
