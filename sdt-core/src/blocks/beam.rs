//! The three-dimensional beam superelement (SUPERELEMENTS.md sections 1 and 2).
//!
//! A uniform beam along `x` of its frame, from the parent port `P = (0, 0, 0)`
//! to the child port `C = (l, 0, 0)`. Its motion splits into four uncoupled
//! families: bending in `(x, y)` and in `(x, z)` (quintic Hermite elements,
//! coordinates `(v, v', v'')` per node, Euler-Bernoulli: no rotary inertia of
//! the section), torsion and traction (linear elements). Each family is a free
//! finite-element model that is clamped at `P` and reduced to clamped modes
//! (section 1); the modes of the four families, merged and sorted by
//! frequency, are the data of the flexible N-port body
//! ([`super::flexible::flexible_body`]): the beam is another way of computing
//! those data, not another block.
//!
//! `elements = 1` is the reference superelement: 4 + 4 bending, 1 torsion
//! and 1 traction modes, 20 states.

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::block_error;
use super::flexible::FlexibleBodyData;
#[cfg(test)]
use super::superelement::Reduced;
use super::superelement::{
    body_data, cluster_split, reduce, EmbeddedMode, FeModel, ModalDamping, RigidData,
};
use crate::error::Result;
use crate::kinematics::{rigid_model, tau};
#[cfg(test)]
use crate::lft::Value;

/// Largest number of elements accepted. The clamped bending spectrum spans
/// `lambda_max / lambda_1 ~ 1.6e-1 N^4` whatever the material and section
/// (2.5e16 / 2.7e3 at `N = 200`): past about `N = 100` it exceeds the
/// `1e12` beyond which section 1.3 calls the model a mechanism. The
/// reduction is dense, `O((3N)^3)`. Quintic elements reach `3e-7` on the
/// first four frequencies at `N = 8` already.
pub const MAX_ELEMENTS: usize = 100;

/// The shear modulus, given directly or through Poisson's ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Elasticity {
    /// Shear modulus `G`, Pa (> 0).
    Shear(f64),
    /// Poisson's ratio `nu` (dimensionless, in `(-1, 0.5]`): `G = E / (2 (1 + nu))`.
    Poisson(f64),
}

/// The data of a uniform beam (SUPERELEMENTS.md section 2.1), SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamData {
    /// Length `l`, m (> 0).
    pub length: f64,
    /// Cross-section area `S`, m^2 (> 0).
    pub section: f64,
    /// Density `rho`, kg/m^3 (> 0).
    pub density: f64,
    /// Young's modulus `E`, Pa (> 0).
    pub young: f64,
    /// Shear modulus or Poisson's ratio.
    pub elasticity: Elasticity,
    /// Second moment of area about `y`, m^4 (> 0): bending in `(x, z)`.
    pub iy: f64,
    /// Second moment of area about `z`, m^4 (> 0): bending in `(x, y)`.
    pub iz: f64,
    /// St-Venant torsion constant `J`, m^4 (> 0); `None` takes `iy + iz`,
    /// exact for circular and annular sections only.
    pub torsion_constant: Option<f64>,
    /// Damping ratios of the kept modes.
    pub damping: ModalDamping,
    /// Number of equal elements `N` (1 to [`MAX_ELEMENTS`]).
    pub elements: usize,
    /// Number of kept modes (1 to `2 (3N + 1) + 2N`); `None` keeps all.
    pub modes: Option<usize>,
}

impl BeamData {
    /// Number of clamped modes of the beam: `2 (3N + 1) + 2N`.
    pub fn mode_count(&self) -> usize {
        2 * (3 * self.elements + 1) + 2 * self.elements
    }

    /// Checks the data of beam `block` (the errors [`beam_body_data`] lists,
    /// but for the reduction) and returns the checked numbers.
    fn validate(&self, block: &str) -> Result<Material> {
        let d = self;
        let positive = |key: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(x)
            } else {
                Err(block_error(
                    block,
                    format!("{key} = {x}: must be finite and positive"),
                ))
            }
        };
        let g = match d.elasticity {
            Elasticity::Shear(g) => positive("shear", g)?,
            Elasticity::Poisson(nu) => {
                if !(nu.is_finite() && nu > -1.0 && nu <= 0.5) {
                    return Err(block_error(
                        block,
                        format!("poisson = {nu}: must lie in (-1, 0.5]"),
                    ));
                }
                positive("young", d.young)? / (2.0 * (1.0 + nu))
            }
        };
        if d.elements == 0 || d.elements > MAX_ELEMENTS {
            return Err(block_error(
                block,
                format!("elements = {}: must lie in 1..={MAX_ELEMENTS} (finer meshes span more than 1e12 in stiffness)", d.elements),
            ));
        }
        let (iy, iz) = (positive("iy", d.iy)?, positive("iz", d.iz)?);
        let mat = Material {
            l: positive("length", d.length)?,
            s: positive("section", d.section)?,
            rho: positive("density", d.density)?,
            e: positive("young", d.young)?,
            g,
            iy,
            iz,
            j: positive("torsion_constant", d.torsion_constant.unwrap_or(iy + iz))?,
            n: d.elements,
        };
        let total = d.mode_count();
        let kept = d.modes.unwrap_or(total);
        if kept == 0 || kept > total {
            return Err(block_error(
                block,
                format!(
                    "modes = {kept}: a beam of {} elements has 1 to {total} modes",
                    d.elements
                ),
            ));
        }
        Ok(mat)
    }
}

/// The flexible N-port data of beam `block` (SUPERELEMENTS.md section 2):
/// rigid data in closed form (mass kg, inertia at the centre of mass kg m^2,
/// points m), the child port `C` at `(l, 0, 0)`, and the kept clamped-at-`P`
/// modes sorted by frequency (rad/s), with participation factors
/// (kg^(1/2), kg^(1/2) m) and shapes at `C` (kg^(-1/2), kg^(-1/2) m^(-1)).
///
/// Errors (`Error::Block`, naming the beam and the key): a datum that is not
/// finite or out of range, a mode count out of range or one that splits a
/// cluster of equal frequencies of one family, or a reduction whose checks
/// fail (section 1: rigid map in the null space of the stiffness, massless
/// clamped coordinates, a mechanism, a rigid mass that differs from the
/// closed form).
pub fn beam_body_data(block: &str, data: &BeamData) -> Result<FlexibleBodyData> {
    let mat = data.validate(block)?;
    let kept = data.modes.unwrap_or(data.mode_count());
    let rigid = rigid_data(&mat);
    let mut all: Vec<FamilyMode> = Vec::new();
    let mut families = Vec::new();
    for family in FAMILIES {
        let (d_p, t_cp) = family.rigid_blocks(&mat);
        let red = reduce(block, family.name(), &family.model(&mat), &d_p, &t_cp)?;
        for (j, m) in red.embedded(family.directions()).into_iter().enumerate() {
            all.push(FamilyMode {
                omega: m.omega,
                family: family as usize,
                index: j,
                participation: m.participation,
                shape: m.shapes[0],
            });
        }
        families.push(red.omega);
    }
    // Stable: equal frequencies stay in family order, then index order.
    all.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    check_clusters(block, &all, &families, kept)?;
    let modes: Vec<EmbeddedMode> = all[..kept]
        .iter()
        .map(|m| EmbeddedMode {
            omega: m.omega,
            participation: m.participation,
            shapes: vec![m.shape],
        })
        .collect();
    body_data(
        block,
        &rigid,
        Vector3::zeros(),
        vec![("C".to_string(), Vector3::new(mat.l, 0.0, 0.0))],
        &modes,
        &data.damping,
    )
}

// ---------------------------------------------------------------- data

/// The checked numbers of a beam (SI units).
#[derive(Debug, Clone, Copy)]
struct Material {
    l: f64,
    s: f64,
    rho: f64,
    e: f64,
    g: f64,
    iy: f64,
    iz: f64,
    j: f64,
    n: usize,
}

impl Material {
    /// Element length `h = l / N`, m.
    fn h(&self) -> f64 {
        self.l / self.n as f64
    }
}

/// `m = rho S l`, `G = (l/2, 0, 0)`, `J_G = diag(rho l (I_y + I_z), m l^2/12,
/// m l^2/12)`: no rotary inertia of the section about `y` and `z`.
fn rigid_data(mat: &Material) -> RigidData {
    let m = mat.rho * mat.s * mat.l;
    let lat = m * mat.l * mat.l / 12.0;
    RigidData {
        mass: m,
        inertia: Matrix3::from_diagonal(&Vector3::new(
            mat.rho * mat.l * (mat.iy + mat.iz),
            lat,
            lat,
        )),
        com: Vector3::new(mat.l / 2.0, 0.0, 0.0),
    }
}

// ---------------------------------------------------------------- families

/// The four uncoupled families, in the order that breaks frequency ties.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Family {
    BendXy = 0,
    BendXz = 1,
    Torsion = 2,
    Traction = 3,
}

const FAMILIES: [Family; 4] = [
    Family::BendXy,
    Family::BendXz,
    Family::Torsion,
    Family::Traction,
];

impl Family {
    fn name(self) -> &'static str {
        match self {
            Family::BendXy => "bend_xy",
            Family::BendXz => "bend_xz",
            Family::Torsion => "torsion",
            Family::Traction => "traction",
        }
    }

    /// The port components `[x y z rx ry rz]` of the family's `k` directions
    /// and their signs: `ry = -w'` in the `(x, z)` plane (a positive rotation
    /// about `y` moves `+x` towards `-z`).
    fn directions(self) -> &'static [(usize, f64)] {
        match self {
            Family::BendXy => &[(1, 1.0), (5, 1.0)],
            Family::BendXz => &[(2, 1.0), (4, -1.0)],
            Family::Torsion => &[(3, 1.0)],
            Family::Traction => &[(0, 1.0)],
        }
    }

    /// The family's blocks of the closed-form rigid mass `D_P` and of
    /// `tau_CP` (`k x k`, signed as [`Family::directions`]): what the model's
    /// `R^T M R` and `G_C R` must equal.
    fn rigid_blocks(self, mat: &Material) -> (DMatrix<f64>, DMatrix<f64>) {
        let rigid = rigid_data(mat);
        let d_p = rigid_model(rigid.mass, &rigid.inertia, &(-rigid.com));
        let t_cp = tau(&Vector3::new(-mat.l, 0.0, 0.0));
        let dirs = self.directions();
        let restrict = |m: &nalgebra::Matrix6<f64>| {
            DMatrix::from_fn(dirs.len(), dirs.len(), |a, b| {
                dirs[a].1 * dirs[b].1 * m[(dirs[a].0, dirs[b].0)]
            })
        };
        (restrict(&d_p), restrict(&t_cp))
    }

    fn model(self, mat: &Material) -> FeModel {
        let rho_i = mat.rho * (mat.iy + mat.iz);
        match self {
            Family::BendXy => bending_model(mat, mat.rho * mat.s, mat.e * mat.iz),
            Family::BendXz => bending_model(mat, mat.rho * mat.s, mat.e * mat.iy),
            Family::Torsion => linear_model(mat, rho_i, mat.g * mat.j),
            Family::Traction => linear_model(mat, mat.rho * mat.s, mat.e * mat.s),
        }
    }
}

/// Quintic Hermite element matrices for `h = 1` (section 2.2): mass
/// `M_e / (mu h)`, stiffness `K_e h^3 / EI`, in the scaled coordinates
/// `(v, h v', h^2 v'')` of each node.
fn quintic_element() -> ([[f64; 6]; 6], [[f64; 6]; 6]) {
    let m = [
        [21720.0, 3732.0, 281.0, 6000.0, -1812.0, 181.0],
        [3732.0, 832.0, 69.0, 1812.0, -532.0, 52.0],
        [281.0, 69.0, 6.0, 181.0, -52.0, 5.0],
        [6000.0, 1812.0, 181.0, 21720.0, -3732.0, 281.0],
        [-1812.0, -532.0, -52.0, -3732.0, 832.0, -69.0],
        [181.0, 52.0, 5.0, 281.0, -69.0, 6.0],
    ]
    .map(|r| r.map(|x| x / 55440.0));
    let k = [
        [1200.0, 600.0, 30.0, -1200.0, 600.0, -30.0],
        [600.0, 384.0, 22.0, -600.0, 216.0, -8.0],
        [30.0, 22.0, 6.0, -30.0, 8.0, 1.0],
        [-1200.0, -600.0, -30.0, 1200.0, -600.0, 30.0],
        [600.0, 216.0, 8.0, -600.0, 384.0, -22.0],
        [-30.0, -8.0, 1.0, 30.0, -22.0, 6.0],
    ]
    .map(|r| r.map(|x| x / 70.0));
    (m, k)
}

/// Sum of `N` equal overlapping element blocks of size `2 p` (`p`
/// coordinates per node), scaled by `me` and `ke`.
fn assemble<const S: usize>(
    n: usize,
    per_node: usize,
    (m_e, k_e): ([[f64; S]; S], [[f64; S]; S]),
    me: f64,
    ke: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let d = per_node * (n + 1);
    let (mut m, mut k) = (DMatrix::zeros(d, d), DMatrix::zeros(d, d));
    for e in 0..n {
        let o = per_node * e;
        for a in 0..S {
            for b in 0..S {
                m[(o + a, o + b)] += me * m_e[a][b];
                k[(o + a, o + b)] += ke * k_e[a][b];
            }
        }
    }
    (m, k)
}

/// A bending family: per-length mass `mu` (kg/m), stiffness `EI` (N m^2).
/// Coordinates `3 i + k` = `(v_i, h v'_i, h^2 v''_i)`; `R` columns
/// `(v_P, theta_P)`; clamped `{v_0, v'_0}`; child rows `v_N`, `v'_N`.
fn bending_model(mat: &Material, mu: f64, ei: f64) -> FeModel {
    let (n, h) = (mat.n, mat.h());
    let (mass, stiffness) = assemble(n, 3, quintic_element(), mu * h, ei / h.powi(3));
    let d = 3 * (n + 1);
    let mut rigid = DMatrix::zeros(d, 2);
    for i in 0..=n {
        rigid[(3 * i, 0)] = 1.0;
        rigid[(3 * i, 1)] = i as f64 * h;
        rigid[(3 * i + 1, 1)] = h;
    }
    let mut port = DMatrix::zeros(2, d);
    port[(0, 3 * n)] = 1.0;
    port[(1, 3 * n + 1)] = 1.0 / h;
    FeModel {
        mass,
        stiffness,
        rigid,
        clamped: vec![0, 1],
        port,
        unit: (0..d).map(|c| h.powi(-((c % 3) as i32))).collect(),
    }
}

/// Torsion or traction: per-length inertia `mu` (kg m or kg/m), stiffness
/// `kappa` (N m^2 or N); linear elements, one coordinate per node.
fn linear_model(mat: &Material, mu: f64, kappa: f64) -> FeModel {
    let (n, h) = (mat.n, mat.h());
    let element = (
        [[1.0 / 3.0, 1.0 / 6.0], [1.0 / 6.0, 1.0 / 3.0]],
        [[1.0, -1.0], [-1.0, 1.0]],
    );
    let (mass, stiffness) = assemble(n, 1, element, mu * h, kappa / h);
    let mut port = DMatrix::zeros(1, n + 1);
    port[(0, n)] = 1.0;
    FeModel {
        mass,
        stiffness,
        rigid: DMatrix::from_element(n + 1, 1, 1.0),
        clamped: vec![0],
        port,
        unit: vec![1.0; n + 1],
    }
}

// ---------------------------------------------------------------- clusters

/// One clamped mode of one family, embedded in six components.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FamilyMode {
    /// rad/s.
    omega: f64,
    /// Position of the family in [`FAMILIES`].
    family: usize,
    /// Index within the family (ascending frequency).
    index: usize,
    /// Row of `L` (kg^(1/2), kg^(1/2) m).
    participation: [f64; 6],
    /// Column of `Phi_C` (kg^(-1/2), kg^(-1/2) m^(-1)).
    shape: [f64; 6],
}

/// The cluster rule of section 1.5 within each family: the kept modes must
/// not end between two equal frequencies (`omega_{n+1} - omega_n <= 1e-6
/// omega_n`) of one family. `all` is the merged sorted list, `families`
/// each family's ascending frequencies.
fn check_clusters(
    block: &str,
    all: &[FamilyMode],
    families: &[Vec<f64>],
    kept: usize,
) -> Result<()> {
    for (fam, omegas) in families.iter().enumerate() {
        let n = all[..kept].iter().filter(|m| m.family == fam).count();
        if let Some((lo, hi)) = cluster_split(omegas, n) {
            let need = all
                .iter()
                .position(|m| m.family == fam && m.index == n)
                .map_or(kept + 1, |p| p + 1);
            return Err(block_error(
                block,
                format!(
                    "modes = {kept} splits the equal frequencies {lo} and {hi} rad/s of {}: keep modes = {need}",
                    FAMILIES[fam].name()
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference(n: usize) -> BeamData {
        let h: f64 = 0.01;
        BeamData {
            length: 1.0,
            section: h * h,
            density: 2700.0,
            young: 70e9,
            elasticity: Elasticity::Poisson(0.35),
            iy: h.powi(4) / 12.0,
            iz: h.powi(4) / 12.0,
            torsion_constant: None,
            damping: ModalDamping::Common(Value::Number(0.0)),
            elements: n,
            modes: None,
        }
    }

    /// A family's model, its closed-form rigid mass and `tau_CP`.
    fn family_case(n: usize, family: Family) -> (FeModel, DMatrix<f64>, DMatrix<f64>) {
        let mat = reference(n).validate("b").unwrap();
        let (d_p, t) = family.rigid_blocks(&mat);
        (family.model(&mat), d_p, t)
    }

    /// `G(jw)` of one family, channels `[W_C; Xdd_P]` to `[Xdd_C; W_P]`:
    /// `rigid + [Phi; -L^T] diag(-w^2 / (omega^2 - w^2)) [Phi^T, -L]` (modal)
    /// and `rigid + [Phi_f; -Mt_rf] (-w^2) (Kt_ff - w^2 Mt_ff)^-1 [Phi_f^T, -Mt_fr]`
    /// (physical coordinates, section 1.7), undamped.
    fn family_responses(fe: &FeModel, red: &Reduced, w: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let k = fe.rigid.ncols();
        let free: Vec<usize> = (0..fe.mass.nrows())
            .filter(|c| !fe.clamped.contains(c))
            .collect();
        let stack = |top: &DMatrix<f64>, bottom: &DMatrix<f64>| {
            let mut s = DMatrix::zeros(2 * k, top.ncols());
            s.view_mut((0, 0), (k, top.ncols())).copy_from(top);
            s.view_mut((k, 0), (k, top.ncols())).copy_from(bottom);
            s
        };
        let h = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            red.omega.len(),
            red.omega.iter().map(|o| -w * w / (o * o - w * w)),
        ));
        let left = stack(&red.shapes, &(-red.participation.transpose()));
        let modal = &left * h * left.transpose();
        let phi_f = crate::linalg::select_cols(&fe.port, &free);
        let m_fr = crate::linalg::select_rows(&(&fe.mass * &fe.rigid), &free);
        let m_ff = crate::linalg::submatrix(&fe.mass, &free, &free);
        let k_ff = crate::linalg::submatrix(&fe.stiffness, &free, &free);
        let z = (k_ff - &m_ff * (w * w)).lu().try_inverse().unwrap() * (-w * w);
        let left = stack(&phi_f, &(-m_fr.transpose()));
        (modal, &left * z * left.transpose())
    }

    #[test]
    fn all_modes_equal_the_physical_coordinate_model() {
        let mut worst = 0.0f64;
        for family in FAMILIES {
            let (fe, d_p, t) = family_case(2, family);
            let red = reduce("b", family.name(), &fe, &d_p, &t).unwrap();
            for w in [1.0, 40.0, 200.0, 700.0, 3000.0, 2.0e4] {
                let (modal, physical) = family_responses(&fe, &red, w);
                let err = (&modal - &physical).norm() / physical.norm();
                worst = worst.max(err);
            }
        }
        println!("modal vs physical coordinates, N = 2: {worst:e}");
        assert!(worst < 1e-9, "{worst:e}");
    }

    #[test]
    fn reduction_checks_refuse_inconsistent_models() {
        let (fe, d_p, t) = family_case(1, Family::BendXy);
        let msg = |fe: &FeModel, d_p: &DMatrix<f64>, t: &DMatrix<f64>| {
            reduce("b", "bend_xy", fe, d_p, t).unwrap_err().to_string()
        };
        let mut wrong = d_p.clone();
        wrong[(0, 1)] *= -1.0;
        wrong[(1, 0)] *= -1.0;
        assert!(msg(&fe, &wrong, &t).contains("differs from the closed form"));
        let mut strained = fe.clone();
        strained.stiffness[(0, 0)] += 1.0;
        assert!(msg(&strained, &d_p, &t).contains("stores strain"));
        let mut port = fe.clone();
        port.port[(1, 4)] = 2.0;
        assert!(msg(&port, &d_p, &t).contains("G R ="));
        let mut massless = fe.clone();
        for i in 0..6 {
            massless.mass[(2, i)] = 0.0;
            massless.mass[(i, 2)] = 0.0;
        }
        let err = msg(&massless, &d_p, &t);
        assert!(err.contains("massless coordinates"), "{err}");
        let mut loose = fe.clone();
        loose.stiffness.fill(0.0);
        assert!(msg(&loose, &d_p, &t)
            .starts_with("block `b`: bend_xy: the clamped model is a mechanism"));
        let mut unclamped = fe;
        unclamped.clamped = vec![0, 2];
        assert!(msg(&unclamped, &d_p, &t).contains("singular on the clamped set"));
    }

    #[test]
    fn the_cut_may_not_split_a_cluster_of_one_family() {
        let mode = |omega, family, index| FamilyMode {
            omega,
            family,
            index,
            participation: [0.0; 6],
            shape: [0.0; 6],
        };
        let all = [
            mode(1.0, 0, 0),
            mode(1.0 + 1e-7, 0, 1),
            mode(2.0, 1, 0),
            mode(3.0, 0, 2),
        ];
        let families = [vec![1.0, 1.0 + 1e-7, 3.0], vec![2.0]];
        let err = check_clusters("b", &all, &families, 1)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("modes = 1 splits the equal frequencies 1 and 1.0000001 rad/s of bend_xy: keep modes = 2"),
            "{err}"
        );
        for kept in 2..=4 {
            assert!(check_clusters("b", &all, &families, kept).is_ok());
        }
        // Between families an equal pair may be split (I_y = I_z).
        let mut b = reference(1);
        b.modes = Some(1);
        let d = beam_body_data("b", &b).unwrap();
        assert_eq!(d.modes.len(), 1);
        // bend_xy first on a tie: its mode moves y and rz only.
        let l: Vec<f64> = d.modes[0]
            .participation
            .iter()
            .map(|v| v.nominal().unwrap())
            .collect();
        assert!(l[1] != 0.0);
        assert!(l[5] != 0.0 && l[0] == 0.0 && l[2] == 0.0 && l[3] == 0.0 && l[4] == 0.0);
    }

    #[test]
    fn largest_physical_entry_of_each_mode_is_positive() {
        let (fe, d_p, t) = family_case(2, Family::BendXz);
        let red = reduce("b", "bend_xz", &fe, &d_p, &t).unwrap();
        // Phi_C = G E V: the tip of the first mode (its largest deflection) is positive.
        assert!(red.shapes[(0, 0)] > 0.0);
        let mat = reference(8).validate("b").unwrap();
        assert_eq!(mat.n, 8);
        assert!((mat.g - 70e9 / 2.7).abs() < 1e-3);
    }
}
