//! The spring-mass TITOP block and chains of it (BLOCKS.md section 5).
//!
//! The raw section 5 matrices are checked in `tests/spring_mass.rs`; here
//! the same figures come from the block, and chains are checked against the
//! generalised eigenvalues of their stiffness and mass matrices built here.

mod common;

use common::{match_distance, rel_err, rel_err_c, rng};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use num_complex::Complex64;
use rand::Rng;
use sdt::blocks::spring_mass::{spring_mass, spring_mass_chain, SpringMassData};
use sdt::lft::{Lft, Parameter, Range, Value};
use sdt::StateSpace;

fn element(k: f64, m_p: f64, m_c: f64) -> SpringMassData {
    SpringMassData {
        stiffness: k.into(),
        mass_parent: m_p.into(),
        mass_child: m_c.into(),
    }
}

fn mat(rows: usize, cols: usize, data: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, data)
}

/// Poles `±j w_i`, matched to `1e-9` relative to the largest frequency.
fn assert_undamped(sys: &StateSpace, w: &[f64], what: &str) {
    let want: Vec<Complex64> = w
        .iter()
        .flat_map(|&w| [Complex64::new(0.0, w), Complex64::new(0.0, -w)])
        .collect();
    let poles = sys.poles().unwrap();
    let scale = w.iter().fold(0.0f64, |a, &b| a.max(b));
    let err = match_distance(&poles, &want) / scale;
    assert!(
        err < 1e-9,
        "{what}: poles {poles:?}, want ±j {w:?} ({err:e})"
    );
}

fn section5() -> Lft {
    spring_mass("s", &element(1.0, 2.0, 3.0)).unwrap()
}

#[test]
fn block_matrices_and_poles_of_section_5() {
    let g = section5();
    assert_eq!(g.inputs(), ["s.C.F", "s.P.a"]);
    assert_eq!(g.outputs(), ["s.C.a", "s.P.F"]);
    let n = g.nominal().unwrap();
    let (k, m_p, m_c) = (1.0, 2.0, 3.0);
    assert!(rel_err(n.a(), &mat(2, 2, &[0.0, 1.0, -k / m_c, 0.0])) < 1e-15);
    assert!(rel_err(n.b(), &mat(2, 2, &[0.0, 0.0, 1.0 / m_c, -1.0])) < 1e-15);
    assert!(rel_err(n.c(), &mat(2, 2, &[-k / m_c, 0.0, k, 0.0])) < 1e-15);
    assert!(rel_err(n.d(), &mat(2, 2, &[1.0 / m_c, 0.0, 0.0, -m_p])) < 1e-15);
    // Clamped at P, free at C: w^2 = k / m_C.
    assert_undamped(&n, &[(1.0f64 / 3.0).sqrt()], "clamped-free");
    // Free-free (channel index 1 inverted): w^2 = k (1/m_P + 1/m_C) = 5/6.
    let ff = g.invio(&[1]).unwrap().nominal().unwrap();
    assert_undamped(&ff, &[(5.0f64 / 6.0).sqrt()], "free-free");
    // Clamped at C (both inverted): w^2 = k / m_P = 1/2.
    let cc = g.invio(&[0, 1]).unwrap().nominal().unwrap();
    assert_undamped(&cc, &[(0.5f64).sqrt()], "clamped at C");
}

#[test]
fn both_accelerations_prescribed_is_a_double_integrator() {
    let g = section5().invio(&[0]).unwrap();
    assert_eq!(g.inputs(), ["s.C.a", "s.P.a"]);
    assert_eq!(g.outputs(), ["s.C.F", "s.P.F"]);
    let n = g.nominal().unwrap();
    for p in n.poles().unwrap() {
        assert!(p.norm() < 1e-12, "double integrator pole {p}");
    }
    assert_eq!(n.dcgain().unwrap().integrators().len(), 4);
    // The same acceleration at both ends: the spring never moves, F = [m_C; -m_P] a.
    let ones = Lft::constant(mat(2, 1, &[1.0, 1.0])).unwrap();
    let right = ones.series(&g).unwrap().minreal(None).unwrap();
    assert_eq!((right.states_before, right.states_after), (2, 0));
    let d = right.model.nominal().unwrap();
    assert!(
        rel_err(d.d(), &mat(2, 1, &[3.0, -2.0])) < 1e-12,
        "{}",
        d.d()
    );
    // F_C - F_P = m_C a_C + m_P a_P: the spring force cancels.
    let diff = Lft::constant(mat(1, 2, &[1.0, -1.0])).unwrap();
    let left = g.series(&diff).unwrap().minreal(None).unwrap();
    assert_eq!((left.states_before, left.states_after), (2, 0));
    let d = left.model.nominal().unwrap();
    assert!(rel_err(d.d(), &mat(1, 2, &[3.0, 2.0])) < 1e-12, "{}", d.d());
}

/// The chain's nodes: node 0 carries `m_P` of element 0, node `i` carries
/// `m_C` of element `i - 1` and `m_P` of element `i`, the last node `m_C`
/// of the last element; spring `i` joins nodes `i` and `i + 1`.
fn chain_matrices(el: &[(f64, f64, f64)]) -> (DMatrix<f64>, DVector<f64>) {
    let n = el.len() + 1;
    let mut k = DMatrix::zeros(n, n);
    let mut m = DVector::zeros(n);
    for (i, &(ki, m_p, m_c)) in el.iter().enumerate() {
        k[(i, i)] += ki;
        k[(i + 1, i + 1)] += ki;
        k[(i, i + 1)] -= ki;
        k[(i + 1, i)] -= ki;
        m[i] += m_p;
        m[i + 1] += m_c;
    }
    (k, m)
}

/// Square roots of the non-zero generalised eigenvalues of `K phi = lambda M phi`
/// on the nodes `keep` (the others clamped).
fn frequencies(k: &DMatrix<f64>, m: &DVector<f64>, keep: &[usize]) -> Vec<f64> {
    let scaled = DMatrix::from_fn(keep.len(), keep.len(), |i, j| {
        k[(keep[i], keep[j])] / (m[keep[i]] * m[keep[j]]).sqrt()
    });
    let eig = SymmetricEigen::new(scaled).eigenvalues;
    let top = eig.max();
    eig.iter()
        .filter(|&&l| l > 1e-9 * top)
        .map(|l| l.sqrt())
        .collect()
}

const CHAIN: [(f64, f64, f64); 4] = [
    (1.0, 2.0, 3.0),
    (2.5, 1.0, 0.5),
    (0.7, 1.5, 2.0),
    (4.0, 0.3, 1.2),
];

fn chain() -> Lft {
    let el: Vec<SpringMassData> = CHAIN.iter().map(|&(k, p, c)| element(k, p, c)).collect();
    spring_mass_chain("ch", &el).unwrap()
}

#[test]
fn chain_frequencies_are_the_generalised_eigenvalues() {
    let g = chain();
    assert_eq!(g.inputs(), ["ch.C.F", "ch.P.a"]);
    assert_eq!(g.outputs(), ["ch.C.a", "ch.P.F"]);
    let (k, m) = chain_matrices(&CHAIN);
    let nodes: Vec<usize> = (0..=CHAIN.len()).collect();
    // Clamped at the first P (a_P prescribed), free at the last C.
    let cf = g.nominal().unwrap();
    assert_eq!(cf.nx(), 8);
    let w_cf = frequencies(&k, &m, &nodes[1..]);
    assert_eq!(w_cf.len(), 4);
    assert_undamped(&cf, &w_cf, "chain clamped-free");
    // Free-free: every node free; the rigid mode is the static feed-through.
    let ff = g.invio(&[1]).unwrap().nominal().unwrap();
    let w_ff = frequencies(&k, &m, &nodes);
    assert_eq!(w_ff.len(), 4);
    assert_undamped(&ff, &w_ff, "chain free-free");
    // Clamped at the last C, free at the first P.
    let fc = g.invio(&[0, 1]).unwrap().nominal().unwrap();
    assert_undamped(&fc, &frequencies(&k, &m, &nodes[..4]), "chain free-clamped");
}

#[test]
fn chain_static_gains_are_the_rigid_ones() {
    let g = chain();
    let total: f64 = CHAIN.iter().map(|&(_, p, c)| p + c).sum();
    // Free-free: both ends accelerate as one rigid mass under F_C - F_P.
    let ff = g.invio(&[1]).unwrap().nominal().unwrap();
    let g0 = ff.dcgain().unwrap().matrix().expect("no integrator");
    let inv = 1.0 / total;
    assert!(
        rel_err(&g0, &mat(2, 2, &[inv, -inv, inv, -inv])) < 1e-12,
        "{g0}"
    );
    // Clamped-free: the chain follows P; the parent carries the whole mass.
    let g0 = g.nominal().unwrap().dcgain().unwrap().matrix().unwrap();
    assert!(
        rel_err(&g0, &mat(2, 2, &[0.0, 1.0, 1.0, -total])) < 1e-12,
        "{g0}"
    );
}

#[test]
fn stiffness_parameters_occur_once_per_element() {
    let params: Vec<Parameter> = CHAIN
        .iter()
        .enumerate()
        .map(|(i, &(k, _, _))| Parameter::new(&format!("k{i}"), k, Range::Percent(30.0)).unwrap())
        .collect();
    let el: Vec<SpringMassData> = CHAIN
        .iter()
        .zip(&params)
        .map(|(&(_, p, c), kp)| SpringMassData {
            stiffness: Value::from(kp),
            mass_parent: p.into(),
            mass_child: c.into(),
        })
        .collect();
    let g = spring_mass_chain("ch", &el).unwrap();
    let names: Vec<(String, usize)> = (0..4).map(|i| (format!("k{i}"), 1)).collect();
    let mut got = g.occurrences();
    got.sort();
    assert_eq!(got, names);
    // One shared stiffness: once per element.
    let shared = Parameter::new("k", 1.0, Range::Percent(30.0)).unwrap();
    let same: Vec<SpringMassData> = el
        .iter()
        .map(|e| SpringMassData {
            stiffness: Value::from(&shared),
            ..e.clone()
        })
        .collect();
    let g_same = spring_mass_chain("ch", &same).unwrap();
    assert_eq!(g_same.occurrences(), vec![("k".to_string(), 4)]);
    // At random stiffnesses the LFT is the numeric chain.
    let mut r = rng(3);
    let w = [0.05, 0.4, 1.3, 7.0];
    for _ in 0..5 {
        let ks: Vec<f64> = params
            .iter()
            .map(|p| r.gen_range(p.lo()..=p.hi()))
            .collect();
        let values: Vec<(String, f64)> = (0..4).map(|i| (format!("k{i}"), ks[i])).collect();
        let refs: Vec<(&str, f64)> = values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let got = g.eval(&refs).unwrap().freqresp(&w).unwrap();
        let numeric: Vec<SpringMassData> = CHAIN
            .iter()
            .zip(&ks)
            .map(|(&(_, p, c), &k)| element(k, p, c))
            .collect();
        let want = spring_mass_chain("ch", &numeric)
            .unwrap()
            .nominal()
            .unwrap()
            .freqresp(&w)
            .unwrap();
        for (a, b) in got.response.iter().zip(&want.response) {
            let err = rel_err_c(a, b);
            assert!(err < 1e-12, "k = {ks:?}: {err:e}");
        }
    }
}

#[test]
fn parametric_element_matches_the_section_5_formulas() {
    let k = Parameter::new("k", 1.0, Range::PlusMinus(0.5)).unwrap();
    let m_p = Parameter::new("mP", 2.0, Range::Percent(20.0)).unwrap();
    let m_c = Parameter::new("mC", 3.0, Range::Percent(20.0)).unwrap();
    let g = spring_mass(
        "s",
        &SpringMassData {
            stiffness: Value::from(&k),
            mass_parent: Value::from(&m_p),
            mass_child: Value::from(&m_c),
        },
    )
    .unwrap();
    assert_eq!(
        g.occurrences(),
        vec![("k".into(), 1), ("mC".into(), 1), ("mP".into(), 1)]
    );
    let (kv, pv, cv) = (1.3, 1.7, 3.4);
    let n = g.eval(&[("k", kv), ("mP", pv), ("mC", cv)]).unwrap();
    assert!(rel_err(n.a(), &mat(2, 2, &[0.0, 1.0, -kv / cv, 0.0])) < 1e-14);
    assert!(rel_err(n.b(), &mat(2, 2, &[0.0, 0.0, 1.0 / cv, -1.0])) < 1e-14);
    assert!(rel_err(n.c(), &mat(2, 2, &[-kv / cv, 0.0, kv, 0.0])) < 1e-14);
    assert!(rel_err(n.d(), &mat(2, 2, &[1.0 / cv, 0.0, 0.0, -pv])) < 1e-14);
}

#[test]
fn inadmissible_elements_are_refused() {
    let e = spring_mass("s", &element(-1.0, 2.0, 3.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`s`") && e.contains("stiffness"), "{e}");
    let e = spring_mass("s", &element(1.0, 0.0, 3.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("parent mass"), "{e}");
    let e = spring_mass_chain("ch", &[]).unwrap_err().to_string();
    assert!(e.contains("`ch`"), "{e}");
}
