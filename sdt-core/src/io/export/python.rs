//! Python: a module with `PARAMS` (`{name: {nominal, lo, hi, angle}}`),
//! `INPUTS`, `OUTPUTS`, `STATES`, `M` (a numpy array), `BLOCKS` (as
//! `sdt lft --json`), `deltas(**values)`, `abcd(**values)` and
//! `model(**values)`, the `control.StateSpace` at physical values with the
//! LFT closed by numpy.

use nalgebra::DMatrix;

use super::{quoted, rows, ExportModel, Syntax};

struct Python;

impl Syntax for Python {
    fn boolean(&self, b: bool) -> String {
        if b { "True" } else { "False" }.into()
    }
    fn string(&self, s: &str) -> String {
        quoted(s, &[])
    }
    fn list(&self, items: &[String]) -> String {
        format!("[{}]", items.join(", "))
    }
    fn records(&self, fields: &[&str], rows: &[Vec<String>]) -> String {
        let items: Vec<String> = rows
            .iter()
            .map(|row| {
                let pairs: Vec<String> = fields
                    .iter()
                    .zip(row)
                    .map(|(k, v)| format!("{}: {v}", self.string(k)))
                    .collect();
                format!("    {{{}}},\n", pairs.join(", "))
            })
            .collect();
        format!("[\n{}]", items.concat())
    }
    fn matrix(&self, m: &DMatrix<f64>) -> String {
        let r: String = rows(self, m, ", ")
            .into_iter()
            .map(|r| format!("    [{r}],\n"))
            .collect();
        format!(
            "np.array([\n{r}], dtype=float).reshape({}, {})",
            m.nrows(),
            m.ncols()
        )
    }
}

const HEADER: &str = r#""""Model {NAME} exported by sdt: a linear model that depends on parameters.

The model is the upper LFT

    [xd; y; z] = M [x; u; w],   w = Delta z,
    Delta = diag(delta_1 I_r1, ..., delta_k I_rk)   (one block per entry of BLOCKS),

with the normalised delta = (v - center) / half_width in [-1, 1], where v is
the parameter's physical value, or tan(value / 4) for an angle (radians).
M has rows [xd; y; z] (NX, NY, NZ of them) and columns [x; u; w] (NX, NU, NZ).

    model(**values)  the python-control StateSpace at physical values (SI,
                     radians); parameters not given take their nominal value
    abcd(**values)   the matrices A, B, C, D there (numpy arrays)
    deltas(**values) the normalised value of each block

Needs numpy, and python-control for model().
"""

import math

import numpy as np
"#;

const BODY: &str = r#"
PARAMS = {p["name"]: {k: v for k, v in p.items() if k != "name"} for p in _PARAM_LIST}

# Well-posedness of the LFT closure: I - M22 Delta must be invertible with a
# 1-norm condition number below this (as the sdt library requires).
CONDITION_LIMIT = 1e12


def deltas(**values):
    """The normalised delta of each block (numpy array, block order).

    Raises TypeError for a name that is not a parameter and ValueError for
    a value that is not finite or lies outside the parameter's range.
    """
    for name, value in values.items():
        if name not in PARAMS:
            raise TypeError(
                "`%s` is not a parameter of %s (parameters: %s)"
                % (name, NAME, ", ".join(PARAMS) or "none")
            )
        p = PARAMS[name]
        v = float(value)
        slack = 1e-12 * (p["hi"] - p["lo"])
        if not math.isfinite(v) or v < p["lo"] - slack or v > p["hi"] + slack:
            raise ValueError(
                "parameter `%s` = %r is outside its range [%r, %r]"
                % (name, v, p["lo"], p["hi"])
            )
    out = np.empty(len(BLOCKS))
    for k, b in enumerate(BLOCKS):
        p = PARAMS[b["name"]]
        v = min(max(float(values.get(b["name"], p["nominal"])), p["lo"]), p["hi"])
        x = math.tan(v / 4.0) if b["angle"] else v
        out[k] = min(max((x - b["center"]) / b["half_width"], -1.0), 1.0)
    return out


def abcd(**values):
    """A, B, C, D at physical values: F_u(M, Delta) closed by numpy."""
    d = np.repeat(deltas(**values), [b["occurrences"] for b in BLOCKS])
    n, m = NX + NY, NX + NU
    m11, m12 = M[:n, :m], M[:n, m:]
    m21, m22 = M[n:, :m], M[n:, m:]
    # w = Delta z, z = M21 [x; u] + M22 w  =>  w = Delta (I - M22 Delta)^-1 M21 [x; u]
    loop = np.eye(NZ) - m22 * d[np.newaxis, :]
    if NZ > 0:
        cond = np.linalg.cond(loop, 1)
        if not cond <= CONDITION_LIMIT:
            raise ValueError(
                "the model is singular at these values: I - M22 Delta has condition number %g"
                % cond
            )
        closed = m11 + (m12 * d[np.newaxis, :]) @ np.linalg.solve(loop, m21)
    else:
        closed = m11.copy()
    if not np.all(np.isfinite(closed)):
        raise ValueError("the model at these values is not finite")
    return closed[:NX, :NX], closed[:NX, NX:], closed[NX:, :NX], closed[NX:, NX:]


def model(**values):
    """The control.StateSpace at physical values (nominal for those not given)."""
    import control

    a, b, c, d = abcd(**values)
    # python-control reserves '.' in signal names (subsystem.signal): the
    # state names `body.eta1` are passed as `body_eta1`.
    names = dict(inputs=_signals(INPUTS), outputs=_signals(OUTPUTS))
    if NX > 0:
        names["states"] = _signals(STATES)
    return control.StateSpace(a, b, c, d, **names)


def _signals(names):
    return [n.replace(".", "_") for n in names]
"#;

/// The module text.
pub(super) fn write(e: &ExportModel) -> String {
    let l = e.literals(&Python);
    let title = format!("`{}`", e.name.replace('"', "'"));
    let mut out = HEADER.replace("{NAME}", &title);
    out.push_str(&format!("\nNAME = {}\n", l.name));
    out.push_str(&format!(
        "NX, NU, NY, NZ = {}, {}, {}, {}\n",
        l.nx, l.nu, l.ny, l.nz
    ));
    out.push_str(&format!("INPUTS = {}\n", l.inputs));
    out.push_str(&format!("OUTPUTS = {}\n", l.outputs));
    out.push_str(&format!("STATES = {}\n", l.states));
    out.push_str("# Parameters (physical units): those of the blocks first, in block order.\n");
    out.push_str(&format!("_PARAM_LIST = {}\n", l.params));
    out.push_str("# Delta blocks, in the order of the w, z channels (as `sdt lft --json`).\n");
    out.push_str(&format!("BLOCKS = {}\n", l.blocks));
    out.push_str("# M: rows [xd; y; z], columns [x; u; w].\n");
    out.push_str(&format!("M = {}\n", l.m));
    out.push_str(BODY);
    out
}
