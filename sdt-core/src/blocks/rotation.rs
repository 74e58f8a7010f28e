//! DCM blocks (BLOCKS.md sections 2 and 3): 3x3 and 6x6 rotations about a
//! unit axis, direct or transposed, with the angle a number, an angle
//! parameter (LFT in `sigma = tan(theta / 4)`) or a runtime value (exact
//! `cos`/`sin`, for simulation); the constant 6x6 rotation of a given DCM.
//!
//! Convention (BLOCKS.md section 1): `P_ab` has for columns the unit vectors
//! of `R_b` written in `R_a`, so `u|a = P_ab u|b`. `P_v(theta)` rotates by
//! `theta` about `v`: it is the `P_ab` of a frame `R_b` obtained by turning
//! `R_a` by `theta` about `v`.

use nalgebra::{DMatrix, Matrix2x3, Matrix3, Matrix3x2, Vector3};

use super::{block_error, Angle, UnitAxis};
use crate::error::{Error, Result};
use crate::kinematics::{dense, plane_basis, skew};
use crate::lft::{Lft, Parameter};
use crate::FeedbackSign;

/// Tolerance of [`check_dcm`] on `|P^T P - I|` and `|det P - 1|`.
pub const DCM_TOL: f64 = 1e-9;

impl UnitAxis {
    /// The `x` axis `[1, 0, 0]`.
    pub fn x() -> UnitAxis {
        UnitAxis(Vector3::x())
    }
    /// The `y` axis `[0, 1, 0]`.
    pub fn y() -> UnitAxis {
        UnitAxis(Vector3::y())
    }
    /// The `z` axis `[0, 0, 1]` ("rotation about z").
    pub fn z() -> UnitAxis {
        UnitAxis(Vector3::z())
    }
}

/// The exact rotation `P_v(theta)` (Rodrigues: `I + sin theta K + (1 - cos theta) K^2`,
/// `K = [v]x`), `theta` in rad: the form for an angle known at run time.
pub fn dcm(axis: &UnitAxis, theta: f64) -> Matrix3<f64> {
    let k = skew(&axis.vector());
    Matrix3::identity() + k * theta.sin() + k * k * (1.0 - theta.cos())
}

/// Checks that `p` is a rotation: finite, `|P^T P - I|_F <= 1e-9` and
/// `|det P - 1| <= 1e-9`; an error naming `block` otherwise.
pub fn check_dcm(block: &str, p: &Matrix3<f64>) -> Result<()> {
    if p.iter().any(|x| !x.is_finite()) {
        return Err(block_error(block, "the DCM has non-finite entries"));
    }
    let ortho = (p.transpose() * p - Matrix3::identity()).norm();
    if ortho > DCM_TOL {
        return Err(block_error(
            block,
            format!("the DCM is not orthonormal (|P^T P - I| = {ortho:e})"),
        ));
    }
    let det = p.determinant();
    if (det - 1.0).abs() > DCM_TOL {
        return Err(block_error(
            block,
            format!("the DCM has determinant {det}, not +1 (a reflection is not a rotation)"),
        ));
    }
    Ok(())
}

/// The 3x3 rotation `P_v(theta)` (or its transpose `P_v(-theta)` when
/// `transposed`): a constant for a fixed angle, an LFT in
/// `sigma = tan(p / 4)` with 4 occurrences for an angle `±p + c`.
pub fn rotation3(axis: &UnitAxis, angle: &Angle, transposed: bool) -> Result<Lft> {
    match angle {
        Angle::Fixed(theta) => {
            let theta = if transposed { -theta } else { *theta };
            Lft::constant(dense(&dcm(axis, checked_angle(theta)?)))
        }
        Angle::Param {
            parameter,
            negated,
            offset,
        } => {
            // theta = s p + c with s = ±1; the transpose is P_v(-theta).
            // Rotations about one axis commute, so P_v(s p + c) = P_v(c) P_{s v}(p):
            // the offset is a constant factor and the sign turns the axis.
            let s = if *negated != transposed { -1.0 } else { 1.0 };
            let c = if transposed { -offset } else { *offset };
            let turned = UnitAxis(axis.vector() * s);
            let varying = half_turn(&turned, parameter)?;
            let square = (&varying * &varying).build()?;
            let full = (Lft::constant(dense(&dcm(axis, checked_angle(c)?)))? * square).build()?;
            Ok(full.reduce(None)?.model)
        }
    }
}

/// The 6x6 rotation `diag(P, P)` of twists and wrenches, `P = P_v(theta)`
/// (or its transpose): 8 occurrences of an angle parameter.
pub fn rotation6(axis: &UnitAxis, angle: &Angle, transposed: bool) -> Result<Lft> {
    let p = rotation3(axis, angle, transposed)?;
    p.append(&p)
}

/// The constant 6x6 rotation `diag(P, P)` of a given 3x3 DCM, checked by
/// [`check_dcm`].
pub fn rotation6_from_dcm(p: &Matrix3<f64>) -> Result<Lft> {
    check_dcm("DCM", p)?;
    Lft::constant(diag6(p))
}

/// `diag(P, P)` as a dense 6x6 matrix.
pub fn diag6(p: &Matrix3<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(6, 6);
    m.view_mut((0, 0), (3, 3)).copy_from(p);
    m.view_mut((3, 3), (3, 3)).copy_from(p);
    m
}

fn checked_angle(theta: f64) -> Result<f64> {
    if theta.is_finite() {
        Ok(theta)
    } else {
        Err(Error::numerical(
            "rotation",
            format!("angle {theta} is not finite"),
        ))
    }
}

/// `C(sigma) = (I - sigma K)^-1 (I + sigma K)`, the rotation by `theta / 2`
/// about `v`, with 2 occurrences of `sigma`. With the rank-2 factorisation
/// `K = U V^T` (`U = [b, -a]`, `V = [a, b]`, `a, b` completing `v` to a
/// right-handed orthonormal basis) and the push-through identity,
/// `C = I + 2 (I - sigma K)^-1 sigma K = I + 2 U sigma (I2 - sigma V^T U)^-1 V^T`;
/// `V^T U = [[0, -1], [1, 0]]`, so `I2 - sigma V^T U` is never singular.
fn half_turn(axis: &UnitAxis, parameter: &Parameter) -> Result<Lft> {
    if !parameter.is_angle() {
        return Err(Error::Parameter {
            name: parameter.name().to_string(),
            reason: "a rotation needs an angle parameter (LFT variable tan(theta/4))".into(),
        });
    }
    let (a, b) = plane_basis(&axis.vector());
    let u = Matrix3x2::from_columns(&[b, -a]);
    let vt: Matrix2x3<f64> = Matrix3x2::from_columns(&[a, b]).transpose();
    let sigma2 = (Lft::parameter(parameter) * Lft::constant(DMatrix::identity(2, 2))?).build()?;
    let vtu = Lft::constant(dense(&(vt * u)))?;
    // y = (I - sigma V^T U)^-1 sigma r: the loop r + V^T U y around sigma I2.
    let resolvent = sigma2.feedback(&vtu, FeedbackSign::Positive)?;
    (Lft::constant(DMatrix::identity(3, 3))?
        + Lft::constant(dense(&(u * 2.0)))? * resolvent * Lft::constant(dense(&vt))?)
    .build()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lft::Range;

    #[test]
    fn plane_basis_is_right_handed() {
        for v in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
            Vector3::new(-1.0, 0.0, 0.0),
        ] {
            let (a, b) = plane_basis(&v);
            assert!((a.cross(&b) - v).norm() < 1e-15);
            assert!(a.dot(&v).abs() < 1e-15 && (a.norm() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn half_turn_is_the_half_angle_rotation() {
        let pi = std::f64::consts::PI;
        let p = Parameter::angle("t", 0.0, Range::Interval(-pi, pi)).unwrap();
        let axis = UnitAxis(Vector3::new(1.0, -2.0, 0.5).normalize());
        let c = half_turn(&axis, &p).unwrap();
        assert_eq!(c.delta_size(), 2);
        let theta = 1.234;
        let at = c.eval(&[("t", theta)]).unwrap();
        assert!((at.d() - dense(&dcm(&axis, theta / 2.0))).norm() < 1e-14);
    }

    #[test]
    fn a_plain_parameter_is_not_an_angle() {
        let p = Parameter::new("m", 1.0, Range::PlusMinus(0.1)).unwrap();
        let angle = Angle::Param {
            parameter: p,
            negated: false,
            offset: 0.0,
        };
        assert!(rotation3(&UnitAxis::z(), &angle, false).is_err());
    }
}
