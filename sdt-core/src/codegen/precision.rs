//! Single precision (`sdt codegen --precision f32`), for processors
//! without a double-precision unit: the printed `f64` code instantiated in
//! `f32` by the token map of `sdt_runtime::instantiate` (the map the
//! runtime kernels go through too), so that the printers stay written
//! once. C: `float`, the symbols `NAME_f32_...` in `NAME_f32.h` /
//! `NAME_f32.c`, the kernels `sdt_f32_...` (`sdt_f32_runtime.h` with
//! `--runtime shared`): both precisions of a model link into one program.
//! Rust: the same module on `f32` and `Complex32`, naming the runtime's
//! single-precision module (`sdt_runtime::f32`).

use std::fmt::Write;

use super::{check_runtime_path, codegen_error, CRuntime, Plan, Sensitivity, Source};
use crate::error::Result;
use crate::runtime::instantiate::{self, CONDITION_LIMIT_F32};

/// The floating-point type of the generated code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// `double` / `f64` (CODEGEN.md).
    #[default]
    F64,
    /// `float` / `f32`: symbols `NAME_f32_...`, runtime `sdt_f32_...` /
    /// `sdt_runtime::f32`, the thresholds restated for `f32`.
    F32,
}

impl Precision {
    /// What the model name gains in symbols and file names (`""`, `"_f32"`).
    pub fn suffix(self) -> &'static str {
        match self {
            Precision::F64 => "",
            Precision::F32 => "_f32",
        }
    }

    /// The base name of the shared C runtime's files (`sdt_runtime`,
    /// `sdt_f32_runtime`).
    pub fn c_runtime_name(self) -> &'static str {
        match self {
            Precision::F64 => "sdt_runtime",
            Precision::F32 => "sdt_f32_runtime",
        }
    }
}

/// Largest relative error of the `f32` `eval` against the `f64` one
/// (largest entry error of each of `A, B, C, D` over its largest entry),
/// measured on every bundled model at its nominal point and with every
/// parameter at either end of its range (tests/codegen_f32.rs asserts it,
/// in C and in Rust: 3.2e-5 at most, on `four_bar_flexible`, whose loop
/// solve is the worst conditioned); stated in the generated header.
pub const EVAL_ERROR_F32: f64 = 1e-4;

/// Largest relative error of the `f32` frequency response against the
/// `f64` one (largest entry error of `G(j w)` over its largest entry, at
/// each of 200 frequencies from 1e-2 to 1e3 rad/s), measured as
/// [`EVAL_ERROR_F32`] where both responses are OK: 7.9e-2 at most (on
/// `three_panel_array`), 6e-4 on the 44-state spacecraft. It grows with
/// the condition of `j w I - A` (lightly damped modes, stiff modes far
/// above the frequency); stated in the generated header.
pub const FREQ_ERROR_F32: f64 = 1e-1;

/// What the single-precision header and module say about themselves.
fn statement(name: &str) -> String {
    format!(
        "Single precision (`sdt codegen --precision f32`), for processors without a\n\
         double-precision unit: the API of `{name}` in float / f32, the symbols\n\
         `{name}_f32_...` and the runtime kernels `sdt_f32_...`, so that both\n\
         precisions link into one program.\n\
         Thresholds restated for single precision: a loop solve (and |A dt|_1 of\n\
         the zero-order hold) is reported singular (2) above the condition\n\
         estimate {CONDITION_LIMIT_F32:e} (1e12 in double precision), where cond * FLT_EPSILON\n\
         is 1.2e-3; j w is a pole where a pivot of j w I - T is below\n\
         FLT_EPSILON max |T_ij| (FLT_MIN at least); the Schur deflation and the\n\
         block-diagonal pivot tests use FLT_EPSILON and FLT_MIN. The range check\n\
         (1) compares the float parameter with its bounds rounded to float;\n\
         constants below the range of float are zero.\n\
         Accuracy against the double-precision code: about cond * 1.2e-7 relative\n\
         (cond of the loop solve for A, B, C, D; of j w I - A for G(j w), large near\n\
         lightly damped modes and far below stiff ones). Measured on the bundled\n\
         models (largest entry error over largest entry): A, B, C, D within\n\
         {EVAL_ERROR_F32:e}; G(j w) at 200 frequencies in [1e-2, 1e3] rad/s within {FREQ_ERROR_F32:e}\n\
         (6e-4 on the 44-state spacecraft), where its status is 0."
    )
}

fn map_error(e: instantiate::Error) -> crate::error::Error {
    codegen_error(format!("the single-precision code: {e}"))
}

/// The generated Rust module of `source` in `precision`; in `f32` it names
/// `RUNTIME::f32` (`sdt_runtime::f32`).
pub fn rust_with_precision<'a>(
    source: impl Into<Source<'a>>,
    runtime: &str,
    precision: Precision,
) -> Result<String> {
    check_runtime_path(runtime)?;
    let source = source.into();
    let plan = Plan::new(&source)?;
    let sens = Sensitivity::new(&source, &plan);
    match precision {
        Precision::F64 => Ok(super::rust::emit(&plan, runtime, &sens)),
        Precision::F32 => {
            let text = super::rust::emit(&plan, &format!("{runtime}::f32"), &sens);
            let mut out = String::new();
            for line in statement(&plan.name).lines() {
                let _ = writeln!(out, "// {line}");
            }
            instantiate::rust_f32_flushing(&text, &mut out).map_err(map_error)?;
            Ok(out)
        }
    }
}

/// The generated C pair of `source` in `precision`: `(NAME.h, NAME.c)`, or
/// in `f32` `(NAME_f32.h, NAME_f32.c)` (which include `NAME_f32.h` and,
/// shared, `sdt_f32_runtime.h`).
pub fn c_with_precision<'a>(
    source: impl Into<Source<'a>>,
    runtime: CRuntime,
    precision: Precision,
) -> Result<(String, String)> {
    let source = source.into();
    let plan = Plan::new(&source)?;
    let sens = Sensitivity::new(&source, &plan);
    let lft = source.lft;
    let (h, c) = super::c::emit(&plan, runtime, &sens, lft.input_units(), lft.output_units())?;
    match precision {
        Precision::F64 => Ok((h, c)),
        Precision::F32 => {
            let name = plan.name.as_str();
            let mut h32 = String::new();
            instantiate::c_f32_flushing(&h, Some(name), &mut h32).map_err(map_error)?;
            let mut c32 = String::new();
            instantiate::c_f32_flushing(&c, Some(name), &mut c32).map_err(map_error)?;
            // The statement after the header's first comment.
            let at = h32.find("*/").map_or(0, |e| e + 2);
            let mut doc = String::from("\n/* ");
            doc.push_str(&statement(name).replace('\n', "\n   "));
            doc.push_str(" */");
            h32.insert_str(at, &doc);
            Ok((h32, c32))
        }
    }
}

/// The shared C runtime (`sdt_runtime.h`, `sdt_runtime.c`, or in `f32`
/// `sdt_f32_runtime.h`, `sdt_f32_runtime.c`).
pub fn c_runtime_with_precision(precision: Precision) -> (String, String) {
    let (h, c) = super::c::c_runtime();
    match precision {
        Precision::F64 => (h, c),
        Precision::F32 => {
            let mut c32 = String::new();
            // The kernels map without error (the build of sdt-runtime
            // instantiates the same text, tests/codegen_f32.rs compiles it).
            let _ = instantiate::c_f32(&c, None, &mut c32);
            (crate::runtime::c_source::HEADER_F32.to_string(), c32)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_files() {
        assert_eq!(Precision::default(), Precision::F64);
        assert_eq!(Precision::F32.suffix(), "_f32");
        let (h, c) = c_runtime_with_precision(Precision::F32);
        assert!(h.contains("sdt_f32_lu_solve") && c.contains("sdt_f32_lu_solve"));
        assert!(!h.contains("double") && !c.contains("double"));
    }
}
