//! Types and kernels shared by generated models (see the crate docs).

mod balance;
mod block_diagonal;
mod closed_form;
mod expm;
mod freq_response;
mod hessenberg;
mod schur;
#[cfg(target_arch = "x86_64")]
mod simd;

pub use balance::balance_row_major;
pub use expm::{expm, zero_order_hold};
pub use freq_response::FreqResponse;
pub use num_complex::Complex64;

/// From this many frequencies on, [`Model::freq_response_many`] prepares the
/// block-diagonal form ([`FreqResponse::new`]); below, the Hessenberg form
/// ([`FreqResponse::hessenberg`]), cheaper to prepare.
pub const BLOCK_DIAGONAL_FROM: usize = 16;

/// `0` when every parameter lies in its range and the results are finite.
pub const OK: i32 = 0;
/// A parameter lies outside its declared range (the model is still evaluated).
pub const OUT_OF_RANGE: i32 = 1;
/// A pivot vanished: `j w` is (numerically) a pole, or a matrix to invert
/// is singular; the results may hold infinities or NaNs.
pub const SINGULAR: i32 = 2;

/// A state-space model of fixed size: `xd = A x + B u`, `y = C x + D u`
/// (or, after [`Model::discretize`], `x[k+1] = Ad x[k] + Bd u[k]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateSpace<const NX: usize, const NU: usize, const NY: usize> {
    /// State matrix, `a[row][column]`.
    pub a: [[f64; NX]; NX],
    /// Input matrix.
    pub b: [[f64; NU]; NX],
    /// Output matrix.
    pub c: [[f64; NX]; NY],
    /// Feedthrough matrix.
    pub d: [[f64; NU]; NY],
}

impl<const NX: usize, const NU: usize, const NY: usize> StateSpace<NX, NU, NY> {
    /// All matrices zero.
    pub const fn zeroed() -> Self {
        StateSpace {
            a: [[0.0; NX]; NX],
            b: [[0.0; NU]; NX],
            c: [[0.0; NX]; NY],
            d: [[0.0; NU]; NY],
        }
    }
}

impl<const NX: usize, const NU: usize, const NY: usize> Default for StateSpace<NX, NU, NY> {
    fn default() -> Self {
        Self::zeroed()
    }
}

/// What a generated model says about one of its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamInfo {
    /// Name (also the field of the model's `Params`).
    pub name: &'static str,
    /// Nominal value (SI; radians for angles).
    pub nominal: f64,
    /// Lower end of the range.
    pub lo: f64,
    /// Upper end of the range.
    pub hi: f64,
    /// A joint angle (the model depends on `tan(theta / 4)`).
    pub angle: bool,
    /// Occurrences in the LFT (0: the model does not depend on it).
    pub occurrences: usize,
}

/// A generated model: a zero-sized type per model, with its sizes as the
/// const parameters (stable Rust cannot size arrays by associated consts,
/// so the sizes are both const parameters and the consts `NX`, `NU`, `NY`).
///
/// The `*_into` methods return a status: [`OK`], [`OUT_OF_RANGE`] (the
/// model is still evaluated at the values given) or [`SINGULAR`].
pub trait Model<const NX: usize, const NU: usize, const NY: usize> {
    /// Model name.
    const NAME: &'static str;
    /// Number of states.
    const NX: usize = NX;
    /// Number of inputs.
    const NU: usize = NU;
    /// Number of outputs.
    const NY: usize = NY;
    /// Parameters, in declaration order (the fields of `Params`).
    const PARAMS: &'static [ParamInfo];
    /// Input names.
    const INPUT_NAMES: [&'static str; NU];
    /// Output names.
    const OUTPUT_NAMES: [&'static str; NY];
    /// One `f64` field per parameter (physical units).
    type Params: Copy;

    /// Every parameter at its nominal value.
    fn nominal() -> Self::Params;
    /// Parameters from values in declaration order (missing ones nominal).
    fn params_from_slice(values: &[f64]) -> Self::Params;
    /// [`OK`], or [`OUT_OF_RANGE`] if a parameter is outside its range or not finite.
    fn status(p: &Self::Params) -> i32;
    /// `A, B, C, D` at `p`, written into `out`.
    fn eval_into(p: &Self::Params, out: &mut StateSpace<NX, NU, NY>) -> i32;

    /// `A, B, C, D` at `p`.
    fn eval(p: &Self::Params) -> StateSpace<NX, NU, NY> {
        let mut out = StateSpace::zeroed();
        Self::eval_into(p, &mut out);
        out
    }

    /// `G(j w)` at one frequency (rad/s), written into `out`.
    fn freq_response_into(p: &Self::Params, w: f64, out: &mut [[Complex64; NU]; NY]) -> i32 {
        let mut ss = StateSpace::zeroed();
        let status = Self::eval_into(p, &mut ss);
        let mut f = FreqResponse::hessenberg(&ss);
        status.max(f.eval(w, out))
    }

    /// `G(j w) = C (j w I - A)^-1 B + D` at one frequency (rad/s).
    fn freq_response(p: &Self::Params, w: f64) -> [[Complex64; NU]; NY] {
        let mut out = [[Complex64::new(0.0, 0.0); NU]; NY];
        Self::freq_response_into(p, w, &mut out);
        out
    }

    /// `G(j w_k)` into `out[k]` for `k < min(w.len(), out.len())`; the
    /// model is evaluated and reduced once (block-diagonal form from
    /// [`BLOCK_DIAGONAL_FROM`] frequencies on, else Hessenberg form).
    fn freq_response_many(p: &Self::Params, w: &[f64], out: &mut [[[Complex64; NU]; NY]]) -> i32 {
        let mut ss = StateSpace::zeroed();
        let status = Self::eval_into(p, &mut ss);
        let mut f = if w.len().min(out.len()) >= BLOCK_DIAGONAL_FROM {
            FreqResponse::new(&ss)
        } else {
            FreqResponse::hessenberg(&ss)
        };
        status.max(f.eval_many(w, out))
    }

    /// Zero-order-hold discretisation with step `dt` (s), written into `out`.
    fn discretize_into(p: &Self::Params, dt: f64, out: &mut StateSpace<NX, NU, NY>) -> i32;

    /// Zero-order-hold discretisation with step `dt` (s): `a`, `b` hold `Ad`, `Bd`.
    fn discretize(p: &Self::Params, dt: f64) -> StateSpace<NX, NU, NY> {
        let mut out = StateSpace::zeroed();
        Self::discretize_into(p, dt, &mut out);
        out
    }
}

/// Square root (libm: the same in `std` and `no_std` builds).
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Tangent (libm).
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// `y += a x`: one term of the loop solve or of the output product of a
/// generated `eval`.
#[inline]
pub fn axpy<const N: usize>(a: f64, x: &[f64; N], y: &mut [f64; N]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// Adds `acc`, a row of `[B2; D12] W` on the columns `cols` of `[x; u]`,
/// into the row `[x_row u_row]` of `[A B]` or `[C D]`.
#[inline]
pub fn scatter_add<const K: usize, const NX: usize, const NU: usize>(
    acc: &[f64; K],
    cols: &[usize; K],
    x_row: &mut [f64; NX],
    u_row: &mut [f64; NU],
) {
    for (&c, &v) in cols.iter().zip(acc) {
        if c < NX {
            x_row[c] += v;
        } else {
            u_row[c - NX] += v;
        }
    }
}

/// Solves `a x = b` in place (`b` becomes `x`) by LU with partial pivoting;
/// `a` is overwritten. Returns [`SINGULAR`] if a pivot is zero (the result
/// then holds infinities or NaNs), else [`OK`].
pub fn lu_solve<const S: usize, const K: usize>(
    a: &mut [[f64; S]; S],
    b: &mut [[f64; K]; S],
) -> i32 {
    let mut status = OK;
    for k in 0..S {
        let mut p = k;
        let mut big = a[k][k].abs();
        for i in k + 1..S {
            if a[i][k].abs() > big {
                big = a[i][k].abs();
                p = i;
            }
        }
        if p != k {
            a.swap(p, k);
            b.swap(p, k);
        }
        let pivot = a[k][k];
        if pivot == 0.0 {
            status = SINGULAR;
        }
        let inv = 1.0 / pivot;
        for i in k + 1..S {
            let l = a[i][k] * inv;
            if l != 0.0 {
                for j in k + 1..S {
                    a[i][j] -= l * a[k][j];
                }
                for j in 0..K {
                    b[i][j] -= l * b[k][j];
                }
            }
        }
    }
    for i in (0..S).rev() {
        for j in i + 1..S {
            let u = a[i][j];
            if u != 0.0 {
                for c in 0..K {
                    b[i][c] -= u * b[j][c];
                }
            }
        }
        let inv = 1.0 / a[i][i];
        for c in 0..K {
            b[i][c] *= inv;
        }
    }
    status
}
