//! The generated sensitivities (both back ends): `A, B, C, D` at a
//! parameter point and their exact derivatives with respect to every
//! parameter, per physical unit (per radian for angles), for on-board
//! parameter estimation. Rust `eval_with_sensitivities` (and `_into`) on
//! the model's type, C `NAME_eval_sens`.
//!
//! The model itself is the generated `eval` (same values, same status);
//! the derivatives are the runtime's (`sdt_core::lft`, module
//! `derivative`): with `P = I - D22 Delta` factored once (dense, fixed-size
//! LU with partial pivoting of the runtime),
//! `R = P^-1 [C2 D21]` (one solve), `Z^T = P^-T Delta [B2; D12]^T` (one
//! transposed solve), `L^T = [B2; D12]^T + D22^T Z^T`, and
//! `dF / dp_q = (d delta_k / d p_q) sum_{i in block k} L[:, i] R[i, :]`.
//! `R` lives on the columns of `[x; u]` where `[C2 D21]` has a nonzero
//! entry, `L` on the rows of `[xd; y]` where `[B2; D12]` has one: the
//! derivatives are zero elsewhere. This solve is its own, independent of
//! the plan of `eval`.

use std::fmt::Write;

use super::lit;
use super::plan::Plan;
use super::source::Source;

/// What the sensitivity functions print, worked out from the LFT.
#[derive(Debug, Clone)]
pub(crate) struct Sensitivity {
    /// Total occurrences (size of `P`).
    nw: usize,
    /// Rows of `[xd; y]` where `[B2; D12]` has a nonzero entry (sorted).
    rows: Vec<usize>,
    /// Columns of `[x; u]` where `[C2 D21]` has a nonzero entry (sorted).
    cols: Vec<usize>,
    /// `(i, j, block of j, D22[i][j])`, the nonzero entries of `D22`.
    loop_terms: Vec<(usize, usize, usize, f64)>,
    /// `(i, c, [C2 D21][i][cols[c]])`, nonzero.
    right: Vec<(usize, usize, f64)>,
    /// `(j, r, block of j, [B2; D12][rows[r]][j])`, nonzero.
    left: Vec<(usize, usize, usize, f64)>,
    /// Per block: its parameter (index into the plan's) and its
    /// occurrences `first..end`.
    blocks: Vec<(usize, usize, usize)>,
}

impl Sensitivity {
    pub(crate) fn new(source: &Source<'_>, plan: &Plan) -> Sensitivity {
        let lft = source.lft;
        let (nx, nu, ny, nw) = (lft.nx(), lft.nu(), lft.ny(), lft.delta_size());
        let (n1, n2) = (nx + ny, nx + nu);
        let m = lft.m();
        let mut occ_block = Vec::with_capacity(nw);
        let mut blocks = Vec::with_capacity(lft.blocks().len());
        for (k, b) in lft.blocks().iter().enumerate() {
            let first = occ_block.len();
            occ_block.extend(std::iter::repeat_n(k, b.occurrences));
            blocks.push((plan.blocks[k].param, first, occ_block.len()));
        }
        let rows: Vec<usize> = (0..n1)
            .filter(|&r| (0..nw).any(|j| m[(r, n2 + j)] != 0.0))
            .collect();
        let cols: Vec<usize> = (0..n2)
            .filter(|&c| (0..nw).any(|i| m[(n1 + i, c)] != 0.0))
            .collect();
        let mut loop_terms = Vec::new();
        for i in 0..nw {
            for (j, &block) in occ_block.iter().enumerate() {
                let v = m[(n1 + i, n2 + j)];
                if v != 0.0 {
                    loop_terms.push((i, j, block, v));
                }
            }
        }
        let mut right = Vec::new();
        for i in 0..nw {
            for (c, &col) in cols.iter().enumerate() {
                let v = m[(n1 + i, col)];
                if v != 0.0 {
                    right.push((i, c, v));
                }
            }
        }
        let mut left = Vec::new();
        for (j, &block) in occ_block.iter().enumerate() {
            for (r, &row) in rows.iter().enumerate() {
                let v = m[(row, n2 + j)];
                if v != 0.0 {
                    left.push((j, r, block, v));
                }
            }
        }
        Sensitivity {
            nw,
            rows,
            cols,
            loop_terms,
            right,
            left,
            blocks,
        }
    }

    /// The derivatives are all zero: no occurrence, or nothing for `W` to
    /// change (`[B2; D12]` or `[C2 D21]` zero).
    fn trivial(&self) -> bool {
        self.nw == 0 || self.rows.is_empty() || self.cols.is_empty()
    }

    /// The runtime kernels `NAME_eval_sens` calls (for the per-model C runtime).
    pub(crate) fn c_kernels(&self) -> &'static [&'static str] {
        if self.trivial() {
            &[]
        } else {
            &[
                "sdt_lu_factor",
                "sdt_lu_solve_factored",
                "sdt_lu_solve_transposed_factored",
            ]
        }
    }
}

/// `const NAME: [TY; n] = [...];` (Rust) or `static const TY NAME[n] = {...};`
/// (C), four entries a line.
fn table(s: &mut String, rust: bool, name: &str, ty: &str, entries: &[String]) {
    if !rust && entries.is_empty() {
        return;
    }
    let indent = if rust { "        " } else { "    " };
    if rust {
        let _ = write!(s, "{indent}const {name}: [{ty}; {}] = [", entries.len());
    } else {
        let _ = write!(
            s,
            "{indent}static const {ty} {name}[{}] = {{",
            entries.len()
        );
    }
    for (n, e) in entries.iter().enumerate() {
        if n % 4 == 0 {
            let _ = write!(s, "\n{indent}    ");
        } else {
            s.push(' ');
        }
        s.push_str(e);
        s.push(',');
    }
    let _ = writeln!(s, "\n{indent}{}", if rust { "];" } else { "};" });
}

/// The statements setting `d[k]`, the normalised value of block `k`, and
/// `rate[k] = d delta_k / d p` (per unit of the parameter, per radian for
/// an angle) from the parameter (`p.name` in Rust, `p->name` in C).
fn block_statements(plan: &Plan, k: usize, rust: bool) -> String {
    let b = &plan.blocks[k];
    let q = &plan.params[b.param];
    let (field, tan, decl) = if rust {
        (format!("p.{}", q.name), "rt::tan", "let v")
    } else {
        (format!("p->{}", q.name), "tan", "const double v")
    };
    let (c, hw) = (lit(b.center), lit(b.half_width));
    let ind = "        ";
    let ind = if rust { ind } else { &ind[4..] };
    if q.angle {
        // v = tan(theta / 4), dv / dtheta = (1 + v^2) / 4.
        format!(
            "{ind}{{
{ind}    {decl} = {tan}({field} / 4.0);
{ind}    d[{k}] = (v - {c}) / {hw};
{ind}    rate[{k}] = 0.25 * (1.0 + v * v) / {hw};
{ind}}}
"
        )
    } else {
        format!(
            "{ind}d[{k}] = ({field} - {c}) / {hw};
{ind}rate[{k}] = 1.0 / {hw};
"
        )
    }
}

/// The Rust functions, an inherent `impl` of the model's type appended to
/// the module.
pub(crate) fn rust(plan: &Plan, sens: &Sensitivity) -> String {
    let camel = &plan.camel;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n#[allow(unused, non_snake_case, clippy::all)]\nimpl {camel} {{\n    \
         /// `A, B, C, D` at `p` (as `eval`, the same values and status) and\n    \
         /// their exact derivatives with respect to each parameter, in\n    \
         /// declaration order: `dout[q].a` is `dA / dp_q` per unit of `p_q`\n    \
         /// (SI; per radian for an angle), zero for a parameter the model\n    \
         /// does not depend on. Status: that of `eval` (out of range,\n    \
         /// singular), `SINGULAR` if the loop matrix `I - D22 Delta` has a\n    \
         /// zero pivot, `NOT_FINITE` if a derivative is not finite.\n    \
         pub fn eval_with_sensitivities(p: &Params) -> (FixedStateSpace<NX, NU, NY>, [FixedStateSpace<NX, NU, NY>; NP], Status) {{\n        \
         let mut out = FixedStateSpace::zeroed();\n        \
         let mut dout = [FixedStateSpace::zeroed(); NP];\n        \
         let status = Self::eval_with_sensitivities_into(p, &mut out, &mut dout);\n        \
         (out, dout, status)\n    }}\n\n    \
         /// [`eval_with_sensitivities`](Self::eval_with_sensitivities) into\n    \
         /// the caller's storage (nothing allocated, nothing kept).\n    \
         pub fn eval_with_sensitivities_into(p: &Params, out: &mut FixedStateSpace<NX, NU, NY>, dout: &mut [FixedStateSpace<NX, NU, NY>; NP]) -> Status {{\n        \
         let mut status = <Self as GeneratedModel<NX, NU, NY>>::eval_into(p, out);\n        \
         for x in dout.iter_mut() {{\n            *x = FixedStateSpace::zeroed();\n        }}"
    );
    if sens.trivial() {
        s.push_str("        // The model does not depend on its parameters through W.\n        status\n    }\n}\n");
        return s;
    }
    rust_body(&mut s, plan, sens);
    s.push_str("    }\n}\n");
    s
}

fn rust_body(s: &mut String, plan: &Plan, sens: &Sensitivity) {
    let (nw, nk, nl, nb) = (sens.nw, sens.cols.len(), sens.rows.len(), sens.blocks.len());
    let _ = writeln!(
        s,
        "        const SENS_NW: usize = {nw};\n        const SENS_NK: usize = {nk};\n        const SENS_NL: usize = {nl};"
    );
    let _ = writeln!(
        s,
        "        // Normalised value of each block, and its derivative per unit of the parameter.\n        \
         let mut d = [0.0f64; {nb}];\n        let mut rate = [0.0f64; {nb}];"
    );
    for k in 0..nb {
        s.push_str(&block_statements(plan, k, true));
    }
    table(
        s,
        true,
        "SENS_LOOP",
        "(usize, usize, usize, f64)",
        &sens
            .loop_terms
            .iter()
            .map(|&(i, j, k, v)| format!("({i}, {j}, {k}, {})", lit(v)))
            .collect::<Vec<_>>(),
    );
    table(
        s,
        true,
        "SENS_RIGHT",
        "(usize, usize, f64)",
        &sens
            .right
            .iter()
            .map(|&(i, c, v)| format!("({i}, {c}, {})", lit(v)))
            .collect::<Vec<_>>(),
    );
    table(
        s,
        true,
        "SENS_LEFT",
        "(usize, usize, usize, f64)",
        &sens
            .left
            .iter()
            .map(|&(j, r, k, v)| format!("({j}, {r}, {k}, {})", lit(v)))
            .collect::<Vec<_>>(),
    );
    table(
        s,
        true,
        "SENS_ROWS",
        "usize",
        &sens.rows.iter().map(usize::to_string).collect::<Vec<_>>(),
    );
    table(
        s,
        true,
        "SENS_COLS",
        "usize",
        &sens.cols.iter().map(usize::to_string).collect::<Vec<_>>(),
    );
    table(
        s,
        true,
        "SENS_BLOCKS",
        "(usize, usize, usize)",
        &sens
            .blocks
            .iter()
            .map(|&(q, first, end)| format!("({q}, {first}, {end})"))
            .collect::<Vec<_>>(),
    );
    s.push_str(
        "        // P = I - D22 Delta, factored once (partial pivoting).
        let mut lu = [[0.0f64; SENS_NW]; SENS_NW];
        for i in 0..SENS_NW {
            lu[i][i] = 1.0;
        }
        for &(i, j, k, v) in SENS_LOOP.iter() {
            lu[i][j] -= v * d[k];
        }
        let mut piv = [0usize; SENS_NW];
        status |= rt::lu_factor(&mut lu, &mut piv);
        // R = P^-1 [C2 D21] on the columns SENS_COLS.
        let mut r = [[0.0f64; SENS_NK]; SENS_NW];
        for &(i, c, v) in SENS_RIGHT.iter() {
            r[i][c] = v;
        }
        rt::lu_solve_factored(&lu, &piv, &mut r);
        // Z^T = P^-T Delta [B2; D12]^T and L^T = [B2; D12]^T + D22^T Z^T on
        // the rows SENS_ROWS.
        let mut z = [[0.0f64; SENS_NL]; SENS_NW];
        let mut l = [[0.0f64; SENS_NL]; SENS_NW];
        for &(j, row, k, v) in SENS_LEFT.iter() {
            z[j][row] = d[k] * v;
            l[j][row] = v;
        }
        rt::lu_solve_transposed_factored(&lu, &piv, &mut z);
        for &(i, j, _, v) in SENS_LOOP.iter() {
            rt::axpy(v, &z[i], &mut l[j]);
        }
        // dF / dp_q = rate_k sum over block k's occurrences of L[:, i] R[i, :].
        let mut finite = true;
        for (k, &(q, first, end)) in SENS_BLOCKS.iter().enumerate() {
            let dq = &mut dout[q];
            for (a, &row) in SENS_ROWS.iter().enumerate() {
                let mut acc = [0.0f64; SENS_NK];
                for i in first..end {
                    // L is sparse where Delta is (mostly) zero: L = [B2; D12] at 0.
                    let coef = rate[k] * l[i][a];
                    if coef != 0.0 {
                        rt::axpy(coef, &r[i], &mut acc);
                    }
                }
                finite &= if row < NX {
                    rt::scatter_add(&acc, &SENS_COLS, &mut dq.a[row], &mut dq.b[row])
                } else {
                    rt::scatter_add(&acc, &SENS_COLS, &mut dq.c[row - NX], &mut dq.d[row - NX])
                };
            }
        }
        if !finite {
            status |= Status::NOT_FINITE;
        }
        status
",
    );
}

/// The C declaration, for the header.
pub(crate) fn c_declaration(plan: &Plan) -> String {
    let p = plan.name.as_str();
    let dout = if plan.params.is_empty() {
        format!("{p}_ss_t *dout")
    } else {
        format!("{p}_ss_t dout[{p}_NP]")
    };
    format!(
        "/* A, B, C, D at p (as {p}_eval: the same values and status) and their exact\n   \
         derivatives with respect to each parameter, in declaration order: dout[q].a\n   \
         is dA/dp_q per unit of p_q (SI; per radian for an angle), zero for a parameter\n   \
         the model does not depend on. Also 2 if the loop matrix I - D22 Delta has a\n   \
         zero pivot, 4 if a derivative is not finite, 8 (nothing computed) for a null\n   \
         pointer{}. */\n\
         int  {p}_eval_sens(const {p}_params_t *p, {p}_ss_t *out, {dout});\n",
        if plan.params.is_empty() {
            " (dout is not used: no parameters)"
        } else {
            ""
        }
    )
}

/// The C definition, for the source (after `eval`).
pub(crate) fn c_source(plan: &Plan, sens: &Sensitivity) -> String {
    let p = plan.name.as_str();
    let (nx, nu, ny, np) = (plan.nx, plan.nu, plan.ny, plan.params.len());
    let ax = nx.max(1);
    let mut s = String::new();
    let dout = if np == 0 {
        format!("{p}_ss_t *dout")
    } else {
        format!("{p}_ss_t dout[{p}_NP]")
    };
    // Every entry of each derivative to zero (the state arrays of a model
    // without states are 1-sized placeholders).
    let _ = writeln!(
        s,
        "\n/* Every entry of s to zero. */\nstatic void {p}_sens_zero({p}_ss_t *s)\n{{\n    int i, j;\n    \
         for (i = 0; i < {ax}; ++i) {{\n        for (j = 0; j < {ax}; ++j) {{\n            s->a[i][j] = 0.0;\n        }}\n        \
         for (j = 0; j < {nu}; ++j) {{\n            s->b[i][j] = 0.0;\n        }}\n    }}\n    \
         for (i = 0; i < {ny}; ++i) {{\n        for (j = 0; j < {ax}; ++j) {{\n            s->c[i][j] = 0.0;\n        }}\n        \
         for (j = 0; j < {nu}; ++j) {{\n            s->d[i][j] = 0.0;\n        }}\n    }}\n}}\n\n\
         int {p}_eval_sens(const {p}_params_t *p, {p}_ss_t *out, {dout})\n{{\n    int status;\n    int q;"
    );
    if sens.trivial() {
        let _ = writeln!(
            s,
            "    if (p == NULL || out == NULL{}) {{\n        return 8;\n    }}\n    \
             (void){p}_sens_zero;\n    status = {p}_eval(p, out);\n    \
             /* The model does not depend on its parameters through W. */\n    \
             for (q = 0; q < {np}; ++q) {{\n        {p}_sens_zero(&dout[q]);\n    }}\n    \
             (void)dout;\n    return status;\n}}",
            if np == 0 { "" } else { " || dout == NULL" }
        );
        return s;
    }
    let (nw, nk, nl, nb) = (sens.nw, sens.cols.len(), sens.rows.len(), sens.blocks.len());
    let nloop = sens.loop_terms.len();
    let nkx = sens.cols.iter().filter(|&&c| c < nx).count();
    let nlx = sens.rows.iter().filter(|&&r| r < nx).count();
    let _ = writeln!(
        s,
        "    int i, j, a, c, k;\n    int finite = 1;\n    double d[{nb}], rate[{nb}];\n    \
         /* P = I - D22 Delta and its factors; R = P^-1 [C2 D21] on the columns\n       \
         sens_cols; Z^T = P^-T Delta [B2; D12]^T and L^T on the rows sens_rows. */\n    \
         double lu[{nw}][{nw}];\n    int piv[{nw}];\n    double r[{nw}][{nk}];\n    double z[{nw}][{nl}];\n    double l[{nw}][{nl}];\n    double acc[{nk}];"
    );
    // ISO C has no zero-size arrays: no table (and no loop over it) for a
    // D22 of zeros.
    let has_loop = !sens.loop_terms.is_empty();
    table(
        &mut s,
        false,
        "sens_loop",
        "struct { int i, j, k; double v; }",
        &sens
            .loop_terms
            .iter()
            .map(|&(i, j, k, v)| format!("{{{i}, {j}, {k}, {}}}", lit(v)))
            .collect::<Vec<_>>(),
    );
    table(
        &mut s,
        false,
        "sens_right",
        "struct { int i, c; double v; }",
        &sens
            .right
            .iter()
            .map(|&(i, c, v)| format!("{{{i}, {c}, {}}}", lit(v)))
            .collect::<Vec<_>>(),
    );
    table(
        &mut s,
        false,
        "sens_left",
        "struct { int j, r, k; double v; }",
        &sens
            .left
            .iter()
            .map(|&(j, r, k, v)| format!("{{{j}, {r}, {k}, {}}}", lit(v)))
            .collect::<Vec<_>>(),
    );
    table(
        &mut s,
        false,
        "sens_rows",
        "int",
        &sens.rows.iter().map(usize::to_string).collect::<Vec<_>>(),
    );
    table(
        &mut s,
        false,
        "sens_cols",
        "int",
        &sens.cols.iter().map(usize::to_string).collect::<Vec<_>>(),
    );
    table(
        &mut s,
        false,
        "sens_blocks",
        "struct { int param, first, end; }",
        &sens
            .blocks
            .iter()
            .map(|&(q, first, end)| format!("{{{q}, {first}, {end}}}"))
            .collect::<Vec<_>>(),
    );
    let _ = writeln!(
        s,
        "    if (p == NULL || out == NULL || dout == NULL) {{\n        return 8;\n    }}\n    \
         status = {p}_eval(p, out);\n    for (q = 0; q < {np}; ++q) {{\n        {p}_sens_zero(&dout[q]);\n    }}"
    );
    for k in 0..nb {
        s.push_str(&block_statements(plan, k, false));
    }
    let _ = writeln!(
        s,
        "    for (i = 0; i < {nw}; ++i) {{\n        for (j = 0; j < {nw}; ++j) {{\n            lu[i][j] = i == j ? 1.0 : 0.0;\n        }}\n        \
         for (c = 0; c < {nk}; ++c) {{\n            r[i][c] = 0.0;\n        }}\n        \
         for (a = 0; a < {nl}; ++a) {{\n            z[i][a] = 0.0;\n            l[i][a] = 0.0;\n        }}\n    }}\n    \
         {set_loop}\
         if (sdt_lu_factor(&lu[0][0], {nw}, piv) != 0) {{\n        status |= 2;\n    }}\n    \
         for (i = 0; i < {nright}; ++i) {{\n        r[sens_right[i].i][sens_right[i].c] = sens_right[i].v;\n    }}\n    \
         sdt_lu_solve_factored(&lu[0][0], piv, {nw}, &r[0][0], {nk});\n    \
         for (i = 0; i < {nleft}; ++i) {{\n        z[sens_left[i].j][sens_left[i].r] = d[sens_left[i].k] * sens_left[i].v;\n        \
         l[sens_left[i].j][sens_left[i].r] = sens_left[i].v;\n    }}\n    \
         sdt_lu_solve_transposed_factored(&lu[0][0], piv, {nw}, &z[0][0], {nl});\n    \
         {add_loop}\
         /* dF/dp_q = rate_k sum over block k's occurrences of L[:, i] R[i, :]. */\n    \
         for (k = 0; k < {nb}; ++k) {{\n        {p}_ss_t *dq = &dout[sens_blocks[k].param];",
        set_loop = if has_loop {
            format!("for (i = 0; i < {nloop}; ++i) {{\n        lu[sens_loop[i].i][sens_loop[i].j] -= sens_loop[i].v * d[sens_loop[i].k];\n    }}\n    ")
        } else {
            String::new()
        },
        add_loop = if has_loop {
            format!("for (i = 0; i < {nloop}; ++i) {{\n        const double v = sens_loop[i].v;\n        \
                     for (a = 0; a < {nl}; ++a) {{\n            l[sens_loop[i].j][a] += v * z[sens_loop[i].i][a];\n        }}\n    }}\n    ")
        } else {
            String::new()
        },
        nright = sens.right.len(),
        nleft = sens.left.len(),
    );
    let minus_nx = if nx > 0 {
        format!(" - {nx}")
    } else {
        String::new()
    };
    // Rows of [A B] then of [C D], columns of x then of u: no dead branch
    // (gcc checks array bounds at -O2 in dead branches too).
    for (from, to, x_part, u_part, row_shift) in [
        (0, nlx, "a", "b", ""),
        (nlx, nl, "c", "d", minus_nx.as_str()),
    ] {
        if from == to {
            continue;
        }
        let _ = writeln!(
            s,
            "        for (a = {from}; a < {to}; ++a) {{\n            const int row = sens_rows[a]{row_shift};\n            \
             for (c = 0; c < {nk}; ++c) {{\n                acc[c] = 0.0;\n            }}\n            \
             for (i = sens_blocks[k].first; i < sens_blocks[k].end; ++i) {{\n                const double coef = rate[k] * l[i][a];\n                \
             if (coef == 0.0) {{\n                    continue;\n                }}\n                \
             for (c = 0; c < {nk}; ++c) {{\n                    acc[c] += coef * r[i][c];\n                }}\n            }}"
        );
        if nkx > 0 {
            let _ = writeln!(
                s,
                "            for (c = 0; c < {nkx}; ++c) {{\n                double *e = &dq->{x_part}[row][sens_cols[c]];\n                \
                 *e += acc[c];\n                finite &= *e - *e == 0.0;\n            }}"
            );
        }
        if nk > nkx {
            let _ = writeln!(
                s,
                "            for (c = {nkx}; c < {nk}; ++c) {{\n                double *e = &dq->{u_part}[row][sens_cols[c]{minus_nx}];\n                \
                 *e += acc[c];\n                finite &= *e - *e == 0.0;\n            }}"
            );
        }
        s.push_str("        }\n");
    }
    s.push_str("    }\n    if (!finite) {\n        status |= 4;\n    }\n    return status;\n}\n");
    s
}
