//! NASTRAN bodies built from the real SOL 103 fixture (SUPERELEMENTS.md
//! 4.6-4.8, checks 4, 5, 6 and the model-level errors of 10).
//!
//! Independent facts: the printed tables themselves (MO, RADIANS, MPF and
//! eigenvector rows, read here by the reader but combined by hand), the
//! closed-form damped poles, the rigid-body formulas of BLOCKS.md written
//! out here, the published numbers of 4.8, and a dense hybrid eigenproblem
//! for the rod on a free hub.

use nalgebra::{DMatrix, Matrix3, Matrix6};
use num_complex::Complex64;
use sdt_core::blocks::flexible::{flexible_body, FlexibleBodyData};
use sdt_core::blocks::rigid::{rigid_body, RigidBodyData};
use sdt_core::blocks::superelement::ModalDamping;
use sdt_core::blocks::{diag3, vec3};
use sdt_core::io::nastran::bdf::Bdf;
use sdt_core::io::nastran::body::{nastran_body, nastran_body_data, NastranOptions};
use sdt_core::io::nastran::f06::{self, F06};
use sdt_core::lft::{Lft, Value};
use sdt_core::linalg;
use sdt_core::StateSpace;

const F06_BYTES: &[u8] = include_bytes!("fixtures/nastran/rod_2cbar_sol103.f06");
const BDF_BYTES: &[u8] = include_bytes!("fixtures/nastran/rod_2cbar_sol103.bdf");
const XI: f64 = 0.01;

fn f06() -> F06 {
    f06::parse("rod.f06", F06_BYTES, Some(1)).unwrap()
}

fn bdf() -> Bdf {
    Bdf::parse("rod.bdf", BDF_BYTES).unwrap()
}

/// The fixture with `from` replaced by `to` once (a line edited in place).
fn edited_f06(from: &str, to: &str) -> F06 {
    let text = std::str::from_utf8(F06_BYTES).unwrap();
    assert!(text.contains(from), "{from}");
    f06::parse("rod.f06", text.replacen(from, to, 1).as_bytes(), Some(1)).unwrap()
}

fn options(children: &[(&str, u32)]) -> NastranOptions {
    NastranOptions {
        parent_grid: 1,
        children: children.iter().map(|(n, g)| (n.to_string(), *g)).collect(),
        modes: Some(5),
        damping: ModalDamping::Common(Value::Number(XI)),
        length_scale: 1.0,
        mass_scale: 1.0,
    }
}

fn nominal(l: &Lft) -> StateSpace {
    l.nominal().unwrap()
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).norm() / b.norm()
}

fn skew(x: [f64; 3]) -> Matrix3<f64> {
    Matrix3::new(0.0, -x[2], x[1], x[2], 0.0, -x[0], -x[1], x[0], 0.0)
}

/// `tau_AB` from its definition, `ab = B - A`.
fn tau(ab: [f64; 3]) -> DMatrix<f64> {
    let mut t = DMatrix::identity(6, 6);
    t.view_mut((0, 3), (3, 3)).copy_from(&skew(ab));
    t
}

/// The printed MO, symmetrised (it is symmetric as printed).
fn printed_mo(f: &F06) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |i, j| f.weight.mo[i][j])
}

/// The printed participation factors of the first `n` modes (`n x 6`).
fn printed_l(f: &F06, n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, 6, |j, k| f.participation[j][k])
}

fn nums(v: &Value) -> f64 {
    v.nominal().unwrap()
}

/// Poles with a positive imaginary part, sorted by it.
fn upper_poles(sys: &StateSpace) -> Vec<Complex64> {
    let mut up: Vec<Complex64> = sys
        .poles()
        .unwrap()
        .into_iter()
        .filter(|p| p.im > 0.0)
        .collect();
    up.sort_by(|a, b| a.im.total_cmp(&b.im));
    up
}

/// Check 4: the one-port rod clamped at GRID 1, 5 modes, xi = 0.01.
#[test]
fn one_port_rod() {
    let f = f06();
    let b = bdf();
    let data = nastran_body_data("rod", &f, Some(&b), &options(&[])).unwrap();
    let body = nastran_body("rod", &f, Some(&b), &options(&[])).unwrap();
    assert_eq!((body.nx(), body.nu(), body.ny()), (10, 6, 6));
    let sys = nominal(&body);
    let mo = printed_mo(&f);

    // Rigid data: m = MO(1,1), x_G = MO(2,6) / m, J_G = MO(rot) + m [OG]x^2
    // written out for a centre of mass on the x axis.
    let m = 21.20575;
    let x_g = 10.60287 / 21.20575;
    let j_yy = 7.952155 - m * x_g * x_g;
    assert_eq!(nums(&data.mass), m);
    let com = data.com.clone().map(|v| nums(&v));
    assert!((com[0] - x_g).abs() < 1e-15 && com[1] == 0.0 && com[2] == 0.0);
    assert!((com[0] - 0.4999998).abs() < 5e-8, "{com:?}");
    let j = data.inertia.clone().map(|r| r.map(|v| nums(&v)));
    let want_j = [[0.0, 0.0, 0.0], [0.0, j_yy, 0.0], [0.0, 0.0, j_yy]];
    for (r, w) in j.iter().zip(&want_j) {
        for (a, b) in r.iter().zip(w) {
            assert!((a - b).abs() < 1e-14, "J_G {j:?}");
        }
    }
    // The published principal moments (0, 2.6507225, 2.6507225), 8 digits.
    assert!((j_yy - 2.6507225).abs() < 1e-7, "{j_yy}");
    assert_eq!(nums(&data.parent[0]), 0.0);

    // A singular inertia: the default (positive-definite) check refuses it.
    let strict = flexible_body("rod", &data).unwrap_err().to_string();
    assert!(strict.contains("not positive definite"), "{strict}");

    // Static gain -MO (D_P of GRID 1 at the basic origin), 1e-12.
    let g0 = sys.dcgain().unwrap().matrix().unwrap();
    let err = rel(&g0, &(-&mo));
    assert!(err < 1e-12, "static gain error {err:e}");

    // Poles -xi w +- j w sqrt(1 - xi^2) from the printed RADIANS, and the
    // published values (to their last printed digit).
    let published = [
        (-4.002596, 400.239587),
        (-4.002596, 400.239587),
        (-20.10296, 2010.195483),
        (-20.10297, 2010.196483),
        (-77.94115, 7793.725285),
    ];
    let up = upper_poles(&sys);
    assert_eq!(up.len(), 5);
    for ((p, mode), (re, im)) in up.iter().zip(&f.modes).zip(published) {
        let w = mode.radians;
        let want = Complex64::new(-XI * w, w * (1.0 - XI * XI).sqrt());
        assert!((p - want).norm() < 1e-11 * w, "pole {p} vs {want}");
        assert!((p.re - re).abs() < 5e-6 && (p.im - im).abs() < 5e-7, "{p}");
    }

    // High-frequency gain -(MO - L^T L), 1e-12, and its published diagonal.
    let l = printed_l(&f, 5);
    let residual = &mo - l.transpose() * &l;
    let err = rel(&sys.d().clone(), &(-&residual));
    assert!(err < 1e-12, "feed-through error {err:e}");
    let diag = [5.756228, 5.301440, 5.301440, 0.0, -1.08e-6, -9.8e-7];
    let tol = [5e-7, 5e-7, 5e-7, 0.0, 5e-9, 5e-9];
    for k in 0..6 {
        assert!(
            (residual[(k, k)] - diag[k]).abs() <= tol[k],
            "residual diagonal {k}: {}",
            residual[(k, k)]
        );
    }
    println!(
        "one-port rod: static gain {:e}, residual diagonal {:?}",
        rel(&g0, &(-&mo)),
        (0..6).map(|k| residual[(k, k)]).collect::<Vec<_>>()
    );
}

/// Check 5: children TIP = GRID 3 and MID = GRID 2.
#[test]
fn n_port_rod() {
    let f = f06();
    let b = bdf();
    let opts = options(&[("TIP", 3), ("MID", 2)]);
    let data = nastran_body_data("rod", &f, Some(&b), &opts).unwrap();
    assert_eq!(data.children[0].0, "TIP");
    assert_eq!(nums(&data.children[0].1[0]), 1.0);
    assert_eq!(nums(&data.children[1].1[0]), 0.5);
    // Phi_TIP column 1 is the printed GRID 3 row of mode 1, exactly.
    let printed = [
        -1.823936E-18,
        -3.937015E-01,
        1.969635E-11,
        0.0,
        -2.835116E-11,
        -5.667002E-01,
    ];
    let phi: Vec<f64> = data.modes[0].shapes[0].iter().map(nums).collect();
    assert_eq!(phi, printed);

    let body = nastran_body("rod", &f, Some(&b), &opts).unwrap();
    assert_eq!((body.nx(), body.nu(), body.ny()), (10, 18, 18));
    assert_eq!(body.inputs()[0], "rod.TIP.W(1)");
    let sys = nominal(&body);
    // Static gain [0, tau; tau^T, -MO], tau_{Ci P} with C_i P = P - C_i.
    let mut want = DMatrix::zeros(18, 18);
    for (i, x) in [1.0, 0.5].iter().enumerate() {
        let t = tau([-x, 0.0, 0.0]);
        want.view_mut((6 * i, 12), (6, 6)).copy_from(&t);
        want.view_mut((12, 6 * i), (6, 6)).copy_from(&t.transpose());
    }
    want.view_mut((12, 12), (6, 6))
        .copy_from(&(-printed_mo(&f)));
    let g0 = sys.dcgain().unwrap().matrix().unwrap();
    let err = rel(&g0, &want);
    assert!(err < 1e-12, "N-port static gain error {err:e}");
    // High-frequency gain of the children: Phi Phi^T (1.6 item 3), with Phi
    // the printed rows of GRID 3 and GRID 2 stacked.
    let phi = DMatrix::from_fn(12, 5, |r, j| {
        let grid = if r < 6 { 3 } else { 2 };
        f.eigenvectors[&(j as u32 + 1)][&grid][r % 6]
    });
    let ppt = &phi * phi.transpose();
    let d = sys.d().view((0, 0), (12, 12)).clone_owned();
    let err_d = rel(&d, &ppt);
    assert!(err_d < 1e-12, "Phi Phi^T error {err_d:e}");
    println!("N-port rod: static gain {err:e}, Phi Phi^T {err_d:e}");
}

/// Check 6: the rod clamped at (0.6, 0, 0) on a free hub (m = 100,
/// J_G = diag(20, 25, 30) at the origin).
#[test]
fn rod_on_a_free_hub() {
    let f = f06();
    let b = bdf();
    // Undamped: the free-free frequencies are the poles.
    let undamped = NastranOptions {
        damping: ModalDamping::Common(Value::Number(0.0)),
        ..options(&[])
    };
    let rod = nastran_body("rod", &f, Some(&b), &undamped).unwrap();
    let hub = rigid_body(
        "hub",
        &RigidBodyData {
            mass: Value::Number(100.0),
            inertia: diag3(20.0, 25.0, 30.0),
            com: vec3(0.0, 0.0, 0.0),
            ports: vec![
                ("B".into(), vec3(0.0, 0.0, 0.0)),
                ("A".into(), vec3(0.6, 0.0, 0.0)),
            ],
        },
        None,
    )
    .unwrap();
    // Inputs [hub.B.W, hub.A.W, rod.P.Xdd], outputs [hub.B.Xdd, hub.A.Xdd,
    // rod.P.W]: the rod's wrench on its parent is the hub's input at A, the
    // hub's acceleration at A the rod's input.
    let conns: Vec<(usize, usize)> = (0..6)
        .map(|k| (6 + k, 12 + k))
        .chain((0..6).map(|k| (12 + k, 6 + k)))
        .collect();
    let keep: Vec<usize> = (0..6).collect();
    let free = hub
        .append(&rod)
        .unwrap()
        .connect(&conns, &keep, &keep)
        .unwrap();
    let sys = nominal(&free);
    assert_eq!(sys.nx(), 10);

    // Static gain of the inverse model: inv(D_hub + tau_AB^T MO tau_AB).
    let d_hub = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        100.0, 100.0, 100.0, 20.0, 25.0, 30.0,
    ]));
    let t = tau([-0.6, 0.0, 0.0]);
    let d_total = &d_hub + t.transpose() * printed_mo(&f) * &t;
    let g0 = sys.dcgain().unwrap().matrix().unwrap();
    let err = rel(&g0, &d_total.clone().try_inverse().unwrap());
    assert!(err < 1e-12, "free hub static gain error {err:e}");

    // Hybrid eigenproblem in [x_B; eta]: M = [[D_total, T^T L^T], [L T, I]],
    // K = diag(0, Om^2); its non-zero eigenvalues by the Cholesky factor
    // of M (M > 0: the Schur complement is the hub plus residual mass).
    let l = printed_l(&f, 5);
    let mut m = DMatrix::identity(11, 11);
    m.view_mut((0, 0), (6, 6)).copy_from(&d_total);
    let lt = &l * &t;
    m.view_mut((6, 0), (5, 6)).copy_from(&lt);
    m.view_mut((0, 6), (6, 5)).copy_from(&lt.transpose());
    let mut k = DMatrix::zeros(11, 11);
    for (j, mode) in f.modes.iter().enumerate() {
        k[(6 + j, 6 + j)] = mode.radians * mode.radians;
    }
    let chol = m.cholesky().unwrap();
    let linv = chol.l().try_inverse().unwrap();
    let sym = &linv * k * linv.transpose();
    let mut lambda: Vec<f64> = sym.symmetric_eigen().eigenvalues.iter().copied().collect();
    lambda.sort_by(f64::total_cmp);
    let hybrid: Vec<f64> = lambda[6..].iter().map(|x| x.sqrt()).collect();
    let published = [
        526.7256136,
        542.4291911,
        2131.754066,
        2147.515331,
        8344.022084,
    ];
    let up = upper_poles(&sys);
    assert_eq!(up.len(), 5);
    let (mut e_pub, mut e_poles) = (0.0f64, 0.0f64);
    for ((h, p), pole) in hybrid.iter().zip(published).zip(&up) {
        e_pub = e_pub.max((h - p).abs() / p);
        e_poles = e_poles.max((pole - Complex64::new(0.0, *h)).norm() / h);
    }
    assert!(e_pub < 1e-9, "hybrid vs published {e_pub:e}");
    // The poles of the unbalanced 10x10 A (entries up to omega_5^2 = 7e7)
    // carry the eigensolver's error, about 3e-10 here.
    assert!(e_poles < 1e-9, "poles vs hybrid {e_poles:e}");
    // A^2 = [[X, 0], [0, X]] for the undamped model: its eigenvalues are
    // -omega^2, each twice, and the solver is accurate on them.
    let a2 = sys.a() * sys.a();
    let mut w2: Vec<f64> = linalg::eigenvalues(&a2, "A^2")
        .unwrap()
        .iter()
        .map(|z| (-z.re).sqrt())
        .collect();
    w2.sort_by(f64::total_cmp);
    let mut e_a2 = 0.0f64;
    for (k, h) in hybrid.iter().enumerate() {
        for w in &w2[2 * k..2 * k + 2] {
            e_a2 = e_a2.max((w - h).abs() / h);
        }
    }
    assert!(e_a2 < 1e-13, "frequencies from A^2 vs hybrid {e_a2:e}");
    println!(
        "free hub: static gain {err:e}, hybrid vs published {e_pub:e}, poles vs hybrid \
         {e_poles:e}, A^2 frequencies vs hybrid {e_a2:e}"
    );
}

/// Rigid data are independent of the body frame's origin: a one-port body
/// without the `.bdf` needs both tables about GRID 1; edited so, it gives
/// the body of the deck (GRID 1 is at the basic origin).
#[test]
fn one_port_without_the_bdf() {
    let f = f06();
    let err = nastran_body_data("rod", &f, None, &options(&[]))
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        "block `rod`: the weight generator mass is about REFERENCE POINT 0, not GRID 1 \
         (rerun with PARAM,GRDPNT,1 or give the .bdf)"
    );
    let err = nastran_body_data("rod", &f, None, &options(&[("TIP", 3)]))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("the child ports (TIP = GRID 3) need the .bdf")
            && err.contains("REFERENCE POINT 0, not GRID 1"),
        "{err}"
    );
    let at_p = edited_f06("REFERENCE POINT =        0", "REFERENCE POINT =        1");
    let without = nastran_body_data("rod", &at_p, None, &options(&[])).unwrap();
    let with = nastran_body_data("rod", &f, Some(&bdf()), &options(&[])).unwrap();
    assert_eq!(without, with);
    // MEFFMASS about another point is listed too.
    let q2 = edited_f06(
        "AT REFERENCE POINT          1",
        "AT REFERENCE POINT          2",
    );
    let err = nastran_body_data("rod", &q2, None, &options(&[]))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(
            "the participation factors are about REFERENCE POINT 2 (MEFFMASS), not GRID 1 \
             (rerun with MEFFMASS(GRID=1,ALL)=YES or give the .bdf)"
        ),
        "{err}"
    );
}

/// Check 10, model level: too many modes, an unknown grid, a parent grid
/// that moves; and the data checks of 4.6.
#[test]
fn model_level_errors() {
    let f = f06();
    let b = bdf();
    let err_of = |f: &F06, o: &NastranOptions| {
        nastran_body_data("rod", f, Some(&b), o)
            .unwrap_err()
            .to_string()
    };
    let too_many = NastranOptions {
        modes: Some(6),
        ..options(&[])
    };
    assert_eq!(
        err_of(&f, &too_many),
        "rod.f06: modes = 6 but the .f06 has 5 modes"
    );
    assert_eq!(
        err_of(&f, &options(&[("TIP", 7)])),
        "rod.bdf: GRID 7 is not in the .bdf"
    );
    let unknown_parent = NastranOptions {
        parent_grid: 7,
        ..options(&[])
    };
    assert_eq!(
        err_of(&f, &unknown_parent),
        "rod.bdf: GRID 7 is not in the .bdf"
    );
    // GRID 2 moves in every mode: the run is not clamped there.
    let at_2 = NastranOptions {
        parent_grid: 2,
        ..options(&[("TIP", 3)])
    };
    let err = err_of(&f, &at_2);
    assert!(
        err.starts_with(
            "rod.f06: mode 1 moves GRID 2: the model must be clamped at the parent grid \
             (SPC1 123456 on it)"
        ) && err.lines().count() == 5,
        "{err}"
    );
    // A child grid equal to the parent grid.
    let err = err_of(&f, &options(&[("TIP", 1)]));
    assert_eq!(
        err,
        "block `rod`: child port TIP is GRID 1, the parent grid"
    );
    // A child grid the eigenvector tables do not print.
    let text = std::str::from_utf8(F06_BYTES).unwrap();
    let row3 = "             3      G     -1.823936E-18";
    let start = text.find(row3).unwrap();
    let end = start + text[start..].find('\n').unwrap() + 1;
    let no_row = format!("{}{}", &text[..start], &text[end..]);
    let no_row = f06::parse("rod.f06", no_row.as_bytes(), Some(1)).unwrap();
    assert_eq!(
        err_of(&no_row, &options(&[("TIP", 3)])),
        "rod.f06: REAL EIGENVECTOR 1 has no row for GRID 3: add it to the DISPLACEMENT \
         output set"
    );
    // Per-mode damping needs one ratio per kept mode.
    let damping = NastranOptions {
        damping: ModalDamping::PerMode(vec![Value::Number(0.01); 4]),
        ..options(&[])
    };
    assert!(err_of(&f, &damping).contains("damping has 4 ratios for 5 kept modes"));
    let per_mode = NastranOptions {
        damping: ModalDamping::PerMode((1..=5).map(|j| Value::Number(0.01 * j as f64)).collect()),
        ..options(&[])
    };
    let data = nastran_body_data("rod", &f, Some(&b), &per_mode).unwrap();
    assert_eq!(data.modes[4].damping, Some(Value::Number(0.05)));
    // Direction-dependent masses: MO(3,3) printed 1 % high.
    let heavy_z = edited_f06(
        "0.000000E+00  0.000000E+00  2.120575E+01  0.000000E+00 -1.060287E+01",
        "0.000000E+00  0.000000E+00  2.141781E+01  0.000000E+00 -1.060287E+01",
    );
    let err = err_of(&heavy_z, &options(&[]));
    assert!(
        err.contains("the weight generator mass is not a rigid body's"),
        "{err}"
    );
    // A participation factor 30 % too large: more modal mass than mass.
    let big_l = edited_f06("-3.462030E+00", "-4.500000E+00");
    let err = err_of(&big_l, &options(&[]));
    assert!(
        err.starts_with(
            "block `rod`: the residual mass D_P - L^T L of the 5 kept modes has the eigenvalue -"
        ),
        "{err}"
    );
}

/// Step 8's tolerance: the printed data give a residual of about -1e-6 in
/// the rotations whose two bending modes are kept (4.8 check 4); with 3
/// modes `rz` alone. The body is accepted; its smallest residual eigenvalue
/// relative to lambda_max(D_P) is far inside -1e-5.
#[test]
fn printed_residual_within_the_nastran_tolerance() {
    let f = f06();
    let b = bdf();
    for (n, rz) in [(3, -9.8e-7), (5, -9.8e-7)] {
        let opts = NastranOptions {
            modes: Some(n),
            ..options(&[])
        };
        let data: FlexibleBodyData = nastran_body_data("rod", &f, Some(&b), &opts).unwrap();
        assert_eq!(data.modes.len(), n);
        let l = printed_l(&f, n);
        let residual = printed_mo(&f) - l.transpose() * &l;
        assert!(
            (residual[(5, 5)] - rz).abs() < 5e-9,
            "{n}: {}",
            residual[(5, 5)]
        );
        let eig = residual.symmetric_eigen().eigenvalues;
        let smallest = eig.iter().copied().fold(f64::INFINITY, f64::min);
        let mo6 = Matrix6::from_fn(|i, j| f.weight.mo[i][j]);
        let top = mo6.symmetric_eigen().eigenvalues.max();
        assert!(
            smallest < 0.0 && smallest > -1e-5 * top,
            "{smallest} vs {top}"
        );
        nastran_body("rod", &f, Some(&b), &opts).unwrap();
    }
}
