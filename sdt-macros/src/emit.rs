//! The emitted module.

use proc_macro2::{Literal, Span, TokenStream};
use quote::quote;
use sdt_core::assembly::Model;

use crate::tree::SpanError;

/// `pub mod NAME { ... }` with the sizes, channel names and parameter
/// metadata of the assembled model. `file` is the absolute path of the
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
    let lft = &model.lft;
    let (nx, nu, ny, np) = (lft.nx(), lft.nu(), lft.ny(), model.parameters.len());
    let inputs = lft.inputs();
    let outputs = lft.outputs();
    let model_name = &model.name;
    let params = model.parameters.iter().map(|p| {
        let pname = p.name();
        let nominal = Literal::f64_unsuffixed(p.nominal());
        let lo = Literal::f64_unsuffixed(p.lo());
        let hi = Literal::f64_unsuffixed(p.hi());
        let angle = p.is_angle();
        let occurrences = model.occurrences(pname);
        quote! {
            ParamInfo { name: #pname, nominal: #nominal, lo: #lo, hi: #hi, angle: #angle, occurrences: #occurrences }
        }
    });
    let warnings = &model.warnings;
    let include = file.map(|f| quote! { const _: &str = include_str!(#f); });
    let doc = format!(
        "Model `{model_name}` checked and assembled at compile time by `sdt_model!`: {nx} states, {nu} inputs, {ny} outputs, {np} parameters."
    );
    Ok(quote! {
        #[doc = #doc]
        #[allow(dead_code, clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
        pub mod #name {
            #include
            /// Model name.
            pub const NAME: &str = #model_name;
            /// Number of states.
            pub const NX: usize = #nx;
            /// Number of inputs.
            pub const NU: usize = #nu;
            /// Number of outputs.
            pub const NY: usize = #ny;
            /// Number of parameters.
            pub const NP: usize = #np;
            /// Input channel names, in order.
            pub const INPUT_NAMES: [&str; NU] = [#(#inputs),*];
            /// Output channel names, in order.
            pub const OUTPUT_NAMES: [&str; NY] = [#(#outputs),*];
            /// A parameter: name, nominal value, range (physical units, rad for angles).
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct ParamInfo {
                /// Name.
                pub name: &'static str,
                /// Nominal value.
                pub nominal: f64,
                /// Lower end of the range.
                pub lo: f64,
                /// Upper end of the range.
                pub hi: f64,
                /// A joint angle (enters through `tan(theta / 4)`).
                pub angle: bool,
                /// Occurrences in the reduced LFT (0: the model does not depend on it).
                pub occurrences: usize,
            }
            /// Parameters, in declaration order.
            pub const PARAMS: [ParamInfo; NP] = [#(#params),*];
            /// Remarks of the assembly (e.g. an axis normalised).
            pub const WARNINGS: &[&str] = &[#(#warnings),*];
            /// The description as JSON (`sdt_core::spec::ModelSpec::from_json`).
            pub const SPEC_JSON: &str = #json;
        }
    })
}
