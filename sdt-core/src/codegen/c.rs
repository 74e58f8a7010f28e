//! The C99 back end: `NAME.h` and `NAME.c` (CODEGEN.md). The kernels
//! (LU, Hessenberg frequency response, Pade-13 exponential) are the same
//! algorithms as the Rust runtime crate `sdt-generated`, emitted per model
//! with the model's sizes as literal loop bounds.
//!
//! ISO C has no zero-size arrays: a model without states keeps `NAME_NX`
//! at 0 but sizes the state arrays of `NAME_ss_t` 1 (unused placeholders),
//! and a model without parameters has one unused `char` in `NAME_params_t`.

use std::fmt::Write;

use super::{lit, Plan, Step};

fn table(
    s: &mut String,
    name: &str,
    m: &nalgebra::DMatrix<f64>,
    r0: usize,
    c0: usize,
    rows: usize,
    cols: usize,
) {
    if rows == 0 || cols == 0 {
        return;
    }
    let _ = writeln!(s, "static const double {name}[{rows}][{cols}] = {{");
    for i in 0..rows {
        let row: Vec<String> = (0..cols).map(|j| lit(m[(r0 + i, c0 + j)])).collect();
        let _ = writeln!(s, "    {{{}}},", row.join(", "));
    }
    s.push_str("};\n");
}

fn accumulate(
    s: &mut String,
    indent: &str,
    lhs: &str,
    n: usize,
    off: usize,
    terms: &[(usize, f64)],
) {
    if n == 0 {
        return;
    }
    for chunk in terms.chunks(4) {
        let sum: Vec<String> = chunk
            .iter()
            .map(|&(j, k)| {
                if off == 0 {
                    format!("{} * w[{j}][c]", lit(k))
                } else {
                    format!("{} * w[{j}][{off} + c]", lit(k))
                }
            })
            .collect();
        let _ = writeln!(
            s,
            "{indent}for (c = 0; c < {n}; ++c) {{\n{indent}    {lhs}[c] += {};\n{indent}}}",
            sum.join(" + ")
        );
    }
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

const LU: &str = r#"
/* a x = b in place (b becomes x), LU with partial pivoting; 2 if a pivot is zero. */
static int @P@_lu_@S@_@K@(double a[@S@][@S@], double b[@S@][@K@])
{
    int status = 0;
    int i, j, k, c;
    for (k = 0; k < @S@; ++k) {
        int piv = k;
        double big = fabs(a[k][k]);
        double inv;
        for (i = k + 1; i < @S@; ++i) {
            if (fabs(a[i][k]) > big) {
                big = fabs(a[i][k]);
                piv = i;
            }
        }
        if (piv != k) {
            for (j = 0; j < @S@; ++j) {
                double x = a[k][j];
                a[k][j] = a[piv][j];
                a[piv][j] = x;
            }
            for (j = 0; j < @K@; ++j) {
                double x = b[k][j];
                b[k][j] = b[piv][j];
                b[piv][j] = x;
            }
        }
        if (a[k][k] == 0.0) {
            status = 2;
        }
        inv = 1.0 / a[k][k];
        for (i = k + 1; i < @S@; ++i) {
            double l = a[i][k] * inv;
            if (l != 0.0) {
                for (j = k + 1; j < @S@; ++j) {
                    a[i][j] -= l * a[k][j];
                }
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
    return status;
}
"#;

const FREQ: &str = r#"
/* H = Q^T A Q upper Hessenberg (Householder), Q^T B, C Q; then per
   frequency O(NX^2 NU): elimination of the sub-diagonal with pivoting
   between adjacent rows, back substitution, G = C Q X + D. */
typedef struct {
    double h[@NX@][@NX@];
    double qb[@NX@][@NU@];
    double cq[@NY@][@NX@];
    double d[@NY@][@NU@];
    double tiny;
    double ur[@NX@][@NX@];
    double ui[@NX@][@NX@];
    double xr[@NX@][@NU@];
    double xi[@NX@][@NU@];
} @P@_fr_t;

static void @P@_fr_setup(@P@_fr_t *f, const @P@_ss_t *ss)
{
    double v[@NX@];
    double scale = 2.2250738585072014e-308;
    int i, j, k;
    for (i = 0; i < @NX@; ++i) {
        for (j = 0; j < @NX@; ++j) {
            f->h[i][j] = ss->a[i][j];
        }
        for (j = 0; j < @NU@; ++j) {
            f->qb[i][j] = ss->b[i][j];
        }
    }
    for (i = 0; i < @NY@; ++i) {
        for (j = 0; j < @NX@; ++j) {
            f->cq[i][j] = ss->c[i][j];
        }
        for (j = 0; j < @NU@; ++j) {
            f->d[i][j] = ss->d[i][j];
        }
    }
    for (k = 0; k + 2 < @NX@; ++k) {
        double norm2 = 0.0, x0, tail, norm, alpha, beta;
        for (i = k + 1; i < @NX@; ++i) {
            norm2 += f->h[i][k] * f->h[i][k];
        }
        x0 = f->h[k + 1][k];
        tail = norm2 - x0 * x0;
        if (tail == 0.0) {
            continue;
        }
        norm = sqrt(norm2);
        alpha = x0 >= 0.0 ? -norm : norm;
        for (i = 0; i < @NX@; ++i) {
            v[i] = i > k ? f->h[i][k] : 0.0;
        }
        v[k + 1] = x0 - alpha;
        beta = 2.0 / (tail + v[k + 1] * v[k + 1]);
        for (j = k; j < @NX@; ++j) {
            double s = 0.0;
            for (i = k + 1; i < @NX@; ++i) {
                s += v[i] * f->h[i][j];
            }
            s *= beta;
            for (i = k + 1; i < @NX@; ++i) {
                f->h[i][j] -= s * v[i];
            }
        }
        for (j = 0; j < @NU@; ++j) {
            double s = 0.0;
            for (i = k + 1; i < @NX@; ++i) {
                s += v[i] * f->qb[i][j];
            }
            s *= beta;
            for (i = k + 1; i < @NX@; ++i) {
                f->qb[i][j] -= s * v[i];
            }
        }
        for (i = 0; i < @NX@; ++i) {
            double s = 0.0;
            for (j = k + 1; j < @NX@; ++j) {
                s += f->h[i][j] * v[j];
            }
            s *= beta;
            for (j = k + 1; j < @NX@; ++j) {
                f->h[i][j] -= s * v[j];
            }
        }
        for (i = 0; i < @NY@; ++i) {
            double s = 0.0;
            for (j = k + 1; j < @NX@; ++j) {
                s += f->cq[i][j] * v[j];
            }
            s *= beta;
            for (j = k + 1; j < @NX@; ++j) {
                f->cq[i][j] -= s * v[j];
            }
        }
        f->h[k + 1][k] = alpha;
        for (i = k + 2; i < @NX@; ++i) {
            f->h[i][k] = 0.0;
        }
    }
    for (i = 0; i < @NX@; ++i) {
        for (j = 0; j < @NX@; ++j) {
            if (fabs(f->h[i][j]) > scale) {
                scale = fabs(f->h[i][j]);
            }
        }
    }
    f->tiny = scale * 2.220446049250313e-16;
}

/* G(j w) into re, im (NY x NU, row-major); 2 if j w is numerically a pole. */
static int @P@_fr_eval(@P@_fr_t *f, double w, double *re, double *im)
{
    double cr[@NX@], ci[@NX@], br[@NU@], bi[@NU@];
    int status = (w - w == 0.0) ? 0 : 2;
    int i, j, k, c;
    for (j = 0; j < @NX@; ++j) {
        cr[j] = -f->h[0][j];
        ci[j] = 0.0;
    }
    ci[0] = w;
    for (c = 0; c < @NU@; ++c) {
        br[c] = f->qb[0][c];
        bi[c] = 0.0;
    }
    for (k = 0; k + 1 < @NX@; ++k) {
        double sub = -f->h[k + 1][k];
        double piv2 = cr[k] * cr[k] + ci[k] * ci[k];
        if (sub * sub > piv2) {
            double lr = cr[k] / sub, li = ci[k] / sub;
            for (j = k; j < @NX@; ++j) {
                f->ur[k][j] = -f->h[k + 1][j];
                f->ui[k][j] = 0.0;
            }
            f->ui[k][k + 1] = w;
            for (j = k + 1; j < @NX@; ++j) {
                double pr = f->ur[k][j], pi = f->ui[k][j];
                cr[j] -= lr * pr - li * pi;
                ci[j] -= lr * pi + li * pr;
            }
            for (c = 0; c < @NU@; ++c) {
                double pr = f->qb[k + 1][c];
                f->xr[k][c] = pr;
                f->xi[k][c] = 0.0;
                br[c] -= lr * pr;
                bi[c] -= li * pr;
            }
        } else {
            double lr = sub * cr[k] / piv2, li = -sub * ci[k] / piv2;
            for (j = k; j < @NX@; ++j) {
                f->ur[k][j] = cr[j];
                f->ui[k][j] = ci[j];
            }
            for (c = 0; c < @NU@; ++c) {
                f->xr[k][c] = br[c];
                f->xi[k][c] = bi[c];
            }
            for (j = k + 1; j < @NX@; ++j) {
                double pr = cr[j], pi = ci[j];
                cr[j] = -f->h[k + 1][j] - (lr * pr - li * pi);
                ci[j] = -(lr * pi + li * pr);
            }
            ci[k + 1] += w;
            for (c = 0; c < @NU@; ++c) {
                double pr = br[c], pi = bi[c];
                br[c] = f->qb[k + 1][c] - (lr * pr - li * pi);
                bi[c] = -(lr * pi + li * pr);
            }
        }
    }
    for (j = 0; j < @NX@; ++j) {
        f->ur[@NX@ - 1][j] = cr[j];
        f->ui[@NX@ - 1][j] = ci[j];
    }
    for (c = 0; c < @NU@; ++c) {
        f->xr[@NX@ - 1][c] = br[c];
        f->xi[@NX@ - 1][c] = bi[c];
    }
    for (i = @NX@ - 1; i >= 0; --i) {
        double sr[@NU@], si[@NU@];
        double pr = f->ur[i][i], pi = f->ui[i][i], m2, qr, qi;
        for (c = 0; c < @NU@; ++c) {
            sr[c] = f->xr[i][c];
            si[c] = f->xi[i][c];
        }
        for (j = i + 1; j < @NX@; ++j) {
            double a = f->ur[i][j], b = f->ui[i][j];
            for (c = 0; c < @NU@; ++c) {
                sr[c] -= a * f->xr[j][c] - b * f->xi[j][c];
                si[c] -= a * f->xi[j][c] + b * f->xr[j][c];
            }
        }
        m2 = pr * pr + pi * pi;
        if (sqrt(m2) <= f->tiny) {
            status = 2;
        }
        qr = pr / m2;
        qi = -pi / m2;
        for (c = 0; c < @NU@; ++c) {
            f->xr[i][c] = sr[c] * qr - si[c] * qi;
            f->xi[i][c] = sr[c] * qi + si[c] * qr;
        }
    }
    for (i = 0; i < @NY@; ++i) {
        double gr[@NU@], gi[@NU@];
        for (c = 0; c < @NU@; ++c) {
            gr[c] = f->d[i][c];
            gi[c] = 0.0;
        }
        for (k = 0; k < @NX@; ++k) {
            double q = f->cq[i][k];
            for (c = 0; c < @NU@; ++c) {
                gr[c] += q * f->xr[k][c];
                gi[c] += q * f->xi[k][c];
            }
        }
        for (c = 0; c < @NU@; ++c) {
            re[i * @NU@ + c] = gr[c];
            im[i * @NU@ + c] = gi[c];
        }
    }
    return status;
}

int @P@_freqresp(const @P@_params_t *p, double w, double re[@P@_NY][@P@_NU], double im[@P@_NY][@P@_NU])
{
    @P@_ss_t ss;
    @P@_fr_t f;
    int status = @P@_eval(p, &ss);
    int s2;
    @P@_fr_setup(&f, &ss);
    s2 = @P@_fr_eval(&f, w, &re[0][0], &im[0][0]);
    return s2 > status ? s2 : status;
}

int @P@_freqresp_many(const @P@_params_t *p, const double *w, int n, double *re, double *im)
{
    @P@_ss_t ss;
    @P@_fr_t f;
    int status = @P@_eval(p, &ss);
    int k;
    @P@_fr_setup(&f, &ss);
    for (k = 0; k < n; ++k) {
        int s2 = @P@_fr_eval(&f, w[k], re + (size_t)k * @NY@ * @NU@, im + (size_t)k * @NY@ * @NU@);
        if (s2 > status) {
            status = s2;
        }
    }
    return status;
}
"#;

const FREQ_STATIC: &str = r#"
/* No states: G(j w) = D. */
int @P@_freqresp(const @P@_params_t *p, double w, double re[@P@_NY][@P@_NU], double im[@P@_NY][@P@_NU])
{
    @P@_ss_t ss;
    int status = @P@_eval(p, &ss);
    int i, j;
    for (i = 0; i < @NY@; ++i) {
        for (j = 0; j < @NU@; ++j) {
            re[i][j] = ss.d[i][j];
            im[i][j] = 0.0;
        }
    }
    return (w - w == 0.0) ? status : 2;
}

int @P@_freqresp_many(const @P@_params_t *p, const double *w, int n, double *re, double *im)
{
    @P@_ss_t ss;
    int status = @P@_eval(p, &ss);
    int i, j, k;
    for (k = 0; k < n; ++k) {
        if (!(w[k] - w[k] == 0.0)) {
            status = 2;
        }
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
    int status = @P@_eval(p, out);
    return (dt - dt == 0.0) ? status : 2;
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
   (Higham 2005), at most 64 squarings. */
int @P@_discretize(const @P@_params_t *p, double dt, @P@_ss_t *out)
{
    static const double b[14] = {
        64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
        1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
        33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0};
    double m[@N@][@N@], a2[@N@][@N@], a4[@N@][@N@], a6[@N@][@N@];
    double u1[@N@][@N@], v1[@N@][@N@], u2[@N@][@N@], v[@N@][@N@];
    double norm = 0.0, scale = 1.0;
    int status = @P@_eval(p, out);
    int s2, sq = 0, i, j, k;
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
        double s = 0.0;
        for (i = 0; i < @N@; ++i) {
            s += fabs(m[i][j]);
        }
        if (s > norm) {
            norm = s;
        }
    }
    if (!(norm - norm == 0.0) || !(dt - dt == 0.0)) {
        status = 2;
    }
    for (k = 0; k < 64; ++k) {
        if (norm * scale > 5.371920351148152) {
            scale *= 0.5;
            ++sq;
        }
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
    s2 = @P@_lu_@N@_@N@(a2, a4);
    if (s2 > status) {
        status = s2;
    }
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
    return status;
}
"#;

pub(crate) fn emit(plan: &Plan) -> (String, String) {
    let (nx, nu, ny, nw, nc) = (plan.nx, plan.nu, plan.ny, plan.nw, plan.nc());
    let np = plan.params.len();
    let nb = plan.blocks.len();
    let p = plan.name.as_str();
    let fill = |t: &str| {
        t.replace("@P@", p)
            .replace("@NX@", &nx.to_string())
            .replace("@NU@", &nu.to_string())
            .replace("@NY@", &ny.to_string())
            .replace("@N@", &(nx + nu).to_string())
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
         /* 0 on success; 1 if a parameter lies outside its range (the model is still evaluated);\n   \
         2 if a pivot vanished (a singular loop, or j w a pole): results may be non-finite. */\n\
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
    table(&mut s, &format!("{p}_A0"), &plan.m0, 0, 0, nx, nx);
    table(&mut s, &format!("{p}_B0"), &plan.m0, 0, nx, nx, nu);
    table(&mut s, &format!("{p}_C0"), &plan.m0, nx, 0, ny, nx);
    table(&mut s, &format!("{p}_D0"), &plan.m0, nx, nx, ny, nu);

    let _ = writeln!(s, "\nvoid {p}_params_nominal({p}_params_t *p)\n{{");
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
            "    if (!(p->{0} >= {1} && p->{0} <= {2})) {{\n        status = 1;\n    }}",
            q.name,
            lit(q.lo),
            lit(q.hi)
        );
    }
    if np == 0 {
        s.push_str("    (void)p;\n");
    }
    s.push_str("    return status;\n}\n");

    // LU kernels: one per SCC size (K = NC), one for the exponential.
    let mut lus: Vec<(usize, usize)> = plan.scc_sizes().into_iter().map(|sz| (sz, nc)).collect();
    if nx > 0 {
        lus.push((nx + nu, nx + nu));
    }
    lus.sort_unstable();
    lus.dedup();
    for (sz, k) in lus {
        s.push_str(
            &fill(LU)
                .replace("@S@", &sz.to_string())
                .replace("@K@", &k.to_string()),
        );
    }

    // eval
    let _ = writeln!(s, "\nint {p}_eval(const {p}_params_t *p, {p}_ss_t *out)\n{{\n    int status = {p}_status(p);\n    int i, j, c;");
    if nb > 0 {
        let _ = writeln!(s, "    double d[{nb}];");
    }
    if nw > 0 {
        let _ = writeln!(s, "    double w[{nw}][{nc}];");
    }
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
    s.push_str("    (void)i;\n    (void)j;\n    (void)c;\n");
    for step in &plan.steps {
        match step {
            Step::Row {
                i,
                block,
                self_coef,
                init,
                deps,
            } => {
                let _ = writeln!(s, "    {{\n        double t[{nc}];\n        double g;\n        for (c = 0; c < {nc}; ++c) {{\n            t[c] = 0.0;\n        }}");
                for &(c, v) in init {
                    let _ = writeln!(s, "        t[{c}] = {};", lit(v));
                }
                accumulate(&mut s, "        ", "t", nc, 0, deps);
                if *self_coef != 0.0 {
                    let _ = writeln!(
                        s,
                        "        g = 1.0 - {} * d[{block}];\n        if (g == 0.0) {{\n            status = 2;\n        }}\n        g = d[{block}] / g;",
                        lit(*self_coef)
                    );
                } else {
                    let _ = writeln!(s, "        g = d[{block}];");
                }
                let _ = writeln!(s, "        for (c = 0; c < {nc}; ++c) {{\n            w[{i}][c] = g * t[c];\n        }}\n    }}");
            }
            Step::Scc {
                rows,
                blocks,
                loop_entries,
                init,
                deps,
            } => {
                let sz = rows.len();
                let _ = writeln!(
                    s,
                    "    {{\n        /* {sz} occurrences that depend on one another */\n        double l[{sz}][{sz}];\n        double t[{sz}][{nc}];\n        int s2;\n        \
                     for (i = 0; i < {sz}; ++i) {{\n            for (j = 0; j < {sz}; ++j) {{\n                l[i][j] = i == j ? 1.0 : 0.0;\n            }}\n            \
                     for (c = 0; c < {nc}; ++c) {{\n                t[i][c] = 0.0;\n            }}\n        }}"
                );
                for &(a, b, v) in loop_entries {
                    let _ = writeln!(s, "        l[{a}][{b}] -= {} * d[{}];", lit(v), blocks[b]);
                }
                for &(a, c, v) in init {
                    let _ = writeln!(s, "        t[{a}][{c}] = {};", lit(v));
                }
                for a in 0..sz {
                    let terms: Vec<(usize, f64)> = deps
                        .iter()
                        .filter(|d| d.0 == a)
                        .map(|d| (d.1, d.2))
                        .collect();
                    accumulate(&mut s, "        ", &format!("t[{a}]"), nc, 0, &terms);
                }
                let _ = writeln!(s, "        s2 = {p}_lu_{sz}_{nc}(l, t);\n        if (s2 > status) {{\n            status = s2;\n        }}");
                for (a, &i) in rows.iter().enumerate() {
                    let _ = writeln!(
                        s,
                        "        for (c = 0; c < {nc}; ++c) {{\n            w[{i}][c] = d[{}] * t[{a}][c];\n        }}",
                        blocks[a]
                    );
                }
                s.push_str("    }\n");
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
    for (row, terms) in plan.out_terms.iter().enumerate() {
        if terms.is_empty() {
            continue;
        }
        let (m1, m2, r) = if row < nx {
            ("a", "b", row)
        } else {
            ("c", "d", row - nx)
        };
        accumulate(&mut s, "    ", &format!("out->{m1}[{r}]"), nx, 0, terms);
        accumulate(&mut s, "    ", &format!("out->{m2}[{r}]"), nu, nx, terms);
    }
    s.push_str("    return status;\n}\n");

    if nx > 0 {
        s.push_str(&fill(FREQ));
        s.push_str(&fill(EXPM));
    } else {
        s.push_str(&fill(FREQ_STATIC));
    }
    (h, s)
}
