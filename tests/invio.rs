//! Channel inversion `invio` (BLOCKS.md section 4).

mod common;

use common::*;
use nalgebra::DMatrix;
use num_complex::Complex64;
use rand::seq::SliceRandom;
use rand::Rng;
use sdt::linalg::CONDITION_LIMIT;
use sdt::linsys::StateSpace;
use sdt::Error;

/// A random square model whose every principal block of `D` is invertible
/// and well conditioned: `D = 3 I + E`, `|E_ij| <= 0.5`, so for `m <= 5`
/// channels each principal block is strictly diagonally dominant (off-diagonal
/// row sums `<= 2 < 3`), with condition number at most `(3 + 2) / (3 - 2) = 5`.
fn random_square(rng: &mut rand::rngs::StdRng, n: usize, m: usize) -> StateSpace {
    assert!(m <= 5);
    let mut d = uniform(rng, m, m) * 0.5;
    for i in 0..m {
        d[(i, i)] += 3.0;
    }
    let inputs = (0..m).map(|i| format!("in{i}")).collect();
    let outputs = (0..m).map(|i| format!("out{i}")).collect();
    StateSpace::with_names(
        stable_a(rng, n, 0.1),
        uniform(rng, n, m),
        uniform(rng, m, n),
        d,
        inputs,
        outputs,
    )
    .unwrap()
}

/// A random non-empty subset of `0..m`, in random order.
fn random_subset(rng: &mut rand::rngs::StdRng, m: usize) -> Vec<usize> {
    let mut all: Vec<usize> = (0..m).collect();
    all.shuffle(rng);
    let k = rng.gen_range(1..=m);
    all.truncate(k);
    all
}

fn assert_close(got: &DMatrix<f64>, want: &DMatrix<f64>, tol: f64, what: &str) {
    let e = rel_err(got, want);
    assert!(e <= tol, "{what}: relative error {e:e} > {tol:e}");
}

#[test]
fn inverting_twice_is_the_identity() {
    let mut r = rng(11);
    for trial in 0..40 {
        let n = r.gen_range(0..12);
        let m = r.gen_range(1..=5);
        let g = random_square(&mut r, n, m);
        let idx = random_subset(&mut r, m);
        let h = g.invio(&idx).unwrap();
        // The channel list may be given in another order the second time.
        let mut idx2 = idx.clone();
        idx2.shuffle(&mut r);
        let back = h.invio(&idx2).unwrap();
        let what = format!("trial {trial}: n = {n}, m = {m}, channels {idx:?}");
        if n > 0 {
            assert_close(back.a(), g.a(), 1e-12, &format!("{what}, A"));
            assert_close(back.b(), g.b(), 1e-12, &format!("{what}, B"));
            assert_close(back.c(), g.c(), 1e-12, &format!("{what}, C"));
        }
        assert_close(back.d(), g.d(), 1e-12, &format!("{what}, D"));
        assert_eq!(back.inputs(), g.inputs(), "{what}");
        assert_eq!(back.outputs(), g.outputs(), "{what}");
    }
}

#[test]
fn inverted_channel_names_swap_and_the_others_stay() {
    let mut r = rng(12);
    let g = random_square(&mut r, 4, 5);
    let h = g.invio(&[3, 1]).unwrap();
    assert_eq!(h.inputs(), ["in0", "out1", "in2", "out3", "in4"]);
    assert_eq!(h.outputs(), ["out0", "in1", "out2", "in3", "out4"]);
    let back = h.invio(&[1, 3]).unwrap();
    assert_eq!(back.inputs(), g.inputs());
    assert_eq!(back.outputs(), g.outputs());
}

#[test]
fn matrices_follow_the_formula_of_the_spec() {
    // A' = A - B2 D22^-1 C2 and D'22 = D22^-1 for one channel, by hand.
    let mut r = rng(13);
    let g = random_square(&mut r, 3, 2);
    let h = g.invio(&[1]).unwrap();
    let d22 = g.d()[(1, 1)];
    let a_want = g.a() - g.b().column(1) * g.c().row(1) / d22;
    assert_close(h.a(), &a_want, 1e-14, "A'");
    assert!((h.d()[(1, 1)] - 1.0 / d22).abs() < 1e-15);
    assert!((h.d()[(1, 0)] + g.d()[(1, 0)] / d22).abs() < 1e-15);
    assert!((h.d()[(0, 1)] - g.d()[(0, 1)] / d22).abs() < 1e-15);
    let d11 = g.d()[(0, 0)] - g.d()[(0, 1)] * g.d()[(1, 0)] / d22;
    assert!((h.d()[(0, 0)] - d11).abs() < 1e-15);
}

/// The algebraic inversion of `G(jw)` on the channels `idx`: with
/// `y1 = G11 u1 + G12 u2`, `y2 = G21 u1 + G22 u2` solved for `u2`,
/// `[y1; u2] = [[G11 - G12 G22^-1 G21, G12 G22^-1], [-G22^-1 G21, G22^-1]] [u1; y2]`,
/// each channel at its original position.
fn inverted_transfer(g: &DMatrix<Complex64>, idx: &[usize]) -> DMatrix<Complex64> {
    let m = g.nrows();
    let i2: Vec<usize> = idx.to_vec();
    let i1: Vec<usize> = (0..m).filter(|i| !idx.contains(i)).collect();
    let sub = |r: &[usize], c: &[usize]| DMatrix::from_fn(r.len(), c.len(), |i, j| g[(r[i], c[j])]);
    let g22_inv = sub(&i2, &i2).try_inverse().expect("G22(jw) invertible");
    let (g11, g12, g21) = (sub(&i1, &i1), sub(&i1, &i2), sub(&i2, &i1));
    let h11 = &g11 - &g12 * &g22_inv * &g21;
    let h12 = &g12 * &g22_inv;
    let h21 = -(&g22_inv * &g21);
    let mut h = DMatrix::zeros(m, m);
    for (a, &i) in i1.iter().enumerate() {
        for (b, &j) in i1.iter().enumerate() {
            h[(i, j)] = h11[(a, b)];
        }
        for (b, &j) in i2.iter().enumerate() {
            h[(i, j)] = h12[(a, b)];
        }
    }
    for (a, &i) in i2.iter().enumerate() {
        for (b, &j) in i1.iter().enumerate() {
            h[(i, j)] = h21[(a, b)];
        }
        for (b, &j) in i2.iter().enumerate() {
            h[(i, j)] = g22_inv[(a, b)];
        }
    }
    h
}

#[test]
fn inverted_transfer_is_the_algebraic_inversion() {
    let mut r = rng(14);
    for trial in 0..20 {
        let n = r.gen_range(1..10);
        let m = r.gen_range(2..=5);
        let g = random_square(&mut r, n, m);
        // Half the trials invert one channel (the case of the spec), half a random subset.
        let idx = if trial % 2 == 0 {
            vec![r.gen_range(0..m)]
        } else {
            random_subset(&mut r, m)
        };
        let h = g.invio(&idx).unwrap();
        let w = random_frequencies(&mut r, 1e-2, 1e2, 8);
        for &wk in &w {
            let want = inverted_transfer(&dense_response(&g, wk), &idx);
            let got = dense_response(&h, wk);
            let e = rel_err_c(&got, &want);
            assert!(
                e < 1e-10,
                "trial {trial}: channels {idx:?}, w = {wk}: relative error {e:e}"
            );
        }
    }
}

#[test]
fn singular_feedthrough_names_the_channels_and_the_condition() {
    let mut r = rng(15);
    let base = random_square(&mut r, 3, 4);
    // Channel 1 has no feed-through at all.
    let mut d = base.d().clone();
    d[(1, 1)] = 0.0;
    let g = StateSpace::with_names(
        base.a().clone(),
        base.b().clone(),
        base.c().clone(),
        d.clone(),
        base.inputs().to_vec(),
        base.outputs().to_vec(),
    )
    .unwrap();
    match g.invio(&[1]).unwrap_err() {
        Error::Singular {
            context,
            channels,
            cond,
        } => {
            assert_eq!(context, "invio");
            assert_eq!(channels, vec!["in1 -> out1".to_string()]);
            assert!(cond.is_infinite(), "cond {cond}");
        }
        other => panic!("expected Error::Singular, got {other:?}"),
    }
    // Channels 0 and 2 with a rank-one block [[1, 2], [2, 4]].
    let mut d2 = base.d().clone();
    d2[(0, 0)] = 1.0;
    d2[(0, 2)] = 2.0;
    d2[(2, 0)] = 2.0;
    d2[(2, 2)] = 4.0;
    let g2 = StateSpace::with_names(
        base.a().clone(),
        base.b().clone(),
        base.c().clone(),
        d2,
        base.inputs().to_vec(),
        base.outputs().to_vec(),
    )
    .unwrap();
    let err = g2.invio(&[2, 0]).unwrap_err();
    let text = err.to_string();
    match err {
        Error::Singular { channels, cond, .. } => {
            assert_eq!(channels, vec!["in0 -> out0", "in2 -> out2"]);
            assert!(cond > CONDITION_LIMIT, "cond {cond:e}");
        }
        other => panic!("expected Error::Singular, got {other:?}"),
    }
    assert!(
        text.contains("in0 -> out0") && text.contains("condition number"),
        "{text}"
    );
    // Nearly singular: [[1, 1], [1, 1 + 1e-14]] has condition number about 4e14,
    // reported as a finite number above the limit.
    let mut d3 = base.d().clone();
    d3[(0, 0)] = 1.0;
    d3[(0, 1)] = 1.0;
    d3[(1, 0)] = 1.0;
    d3[(1, 1)] = 1.0 + 1e-14;
    let g3 = StateSpace::new(base.a().clone(), base.b().clone(), base.c().clone(), d3).unwrap();
    match g3.invio(&[0, 1]).unwrap_err() {
        Error::Singular { channels, cond, .. } => {
            assert_eq!(channels, vec!["u(1) -> y(1)", "u(2) -> y(2)"]);
            assert!(
                cond.is_finite() && cond > 1e14 && cond < 1e15,
                "cond {cond:e}"
            );
        }
        other => panic!("expected Error::Singular, got {other:?}"),
    }
    // The same block without the near-singularity inverts.
    assert!(g3.invio(&[2, 3]).is_ok());
}

#[test]
fn bad_channel_lists_are_errors() {
    let mut r = rng(16);
    let g = random_square(&mut r, 2, 3);
    assert!(matches!(
        g.invio(&[3]).unwrap_err(),
        Error::ChannelIndex {
            index: 3,
            count: 3,
            ..
        }
    ));
    assert!(matches!(
        g.invio(&[1, 1]).unwrap_err(),
        Error::Dimension { .. }
    ));
    // The empty list changes nothing.
    assert_eq!(g.invio(&[]).unwrap(), g);
}
