/* Block diagonalisation of a real Schur form (sdt-runtime/src/
   block_diagonal.rs; Bavely and Stewart, 1979): the leading group of
   diagonal blocks is split from the rest by the non-orthogonal similarity
   [[I, X], [0, I]], X solving a Sylvester equation; when X would be large
   (close or defective eigenvalues), the next diagonal block joins the
   group instead. The bound on X keeps the transformation well
   conditioned, so the frequency response computed from the blocks keeps
   its accuracy. */
#include "sdt_runtime.h"

/* Largest entry of a decoupling X accepted (cond([[I, X], [0, I]]) is
   about (1 + |X|)^2). */
#define SDT_BLOCK_DIAGONAL_MAX_COUPLING 100.0

/* Size of the diagonal block of the quasi-triangular t (n x n) starting at i. */
SDT_KERNEL int sdt_block_diagonal_block_size(const double *t, int n, int i)
{
    return i + 1 < n && t[(i + 1) * n + i] != 0.0 ? 2 : 1;
}

/* A Y - Y B = R (rhs) for the diagonal blocks A = t[i..i+ni][i..i+ni],
   B = t[j..j+nj][j..j+nj] (orders 1 or 2), by Gaussian elimination with
   partial pivoting on the Kronecker form (growth at most 8 at order 4;
   the bound on Y checked by the caller catches what a small pivot would
   spoil), Y into y; 0 when a pivot is below 4 eps times the largest
   entry. Row exchanges only and one division per pivot: the splitting
   makes a few hundred of these systems per preparation. */
static int sdt_block_diagonal_small_sylvester(const double *t, int nx, int i, int ni, int j, int nj, double rhs[2][2], double y[2][2])
{
    /* Unknown y[p][q] is number p + ni q. */
    const int n = ni * nj;
    double k[4][4], r[4], z[4], inv[4], norm = 0.0, limit;
    int p, q, a, b, s;
    for (a = 0; a < 4; ++a) {
        for (b = 0; b < 4; ++b) {
            k[a][b] = 0.0;
        }
        r[a] = 0.0;
        z[a] = 0.0;
        inv[a] = 0.0;
    }
    for (q = 0; q < nj; ++q) {
        for (p = 0; p < ni; ++p) {
            const int eq = p + ni * q;
            r[eq] = rhs[p][q];
            for (a = 0; a < ni; ++a) {
                k[eq][a + ni * q] += t[(i + p) * nx + i + a];
            }
            for (b = 0; b < nj; ++b) {
                k[eq][p + ni * b] -= t[(j + b) * nx + j + q];
            }
        }
    }
    for (a = 0; a < 4; ++a) {
        for (b = 0; b < 4; ++b) {
            norm = fmax(norm, fabs(k[a][b]));
        }
    }
    limit = norm * DBL_EPSILON * 4.0;
    for (s = 0; s < n; ++s) {
        int pr = s;
        double x;
        for (a = s + 1; a < n; ++a) {
            if (fabs(k[a][s]) > fabs(k[pr][s])) {
                pr = a;
            }
        }
        /* Also refuses NaN. */
        if (!(fabs(k[pr][s]) > limit)) {
            return 0;
        }
        for (b = 0; b < 4; ++b) {
            x = k[s][b];
            k[s][b] = k[pr][b];
            k[pr][b] = x;
        }
        x = r[s];
        r[s] = r[pr];
        r[pr] = x;
        inv[s] = 1.0 / k[s][s];
        for (a = s + 1; a < n; ++a) {
            const double l = k[a][s] * inv[s];
            for (b = s + 1; b < n; ++b) {
                k[a][b] -= l * k[s][b];
            }
            r[a] -= l * r[s];
        }
    }
    for (s = n - 1; s >= 0; --s) {
        double v = r[s];
        for (b = s + 1; b < n; ++b) {
            v -= k[s][b] * z[b];
        }
        z[s] = v * inv[s];
    }
    for (s = 0; s < n; ++s) {
        y[s % ni][s / ni] = z[s];
    }
    return 1;
}

/* Solves T11 X - X T22 = -T12 for the coupling of rows r0..r1 with the
   trailing rows r1.., X into x[r0..r1][r1..] (LAPACK dtrsyl order: block
   columns of T22 left to right, block rows of T11 bottom up, each a
   Kronecker system of order at most 4). x[r0..r1][r1..] first holds
   -T12; once a block column of X is solved, its product with the rows of
   T22 to its right is added to the columns still to solve, along
   contiguous rows. Returns 0 if a system is singular or an entry of X is
   not below SDT_BLOCK_DIAGONAL_MAX_COUPLING. */
static int sdt_block_diagonal_solve_coupling(const double *restrict t, int nx, int r0, int r1, double *restrict x)
{
    int j = r1, row, col;
    for (row = r0; row < r1; ++row) {
        for (col = r1; col < nx; ++col) {
            x[row * nx + col] = -t[row * nx + col];
        }
    }
    while (j < nx) {
        const int nj = sdt_block_diagonal_block_size(t, nx, j);
        int i_end = r1, q;
        while (i_end > r0) {
            const int ni = i_end >= r0 + 2 && t[(i_end - 1) * nx + i_end - 2] != 0.0 ? 2 : 1;
            const int i = i_end - ni;
            double rhs[2][2], y[2][2];
            int p, k;
            for (p = 0; p < ni; ++p) {
                for (q = 0; q < nj; ++q) {
                    double s;
                    row = i + p;
                    col = j + q;
                    s = x[row * nx + col];
                    for (k = i_end; k < r1; ++k) {
                        s -= t[row * nx + k] * x[k * nx + col];
                    }
                    rhs[p][q] = s;
                }
            }
            if (!sdt_block_diagonal_small_sylvester(t, nx, i, ni, j, nj, rhs, y)) {
                return 0;
            }
            for (p = 0; p < ni; ++p) {
                for (q = 0; q < nj; ++q) {
                    /* Also refuses NaN. */
                    if (!(fabs(y[p][q]) < SDT_BLOCK_DIAGONAL_MAX_COUPLING)) {
                        return 0;
                    }
                    x[(i + p) * nx + j + q] = y[p][q];
                }
            }
            i_end = i;
        }
        /* The right-hand sides of the later columns:
           += X[.., j..j+nj] T22[j..j+nj, j+nj..]. */
        for (row = r0; row < r1; ++row) {
            for (q = 0; q < nj; ++q) {
                const double f = x[row * nx + j + q];
                const double *restrict tq = &t[(j + q) * nx];
                double *restrict xr = &x[row * nx];
                for (col = j + nj; col < nx; ++col) {
                    xr[col] += f * tq[col];
                }
            }
        }
        j += nj;
    }
    return 1;
}

/* Applies the splitting similarity of rows r0..r1 from the rest:
   T12 <- 0, B1 <- B1 - X B2, C2 <- C2 + C1 X (along the rows of C). */
static void sdt_block_diagonal_apply(double *restrict t, double *restrict b, double *restrict c, int nx, int nu, int ny, const double *restrict x, int r0, int r1)
{
    int i, j, u;
    for (i = r0; i < r1; ++i) {
        for (j = r1; j < nx; ++j) {
            const double xij = x[i * nx + j];
            t[i * nx + j] = 0.0;
            if (xij != 0.0) {
                for (u = 0; u < nu; ++u) {
                    b[i * nu + u] -= xij * b[j * nu + u];
                }
            }
        }
    }
    for (u = 0; u < ny; ++u) {
        double *restrict row = &c[u * nx];
        for (i = r0; i < r1; ++i) {
            const double ci = row[i];
            const double *restrict xi = &x[i * nx];
            for (j = r1; j < nx; ++j) {
                row[j] += ci * xi[j];
            }
        }
    }
}

/* Splits the quasi-triangular t (nx x nx) into diagonal groups,
   transforming b (rows, nx x nu) and c (columns, ny x nx) alike, and
   writes the groups as (start, size) pairs into groups (2 nx ints);
   returns their number. Entries of t coupling two groups are zero
   afterwards. x: nx x nx doubles of work space. */
SDT_KERNEL int sdt_block_diagonal_split(double *t, double *b, double *c, int nx, int nu, int ny, double *x, int *groups)
{
    int count = 0, start = 0;
    while (start < nx) {
        int end = start + sdt_block_diagonal_block_size(t, nx, start);
        while (end < nx && !sdt_block_diagonal_solve_coupling(t, nx, start, end, x)) {
            end += sdt_block_diagonal_block_size(t, nx, end);
        }
        if (end < nx) {
            sdt_block_diagonal_apply(t, b, c, nx, nu, ny, x, start, end);
        }
        groups[2 * count] = start;
        groups[2 * count + 1] = end - start;
        count += 1;
        start = end;
    }
    return count;
}
