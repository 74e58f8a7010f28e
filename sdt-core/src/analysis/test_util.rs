//! Seeded random data for the unit tests of the analysis module.

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::linalg::real_schur;

/// Deterministic generator.
pub(crate) fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Entries uniform in [-1, 1).
pub(crate) fn uniform(rng: &mut StdRng, rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0))
}

/// Largest real part of the eigenvalues, from the real Schur form (the
/// seeded test matrices depend on it to the last bit: the sign-function
/// test of `reduction` converges on them as they are).
pub(crate) fn abscissa(a: &DMatrix<f64>) -> f64 {
    real_schur(a, "test")
        .unwrap()
        .eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Random `n x n` matrix (entries of variance `1/n`, so the spectrum fills
/// roughly the unit disc, complex pairs included) shifted so that its
/// spectral abscissa is exactly `abscissa` (< 0: Hurwitz).
pub(crate) fn random_stable(rng: &mut StdRng, n: usize, abscissa_target: f64) -> DMatrix<f64> {
    let m = uniform(rng, n, n) * (3.0 / n as f64).sqrt();
    let shift = abscissa(&m) - abscissa_target;
    m - DMatrix::identity(n, n) * shift
}

/// Random orthogonal `n x n` matrix (Q factor of a uniform matrix).
pub(crate) fn random_orthogonal(rng: &mut StdRng, n: usize) -> DMatrix<f64> {
    uniform(rng, n, n).qr().q()
}

/// Random state transformation `T = Q1 diag(s) Q2` with singular values
/// `s` spread from 0.3 to 3 (condition number exactly 10), and its inverse.
pub(crate) fn random_transform(rng: &mut StdRng, n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let (q1, q2) = (random_orthogonal(rng, n), random_orthogonal(rng, n));
    let s: Vec<f64> = (0..n)
        .map(|i| 0.3 * 10f64.powf(i as f64 / (n.max(2) - 1) as f64))
        .collect();
    let t = &q1 * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s.clone())) * &q2;
    let s_inv = nalgebra::DVector::from_iterator(n, s.iter().map(|x| 1.0 / x));
    let t_inv = q2.transpose() * DMatrix::from_diagonal(&s_inv) * q1.transpose();
    (t, t_inv)
}
