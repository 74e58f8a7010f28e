//! The typed body description: one struct of keys per body kind, read from
//! the loose body table ([`BodySpec`]) by validation.
//!
//! Each kind's reader below is the one place that says which keys the
//! kind requires and accepts: a key it does not read is refused ("does not
//! apply"), a required key it does not find is reported with every other
//! missing one. Every error is collected with its key path, so that one
//! pass reports all of them. The assembly receives only these types: a
//! body that reaches it has every key of its kind, read and checked.

use indexmap::IndexMap;
use nalgebra::Vector3;

use super::scope::{Quantity, Scope, ECHO_LEN};
use super::{BodyKind, BodySpec, Matrix3Spec, ModesSpec, ValueSpec, ValuesSpec};
pub use crate::blocks::plate::Edge;
use crate::blocks::UnitAxis;
use crate::error::{Error, Result};
use crate::names::{did_you_mean, echo};

/// The name of the frequency parameter of mode `j` (from 1) of superelement
/// `body`: `w_<body>_<j>` (SUPERELEMENTS.md section 5).
pub(crate) fn frequency_parameter(body: &str, j: usize) -> String {
    format!("w_{body}_{j}")
}

/// Whether `name` has the form of a frequency parameter of `body`
/// (`w_<body>_<digits>`): such names are the body's.
pub(crate) fn is_frequency_parameter_of(name: &str, body: &str) -> bool {
    name.strip_prefix("w_")
        .and_then(|r| r.strip_prefix(body))
        .and_then(|r| r.strip_prefix('_'))
        .is_some_and(|j| !j.is_empty() && j.bytes().all(|c| c.is_ascii_digit()))
}

/// Named points of a body, body frame, m.
pub type Points = IndexMap<String, [Quantity; 3]>;

/// A body of the description, by kind (MODEL_FORMAT.md, "Bodies").
#[derive(Debug, Clone, PartialEq)]
pub enum Body {
    /// A rigid body.
    Rigid(Rigid),
    /// A massless connection body.
    Massless(Massless),
    /// A flexible body given by its modes.
    Flexible(Flexible),
    /// An analytic beam superelement.
    Beam(Beam),
    /// An analytic Kirchhoff plate superelement.
    Plate(Plate),
    /// A body from a NASTRAN SOL 103 run.
    Nastran(Nastran),
    /// A spinning wheel.
    Wheel(Wheel),
    /// A one-dimensional sloshing mass.
    Slosh(Slosh),
}

impl Body {
    /// The kind.
    pub fn kind(&self) -> BodyKind {
        match self {
            Body::Rigid(_) => BodyKind::Rigid,
            Body::Massless(_) => BodyKind::Massless,
            Body::Flexible(_) => BodyKind::Flexible,
            Body::Beam(_) => BodyKind::Beam,
            Body::Plate(_) => BodyKind::Plate,
            Body::Nastran(_) => BodyKind::Nastran,
            Body::Wheel(_) => BodyKind::Wheel,
            Body::Slosh(_) => BodyKind::Slosh,
        }
    }

    /// The modal-frequency uncertainty of a superelement (beam, plate, NASTRAN).
    pub(crate) fn freq_uncertainty(&self) -> Option<&PerMode<f64>> {
        match self {
            Body::Beam(b) => b.freq_uncertainty.as_ref(),
            Body::Plate(p) => p.freq_uncertainty.as_ref(),
            Body::Nastran(n) => n.freq_uncertainty.as_ref(),
            _ => None,
        }
    }
}

/// Rigid body data.
#[derive(Debug, Clone, PartialEq)]
pub struct Rigid {
    /// Mass, kg.
    pub mass: Quantity,
    /// Inertia at the centre of mass, body frame (rows), kg m^2.
    pub inertia: [[Quantity; 3]; 3],
    /// Centre of mass, body frame, m.
    pub com: [Quantity; 3],
    /// Named points, m.
    pub points: Points,
}

/// A massless body: points only.
#[derive(Debug, Clone, PartialEq)]
pub struct Massless {
    /// Named points, m.
    pub points: Points,
}

/// A flexible body given by its clamped-at-`P` modes.
#[derive(Debug, Clone, PartialEq)]
pub struct Flexible {
    /// Total mass, kg.
    pub mass: Quantity,
    /// Inertia at the centre of mass (rows), kg m^2.
    pub inertia: [[Quantity; 3]; 3],
    /// Centre of mass, m.
    pub com: [Quantity; 3],
    /// Named points, m.
    pub points: Points,
    /// Common damping ratio of the modes.
    pub damping: Quantity,
    /// The modes (at least one).
    pub modes: Vec<FlexibleMode>,
}

/// One mode of a flexible body.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexibleMode {
    /// Natural frequency, rad/s.
    pub omega: Quantity,
    /// Participation factors at the parent point (kg^(1/2), kg^(1/2) m).
    pub participation: [Quantity; 6],
    /// Mass-normalised shapes at points of the body (kg^(-1/2), kg^(-1/2) rad).
    pub shapes: IndexMap<String, [Quantity; 6]>,
    /// Damping ratio of this mode (else the body's).
    pub damping: Option<Quantity>,
}

/// One value for every kept mode, or one per kept mode.
#[derive(Debug, Clone, PartialEq)]
pub enum PerMode<T> {
    /// The same for every mode.
    Common(T),
    /// One per kept mode, in mode order.
    Each(Vec<T>),
}

impl<T: Clone> PerMode<T> {
    /// The value of mode `j` (from 0), if the list has one.
    pub fn get(&self, j: usize) -> Option<T> {
        match self {
            PerMode::Common(x) => Some(x.clone()),
            PerMode::Each(v) => v.get(j).cloned(),
        }
    }

    /// The length of the list (`None` for a common value).
    pub(crate) fn list_len(&self) -> Option<usize> {
        match self {
            PerMode::Common(_) => None,
            PerMode::Each(v) => Some(v.len()),
        }
    }
}

/// How a beam's shear modulus is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shear {
    /// Poisson's ratio (dimensionless).
    Poisson(f64),
    /// Shear modulus, Pa.
    Modulus(f64),
}

/// A uniform beam along `x` from `P = 0` to `C = (length, 0, 0)` (SUPERELEMENTS.md 2).
#[derive(Debug, Clone, PartialEq)]
pub struct Beam {
    /// Length, m.
    pub length: f64,
    /// Cross-section area, m^2.
    pub section: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Young's modulus, Pa.
    pub young: f64,
    /// Poisson's ratio or shear modulus.
    pub shear: Shear,
    /// Second moment of area about y, m^4.
    pub iy: f64,
    /// Second moment of area about z, m^4.
    pub iz: f64,
    /// Torsion constant, m^4 (`None`: `iy + iz`).
    pub torsion_constant: Option<f64>,
    /// Number of elements (default 1).
    pub elements: usize,
    /// Number of kept modes (`None`: all).
    pub modes: Option<usize>,
    /// Damping ratios.
    pub damping: PerMode<Quantity>,
    /// Modal frequency uncertainty, %.
    pub freq_uncertainty: Option<PerMode<f64>>,
}

/// A rectangular Kirchhoff plate in its `(x, y)` plane, origin at a corner
/// (SUPERELEMENTS.md 3).
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    /// Length along x, m.
    pub length: f64,
    /// Width along y, m.
    pub width: f64,
    /// Thickness, m.
    pub thickness: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Young's modulus, Pa.
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Points in the plate plane, m.
    pub points: IndexMap<String, [f64; 2]>,
    /// Bogner-Fox-Schmit mesh `[nx, ny]` (`None`: the reference superelement).
    pub mesh: Option<[usize; 2]>,
    /// Clamped edge (mesh only).
    pub clamped_edge: Option<Edge>,
    /// Number of kept modes (`None`: all).
    pub modes: Option<usize>,
    /// Damping ratios.
    pub damping: PerMode<Quantity>,
    /// Modal frequency uncertainty, %.
    pub freq_uncertainty: Option<PerMode<f64>>,
}

/// A body from a NASTRAN SOL 103 run (SUPERELEMENTS.md 4).
#[derive(Debug, Clone, PartialEq)]
pub struct Nastran {
    /// `.f06` path, relative to the model file.
    pub f06: String,
    /// `.bdf` path, relative to the model file.
    pub bdf: Option<String>,
    /// Grid of the parent point.
    pub parent_grid: u32,
    /// Name of the parent point.
    pub parent_point: String,
    /// Child points and their grids.
    pub child_grids: IndexMap<String, u32>,
    /// Number of kept modes (`None`: all printed).
    pub modes: Option<usize>,
    /// Damping ratios.
    pub damping: PerMode<Quantity>,
    /// Modal frequency uncertainty, %.
    pub freq_uncertainty: Option<PerMode<f64>>,
    /// Model length unit, m.
    pub length_scale: f64,
    /// Model mass unit, kg.
    pub mass_scale: f64,
}

/// A spinning wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct Wheel {
    /// Mass, kg.
    pub mass: Quantity,
    /// Axial inertia, kg m^2.
    pub axial_inertia: Quantity,
    /// Radial inertia, kg m^2.
    pub radial_inertia: Quantity,
    /// Spin rate, rad/s.
    pub spin: Quantity,
    /// Centre of the wheel, m.
    pub com: [Quantity; 3],
    /// Spin axis, parent frame.
    pub axis: UnitAxis,
    /// Named points, m.
    pub points: Points,
}

/// A one-dimensional sloshing mass.
#[derive(Debug, Clone, PartialEq)]
pub struct Slosh {
    /// Direction of motion, body frame.
    pub direction: UnitAxis,
    /// Sloshing mass, kg.
    pub mass: Quantity,
    /// Frequency, rad/s.
    pub omega: Quantity,
    /// Damping ratio.
    pub damping: Quantity,
    /// Named points, m.
    pub points: Points,
}

/// `(key, field)` of the loose body `b`: the key is the field's name.
macro_rules! key {
    ($b:ident . $f:ident) => {
        (stringify!($f), &$b.$f)
    };
}

/// Reads the body `name` into its typed description, or `None` with every
/// error in `errors` and warnings (axes normalised) in `warnings`.
pub(crate) fn read(
    scope: &Scope,
    name: &str,
    b: &BodySpec,
    errors: &mut Vec<Error>,
    warnings: &mut Vec<String>,
) -> Option<Body> {
    let key = format!("bodies.{name}");
    let Some(kind) = b.kind else {
        errors.push(scope.error(
            &key,
            "missing `kind` (rigid, massless, flexible, beam, plate, nastran, wheel or slosh)",
        ));
        return None;
    };
    let mut r = Reader {
        scope,
        key,
        kind,
        accepted: Vec::new(),
        missing: Vec::new(),
        errors: Vec::new(),
        warnings: Vec::new(),
    };
    let body = match kind {
        BodyKind::Rigid => Body::Rigid(Rigid {
            mass: r.quantity(key!(b.mass)),
            inertia: r.matrix3(key!(b.inertia)),
            com: r.vector3(key!(b.com)),
            points: r.points(b, true),
        }),
        BodyKind::Massless => Body::Massless(Massless {
            points: r.points(b, true),
        }),
        BodyKind::Flexible => Body::Flexible(Flexible {
            mass: r.quantity(key!(b.mass)),
            inertia: r.matrix3(key!(b.inertia)),
            com: r.vector3(key!(b.com)),
            points: r.points(b, true),
            damping: r.one(key!(b.damping)),
            modes: r.mode_list(b),
        }),
        BodyKind::Beam => Body::Beam(Beam {
            length: r.constant(key!(b.length)),
            section: r.constant(key!(b.section)),
            density: r.constant(key!(b.density)),
            young: r.constant(key!(b.young)),
            shear: r.shear(b),
            iy: r.constant(key!(b.iy)),
            iz: r.constant(key!(b.iz)),
            torsion_constant: r.optional_constant(key!(b.torsion_constant)),
            elements: r.count(key!(b.elements)).unwrap_or(1),
            modes: r.mode_count(b),
            damping: r.per_mode(key!(b.damping)),
            freq_uncertainty: r.uncertainty(key!(b.freq_uncertainty_percent)),
        }),
        BodyKind::Plate => {
            let mesh = r.mesh(key!(b.mesh));
            Body::Plate(Plate {
                length: r.constant(key!(b.length)),
                width: r.constant(key!(b.width)),
                thickness: r.constant(key!(b.thickness)),
                density: r.constant(key!(b.density)),
                young: r.constant(key!(b.young)),
                poisson: r.constant(key!(b.poisson)),
                points: r.plane_points(b),
                clamped_edge: r.edge(key!(b.clamped_edge), mesh.is_some()),
                mesh,
                modes: r.mode_count(b),
                damping: r.per_mode(key!(b.damping)),
                freq_uncertainty: r.uncertainty(key!(b.freq_uncertainty_percent)),
            })
        }
        BodyKind::Nastran => Body::Nastran(r.nastran(b)),
        BodyKind::Wheel => Body::Wheel(Wheel {
            mass: r.quantity(key!(b.mass)),
            axial_inertia: r.quantity(key!(b.axial_inertia)),
            radial_inertia: r.quantity(key!(b.radial_inertia)),
            spin: r.quantity(key!(b.spin)),
            com: r.vector3(key!(b.com)),
            axis: r.wheel_axis(b),
            points: r.points(b, true),
        }),
        BodyKind::Slosh => Body::Slosh(Slosh {
            direction: r.unit_axis(key!(b.direction)),
            mass: r.quantity(key!(b.mass)),
            omega: r.quantity(key!(b.omega)),
            damping: r.one(key!(b.damping)),
            points: r.points(b, true),
        }),
    };
    r.finish(b, body, errors, warnings)
}

/// Reads the keys of one body, recording the keys its kind accepts, those
/// missing, and every error.
struct Reader<'a> {
    scope: &'a Scope,
    /// `bodies.NAME`.
    key: String,
    kind: BodyKind,
    accepted: Vec<&'static str>,
    missing: Vec<&'static str>,
    errors: Vec<Error>,
    warnings: Vec<String>,
}

/// A placeholder where a field could not be read (the body is then not
/// returned).
fn zero() -> Quantity {
    Quantity::number("", 0.0)
}

impl Reader<'_> {
    fn field_key(&self, name: &str) -> String {
        format!("{}.{name}", self.key)
    }

    fn error(&mut self, key: &str, reason: impl Into<String>) {
        self.errors.push(self.scope.error(key, reason));
    }

    fn ok<T>(&mut self, r: Result<T>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                self.errors.push(e);
                None
            }
        }
    }

    /// The field `name` of this kind: accepted, and missing if `required`.
    fn take<'v, T>(
        &mut self,
        (name, v): (&'static str, &'v Option<T>),
        required: bool,
    ) -> Option<&'v T> {
        self.accepted.push(name);
        if v.is_none() && required {
            self.missing.push(name);
        }
        v.as_ref()
    }

    fn quantity(&mut self, field: (&'static str, &Option<ValueSpec>)) -> Quantity {
        let key = self.field_key(field.0);
        match self.take(field, true) {
            Some(v) => {
                let r = self.scope.quantity(v, &key);
                self.ok(r).unwrap_or_else(zero)
            }
            None => zero(),
        }
    }

    fn vector<const N: usize>(&mut self, v: &[ValueSpec], key: &str) -> [Quantity; N] {
        let r = self.scope.quantities(v, N, key);
        let mut it = self.ok(r).unwrap_or_default().into_iter();
        std::array::from_fn(|_| it.next().unwrap_or_else(zero))
    }

    fn vector3(&mut self, field: (&'static str, &Option<Vec<ValueSpec>>)) -> [Quantity; 3] {
        let key = self.field_key(field.0);
        match self.take(field, true) {
            Some(v) => self.vector(v, &key),
            None => std::array::from_fn(|_| zero()),
        }
    }

    fn matrix3(&mut self, field: (&'static str, &Option<Matrix3Spec>)) -> [[Quantity; 3]; 3] {
        let key = self.field_key(field.0);
        let Some(rows) = self.take(field, true) else {
            return std::array::from_fn(|_| std::array::from_fn(|_| zero()));
        };
        if rows.len() != 3 {
            self.error(&key, format!("expected 3 rows, got {}", rows.len()));
        }
        std::array::from_fn(|i| match rows.get(i) {
            Some(row) => self.vector(row, &format!("{key}[{i}]")),
            None => std::array::from_fn(|_| zero()),
        })
    }

    /// The body's named points (3 coordinates each).
    fn points(&mut self, b: &BodySpec, required: bool) -> Points {
        self.accepted.push("points");
        if b.points.is_empty() && required {
            self.missing.push("points");
        }
        let mut out = Points::new();
        for (p, v) in &b.points {
            let key = format!("{}.points.{p}", self.key);
            out.insert(p.clone(), self.vector(v, &key));
        }
        out
    }

    /// A datum of a superelement: a number once constants are folded (its
    /// modes are computed when the model is built).
    fn superelement_number(&mut self, name: &str, v: &ValueSpec) -> Option<f64> {
        let key = self.field_key(name);
        let q = self.scope.quantity(v, &key);
        let q = self.ok(q)?;
        match q.as_number() {
            Some(x) => Some(x),
            None => {
                let params = q.parameter_names().join("`, `");
                self.error(
                    &key,
                    format!(
                        "{name} depends on parameter `{params}`; the modes of a beam, plate or NASTRAN body are computed at build time: put the uncertainty on the modal frequencies with freq_uncertainty_percent"
                    ),
                );
                None
            }
        }
    }

    fn constant(&mut self, field: (&'static str, &Option<ValueSpec>)) -> f64 {
        self.optional_constant_with(field, true).unwrap_or(0.0)
    }

    fn optional_constant(&mut self, field: (&'static str, &Option<ValueSpec>)) -> Option<f64> {
        self.optional_constant_with(field, false)
    }

    fn optional_constant_with(
        &mut self,
        field: (&'static str, &Option<ValueSpec>),
        required: bool,
    ) -> Option<f64> {
        let v = self.take(field, required)?;
        self.superelement_number(field.0, v)
    }

    /// A count (elements): at least 1.
    fn count(&mut self, field: (&'static str, &Option<u32>)) -> Option<usize> {
        let key = self.field_key(field.0);
        let n = *self.take(field, false)?;
        if n == 0 {
            self.error(&key, format!("{} must be at least 1", field.0));
            return None;
        }
        Some(n as usize)
    }

    /// One value for every mode (flexible, slosh: one damping ratio).
    fn one(&mut self, field: (&'static str, &Option<ValuesSpec>)) -> Quantity {
        let key = self.field_key(field.0);
        match self.take(field, true) {
            Some(ValuesSpec::One(v)) => {
                let r = self.scope.quantity(v, &key);
                self.ok(r).unwrap_or_else(zero)
            }
            Some(ValuesSpec::List(_)) => {
                let reason = match self.kind {
                    BodyKind::Flexible => {
                        "one ratio for the body (a mode's own ratio is the `damping` of that mode)"
                    }
                    _ => "one ratio",
                };
                self.error(
                    &key,
                    format!("a {} body takes {reason}", self.kind.keyword()),
                );
                zero()
            }
            None => zero(),
        }
    }

    /// One value or a list by kept mode (superelement damping).
    fn per_mode(&mut self, field: (&'static str, &Option<ValuesSpec>)) -> PerMode<Quantity> {
        let key = self.field_key(field.0);
        match self.take(field, true) {
            Some(ValuesSpec::One(v)) => {
                let r = self.scope.quantity(v, &key);
                PerMode::Common(self.ok(r).unwrap_or_else(zero))
            }
            Some(ValuesSpec::List(list)) => {
                let mut out = Vec::with_capacity(list.len());
                for (j, v) in list.iter().enumerate() {
                    let r = self.scope.quantity(v, &format!("{key}[{j}]"));
                    out.push(self.ok(r).unwrap_or_else(zero));
                }
                if out.is_empty() {
                    self.error(&key, "an empty list (give one ratio, or one per kept mode)");
                }
                PerMode::Each(out)
            }
            None => PerMode::Common(zero()),
        }
    }

    /// `freq_uncertainty_percent`: constant percentages in `[0, 100)`.
    fn uncertainty(&mut self, field: (&'static str, &Option<ValuesSpec>)) -> Option<PerMode<f64>> {
        let key = self.field_key(field.0);
        let percent = |r: &mut Self, v: &ValueSpec, key: &str| -> f64 {
            let q = r.scope.number(v, key);
            match r.ok(q) {
                Some(p) if (0.0..100.0).contains(&p) => p,
                Some(p) => {
                    r.error(
                        key,
                        format!("{p} % is not in [0, 100) (the frequency must stay positive)"),
                    );
                    0.0
                }
                None => 0.0,
            }
        };
        match self.take(field, false)? {
            ValuesSpec::One(v) => Some(PerMode::Common(percent(self, v, &key))),
            ValuesSpec::List(list) => Some(PerMode::Each(
                list.iter()
                    .enumerate()
                    .map(|(j, v)| percent(self, v, &format!("{key}[{j}]")))
                    .collect(),
            )),
        }
    }

    /// `modes = n` of a superelement (beam, plate, NASTRAN): at least 1.
    fn mode_count(&mut self, b: &BodySpec) -> Option<usize> {
        let key = self.field_key("modes");
        match self.take(key!(b.modes), false)? {
            ModesSpec::Count(0) => {
                self.error(
                    &key,
                    "modes = 0: keep at least one mode (use a rigid body otherwise)",
                );
                None
            }
            ModesSpec::Count(n) => Some(*n as usize),
            ModesSpec::List(_) => {
                self.error(
                    &key,
                    format!(
                        "a {} body takes the number of modes to keep",
                        self.kind.keyword()
                    ),
                );
                None
            }
        }
    }

    /// The modes of a flexible body.
    fn mode_list(&mut self, b: &BodySpec) -> Vec<FlexibleMode> {
        let key = self.field_key("modes");
        let modes = match self.take(key!(b.modes), true) {
            Some(ModesSpec::List(modes)) => modes,
            Some(ModesSpec::Count(_)) => {
                self.error(&key, "a flexible body needs a list of modes");
                return Vec::new();
            }
            None => return Vec::new(),
        };
        let mut out = Vec::with_capacity(modes.len());
        for (i, m) in modes.iter().enumerate() {
            let mk = format!("{key}[{i}]");
            let omega = self.scope.quantity(&m.omega, &format!("{mk}.omega"));
            let damping = m
                .damping
                .as_ref()
                .map(|d| self.scope.quantity(d, &format!("{mk}.damping")));
            let participation = self.vector(&m.participation, &format!("{mk}.participation"));
            let mut shapes = IndexMap::new();
            for (point, shape) in &m.shapes {
                let sk = format!("{mk}.shapes.{point}");
                if !b.points.contains_key(point) {
                    self.error(
                        &sk,
                        format!(
                            "`{}` is not a point of `{}`{}",
                            echo(point, ECHO_LEN),
                            self.key.trim_start_matches("bodies."),
                            did_you_mean(point, b.points.keys().map(String::as_str))
                        ),
                    );
                } else {
                    shapes.insert(point.clone(), self.vector(shape, &sk));
                }
            }
            out.push(FlexibleMode {
                omega: self.ok(omega).unwrap_or_else(zero),
                participation,
                shapes,
                damping: damping.and_then(|d| self.ok(d)),
            });
        }
        out
    }

    /// Exactly one of `poisson` and `shear`.
    fn shear(&mut self, b: &BodySpec) -> Shear {
        let poisson = self.optional_constant(key!(b.poisson));
        let shear = self.optional_constant(key!(b.shear));
        match (poisson, shear, b.poisson.is_some(), b.shear.is_some()) {
            (Some(nu), None, _, false) => Shear::Poisson(nu),
            (None, Some(g), false, _) => Shear::Modulus(g),
            (_, _, true, true) | (_, _, false, false) => {
                let key = self.key.clone();
                self.error(&key, "a beam needs exactly one of `poisson` and `shear`");
                Shear::Poisson(0.0)
            }
            // The one given could not be read (reported).
            _ => Shear::Poisson(0.0),
        }
    }

    /// A plate's points: two coordinates in its plane.
    fn plane_points(&mut self, b: &BodySpec) -> IndexMap<String, [f64; 2]> {
        self.accepted.push("points");
        if b.points.is_empty() {
            self.missing.push("points");
        }
        let mut out = IndexMap::new();
        for (p, v) in &b.points {
            let key = format!("{}.points.{p}", self.key);
            if v.len() != 2 {
                self.error(
                    &key,
                    format!(
                        "expected 2 values (x, y in the plate plane), got {}",
                        v.len()
                    ),
                );
                continue;
            }
            let x = self.superelement_number(&format!("points.{p}[0]"), &v[0]);
            let y = self.superelement_number(&format!("points.{p}[1]"), &v[1]);
            if let (Some(x), Some(y)) = (x, y) {
                out.insert(p.clone(), [x, y]);
            }
        }
        out
    }

    fn mesh(&mut self, field: (&'static str, &Option<Vec<u32>>)) -> Option<[usize; 2]> {
        let key = self.field_key(field.0);
        let m = self.take(field, false)?;
        match m.as_slice() {
            [nx, ny] if *nx >= 1 && *ny >= 1 => Some([*nx as usize, *ny as usize]),
            _ => {
                self.error(
                    &key,
                    format!("expected [nx, ny], two counts of at least 1, got {m:?}"),
                );
                None
            }
        }
    }

    fn edge(&mut self, field: (&'static str, &Option<String>), mesh: bool) -> Option<Edge> {
        let key = self.field_key(field.0);
        let e = self.take(field, false)?;
        const EDGES: [Edge; 4] = [Edge::X0, Edge::X1, Edge::Y0, Edge::Y1];
        let Some(edge) = EDGES.iter().find(|x| x.name() == e) else {
            let hint = did_you_mean(e, EDGES.iter().map(|x| x.name()));
            let error = self
                .scope
                .error(
                    &key,
                    format!(
                        "`{}` is not an edge (x0, x1, y0 or y1){hint}",
                        echo(e, ECHO_LEN)
                    ),
                )
                .with_name(e.as_str());
            self.errors.push(error);
            return None;
        };
        if !mesh {
            self.error(
                &key,
                "clamped_edge needs a `mesh` (the reference superelement is clamped at its parent point)",
            );
        }
        Some(*edge)
    }

    fn nastran(&mut self, b: &BodySpec) -> Nastran {
        let f06 = self.take(key!(b.f06), true).cloned().unwrap_or_default();
        let bdf = self.take(key!(b.bdf), false).cloned();
        let parent_grid = self.take(key!(b.parent_grid), true).copied().unwrap_or(0);
        let parent_point = self
            .take(key!(b.parent_point), false)
            .cloned()
            .unwrap_or_else(|| "P".into());
        self.accepted.push("child_grids");
        for (point, grid) in &b.child_grids {
            let key = format!("{}.child_grids.{point}", self.key);
            if *point == parent_point {
                self.error(&key, format!("`{point}` is the parent point"));
            }
            if *grid == parent_grid {
                self.error(&key, format!("GRID {grid} is the parent grid"));
            }
        }
        if !b.child_grids.is_empty() && bdf.is_none() {
            let key = self.key.clone();
            self.error(
                &key,
                "a NASTRAN body with child_grids needs its `bdf` (the positions of the grids)",
            );
        }
        let scale = |r: &mut Self, field: (&'static str, &Option<ValueSpec>)| -> f64 {
            let key = r.field_key(field.0);
            match r.optional_constant(field) {
                None => 1.0,
                Some(x) if x > 0.0 => x,
                Some(x) => {
                    r.error(&key, format!("{x} is not a positive scale"));
                    1.0
                }
            }
        };
        Nastran {
            f06,
            bdf,
            parent_grid,
            child_grids: b.child_grids.clone(),
            parent_point,
            modes: self.mode_count(b),
            damping: self.per_mode(key!(b.damping)),
            freq_uncertainty: self.uncertainty(key!(b.freq_uncertainty_percent)),
            length_scale: scale(self, key!(b.length_scale)),
            mass_scale: scale(self, key!(b.mass_scale)),
        }
    }

    /// A constant unit axis (normalised with a warning when within
    /// [`UnitAxis::NORMALISE_TOL`] of unit norm).
    fn unit_axis(&mut self, field: (&'static str, &Option<Vec<ValueSpec>>)) -> UnitAxis {
        let key = self.field_key(field.0);
        self.take(field, true)
            .and_then(|v| self.axis_of(v, &key))
            .unwrap_or_else(UnitAxis::x)
    }

    fn axis_of(&mut self, v: &[ValueSpec], key: &str) -> Option<UnitAxis> {
        let x = self.scope.numbers(v, 3, key);
        let x = self.ok(x)?;
        match UnitAxis::new(Vector3::new(x[0], x[1], x[2]), key) {
            Ok((axis, warning)) => {
                self.warnings.extend(warning);
                Some(axis)
            }
            Err(e) => {
                let reason = match e {
                    Error::Numerical { reason, .. } => reason,
                    other => other.to_string(),
                };
                self.error(key, reason);
                None
            }
        }
    }

    /// A wheel's axis: `axis`, or `azimuth` and `elevation`.
    fn wheel_axis(&mut self, b: &BodySpec) -> UnitAxis {
        let key = self.key.clone();
        let axis = self.take(key!(b.axis), false);
        let az = self.take(key!(b.azimuth), false);
        let el = self.take(key!(b.elevation), false);
        let found = match (axis, az, el) {
            (Some(a), None, None) => self.axis_of(a, &format!("{key}.axis")),
            (None, Some(az), Some(el)) => {
                let az = self.scope.number(az, &format!("{key}.azimuth"));
                let el = self.scope.number(el, &format!("{key}.elevation"));
                match (self.ok(az), self.ok(el)) {
                    (Some(az), Some(el)) => {
                        let a = UnitAxis::from_azimuth_elevation(az, el);
                        self.ok(a)
                    }
                    _ => None,
                }
            }
            (Some(_), _, _) => {
                self.error(
                    &key,
                    "the wheel gives both `axis` and `azimuth`/`elevation`: give one of them",
                );
                None
            }
            (None, None, None) => {
                self.error(&key, "a wheel needs `axis`, or `azimuth` and `elevation`");
                None
            }
            (None, _, _) => {
                self.error(&key, "a wheel needs both `azimuth` and `elevation`");
                None
            }
        };
        found.unwrap_or_else(UnitAxis::x)
    }

    /// The keys missing and those that do not apply, then the body if no
    /// error was found.
    fn finish(
        mut self,
        b: &BodySpec,
        body: Body,
        errors: &mut Vec<Error>,
        warnings: &mut Vec<String>,
    ) -> Option<Body> {
        let kind = self.kind.keyword();
        if !self.missing.is_empty() {
            let list: Vec<String> = self.missing.iter().map(|k| format!("`{k}`")).collect();
            let key = self.key.clone();
            self.errors.insert(
                0,
                self.scope
                    .error(&key, format!("a {kind} body needs {}", list.join(", "))),
            );
        }
        for g in b.keys_given() {
            if !self.accepted.contains(&g) {
                let key = self.field_key(g);
                self.error(&key, format!("`{g}` does not apply to a {kind} body"));
            }
        }
        warnings.append(&mut self.warnings);
        if self.errors.is_empty() {
            Some(body)
        } else {
            errors.append(&mut self.errors);
            None
        }
    }
}
