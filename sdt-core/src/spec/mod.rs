//! The model description (MODEL_FORMAT.md): serde types shared by model
//! files (TOML or JSON), the `sdt_model!` macro and the builder API, with
//! loading that reports the file and the key path of every error.

pub mod admissible;
pub mod expr;
pub mod kinds;
pub mod scope;
pub mod validate;

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A numeric field: a number, or a string naming a constant or parameter or
/// holding an expression over them.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ValueSpec {
    /// A number.
    Number(f64),
    /// A name or an expression (see [`expr`]).
    Text(String),
}

impl<'de> Deserialize<'de> for ValueSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = ValueSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, or a string with a constant, a parameter or an expression")
            }
            fn visit_f64<E>(self, x: f64) -> std::result::Result<ValueSpec, E> {
                Ok(ValueSpec::Number(x))
            }
            fn visit_i64<E>(self, x: i64) -> std::result::Result<ValueSpec, E> {
                Ok(ValueSpec::Number(x as f64))
            }
            fn visit_u64<E>(self, x: u64) -> std::result::Result<ValueSpec, E> {
                Ok(ValueSpec::Number(x as f64))
            }
            fn visit_str<E>(self, s: &str) -> std::result::Result<ValueSpec, E> {
                Ok(ValueSpec::Text(s.to_string()))
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl From<f64> for ValueSpec {
    fn from(x: f64) -> Self {
        ValueSpec::Number(x)
    }
}

/// A whole model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Model name (an identifier: it names generated types and C symbols).
    pub name: String,
    /// Named constants, in order (each may use earlier ones).
    #[serde(deserialize_with = "unique_keys", default)]
    pub constants: IndexMap<String, ValueSpec>,
    /// Parameters.
    #[serde(deserialize_with = "unique_keys", default)]
    pub params: IndexMap<String, ParamSpec>,
    /// Bodies.
    #[serde(deserialize_with = "unique_keys")]
    pub bodies: IndexMap<String, BodySpec>,
    /// Joints: how each non-base body hangs from its parent.
    #[serde(deserialize_with = "unique_keys", default)]
    pub joints: IndexMap<String, JointSpec>,
    /// Loop closures.
    #[serde(default)]
    pub closures: Vec<ClosureSpec>,
    /// The base body and its boundary condition.
    pub base: BaseSpec,
    /// Inputs, in order.
    #[serde(default)]
    pub inputs: Vec<InputSpec>,
    /// Outputs, in order.
    #[serde(default)]
    pub outputs: Vec<OutputSpec>,
}

/// A parameter: nominal and one range form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamSpec {
    /// Nominal value (SI, rad for angles); may use constants.
    pub nominal: ValueSpec,
    /// `[lo, hi]`, in the units of the nominal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<[ValueSpec; 2]>,
    /// Nominal plus or minus this percentage of it, %.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub percent: Option<ValueSpec>,
    /// Nominal plus or minus this amount, in the units of the nominal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plus_minus: Option<ValueSpec>,
    /// A joint angle (LFT through `tan(theta / 4)`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub angle: bool,
}

/// A 3x3 matrix of values (rows).
pub type Matrix3Spec = Vec<Vec<ValueSpec>>;
/// Named points in a body frame, m.
pub type PointsSpec = IndexMap<String, Vec<ValueSpec>>;

/// Kind of body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BodyKind {
    /// Rigid body (`mass`, `inertia`, `com`, `points`).
    Rigid,
    /// Massless connection body (`points`).
    Massless,
    /// Flexible body (`damping`, `modes` with participation factors at the parent point).
    Flexible,
    /// Analytic beam.
    Beam,
    /// Analytic plate.
    Plate,
    /// NASTRAN SOL 103 body.
    Nastran,
    /// Spinning wheel.
    Wheel,
    /// 1-D sloshing mass.
    Slosh,
}

impl BodyKind {
    /// The `kind` keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            BodyKind::Rigid => "rigid",
            BodyKind::Massless => "massless",
            BodyKind::Flexible => "flexible",
            BodyKind::Beam => "beam",
            BodyKind::Plate => "plate",
            BodyKind::Nastran => "nastran",
            BodyKind::Wheel => "wheel",
            BodyKind::Slosh => "slosh",
        }
    }
}

/// `modes`: a list of modes (flexible body) or a count of modes kept (NASTRAN body).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ModesSpec {
    /// Number of modes kept.
    Count(u32),
    /// Modes at the parent point.
    List(Vec<ModeSpec>),
}

impl<'de> Deserialize<'de> for ModesSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = ModesSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a list of modes, or a number of modes to keep")
            }
            fn visit_u64<E: serde::de::Error>(self, x: u64) -> std::result::Result<ModesSpec, E> {
                u32::try_from(x)
                    .map(ModesSpec::Count)
                    .map_err(|_| E::custom(format!("{x} modes is too many")))
            }
            fn visit_i64<E: serde::de::Error>(self, x: i64) -> std::result::Result<ModesSpec, E> {
                u32::try_from(x)
                    .map(ModesSpec::Count)
                    .map_err(|_| E::custom(format!("{x} is not a number of modes")))
            }
            // Element by element, so that errors inside a mode keep their path.
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<ModesSpec, A::Error> {
                let mut modes = Vec::new();
                while let Some(m) = seq.next_element::<ModeSpec>()? {
                    modes.push(m);
                }
                Ok(ModesSpec::List(modes))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// One value for every kept mode, or a list with one value per kept mode
/// (`damping` and `freq_uncertainty_percent` of a superelement body).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ValuesSpec {
    /// The same value for every mode.
    One(ValueSpec),
    /// One value per kept mode, in mode order.
    List(Vec<ValueSpec>),
}

impl<'de> Deserialize<'de> for ValuesSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = ValuesSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or an expression, or a list of them (one per kept mode)")
            }
            fn visit_f64<E>(self, x: f64) -> std::result::Result<ValuesSpec, E> {
                Ok(ValuesSpec::One(ValueSpec::Number(x)))
            }
            fn visit_i64<E>(self, x: i64) -> std::result::Result<ValuesSpec, E> {
                Ok(ValuesSpec::One(ValueSpec::Number(x as f64)))
            }
            fn visit_u64<E>(self, x: u64) -> std::result::Result<ValuesSpec, E> {
                Ok(ValuesSpec::One(ValueSpec::Number(x as f64)))
            }
            fn visit_str<E>(self, s: &str) -> std::result::Result<ValuesSpec, E> {
                Ok(ValuesSpec::One(ValueSpec::Text(s.to_string())))
            }
            // Element by element, so that an error keeps its index.
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<ValuesSpec, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element::<ValueSpec>()? {
                    out.push(v);
                }
                Ok(ValuesSpec::List(out))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// Declares the loose body table: every key any kind takes, each optional,
/// so that a parse error keeps its key path and line. Which keys a kind
/// requires or accepts is said once, by the reader of that kind
/// ([`kinds`]); this list is only their union.
macro_rules! loose_body {
    ($(#[doc = $doc:literal] $field:ident: $ty:ty,)*) => {
        /// A body: `kind` and the keys of that kind (MODEL_FORMAT.md, "Bodies").
        /// Keys are all optional here so that parse errors keep their key path;
        /// validation reads the keys of the kind into a typed [`kinds::Body`].
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct BodySpec {
            /// Kind of body.
            pub kind: Option<BodyKind>,
            /// Named points, body frame, m (a plate: two coordinates in its plane).
            #[serde(
                deserialize_with = "unique_keys",
                default,
                skip_serializing_if = "IndexMap::is_empty"
            )]
            pub points: PointsSpec,
            /// NASTRAN: child points and their grids.
            #[serde(
                deserialize_with = "unique_keys",
                default,
                skip_serializing_if = "IndexMap::is_empty"
            )]
            pub child_grids: IndexMap<String, u32>,
            $(
                #[doc = $doc]
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $field: Option<$ty>,
            )*
        }

        impl BodySpec {
            /// The keys given, in declaration order of the body table.
            pub(crate) fn keys_given(&self) -> Vec<&'static str> {
                let mut k = Vec::new();
                $( if self.$field.is_some() { k.push(stringify!($field)); } )*
                if !self.points.is_empty() {
                    k.push("points");
                }
                if !self.child_grids.is_empty() {
                    k.push("child_grids");
                }
                k
            }
        }
    };
}

loose_body! {
    /// Mass, kg.
    mass: ValueSpec,
    /// Inertia at the centre of mass, body frame, kg m^2.
    inertia: Matrix3Spec,
    /// Centre of mass, body frame, m.
    com: Vec<ValueSpec>,
    /// Modal damping ratio: one (flexible, slosh), one or one per kept mode (beam, plate, nastran).
    damping: ValuesSpec,
    /// Flexible: the modes; beam, plate, NASTRAN: the number of modes kept.
    modes: ModesSpec,
    /// Beam, plate: length (plate: along x), m.
    length: ValueSpec,
    /// Beam: cross-section area, m^2.
    section: ValueSpec,
    /// Beam, plate: density, kg/m^3.
    density: ValueSpec,
    /// Beam, plate: Young's modulus, Pa.
    young: ValueSpec,
    /// Beam, plate: Poisson ratio, dimensionless.
    poisson: ValueSpec,
    /// Beam: shear modulus, Pa (instead of `poisson`).
    shear: ValueSpec,
    /// Beam: second moment of area about y, m^4.
    iy: ValueSpec,
    /// Beam: second moment of area about z, m^4.
    iz: ValueSpec,
    /// Beam: St-Venant torsion constant, m^4 (default `iy + iz`).
    torsion_constant: ValueSpec,
    /// Beam: number of elements.
    elements: u32,
    /// Plate: width (along y), m.
    width: ValueSpec,
    /// Plate: thickness, m.
    thickness: ValueSpec,
    /// Plate: Bogner-Fox-Schmit mesh `[nx, ny]` (default: the reference superelement).
    mesh: Vec<u32>,
    /// Plate: the clamped edge (`x0`, `x1`, `y0` or `y1`; mesh only).
    clamped_edge: String,
    /// NASTRAN: `.f06` path relative to the model file.
    f06: String,
    /// NASTRAN: `.bdf` path relative to the model file.
    bdf: String,
    /// NASTRAN: grid of the parent point.
    parent_grid: u32,
    /// NASTRAN: name of the parent point (default `P`).
    parent_point: String,
    /// NASTRAN: model length unit, m (default 1).
    length_scale: ValueSpec,
    /// NASTRAN: model mass unit, kg (default 1).
    mass_scale: ValueSpec,
    /// Beam, plate, NASTRAN: uncertainty of the modal frequencies, % (one, or one per kept mode).
    freq_uncertainty_percent: ValuesSpec,
    /// Wheel: unit spin axis, parent frame (dimensionless).
    axis: Vec<ValueSpec>,
    /// Wheel: azimuth of the axis, rad.
    azimuth: ValueSpec,
    /// Wheel: elevation of the axis, rad.
    elevation: ValueSpec,
    /// Wheel: axial inertia, kg m^2.
    axial_inertia: ValueSpec,
    /// Wheel: radial inertia, kg m^2.
    radial_inertia: ValueSpec,
    /// Wheel: spin rate, rad/s.
    spin: ValueSpec,
    /// Slosh: unit direction, body frame (dimensionless).
    direction: Vec<ValueSpec>,
    /// Slosh: natural frequency, rad/s.
    omega: ValueSpec,
}

impl BodySpec {
    /// The points declared (for a beam, its implicit `P` and `C`; for a
    /// NASTRAN body, its parent point and child grid points).
    pub(crate) fn point_names(&self) -> Vec<&str> {
        let mut out: Vec<&str> = self.points.keys().map(String::as_str).collect();
        match self.kind {
            Some(BodyKind::Beam) => out.extend(["P", "C"]),
            Some(BodyKind::Nastran) => {
                out.push(self.parent_point.as_deref().unwrap_or("P"));
                out.extend(self.child_grids.keys().map(String::as_str));
            }
            _ => {}
        }
        out
    }
}

/// One flexible mode at the parent point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSpec {
    /// Natural frequency of the mode (clamped at the parent point), rad/s.
    pub omega: ValueSpec,
    /// Participation factors at the parent point, body frame (6:
    /// kg^(1/2) for the translations, kg^(1/2) m for the rotations, so
    /// that `l^T l` is a mass matrix).
    pub participation: Vec<ValueSpec>,
    /// Mass-normalised shapes at child points (6 each: kg^(-1/2) for the
    /// translations, kg^(-1/2) m^-1 for the rotations).
    #[serde(
        deserialize_with = "unique_keys",
        default,
        skip_serializing_if = "IndexMap::is_empty"
    )]
    pub shapes: IndexMap<String, Vec<ValueSpec>>,
    /// Per-mode damping ratio, dimensionless (overrides the body's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<ValueSpec>,
}

/// Kind of joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// One rotation about `axis`.
    Revolute,
    /// Rigid attachment.
    Clamped,
}

/// How a body hangs from its parent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Revolute or clamped.
    pub kind: JointKind,
    /// `body.point` where it hangs.
    pub parent: String,
    /// `body.point` of the child at the joint (its parent port).
    pub child: String,
    /// DCM parent -> child frame at angle 0 (identity if absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<Matrix3Spec>,
    /// Revolute: unit axis, parent frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Vec<ValueSpec>>,
    /// Revolute: angle (number, `p`, `-p`, `p + c`, `-p + c`), rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<ValueSpec>,
    /// Drive or hinge: `Cm = Cd - k theta - c thetad`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mechanism: Option<MechanismSpec>,
    /// Revolute: inertia of the joint's output shaft about the axis, on the
    /// child side (kg m^2, not negative; 0 or absent: no shaft). Above 0 the
    /// joint is the revolute joint with shaft inertia, which also drives a
    /// body with no inertia about the axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shaft_inertia: Option<ValueSpec>,
}

/// Joint stiffness (N m/rad) and damping (N m s/rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanismSpec {
    /// Torsional stiffness `k`, N m/rad.
    pub stiffness: ValueSpec,
    /// Torsional damping `c`, N m s/rad.
    pub damping: ValueSpec,
}

/// Diagonal (6) or full (6x6) matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Matrix6Spec {
    /// Six diagonal entries.
    Diagonal(Vec<ValueSpec>),
    /// Rows of a full matrix.
    Full(Vec<Vec<ValueSpec>>),
}

/// Kind of loop closure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClosureKind {
    /// Local spring-damper on some or all of the six components.
    Spring,
    /// Exact kinematic closure.
    Rigid,
}

/// A loop closure between two points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClosureSpec {
    /// Name (for outputs and errors).
    pub name: String,
    /// Spring or rigid.
    pub kind: ClosureKind,
    /// `bodyA.point`
    pub a: String,
    /// `bodyB.point`
    pub b: String,
    /// Spring: stiffness at a's point, a's frame (N/m for the
    /// translations, N m/rad for the rotations).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<Matrix6Spec>,
    /// Spring: damping at a's point, a's frame (N s/m for the
    /// translations, N m s/rad for the rotations).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Matrix6Spec>,
    /// Components (`x y z rx ry rz`, in `a`'s frame): those a rigid closure
    /// constrains (default all), or those a spring acts on (default: those
    /// where its stiffness or damping is nonzero; 2 states each).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dofs: Option<Vec<String>>,
}

/// The base body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// Body name.
    pub body: String,
    /// Point of the body.
    pub point: String,
    /// Free (inverse model at the point) or clamped.
    pub free: bool,
}

/// An input channel group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// Name (channels `NAME(1..6)` for a wrench).
    pub name: String,
    /// External wrench at `body.point` (6: force N, torque N m about the
    /// point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wrench: Option<String>,
    /// Joint torque (1, N m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<String>,
    /// Force at `body.point` on the listed `dofs` (N, and N m for the
    /// rotational components).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<String>,
    /// Components for `force`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dofs: Option<Vec<String>>,
}

/// An output channel group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Name (channels `NAME(1..6)` for 6-vectors).
    pub name: String,
    /// Acceleration twist of `body.point` (6: m/s^2, rad/s^2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel: Option<String>,
    /// Relative angular acceleration of a joint (1, rad/s^2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_accel: Option<String>,
    /// Velocity twist of `body.point` (6: m/s, rad/s; integrators added).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<String>,
    /// Small position and attitude of `body.point` (6: m, rad; double
    /// integrators).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<String>,
    /// Joint rate (1, rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_rate: Option<String>,
    /// Joint angle deviation from its nominal (1, rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_angle: Option<String>,
    /// Wrench of a joint or closure (6: N, N m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wrench: Option<String>,
    /// Displacement of a slosh body's mass along its direction (1, m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slosh: Option<String>,
}

/// A table whose keys are names of one kind: a key given twice is an error
/// (a JSON object would otherwise keep the last one silently; TOML refuses
/// it while parsing).
fn unique_keys<'de, D, V>(d: D) -> std::result::Result<IndexMap<String, V>, D::Error>
where
    D: serde::Deserializer<'de>,
    V: Deserialize<'de>,
{
    struct Visitor<V>(std::marker::PhantomData<V>);
    impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Visitor<V> {
        type Value = IndexMap<String, V>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table of names")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> std::result::Result<Self::Value, A::Error> {
            let mut out = IndexMap::new();
            while let Some(key) = map.next_key::<String>()? {
                if out.contains_key(&key) {
                    return Err(serde::de::Error::custom(format!(
                        "`{}` is defined twice",
                        crate::names::echo(&key, scope::ECHO_LEN)
                    )));
                }
                let value = map.next_value::<V>()?;
                out.insert(key, value);
            }
            Ok(out)
        }
    }
    d.deserialize_map(Visitor(std::marker::PhantomData))
}

/// Spec error with the file and the key path.
fn spec_error(file: &str, key: impl Into<String>, reason: impl Into<String>) -> Error {
    Error::spec(file, key, reason)
}

/// The [`Error::Spec`] of a deserializer's `message` at `key` of `file`.
/// serde reports an unknown or a missing key only in its message (`unknown
/// field `k`, expected ...`, `missing field `k``): that key becomes the
/// error's field, the entry of the table at `key` the error is about.
pub fn serde_error(file: &str, key: impl Into<String>, message: impl Into<String>) -> Error {
    let message = message.into();
    let field = ["unknown field `", "missing field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
        .and_then(|rest| rest.split('`').next())
        .map(str::to_string);
    let e = spec_error(file, key, message);
    match field {
        Some(f) => e.with_field(f),
        None => e,
    }
}

impl ModelSpec {
    /// Parses a TOML model description; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<ModelSpec> {
        let de = toml::Deserializer::new(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let key = key_path(e.path());
            let inner = e.into_inner();
            let place = inner
                .span()
                .map(|s| format!(" (line {})", line_col(text, s.start)))
                .unwrap_or_default();
            let mut error = serde_error(file, key, inner.message());
            if let Error::Spec { reason, .. } = &mut error {
                reason.push_str(&place);
            }
            error.with_source(inner)
        })
    }

    /// Parses a JSON model description (same schema).
    pub fn from_json(text: &str, file: &str) -> Result<ModelSpec> {
        let mut de = serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let key = key_path(e.path());
            let inner = e.into_inner();
            serde_error(file, key, inner.to_string()).with_source(inner)
        })
    }

    /// Reads a model file, TOML or JSON by extension (`.json` is JSON, anything else TOML).
    pub fn load(path: &std::path::Path) -> Result<ModelSpec> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            spec_error(&file, "", format!("cannot read the file: {e}")).with_source(e)
        })?;
        if path
            .extension()
            .is_some_and(|x| x.eq_ignore_ascii_case("json"))
        {
            Self::from_json(&text, &file)
        } else {
            Self::from_toml(&text, &file)
        }
    }
}

/// `L, column C` of a byte offset (1-based).
fn line_col(text: &str, offset: usize) -> String {
    let before = text.get(..offset.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    format!("{line}, column {column}")
}

/// `bodies.sa1.modes[2].omega` from serde's path (`.` for the root).
fn key_path(path: &serde_path_to_error::Path) -> String {
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            serde_path_to_error::Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            serde_path_to_error::Segment::Map { key }
            | serde_path_to_error::Segment::Enum { variant: key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            serde_path_to_error::Segment::Unknown => {}
        }
    }
    if out.is_empty() {
        ".".into()
    } else {
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../../examples/models/sc_two_arrays.toml");

    #[test]
    fn the_model_format_example_parses_and_means_what_it_says() {
        let m = ModelSpec::from_toml(EXAMPLE, "sc_two_arrays.toml").unwrap();
        assert_eq!(m.name, "sc_two_arrays");
        assert_eq!(m.params.keys().collect::<Vec<_>>(), ["theta", "m_hub"]);
        assert!(m.params["theta"].angle);
        assert_eq!(m.params["m_hub"].percent, Some(ValueSpec::Number(20.0)));
        assert_eq!(m.bodies.keys().collect::<Vec<_>>(), ["hub", "sa1", "sa2"]);
        assert_eq!(m.bodies["hub"].point_names(), ["A1", "A2", "B"]);
        let sa1 = &m.bodies["sa1"];
        assert_eq!(sa1.kind, Some(BodyKind::Flexible));
        let Some(ModesSpec::List(modes)) = &sa1.modes else {
            panic!("sa1 modes: {:?}", sa1.modes)
        };
        assert_eq!(modes.len(), 3);
        assert_eq!(modes[1].omega, ValueSpec::Number(19.3));
        assert_eq!(modes[0].participation[3], ValueSpec::Number(4.0));
        assert_eq!(sa1.damping, Some(ValuesSpec::One(ValueSpec::Number(0.003))));
        assert_eq!(sa1.mass, Some(ValueSpec::Number(18.0)));
        assert_eq!(
            sa1.keys_given(),
            ["mass", "inertia", "com", "damping", "modes", "points"]
        );
        let j = &m.joints["sadm2"];
        assert_eq!(j.kind, JointKind::Revolute);
        assert_eq!(j.angle, Some(ValueSpec::Text("theta".into())));
        assert_eq!(
            j.orientation.as_ref().unwrap()[0][0],
            ValueSpec::Number(-1.0)
        );
        assert_eq!(
            m.base,
            BaseSpec {
                body: "hub".into(),
                point: "B".into(),
                free: true
            }
        );
        assert_eq!(
            m.inputs.iter().map(|i| i.name.as_str()).collect::<Vec<_>>(),
            ["W_B", "Cm1", "Cm2"]
        );
        assert_eq!(m.outputs[0].accel.as_deref(), Some("hub.B"));
        // JSON round trip gives the same model.
        let json = serde_json::to_string(&m).unwrap();
        assert_eq!(ModelSpec::from_json(&json, "x.json").unwrap(), m);
    }

    #[test]
    fn parse_errors_name_the_file_and_place() {
        let bad = EXAMPLE.replace("kind = \"rigid\"", "kind = \"rigidd\"");
        let e = ModelSpec::from_toml(&bad, "m.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("m.toml") && e.contains("line") && e.contains("rigidd"),
            "{e}"
        );
        let bad = EXAMPLE.replace("damping = 0.003", "dampin = 0.003");
        let e = ModelSpec::from_toml(&bad, "m.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("dampin") && e.contains("bodies.sa1"), "{e}");
        let bad = EXAMPLE.replace("omega = 19.3", "omega = [19.3]");
        let e = ModelSpec::from_toml(&bad, "m.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("m.toml: bodies.sa1.modes[1].omega: "), "{e}");
        let bad = EXAMPLE.replace("mass = 18", "mass = [1]");
        let e = ModelSpec::from_toml(&bad, "m.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.toml: bodies.sa1.mass: ") && e.contains("a number, or a string"),
            "{e}"
        );
        let e = ModelSpec::from_json(
            r#"{"name": "x", "bodies": {"b": {"kind": "rigid", "mass": true}}}"#,
            "m.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("m.json: bodies.b.mass: "), "{e}");
    }

    #[test]
    fn a_name_given_twice_in_json_is_an_error() {
        let e = ModelSpec::from_json(
            r#"{"name": "x", "bodies": {"b": {"kind": "massless"}, "b": {"kind": "rigid"}}}"#,
            "m.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("m.json: bodies: `b` is defined twice"), "{e}");
        let e = ModelSpec::from_json(
            r#"{"name": "x", "bodies": {"b": {"kind": "massless", "points": {"P": [0, 0, 0], "P": [1, 0, 0]}}}}"#,
            "m.json",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("m.json: bodies.b.points: `P` is defined twice"),
            "{e}"
        );
    }
}
