//! Local 6-DOF spring-damper between a child point `C` and a parent point
//! `P`, centred at `O` (BLOCKS.md section 3): used to close loops of bodies
//! and to model flexible hinges.
//!
//! State `[delta; deltad]` (12, or `2k` on `k` components): `delta` is the small relative displacement
//! twist at `O` (m, rad) of the child's point over the parent's,
//! `deltadd = tau_OC Xdd_C - tau_OP Xdd_P`, `f = K delta + D deltad` the
//! wrench at `O` that the spring transmits. Both ports take an acceleration
//! in and give the wrench the spring applies on that body:
//! `W_{s/.,C} = -tau_OC^T f`, `W_{s/.,P} = tau_OP^T f`.
//! Inputs `[block.C.Xdd(1..6); block.P.Xdd(1..6)]`, outputs
//! `[block.C.W(1..6); block.P.W(1..6)]`.

use nalgebra::{DMatrix, Matrix6};

use super::{accel_names, block_error, wrench_names, Vec3};
use crate::error::Result;
use crate::kinematics::{difference, placed_identity, tau_lft};
use crate::lft::{matrix, nominal_matrix, Lft, Value};
use crate::linalg::symmetric_eigenvalues;

/// A 6x6 matrix of parameter-dependent entries (row-major).
pub type Mat6 = [[Value; 6]; 6];

/// Data of a spring-damper. Every datum is in one frame (that of `K` and
/// `D`), in which both ports' twists and wrenches are expressed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringDamperData {
    /// Centre `O` (m).
    pub center: Vec3,
    /// Child attachment point `C` (m).
    pub child_point: Vec3,
    /// Parent attachment point `P` (m).
    pub parent_point: Vec3,
    /// Stiffness `K` at `O` (N/m, N/rad, N m/m, N m/rad by block), symmetric positive semi-definite.
    pub stiffness: Mat6,
    /// Damping `D` at `O` (same units times s), symmetric positive semi-definite.
    pub damping: Mat6,
}

impl SpringDamperData {
    /// Checks the data of block `block` for a spring acting on the twist
    /// components `components` (0..6): `K` and `D` symmetric positive
    /// semi-definite at the nominal, between 1 and 6 components, no entry
    /// of `K` or `D` outside them. The points are checked when transported.
    pub(crate) fn validate(&self, block: &str, components: &[usize]) -> Result<()> {
        check_psd(block, "stiffness K", &self.stiffness)?;
        check_psd(block, "damping D", &self.damping)?;
        let k = components.len();
        if k == 0 || components.iter().any(|&c| c >= 6) {
            return Err(block_error(
                block,
                format!("components {components:?}: give between 1 and 6 of 0..6"),
            ));
        }
        for (what, m) in [
            ("stiffness K", &self.stiffness),
            ("damping D", &self.damping),
        ] {
            for (i, row) in m.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    let outside = !components.contains(&i) || !components.contains(&j);
                    if outside && *v != Value::Number(0.0) {
                        return Err(block_error(
                            block,
                            format!(
                                "{what} has entry ({}, {}) outside the components the spring acts on",
                                i + 1,
                                j + 1
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Symmetric positive semi-definite at the nominal (to 1e-9 of its norm).
fn check_psd(block: &str, what: &str, m: &Mat6) -> Result<()> {
    let d = nominal_matrix(&rows(m))?;
    if d.iter().any(|x| !x.is_finite()) {
        return Err(block_error(block, format!("{what} has non-finite entries")));
    }
    let scale = d.norm();
    let asym = (&d - d.transpose()).norm();
    if asym > 1e-9 * scale {
        return Err(block_error(
            block,
            format!("{what} is not symmetric (|M - M^T| = {asym:e})"),
        ));
    }
    let smallest = symmetric_eigenvalues(&d, &format!("block `{block}`: {what}"))?
        .first()
        .copied()
        .unwrap_or(0.0);
    if smallest < -1e-9 * scale {
        return Err(block_error(
            block,
            format!("{what} is not positive semi-definite (smallest eigenvalue {smallest})"),
        ));
    }
    Ok(())
}

fn rows(m: &Mat6) -> Vec<Vec<Value>> {
    m.iter().map(|r| r.to_vec()).collect()
}

/// A 6x6 matrix of numbers as values.
pub fn numbers6(m: &Matrix6<f64>) -> Mat6 {
    std::array::from_fn(|i| std::array::from_fn(|j| Value::Number(m[(i, j)])))
}

/// A diagonal 6x6 matrix of values.
pub fn diagonal6(d: &[Value; 6]) -> Mat6 {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            if i == j {
                d[i].clone()
            } else {
                Value::Number(0.0)
            }
        })
    })
}

/// `tau_AB^T = [[I3, 0], [-[AB]x, I3]]` as a 6x6 static LFT.
fn tau_transposed_lft(ab: &Vec3) -> Result<Lft> {
    let z = Value::Number(0.0);
    // -[AB]x = [[0, z, -y], [-z, 0, x], [y, -x, 0]].
    let minus_skew = [
        [z.clone(), ab[2].clone(), ab[1].negated()?],
        [ab[2].negated()?, z.clone(), ab[0].clone()],
        [ab[1].clone(), ab[0].negated()?, z],
    ];
    let entries: Vec<Vec<Value>> = (0..6)
        .map(|i| {
            (0..6)
                .map(|j| match (i < 3, j < 3) {
                    (false, true) => minus_skew[i - 3][j].clone(),
                    _ => Value::Number(if i == j { 1.0 } else { 0.0 }),
                })
                .collect()
        })
        .collect();
    matrix(&entries)
}

/// The spring-damper block (12 states): [`spring_damper_on`] all six components.
pub fn spring_damper(block: &str, data: &SpringDamperData) -> Result<Lft> {
    spring_damper_on(block, data, &[0, 1, 2, 3, 4, 5])
}

/// The spring-damper acting on the components `components` of the relative
/// twist at `O` only (indices 0..6: x, y, z translations, then rotations),
/// `S` their selection: state `[S delta; S deltad]` (`2k` for `k`
/// components), `f = S^T (K_S S delta + D_S S deltad)` with `K_S = S K S^T`
/// and `D_S = S D S^T`. The other components carry no force, so their
/// relative motion needs no state; the rows and columns of `K` and `D`
/// outside `components` must be zero. `K` and `D` are checked symmetric
/// positive semi-definite at the nominal; each parameter-dependent entry
/// enters once (twice for a symmetric pair). The states are named locally
/// by their index `1..2k`.
pub fn spring_damper_on(block: &str, data: &SpringDamperData, components: &[usize]) -> Result<Lft> {
    data.validate(block, components)?;
    let k = components.len();
    let oc = difference(&data.child_point, &data.center)?;
    let op = difference(&data.parent_point, &data.center)?;
    let mut select = DMatrix::zeros(k, 6);
    for (row, &c) in components.iter().enumerate() {
        select[(row, c)] = 1.0;
    }
    let s = Lft::constant(select.clone())?;
    let st = Lft::constant(select.transpose())?;
    // Columns of the static matrix: [S delta; S deltad; Xdd_C; Xdd_P] (2k + 12).
    let n = 2 * k + 12;
    let state = Lft::constant(placed_identity(2 * k, n, 0, 0, 2 * k))?;
    let accel_c = Lft::constant(placed_identity(6, n, 0, 2 * k, 6))?;
    let accel_p = Lft::constant(placed_identity(6, n, 0, 2 * k + 6, 6))?;
    let pick = |m: &Mat6, i: usize| -> Vec<Value> {
        components.iter().map(|&j| m[i][j].clone()).collect()
    };
    let kd_rows: Vec<Vec<Value>> = components
        .iter()
        .map(|&i| {
            let mut r = pick(&data.stiffness, i);
            r.extend(pick(&data.damping, i));
            r
        })
        .collect();
    // f_S = [K_S, D_S] [S delta; S deltad], carried to each port through S^T.
    let f = (matrix(&kd_rows)? * state).build()?;
    let kinematics = (&s * (tau_lft(&oc)? * accel_c - tau_lft(&op)? * accel_p)).build()?;
    // [W_C; W_P] = [-tau_OC^T; tau_OP^T] S^T f_S, with f_S built once.
    let spread = ((-tau_transposed_lft(&oc)?)
        .build()?
        .stack_outputs(&tau_transposed_lft(&op)?)?
        * st)
        .build()?;
    let wrenches = (spread * f).build()?;
    let rates = Lft::constant(placed_identity(k, n, 0, k, k))?;
    let abcd = rates.stack_outputs(&kinematics)?.stack_outputs(&wrenches)?;
    let mut inputs = accel_names(block, "C");
    inputs.extend(accel_names(block, "P"));
    let mut outputs = wrench_names(block, "C");
    outputs.extend(wrench_names(block, "P"));
    let states = (1..=2 * k).map(|i| i.to_string()).collect();
    Lft::with_states(&abcd, 2 * k)?
        .reduce(None)?
        .model
        .renamed(inputs, outputs)?
        .with_state_names(states)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blocks::vec3;
    use num_complex::Complex64;

    /// Both ports at the origin, the spring centred at `O = (0, 0, h)`,
    /// `K = k I6`, no damping. A unit harmonic acceleration of the child
    /// along `x` displaces it by `-1 / w^2`; the spring pushes it back with
    /// the force `q = k / w^2` along `x` applied at `O`, whose moment about
    /// the child's point is `CO x F = (0, h q, 0)`; the parent takes the
    /// opposite wrench (about the same point).
    #[test]
    fn spring_force_and_its_moment_about_the_ports() {
        let (k, h) = (400.0, 0.25);
        let data = SpringDamperData {
            center: vec3(0.0, 0.0, h),
            child_point: vec3(0.0, 0.0, 0.0),
            parent_point: vec3(0.0, 0.0, 0.0),
            stiffness: numbers6(&(Matrix6::identity() * k)),
            damping: numbers6(&Matrix6::zeros()),
        };
        let ss = spring_damper("s", &data).unwrap().nominal().unwrap();
        for w in [0.5, 4.0] {
            let g = ss.freqresp(&[w]).unwrap().response[0].clone();
            let q = k / (w * w);
            let child = [q, 0.0, 0.0, 0.0, h * q, 0.0];
            for (i, &expected) in child.iter().enumerate() {
                let tol = 1e-12 * q * (1.0 + h);
                assert!(
                    (g[(i, 0)] - Complex64::from(expected)).norm() < tol,
                    "W_C({i})"
                );
                assert!(
                    (g[(6 + i, 0)] + Complex64::from(expected)).norm() < tol,
                    "W_P({i})"
                );
            }
        }
    }

    #[test]
    fn indefinite_stiffness_and_stray_entries_are_refused() {
        let mut bad = Matrix6::identity();
        bad[(2, 2)] = -1.0;
        let data = SpringDamperData {
            center: vec3(0.0, 0.0, 0.0),
            child_point: vec3(0.0, 0.0, 0.0),
            parent_point: vec3(0.0, 0.0, 0.0),
            stiffness: numbers6(&bad),
            damping: numbers6(&Matrix6::zeros()),
        };
        let e = spring_damper("s", &data).unwrap_err().to_string();
        assert!(e.contains("positive semi-definite"), "{e}");
        let data = SpringDamperData {
            stiffness: numbers6(&Matrix6::identity()),
            ..data
        };
        let e = spring_damper_on("s", &data, &[0, 1])
            .unwrap_err()
            .to_string();
        assert!(e.contains("outside the components"), "{e}");
    }
}
