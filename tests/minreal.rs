//! Minimal realisation on constructed non-minimal models, static gain with
//! integrators seen by some channels only, and the damping table.

mod common;

use common::*;
use nalgebra::DMatrix;
use num_complex::Complex64;
use rand::rngs::StdRng;
use sdt::linsys::StateSpace;

/// A real matrix with the given eigenvalues (real ones, and complex ones
/// given once with positive imaginary part, standing for the conjugate pair
/// too), made non-normal by a random similarity of condition number <= 4.
fn with_eigenvalues(rng: &mut StdRng, real: &[f64], pairs: &[(f64, f64)]) -> DMatrix<f64> {
    let n = real.len() + 2 * pairs.len();
    let mut j = DMatrix::zeros(n, n);
    for (i, &l) in real.iter().enumerate() {
        j[(i, i)] = l;
    }
    for (p, &(s, w)) in pairs.iter().enumerate() {
        let i = real.len() + 2 * p;
        j[(i, i)] = s;
        j[(i + 1, i + 1)] = s;
        j[(i, i + 1)] = w;
        j[(i + 1, i)] = -w;
    }
    let v = well_conditioned(rng, n);
    let v_inv = v.clone().try_inverse().unwrap();
    v * j * v_inv
}

fn eigen_list(real: &[f64], pairs: &[(f64, f64)]) -> Vec<Complex64> {
    let mut out: Vec<Complex64> = real.iter().map(|&l| Complex64::new(l, 0.0)).collect();
    for &(s, w) in pairs {
        out.push(Complex64::new(s, w));
        out.push(Complex64::new(s, -w));
    }
    out
}

struct Case {
    /// The minimal model the transfer comes from.
    minimal: StateSpace,
    /// The same transfer with `k` uncontrollable and `m` unobservable states,
    /// hidden by a change of coordinates.
    hidden: StateSpace,
    /// Eigenvalues of the uncontrollable and unobservable blocks.
    hidden_poles: Vec<Complex64>,
    /// The same model before the change of coordinates (Kalman form).
    kalman: StateSpace,
}

/// `x = [x0; xu; xo]`:
/// `A = [[A0, A0u, 0], [0, Au, 0], [Ao0, Aou, Ao]]`, `B = [B0; 0; Bo]`,
/// `C = [C0, Cu, 0]`: `xu` is never excited (zero input rows, driven only by
/// itself), `xo` is never seen (zero output columns, feeds neither `x0` nor
/// `xu`); the transfer is that of `(A0, B0, C0, D0)`. Then `x = T x~` with
/// `T` orthogonal or a general well-conditioned matrix.
fn non_minimal(
    rng: &mut StdRng,
    (n0, nu, ny): (usize, usize, usize),
    uncontrollable: (&[f64], &[(f64, f64)]),
    unobservable: (&[f64], &[(f64, f64)]),
    orthogonal_t: bool,
) -> Case {
    let minimal = random_stable(rng, n0, nu, ny);
    let au = with_eigenvalues(rng, uncontrollable.0, uncontrollable.1);
    let ao = with_eigenvalues(rng, unobservable.0, unobservable.1);
    let (k, m) = (au.nrows(), ao.nrows());
    let n = n0 + k + m;
    let mut a = DMatrix::zeros(n, n);
    a.view_mut((0, 0), (n0, n0)).copy_from(minimal.a());
    a.view_mut((0, n0), (n0, k)).copy_from(&uniform(rng, n0, k));
    a.view_mut((n0, n0), (k, k)).copy_from(&au);
    a.view_mut((n0 + k, 0), (m, n0 + k))
        .copy_from(&uniform(rng, m, n0 + k));
    a.view_mut((n0 + k, n0 + k), (m, m)).copy_from(&ao);
    let mut b = DMatrix::zeros(n, nu);
    b.view_mut((0, 0), (n0, nu)).copy_from(minimal.b());
    b.view_mut((n0 + k, 0), (m, nu))
        .copy_from(&uniform(rng, m, nu));
    let mut c = DMatrix::zeros(ny, n);
    c.view_mut((0, 0), (ny, n0)).copy_from(minimal.c());
    c.view_mut((0, n0), (ny, k)).copy_from(&uniform(rng, ny, k));
    let (t, t_inv) = if orthogonal_t {
        let q = orthogonal(rng, n);
        (q.clone(), q.transpose())
    } else {
        let t = well_conditioned(rng, n);
        let t_inv = t.clone().try_inverse().unwrap();
        (t, t_inv)
    };
    let kalman = StateSpace::new(a.clone(), b.clone(), c.clone(), minimal.d().clone()).unwrap();
    let hidden = StateSpace::new(&t_inv * a * &t, &t_inv * b, c * &t, minimal.d().clone()).unwrap();
    let mut hidden_poles = eigen_list(uncontrollable.0, uncontrollable.1);
    hidden_poles.extend(eigen_list(unobservable.0, unobservable.1));
    Case {
        minimal,
        hidden,
        hidden_poles,
        kalman,
    }
}

fn check_case(rng: &mut StdRng, case: &Case, what: &str) {
    let (n0, n) = (case.minimal.nx(), case.hidden.nx());
    let min = case.hidden.minreal(None).unwrap();
    assert_eq!(min.removed, n - n0, "{what}: removed states");
    // The exact zero pattern before the change of coordinates, too.
    assert_eq!(
        case.kalman.minreal(None).unwrap().removed,
        n - n0,
        "{what}: Kalman form"
    );
    assert_eq!(min.system.nx(), n0, "{what}");
    assert_eq!(min.system.inputs(), case.hidden.inputs());
    assert_eq!(min.system.outputs(), case.hidden.outputs());
    let d = match_distance(&min.removed_poles, &case.hidden_poles);
    assert!(
        d < 1e-8,
        "{what}: removed poles {:?} vs {:?} ({d:e})",
        min.removed_poles,
        case.hidden_poles
    );
    // The kept poles are those of the minimal model.
    let d = match_distance(&min.system.poles().unwrap(), &case.minimal.poles().unwrap());
    assert!(d < 1e-8, "{what}: kept poles ({d:e})");
    for &w in &random_frequencies(rng, 1e-2, 1e2, 10) {
        let e = rel_err_c(
            &dense_response(&min.system, w),
            &dense_response(&case.minimal, w),
        );
        assert!(e < 1e-9, "{what}: w = {w}: relative error {e:e}");
    }
}

#[test]
fn removes_exactly_the_hidden_states_orthogonal_coordinates() {
    let mut r = rng(41);
    let case = non_minimal(
        &mut r,
        (6, 3, 2),
        (&[-0.5], &[(-1.0, 2.0)]),
        (&[-3.0, -0.25], &[]),
        true,
    );
    check_case(&mut r, &case, "6 + 3 + 2 states, orthogonal");
}

#[test]
fn removes_exactly_the_hidden_states_general_coordinates() {
    let mut r = rng(42);
    let case = non_minimal(
        &mut r,
        (8, 2, 3),
        (&[-2.0, -0.7], &[]),
        (&[-1.5], &[(-0.2, 0.7), (-0.05, 4.0)]),
        false,
    );
    check_case(&mut r, &case, "8 + 2 + 5 states, general T");
}

#[test]
fn removes_hidden_integrators_and_unstable_modes() {
    // Rigid-body-like states: an uncontrollable integrator and an
    // unobservable unstable mode are removed too.
    let mut r = rng(43);
    let case = non_minimal(
        &mut r,
        (5, 2, 2),
        (&[0.0, 0.5], &[]),
        (&[0.0], &[(0.0, 1.5)]),
        true,
    );
    check_case(&mut r, &case, "integrators");
}

#[test]
fn single_input_single_output_chain() {
    // One input: the staircase needs one step per state.
    let mut r = rng(44);
    let case = non_minimal(
        &mut r,
        (8, 1, 1),
        (&[-1.0, -2.0], &[]),
        (&[-4.0], &[]),
        false,
    );
    check_case(&mut r, &case, "SISO");
}

#[test]
fn minimal_models_lose_no_state() {
    let mut r = rng(45);
    for (n, nu, ny) in [(8, 3, 2), (10, 1, 1), (1, 2, 2)] {
        let g = random_stable(&mut r, n, nu, ny);
        let min = g.minreal(None).unwrap();
        assert_eq!(min.removed, 0, "{n} states, {nu} in, {ny} out");
        assert!(min.removed_poles.is_empty());
        assert_eq!(min.system.nx(), n);
        for &w in &[0.1, 1.0, 10.0] {
            let e = rel_err_c(&dense_response(&min.system, w), &dense_response(&g, w));
            assert!(e < 1e-12, "{e:e}");
        }
    }
    // A static gain has nothing to remove.
    let s = StateSpace::gain(DMatrix::identity(2, 3)).unwrap();
    let min = s.minreal(None).unwrap();
    assert_eq!((min.removed, min.system.nx()), (0, 0));
    assert_eq!(min.system.d(), s.d());
}

#[test]
fn rank_tolerance_decides_weakly_controllable_modes() {
    // A mode at -0.3 driven with gain 1e-13 (relative to |A|, |B| of order 1):
    // below the default 1e-10 it is uncontrollable and removed; with a
    // tolerance of 1e-15 it is kept.
    let mut r = rng(46);
    let g = random_stable(&mut r, 4, 2, 2);
    let mut a = DMatrix::zeros(5, 5);
    a.view_mut((0, 0), (4, 4)).copy_from(g.a());
    a[(4, 4)] = -0.3;
    let mut b = DMatrix::zeros(5, 2);
    b.view_mut((0, 0), (4, 2)).copy_from(g.b());
    b[(4, 0)] = 1e-13;
    b[(4, 1)] = -1e-13;
    let mut c = DMatrix::zeros(2, 5);
    c.view_mut((0, 0), (2, 4)).copy_from(g.c());
    c[(0, 4)] = 1.0;
    c[(1, 4)] = 1.0;
    let q = orthogonal(&mut r, 5);
    let sys = StateSpace::new(
        q.transpose() * a * &q,
        q.transpose() * b,
        c * &q,
        g.d().clone(),
    )
    .unwrap();
    let default = sys.minreal(None).unwrap();
    assert_eq!(default.removed, 1);
    assert!((default.removed_poles[0] - Complex64::new(-0.3, 0.0)).norm() < 1e-8);
    let strict = sys.minreal(Some(1e-15)).unwrap();
    assert_eq!(strict.removed, 0);
}

/// `(A, B, C, D)` hidden by an orthogonal change of coordinates.
fn rotated(
    r: &mut StdRng,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
) -> StateSpace {
    let q = orthogonal(r, a.nrows());
    StateSpace::new(q.transpose() * a * &q, q.transpose() * b, c * &q, d).unwrap()
}

#[test]
fn dcgain_reports_integrators_only_where_a_channel_sees_them() {
    // x1: integrator driven by u1, seen by y1 only; x2: 2/(s + 3) from u1 to y2;
    // x3: 5/(s + 1) from u2 to both outputs. D = [[0, 0], [0, 0.5]].
    //   G = [[1/s,        5/(s + 1)        ],
    //        [2/(s + 3),  5/(s + 1) + 0.5  ]]
    // so G(0) = [[None, 5], [2/3, 5.5]].
    let mut r = rng(47);
    let sys = rotated(
        &mut r,
        DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.0, -3.0, -1.0])),
        DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 2.0, 0.0, 0.0, 5.0]),
        DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0]),
        DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 0.5]),
    );
    let g0 = sys.dcgain().unwrap();
    assert_eq!(g0.integrators(), vec![(0, 0)]);
    assert!(g0.matrix().is_none());
    let want = [[None, Some(5.0)], [Some(2.0 / 3.0), Some(5.5)]];
    assert!(g0.gain.len() == 2 && g0.gain.iter().all(|row| row.len() == 2));
    for (i, (got_row, want_row)) in g0.gain.iter().zip(&want).enumerate() {
        for (j, (&got, &wanted)) in got_row.iter().zip(want_row).enumerate() {
            match (got, wanted) {
                (None, None) => {}
                (Some(x), Some(y)) => assert!(
                    (x - y).abs() < 1e-12 * y.abs(),
                    "G({i},{j}) = {x}, want {y}"
                ),
                (x, y) => panic!("G({i},{j}) = {x:?}, want {y:?}"),
            }
        }
    }
    assert_eq!(g0.inputs, sys.inputs());
    assert_eq!(g0.outputs, sys.outputs());
}

#[test]
fn dcgain_with_an_integrator_seen_by_a_whole_column() {
    // x1 = integral of u1 reaches both outputs; u2 goes through 4/(s + 2)
    // to y2 and through D = 1 to y1:
    //   G = [[3/s, 1], [-1/s, 4/(s + 2)]],  G(0) = [[None, 1], [None, 2]].
    let mut r = rng(48);
    let sys = rotated(
        &mut r,
        DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.0, -2.0])),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 4.0]),
        DMatrix::from_row_slice(2, 2, &[3.0, 0.0, -1.0, 1.0]),
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
    );
    let g0 = sys.dcgain().unwrap();
    assert_eq!(g0.integrators(), vec![(0, 0), (1, 0)]);
    assert!((g0.gain[0][1].unwrap() - 1.0).abs() < 1e-12);
    assert!((g0.gain[1][1].unwrap() - 2.0).abs() < 1e-12);
}

#[test]
fn dcgain_ignores_an_integrator_that_no_channel_sees() {
    // An uncontrollable integrator (seen at the outputs but never driven)
    // makes A singular, yet every channel has a finite gain:
    //   G = [[2/(s + 4)], [-1/(s + 4) + 0.25]],  G(0) = [0.5, 0].
    let mut r = rng(49);
    let sys = rotated(
        &mut r,
        DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.0, -4.0])),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 1.0, -1.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 0.25]),
    );
    let g0 = sys.dcgain().unwrap();
    assert!(g0.integrators().is_empty());
    let m = g0.matrix().unwrap();
    assert!((m[(0, 0)] - 0.5).abs() < 1e-12, "{m}");
    assert!(m[(1, 0)].abs() < 1e-12, "{m}");
}

#[test]
fn dcgain_of_a_nonsingular_model_is_d_minus_c_a_inv_b() {
    // G = (s + 3) / ((s + 1)(s + 2)) + 0.5 in companion form:
    // A = [[0, 1], [-2, -3]], B = [0; 1], C = [3, 1], D = 0.5: G(0) = 3/2 + 1/2 = 2.
    let sys = StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(1, 2, &[3.0, 1.0]),
        DMatrix::from_element(1, 1, 0.5),
    )
    .unwrap();
    let g0 = sys.dcgain().unwrap().matrix().unwrap();
    assert!((g0[(0, 0)] - 2.0).abs() < 1e-14, "{g0}");
}

/// Block-diagonal companion forms of `s^2 + 2 zeta wn s + wn^2`.
fn second_orders(modes: &[(f64, f64)]) -> StateSpace {
    let n = 2 * modes.len();
    let mut a = DMatrix::zeros(n, n);
    for (j, &(wn, zeta)) in modes.iter().enumerate() {
        a[(2 * j, 2 * j + 1)] = 1.0;
        a[(2 * j + 1, 2 * j)] = -wn * wn;
        a[(2 * j + 1, 2 * j + 1)] = -2.0 * zeta * wn;
    }
    StateSpace::new(
        a,
        DMatrix::zeros(n, 1),
        DMatrix::zeros(1, n),
        DMatrix::zeros(1, 1),
    )
    .unwrap()
}

#[test]
fn damp_gives_back_wn_and_zeta_sorted_by_frequency() {
    // Given out of order; underdamped pairs report the same (wn, zeta) twice,
    // the conjugate with negative imaginary part first.
    let modes = [
        (3.0, 0.1),
        (0.5, 0.7),
        (10.0, 0.02),
        (1.2, 0.0),
        (40.0, 0.3),
    ];
    let table = second_orders(&modes).damp().unwrap();
    assert_eq!(table.len(), 10);
    let mut sorted_modes = modes.to_vec();
    sorted_modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (k, &(wn, zeta)) in sorted_modes.iter().enumerate() {
        for p in &table[2 * k..2 * k + 2] {
            assert!((p.wn - wn).abs() < 1e-12 * wn, "wn {} vs {wn}", p.wn);
            assert!(
                (p.zeta.unwrap() - zeta).abs() < 1e-12,
                "zeta {:?} vs {zeta} (wn {wn})",
                p.zeta
            );
            assert!((p.re + zeta * wn).abs() < 1e-12 * wn);
            let wd = wn * (1.0 - zeta * zeta).sqrt();
            assert!((p.im.abs() - wd).abs() < 1e-12 * wn);
        }
        assert!(table[2 * k].im < 0.0 && table[2 * k + 1].im > 0.0);
    }
}

#[test]
fn damp_of_overdamped_and_origin_poles() {
    // s^2 + 2*2*1 s + 1 (zeta = 2): real poles -2 ± sqrt(3), each with
    // zeta = 1 and wn = |pole|; a pole at 0 has wn = 0 and no damping ratio.
    let mut sys = second_orders(&[(1.0, 2.0)]);
    sys = sys
        .append(
            &StateSpace::new(
                DMatrix::zeros(1, 1),
                DMatrix::zeros(1, 1),
                DMatrix::zeros(1, 1),
                DMatrix::zeros(1, 1),
            )
            .unwrap(),
        )
        .unwrap();
    let table = sys.damp().unwrap();
    assert_eq!(table.len(), 3);
    assert_eq!((table[0].wn, table[0].zeta), (0.0, None));
    let s3 = 3f64.sqrt();
    for (p, wn) in table[1..].iter().zip([2.0 - s3, 2.0 + s3]) {
        assert!((p.wn - wn).abs() < 1e-12 * wn, "{} vs {wn}", p.wn);
        assert!((p.zeta.unwrap() - 1.0).abs() < 1e-12, "{:?}", p.zeta);
        assert_eq!(p.im, 0.0);
    }
}

#[test]
fn damp_snaps_rounding_level_poles_to_the_origin() {
    // A 2x2 block with eigenvalues +-1e-9 j next to a mode at 10 rad/s
    // (largest entry 100): 1e-9 < 1e-10 * 100, so the pair is the origin, with no
    // damping ratio; a pair at +-1e-7 j (above the cut) keeps zeta = 0.
    let tiny = |w: f64| DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
    for (w, zero) in [(1e-9, true), (1e-7, false)] {
        let mut a = DMatrix::zeros(4, 4);
        a.view_mut((0, 0), (2, 2)).copy_from(&tiny(w));
        a.view_mut((2, 2), (2, 2))
            .copy_from(&DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -100.0, -0.2]));
        let sys = StateSpace::new(
            a,
            DMatrix::zeros(4, 1),
            DMatrix::zeros(1, 4),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let table = sys.damp().unwrap();
        for p in &table[..2] {
            if zero {
                assert_eq!((p.re, p.im, p.wn, p.zeta), (0.0, 0.0, 0.0, None));
            } else {
                assert!((p.wn - w).abs() < 1e-3 * w, "{p:?}");
                assert!(p.zeta.unwrap().abs() < 1e-6, "{p:?}");
            }
        }
        assert!((table[2].wn - 10.0).abs() < 1e-12);
        assert!((table[2].zeta.unwrap() - 0.01).abs() < 1e-12);
    }
}

#[test]
fn rank_one_input_matrix() {
    // A = -I (3 states), B = all-ones 3x5 (rank one), C = I: G = 1 1^T / (s + 1),
    // one state is enough and two are uncontrollable (both at -1).
    let sys = StateSpace::new(
        -DMatrix::identity(3, 3),
        DMatrix::from_element(3, 5, 1.0),
        DMatrix::identity(3, 3),
        DMatrix::zeros(3, 5),
    )
    .unwrap();
    let min = sys.minreal(None).unwrap();
    assert_eq!(min.removed, 2);
    for p in &min.removed_poles {
        assert!((p - Complex64::new(-1.0, 0.0)).norm() < 1e-12, "{p}");
    }
    let p = min.system.poles().unwrap();
    assert!((p[0] - Complex64::new(-1.0, 0.0)).norm() < 1e-12);
    for &w in &[0.0, 0.5, 3.0] {
        let want = DMatrix::from_element(3, 5, Complex64::new(1.0, 0.0) / Complex64::new(1.0, w));
        let e = rel_err_c(&dense_response(&min.system, w), &want);
        assert!(e < 1e-12, "w = {w}: {e:e}");
    }
}

/// A double integrator whose `A` holds a rounding-level entry where the
/// exact model has a zero (as a channel inversion leaves it), seen through
/// an output that cancels to rounding level: both states are unobservable
/// and removed; the rounding-level entry does not drive the balancing.
#[test]
fn rounding_level_entries_do_not_drive_the_balancing() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -5.551115123125783e-17, 0.0]);
    let b = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.732050807568877, -1.7320508075688772]);
    let c = DMatrix::from_row_slice(1, 2, &[-1.1102230246251565e-16, 0.0]);
    let d = DMatrix::from_row_slice(1, 2, &[3.0, 2.0]);
    let m = StateSpace::new(a, b, c, d).unwrap().minreal(None).unwrap();
    assert_eq!(m.removed, 2);
    assert_eq!(m.system.nx(), 0);
}

/// A minimal model whose balancing scales drift together (the sweeps
/// alternate between two states and double both): the common factor does
/// not reach `B` and `C`, nothing is removed.
#[test]
fn a_common_drift_of_the_balancing_scales_removes_nothing() {
    let g = StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[-1.0, 0.5, 0.25, -2.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.3, 1.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.2, 0.0, 1.0]),
        DMatrix::zeros(2, 2),
    )
    .unwrap();
    assert_eq!(g.minreal(None).unwrap().removed, 0);
}
