//! Spinning wheel and sloshing mass blocks (BLOCKS.md section 3).
//!
//! Platforms carrying wheels are assembled by a star product: the
//! platform's inverse model (`rigid_body` without a parent, inputs
//! `[W_B; W_P1..]`, outputs `[Xdd_B; Xdd_P1..]`) is the upper model; its last
//! outputs `Xdd_Pk` drive the wheels' inputs, and the wheels' outputs
//! `W_{w/.,Pk}` (the wrench each wheel applies on the platform) are the
//! platform's last inputs `W_{./b,Pk}`: `platform.star(&wheels, 6k, 6k)`.
//! The result is the free platform's inverse model from a wrench at `B`.

mod common;

use common::{match_distance, rel_err, rel_err_c, to_complex};
use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3};
use num_complex::Complex64;
use sdt::blocks::rigid::{rigid_body, RigidBodyData};
use sdt::blocks::slosh::{slosh, SloshData};
use sdt::blocks::wheel::{wheel, WheelData};
use sdt::blocks::{diag3, vec3, UnitAxis};
use sdt::kinematics::{dense, mass_properties, rigid_model, skew};
use sdt::lft::{Lft, Parameter, Range, Value};
use sdt::StateSpace;

const PI: f64 = std::f64::consts::PI;

// Platform: mass, principal inertia at its centre of mass (the origin O).
const M_B: f64 = 200.0;
const J_B: [f64; 3] = [80.0, 120.0, 150.0];
// Wheels: mass, axial and radial inertia.
const M_W: f64 = 4.0;
const I_W: f64 = 0.05;
const I_R: f64 = 0.03;

fn count(l: &Lft, name: &str) -> usize {
    l.occurrences()
        .iter()
        .find(|(n, _)| n == name)
        .map_or(0, |(_, r)| *r)
}

fn axis(v: [f64; 3]) -> UnitAxis {
    UnitAxis::new(Vector3::new(v[0], v[1], v[2]), "test axis")
        .unwrap()
        .0
}

fn wheel_data(u: UnitAxis, spin: Value, at: [f64; 3]) -> WheelData {
    WheelData {
        axis: u,
        mass: M_W.into(),
        axial_inertia: I_W.into(),
        radial_inertia: I_R.into(),
        spin,
        center: vec3(at[0], at[1], at[2]),
        point: vec3(at[0], at[1], at[2]),
    }
}

/// `J_W = I_r (I3 - u u^T) + I_w u u^T`.
fn wheel_inertia(u: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() - u * u.transpose()) * I_R + u * u.transpose() * I_W
}

/// The free platform (point `B` at `b`) carrying wheels at `points`.
fn platform_with(wheels: &[(UnitAxis, Value, [f64; 3])], b: [f64; 3]) -> Lft {
    let mut ports = vec![("B".to_string(), vec3(b[0], b[1], b[2]))];
    for (k, (_, _, p)) in wheels.iter().enumerate() {
        ports.push((format!("P{k}"), vec3(p[0], p[1], p[2])));
    }
    let platform = rigid_body(
        "sc",
        &RigidBodyData {
            mass: M_B.into(),
            inertia: diag3(J_B[0], J_B[1], J_B[2]),
            com: vec3(0.0, 0.0, 0.0),
            ports,
        },
        None,
    )
    .unwrap();
    let mut all: Option<Lft> = None;
    for (k, (u, spin, p)) in wheels.iter().enumerate() {
        let w = wheel(&format!("rw{k}"), &wheel_data(*u, spin.clone(), *p)).unwrap();
        all = Some(match all {
            None => w,
            Some(a) => a.append(&w).unwrap(),
        });
    }
    let n = 6 * wheels.len();
    platform.star(&all.unwrap(), n, n).unwrap()
}

/// Total mass properties at the total centre of mass, by summing the rigid
/// models of the platform and the wheels at `O` (parallel-axis theorem).
fn total_inertia(wheels: &[(Vector3<f64>, [f64; 3])]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let mut d_o = rigid_model(
        M_B,
        &Matrix3::from_diagonal(&Vector3::from(J_B)),
        &Vector3::zeros(),
    );
    for (u, p) in wheels {
        // G -> O = -OW
        d_o += rigid_model(M_W, &wheel_inertia(u), &(-Vector3::from(*p)));
    }
    let mp = mass_properties(&d_o).unwrap();
    (mp.mass, mp.com, mp.inertia_g)
}

/// Largest imaginary part among the poles.
fn top_frequency(sys: &StateSpace) -> f64 {
    sys.poles()
        .unwrap()
        .iter()
        .fold(0.0f64, |a, p| a.max(p.im.abs()))
}

#[test]
fn platform_with_a_spinning_wheel_has_the_gyroscopic_mode() {
    // Spin axis z, wheel on the z axis: the total inertia stays principal.
    let spin = 300.0;
    let at = [0.0, 0.0, 0.6];
    let g = platform_with(
        &[(axis([0.0, 0.0, 1.0]), spin.into(), at)],
        [0.5, 0.2, -0.3],
    );
    let n = g.nominal().unwrap();
    assert_eq!((n.nx(), n.nu(), n.ny()), (2, 6, 6));
    let (_, _, j) = total_inertia(&[(Vector3::z(), at)]);
    assert!(j[(0, 1)].abs() + j[(0, 2)].abs() + j[(1, 2)].abs() < 1e-12);
    let w_g = I_W * spin / (j[(0, 0)] * j[(1, 1)]).sqrt();
    let want = [Complex64::new(0.0, w_g), Complex64::new(0.0, -w_g)];
    let err = match_distance(&n.poles().unwrap(), &want) / w_g;
    assert!(err < 1e-9, "gyroscopic mode {w_g}: relative error {err:e}");
}

#[test]
fn rate_outputs_make_the_wheel_states_non_minimal() {
    let g = platform_with(
        &[(axis([0.0, 0.0, 1.0]), 300.0.into(), [0.0, 0.0, 0.6])],
        [0.5, 0.2, -0.3],
    );
    // Outputs [a_B; w]: integrators appended to the angular accelerations.
    let mut c = DMatrix::zeros(6, 3);
    c.view_mut((3, 0), (3, 3)).fill_with_identity();
    let mut b = DMatrix::zeros(3, 6);
    b.view_mut((0, 3), (3, 3)).fill_with_identity();
    let mut d = DMatrix::zeros(6, 6);
    d.view_mut((0, 0), (3, 3)).fill_with_identity();
    let rates: Lft = StateSpace::new(DMatrix::zeros(3, 3), b, c, d)
        .unwrap()
        .into();
    let with_rates = g.series(&rates).unwrap();
    let min = with_rates.minreal(None).unwrap();
    assert_eq!((min.states_before, min.states_after), (5, 3));
    // What is left: the three rate integrators, one of them (about the spin
    // axis) still at 0 and the other two turned into the gyroscopic pair.
    let (_, _, j) = total_inertia(&[(Vector3::z(), [0.0, 0.0, 0.6])]);
    let w_g = I_W * 300.0 / (j[(0, 0)] * j[(1, 1)]).sqrt();
    let want = [
        Complex64::new(0.0, 0.0),
        Complex64::new(0.0, w_g),
        Complex64::new(0.0, -w_g),
    ];
    let poles = min.model.nominal().unwrap().poles().unwrap();
    let err = match_distance(&poles, &want) / w_g;
    assert!(err < 1e-9, "minimal poles {poles:?}: {err:e}");
}

/// Four wheels in a pyramid: azimuths 45 + 90 k deg, elevations alternating
/// +-35.26 deg (`tan el = 1/sqrt 2`, so `sum u u^T = 4/3 I`), centres on a
/// circle of radius 0.5 m in the plane z = 0. `sum u_k = 0`.
fn pyramid() -> Vec<(UnitAxis, [f64; 3])> {
    let el = (1.0 / 2f64.sqrt()).atan();
    (0..4)
        .map(|k| {
            let az = PI / 4.0 + PI / 2.0 * k as f64;
            let e = if k % 2 == 0 { el } else { -el };
            let u = UnitAxis::from_azimuth_elevation(az, e).unwrap();
            (u, [0.5 * az.cos(), 0.5 * az.sin(), 0.0])
        })
        .collect()
}

#[test]
fn pyramid_with_zero_total_momentum_has_no_gyroscopic_coupling() {
    let b = [0.4, -0.3, 0.7];
    let spinning: Vec<_> = pyramid()
        .into_iter()
        .map(|(u, p)| (u, Value::Number(250.0), p))
        .collect();
    let still: Vec<_> = pyramid()
        .into_iter()
        .map(|(u, p)| (u, Value::Number(0.0), p))
        .collect();
    let sum: Vector3<f64> = pyramid().iter().map(|(u, _)| u.vector()).sum();
    assert!(sum.norm() < 1e-15);
    let (g1, g0) = (
        platform_with(&spinning, b).nominal().unwrap(),
        platform_with(&still, b).nominal().unwrap(),
    );
    assert_eq!(g1.nx(), 8);
    // The rigid reference: the inverse of the total mass matrix at B.
    let wheels: Vec<_> = pyramid().iter().map(|(u, p)| (u.vector(), *p)).collect();
    let (m, og, j) = total_inertia(&wheels);
    let d_b = rigid_model(m, &j, &(Vector3::from(b) - og));
    let rigid = to_complex(&dense(&d_b.try_inverse().unwrap()));
    let w = [0.01, 0.3, 2.0, 40.0, 900.0];
    let (r1, r0) = (g1.freqresp(&w).unwrap(), g0.freqresp(&w).unwrap());
    for ((wk, spin), still) in w.iter().zip(&r1.response).zip(&r0.response) {
        let err = rel_err_c(spin, still);
        assert!(err < 1e-9, "w = {wk}: spinning vs still {err:e}");
        let err = rel_err_c(still, &rigid);
        assert!(err < 1e-12, "w = {wk}: still vs rigid {err:e}");
    }
}

#[test]
fn pyramid_with_momentum_along_z_has_one_gyroscopic_frequency() {
    // Wheels with elevation + spin at a, those with elevation - at b: the
    // horizontal parts cancel pairwise, sum h = 2 I_w sin(el) (a - b) z.
    let (a, b) = (400.0, 100.0);
    let wheels: Vec<_> = pyramid()
        .into_iter()
        .enumerate()
        .map(|(k, (u, p))| (u, Value::Number(if k % 2 == 0 { a } else { b }), p))
        .collect();
    let h: Vector3<f64> = pyramid()
        .iter()
        .enumerate()
        .map(|(k, (u, _))| u.vector() * I_W * if k % 2 == 0 { a } else { b })
        .sum();
    assert!(h.x.abs() + h.y.abs() < 1e-12 * h.z.abs());
    let g = platform_with(&wheels, [0.4, -0.3, 0.7]).nominal().unwrap();
    let axes: Vec<_> = pyramid().iter().map(|(u, p)| (u.vector(), *p)).collect();
    let (_, _, j) = total_inertia(&axes);
    assert!(j[(0, 1)].abs() + j[(0, 2)].abs() + j[(1, 2)].abs() < 1e-12 * j.norm());
    let w_g = h.norm() / (j[(0, 0)] * j[(1, 1)]).sqrt();
    let got = top_frequency(&g);
    assert!(((got - w_g) / w_g).abs() < 1e-9, "{got} vs {w_g}");
    // Every other pole is at the origin (the wheels' redundant rate states).
    let others = g
        .poles()
        .unwrap()
        .iter()
        .filter(|p| p.norm() < 0.5 * w_g)
        .count();
    assert_eq!(others, 6);
}

fn spin_parameter() -> Parameter {
    Parameter::new("Omega", 200.0, Range::Interval(-100.0, 500.0)).unwrap()
}

/// `-D_P` of the wheel as a rigid body: `tau_WP^T diag(m_w I3, J_W) tau_WP`.
fn wheel_rigid(u: &Vector3<f64>, wp: &Vector3<f64>) -> Matrix6<f64> {
    -rigid_model(M_W, &wheel_inertia(u), wp)
}

#[test]
fn wheel_alone_occurrences_and_gains() {
    let u = UnitAxis::from_azimuth_elevation(0.7, -0.4).unwrap();
    let (c, p) = ([0.2, -0.1, 0.3], [0.5, 0.4, -0.2]);
    let om = spin_parameter();
    let mass = Parameter::new("mw", M_W, Range::Percent(10.0)).unwrap();
    let iw = Parameter::new("Iw", I_W, Range::Percent(10.0)).unwrap();
    let ir = Parameter::new("Ir", I_R, Range::Percent(10.0)).unwrap();
    let data = WheelData {
        axis: u,
        mass: Value::from(&mass),
        axial_inertia: Value::from(&iw),
        radial_inertia: Value::from(&ir),
        spin: Value::from(&om),
        center: vec3(c[0], c[1], c[2]),
        point: vec3(p[0], p[1], p[2]),
    };
    let w = wheel("rw", &data).unwrap();
    assert_eq!(w.nx(), 2);
    assert_eq!(count(&w, "Omega"), 2);
    assert_eq!(count(&w, "mw"), 3);
    assert_eq!(count(&w, "Ir"), 2);
    assert!(count(&w, "Iw") <= 3, "{:?}", w.occurrences());
    assert_eq!(w.inputs()[0], "rw.P.Xdd(1)");
    assert_eq!(w.outputs()[5], "rw.P.W(6)");
    let wp = Vector3::from(p) - Vector3::from(c);
    let rigid = dense(&wheel_rigid(&u.vector(), &wp));
    // Omega = 0: the plain rigid wheel, at every frequency.
    let still = w.eval(&[("Omega", 0.0)]).unwrap();
    assert_eq!(still.minreal(None).unwrap().system.nx(), 0);
    for r in still.freqresp(&[0.1, 10.0]).unwrap().response {
        assert!(rel_err_c(&r, &to_complex(&rigid)) < 1e-12);
    }
    // Spinning: G(jw) = -D_P + [[0, 0], [0, [h]x / (jw)]]; high-frequency gain -D_P.
    let spin = 350.0;
    let g = w.eval(&[("Omega", spin)]).unwrap();
    assert!(rel_err(g.d(), &rigid) < 1e-12);
    let hx = skew(&(u.vector() * I_W * spin));
    for wf in [0.5, 3.0, 80.0] {
        let mut want = to_complex(&rigid);
        for i in 0..3 {
            for k in 0..3 {
                want[(3 + i, 3 + k)] += Complex64::new(0.0, -hx[(i, k)] / wf);
            }
        }
        let got = &g.freqresp(&[wf]).unwrap().response[0];
        let err = rel_err_c(got, &want);
        assert!(err < 1e-12, "w = {wf}: {err:e}");
    }
    // At random data the LFT is the numeric block.
    let numeric = wheel(
        "rw",
        &WheelData {
            mass: (M_W * 1.05).into(),
            axial_inertia: (I_W * 0.93).into(),
            radial_inertia: (I_R * 1.08).into(),
            spin: (-60.0).into(),
            ..data.clone()
        },
    )
    .unwrap()
    .nominal()
    .unwrap();
    let at = w
        .eval(&[
            ("mw", M_W * 1.05),
            ("Iw", I_W * 0.93),
            ("Ir", I_R * 1.08),
            ("Omega", -60.0),
        ])
        .unwrap();
    let wf = [0.2, 5.0];
    let (x, y) = (at.freqresp(&wf).unwrap(), numeric.freqresp(&wf).unwrap());
    for (a, b) in x.response.iter().zip(&y.response) {
        assert!(rel_err_c(a, b) < 1e-12);
    }
}

#[test]
fn wheel_data_is_checked() {
    let u = axis([1.0, 0.0, 0.0]);
    let mut d = wheel_data(u, 10.0.into(), [0.0; 3]);
    d.axial_inertia = (3.0 * I_R).into(); // I_w > 2 I_r: no such body
    let e = wheel("rw", &d).unwrap_err().to_string();
    assert!(e.contains("`rw`") && e.contains("triangle"), "{e}");
    let mut d = wheel_data(u, 10.0.into(), [0.0; 3]);
    d.mass = (-1.0).into();
    let e = wheel("rw", &d).unwrap_err().to_string();
    assert!(e.contains("wheel mass must not be negative"), "{e}");
    // A momentum device: no mass, no radial inertia (counted in the parent).
    let mut d = wheel_data(u, 10.0.into(), [0.0; 3]);
    d.mass = 0.0.into();
    d.radial_inertia = 0.0.into();
    assert!(wheel("rw", &d).is_ok());
    d.axial_inertia = 0.0.into();
    let e = wheel("rw", &d).unwrap_err().to_string();
    assert!(e.contains("axial inertia must be positive"), "{e}");
    let d = wheel_data(u, f64::INFINITY.into(), [0.0; 3]);
    assert!(wheel("rw", &d).unwrap_err().to_string().contains("spin"));
}

// ---------------------------------------------------------------- slosh

const M_S: f64 = 30.0;
const W_S: f64 = 1.7;
const XI_S: f64 = 0.02;

fn slosh_direction() -> UnitAxis {
    UnitAxis::from_azimuth_elevation(0.4, 0.9).unwrap()
}

fn slosh_block() -> Lft {
    slosh(
        "tank",
        &SloshData {
            direction: slosh_direction(),
            mass: M_S.into(),
            frequency: W_S.into(),
            damping: XI_S.into(),
        },
    )
    .unwrap()
}

#[test]
fn slosh_static_gain_is_the_full_mass() {
    let g = slosh_block();
    assert_eq!(g.inputs()[0], "tank.P.Xdd(1)");
    assert_eq!(g.outputs()[6], "tank.d");
    let n = g.nominal().unwrap();
    assert_eq!((n.nx(), n.nu(), n.ny()), (2, 6, 7));
    let g0 = n.dcgain().unwrap().matrix().unwrap();
    let mut want = DMatrix::zeros(7, 6);
    want.view_mut((0, 0), (3, 3))
        .copy_from(&(-M_S * DMatrix::identity(3, 3)));
    // Quasi-static offset: omega_s^2 d = -v^T a_P.
    let v = slosh_direction().vector();
    for k in 0..3 {
        want[(6, k)] = -v[k] / (W_S * W_S);
    }
    let err = (&g0 - &want).abs().max() / M_S;
    assert!(err < 1e-12, "static gain {err:e}\n{g0}");
}

#[test]
fn slosh_far_above_its_frequency_keeps_the_cross_axis_mass() {
    let n = slosh_block().nominal().unwrap();
    let v = dense(&slosh_direction().vector());
    let cross = (&v * v.transpose() - DMatrix::identity(3, 3)) * M_S;
    let r = n.freqresp(&[1e4 * W_S]).unwrap();
    let force = r.response[0].view((0, 0), (3, 3)).map(|z| z.re);
    let err = rel_err(&force, &cross);
    assert!(err < 1e-6, "high-frequency mass {err:e}");
    // The torque rows and the angular columns stay zero.
    assert!(r.response[0]
        .view((3, 0), (3, 6))
        .iter()
        .all(|z| z.norm() == 0.0));
    assert!(r.response[0]
        .view((0, 3), (7, 3))
        .iter()
        .all(|z| z.norm() == 0.0));
}

#[test]
fn slosh_poles_and_parameters() {
    let n = slosh_block().nominal().unwrap();
    let (re, im) = (-XI_S * W_S, W_S * (1.0 - XI_S * XI_S).sqrt());
    let want = [Complex64::new(re, im), Complex64::new(re, -im)];
    let err = match_distance(&n.poles().unwrap(), &want);
    assert!(err < 1e-12, "slosh poles {err:e}");
    let m = Parameter::new("ms", M_S, Range::Percent(20.0)).unwrap();
    let w = Parameter::new("ws", W_S, Range::PlusMinus(0.3)).unwrap();
    let xi = Parameter::new("xis", XI_S, Range::Interval(0.0, 0.05)).unwrap();
    let g = slosh(
        "tank",
        &SloshData {
            direction: slosh_direction(),
            mass: Value::from(&m),
            frequency: Value::from(&w),
            damping: Value::from(&xi),
        },
    )
    .unwrap();
    assert_eq!(
        (count(&g, "ms"), count(&g, "ws"), count(&g, "xis")),
        (3, 2, 1)
    );
    let (mv, wv, xv) = (26.0, 1.9, 0.04);
    let at = g.eval(&[("ms", mv), ("ws", wv), ("xis", xv)]).unwrap();
    let numeric = slosh(
        "tank",
        &SloshData {
            direction: slosh_direction(),
            mass: mv.into(),
            frequency: wv.into(),
            damping: xv.into(),
        },
    )
    .unwrap()
    .nominal()
    .unwrap();
    for (a, b) in [
        (at.a(), numeric.a()),
        (at.b(), numeric.b()),
        (at.c(), numeric.c()),
        (at.d(), numeric.d()),
    ] {
        assert!(rel_err(a, b) < 1e-12);
    }
    // And the numbers are those of the equations.
    let v = slosh_direction().vector();
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -wv * wv, -2.0 * xv * wv]);
    assert!(rel_err(at.a(), &a) < 1e-14);
    for k in 0..3 {
        assert!((at.c()[(k, 0)] - mv * v[k] * wv * wv).abs() < 1e-12);
        assert!((at.c()[(k, 1)] - mv * v[k] * 2.0 * xv * wv).abs() < 1e-12);
        assert!((at.b()[(1, k)] + v[k]).abs() < 1e-15);
    }
    let bad = SloshData {
        direction: slosh_direction(),
        mass: M_S.into(),
        frequency: W_S.into(),
        damping: 1.0.into(),
    };
    let e = slosh("tank", &bad).unwrap_err().to_string();
    assert!(e.contains("`tank`") && e.contains("damping"), "{e}");
}
