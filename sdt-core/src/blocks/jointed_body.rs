//! Bodies with a revolute joint at their parent port (BLOCKS.md section 3):
//! the joint needs no shaft inertia, because the body's own inertia about
//! the axis carries the joint torque.
//!
//! The body's twist at `P` (body frame) is the parent's, rotated into the
//! body frame, plus the joint rate: `Xdd_b = X + e thdd`,
//! `X = diag(P^T, P^T) Xdd_parent`, `e = [0; P^T v]` (the axis in the body
//! frame, `P^T v = R0^T v` whatever the angle). With `W = D Xdd_b` the
//! wrench of the parent on the body and `Cm = e^T W` its axial part,
//! `[W; Cm] = [[D, D e], [e^T D, e^T D e]] [X; thdd]`; inverting the `Cm`
//! channel gives `thdd` from `Cm` through the residual inertia about the
//! axis `e^T D_res e`, which must be positive.

use nalgebra::{DMatrix, Matrix3};

use super::rotation::{check_dcm, diag6, rotation6};
use super::{accel_names, block_error, wrench_names, Angle, UnitAxis};
use crate::error::{Error, Result};
use crate::kinematics::{axis_twist, placed_identity};
use crate::lft::Lft;

/// Relative size (to the body's residual mass) below which the residual
/// inertia about the axis counts as zero.
pub const SINGULAR_AXIS_TOL: f64 = 1e-12;

/// Checks the inputs of block `block`: `body` has as many inputs as
/// outputs, at least 6 (its parent port last), and `orientation` is a DCM
/// ([`check_dcm`]). The axis is a [`UnitAxis`], checked when built; the
/// residual inertia about the axis is checked once the joint is formed.
fn validate(block: &str, body: &Lft, orientation: &Matrix3<f64>) -> Result<()> {
    let n = body.nu();
    if n < 6 || body.ny() != n {
        return Err(block_error(
            block,
            format!(
                "a body with a parent port needs as many inputs as outputs, at least 6 (got {} inputs, {} outputs)",
                n,
                body.ny()
            ),
        ));
    }
    check_dcm(block, orientation)
}

/// Puts a revolute joint at the parent port of `body`.
///
/// `body` is any TITOP body whose last 6 inputs/outputs are its parent port
/// (`Xdd_P` in, `W_{b/.,P}` out, body frame) and whose earlier channels are
/// child ports (kept as they are, names included). The joint's axis
/// `axis_parent` is in the parent frame, the child frame is
/// `P = P_v(theta) R0` with `R0 = orientation` (checked as a DCM) and
/// `theta = angle`. Result: inputs `[child W...; block.parent.Xdd(1..6)
/// (parent frame); block.Cm]`, outputs `[child Xdd...; block.parent.W(1..6)
/// = W_{b/.,P}|p; block.thdd]`; an angle parameter occurs at most 16 times.
///
/// Errors (`Error::Block`) if the residual inertia about the axis
/// `e^T D_res e` is not positive: such a body needs a `revolute_joint` with
/// a shaft inertia.
pub fn with_revolute_joint(
    block: &str,
    body: &Lft,
    axis_parent: &UnitAxis,
    angle: &Angle,
    orientation: &Matrix3<f64>,
) -> Result<Lft> {
    validate(block, body, orientation)?;
    let n = body.nu();
    let e = axis_twist(&(orientation.transpose() * axis_parent.vector()));
    let augmented = joint_rate_form(body, &e)?;
    check_residual_inertia(block, &augmented)?;
    let inverted = augmented.invio(&[n]).map_err(|err| match err {
        Error::Singular { .. } => singular_axis(block, "the feed-through cannot be inverted"),
        other => other,
    })?;
    let rotated = rotated_to_parent(&inverted, axis_parent, angle, orientation)?;
    let mut inputs = body.inputs()[..n - 6].to_vec();
    inputs.extend(accel_names(block, "parent"));
    inputs.push(format!("{block}.Cm"));
    let mut outputs = body.outputs()[..n - 6].to_vec();
    outputs.extend(wrench_names(block, "parent"));
    outputs.push(format!("{block}.thdd"));
    // Only the angle's occurrences are new: the body's were reduced with it.
    let reduced = match angle {
        Angle::Param { parameter, .. } => rotated.reduce_blocks(&[parameter.name()])?,
        Angle::Fixed(_) => rotated,
    };
    reduced.renamed(inputs, outputs)
}

/// `[child W; X; thdd] -> [child Xdd; W; Cm]` in the body frame:
/// `Xdd_b = X + e thdd` into the body, `W = -W_{b/.,P}`, `Cm = e^T W` out.
fn joint_rate_form(body: &Lft, e: &DMatrix<f64>) -> Result<Lft> {
    let n = body.nu();
    let mut into = placed_identity(n, n + 1, 0, 0, n);
    into.view_mut((n - 6, n), (6, 1)).copy_from(e);
    let mut out = placed_identity(n + 1, n, 0, 0, n);
    out.view_mut((n - 6, n - 6), (6, 6))
        .copy_from(&(-DMatrix::identity(6, 6)));
    out.view_mut((n, n - 6), (1, 6))
        .copy_from(&(-e.transpose()));
    (Lft::constant(out)? * body * Lft::constant(into)?).build()
}

/// The feed-through `thdd -> Cm` at the nominal is `e^T D_res e`, the
/// residual inertia about the axis: it must be positive.
fn check_residual_inertia(block: &str, augmented: &Lft) -> Result<()> {
    let n = augmented.nu() - 1;
    let d = augmented.nominal_feedthrough()?;
    let axial = d[(n, n)];
    let scale = d.view((n - 6, n - 6), (6, 6)).norm();
    if axial.is_finite() && axial > SINGULAR_AXIS_TOL * scale {
        Ok(())
    } else {
        Err(singular_axis(
            block,
            &format!("residual inertia about the axis e^T D_res e = {axial:e} kg m^2"),
        ))
    }
}

fn singular_axis(block: &str, detail: &str) -> Error {
    block_error(
        block,
        format!(
            "the body's residual mass is singular about the joint axis ({detail}); \
             use a revolute_joint with a shaft inertia instead"
        ),
    )
}

/// `X = diag(P^T, P^T) Xdd_parent` in, `W_{b/.,P}|p = -diag(P, P) W` out,
/// `P = P_v(theta) R0`; child channels and the joint channel unchanged.
fn rotated_to_parent(
    inverted: &Lft,
    axis: &UnitAxis,
    angle: &Angle,
    orientation: &Matrix3<f64>,
) -> Result<Lft> {
    let children = inverted.nu() - 7;
    let to_body = (Lft::constant(diag6(&orientation.transpose()))? * rotation6(axis, angle, true)?)
        .build()?;
    let to_parent =
        (-(rotation6(axis, angle, false)? * Lft::constant(diag6(orientation))?)).build()?;
    let one = Lft::scalar(1.0)?;
    let around = |middle: Lft| -> Result<Lft> {
        let framed = middle.append(&one)?;
        if children == 0 {
            Ok(framed)
        } else {
            Lft::constant(DMatrix::identity(children, children))?.append(&framed)
        }
    };
    (around(to_parent)? * inverted * around(to_body)?).build()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blocks::rigid::{rigid_body, RigidBodyData};
    use crate::blocks::{vec3, Value};
    use nalgebra::Vector3;

    /// A rigid body on a revolute joint, parent held: the joint torque
    /// `Cm` accelerates it at `Cm / J_v`, `J_v = v^T (J_G + m (|r|^2 I -
    /// r r^T)) v` its inertia about the axis through `P` (parallel-axis
    /// theorem, `r = PG`), and the parent takes the axial torque `-Cm`.
    #[test]
    fn joint_torque_meets_the_inertia_about_the_axis() {
        let m = 12.0;
        let j_g = Matrix3::new(2.0, 0.1, -0.2, 0.1, 3.0, 0.3, -0.2, 0.3, 2.5);
        let (g, p) = (Vector3::new(0.4, -0.3, 0.2), Vector3::new(-0.5, 0.1, 0.3));
        let inertia = std::array::from_fn(|i| std::array::from_fn(|k| Value::Number(j_g[(i, k)])));
        let data = RigidBodyData {
            mass: m.into(),
            inertia,
            com: vec3(g.x, g.y, g.z),
            ports: vec![("P".into(), vec3(p.x, p.y, p.z))],
        };
        let body = rigid_body("b", &data, Some(0)).unwrap();
        let axis = UnitAxis::new(Vector3::new(1.0, 2.0, 2.0) / 3.0, "v")
            .unwrap()
            .0;
        let lft = with_revolute_joint("b", &body, &axis, &Angle::Fixed(0.6), &Matrix3::identity())
            .unwrap();
        let d = lft.nominal().unwrap().d().clone();
        let (v, r) = (axis.vector(), g - p);
        let j_p = j_g + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m;
        let j_v = v.dot(&(j_p * v));
        assert!(
            (d[(6, 6)] - 1.0 / j_v).abs() < 1e-12 / j_v,
            "{} vs {}",
            d[(6, 6)],
            1.0 / j_v
        );
        // The wrench on the parent is expressed in the parent frame, where
        // the axis is `v` whatever the angle.
        let axial: f64 = (0..3).map(|i| v[i] * d[(3 + i, 6)]).sum();
        assert!((axial + 1.0).abs() < 1e-12, "axial reaction {axial}");
    }
}
