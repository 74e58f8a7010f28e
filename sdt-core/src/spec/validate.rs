//! Structural validation of a model description: names, the joint tree,
//! the keys each body kind needs, sizes and orientations. Every error gives
//! the file, the key path and the reason.

use indexmap::IndexMap;
use nalgebra::Matrix3;

use super::scope::Scope;
use super::{BodyKind, BodySpec, JointKind, ModelSpec, ModesSpec};
use crate::error::Result;

/// The joint tree of a valid description.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Bodies, parents before children (the base first).
    pub order: Vec<String>,
    /// For each non-base body, the joint it hangs from.
    pub joint_of: IndexMap<String, String>,
}

/// Splits `body.point`.
pub fn split_point(s: &str) -> Option<(&str, &str)> {
    let (b, p) = s.split_once('.')?;
    (!b.is_empty() && !p.is_empty() && !p.contains('.')).then_some((b, p))
}

/// Keys required (all of them) and accepted (besides) by each body kind.
fn keys_of(kind: BodyKind) -> (&'static [&'static str], &'static [&'static str]) {
    match kind {
        BodyKind::Rigid => (&["mass", "inertia", "com", "points"], &[]),
        BodyKind::Massless => (&["points"], &[]),
        BodyKind::Flexible => (
            &["mass", "inertia", "com", "points", "damping", "modes"],
            &[],
        ),
        BodyKind::Beam => (
            &[
                "length", "section", "density", "young", "iy", "iz", "damping",
            ],
            &["poisson", "shear", "elements", "points"],
        ),
        BodyKind::Plate => (
            &[
                "length",
                "width",
                "thickness",
                "density",
                "young",
                "poisson",
                "damping",
                "points",
            ],
            &[],
        ),
        BodyKind::Nastran => (
            &["f06", "bdf", "parent_grid", "modes", "damping"],
            &["child_grids", "freq_uncertainty_percent", "points"],
        ),
        BodyKind::Wheel => (
            &[
                "mass",
                "axial_inertia",
                "radial_inertia",
                "spin",
                "com",
                "points",
            ],
            &["axis", "azimuth", "elevation"],
        ),
        BodyKind::Slosh => (&["direction", "mass", "omega", "damping", "points"], &[]),
    }
}

fn check_body_keys(scope: &Scope, name: &str, body: &BodySpec) -> Result<()> {
    let key = format!("bodies.{name}");
    let Some(kind) = body.kind else {
        return Err(scope.error(
            &key,
            "missing `kind` (rigid, massless, flexible, beam, plate, nastran, wheel or slosh)",
        ));
    };
    let (required, optional) = keys_of(kind);
    let given = body.keys_given();
    for r in required {
        if !given.contains(r) {
            return Err(scope.error(&key, format!("a {} body needs `{r}`", kind.keyword())));
        }
    }
    for g in &given {
        if !required.contains(g) && !optional.contains(g) {
            return Err(scope.error(
                &format!("{key}.{g}"),
                format!("`{g}` does not apply to a {} body", kind.keyword()),
            ));
        }
    }
    match (kind, &body.modes) {
        (BodyKind::Flexible, Some(ModesSpec::Count(_))) => {
            return Err(scope.error(
                &format!("{key}.modes"),
                "a flexible body needs a list of modes",
            ))
        }
        (BodyKind::Nastran, Some(ModesSpec::List(_))) => {
            return Err(scope.error(
                &format!("{key}.modes"),
                "a nastran body takes the number of modes to keep",
            ))
        }
        _ => {}
    }
    if kind == BodyKind::Beam && body.poisson.is_some() == body.shear.is_some() {
        return Err(scope.error(&key, "a beam needs exactly one of `poisson` and `shear`"));
    }
    if kind == BodyKind::Wheel
        && body.axis.is_some() == (body.azimuth.is_some() || body.elevation.is_some())
    {
        return Err(scope.error(
            &key,
            "a wheel needs `axis` or both `azimuth` and `elevation`",
        ));
    }
    if kind == BodyKind::Wheel
        && body.axis.is_none()
        && (body.azimuth.is_none() || body.elevation.is_none())
    {
        return Err(scope.error(&key, "a wheel needs both `azimuth` and `elevation`"));
    }
    macro_rules! scalars {
        ($($f:ident),*) => {$(
            if let Some(v) = &body.$f {
                scope.value(v, &format!("{key}.{}", stringify!($f)))?;
            }
        )*};
    }
    scalars!(
        mass,
        damping,
        length,
        section,
        density,
        young,
        poisson,
        shear,
        iy,
        iz,
        width,
        thickness,
        freq_uncertainty_percent,
        azimuth,
        elevation,
        axial_inertia,
        radial_inertia,
        spin,
        omega
    );
    for (field, v) in [("axis", &body.axis), ("direction", &body.direction)] {
        if let Some(v) = v {
            scope.numbers(v, 3, &format!("{key}.{field}"))?;
        }
    }
    for (p, v) in &body.points {
        scope.values(v, 3, &format!("{key}.points.{p}"))?;
    }
    if let Some(c) = &body.com {
        scope.values(c, 3, &format!("{key}.com"))?;
    }
    if let Some(j) = &body.inertia {
        check_rows(scope, j, 3, &format!("{key}.inertia"))?;
    }
    if let Some(ModesSpec::List(modes)) = &body.modes {
        for (i, m) in modes.iter().enumerate() {
            let mk = format!("{key}.modes[{i}]");
            scope.value(&m.omega, &format!("{mk}.omega"))?;
            if let Some(d) = &m.damping {
                scope.value(d, &format!("{mk}.damping"))?;
            }
            scope.values(&m.participation, 6, &format!("{mk}.participation"))?;
            for (point, shape) in &m.shapes {
                if !body.points.contains_key(point) {
                    return Err(scope.error(
                        &format!("{mk}.shapes.{point}"),
                        format!("`{point}` is not a point of `{name}`"),
                    ));
                }
                scope.values(shape, 6, &format!("{mk}.shapes.{point}"))?;
            }
        }
    }
    Ok(())
}

fn check_rows(scope: &Scope, m: &[Vec<super::ValueSpec>], n: usize, key: &str) -> Result<()> {
    if m.len() != n {
        return Err(scope.error(key, format!("expected {n} rows, got {}", m.len())));
    }
    for (i, row) in m.iter().enumerate() {
        scope.values(row, n, &format!("{key}[{i}]"))?;
    }
    Ok(())
}

/// A constant rotation matrix (orthonormal, determinant +1, to 1e-9).
pub fn rotation_matrix(
    scope: &Scope,
    m: &[Vec<super::ValueSpec>],
    key: &str,
) -> Result<Matrix3<f64>> {
    if m.len() != 3 {
        return Err(scope.error(key, format!("expected 3 rows, got {}", m.len())));
    }
    let mut r = Matrix3::zeros();
    for (i, row) in m.iter().enumerate() {
        let row = scope.numbers(row, 3, &format!("{key}[{i}]"))?;
        for j in 0..3 {
            r[(i, j)] = row[j];
        }
    }
    let err = (r.transpose() * r - Matrix3::identity()).norm();
    if err > 1e-9 {
        return Err(scope.error(key, format!("not orthonormal (|R^T R - I| = {err:.3e})")));
    }
    let det = r.determinant();
    if (det - 1.0).abs() > 1e-9 {
        return Err(scope.error(
            key,
            format!("determinant {det}, not +1 (a reflection is not a rotation)"),
        ));
    }
    Ok(r)
}

/// Checks names, the tree, body keys and sizes; returns the tree.
pub fn check(spec: &ModelSpec, scope: &Scope) -> Result<Topology> {
    if !spec
        .name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic())
        || !spec
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_')
    {
        return Err(scope.error(
            "name",
            format!(
                "`{}` is not an identifier (it names generated types and C symbols)",
                spec.name
            ),
        ));
    }
    if spec.bodies.is_empty() {
        return Err(scope.error("bodies", "the model has no body"));
    }
    for (name, body) in &spec.bodies {
        check_body_keys(scope, name, body)?;
    }
    let point = |s: &str, key: &str| -> Result<(String, String)> {
        let (b, p) =
            split_point(s).ok_or_else(|| scope.error(key, format!("`{s}` is not `body.point`")))?;
        let body = spec.bodies.get(b).ok_or_else(|| {
            scope.error(
                key,
                format!(
                    "unknown body `{b}` (bodies: {})",
                    spec.bodies.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            )
        })?;
        if !body.point_names().contains(&p) {
            return Err(scope.error(
                key,
                format!(
                    "`{b}` has no point `{p}` (points: {})",
                    body.point_names().join(", ")
                ),
            ));
        }
        Ok((b.to_string(), p.to_string()))
    };
    let base = &spec.base;
    point(&format!("{}.{}", base.body, base.point), "base")?;

    let mut joint_of: IndexMap<String, String> = IndexMap::new();
    let mut parent_of: IndexMap<String, String> = IndexMap::new();
    for (jname, j) in &spec.joints {
        let key = format!("joints.{jname}");
        let (pb, _) = point(&j.parent, &format!("{key}.parent"))?;
        let (cb, _) = point(&j.child, &format!("{key}.child"))?;
        if pb == cb {
            return Err(scope.error(&key, format!("joins `{pb}` to itself")));
        }
        if cb == base.body {
            return Err(scope.error(
                &format!("{key}.child"),
                format!("`{cb}` is the base: it hangs from no joint (use a closure to attach it)"),
            ));
        }
        if let Some(other) = joint_of.get(&cb) {
            return Err(scope.error(&format!("{key}.child"), format!("`{cb}` already hangs from joint `{other}`: a body has exactly one joint (use a closure for a loop)")));
        }
        match j.kind {
            JointKind::Revolute => {
                let axis = j
                    .axis
                    .as_ref()
                    .ok_or_else(|| scope.error(&key, "a revolute joint needs `axis`"))?;
                scope.numbers(axis, 3, &format!("{key}.axis"))?;
                if let Some(a) = &j.angle {
                    scope.angle(a, &format!("{key}.angle"))?;
                }
                if let Some(m) = &j.mechanism {
                    scope.value(&m.stiffness, &format!("{key}.mechanism.stiffness"))?;
                    scope.value(&m.damping, &format!("{key}.mechanism.damping"))?;
                }
            }
            JointKind::Clamped => {
                for (k, given) in [
                    ("axis", j.axis.is_some()),
                    ("angle", j.angle.is_some()),
                    ("mechanism", j.mechanism.is_some()),
                ] {
                    if given {
                        return Err(scope.error(
                            &format!("{key}.{k}"),
                            format!("a clamped joint has no `{k}`"),
                        ));
                    }
                }
            }
        }
        if let Some(o) = &j.orientation {
            rotation_matrix(scope, o, &format!("{key}.orientation"))?;
        }
        joint_of.insert(cb.clone(), jname.clone());
        parent_of.insert(cb, pb);
    }
    for name in spec.bodies.keys() {
        if *name != base.body && !joint_of.contains_key(name) {
            return Err(scope.error(
                &format!("bodies.{name}"),
                format!(
                    "`{name}` hangs from no joint (every body but the base `{}` has exactly one)",
                    base.body
                ),
            ));
        }
    }
    // Walk up from every body: reaching the base in at most n steps, or a cycle.
    for start in spec.bodies.keys() {
        let mut chain = vec![start.clone()];
        let mut b = start;
        while *b != base.body {
            b = &parent_of[b];
            if let Some(k) = chain.iter().position(|x| x == b) {
                let joints: Vec<&str> = chain[k..].iter().map(|x| joint_of[x].as_str()).collect();
                return Err(scope.error(
                    "joints",
                    format!(
                        "joints {} form a cycle (a loop needs a closure, not a joint)",
                        joints.join(", ")
                    ),
                ));
            }
            chain.push(b.clone());
        }
    }
    // Parents first: repeatedly take bodies whose parent is placed.
    let mut order = vec![base.body.clone()];
    while order.len() < spec.bodies.len() {
        for name in spec.bodies.keys() {
            if !order.contains(name) && parent_of.get(name).is_some_and(|p| order.contains(p)) {
                order.push(name.clone());
            }
        }
    }

    for (i, c) in spec.closures.iter().enumerate() {
        let key = format!("closures[{i}]");
        point(&c.a, &format!("{key}.a"))?;
        point(&c.b, &format!("{key}.b"))?;
        if let Some(d) = &c.dofs {
            for (k, dof) in d.iter().enumerate() {
                if !["x", "y", "z", "rx", "ry", "rz"].contains(&dof.as_str()) {
                    return Err(scope.error(
                        &format!("{key}.dofs[{k}]"),
                        format!("`{dof}` is not one of x, y, z, rx, ry, rz"),
                    ));
                }
            }
        }
    }
    let joint = |name: &str, key: &str, revolute: bool| -> Result<()> {
        match spec.joints.get(name) {
            None => Err(scope.error(key, format!("unknown joint `{name}`"))),
            Some(j) if revolute && j.kind != JointKind::Revolute => {
                Err(scope.error(key, format!("joint `{name}` is not revolute")))
            }
            Some(_) => Ok(()),
        }
    };
    let mut names: Vec<&str> = Vec::new();
    for (i, inp) in spec.inputs.iter().enumerate() {
        let key = format!("inputs[{i}]");
        if names.contains(&inp.name.as_str()) {
            return Err(scope.error(
                &format!("{key}.name"),
                format!("input `{}` is defined twice", inp.name),
            ));
        }
        names.push(&inp.name);
        match (&inp.wrench, &inp.torque, &inp.force) {
            (Some(p), None, None) => point(p, &format!("{key}.wrench")).map(|_| ())?,
            (None, Some(j), None) => joint(j, &format!("{key}.torque"), true)?,
            (None, None, Some(p)) => {
                point(p, &format!("{key}.force"))?;
                if inp.dofs.as_ref().is_none_or(Vec::is_empty) {
                    return Err(scope.error(&key, "a `force` input needs `dofs`"));
                }
            }
            _ => return Err(scope.error(&key, "give exactly one of `wrench`, `torque`, `force`")),
        }
    }
    let mut names: Vec<&str> = Vec::new();
    for (i, out) in spec.outputs.iter().enumerate() {
        let key = format!("outputs[{i}]");
        if names.contains(&out.name.as_str()) {
            return Err(scope.error(
                &format!("{key}.name"),
                format!("output `{}` is defined twice", out.name),
            ));
        }
        names.push(&out.name);
        let given: Vec<(&str, &String)> = [
            ("accel", &out.accel),
            ("rate", &out.rate),
            ("attitude", &out.attitude),
            ("joint_accel", &out.joint_accel),
            ("joint_rate", &out.joint_rate),
            ("joint_angle", &out.joint_angle),
            ("wrench", &out.wrench),
            ("slosh", &out.slosh),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.as_ref().map(|v| (k, v)))
        .collect();
        let [(kind, target)] = given.as_slice() else {
            return Err(scope.error(&key, "give exactly one of accel, rate, attitude, joint_accel, joint_rate, joint_angle, wrench, slosh"));
        };
        let k = format!("{key}.{kind}");
        match *kind {
            "accel" | "rate" | "attitude" => point(target, &k).map(|_| ())?,
            "wrench" => {
                if !spec.joints.contains_key(target.as_str())
                    && !spec.closures.iter().any(|c| c.name == **target)
                {
                    return Err(scope.error(&k, format!("unknown joint or closure `{target}`")));
                }
            }
            "slosh" => check_slosh_output(spec, scope, target, &k)?,
            _ => joint(target, &k, true)?,
        }
    }
    Ok(Topology { order, joint_of })
}

/// A `slosh` output names a body of kind `slosh`.
fn check_slosh_output(spec: &ModelSpec, scope: &Scope, body: &str, key: &str) -> Result<()> {
    match spec.bodies.get(body) {
        None => Err(scope.error(key, format!("unknown body `{body}`"))),
        Some(b) if b.kind != Some(BodyKind::Slosh) => Err(scope.error(
            key,
            format!("`{body}` is not a slosh body (its displacement is the output)"),
        )),
        Some(_) => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../../examples/models/sc_two_arrays.toml");

    fn check_text(text: &str) -> Result<Topology> {
        let spec = ModelSpec::from_toml(text, "m.toml")?;
        let scope = Scope::new(&spec, "m.toml")?;
        check(&spec, &scope)
    }

    #[test]
    fn the_example_is_a_tree_rooted_at_the_hub() {
        let t = check_text(EXAMPLE).unwrap();
        assert_eq!(t.order, ["hub", "sa1", "sa2"]);
        assert_eq!(t.joint_of["sa2"], "sadm2");
    }

    #[test]
    fn structural_errors_name_the_key() {
        let cases = [
            (EXAMPLE.replace("parent = \"hub.A2\"", "parent = \"hub.A9\""), "joints.sadm2.parent", "no point `A9`"),
            (EXAMPLE.replace("child = \"sa2.P\"", "child = \"sa1.P\""), "joints.sadm2.child", "already hangs"),
            (EXAMPLE.replace("axis = [0, -1, 0]", "axis = [0, -1]"), "joints.sadm2.axis", "expected 3 values"),
            (EXAMPLE.replace("orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]", "orientation = [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]"), "joints.sadm2.orientation", "determinant"),
            (EXAMPLE.replace("orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]", "orientation = [[-1, 0.1, 0], [0, -1, 0], [0, 0, 1]]"), "joints.sadm2.orientation", "orthonormal"),
            (EXAMPLE.replace("angle = \"theta\"\nmechanism = { stiffness = 1000, damping = 50 }\n\n[base]", "angle = \"2 * theta\"\nmechanism = { stiffness = 1000, damping = 50 }\n\n[base]"), "joints.sadm2.angle", "an angle must be"),
            (EXAMPLE.replace("body = \"hub\"", "body = \"hubb\""), "base", "unknown body"),
            (EXAMPLE.replace("torque = \"sadm2\"", "torque = \"sadm3\""), "inputs[2].torque", "unknown joint"),
            (EXAMPLE.replace("mass = \"m_hub\"", "mass = \"m_hubb\""), "bodies.hub.mass", "unknown name"),
            (EXAMPLE.replacen("modes = [", "modez = [", 1), "bodies.sa1.modez", "unknown field `modez`"),
            (EXAMPLE.replace("name = \"W_B\"\nwrench = \"hub.B\"", "name = \"W_B\"\nwrench = \"hub.B\"\ntorque = \"sadm1\""), "inputs[0]", "exactly one"),
        ];
        for (text, key, reason) in cases {
            assert_ne!(
                text, EXAMPLE,
                "the case for {key} does not change the example"
            );
            let e = check_text(&text)
                .err()
                .unwrap_or_else(|| panic!("{key}: no error"))
                .to_string();
            assert!(
                e.starts_with(&format!("m.toml: {key}: ")) && e.contains(reason),
                "expected {key} / {reason}, got {e}"
            );
        }
    }

    #[test]
    fn a_cycle_and_a_missing_joint_are_errors() {
        let extra = "\n[bodies.x]\nkind = \"massless\"\npoints = { A = [0, 0, 0], B = [1, 0, 0] }\n[bodies.y]\nkind = \"massless\"\npoints = { A = [0, 0, 0], B = [1, 0, 0] }\n";
        let with = |joints: &str| format!("{EXAMPLE}{extra}{joints}");
        let cycle = with("[joints.jx]\nkind = \"clamped\"\nparent = \"y.B\"\nchild = \"x.A\"\n[joints.jy]\nkind = \"clamped\"\nparent = \"x.B\"\nchild = \"y.A\"\n");
        let e = check_text(&cycle).unwrap_err().to_string();
        assert!(
            e.contains("joints") && e.contains("cycle") && e.contains("jx") && e.contains("jy"),
            "{e}"
        );
        let orphan = with("[joints.jx]\nkind = \"clamped\"\nparent = \"hub.B\"\nchild = \"x.A\"\n");
        let e = check_text(&orphan).unwrap_err().to_string();
        assert!(
            e.contains("bodies.y") && e.contains("hangs from no joint"),
            "{e}"
        );
    }
}
