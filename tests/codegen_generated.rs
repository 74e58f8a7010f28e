//! `generated/` holds exactly what the generator writes for every bundled
//! model (`generated/rust/NAME.rs`, `generated/c/NAME.h`, `NAME.c`), and
//! `sc_two_arrays` in single precision (`NAME_f32.rs`, `NAME_f32.h`, `NAME_f32.c`).
//! On a difference the test fails; `SDT_BLESS=1 cargo test --test
//! codegen_generated` rewrites the files (as `sdt codegen` would).

use std::path::{Path, PathBuf};

use sdt::assembly;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn models() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("examples/models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

fn compare(path: &Path, text: &str, stale: &mut Vec<String>) {
    if std::env::var_os("SDT_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
        return;
    }
    match std::fs::read_to_string(path) {
        Ok(old) if old == text => {}
        _ => stale.push(path.display().to_string()),
    }
}

#[test]
fn generated_code_is_up_to_date() {
    let mut stale = Vec::new();
    let files = models();
    assert!(files.len() >= 6);
    for file in files {
        let model = assembly::load(&file).unwrap();
        let name = &model.name;
        let dir = root().join("generated");
        let rust = sdt::codegen::rust(&model).unwrap();
        compare(&dir.join(format!("rust/{name}.rs")), &rust, &mut stale);
        let (h, c) = sdt::codegen::c(&model).unwrap();
        compare(&dir.join(format!("c/{name}.h")), &h, &mut stale);
        compare(&dir.join(format!("c/{name}.c")), &c, &mut stale);
        // One model in single precision too (`--precision f32`).
        if name == "sc_two_arrays" {
            use sdt::codegen::{CRuntime, Precision};
            let rust =
                sdt::codegen::rust_with_precision(&model, "sdt_runtime", Precision::F32).unwrap();
            compare(&dir.join(format!("rust/{name}_f32.rs")), &rust, &mut stale);
            let (h, c) =
                sdt::codegen::c_with_precision(&model, CRuntime::PerModel, Precision::F32).unwrap();
            compare(&dir.join(format!("c/{name}_f32.h")), &h, &mut stale);
            compare(&dir.join(format!("c/{name}_f32.c")), &c, &mut stale);
        }
    }
    assert!(
        stale.is_empty(),
        "generated code differs from the generator's output: {stale:?}; \
         rerun with SDT_BLESS=1 (or `sdt codegen MODEL --lang rust|c --out generated/...`)"
    );
}
