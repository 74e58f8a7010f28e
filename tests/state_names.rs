//! State names (MODEL_FORMAT.md "Names"): what each block calls its
//! states, how the assembly qualifies them, and how every interconnection,
//! selection, inversion, evaluation and reduction carries them. Each name
//! is checked against the matrices: the state called `k` is the one whose
//! row of `A` is the one built for `k`.

use std::path::Path;

use nalgebra::{DMatrix, Matrix6, Vector3};
use sdt::assembly::{self, Model};
use sdt::blocks::flexible::{flexible_body, FlexibleBodyData, Mode};
use sdt::blocks::joint::{joint_mechanism, MechanismData};
use sdt::blocks::slosh::{slosh, SloshData};
use sdt::blocks::spring_damper::{numbers6, spring_damper, SpringDamperData};
use sdt::blocks::spring_mass::{spring_mass, spring_mass_chain, SpringMassData};
use sdt::blocks::wheel::{wheel, WheelData};
use sdt::blocks::{diag3, vec3, UnitAxis};
use sdt::lft::{Lft, Parameter, Range, Value};
use sdt::linsys::{FeedbackSign, StateSpace};

/// A model assembled from a description (`file` names it in errors).
fn load_text(text: &str, file: &str) -> Model {
    let spec = sdt::spec::ModelSpec::from_toml(text, file).unwrap();
    assembly::build(&spec, file, Path::new(".")).unwrap()
}

/// A bundled model of `examples/models`.
fn load(name: &str) -> Model {
    let file = format!("{}/examples/models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    load_text(&std::fs::read_to_string(&file).unwrap(), &file)
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn index(sys: &StateSpace, name: &str) -> usize {
    let hits: Vec<usize> = (0..sys.nx())
        .filter(|&i| sys.state_names()[i] == name)
        .collect();
    assert_eq!(hits.len(), 1, "state `{name}` in {:?}", sys.state_names());
    hits[0]
}

/// The row of `A` of state `of` is exactly the unit row at state `is`
/// (`d of / dt = is`: a position and its rate, an integrator chain).
fn assert_derivative(sys: &StateSpace, of: &str, is: &str) {
    let (i, j) = (index(sys, of), index(sys, is));
    for k in 0..sys.nx() {
        let want = if k == j { 1.0 } else { 0.0 };
        assert!(
            (sys.a()[(i, k)] - want).abs() < 1e-12,
            "d {of}/dt: A[{i}][{k}] = {} (want {want})",
            sys.a()[(i, k)]
        );
    }
    assert!(sys.b().row(i).amax() < 1e-12, "d {of}/dt depends on inputs");
}

/// Every entry of `sys.a()` equals `want(row name, column name)` (to 1e-14):
/// the names order the states as `want` describes them.
fn assert_a_by_name(sys: &StateSpace, want: impl Fn(&str, &str) -> f64, what: &str) {
    let n = sys.state_names();
    for i in 0..sys.nx() {
        for j in 0..sys.nx() {
            let w = want(&n[i], &n[j]);
            assert!(
                (sys.a()[(i, j)] - w).abs() < 1e-14,
                "{what}: A[{} -> {}] = {} (want {w}); states {n:?}",
                n[j],
                n[i],
                sys.a()[(i, j)]
            );
        }
    }
}

// ------------------------------------------------------------ assembly

#[test]
fn sc_two_arrays_states_are_modes_then_mechanism_per_array() {
    let model = load("sc_two_arrays");
    let want = names(&[
        "sa1.eta1",
        "sa1.eta2",
        "sa1.eta3",
        "sa1.eta1_dot",
        "sa1.eta2_dot",
        "sa1.eta3_dot",
        "sadm1.theta",
        "sadm1.theta_dot",
        "sa2.eta1",
        "sa2.eta2",
        "sa2.eta3",
        "sa2.eta1_dot",
        "sa2.eta2_dot",
        "sa2.eta3_dot",
        "sadm2.theta",
        "sadm2.theta_dot",
    ]);
    assert_eq!(model.lft.state_names(), want.as_slice());
    let sys = model.lft.nominal().unwrap();
    assert_eq!(sys.state_names(), want.as_slice());
    for body in ["sa1", "sa2"] {
        for j in 1..=3 {
            assert_derivative(
                &sys,
                &format!("{body}.eta{j}"),
                &format!("{body}.eta{j}_dot"),
            );
        }
    }
    for joint in ["sadm1", "sadm2"] {
        assert_derivative(
            &sys,
            &format!("{joint}.theta"),
            &format!("{joint}.theta_dot"),
        );
    }
    // A mode enters the dynamics only through its modal force
    // omega_j (omega_j eta_j + 2 xi eta_j_dot), a joint only through its
    // torque k theta + c theta_dot: outside the rows of the positions
    // (d eta / dt = eta_dot), the column of eta_j is omega_j / (2 xi) times
    // that of eta_j_dot, and the column of theta is k / c = 20 times that of
    // theta_dot.
    let positions: Vec<usize> = (0..sys.nx())
        .filter(|&i| !sys.state_names()[i].ends_with("_dot"))
        .collect();
    let proportional = |col: &str, rate: &str, ratio: f64| {
        let (c, r) = (index(&sys, col), index(&sys, rate));
        let scale = sys.a().column(c).amax();
        assert!(scale > 0.0, "{col} enters nothing");
        for i in (0..sys.nx()).filter(|i| !positions.contains(i)) {
            let err = (sys.a()[(i, c)] - ratio * sys.a()[(i, r)]).abs();
            assert!(
                err <= 1e-12 * scale,
                "row {}: {col} / {rate} = {} / {} (want ratio {ratio})",
                sys.state_names()[i],
                sys.a()[(i, c)],
                sys.a()[(i, r)]
            );
        }
    };
    for body in ["sa1", "sa2"] {
        for (j, omega) in [5.6, 19.3, 35.4].into_iter().enumerate() {
            let (eta, rate) = (
                format!("{body}.eta{}", j + 1),
                format!("{body}.eta{}_dot", j + 1),
            );
            proportional(&eta, &rate, omega / (2.0 * 0.003));
        }
    }
    for joint in ["sadm1", "sadm2"] {
        proportional(
            &format!("{joint}.theta"),
            &format!("{joint}.theta_dot"),
            20.0,
        );
    }
}

/// A hub and an arm on a hinge with a mechanism, a 6-DOF spring closure
/// between them, and rate, attitude and joint-angle outputs.
const DEMO: &str = r#"
name = "names_demo"

[params.k_hinge]
nominal = 10.0
percent = 20

[bodies.hub]
kind = "rigid"
mass = 100
inertia = [[10, 0, 0], [0, 12, 0], [0, 0, 14]]
com = [0, 0, 0]
points = { O = [0, 0, 0], J = [1, 0, 0], S = [1, 1, 0] }

[bodies.arm]
kind = "rigid"
mass = 5
inertia = [[0.5, 0, 0], [0, 0.6, 0], [0, 0, 0.7]]
com = [0.5, 0, 0]
points = { P = [0, 0, 0], T = [0, 1, 0] }

[joints.hinge]
kind = "revolute"
parent = "hub.J"
child = "arm.P"
axis = [0, 0, 1]
mechanism = { stiffness = "k_hinge", damping = 1 }

[[closures]]
name = "strut"
kind = "spring"
a = "hub.S"
b = "arm.T"
stiffness = [100, 100, 100, 10, 10, 10]
damping = [1, 1, 1, 0.1, 0.1, 0.1]

[base]
body = "hub"
point = "O"
free = true

[[inputs]]
name = "W"
wrench = "hub.O"

[[inputs]]
name = "Cm"
torque = "hinge"

[[outputs]]
name = "a_O"
accel = "hub.O"

[[outputs]]
name = "w_O"
rate = "hub.O"

[[outputs]]
name = "q_O"
attitude = "hub.O"

[[outputs]]
name = "angle"
joint_angle = "hinge"
"#;

fn demo_names() -> Vec<String> {
    let mut want = names(&["hinge.theta", "hinge.theta_dot"]);
    want.extend((1..=12).map(|k| format!("strut.{k}")));
    want.extend((1..=18).map(|k| format!("hub.O.{k}")));
    want.extend(names(&["hinge.1", "hinge.2"]));
    want
}

#[test]
fn mechanism_spring_closure_and_integrators_are_named_after_their_owner() {
    let model = load_text(DEMO, "names_demo.toml");
    let want = demo_names();
    assert_eq!(model.lft.state_names(), want.as_slice());
    let sys = model.lft.nominal().unwrap();
    assert_eq!(sys.state_names(), want.as_slice());
    assert_derivative(&sys, "hinge.theta", "hinge.theta_dot");
    // The spring's relative displacement twist, then its rate.
    for k in 1..=6 {
        assert_derivative(&sys, &format!("strut.{k}"), &format!("strut.{}", k + 6));
    }
    // Attitude: per component, the angle (integrated twice), then the rate.
    for k in 0..6 {
        assert_derivative(
            &sys,
            &format!("hub.O.{}", 7 + 2 * k),
            &format!("hub.O.{}", 8 + 2 * k),
        );
    }
    assert_derivative(&sys, "hinge.1", "hinge.2");
    // The rate integrator k is the output w_O(k), the angle one q_O(k).
    for k in 0..6 {
        let rate = index(&sys, &format!("hub.O.{}", k + 1));
        let angle = index(&sys, &format!("hub.O.{}", 7 + 2 * k));
        for j in 0..sys.nx() {
            let unit = |at: usize| if j == at { 1.0 } else { 0.0 };
            assert_eq!(sys.c()[(6 + k, j)], unit(rate), "w_O({})", k + 1);
            assert_eq!(sys.c()[(12 + k, j)], unit(angle), "q_O({})", k + 1);
        }
    }
    let hinge_angle = index(&sys, "hinge.1");
    assert_eq!(sys.c()[(18, hinge_angle)], 1.0);
}

#[test]
fn names_survive_substitution_inversion_and_sampling() {
    let model = load_text(DEMO, "names_demo.toml");
    let want = demo_names();
    let fixed = model.substitute(&[("k_hinge", 11.0)]).unwrap();
    assert_eq!(fixed.state_names(), want.as_slice());
    assert_eq!(fixed.nominal().unwrap().state_names(), want.as_slice());
    let inverted = fixed.invio(&[0, 4]).unwrap();
    assert_eq!(inverted.state_names(), want.as_slice());
    assert_eq!(inverted.nominal().unwrap().state_names(), want.as_slice());
    let at = model.lft.eval(&[("k_hinge", 9.0)]).unwrap();
    assert_eq!(at.state_names(), want.as_slice());
    // The hinge enters the dynamics through its torque k theta + c theta_dot
    // only: the column of theta is k / c times that of theta_dot, at the
    // value each model was evaluated at.
    let s11 = fixed.nominal().unwrap();
    for (sys, k) in [(&s11, 11.0), (&at, 9.0)] {
        let r = index(sys, "hinge.theta_dot");
        let (t, td) = (index(sys, "hinge.theta"), index(sys, "hinge.theta_dot"));
        let got = sys.a()[(r, t)] / sys.a()[(r, td)];
        assert!((got / k - 1.0).abs() < 1e-10, "k = {k}: {got}");
    }
    let mut rng = rand::rngs::mock::StepRng::new(1 << 62, 1 << 40);
    let (_, sample) = model.lft.sample(&mut rng).unwrap();
    assert_eq!(sample.state_names(), want.as_slice());

    let sc = load("sc_two_arrays");
    let names = sc.lft.state_names().to_vec();
    let set = sc.substitute(&[("theta", 0.4), ("m_hub", 1100.0)]).unwrap();
    assert_eq!(set.state_names(), names.as_slice());
    let inv = set.invio(&[0, 1, 2]).unwrap().nominal().unwrap();
    assert_eq!(inv.state_names(), names.as_slice());
    assert_derivative(&inv, "sadm2.theta", "sadm2.theta_dot");
    assert_derivative(&inv, "sa1.eta2", "sa1.eta2_dot");
}

#[test]
fn minimal_realisation_renames_the_states_it_mixes() {
    let model = load_text(DEMO, "names_demo.toml");
    let sys = model.lft.nominal().unwrap();
    let minimal = sys.minreal(None).unwrap();
    assert!(minimal.removed > 0, "nothing removed");
    let n = minimal.system.nx();
    let want: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    assert_eq!(minimal.system.state_names(), want.as_slice());
    // The states of the parameter-varying model: removed by the minimal
    // realisation of the augmented model (exact for every Delta).
    let lft_min = model.lft.minreal_states(None).unwrap();
    assert!(lft_min.removed > 0, "nothing removed");
    let after = lft_min.model.nx();
    let want: Vec<String> = (1..=after).map(|i| format!("x{i}")).collect();
    assert_eq!(lft_min.model.state_names(), want.as_slice());
    assert_eq!(
        lft_min.model.nominal().unwrap().state_names(),
        want.as_slice()
    );
    // A model that is already minimal keeps its states, and their names.
    let kept = g1().minreal(None).unwrap();
    assert_eq!(kept.removed, 0);
    assert_eq!(kept.system.state_names(), g1().state_names());
    let kept = Lft::from(g1()).minreal(None).unwrap();
    assert_eq!(kept.states_after, 2);
    assert_eq!(kept.model.state_names(), g1().state_names());
    // The Delta reduction does not touch the states.
    let reduced = model.lft.reduce(None).unwrap().model;
    assert_eq!(reduced.state_names(), demo_names().as_slice());
}

#[test]
fn balanced_truncation_and_slow_mode_removal_name_new_coordinates() {
    let g = StateSpace::new(
        DMatrix::from_row_slice(3, 3, &[-1.0, 0.2, 0.0, 0.0, -3.0, 0.5, 0.0, 0.0, -7.0]),
        DMatrix::from_row_slice(3, 1, &[1.0, 0.5, 0.2]),
        DMatrix::from_row_slice(1, 3, &[1.0, -0.3, 0.8]),
        DMatrix::zeros(1, 1),
    )
    .unwrap()
    .with_state_names(names(&["slow", "mid", "fast"]))
    .unwrap();
    let bt = g.balanced_truncation(2).unwrap().system;
    assert_eq!(bt.state_names(), names(&["x1", "x2"]).as_slice());
    let fast = g.remove_slow_modes(2.0).unwrap().system;
    assert_eq!(fast.state_names(), names(&["x1", "x2"]).as_slice());
}

// --------------------------------------------------------------- blocks

fn n(x: f64) -> Value {
    Value::Number(x)
}

#[test]
fn flexible_body_names_its_modes_locally() {
    let participation = |k: usize| std::array::from_fn(|i| n(if i == k { 1.0 } else { 0.0 }));
    let (omega, xi) = ([3.0, 7.0], 0.01);
    let data = FlexibleBodyData {
        mass: n(10.0),
        inertia: diag3(1.0, 1.0, 1.0),
        com: vec3(0.0, 0.0, 0.0),
        parent: vec3(0.0, 0.0, 0.0),
        damping: n(xi),
        modes: (0..2)
            .map(|j| Mode {
                omega: n(omega[j]),
                damping: None,
                participation: participation(j),
                shapes: Vec::new(),
            })
            .collect(),
        children: Vec::new(),
    };
    let sys = flexible_body("panel", &data).unwrap().nominal().unwrap();
    assert_eq!(
        sys.state_names(),
        names(&["eta1", "eta2", "eta1_dot", "eta2_dot"]).as_slice()
    );
    // Clamped at P: each mode is its own oscillator.
    assert_a_by_name(
        &sys,
        |row, col| match (row, col) {
            ("eta1", "eta1_dot") | ("eta2", "eta2_dot") => 1.0,
            ("eta1_dot", "eta1") => -omega[0] * omega[0],
            ("eta2_dot", "eta2") => -omega[1] * omega[1],
            ("eta1_dot", "eta1_dot") => -2.0 * xi * omega[0],
            ("eta2_dot", "eta2_dot") => -2.0 * xi * omega[1],
            _ => 0.0,
        },
        "flexible body",
    );
}

#[test]
fn joint_slosh_wheel_spring_blocks_name_their_states_locally() {
    let mech = joint_mechanism(
        "j",
        &MechanismData {
            stiffness: n(4.0),
            damping: n(0.5),
        },
    )
    .unwrap()
    .nominal()
    .unwrap();
    assert_eq!(
        mech.state_names(),
        names(&["theta", "theta_dot"]).as_slice()
    );
    assert_derivative(&mech, "theta", "theta_dot");
    // Cm = Cd - k theta - c theta_dot.
    assert_eq!(mech.c()[(0, index(&mech, "theta"))], -4.0);
    assert_eq!(mech.c()[(0, index(&mech, "theta_dot"))], -0.5);

    let (w, xi) = (2.0, 0.05);
    let tank = slosh(
        "tank",
        &SloshData {
            direction: UnitAxis::new(Vector3::new(0.0, 0.0, 1.0), "axis")
                .unwrap()
                .0,
            mass: n(30.0),
            frequency: n(w),
            damping: n(xi),
        },
    )
    .unwrap()
    .nominal()
    .unwrap();
    assert_eq!(tank.state_names(), names(&["d", "d_dot"]).as_slice());
    assert_a_by_name(
        &tank,
        |row, col| match (row, col) {
            ("d", "d_dot") => 1.0,
            ("d_dot", "d") => -w * w,
            ("d_dot", "d_dot") => -2.0 * xi * w,
            _ => 0.0,
        },
        "slosh",
    );

    let u = Vector3::new(0.0, 0.6, 0.8);
    let rw = wheel(
        "rw",
        &WheelData {
            axis: UnitAxis::new(u, "axis").unwrap().0,
            mass: n(4.0),
            axial_inertia: n(0.05),
            radial_inertia: n(0.03),
            spin: n(300.0),
            center: vec3(0.0, 0.0, 0.0),
            point: vec3(0.0, 0.0, 0.0),
        },
    )
    .unwrap()
    .nominal()
    .unwrap();
    assert_eq!(rw.state_names(), names(&["rate1", "rate2"]).as_slice());
    // x = N w: each state integrates the platform's angular acceleration
    // along a unit vector normal to the spin axis.
    assert_eq!(rw.a().amax(), 0.0);
    for k in 0..2 {
        let row = rw.b().row(index(&rw, &format!("rate{}", k + 1)));
        let along = Vector3::new(row[3], row[4], row[5]);
        assert!(row.columns(0, 3).amax() == 0.0);
        assert!((along.norm() - 1.0).abs() < 1e-15 && along.dot(&u).abs() < 1e-15);
    }

    let spring = spring_damper(
        "s",
        &SpringDamperData {
            center: vec3(0.0, 0.0, 0.0),
            child_point: vec3(0.0, 0.0, 0.0),
            parent_point: vec3(0.0, 0.0, 0.0),
            stiffness: numbers6(&Matrix6::identity()),
            damping: numbers6(&(Matrix6::identity() * 0.1)),
        },
    )
    .unwrap()
    .nominal()
    .unwrap();
    let want: Vec<String> = (1..=12).map(|k| k.to_string()).collect();
    assert_eq!(spring.state_names(), want.as_slice());
    for k in 1..=6 {
        assert_derivative(&spring, &k.to_string(), &(k + 6).to_string());
    }
}

#[test]
fn spring_mass_chain_names_each_element() {
    let element = |k: f64, m_p: f64, m_c: f64| SpringMassData {
        stiffness: n(k),
        mass_parent: n(m_p),
        mass_child: n(m_c),
    };
    let one = spring_mass("s", &element(2.0, 1.0, 3.0))
        .unwrap()
        .nominal()
        .unwrap();
    assert_eq!(one.state_names(), names(&["delta", "delta_dot"]).as_slice());
    let (k1, m_c1, k2, m_p2, m_c2) = (2.0, 3.0, 5.0, 0.5, 4.0);
    let chain = spring_mass_chain("ch", &[element(k1, 1.0, m_c1), element(k2, m_p2, m_c2)])
        .unwrap()
        .nominal()
        .unwrap();
    assert_eq!(
        chain.state_names(),
        names(&["delta2", "delta2_dot", "delta1", "delta1_dot"]).as_slice()
    );
    // a_C1 = (k2 delta2 - k1 delta1) / (m_C1 + m_P2) (element 1's child mass
    // carries element 2's parent mass); deltadd_1 = a_C1 - a_P,
    // deltadd_2 = (F_C - k2 delta2) / m_C2 - a_C1.
    let m = m_c1 + m_p2;
    assert_a_by_name(
        &chain,
        |row, col| match (row, col) {
            ("delta1", "delta1_dot") | ("delta2", "delta2_dot") => 1.0,
            ("delta1_dot", "delta1") => -k1 / m,
            ("delta1_dot", "delta2") => k2 / m,
            ("delta2_dot", "delta2") => -k2 / m_c2 - k2 / m,
            ("delta2_dot", "delta1") => k1 / m,
            _ => 0.0,
        },
        "spring-mass chain",
    );
}

// ----------------------------------------------------- interconnections

/// Two states `g.a`, `g.b`; 2 inputs, 2 outputs.
fn g1() -> StateSpace {
    StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[-1.0, 0.5, 0.25, -2.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.3, 1.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.2, 0.0, 1.0]),
        DMatrix::zeros(2, 2),
    )
    .unwrap()
    .with_state_names(names(&["g.a", "g.b"]))
    .unwrap()
}

/// One state `h.c`; 2 inputs, 2 outputs.
fn g2() -> StateSpace {
    StateSpace::new(
        DMatrix::from_element(1, 1, -5.0),
        DMatrix::from_row_slice(1, 2, &[2.0, -1.0]),
        DMatrix::from_row_slice(2, 1, &[0.7, 0.4]),
        DMatrix::zeros(2, 2),
    )
    .unwrap()
    .with_state_names(names(&["h.c"]))
    .unwrap()
}

/// Local index of a state of g1 or g2.
fn local(name: &str) -> (usize, usize) {
    match name {
        "g.a" => (1, 0),
        "g.b" => (1, 1),
        "h.c" => (2, 0),
        other => panic!("unexpected state {other}"),
    }
}

/// `A` of a connection of g1 and g2 where the input `u2[k]` of the second
/// receives `sum_j s1[k][j] y1[j]` and `u1[k]` receives `sum_j s2[k][j] y2[j]`
/// (D = 0 for both, so no algebraic loop): blocks `A1`, `B1 s2 C2`,
/// `B2 s1 C1`, `A2`.
fn coupled_a(s1: &DMatrix<f64>, s2: &DMatrix<f64>) -> impl Fn(&str, &str) -> f64 {
    let (a1, a2) = (g1(), g2());
    let b1s2c2 = a1.b() * s2 * a2.c();
    let b2s1c1 = a2.b() * s1 * a1.c();
    move |row: &str, col: &str| {
        let ((p, i), (q, j)) = (local(row), local(col));
        match (p, q) {
            (1, 1) => a1.a()[(i, j)],
            (2, 2) => a2.a()[(i, j)],
            (1, 2) => b1s2c2[(i, j)],
            _ => b2s1c1[(i, j)],
        }
    }
}

#[test]
fn every_interconnection_stacks_the_names_with_the_states() {
    let zero = DMatrix::zeros(2, 2);
    let eye = DMatrix::identity(2, 2);
    let order = names(&["g.a", "g.b", "h.c"]);
    let diag = coupled_a(&zero, &zero);
    for (what, sys) in [
        ("append", g1().append(&g2()).unwrap()),
        ("parallel", g1().parallel(&g2()).unwrap()),
        ("stack_outputs", g1().stack_outputs(&g2()).unwrap()),
        ("stack_inputs", g1().stack_inputs(&g2()).unwrap()),
    ] {
        assert_eq!(sys.state_names(), order.as_slice(), "{what}");
        assert_a_by_name(&sys, &diag, what);
    }
    let series = g1().series(&g2()).unwrap();
    assert_eq!(series.state_names(), order.as_slice());
    assert_a_by_name(&series, coupled_a(&eye, &zero), "series");
    // The other way round: the states of the first model come first.
    let back = g2().series(&g1()).unwrap();
    assert_eq!(back.state_names(), names(&["h.c", "g.a", "g.b"]).as_slice());
    assert_a_by_name(&back, coupled_a(&zero, &eye), "series g2 then g1");
    let fb = g1().feedback(&g2(), FeedbackSign::Negative).unwrap();
    assert_eq!(fb.state_names(), order.as_slice());
    assert_a_by_name(&fb, coupled_a(&eye, &(-&eye)), "feedback");
    // Star: y1[1] -> u2[0], y2[0] -> u1[1].
    let star = g1().star(&g2(), 1, 1).unwrap();
    assert_eq!(star.state_names(), order.as_slice());
    let s1 = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let s2 = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.0, 0.0]);
    assert_a_by_name(&star, coupled_a(&s1, &s2), "star");
    // Selection and scaling keep the states.
    let picked = star.select(&[1], &[0]).unwrap();
    assert_eq!(picked.state_names(), order.as_slice());
    assert_eq!(picked.a(), star.a());
    assert_eq!(g1().scaled(2.0).unwrap().state_names(), g1().state_names());
}

#[test]
fn inversion_keeps_the_states_and_their_names() {
    // D invertible on channel 0: A' = A - B[:, 0] C[0, :] / D[0, 0].
    let g = StateSpace::new(
        g1().a().clone(),
        g1().b().clone(),
        g1().c().clone(),
        DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1.0]),
    )
    .unwrap()
    .with_state_names(names(&["g.a", "g.b"]))
    .unwrap();
    let inv = g.invio(&[0]).unwrap();
    assert_eq!(inv.state_names(), g.state_names());
    let want = g.a() - g.b().column(0) * g.c().row(0) / 2.0;
    assert!((inv.a() - want).amax() < 1e-15);
}

#[test]
fn lft_operations_carry_the_names_of_their_operands() {
    let p = Parameter::new("p", 2.0, Range::PlusMinus(0.5)).unwrap();
    let (l1, l2) = (Lft::from(g1()), Lft::from(g2()));
    let order = names(&["g.a", "g.b", "h.c"]);
    // The gain p on both channels, then g1, then g2: y = g2 g1 p u.
    let gain = (Lft::parameter(&p) * Lft::constant(DMatrix::identity(2, 2)).unwrap())
        .build()
        .unwrap();
    let chain = (&l2 * &l1 * gain).build().unwrap();
    assert_eq!(chain.state_names(), order.as_slice());
    assert_eq!(chain.nominal().unwrap().state_names(), order.as_slice());
    assert_eq!(
        chain.eval(&[("p", 2.3)]).unwrap().state_names(),
        order.as_slice()
    );
    let fixed = chain.substitute(&[("p", 1.6)]).unwrap();
    assert_eq!(fixed.state_names(), order.as_slice());
    assert_eq!(
        chain.reduce(None).unwrap().model.state_names(),
        order.as_slice()
    );
    // p enters B only: A at any p is series(g1, g2)'s.
    let series = g1().series(&g2()).unwrap();
    assert_eq!(chain.eval(&[("p", 2.3)]).unwrap().a(), series.a());
    for (what, lft) in [
        ("append", l1.append(&l2).unwrap()),
        (
            "append_all",
            l1.append_all(std::slice::from_ref(&l2)).unwrap(),
        ),
        ("parallel", l1.parallel(&l2).unwrap()),
        ("difference", l1.difference(&l2).unwrap()),
        ("stack_outputs", l1.stack_outputs(&l2).unwrap()),
        ("stack_inputs", l1.stack_inputs(&l2).unwrap()),
        ("series", l1.series(&l2).unwrap()),
        (
            "feedback",
            l1.feedback(&l2, FeedbackSign::Positive).unwrap(),
        ),
        ("star", l1.star(&l2, 1, 1).unwrap()),
        (
            "connect",
            l1.append(&l2)
                .unwrap()
                .connect(&[(2, 0)], &[0, 1, 3], &[0, 1, 2, 3])
                .unwrap(),
        ),
    ] {
        assert_eq!(lft.state_names(), order.as_slice(), "{what}");
    }
    let connected = l1
        .append(&l2)
        .unwrap()
        .connect(&[(2, 0)], &[0, 1, 3], &[0, 1, 2, 3])
        .unwrap()
        .nominal()
        .unwrap();
    let s1 = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
    assert_a_by_name(
        &connected,
        coupled_a(&s1, &DMatrix::zeros(2, 2)),
        "connect y1[0] -> u2[0]",
    );
    assert_eq!(
        l1.select(&[1], &[0]).unwrap().state_names(),
        g1().state_names()
    );
    assert_eq!(l1.transpose().unwrap().state_names(), g1().state_names());
}

#[test]
fn naming_checks_the_count() {
    let err = g1()
        .with_state_names(names(&["only_one"]))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("1 state name for a model with 2 states"),
        "{err}"
    );
    let err = Lft::from(g2())
        .with_state_names(names(&["a", "b"]))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("2 state names for a model with 1 state"),
        "{err}"
    );
    let default = StateSpace::new(
        DMatrix::zeros(3, 3),
        DMatrix::zeros(3, 1),
        DMatrix::zeros(1, 3),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    assert_eq!(default.state_names(), names(&["x1", "x2", "x3"]).as_slice());
    // Qualifying prefixes the local names only.
    let q = Lft::from(
        g1().with_state_names(names(&["eta1", "arm.theta"]))
            .unwrap(),
    )
    .qualified_states("sa1");
    assert_eq!(
        q.state_names(),
        names(&["sa1.eta1", "arm.theta"]).as_slice()
    );
}
