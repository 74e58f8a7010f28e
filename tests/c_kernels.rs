//! The C kernels of the runtime (`sdt-runtime/c/`), on their own: each
//! file compiles by itself with `gcc -std=c99 -Wall -Wextra -Werror
//! -pedantic -c` at `-O0` and `-O2`, and a small C driver linked with all
//! of them (at `-O0` and at `-O2`) agrees with the Rust kernels on the same
//! random input to 1e-13 relative: the LU solve and its condition
//! estimate, the transposed solve with the factors (several right-hand
//! sides; its residual `A^T X - B` checked too), balancing, the Hessenberg
//! form (H, Q^T B, C Q), the Schur eigenvalues and block-diagonal form, the frequency response at a few
//! frequencies (both preparations), the matrix exponential and the
//! zero-order hold. The Rust side is read through the public kernels and,
//! for the reduced forms, the `Debug` text of `FreqResponse` (its fields).
//! Fails without gcc in CI, skipped with a note elsewhere.

mod common;

use std::fmt::Write;
use std::path::{Path, PathBuf};

use common::cc::{compile, gcc_available, OPT_LEVELS};
use num_complex::Complex64;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdt::generated::c_source::KERNELS;
use sdt::generated::{
    balance_row_major, expm, lu_factor, lu_solve_cond, lu_solve_transposed_factored,
    zero_order_hold, FreqResponse, StateSpace, Status,
};

const NX: usize = 9;
const NU: usize = 3;
const NY: usize = 2;
const LU_N: usize = 7;
const LU_K: usize = 3;
const EXPM_N: usize = 6;
const ZOH_NX: usize = 5;
const ZOH_NU: usize = 2;
const FREQS: [f64; 5] = [0.0, 0.3, 1.7, 4.0, 12.0];

fn kernel_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sdt-runtime/c")
}

fn list(x: &[f64]) -> String {
    x.iter()
        .map(|v| format!("{v:e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Largest `|a - b|` over `max |b|`.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if diff == 0.0 {
        0.0
    } else {
        diff / scale.max(f64::MIN_POSITIVE)
    }
}

/// The numbers of the field `name` in the `Debug` text of a struct.
fn field(debug: &str, name: &str) -> Vec<f64> {
    let key = format!(" {name}: ");
    let at = debug
        .find(&key)
        .unwrap_or_else(|| panic!("field {name} in {debug}"))
        + key.len();
    let rest = &debug[at..];
    let mut depth = 0usize;
    let mut end = rest.len();
    for (i, ch) in rest.char_indices() {
        match ch {
            '[' | '(' => depth += 1,
            ']' | ')' => depth -= 1,
            ',' if depth == 0 => {
                end = i;
                break;
            }
            _ => {}
        }
        if depth == 0 && (ch == ']' || ch == ')') {
            end = i + 1;
            break;
        }
    }
    rest[..end]
        .split(|c: char| "[](), ".contains(c))
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<f64>().unwrap())
        .collect()
}

/// The eigenvalues of the quasi-triangular `t` (`n x n` row-major), from
/// its 1x1 and 2x2 diagonal blocks, sorted.
fn quasi_triangular_eigenvalues(t: &[f64], n: usize) -> Vec<Complex64> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1) * n + i] != 0.0 {
            let (a, b, c, d) = (
                t[i * n + i],
                t[i * n + i + 1],
                t[(i + 1) * n + i],
                t[(i + 1) * n + i + 1],
            );
            let tr = (a + d) / 2.0;
            let disc = Complex64::new((a - d) * (a - d) / 4.0 + b * c, 0.0).sqrt();
            out.push(tr + disc);
            out.push(tr - disc);
            i += 2;
        } else {
            out.push(Complex64::new(t[i * n + i], 0.0));
            i += 1;
        }
    }
    out.sort_by(|x, y| (x.re, x.im).partial_cmp(&(y.re, y.im)).unwrap());
    out
}

fn matrix<const R: usize, const C: usize>(rng: &mut StdRng, scale: f64) -> [[f64; C]; R] {
    let mut m = [[0.0; C]; R];
    for row in m.iter_mut() {
        for x in row.iter_mut() {
            *x = rng.gen_range(-1.0..1.0) * scale;
        }
    }
    m
}

/// The driver: prints (`%.17g`, one a line) what the Rust side computes in
/// `check`, in the same order.
fn driver(
    lu_a: &[f64],
    lu_b: &[f64],
    bal: &[f64],
    ss: &StateSpace<NX, NU, NY>,
    em: &[f64],
    zoh: &StateSpace<ZOH_NX, ZOH_NU, 1>,
    dt: f64,
) -> String {
    let mut s = String::from(
        "#include <stdio.h>\n#include \"sdt_runtime.h\"\n\n\
         static void print(const double *x, int n)\n{\n    int i;\n    for (i = 0; i < n; ++i) {\n        printf(\"%.17g\\n\", x[i]);\n    }\n}\n\n\
         int main(void)\n{\n",
    );
    let _ = writeln!(
        s,
        "    double lu_a[{}] = {{{}}};\n    double lu_b[{}] = {{{}}};\n    double lu_bt[{}] = {{{}}};\n    int piv[{LU_N}];\n    double lu_work[SDT_LU_WORK({LU_N})];\n    double cond;\n    \
         double bal[{}] = {{{}}};\n    double d[{NX}];\n    \
         const double a[{}] = {{{}}};\n    const double b[{}] = {{{}}};\n    const double c[{}] = {{{}}};\n    const double dd[{}] = {{{}}};\n    \
         const double w[{}] = {{{}}};\n    double storage[SDT_FREQ_RESPONSE_DOUBLES({NX}, {NU}, {NY})];\n    int groups[2 * {NX}];\n    sdt_freq_response_t f;\n    \
         double re[{nf} * {NY} * {NU}], im[{nf} * {NY} * {NU}];\n    int k;\n    \
         const double em[{}] = {{{}}};\n    double er[{EXPM_N} * {EXPM_N}];\n    double ework[SDT_EXPM_WORK({EXPM_N})];\n    int eiwork[{EXPM_N}];\n    \
         const double za[{}] = {{{}}};\n    const double zb[{}] = {{{}}};\n    double ad[{ZOH_NX} * {ZOH_NX}], bd[{ZOH_NX} * {ZOH_NU}];\n    \
         double zwork[SDT_ZERO_ORDER_HOLD_WORK({ZOH_NX}, {ZOH_NU})];\n    int ziwork[{ZOH_NX} + {ZOH_NU}];",
        lu_a.len(),
        list(lu_a),
        lu_b.len(),
        list(lu_b),
        lu_b.len(),
        list(lu_b),
        bal.len(),
        list(bal),
        NX * NX,
        list(ss.a.as_flattened()),
        NX * NU,
        list(ss.b.as_flattened()),
        NY * NX,
        list(ss.c.as_flattened()),
        NY * NU,
        list(ss.d.as_flattened()),
        FREQS.len(),
        list(&FREQS),
        em.len(),
        list(em),
        ZOH_NX * ZOH_NX,
        list(zoh.a.as_flattened()),
        ZOH_NX * ZOH_NU,
        list(zoh.b.as_flattened()),
        nf = FREQS.len(),
    );
    let _ = writeln!(
        s,
        "    printf(\"%d\\n\", sdt_lu_solve_cond(lu_a, {LU_N}, lu_b, {LU_K}, piv, lu_work, &cond));\n    \
         printf(\"%.17g\\n\", cond);\n    print(lu_b, {lu_bn});\n    \
         sdt_lu_solve_transposed_factored(lu_a, piv, {LU_N}, lu_bt, {LU_K});\n    print(lu_bt, {lu_bn});\n    \
         sdt_balance_row_major(bal, {NX}, d);\n    print(bal, {NX} * {NX});\n    print(d, {NX});\n    \
         sdt_freq_response_bind(&f, {NX}, {NU}, {NY}, storage, groups);\n    \
         sdt_freq_response_hessenberg(&f, a, b, c, dd);\n    \
         print(f.t, {NX} * {NX});\n    print(f.b, {NX} * {NU});\n    print(f.c, {NY} * {NX});\n    \
         for (k = 0; k < {nf}; ++k) {{\n        printf(\"%d\\n\", sdt_freq_response_eval(&f, w[k], re, im));\n        print(re, {NY} * {NU});\n        print(im, {NY} * {NU});\n    }}\n    \
         sdt_freq_response_new(&f, a, b, c, dd);\n    \
         printf(\"%d\\n\", f.count);\n    print(f.t, {NX} * {NX});\n    print(f.b, {NX} * {NU});\n    print(f.c, {NY} * {NX});\n    \
         printf(\"%d\\n\", sdt_freq_response_eval_many(&f, w, {nf}, re, im));\n    print(re, {nf} * {NY} * {NU});\n    print(im, {nf} * {NY} * {NU});\n    \
         printf(\"%d\\n\", sdt_expm(em, {EXPM_N}, {EXPM_N}, er, ework, eiwork));\n    print(er, {EXPM_N} * {EXPM_N});\n    \
         printf(\"%d\\n\", sdt_zero_order_hold(za, zb, {ZOH_NX}, {ZOH_NU}, {dt:e}, ad, bd, zwork, ziwork));\n    \
         print(ad, {ZOH_NX} * {ZOH_NX});\n    print(bd, {ZOH_NX} * {ZOH_NU});\n    return 0;\n}}",
        lu_bn = LU_N * LU_K,
        nf = FREQS.len(),
    );
    s
}

/// Builds the driver with every kernel file at `level` and returns what it printed.
fn run(dir: &Path, level: &str, main: &str) -> Vec<f64> {
    std::fs::write(dir.join("main.c"), main).unwrap();
    let mut args: Vec<String> = vec![
        level.into(),
        "-I".into(),
        kernel_dir().display().to_string(),
        "-o".into(),
        "main".into(),
        "main.c".into(),
    ];
    for k in &KERNELS {
        args.push(kernel_dir().join(k.file).display().to_string());
    }
    args.push("-lm".into());
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    compile("gcc", dir, &refs);
    let out = std::process::Command::new(dir.join("main"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.trim().parse::<f64>().unwrap())
        .collect()
}

#[test]
fn every_kernel_file_compiles_on_its_own() {
    if !gcc_available() {
        eprintln!("gcc not found: the C kernel test is skipped");
        return;
    }
    let dir = std::env::temp_dir().join(format!("sdt-c-kernels-own-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let include = kernel_dir().display().to_string();
    for k in &KERNELS {
        // The text the generator embeds is the file.
        let file = kernel_dir().join(k.file);
        assert_eq!(
            std::fs::read_to_string(&file).unwrap(),
            k.text,
            "{}",
            k.file
        );
        for level in OPT_LEVELS {
            compile(
                "gcc",
                &dir,
                &[
                    level,
                    "-I",
                    &include,
                    "-c",
                    &file.display().to_string(),
                    "-o",
                    "kernel.o",
                ],
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn c_kernels_agree_with_the_rust_kernels() {
    if !gcc_available() {
        eprintln!("gcc not found: the C kernel test is skipped");
        return;
    }
    let dir = std::env::temp_dir().join(format!("sdt-c-kernels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = StdRng::seed_from_u64(12);

    // LU: a well-conditioned matrix (diagonally weighted), three right-hand sides.
    let mut lu_a = matrix::<LU_N, LU_N>(&mut rng, 1.0);
    for (i, row) in lu_a.iter_mut().enumerate() {
        row[i] += 3.0;
    }
    let lu_b = matrix::<LU_N, LU_K>(&mut rng, 1.0);
    // Balancing: rows and columns scaled over eight decades.
    let mut bal = matrix::<NX, NX>(&mut rng, 1.0);
    for (i, row) in bal.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x *= 10f64.powi(i as i32 - 4) / 10f64.powi(j as i32 - 4);
        }
    }
    // A stable random model, poles of size 1..10.
    let mut ss = StateSpace::<NX, NU, NY>::zeroed();
    ss.a = matrix(&mut rng, 3.0);
    for (i, row) in ss.a.iter_mut().enumerate() {
        row[i] -= 6.0;
    }
    ss.b = matrix(&mut rng, 1.0);
    ss.c = matrix(&mut rng, 1.0);
    ss.d = matrix(&mut rng, 0.1);
    let em = matrix::<EXPM_N, EXPM_N>(&mut rng, 2.0);
    let mut zoh = StateSpace::<ZOH_NX, ZOH_NU, 1>::zeroed();
    zoh.a = matrix(&mut rng, 2.0);
    zoh.b = matrix(&mut rng, 1.0);
    let dt = 0.3;

    // The Rust kernels.
    let mut rust: Vec<(&str, Vec<f64>)> = Vec::new();
    let (mut a, mut b) = (lu_a, lu_b);
    let (cond, status) = lu_solve_cond(&mut a, &mut b);
    rust.push(("LU status", vec![status.bits() as f64]));
    rust.push(("condition estimate", vec![cond]));
    rust.push(("LU solve", b.as_flattened().to_vec()));
    // The transposed solve with the factors (those of the solve above).
    let (mut factors, mut piv, mut bt) = (lu_a, [0usize; LU_N], lu_b);
    assert_eq!(lu_factor(&mut factors, &mut piv), Status::OK);
    lu_solve_transposed_factored(&factors, &piv, &mut bt);
    for i in 0..LU_N {
        for c in 0..LU_K {
            let r: f64 = (0..LU_N).map(|j| lu_a[j][i] * bt[j][c]).sum::<f64>() - lu_b[i][c];
            assert!(r.abs() < 1e-13, "A^T X - B at ({i}, {c}): {r:e}");
        }
    }
    rust.push(("transposed LU solve", bt.as_flattened().to_vec()));
    let mut balanced = bal.as_flattened().to_vec();
    let mut d = [0.0; NX];
    balance_row_major(&mut balanced, NX, &mut d);
    rust.push(("balanced A", balanced));
    rust.push(("balancing D", d.to_vec()));
    let mut f = FreqResponse::hessenberg(&ss);
    let debug = format!("{f:?}");
    rust.push(("Hessenberg H", field(&debug, "t")));
    rust.push(("Hessenberg Q^T B", field(&debug, "b")));
    rust.push(("Hessenberg C Q", field(&debug, "c")));
    let mut out = [[Complex64::new(0.0, 0.0); NU]; NY];
    for &w in &FREQS {
        let status = f.eval(w, &mut out);
        rust.push(("Hessenberg status", vec![status.bits() as f64]));
        rust.push((
            "Hessenberg G re",
            out.as_flattened().iter().map(|z| z.re).collect(),
        ));
        rust.push((
            "Hessenberg G im",
            out.as_flattened().iter().map(|z| z.im).collect(),
        ));
    }
    let mut f = FreqResponse::new(&ss);
    let debug = format!("{f:?}");
    rust.push(("group count", vec![f.groups().0 as f64]));
    let t_rust = field(&debug, "t");
    rust.push(("block-diagonal T", t_rust.clone()));
    rust.push(("block-diagonal B", field(&debug, "b")));
    rust.push(("block-diagonal C", field(&debug, "c")));
    let mut many = [[[Complex64::new(0.0, 0.0); NU]; NY]; FREQS.len()];
    let status = f.eval_many(&FREQS, &mut many);
    rust.push(("block-diagonal status", vec![status.bits() as f64]));
    rust.push((
        "block-diagonal G re",
        many.iter()
            .flat_map(|g| g.as_flattened())
            .map(|z| z.re)
            .collect(),
    ));
    rust.push((
        "block-diagonal G im",
        many.iter()
            .flat_map(|g| g.as_flattened())
            .map(|z| z.im)
            .collect(),
    ));
    let (e, status) = expm(&em, EXPM_N);
    rust.push(("expm status", vec![status.bits() as f64]));
    rust.push(("expm", e.as_flattened().to_vec()));
    let mut held = StateSpace::zeroed();
    let status = zero_order_hold::<ZOH_NX, ZOH_NU, 1, { ZOH_NX + ZOH_NU }>(&zoh, dt, &mut held);
    rust.push(("zero-order hold status", vec![status.bits() as f64]));
    rust.push(("Ad", held.a.as_flattened().to_vec()));
    rust.push(("Bd", held.b.as_flattened().to_vec()));
    assert_eq!(Status::OK.bits(), 0);

    let main = driver(
        lu_a.as_flattened(),
        lu_b.as_flattened(),
        bal.as_flattened(),
        &ss,
        em.as_flattened(),
        &zoh,
        dt,
    );
    for level in OPT_LEVELS {
        let mut numbers = run(&dir, level, &main).into_iter();
        let mut t_c = Vec::new();
        for (what, expected) in &rust {
            let got: Vec<f64> = (0..expected.len())
                .map(|_| numbers.next().unwrap())
                .collect();
            let e = rel(&got, expected);
            assert!(
                e <= 1e-13,
                "{level} {what}: {e:e}\nC    {got:?}\nRust {expected:?}"
            );
            if *what == "block-diagonal T" {
                t_c = got;
            }
        }
        assert!(numbers.next().is_none(), "all output read");
        // The Schur eigenvalues, from the diagonal blocks of T.
        let (ec, er) = (
            quasi_triangular_eigenvalues(&t_c, NX),
            quasi_triangular_eigenvalues(&t_rust, NX),
        );
        let scale = er.iter().fold(0.0f64, |m, z| m.max(z.norm()));
        for (x, y) in ec.iter().zip(&er) {
            assert!(
                (x - y).norm() <= 1e-13 * scale,
                "{level} eigenvalues {ec:?} {er:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
