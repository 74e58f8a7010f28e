//! The checked-in generated C (`generated/c/`) of every bundled model:
//! `NAME.c` builds with `gcc -std=c99 -Wall -Wextra -Werror -pedantic -c`,
//! and a small C program printing (`%.17g`) `NAME_eval`,
//! `NAME_freqresp_many`, `NAME_freqresp` and `NAME_discretize` at random
//! parameter points agrees with the runtime (1e-12 relative for A, B, C, D;
//! 1e-10 for the frequency responses (1e-9 for `sc_ten_mode_arrays`, see
//! `common::response_tolerance`) and the discretisation). Skipped
//! (with a note) where `gcc` is not installed.

mod common;

use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdt::assembly;
use sdt::linsys::logspace;

const FLAGS: [&str; 5] = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn gcc_available() -> bool {
    Command::new("gcc").arg("--version").output().is_ok()
}

fn gcc(dir: &Path, args: &[&str]) {
    let out = Command::new("gcc")
        .current_dir(dir)
        .args(FLAGS)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gcc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let diff = (a - b).norm();
    if diff == 0.0 {
        0.0
    } else {
        diff / b.norm().max(f64::MIN_POSITIVE)
    }
}

fn check(name: &str) {
    let model = assembly::load(&root().join(format!("examples/models/{name}.toml"))).unwrap();
    let lft = &model.lft;
    let (nx, nu, ny) = (lft.nx(), lft.nu(), lft.ny());
    let dir = std::env::temp_dir().join(format!("sdt-codegen-c-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for ext in ["h", "c"] {
        std::fs::copy(
            root().join(format!("generated/c/{name}.{ext}")),
            dir.join(format!("{name}.{ext}")),
        )
        .unwrap();
    }
    // The contract's build line, on its own.
    gcc(&dir, &["-c", &format!("{name}.c")]);

    let mut rng = StdRng::seed_from_u64(11);
    let points: Vec<Vec<f64>> = (0..5)
        .map(|k| {
            model
                .parameters
                .iter()
                .map(|p| {
                    if k == 0 {
                        p.nominal()
                    } else {
                        rng.gen_range(p.lo()..=p.hi())
                    }
                })
                .collect()
        })
        .collect();
    let w = logspace(1e-2, 1e2, 25).unwrap();
    let dts = [1e-3, 0.1, 2.0];
    // State arrays of a model without states are 1-sized placeholders in C.
    let ax = nx.max(1);
    let mut main = format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\n\
         static void print(const double *x, int n)\n{{\n    int i;\n    for (i = 0; i < n; ++i) {{\n        printf(\"%.17g\\n\", x[i]);\n    }}\n}}\n\n\
         int main(void)\n{{\n    static const double w[{nw}] = {{{ws}}};\n    static const double dt[3] = {{{dts}}};\n    \
         static double re[{nw} * {ny} * {nu}], im[{nw} * {ny} * {nu}];\n    double re1[{ny}][{nu}], im1[{ny}][{nu}];\n    \
         {name}_params_t p;\n    {name}_ss_t ss;\n    int k;\n",
        nw = w.len(),
        ws = w.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", "),
        dts = dts.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", "),
    );
    for pt in &points {
        let _ = writeln!(main, "    {name}_params_nominal(&p);");
        for (q, v) in model.parameters.iter().zip(pt) {
            let _ = writeln!(main, "    p.{} = {v:e};", q.name());
        }
        let _ = writeln!(
            main,
            "    printf(\"%d\\n\", {name}_eval(&p, &ss));\n    \
             print(&ss.a[0][0], {na});\n    print(&ss.b[0][0], {nb});\n    print(&ss.c[0][0], {nc});\n    print(&ss.d[0][0], {nd});\n    \
             printf(\"%d\\n\", {name}_freqresp_many(&p, w, {nw}, re, im));\n    print(re, {nf});\n    print(im, {nf});\n    \
             printf(\"%d\\n\", {name}_freqresp(&p, w[3], re1, im1));\n    print(&re1[0][0], {ng});\n    print(&im1[0][0], {ng});\n    \
             for (k = 0; k < 3; ++k) {{\n        printf(\"%d\\n\", {name}_discretize(&p, dt[k], &ss));\n        print(&ss.a[0][0], {na});\n        print(&ss.b[0][0], {nb});\n    }}",
            na = ax * ax,
            nb = ax * nu,
            nc = ny * ax,
            nd = ny * nu,
            nw = w.len(),
            nf = w.len() * ny * nu,
            ng = ny * nu,
        );
    }
    main.push_str("    return 0;\n}\n");
    std::fs::write(dir.join("main.c"), main).unwrap();
    gcc(&dir, &["-o", "main", "main.c", &format!("{name}.c"), "-lm"]);
    let out = Command::new(dir.join("main")).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut numbers = text.lines().map(|l| l.trim().parse::<f64>().unwrap());
    let mut next = |r: usize, c: usize| -> DMatrix<f64> {
        DMatrix::from_row_iterator(r, c, (0..r * c).map(|_| numbers.next().unwrap()))
    };
    let state = |m: DMatrix<f64>, r: usize, c: usize| m.view((0, 0), (r, c)).clone_owned();
    for pt in &points {
        let pairs: Vec<(&str, f64)> = model
            .parameters
            .iter()
            .zip(pt)
            .filter(|(q, _)| model.occurrences(q.name()) > 0)
            .map(|(q, &v)| (q.name(), v))
            .collect();
        let sys = lft.eval(&pairs).unwrap();
        assert_eq!(next(1, 1)[0], 0.0, "status");
        let a = state(next(ax, ax), nx, nx);
        let b = state(next(ax, nu), nx, nu);
        let c = state(next(ny, ax), ny, nx);
        let d = next(ny, nu);
        let errs = [
            rel(&a, sys.a()),
            rel(&b, sys.b()),
            rel(&c, sys.c()),
            rel(&d, sys.d()),
        ];
        assert!(errs.iter().all(|&e| e <= 1e-12), "{name} {pt:?}: {errs:?}");
        let reference = sys.freqresp(&w).unwrap();
        assert_eq!(next(1, 1)[0], 0.0, "status");
        let re = next(w.len() * ny, nu);
        let im = next(w.len() * ny, nu);
        for (k, g) in reference.response.iter().enumerate() {
            let gr = re.view((k * ny, 0), (ny, nu)).clone_owned();
            let gi = im.view((k * ny, 0), (ny, nu)).clone_owned();
            let diff = ((&gr - g.map(|z| z.re)).norm_squared()
                + (&gi - g.map(|z| z.im)).norm_squared())
            .sqrt();
            let norm = g.map(|z| z.norm_sqr()).sum().sqrt();
            assert!(
                diff <= common::response_tolerance(name) * norm,
                "{name} {pt:?} w = {}: {}",
                w[k],
                diff / norm
            );
        }
        assert_eq!(next(1, 1)[0], 0.0, "status");
        let (gr, gi) = (next(ny, nu), next(ny, nu));
        assert_eq!(gr, re.view((3 * ny, 0), (ny, nu)).clone_owned());
        assert_eq!(gi, im.view((3 * ny, 0), (ny, nu)).clone_owned());
        for dt in dts {
            assert_eq!(next(1, 1)[0], 0.0, "status");
            let ad = state(next(ax, ax), nx, nx);
            let bd = state(next(ax, nu), nx, nu);
            let mut aug = DMatrix::zeros(nx + nu, nx + nu);
            aug.view_mut((0, 0), (nx, nx)).copy_from(&(sys.a() * dt));
            aug.view_mut((0, nx), (nx, nu)).copy_from(&(sys.b() * dt));
            let e = aug.exp();
            let errs = [
                rel(&ad, &e.view((0, 0), (nx, nx)).clone_owned()),
                rel(&bd, &e.view((0, nx), (nx, nu)).clone_owned()),
            ];
            assert!(
                errs.iter().all(|&x| x <= 1e-10),
                "{name} dt = {dt}: {errs:?}"
            );
        }
    }
    assert!(numbers.next().is_none(), "all output read");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn generated_c_builds_and_agrees_with_the_runtime() {
    if !gcc_available() {
        eprintln!("gcc not found: the C build-and-compare test is skipped");
        return;
    }
    for name in [
        "sc_two_arrays",
        "sc_ten_mode_arrays",
        "wheel_platform",
        "chaser_arm",
        "four_bar",
        "four_bar_free",
    ] {
        check(name);
    }
}
