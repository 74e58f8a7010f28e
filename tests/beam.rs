//! The three-dimensional beam superelement (SUPERELEMENTS.md section 2, and
//! the checks of section 1.6 that apply to it).
//!
//! Independent facts used: the exact `N = 1` planar data and the quartic of
//! the clamped eigenvalues (section 2.7 item 1), the reference toolbox's
//! frequencies and transfer values (items 2 and 3), the Euler-Bernoulli
//! cantilever roots of `cos b cosh b = -1`, the exact traction frequency
//! `sqrt(3 E / rho) / l`, and the rigid model `D_P` written here from the
//! closed-form mass, centre of mass and inertia of a slender bar.

mod common;

use common::{dense_response, rel_err, rel_err_c};
use nalgebra::{DMatrix, Matrix2};
use num_complex::Complex64;
use sdt::blocks::beam::{beam_body_data, BeamData, Elasticity};
use sdt::blocks::flexible::{flexible_body, FlexibleBodyData};
use sdt::blocks::superelement::ModalDamping;
use sdt::lft::Value;
use sdt::StateSpace;

const RHO: f64 = 2700.0;
const H: f64 = 0.01;
const E: f64 = 70e9;

/// The reference beam of section 2.7: aluminium, square section of side
/// 10 mm, length `l`, `N` elements.
fn reference(l: f64, n: usize, xi: f64) -> BeamData {
    BeamData {
        length: l,
        section: H * H,
        density: RHO,
        young: E,
        elasticity: Elasticity::Poisson(0.35),
        iy: H.powi(4) / 12.0,
        iz: H.powi(4) / 12.0,
        torsion_constant: None,
        damping: ModalDamping::Common(Value::Number(xi)),
        elements: n,
        modes: None,
    }
}

fn data(b: &BeamData) -> FlexibleBodyData {
    beam_body_data("boom", b).unwrap()
}

/// The block equations of the flexible N-port body (one child `C`, state
/// `[Om eta; etad]`, scaled so that `A` has entries of order `omega`) written
/// here as `(A, B, C, D)` from the data, with `D_P` of the slender bar:
/// independent of the block's construction.
fn system(d: &FlexibleBodyData) -> StateSpace {
    let n = d.modes.len();
    let (lp, phi) = modal(d);
    let om = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(omegas(d)));
    let xi: Vec<f64> = d
        .modes
        .iter()
        .map(|m| num(m.damping.as_ref().unwrap_or(&d.damping)))
        .collect();
    let two_xi = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(xi)) * 2.0;
    // etadd = acc [Om eta; etad] + Phi^T W_C - L Xdd_P.
    let mut acc = DMatrix::zeros(n, 2 * n);
    acc.view_mut((0, 0), (n, n)).copy_from(&(-&om));
    acc.view_mut((0, n), (n, n)).copy_from(&(-two_xi * &om));
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).copy_from(&om);
    a.view_mut((n, 0), (n, 2 * n)).copy_from(&acc);
    let mut in_etadd = DMatrix::zeros(n, 12);
    in_etadd
        .view_mut((0, 0), (n, 6))
        .copy_from(&phi.transpose());
    in_etadd.view_mut((0, 6), (n, 6)).copy_from(&(-&lp));
    let mut b = DMatrix::zeros(2 * n, 12);
    b.view_mut((n, 0), (n, 12)).copy_from(&in_etadd);
    // Outputs [Xdd_C; W_P] = out_etadd etadd + rigid part.
    let mut out_etadd = DMatrix::zeros(12, n);
    out_etadd.view_mut((0, 0), (6, n)).copy_from(&phi);
    out_etadd
        .view_mut((6, 0), (6, n))
        .copy_from(&(-lp.transpose()));
    let l = num(&d.children[0].1[0]);
    let c = &out_etadd * &acc;
    let dd = rigid_gain(num(&d.mass), l, num(&d.inertia[0][0])) + &out_etadd * &in_etadd;
    StateSpace::new(a, b, c, dd).unwrap()
}

/// The flexible N-port block built from the data.
fn block(d: &FlexibleBodyData) -> StateSpace {
    flexible_body("boom", d).unwrap().nominal().unwrap()
}

fn num(v: &Value) -> f64 {
    v.nominal().unwrap()
}

/// `L` (`n x 6`) and `Phi_C` (`6 x n`) of the data.
fn modal(d: &FlexibleBodyData) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = d.modes.len();
    let l = DMatrix::from_fn(n, 6, |j, k| num(&d.modes[j].participation[k]));
    let phi = DMatrix::from_fn(6, n, |k, j| num(&d.modes[j].shapes[0][k]));
    (l, phi)
}

fn omegas(d: &FlexibleBodyData) -> Vec<f64> {
    d.modes.iter().map(|m| num(&m.omega)).collect()
}

fn tau(ab: [f64; 3]) -> DMatrix<f64> {
    let mut t = DMatrix::identity(6, 6);
    let s = [
        [0.0, -ab[2], ab[1]],
        [ab[2], 0.0, -ab[0]],
        [-ab[1], ab[0], 0.0],
    ];
    for i in 0..3 {
        for j in 0..3 {
            t[(i, 3 + j)] = s[i][j];
        }
    }
    t
}

/// `D_P` of a slender bar of mass `m`, length `l`, polar inertia `jx`
/// (kg m^2) about its axis: `tau_GP^T diag(m I3, jx, m l^2/12, m l^2/12) tau_GP`.
fn bar_rigid_model(m: f64, l: f64, jx: f64) -> DMatrix<f64> {
    let d_g = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        m,
        m,
        m,
        jx,
        m * l * l / 12.0,
        m * l * l / 12.0,
    ]));
    let t = tau([-l / 2.0, 0.0, 0.0]);
    t.transpose() * d_g * t
}

/// `[0, tau_CP; tau_CP^T, -D_P]`, children rows first.
fn rigid_gain(m: f64, l: f64, jx: f64) -> DMatrix<f64> {
    let t = tau([-l, 0.0, 0.0]);
    let mut g = DMatrix::zeros(12, 12);
    g.view_mut((0, 6), (6, 6)).copy_from(&t);
    g.view_mut((6, 0), (6, 6)).copy_from(&t.transpose());
    g.view_mut((6, 6), (6, 6))
        .copy_from(&(-bar_rigid_model(m, l, jx)));
    g
}

fn polar(l: f64) -> f64 {
    RHO * l * 2.0 * H.powi(4) / 12.0
}

fn sub2(m: &DMatrix<f64>, rows: [usize; 2], cols: [usize; 2]) -> Matrix2<f64> {
    Matrix2::from_fn(|i, j| m[(rows[i], cols[j])])
}

fn rel2(a: &Matrix2<f64>, b: &Matrix2<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

// ------------------------------------------------------------ 2.7 item 1

#[test]
fn n1_planar_data_are_exact() {
    for l in [1.0, 2.5] {
        let d = data(&reference(l, 1, 0.0));
        let (lp, phi) = modal(&d);
        let m = RHO * H * H * l;
        let d_p = bar_rigid_model(m, l, polar(l));
        let residual = &d_p - lp.transpose() * &lp;
        let pp = &phi * phi.transpose();
        let t = tau([-l, 0.0, 0.0]);
        let tpl = &t - &phi * &lp;
        // (y, rz): signs as written; (z, ry): the coupling changes sign.
        for (rows, s) in [([1, 5], 1.0), ([2, 4], -1.0)] {
            let want_res =
                m * Matrix2::new(1.0 / 9.0, s * l / 210.0, s * l / 210.0, l * l / 3675.0);
            let want_pp = Matrix2::new(32.0, s * 496.0 / l, s * 496.0 / l, 10208.0 / (l * l)) / m;
            let want_tpl = Matrix2::new(1.0 / 3.0, s * l / 35.0, s * 32.0 / (3.0 * l), 33.0 / 35.0);
            let e1 = rel2(&sub2(&residual, rows, rows), &want_res);
            let e2 = rel2(&sub2(&pp, rows, rows), &want_pp);
            let e3 = rel2(&sub2(&tpl, rows, rows), &want_tpl);
            println!(
                "l = {l}, rows {rows:?}: residual {e1:e}, Phi Phi^T {e2:e}, tau - Phi L {e3:e}"
            );
            assert!(
                e1 < 1e-10 && e2 < 1e-10 && e3 < 1e-10,
                "{e1:e} {e2:e} {e3:e}"
            );
        }
        // lambda = omega^2 rho S l^4 / (E I): roots of the quartic.
        let lambdas = [12.36240143, 490.9694927, 4012.789646, 79296.44989];
        let ei = E * H.powi(4) / 12.0;
        let bending: Vec<f64> = omegas(&d)
            .iter()
            .enumerate()
            .filter(|(j, _)| lp[(*j, 1)] != 0.0)
            .map(|(_, w)| w * w * RHO * H * H * l.powi(4) / ei)
            .collect();
        assert_eq!(bending.len(), 4);
        let quartic = |x: f64| {
            (((7.0 * x - 586688.0) * x + 2520967680.0) * x - 1124660920320.0) * x + 13519341158400.0
        };
        let dq =
            |x: f64| ((28.0 * x - 3.0 * 586688.0) * x + 2.0 * 2520967680.0) * x - 1124660920320.0;
        for (got, want) in bending.iter().zip(lambdas) {
            // Residual of the quartic as a relative error on the root.
            let root_err = (quartic(*got) / dq(*got) / got).abs();
            let printed = (got / want - 1.0).abs();
            println!("lambda {got}: quartic residual {root_err:e}, vs printed {printed:e}");
            assert!(root_err < 1e-10, "{got}: {root_err:e}");
            assert!(printed < 1e-9, "{got} vs {want}");
        }
    }
}

// ------------------------------------------------------------ 2.7 items 2, 6

#[test]
fn reference_frequencies_and_state_count() {
    let d = data(&reference(1.0, 1, 0.0));
    let want = [
        51.68064625,
        51.68064625,
        325.6895083,
        325.6895083,
        931.1072581,
        931.1072581,
        4139.075869,
        4139.075869,
        5367.176573,
        8819.171037,
    ];
    let got = omegas(&d);
    assert_eq!(got.len(), 10);
    for (g, w) in got.iter().zip(want) {
        assert!((g / w - 1.0).abs() < 1e-9, "{g} vs {w}");
    }
    assert_eq!(system(&d).nx(), 20);
    // Traction at N = 1: sqrt(3 E / rho) / l exactly (l = 1 and l = 2.5).
    for l in [1.0, 2.5] {
        let t = *omegas(&data(&reference(l, 1, 0.0))).last().unwrap();
        let exact = (3.0 * E / RHO).sqrt() / l;
        assert!((t / exact - 1.0).abs() < 1e-13, "{t} vs {exact}");
    }
}

#[test]
fn torsion_uses_the_torsion_constant_and_polar_inertia() {
    let mut b = reference(1.0, 1, 0.0);
    let default = omegas(&data(&b))[8];
    b.torsion_constant = Some(0.1406 * H.powi(4));
    let square = omegas(&data(&b))[8];
    // omega ~ sqrt(G J): the inertia stays rho (I_y + I_z).
    let want = default * (0.1406f64 / (2.0 / 12.0)).sqrt();
    assert!((square / want - 1.0).abs() < 1e-12, "{square} vs {want}");
    // The shear modulus given directly is the same as through nu.
    b.torsion_constant = None;
    b.elasticity = Elasticity::Shear(E / 2.7);
    assert!((omegas(&data(&b))[8] / default - 1.0).abs() < 1e-13);
}

// ------------------------------------------------------------ 2.7 item 3

#[test]
fn reference_toolbox_transfer_values() {
    let sys = system(&data(&reference(1.0, 1, 0.001)));
    let g = dense_response(&sys, 100.0);
    let c = Complex64::new;
    let want = [
        ((2, 2), c(18.387456, 0.029625)),
        ((3, 3), c(18.387456, 0.029625)),
        ((4, 4), c(-231.508938, 0.0086298)),
        ((1, 1), c(-1.4287551e-3, 3.24e-8)),
        ((9, 9), c(-0.04975078, 3.2222e-4)),
        ((11, 9), c(-0.02792971, -2.3216e-4)),
        ((12, 8), c(0.02792971, 2.3216e-4)),
    ];
    for ((i, j), w) in want {
        let got = g[(i - 1, j - 1)];
        let err = (got - w).norm() / w.norm();
        println!("G({i},{j}) = {got}: relative {err:e}");
        // The reference's print precision (7 to 8 digits).
        assert!(err < 2e-7, "G({i},{j}) = {got} vs {w}: {err:e}");
    }
}

// ------------------------------------------------------------ 2.7 item 4, 1.6 item 1

#[test]
fn static_gain_is_the_rigid_bar_for_any_truncation() {
    for (n, cuts) in [(1, vec![1, 3, 8, 10]), (4, vec![2, 9, 20, 34])] {
        for modes in cuts {
            let mut b = reference(1.0, n, 0.02);
            b.modes = Some(modes);
            let d = data(&b);
            assert_eq!(d.modes.len(), modes);
            let g0 = system(&d).dcgain().unwrap().matrix().unwrap();
            let m = RHO * H * H;
            let err = rel_err(&g0, &rigid_gain(m, 1.0, polar(1.0)));
            println!("N = {n}, modes = {modes}: static gain error {err:e}");
            assert!(err < 1e-10, "N = {n}, modes = {modes}: {err:e}");
        }
    }
}

// ------------------------------------------------------------ 1.6 items 2, 3, 4

#[test]
fn reciprocity_feedthrough_and_sign_invariance() {
    let mut b = reference(1.3, 2, 0.01);
    b.modes = Some(12);
    let d = data(&b);
    let sys = system(&d);
    let (lp, phi) = modal(&d);
    // High-frequency gain.
    let l = 1.3;
    let t = tau([-l, 0.0, 0.0]);
    let m = RHO * H * H * l;
    let mut want = DMatrix::zeros(12, 12);
    want.view_mut((0, 0), (6, 6))
        .copy_from(&(&phi * phi.transpose()));
    let cross = &t - &phi * &lp;
    want.view_mut((0, 6), (6, 6)).copy_from(&cross);
    want.view_mut((6, 0), (6, 6)).copy_from(&cross.transpose());
    want.view_mut((6, 6), (6, 6))
        .copy_from(&(-(bar_rigid_model(m, l, polar(l)) - lp.transpose() * &lp)));
    let err_d = rel_err(sys.d(), &want);
    assert!(err_d < 1e-12, "feed-through {err_d:e}");
    // Flip the sign of every other mode.
    let mut flipped = d.clone();
    for mode in flipped.modes.iter_mut().step_by(2) {
        for v in mode
            .participation
            .iter_mut()
            .chain(mode.shapes[0].iter_mut())
        {
            *v = Value::Number(-num(v));
        }
    }
    let sys_f = system(&flipped);
    let mut worst = (0.0f64, 0.0f64);
    for w in [3.0, 51.0, 400.0, 2.0e3, 9.0e3, 5.0e4] {
        let g = dense_response(&sys, w);
        let asym = rel_err_c(&g.transpose(), &g);
        let flip = rel_err_c(&dense_response(&sys_f, w), &g);
        worst = (worst.0.max(asym), worst.1.max(flip));
    }
    println!(
        "feed-through {err_d:e}, reciprocity {:e}, sign flip {:e}",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-11 && worst.1 < 1e-11, "{worst:?}");
}

// ------------------------------------------------------------ 2.7 item 5

/// The first four bending frequencies of the `(x, y)` plane, rad/s.
fn bending(n: usize) -> Vec<f64> {
    let d = data(&reference(1.0, n, 0.0));
    let (lp, _) = modal(&d);
    omegas(&d)
        .into_iter()
        .enumerate()
        .filter(|(j, _)| lp[(*j, 5)] != 0.0)
        .map(|(_, w)| w)
        .take(4)
        .collect()
}

#[test]
fn bending_converges_to_euler_bernoulli_from_above() {
    let beta = [
        1.875104068711961,
        4.694091132974175,
        7.854757438237613,
        10.995540734875467,
    ];
    let scale = (E * H.powi(4) / 12.0 / (RHO * H * H)).sqrt();
    let mut previous: Option<Vec<f64>> = None;
    for n in [1, 2, 4, 8] {
        let w = bending(n);
        let err: Vec<f64> = w
            .iter()
            .zip(beta)
            .map(|(w, b)| w / (b * b * scale) - 1.0)
            .collect();
        println!("N = {n}: {err:?}");
        assert!(
            err.iter().all(|&e| e > 0.0),
            "below Euler-Bernoulli: {err:?}"
        );
        if let Some(p) = &previous {
            assert!(
                w.iter().zip(p).all(|(a, b)| a < b),
                "not decreasing at N = {n}"
            );
        }
        match n {
            1 => assert!(err[0] < 2e-6 && err[3] > 1.0, "{err:?}"),
            4 => assert!((err[3] / 3.10e-5 - 1.0).abs() < 0.02, "{err:?}"),
            8 => assert!(err.iter().all(|e| e.abs() < 1e-6), "{err:?}"),
            _ => {}
        }
        previous = Some(w);
    }
}

// ------------------------------------------------------------ 2.7 item 7

#[test]
fn residual_mass_is_positive_semi_definite() {
    for n in 1..=3 {
        let total = reference(1.0, n, 0.0).mode_count();
        for modes in 1..=total {
            let mut b = reference(1.0, n, 0.0);
            b.modes = Some(modes);
            let d = data(&b);
            let (lp, _) = modal(&d);
            let d_p = bar_rigid_model(RHO * H * H, 1.0, polar(1.0));
            let r = &d_p - lp.transpose() * &lp;
            let eig = nalgebra::SymmetricEigen::new(r).eigenvalues;
            let scale = nalgebra::SymmetricEigen::new(d_p).eigenvalues.amax();
            assert!(
                eig.min() >= -1e-9 * scale,
                "N = {n}, modes = {modes}: {}",
                eig.min()
            );
        }
    }
    let (lp, _) = modal(&data(&reference(1.0, 1, 0.0)));
    let r = bar_rigid_model(RHO * H * H, 1.0, polar(1.0)) - lp.transpose() * &lp;
    let smallest = nalgebra::SymmetricEigen::new(r).eigenvalues.min();
    let want = polar(1.0) / 4.0;
    println!("smallest residual eigenvalue {smallest:e} (torsion residual {want:e})");
    assert!((smallest / want - 1.0).abs() < 1e-9, "{smallest:e}");
    assert!((want - 1.125e-6).abs() < 1e-18);
}

// ------------------------------------------------------------ errors

/// A change of the reference data.
type Edit = Box<dyn Fn(&mut BeamData)>;

#[test]
fn bad_data_are_refused_with_the_key() {
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(|b| b.length = -1.0), "length = -1"),
        (Box::new(|b| b.young = f64::NAN), "young = NaN"),
        (
            Box::new(|b| b.elasticity = Elasticity::Poisson(0.7)),
            "poisson = 0.7",
        ),
        (
            Box::new(|b| b.elasticity = Elasticity::Shear(0.0)),
            "shear = 0",
        ),
        (Box::new(|b| b.iy = 0.0), "iy = 0"),
        (
            Box::new(|b| b.torsion_constant = Some(-1.0)),
            "torsion_constant = -1",
        ),
        (Box::new(|b| b.elements = 0), "elements = 0"),
        (
            Box::new(|b| b.elements = 101),
            "elements = 101: must lie in 1..=100",
        ),
        (Box::new(|b| b.modes = Some(0)), "modes = 0"),
        (Box::new(|b| b.modes = Some(11)), "1 to 10 modes"),
        (
            Box::new(|b| b.damping = ModalDamping::Common(Value::Number(1.0))),
            "damping must lie in [0, 1)",
        ),
        (
            Box::new(|b| b.damping = ModalDamping::PerMode(vec![Value::Number(0.1); 3])),
            "damping has 3 ratios for 10 kept modes",
        ),
        (
            Box::new(|b| {
                let mut xi = vec![Value::Number(0.01); 10];
                xi[6] = Value::Number(-0.5);
                b.damping = ModalDamping::PerMode(xi);
            }),
            "damping[7] must lie in [0, 1)",
        ),
    ];
    for (edit, want) in cases {
        let mut b = reference(1.0, 1, 0.01);
        edit(&mut b);
        let err = beam_body_data("boom", &b).unwrap_err().to_string();
        assert!(
            err.starts_with("block `boom`: ") && err.contains(want),
            "{err}"
        );
    }
    let mut b = reference(1.0, 1, 0.0);
    b.modes = Some(4);
    let per: Vec<Value> = (0..4)
        .map(|j| Value::Number(0.01 * (j + 1) as f64))
        .collect();
    b.damping = ModalDamping::PerMode(per.clone());
    let d = data(&b);
    assert_eq!(
        d.modes
            .iter()
            .map(|m| m.damping.clone().unwrap())
            .collect::<Vec<_>>(),
        per
    );
}

// ------------------------------------------------------------ the block

/// The flexible N-port block built from the beam's data has the response of
/// the block equations and the static gain of the rigid bar. A 12 m beam
/// keeps every frequency below 800 rad/s (traction 735 rad/s).
#[test]
fn the_block_from_beam_data_is_the_rigid_bar_at_zero_frequency() {
    let cases = [
        (reference(12.0, 1, 0.01), 12.0),
        (
            BeamData {
                modes: Some(4),
                ..reference(1.0, 1, 0.01)
            },
            1.0,
        ),
    ];
    for (b, l) in cases {
        let d = data(&b);
        let sys = block(&d);
        assert_eq!(sys.nx(), 2 * d.modes.len());
        let g0 = sys.dcgain().unwrap().matrix().unwrap();
        let err0 = rel_err(&g0, &rigid_gain(RHO * H * H * l, l, polar(l)));
        let want = system(&d);
        let mut worst = 0.0f64;
        for w in [0.7, 30.0, 52.0, 300.0, 2.0e3] {
            worst = worst.max(rel_err_c(
                &dense_response(&sys, w),
                &dense_response(&want, w),
            ));
        }
        println!("l = {l}: block static gain {err0:e}, response vs equations {worst:e}");
        assert!(err0 < 1e-10 && worst < 1e-11, "{err0:e} {worst:e}");
    }
}

/// A body hung at a beam's parent point P (where the beam's modes are
/// clamped), as the joint at the free base of a flexible four-bar's link 0:
/// the same composite as the beam hung from that body, seen at the same
/// point in the same frame, so the two free-base inverse models are equal.
#[test]
fn a_body_hung_at_the_beam_parent_point_moves_with_it() {
    let beam = r#"
kind = "beam"
length = 1.2
section = 1e-4
density = 2700
young = 70e9
poisson = 0.35
iy = 8.3333e-10
iz = 8.3333e-10
damping = 0.01
"#;
    let rigid = r#"
kind = "rigid"
mass = 3.5
inertia = [[0.2, 0.01, 0], [0.01, 0.3, -0.02], [0, -0.02, 0.25]]
com = [0.1, -0.2, 0.05]
"#;
    let io = r#"
[[inputs]]
name = "W"
wrench = "BASE"
[[outputs]]
name = "A"
accel = "BASE"
"#;
    // The beam is the base; the rigid body hangs at the beam's P.
    let beam_base = format!(
        "name = \"a\"\n[bodies.beam]\n{beam}\n[bodies.lump]\n{rigid}points = {{ O = [0, 0, 0] }}\n\
         [joints.j]\nkind = \"clamped\"\nparent = \"beam.P\"\nchild = \"lump.O\"\n\
         [base]\nbody = \"beam\"\npoint = \"P\"\nfree = true\n{}",
        io.replace("BASE", "beam.P")
    );
    // The rigid body is the base; the beam hangs at its point O.
    let rigid_base = format!(
        "name = \"b\"\n[bodies.beam]\n{beam}\n[bodies.lump]\n{rigid}points = {{ O = [0, 0, 0] }}\n\
         [joints.j]\nkind = \"clamped\"\nparent = \"lump.O\"\nchild = \"beam.P\"\n\
         [base]\nbody = \"lump\"\npoint = \"O\"\nfree = true\n{}",
        io.replace("BASE", "lump.O")
    );
    let load = |text: &str| {
        let spec = sdt::spec::ModelSpec::from_toml(text, "beam_at_p.toml").unwrap();
        sdt::assembly::build(&spec, "beam_at_p.toml", std::path::Path::new("."))
            .unwrap()
            .lft
            .nominal()
            .unwrap()
    };
    let (a, b) = (load(&beam_base), load(&rigid_base));
    assert_eq!((a.nx(), b.nx()), (20, 20));
    let w = [0.3, 40.0, 900.0, 7000.0];
    let (ga, gb) = (a.freqresp(&w).unwrap(), b.freqresp(&w).unwrap());
    for (x, y) in ga.response.iter().zip(&gb.response) {
        let err = (x - y).iter().map(|z| z.norm()).fold(0.0, f64::max);
        let scale = y.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(err <= 1e-9 * scale, "{err:e} of {scale:e}");
    }
}
