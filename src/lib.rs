//! sdt: linear dynamics of flexible multibody spacecraft.
//!
//! This facade re-exports [`sdt_core`] (linear systems, LFT algebra, blocks,
//! assembly, analysis), the `no_std` runtime of generated models as
//! [`runtime`] (crate `sdt-runtime`), and the [`sdt_model!`] macro (a model
//! description written as Rust tokens, checked and assembled at compile
//! time). A crate that depends on `sdt` alone compiles both the output of
//! `sdt_model!` and that of `sdt codegen --lang rust --runtime ::sdt::runtime`.
pub use sdt_core::*;

/// The proc macro behind [`sdt_model!`].
#[doc(hidden)]
pub use sdt_macros::sdt_model as __sdt_model;

/// A model description checked and assembled at compile time (the syntax
/// is in the documentation of `sdt-macros`): a module with the code of
/// `sdt codegen --lang rust`, naming the runtime as `sdt::runtime`
/// (`$crate::runtime`), so that a crate depending on `sdt` alone compiles
/// it. A leading `runtime = PATH,` names another path.
#[macro_export]
macro_rules! sdt_model {
    (runtime = $($rest:tt)*) => {
        $crate::__sdt_model! { runtime = $($rest)* }
    };
    ($($body:tt)*) => {
        $crate::__sdt_model! { runtime = $crate::runtime, $($body)* }
    };
}
