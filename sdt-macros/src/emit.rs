//! The emitted module.

use proc_macro2::{Span, TokenStream};
use quote::quote;
use sdt_core::assembly::Model;

use crate::tree::SpanError;

/// `pub mod NAME { ... }`: the generated Rust of the assembled model
/// (`sdt_core::codegen::rust`, the text `sdt codegen --lang rust` writes),
/// plus the assembly's warnings and the description as JSON. `file` is the absolute path of the
/// model file (included so that the crate is rebuilt when it changes).
pub fn module(model: &Model, json: &str, file: Option<&str>) -> Result<TokenStream, SpanError> {
    let name = syn::parse_str::<syn::Ident>(&model.name).map_err(|_| {
        let s = Span::call_site();
        SpanError::at(
            s,
            s,
            format!(
                "name: `{}` cannot name a Rust module (a keyword?)",
                model.name
            ),
        )
    })?;
    let source = sdt_core::codegen::rust(model).map_err(|e| {
        let s = Span::call_site();
        SpanError::at(s, s, format!("code generation failed: {e}"))
    })?;
    let body: TokenStream = syn::parse_str(&source).map_err(|e| {
        let s = Span::call_site();
        SpanError::at(
            s,
            s,
            format!("internal error: the generated code does not parse: {e}"),
        )
    })?;
    let warnings = &model.warnings;
    let include = file.map(|f| quote! { const _: &str = include_str!(#f); });
    let doc = format!(
        "Model `{}` checked and assembled at compile time by `sdt_model!` (the code of `sdt codegen --lang rust`).",
        model.name
    );
    Ok(quote! {
        #[doc = #doc]
        #[allow(dead_code, unused_imports, clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
        pub mod #name {
            #include
            #body
            /// Remarks of validation and assembly (an axis normalised, a box
            /// corner where an inertia breaks the triangle inequality).
            pub const WARNINGS: &[&str] = &[#(#warnings),*];
            /// The description as JSON (`sdt_core::spec::ModelSpec::from_json`).
            pub const SPEC_JSON: &str = #json;
        }
    })
}
