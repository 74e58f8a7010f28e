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
use crate::linalg::{complex_singular_values, non_finite_result};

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
    /// Magnitude in dB, `20 log10 |G_io(j w_k)|`, of one channel pair over
    /// all frequencies (`-inf` where the entry is exactly 0).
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
    /// Channel names, for errors.
    inputs: Vec<String>,
    outputs: Vec<String>,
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
            inputs: sys.inputs.clone(),
            outputs: sys.outputs.clone(),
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
    ///
    /// Errors if `w` is not finite or negative ([`Error::Argument`]), if
    /// `j w` is a pole, or if the response is not finite.
    pub fn eval_into(&mut self, w: f64, g: &mut DMatrix<Complex64>) -> Result<()> {
        check_frequency(w)?;
        self.solve(w, g)?;
        match g.iter().position(|z| !z.is_finite()) {
            None => Ok(()),
            Some(k) => {
                let (r, c) = (k % self.ny, k / self.ny);
                Err(non_finite_result(
                    &format!("frequency response at w = {w:e} rad/s"),
                    self.outputs.get(r).map_or("?", String::as_str),
                    self.inputs.get(c).map_or("?", String::as_str),
                    g[(r, c)],
                ))
            }
        }
    }

    /// `(j w I - H) X = Q^T B` by elimination, `g = C Q X + D`. The pivots
    /// are compared by `|re| + |im|` and the divisions scaled (Smith), so
    /// that nothing overflows when `w` or the entries of `H` approach the
    /// top of the range: `|jw - h|^2` is never formed.
    fn solve(&mut self, w: f64, g: &mut DMatrix<Complex64>) -> Result<()> {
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
            if cabs1(lu[(k + 1) * n + k]) > cabs1(lu[k * n + k]) {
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
            let l = div(lu[(k + 1) * n + k], pivot);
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
                x[i * nu + c] = div(x[i * nu + c], pivot);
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

/// `|re| + |im|`: a magnitude for pivoting that cannot overflow where
/// `|z|^2` would.
fn cabs1(z: Complex64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// `a / b` by Smith's scaling: the ratio of `b`'s parts first, so that no
/// product of two large parts is formed (`num_complex` divides by
/// `|b|^2`, which overflows for `|b|` above 1e154 and gives NaN).
fn div(a: Complex64, b: Complex64) -> Complex64 {
    if b.re.abs() >= b.im.abs() {
        let r = b.im / b.re;
        let den = b.re + b.im * r;
        Complex64::new((a.re + a.im * r) / den, (a.im - a.re * r) / den)
    } else {
        let r = b.re / b.im;
        let den = b.re * r + b.im;
        Complex64::new((a.re * r + a.im) / den, (a.im * r - a.re) / den)
    }
}

/// A frequency argument (rad/s) must be finite and not negative.
fn check_frequency(w: f64) -> Result<()> {
    let reason = if !w.is_finite() {
        "is not finite"
    } else if w < 0.0 {
        "is negative (the response at -w is the conjugate of that at w)"
    } else {
        return Ok(());
    };
    Err(Error::Argument {
        context: "frequency response".into(),
        reason: format!("frequency {w} rad/s {reason}"),
    })
}

impl StateSpace {
    /// Frequency response at the frequencies `w` (rad/s).
    ///
    /// Errors if a frequency is not finite or negative, if `j w` is a pole,
    /// or if the response is not finite (the entry named).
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
        return Err(Error::Argument {
            context: "logspace".into(),
            reason: format!("need 0 < lo <= hi and n >= 1, got lo = {lo}, hi = {hi}, n = {n}"),
        });
    }
    if n == 1 {
        return Ok(vec![lo]);
    }
    let (a, b) = (lo.log10(), hi.log10());
    Ok((0..n)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / (n - 1) as f64))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lightly damped oscillator, `xd = [[-1, 50], [-50, -1]] x + [0; 3] u`,
    /// `y = [2, 0] x + 0.5 u`: `C B = 0`, `C A B = 300`.
    fn oscillator(scale: f64) -> StateSpace {
        StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[-1.0, 50.0, -50.0, -1.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 3.0 * scale]),
            DMatrix::from_row_slice(1, 2, &[2.0 * scale, 0.0]),
            DMatrix::from_element(1, 1, 0.5),
        )
        .unwrap()
    }

    /// At w = 1e308 the division by `|jw - h|^2` overflowed and the
    /// response was NaN. `G(jw) = D + C B / (jw) + C A B / (jw)^2 + ...`:
    /// with `C B = 0`, `G - D = -C A B / w^2`, which is 3e-398 at w = 1e200
    /// (0 in f64) and -3e-8 at w = 1e5.
    #[test]
    fn the_response_at_huge_frequencies_is_finite_and_right() {
        let s = oscillator(1.0);
        for w in [1e308, 1e300, 1e200, 1e160] {
            let g = s.freqresp(&[w]).unwrap().response[0][(0, 0)];
            assert_eq!(g, Complex64::new(0.5, 0.0), "w = {w:e}");
        }
        // Next terms: C A^2 B / (jw)^3 = -6e-13 j, then relative |A|^2 / w^2 = 2.5e-7.
        let g = s.freqresp(&[1e5]).unwrap().response[0][(0, 0)] - 0.5;
        assert!((g.re + 3e-8).abs() < 1e-6 * 3e-8, "{g}");
        assert!((g.im + 6e-13).abs() < 1e-6 * 6e-13, "{g}");
    }

    /// A frequency that is not finite or negative is a bad argument; a
    /// response that overflows (gains of 1e300 in B and C) is an error
    /// naming the entry, not an infinite value.
    #[test]
    fn bad_frequencies_and_overflowing_responses_are_errors() {
        let s = oscillator(1.0);
        for w in [f64::NAN, f64::INFINITY, -1.0, f64::NEG_INFINITY] {
            let e = s.freqresp(&[1.0, w]).unwrap_err();
            assert!(matches!(e, Error::Argument { .. }), "{e}");
            assert!(
                e.to_string()
                    .starts_with(&format!("frequency response: frequency {w} rad/s is ")),
                "{e}"
            );
        }
        assert!(s.freqresp(&[-0.0]).is_ok());
        let e = oscillator(1e300).freqresp(&[1.0]).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, Error::Numerical { .. }), "{text}");
        assert!(
            text.starts_with(
                "frequency response at w = 1e0 rad/s: the entry (output `y(1)`, input `u(1)`) \
                 is not finite ("
            ) && text.ends_with("): the computation overflowed the range of f64"),
            "{text}"
        );
    }
}
