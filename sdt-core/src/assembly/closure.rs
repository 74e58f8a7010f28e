//! Loop closures, applied to the assembled tree.
//!
//! Both points of a closure coincide at the equilibrium; their channels are
//! ports of the tree model (`body.point.W/Xdd`, each in its body's frame).
//! `R6 = diag(R_ab, R_ab)` brings body `b`'s twists into `a`'s frame, with
//! `R_ab = R_a^T R_b` from the joint rotations along the tree (LFTs in the
//! joint angles).
//!
//! A rigid closure adds the constraint wrench `lambda` (components `S` of a
//! wrench on `a` at its point, `a`'s frame): `W_a = S^T lambda`,
//! `W_b = -R6^T S^T lambda`, and the relative acceleration
//! `r = S (R6 Xdd_b - Xdd_a)`; inverting the channel pair `(lambda, r)` and
//! setting `r = 0` solves the closure exactly at the acceleration level. A
//! redundant component makes that inversion singular and is reported. A
//! spring closure is the spring-damper between the two points on the
//! components `dofs` (by default those where it has a stiffness or a
//! damping): `2k` states on `k` components.

use indexmap::IndexMap;
use nalgebra::{DMatrix, Matrix3, Vector3};

use crate::blocks::rotation::rotation3;
use crate::blocks::spring_damper::{spring_damper_on, Mat6, SpringDamperData};
use crate::blocks::{Angle, UnitAxis};
use crate::error::{Error, Result};
use crate::lft::{Lft, Parameter, Value};
use crate::spec::scope::Scope;
use crate::spec::validate::{rotation_matrix, split_point};
use crate::spec::{ClosureKind, ClosureSpec, JointKind, Matrix6Spec, ModelSpec};

const DOFS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// Orientation of every body relative to the base (`R_base,body`, an LFT in
/// the joint angles), and what is needed to place it at any angles.
pub(crate) struct Frames {
    rotation: IndexMap<String, Lft>,
    links: IndexMap<String, Link>, // every body but the base
    /// The closure points, `body.point` -> position (m, body frame).
    closure_points: IndexMap<String, Vector3<f64>>,
}

/// How a body hangs from its parent: `x_body = x_parent + R_parent p_parent
/// - R_body p_child`, `R_body = R_parent Rot(axis, angle) R0`.
struct Link {
    parent: String,
    joint: String,
    parent_point: Vector3<f64>,
    child_point: Vector3<f64>,
    orientation: Matrix3<f64>,
    /// Revolute joints: the unit axis (parent frame) and the angle.
    turn: Option<(UnitAxis, Angle)>,
}

/// The position of a point (m, body frame) by body and point name.
pub(crate) type PointLookup<'a> = dyn Fn(&str, &str) -> Result<Vector3<f64>> + 'a;

impl Frames {
    /// The frames of the bodies in `order` (parents first), with the
    /// point positions of `point`.
    pub fn new(
        spec: &ModelSpec,
        scope: &Scope,
        order: &[String],
        point: &PointLookup,
    ) -> Result<Frames> {
        let mut f = Frames {
            rotation: IndexMap::new(),
            links: IndexMap::new(),
            closure_points: IndexMap::new(),
        };
        for (k, c) in spec.closures.iter().enumerate() {
            for (side, bp) in [("a", &c.a), ("b", &c.b)] {
                let (b, p) = scope.body_point(bp, &format!("closures[{k}].{side}"))?;
                f.closure_points.insert(bp.clone(), point(b, p)?);
            }
        }
        let base = &order[0];
        f.rotation
            .insert(base.clone(), Lft::constant(DMatrix::identity(3, 3))?);
        for body in &order[1..] {
            let (jname, joint) = spec
                .joints
                .iter()
                .find(|(_, j)| split_point(&j.child).is_some_and(|(b, _)| b == body))
                .ok_or_else(|| {
                    scope.error(&format!("bodies.{body}"), "not reached by any joint")
                })?;
            let key = format!("joints.{jname}");
            let (pb, pp) = scope.body_point(&joint.parent, &format!("{key}.parent"))?;
            let (_, cp) = scope.body_point(&joint.child, &format!("{key}.child"))?;
            let r0 = match &joint.orientation {
                Some(o) => rotation_matrix(scope, o, &format!("{key}.orientation"))?,
                None => Matrix3::identity(),
            };
            let (rel, turn) = match joint.kind {
                JointKind::Clamped => (Lft::constant(dm(&r0))?, None),
                JointKind::Revolute => {
                    let v = scope.numbers(
                        scope.required(&joint.axis, &format!("{key}.axis"))?,
                        3,
                        &format!("{key}.axis"),
                    )?;
                    let (axis, _) =
                        UnitAxis::new(Vector3::new(v[0], v[1], v[2]), &format!("{key}.axis"))?;
                    let angle = match &joint.angle {
                        Some(a) => scope.angle(a, &format!("{key}.angle"))?,
                        None => Angle::Fixed(0.0),
                    };
                    let rot = rotation3(&axis, &angle, false)?;
                    (
                        Lft::constant(dm(&r0))?.series(&rot)?.reduce(None)?.model,
                        Some((axis, angle)),
                    )
                }
            };
            // R_base,child = R_base,parent P, P = Rot(v, theta) R0 (the LFT product applies R0 first).
            let r = rel.series(&f.rotation[pb])?.reduce(None)?.model;
            f.rotation.insert(body.clone(), r);
            f.links.insert(
                body.clone(),
                Link {
                    parent: pb.to_string(),
                    joint: jname.clone(),
                    parent_point: point(pb, pp)?,
                    child_point: point(body, cp)?,
                    orientation: r0,
                    turn,
                },
            );
        }
        Ok(f)
    }

    /// Orientation (`R_base,body`) and origin (m, base frame) of `body` with
    /// the angle parameters `values` (the others at their nominal).
    fn pose(&self, body: &str, values: &[(&str, f64)]) -> (Matrix3<f64>, Vector3<f64>) {
        let Some(link) = self.links.get(body) else {
            return (Matrix3::identity(), Vector3::zeros());
        };
        let (rp, xp) = self.pose(&link.parent, values);
        let turn = match &link.turn {
            None => Matrix3::identity(),
            Some((axis, angle)) => crate::blocks::rotation::dcm(axis, angle.at(values)),
        };
        let r = rp * turn * link.orientation;
        (r, xp + rp * link.parent_point - r * link.child_point)
    }

    /// Position (m, base frame) of the point `x` (body frame) of `body`.
    fn place(&self, body: &str, x: &Vector3<f64>, values: &[(&str, f64)]) -> Vector3<f64> {
        let (r, origin) = self.pose(body, values);
        origin + r * x
    }

    /// Joints on the tree path between two bodies.
    fn loop_joints(&self, a: &str, b: &str) -> Vec<String> {
        let ancestors = |start: &str| -> Vec<(String, Option<String>)> {
            let mut out = vec![(start.to_string(), None)];
            let mut x = start.to_string();
            while let Some(link) = self.links.get(&x) {
                out.push((link.parent.clone(), Some(link.joint.clone())));
                x = link.parent.clone();
            }
            out
        };
        let (pa, pb) = (ancestors(a), ancestors(b));
        let common = pa
            .iter()
            .position(|(x, _)| pb.iter().any(|(y, _)| y == x))
            .unwrap_or(pa.len() - 1);
        let common_body = &pa[common].0;
        let cb = pb
            .iter()
            .position(|(y, _)| y == common_body)
            .unwrap_or(pb.len() - 1);
        pa[1..=common]
            .iter()
            .chain(&pb[1..=cb])
            .filter_map(|(_, j)| j.clone())
            .collect()
    }

    /// The angle parameters of the joints `joints`, each once.
    fn loop_parameters(&self, joints: &[String]) -> Vec<Parameter> {
        let mut out: Vec<Parameter> = Vec::new();
        for link in self.links.values() {
            if let Some((_, Angle::Param { parameter, .. })) = &link.turn {
                if joints.contains(&link.joint) && !out.iter().any(|p| p.name() == parameter.name())
                {
                    out.push(parameter.clone());
                }
            }
        }
        out
    }
}

/// Most corners of the parameter box visited (2^10); beyond, that many
/// corners drawn at random.
const MAX_CORNERS: usize = 1 << 10;
/// Samples of each angle over its range, the others at their nominal.
const SAMPLES_PER_ANGLE: usize = 9;

/// Points of the box of `params` at which a closure must close: the
/// corners (all of them up to [`MAX_CORNERS`], a random draw beyond) and
/// [`SAMPLES_PER_ANGLE`] evenly spaced values of every angle.
fn box_points(params: &[Parameter]) -> Vec<Vec<f64>> {
    use rand::{Rng, SeedableRng};
    let nominal: Vec<f64> = params.iter().map(Parameter::nominal).collect();
    let corner = |bits: &dyn Fn(usize) -> bool| -> Vec<f64> {
        params
            .iter()
            .enumerate()
            .map(|(i, p)| if bits(i) { p.hi() } else { p.lo() })
            .collect()
    };
    let mut out = Vec::new();
    if params.len() <= 10 {
        for k in 0..1usize << params.len() {
            out.push(corner(&|i| k >> i & 1 == 1));
        }
    } else {
        let mut rng = rand::rngs::StdRng::seed_from_u64(0x5d7);
        for _ in 0..MAX_CORNERS {
            let bits: Vec<bool> = params.iter().map(|_| rng.gen()).collect();
            out.push(corner(&|i| bits[i]));
        }
    }
    for (i, p) in params.iter().enumerate() {
        for k in 0..SAMPLES_PER_ANGLE {
            let mut x = nominal.clone();
            x[i] = p.lo() + (p.hi() - p.lo()) * k as f64 / (SAMPLES_PER_ANGLE - 1) as f64;
            out.push(x);
        }
    }
    out
}

/// A closure joins points of two bodies that the loop's joints can move
/// relative to each other, and the points coincide over the whole box of
/// the loop's angle parameters (the loop closes at every configuration).
fn check_closure_points(
    frames: &Frames,
    scope: &Scope,
    key: &str,
    c: &ClosureSpec,
    (ba, xa): (&str, &Vector3<f64>),
    (bb, xb): (&str, &Vector3<f64>),
    joints: &[String],
) -> Result<()> {
    let name = &c.name;
    if c.a == c.b {
        return Err(scope.error(
            key,
            format!(
                "closure `{name}` joins `{}` to itself: a closure joins points of two bodies",
                c.a
            ),
        ));
    }
    if ba == bb {
        return Err(scope.error(
            key,
            format!("closure `{name}` joins two points of body `{ba}` (`{}` and `{}`): nothing can move between them", c.a, c.b),
        ));
    }
    let gap_at = |values: &[(&str, f64)]| {
        let (pa, pb) = (frames.place(ba, xa, values), frames.place(bb, xb, values));
        ((pa - pb).norm(), 1e-6 * (1.0 + pa.norm()))
    };
    let (gap, tol) = gap_at(&[]);
    if gap > tol {
        return Err(scope.error(key, format!("`{}` and `{}` are {gap:.6e} m apart at the nominal configuration; a closure joins coincident points", c.a, c.b)));
    }
    let params = frames.loop_parameters(joints);
    for x in box_points(&params) {
        let values: Vec<(&str, f64)> = params.iter().map(Parameter::name).zip(x).collect();
        let (gap, tol) = gap_at(&values);
        if gap > tol {
            let at: Vec<String> = values.iter().map(|(p, v)| format!("{p} = {v}")).collect();
            return Err(scope.error(
                key,
                format!(
                    "closure `{name}`: `{}` and `{}` are {gap:.6e} m apart at {} (they coincide at the nominal); a closure joins points that coincide over the whole parameter range",
                    c.a,
                    c.b,
                    at.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

fn dm(m: &Matrix3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, 3, |i, j| m[(i, j)])
}

/// `diag(R, R)` of a 3x3 LFT.
fn diag2(r: &Lft) -> Result<Lft> {
    r.append(r)
}

fn matrix6(scope: &Scope, m: &Option<Matrix6Spec>, key: &str) -> Result<Mat6> {
    let zero = || Value::Number(0.0);
    let mut out: Mat6 = std::array::from_fn(|_| std::array::from_fn(|_| zero()));
    match m {
        None => {}
        Some(Matrix6Spec::Diagonal(d)) => {
            if d.len() != 6 {
                return Err(scope.error(key, format!("expected 6 values, got {}", d.len())));
            }
            for (i, v) in d.iter().enumerate() {
                out[i][i] = super::lower::spec_value(scope, v, &format!("{key}[{i}]"))?;
            }
        }
        Some(Matrix6Spec::Full(rows)) => {
            if rows.len() != 6 {
                return Err(scope.error(key, format!("expected 6 rows, got {}", rows.len())));
            }
            for (i, row) in rows.iter().enumerate() {
                let rk = format!("{key}[{i}]");
                if row.len() != 6 {
                    return Err(scope.error(&rk, format!("expected 6 values, got {}", row.len())));
                }
                for (j, v) in row.iter().enumerate() {
                    out[i][j] = super::lower::spec_value(scope, v, &format!("{rk}[{j}]"))?;
                }
            }
        }
    }
    Ok(out)
}

/// Applies closure `index` to the (square) tree model.
pub(crate) fn apply(
    model: &Lft,
    frames: &Frames,
    scope: &Scope,
    index: usize,
    c: &ClosureSpec,
) -> Result<Lft> {
    let key = format!("closures[{index}]");
    let (ba, _) = scope.body_point(&c.a, &format!("{key}.a"))?;
    let (bb, _) = scope.body_point(&c.b, &format!("{key}.b"))?;
    let joints = frames.loop_joints(ba, bb);
    let position = |bp: &String| {
        frames
            .closure_points
            .get(bp)
            .copied()
            .ok_or_else(|| scope.error(&key, format!("internal: no position for `{bp}`")))
    };
    check_closure_points(
        frames,
        scope,
        &key,
        c,
        (ba, &position(&c.a)?),
        (bb, &position(&c.b)?),
        &joints,
    )?;
    // R6 = diag(R_a^T R_b): b's frame to a's.
    let r_ab = frames.rotation[bb]
        .series(&frames.rotation[ba].transpose()?)?
        .reduce(None)?
        .model;
    let r6 = diag2(&r_ab)?;
    let r6_t = diag2(&r_ab.transpose()?)?;
    let find = |side: &str, name: String| -> Result<usize> {
        let r = if side == "in" {
            model.input_index(&name)
        } else {
            model.output_index(&name)
        };
        r.map_err(|_| scope.error(&key, format!("internal: no channel `{name}`")))
    };
    let idx = |stem: &str, side: &str| -> Result<Vec<usize>> {
        (1..=6)
            .map(|k| find(side, format!("{stem}({k})")))
            .collect()
    };
    let (wa, xa_out) = (
        idx(&format!("{}.W", c.a), "in")?,
        idx(&format!("{}.Xdd", c.a), "out")?,
    );
    let (wb, xb_out) = (
        idx(&format!("{}.W", c.b), "in")?,
        idx(&format!("{}.Xdd", c.b), "out")?,
    );
    let (n, name) = (model.nu(), &c.name);
    match c.kind {
        ClosureKind::Rigid => {
            let dofs = components(scope, &key, c)?.unwrap_or_else(|| (0..6).collect());
            let k = dofs.len();
            let mut s = DMatrix::zeros(k, 6);
            for (row, &d) in dofs.iter().enumerate() {
                s[(row, d)] = 1.0;
            }
            let s_l = Lft::constant(s.clone())?;
            let st = Lft::constant(s.transpose())?;
            // Block inputs [lambda (k); Xdd_a (6); Xdd_b (6)], outputs [r (k); W_a (6); W_b (6)].
            let z = |r: usize, c: usize| Lft::constant(DMatrix::zeros(r, c));
            let minus_s = Lft::constant(-s.clone())?;
            let r_row = z(k, k)?
                .stack_inputs(&minus_s)?
                .stack_inputs(&r6.series(&s_l)?)?;
            let wa_row = st.stack_inputs(&z(6, 6)?)?.stack_inputs(&z(6, 6)?)?;
            let wb_row = st
                .series(&r6_t)?
                .scaled(-1.0)?
                .stack_inputs(&z(6, 6)?)?
                .stack_inputs(&z(6, 6)?)?;
            let block = r_row
                .stack_outputs(&wa_row)?
                .stack_outputs(&wb_row)?
                .reduce(None)?
                .model;
            let mut ins: Vec<String> = dofs
                .iter()
                .map(|&d| format!("{name}.lambda({})", DOFS[d]))
                .collect();
            ins.extend((1..=6).map(|i| format!("{name}.a.Xdd({i})#in")));
            ins.extend((1..=6).map(|i| format!("{name}.b.Xdd({i})#in")));
            let mut outs: Vec<String> = dofs
                .iter()
                .map(|&d| format!("{name}.r({})", DOFS[d]))
                .collect();
            outs.extend((1..=6).map(|i| format!("{name}.W({i})")));
            outs.extend((1..=6).map(|i| format!("{name}.b.W({i})")));
            let block = block.renamed(ins, outs)?;
            let joined = model.append(&block)?;
            let mut conns = Vec::new();
            for i in 0..6 {
                conns.push((wa[i], n + k + i));
                conns.push((wb[i], n + k + 6 + i));
                conns.push((n + k + i, xa_out[i]));
                conns.push((n + k + 6 + i, xb_out[i]));
            }
            let all: Vec<usize> = (0..joined.nu()).collect();
            let connected = joined.connect(&conns, &all, &all)?;
            let pair: Vec<usize> = (n..n + k).collect();
            connected
                .invio(&pair)
                .map_err(|e| redundancy(scope, &key, name, &joints, &connected, &pair, &dofs, e))
        }
        ClosureKind::Spring => {
            let zero = [Value::Number(0.0), Value::Number(0.0), Value::Number(0.0)];
            let data = SpringDamperData {
                center: zero.clone(),
                child_point: zero.clone(),
                parent_point: zero,
                stiffness: matrix6(scope, &c.stiffness, &format!("{key}.stiffness"))?,
                damping: matrix6(scope, &c.damping, &format!("{key}.damping"))?,
            };
            // The components the spring acts on: `dofs`, or those where it has
            // a stiffness or a damping (the others carry no force and need no
            // state).
            let acting = match components(scope, &key, c)? {
                Some(d) => d,
                None => (0..6)
                    .filter(|&i| {
                        let zero = Value::Number(0.0);
                        (0..6).any(|j| {
                            [&data.stiffness, &data.damping]
                                .iter()
                                .any(|m| m[i][j] != zero || m[j][i] != zero)
                        })
                    })
                    .collect(),
            };
            if acting.is_empty() {
                return Err(scope.error(
                    &key,
                    format!("spring closure `{name}` has no stiffness and no damping: it transmits nothing"),
                ));
            }
            let spring = spring_damper_on(name, &data, &acting).map_err(|e| match e {
                Error::Block { reason, .. } => scope.block_error(&key, reason),
                other => scope.error(&key, other.to_string()),
            })?;
            // Spring ports: C = b (twists rotated into a's frame, wrench rotated back), P = a.
            let pre = r6.append(&Lft::constant(DMatrix::identity(6, 6))?)?;
            let post = r6_t.append(&Lft::constant(DMatrix::identity(6, 6))?)?;
            let spring = pre.series(&spring)?.series(&post)?.reduce(None)?.model;
            let mut ins: Vec<String> = (1..=6).map(|i| format!("{name}.b.Xdd({i})#in")).collect();
            ins.extend((1..=6).map(|i| format!("{name}.a.Xdd({i})#in")));
            let mut outs: Vec<String> = (1..=6).map(|i| format!("{name}.b.W({i})")).collect();
            outs.extend((1..=6).map(|i| format!("{name}.W({i})")));
            let spring = spring.renamed(ins, outs)?;
            let joined = model.append(&spring)?;
            let mut conns = Vec::new();
            for i in 0..6 {
                conns.push((wb[i], n + i));
                conns.push((wa[i], n + 6 + i));
                conns.push((n + i, xb_out[i]));
                conns.push((n + 6 + i, xa_out[i]));
            }
            let all: Vec<usize> = (0..joined.nu()).collect();
            joined.connect(&conns, &all, &all)
        }
    }
}

/// The components of a closure's `dofs` (indices into x, y, z, rx, ry, rz),
/// `None` when it gives none.
fn components(scope: &Scope, key: &str, c: &ClosureSpec) -> Result<Option<Vec<usize>>> {
    let Some(d) = &c.dofs else { return Ok(None) };
    if d.is_empty() {
        return Err(scope.error(
            &format!("{key}.dofs"),
            "lists no component (give some of x, y, z, rx, ry, rz, or leave `dofs` out)",
        ));
    }
    let mut out = Vec::with_capacity(d.len());
    for (k, x) in d.iter().enumerate() {
        let i = DOFS.iter().position(|y| y == x).ok_or_else(|| {
            scope.error(
                &format!("{key}.dofs[{k}]"),
                format!("`{x}` is not one of x, y, z, rx, ry, rz"),
            )
        })?;
        if out.contains(&i) {
            return Err(scope.error(&format!("{key}.dofs[{k}]"), format!("`{x}` is given twice")));
        }
        out.push(i);
    }
    Ok(Some(out))
}

/// The error for a singular closure inversion: the components in the null
/// space of the constraint compliance at the nominal.
#[allow(clippy::too_many_arguments)]
fn redundancy(
    scope: &Scope,
    key: &str,
    name: &str,
    joints: &[String],
    model: &Lft,
    pair: &[usize],
    dofs: &[usize],
    cause: Error,
) -> Error {
    let loop_text = if joints.is_empty() {
        String::from("(no joint)")
    } else {
        joints.join(", ")
    };
    let d = model
        .nominal()
        .ok()
        .map(|s| crate::linalg::submatrix(s.d(), pair, pair));
    let redundant: Vec<&str> = match d
        .as_ref()
        .and_then(|d| crate::linalg::svd(d, "closure compliance").ok())
    {
        Some(svd) => {
            let scale = svd.singular_values.first().copied().unwrap_or(0.0);
            let mut comps = Vec::new();
            for (k, sv) in svd.singular_values.iter().enumerate() {
                if *sv <= 1e-9 * scale {
                    for (j, &dof) in dofs.iter().enumerate() {
                        if svd.v[(j, k)].abs() > 1e-6 && !comps.contains(&DOFS[dof]) {
                            comps.push(DOFS[dof]);
                        }
                    }
                }
            }
            comps
        }
        None => Vec::new(),
    };
    if redundant.is_empty() {
        return scope.error(
            key,
            format!("closure `{name}` (loop through joints {loop_text}) cannot be solved: {cause}"),
        );
    }
    scope.error(key, format!("closure `{name}` (loop through joints {loop_text}): components {} are redundant (the joints of the loop already fix them); remove them from `dofs`", redundant.join(", ")))
}
