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
