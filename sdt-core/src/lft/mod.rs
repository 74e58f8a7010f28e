//! Parameters and LFT models (BLOCKS.md section 2): construction from
//! parameters and constants, interconnection, evaluation, substitution and
//! reduction of the Delta structure.

mod arith;
mod derivative;
mod eval;
mod model;
mod param;
mod reduce;
mod value;

pub use arith::Expr;
pub(crate) use derivative::zero_derivative;
pub use model::{DeltaBlock, Lft};
pub use param::{Parameter, Range};
pub use reduce::{BlockReduction, LftReduction};
pub(crate) use value::nominal_matrix;
pub use value::{matrix, Value};
