//! The block library (BLOCKS.md section 3): each block is an LFT model whose
//! channels follow the TITOP port convention.
//!
//! Channel names: a port `P` of block `b` carries `b.P.W(1..6)` (wrench:
//! force N, torque N m about the port) and `b.P.Xdd(1..6)` (acceleration
//! twist: m/s^2, rad/s^2); a joint `j` carries `j.Cm` (torque, N m) and
//! `j.thdd` (relative angular acceleration, rad/s^2). A child port takes
//! `W` in and gives `Xdd` out; a parent port takes `Xdd` in and gives the
//! wrench the block applies on its parent. Channel order: child ports in
//! declaration order, then the parent port, then joint channels.
//!
//! Every scalar datum is a [`Value`]: a number or a parameter expression.
//! Admissibility (positive masses, physical inertias, damping in `[0, 1)`,
//! unit axes) is checked at the nominal and, where a datum's range is known,
//! at its bounds.
//!
//! # Shape of a block file
//!
//! Every block file reads in the same order:
//!
//! 1. its data struct(s), every field with its unit (SI, rad, rad/s);
//! 2. their validation, always named `validate`: a method of the data,
//!    `data.validate(block, ...)`, that returns the first violated rule as
//!    an error naming the block (`Error::Block`) and that the constructors
//!    call first. It returns `()`, or the checked numbers where the block
//!    derives them (beam, plate); the arguments after `block` are the
//!    context a rule needs (the parent port of a rigid body, the
//!    components of a spring-damper, the tolerances of a flexible body, the
//!    mode count of a superelement's damping). A file whose input is not a
//!    data struct has a free `validate` (jointed_body); the rotation blocks
//!    take an axis, checked when the [`UnitAxis`] is built, and a DCM,
//!    checked by [`rotation::check_dcm`];
//! 3. its LFT construction: the public block functions, then their private
//!    helpers;
//! 4. its physical tests (`#[cfg(test)] mod tests`), each against a fact
//!    found another way: a closed form, a mass matrix assembled by hand, a
//!    transfer function at one frequency.
//!
//! Helpers shared by several blocks live once: the admissibility checks
//! below, and in [`crate::kinematics`] the plane basis normal to an axis,
//! the twist direction `[0; v]` of a joint axis and the placed identity
//! blocks of selection and injection matrices.

pub mod beam;
pub mod flexible;
pub mod joint;
pub mod jointed_body;
pub mod plate;
pub mod rigid;
pub mod rotation;
pub mod slosh;
pub mod spring_damper;
pub mod spring_mass;
pub mod superelement;
pub mod wheel;

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::kinematics::{check_inertia, check_semidefinite_inertia};
use crate::lft::{nominal_matrix, Parameter, Value};

/// A point or vector of parameter-dependent coordinates (m).
pub type Vec3 = [Value; 3];
/// A 3x3 matrix of parameter-dependent entries (row-major).
pub type Mat3 = [[Value; 3]; 3];

/// Wrench channel names `block.port.W(1..6)`.
pub fn wrench_names(block: &str, port: &str) -> Vec<String> {
    (1..=6).map(|k| format!("{block}.{port}.W({k})")).collect()
}

/// Acceleration channel names `block.port.Xdd(1..6)`.
pub fn accel_names(block: &str, port: &str) -> Vec<String> {
    (1..=6)
        .map(|k| format!("{block}.{port}.Xdd({k})"))
        .collect()
}

/// The block error.
pub fn block_error(block: &str, reason: impl Into<String>) -> Error {
    Error::Block {
        block: block.to_string(),
        reason: reason.into(),
    }
}

/// A unit axis (dimensionless), checked when built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitAxis(Vector3<f64>);

impl UnitAxis {
    /// Tolerance on `|v| - 1` within which an axis is normalised with a warning.
    pub const NORMALISE_TOL: f64 = 1e-6;

    /// Checks `v`: a norm within 1e-12 of 1 is taken as it is; within
    /// [`NORMALISE_TOL`](Self::NORMALISE_TOL) it is normalised and a warning
    /// returned; otherwise (zero, non-finite, not unit) an error naming `what`.
    pub fn new(v: Vector3<f64>, what: &str) -> Result<(UnitAxis, Option<String>)> {
        let n = v.norm();
        if !n.is_finite() || n == 0.0 {
            return Err(Error::numerical(
                what,
                format!("axis {:?} is zero or not finite", v.as_slice()),
            ));
        }
        let dev = (n - 1.0).abs();
        if dev <= 1e-12 {
            Ok((UnitAxis(v / n), None))
        } else if dev <= Self::NORMALISE_TOL {
            Ok((
                UnitAxis(v / n),
                Some(format!(
                    "{what}: axis {:?} has norm {n}; normalised",
                    v.as_slice()
                )),
            ))
        } else {
            Err(Error::numerical(
                what,
                format!(
                    "axis {:?} has norm {n}, not 1 (more than {} off)",
                    v.as_slice(),
                    Self::NORMALISE_TOL
                ),
            ))
        }
    }

    /// The axis from azimuth and elevation (rad): `[cos el cos az, cos el sin az, sin el]`.
    pub fn from_azimuth_elevation(azimuth: f64, elevation: f64) -> Result<UnitAxis> {
        if !(azimuth.is_finite() && elevation.is_finite()) {
            return Err(Error::numerical(
                "axis from azimuth/elevation",
                format!("azimuth {azimuth} or elevation {elevation} is not finite"),
            ));
        }
        let (ce, se) = (elevation.cos(), elevation.sin());
        Ok(UnitAxis(Vector3::new(
            ce * azimuth.cos(),
            ce * azimuth.sin(),
            se,
        )))
    }

    /// The unit vector.
    pub fn vector(&self) -> Vector3<f64> {
        self.0
    }
}

/// A joint angle (rad): a number, or `sign * p + offset` with `p` an angle
/// parameter (MODEL_FORMAT.md: `p`, `-p`, `p + c`, `-p + c`).
#[derive(Debug, Clone, PartialEq)]
pub enum Angle {
    /// A fixed angle, rad.
    Fixed(f64),
    /// `(-1 if negated) * parameter + offset`, rad.
    Param {
        /// An angle parameter ([`Parameter::angle`]).
        parameter: Parameter,
        /// Whether the parameter enters with a minus sign.
        negated: bool,
        /// Constant offset, rad.
        offset: f64,
    },
}

impl Angle {
    /// The angle (rad) with the parameter at the value `values` give it
    /// (`(name, value)` pairs, rad), at its nominal if they do not.
    pub fn at(&self, values: &[(&str, f64)]) -> f64 {
        match self {
            Angle::Fixed(a) => *a,
            Angle::Param {
                parameter,
                negated,
                offset,
            } => {
                let p = values
                    .iter()
                    .find(|(n, _)| *n == parameter.name())
                    .map_or(parameter.nominal(), |&(_, v)| v);
                offset + if *negated { -p } else { p }
            }
        }
    }

    /// The angle at the parameter's nominal value (rad).
    pub fn nominal(&self) -> f64 {
        self.at(&[])
    }
}

/// A datum that must be positive over its range (mass, frequency, inertia, stiffness...).
pub fn check_positive(block: &str, what: &str, v: &Value) -> Result<()> {
    let (lo, _) = range_of(block, what, v)?;
    if lo > 0.0 {
        Ok(())
    } else {
        Err(block_error(
            block,
            format!("{what} must be positive (smallest value {lo})"),
        ))
    }
}

/// A datum that must be non-negative over its range (damping coefficient, stiffness that may vanish...).
pub fn check_non_negative(block: &str, what: &str, v: &Value) -> Result<()> {
    let (lo, _) = range_of(block, what, v)?;
    if lo >= 0.0 {
        Ok(())
    } else {
        Err(block_error(
            block,
            format!("{what} must not be negative (smallest value {lo})"),
        ))
    }
}

/// A damping ratio, which must lie in `[0, 1)` over its range.
pub fn check_damping_ratio(block: &str, what: &str, v: &Value) -> Result<()> {
    let (lo, hi) = range_of(block, what, v)?;
    if lo >= 0.0 && hi < 1.0 {
        Ok(())
    } else {
        Err(block_error(
            block,
            format!("{what} must lie in [0, 1) (range [{lo}, {hi}])"),
        ))
    }
}

/// The bounds of a value when known, else its nominal twice; errors if not finite.
fn range_of(block: &str, what: &str, v: &Value) -> Result<(f64, f64)> {
    let (lo, hi) = match v.bounds() {
        Some(b) => b,
        None => {
            let x = v.nominal()?;
            (x, x)
        }
    };
    if lo.is_finite() && hi.is_finite() {
        Ok((lo, hi))
    } else {
        Err(block_error(
            block,
            format!("{what} is not finite ({lo}, {hi})"),
        ))
    }
}

/// Nominal numbers of a 3-vector of values.
pub fn nominal_vec3(v: &Vec3) -> Result<Vector3<f64>> {
    Ok(Vector3::new(
        v[0].nominal()?,
        v[1].nominal()?,
        v[2].nominal()?,
    ))
}

/// Nominal numbers of a 3x3 matrix of values.
pub fn nominal_mat3(m: &Mat3) -> Result<Matrix3<f64>> {
    let rows: Vec<Vec<Value>> = m.iter().map(|r| r.to_vec()).collect();
    let d = nominal_matrix(&rows)?;
    Ok(Matrix3::from_fn(|i, j| d[(i, j)]))
}

/// An inertia at the centre of mass (kg m^2): symmetric positive definite
/// and satisfying the triangle inequality at the nominal. Over the
/// parameter box, a model description is checked by
/// [`crate::spec::admissible`]: a box corner may break the triangle
/// inequality (a warning there), so the block does not refuse it.
pub fn check_inertia_values(block: &str, j: &Mat3) -> Result<()> {
    let nominal = nominal_mat3(j)?;
    check_inertia(&nominal).map_err(|r| block_error(block, format!("inertia: {r}")))
}

/// An inertia at the centre of mass (kg m^2) that may be singular, at the
/// nominal: see [`check_semidefinite_inertia`] (relative tolerance `tol`).
pub fn check_semidefinite_inertia_values(block: &str, j: &Mat3, tol: f64) -> Result<()> {
    let nominal = nominal_mat3(j)?;
    check_semidefinite_inertia(&nominal, tol)
        .map_err(|r| block_error(block, format!("inertia: {r}")))
}

/// A point whose nominal coordinates are finite.
pub(crate) fn check_point(block: &str, what: &str, p: &Vec3) -> Result<()> {
    let v = nominal_vec3(p)?;
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(block_error(
            block,
            format!("{what} has non-finite coordinates {:?}", v.as_slice()),
        ))
    }
}

/// Numbers as values.
pub fn vec3(x: f64, y: f64, z: f64) -> Vec3 {
    [Value::Number(x), Value::Number(y), Value::Number(z)]
}

/// A diagonal matrix of numbers as values.
pub fn diag3(a: f64, b: f64, c: f64) -> Mat3 {
    let z = || Value::Number(0.0);
    [
        [Value::Number(a), z(), z()],
        [z(), Value::Number(b), z()],
        [z(), z(), Value::Number(c)],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lft::Range;

    #[test]
    fn axes_are_checked_and_normalised() {
        let (a, w) = UnitAxis::new(Vector3::new(0.0, 0.0, 1.0 + 5e-7), "joint j").unwrap();
        assert!(w.is_some() && (a.vector().norm() - 1.0).abs() < 1e-15);
        assert!(UnitAxis::new(Vector3::new(0.0, 0.0, 1.1), "joint j").is_err());
        assert!(UnitAxis::new(Vector3::zeros(), "joint j").is_err());
        let az = UnitAxis::from_azimuth_elevation(0.3, -0.2).unwrap();
        assert!((az.vector().norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn admissibility_over_ranges() {
        let m = Parameter::new("m", 1.0, Range::PlusMinus(0.5)).unwrap();
        assert!(check_positive("b", "mass", &Value::from(&m)).is_ok());
        let bad = Parameter::new("m2", 1.0, Range::PlusMinus(1.5)).unwrap();
        assert!(check_positive("b", "mass", &Value::from(&bad)).is_err());
        assert!(check_damping_ratio("b", "damping", &Value::Number(1.0)).is_err());
        assert!(check_damping_ratio("b", "damping", &Value::Number(0.0)).is_ok());
        // J_zz up to 2.5 with J_xx = J_yy = 1 breaks the triangle
        // inequality at the upper bound only: a box corner, not refused here.
        let jz = Parameter::new("jz", 1.5, Range::PlusMinus(1.0)).unwrap();
        let mut j = diag3(1.0, 1.0, 1.5);
        j[2][2] = Value::from(&jz);
        assert!(check_inertia_values("hub", &j).is_ok());
        let jz = Parameter::new("jz", 2.5, Range::PlusMinus(0.1)).unwrap();
        j[2][2] = Value::from(&jz);
        let err = check_inertia_values("hub", &j).unwrap_err().to_string();
        assert!(err.contains("hub") && err.contains("triangle"), "{err}");
    }
}
