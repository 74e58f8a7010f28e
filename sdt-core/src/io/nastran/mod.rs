//! NASTRAN SOL 103 results (`.f06`) and bulk data (`.bdf`), as
//! SUPERELEMENTS.md section 4 specifies them: what flexible bodies are
//! built from.

pub mod bdf;
pub mod body;
pub mod effective_mass;
pub mod f06;
