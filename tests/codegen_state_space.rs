//! A plain state space generated without an assembly: the state-space JSON
//! `tests/fixtures/codegen/random_state_space.json` (random, stable, 6
//! states, 2 inputs, 3 outputs, no parameter) through `codegen::Source`.
//! The generated Rust (checked in beside it; `SDT_BLESS=1` rewrites it) and
//! the generated C reproduce `A`, `B`, `C`, `D` exactly and the frequency
//! response of `StateSpace::freqresp` to 1e-12 relative (matrix norm), at
//! one frequency (Hessenberg form) and at many (block-diagonal form).

mod common;

use std::path::{Path, PathBuf};

use common::cc;
use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt::codegen::{self, Source};
use sdt::lft::Lft;
use sdt::linsys::logspace;
use sdt::StateSpace;

#[allow(unused_imports, clippy::all)]
mod generated {
    include!("fixtures/codegen/random_state_space.rs");
}
use generated::{GeneratedModel, RandomStateSpace, Status};

const NAME: &str = "random_state_space";

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/codegen")
}

/// The fixture: its name and its system.
fn system() -> (String, StateSpace) {
    let path = fixtures().join(format!("{NAME}.json"));
    let text = std::fs::read_to_string(&path).unwrap();
    sdt::io::state_space::read_json(&text, &path.display().to_string(), "x").unwrap()
}

/// Relative difference of two responses, matrix norm.
fn crel(got: &DMatrix<Complex64>, reference: &DMatrix<Complex64>) -> f64 {
    (got - reference).norm() / reference.norm()
}

/// Frequencies: fewer than `BLOCK_DIAGONAL_FROM` in the Hessenberg path,
/// 60 in the block-diagonal one.
fn frequencies() -> Vec<f64> {
    logspace(1e-2, 1e2, 60).unwrap()
}

#[test]
fn the_checked_in_rust_is_the_generators_output() {
    let (name, sys) = system();
    assert_eq!(name, NAME);
    let lft = Lft::from(sys);
    let text = codegen::rust(Source::new(&name, &lft, &[])).unwrap();
    let path = fixtures().join(format!("{NAME}.rs"));
    if std::env::var_os("SDT_BLESS").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    assert!(
        std::fs::read_to_string(&path).unwrap() == text,
        "{} differs from the generator's output; rerun with SDT_BLESS=1",
        path.display()
    );
}

#[test]
fn the_generated_rust_reproduces_the_state_space() {
    let (_, sys) = system();
    let p = generated::Params::nominal();
    let (ss, status) = RandomStateSpace::eval(&p);
    assert_eq!(status, Status::OK);
    let dm = |rows: usize, cols: usize, at: &dyn Fn(usize, usize) -> f64| {
        DMatrix::from_fn(rows, cols, at)
    };
    let (n, nu, ny) = (generated::NX, generated::NU, generated::NY);
    assert_eq!(&dm(n, n, &|i, j| ss.a[i][j]), sys.a());
    assert_eq!(&dm(n, nu, &|i, j| ss.b[i][j]), sys.b());
    assert_eq!(&dm(ny, n, &|i, j| ss.c[i][j]), sys.c());
    assert_eq!(&dm(ny, nu, &|i, j| ss.d[i][j]), sys.d());
    assert_eq!(generated::INPUT_NAMES.to_vec(), sys.inputs());
    assert_eq!(generated::OUTPUT_NAMES.to_vec(), sys.outputs());

    let w = frequencies();
    let reference = sys.freqresp(&w).unwrap();
    let mut many = vec![[[Complex64::new(0.0, 0.0); 2]; 3]; w.len()];
    assert_eq!(
        RandomStateSpace::freq_response_many(&p, &w, &mut many),
        Status::OK
    );
    let mut worst = 0.0f64;
    for (k, (&wk, g)) in w.iter().zip(&reference.response).enumerate() {
        let (one, status) = RandomStateSpace::freq_response(&p, wk);
        assert_eq!(status, Status::OK);
        for resp in [one, many[k]] {
            let e = crel(&DMatrix::from_fn(ny, nu, |i, j| resp[i][j]), g);
            assert!(e <= 1e-12, "w = {wk}: {e:e}");
            worst = worst.max(e);
        }
    }
    eprintln!("Rust: largest relative error of the frequency response {worst:e}");
}

#[test]
fn the_generated_c_reproduces_the_state_space() {
    assert!(cc::gcc_available(), "the generated C is built with gcc");
    let (name, sys) = system();
    let lft = Lft::from(sys.clone());
    let (h, c) = codegen::c(Source::new(&name, &lft, &[])).unwrap();
    let dir = std::env::temp_dir().join(format!("sdt-codegen-ss-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{NAME}.h")), h).unwrap();
    std::fs::write(dir.join(format!("{NAME}.c")), c).unwrap();
    cc::build_everywhere(&dir, NAME);
    let (n, nu, ny) = (sys.nx(), sys.nu(), sys.ny());
    let w = frequencies();
    let list: Vec<String> = w.iter().map(|x| format!("{x:e}")).collect();
    let (nw, ng) = (w.len(), ny * nu);
    let main = format!(
        "#include <stdio.h>\n#include \"{NAME}.h\"\n\n\
         static void print(const double *x, int n)\n{{\n    int i;\n    for (i = 0; i < n; ++i) {{\n        printf(\"%.17g\\n\", x[i]);\n    }}\n}}\n\n\
         int main(void)\n{{\n    static const double w[{nw}] = {{{ws}}};\n    static double re[{nw} * {ng}], im[{nw} * {ng}];\n    \
         double re1[{ny}][{nu}], im1[{ny}][{nu}];\n    {NAME}_params_t p;\n    {NAME}_ss_t ss;\n    int k;\n    \
         {NAME}_params_nominal(&p);\n    printf(\"%d\\n\", {NAME}_eval(&p, &ss));\n    \
         print(&ss.a[0][0], {n} * {n});\n    print(&ss.b[0][0], {n} * {nu});\n    print(&ss.c[0][0], {ny} * {n});\n    print(&ss.d[0][0], {ny} * {nu});\n    \
         printf(\"%d\\n\", {NAME}_freqresp_many(&p, w, {nw}, re, im));\n    print(re, {nw} * {ng});\n    print(im, {nw} * {ng});\n    \
         for (k = 0; k < {nw}; ++k) {{\n        printf(\"%d\\n\", {NAME}_freqresp(&p, w[k], re1, im1));\n        \
         print(&re1[0][0], {ng});\n        print(&im1[0][0], {ng});\n    }}\n    return 0;\n}}\n",
        ws = list.join(", "),
    );
    let numbers = cc::run_harness(&dir, NAME, &main);
    let _ = std::fs::remove_dir_all(&dir);
    let mut at = 0;
    let mut next = |rows: usize, cols: usize| {
        let m = DMatrix::from_row_slice(rows, cols, &numbers[at..at + rows * cols]);
        at += rows * cols;
        m
    };
    assert_eq!(next(1, 1)[0], 0.0, "status of eval");
    // %.17g round-trips: the tables are the matrices, bit for bit.
    assert_eq!(&next(n, n), sys.a());
    assert_eq!(&next(n, nu), sys.b());
    assert_eq!(&next(ny, n), sys.c());
    assert_eq!(&next(ny, nu), sys.d());
    let reference = sys.freqresp(&w).unwrap();
    let response = |re: DMatrix<f64>, im: DMatrix<f64>| {
        DMatrix::from_fn(ny, nu, |i, j| Complex64::new(re[(i, j)], im[(i, j)]))
    };
    assert_eq!(next(1, 1)[0], 0.0, "status of freqresp_many");
    let re = next(nw * ny, nu);
    let im = next(nw * ny, nu);
    let mut worst = 0.0f64;
    for (k, g) in reference.response.iter().enumerate() {
        let rows = |m: &DMatrix<f64>| m.rows(k * ny, ny).clone_owned();
        let e = crel(&response(rows(&re), rows(&im)), g);
        assert!(e <= 1e-12, "freqresp_many at w = {}: {e:e}", w[k]);
        worst = worst.max(e);
    }
    for (k, g) in reference.response.iter().enumerate() {
        assert_eq!(next(1, 1)[0], 0.0, "status of freqresp");
        let (re, im) = (next(ny, nu), next(ny, nu));
        let e = crel(&response(re, im), g);
        assert!(e <= 1e-12, "freqresp at w = {}: {e:e}", w[k]);
        worst = worst.max(e);
    }
    assert_eq!(at, numbers.len(), "all output read");
    eprintln!("C: largest relative error of the frequency response {worst:e}");
}
