/* Frequency response G(j w) = C (j w I - A)^-1 B + D, prepared once and
   evaluated at many frequencies (sdt-runtime/src/freq_response.rs).

   Both preparations first balance A by an exact diagonal similarity.
   sdt_freq_response_new reduces A orthogonally to Hessenberg and then real
   Schur form, and splits the Schur form into diagonal groups by a well
   conditioned similarity (B and C transformed alike). A group of one
   state (real pole l) contributes P / (j w - l), a group of two states
   (T = [[a, b], [c, d]], a complex pair or two real poles) contributes
   (j w P + Q) / det(j w I - T) with P = C_g B_g and
   Q = C_g [[-d, b], [c, -a]] B_g precomputed: 4 ny nu flops per state and
   frequency, against O(nx^2 nu) for a Hessenberg solve. A larger group
   (close or defective poles) is solved as a Hessenberg system.
   sdt_freq_response_hessenberg stops at the Hessenberg form (one group):
   cheaper to prepare, dearer per frequency; the choice for a few
   frequencies. */
#include "sdt_runtime.h"

/* Points the arrays of f at storage (SDT_FREQ_RESPONSE_DOUBLES(nx, nu, ny)
   doubles) and groups (2 nx ints), for a model of nx states, nu inputs and
   ny outputs. */
SDT_KERNEL void sdt_freq_response_bind(sdt_freq_response_t *f, int nx, int nu, int ny, double *storage, int *groups)
{
    /* The terms first, on a cache-line boundary: the closed-form sum reads
       them in vectors of up to 64 bytes, and a vector straddling two lines
       costs a second access (with 256-bit vectors, the 8-byte alignment
       of a stack array made the sum a third slower). storage ends with
       the slack for it. */
    const size_t misalignment = (size_t)((uintptr_t)storage % SDT_FREQ_RESPONSE_ALIGN);
    double *p = storage + (misalignment == 0 ? 0 : (SDT_FREQ_RESPONSE_ALIGN - misalignment) / sizeof(double));
    f->terms = p;
    p += nx * ny * nu;
    f->nx = nx;
    f->nu = nu;
    f->ny = ny;
    f->t = p;
    p += nx * nx;
    f->ur = p;
    p += nx * nx;
    f->ui = p;
    p += nx * nx;
    f->b = p;
    p += nx * nu;
    f->c = p;
    p += ny * nx;
    f->d = p;
    p += ny * nu;
    f->pair_det = p;
    p += nx;
    f->pair_trace = p;
    p += nx;
    f->pair_size = p;
    p += nx;
    f->real_pole = p;
    p += nx;
    f->xr = p;
    p += nx * nu;
    f->xi = p;
    p += nx * nu;
    /* nx x nx for the splitting's X; in an evaluation, the coefficient
       table (4 SDT_CLOSED_FORM_LANES nx), then 2 nx + 4 nu. */
    f->work = p;
    f->groups = groups;
    f->count = 0;
    f->pairs = 0;
    f->reals = 0;
    f->tiny = 0.0;
}

/* A pivot of magnitude `magnitude` counts as zero (or is NaN: the model is
   not finite). */
static int sdt_freq_response_is_pole(double magnitude, double limit)
{
    return magnitude != magnitude || magnitude <= limit;
}

/* eps max |t_ij|: the pivot magnitude that counts as zero. */
static double sdt_freq_response_tiny(const double *t, int nx)
{
    double scale = DBL_MIN;
    int i;
    for (i = 0; i < nx * nx; ++i) {
        scale = fmax(scale, fabs(t[i]));
    }
    return scale * DBL_EPSILON;
}

/* The data and matrices of the closed-form groups (one or two states). */
static void sdt_freq_response_prepare_closed_forms(sdt_freq_response_t *f)
{
    const int nx = f->nx, nu = f->nu, ny = f->ny, m = ny * nu;
    const double *t = f->t, *b = f->b, *c = f->c;
    int pairs = 0, pair = 0, real = 0, g, r, u;
    for (g = 0; g < f->count; ++g) {
        pairs += f->groups[2 * g + 1] == 2;
    }
    for (g = 0; g < f->count; ++g) {
        const int s = f->groups[2 * g], size = f->groups[2 * g + 1];
        if (size == 1) {
            double *p = f->terms + (size_t)(2 * pairs + real) * m;
            f->real_pole[real] = t[s * nx + s];
            for (r = 0; r < ny; ++r) {
                for (u = 0; u < nu; ++u) {
                    p[r * nu + u] = c[r * nx + s] * b[s * nu + u];
                }
            }
            real += 1;
        } else if (size == 2) {
            const double ta = t[s * nx + s], tb = t[s * nx + s + 1];
            const double tc = t[(s + 1) * nx + s], td = t[(s + 1) * nx + s + 1];
            double *p = f->terms + (size_t)pair * m, *q = f->terms + (size_t)(pairs + pair) * m;
            f->pair_det[pair] = ta * td - tb * tc;
            f->pair_trace[pair] = ta + td;
            f->pair_size[pair] = fabs(ta) + fabs(tb) + fabs(tc) + fabs(td);
            for (r = 0; r < ny; ++r) {
                /* C_g [[-d, b], [c, -a]] */
                const double c0 = c[r * nx + s], c1 = c[r * nx + s + 1];
                const double m0 = -td * c0 + tc * c1, m1 = tb * c0 - ta * c1;
                for (u = 0; u < nu; ++u) {
                    p[r * nu + u] = c0 * b[s * nu + u] + c1 * b[(s + 1) * nu + u];
                    q[r * nu + u] = m0 * b[s * nu + u] + m1 * b[(s + 1) * nu + u];
                }
            }
            pair += 1;
        }
    }
    f->pairs = pairs;
    f->reals = real;
}

/* Reduces (a, b, c, d) (nx x nx, nx x nu, ny x nx, ny x nu, row-major) to
   Hessenberg form only (about 10 nx^3 / 3 flops). */
SDT_KERNEL void sdt_freq_response_hessenberg(sdt_freq_response_t *f, const double *a, const double *b, const double *c, const double *d)
{
    const int nx = f->nx, nu = f->nu, ny = f->ny;
    int i;
    for (i = 0; i < nx * nx; ++i) {
        f->t[i] = a[i];
    }
    for (i = 0; i < nx * nu; ++i) {
        f->b[i] = b[i];
    }
    for (i = 0; i < ny * nx; ++i) {
        f->c[i] = c[i];
    }
    for (i = 0; i < ny * nu; ++i) {
        f->d[i] = d[i];
    }
    sdt_balance(f->t, f->b, f->c, nx, nu, ny, f->work);
    sdt_hessenberg_reduce(f->t, f->b, f->c, nx, nu, ny, f->work);
    if (nx > 0) {
        f->groups[0] = 0;
        f->groups[1] = nx;
        f->count = 1;
    } else {
        f->count = 0;
    }
    f->tiny = sdt_freq_response_tiny(f->t, nx);
    f->pairs = 0;
    f->reals = 0;
    /* With one or two states the single group is a closed form. */
    if (nx <= 2) {
        sdt_freq_response_prepare_closed_forms(f);
    }
}

/* Reduces (a, b, c, d) to block-diagonal form (about 25 nx^3 flops); the
   Hessenberg form, one group, if the QR iteration does not converge. */
SDT_KERNEL void sdt_freq_response_new(sdt_freq_response_t *f, const double *a, const double *b, const double *c, const double *d)
{
    const int nx = f->nx, nu = f->nu, ny = f->ny;
    sdt_freq_response_hessenberg(f, a, b, c, d);
    if (nx > 0 && sdt_schur_reduce(f->t, f->b, f->c, nx, nu, ny)) {
        f->count = sdt_block_diagonal_split(f->t, f->b, f->c, nx, nu, ny, f->work, f->groups);
        f->tiny = sdt_freq_response_tiny(f->t, nx);
        sdt_freq_response_prepare_closed_forms(f);
    }
}

/* Both parts of a coefficient into its copies in the table of
   sdt_closed_form_sum. */
static void sdt_freq_response_store(double *coef, int nx, int s, int slot, double re, double im)
{
    double *pr = coef + SDT_CLOSED_FORM_COEF(nx, s, slot, 0);
    double *pi = coef + SDT_CLOSED_FORM_COEF(nx, s, slot, 1);
    int k;
    (void)nx;
    for (k = 0; k < SDT_CLOSED_FORM_LANES; ++k) {
        pr[k] = re;
        pi[k] = im;
    }
}

/* The coefficients of the closed forms at w, in the order of terms, into
   frequency slot `slot` of the table coef (SDT_CLOSED_FORM_COEF): j w / det
   and 1 / det (det = det(j w I - T_g)) of the pairs, 1 / (j w - l) of the
   real poles. Plain loops over contiguous arrays, so that they vectorise. */
static int sdt_freq_response_coefficients(const sdt_freq_response_t *f, double w, double *coef, int slot)
{
    const int nx = f->nx, np = f->pairs, nr = f->reals;
    const double tiny2 = f->tiny * f->tiny;
    const double w2 = w * w;
    int poles = 0, g, q;
    /* Four pairs at a time (a fixed inner count, which a plain -O2
       vectorises), then the rest. */
    for (g = 0; g + 4 <= np; g += 4) {
        double dr[4], di[4], m2[4], limit[4], inv[4], br[4], bi[4];
        for (q = 0; q < 4; ++q) {
            const double size = f->pair_size[g + q] + 2.0 * fabs(w);
            dr[q] = f->pair_det[g + q] - w2;
            di[q] = -f->pair_trace[g + q] * w;
            m2[q] = dr[q] * dr[q] + di[q] * di[q];
            limit[q] = tiny2 * size * size;
        }
        for (q = 0; q < 4; ++q) {
            /* Also counts a NaN (a model that is not finite). */
            poles += (m2[q] != m2[q]) | (m2[q] <= limit[q]);
        }
        for (q = 0; q < 4; ++q) {
            inv[q] = 1.0 / m2[q];
            br[q] = dr[q] * inv[q];
            bi[q] = -di[q] * inv[q];
        }
        for (q = 0; q < 4; ++q) {
            sdt_freq_response_store(coef, nx, g + q, slot, -w * bi[q], w * br[q]);
            sdt_freq_response_store(coef, nx, np + g + q, slot, br[q], bi[q]);
        }
    }
    for (; g < np; ++g) {
        const double dr = f->pair_det[g] - w2, di = -f->pair_trace[g] * w;
        const double m2 = dr * dr + di * di;
        const double size = f->pair_size[g] + 2.0 * fabs(w);
        double inv, br, bi;
        /* Also counts a NaN (a model that is not finite). */
        poles += sdt_freq_response_is_pole(m2, tiny2 * size * size);
        inv = 1.0 / m2;
        br = dr * inv;
        bi = -di * inv;
        sdt_freq_response_store(coef, nx, g, slot, -w * bi, w * br);
        sdt_freq_response_store(coef, nx, np + g, slot, br, bi);
    }
    for (g = 0; g < nr; ++g) {
        const double l = f->real_pole[g];
        const double den = l * l + w2;
        double inv;
        poles += sdt_freq_response_is_pole(den, tiny2);
        inv = 1.0 / den;
        sdt_freq_response_store(coef, nx, 2 * np + g, slot, -l * inv, -w * inv);
    }
    return poles == 0 ? SDT_OK : SDT_SINGULAR;
}

/* (j w I - T_g) X = B_g for the Hessenberg group of states s0..e into xr,
   xi: the subdiagonal is eliminated with pivoting between adjacent rows,
   then one back substitution (O(size^2 nu)). */
static int sdt_freq_response_solve_group(sdt_freq_response_t *f, int s0, int e, double w)
{
    const int nx = f->nx, nu = f->nu;
    const double *restrict h = f->t;
    const double *restrict b = f->b;
    double *restrict ur = f->ur;
    double *restrict ui = f->ui;
    double *restrict xr = f->xr;
    double *restrict xi = f->xi;
    /* The current (eliminated) row, starting as row s0 of j w I - T. */
    double *restrict cr = f->work + 4 * SDT_CLOSED_FORM_LANES * nx;
    double *restrict ci = cr + nx;
    double *restrict br = ci + nx;
    double *restrict bi = br + nu;
    double *restrict sr = bi + nu;
    double *restrict si = sr + nu;
    int status = SDT_OK;
    int i, j, k, u;
    for (j = s0; j < e; ++j) {
        cr[j] = -h[s0 * nx + j];
        ci[j] = 0.0;
    }
    ci[s0] = w;
    for (u = 0; u < nu; ++u) {
        br[u] = b[s0 * nu + u];
        bi[u] = 0.0;
    }
    for (k = s0; k < e - 1; ++k) {
        /* Row k + 1 of j w I - T: real but for j w on the diagonal; its
           entry in column k is sub. */
        const double sub = -h[(k + 1) * nx + k];
        const double piv2 = cr[k] * cr[k] + ci[k] * ci[k];
        if (sub * sub > piv2) {
            /* Pivot on row k + 1 (real in column k); the current row is
               eliminated with l = cur[k] / sub and stays current. */
            const double lr = cr[k] / sub, li = ci[k] / sub;
            for (j = k; j < e; ++j) {
                ur[k * nx + j] = -h[(k + 1) * nx + j];
                ui[k * nx + j] = 0.0;
            }
            ui[k * nx + k + 1] = w;
            for (j = k + 1; j < e; ++j) {
                const double pr = ur[k * nx + j], pi = ui[k * nx + j];
                cr[j] -= lr * pr - li * pi;
                ci[j] -= lr * pi + li * pr;
            }
            for (u = 0; u < nu; ++u) {
                xr[k * nu + u] = b[(k + 1) * nu + u];
                xi[k * nu + u] = 0.0;
            }
            for (u = 0; u < nu; ++u) {
                const double pr = xr[k * nu + u];
                br[u] -= lr * pr;
                bi[u] -= li * pr;
            }
        } else {
            /* Pivot on the current row; row k + 1 becomes current with
               l = sub / cur[k]. */
            const double inv = 1.0 / piv2;
            const double lr = sub * cr[k] * inv, li = -sub * ci[k] * inv;
            for (j = k; j < e; ++j) {
                ur[k * nx + j] = cr[j];
                ui[k * nx + j] = ci[j];
            }
            for (u = 0; u < nu; ++u) {
                xr[k * nu + u] = br[u];
                xi[k * nu + u] = bi[u];
            }
            for (j = k + 1; j < e; ++j) {
                const double pr = cr[j], pi = ci[j];
                cr[j] = -h[(k + 1) * nx + j] - (lr * pr - li * pi);
                ci[j] = -(lr * pi + li * pr);
            }
            ci[k + 1] += w;
            for (u = 0; u < nu; ++u) {
                const double pr = br[u], pi = bi[u];
                br[u] = b[(k + 1) * nu + u] - (lr * pr - li * pi);
                bi[u] = -(lr * pi + li * pr);
            }
        }
    }
    ur[(e - 1) * nx + e - 1] = cr[e - 1];
    ui[(e - 1) * nx + e - 1] = ci[e - 1];
    for (u = 0; u < nu; ++u) {
        xr[(e - 1) * nu + u] = br[u];
        xi[(e - 1) * nu + u] = bi[u];
    }
    /* Back substitution. */
    for (i = e - 1; i >= s0; --i) {
        double pr, pi, m2, qr, qi;
        for (u = 0; u < nu; ++u) {
            sr[u] = xr[i * nu + u];
            si[u] = xi[i * nu + u];
        }
        for (j = i + 1; j < e; ++j) {
            const double a = ur[i * nx + j], c = ui[i * nx + j];
            for (u = 0; u < nu; ++u) {
                sr[u] -= a * xr[j * nu + u] - c * xi[j * nu + u];
                si[u] -= a * xi[j * nu + u] + c * xr[j * nu + u];
            }
        }
        pr = ur[i * nx + i];
        pi = ui[i * nx + i];
        m2 = pr * pr + pi * pi;
        if (sdt_freq_response_is_pole(sqrt(m2), f->tiny)) {
            status = SDT_SINGULAR;
        }
        qr = pr / m2;
        qi = -pi / m2;
        for (u = 0; u < nu; ++u) {
            const double a = sr[u], c = si[u];
            xr[i * nu + u] = a * qr - c * qi;
            xi[i * nu + u] = a * qi + c * qr;
        }
    }
    return status;
}

/* Adds C_g (j w I - T_g)^-1 B_g of the groups larger than two to re, im
   (ny x nu). */
static int sdt_freq_response_add_solved_groups(sdt_freq_response_t *f, double w, double *re, double *im)
{
    const int nx = f->nx, nu = f->nu, ny = f->ny;
    int status = SDT_OK;
    int g, r, k, u;
    for (g = 0; g < f->count; ++g) {
        const int s = f->groups[2 * g], size = f->groups[2 * g + 1];
        if (size > 2) {
            status |= sdt_freq_response_solve_group(f, s, s + size, w);
            for (r = 0; r < ny; ++r) {
                for (k = s; k < s + size; ++k) {
                    const double ck = f->c[r * nx + k];
                    for (u = 0; u < nu; ++u) {
                        re[r * nu + u] += ck * f->xr[k * nu + u];
                        im[r * nu + u] += ck * f->xi[k * nu + u];
                    }
                }
            }
        }
    }
    return status;
}

/* G(j w_k) into re, im (ny x nu each per frequency, frequency-major) for
   every k < n: SDT_OK; SDT_SINGULAR if a j w_k is numerically a pole (or
   the model is not finite); SDT_NOT_FINITE if an entry of the response is
   not finite; SDT_BAD_ARGUMENT (nothing computed) if a frequency is not
   finite or n < 0. Frequencies are taken two at a time, so that the terms
   of the closed-form groups are read once for both. */
SDT_KERNEL int sdt_freq_response_eval_many(sdt_freq_response_t *f, const double *w, int n, double *re, double *im)
{
    const int nx = f->nx, m = f->ny * f->nu;
    const int terms = 2 * f->pairs + f->reals;
    double *coef = f->work;
    int status = SDT_OK;
    int solved = 0;
    int k, e;
    if (n < 0) {
        return SDT_BAD_ARGUMENT;
    }
    /* Groups of more than two states (close or defective poles), if any. */
    for (k = 0; k < f->count; ++k) {
        solved |= f->groups[2 * k + 1] > 2;
    }
    for (k = 0; k < n; ++k) {
        if (!(w[k] - w[k] == 0.0)) {
            return SDT_BAD_ARGUMENT;
        }
    }
    k = 0;
    while (k < n) {
        const int pair = n - k < 2 ? n - k : 2;
        double *gr = re + (size_t)k * m, *gi = im + (size_t)k * m;
        int q;
        for (q = 0; q < pair; ++q) {
            status |= sdt_freq_response_coefficients(f, w[k + q], coef, q);
        }
        if (pair < 2) {
            /* The sum reads the second slot too (its results unused). */
            (void)sdt_freq_response_coefficients(f, w[k], coef, 1);
        }
        if (terms > 0) {
            sdt_closed_form_sum(f->terms, terms, f->d, coef, pair, nx, f->nu, f->ny, gr, gi);
        } else {
            for (q = 0; q < pair; ++q) {
                for (e = 0; e < m; ++e) {
                    gr[(size_t)q * m + e] = f->d[e];
                    gi[(size_t)q * m + e] = 0.0;
                }
            }
        }
        for (q = 0; solved && q < pair; ++q) {
            status |= sdt_freq_response_add_solved_groups(f, w[k + q], gr + (size_t)q * m, gi + (size_t)q * m);
        }
        k += pair;
    }
    return status | sdt_status_finite(re, n * m) | sdt_status_finite(im, n * m);
}

/* G(j w) into re, im (ny x nu): the flags of sdt_freq_response_eval_many
   at one frequency. */
SDT_KERNEL int sdt_freq_response_eval(sdt_freq_response_t *f, double w, double *re, double *im)
{
    return sdt_freq_response_eval_many(f, &w, 1, re, im);
}
