//! The C compilers of the codegen tests: gcc (required for the C tests to
//! run: in CI, `CI` set or `SDT_REQUIRE_EXTERNAL=1`, a test fails without
//! it; elsewhere it is skipped with a note) and clang when it is on `PATH`
//! (skipped quietly otherwise), each with the contract's flags.

use std::path::Path;
use std::process::Command;

/// The contract's flags (CODEGEN.md): the generated C builds warning-free with them.
pub const FLAGS: [&str; 5] = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"];

/// The optimisation levels every generated file is built at: gcc's
/// `-Warray-bounds` and others only look at the optimised code.
pub const OPT_LEVELS: [&str; 2] = ["-O0", "-O2"];

fn on_path(compiler: &str) -> bool {
    Command::new(compiler).arg("--version").output().is_ok()
}

/// This is a CI run: `CI` is set (and not `false` or `0`, as CI services
/// set it) or `SDT_REQUIRE_EXTERNAL=1` (as `.ci/run` sets it for the
/// export checks).
pub fn required() -> bool {
    let ci = std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0");
    ci || std::env::var("SDT_REQUIRE_EXTERNAL").is_ok_and(|v| v == "1")
}

/// `gcc` is installed. Without it: a panic in CI ([`required`]), else
/// `false` (the caller skips its test with a note).
pub fn gcc_available() -> bool {
    let found = on_path("gcc");
    assert!(
        found || !required(),
        "gcc is not on PATH: the C tests are required in CI (CI or SDT_REQUIRE_EXTERNAL=1 is set)"
    );
    found
}

/// The compilers installed: `gcc` if present, then `clang` if present.
pub fn compilers() -> Vec<&'static str> {
    ["gcc", "clang"]
        .into_iter()
        .filter(|c| on_path(c))
        .collect()
}

/// Runs `compiler FLAGS args` in `dir`; panics with the compiler's message on failure.
pub fn compile(compiler: &str, dir: &Path, args: &[&str]) {
    let out = Command::new(compiler)
        .current_dir(dir)
        .args(FLAGS)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{compiler} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `NAME.c` in `dir` compiled (`-c`) by every installed compiler at every
/// level of [`OPT_LEVELS`].
pub fn build_everywhere(dir: &Path, name: &str) {
    let source = format!("{name}.c");
    let object = format!("{name}.o");
    for compiler in compilers() {
        for level in OPT_LEVELS {
            compile(compiler, dir, &[level, "-c", &source, "-o", &object]);
        }
    }
}

/// Builds `main` (the harness text) against `NAME.c` in `dir` with gcc at
/// `-O2`, runs it and returns the numbers it printed, one per line.
pub fn run_harness(dir: &Path, name: &str, main: &str) -> Vec<f64> {
    std::fs::write(dir.join("main.c"), main).unwrap();
    compile(
        "gcc",
        dir,
        &["-O2", "-o", "main", "main.c", &format!("{name}.c"), "-lm"],
    );
    let out = Command::new(dir.join("main")).output().unwrap();
    assert!(
        out.status.success(),
        "the harness of {name} failed ({}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines()
        .map(|l| l.trim().parse::<f64>().unwrap())
        .collect()
}
