//! Shared helpers of the integration tests: seeded random models, a dense
//! frequency-response reference and relative error measures.
#![allow(dead_code)]

pub mod cc;
pub mod random_flexible;

use nalgebra::DMatrix;
use num_complex::Complex64;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdt::generated::StateSpace as Fixed;
use sdt::StateSpace;

/// Seeded generator: every test is reproducible.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// `rows x cols` matrix of independent uniform entries in `[-1, 1]`.
pub fn uniform(rng: &mut StdRng, rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0))
}

/// A stable `n x n` state matrix `A = -(M M^T / n + margin I) + (S - S^T)`:
/// its symmetric part is negative definite, so every eigenvalue has real
/// part `<= -margin` (the numerical range lies in that half plane).
pub fn stable_a(rng: &mut StdRng, n: usize, margin: f64) -> DMatrix<f64> {
    let m = uniform(rng, n, n);
    let s = uniform(rng, n, n) * (3.0 / (n as f64).sqrt());
    -(&m * m.transpose() / n as f64 + DMatrix::identity(n, n) * margin) + (&s - s.transpose())
}

/// A random stable model with `n` states, `nu` inputs, `ny` outputs and a
/// random feed-through.
pub fn random_stable(rng: &mut StdRng, n: usize, nu: usize, ny: usize) -> StateSpace {
    let a = stable_a(rng, n, 0.1);
    let b = uniform(rng, n, nu);
    let c = uniform(rng, ny, n);
    let d = uniform(rng, ny, nu);
    StateSpace::new(a, b, c, d).unwrap()
}

/// A random orthogonal matrix (Q factor of a random matrix).
pub fn orthogonal(rng: &mut StdRng, n: usize) -> DMatrix<f64> {
    uniform(rng, n, n).qr().q()
}

/// A random well-conditioned general matrix `I * 2 + 0.5 * uniform`
/// (all its singular values lie in `[2 - 0.5 n, ...]`; for the sizes used
/// here it stays invertible with a moderate condition number).
pub fn well_conditioned(rng: &mut StdRng, n: usize) -> DMatrix<f64> {
    let q1 = orthogonal(rng, n);
    let q2 = orthogonal(rng, n);
    let sv = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(n, |i, _| {
        1.0 + 3.0 * i as f64 / n.max(1) as f64
    }));
    q1 * sv * q2
}

pub fn to_complex(m: &DMatrix<f64>) -> DMatrix<Complex64> {
    m.map(|x| Complex64::new(x, 0.0))
}

/// Dense reference `G(jw) = C X + D`, `(jw I - A) X = B` solved by a complex
/// LU factorisation with partial pivoting (nalgebra), one per frequency.
pub fn dense_response(sys: &StateSpace, w: f64) -> DMatrix<Complex64> {
    let n = sys.nx();
    let d = to_complex(sys.d());
    if n == 0 {
        return d;
    }
    let mut m = -to_complex(sys.a());
    for i in 0..n {
        m[(i, i)] += Complex64::new(0.0, w);
    }
    let x = m
        .lu()
        .solve(&to_complex(sys.b()))
        .expect("jw I - A is invertible at the reference frequencies");
    to_complex(sys.c()) * x + d
}

/// Frobenius norm of a complex matrix.
pub fn fro(m: &DMatrix<Complex64>) -> f64 {
    m.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}

/// `|a - b|_F / |b|_F` (the absolute difference when `b` is zero).
pub fn rel_err_c(a: &DMatrix<Complex64>, b: &DMatrix<Complex64>) -> f64 {
    assert_eq!(a.shape(), b.shape(), "shapes differ");
    let diff = fro(&(a - b));
    let scale = fro(b);
    if scale == 0.0 {
        diff
    } else {
        diff / scale
    }
}

/// `|a - b|_F / |b|_F` for real matrices (the absolute difference when `b` is zero).
pub fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape(), "shapes differ");
    let diff = (a - b).norm();
    let scale = b.norm();
    if scale == 0.0 {
        diff
    } else {
        diff / scale
    }
}

/// `n` frequencies log-spaced over `[lo, hi]` rad/s, computed here (not with
/// the library's `logspace`) so that the tests do not depend on it.
pub fn log_frequencies(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / (n - 1) as f64))
        .collect()
}

/// `n` random frequencies, log-uniform over `[lo, hi]` rad/s.
pub fn random_frequencies(rng: &mut StdRng, lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|_| 10f64.powf(rng.gen_range(lo.log10()..hi.log10())))
        .collect()
}

/// Sorts complex numbers by real part, then imaginary part.
pub fn sorted(mut v: Vec<Complex64>) -> Vec<Complex64> {
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

/// Largest distance between two multisets of complex numbers, matched
/// greedily (each element of `a` to the nearest unused element of `b`).
pub fn match_distance(a: &[Complex64], b: &[Complex64]) -> f64 {
    assert_eq!(a.len(), b.len(), "different counts: {a:?} vs {b:?}");
    let mut used = vec![false; b.len()];
    let mut worst = 0.0f64;
    for x in a {
        let (k, dist) = b
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, y)| (k, (x - y).norm()))
            .min_by(|p, q| p.1.total_cmp(&q.1))
            .expect("same length");
        used[k] = true;
        worst = worst.max(dist);
    }
    worst
}

/// `sys` as the fixed-size state space of generated code.
pub fn fixed<const N: usize, const U: usize, const Y: usize>(sys: &StateSpace) -> Fixed<N, U, Y> {
    let mut f = Fixed::zeroed();
    for i in 0..N {
        for j in 0..N {
            f.a[i][j] = sys.a()[(i, j)];
        }
        for j in 0..U {
            f.b[i][j] = sys.b()[(i, j)];
        }
    }
    for i in 0..Y {
        for j in 0..N {
            f.c[i][j] = sys.c()[(i, j)];
        }
        for j in 0..U {
            f.d[i][j] = sys.d()[(i, j)];
        }
    }
    f
}

/// `A` block diagonal with the given 2x2 and 1x1 blocks, in a random
/// orthogonal basis; random `B`, `C`, `D`.
pub fn in_random_basis(seed: u64, blocks: &[DMatrix<f64>], nu: usize, ny: usize) -> StateSpace {
    let n: usize = blocks.iter().map(|b| b.nrows()).sum();
    let mut a = DMatrix::zeros(n, n);
    let mut k = 0;
    for blk in blocks {
        let s = blk.nrows();
        a.view_mut((k, k), (s, s)).copy_from(blk);
        k += s;
    }
    let mut r = rng(seed);
    let q = orthogonal(&mut r, n);
    let a = &q * a * q.transpose();
    StateSpace::new(
        a,
        uniform(&mut r, n, nu),
        uniform(&mut r, ny, n),
        uniform(&mut r, ny, nu),
    )
    .unwrap()
}

/// A structural mode `[[0, 1], [-w^2, -2 zeta w]]`.
pub fn mode(w: f64, zeta: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * zeta * w])
}

/// Assembles a model description given as TOML text; `file` names it in errors.
pub fn build_model(text: &str, file: &str) -> sdt::Result<sdt::assembly::Model> {
    let spec = sdt::spec::ModelSpec::from_toml(text, file)?;
    sdt::assembly::build(&spec, file, std::path::Path::new("."))
}

/// The static gain `D` of a model with the parameters `values` fixed
/// (parameters the model does not depend on are checked and ignored).
pub fn gain_at(model: &sdt::assembly::Model, values: &[(&str, f64)]) -> DMatrix<f64> {
    model
        .substitute(values)
        .unwrap()
        .nominal()
        .unwrap()
        .d()
        .clone()
}

/// The exact 1-norm condition number of the loop `I - D22 Delta` of `lft`
/// at physical parameter values `values` (infinite when singular).
pub fn loop_condition(lft: &sdt::lft::Lft, values: &[(&str, f64)]) -> f64 {
    let per_block = lft.normalised(values).unwrap();
    let mut delta = Vec::new();
    for (b, &d) in lft.blocks().iter().zip(&per_block) {
        delta.extend(std::iter::repeat_n(d, b.occurrences));
    }
    let nw = delta.len();
    let (no, nc) = (lft.nx() + lft.ny(), lft.nx() + lft.nu());
    let m = lft.m();
    let loop_matrix = DMatrix::from_fn(nw, nw, |i, j| {
        f64::from(i == j) - m[(no + i, nc + j)] * delta[j]
    });
    let norm1 = |x: &DMatrix<f64>| {
        (0..x.ncols())
            .map(|j| x.column(j).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    match loop_matrix.clone().try_inverse() {
        Some(inv) => norm1(&loop_matrix) * norm1(&inv),
        None => f64::INFINITY,
    }
}

/// CODEGEN.md's agreement of the generated A, B, C, D with the runtime:
/// max(1e-12, 10 cond eps) relative, `cond` that of the loop at the point.
pub fn eval_tolerance(lft: &sdt::lft::Lft, values: &[(&str, f64)]) -> f64 {
    (10.0 * loop_condition(lft, values) * f64::EPSILON).max(1e-12)
}
