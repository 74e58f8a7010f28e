//! sdt: linear dynamics of flexible multibody spacecraft.
//!
//! This facade re-exports [`sdt_core`] (linear systems, LFT algebra, blocks,
//! assembly, analysis); the `sdt_model!` macro joins it with the DSL.
pub use sdt_core::*;
