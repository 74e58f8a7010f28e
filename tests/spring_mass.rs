//! BLOCKS.md section 5: the spring-mass TITOP (`k = 1`, `m_P = 2`, `m_C = 3`).
//!
//! State `[delta; deltad]`, `delta` the elongation of the spring (position of
//! the child mass relative to the parent point); inputs `[F_C; a_P]`,
//! outputs `[a_C; F_P]`:
//!
//! ```text
//! deltadd = -k/m_C delta + F_C/m_C - a_P
//! a_C     = -k/m_C delta + F_C/m_C
//! F_P     =  k delta      - m_P a_P
//! ```
//!
//! Every expected figure below is derived by hand from these three lines
//! (the derivation is in the comment of each test) and asserted in closed
//! form; the three-decimal figures of the spec are checked as roundings of it.

mod common;

use common::match_distance;
use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt::linsys::StateSpace;

const K: f64 = 1.0;
const M_P: f64 = 2.0;
const M_C: f64 = 3.0;

fn spring_mass() -> StateSpace {
    StateSpace::with_names(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -K / M_C, 0.0]),
        DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.0 / M_C, -1.0]),
        DMatrix::from_row_slice(2, 2, &[-K / M_C, 0.0, K, 0.0]),
        DMatrix::from_row_slice(2, 2, &[1.0 / M_C, 0.0, 0.0, -M_P]),
        vec!["F_C".into(), "a_P".into()],
        vec!["a_C".into(), "F_P".into()],
    )
    .unwrap()
}

fn mat(rows: usize, cols: usize, data: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, data)
}

fn assert_mat(got: &DMatrix<f64>, want: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(got.shape(), want.shape(), "{what}: shape");
    let err = (got - want).abs().max();
    assert!(
        err <= tol,
        "{what}: max error {err:e} > {tol:e}\ngot {got}want {want}"
    );
}

/// The poles `±j w` of an undamped oscillator, to `1e-12`, and the spec's
/// three-decimal figure as the rounding of `w`.
fn assert_undamped_pair(sys: &StateSpace, w: f64, spec_figure: f64) {
    let poles = sys.poles().unwrap();
    let want = [Complex64::new(0.0, w), Complex64::new(0.0, -w)];
    let err = match_distance(&poles, &want);
    assert!(err < 1e-12, "poles {poles:?}, want ±{w}j (error {err:e})");
    assert!(
        ((w * 1000.0).round() / 1000.0 - spec_figure).abs() < 1e-12,
        "spec figure {spec_figure} is not the rounding of {w}"
    );
    // damp(): one frequency w, zero damping.
    for p in sys.damp().unwrap() {
        assert!((p.wn - w).abs() < 1e-12, "wn {} vs {w}", p.wn);
        let zeta = p.zeta.expect("a pole away from the origin");
        assert!(zeta.abs() < 1e-12, "zeta {zeta}");
    }
}

#[test]
fn clamped_at_p_free_at_c() {
    // Prescribed a_P: the child mass on the spring, w^2 = k / m_C = 1/3.
    let g = spring_mass();
    assert_undamped_pair(&g, (K / M_C).sqrt(), 0.577);
    // Static gain: deltadd = 0 gives delta = (F_C - m_C a_P) / k, so
    // a_C = a_P (the mass follows P) and F_P = F_C - (m_P + m_C) a_P.
    let g0 = g.dcgain().unwrap().matrix().expect("no integrator");
    assert_mat(
        &g0,
        &mat(2, 2, &[0.0, 1.0, 1.0, -(M_P + M_C)]),
        1e-12,
        "G(0)",
    );
}

#[test]
fn invert_channel_2_free_free() {
    // a_P = (k delta - F_P) / m_P, so
    // deltadd = -k (1/m_C + 1/m_P) delta + F_C/m_C + F_P/m_P: w^2 = 5/6.
    let g = spring_mass().invio(&[1]).unwrap();
    assert_eq!(g.inputs(), ["F_C", "F_P"]);
    assert_eq!(g.outputs(), ["a_C", "a_P"]);
    let w2 = K * (1.0 / M_P + 1.0 / M_C);
    assert_mat(g.a(), &mat(2, 2, &[0.0, 1.0, -w2, 0.0]), 1e-15, "A'");
    assert_mat(
        g.b(),
        &mat(2, 2, &[0.0, 0.0, 1.0 / M_C, 1.0 / M_P]),
        1e-15,
        "B'",
    );
    assert_mat(
        g.c(),
        &mat(2, 2, &[-K / M_C, 0.0, K / M_P, 0.0]),
        1e-15,
        "C'",
    );
    assert_mat(
        g.d(),
        &mat(2, 2, &[1.0 / M_C, 0.0, 0.0, -1.0 / M_P]),
        1e-15,
        "D'",
    );
    assert_undamped_pair(&g, w2.sqrt(), 0.913);
    // Quasi-static: both masses move together, a_C = a_P = (F_C - F_P) / (m_P + m_C)
    // (F_P is the force the block applies on its parent, so the parent's force
    // on the block is -F_P): the inverse of the total mass.
    let g0 = g.dcgain().unwrap().matrix().expect("no integrator");
    let m = M_P + M_C;
    assert_mat(
        &g0,
        &mat(2, 2, &[1.0 / m, -1.0 / m, 1.0 / m, -1.0 / m]),
        1e-12,
        "G(0) free-free",
    );
}

#[test]
fn invert_both_channels_clamped_at_c() {
    // Prescribed a_C: F_C = m_C a_C + k delta; a_P = (k delta - F_P) / m_P, so
    // deltadd = a_C - a_P = a_C - k/m_P delta + F_P/m_P: w^2 = k / m_P = 1/2
    // (the parent mass on the spring, clamped at C). The spec's 0.707 is
    // 1/sqrt(2) = 0.70711 rounded.
    let g = spring_mass().invio(&[0, 1]).unwrap();
    assert_eq!(g.inputs(), ["a_C", "F_P"]);
    assert_eq!(g.outputs(), ["F_C", "a_P"]);
    assert_mat(g.a(), &mat(2, 2, &[0.0, 1.0, -K / M_P, 0.0]), 1e-15, "A'");
    assert_undamped_pair(&g, (K / M_P).sqrt(), 0.707);
    // Quasi-static: delta = (m_P a_C + F_P) / k, F_C = (m_P + m_C) a_C + F_P, a_P = a_C.
    let g0 = g.dcgain().unwrap().matrix().expect("no integrator");
    assert_mat(&g0, &mat(2, 2, &[M_P + M_C, 1.0, 1.0, 0.0]), 1e-12, "G(0)");
}

/// Channel 1 inverted: inputs `[a_C; a_P]`, outputs `[F_C; F_P]`,
/// `deltadd = a_C - a_P`, `F_C = m_C a_C + k delta`, `F_P = k delta - m_P a_P`.
fn both_accelerations_prescribed() -> StateSpace {
    spring_mass().invio(&[0]).unwrap()
}

#[test]
fn invert_channel_1_double_integrator() {
    let g = both_accelerations_prescribed();
    assert_eq!(g.inputs(), ["a_C", "a_P"]);
    assert_eq!(g.outputs(), ["F_C", "F_P"]);
    assert_mat(g.a(), &mat(2, 2, &[0.0, 1.0, 0.0, 0.0]), 1e-15, "A'");
    assert_mat(g.b(), &mat(2, 2, &[0.0, 0.0, 1.0, -1.0]), 1e-15, "B'");
    assert_mat(g.c(), &mat(2, 2, &[K, 0.0, K, 0.0]), 1e-15, "C'");
    assert_mat(g.d(), &mat(2, 2, &[M_C, 0.0, 0.0, -M_P]), 1e-15, "D'");
    let poles = g.poles().unwrap();
    assert_eq!(poles.len(), 2);
    for p in &poles {
        assert!(p.norm() < 1e-12, "double integrator pole {p}");
    }
    // Every channel sees k / s^2: no finite static gain anywhere.
    let g0 = g.dcgain().unwrap();
    assert_eq!(g0.integrators(), vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
    assert!(g0.matrix().is_none());
}

#[test]
fn equal_inputs_reduce_to_the_static_gain_3_minus_2() {
    // a_C = a_P = a: deltadd = 0, delta never moves (both states
    // uncontrollable): F_C = m_C a, F_P = -m_P a.
    let ones = StateSpace::gain(mat(2, 1, &[1.0, 1.0])).unwrap();
    let g = ones.series(&both_accelerations_prescribed()).unwrap();
    assert_eq!((g.nx(), g.nu(), g.ny()), (2, 1, 2));
    let min = g.minreal(None).unwrap();
    assert_eq!(min.removed, 2);
    assert_eq!(min.system.nx(), 0);
    assert_mat(
        min.system.d(),
        &mat(2, 1, &[M_C, -M_P]),
        1e-12,
        "static gain",
    );
    assert_eq!(min.removed_poles.len(), 2);
    for p in &min.removed_poles {
        assert!(p.norm() < 1e-12, "removed pole {p} (double integrator)");
    }
    assert_eq!(min.system.outputs(), ["F_C", "F_P"]);
}

#[test]
fn difference_of_outputs_reduces_to_the_static_gain_3_2() {
    // F_C - F_P = m_C a_C + m_P a_P: the spring force cancels, delta is
    // unobservable.
    let diff = StateSpace::gain(mat(1, 2, &[1.0, -1.0])).unwrap();
    let g = both_accelerations_prescribed().series(&diff).unwrap();
    assert_eq!((g.nx(), g.nu(), g.ny()), (2, 2, 1));
    let min = g.minreal(None).unwrap();
    assert_eq!(min.removed, 2);
    assert_eq!(min.system.nx(), 0);
    assert_mat(
        min.system.d(),
        &mat(1, 2, &[M_C, M_P]),
        1e-12,
        "static gain",
    );
    for p in &min.removed_poles {
        assert!(p.norm() < 1e-12, "removed pole {p} (double integrator)");
    }
    assert_eq!(min.system.inputs(), ["a_C", "a_P"]);
}

#[test]
fn inverting_twice_gives_back_the_block() {
    let g = spring_mass();
    for ch in [vec![0], vec![1], vec![0, 1]] {
        let back = g.invio(&ch).unwrap().invio(&ch).unwrap();
        assert_mat(back.a(), g.a(), 1e-15, "A");
        assert_mat(back.b(), g.b(), 1e-15, "B");
        assert_mat(back.c(), g.c(), 1e-15, "C");
        assert_mat(back.d(), g.d(), 1e-15, "D");
        assert_eq!(back.inputs(), g.inputs());
        assert_eq!(back.outputs(), g.outputs());
    }
}
