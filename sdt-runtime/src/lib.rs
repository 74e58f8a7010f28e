//! The `no_std` runtime shared by every model that sdt generates
//! (CODEGEN.md): the [`GeneratedModel`] trait, the fixed-size
//! [`FixedStateSpace`], parameter metadata, and the numerical kernels the
//! generated code calls: LU with partial pivoting
//! and a 1-norm condition estimate (the [`Status`] of a loop solve);
//! the frequency response, prepared once per parameter point by a
//! Householder Hessenberg reduction, a Francis QR real Schur form and a
//! well-conditioned block diagonalisation, then `4 NY NU` flops per state
//! and frequency; zero-order hold by a Pade-13 matrix exponential.
//!
//! Each kernel is written once, on row-major slices with their sizes and
//! caller-provided work space, in its module ([`lu`], [`balance`],
//! [`hessenberg`], [`schur`], [`block_diagonal`], [`freq_response`],
//! [`closed_form`], [`expm`]): `sdt_core`'s run-time path
//! (`StateSpace::freqresp`) calls them with vectors. The const-generic
//! functions at the crate root ([`lu_solve`], [`zero_order_hold`],
//! [`PreparedResponse`], ...), which the generated code calls, are thin
//! wrappers lending fixed-size arrays to them. The C kernels of
//! `sdt codegen --lang c` carry the same names (`sdt_lu_factor`,
//! `sdt_hessenberg_reduce`, ...).
//!
//! The items are at the crate root. The facade re-exports the crate as
//! `sdt::runtime`, `sdt-core` as `sdt_core::runtime`; the former paths
//! `sdt_core::generated` and [`generated`] (with the former names
//! `StateSpace`, `Model`, `FreqResponse`) stay for code generated before.
//!
//! Nothing here allocates, recurses or panics on finite input: sizes are
//! const generics or slice lengths, loop bounds follow from them.
#![cfg_attr(not(test), no_std)]
#![allow(clippy::needless_range_loop)]

pub mod balance;
pub mod block_diagonal;
pub mod c_source;
pub mod closed_form;
pub mod expm;
mod fixed;
pub mod freq_response;
pub mod hessenberg;
pub mod instantiate;
pub mod lu;
pub mod schur;
#[cfg(target_arch = "x86_64")]
mod simd;
mod status;

pub use status::Status;

/// The runtime in single precision, for processors without a
/// double-precision unit (`sdt codegen --precision f32`): the same items
/// (the kernel modules, [`f32::FixedStateSpace`], [`f32::GeneratedModel`],
/// [`f32::PreparedResponse`], ...) on `f32` and [`num_complex::Complex32`],
/// instantiated by the build script from the `f64` sources of this crate
/// with the token map of [`instantiate`] (so each kernel is written once).
/// [`Status`] is shared. The thresholds are restated for `f32`:
/// [`f32::CONDITION_LIMIT`] is [`instantiate::CONDITION_LIMIT_F32`]; the
/// pole test, the Schur deflation and the block-diagonal pivot test use
/// `f32::EPSILON` and `f32::MIN_POSITIVE`. On x86_64 the AVX2 path of the
/// closed-form sum is `f64`-only: the `f32` sum is the portable loop.
#[allow(clippy::all, missing_docs)]
pub mod f32 {
    include!(concat!(env!("OUT_DIR"), "/f32/mod.rs"));
}

/// A floating-point type of the runtime (`f32` or `f64`), for the few
/// items shared by both precisions ([`Status::finite`]).
pub trait Real: Copy + sealed::Sealed {
    /// Neither infinite nor NaN.
    fn is_finite(self) -> bool;
}

impl Real for f64 {
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}

impl Real for f32 {
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for f32 {}
}

// precision: begin. The build script instantiates the items from here to
// `precision: end` in `f32` (module `f32`); write them in `f64`.
pub use balance::balance_row_major;
pub use fixed::{
    expm, inverse_norm1_estimate, lu_factor, lu_solve, lu_solve_cond, lu_solve_factored,
    lu_solve_transposed, lu_solve_transposed_factored, lu_solve_vector, norm1, zero_order_hold,
};
pub use freq_response::PreparedResponse;
pub use num_complex::Complex64;

/// From this many frequencies on, [`GeneratedModel::freq_response_many`]
/// prepares the block-diagonal form ([`PreparedResponse::new`]); below, the
/// Hessenberg form ([`PreparedResponse::hessenberg`]), cheaper to prepare.
pub const BLOCK_DIAGONAL_FROM: usize = 16;

/// Condition number above which a loop solve is reported
/// [`Status::SINGULAR`]: the threshold above which the library's runtime
/// evaluation refuses to invert `I - D22 Delta` (`sdt_core::linalg::CONDITION_LIMIT`),
/// about `1 / (1e4 eps)`, i.e. at least four significant digits survive.
pub const CONDITION_LIMIT: f64 = 1e12;

/// A state-space model of fixed size: `xd = A x + B u`, `y = C x + D u`
/// (or, after [`GeneratedModel::discretize`], `x[k+1] = Ad x[k] + Bd u[k]`).
/// Fixed-size arrays, named apart from `sdt_core`'s dynamic `StateSpace`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedStateSpace<const NX: usize, const NU: usize, const NY: usize> {
    /// State matrix, `a[row][column]`.
    pub a: [[f64; NX]; NX],
    /// Input matrix.
    pub b: [[f64; NU]; NX],
    /// Output matrix.
    pub c: [[f64; NX]; NY],
    /// Feedthrough matrix.
    pub d: [[f64; NU]; NY],
}

impl<const NX: usize, const NU: usize, const NY: usize> FixedStateSpace<NX, NU, NY> {
    /// All matrices zero.
    pub const fn zeroed() -> Self {
        FixedStateSpace {
            a: [[0.0; NX]; NX],
            b: [[0.0; NU]; NX],
            c: [[0.0; NX]; NY],
            d: [[0.0; NU]; NY],
        }
    }
}

impl<const NX: usize, const NU: usize, const NY: usize> FixedStateSpace<NX, NU, NY> {
    /// [`Status::NOT_FINITE`] unless every entry of `A, B, C, D` is finite.
    pub fn finite(&self) -> Status {
        Status::finite(self.a.as_flattened())
            | Status::finite(self.b.as_flattened())
            | Status::finite(self.c.as_flattened())
            | Status::finite(self.d.as_flattened())
    }
}

impl<const NX: usize, const NU: usize, const NY: usize> Default for FixedStateSpace<NX, NU, NY> {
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
/// Named apart from `sdt_core`'s `assembly::Model`, the assembled model the
/// code is generated from.
///
/// Every method returns a [`Status`] (bit flags, [`Status::OK`] on
/// success): the results are finite or the status is not OK, for every
/// input. Out of its range a parameter sets [`Status::OUT_OF_RANGE`] and the
/// model is still evaluated; a [`Status::BAD_ARGUMENT`] computes nothing.
pub trait GeneratedModel<const NX: usize, const NU: usize, const NY: usize> {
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
    /// [`Status::OK`], or [`Status::OUT_OF_RANGE`] if a parameter is outside
    /// its range or not a number.
    fn status(p: &Self::Params) -> Status;
    /// `A, B, C, D` at `p`, written into `out`.
    fn eval_into(p: &Self::Params, out: &mut FixedStateSpace<NX, NU, NY>) -> Status;

    /// `A, B, C, D` at `p`.
    fn eval(p: &Self::Params) -> (FixedStateSpace<NX, NU, NY>, Status) {
        let mut out = FixedStateSpace::zeroed();
        let status = Self::eval_into(p, &mut out);
        (out, status)
    }

    /// `G(j w)` at one frequency (rad/s), written into `out`;
    /// [`Status::BAD_ARGUMENT`] (`out` untouched) if `w` is not finite.
    fn freq_response_into(p: &Self::Params, w: f64, out: &mut [[Complex64; NU]; NY]) -> Status {
        if !w.is_finite() {
            return Status::BAD_ARGUMENT;
        }
        let mut ss = FixedStateSpace::zeroed();
        let status = Self::eval_into(p, &mut ss);
        let mut f = PreparedResponse::hessenberg(&ss);
        status | f.eval(w, out)
    }

    /// `G(j w) = C (j w I - A)^-1 B + D` at one frequency (rad/s).
    fn freq_response(p: &Self::Params, w: f64) -> ([[Complex64; NU]; NY], Status) {
        let mut out = [[Complex64::new(0.0, 0.0); NU]; NY];
        let status = Self::freq_response_into(p, w, &mut out);
        (out, status)
    }

    /// `G(j w_k)` into `out[k]` for every `k < w.len()`; the model is
    /// evaluated and reduced once (block-diagonal form from
    /// [`BLOCK_DIAGONAL_FROM`] frequencies on, else Hessenberg form).
    /// [`Status::BAD_ARGUMENT`] (nothing computed) if a frequency is not
    /// finite or `out` is shorter than `w`.
    fn freq_response_many(
        p: &Self::Params,
        w: &[f64],
        out: &mut [[[Complex64; NU]; NY]],
    ) -> Status {
        if out.len() < w.len() || w.iter().any(|x| !x.is_finite()) {
            return Status::BAD_ARGUMENT;
        }
        let mut ss = FixedStateSpace::zeroed();
        let status = Self::eval_into(p, &mut ss);
        let mut f = if w.len() >= BLOCK_DIAGONAL_FROM {
            PreparedResponse::new(&ss)
        } else {
            PreparedResponse::hessenberg(&ss)
        };
        status | f.eval_many(w, &mut out[..w.len()])
    }

    /// Zero-order-hold discretisation with step `dt` (s), written into
    /// `out`; [`Status::BAD_ARGUMENT`] (`out` untouched) unless `dt` is
    /// positive and finite.
    fn discretize_into(p: &Self::Params, dt: f64, out: &mut FixedStateSpace<NX, NU, NY>) -> Status;

    /// Zero-order-hold discretisation with step `dt` (s): `a`, `b` hold `Ad`, `Bd`.
    fn discretize(p: &Self::Params, dt: f64) -> (FixedStateSpace<NX, NU, NY>, Status) {
        let mut out = FixedStateSpace::zeroed();
        let status = Self::discretize_into(p, dt, &mut out);
        (out, status)
    }
}

/// [`Status::BAD_ARGUMENT`] unless the step `dt` (s) is positive and finite.
pub fn check_step(dt: f64) -> Status {
    if dt > 0.0 && dt.is_finite() {
        Status::OK
    } else {
        Status::BAD_ARGUMENT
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

/// `x . y` in four partial sums, so that the compiler can vectorise it
/// (the Hessenberg reduction's right update, the condition estimate's
/// solves).
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for l in 0..4 {
            acc[l] += a[l] * b[l];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (a, b) in xr.iter().zip(yr) {
        s += a * b;
    }
    s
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
/// into the row `[x_row u_row]` of `[A B]` or `[C D]`. Returns whether
/// the entries written are finite: the others hold the constant part of
/// the model, which the generator checked.
#[inline]
pub fn scatter_add<const K: usize, const NX: usize, const NU: usize>(
    acc: &[f64; K],
    cols: &[usize; K],
    x_row: &mut [f64; NX],
    u_row: &mut [f64; NU],
) -> bool {
    let mut finite = true;
    for (&c, &v) in cols.iter().zip(acc) {
        let entry = if c < NX {
            &mut x_row[c]
        } else {
            &mut u_row[c - NX]
        };
        *entry += v;
        finite &= entry.is_finite();
    }
    finite
}

// precision: end

/// The items under their former path (`...::generated::X`) and former
/// names, for code generated before they moved to the crate root and were
/// renamed.
#[doc(hidden)]
pub mod generated {
    pub use super::*;
    pub use super::{
        FixedStateSpace as StateSpace, GeneratedModel as Model, PreparedResponse as FreqResponse,
    };
}
