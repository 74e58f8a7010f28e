//! Validation of a model description: names (MODEL_FORMAT.md, "Names"),
//! the joint tree, the keys each body kind needs, sizes, numeric fields,
//! orientations, and the admissibility of the body data over the parameter
//! box ([`super::admissible`]). Every error found is reported, each with
//! the file, the key path and the reason; warnings (a matrix
//! re-orthonormalised, a box corner that breaks the triangle inequality)
//! go with the result.

use indexmap::IndexMap;
use nalgebra::{Matrix3, Vector3};

use super::kinds::Body;
use super::scope::{Scope, ECHO_LEN};
use super::{BodyKind, BodySpec, JointKind, Matrix6Spec, ModelSpec, ValueSpec};
use crate::blocks::UnitAxis;
use crate::codegen::identifiers::{self, grammar_problem, Problem};
use crate::error::{Error, Result};
use crate::names::{did_you_mean, echo};

/// The joint tree of a valid description, and the warnings of validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Bodies, parents before children (the base first).
    pub order: Vec<String>,
    /// For each non-base body, the joint it hangs from.
    pub joint_of: IndexMap<String, String>,
    /// The typed bodies, in declaration order.
    pub bodies: IndexMap<String, Body>,
    /// Remarks that do not stop the model (key path first).
    pub warnings: Vec<String>,
}

/// Splits `body.point`.
pub(crate) fn split_point(s: &str) -> Option<(&str, &str)> {
    let (b, p) = s.split_once('.')?;
    (!b.is_empty() && !p.is_empty() && !p.contains('.')).then_some((b, p))
}

/// Errors and warnings found so far.
#[derive(Debug, Default)]
pub(crate) struct Findings {
    pub errors: Vec<Error>,
    pub warnings: Vec<String>,
}

impl Findings {
    /// The value, or `None` with the error kept.
    pub fn ok<T>(&mut self, r: Result<T>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                self.push(e);
                None
            }
        }
    }

    /// Keeps an error, unless it only follows from another one (the use of
    /// a constant or parameter whose definition is in error).
    pub fn push(&mut self, e: Error) {
        for e in e.each() {
            if !super::scope::is_consequence(e) {
                self.errors.push(e.clone());
            }
        }
    }
}

/// Reads the constants and parameters and validates the description:
/// every error found (one [`Error`], [`Error::Many`] when there are
/// several), or the scope and the tree with the warnings.
pub fn validate(spec: &ModelSpec, file: &str) -> Result<(Scope, Topology)> {
    let (scope, errors) = Scope::build(spec, file);
    let mut f = Findings::default();
    for e in errors {
        f.push(e);
    }
    let mut bodies = IndexMap::new();
    let tree = structure(spec, &scope, &mut f, &mut bodies);
    super::admissible::check_box(spec, &scope, &bodies, &mut f);
    finish(f, tree, bodies).map(|t| (scope, t))
}

/// Validates the description with the constants and parameters of
/// `scope` (see [`validate`]).
pub fn check(spec: &ModelSpec, scope: &Scope) -> Result<Topology> {
    let mut f = Findings::default();
    let mut bodies = IndexMap::new();
    let tree = structure(spec, scope, &mut f, &mut bodies);
    super::admissible::check_box(spec, scope, &bodies, &mut f);
    finish(f, tree, bodies)
}

type Tree = (Vec<String>, IndexMap<String, String>);

fn finish(f: Findings, tree: Option<Tree>, bodies: IndexMap<String, Body>) -> Result<Topology> {
    if let Some(e) = Error::collect(f.errors) {
        return Err(e);
    }
    let (order, joint_of) = tree.ok_or_else(|| Error::Numerical {
        context: "validation".into(),
        reason: "internal: no tree and no error".into(),
    })?;
    Ok(Topology {
        order,
        joint_of,
        bodies,
        warnings: f.warnings,
    })
}

/// A name of the description at `key`: the grammar, and for the model name
/// (`code`), no keyword of the generated languages ([`identifiers`]).
fn check_name(scope: &Scope, f: &mut Findings, name: &str, key: &str, code: bool) {
    match identifiers::problem(name) {
        Some(Problem::Grammar(reason)) => f.push(scope.error(key, reason)),
        Some(Problem::Keyword(lang)) if code => f.push(scope.error(
            key,
            format!(
                "`{name}` is a {lang} keyword: the model name names generated types and C symbols"
            ),
        )),
        _ => {}
    }
}

/// Names of the body and its points, then its keys, read into the typed
/// body (kept in `bodies` when it has no error).
fn check_body(
    scope: &Scope,
    f: &mut Findings,
    name: &str,
    body: &BodySpec,
    bodies: &mut IndexMap<String, Body>,
) {
    let key = format!("bodies.{name}");
    check_name(scope, f, name, &key, false);
    for p in body.points.keys() {
        check_name(scope, f, p, &format!("{key}.points.{p}"), false);
    }
    for p in body.child_grids.keys() {
        check_name(scope, f, p, &format!("{key}.child_grids.{p}"), false);
    }
    if let Some(p) = &body.parent_point {
        check_name(scope, f, p, &format!("{key}.parent_point"), false);
    }
    let mut errors = Vec::new();
    let typed = super::kinds::read(scope, name, body, &mut errors, &mut f.warnings);
    for e in errors {
        f.push(e);
    }
    if let Some(typed) = typed {
        bodies.insert(name.to_string(), typed);
    }
}

/// The names `w_<body>_<j>` of the frequency parameters of the bodies with
/// `freq_uncertainty_percent` are theirs: a declared parameter may not take one.
fn frequency_parameter_names(spec: &ModelSpec, scope: &Scope, f: &mut Findings) {
    for (body, b) in &spec.bodies {
        if b.freq_uncertainty_percent.is_none() {
            continue;
        }
        for p in spec.params.keys() {
            if super::kinds::is_frequency_parameter_of(p, body) {
                f.push(scope.error(
                    &format!("params.{p}"),
                    format!("`{p}` is the name of a frequency parameter of `{body}` (its freq_uncertainty_percent makes it): choose another name"),
                ));
            }
        }
    }
}

/// A constant unit axis at `key` (normalised later, with a warning, when
/// within [`UnitAxis::NORMALISE_TOL`] of unit norm).
fn unit_axis(scope: &Scope, f: &mut Findings, v: &[ValueSpec], key: &str) {
    if let Some(x) = f.ok(scope.numbers(v, 3, key)) {
        if let Err(e) = UnitAxis::new(Vector3::new(x[0], x[1], x[2]), key) {
            let reason = match e {
                Error::Numerical { reason, .. } => reason,
                other => other.to_string(),
            };
            f.push(scope.error(key, reason));
        }
    }
}

fn rows(scope: &Scope, f: &mut Findings, m: &[Vec<ValueSpec>], n: usize, key: &str) {
    if m.len() != n {
        f.push(scope.error(key, format!("expected {n} rows, got {}", m.len())));
        return;
    }
    for (i, row) in m.iter().enumerate() {
        f.ok(scope.quantities(row, n, &format!("{key}[{i}]")));
    }
}

/// Tolerance on `|R^T R - I|` (Frobenius) within which a constant rotation
/// is re-orthonormalised: matrices written to 8 digits (0.70710678) are
/// off by about 5e-9.
pub const ORTHONORMAL_TOL: f64 = 1e-6;

/// A constant rotation matrix (the nearest rotation to what is written
/// when that is within [`ORTHONORMAL_TOL`]); see [`rotation_matrix_checked`].
pub(crate) fn rotation_matrix(
    scope: &Scope,
    m: &[Vec<ValueSpec>],
    key: &str,
) -> Result<Matrix3<f64>> {
    rotation_matrix_checked(scope, m, key).map(|(r, _)| r)
}

/// A constant rotation matrix at `key`: orthonormal within
/// [`ORTHONORMAL_TOL`] with determinant +1; it is replaced by its polar
/// factor (the nearest orthonormal matrix), with a warning when it was
/// more than 1e-12 off.
pub fn rotation_matrix_checked(
    scope: &Scope,
    m: &[Vec<ValueSpec>],
    key: &str,
) -> Result<(Matrix3<f64>, Option<String>)> {
    if m.len() != 3 {
        return Err(scope.error(key, format!("expected 3 rows, got {}", m.len())));
    }
    let mut r = Matrix3::zeros();
    let mut errors = Vec::new();
    for (i, row) in m.iter().enumerate() {
        match scope.numbers(row, 3, &format!("{key}[{i}]")) {
            Ok(row) => {
                for j in 0..3 {
                    r[(i, j)] = row[j];
                }
            }
            Err(e) => errors.push(e),
        }
    }
    if let Some(e) = Error::collect(errors) {
        return Err(e);
    }
    let err = (r.transpose() * r - Matrix3::identity()).norm();
    if err.is_nan() || err > ORTHONORMAL_TOL {
        return Err(scope.error(
            key,
            format!("not orthonormal (|R^T R - I| = {err:.3e}, more than {ORTHONORMAL_TOL:e})"),
        ));
    }
    let det = r.determinant();
    if det < 0.0 {
        return Err(scope.error(
            key,
            format!("determinant {det}, not +1 (a reflection is not a rotation)"),
        ));
    }
    let q = polar_factor(&r);
    let warning = (err > 1e-12)
        .then(|| format!("{key}: |R^T R - I| = {err:.3e}; re-orthonormalised (nearest rotation)"));
    Ok((q, warning))
}

/// The orthonormal polar factor `Q` of `R = Q S` for `R` near a rotation:
/// Newton's iteration `Q <- (Q + Q^-T) / 2`, quadratic from the start
/// (`|R^T R - I| <= 1e-6` gives machine precision in 3 steps; 8 is the bound).
fn polar_factor(r: &Matrix3<f64>) -> Matrix3<f64> {
    let mut q = *r;
    for _ in 0..8 {
        let Some(inv) = q.try_inverse() else { break };
        let next = 0.5 * (q + inv.transpose());
        let step = (next - q).norm();
        q = next;
        if step <= 1e-16 {
            break;
        }
    }
    q
}

/// Resolves `body.point` at `key` (with suggestions for misspelled names).
fn resolve<'a>(
    spec: &'a ModelSpec,
    scope: &Scope,
    s: &'a str,
    key: &str,
) -> Result<(&'a str, &'a str)> {
    let (b, p) = split_point(s).ok_or_else(|| {
        scope
            .error(key, format!("`{}` is not `body.point`", echo(s, ECHO_LEN)))
            .with_name(s)
    })?;
    let Some(body) = spec.bodies.get(b) else {
        let hint = did_you_mean(b, spec.bodies.keys().map(String::as_str));
        let list = if hint.is_empty() {
            format!(
                " (bodies: {})",
                spec.bodies.keys().cloned().collect::<Vec<_>>().join(", ")
            )
        } else {
            hint
        };
        return Err(scope
            .error(key, format!("unknown body `{}`{list}", echo(b, ECHO_LEN)))
            .with_name(b));
    };
    let points = body.point_names();
    if !points.contains(&p) {
        let hint = did_you_mean(p, points.iter().copied());
        let list = if hint.is_empty() {
            format!(" (points: {})", points.join(", "))
        } else {
            hint
        };
        return Err(scope
            .error(
                key,
                format!("`{b}` has no point `{}`{list}", echo(p, ECHO_LEN)),
            )
            .with_name(p));
    }
    Ok((b, p))
}

/// Everything but the admissibility over the box; the tree when it is sound.
fn structure(
    spec: &ModelSpec,
    scope: &Scope,
    f: &mut Findings,
    bodies: &mut IndexMap<String, Body>,
) -> Option<Tree> {
    check_name(scope, f, &spec.name, "name", true);
    if spec.bodies.is_empty() {
        f.push(scope.error("bodies", "the model has no body"));
        return None;
    }
    for (name, body) in &spec.bodies {
        check_body(scope, f, name, body, bodies);
    }
    frequency_parameter_names(spec, scope, f);
    let base = &spec.base;
    let base_ok = f
        .ok(resolve(
            spec,
            scope,
            &format!("{}.{}", base.body, base.point),
            "base",
        ))
        .is_some();
    let tree = joints(spec, scope, f, base_ok);
    closures(spec, scope, f);
    inputs(spec, scope, f);
    outputs(spec, scope, f);
    tree
}

fn joints(spec: &ModelSpec, scope: &Scope, f: &mut Findings, base_ok: bool) -> Option<Tree> {
    let base = &spec.base.body;
    let mut joint_of: IndexMap<String, String> = IndexMap::new();
    let mut parent_of: IndexMap<String, String> = IndexMap::new();
    let mut sound = base_ok;
    for (jname, j) in &spec.joints {
        let key = format!("joints.{jname}");
        check_name(scope, f, jname, &key, false);
        let parent = f.ok(resolve(spec, scope, &j.parent, &format!("{key}.parent")));
        let child = f.ok(resolve(spec, scope, &j.child, &format!("{key}.child")));
        match j.kind {
            JointKind::Revolute => {
                match &j.axis {
                    Some(axis) => unit_axis(scope, f, axis, &format!("{key}.axis")),
                    None => f.push(scope.error(&key, "a revolute joint needs `axis`")),
                }
                if let Some(a) = &j.angle {
                    f.ok(scope.angle(a, &format!("{key}.angle")));
                }
                if let Some(m) = &j.mechanism {
                    f.ok(scope.quantity(&m.stiffness, &format!("{key}.mechanism.stiffness")));
                    f.ok(scope.quantity(&m.damping, &format!("{key}.mechanism.damping")));
                }
            }
            JointKind::Clamped => {
                for (k, given) in [
                    ("axis", j.axis.is_some()),
                    ("angle", j.angle.is_some()),
                    ("mechanism", j.mechanism.is_some()),
                ] {
                    if given {
                        f.push(scope.error(
                            &format!("{key}.{k}"),
                            format!("a clamped joint has no `{k}`"),
                        ));
                    }
                }
            }
        }
        if let Some(o) = &j.orientation {
            if let Some((_, w)) = f.ok(rotation_matrix_checked(
                scope,
                o,
                &format!("{key}.orientation"),
            )) {
                f.warnings.extend(w);
            }
        }
        let (Some((pb, _)), Some((cb, _))) = (parent, child) else {
            sound = false;
            continue;
        };
        if pb == cb {
            f.push(scope.error(&key, format!("joins `{pb}` to itself")));
            sound = false;
        } else if cb == base {
            f.push(scope.error(
                &format!("{key}.child"),
                format!("`{cb}` is the base: it hangs from no joint (use a closure to attach it)"),
            ).with_name(cb));
            sound = false;
        } else if let Some(other) = joint_of.get(cb) {
            f.push(scope.error(&format!("{key}.child"), format!("`{cb}` already hangs from joint `{other}`: a body has exactly one joint (use a closure for a loop)")).with_name(cb));
            sound = false;
        } else {
            joint_of.insert(cb.to_string(), jname.clone());
            parent_of.insert(cb.to_string(), pb.to_string());
        }
    }
    if !sound {
        // A joint in error: which bodies hang from what is not known.
        return None;
    }
    let mut orphans = false;
    for name in spec.bodies.keys() {
        if name != base && !joint_of.contains_key(name) {
            f.push(scope.error(
                &format!("bodies.{name}"),
                format!(
                    "`{name}` hangs from no joint (every body but the base `{base}` has exactly one)"
                ),
            ));
            orphans = true;
        }
    }
    if orphans {
        return None;
    }
    // Walk up from every body: reaching the base, or a cycle.
    for start in spec.bodies.keys() {
        let mut chain = vec![start.clone()];
        let mut b = start;
        while b != base {
            b = &parent_of[b];
            if let Some(k) = chain.iter().position(|x| x == b) {
                let joints: Vec<&str> = chain[k..].iter().map(|x| joint_of[x].as_str()).collect();
                f.push(scope.error(
                    "joints",
                    format!(
                        "joints {} form a cycle (a loop needs a closure, not a joint)",
                        joints.join(", ")
                    ),
                ));
                return None;
            }
            chain.push(b.clone());
        }
    }
    // Parents first: repeatedly take bodies whose parent is placed.
    let mut order = vec![base.clone()];
    while order.len() < spec.bodies.len() {
        for name in spec.bodies.keys() {
            if !order.contains(name) && parent_of.get(name).is_some_and(|p| order.contains(p)) {
                order.push(name.clone());
            }
        }
    }
    Some((order, joint_of))
}

const DOFS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

fn dofs(scope: &Scope, f: &mut Findings, d: &[String], key: &str) {
    for (k, dof) in d.iter().enumerate() {
        if !DOFS.contains(&dof.as_str()) {
            f.push(scope.error(
                &format!("{key}[{k}]"),
                format!(
                    "`{}` is not one of x, y, z, rx, ry, rz{}",
                    echo(dof, ECHO_LEN),
                    did_you_mean(dof, DOFS)
                ),
            ));
        } else if d[..k].contains(dof) {
            f.push(
                scope
                    .error(&format!("{key}[{k}]"), format!("`{dof}` is listed twice"))
                    .with_name(dof.as_str()),
            );
        }
    }
}

fn matrix6(scope: &Scope, f: &mut Findings, m: &Matrix6Spec, key: &str) {
    match m {
        Matrix6Spec::Diagonal(d) => {
            f.ok(scope.quantities(d, 6, key));
        }
        Matrix6Spec::Full(r) => rows(scope, f, r, 6, key),
    }
}

fn closures(spec: &ModelSpec, scope: &Scope, f: &mut Findings) {
    for (i, c) in spec.closures.iter().enumerate() {
        let key = format!("closures[{i}]");
        check_name(scope, f, &c.name, &format!("{key}.name"), false);
        if spec.closures[..i].iter().any(|o| o.name == c.name) {
            f.push(scope.error(
                &format!("{key}.name"),
                format!("closure `{}` is defined twice", echo(&c.name, ECHO_LEN)),
            ));
        }
        f.ok(resolve(spec, scope, &c.a, &format!("{key}.a")));
        f.ok(resolve(spec, scope, &c.b, &format!("{key}.b")));
        if let Some(d) = &c.dofs {
            dofs(scope, f, d, &format!("{key}.dofs"));
        }
        for (field, m) in [("stiffness", &c.stiffness), ("damping", &c.damping)] {
            if let Some(m) = m {
                matrix6(scope, f, m, &format!("{key}.{field}"));
            }
        }
    }
}

/// A revolute joint named at `key`.
fn revolute(spec: &ModelSpec, scope: &Scope, f: &mut Findings, name: &str, key: &str) {
    match spec.joints.get(name) {
        None => f.push(
            scope
                .error(
                    key,
                    format!(
                        "unknown joint `{}`{}",
                        echo(name, ECHO_LEN),
                        did_you_mean(name, spec.joints.keys().map(String::as_str))
                    ),
                )
                .with_name(name),
        ),
        Some(j) if j.kind != JointKind::Revolute => f.push(
            scope
                .error(key, format!("joint `{name}` is not revolute"))
                .with_name(name),
        ),
        Some(_) => {}
    }
}

/// The name of a channel group at `key`: the grammar, once on its side,
/// and not the name of a channel of another group (`W_B(1)` beside `W_B`).
fn channel_name(
    scope: &Scope,
    f: &mut Findings,
    side: &str,
    names: &[(&str, Vec<String>)],
    i: usize,
    key: &str,
) {
    let name = names[i].0;
    if let Some(mut reason) = grammar_problem(name) {
        let other = names
            .iter()
            .enumerate()
            .find(|(k, (_, ch))| *k != i && ch.iter().any(|c| c == name));
        if let Some((_, (other, _))) = other {
            reason.push_str(&format!(
                "; it is also a channel name of {side} `{}`",
                echo(other, ECHO_LEN)
            ));
        }
        f.push(scope.error(key, reason));
    } else if names[..i].iter().any(|(n, _)| *n == name) {
        f.push(scope.error(key, format!("{side} `{name}` is defined twice")));
    }
}

/// `NAME(1)..NAME(6)`.
fn six(name: &str) -> Vec<String> {
    (1..=6).map(|k| format!("{name}({k})")).collect()
}

fn inputs(spec: &ModelSpec, scope: &Scope, f: &mut Findings) {
    let names: Vec<(&str, Vec<String>)> = spec
        .inputs
        .iter()
        .map(|inp| {
            let channels = match (&inp.wrench, &inp.force) {
                (Some(_), _) => six(&inp.name),
                (None, Some(_)) => inp
                    .dofs
                    .iter()
                    .flatten()
                    .map(|d| format!("{}({d})", inp.name))
                    .collect(),
                _ => vec![inp.name.clone()],
            };
            (inp.name.as_str(), channels)
        })
        .collect();
    for (i, inp) in spec.inputs.iter().enumerate() {
        let key = format!("inputs[{i}]");
        channel_name(scope, f, "input", &names, i, &format!("{key}.name"));
        match (&inp.wrench, &inp.torque, &inp.force) {
            (Some(p), None, None) => {
                f.ok(resolve(spec, scope, p, &format!("{key}.wrench")));
            }
            (None, Some(j), None) => revolute(spec, scope, f, j, &format!("{key}.torque")),
            (None, None, Some(p)) => {
                f.ok(resolve(spec, scope, p, &format!("{key}.force")));
                match &inp.dofs {
                    Some(d) if !d.is_empty() => dofs(scope, f, d, &format!("{key}.dofs")),
                    _ => f.push(scope.error(&key, "a `force` input needs `dofs`")),
                }
            }
            _ => f.push(scope.error(&key, "give exactly one of `wrench`, `torque`, `force`")),
        }
    }
}

fn outputs(spec: &ModelSpec, scope: &Scope, f: &mut Findings) {
    let names: Vec<(&str, Vec<String>)> = spec
        .outputs
        .iter()
        .map(|o| {
            let one = o.joint_accel.is_some() || o.joint_rate.is_some() || o.joint_angle.is_some();
            let channels = if one {
                vec![o.name.clone()]
            } else {
                six(&o.name)
            };
            (o.name.as_str(), channels)
        })
        .collect();
    for (i, out) in spec.outputs.iter().enumerate() {
        let key = format!("outputs[{i}]");
        channel_name(scope, f, "output", &names, i, &format!("{key}.name"));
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
            f.push(scope.error(&key, "give exactly one of accel, rate, attitude, joint_accel, joint_rate, joint_angle, wrench, slosh"));
            continue;
        };
        let k = format!("{key}.{kind}");
        match *kind {
            "accel" | "rate" | "attitude" => {
                f.ok(resolve(spec, scope, target, &k));
            }
            "wrench" => {
                let joint = spec.joints.contains_key(target.as_str());
                let closure = spec.closures.iter().any(|c| c.name == **target);
                if joint && closure {
                    f.push(
                        scope
                            .error(
                                &k,
                                format!("`{target}` names both a joint and a closure: rename one"),
                            )
                            .with_name(target.as_str()),
                    );
                } else if !joint && !closure {
                    let known = spec
                        .joints
                        .keys()
                        .map(String::as_str)
                        .chain(spec.closures.iter().map(|c| c.name.as_str()));
                    f.push(
                        scope
                            .error(
                                &k,
                                format!(
                                    "unknown joint or closure `{}`{}",
                                    echo(target, ECHO_LEN),
                                    did_you_mean(target, known)
                                ),
                            )
                            .with_name(target.as_str()),
                    );
                }
            }
            "slosh" => {
                f.ok(check_slosh_output(spec, scope, target, &k));
            }
            _ => revolute(spec, scope, f, target, &k),
        }
    }
}

/// A `slosh` output names a body of kind `slosh`.
fn check_slosh_output(spec: &ModelSpec, scope: &Scope, body: &str, key: &str) -> Result<()> {
    match spec.bodies.get(body) {
        None => Err(scope
            .error(key, format!("unknown body `{body}`"))
            .with_name(body)),
        Some(b) if b.kind != Some(BodyKind::Slosh) => Err(scope
            .error(
                key,
                format!("`{body}` is not a slosh body (its displacement is the output)"),
            )
            .with_name(body)),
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
