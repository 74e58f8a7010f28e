//! sdt: linear dynamics of flexible multibody spacecraft.
//!
//! This facade re-exports [`sdt_core`] (linear systems, LFT algebra, blocks,
//! assembly, analysis) and the [`sdt_model!`] macro (a model description
//! written as Rust tokens, checked and assembled at compile time).
pub use sdt_core::*;
pub use sdt_macros::sdt_model;
