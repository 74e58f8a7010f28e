//! Helpers shared by the command-line tests: the bundled models and the
//! `sdt` binary.

#![allow(dead_code)] // each test file uses its own subset

use std::path::PathBuf;
use std::process::{Command, Output};

/// `examples/models/`.
pub fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/models")
}

/// Every bundled model file, sorted.
pub fn models() -> Vec<PathBuf> {
    let mut m: Vec<PathBuf> = std::fs::read_dir(models_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    m.sort();
    assert!(m.len() >= 6, "bundled models: {m:?}");
    m
}

/// The path of the bundled model `name` (e.g. `sc_two_arrays.toml`).
pub fn model(name: &str) -> String {
    models_dir().join(name).display().to_string()
}

/// Runs the binary; a panic is a test failure whatever the exit status.
pub fn sdt(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_sdt"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("panicked"),
        "sdt {args:?} panicked: {stderr}"
    );
    out
}

/// The JSON on stdout of a run that must succeed.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = sdt(args);
    assert!(
        out.status.success(),
        "sdt {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "sdt {args:?}: not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Bytes as text (lossy).
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
