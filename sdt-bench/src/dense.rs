//! The dense reference frequency response (also included by
//! `sdt-core/benches/freqresp.rs`): a complex LU with partial pivoting of
//! `jw I - A` at each frequency.

use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt_core::StateSpace;

/// `G(j w_k) = C (j w_k I - A)^-1 B + D` by a complex LU of `j w_k I - A`
/// at each frequency.
pub fn dense_response(sys: &StateSpace, w: &[f64]) -> Vec<DMatrix<Complex64>> {
    let n = sys.nx();
    let a = sys.a().map(|x| Complex64::new(-x, 0.0));
    let b = sys.b().map(|x| Complex64::new(x, 0.0));
    let c = sys.c().map(|x| Complex64::new(x, 0.0));
    let d = sys.d().map(|x| Complex64::new(x, 0.0));
    if n == 0 {
        // A static model: G = D at every frequency.
        return vec![d; w.len()];
    }
    w.iter()
        .map(|&wk| {
            let mut m = a.clone();
            for i in 0..n {
                m[(i, i)] += Complex64::new(0.0, wk);
            }
            let x = m.lu().solve(&b).expect("jw is not a pole");
            &c * x + &d
        })
        .collect()
}

/// `||a - b|| / ||b||` (Frobenius).
pub fn rel_err(a: &DMatrix<Complex64>, b: &DMatrix<Complex64>) -> f64 {
    let diff: f64 = (a - b).iter().map(|z| z.norm_sqr()).sum();
    let norm: f64 = b.iter().map(|z| z.norm_sqr()).sum();
    (diff / norm).sqrt()
}
