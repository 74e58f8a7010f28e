//! Continuous-time state-space models with named channels.

use nalgebra::DMatrix;

use crate::error::{Error, Result};
use crate::linalg::{select_cols, select_rows, submatrix};
use crate::linsys::units::{unknown, Unit};

/// A continuous-time linear model `xd = A x + B u`, `y = C x + D u`, dense
/// `f64`, with one name per input and output channel and one per state.
///
/// Units are those of the channels (SI): a wrench input in N and N m, an
/// acceleration output in m/s^2 and rad/s^2, time in seconds. Each channel
/// carries its [`Unit`] ([`input_units`](Self::input_units),
/// [`output_units`](Self::output_units)): set by the assembly, unknown for a
/// model built from bare matrices, carried by selections and
/// interconnections and swapped by [`invio`](Self::invio).
///
/// State names say what each state is (`sa1.eta1`, `sadm1.theta_dot`, ...,
/// MODEL_FORMAT.md "Names"). They default to `x1..xn`; interconnections
/// carry them along in the order the states are stacked, and changes of
/// state coordinates that mix states (minimal realisation, balanced
/// truncation, any similarity transform) name the new states `x1..xn`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    pub(crate) a: DMatrix<f64>,
    pub(crate) b: DMatrix<f64>,
    pub(crate) c: DMatrix<f64>,
    pub(crate) d: DMatrix<f64>,
    pub(crate) inputs: Vec<String>,
    pub(crate) outputs: Vec<String>,
    /// One name per state, in the order of the rows of `A`.
    pub(crate) states: Vec<String>,
    /// One unit per input channel.
    pub(crate) input_units: Vec<Unit>,
    /// One unit per output channel.
    pub(crate) output_units: Vec<Unit>,
}

/// Default state names `x1..xn`: the states of a model built from bare
/// matrices, or the coordinates after a transformation that mixes states.
pub(crate) fn default_state_names(n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("x{i}")).collect()
}

/// `1 state`, `2 states`.
fn count(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// Default channel names `prefix(1)..prefix(n)`.
pub(crate) fn default_names(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{prefix}({i})")).collect()
}

fn check_finite(context: &str, matrix: &'static str, m: &DMatrix<f64>) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(Error::NonFinite {
                    context: context.to_string(),
                    matrix,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

impl StateSpace {
    /// A model from its four matrices, with channels named `u(1)..` and
    /// `y(1)..` and states `x1..`.
    ///
    /// Errors if the sizes disagree, an entry is not finite, or the model has
    /// no input or no output.
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> Result<Self> {
        let (nu, ny) = (b.ncols().max(d.ncols()), c.nrows().max(d.nrows()));
        Self::with_names(a, b, c, d, default_names("u", nu), default_names("y", ny))
    }

    /// A model from its four matrices and channel names (states `x1..`).
    pub fn with_names(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        inputs: Vec<String>,
        outputs: Vec<String>,
    ) -> Result<Self> {
        const CTX: &str = "state-space model";
        let n = a.nrows();
        let (nu, ny) = (inputs.len(), outputs.len());
        if a.ncols() != n {
            return Err(Error::dimension(
                CTX,
                format!("A is {}x{}, not square", n, a.ncols()),
            ));
        }
        if b.shape() != (n, nu) {
            return Err(Error::dimension(
                CTX,
                format!(
                    "B is {:?}, expected ({n}, {nu}) for {n} states and {nu} inputs",
                    b.shape()
                ),
            ));
        }
        if c.shape() != (ny, n) {
            return Err(Error::dimension(
                CTX,
                format!(
                    "C is {:?}, expected ({ny}, {n}) for {ny} outputs and {n} states",
                    c.shape()
                ),
            ));
        }
        if d.shape() != (ny, nu) {
            return Err(Error::dimension(
                CTX,
                format!("D is {:?}, expected ({ny}, {nu})", d.shape()),
            ));
        }
        if nu == 0 || ny == 0 {
            return Err(Error::Empty {
                context: CTX.into(),
                detail: format!("{nu} inputs and {ny} outputs (at least one of each is needed)"),
            });
        }
        check_finite(CTX, "A", &a)?;
        check_finite(CTX, "B", &b)?;
        check_finite(CTX, "C", &c)?;
        check_finite(CTX, "D", &d)?;
        Ok(Self {
            states: default_state_names(n),
            a,
            b,
            c,
            d,
            input_units: unknown(nu),
            output_units: unknown(ny),
            inputs,
            outputs,
        })
    }

    /// A static gain `y = D u` (no states).
    pub fn gain(d: DMatrix<f64>) -> Result<Self> {
        let (ny, nu) = d.shape();
        Self::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, nu),
            DMatrix::zeros(ny, 0),
            d,
        )
    }

    /// Built by kernel operations whose results are consistent by
    /// construction; states named `x1..` (see [`states_named`](Self::states_named)).
    pub(crate) fn from_parts(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        inputs: Vec<String>,
        outputs: Vec<String>,
    ) -> Self {
        debug_assert_eq!(b.shape(), (a.nrows(), inputs.len()));
        debug_assert_eq!(c.shape(), (outputs.len(), a.nrows()));
        debug_assert_eq!(d.shape(), (outputs.len(), inputs.len()));
        Self {
            states: default_state_names(a.nrows()),
            input_units: unknown(inputs.len()),
            output_units: unknown(outputs.len()),
            a,
            b,
            c,
            d,
            inputs,
            outputs,
        }
    }

    /// The same model with the channel units of `other` when it has as
    /// many inputs and outputs (kernel operations that keep the channels
    /// pass their operand's units on this way); unchanged otherwise.
    pub(crate) fn units_from(mut self, other: &StateSpace) -> Self {
        if other.input_units.len() == self.nu() && other.output_units.len() == self.ny() {
            self.input_units = other.input_units.clone();
            self.output_units = other.output_units.clone();
        }
        self
    }

    /// The same model with the channel units `inputs`, `outputs` (sizes
    /// debug-checked).
    pub(crate) fn units_set(mut self, inputs: Vec<Unit>, outputs: Vec<Unit>) -> Self {
        debug_assert_eq!(inputs.len(), self.nu());
        debug_assert_eq!(outputs.len(), self.ny());
        self.input_units = inputs;
        self.output_units = outputs;
        self
    }

    /// The same model with the units `inputs` (one per input channel) and
    /// `outputs` (one per output channel); errors if a count differs.
    pub fn with_units(self, inputs: Vec<Unit>, outputs: Vec<Unit>) -> Result<Self> {
        if inputs.len() != self.nu() || outputs.len() != self.ny() {
            return Err(Error::dimension(
                "channel units",
                format!(
                    "{} input and {} output units for a {}-input, {}-output model",
                    inputs.len(),
                    outputs.len(),
                    self.nu(),
                    self.ny()
                ),
            ));
        }
        Ok(self.units_set(inputs, outputs))
    }

    /// The unit of each input channel (SI; [`Unit::Unknown`] for a model
    /// built from bare matrices).
    pub fn input_units(&self) -> &[Unit] {
        &self.input_units
    }

    /// The unit of each output channel (SI; [`Unit::Unknown`] for a model
    /// built from bare matrices).
    pub fn output_units(&self) -> &[Unit] {
        &self.output_units
    }

    /// The same model with the state names `states`, one per state (kernel
    /// operations that keep the state coordinates pass their operand's
    /// names on this way).
    pub(crate) fn states_named(mut self, states: Vec<String>) -> Self {
        debug_assert_eq!(states.len(), self.nx());
        self.states = states;
        self
    }

    /// The same model with the states named `states` (one per state, in the
    /// order of the rows of `A`); errors if the count differs from the
    /// number of states.
    pub fn with_state_names(self, states: Vec<String>) -> Result<Self> {
        if states.len() != self.nx() {
            return Err(Error::dimension(
                "naming states",
                format!(
                    "{} for a model with {}",
                    count(states.len(), "state name"),
                    count(self.nx(), "state")
                ),
            ));
        }
        Ok(self.states_named(states))
    }

    /// Renames the channels (the lists must have the right lengths).
    pub fn renamed(mut self, inputs: Vec<String>, outputs: Vec<String>) -> Result<Self> {
        if inputs.len() != self.nu() || outputs.len() != self.ny() {
            return Err(Error::dimension(
                "renaming channels",
                format!(
                    "{} input and {} output names for a {}-input, {}-output model",
                    inputs.len(),
                    outputs.len(),
                    self.nu(),
                    self.ny()
                ),
            ));
        }
        self.inputs = inputs;
        self.outputs = outputs;
        Ok(self)
    }

    /// State matrix `A` (`nx x nx`, 1/s).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Input matrix `B` (`nx x nu`).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Output matrix `C` (`ny x nx`).
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Feed-through `D` (`ny x nu`).
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// Number of states.
    pub fn nx(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn nu(&self) -> usize {
        self.inputs.len()
    }
    /// Number of outputs.
    pub fn ny(&self) -> usize {
        self.outputs.len()
    }
    /// Input channel names.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// Output channel names.
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }
    /// State names, in the order of the rows of `A` (`x1..xn` unless the
    /// model was built from named blocks or renamed).
    pub fn state_names(&self) -> &[String] {
        &self.states
    }

    /// Index of the input channel called `name`.
    pub fn input_index(&self, name: &str) -> Result<usize> {
        find_channel("input", &self.inputs, name)
    }

    /// Index of the output channel called `name`.
    pub fn output_index(&self, name: &str) -> Result<usize> {
        find_channel("output", &self.outputs, name)
    }

    /// The sub-model from the inputs `inputs` to the outputs `outputs`
    /// (indices from 0, in the order given: this also reorders channels).
    pub fn select(&self, inputs: &[usize], outputs: &[usize]) -> Result<Self> {
        check_indices("input", inputs, self.nu())?;
        check_indices("output", outputs, self.ny())?;
        if inputs.is_empty() || outputs.is_empty() {
            return Err(Error::Empty {
                context: "channel selection".into(),
                detail: format!(
                    "{} inputs and {} outputs selected",
                    inputs.len(),
                    outputs.len()
                ),
            });
        }
        Ok(self.select_unchecked(inputs, outputs))
    }

    /// [`select`](Self::select) with channels given by name.
    pub fn select_named(&self, inputs: &[&str], outputs: &[&str]) -> Result<Self> {
        let i = inputs
            .iter()
            .map(|n| self.input_index(n))
            .collect::<Result<Vec<_>>>()?;
        let o = outputs
            .iter()
            .map(|n| self.output_index(n))
            .collect::<Result<Vec<_>>>()?;
        self.select(&i, &o)
    }

    /// Selection with indices known to be valid (may be empty).
    pub(crate) fn select_unchecked(&self, inputs: &[usize], outputs: &[usize]) -> Self {
        Self::from_parts(
            self.a.clone(),
            select_cols(&self.b, inputs),
            select_rows(&self.c, outputs),
            submatrix(&self.d, outputs, inputs),
            inputs.iter().map(|&i| self.inputs[i].clone()).collect(),
            outputs.iter().map(|&i| self.outputs[i].clone()).collect(),
        )
        .states_named(self.states.clone())
        .units_set(
            inputs.iter().map(|&i| self.input_units[i]).collect(),
            outputs.iter().map(|&i| self.output_units[i]).collect(),
        )
    }

    /// Change of state coordinates `x = T x_new` with `T` given and `T_inv`
    /// its inverse. The new states mix the old ones: they are named `x1..`.
    pub(crate) fn transformed(&self, t: &DMatrix<f64>, t_inv: &DMatrix<f64>) -> Self {
        Self::from_parts(
            t_inv * &self.a * t,
            t_inv * &self.b,
            &self.c * t,
            self.d.clone(),
            self.inputs.clone(),
            self.outputs.clone(),
        )
        .units_from(self)
    }

    /// The first entry of `A`, `B`, `C`, `D` (in that order, column-major)
    /// that is NaN or infinite: the matrix's name, row, column and value.
    pub(crate) fn first_non_finite(&self) -> Option<(&'static str, usize, usize, f64)> {
        [
            ("A", &self.a),
            ("B", &self.b),
            ("C", &self.c),
            ("D", &self.d),
        ]
        .into_iter()
        .find_map(|(name, m)| {
            m.iter()
                .position(|x| !x.is_finite())
                .map(|k| (name, k % m.nrows(), k / m.nrows(), m[k]))
        })
    }

    /// `self` if every entry is finite; otherwise the error for a computed
    /// model (`what`) that overflowed, naming its first non-finite entry
    /// (the data it came from were finite).
    pub(crate) fn finite_result(self, what: &str) -> Result<Self> {
        match self.first_non_finite() {
            None => Ok(self),
            Some((matrix, row, col, value)) => Err(Error::numerical(
                what,
                format!(
                    "the computed model's {matrix}[{row}][{col}] is {value}: the computation \
                     overflowed the range of f64"
                ),
            )),
        }
    }

    /// Whether every entry of `A, B, C, D` is finite.
    pub fn is_finite(&self) -> bool {
        self.first_non_finite().is_none()
    }

    /// Keeps the states `states` of the current coordinates (truncation),
    /// with their names.
    pub(crate) fn keep_states(&self, states: &[usize]) -> Self {
        Self::from_parts(
            submatrix(&self.a, states, states),
            select_rows(&self.b, states),
            select_cols(&self.c, states),
            self.d.clone(),
            self.inputs.clone(),
            self.outputs.clone(),
        )
        .states_named(states.iter().map(|&i| self.states[i].clone()).collect())
        .units_from(self)
    }
}

pub(crate) fn find_channel(side: &'static str, names: &[String], name: &str) -> Result<usize> {
    let hits: Vec<usize> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.as_str() == name)
        .map(|(i, _)| i)
        .collect();
    match hits.as_slice() {
        [i] => Ok(*i),
        [] => Err(Error::UnknownChannel {
            side,
            name: name.to_string(),
            available: names.join(", "),
            hint: crate::names::did_you_mean(name, names.iter().map(String::as_str)),
        }),
        _ => Err(Error::AmbiguousChannel {
            side,
            name: name.to_string(),
            indices: hits,
        }),
    }
}

pub(crate) fn check_indices(side: &'static str, idx: &[usize], count: usize) -> Result<()> {
    match idx.iter().find(|&&i| i >= count) {
        Some(&index) => Err(Error::ChannelIndex { side, index, count }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three states named `p`, `q`, `r`, with `A[i][j] = 10 i + j`.
    fn named() -> StateSpace {
        StateSpace::new(
            DMatrix::from_fn(3, 3, |i, j| (10 * i + j) as f64),
            DMatrix::from_fn(3, 1, |i, _| i as f64),
            DMatrix::from_fn(1, 3, |_, j| j as f64),
            DMatrix::zeros(1, 1),
        )
        .unwrap()
        .with_state_names(vec!["p".into(), "q".into(), "r".into()])
        .unwrap()
    }

    #[test]
    fn truncation_keeps_the_names_of_the_states_kept() {
        let kept = named().keep_states(&[2, 0]);
        assert_eq!(kept.state_names(), ["r", "p"]);
        // The state called r is the one whose row of A was 20, 21, 22.
        assert_eq!(kept.a()[(0, 0)], 22.0);
        assert_eq!(kept.a()[(0, 1)], 20.0);
        assert_eq!(kept.a()[(1, 0)], 2.0);
        assert_eq!(kept.b()[(0, 0)], 2.0);
        assert_eq!(kept.c()[(0, 0)], 2.0);
    }

    #[test]
    fn a_change_of_coordinates_renames_the_states() {
        let sys = named();
        let mut t = DMatrix::identity(3, 3);
        t[(0, 1)] = 1.0;
        let t_inv = t.clone().try_inverse().unwrap();
        let moved = sys.transformed(&t, &t_inv);
        assert_eq!(moved.state_names(), ["x1", "x2", "x3"]);
        let kept = sys.select_unchecked(&[0], &[0]);
        assert_eq!(kept.state_names(), ["p", "q", "r"]);
    }
}
