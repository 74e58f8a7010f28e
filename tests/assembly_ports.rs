//! Inputs and outputs at every kind of point: a free flexible base that
//! carries a joint, a clamped base, a body's own joint point, the wrench of
//! a joint inside a closed loop. Each is checked against a model built
//! another way or against the mass matrix computed here.

mod common;

use nalgebra::{DMatrix, Matrix3, Vector3};
use sdt::assembly::Model;
use sdt::kinematics::{rigid_model, tau};

fn build(text: &str) -> sdt::Result<Model> {
    common::build_model(text, "test.toml")
}

fn model(text: &str) -> Model {
    build(text).unwrap_or_else(|e| panic!("{e}"))
}

fn dm<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

/// Largest difference of the frequency responses of two nominal models at
/// a few frequencies, relative to the largest entry.
fn response_difference(a: &Model, b: &Model) -> f64 {
    let w = [0.0, 0.7, 3.1, 20.0];
    let ga = a.lft.nominal().unwrap().freqresp(&w).unwrap().response;
    let gb = b.lft.nominal().unwrap().freqresp(&w).unwrap().response;
    let mut scale: f64 = 0.0;
    let mut diff: f64 = 0.0;
    for (x, y) in ga.iter().zip(&gb) {
        assert_eq!(x.shape(), y.shape());
        scale = scale.max(y.iter().map(|z| z.norm()).fold(0.0, f64::max));
        diff = diff.max((x - y).iter().map(|z| z.norm()).fold(0.0, f64::max));
    }
    diff / scale
}

/// An arm (2 kg, its centre of mass 0.5 m along its x) on a revolute joint
/// about z at the hub's point `J`: put in place of `ARM`.
const ARM: &str = r#"[bodies.arm]
kind = "rigid"
mass = 2
inertia = [[0.1, 0, 0], [0, 0.2, 0], [0, 0, 0.3]]
com = [0.5, 0, 0]
points = { A = [0, 0, 0] }
[joints.j]
kind = "revolute"
parent = "hub.J"
child = "arm.A"
axis = [0, 0, 1]"#;

/// A hub (rigid or flexible, `HUB`) free at `P`, an arm on a revolute
/// joint at `J`, a wrench input at a third point `Q`.
const FREE_HUB: &str = r#"
name = "free_hub"
[bodies.hub]
HUB
mass = 10
inertia = [[2, 0, 0], [0, 3, 0], [0, 0, 4]]
com = [0.1, 0.05, 0]
points = { P = [0, 0, 0], J = [1, 0, 0], Q = [0, 0.5, 0.2] }
ARM
[base]
body = "hub"
point = "P"
free = true
[[inputs]]
name = "u"
torque = "j"
[[inputs]]
name = "W_Q"
wrench = "hub.Q"
[[outputs]]
name = "Xdd_P"
accel = "hub.P"
[[outputs]]
name = "thdd"
joint_accel = "j"
"#;

fn flexible_hub(participation: &str, shape_j: &str, shape_q: &str) -> String {
    FREE_HUB.replace("ARM", ARM).replace(
        "HUB",
        &format!(
            "kind = \"flexible\"\ndamping = 0.02\nmodes = [{{ omega = 3.0, participation = {participation}, shapes = {{ J = {shape_j}, Q = {shape_q} }} }}]"
        ),
    )
}

#[test]
fn a_flexible_free_base_carries_a_joint_torque_and_a_wrench_input() {
    let rigid = model(
        &FREE_HUB
            .replace("ARM", ARM)
            .replace("HUB", "kind = \"rigid\""),
    );
    // Modes that neither the base point nor the ports see: the rigid hub.
    let zero = "[0, 0, 0, 0, 0, 0]";
    let decoupled = model(&flexible_hub(zero, zero, zero));
    let diff = response_difference(&decoupled, &rigid);
    assert!(diff < 1e-12, "{diff:e}");
    // Coupled modes: at s = 0 they are static, and the accelerations are
    // those of the composite rigid mass in the coordinates [Xdd_P; theta].
    let coupled = model(&flexible_hub(
        "[0.3, 0.8, 0, 0, 0, 0.5]",
        "[0.1, 0.2, 0, 0, 0, 0.3]",
        "[0.05, 0, 0.1, 0, 0.2, 0]",
    ));
    assert_eq!(coupled.lft.nx(), 2);
    let gain = coupled
        .lft
        .nominal()
        .unwrap()
        .dcgain()
        .unwrap()
        .matrix()
        .unwrap();
    let hub = rigid_model(
        10.0,
        &Matrix3::from_diagonal(&Vector3::new(2.0, 3.0, 4.0)),
        &(-Vector3::new(0.1, 0.05, 0.0)),
    );
    let arm = rigid_model(
        2.0,
        &Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.3)),
        &(-Vector3::new(0.5, 0.0, 0.0)),
    );
    let t_jp = dm(&tau(&Vector3::new(-1.0, 0.0, 0.0))); // Xdd_J = t_jp Xdd_P
    let mut e = DMatrix::zeros(6, 1);
    e[5] = 1.0;
    let arm = dm(&arm);
    let mut mass = DMatrix::zeros(7, 7);
    mass.view_mut((0, 0), (6, 6))
        .copy_from(&(dm(&hub) + t_jp.transpose() * &arm * &t_jp));
    mass.view_mut((0, 6), (6, 1))
        .copy_from(&(t_jp.transpose() * &arm * &e));
    mass.view_mut((6, 0), (1, 6))
        .copy_from(&(e.transpose() * &arm * &t_jp));
    mass.view_mut((6, 6), (1, 1))
        .copy_from(&(e.transpose() * &arm * &e));
    // Generalised forces of [u; W_Q]: u on theta, W_Q through tau_QP^T.
    let t_qp = dm(&tau(&Vector3::new(0.0, -0.5, -0.2)));
    let mut forces = DMatrix::zeros(7, 7);
    forces[(6, 0)] = 1.0;
    forces.view_mut((0, 1), (6, 6)).copy_from(&t_qp.transpose());
    let expected = mass.try_inverse().unwrap() * forces;
    let err = (&gain - &expected).amax() / expected.amax();
    assert!(err < 1e-10, "{err:e}\n{gain}\n{expected}");
}

/// A clamped hub (`HUB`) held at `B`, an arm on a revolute joint at `J`.
const CLAMPED_HUB: &str = r#"
name = "clamped_hub"
[bodies.hub]
HUB
mass = 10
inertia = [[2, 0, 0], [0, 3, 0], [0, 0, 4]]
com = [0.1, 0, 0]
points = { B = [0, 0, 0], J = [1, 0, 0] }
ARM
[base]
body = "hub"
point = "B"
free = false
[[inputs]]
name = "u"
torque = "j"
INPUTS
[[outputs]]
name = "thdd"
joint_accel = "j"
OUTPUTS
"#;

#[test]
fn a_wrench_at_the_point_of_a_clamped_base_goes_into_the_clamp() {
    let flexible = "kind = \"flexible\"\ndamping = 0.02\nmodes = [{ omega = 3.0, participation = [0.3, 0.8, 0, 0, 0, 0.5], shapes = { J = [0.1, 0.2, 0, 0, 0, 0.3] } }]";
    for hub in ["kind = \"rigid\"", flexible] {
        let plain = model(
            &CLAMPED_HUB
                .replace("ARM", ARM)
                .replace("HUB", hub)
                .replace("INPUTS", "")
                .replace("OUTPUTS", ""),
        );
        let with = model(
            &CLAMPED_HUB
                .replace("ARM", ARM)
                .replace("HUB", hub)
                .replace("INPUTS", "[[inputs]]\nname = \"W_B\"\nwrench = \"hub.B\"")
                .replace(
                    "OUTPUTS",
                    "[[outputs]]\nname = \"Xdd_B\"\naccel = \"hub.B\"",
                ),
        );
        assert_eq!((with.lft.nu(), with.lft.ny()), (7, 7));
        let w = [0.0, 0.9, 4.0];
        let g = with.lft.nominal().unwrap().freqresp(&w).unwrap().response;
        let g0 = plain.lft.nominal().unwrap().freqresp(&w).unwrap().response;
        for (a, b) in g.iter().zip(&g0) {
            // The clamp takes the wrench and does not move.
            let (columns, rows) = (a.columns(1, 6), a.rows(1, 6));
            let rest = columns.iter().chain(rows.iter());
            assert!(rest.map(|z| z.norm()).fold(0.0, f64::max) < 1e-14, "{a}");
            assert!((a[(0, 0)] - b[(0, 0)]).norm() < 1e-14 * b[(0, 0)].norm());
        }
    }
    // Rigid hub: the arm turns about J with its inertia there.
    let rigid = model(
        &CLAMPED_HUB
            .replace("ARM", ARM)
            .replace("HUB", "kind = \"rigid\"")
            .replace("INPUTS", "")
            .replace("OUTPUTS", ""),
    );
    let d = rigid.lft.nominal().unwrap().d().clone();
    assert!((d[(0, 0)] - 1.0 / (0.3 + 2.0 * 0.25)).abs() < 1e-14);
}

#[test]
fn an_input_and_an_output_at_a_body_s_own_joint_point() {
    // The arm's own joint point A, against a point A2 declared at the same place.
    let own = FREE_HUB.replace("ARM", ARM).replace("HUB", "kind = \"rigid\"")
        + "[[inputs]]\nname = \"W_A\"\nwrench = \"arm.A\"\n[[outputs]]\nname = \"Xdd_A\"\naccel = \"arm.A\"\n";
    let twin = own
        .replace(
            "points = { A = [0, 0, 0] }",
            "points = { A = [0, 0, 0], A2 = [0, 0, 0] }",
        )
        .replace("\"arm.A\"\n[[outputs]]", "\"arm.A2\"\n[[outputs]]")
        .replace("accel = \"arm.A\"", "accel = \"arm.A2\"");
    assert_ne!(own, twin);
    let (own, twin) = (model(&own), model(&twin));
    assert_eq!((own.lft.nu(), own.lft.ny()), (13, 13));
    let d = own.lft.nominal().unwrap().d().clone();
    assert!(d.amax() > 0.1);
    assert!((&d - twin.lft.nominal().unwrap().d()).amax() < 1e-12 * d.amax());
    // The arm's angular acceleration about z is the hub's plus the joint's.
    for col in 0..13 {
        assert!((d[(12, col)] - d[(6, col)] - d[(5, col)]).abs() < 1e-12 * d.amax());
    }
    // A flexible arm: its modes are clamped at A, so a port there has no shape.
    let flexible_arm = |text: &str| {
        text.replace(
            "[bodies.arm]\nkind = \"rigid\"",
            "[bodies.arm]\nkind = \"flexible\"\ndamping = 0.05\nmodes = [{ omega = 2.0, participation = [0, 0.6, 0, 0, 0, 0.4] SHAPES }]",
        )
    };
    let own_text = flexible_arm(
        &(FREE_HUB.replace("ARM", ARM).replace("HUB", "kind = \"rigid\"")
            + "[[inputs]]\nname = \"W_A\"\nwrench = \"arm.A\"\n[[outputs]]\nname = \"Xdd_A\"\naccel = \"arm.A\"\n"),
    )
    .replace(" SHAPES", "");
    let twin_text = own_text
        .replace(
            "points = { A = [0, 0, 0] }",
            "points = { A = [0, 0, 0], A2 = [0, 0, 0] }",
        )
        .replace("0.4] }]", "0.4], shapes = { A2 = [0, 0, 0, 0, 0, 0] } }]")
        .replace("\"arm.A\"\n[[outputs]]", "\"arm.A2\"\n[[outputs]]")
        .replace("accel = \"arm.A\"", "accel = \"arm.A2\"");
    let diff = response_difference(&model(&own_text), &model(&twin_text));
    assert!(diff < 1e-12, "{diff:e}");
}

#[test]
fn a_joint_wrench_inside_a_closed_loop_balances_the_closure() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/models/four_bar.toml"
    ))
    .unwrap();
    let m = model(&format!(
        "{text}\n[[outputs]]\nname = \"W_j3\"\nwrench = \"j3\"\n"
    ));
    assert_eq!(m.lft.ny(), 15);
    let (h, l1) = (0.01, 0.75);
    let m1 = 2700.0 * h * h * l1;
    let inertia = Matrix3::from_diagonal(&Vector3::new(
        m1 * h * h / 6.0,
        m1 * (h * h + l1 * l1) / 12.0,
        m1 * (h * h + l1 * l1) / 12.0,
    ));
    // Link 3 turns about its pinned tip B at thdd1 - thdd2 + thdd3 (joint 2
    // turns about -z), B at rest: the joint's wrench at A and the pin's at
    // B, both on link 3 in its frame, give it that acceleration.
    let d_b = dm(&rigid_model(
        m1,
        &inertia,
        &Vector3::new(l1 / 2.0, 0.0, 0.0),
    ));
    let t_ab = dm(&tau(&Vector3::new(l1, 0.0, 0.0)));
    for theta in [0.3, 1.2, 2.6] {
        let d = m.lft.eval(&[("theta", theta)]).unwrap().d().clone();
        let alpha = d[(0, 0)] - d[(1, 0)] + d[(2, 0)];
        let w_pin = d.view((3, 0), (6, 1)).clone_owned();
        let w_a = d.view((9, 0), (6, 1)).clone_owned();
        let mut xdd_b = DMatrix::zeros(6, 1);
        xdd_b[5] = alpha;
        let balance = t_ab.transpose() * &w_a + w_pin - &d_b * xdd_b;
        assert!(balance.amax() < 1e-12, "theta = {theta}: {balance}");
        // No motor at joint 3: no torque about its axis.
        assert!(w_a[5].abs() < 1e-12, "{}", w_a[5]);
        assert!(w_a.amax() > 0.05);
    }
}
