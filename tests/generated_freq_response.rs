//! The frequency-response kernel of the generated code
//! (`sdt::generated::FreqResponse`) against a dense complex solve of
//! `(j w I - A) X = B` at every frequency, on the structures that make a
//! block-diagonal (modal) evaluation hard: complex pairs in a random basis,
//! exactly repeated modes, Jordan blocks of rigid-body modes, real poles.
//! Both preparations are checked: the block-diagonal one
//! (`FreqResponse::new`) and the Hessenberg one (`FreqResponse::hessenberg`).

mod common;

use common::{dense_response, fixed, in_random_basis, log_frequencies, mode, rel_err_c, rng};
use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt::generated::{FreqResponse, StateSpace as Fixed, Status};
use sdt::StateSpace;

/// Relative error allowed at every frequency (Frobenius norm of the error
/// over that of the response).
const TOL: f64 = 1e-10;

/// Worst relative error of both preparations over `w`, and the groups
/// (count, largest) of the block-diagonal one.
fn worst<const N: usize, const U: usize, const Y: usize>(
    sys: &StateSpace,
    w: &[f64],
) -> (f64, (usize, usize)) {
    let f = fixed::<N, U, Y>(sys);
    let mut modal = FreqResponse::new(&f);
    let mut hess = FreqResponse::hessenberg(&f);
    let mut out = [[Complex64::new(0.0, 0.0); U]; Y];
    let mut worst = 0.0f64;
    for &wk in w {
        let reference = dense_response(sys, wk);
        for prepared in [&mut modal, &mut hess] {
            assert_eq!(prepared.eval(wk, &mut out), Status::OK, "w = {wk}");
            let g = DMatrix::from_fn(Y, U, |i, j| out[i][j]);
            worst = worst.max(rel_err_c(&g, &reference));
        }
    }
    (worst, modal.groups())
}

#[test]
fn lightly_damped_modes_split_into_two_state_groups() {
    let blocks: Vec<_> = (0..22)
        .map(|k| mode(1.0 * 100f64.powf(k as f64 / 21.0), 0.005))
        .collect();
    let sys = in_random_basis(1, &blocks, 8, 6);
    let w = log_frequencies(0.1, 1e3, 400);
    let (err, groups) = worst::<44, 8, 6>(&sys, &w);
    assert!(err < TOL, "relative error {err:e}");
    assert_eq!(groups, (22, 2), "every mode its own group");
}

#[test]
fn random_stable_model() {
    let mut r = rng(7);
    let sys = common::random_stable(&mut r, 30, 4, 3);
    let w = log_frequencies(1e-3, 1e3, 300);
    let (err, groups) = worst::<30, 4, 3>(&sys, &w);
    assert!(err < TOL, "relative error {err:e}");
    assert!(groups.0 >= 10, "groups {groups:?}");
}

#[test]
fn exactly_repeated_modes_of_identical_appendages() {
    // Two identical panels: every mode twice, as on a symmetric spacecraft.
    let mut blocks = Vec::new();
    for w in [2.0, 5.0, 11.0, 30.0] {
        blocks.push(mode(w, 0.003));
        blocks.push(mode(w, 0.003));
    }
    let sys = in_random_basis(3, &blocks, 5, 4);
    let w = log_frequencies(0.1, 300.0, 400);
    let (err, groups) = worst::<16, 5, 4>(&sys, &w);
    assert!(err < TOL, "relative error {err:e} (groups {groups:?})");
}

#[test]
fn rigid_body_jordan_blocks_and_real_poles() {
    // Three double integrators (rigid-body modes seen in position), two real
    // poles, a slow overdamped pair (two real poles in one 2x2 block) and
    // flexible modes.
    let integrator = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let mut blocks = vec![integrator.clone(), integrator.clone(), integrator];
    blocks.push(DMatrix::from_element(1, 1, -0.5));
    blocks.push(DMatrix::from_element(1, 1, -40.0));
    blocks.push(mode(0.3, 2.0));
    for w in [1.5, 4.0, 9.0] {
        blocks.push(mode(w, 0.01));
    }
    let sys = in_random_basis(5, &blocks, 6, 6);
    let w = log_frequencies(0.01, 100.0, 300);
    let (err, groups) = worst::<16, 6, 6>(&sys, &w);
    assert!(err < TOL, "relative error {err:e} (groups {groups:?})");
}

#[test]
fn pole_on_the_axis_is_reported() {
    let sys = in_random_basis(9, &[mode(3.0, 0.0), mode(7.0, 0.02)], 2, 2);
    let f = fixed::<4, 2, 2>(&sys);
    let mut out = [[Complex64::new(0.0, 0.0); 2]; 2];
    // j w at the undamped pole: the pivot is numerically zero (the response
    // may still be finite, rounding keeps it off the pole).
    assert!(FreqResponse::new(&f)
        .eval(3.0, &mut out)
        .contains(Status::SINGULAR));
    assert!(FreqResponse::hessenberg(&f)
        .eval(3.0, &mut out)
        .contains(Status::SINGULAR));
    // A frequency that is not finite is a bad argument: nothing is written.
    let before = out;
    for w in [f64::NAN, f64::INFINITY] {
        assert_eq!(
            FreqResponse::new(&f).eval(w, &mut out),
            Status::BAD_ARGUMENT
        );
    }
    assert_eq!(out, before);
    assert_eq!(FreqResponse::new(&f).eval(2.0, &mut out), Status::OK);
}

#[test]
fn static_and_one_state_models() {
    let d = Fixed::<0, 2, 1> {
        a: [],
        b: [],
        c: [[]],
        d: [[1.5, -2.0]],
    };
    let mut out = [[Complex64::new(0.0, 0.0); 2]; 1];
    assert_eq!(FreqResponse::new(&d).eval(1.0, &mut out), Status::OK);
    assert_eq!(
        out[0],
        [Complex64::new(1.5, 0.0), Complex64::new(-2.0, 0.0)]
    );
    // 1 / (s + 2) at s = 2j: (2 - 2j) / 8.
    let one = Fixed::<1, 1, 1> {
        a: [[-2.0]],
        b: [[1.0]],
        c: [[1.0]],
        d: [[0.0]],
    };
    let mut out = [[Complex64::new(0.0, 0.0); 1]; 1];
    for mut prepared in [FreqResponse::new(&one), FreqResponse::hessenberg(&one)] {
        assert_eq!(prepared.eval(2.0, &mut out), Status::OK);
        assert!((out[0][0] - Complex64::new(0.25, -0.25)).norm() < 1e-16);
    }
    // 1 / ((s + 1)(s + 3)) at s = 1j: 1 / (2 + 4j) = (2 - 4j) / 20.
    let two = Fixed::<2, 1, 1> {
        a: [[0.0, 1.0], [-3.0, -4.0]],
        b: [[0.0], [1.0]],
        c: [[1.0, 0.0]],
        d: [[0.0]],
    };
    for mut prepared in [FreqResponse::new(&two), FreqResponse::hessenberg(&two)] {
        assert_eq!(prepared.eval(1.0, &mut out), Status::OK);
        assert!((out[0][0] - Complex64::new(0.1, -0.2)).norm() < 1e-16);
    }
    // A model that is not finite is reported, not returned as OK: its
    // pivots are NaN (singular) and so is the response.
    let mut nan = two;
    nan.a[1][0] = f64::NAN;
    for mut prepared in [FreqResponse::new(&nan), FreqResponse::hessenberg(&nan)] {
        assert_eq!(
            prepared.eval(1.0, &mut out),
            Status::SINGULAR | Status::NOT_FINITE
        );
    }
}
