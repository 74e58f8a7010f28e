//! The slosh displacement as a model output (`slosh = "body"`), against
//! the slosh oscillator's closed form.

mod common;

use nalgebra::{Complex, Matrix3, Vector3};
use sdt::assembly::Model;
use sdt::kinematics::{rigid_model, tau};

fn build(text: &str) -> sdt::Result<Model> {
    common::build_model(text, "tank.toml")
}

/// A free hub (100 kg) with a slosh mode (5 kg, 2 rad/s, 5 %) along x at
/// the tank point T.
const TANK: &str = r#"
name = "tank"
[bodies.hub]
kind = "rigid"
mass = 100
inertia = [[10, 0, 0], [0, 12, 0], [0, 0, 14]]
com = [0, 0, 0]
points = { B = [0, 0, 0], T = [0.2, 0.1, 0] }
[bodies.fuel]
kind = "slosh"
direction = [1, 0, 0]
mass = 5
omega = 2
damping = 0.05
points = { P = [0, 0, 0] }
[joints.tank]
kind = "clamped"
parent = "hub.T"
child = "fuel.P"
[base]
body = "hub"
point = "B"
free = true
[[inputs]]
name = "W"
wrench = "hub.B"
[[outputs]]
name = "Xdd_T"
accel = "hub.T"
[[outputs]]
name = "d"
slosh = "fuel"
"#;

#[test]
fn the_slosh_displacement_follows_the_oscillator() {
    let (omega, xi) = (2.0f64, 0.05f64);
    let m = build(TANK).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((m.lft.nu(), m.lft.ny(), m.lft.nx()), (6, 7, 2));
    assert_eq!(m.lft.outputs()[6], "d");
    let sys = m.lft.nominal().unwrap();
    // d = -v^T a_T / (s^2 + 2 xi omega s + omega^2), v = x, for every input.
    let freqs = [0.0, 0.5, 1.9, 2.0, 7.0];
    let g = sys.freqresp(&freqs).unwrap().response;
    for (w, g) in freqs.iter().zip(&g) {
        let s = Complex::new(0.0, *w);
        let oscillator = s * s + 2.0 * xi * omega * s + omega * omega;
        for col in 0..6 {
            let expected = -g[(0, col)] / oscillator;
            let scale = g.column(col).iter().map(|z| z.norm()).fold(0.0, f64::max);
            assert!(
                (g[(6, col)] - expected).norm() < 1e-12 * scale,
                "w = {w}, input {col}: {} vs {expected}",
                g[(6, col)]
            );
        }
    }
    // Statically the fuel is a 5 kg point mass at T: the hub and the fuel
    // accelerate as one rigid body, and d = -a_T,x / omega^2.
    let gain = sys.dcgain().unwrap().matrix().unwrap();
    let t = Vector3::new(0.2, 0.1, 0.0);
    let mass = rigid_model(
        100.0,
        &Matrix3::from_diagonal(&Vector3::new(10.0, 12.0, 14.0)),
        &Vector3::zeros(),
    ) + rigid_model(5.0, &Matrix3::zeros(), &(-t));
    let a_t = tau(&(-t)) * mass.try_inverse().unwrap();
    for col in 0..6 {
        let expected = -a_t[(0, col)] / (omega * omega);
        assert!(
            (gain[(6, col)] - expected).abs() < 1e-12 * a_t.amax(),
            "input {col}: {} vs {expected}",
            gain[(6, col)]
        );
    }
    // A force along x applied at the combined centre of mass only translates:
    // d = -F / (105 omega^2).
    let centre = t * 5.0 / 105.0;
    let mut w = nalgebra::Vector6::zeros();
    w[0] = 1.0;
    w[5] = -centre.y; // the torque at B of a unit x force at the centre
    let d: f64 = (0..6).map(|k| gain[(6, k)] * w[k]).sum();
    assert!((d + 1.0 / (105.0 * omega * omega)).abs() < 1e-14, "{d}");
}

#[test]
fn a_slosh_output_names_a_slosh_body() {
    for (target, reason) in [
        ("hub", "`hub` is not a slosh body"),
        ("fuell", "unknown body `fuell`"),
    ] {
        let text = TANK.replace("slosh = \"fuel\"", &format!("slosh = \"{target}\""));
        let e = build(&text).unwrap_err().to_string();
        assert!(
            e.starts_with("tank.toml: outputs[1].slosh: ") && e.contains(reason),
            "{e}"
        );
    }
}
