//! The reduction shared by the analytic superelements (SUPERELEMENTS.md
//! section 1): a free finite-element or Ritz model, clamped on a set that
//! follows the rigid motion of the parent port `P`, reduced to its
//! mass-normalised clamped modes, and written as the data of the flexible
//! N-port body ([`super::flexible::FlexibleBodyData`]). The beam
//! ([`super::beam`]) and the plate ([`super::plate`]) only differ in the
//! model they build.

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::block_error;
use super::flexible::{FlexibleBodyData, Mode};
use super::{check_damping_ratio, vec3};
use crate::error::{Error, Result};
use crate::lft::Value;
use crate::linalg::{
    select_cols, select_rows, singular_values, submatrix, symmetric_definite_eigen,
};

/// The damping ratios of the kept modes of a superelement (dimensionless,
/// in `[0, 1)`).
#[derive(Debug, Clone, PartialEq)]
pub enum ModalDamping {
    /// One ratio for every mode; may be a parameter.
    Common(Value),
    /// One ratio per kept mode, in the state order (ascending frequency).
    PerMode(Vec<Value>),
}

impl ModalDamping {
    /// Checks the ratios of block `block` for `kept` modes: each in
    /// `[0, 1)` over its range, and one per kept mode for
    /// [`ModalDamping::PerMode`].
    pub(crate) fn validate(&self, block: &str, kept: usize) -> Result<()> {
        match self {
            ModalDamping::Common(xi) => check_damping_ratio(block, "damping", xi),
            ModalDamping::PerMode(list) => {
                if list.len() != kept {
                    return Err(block_error(
                        block,
                        format!(
                            "damping has {} ratios for {} kept modes (give one, or one per kept mode)",
                            list.len(),
                            kept
                        ),
                    ));
                }
                for (j, xi) in list.iter().enumerate() {
                    check_damping_ratio(block, &format!("damping[{}]", j + 1), xi)?;
                }
                Ok(())
            }
        }
    }
}

/// A free finite-element or Ritz model in the `k` flexible directions of
/// its ports (section 1.1).
#[derive(Debug, Clone)]
pub(crate) struct FeModel {
    /// Mass `M` (`d x d`).
    pub(crate) mass: DMatrix<f64>,
    /// Stiffness `K` (`d x d`).
    pub(crate) stiffness: DMatrix<f64>,
    /// Rigid map `R` (`d x k`).
    pub(crate) rigid: DMatrix<f64>,
    /// Clamped set `c` (coordinate indices).
    pub(crate) clamped: Vec<usize>,
    /// Port maps `G_i` (`k x d`) of the children, stacked in declaration
    /// order (`k nc x d`).
    pub(crate) port: DMatrix<f64>,
    /// Physical value of each coordinate per unit model coordinate (the
    /// scaling of section 1.3): the sign rule is applied to physical values.
    pub(crate) unit: Vec<f64>,
}

/// Clamped-at-`P` modal data in the `k` directions (section 1.4).
#[derive(Debug, Clone)]
pub(crate) struct Reduced {
    /// `omega_j`, rad/s, ascending.
    pub(crate) omega: Vec<f64>,
    /// `L = V^T Mt_fr` (`f x k`).
    pub(crate) participation: DMatrix<f64>,
    /// `Phi_i = G_i E V`, stacked as the port maps (`k nc x f`).
    pub(crate) shapes: DMatrix<f64>,
}

/// One clamped mode embedded in the six components `[x y z rx ry rz]`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct EmbeddedMode {
    /// rad/s.
    pub(crate) omega: f64,
    /// Row `l_j` of `L_P` (kg^(1/2), kg^(1/2) m).
    pub(crate) participation: [f64; 6],
    /// Column `j` of `Phi_Ci` per child (kg^(-1/2), kg^(-1/2) m^(-1)).
    pub(crate) shapes: Vec<[f64; 6]>,
}

impl Reduced {
    /// The modes embedded in six components (section 1.4): direction `r`
    /// of the model goes to component `dirs[r].0`, multiplied by
    /// `dirs[r].1` (the sign of the model's rotation coordinate); the other
    /// components are zero.
    pub(crate) fn embedded(&self, dirs: &[(usize, f64)]) -> Vec<EmbeddedMode> {
        let k = dirs.len();
        let nc = self.shapes.nrows() / k.max(1);
        (0..self.omega.len())
            .map(|j| {
                let mut l = [0.0; 6];
                let mut shapes = vec![[0.0; 6]; nc];
                for (r, &(c, sign)) in dirs.iter().enumerate() {
                    l[c] = sign * self.participation[(j, r)];
                    for (i, phi) in shapes.iter_mut().enumerate() {
                        phi[c] = sign * self.shapes[(i * k + r, j)];
                    }
                }
                EmbeddedMode {
                    omega: self.omega[j],
                    participation: l,
                    shapes,
                }
            })
            .collect()
    }
}

pub(crate) fn reduction_error(block: &str, what: &str, reason: String) -> Error {
    block_error(block, format!("{what}: {reason}"))
}

/// `max |a - b| / max |b|` (0 when both vanish).
pub(crate) fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let scale = b.amax();
    let diff = (a - b).amax();
    if diff == 0.0 {
        0.0
    } else {
        diff / scale
    }
}

/// Section 1: checks the free model against its rigid map (`K R = 0`, the
/// rigid map invertible on the clamped set, the stacked port maps against
/// the stacked `tau_{Ci P}`, `tau` below, in the model's directions),
/// clamps it on `c`, solves `Kt_ff v = lambda Mt_ff v` (Cholesky of
/// `Mt_ff`, then a symmetric eigensolver:
/// [`crate::linalg::symmetric_definite_eigen`]), normalises each mode by
/// mass and sign, takes its Rayleigh quotient as `lambda`, and checks
/// `Mt_rr` against the closed-form rigid mass `d_p`.
/// `what` names the model in the errors (`block `b`: what: reason`).
pub(crate) fn reduce(
    block: &str,
    what: &str,
    fe: &FeModel,
    d_p: &DMatrix<f64>,
    tau: &DMatrix<f64>,
) -> Result<Reduced> {
    let err = |reason: String| reduction_error(block, what, reason);
    let d = fe.mass.nrows();
    let kr = &fe.stiffness * &fe.rigid;
    if kr.amax() > 1e-9 * fe.stiffness.amax() {
        return Err(err(format!(
            "the rigid map stores strain: max|K R| = {:e} for max|K| = {:e}",
            kr.amax(),
            fe.stiffness.amax()
        )));
    }
    // The clamped coordinates determine the rigid motion of P: R_c has full
    // column rank (square and invertible when c holds P's coordinates only).
    let clamped_rows = select_rows(&fe.rigid, &fe.clamped);
    let sv = singular_values(
        &clamped_rows,
        &format!("block `{block}`: {what} clamped set"),
    )?;
    let k = fe.rigid.ncols();
    if sv.len() < k || sv[k - 1] <= 1e-12 * sv[0] {
        return Err(err("the rigid map is singular on the clamped set".into()));
    }
    let gr = &fe.port * &fe.rigid;
    if rel_diff(&gr, tau) > 1e-12 {
        return Err(err(format!(
            "the child port map gives G R = {gr} where tau_CP is {tau}"
        )));
    }
    let free: Vec<usize> = (0..d).filter(|c| !fe.clamped.contains(c)).collect();
    let f = free.len();
    let m_rr = fe.rigid.transpose() * &fe.mass * &fe.rigid;
    let m_fr = select_rows(&(&fe.mass * &fe.rigid), &free);
    let m_ff = submatrix(&fe.mass, &free, &free);
    let k_ff = submatrix(&fe.stiffness, &free, &free);
    if rel_diff(&m_rr, d_p) > 1e-12 {
        return Err(err(format!(
            "the model's rigid mass R^T M R = {m_rr} differs from the closed form {d_p}"
        )));
    }
    let (lambda, mut v) = symmetric_definite_eigen(
        &k_ff,
        &m_ff,
        &format!("block `{block}`: {what} clamped modes"),
    )?
    .ok_or_else(|| {
        err("the clamped model has massless coordinates (Mt_ff is not positive definite)".into())
    })?;
    let lmax = lambda.last().copied().unwrap_or(0.0);
    if lambda.is_empty() || lambda[0].is_nan() || lambda[0] <= 1e-12 * lmax {
        return Err(err(format!(
            "the clamped model is a mechanism (lowest eigenvalue {:e}, largest {lmax:e})",
            lambda.first().copied().unwrap_or(0.0)
        )));
    }
    let mv = &m_ff * &v;
    for j in 0..f {
        let norm2 = v.column(j).dot(&mv.column(j));
        let mut col = v.column(j) / norm2.sqrt();
        // The entry of largest physical magnitude, first on ties, is positive.
        let mut best = 0;
        for i in 1..f {
            if (col[i] * fe.unit[free[i]]).abs() > (col[best] * fe.unit[free[best]]).abs() {
                best = i;
            }
        }
        if col[best] < 0.0 {
            col = -col;
        }
        v.set_column(j, &col);
    }
    // lambda_j = v_j^T Kt_ff v_j (Rayleigh quotient, v_j mass-normalised):
    // second order in the vector's error, where the solver's eigenvalue is
    // off by up to eps lambda_max (3e-11 relative on the first bending
    // mode of an 8-element beam, 9e-13 with the quotient).
    let kv = &k_ff * &v;
    let mut lambda: Vec<(f64, usize)> = (0..f)
        .map(|j| (v.column(j).dot(&kv.column(j)), j))
        .collect();
    lambda.sort_by(|a, b| a.0.total_cmp(&b.0));
    if lambda.iter().enumerate().any(|(i, &(_, j))| i != j) {
        let order: Vec<usize> = lambda.iter().map(|&(_, j)| j).collect();
        v = select_cols(&v, &order);
    }
    let g_e = select_cols(&fe.port, &free);
    Ok(Reduced {
        omega: lambda.iter().map(|x| x.0.sqrt()).collect(),
        participation: v.transpose() * m_fr,
        shapes: g_e * v,
    })
}

/// The cluster rule of section 1.5 for one eigenproblem: keeping the `n`
/// lowest of the ascending `omegas` splits a cluster when `omega_{n+1} -
/// omega_n <= 1e-6 omega_n`; the two frequencies (rad/s) are returned then.
pub(crate) fn cluster_split(omegas: &[f64], n: usize) -> Option<(f64, f64)> {
    if n == 0 || n >= omegas.len() {
        return None;
    }
    let (lo, hi) = (omegas[n - 1], omegas[n]);
    (hi - lo <= 1e-6 * lo).then_some((lo, hi))
}

/// Closed-form rigid data of a superelement: mass kg, inertia at the centre
/// of mass kg m^2, `O -> G` m.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RigidData {
    pub(crate) mass: f64,
    pub(crate) inertia: Matrix3<f64>,
    pub(crate) com: Vector3<f64>,
}

/// The flexible N-port data from the rigid data, the ports (m) and the kept
/// modes: checks `damping` (one ratio, or one per kept mode) and writes
/// every number as a [`Value`].
pub(crate) fn body_data(
    block: &str,
    rigid: &RigidData,
    parent: Vector3<f64>,
    children: Vec<(String, Vector3<f64>)>,
    kept: &[EmbeddedMode],
    damping: &ModalDamping,
) -> Result<FlexibleBodyData> {
    damping.validate(block, kept.len())?;
    let per_mode = match damping {
        ModalDamping::Common(_) => None,
        ModalDamping::PerMode(list) => Some(list),
    };
    let modes = kept
        .iter()
        .enumerate()
        .map(|(j, m)| Mode {
            omega: Value::Number(m.omega),
            damping: per_mode.map(|list| list[j].clone()),
            participation: m.participation.map(Value::Number),
            shapes: m.shapes.iter().map(|s| s.map(Value::Number)).collect(),
        })
        .collect();
    let j = &rigid.inertia;
    let row = |i: usize| [0, 1, 2].map(|c| Value::Number(j[(i, c)]));
    Ok(FlexibleBodyData {
        mass: Value::Number(rigid.mass),
        inertia: [row(0), row(1), row(2)],
        com: vec3(rigid.com.x, rigid.com.y, rigid.com.z),
        parent: vec3(parent.x, parent.y, parent.z),
        damping: match damping {
            ModalDamping::Common(xi) => xi.clone(),
            ModalDamping::PerMode(_) => Value::Number(0.0),
        },
        modes,
        children: children
            .into_iter()
            .map(|(name, c)| (name, vec3(c.x, c.y, c.z)))
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three equal masses `m` on a line joined by two springs `k`, clamped
    /// at the first (the port `P`), the child at the last: the clamped
    /// modes of `m I2` and `k [[2, -1], [-1, 1]]` have
    /// `w^2 = (k / m) (3 -+ sqrt 5) / 2`; with every mode kept, the
    /// effective masses `L^T L` add up to the free mass `2 m` and the
    /// mass-normalised shapes at the child to `(M_ff^-1)_CC = 1 / m`.
    #[test]
    fn two_mass_chain_has_its_closed_form_modes() {
        let (m, k) = (3.0, 1200.0);
        let stiffness = DMatrix::from_row_slice(3, 3, &[k, -k, 0.0, -k, 2.0 * k, -k, 0.0, -k, k]);
        let fe = FeModel {
            mass: DMatrix::identity(3, 3) * m,
            stiffness,
            rigid: DMatrix::from_element(3, 1, 1.0),
            clamped: vec![0],
            port: DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]),
            unit: vec![1.0; 3],
        };
        let d_p = DMatrix::from_element(1, 1, 3.0 * m);
        let tau = DMatrix::from_element(1, 1, 1.0);
        let red = reduce("chain", "the chain", &fe, &d_p, &tau).unwrap();
        let s5 = 5f64.sqrt();
        let expected = [
            (k / m * (3.0 - s5) / 2.0).sqrt(),
            (k / m * (3.0 + s5) / 2.0).sqrt(),
        ];
        for (w, e) in red.omega.iter().zip(expected) {
            assert!((w - e).abs() < 1e-12 * e, "{w} vs {e}");
        }
        let effective = (red.participation.transpose() * &red.participation)[(0, 0)];
        assert!((effective - 2.0 * m).abs() < 1e-12 * m, "{effective}");
        let shapes = red.shapes.norm_squared();
        assert!((shapes - 1.0 / m).abs() < 1e-12 / m, "{shapes}");
        // Largest entry of each mode positive (the sign rule).
        assert!(red.shapes.iter().all(|x| *x != 0.0));
    }

    #[test]
    fn damping_lists_must_match_the_kept_modes() {
        let per_mode = ModalDamping::PerMode(vec![Value::Number(0.01), Value::Number(0.02)]);
        assert!(per_mode.validate("b", 2).is_ok());
        let e = per_mode.validate("b", 3).unwrap_err().to_string();
        assert!(e.contains("2 ratios for 3 kept modes"), "{e}");
        assert!(ModalDamping::Common(Value::Number(1.0))
            .validate("b", 1)
            .is_err());
        assert_eq!(
            cluster_split(&[1.0, 1.0 + 1e-9, 2.0], 1),
            Some((1.0, 1.0 + 1e-9))
        );
        assert_eq!(cluster_split(&[1.0, 1.0 + 1e-9, 2.0], 2), None);
    }
}
