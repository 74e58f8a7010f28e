//! sdt-core: linear dynamics of flexible multibody spacecraft.
//!
//! Layers, bottom up: [`linsys`] (state-space models and their
//! interconnection), [`lft`] (parameters and linear fractional
//! transformations), [`analysis`] (poles, static gain, reduction).
//! Units are SI throughout; angles are in radians.

pub mod analysis;
pub mod assembly;
pub mod blocks;
pub mod codegen;
pub mod error;
pub mod io;
/// The `no_std` runtime of generated models (crate `sdt-runtime`).
pub use sdt_runtime as runtime;
/// The runtime under its former path, for code generated before the
/// runtime crate was renamed `sdt-runtime`.
pub use sdt_runtime::generated;
pub mod kinematics;
pub mod lft;
pub mod linalg;
pub mod linsys;
pub mod names;
pub mod spec;

pub use error::{Error, ErrorKind, Result};
pub use linsys::{FeedbackSign, FrequencyResponse, StateSpace};
