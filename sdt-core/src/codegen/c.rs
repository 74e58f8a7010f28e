//! The C99 back end: `NAME.h` and `NAME.c` (CODEGEN.md). The numerical
//! kernels (LU with the 1-norm condition estimate of the loop solves; the
//! frequency response by Hessenberg form, or for `BLOCK_DIAGONAL_FROM`
//! frequencies and more by real Schur and block-diagonal form; the Pade-13
//! exponential of the zero-order hold) are the C files of the runtime
//! crate, `sdt-runtime/c/` (embedded as text, `sdt_runtime::c_source`):
//! the Rust runtime's functions under the same names, in the same order of
//! operations and with the same constants, with the sizes as arguments.
//! They are emitted either into the model's `.c` ([`CRuntime::PerModel`],
//! the default: the functions the model calls and those they call, as
//! `static`), or once for any number of models into `sdt_runtime.h` and
//! `sdt_runtime.c` ([`CRuntime::Shared`], [`c_runtime`]). The model's own
//! code (`eval`, thin wrappers that size the work space by the model's
//! dimensions and call the kernels) is the same in both.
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
use super::ops::{LowRank, OutputProduct, Step, Table};
use super::plan::Plan;
use super::sensitivity::{self, Sensitivity};
use super::{codegen_error, stack};
use crate::error::Result;
use crate::linsys::Unit;
use crate::runtime::c_source::{HEADER, KERNELS};
use crate::runtime::{BLOCK_DIAGONAL_FROM, CONDITION_LIMIT};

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

/// `static const struct { FIELDS } NAME[n] = {...};` at file scope (read
/// by `eval` and by the sensitivities), a few entries a line; nothing when
/// the table is empty (ISO C has no zero-size arrays).
fn entries(s: &mut String, name: &str, t: &Table) {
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
        "static const struct {{ {fields} }} {name}[{}] = {{",
        t.len()
    );
    for (n, (indices, real)) in t.entries().enumerate() {
        if n % 4 == 0 {
            s.push_str("\n    ");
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
    s.push_str("\n};\n");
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

/// `@P@_lu_@S@_@K@`: a loop solve of `@S@` occurrences and `@K@`
/// columns, the runtime's `sdt_lu_solve` on arrays of this size, its work
/// space (`SDT_LU_WORK(@S@)` doubles) the caller's.
const LU_WRAPPER: &str = r#"
/* a x = b in place (b becomes x) by LU with partial pivoting, a overwritten;
   2 if a pivot is zero or the 1-norm condition estimate |a|_1 |a^-1|_1
   exceeds 1e12 (also when the estimate is not a number). */
static int @P@_lu_@S@_@K@(double a[@S@][@S@], double b[@S@][@K@], double *work)
{
    int piv[@S@];
    return sdt_lu_solve(&a[0][0], @S@, &b[0][0], @K@, piv, work);
}
"#;

/// `eval` and `eval_ws`: the body (`@P@_eval_in`) with its arrays on the
/// stack or in the caller's work space.
const EVAL: &str = r#"
int @P@_eval(const @P@_params_t *p, @P@_ss_t *out)
{
    @P@_eval_work_t work;
    return @P@_eval_in(p, out, work.d);
}

int @P@_eval_ws(const @P@_params_t *p, @P@_ss_t *out, @P@_eval_work_t *work)
{
    if (work == NULL) {
        return 8;
    }
    return @P@_eval_in(p, out, work->d);
}
"#;

/// The frequency response and the discretisation of a model with states:
/// the runtime's `sdt_freq_response_*` and `sdt_zero_order_hold` on
/// storage of this model's sizes, in the caller's work space (`_ws`) or
/// on the stack (the same code: bitwise the same results).
const FREQ: &str = r#"
/* One frequency: Hessenberg form. */
int @P@_freqresp_ws(const @P@_params_t *p, double w, double re[@P@_NY][@P@_NU], double im[@P@_NY][@P@_NU], @P@_freq_work_t *work)
{
    sdt_freq_response_t f;
    int status;
    if (p == NULL || re == NULL || im == NULL || work == NULL || !(w - w == 0.0)) {
        return 8;
    }
    status = @P@_eval_in(p, &work->ss, work->u.eval.d);
    sdt_freq_response_bind(&f, @NX@, @NU@, @NY@, work->u.prepared.storage, work->u.prepared.groups);
    sdt_freq_response_hessenberg(&f, &work->ss.a[0][0], &work->ss.b[0][0], &work->ss.c[0][0], &work->ss.d[0][0]);
    return status | sdt_freq_response_eval(&f, w, &re[0][0], &im[0][0]);
}

int @P@_freqresp(const @P@_params_t *p, double w, double re[@P@_NY][@P@_NU], double im[@P@_NY][@P@_NU])
{
    @P@_freq_work_t work;
    return @P@_freqresp_ws(p, w, re, im, &work);
}

/* Block-diagonal form from @BD_FROM@ frequencies on, else Hessenberg form. */
int @P@_freqresp_many_ws(const @P@_params_t *p, const double *w, int n, double *re, double *im, @P@_freq_work_t *work)
{
    sdt_freq_response_t f;
    int status;
    if (@P@_bad_frequencies(p, w, n, re, im) || work == NULL) {
        return 8;
    }
    status = @P@_eval_in(p, &work->ss, work->u.eval.d);
    sdt_freq_response_bind(&f, @NX@, @NU@, @NY@, work->u.prepared.storage, work->u.prepared.groups);
    if (n >= @BD_FROM@) {
        sdt_freq_response_new(&f, &work->ss.a[0][0], &work->ss.b[0][0], &work->ss.c[0][0], &work->ss.d[0][0]);
    } else {
        sdt_freq_response_hessenberg(&f, &work->ss.a[0][0], &work->ss.b[0][0], &work->ss.c[0][0], &work->ss.d[0][0]);
    }
    return status | sdt_freq_response_eval_many(&f, w, n, re, im);
}

int @P@_freqresp_many(const @P@_params_t *p, const double *w, int n, double *re, double *im)
{
    @P@_freq_work_t work;
    return @P@_freqresp_many_ws(p, w, n, re, im, &work);
}

/* Zero-order hold: exp([[A, B], [0, 0]] dt) by Pade-13 scaling and squaring
   (Higham 2005), at most 64 squarings; 2 if |A dt|_1 > 1e12 (the relative
   condition number of the exponential is at least that) or |M|_1 is beyond
   the squarings, 4 if a result is not finite, 8 (nothing computed) unless
   dt is positive and finite. */
int @P@_discretize_ws(const @P@_params_t *p, double dt, @P@_ss_t *out, @P@_discretize_work_t *work)
{
    int status;
    if (p == NULL || out == NULL || work == NULL || sdt_check_step(dt) != SDT_OK) {
        return 8;
    }
    status = @P@_eval_in(p, out, work->eval.d);
    return status | sdt_zero_order_hold(&out->a[0][0], &out->b[0][0], @NX@, @NU@, dt, &out->a[0][0], &out->b[0][0], work->zoh.expm, work->zoh.iwork);
}

int @P@_discretize(const @P@_params_t *p, double dt, @P@_ss_t *out)
{
    @P@_discretize_work_t work;
    return @P@_discretize_ws(p, dt, out, &work);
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
int @P@_freqresp_ws(const @P@_params_t *p, double w, double re[@P@_NY][@P@_NU], double im[@P@_NY][@P@_NU], @P@_freq_work_t *work)
{
    int status;
    int i, j;
    if (p == NULL || re == NULL || im == NULL || work == NULL || !(w - w == 0.0)) {
        return 8;
    }
    status = @P@_eval_in(p, &work->ss, work->u.eval.d);
    for (i = 0; i < @NY@; ++i) {
        for (j = 0; j < @NU@; ++j) {
            re[i][j] = work->ss.d[i][j];
            im[i][j] = 0.0;
        }
    }
    return status;
}

int @P@_freqresp(const @P@_params_t *p, double w, double re[@P@_NY][@P@_NU], double im[@P@_NY][@P@_NU])
{
    @P@_freq_work_t work;
    return @P@_freqresp_ws(p, w, re, im, &work);
}

int @P@_freqresp_many_ws(const @P@_params_t *p, const double *w, int n, double *re, double *im, @P@_freq_work_t *work)
{
    int status;
    int i, j, k;
    if (@P@_bad_frequencies(p, w, n, re, im) || work == NULL) {
        return 8;
    }
    status = @P@_eval_in(p, &work->ss, work->u.eval.d);
    for (k = 0; k < n; ++k) {
        for (i = 0; i < @NY@; ++i) {
            for (j = 0; j < @NU@; ++j) {
                re[(size_t)k * @NY@ * @NU@ + (size_t)i * @NU@ + j] = work->ss.d[i][j];
                im[(size_t)k * @NY@ * @NU@ + (size_t)i * @NU@ + j] = 0.0;
            }
        }
    }
    return status;
}

int @P@_freqresp_many(const @P@_params_t *p, const double *w, int n, double *re, double *im)
{
    @P@_freq_work_t work;
    return @P@_freqresp_many_ws(p, w, n, re, im, &work);
}

int @P@_discretize_ws(const @P@_params_t *p, double dt, @P@_ss_t *out, @P@_discretize_work_t *work)
{
    if (p == NULL || out == NULL || work == NULL || !(dt > 0.0 && dt - dt == 0.0)) {
        return 8;
    }
    return @P@_eval_in(p, out, work->eval.d);
}

int @P@_discretize(const @P@_params_t *p, double dt, @P@_ss_t *out)
{
    @P@_discretize_work_t work;
    return @P@_discretize_ws(p, dt, out, &work);
}
"#;

/// `[A B; C D] += [B2; D12] w` over the nonzero terms, inside `eval`: the
/// rows of `[A B]` and those of `[C D]` in two loops (a model without
/// states has no loop over state rows), each range of columns (those of
/// `x`, then those of `u`, in `cols`) only where it is not empty. No
/// branch is dead, so no index in it can be out of bounds: gcc checks
/// array bounds at -O2 in dead branches too.
fn out_product(s: &mut String, tables: &mut String, plan: &Plan, product: &OutputProduct) {
    let p = plan.name.as_str();
    let (nx, nk, nkx) = (plan.nx, plan.nk(), product.nk_x);
    // Only the entries written here can be non-finite (the constant part
    // was checked at generation).
    let _ = writeln!(
        s,
        "    {{\n        double acc[{nk}];\n        int finite = 1;"
    );
    entries(tables, &format!("{p}_cols"), &product.cols);
    entries(tables, &format!("{p}_out_terms"), &product.terms);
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
        entries(tables, &format!("{p}_{}", rows.name), rows);
        let _ = writeln!(
            s,
            "        for (i = 0; i < {n}; ++i) {{\n            const int row = {table}[i].row;\n            \
             for (c = 0; c < {nk}; ++c) {{\n                acc[c] = 0.0;\n            }}\n            \
             for (j = {table}[i].first; j < {table}[i].end; ++j) {{\n                {p}_axpy({nk}, {p}_out_terms[j].v, w[{p}_out_terms[j].j], acc);\n            }}",
            n = rows.len(),
            table = format!("{p}_{}", rows.name)
        );
        if nkx > 0 {
            let _ = writeln!(
                s,
                "            for (c = 0; c < {nkx}; ++c) {{\n                double *e = &out->{x_part}[row][{p}_cols[c].c];\n                \
                 *e += acc[c];\n                finite &= *e - *e == 0.0;\n            }}"
            );
        }
        if nk > nkx {
            let _ = writeln!(
                s,
                "            for (c = {nkx}; c < {nk}; ++c) {{\n                double *e = &out->{u_part}[row][{p}_cols[c].c{minus_nx}];\n                \
                 *e += acc[c];\n                finite &= *e - *e == 0.0;\n            }}"
            );
        }
        s.push_str("        }\n");
    }
    s.push_str("        if (!finite) {\n            status |= 4;\n        }\n    }\n");
}

/// Where the C kernels of a model go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CRuntime {
    /// The kernels the model uses are emitted into its own `.c` file
    /// (`static`): the model's two files are all it needs.
    #[default]
    PerModel,
    /// The model's `.c` includes `sdt_runtime.h` and links with
    /// `sdt_runtime.c` ([`c_runtime`]), written once for any number of
    /// models (the kernels take the sizes as arguments).
    Shared,
}

/// `sdt_runtime.h` and `sdt_runtime.c`: every runtime kernel once, for the
/// models generated with [`CRuntime::Shared`].
pub fn c_runtime() -> (String, String) {
    let mut s = String::from(
        "/* Generated by `sdt codegen` (CODEGEN.md); do not edit. The sdt runtime\n   \
         kernels (sdt-runtime/c/), shared by the models generated with `--runtime shared`. */\n\
         #include \"sdt_runtime.h\"\n",
    );
    for k in &KERNELS {
        s.push('\n');
        for line in k.text.lines().filter(|l| *l != INCLUDE) {
            s.push_str(line);
            s.push('\n');
        }
    }
    (HEADER.to_string(), s)
}

/// The line by which each kernel file includes the header.
const INCLUDE: &str = "#include \"sdt_runtime.h\"";

/// A function of a kernel file: its name, its text (leading comment and
/// definition) and the kernel functions it calls.
struct Item {
    name: String,
    text: String,
    calls: Vec<String>,
}

/// The kernel file `text` split into its preamble (the comment on the
/// file and its constants, without the include) and its functions. A
/// function starts at a line `SDT_KERNEL ...(` or `static ...(` that is
/// not a declaration, and ends at the first line `}`; the comment right
/// above it is its own.
fn items(text: &str) -> (String, Vec<Item>) {
    let mut preamble = String::new();
    let mut found = Vec::new();
    let mut pending: Vec<&str> = Vec::new();
    let mut lines = text.lines().filter(|l| *l != INCLUDE);
    while let Some(line) = lines.next() {
        let start = (line.starts_with("SDT_KERNEL ") || line.starts_with("static "))
            && line.contains('(')
            && !line.ends_with(';');
        if !start {
            pending.push(line);
            continue;
        }
        // The comment right above: from its opening line to the end.
        let comment = pending
            .iter()
            .rposition(|l| l.starts_with("/*"))
            .filter(|&c| pending[c..].iter().all(|l| !l.trim().is_empty()))
            .unwrap_or(pending.len());
        if found.is_empty() {
            for l in &pending[..comment] {
                preamble.push_str(l);
                preamble.push('\n');
            }
        }
        let mut body = String::new();
        for l in &pending[comment..] {
            body.push_str(l);
            body.push('\n');
        }
        pending.clear();
        body.push_str(line);
        body.push('\n');
        for l in lines.by_ref() {
            body.push_str(l);
            body.push('\n');
            if l == "}" {
                break;
            }
        }
        let head = line.split('(').next().unwrap_or("");
        let name = head
            .rsplit(' ')
            .next()
            .unwrap_or("")
            .trim_start_matches('*')
            .to_string();
        let calls = identifiers(&body)
            .into_iter()
            .filter(|c| *c != name)
            .collect();
        found.push(Item {
            name,
            text: body,
            calls,
        });
    }
    (preamble.trim_end().to_string(), found)
}

/// The distinct `sdt_...` identifiers of `text` (lower case: functions
/// and types, not the `SDT_` macros).
fn identifiers(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while let Some(off) = text[i..].find("sdt_") {
        let at = i + off;
        let boundary = at == 0 || !(bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_');
        let mut end = at;
        while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_') {
            end += 1;
        }
        if boundary && !out.iter().any(|o| o == &text[at..end]) {
            out.push(text[at..end].to_string());
        }
        i = end.max(at + 1);
    }
    out
}

/// The kernel functions reachable from `roots`, with the preambles of
/// their files and the header's constants and types, as `static`
/// functions in the order of the kernel files (each after those it
/// calls); empty without roots.
fn kernels(roots: &[&str]) -> String {
    if roots.is_empty() {
        return String::new();
    }
    let files: Vec<(String, Vec<Item>)> = KERNELS.iter().map(|k| items(k.text)).collect();
    let mut used: Vec<String> = roots.iter().map(|r| r.to_string()).collect();
    let mut k = 0;
    while k < used.len() {
        let name = used[k].clone();
        for item in files.iter().flat_map(|f| &f.1).filter(|i| i.name == name) {
            for c in &item.calls {
                if !used.contains(c) {
                    used.push(c.clone());
                }
            }
        }
        k += 1;
    }
    let mut s = String::from(
        "\n/* The runtime kernels this model uses (sdt-runtime/c/, the same\n   \
         functions as the Rust runtime's), with the constants and types of\n   \
         sdt_runtime.h they need. */\n",
    );
    let (from, to) = (
        HEADER.find("/* Status bits").unwrap_or(0),
        HEADER.find("/* Kernel functions").unwrap_or(HEADER.len()),
    );
    s.push_str(HEADER[from..to].trim_end());
    s.push('\n');
    for (preamble, list) in &files {
        let chosen: Vec<&Item> = list.iter().filter(|i| used.contains(&i.name)).collect();
        if chosen.is_empty() {
            continue;
        }
        s.push('\n');
        s.push_str(preamble);
        s.push('\n');
        for item in chosen {
            s.push('\n');
            s.push_str(&item.text.replace("SDT_KERNEL ", "static "));
        }
    }
    s
}

pub(crate) fn emit(
    plan: &Plan,
    runtime: CRuntime,
    sens: &Sensitivity,
    input_units: &[Unit],
    output_units: &[Unit],
) -> Result<(String, String)> {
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

    // Source.
    let mut s = String::new();
    let _ = writeln!(s, "/* Generated by `sdt codegen` from model `{p}` (CODEGEN.md); do not edit. */\n#include \"{p}.h\"");
    if runtime == CRuntime::Shared {
        s.push_str("#include \"sdt_runtime.h\"\n");
    }
    s.push('\n');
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

    // The runtime kernels (sdt-runtime/c/): in this file, the functions the
    // model calls and those they call; or, shared, from sdt_runtime.c.
    if runtime == CRuntime::PerModel {
        let mut roots: Vec<&str> = Vec::new();
        if !plan.scc_sizes().is_empty() || plan.low_rank.as_ref().is_some_and(|lr| lr.s() > 0) {
            roots.push("sdt_lu_solve");
        }
        if nx > 0 {
            roots.extend([
                "sdt_freq_response_bind",
                "sdt_freq_response_hessenberg",
                "sdt_freq_response_new",
                "sdt_freq_response_eval",
                "sdt_freq_response_eval_many",
                "sdt_check_step",
                "sdt_zero_order_hold",
            ]);
        }
        roots.extend(sens.c_kernels());
        s.push_str(&kernels(&roots));
    }
    // The loop solve of the low-rank form's other occurrences (the steps'
    // call sdt_lu_solve with the pivots in eval's frame: the sensitivities
    // keep them).
    let mut lus: Vec<(usize, usize)> = Vec::new();
    if let Some(lr) = &plan.low_rank {
        if lr.s() > 0 {
            lus.push((lr.s(), lr.r2));
        }
    }
    lus.sort_unstable();
    lus.dedup();
    for (sz, k) in lus {
        s.push_str(
            &fill(LU_WRAPPER)
                .replace("@S@", &sz.to_string())
                .replace("@K@", &k.to_string()),
        );
    }

    // y += a x, the terms of the loop solve and of the output product.
    let _ = writeln!(
        s,
        "\nstatic void {p}_axpy(int n, double a, const double *x, double *y)\n{{\n    int k;\n    \
         for (k = 0; k < n; ++k) {{\n        y[k] += a * x[k];\n    }}\n}}"
    );

    if plan.low_rank.is_some() {
        s.push_str(&PRODUCT.replace("@P@", p));
    }

    // eval: its body `NAME_eval_in`, every local array of doubles in a work
    // space of the caller's (the stack variant's or the `_ws` variant's).
    let tables_at = s.len();
    let mut tables = String::new();
    let eval_at = s.len();
    let nk = plan.nk();
    // ISO C has no zero-size arrays: W keeps at least one (unused) column.
    let nk_alloc = nk.max(1);
    let _ = writeln!(s, "\nint {p}_eval(const {p}_params_t *p, {p}_ss_t *out)\n{{\n    int status;\n    int i, j, c;");
    if nb > 0 {
        let _ = writeln!(s, "    double d[{nb}];");
    }
    if nw > 0 && plan.low_rank.is_none() {
        let _ = writeln!(
            s,
            "    /* w = Delta (I - D22 Delta)^-1 [C2 D21], one row per occurrence, on the\n       \
             columns cols of [x; u] (the others are zero). */\n    double w[{nw}][{nk_alloc}];"
        );
    }
    // Nothing is read before the pointers are checked. Not every model uses all of them (ISO C warns on unused ones).
    let _ = writeln!(
        s,
        "    (void)i;\n    (void)j;\n    (void)c;\n    (void){p}_axpy;\n    (void)keep;\n    (void)keep_piv;\n    \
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
    for (n, step) in plan.steps.iter().enumerate() {
        let name = |t: &Table| format!("{p}_{}", super::ops::step_table(n, t.name));
        match step {
            Step::Row {
                occurrence: i,
                block,
                self_coef,
                init,
                deps,
            } => {
                let _ = writeln!(s, "    {{\n        /* occurrence {i} */\n        double t[{nk_alloc}];\n        double g;");
                entries(&mut tables, &name(init), init);
                entries(&mut tables, &name(deps), deps);
                let _ = writeln!(
                    s,
                    "        for (c = 0; c < {nk}; ++c) {{\n            t[c] = 0.0;\n        }}"
                );
                if !init.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            t[{t}[i].k] = {t}[i].v;\n        }}", init.len(), t = name(init));
                }
                if !deps.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            {p}_axpy({nk}, {t}[i].v, w[{t}[i].j], t);\n        }}", deps.len(), t = name(deps));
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
                let _ = writeln!(s, "        for (c = 0; c < {nk}; ++c) {{\n            w[{i}][c] = g * t[c];\n        }}");
                s.push_str(&sensitivity::c_keep_row(
                    plan,
                    sens,
                    *i,
                    self_coef.map(|v| (v, *block)),
                ));
                s.push_str("    }\n");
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
                    "    {{\n        /* {sz} occurrences that depend on one another: (I - D22 Delta) t = r\n           over them, then w = Delta t */\n        double l[{sz}][{sz}];\n        double t[{sz}][{nk_alloc}];\n        double lu_work[SDT_LU_WORK({sz})];\n        int piv[{sz}];"
                );
                for t in [lu, init, deps, solved] {
                    entries(&mut tables, &name(t), t);
                }
                let _ = writeln!(
                    s,
                    "        for (i = 0; i < {sz}; ++i) {{\n            for (j = 0; j < {sz}; ++j) {{\n                l[i][j] = i == j ? 1.0 : 0.0;\n            }}\n            \
                     for (c = 0; c < {nk}; ++c) {{\n                t[i][c] = 0.0;\n            }}\n        }}"
                );
                if !lu.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            l[{t}[i].a][{t}[i].b] -= {t}[i].v * d[{t}[i].k];\n        }}", lu.len(), t = name(lu));
                }
                if !init.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            t[{t}[i].a][{t}[i].k] = {t}[i].v;\n        }}", init.len(), t = name(init));
                }
                if !deps.is_empty() {
                    let _ = writeln!(s, "        for (i = 0; i < {}; ++i) {{\n            {p}_axpy({nk}, {t}[i].v, w[{t}[i].j], t[{t}[i].a]);\n        }}", deps.len(), t = name(deps));
                }
                let _ = writeln!(
                    s,
                    "        status |= sdt_lu_solve(&l[0][0], {sz}, &t[0][0], {nk_alloc}, piv, lu_work);\n        \
                     for (i = 0; i < {sz}; ++i) {{\n            for (c = 0; c < {nk}; ++c) {{\n                w[{t}[i].i][c] = d[{t}[i].k] * t[i][c];\n            }}\n        }}",
                    t = name(solved)
                );
                s.push_str(&sensitivity::c_keep_loop(plan, sens, n));
                s.push_str("    }\n");
            }
        }
    }
    s.push_str("    /* [A B; C D] = [A0 B0; C0 D0] + [B2; D12] w (nonzero terms only) */\n");
    if nx > 0 {
        // Each matrix as one contiguous run (one block copy, where a copy
        // per row costs a start-up each).
        for (m, rows, cols) in [("a", nx, nx), ("b", nx, nu), ("c", ny, nx)] {
            let k = m.to_ascii_uppercase();
            let _ = writeln!(
                s,
                "    {{\n        const double *restrict from = &{p}_{k}0[0][0];\n        double *restrict to = &out->{m}[0][0];\n        \
                 for (i = 0; i < {}; ++i) {{\n            to[i] = from[i];\n        }}\n    }}",
                rows * cols
            );
        }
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
        out_product(&mut s, &mut tables, plan, product);
    }
    if let Some(lr) = &plan.low_rank {
        low_rank(&mut s, plan, lr);
    }
    s.push_str("    return status;\n}\n");
    let mut defs = stack::Defs::new();
    defs.add(HEADER);
    // closed_form.c picks its accumulator width by target (8 with AVX, else
    // 4): the bound takes the wider, so that it holds for either.
    defs.add("#define SDT_CLOSED_FORM_WIDTH 8\n");
    defs.add(&format!(
        "#define {p}_NX {nx}\n#define {p}_NU {nu}\n#define {p}_NY {ny}\n#define {p}_NP {np}\n"
    ));
    let (body, eval_doubles) = stack::into_workspace(&s.split_off(eval_at), &defs);
    debug_assert_eq!(tables_at, s.len());
    s.push('\n');
    s.push_str(&tables);
    s.push_str(&sensitivity::c_tables(plan, sens));
    let signature = format!("int {p}_eval(const {p}_params_t *p, {p}_ss_t *out)\n{{\n");
    let inner = format!(
        "static int {p}_eval_kept(const {p}_params_t *p, {p}_ss_t *out, double *restrict work, double *restrict keep, int *restrict keep_piv)\n{{\n{}",
        if eval_doubles == 0 { "    (void)work;\n" } else { "" }
    );
    let _ = writeln!(
        s,
        "\n/* A, B, C, D at p; its arrays ({eval_doubles} doubles) in work. With keep\n   \
         (NULL: nothing kept), what the sensitivities reuse: {}. */",
        if sens.reuse() {
            format!(
                "R = (I - D22 Delta)^-1 [C2 D21]\n   on the columns {p}_cols, then the LU factors of each group of coupled\n   \
                 occurrences ({} doubles), their row exchanges in keep_piv ({} ints)",
                sens.kept_doubles(nk),
                sens.kept_ints()
            )
        } else {
            "nothing for this model".to_string()
        }
    );
    s.push_str(
        body.trim_start_matches('\n')
            .replacen(&signature, &inner, 1)
            .as_str(),
    );
    let _ = writeln!(
        s,
        "\nstatic int {p}_eval_in(const {p}_params_t *p, {p}_ss_t *out, double *restrict work)\n{{\n    \
         return {p}_eval_kept(p, out, work, NULL, NULL);\n}}"
    );
    s.push_str(&fill(EVAL));
    // eval_sens: its body `NAME_eval_sens_in`, its arrays (eval's among
    // them) in a work space of the caller's, as eval's.
    let (zero, sens_text) = sensitivity::c_source(plan, sens, eval_doubles);
    s.push_str(&zero);
    let (sens_body, sens_doubles) = stack::into_workspace(&sens_text, &defs);
    let proto = sensitivity::c_proto(plan);
    let _ = writeln!(
        s,
        "\n/* The sensitivities; their arrays ({sens_doubles} doubles, eval's among them) in work. */"
    );
    s.push_str(
        sens_body
            .trim_start_matches('\n')
            .replacen(
                &format!("int {p}_eval_sens({proto})\n{{\n"),
                &format!(
                    "static int {p}_eval_sens_in({proto}, double *restrict work)\n{{\n{}",
                    if sens_doubles == 0 {
                        "    (void)work;\n"
                    } else {
                        ""
                    }
                ),
                1,
            )
            .as_str(),
    );
    let _ = writeln!(
        s,
        "\nint {p}_eval_sens({proto})\n{{\n    {p}_eval_sens_work_t work;\n    \
         return {p}_eval_sens_in(p, out, dout, work.d);\n}}\n\n\
         int {p}_eval_sens_ws({proto}, {p}_eval_sens_work_t *work)\n{{\n    \
         if (work == NULL) {{\n        return 8;\n    }}\n    \
         return {p}_eval_sens_in(p, out, dout, work->d);\n}}"
    );

    s.push_str(&fill(BAD_FREQUENCIES));
    if nx > 0 {
        s.push_str(&fill(FREQ).replace("@BD_FROM@", &BLOCK_DIAGONAL_FROM.to_string()));
    } else {
        s.push_str(&fill(FREQ_STATIC));
    }

    // The work spaces and the stack bounds.
    let work = WorkSpace::new(plan, eval_doubles, sens_doubles, &defs)?;
    let ss_bytes = {
        let ax = nx.max(1);
        8 * (ax * ax + ax * nu + ny * ax + ny * nu)
    };
    defs.set_type(&format!("{p}_ss_t"), ss_bytes);
    defs.set_type(&format!("{p}_eval_work_t"), work.eval_bytes());
    defs.set_type(&format!("{p}_freq_work_t"), work.freq_bytes(ss_bytes));
    defs.set_type(&format!("{p}_discretize_work_t"), work.discretize_bytes());
    defs.set_type(&format!("{p}_eval_sens_work_t"), work.sens_bytes());
    let mut functions = defs.functions(&s);
    for k in &KERNELS {
        for f in defs.functions(k.text) {
            if !functions.iter().any(|g| g.name == f.name) {
                functions.push(f);
            }
        }
    }
    let bounds = stack::bounds(&functions);
    let h = header(
        plan,
        sens,
        &work,
        ss_bytes,
        &bounds,
        input_units,
        output_units,
    )?;
    Ok((h, s))
}

/// The sizes of the work spaces of the `_ws` functions: doubles of eval's
/// arrays ([`stack::into_workspace`]), and with states, the prepared
/// frequency response's storage (doubles) and groups (ints), the zero-order
/// hold's work space (doubles) and ints.
struct WorkSpace {
    nx: usize,
    eval: usize,
    /// Doubles of eval_sens's arrays (eval's among them).
    sens: usize,
    storage: usize,
    groups: usize,
    expm: usize,
    iwork: usize,
}

fn round8(bytes: usize) -> usize {
    bytes.div_ceil(8) * 8
}

impl WorkSpace {
    fn new(
        plan: &Plan,
        eval_doubles: usize,
        sens_doubles: usize,
        defs: &stack::Defs,
    ) -> Result<WorkSpace> {
        let (nx, nu, ny) = (plan.nx, plan.nu, plan.ny);
        let size = |e: String| {
            defs.eval(&e)
                .and_then(|v| usize::try_from(v).ok())
                .ok_or_else(|| {
                    codegen_error(format!(
                        "the work-space size `{e}` of sdt_runtime.h is not an integer constant"
                    ))
                })
        };
        let (storage, expm) = if nx > 0 {
            (
                size(format!("SDT_FREQ_RESPONSE_DOUBLES({nx}, {nu}, {ny})"))?,
                size(format!("SDT_ZERO_ORDER_HOLD_WORK({nx}, {nu})"))?,
            )
        } else {
            (0, 0)
        };
        Ok(WorkSpace {
            nx,
            // ISO C has no zero-size arrays.
            eval: eval_doubles.max(1),
            sens: sens_doubles.max(1),
            storage,
            groups: 2 * nx,
            expm,
            iwork: nx + nu,
        })
    }

    fn eval_bytes(&self) -> usize {
        8 * self.eval
    }

    fn sens_bytes(&self) -> usize {
        8 * self.sens
    }

    /// `NAME_freq_work_t`: the model at the point, then eval's arrays or
    /// the prepared response.
    fn freq_bytes(&self, ss_bytes: usize) -> usize {
        let prepared = if self.nx > 0 {
            8 * self.storage + round8(4 * self.groups)
        } else {
            0
        };
        ss_bytes + self.eval_bytes().max(prepared)
    }

    /// `NAME_discretize_work_t`: eval's arrays, then the zero-order hold's.
    fn discretize_bytes(&self) -> usize {
        let zoh = if self.nx > 0 {
            8 * self.expm + round8(4 * self.iwork)
        } else {
            0
        };
        self.eval_bytes().max(zoh)
    }

    /// The typedefs of the header.
    fn typedefs(&self, p: &str, ss_bytes: usize) -> String {
        let mut h = String::new();
        let _ = writeln!(
            h,
            "/* Work spaces of the _ws functions: every array of the computation, so\n   \
             that the function's own stack use stays small (NAME_..._WS_STACK_BYTES\n   \
             below). Any memory will do (static, or the caller's stack or heap)\n   \
             that the outputs do not overlap; its content on entry does not matter\n   \
             and on return is scratch. {p}_work_t serves every _ws function (pass\n   \
             &work.eval, &work.freq, &work.discretize or &work.eval_sens). Sizes on\n   \
             LP64 targets: {p}_eval_work_t {} bytes, {p}_freq_work_t {} bytes,\n   \
             {p}_discretize_work_t {} bytes, {p}_eval_sens_work_t {} bytes. */\n\
             #define {p}_EVAL_WORK_DOUBLES {}\n\
             typedef struct {{\n    double d[{p}_EVAL_WORK_DOUBLES]; /* the LFT variables, w and the loop solves */\n}} {p}_eval_work_t;\n",
            self.eval_bytes(),
            self.freq_bytes(ss_bytes),
            self.discretize_bytes(),
            self.sens_bytes(),
            self.eval
        );
        let _ = writeln!(
            h,
            "#define {p}_EVAL_SENS_WORK_DOUBLES {}\n\
             typedef struct {{\n    double d[{p}_EVAL_SENS_WORK_DOUBLES]; /* eval's, what it keeps for the derivatives, their solves */\n}} {p}_eval_sens_work_t;\n",
            self.sens
        );
        let _ = writeln!(
            h,
            "typedef struct {{\n    {p}_ss_t ss; /* the model at the point */\n    union {{\n        {p}_eval_work_t eval;"
        );
        if self.nx > 0 {
            let _ = writeln!(
                h,
                "        struct {{\n            double storage[{}];\n            int groups[{}];\n        }} prepared; /* the prepared frequency response */",
                self.storage, self.groups
            );
        }
        let _ = writeln!(h, "    }} u;\n}} {p}_freq_work_t;\n");
        let _ = writeln!(h, "typedef union {{\n    {p}_eval_work_t eval;");
        if self.nx > 0 {
            let _ = writeln!(
                h,
                "    struct {{\n        double expm[{}];\n        int iwork[{}];\n    }} zoh; /* the exponential of the zero-order hold */",
                self.expm, self.iwork
            );
        }
        let _ = writeln!(
            h,
            "}} {p}_discretize_work_t;\n\n\
             typedef union {{\n    {p}_eval_work_t eval;\n    {p}_freq_work_t freq;\n    {p}_discretize_work_t discretize;\n    {p}_eval_sens_work_t eval_sens;\n}} {p}_work_t;\n"
        );
        h
    }
}

/// `" 1 ..., 2 ..."`: the status bits a function can return, with why.
fn returns(bits: &[(u8, String)]) -> String {
    let mut s = String::from("   Returns 0 or the OR of:");
    for (bit, why) in bits {
        let _ = write!(s, "\n     {bit} {why};");
    }
    s.pop();
    s.push('.');
    s
}

/// The header: the API of CODEGEN.md with the `_ws` variants, the stack
/// bound of every function, its status bits, the channels' units, the
/// parameters' units and ranges, thread safety and the checks done.
fn header(
    plan: &Plan,
    sens: &Sensitivity,
    work: &WorkSpace,
    ss_bytes: usize,
    bounds: &std::collections::HashMap<String, usize>,
    input_units: &[Unit],
    output_units: &[Unit],
) -> Result<String> {
    let (nx, nu, ny, nw) = (plan.nx, plan.nu, plan.ny, plan.nw);
    let np = plan.params.len();
    let nb = plan.blocks.len();
    let p = plan.name.as_str();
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
    let _ = writeln!(
        h,
        "/* Thread safety: no function has hidden state (nothing but the const\n   \
         tables is static or global), none allocates, recurses or calls anything\n   \
         but the C math library (tan, sqrt, fabs, ...): every function is\n   \
         reentrant and may run concurrently with any other on distinct outputs\n   \
         and work spaces. Loops have bounds fixed at generation. Stack: each\n   \
         function uses at most its NAME_..._STACK_BYTES bytes (its local arrays,\n   \
         the frames of the functions it calls from their only call site, which\n   \
         a compiler may inline, the largest bound among the functions it calls,\n   \
         and {} bytes per frame for the return address, saved registers and\n   \
         the compiler's temporaries; not counting the math library's frames;\n   \
         checked against gcc -fstack-usage at -O0 and -O2 on x86-64); the _ws\n   \
         variants take the arrays from the caller and stay under 4096 bytes.\n\n   \
         Checks: every parameter against its declared range (outside it or NaN:\n   \
         status 1, the model is still evaluated); every pointer (NULL: status 8,\n   \
         nothing computed); w finite (freqresp), n >= 0 and every w[k] finite\n   \
         (freqresp_many), dt > 0 and finite (discretize): else status 8, nothing\n   \
         computed. Numerical: every loop solve's 1-norm condition estimate\n   \
         against 1e12 and every division by zero of a self-loop (status 2), j w\n   \
         against the poles (status 2), |A dt|_1 against 1e12 and the squarings\n   \
         of the exponential (status 2), every entry written checked finite\n   \
         (status 4). */\n",
        stack::FRAME_MARGIN
    );
    h.push_str(
        "/* Parameter values, declaration order: radians for angles (rad), else the\n   \
         SI unit of the quantity the parameter sets in the model (kg, kg m^2,\n   \
         N m/rad, ...). */\ntypedef struct {\n",
    );
    for q in &plan.params {
        let _ = writeln!(
            h,
            "    double {}; /* nominal {}, range [{}, {}], {} */",
            q.name,
            q.nominal,
            q.lo,
            q.hi,
            if q.angle { "rad" } else { "SI" }
        );
    }
    if np == 0 {
        h.push_str("    char unused; /* no parameters (ISO C has no empty structs) */\n");
    }
    let _ = writeln!(h, "}} {p}_params_t;\n");
    // Channels and their units (SI: Unit::symbol, `-` when not known).
    let channels = |h: &mut String, what: &str, names: &[String], units: &[Unit]| {
        let width = names.iter().map(String::len).max().unwrap_or(0);
        let _ = write!(h, "   {what}:");
        for (k, n) in names.iter().enumerate() {
            let unit = units.get(k).copied().unwrap_or_default().symbol();
            let _ = write!(h, "\n     {k:>3}  {n:<width$}  {unit}");
        }
        h.push('\n');
    };
    h.push_str("/* Channels (index, name, SI unit; - not known), in the order of\n   NAME_input_names, NAME_output_names and the columns and rows of B, C, D.\n");
    channels(&mut h, "Inputs u", &plan.inputs, input_units);
    channels(&mut h, "Outputs y", &plan.outputs, output_units);
    h.push_str("   The states x are the model's own (rigid and modal coordinates and\n   their rates); time in s, frequencies in rad/s. */\n");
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
         /* Every function below but params_nominal returns a status: bit flags\n   \
         combined by OR, 0 on success. */\n\
         /* A parameter lies outside its declared range (the model is still evaluated). */\n\
         #define {p}_OUT_OF_RANGE 1\n\
         /* Singular or ill-conditioned: a loop solve whose condition estimate exceeds 1e12, or j w at a pole. */\n\
         #define {p}_SINGULAR 2\n\
         /* A result is not finite. */\n\
         #define {p}_NOT_FINITE 4\n\
         /* A bad argument (dt <= 0 or not finite, n < 0, a null pointer, a non-finite frequency): nothing is computed. */\n\
         #define {p}_BAD_ARGUMENT 8\n"
    );
    h.push_str(&work.typedefs(p, ss_bytes));

    // The status bits each function can return.
    let singular_eval = plan.low_rank.is_some()
        || plan.steps.iter().any(|s| match s {
            Step::Loop { .. } => true,
            Step::Row { self_coef, .. } => self_coef.is_some(),
        });
    let not_finite_eval = plan.output.is_some() || plan.low_rank.is_some();
    let range = (np > 0).then(|| {
        (
            1u8,
            "a parameter outside its range or NaN (evaluated anyway)".to_string(),
        )
    });
    let eval_bits = |bad: &str, finite: &str| -> Vec<(u8, String)> {
        range
            .iter()
            .cloned()
            .chain(singular_eval.then(|| {
                (
                    2,
                    "a loop solve singular or its condition estimate above 1e12".to_string(),
                )
            }))
            .chain(not_finite_eval.then(|| (4, format!("an entry of {finite} not finite"))))
            .chain(std::iter::once((8, format!("{bad} (nothing computed)"))))
            .collect()
    };
    let dynamic_bits = |pole: &str, finite: &str, bad: &str| -> Vec<(u8, String)> {
        range
            .iter()
            .cloned()
            .chain([
                (
                    2,
                    format!(
                        "a loop solve singular or its condition estimate above 1e12, or {pole}"
                    ),
                ),
                (4, format!("an entry of {finite} not finite")),
                (8, format!("{bad} (nothing computed)")),
            ])
            .collect()
    };
    let (fr_bits, frm_bits, zoh_bits) = if nx > 0 {
        (
            dynamic_bits(
                "j w numerically a pole",
                "re or im",
                "p, re, im or work NULL, or w not finite",
            ),
            dynamic_bits(
                "a j w[k] numerically a pole",
                "re or im",
                "p, w, re, im or work NULL, n < 0 or a w[k] not finite",
            ),
            dynamic_bits(
                "|A dt|_1 above 1e12 or |[A B] dt|_1 beyond 64 squarings",
                "A, B, C, D",
                "p, out or work NULL, or dt not positive and finite",
            ),
        )
    } else {
        (
            eval_bits("p, re, im or work NULL, or w not finite", "D"),
            eval_bits("p, w, re, im or work NULL, n < 0 or a w[k] not finite", "D"),
            eval_bits("p, out or work NULL, or dt not positive and finite", "C, D"),
        )
    };
    let stack = |name: &str| -> String {
        match bounds.get(&format!("{p}_{name}")) {
            Some(b) => format!(
                "#define {p}_{}_STACK_BYTES {b}\n",
                name.to_ascii_uppercase()
            ),
            None => String::new(),
        }
    };
    let entry = |h: &mut String,
                 doc: &str,
                 bits: &[(u8, String)],
                 name: &str,
                 ws_of: &str,
                 proto: &str,
                 ws_proto: &str| {
        let _ = writeln!(
            h,
            "/* {doc}\n{}\n   Stack: at most {p}_{up}_STACK_BYTES; {p}_{name}_ws (the same code and\n   bitwise the same results, its arrays in *work, a {p}_{ws_of}_t; NULL: 8)\n   at most {p}_{up}_WS_STACK_BYTES. */\n{}{}int  {p}_{name}({proto});\nint  {p}_{name}_ws({proto}, {ws_proto});\n",
            returns(bits),
            stack(name),
            stack(&format!("{name}_ws")),
            up = name.to_ascii_uppercase(),
        );
    };
    let _ = writeln!(
        h,
        "/* The declared nominal values. */\n{}void {p}_params_nominal({p}_params_t *p);\n",
        stack("params_nominal")
    );
    entry(
        &mut h,
        "A, B, C, D at the parameter point p (see NAME_params_t for units).",
        &eval_bits("p or out NULL", "A, B, C, D"),
        "eval",
        "eval_work",
        &format!("const {p}_params_t *p, {p}_ss_t *out"),
        &format!("{p}_eval_work_t *work"),
    );
    entry(
        &mut h,
        "G(j w) = C (j w I - A)^-1 B + D at one frequency w (rad/s), real and\n   imaginary parts (the unit of output i per unit of input j).",
        &fr_bits,
        "freqresp",
        "freq_work",
        &format!("const {p}_params_t *p, double w, double re[{p}_NY][{p}_NU], double im[{p}_NY][{p}_NU]"),
        &format!("{p}_freq_work_t *work"),
    );
    entry(
        &mut h,
        "The same at n frequencies w[k] (rad/s); re and im point to n * NY * NU\n   doubles, frequency-major.",
        &frm_bits,
        "freqresp_many",
        "freq_work",
        &format!("const {p}_params_t *p, const double *w, int n, double *re, double *im"),
        &format!("{p}_freq_work_t *work"),
    );
    entry(
        &mut h,
        "Zero-order-hold discretisation with step dt (s): out->a, out->b hold Ad,\n   Bd; c, d unchanged (x[k+1] = Ad x[k] + Bd u[k], y[k] = C x[k] + D u[k]).",
        &zoh_bits,
        "discretize",
        "discretize_work",
        &format!("const {p}_params_t *p, double dt, {p}_ss_t *out"),
        &format!("{p}_discretize_work_t *work"),
    );
    let sens_bits: Vec<(u8, String)> = range
        .iter()
        .cloned()
        .chain((singular_eval || sens.own_factors()).then(|| {
            (
                2,
                if sens.own_factors() {
                    "a loop solve singular or its condition estimate above 1e12, or a zero\n       pivot of I - D22 Delta".to_string()
                } else {
                    "a loop solve singular or its condition estimate above 1e12".to_string()
                },
            )
        }))
        .chain(
            (not_finite_eval || sens.own_factors() || sens.reuse())
                .then(|| (4, "an entry of A, B, C, D or of a derivative not finite".to_string())),
        )
        .chain(std::iter::once((
            8,
            if np > 0 {
                "p, out, dout or work NULL (nothing computed)".to_string()
            } else {
                "p, out or work NULL (nothing computed)".to_string()
            },
        )))
        .collect();
    entry(
        &mut h,
        &sensitivity::c_doc(plan, sens),
        &sens_bits,
        "eval_sens",
        "eval_sens_work",
        &sensitivity::c_proto(plan),
        &format!("{p}_eval_sens_work_t *work"),
    );
    let _ = writeln!(h, "#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {guard} */");
    Ok(h)
}

/// The products of the low-rank evaluation ([`low_rank`]): blocks of 4
/// rows by 4 columns of the result in 16 scalar accumulators, which the
/// compiler keeps in registers (and packs into vectors: 8 SSE2 or 4 AVX
/// multiply-adds per term) where accumulators in memory would be loaded
/// and stored at every term; `restrict` operands. `a * b + c` is one fused
/// multiply-add where the target has a fast one (C99's `FP_FAST_FMA`,
/// e.g. `-march=native` on a current x86-64), else a product and a sum
/// (`fma()` would then be a slow library call).
const PRODUCT: &str = "
#if defined(FP_FAST_FMA)
#define @P@_MULADD(a, b, c) fma(a, b, c)
#else
#define @P@_MULADD(a, b, c) ((a) * (b) + (c))
#endif

/* c[i][q] = alpha (c0[i][q] + sum_{j < k} a[i][j] b[j][q]) for i < m,
   q < n (n a multiple of 4); c0 NULL for zero. Row strides lda, ldb, ld0,
   ldc; c overlaps none of a, b, c0. */
static void @P@_product(int m, int n, int k, double alpha, const double *restrict a, int lda, const double *restrict b, int ldb, const double *restrict c0, int ld0, double *restrict c, int ldc)
{
    int i, j, q, r;
    for (i = 0; i + 4 <= m; i += 4) {
        const double *restrict a0 = a + i * lda;
        const double *restrict a1 = a0 + lda;
        const double *restrict a2 = a1 + lda;
        const double *restrict a3 = a2 + lda;
        for (q = 0; q < n; q += 4) {
            double s00 = 0.0, s01 = 0.0, s02 = 0.0, s03 = 0.0;
            double s10 = 0.0, s11 = 0.0, s12 = 0.0, s13 = 0.0;
            double s20 = 0.0, s21 = 0.0, s22 = 0.0, s23 = 0.0;
            double s30 = 0.0, s31 = 0.0, s32 = 0.0, s33 = 0.0;
            double *restrict ci = c + i * ldc + q;
            if (c0 != NULL) {
                const double *restrict d = c0 + i * ld0 + q;
                s00 = d[0], s01 = d[1], s02 = d[2], s03 = d[3];
                d += ld0;
                s10 = d[0], s11 = d[1], s12 = d[2], s13 = d[3];
                d += ld0;
                s20 = d[0], s21 = d[1], s22 = d[2], s23 = d[3];
                d += ld0;
                s30 = d[0], s31 = d[1], s32 = d[2], s33 = d[3];
            }
            for (j = 0; j < k; ++j) {
                const double *restrict bj = b + j * ldb + q;
                const double b0 = bj[0], b1 = bj[1], b2 = bj[2], b3 = bj[3];
                const double x0 = a0[j], x1 = a1[j], x2 = a2[j], x3 = a3[j];
                s00 = @P@_MULADD(x0, b0, s00);
                s01 = @P@_MULADD(x0, b1, s01);
                s02 = @P@_MULADD(x0, b2, s02);
                s03 = @P@_MULADD(x0, b3, s03);
                s10 = @P@_MULADD(x1, b0, s10);
                s11 = @P@_MULADD(x1, b1, s11);
                s12 = @P@_MULADD(x1, b2, s12);
                s13 = @P@_MULADD(x1, b3, s13);
                s20 = @P@_MULADD(x2, b0, s20);
                s21 = @P@_MULADD(x2, b1, s21);
                s22 = @P@_MULADD(x2, b2, s22);
                s23 = @P@_MULADD(x2, b3, s23);
                s30 = @P@_MULADD(x3, b0, s30);
                s31 = @P@_MULADD(x3, b1, s31);
                s32 = @P@_MULADD(x3, b2, s32);
                s33 = @P@_MULADD(x3, b3, s33);
            }
            ci[0] = alpha * s00, ci[1] = alpha * s01, ci[2] = alpha * s02, ci[3] = alpha * s03;
            ci += ldc;
            ci[0] = alpha * s10, ci[1] = alpha * s11, ci[2] = alpha * s12, ci[3] = alpha * s13;
            ci += ldc;
            ci[0] = alpha * s20, ci[1] = alpha * s21, ci[2] = alpha * s22, ci[3] = alpha * s23;
            ci += ldc;
            ci[0] = alpha * s30, ci[1] = alpha * s31, ci[2] = alpha * s32, ci[3] = alpha * s33;
        }
    }
    /* The last rows one at a time. */
    for (r = i; r < m; ++r) {
        const double *restrict ar = a + r * lda;
        for (q = 0; q < n; q += 4) {
            double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
            double *restrict cr = c + r * ldc + q;
            if (c0 != NULL) {
                const double *restrict d = c0 + r * ld0 + q;
                s0 = d[0], s1 = d[1], s2 = d[2], s3 = d[3];
            }
            for (j = 0; j < k; ++j) {
                const double *restrict bj = b + j * ldb + q;
                const double x = ar[j];
                s0 = @P@_MULADD(x, bj[0], s0);
                s1 = @P@_MULADD(x, bj[1], s1);
                s2 = @P@_MULADD(x, bj[2], s2);
                s3 = @P@_MULADD(x, bj[3], s3);
            }
            cr[0] = alpha * s0, cr[1] = alpha * s1, cr[2] = alpha * s2, cr[3] = alpha * s3;
        }
    }
}
";

/// `static const double NAME[rows][cols]` inside a block of `eval`;
/// nothing for an empty matrix (ISO C has no zero-size arrays).
fn local_matrix(s: &mut String, name: &str, m: &nalgebra::DMatrix<f64>) {
    let (rows, cols) = m.shape();
    if rows == 0 || cols == 0 {
        return;
    }
    let _ = writeln!(s, "        static const double {name}[{rows}][{cols}] = {{");
    for i in 0..rows {
        let row: Vec<String> = (0..cols).map(|j| lit(m[(i, j)])).collect();
        let _ = writeln!(s, "            {{{}}},", row.join(", "));
    }
    s.push_str("        };\n");
}

/// `static const int NAME[n]` inside a block of `eval` (`n > 0`).
fn local_indices(s: &mut String, name: &str, v: &[usize]) {
    let items: Vec<String> = v.iter().map(usize::to_string).collect();
    let _ = writeln!(
        s,
        "        static const int {name}[{}] = {{{}}};",
        v.len(),
        items.join(", ")
    );
}

/// The loop and the output product by [`LowRank`] (its doc gives the
/// steps), after the copy of the constant part; the same operations in
/// the same order as the Rust back end's, in loops of constant trip
/// counts over local arrays (vectorised at -O2).
fn low_rank(s: &mut String, plan: &Plan, lr: &LowRank) {
    let p = plan.name.as_str();
    let nx = plan.nx;
    let (n, sz, r1, r2, r2p, k1) = (lr.n, lr.s(), lr.r1, lr.r2, lr.r2p, lr.k1);
    let (nl, nr, ncols, ncp) = (lr.nl(), lr.rows.len(), lr.cols.len(), lr.vt.ncols());
    let (nrx, ncx) = (lr.nrows_x, lr.ncols_x);
    let (bt, est) = (lr.block_t, lr.est());
    let h = if lr.p.is_some() { "h" } else { "k" };
    let _ = writeln!(
        s,
        "    {{\n        /* [A B; C D] += P K V^T, K = Q^T Delta (I - D22 Delta)^-1 U (low-rank\n           \
         factors); the dominant block in the Schur basis of its D22 block,\n           \
         D22[t][t] = Z T Z^T, the other occurrences by their Schur complement. */\n        \
         double g[{n}][{k1}];\n        double z[{}][{r2p}];\n        \
         double k[{nl}][{r2p}];\n        double acc[{nr}][{ncp}];\n        double dt = d[{bt}];\n        \
         double inv_norm = 0.0, cond;\n        int a, b, q, r, pivots_ok = 1;\n        double check = 0.0;",
        sz + n
    );
    if lr.p.is_some() {
        let _ = writeln!(s, "        double h[{nr}][{r2p}];");
    }
    if sz > 0 {
        let _ = writeln!(
            s,
            "        double fg[{sz}][{k1}];\n        double l[{sz}][{sz}];\n        double x[{sz}][{r2}];"
        );
    }
    local_matrix(s, "T", &lr.t);
    let starts: Vec<usize> = lr.diagonal.iter().map(|d| d.0).collect();
    let sizes: Vec<usize> = lr.diagonal.iter().map(|d| d.1).collect();
    let ends: Vec<usize> = lr.diagonal.iter().map(|d| d.2).collect();
    local_indices(s, "DIAG_START", &starts);
    local_indices(s, "DIAG_SIZE", &sizes);
    local_indices(s, "DIAG_END", &ends);
    local_matrix(s, "G0", &lr.g0);
    local_matrix(s, "L", &lr.l);
    local_matrix(s, "VT", &lr.vt);
    local_indices(s, "ROWS", &lr.rows);
    if needs_col_table(lr) {
        local_indices(s, "COLS", &lr.cols);
    }
    if sz > 0 {
        local_matrix(s, "F", &lr.f);
        local_matrix(s, "NOO", &lr.n_oo);
        local_matrix(s, "UO", &lr.u_o);
        local_indices(s, "OBLOCK", &lr.other_blocks);
    }
    if let Some(pm) = &lr.p {
        local_matrix(s, "P", pm);
    }
    let _ = writeln!(
        s,
        "        (void)a;\n        (void)r;\n        /* (I - d_t T) [Yu Yn E] = G0 by back substitution over the diagonal\n           \
         blocks of T (1x1, or 2x2 by Cramer's rule), last block first, within\n           \
         each diagonal group of T. */\n        \
         for (i = 0; i < {n}; ++i) {{\n            for (q = 0; q < {k1}; ++q) {{\n                g[i][q] = G0[i][q];\n            }}\n        }}\n        \
         for (b = 0; b < {nd}; ++b) {{\n            const int i0 = DIAG_START[b], size = DIAG_SIZE[b], end = DIAG_END[b];\n            \
         {update}if (size == 1) {{\n                const double pivot = 1.0 - dt * T[i0][i0];\n                double inv;\n                \
         pivots_ok &= pivot != 0.0;\n                inv = 1.0 / pivot;\n                \
         for (q = 0; q < {k1}; ++q) {{\n                    g[i0][q] *= inv;\n                }}\n            }} else {{\n                \
         const double a0 = 1.0 - dt * T[i0][i0], b0 = -dt * T[i0][i0 + 1];\n                \
         const double c0 = -dt * T[i0 + 1][i0], e0 = 1.0 - dt * T[i0 + 1][i0 + 1];\n                \
         const double det = a0 * e0 - b0 * c0;\n                double inv;\n                \
         pivots_ok &= det != 0.0;\n                inv = 1.0 / det;\n                \
         for (q = 0; q < {k1}; ++q) {{\n                    const double x0 = g[i0][q], x1 = g[i0 + 1][q];\n                    \
         g[i0][q] = (e0 * x0 - b0 * x1) * inv;\n                    g[i0 + 1][q] = (a0 * x1 - c0 * x0) * inv;\n                }}\n            }}\n        }}\n        \
         /* Condition estimate: |I - d_t T|_1 <= 1 + |d_t| |T|_1 times the largest\n           \
         |(I - d_t T)^-1 e|_1 over the probing vectors e (unit 1-norm). */\n        \
         for (q = {est}; q < {k1}; ++q) {{\n            double sum = 0.0;\n            \
         for (j = 0; j < {n}; ++j) {{\n                const double v = g[j][q];\n                sum += v < 0.0 ? -v : v;\n            }}\n            \
         inv_norm = (sum > inv_norm || sum != sum) ? sum : inv_norm;\n        }}\n        \
         cond = (1.0 + (dt < 0.0 ? -dt : dt) * {tn}) * {xc} * inv_norm;\n        \
         if (!pivots_ok || !(cond <= {limit})) {{\n            status |= 2;\n        }}\n        \
         /* z = [e; d_t y]: e = Delta_o x_o, y the dominant occurrences in the Schur basis. */\n        \
         for (i = 0; i < {zr}; ++i) {{\n            for (q = 0; q < {r2p}; ++q) {{\n                z[i][q] = 0.0;\n            }}\n        }}",
        nd = lr.diagonal.len(),
        // Nothing to update when every diagonal group is one block (T split
        // completely).
        update = if lr.diagonal.iter().any(|&(i, size, end)| end > i + size) {
            format!(
                "for (r = i0; r < i0 + size; ++r) {{\n                double row[{k1}];\n                \
                 for (q = 0; q < {k1}; ++q) {{\n                    row[q] = g[r][q];\n                }}\n                \
                 for (j = i0 + size; j < end; ++j) {{\n                    const double cf = dt * T[r][j];\n                    \
                 for (q = 0; q < {k1}; ++q) {{\n                        row[q] += cf * g[j][q];\n                    }}\n                }}\n                \
                 for (q = 0; q < {k1}; ++q) {{\n                    g[r][q] = row[q];\n                }}\n            }}\n            "
            )
        } else {
            "(void)end;\n            ".to_string()
        },
        tn = lit(lr.t_norm1),
        xc = lit(lr.x_cond),
        limit = lit(crate::runtime::CONDITION_LIMIT),
        zr = sz + n
    );
    if sz > 0 {
        let _ = writeln!(
            s,
            "        /* (I - (Noo + d_t F Yn) Delta_o) x_o = Uo + d_t F Yu */\n        \
             {p}_product({sz}, {k1}, {n}, 1.0, &F[0][0], {n}, &g[0][0], {k1}, NULL, 0, &fg[0][0], {k1});\n        \
             for (a = 0; a < {sz}; ++a) {{\n            for (b = 0; b < {sz}; ++b) {{\n                l[a][b] = -(NOO[a][b] + dt * fg[a][{r2} + b]) * d[OBLOCK[b]];\n            }}\n            l[a][a] += 1.0;\n            \
             for (c = 0; c < {r2}; ++c) {{\n                x[a][c] = UO[a][c] + dt * fg[a][c];\n            }}\n        }}\n        \
             {{\n            double lu_work[SDT_LU_WORK({sz})];\n            status |= {p}_lu_{sz}_{r2}(l, x, lu_work);\n        }}\n        \
             for (a = 0; a < {sz}; ++a) {{\n            for (c = 0; c < {r2}; ++c) {{\n                z[a][c] = d[OBLOCK[a]] * x[a][c];\n            }}\n        }}"
        );
    }
    // z[s + j] = d_t (Yu + Yn e)[j]; then K = L z, H = P K.
    if sz > 0 {
        let _ = writeln!(
            s,
            "        /* y = Yu + Yn e (the entries past r2 are padding, never read into the result) */\n        \
             {p}_product({n}, {r2p}, {sz}, dt, &g[0][{r2}], {k1}, &z[0][0], {r2p}, &g[0][0], {k1}, &z[{sz}][0], {r2p});"
        );
    } else {
        let _ = writeln!(
            s,
            "        /* y = Yu (the entries past r2 are padding, never read into the result) */\n        \
             for (j = 0; j < {n}; ++j) {{\n            for (q = 0; q < {r2p}; ++q) {{\n                z[j][q] = dt * g[j][q];\n            }}\n        }}"
        );
    }
    let _ = writeln!(
        s,
        "        {p}_product({nl}, {r2p}, {}, 1.0, &L[0][0], {}, &z[0][0], {r2p}, NULL, 0, &k[0][0], {r2p});",
        sz + n,
        sz + n
    );
    if lr.p.is_some() {
        let _ = writeln!(
            s,
            "        {p}_product({nr}, {r2p}, {r1}, 1.0, &P[0][0], {r1}, &k[0][0], {r2p}, NULL, 0, &h[0][0], {r2p});"
        );
    }
    // The rows of P K V^T, all at once.
    let _ = writeln!(
        s,
        "        {p}_product({nr}, {ncp}, {r2}, 1.0, &{h}[0][0], {r2p}, &VT[0][0], {ncp}, NULL, 0, &acc[0][0], {ncp});"
    );
    // Only the entries written here can be non-finite (the constant part
    // was checked at generation). Rows of [A B] first, then of [C D]; the
    // columns of x, then of u; no loop is dead (gcc checks bounds there too).
    for (from, to, xp, up, minus_row) in [(0, nrx, "a", "b", 0), (nrx, nr, "c", "d", nx)] {
        if from == to {
            continue;
        }
        let minus = if minus_row > 0 {
            format!(" - {minus_row}")
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "        for (i = {from}; i < {to}; ++i) {{\n            const int row = ROWS[i]{minus};"
        );
        if ncx > 0 {
            scatter(s, &format!("out->{xp}[row]"), 0, &lr.cols[..ncx], 0);
        }
        if ncols > ncx {
            scatter(s, &format!("out->{up}[row]"), ncx, &lr.cols[ncx..], nx);
        }
        s.push_str("        }\n");
    }
    s.push_str("        if (!(check == 0.0)) {\n            status |= 4;\n        }\n    }\n");
}

/// Whether the low-rank update indexes its columns through a table: when
/// the state or the input columns it changes are not one contiguous run.
pub(crate) fn needs_col_table(lr: &LowRank) -> bool {
    let run = |c: &[usize]| c.windows(2).all(|w| w[1] == w[0] + 1);
    !(run(&lr.cols[..lr.ncols_x]) && run(&lr.cols[lr.ncols_x..]))
}

/// `row[col - minus] += acc[i][first + c]` over the columns `cols` of one
/// part (`x` or `u`) of a row of the low-rank update, and `check += e - e`
/// (zero for a finite entry, NaN otherwise): no branch in the loop, which
/// the compiler vectorises when the columns are one contiguous run (then
/// written without the index table).
fn scatter(s: &mut String, row: &str, first: usize, cols: &[usize], minus: usize) {
    let n = cols.len();
    let contiguous = cols.windows(2).all(|w| w[1] == w[0] + 1);
    if contiguous {
        let _ = writeln!(
            s,
            "            {{\n                double *restrict to = &{row}[{}];\n                \
             const double *restrict add = &acc[i][{first}];\n                \
             for (c = 0; c < {n}; ++c) {{\n                    const double e = to[c] + add[c];\n                    \
             to[c] = e;\n                    check += e - e;\n                }}\n            }}",
            cols[0] - minus
        );
    } else {
        let m = if minus > 0 {
            format!(" - {minus}")
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "            for (c = {first}; c < {}; ++c) {{\n                double *e = &{row}[COLS[c]{m}];\n                \
             const double v = *e + acc[i][c];\n                *e = v;\n                check += v - v;\n            }}",
            first + n
        );
    }
}
