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
//! spring closure is the 6-DOF spring-damper between the two points.

use indexmap::IndexMap;
use nalgebra::{DMatrix, Matrix3, Vector3};

use crate::blocks::rotation::rotation3;
use crate::blocks::spring_damper::{spring_damper, Mat6, SpringDamperData};
use crate::blocks::{Angle, UnitAxis};
use crate::error::{Error, Result};
use crate::lft::{Lft, Value};
use crate::spec::scope::Scope;
use crate::spec::validate::{rotation_matrix, split_point};
use crate::spec::{ClosureKind, ClosureSpec, JointKind, Matrix6Spec, ModelSpec};

const DOFS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// Orientation of every body relative to the base (`R_base,body`, an LFT in
/// the joint angles) and its origin at the nominal (m, base frame).
pub(crate) struct Frames {
    rotation: IndexMap<String, Lft>,
    origin: IndexMap<String, Vector3<f64>>,
    nominal: IndexMap<String, Matrix3<f64>>,
    parent: IndexMap<String, (String, String)>, // body -> (parent body, joint)
}

fn point(spec: &ModelSpec, scope: &Scope, body: &str, p: &str) -> Result<Vector3<f64>> {
    let v = spec.bodies[body].points.get(p).ok_or_else(|| {
        scope.error(
            &format!("bodies.{body}.points"),
            format!("point `{p}` needs coordinates"),
        )
    })?;
    let x = scope
        .numbers(v, 3, &format!("bodies.{body}.points.{p}"))
        .map_err(|_| {
            scope.error(
                &format!("bodies.{body}.points.{p}"),
                "a closure point must have constant coordinates",
            )
        })?;
    Ok(Vector3::new(x[0], x[1], x[2]))
}

impl Frames {
    pub fn new(spec: &ModelSpec, scope: &Scope, order: &[String]) -> Result<Frames> {
        let mut f = Frames {
            rotation: IndexMap::new(),
            origin: IndexMap::new(),
            nominal: IndexMap::new(),
            parent: IndexMap::new(),
        };
        let base = &order[0];
        f.rotation
            .insert(base.clone(), Lft::constant(DMatrix::identity(3, 3))?);
        f.origin.insert(base.clone(), Vector3::zeros());
        f.nominal.insert(base.clone(), Matrix3::identity());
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
            let (rel, rel_nominal) = match joint.kind {
                JointKind::Clamped => (Lft::constant(dm(&r0))?, r0),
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
                    let nominal = crate::blocks::rotation::dcm(&axis, angle.nominal()) * r0;
                    (
                        Lft::constant(dm(&r0))?.series(&rot)?.reduce(None)?.model,
                        nominal,
                    )
                }
            };
            // R_base,child = R_base,parent P, P = Rot(v, theta) R0 (the LFT product applies R0 first).
            let r = rel.series(&f.rotation[pb])?.reduce(None)?.model;
            let rn = f.nominal[pb] * rel_nominal;
            let origin = f.origin[pb] + f.nominal[pb] * point(spec, scope, pb, pp)?
                - rn * point(spec, scope, body, cp)?;
            f.rotation.insert(body.clone(), r);
            f.nominal.insert(body.clone(), rn);
            f.origin.insert(body.clone(), origin);
            f.parent
                .insert(body.clone(), (pb.to_string(), jname.clone()));
        }
        Ok(f)
    }

    /// Joints on the tree path between two bodies.
    fn loop_joints(&self, a: &str, b: &str) -> Vec<String> {
        let ancestors = |start: &str| -> Vec<(String, Option<String>)> {
            let mut out = vec![(start.to_string(), None)];
            let mut x = start.to_string();
            while let Some((p, j)) = self.parent.get(&x) {
                out.push((p.clone(), Some(j.clone())));
                x = p.clone();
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
            for (i, v) in scope.values(d, 6, key)?.into_iter().enumerate() {
                out[i][i] = v;
            }
        }
        Some(Matrix6Spec::Full(rows)) => {
            if rows.len() != 6 {
                return Err(scope.error(key, format!("expected 6 rows, got {}", rows.len())));
            }
            for (i, row) in rows.iter().enumerate() {
                for (j, v) in scope
                    .values(row, 6, &format!("{key}[{i}]"))?
                    .into_iter()
                    .enumerate()
                {
                    out[i][j] = v;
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
    spec: &ModelSpec,
    scope: &Scope,
    index: usize,
    c: &ClosureSpec,
) -> Result<Lft> {
    let key = format!("closures[{index}]");
    let (ba, pa) = scope.body_point(&c.a, &format!("{key}.a"))?;
    let (bb, pb) = scope.body_point(&c.b, &format!("{key}.b"))?;
    let joints = frames.loop_joints(ba, bb);
    // The two points must coincide at the nominal configuration.
    let xa = frames.origin[ba] + frames.nominal[ba] * point(spec, scope, ba, pa)?;
    let xb = frames.origin[bb] + frames.nominal[bb] * point(spec, scope, bb, pb)?;
    let gap = (xa - xb).norm();
    if gap > 1e-6 * (1.0 + xa.norm()) {
        return Err(scope.error(&key, format!("`{}` and `{}` are {gap:.6e} m apart at the nominal configuration; a closure joins coincident points", c.a, c.b)));
    }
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
            let dofs: Vec<usize> = match &c.dofs {
                None => (0..6).collect(),
                Some(d) => d
                    .iter()
                    .map(|x| {
                        DOFS.iter().position(|y| y == x).ok_or_else(|| {
                            scope.error(&format!("{key}.dofs"), format!("unknown component `{x}`"))
                        })
                    })
                    .collect::<Result<_>>()?,
            };
            let k = dofs.len();
            if k == 0 {
                return Err(scope.error(
                    &format!("{key}.dofs"),
                    "a rigid closure constrains at least one component",
                ));
            }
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
            let spring =
                spring_damper(name, &data).map_err(|e| scope.error(&key, e.to_string()))?;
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
