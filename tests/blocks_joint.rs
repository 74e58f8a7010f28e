//! Revolute joint (with and without configuration), joint mechanism, bodies
//! with a revolute joint at their parent port, and the local 6-DOF
//! spring-damper (BLOCKS.md section 3).
//!
//! Independent facts used: nalgebra's axis-angle rotation for `P_v(theta)`,
//! the parallel-axis theorem for the inertia about a joint axis, torque
//! transport by cross products (`T_B = T_A + BA x F`), the hinge law
//! `J theta'' + c theta' + k theta = Cd` in closed form, static condensation
//! of the axial coordinate in a rotated basis, and generalised eigenvalues of
//! `(K, M)` by a Cholesky-whitened symmetric eigenproblem.

mod common;

use common::match_distance;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};
use num_complex::Complex64;
use rand::Rng;
use sdt::blocks::flexible::{flexible_body, FlexibleBodyData, Mode};
use sdt::blocks::joint::{
    joint_mechanism, revolute_joint, revolute_joint_configured, revolute_with_mechanism,
    with_mechanism, MechanismData, RevoluteData,
};
use sdt::blocks::jointed_body::with_revolute_joint;
use sdt::blocks::rigid::{rigid_body, RigidBodyData};
use sdt::blocks::spring_damper::{numbers6, spring_damper, SpringDamperData};
use sdt::blocks::{accel_names, diag3, vec3, wrench_names, Angle, Mat3, UnitAxis};
use sdt::kinematics::rigid_model;
use sdt::lft::{Lft, Parameter, Range, Value};
use sdt::{Error, FeedbackSign};
use std::f64::consts::PI;

// ------------------------------------------------------------------ data

const MASS: f64 = 12.0;

fn inertia_g() -> Matrix3<f64> {
    Matrix3::new(2.0, 0.1, -0.2, 0.1, 3.0, 0.3, -0.2, 0.3, 2.5)
}

/// Vector from the centre of mass `G` to the joint point `P`, body frame (m).
fn g_to_p() -> Vector3<f64> {
    Vector3::new(-0.3, 0.8, 0.5)
}

fn axis_vector() -> Vector3<f64> {
    Vector3::new(0.2, -0.5, 0.84).normalize()
}

fn axis() -> UnitAxis {
    UnitAxis::new(axis_vector(), "axis").unwrap().0
}

/// Orientation of the child frame at `theta = 0`.
fn r0() -> Matrix3<f64> {
    Rotation3::from_euler_angles(0.4, -1.2, 2.2).into_inner()
}

/// `P_v(theta)` from nalgebra (not the library's Rodrigues).
fn rot(v: &Vector3<f64>, theta: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Unit::new_normalize(*v), theta).into_inner()
}

fn diag6(p: &Matrix3<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(6, 6);
    m.view_mut((0, 0), (3, 3)).copy_from(p);
    m.view_mut((3, 3), (3, 3)).copy_from(p);
    m
}

fn dense6(m: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |i, j| m[(i, j)])
}

/// The rigid body's direct model at `P`.
fn body_model() -> Matrix6<f64> {
    rigid_model(MASS, &inertia_g(), &g_to_p())
}

/// Inertia about the unit axis `u` through `P` by the parallel-axis theorem.
fn axial_inertia(u: &Vector3<f64>) -> f64 {
    let r = g_to_p();
    let j_p = inertia_g() + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * MASS;
    u.dot(&(j_p * u))
}

/// A one-port rigid body's parent-port TITOP: `W_{b/.,P} = -D_P Xdd_P`.
fn parent_port_body(d_p: &Matrix6<f64>) -> Lft {
    Lft::constant(-dense6(d_p))
        .unwrap()
        .renamed(accel_names("b", "P"), wrench_names("b", "P"))
        .unwrap()
}

fn e6(u: &Vector3<f64>) -> DVector<f64> {
    DVector::from_iterator(6, [0.0, 0.0, 0.0, u.x, u.y, u.z])
}

fn relative(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    common::rel_err(got, want)
}

/// The joint's child port connected to a body's parent port (the body's
/// twist is the joint's `Xdd_out`, the joint takes the body's wrench):
/// inputs `[Xdd_parent; Cm or Cd]`, outputs `[W_parent; thdd]`.
fn hang(joint: &Lft, body: &Lft) -> Lft {
    let moved: Vec<usize> = (6..13).chain(0..6).collect();
    joint
        .select(&moved, &moved)
        .unwrap()
        .star(body, 6, 6)
        .unwrap()
}

fn gain_at(lft: &Lft, values: &[(&str, f64)]) -> DMatrix<f64> {
    lft.eval(values).unwrap().d().clone()
}

fn full_turn(name: &str) -> Parameter {
    Parameter::angle(name, 0.0, Range::Interval(-PI, PI)).unwrap()
}

fn revolute(jm: f64) -> RevoluteData {
    RevoluteData {
        axis: axis(),
        shaft_inertia: Value::Number(jm),
    }
}

/// Roots of `j s^2 + c s + k`.
fn hinge_poles(j: f64, c: f64, k: f64) -> Vec<Complex64> {
    let disc = Complex64::new(c * c - 4.0 * j * k, 0.0).sqrt();
    vec![(-c + disc) / (2.0 * j), (-c - disc) / (2.0 * j)]
}

// ------------------------------------------------------------ the joint

#[test]
fn revolute_joint_passes_the_five_other_components_through() {
    let jm = 2.5;
    let joint = revolute_joint("j", &revolute(jm)).unwrap();
    assert_eq!((joint.nu(), joint.ny(), joint.nx()), (13, 13, 0));
    assert_eq!(joint.input_index("j.child.W(4)").unwrap(), 3);
    assert_eq!(joint.input_index("j.parent.Xdd(1)").unwrap(), 6);
    assert_eq!(joint.input_index("j.Cm").unwrap(), 12);
    assert_eq!(joint.output_index("j.child.Xdd(1)").unwrap(), 0);
    assert_eq!(joint.output_index("j.parent.W(6)").unwrap(), 11);
    assert_eq!(joint.output_index("j.thdd").unwrap(), 12);
    let d = joint.nominal().unwrap().d().clone();
    let v = axis_vector();
    let e = e6(&v);
    // Five unit twists orthogonal to e (QR of [e, random]).
    let mut rng = common::rng(11);
    let mut basis = common::uniform(&mut rng, 6, 6);
    basis.set_column(0, &e);
    let q = basis.qr().q();
    let others = q.columns(1, 5);
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let u = DVector::from_fn(13, |_, _| rng.gen_range(-1.0..1.0));
        let y = &d * &u;
        let (w, x_in, cm) = (u.rows(0, 6), u.rows(6, 6), u[12]);
        let (x_out, w_out, thdd) = (y.rows(0, 6), y.rows(6, 6), y[12]);
        let drive = cm + v.dot(&Vector3::new(w[3], w[4], w[5]));
        let want_thdd = drive / jm - v.dot(&Vector3::new(x_in[3], x_in[4], x_in[5]));
        worst = worst
            .max((thdd - want_thdd).abs())
            .max((x_out - x_in - &e * thdd).amax())
            .max((w_out - w + &e * drive).amax())
            .max((others.transpose() * (x_out - x_in)).amax())
            .max((others.transpose() * (w_out - w)).amax());
        // The shaft's own law: J_m times its absolute angular acceleration
        // about the axis equals the torques on it.
        worst = worst.max((jm * e.dot(&x_out) - drive).abs());
    }
    // The parent receives -Cm about the axis, nothing else.
    let from_cm = d.view((6, 12), (6, 1)).clone_owned();
    worst = worst.max((from_cm + &e).amax());
    eprintln!("revolute joint pass-through: max error {worst:e}");
    assert!(worst < 1e-13, "{worst:e}");
}

#[test]
fn shaft_inertia_occurs_once_and_must_be_positive() {
    let p = Parameter::new("Jm", 2.0, Range::PlusMinus(0.5)).unwrap();
    let data = RevoluteData {
        axis: axis(),
        shaft_inertia: Value::from(&p),
    };
    let joint = revolute_joint("j", &data).unwrap();
    assert_eq!(joint.occurrences(), vec![("Jm".to_string(), 1)]);
    let numeric = revolute_joint("j", &revolute(2.3)).unwrap();
    let err = relative(&gain_at(&joint, &[("Jm", 2.3)]), &gain_at(&numeric, &[]));
    assert!(err < 1e-14, "{err:e}");
    for bad in [0.0, -1.0] {
        let msg = revolute_joint("j", &revolute(bad)).unwrap_err().to_string();
        assert!(
            msg.contains("`j`") && msg.contains("shaft inertia"),
            "{msg}"
        );
    }
    let crossing = Parameter::new("Jm", 0.2, Range::PlusMinus(0.5)).unwrap();
    let data = RevoluteData {
        axis: axis(),
        shaft_inertia: Value::from(&crossing),
    };
    assert!(revolute_joint("j", &data).is_err());
}

#[test]
fn configured_joint_rotates_the_child_side_by_rot_axis_theta_times_r0() {
    let jm = 0.7;
    let plain = gain_at(&revolute_joint("j", &revolute(jm)).unwrap(), &[]);
    let theta = full_turn("theta");
    // theta enters as -p + c: the child angle is c - p.
    let offset = 0.35;
    let angle = Angle::Param {
        parameter: theta.clone(),
        negated: true,
        offset,
    };
    let joint = revolute_joint_configured("j", &revolute(jm), &angle, &r0()).unwrap();
    let count = joint.occurrences()[0].1;
    eprintln!("configured revolute joint: theta occurs {count} times");
    assert_eq!(joint.occurrences()[0].0, "theta");
    assert!(count <= 16, "{count}");
    let mut rng = common::rng(12);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let value = rng.gen_range(-PI..PI);
        let p = rot(&axis_vector(), offset - value) * r0();
        let mut t_in = DMatrix::identity(13, 13);
        t_in.view_mut((0, 0), (6, 6)).copy_from(&diag6(&p));
        let mut t_out = DMatrix::identity(13, 13);
        t_out
            .view_mut((0, 0), (6, 6))
            .copy_from(&diag6(&p.transpose()));
        let want = &t_out * &plain * &t_in;
        worst = worst.max(relative(&gain_at(&joint, &[("theta", value)]), &want));
    }
    eprintln!("configured revolute joint vs Rot(axis, theta) R0: max rel error {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
    // A fixed angle gives the same model as the parameter at that angle.
    let fixed =
        revolute_joint_configured("j", &revolute(jm), &Angle::Fixed(offset - 1.1), &r0()).unwrap();
    assert_eq!(fixed.delta_size(), 0);
    let err = relative(&gain_at(&joint, &[("theta", 1.1)]), &gain_at(&fixed, &[]));
    assert!(err < 1e-12, "{err:e}");
    // A reflection is not an orientation.
    let mut bad = r0();
    bad.set_column(0, &(-r0().column(0)));
    assert!(revolute_joint_configured("j", &revolute(jm), &Angle::Fixed(0.0), &bad).is_err());
}

// ------------------------------------------------------------ mechanism

#[test]
fn mechanism_is_the_hinge_law() {
    let (k, c) = (40.0, 3.0);
    let mech = joint_mechanism(
        "j",
        &MechanismData {
            stiffness: k.into(),
            damping: c.into(),
        },
    )
    .unwrap();
    assert_eq!((mech.nu(), mech.ny(), mech.nx()), (2, 1, 2));
    assert_eq!(mech.inputs(), &["j.thdd".to_string(), "j.Cd".to_string()]);
    assert_eq!(mech.outputs(), &["j.Cm".to_string()]);
    let sys = mech.nominal().unwrap();
    let mut worst = 0.0f64;
    for w in [0.1, 1.0, 7.0, 100.0] {
        let g = common::dense_response(&sys, w);
        let s = Complex64::new(0.0, w);
        // Cm = Cd - (k + c s) theta, theta = thdd / s^2.
        let want = [-(k + c * s) / (s * s), Complex64::new(1.0, 0.0)];
        for (j, want) in want.iter().enumerate() {
            worst = worst.max((g[(0, j)] - want).norm() / want.norm());
        }
    }
    assert!(worst < 1e-12, "{worst:e}");
    let negative = MechanismData {
        stiffness: (-1.0).into(),
        damping: c.into(),
    };
    assert!(joint_mechanism("j", &negative).is_err());
    // k and c as parameters: one occurrence each, and the same law at other values.
    let kp = Parameter::new("k", k, Range::Percent(20.0)).unwrap();
    let cp = Parameter::new("c", c, Range::Percent(50.0)).unwrap();
    let para = joint_mechanism(
        "j",
        &MechanismData {
            stiffness: Value::from(&kp),
            damping: Value::from(&cp),
        },
    )
    .unwrap();
    assert_eq!(
        para.occurrences(),
        vec![("k".to_string(), 1), ("c".to_string(), 1)]
    );
    let sys = para.eval(&[("k", 45.0), ("c", 2.0)]).unwrap();
    let s = Complex64::new(0.0, 2.0);
    let want = -(45.0 + 2.0 * s) / (s * s);
    let err = (common::dense_response(&sys, 2.0)[(0, 0)] - want).norm() / want.norm();
    assert!(err < 1e-12, "{err:e}");
}

#[test]
fn rigid_body_on_a_joint_with_mechanism_has_the_hinge_pole_pair() {
    let (jm, k, c) = (0.4, 30.0, 2.5);
    let mech = MechanismData {
        stiffness: k.into(),
        damping: c.into(),
    };
    let body = parent_port_body(&body_model());
    // In the child frame the axis is P^T v = R0^T v, whatever the angle.
    let j_axis = axial_inertia(&(r0().transpose() * axis_vector()));
    // With a shaft inertia J_m: J = J_axis + J_m.
    let joint =
        revolute_with_mechanism("j", &revolute(jm), &mech, &Angle::Fixed(0.6), &r0()).unwrap();
    assert_eq!(joint.input_index("j.Cd").unwrap(), 12);
    assert_eq!(joint.output_index("j.thdd").unwrap(), 12);
    let closed = hang(&joint, &body).nominal().unwrap();
    let poles = closed.poles().unwrap();
    let want = hinge_poles(j_axis + jm, c, k);
    let err = match_distance(&poles, &want) / want[0].norm();
    eprintln!("rigid body on a joint with J_m: poles {poles:?}, want {want:?}, rel error {err:e}");
    assert!(err < 1e-9, "{err:e}");
    // The static gain from Cd to thdd is zero and from Cd to theta 1/k:
    // here only the poles are asserted; the jointed body without shaft
    // inertia has J = J_axis.
    let jointed = with_revolute_joint("j", &body, &axis(), &Angle::Fixed(0.6), &r0()).unwrap();
    let closed = with_mechanism("j", &jointed, &mech)
        .unwrap()
        .nominal()
        .unwrap();
    let poles = closed.poles().unwrap();
    let want = hinge_poles(j_axis, c, k);
    let err = match_distance(&poles, &want) / want[0].norm();
    eprintln!("jointed rigid body: poles {poles:?}, want {want:?}, rel error {err:e}");
    assert!(err < 1e-9, "{err:e}");
}

// ----------------------------------------------- bodies with a joint at P

/// `-diag(P, P) (D - D e e^T D / e^T D e) diag(P^T, P^T)`, the condensation
/// computed in a basis whose first vector is `e`.
fn condensed_parent_wrench(d: &Matrix6<f64>, u: &Vector3<f64>, p: &Matrix3<f64>) -> DMatrix<f64> {
    let mut basis = DMatrix::identity(6, 6);
    basis.set_column(0, &e6(u));
    // Columns 1.. completed by Gram-Schmidt (QR); e is a unit vector.
    basis.set_column(
        1,
        &DVector::from_iterator(6, [0.3, 1.0, 0.2, 0.5, -0.4, 0.1]),
    );
    let q = basis.qr().q();
    let m = q.transpose() * dense6(d) * &q;
    let m11 = m.view((1, 1), (5, 5)).clone_owned();
    let m10 = m.view((1, 0), (5, 1)).clone_owned();
    let condensed = m11 - &m10 * m10.transpose() / m[(0, 0)];
    let q1 = q.columns(1, 5);
    let r6 = diag6(p);
    -(&r6 * q1 * condensed * q1.transpose() * r6.transpose())
}

#[test]
fn jointed_rigid_body_gains_are_the_inertia_about_the_axis_and_the_condensed_mass() {
    let body = parent_port_body(&body_model());
    let theta = 1.9;
    let jointed = with_revolute_joint("j", &body, &axis(), &Angle::Fixed(theta), &r0()).unwrap();
    assert_eq!((jointed.nu(), jointed.ny(), jointed.nx()), (7, 7, 0));
    assert_eq!(jointed.input_index("j.parent.Xdd(1)").unwrap(), 0);
    assert_eq!(jointed.input_index("j.Cm").unwrap(), 6);
    assert_eq!(jointed.output_index("j.parent.W(1)").unwrap(), 0);
    assert_eq!(jointed.output_index("j.thdd").unwrap(), 6);
    let d = gain_at(&jointed, &[]);
    let u = r0().transpose() * axis_vector();
    // Clamped parent: thdd = Cm / J_axis.
    let j_axis = axial_inertia(&u);
    let err_axis = (d[(6, 6)] * j_axis - 1.0).abs();
    // Free joint (Cm = 0), parent accelerated: the condensed mass.
    let p = rot(&axis_vector(), theta) * r0();
    let want = condensed_parent_wrench(&body_model(), &u, &p);
    let err_free = relative(&d.view((0, 0), (6, 6)).clone_owned(), &want);
    eprintln!(
        "jointed rigid body: thdd/Cm error {err_axis:e}, free-joint wrench rel error {err_free:e}"
    );
    assert!(
        err_axis < 1e-12 && err_free < 1e-12,
        "{err_axis:e} {err_free:e}"
    );
}

#[test]
fn jointed_body_equals_a_shaft_joint_carrying_the_body_less_its_shaft() {
    // A body with extra inertia J_m about the axis on a joint without shaft
    // inertia is the same system as the body on a joint whose shaft has J_m.
    let jm = 0.9;
    let theta = full_turn("theta");
    let angle = Angle::Param {
        parameter: theta.clone(),
        negated: false,
        offset: -0.4,
    };
    let u = r0().transpose() * axis_vector();
    let e = Vector6::new(0.0, 0.0, 0.0, u.x, u.y, u.z);
    let heavier = body_model() + e * e.transpose() * jm;
    let jointed =
        with_revolute_joint("j", &parent_port_body(&heavier), &axis(), &angle, &r0()).unwrap();
    let joint = revolute_joint_configured("j", &revolute(jm), &angle, &r0()).unwrap();
    let hung = hang(&joint, &parent_port_body(&body_model()));
    let mut rng = common::rng(13);
    let mut worst = 0.0f64;
    for _ in 0..100 {
        let value = rng.gen_range(-PI..PI);
        let at = [("theta", value)];
        worst = worst.max(relative(&gain_at(&jointed, &at), &gain_at(&hung, &at)));
    }
    eprintln!("jointed body vs shaft joint + body: max rel error {worst:e}");
    assert!(worst < 1e-10, "{worst:e}");
}

#[test]
fn angle_parameter_reproduces_the_fixed_angle_jointed_body() {
    let body = parent_port_body(&body_model());
    let theta = Parameter::angle("theta", 0.5, Range::Interval(-1.0, 2.5)).unwrap();
    let angle = Angle::Param {
        parameter: theta,
        negated: false,
        offset: 0.0,
    };
    let jointed = with_revolute_joint("j", &body, &axis(), &angle, &r0()).unwrap();
    let count = jointed.occurrences()[0].1;
    eprintln!("jointed rigid body: theta occurs {count} times");
    assert!(count <= 16, "{count}");
    let mut rng = common::rng(14);
    let mut worst = 0.0f64;
    for _ in 0..100 {
        let value = rng.gen_range(-1.0..2.5);
        let fixed = with_revolute_joint("j", &body, &axis(), &Angle::Fixed(value), &r0()).unwrap();
        worst = worst.max(relative(
            &gain_at(&jointed, &[("theta", value)]),
            &gain_at(&fixed, &[]),
        ));
    }
    eprintln!("jointed rigid body, parameter vs fixed angle: max rel error {worst:e}");
    assert!(worst < 1e-10, "{worst:e}");
}

/// A two-port rigid body (child `C` at `c` from the parent port `P`)
/// written from kinematics: `Xdd_C = tau_CP Xdd_P`,
/// `W_{b/.,P} = -D_P Xdd_P + tau_CP^T W_C`.
fn two_port_kinematic_body(c: &Vector3<f64>, d_p: &Matrix6<f64>) -> Lft {
    let tau_cp = sdt::kinematics::tau(&(-c));
    let mut m = DMatrix::zeros(12, 12);
    m.view_mut((0, 6), (6, 6)).copy_from(&dense6(&tau_cp));
    m.view_mut((6, 0), (6, 6))
        .copy_from(&dense6(&tau_cp.transpose()));
    m.view_mut((6, 6), (6, 6)).copy_from(&(-dense6(d_p)));
    let mut inputs = wrench_names("b", "C");
    inputs.extend(accel_names("b", "P"));
    let mut outputs = accel_names("b", "C");
    outputs.extend(wrench_names("b", "P"));
    Lft::constant(m).unwrap().renamed(inputs, outputs).unwrap()
}

#[test]
fn child_port_wrenches_drive_the_joint_through_their_moment_about_the_axis() {
    // Two-port rigid body (child C at c from P), written from kinematics.
    let c = Vector3::new(1.2, -0.4, 0.3);
    let body = two_port_kinematic_body(&c, &body_model());
    let jointed = with_revolute_joint("j", &body, &axis(), &Angle::Fixed(0.3), &r0()).unwrap();
    assert_eq!(jointed.input_index("b.C.W(1)").unwrap(), 0);
    assert_eq!(jointed.output_index("b.C.Xdd(6)").unwrap(), 5);
    let d = gain_at(&jointed, &[]);
    let u = r0().transpose() * axis_vector();
    let j_axis = axial_inertia(&u);
    let mut rng = common::rng(15);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let f = Vector3::new(rng.gen(), rng.gen(), rng.gen());
        let t = Vector3::new(rng.gen(), rng.gen(), rng.gen());
        let mut input = DVector::zeros(13);
        input.rows_mut(0, 3).copy_from(&f);
        input.rows_mut(3, 3).copy_from(&t);
        let y = &d * input;
        // Parent clamped, Cm = 0: the moment about the axis through P.
        let thdd = u.dot(&(t + c.cross(&f))) / j_axis;
        // The child point follows the rotation about the axis through P.
        let a_c = (u * thdd).cross(&c);
        worst = worst
            .max((y[12] - thdd).abs() / thdd.abs())
            .max((y.rows(0, 3) - a_c).amax() / a_c.norm())
            .max((y.rows(3, 3) - u * thdd).amax() / thdd.abs());
    }
    eprintln!("child port through the joint: max rel error {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn a_body_without_inertia_about_the_axis_is_refused() {
    // A point mass on the joint axis: no inertia about it.
    let u = r0().transpose() * axis_vector();
    let d = rigid_model(5.0, &Matrix3::zeros(), &(u * -0.7));
    let err = with_revolute_joint(
        "j",
        &parent_port_body(&d),
        &axis(),
        &Angle::Fixed(0.0),
        &r0(),
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, Error::Block { .. }), "{err:?}");
    assert!(
        msg.contains("`j`")
            && msg.contains("residual mass is singular about the joint axis")
            && msg.contains("shaft inertia"),
        "{msg}"
    );
    // The same point mass off the axis is accepted.
    let off = rigid_model(5.0, &Matrix3::zeros(), &Vector3::new(0.3, 0.1, -0.2));
    assert!(with_revolute_joint(
        "j",
        &parent_port_body(&off),
        &axis(),
        &Angle::Fixed(0.0),
        &r0()
    )
    .is_ok());
}

// -------------------------------------------------------- spring-damper

struct SpringGeometry {
    o: Vector3<f64>,
    c: Vector3<f64>,
    p: Vector3<f64>,
}

fn geometry() -> SpringGeometry {
    SpringGeometry {
        o: Vector3::new(0.5, -0.2, 1.0),
        c: Vector3::new(1.5, 0.3, 0.8),
        p: Vector3::new(-0.4, 0.9, 0.2),
    }
}

fn spd(rng: &mut impl Rng, scale: f64) -> Matrix6<f64> {
    let a = Matrix6::from_fn(|_, _| rng.gen_range(-1.0..1.0));
    (a * a.transpose() + Matrix6::identity()) * scale
}

fn spring(k: &Matrix6<f64>, d: &Matrix6<f64>) -> Lft {
    let g = geometry();
    let v = |x: &Vector3<f64>| vec3(x.x, x.y, x.z);
    spring_damper(
        "s",
        &SpringDamperData {
            center: v(&g.o),
            child_point: v(&g.c),
            parent_point: v(&g.p),
            stiffness: numbers6(k),
            damping: numbers6(d),
        },
    )
    .unwrap()
}

/// A wrench `[F; T_A]` at `A` moved to `B`: `T_B = T_A + BA x F`.
fn moved(w: &DVector<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> DVector<f64> {
    let f = Vector3::new(w[0], w[1], w[2]);
    let t = Vector3::new(w[3], w[4], w[5]) + (a - b).cross(&f);
    DVector::from_iterator(6, [f.x, f.y, f.z, t.x, t.y, t.z])
}

#[test]
fn spring_wrenches_are_k_delta_transported_and_balance() {
    let mut rng = common::rng(21);
    let (k, d) = (spd(&mut rng, 100.0), spd(&mut rng, 2.0));
    let model = spring(&k, &d);
    assert_eq!((model.nu(), model.ny(), model.nx()), (12, 12, 12));
    assert_eq!(model.input_index("s.P.Xdd(1)").unwrap(), 6);
    assert_eq!(model.output_index("s.C.W(1)").unwrap(), 0);
    let sys = model.nominal().unwrap();
    let g = geometry();
    let q = Vector3::new(3.0, -1.0, 2.0);
    let (mut worst, mut balance) = (0.0f64, 0.0f64);
    for _ in 0..20 {
        let delta = DVector::from_fn(6, |_, _| rng.gen_range(-1.0..1.0));
        let rate = DVector::from_fn(6, |_, _| rng.gen_range(-1.0..1.0));
        let mut x = DVector::zeros(12);
        x.rows_mut(0, 6).copy_from(&delta);
        x.rows_mut(6, 6).copy_from(&rate);
        let y = sys.c() * &x;
        let f = dense6(&k) * &delta + dense6(&d) * &rate;
        let want_c = -moved(&f, &g.o, &g.c);
        let want_p = moved(&f, &g.o, &g.p);
        let (w_c, w_p) = (y.rows(0, 6).clone_owned(), y.rows(6, 6).clone_owned());
        worst = worst
            .max((&w_c - &want_c).amax() / f.amax())
            .max((&w_p - &want_p).amax() / f.amax());
        // Action and reaction: the two wrenches cancel at any common point.
        balance = balance.max((moved(&w_c, &g.c, &q) + moved(&w_p, &g.p, &q)).amax() / f.amax());
    }
    // The relative acceleration at O is that of the child's material point
    // at O minus the parent's: a_O = a_C + wd x CO.
    let b = sys.b();
    let mut kin = 0.0f64;
    for _ in 0..10 {
        let xc = DVector::from_fn(6, |_, _| rng.gen_range(-1.0..1.0));
        let xp = DVector::from_fn(6, |_, _| rng.gen_range(-1.0..1.0));
        let mut u = DVector::zeros(12);
        u.rows_mut(0, 6).copy_from(&xc);
        u.rows_mut(6, 6).copy_from(&xp);
        let dd = (b * u).rows(6, 6).clone_owned();
        let at_o = |x: &DVector<f64>, from: &Vector3<f64>| {
            let wd = Vector3::new(x[3], x[4], x[5]);
            let a = Vector3::new(x[0], x[1], x[2]) + wd.cross(&(g.o - from));
            DVector::from_iterator(6, [a.x, a.y, a.z, wd.x, wd.y, wd.z])
        };
        kin = kin.max((dd - (at_o(&xc, &g.c) - at_o(&xp, &g.p))).amax());
    }
    eprintln!("spring-damper: wrench error {worst:e}, balance {balance:e}, kinematics {kin:e}");
    assert!(
        worst < 1e-13 && balance < 1e-13 && kin < 1e-13,
        "{worst:e} {balance:e} {kin:e}"
    );
}

#[test]
fn spring_port_stiffness_is_symmetric_and_rigid_motions_store_no_energy() {
    let mut rng = common::rng(22);
    let k = spd(&mut rng, 50.0);
    let sys = spring(&k, &(k * 0.01)).nominal().unwrap();
    // Port displacements q = [q_C; q_P] give delta = B_dd q (the kinematic
    // rows of B), and the wrenches on the bodies are C_delta delta: the port
    // stiffness is -C_delta B_dd.
    let b_dd = sys.b().rows(6, 6).clone_owned();
    let c_delta = sys.c().columns(0, 6).clone_owned();
    let stiffness = -(&c_delta * &b_dd);
    let asym = (&stiffness - stiffness.transpose()).amax() / stiffness.amax();
    let smallest = stiffness.clone().symmetric_eigen().eigenvalues.min() / stiffness.amax();
    // Both bodies moving as one rigid twist xi at Q: q_C = tau_CQ xi, q_P = tau_PQ xi.
    let g = geometry();
    let q = Vector3::new(-2.0, 0.5, 1.0);
    let mut rigid = DMatrix::zeros(12, 6);
    rigid
        .view_mut((0, 0), (6, 6))
        .copy_from(&dense6(&sdt::kinematics::tau(&(q - g.c))));
    rigid
        .view_mut((6, 0), (6, 6))
        .copy_from(&dense6(&sdt::kinematics::tau(&(q - g.p))));
    let stored = (&stiffness * rigid).amax() / stiffness.amax();
    eprintln!("spring port stiffness: asymmetry {asym:e}, smallest eigenvalue {smallest:e}, rigid-motion wrench {stored:e}");
    assert!(asym < 1e-13 && smallest > -1e-12 && stored < 1e-13);
}

/// Generalised eigenvalues `K phi = w^2 M phi` (ascending), by `L^-1 K L^-T`.
fn generalised_eigenvalues(k: &Matrix6<f64>, m: &Matrix6<f64>) -> Vec<f64> {
    let l = m.cholesky().unwrap().l();
    let l_inv = l.try_inverse().unwrap();
    let s = l_inv * k * l_inv.transpose();
    let mut w2: Vec<f64> = (0.5 * (s + s.transpose()))
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    w2.sort_by(f64::total_cmp);
    w2
}

#[test]
fn rigid_body_on_a_spring_has_the_generalised_eigenvalues_of_k_and_m() {
    let mut rng = common::rng(23);
    let k = spd(&mut rng, 400.0);
    let g = geometry();
    // The child body: centre of mass G, attached at C; its model at O.
    let com = Vector3::new(1.1, 0.6, 0.4);
    let d_c = rigid_model(MASS, &inertia_g(), &(g.c - com));
    let m_o = rigid_model(MASS, &inertia_g(), &(g.o - com));
    let w2 = generalised_eigenvalues(&k, &m_o);
    // Rayleigh damping D = a M_O + b K: mode j has 2 zeta w = a + b w^2.
    let (a, b) = (0.05, 0.002);
    for (damping, label) in [
        (Matrix6::zeros(), "undamped"),
        (m_o * a + k * b, "Rayleigh"),
    ] {
        let model = spring(&k, &damping);
        // Parent clamped (Xdd_P = 0); the free body: Xdd_C = D_C^-1 W_{s/.,C}.
        let child = model
            .select(&(0..6).collect::<Vec<_>>(), &(0..6).collect::<Vec<_>>())
            .unwrap();
        let inverse = Lft::constant(dense6(&d_c.try_inverse().unwrap())).unwrap();
        let closed = child.feedback(&inverse, FeedbackSign::Positive).unwrap();
        let poles = closed.nominal().unwrap().poles().unwrap();
        let want: Vec<Complex64> = w2
            .iter()
            .flat_map(|&w2| {
                let two_zeta_w = if label == "undamped" { 0.0 } else { a + b * w2 };
                hinge_poles(1.0, two_zeta_w, w2)
            })
            .collect();
        let scale = w2.last().unwrap().sqrt();
        let err = match_distance(&poles, &want) / scale;
        eprintln!("rigid body on a spring ({label}): pole rel error {err:e}");
        assert!(err < 1e-9, "{label}: {poles:?} vs {want:?}");
    }
}

#[test]
fn spring_data_is_checked_and_parameters_occur_once() {
    let mut rng = common::rng(24);
    let k = spd(&mut rng, 10.0);
    let g = geometry();
    let v = |x: &Vector3<f64>| vec3(x.x, x.y, x.z);
    let data = |stiffness: sdt::blocks::spring_damper::Mat6| SpringDamperData {
        center: v(&g.o),
        child_point: v(&g.c),
        parent_point: v(&g.p),
        stiffness,
        damping: numbers6(&(k * 0.1)),
    };
    // One diagonal stiffness entry as a parameter: one occurrence.
    let kz = Parameter::new("kz", k[(2, 2)], Range::Percent(30.0)).unwrap();
    let mut entries = numbers6(&k);
    entries[2][2] = Value::from(&kz);
    let para = spring_damper("s", &data(entries)).unwrap();
    assert_eq!(para.occurrences(), vec![("kz".to_string(), 1)]);
    let mut shifted = k;
    shifted[(2, 2)] *= 1.2;
    let want = spring(&shifted, &(k * 0.1)).nominal().unwrap();
    let got = para.eval(&[("kz", shifted[(2, 2)])]).unwrap();
    let err = relative(got.c(), want.c()).max(relative(got.b(), want.b()));
    assert!(err < 1e-14, "{err:e}");
    // Not symmetric, not positive semi-definite: refused, naming the block.
    let mut skewed = k;
    skewed[(0, 1)] += 1.0;
    let mut indefinite = k;
    indefinite[(3, 3)] = -50.0;
    for (bad, what) in [(skewed, "symmetric"), (indefinite, "semi-definite")] {
        let msg = spring_damper("s", &data(numbers6(&bad)))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("`s`") && msg.contains(what), "{msg}");
    }
}

// ------------------------------------------- flexible body with a joint

/// The panel of the MODEL_FORMAT.md example (body frame, P at the origin),
/// with a 2 % damping ratio; `participation` replaces its modes' rows when given.
fn panel(participation: Option<Vec<[f64; 6]>>) -> (FlexibleBodyData, Vec<(f64, [f64; 6])>) {
    let modes: Vec<(f64, [f64; 6])> = match participation {
        Some(rows) => rows.into_iter().map(|l| (8.0, l)).collect(),
        None => vec![
            (5.6, [0.0, 0.0, 2.5, 4.0, 0.0, 0.0]),
            (19.3, [1.2, 0.0, 0.0, 0.0, 0.0, -1.9]),
            (35.4, [0.0, 0.0, 1.1, 0.7, 0.0, 0.0]),
        ],
    };
    let data = FlexibleBodyData {
        mass: 18.0.into(),
        inertia: diag3(6.0, 1.0, 6.0),
        com: vec3(0.0, 1.75, 0.0),
        parent: vec3(0.0, 0.0, 0.0),
        damping: 0.02.into(),
        modes: modes
            .iter()
            .map(|(w, l)| Mode {
                omega: (*w).into(),
                damping: None,
                participation: l.map(Value::Number),
                shapes: vec![],
            })
            .collect(),
        children: vec![],
    };
    (data, modes)
}

fn panel_rigid_model() -> Matrix6<f64> {
    rigid_model(
        18.0,
        &Matrix3::from_diagonal(&Vector3::new(6.0, 1.0, 6.0)),
        &Vector3::new(0.0, -1.75, 0.0),
    )
}

/// `e^T D(s) e`, `D(s) = D_P - sum_j l_j^T l_j s^2 / (s^2 + 2 xi w_j s + w_j^2)`.
fn axial_direct_model(modes: &[(f64, [f64; 6])], e: &Vector6<f64>, s: Complex64) -> Complex64 {
    let d_p = panel_rigid_model();
    let mut total = Complex64::new(e.dot(&(d_p * e)), 0.0);
    for (w, l) in modes {
        let le = Vector6::from_row_slice(l).dot(e);
        total -= le * le * s * s / (s * s + 2.0 * 0.02 * w * s + w * w);
    }
    total
}

#[test]
fn jointed_flexible_body_drives_the_joint_through_its_axial_direct_model() {
    // Joint axis along the panel's x (its hinge line through P), any orientation.
    let x_b = Vector3::x();
    let axis_parent = UnitAxis::new(r0() * x_b, "axis").unwrap().0;
    let (data, modes) = panel(None);
    let body = flexible_body("sa", &data).unwrap();
    let jointed = with_revolute_joint("j", &body, &axis_parent, &Angle::Fixed(0.8), &r0()).unwrap();
    assert_eq!((jointed.nu(), jointed.ny(), jointed.nx()), (7, 7, 6));
    let sys = jointed.nominal().unwrap();
    let e = Vector6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    // Parent clamped: thdd = Cm / (e^T D(s) e), from 0 to well past the modes.
    let mut worst = 0.0f64;
    for w in [1e-3, 0.5, 5.0, 5.6, 21.0, 35.4, 300.0] {
        let s = Complex64::new(0.0, w);
        let want = 1.0 / axial_direct_model(&modes, &e, s);
        let got = common::dense_response(&sys, w)[(6, 6)];
        worst = worst.max((got - want).norm() / want.norm());
    }
    // The static gain is the rigid body's 1 / J_axis (6 + 18 * 1.75^2 about x through P).
    let j_axis = 6.0 + 18.0 * 1.75 * 1.75;
    let at_rest = common::dense_response(&sys, 0.0)[(6, 6)].re * j_axis - 1.0;
    // The poles are the roots of e^T D(s) e prod_j (s^2 + 2 xi w_j s + w_j^2):
    // the modes pinned about the axis, and the modes that do not move it.
    let poles = sys.poles().unwrap();
    let pinned = poles
        .iter()
        .map(|&p| {
            let (mut num, mut scale) = (axial_direct_model(&modes, &e, p), j_axis);
            for (w, _) in &modes {
                num *= p * p + 2.0 * 0.02 * w * p + w * w;
                scale *= p.norm_sqr() + w * w;
            }
            num.norm() / scale
        })
        .fold(0.0, f64::max);
    eprintln!(
        "jointed flexible body: thdd/Cm rel error {worst:e}, static {at_rest:e}, characteristic polynomial at the poles {pinned:e}"
    );
    assert!(worst < 1e-10 && at_rest.abs() < 1e-10 && pinned < 1e-9);
}

#[test]
fn flexible_body_with_singular_residual_inertia_about_the_axis_is_refused() {
    // One mode carrying all the inertia about x: l = D_P e / sqrt(e^T D_P e),
    // so the residual D_P - l^T l is PSD and e^T (D_P - l^T l) e = 0.
    let d_p = panel_rigid_model();
    let e = Vector6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    let l = d_p * e / e.dot(&(d_p * e)).sqrt();
    let (data, _) = panel(Some(vec![[l[0], l[1], l[2], l[3], l[4], l[5]]]));
    let body = flexible_body("sa", &data).unwrap();
    let err = with_revolute_joint(
        "j",
        &body,
        &UnitAxis::x(),
        &Angle::Fixed(0.0),
        &Matrix3::identity(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("residual mass is singular about the joint axis")
            && err.contains("shaft inertia"),
        "{err}"
    );
    // About z the same body keeps a residual inertia and is accepted.
    assert!(with_revolute_joint(
        "j",
        &body,
        &UnitAxis::z(),
        &Angle::Fixed(0.0),
        &Matrix3::identity()
    )
    .is_ok());
}

// ------------------------------------------------ rigid_body with a joint

/// The body of the tests above as a `blocks::rigid` two-port body (child
/// `C` at `c` from `P`, parent `P` declared last), origin `O` away from both.
fn rigid_block(mass: Value, c: &Vector3<f64>) -> Lft {
    let op = Vector3::new(0.2, -0.1, 0.4);
    let og = op - g_to_p();
    let j = inertia_g();
    let inertia: Mat3 = std::array::from_fn(|r| std::array::from_fn(|k| Value::Number(j[(r, k)])));
    let point = |x: Vector3<f64>| vec3(x.x, x.y, x.z);
    let data = RigidBodyData {
        mass,
        inertia,
        com: point(og),
        ports: vec![("C".into(), point(op + c)), ("P".into(), point(op))],
    };
    rigid_body("b", &data, Some(1)).unwrap()
}

#[test]
fn rigid_body_block_with_a_joint_equals_the_kinematic_body_with_a_joint() {
    let c = Vector3::new(1.2, -0.4, 0.3);
    let m = Parameter::new("m", MASS, Range::Percent(10.0)).unwrap();
    let theta = full_turn("theta");
    let angle = Angle::Param {
        parameter: theta,
        negated: false,
        offset: 0.0,
    };
    let block = rigid_block(Value::from(&m), &c);
    let jointed = with_revolute_joint("j", &block, &axis(), &angle, &r0()).unwrap();
    let count = |name: &str| {
        jointed
            .occurrences()
            .into_iter()
            .find(|(n, _)| n == name)
            .map_or(0, |(_, r)| r)
    };
    eprintln!(
        "jointed rigid_body: mass occurs {} times (body alone {}), theta {}",
        count("m"),
        block.occurrences()[0].1,
        count("theta")
    );
    assert!(count("m") <= 3 && count("theta") <= 16);
    assert_eq!(jointed.input_index("b.C.W(1)").unwrap(), 0);
    assert_eq!(jointed.input_index("j.parent.Xdd(1)").unwrap(), 6);
    let mut rng = common::rng(31);
    let mut worst = 0.0f64;
    for _ in 0..40 {
        let (mass, value) = (
            rng.gen_range(0.9 * MASS..1.1 * MASS),
            rng.gen_range(-PI..PI),
        );
        let d_p = rigid_model(mass, &inertia_g(), &g_to_p());
        let reference = with_revolute_joint(
            "j",
            &two_port_kinematic_body(&c, &d_p),
            &axis(),
            &Angle::Fixed(value),
            &r0(),
        )
        .unwrap();
        worst = worst.max(relative(
            &gain_at(&jointed, &[("m", mass), ("theta", value)]),
            &gain_at(&reference, &[]),
        ));
    }
    eprintln!("jointed rigid_body vs kinematic body: max rel error {worst:e}");
    assert!(worst < 1e-10, "{worst:e}");
}
