//! One-port and N-port flexible bodies (BLOCKS.md section 3).
//!
//! Independent facts used: the rigid model `D_P` from `kinematics::rigid_model`
//! (and, for the N-port body, from the rigid-body modes of a finite-element
//! model); the closed-form state-space matrices of the block equations; the
//! poles of damped oscillators; and the generalised eigenvalues of a small
//! planar frame (bar + Euler-Bernoulli beam elements, consistent mass)
//! computed here, free-free, clamped at one end, and clamped or pinned at
//! both ends.

use nalgebra::{DMatrix, Matrix3, Matrix6, SymmetricEigen, Vector3};
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use sdt::blocks::flexible::{
    flexible_body, inverted_channels, inverted_port, FlexibleBodyData, Mode,
};
use sdt::blocks::{diag3, vec3, Mat3};
use sdt::kinematics::rigid_model;
use sdt::lft::{Lft, Parameter, Range, Value};
use sdt::{Error, StateSpace};

// ------------------------------------------------------------ helpers

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).norm() / b.norm().max(f64::MIN_POSITIVE)
}

fn dense6(m: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |i, j| m[(i, j)])
}

fn skew(x: [f64; 3]) -> Matrix3<f64> {
    Matrix3::new(0.0, -x[2], x[1], x[2], 0.0, -x[0], -x[1], x[0], 0.0)
}

/// `tau_AB = [[I, [AB]x], [0, I]]`, written here from its definition.
fn tau(ab: [f64; 3]) -> DMatrix<f64> {
    let mut t = DMatrix::identity(6, 6);
    t.view_mut((0, 3), (3, 3)).copy_from(&skew(ab));
    t
}

fn nums(v: &[f64]) -> [Value; 6] {
    [0, 1, 2, 3, 4, 5].map(|k| Value::Number(v[k]))
}

fn occurrences(l: &Lft, name: &str) -> usize {
    l.occurrences()
        .into_iter()
        .find(|(n, _)| n == name)
        .map_or(0, |(_, r)| r)
}

/// Non-zero poles with a positive imaginary part, sorted by it, and the poles at the origin.
fn split_poles(sys: &StateSpace) -> (Vec<Complex64>, Vec<Complex64>) {
    let poles = sys.poles().unwrap();
    let scale = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
    // Double poles at the origin (Jordan blocks) split by about sqrt(eps) |A|^(1/2).
    let (rest, nonzero): (Vec<_>, Vec<_>) =
        poles.into_iter().partition(|p| p.norm() < 1e-5 * scale);
    let mut up: Vec<_> = nonzero.into_iter().filter(|p| p.im > 0.0).collect();
    up.sort_by(|a, b| a.im.total_cmp(&b.im));
    (up, rest)
}

/// Largest relative error between undamped poles `j w` and the expected `w` (sorted).
fn undamped_error(up: &[Complex64], w: &[f64]) -> f64 {
    assert_eq!(up.len(), w.len(), "poles {up:?}, expected j {w:?}");
    up.iter()
        .zip(w)
        .map(|(p, &wk)| (p - Complex64::new(0.0, wk)).norm() / wk)
        .fold(0.0, f64::max)
}

// ------------------------------------------------------------ one-port body

const OMEGA: [f64; 3] = [2.0, 7.5, 15.0];
const XI: f64 = 0.02;
const XI_MODE_2: f64 = 0.1;
const L_ROWS: [[f64; 6]; 3] = [
    [0.5, 0.25, 0.0, 0.1, -0.15, 0.05],
    [0.0, 0.6, 0.2, 0.25, 0.0, -0.1],
    [0.15, 0.0, 0.5, 0.0, 0.2, 0.15],
];
const MASS: f64 = 7.0;
const COM: [f64; 3] = [0.3, -0.2, 0.5];
const POINT_P: [f64; 3] = [0.1, 0.4, -0.3];

fn inertia() -> Matrix3<f64> {
    Matrix3::new(2.0, 0.1, -0.05, 0.1, 3.0, 0.2, -0.05, 0.2, 2.5)
}

fn mat3_values(j: &Matrix3<f64>) -> Mat3 {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| Value::Number(j[(r, c)])))
}

fn one_port_data() -> FlexibleBodyData {
    FlexibleBodyData {
        mass: Value::Number(MASS),
        inertia: mat3_values(&inertia()),
        com: vec3(COM[0], COM[1], COM[2]),
        parent: vec3(POINT_P[0], POINT_P[1], POINT_P[2]),
        damping: Value::Number(XI),
        modes: (0..3)
            .map(|j| Mode {
                omega: Value::Number(OMEGA[j]),
                damping: (j == 1).then_some(Value::Number(XI_MODE_2)),
                participation: nums(&L_ROWS[j]),
                shapes: Vec::new(),
            })
            .collect(),
        children: Vec::new(),
    }
}

fn gp() -> Vector3<f64> {
    Vector3::from(POINT_P) - Vector3::from(COM)
}

fn l_matrix() -> DMatrix<f64> {
    DMatrix::from_fn(3, 6, |j, k| L_ROWS[j][k])
}

/// The block equations written out: `A = [[0, I], [-Om^2, -2 Xi Om]]`,
/// `B = [0; -L]`, `C = [L^T Om^2, L^T 2 Xi Om]`, `D = -(D_P - L^T L)`.
fn one_port_closed_form(
    omega: &[f64],
    xi: &[f64],
    l: &DMatrix<f64>,
    d_p: &DMatrix<f64>,
) -> [DMatrix<f64>; 4] {
    let n = omega.len();
    let om2 = DMatrix::from_fn(n, n, |i, j| if i == j { omega[i] * omega[i] } else { 0.0 });
    let c2 = DMatrix::from_fn(
        n,
        n,
        |i, j| {
            if i == j {
                2.0 * xi[i] * omega[i]
            } else {
                0.0
            }
        },
    );
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&(-&om2));
    a.view_mut((n, n), (n, n)).copy_from(&(-&c2));
    let mut b = DMatrix::zeros(2 * n, 6);
    b.view_mut((n, 0), (n, 6)).copy_from(&(-l));
    let mut c = DMatrix::zeros(6, 2 * n);
    c.view_mut((0, 0), (6, n))
        .copy_from(&(l.transpose() * &om2));
    c.view_mut((0, n), (6, n)).copy_from(&(l.transpose() * &c2));
    let d = -(d_p - l.transpose() * l);
    [a, b, c, d]
}

fn assert_realisation(sys: &StateSpace, want: &[DMatrix<f64>; 4], tol: f64) -> f64 {
    let got = [sys.a(), sys.b(), sys.c(), sys.d()];
    let mut worst = 0.0f64;
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let e = rel(g, w);
        assert!(
            e < tol,
            "matrix {} error {e:e}\ngot {g}want {w}",
            ["A", "B", "C", "D"][k]
        );
        worst = worst.max(e);
    }
    worst
}

#[test]
fn one_port_static_gain_is_the_rigid_mass() {
    let body = flexible_body("arm", &one_port_data()).unwrap();
    assert_eq!((body.nx(), body.nu(), body.ny()), (6, 6, 6));
    assert_eq!(body.inputs()[0], "arm.P.Xdd(1)");
    assert_eq!(body.outputs()[5], "arm.P.W(6)");
    let g0 = body.nominal().unwrap().dcgain().unwrap().matrix().unwrap();
    let d_p = dense6(&rigid_model(MASS, &inertia(), &gp()));
    let err = rel(&g0, &(-&d_p));
    assert!(err < 1e-10, "static gain error {err:e}");
    println!("one-port static gain error {err:e}");
}

#[test]
fn one_port_high_frequency_gain_is_the_residual_mass() {
    let sys = flexible_body("arm", &one_port_data())
        .unwrap()
        .nominal()
        .unwrap();
    let d_p = dense6(&rigid_model(MASS, &inertia(), &gp()));
    let l = l_matrix();
    let residual = &d_p - l.transpose() * &l;
    let err_d = rel(sys.d(), &(-&residual));
    assert!(err_d < 1e-12, "D error {err_d:e}");
    // At w = 1e6 x 15 rad/s the modal terms fall off as 2 xi omega / w (about
    // 1e-8 of the residual mass here) and (omega / w)^2.
    let w = 1e6 * OMEGA[2];
    let g = &sys.freqresp(&[w]).unwrap().response[0];
    let err_f = (0..6)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| (g[(i, j)] - Complex64::new(-residual[(i, j)], 0.0)).norm())
        .fold(0.0, f64::max)
        / residual.norm();
    assert!(err_f < 1e-6, "high-frequency response error {err_f:e}");
    let min_eig = SymmetricEigen::new(residual).eigenvalues.min();
    assert!(min_eig > 0.0, "residual mass of the test body: {min_eig}");
    println!("one-port D error {err_d:e}, response at 1.5e7 rad/s error {err_f:e}");
}

#[test]
fn one_port_poles_are_the_damped_modes() {
    let sys = flexible_body("arm", &one_port_data())
        .unwrap()
        .nominal()
        .unwrap();
    let xi = [XI, XI_MODE_2, XI];
    let mut poles = sys.poles().unwrap();
    let mut want: Vec<Complex64> = OMEGA
        .iter()
        .zip(xi)
        .flat_map(|(&w, z)| {
            let im = w * (1.0 - z * z).sqrt();
            [Complex64::new(-z * w, im), Complex64::new(-z * w, -im)]
        })
        .collect();
    let key = |p: &Complex64| (p.norm(), p.im);
    poles.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    want.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    let err = poles
        .iter()
        .zip(&want)
        .map(|(p, q)| (p - q).norm() / q.norm())
        .fold(0.0, f64::max);
    assert!(
        err < 1e-10,
        "poles {poles:?}, want {want:?} (error {err:e})"
    );
    // The second mode has the per-mode ratio: zeta = -re / |s|.
    assert!((-poles[2].re / poles[2].norm() - XI_MODE_2).abs() < 1e-12);
    println!("one-port poles error {err:e}");
}

#[test]
fn stiff_modes_are_built_exactly() {
    // The test body with its modes moved up to 1e3 .. 1e4 rad/s (a beam's
    // traction mode, a NASTRAN run's top modes): the integrator loop of the
    // block is unit block-triangular whatever the frequencies, so the block
    // is built, with the static gain of the rigid body and the damped poles.
    // (Closing it as a general loop judged it by a condition number of
    // about omega^4, 6e15 at 8819 rad/s, and refused it.)
    let omegas = [1.0e3, 4.139e3, 8.819e3];
    let mut data = one_port_data();
    for (m, w) in data.modes.iter_mut().zip(omegas) {
        m.omega = Value::Number(w);
    }
    let sys = flexible_body("rod", &data).unwrap().nominal().unwrap();
    let g0 = sys.dcgain().unwrap().matrix().unwrap();
    let d_p = dense6(&rigid_model(MASS, &inertia(), &gp()));
    let err = rel(&g0, &(-&d_p));
    assert!(err < 1e-10, "static gain error {err:e}");
    let xi = [XI, XI_MODE_2, XI];
    let mut poles = sys.poles().unwrap();
    poles.retain(|p| p.im > 0.0);
    poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    for ((p, w), z) in poles.iter().zip(omegas).zip(xi) {
        let want = Complex64::new(-z * w, w * (1.0 - z * z).sqrt());
        assert!((p - want).norm() < 1e-10 * w, "{p} vs {want}");
    }
}

#[test]
fn residual_mass_that_is_not_psd_is_refused_with_its_smallest_eigenvalue() {
    // D_P = I6 (unit mass and inertia at P = G); l = [2, 0, ...]: the
    // residual mass is diag(1 - 4, 1, 1, 1, 1, 1), smallest eigenvalue -3.
    let data = FlexibleBodyData {
        mass: Value::Number(1.0),
        inertia: diag3(1.0, 1.0, 1.0),
        com: vec3(0.0, 0.0, 0.0),
        parent: vec3(0.0, 0.0, 0.0),
        damping: Value::Number(0.01),
        modes: vec![Mode {
            omega: Value::Number(3.0),
            damping: None,
            participation: nums(&[2.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            shapes: Vec::new(),
        }],
        children: Vec::new(),
    };
    let err = flexible_body("panel", &data).unwrap_err();
    let Error::Block { block, reason } = &err else {
        panic!("not a block error: {err}")
    };
    assert_eq!(block, "panel");
    assert!(reason.contains("not positive semi-definite"), "{reason}");
    let number: f64 = reason
        .split("smallest eigenvalue ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no eigenvalue in: {reason}"));
    assert!((number + 3.0).abs() < 1e-9, "{reason}");
}

#[test]
fn inadmissible_data_is_refused() {
    let mut bad = one_port_data();
    bad.modes[0].omega = Value::Number(0.0);
    assert!(flexible_body("arm", &bad)
        .unwrap_err()
        .to_string()
        .contains("mode 1"));
    let mut bad = one_port_data();
    bad.modes[2].damping = Some(Value::Number(1.0));
    assert!(flexible_body("arm", &bad).is_err());
    let mut bad = one_port_data();
    bad.mass = Value::Number(-1.0);
    assert!(flexible_body("arm", &bad).is_err());
    let mut bad = one_port_data();
    bad.inertia = diag3(1.0, 1.0, 3.0);
    assert!(flexible_body("arm", &bad).is_err());
    let mut bad = one_port_data();
    bad.modes[1].participation[3] = Value::Number(f64::NAN);
    assert!(flexible_body("arm", &bad).is_err());
    let mut bad = one_port_data();
    bad.modes[0].shapes = vec![nums(&[0.0; 6])];
    assert!(flexible_body("arm", &bad).is_err());
}

/// The one-port body with parameters `w1..w3`, `m`, `jxx`, `xi`, `gy`.
fn parametric_one_port() -> (FlexibleBodyData, Vec<Parameter>) {
    let p =
        |name: &str, nom: f64, pct: f64| Parameter::new(name, nom, Range::Percent(pct)).unwrap();
    let params = vec![
        p("w1", OMEGA[0], 10.0),
        p("w2", OMEGA[1], 10.0),
        p("w3", OMEGA[2], 10.0),
        p("m", MASS, 10.0),
        p("jxx", inertia()[(0, 0)], 5.0),
        p("xi", XI, 50.0),
        p("gy", COM[1], 20.0),
    ];
    let mut data = one_port_data();
    for (mode, p) in data.modes.iter_mut().zip(&params) {
        mode.omega = Value::from(p);
    }
    data.mass = Value::from(&params[3]);
    data.inertia[0][0] = Value::from(&params[4]);
    data.damping = Value::from(&params[5]);
    data.com[1] = Value::from(&params[6]);
    (data, params)
}

#[test]
fn one_port_occurrences() {
    let (data, _) = parametric_one_port();
    let body = flexible_body("arm", &data).unwrap();
    for w in ["w1", "w2", "w3"] {
        assert_eq!(occurrences(&body, w), 2, "{w}: {:?}", body.occurrences());
    }
    assert!(occurrences(&body, "m") <= 3, "{:?}", body.occurrences());
    assert_eq!(occurrences(&body, "m"), 3);
    assert_eq!(occurrences(&body, "jxx"), 1);
    // The common ratio enters once per mode that uses it (modes 1 and 3).
    assert_eq!(occurrences(&body, "xi"), 2);
    println!("one-port occurrences: {:?}", body.occurrences());
}

#[test]
fn one_port_lft_at_random_values_is_the_numeric_block() {
    let (data, params) = parametric_one_port();
    let body = flexible_body("arm", &data).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut worst = 0.0f64;
    for _ in 0..5 {
        let values: Vec<(String, f64)> = params
            .iter()
            .map(|p| (p.name().to_string(), rng.gen_range(p.lo()..p.hi())))
            .collect();
        let v = |name: &str| values.iter().find(|(n, _)| n == name).unwrap().1;
        let refs: Vec<(&str, f64)> = values.iter().map(|(n, x)| (n.as_str(), *x)).collect();
        let at = body.eval(&refs).unwrap();
        // The same block built from numbers.
        let mut numeric = one_port_data();
        for (j, w) in ["w1", "w2", "w3"].iter().enumerate() {
            numeric.modes[j].omega = Value::Number(v(w));
        }
        numeric.mass = Value::Number(v("m"));
        numeric.inertia[0][0] = Value::Number(v("jxx"));
        numeric.damping = Value::Number(v("xi"));
        numeric.com[1] = Value::Number(v("gy"));
        let num = flexible_body("arm", &numeric).unwrap().nominal().unwrap();
        let want = [num.a(), num.b(), num.c(), num.d()].map(|m| m.clone());
        worst = worst.max(assert_realisation(&at, &want, 1e-12));
        // And the equations written out.
        let mut j = inertia();
        j[(0, 0)] = v("jxx");
        let gp = Vector3::from(POINT_P) - Vector3::new(COM[0], v("gy"), COM[2]);
        let d_p = dense6(&rigid_model(v("m"), &j, &gp));
        let omega = [v("w1"), v("w2"), v("w3")];
        let xi = [v("xi"), XI_MODE_2, v("xi")];
        let closed = one_port_closed_form(&omega, &xi, &l_matrix(), &d_p);
        worst = worst.max(assert_realisation(&at, &closed, 1e-12));
    }
    println!("LFT vs numeric block, worst relative error {worst:e}");
}

#[test]
fn sdt_example_panel() {
    // MODEL_FORMAT.md, bodies.sa1.
    let rows = [
        [0.0, 0.0, 2.5, 4.0, 0.0, 0.0],
        [1.2, 0.0, 0.0, 0.0, 0.0, -1.9],
        [0.0, 0.0, 1.1, 0.7, 0.0, 0.0],
    ];
    let data = FlexibleBodyData {
        mass: Value::Number(18.0),
        inertia: diag3(6.0, 1.0, 6.0),
        com: vec3(0.0, 1.75, 0.0),
        parent: vec3(0.0, 0.0, 0.0),
        damping: Value::Number(0.003),
        modes: [5.6, 19.3, 35.4]
            .iter()
            .zip(rows)
            .map(|(&w, l)| Mode {
                omega: Value::Number(w),
                damping: None,
                participation: nums(&l),
                shapes: Vec::new(),
            })
            .collect(),
        children: Vec::new(),
    };
    let sys = flexible_body("sa1", &data).unwrap().nominal().unwrap();
    let residual = -sys.d();
    let min_eig = SymmetricEigen::new(residual).eigenvalues.min();
    assert!(
        min_eig >= 0.0,
        "residual mass smallest eigenvalue {min_eig}"
    );
    let d_p = dense6(&rigid_model(
        18.0,
        &Matrix3::from_diagonal(&Vector3::new(6.0, 1.0, 6.0)),
        &Vector3::new(0.0, -1.75, 0.0),
    ));
    let g0 = sys.dcgain().unwrap().matrix().unwrap();
    let err = rel(&g0, &(-&d_p));
    assert!(err < 1e-10, "static gain error {err:e}");
    println!("sa1: residual mass smallest eigenvalue {min_eig}, static gain error {err:e}");
}

// ------------------------------------------------------------ N-port body

/// A planar frame along `x`: 2 elements of length `LE`, nodes 0 (`P`, x = 0),
/// 1 (`M`, x = LE), 2 (`C`, x = 2 LE), DOFs `(u, v, theta_z)` per node.
const EA: f64 = 40.0;
const EI: f64 = 2.0;
const RHO_A: f64 = 1.5;
const LE: f64 = 0.8;

struct Frame {
    k: DMatrix<f64>,
    m: DMatrix<f64>,
}

fn frame() -> Frame {
    let mut k = DMatrix::zeros(9, 9);
    let mut m = DMatrix::zeros(9, 9);
    let l = LE;
    let ka = EA / l * DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]);
    let ma = RHO_A * l / 6.0 * DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
    #[rustfmt::skip]
    let kb = EI / l.powi(3) * DMatrix::from_row_slice(4, 4, &[
        12.0, 6.0 * l, -12.0, 6.0 * l,
        6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l,
        -12.0, -6.0 * l, 12.0, -6.0 * l,
        6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l,
    ]);
    #[rustfmt::skip]
    let mb = RHO_A * l / 420.0 * DMatrix::from_row_slice(4, 4, &[
        156.0, 22.0 * l, 54.0, -13.0 * l,
        22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l,
        54.0, 13.0 * l, 156.0, -22.0 * l,
        -13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l,
    ]);
    for e in 0..2 {
        let (a, b) = (3 * e, 3 * (e + 1));
        let axial = [a, b];
        let bending = [a + 1, a + 2, b + 1, b + 2];
        for (i, &r) in axial.iter().enumerate() {
            for (j, &c) in axial.iter().enumerate() {
                k[(r, c)] += ka[(i, j)];
                m[(r, c)] += ma[(i, j)];
            }
        }
        for (i, &r) in bending.iter().enumerate() {
            for (j, &c) in bending.iter().enumerate() {
                k[(r, c)] += kb[(i, j)];
                m[(r, c)] += mb[(i, j)];
            }
        }
    }
    Frame { k, m }
}

fn sub(m: &DMatrix<f64>, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

/// `K phi = w^2 M phi` on the DOFs `keep`: ascending `w^2` and mass-normalised shapes.
fn modes(f: &Frame, keep: &[usize]) -> (Vec<f64>, DMatrix<f64>) {
    let k = sub(&f.k, keep, keep);
    let m = sub(&f.m, keep, keep);
    let chol = m
        .cholesky()
        .expect("the consistent mass is positive definite");
    let l_inv = chol.l().try_inverse().unwrap();
    let s = &l_inv * k * l_inv.transpose();
    let eig = SymmetricEigen::new(0.5 * (&s + s.transpose()));
    let mut order: Vec<usize> = (0..keep.len()).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let w2 = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let v = DMatrix::from_fn(keep.len(), keep.len(), |r, c| {
        eig.eigenvectors[(r, order[c])]
    });
    (w2, l_inv.transpose() * v)
}

/// Rigid-body modes of the frame for the twist of `P` (x = 0): node at `x`
/// moves by `u = a_x`, `v = a_y + wd_z x`, `theta = wd_z`.
fn rigid_modes() -> DMatrix<f64> {
    let mut r = DMatrix::zeros(9, 6);
    for node in 0..3 {
        let x = LE * node as f64;
        r[(3 * node, 0)] = 1.0;
        r[(3 * node + 1, 1)] = 1.0;
        r[(3 * node + 1, 5)] = x;
        r[(3 * node + 2, 5)] = 1.0;
    }
    r
}

const INTERNAL: [usize; 6] = [3, 4, 5, 6, 7, 8];
const IN_PLANE: [usize; 3] = [0, 1, 5];

/// Clamped-at-P modal data of the frame: `omega`, `L_P = Phi^T M R`
/// (`n x 6`), and the shapes at nodes 1 and 2 (`6 x n` each).
struct ClampedModes {
    omega: Vec<f64>,
    l: DMatrix<f64>,
    phi: [DMatrix<f64>; 2],
}

fn clamped_modes(f: &Frame) -> ClampedModes {
    let (w2, phi) = modes(f, &INTERNAL);
    let m_ir = sub(&f.m, &INTERNAL, &(0..9).collect::<Vec<_>>()) * rigid_modes();
    let l = phi.transpose() * m_ir;
    let shape = |node: usize| {
        let mut s = DMatrix::zeros(6, 6);
        for (d, &row) in IN_PLANE.iter().enumerate() {
            let dof = 3 * (node - 1) + d; // row of the node's DOF among the internal ones
            s.set_row(row, &phi.row(dof));
        }
        s
    };
    ClampedModes {
        omega: w2.iter().map(|x| x.sqrt()).collect(),
        l,
        phi: [shape(1), shape(2)],
    }
}

fn frame_mass() -> f64 {
    RHO_A * 2.0 * LE
}

/// `J_G`: the frame's in-plane inertia `m (2 LE)^2 / 12` about z (and y,
/// a slender beam), a small one about its axis.
fn frame_inertia() -> Matrix3<f64> {
    let jz = frame_mass() * (2.0 * LE).powi(2) / 12.0;
    Matrix3::from_diagonal(&Vector3::new(0.05 * jz, jz, jz))
}

fn frame_rigid_model() -> DMatrix<f64> {
    dense6(&rigid_model(
        frame_mass(),
        &frame_inertia(),
        &Vector3::new(-LE, 0.0, 0.0),
    ))
}

/// The frame as an N-port body with children `M` (node 1) and `C` (node 2),
/// keeping the first `keep` clamped modes, undamped.
fn frame_body(modal: &ClampedModes, keep: usize) -> FlexibleBodyData {
    let col = |m: &DMatrix<f64>, j: usize| nums(m.column(j).as_slice());
    FlexibleBodyData {
        mass: Value::Number(frame_mass()),
        inertia: mat3_values(&frame_inertia()),
        com: vec3(LE, 0.0, 0.0),
        parent: vec3(0.0, 0.0, 0.0),
        damping: Value::Number(0.0),
        modes: (0..keep)
            .map(|j| Mode {
                omega: Value::Number(modal.omega[j]),
                damping: None,
                participation: nums(modal.l.row(j).transpose().as_slice()),
                shapes: vec![col(&modal.phi[0], j), col(&modal.phi[1], j)],
            })
            .collect(),
        children: vec![
            ("M".into(), vec3(LE, 0.0, 0.0)),
            ("C".into(), vec3(2.0 * LE, 0.0, 0.0)),
        ],
    }
}

#[test]
fn frame_rigid_mass_matches_the_body_data() {
    // The consistent mass integrates the rigid motion exactly: R^T M R is
    // the rigid model of a uniform bar, in the plane (x, y, rz).
    let f = frame();
    let r = rigid_modes();
    let fe = r.transpose() * &f.m * &r;
    let d_p = frame_rigid_model();
    let err = rel(
        &sub(&fe, &IN_PLANE, &IN_PLANE),
        &sub(&d_p, &IN_PLANE, &IN_PLANE),
    );
    assert!(err < 1e-13, "in-plane rigid mass error {err:e}");
}

#[test]
fn n_port_feedthrough_and_static_gain() {
    let modal = clamped_modes(&frame());
    let body = flexible_body("beam", &frame_body(&modal, 6)).unwrap();
    assert_eq!((body.nx(), body.nu(), body.ny()), (12, 18, 18));
    assert_eq!(body.inputs()[6], "beam.C.W(1)");
    assert_eq!(body.inputs()[12], "beam.P.Xdd(1)");
    assert_eq!(body.outputs()[0], "beam.M.Xdd(1)");
    assert_eq!(body.outputs()[17], "beam.P.W(6)");
    let sys = body.nominal().unwrap();
    let d_p = frame_rigid_model();
    let taus = [tau([-LE, 0.0, 0.0]), tau([-2.0 * LE, 0.0, 0.0])];
    // Static gain: the modes have no acceleration at s = 0, so the body is
    // rigid: Xdd_Ci = tau_{Ci P} Xdd_P, W_P = sum tau^T W_Ci - D_P Xdd_P.
    let mut want = DMatrix::zeros(18, 18);
    for (i, t) in taus.iter().enumerate() {
        want.view_mut((6 * i, 12), (6, 6)).copy_from(t);
        want.view_mut((12, 6 * i), (6, 6)).copy_from(&t.transpose());
    }
    want.view_mut((12, 12), (6, 6)).copy_from(&(-&d_p));
    let g0 = sys.dcgain().unwrap().matrix().unwrap();
    let err = rel(&g0, &want);
    assert!(err < 1e-10, "static gain error {err:e}");
    // Feed-through written out from the equations.
    let l = &modal.l;
    let mut d = DMatrix::zeros(18, 18);
    for (i, (t, phi_i)) in taus.iter().zip(&modal.phi).enumerate() {
        for (j, phi_j) in modal.phi.iter().enumerate() {
            d.view_mut((6 * i, 6 * j), (6, 6))
                .copy_from(&(phi_i * phi_j.transpose()));
        }
        d.view_mut((6 * i, 12), (6, 6)).copy_from(&(t - phi_i * l));
        d.view_mut((12, 6 * i), (6, 6))
            .copy_from(&(t.transpose() - l.transpose() * phi_i.transpose()));
    }
    d.view_mut((12, 12), (6, 6))
        .copy_from(&(-(&d_p - l.transpose() * l)));
    let err_d = rel(sys.d(), &d);
    assert!(err_d < 1e-12, "feed-through error {err_d:e}");
    println!("N-port static gain error {err:e}, feed-through error {err_d:e}");
}

#[test]
fn inverting_the_parent_port_gives_the_free_free_modes() {
    // Exact only because all 6 modes of the clamped frame are kept: the
    // modal coordinates then span the frame's elastic configurations.
    let f = frame();
    let modal = clamped_modes(&f);
    let body = flexible_body("beam", &frame_body(&modal, 6)).unwrap();
    let free = body.invio(&(12..18).collect::<Vec<_>>()).unwrap();
    let (up, rest) = split_poles(&free.nominal().unwrap());
    let (w2, _) = modes(&f, &(0..9).collect::<Vec<_>>());
    // Three rigid modes (x, y, rz) at zero, which the formulation keeps out of the states.
    assert!(w2[..3].iter().all(|x| x.abs() < 1e-9 * w2[8]), "{w2:?}");
    let w: Vec<f64> = w2[3..].iter().map(|x| x.sqrt()).collect();
    let err = undamped_error(&up, &w);
    assert!(err < 1e-8, "free-free poles {up:?} vs {w:?}: {err:e}");
    assert!(rest.is_empty(), "no pole at the origin: {rest:?}");
    println!("free-free: {w:?}, relative error {err:e}");
}

#[test]
fn clamping_the_child_port_gives_the_clamped_clamped_modes() {
    let f = frame();
    let modal = clamped_modes(&f);
    let body = flexible_body("beam", &frame_body(&modal, 6)).unwrap();
    // Clamp C (child index 1) on its in-plane channels x, y, rz.
    let clamped = inverted_channels("beam", &body, 1, &[0, 1, 5]).unwrap();
    assert_eq!(clamped.inputs()[6], "beam.C.Xdd(1)");
    assert_eq!(clamped.outputs()[11], "beam.C.W(6)");
    let (up, rest) = split_poles(&clamped.nominal().unwrap());
    let (w2, _) = modes(&f, &[3, 4, 5]);
    let w: Vec<f64> = w2.iter().map(|x| x.sqrt()).collect();
    let err = undamped_error(&up, &w);
    assert!(err < 1e-8, "clamped-clamped poles {up:?} vs {w:?}: {err:e}");
    // The three constrained modal directions integrate the prescribed
    // motion of C: six poles at the origin (double integrators).
    assert_eq!(rest.len(), 6);
    let zero = rest.iter().map(|p| p.norm()).fold(0.0, f64::max);
    assert!(zero < 1e-6 * w[2], "poles at the origin: {rest:?}");
    println!("clamped-clamped: {w:?}, relative error {err:e}, |zero poles| <= {zero:e}");
}

#[test]
fn pinning_the_child_port_on_its_translations() {
    let f = frame();
    let modal = clamped_modes(&f);
    let body = flexible_body("beam", &frame_body(&modal, 6)).unwrap();
    let pinned = inverted_channels("beam", &body, 1, &[0, 1]).unwrap();
    let sys = pinned.nominal().unwrap();
    let (up, _) = split_poles(&sys);
    // Clamped at P, u = v = 0 at C, theta free at C.
    let (w2, _) = modes(&f, &[3, 4, 5, 8]);
    let w: Vec<f64> = w2.iter().map(|x| x.sqrt()).collect();
    let err = undamped_error(&up, &w);
    assert!(err < 1e-8, "pinned poles {up:?} vs {w:?}: {err:e}");
    // Sign convention: the new output is the wrench the body applies at C,
    // W_{b/.,C} = -(Phi Phi^T)^-1 Xdd_C on the inverted channels (P fixed, eta = 0).
    let phi = sub(&modal.phi[1], &[0, 1], &(0..6).collect::<Vec<_>>());
    let want = -(&phi * phi.transpose()).try_inverse().unwrap();
    let got = sub(sys.d(), &[6, 7], &[6, 7]);
    let err_d = rel(&got, &want);
    assert!(err_d < 1e-10, "feed-through of the pinned port {err_d:e}");
    println!("pinned: {w:?}, relative error {err:e}, feed-through error {err_d:e}");
}

#[test]
fn clamping_six_channels_with_two_modes_is_refused() {
    let modal = clamped_modes(&frame());
    let body = flexible_body("beam", &frame_body(&modal, 2)).unwrap();
    let err = inverted_port("beam", &body, 1).unwrap_err();
    let Error::Block { block, reason } = &err else {
        panic!("not a block error: {err}")
    };
    assert_eq!(block, "beam");
    assert!(
        reason.contains("child port C")
            && reason.contains("rank 2")
            && reason.contains("at least 6 modes"),
        "{reason}"
    );
    // All six modes still leave z, rx, ry without shapes: 3 translations need 3.
    let full = flexible_body("beam", &frame_body(&modal, 6)).unwrap();
    let reason = inverted_channels("beam", &full, 1, &[0, 1, 2])
        .unwrap_err()
        .to_string();
    assert!(
        reason.contains("rank 2") && reason.contains("at least 3 modes"),
        "{reason}"
    );
    // A subset with independent shapes is accepted with two modes (the
    // first bending mode moves C along y, the first axial mode along x).
    let y_shapes = sub(&modal.phi[1], &[0, 1], &[0, 1]);
    assert!(y_shapes.determinant().abs() > 1e-6, "{y_shapes}");
    assert!(inverted_channels("beam", &body, 1, &[0, 1]).is_ok());
    assert!(inverted_channels("beam", &body, 2, &[0]).is_err());
    assert!(inverted_port("beam", &body, usize::MAX).is_err());
    assert!(inverted_channels("beam", &body, 0, &[0, 0]).is_err());
    assert!(inverted_channels("beam", &body, 0, &[6]).is_err());
    println!("refusal: {err}");
}

#[test]
fn n_port_occurrences() {
    let modal = clamped_modes(&frame());
    let mut data = frame_body(&modal, 6);
    let mut names = Vec::new();
    for (j, mode) in data.modes.iter_mut().enumerate() {
        let w = mode.omega.nominal().unwrap();
        let p = Parameter::new(&format!("w{}", j + 1), w, Range::Percent(5.0)).unwrap();
        mode.omega = Value::from(&p);
        names.push(p.name().to_string());
    }
    let pm = Parameter::new("m", frame_mass(), Range::Percent(5.0)).unwrap();
    data.mass = Value::from(&pm);
    let body = flexible_body("beam", &data).unwrap();
    for name in &names {
        assert_eq!(
            occurrences(&body, name),
            2,
            "{name}: {:?}",
            body.occurrences()
        );
    }
    assert_eq!(occurrences(&body, "m"), 3);
    // The LFT at its nominal is the numeric block.
    let num = flexible_body("beam", &frame_body(&modal, 6))
        .unwrap()
        .nominal()
        .unwrap();
    let at = body.nominal().unwrap();
    let want = [num.a(), num.b(), num.c(), num.d()].map(|m| m.clone());
    let err = assert_realisation(&at, &want, 1e-12);
    println!(
        "N-port occurrences {:?}, nominal error {err:e}",
        body.occurrences()
    );
}
