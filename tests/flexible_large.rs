//! Flexible bodies with hundreds of modes and ten child ports (BLOCKS.md
//! section 3, N-port body), from the seeded generator of
//! `common/random_flexible.rs`.
//!
//! Independent facts: at `s = 0` every mode follows statically, so the
//! body's static gain is that of the rigid body with its parent port
//! inverted, `Xdd_Ci = tau_{Ci P} Xdd_P`, `W_{b/.,P} = -D_P Xdd_P + sum_i
//! tau_{Ci P}^T W_i`, written here from the definitions of `tau` and `D_P`
//! (`kinematics::rigid_model`); the poles are those of the damped
//! oscillators, `-xi_j omega_j +- j omega_j sqrt(1 - xi_j^2)`.

mod common;

use common::random_flexible::random_body;
use nalgebra::{DMatrix, Matrix3};
use num_complex::Complex64;
use sdt::blocks::flexible::flexible_body;
use sdt::kinematics::rigid_model;
use sdt::lft::{Parameter, Range, Value};

const MODES: usize = 300;
const PORTS: usize = 10;

fn skew(x: &nalgebra::Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x[2], x[1], x[2], 0.0, -x[0], -x[1], x[0], 0.0)
}

/// `tau_AB = [[I, [AB]x], [0, I]]`.
fn tau(ab: &nalgebra::Vector3<f64>) -> DMatrix<f64> {
    let mut t = DMatrix::identity(6, 6);
    t.view_mut((0, 3), (3, 3)).copy_from(&skew(ab));
    t
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).norm() / b.norm()
}

#[test]
fn a_300_mode_10_port_body_is_the_rigid_body_at_zero_frequency_and_has_the_modes_as_poles() {
    let body = random_body(MODES, PORTS, 300);
    let lft = flexible_body("flex", &body.data).unwrap();
    assert_eq!((lft.nx(), lft.nu(), lft.ny()), (2 * MODES, 66, 66));
    assert!(lft.blocks().is_empty());
    let sys = lft.nominal().unwrap();
    // Static gain D - C A^-1 B.
    let x = sys.a().clone().lu().solve(sys.b()).unwrap();
    let gain = sys.d() - sys.c() * x;
    let d_p = rigid_model(body.mass, &body.inertia, &(body.parent - body.com));
    let mut rigid = DMatrix::zeros(66, 66);
    for (i, c) in body.children.iter().enumerate() {
        let t = tau(&(body.parent - c));
        rigid.view_mut((6 * i, 60), (6, 6)).copy_from(&t);
        rigid
            .view_mut((60, 6 * i), (6, 6))
            .copy_from(&t.transpose());
    }
    rigid
        .view_mut((60, 60), (6, 6))
        .copy_from(&DMatrix::from_fn(6, 6, |i, j| -d_p[(i, j)]));
    let e = rel(&gain, &rigid);
    assert!(e < 1e-9, "static gain vs the rigid body: {e:e}");
    // Poles. A couples the states of a mode only with each other (checked
    // entry by entry), so a permutation makes it block diagonal and its
    // eigenvalues are those of the 2x2 blocks: the roots of
    // s^2 - tr s + det, compared with the damped modes.
    let a = sys.a();
    let n = MODES;
    for i in 0..2 * n {
        for k in 0..2 * n {
            if i % n != k % n {
                assert_eq!(a[(i, k)], 0.0, "A[{i}][{k}] couples two modes");
            }
        }
    }
    let worst = (0..n)
        .map(|j| {
            let (a11, a12, a21, a22) = (a[(j, j)], a[(j, n + j)], a[(n + j, j)], a[(n + j, n + j)]);
            let (tr, det) = (a11 + a22, a11 * a22 - a12 * a21);
            let disc = Complex64::new(tr * tr - 4.0 * det, 0.0).sqrt();
            let p = (Complex64::new(tr, 0.0) + disc) / 2.0;
            let p = if p.im >= 0.0 { p } else { p.conj() };
            let (w, xi) = (body.omega[j], body.xi[j]);
            let want = Complex64::new(-xi * w, w * (1.0 - xi * xi).sqrt());
            (p - want).norm() / w
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "poles vs the modes: {worst:e}");
}

/// Every frequency of a 100-mode body a parameter (plus or minus 5 %): two occurrences each,
/// and the model at random frequencies inside the range is the numeric
/// block built with those frequencies (1e-12 relative, each matrix).
#[test]
fn a_300_mode_body_with_parametric_frequencies_has_two_occurrences_each_and_evaluates_exactly() {
    const MODES: usize = 100;
    let body = random_body(MODES, PORTS, 301);
    let mut data = body.data.clone();
    let mut values = Vec::new();
    let mut at = body.data.clone();
    for (j, mode) in data.modes.iter_mut().enumerate() {
        let name = format!("w{}", j + 1);
        let p = Parameter::new(&name, body.omega[j], Range::Percent(5.0)).unwrap();
        mode.omega = Value::from(&p);
        // A point inside the range, away from the nominal.
        let v = body.omega[j] * (1.0 + 0.04 * ((j * 7 % 11) as f64 / 5.0 - 1.0));
        at.modes[j].omega = Value::Number(v);
        values.push((name, v));
    }
    let lft = flexible_body("flex", &data).unwrap();
    assert_eq!(lft.blocks().len(), MODES);
    assert!(lft.occurrences().iter().all(|(_, r)| *r == 2));
    let pairs: Vec<(&str, f64)> = values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let got = lft.eval(&pairs).unwrap();
    let want = flexible_body("flex", &at).unwrap().nominal().unwrap();
    for (g, w, what) in [
        (got.a(), want.a(), "A"),
        (got.b(), want.b(), "B"),
        (got.c(), want.c(), "C"),
        (got.d(), want.d(), "D"),
    ] {
        let e = rel(g, w);
        assert!(e < 1e-12, "{what}: {e:e}");
    }
}

/// The Delta reduction keeps both occurrences of the frequency of a mode at
/// 450 rad/s in a body whose matrix is dominated by omega^2 = 2e5 (the
/// coupling of its second occurrence is 1e-10 of the whole matrix, but
/// not of the parameter's own entries), and the reduced model is the
/// numeric block at a point off nominal (1e-12 relative).
#[test]
fn the_reduction_keeps_the_occurrences_of_high_parametric_modes() {
    let body = random_body(MODES, PORTS, 302);
    let mut data = body.data.clone();
    let mut at = body.data.clone();
    let mut values = Vec::new();
    for j in (0..5).chain(MODES - 5..MODES) {
        let name = format!("w{}", j + 1);
        let p = Parameter::new(&name, body.omega[j], Range::Percent(5.0)).unwrap();
        data.modes[j].omega = Value::from(&p);
        let v = body.omega[j] * 1.03;
        at.modes[j].omega = Value::Number(v);
        values.push((name, v));
    }
    let lft = flexible_body("flex", &data).unwrap();
    let reduced = lft.reduce(None).unwrap();
    assert!(
        reduced.blocks.iter().all(|b| (b.before, b.after) == (2, 2)),
        "{:?}",
        reduced.blocks
    );
    let pairs: Vec<(&str, f64)> = values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let got = reduced.model.eval(&pairs).unwrap();
    let want = flexible_body("flex", &at).unwrap().nominal().unwrap();
    let e = rel(got.a(), want.a());
    assert!(e < 1e-12, "A: {e:e}");
}
