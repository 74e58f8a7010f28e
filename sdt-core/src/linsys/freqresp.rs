//! Frequency response `G(jw) = C (jw I - A)^-1 B + D` at many frequencies,
//! on the runtime's kernels (`sdt_runtime::freq_response`, the code the
//! generated models run): `A` is balanced, reduced once to Hessenberg and
//! real Schur form and split into well-conditioned diagonal groups; at each
//! frequency a group of one or two states is a closed form (`4 ny nu`
//! flops per state), a larger group (close or defective poles) a Hessenberg
//! solve. Work arrays are allocated once per evaluator.

use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt_runtime::freq_response::{self as kernel, Arrays, Shape};
use sdt_runtime::Status;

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

/// A model prepared for repeated frequency evaluation: the block-diagonal
/// form of the runtime kernel (`sdt_runtime::freq_response::prepare`) in
/// vectors, plus the work arrays of one evaluation.
#[derive(Debug, Clone)]
pub struct FrequencyEvaluator {
    shape: Shape,
    t: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    groups: Vec<(usize, usize)>,
    pair_det: Vec<f64>,
    pair_trace: Vec<f64>,
    pair_size: Vec<f64>,
    real_pole: Vec<f64>,
    terms: Vec<f64>,
    ur: Vec<f64>,
    ui: Vec<f64>,
    xr: Vec<f64>,
    xi: Vec<f64>,
    vr: Vec<f64>,
    vi: Vec<f64>,
    wr: Vec<f64>,
    wi: Vec<f64>,
    coef: Vec<f64>,
    /// Two responses, row-major `ny x nu`: a single frequency is evaluated
    /// as a pair with itself, so that it takes the same arithmetic (and
    /// gives the same bits) as in a batch.
    pair_out: Vec<Complex64>,
    /// One response, row-major.
    single: Vec<Complex64>,
    /// The model as given (row-major), for the frequencies from
    /// [`HUGE_FREQUENCY`] on.
    model: [Vec<f64>; 4],
    /// Channel names, for errors.
    inputs: Vec<String>,
    outputs: Vec<String>,
}

/// From this frequency on (rad/s, `2^256`), `|det(j w I - T_g)|^2` of the
/// kernel's closed forms overflows (and `w^2` from 1.3e154 on): such a
/// frequency is evaluated on the model scaled by a power of two `s` near
/// `w`, `C (j (w / s) I - A / s)^-1 (B / s) + D`, exactly the same transfer
/// function.
const HUGE_FREQUENCY: f64 = f64::from_bits((1023 + 256) << 52);

/// Row-major copy of `m`.
fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

impl FrequencyEvaluator {
    /// Balances `sys`, reduces it to Hessenberg and real Schur form and
    /// splits it into diagonal groups, once (about `25 n^3` flops).
    pub fn new(sys: &StateSpace) -> Self {
        let model = [
            row_major(&sys.a),
            row_major(&sys.b),
            row_major(&sys.c),
            row_major(&sys.d),
        ];
        Self::from_row_major(
            sys.nx(),
            sys.nu(),
            sys.ny(),
            model,
            &sys.inputs,
            &sys.outputs,
        )
    }

    /// [`FrequencyEvaluator::new`] on the row-major `[A, B, C, D]`.
    fn from_row_major(
        n: usize,
        nu: usize,
        ny: usize,
        model: [Vec<f64>; 4],
        inputs: &[String],
        outputs: &[String],
    ) -> Self {
        let m = ny * nu;
        let mut ev = FrequencyEvaluator {
            shape: Shape::new(n, nu, ny),
            t: vec![0.0; n * n],
            b: vec![0.0; n * nu],
            c: vec![0.0; ny * n],
            d: vec![0.0; m],
            groups: vec![(0, 0); n],
            pair_det: vec![0.0; n],
            pair_trace: vec![0.0; n],
            pair_size: vec![0.0; n],
            real_pole: vec![0.0; n],
            terms: vec![0.0; n * m],
            ur: vec![0.0; n * n],
            ui: vec![0.0; n * n],
            xr: vec![0.0; n * nu],
            xi: vec![0.0; n * nu],
            vr: vec![0.0; n],
            vi: vec![0.0; n],
            wr: vec![0.0; nu],
            wi: vec![0.0; nu],
            coef: vec![0.0; 4 * n],
            pair_out: vec![Complex64::default(); 2 * m],
            single: vec![Complex64::default(); m],
            model: [Vec::new(), Vec::new(), Vec::new(), Vec::new()],
            inputs: inputs.to_vec(),
            outputs: outputs.to_vec(),
        };
        let mut shape = ev.shape;
        let [a, b, c, d] = &model;
        kernel::prepare(&mut shape, &mut ev.arrays(), a, b, c, d, true);
        ev.shape = shape;
        ev.model = model;
        ev
    }

    /// `G(j w)` into `out` (row-major `ny x nu`) for one finite,
    /// non-negative `w`: the kernel's status.
    fn eval_one(&mut self, w: f64, out: &mut [Complex64]) -> Status {
        let m = self.shape.ny() * self.shape.nu();
        if w >= HUGE_FREQUENCY {
            // s = 2^floor(log2 w): w / s in [1, 2), the scaling exact.
            let s = f64::from_bits(w.to_bits() & (0x7ff << 52));
            let [a, b, c, d] = &self.model;
            let scaled = [
                a.iter().map(|x| x / s).collect(),
                b.iter().map(|x| x / s).collect(),
                c.clone(),
                d.clone(),
            ];
            let (n, nu, ny) = (self.shape.nx(), self.shape.nu(), self.shape.ny());
            let mut ev = Self::from_row_major(n, nu, ny, scaled, &[], &[]);
            return ev.eval_one(w / s, out);
        }
        let shape = self.shape;
        let mut pair = std::mem::take(&mut self.pair_out);
        let status = kernel::eval_many(&shape, &mut self.arrays(), &[w, w], &mut pair);
        out[..m].copy_from_slice(&pair[..m]);
        self.pair_out = pair;
        status
    }

    /// The vectors as the kernel's slices.
    fn arrays(&mut self) -> Arrays<'_> {
        Arrays {
            t: &mut self.t,
            b: &mut self.b,
            c: &mut self.c,
            d: &mut self.d,
            groups: &mut self.groups,
            pair_det: &mut self.pair_det,
            pair_trace: &mut self.pair_trace,
            pair_size: &mut self.pair_size,
            real_pole: &mut self.real_pole,
            terms: &mut self.terms,
            ur: &mut self.ur,
            ui: &mut self.ui,
            xr: &mut self.xr,
            xi: &mut self.xi,
            vr: &mut self.vr,
            vi: &mut self.vi,
            wr: &mut self.wr,
            wi: &mut self.wi,
            coef: &mut self.coef,
        }
    }

    /// `G(j w_k)` into `out[k * ny * nu..]` (row-major) for the finite,
    /// non-negative frequencies `w`, an odd last one paired with itself:
    /// the kernel's status.
    fn kernel_eval(&mut self, w: &[f64], out: &mut [Complex64]) -> Status {
        let m = self.shape.ny() * self.shape.nu();
        if w.iter().any(|&x| x >= HUGE_FREQUENCY) {
            let mut status = Status::OK;
            for (k, &wk) in w.iter().enumerate() {
                status |= self.eval_one(wk, &mut out[k * m..(k + 1) * m]);
            }
            return status;
        }
        let shape = self.shape;
        let even = w.len() - w.len() % 2;
        let mut status = kernel::eval_many(&shape, &mut self.arrays(), &w[..even], out);
        if even < w.len() {
            let last = w[even];
            let mut pair = std::mem::take(&mut self.pair_out);
            status |= kernel::eval_many(&shape, &mut self.arrays(), &[last, last], &mut pair);
            out[even * m..(even + 1) * m].copy_from_slice(&pair[..m]);
            self.pair_out = pair;
        }
        status
    }

    /// The error of the response `g` (row-major `ny x nu`) at `w` with the
    /// kernel's status `status`: a pole first, then the first entry that is
    /// not finite (column-major order).
    fn check(&self, w: f64, status: Status, g: &[Complex64]) -> Result<()> {
        if status.is_ok() {
            return Ok(());
        }
        if status.contains(Status::SINGULAR) {
            return Err(Error::PoleAtFrequency { w });
        }
        let (nu, ny) = (self.shape.nu(), self.shape.ny());
        for c in 0..nu {
            for r in 0..ny {
                let z = g[r * nu + c];
                if !z.is_finite() {
                    return Err(non_finite_result(
                        &format!("frequency response at w = {w:e} rad/s"),
                        self.outputs.get(r).map_or("?", String::as_str),
                        self.inputs.get(c).map_or("?", String::as_str),
                        z,
                    ));
                }
            }
        }
        Ok(())
    }

    /// `G(j w)` at one frequency `w` (rad/s).
    pub fn eval(&mut self, w: f64) -> Result<DMatrix<Complex64>> {
        let (nu, ny) = (self.shape.nu(), self.shape.ny());
        let mut g = DMatrix::zeros(ny, nu);
        self.eval_into(w, &mut g)?;
        Ok(g)
    }

    /// `G(j w)` written into `g` (`ny x nu`), without allocating (but for
    /// `w` from [`HUGE_FREQUENCY`] on).
    ///
    /// Errors if `w` is not finite or negative ([`Error::Argument`]), if
    /// `j w` is a pole, or if the response is not finite.
    pub fn eval_into(&mut self, w: f64, g: &mut DMatrix<Complex64>) -> Result<()> {
        check_frequency(w)?;
        let (nu, ny) = (self.shape.nu(), self.shape.ny());
        let mut one = std::mem::take(&mut self.single);
        let status = self.eval_one(w, &mut one);
        let result = self.check(w, status, &one);
        if result.is_ok() {
            for r in 0..ny {
                for c in 0..nu {
                    g[(r, c)] = one[r * nu + c];
                }
            }
        }
        self.single = one;
        result
    }

    /// `G(j w_k)` for every `k`, the first error in the order of `w`.
    fn eval_all(&mut self, w: &[f64]) -> Result<Vec<DMatrix<Complex64>>> {
        let (nu, ny) = (self.shape.nu(), self.shape.ny());
        let m = ny * nu;
        // The frequencies before the first bad argument are evaluated in
        // one batch; a bad argument is reported after their errors.
        let bad = w.iter().position(|&x| check_frequency(x).is_err());
        let good = &w[..bad.unwrap_or(w.len())];
        let mut out = vec![Complex64::default(); good.len() * m];
        let status = self.kernel_eval(good, &mut out);
        if !status.is_ok() {
            // Which frequency: each again on its own (the same bits).
            let mut one = vec![Complex64::default(); m];
            for &wk in good {
                let s = self.eval_one(wk, &mut one);
                self.check(wk, s, &one)?;
            }
        }
        if let Some(k) = bad {
            check_frequency(w[k])?;
        }
        if m == 0 {
            return Ok(vec![DMatrix::zeros(ny, nu); w.len()]);
        }
        Ok(out
            .chunks_exact(m)
            .map(|g| DMatrix::from_fn(ny, nu, |r, c| g[r * nu + c]))
            .collect())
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
        let response = FrequencyEvaluator::new(self).eval_all(w)?;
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
