//! Multi-port rigid body and massless connection body (BLOCKS.md section 3),
//! checked against models assembled by hand from `tau` and `D_G`.

mod common;

use common::{rel_err, rng};
use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3};
use rand::Rng;
use sdt::blocks::rigid::{massless_body, rigid_body, RigidBodyData};
use sdt::blocks::{vec3, Mat3, Vec3};
use sdt::kinematics::{dense, rigid_model, rigid_model_at_com, tau};
use sdt::lft::{Lft, Parameter, Range, Value};
use sdt::Error;

const MASS: f64 = 12.0;
const COM: [f64; 3] = [0.3, -0.2, 0.5];
const PORTS: [(&str, [f64; 3]); 3] = [
    ("A", [1.0, 0.0, 0.2]),
    ("B", [-0.4, 0.7, 0.0]),
    ("C", [0.1, -0.9, -0.6]),
];

fn inertia() -> Matrix3<f64> {
    Matrix3::new(4.0, 0.3, -0.2, 0.3, 5.0, 0.1, -0.2, 0.1, 6.0)
}

fn values(m: &Matrix3<f64>) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|k| Value::Number(m[(i, k)])))
}

fn point(p: [f64; 3]) -> Vec3 {
    vec3(p[0], p[1], p[2])
}

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

fn data() -> RigidBodyData {
    RigidBodyData {
        mass: MASS.into(),
        inertia: values(&inertia()),
        com: point(COM),
        ports: PORTS
            .iter()
            .map(|(n, p)| (n.to_string(), point(*p)))
            .collect(),
    }
}

/// `6N x 6N` matrix from `6x6` blocks `f(i, k)`.
fn blocks(n: usize, f: impl Fn(usize, usize) -> Matrix6<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(6 * n, 6 * n);
    for i in 0..n {
        for k in 0..n {
            m.view_mut((6 * i, 6 * k), (6, 6)).copy_from(&f(i, k));
        }
    }
    m
}

/// `tau_{Pi G}`: `Pi G = OG - OPi`.
fn tau_pg(i: usize, com: [f64; 3]) -> Matrix6<f64> {
    tau(&(v3(com) - v3(PORTS[i].1)))
}

/// `tau_{Pi Pj}`: `Pi Pj = OPj - OPi`.
fn tau_pp(i: usize, j: usize) -> Matrix6<f64> {
    tau(&(v3(PORTS[j].1) - v3(PORTS[i].1)))
}

/// The inverse model by hand: block `(i, k)` is `tau_{Pi G} D_G^-1 tau_{Pk G}^T`.
fn inverse_by_hand(mass: f64, j_g: &Matrix3<f64>, com: [f64; 3]) -> DMatrix<f64> {
    let d_inv = rigid_model_at_com(mass, j_g).try_inverse().unwrap();
    blocks(3, |i, k| {
        tau_pg(i, com) * d_inv * tau_pg(k, com).transpose()
    })
}

/// The parent-port model by hand (port `j` parent), from the equations of
/// BLOCKS.md section 3.
fn parent_by_hand(mass: f64, j_g: &Matrix3<f64>, com: [f64; 3], j: usize) -> DMatrix<f64> {
    let d_pj = rigid_model(mass, j_g, &(v3(PORTS[j].1) - v3(com)));
    blocks(3, |i, k| match (i == j, k == j) {
        (true, true) => -d_pj,
        (true, false) => tau_pp(k, j).transpose(),
        (false, true) => tau_pp(i, j),
        (false, false) => Matrix6::zeros(),
    })
}

#[test]
fn inverse_model_is_tau_d_inverse_tau_transpose() {
    let b = rigid_body("sc", &data(), None).unwrap();
    let d = b.nominal().unwrap();
    assert_eq!((d.nx(), d.nu(), d.ny()), (0, 18, 18));
    let err = rel_err(d.d(), &inverse_by_hand(MASS, &inertia(), COM));
    assert!(err < 1e-12, "inverse model error {err:e}");
    assert_eq!(b.inputs()[6], "sc.B.W(1)");
    assert_eq!(b.outputs()[17], "sc.C.Xdd(6)");
    // Reciprocity: the port-to-port inverse model is symmetric.
    assert!(rel_err(&d.d().transpose(), d.d()) < 1e-14);
}

#[test]
fn inverting_a_port_gives_minus_d_pj_and_equals_invio() {
    let inverse = rigid_body("sc", &data(), None).unwrap();
    for (j, (name, at)) in PORTS.iter().enumerate() {
        let b = rigid_body("sc", &data(), Some(j)).unwrap();
        let got = b.nominal().unwrap();
        let want = parent_by_hand(MASS, &inertia(), COM, j);
        let err = rel_err(got.d(), &want);
        assert!(err < 1e-12, "parent {j}: error {err:e}");
        // The port's feed-through is -D_Pj (the rigid model at Pj).
        let d_pj = rigid_model(MASS, &inertia(), &(v3(*at) - v3(COM)));
        let block = got.d().view((6 * j, 6 * j), (6, 6)).clone_owned();
        assert!(rel_err(&block, &(-dense(&d_pj))) < 1e-12);
        // invio of the inverse model on the port's channels yields the wrench
        // applied ON the body: change its sign to get W_{b/.,Pj}.
        let inv = inverse
            .invio(&(6 * j..6 * j + 6).collect::<Vec<_>>())
            .unwrap()
            .nominal()
            .unwrap();
        let mut flipped = inv.d().clone();
        for r in 6 * j..6 * j + 6 {
            flipped.row_mut(r).scale_mut(-1.0);
        }
        let err = rel_err(got.d(), &flipped);
        assert!(err < 1e-10, "parent {j} vs invio: {err:e}");
        assert_eq!(b.inputs()[6 * j], format!("sc.{name}.Xdd(1)"));
        assert_eq!(b.outputs()[6 * j], format!("sc.{name}.W(1)"));
    }
}

#[test]
fn two_ports_move_rigidly_together() {
    let mut r = rng(7);
    // Inverse model: for any wrenches, Xdd_B = tau_{B A} Xdd_A.
    let inverse = rigid_body("sc", &data(), None).unwrap().nominal().unwrap();
    let t_ba = dense(&tau_pp(1, 0));
    for _ in 0..5 {
        let w = DMatrix::from_fn(18, 1, |_, _| r.gen_range(-1.0..1.0));
        let xdd = inverse.d() * w;
        let (a, b) = (xdd.rows(0, 6).clone_owned(), xdd.rows(6, 6).clone_owned());
        let err = rel_err(&b, &(&t_ba * a));
        assert!(err < 1e-12, "Xdd_B vs tau_BA Xdd_A: {err:e}");
    }
    // Parent A: the child ports' accelerations depend on Xdd_A only.
    let parent = rigid_body("sc", &data(), Some(0))
        .unwrap()
        .nominal()
        .unwrap();
    for _ in 0..5 {
        let u = DMatrix::from_fn(18, 1, |_, _| r.gen_range(-1.0..1.0));
        let y = parent.d() * &u;
        let err = rel_err(&y.rows(6, 6).clone_owned(), &(&t_ba * u.rows(0, 6)));
        assert!(err < 1e-12, "parent port A: {err:e}");
    }
}

#[test]
fn massless_body_transports_twists_and_wrenches() {
    let ports: Vec<(String, Vec3)> = PORTS
        .iter()
        .map(|(n, p)| (n.to_string(), point(*p)))
        .collect();
    let b = massless_body("link", &ports, 2).unwrap().nominal().unwrap();
    let want = blocks(3, |i, k| match (i == 2, k == 2) {
        (true, true) => Matrix6::zeros(),
        (true, false) => tau_pp(k, 2).transpose(),
        (false, true) => tau_pp(i, 2),
        (false, false) => Matrix6::zeros(),
    });
    assert!(rel_err(b.d(), &want) < 1e-14);
    // It is the rigid body's parent model without the -D_Pj term.
    let rigid = rigid_body("link", &data(), Some(2))
        .unwrap()
        .nominal()
        .unwrap();
    let mut diff = rigid.d() - b.d();
    let d_pj = rigid_model(MASS, &inertia(), &(v3(PORTS[2].1) - v3(COM)));
    let corner = diff.view((12, 12), (6, 6)) + dense(&d_pj);
    diff.view_mut((12, 12), (6, 6)).copy_from(&corner);
    assert!(diff.norm() < 1e-12);
}

fn parametric() -> (RigidBodyData, [Parameter; 3]) {
    let m = Parameter::new("m", MASS, Range::Percent(20.0)).unwrap();
    let jxx = Parameter::new("Jxx", 4.0, Range::PlusMinus(0.5)).unwrap();
    let gx = Parameter::new("Gx", COM[0], Range::PlusMinus(0.1)).unwrap();
    let mut d = data();
    d.mass = Value::from(&m);
    d.inertia[0][0] = Value::from(&jxx);
    d.com[0] = Value::from(&gx);
    (d, [m, jxx, gx])
}

fn count(l: &Lft, name: &str) -> usize {
    l.occurrences()
        .iter()
        .find(|(n, _)| n == name)
        .map_or(0, |(_, r)| *r)
}

#[test]
fn parametric_body_matches_numbers_with_few_occurrences() {
    let (d, params) = parametric();
    let mut r = rng(11);
    for parent in [None, Some(0), Some(2)] {
        let b = rigid_body("sc", &d, parent).unwrap();
        assert_eq!(count(&b, "m"), 3, "mass occurrences, parent {parent:?}");
        assert_eq!(count(&b, "Jxx"), 1, "inertia entry, parent {parent:?}");
        // A com coordinate enters tau_OG (rank 2) on each side.
        assert!(count(&b, "Gx") <= 4, "{:?}", b.occurrences());
        for _ in 0..10 {
            let v: Vec<f64> = params
                .iter()
                .map(|p| r.gen_range(p.lo()..=p.hi()))
                .collect();
            let mut j_g = inertia();
            j_g[(0, 0)] = v[1];
            let com = [v[2], COM[1], COM[2]];
            let want = match parent {
                None => inverse_by_hand(v[0], &j_g, com),
                Some(j) => parent_by_hand(v[0], &j_g, com, j),
            };
            let got = b.eval(&[("m", v[0]), ("Jxx", v[1]), ("Gx", v[2])]).unwrap();
            let err = rel_err(got.d(), &want);
            assert!(err < 1e-12, "parent {parent:?} at {v:?}: {err:e}");
        }
    }
}

fn block_error_of(result: sdt::Result<Lft>) -> String {
    match result {
        Err(e @ Error::Block { .. }) => e.to_string(),
        other => panic!("expected a block error, got {other:?}"),
    }
}

#[test]
fn inadmissible_data_errors_name_the_block() {
    let mut d = data();
    d.mass = (-1.0).into();
    let e = block_error_of(rigid_body("hub", &d, None));
    assert!(e.contains("hub") && e.contains("mass"), "{e}");

    let mut d = data();
    d.inertia = values(&Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0)));
    let e = block_error_of(rigid_body("hub", &d, Some(0)));
    assert!(e.contains("hub") && e.contains("positive definite"), "{e}");

    let mut d = data();
    d.inertia = values(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0)));
    let e = block_error_of(rigid_body("hub", &d, None));
    assert!(e.contains("hub") && e.contains("triangle"), "{e}");

    // A parametric inertia entry whose range breaks the triangle inequality
    // at one end only: a valid LFT (validation warns about the box corner).
    let mut d = data();
    let jzz = Parameter::new("Jzz", 6.0, Range::PlusMinus(4.0)).unwrap();
    d.inertia[2][2] = Value::from(&jzz);
    assert!(rigid_body("hub", &d, None).is_ok());

    let mut d = data();
    d.ports[2].0 = "A".into();
    let e = block_error_of(rigid_body("hub", &d, None));
    assert!(e.contains("hub") && e.contains("duplicate"), "{e}");

    let mut d = data();
    d.ports.clear();
    let e = block_error_of(rigid_body("hub", &d, None));
    assert!(e.contains("hub") && e.contains("port"), "{e}");

    let mut d = data();
    d.com[1] = f64::NAN.into();
    let e = block_error_of(rigid_body("hub", &d, None));
    assert!(e.contains("hub"), "{e}");

    let e = block_error_of(rigid_body("hub", &data(), Some(3)));
    assert!(e.contains("hub") && e.contains("parent"), "{e}");
    let e = block_error_of(massless_body("link", &data().ports, 5));
    assert!(e.contains("link"), "{e}");
}
