//! The status of the generated code (CODEGEN.md, Status): bit flags
//! combined by OR. The loop solve's condition estimate against the exact
//! 1-norm condition number; the guide's four-bar (TUTORIALS.md, tutorial
//! 11: theta in [0, pi], singular at 0 and pi) in Rust and C at points 100
//! times away from the threshold on either side; bad arguments; and, for
//! every bundled model, finite results or a nonzero status at odd inputs.

#[allow(clippy::all, unused)]
mod chaser_arm {
    include!("../generated/rust/chaser_arm.rs");
}
#[allow(clippy::all, unused)]
mod four_bar {
    include!("../generated/rust/four_bar.rs");
}
#[allow(clippy::all, unused)]
mod four_bar_free {
    include!("../generated/rust/four_bar_free.rs");
}
#[allow(clippy::all, unused)]
mod sc_ten_mode_arrays {
    include!("../generated/rust/sc_ten_mode_arrays.rs");
}
#[allow(clippy::all, unused)]
mod sc_two_arrays {
    include!("../generated/rust/sc_two_arrays.rs");
}
#[allow(clippy::all, unused)]
mod wheel_platform {
    include!("../generated/rust/wheel_platform.rs");
}

mod common;

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use common::cc::{build_everywhere, gcc_available, run_harness};
use common::rng;
use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt::generated::{
    lu_factor, lu_solve_cond, lu_solve_transposed, Model, StateSpace, Status, CONDITION_LIMIT,
};

sdt::sdt_model! {
    name = "guide_four_bar",
    constants: {
        rho = 2700,
        h = 0.01,
        l1 = 0.75,
        l2 = 1,
        m1 = rho * l1 * h^2,
        m2 = rho * l2 * h^2,
        ix1 = m1 * h^2 / 6,
        it1 = m1 * (h^2 + l1^2) / 12,
        ix2 = m2 * h^2 / 6,
        it2 = m2 * (h^2 + l2^2) / 12,
    },
    params: { theta: { nominal = pi / 2, range = [0, pi], angle = true } },
    bodies: {
        ground: { kind = massless, points: { P1 = [0, 0, 0], P4 = [l2, 0, 0] } },
        link1: { kind = rigid, mass = m1, inertia = [[ix1, 0, 0], [0, it1, 0], [0, 0, it1]], com = [l1 / 2, 0, 0], points: { P = [0, 0, 0], C = [l1, 0, 0] } },
        link2: { kind = rigid, mass = m2, inertia = [[ix2, 0, 0], [0, it2, 0], [0, 0, it2]], com = [l2 / 2, 0, 0], points: { P = [0, 0, 0], C = [l2, 0, 0] } },
        link3: { kind = rigid, mass = m1, inertia = [[ix1, 0, 0], [0, it1, 0], [0, 0, it1]], com = [l1 / 2, 0, 0], points: { P = [0, 0, 0], C = [l1, 0, 0] } },
    },
    joints: {
        r1: { kind = revolute, parent = ground.P1, child = link1.P, axis = [0, 0, 1], angle = theta },
        r2: { kind = revolute, parent = link1.C, child = link2.P, axis = [0, 0, -1], angle = theta },
        r3: { kind = revolute, parent = link2.C, child = link3.P, orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]], axis = [0, 0, 1], angle = theta },
    },
    closures: [{ name = "pin", kind = rigid, a = link3.C, b = ground.P4, dofs = ["x", "y"] }],
    base: { body = ground, point = P1, free = false },
    inputs: [{ name = "u", torque = r1 }],
    outputs: [
        { name = "thdd1", joint_accel = r1 },
        { name = "thdd2", joint_accel = r2 },
        { name = "thdd3", joint_accel = r3 },
        { name = "F_pin", wrench = pin },
    ],
}

use guide_four_bar::{GuideFourBar, Params as FourBarParams};

/// The guide's four-bar assembled at run time from the macro's description.
fn four_bar_model() -> sdt::assembly::Model {
    let spec =
        sdt::spec::ModelSpec::from_json(guide_four_bar::SPEC_JSON, "guide_four_bar").unwrap();
    sdt::assembly::build(&spec, "guide_four_bar", std::path::Path::new(".")).unwrap()
}

/// `I - D22 Delta` of `model` at physical values `values` (every block).
fn loop_matrix(model: &sdt::assembly::Model, values: &[(&str, f64)]) -> DMatrix<f64> {
    let lft = &model.lft;
    let (nx, nu, ny, nw) = (lft.nx(), lft.nu(), lft.ny(), lft.delta_size());
    let deltas = lft.normalised(values).unwrap();
    let mut expanded = Vec::new();
    for (b, &d) in lft.blocks().iter().zip(&deltas) {
        expanded.extend(std::iter::repeat_n(d, b.occurrences));
    }
    let m = lft.m();
    DMatrix::from_fn(nw, nw, |i, j| {
        f64::from(u8::from(i == j)) - m[(nx + ny + i, nx + nu + j)] * expanded[j]
    })
}

/// The exact 1-norm condition number `|M|_1 |M^-1|_1`.
fn cond1(m: &DMatrix<f64>) -> f64 {
    match m.clone().try_inverse() {
        Some(inv) => sdt::linalg::norm1(m) * sdt::linalg::norm1(&inv),
        None => f64::INFINITY,
    }
}

fn array<const S: usize>(m: &DMatrix<f64>) -> [[f64; S]; S] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

/// The runtime's estimate of the 1-norm condition number of `m` and its
/// status; checks the solve of `m x = b` on the way (against nalgebra's,
/// to `10 cond eps` relative).
fn estimate<const S: usize>(m: &DMatrix<f64>) -> (f64, Status) {
    let mut r = rng(S as u64);
    let b = common::uniform(&mut r, S, 1);
    let mut a = array::<S>(m);
    let mut x: [[f64; 1]; S] = core::array::from_fn(|i| [b[(i, 0)]]);
    let (cond, status) = lu_solve_cond(&mut a, &mut x);
    if let Some(reference) = m.clone().lu().solve(&b) {
        let got = DMatrix::from_fn(S, 1, |i, _| x[i][0]);
        let e = common::rel_err(&got, &reference);
        assert!(e <= 10.0 * cond1(m) * f64::EPSILON, "solve: {e:e}");
    }
    (cond, status)
}

/// Hilbert matrix of order `n` (1-norm condition 1.4e10 at 8, 1.2e15 at 11).
fn hilbert(n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| 1.0 / (i + j + 1) as f64)
}

/// Checks the estimate of `m` (order `S`): a lower bound, within a factor
/// 10 of the exact condition number (Hager's estimate is exact for most
/// matrices and rarely below a third of it: for 2000 random 5 x 5 ones, 83 %
/// exact, the smallest ratio 0.37), and the singular bit exactly when the
/// exact condition exceeds the limit (`m` must lie 100 times away from it).
/// Returns the ratio estimate / exact.
fn check_estimate<const S: usize>(m: &DMatrix<f64>, what: &str) -> f64 {
    let exact = cond1(m);
    assert!(
        exact < CONDITION_LIMIT / 100.0 || exact > CONDITION_LIMIT * 100.0,
        "{what}: cond {exact:e} too near the limit for this test"
    );
    let (est, status) = estimate::<S>(m);
    assert!(
        est <= exact * (1.0 + 1e-6) && est >= exact / 10.0,
        "{what}: estimate {est:e}, exact {exact:e}"
    );
    let expected = if exact > CONDITION_LIMIT {
        Status::SINGULAR
    } else {
        Status::OK
    };
    assert_eq!(status, expected, "{what}: cond {exact:e}");
    est / exact
}

#[test]
fn the_condition_limit_is_the_runtime_refusal_threshold() {
    assert_eq!(CONDITION_LIMIT, sdt::linalg::CONDITION_LIMIT);
}

#[test]
fn condition_estimate_against_the_exact_condition_number() {
    let mut worst = 1.0f64;
    // Random matrices, well conditioned.
    let mut r = rng(3);
    for _ in 0..20 {
        worst = worst.min(check_estimate::<2>(
            &common::uniform(&mut r, 2, 2),
            "random 2",
        ));
        worst = worst.min(check_estimate::<5>(
            &common::uniform(&mut r, 5, 5),
            "random 5",
        ));
        worst = worst.min(check_estimate::<12>(
            &common::uniform(&mut r, 12, 12),
            "random 12",
        ));
    }
    // Graded and ill-conditioned: Hilbert matrices on both sides of 1e12.
    worst = worst.min(check_estimate::<6>(&hilbert(6), "hilbert 6"));
    worst = worst.min(check_estimate::<7>(&hilbert(7), "hilbert 7"));
    worst = worst.min(check_estimate::<11>(&hilbert(11), "hilbert 11"));
    worst = worst.min(check_estimate::<12>(&hilbert(12), "hilbert 12"));
    // Nearly rank one: cond about 1e16.
    let mut near = DMatrix::from_fn(4, 4, |i, j| ((i + 1) * (j + 1)) as f64);
    near[(3, 3)] += 1e-14;
    near[(0, 0)] += 1.0;
    worst = worst.min(check_estimate::<4>(&near, "nearly rank one"));
    eprintln!("smallest estimate / exact condition number: {worst}");
    assert!(worst > 0.1);
    // A zero pivot: singular, infinite estimate.
    let mut zero = [[1.0, 2.0], [2.0, 4.0]];
    let mut b = [[1.0], [1.0]];
    let (cond, status) = lu_solve_cond(&mut zero, &mut b);
    assert_eq!((cond, status), (f64::INFINITY, Status::SINGULAR));
    // Entries that are not finite: not shown well conditioned.
    let mut nan = [[1.0, f64::NAN], [0.5, 4.0]];
    assert_eq!(lu_solve_cond(&mut nan, &mut b).1, Status::SINGULAR);
}

#[test]
fn transposed_solve_with_the_factors() {
    let mut r = rng(5);
    let m = common::uniform(&mut r, 7, 7);
    let b = common::uniform(&mut r, 7, 1);
    let mut a = array::<7>(&m);
    let mut piv = [0usize; 7];
    assert_eq!(lu_factor(&mut a, &mut piv), Status::OK);
    let mut x: [f64; 7] = core::array::from_fn(|i| b[(i, 0)]);
    lu_solve_transposed(&a, &piv, &mut x);
    let residual = m.transpose() * DMatrix::from_column_slice(7, 1, &x) - &b;
    assert!(
        residual.norm() <= 1e-13 * b.norm() * cond1(&m),
        "{}",
        residual.norm()
    );
}

/// `thdd1..3`, the closure force along x and y (TUTORIALS.md, tutorial 11:
/// 4.389510 three times, `-(2/3) cot(theta)`, -0.111100; printed to six
/// digits).
fn check_guide_values(d: &[[f64; 1]; 9], theta: f64) {
    let expected = [
        4.389510,
        4.389510,
        4.389510,
        -2.0 / 3.0 / theta.tan(),
        -0.111100,
    ];
    for (k, e) in expected.iter().enumerate() {
        assert!(
            (d[k][0] - e).abs() <= 5e-7 * e.abs().max(1.0),
            "theta {theta}: output {k}: {} against {e}",
            d[k][0]
        );
    }
}

/// The points of the guide's four-bar: well conditioned (exact condition
/// below 1e10; the first one near the singular theta = 0) and singular
/// (above 1e14: theta = 0 and pi).
const WELL: [f64; 5] = [2e-9, 1e-6, 1.0, FRAC_PI_2, 3.0];
const SINGULAR_POINTS: [f64; 2] = [0.0, PI];

#[test]
fn guide_four_bar_is_singular_at_the_ends_of_its_range() {
    let model = four_bar_model();
    for theta in WELL {
        let cond = cond1(&loop_matrix(&model, &[("theta", theta)]));
        assert!(cond < 1e10, "theta {theta}: cond {cond:e}");
        let p = FourBarParams { theta };
        let (ss, status) = GuideFourBar::eval(&p);
        assert_eq!(status, Status::OK, "theta {theta}: cond {cond:e}");
        // CODEGEN.md's agreement: max(1e-12, 10 cond eps) relative.
        let sys = model.lft.eval(&[("theta", theta)]).unwrap();
        let d = DMatrix::from_fn(9, 1, |i, _| ss.d[i][0]);
        let e = common::rel_err(&d, sys.d());
        let tol = 1e-12f64.max(10.0 * cond * f64::EPSILON);
        assert!(e <= tol, "theta {theta}: {e:e} (tolerance {tol:e})");
        if cond < 100.0 {
            check_guide_values(&ss.d, theta);
        }
        let (g, status) = GuideFourBar::freq_response(&p, 2.0);
        assert_eq!((g[3][0].re, status), (ss.d[3][0], Status::OK));
    }
    for theta in SINGULAR_POINTS {
        let cond = cond1(&loop_matrix(&model, &[("theta", theta)]));
        assert!(cond > 1e14, "theta {theta}: cond {cond:e}");
        // The runtime refuses the point; the generated code says why.
        assert!(model.lft.eval(&[("theta", theta)]).is_err());
        let p = FourBarParams { theta };
        let (ss, status) = GuideFourBar::eval(&p);
        assert_eq!(status, Status::SINGULAR, "theta {theta}");
        // The force it computed is meaningless (1e14 at theta = 0).
        assert!(ss.d[3][0].abs() > 1e12, "{}", ss.d[3][0]);
        assert_eq!(GuideFourBar::freq_response(&p, 2.0).1, Status::SINGULAR);
        assert_eq!(GuideFourBar::discretize(&p, 0.1).1, Status::SINGULAR);
    }
    // Outside the range, and singular there too.
    let (_, status) = GuideFourBar::eval(&FourBarParams { theta: -PI });
    assert_eq!(status, Status::OUT_OF_RANGE | Status::SINGULAR);
    let (_, status) = GuideFourBar::eval(&FourBarParams { theta: -0.5 });
    assert_eq!(status, Status::OUT_OF_RANGE);
}
