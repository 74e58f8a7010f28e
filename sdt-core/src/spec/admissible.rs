//! Admissibility of the body data the user gives, over the whole parameter
//! box: masses, principal inertias, wheel and slosh data, and the residual
//! mass `D_P - L^T L` of flexible bodies.
//!
//! Each body's data is evaluated at the corners of the box of the
//! parameters it depends on (at most `2^10` corners; beyond ten parameters,
//! [`SAMPLES`] seeded random corners) and at the nominal. A mass, a principal
//! inertia or a residual mass that is not positive somewhere makes the
//! model singular there: an error naming the corner. A corner where the
//! principal inertias break the triangle inequality while the nominal
//! keeps it is only a warning: uncertainty boxes are often drawn entry by
//! entry (each of three inertias 20 %), and such corners are no physical
//! body but a valid LFT.

use indexmap::IndexMap;
use nalgebra::{Matrix3, Matrix6, Vector3};
use rand::{rngs::StdRng, Rng, SeedableRng};

use super::kinds::Body;
use super::scope::{Point, Quantity, Scope};
use super::validate::Findings;
use super::{BodyKind, ModelSpec};
use crate::blocks::flexible::residual_mass_deficit;
use crate::error::Result;
use crate::kinematics::rigid_model;
use crate::lft::Parameter;

/// Largest number of parameters whose box corners are all visited (`2^10`).
pub const MAX_CORNER_PARAMS: usize = 10;

/// Random corners visited when a body depends on more parameters.
pub const SAMPLES: usize = 1024;

/// Relative tolerance of the triangle inequality `I1 + I2 >= I3` and of a
/// wheel's `I_axial <= 2 I_radial`.
const TRIANGLE_TOL: f64 = 1e-9;

/// A finding at one parameter point.
struct Issue {
    /// Key path of the datum.
    key: String,
    /// What it is (one finding per body and `what`).
    what: &'static str,
    reason: String,
    /// Only the triangle inequality: a warning off the nominal.
    triangle: bool,
}

/// The admissibility remarks of every body at the parameter values `at`
/// (physical units; parameters not listed at their nominal): principal
/// inertias that break the triangle inequality there, and any datum that is
/// not admissible there, one line each with the key path. For `--set`: a
/// model evaluated at such a point is no physical body.
pub fn warnings_at(spec: &ModelSpec, file: &str, at: &Point) -> Result<Vec<String>> {
    let scope = &Scope::new(spec, file)?;
    let mut out = Vec::new();
    for (name, body) in &spec.bodies {
        let (mut errors, mut warnings) = (Vec::new(), Vec::new());
        let Some(typed) = super::kinds::read(scope, name, body, &mut errors, &mut warnings) else {
            continue;
        };
        let Some(data) = Data::of(spec, name, &typed) else {
            continue;
        };
        for issue in data.issues(scope, at)? {
            out.push(format!(
                "{}: at {}: {}",
                issue.key,
                describe(at),
                issue.reason
            ));
        }
    }
    Ok(out)
}

/// Checks every body over its parameter box; errors and warnings go to `f`.
pub(crate) fn check_box(
    spec: &ModelSpec,
    scope: &Scope,
    bodies: &IndexMap<String, Body>,
    f: &mut Findings,
) {
    for (name, body) in bodies {
        if let Some(data) = Data::of(spec, name, body) {
            data.check(scope, f);
        }
    }
}

/// `m = 800, J1 = 60` (the values of the point), or "the nominal".
fn describe(at: &Point) -> String {
    if at.is_empty() {
        return "the nominal".into();
    }
    at.iter()
        .map(|(n, x)| format!("{n} = {x}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The data of one body that admissibility reads (rigid, flexible, wheel,
/// slosh; the superelements are checked when their data are computed).
struct Data<'a> {
    kind: BodyKind,
    /// `bodies.NAME`.
    key: String,
    mass: &'a Quantity,
    /// Rigid, flexible: the inertia at the centre of mass (rows).
    inertia: Option<&'a [[Quantity; 3]; 3]>,
    /// Rigid, flexible: the centre of mass.
    com: Option<&'a [Quantity; 3]>,
    /// Flexible: the parent port's point (its joint point, or the base point).
    parent: Option<&'a [Quantity; 3]>,
    /// Flexible: the participation rows.
    participation: Vec<&'a [Quantity; 6]>,
    /// Wheel: axial and radial inertias.
    wheel: Option<(&'a Quantity, &'a Quantity)>,
    /// Slosh: the frequency.
    omega: Option<&'a Quantity>,
}

impl<'a> Data<'a> {
    fn of(spec: &'a ModelSpec, name: &str, body: &'a Body) -> Option<Data<'a>> {
        let parent_point = || {
            spec.joints
                .values()
                .find_map(|j| {
                    super::validate::split_point(&j.child)
                        .filter(|(b, _)| *b == name)
                        .map(|(_, p)| p)
                })
                .or((spec.base.body == name).then_some(spec.base.point.as_str()))
        };
        let mut d = Data {
            kind: body.kind(),
            key: format!("bodies.{name}"),
            mass: match body {
                Body::Rigid(b) => &b.mass,
                Body::Flexible(b) => &b.mass,
                Body::Wheel(b) => &b.mass,
                Body::Slosh(b) => &b.mass,
                _ => return None,
            },
            inertia: None,
            com: None,
            parent: None,
            participation: Vec::new(),
            wheel: None,
            omega: None,
        };
        match body {
            Body::Rigid(b) => {
                d.inertia = Some(&b.inertia);
                d.com = Some(&b.com);
            }
            Body::Flexible(b) => {
                d.inertia = Some(&b.inertia);
                d.com = Some(&b.com);
                d.parent = parent_point().and_then(|p| b.points.get(p));
                d.participation = b.modes.iter().map(|m| &m.participation).collect();
            }
            Body::Wheel(b) => d.wheel = Some((&b.axial_inertia, &b.radial_inertia)),
            Body::Slosh(b) => d.omega = Some(&b.omega),
            _ => {}
        }
        Some(d)
    }

    fn inertia(&self) -> Vec<&'a Quantity> {
        self.inertia.into_iter().flatten().flatten().collect()
    }

    /// Every value this body's checks read.
    fn all_values(&self) -> Vec<&'a Quantity> {
        let mut all = vec![self.mass];
        if let Some((a, r)) = self.wheel {
            all.extend([a, r]);
        }
        all.extend(self.omega);
        all.extend(self.inertia());
        all.extend(self.com.into_iter().flatten());
        all.extend(self.parent.into_iter().flatten());
        all.extend(self.participation.iter().copied().flatten());
        all
    }

    /// The checks of the body (the `what` of their issues), each with the
    /// values it reads: the corners of each check are those of the
    /// parameters its own data depend on.
    fn groups(&self) -> Vec<(&'static [&'static str], Vec<&'a Quantity>)> {
        let mass: (&'static [&'static str], Vec<&'a Quantity>) = (&["mass"], vec![self.mass]);
        match self.kind {
            BodyKind::Wheel => {
                let inertias = self.wheel.map(|(a, r)| vec![a, r]).unwrap_or_default();
                vec![mass, (&["axial", "radial", "triangle"], inertias)]
            }
            BodyKind::Slosh => vec![mass, (&["omega"], self.omega.into_iter().collect())],
            BodyKind::Flexible => vec![
                mass,
                (&["inertia", "triangle"], self.inertia()),
                (&["residual"], self.all_values()),
            ],
            _ => vec![mass, (&["inertia", "triangle"], self.inertia())],
        }
    }

    /// The nominal, then for each check the corners of the box of the
    /// parameters it depends on (all of them up to [`MAX_CORNER_PARAMS`]
    /// parameters, else [`SAMPLES`] seeded at random).
    fn check(&self, scope: &Scope, f: &mut Findings) {
        let nominal = match self.issues(scope, &[]) {
            Ok(issues) => issues,
            Err(e) => return f.push(e),
        };
        let mut reported: Vec<&'static str> = Vec::new();
        for issue in nominal {
            reported.push(issue.what);
            f.push(scope.error(&issue.key, issue.reason));
        }
        for (whats, values) in self.groups() {
            if whats.iter().any(|w| reported.contains(w)) {
                continue;
            }
            let params: Vec<&Parameter> = scope
                .parameters()
                .filter(|p| {
                    values
                        .iter()
                        .any(|q| q.parameter_names().contains(&p.name()))
                })
                .collect();
            if params.is_empty() {
                continue;
            }
            if let Err(e) = self.check_corners(scope, f, whats, &params) {
                f.push(e);
            }
        }
    }

    fn check_corners(
        &self,
        scope: &Scope,
        f: &mut Findings,
        whats: &[&'static str],
        params: &[&Parameter],
    ) -> Result<()> {
        let k = params.len();
        // Each corner: for every parameter, its upper bound (true) or lower.
        let corners: Vec<Vec<bool>> = if k <= MAX_CORNER_PARAMS {
            (0..1usize << k)
                .map(|bits| (0..k).map(|i| bits >> i & 1 == 1).collect())
                .collect()
        } else {
            let mut rng = StdRng::seed_from_u64(0x5d7_b0c5);
            (0..SAMPLES)
                .map(|_| (0..k).map(|_| rng.gen::<bool>()).collect())
                .collect()
        };
        // The first corner where the triangle inequality breaks, and how many.
        let mut warned: Option<(String, usize)> = None;
        for corner in &corners {
            let at: Vec<(&str, f64)> = params
                .iter()
                .zip(corner)
                .map(|(p, &upper)| (p.name(), if upper { p.hi() } else { p.lo() }))
                .collect();
            let place = format!("at the corner {} of the parameter box", describe(&at));
            for issue in self.issues(scope, &at)? {
                if !whats.contains(&issue.what) {
                    continue;
                }
                if !issue.triangle {
                    f.push(scope.error(
                        &issue.key,
                        format!("{place}, {} (the model is singular there)", issue.reason),
                    ));
                    return Ok(());
                }
                match &mut warned {
                    Some((_, n)) => *n += 1,
                    None => warned = Some((format!("{}: {place}, {}", issue.key, issue.reason), 1)),
                }
            }
        }
        if let Some((text, n)) = warned {
            f.warnings.push(format!(
                "{text} ({n} of {} corners; the nominal keeps it)",
                corners.len()
            ));
        }
        Ok(())
    }

    /// What is wrong with the body's data at `at`.
    fn issues(&self, scope: &Scope, at: &Point) -> Result<Vec<Issue>> {
        let value = |q: Option<&Quantity>| -> Result<Option<f64>> {
            q.map(|q| scope.at(q, at)).transpose()
        };
        let mut out = Vec::new();
        let mut issue = |field: &str, what, reason: String, triangle| {
            out.push(Issue {
                key: format!("{}.{field}", self.key),
                what,
                reason,
                triangle,
            })
        };
        match self.kind {
            BodyKind::Wheel => {
                let (m, axial, radial) = (
                    value(Some(self.mass))?,
                    value(self.wheel.map(|w| w.0))?,
                    value(self.wheel.map(|w| w.1))?,
                );
                if let Some(m) = m.filter(|m| *m < 0.0) {
                    issue(
                        "mass",
                        "mass",
                        format!("the wheel mass {m} is negative"),
                        false,
                    );
                }
                if let Some(r) = radial.filter(|r| *r < 0.0) {
                    issue(
                        "radial_inertia",
                        "radial",
                        format!("the radial inertia {r} is negative"),
                        false,
                    );
                }
                match (axial, radial) {
                    (Some(a), _) if a <= 0.0 => issue(
                        "axial_inertia",
                        "axial",
                        format!("the axial inertia {a} is not positive"),
                        false,
                    ),
                    // A momentum device (radial inertia 0, counted in its
                    // parent) has no inertia ellipsoid to check.
                    (Some(a), Some(r)) if r > 0.0 && a > 2.0 * r * (1.0 + TRIANGLE_TOL) => issue(
                        "axial_inertia",
                        "triangle",
                        format!("the axial inertia {a} exceeds twice the radial inertia {r} (the triangle inequality; a thin disc is the limit)"),
                        true,
                    ),
                    _ => {}
                }
            }
            BodyKind::Slosh => {
                if let Some(m) = value(Some(self.mass))?.filter(|m| *m <= 0.0) {
                    issue(
                        "mass",
                        "mass",
                        format!("the sloshing mass {m} is not positive"),
                        false,
                    );
                }
                if let Some(w) = value(self.omega)?.filter(|w| *w <= 0.0) {
                    issue(
                        "omega",
                        "omega",
                        format!("the sloshing frequency {w} is not positive"),
                        false,
                    );
                }
            }
            _ => {
                let Some(m) = value(Some(self.mass))? else {
                    return Ok(out);
                };
                if m <= 0.0 {
                    issue(
                        "mass",
                        "mass",
                        format!("the mass {m} is not positive"),
                        false,
                    );
                }
                let Some(j) = matrix3(scope, at, self.inertia)? else {
                    return Ok(out);
                };
                let moments = principal_moments(&j);
                let definite = matches!(moments, Ok(p) if p[0] > 0.0);
                match moments {
                    Err(reason) => issue("inertia", "inertia", reason, false),
                    Ok(p) if p[0] <= 0.0 => issue(
                        "inertia",
                        "inertia",
                        format!("the inertia is not positive definite (principal moments {})", list(&p)),
                        false,
                    ),
                    Ok(p) if p[0] + p[1] < p[2] * (1.0 - TRIANGLE_TOL) => issue(
                        "inertia",
                        "triangle",
                        format!("the principal moments {} violate the triangle inequality I1 + I2 >= I3", list(&p)),
                        true,
                    ),
                    Ok(_) => {}
                }
                // The residual mass of a singular body says nothing more.
                if m > 0.0 && definite {
                    if let Some(reason) = self.residual_issue(scope, at, m, &j)? {
                        issue("modes", "residual", reason, false);
                    }
                }
            }
        }
        Ok(out)
    }

    /// The residual mass `D_P - L^T L` of a flexible body, which must be
    /// positive semi-definite: the mass left at high frequency, when every
    /// mode lags behind.
    fn residual_issue(
        &self,
        scope: &Scope,
        at: &Point,
        m: f64,
        j: &Matrix3<f64>,
    ) -> Result<Option<String>> {
        let rows = &self.participation;
        let (Some(com), Some(p), false) = (
            vector3(scope, at, self.com)?,
            vector3(scope, at, self.parent)?,
            rows.is_empty(),
        ) else {
            return Ok(None);
        };
        let d_p = rigid_model(m, j, &(p - com));
        let mut ltl = Matrix6::zeros();
        for row in rows {
            let mut l = nalgebra::RowVector6::zeros();
            for (i, q) in row.iter().enumerate() {
                l[i] = scope.at(q, at)?;
            }
            ltl += l.transpose() * l;
        }
        let residual = d_p - ltl;
        let Ok(deficit) = residual_mass_deficit(&d_p, &residual, "the residual mass check") else {
            return Ok(Some(
                "the residual mass D_P - L^T L has no eigenvalues (not finite?)".into(),
            ));
        };
        Ok(deficit.map(|smallest| {
            format!(
                "the residual mass D_P - L^T L is not positive semi-definite: smallest eigenvalue {} (kg, kg m, kg m^2 units; the modes carry more mass than the body)",
                short(smallest)
            )
        }))
    }
}

/// A 3-vector of quantities at `at`.
fn vector3(scope: &Scope, at: &Point, v: Option<&[Quantity; 3]>) -> Result<Option<Vector3<f64>>> {
    let Some(v) = v else { return Ok(None) };
    Ok(Some(Vector3::new(
        scope.at(&v[0], at)?,
        scope.at(&v[1], at)?,
        scope.at(&v[2], at)?,
    )))
}

/// A 3x3 matrix of quantities (rows) at `at`.
fn matrix3(
    scope: &Scope,
    at: &Point,
    v: Option<&[[Quantity; 3]; 3]>,
) -> Result<Option<Matrix3<f64>>> {
    let Some(v) = v else { return Ok(None) };
    let mut m = Matrix3::zeros();
    for (i, row) in v.iter().enumerate() {
        for (j, q) in row.iter().enumerate() {
            m[(i, j)] = scope.at(q, at)?;
        }
    }
    Ok(Some(m))
}

/// The principal moments, ascending, of a symmetric inertia (kg m^2).
fn principal_moments(j: &Matrix3<f64>) -> std::result::Result<[f64; 3], String> {
    if j.iter().any(|x| !x.is_finite()) {
        return Err("the inertia has non-finite entries".into());
    }
    let scale = j.norm().max(f64::MIN_POSITIVE);
    if (j - j.transpose()).norm() > 1e-9 * scale {
        return Err(format!("the inertia is not symmetric: {j:?}"));
    }
    let sym = 0.5 * (j + j.transpose());
    let e = crate::linalg::symmetric_eigenvalues(
        &nalgebra::DMatrix::from_column_slice(3, 3, sym.as_slice()),
        "principal moments of the inertia",
    )
    .map_err(|e| e.to_string())?;
    let mut m = [e[0], e[1], e[2]];
    m.sort_by(f64::total_cmp);
    Ok(m)
}

/// `x` to at most 7 significant digits, as Rust prints it (`-614.1176`, `1e-9`).
fn short(x: f64) -> String {
    format!("{x:.6e}").parse::<f64>().unwrap_or(x).to_string()
}

/// `[32, 60, 96]` with at most 7 significant digits.
fn list(x: &[f64]) -> String {
    let parts: Vec<String> = x.iter().map(|v| short(*v)).collect();
    format!("[{}]", parts.join(", "))
}
