//! Superelement bodies in model files (SUPERELEMENTS.md section 5): a
//! body of kind `beam`, `plate` or `nastran` assembles like any other
//! body, its static gain is that of the same assembly with the body rigid
//! (its rigid data computed here in closed form), its frequency parameters
//! are named and ordered as the contract says, and its errors name the key.

use std::path::Path;

use nalgebra::{DMatrix, Matrix3, Vector3};
use sdt::assembly::{self, Model};
use sdt::kinematics::{rigid_model, tau};
use sdt::spec::ModelSpec;

fn build(text: &str) -> sdt::Result<Model> {
    let spec = ModelSpec::from_toml(text, "m.toml")?;
    assembly::build(&spec, "m.toml", Path::new("tests/fixtures/nastran"))
}

fn dm<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

fn diag6(p: &Matrix3<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(6, 6);
    m.view_mut((0, 0), (3, 3)).copy_from(p);
    m.view_mut((3, 3), (3, 3)).copy_from(p);
    m
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// The static gain of `model` at its nominal once the slow modes
/// (|lambda| < 1e-3 rad/s: rigid and constraint-drift modes) are removed.
fn static_gain(model: &Model) -> DMatrix<f64> {
    let sys = model.lft.nominal().unwrap();
    let fast = sys.remove_slow_modes(1e-3).unwrap().system;
    fast.dcgain().unwrap().matrix().unwrap()
}

/// The hub of every test: mass, inertia at its centre of mass, centre of
/// mass, in its frame (base point B at the origin).
const HUB: &str = r#"
[bodies.hub]
kind = "rigid"
mass = 200
inertia = [[30, 1, 0], [1, 40, 2], [0, 2, 50]]
com = [0.1, 0, 0.05]
points = { B = [0, 0, 0], A = [0.5, 0.2, -0.1] }

[base]
body = "hub"
point = "B"
free = true

[[inputs]]
name = "W"
wrench = "hub.B"

[[outputs]]
name = "A"
accel = "hub.B"
"#;

fn hub_model_at_b() -> DMatrix<f64> {
    let j = Matrix3::new(30.0, 1.0, 0.0, 1.0, 40.0, 2.0, 0.0, 2.0, 50.0);
    dm(&rigid_model(200.0, &j, &(-Vector3::new(0.1, 0.0, 0.05))))
}

/// The tube of SUPERELEMENTS.md section 5 (2 m, aluminium).
const BOOM: &str = r#"
[bodies.boom]
kind = "beam"
length = 2.0
section = 2.38761e-4
density = 2700
young = 70e9
poisson = 0.33
iy = 4.32164e-8
iz = 4.32164e-8
torsion_constant = 8.64328e-8
damping = 0.005
elements = 8
modes = 12
"#;

/// The boom's rigid direct model at P (SUPERELEMENTS.md 2.4): `m = rho S
/// l`, centre of mass at `l / 2`, `J_G = diag(rho l (Iy + Iz), m l^2/12,
/// m l^2/12)`.
fn boom_rigid_at_p() -> DMatrix<f64> {
    let (rho, s, l, i) = (2700.0, 2.38761e-4, 2.0, 4.32164e-8);
    let m = rho * s * l;
    let j = Matrix3::from_diagonal(&Vector3::new(
        rho * l * 2.0 * i,
        m * l * l / 12.0,
        m * l * l / 12.0,
    ));
    dm(&rigid_model(m, &j, &(-Vector3::new(l / 2.0, 0.0, 0.0))))
}

/// `D_hub + T^T D_P T` at B, for a body whose point P is at hub point `a`
/// with child axes `R0` (`v_parent = R0 v_child`).
fn composite(d_p: &DMatrix<f64>, a: Vector3<f64>, r0: &Matrix3<f64>) -> DMatrix<f64> {
    let t = diag6(&r0.transpose()) * dm(&tau(&(-a)));
    hub_model_at_b() + t.transpose() * d_p * &t
}

const ROOT_CLAMPED: &str = r#"
[joints.root]
kind = "clamped"
parent = "hub.A"
child = "boom.P"
orientation = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
"#;

#[test]
fn a_beam_on_a_free_hub_has_the_static_gain_of_the_rigid_composite() {
    let model = build(&format!("name = \"m\"\n{HUB}{BOOM}{ROOT_CLAMPED}")).unwrap();
    // 12 kept modes: 24 states, plus none from the free hub's acceleration model.
    let sys = model.lft.nominal().unwrap();
    assert_eq!(sys.nx(), 24);
    let r0 = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let expected = composite(&boom_rigid_at_p(), Vector3::new(0.5, 0.2, -0.1), &r0)
        .try_inverse()
        .unwrap();
    let got = static_gain(&model);
    assert!(rel(&got, &expected) < 1e-9, "{:e}", rel(&got, &expected));
}

#[test]
fn a_beam_on_a_revolute_joint_with_a_mechanism_locks_at_zero_frequency() {
    let joint = r#"
[joints.root]
kind = "revolute"
parent = "hub.A"
child = "boom.P"
axis = [0, 0, 1]
mechanism = { stiffness = 50, damping = 2 }
"#;
    let model = build(&format!("name = \"m\"\n{HUB}{BOOM}{joint}")).unwrap();
    assert_eq!(model.lft.nominal().unwrap().nx(), 26);
    let expected = composite(
        &boom_rigid_at_p(),
        Vector3::new(0.5, 0.2, -0.1),
        &Matrix3::identity(),
    )
    .try_inverse()
    .unwrap();
    let got = static_gain(&model);
    assert!(rel(&got, &expected) < 1e-9, "{:e}", rel(&got, &expected));
}

#[test]
fn frequency_uncertainty_makes_named_parameters_after_the_declared_ones() {
    let text = format!(
        "name = \"m\"\n[params.m_hub]\nnominal = 200\npercent = 10\n{}{}{ROOT_CLAMPED}",
        HUB.replace("mass = 200", "mass = \"m_hub\""),
        BOOM.replace(
            "modes = 12",
            "modes = 3\nfreq_uncertainty_percent = [20, 0, 10]"
        )
    );
    let model = build(&text).unwrap();
    let names: Vec<&str> = model.parameters.iter().map(|p| p.name()).collect();
    assert_eq!(names, ["m_hub", "w_boom_1", "w_boom_3"]);
    // The nominal is the computed frequency: the first bending mode of the
    // clamped tube, Euler-Bernoulli 1.8751041^2 sqrt(E I / (rho S)) / l^2
    // to 1e-6 at 8 quintic elements (SUPERELEMENTS.md 2.7 check 5).
    let w1 = &model.parameters[1];
    let eb = 1.8751041f64.powi(2) * (70e9f64 * 4.32164e-8 / (2700.0 * 2.38761e-4)).sqrt() / 4.0;
    assert!(
        (w1.nominal() / eb - 1.0).abs() < 1e-6,
        "{} vs {eb}",
        w1.nominal()
    );
    assert!((w1.hi() / w1.nominal() - 1.2).abs() < 1e-12);
    // Each frequency occurs twice (Om (Om eta + 2 xi etad)).
    assert_eq!(model.occurrences("w_boom_1"), 2);
    assert_eq!(model.occurrences("w_boom_3"), 2);
    // At the parameters' nominal the model is the one without uncertainty.
    let plain = build(&format!(
        "name = \"m\"\n{HUB}{}{ROOT_CLAMPED}",
        BOOM.replace("modes = 12", "modes = 3")
    ))
    .unwrap();
    let a = model.lft.nominal().unwrap();
    let b = plain.lft.nominal().unwrap();
    let (ga, gb) = (
        a.freqresp(&[3.0, 40.0]).unwrap(),
        b.freqresp(&[3.0, 40.0]).unwrap(),
    );
    for (x, y) in ga.response.iter().zip(&gb.response) {
        let d = (x - y).norm();
        assert!(d <= 1e-9 * y.norm(), "{d:e}");
    }
}

fn error_of(text: &str) -> String {
    build(text).unwrap_err().to_string()
}

#[test]
fn superelement_errors_name_the_body_and_the_key() {
    let base = format!("name = \"m\"\n{HUB}{BOOM}{ROOT_CLAMPED}");
    let cases = [
        (
            base.replace("young = 70e9", "young = \"E\"")
                .replace("name = \"m\"\n", "name = \"m\"\n[params.E]\nnominal = 70e9\npercent = 5\n"),
            "m.toml: bodies.boom.young: young depends on parameter `E`; the modes of a beam, plate or NASTRAN body are computed at build time",
        ),
        (
            base.replace("elements = 8", "elements = 8\nmass = 3"),
            "m.toml: bodies.boom.mass: `mass` does not apply to a beam body",
        ),
        (
            base.replace("poisson = 0.33", ""),
            "m.toml: bodies.boom: a beam needs exactly one of `poisson` and `shear`",
        ),
        (
            base.replace("child = \"boom.P\"", "child = \"boom.C\""),
            "m.toml: bodies.boom: a beam hangs from its point P (x = 0), not `C`",
        ),
        (
            base.replace("modes = 12", "modes = 12\nfreq_uncertainty_percent = 100"),
            "m.toml: bodies.boom.freq_uncertainty_percent: 100 % is not in [0, 100)",
        ),
        (
            base.replace("modes = 12", "modes = 2\nfreq_uncertainty_percent = [1, 2, 3]"),
            "m.toml: bodies.boom.freq_uncertainty_percent: 3 percentages for 2 kept modes",
        ),
        (
            base.replace("modes = 12", "modes = 2\nfreq_uncertainty_percent = 5")
                .replace("name = \"m\"\n", "name = \"m\"\n[params.w_boom_2]\nnominal = 1\npercent = 5\n"),
            "m.toml: params.w_boom_2: `w_boom_2` is the name of a frequency parameter of `boom`",
        ),
        (
            base.replace("modes = 12", "modes = 0"),
            "m.toml: bodies.boom.modes: modes = 0",
        ),
    ];
    for (text, expected) in cases {
        let e = error_of(&text);
        assert!(e.starts_with(expected), "expected `{expected}`, got `{e}`");
    }
}

// ---------------------------------------------------------------------------
// The guide's tutorial 9 three-panel array (SUPERELEMENTS.md 3.8 check 7).

fn three_panels(text_change: impl Fn(String) -> String) -> Model {
    let text = std::fs::read_to_string("examples/models/three_panel_array.toml").unwrap();
    let spec = ModelSpec::from_toml(&text_change(text), "three_panel_array.toml").unwrap();
    assembly::build(
        &spec,
        "three_panel_array.toml",
        Path::new("examples/models"),
    )
    .unwrap()
}

/// `D_SA_P1`: the rigid 3 m x 1 m x 0.01 m plate of 14.22 kg at `P1 = (0,
/// 0.5, 0)`, its centre of mass `G = (1.5, 0.5, 0)`.
fn array_rigid_at_p1() -> DMatrix<f64> {
    let (m, a, b, h) = (14.22, 3.0, 1.0, 0.01);
    let j = Matrix3::from_diagonal(&Vector3::new(
        m / 12.0 * (b * b + h * h),
        m / 12.0 * (a * a + h * h),
        m / 12.0 * (a * a + b * b),
    ));
    let d = dm(&rigid_model(m, &j, &Vector3::new(-1.5, 0.0, 0.0)));
    // The guide's printed entries, with the plate thickness (TUTORIALS.md 9).
    for (i, k, x) in [
        (0, 0, 14.22),
        (3, 3, 1.1851185),
        (4, 4, 42.6601185),
        (5, 5, 43.845),
        (1, 5, 21.33),
        (2, 4, -21.33),
    ] {
        assert!((d[(i, k)] - x).abs() < 1e-9, "D({i},{k}) = {}", d[(i, k)]);
        assert!((d[(k, i)] - x).abs() < 1e-9);
    }
    d
}

#[test]
fn the_three_panel_array_free_at_p1_has_the_inverse_rigid_mass() {
    let model = three_panels(|t| t);
    let sys = model.lft.nominal().unwrap();
    assert_eq!((sys.nx(), sys.nu(), sys.ny()), (108, 6, 6));
    let fast = sys.remove_slow_modes(0.9).unwrap();
    // Two eigenvalues at 0 per closed direction: 2 closures x 3 x 2.
    assert_eq!(fast.removed, 12);
    let gain = fast.system.dcgain().unwrap().matrix().unwrap();
    let expected = array_rigid_at_p1().try_inverse().unwrap();
    assert!(rel(&gain, &expected) < 1e-9, "{:e}", rel(&gain, &expected));
}

/// The clamped-at-P1 frequencies of the array (rad/s, ascending), with
/// Young's modulus `young`.
fn clamped_frequencies(young: &str) -> Vec<f64> {
    let model = three_panels(|t| {
        t.replace("E = 70e9", &format!("E = {young}"))
            .replace("free = true", "free = false")
            .replace(
                "B = [0, 0.75] }\n\n[joints",
                "B = [0, 0.75], T = [1, 0.5] }\n\n[joints",
            )
            .replace("wrench = \"panel1.P1\"", "wrench = \"panel3.T\"")
            .replace("accel = \"panel1.P1\"", "accel = \"panel3.T\"")
    });
    let sys = model.lft.nominal().unwrap();
    let mut w: Vec<f64> = sys
        .damp()
        .unwrap()
        .iter()
        .filter(|p| p.im > 0.0 && p.wn > 1.0)
        .map(|p| p.wn)
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

#[test]
fn the_three_panel_array_clamped_at_p1_has_the_guide_s_frequencies() {
    // E = 70 GPa: the first flexible frequency is 13.1404 rad/s (3.8 check 7).
    let w = clamped_frequencies("70e9");
    assert_eq!(w.len(), 48);
    assert!((w[0] - 13.1404).abs() < 5e-5, "{}", w[0]);
    // E = 44.03 GPa reproduces the guide's first 16 printed values (3 digits).
    let printed = [
        10.4, 57.6, 66.5, 184.0, 186.0, 335.0, 355.0, 520.0, 526.0, 658.0, 721.0, 761.0, 796.0,
        999.0, 1020.0, 1040.0,
    ];
    let w = clamped_frequencies("44.03e9");
    for (got, want) in w.iter().zip(printed) {
        assert!(
            (got / want - 1.0).abs() < 2.5e-3,
            "{got} vs the guide's {want}"
        );
    }
}

// ---------------------------------------------------------------------------
// NASTRAN bodies (SUPERELEMENTS.md 4.8 check 6, at the model level).

const ROD_ON_HUB: &str = r#"
name = "rod_on_hub"

[bodies.hub]
kind = "rigid"
mass = 100
inertia = [[20, 0, 0], [0, 25, 0], [0, 0, 30]]
com = [0, 0, 0]
points = { O = [0, 0, 0], A = [0.6, 0, 0] }

[bodies.rod]
kind = "nastran"
f06 = "rod_2cbar_sol103.f06"
bdf = "rod_2cbar_sol103.bdf"
parent_grid = 1
modes = 5
damping = 0

[joints.root]
kind = "clamped"
parent = "hub.A"
child = "rod.P"

[base]
body = "hub"
point = "O"
free = true

[[inputs]]
name = "W"
wrench = "hub.O"

[[outputs]]
name = "A"
accel = "hub.O"
"#;

/// The fixture's weight-generator mass `MO` about the basic origin (its
/// GRID 1, the rod's root), symmetrised, read from the `.f06` here.
fn fixture_mo() -> DMatrix<f64> {
    let f06 = sdt::io::nastran::f06::read(
        Path::new("tests/fixtures/nastran/rod_2cbar_sol103.f06"),
        Some(1),
    )
    .unwrap();
    let mo = DMatrix::from_fn(6, 6, |i, j| f06.weight.mo[i][j]);
    assert!((mo[(0, 0)] - 21.20575).abs() < 1e-12);
    0.5 * (&mo + mo.transpose())
}

#[test]
fn a_nastran_rod_on_a_free_hub_has_the_free_free_frequencies_of_the_hybrid_problem() {
    let model = build(ROD_ON_HUB).unwrap();
    let sys = model.lft.nominal().unwrap();
    assert_eq!(sys.nx(), 10);
    let d_hub = dm(&rigid_model(
        100.0,
        &Matrix3::from_diagonal(&Vector3::new(20.0, 25.0, 30.0)),
        &Vector3::zeros(),
    ));
    let t = dm(&tau(&(-Vector3::new(0.6, 0.0, 0.0))));
    let expected = (d_hub + t.transpose() * fixture_mo() * &t)
        .try_inverse()
        .unwrap();
    let gain = sys.dcgain().unwrap().matrix().unwrap();
    assert!(rel(&gain, &expected) < 1e-9, "{:e}", rel(&gain, &expected));
    let mut w: Vec<f64> = sys
        .damp()
        .unwrap()
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.wn)
        .collect();
    w.sort_by(f64::total_cmp);
    let table = [
        526.7256136,
        542.4291911,
        2131.754066,
        2147.515331,
        8344.022084,
    ];
    assert_eq!(w.len(), 5);
    for (got, want) in w.iter().zip(table) {
        assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
    }
}

#[test]
fn nastran_frequency_uncertainty_gives_parameters_with_two_occurrences() {
    let text = ROD_ON_HUB.replace(
        "damping = 0",
        "damping = 0.01\nfreq_uncertainty_percent = [20, 10, 10, 0, 0]",
    );
    let model = build(&text).unwrap();
    let names: Vec<&str> = model.parameters.iter().map(|p| p.name()).collect();
    assert_eq!(names, ["w_rod_1", "w_rod_2", "w_rod_3"]);
    let w = &model.parameters[0];
    // RADIANS of mode 1 in the fixture, 20 %.
    assert!((w.nominal() - 400.2596).abs() < 1e-9);
    assert!((w.lo() - 0.8 * 400.2596).abs() < 1e-9);
    for n in names {
        assert_eq!(model.occurrences(n), 2, "{n}");
    }
    // The parameter is exact over its range: on a clamped hub the rod's
    // modes are its own, so at w_rod_1 = its lower bound a pole pair is
    // -xi w +- j w sqrt(1 - xi^2) with that w. (The Delta reduction once
    // judged the 2 xi omega coupling round-off next to omega_5^2 = 6e7 and
    // dropped that occurrence.)
    let clamped = build(
        &text
            .replace("free = true", "free = false")
            .replace("hub.O", "hub.A"),
    )
    .unwrap();
    let lo = clamped.parameters[0].lo();
    let poles = clamped
        .substitute(&[("w_rod_1", lo)])
        .unwrap()
        .nominal()
        .unwrap()
        .damp()
        .unwrap();
    let pole = poles
        .iter()
        .min_by(|a, b| (a.wn - lo).abs().total_cmp(&(b.wn - lo).abs()))
        .unwrap();
    assert!((pole.wn / lo - 1.0).abs() < 1e-9, "{} vs {lo}", pole.wn);
    assert!((pole.zeta.unwrap() - 0.01).abs() < 1e-9, "{:?}", pole.zeta);
}

#[test]
fn nastran_errors_name_the_key() {
    let cases = [
        (
            ROD_ON_HUB.replace("modes = 5", "modes = 6"),
            "modes = 6 but the .f06 has 5 modes",
        ),
        (
            ROD_ON_HUB.replace("f06 = \"rod_2cbar_sol103.f06\"", "f06 = \"missing.f06\""),
            "m.toml: bodies.rod.f06: ",
        ),
        (
            ROD_ON_HUB.replace("modes = 5", "modes = 5\nchild_grids = { TIP = 1 }"),
            "m.toml: bodies.rod.child_grids.TIP: GRID 1 is the parent grid",
        ),
        (
            ROD_ON_HUB.replace("modes = 5", "modes = 5\nchild_grids = { TIP = 7 }"),
            "GRID 7 is not in the .bdf",
        ),
        (
            ROD_ON_HUB.replace("modes = 5", "modes = 5\npoints = { Q = [0, 0, 0] }"),
            "m.toml: bodies.rod.points: `points` does not apply to a nastran body",
        ),
        (
            ROD_ON_HUB.replace("modes = 5", "modes = 5\nmass = 2"),
            "m.toml: bodies.rod.mass: `mass` does not apply to a nastran body",
        ),
    ];
    for (text, expected) in cases {
        let e = error_of(&text);
        assert!(e.contains(expected), "expected `{expected}` in `{e}`");
    }
}

/// The bundled NASTRAN spacecraft: locked by its drive's spring at zero
/// frequency, the gain from the hub wrench to the hub acceleration is the
/// inverse of the rigid composite (hub, rod's weight-generator mass, the
/// drive's shaft inertia about x), at any drive angle.
#[test]
fn the_nastran_spacecraft_has_the_static_gain_of_its_rigid_composite() {
    let model = assembly::load(Path::new("examples/models/sc_nastran_rod.toml")).unwrap();
    let names: Vec<&str> = model.parameters.iter().map(|p| p.name()).collect();
    assert_eq!(names, ["theta", "w_rod_1", "w_rod_2", "w_rod_3"]);
    for theta in [0.0, 0.7, -2.0] {
        let sys = model
            .substitute(&[("theta", theta)])
            .unwrap()
            .nominal()
            .unwrap();
        let gain = sys.dcgain().unwrap().matrix().unwrap();
        let got = gain.view((0, 0), (6, 6)).clone_owned();
        let (c, s) = (f64::cos(theta), f64::sin(theta));
        // v_hub = R v_rod: a rotation by theta about x.
        let r = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
        let mut rod = fixture_mo();
        rod[(3, 3)] += 0.05; // the shaft, about the rod's x axis at P
        let d_hub = dm(&rigid_model(
            150.0,
            &Matrix3::from_diagonal(&Vector3::new(40.0, 45.0, 50.0)),
            &Vector3::zeros(),
        ));
        let t = diag6(&r.transpose()) * dm(&tau(&(-Vector3::new(0.8, 0.0, 0.0))));
        let expected = (d_hub + t.transpose() * rod * &t).try_inverse().unwrap();
        assert!(
            rel(&got, &expected) < 1e-9,
            "theta = {theta}: {:e}",
            rel(&got, &expected)
        );
    }
}

/// Over the whole box the NASTRAN spacecraft evaluates: its loop `I - D22
/// Delta` is well posed everywhere, and once showed a condition number of
/// 3e12 at `theta = 3.1` (omega^2 of the rod's modes beside order-1
/// couplings) until the Delta channels were balanced.
#[test]
fn the_nastran_spacecraft_evaluates_at_every_corner_of_its_box() {
    let model = assembly::load(Path::new("examples/models/sc_nastran_rod.toml")).unwrap();
    let p = &model.parameters;
    for bits in 0..16u32 {
        let at: Vec<(&str, f64)> = p
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let x = if bits >> i & 1 == 1 { q.hi() } else { q.lo() };
                // The angle's bounds are the same rotation: step inside them.
                (q.name(), if q.name() == "theta" { 0.99 * x } else { x })
            })
            .collect();
        let sys = model.lft.eval(&at);
        assert!(sys.is_ok(), "{at:?}: {:?}", sys.err());
    }
}
