//! The bundled two-link flexible arm (`examples/models/two_link_flexible_arm.toml`):
//! a free hub, a beam on a shoulder joint about the hub's z, a second beam
//! on an elbow joint about the first beam's y at its tip, both joints with
//! springs. At zero frequency the springs lock the joints, so once the slow
//! modes are removed the static gain is that of the rigid composite: the
//! inverse of the hub's mass plus the two beams' rigid masses
//! (SUPERELEMENTS.md 2.4) carried to B through the joint rotations, all
//! computed here in closed form.

use std::path::Path;

use nalgebra::{DMatrix, Matrix3, Vector3};
use sdt::assembly::{self, Model};

fn load() -> Model {
    assembly::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models/two_link_flexible_arm.toml"),
    )
    .unwrap()
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation by `theta` about the unit axis `v` (Rodrigues).
fn rot(v: Vector3<f64>, theta: f64) -> Matrix3<f64> {
    let k = skew(&v);
    Matrix3::identity() + k * theta.sin() + k * k * (1.0 - theta.cos())
}

/// The acceleration `[a; alpha]` at the point `r` from the one at the
/// origin, same frame: `a_r = a_0 + alpha x r = a_0 - [r]x alpha`.
fn transport(r: &Vector3<f64>) -> DMatrix<f64> {
    let mut t = DMatrix::identity(6, 6);
    t.view_mut((0, 3), (3, 3)).copy_from(&(-skew(r)));
    t
}

/// `diag(R^T, R^T)`: a twist from the parent frame into the child frame (`v_parent = R v_child`).
fn into_child(r: &Matrix3<f64>) -> DMatrix<f64> {
    let mut t = DMatrix::zeros(6, 6);
    t.view_mut((0, 0), (3, 3)).copy_from(&r.transpose());
    t.view_mut((3, 3), (3, 3)).copy_from(&r.transpose());
    t
}

/// Rigid mass at the frame origin of a body of mass `m`, centre of mass
/// `c` and inertia `j_g` at the centre of mass: `T_c^T diag(m I, J_G) T_c`.
fn rigid_mass(m: f64, c: Vector3<f64>, j_g: Matrix3<f64>) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(6, 6);
    d.view_mut((0, 0), (3, 3))
        .copy_from(&(Matrix3::identity() * m));
    d.view_mut((3, 3), (3, 3)).copy_from(&j_g);
    let t = transport(&c);
    t.transpose() * d * t
}

/// A tube of the model as a rigid beam (SUPERELEMENTS.md 2.4): `m = rho S
/// l`, centre of mass at `l / 2`, `J_G = diag(rho l (Iy + Iz), m l^2 / 12,
/// m l^2 / 12)`.
fn beam(l: f64) -> DMatrix<f64> {
    let (rho, s, i) = (2700.0, 2.38761e-4, 4.32164e-8);
    let m = rho * s * l;
    let j = Matrix3::from_diagonal(&Vector3::new(
        rho * l * 2.0 * i,
        m * l * l / 12.0,
        m * l * l / 12.0,
    ));
    rigid_mass(m, Vector3::new(l / 2.0, 0.0, 0.0), j)
}

/// The expected static gain (14 x 8) at the joint angles `q1`, `q2`.
fn composite_gain(q1: f64, q2: f64) -> DMatrix<f64> {
    let hub = rigid_mass(
        200.0,
        Vector3::new(0.1, 0.0, 0.05),
        Matrix3::new(30.0, 1.0, 0.0, 1.0, 40.0, 2.0, 0.0, 2.0, 50.0),
    );
    // B -> link 1 at P (link-1 frame) -> link 2 at P (link-2 frame) -> tip.
    let t1 = into_child(&rot(Vector3::z(), q1)) * transport(&Vector3::new(0.6, 0.2, -0.1));
    let t2 = into_child(&rot(Vector3::y(), q2)) * transport(&Vector3::new(2.0, 0.0, 0.0)) * &t1;
    let tip = transport(&Vector3::new(1.5, 0.0, 0.0)) * &t2;
    let mass = hub + t1.transpose() * beam(2.0) * &t1 + t2.transpose() * beam(1.5) * &t2;
    let inv = mass.try_inverse().unwrap();
    // Locked joints: no joint acceleration, and a joint torque only bends
    // the springs (no acceleration anywhere).
    let mut g = DMatrix::zeros(14, 8);
    g.view_mut((0, 0), (6, 6)).copy_from(&inv);
    g.view_mut((8, 0), (6, 6)).copy_from(&(tip * &inv));
    g
}

#[test]
fn two_link_arm_has_its_size_and_parameters() {
    let model = load();
    let l = &model.lft;
    // 4 kept modes per link, and one mode per joint spring.
    assert_eq!((l.nx(), l.nu(), l.ny()), (2 * (4 + 4) + 2 * 2, 8, 14));
    let names: Vec<&str> = model.parameters.iter().map(|p| p.name()).collect();
    assert_eq!(names, ["q1", "q2"]);
    assert_eq!(model.occurrences("q1"), 16);
    assert_eq!(model.occurrences("q2"), 16);
}

#[test]
fn two_link_arm_static_gain_is_the_rigid_composite_at_several_angles() {
    let model = load();
    for (q1, q2) in [(0.3, 0.8), (0.0, 0.0), (-1.2, 2.3), (1.5, 0.1), (0.7, 1.6)] {
        let sys = model.lft.eval(&[("q1", q1), ("q2", q2)]).unwrap();
        let fast = sys.remove_slow_modes(1e-3).unwrap();
        let got = fast.system.dcgain().unwrap().matrix().unwrap();
        let want = composite_gain(q1, q2);
        let e = (&got - &want).norm() / want.norm();
        assert!(e < 1e-9, "q = ({q1}, {q2}): {e:e}\n{got}\n{want}");
        eprintln!("q = ({q1}, {q2}): {e:e}");
    }
    // The configurations differ: the gain moves by more than 1e-3.
    let (a, b) = (composite_gain(0.3, 0.8), composite_gain(-1.2, 2.3));
    assert!((&a - &b).norm() > 1e-3 * a.norm());
}
