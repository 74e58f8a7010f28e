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
   complete pivoting on the Kronecker form, Y into y; 0 when singular. */
static int sdt_block_diagonal_small_sylvester(const double *t, int nx, int i, int ni, int j, int nj, double rhs[2][2], double y[2][2])
{
    /* Unknown y[p][q] is number p + ni q. */
    const int n = ni * nj;
    double k[4][4], r[4], z[4], norm = 0.0;
    int col_of[4];
    int p, q, a, b, s;
    for (a = 0; a < 4; ++a) {
        for (b = 0; b < 4; ++b) {
            k[a][b] = 0.0;
        }
        r[a] = 0.0;
        z[a] = 0.0;
        col_of[a] = a;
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
    for (s = 0; s < n; ++s) {
        /* Complete pivoting over the trailing block. */
        int pr = s, pc = s;
        double big = 0.0, x;
        for (a = s; a < n; ++a) {
            for (b = s; b < n; ++b) {
                if (fabs(k[a][b]) > big) {
                    big = fabs(k[a][b]);
                    pr = a;
                    pc = b;
                }
            }
        }
        if (!(big > norm * DBL_EPSILON * 4.0) || big == 0.0) {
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
        for (a = 0; a < 4; ++a) {
            x = k[a][s];
            k[a][s] = k[a][pc];
            k[a][pc] = x;
        }
        a = col_of[s];
        col_of[s] = col_of[pc];
        col_of[pc] = a;
        for (a = s + 1; a < n; ++a) {
            const double l = k[a][s] / k[s][s];
            for (b = s; b < n; ++b) {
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
        z[s] = v / k[s][s];
    }
    for (s = 0; s < n; ++s) {
        y[col_of[s] % ni][col_of[s] / ni] = z[s];
    }
    return 1;
}

/* Solves T11 X - X T22 = -T12 for the coupling of rows r0..r1 with the
   trailing rows r1.., X into x[r0..r1][r1..] (LAPACK dtrsyl order: block
   columns of T22 left to right, block rows of T11 bottom up, each a
   Kronecker system of order at most 4). Returns 0 if a system is singular
   or an entry of X is not below SDT_BLOCK_DIAGONAL_MAX_COUPLING. */
static int sdt_block_diagonal_solve_coupling(const double *t, int nx, int r0, int r1, double *x)
{
    int j = r1;
    while (j < nx) {
        const int nj = sdt_block_diagonal_block_size(t, nx, j);
        int i_end = r1;
        while (i_end > r0) {
            const int ni = i_end >= r0 + 2 && t[(i_end - 1) * nx + i_end - 2] != 0.0 ? 2 : 1;
            const int i = i_end - ni;
            double rhs[2][2], y[2][2];
            int p, q, k;
            for (p = 0; p < ni; ++p) {
                for (q = 0; q < nj; ++q) {
                    const int row = i + p, col = j + q;
                    double s = -t[row * nx + col];
                    for (k = i_end; k < r1; ++k) {
                        s -= t[row * nx + k] * x[k * nx + col];
                    }
                    for (k = r1; k < j; ++k) {
                        s += x[row * nx + k] * t[k * nx + col];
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
        j += nj;
    }
    return 1;
}

/* Applies the splitting similarity of rows r0..r1 from the rest:
   T12 <- 0, B1 <- B1 - X B2, C2 <- C2 + C1 X. */
static void sdt_block_diagonal_apply(double *t, double *b, double *c, int nx, int nu, int ny, const double *x, int r0, int r1)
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
                for (u = 0; u < ny; ++u) {
                    c[u * nx + j] += c[u * nx + i] * xij;
                }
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
