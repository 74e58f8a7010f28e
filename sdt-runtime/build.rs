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

/// The C kernels and their header in `float`: `OUT_DIR/c_f32/` (embedded
/// by `c_source::HEADER_F32` and `c_source::KERNELS_F32`).
fn c_kernels(c: &std::path::Path, out: &std::path::Path) {
    std::fs::create_dir_all(out).expect("OUT_DIR/c_f32");
    for entry in std::fs::read_dir(c).expect("c/") {
        let path = entry.expect("c/ entry").path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_string();
        if !(name.ends_with(".c") || name.ends_with(".h")) {
            continue;
        }
        println!("cargo:rerun-if-changed=c/{name}");
        let text = std::fs::read_to_string(&path).expect("C kernel");
        let mut f32_text = String::new();
        if let Err(e) = instantiate::c_f32(&text, None, &mut f32_text) {
            panic!("c/{name}: {e}");
        }
        std::fs::write(out.join(name), f32_text).expect("OUT_DIR/c_f32 file");
    }
}

fn main() {
    let manifest =
        PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let src = manifest.join("src");
    println!("cargo:rerun-if-changed=src/instantiate.rs");
    println!("cargo:rerun-if-changed=src/lib.rs");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("src/lib.rs");
    let begin = lib
        .find("// precision: begin")
        .expect("precision: begin in lib.rs");
    let end = lib
        .find("// precision: end")
        .expect("precision: end in lib.rs");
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
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    c_kernels(&manifest.join("c"), &out_dir.join("c_f32"));
    let dir = out_dir.join("f32");
    std::fs::create_dir_all(&dir).expect("OUT_DIR/f32");
    std::fs::write(dir.join("mod.rs"), out).expect("OUT_DIR/f32/mod.rs");
}
