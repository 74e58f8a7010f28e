/* Real Schur form of a Hessenberg matrix by the Francis double-shift QR
   iteration (sdt-runtime/src/schur.rs), as LAPACK's dlahqr does it (the
   full Schur form is kept up to date; deflation by the Ahues-Tisseur test;
   exceptional shifts every ten iterations without deflation). The
   orthogonal transformations are applied to the rows of B and the columns
   of C as they are made, so the Schur vectors are never formed. */
#include "sdt_runtime.h"

/* Iterations without deflation before an exceptional shift. */
#define SDT_SCHUR_EXCEPTIONAL_SHIFT_EVERY 10
/* Iterations without deflation from which the shifts may come from the
   trailing 4x4 window (sdt_schur_window_shifts). */
#define SDT_SCHUR_WINDOW_SHIFTS_FROM 2

/* The largest k <= i whose subdiagonal h[k][k-1] is negligible (0 if none
   is): the active block is then k..=i. */
static int sdt_schur_deflation_point(const double *h, int n, int i, double small, double ulp)
{
    int k = i;
    while (k > 0) {
        double sub = fabs(h[k * n + k - 1]);
        double tst;
        if (sub <= small) {
            break;
        }
        tst = fabs(h[(k - 1) * n + k - 1]) + fabs(h[k * n + k]);
        if (tst == 0.0) {
            if (k >= 2) {
                tst += fabs(h[(k - 1) * n + k - 2]);
            }
            if (k < i) {
                tst += fabs(h[(k + 1) * n + k]);
            }
        }
        if (sub <= ulp * tst) {
            /* Ahues and Tisseur (LAWN 122): a conservative small-subdiagonal test. */
            double ab = fmax(sub, fabs(h[(k - 1) * n + k]));
            double ba = fmin(sub, fabs(h[(k - 1) * n + k]));
            double diff = fabs(h[(k - 1) * n + k - 1] - h[k * n + k]);
            double aa = fmax(fabs(h[k * n + k]), diff);
            double bb = fmin(fabs(h[k * n + k]), diff);
            double s = aa + ab;
            if (ba * (ab / s) <= fmax(small, ulp * (bb * (aa / s)))) {
                break;
            }
        }
        k -= 1;
    }
    return k;
}

/* The two shifts rt = (re1, im1, re2, im2): the eigenvalues of the
   trailing 2x2 block of the window (a real pair is replaced by twice the
   one nearer h[i][i]), or an exceptional shift after ten iterations
   without deflation. */
static void sdt_schur_shifts(const double *h, int n, int l, int i, int since, double rt[4])
{
    double h11, h12, h21, h22, s, tr, det, rtdisc;
    if (since % (2 * SDT_SCHUR_EXCEPTIONAL_SHIFT_EVERY) == 0) {
        s = fabs(h[i * n + i - 1]) + fabs(h[(i - 1) * n + i - 2]);
        h11 = 0.75 * s + h[i * n + i];
        h12 = -0.4375 * s;
        h21 = s;
        h22 = h11;
    } else if (since % SDT_SCHUR_EXCEPTIONAL_SHIFT_EVERY == 0) {
        s = fabs(h[(l + 1) * n + l]) + fabs(h[(l + 2) * n + l + 1]);
        h11 = 0.75 * s + h[l * n + l];
        h12 = -0.4375 * s;
        h21 = s;
        h22 = h11;
    } else {
        h11 = h[(i - 1) * n + i - 1];
        h21 = h[i * n + i - 1];
        h12 = h[(i - 1) * n + i];
        h22 = h[i * n + i];
    }
    s = fabs(h11) + fabs(h12) + fabs(h21) + fabs(h22);
    if (s == 0.0) {
        rt[0] = 0.0;
        rt[1] = 0.0;
        rt[2] = 0.0;
        rt[3] = 0.0;
        return;
    }
    h11 /= s;
    h21 /= s;
    h12 /= s;
    h22 /= s;
    tr = (h11 + h22) / 2.0;
    det = (h11 - tr) * (h22 - tr) - h12 * h21;
    rtdisc = sqrt(fabs(det));
    if (det >= 0.0) {
        rt[0] = tr * s;
        rt[1] = rtdisc * s;
        rt[2] = tr * s;
        rt[3] = -rtdisc * s;
    } else {
        double r1 = tr + rtdisc, r2 = tr - rtdisc;
        double r = fabs(r1 - h22) <= fabs(r2 - h22) ? r1 : r2;
        rt[0] = r * s;
        rt[1] = 0.0;
        rt[2] = r * s;
        rt[3] = 0.0;
    }
}

/* Where the double-shift step starts: the largest m in l..=i-2 at which
   two consecutive subdiagonals are small enough to start the bulge there
   (returned), and the first column of (H - s1)(H - s2) (scaled) at m,
   into v. */
static int sdt_schur_start_of_bulge(const double *h, int n, int l, int i, const double rt[4], double ulp, double v[3])
{
    int m = i - 2;
    for (;;) {
        double s = fabs(h[m * n + m] - rt[2]) + fabs(rt[3]) + fabs(h[(m + 1) * n + m]);
        double h21s = h[(m + 1) * n + m] / s;
        double h00, h11;
        v[0] = h21s * h[m * n + m + 1] + (h[m * n + m] - rt[0]) * ((h[m * n + m] - rt[2]) / s) - rt[1] * (rt[3] / s);
        v[1] = h21s * (h[m * n + m] + h[(m + 1) * n + m + 1] - rt[0] - rt[2]);
        v[2] = h21s * h[(m + 2) * n + m + 1];
        s = fabs(v[0]) + fabs(v[1]) + fabs(v[2]);
        v[0] /= s;
        v[1] /= s;
        v[2] /= s;
        if (m == l) {
            return m;
        }
        h00 = fabs(h[m * n + m - 1]) * (fabs(v[1]) + fabs(v[2]));
        h11 = fabs(v[0]) * (fabs(h[(m - 1) * n + m - 1]) + fabs(h[m * n + m]) + fabs(h[(m + 1) * n + m + 1]));
        if (h00 <= ulp * h11) {
            return m;
        }
        m -= 1;
    }
}

/* Householder reflector I - tau [1; u] [1; u]^T mapping v[0..n) to
   (beta, 0, ..) (LAPACK dlarfg): u is written to v[1..n), beta to v[0] and
   *beta; returns tau (0 when v[1..n) is already zero). */
static double sdt_schur_reflector(double v[3], int n, double *beta)
{
    double alpha = v[0], xnorm2 = 0.0, norm, tau, scale;
    int r;
    for (r = 1; r < n; ++r) {
        xnorm2 += v[r] * v[r];
    }
    if (xnorm2 == 0.0) {
        *beta = alpha;
        return 0.0;
    }
    /* The entries are those of a bulge, far from overflow: no hypot. */
    norm = sqrt(alpha * alpha + xnorm2);
    *beta = alpha >= 0.0 ? -norm : norm;
    tau = (*beta - alpha) / *beta;
    scale = 1.0 / (alpha - *beta);
    for (r = 1; r < n; ++r) {
        v[r] *= scale;
    }
    v[0] = *beta;
    return tau;
}

/* The 3x3 reflector (1, v2, v3), (t1, t2, t3) applied to three rows of n
   entries (the Rust runtime's rows3). Separate restrict rows, so that the
   updates vectorise: four columns at a time (all loads before the
   stores, a fixed inner count, which a plain -O2 vectorises), then the
   rest. */
static void sdt_schur_rows3(double *restrict x0, double *restrict x1, double *restrict x2, int n, double v2, double v3, double t1, double t2, double t3)
{
    int j, q;
    for (j = 0; j + 4 <= n; j += 4) {
        double s[4];
        for (q = 0; q < 4; ++q) {
            s[q] = x0[j + q] + v2 * x1[j + q] + v3 * x2[j + q];
        }
        for (q = 0; q < 4; ++q) {
            x0[j + q] -= s[q] * t1;
            x1[j + q] -= s[q] * t2;
            x2[j + q] -= s[q] * t3;
        }
    }
    for (; j < n; ++j) {
        double s = x0[j] + v2 * x1[j] + v3 * x2[j];
        x0[j] -= s * t1;
        x1[j] -= s * t2;
        x2[j] -= s * t3;
    }
}

/* The 2x2 reflector (1, v2), (t1, t2) applied to two rows of n entries
   (the Rust runtime's rows2), as sdt_schur_rows3. */
static void sdt_schur_rows2(double *restrict x0, double *restrict x1, int n, double v2, double t1, double t2)
{
    int j, q;
    for (j = 0; j + 4 <= n; j += 4) {
        double s[4];
        for (q = 0; q < 4; ++q) {
            s[q] = x0[j + q] + v2 * x1[j + q];
        }
        for (q = 0; q < 4; ++q) {
            x0[j + q] -= s[q] * t1;
            x1[j + q] -= s[q] * t2;
        }
    }
    for (; j < n; ++j) {
        double s = x0[j] + v2 * x1[j];
        x0[j] -= s * t1;
        x1[j] -= s * t2;
    }
}

/* One implicit double-shift QR step on the window m..=i (inside l..=i): a
   3x3 (last 2x2) reflector is made from v and chased down the
   subdiagonal, each applied to the whole rows and columns of h. */
static void sdt_schur_chase_bulge(double *restrict h, double *restrict b, double *restrict c, int nx, int nu, int ny, int l, int m, int i, double v[3])
{
    int k, j, r;
    for (k = m; k < i; ++k) {
        int nr = i - k + 1 < 3 ? i - k + 1 : 3;
        double beta, t1, t2, v2;
        if (k > m) {
            for (r = 0; r < nr; ++r) {
                v[r] = h[(k + r) * nx + k - 1];
            }
        }
        t1 = sdt_schur_reflector(v, nr, &beta);
        if (k > m) {
            h[k * nx + k - 1] = beta;
            h[(k + 1) * nx + k - 1] = 0.0;
            if (k + 1 < i) {
                h[(k + 2) * nx + k - 1] = 0.0;
            }
        } else if (m > l) {
            /* LAPACK's form of h[k][k-1] = -h[k][k-1], safe when v underflows. */
            h[k * nx + k - 1] *= 1.0 - t1;
        }
        v2 = v[1];
        t2 = t1 * v2;
        if (nr == 3) {
            const double v3 = v[2], t3 = t1 * v3;
            const int last = k + 3 < i ? k + 3 : i;
            /* Along the three rows (contiguous, so that it vectorises). */
            sdt_schur_rows3(&h[k * nx + k], &h[(k + 1) * nx + k], &h[(k + 2) * nx + k], nx - k, v2, v3, t1, t2, t3);
            sdt_schur_rows3(&b[k * nu], &b[(k + 1) * nu], &b[(k + 2) * nu], nu, v2, v3, t1, t2, t3);
            for (j = 0; j <= last; ++j) {
                double *row = &h[j * nx];
                double s = row[k] + v2 * row[k + 1] + v3 * row[k + 2];
                row[k] -= s * t1;
                row[k + 1] -= s * t2;
                row[k + 2] -= s * t3;
            }
            for (j = 0; j < ny; ++j) {
                double *row = &c[j * nx];
                double s = row[k] + v2 * row[k + 1] + v3 * row[k + 2];
                row[k] -= s * t1;
                row[k + 1] -= s * t2;
                row[k + 2] -= s * t3;
            }
        } else if (nr == 2) {
            sdt_schur_rows2(&h[k * nx + k], &h[(k + 1) * nx + k], nx - k, v2, t1, t2);
            sdt_schur_rows2(&b[k * nu], &b[(k + 1) * nu], nu, v2, t1, t2);
            for (j = 0; j <= i; ++j) {
                double *row = &h[j * nx];
                double s = row[k] + v2 * row[k + 1];
                row[k] -= s * t1;
                row[k + 1] -= s * t2;
            }
            for (j = 0; j < ny; ++j) {
                double *row = &c[j * nx];
                double s = row[k] + v2 * row[k + 1];
                row[k] -= s * t1;
                row[k + 1] -= s * t2;
            }
        }
    }
}

/* Reduces h (upper Hessenberg, nx x nx) in place to upper quasi-triangular
   T = Z^T H Z (diagonal blocks 1x1, or 2x2 with a zero below them
   elsewhere), with b <- Z^T b (nx x nu) and c <- c Z (ny x nx). Every
   window deflates within 30 max(nx, 10) + 1 iterations. Returns 0 if the
   iteration did not converge (h is then still an upper Hessenberg matrix
   orthogonally similar to the input, b and c transformed alike, so the
   system it describes is unchanged), else 1. */
/* The eigenvalues of the 2x2 [[a, b], [c, d]] (scaled as in
   sdt_schur_shifts) into the double shift rt: a complex pair, or the two
   real eigenvalues. */
static void sdt_schur_pair_shifts(double a, double b, double c, double d, double rt[4])
{
    const double s = fabs(a) + fabs(b) + fabs(c) + fabs(d);
    double tr, det, rtdisc;
    if (s == 0.0) {
        rt[0] = 0.0;
        rt[1] = 0.0;
        rt[2] = 0.0;
        rt[3] = 0.0;
        return;
    }
    a /= s;
    b /= s;
    c /= s;
    d /= s;
    tr = (a + d) / 2.0;
    det = (a - tr) * (d - tr) - b * c;
    rtdisc = sqrt(fabs(det));
    if (det >= 0.0) {
        rt[0] = tr * s;
        rt[1] = rtdisc * s;
        rt[2] = tr * s;
        rt[3] = -rtdisc * s;
    } else {
        rt[0] = (tr + rtdisc) * s;
        rt[1] = 0.0;
        rt[2] = (tr - rtdisc) * s;
        rt[3] = 0.0;
    }
}

/* Two double shifts (first, second) from the four eigenvalues of the
   trailing 4x4 window h[i-3..=i][i-3..=i], computed by the same
   iteration on a copy: the pairs of its Schur form from the top (a
   complex pair, or two real eigenvalues). When two pairs of close
   eigenvalues (the modes of twin appendages) sit at the bottom, the
   trailing 2x2 alone gives shifts that alternate between them, and
   convergence is linear; the window resolves both. Returns 0 (no
   shifts) if the copy does not converge. */
static int sdt_schur_window_shifts(const double *h, int n, int i, double first[4], double second[4])
{
    const double ulp = DBL_EPSILON;
    const double small = DBL_MIN * (4.0 / ulp);
    double w[16], re[4], im[4], none_b[1] = {0.0}, none_c[1] = {0.0};
    int r, c, top = 3, its, since = 0, count = 0, k;
    for (r = 0; r < 4; ++r) {
        for (c = 0; c < 4; ++c) {
            w[r * 4 + c] = c + 1 >= r ? h[(i - 3 + r) * n + i - 3 + c] : 0.0;
        }
    }
    /* As sdt_schur_reduce on the 4x4 (nothing else transformed). */
    for (its = 0; top >= 2; ++its) {
        double rt[4], v[3];
        int l, m;
        if (its > 30 * 10) {
            return 0;
        }
        l = sdt_schur_deflation_point(w, 4, top, small, ulp);
        if (l > 0) {
            w[l * 4 + l - 1] = 0.0;
        }
        if (l + 1 >= top) {
            top = l - 1;
            since = 0;
            continue;
        }
        since += 1;
        sdt_schur_shifts(w, 4, l, top, since, rt);
        m = sdt_schur_start_of_bulge(w, 4, l, top, rt, ulp, v);
        sdt_schur_chase_bulge(w, none_b, none_c, 4, 0, 0, l, m, top, v);
    }
    /* The eigenvalues from the top, the pairs of its 2x2 blocks together. */
    k = 0;
    while (k < 4) {
        if (k < 3 && w[(k + 1) * 4 + k] != 0.0) {
            double rt[4];
            sdt_schur_pair_shifts(w[k * 4 + k], w[k * 4 + k + 1], w[(k + 1) * 4 + k], w[(k + 1) * 4 + k + 1], rt);
            re[count] = rt[0];
            im[count] = rt[1];
            re[count + 1] = rt[2];
            im[count + 1] = rt[3];
            count += 2;
            k += 2;
        } else {
            re[count] = w[k * 4 + k];
            im[count] = 0.0;
            count += 1;
            k += 1;
        }
    }
    /* Two shifts that are a conjugate pair or both real: with a lone
       real eigenvalue above a complex pair (real, pair, real), the two
       reals together. */
    if (im[0] == 0.0 && im[1] != 0.0) {
        first[0] = re[1];
        first[1] = im[1];
        first[2] = re[2];
        first[3] = im[2];
        second[0] = re[0];
        second[1] = 0.0;
        second[2] = re[3];
        second[3] = 0.0;
    } else {
        first[0] = re[0];
        first[1] = im[0];
        first[2] = re[1];
        first[3] = im[1];
        second[0] = re[2];
        second[1] = im[2];
        second[2] = re[3];
        second[3] = im[3];
    }
    return 1;
}

SDT_KERNEL int sdt_schur_reduce(double *h, double *b, double *c, int nx, int nu, int ny)
{
    const double ulp = DBL_EPSILON;
    const double small = DBL_MIN * ((double)nx / ulp);
    const int max_iterations = 30 * (nx > 10 ? nx : 10);
    int since_deflation = 0, i, its, pending = 0;
    double next[4] = {0.0, 0.0, 0.0, 0.0};
    if (nx < 3) {
        /* 1x1 and 2x2 matrices are their own quasi-triangular form. */
        return 1;
    }
    /* The active window is rows and columns l..=i. */
    i = nx - 1;
    for (;;) {
        int l = 0, converged = 0;
        for (its = 0; its <= max_iterations; ++its) {
            double rt[4], v[3];
            int m;
            l = sdt_schur_deflation_point(h, nx, i, small, ulp);
            if (l > 0) {
                h[l * nx + l - 1] = 0.0;
            }
            if (l + 1 >= i) {
                converged = 1;
                break;
            }
            since_deflation += 1;
            /* Shifts from the trailing 4x4 window when convergence is
               slow and that window is nearer to splitting off than the
               trailing 2x2, its second pair on the next iteration. */
            if (since_deflation >= SDT_SCHUR_WINDOW_SHIFTS_FROM && since_deflation % SDT_SCHUR_EXCEPTIONAL_SHIFT_EVERY != 0 && i - l >= 5
                && (pending || fabs(h[(i - 3) * nx + i - 4]) < fabs(h[(i - 1) * nx + i - 2]))) {
                if (pending) {
                    int q;
                    for (q = 0; q < 4; ++q) {
                        rt[q] = next[q];
                    }
                    pending = 0;
                } else if (sdt_schur_window_shifts(h, nx, i, rt, next)) {
                    pending = 1;
                } else {
                    sdt_schur_shifts(h, nx, l, i, since_deflation, rt);
                }
            } else {
                pending = 0;
                sdt_schur_shifts(h, nx, l, i, since_deflation, rt);
            }
            m = sdt_schur_start_of_bulge(h, nx, l, i, rt, ulp, v);
            sdt_schur_chase_bulge(h, b, c, nx, nu, ny, l, m, i, v);
        }
        if (!converged) {
            return 0;
        }
        /* Rows l..=i now hold a 1x1 (l == i) or a 2x2 (l == i - 1) block. */
        since_deflation = 0;
        if (l < 2) {
            return 1;
        }
        i = l - 1;
    }
}
