//! Assembly: a model description becomes one LFT model with named channels.
//!
//! Validation first ([`crate::spec::validate`]), then the joint tree is
//! assembled bottom up ([`tree`]), then the description's inputs and outputs
//! are picked from the tree's channels, integrators added for rates and
//! angles, and the Delta structure reduced.

mod closure;
mod lower;
mod superelement;
mod tree;

use std::path::Path;

use indexmap::IndexMap;
use nalgebra::DMatrix;

use crate::error::{Error, Result};
use crate::lft::{Lft, Parameter};
use crate::linsys::{StateSpace, Unit};
use crate::spec::kinds::Body;
use crate::spec::scope::Scope;
use crate::spec::validate;
use crate::spec::{BodyKind, ModelSpec};
use superelement::Superelement;
use tree::Tree;

/// An assembled model.
#[derive(Debug, Clone)]
pub struct Model {
    /// Model name.
    pub name: String,
    /// The parameterised model: inputs and outputs as listed in the description.
    pub lft: Lft,
    /// Every declared parameter, in order, then the frequency parameters
    /// of the superelements (a parameter the model turns out not to depend
    /// on has no block in `lft`).
    pub parameters: Vec<Parameter>,
    /// Non-fatal remarks (e.g. an axis normalised).
    pub warnings: Vec<String>,
}

impl Model {
    /// A model that is one constant state-space system (no parameters, no
    /// Delta block): e.g. a reduced model read back from JSON
    /// ([`crate::io::state_space`]), so that the model commands and the
    /// code generators take it like an assembled one.
    pub fn from_state_space(name: &str, sys: StateSpace) -> Model {
        Model {
            name: name.to_string(),
            lft: Lft::from(sys),
            parameters: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// The LFT with the parameters `values` (physical values) fixed. Names
    /// must be declared parameters and values inside their ranges; a
    /// parameter the model does not depend on is checked and ignored.
    pub fn substitute(&self, values: &[(&str, f64)]) -> Result<Lft> {
        self.lft.substitute(&self.values_in_lft(values)?)
    }

    /// The plain model at physical parameter values (unlisted parameters
    /// at their nominal) and its exact derivatives with respect to every
    /// declared parameter, in the order of `parameters`: `dA / dp`, ... per
    /// unit of the parameter (SI; per radian for an angle), zero for a
    /// parameter the model does not depend on. Names and values are
    /// checked as by [`substitute`](Self::substitute); see
    /// [`Lft::eval_with_sensitivities`] for the formula.
    pub fn eval_with_sensitivities(
        &self,
        values: &[(&str, f64)],
    ) -> Result<(StateSpace, Vec<StateSpace>)> {
        let (sys, per_block) = self
            .lft
            .eval_with_sensitivities(&self.values_in_lft(values)?)?;
        let blocks = self.lft.blocks();
        let per_parameter = self
            .parameters
            .iter()
            .map(
                |p| match blocks.iter().position(|b| b.parameter.name() == p.name()) {
                    Some(k) => per_block[k].clone(),
                    None => crate::lft::zero_derivative(&sys),
                },
            )
            .collect();
        Ok((sys, per_parameter))
    }

    /// The values of parameters the LFT depends on, after checking that
    /// every name is a declared parameter and every value inside its range.
    fn values_in_lft<'a>(&self, values: &[(&'a str, f64)]) -> Result<Vec<(&'a str, f64)>> {
        let mut kept = Vec::new();
        for &(name, value) in values {
            let p = self
                .parameters
                .iter()
                .find(|p| p.name() == name)
                .ok_or_else(|| crate::Error::Parameter {
                    name: name.to_string(),
                    reason: format!(
                        "not a parameter of model `{}` (parameters: {}){}",
                        self.name,
                        self.parameters
                            .iter()
                            .map(|p| p.name())
                            .collect::<Vec<_>>()
                            .join(", "),
                        crate::names::did_you_mean(name, self.parameters.iter().map(|p| p.name()))
                    ),
                })?;
            p.normalise(value)?;
            if self.lft.blocks().iter().any(|b| b.parameter.name() == name) {
                kept.push((name, value));
            }
        }
        Ok(kept)
    }

    /// Occurrences of a declared parameter in the model (0 if it does not depend on it).
    pub fn occurrences(&self, name: &str) -> usize {
        self.lft
            .blocks()
            .iter()
            .find(|b| b.parameter.name() == name)
            .map_or(0, |b| b.occurrences)
    }
}

/// Reads, validates and assembles a model file (TOML, or JSON by extension).
pub fn load(path: &Path) -> Result<Model> {
    let spec = ModelSpec::load(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    build(&spec, &path.display().to_string(), dir)
}

const DOFS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// Validates and assembles a description; `file` names it in errors and
/// `dir` is where its relative paths (NASTRAN files) start.
pub fn build(spec: &ModelSpec, file: &str, dir: &Path) -> Result<Model> {
    let (scope, topology) = validate::validate(spec, file)?;
    if spec.inputs.is_empty() || spec.outputs.is_empty() {
        return Err(scope.error(
            if spec.inputs.is_empty() {
                "inputs"
            } else {
                "outputs"
            },
            "the model needs at least one input and one output",
        ));
    }
    let base = &spec.base;
    let base_kind = topology.bodies.get(&base.body).map(Body::kind);
    let rigid_free_base = base.free && base_kind == Some(BodyKind::Rigid);
    let superelements = superelements(spec, &scope, &topology, dir)?;

    // Points that carry external channels, per body (the base point of a
    // rigid free base always: it is where the inverse model is taken).
    let mut ext_points: IndexMap<String, Vec<String>> = IndexMap::new();
    let mut add = |bp: &str, key: &str| -> Result<()> {
        let (b, p) = scope.body_point(bp, key)?;
        let list = ext_points.entry(b.to_string()).or_default();
        if !list.iter().any(|x| x == p) {
            list.push(p.to_string());
        }
        Ok(())
    };
    if rigid_free_base {
        add(&format!("{}.{}", base.body, base.point), "base")?;
    }
    for (k, i) in spec.inputs.iter().enumerate() {
        if let Some(p) = i.wrench.as_ref().or(i.force.as_ref()) {
            add(p, &format!("inputs[{k}]"))?;
        }
    }
    for (k, o) in spec.outputs.iter().enumerate() {
        if let Some(p) = o.accel.as_ref().or(o.rate.as_ref()).or(o.attitude.as_ref()) {
            add(p, &format!("outputs[{k}]"))?;
        }
    }
    for (k, c) in spec.closures.iter().enumerate() {
        add(&c.a, &format!("closures[{k}].a"))?;
        add(&c.b, &format!("closures[{k}].b"))?;
    }
    // The base point of a non-rigid free base is its inverted parent port,
    // not an extra port (a clamped base keeps it: its channels are those of
    // the clamp, no motion and a wrench taken by the clamp).
    if base.free && !rigid_free_base {
        if let Some(list) = ext_points.get_mut(&base.body) {
            list.retain(|p| *p != base.point);
        }
    }
    let wrench_joints = spec
        .outputs
        .iter()
        .filter_map(|o| o.wrench.clone())
        .filter(|w| spec.joints.contains_key(w))
        .collect();
    let slosh_outputs = spec
        .outputs
        .iter()
        .filter_map(|o| o.slosh.clone())
        .collect();
    let mut tree = Tree {
        spec,
        scope: &scope,
        bodies: &topology.bodies,
        superelements: &superelements,
        ext_points,
        wrench_joints,
        slosh_outputs,
        warnings: Vec::new(),
    };

    let root = if rigid_free_base {
        tree.subtree(&base.body, None)?
    } else {
        let sub = tree.subtree(&base.body, Some(&base.point))?;
        let n = sub.nu();
        if base.free {
            // Invert the parent port: the wrench it takes is then the one the
            // body applies on its (absent) parent; the external wrench applied
            // on the base is its opposite.
            let inverted = sub.invio(&(n - 6..n).collect::<Vec<_>>()).map_err(|e| {
                scope.error(
                    "base",
                    format!(
                        "the free base `{}` cannot be inverted at `{}`: {e}",
                        base.body, base.point
                    ),
                )
            })?;
            let mut sign = DMatrix::identity(n, n);
            for k in n - 6..n {
                sign[(k, k)] = -1.0;
            }
            let flipped = Lft::constant(sign)?.series(&inverted)?;
            // The product takes its input names from the sign matrix: the
            // tree's names are the inverted model's.
            let mut inputs = inverted.inputs().to_vec();
            let mut outputs = inverted.outputs().to_vec();
            for k in 0..6 {
                inputs[n - 6 + k] = format!("{}.{}.W({})", base.body, base.point, k + 1);
                outputs[n - 6 + k] = format!("{}.{}.Xdd({})", base.body, base.point, k + 1);
            }
            flipped.renamed(inputs, outputs)?
        } else {
            // Clamped: the base does not move; its reaction is not an output.
            let kept: Vec<usize> = (0..n - 6).collect();
            if kept.is_empty() {
                return Err(scope.error(
                    "base",
                    "a clamped base with nothing attached has no channels",
                ));
            }
            sub.select(&kept, &kept)?
        }
    };
    let mut warnings = topology.warnings.clone();
    warnings.append(&mut tree.warnings);
    let mut root = root;
    if !spec.closures.is_empty() {
        let frames = closure::Frames::new(spec, &scope, &topology.order, &|body, point| {
            tree.point_nominal(body, point)
        })?;
        for (i, c) in spec.closures.iter().enumerate() {
            root = closure::apply(&root, &frames, &scope, i, c)?.qualified_states(&c.name);
        }
    }
    let lft = select_channels(spec, &scope, &root)?
        .reduce(None)?
        .model
        .balanced_loop();
    // The declared parameters, then the frequency parameters of the
    // superelements in body order and by mode (SUPERELEMENTS.md section 5).
    let parameters = scope
        .parameters()
        .cloned()
        .chain(superelements.values().flat_map(|s| s.parameters.clone()))
        .collect();
    Ok(Model {
        name: spec.name.clone(),
        lft,
        parameters,
        warnings,
    })
}

/// The data of every superelement body, clamped at its parent point (its
/// joint's child point, or the base point).
fn superelements(
    spec: &ModelSpec,
    scope: &Scope,
    topology: &validate::Topology,
    dir: &Path,
) -> Result<IndexMap<String, Superelement>> {
    let mut out = IndexMap::new();
    let mut errors = Vec::new();
    for (name, body) in &topology.bodies {
        let parent = match topology.joint_of.get(name) {
            Some(j) => validate::split_point(&spec.joints[j].child).map(|(_, p)| p),
            None => Some(spec.base.point.as_str()),
        };
        let Some(parent) = parent else { continue };
        match superelement::compute(scope, name, body, parent, dir) {
            Ok(Some(s)) => {
                out.insert(name.clone(), s);
            }
            Ok(None) => {}
            Err(e) => errors.push(e),
        }
    }
    match Error::collect(errors) {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// Picks the description's inputs and outputs from the tree's channels, in
/// order, with integrators for rates and angles.
fn select_channels(spec: &ModelSpec, scope: &Scope, root: &Lft) -> Result<Lft> {
    let find_in = |name: &str, key: &str| {
        root.input_index(name)
            .map_err(|_| scope.error(key, format!("internal: no channel `{name}`")))
    };
    let find_out = |name: &str, key: &str| {
        root.output_index(name)
            .map_err(|_| scope.error(key, format!("internal: no channel `{name}`")))
    };
    let six = |stem: &str| -> Vec<String> { (1..=6).map(|k| format!("{stem}({k})")).collect() };
    // Each channel's unit goes with its name (input_units, output_units).
    let (mut inputs, mut input_names, mut input_units) = (Vec::new(), Vec::new(), Vec::new());
    for (i, inp) in spec.inputs.iter().enumerate() {
        let key = format!("inputs[{i}]");
        if let Some(p) = &inp.wrench {
            for (k, n) in six(&format!("{p}.W")).iter().enumerate() {
                inputs.push(find_in(n, &key)?);
                input_names.push(format!("{}({})", inp.name, k + 1));
            }
            input_units.extend(Unit::wrench());
        } else if let Some(j) = &inp.torque {
            inputs.push(find_in(&format!("{j}.Cm"), &key)?);
            input_names.push(inp.name.clone());
            input_units.push(Unit::NewtonMetre);
        } else if let Some(p) = &inp.force {
            for (k, dof) in inp.dofs.iter().flatten().enumerate() {
                let c = DOFS.iter().position(|d| d == dof).ok_or_else(|| {
                    scope.error(
                        &format!("{key}.dofs[{k}]"),
                        format!("`{dof}` is not one of x, y, z, rx, ry, rz"),
                    )
                })?;
                inputs.push(find_in(&format!("{p}.W({})", c + 1), &key)?);
                input_names.push(format!("{}({dof})", inp.name));
                input_units.push(Unit::wrench()[c]);
            }
        }
    }
    // (channel, integrations) per output channel.
    let (mut outputs, mut output_names, mut output_units) = (Vec::new(), Vec::new(), Vec::new());
    for (i, out) in spec.outputs.iter().enumerate() {
        let key = format!("outputs[{i}]");
        let point = out
            .accel
            .as_ref()
            .map(|p| (p, 0))
            .or(out.rate.as_ref().map(|p| (p, 1)))
            .or(out.attitude.as_ref().map(|p| (p, 2)));
        let joint = out
            .joint_accel
            .as_ref()
            .map(|j| (j, 0))
            .or(out.joint_rate.as_ref().map(|j| (j, 1)))
            .or(out.joint_angle.as_ref().map(|j| (j, 2)));
        if let Some((p, order)) = point {
            for (k, n) in six(&format!("{p}.Xdd")).iter().enumerate() {
                outputs.push((find_out(n, &key)?, order));
                output_names.push(format!("{}({})", out.name, k + 1));
            }
            output_units.extend(Unit::motion(order));
        } else if let Some((j, order)) = joint {
            outputs.push((find_out(&format!("{j}.thdd"), &key)?, order));
            output_names.push(out.name.clone());
            output_units.push(Unit::joint_motion(order));
        } else if let Some(b) = &out.slosh {
            outputs.push((find_out(&format!("{b}.d"), &key)?, 0));
            output_names.push(out.name.clone());
            // The slosh mass's displacement along its direction.
            output_units.push(Unit::Metre);
        } else if let Some(j) = &out.wrench {
            for (k, n) in six(&format!("{j}.W")).iter().enumerate() {
                outputs.push((find_out(n, &key)?, 0));
                output_names.push(format!("{}({})", out.name, k + 1));
            }
            output_units.extend(Unit::wrench());
        }
    }
    let picked = root.select(
        &inputs,
        &outputs.iter().map(|(c, _)| *c).collect::<Vec<_>>(),
    )?;
    let integrated = if outputs.iter().all(|(_, order)| *order == 0) {
        picked
    } else {
        picked.series(&Lft::from(integrators(
            &outputs.iter().map(|(_, o)| *o).collect::<Vec<_>>(),
            picked.outputs(),
        )?))?
    };
    integrated
        .renamed(input_names, output_names)?
        .with_units(input_units, output_units)
}

/// A diagonal system passing each channel through `order` integrators (0, 1
/// or 2). `channels` are the names of the channels integrated
/// (`body.point.Xdd(k)`, `joint.thdd`); the states are named after the
/// point or joint, `<point>.<k>` / `<joint>.<k>`, with `k` counting that
/// owner's integrator states from 1 in output order (for a double
/// integration: the angle, then the rate).
fn integrators(orders: &[usize], channels: &[String]) -> Result<StateSpace> {
    let n: usize = orders.iter().sum();
    let mut per_owner: IndexMap<&str, usize> = IndexMap::new();
    let mut states = Vec::with_capacity(n);
    for (&order, channel) in orders.iter().zip(channels) {
        let owner = channel
            .rsplit_once('.')
            .map_or(channel.as_str(), |(o, _)| o);
        let count = per_owner.entry(owner).or_default();
        for _ in 0..order {
            *count += 1;
            states.push(format!("{owner}.{count}"));
        }
    }
    let m = orders.len();
    let (mut a, mut b, mut c, mut d) = (
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, m),
        DMatrix::zeros(m, n),
        DMatrix::zeros(m, m),
    );
    let mut x = 0;
    for (k, &order) in orders.iter().enumerate() {
        match order {
            0 => d[(k, k)] = 1.0,
            _ => {
                // Chain: x_last' = u, x_{i}' = x_{i+1}; the output is the first.
                b[(x + order - 1, k)] = 1.0;
                for i in 0..order - 1 {
                    a[(x + i, x + i + 1)] = 1.0;
                }
                c[(k, x)] = 1.0;
                x += order;
            }
        }
    }
    StateSpace::new(a, b, c, d)?.with_state_names(states)
}
