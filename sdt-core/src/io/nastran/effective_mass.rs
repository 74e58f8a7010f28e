//! Modal effective masses of a SOL 103 run at a reference grid: what a
//! user reads to choose the modes to keep (`sdt modes`, CLI.md).
//!
//! With mass-normalised modes, mode `j`'s participation factors at a point
//! `G` are the row `L_G[j] = L_Q[j] tau_QG` of the printed factors at the
//! MEFFMASS point `Q` (a rigid motion at `G` is `tau_QG` of it at `Q`,
//! SUPERELEMENTS.md 4.6 step 4); its effective mass in direction `k` is
//! `L_G[j][k]^2 / g_j` (`g_j` the generalised mass, 1 when normalised), and
//! the effective masses of all modes sum to the diagonal of the rigid mass
//! `D_G = tau_RG^T MO tau_RG` at `G` (step 2; `R` the weight generator's
//! reference point). Everything is in the run's own units.

use nalgebra::{Matrix6, RowVector6, Vector3};

use super::bdf::Bdf;
use super::f06::F06;
use crate::error::{Error, Result};
use crate::kinematics::tau;

/// One mode of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShare {
    /// NASTRAN's mode number (1-based).
    pub mode: u32,
    /// Natural frequency, rad/s.
    pub omega: f64,
    /// Natural frequency, Hz.
    pub hz: f64,
    /// Effective mass per direction `x y z rx ry rz` at the reference grid
    /// (mass, and mass x length^2 for rotations, in the run's units).
    pub effective_mass: [f64; 6],
    /// `effective_mass / total` per direction; `None` where the total is 0.
    pub share: [Option<f64>; 6],
    /// The shares of this mode and all lower ones; `None` where the total is 0.
    pub cumulative: [Option<f64>; 6],
}

/// The effective-mass table of a run at one reference grid.
#[derive(Debug, Clone, PartialEq)]
pub struct EffectiveMasses {
    /// The reference grid (0: the basic origin).
    pub grid: u32,
    /// The diagonal of the rigid mass at the reference grid, `x y z rx ry rz`.
    pub total: [f64; 6],
    /// The total mass (run's units).
    pub total_mass: f64,
    /// Per mode, in mode-number order.
    pub modes: Vec<ModeShare>,
}

/// The basic position of `grid` (0: the origin), from the `.bdf`; `why`
/// says what needs it when there is no `.bdf`.
fn position(f06: &F06, bdf: Option<&Bdf>, grid: u32, why: &str) -> Result<Vector3<f64>> {
    if grid == 0 {
        return Ok(Vector3::zeros());
    }
    let bdf = bdf.ok_or_else(|| Error::Nastran {
        file: f06.file.clone(),
        line: 0,
        reason: format!("{why}: give the .bdf (--bdf) for the position of GRID {grid}"),
        source: None,
    })?;
    Ok(Vector3::from(bdf.grid(u64::from(grid))?.position))
}

/// The effective masses of every mode of `f06` at `grid` (default: the
/// MEFFMASS reference point). Positions come from `bdf`, which is needed
/// only when the reference grid is not a point the `.f06` tables are
/// printed about.
pub fn effective_masses(
    f06: &F06,
    bdf: Option<&Bdf>,
    grid: Option<u32>,
) -> Result<EffectiveMasses> {
    let q = f06.meffmass_point;
    let r = f06.weight.reference_point;
    let g = grid.unwrap_or(q);
    // Transports are needed only between distinct points.
    let tau_between = |from: u32, to: u32, why: &str| -> Result<Matrix6<f64>> {
        if from == to {
            return Ok(Matrix6::identity());
        }
        let a = position(f06, bdf, from, why)?;
        let b = position(f06, bdf, to, why)?;
        Ok(tau(&(b - a)))
    };
    let point = |p: u32| {
        if p == 0 {
            "the basic origin".to_string()
        } else {
            format!("GRID {p}")
        }
    };
    let tau_rg = tau_between(
        r,
        g,
        &format!(
            "the weight generator mass is about {} (REFERENCE POINT {r}), not {}",
            point(r),
            point(g)
        ),
    )?;
    let tau_qg = tau_between(
        q,
        g,
        &format!(
            "the participation factors are about {} (MEFFMASS), not {}",
            point(q),
            point(g)
        ),
    )?;
    let mo = Matrix6::from_fn(|i, j| 0.5 * (f06.weight.mo[i][j] + f06.weight.mo[j][i]));
    let rigid = tau_rg.transpose() * mo * tau_rg;
    let total: [f64; 6] = std::array::from_fn(|k| rigid[(k, k)]);
    let mut sums = [0.0; 6];
    let mut modes = Vec::with_capacity(f06.modes.len());
    for (m, l_q) in f06.modes.iter().zip(&f06.participation) {
        if !(m.generalized_mass.is_finite() && m.generalized_mass > 0.0) {
            return Err(Error::Nastran {
                file: f06.file.clone(),
                line: 0,
                reason: format!(
                    "mode {} has generalized mass {}: no effective mass",
                    m.number, m.generalized_mass
                ),
                source: None,
            });
        }
        let l_g = RowVector6::from_row_slice(l_q) * tau_qg;
        let effective: [f64; 6] = std::array::from_fn(|k| l_g[k] * l_g[k] / m.generalized_mass);
        let fraction = |x: f64, k: usize| (total[k] != 0.0).then(|| x / total[k]);
        for (s, e) in sums.iter_mut().zip(&effective) {
            *s += e;
        }
        modes.push(ModeShare {
            mode: m.number,
            omega: m.radians,
            hz: m.cycles,
            effective_mass: effective,
            share: std::array::from_fn(|k| fraction(effective[k], k)),
            cumulative: std::array::from_fn(|k| fraction(sums[k], k)),
        });
    }
    Ok(EffectiveMasses {
        grid: g,
        total,
        total_mass: rigid[(0, 0)],
        modes,
    })
}
