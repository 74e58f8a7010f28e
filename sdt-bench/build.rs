//! With the feature `scaling`: assembles the benchmark chain (`src/chain.rs`)
//! for every N of `chain::SIZES` and writes its generated Rust module
//! (`sdt_core::codegen::rust`) to `OUT_DIR/chain_N.rs`, for the `scaling`
//! bench to `include!`. With the feature `dense`: the same for the dense
//! spacecraft of every seed of `timed_seeds::DENSE_SEEDS`
//! (`OUT_DIR/dense_spacecraft_SEED.rs`, for `src/bin/freq_timing.rs` and
//! `src/bin/eval_timing.rs`).
//! Without either it does nothing.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/chain.rs");
    println!("cargo:rerun-if-changed=src/dense_spacecraft.rs");
    println!("cargo:rerun-if-changed=src/timed_seeds.rs");
    #[cfg(feature = "scaling")]
    scaling::generate();
    #[cfg(feature = "dense")]
    dense::generate();
}

/// Assembles the model file `toml` (named `name.toml` in errors) and writes
/// its generated Rust module to `OUT_DIR/name.rs`.
#[cfg(any(feature = "dense", feature = "scaling"))]
fn generate_module(name: &str, toml: &str) {
    use std::path::{Path, PathBuf};
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let file = format!("{name}.toml");
    let spec =
        sdt_core::spec::ModelSpec::from_toml(toml, &file).unwrap_or_else(|e| panic!("{file}: {e}"));
    let model = sdt_core::assembly::build(&spec, &file, Path::new("."))
        .unwrap_or_else(|e| panic!("{file}: {e}"));
    let code = sdt_core::codegen::rust(&model).unwrap_or_else(|e| panic!("{file}: {e}"));
    let path = out.join(format!("{name}.rs"));
    std::fs::write(&path, code).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

#[cfg(feature = "dense")]
#[path = "src/dense_spacecraft.rs"]
#[allow(dead_code)]
mod dense_spacecraft;

#[cfg(feature = "dense")]
#[path = "src/timed_seeds.rs"]
mod timed_seeds;

#[cfg(feature = "dense")]
mod dense {
    use super::{dense_spacecraft, generate_module, timed_seeds};

    pub fn generate() {
        for seed in timed_seeds::DENSE_SEEDS {
            generate_module(&dense_spacecraft::name(seed), &dense_spacecraft::toml(seed));
        }
    }
}

#[cfg(feature = "scaling")]
#[path = "src/chain.rs"]
#[allow(dead_code)]
mod chain;

#[cfg(feature = "scaling")]
mod scaling {
    use super::{chain, generate_module};

    pub fn generate() {
        for n in chain::SIZES {
            generate_module(&chain::name(n), &chain::toml(n));
        }
    }
}
