//! Interconnections (append, series, parallel, feedback, star product),
//! channel selection, and the errors of malformed requests.

mod common;

use common::*;
use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt::linsys::{FeedbackSign, StateSpace};
use sdt::Error;

fn scalar(x: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, x)
}

/// `1 / (s + a)`.
fn first_order(a: f64) -> StateSpace {
    StateSpace::new(scalar(-a), scalar(1.0), scalar(1.0), scalar(0.0)).unwrap()
}

fn eye_c(n: usize) -> DMatrix<Complex64> {
    DMatrix::identity(n, n)
}

fn inv_c(m: DMatrix<Complex64>) -> DMatrix<Complex64> {
    m.try_inverse().expect("invertible at the test frequencies")
}

/// Checks `got(jw) = want(jw)` at a set of frequencies, to `tol` relative.
fn assert_same_response(
    got: &StateSpace,
    want: impl Fn(f64) -> DMatrix<Complex64>,
    w: &[f64],
    tol: f64,
    what: &str,
) {
    let fr = got.freqresp(w).unwrap();
    for (k, &wk) in w.iter().enumerate() {
        let e = rel_err_c(&fr.response[k], &want(wk));
        assert!(e < tol, "{what}: w = {wk}: relative error {e:e} > {tol:e}");
    }
}

#[test]
fn siso_feedback_moves_the_pole_to_minus_a_minus_k() {
    for (a, k) in [(1.0, 2.0), (0.3, 7.5), (-1.0, 4.0)] {
        let g = first_order(a);
        let kk = StateSpace::gain(scalar(k)).unwrap();
        // u = r - k y: 1 / (s + a + k).
        let cl = g.feedback(&kk, FeedbackSign::Negative).unwrap();
        let p = cl.poles().unwrap();
        assert_eq!(p.len(), 1);
        assert!((p[0].re + a + k).abs() < 1e-12 && p[0].im == 0.0, "{p:?}");
        let g0 = cl.dcgain().unwrap().matrix().unwrap()[(0, 0)];
        assert!((g0 - 1.0 / (a + k)).abs() < 1e-12, "{g0}");
        // u = r + k y: 1 / (s + a - k).
        let cl = g.feedback(&kk, FeedbackSign::Positive).unwrap();
        let p = cl.poles().unwrap();
        assert!((p[0].re + a - k).abs() < 1e-12, "{p:?}");
    }
}

#[test]
fn dynamic_siso_feedback_has_the_closed_form_characteristic_polynomial() {
    // G = 1/(s + 1), H = 2/(s + 3): 1 + G H = 0 <=> (s + 1)(s + 3) + 2 = 0,
    // s^2 + 4 s + 5 = 0, s = -2 ± j.
    let g = first_order(1.0);
    let h = first_order(3.0).scaled(2.0).unwrap();
    let cl = g.feedback(&h, FeedbackSign::Negative).unwrap();
    let p = cl.poles().unwrap();
    let want = [Complex64::new(-2.0, 1.0), Complex64::new(-2.0, -1.0)];
    assert!(match_distance(&p, &want) < 1e-12, "{p:?}");
}

#[test]
fn mimo_feedback_equals_the_closed_loop_formula() {
    let mut r = rng(21);
    // Plant with feed-through (an algebraic loop to close), dynamic controller.
    let g = random_stable(&mut r, 6, 3, 2);
    let k = random_stable(&mut r, 4, 2, 3).scaled(0.3).unwrap();
    let w = random_frequencies(&mut r, 1e-2, 1e2, 12);
    // u = r - K y, y = G u: y = (I + G K)^-1 G r.
    let cl = g.feedback(&k, FeedbackSign::Negative).unwrap();
    assert_eq!((cl.nx(), cl.nu(), cl.ny()), (10, 3, 2));
    assert_eq!(cl.inputs(), g.inputs());
    assert_eq!(cl.outputs(), g.outputs());
    let want = |wk: f64| {
        let (gj, kj) = (dense_response(&g, wk), dense_response(&k, wk));
        inv_c(eye_c(2) + &gj * &kj) * gj
    };
    assert_same_response(&cl, want, &w, 1e-10, "negative feedback");
    // u = r + K y: y = (I - G K)^-1 G r.
    let cl = g.feedback(&k, FeedbackSign::Positive).unwrap();
    let want = |wk: f64| {
        let (gj, kj) = (dense_response(&g, wk), dense_response(&k, wk));
        inv_c(eye_c(2) - &gj * &kj) * gj
    };
    assert_same_response(&cl, want, &w, 1e-10, "positive feedback");
}

#[test]
fn series_is_the_product_and_parallel_the_sum() {
    let mut r = rng(22);
    let g1 = random_stable(&mut r, 5, 3, 4);
    let g2 = random_stable(&mut r, 3, 4, 2);
    let w = random_frequencies(&mut r, 1e-2, 1e2, 12);
    let s = g1.series(&g2).unwrap();
    assert_eq!((s.nx(), s.nu(), s.ny()), (8, 3, 2));
    assert_eq!(s.inputs(), g1.inputs());
    assert_eq!(s.outputs(), g2.outputs());
    let want = |wk: f64| dense_response(&g2, wk) * dense_response(&g1, wk);
    assert_same_response(&s, want, &w, 1e-12, "series");

    let g3 = random_stable(&mut r, 4, 3, 4);
    let p = g1.parallel(&g3).unwrap();
    assert_eq!((p.nx(), p.nu(), p.ny()), (9, 3, 4));
    let want = |wk: f64| dense_response(&g1, wk) + dense_response(&g3, wk);
    assert_same_response(&p, want, &w, 1e-12, "parallel");
    // A model minus itself (via a -1 scaling) is zero at every frequency.
    let zero = g1.parallel(&g1.scaled(-1.0).unwrap()).unwrap();
    for g in zero.freqresp(&w).unwrap().response {
        assert!(fro(&g) < 1e-13, "G - G = {g}");
    }
}

#[test]
fn append_is_block_diagonal() {
    let mut r = rng(23);
    let g1 = random_stable(&mut r, 3, 2, 3);
    let g2 = random_stable(&mut r, 4, 3, 1);
    let a = g1.append(&g2).unwrap();
    assert_eq!((a.nx(), a.nu(), a.ny()), (7, 5, 4));
    // Exactly block diagonal, in every matrix.
    let blocks = [
        (a.a(), g1.a(), g2.a()),
        (a.b(), g1.b(), g2.b()),
        (a.c(), g1.c(), g2.c()),
        (a.d(), g1.d(), g2.d()),
    ];
    for (m, m1, m2) in blocks {
        let (r1, c1) = m1.shape();
        assert_eq!(m.view((0, 0), m1.shape()), m1.view((0, 0), m1.shape()));
        assert_eq!(m.view((r1, c1), m2.shape()), m2.view((0, 0), m2.shape()));
        assert!(m.view((0, c1), (r1, m2.ncols())).iter().all(|&x| x == 0.0));
        assert!(m.view((r1, 0), (m2.nrows(), c1)).iter().all(|&x| x == 0.0));
    }
    let names: Vec<&str> = g1
        .inputs()
        .iter()
        .chain(g2.inputs())
        .map(String::as_str)
        .collect();
    assert_eq!(a.inputs(), names.as_slice());
}

/// `F_l(P, K) = P11 + P12 K (I - P22 K)^-1 P21` and its Redheffer extension
/// with lower channels `[y; w2] -> [u; z2]`, computed from the loop equations
/// at one frequency: `y = P21 w + P22 u`, `u = K11 y + K12 w2`, so
/// `(I - K11 P22) u = K11 P21 w + K12 w2`, then `z = P11 w + P12 u`,
/// `z2 = K21 y + K22 w2`.
fn redheffer(
    p: &DMatrix<Complex64>,
    k: &DMatrix<Complex64>,
    n_down: usize,
    n_up: usize,
) -> DMatrix<Complex64> {
    let (pz, pw) = (p.nrows() - n_down, p.ncols() - n_up);
    let (kz, kw) = (k.nrows() - n_up, k.ncols() - n_down);
    let p11 = p.view((0, 0), (pz, pw));
    let p12 = p.view((0, pw), (pz, n_up));
    let p21 = p.view((pz, 0), (n_down, pw));
    let p22 = p.view((pz, pw), (n_down, n_up));
    let k11 = k.view((0, 0), (n_up, n_down));
    let k12 = k.view((0, n_down), (n_up, kw));
    let k21 = k.view((n_up, 0), (kz, n_down));
    let k22 = k.view((n_up, n_down), (kz, kw));
    let l = inv_c(eye_c(n_up) - k11 * p22);
    // u = U_w w + U_w2 w2, y = Y_w w + Y_w2 w2
    let u_w = &l * k11 * p21;
    let u_w2 = &l * k12;
    let y_w = p21 + p22 * &u_w;
    let y_w2 = p22 * &u_w2;
    let mut out = DMatrix::zeros(pz + kz, pw + kw);
    out.view_mut((0, 0), (pz, pw))
        .copy_from(&(p11 + p12 * &u_w));
    out.view_mut((0, pw), (pz, kw)).copy_from(&(p12 * &u_w2));
    out.view_mut((pz, 0), (kz, pw)).copy_from(&(k21 * &y_w));
    out.view_mut((pz, pw), (kz, kw))
        .copy_from(&(k21 * &y_w2 + k22));
    out
}

#[test]
fn star_product_is_the_lower_lft() {
    let mut r = rng(24);
    // P: inputs [w (3); u (2)], outputs [z (2); y (4)]; K: 4 -> 2.
    let p = random_stable(&mut r, 6, 5, 6);
    let k = random_stable(&mut r, 3, 4, 2).scaled(0.4).unwrap();
    let w = random_frequencies(&mut r, 1e-2, 1e2, 12);
    let fl = p.star(&k, 4, 2).unwrap();
    assert_eq!((fl.nx(), fl.nu(), fl.ny()), (9, 3, 2));
    assert_eq!(fl.inputs(), &p.inputs()[..3]);
    assert_eq!(fl.outputs(), &p.outputs()[..2]);
    let want = |wk: f64| {
        let (pj, kj) = (dense_response(&p, wk), dense_response(&k, wk));
        let (p11, p12) = (pj.view((0, 0), (2, 3)), pj.view((0, 3), (2, 2)));
        let (p21, p22) = (pj.view((2, 0), (4, 3)), pj.view((2, 3), (4, 2)));
        // F_l = P11 + P12 K (I - P22 K)^-1 P21
        p11 + p12 * &kj * inv_c(eye_c(4) - p22 * &kj) * p21
    };
    assert_same_response(&fl, want, &w, 1e-10, "lower LFT");
}

#[test]
fn star_product_with_channels_left_on_both_sides() {
    let mut r = rng(25);
    // upper: [w1 (2); u (3)] -> [z1 (3); y (2)]; lower: [y (2); w2 (2)] -> [u (3); z2 (1)].
    let upper = random_stable(&mut r, 5, 5, 5);
    let lower = random_stable(&mut r, 4, 4, 4).scaled(0.4).unwrap();
    let w = random_frequencies(&mut r, 1e-2, 1e2, 12);
    let s = upper.star(&lower, 2, 3).unwrap();
    assert_eq!((s.nx(), s.nu(), s.ny()), (9, 4, 4));
    let names: Vec<String> = upper.inputs()[..2]
        .iter()
        .chain(&lower.inputs()[2..])
        .cloned()
        .collect();
    assert_eq!(s.inputs(), names.as_slice());
    let want = |wk: f64| {
        redheffer(
            &dense_response(&upper, wk),
            &dense_response(&lower, wk),
            2,
            3,
        )
    };
    assert_same_response(&s, want, &w, 1e-10, "star product");
    // Too many connections is a dimension error.
    assert!(matches!(
        upper.star(&lower, 6, 1).unwrap_err(),
        Error::Dimension { .. }
    ));
    assert!(matches!(
        upper.star(&lower, 1, 5).unwrap_err(),
        Error::Dimension { .. }
    ));
}

fn named_model() -> StateSpace {
    let mut r = rng(26);
    let g = random_stable(&mut r, 3, 3, 2);
    g.renamed(
        vec!["Fx".into(), "Fy".into(), "Tz".into()],
        vec!["ax".into(), "wz".into()],
    )
    .unwrap()
}

#[test]
fn selection_by_name_and_reordering() {
    let g = named_model();
    let s = g.select_named(&["Tz", "Fx"], &["wz"]).unwrap();
    assert_eq!(s.inputs(), ["Tz", "Fx"]);
    assert_eq!(s.outputs(), ["wz"]);
    assert_eq!(s, g.select(&[2, 0], &[1]).unwrap());
    // The selected columns and rows, in the order asked.
    assert_eq!(s.a(), g.a());
    assert_eq!(s.b().column(0), g.b().column(2));
    assert_eq!(s.b().column(1), g.b().column(0));
    assert_eq!(s.c().row(0), g.c().row(1));
    assert_eq!(s.d()[(0, 0)], g.d()[(1, 2)]);
    assert_eq!(s.d()[(0, 1)], g.d()[(1, 0)]);
    // Channels may be repeated (a duplicated input is the same signal twice).
    let rep = g.select(&[1, 1], &[0, 1, 0]).unwrap();
    assert_eq!(rep.inputs(), ["Fy", "Fy"]);
    assert_eq!(rep.outputs(), ["ax", "wz", "ax"]);
    assert_eq!(rep.d()[(2, 1)], g.d()[(0, 1)]);
    // Index lookups.
    assert_eq!(g.input_index("Fy").unwrap(), 1);
    assert_eq!(g.output_index("wz").unwrap(), 1);
}

#[test]
fn unknown_ambiguous_and_out_of_range_channels_are_errors() {
    let g = named_model();
    match g.select_named(&["Fz"], &["ax"]).unwrap_err() {
        Error::UnknownChannel {
            side,
            name,
            available,
            hint,
        } => {
            assert_eq!((side, name.as_str()), ("input", "Fz"));
            assert_eq!(available, "Fx, Fy, Tz");
            // One edit from `Fx` and from `Fy`: the first listed is suggested.
            assert_eq!(hint, "; did you mean `Fx`?");
        }
        e => panic!("expected UnknownChannel, got {e:?}"),
    }
    match g.select_named(&["Fx"], &["az"]).unwrap_err() {
        Error::UnknownChannel { side, .. } => assert_eq!(side, "output"),
        e => panic!("expected UnknownChannel, got {e:?}"),
    }
    let dup = g
        .clone()
        .renamed(
            vec!["F".into(), "T".into(), "F".into()],
            vec!["a".into(), "a".into()],
        )
        .unwrap();
    match dup.select_named(&["F"], &["a"]).unwrap_err() {
        Error::AmbiguousChannel {
            side,
            name,
            indices,
        } => {
            assert_eq!((side, name.as_str(), indices), ("input", "F", vec![0, 2]));
        }
        e => panic!("expected AmbiguousChannel, got {e:?}"),
    }
    match dup.output_index("a").unwrap_err() {
        Error::AmbiguousChannel { side, indices, .. } => {
            assert_eq!((side, indices), ("output", vec![0, 1]))
        }
        e => panic!("expected AmbiguousChannel, got {e:?}"),
    }
    // "T" is unique even though other names repeat.
    assert_eq!(dup.input_index("T").unwrap(), 1);
    assert_eq!(
        g.select(&[0, 3], &[0]).unwrap_err(),
        Error::ChannelIndex {
            side: "input",
            index: 3,
            count: 3
        }
    );
    assert_eq!(
        g.select(&[0], &[2]).unwrap_err(),
        Error::ChannelIndex {
            side: "output",
            index: 2,
            count: 2
        }
    );
}

#[test]
fn dimension_mismatches_are_errors() {
    let z = DMatrix::<f64>::zeros;
    // A not square; B, C, D of the wrong sizes.
    for (a, b, c, d) in [
        (z(2, 3), z(2, 1), z(1, 2), z(1, 1)),
        (z(2, 2), z(3, 1), z(1, 2), z(1, 1)),
        (z(2, 2), z(2, 1), z(1, 3), z(1, 1)),
        (z(2, 2), z(2, 1), z(1, 2), z(2, 1)),
        (z(2, 2), z(2, 1), z(1, 2), z(1, 2)),
    ] {
        let err = StateSpace::new(a, b, c, d).unwrap_err();
        assert!(matches!(err, Error::Dimension { .. }), "{err:?}");
    }
    // Names that do not match the matrices.
    let err = StateSpace::with_names(
        z(1, 1),
        z(1, 2),
        z(1, 1),
        z(1, 2),
        vec!["u".into()],
        vec!["y".into()],
    )
    .unwrap_err();
    assert!(matches!(err, Error::Dimension { .. }), "{err:?}");
    let g = named_model(); // 3 in, 2 out
    assert!(matches!(
        g.clone()
            .renamed(vec!["a".into()], vec!["b".into(), "c".into()]),
        Err(Error::Dimension { .. })
    ));
    let h = StateSpace::gain(z(2, 2)).unwrap(); // 2 in, 2 out
    let mismatched = [
        ("series: 2 outputs into 3 inputs", h.series(&g)),
        ("parallel: 3 vs 2 inputs", g.parallel(&h)),
        (
            "feedback: the controller gives 2 signals, the plant takes 3",
            g.feedback(&h, FeedbackSign::Negative),
        ),
        (
            "feedback: the plant gives 2 signals, the controller takes 3",
            h.feedback(&g, FeedbackSign::Positive),
        ),
    ];
    for (what, result) in mismatched {
        assert!(
            matches!(result, Err(Error::Dimension { .. })),
            "{what}: {result:?}"
        );
    }
    // The matching case goes through: 2 outputs into 2 inputs.
    assert!(g.series(&h).is_ok());
}

#[test]
fn non_finite_entries_are_errors() {
    let z = DMatrix::<f64>::zeros;
    let cases = [
        ("A", 1, 0, f64::NAN),
        ("B", 0, 1, f64::INFINITY),
        ("C", 1, 1, f64::NEG_INFINITY),
        ("D", 1, 0, f64::NAN),
    ];
    for (which, row, col, value) in cases {
        let (mut a, mut b, mut c, mut d) = (z(2, 2), z(2, 2), z(2, 2), z(2, 2));
        let m = match which {
            "A" => &mut a,
            "B" => &mut b,
            "C" => &mut c,
            _ => &mut d,
        };
        m[(row, col)] = value;
        match StateSpace::new(a, b, c, d).unwrap_err() {
            Error::NonFinite {
                matrix,
                row: r,
                col: k,
                value: v,
                ..
            } => {
                assert_eq!((matrix, r, k), (which, row, col));
                assert!(v.is_nan() == value.is_nan() && (v.is_nan() || v == value));
            }
            e => panic!("expected NonFinite, got {e:?}"),
        }
    }
    let g = StateSpace::gain(DMatrix::identity(2, 2)).unwrap();
    assert!(matches!(g.scaled(f64::NAN), Err(Error::Numerical { .. })));
    assert!(matches!(
        g.freqresp(&[1.0, f64::INFINITY]),
        Err(Error::Argument { .. })
    ));
}

#[test]
fn empty_systems_are_errors() {
    let z = DMatrix::<f64>::zeros;
    // No input, no output, nothing at all.
    for (b, c, d) in [
        (z(2, 0), z(1, 2), z(1, 0)),
        (z(2, 1), z(0, 2), z(0, 1)),
        (z(2, 0), z(0, 2), z(0, 0)),
    ] {
        let err = StateSpace::new(z(2, 2), b, c, d).unwrap_err();
        assert!(matches!(err, Error::Empty { .. }), "{err:?}");
    }
    assert!(matches!(
        StateSpace::gain(z(0, 3)).unwrap_err(),
        Error::Empty { .. }
    ));
    let g = named_model();
    assert!(matches!(g.select(&[], &[0]), Err(Error::Empty { .. })));
    assert!(matches!(
        g.select_named(&["Fx"], &[]),
        Err(Error::Empty { .. })
    ));
    // A star product that connects every channel leaves no input or output.
    let p = StateSpace::gain(DMatrix::from_element(1, 1, 0.5)).unwrap();
    assert!(matches!(p.star(&p, 1, 1), Err(Error::Empty { .. })));
}
