//! Revolute joints with a shaft inertia (`shaft_inertia`), against the
//! closed form of a body turning about a fixed axis.

mod common;

use sdt::assembly::Model;

fn build(text: &str) -> sdt::Result<Model> {
    common::build_model(text, "shaft.toml")
}

/// A rod along the joint axis x (`ROD`: by default 2 kg, inertia `IXX`
/// about its own axis, 0.1 across) on a clamped ground, driven by the joint
/// torque `u`.
const ROD: &str = r#"
name = "rod"
[params.theta]
nominal = 0.3
range = [-1, 1]
angle = true
[params.jm]
nominal = 0.02
range = [0.01, 0.04]
[bodies.ground]
kind = "massless"
points = { O = [0, 0, 0] }
[bodies.rod]
ROD
points = { A = [0, 0, 0], B = [1, 0, 0] }
[joints.j]
kind = "revolute"
parent = "ground.O"
child = "rod.A"
axis = [1, 0, 0]
angle = "theta"
SHAFT
[base]
body = "ground"
point = "O"
free = false
[[inputs]]
name = "u"
torque = "j"
[[outputs]]
name = "thdd"
joint_accel = "j"
[[outputs]]
name = "Xdd_B"
accel = "rod.B"
"#;

const RIGID: &str = "kind = \"rigid\"\nmass = 2\ninertia = [[IXX, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]\ncom = [0.5, 0, 0]";

fn rod(ixx: &str, shaft: &str) -> String {
    with_body(&RIGID.replace("IXX", ixx), shaft)
}

fn with_body(body: &str, shaft: &str) -> String {
    ROD.replace("ROD", body).replace("SHAFT", shaft)
}

#[test]
fn a_body_with_no_inertia_about_the_axis_is_driven_through_the_shaft() {
    // A massless rod: nothing about the axis but the shaft.
    let massless = with_body("kind = \"massless\"", "");
    let e = build(&massless).unwrap_err().to_string();
    assert!(
        e.contains("shaft.toml: joints.j: ") && e.contains("singular about the joint axis"),
        "{e}"
    );
    let e = build(&with_body("kind = \"massless\"", "shaft_inertia = 0"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("singular about the joint axis"), "{e}");
    let m = build(&with_body("kind = \"massless\"", "shaft_inertia = 0.02")).unwrap();
    let d = m.lft.nominal().unwrap().d().clone();
    assert!((d[(0, 0)] - 50.0).abs() < 1e-12 * 50.0, "{d}");
    // A rigid rod: thdd = u / (J_m + I_xx), and the tip turns about x with the shaft.
    for (ixx, jm) in [(0.01, 0.02), (0.01, 0.5), (1e-6, 0.02)] {
        let m = build(&rod(&ixx.to_string(), &format!("shaft_inertia = {jm}"))).unwrap();
        assert_eq!((m.lft.nu(), m.lft.ny(), m.lft.nx()), (1, 7, 0));
        // (The rod is symmetric about the axis: the angle drops out.)
        for theta in [-0.9, 0.3, 1.0] {
            let d = common::gain_at(&m, &[("theta", theta)]);
            let expected = 1.0 / (jm + ixx);
            assert!(
                (d[(0, 0)] - expected).abs() < 1e-12 * expected,
                "{}",
                d[(0, 0)]
            );
            assert!((d[(4, 0)] - expected).abs() < 1e-12 * expected, "{d}");
            for k in [1, 2, 3, 5, 6] {
                assert!(d[(k, 0)].abs() < 1e-12 * expected, "{d}");
            }
        }
    }
}

#[test]
fn a_flexible_body_whose_modes_take_the_axial_inertia_is_driven_through_the_shaft() {
    // One mode with participation sqrt(I_xx) about x: the residual inertia
    // about the axis is 0. Its apparent inertia about the axis is then
    // D(s) = I_xx (w^2 + 2 xi w s) / (s^2 + 2 xi w s + w^2), and
    // thdd / u = 1 / (J_m + D(s)).
    let (ixx, w, xi, jm) = (0.04f64, 5.0f64, 0.02f64, 0.01f64);
    let body = format!(
        "kind = \"flexible\"\nmass = 2\ninertia = [[{ixx}, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]\ncom = [0.5, 0, 0]\ndamping = {xi}\nmodes = [{{ omega = {w}, participation = [0, 0, 0, {}, 0, 0], shapes = {{ B = [0, 0, 0, 0.1, 0, 0] }} }}]",
        ixx.sqrt()
    );
    let e = build(&with_body(&body, "")).unwrap_err().to_string();
    assert!(e.contains("singular about the joint axis"), "{e}");
    let m = build(&with_body(&body, &format!("shaft_inertia = {jm}"))).unwrap();
    let freqs = [0.0, 1.0, 4.0, 5.0, 9.0, 60.0];
    let g = m.lft.nominal().unwrap().freqresp(&freqs).unwrap().response;
    for (f, g) in freqs.iter().zip(&g) {
        let s = nalgebra::Complex::new(0.0, *f);
        let d = (w * w + 2.0 * xi * w * s) / (s * s + 2.0 * xi * w * s + w * w) * ixx;
        let expected = 1.0 / (jm + d);
        assert!(
            (g[(0, 0)] - expected).norm() < 1e-10 * expected.norm(),
            "w = {f}: {} vs {expected}",
            g[(0, 0)]
        );
    }
}

#[test]
fn a_shaft_inertia_may_be_a_parameter_and_combines_with_a_mechanism() {
    let m = build(&rod("0.01", "shaft_inertia = \"jm\"")).unwrap();
    for jm in [0.01, 0.02, 0.04] {
        let d = common::gain_at(&m, &[("jm", jm)]);
        assert!(
            (d[(0, 0)] - 1.0 / (jm + 0.01)).abs() < 1e-12 / jm,
            "{jm}: {}",
            d[(0, 0)]
        );
    }
    // J s^2 + c s + k = 0 with J = J_m + I_xx.
    let (k, c, j) = (2.0f64, 0.1f64, 0.03f64);
    let m = build(&rod(
        "0.01",
        "shaft_inertia = 0.02\nmechanism = { stiffness = 2, damping = 0.1 }",
    ))
    .unwrap();
    assert_eq!(m.lft.nx(), 2);
    let poles = m.lft.nominal().unwrap().poles().unwrap();
    let (re, im) = (-c / (2.0 * j), (k / j - (c / (2.0 * j)).powi(2)).sqrt());
    for p in &poles {
        assert!(
            (p.re - re).abs() < 1e-9 * im && (p.im.abs() - im).abs() < 1e-9 * im,
            "{poles:?}"
        );
    }
    // Far above the hinge's mode the joint accelerates as u / J.
    let g = m.lft.nominal().unwrap().freqresp(&[1e4]).unwrap().response;
    assert!(
        (g[0][(0, 0)].re - 1.0 / j).abs() < 1e-5 / j,
        "{}",
        g[0][(0, 0)]
    );
}

#[test]
fn a_shaft_inertia_is_not_negative_and_only_on_revolute_joints() {
    let e = build(&rod("0.01", "shaft_inertia = -0.1"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("shaft.toml: joints.j.shaft_inertia: ") && e.contains("not negative"),
        "{e}"
    );
    let e = build(&rod("0.01", "shaft_inertia = \"jm - 0.02\""))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("shaft.toml: joints.j.shaft_inertia: ") && e.contains("positive"),
        "{e}"
    );
    let clamped = rod("0.01", "shaft_inertia = 0.1")
        .replace("kind = \"revolute\"", "kind = \"clamped\"")
        .replace("axis = [1, 0, 0]\nangle = \"theta\"\n", "")
        .replace(
            "name = \"u\"\ntorque = \"j\"",
            "name = \"W\"\nwrench = \"rod.B\"",
        )
        .replace("[[outputs]]\nname = \"thdd\"\njoint_accel = \"j\"\n", "");
    let e = build(&clamped).unwrap_err().to_string();
    assert!(
        e.starts_with("shaft.toml: joints.j.shaft_inertia: ") && e.contains("clamped"),
        "{e}"
    );
}

#[test]
fn a_shaft_turns_an_offset_body_in_its_own_frame() {
    // A bar along its x, the joint about z at one end, the child frame at
    // Rot(z, pi/2) Rot(z, theta) from the ground's: thdd = u / (J_m + I_zz +
    // m d^2), and the tip B = (1, 0, 0) accelerates along the bar's y.
    let text = rod(
        "0.01",
        "shaft_inertia = 0.4\norientation = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]",
    )
    .replace("axis = [1, 0, 0]", "axis = [0, 0, 1]");
    let m = build(&text).unwrap();
    let expected = 1.0 / (0.4 + 0.1 + 2.0 * 0.25);
    // Outputs in the child's frame on a fixed ground: the angle drops out.
    assert_eq!(m.occurrences("theta"), 0);
    for theta in [-0.9, 0.3, 1.0] {
        let d = common::gain_at(&m, &[("theta", theta)]);
        let want = [expected, 0.0, expected, 0.0, 0.0, 0.0, expected];
        for (k, w) in want.iter().enumerate() {
            assert!((d[(k, 0)] - w).abs() < 1e-12, "theta = {theta}: {d}");
        }
    }
}
