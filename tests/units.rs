//! Channel units: set by the assembly from the kinds of the description's
//! `[[inputs]]` and `[[outputs]]`, swapped by `invio`, carried by
//! selections, interconnections, evaluation and reductions.

use std::path::Path;

use nalgebra::DMatrix;
use sdt::assembly::{self, Model};
use sdt::linsys::{FeedbackSign, StateSpace, Unit};

fn load(name: &str) -> Model {
    let file = format!("{}/examples/models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    assembly::load(Path::new(&file)).unwrap()
}

fn model(text: &str) -> Model {
    let spec = sdt::spec::ModelSpec::from_toml(text, "units.toml").unwrap();
    assembly::build(&spec, "units.toml", Path::new(".")).unwrap()
}

use Unit::*;
const ACCEL: [Unit; 6] = [
    MetrePerSecondSquared,
    MetrePerSecondSquared,
    MetrePerSecondSquared,
    RadianPerSecondSquared,
    RadianPerSecondSquared,
    RadianPerSecondSquared,
];
const WRENCH: [Unit; 6] = [
    Newton,
    Newton,
    Newton,
    NewtonMetre,
    NewtonMetre,
    NewtonMetre,
];

#[test]
fn sc_two_arrays_channels_carry_their_units() {
    let m = load("sc_two_arrays");
    let mut inputs = WRENCH.to_vec();
    inputs.extend([NewtonMetre, NewtonMetre]);
    assert_eq!(m.lft.input_units(), inputs.as_slice());
    assert_eq!(m.lft.output_units(), ACCEL.as_slice());
    // Evaluation and substitution keep them.
    let s = m.lft.nominal().unwrap();
    assert_eq!(s.input_units(), inputs.as_slice());
    assert_eq!(s.output_units(), ACCEL.as_slice());
    let fixed = m.substitute(&[("theta", 0.3)]).unwrap();
    assert_eq!(fixed.input_units(), inputs.as_slice());
    assert_eq!(s.input_units()[6].symbol(), "N m");
    assert_eq!(s.output_units()[0].symbol(), "m/s^2");
    assert_eq!(s.output_units()[5].symbol(), "rad/s^2");
}

#[test]
fn invio_of_a_joint_channel_swaps_its_units() {
    let m = load("two_link_flexible_arm");
    let mut outputs = ACCEL.to_vec();
    outputs.extend([RadianPerSecondSquared, RadianPerSecondSquared]);
    outputs.extend(ACCEL);
    assert_eq!(m.lft.output_units(), outputs.as_slice());
    // Channel 7: Cm_shoulder (N m) -> qdd_shoulder (rad/s^2), inverted: the
    // joint's acceleration is imposed and its torque read.
    let inv = m.lft.invio(&[6]).unwrap();
    assert_eq!(inv.inputs()[6], "qdd_shoulder");
    assert_eq!(inv.input_units()[6], RadianPerSecondSquared);
    assert_eq!(inv.outputs()[6], "Cm_shoulder");
    assert_eq!(inv.output_units()[6], NewtonMetre);
    // The other channels are unchanged, and the plain model agrees.
    assert_eq!(inv.input_units()[7], NewtonMetre);
    assert_eq!(inv.output_units()[7], RadianPerSecondSquared);
    let s = inv.nominal().unwrap();
    assert_eq!(s.input_units(), inv.input_units());
    assert_eq!(s.output_units(), inv.output_units());
    // Inverting back restores the units.
    let back = s.invio(&[6]).unwrap();
    assert_eq!(back.output_units(), outputs.as_slice());
}

#[test]
fn every_kind_of_channel_gets_its_unit() {
    let m = model(
        r#"
name = "kinds"
[bodies.hub]
kind = "rigid"
mass = 100.0
com = [0.0, 0.0, 0.0]
inertia = [[10.0, 0.0, 0.0], [0.0, 12.0, 0.0], [0.0, 0.0, 14.0]]
points = { B = [0.0, 0.0, 0.0], J = [1.0, 0.0, 0.0] }
[bodies.arm]
kind = "rigid"
mass = 5.0
com = [0.5, 0.0, 0.0]
inertia = [[0.5, 0.0, 0.0], [0.0, 0.6, 0.0], [0.0, 0.0, 0.7]]
points = { P = [0.0, 0.0, 0.0] }
[joints.j]
kind = "revolute"
parent = "hub.J"
child = "arm.P"
axis = [0.0, 0.0, 1.0]
mechanism = { stiffness = 2.0, damping = 0.1 }
[base]
body = "hub"
point = "B"
free = true
[[inputs]]
name = "F"
force = "hub.B"
dofs = ["y", "rz"]
[[inputs]]
name = "Cm"
torque = "j"
[[outputs]]
name = "v"
rate = "hub.B"
[[outputs]]
name = "q"
attitude = "hub.B"
[[outputs]]
name = "w"
joint_rate = "j"
[[outputs]]
name = "th"
joint_angle = "j"
[[outputs]]
name = "a"
joint_accel = "j"
"#,
    );
    assert_eq!(m.lft.input_units(), [Newton, NewtonMetre, NewtonMetre]);
    let r = [MetrePerSecond, RadianPerSecond];
    let a = [Metre, Radian];
    let mut expected: Vec<Unit> = [r[0], r[0], r[0], r[1], r[1], r[1]].to_vec();
    expected.extend([a[0], a[0], a[0], a[1], a[1], a[1]]);
    expected.extend([RadianPerSecond, Radian, RadianPerSecondSquared]);
    assert_eq!(m.lft.output_units(), expected.as_slice());
}

/// A random stable model with known units.
fn random(seed: u64, n: usize, nu: usize, ny: usize, units: (Vec<Unit>, Vec<Unit>)) -> StateSpace {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut r =
        |rows: usize, cols: usize| DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0));
    let a = r(n, n) - DMatrix::identity(n, n) * 3.0 * n as f64;
    let (b, c, d) = (r(n, nu), r(ny, n), r(ny, nu));
    StateSpace::new(a, b, c, d)
        .unwrap()
        .with_units(units.0, units.1)
        .unwrap()
}

#[test]
fn interconnections_and_reductions_carry_the_units() {
    let g = random(1, 5, 2, 2, (vec![Newton, NewtonMetre], vec![Metre, Radian]));
    assert_eq!(
        g.select(&[1], &[0, 1]).unwrap().input_units(),
        [NewtonMetre]
    );
    assert_eq!(g.select(&[1, 0], &[1]).unwrap().output_units(), [Radian]);
    let h = random(2, 3, 2, 2, (vec![Metre, Radian], vec![Newton, NewtonMetre]));
    let both = g.append(&h).unwrap();
    assert_eq!(both.input_units(), [Newton, NewtonMetre, Metre, Radian]);
    let loop_ = g.series(&h).unwrap();
    assert_eq!(loop_.input_units(), g.input_units());
    assert_eq!(loop_.output_units(), h.output_units());
    let closed = g.feedback(&h, FeedbackSign::Negative).unwrap();
    assert_eq!(closed.input_units(), g.input_units());
    assert_eq!(closed.output_units(), g.output_units());
    // Summing outputs of different units leaves them unknown; agreeing ones stay.
    let same = g.parallel(&g).unwrap();
    assert_eq!(same.output_units(), g.output_units());
    let g2 = random(
        3,
        4,
        2,
        2,
        (vec![Newton, NewtonMetre], vec![Radian, Radian]),
    );
    assert_eq!(g.parallel(&g2).unwrap().output_units(), [Unknown, Radian]);
    // Reductions keep the channels.
    let padded = g
        .append(&random(4, 2, 1, 1, (vec![Newton], vec![Metre])))
        .unwrap();
    let m = padded
        .select(&[0, 1], &[0, 1])
        .unwrap()
        .minreal(None)
        .unwrap();
    assert_eq!(m.removed, 2);
    assert_eq!(m.system.input_units(), g.input_units());
    assert_eq!(m.system.output_units(), g.output_units());
    let bt = g.balanced_truncation(3).unwrap();
    assert_eq!(bt.system.output_units(), g.output_units());
    // A bare model: unknown.
    let bare = StateSpace::gain(DMatrix::identity(2, 2)).unwrap();
    assert_eq!(bare.input_units(), [Unknown, Unknown]);
    assert!(g.with_units(vec![Newton], vec![]).is_err());
}

/// A slosh displacement is in m, a joint's wrench in N and N m.
#[test]
fn slosh_and_joint_wrench_outputs() {
    let m = model(
        r#"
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
name = "d"
slosh = "fuel"
[[outputs]]
name = "W_tank"
wrench = "tank"
"#,
    );
    let mut expected = vec![Metre];
    expected.extend(WRENCH);
    assert_eq!(m.lft.output_units(), expected.as_slice());
    assert_eq!(m.lft.input_units(), WRENCH.as_slice());
}
