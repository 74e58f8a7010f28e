//! Single precision (`sdt codegen --precision f32`).
//!
//! - The runtime kernels in `float` (`sdt_runtime::c_source::KERNELS_F32`,
//!   the build-time instantiation of `sdt-runtime/c/`) and the shared
//!   `sdt_f32_runtime.c` build with `-std=c99 -Wall -Wextra -Werror
//!   -pedantic -Wdouble-promotion -Wfloat-conversion` and contain no
//!   `double`.
//! - On every bundled model, `NAME_f32.c` (kernels in the model's file)
//!   builds with the same flags (at `-O1`; `-O2` for sc_two_arrays), links with `NAME.c`
//!   into one program, and its `eval` (nominal point, every parameter at
//!   the low end, at the high end) and `freqresp_many` (200 frequencies,
//!   1e-2 to 1e3 rad/s) agree with the `f64` ones to the accuracy the
//!   header states (`EVAL_ERROR_F32`, `FREQ_ERROR_F32`: largest entry
//!   error over largest entry, per matrix and per frequency), with the
//!   same eval status; the `f32` response may add the singular flag (2)
//!   where `j w` is numerically a pole in single precision, and is then
//!   not compared. The measured table is printed (`--nocapture`).
//! - `--runtime shared`: two models in both precisions and both shared
//!   runtimes link into one program and print what the per-model files print.
//! - The checked-in `generated/rust/sc_two_arrays_f32.rs` (on
//!   `sdt_runtime::f32`) agrees with `sc_two_arrays.rs` to the same accuracy.

mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::cc::{compilers, gcc_available};
use sdt::assembly;
use sdt::codegen::{CRuntime, Precision, EVAL_ERROR_F32, FREQ_ERROR_F32};

#[allow(clippy::all, unused)]
mod sc_two_arrays {
    include!("../generated/rust/sc_two_arrays.rs");
}
#[allow(clippy::all, unused)]
mod sc_two_arrays_f32 {
    include!("../generated/rust/sc_two_arrays_f32.rs");
}

/// The contract's flags and the two that catch a `double` left in `float` code.
const FLAGS: [&str; 7] = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-Wdouble-promotion",
    "-Wfloat-conversion",
];

const FREQUENCIES: usize = 200;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("codegen_f32")
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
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

/// `text` without its comments.
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("/*") {
        out.push_str(&rest[..start]);
        rest = rest[start..]
            .find("*/")
            .map_or("", |e| &rest[start + e + 2..]);
    }
    out.push_str(rest);
    out
}

fn cc(compiler: &str, dir: &Path, args: &[&str]) {
    let out = Command::new(compiler)
        .current_dir(dir)
        .args(FLAGS)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{compiler} {args:?} in {}: {}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn run(dir: &Path, program: &str) -> Vec<f64> {
    let out = Command::new(dir.join(program)).output().unwrap();
    assert!(out.status.success(), "{program}: {}", out.status);
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.trim().parse::<f64>().unwrap())
        .collect()
}

#[test]
fn the_float_kernels_build_strictly_and_hold_no_double() {
    use sdt::runtime::c_source::{HEADER_F32, KERNELS_F32};
    assert!(!HEADER_F32.contains("double"));
    assert!(HEADER_F32.contains("#define SDT_F32_CONDITION_LIMIT 1e4f"));
    if !gcc_available() {
        eprintln!("gcc not installed: the C part of this test is skipped");
        return;
    }
    let dir = scratch("kernels");
    std::fs::write(dir.join("sdt_f32_runtime.h"), HEADER_F32).unwrap();
    for k in &KERNELS_F32 {
        assert!(!k.text.contains("double"), "{}", k.file);
        assert!(k.text.contains("sdt_f32_"), "{}", k.file);
        std::fs::write(dir.join(k.file), k.text).unwrap();
        cc("gcc", &dir, &["-O2", "-c", k.file, "-o", "k.o"]);
    }
    let (h, c) = sdt::codegen::c_runtime_with_precision(Precision::F32);
    assert_eq!(h, HEADER_F32);
    assert!(!c.contains("double") && !c.contains(" sdt_lu_solve("));
    std::fs::write(dir.join("sdt_f32_runtime.c"), c).unwrap();
    for compiler in compilers() {
        cc(
            compiler,
            &dir,
            &["-O2", "-c", "sdt_f32_runtime.c", "-o", "r.o"],
        );
    }
}

/// The C program printing, for both precisions of model `name`, at the nominal point and with every parameter at its low
/// and at its high end: the status and `A, B, C, D` of `eval` (each
/// array's length first), the status and the responses of
/// `freqresp_many` at the frequencies.
fn harness(name: &str) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "#include <stdio.h>\n#include <math.h>\n#include \"{name}.h\"\n#include \"{name}_f32.h\"\n\
         #define N {FREQUENCIES}\n#define G ({name}_NY * {name}_NU)\n\
         static void pd(const double *x, size_t n) {{ size_t i; printf(\"%lu\\n\", (unsigned long)n); for (i = 0; i < n; ++i) printf(\"%.17g\\n\", x[i]); }}\n\
         static void pf(const float *x, size_t n) {{ size_t i; printf(\"%lu\\n\", (unsigned long)n); for (i = 0; i < n; ++i) printf(\"%.9g\\n\", (double)x[i]); }}\n\
         static double w[N], re[N * G], im[N * G];\nstatic float wf[N], ref[N * G], imf[N * G];\n\
         int main(void)\n{{\n    int k, point;\n    {name}_params_t p;\n    {name}_f32_params_t q;\n    \
         {name}_ss_t a;\n    {name}_f32_ss_t b;\n    \
         for (k = 0; k < N; ++k) {{\n        w[k] = pow(10.0, -2.0 + 5.0 * k / (N - 1.0));\n        wf[k] = (float)w[k];\n    }}\n    \
         for (point = 0; point < 3; ++point) {{\n        {name}_params_nominal(&p);\n        {name}_f32_params_nominal(&q);\n"
    );
    {
        let _ = write!(
            s,
            "#if {name}_NP > 0\n        for (k = 0; k < {name}_NP && point > 0; ++k) {{\n            \
             double v = point == 1 ? {name}_param_info[k].lo : {name}_param_info[k].hi;\n            \
             ((double *)&p)[k] = v;\n            ((float *)&q)[k] = (float)v;\n        }}\n#endif\n"
        );
    }
    let _ = write!(
        s,
        "        printf(\"%d\\n\", {name}_eval(&p, &a));\n        \
         pd(&a.a[0][0], sizeof a.a / sizeof(double));\n        pd(&a.b[0][0], sizeof a.b / sizeof(double));\n        \
         pd(&a.c[0][0], sizeof a.c / sizeof(double));\n        pd(&a.d[0][0], sizeof a.d / sizeof(double));\n        \
         printf(\"%d\\n\", {name}_f32_eval(&q, &b));\n        \
         pf(&b.a[0][0], sizeof b.a / sizeof(float));\n        pf(&b.b[0][0], sizeof b.b / sizeof(float));\n        \
         pf(&b.c[0][0], sizeof b.c / sizeof(float));\n        pf(&b.d[0][0], sizeof b.d / sizeof(float));\n        \
         printf(\"%d\\n\", {name}_freqresp_many(&p, w, N, re, im));\n        pd(re, N * G);\n        pd(im, N * G);\n        \
         printf(\"%d\\n\", {name}_f32_freqresp_many(&q, wf, N, ref, imf));\n        pf(ref, N * G);\n        pf(imf, N * G);\n    \
         }}\n    return 0;\n}}\n"
    );
    s
}

/// Reads the numbers of [`harness`] in order.
struct Reader(std::vec::IntoIter<f64>);

impl Reader {
    fn status(&mut self) -> u32 {
        self.0.next().unwrap() as u32
    }
    fn array(&mut self) -> Vec<f64> {
        let n = self.0.next().unwrap() as usize;
        (0..n).map(|_| self.0.next().unwrap()).collect()
    }
}

/// Largest entry error of `x` over the largest entry of `reference`
/// (0 when both are zero).
fn rel(x: &[f64], reference: &[f64]) -> f64 {
    let diff = x
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let scale = reference.iter().map(|v| v.abs()).fold(0.0, f64::max);
    if diff == 0.0 {
        0.0
    } else {
        diff / scale.max(f64::MIN_POSITIVE)
    }
}

/// The same for complex responses `(re, im)` of `g` entries, frequency by
/// frequency; the largest over the frequencies.
fn rel_freq(re: &[f64], im: &[f64], re0: &[f64], im0: &[f64], g: usize) -> f64 {
    let mut worst = 0.0f64;
    for k in 0..re.len() / g {
        let r = k * g..(k + 1) * g;
        let mut diff = 0.0f64;
        let mut scale = 0.0f64;
        for i in r {
            diff = diff.max((re[i] - re0[i]).hypot(im[i] - im0[i]));
            scale = scale.max(re0[i].hypot(im0[i]));
        }
        if diff > 0.0 {
            worst = worst.max(diff / scale.max(f64::MIN_POSITIVE));
        }
    }
    worst
}

/// Measured errors of one model: eval (over A, B, C, D and the points
/// where the `f64` eval is OK) and frequency response (over the
/// frequencies and the points where both responses are OK); the points
/// where only the `f32` response says singular (2: `j w` numerically at a
/// pole in single precision, a pivot below `FLT_EPSILON |T|`).
#[derive(Debug, Default, Clone, Copy)]
struct Measured {
    eval: f64,
    freq: f64,
    flagged: usize,
}

fn compare(name: &str, numbers: Vec<f64>, g: usize) -> Measured {
    let mut r = Reader(numbers.into_iter());
    let mut m = Measured::default();
    for point in 0..3 {
        let s64 = r.status();
        let ss64: Vec<Vec<f64>> = (0..4).map(|_| r.array()).collect();
        let s32 = r.status();
        let ss32: Vec<Vec<f64>> = (0..4).map(|_| r.array()).collect();
        assert_eq!(s32, s64, "{name}, point {point}: eval status");
        let f64_status = r.status();
        let (re0, im0) = (r.array(), r.array());
        let f32_status = r.status();
        let (re, im) = (r.array(), r.array());
        if s64 != 0 {
            // Singular in double precision already (the four-bar at the
            // ends of its range): nothing to compare.
            continue;
        }
        for (x, x0) in ss32.iter().zip(&ss64) {
            m.eval = m.eval.max(rel(x, x0));
        }
        assert!(
            f32_status == f64_status || f32_status == f64_status | 2,
            "{name}, point {point}: freqresp status {f32_status} (f64: {f64_status})"
        );
        if f32_status != 0 {
            m.flagged += usize::from(f64_status == 0);
            continue;
        }
        m.freq = m.freq.max(rel_freq(&re, &im, &re0, &im0, g));
    }
    assert!(r.0.next().is_none());
    m
}

#[test]
fn float_c_agrees_with_double_on_every_bundled_model() {
    if !gcc_available() {
        eprintln!("gcc not installed: test skipped");
        return;
    }
    let mut table = String::from(
        "| model | eval (A, B, C, D) | freqresp (200 frequencies) | points flagged singular in f32 only |\n| --- | --: | --: | --: |\n",
    );
    let mut worst = Measured::default();
    let files = models();
    assert!(files.len() >= 6);
    for file in files {
        let model = assembly::load(&file).unwrap();
        let name = model.name.clone();
        let (ny, nu) = (model.lft.ny(), model.lft.nu());
        let dir = scratch(&name);
        let (h, c) = sdt::codegen::c(&model).unwrap();
        std::fs::write(dir.join(format!("{name}.h")), h).unwrap();
        std::fs::write(dir.join(format!("{name}.c")), c).unwrap();
        let (h, c) =
            sdt::codegen::c_with_precision(&model, CRuntime::PerModel, Precision::F32).unwrap();
        std::fs::write(dir.join(format!("{name}_f32.h")), &h).unwrap();
        std::fs::write(dir.join(format!("{name}_f32.c")), &c).unwrap();
        assert!(
            !code(&h).contains("double") && !code(&c).contains("double"),
            "{name}"
        );
        assert!(h.contains(&format!("{name}_f32_eval")) && h.contains("Single precision"));
        let f32_c = format!("{name}_f32.c");
        cc("gcc", &dir, &["-O1", "-c", &f32_c, "-o", "f32.o"]);
        std::fs::write(dir.join("main.c"), harness(&name)).unwrap();
        // main.c is not float code: the contract's flags only.
        let out = Command::new("gcc")
            .current_dir(&dir)
            .args([
                "-std=c99",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-pedantic",
                "-O1",
            ])
            .args(["-o", "main", "main.c", &format!("{name}.c"), "f32.o", "-lm"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let m = compare(&name, run(&dir, "main"), ny * nu);
        let _ = writeln!(
            table,
            "| {name} | {:.1e} | {:.1e} | {} of 3 |",
            m.eval, m.freq, m.flagged
        );
        worst.eval = worst.eval.max(m.eval);
        worst.freq = worst.freq.max(m.freq);
    }
    println!("f32 against f64, largest relative error:\n{table}");
    assert!(
        worst.eval <= EVAL_ERROR_F32 && worst.freq <= FREQ_ERROR_F32,
        "{worst:?} above the stated accuracy ({EVAL_ERROR_F32:e}, {FREQ_ERROR_F32:e}):\n{table}"
    );
}

#[test]
fn shared_runtimes_of_both_precisions_link_into_one_program() {
    if !gcc_available() {
        eprintln!("gcc not installed: test skipped");
        return;
    }
    let dir = scratch("shared");
    let mut sources = Vec::new();
    let names = ["sc_two_arrays", "four_bar"];
    for name in names {
        let model = assembly::load(&root().join(format!("examples/models/{name}.toml"))).unwrap();
        for precision in [Precision::F64, Precision::F32] {
            let (h, c) =
                sdt::codegen::c_with_precision(&model, CRuntime::Shared, precision).unwrap();
            let stem = format!("{name}{}", precision.suffix());
            std::fs::write(dir.join(format!("{stem}.h")), h).unwrap();
            std::fs::write(dir.join(format!("{stem}.c")), c).unwrap();
            sources.push(format!("{stem}.c"));
        }
    }
    for precision in [Precision::F64, Precision::F32] {
        let (h, c) = sdt::codegen::c_runtime_with_precision(precision);
        let base = precision.c_runtime_name();
        std::fs::write(dir.join(format!("{base}.h")), h).unwrap();
        std::fs::write(dir.join(format!("{base}.c")), c).unwrap();
        sources.push(format!("{base}.c"));
    }
    for f in sources.iter().filter(|f| f.contains("f32")) {
        cc("gcc", &dir, &["-O2", "-c", f, "-o", "x.o"]);
    }
    // One program calling both precisions of sc_two_arrays (and linking
    // four_bar's too): the same numbers as the per-model harness prints.
    let name = names[0];
    std::fs::write(dir.join("main.c"), harness(name)).unwrap();
    let mut args: Vec<String> = [
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-pedantic",
        "-O2",
    ]
    .map(String::from)
    .to_vec();
    args.extend(["-o".into(), "main".into(), "main.c".into()]);
    args.extend(sources.iter().cloned());
    args.push("-lm".into());
    let out = Command::new("gcc")
        .current_dir(&dir)
        .args(&args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let shared = run(&dir, "main");
    let m = compare(name, shared.clone(), 6 * 8);
    assert!(
        m.eval <= EVAL_ERROR_F32 && m.freq <= FREQ_ERROR_F32,
        "{m:?}"
    );
    // The per-model build of the same pair prints the same numbers (the
    // same kernels, the same flags).
    let single = scratch("shared_per_model");
    let model = assembly::load(&root().join(format!("examples/models/{name}.toml"))).unwrap();
    for precision in [Precision::F64, Precision::F32] {
        let (h, c) = sdt::codegen::c_with_precision(&model, CRuntime::PerModel, precision).unwrap();
        let stem = format!("{name}{}", precision.suffix());
        std::fs::write(single.join(format!("{stem}.h")), h).unwrap();
        std::fs::write(single.join(format!("{stem}.c")), c).unwrap();
    }
    std::fs::write(single.join("main.c"), harness(name)).unwrap();
    let out = Command::new("gcc")
        .current_dir(&single)
        .args(["-std=c99", "-O2", "-o", "main", "main.c"])
        .args([format!("{name}.c"), format!("{name}_f32.c")])
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(run(&single, "main"), shared);
}

#[test]
fn float_rust_agrees_with_double() {
    use sc_two_arrays::ScTwoArrays;
    use sc_two_arrays_f32::ScTwoArrays as ScTwoArrays32;
    use sdt::runtime::f32::GeneratedModel as _;
    use sdt::runtime::GeneratedModel as _;
    let w: Vec<f64> = (0..FREQUENCIES)
        .map(|k| 10f64.powf(-2.0 + 5.0 * k as f64 / (FREQUENCIES - 1) as f64))
        .collect();
    let w32: Vec<f32> = w.iter().map(|&x| x as f32).collect();
    let mut worst = Measured::default();
    for (theta, m_hub) in [(0.3, 900.0), (-3.0, 500.0), (3.0, 1500.0), (0.0, 1000.0)] {
        let p = sc_two_arrays::Params { theta, m_hub };
        let q = sc_two_arrays_f32::Params {
            theta: theta as f32,
            m_hub: m_hub as f32,
        };
        let (a, s64) = ScTwoArrays::eval(&p);
        let (b, s32) = ScTwoArrays32::eval(&q);
        assert_eq!(s32, s64);
        let wide = |x: &[f32]| x.iter().map(|&v| f64::from(v)).collect::<Vec<f64>>();
        for (x, x0) in [
            (wide(b.a.as_flattened()), a.a.as_flattened().to_vec()),
            (wide(b.b.as_flattened()), a.b.as_flattened().to_vec()),
            (wide(b.c.as_flattened()), a.c.as_flattened().to_vec()),
            (wide(b.d.as_flattened()), a.d.as_flattened().to_vec()),
        ] {
            worst.eval = worst.eval.max(rel(&x, &x0));
        }
        let mut g64 = vec![[[num_complex::Complex64::new(0.0, 0.0); 8]; 6]; FREQUENCIES];
        let mut g32 = vec![[[num_complex::Complex32::new(0.0, 0.0); 8]; 6]; FREQUENCIES];
        assert_eq!(ScTwoArrays::freq_response_many(&p, &w, &mut g64), s64);
        assert_eq!(ScTwoArrays32::freq_response_many(&q, &w32, &mut g32), s32);
        let flat = |g: &[[[num_complex::Complex64; 8]; 6]]| -> (Vec<f64>, Vec<f64>) {
            let z: Vec<_> = g.iter().flat_map(|m| m.iter().flatten().copied()).collect();
            (
                z.iter().map(|c| c.re).collect(),
                z.iter().map(|c| c.im).collect(),
            )
        };
        let g32_wide: Vec<[[num_complex::Complex64; 8]; 6]> = g32
            .iter()
            .map(|m| {
                m.map(|row| row.map(|z| num_complex::Complex64::new(z.re.into(), z.im.into())))
            })
            .collect();
        let (re0, im0) = flat(&g64);
        let (re, im) = flat(&g32_wide);
        worst.freq = worst.freq.max(rel_freq(&re, &im, &re0, &im0, 48));
        // The single-precision zero-order hold is finite.
        let (d, s) = ScTwoArrays32::discretize(&q, 0.01);
        assert_eq!(s, s32);
        assert!(d.a.as_flattened().iter().all(|x| x.is_finite()));
    }
    println!("sc_two_arrays, Rust f32 against f64: {worst:?}");
    assert!(
        worst.eval <= EVAL_ERROR_F32 && worst.freq <= FREQ_ERROR_F32,
        "{worst:?}"
    );
}

#[test]
fn the_float_header_states_its_thresholds_and_accuracy() {
    let model = assembly::load(&root().join("examples/models/sc_two_arrays.toml")).unwrap();
    let (h, _) =
        sdt::codegen::c_with_precision(&model, CRuntime::PerModel, Precision::F32).unwrap();
    for needle in [
        "sc_two_arrays_f32_params_t",
        "float a[sc_two_arrays_f32_NX][sc_two_arrays_f32_NX];",
        "int  sc_two_arrays_f32_eval(const sc_two_arrays_f32_params_t *p, sc_two_arrays_f32_ss_t *out);",
        "#ifndef SC_TWO_ARRAYS_F32_H",
        "estimate 1e4 (1e12 in double precision)",
        "FLT_EPSILON",
        &format!("{EVAL_ERROR_F32:e};"),
        &format!("rad/s within {FREQ_ERROR_F32:e}"),
    ] {
        assert!(h.contains(needle), "{needle}\n{h}");
    }
    let rust = sdt::codegen::rust_with_precision(&model, "sdt_runtime", Precision::F32).unwrap();
    assert!(rust.contains("use sdt_runtime::f32 as rt;") && rust.contains("pub theta: f32,"));
    assert!(!rust.contains("f64") && !rust.contains("Complex64"));
}
