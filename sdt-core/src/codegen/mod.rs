//! Code generation (CODEGEN.md): specialised, allocation-free Rust and C99
//! for evaluating an assembled model at parameter values and for its
//! frequency response and zero-order-hold discretisation.
//!
//! Both back ends print one [`Plan`], worked out here from the LFT data:
//!
//! * the constant part `[A0 B0; C0 D0]` of `M` is emitted as constant tables;
//! * `z = (I - D22 Delta)^-1 (C2 x + D21 u)`, `w = Delta z` is solved in the
//!   order of the strongly connected components of the structure of `D22`
//!   (block lower triangular): an occurrence that depends on no unsolved
//!   one costs one row update over the nonzero entries of its `D22` row, a
//!   self-loop one division, and only a component of several occurrences
//!   needs a (fixed-size, partially pivoted) LU solve of its own size;
//! * every row of `W` lives on the columns of `[x; u]` where `[C2 D21]` has
//!   a nonzero entry (the loop only mixes rows), so `W` is stored and
//!   solved on those columns alone;
//! * `[A B; C D] = [A0 B0; C0 D0] + [B2; D12] W` over the nonzero entries
//!   of `B2`, `D12` only.
//!
//! The nonzero entries are emitted as constant tables walked by short loops
//! (not as one statement per entry): the code stays proportional to the
//! number of nonzeros in size, and compiles in seconds however large the
//! loop.
//!
//! The frequency response reduces `A` once per call to Hessenberg form
//! (Householder; `O(NX^2 NU)` per frequency), and from
//! `generated::BLOCK_DIAGONAL_FROM` frequencies on further to real Schur form
//! (Francis QR) split into diagonal groups of one or two states where a
//! well-conditioned similarity allows (closed forms, `4 NY NU` flops per
//! state and frequency); the discretisation is `exp([[A, B], [0, 0]] dt)` by
//! Pade-13 scaling and squaring.

mod c;
pub use c::{c_runtime, CRuntime};
mod rust;

use nalgebra::DMatrix;

use crate::assembly::Model;
use crate::error::{Error, Result};

/// The generated Rust module of `model` (CODEGEN.md, Rust): one file that
/// names only `sdt_core::generated::...` (the `no_std` runtime).
pub fn rust(model: &Model) -> Result<String> {
    rust_with_runtime(model, "sdt_core::generated")
}

/// [`rust`] with another path to the runtime module (e.g.
/// `sdt_runtime` in a crate that depends on `sdt-runtime`
/// directly).
pub fn rust_with_runtime(model: &Model, runtime: &str) -> Result<String> {
    let plan = Plan::new(model)?;
    Ok(rust::emit(&plan, runtime))
}

/// The generated C99 pair `(NAME.h, NAME.c)` of `model` (CODEGEN.md, C99).
pub fn c(model: &Model) -> Result<(String, String)> {
    c_with_runtime(model, CRuntime::PerModel)
}

/// [`c`] with the kernels in the model's `.c` or in the shared
/// `sdt_runtime.c` ([`c_runtime`]).
pub fn c_with_runtime(model: &Model, runtime: CRuntime) -> Result<(String, String)> {
    Ok(c::emit(&Plan::new(model)?, runtime))
}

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

/// One step of the loop solve.
#[derive(Debug, Clone)]
pub(crate) enum Step {
    /// `w[i][:] = s * (r + sum_j coef_j w[j][:])` with `s = d / (1 - self_coef d)`,
    /// `d` the value of block `block`; `init` the nonzero entries of `r`
    /// (`(k, value)`, `k` indexing [`Plan::cols`]).
    Row {
        i: usize,
        block: usize,
        self_coef: f64,
        init: Vec<(usize, f64)>,
        deps: Vec<(usize, f64)>,
    },
    /// A strongly connected set of occurrences `rows` (blocks `blocks`):
    /// `(I - D22_bb Delta_b) t = r + sum coef w[j]`, then `w[rows[a]] = d t[a]`.
    /// `loop_entries`: `(a, b, blocks[b], D22[rows[a]][rows[b]])` nonzero;
    /// `init`: `(a, k, value)`, `k` indexing [`Plan::cols`]; `deps`:
    /// `(a, j, coef)` with `j` outside.
    Scc {
        rows: Vec<usize>,
        blocks: Vec<usize>,
        loop_entries: Vec<(usize, usize, usize, f64)>,
        init: Vec<(usize, usize, f64)>,
        deps: Vec<(usize, usize, f64)>,
    },
}

/// Everything the back ends print.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    pub name: String,
    pub camel: String,
    pub nx: usize,
    pub nu: usize,
    pub ny: usize,
    pub nw: usize,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub params: Vec<ParamPlan>,
    pub blocks: Vec<BlockPlan>,
    /// `[A0 B0; C0 D0]`, rows `[xd; y]`, columns `[x; u]`.
    pub m0: DMatrix<f64>,
    /// The columns of `[x; u]` on which `W` lives (sorted): those where
    /// `[C2 D21]` has a nonzero entry.
    pub cols: Vec<usize>,
    pub steps: Vec<Step>,
    /// The rows of `[xd; y]` that `W` changes: `(row, first, end)`, their
    /// terms being `out_terms[first..end]`.
    pub out_rows: Vec<(usize, usize, usize)>,
    /// The nonzero `(k, [B2; D12][row][k])`, row after row.
    pub out_terms: Vec<(usize, f64)>,
}

impl Plan {
    /// Number of columns of `W` ([`Plan::cols`]).
    pub fn nk(&self) -> usize {
        self.cols.len()
    }

    /// How many of [`Plan::cols`] are state columns (they come first).
    pub fn nk_x(&self) -> usize {
        self.cols.iter().filter(|&&c| c < self.nx).count()
    }

    /// Size classes of the strongly connected components that need an LU.
    pub fn scc_sizes(&self) -> Vec<usize> {
        let mut sizes: Vec<usize> = self
            .steps
            .iter()
            .filter_map(|s| match s {
                Step::Scc { rows, .. } => Some(rows.len()),
                Step::Row { .. } => None,
            })
            .collect();
        sizes.sort_unstable();
        sizes.dedup();
        sizes
    }

    pub(crate) fn new(model: &Model) -> Result<Plan> {
        let lft = &model.lft;
        check_identifier(&model.name, "model name")?;
        if model.name.chars().any(|c| c.is_ascii_uppercase()) {
            return Err(codegen_error(format!(
                "model name `{}` must be a lower-case identifier",
                model.name
            )));
        }
        let params: Vec<ParamPlan> = model
            .parameters
            .iter()
            .map(|p| {
                check_identifier(p.name(), "parameter name")?;
                Ok(ParamPlan {
                    name: p.name().to_string(),
                    nominal: p.nominal(),
                    lo: p.lo(),
                    hi: p.hi(),
                    angle: p.is_angle(),
                    occurrences: model.occurrences(p.name()),
                })
            })
            .collect::<Result<_>>()?;
        let mut seen = std::collections::HashSet::new();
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
        // The nonzero entries of row `i` of `[C2 D21]`, by index into `cols`.
        let init_of = |i: usize| -> Vec<(usize, f64)> {
            cols.iter()
                .enumerate()
                .filter(|&(_, &c)| r(i, c) != 0.0)
                .map(|(k, &c)| (k, r(i, c)))
                .collect()
        };
        let mut steps = Vec::new();
        for comp in components(nw, &|i, j| d22(i, j) != 0.0) {
            if comp.len() == 1 {
                let i = comp[0];
                steps.push(Step::Row {
                    i,
                    block: occ_block[i],
                    self_coef: d22(i, i),
                    init: init_of(i),
                    deps: (0..nw)
                        .filter(|&j| j != i && d22(i, j) != 0.0)
                        .map(|j| (j, d22(i, j)))
                        .collect(),
                });
            } else {
                let local = |j: usize| comp.iter().position(|&x| x == j);
                let mut loop_entries = Vec::new();
                let mut init = Vec::new();
                let mut deps = Vec::new();
                for (a, &i) in comp.iter().enumerate() {
                    init.extend(init_of(i).into_iter().map(|(k, v)| (a, k, v)));
                    for (j, &block) in occ_block.iter().enumerate() {
                        let v = d22(i, j);
                        if v != 0.0 {
                            match local(j) {
                                Some(b) => loop_entries.push((a, b, block, v)),
                                None => deps.push((a, j, v)),
                            }
                        }
                    }
                }
                steps.push(Step::Scc {
                    blocks: comp.iter().map(|&i| occ_block[i]).collect(),
                    rows: comp,
                    loop_entries,
                    init,
                    deps,
                });
            }
        }
        let (mut out_rows, mut out_terms) = (Vec::new(), Vec::new());
        for row in 0..nx + ny {
            let first = out_terms.len();
            out_terms.extend(
                (0..nw)
                    .filter(|&k| m[(row, nc + k)] != 0.0)
                    .map(|k| (k, m[(row, nc + k)])),
            );
            if out_terms.len() > first {
                out_rows.push((row, first, out_terms.len()));
            }
        }
        let m0 = m.view((0, 0), (nx + ny, nc)).clone_owned();
        Ok(Plan {
            camel: camel_case(&model.name),
            name: model.name.clone(),
            nx,
            nu,
            ny,
            nw,
            inputs: lft.inputs().to_vec(),
            outputs: lft.outputs().to_vec(),
            params,
            blocks,
            m0,
            cols,
            steps,
            out_rows,
            out_terms,
        })
    }
}

fn codegen_error(reason: String) -> Error {
    Error::Numerical {
        context: "code generation".into(),
        reason,
    }
}

/// A name usable as a Rust and C identifier: MODEL_FORMAT.md's name grammar
/// and no keyword of either language ([`crate::names`], the rules
/// validation applies; a model built through the API is checked here).
fn check_identifier(name: &str, what: &str) -> Result<()> {
    if let Some(problem) = crate::names::grammar_problem(name) {
        return Err(codegen_error(format!("{what}: {problem}")));
    }
    if let Some(language) = crate::names::keyword_of(name) {
        return Err(codegen_error(format!(
            "{what} `{name}` is a {language} keyword: it names generated items"
        )));
    }
    Ok(())
}

/// `sc_two_arrays` -> `ScTwoArrays`.
pub(crate) fn camel_case(name: &str) -> String {
    name.split('_')
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

/// Strongly connected components of the graph `i -> j` (`i` depends on
/// `j`) on `0..n`, each sorted, in an order where every component comes
/// after the components it depends on (Tarjan, iterative).
fn components(n: usize, edge: &dyn Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    let adj: Vec<Vec<usize>> = (0..n)
        .map(|i| (0..n).filter(|&j| j != i && edge(i, j)).collect())
        .collect();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut out = Vec::new();
    let mut next = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        // (node, position in its adjacency list)
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut pos)) = call.last_mut() {
            if *pos < adj[v].len() {
                let u = adj[v][*pos];
                *pos += 1;
                if index[u] == usize::MAX {
                    index[u] = next;
                    low[u] = next;
                    next += 1;
                    stack.push(u);
                    on_stack[u] = true;
                    call.push((u, 0));
                } else if on_stack[u] {
                    low[v] = low[v].min(index[u]);
                }
            } else {
                call.pop();
                if let Some(&(parent, _)) = call.last() {
                    low[parent] = low[parent].min(low[v]);
                }
                if low[v] == index[v] {
                    let mut comp = Vec::new();
                    while let Some(x) = stack.pop() {
                        on_stack[x] = false;
                        comp.push(x);
                        if x == v {
                            break;
                        }
                    }
                    comp.sort_unstable();
                    out.push(comp);
                }
            }
        }
    }
    out
}

/// A float literal that reads back to the same `f64` in Rust and C.
pub(crate) fn lit(x: f64) -> String {
    format!("{x:e}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_are_in_dependency_order() {
        // 0 -> 1, 1 -> 2, 2 -> 1, 3 -> 0
        let edges = [(0, 1), (1, 2), (2, 1), (3, 0)];
        let comps = components(4, &|i, j| edges.contains(&(i, j)));
        assert_eq!(comps, vec![vec![1, 2], vec![0], vec![3]]);
    }

    #[test]
    fn literals_round_trip() {
        for x in [1.0, -0.0, 1e-300, 123456.789, f64::MAX, 0.1 + 0.2] {
            assert_eq!(lit(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
        assert_eq!(camel_case("sc_two_arrays"), "ScTwoArrays");
    }
}
