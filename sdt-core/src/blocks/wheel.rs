//! Spinning wheel: a one-port angular momentum block (BLOCKS.md section 3).
//!
//! The wheel spins at a constant rate `Omega` about `u` in its parent's
//! frame, so its angular momentum relative to the parent, `h = I_w Omega u`,
//! is constant there. The torque the parent must apply is
//! `J_W wd + w x h = J_W wd - [h]x w`:
//! `-W_{w/.,W} = [[m_w I3, 0], [0, J_W - [h]x / s]] Xdd_W`. `[h]x` has rank
//! 2 (`[u]x = [u]x N^T N` with `N` an orthonormal basis of the plane normal
//! to `u`), so two integrators `x = N w` carry the rate, and `Omega` occurs
//! twice. Transported to the connection point `P` with `tau_WP`; the
//! gyroscopic term is a pure torque and is the same at any point.

use nalgebra::{DMatrix, Matrix2x3, Vector3};

use super::check_point;
use super::{
    accel_names, block_error, check_non_negative, check_positive, wrench_names, UnitAxis, Value,
    Vec3,
};
use crate::error::Result;
use crate::kinematics::{dense, difference, placed_identity, plane_basis, skew, tau_lft};
use crate::lft::Lft;

/// Data of a spinning wheel, in the parent's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelData {
    /// Spin axis `u` (unit, parent frame); [`UnitAxis::from_azimuth_elevation`] for azimuth/elevation.
    pub axis: UnitAxis,
    /// Wheel mass `m_w`, kg.
    pub mass: Value,
    /// Axial inertia `I_w` about the spin axis through the wheel centre, kg m^2.
    pub axial_inertia: Value,
    /// Radial inertia `I_r` about any axis normal to `u` through the wheel centre, kg m^2.
    pub radial_inertia: Value,
    /// Spin rate `Omega` about `u` relative to the parent, rad/s (any sign).
    pub spin: Value,
    /// Wheel centre (centre of mass) `W`, m.
    pub center: Vec3,
    /// Connection point `P` on the parent, m.
    pub point: Vec3,
}

impl WheelData {
    /// Checks the data of block `block`: masses and inertias not negative
    /// (the axial inertia positive), `I_w <= 2 I_r` (triangle inequality)
    /// at the nominal, a finite spin rate, finite points.
    pub(crate) fn validate(&self, block: &str) -> Result<()> {
        let data = self;
        // A momentum device (mass 0, radial inertia 0: counted in the parent)
        // is admissible: only its momentum `h = I_w Omega` acts.
        check_non_negative(block, "wheel mass", &data.mass)?;
        check_positive(block, "axial inertia", &data.axial_inertia)?;
        check_non_negative(block, "radial inertia", &data.radial_inertia)?;
        // J_W's principal moments are (I_r, I_r, I_w): I_w <= 2 I_r (a thin disc
        // is the limit), at the nominal (the box: `spec::admissible`); no
        // inertia ellipsoid when I_r = 0.
        let (axial, radial) = (
            data.axial_inertia.nominal()?,
            data.radial_inertia.nominal()?,
        );
        if radial > 0.0 && axial > 2.0 * radial * (1.0 + 1e-9) {
            return Err(block_error(
                block,
                format!("axial inertia {axial} exceeds twice the radial inertia {radial} (triangle inequality; a thin disc is the limit)"),
            ));
        }
        let spin = data.spin.nominal()?;
        if !spin.is_finite() {
            return Err(block_error(
                block,
                format!("spin rate {spin} is not finite"),
            ));
        }
        check_point(block, "wheel centre", &data.center)?;
        check_point(block, "connection point", &data.point)?;
        Ok(())
    }
}

/// The spinning wheel: input `Xdd_P` (`block.P.Xdd(1..6)`), output the
/// wrench the wheel applies on its parent `W_{w/.,P}` (`block.P.W(1..6)`),
/// 2 states (the parent's angular rate in the plane normal to `u`, rad/s,
/// named locally `rate1`, `rate2`):
/// `xd = N wd`, `W_{w/.,P} = -D_P Xdd_P + [0; I_w Omega [u]x N^T x]`,
/// `D_P = tau_WP^T diag(m_w I3, J_W) tau_WP`,
/// `J_W = I_r (I3 - u u^T) + I_w u u^T`.
///
/// Occurrences: `Omega` 2, `m_w` 3, `I_r` 2, `I_w` 1 in `J_W` plus 2 in `h`.
pub fn wheel(block: &str, data: &WheelData) -> Result<Lft> {
    data.validate(block)?;
    let u = data.axis.vector();
    let n = plane_rows(&u);
    let d_p = model_at_point(data, &u, &n)?;
    // Rows [xd (2); y (6)], columns [x (2); u (6)].
    let mut b = DMatrix::zeros(2, 8);
    b.view_mut((0, 5), (2, 3)).copy_from(&n);
    let top = Lft::constant(b)?;
    let h = (data.axial_inertia.to_lft()? * data.spin.to_lft()?).build()?;
    let mut gyro = DMatrix::zeros(6, 2); // [0; [u]x N^T]
    gyro.view_mut((3, 0), (3, 2))
        .copy_from(&(skew(&u) * n.transpose()));
    let c = (h * Lft::constant(gyro)?).build()?;
    let bottom = c.stack_inputs(&(-&d_p).build()?)?;
    let model = Lft::with_states(&top.stack_outputs(&bottom)?, 2)?;
    let model = model
        .renamed(accel_names(block, "P"), wrench_names(block, "P"))?
        .with_state_names(vec!["rate1".into(), "rate2".into()])?;
    Ok(model.reduce(None)?.model)
}

/// `D_P = tau_WP^T diag(m_w I3, J_W) tau_WP`, with
/// `J_W = N^T (I_r I2) N + u I_w u^T` (`I_r` twice, `I_w` once).
fn model_at_point(data: &WheelData, u: &Vector3<f64>, n: &Matrix2x3<f64>) -> Result<Lft> {
    let lin = placed_identity(6, 3, 0, 0, 3);
    let ang = placed_identity(6, 3, 3, 0, 3);
    let (n, u) = (dense(n), dense(u));
    let radial =
        (data.radial_inertia.to_lft()? * Lft::constant(DMatrix::identity(2, 2))?).build()?;
    let j_w = ((Lft::constant(n.transpose())? * radial * Lft::constant(n)?)
        + Lft::constant(u.clone())? * data.axial_inertia.to_lft()? * Lft::constant(u.transpose())?)
    .build()?;
    let mass = (data.mass.to_lft()? * Lft::constant(DMatrix::identity(3, 3))?).build()?;
    let d_w = ((Lft::constant(lin.clone())? * mass * Lft::constant(lin.transpose())?)
        + Lft::constant(ang.clone())? * j_w * Lft::constant(ang.transpose())?)
    .build()?;
    let t = tau_lft(&difference(&data.point, &data.center)?)?;
    (t.transpose()? * d_w * &t).build()
}

/// `N`: rows `n1 = b`, `n2 = -a` from [`plane_basis`]'s right-handed
/// `(a, b, u)`, an orthonormal basis of the plane normal to `u` with
/// `n1 x n2 = u` (`n1` is along `u x e_k`, `e_k` the coordinate axis least
/// aligned with `u`, and `n2 = u x n1`).
fn plane_rows(u: &Vector3<f64>) -> Matrix2x3<f64> {
    let (a, b) = plane_basis(u);
    Matrix2x3::from_rows(&[b.transpose(), (-a).transpose()])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_rows_are_orthonormal_and_normal_to_u() {
        for (az, el) in [
            (0.0, 0.0),
            (0.3, 1.2),
            (2.0, -0.6),
            (0.0, std::f64::consts::FRAC_PI_2),
        ] {
            let u = UnitAxis::from_azimuth_elevation(az, el).unwrap().vector();
            let n = plane_rows(&u);
            assert!((n * n.transpose() - nalgebra::Matrix2::identity()).norm() < 1e-15);
            assert!((n * u).norm() < 1e-15);
            // [u]x = [u]x N^T N: the rate along u produces no gyroscopic torque.
            assert!((skew(&u) - skew(&u) * n.transpose() * n).norm() < 1e-15);
            // The rows' convention: n1 along u x e_k (e_k the coordinate
            // axis least aligned with u), n2 = u x n1.
            let e_k = Vector3::ith(u.iamin(), 1.0);
            let n1: Vector3<f64> = n.row(0).transpose();
            assert!((n1 - u.cross(&e_k).normalize()).norm() < 1e-15);
            assert!((n.row(1).transpose() - u.cross(&n1)).norm() < 1e-15);
        }
    }
}
