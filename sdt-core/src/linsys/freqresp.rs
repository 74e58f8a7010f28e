//! Frequency response `G(jw) = C (jw I - A)^-1 B + D` at many frequencies.
//!
//! `A` is reduced once to upper Hessenberg form `H = Q^T A Q` (nalgebra's
//! Householder reduction); at each frequency `(jw I - H) X = Q^T B` is solved
//! by Gaussian elimination with adjacent-row pivoting, which costs `O(n^2)`
//! for the factorisation and `O(n^2)` per input column, instead of the
//! `O(n^3)` of a dense complex LU. Work arrays are allocated once.

use nalgebra::DMatrix;
use num_complex::Complex64;

use super::state_space::StateSpace;
use crate::error::{Error, Result};
use crate::linalg::complex_singular_values;

/// A frequency response: `response[k]` is the `ny x nu` complex matrix
/// `G(j w[k])` (units of the channels), `w` in rad/s.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse {
    /// Frequencies, rad/s.
    pub w: Vec<f64>,
    /// `G(j w[k])`, `ny x nu` each.
    pub response: Vec<DMatrix<Complex64>>,
    /// Input channel names.
    pub inputs: Vec<String>,
    /// Output channel names.
    pub outputs: Vec<String>,
}

impl FrequencyResponse {
    /// Magnitude in dB, `20 log10 |G_io(j w_k)|`, of one channel pair over all frequencies.
    pub fn magnitude_db(&self, output: usize, input: usize) -> Vec<f64> {
        self.response
            .iter()
            .map(|g| 20.0 * g[(output, input)].norm().log10())
            .collect()
    }

    /// Phase in radians of one channel pair over all frequencies, in `(-pi, pi]`.
    pub fn phase(&self, output: usize, input: usize) -> Vec<f64> {
        self.response
            .iter()
            .map(|g| g[(output, input)].arg())
            .collect()
    }

    /// Singular values of `G(j w_k)` at each frequency, largest first.
    /// Errors if the SVD fails (the iteration is bounded).
    pub fn singular_values(&self) -> Result<Vec<Vec<f64>>> {
        self.response
            .iter()
            .zip(&self.w)
            .map(|(g, w)| {
                complex_singular_values(
                    g,
                    &format!("singular values of the frequency response at w = {w:e} rad/s"),
                )
            })
            .collect()
    }
}

/// A model prepared for repeated frequency evaluation: Hessenberg form and
/// transformed input/output matrices, plus the work arrays of one solve.
#[derive(Debug, Clone)]
pub struct FrequencyEvaluator {
    n: usize,
    nu: usize,
    ny: usize,
    /// Hessenberg matrix, row-major.
    h: Vec<f64>,
    /// `Q^T B`, row-major `n x nu`.
    qb: Vec<f64>,
    /// `C Q`, row-major `ny x n`.
    cq: Vec<f64>,
    d: DMatrix<f64>,
    /// Pivot threshold: below it, `jw I - H` is taken as singular.
    tiny: f64,
    lu: Vec<Complex64>,
    x: Vec<Complex64>,
}

impl FrequencyEvaluator {
    /// Balances `sys` and reduces it to Hessenberg form once.
    pub fn new(sys: &StateSpace) -> Self {
        let n = sys.nx();
        let (nu, ny) = (sys.nu(), sys.ny());
        // Exact diagonal balancing first (powers of two): keeps the rounding
        // errors in scale with the poles of badly scaled structural models.
        let mut a = sys.a.transpose(); // row-major
        let mut scale = vec![1.0; n];
        crate::generated::balance_row_major(a.as_mut_slice(), n, &mut scale);
        let a = a.transpose();
        let b = DMatrix::from_fn(n, nu, |i, j| sys.b[(i, j)] / scale[i]);
        let c = DMatrix::from_fn(ny, n, |i, j| sys.c[(i, j)] * scale[j]);
        let (q, h) = if n > 0 {
            nalgebra::linalg::Hessenberg::new(a).unpack()
        } else {
            (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0))
        };
        let qb = q.transpose() * &b;
        let cq = &c * &q;
        let row_major = |m: &DMatrix<f64>| -> Vec<f64> { m.transpose().as_slice().to_vec() };
        let scale = h
            .iter()
            .fold(0.0f64, |s, x| s.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        FrequencyEvaluator {
            n,
            nu,
            ny,
            h: row_major(&h),
            qb: row_major(&qb),
            cq: row_major(&cq),
            d: sys.d.clone(),
            tiny: scale * f64::EPSILON,
            lu: vec![Complex64::default(); n * n],
            x: vec![Complex64::default(); n * nu],
        }
    }

    /// `G(j w)` at one frequency `w` (rad/s).
    pub fn eval(&mut self, w: f64) -> Result<DMatrix<Complex64>> {
        let mut g = DMatrix::from_fn(self.ny, self.nu, |i, j| Complex64::new(self.d[(i, j)], 0.0));
        self.eval_into(w, &mut g)?;
        Ok(g)
    }

    /// `G(j w)` written into `g` (`ny x nu`), without allocating.
    pub fn eval_into(&mut self, w: f64, g: &mut DMatrix<Complex64>) -> Result<()> {
        if !w.is_finite() {
            return Err(Error::numerical(
                "frequency response",
                format!("frequency {w} is not finite"),
            ));
        }
        let (n, nu, ny) = (self.n, self.nu, self.ny);
        let jw = Complex64::new(0.0, w);
        let (lu, x) = (&mut self.lu, &mut self.x);
        // lu = jw I - H (only the Hessenberg band and above are read), x = Q^T B.
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                lu[i * n + j] = Complex64::new(-self.h[i * n + j], 0.0);
            }
            lu[i * n + i] += jw;
        }
        for (xi, &bi) in x.iter_mut().zip(&self.qb) {
            *xi = Complex64::new(bi, 0.0);
        }
        // Elimination of the sub-diagonal with pivoting between adjacent rows.
        for k in 0..n.saturating_sub(1) {
            if lu[(k + 1) * n + k].norm_sqr() > lu[k * n + k].norm_sqr() {
                for j in k..n {
                    lu.swap(k * n + j, (k + 1) * n + j);
                }
                for j in 0..nu {
                    x.swap(k * nu + j, (k + 1) * nu + j);
                }
            }
            let pivot = lu[k * n + k];
            if pivot.norm() <= self.tiny {
                return Err(Error::PoleAtFrequency { w });
            }
            let l = lu[(k + 1) * n + k] / pivot;
            if l != Complex64::default() {
                for j in k + 1..n {
                    let ukj = lu[k * n + j];
                    lu[(k + 1) * n + j] -= l * ukj;
                }
                for j in 0..nu {
                    let xkj = x[k * nu + j];
                    x[(k + 1) * nu + j] -= l * xkj;
                }
            }
        }
        // Back substitution with the upper-triangular factor.
        for i in (0..n).rev() {
            let pivot = lu[i * n + i];
            if pivot.norm() <= self.tiny {
                return Err(Error::PoleAtFrequency { w });
            }
            let inv = 1.0 / pivot;
            for j in i + 1..n {
                let uij = lu[i * n + j];
                if uij != Complex64::default() {
                    for c in 0..nu {
                        let xjc = x[j * nu + c];
                        x[i * nu + c] -= uij * xjc;
                    }
                }
            }
            for c in 0..nu {
                x[i * nu + c] *= inv;
            }
        }
        // G = C Q X + D
        for r in 0..ny {
            for c in 0..nu {
                let mut acc = Complex64::new(self.d[(r, c)], 0.0);
                for k in 0..n {
                    acc += self.cq[r * n + k] * x[k * nu + c];
                }
                g[(r, c)] = acc;
            }
        }
        Ok(())
    }
}

impl StateSpace {
    /// Frequency response at the frequencies `w` (rad/s).
    ///
    /// Errors if a frequency is not finite or `j w` is a pole.
    pub fn freqresp(&self, w: &[f64]) -> Result<FrequencyResponse> {
        let mut evaluator = FrequencyEvaluator::new(self);
        let response = w
            .iter()
            .map(|&wk| evaluator.eval(wk))
            .collect::<Result<Vec<_>>>()?;
        Ok(FrequencyResponse {
            w: w.to_vec(),
            response,
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
        })
    }
}

/// `n` frequencies spaced logarithmically from `lo` to `hi` (rad/s), both included.
pub fn logspace(lo: f64, hi: f64, n: usize) -> Result<Vec<f64>> {
    if !(lo > 0.0 && hi >= lo && hi.is_finite()) || n == 0 {
        return Err(Error::numerical(
            "logspace",
            format!("need 0 < lo <= hi and n >= 1, got lo = {lo}, hi = {hi}, n = {n}"),
        ));
    }
    if n == 1 {
        return Ok(vec![lo]);
    }
    let (a, b) = (lo.log10(), hi.log10());
    Ok((0..n)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / (n - 1) as f64))
        .collect())
}
