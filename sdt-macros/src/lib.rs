//! The `sdt_model!` procedural macro.
//!
//! The DSL (MODEL_FORMAT.md written as Rust tokens, lowered to the shared
//! specification type and checked at compile time) lands with the assembly
//! and code-generation work; until then the crate exposes no macro.
