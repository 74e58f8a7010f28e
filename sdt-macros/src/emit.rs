//! The emitted module.

use proc_macro2::{Span, TokenStream, TokenTree};
use quote::quote;
use sdt_core::assembly::Model;

use crate::tree::SpanError;

/// The runtime path when the invocation gives none: the runtime as
/// `sdt-core` re-exports it (the facade `sdt` passes `$crate::runtime`).
fn default_runtime() -> TokenStream {
    quote! { ::sdt_core::runtime }
}

/// Splits a leading `runtime = PATH,` off the macro input: the path (as
/// tokens, so that `$crate` keeps its meaning) through which the generated
/// module names the runtime, and the rest of the input. Without it, the
/// default ([`default_runtime`]) and the input unchanged.
pub fn split_runtime(input: TokenStream) -> (TokenStream, TokenStream) {
    let tokens: Vec<TokenTree> = input.clone().into_iter().collect();
    let is_runtime = matches!(tokens.first(), Some(TokenTree::Ident(i)) if i == "runtime");
    let eq = matches!(tokens.get(1), Some(TokenTree::Punct(p)) if p.as_char() == '=');
    if !(is_runtime && eq) {
        return (default_runtime(), input);
    }
    let rest = &tokens[2..];
    let end = rest
        .iter()
        .position(|t| matches!(t, TokenTree::Punct(p) if p.as_char() == ','))
        .unwrap_or(rest.len());
    let path: TokenStream = rest[..end].iter().cloned().collect();
    let remaining: TokenStream = rest[(end + 1).min(rest.len())..].iter().cloned().collect();
    (path, remaining)
}

/// Placeholder runtime path of the generated text, replaced by the tokens
/// of the invocation's path.
const PLACEHOLDER: &str = "__sdt_runtime_path";

/// `pub mod NAME { ... }`: the generated Rust of the assembled model
/// (`sdt_core::codegen::rust_with_runtime`, the text `sdt codegen --lang
/// rust` writes) naming the runtime through `runtime`, plus the assembly's
/// warnings and the description as JSON. `file` is the absolute path of the
/// model file (included so that the crate is rebuilt when it changes).
pub fn module(
    model: &Model,
    json: &str,
    file: Option<&str>,
    runtime: &TokenStream,
) -> Result<TokenStream, SpanError> {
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
    let source = sdt_core::codegen::rust_with_runtime(model, PLACEHOLDER).map_err(|e| {
        let s = Span::call_site();
        SpanError::at(s, s, format!("code generation failed: {e}"))
    })?;
    // The one line naming the runtime is emitted from the invocation's
    // tokens instead.
    let use_line = format!("use {PLACEHOLDER} as rt;");
    let source = source.replacen(&use_line, "", 1);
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
            use #runtime as rt;
            #body
            /// Remarks of validation and assembly (an axis normalised, a box
            /// corner where an inertia breaks the triangle inequality).
            pub const WARNINGS: &[&str] = &[#(#warnings),*];
            /// The description as JSON (`sdt_core::spec::ModelSpec::from_json`).
            pub const SPEC_JSON: &str = #json;
        }
    })
}
