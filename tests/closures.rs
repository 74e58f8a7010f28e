//! Loop closures: degenerate closures refused, coincidence over the
//! parameter box, spring closures on some components.

mod common;

use sdt::assembly::Model;

fn build(text: &str) -> sdt::Result<Model> {
    common::build_model(text, "loop.toml")
}

fn four_bar() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/models/four_bar.toml"
    ))
    .unwrap()
}

fn error_of(text: &str) -> String {
    match build(text) {
        Ok(m) => panic!("accepted, {} inputs, {} outputs", m.lft.nu(), m.lft.ny()),
        Err(e) => e.to_string(),
    }
}

/// The four-bar closed by a spring on x and y instead of the rigid pin.
fn spring_four_bar() -> String {
    four_bar()
        .replace(
            "kind = \"rigid\"\na = \"bar3.B\"",
            "kind = \"spring\"\na = \"bar3.B\"",
        )
        .replace(
            "dofs = [\"x\", \"y\"]",
            "stiffness = [1e4, 1e4, 0, 0, 0, 0]\ndamping = [140, 140, 0, 0, 0, 0]",
        )
}

#[test]
fn a_closure_of_a_point_to_itself_is_refused() {
    for text in [four_bar(), spring_four_bar()] {
        let text = text.replace("b = \"ground.O4\"", "b = \"bar3.B\"");
        let e = error_of(&text);
        assert!(
            e.starts_with("loop.toml: closures[0]: ")
                && e.contains("closure `pin` joins `bar3.B` to itself"),
            "{e}"
        );
    }
}

#[test]
fn a_closure_between_two_points_of_one_body_is_refused() {
    let text = four_bar()
        .replace(
            "points = { A = [0, 0, 0], B = [\"l1\", 0, 0] }\n\n[joints.j1]",
            "points = { A = [0, 0, 0], B = [\"l1\", 0, 0], B2 = [\"l1\", 0, 0] }\n\n[joints.j1]",
        )
        .replace("b = \"ground.O4\"", "b = \"bar3.B2\"");
    assert!(text.contains("B2 = "));
    let e = error_of(&text);
    assert!(
        e.starts_with("loop.toml: closures[0]: ")
            && e.contains("closure `pin` joins two points of body `bar3`"),
        "{e}"
    );
}

#[test]
fn a_loop_that_opens_inside_the_range_is_refused() {
    // Joints 2 and 3 fixed at a right angle: the loop closes at theta = pi/2
    // only (link 1 upright, link 2 level, link 3 down to the ground).
    let text = four_bar().replace(
        "axis = [0, 0, -1]\nangle = \"theta\"",
        "axis = [0, 0, -1]\nangle = \"pi / 2\"",
    );
    let text = text.replace(
        "axis = [0, 0, 1]\nangle = \"theta\"\n\n[[closures]]",
        "axis = [0, 0, 1]\nangle = \"pi / 2\"\n\n[[closures]]",
    );
    assert_eq!(text.matches("\"pi / 2\"").count(), 3, "{text}");
    let e = error_of(&text);
    // At theta = 0, link 1 lies along x, link 2 points down (-y) and link 3
    // back along -x: its tip is at (0, -l2) instead of (l2, 0).
    let gap = 2.0f64.sqrt();
    assert!(
        e.starts_with("loop.toml: closures[0]: closure `pin`: `bar3.B` and `ground.O4` are ")
            && e.contains(&format!("{gap:.6e} m apart at theta = 0 ")),
        "{e}"
    );
    // The parallelogram closes over the whole range, corners included.
    assert!(build(&four_bar()).is_ok());
}

/// The free four-bar (tutorial 11.4) closed by the guide's spring on the
/// two in-plane translations, k = 1e4 N/m and c = 140 N s/m.
fn spring_four_bar_free(dofs: &str) -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/models/four_bar_free.toml"
    ))
    .unwrap()
    .replace(
        "kind = \"rigid\"\na = \"bar3.B\"",
        "kind = \"spring\"\na = \"bar3.B\"",
    )
    .replace(
        "dofs = [\"x\", \"y\"]",
        &format!("{dofs}stiffness = [1e4, 1e4, 0, 0, 0, 0]\ndamping = [140, 140, 0, 0, 0, 0]"),
    )
}

#[test]
fn a_spring_closure_on_two_components_has_four_states_and_the_guide_s_poles() {
    let (k, c) = (1e4f64, 140.0f64);
    // Each eigenvalue a of the closure compliance of the open mechanism at
    // pi/4 (9.8916 and 24.5008 1/kg, TUTORIALS.md 11.4) gives
    // s^2 + a c s + a k = 0.
    let mut expected: Vec<f64> = Vec::new();
    for a in [9.8916f64, 24.5008] {
        let (b, q) = (a * c, a * k);
        let root = (b * b - 4.0 * q).sqrt();
        expected.extend([(-b + root) / 2.0, (-b - root) / 2.0]);
    }
    expected.sort_by(f64::total_cmp);
    // The guide prints -73.0, -75.6, -1.31e3, -3.36e3.
    for (x, printed) in expected.iter().zip([-3357.1, -1309.3, -75.55, -72.98]) {
        assert!(
            (x - printed).abs() < 1e-4 * printed.abs(),
            "{x} vs {printed}"
        );
    }
    for dofs in ["dofs = [\"x\", \"y\"]\n", ""] {
        let text = spring_four_bar_free(dofs);
        let model = build(&text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(model.lft.nx(), 4, "{dofs}");
        let sys = model
            .lft
            .eval(&[("theta", std::f64::consts::FRAC_PI_4)])
            .unwrap();
        let mut poles: Vec<f64> = sys
            .poles()
            .unwrap()
            .iter()
            .map(|p| {
                assert!(p.im.abs() < 1e-9 * p.norm(), "{p}");
                p.re
            })
            .collect();
        poles.sort_by(f64::total_cmp);
        for (p, x) in poles.iter().zip(&expected) {
            assert!((p - x).abs() < 2e-4 * x.abs(), "{poles:?} vs {expected:?}");
        }
        // Statically the spring is the pin (TUTORIALS.md 11.4).
        let rigid = build(
            &std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/examples/models/four_bar_free.toml"
            ))
            .unwrap(),
        )
        .unwrap();
        let pin = rigid
            .lft
            .eval(&[("theta", std::f64::consts::FRAC_PI_4)])
            .unwrap();
        let g = sys.dcgain().unwrap().matrix().unwrap();
        let err = (&g - pin.d()).amax() / pin.d().amax();
        assert!(err < 1e-9, "{err:e}");
    }
}

#[test]
fn a_spring_closure_refuses_stiffness_outside_its_dofs() {
    let text = spring_four_bar_free("dofs = [\"x\"]\n");
    let e = error_of(&text);
    assert!(
        e.starts_with("loop.toml: closures[0]: ")
            && e.contains("stiffness K has entry (2, 2) outside"),
        "{e}"
    );
}

#[test]
fn a_spring_on_one_component_between_an_arm_and_the_ground_has_two_states() {
    // An arm (2 kg, I_zz 0.3 at its centre 0.5 m out) pinned at the ground's
    // O about z, its tip T (L = 1 m) tied to the ground point G by a spring
    // on y: J s^2 + c L^2 s + k L^2 = 0 with J = I_zz + m 0.5^2.
    let text = r#"
name = "tied_arm"
[bodies.ground]
kind = "massless"
points = { O = [0, 0, 0], G = [1, 0, 0] }
[bodies.arm]
kind = "rigid"
mass = 2
inertia = [[0.1, 0, 0], [0, 0.2, 0], [0, 0, 0.3]]
com = [0.5, 0, 0]
points = { A = [0, 0, 0], T = [1, 0, 0] }
[joints.j]
kind = "revolute"
parent = "ground.O"
child = "arm.A"
axis = [0, 0, 1]
[[closures]]
name = "tie"
kind = "spring"
a = "arm.T"
b = "ground.G"
dofs = ["y"]
stiffness = [0, 50, 0, 0, 0, 0]
damping = [0, 0.4, 0, 0, 0, 0]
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
"#;
    let m = build(text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.lft.nx(), 2);
    let (j, k, c) = (0.3 + 2.0 * 0.25, 50.0f64, 0.4f64);
    let (re, im) = (-c / (2.0 * j), (k / j - (c / (2.0 * j)).powi(2)).sqrt());
    let poles = m.lft.nominal().unwrap().poles().unwrap();
    assert_eq!(poles.len(), 2);
    for p in &poles {
        assert!(
            (p.re - re).abs() < 1e-10 * im && (p.im.abs() - im).abs() < 1e-10 * im,
            "{poles:?} vs {re} +- {im} j"
        );
    }
}
