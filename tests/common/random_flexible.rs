//! Seeded random flexible bodies (BLOCKS.md section 3, N-port body) of any
//! size, for the tests and the benchmarks of large bodies.
//!
//! The data are admissible by construction: an inertia with principal
//! moments in `[1, 2] kg m^2` (so any two exceed the third), distinct
//! increasing frequencies, and participation factors scaled so that the
//! residual mass `D_P - L^T L` keeps 30 % of `D_P` in its stiffest
//! direction relative to `D_P` (the largest generalised eigenvalue of
//! `(L^T L, D_P)` is 0.7). Shapes at the child points are random (the
//! block does not relate them to `L`).
//!
//! The generator is a SplitMix64 stream, so that this file depends on
//! nothing but `nalgebra` and `sdt_core` (the benchmarks include it too).
#![allow(dead_code)]

use nalgebra::{
    Cholesky, DMatrix, Matrix3, Matrix6, SymmetricEigen, UnitQuaternion, Vector3, Vector4,
};
use sdt_core::blocks::flexible::{FlexibleBodyData, Mode};
use sdt_core::blocks::{vec3, Mat3};
use sdt_core::kinematics::rigid_model;
use sdt_core::lft::Value;

/// SplitMix64: a small seeded generator of uniform numbers.
pub struct Stream(u64);

impl Stream {
    /// A stream started at `seed`.
    pub fn new(seed: u64) -> Self {
        Stream(seed)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }
}

/// The numbers of a random body, kept next to its block data so that a
/// test can compare the block with closed forms.
#[derive(Debug, Clone)]
pub struct RandomBody {
    /// Block data (every value a number).
    pub data: FlexibleBodyData,
    /// Total mass, kg.
    pub mass: f64,
    /// Inertia at `G`, kg m^2.
    pub inertia: Matrix3<f64>,
    /// `O -> G`, m.
    pub com: Vector3<f64>,
    /// `O -> P`, m.
    pub parent: Vector3<f64>,
    /// `O -> C_i`, m.
    pub children: Vec<Vector3<f64>>,
    /// Frequencies, rad/s, increasing.
    pub omega: Vec<f64>,
    /// Damping ratio of every mode.
    pub xi: Vec<f64>,
    /// Participation factors `L_P` (`n x 6`).
    pub participation: DMatrix<f64>,
}

fn point(s: &mut Stream, half: f64) -> Vector3<f64> {
    Vector3::new(
        s.uniform(-half, half),
        s.uniform(-half, half),
        s.uniform(-half, half),
    )
}

fn values3(v: &Vector3<f64>) -> [Value; 3] {
    [v[0], v[1], v[2]].map(Value::Number)
}

/// A random body with `n` modes and `ports` child ports `C1..`, from `seed`.
/// Frequencies `omega_j = 1 + 1.5 j + 0.5 u_j` rad/s (`u_j` uniform in
/// `[0, 1)`, `j` from 0: distinct, at least 1 rad/s apart), common damping
/// 0.01 and every fifth mode 0.05 of its own.
pub fn random_body(n: usize, ports: usize, seed: u64) -> RandomBody {
    let mut s = Stream::new(seed);
    let mass = s.uniform(5.0, 50.0);
    let moments = Vector3::new(
        s.uniform(1.0, 2.0),
        s.uniform(1.0, 2.0),
        s.uniform(1.0, 2.0),
    );
    let q = Vector4::new(
        s.uniform(-1.0, 1.0),
        s.uniform(-1.0, 1.0),
        s.uniform(-1.0, 1.0),
        s.uniform(-1.0, 1.0),
    );
    let r = UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(q)).to_rotation_matrix();
    let inertia = r.matrix() * Matrix3::from_diagonal(&moments) * r.matrix().transpose();
    let inertia = 0.5 * (inertia + inertia.transpose());
    let com = point(&mut s, 0.5);
    let parent = point(&mut s, 1.0);
    let children: Vec<Vector3<f64>> = (0..ports).map(|_| point(&mut s, 2.0)).collect();
    let omega: Vec<f64> = (0..n)
        .map(|j| 1.0 + 1.5 * j as f64 + 0.5 * s.uniform(0.0, 1.0))
        .collect();
    let xi: Vec<f64> = (0..n)
        .map(|j| if j % 5 == 4 { 0.05 } else { 0.01 })
        .collect();
    let l0 = DMatrix::from_fn(n, 6, |_, _| s.uniform(-1.0, 1.0));
    let d_p: Matrix6<f64> = rigid_model(mass, &inertia, &(parent - com));
    // Largest generalised eigenvalue of (L0^T L0, D_P) through D_P = R^T R.
    let chol = Cholesky::new(d_p).expect("a rigid model is positive definite");
    let r_inv = chol
        .l()
        .transpose()
        .try_inverse()
        .expect("a Cholesky factor is invertible");
    let g = l0.transpose() * &l0;
    let g6 = Matrix6::from_fn(|i, j| g[(i, j)]);
    let sym = r_inv.transpose() * g6 * r_inv;
    let top = SymmetricEigen::new(0.5 * (sym + sym.transpose()))
        .eigenvalues
        .max();
    let participation = l0 * (0.7 / top).sqrt();
    let shapes: Vec<Vec<[f64; 6]>> = (0..n)
        .map(|_| {
            (0..ports)
                .map(|_| std::array::from_fn(|_| s.uniform(-1.0, 1.0) / (mass).sqrt()))
                .collect()
        })
        .collect();
    let inertia_values: Mat3 = [0, 1, 2].map(|i| [0, 1, 2].map(|j| Value::Number(inertia[(i, j)])));
    let data = FlexibleBodyData {
        mass: Value::Number(mass),
        inertia: inertia_values,
        com: values3(&com),
        parent: values3(&parent),
        damping: Value::Number(0.01),
        modes: (0..n)
            .map(|j| Mode {
                omega: Value::Number(omega[j]),
                damping: (xi[j] != 0.01).then_some(Value::Number(xi[j])),
                participation: std::array::from_fn(|k| Value::Number(participation[(j, k)])),
                shapes: shapes[j].iter().map(|sh| sh.map(Value::Number)).collect(),
            })
            .collect(),
        children: children
            .iter()
            .enumerate()
            .map(|(i, c)| (format!("C{}", i + 1), vec3(c[0], c[1], c[2])))
            .collect(),
    };
    RandomBody {
        data,
        mass,
        inertia,
        com,
        parent,
        children,
        omega,
        xi,
        participation,
    }
}

fn row(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
    format!("[{}]", items.join(", "))
}

/// A model file: a rigid hub `hub` (free base at `hub.B`) and the body
/// `flex` clamped at `hub.A` by its parent port `P`; input the wrench at
/// `hub.B`, outputs the accelerations of `hub.B` and of every child point.
pub fn hub_model_toml(body: &RandomBody) -> String {
    let mut t = String::from("name = \"flex_hub\"\n\n[bodies.hub]\nkind = \"rigid\"\nmass = 200\n");
    t.push_str("inertia = [[40, 0, 0], [0, 50, 0], [0, 0, 60]]\ncom = [0, 0, 0]\n");
    t.push_str("points = { B = [0, 0, 0], A = [1, 0, 0] }\n\n[bodies.flex]\nkind = \"flexible\"\n");
    t.push_str(&format!("mass = {:e}\n", body.mass));
    let j = &body.inertia;
    t.push_str(&format!(
        "inertia = [{}, {}, {}]\n",
        row(&[j[(0, 0)], j[(0, 1)], j[(0, 2)]]),
        row(&[j[(1, 0)], j[(1, 1)], j[(1, 2)]]),
        row(&[j[(2, 0)], j[(2, 1)], j[(2, 2)]])
    ));
    t.push_str(&format!(
        "com = {}\ndamping = 0.01\n",
        row(body.com.as_slice())
    ));
    let mut points = vec![format!("P = {}", row(body.parent.as_slice()))];
    for (i, c) in body.children.iter().enumerate() {
        points.push(format!("C{} = {}", i + 1, row(c.as_slice())));
    }
    t.push_str(&format!(
        "points = {{ {} }}\nmodes = [\n",
        points.join(", ")
    ));
    for (j, mode) in body.data.modes.iter().enumerate() {
        let l: Vec<f64> = (0..6).map(|k| body.participation[(j, k)]).collect();
        let shapes: Vec<String> = mode
            .shapes
            .iter()
            .enumerate()
            .map(|(i, sh)| {
                let v: Vec<f64> = sh.iter().map(|x| x.nominal().unwrap_or(f64::NAN)).collect();
                format!("C{} = {}", i + 1, row(&v))
            })
            .collect();
        t.push_str(&format!(
            "  {{ omega = {:e}, damping = {:e}, participation = {}, shapes = {{ {} }} }},\n",
            body.omega[j],
            body.xi[j],
            row(&l),
            shapes.join(", ")
        ));
    }
    t.push_str(
        "]\n\n[joints.clamp]\nkind = \"clamped\"\nparent = \"hub.A\"\nchild = \"flex.P\"\n\n",
    );
    t.push_str("[base]\nbody = \"hub\"\npoint = \"B\"\nfree = true\n\n");
    t.push_str("[[inputs]]\nname = \"W_B\"\nwrench = \"hub.B\"\n\n");
    t.push_str("[[outputs]]\nname = \"a_B\"\naccel = \"hub.B\"\n");
    for i in 0..body.children.len() {
        t.push_str(&format!(
            "\n[[outputs]]\nname = \"a_C{}\"\naccel = \"flex.C{}\"\n",
            i + 1,
            i + 1
        ));
    }
    t
}
