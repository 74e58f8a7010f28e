//! Validation of model descriptions: every error found, with its key path;
//! names; numeric fields; orientations; admissibility over the parameter
//! box; wheels as momentum devices.

use std::path::Path;

use nalgebra::{DMatrix, Matrix3, Vector3};
use num_complex::Complex64;
use sdt::assembly;
use sdt::spec::validate::{validate, Topology};
use sdt::spec::ModelSpec;
use sdt::Error;

const EXAMPLE: &str = include_str!("../examples/models/sc_two_arrays.toml");

fn spec(text: &str) -> ModelSpec {
    ModelSpec::from_toml(text, "m.toml").unwrap()
}

fn check(text: &str) -> Result<Topology, Error> {
    validate(&spec(text), "m.toml").map(|(_, t)| t)
}

/// The error lines of a description that must fail.
fn errors(text: &str) -> Vec<String> {
    match check(text) {
        Ok(_) => panic!("no error"),
        Err(e) => e.each().iter().map(|e| e.to_string()).collect(),
    }
}

/// The one error of a description, which must start with `m.toml: key: `.
fn error_at(text: &str, key: &str) -> String {
    let e = errors(text);
    assert_eq!(e.len(), 1, "one error expected: {e:#?}");
    let prefix = format!("m.toml: {key}: ");
    assert!(
        e[0].starts_with(&prefix),
        "expected {prefix}..., got {}",
        e[0]
    );
    e[0][prefix.len()..].to_string()
}

fn replaced(from: &str, to: &str) -> String {
    assert!(EXAMPLE.contains(from), "`{from}` is not in the example");
    EXAMPLE.replacen(from, to, 1)
}

// ------------------------------------------------------- every error found

#[test]
fn three_independent_errors_are_three_lines() {
    let text = replaced("mass = \"m_hub\"", "mass = \"m_hubb\"")
        .replace("axis = [0, -1, 0]", "axis = [0, -1]")
        .replace("torque = \"sadm2\"", "torque = \"sadm3\"");
    let e = check(&text).unwrap_err();
    assert!(matches!(e, Error::Many(_)), "{e:?}");
    let lines: Vec<String> = e.to_string().lines().map(String::from).collect();
    assert_eq!(
        lines,
        [
            "m.toml: bodies.hub.mass: unknown name `m_hubb` (not a constant or parameter); did you mean `m_hub`?",
            "m.toml: joints.sadm2.axis: expected 3 values, got 2",
            "m.toml: inputs[2].torque: unknown joint `sadm3`; did you mean `sadm1`?",
        ]
    );
    // Each is a spec error (exit 2) of its own.
    assert!(e.each().iter().all(|e| matches!(e, Error::Spec { .. })));
}

#[test]
fn errors_in_parameters_do_not_hide_the_others() {
    let text = replaced("percent = 20", "percent = -20").replace("body = \"hub\"", "body = \"hb\"");
    let e = errors(&text);
    // The use of the parameter in error is not an error of its own.
    assert_eq!(
        e,
        [
            "m.toml: params.m_hub: percent = -20 must be positive and finite",
            "m.toml: base: unknown body `hb`; did you mean `hub`?"
        ]
    );
}

// ------------------------------------------------------------------- names

fn input_named(name: &str) -> String {
    let quoted = serde_json::to_string(name).unwrap(); // a TOML basic string too
    replaced("name = \"Cm1\"", &format!("name = {quoted}"))
}

#[test]
fn names_follow_the_grammar() {
    let cases: [(&str, &str); 5] = [
        ("", "the name is empty"),
        (
            "a\0b",
            r#"the name "a\0b" is not an identifier: '\0' is not allowed"#,
        ),
        (
            "a\nb",
            r#"the name "a\nb" is not an identifier: '\n' is not allowed"#,
        ),
        (
            "??=",
            r#"the name "??=" is not an identifier: '?' is not allowed"#,
        ),
        (
            "W_B(1)",
            r#"the name "W_B(1)" is not an identifier: '(' is not allowed (names match [A-Za-z_][A-Za-z0-9_]*); it is also a channel name of input `W_B`"#,
        ),
    ];
    for (name, reason) in cases {
        let r = error_at(&input_named(name), "inputs[1].name");
        assert!(r.starts_with(reason), "{name:?}: {r}");
    }
    let long = "x".repeat(5000);
    let r = error_at(&input_named(&long), "inputs[1].name");
    assert!(
        r.contains("has 5000 characters (at most 64)") && r.len() < 150,
        "{r}"
    );
    // A body name of 5000 characters or with a newline: the whole message
    // (its key path too) is one short line.
    for bad in ["y".repeat(5000), "a\nb".to_string()] {
        let quoted = serde_json::to_string(&bad).unwrap();
        let text = replaced("[bodies.sa2]", &format!("[bodies.{quoted}]")).replace(
            "child = \"sa2.P\"",
            &format!(
                "child = {}",
                serde_json::to_string(&format!("{bad}.P")).unwrap()
            ),
        );
        let e = errors(&text);
        assert!(
            e.iter().all(|l| !l.contains('\n') && l.len() < 600),
            "{e:#?}"
        );
        assert!(e[0].starts_with("m.toml: bodies."), "{}", e[0]);
    }
    // Every kind of name, each at its key.
    let text = replaced("[bodies.sa2]", "[bodies.\"sa-2\"]")
        .replace("child = \"sa2.P\"", "child = \"sa-2.P\"")
        .replace(
            "points = { A1 = [0, 1, 0]",
            "points = { \"A 1\" = [0, 1, 0]",
        )
        .replace("parent = \"hub.A1\"", "parent = \"hub.A 1\"")
        .replace("[joints.sadm1]", "[joints.\"1sadm\"]")
        .replace("torque = \"sadm1\"", "torque = \"1sadm\"")
        .replace("name = \"Xdd_B\"", "name = \"Xdd B\"");
    let e = errors(&text);
    let keys: Vec<&str> = e
        .iter()
        .map(|l| l.split(": ").nth(1).unwrap_or(""))
        .collect();
    assert_eq!(
        keys,
        [
            "bodies.hub.points.A 1",
            "bodies.sa-2",
            "joints.1sadm",
            "outputs[0].name"
        ],
        "{e:#?}"
    );
}

#[test]
fn model_and_parameter_names_are_no_keywords() {
    for (kw, lang) in [
        ("void", "C99"),
        ("int", "C99"),
        ("_Bool", "C99"),
        ("fn", "Rust"),
        ("type", "Rust"),
        ("self", "Rust"),
        ("Self", "Rust"),
        ("_", "Rust"),
        ("yield", "Rust"),
        ("while", "C99 and Rust"),
    ] {
        let r = error_at(
            &replaced("name = \"sc_two_arrays\"", &format!("name = \"{kw}\"")),
            "name",
        );
        assert_eq!(
            r,
            format!(
                "`{kw}` is a {lang} keyword: the model name names generated types and C symbols"
            )
        );
        let text = EXAMPLE
            .replace("[params.m_hub]", &format!("[params.{kw}]"))
            .replace("mass = \"m_hub\"", &format!("mass = \"{kw}\""));
        let e = errors(&text);
        assert!(
            e[0].starts_with(&format!("m.toml: params.{kw}: `{kw}` is a {lang} keyword")),
            "{e:#?}"
        );
    }
    // Bodies and channels are not identifiers of the generated code.
    let text = replaced("name = \"Cm1\"", "name = \"int\"");
    assert!(check(&text).is_ok());
}

#[test]
fn names_of_one_kind_are_unique() {
    let r = error_at(&input_named("W_B"), "inputs[1].name");
    assert_eq!(r, "input `W_B` is defined twice");
    let closures = "\n[[closures]]\nname = \"c\"\nkind = \"spring\"\na = \"hub.A1\"\nb = \"sa1.P\"\nstiffness = [1, 1, 1, 1, 1, 1]\n";
    let text = format!("{EXAMPLE}{closures}{closures}");
    let r = error_at(&text, "closures[1].name");
    assert_eq!(r, "closure `c` is defined twice");
    // A wrench output naming a joint and a closure at once.
    let text = format!(
        "{EXAMPLE}{}",
        closures.replace("name = \"c\"", "name = \"sadm1\"")
    )
    .replace("accel = \"hub.B\"", "wrench = \"sadm1\"");
    let r = error_at(&text, "outputs[0].wrench");
    assert_eq!(r, "`sadm1` names both a joint and a closure: rename one");
}

// ---------------------------------------------------------- numeric fields

#[test]
fn huge_and_non_finite_fields_are_refused_with_their_key() {
    // (from, to, key, reason): parameter nominals and bounds included.
    let cases = [
        (
            "com = [0, 0, 0]",
            "com = [1e200, 0, 0]",
            "bodies.hub.com[0]",
            "1e200 exceeds 1e100 in magnitude",
        ),
        (
            "com = [0, 0, 0]",
            "com = [\"2 * 1e100\", 0, 0]",
            "bodies.hub.com[0]",
            "2e100 exceeds 1e100 in magnitude",
        ),
        (
            "com = [0, 0, 0]",
            "com = [0, nan, 0]",
            "bodies.hub.com[1]",
            "NaN is not a finite number",
        ),
        (
            "damping = 0.003",
            "damping = inf",
            "bodies.sa1.damping",
            "inf is not a finite number",
        ),
        (
            "nominal = 1000.0",
            "nominal = 1e101",
            "params.m_hub.nominal",
            "1e101 exceeds 1e100 in magnitude",
        ),
        (
            "nominal = 1000.0\npercent = 20",
            "nominal = 1e100\npercent = 20",
            "params.m_hub",
            "the upper bound 1.2e100 exceeds 1e100 in magnitude",
        ),
    ];
    for (from, to, key, reason) in cases {
        assert_eq!(error_at(&replaced(from, to), key), reason);
    }
    // Closure stiffness is a numeric field too.
    let text = format!("{EXAMPLE}\n[[closures]]\nname = \"c\"\nkind = \"spring\"\na = \"hub.A1\"\nb = \"sa1.P\"\nstiffness = [1, 1, 1e300, 1, 1, 1]\n");
    let r = error_at(&text, "closures[0].stiffness[2]");
    assert_eq!(r, "1e300 exceeds 1e100 in magnitude");
}

// ------------------------------------------------------------ orientations

const R8: &str =
    "orientation = [[0.70710678, -0.70710678, 0], [0.70710678, 0.70710678, 0], [0, 0, 1]]";

#[test]
fn orientations_to_8_digits_are_re_orthonormalised_with_a_warning() {
    let text = replaced("orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]", R8);
    let t = check(&text).unwrap();
    assert_eq!(t.warnings.len(), 1, "{:?}", t.warnings);
    let w = &t.warnings[0];
    assert!(
        w.starts_with("joints.sadm2.orientation: |R^T R - I| = 4.7")
            && w.ends_with("e-9; re-orthonormalised (nearest rotation)"),
        "{w}"
    );
    // The rotation used is orthonormal to machine precision and the nearest one.
    let s = spec(&text);
    let scope = sdt::spec::scope::Scope::new(&s, "m.toml").unwrap();
    let rows = s.joints["sadm2"].orientation.as_ref().unwrap();
    let (r, _) = sdt::spec::validate::rotation_matrix_checked(&scope, rows, "k").unwrap();
    assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-15);
    let c = std::f64::consts::FRAC_1_SQRT_2;
    assert!((r - Matrix3::new(c, -c, 0.0, c, c, 0.0, 0.0, 0.0, 1.0)).norm() < 1e-15);
    // Exact matrices get no warning; 1e-5 off is refused; a reflection too.
    assert!(check(EXAMPLE).unwrap().warnings.is_empty());
    let r = error_at(
        &replaced(
            "orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]",
            "orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1.00001]]",
        ),
        "joints.sadm2.orientation",
    );
    assert!(
        r.starts_with("not orthonormal (|R^T R - I| = 2.000e-5, more than 1e-6)"),
        "{r}"
    );
    let r = error_at(
        &replaced(
            "orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]",
            "orientation = [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]",
        ),
        "joints.sadm2.orientation",
    );
    assert!(r.starts_with("determinant -1, not +1"), "{r}");
}

#[test]
fn the_warning_reaches_the_assembled_model() {
    let text = replaced("orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]", R8);
    let m = assembly::build(&spec(&text), "m.toml", Path::new(".")).unwrap();
    assert!(
        m.warnings
            .iter()
            .any(|w| w.starts_with("joints.sadm2.orientation: ")),
        "{:?}",
        m.warnings
    );
}

// ---------------------------------------------------------- the messages

#[test]
fn messages_are_short_and_say_what_was_given() {
    let long = format!("\"{}\"", "1 + ".repeat(400) + "(");
    let r = error_at(
        &replaced("damping = 0.003", &format!("damping = {long}")),
        "bodies.sa1.damping",
    );
    assert!(
        r.contains("... (1601 characters)") && r.len() < 400,
        "{} chars: {r}",
        r.len()
    );
    let r = error_at(
        &replaced("percent = 20", "range = [1200, 800]"),
        "params.m_hub.range",
    );
    assert_eq!(
        r,
        "range [1200, 800] is reversed: the lower bound comes first"
    );
    assert!(!r.contains("percent"));
    let r = error_at(
        &replaced("axis = [0, -1, 0]", "axis = [0, -2, 0]"),
        "joints.sadm2.axis",
    );
    assert!(!r.contains("joints.sadm2.axis"), "{r}");
    assert!(
        r.starts_with("axis [0.0, -2.0, 0.0] has norm 2, not 1"),
        "{r}"
    );
    let wheel = "\n[bodies.rw]\nkind = \"wheel\"\naxis = [0, 0, 1]\nazimuth = 0\nelevation = 0\nmass = 1\naxial_inertia = 0.02\nradial_inertia = 0.011\nspin = 100\ncom = [0, 0, 0]\npoints = { P = [0, 0, 0] }\n[joints.jw]\nkind = \"clamped\"\nparent = \"hub.B\"\nchild = \"rw.P\"\n";
    let r = error_at(&format!("{EXAMPLE}{wheel}"), "bodies.rw");
    assert_eq!(
        r,
        "the wheel gives both `axis` and `azimuth`/`elevation`: give one of them"
    );
}

#[test]
fn misspelled_names_get_a_suggestion() {
    let cases = [
        (
            replaced("angle = \"theta\"", "angle = \"thetta\""),
            "joints.sadm1.angle",
            "unknown name `thetta` (not a constant or parameter); did you mean `theta`?",
        ),
        (
            replaced("parent = \"hub.A1\"", "parent = \"hbu.A1\""),
            "joints.sadm1.parent",
            "unknown body `hbu`; did you mean `hub`?",
        ),
        (
            replaced("parent = \"hub.A1\"", "parent = \"hub.a1\""),
            "joints.sadm1.parent",
            "`hub` has no point `a1`; did you mean `A1`?",
        ),
        (
            replaced("torque = \"sadm1\"", "torque = \"sadm\""),
            "inputs[1].torque",
            "unknown joint `sadm`; did you mean `sadm1`?",
        ),
        (
            replaced("accel = \"hub.B\"", "wrench = \"sadm11\""),
            "outputs[0].wrench",
            "unknown joint or closure `sadm11`; did you mean `sadm1`?",
        ),
        (
            replaced("parent = \"hub.A1\"", "parent = \"hub.Zz\""),
            "joints.sadm1.parent",
            "`hub` has no point `Zz` (points: A1, A2, B)",
        ),
    ];
    for (text, key, reason) in cases {
        assert_eq!(error_at(&text, key), reason);
    }
    // A constant, misspelled.
    let text = replaced("[params.theta]", "[constants]\nkk = 1000\n\n[params.theta]").replace(
        "stiffness = 1000, damping = 50 }\n\n[joints.sadm2]",
        "stiffness = \"k\", damping = 50 }\n\n[joints.sadm2]",
    );
    assert_eq!(
        error_at(&text, "joints.sadm1.mechanism.stiffness"),
        "unknown name `k` (not a constant or parameter); did you mean `kk`?"
    );
}

// ------------------------------------------------- admissibility over the box

/// The guide's tutorial 3 box: each hub inertia 20 %.
fn tutorial3_box() -> String {
    replaced(
        "inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]]",
        "inertia = [[\"IBx\", 0, 0], [0, \"IBy\", 0], [0, 0, \"IBz\"]]",
    )
    .replace(
        "[params.m_hub]",
        "[params.IBx]\nnominal = 75\npercent = 20\n[params.IBy]\nnominal = 40\npercent = 20\n[params.IBz]\nnominal = 80\npercent = 20\n\n[params.m_hub]",
    )
}

#[test]
fn box_corners_that_break_the_triangle_inequality_are_warnings() {
    let t = check(&tutorial3_box()).unwrap();
    assert_eq!(t.warnings.len(), 1, "{:?}", t.warnings);
    // First corner (lower bounds first): IBx = 60, IBy = 32, IBz = 96: 60 + 32 < 96.
    assert_eq!(
        t.warnings[0],
        "bodies.hub.inertia: at the corner IBx = 60, IBy = 32, IBz = 96 of the parameter box, the principal moments [32, 60, 96] violate the triangle inequality I1 + I2 >= I3 (1 of 8 corners; the nominal keeps it)"
    );
    // And the model assembles, the warning with it.
    let m = assembly::build(&spec(&tutorial3_box()), "m.toml", Path::new(".")).unwrap();
    assert!(m.warnings.contains(&t.warnings[0]), "{:?}", m.warnings);
    // At a point of the box, for `--set`.
    let s = spec(&tutorial3_box());
    let w = sdt::spec::admissible::warnings_at(
        &s,
        "m.toml",
        &[("IBz", 95.0), ("IBy", 33.0), ("IBx", 61.0)],
    )
    .unwrap();
    assert_eq!(
        w,
        ["bodies.hub.inertia: at IBz = 95, IBy = 33, IBx = 61: the principal moments [33, 61, 95] violate the triangle inequality I1 + I2 >= I3"]
    );
    assert!(sdt::spec::admissible::warnings_at(&s, "m.toml", &[])
        .unwrap()
        .is_empty());
}

#[test]
fn a_mass_or_inertia_not_positive_in_the_box_is_an_error_naming_the_corner() {
    let r = error_at(
        &replaced("percent = 20", "range = [-10, 2000]"),
        "bodies.hub.mass",
    );
    assert_eq!(r, "at the corner m_hub = -10 of the parameter box, the mass -10 is not positive (the model is singular there)");
    let text = tutorial3_box().replace(
        "nominal = 40\npercent = 20",
        "nominal = 40\nplus_minus = 45",
    );
    let r = error_at(&text, "bodies.hub.inertia");
    assert!(
        r.starts_with("at the corner IBx = 60, IBy = -5, IBz = 64 of the parameter box, the inertia is not positive definite (principal moments [-5, 60, 64])"),
        "{r}"
    );
    // The nominal itself.
    let r = error_at(
        &replaced(
            "inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]]",
            "inertia = [[75, 0, 0], [0, 4, 0], [0, 0, 80]]",
        ),
        "bodies.hub.inertia",
    );
    assert_eq!(
        r,
        "the principal moments [4, 75, 80] violate the triangle inequality I1 + I2 >= I3"
    );
}

#[test]
fn the_residual_mass_is_checked_over_the_box() {
    // sa1: mass 18 kg; its participation factors carry 2.5^2 + 1.2^2 + 1.1^2
    // = 8.86 kg along z/x at P; a mass down to 8 kg leaves too little.
    let text = replaced(
        "[bodies.sa1]\nkind = \"flexible\"\nmass = 18",
        "[bodies.sa1]\nkind = \"flexible\"\nmass = \"m_sa\"",
    )
    .replace(
        "[params.m_hub]",
        "[params.m_sa]\nnominal = 18\nrange = [8, 20]\n\n[params.m_hub]",
    );
    let r = error_at(&text, "bodies.sa1.modes");
    assert!(
        r.starts_with("at the corner m_sa = 8 of the parameter box, the residual mass D_P - L^T L is not positive semi-definite: smallest eigenvalue -"),
        "{r}"
    );
    let ok = text.replace("range = [8, 20]", "range = [12, 20]");
    assert!(check(&ok).is_ok());
}

#[test]
fn more_than_ten_parameters_are_sampled() {
    // Twelve parameters on the hub's inertia: 1024 seeded samples, deterministic.
    let mut text = tutorial3_box();
    let mut params = String::new();
    for k in 0..9 {
        params.push_str(&format!("[params.e{k}]\nnominal = 1\npercent = 10\n"));
    }
    text = text.replace("[params.m_hub]", &format!("{params}\n[params.m_hub]"));
    text = text.replace(
        "[0, 0, \"IBz\"]]",
        "[0, 0, \"IBz * e0 * e1 * e2 * e3 * e4 * e5 * e6 * e7 * e8\"]]",
    );
    let a = check(&text).unwrap().warnings;
    let b = check(&text).unwrap().warnings;
    assert_eq!(a, b);
    assert_eq!(a.len(), 1, "{a:?}");
    assert!(a[0].contains("of 1024 corners"), "{}", a[0]);
}

// ------------------------------------------------------- momentum wheels

/// The guide's tutorial 10.3 wheel: mass 0, radial inertia 0, axial
/// `IwRW = 100 / wRW`, on a rigid platform free at its centre of mass.
const WHEEL_PLATFORM: &str = r#"
name = "momentum_wheel"
[constants]
wRW = "20000 * pi / 60"
IwRW = "100 / wRW"
[params.RW1]
nominal = 0
plus_minus = "wRW"
[bodies.hub]
kind = "rigid"
mass = 1000
inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]]
com = [0, 0, 0]
points = { B = [0, 0, 0], W = [0.3, -0.2, 0.1] }
[bodies.rw1]
kind = "wheel"
azimuth = 0
elevation = "pi / 4"
mass = 0
axial_inertia = "IwRW"
radial_inertia = 0
spin = "RW1"
com = [0, 0, 0]
points = { P = [0, 0, 0] }
[joints.m1]
kind = "clamped"
parent = "hub.W"
child = "rw1.P"
"#;

/// A hub free at `B`, the wrench there in, its acceleration out.
const FREE_AT_B: &str = r#"
[base]
body = "hub"
point = "B"
free = true
[[inputs]]
name = "W_B"
wrench = "hub.B"
[[outputs]]
name = "Xdd_B"
accel = "hub.B"
"#;

fn wheel_platform() -> String {
    format!("{WHEEL_PLATFORM}{FREE_AT_B}")
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[test]
fn a_momentum_wheel_couples_as_its_momentum_h_says() {
    let model = assembly::build(&spec(&wheel_platform()), "m.toml", Path::new(".")).unwrap();
    let spin = 1000.0;
    let ss = model
        .substitute(&[("RW1", spin)])
        .unwrap()
        .nominal()
        .unwrap();
    // Closed form: m a = F; J_tot wd + w x h = T, linearised about rest:
    // (J_tot s - [h]x) w = T, with J_tot = J + I_w u u^T (the wheel adds its
    // axial inertia only) and h = I_w spin u.
    let iw = 100.0 / (20000.0 * std::f64::consts::PI / 60.0);
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let u = Vector3::new(c, 0.0, c);
    let j = Matrix3::from_diagonal(&Vector3::new(75.0, 40.0, 80.0)) + iw * u * u.transpose();
    let h = iw * spin * u;
    assert!((h.norm() - 95.49296585513721).abs() < 1e-9, "{}", h.norm());
    let w = [0.05, 0.7, 3.0];
    let fr = ss.freqresp(&w).unwrap();
    for (k, &wk) in w.iter().enumerate() {
        let s = Complex64::new(0.0, wk);
        let a = DMatrix::from_fn(3, 3, |r, q| {
            Complex64::from(j[(r, q)]) * s - Complex64::from(skew(&h)[(r, q)])
        });
        let wd = a.try_inverse().unwrap() * s; // angular acceleration per torque
        let g = &fr.response[k];
        let mut err: f64 = 0.0;
        for r in 0..6 {
            for q in 0..6 {
                let expected = match (r < 3, q < 3) {
                    (true, true) => Complex64::from(if r == q { 1e-3 } else { 0.0 }),
                    (false, false) => wd[(r - 3, q - 3)],
                    _ => Complex64::from(0.0),
                };
                err = err.max((g[(r, q)] - expected).norm() / wd.norm());
            }
        }
        assert!(err < 1e-13, "w = {wk}: relative error {err:e}");
    }
    // The mass-less, radial-less wheel passes validation with no warning.
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
}

#[test]
fn a_wheel_axial_inertia_above_twice_the_radial_one_is_refused() {
    let text = wheel_platform().replace("radial_inertia = 0", "radial_inertia = 0.04");
    let r = error_at(&text, "bodies.rw1.axial_inertia");
    assert!(
        r.starts_with("the axial inertia 0.0954929")
            && r.contains("exceeds twice the radial inertia 0.04")
            && r.ends_with("(the triangle inequality; a thin disc is the limit)"),
        "{r}"
    );
    assert!(
        check(&wheel_platform().replace("radial_inertia = 0", "radial_inertia = 0.048")).is_ok()
    );
    let r = error_at(
        &wheel_platform().replace("mass = 0\n", "mass = -1\n"),
        "bodies.rw1.mass",
    );
    assert_eq!(r, "the wheel mass -1 is negative");
}

/// A rigid hub carrying a one-mode panel whose mode carries all of its
/// 18 kg along z: participation `sqrt(18)` printed as `L`.
fn panel_with_participation(l: &str) -> String {
    format!(
        r#"
name = "panel"
[bodies.hub]
kind = "rigid"
mass = 100
inertia = [[10, 0, 0], [0, 10, 0], [0, 0, 10]]
com = [0, 0, 0]
points = {{ A = [1, 0, 0], B = [0, 0, 0] }}
[bodies.sa]
kind = "flexible"
mass = 18
inertia = [[6, 0, 0], [0, 1, 0], [0, 0, 6]]
com = [0, 0, 0]
points = {{ P = [0, 0, 0] }}
damping = 0.003
modes = [{{ omega = 5.6, participation = [0, 0, {l}, 0, 0, 0] }}]
[joints.j]
kind = "clamped"
parent = "hub.A"
child = "sa.P"
{FREE_AT_B}"#
    )
}

#[test]
fn printed_participation_factors_pass_the_residual_mass_check() {
    // 4.242641^2 = 18.0000025: the residual is -2.5e-6 kg, 1.4e-7 of D_P's
    // largest eigenvalue (18): printed data, accepted by validation and block.
    let m = assembly::build(
        &spec(&panel_with_participation("4.242641")),
        "m.toml",
        Path::new("."),
    );
    assert!(m.is_ok(), "{:?}", m.err());
    // 4.2436^2 = 18.0081: 4.5e-4 relative, refused.
    let r = error_at(&panel_with_participation("4.2436"), "bodies.sa.modes");
    assert!(r.starts_with("the residual mass D_P - L^T L is not positive semi-definite: smallest eigenvalue -0.00814"), "{r}");
}

/// Every bundled model with each line deleted, and each number replaced by
/// 1e200, nan, -1 or 0: validation does not panic, and no message repeats its key.
#[test]
fn mutated_models_give_keyed_errors_without_repeats() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
    let mut cases = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let mut variants = Vec::new();
        for k in 0..lines.len() {
            let mut v = lines.clone();
            v.remove(k);
            variants.push(v.join("\n"));
            for bad in ["1e200", "nan", "-1", "0"] {
                if let Some((key, _)) = lines[k].split_once(" = ") {
                    if lines[k]
                        .split_once(" = ")
                        .is_some_and(|(_, x)| x.parse::<f64>().is_ok())
                    {
                        let mut v = lines.clone();
                        let line = format!("{key} = {bad}");
                        v[k] = &line;
                        variants.push(v.join("\n"));
                    }
                }
            }
        }
        for v in variants {
            let Ok(spec) = ModelSpec::from_toml(&v, "m.toml") else {
                continue;
            };
            cases += 1;
            let Err(e) = validate(&spec, "m.toml") else {
                continue;
            };
            for e in e.each() {
                let Error::Spec { key, reason, .. } = e else {
                    panic!("not a spec error: {e}");
                };
                assert!(!key.is_empty() || reason.contains("file"), "no key: {e}");
                assert!(!reason.contains(&format!("{key}: ")), "repeated key: {e}");
            }
        }
    }
    assert!(cases > 500, "{cases} cases");
}
