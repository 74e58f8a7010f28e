//! The spacecraft of MODEL_FORMAT.md and the four-bar, checked and
//! assembled at compile time; the generated constants are usable in const
//! contexts. (The model that compiles is an ordinary test rather than a
//! trybuild pass case: a pass case makes trybuild build, not check, every
//! dependency of the crate, sdt-core and faer included, a second time.)

use sdt_macros::sdt_model;

sdt_model! {
    name = "sc_two_arrays",
    params: {
        theta: { nominal = 0.0, range = [-3.141592653589793, 3.141592653589793], angle = true },
        m_hub: { nominal = 1000.0, percent = 20 },
    },
    bodies: {
        hub: {
            kind = rigid,
            mass = m_hub,
            inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]],
            com = [0, 0, 0],
            points: { A1 = [0, 1, 0], A2 = [0, -1, 0], B = [0, 0, 0] },
        },
        sa1: {
            kind = flexible,
            mass = 18,
            inertia = [[6, 0, 0], [0, 1, 0], [0, 0, 6]],
            com = [0, 1.75, 0],
            points: { P = [0, 0, 0] },
            damping = 0.003,
            modes = [
                { omega = 5.6, participation = [0, 0, 2.5, 4.0, 0, 0] },
                { omega = 19.3, participation = [1.2, 0, 0, 0, 0, -1.9] },
                { omega = 35.4, participation = [0, 0, 1.1, 0.7, 0, 0] },
            ],
        },
        sa2: {
            kind = flexible,
            mass = 18,
            inertia = [[6, 0, 0], [0, 1, 0], [0, 0, 6]],
            com = [0, 1.75, 0],
            points: { P = [0, 0, 0] },
            damping = 0.003,
            modes = [
                { omega = 5.6, participation = [0, 0, 2.5, 4.0, 0, 0] },
                { omega = 19.3, participation = [1.2, 0, 0, 0, 0, -1.9] },
                { omega = 35.4, participation = [0, 0, 1.1, 0.7, 0, 0] },
            ],
        },
    },
    joints: {
        sadm1: {
            kind = revolute, parent = hub.A1, child = sa1.P,
            axis = [0, 1, 0], angle = theta,
            mechanism: { stiffness = 1000, damping = 50 },
        },
        sadm2: {
            kind = revolute, parent = hub.A2, child = sa2.P,
            orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]],
            axis = [0, -1, 0], angle = theta,
            mechanism: { stiffness = 1000, damping = 50 },
        },
    },
    base: { body = hub, point = B, free = true },
    inputs: [
        { name = "W_B", wrench = hub.B },
        { name = "Cm1", torque = sadm1 },
        { name = "Cm2", torque = sadm2 },
    ],
    outputs: [{ name = "Xdd_B", accel = hub.B }],
}

sdt_model! {
    name = "four_bar",
    constants: {
        rho = 2700,
        h = 0.01,
        l1 = 0.75,
        l2 = 1,
        m1 = rho * l1 * h^2,
        m2 = rho * l2 * h^2,
        ja1 = m1 * h^2 / 6,
        jt1 = m1 * (h^2 + l1^2) / 12,
        ja2 = m2 * h^2 / 6,
        jt2 = m2 * (h^2 + l2^2) / 12,
    },
    params: { theta: { nominal = pi / 2, range = [0, pi], angle = true } },
    bodies: {
        ground: { kind = massless, points: { O1 = [0, 0, 0], O4 = [l2, 0, 0] } },
        bar1: { kind = rigid, mass = m1, inertia = [[ja1, 0, 0], [0, jt1, 0], [0, 0, jt1]], com = [l1 / 2, 0, 0], points: { A = [0, 0, 0], B = [l1, 0, 0] } },
        bar2: { kind = rigid, mass = m2, inertia = [[ja2, 0, 0], [0, jt2, 0], [0, 0, jt2]], com = [l2 / 2, 0, 0], points: { A = [0, 0, 0], B = [l2, 0, 0] } },
        bar3: { kind = rigid, mass = m1, inertia = [[ja1, 0, 0], [0, jt1, 0], [0, 0, jt1]], com = [l1 / 2, 0, 0], points: { A = [0, 0, 0], B = [l1, 0, 0] } },
    },
    joints: {
        j1: { kind = revolute, parent = ground.O1, child = bar1.A, axis = [0, 0, 1], angle = theta },
        j2: { kind = revolute, parent = bar1.B, child = bar2.A, axis = [0, 0, -1], angle = theta },
        j3: { kind = revolute, parent = bar2.B, child = bar3.A, orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]], axis = [0, 0, 1], angle = theta },
    },
    closures: [{ name = "pin", kind = rigid, a = bar3.B, b = ground.O4, dofs = ["x", "y"] }],
    base: { body = ground, point = O1, free = false },
    inputs: [{ name = "Cm1", torque = j1 }],
    outputs: [
        { name = "thdd1", joint_accel = j1 },
        { name = "thdd2", joint_accel = j2 },
        { name = "thdd3", joint_accel = j3 },
        { name = "W_pin", wrench = pin },
    ],
}

const SIZES: (usize, usize, usize) = (sc_two_arrays::NX, sc_two_arrays::NU, sc_two_arrays::NY);

/// The same four-bar, from its model file (relative to this crate's manifest).
mod from_file {
    sdt_macros::sdt_model!(file = "../examples/models/four_bar.toml");
}

#[test]
fn generated_constants() {
    assert_eq!(SIZES, (16, 8, 6));
    assert_eq!(sc_two_arrays::NY, 6);
    assert_eq!(sc_two_arrays::INPUT_NAMES[0], "W_B(1)");
    assert_eq!(sc_two_arrays::INPUT_NAMES[6..], ["Cm1", "Cm2"]);
    assert_eq!(sc_two_arrays::OUTPUT_NAMES[5], "Xdd_B(6)");
    assert_eq!(sc_two_arrays::NP, 2);
    let theta = sc_two_arrays::PARAMS[0];
    assert!(theta.angle && theta.name == "theta" && theta.nominal == 0.0);
    let m_hub = sc_two_arrays::PARAMS[1];
    assert_eq!((m_hub.lo, m_hub.hi), (800.0, 1200.0));
    assert!(m_hub.occurrences > 0);
    assert!(sc_two_arrays::SPEC_JSON.contains("\"sadm2\""));
    assert_eq!((four_bar::NU, four_bar::NY), (1, 9));
    assert_eq!(four_bar::OUTPUT_NAMES[3], "W_pin(1)");
}

#[test]
fn a_model_file_gives_the_same_model_as_its_tokens() {
    use from_file::four_bar as file;
    assert_eq!(
        (file::NX, file::NU, file::NY),
        (four_bar::NX, four_bar::NU, four_bar::NY)
    );
    assert_eq!(file::INPUT_NAMES, four_bar::INPUT_NAMES);
    assert_eq!(file::OUTPUT_NAMES, four_bar::OUTPUT_NAMES);
    assert_eq!(
        file::PARAMS.map(|p| (p.name, p.nominal, p.lo, p.hi, p.angle)),
        four_bar::PARAMS.map(|p| (p.name, p.nominal, p.lo, p.hi, p.angle))
    );
}

/// The checked-in output of `sdt codegen --lang rust` for the four-bar.
#[allow(unused_imports)]
mod checked_in {
    include!("../../generated/rust/four_bar.rs");
}

#[test]
fn the_macro_emits_the_code_of_sdt_codegen() {
    use sdt_core::generated::Model;
    for theta in [1.0, 0.3, 2.7] {
        let (ours, status) = four_bar::FourBar::eval(&four_bar::Params { theta });
        let (theirs, checked_in_status) = checked_in::FourBar::eval(&checked_in::Params { theta });
        assert_eq!(status, checked_in_status);
        assert_eq!((ours.a, ours.b), (theirs.a, theirs.b));
        assert_eq!((ours.c, ours.d), (theirs.c, theirs.d));
    }
    assert_eq!(four_bar::OUTPUT_NAMES, checked_in::OUTPUT_NAMES);
    // The spacecraft through the trait, as any generated model.
    let nominal = sc_two_arrays::ScTwoArrays::nominal();
    let (g, status) = sc_two_arrays::ScTwoArrays::freq_response(&nominal, 1.0);
    assert!(status.is_ok(), "{status}");
    assert!(g
        .iter()
        .flatten()
        .all(|z| z.re.is_finite() && z.im.is_finite()));
}

#[test]
fn the_description_rebuilds_at_run_time() {
    let spec = sdt_core::spec::ModelSpec::from_json(sc_two_arrays::SPEC_JSON, "sc").unwrap();
    let model = sdt_core::assembly::build(&spec, "sc", std::path::Path::new(".")).unwrap();
    assert_eq!(model.lft.nx(), sc_two_arrays::NX);
    assert_eq!(model.lft.outputs(), sc_two_arrays::OUTPUT_NAMES);
}
