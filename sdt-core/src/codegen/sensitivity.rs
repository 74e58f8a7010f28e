//! The generated sensitivities (both back ends): `A, B, C, D` at a
//! parameter point and their exact derivatives with respect to every
//! parameter, per physical unit (per radian for angles), for on-board
//! parameter estimation. Rust `eval_with_sensitivities` (and `_into`) on
//! the model's type, C `NAME_eval_sens` (and `NAME_eval_sens_ws`, its
//! arrays in the caller's work space).
//!
//! The model itself is the generated `eval` (same values, same status);
//! the derivatives are the runtime's (`sdt_core::lft`, module
//! `derivative`): with `P = I - D22 Delta`, `R = P^-1 [C2 D21]`,
//! `Z^T = P^-T Delta [B2; D12]^T`, `L^T = [B2; D12]^T + D22^T Z^T`, and
//! `dF / dp_q = (d delta_k / d p_q) sum_{i in block k} L[:, i] R[i, :]`.
//! `R` lives on the columns of `[x; u]` where `[C2 D21]` has a nonzero
//! entry, `L` on the rows of `[xd; y]` where `[B2; D12]` has one: the
//! derivatives are zero elsewhere.
//!
//! Where `eval` solves the loop by its steps (`super::plan`), the
//! sensitivities reuse that solve: `eval_kept` (the body of `eval`) keeps
//! `R` (the rows of each step before the scaling by `Delta`) and the LU
//! factors and row exchanges of each group of coupled occurrences; `P` is
//! block lower triangular in the order of the steps, so the transposed
//! solve runs the steps in reverse order, each group's block by its kept
//! factors, each single occurrence by one division. Nothing is factored
//! twice, and every table read (`D22`, `[C2 D21]`, `[B2; D12]` and their
//! indices) is the eval's own, at module (file) scope. Where `eval` uses
//! the low-rank form (`super::ops::LowRank`, no factors of `P` and no `W`),
//! the cheapest is to factor `P` here once (dense, fixed-size LU with
//! partial pivoting of the runtime), `R` by one solve, `Z^T` by one
//! transposed solve, from tables of its own (the low-rank `eval` has no
//! table of these entries).

use std::fmt::Write;

use super::lit;
use super::ops::Step;
use super::plan::Plan;
use super::source::Source;

/// What the sensitivity functions print, worked out from the LFT and the
/// plan of `eval`.
#[derive(Debug, Clone)]
pub(crate) struct Sensitivity {
    /// Total occurrences (size of `P`).
    nw: usize,
    /// Rows of `[xd; y]` where `[B2; D12]` has a nonzero entry (sorted):
    /// the rows of the eval's output product when it has one.
    rows: Vec<usize>,
    /// Columns of `[x; u]` where `[C2 D21]` has a nonzero entry (sorted):
    /// the plan's `cols`.
    cols: Vec<usize>,
    /// The block of each occurrence.
    occ_block: Vec<usize>,
    /// Per block: its parameter (index into the plan's) and its
    /// occurrences `first..end`.
    blocks: Vec<(usize, usize, usize)>,
    /// The derivatives reuse the eval's loop solve (its steps' tables, its
    /// `R` and the factors of each group of coupled occurrences); `false`
    /// for the low-rank plan, which factors no `I - D22 Delta`: the
    /// sensitivities then factor it themselves from their own tables
    /// `loop_terms`, `right`, `left` (the eval has no copy of them).
    reuse: bool,
    /// With `reuse`, per `Step::Loop` of the plan: its index among the
    /// steps, its size, where its factors start in the kept doubles (after
    /// `R`, `nw x nk`) and its exchanges in the kept ints.
    loops: Vec<KeptLoop>,
    /// `(i, j, block of j, D22[i][j])`, the nonzero entries of `D22`
    /// (without `reuse` only).
    loop_terms: Vec<(usize, usize, usize, f64)>,
    /// `(i, c, [C2 D21][i][cols[c]])`, nonzero (without `reuse` only).
    right: Vec<(usize, usize, f64)>,
    /// `(j, r, block of j, [B2; D12][rows[r]][j])`, nonzero (without
    /// `reuse` only).
    left: Vec<(usize, usize, usize, f64)>,
}

/// The factors of one group of coupled occurrences, kept by `eval` for the
/// sensitivities.
#[derive(Debug, Clone, Copy)]
pub(crate) struct KeptLoop {
    pub step: usize,
    pub size: usize,
    pub lu_at: usize,
    pub piv_at: usize,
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
        let trivial = nw == 0 || rows.is_empty() || cols.is_empty();
        let reuse = !trivial && plan.low_rank.is_none() && plan.output.is_some();
        let mut sens = Sensitivity {
            nw,
            rows,
            cols,
            occ_block,
            blocks,
            reuse,
            loops: Vec::new(),
            loop_terms: Vec::new(),
            right: Vec::new(),
            left: Vec::new(),
        };
        if reuse {
            let (mut lu_at, mut piv_at) = (nw * plan.nk(), 0);
            for (step, s) in plan.steps.iter().enumerate() {
                if let Step::Loop { occurrences, .. } = s {
                    let size = occurrences.len();
                    sens.loops.push(KeptLoop {
                        step,
                        size,
                        lu_at,
                        piv_at,
                    });
                    lu_at += size * size;
                    piv_at += size;
                }
            }
            return sens;
        }
        for i in 0..nw {
            for (j, &block) in sens.occ_block.iter().enumerate() {
                let v = m[(n1 + i, n2 + j)];
                if v != 0.0 {
                    sens.loop_terms.push((i, j, block, v));
                }
            }
        }
        for i in 0..nw {
            for (c, &col) in sens.cols.iter().enumerate() {
                let v = m[(n1 + i, col)];
                if v != 0.0 {
                    sens.right.push((i, c, v));
                }
            }
        }
        for (j, &block) in sens.occ_block.iter().enumerate() {
            for (r, &row) in sens.rows.iter().enumerate() {
                let v = m[(row, n2 + j)];
                if v != 0.0 {
                    sens.left.push((j, r, block, v));
                }
            }
        }
        sens
    }

    /// The derivatives are all zero: no occurrence, or nothing for `W` to
    /// change (`[B2; D12]` or `[C2 D21]` zero).
    fn trivial(&self) -> bool {
        self.nw == 0 || self.rows.is_empty() || self.cols.is_empty()
    }

    /// The sensitivities factor `I - D22 Delta` themselves (the low-rank
    /// plan): a zero pivot is then theirs to report.
    pub(crate) fn own_factors(&self) -> bool {
        !self.trivial() && !self.reuse
    }

    /// Doubles `eval` keeps for the sensitivities: `R` (`nw x nk`), then
    /// the factors of each group; 0 without reuse.
    pub(crate) fn kept_doubles(&self, nk: usize) -> usize {
        if self.reuse {
            self.nw * nk + self.loops.iter().map(|l| l.size * l.size).sum::<usize>()
        } else {
            0
        }
    }

    /// Ints `eval` keeps: the exchanges of each group's factors.
    pub(crate) fn kept_ints(&self) -> usize {
        self.loops.iter().map(|l| l.size).sum()
    }

    /// Whether `eval` keeps anything.
    pub(crate) fn reuse(&self) -> bool {
        self.reuse
    }

    /// The runtime kernels `NAME_eval_sens` calls (for the per-model C runtime).
    pub(crate) fn c_kernels(&self) -> &'static [&'static str] {
        if self.trivial() {
            &[]
        } else if self.reuse {
            if self.loops.is_empty() {
                &[]
            } else {
                &["sdt_lu_solve_transposed_factored"]
            }
        } else {
            &[
                "sdt_lu_factor",
                "sdt_lu_solve_factored",
                "sdt_lu_solve_transposed_factored",
            ]
        }
    }
}

/// `static NAME: [TY; n] = [...];` (Rust) or `static const TY NAME[n] = {...};`
/// (C) at module (file) scope, four entries a line; nothing in C for an
/// empty table (ISO C has no zero-size arrays).
fn table(s: &mut String, rust: bool, name: &str, ty: &str, entries: &[String]) {
    if !rust && entries.is_empty() {
        return;
    }
    if rust {
        let _ = write!(
            s,
            "#[allow(unused, non_upper_case_globals, clippy::all)]\nstatic {name}: [{ty}; {}] = [",
            entries.len()
        );
    } else {
        let _ = write!(s, "static const {ty} {name}[{}] = {{", entries.len());
    }
    for (n, e) in entries.iter().enumerate() {
        if n % 4 == 0 {
            s.push_str("\n    ");
        } else {
            s.push(' ');
        }
        s.push_str(e);
        s.push(',');
    }
    let _ = writeln!(s, "\n{}", if rust { "];" } else { "};" });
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
/// the module, with the tables only the sensitivities read (module scope).
pub(crate) fn rust(plan: &Plan, sens: &Sensitivity) -> String {
    let camel = &plan.camel;
    let mut s = String::new();
    let (first, kept) = if sens.reuse {
        (
            "let mut keep = SensKeep::ZERO;\n        \
             let mut status = Self::eval_kept(p, out, Some(&mut keep));",
            "/// The derivatives reuse the loop solve of `eval` (its `R` and\n    \
             /// the LU factors of each group of coupled occurrences): nothing\n    \
             /// is factored twice.\n    ",
        )
    } else if sens.trivial() {
        (
            "let mut status = <Self as GeneratedModel<NX, NU, NY>>::eval_into(p, out);",
            "",
        )
    } else {
        (
            "let mut status = <Self as GeneratedModel<NX, NU, NY>>::eval_into(p, out);",
            "/// The loop matrix `I - D22 Delta` is factored here (the low-rank\n    \
             /// form of `eval` does not factor it).\n    ",
        )
    };
    if !sens.trivial() {
        rust_tables(&mut s, sens);
    }
    let _ = writeln!(
        s,
        "\n#[allow(unused, non_snake_case, clippy::all)]\nimpl {camel} {{\n    \
         /// `A, B, C, D` at `p` (as `eval`, the same values and status) and\n    \
         /// their exact derivatives with respect to each parameter, in\n    \
         /// declaration order: `dout[q].a` is `dA / dp_q` per unit of `p_q`\n    \
         /// (SI; per radian for an angle), zero for a parameter the model\n    \
         /// does not depend on. Status: that of `eval` (out of range,\n    \
         /// singular){}, `NOT_FINITE` if a derivative is not finite.\n    \
         pub fn eval_with_sensitivities(p: &Params) -> (FixedStateSpace<NX, NU, NY>, [FixedStateSpace<NX, NU, NY>; NP], Status) {{\n        \
         let mut out = FixedStateSpace::zeroed();\n        \
         let mut dout = [FixedStateSpace::zeroed(); NP];\n        \
         let status = Self::eval_with_sensitivities_into(p, &mut out, &mut dout);\n        \
         (out, dout, status)\n    }}\n\n    \
         /// [`eval_with_sensitivities`](Self::eval_with_sensitivities) into\n    \
         /// the caller's storage (nothing allocated, nothing kept).\n    \
         {kept}pub fn eval_with_sensitivities_into(p: &Params, out: &mut FixedStateSpace<NX, NU, NY>, dout: &mut [FixedStateSpace<NX, NU, NY>; NP]) -> Status {{\n        \
         {first}\n        \
         for x in dout.iter_mut() {{\n            *x = FixedStateSpace::zeroed();\n        }}",
        if sens.own_factors() {
            ", `SINGULAR` if the loop matrix `I - D22 Delta` has a\n    /// zero pivot"
        } else {
            ""
        }
    );
    if sens.trivial() {
        s.push_str("        // The model does not depend on its parameters through W.\n        status\n    }\n}\n");
        return s;
    }
    let nb = sens.blocks.len();
    let _ = writeln!(
        s,
        "        // Normalised value of each block, and its derivative per unit of the parameter.\n        \
         let mut d = [0.0f64; {nb}];\n        let mut rate = [0.0f64; {nb}];"
    );
    for k in 0..nb {
        s.push_str(&block_statements(plan, k, true));
    }
    if sens.reuse {
        rust_reuse_body(&mut s, plan, sens);
    } else {
        rust_body(&mut s, sens);
    }
    s.push_str("    }\n}\n");
    s
}

/// The tables of the sensitivities at module scope: the blocks and the
/// block of each occurrence, and without reuse the entries of `D22`,
/// `[C2 D21]` and `[B2; D12]` (the low-rank `eval` has no table of them).
fn rust_tables(s: &mut String, sens: &Sensitivity) {
    s.push('\n');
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
    if sens.reuse {
        table(
            s,
            true,
            "SENS_OCC_BLOCK",
            "usize",
            &sens
                .occ_block
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>(),
        );
        return;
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
}

/// `SensKeep`, what `eval_kept` keeps for the sensitivities (an empty
/// struct when it keeps nothing), for the Rust module.
pub(crate) fn rust_keep(plan: &Plan, sens: &Sensitivity) -> String {
    if !sens.reuse {
        return "\n/// What `eval` keeps for the sensitivities: nothing for this model.\n\
                #[derive(Debug, Clone, Copy)]\nstruct SensKeep;\n"
            .to_string();
    }
    let (nw, nk) = (sens.nw, plan.nk());
    let mut fields = format!("    r: [[f64; {nk}]; {nw}],\n");
    let mut zero = format!("        r: [[0.0f64; {nk}]; {nw}],\n");
    for l in &sens.loops {
        let (n, z) = (l.step, l.size);
        let _ = writeln!(
            fields,
            "    lu_{n}: [[f64; {z}]; {z}],\n    piv_{n}: [usize; {z}],"
        );
        let _ = writeln!(
            zero,
            "        lu_{n}: [[0.0f64; {z}]; {z}],\n        piv_{n}: [0usize; {z}],"
        );
    }
    format!(
        "\n/// What `eval` keeps for the sensitivities: `r = (I - D22 Delta)^-1 [C2 D21]`\n\
         /// on the columns `COLS`, and per group of coupled occurrences (step `n`\n\
         /// of the loop solve) the LU factors and row exchanges of its block of\n\
         /// `I - D22 Delta` (`lu_n`, `piv_n`).\n\
         #[allow(non_snake_case)]\n#[derive(Debug, Clone, Copy)]\nstruct SensKeep {{\n{fields}}}\n\n\
         impl SensKeep {{\n    const ZERO: SensKeep = SensKeep {{\n{zero}    }};\n}}\n"
    )
}

/// The statements of `eval_kept` after a `Step::Row` of occurrence `i`
/// (`t` its right-hand side; `den = 1 - D22[i][i] d` when it has a
/// self-loop): `R[i]`.
pub(crate) fn rust_keep_row(sens: &Sensitivity, i: usize, self_loop: bool) -> String {
    if !sens.reuse {
        return String::new();
    }
    let value = if self_loop {
        format!("for c in 0..{} {{\n                    keep.r[{i}][c] = t[c] / den;\n                }}", sens.cols.len())
    } else {
        format!("keep.r[{i}] = t;")
    };
    format!(
        "            if let Some(keep) = keep.as_deref_mut() {{\n                {value}\n            }}\n"
    )
}

/// The statements of `eval_kept` after the solve of `Step::Loop` `n`
/// (`l` its factors, `piv` its exchanges, `t` its rows of `R`).
pub(crate) fn rust_keep_loop(sens: &Sensitivity, n: usize) -> String {
    if !sens.reuse {
        return String::new();
    }
    format!(
        "            if let Some(keep) = keep.as_deref_mut() {{\n                \
         keep.lu_{n} = l;\n                keep.piv_{n} = piv;\n                \
         for (a, &(i, _)) in SOLVED.iter().enumerate() {{\n                    keep.r[i] = t[a];\n                }}\n            }}\n"
    )
}

/// The derivatives from what `eval_kept` kept: `Z^T = P^-T Delta [B2; D12]^T`
/// by the transposed loop solve, the steps of `eval` in reverse order (`P`
/// is block lower triangular in their order: each group's block solved
/// with its kept factors, then its column of `P^T` eliminated from the
/// earlier occurrences' right-hand sides), `L^T = [B2; D12]^T + D22^T Z^T`
/// over the same tables, then `dF / dp_q = rate_k sum_i L[:, i] R[i, :]`.
fn rust_reuse_body(s: &mut String, plan: &Plan, sens: &Sensitivity) {
    let (nw, nl, nk) = (sens.nw, sens.rows.len(), plan.nk());
    let _ = writeln!(
        s,
        "        // Z^T = P^-T Delta [B2; D12]^T and L^T = [B2; D12]^T + D22^T Z^T on\n        \
         // the rows OUT_ROWS, P = I - D22 Delta.\n        \
         let mut z = [[0.0f64; {nl}]; {nw}];\n        let mut l = [[0.0f64; {nl}]; {nw}];\n        \
         for (a, &(_, first, end)) in OUT_ROWS.iter().enumerate() {{\n            \
         for &(j, v) in OUT_TERMS[first..end].iter() {{\n                \
         z[j][a] = d[SENS_OCC_BLOCK[j]] * v;\n                l[j][a] = v;\n            }}\n        }}"
    );
    for (n, step) in plan.steps.iter().enumerate().rev() {
        let deps_name = super::ops::step_table(n, "deps").to_ascii_uppercase();
        match step {
            Step::Row {
                occurrence: i,
                block,
                self_coef,
                deps,
                ..
            } => {
                let _ = writeln!(s, "        {{\n            // Occurrence {i}.");
                if let Some(v) = self_coef {
                    let _ = writeln!(
                        s,
                        "            let den = 1.0 - {v} * d[{block}];\n            \
                         for a in 0..{nl} {{\n                z[{i}][a] /= den;\n            }}\n            \
                         let zi = z[{i}];\n            rt::axpy({v}, &zi, &mut l[{i}]);",
                        v = lit(*v)
                    );
                } else {
                    let _ = writeln!(s, "            let zi = z[{i}];");
                }
                if !deps.is_empty() {
                    let _ = writeln!(
                        s,
                        "            for &(j, v) in {deps_name}.iter() {{\n                \
                         rt::axpy(v * d[SENS_OCC_BLOCK[j]], &zi, &mut z[j]);\n                \
                         rt::axpy(v, &zi, &mut l[j]);\n            }}"
                    );
                }
                s.push_str("        }\n");
            }
            Step::Loop {
                occurrences, deps, ..
            } => {
                let sz = occurrences.len();
                let up = |t: &str| super::ops::step_table(n, t).to_ascii_uppercase();
                let _ = writeln!(
                    s,
                    "        {{\n            // Occurrences {occurrences:?}: their block of P^T by the kept factors.\n            \
                     let mut zt = [[0.0f64; {nl}]; {sz}];\n            \
                     for (a, &(i, _)) in {solved}.iter().enumerate() {{\n                zt[a] = z[i];\n            }}\n            \
                     rt::lu_solve_transposed_factored(&keep.lu_{n}, &keep.piv_{n}, &mut zt);\n            \
                     for (a, &(i, _)) in {solved}.iter().enumerate() {{\n                z[i] = zt[a];\n            }}\n            \
                     for &(a, b, _, v) in {lp}.iter() {{\n                rt::axpy(v, &zt[a], &mut l[{solved}[b].0]);\n            }}",
                    solved = up("solved"),
                    lp = up("loop"),
                );
                if !deps.is_empty() {
                    let _ = writeln!(
                        s,
                        "            for &(a, j, v) in {deps_name}.iter() {{\n                \
                         rt::axpy(v * d[SENS_OCC_BLOCK[j]], &zt[a], &mut z[j]);\n                \
                         rt::axpy(v, &zt[a], &mut l[j]);\n            }}"
                    );
                }
                s.push_str("        }\n");
            }
        }
    }
    let _ = writeln!(
        s,
        "        // dF / dp_q = rate_k sum over block k's occurrences of L[:, i] R[i, :].\n        \
         let mut finite = true;\n        \
         for (k, &(q, first, end)) in SENS_BLOCKS.iter().enumerate() {{\n            \
         let dq = &mut dout[q];\n            \
         for (a, &(row, _, _)) in OUT_ROWS.iter().enumerate() {{\n                \
         let mut acc = [0.0f64; {nk}];\n                \
         for i in first..end {{\n                    \
         // L is sparse where Delta is (mostly) zero: L = [B2; D12] at 0.\n                    \
         let coef = rate[k] * l[i][a];\n                    \
         if coef != 0.0 {{\n                        rt::axpy(coef, &keep.r[i], &mut acc);\n                    }}\n                }}\n                \
         finite &= if row < NX {{\n                    rt::scatter_add(&acc, &COLS, &mut dq.a[row], &mut dq.b[row])\n                }} else {{\n                    \
         rt::scatter_add(&acc, &COLS, &mut dq.c[row - NX], &mut dq.d[row - NX])\n                }};\n            }}\n        }}\n        \
         if !finite {{\n            status |= Status::NOT_FINITE;\n        }}\n        status"
    );
}

/// The sensitivities of a low-rank `eval`: `P = I - D22 Delta` factored
/// here, `R` and `Z^T` by its solves.
fn rust_body(s: &mut String, sens: &Sensitivity) {
    let (nw, nk, nl) = (sens.nw, sens.cols.len(), sens.rows.len());
    let _ = writeln!(
        s,
        "        const SENS_NW: usize = {nw};\n        const SENS_NK: usize = {nk};\n        const SENS_NL: usize = {nl};"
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

/// The C prototype's parameters of `NAME_eval_sens` (without the work space).
pub(crate) fn c_proto(plan: &Plan) -> String {
    let p = plan.name.as_str();
    if plan.params.is_empty() {
        format!("const {p}_params_t *p, {p}_ss_t *out, {p}_ss_t *dout")
    } else {
        format!("const {p}_params_t *p, {p}_ss_t *out, {p}_ss_t dout[{p}_NP]")
    }
}

/// The header's description of `NAME_eval_sens` (before its status bits).
pub(crate) fn c_doc(plan: &Plan, sens: &Sensitivity) -> String {
    let p = plan.name.as_str();
    let how = if sens.reuse {
        "\n   The derivatives reuse eval's loop solve (R = (I - D22 Delta)^-1 [C2 D21] and\n   the LU factors of each group of coupled occurrences): nothing is factored twice."
    } else if sens.trivial() {
        ""
    } else {
        "\n   I - D22 Delta is factored here (eval's low-rank form does not factor it)."
    };
    format!(
        "A, B, C, D at p (as {p}_eval: the same values and status) and their exact\n   \
         derivatives with respect to each parameter, in declaration order: dout[q].a\n   \
         is dA/dp_q per unit of p_q (SI; per radian for an angle), zero for a parameter\n   \
         the model does not depend on{}.{how}",
        if plan.params.is_empty() {
            " (dout is not used: no parameters)"
        } else {
            ""
        }
    )
}

/// The tables of the sensitivities at file scope (the eval's are shared:
/// the steps' tables, `NAME_cols` and the output product's).
pub(crate) fn c_tables(plan: &Plan, sens: &Sensitivity) -> String {
    let p = plan.name.as_str();
    let mut s = String::new();
    if sens.trivial() {
        return s;
    }
    table(
        &mut s,
        false,
        &format!("{p}_sens_blocks"),
        "struct { int param, first, end; }",
        &sens
            .blocks
            .iter()
            .map(|&(q, first, end)| format!("{{{q}, {first}, {end}}}"))
            .collect::<Vec<_>>(),
    );
    if sens.reuse {
        table(
            &mut s,
            false,
            &format!("{p}_sens_occ_block"),
            "int",
            &sens
                .occ_block
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>(),
        );
        return s;
    }
    table(
        &mut s,
        false,
        &format!("{p}_sens_loop"),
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
        &format!("{p}_sens_right"),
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
        &format!("{p}_sens_left"),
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
        &format!("{p}_sens_rows"),
        "int",
        &sens.rows.iter().map(usize::to_string).collect::<Vec<_>>(),
    );
    table(
        &mut s,
        false,
        &format!("{p}_sens_cols"),
        "int",
        &sens.cols.iter().map(usize::to_string).collect::<Vec<_>>(),
    );
    s
}

/// The statements of `NAME_eval_kept` after a `Step::Row` of occurrence
/// `i` (`t` its right-hand side): `R[i]` into `keep`, `t / (1 - D22[i][i]
/// d)` with a self-loop.
pub(crate) fn c_keep_row(
    plan: &Plan,
    sens: &Sensitivity,
    i: usize,
    self_loop: Option<(f64, usize)>,
) -> String {
    if !sens.reuse {
        return String::new();
    }
    let nk = plan.nk();
    let value = match self_loop {
        Some((v, block)) => format!("t[c] / (1.0 - {} * d[{block}])", lit(v)),
        None => "t[c]".to_string(),
    };
    format!(
        "        if (keep != NULL) {{\n            for (c = 0; c < {nk}; ++c) {{\n                \
         keep[{at} + c] = {value};\n            }}\n        }}\n",
        at = i * nk
    )
}

/// The statements of `NAME_eval_kept` after the solve of `Step::Loop` `n`
/// (`l` its factors, `piv` its exchanges, `t` its rows of `R`).
pub(crate) fn c_keep_loop(plan: &Plan, sens: &Sensitivity, n: usize) -> String {
    let Some(kept) = sens.loops.iter().find(|l| l.step == n) else {
        return String::new();
    };
    let (p, nk, sz) = (plan.name.as_str(), plan.nk(), kept.size);
    let solved = format!("{p}_{}", super::ops::step_table(n, "solved"));
    format!(
        "        if (keep != NULL) {{\n            for (i = 0; i < {sz}; ++i) {{\n                \
         keep_piv[{pa} + i] = piv[i];\n                \
         for (j = 0; j < {sz}; ++j) {{\n                    keep[{la} + i * {sz} + j] = l[i][j];\n                }}\n                \
         for (c = 0; c < {nk}; ++c) {{\n                    keep[{solved}[i].i * {nk} + c] = t[i][c];\n                }}\n            }}\n        }}\n",
        pa = kept.piv_at,
        la = kept.lu_at,
    )
}

/// `NAME_sens_zero` and `NAME_eval_sens` with its arrays on the stack
/// (the back end moves them into a work space, `NAME_eval_sens_in`);
/// `eval_doubles`: the size of eval's work space.
pub(crate) fn c_source(plan: &Plan, sens: &Sensitivity, eval_doubles: usize) -> (String, String) {
    let p = plan.name.as_str();
    let (nx, nu, ny, np) = (plan.nx, plan.nu, plan.ny, plan.params.len());
    let ax = nx.max(1);
    let mut zero = String::new();
    // Every entry of each derivative to zero (the state arrays of a model
    // without states are 1-sized placeholders).
    let _ = writeln!(
        zero,
        "\n/* Every entry of s to zero. */\nstatic void {p}_sens_zero({p}_ss_t *s)\n{{\n    int i, j;\n    \
         for (i = 0; i < {ax}; ++i) {{\n        for (j = 0; j < {ax}; ++j) {{\n            s->a[i][j] = 0.0;\n        }}\n        \
         for (j = 0; j < {nu}; ++j) {{\n            s->b[i][j] = 0.0;\n        }}\n    }}\n    \
         for (i = 0; i < {ny}; ++i) {{\n        for (j = 0; j < {ax}; ++j) {{\n            s->c[i][j] = 0.0;\n        }}\n        \
         for (j = 0; j < {nu}; ++j) {{\n            s->d[i][j] = 0.0;\n        }}\n    }}\n}}"
    );
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nint {p}_eval_sens({})\n{{\n    int status;\n    int q;\n    double eval_work[{}];",
        c_proto(plan),
        eval_doubles.max(1)
    );
    if sens.trivial() {
        let _ = writeln!(
            s,
            "    if (p == NULL || out == NULL{}) {{\n        return 8;\n    }}\n    \
             (void){p}_sens_zero;\n    status = {p}_eval_kept(p, out, eval_work, NULL, NULL);\n    \
             /* The model does not depend on its parameters through W. */\n    \
             for (q = 0; q < {np}; ++q) {{\n        {p}_sens_zero(&dout[q]);\n    }}\n    \
             (void)dout;\n    return status;\n}}",
            if np == 0 { "" } else { " || dout == NULL" }
        );
        return (zero, s);
    }
    if sens.reuse {
        c_reuse_body(&mut s, plan, sens);
    } else {
        c_body(&mut s, plan, sens);
    }
    (zero, s)
}

/// The normalised values and rates of the blocks, after the pointers are
/// checked and eval has run.
fn c_blocks(s: &mut String, plan: &Plan) {
    for k in 0..plan.blocks.len() {
        s.push_str(&block_statements(plan, k, false));
    }
}

/// `acc`, row `a` of `sum over block k's occurrences of rate_k L[:, i] R[i, :]`
/// (`R` row `i` at `{r}`), added into the rows of `[A B]` then of `[C D]`
/// of `dq` (`rows`: (from, to, table name of the rows and their first
/// index) for each; `cols`: the name of the columns' table and its field).
fn c_accumulate(
    s: &mut String,
    plan: &Plan,
    nk: usize,
    nkx: usize,
    parts: [(usize, usize, String); 2],
    r: &str,
    cols: &str,
) {
    let p = plan.name.as_str();
    let nx = plan.nx;
    let minus_nx = if nx > 0 {
        format!(" - {nx}")
    } else {
        String::new()
    };
    // Rows of [A B] then of [C D], columns of x then of u: no dead branch
    // (gcc checks array bounds at -O2 in dead branches too).
    for ((from, to, row), (x_part, u_part)) in parts.iter().zip([("a", "b"), ("c", "d")]) {
        if from == to {
            continue;
        }
        let _ = writeln!(
            s,
            "        for (a = {from}; a < {to}; ++a) {{\n            const int row = {row};\n            \
             for (c = 0; c < {nk}; ++c) {{\n                acc[c] = 0.0;\n            }}\n            \
             for (i = {p}_sens_blocks[k].first; i < {p}_sens_blocks[k].end; ++i) {{\n                const double coef = rate[k] * l[i][a];\n                \
             if (coef == 0.0) {{\n                    continue;\n                }}\n                \
             {p}_axpy({nk}, coef, {r}, acc);\n            }}"
        );
        if nkx > 0 {
            let _ = writeln!(
                s,
                "            for (c = 0; c < {nkx}; ++c) {{\n                double *e = &dq->{x_part}[row][{cols}];\n                \
                 *e += acc[c];\n                finite &= *e - *e == 0.0;\n            }}"
            );
        }
        if nk > nkx {
            let _ = writeln!(
                s,
                "            for (c = {nkx}; c < {nk}; ++c) {{\n                double *e = &dq->{u_part}[row][{cols}{minus_nx}];\n                \
                 *e += acc[c];\n                finite &= *e - *e == 0.0;\n            }}"
            );
        }
        s.push_str("        }\n");
    }
}

/// The C form of [`rust_reuse_body`].
fn c_reuse_body(s: &mut String, plan: &Plan, sens: &Sensitivity) {
    let p = plan.name.as_str();
    let (nw, nl, nk, nb, np) = (
        sens.nw,
        sens.rows.len(),
        plan.nk(),
        sens.blocks.len(),
        plan.params.len(),
    );
    let Some(product) = &plan.output else {
        return;
    };
    let nkx = product.nk_x;
    let nlx = product.state_rows.len();
    let (kd, ki) = (sens.kept_doubles(nk), sens.kept_ints());
    let largest = sens.loops.iter().map(|l| l.size).max().unwrap_or(0);
    let _ = writeln!(
        s,
        "    int i, a, c, k;\n    int finite = 1;\n    double d[{nb}];\n    double rate[{nb}];\n    \
         /* Kept by eval: R = (I - D22 Delta)^-1 [C2 D21] on the columns {p}_cols\n       \
         ({nw} x {nk}), then the factors of each group of coupled occurrences. */\n    \
         double keep[{kd}];"
    );
    if ki > 0 {
        let _ = writeln!(s, "    int keep_piv[{ki}];");
    }
    let _ = writeln!(
        s,
        "    /* Z^T = P^-T Delta [B2; D12]^T and L^T = [B2; D12]^T + D22^T Z^T (P = I - D22 Delta)\n       \
         on the rows that W changes. */\n    double z[{nw}][{nl}];\n    double l[{nw}][{nl}];"
    );
    if largest > 0 {
        let _ = writeln!(s, "    double zt[{largest}][{nl}];");
    }
    let _ = writeln!(
        s,
        "    double acc[{nk}];\n    \
         if (p == NULL || out == NULL || dout == NULL) {{\n        return 8;\n    }}\n    \
         status = {p}_eval_kept(p, out, eval_work, keep, {piv});\n    \
         for (q = 0; q < {np}; ++q) {{\n        {p}_sens_zero(&dout[q]);\n    }}",
        piv = if ki > 0 { "keep_piv" } else { "NULL" }
    );
    c_blocks(s, plan);
    let _ = writeln!(
        s,
        "    for (i = 0; i < {nw}; ++i) {{\n        for (a = 0; a < {nl}; ++a) {{\n            z[i][a] = 0.0;\n            l[i][a] = 0.0;\n        }}\n    }}"
    );
    for (from, to, rows) in [
        (0, nlx, format!("{p}_state_rows[a]")),
        (nlx, nl, format!("{p}_output_rows[a - {nlx}]")),
    ] {
        if from == to {
            continue;
        }
        let rows = rows.replace("[a - 0]", "[a]");
        let _ = writeln!(
            s,
            "    for (a = {from}; a < {to}; ++a) {{\n        \
             for (i = {rows}.first; i < {rows}.end; ++i) {{\n            \
             const int j = {p}_out_terms[i].j;\n            \
             z[j][a] = d[{p}_sens_occ_block[j]] * {p}_out_terms[i].v;\n            \
             l[j][a] = {p}_out_terms[i].v;\n        }}\n    }}"
        );
    }
    s.push_str("    /* The steps of eval in reverse order: P is block lower triangular in\n       their order. */\n");
    for (n, step) in plan.steps.iter().enumerate().rev() {
        let name = |t: &str| format!("{p}_{}", super::ops::step_table(n, t));
        let deps_of = |s: &mut String, deps: &super::ops::Table, z_of: &str| {
            if deps.is_empty() {
                return;
            }
            let dn = name("deps");
            let _ = writeln!(
                s,
                "    for (k = 0; k < {len}; ++k) {{\n        const int j = {dn}[k].j;\n        \
                 {p}_axpy({nl}, {dn}[k].v * d[{p}_sens_occ_block[j]], {z_of}, z[j]);\n        \
                 {p}_axpy({nl}, {dn}[k].v, {z_of}, l[j]);\n    }}",
                len = deps.len()
            );
        };
        match step {
            Step::Row {
                occurrence: i,
                block,
                self_coef,
                deps,
                ..
            } => {
                let _ = writeln!(s, "    /* occurrence {i} */");
                if let Some(v) = self_coef {
                    let _ = writeln!(
                        s,
                        "    {{\n        const double den = 1.0 - {v} * d[{block}];\n        \
                         for (a = 0; a < {nl}; ++a) {{\n            z[{i}][a] /= den;\n        }}\n    }}\n    \
                         {p}_axpy({nl}, {v}, z[{i}], l[{i}]);",
                        v = lit(*v)
                    );
                }
                deps_of(s, deps, &format!("z[{i}]"));
            }
            Step::Loop {
                occurrences,
                lu,
                deps,
                ..
            } => {
                let sz = occurrences.len();
                let Some(kept) = sens.loops.iter().find(|l| l.step == n) else {
                    continue;
                };
                let (solved, lp) = (name("solved"), name("loop"));
                let _ = writeln!(
                    s,
                    "    /* {sz} occurrences that depend on one another: their block of P^T by\n       the kept factors */\n    \
                     for (a = 0; a < {sz}; ++a) {{\n        for (c = 0; c < {nl}; ++c) {{\n            zt[a][c] = z[{solved}[a].i][c];\n        }}\n    }}\n    \
                     sdt_lu_solve_transposed_factored(&keep[{la}], &keep_piv[{pa}], {sz}, &zt[0][0], {nl});\n    \
                     for (a = 0; a < {sz}; ++a) {{\n        for (c = 0; c < {nl}; ++c) {{\n            z[{solved}[a].i][c] = zt[a][c];\n        }}\n    }}",
                    la = kept.lu_at,
                    pa = kept.piv_at,
                );
                if !lu.is_empty() {
                    let _ = writeln!(
                        s,
                        "    for (k = 0; k < {len}; ++k) {{\n        \
                         {p}_axpy({nl}, {lp}[k].v, zt[{lp}[k].a], l[{solved}[{lp}[k].b].i]);\n    }}",
                        len = lu.len()
                    );
                }
                let dn = name("deps");
                deps_of(s, deps, &format!("zt[{dn}[k].a]"));
            }
        }
    }
    let _ = writeln!(
        s,
        "    /* dF/dp_q = rate_k sum over block k's occurrences of L[:, i] R[i, :]. */\n    \
         for (k = 0; k < {nb}; ++k) {{\n        {p}_ss_t *dq = &dout[{p}_sens_blocks[k].param];"
    );
    c_accumulate(
        s,
        plan,
        nk,
        nkx,
        [
            (0, nlx, format!("{p}_state_rows[a].row")),
            (
                nlx,
                nl,
                format!("{p}_output_rows[a - {nlx}].row").replace("[a - 0]", "[a]"),
            ),
        ],
        &format!("&keep[i * {nk}]"),
        &format!("{p}_cols[c].c"),
    );
    s.push_str("    }\n    if (!finite) {\n        status |= 4;\n    }\n    return status;\n}\n");
}

/// The sensitivities of a low-rank eval in C: `P = I - D22 Delta`
/// factored here, `R` and `Z^T` by its solves.
fn c_body(s: &mut String, plan: &Plan, sens: &Sensitivity) {
    let p = plan.name.as_str();
    let (nx, np) = (plan.nx, plan.params.len());
    let (nw, nk, nl, nb) = (sens.nw, sens.cols.len(), sens.rows.len(), sens.blocks.len());
    let nloop = sens.loop_terms.len();
    let nkx = sens.cols.iter().filter(|&&c| c < nx).count();
    let nlx = sens.rows.iter().filter(|&&r| r < nx).count();
    let _ = writeln!(
        s,
        "    int i, j, a, c, k;\n    int finite = 1;\n    double d[{nb}];\n    double rate[{nb}];\n    \
         /* P = I - D22 Delta and its factors; R = P^-1 [C2 D21] on the columns\n       \
         {p}_sens_cols; Z^T = P^-T Delta [B2; D12]^T and L^T on the rows {p}_sens_rows. */\n    \
         double lu[{nw}][{nw}];\n    int piv[{nw}];\n    double r[{nw}][{nk}];\n    double z[{nw}][{nl}];\n    double l[{nw}][{nl}];\n    double acc[{nk}];"
    );
    // ISO C has no zero-size arrays: no table (and no loop over it) for a
    // D22 of zeros.
    let has_loop = !sens.loop_terms.is_empty();
    let _ = writeln!(
        s,
        "    if (p == NULL || out == NULL || dout == NULL) {{\n        return 8;\n    }}\n    \
         status = {p}_eval_kept(p, out, eval_work, NULL, NULL);\n    for (q = 0; q < {np}; ++q) {{\n        {p}_sens_zero(&dout[q]);\n    }}"
    );
    c_blocks(s, plan);
    let _ = writeln!(
        s,
        "    for (i = 0; i < {nw}; ++i) {{\n        for (j = 0; j < {nw}; ++j) {{\n            lu[i][j] = i == j ? 1.0 : 0.0;\n        }}\n        \
         for (c = 0; c < {nk}; ++c) {{\n            r[i][c] = 0.0;\n        }}\n        \
         for (a = 0; a < {nl}; ++a) {{\n            z[i][a] = 0.0;\n            l[i][a] = 0.0;\n        }}\n    }}\n    \
         {set_loop}\
         if (sdt_lu_factor(&lu[0][0], {nw}, piv) != 0) {{\n        status |= 2;\n    }}\n    \
         for (i = 0; i < {nright}; ++i) {{\n        r[{p}_sens_right[i].i][{p}_sens_right[i].c] = {p}_sens_right[i].v;\n    }}\n    \
         sdt_lu_solve_factored(&lu[0][0], piv, {nw}, &r[0][0], {nk});\n    \
         for (i = 0; i < {nleft}; ++i) {{\n        z[{p}_sens_left[i].j][{p}_sens_left[i].r] = d[{p}_sens_left[i].k] * {p}_sens_left[i].v;\n        \
         l[{p}_sens_left[i].j][{p}_sens_left[i].r] = {p}_sens_left[i].v;\n    }}\n    \
         sdt_lu_solve_transposed_factored(&lu[0][0], piv, {nw}, &z[0][0], {nl});\n    \
         {add_loop}\
         /* dF/dp_q = rate_k sum over block k's occurrences of L[:, i] R[i, :]. */\n    \
         for (k = 0; k < {nb}; ++k) {{\n        {p}_ss_t *dq = &dout[{p}_sens_blocks[k].param];",
        set_loop = if has_loop {
            format!("for (i = 0; i < {nloop}; ++i) {{\n        lu[{p}_sens_loop[i].i][{p}_sens_loop[i].j] -= {p}_sens_loop[i].v * d[{p}_sens_loop[i].k];\n    }}\n    ")
        } else {
            String::new()
        },
        add_loop = if has_loop {
            format!("for (i = 0; i < {nloop}; ++i) {{\n        const double v = {p}_sens_loop[i].v;\n        \
                     for (a = 0; a < {nl}; ++a) {{\n            l[{p}_sens_loop[i].j][a] += v * z[{p}_sens_loop[i].i][a];\n        }}\n    }}\n    ")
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
    c_accumulate(
        s,
        plan,
        nk,
        nkx,
        [
            (0, nlx, format!("{p}_sens_rows[a]")),
            (nlx, nl, format!("{p}_sens_rows[a]{minus_nx}")),
        ],
        "r[i]",
        &format!("{p}_sens_cols[c]"),
    );
    s.push_str("    }\n    if (!finite) {\n        status |= 4;\n    }\n    return status;\n}\n");
}
