//! Multi-port rigid body and massless connection body (BLOCKS.md section 3).
//!
//! Every point is given from the body's reference point `O`; the transports
//! go through `O` (`tau_{Pi G} = tau_{Pi O} tau_{O G}`), so that a
//! parametric coordinate of a port or of the centre of mass enters only the
//! `tau` of that point. The mass enters `D_G = diag(m I3, J_G)` once per
//! translation axis (3 occurrences) and each inertia entry once.
//!
//! Also holds `negated`, the negation of a vector of values, shared by the
//! other block files.

use nalgebra::DMatrix;

use super::{
    accel_names, block_error, check_inertia_values, check_point, check_positive, vec3,
    wrench_names, Mat3, Vec3,
};
use crate::error::Result;
use crate::kinematics::{difference, placed_identity, tau_lft};
use crate::lft::{matrix, Lft, Value};

/// Data of a multi-port rigid body, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBodyData {
    /// Mass `m`, kg.
    pub mass: Value,
    /// Inertia `J_G` at the centre of mass `G`, body frame, kg m^2.
    pub inertia: Mat3,
    /// Vector `OG` from the reference point `O` to the centre of mass, m.
    pub com: Vec3,
    /// Ports: name and vector `O Pi` from `O` to the port point, m.
    pub ports: Vec<(String, Vec3)>,
}

impl RigidBodyData {
    /// Checks the data of block `block` with port `parent` the parent port
    /// (`None`: every port a child): a positive mass over its range, an
    /// admissible inertia, a finite centre of mass, the ports as
    /// `check_ports` requires.
    pub(crate) fn validate(&self, block: &str, parent: Option<usize>) -> Result<()> {
        check_positive(block, "mass", &self.mass)?;
        check_inertia_values(block, &self.inertia)?;
        check_point(block, "centre of mass", &self.com)?;
        check_ports(block, &self.ports, parent)
    }
}

/// At least one port, unique names, finite coordinates, a parent index in range.
fn check_ports(block: &str, ports: &[(String, Vec3)], parent: Option<usize>) -> Result<()> {
    if ports.is_empty() {
        return Err(block_error(block, "a body needs at least one port"));
    }
    for (i, (name, point)) in ports.iter().enumerate() {
        if name.is_empty() {
            return Err(block_error(block, format!("port {i} has an empty name")));
        }
        if ports[..i].iter().any(|(n, _)| n == name) {
            return Err(block_error(block, format!("duplicate port name `{name}`")));
        }
        check_point(block, &format!("port `{name}`"), point)?;
    }
    if let Some(j) = parent {
        if j >= ports.len() {
            return Err(block_error(
                block,
                format!("parent port index {j} out of range ({} ports)", ports.len()),
            ));
        }
    }
    Ok(())
}

/// A multi-port rigid body.
///
/// `parent = None`: the inverse model, every port a child port (inputs
/// `W_{./b,Pi}`, outputs `Xdd_Pi`):
/// `Xdd_G = D_G^-1 sum_i tau_{Pi G}^T W_i`, `Xdd_Pi = tau_{Pi G} Xdd_G`.
///
/// `parent = Some(j)`: port `j` is the parent port (input `Xdd_Pj`, output
/// `W_{b/.,Pj} = -D_Pj Xdd_Pj + sum_{i != j} tau_{Pi Pj}^T W_i`), the others
/// follow rigidly, `Xdd_Pi = tau_{Pi Pj} Xdd_Pj`. Built directly (not as the
/// `invio` of the inverse model), so the mass occurs 3 times and each
/// inertia entry once.
///
/// Channels: the ports in declaration order, port `j`'s channels where the
/// port was declared; names `block.port.W(k)` / `block.port.Xdd(k)`.
pub fn rigid_body(block: &str, data: &RigidBodyData, parent: Option<usize>) -> Result<Lft> {
    data.validate(block, parent)?;
    let d_g = model_at_com(&data.mass, &data.inertia)?;
    let model = match parent {
        None => inverse_model(&d_g, &data.com, &data.ports)?,
        Some(j) => {
            // D_O = tau_GO^T D_G tau_GO: the rigid model at O, then moved to Pj
            // by the parent-port transport.
            let t_go = tau_lft(&negated(&data.com)?)?;
            let d_o = (t_go.transpose()? * &d_g * &t_go).build()?;
            transported(Some(&d_o), &data.ports, j)?
        }
    };
    finish(block, model, &data.ports, parent)
}

/// A massless connection body (static): parent port `parent`, the others
/// child ports, `Xdd_Pi = tau_{Pi Pj} Xdd_Pj`,
/// `W_{b/.,Pj} = sum_{i != j} tau_{Pi Pj}^T W_i`. `ports`: name and vector
/// from the body's reference point to the port, m. Channels as for
/// [`rigid_body`].
pub fn massless_body(block: &str, ports: &[(String, Vec3)], parent: usize) -> Result<Lft> {
    check_ports(block, ports, Some(parent))?;
    let model = transported(None, ports, parent)?;
    finish(block, model, ports, Some(parent))
}

/// `D_G = diag(m I3, J_G)` as a 6x6 static LFT.
fn model_at_com(mass: &Value, inertia: &Mat3) -> Result<Lft> {
    let entries: Vec<Vec<Value>> = (0..6)
        .map(|i| {
            (0..6)
                .map(|k| match (i < 3, k < 3) {
                    (true, true) if i == k => mass.clone(),
                    (false, false) => inertia[i - 3][k - 3].clone(),
                    _ => Value::Number(0.0),
                })
                .collect()
        })
        .collect();
    matrix(&entries)
}

/// The inverse model `H D_G^-1 H^T`, `H = [tau_{Pi O}]_i tau_{O G}` (6N x 6).
fn inverse_model(d_g: &Lft, com: &Vec3, ports: &[(String, Vec3)]) -> Result<Lft> {
    let mut rows: Option<Lft> = None;
    for (_, op) in ports {
        let t = tau_lft(&negated(op)?)?;
        rows = Some(match rows {
            None => t,
            Some(r) => r.stack_outputs(&t)?,
        });
    }
    let rows = rows.expect("at least one port (checked)");
    let h = (&rows * tau_lft(com)?).build()?;
    let d_inv = d_g.try_inv()?;
    (&h * &d_inv * h.transpose()?).build()
}

/// The model seen from the parent port `j`, through `O`:
/// `X_O = tau_{O Pj} Xdd_Pj`, `W_O = sum_{i != j} tau_{Pi O}^T W_i`,
/// `Xdd_Pi = tau_{Pi O} X_O`, `W_{b/.,Pj} = tau_{O Pj}^T (W_O - D_O X_O)`
/// (`D_O = None` for a massless body).
fn transported(d_o: Option<&Lft>, ports: &[(String, Vec3)], j: usize) -> Result<Lft> {
    let t_opj = tau_lft(&ports[j].1)?;
    let t_opj_t = t_opj.transpose()?;
    let top = Lft::constant(placed_identity(12, 6, 0, 0, 6))?; // [I6; 0]
    let bottom = Lft::constant(placed_identity(12, 6, 6, 0, 6))?; // [0; I6]
    let take_top = Lft::constant(placed_identity(6, 12, 0, 0, 6))?; // [I6, 0]
    let take_bottom = Lft::constant(placed_identity(6, 12, 0, 6, 6))?; // [0, I6]
                                                                       // Input map u -> [W_O; X_O] (column blocks) and output map [W_O'; X_O] -> y (row blocks).
    let mut input_map: Option<Lft> = None;
    let mut output_map: Option<Lft> = None;
    for (i, (_, op)) in ports.iter().enumerate() {
        let (column, row) = if i == j {
            ((&bottom * &t_opj).build()?, (&t_opj_t * &take_top).build()?)
        } else {
            let t = tau_lft(&negated(op)?)?; // tau_{Pi O}
            (
                (&top * t.transpose()?).build()?,
                (&t * &take_bottom).build()?,
            )
        };
        input_map = Some(match input_map {
            None => column,
            Some(m) => m.stack_inputs(&column)?,
        });
        output_map = Some(match output_map {
            None => row,
            Some(m) => m.stack_outputs(&row)?,
        });
    }
    let (input_map, output_map) = (
        input_map.expect("at least one port (checked)"),
        output_map.expect("at least one port (checked)"),
    );
    let identity = Lft::constant(DMatrix::identity(12, 12))?;
    let core = match d_o {
        None => identity,
        // [[I, -D_O], [0, I]]
        Some(d) => (identity - &top * d * &take_bottom).build()?,
    };
    (output_map * core * input_map).build()
}

/// Names the channels (port `parent` takes `Xdd` in and gives `W` out) and
/// reduces the Delta structure.
fn finish(block: &str, model: Lft, ports: &[(String, Vec3)], parent: Option<usize>) -> Result<Lft> {
    let (mut inputs, mut outputs) = (Vec::new(), Vec::new());
    for (i, (name, _)) in ports.iter().enumerate() {
        if parent == Some(i) {
            inputs.extend(accel_names(block, name));
            outputs.extend(wrench_names(block, name));
        } else {
            inputs.extend(wrench_names(block, name));
            outputs.extend(accel_names(block, name));
        }
    }
    Ok(model.renamed(inputs, outputs)?.reduce(None)?.model)
}

/// `-v` for a vector of values.
pub(crate) fn negated(v: &Vec3) -> Result<Vec3> {
    difference(&vec3(0.0, 0.0, 0.0), v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blocks::diag3;
    use crate::lft::{Parameter, Range};

    #[test]
    fn transpose_keeps_the_parameter_blocks() {
        let p = Parameter::new("x", 1.0, Range::PlusMinus(0.5)).unwrap();
        let t = tau_lft(&[Value::from(&p), 0.3.into(), (-0.2).into()]).unwrap();
        let tt = t.transpose().unwrap();
        assert_eq!(tt.occurrences(), t.occurrences());
        let (a, b) = (
            t.eval(&[("x", 1.3)]).unwrap(),
            tt.eval(&[("x", 1.3)]).unwrap(),
        );
        assert!((a.d().transpose() - b.d()).norm() < 1e-15);
    }

    /// Held at its parent port `P`, the body's wrench on the parent is
    /// `-D_P Xdd_P`: the mass `m I3`, the coupling `m [PG]x` of the
    /// translation to the rotation (`a_G = a_P + wd x PG`), and the inertia
    /// about `P` by the parallel-axis theorem `J_G + m (|r|^2 I - r r^T)`,
    /// `r = PG`; a child port moves rigidly with `P`.
    #[test]
    fn parent_port_model_is_the_rigid_mass_at_the_port() {
        let m = 7.5;
        let j_g = nalgebra::Matrix3::new(1.5, 0.2, 0.0, 0.2, 2.0, -0.1, 0.0, -0.1, 2.5);
        let (g, p, c) = (
            nalgebra::Vector3::new(0.1, 0.4, -0.2),
            nalgebra::Vector3::new(-0.3, 0.0, 0.5),
            nalgebra::Vector3::new(0.6, -0.2, 0.1),
        );
        let data = RigidBodyData {
            mass: m.into(),
            inertia: std::array::from_fn(|i| std::array::from_fn(|k| Value::Number(j_g[(i, k)]))),
            com: vec3(g.x, g.y, g.z),
            ports: vec![
                ("C".into(), vec3(c.x, c.y, c.z)),
                ("P".into(), vec3(p.x, p.y, p.z)),
            ],
        };
        let d = rigid_body("b", &data, Some(1))
            .unwrap()
            .nominal()
            .unwrap()
            .d()
            .clone();
        // Inputs [C.W(6); P.Xdd(6)], outputs [C.Xdd(6); P.W(6)].
        let r = g - p;
        let skew = crate::kinematics::skew;
        let mut d_p = nalgebra::DMatrix::zeros(6, 6);
        d_p.view_mut((0, 0), (3, 3)).fill_diagonal(m);
        d_p.view_mut((0, 3), (3, 3)).copy_from(&(-skew(&r) * m));
        d_p.view_mut((3, 0), (3, 3)).copy_from(&(skew(&r) * m));
        let j_p = j_g + (nalgebra::Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m;
        d_p.view_mut((3, 3), (3, 3)).copy_from(&j_p);
        let got = -d.view((6, 6), (6, 6)).clone_owned();
        assert!((&got - &d_p).norm() < 1e-12 * d_p.norm(), "{got} vs {d_p}");
        // Xdd_C = [a_P + wd x PC; wd].
        let pc = c - p;
        let mut t = nalgebra::DMatrix::identity(6, 6);
        t.view_mut((0, 3), (3, 3)).copy_from(&(-skew(&pc)));
        assert!((d.view((0, 6), (6, 6)).clone_owned() - t).norm() < 1e-12);
    }

    #[test]
    fn single_port_massless_body_transmits_nothing() {
        let b = massless_body("link", &[("P".into(), vec3(1.0, 2.0, 3.0))], 0).unwrap();
        assert_eq!(b.nominal().unwrap().d().norm(), 0.0);
        let data = RigidBodyData {
            mass: 1.0.into(),
            inertia: diag3(1.0, 1.0, 1.0),
            com: vec3(0.0, 0.0, 0.0),
            ports: vec![("P".into(), vec3(0.0, 0.0, 0.0))],
        };
        assert!(rigid_body("b", &data, Some(1)).is_err());
    }
}
