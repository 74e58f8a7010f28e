//! Interconnection of state-space models: append, series, parallel, feedback,
//! and the static loop closure they are built from.
//!
//! Every operation works on a [`Split`] model: its first `nu` inputs and `ny`
//! outputs are the external channels that the operation connects; any further
//! channels pass through untouched and are listed after the external ones in
//! the result (first those of the first operand, then those of the second).
//! Plain models have no pass-through channels; LFT models pass their
//! uncertainty channels `w`, `z` this way.
//!
//! No operation changes state coordinates: the states of the result are
//! those of the first operand followed by those of the second, with their
//! names.

use nalgebra::DMatrix;

use super::state_space::StateSpace;
use super::units::Unit;
use crate::error::{Error, Result};
use crate::linalg::{block_diag, checked_inverse, select_cols, select_rows};

/// A model split into external channels (the first `nu` inputs, `ny`
/// outputs) and pass-through channels (the rest).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Split<'a> {
    pub sys: &'a StateSpace,
    pub nu: usize,
    pub ny: usize,
}

impl<'a> Split<'a> {
    pub fn all(sys: &'a StateSpace) -> Self {
        Split {
            sys,
            nu: sys.nu(),
            ny: sys.ny(),
        }
    }
}

/// Feedback sign: `u = r - H y` (negative) or `u = r + H y` (positive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackSign {
    /// `u = r - H y`
    Negative,
    /// `u = r + H y`
    Positive,
}

impl FeedbackSign {
    fn gain(self) -> f64 {
        match self {
            FeedbackSign::Negative => -1.0,
            FeedbackSign::Positive => 1.0,
        }
    }
}

/// A static connection `u[input] += gain * y[output]` inside one model.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Connection {
    pub input: usize,
    pub output: usize,
    pub gain: f64,
}

/// Block-diagonal stack of split models, with the index bookkeeping of
/// their external and pass-through channels.
struct Stack {
    sys: StateSpace,
    /// Per part: (first input, external inputs, all inputs, first output, external outputs, all outputs).
    layout: Vec<[usize; 6]>,
}

impl Stack {
    fn new(parts: &[Split]) -> Self {
        let mut layout = Vec::with_capacity(parts.len());
        let (mut i0, mut o0) = (0, 0);
        for p in parts {
            layout.push([i0, p.nu, p.sys.nu(), o0, p.ny, p.sys.ny()]);
            i0 += p.sys.nu();
            o0 += p.sys.ny();
        }
        // The first two are stacked directly (a copy of the first alone,
        // then the stack, was one more pass over a large operand).
        let mut sys = match parts {
            [one] => one.sys.clone(),
            [first, second, ..] => append_raw(first.sys, second.sys),
            [] => unreachable!("a stack of no model"),
        };
        for p in parts.iter().skip(2) {
            sys = append_raw(&sys, p.sys);
        }
        Stack { sys, layout }
    }
    fn input(&self, part: usize, i: usize) -> usize {
        self.layout[part][0] + i
    }
    fn output(&self, part: usize, i: usize) -> usize {
        self.layout[part][3] + i
    }
    fn inputs_of(&self, part: usize) -> Vec<usize> {
        let [i0, nu, ..] = self.layout[part];
        (i0..i0 + nu).collect()
    }
    fn outputs_of(&self, part: usize) -> Vec<usize> {
        let [_, _, _, o0, ny, _] = self.layout[part];
        (o0..o0 + ny).collect()
    }
    fn pass_inputs(&self) -> Vec<usize> {
        self.layout
            .iter()
            .flat_map(|&[i0, nu, nin, ..]| i0 + nu..i0 + nin)
            .collect()
    }
    fn pass_outputs(&self) -> Vec<usize> {
        self.layout
            .iter()
            .flat_map(|&[_, _, _, o0, ny, nout]| o0 + ny..o0 + nout)
            .collect()
    }
    /// Closes the connections, then keeps `inputs` and `outputs` followed by all pass-through channels.
    fn finish(
        self,
        context: &str,
        conns: &[Connection],
        mut inputs: Vec<usize>,
        mut outputs: Vec<usize>,
    ) -> Result<StateSpace> {
        inputs.extend(self.pass_inputs());
        outputs.extend(self.pass_outputs());
        let closed = close(&self.sys, conns, context)?;
        Ok(closed.select_unchecked(&inputs, &outputs))
    }
}

fn append_raw(a: &StateSpace, b: &StateSpace) -> StateSpace {
    StateSpace::from_parts(
        block_diag(&a.a, &b.a),
        block_diag(&a.b, &b.b),
        block_diag(&a.c, &b.c),
        block_diag(&a.d, &b.d),
        a.inputs.iter().chain(&b.inputs).cloned().collect(),
        a.outputs.iter().chain(&b.outputs).cloned().collect(),
    )
    .states_named(a.states.iter().chain(&b.states).cloned().collect())
    .units_set(
        a.input_units
            .iter()
            .chain(&b.input_units)
            .copied()
            .collect(),
        a.output_units
            .iter()
            .chain(&b.output_units)
            .copied()
            .collect(),
    )
}

/// Closes static connections `u[input] = v[input] + sum gain * y[output]`
/// (the new inputs `v` keep the names of `u`). The algebraic loop on the
/// connected outputs must be well posed.
pub(crate) fn close(sys: &StateSpace, conns: &[Connection], context: &str) -> Result<StateSpace> {
    if conns.is_empty() {
        return Ok(sys.clone());
    }
    // The loop involves only the outputs that feed a connection, and
    // changes only the inputs that a connection drives: with K the gains
    // from the first to the second, everything below costs
    // O(n * connections) per row instead of dense products over all inputs.
    let mut loop_outputs: Vec<usize> = conns.iter().map(|c| c.output).collect();
    loop_outputs.sort_unstable();
    loop_outputs.dedup();
    let mut loop_inputs: Vec<usize> = conns.iter().map(|c| c.input).collect();
    loop_inputs.sort_unstable();
    loop_inputs.dedup();
    let mut k = DMatrix::zeros(loop_inputs.len(), loop_outputs.len());
    for c in conns {
        let i = loop_inputs.binary_search(&c.input).expect("listed above");
        let j = loop_outputs.binary_search(&c.output).expect("listed above");
        k[(i, j)] += c.gain;
    }
    let c_s = select_rows(&sys.c, &loop_outputs);
    let d_s = select_rows(&sys.d, &loop_outputs);
    // y_S = (I - D_S K)^-1 (C_S x + D_S v), D_S K over the driven inputs only.
    let d_sk = select_cols(&d_s, &loop_inputs) * &k;
    let loop_matrix = DMatrix::identity(loop_outputs.len(), loop_outputs.len()) - d_sk;
    let inv = checked_inverse(&loop_matrix).map_err(|cond| Error::Singular {
        context: format!("{context}: algebraic loop I - D K"),
        channels: loop_outputs
            .iter()
            .map(|&i| sys.outputs[i].clone())
            .collect(),
        cond,
    })?;
    // u = v + G (C_S x + D_S v) with G = K inv nonzero on the driven inputs:
    // u_L = v_L + G_L (C_S x + D_S v), the other inputs unchanged.
    let g = &k * inv;
    let gc = &g * &c_s;
    let gd = &g * &d_s;
    let b_l = select_cols(&sys.b, &loop_inputs);
    let d_l = select_cols(&sys.d, &loop_inputs);
    // Each matrix is one copy updated in place by its low-rank correction
    // (the product and the sum as two new matrices were two passes over
    // the largest one, D, per loop closed).
    let updated = |m: &DMatrix<f64>, left: &DMatrix<f64>, right: &DMatrix<f64>| {
        let mut out = m.clone();
        out.gemm(1.0, left, right, 1.0);
        out
    };
    Ok(StateSpace::from_parts(
        updated(&sys.a, &b_l, &gc),
        updated(&sys.b, &b_l, &gd),
        updated(&sys.c, &d_l, &gc),
        updated(&sys.d, &d_l, &gd),
        sys.inputs.clone(),
        sys.outputs.clone(),
    )
    .states_named(sys.states.clone())
    .units_from(sys))
}

fn same_count(context: &str, what: &str, left: usize, right: usize) -> Result<()> {
    if left == right {
        Ok(())
    } else {
        Err(Error::dimension(
            context,
            format!("{what}: {left} vs {right}"),
        ))
    }
}

/// `a` and `b` side by side. With `shared_inputs`, external input `i`
/// drives input `i` of both (else the inputs are stacked `[u_a; u_b]`);
/// with `summed_outputs = Some(sign)`, external output `i` is
/// `y_a(i) + sign * y_b(i)` (else the outputs are stacked `[y_a; y_b]`).
/// Append, parallel and block concatenation are the four cases.
pub(crate) fn combine(
    a: Split,
    b: Split,
    shared_inputs: bool,
    summed_outputs: Option<f64>,
) -> Result<StateSpace> {
    const CTX: &str = "combining two models";
    if shared_inputs {
        same_count(CTX, "inputs (shared)", a.nu, b.nu)?;
    }
    if summed_outputs.is_some() {
        same_count(CTX, "outputs (summed)", a.ny, b.ny)?;
    }
    let s = Stack::new(&[a, b]);
    let sys = &s.sys;
    let pass_in = s.pass_inputs();
    let pass_out = s.pass_outputs();
    let nu_ext = if shared_inputs { a.nu } else { a.nu + b.nu };
    let ny_ext = if summed_outputs.is_some() {
        a.ny
    } else {
        a.ny + b.ny
    };
    // New input k drives the stacked inputs drives[k] (two of them when
    // shared); new output k is the sum of sign * stacked output over sums[k].
    // Both are selections, so the new matrices are gathered, not multiplied.
    let mut drives: Vec<Vec<usize>> = Vec::with_capacity(nu_ext + pass_in.len());
    let mut inputs = Vec::with_capacity(nu_ext + pass_in.len());
    for i in 0..a.nu {
        drives.push(vec![s.input(0, i)]);
        inputs.push(sys.inputs[s.input(0, i)].clone());
    }
    for i in 0..b.nu {
        if shared_inputs {
            drives[i].push(s.input(1, i));
        } else {
            drives.push(vec![s.input(1, i)]);
            inputs.push(sys.inputs[s.input(1, i)].clone());
        }
    }
    for &p in &pass_in {
        drives.push(vec![p]);
        inputs.push(sys.inputs[p].clone());
    }
    let mut sums: Vec<Vec<(usize, f64)>> = Vec::with_capacity(ny_ext + pass_out.len());
    let mut outputs = Vec::with_capacity(ny_ext + pass_out.len());
    for i in 0..a.ny {
        sums.push(vec![(s.output(0, i), 1.0)]);
        outputs.push(sys.outputs[s.output(0, i)].clone());
    }
    for i in 0..b.ny {
        match summed_outputs {
            Some(sign) => sums[i].push((s.output(1, i), sign)),
            None => {
                sums.push(vec![(s.output(1, i), 1.0)]);
                outputs.push(sys.outputs[s.output(1, i)].clone());
            }
        }
    }
    for &p in &pass_out {
        sums.push(vec![(p, 1.0)]);
        outputs.push(sys.outputs[p].clone());
    }
    // A shared input or a summed output keeps its unit when both operands
    // agree on it; otherwise it is unknown.
    let agreed = |units: &[Unit], picks: &mut dyn Iterator<Item = usize>| {
        let mut picks = picks.map(|p| units[p]);
        let first = picks.next().unwrap_or_default();
        if picks.all(|u| u == first) {
            first
        } else {
            Unit::Unknown
        }
    };
    let input_units: Vec<Unit> = drives
        .iter()
        .map(|d| agreed(&sys.input_units, &mut d.iter().copied()))
        .collect();
    let output_units: Vec<Unit> = sums
        .iter()
        .map(|s| agreed(&sys.output_units, &mut s.iter().map(|&(q, _)| q)))
        .collect();
    // Gathered column by column (contiguous), the sums in the order of
    // `drives` and `sums`: a closure per entry with two index lookups was
    // the cost of appending a large model.
    let driven = |m: &DMatrix<f64>| -> DMatrix<f64> {
        let mut out = DMatrix::zeros(m.nrows(), drives.len());
        for (k, picks) in drives.iter().enumerate() {
            let mut col = out.column_mut(k);
            for &p in picks {
                col += m.column(p);
            }
        }
        out
    };
    let summed = |m: &DMatrix<f64>| -> DMatrix<f64> {
        let mut out = DMatrix::zeros(sums.len(), m.ncols());
        for j in 0..m.ncols() {
            let (from, mut to) = (m.column(j), out.column_mut(j));
            for (r, terms) in sums.iter().enumerate() {
                to[r] = terms.iter().map(|&(q, g)| g * from[q]).sum::<f64>();
            }
        }
        out
    };
    Ok(StateSpace::from_parts(
        sys.a.clone(),
        driven(&sys.b),
        summed(&sys.c),
        summed(&driven(&sys.d)),
        inputs,
        outputs,
    )
    .states_named(sys.states.clone())
    .units_set(input_units, output_units))
}

/// `first` then `second`: the external outputs of `first` drive the external inputs of `second`.
pub(crate) fn series(first: Split, second: Split) -> Result<StateSpace> {
    const CTX: &str = "series connection";
    same_count(
        CTX,
        "outputs of the first model vs inputs of the second",
        first.ny,
        second.nu,
    )?;
    // The connection y1 -> u2 closes no loop (the second model does not
    // feed the first), so the result is written block by block: with F
    // the first, S the second, `y1 = C1y x1 + D1y [u1; w1]` drives S:
    //   A = [[A1, 0], [B2u C1y, A2]],  B = [[B1, 0], [B2u D1y, B2w]],
    //   C = [[D2yu C1y, C2y], [C1z, 0], [D2zu C1y, C2z]],
    //   D = [[D2yu D1y, D2yw], [D1z, 0], [D2zu D1y, D2zw]]
    // (rows [y2; z1; z2], columns [u1; w1; w2]). Only the rows of y1 enter
    // a product: the cost is the copy of F and O(size(S) ny1 size(F)),
    // not products over the whole stacked model, which made the series of
    // a large assembled body with a small rotation its dominant cost.
    let (f, g) = (first.sys, second.sys);
    let (n1, n2) = (f.nx(), g.nx());
    let (ni1, p2) = (f.nu(), g.nu() - second.nu);
    let (q, r1) = (first.ny, f.ny() - first.ny);
    let (l, no2) = (second.ny, g.ny());
    let (nx, ni, no) = (n1 + n2, ni1 + p2, l + r1 + (no2 - l));
    let c1y = f.c.rows(0, q);
    let d1y = f.d.rows(0, q);
    let b2u = g.b.columns(0, q);
    let d2u = g.d.columns(0, q);
    let mut a = DMatrix::zeros(nx, nx);
    a.view_mut((0, 0), (n1, n1)).copy_from(&f.a);
    a.view_mut((n1, 0), (n2, n1)).copy_from(&(b2u * c1y));
    a.view_mut((n1, n1), (n2, n2)).copy_from(&g.a);
    let mut b = DMatrix::zeros(nx, ni);
    b.view_mut((0, 0), (n1, ni1)).copy_from(&f.b);
    b.view_mut((n1, 0), (n2, ni1)).copy_from(&(b2u * d1y));
    b.view_mut((n1, ni1), (n2, p2))
        .copy_from(&g.b.columns(second.nu, p2));
    // S's output rows [y2; z2] from y1: D2u [C1y, D1y].
    let (s_c, s_d) = (d2u * c1y, d2u * d1y);
    let mut c = DMatrix::zeros(no, nx);
    let mut d = DMatrix::zeros(no, ni);
    // Result row of S's output k: k for y2, r1 + k for z2 (after z1).
    let row_of = |k: usize| if k < l { k } else { r1 + k };
    for k in 0..no2 {
        let i = row_of(k);
        c.view_mut((i, 0), (1, n1)).copy_from(&s_c.row(k));
        c.view_mut((i, n1), (1, n2)).copy_from(&g.c.row(k));
        d.view_mut((i, 0), (1, ni1)).copy_from(&s_d.row(k));
        d.view_mut((i, ni1), (1, p2))
            .copy_from(&g.d.view((k, second.nu), (1, p2)));
    }
    c.view_mut((l, 0), (r1, n1)).copy_from(&f.c.rows(q, r1));
    d.view_mut((l, 0), (r1, ni1)).copy_from(&f.d.rows(q, r1));
    let pass2 = second.nu..g.nu();
    let out_order: Vec<usize> = (0..l).chain(no2..no2 + r1).chain(l..no2).collect();
    // Output k of the list above: k < no2 is S's output k, else F's output q + k - no2.
    let output_name = |k: usize| {
        if k < no2 {
            (g.outputs[k].clone(), g.output_units[k])
        } else {
            (f.outputs[q + k - no2].clone(), f.output_units[q + k - no2])
        }
    };
    let (outputs, output_units): (Vec<String>, Vec<Unit>) =
        out_order.iter().map(|&k| output_name(k)).unzip();
    let inputs = f
        .inputs
        .iter()
        .chain(&g.inputs[pass2.clone()])
        .cloned()
        .collect();
    let input_units = f
        .input_units
        .iter()
        .chain(&g.input_units[pass2])
        .copied()
        .collect();
    Ok(StateSpace::from_parts(a, b, c, d, inputs, outputs)
        .states_named(f.states.iter().chain(&g.states).cloned().collect())
        .units_set(input_units, output_units))
}

/// The series connection as a loop closure on the stacked models (the
/// general path of the other interconnections): the reference of
/// [`series`] in the tests.
#[cfg(test)]
pub(crate) fn series_by_closure(first: Split, second: Split) -> Result<StateSpace> {
    const CTX: &str = "series connection";
    let s = Stack::new(&[first, second]);
    let conns: Vec<Connection> = (0..first.ny)
        .map(|i| Connection {
            input: s.input(1, i),
            output: s.output(0, i),
            gain: 1.0,
        })
        .collect();
    let (inputs, outputs) = (s.inputs_of(0), s.outputs_of(1));
    s.finish(CTX, &conns, inputs, outputs)
}

/// Feedback of `plant` by `controller`: `u = r + sign * H y`, outputs `y`.
pub(crate) fn feedback(plant: Split, controller: Split, sign: FeedbackSign) -> Result<StateSpace> {
    const CTX: &str = "feedback connection";
    same_count(
        CTX,
        "plant outputs vs controller inputs",
        plant.ny,
        controller.nu,
    )?;
    same_count(
        CTX,
        "controller outputs vs plant inputs",
        controller.ny,
        plant.nu,
    )?;
    let s = Stack::new(&[plant, controller]);
    let mut conns = Vec::with_capacity(plant.nu + plant.ny);
    for i in 0..plant.nu {
        conns.push(Connection {
            input: s.input(0, i),
            output: s.output(1, i),
            gain: sign.gain(),
        });
    }
    for i in 0..plant.ny {
        conns.push(Connection {
            input: s.input(1, i),
            output: s.output(0, i),
            gain: 1.0,
        });
    }
    let (inputs, outputs) = (s.inputs_of(0), s.outputs_of(0));
    s.finish(CTX, &conns, inputs, outputs)
}

/// Redheffer star product (MATLAB `lft(upper, lower, nu, ny)`): the last
/// `n_down` external outputs of `upper` drive the first `n_down` external
/// inputs of `lower`, and the first `n_up` external outputs of `lower` drive
/// the last `n_up` external inputs of `upper`. The remaining external inputs
/// (upper's, then lower's) and outputs (upper's, then lower's) are kept.
pub(crate) fn star(upper: Split, lower: Split, n_down: usize, n_up: usize) -> Result<StateSpace> {
    const CTX: &str = "star product";
    if n_down > upper.ny || n_down > lower.nu || n_up > upper.nu || n_up > lower.ny {
        return Err(Error::dimension(
            CTX,
            format!(
                "{n_down} downward and {n_up} upward connections between an upper model with {} inputs/{} outputs and a lower one with {} inputs/{} outputs",
                upper.nu, upper.ny, lower.nu, lower.ny
            ),
        ));
    }
    let s = Stack::new(&[upper, lower]);
    let mut conns = Vec::new();
    for k in 0..n_down {
        conns.push(Connection {
            input: s.input(1, k),
            output: s.output(0, upper.ny - n_down + k),
            gain: 1.0,
        });
    }
    for k in 0..n_up {
        conns.push(Connection {
            input: s.input(0, upper.nu - n_up + k),
            output: s.output(1, k),
            gain: 1.0,
        });
    }
    let inputs = (0..upper.nu - n_up)
        .map(|i| s.input(0, i))
        .chain((n_down..lower.nu).map(|i| s.input(1, i)))
        .collect();
    let outputs = (0..upper.ny - n_down)
        .map(|i| s.output(0, i))
        .chain((n_up..lower.ny).map(|i| s.output(1, i)))
        .collect();
    s.finish(CTX, &conns, inputs, outputs)
}

/// Scales the external outputs of a split model by `factor`.
pub(crate) fn scale_outputs(sys: &StateSpace, ny: usize, factor: f64) -> StateSpace {
    let mut out = sys.clone();
    out.c.rows_mut(0, ny).scale_mut(factor);
    out.d.rows_mut(0, ny).scale_mut(factor);
    out
}

impl StateSpace {
    /// Block-diagonal append: inputs `[u_self; u_other]`, outputs `[y_self; y_other]`.
    pub fn append(&self, other: &StateSpace) -> Result<StateSpace> {
        combine(Split::all(self), Split::all(other), false, None)
    }

    /// Vertical concatenation `[G_self; G_other]` (shared inputs, outputs stacked).
    pub fn stack_outputs(&self, other: &StateSpace) -> Result<StateSpace> {
        combine(Split::all(self), Split::all(other), true, None)
    }

    /// Horizontal concatenation `[G_self, G_other]` (inputs stacked, outputs summed).
    pub fn stack_inputs(&self, other: &StateSpace) -> Result<StateSpace> {
        combine(Split::all(self), Split::all(other), false, Some(1.0))
    }

    /// Series connection `self` then `next`: `y = G_next G_self u`.
    pub fn series(&self, next: &StateSpace) -> Result<StateSpace> {
        series(Split::all(self), Split::all(next))
    }

    /// Parallel connection `y = (G_self + G_other) u`.
    pub fn parallel(&self, other: &StateSpace) -> Result<StateSpace> {
        combine(Split::all(self), Split::all(other), true, Some(1.0))
    }

    /// Closed loop `u = r + sign * H y` with `H = controller`; inputs `r`, outputs `y`.
    pub fn feedback(&self, controller: &StateSpace, sign: FeedbackSign) -> Result<StateSpace> {
        feedback(Split::all(self), Split::all(controller), sign)
    }

    /// Star product with `lower`: the last `n_down` outputs of `self` drive
    /// the first `n_down` inputs of `lower`, the first `n_up` outputs of
    /// `lower` the last `n_up` inputs of `self` (MATLAB
    /// `lft(self, lower, n_up, n_down)`: MATLAB counts the upward signals
    /// first).
    ///
    /// Errors if the connections leave no input or no output.
    pub fn star(&self, lower: &StateSpace, n_down: usize, n_up: usize) -> Result<StateSpace> {
        let sys = star(Split::all(self), Split::all(lower), n_down, n_up)?;
        if sys.nu() == 0 || sys.ny() == 0 {
            return Err(Error::Empty {
                context: "star product".into(),
                detail: format!(
                    "{n_down} downward and {n_up} upward connections leave {} inputs and {} outputs (at least one of each is needed)",
                    sys.nu(),
                    sys.ny()
                ),
            });
        }
        Ok(sys)
    }

    /// The model with every output multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Result<StateSpace> {
        if !factor.is_finite() {
            return Err(Error::numerical(
                "scaling a model",
                format!("factor {factor} is not finite"),
            ));
        }
        Ok(scale_outputs(self, self.ny(), factor))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_order(pole: f64, gain: f64) -> StateSpace {
        StateSpace::new(
            DMatrix::from_element(1, 1, -pole),
            DMatrix::from_element(1, 1, gain),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap()
    }

    #[test]
    fn unity_feedback_of_integrator_has_closed_form_pole() {
        // G = k/s, u = r - y: closed loop k/(s + k).
        let g = StateSpace::new(
            DMatrix::zeros(1, 1),
            DMatrix::from_element(1, 1, 3.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let h = StateSpace::gain(DMatrix::from_element(1, 1, 1.0)).unwrap();
        let cl = g.feedback(&h, FeedbackSign::Negative).unwrap();
        assert!((cl.a[(0, 0)] + 3.0).abs() < 1e-15);
        let s = cl.select_unchecked(&[0], &[0]);
        assert_eq!(s.nx(), 1);
    }

    #[test]
    fn series_dimension_mismatch_is_an_error() {
        let a = first_order(1.0, 1.0)
            .append(&first_order(2.0, 1.0))
            .unwrap();
        let b = first_order(1.0, 1.0);
        let err = a.series(&b).unwrap_err();
        assert!(matches!(err, Error::Dimension { .. }), "{err}");
    }

    #[test]
    fn singular_algebraic_loop_names_channels() {
        // D = 1 with positive unity feedback: I - D K = 0.
        let g = StateSpace::gain(DMatrix::from_element(1, 1, 1.0)).unwrap();
        let err = g.feedback(&g, FeedbackSign::Positive).unwrap_err();
        match err {
            Error::Singular { channels, .. } => assert!(!channels.is_empty()),
            other => panic!("unexpected {other}"),
        }
    }

    /// A model with deterministic pseudo-random entries, named channels and
    /// states, and distinct units.
    fn patterned(nx: usize, nu: usize, ny: usize, seed: f64) -> StateSpace {
        let entry = |i: usize, j: usize, k: f64| ((i * 7 + j * 13) as f64 * 0.37 + seed * k).sin();
        let names =
            |p: &str, n: usize| (0..n).map(|i| format!("{p}{seed}.{i}")).collect::<Vec<_>>();
        let all = [
            Unit::Newton,
            Unit::NewtonMetre,
            Unit::Metre,
            Unit::Radian,
            Unit::Unknown,
        ];
        let units = |n: usize, k: usize| (0..n).map(|i| all[(i + k) % all.len()]).collect();
        StateSpace::from_parts(
            DMatrix::from_fn(nx, nx, |i, j| entry(i, j, 1.0)),
            DMatrix::from_fn(nx, nu, |i, j| entry(i, j, 2.0)),
            DMatrix::from_fn(ny, nx, |i, j| entry(i, j, 3.0)),
            DMatrix::from_fn(ny, nu, |i, j| entry(i, j, 4.0)),
            names("u", nu),
            names("y", ny),
        )
        .states_named(names("x", nx))
        .units_set(units(nu, 1), units(ny, 2))
    }

    /// The block-by-block series is the loop closure on the stacked models,
    /// pass-through channels, names and units included, to round-off.
    #[test]
    fn series_is_the_loop_closure_of_the_stacked_models() {
        for (n1, n2, m1, p1, q, r1, p2, l, r2) in [
            (3, 2, 2, 1, 3, 2, 1, 2, 2),
            (0, 0, 1, 0, 2, 0, 0, 1, 0),
            (4, 0, 1, 3, 1, 2, 2, 3, 1),
        ] {
            let f = patterned(n1, m1 + p1, q + r1, 1.0);
            let g = patterned(n2, q + p2, l + r2, 2.0);
            let (sf, sg) = (
                Split {
                    sys: &f,
                    nu: m1,
                    ny: q,
                },
                Split {
                    sys: &g,
                    nu: q,
                    ny: l,
                },
            );
            let new = series(sf, sg).unwrap();
            let reference = series_by_closure(sf, sg).unwrap();
            for (x, y) in [
                (&new.a, &reference.a),
                (&new.b, &reference.b),
                (&new.c, &reference.c),
                (&new.d, &reference.d),
            ] {
                assert_eq!(x.shape(), y.shape());
                assert!((x - y).amax() <= 1e-14 * (1.0 + y.amax()));
            }
            assert_eq!(new.inputs, reference.inputs);
            assert_eq!(new.outputs, reference.outputs);
            assert_eq!(new.states, reference.states);
            assert_eq!(new.input_units, reference.input_units);
            assert_eq!(new.output_units, reference.output_units);
        }
    }
}
