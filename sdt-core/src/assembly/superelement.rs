//! The modal data of the superelement bodies (beam, plate, NASTRAN),
//! computed once when the model is built, before the tree is walked, and
//! their frequency parameters (`freq_uncertainty_percent`,
//! SUPERELEMENTS.md section 5).
//!
//! Each superelement ends in the data of the one flexible N-port block,
//! with every point of the body as a child port; the tree then keeps the
//! ports it uses ([`Superelement::with_ports`]).

use std::path::Path;

use indexmap::IndexMap;
use nalgebra::Vector3;

use super::lower;
use crate::blocks::beam::{beam_body_data, BeamData, Elasticity};
use crate::blocks::flexible::{FlexibleBodyData, Tolerances};
use crate::blocks::plate::{plate_body_data, PlateData};
use crate::blocks::superelement::ModalDamping;
use crate::error::Result;
use crate::io::nastran::bdf::Bdf;
use crate::io::nastran::body::{nastran_body_data, NastranOptions, NASTRAN_TOLERANCES};
use crate::io::nastran::f06;
use crate::lft::{Parameter, Range, Value};
use crate::spec::kinds::{frequency_parameter, Body, PerMode, Shear};
use crate::spec::scope::{Quantity, Scope};

/// A superelement's data, with every point as a child port.
#[derive(Debug, Clone)]
pub(crate) struct Superelement {
    /// The parent point's name.
    parent: String,
    /// The flexible-body data (children: every point but the parent).
    data: FlexibleBodyData,
    /// The position of every point, body frame, m.
    points: IndexMap<String, Vector3<f64>>,
    /// The admissibility tolerances of its data (those of printed data
    /// for a NASTRAN body).
    pub tolerances: Tolerances,
    /// The frequency parameters `w_<body>_<j>` it adds, by mode.
    pub parameters: Vec<Parameter>,
}

impl Superelement {
    /// The position of `point` (m, body frame).
    pub fn point(&self, scope: &Scope, body: &str, point: &str) -> Result<Vector3<f64>> {
        self.points.get(point).copied().ok_or_else(|| {
            scope.error(
                &format!("bodies.{body}"),
                format!("`{body}` has no point `{point}`"),
            )
        })
    }

    /// The block data with child ports `ports` (port name, point), in that
    /// order, and the parent port at `parent`.
    pub fn with_ports(
        &self,
        scope: &Scope,
        body: &str,
        parent: &str,
        ports: &[(String, String)],
    ) -> Result<FlexibleBodyData> {
        let key = format!("bodies.{body}");
        if parent != self.parent {
            return Err(scope.error(
                &key,
                format!(
                    "internal: the modes were computed clamped at `{}`, not `{parent}`",
                    self.parent
                ),
            ));
        }
        // A port at the parent point itself (a body hung where the
        // superelement is clamped, e.g. a joint at the free base of a
        // beam) moves with the parent port: every mode shape is zero there.
        let mut index = Vec::with_capacity(ports.len());
        for (_, point) in ports {
            if *point == self.parent {
                index.push(None);
                continue;
            }
            let i = self
                .data
                .children
                .iter()
                .position(|(name, _)| name == point)
                .ok_or_else(|| scope.error(&key, format!("`{point}` is not a port of `{body}`")))?;
            index.push(Some(i));
        }
        let mut data = self.data.clone();
        data.children = ports
            .iter()
            .zip(&index)
            .map(|((port, _), i)| match i {
                Some(i) => (port.clone(), self.data.children[*i].1.clone()),
                None => (port.clone(), self.data.parent.clone()),
            })
            .collect();
        let zero = || std::array::from_fn(|_| Value::from(0.0));
        for (mode, full) in data.modes.iter_mut().zip(&self.data.modes) {
            mode.shapes = index
                .iter()
                .map(|i| i.map_or_else(zero, |i| full.shapes[i].clone()))
                .collect();
        }
        Ok(data)
    }
}

/// The superelement data of body `name` clamped at `parent` (its joint's
/// child point, or the base point), `None` for other kinds; `dir` is where
/// the model file's relative paths start.
pub(crate) fn compute(
    scope: &Scope,
    name: &str,
    body: &Body,
    parent: &str,
    dir: &Path,
) -> Result<Option<Superelement>> {
    let key = format!("bodies.{name}");
    let in_key = |e: crate::Error| -> crate::Error {
        match e {
            crate::Error::Block { reason, .. } => scope.block_error(&key, reason),
            other => other,
        }
    };
    let mut tolerances = Tolerances::default();
    let (data, points) = match body {
        Body::Beam(b) => {
            if parent != "P" {
                return Err(scope.error(
                    &key,
                    format!("a beam hangs from its point P (x = 0), not `{parent}`: its modes are clamped there"),
                ));
            }
            let data = BeamData {
                length: b.length,
                section: b.section,
                density: b.density,
                young: b.young,
                elasticity: match b.shear {
                    Shear::Poisson(nu) => Elasticity::Poisson(nu),
                    Shear::Modulus(g) => Elasticity::Shear(g),
                },
                iy: b.iy,
                iz: b.iz,
                torsion_constant: b.torsion_constant,
                damping: damping(scope, &b.damping)?,
                elements: b.elements,
                modes: b.modes,
            };
            let data = beam_body_data(name, &data).map_err(in_key)?;
            let points = IndexMap::from([
                ("P".to_string(), Vector3::zeros()),
                ("C".to_string(), Vector3::new(b.length, 0.0, 0.0)),
            ]);
            (data, points)
        }
        Body::Plate(p) => {
            let at = |point: &str| {
                p.points.get(point).copied().ok_or_else(|| {
                    scope.error(&key, format!("`{point}` is not a point of the plate"))
                })
            };
            let data = PlateData {
                length: p.length,
                width: p.width,
                thickness: p.thickness,
                density: p.density,
                young: p.young,
                poisson: p.poisson,
                damping: damping(scope, &p.damping)?,
                parent: at(parent)?,
                children: p
                    .points
                    .iter()
                    .filter(|(n, _)| *n != parent)
                    .map(|(n, x)| (n.clone(), *x))
                    .collect(),
                mesh: p.mesh,
                clamped_edge: p.clamped_edge,
                modes: p.modes,
            };
            let data = plate_body_data(name, &data).map_err(in_key)?;
            let points = p
                .points
                .iter()
                .map(|(n, x)| (n.clone(), Vector3::new(x[0], x[1], 0.0)))
                .collect();
            (data, points)
        }
        Body::Nastran(n) => {
            if parent != n.parent_point {
                return Err(scope.error(
                    &key,
                    format!(
                        "a NASTRAN body hangs from its parent_point `{}` (GRID {}), not `{parent}`",
                        n.parent_point, n.parent_grid
                    ),
                ));
            }
            let f06 = f06::read(&dir.join(&n.f06), Some(n.parent_grid))
                .map_err(|e| scope.error(&format!("{key}.f06"), e.to_string()))?;
            let bdf = n
                .bdf
                .as_ref()
                .map(|b| Bdf::read(&dir.join(b)))
                .transpose()
                .map_err(|e| scope.error(&format!("{key}.bdf"), e.to_string()))?;
            let options = NastranOptions {
                parent_grid: n.parent_grid,
                children: n.child_grids.iter().map(|(p, g)| (p.clone(), *g)).collect(),
                modes: n.modes,
                damping: damping(scope, &n.damping)?,
                length_scale: n.length_scale,
                mass_scale: n.mass_scale,
            };
            let data = nastran_body_data(name, &f06, bdf.as_ref(), &options).map_err(in_key)?;
            tolerances = NASTRAN_TOLERANCES;
            // The grid positions are numbers (read from the .bdf).
            let number = |v: &[Value; 3]| -> Result<Vector3<f64>> {
                Ok(Vector3::new(
                    v[0].nominal()?,
                    v[1].nominal()?,
                    v[2].nominal()?,
                ))
            };
            let mut points = IndexMap::from([(n.parent_point.clone(), number(&data.parent)?)]);
            for (c, x) in &data.children {
                points.insert(c.clone(), number(x)?);
            }
            (data, points)
        }
        _ => return Ok(None),
    };
    let mut se = Superelement {
        parent: parent.to_string(),
        data,
        points,
        tolerances,
        parameters: Vec::new(),
    };
    if let Some(p) = body.freq_uncertainty() {
        se.parameters = frequency_parameters(scope, name, &mut se.data, p)?;
    }
    Ok(Some(se))
}

/// The damping ratios as block values.
fn damping(scope: &Scope, d: &PerMode<Quantity>) -> Result<ModalDamping> {
    Ok(match d {
        PerMode::Common(q) => ModalDamping::Common(lower::value(scope, q)?),
        PerMode::Each(list) => ModalDamping::PerMode(
            list.iter()
                .map(|q| lower::value(scope, q))
                .collect::<Result<_>>()?,
        ),
    })
}

/// Makes the frequency of each kept mode `j` with a nonzero percentage a
/// parameter `w_<body>_<j>` (nominal: the computed frequency, range: the
/// percentage), and returns them in mode order.
fn frequency_parameters(
    scope: &Scope,
    body: &str,
    data: &mut FlexibleBodyData,
    percent: &PerMode<f64>,
) -> Result<Vec<Parameter>> {
    let key = format!("bodies.{body}.freq_uncertainty_percent");
    let kept = data.modes.len();
    if let Some(n) = percent.list_len() {
        if n != kept {
            return Err(scope.error(
                &key,
                format!("{n} percentages for {kept} kept modes (give one, or one per kept mode)"),
            ));
        }
    }
    let mut out = Vec::new();
    for (j, mode) in data.modes.iter_mut().enumerate() {
        let p = percent.get(j).unwrap_or(0.0);
        if p == 0.0 {
            continue;
        }
        let Value::Number(omega) = mode.omega else {
            return Err(scope.error(&key, "internal: a computed frequency is not a number"));
        };
        let name = frequency_parameter(body, j + 1);
        let parameter = Parameter::new(&name, omega, Range::Percent(p))
            .map_err(|e| scope.error(&key, e.to_string()))?;
        mode.omega = Value::from(&parameter);
        out.push(parameter);
    }
    Ok(out)
}
