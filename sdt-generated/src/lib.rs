//! The `no_std` runtime shared by every model that sdt generates
//! (CODEGEN.md): the [`generated::Model`] trait, the fixed-size
//! [`generated::StateSpace`], parameter metadata, and the fixed-size
//! numerical kernels the generated code calls: LU with partial pivoting
//! and a 1-norm condition estimate (the [`generated::Status`] of a loop solve);
//! the frequency response, prepared once per parameter point by a
//! Householder Hessenberg reduction, a Francis QR real Schur form and a
//! well-conditioned block diagonalisation, then `4 NY NU` flops per state
//! and frequency; zero-order hold by a Pade-13 matrix exponential.
//!
//! Everything is in the module [`generated`], which `sdt-core` re-exports as
//! `sdt_core::generated`: generated code names only
//! `sdt_core::generated::...`. A `#![cfg_attr(not(test), no_std)]` crate that cannot depend on
//! `sdt-core` (which needs std) depends on this crate under the name
//! `sdt_core` (`sdt_core = { package = "sdt-generated", ... }`) and includes
//! the same generated code unchanged.
//!
//! Nothing here allocates, recurses or panics on finite input: sizes are
//! const generics, loop bounds follow from them.
#![cfg_attr(not(test), no_std)]
#![allow(clippy::needless_range_loop)]

pub mod generated;
