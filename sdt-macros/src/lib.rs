//! The `sdt_model!` procedural macro: a model description (MODEL_FORMAT.md)
//! written as Rust tokens, or read from a model file, validated and
//! assembled at compile time; mistakes are compile errors that point at the
//! offending tokens.
//!
//! # Syntax
//!
//! The keys and nesting of MODEL_FORMAT.md, written as tokens:
//!
//! * a table is `key: { ... }` or `key = { ... }`; entries are separated by
//!   commas (a trailing comma is allowed); a key is a name (`hub`, `A1`,
//!   `r#type`) or a string (`"my key"`);
//! * an array is `[a, b, ...]`, an array of tables `[{ ... }, { ... }]`;
//! * numbers are Rust literals without suffix: `18`, `0.003`, `-1`, `1e3`;
//! * strings are string literals: `"rigid"`, `"hub.A1"`, `"theta + pi / 2"`;
//! * `true` and `false` are booleans;
//! * a bare name is the string of that name: `mass = m_hub` is
//!   `mass = "m_hub"`, `kind = rigid` is `kind = "rigid"`;
//! * dotted names are a `body.point` string: `parent = hub.A1`;
//! * an expression over names and numbers with `+ - * / ^` and parentheses
//!   may be written without quotes: `angle = -theta + pi / 2`,
//!   `mass = rho * a^2 * 0.75` (it is read as the string of its tokens).
//!
//! The whole spacecraft of MODEL_FORMAT.md:
//!
//! ```
//! sdt_macros::sdt_model! {
//!     name = "sc_two_arrays",
//!     params: {
//!         theta: { nominal = 0.0, range = [-3.141592653589793, 3.141592653589793], angle = true },
//!         m_hub: { nominal = 1000.0, percent = 20 },
//!     },
//!     bodies: {
//!         hub: {
//!             kind = rigid,
//!             mass = m_hub,
//!             inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]],
//!             com = [0, 0, 0],
//!             points: { A1 = [0, 1, 0], A2 = [0, -1, 0], B = [0, 0, 0] },
//!         },
//!         sa1: {
//!             kind = flexible,
//!             mass = 18,
//!             inertia = [[6, 0, 0], [0, 1, 0], [0, 0, 6]],
//!             com = [0, 1.75, 0],
//!             points: { P = [0, 0, 0] },
//!             damping = 0.003,
//!             modes = [
//!                 { omega = 5.6, participation = [0, 0, 2.5, 4.0, 0, 0] },
//!                 { omega = 19.3, participation = [1.2, 0, 0, 0, 0, -1.9] },
//!                 { omega = 35.4, participation = [0, 0, 1.1, 0.7, 0, 0] },
//!             ],
//!         },
//!         sa2: {
//!             kind = flexible,
//!             mass = 18,
//!             inertia = [[6, 0, 0], [0, 1, 0], [0, 0, 6]],
//!             com = [0, 1.75, 0],
//!             points: { P = [0, 0, 0] },
//!             damping = 0.003,
//!             modes = [
//!                 { omega = 5.6, participation = [0, 0, 2.5, 4.0, 0, 0] },
//!                 { omega = 19.3, participation = [1.2, 0, 0, 0, 0, -1.9] },
//!                 { omega = 35.4, participation = [0, 0, 1.1, 0.7, 0, 0] },
//!             ],
//!         },
//!     },
//!     joints: {
//!         sadm1: {
//!             kind = revolute, parent = hub.A1, child = sa1.P,
//!             axis = [0, 1, 0], angle = theta,
//!             mechanism: { stiffness = 1000, damping = 50 },
//!         },
//!         sadm2: {
//!             kind = revolute, parent = hub.A2, child = sa2.P,
//!             orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]],
//!             axis = [0, -1, 0], angle = theta,
//!             mechanism: { stiffness = 1000, damping = 50 },
//!         },
//!     },
//!     base: { body = hub, point = B, free = true },
//!     inputs: [
//!         { name = "W_B", wrench = hub.B },
//!         { name = "Cm1", torque = sadm1 },
//!         { name = "Cm2", torque = sadm2 },
//!     ],
//!     outputs: [{ name = "Xdd_B", accel = hub.B }],
//! }
//!
//! assert_eq!((sc_two_arrays::NX, sc_two_arrays::NU, sc_two_arrays::NY), (16, 8, 6));
//! assert_eq!(sc_two_arrays::INPUT_NAMES[6], "Cm1");
//! assert_eq!(sc_two_arrays::PARAMS[0].name, "theta");
//! ```
//!
//! A model file (TOML, or JSON by extension) is read with
//! `sdt_model!(file = "examples/models/sc_two_arrays.toml")`, relative to
//! the calling crate's `CARGO_MANIFEST_DIR`; the crate is rebuilt when the
//! file changes.
//!
//! # Errors
//!
//! The tokens become a tree that keeps the first and last span of every
//! value and the span of every key, and a map from key paths
//! (`bodies.sa1.modes[2].omega`, the paths of `sdt_core::Error::Spec`) to
//! those spans. Lexical and structural errors are all collected (each entry
//! is read on its own), then every parameter, body, joint, closure, input
//! and output is deserialized on its own (unknown keys, wrong types, all
//! reported together); validation then reports every error it finds, each
//! at the tokens of its key path (the longest recorded prefix; for a
//! table, the entry its reason names, else the table's key; for a name the
//! reason is about, such as a misspelled parameter with its suggestion, the
//! token of that name).
//!
//! # Emitted code
//!
//! A module named after the model holding exactly the code of
//! `sdt codegen --lang rust` (`sdt_core::codegen::rust`): `NX`, `NU`, `NY`,
//! `NP`, `INPUT_NAMES`, `OUTPUT_NAMES`, `PARAMS`, `Params`, and the model
//! type (upper camel case) implementing the runtime's `GeneratedModel`
//! (`eval`, `freq_response`, `discretize`, ...). The module names the
//! runtime through one path, `use PATH as rt;`: a leading option
//! `runtime = PATH,` chooses it (`sdt_model!(runtime = sdt_runtime, name =
//! ...)` in a `no_std` crate that depends on `sdt-runtime` alone); the
//! default is `::sdt_core::runtime`, and the facade's `sdt::sdt_model!`
//! passes `$crate::runtime`, so a crate that depends on `sdt` alone needs
//! no option. The macro adds
//! `WARNINGS` (remarks of validation and assembly) and `SPEC_JSON` (the description,
//! to rebuild the model at run time with
//! `sdt_core::spec::ModelSpec::from_json`).

mod emit;
mod lower;
mod tree;

use proc_macro::TokenStream;
use proc_macro2::Span;

use tree::{Kind, SpanError};

/// A model description checked and assembled at compile time; see the crate
/// documentation for the syntax.
#[proc_macro]
pub fn sdt_model(input: TokenStream) -> TokenStream {
    match expand(input.into()) {
        Ok(t) => t.into(),
        Err(errors) => {
            let mut all: Option<syn::Error> = None;
            for e in errors {
                let e = e.to_syn();
                match &mut all {
                    Some(a) => a.combine(e),
                    None => all = Some(e),
                }
            }
            all.map_or_else(TokenStream::new, |e| e.to_compile_error().into())
        }
    }
}

fn manifest_dir() -> std::path::PathBuf {
    std::env::var_os("CARGO_MANIFEST_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from("."))
}

/// Runs `f`, turning a panic into an error (an internal error of sdt-core
/// must not crash the compiler with an opaque message).
fn guarded<T>(f: impl FnOnce() -> sdt_core::Result<T>) -> Result<sdt_core::Result<T>, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "a panic".into())
    })
}

fn expand(input: proc_macro2::TokenStream) -> Result<proc_macro2::TokenStream, Vec<SpanError>> {
    let (runtime, input) = emit::split_runtime(input);
    let mut errors = Vec::new();
    let entries = tree::parse_table(input, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    if let [e] = entries.as_slice() {
        if e.key == "file" {
            let Kind::Str(path) = &e.value.kind else {
                return Err(vec![SpanError::at(
                    e.value.first,
                    e.value.last,
                    "`file` takes a string: `sdt_model!(file = \"models/x.toml\")`",
                )]);
            };
            return from_file(path, e.value.first, &runtime);
        }
    }
    let (spec, json, places) = lower::lower(&entries)?;
    let dir = manifest_dir();
    let model = match guarded(|| sdt_core::assembly::build(&spec, "sdt_model!", &dir)) {
        Ok(Ok(m)) => m,
        // Validation reports every error it finds: each at its own tokens.
        Ok(Err(e)) => return Err(e.each().into_iter().map(|e| places.of(e)).collect()),
        Err(panic) => {
            return Err(vec![places.error(
                ".",
                None,
                None,
                &format!("internal error of sdt-core while assembling the model: {panic}"),
            )])
        }
    };
    emit::module(&model, &json, None, &runtime).map_err(|e| vec![e])
}

/// `No such file or directory` without ` (os error 2)`.
fn strip_os_error(e: &std::io::Error) -> String {
    let s = e.to_string();
    match s.find(" (os error") {
        Some(k) => s[..k].to_string(),
        None => s,
    }
}

fn from_file(
    path: &str,
    span: Span,
    runtime: &proc_macro2::TokenStream,
) -> Result<proc_macro2::TokenStream, Vec<SpanError>> {
    let at = |m: String| vec![SpanError::at(span, span, m)];
    let full = manifest_dir().join(path);
    let text = std::fs::read_to_string(&full).map_err(|e| {
        at(format!(
            "cannot read the model file `{path}`: {} (paths are relative to the crate's CARGO_MANIFEST_DIR)",
            strip_os_error(&e)
        ))
    })?;
    let dir = full
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default();
    let result = guarded(|| {
        let spec = if path.ends_with(".json") {
            sdt_core::spec::ModelSpec::from_json(&text, path)?
        } else {
            sdt_core::spec::ModelSpec::from_toml(&text, path)?
        };
        let model = sdt_core::assembly::build(&spec, path, &dir)?;
        let json = serde_json::to_string(&spec)
            .map_err(|e| sdt_core::Error::spec(path, "", e.to_string()).with_source(e))?;
        Ok((model, json))
    });
    match result {
        Ok(Ok((model, json))) => {
            let full = full
                .to_str()
                .ok_or_else(|| at(format!("`{}` is not a UTF-8 path", full.display())))?;
            emit::module(&model, &json, Some(full), runtime).map_err(|e| vec![e])
        }
        Ok(Err(e)) => Err(e
            .each()
            .into_iter()
            .map(|e| SpanError::at(span, span, e.to_string()))
            .collect()),
        Err(panic) => Err(at(format!(
            "internal error of sdt-core while assembling `{path}`: {panic}"
        ))),
    }
}
