//! The plan: everything the back ends print, worked out once from the
//! generator's input.
//!
//! * the constant part `[A0 B0; C0 D0]` of `M` becomes constant tables;
//! * `z = (I - D22 Delta)^-1 (C2 x + D21 u)`, `w = Delta z` is solved in the
//!   order of [`super::ordering`]: an occurrence that depends on no
//!   unsolved one costs one row update over the nonzero entries of its
//!   `D22` row, a self-loop one division, and only a component of several
//!   occurrences needs a (fixed-size, partially pivoted) LU solve of its
//!   own size;
//! * every row of `W` lives on the columns of `[x; u]` where `[C2 D21]` has
//!   a nonzero entry (the loop only mixes rows), so `W` is stored and
//!   solved on those columns alone;
//! * `[A B; C D] = [A0 B0; C0 D0] + [B2; D12] W` over the nonzero entries
//!   of `B2`, `D12` only.
//!
//! Each of these is lowered here into the operations of [`super::ops`],
//! their nonzero entries into tables.

use std::collections::HashSet;

use super::identifiers;
use nalgebra::DMatrix;

use super::ops::{Constant, Dim, LowRank, OutputProduct, Step, Table};
use super::ordering::components;
use super::{codegen_error, Source};
use crate::error::Result;
use crate::linalg;

/// One declared parameter.
#[derive(Debug, Clone)]
pub(crate) struct ParamPlan {
    pub name: String,
    pub nominal: f64,
    pub lo: f64,
    pub hi: f64,
    pub angle: bool,
    pub occurrences: usize,
}

/// One LFT block: the parameter (index into `params`) and the LFT
/// variable's centre and half-width.
#[derive(Debug, Clone)]
pub(crate) struct BlockPlan {
    pub param: usize,
    pub center: f64,
    pub half_width: f64,
}

/// Everything the back ends print.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    pub name: String,
    /// The Rust type name ([`identifiers::camel_case`]).
    pub camel: String,
    pub nx: usize,
    pub nu: usize,
    pub ny: usize,
    pub nw: usize,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub params: Vec<ParamPlan>,
    pub blocks: Vec<BlockPlan>,
    /// `A0`, `B0`, `C0`, `D0`: rows `[xd; y]`, columns `[x; u]` of `M`.
    pub constants: Vec<Constant>,
    /// The columns of `[x; u]` on which `W` lives (sorted): those where
    /// `[C2 D21]` has a nonzero entry.
    pub cols: Vec<usize>,
    /// The loop solve, in order.
    pub steps: Vec<Step>,
    /// The output product, when `W` changes `[A B; C D]` at all.
    pub output: Option<OutputProduct>,
    /// The loop and output product by low-rank factors and a Schur basis,
    /// when that costs fewer flops than `steps` and `output` (which are
    /// then empty).
    pub low_rank: Option<LowRank>,
}

impl Plan {
    /// Number of columns of `W` ([`Plan::cols`]).
    pub fn nk(&self) -> usize {
        self.cols.len()
    }

    /// Size classes of the strongly connected components that need an LU.
    pub fn scc_sizes(&self) -> Vec<usize> {
        let mut sizes: Vec<usize> = self
            .steps
            .iter()
            .filter_map(|s| match s {
                Step::Loop { occurrences, .. } => Some(occurrences.len()),
                Step::Row { .. } => None,
            })
            .collect();
        sizes.sort_unstable();
        sizes.dedup();
        sizes
    }

    pub(crate) fn new(source: &Source<'_>) -> Result<Plan> {
        let lft = source.lft;
        identifiers::check_model_name(source.name)?;
        let params: Vec<ParamPlan> = source
            .parameters
            .iter()
            .map(|p| {
                identifiers::check(p.name(), "parameter name")?;
                Ok(ParamPlan {
                    name: p.name().to_string(),
                    nominal: p.nominal(),
                    lo: p.lo(),
                    hi: p.hi(),
                    angle: p.is_angle(),
                    occurrences: source.occurrences(p.name()),
                })
            })
            .collect::<Result<_>>()?;
        let mut seen = HashSet::new();
        for p in &params {
            if !seen.insert(p.name.as_str()) {
                return Err(codegen_error(format!(
                    "parameter `{}` declared twice",
                    p.name
                )));
            }
        }
        let blocks: Vec<BlockPlan> = lft
            .blocks()
            .iter()
            .map(|b| {
                let param = params
                    .iter()
                    .position(|p| p.name == b.parameter.name())
                    .ok_or_else(|| {
                        codegen_error(format!(
                            "the LFT depends on `{}`, which is not a declared parameter",
                            b.parameter.name()
                        ))
                    })?;
                Ok(BlockPlan {
                    param,
                    center: b.parameter.center(),
                    half_width: b.parameter.half_width(),
                })
            })
            .collect::<Result<_>>()?;
        let (nx, nu, ny, nw) = (lft.nx(), lft.nu(), lft.ny(), lft.delta_size());
        let m = lft.m();
        if m.iter().any(|x| !x.is_finite()) {
            return Err(codegen_error("the LFT data is not finite".into()));
        }
        // occurrence -> block
        let mut occ_block = Vec::with_capacity(nw);
        for (k, b) in lft.blocks().iter().enumerate() {
            occ_block.extend(std::iter::repeat_n(k, b.occurrences));
        }
        let nc = nx + nu;
        let d22 = |i: usize, j: usize| m[(nx + ny + i, nc + j)];
        let r = |i: usize, c: usize| m[(nx + ny + i, c)];
        let cols: Vec<usize> = (0..nc)
            .filter(|&c| (0..nw).any(|i| r(i, c) != 0.0))
            .collect();
        // The nonzero entries of row `i` of `[C2 D21]`: (index into `cols`, value).
        let init_of = |i: usize| {
            cols.iter()
                .enumerate()
                .filter(move |&(_, &c)| r(i, c) != 0.0)
                .map(move |(k, &c)| (k, r(i, c)))
        };
        let mut steps = Vec::new();
        for comp in components(nw, &|i, j| d22(i, j) != 0.0) {
            if let [i] = comp[..] {
                let mut init = Table::new("init", &["k"], Some("v"));
                for (k, v) in init_of(i) {
                    init.push_real(&[k], v);
                }
                let mut deps = Table::new("deps", &["j"], Some("v"));
                for j in (0..nw).filter(|&j| j != i && d22(i, j) != 0.0) {
                    deps.push_real(&[j], d22(i, j));
                }
                steps.push(Step::Row {
                    occurrence: i,
                    block: occ_block[i],
                    self_coef: Some(d22(i, i)).filter(|&v| v != 0.0),
                    init,
                    deps,
                });
            } else {
                let local = |j: usize| comp.iter().position(|&x| x == j);
                let mut lu = Table::new("loop", &["a", "b", "k"], Some("v"));
                let mut init = Table::new("init", &["a", "k"], Some("v"));
                let mut deps = Table::new("deps", &["a", "j"], Some("v"));
                let mut solved = Table::new("solved", &["i", "k"], None);
                for (a, &i) in comp.iter().enumerate() {
                    for (k, v) in init_of(i) {
                        init.push_real(&[a, k], v);
                    }
                    for (j, &block) in occ_block.iter().enumerate() {
                        let v = d22(i, j);
                        if v != 0.0 {
                            match local(j) {
                                Some(b) => lu.push_real(&[a, b, block], v),
                                None => deps.push_real(&[a, j], v),
                            }
                        }
                    }
                    solved.push(&[i, occ_block[i]]);
                }
                steps.push(Step::Loop {
                    occurrences: comp,
                    lu,
                    init,
                    deps,
                    solved,
                });
            }
        }
        let mut output = output_product(&m, nx, ny, nc, nw, &cols);
        let mut low_rank = None;
        // Only for a large dense group (the per-call LU is then the cost);
        // on smaller loops the sparse steps are as fast and their rounding
        // is that of the runtime's evaluation.
        let largest_group = steps
            .iter()
            .map(|s| match s {
                Step::Loop { occurrences, .. } => occurrences.len(),
                Step::Row { .. } => 1,
            })
            .max()
            .unwrap_or(0);
        let candidate = if largest_group >= LOW_RANK_FROM
            && loop_condition_over_range(&m, nx + ny, nc, nw, &occ_block) <= LOW_RANK_COND_LIMIT
        {
            low_rank_plan(&m, nx, ny, nc, nw, &occ_block)
        } else {
            None
        };
        if let Some(lr) = candidate {
            if low_rank_flops(&lr) < sparse_flops(&steps, output.as_ref(), cols.len()) {
                steps.clear();
                output = None;
                low_rank = Some(lr);
            }
        }
        let block = |name, dims, r0, c0, rows, ncols| Constant {
            name,
            dims,
            values: m.view((r0, c0), (rows, ncols)).clone_owned(),
        };
        let constants = vec![
            block("A0", (Dim::X, Dim::X), 0, 0, nx, nx),
            block("B0", (Dim::X, Dim::U), 0, nx, nx, nu),
            block("C0", (Dim::Y, Dim::X), nx, 0, ny, nx),
            block("D0", (Dim::Y, Dim::U), nx, nx, ny, nu),
        ];
        Ok(Plan {
            camel: identifiers::camel_case(source.name),
            name: source.name.to_string(),
            nx,
            nu,
            ny,
            nw,
            inputs: lft.inputs().to_vec(),
            outputs: lft.outputs().to_vec(),
            params,
            blocks,
            constants,
            cols,
            steps,
            output,
            low_rank,
        })
    }
}

/// The output product over the nonzero entries of `[B2; D12]` (columns
/// `nc..nc + nw` of `m`), or `None` when `W` changes nothing (no such
/// entry, or `W` has no column).
fn output_product(
    m: &nalgebra::DMatrix<f64>,
    nx: usize,
    ny: usize,
    nc: usize,
    nw: usize,
    cols: &[usize],
) -> Option<OutputProduct> {
    let mut terms = Table::new("out_terms", &["j"], Some("v"));
    let mut rows = Table::new("out_rows", &["row", "first", "end"], None);
    let mut state_rows = Table::new("state_rows", &["row", "first", "end"], None);
    let mut output_rows = Table::new("output_rows", &["row", "first", "end"], None);
    for row in 0..nx + ny {
        let first = terms.len();
        for k in (0..nw).filter(|&k| m[(row, nc + k)] != 0.0) {
            terms.push_real(&[k], m[(row, nc + k)]);
        }
        let end = terms.len();
        if end > first {
            rows.push(&[row, first, end]);
            if row < nx {
                state_rows.push(&[row, first, end]);
            } else {
                output_rows.push(&[row - nx, first, end]);
            }
        }
    }
    if rows.is_empty() || cols.is_empty() {
        return None;
    }
    let mut col_table = Table::new("cols", &["c"], None);
    for &c in cols {
        col_table.push(&[c]);
    }
    Some(OutputProduct {
        cols: col_table,
        nk_x: cols.iter().filter(|&&c| c < nx).count(),
        terms,
        rows,
        state_rows,
        output_rows,
    })
}

/// Size of the smallest group of coupled occurrences for which the
/// [`LowRank`] form is considered.
const LOW_RANK_FROM: usize = 16;

/// Largest condition number of the loop over the range for which the
/// [`LowRank`] form is used: its factors and Schur basis add rounding
/// errors of a few eps that the loop amplifies by its condition number,
/// where the sparse steps work on the exact entries of the LFT data; on a
/// badly conditioned loop (a mechanism near a singular configuration) the
/// latter are kept, inside CODEGEN.md's agreement with a margin.
const LOW_RANK_COND_LIMIT: f64 = 1e2;

/// The largest 1-norm condition number of `I - D22 Delta` over the grid of
/// normalised values `{-1, 0, 1}` per block (its corners only beyond four
/// blocks; infinite beyond eight, or when singular there).
fn loop_condition_over_range(
    m: &DMatrix<f64>,
    no: usize,
    nc: usize,
    nw: usize,
    occ_block: &[usize],
) -> f64 {
    let nblocks = occ_block.iter().max().map_or(0, |&b| b + 1);
    if nblocks > 8 {
        return f64::INFINITY;
    }
    let levels: &[f64] = if nblocks <= 4 {
        &[-1.0, 0.0, 1.0]
    } else {
        &[-1.0, 1.0]
    };
    let points = levels.len().pow(nblocks as u32);
    let mut worst = 0.0f64;
    for k in 0..points {
        let mut index = k;
        let values: Vec<f64> = (0..nblocks)
            .map(|_| {
                let v = levels[index % levels.len()];
                index /= levels.len();
                v
            })
            .collect();
        let a = DMatrix::from_fn(nw, nw, |i, j| {
            f64::from(i == j) - m[(no + i, nc + j)] * values[occ_block[j]]
        });
        let cond = match a.clone().try_inverse() {
            Some(inv) => linalg::norm1(&a) * linalg::norm1(&inv),
            None => f64::INFINITY,
        };
        if cond.is_nan() || cond > worst {
            worst = cond;
        }
    }
    worst
}

/// Flops of one evaluation by the loop steps and the output product (an LU
/// of size `z` with its condition estimate costs about `2/3 z^3 + 14 z^2`).
fn sparse_flops(steps: &[Step], output: Option<&OutputProduct>, nk: usize) -> usize {
    let mut flops = 0;
    for step in steps {
        flops += match step {
            Step::Row { init, deps, .. } => init.len() + 2 * deps.len() * nk + nk,
            Step::Loop {
                occurrences,
                lu,
                init,
                deps,
                ..
            } => {
                let z = occurrences.len();
                2 * z * z * z / 3
                    + 14 * z * z
                    + 2 * z * z * nk
                    + 2 * lu.len()
                    + init.len()
                    + 2 * deps.len() * nk
                    + z * nk
            }
        };
    }
    if let Some(out) = output {
        flops += 2 * out.terms.len() * nk + 2 * out.rows.len() * nk;
    }
    flops
}

/// Flops of one evaluation by [`LowRank`]: the back substitution of size
/// `n` on its `k1` columns, the Schur complement, the products (on the
/// padded widths).
fn low_rank_flops(lr: &LowRank) -> usize {
    let (n, s, r1, r2) = (lr.n, lr.s(), lr.r1, lr.r2p);
    let k1 = lr.k1;
    let (rows, cols) = (lr.rows.len(), lr.vt.ncols());
    // The back substitution within each diagonal group, its pivots.
    let mut flops = 6 * n * k1 + 2 * s * n * k1;
    for &(i, size, end) in &lr.diagonal {
        flops += size * (end - i - size) * (2 * k1 + 1);
    }
    if s > 0 {
        flops += 2 * s * s * s / 3 + 14 * s * s + 2 * s * s * r2 + 2 * n * s * r2;
    }
    flops += 2 * lr.nl() * (s + n) * r2 + 2 * rows * r2 * cols;
    if lr.p.is_some() {
        flops += 2 * rows * r1 * r2;
    }
    flops
}

/// `U V^T = a` of rank `r` by the SVD (`U = U_r Sigma_r`, `V` orthonormal
/// up to the scaling), the singular values above
/// `max(rows, cols) eps sigma_max` kept. The SVD is taken of `a` with its
/// columns (`by_columns`) or rows scaled by powers of two to a largest
/// entry near 1, the scaling moved into `V` (columns) or `U` (rows)
/// afterwards: the error of the factors is then relative to each column
/// (row) of `a`, not to its largest one (columns of `u` in `[C2 D21]` may
/// be orders of magnitude smaller than those of `x`, and the rows of `D12`
/// than those of `B2`).
fn low_rank_factors(
    a: &DMatrix<f64>,
    by_columns: bool,
    what: &str,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let n = if by_columns { a.ncols() } else { a.nrows() };
    let scale: Vec<f64> = (0..n)
        .map(|k| {
            let big = if by_columns {
                a.column(k).amax()
            } else {
                a.row(k).amax()
            };
            if big > 0.0 && big.is_finite() {
                2f64.powi(big.log2().round() as i32)
            } else {
                1.0
            }
        })
        .collect();
    let scaled = DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| {
        a[(i, j)] / if by_columns { scale[j] } else { scale[i] }
    });
    let svd = linalg::svd(&scaled, what)?;
    let big = svd.singular_values.iter().fold(0.0f64, |m, &x| m.max(x));
    let tol = big * f64::EPSILON * a.nrows().max(a.ncols()) as f64;
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&k| svd.singular_values[k] > tol)
        .collect();
    let mut u = DMatrix::zeros(a.nrows(), keep.len());
    let mut v = DMatrix::zeros(a.ncols(), keep.len());
    for (c, &k) in keep.iter().enumerate() {
        let sigma = svd.singular_values[k];
        for i in 0..a.nrows() {
            let row_scale = if by_columns { 1.0 } else { scale[i] };
            u[(i, c)] = svd.u[(i, k)] * sigma * row_scale;
        }
        for j in 0..a.ncols() {
            let col_scale = if by_columns { scale[j] } else { 1.0 };
            v[(j, c)] = svd.v[(j, k)] * col_scale;
        }
    }
    Ok((u, v))
}

/// The [`LowRank`] form of the loop and the output product, or `None` when
/// it does not apply (no occurrence, nothing changed, or no Schur form).
fn low_rank_plan(
    m: &DMatrix<f64>,
    nx: usize,
    ny: usize,
    nc: usize,
    nw: usize,
    occ_block: &[usize],
) -> Option<LowRank> {
    let no = nx + ny;
    let rows: Vec<usize> = (0..no)
        .filter(|&r| (0..nw).any(|k| m[(r, nc + k)] != 0.0))
        .collect();
    let cols: Vec<usize> = (0..nc)
        .filter(|&c| (0..nw).any(|i| m[(no + i, c)] != 0.0))
        .collect();
    if nw == 0 || rows.is_empty() || cols.is_empty() {
        return None;
    }
    // The block with the most occurrences; its occurrences last.
    let nblocks = occ_block.iter().max().map_or(0, |&b| b + 1);
    let count = |b: usize| occ_block.iter().filter(|&&x| x == b).count();
    let block_t = (0..nblocks)
        .max_by_key(|&b| (count(b), usize::MAX - b))
        .unwrap_or(0);
    let occ_t: Vec<usize> = (0..nw).filter(|&i| occ_block[i] == block_t).collect();
    let occ_o: Vec<usize> = (0..nw).filter(|&i| occ_block[i] != block_t).collect();
    let (n, s) = (occ_t.len(), occ_o.len());
    let d22 = linalg::submatrix(
        m,
        &(no..no + nw).collect::<Vec<_>>(),
        &(nc..nc + nw).collect::<Vec<_>>(),
    );
    let r = linalg::submatrix(m, &(no..no + nw).collect::<Vec<_>>(), &cols);
    let b2 = linalg::submatrix(m, &rows, &(nc..nc + nw).collect::<Vec<_>>());
    let (u, v) = low_rank_factors(&r, true, "the code generator's factors of [C2 D21]").ok()?;
    let (p, q) = low_rank_factors(&b2, false, "the code generator's factors of [B2; D12]").ok()?;
    let (r2, r1) = (u.ncols(), p.ncols());
    if r1 == 0 || r2 == 0 {
        return None;
    }
    let schur = linalg::real_schur(
        &linalg::submatrix(&d22, &occ_t, &occ_t),
        "the code generator's Schur form of the loop",
    )
    .ok()?;
    let z = &schur.q;
    let u_t = linalg::select_rows(&u, &occ_t);
    let u_o = linalg::select_rows(&u, &occ_o);
    let n_to = linalg::submatrix(&d22, &occ_t, &occ_o);
    let n_ot = linalg::submatrix(&d22, &occ_o, &occ_t);
    let n_oo = linalg::submatrix(&d22, &occ_o, &occ_o);
    let up4 = |x: usize| x.div_ceil(4) * 4;
    let k1 = up4(r2 + s + 1);
    let mut g0 = DMatrix::zeros(n, k1);
    g0.columns_mut(0, r2).copy_from(&(z.transpose() * &u_t));
    g0.columns_mut(r2, s).copy_from(&(z.transpose() * &n_to));
    // Probing vectors of unit 1-norm for the condition estimate: Higham's
    // alternating ramp, then sign patterns of a fixed sequence.
    for (e, col) in (r2 + s..k1).enumerate() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64 ^ (e as u64).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        for i in 0..n {
            let ramp = 1.0 + i as f64 / (n.max(2) - 1) as f64;
            g0[(i, col)] = if e == 0 {
                if i % 2 == 0 {
                    ramp
                } else {
                    -ramp
                }
            } else {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                if state >> 63 == 0 {
                    1.0
                } else {
                    -1.0
                }
            };
        }
        let norm: f64 = (0..n).map(|i| g0[(i, col)].abs()).sum();
        for i in 0..n {
            g0[(i, col)] /= norm;
        }
    }
    let t_norm1 = linalg::norm1(&schur.t);
    let mut f = &n_ot * z;
    let q_t = linalg::select_rows(&q, &occ_t);
    let q_o = linalg::select_rows(&q, &occ_o);
    let mut l_t = q_t.transpose() * z;
    // The Schur form split into diagonal groups where that is well
    // conditioned: the back substitution then runs within each group only.
    let split = split_schur(&schur.t, &schur.blocks, r2 + s, &g0, &f, &l_t);
    let (t, diagonal, x_cond) = match split {
        Some(sp) => {
            g0 = sp.g0;
            f = sp.f;
            l_t = sp.l_t;
            (sp.t, sp.diagonal, sp.x_cond)
        }
        None => {
            let mut diagonal: Vec<(usize, usize, usize)> =
                schur.blocks.iter().map(|b| (b.start, b.len(), n)).collect();
            diagonal.reverse();
            (schur.t.clone(), diagonal, 1.0)
        }
    };
    let mut l = DMatrix::zeros(r1, s + n);
    l.columns_mut(0, s).copy_from(&q_o.transpose());
    l.columns_mut(s, n).copy_from(&l_t);
    // P folded into L when that is cheaper: rows (s + n) r2 against
    // r1 (s + n) r2 + rows r1 r2.
    let nr = rows.len();
    let (l, p) = if nr * (s + n) <= r1 * (s + n) + nr * r1 {
        (&p * &l, None)
    } else {
        (l, Some(p))
    };
    let ncols_p = up4(cols.len());
    let mut vt = DMatrix::zeros(r2, ncols_p);
    vt.columns_mut(0, cols.len()).copy_from(&v.transpose());
    let all = [&t, &g0, &f, &l, &vt];
    if all.iter().any(|x| x.iter().any(|v| !v.is_finite())) {
        return None;
    }
    Some(LowRank {
        n,
        block_t,
        other_blocks: occ_o.iter().map(|&i| occ_block[i]).collect(),
        r2,
        r1,
        r2p: up4(r2),
        k1,
        t,
        t_norm1,
        x_cond,
        diagonal,
        g0,
        f,
        n_oo,
        u_o,
        l,
        p,
        vt,
        nrows_x: rows.iter().filter(|&&r| r < nx).count(),
        ncols_x: cols.iter().filter(|&&c| c < nx).count(),
        rows,
        cols,
    })
}

/// Largest 1-norm condition number of the splitting similarity `X` of
/// [`split_schur`] accepted: the constant factors transformed by `X` and
/// `X^-1` carry rounding errors of at most about `cond(X) eps` into every
/// evaluation, inside CODEGEN.md's agreement (1e-12, about 4500 eps).
/// The bundled `sc_ten_mode_arrays` splits into its 16 2x2 blocks with
/// `cond(X) = 141`.
const SPLIT_COND_LIMIT: f64 = 1e3;

/// The Schur form split into diagonal groups, and the factors transformed
/// alike ([`split_schur`]).
struct Split {
    /// `X^-1 T X`: `T`'s diagonal groups, zero between them.
    t: DMatrix<f64>,
    /// The diagonal blocks of `T` (first row, 1 or 2 rows, end of their
    /// group), last first.
    diagonal: Vec<(usize, usize, usize)>,
    /// `|X|_1 |X^-1|_1`.
    x_cond: f64,
    /// `G0` with its first `cols` columns multiplied by `X^-1`.
    g0: DMatrix<f64>,
    /// `F X`, `L_t X`.
    f: DMatrix<f64>,
    l_t: DMatrix<f64>,
}

/// Splits the quasi-triangular `t` into diagonal groups by the runtime's
/// Bavely-Stewart splitting ([`sdt_runtime::block_diagonal::split`], the
/// one of the frequency response): `(I - d T)^-1 = X (I - d X^-1 T X)^-1 X^-1`
/// with `X^-1 T X` block diagonal, so that the per-call back substitution
/// runs within each group, `O(sum of group sizes^2)` instead of `O(n^2)`
/// per right-hand side. The first `cols` columns of `g0` (the right-hand
/// sides; the probing vectors after them live in the split basis) are
/// multiplied by `X^-1`, the columns of `f` and `l_t` by `X`. `None` when
/// nothing splits or `X` is not well conditioned ([`SPLIT_COND_LIMIT`]).
fn split_schur(
    t: &DMatrix<f64>,
    blocks: &[std::ops::Range<usize>],
    cols: usize,
    g0: &DMatrix<f64>,
    f: &DMatrix<f64>,
    l_t: &DMatrix<f64>,
) -> Option<Split> {
    let n = t.nrows();
    if n < 2 || blocks.len() < 2 {
        return None;
    }
    // Row-major copies: `b = [G0 cols | I]` (its rows are transformed by
    // `X^-1`), `c = [F; L_t; I]` (its columns by `X`).
    let nb = cols + n;
    let (sf, sl) = (f.nrows(), l_t.nrows());
    let nc = sf + sl + n;
    let mut tt: Vec<f64> = (0..n * n).map(|k| t[(k / n, k % n)]).collect();
    let mut b = vec![0.0; n * nb];
    for i in 0..n {
        for j in 0..cols {
            b[i * nb + j] = g0[(i, j)];
        }
        b[i * nb + cols + i] = 1.0;
    }
    let mut c = vec![0.0; nc * n];
    for j in 0..n {
        for i in 0..sf {
            c[i * n + j] = f[(i, j)];
        }
        for i in 0..sl {
            c[(sf + i) * n + j] = l_t[(i, j)];
        }
        c[(sf + sl + j) * n + j] = 1.0;
    }
    let mut work = vec![0.0; n * n];
    let mut groups = vec![(0usize, 0usize); n];
    let count = sdt_runtime::block_diagonal::split(
        &mut tt,
        &mut b,
        &mut c,
        n,
        nb,
        nc,
        &mut work,
        &mut groups,
    );
    if count < 2 {
        return None;
    }
    let x = DMatrix::from_fn(n, n, |i, j| c[(sf + sl + i) * n + j]);
    let x_inv = DMatrix::from_fn(n, n, |i, j| b[i * nb + cols + j]);
    let x_cond = linalg::norm1(&x) * linalg::norm1(&x_inv);
    if x_cond.is_nan() || x_cond > SPLIT_COND_LIMIT {
        return None;
    }
    let mut g = g0.clone();
    for i in 0..n {
        for j in 0..cols {
            g[(i, j)] = b[i * nb + j];
        }
    }
    let mut diagonal = Vec::with_capacity(blocks.len());
    for &(start, size) in &groups[..count] {
        for block in blocks
            .iter()
            .filter(|b| b.start >= start && b.start < start + size)
        {
            diagonal.push((block.start, block.len(), start + size));
        }
    }
    diagonal.reverse();
    Some(Split {
        t: DMatrix::from_fn(n, n, |i, j| tt[i * n + j]),
        diagonal,
        x_cond,
        g0: g,
        f: DMatrix::from_fn(sf, n, |i, j| c[i * n + j]),
        l_t: DMatrix::from_fn(sl, n, |i, j| c[(sf + i) * n + j]),
    })
}
