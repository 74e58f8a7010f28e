//! The LFT model type and its interconnections.
//!
//! An [`Lft`] is the upper LFT of BLOCKS.md section 2,
//! `[xd; y; z] = [[A, B1, B2], [C1, D11, D12], [C2, D21, D22]] [x; u; w]`,
//! `w = Delta z`, `Delta = diag(delta_1 I_r1, ..., delta_k I_rk)` with
//! normalised `delta_i in [-1, 1]`. It is stored as one state-space model
//! with inputs `[u; w]` and outputs `[y; z]`; interconnections act on the
//! external channels `u`, `y` and pass `w`, `z` through, then the
//! occurrences of each parameter are gathered into one repeated block.

use nalgebra::DMatrix;

use super::param::Parameter;
use crate::error::{Error, Result};
use crate::linalg::{checked_inverse, submatrix, svd};
use crate::linsys::interconnect::{self, Split};
use crate::linsys::state_space::{default_names, find_channel};
use crate::linsys::{FeedbackSign, StateSpace, Unit};

/// One repeated scalar block `delta I_r` of the Delta structure.
#[derive(Debug, Clone, PartialEq)]
pub struct DeltaBlock {
    /// The parameter whose normalised value is `delta`.
    pub parameter: Parameter,
    /// Number of occurrences `r` (size of the block).
    pub occurrences: usize,
}

/// A linear model that depends rationally on parameters, in LFT form.
#[derive(Debug, Clone)]
pub struct Lft {
    /// Inputs `[u; w]`, outputs `[y; z]`.
    pub(crate) sys: StateSpace,
    pub(crate) nu: usize,
    pub(crate) ny: usize,
    pub(crate) blocks: Vec<DeltaBlock>,
    /// The feed-through of the external channels at the nominal parameter
    /// values (`ny x nu`), when known. An interconnection of LFTs closes
    /// the same static loops on their nominal feed-throughs, so this is
    /// carried along at the cost of the external channels only; it decides
    /// the well-posedness of each new loop on that loop alone (see
    /// [`Lft::interconnected`]). `None`: not known (computed on demand for
    /// a small Delta, else the full check is made).
    pub(crate) nominal_d: Option<DMatrix<f64>>,
}

/// Two LFTs are equal when their data are; the cached nominal feed-through
/// is a function of them.
impl PartialEq for Lft {
    fn eq(&self, other: &Lft) -> bool {
        self.sys == other.sys
            && self.nu == other.nu
            && self.ny == other.ny
            && self.blocks == other.blocks
    }
}

/// Delta size up to which a missing nominal feed-through is computed on
/// demand (one evaluation, `O(nw^3)`, cheap at this size).
const SMALL_DELTA: usize = 64;

impl From<StateSpace> for Lft {
    fn from(sys: StateSpace) -> Self {
        Lft {
            nu: sys.nu(),
            ny: sys.ny(),
            nominal_d: Some(sys.d.clone()),
            sys,
            blocks: Vec::new(),
        }
    }
}

impl Lft {
    /// A constant matrix (no states, no parameters); the gain from `u` to `y`.
    pub fn constant(m: DMatrix<f64>) -> Result<Lft> {
        Ok(StateSpace::gain(m)?.into())
    }

    /// A scalar constant.
    pub fn scalar(value: f64) -> Result<Lft> {
        Self::constant(DMatrix::from_element(1, 1, value))
    }

    /// The LFT variable of a parameter as a 1x1 static LFT with one
    /// occurrence: the parameter itself, or `sigma = tan(theta / 4)` for an
    /// angle. `v = center + half_width * delta`.
    pub fn parameter(p: &Parameter) -> Lft {
        let d = DMatrix::from_row_slice(2, 2, &[p.center(), p.half_width(), 1.0, 0.0]);
        let sys = StateSpace::from_parts(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 2),
            DMatrix::zeros(2, 0),
            d,
            vec!["u(1)".into(), String::new()],
            vec!["y(1)".into(), String::new()],
        );
        Lft {
            sys,
            nu: 1,
            ny: 1,
            blocks: vec![DeltaBlock {
                parameter: p.clone(),
                occurrences: 1,
            }],
            nominal_d: Some(DMatrix::from_element(
                1,
                1,
                p.center() + p.half_width() * p.nominal_delta(),
            )),
        }
        .renamed_delta()
    }

    /// An LFT from its augmented model (inputs `[u; w]`, outputs `[y; z]`,
    /// the last `w`, `z` channels grouped as `blocks` in order) and the
    /// external channel counts; blocks of the same parameter are gathered.
    pub fn from_augmented(
        sys: StateSpace,
        nu: usize,
        ny: usize,
        blocks: Vec<DeltaBlock>,
    ) -> Result<Lft> {
        let nw: usize = blocks.iter().map(|b| b.occurrences).sum();
        if sys.nu() != nu + nw || sys.ny() != ny + nw {
            return Err(Error::dimension(
                "LFT from an augmented model",
                format!(
                    "{} inputs and {} outputs, expected {nu} + {nw} and {ny} + {nw}",
                    sys.nu(),
                    sys.ny()
                ),
            ));
        }
        if nu == 0 || ny == 0 {
            return Err(Error::Empty {
                context: "LFT from an augmented model".into(),
                detail: format!("{nu} external inputs and {ny} external outputs"),
            });
        }
        let lft = Lft {
            sys,
            nu,
            ny,
            blocks,
            nominal_d: None,
        }
        .regrouped()?;
        lft.check_well_posed("LFT from an augmented model")?;
        Ok(lft)
    }

    /// [`from_augmented`](Self::from_augmented) for a model whose `D22`,
    /// with the occurrences in the order of `blocks` before they are
    /// gathered, is block lower-triangular, each diagonal block the `D22`
    /// of a well-posed sub-model (a network of sub-models where each one's
    /// `z` depends only on the `w` of those before it and on its own).
    /// `I - D22 Delta` is then block triangular with invertible diagonal
    /// blocks, hence invertible: the check of `from_augmented` (an
    /// inversion of size the total occurrence count) is not needed.
    /// Sizes must agree (debug-checked).
    pub(crate) fn from_triangular_network(
        sys: StateSpace,
        nu: usize,
        ny: usize,
        blocks: Vec<DeltaBlock>,
    ) -> Result<Lft> {
        debug_assert_eq!(
            sys.nu(),
            nu + blocks.iter().map(|b| b.occurrences).sum::<usize>()
        );
        debug_assert_eq!(
            sys.ny(),
            ny + blocks.iter().map(|b| b.occurrences).sum::<usize>()
        );
        Lft {
            sys,
            nu,
            ny,
            blocks,
            nominal_d: None,
        }
        .regrouped()
    }

    /// The dynamic model whose matrix `[A, B; C, D]` is the static LFT
    /// `abcd` (rows `[xd; y]`, columns `[x; u]`, the first `nx` of each for
    /// the states): `nx` integrators close the loop from `xd` to `x`. The
    /// states are named `x1..`; [`with_state_names`](Self::with_state_names)
    /// names them.
    pub fn with_states(abcd: &Lft, nx: usize) -> Result<Lft> {
        if abcd.nx() != 0 || nx >= abcd.nu || nx >= abcd.ny {
            return Err(Error::dimension(
                "LFT state-space from matrices",
                format!("need a static matrix LFT with more than {nx} rows and columns; got {}x{} with {} states", abcd.ny, abcd.nu, abcd.nx()),
            ));
        }
        if nx == 0 {
            return Ok(abcd.clone());
        }
        // Closing `nx` integrators (D = 0) from `xd` to `x` is the loop
        // [[I, 0], [-D_xd,x, I]]: unit block-triangular, its inverse exact.
        // So the closed model is a partition of the static matrix, read off
        // without an inversion (a general loop closure would judge the
        // loop by its condition number, about ||A||^2: 1e16 for a mode at
        // 1e4 rad/s, and refuse a model that has no loop problem at all).
        let m = abcd.sys.d();
        let (rows, cols) = (m.nrows(), m.ncols());
        let (x, rest_in): (Vec<usize>, Vec<usize>) = ((0..nx).collect(), (nx..cols).collect());
        let rest_out: Vec<usize> = (nx..rows).collect();
        let sys = StateSpace::from_parts(
            submatrix(m, &x, &x),
            submatrix(m, &x, &rest_in),
            submatrix(m, &rest_out, &x),
            submatrix(m, &rest_out, &rest_in),
            rest_in
                .iter()
                .map(|&i| abcd.sys.inputs[i].clone())
                .collect(),
            rest_out
                .iter()
                .map(|&i| abcd.sys.outputs[i].clone())
                .collect(),
        )
        .units_set(
            rest_in.iter().map(|&i| abcd.sys.input_units[i]).collect(),
            rest_out.iter().map(|&i| abcd.sys.output_units[i]).collect(),
        );
        // The integrators leave the feed-through of the other channels as
        // it is: the nominal one is a partition of the static one.
        let nominal_d = abcd.nominal_gain().map(|d| {
            let (r, c): (Vec<usize>, Vec<usize>) =
                ((nx..abcd.ny).collect(), (nx..abcd.nu).collect());
            submatrix(&d, &r, &c)
        });
        Lft {
            sys,
            nu: abcd.nu - nx,
            ny: abcd.ny - nx,
            blocks: abcd.blocks.clone(),
            nominal_d,
        }
        .regrouped()
    }

    /// Number of states.
    pub fn nx(&self) -> usize {
        self.sys.nx()
    }
    /// Number of external inputs.
    pub fn nu(&self) -> usize {
        self.nu
    }
    /// Number of external outputs.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Size of the Delta block (total occurrences).
    pub fn delta_size(&self) -> usize {
        self.blocks.iter().map(|b| b.occurrences).sum()
    }
    /// External input names.
    pub fn inputs(&self) -> &[String] {
        &self.sys.inputs[..self.nu]
    }
    /// External output names.
    pub fn outputs(&self) -> &[String] {
        &self.sys.outputs[..self.ny]
    }
    /// External input units (see [`StateSpace::input_units`]).
    pub fn input_units(&self) -> &[Unit] {
        &self.sys.input_units[..self.nu]
    }
    /// External output units (see [`StateSpace::output_units`]).
    pub fn output_units(&self) -> &[Unit] {
        &self.sys.output_units[..self.ny]
    }

    /// The same model with the external channel units `inputs` (one per
    /// external input) and `outputs` (one per external output); errors if a
    /// count differs. The uncertainty channels stay unknown.
    pub fn with_units(mut self, inputs: Vec<Unit>, outputs: Vec<Unit>) -> Result<Lft> {
        if inputs.len() != self.nu || outputs.len() != self.ny {
            return Err(Error::dimension(
                "LFT channel units",
                format!(
                    "{} input and {} output units for {} inputs and {} outputs",
                    inputs.len(),
                    outputs.len(),
                    self.nu,
                    self.ny
                ),
            ));
        }
        self.sys.input_units.splice(..self.nu, inputs);
        self.sys.output_units.splice(..self.ny, outputs);
        Ok(self)
    }

    /// State names, in the order of the states (see
    /// [`StateSpace::state_names`]); evaluation and substitution keep them.
    pub fn state_names(&self) -> &[String] {
        self.sys.state_names()
    }

    /// The same model with the states named `states` (one per state);
    /// errors if the count differs from the number of states.
    pub fn with_state_names(mut self, states: Vec<String>) -> Result<Lft> {
        self.sys = self.sys.with_state_names(states)?;
        Ok(self)
    }

    /// Prefixes `owner.` to every state name that is not yet qualified
    /// (that has no `.`): blocks name their states locally (`eta1`,
    /// `theta_dot`), and the model that places a block qualifies them with
    /// the name of the body, joint or closure the block stands for, once.
    /// Names already qualified by an earlier placement are left alone.
    pub fn qualified_states(mut self, owner: &str) -> Lft {
        for name in &mut self.sys.states {
            if !name.contains('.') {
                *name = format!("{owner}.{name}");
            }
        }
        self
    }
    /// The repeated blocks, one per parameter, in order.
    pub fn blocks(&self) -> &[DeltaBlock] {
        &self.blocks
    }
    /// Occurrences per parameter: `(name, r)`.
    pub fn occurrences(&self) -> Vec<(String, usize)> {
        self.blocks
            .iter()
            .map(|b| (b.parameter.name().to_string(), b.occurrences))
            .collect()
    }
    /// The parameters, in block order.
    pub fn parameters(&self) -> Vec<&Parameter> {
        self.blocks.iter().map(|b| &b.parameter).collect()
    }
    /// The augmented model: inputs `[u; w]`, outputs `[y; z]`.
    pub fn augmented(&self) -> &StateSpace {
        &self.sys
    }
    /// The constant matrix `M = [[A, B], [C, D]]` of the augmented model,
    /// rows `[xd; y; z]`, columns `[x; u; w]`.
    pub fn m(&self) -> DMatrix<f64> {
        let (n, ni, no) = (self.nx(), self.sys.nu(), self.sys.ny());
        let mut m = DMatrix::zeros(n + no, n + ni);
        m.view_mut((0, 0), (n, n)).copy_from(&self.sys.a);
        m.view_mut((0, n), (n, ni)).copy_from(&self.sys.b);
        m.view_mut((n, 0), (no, n)).copy_from(&self.sys.c);
        m.view_mut((n, n), (no, ni)).copy_from(&self.sys.d);
        m
    }

    /// Renames the external channels.
    pub fn renamed(mut self, inputs: Vec<String>, outputs: Vec<String>) -> Result<Lft> {
        if inputs.len() != self.nu || outputs.len() != self.ny {
            return Err(Error::dimension(
                "renaming LFT channels",
                format!(
                    "{} input and {} output names for {} inputs and {} outputs",
                    inputs.len(),
                    outputs.len(),
                    self.nu,
                    self.ny
                ),
            ));
        }
        self.sys.inputs.splice(..self.nu, inputs);
        self.sys.outputs.splice(..self.ny, outputs);
        Ok(self)
    }

    /// Index of the external input called `name`.
    pub fn input_index(&self, name: &str) -> Result<usize> {
        find_channel("input", self.inputs(), name)
    }
    /// Index of the external output called `name`.
    pub fn output_index(&self, name: &str) -> Result<usize> {
        find_channel("output", self.outputs(), name)
    }

    fn split(&self) -> Split<'_> {
        Split {
            sys: &self.sys,
            nu: self.nu,
            ny: self.ny,
        }
    }

    /// The interconnection `op` of `self` and `other` (pass channels
    /// `[w_self; w_other]`), with `nu`, `ny` external channels; `closes_loop`
    /// when it closes an algebraic loop between them. The blocks are
    /// gathered and the nominal feed-through is the same interconnection of
    /// the operands' nominal feed-throughs.
    ///
    /// Well-posedness at the nominal: with `L` the new loop between the
    /// external channels and `D_L(Delta)` the operands' feed-through on it,
    /// `det(I - D22' Delta) det(I - D_L(0) K) = det(I - D22 Delta)
    /// det(I - D_L(Delta) K)` (Schur complements of the loop over `[z; y_L]`
    /// taken both ways). The operands are well posed (`det(I - D22 Delta)
    /// != 0`) and `op` has inverted the loop at `Delta = 0`, so the result
    /// is well posed exactly when the loop on the nominal feed-throughs is
    /// invertible: the static `op` on them decides it, at the size of the
    /// loop, not of the accumulated Delta. Only when a nominal is unknown,
    /// or that small loop fails, is the whole `I - D22 Delta` checked (the
    /// error then names the parameters).
    pub(crate) fn interconnected(
        &self,
        other: &Lft,
        nu: usize,
        ny: usize,
        closes_loop: bool,
        op: impl Fn(Split, Split) -> Result<StateSpace>,
    ) -> Result<Lft> {
        let sys = op(self.split(), other.split())?;
        let nominal_d = match (self.nominal_gain(), other.nominal_gain()) {
            (Some(a), Some(b)) => {
                let (a, b) = (gain(a), gain(b));
                op(Split::all(&a), Split::all(&b)).ok().map(|s| s.d)
            }
            _ => None,
        };
        let blocks = self.blocks.iter().chain(&other.blocks).cloned().collect();
        let lft = Lft {
            sys,
            nu,
            ny,
            blocks,
            nominal_d,
        };
        // The operands' uncertainty channels pass through with their names
        // (`p#1..` per block, in block order): they are renamed only when
        // blocks of one parameter are gathered.
        let lft = lft.gathered()?;
        if closes_loop && lft.nominal_d.is_none() {
            lft.check_well_posed("interconnection")?;
        }
        Ok(lft)
    }

    /// Block-diagonal append: inputs `[u_self; u_other]`, outputs `[y_self; y_other]`.
    pub fn append(&self, other: &Lft) -> Result<Lft> {
        self.interconnected(
            other,
            self.nu + other.nu,
            self.ny + other.ny,
            false,
            |a, b| interconnect::combine(a, b, false, None),
        )
    }

    /// `self` then `others` appended in order (block diagonal, inputs and
    /// outputs stacked), as pairs of halves: `O(s^2 log n)` for a total
    /// size `s`, where appending one after the other costs `O(s^2 n)`.
    pub fn append_all(&self, others: &[Lft]) -> Result<Lft> {
        let models: Vec<&Lft> = std::iter::once(self).chain(others).collect();
        append_halves(&models)
    }

    /// Vertical concatenation `[self; other]` (shared inputs).
    pub fn stack_outputs(&self, other: &Lft) -> Result<Lft> {
        self.interconnected(other, self.nu, self.ny + other.ny, false, |a, b| {
            interconnect::combine(a, b, true, None)
        })
    }

    /// Horizontal concatenation `[self, other]` (outputs summed).
    pub fn stack_inputs(&self, other: &Lft) -> Result<Lft> {
        self.interconnected(other, self.nu + other.nu, self.ny, false, |a, b| {
            interconnect::combine(a, b, false, Some(1.0))
        })
    }

    /// Series connection `self` then `next`.
    pub fn series(&self, next: &Lft) -> Result<Lft> {
        self.interconnected(next, self.nu, next.ny, false, interconnect::series)
    }

    /// Parallel connection (sum of the outputs).
    pub fn parallel(&self, other: &Lft) -> Result<Lft> {
        self.interconnected(other, self.nu, self.ny, false, |a, b| {
            interconnect::combine(a, b, true, Some(1.0))
        })
    }

    /// Difference `self - other` (shared inputs).
    pub fn difference(&self, other: &Lft) -> Result<Lft> {
        self.interconnected(other, self.nu, self.ny, false, |a, b| {
            interconnect::combine(a, b, true, Some(-1.0))
        })
    }

    /// Closed loop `u = r + sign * H y`, `H = controller`.
    pub fn feedback(&self, controller: &Lft, sign: FeedbackSign) -> Result<Lft> {
        self.interconnected(controller, self.nu, self.ny, true, |a, b| {
            interconnect::feedback(a, b, sign)
        })
    }

    /// Star product with `lower` (MATLAB `lft(self, lower, n_down, n_up)`).
    pub fn star(&self, lower: &Lft, n_down: usize, n_up: usize) -> Result<Lft> {
        // Sizes are checked by the star product itself; saturating here
        // only keeps the arithmetic from wrapping before it says so.
        let nu = (self.nu + lower.nu).saturating_sub(n_up + n_down);
        let ny = (self.ny + lower.ny).saturating_sub(n_down + n_up);
        self.interconnected(lower, nu, ny, true, |a, b| {
            interconnect::star(a, b, n_down, n_up)
        })
    }

    /// Channel inversion of external channel pairs (BLOCKS.md section 4).
    pub fn invio(&self, channels: &[usize]) -> Result<Lft> {
        if let Some(&index) = channels.iter().find(|&&i| i >= self.nu.min(self.ny)) {
            return Err(Error::ChannelIndex {
                side: "input/output",
                index,
                count: self.nu.min(self.ny),
            });
        }
        let sys = self.sys.invio(channels)?;
        // The inverse at the nominal is the inverse of the nominal: with the
        // model well posed, the result is exactly when the nominal
        // feed-through of the channels inverts (the argument of
        // `interconnected`, the loop being the inverted channels).
        let nominal_d = self
            .nominal_gain()
            .and_then(|d| gain(d).invio(channels).ok())
            .map(|s| s.d);
        let lft = Lft {
            sys,
            nu: self.nu,
            ny: self.ny,
            blocks: self.blocks.clone(),
            nominal_d,
        };
        if lft.nominal_d.is_none() {
            lft.check_well_posed("invio")?;
        }
        Ok(lft)
    }

    /// Internal connections (like MATLAB's `connect`): each `(input,
    /// output)` pair feeds external output `output` into external input
    /// `input` (`u_input = v_input + y_output`); then keeps the external
    /// inputs `keep_inputs` and outputs `keep_outputs`, in that order.
    pub fn connect(
        &self,
        connections: &[(usize, usize)],
        keep_inputs: &[usize],
        keep_outputs: &[usize],
    ) -> Result<Lft> {
        use crate::linsys::state_space::check_indices;
        let (ins, outs): (Vec<usize>, Vec<usize>) = connections.iter().copied().unzip();
        check_indices("input", &ins, self.nu)?;
        check_indices("output", &outs, self.ny)?;
        check_indices("input", keep_inputs, self.nu)?;
        check_indices("output", keep_outputs, self.ny)?;
        if keep_inputs.is_empty() || keep_outputs.is_empty() {
            return Err(Error::Empty {
                context: "LFT connection".into(),
                detail: format!(
                    "{} inputs and {} outputs kept",
                    keep_inputs.len(),
                    keep_outputs.len()
                ),
            });
        }
        let conns: Vec<interconnect::Connection> = connections
            .iter()
            .map(|&(input, output)| interconnect::Connection {
                input,
                output,
                gain: 1.0,
            })
            .collect();
        let closed = interconnect::close(&self.sys, &conns, "LFT connection")?;
        let mut lft = self.keeping(&closed, keep_inputs, keep_outputs);
        // The same loop closed on the nominal feed-through decides the
        // well-posedness (see `interconnected`) and gives the new nominal.
        lft.nominal_d = self.nominal_gain().and_then(|d| {
            interconnect::close(&gain(d), &conns, "LFT connection")
                .ok()
                .map(|s| submatrix(&s.d, keep_outputs, keep_inputs))
        });
        if lft.nominal_d.is_none() {
            lft.check_well_posed("connection")?;
        }
        Ok(lft)
    }

    /// Selection and reordering of external channels (indices from 0).
    pub fn select(&self, inputs: &[usize], outputs: &[usize]) -> Result<Lft> {
        crate::linsys::state_space::check_indices("input", inputs, self.nu)?;
        crate::linsys::state_space::check_indices("output", outputs, self.ny)?;
        if inputs.is_empty() || outputs.is_empty() {
            return Err(Error::Empty {
                context: "LFT channel selection".into(),
                detail: format!(
                    "{} inputs and {} outputs selected",
                    inputs.len(),
                    outputs.len()
                ),
            });
        }
        Ok(self.keeping(&self.sys, inputs, outputs))
    }

    /// The LFT of `sys` (laid out as `self.sys`) with the external channels
    /// `inputs`, `outputs` kept, in that order, and every uncertainty channel.
    fn keeping(&self, sys: &StateSpace, inputs: &[usize], outputs: &[usize]) -> Lft {
        let nw = self.delta_size();
        let ins: Vec<usize> = inputs
            .iter()
            .copied()
            .chain(self.nu..self.nu + nw)
            .collect();
        let outs: Vec<usize> = outputs
            .iter()
            .copied()
            .chain(self.ny..self.ny + nw)
            .collect();
        Lft {
            sys: sys.select_unchecked(&ins, &outs),
            nu: inputs.len(),
            ny: outputs.len(),
            blocks: self.blocks.clone(),
            nominal_d: self
                .nominal_d
                .as_ref()
                .map(|d| submatrix(d, outputs, inputs)),
        }
    }

    /// [`select`](Self::select) by channel names.
    pub fn select_named(&self, inputs: &[&str], outputs: &[&str]) -> Result<Lft> {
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

    /// The transpose `G^T`: the augmented model `(A^T, C^T, B^T, D^T)`.
    /// `Delta` is diagonal, so `F_u(M, Delta)^T = F_u(M^T, Delta)` with the
    /// same blocks and occurrences (for a rotation matrix: its inverse).
    pub fn transpose(&self) -> Result<Lft> {
        let s = &self.sys;
        let sys = StateSpace::from_parts(
            s.a.transpose(),
            s.c.transpose(),
            s.b.transpose(),
            s.d.transpose(),
            s.outputs.clone(),
            s.inputs.clone(),
        )
        .states_named(s.states.clone())
        .units_set(s.output_units.clone(), s.input_units.clone());
        Ok(Lft {
            sys,
            nu: self.ny,
            ny: self.nu,
            blocks: self.blocks.clone(),
            nominal_d: self.nominal_d.as_ref().map(|d| d.transpose()),
        })
    }

    /// Every external output multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Result<Lft> {
        if !factor.is_finite() {
            return Err(Error::numerical(
                "scaling an LFT",
                format!("factor {factor} is not finite"),
            ));
        }
        Ok(Lft {
            sys: interconnect::scale_outputs(&self.sys, self.ny, factor),
            nu: self.nu,
            ny: self.ny,
            blocks: self.blocks.clone(),
            nominal_d: self.nominal_d.as_ref().map(|d| d * factor),
        })
    }

    /// `diag(self, ..., self)` with `k` copies (the occurrences repeat `k` times).
    pub(crate) fn repeated(&self, k: usize) -> Result<Lft> {
        let mut out = self.clone();
        for _ in 1..k {
            out = out.append(self)?;
        }
        Ok(out)
    }

    /// Replaces the parameters `names` by one parameter `shared` (MATLAB's
    /// `usubs(G, 'p1', q, 'p2', q, ...)` with `q` an uncertain parameter):
    /// the result at `shared = v` is this model at `p = v` for every `p` in
    /// `names`, and `shared`'s occurrences are the sum of theirs. `shared`
    /// may have another range (and name) than the parameters it replaces;
    /// each block's normalised variable is rescaled, `delta_p = (h_q / h_p)
    /// delta_q` for half-widths `h`, so the centres of the LFT variables'
    /// intervals must agree (a symmetric range about the same nominal, as
    /// for frequencies made uncertain by a percentage).
    ///
    /// Errors (`Error::Parameter`): a name that is not a parameter of the
    /// model, or listed twice; an angle parameter on either side; a centre
    /// that differs from `shared`'s (by more than `1e-12` of the larger
    /// half-width); `shared` named like a parameter that stays, with other
    /// data.
    pub fn substitute_parameter(&self, names: &[&str], shared: &Parameter) -> Result<Lft> {
        let refuse = |name: &str, reason: String| Error::Parameter {
            name: name.to_string(),
            reason,
        };
        for (k, name) in names.iter().enumerate() {
            if names[..k].contains(name) {
                return Err(refuse(name, "listed twice".to_string()));
            }
            if !self.blocks.iter().any(|b| b.parameter.name() == *name) {
                return Err(refuse(name, "not a parameter of this model".to_string()));
            }
        }
        if shared.is_angle() {
            return Err(refuse(
                shared.name(),
                "an angle parameter cannot replace others (its LFT variable is tan(theta/4))"
                    .to_string(),
            ));
        }
        let mut out = self.clone();
        let mut off = 0;
        let mut same_nominal = true;
        for b in out.blocks.iter_mut() {
            let (start, r) = (off, b.occurrences);
            off += r;
            if !names.contains(&b.parameter.name()) {
                continue;
            }
            let p = &b.parameter;
            if p.is_angle() {
                return Err(refuse(
                    p.name(),
                    "an angle parameter cannot be replaced (its LFT variable is tan(theta/4))"
                        .to_string(),
                ));
            }
            let scale = p.half_width().abs().max(shared.half_width().abs());
            if (p.center() - shared.center()).abs() > 1e-12 * scale {
                return Err(refuse(
                    p.name(),
                    format!(
                        "its range is centred on {}, that of {} on {}: only a change of the \
                         range about the same centre is supported",
                        p.center(),
                        shared.name(),
                        shared.center()
                    ),
                ));
            }
            same_nominal &= p.nominal() == shared.nominal();
            // w = delta_p z = delta_q (h_q / h_p) z: scale the block's z rows.
            let alpha = shared.half_width() / p.half_width();
            for i in out.ny + start..out.ny + start + r {
                out.sys.c.row_mut(i).scale_mut(alpha);
                out.sys.d.row_mut(i).scale_mut(alpha);
            }
            b.parameter = shared.clone();
        }
        if !same_nominal {
            out.nominal_d = None;
        }
        out.regrouped()
    }

    /// [`regrouped`](Self::regrouped) for a model whose uncertainty
    /// channels are named per block already (an interconnection of LFTs
    /// passes its operands' names through): unchanged if no two blocks
    /// share a parameter.
    fn gathered(self) -> Result<Lft> {
        let mut seen = std::collections::HashSet::with_capacity(self.blocks.len());
        let distinct = self.blocks.iter().all(|b| seen.insert(b.parameter.name()));
        if distinct {
            Ok(self)
        } else {
            self.regrouped()
        }
    }

    /// Gathers the occurrences of each parameter into one contiguous block
    /// (order of first appearance) and renames the uncertainty channels.
    fn regrouped(self) -> Result<Lft> {
        let mut order: Vec<usize> = Vec::new(); // index of first block per distinct parameter
        for (i, b) in self.blocks.iter().enumerate() {
            match order
                .iter()
                .find(|&&j| self.blocks[j].parameter.name() == b.parameter.name())
            {
                Some(&j) if self.blocks[j].parameter != b.parameter => {
                    return Err(Error::Parameter {
                        name: b.parameter.name().to_string(),
                        reason: format!(
                            "defined twice with different data: {:?} and {:?}",
                            self.blocks[j].parameter, b.parameter
                        ),
                    })
                }
                Some(_) => {}
                None => order.push(i),
            }
        }
        if order.len() == self.blocks.len() {
            return Ok(self.renamed_delta());
        }
        let mut offsets = Vec::with_capacity(self.blocks.len());
        let mut off = 0;
        for b in &self.blocks {
            offsets.push(off);
            off += b.occurrences;
        }
        let mut perm: Vec<usize> = Vec::with_capacity(off);
        let mut blocks = Vec::with_capacity(order.len());
        for &first in &order {
            let name = self.blocks[first].parameter.name();
            let mut count = 0;
            for (i, b) in self
                .blocks
                .iter()
                .enumerate()
                .filter(|(_, b)| b.parameter.name() == name)
            {
                perm.extend(offsets[i]..offsets[i] + b.occurrences);
                count += b.occurrences;
            }
            blocks.push(DeltaBlock {
                parameter: self.blocks[first].parameter.clone(),
                occurrences: count,
            });
        }
        let ins: Vec<usize> = (0..self.nu)
            .chain(perm.iter().map(|&k| self.nu + k))
            .collect();
        let outs: Vec<usize> = (0..self.ny)
            .chain(perm.iter().map(|&k| self.ny + k))
            .collect();
        Ok(Lft {
            sys: self.sys.select_unchecked(&ins, &outs),
            nu: self.nu,
            ny: self.ny,
            blocks,
            nominal_d: self.nominal_d,
        }
        .renamed_delta())
    }

    /// Names the uncertainty channels `name#1..name#r` per block.
    pub(crate) fn renamed_delta(mut self) -> Lft {
        let mut k = 0;
        for b in &self.blocks {
            for name in default_names(b.parameter.name(), b.occurrences) {
                self.sys.inputs[self.nu + k] = name.clone();
                self.sys.outputs[self.ny + k] = name;
                k += 1;
            }
        }
        self
    }

    /// The feed-through of the external channels at the nominal parameter
    /// values (`ny x nu`): carried along the interconnections that built the
    /// model, else evaluated (`O(nw^3)` for a Delta of size `nw`).
    pub fn nominal_feedthrough(&self) -> Result<DMatrix<f64>> {
        match &self.nominal_d {
            Some(d) => Ok(d.clone()),
            None => Ok(self.nominal()?.d().clone()),
        }
    }

    /// The nominal feed-through if it is known or cheap to compute (a Delta
    /// of at most [`SMALL_DELTA`] occurrences); `None` if not, or if the
    /// model cannot be evaluated at the nominal.
    pub(crate) fn nominal_gain(&self) -> Option<DMatrix<f64>> {
        match &self.nominal_d {
            Some(d) => Some(d.clone()),
            None if self.delta_size() <= SMALL_DELTA => self.nominal().ok().map(|s| s.d().clone()),
            None => None,
        }
    }

    /// Normalised values at the nominal, repeated per occurrence.
    pub(crate) fn nominal_deltas(&self) -> Vec<f64> {
        self.blocks
            .iter()
            .map(|b| b.parameter.nominal_delta())
            .collect()
    }

    /// Checks that `I - D22 Delta` is invertible at the nominal.
    pub(crate) fn check_well_posed(&self, context: &str) -> Result<()> {
        let deltas = self.nominal_deltas();
        if deltas.iter().all(|&d| d == 0.0) {
            return Ok(());
        }
        self.well_posed_at(&deltas, context)
    }

    /// `I - D22 Delta` at normalised values `deltas` (one per block): an
    /// `IllPosed` error naming the parameters in its near-null space if singular.
    pub(crate) fn well_posed_at(&self, deltas: &[f64], context: &str) -> Result<()> {
        // With N = D22 Delta and |N|_1 <= 1/2, I - N is invertible and its
        // 1-norm condition number is at most (1 + 1/2) / (1 - 1/2) = 3:
        // well posed, known in O(nw^2) without the O(nw^3) inversion (the
        // common case of deltas at or within round-off of 0).
        let nw = self.delta_size();
        let d22 = self.sys.d.view((self.ny, self.nu), (nw, nw));
        let expanded = self.expand(deltas);
        let norm1 = (0..nw)
            .map(|j| expanded[j].abs() * d22.column(j).iter().map(|x| x.abs()).sum::<f64>())
            // A NaN (a non-finite entry) leaves the decision to the inversion.
            .fold(0.0, |m: f64, x: f64| {
                if m.is_nan() || x.is_nan() {
                    f64::NAN
                } else {
                    m.max(x)
                }
            });
        if norm1 <= 0.5 {
            return Ok(());
        }
        match checked_inverse(&self.loop_matrix(deltas)) {
            Ok(_) => Ok(()),
            Err(cond) => Err(self.ill_posed(deltas, context, cond)),
        }
    }

    /// `I - D22 Delta` at normalised values (one per block).
    pub(crate) fn loop_matrix(&self, deltas: &[f64]) -> DMatrix<f64> {
        let nw = self.delta_size();
        let d22 = self.sys.d.view((self.ny, self.nu), (nw, nw));
        let expanded = self.expand(deltas);
        DMatrix::from_fn(nw, nw, |i, j| {
            f64::from(u8::from(i == j)) - d22[(i, j)] * expanded[j]
        })
    }

    /// The error for a singular `I - D22 Delta`: the parameters whose
    /// occurrences carry the right singular vector of the smallest singular
    /// value (all of them if the SVD fails: the error being built is the
    /// singularity, which the condition number already states).
    pub(crate) fn ill_posed(&self, deltas: &[f64], context: &str, cond: f64) -> Error {
        let names = |keep: &dyn Fn(usize, usize) -> bool| -> Vec<String> {
            let mut off = 0;
            let mut out = Vec::new();
            for b in &self.blocks {
                if keep(off, b.occurrences) {
                    out.push(b.parameter.name().to_string());
                }
                off += b.occurrences;
            }
            out
        };
        let params = match svd(&self.loop_matrix(deltas), "ill-posed LFT").ok() {
            Some(d) if !d.singular_values.is_empty() => {
                let null = d.v.column(d.singular_values.len() - 1).clone_owned();
                names(&|off, r| (off..off + r).any(|c| null[c].abs() > 1e-8))
            }
            _ => names(&|_, _| true),
        };
        Error::IllPosed {
            context: context.to_string(),
            params,
            cond,
        }
    }

    /// One value per block expanded to one per occurrence.
    pub(crate) fn expand(&self, per_block: &[f64]) -> Vec<f64> {
        self.blocks
            .iter()
            .zip(per_block)
            .flat_map(|(b, &d)| std::iter::repeat_n(d, b.occurrences))
            .collect()
    }
}

/// A static gain as a model (no states), for the interconnections of nominal feed-throughs.
fn gain(d: DMatrix<f64>) -> StateSpace {
    let (ny, nu) = d.shape();
    StateSpace::from_parts(
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, nu),
        DMatrix::zeros(ny, 0),
        d,
        vec![String::new(); nu],
        vec![String::new(); ny],
    )
}

/// `models` appended in order, by halves.
fn append_halves(models: &[&Lft]) -> Result<Lft> {
    match models {
        [] => Err(Error::dimension("appending models", "no models")),
        [one] => Ok((*one).clone()),
        _ => {
            let (left, right) = models.split_at(models.len() / 2);
            append_halves(left)?.append(&append_halves(right)?)
        }
    }
}
