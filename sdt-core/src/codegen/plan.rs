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
use super::ops::{Constant, Dim, OutputProduct, Step, Table};
use super::ordering::components;
use super::{codegen_error, Source};
use crate::error::Result;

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
        let output = output_product(&m, nx, ny, nc, nw, &cols);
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
