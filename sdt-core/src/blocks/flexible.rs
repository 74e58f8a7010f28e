//! One-port and N-port flexible bodies (BLOCKS.md section 3).
//!
//! The body is described by its clamped-at-`P` modes: `n` modal
//! coordinates `eta` (state `x = [eta; etad]`, `2n` states), natural
//! frequencies `Om = diag(omega_j)`, damping ratios `xi_j`, participation
//! factors `L_P` (`n x 6`, row `l_j` per mode, at `P`, body frame) and, for
//! an N-port body, the mode shapes `Phi_Ci` (`6 x n`, mass-normalised) at
//! each child point `C_i`. With `D_P` the rigid direct model at `P`:
//!
//! ```text
//! etadd    = -Om (Om eta + 2 xi etad) - L_P Xdd_P + sum_i Phi_Ci^T W_{./b,Ci}
//! Xdd_Ci   = tau_{Ci P} Xdd_P + Phi_Ci etadd
//! W_{b/.,P} = -(D_P Xdd_P + L_P^T etadd) + sum_i tau_{Ci P}^T W_{./b,Ci}
//! ```
//!
//! Inputs `[W_{./b,C1}; ...; Xdd_P]`, outputs `[Xdd_C1; ...; W_{b/.,P}]`
//! (the one-port body has no child ports). The model is built as two
//! static stages in series — the first computes `etadd` once, the second
//! reuses it for every output — so that each datum enters once per place
//! it appears in the equations: `omega_j` twice (`Om (Om eta + ...)`), the
//! mass 3 times (the `m I3` block of `D_P`), an inertia entry once.
//!
//! Boundary conditions are changed by channel inversion: the parent port
//! (channels `6N..6N+6`) can always be inverted with [`Lft::invio`] (its
//! feed-through is minus the residual mass), which frees the body at `P`;
//! a child port is clamped with [`inverted_port`] or, on some of its
//! channels, [`inverted_channels`].

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3};

use super::{
    accel_names, block_error, check_damping_ratio, check_inertia_values, check_point,
    check_positive, check_semidefinite_inertia_values, nominal_mat3, nominal_vec3, wrench_names,
    Mat3, Vec3,
};
use crate::error::{Error, Result};
use crate::kinematics::{difference, rigid_model, tau_lft};
use crate::lft::{matrix, DeltaBlock, Lft, Value};
use crate::linalg::{singular_values, symmetric_eigenvalues};
use crate::linsys::StateSpace;

/// One clamped-at-`P` mode of a flexible body.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Natural frequency `omega_j` of the body clamped at `P`, rad/s (> 0).
    pub omega: Value,
    /// Damping ratio of this mode (dimensionless, in `[0, 1)`); `None`
    /// takes the body's common ratio.
    pub damping: Option<Value>,
    /// Row `l_j` of the participation factors `L_P` at `P`, body frame:
    /// `l_j = phi_j^T M R_P` with `phi_j` mass-normalised and `R_P` the
    /// rigid-body modes of `P`; translations kg^(1/2), rotations kg^(1/2) m.
    pub participation: [Value; 6],
    /// Column `j` of `Phi_Ci` for each child port (same order as the
    /// body's children): displacement (kg^(-1/2)) and rotation
    /// (kg^(-1/2) rad per unit modal coordinate) of `C_i`. Empty for a
    /// one-port body.
    pub shapes: Vec<[Value; 6]>,
}

/// Data of a flexible body; every vector is in the body frame, from its origin `O`.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexibleBodyData {
    /// Total mass, kg (> 0).
    pub mass: Value,
    /// Inertia at the centre of mass `G`, kg m^2.
    pub inertia: Mat3,
    /// `O -> G`, m.
    pub com: Vec3,
    /// `O -> P`, the parent port, m.
    pub parent: Vec3,
    /// Common damping ratio `xi` of the modes (dimensionless, in `[0, 1)`).
    pub damping: Value,
    /// The kept clamped-at-`P` modes (at least one).
    pub modes: Vec<Mode>,
    /// Child ports: name and `O -> C_i`, m. Empty for a one-port body.
    pub children: Vec<(String, Vec3)>,
}

/// How strictly [`flexible_body_with`] checks the data of a body whose
/// numbers come from a printout rather than from a closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// `None`: the inertia at `G` must be positive definite
    /// ([`crate::kinematics::check_inertia`]). `Some(t)`: it may be
    /// semi-definite, with principal moments `I1 <= I2 <= I3` such that
    /// `I1 >= -t I3` and `I1 + I2 >= I3 (1 - t)` (dimensionless `t`; a
    /// model whose masses lie on a line has `I1 = 0`).
    pub inertia_semidefinite: Option<f64>,
    /// The residual mass `D_P - L^T L` may have a smallest eigenvalue down
    /// to `-residual lambda_max(D_P)` (dimensionless).
    pub residual: f64,
}

impl Default for Tolerances {
    /// A positive-definite inertia and [`RESIDUAL_TOL`].
    fn default() -> Self {
        Tolerances {
            inertia_semidefinite: None,
            residual: RESIDUAL_TOL,
        }
    }
}

// ---------------------------------------------------------------- validation

impl FlexibleBodyData {
    /// Checks the data of block `block` with the admissibility tolerances
    /// `tolerances` (the errors [`flexible_body`] lists).
    pub(crate) fn validate(&self, block: &str, tolerances: &Tolerances) -> Result<()> {
        let data = self;
        if data.modes.is_empty() {
            return Err(block_error(
                block,
                "a flexible body needs at least one mode (use a rigid body otherwise)",
            ));
        }
        check_positive(block, "mass", &data.mass)?;
        match tolerances.inertia_semidefinite {
            None => check_inertia_values(block, &data.inertia)?,
            Some(t) => check_semidefinite_inertia_values(block, &data.inertia, t)?,
        }
        check_point(block, "centre of mass", &data.com)?;
        check_point(block, "parent port P", &data.parent)?;
        check_ports(block, data)?;
        for (j, mode) in data.modes.iter().enumerate() {
            check_mode(block, data, j, mode)?;
        }
        check_residual_mass(block, data, tolerances.residual)
    }
}

fn check_ports(block: &str, data: &FlexibleBodyData) -> Result<()> {
    for (i, (name, point)) in data.children.iter().enumerate() {
        if name.is_empty() || name == "P" {
            return Err(block_error(
                block,
                format!(
                    "child port {} has the name `{name}` (empty, or that of the parent port)",
                    i + 1
                ),
            ));
        }
        if data.children[..i].iter().any(|(other, _)| other == name) {
            return Err(block_error(
                block,
                format!("two child ports are called `{name}`"),
            ));
        }
        check_point(block, &format!("child port {name}"), point)?;
    }
    Ok(())
}

fn check_mode(block: &str, data: &FlexibleBodyData, j: usize, mode: &Mode) -> Result<()> {
    let what = |s: &str| format!("mode {} {s}", j + 1);
    check_positive(block, &what("frequency omega"), &mode.omega)?;
    let xi = mode.damping.as_ref().unwrap_or(&data.damping);
    check_damping_ratio(block, &what("damping ratio"), xi)?;
    if mode.shapes.len() != data.children.len() {
        return Err(block_error(
            block,
            format!(
                "mode {} has {} shapes for {} child ports",
                j + 1,
                mode.shapes.len(),
                data.children.len()
            ),
        ));
    }
    let finite =
        |row: &[Value; 6]| -> Result<bool> { Ok(nominal_row(row)?.iter().all(|x| x.is_finite())) };
    if !finite(&mode.participation)? {
        return Err(block_error(
            block,
            what("participation factors are not finite"),
        ));
    }
    for (shape, (port, _)) in mode.shapes.iter().zip(&data.children) {
        if !finite(shape)? {
            return Err(block_error(
                block,
                what(&format!("shape at {port} is not finite")),
            ));
        }
    }
    Ok(())
}

/// Relative tolerance on the residual mass `D_P - L^T L`: its smallest
/// eigenvalue may lie this much of the largest eigenvalue of `D_P` below
/// zero, for participation factors printed to 6 or 7 digits.
pub const RESIDUAL_TOL: f64 = 1e-6;

/// The smallest eigenvalue of the residual mass `D_P - L^T L` when it lies
/// more than [`RESIDUAL_TOL`] of the largest eigenvalue of `D_P` below zero
/// (`None` when the residual is admissible); `what` names the body in a
/// kernel error. The one test of the block and of the box check.
pub fn residual_mass_deficit(
    d_p: &Matrix6<f64>,
    residual: &Matrix6<f64>,
    what: &str,
) -> Result<Option<f64>> {
    residual_mass_deficit_with(d_p, residual, what, RESIDUAL_TOL)
}

/// [`residual_mass_deficit`] with the relative tolerance `tol` in place of
/// [`RESIDUAL_TOL`].
pub fn residual_mass_deficit_with(
    d_p: &Matrix6<f64>,
    residual: &Matrix6<f64>,
    what: &str,
    tol: f64,
) -> Result<Option<f64>> {
    let eig = |m: &Matrix6<f64>, of: &str| {
        symmetric_eigenvalues(
            &DMatrix::from_column_slice(6, 6, m.as_slice()),
            &format!("{what}: {of}"),
        )
    };
    let scale = eig(d_p, "rigid mass D_P")?
        .iter()
        .fold(0.0f64, |s, x| s.max(x.abs()));
    let smallest = eig(
        &(0.5 * (residual + residual.transpose())),
        "residual mass D_P - L^T L",
    )?
    .iter()
    .fold(f64::INFINITY, |s, x| s.min(*x));
    Ok((smallest < -tol * scale).then_some(smallest))
}

/// `D_P - L^T L >= 0`: the mass left at high frequency, when every mode
/// lags behind, cannot be negative.
fn check_residual_mass(block: &str, data: &FlexibleBodyData, tol: f64) -> Result<()> {
    let d_p = nominal_rigid_model(data)?;
    let residual = residual_mass(data)?;
    match residual_mass_deficit_with(&d_p, &residual, &format!("block `{block}`"), tol)? {
        None => Ok(()),
        Some(smallest) => Err(block_error(
            block,
            format!(
                "residual mass D_P - L^T L is not positive semi-definite: smallest eigenvalue {} (kg, kg m, kg m^2 units)",
                short(smallest)
            ),
        )),
    }
}

/// A number with at most 6 decimals and no trailing zeros (scientific when tiny).
fn short(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        return format!("{x:e}");
    }
    let s = format!("{x:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn nominal_row(row: &[Value; 6]) -> Result<[f64; 6]> {
    let mut out = [0.0; 6];
    for (o, v) in out.iter_mut().zip(row) {
        *o = v.nominal()?;
    }
    Ok(out)
}

fn nominal_rigid_model(data: &FlexibleBodyData) -> Result<Matrix6<f64>> {
    let m = data.mass.nominal()?;
    let j: Matrix3<f64> = nominal_mat3(&data.inertia)?;
    let gp: Vector3<f64> = nominal_vec3(&data.parent)? - nominal_vec3(&data.com)?;
    Ok(rigid_model(m, &j, &gp))
}

fn nominal_participation(data: &FlexibleBodyData) -> Result<DMatrix<f64>> {
    let n = data.modes.len();
    let mut l = DMatrix::zeros(n, 6);
    for (j, mode) in data.modes.iter().enumerate() {
        for (k, x) in nominal_row(&mode.participation)?.iter().enumerate() {
            l[(j, k)] = *x;
        }
    }
    Ok(l)
}

// ---------------------------------------------------------------- construction

/// The flexible body `block`: the one-port body when `data.children` is
/// empty, the N-port body otherwise (channel layout in the module
/// documentation; names `block.Ci.W(k)`, `block.P.Xdd(k)` in,
/// `block.Ci.Xdd(k)`, `block.P.W(k)` out; states `eta1..etan`,
/// `eta1_dot..etan_dot`, named locally: the model placing the body
/// qualifies them, see [`Lft::qualified_states`]).
///
/// Errors (`Error::Block`): no mode, a mass, frequency or damping ratio out
/// of range, an inadmissible inertia, non-finite data, a shape count that
/// differs from the child count, duplicate port names, or a residual mass
/// `D_P - L_P^T L_P` that is not positive semi-definite at the nominal
/// (tolerance [`RESIDUAL_TOL`] of the largest eigenvalue of `D_P`, or that of
/// [`flexible_body_with`]; the error gives the smallest eigenvalue).
pub fn flexible_body(block: &str, data: &FlexibleBodyData) -> Result<Lft> {
    flexible_body_with(block, data, &Tolerances::default())
}

/// [`flexible_body`] with the admissibility tolerances `tolerances`
/// (the NASTRAN bodies pass their own: SUPERELEMENTS.md 4.6 steps 3 and 8).
pub fn flexible_body_with(
    block: &str,
    data: &FlexibleBodyData,
    tolerances: &Tolerances,
) -> Result<Lft> {
    data.validate(block, tolerances)?;
    let (inputs, outputs) = channel_names(block, data);
    // Minimal as built: each datum occurs as often as the equations use it
    // (module documentation), each sub-model is reduced on its own, and a
    // generic reduction of the whole Delta block (thousands of occurrences
    // for a body with many parametric modes) would cost the cube of its size.
    modal_network(data)?
        .renamed(inputs, outputs)?
        .with_state_names(state_names(data.modes.len()))
}

/// Local state names of `n` modes, in the order of `x = [eta; etad]`:
/// `eta1..etan`, then `eta1_dot..etan_dot`.
fn state_names(n: usize) -> Vec<String> {
    (1..=n)
        .map(|j| format!("eta{j}"))
        .chain((1..=n).map(|j| format!("eta{j}_dot")))
        .collect()
}

/// Clamps child port `port` (index in the body's children, from 0) on all
/// six channels: see [`inverted_channels`].
pub fn inverted_port(block: &str, lft: &Lft, port: usize) -> Result<Lft> {
    inverted_channels(block, lft, port, &[0, 1, 2, 3, 4, 5])
}

/// Turns channels `channels` (0..6 within the port: 0-2 force/translation,
/// 3-5 torque/rotation) of child port `port` of the flexible body `lft`
/// (built by [`flexible_body`] for `block`, other ports possibly already
/// inverted) into parent-port channels: `invio` of those channel pairs,
/// then a change of sign of the wrench that becomes an output. The port
/// then takes the prescribed acceleration `block.Ci.Xdd(k)` in and gives the
/// wrench the body applies there, `block.Ci.W(k)`, out; channels stay in
/// place. With a zero acceleration input the port is clamped on those
/// channels.
///
/// The channels' feed-through (`Phi_Ci Phi_Ci^T` restricted to them, rank
/// at most `n`) must be invertible: as many modes with independent shapes
/// at `C_i` as channels. Otherwise an `Error::Block` names the port, the
/// rank, and the number of modes needed.
pub fn inverted_channels(block: &str, lft: &Lft, port: usize, channels: &[usize]) -> Result<Lft> {
    let name = child_port_name(block, lft, port)?;
    check_channel_list(block, &name, channels)?;
    let idx: Vec<usize> = channels.iter().map(|c| 6 * port + c).collect();
    let rank = feedthrough_rank(lft, &idx)?;
    let refusal = || clamp_refusal(block, &name, channels, rank);
    if rank < idx.len() {
        return Err(refusal());
    }
    let inverted = match lft.invio(&idx) {
        Ok(l) => l,
        Err(Error::Singular { .. }) => return Err(refusal()),
        Err(e) => return Err(e),
    };
    let mut signs = DMatrix::identity(lft.ny(), lft.ny());
    for &i in &idx {
        signs[(i, i)] = -1.0;
    }
    let (inputs, outputs) = (inverted.inputs().to_vec(), inverted.outputs().to_vec());
    inverted
        .series(&Lft::constant(signs)?)?
        .renamed(inputs, outputs)
}

/// The rigid direct dynamic model at `point`, `D_P = tau_GP^T D_G tau_GP`,
/// as a 6x6 static LFT (kg, kg m, kg m^2): the mass occurs 3 times (the
/// `m I3` block of `D_G`), each inertia entry once per position in `J_G`.
/// `com` is `O -> G`, `point` is `O -> P`, m.
pub fn rigid_model_lft(mass: &Value, inertia: &Mat3, com: &Vec3, point: &Vec3) -> Result<Lft> {
    let z = || Value::Number(0.0);
    let d_g: Vec<Vec<Value>> = (0..6)
        .map(|i| {
            (0..6)
                .map(|j| match (i < 3, j < 3) {
                    (true, true) if i == j => mass.clone(),
                    (false, false) => inertia[i - 3][j - 3].clone(),
                    _ => z(),
                })
                .collect()
        })
        .collect();
    let tau_gp = tau_lft(&difference(point, com)?)?;
    let d_g = matrix(&d_g)?;
    prod(&prod(&tau_gp.transpose()?, &d_g)?, &tau_gp)
}

/// The nominal residual mass `D_P - L_P^T L_P` of a body (kg, kg m, kg m^2):
/// its high-frequency direct model.
pub fn residual_mass(data: &FlexibleBodyData) -> Result<Matrix6<f64>> {
    let d_p = nominal_rigid_model(data)?;
    let l = nominal_participation(data)?;
    Ok(d_p - l.transpose() * l)
}

// ---------------------------------------------------------------- assembly

/// `a * b` as matrices (`b` acts first), never the scalar rule of `*`.
fn prod(a: &Lft, b: &Lft) -> Result<Lft> {
    b.series(a)
}

fn scaled_value(v: &Value, k: f64) -> Result<Value> {
    match v {
        Value::Number(x) => Ok(Value::Number(k * x)),
        Value::Lft(l) => Value::from_lft(l.scaled(k)?),
    }
}

/// A signal of the block's network: a linear combination `sum c_k v_k` of
/// the columns `v = [x; u; w]` of the block's matrix, as `(column, c)`
/// terms (a column may repeat: repeated terms add up).
type Signal = Vec<(usize, f64)>;

/// `sum_k c_k s_k` with the terms of equal columns gathered.
fn combination(terms: &[(f64, &Signal)]) -> Signal {
    let mut out: Signal = terms
        .iter()
        .filter(|(c, _)| *c != 0.0)
        .flat_map(|(c, s)| s.iter().map(move |&(k, x)| (k, c * x)))
        .collect();
    out.sort_by_key(|&(k, _)| k);
    let mut merged: Signal = Vec::with_capacity(out.len());
    for (k, x) in out {
        match merged.last_mut() {
            Some((last, sum)) if *last == k => *sum += x,
            _ => merged.push((k, x)),
        }
    }
    merged
}

/// The block as a network of static sub-models (the scalar values of the
/// data, `D_P`, `L_P`, the shapes, the child kinematics) wired by the
/// block equations, written directly into one LFT matrix: each sub-model
/// `G` fed with signals `s` gives `D11 s + D12 w_G` and adds its
/// occurrences `z_G = D21 s + D22 w_G`. The cost is that of filling the
/// matrix (`O(n^2)` for `n` modes: no product or inversion of matrices of
/// size `n`), where a series of the two static stages would multiply and
/// invert matrices of size `3 n`.
struct Network {
    /// First column of the occurrences, `nx + nu`.
    w0: usize,
    /// Row of each occurrence `z`, in allocation order.
    z: Vec<Signal>,
    /// The sub-models' blocks, in allocation order (not yet gathered).
    blocks: Vec<DeltaBlock>,
}

impl Network {
    /// The outputs of the static LFT `g` (a sub-model) fed with `inputs`.
    fn apply(&mut self, g: &Lft, inputs: &[Signal]) -> Result<Vec<Signal>> {
        if g.nx() != 0 || g.nu() != inputs.len() {
            return Err(Error::dimension(
                "flexible body network",
                format!(
                    "a sub-model with {} inputs and {} states fed with {} signals",
                    g.nu(),
                    g.nx(),
                    inputs.len()
                ),
            ));
        }
        let (nu, ny, r) = (g.nu(), g.ny(), g.delta_size());
        let d = g.augmented().d();
        let first = self.w0 + self.z.len();
        let own: Vec<Signal> = (0..r).map(|l| vec![(first + l, 1.0)]).collect();
        let row = |i: usize| -> Signal {
            let terms: Vec<(f64, &Signal)> = (0..nu)
                .map(|k| (d[(i, k)], &inputs[k]))
                .chain((0..r).map(|l| (d[(i, nu + l)], &own[l])))
                .collect();
            combination(&terms)
        };
        let outputs: Vec<Signal> = (0..ny).map(row).collect();
        let z: Vec<Signal> = (ny..ny + r).map(row).collect();
        self.z.extend(z);
        self.blocks.extend(g.blocks().iter().cloned());
        Ok(outputs)
    }

    /// `v s` for a scalar value `v`.
    fn times(&mut self, v: &Value, s: &Signal) -> Result<Signal> {
        match v {
            Value::Number(x) => Ok(combination(&[(*x, s)])),
            Value::Lft(l) => {
                let mut out = self.apply(l, std::slice::from_ref(s))?;
                out.pop().ok_or_else(|| {
                    Error::dimension("flexible body network", "a scalar value has no output")
                })
            }
        }
    }
}

/// The flexible body's LFT (BLOCKS.md section 3, equations in the module
/// documentation), unnamed: inputs `[W_C1..; Xdd_P]`, outputs
/// `[Xdd_C1..; W_{b/.,P}]`, states `[eta; etad]`. Each datum is used as
/// often as the equations name it: `omega_j` twice (`Om (Om eta + 2 xi
/// etad)`), `xi_j` once, `D_P` (the mass 3 times, an inertia entry once per
/// position) once, `L_P` twice (`L_P Xdd_P` and `L_P^T etadd`), the shapes
/// twice and the child kinematics twice (`tau_{Ci P}` and its transpose).
fn modal_network(data: &FlexibleBodyData) -> Result<Lft> {
    let (n, nc) = (data.modes.len(), data.children.len());
    let (nx, nu, ny) = (2 * n, 6 * nc + 6, 6 * nc + 6);
    let unit = |k: usize| -> Signal { vec![(k, 1.0)] };
    let eta: Vec<Signal> = (0..n).map(unit).collect();
    let etad: Vec<Signal> = (n..2 * n).map(unit).collect();
    let wrenches: Vec<Signal> = (nx..nx + 6 * nc).map(unit).collect();
    let accel: Vec<Signal> = (nx + 6 * nc..nx + nu).map(unit).collect();
    let mut net = Network {
        w0: nx + nu,
        z: Vec::new(),
        blocks: Vec::new(),
    };
    // q = Om eta + 2 xi etad, then etadd = -Om q - L_P Xdd_P + Phi^T W.
    let inner = data
        .modes
        .iter()
        .zip(&eta)
        .map(|(m, e)| net.times(&m.omega, e))
        .collect::<Result<Vec<_>>>()?;
    let damping = data
        .modes
        .iter()
        .zip(&etad)
        .map(|(m, e)| {
            net.times(
                &scaled_value(m.damping.as_ref().unwrap_or(&data.damping), 2.0)?,
                e,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let q: Vec<Signal> = inner
        .iter()
        .zip(&damping)
        .map(|(a, b)| combination(&[(1.0, a), (1.0, b)]))
        .collect();
    let outer = data
        .modes
        .iter()
        .zip(&q)
        .map(|(m, q)| net.times(&m.omega, q))
        .collect::<Result<Vec<_>>>()?;
    let participation: Vec<Vec<Value>> = data
        .modes
        .iter()
        .map(|m| m.participation.to_vec())
        .collect();
    let l_a = net.apply(&matrix(&participation)?, &accel)?;
    let phi_t_w = if nc > 0 {
        // Row j of [Phi_C1^T, ..., Phi_CN^T]: the shapes of mode j at every child.
        let phi_t: Vec<Vec<Value>> = data
            .modes
            .iter()
            .map(|m| m.shapes.iter().flat_map(|s| s.iter().cloned()).collect())
            .collect();
        net.apply(&matrix(&phi_t)?, &wrenches)?
    } else {
        vec![Vec::new(); n]
    };
    let etadd: Vec<Signal> = (0..n)
        .map(|j| combination(&[(-1.0, &outer[j]), (-1.0, &l_a[j]), (1.0, &phi_t_w[j])]))
        .collect();
    // Xdd_C = tau_{C P} Xdd_P + Phi etadd, W_{b/.,P} = -(D_P Xdd_P + L_P^T etadd) + tau^T W.
    let mut xdd_c = Vec::new();
    let mut through = Vec::new();
    let taus = if nc > 0 {
        Some(child_kinematics(data)?)
    } else {
        None
    };
    if let Some(taus) = &taus {
        let moved = net.apply(taus, &accel)?;
        let phi: Vec<Vec<Value>> = (0..nc)
            .flat_map(|i| (0..6).map(move |k| (i, k)))
            .map(|(i, k)| data.modes.iter().map(|m| m.shapes[i][k].clone()).collect())
            .collect();
        let flex = net.apply(&matrix(&phi)?, &etadd)?;
        xdd_c = moved
            .iter()
            .zip(&flex)
            .map(|(a, b)| combination(&[(1.0, a), (1.0, b)]))
            .collect();
    }
    let d_p = rigid_model_lft(&data.mass, &data.inertia, &data.com, &data.parent)?;
    let rigid = net.apply(&d_p, &accel)?;
    let l_t: Vec<Vec<Value>> = (0..6)
        .map(|k| {
            data.modes
                .iter()
                .map(|m| m.participation[k].clone())
                .collect()
        })
        .collect();
    let reaction = net.apply(&matrix(&l_t)?, &etadd)?;
    if let Some(taus) = &taus {
        // Child wrenches reach P through tau_{Ci P}^T.
        through = net.apply(&taus.transpose()?, &wrenches)?;
    }
    let w_p: Vec<Signal> = (0..6)
        .map(|k| {
            let mut terms = vec![(-1.0, &rigid[k]), (-1.0, &reaction[k])];
            if let Some(t) = through.get(k) {
                terms.push((1.0, t));
            }
            combination(&terms)
        })
        .collect();
    // Rows [xd; y; z] = [etad; etadd; Xdd_C; W_P; z], columns [x; u; w].
    let nw = net.z.len();
    let (mut a, mut b) = (DMatrix::zeros(nx, nx), DMatrix::zeros(nx, nu + nw));
    let (mut c, mut d) = (
        DMatrix::zeros(ny + nw, nx),
        DMatrix::zeros(ny + nw, nu + nw),
    );
    let rows = etad
        .iter()
        .chain(&etadd)
        .map(|s| (true, s))
        .chain(xdd_c.iter().chain(&w_p).chain(&net.z).map(|s| (false, s)));
    let (mut state_row, mut out_row) = (0, 0);
    for (is_state, signal) in rows {
        for &(k, x) in signal {
            match (is_state, k < nx) {
                (true, true) => a[(state_row, k)] += x,
                (true, false) => b[(state_row, k - nx)] += x,
                (false, true) => c[(out_row, k)] += x,
                (false, false) => d[(out_row, k - nx)] += x,
            }
        }
        if is_state {
            state_row += 1;
        } else {
            out_row += 1;
        }
    }
    let names = |stem: &str, count: usize| -> Vec<String> {
        (1..=count).map(|k| format!("{stem}({k})")).collect()
    };
    let (mut inputs, mut outputs) = (names("u", nu), names("y", ny));
    inputs.extend(std::iter::repeat_n(String::new(), nw));
    outputs.extend(std::iter::repeat_n(String::new(), nw));
    let sys = StateSpace::from_parts(a, b, c, d, inputs, outputs);
    // Each sub-model's z depends on the signals built before it (states,
    // inputs, earlier sub-models) and on its own w only.
    Lft::from_triangular_network(sys, nu, ny, net.blocks)
}

/// `[tau_{C1 P}; ...; tau_{CN P}]` (`6N x 6`), `C_i P = P - C_i`.
fn child_kinematics(data: &FlexibleBodyData) -> Result<Lft> {
    let mut taus: Option<Lft> = None;
    for (_, c) in &data.children {
        let t = tau_lft(&difference(&data.parent, c)?)?;
        taus = Some(match taus {
            None => t,
            Some(s) => s.stack_outputs(&t)?,
        });
    }
    taus.ok_or_else(|| Error::dimension("child kinematics", "no child port"))
}

fn channel_names(block: &str, data: &FlexibleBodyData) -> (Vec<String>, Vec<String>) {
    let mut inputs = Vec::new();
    let mut outputs = Vec::new();
    for (name, _) in &data.children {
        inputs.extend(wrench_names(block, name));
        outputs.extend(accel_names(block, name));
    }
    inputs.extend(accel_names(block, "P"));
    outputs.extend(wrench_names(block, "P"));
    (inputs, outputs)
}

// ---------------------------------------------------------------- port inversion

/// The name of child port `port` from the wrench input names `block.Ci.W(k)`.
fn child_port_name(block: &str, lft: &Lft, port: usize) -> Result<String> {
    let count = lft.nu().min(lft.ny()) / 6;
    if port >= count.saturating_sub(1) {
        return Err(block_error(
            block,
            format!(
                "child port index {port} is out of range (the body has {} child ports)",
                count.saturating_sub(1)
            ),
        ));
    }
    let inputs = &lft.inputs()[6 * port..6 * port + 6];
    let prefix = format!("{block}.");
    let name = inputs[0]
        .strip_prefix(&prefix)
        .and_then(|s| s.strip_suffix(".W(1)"))
        .map(str::to_string);
    match name {
        Some(name)
            if inputs
                .iter()
                .zip(wrench_names(block, &name))
                .all(|(a, b)| *a == b) =>
        {
            Ok(name)
        }
        _ => Err(block_error(
            block,
            format!(
                "channels {}..{} ({}, ...) are not the wrench inputs of a child port of `{block}` (already inverted?)",
                6 * port,
                6 * port + 5,
                inputs[0]
            ),
        )),
    }
}

fn check_channel_list(block: &str, port: &str, channels: &[usize]) -> Result<()> {
    let mut sorted = channels.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    if channels.is_empty() || sorted.len() != channels.len() || sorted.iter().any(|&c| c >= 6) {
        return Err(block_error(
            block,
            format!("channels {channels:?} of child port {port}: need distinct indices in 0..6"),
        ));
    }
    Ok(())
}

/// Numerical rank of the nominal feed-through on `idx` x `idx`.
fn feedthrough_rank(lft: &Lft, idx: &[usize]) -> Result<usize> {
    let d = lft.nominal()?.d().clone();
    let sub = DMatrix::from_fn(idx.len(), idx.len(), |i, j| d[(idx[i], idx[j])]);
    if sub.iter().any(|x| !x.is_finite()) {
        return Ok(0);
    }
    let sv = singular_values(&sub, "rank of the clamped feed-through Phi Phi^T")?;
    let tol = sv.first().copied().unwrap_or(0.0) * 1e-10;
    Ok(sv.iter().filter(|&&s| s > tol && s > 0.0).count())
}

fn clamp_refusal(block: &str, port: &str, channels: &[usize], rank: usize) -> Error {
    let k = channels.len();
    let what = if k == 6 {
        "its 6 channels".to_string()
    } else {
        let names: Vec<String> = channels.iter().map(|c| format!("W({})", c + 1)).collect();
        format!("{k} of its channels ({})", names.join(", "))
    };
    block_error(
        block,
        format!(
            "clamping child port {port} inverts {what}, but its feed-through Phi Phi^T has rank {rank}: \
             at least {k} modes with independent shapes at {port} are needed; invert fewer channels"
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blocks::{diag3, vec3};

    fn one_mode(omega: f64, l: [f64; 6]) -> Mode {
        Mode {
            omega: Value::Number(omega),
            damping: None,
            participation: l.map(Value::Number),
            shapes: Vec::new(),
        }
    }

    #[test]
    fn transposed_lft_is_the_transpose() {
        let t = tau_lft(&vec3(0.3, -0.5, 2.0)).unwrap();
        let tt = t.transpose().unwrap();
        assert_eq!(tt.augmented().d(), &t.augmented().d().transpose());
    }

    #[test]
    fn rigid_model_lft_matches_kinematics() {
        let (com, p) = (vec3(0.2, 1.0, -0.4), vec3(-0.5, 0.1, 0.3));
        let j = diag3(2.0, 3.0, 4.0);
        let d = rigid_model_lft(&Value::Number(5.0), &j, &com, &p).unwrap();
        let want = rigid_model(
            5.0,
            &Matrix3::from_diagonal(&Vector3::new(2.0, 3.0, 4.0)),
            &Vector3::new(-0.7, -0.9, 0.7),
        );
        let got = d.augmented().d();
        assert!((0..6).all(|i| (0..6).all(|k| (got[(i, k)] - want[(i, k)]).abs() < 1e-13)));
    }

    #[test]
    fn no_mode_and_bad_shape_count_are_refused() {
        let mut data = FlexibleBodyData {
            mass: Value::Number(1.0),
            inertia: diag3(1.0, 1.0, 1.0),
            com: vec3(0.0, 0.0, 0.0),
            parent: vec3(0.0, 0.0, 0.0),
            damping: Value::Number(0.01),
            modes: Vec::new(),
            children: Vec::new(),
        };
        assert!(flexible_body("b", &data).is_err());
        data.modes
            .push(one_mode(1.0, [0.5, 0.0, 0.0, 0.0, 0.0, 0.0]));
        assert!(flexible_body("b", &data).is_ok());
        data.children.push(("C".into(), vec3(1.0, 0.0, 0.0)));
        let err = flexible_body("b", &data).unwrap_err().to_string();
        assert!(
            err.contains("mode 1 has 0 shapes for 1 child ports"),
            "{err}"
        );
        assert_eq!(short(-3.2000000001), "-3.2");
    }
}
