//! The C99 back end: `NAME.h` and `NAME.c` (CODEGEN.md). The kernels
//! (LU with the 1-norm condition estimate of the loop solves; the frequency response by Hessenberg form, or for
//! `BLOCK_DIAGONAL_FROM` frequencies and more by real Schur and block-diagonal
//! form; Pade-13 exponential) are the same algorithms, in the same order of
//! operations and with the same constants, as the Rust runtime crate
//! `sdt-runtime`, emitted per model with the model's sizes as literal loop
//! bounds.
//!
//! Every entry point returns the status bits of CODEGEN.md (1 out of
//! range, 2 singular or ill-conditioned, 4 not finite, 8 bad argument),
//! the same as the Rust runtime's `Status` at the same input.
//!
//! ISO C has no zero-size arrays: a model without states keeps `NAME_NX`
//! at 0 but sizes the state arrays of `NAME_ss_t` 1 (unused placeholders),
//! and a model without parameters has one unused `char` in `NAME_params_t`.

use std::fmt::Write;

use super::lit;
use super::ops::{OutputProduct, Step, Table};
use super::plan::Plan;
use crate::generated::{BLOCK_DIAGONAL_FROM, CONDITION_LIMIT};

/// `static const double NAME[rows][cols]`; nothing for an empty matrix
/// (ISO C has no zero-size arrays).
fn matrix(s: &mut String, name: &str, m: &nalgebra::DMatrix<f64>) {
    let (rows, cols) = m.shape();
    if rows == 0 || cols == 0 {
        return;
    }
    let _ = writeln!(s, "static const double {name}[{rows}][{cols}] = {{");
    for i in 0..rows {
        let row: Vec<String> = (0..cols).map(|j| lit(m[(i, j)])).collect();
        let _ = writeln!(s, "    {{{}}},", row.join(", "));
    }
    s.push_str("};\n");
}

/// `static const struct { FIELDS } NAME[n] = {...};` inside a block of
/// `eval`, a few entries a line; nothing when the table is empty (ISO C
/// has no zero-size arrays).
fn entries(s: &mut String, t: &Table) {
    if t.is_empty() {
        return;
    }
    let mut fields = String::new();
    if !t.indices.is_empty() {
        let _ = write!(fields, "int {};", t.indices.join(", "));
    }
    if let Some(real) = t.real {
        if !fields.is_empty() {
            fields.push(' ');
        }
        let _ = write!(fields, "double {real};");
    }
    let _ = write!(
        s,
        "        static const struct {{ {fields} }} {}[{}] = {{",
        t.name,
        t.len()
    );
    for (n, (indices, real)) in t.entries().enumerate() {
        if n % 4 == 0 {
            s.push_str("\n            ");
        } else {
            s.push(' ');
        }
        let values: Vec<String> = indices
            .iter()
            .map(usize::to_string)
            .chain(real.map(lit))
            .collect();
        let _ = write!(s, "{{{}}},", values.join(", "));
    }
    s.push_str("\n        };\n");
}

fn c_string(name: &str) -> String {
    let mut out = String::from("\"");
    for ch in name.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_ascii_graphic() || c == ' ' => out.push(c),
            c => {
                let mut buf = [0u8; 4];
                for b in c.encode_utf8(&mut buf).bytes() {
                    let _ = write!(out, "\\{b:03o}");
                }
            }
        }
    }
    out.push('"');
    out
}

/// `@P@_lu_solve_@S@_@K@`: `a x = b` in place with the factors of
/// `@P@_lu_factor_@S@`, for every loop solve's `K`.
const LU_SOLVE: &str = r#"
/* a x = b in place (b becomes x) with the factors of lu_factor. */
static void @P@_lu_solve_@S@_@K@(double a[@S@][@S@], int piv[@S@], double b[@S@][@K@])
{
    int i, j, k, c;
    /* The exchanges first: the rows of L were exchanged with those of a. */
    for (k = 0; k < @S@; ++k) {
        if (piv[k] != k) {
            for (j = 0; j < @K@; ++j) {
                double x = b[k][j];
                b[k][j] = b[piv[k]][j];
                b[piv[k]][j] = x;
            }
        }
    }
    /* Row after row (the factors read along their rows, contiguous): the
       same operations in the same order as column after column. */
    for (i = 1; i < @S@; ++i) {
        for (k = 0; k < i; ++k) {
            double l = a[i][k];
            if (l != 0.0) {
                for (j = 0; j < @K@; ++j) {
                    b[i][j] -= l * b[k][j];
                }
            }
        }
    }
    for (i = @S@ - 1; i >= 0; --i) {
        double inv;
        for (j = i + 1; j < @S@; ++j) {
            double u = a[i][j];
            if (u != 0.0) {
                for (c = 0; c < @K@; ++c) {
                    b[i][c] -= u * b[j][c];
                }
            }
        }
        inv = 1.0 / a[i][i];
        for (c = 0; c < @K@; ++c) {
            b[i][c] *= inv;
        }
    }
}
"#;

/// The LU kernels of one size `@S@`: the factorisation, the one-column
/// and transposed solves, the 1-norm and the condition estimate (as the runtime's `lu`
/// module, in the same order of operations).
const LU_SIZE: &str = r#"
/* |a|_1, the largest absolute column sum. */
static double @P@_lu_norm1_@S@(double a[@S@][@S@])
{
    double norm = 0.0;
    int i, j;
    for (j = 0; j < @S@; ++j) {
        double s = 0.0;
        for (i = 0; i < @S@; ++i) {
            s += fabs(a[i][j]);
        }
        if (s > norm) {
            norm = s;
        }
    }
    return norm;
}

/* P a = L U in place (L unit lower triangular below the diagonal, U on and
   above it; piv[k] the row exchanged with row k at step k); 2 if a pivot is zero. */
static int @P@_lu_factor_@S@(double a[@S@][@S@], int piv[@S@])
{
    int status = 0;
    int i, j, k;
    for (k = 0; k < @S@; ++k) {
        int p = k;
        double big = fabs(a[k][k]);
        double inv;
        for (i = k + 1; i < @S@; ++i) {
            if (fabs(a[i][k]) > big) {
                big = fabs(a[i][k]);
                p = i;
            }
        }
        piv[k] = p;
        if (p != k) {
            for (j = 0; j < @S@; ++j) {
                double x = a[k][j];
                a[k][j] = a[p][j];
                a[p][j] = x;
            }
        }
        if (a[k][k] == 0.0) {
            status = 2;
            continue;
        }
        inv = 1.0 / a[k][k];
        for (i = k + 1; i < @S@; ++i) {
            double l = a[i][k] * inv;
            a[i][k] = l;
            if (l != 0.0) {
                for (j = k + 1; j < @S@; ++j) {
                    a[i][j] -= l * a[k][j];
                }
            }
        }
    }
    return status;
}

/* a x = b in place for one right-hand side with the factors of lu_factor:
   dot products along the rows of L and U (the condition estimate's solves). */
static void @P@_lu_solve_v_@S@(double a[@S@][@S@], int piv[@S@], double b[@S@])
{
    int i;
    for (i = 0; i < @S@; ++i) {
        if (piv[i] != i) {
            double x = b[i];
            b[i] = b[piv[i]];
            b[piv[i]] = x;
        }
    }
    for (i = 1; i < @S@; ++i) {
        b[i] -= @P@_dot(&a[i][0], &b[0], i);
    }
    for (i = @S@ - 1; i >= 0; --i) {
        b[i] = (b[i] - @P@_dot(&a[i][i + 1], &b[i + 1], @S@ - 1 - i)) / a[i][i];
    }
}

/* a^T x = b in place for one right-hand side (a^T = U^T L^T P). */
static void @P@_lu_solve_t_@S@(double a[@S@][@S@], int piv[@S@], double b[@S@])
{
    int i, j;
    /* U^T y = b, then L^T z = y, each unknown eliminated from the others
       along a row of the factors (contiguous). */
    for (j = 0; j < @S@; ++j) {
        const double y = b[j] / a[j][j];
        b[j] = y;
        for (i = j + 1; i < @S@; ++i) {
            b[i] -= a[j][i] * y;
        }
    }
    for (j = @S@ - 1; j >= 0; --j) {
        const double z = b[j];
        for (i = 0; i < j; ++i) {
            b[i] -= a[j][i] * z;
        }
    }
    for (i = @S@ - 1; i >= 0; --i) {
        if (piv[i] != i) {
            double x = b[i];
            b[i] = b[piv[i]];
            b[piv[i]] = x;
        }
    }
}

/* |x|_1. */
static double @P@_lu_vector_norm1_@S@(double x[@S@])
{
    double s = 0.0;
    int i;
    for (i = 0; i < @S@; ++i) {
        s += fabs(x[i]);
    }
    return s;
}

/* The first index of the largest |z_i|. */
static int @P@_lu_argmax_@S@(double z[@S@])
{
    int i, j = 0;
    for (i = 1; i < @S@; ++i) {
        if (fabs(z[i]) > fabs(z[j])) {
            j = i;
        }
    }
    return j;
}

/* An estimate of |a^-1|_1 from the factors of lu_factor (Hager's method as
   refined by Higham, LAPACK dlacn2): a lower bound, exact for most matrices
   and rarely below a third, for at most 13 solves with a and a^T. */
static double @P@_lu_inverse_norm1_@S@(double a[@S@][@S@], int piv[@S@])
{
    const double n = (double)@S@;
    double x[@S@], sign[@S@], z[@S@], est, alt;
    int i, iter, j, last;
    for (i = 0; i < @S@; ++i) {
        x[i] = 1.0 / n;
    }
    @P@_lu_solve_v_@S@(a, piv, x);
    est = @P@_lu_vector_norm1_@S@(x);
    if (@S@ == 1) {
        return est;
    }
    for (i = 0; i < @S@; ++i) {
        sign[i] = x[i] >= 0.0 ? 1.0 : -1.0;
        z[i] = sign[i];
    }
    @P@_lu_solve_t_@S@(a, piv, z);
    j = @P@_lu_argmax_@S@(z);
    for (iter = 0; iter < 5; ++iter) {
        double old = est, new_est;
        int repeated = 1;
        for (i = 0; i < @S@; ++i) {
            x[i] = 0.0;
        }
        x[j] = 1.0;
        @P@_lu_solve_v_@S@(a, piv, x);
        new_est = @P@_lu_vector_norm1_@S@(x);
        est = new_est > est ? new_est : est;
        for (i = 0; i < @S@; ++i) {
            double s = x[i] >= 0.0 ? 1.0 : -1.0;
            repeated = repeated && s == sign[i];
            sign[i] = s;
        }
        /* A repeated sign vector: converged; no growth: cycling. */
        if (repeated || new_est <= old) {
            break;
        }
        for (i = 0; i < @S@; ++i) {
            z[i] = sign[i];
        }
        @P@_lu_solve_t_@S@(a, piv, z);
        last = j;
        j = @P@_lu_argmax_@S@(z);
        if (fabs(z[last]) == fabs(z[j])) {
            break;
        }
    }
    /* Higham's alternative vector x_i = (-1)^i (1 + i / (n - 1)). */
    for (i = 0; i < @S@; ++i) {
        double m = 1.0 + (double)i / (n - 1.0);
        x[i] = i % 2 == 0 ? m : -m;
    }
    @P@_lu_solve_v_@S@(a, piv, x);
    alt = 2.0 * @P@_lu_vector_norm1_@S@(x) / (3.0 * n);
    return alt > est ? alt : est;
}
"#;

/// `@P@_lu_@S@_@K@`: the loop solve (and the Pade denominator) with its
/// condition check.
const LU_DRIVER: &str = r#"
/* a x = b in place (b becomes x) by LU with partial pivoting, a overwritten;
   2 if a pivot is zero or the 1-norm condition estimate |a|_1 |a^-1|_1
   exceeds 1e12 (also when the estimate is not a number). */
static int @P@_lu_@S@_@K@(double a[@S@][@S@], double b[@S@][@K@])
{
    int piv[@S@];
    const double norm = @P@_lu_norm1_@S@(a);
    const int status = @P@_lu_factor_@S@(a, piv);
    double cond;
    @P@_lu_solve_@S@_@K@(a, piv, b);
    if (status != 0) {
        return status;
    }
    cond = norm * @P@_lu_inverse_norm1_@S@(a, piv);
    return cond <= @LIMIT@ ? 0 : 2;
}
"#;

const FREQ: &str = r#"
/* Frequency response, prepared once per parameter point: H = Q^T A Q upper
   Hessenberg (Householder), Q^T B, C Q; for many frequencies then the real
   Schur form T = Z^T H Z (Francis double-shift QR, as LAPACK dlahqr) and
   its splitting into diagonal groups by the similarities [[I, X], [0, I]]
   (Bavely and Stewart; T11 X - X T22 = -T12 with every |X_ij| < 100, else
   the next diagonal block joins the group), B and C transformed alike.
   Per frequency a group of one state (real pole l) adds P / (j w - l), a
   group of two (T_g = [[a, b], [c, d]]) adds (j w P + Q) / det(j w I - T_g)
   with P = C_g B_g, Q = C_g [[-d, b], [c, -a]] B_g precomputed; a larger
   group (or the whole Hessenberg form) is solved by elimination of its
   sub-diagonal with pivoting between adjacent rows and back substitution. */
typedef struct {
    double t[@NX@][@NX@];
    double b[@NX@][@NU@];
    double c[@NY@][@NX@];
    double d[@NY@][@NU@];
    /* Diagonal groups: first state and size; the first count are used. */
    int start[@NX@];
    int size[@NX@];
    int count;
    /* Per state, the NY x NU matrices of the closed forms: P of a group of
       one or two states at its first state, Q of a group of two at its second. */
    double terms[@NX@][@NY@][@NU@];
    /* Magnitude below which a pivot counts as zero (j w is a pole). */
    double tiny;
    /* Work arrays of a group solve. */
    double ur[@NX@][@NX@];
    double ui[@NX@][@NX@];
    double xr[@NX@][@NU@];
    double xi[@NX@][@NU@];
} @P@_fr_t;

/* eps max |t_ij|. */
static double @P@_fr_tiny(const @P@_fr_t *f)
{
    double scale = 2.2250738585072014e-308;
    int i, j;
    for (i = 0; i < @NX@; ++i) {
        for (j = 0; j < @NX@; ++j) {
            scale = fmax(scale, fabs(f->t[i][j]));
        }
    }
    return scale * 2.220446049250313e-16;
}

/* The closed-form matrices of group g (one or two states). */
static void @P@_fr_prepare_group(@P@_fr_t *f, int g)
{
    int s = f->start[g], r, u;
    if (f->size[g] == 1) {
        for (r = 0; r < @NY@; ++r) {
            for (u = 0; u < @NU@; ++u) {
                f->terms[s][r][u] = f->c[r][s] * f->b[s][u];
            }
        }
    } else if (f->size[g] == 2) {
        double ta = f->t[s][s], tb = f->t[s][s + 1], tc = f->t[s + 1][s], td = f->t[s + 1][s + 1];
        for (r = 0; r < @NY@; ++r) {
            /* C_g [[-d, b], [c, -a]] */
            double c0 = f->c[r][s], c1 = f->c[r][s + 1];
            double m0 = -td * c0 + tc * c1, m1 = tb * c0 - ta * c1;
            for (u = 0; u < @NU@; ++u) {
                f->terms[s][r][u] = c0 * f->b[s][u] + c1 * f->b[s + 1][u];
                f->terms[s + 1][r][u] = m0 * f->b[s][u] + m1 * f->b[s + 1][u];
            }
        }
    }
}

/* Hessenberg form only, one group. */
/* Exact diagonal balancing (powers of two, Parlett-Reinsch): t <- D^-1 t D,
   b <- D^-1 b, c <- c D, until no row/column pair gains 5 %; at most 32
   sweeps of at most 64 halvings or doublings per factor. */
static void @P@_fr_balance(@P@_fr_t *f)
{
    int sweep, i, j, n;
    for (sweep = 0; sweep < 32; ++sweep) {
        int converged = 1;
        for (i = 0; i < @NX@; ++i) {
            double col = 0.0, row = 0.0, c, fac = 1.0, sum;
            for (j = 0; j < @NX@; ++j) {
                if (j != i) {
                    col += fabs(f->t[j][i]);
                    row += fabs(f->t[i][j]);
                }
            }
            if (!(col > 0.0 && row > 0.0) || col - col != 0.0 || row - row != 0.0) {
                continue;
            }
            c = col;
            sum = col + row;
            for (n = 0; n < 64 && c < row / 2.0; ++n) {
                fac *= 2.0;
                c *= 4.0;
            }
            for (n = 0; n < 64 && c >= row * 2.0; ++n) {
                fac /= 2.0;
                c /= 4.0;
            }
            if (!((c + row) / fac < 0.95 * sum)) {
                continue;
            }
            converged = 0;
            for (j = 0; j < @NX@; ++j) {
                f->t[i][j] /= fac;
                f->t[j][i] *= fac;
            }
            for (j = 0; j < @NU@; ++j) {
                f->b[i][j] /= fac;
            }
            for (j = 0; j < @NY@; ++j) {
                f->c[j][i] *= fac;
            }
        }
        if (converged) {
            return;
        }
    }
}

static void @P@_fr_hessenberg(@P@_fr_t *f, const @P@_ss_t *ss)
{
    double v[@NX@];
    int i, j, k;
    for (i = 0; i < @NX@; ++i) {
        for (j = 0; j < @NX@; ++j) {
            f->t[i][j] = ss->a[i][j];
        }
        for (j = 0; j < @NU@; ++j) {
            f->b[i][j] = ss->b[i][j];
        }
    }
    for (i = 0; i < @NY@; ++i) {
        for (j = 0; j < @NX@; ++j) {
            f->c[i][j] = ss->c[i][j];
        }
        for (j = 0; j < @NU@; ++j) {
            f->d[i][j] = ss->d[i][j];
        }
    }
    @P@_fr_balance(f);
    for (k = 0; k + 2 < @NX@; ++k) {
        double norm2 = 0.0, x0, tail, norm, alpha, beta;
        for (i = k + 1; i < @NX@; ++i) {
            norm2 += f->t[i][k] * f->t[i][k];
        }
        x0 = f->t[k + 1][k];
        tail = norm2 - x0 * x0;
        if (tail == 0.0) {
            continue;
        }
        norm = sqrt(norm2);
        alpha = x0 >= 0.0 ? -norm : norm;
        for (i = 0; i < @NX@; ++i) {
            v[i] = i > k ? f->t[i][k] : 0.0;
        }
        v[k + 1] = x0 - alpha;
        beta = 2.0 / (tail + v[k + 1] * v[k + 1]);
        for (j = k; j < @NX@; ++j) {
            double s = 0.0;
            for (i = k + 1; i < @NX@; ++i) {
                s += v[i] * f->t[i][j];
            }
            s *= beta;
            for (i = k + 1; i < @NX@; ++i) {
                f->t[i][j] -= s * v[i];
            }
        }
        for (j = 0; j < @NU@; ++j) {
            double s = 0.0;
            for (i = k + 1; i < @NX@; ++i) {
                s += v[i] * f->b[i][j];
            }
            s *= beta;
            for (i = k + 1; i < @NX@; ++i) {
                f->b[i][j] -= s * v[i];
            }
        }
        for (i = 0; i < @NX@; ++i) {
            double s = beta * @P@_dot(&f->t[i][k + 1], &v[k + 1], @NX@ - k - 1);
            for (j = k + 1; j < @NX@; ++j) {
                f->t[i][j] -= s * v[j];
            }
        }
        for (i = 0; i < @NY@; ++i) {
            double s = beta * @P@_dot(&f->c[i][k + 1], &v[k + 1], @NX@ - k - 1);
            for (j = k + 1; j < @NX@; ++j) {
                f->c[i][j] -= s * v[j];
            }
        }
        f->t[k + 1][k] = alpha;
        for (i = k + 2; i < @NX@; ++i) {
            f->t[i][k] = 0.0;
        }
    }
    f->start[0] = 0;
    f->size[0] = @NX@;
    f->count = 1;
    f->tiny = @P@_fr_tiny(f);
    /* One or two states: the group is evaluated in closed form. */
    @P@_fr_prepare_group(f, 0);
}
@SCHUR@
/* Size of the diagonal block of the quasi-triangular t starting at i. */
static int @P@_fr_block_size(const @P@_fr_t *f, int i)
{
    return (i + 1 < @NX@ && f->t[i + 1][i] != 0.0) ? 2 : 1;
}

/* A Y - Y B = R for A = t[i..i+ni][i..i+ni], B = t[j..j+nj][j..j+nj]
   (orders 1 or 2), Gaussian elimination with complete pivoting on the
   Kronecker form (unknown y[p][q] is number p + ni q); 0 when singular. */
static int @P@_fr_sylvester(const @P@_fr_t *f, int i, int ni, int j, int nj, double rhs[2][2], double y[2][2])
{
    double k[4][4], r[4], z[4], norm = 0.0;
    int col_of[4];
    int n = ni * nj;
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
            int eq = p + ni * q;
            r[eq] = rhs[p][q];
            for (a = 0; a < ni; ++a) {
                k[eq][a + ni * q] += f->t[i + p][i + a];
            }
            for (b = 0; b < nj; ++b) {
                k[eq][p + ni * b] -= f->t[j + b][j + q];
            }
        }
    }
    for (a = 0; a < 4; ++a) {
        for (b = 0; b < 4; ++b) {
            norm = fmax(norm, fabs(k[a][b]));
        }
    }
    for (s = 0; s < n; ++s) {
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
        if (!(big > norm * 2.220446049250313e-16 * 4.0) || big == 0.0) {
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
            double l = k[a][s] / k[s][s];
            for (b = s; b < n; ++b) {
                k[a][b] -= l * k[s][b];
            }
            r[a] -= l * r[s];
        }
    }
    for (s = n - 1; s >= 0; --s) {
        double x = r[s];
        for (b = s + 1; b < n; ++b) {
            x -= k[s][b] * z[b];
        }
        z[s] = x / k[s][s];
    }
    for (s = 0; s < n; ++s) {
        y[col_of[s] % ni][col_of[s] / ni] = z[s];
    }
    return 1;
}

/* T11 X - X T22 = -T12 for the coupling of rows r0..r1 with rows r1..,
   X into x[r0..r1][r1..] (LAPACK dtrsyl order: block columns of T22 left
   to right, block rows of T11 bottom up); 0 if a system is singular or an
   entry of X is not below 100. */
static int @P@_fr_coupling(const @P@_fr_t *f, int r0, int r1, double x[@NX@][@NX@])
{
    int i, j, nj = 1, i_end, p, q, k;
    for (j = r1; j < @NX@; j += nj) {
        nj = @P@_fr_block_size(f, j);
        for (i_end = r1; i_end > r0; i_end = i) {
            double rhs[2][2], y[2][2];
            int ni = (i_end >= r0 + 2 && f->t[i_end - 1][i_end - 2] != 0.0) ? 2 : 1;
            i = i_end - ni;
            for (p = 0; p < ni; ++p) {
                for (q = 0; q < nj; ++q) {
                    int row = i + p, col = j + q;
                    double s = -f->t[row][col];
                    for (k = i_end; k < r1; ++k) {
                        s -= f->t[row][k] * x[k][col];
                    }
                    for (k = r1; k < j; ++k) {
                        s += x[row][k] * f->t[k][col];
                    }
                    rhs[p][q] = s;
                }
            }
            if (!@P@_fr_sylvester(f, i, ni, j, nj, rhs, y)) {
                return 0;
            }
            for (p = 0; p < ni; ++p) {
                for (q = 0; q < nj; ++q) {
                    if (!(fabs(y[p][q]) < 100.0)) {
                        return 0;
                    }
                    x[i + p][j + q] = y[p][q];
                }
            }
        }
    }
    return 1;
}

/* Splits rows r0..r1 from the rest: T12 <- 0, B1 <- B1 - X B2, C2 <- C2 + C1 X. */
static void @P@_fr_decouple(@P@_fr_t *f, double x[@NX@][@NX@], int r0, int r1)
{
    int i, j, u;
    for (i = r0; i < r1; ++i) {
        for (j = r1; j < @NX@; ++j) {
            double xij = x[i][j];
            f->t[i][j] = 0.0;
            if (xij != 0.0) {
                for (u = 0; u < @NU@; ++u) {
                    f->b[i][u] -= xij * f->b[j][u];
                }
                for (u = 0; u < @NY@; ++u) {
                    f->c[u][j] += f->c[u][i] * xij;
                }
            }
        }
    }
}

/* Hessenberg, real Schur and block-diagonal form (the Hessenberg form, one
   group, if the QR iteration does not converge). */
static void @P@_fr_block_diagonal(@P@_fr_t *f, const @P@_ss_t *ss)
{
    double x[@NX@][@NX@];
    int start, end, g;
    @P@_fr_hessenberg(f, ss);
    if (!@P@_fr_schur(f)) {
        return;
    }
    f->count = 0;
    for (start = 0; start < @NX@; start = end) {
        end = start + @P@_fr_block_size(f, start);
        while (end < @NX@ && !@P@_fr_coupling(f, start, end, x)) {
            end += @P@_fr_block_size(f, end);
        }
        if (end < @NX@) {
            @P@_fr_decouple(f, x, start, end);
        }
        f->start[f->count] = start;
        f->size[f->count] = end - start;
        ++f->count;
    }
    f->tiny = @P@_fr_tiny(f);
    for (g = 0; g < f->count; ++g) {
        @P@_fr_prepare_group(f, g);
    }
}

/* (j w I - T_g) X = B_g for the Hessenberg group of states s0..e-1 into
   xr, xi; 2 if a pivot is numerically zero. */
static int @P@_fr_solve_group(@P@_fr_t *f, int s0, int e, double w)
{
    double cr[@NX@], ci[@NX@], br[@NU@], bi[@NU@];
    int status = 0;
    int i, j, k, c;
    for (j = 0; j < @NX@; ++j) {
        cr[j] = 0.0;
        ci[j] = 0.0;
    }
    for (j = s0; j < e; ++j) {
        cr[j] = -f->t[s0][j];
    }
    ci[s0] = w;
    for (c = 0; c < @NU@; ++c) {
        br[c] = f->b[s0][c];
        bi[c] = 0.0;
    }
    for (k = s0; k + 1 < e; ++k) {
        double sub = -f->t[k + 1][k];
        double piv2 = cr[k] * cr[k] + ci[k] * ci[k];
        if (sub * sub > piv2) {
            double lr = cr[k] / sub, li = ci[k] / sub;
            for (j = k; j < e; ++j) {
                f->ur[k][j] = -f->t[k + 1][j];
                f->ui[k][j] = 0.0;
            }
            f->ui[k][k + 1] = w;
            for (j = k + 1; j < e; ++j) {
                double pr = f->ur[k][j], pi = f->ui[k][j];
                cr[j] -= lr * pr - li * pi;
                ci[j] -= lr * pi + li * pr;
            }
            for (c = 0; c < @NU@; ++c) {
                double pr = f->b[k + 1][c];
                f->xr[k][c] = pr;
                f->xi[k][c] = 0.0;
                br[c] -= lr * pr;
                bi[c] -= li * pr;
            }
        } else {
            double inv = 1.0 / piv2;
            double lr = sub * cr[k] * inv, li = -sub * ci[k] * inv;
            for (j = k; j < e; ++j) {
                f->ur[k][j] = cr[j];
                f->ui[k][j] = ci[j];
            }
            for (c = 0; c < @NU@; ++c) {
                f->xr[k][c] = br[c];
                f->xi[k][c] = bi[c];
            }
            for (j = k + 1; j < e; ++j) {
                double pr = cr[j], pi = ci[j];
                cr[j] = -f->t[k + 1][j] - (lr * pr - li * pi);
                ci[j] = -(lr * pi + li * pr);
            }
            ci[k + 1] += w;
            for (c = 0; c < @NU@; ++c) {
                double pr = br[c], pi = bi[c];
                br[c] = f->b[k + 1][c] - (lr * pr - li * pi);
                bi[c] = -(lr * pi + li * pr);
            }
        }
    }
    f->ur[e - 1][e - 1] = cr[e - 1];
    f->ui[e - 1][e - 1] = ci[e - 1];
    for (c = 0; c < @NU@; ++c) {
        f->xr[e - 1][c] = br[c];
        f->xi[e - 1][c] = bi[c];
    }
    for (i = e - 1; i >= s0; --i) {
        double sr[@NU@], si[@NU@];
        double pr = f->ur[i][i], pi = f->ui[i][i], m2, qr, qi;
        for (c = 0; c < @NU@; ++c) {
            sr[c] = f->xr[i][c];
            si[c] = f->xi[i][c];
        }
        for (j = i + 1; j < e; ++j) {
            double a = f->ur[i][j], b = f->ui[i][j];
            for (c = 0; c < @NU@; ++c) {
                sr[c] -= a * f->xr[j][c] - b * f->xi[j][c];
                si[c] -= a * f->xi[j][c] + b * f->xr[j][c];
            }
        }
        m2 = pr * pr + pi * pi;
        if (!(sqrt(m2) > f->tiny)) {
            status = 2;
        }
        qr = pr / m2;
        qi = -pi / m2;
        for (c = 0; c < @NU@; ++c) {
            f->xr[i][c] = sr[c] * qr - si[c] * qi;
            f->xi[i][c] = sr[c] * qi + si[c] * qr;
        }
    }
    return status;
}

/* G(j w) into re, im (NY x NU, row-major); 2 if j w is numerically a pole
   (or the model is not finite), 4 if an entry is not finite. */
static int @P@_fr_eval(@P@_fr_t *f, double w, double *re, double *im)
{
    double gr[@NY@][@NU@], gi[@NY@][@NU@];
    int status = 0;
    int g, r, u, k;
    for (r = 0; r < @NY@; ++r) {
        for (u = 0; u < @NU@; ++u) {
            gr[r][u] = f->d[r][u];
            gi[r][u] = 0.0;
        }
    }
    for (g = 0; g < f->count; ++g) {
        int s = f->start[g], size = f->size[g];
        if (size == 1) {
            /* 1 / (j w - l) = (-l - j w) / (l^2 + w^2) */
            double l = f->t[s][s];
            double den = l * l + w * w;
            double zr, zi;
            if (!(sqrt(den) > f->tiny)) {
                status |= 2;
            }
            zr = -l / den;
            zi = -w / den;
            for (r = 0; r < @NY@; ++r) {
                for (u = 0; u < @NU@; ++u) {
                    gr[r][u] += zr * f->terms[s][r][u];
                    gi[r][u] += zi * f->terms[s][r][u];
                }
            }
        } else if (size == 2) {
            double ta = f->t[s][s], tb = f->t[s][s + 1], tc = f->t[s + 1][s], td = f->t[s + 1][s + 1];
            /* det(j w I - T_g); beta = 1 / det, alpha = j w / det */
            double dr = ta * td - tb * tc - w * w, di = -(ta + td) * w;
            double m2 = dr * dr + di * di;
            double scale = fabs(ta) + fabs(tb) + fabs(tc) + fabs(td) + 2.0 * fabs(w);
            double br, bi, ar, ai;
            if (!(sqrt(m2) > f->tiny * scale)) {
                status |= 2;
            }
            br = dr / m2;
            bi = -di / m2;
            ar = -w * bi;
            ai = w * br;
            for (r = 0; r < @NY@; ++r) {
                for (u = 0; u < @NU@; ++u) {
                    double p = f->terms[s][r][u], q = f->terms[s + 1][r][u];
                    gr[r][u] += ar * p + br * q;
                    gi[r][u] += ai * p + bi * q;
                }
            }
        } else {
            status |= @P@_fr_solve_group(f, s, s + size, w);
            for (r = 0; r < @NY@; ++r) {
                for (k = s; k < s + size; ++k) {
                    double ck = f->c[r][k];
                    for (u = 0; u < @NU@; ++u) {
                        gr[r][u] += ck * f->xr[k][u];
                        gi[r][u] += ck * f->xi[k][u];
                    }
                }
            }
        }
    }
    for (r = 0; r < @NY@; ++r) {
        for (u = 0; u < @NU@; ++u) {
            re[r * @NU@ + u] = gr[r][u];
            im[r * @NU@ + u] = gi[r][u];
        }
    }
    return status | @P@_finite(re, @NY@ * @NU@) | @P@_finite(im, @NY@ * @NU@);
}

/* One frequency: Hessenberg form. */
int @P@_freqresp(const @P@_params_t *p, double w, double re[@P@_NY][@P@_NU], double im[@P@_NY][@P@_NU])
{
    @P@_ss_t ss;
    @P@_fr_t f;
    int status;
    if (p == NULL || re == NULL || im == NULL || !(w - w == 0.0)) {
        return 8;
    }
    status = @P@_eval(p, &ss);
    @P@_fr_hessenberg(&f, &ss);
    return status | @P@_fr_eval(&f, w, &re[0][0], &im[0][0]);
}

/* Block-diagonal form from @BD_FROM@ frequencies on, else Hessenberg form. */
int @P@_freqresp_many(const @P@_params_t *p, const double *w, int n, double *re, double *im)
{
    @P@_ss_t ss;
    @P@_fr_t f;
    int status;
    int k;
    if (@P@_bad_frequencies(p, w, n, re, im)) {
        return 8;
    }
    status = @P@_eval(p, &ss);
    if (n >= @BD_FROM@) {
        @P@_fr_block_diagonal(&f, &ss);
    } else {
        @P@_fr_hessenberg(&f, &ss);
    }
    for (k = 0; k < n; ++k) {
        status |= @P@_fr_eval(&f, w[k], re + (size_t)k * @NY@ * @NU@, im + (size_t)k * @NY@ * @NU@);
    }
    return status;
}
"#;

/// The real Schur form of the Hessenberg `t` (`@P@_fr_schur`, 1 if the QR
/// iteration converged), for `NX >= 3`: `@ITMAX@` is `30 max(NX, 10)`.
const SCHUR: &str = r#"
/* Householder reflector I - tau [1; u] [1; u]^T mapping v[0..n) to
   (beta, 0, ..) (LAPACK dlarfg): u into v[1..n), beta into v[0] and *beta;
   returns tau (0 when v[1..n) is zero). */
static double @P@_fr_reflector(double v[3], int n, double *beta)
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

/* The largest k <= i whose sub-diagonal t[k][k-1] is negligible (0 if none
   is; Ahues and Tisseur's test, as dlahqr). */
static int @P@_fr_deflation_point(const @P@_fr_t *f, int i, double small, double ulp)
{
    int k;
    for (k = i; k > 0; --k) {
        double sub = fabs(f->t[k][k - 1]);
        double tst;
        if (sub <= small) {
            break;
        }
        tst = fabs(f->t[k - 1][k - 1]) + fabs(f->t[k][k]);
        if (tst == 0.0) {
            if (k >= 2) {
                tst += fabs(f->t[k - 1][k - 2]);
            }
            if (k < i) {
                tst += fabs(f->t[k + 1][k]);
            }
        }
        if (sub <= ulp * tst) {
            double ab = fmax(sub, fabs(f->t[k - 1][k]));
            double ba = fmin(sub, fabs(f->t[k - 1][k]));
            double diff = fabs(f->t[k - 1][k - 1] - f->t[k][k]);
            double aa = fmax(fabs(f->t[k][k]), diff);
            double bb = fmin(fabs(f->t[k][k]), diff);
            double s = aa + ab;
            if (ba * (ab / s) <= fmax(small, ulp * (bb * (aa / s)))) {
                break;
            }
        }
    }
    return k;
}

/* The two shifts (re1, im1, re2, im2): the eigenvalues of the trailing 2x2
   block of the window l..i (a real pair replaced by twice the one nearer
   t[i][i]), or an exceptional shift every 10 iterations without deflation. */
static void @P@_fr_shifts(const @P@_fr_t *f, int l, int i, int since, double rt[4])
{
    double h11, h12, h21, h22, s, tr, det, rtdisc;
    if (since % 20 == 0) {
        s = fabs(f->t[i][i - 1]) + fabs(f->t[i - 1][i - 2]);
        h11 = 0.75 * s + f->t[i][i];
        h12 = -0.4375 * s;
        h21 = s;
        h22 = h11;
    } else if (since % 10 == 0) {
        s = fabs(f->t[l + 1][l]) + fabs(f->t[l + 2][l + 1]);
        h11 = 0.75 * s + f->t[l][l];
        h12 = -0.4375 * s;
        h21 = s;
        h22 = h11;
    } else {
        h11 = f->t[i - 1][i - 1];
        h21 = f->t[i][i - 1];
        h12 = f->t[i - 1][i];
        h22 = f->t[i][i];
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

/* Where the double-shift step starts: the largest m in l..i-2 at which two
   consecutive sub-diagonals are small enough, and the first column of
   (H - s1)(H - s2) (scaled) at m, into v. */
static int @P@_fr_bulge_start(const @P@_fr_t *f, int l, int i, const double rt[4], double ulp, double v[3])
{
    int m;
    for (m = i - 2; m >= l; --m) {
        double s = fabs(f->t[m][m] - rt[2]) + fabs(rt[3]) + fabs(f->t[m + 1][m]);
        double h21s = f->t[m + 1][m] / s;
        double h00, h11;
        v[0] = h21s * f->t[m][m + 1] + (f->t[m][m] - rt[0]) * ((f->t[m][m] - rt[2]) / s) - rt[1] * (rt[3] / s);
        v[1] = h21s * (f->t[m][m] + f->t[m + 1][m + 1] - rt[0] - rt[2]);
        v[2] = h21s * f->t[m + 2][m + 1];
        s = fabs(v[0]) + fabs(v[1]) + fabs(v[2]);
        v[0] /= s;
        v[1] /= s;
        v[2] /= s;
        if (m == l) {
            break;
        }
        h00 = fabs(f->t[m][m - 1]) * (fabs(v[1]) + fabs(v[2]));
        h11 = fabs(v[0]) * (fabs(f->t[m - 1][m - 1]) + fabs(f->t[m][m]) + fabs(f->t[m + 1][m + 1]));
        if (h00 <= ulp * h11) {
            break;
        }
    }
    return m;
}

/* One implicit double-shift QR step on the window m..i (inside l..i): a
   3x3 (last 2x2) reflector made from v and chased down the sub-diagonal,
   each applied to whole rows and columns of t, to the rows of b and the
   columns of c. */
static void @P@_fr_chase(@P@_fr_t *f, int l, int m, int i, double v[3])
{
    int k, j, r;
    for (k = m; k < i; ++k) {
        int nr = i - k + 1 < 3 ? i - k + 1 : 3;
        double beta, t1, t2, v2;
        if (k > m) {
            for (r = 0; r < nr; ++r) {
                v[r] = f->t[k + r][k - 1];
            }
        }
        t1 = @P@_fr_reflector(v, nr, &beta);
        if (k > m) {
            f->t[k][k - 1] = beta;
            f->t[k + 1][k - 1] = 0.0;
            if (k + 1 < i) {
                f->t[k + 2][k - 1] = 0.0;
            }
        } else if (m > l) {
            /* dlahqr's form of t[k][k-1] = -t[k][k-1], safe when v underflows. */
            f->t[k][k - 1] *= 1.0 - t1;
        }
        v2 = v[1];
        t2 = t1 * v2;
        if (nr == 3) {
            double v3 = v[2], t3 = t1 * v3;
            int last = k + 3 < i ? k + 3 : i;
            for (j = k; j < @NX@; ++j) {
                double s = f->t[k][j] + v2 * f->t[k + 1][j] + v3 * f->t[k + 2][j];
                f->t[k][j] -= s * t1;
                f->t[k + 1][j] -= s * t2;
                f->t[k + 2][j] -= s * t3;
            }
            for (j = 0; j < @NU@; ++j) {
                double s = f->b[k][j] + v2 * f->b[k + 1][j] + v3 * f->b[k + 2][j];
                f->b[k][j] -= s * t1;
                f->b[k + 1][j] -= s * t2;
                f->b[k + 2][j] -= s * t3;
            }
            for (j = 0; j <= last; ++j) {
                double s = f->t[j][k] + v2 * f->t[j][k + 1] + v3 * f->t[j][k + 2];
                f->t[j][k] -= s * t1;
                f->t[j][k + 1] -= s * t2;
                f->t[j][k + 2] -= s * t3;
            }
            for (j = 0; j < @NY@; ++j) {
                double s = f->c[j][k] + v2 * f->c[j][k + 1] + v3 * f->c[j][k + 2];
                f->c[j][k] -= s * t1;
                f->c[j][k + 1] -= s * t2;
                f->c[j][k + 2] -= s * t3;
            }
        } else if (nr == 2) {
            for (j = k; j < @NX@; ++j) {
                double s = f->t[k][j] + v2 * f->t[k + 1][j];
                f->t[k][j] -= s * t1;
                f->t[k + 1][j] -= s * t2;
            }
            for (j = 0; j < @NU@; ++j) {
                double s = f->b[k][j] + v2 * f->b[k + 1][j];
                f->b[k][j] -= s * t1;
                f->b[k + 1][j] -= s * t2;
            }
            for (j = 0; j <= i; ++j) {
                double s = f->t[j][k] + v2 * f->t[j][k + 1];
                f->t[j][k] -= s * t1;
                f->t[j][k + 1] -= s * t2;
            }
            for (j = 0; j < @NY@; ++j) {
                double s = f->c[j][k] + v2 * f->c[j][k + 1];
                f->c[j][k] -= s * t1;
                f->c[j][k + 1] -= s * t2;
            }
        }
    }
}

/* Reduces the Hessenberg t in place to upper quasi-triangular Z^T t Z
   (b <- Z^T b, c <- c Z): every window deflates within @ITMAX@ + 1
   iterations, at most @NX@ windows. Returns 0 if the iteration did not
   converge (t is then still an orthogonally similar Hessenberg matrix). */
static int @P@_fr_schur(@P@_fr_t *f)
{
    const double ulp = 2.220446049250313e-16;
    const double small = 2.2250738585072014e-308 * ((double)@NX@ / ulp);
    int since = 0, i = @NX@ - 1, window, its;
    for (window = 0; window < @NX@; ++window) {
        int l = 0, converged = 0;
        for (its = 0; its <= @ITMAX@; ++its) {
            double rt[4], v[3];
            int m;
            l = @P@_fr_deflation_point(f, i, small, ulp);
            if (l > 0) {
                f->t[l][l - 1] = 0.0;
            }
            if (l + 1 >= i) {
                converged = 1;
                break;
            }
            ++since;
            @P@_fr_shifts(f, l, i, since, rt);
            m = @P@_fr_bulge_start(f, l, i, rt, ulp, v);
            @P@_fr_chase(f, l, m, i, v);
        }
        if (!converged) {
            return 0;
        }
        since = 0;
        if (l < 2) {
            return 1;
        }
        i = l - 1;
    }
    return 1;
}
"#;

/// `@P@_fr_schur` for `NX < 3`: 1x1 and 2x2 matrices are their own
/// quasi-triangular form.
const SCHUR_SMALL: &str = r#"
/* 1x1 and 2x2 matrices are their own quasi-triangular form. */
static int @P@_fr_schur(@P@_fr_t *f)
{
    (void)f;
    return 1;
}
"#;

/// `x . y` in four partial sums: the Hessenberg reduction's right update
/// and the condition estimate's solves.
const DOT: &str = r#"
/* x . y in four partial sums (as the Rust runtime, which vectorises it). */
static double @P@_dot(const double *x, const double *y, int n)
{
    double acc[4] = {0.0, 0.0, 0.0, 0.0};
    double s;
    int i, l;
    for (i = 0; i + 4 <= n; i += 4) {
        for (l = 0; l < 4; ++l) {
            acc[l] += x[i + l] * y[i + l];
        }
    }
    s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (; i < n; ++i) {
        s += x[i] * y[i];
    }
    return s;
}
"#;

/// The argument check of `freqresp_many`.
const BAD_FREQUENCIES: &str = r#"
/* 1 if freqresp_many cannot compute: a null pointer, n < 0 or a frequency
   that is not finite. */
static int @P@_bad_frequencies(const @P@_params_t *p, const double *w, int n, const double *re, const double *im)
{
    int k;
    if (p == NULL || w == NULL || re == NULL || im == NULL || n < 0) {
        return 1;
    }
    for (k = 0; k < n; ++k) {
        if (!(w[k] - w[k] == 0.0)) {
            return 1;
        }
    }
    return 0;
}
"#;

const FREQ_STATIC: &str = r#"
/* No states: G(j w) = D. */
int @P@_freqresp(const @P@_params_t *p, double w, double re[@P@_NY][@P@_NU], double im[@P@_NY][@P@_NU])
{
    @P@_ss_t ss;
    int status;
    int i, j;
    if (p == NULL || re == NULL || im == NULL || !(w - w == 0.0)) {
        return 8;
    }
    status = @P@_eval(p, &ss);
    for (i = 0; i < @NY@; ++i) {
        for (j = 0; j < @NU@; ++j) {
            re[i][j] = ss.d[i][j];
            im[i][j] = 0.0;
        }
    }
    return status;
}

int @P@_freqresp_many(const @P@_params_t *p, const double *w, int n, double *re, double *im)
{
    @P@_ss_t ss;
    int status;
    int i, j, k;
    if (@P@_bad_frequencies(p, w, n, re, im)) {
        return 8;
    }
    status = @P@_eval(p, &ss);
    for (k = 0; k < n; ++k) {
        for (i = 0; i < @NY@; ++i) {
            for (j = 0; j < @NU@; ++j) {
                re[(size_t)k * @NY@ * @NU@ + (size_t)i * @NU@ + j] = ss.d[i][j];
                im[(size_t)k * @NY@ * @NU@ + (size_t)i * @NU@ + j] = 0.0;
            }
        }
    }
    return status;
}

int @P@_discretize(const @P@_params_t *p, double dt, @P@_ss_t *out)
{
    if (p == NULL || out == NULL || !(dt > 0.0 && dt - dt == 0.0)) {
        return 8;
    }
    return @P@_eval(p, out);
}
"#;

const EXPM: &str = r#"
static void @P@_matmul(double a[@N@][@N@], double b[@N@][@N@], double c[@N@][@N@])
{
    int i, j, k;
    for (i = 0; i < @N@; ++i) {
        for (j = 0; j < @N@; ++j) {
            c[i][j] = 0.0;
        }
        for (k = 0; k < @N@; ++k) {
            double aik = a[i][k];
            if (aik != 0.0) {
                for (j = 0; j < @N@; ++j) {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
}

/* Zero-order hold: exp([[A, B], [0, 0]] dt) by Pade-13 scaling and squaring
   (Higham 2005), at most 64 squarings; 2 if |A dt|_1 > 1e12 (the relative
   condition number of the exponential is at least that) or |M|_1 is beyond
   the squarings, 4 if a result is not finite, 8 (nothing computed) unless
   dt is positive and finite. */
int @P@_discretize(const @P@_params_t *p, double dt, @P@_ss_t *out)
{
    static const double b[14] = {
        64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
        1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
        33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0};
    double m[@N@][@N@], a2[@N@][@N@], a4[@N@][@N@], a6[@N@][@N@];
    double u1[@N@][@N@], v1[@N@][@N@], u2[@N@][@N@], v[@N@][@N@];
    double norm = 0.0, lead_norm = 0.0, scale = 1.0;
    int status, sq = 0, i, j, k;
    if (p == NULL || out == NULL || !(dt > 0.0 && dt - dt == 0.0)) {
        return 8;
    }
    status = @P@_eval(p, out);
    for (i = 0; i < @N@; ++i) {
        for (j = 0; j < @N@; ++j) {
            m[i][j] = 0.0;
        }
    }
    for (i = 0; i < @NX@; ++i) {
        for (j = 0; j < @NX@; ++j) {
            m[i][j] = out->a[i][j] * dt;
        }
        for (j = 0; j < @NU@; ++j) {
            m[i][@NX@ + j] = out->b[i][j] * dt;
        }
    }
    for (j = 0; j < @N@; ++j) {
        double s = 0.0, s_lead = 0.0;
        for (i = 0; i < @N@; ++i) {
            s += fabs(m[i][j]);
            if (i < @NX@ && j < @NX@) {
                s_lead += fabs(m[i][j]);
            }
        }
        if (s > norm) {
            norm = s;
        }
        if (s_lead > lead_norm) {
            lead_norm = s_lead;
        }
    }
    if (lead_norm > @LIMIT@) {
        status |= 2;
    }
    for (k = 0; k < 64; ++k) {
        if (norm * scale > 5.371920351148152) {
            scale *= 0.5;
            ++sq;
        }
    }
    if (norm * scale > 5.371920351148152) {
        status |= 2;
    }
    for (i = 0; i < @N@; ++i) {
        for (j = 0; j < @N@; ++j) {
            m[i][j] *= scale;
        }
    }
    @P@_matmul(m, m, a2);
    @P@_matmul(a2, a2, a4);
    @P@_matmul(a4, a2, a6);
    for (i = 0; i < @N@; ++i) {
        for (j = 0; j < @N@; ++j) {
            u1[i][j] = b[13] * a6[i][j] + b[11] * a4[i][j] + b[9] * a2[i][j];
            v1[i][j] = b[12] * a6[i][j] + b[10] * a4[i][j] + b[8] * a2[i][j];
        }
    }
    @P@_matmul(a6, u1, u2);
    @P@_matmul(a6, v1, v);
    for (i = 0; i < @N@; ++i) {
        for (j = 0; j < @N@; ++j) {
            u2[i][j] += b[7] * a6[i][j] + b[5] * a4[i][j] + b[3] * a2[i][j];
            v[i][j] += b[6] * a6[i][j] + b[4] * a4[i][j] + b[2] * a2[i][j];
        }
        u2[i][i] += b[1];
        v[i][i] += b[0];
    }
    @P@_matmul(m, u2, u1); /* u1 = U */
    for (i = 0; i < @N@; ++i) {
        for (j = 0; j < @N@; ++j) {
            a2[i][j] = v[i][j] - u1[i][j]; /* V - U */
            a4[i][j] = v[i][j] + u1[i][j]; /* V + U, becomes R */
        }
    }
    status |= @P@_lu_@N@_@N@(a2, a4);
    for (k = 0; k < 64; ++k) {
        if (k < sq) {
            @P@_matmul(a4, a4, a6);
            for (i = 0; i < @N@; ++i) {
                for (j = 0; j < @N@; ++j) {
                    a4[i][j] = a6[i][j];
                }
            }
        }
    }
    for (i = 0; i < @NX@; ++i) {
        for (j = 0; j < @NX@; ++j) {
            out->a[i][j] = a4[i][j];
        }
        for (j = 0; j < @NU@; ++j) {
            out->b[i][j] = a4[i][@NX@ + j];
        }
    }
    return status | @P@_finite(&out->a[0][0], @NX@ * @NX@) | @P@_finite(&out->b[0][0], @NX@ * @NU@);
}
"#;

/// `[A B; C D] += [B2; D12] w` over the nonzero terms, inside `eval`: the
/// rows of `[A B]` and those of `[C D]` in two loops (a model without
/// states has no loop over state rows), each range of columns (those of
/// `x`, then those of `u`, in `cols`) only where it is not empty. No
/// branch is dead, so no index in it can be out of bounds: gcc checks
/// array bounds at -O2 in dead branches too.
fn out_product(s: &mut String, plan: &Plan, product: &OutputProduct) {
    let p = plan.name.as_str();
    let (nx, nk, nkx) = (plan.nx, plan.nk(), product.nk_x);
    // Only the entries written here can be non-finite (the constant part
    // was checked at generation).
    let _ = writeln!(
        s,
        "    {{\n        double acc[{nk}];\n        int finite = 1;"
    );
    entries(s, &product.cols);
    entries(s, &product.terms);
    let minus_nx = if nx > 0 {
        format!(" - {nx}")
    } else {
        String::new()
    };
    for (rows, x_part, u_part) in [
        (&product.state_rows, "a", "b"),
        (&product.output_rows, "c", "d"),
    ] {
        if rows.is_empty() {
            continue;
        }
        // Rows of the matrix written (`[A B]` or `[C D]`), not of `[xd; y]`.
        entries(s, rows);
        let _ = writeln!(
            s,
            "        for (i = 0; i < {n}; ++i) {{\n            const int row = {table}[i].row;\n            \
             for (c = 0; c < {nk}; ++c) {{\n                acc[c] = 0.0;\n            }}\n            \
             for (j = {table}[i].first; j < {table}[i].end; ++j) {{\n                {p}_axpy({nk}, out_terms[j].v, w[out_terms[j].j], acc);\n            }}",
            n = rows.len(),
            table = rows.name
        );
        if nkx > 0 {
            let _ = writeln!(
                s,
                "            for (c = 0; c < {nkx}; ++c) {{\n                double *e = &out->{x_part}[row][cols[c].c];\n                \
                 *e += acc[c];\n                finite &= *e - *e == 0.0;\n            }}"
            );
        }
        if nk > nkx {
            let _ = writeln!(
                s,
                "            for (c = {nkx}; c < {nk}; ++c) {{\n                double *e = &out->{u_part}[row][cols[c].c{minus_nx}];\n                \
                 *e += acc[c];\n                finite &= *e - *e == 0.0;\n            }}"
            );
        }
        s.push_str("        }\n");
    }
    s.push_str("        if (!finite) {\n            status |= 4;\n        }\n    }\n");
}

pub(crate) fn emit(plan: &Plan) -> (String, String) {
    let (nx, nu, ny, nw) = (plan.nx, plan.nu, plan.ny, plan.nw);
    let np = plan.params.len();
    let nb = plan.blocks.len();
    let p = plan.name.as_str();
    let fill = |t: &str| {
        t.replace("@P@", p)
            .replace("@NX@", &nx.to_string())
            .replace("@NU@", &nu.to_string())
            .replace("@NY@", &ny.to_string())
            .replace("@N@", &(nx + nu).to_string())
            .replace("@LIMIT@", &lit(CONDITION_LIMIT))
    };

    // Header.
    let guard = format!("{}_H", p.to_ascii_uppercase());
    let mut h = String::new();
    let _ = writeln!(
        h,
        "/* Generated by `sdt codegen` from model `{p}` (CODEGEN.md); do not edit.\n   \
         {nx} states, {nu} inputs, {ny} outputs, {np} parameters; LFT with {nw} occurrences in {nb} blocks. */\n\
         #ifndef {guard}\n#define {guard}\n\n#include <stddef.h>\n#include <stdint.h>\n#include <math.h>\n\n\
         #ifdef __cplusplus\nextern \"C\" {{\n#endif\n"
    );
    let _ = writeln!(
        h,
        "#define {p}_NX {nx}\n#define {p}_NU {nu}\n#define {p}_NY {ny}\n#define {p}_NP {np}\n"
    );
    h.push_str(
        "/* Parameter values (SI; radians for angles), declaration order. */\ntypedef struct {\n",
    );
    for q in &plan.params {
        let _ = writeln!(
            h,
            "    double {}; /* nominal {}, range [{}, {}]{} */",
            q.name,
            q.nominal,
            q.lo,
            q.hi,
            if q.angle { ", rad" } else { "" }
        );
    }
    if np == 0 {
        h.push_str("    char unused; /* no parameters (ISO C has no empty structs) */\n");
    }
    let _ = writeln!(h, "}} {p}_params_t;\n");
    let (ax, note) = if nx == 0 {
        (
            "1".to_string(),
            " /* no states: placeholders (ISO C has no zero-size arrays) */",
        )
    } else {
        (format!("{p}_NX"), "")
    };
    let _ = writeln!(
        h,
        "typedef struct {{{note}\n    double a[{ax}][{ax}];\n    double b[{ax}][{p}_NU];\n    double c[{p}_NY][{ax}];\n    double d[{p}_NY][{p}_NU];\n}} {p}_ss_t;\n"
    );
    let _ = writeln!(
        h,
        "typedef struct {{\n    const char *name;\n    double nominal;\n    double lo;\n    double hi;\n    int angle;       /* 1: the model depends on tan(theta / 4) */\n    int occurrences; /* in the LFT; 0: the model does not depend on it */\n}} {p}_param_info_t;\n"
    );
    if np > 0 {
        let _ = writeln!(h, "extern const {p}_param_info_t {p}_param_info[{p}_NP];");
    }
    let _ = writeln!(
        h,
        "extern const char *const {p}_input_names[{p}_NU];\nextern const char *const {p}_output_names[{p}_NY];\n\n\
         void {p}_params_nominal({p}_params_t *p);\n\
         /* Every function below returns a status: bit flags combined by OR, 0 on success. */\n\
         /* A parameter lies outside its declared range (the model is still evaluated). */\n\
         #define {p}_OUT_OF_RANGE 1\n\
         /* Singular or ill-conditioned: a loop solve whose condition estimate exceeds 1e12, or j w at a pole. */\n\
         #define {p}_SINGULAR 2\n\
         /* A result is not finite. */\n\
         #define {p}_NOT_FINITE 4\n\
         /* A bad argument (dt <= 0 or not finite, n < 0, a null pointer, a non-finite frequency): nothing is computed. */\n\
         #define {p}_BAD_ARGUMENT 8\n\n\
         int  {p}_eval(const {p}_params_t *p, {p}_ss_t *out);\n\
         /* G(j w) = C (j w I - A)^-1 B + D at one frequency w (rad/s), real and imaginary parts. */\n\
         int  {p}_freqresp(const {p}_params_t *p, double w, double re[{p}_NY][{p}_NU], double im[{p}_NY][{p}_NU]);\n\
         /* The same at n frequencies; re and im point to n * NY * NU doubles, frequency-major. */\n\
         int  {p}_freqresp_many(const {p}_params_t *p, const double *w, int n, double *re, double *im);\n\
         /* Zero-order-hold discretisation with step dt (s): out->a, out->b hold Ad, Bd; c, d unchanged. */\n\
         int  {p}_discretize(const {p}_params_t *p, double dt, {p}_ss_t *out);\n\n\
         #ifdef __cplusplus\n}}\n#endif\n\n#endif /* {guard} */"
    );

    // Source.
    let mut s = String::new();
    let _ = writeln!(s, "/* Generated by `sdt codegen` from model `{p}` (CODEGEN.md); do not edit. */\n#include \"{p}.h\"\n");
    if np > 0 {
        let _ = writeln!(s, "const {p}_param_info_t {p}_param_info[{p}_NP] = {{");
        for q in &plan.params {
            let _ = writeln!(
                s,
                "    {{{}, {}, {}, {}, {}, {}}},",
                c_string(&q.name),
                lit(q.nominal),
                lit(q.lo),
                lit(q.hi),
                i32::from(q.angle),
                q.occurrences
            );
        }
        s.push_str("};\n\n");
    }
    let names = |v: &[String]| v.iter().map(|n| c_string(n)).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        s,
        "const char *const {p}_input_names[{p}_NU] = {{{}}};",
        names(&plan.inputs)
    );
    let _ = writeln!(
        s,
        "const char *const {p}_output_names[{p}_NY] = {{{}}};\n",
        names(&plan.outputs)
    );
    for k in &plan.constants {
        matrix(&mut s, &format!("{p}_{}", k.name), &k.values);
    }

    let _ = writeln!(
        s,
        "\nvoid {p}_params_nominal({p}_params_t *p)\n{{\n    if (p == NULL) {{\n        return;\n    }}"
    );
    for q in &plan.params {
        let _ = writeln!(s, "    p->{} = {};", q.name, lit(q.nominal));
    }
    if np == 0 {
        s.push_str("    p->unused = 0;\n");
    }
    s.push_str("}\n");
    let _ = writeln!(
        s,
        "\nstatic int {p}_status(const {p}_params_t *p)\n{{\n    int status = 0;"
    );
    for q in &plan.params {
        let _ = writeln!(
            s,
            "    if (!(p->{0} >= {1} && p->{0} <= {2})) {{\n        status |= 1;\n    }}",
            q.name,
            lit(q.lo),
            lit(q.hi)
        );
    }
    if np == 0 {
        s.push_str("    (void)p;\n");
    }
    s.push_str("    return status;\n}\n");

    // LU kernels: one per SCC size (K = NC), one for the exponential; the
    // kernels of one size (with the estimator's) once.
    let nk_w = plan.nk().max(1);
    let mut lus: Vec<(usize, usize)> = plan.scc_sizes().into_iter().map(|sz| (sz, nk_w)).collect();
    if nx > 0 {
        lus.push((nx + nu, nx + nu));
    }
    lus.sort_unstable();
    lus.dedup();
    let sized = |t: &str, sz: usize, k: usize| {
        fill(t)
            .replace("@S@", &sz.to_string())
            .replace("@K@", &k.to_string())
    };
    let mut sizes: Vec<usize> = lus.iter().map(|&(sz, _)| sz).collect();
    sizes.dedup();
    s.push_str(&fill(DOT));
    for &sz in &sizes {
        s.push_str(&sized(LU_SIZE, sz, 1));
    }
    for &(sz, k) in &lus {
        s.push_str(&sized(LU_SOLVE, sz, k));
        s.push_str(&sized(LU_DRIVER, sz, k));
    }

    // y += a x, the terms of the loop solve and of the output product.
    let _ = writeln!(
        s,
        "\nstatic void {p}_axpy(int n, double a, const double *x, double *y)\n{{\n    int k;\n    \
         for (k = 0; k < n; ++k) {{\n        y[k] += a * x[k];\n    }}\n}}"
    );

    // 4 unless every value is finite (the same test as the Rust runtime's).
    let _ = writeln!(
        s,
        "\n/* 4 if one of the n values at x is not finite (x - x is then NaN), else 0;\n   \
         one pass without early exit, so that it vectorises. */\n\
         static int {p}_finite(const double *x, int n)\n{{\n    int finite = 1;\n    int k;\n    \
         for (k = 0; k < n; ++k) {{\n        finite &= x[k] - x[k] == 0.0;\n    }}\n    return finite ? 0 : 4;\n}}"
    );

    // eval
    let nk = plan.nk();
    // ISO C has no zero-size arrays: W keeps at least one (unused) column.
    let nk_alloc = nk.max(1);
    let _ = writeln!(s, "\nint {p}_eval(const {p}_params_t *p, {p}_ss_t *out)\n{{\n    int status;\n    int i, j, c;");
    if nb > 0 {
        let _ = writeln!(s, "    double d[{nb}];");
    }
    if nw > 0 {
        let _ = writeln!(
            s,
            "    /* w = Delta (I - D22 Delta)^-1 [C2 D21], one row per occurrence, on the\n       \
             columns cols of [x; u] (the others are zero). */\n    double w[{nw}][{nk_alloc}];"
        );
    }
    // Nothing is read before the pointers are checked. Not every model uses all of them (ISO C warns on unused ones).
    let _ = writeln!(
        s,
        "    (void)i;\n    (void)j;\n    (void)c;\n    (void){p}_axpy;\n    (void){p}_dot;\n    (void){p}_finite;\n    \
         if (p == NULL || out == NULL) {{\n        return 8;\n    }}\n    status = {p}_status(p);"
    );
    for (k, b) in plan.blocks.iter().enumerate() {
        let q = &plan.params[b.param];
        let v = if q.angle {
            format!("tan(p->{} / 4.0)", q.name)
        } else {
            format!("p->{}", q.name)
        };
        let _ = writeln!(
            s,
            "    d[{k}] = ({v} - {}) / {};",
            lit(b.center),
            lit(b.half_width)
        );
    }
    for step in &plan.steps {
        match step {
            Step::Row {
                occurrence: i,
                block,
                self_coef,
                init,
                deps,
            } => {
                let _ = writeln!(s, "    {{\n        /* occurrence {i} */\n        double t[{nk_alloc}];\n        double g;");
                entries(&mut s, init);
                entries(&mut s, deps);
                let _ = writeln!(
                    s,
                    "        for (c = 0; c < {nk}; ++c) {{\n            t[c] = 0.0;\n        }}"
                );
                if !init.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            t[init[i].k] = init[i].v;\n        }}", init.len());
                }
                if !deps.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            {p}_axpy({nk}, deps[i].v, w[deps[i].j], t);\n        }}", deps.len());
                }
                if let Some(self_coef) = self_coef {
                    let _ = writeln!(
                        s,
                        "        g = 1.0 - {} * d[{block}];\n        if (g == 0.0) {{\n            status |= 2;\n        }}\n        g = d[{block}] / g;",
                        lit(*self_coef)
                    );
                } else {
                    let _ = writeln!(s, "        g = d[{block}];");
                }
                let _ = writeln!(s, "        for (c = 0; c < {nk}; ++c) {{\n            w[{i}][c] = g * t[c];\n        }}\n    }}");
            }
            Step::Loop {
                occurrences,
                lu,
                init,
                deps,
                solved,
            } => {
                let sz = occurrences.len();
                let _ = writeln!(
                    s,
                    "    {{\n        /* {sz} occurrences that depend on one another: (I - D22 Delta) t = r\n           over them, then w = Delta t */\n        double l[{sz}][{sz}];\n        double t[{sz}][{nk_alloc}];"
                );
                for t in [lu, init, deps, solved] {
                    entries(&mut s, t);
                }
                let _ = writeln!(
                    s,
                    "        for (i = 0; i < {sz}; ++i) {{\n            for (j = 0; j < {sz}; ++j) {{\n                l[i][j] = i == j ? 1.0 : 0.0;\n            }}\n            \
                     for (c = 0; c < {nk}; ++c) {{\n                t[i][c] = 0.0;\n            }}\n        }}"
                );
                if !lu.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            l[loop[i].a][loop[i].b] -= loop[i].v * d[loop[i].k];\n        }}", lu.len());
                }
                if !init.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            t[init[i].a][init[i].k] = init[i].v;\n        }}", init.len());
                }
                if !deps.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            {p}_axpy({nk}, deps[i].v, w[deps[i].j], t[deps[i].a]);\n        }}", deps.len());
                }
                let _ = writeln!(
                    s,
                    "        status |= {p}_lu_{sz}_{nk_alloc}(l, t);\n        \
                     for (i = 0; i < {sz}; ++i) {{\n            for (c = 0; c < {nk}; ++c) {{\n                w[solved[i].i][c] = d[solved[i].k] * t[i][c];\n            }}\n        }}\n    }}"
                );
            }
        }
    }
    s.push_str("    /* [A B; C D] = [A0 B0; C0 D0] + [B2; D12] w (nonzero terms only) */\n");
    if nx > 0 {
        let _ = writeln!(
            s,
            "    for (i = 0; i < {nx}; ++i) {{\n        for (j = 0; j < {nx}; ++j) {{\n            out->a[i][j] = {p}_A0[i][j];\n        }}\n        \
             for (j = 0; j < {nu}; ++j) {{\n            out->b[i][j] = {p}_B0[i][j];\n        }}\n    }}\n    \
             for (i = 0; i < {ny}; ++i) {{\n        for (j = 0; j < {nx}; ++j) {{\n            out->c[i][j] = {p}_C0[i][j];\n        }}\n    }}"
        );
    } else {
        s.push_str("    out->a[0][0] = 0.0;\n    for (j = 0; j < ");
        let _ = writeln!(
            s,
            "{nu}; ++j) {{\n        out->b[0][j] = 0.0;\n    }}\n    for (i = 0; i < {ny}; ++i) {{\n        out->c[i][0] = 0.0;\n    }}"
        );
    }
    let _ = writeln!(
        s,
        "    for (i = 0; i < {ny}; ++i) {{\n        for (j = 0; j < {nu}; ++j) {{\n            out->d[i][j] = {p}_D0[i][j];\n        }}\n    }}"
    );
    if let Some(product) = &plan.output {
        out_product(&mut s, plan, product);
    }
    s.push_str("    return status;\n}\n");

    s.push_str(&fill(BAD_FREQUENCIES));
    if nx > 0 {
        let schur = if nx >= 3 {
            SCHUR.replace("@ITMAX@", &(30 * nx.max(10)).to_string())
        } else {
            SCHUR_SMALL.to_string()
        };
        s.push_str(
            &fill(&FREQ.replace("@SCHUR@", &schur))
                .replace("@BD_FROM@", &BLOCK_DIAGONAL_FROM.to_string()),
        );
        s.push_str(&fill(EXPM));
    } else {
        s.push_str(&fill(FREQ_STATIC));
    }
    (h, s)
}
