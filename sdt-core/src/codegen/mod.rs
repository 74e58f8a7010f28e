//! Code generation (CODEGEN.md): specialised, allocation-free Rust and C99
//! for evaluating a parameterised model at parameter values and for its
//! frequency response and zero-order-hold discretisation.
//!
//! The input is what the model stage produces, a [`Source`]: the LFT (its
//! constant `M`, Delta blocks and channel names), the parameters and a
//! name; an assembled model converts into one, and so does a plain state
//! space (an LFT without Delta blocks). From it one plan is worked out
//! ([`plan`]: constant tables, the loop solve in the order of [`ordering`],
//! the output product over nonzeros), lowered into typed operations with
//! their tables ([`ops`]), which both back ends only print (`rust`, `c`).
//! The names that become identifiers obey [`identifiers`].
//!
//! The frequency response reduces `A` once per call to Hessenberg form
//! (Householder; `O(NX^2 NU)` per frequency), and from
//! `generated::BLOCK_DIAGONAL_FROM` frequencies on further to real Schur form
//! (Francis QR) split into diagonal groups of one or two states where a
//! well-conditioned similarity allows (closed forms, `4 NY NU` flops per
//! state and frequency); the discretisation is `exp([[A, B], [0, 0]] dt)` by
//! Pade-13 scaling and squaring.

mod c;
pub mod identifiers;
mod ops;
mod ordering;
mod plan;
mod precision;
pub use c::{c_runtime, CRuntime};
pub use precision::{
    c_runtime_with_precision, c_with_precision, rust_with_precision, Precision, EVAL_ERROR_F32,
    FREQ_ERROR_F32,
};
mod rust;
mod sensitivity;
mod source;
mod stack;

pub use source::Source;

use crate::error::{Error, Result};
use plan::Plan;
use sensitivity::Sensitivity;

/// The generated Rust module of `source` (CODEGEN.md, Rust): one file that
/// names only the `no_std` runtime, as `sdt_runtime` ([`DEFAULT_RUNTIME`]).
/// `source` is a [`Source`] or an assembled model
/// (`&`[`crate::assembly::Model`]).
pub fn rust<'a>(source: impl Into<Source<'a>>) -> Result<String> {
    rust_with_runtime(source, DEFAULT_RUNTIME)
}

/// The runtime path of [`rust`] and of `sdt codegen --lang rust`: the crate
/// `sdt-runtime` under its own name (a `no_std` crate depending on it
/// alone); a crate that depends on the facade alone uses `::sdt::runtime`.
pub const DEFAULT_RUNTIME: &str = "sdt_runtime";

/// [`rust`] with another path to the runtime module (e.g.
/// `sdt_runtime` in a crate that depends on `sdt-runtime`
/// directly).
pub fn rust_with_runtime<'a>(source: impl Into<Source<'a>>, runtime: &str) -> Result<String> {
    rust_with_precision(source, runtime, Precision::F64)
}

/// `runtime` is printed into `use PATH as rt;`: it must be a Rust path
/// (`sdt_runtime`, `::sdt::runtime`, `crate::rt`), segments of ASCII
/// letters, digits and `_` separated by `::`, with an optional leading `::`.
fn check_runtime_path(runtime: &str) -> Result<()> {
    let body = runtime.strip_prefix("::").unwrap_or(runtime);
    let segment_ok = |s: &str| {
        s.chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && s != "_"
    };
    if body.split("::").all(segment_ok) {
        Ok(())
    } else {
        Err(Error::Argument {
            context: "the runtime path of the generated Rust".into(),
            reason: format!(
                "`{}` is not a Rust path (e.g. `sdt_runtime` or `::sdt::runtime`)",
                crate::names::echo(runtime, 80)
            ),
        })
    }
}

/// The generated C99 pair `(NAME.h, NAME.c)` of `source` (CODEGEN.md,
/// C99), the kernels the model uses inside `NAME.c`; `source` is a
/// [`Source`] or an assembled model (`&`[`crate::assembly::Model`]).
pub fn c<'a>(source: impl Into<Source<'a>>) -> Result<(String, String)> {
    c_with_runtime(source, CRuntime::PerModel)
}

/// [`c`] with the kernels in the model's `.c` or in the shared
/// `sdt_runtime.c` ([`c_runtime`]).
pub fn c_with_runtime<'a>(
    source: impl Into<Source<'a>>,
    runtime: CRuntime,
) -> Result<(String, String)> {
    c_with_precision(source, runtime, Precision::F64)
}

fn codegen_error(reason: String) -> Error {
    Error::Codegen { reason }
}

/// A float literal that reads back to the same `f64` in Rust and C.
pub(crate) fn lit(x: f64) -> String {
    format!("{x:e}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_round_trip() {
        for x in [1.0, -0.0, 1e-300, 123456.789, f64::MAX, 0.1 + 0.2] {
            assert_eq!(lit(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn the_runtime_path_must_be_a_rust_path() {
        for ok in [
            "sdt_runtime",
            "::sdt::runtime",
            "crate::rt",
            "sdt_core::generated",
        ] {
            assert!(check_runtime_path(ok).is_ok(), "{ok}");
        }
        for bad in [
            "",
            "::",
            "a::",
            "x; fn evil() {}",
            "sdt runtime",
            "9rt",
            "_",
            "a::::b",
        ] {
            let e = check_runtime_path(bad).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::Input, "{bad}");
            assert!(e.to_string().contains("is not a Rust path"), "{e}");
        }
    }
}
