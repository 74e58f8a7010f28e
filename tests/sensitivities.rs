//! Sensitivities of `A, B, C, D` with respect to the parameters (issue 13,
//! section 3): the runtime derivative of the LFT
//! (`Model::eval_with_sensitivities`) against central differences of
//! `Lft::eval` (1e-6 relative on the stacked `[dA dB; dC dD]` of each
//! parameter) on every bundled model with parameters and on random dense
//! spacecraft (`sdt-bench`'s `dense_spacecraft`, included by path); the
//! checked-in generated Rust (`eval_with_sensitivities`, `_into`) and the
//! generated C (`NAME_eval_sens`, built with gcc) against the runtime
//! derivative to 1e-10 relative (Frobenius norm per matrix), the model
//! itself to the generated `eval` exactly, and the status codes (out of
//! range, null pointers) as `eval`'s.
//!
//! Central differences: the five-point stencil
//! `(8 (F(p + h) - F(p - h)) - (F(p + 2h) - F(p - 2h))) / (12 h)` with
//! `h = 3e-5 (hi - lo)` for every parameter (physical units; radians for
//! angles: 1.9e-4 rad on `[-pi, pi]`), at points at least `2 h` inside the
//! range; its truncation error `h^4 |F^(5)| / 30` and the round-off
//! `eps |F| / h` are both far below 1e-6 of `|F'|` on these models (the
//! three-point difference with `h = 1e-5 (hi - lo)` is off by 2e-6 on
//! `four_bar`, whose linkage turns quickly with the angle).

#[path = "common/bundled.rs"]
mod bundled;
mod common;
#[path = "../sdt-bench/src/dense_spacecraft.rs"]
#[allow(dead_code)]
mod dense_spacecraft;

use std::fmt::Write;
use std::path::PathBuf;

use common::cc::{gcc_available, run_harness};
use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdt::assembly::{self, Model};
use sdt::generated::{FixedStateSpace, GeneratedModel, Status};
use sdt::StateSpace;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bundled_models() -> Vec<Model> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("examples/models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| assembly::load(f).unwrap())
        .filter(|m| !m.lft.blocks().is_empty())
        .collect()
}

fn stacked(s: &StateSpace) -> DMatrix<f64> {
    let (nx, nu, ny) = (s.nx(), s.nu(), s.ny());
    let mut m = DMatrix::zeros(nx + ny, nx + nu);
    m.view_mut((0, 0), (nx, nx)).copy_from(s.a());
    m.view_mut((0, nx), (nx, nu)).copy_from(s.b());
    m.view_mut((nx, 0), (ny, nx)).copy_from(s.c());
    m.view_mut((nx, nx), (ny, nu)).copy_from(s.d());
    m
}

/// `|a - b| / |b|` (Frobenius), 0 when both are zero.
fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let diff = (a - b).norm();
    if diff == 0.0 {
        0.0
    } else {
        diff / b.norm().max(f64::MIN_POSITIVE)
    }
}

/// Points of the parameter space: the nominal (moved inside by `2 h` if at
/// a bound) and `n` random ones at least `2 h` inside the range.
fn points(model: &Model, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    let inside = |p: &sdt::lft::Parameter, x: f64| {
        let h = 6e-5 * (p.hi() - p.lo());
        x.clamp(p.lo() + h, p.hi() - h)
    };
    let mut out = vec![model
        .parameters
        .iter()
        .map(|p| inside(p, p.nominal()))
        .collect::<Vec<_>>()];
    for _ in 0..n {
        out.push(
            model
                .parameters
                .iter()
                .map(|p| inside(p, rng.gen_range(p.lo()..=p.hi())))
                .collect(),
        );
    }
    out
}

fn pairs<'a>(model: &'a Model, pt: &[f64]) -> Vec<(&'a str, f64)> {
    model
        .parameters
        .iter()
        .zip(pt)
        .map(|(p, &v)| (p.name(), v))
        .collect()
}

/// The runtime derivative of every parameter against central differences
/// of the evaluation (1e-6 relative); the model is the evaluation at the
/// point. Returns the worst error.
fn check_central_differences(model: &Model, pt: &[f64]) -> f64 {
    let values = pairs(model, pt);
    let (sys, ds) = model.eval_with_sensitivities(&values).unwrap();
    assert_eq!(ds.len(), model.parameters.len());
    let base = model.substitute(&values).unwrap().nominal().unwrap();
    assert!(rel(&stacked(&sys), &stacked(&base)) < 1e-12);
    let mut worst = 0.0f64;
    for (q, p) in model.parameters.iter().enumerate() {
        let exact = stacked(&ds[q]);
        if model.occurrences(p.name()) == 0 {
            assert_eq!(exact.norm(), 0.0, "{} {}", model.name, p.name());
            continue;
        }
        let h = 3e-5 * (p.hi() - p.lo());
        let at = |x: f64| {
            let mut v = values.clone();
            v[q].1 += x;
            stacked(&model.substitute(&v).unwrap().nominal().unwrap())
        };
        // The five-point central difference (truncation error h^4 |F^(5)| / 30).
        let fd = (8.0 * (at(h) - at(-h)) - (at(2.0 * h) - at(-2.0 * h))) / (12.0 * h);
        let err = rel(&fd, &exact);
        assert!(
            err < 1e-6,
            "{} d/d{} at {pt:?}: {err:e} (|dF| = {:e})",
            model.name,
            p.name(),
            exact.norm()
        );
        worst = worst.max(err);
    }
    worst
}

#[test]
fn runtime_sensitivities_match_central_differences_on_the_bundled_models() {
    let models = bundled_models();
    assert!(models.len() >= 6);
    for model in &models {
        let mut worst = 0.0f64;
        for pt in points(model, 2, 5) {
            worst = worst.max(check_central_differences(model, &pt));
        }
        eprintln!("{}: worst central-difference error {worst:.1e}", model.name);
    }
}

#[test]
fn runtime_sensitivities_match_central_differences_on_dense_spacecraft() {
    for seed in [1, 2] {
        let text = dense_spacecraft::toml(seed);
        let model = common::build_model(&text, &dense_spacecraft::name(seed)).unwrap();
        assert_eq!(model.lft.nx(), 44);
        let mut worst = 0.0f64;
        for pt in points(&model, 2, seed) {
            worst = worst.max(check_central_differences(&model, &pt));
        }
        eprintln!("{}: worst central-difference error {worst:.1e}", model.name);
    }
}

/// Ill-posed and out-of-range points give the errors of `eval`; unknown
/// names that of `substitute`.
#[test]
fn runtime_sensitivity_errors_are_those_of_eval() {
    let models = bundled_models();
    let model = models.iter().find(|m| m.name == "sc_two_arrays").unwrap();
    let p = &model.parameters[0];
    let out = [(p.name(), p.hi() + 1.0)];
    assert_eq!(
        model.eval_with_sensitivities(&out).unwrap_err().to_string(),
        model.substitute(&out).unwrap_err().to_string()
    );
    let unknown = [("no_such_parameter", 1.0)];
    assert_eq!(
        model
            .eval_with_sensitivities(&unknown)
            .unwrap_err()
            .to_string(),
        model.substitute(&unknown).unwrap_err().to_string()
    );
}

fn fixed_stacked<const NX: usize, const NU: usize, const NY: usize>(
    s: &FixedStateSpace<NX, NU, NY>,
) -> [DMatrix<f64>; 4] {
    [
        DMatrix::from_row_slice(NX, NX, s.a.as_flattened()),
        DMatrix::from_row_slice(NX, NU, s.b.as_flattened()),
        DMatrix::from_row_slice(NY, NX, s.c.as_flattened()),
        DMatrix::from_row_slice(NY, NU, s.d.as_flattened()),
    ]
}

fn parts(s: &StateSpace) -> [DMatrix<f64>; 4] {
    [s.a().clone(), s.b().clone(), s.c().clone(), s.d().clone()]
}

/// Each of `got`'s four matrices against `want`'s, 1e-10 relative (an exact
/// zero where the runtime's is zero). A matrix of the runtime's that is
/// rounding noise of the others (its norm below 1e-12 of the derivative's,
/// e.g. 1e-25 beside a `dA` of 4e3 where the exact derivative is zero: the
/// runtime's dense solve fills structural zeros with rounding, the
/// generated steps keep them) is compared relative to that floor instead.
fn check_parts(got: &[DMatrix<f64>; 4], want: &[DMatrix<f64>; 4], what: &str) -> f64 {
    let mut worst = 0.0f64;
    let total = want.iter().map(|w| w.norm_squared()).sum::<f64>().sqrt();
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let diff = (g - w).norm();
        let e = if diff == 0.0 {
            0.0
        } else {
            diff / w.norm().max(1e-12 * total).max(f64::MIN_POSITIVE)
        };
        assert!(
            e <= 1e-10,
            "{what}, matrix {}: {e:e}",
            ["A", "B", "C", "D"][k]
        );
        worst = worst.max(e);
    }
    worst
}

macro_rules! check_generated_rust {
    ($module:ident, $ty:ident, $model:expr) => {{
        use bundled::$module::{$ty, Params, NP};
        let model: &Model = $model;
        let mut worst = 0.0f64;
        for pt in points(model, 3, 9) {
            let p = Params::from_slice(&pt);
            let (out, dout, status) = $ty::eval_with_sensitivities(&p);
            assert_eq!(status, Status::OK, "{}", model.name);
            let (plain, status) = $ty::eval(&p);
            assert_eq!((out, status), (plain, Status::OK));
            let mut out2 = FixedStateSpace::zeroed();
            let mut dout2 = [FixedStateSpace::zeroed(); NP];
            let status = $ty::eval_with_sensitivities_into(&p, &mut out2, &mut dout2);
            assert_eq!((out2, dout2, status), (out, dout, Status::OK));
            let (_, ds) = model.eval_with_sensitivities(&pairs(model, &pt)).unwrap();
            for (q, d) in ds.iter().enumerate() {
                worst = worst.max(check_parts(
                    &fixed_stacked(&dout[q]),
                    &parts(d),
                    &format!("{} d/d{} at {pt:?}", model.name, model.parameters[q].name()),
                ));
            }
        }
        // Out of range: evaluated, flagged as eval flags it.
        let mut p = Params::nominal();
        let mut v = p.to_array();
        v[0] = model.parameters[0].hi() + 1.0;
        p = Params::from_slice(&v);
        let (_, _, status) = $ty::eval_with_sensitivities(&p);
        assert_eq!(status, $ty::eval(&p).1);
        assert!(status.contains(Status::OUT_OF_RANGE));
        eprintln!("{}: generated Rust, worst error {worst:.1e}", model.name);
    }};
}

#[test]
fn generated_rust_sensitivities_agree_with_the_runtime() {
    let models = bundled_models();
    let get = |name: &str| models.iter().find(|m| m.name == name).unwrap();
    check_generated_rust!(
        sc_ten_mode_arrays,
        ScTenModeArrays,
        get("sc_ten_mode_arrays")
    );
    check_generated_rust!(sc_two_arrays, ScTwoArrays, get("sc_two_arrays"));
    check_generated_rust!(four_bar, FourBar, get("four_bar"));
    check_generated_rust!(four_bar_flexible, FourBarFlexible, get("four_bar_flexible"));
    check_generated_rust!(four_bar_free, FourBarFree, get("four_bar_free"));
    check_generated_rust!(chaser_arm, ChaserArm, get("chaser_arm"));
    check_generated_rust!(
        two_link_flexible_arm,
        TwoLinkFlexibleArm,
        get("two_link_flexible_arm")
    );
    check_generated_rust!(wheel_platform, WheelPlatform, get("wheel_platform"));
}

/// Occurrences solved one by one, then a group that depends on them: the
/// transposed solve runs eval's steps in reverse order (a test of its own:
/// the unoptimised frames of the models above fill a test thread's stack).
#[test]
fn generated_rust_sensitivities_of_single_and_grouped_occurrences() {
    let models = bundled_models();
    let get = |name: &str| models.iter().find(|m| m.name == name).unwrap();
    check_generated_rust!(sc_nastran_rod, ScNastranRod, get("sc_nastran_rod"));
}

/// Builds `NAME.h` / `NAME.c` (`header`, `source`) with a harness printing
/// `NAME_eval`, `NAME_eval_sens` at `pts`, the status of an out-of-range
/// point and of null pointers, and checks them against the runtime.
/// With `warnings_checked`, `NAME.c` is first built on its own with the
/// contract's flags at -O0 and -O2 (tests/codegen_c.rs does it for the
/// checked-in files).
fn check_generated_c(
    model: &Model,
    header: &str,
    source: &str,
    pts: &[Vec<f64>],
    warnings_checked: bool,
) -> f64 {
    let name = model.name.as_str();
    let (nx, nu, ny, np) = (
        model.lft.nx(),
        model.lft.nu(),
        model.lft.ny(),
        model.parameters.len(),
    );
    let dir = std::env::temp_dir().join(format!("sdt-sens-c-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{name}.h")), header).unwrap();
    std::fs::write(dir.join(format!("{name}.c")), source).unwrap();
    if warnings_checked {
        common::cc::build_everywhere(&dir, name);
    }
    let ax = nx.max(1);
    let mut main = format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\n\
         static void print(const double *x, int n)\n{{\n    int i;\n    for (i = 0; i < n; ++i) {{\n        printf(\"%.17g\\n\", x[i]);\n    }}\n}}\n\n\
         static void print_ss(const {name}_ss_t *s)\n{{\n    print(&s->a[0][0], {na});\n    print(&s->b[0][0], {nb});\n    print(&s->c[0][0], {nc});\n    print(&s->d[0][0], {nd});\n}}\n\n\
         int main(void)\n{{\n    {name}_params_t p;\n    {name}_ss_t ss, out;\n    static {name}_ss_t dout[{name}_NP];\n    int q;\n",
        na = ax * ax,
        nb = ax * nu,
        nc = ny * ax,
        nd = ny * nu,
    );
    for pt in pts {
        let _ = writeln!(main, "    {name}_params_nominal(&p);");
        for (q, v) in model.parameters.iter().zip(pt) {
            let _ = writeln!(main, "    p.{} = {v:e};", q.name());
        }
        let _ = writeln!(
            main,
            "    printf(\"%d\\n\", {name}_eval(&p, &ss));\n    print_ss(&ss);\n    \
             printf(\"%d\\n\", {name}_eval_sens(&p, &out, dout));\n    print_ss(&out);\n    \
             for (q = 0; q < {np}; ++q) {{\n        print_ss(&dout[q]);\n    }}"
        );
    }
    let first = &model.parameters[0];
    let _ = writeln!(
        main,
        "    {name}_params_nominal(&p);\n    p.{} = {:e};\n    \
         printf(\"%d\\n%d\\n\", {name}_eval(&p, &ss), {name}_eval_sens(&p, &out, dout));\n    \
         printf(\"%d\\n\", {name}_eval_sens(NULL, &out, dout));\n    \
         printf(\"%d\\n\", {name}_eval_sens(&p, NULL, dout));\n    \
         printf(\"%d\\n\", {name}_eval_sens(&p, &out, NULL));\n    return 0;\n}}",
        first.name(),
        first.hi() + 1.0
    );
    let mut numbers = run_harness(&dir, name, &main).into_iter();
    let mut next = |r: usize, c: usize| -> DMatrix<f64> {
        DMatrix::from_row_iterator(r, c, (0..r * c).map(|_| numbers.next().unwrap()))
    };
    let read_ss = |next: &mut dyn FnMut(usize, usize) -> DMatrix<f64>| {
        let state = |m: DMatrix<f64>, r: usize, c: usize| m.view((0, 0), (r, c)).clone_owned();
        [
            state(next(ax, ax), nx, nx),
            state(next(ax, nu), nx, nu),
            state(next(ny, ax), ny, nx),
            next(ny, nu),
        ]
    };
    let mut worst = 0.0f64;
    for pt in pts {
        let (_, ds) = model.eval_with_sensitivities(&pairs(model, pt)).unwrap();
        let eval_status = next(1, 1)[0];
        let plain = read_ss(&mut next);
        let status = next(1, 1)[0];
        assert_eq!((eval_status, status), (0.0, 0.0), "{name} {pt:?}");
        let out = read_ss(&mut next);
        assert_eq!(out, plain, "{name}: the model of eval_sens is eval's");
        for (q, d) in ds.iter().enumerate() {
            let got = read_ss(&mut next);
            worst = worst.max(check_parts(
                &got,
                &parts(d),
                &format!("{name} (C) d/d{} at {pt:?}", model.parameters[q].name()),
            ));
        }
    }
    let (eval_status, sens_status) = (next(1, 1)[0], next(1, 1)[0]);
    assert_eq!(
        (eval_status, sens_status),
        (1.0, 1.0),
        "{name}: out of range"
    );
    for _ in 0..3 {
        assert_eq!(next(1, 1)[0], 8.0, "{name}: a null pointer");
    }
    assert!(numbers.next().is_none(), "all output read");
    let _ = std::fs::remove_dir_all(&dir);
    worst
}

#[test]
fn generated_c_sensitivities_agree_with_the_runtime() {
    if !gcc_available() {
        eprintln!("gcc not found: the C sensitivity test is skipped");
        return;
    }
    for model in bundled_models() {
        let name = &model.name;
        let read = |ext: &str| {
            std::fs::read_to_string(root().join(format!("generated/c/{name}.{ext}"))).unwrap()
        };
        let worst = check_generated_c(&model, &read("h"), &read("c"), &points(&model, 3, 7), false);
        eprintln!("{name}: generated C, worst error {worst:.1e}");
    }
    // A dense spacecraft, generated here.
    let text = dense_spacecraft::toml(3);
    let model = common::build_model(&text, &dense_spacecraft::name(3)).unwrap();
    let (h, c) = sdt::codegen::c(&model).unwrap();
    let worst = check_generated_c(&model, &h, &c, &points(&model, 3, 3), true);
    eprintln!("{}: generated C, worst error {worst:.1e}", model.name);
}

/// A model without parameters: the model, and no derivative.
#[test]
fn a_model_without_parameters_has_no_sensitivities() {
    let sys = StateSpace::new(
        DMatrix::from_element(1, 1, -1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 2.0),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    let model = Model::from_state_space("constant", sys.clone());
    let (got, ds) = model.eval_with_sensitivities(&[]).unwrap();
    assert_eq!((got.a(), ds.len()), (sys.a(), 0));
    let (h, c) = sdt::codegen::c(&model).unwrap();
    assert!(h.contains("int  constant_eval_sens(const constant_params_t *p, constant_ss_t *out, constant_ss_t *dout);"));
    assert!(c.contains("int constant_eval_sens("));
    let rust = sdt::codegen::rust(&model).unwrap();
    assert!(rust.contains("pub fn eval_with_sensitivities_into("));
}
