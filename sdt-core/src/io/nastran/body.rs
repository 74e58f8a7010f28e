//! A NASTRAN body's flexible-body data (SUPERELEMENTS.md sections 4.6 and
//! 4.7): the SOL 103 tables of a run clamped at the parent grid `P`,
//! converted to SI, transported to `P` and checked with the tolerances
//! that 7-digit printouts need.
//!
//! Body frame: the NASTRAN basic axes. Its origin is the basic origin when
//! the `.bdf` is given, and `P` otherwise (a one-port body whose tables
//! are all printed about `P`). Lengths are metres once `length_scale` is
//! applied (4.5).

use nalgebra::{DMatrix, Matrix3, Matrix6, RowVector6, Vector3, Vector6};

use super::bdf::Bdf;
use super::f06::F06;
use crate::blocks::flexible::{
    flexible_body_with, residual_mass_deficit_with, FlexibleBodyData, Mode, Tolerances,
};
use crate::blocks::superelement::ModalDamping;
use crate::blocks::{block_error, check_damping_ratio, Mat3};
use crate::error::Result;
use crate::kinematics::{check_semidefinite_inertia, numbers, rigid_model, skew, tau};
use crate::lft::{Lft, Value};
use crate::linalg::{norm2, symmetric_eigenvalues};

/// How a NASTRAN run becomes a body (the `nastran` keys of
/// SUPERELEMENTS.md section 5).
#[derive(Debug, Clone, PartialEq)]
pub struct NastranOptions {
    /// The GRID the run is clamped at: the parent port `P`.
    pub parent_grid: u32,
    /// Child ports: name and GRID, in declaration order. Not empty: the
    /// `.bdf` is required (4.7).
    pub children: Vec<(String, u32)>,
    /// The number of kept modes, the lowest in mode-number order; `None`
    /// keeps every printed mode.
    pub modes: Option<usize>,
    /// Damping ratios of the kept modes.
    pub damping: ModalDamping,
    /// Metres per length unit of the run (`ls`, > 0; 1 for SI decks).
    pub length_scale: f64,
    /// Kilograms per mass unit of the run (`ms`, > 0; 1 for SI decks).
    pub mass_scale: f64,
}

/// Step 3: the rebuilt rigid model may differ from the weight generator's
/// by this much of `lambda_max(D_P)` (2-norm of the difference).
pub(crate) const RIGID_TOL: f64 = 1e-5;

/// Step 3: relative tolerance of the semi-definite inertia test.
pub(crate) const INERTIA_TOL: f64 = 1e-5;

/// Step 8: the residual mass may lie this much of `lambda_max(D_P)` below
/// zero. The printed `L` and `MO` have 7 significant digits; their
/// rounding reaches about `1.5e-6 trace(D_P) <= 9e-6 lambda_max(D_P)`.
pub(crate) const NASTRAN_RESIDUAL_TOL: f64 = 1e-5;

/// The tolerances a NASTRAN body hands to [`flexible_body_with`].
pub const NASTRAN_TOLERANCES: Tolerances = Tolerances {
    inertia_semidefinite: Some(INERTIA_TOL),
    residual: NASTRAN_RESIDUAL_TOL,
};

/// The flexible block of a NASTRAN body: [`nastran_body_data`] built by
/// [`flexible_body_with`] with [`NASTRAN_TOLERANCES`].
pub fn nastran_body(
    block: &str,
    f06: &F06,
    bdf: Option<&Bdf>,
    options: &NastranOptions,
) -> Result<Lft> {
    let data = nastran_body_data(block, f06, bdf, options)?;
    flexible_body_with(block, &data, &NASTRAN_TOLERANCES)
}

/// The flexible-body data of the run `f06` (model units, as read) clamped
/// at `options.parent_grid`, with grid positions from `bdf`: steps 1 to
/// 10 of SUPERELEMENTS.md 4.6 and the one-port / N-port rules of 4.7.
///
/// Rigid data (kg, m, kg m^2) from the weight generator transported to
/// `P`; frequencies (rad/s) from the RADIANS column; participation
/// factors at `P` (kg^(1/2), kg^(1/2) m) from the MPF table transported
/// from the MEFFMASS point; mode shapes (kg^(-1/2), kg^(-1/2) rad) from the
/// eigenvector rows of the child grids, turned from their `CD` axes into
/// basic. Frequencies are numbers.
///
/// Errors: the `.f06` checks of the kept modes ([`F06::check_kept`]: too
/// many modes, not mass normalised, `RADIANS <= 0`, a mode that moves
/// `P`), a grid missing from the `.bdf` or from an eigenvector table, a
/// missing `.bdf` (4.7), a weight generator that is not a rigid body's
/// mass, an inertia that is not positive semi-definite, a residual mass
/// below `-1e-5 lambda_max(D_P)`, bad scales, damping or port names.
pub fn nastran_body_data(
    block: &str,
    f06: &F06,
    bdf: Option<&Bdf>,
    options: &NastranOptions,
) -> Result<FlexibleBodyData> {
    let p = options.parent_grid;
    if p == 0 {
        return Err(block_error(
            block,
            "parent_grid = 0: the parent port must be a GRID id (> 0)",
        ));
    }
    if let Some((name, _)) = options.children.iter().find(|(_, g)| *g == p) {
        return Err(block_error(
            block,
            format!("child port {name} is GRID {p}, the parent grid"),
        ));
    }
    let n = options.modes.unwrap_or(f06.modes.len());
    if n == 0 {
        return Err(block_error(
            block,
            "modes = 0: a NASTRAN body keeps at least one mode",
        ));
    }
    // Too many modes, mass normalisation, RADIANS > 0 and the clamp at P
    // (4.1, 4.6 step 9).
    f06.check_kept(n, p)?;
    let damping = kept_damping(block, &options.damping, n)?;
    let si = f06.to_si(options.length_scale, options.mass_scale)?;
    let frame = Frame::new(block, &si, bdf, options)?;

    // Steps 1-2: the weight generator's mass, symmetrised, at P.
    let mo = Matrix6::from_fn(|i, j| 0.5 * (si.weight.mo[i][j] + si.weight.mo[j][i]));
    let x_p = frame.x_p;
    let x_r = frame.position(si.weight.reference_point)?;
    let tau_rp = tau(&(x_p - x_r));
    let d_p = tau_rp.transpose() * mo * tau_rp;

    // Step 3: the rigid data, by BLOCKS.md's recovery formula.
    let rigid = rigid_data(block, &d_p)?;
    let d_rebuilt = rigid_model(rigid.mass, &rigid.inertia, &(-rigid.pg));

    // Step 4: participation factors at P, L = L_Q tau_QP.
    let x_q = frame.position(si.meffmass_point)?;
    let tau_qp = tau(&(x_p - x_q));
    let l: Vec<RowVector6<f64>> = si.participation[..n]
        .iter()
        .map(|row| RowVector6::from_row_slice(row) * tau_qp)
        .collect();

    // Step 8: the residual mass, at the wider tolerance of printed data.
    let mut ltl = Matrix6::zeros();
    for row in &l {
        ltl += row.transpose() * row;
    }
    let what = format!("block `{block}`");
    if let Some(smallest) =
        residual_mass_deficit_with(&d_rebuilt, &(d_rebuilt - ltl), &what, NASTRAN_RESIDUAL_TOL)?
    {
        return Err(block_error(
            block,
            format!(
                "the residual mass D_P - L^T L of the {n} kept modes has the eigenvalue \
                 {smallest:e}, below -{NASTRAN_RESIDUAL_TOL:e} lambda_max(D_P): the \
                 participation factors and the weight generator do not describe the same body"
            ),
        ));
    }

    // Steps 5-7: the kept modes, their shapes at the children, damping.
    let mut children = Vec::with_capacity(frame.children.len());
    for (name, _, x_c) in &frame.children {
        children.push((name.clone(), numbers(x_c)));
    }
    let mut modes = Vec::with_capacity(n);
    for (j, (mode, l_j)) in si.modes[..n].iter().zip(&l).enumerate() {
        let mut shapes = Vec::with_capacity(frame.children.len());
        for (_, grid, _) in &frame.children {
            let row = si.shape(mode.number, *grid)?;
            let axes = frame.axes(*grid)?;
            let t = axes * Vector3::new(row[0], row[1], row[2]);
            let r = axes * Vector3::new(row[3], row[4], row[5]);
            let shape = Vector6::new(t.x, t.y, t.z, r.x, r.y, r.z);
            shapes.push(std::array::from_fn(|k| Value::Number(shape[k])));
        }
        modes.push(Mode {
            omega: Value::Number(mode.radians),
            damping: damping.per_mode.as_ref().map(|list| list[j].clone()),
            participation: std::array::from_fn(|k| Value::Number(l_j[k])),
            shapes,
        });
    }

    // Step 10: the block rebuilds D_P from these rigid data.
    let com = x_p + rigid.pg;
    Ok(FlexibleBodyData {
        mass: Value::Number(rigid.mass),
        inertia: mat3(&rigid.inertia),
        com: numbers(&com),
        parent: numbers(&x_p),
        damping: damping.common,
        modes,
        children,
    })
}

/// The body frame's points (4.7): positions from the `.bdf` (basic
/// origin), or `P` as the origin for a one-port body without one.
struct Frame<'a> {
    bdf: Option<&'a Bdf>,
    length_scale: f64,
    /// `O -> P`, m.
    x_p: Vector3<f64>,
    /// Name, GRID and `O -> C_i` (m) of each child port.
    children: Vec<(String, u32, Vector3<f64>)>,
}

impl<'a> Frame<'a> {
    fn new(
        block: &str,
        f06: &F06,
        bdf: Option<&'a Bdf>,
        options: &NastranOptions,
    ) -> Result<Frame<'a>> {
        let p = options.parent_grid;
        let mut frame = Frame {
            bdf,
            length_scale: options.length_scale,
            x_p: Vector3::zeros(),
            children: Vec::new(),
        };
        if bdf.is_none() {
            one_port_without_bdf(block, f06, options)?;
            return Ok(frame);
        }
        frame.x_p = frame.position(p)?;
        for (name, grid) in &options.children {
            let x_c = frame.position(*grid)?;
            frame.children.push((name.clone(), *grid, x_c));
        }
        Ok(frame)
    }

    /// The basic position of `grid` in metres; 0 is the basic origin.
    /// Without a `.bdf` only `P` is known: it is the origin.
    fn position(&self, grid: u32) -> Result<Vector3<f64>> {
        match self.bdf {
            None => Ok(Vector3::zeros()),
            Some(_) if grid == 0 => Ok(Vector3::zeros()),
            Some(bdf) => {
                let g = bdf.grid(u64::from(grid))?;
                Ok(Vector3::from(g.position) * self.length_scale)
            }
        }
    }

    /// The displacement axes `T_CD` of `grid` (columns in basic).
    fn axes(&self, grid: u32) -> Result<Matrix3<f64>> {
        match self.bdf {
            None => Ok(Matrix3::identity()),
            Some(bdf) => {
                let t = bdf.grid(u64::from(grid))?.axes;
                Ok(Matrix3::from_fn(|i, j| t[i][j]))
            }
        }
    }
}

/// Section 4.7: without the `.bdf` a body is one-port and both tables are
/// printed about `P`; the error lists what is missing.
fn one_port_without_bdf(block: &str, f06: &F06, options: &NastranOptions) -> Result<()> {
    let p = options.parent_grid;
    let mut missing = Vec::new();
    if !options.children.is_empty() {
        let grids: Vec<String> = options
            .children
            .iter()
            .map(|(name, g)| format!("{name} = GRID {g}"))
            .collect();
        missing.push(format!(
            "the child ports ({}) need the .bdf for their positions and displacement axes",
            grids.join(", ")
        ));
    }
    let r = f06.weight.reference_point;
    if r != p {
        missing.push(format!(
            "the weight generator mass is about REFERENCE POINT {r}, not GRID {p} (rerun with \
             PARAM,GRDPNT,{p} or give the .bdf)"
        ));
    }
    let q = f06.meffmass_point;
    if q != p {
        missing.push(format!(
            "the participation factors are about REFERENCE POINT {q} (MEFFMASS), not GRID {p} \
             (rerun with MEFFMASS(GRID={p},ALL)=YES or give the .bdf)"
        ));
    }
    if missing.is_empty() {
        Ok(())
    } else {
        Err(block_error(block, missing.join("; ")))
    }
}

/// Rigid data recovered from `D_P` (step 3), the centre of mass as `P -> G`.
struct Rigid {
    mass: f64,
    pg: Vector3<f64>,
    inertia: Matrix3<f64>,
}

/// Step 3: `m = D_P[0][0] > 0`, `PG = [D_P[1][5], -D_P[0][5], D_P[0][4]] / m`,
/// `J_G = D_P[3..6][3..6] + m [PG]x^2`; the rigid model rebuilt from them
/// must be `D_P` to `1e-5 lambda_max(D_P)`, and `J_G` positive
/// semi-definite.
fn rigid_data(block: &str, d_p: &Matrix6<f64>) -> Result<Rigid> {
    if d_p.iter().any(|x| !x.is_finite()) {
        return Err(block_error(
            block,
            "the weight generator mass, transported to the parent grid, is not finite",
        ));
    }
    let mass = d_p[(0, 0)];
    if mass <= 0.0 {
        return Err(block_error(
            block,
            format!("the weight generator gives the mass {mass}: it must be positive"),
        ));
    }
    let pg = Vector3::new(d_p[(1, 5)], -d_p[(0, 5)], d_p[(0, 4)]) / mass;
    let s = skew(&pg);
    let inertia = d_p.fixed_view::<3, 3>(3, 3) + s * s * mass;
    let rebuilt = rigid_model(mass, &inertia, &(-pg));
    let dense = |m: &Matrix6<f64>| DMatrix::from_column_slice(6, 6, m.as_slice());
    let scale = symmetric_eigenvalues(&dense(d_p), &format!("block `{block}`: D_P"))?
        .iter()
        .fold(0.0f64, |a, x| a.max(x.abs()));
    let gap = norm2(
        &dense(&(rebuilt - d_p)),
        &format!("block `{block}`: rebuilt D_P"),
    )?;
    if gap > RIGID_TOL * scale {
        return Err(block_error(
            block,
            format!(
                "the weight generator mass is not a rigid body's (direction-dependent \
                 masses?): the mass, centre of mass and inertia it gives rebuild it to \
                 {gap:e}, more than {RIGID_TOL:e} lambda_max(D_P) = {:e}",
                RIGID_TOL * scale
            ),
        ));
    }
    check_semidefinite_inertia(&inertia, INERTIA_TOL)
        .map_err(|r| block_error(block, format!("weight generator inertia at G: {r}")))?;
    Ok(Rigid { mass, pg, inertia })
}

/// The kept modes' damping as the block takes it: a common ratio, or one
/// per mode (then the common one is unused).
struct KeptDamping {
    common: Value,
    per_mode: Option<Vec<Value>>,
}

fn kept_damping(block: &str, damping: &ModalDamping, n: usize) -> Result<KeptDamping> {
    match damping {
        ModalDamping::Common(xi) => {
            check_damping_ratio(block, "damping", xi)?;
            Ok(KeptDamping {
                common: xi.clone(),
                per_mode: None,
            })
        }
        ModalDamping::PerMode(list) => {
            if list.len() != n {
                return Err(block_error(
                    block,
                    format!(
                        "damping has {} ratios for {n} kept modes (give one, or one per kept mode)",
                        list.len()
                    ),
                ));
            }
            for (j, xi) in list.iter().enumerate() {
                check_damping_ratio(block, &format!("damping[{}]", j + 1), xi)?;
            }
            Ok(KeptDamping {
                common: Value::Number(0.0),
                per_mode: Some(list.clone()),
            })
        }
    }
}

fn mat3(m: &Matrix3<f64>) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| Value::Number(m[(i, j)])))
}
