//! Assembly of the joint tree, bottom up: each body's block is connected at
//! its child ports to the models of the subtrees hanging from it, each
//! subtree first turned into its parent's frame by its joint.
//!
//! A subtree model is square and keeps its parent port last: inputs
//! `[ext...; Xdd_P (6)]`, outputs `[ext...; W_P (6)]` in the body's frame at
//! its joint point, where `ext` are the channel pairs the description's
//! inputs and outputs use: `body.point.W(k)` / `body.point.Xdd(k)` at
//! points (a point at the body's own joint point included), `joint.Cm` /
//! `joint.thdd` for revolute joints, and (dummy input, output) pairs
//! `joint.W(k)` for joint wrench outputs and `body.d` for slosh
//! displacements. A revolute joint with a shaft inertia carries its subtree
//! on the shaft; without one it inverts the subtree's axial inertia.

use indexmap::IndexMap;
use nalgebra::{DMatrix, Matrix3, Vector3};

use super::lower;
use super::superelement::Superelement;
use crate::blocks::flexible::{flexible_body, flexible_body_with, FlexibleBodyData, Mode};
use crate::blocks::joint::{
    revolute_joint_configured, with_mechanism, MechanismData, RevoluteData,
};
use crate::blocks::jointed_body::with_revolute_joint;
use crate::blocks::rigid::{massless_body, rigid_body, RigidBodyData};
use crate::blocks::rotation::diag6;
use crate::blocks::slosh::{slosh, SloshData};
use crate::blocks::wheel::{wheel, WheelData};
use crate::blocks::{accel_names, wrench_names, Angle, UnitAxis, Vec3};
use crate::error::Result;
use crate::lft::{Lft, Value};
use crate::spec::kinds::{Body, Points};
use crate::spec::scope::Scope;
use crate::spec::validate::{rotation_matrix, split_point};
use crate::spec::{JointKind, ModelSpec};

/// What the assembly needs while it walks the tree.
pub(crate) struct Tree<'a> {
    pub spec: &'a ModelSpec,
    pub scope: &'a Scope,
    /// The typed bodies (validated).
    pub bodies: &'a IndexMap<String, Body>,
    /// The modal data of the superelement bodies (beam, plate, NASTRAN).
    pub superelements: &'a IndexMap<String, Superelement>,
    /// Points of each body that carry external channels.
    pub ext_points: IndexMap<String, Vec<String>>,
    /// Joints whose wrench is an output.
    pub wrench_joints: Vec<String>,
    /// Slosh bodies whose displacement is an output.
    pub slosh_outputs: Vec<String>,
    pub warnings: Vec<String>,
}

/// The block value of point `point` of a body with named points.
fn named_point(scope: &Scope, points: &Points, body: &str, point: &str) -> Result<Vec3> {
    let q = points.get(point).ok_or_else(|| {
        scope.error(
            &format!("bodies.{body}.points"),
            format!("point `{point}` needs coordinates"),
        )
    })?;
    lower::vec3(scope, q)
}

impl Tree<'_> {
    fn body(&self, name: &str) -> Result<&Body> {
        self.bodies.get(name).ok_or_else(|| {
            self.scope
                .error(&format!("bodies.{name}"), "internal: a body not validated")
        })
    }

    fn superelement(&self, name: &str) -> Result<&Superelement> {
        self.superelements.get(name).ok_or_else(|| {
            self.scope.error(
                &format!("bodies.{name}"),
                "internal: the superelement's data were not computed",
            )
        })
    }

    /// The position of `point` of body `body` (m, body frame).
    fn point(&self, body: &str, point: &str) -> Result<Vec3> {
        match self.body(body)? {
            Body::Rigid(b) => named_point(self.scope, &b.points, body, point),
            Body::Massless(b) => named_point(self.scope, &b.points, body, point),
            Body::Flexible(b) => named_point(self.scope, &b.points, body, point),
            Body::Wheel(b) => named_point(self.scope, &b.points, body, point),
            Body::Slosh(b) => named_point(self.scope, &b.points, body, point),
            Body::Beam(_) | Body::Plate(_) | Body::Nastran(_) => {
                let x = self.superelement(body)?.point(self.scope, body, point)?;
                Ok([x[0].into(), x[1].into(), x[2].into()])
            }
        }
    }

    /// Child joints of `body`, in declaration order.
    fn child_joints(&self, body: &str) -> Vec<&str> {
        self.spec
            .joints
            .iter()
            .filter(|(_, j)| split_point(&j.parent).is_some_and(|(b, _)| b == body))
            .map(|(n, _)| n.as_str())
            .collect()
    }

    /// The block of body `name` with `ports` (port name, point) as child
    /// ports and `parent` (a point) as parent port, last.
    fn block(
        &mut self,
        name: &str,
        ports: &[(String, String)],
        parent: Option<&str>,
    ) -> Result<Lft> {
        let scope = self.scope;
        let key = format!("bodies.{name}");
        let in_key = |e: crate::Error| -> crate::Error {
            match e {
                crate::Error::Block { reason, .. } => scope.block_error(&key, reason),
                other => scope.error(&key, other.to_string()),
            }
        };
        let coords = |s: &Self, list: &[(String, String)]| -> Result<Vec<(String, Vec3)>> {
            list.iter()
                .map(|(port, point)| Ok((port.clone(), s.point(name, point)?)))
                .collect()
        };
        let only_parent = |what: &str| -> Result<&str> {
            match parent {
                Some(p) if ports.is_empty() => Ok(p),
                _ => Err(scope.error(&key, format!("a {what} has only its parent port: it cannot be the free base or carry joints, inputs, outputs or closures"))),
            }
        };
        let with_parent = |what: &str| -> Result<&str> {
            parent.ok_or_else(|| {
                scope.error(
                    &key,
                    format!("internal: a {what} body is built with a parent port"),
                )
            })
        };
        match self.body(name)? {
            Body::Rigid(b) => {
                let mut all = coords(self, ports)?;
                if let Some(p) = parent {
                    all.push((p.to_string(), self.point(name, p)?));
                }
                let data = RigidBodyData {
                    mass: lower::value(scope, &b.mass)?,
                    inertia: lower::mat3(scope, &b.inertia)?,
                    com: lower::vec3(scope, &b.com)?,
                    ports: all,
                };
                rigid_body(name, &data, parent.map(|_| ports.len())).map_err(in_key)
            }
            Body::Massless(_) => {
                let p = parent.ok_or_else(|| {
                    scope.error(
                        &key,
                        "a massless body cannot be the free base (it has no inverse model)",
                    )
                })?;
                let mut all = coords(self, ports)?;
                all.push((p.to_string(), self.point(name, p)?));
                massless_body(name, &all, ports.len()).map_err(in_key)
            }
            Body::Flexible(b) => {
                let parent_point = with_parent("flexible")?;
                let mut modes = Vec::with_capacity(b.modes.len());
                for (i, m) in b.modes.iter().enumerate() {
                    let mut shapes = Vec::new();
                    for (_, point) in ports {
                        let shape = m.shapes.get(point).ok_or_else(|| scope.error(&format!("{key}.modes[{i}].shapes"), format!("the mode shape at point `{point}` is needed (a joint, input, output or closure uses it)")))?;
                        shapes.push(lower::vec6(scope, shape)?);
                    }
                    modes.push(Mode {
                        omega: lower::value(scope, &m.omega)?,
                        damping: m
                            .damping
                            .as_ref()
                            .map(|d| lower::value(scope, d))
                            .transpose()?,
                        participation: lower::vec6(scope, &m.participation)?,
                        shapes,
                    });
                }
                let data = FlexibleBodyData {
                    mass: lower::value(scope, &b.mass)?,
                    inertia: lower::mat3(scope, &b.inertia)?,
                    com: lower::vec3(scope, &b.com)?,
                    parent: self.point(name, parent_point)?,
                    damping: lower::value(scope, &b.damping)?,
                    modes,
                    children: coords(self, ports)?,
                };
                flexible_body(name, &data).map_err(in_key)
            }
            Body::Beam(_) | Body::Plate(_) | Body::Nastran(_) => {
                let parent_point = with_parent("superelement")?;
                let se = self.superelement(name)?;
                let data = se.with_ports(scope, name, parent_point, ports)?;
                flexible_body_with(name, &data, &se.tolerances).map_err(in_key)
            }
            Body::Wheel(b) => {
                let p = only_parent("wheel")?;
                let data = WheelData {
                    axis: b.axis,
                    mass: lower::value(scope, &b.mass)?,
                    axial_inertia: lower::value(scope, &b.axial_inertia)?,
                    radial_inertia: lower::value(scope, &b.radial_inertia)?,
                    spin: lower::value(scope, &b.spin)?,
                    center: lower::vec3(scope, &b.com)?,
                    point: self.point(name, p)?,
                };
                wheel(name, &data).map_err(in_key)
            }
            Body::Slosh(b) => {
                only_parent("sloshing mass")?;
                let data = SloshData {
                    direction: b.direction,
                    mass: lower::value(scope, &b.mass)?,
                    frequency: lower::value(scope, &b.omega)?,
                    damping: lower::value(scope, &b.damping)?,
                };
                let block = slosh(name, &data).map_err(in_key)?;
                if self.slosh_outputs.iter().any(|s| s == name) {
                    with_displacement_output(&block, name)
                } else {
                    // The displacement is not a port channel.
                    let kept: Vec<usize> = (0..6).collect();
                    block.select(&kept, &kept)
                }
            }
        }
    }

    /// The subtree model of `body` (see the module documentation). `parent`
    /// is the body's own point at its joint (`None` for a free base).
    pub fn subtree(&mut self, body: &str, parent: Option<&str>) -> Result<Lft> {
        let joints: Vec<String> = self
            .child_joints(body)
            .into_iter()
            .map(String::from)
            .collect();
        let mut ports: Vec<(String, String)> = Vec::new();
        for j in &joints {
            let parent = &self.spec.joints[j.as_str()].parent;
            let (_, point) = self
                .scope
                .body_point(parent, &format!("joints.{j}.parent"))?;
            ports.push((format!("{point}>{j}"), point.to_string()));
        }
        // A point used by an input or output at the body's own joint point
        // is not a separate port of the block: it is the parent port's
        // point, added last among the external ports.
        let mut ext: Vec<String> = self.ext_points.get(body).cloned().unwrap_or_default();
        let at_parent = parent.filter(|p| ext.iter().any(|x| x == p));
        ext.retain(|p| Some(p.as_str()) != at_parent);
        for p in &ext {
            ports.push((p.clone(), p.clone()));
        }
        let mut block = self.block(body, &ports, parent)?.qualified_states(body);
        if let Some(p) = at_parent {
            block = with_port_at_parent(&block, body, p)?;
            ext.push(p.to_string());
        }
        let has_parent = parent.is_some();
        let mut children = Vec::with_capacity(joints.len());
        for j in &joints {
            children.push(self.jointed_subtree(j)?);
        }
        // block channels: [joint ports (6 each); ext channels; parent (6)?],
        // the ext channels 6 per point (and 1 for a slosh displacement).
        let nj = joints.len();
        let nb = block.nu();
        let n_ext = nb - 6 * nj - if parent.is_some() { 6 } else { 0 };
        let mut offsets = Vec::with_capacity(nj);
        let mut next = nb;
        for c in &children {
            offsets.push(next);
            next += c.nu();
        }
        let model = block.append_all(&children)?;
        let mut connections = Vec::new();
        let (mut keep_in, mut keep_out): (Vec<usize>, Vec<usize>) = (
            (6 * nj..6 * nj + n_ext).collect(),
            (6 * nj..6 * nj + n_ext).collect(),
        );
        for (k, c) in children.iter().enumerate() {
            let off = offsets[k];
            // The child's parent-side channels sit before its joint pair (revolute) or last (clamped).
            let joint_pair =
                usize::from(self.spec.joints[joints[k].as_str()].kind == JointKind::Revolute);
            let p0 = off + c.nu() - 6 - joint_pair;
            for i in 0..6 {
                connections.push((6 * k + i, p0 + i)); // W on the body at port k <- the child's wrench on its parent
                connections.push((p0 + i, 6 * k + i)); // the child's parent acceleration <- Xdd of port k
            }
            let ext_child: Vec<usize> = (off..p0).chain(p0 + 6..off + c.nu()).collect();
            keep_in.extend(&ext_child);
            keep_out.extend(&ext_child);
        }
        if has_parent {
            keep_in.extend(nb - 6..nb);
            keep_out.extend(nb - 6..nb);
        }
        if connections.is_empty() {
            return model.select(&keep_in, &keep_out);
        }
        model.connect(&connections, &keep_in, &keep_out)
    }

    /// The subtree hanging from joint `j`, in the parent's frame: inputs
    /// `[ext...; Xdd_parent (6); j.Cm]`, outputs `[ext...; W_parent (6); j.thdd]`
    /// for a revolute joint (no joint pair for a clamped one).
    fn jointed_subtree(&mut self, j: &str) -> Result<Lft> {
        let joint = &self.spec.joints[j];
        let key = format!("joints.{j}");
        let (child, child_point) = self
            .scope
            .body_point(&joint.child, &format!("{key}.child"))?;
        let (child, child_point) = (child.to_string(), child_point.to_string());
        let mut sub = self.subtree(&child, Some(&child_point))?;
        if self.wrench_joints.iter().any(|w| w == j) {
            sub = with_wrench_output(&sub, j)?;
        }
        let orientation = match &joint.orientation {
            Some(o) => rotation_matrix(self.scope, o, &format!("{key}.orientation"))?,
            None => Matrix3::identity(),
        };
        match joint.kind {
            JointKind::Clamped => {
                if joint.shaft_inertia.is_some() {
                    return Err(self.scope.error(
                        &format!("{key}.shaft_inertia"),
                        "a clamped joint has no `shaft_inertia`",
                    ));
                }
                rotate_parent_port(&sub, &orientation)
            }
            JointKind::Revolute => {
                let v = self.scope.numbers(
                    joint.axis.as_deref().unwrap_or_default(),
                    3,
                    &format!("{key}.axis"),
                )?;
                let (axis, warning) =
                    UnitAxis::new(Vector3::new(v[0], v[1], v[2]), &format!("{key}.axis"))
                        .map_err(|e| self.scope.error(&format!("{key}.axis"), e.to_string()))?;
                self.warnings.extend(warning);
                let angle = match &joint.angle {
                    Some(a) => self.scope.angle(a, &format!("{key}.angle"))?,
                    None => Angle::Fixed(0.0),
                };
                let in_key = |e: crate::Error| match e {
                    crate::Error::Block { reason, .. } => self.scope.block_error(&key, reason),
                    other => self.scope.error(&key, other.to_string()),
                };
                let mut jointed = match self.shaft_inertia(j)? {
                    Some(shaft_inertia) => {
                        let data = RevoluteData {
                            axis,
                            shaft_inertia,
                        };
                        let joint = revolute_joint_configured(j, &data, &angle, &orientation)
                            .map_err(|e| match e {
                                crate::Error::Block { reason, .. } => {
                                    self.scope.error(&format!("{key}.shaft_inertia"), reason)
                                }
                                other => other,
                            })?;
                        on_shaft(&sub, &joint)?
                    }
                    None => {
                        with_revolute_joint(j, &sub, &axis, &angle, &orientation).map_err(in_key)?
                    }
                };
                if let Some(m) = &joint.mechanism {
                    let data = MechanismData {
                        stiffness: lower::spec_value(
                            self.scope,
                            &m.stiffness,
                            &format!("{key}.mechanism.stiffness"),
                        )?,
                        damping: lower::spec_value(
                            self.scope,
                            &m.damping,
                            &format!("{key}.mechanism.damping"),
                        )?,
                    };
                    jointed = with_mechanism(j, &jointed, &data)
                        .map_err(in_key)?
                        .qualified_states(j);
                }
                // The joint pair keeps the joint's names, whatever the block called them.
                let mut inputs = jointed.inputs().to_vec();
                let mut outputs = jointed.outputs().to_vec();
                if let (Some(cm), Some(thdd)) = (inputs.last_mut(), outputs.last_mut()) {
                    *cm = format!("{j}.Cm");
                    *thdd = format!("{j}.thdd");
                }
                jointed.renamed(inputs, outputs)
            }
        }
    }
}

impl Tree<'_> {
    /// The shaft inertia of revolute joint `j` (kg m^2), `None` when it has
    /// none (absent or 0); negative is an error.
    fn shaft_inertia(&self, j: &str) -> Result<Option<Value>> {
        let key = format!("joints.{j}.shaft_inertia");
        let Some(v) = &self.spec.joints[j].shaft_inertia else {
            return Ok(None);
        };
        let value = lower::spec_value(self.scope, v, &key)?;
        match value {
            Value::Number(0.0) => Ok(None),
            Value::Number(x) if x.is_nan() || x < 0.0 => Err(self
                .scope
                .error(&key, format!("{x} kg m^2: a shaft inertia is not negative"))),
            other => Ok(Some(other)),
        }
    }
}

/// A subtree on the shaft of a revolute joint with shaft inertia: the
/// joint's child port (`W_{./r}` in, `Xdd_out` out, child frame) takes the
/// subtree's parent port (`W_P` out, `Xdd_P` in). Inputs `[ext...;
/// parent Xdd (6); Cm]`, outputs `[ext...; W to the parent (6); thdd]`, as
/// for a body with the joint at its parent port.
fn on_shaft(sub: &Lft, joint: &Lft) -> Result<Lft> {
    let n = sub.nu();
    let joined = sub.append(joint)?;
    let mut connections = Vec::with_capacity(12);
    for i in 0..6 {
        connections.push((n - 6 + i, n + i)); // the subtree moves with the shaft
        connections.push((n + i, n - 6 + i)); // the shaft carries the subtree's wrench
    }
    let keep: Vec<usize> = (0..n - 6).chain(n + 6..n + 13).collect();
    joined.connect(&connections, &keep, &keep)
}

/// Adds a port at the body's own parent point to a body block (inputs
/// `[c...; Xdd_P]`, outputs `[c...; W_P]`, body frame), named
/// `body.point.W(k)` / `body.point.Xdd(k)` and placed before the parent port.
/// A point at `P` moves with the parent port, `Xdd = Xdd_P` (a flexible
/// body's modes are clamped at `P`, so their shapes vanish there), and a
/// wrench applied there reaches the parent unchanged, `W_P += W`: the
/// coincident child port of any TITOP body (`tau_PP = I`).
fn with_port_at_parent(block: &Lft, body: &str, point: &str) -> Result<Lft> {
    let n = block.nu();
    let c = n - 6;
    // u = S u' with u' = [c; W; Xdd_P]; y' = S^T y + K u' with y' = [c; Xdd; W_P].
    let mut s = DMatrix::zeros(n, n + 6);
    for i in 0..c {
        s[(i, i)] = 1.0;
    }
    let mut k = DMatrix::zeros(n + 6, n + 6);
    for i in 0..6 {
        s[(c + i, c + 6 + i)] = 1.0;
        k[(c + i, c + 6 + i)] = 1.0; // Xdd = Xdd_P
        k[(c + 6 + i, c + i)] = 1.0; // W_P += W
    }
    let wrapped = Lft::constant(s.clone())?
        .series(block)?
        .series(&Lft::constant(s.transpose())?)?
        .parallel(&Lft::constant(k)?)?;
    let mut inputs = block.inputs()[..c].to_vec();
    inputs.extend(wrench_names(body, point));
    inputs.extend_from_slice(&block.inputs()[c..]);
    let mut outputs = block.outputs()[..c].to_vec();
    outputs.extend(accel_names(body, point));
    outputs.extend_from_slice(&block.outputs()[c..]);
    wrapped.renamed(inputs, outputs)
}

/// The slosh block (inputs `[Xdd_P]`, outputs `[W_P; d]`) with its
/// displacement as an external pair before the parent port: inputs
/// `[body.d#unused; Xdd_P]`, outputs `[body.d; W_P]` (the dummy input acts
/// on nothing).
fn with_displacement_output(block: &Lft, body: &str) -> Result<Lft> {
    let mut pick = DMatrix::zeros(6, 7);
    let mut order = DMatrix::zeros(7, 7);
    order[(0, 6)] = 1.0;
    for k in 0..6 {
        pick[(k, k + 1)] = 1.0;
        order[(k + 1, k)] = 1.0;
    }
    let mut inputs = vec![format!("{body}.d#unused")];
    inputs.extend_from_slice(block.inputs());
    let mut outputs = vec![format!("{body}.d")];
    outputs.extend_from_slice(&block.outputs()[..6]);
    Lft::constant(pick)?
        .series(block)?
        .series(&Lft::constant(order)?)?
        .renamed(inputs, outputs)
}

/// Adds, before the parent port, a pair (dummy input, output) carrying the
/// wrench applied on the child at the joint, `-W_{b/.,P}`, named `j.W(k)`.
fn with_wrench_output(sub: &Lft, j: &str) -> Result<Lft> {
    let n = sub.nu();
    let widened = sub.append(&Lft::constant(DMatrix::zeros(6, 6))?)?;
    // Outputs [ext; W_P; 0] -> [ext; W_P; -W_P], then both channel lists
    // reordered so that the copy comes before the parent port:
    // outputs [ext; -W_P; W_P], inputs [ext; dummy; Xdd_P].
    let mut map = DMatrix::zeros(n + 6, n + 6);
    for i in 0..n {
        map[(i, i)] = 1.0;
    }
    for k in 0..6 {
        map[(n + k, n - 6 + k)] = -1.0;
    }
    // The product with a constant names its outputs after the constant's:
    // the tree's names are put back before the reordering.
    let mut inputs = sub.inputs().to_vec();
    let mut outputs = sub.outputs().to_vec();
    for k in 0..6 {
        inputs.push(format!("{j}.W({})#unused", k + 1));
        outputs.push(format!("{j}.W({})", k + 1));
    }
    let copied = widened
        .series(&Lft::constant(map)?)?
        .renamed(inputs, outputs)?;
    let order: Vec<usize> = (0..n - 6).chain(n..n + 6).chain(n - 6..n).collect();
    copied.select(&order, &order)
}

/// A clamped joint: the parent port seen from the parent's frame,
/// `Xdd_P|c = diag(R0^T, R0^T) Xdd|p`, `W|p = diag(R0, R0) W_P|c`.
fn rotate_parent_port(sub: &Lft, r0: &Matrix3<f64>) -> Result<Lft> {
    let n = sub.nu();
    if (r0 - Matrix3::identity()).norm() == 0.0 {
        return Ok(sub.clone());
    }
    let r6 = diag6(r0);
    let mut pre = DMatrix::identity(n, n);
    pre.view_mut((n - 6, n - 6), (6, 6))
        .copy_from(&r6.transpose());
    let mut post = DMatrix::identity(n, n);
    post.view_mut((n - 6, n - 6), (6, 6)).copy_from(&r6);
    let names = (sub.inputs().to_vec(), sub.outputs().to_vec());
    Lft::constant(pre)?
        .series(sub)?
        .series(&Lft::constant(post)?)?
        .renamed(names.0, names.1)
}

impl Tree<'_> {
    /// The position of `point` of `body` (m, body frame), which must not
    /// depend on a parameter: the frames of a closed loop are placed with it.
    pub fn point_nominal(&self, body: &str, point: &str) -> Result<Vector3<f64>> {
        let x = self.point(body, point)?;
        let mut out = Vector3::zeros();
        for (o, v) in out.iter_mut().zip(&x) {
            *o = match v {
                Value::Number(x) => *x,
                Value::Lft(_) => {
                    return Err(self.scope.error(
                        &format!("bodies.{body}.points.{point}"),
                        "the points of the joints and closures of a closed loop must have constant coordinates (this one depends on a parameter)",
                    ))
                }
            };
        }
        Ok(out)
    }
}
