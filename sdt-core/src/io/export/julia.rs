//! Julia: a script for RobustAndOptimalControl.jl that builds the
//! uncertain model `sys` (an `UncertainSS`) from `M` and one normalised
//! `δr` per block (`<name>_delta`, nominal 0, radius 1), repeated as many
//! times as the block has occurrences.
//!
//! `UncertainSS(sys, Δ)` is the upper LFT of the extended state space
//! `sys` whose *first* partition (`B1`, `C1`, `D11`: inputs `w`, outputs
//! `z`) is closed by `Diagonal(Δ)`; the second (`B2`, `C2`, `D22`) holds
//! the external channels `u`, `y`. Entries of `Δ` with the same name form
//! one repeated real block.

use nalgebra::DMatrix;

use super::{quoted, rows, ExportModel, Syntax};

struct Julia;

impl Syntax for Julia {
    fn string(&self, s: &str) -> String {
        // `$` interpolates in a Julia string.
        quoted(s, &['$'])
    }
    fn list(&self, items: &[String]) -> String {
        if items.is_empty() {
            "String[]".into()
        } else {
            format!("[{}]", items.join(", "))
        }
    }
    fn records(&self, fields: &[&str], rows: &[Vec<String>]) -> String {
        let items: Vec<String> = rows
            .iter()
            .map(|row| {
                let pairs: Vec<String> = fields
                    .iter()
                    .zip(row)
                    .map(|(k, v)| format!("{k} = {v}"))
                    .collect();
                format!("    ({}),\n", pairs.join(", "))
            })
            .collect();
        format!("[\n{}]", items.concat())
    }
    fn matrix(&self, m: &DMatrix<f64>) -> String {
        // Row-major numbers into a column-major reshape, then transposed:
        // a literal `[a b; c d]` would be a vector for one column.
        let r: String = rows(self, m, ", ")
            .into_iter()
            .map(|r| format!("    {r},\n"))
            .collect();
        format!(
            "permutedims(reshape(Float64[\n{r}], {}, {}))",
            m.ncols(),
            m.nrows()
        )
    }
}

const HEADER: &str = "\
# Model {NAME} exported by sdt: a linear model that depends on parameters.
#
# The model is the upper LFT
#   [xd; y; z] = M [x; u; w],   w = Δ z,
#   Δ = diagm(δ_1 I_r1, ..., δ_k I_rk)   (one block per entry of BLOCKS),
# with the normalised δ = (v - center) / half_width in [-1, 1], where v is the
# parameter's physical value, or tan(value / 4) for an angle (radians).
# M has rows [xd; y; z] (NX, NY, NZ of them) and columns [x; u; w] (NX, NU, NZ).
# sys is the uncertain model (UncertainSS) of RobustAndOptimalControl.jl, with
# one normalised δr per block, <name>_delta.

using ControlSystemsBase, RobustAndOptimalControl
";

const MODEL: &str = "
xs, us, ws = 1:NX, NX+1:NX+NU, NX+NU+1:NX+NU+NZ
ys, zs = NX+1:NX+NY, NX+NY+1:NX+NY+NZ
# The extended state space: partition 1 (B1, C1, D11) the uncertainty
# channels w -> z, partition 2 the external channels u -> y.
H = ss(M[xs, xs], M[xs, ws], M[xs, us], M[zs, xs], M[ys, xs],
       M[zs, ws], M[zs, us], M[ys, ws], M[ys, us])
";

/// A Julia identifier for the `δr` of parameter `name`.
fn variable(name: &str) -> String {
    format!("{name}_delta")
}

/// The script text.
pub(super) fn write(e: &ExportModel) -> String {
    let l = e.literals(&Julia);
    let mut out = HEADER.replace("{NAME}", &e.name);
    out.push_str(&format!("\nconst NAME = {}\n", l.name));
    out.push_str(&format!(
        "const NX, NU, NY, NZ = {}, {}, {}, {}\n",
        l.nx, l.nu, l.ny, l.nz
    ));
    out.push_str(&format!("const INPUTS = {}\n", l.inputs));
    out.push_str(&format!("const OUTPUTS = {}\n", l.outputs));
    out.push_str(&format!("const STATES = {}\n", l.states));
    out.push_str("# Parameters (physical units): those of the blocks first, in block order.\n");
    out.push_str(&format!("const PARAMS = {}\n", l.params));
    out.push_str("# Δ blocks, in the order of the w, z channels (as `sdt lft --json`).\n");
    out.push_str(&format!("const BLOCKS = {}\n", l.blocks));
    out.push_str("# M: rows [xd; y; z], columns [x; u; w].\n");
    out.push_str(&format!("const M = {}\n", l.m));
    out.push_str(MODEL);
    for b in &e.blocks {
        let v = variable(b.parameter.name());
        out.push_str(&format!("{v} = δr(0.0, 1.0, :{v})\n"));
    }
    let parts: Vec<String> = e
        .blocks
        .iter()
        .map(|b| format!("fill({}, {})", variable(b.parameter.name()), b.occurrences))
        .collect();
    if parts.is_empty() {
        out.push_str("Δ = δ{Float64, Float64}[]\n");
    } else {
        out.push_str(&format!("Δ = vcat({})\n", parts.join(", ")));
    }
    out.push_str("sys = UncertainSS(H, Δ)\n");
    out
}
