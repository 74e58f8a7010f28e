//! With the feature `scaling`: assembles the benchmark chain (`src/chain.rs`)
//! for every N of `chain::SIZES` and writes its generated Rust module
//! (`sdt_core::codegen::rust`) to `OUT_DIR/chain_N.rs`, for the `scaling`
//! bench to `include!`. With the feature `dense`: the same for the random
//! dense spacecraft (`src/dense_spacecraft.rs`) of the seeds
//! `DENSE_SEEDS`, to `OUT_DIR/dense_spacecraft_SEED.rs`, for the
//! `eval_timing` program. Without either feature it does nothing.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/chain.rs");
    println!("cargo:rerun-if-changed=src/dense_spacecraft.rs");
    #[cfg(feature = "scaling")]
    scaling::generate();
    #[cfg(feature = "dense")]
    dense::generate();
}

#[cfg(feature = "dense")]
#[path = "src/dense_spacecraft.rs"]
#[allow(dead_code)]
mod dense_spacecraft;

#[cfg(feature = "dense")]
mod dense {
    use super::dense_spacecraft;
    use std::path::{Path, PathBuf};

    /// The seeds generated (the `eval_timing` program includes each).
    const DENSE_SEEDS: [u64; 2] = [1, 2];

    pub fn generate() {
        let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
        for seed in DENSE_SEEDS {
            let name = dense_spacecraft::name(seed);
            let file = format!("{name}.toml");
            let spec = sdt_core::spec::ModelSpec::from_toml(&dense_spacecraft::toml(seed), &file)
                .unwrap_or_else(|e| panic!("{file}: {e}"));
            let model = sdt_core::assembly::build(&spec, &file, Path::new("."))
                .unwrap_or_else(|e| panic!("{file}: {e}"));
            let code = sdt_core::codegen::rust(&model).unwrap_or_else(|e| panic!("{file}: {e}"));
            let path = out.join(format!("{name}.rs"));
            std::fs::write(&path, code).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
}

#[cfg(feature = "scaling")]
#[path = "src/chain.rs"]
#[allow(dead_code)]
mod chain;

#[cfg(feature = "scaling")]
mod scaling {
    use super::chain;
    use std::path::{Path, PathBuf};

    pub fn generate() {
        let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
        for n in chain::SIZES {
            let name = chain::name(n);
            let file = format!("{name}.toml");
            let spec = sdt_core::spec::ModelSpec::from_toml(&chain::toml(n), &file)
                .unwrap_or_else(|e| panic!("{file}: {e}"));
            let model = sdt_core::assembly::build(&spec, &file, Path::new("."))
                .unwrap_or_else(|e| panic!("{file}: {e}"));
            let code = sdt_core::codegen::rust(&model).unwrap_or_else(|e| panic!("{file}: {e}"));
            let path = out.join(format!("{name}.rs"));
            std::fs::write(&path, code).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
}
