//! Revolute joint, with or without a configuration angle, and the joint
//! mechanism (hinge stiffness and damping) of BLOCKS.md section 3.
//!
//! The joint sits between a parent (port `parent`: twist in, wrench applied
//! on the parent out) and a child (port `child`: wrench applied by the child
//! in, twist out), plus the joint channels `Cm` (driving torque in, N m) and
//! `thdd` (relative angular acceleration out, rad/s^2). Channels:
//! inputs `[block.child.W(1..6); block.parent.Xdd(1..6); block.Cm]`,
//! outputs `[block.child.Xdd(1..6); block.parent.W(1..6); block.thdd]`.

use nalgebra::{DMatrix, Matrix3};

use super::rotation::{check_dcm, diag6, rotation6};
use super::{accel_names, check_non_negative, check_positive, wrench_names, Angle, UnitAxis};
use crate::error::Result;
use crate::kinematics::axis_twist;
use crate::lft::{matrix, Lft, Value};

/// Data of a revolute joint.
#[derive(Debug, Clone, PartialEq)]
pub struct RevoluteData {
    /// Joint axis `v` (unit, parent frame).
    pub axis: UnitAxis,
    /// Output-shaft inertia `J_m` about the axis (kg m^2), positive: the
    /// rotor rigidly attached to the child side.
    pub shaft_inertia: Value,
}

/// Data of a joint mechanism `Cm = Cd - k theta - c thetad`.
#[derive(Debug, Clone, PartialEq)]
pub struct MechanismData {
    /// Hinge stiffness `k` (N m/rad), not negative.
    pub stiffness: Value,
    /// Hinge damping `c` (N m s/rad), not negative.
    pub damping: Value,
}

impl RevoluteData {
    /// Checks the data of block `block`: a positive shaft inertia over its
    /// range (the axis is a [`UnitAxis`], checked when built).
    pub(crate) fn validate(&self, block: &str) -> Result<()> {
        check_positive(block, "shaft inertia J_m", &self.shaft_inertia)
    }
}

impl MechanismData {
    /// Checks the data of block `block`: stiffness and damping not negative
    /// over their ranges.
    pub(crate) fn validate(&self, block: &str) -> Result<()> {
        check_non_negative(block, "hinge stiffness k", &self.stiffness)?;
        check_non_negative(block, "hinge damping c", &self.damping)
    }
}

/// Joint channel names: inputs `[child.W; parent.Xdd; Cm]`, outputs `[child.Xdd; parent.W; thdd]`.
fn joint_names(block: &str) -> (Vec<String>, Vec<String>) {
    let mut inputs = wrench_names(block, "child");
    inputs.extend(accel_names(block, "parent"));
    inputs.push(format!("{block}.Cm"));
    let mut outputs = accel_names(block, "child");
    outputs.extend(wrench_names(block, "parent"));
    outputs.push(format!("{block}.thdd"));
    (inputs, outputs)
}

/// The revolute joint in the parent frame (BLOCKS.md section 3), static,
/// `e = [0; v]`, `T` the torque of the child's wrench:
/// `thdd = (Cm + v^T T) / J_m - e^T Xdd_in`, `Xdd_out = Xdd_in + e thdd`,
/// `W_{r/.,P} = W_{./r,P} - e (Cm + v^T T)`. `J_m` occurs once (through `1 / J_m`).
pub fn revolute_joint(block: &str, data: &RevoluteData) -> Result<Lft> {
    data.validate(block)?;
    let e = axis_twist(&data.axis.vector());
    let projector = DMatrix::identity(6, 6) - &e * e.transpose();
    // y = M0 u + L (1 / J_m) R u with R u = e^T W + Cm, the torque that drives the shaft.
    let mut m0 = DMatrix::zeros(13, 13);
    m0.view_mut((0, 6), (6, 6)).copy_from(&projector);
    m0.view_mut((6, 0), (6, 6)).copy_from(&projector);
    m0.view_mut((6, 12), (6, 1)).copy_from(&(-&e));
    m0.view_mut((12, 6), (1, 6)).copy_from(&(-e.transpose()));
    let mut l = DMatrix::zeros(13, 1);
    l.view_mut((0, 0), (6, 1)).copy_from(&e);
    l[12] = 1.0;
    let mut r = DMatrix::zeros(1, 13);
    r.view_mut((0, 0), (1, 6)).copy_from(&e.transpose());
    r[12] = 1.0;
    let inverse_inertia = (1.0 / data.shaft_inertia.to_lft()?).build()?;
    let joint =
        (Lft::constant(m0)? + Lft::constant(l)? * inverse_inertia * Lft::constant(r)?).build()?;
    finish(block, joint)
}

/// The revolute joint with its child side in the child frame `R_a`:
/// `W_{./r}|p = diag(P, P) W_{./r}|a`, `Xdd_out|a = diag(P^T, P^T) Xdd_out|p`,
/// `P = P_v(theta) R0` (`v` in the parent frame, `R0` the child frame's
/// orientation at `theta = 0`, checked as a DCM). An angle parameter occurs
/// 16 times (two 6x6 rotations).
pub fn revolute_joint_configured(
    block: &str,
    data: &RevoluteData,
    angle: &Angle,
    orientation: &Matrix3<f64>,
) -> Result<Lft> {
    check_dcm(block, orientation)?;
    let joint = revolute_joint(block, data)?;
    let to_parent =
        (rotation6(&data.axis, angle, false)? * Lft::constant(diag6(orientation))?).build()?;
    let to_child = (Lft::constant(diag6(&orientation.transpose()))?
        * rotation6(&data.axis, angle, true)?)
    .build()?;
    let rest = Lft::constant(DMatrix::identity(7, 7))?;
    let configured = (to_child.append(&rest)? * joint * to_parent.append(&rest)?).build()?;
    finish(block, configured)
}

/// The joint mechanism: inputs `[block.thdd; block.Cd]`, output `[block.Cm]`,
/// state `[theta; thetad]` (the deviation from the configuration angle, rad
/// and rad/s) integrated from `thdd`: `Cm = Cd - k theta - c thetad`.
/// The states are named locally `theta`, `theta_dot`.
pub fn joint_mechanism(block: &str, data: &MechanismData) -> Result<Lft> {
    data.validate(block)?;
    let n = |x: f64| Value::Number(x);
    // Rows [thetad; thetadd; Cm], columns [theta; thetad; thdd; Cd].
    let abcd = matrix(&[
        vec![n(0.0), n(1.0), n(0.0), n(0.0)],
        vec![n(0.0), n(0.0), n(1.0), n(0.0)],
        vec![
            data.stiffness.negated()?,
            data.damping.negated()?,
            n(0.0),
            n(1.0),
        ],
    ])?;
    let mech = Lft::with_states(&abcd, 2)?
        .renamed(
            vec![format!("{block}.thdd"), format!("{block}.Cd")],
            vec![format!("{block}.Cm")],
        )?
        .with_state_names(vec!["theta".into(), "theta_dot".into()])?;
    Ok(mech.reduce(None)?.model)
}

/// Closes a joint mechanism on any model whose last input is a joint
/// torque `Cm` and last output the joint's `thdd` (a revolute joint, a body
/// with a revolute joint): `thdd` drives the mechanism, whose `Cm` drives the
/// joint; the mechanism's `Cd` replaces `Cm` as the last input (named
/// `block.Cd`) and `thdd` stays the last output. Adds 2 states, last,
/// named locally `theta`, `theta_dot` (the other states keep their names).
pub fn with_mechanism(block: &str, jointed: &Lft, data: &MechanismData) -> Result<Lft> {
    let mech = joint_mechanism(block, data)?;
    let (nu, ny) = (jointed.nu(), jointed.ny());
    // A second copy of thdd feeds the mechanism; the first stays an output.
    let outputs: Vec<usize> = (0..ny).chain(std::iter::once(ny - 1)).collect();
    let doubled = jointed.select(&(0..nu).collect::<Vec<_>>(), &outputs)?;
    // The star keeps the joint's other inputs, then the mechanism's Cd. The
    // loop is closed on external channels: only the mechanism's own
    // occurrences (a parametric stiffness or damping) are new to reduce.
    let names: Vec<&str> = mech.blocks().iter().map(|b| b.parameter.name()).collect();
    doubled.star(&mech, 1, 1)?.reduce_blocks(&names)
}

/// The revolute joint with configuration and its mechanism (the assembly
/// of a `mechanism = {...}` joint): inputs `[child.W; parent.Xdd; Cd]`,
/// outputs `[child.Xdd; parent.W; thdd]`, 2 states.
pub fn revolute_with_mechanism(
    block: &str,
    data: &RevoluteData,
    mechanism: &MechanismData,
    angle: &Angle,
    orientation: &Matrix3<f64>,
) -> Result<Lft> {
    let joint = revolute_joint_configured(block, data, angle, orientation)?;
    with_mechanism(block, &joint, mechanism)
}

fn finish(block: &str, joint: Lft) -> Result<Lft> {
    let (inputs, outputs) = joint_names(block);
    joint.reduce(None)?.model.renamed(inputs, outputs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use num_complex::Complex64;

    fn axis() -> UnitAxis {
        UnitAxis::new(Vector3::new(2.0, -1.0, 2.0) / 3.0, "v")
            .unwrap()
            .0
    }

    /// A motor torque `Cm` on a free shaft of inertia `J_m` (parent held,
    /// child free) accelerates it at `Cm / J_m` about `v`; the stator
    /// takes the reaction `-Cm v` (Newton's third law), and the child
    /// turns with the shaft.
    #[test]
    fn motor_torque_accelerates_the_shaft_and_reacts_on_the_stator() {
        let j_m = 0.04;
        let data = RevoluteData {
            axis: axis(),
            shaft_inertia: j_m.into(),
        };
        let d = revolute_joint("j", &data)
            .unwrap()
            .nominal()
            .unwrap()
            .d()
            .clone();
        let v = axis().vector();
        assert!((d[(12, 12)] - 1.0 / j_m).abs() < 1e-12 / j_m);
        for i in 0..3 {
            assert!((d[(9 + i, 12)] + v[i]).abs() < 1e-15, "reaction torque");
            assert!(d[(6 + i, 12)].abs() < 1e-15, "no reaction force");
            assert!(
                (d[(3 + i, 12)] - v[i] / j_m).abs() < 1e-12 / j_m,
                "child rate"
            );
        }
    }

    /// The shaft on a hinge of stiffness `k` and damping `c`, parent held:
    /// `J_m theta'' + c theta' + k theta = Cd`, poles the roots of
    /// `J_m s^2 + c s + k`, whatever the configuration angle.
    #[test]
    fn hinge_poles_are_the_roots_of_the_characteristic_polynomial() {
        let (j_m, k, c) = (0.04, 9.0, 0.05);
        let data = RevoluteData {
            axis: axis(),
            shaft_inertia: j_m.into(),
        };
        let mech = MechanismData {
            stiffness: k.into(),
            damping: c.into(),
        };
        let orientation = crate::blocks::rotation::dcm(&UnitAxis::x(), 0.3);
        let lft =
            revolute_with_mechanism("j", &data, &mech, &Angle::Fixed(0.7), &orientation).unwrap();
        let mut poles = lft.nominal().unwrap().poles().unwrap();
        poles.sort_by(|a, b| a.im.total_cmp(&b.im));
        let re = -c / (2.0 * j_m);
        let im = (k / j_m - re * re).sqrt();
        let scale = (k / j_m).sqrt();
        assert!((poles[0] - Complex64::new(re, -im)).norm() < 1e-12 * scale);
        assert!((poles[1] - Complex64::new(re, im)).norm() < 1e-12 * scale);
    }
}
