//! Sloshing 1-D mass-spring at a hub point (BLOCKS.md section 3).
//!
//! The sloshing mass `m_s` sits at `P`, slides along `v` only (offset `d`,
//! spring-damper `omega_s`, `xi_s`) and follows `P` across `v`:
//! `ddd = -omega_s^2 d - 2 xi_s omega_s dd - v^T a_P`,
//! `W_{s/.,P} = [-m_s (I3 - v v^T) a_P + v m_s q; 0]`,
//! `q = omega_s (omega_s d + 2 xi_s dd)`.
//! `q` is computed once and feeds both the state and the force, so
//! `omega_s` occurs 2 times, `xi_s` once and `m_s` 3 times (the force is
//! `m_s` times a 3-vector of rank 3 in `[x; a_P]`).

use nalgebra::DMatrix;

use super::{accel_names, check_damping_ratio, check_positive, wrench_names, UnitAxis, Value};
use crate::error::Result;
use crate::kinematics::{dense, placed_identity};
use crate::lft::Lft;

/// Data of a sloshing mode.
#[derive(Debug, Clone, PartialEq)]
pub struct SloshData {
    /// Sliding direction `v` (unit, hub frame).
    pub direction: UnitAxis,
    /// Sloshing mass `m_s`, kg.
    pub mass: Value,
    /// Sloshing frequency `omega_s`, rad/s.
    pub frequency: Value,
    /// Damping ratio `xi_s` (dimensionless, in `[0, 1)`).
    pub damping: Value,
}

impl SloshData {
    /// Checks the data of block `block`: positive mass and frequency, a
    /// damping ratio in `[0, 1)`, over their ranges (the direction is a
    /// [`UnitAxis`], checked when built).
    pub(crate) fn validate(&self, block: &str) -> Result<()> {
        check_positive(block, "sloshing mass", &self.mass)?;
        check_positive(block, "sloshing frequency", &self.frequency)?;
        check_damping_ratio(block, "sloshing damping ratio", &self.damping)
    }
}

/// The sloshing block: inputs `Xdd_P` (`block.P.Xdd(1..6)`), outputs
/// `[W_{s/.,P} (block.P.W(1..6)); d (block.d, m)]`, state `[d; dd]` (named
/// locally `d`, `d_dot`).
/// Static gain: the full mass, `-m_s I3` from `a_P` to the force; far above
/// `omega_s` only the cross-axis part `-m_s (I3 - v v^T)` remains.
pub fn slosh(block: &str, data: &SloshData) -> Result<Lft> {
    data.validate(block)?;
    let v = dense(&data.direction.vector());
    // Columns of the [A B; C D] matrix: [d, dd, a_P (3), wd (3)].
    let unit_row = |k: usize, value: f64| {
        let mut r = DMatrix::zeros(1, 8);
        r[k] = value;
        Lft::constant(r)
    };
    let (omega, xi) = (data.frequency.to_lft()?, data.damping.to_lft()?);
    let q = (&omega * (&omega * unit_row(0, 1.0)? + xi * unit_row(1, 2.0)?)).build()?;
    // z = [d, dd, a_P, wd, q] (9), then rows [dd; ddd; F; T; d] from z.
    let z = Lft::constant(DMatrix::identity(8, 8))?.stack_outputs(&q)?;
    let mut fixed = DMatrix::zeros(9, 9);
    fixed[(0, 1)] = 1.0; // xd_1 = dd
    fixed[(1, 8)] = -1.0; // ddd = -q - v^T a_P
    for k in 0..3 {
        fixed[(1, 2 + k)] = -v[k];
    }
    fixed[(8, 0)] = 1.0; // the output d
                         // F = m_s (-(I3 - v v^T) a_P + v q)
    let mut per_mass = DMatrix::zeros(3, 9);
    per_mass
        .view_mut((0, 2), (3, 3))
        .copy_from(&(&v * v.transpose() - DMatrix::identity(3, 3)));
    per_mass.view_mut((0, 8), (3, 1)).copy_from(&v);
    let force_rows = placed_identity(9, 3, 2, 0, 3);
    let output_map = (Lft::constant(fixed)?
        + Lft::constant(force_rows)? * data.mass.to_lft()? * Lft::constant(per_mass)?)
    .build()?;
    let abcd = (output_map * z).build()?;
    let mut outputs = wrench_names(block, "P");
    outputs.push(format!("{block}.d"));
    let model = Lft::with_states(&abcd, 2)?
        .renamed(accel_names(block, "P"), outputs)?
        .with_state_names(vec!["d".into(), "d_dot".into()])?;
    Ok(model.reduce(None)?.model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use num_complex::Complex64;

    /// The sloshing mass is a base-excited mass-spring-damper along `v`:
    /// the force it transmits to the hub per unit hub acceleration is
    /// `-m_s (w_s^2 + 2 j xi w_s w) / (w_s^2 - w^2 + 2 j xi w_s w)`, and its
    /// offset `d = -a / (w_s^2 - w^2 + 2 j xi w_s w)`; across `v` it moves
    /// with the hub (`F = -m_s a`), and it applies no torque at `P`.
    #[test]
    fn transmitted_force_is_the_base_excited_oscillator() {
        let (m, ws, xi) = (40.0, 1.3, 0.05);
        let (axis, _) = UnitAxis::new(Vector3::new(1.0, 2.0, 2.0) / 3.0, "v").unwrap();
        let data = SloshData {
            direction: axis,
            mass: m.into(),
            frequency: ws.into(),
            damping: xi.into(),
        };
        let ss = slosh("tank", &data).unwrap().nominal().unwrap();
        let v = axis.vector();
        let across = Vector3::new(2.0, -1.0, 0.0) / 5f64.sqrt();
        assert!(across.dot(&v).abs() < 1e-15);
        for w in [0.2, 1.3, 7.0] {
            let g = ss.freqresp(&[w]).unwrap().response[0].clone();
            let jw = Complex64::new(0.0, w);
            let den = ws * ws + jw * jw + 2.0 * xi * ws * jw;
            let along = -m * (ws * ws + 2.0 * xi * ws * jw) / den;
            let project = |x: &Vector3<f64>, y: &Vector3<f64>| -> Complex64 {
                (0..3)
                    .flat_map(|i| (0..3).map(move |k| (i, k)))
                    .map(|(i, k)| g[(i, k)] * x[i] * y[k])
                    .sum()
            };
            assert!(
                (project(&v, &v) - along).norm() < 1e-12 * along.norm(),
                "w = {w}"
            );
            assert!(
                (project(&across, &across) + m).norm() < 1e-12 * m,
                "w = {w}"
            );
            assert!(project(&across, &v).norm() < 1e-12 * m, "w = {w}");
            let torque = (3..6).flat_map(|i| (0..6).map(move |k| (i, k)));
            assert!(torque.map(|(i, k)| g[(i, k)].norm()).fold(0.0, f64::max) < 1e-12 * m);
            let d: Complex64 = (0..3).map(|k| g[(6, k)] * v[k]).sum();
            assert!((d + 1.0 / den).norm() < 1e-12 / den.norm(), "w = {w}");
        }
    }
}
