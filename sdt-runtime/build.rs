//! Instantiates the runtime in single precision: `OUT_DIR/f32/mod.rs`, the
//! body of the module `f32`, from the `f64` sources in `src/` through the
//! token map of `src/instantiate.rs` (the same map as the C kernels' and the
//! generated code's). The items of `lib.rs` between `precision: begin` and
//! `precision: end`, then every kernel module as an inline module.

#[path = "src/instantiate.rs"]
#[allow(dead_code)]
mod instantiate;

use std::fmt::Write as _;
use std::path::PathBuf;

/// The kernel modules (file stem, public) instantiated in `f32`; `status`
/// (shared) and `simd` (the `f64` AVX2 detection) are not.
const MODULES: [(&str, bool); 9] = [
    ("balance", true),
    ("block_diagonal", true),
    ("closed_form", true),
    ("expm", true),
    ("fixed", false),
    ("freq_response", true),
    ("hessenberg", true),
    ("lu", true),
    ("schur", true),
];

fn translate(text: &str, file: &str) -> String {
    let mut out = String::new();
    if let Err(e) = instantiate::rust_f32(text, &mut out) {
        panic!("src/{file}: {e}");
    }
    out
}

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let src = manifest.join("src");
    println!("cargo:rerun-if-changed=src/instantiate.rs");
    println!("cargo:rerun-if-changed=src/lib.rs");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("src/lib.rs");
    let begin = lib.find("// precision: begin").expect("precision: begin in lib.rs");
    let end = lib.find("// precision: end").expect("precision: end in lib.rs");
    let mut out = String::from(
        "// Instantiated from the f64 sources of sdt-runtime by its build script; do not edit.\n\
         pub use crate::Status;\n",
    );
    out.push_str(&translate(&lib[begin..end], "lib.rs"));
    for (name, public) in MODULES {
        let file = format!("{name}.rs");
        println!("cargo:rerun-if-changed=src/{file}");
        let text = std::fs::read_to_string(src.join(&file)).expect("kernel source");
        let _ = writeln!(
            out,
            "\n{}mod {name} {{\n{}\n}}",
            if public { "pub " } else { "" },
            translate(&text, &file)
        );
    }
    let dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR")).join("f32");
    std::fs::create_dir_all(&dir).expect("OUT_DIR/f32");
    std::fs::write(dir.join("mod.rs"), out).expect("OUT_DIR/f32/mod.rs");
}
