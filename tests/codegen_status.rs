//! The status of the generated code (CODEGEN.md, Status): bit flags
//! combined by OR. The loop solve's condition estimate against the exact
//! 1-norm condition number; the guide's four-bar (TUTORIALS.md, tutorial
//! 11: theta in [0, pi], singular at 0 and pi) in Rust and C at points 100
//! times away from the threshold on either side; bad arguments; and, for
//! every bundled model, finite results or a nonzero status at odd inputs.

#[path = "common/bundled.rs"]
mod bundled;
mod common;

use bundled::{
    chaser_arm, four_bar, four_bar_flexible, four_bar_free, sc_ten_mode_arrays, sc_two_arrays,
    two_link_flexible_arm, wheel_platform,
};

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use common::cc::{build_everywhere, gcc_available, run_harness};
use common::rng;
use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt::generated::{
    lu_factor, lu_solve_cond, lu_solve_transposed, Model, StateSpace, Status, CONDITION_LIMIT,
};

use four_bar::{FourBar, Params as FourBarParams};

/// The guide's four-bar (the bundled `four_bar.toml`: TUTORIALS.md,
/// tutorial 11) assembled at run time.
fn four_bar_model() -> sdt::assembly::Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/models/four_bar.toml");
    sdt::assembly::load(&path).unwrap()
}

/// `I - D22 Delta` of `model` at physical values `values` (every block).
fn loop_matrix(model: &sdt::assembly::Model, values: &[(&str, f64)]) -> DMatrix<f64> {
    let lft = &model.lft;
    let (nx, nu, ny, nw) = (lft.nx(), lft.nu(), lft.ny(), lft.delta_size());
    let deltas = lft.normalised(values).unwrap();
    let mut expanded = Vec::new();
    for (b, &d) in lft.blocks().iter().zip(&deltas) {
        expanded.extend(std::iter::repeat_n(d, b.occurrences));
    }
    let m = lft.m();
    DMatrix::from_fn(nw, nw, |i, j| {
        f64::from(u8::from(i == j)) - m[(nx + ny + i, nx + nu + j)] * expanded[j]
    })
}

/// The exact 1-norm condition number `|M|_1 |M^-1|_1`.
fn cond1(m: &DMatrix<f64>) -> f64 {
    match m.clone().try_inverse() {
        Some(inv) => sdt::linalg::norm1(m) * sdt::linalg::norm1(&inv),
        None => f64::INFINITY,
    }
}

fn array<const S: usize>(m: &DMatrix<f64>) -> [[f64; S]; S] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

/// The runtime's estimate of the 1-norm condition number of `m` and its
/// status; checks the solve of `m x = b` on the way (against nalgebra's,
/// to `10 cond eps` relative).
fn estimate<const S: usize>(m: &DMatrix<f64>) -> (f64, Status) {
    let mut r = rng(S as u64);
    let b = common::uniform(&mut r, S, 1);
    let mut a = array::<S>(m);
    let mut x: [[f64; 1]; S] = core::array::from_fn(|i| [b[(i, 0)]]);
    let (cond, status) = lu_solve_cond(&mut a, &mut x);
    if let Some(reference) = m.clone().lu().solve(&b) {
        let got = DMatrix::from_fn(S, 1, |i, _| x[i][0]);
        let e = common::rel_err(&got, &reference);
        assert!(e <= 10.0 * cond1(m) * f64::EPSILON, "solve: {e:e}");
    }
    (cond, status)
}

/// Hilbert matrix of order `n` (1-norm condition 1.4e10 at 8, 1.2e15 at 11).
fn hilbert(n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| 1.0 / (i + j + 1) as f64)
}

/// Checks the estimate of `m` (order `S`): a lower bound, within a factor
/// 10 of the exact condition number (Hager's estimate is exact for most
/// matrices and rarely below a third of it: for 2000 random 5 x 5 ones, 83 %
/// exact, the smallest ratio 0.37), and the singular bit exactly when the
/// exact condition exceeds the limit (`m` must lie 100 times away from it).
/// Returns the ratio estimate / exact.
fn check_estimate<const S: usize>(m: &DMatrix<f64>, what: &str) -> f64 {
    let exact = cond1(m);
    assert!(
        !(CONDITION_LIMIT / 100.0..=CONDITION_LIMIT * 100.0).contains(&exact),
        "{what}: cond {exact:e} too near the limit for this test"
    );
    let (est, status) = estimate::<S>(m);
    assert!(
        est <= exact * (1.0 + 1e-6) && est >= exact / 10.0,
        "{what}: estimate {est:e}, exact {exact:e}"
    );
    let expected = if exact > CONDITION_LIMIT {
        Status::SINGULAR
    } else {
        Status::OK
    };
    assert_eq!(status, expected, "{what}: cond {exact:e}");
    est / exact
}

#[test]
fn the_condition_limit_is_the_runtime_refusal_threshold() {
    assert_eq!(CONDITION_LIMIT, sdt::linalg::CONDITION_LIMIT);
}

#[test]
fn condition_estimate_against_the_exact_condition_number() {
    let mut worst = 1.0f64;
    // Random matrices, well conditioned.
    let mut r = rng(3);
    for _ in 0..20 {
        worst = worst.min(check_estimate::<2>(
            &common::uniform(&mut r, 2, 2),
            "random 2",
        ));
        worst = worst.min(check_estimate::<5>(
            &common::uniform(&mut r, 5, 5),
            "random 5",
        ));
        worst = worst.min(check_estimate::<12>(
            &common::uniform(&mut r, 12, 12),
            "random 12",
        ));
    }
    // Graded and ill-conditioned: Hilbert matrices on both sides of 1e12.
    worst = worst.min(check_estimate::<6>(&hilbert(6), "hilbert 6"));
    worst = worst.min(check_estimate::<7>(&hilbert(7), "hilbert 7"));
    worst = worst.min(check_estimate::<11>(&hilbert(11), "hilbert 11"));
    worst = worst.min(check_estimate::<12>(&hilbert(12), "hilbert 12"));
    // Nearly rank one: cond about 1e16.
    let mut near = DMatrix::from_fn(4, 4, |i, j| ((i + 1) * (j + 1)) as f64);
    near[(3, 3)] += 1e-14;
    near[(0, 0)] += 1.0;
    worst = worst.min(check_estimate::<4>(&near, "nearly rank one"));
    eprintln!("smallest estimate / exact condition number: {worst}");
    assert!(worst > 0.1);
    // A zero pivot: singular, infinite estimate.
    let mut zero = [[1.0, 2.0], [2.0, 4.0]];
    let mut b = [[1.0], [1.0]];
    let (cond, status) = lu_solve_cond(&mut zero, &mut b);
    assert_eq!((cond, status), (f64::INFINITY, Status::SINGULAR));
    // Entries that are not finite: not shown well conditioned.
    let mut nan = [[1.0, f64::NAN], [0.5, 4.0]];
    assert_eq!(lu_solve_cond(&mut nan, &mut b).1, Status::SINGULAR);
}

#[test]
fn transposed_solve_with_the_factors() {
    let mut r = rng(5);
    let m = common::uniform(&mut r, 7, 7);
    let b = common::uniform(&mut r, 7, 1);
    let mut a = array::<7>(&m);
    let mut piv = [0usize; 7];
    assert_eq!(lu_factor(&mut a, &mut piv), Status::OK);
    let mut x: [f64; 7] = core::array::from_fn(|i| b[(i, 0)]);
    lu_solve_transposed(&a, &piv, &mut x);
    let residual = m.transpose() * DMatrix::from_column_slice(7, 1, &x) - &b;
    assert!(
        residual.norm() <= 1e-13 * b.norm() * cond1(&m),
        "{}",
        residual.norm()
    );
}

/// `thdd1..3`, the closure force along x and y (TUTORIALS.md, tutorial 11:
/// 4.389510 three times, `-(2/3) cot(theta)`, -0.111100; printed to six
/// digits).
fn check_guide_values(d: &[[f64; 1]; 9], theta: f64) {
    let expected = [
        4.389510,
        4.389510,
        4.389510,
        -2.0 / 3.0 / theta.tan(),
        -0.111100,
    ];
    for (k, e) in expected.iter().enumerate() {
        assert!(
            (d[k][0] - e).abs() <= 5e-7 * e.abs().max(1.0),
            "theta {theta}: output {k}: {} against {e}",
            d[k][0]
        );
    }
}

/// The points of the guide's four-bar: well conditioned (exact condition
/// below 1e10; the first one near the singular theta = 0) and singular
/// (above 1e14: theta = 0 and pi).
const WELL: [f64; 5] = [2e-9, 1e-6, 1.0, FRAC_PI_2, 3.0];
const SINGULAR_POINTS: [f64; 2] = [0.0, PI];

#[test]
fn guide_four_bar_is_singular_at_the_ends_of_its_range() {
    let model = four_bar_model();
    for theta in WELL {
        let cond = cond1(&loop_matrix(&model, &[("theta", theta)]));
        assert!(cond < 1e10, "theta {theta}: cond {cond:e}");
        let p = FourBarParams { theta };
        let (ss, status) = FourBar::eval(&p);
        assert_eq!(status, Status::OK, "theta {theta}: cond {cond:e}");
        // CODEGEN.md's agreement: max(1e-12, 10 cond eps) relative.
        let sys = model.lft.eval(&[("theta", theta)]).unwrap();
        let d = DMatrix::from_fn(9, 1, |i, _| ss.d[i][0]);
        let e = common::rel_err(&d, sys.d());
        let tol = 1e-12f64.max(10.0 * cond * f64::EPSILON);
        assert!(e <= tol, "theta {theta}: {e:e} (tolerance {tol:e})");
        if cond < 100.0 {
            check_guide_values(&ss.d, theta);
        }
        let (g, status) = FourBar::freq_response(&p, 2.0);
        assert_eq!((g[3][0].re, status), (ss.d[3][0], Status::OK));
    }
    for theta in SINGULAR_POINTS {
        let cond = cond1(&loop_matrix(&model, &[("theta", theta)]));
        assert!(cond > 1e14, "theta {theta}: cond {cond:e}");
        // The runtime refuses the point; the generated code says why.
        assert!(model.lft.eval(&[("theta", theta)]).is_err());
        let p = FourBarParams { theta };
        let (ss, status) = FourBar::eval(&p);
        assert_eq!(status, Status::SINGULAR, "theta {theta}");
        // The force it computed is meaningless (1e14 at theta = 0).
        assert!(ss.d[3][0].abs() > 1e12, "{}", ss.d[3][0]);
        assert_eq!(FourBar::freq_response(&p, 2.0).1, Status::SINGULAR);
        assert_eq!(FourBar::discretize(&p, 0.1).1, Status::SINGULAR);
    }
    // Outside the range, and singular there too.
    let (_, status) = FourBar::eval(&FourBarParams { theta: -PI });
    assert_eq!(status, Status::OUT_OF_RANGE | Status::SINGULAR);
    let (_, status) = FourBar::eval(&FourBarParams { theta: -0.5 });
    assert_eq!(status, Status::OUT_OF_RANGE);
}

/// Frequencies (rad/s) of the sweep: ordinary, huge (the response
/// overflows from about 1e154 on), and not finite (bad arguments).
const FREQUENCIES: [f64; 9] = [
    0.0,
    1e-300,
    2.5,
    -7.0,
    1e150,
    1e160,
    1e308,
    f64::NAN,
    f64::INFINITY,
];
/// Steps (s) of the sweep: ordinary, extreme, and bad arguments.
const STEPS: [f64; 8] = [1e-300, 1e-3, 1e3, 1e300, 0.0, -1.0, f64::NAN, f64::INFINITY];

/// Odd values of a parameter: its nominal, its ends, outside, huge, not finite.
fn odd_values(lo: f64, hi: f64, nominal: f64) -> Vec<f64> {
    let span = (hi - lo).max(1.0);
    vec![
        nominal,
        lo,
        hi,
        hi + 0.5 * span,
        lo - 1e6 * span,
        1e300,
        -1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ]
}

/// The parameter points of the sweep, in declaration order: the nominal,
/// then each parameter at each of its odd values, the others nominal.
fn points(params: &[sdt::generated::ParamInfo]) -> Vec<Vec<f64>> {
    let nominal: Vec<f64> = params.iter().map(|q| q.nominal).collect();
    let mut out = vec![nominal.clone()];
    for (k, q) in params.iter().enumerate() {
        for v in odd_values(q.lo, q.hi, q.nominal) {
            let mut p = nominal.clone();
            p[k] = v;
            out.push(p);
        }
    }
    out
}

/// Frequencies for `freq_response_many`: 20 (the block-diagonal form) of
/// which the huge ones above.
fn many_frequencies() -> Vec<f64> {
    let mut w = common::log_frequencies(1e-2, 1e2, 17);
    w.extend([1e150, 1e160, 1e308]);
    w
}

fn finite_ss<const NX: usize, const NU: usize, const NY: usize>(
    ss: &StateSpace<NX, NU, NY>,
) -> bool {
    ss.finite().is_ok()
}

fn finite_response<const NU: usize, const NY: usize>(g: &[[Complex64; NU]; NY]) -> bool {
    g.iter()
        .flatten()
        .all(|z| z.re.is_finite() && z.im.is_finite())
}

/// One call of the sweep: its status and whether its results are finite.
type Call = (Status, bool);

/// Every entry point of `M` at every point, frequency and step of the
/// sweep, in the order of [`c_sweep`]'s harness. Checks on the way that
/// each gives finite results or a nonzero status, that the out-of-range
/// bit is set exactly outside the ranges (or for a NaN), and that a bad
/// argument leaves the output as it was.
fn rust_sweep<const NX: usize, const NU: usize, const NY: usize, M: Model<NX, NU, NY>>() -> Vec<Call>
{
    let mut calls = Vec::new();
    let wm = many_frequencies();
    for values in points(M::PARAMS) {
        let p = M::params_from_slice(&values);
        let outside = M::PARAMS
            .iter()
            .zip(&values)
            .any(|(q, &v)| !(v >= q.lo && v <= q.hi));
        let what = format!("{} at {values:?}", M::NAME);
        let (ss, status) = M::eval(&p);
        assert_eq!(
            status.contains(Status::OUT_OF_RANGE),
            outside,
            "{what}: {status}"
        );
        assert_eq!(
            M::status(&p).contains(Status::OUT_OF_RANGE),
            outside,
            "{what}"
        );
        calls.push((status, finite_ss(&ss)));
        for w in FREQUENCIES {
            let (g, status) = M::freq_response(&p, w);
            if !w.is_finite() {
                assert_eq!(status, Status::BAD_ARGUMENT, "{what}, w = {w}");
                assert!(g.iter().flatten().all(|z| *z == Complex64::new(0.0, 0.0)));
            }
            calls.push((status, finite_response(&g)));
        }
        let mut many = vec![[[Complex64::new(0.0, 0.0); NU]; NY]; wm.len()];
        let status = M::freq_response_many(&p, &wm, &mut many);
        calls.push((status, many.iter().all(finite_response)));
        for dt in STEPS {
            let mut out = StateSpace::zeroed();
            out.d[0][0] = 42.0;
            let status = M::discretize_into(&p, dt, &mut out);
            if !(dt > 0.0 && dt.is_finite()) {
                assert_eq!(status, Status::BAD_ARGUMENT, "{what}, dt = {dt}");
                assert_eq!(out.d[0][0], 42.0, "nothing is computed");
            }
            calls.push((status, finite_ss(&out)));
        }
    }
    // Bad arguments of freq_response_many: a frequency that is not finite,
    // an output shorter than the frequencies; nothing is written.
    let p = M::nominal();
    let mut many = [[[Complex64::new(1.0, 0.0); NU]; NY]; 3];
    for (w, n) in [(vec![1.0, f64::NAN, 2.0], 3), (vec![1.0, 2.0, 3.0], 2)] {
        let status = M::freq_response_many(&p, &w, &mut many[..n]);
        assert_eq!(status, Status::BAD_ARGUMENT, "{}: {w:?} into {n}", M::NAME);
        assert!(many
            .iter()
            .flatten()
            .flatten()
            .all(|z| *z == Complex64::new(1.0, 0.0)));
    }
    for (k, &(status, finite)) in calls.iter().enumerate() {
        assert!(
            finite || !status.is_ok(),
            "{}: call {k} is not finite with status ok",
            M::NAME
        );
    }
    calls
}

#[test]
fn every_entry_point_gives_finite_results_or_a_nonzero_status() {
    let sweeps = [
        (
            "chaser_arm",
            rust_sweep::<0, 12, 12, chaser_arm::ChaserArm>(),
        ),
        ("four_bar", rust_sweep::<0, 1, 9, four_bar::FourBar>()),
        (
            "four_bar_flexible",
            rust_sweep::<60, 1, 9, four_bar_flexible::FourBarFlexible>(),
        ),
        (
            "four_bar_free",
            rust_sweep::<0, 7, 15, four_bar_free::FourBarFree>(),
        ),
        (
            "sc_ten_mode_arrays",
            rust_sweep::<44, 8, 6, sc_ten_mode_arrays::ScTenModeArrays>(),
        ),
        (
            "sc_two_arrays",
            rust_sweep::<16, 8, 6, sc_two_arrays::ScTwoArrays>(),
        ),
        (
            "two_link_flexible_arm",
            rust_sweep::<20, 8, 14, two_link_flexible_arm::TwoLinkFlexibleArm>(),
        ),
        (
            "wheel_platform",
            rust_sweep::<14, 6, 12, wheel_platform::WheelPlatform>(),
        ),
    ];
    for (name, calls) in &sweeps {
        let flagged = calls.iter().filter(|c| !c.0.is_ok()).count();
        eprintln!(
            "{name}: {} calls, {flagged} with a nonzero status",
            calls.len()
        );
    }
}

#[test]
fn non_finite_results_and_bad_arguments_are_flagged() {
    use sc_two_arrays::{Params, ScTwoArrays as Sc};
    let p = Params::nominal();
    // A step of 1e300 s: |A dt|_1 far above 1e12, and Bd overflows.
    assert_eq!(
        Sc::discretize(&p, 1e300).1,
        Status::SINGULAR | Status::NOT_FINITE
    );
    // 1e12 s: finite (the flexible modes have decayed) but ill-conditioned.
    let (zoh, status) = Sc::discretize(&p, 1e12);
    assert_eq!((status, zoh.finite()), (Status::SINGULAR, Status::OK));
    assert_eq!(Sc::discretize(&p, 1e6).1, Status::OK);
    for dt in [0.0, -1e-3, f64::NAN, f64::NEG_INFINITY] {
        assert_eq!(Sc::discretize(&p, dt).1, Status::BAD_ARGUMENT, "dt = {dt}");
    }
    // j w = 1e308 j: w^2 overflows in the pole test and the response.
    let (g, status) = Sc::freq_response(&p, 1e308);
    assert_eq!(status, Status::SINGULAR | Status::NOT_FINITE);
    assert!(g[0][0].re.is_nan());
    // At 1e160 the Hessenberg solve (one frequency) still gives D, the
    // block-diagonal closed forms (16 frequencies and more) overflow.
    let (g, status) = Sc::freq_response(&p, 1e160);
    assert_eq!(status, Status::OK);
    assert_eq!(g[0][0].re, Sc::eval(&p).0.d[0][0]);
    let mut many = [[[Complex64::new(0.0, 0.0); 8]; 6]; 20];
    assert_eq!(
        Sc::freq_response_many(&p, &[1e160; 20], &mut many),
        Status::NOT_FINITE
    );
    assert_eq!(Sc::freq_response(&p, f64::NAN).1, Status::BAD_ARGUMENT);
    // A parameter that is not a number: out of range, and the model is not finite.
    let nan = Params {
        m_hub: f64::NAN,
        ..p
    };
    let (_, status) = Sc::eval(&nan);
    assert!(
        status.contains(Status::OUT_OF_RANGE | Status::NOT_FINITE),
        "{status}"
    );
    // The flags print by name.
    assert_eq!(
        (Status::SINGULAR | Status::NOT_FINITE).to_string(),
        "singular | not finite"
    );
    assert_eq!(Status::OK.to_string(), "ok");
}

/// A C literal for `x` (`NAN`, `INFINITY` from `<math.h>`).
fn c_lit(x: f64) -> String {
    if x.is_nan() {
        "NAN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "INFINITY" } else { "-INFINITY" }.into()
    } else {
        format!("{x:e}")
    }
}

fn c_list(v: &[f64]) -> String {
    v.iter().map(|&x| c_lit(x)).collect::<Vec<_>>().join(", ")
}

/// A fresh directory for one C build.
fn c_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("sdt-codegen-status-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The sweep of [`rust_sweep`] through the generated C `h`, `c` of model
/// `name` (built with every compiler at -O0 and -O2, the harness at -O2),
/// then the C bad arguments (null pointers, `n < 0`, a frequency that is
/// not finite), which must each return 8. Returns the calls of the sweep.
fn c_sweep(
    name: &str,
    h: &str,
    c: &str,
    params: &[sdt::generated::ParamInfo],
    ny: usize,
    nu: usize,
) -> Vec<Call> {
    let dir = c_dir(name);
    std::fs::write(dir.join(format!("{name}.h")), h).unwrap();
    std::fs::write(dir.join(format!("{name}.c")), c).unwrap();
    build_everywhere(&dir, name);
    let wm = many_frequencies();
    let mut main = format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\n\
         static int all_finite(const double *x, size_t n)\n{{\n    size_t i;\n    for (i = 0; i < n; ++i) {{\n        if (!(x[i] - x[i] == 0.0)) {{\n            return 0;\n        }}\n    }}\n    return 1;\n}}\n\n\
         static void call(int status, int finite)\n{{\n    printf(\"%d\\n%d\\n\", status, finite);\n}}\n\n\
         #define FINITE(x) all_finite((const double *)(x), sizeof(x) / sizeof(double))\n\
         #define FINITE_SS(ss) (FINITE((ss).a) && FINITE((ss).b) && FINITE((ss).c) && FINITE((ss).d))\n\n\
         int main(void)\n{{\n    static const double w[{nf}] = {{{w}}};\n    static const double dt[{nd}] = {{{dt}}};\n    \
         static const double wm[{nm}] = {{{wms}}};\n    static const double w_bad[3] = {{1.0, NAN, 2.0}};\n    \
         static double re_m[{nm} * {ny} * {nu}], im_m[{nm} * {ny} * {nu}];\n    double re[{ny}][{nu}], im[{ny}][{nu}];\n    \
         {name}_params_t p;\n    {name}_ss_t ss;\n    int k;\n",
        nf = FREQUENCIES.len(),
        w = c_list(&FREQUENCIES),
        nd = STEPS.len(),
        dt = c_list(&STEPS),
        nm = wm.len(),
        wms = c_list(&wm),
    );
    for values in points(params) {
        let _ = writeln!(main, "    {name}_params_nominal(&p);");
        for (q, &v) in params.iter().zip(&values) {
            let _ = writeln!(main, "    p.{} = {};", q.name, c_lit(v));
        }
        let _ = writeln!(
            main,
            "    k = {name}_eval(&p, &ss);\n    call(k, FINITE_SS(ss));\n    \
             for (k = 0; k < {nf}; ++k) {{\n        int s = {name}_freqresp(&p, w[k], re, im);\n        call(s, FINITE(re) && FINITE(im));\n    }}\n    \
             k = {name}_freqresp_many(&p, wm, {nm}, re_m, im_m);\n    call(k, FINITE(re_m) && FINITE(im_m));\n    \
             for (k = 0; k < {nd}; ++k) {{\n        int s = {name}_discretize(&p, dt[k], &ss);\n        call(s, FINITE_SS(ss));\n    }}",
            nf = FREQUENCIES.len(),
            nm = wm.len(),
            nd = STEPS.len(),
        );
    }
    let _ = writeln!(
        main,
        "    {name}_params_nominal(&p);\n    \
         printf(\"%d\\n\", {name}_eval(NULL, &ss));\n    printf(\"%d\\n\", {name}_eval(&p, NULL));\n    \
         printf(\"%d\\n\", {name}_freqresp(NULL, 1.0, re, im));\n    printf(\"%d\\n\", {name}_freqresp(&p, 1.0, NULL, im));\n    \
         printf(\"%d\\n\", {name}_freqresp(&p, 1.0, re, NULL));\n    \
         printf(\"%d\\n\", {name}_freqresp_many(&p, wm, -1, re_m, im_m));\n    printf(\"%d\\n\", {name}_freqresp_many(&p, w_bad, 3, re_m, im_m));\n    \
         printf(\"%d\\n\", {name}_freqresp_many(NULL, wm, 2, re_m, im_m));\n    printf(\"%d\\n\", {name}_freqresp_many(&p, NULL, 2, re_m, im_m));\n    \
         printf(\"%d\\n\", {name}_freqresp_many(&p, wm, 2, NULL, im_m));\n    printf(\"%d\\n\", {name}_freqresp_many(&p, wm, 2, re_m, NULL));\n    \
         printf(\"%d\\n\", {name}_discretize(NULL, 0.1, &ss));\n    printf(\"%d\\n\", {name}_discretize(&p, 0.1, NULL));\n    \
         {name}_params_nominal(NULL);\n    return 0;\n}}"
    );
    let numbers = run_harness(&dir, name, &main);
    let _ = std::fs::remove_dir_all(&dir);
    let (sweep, bad) = numbers.split_at(numbers.len() - 13);
    assert!(
        bad.iter().all(|&s| s == 8.0),
        "{name}: bad arguments {bad:?}"
    );
    let calls: Vec<Call> = sweep
        .chunks(2)
        .map(|c| (Status::from_bits(c[0] as u32), c[1] == 1.0))
        .collect();
    for (k, &(status, finite)) in calls.iter().enumerate() {
        assert!(
            finite || !status.is_ok(),
            "{name} (C): call {k} is not finite with status 0"
        );
    }
    calls
}

/// The C and the Rust of one model give the same status at every call of
/// the sweep.
fn same_statuses(name: &str, c: &[Call], rust: &[Call]) {
    assert_eq!(c.len(), rust.len(), "{name}: calls");
    for (k, (a, b)) in c.iter().zip(rust).enumerate() {
        assert_eq!(a.0, b.0, "{name}: call {k}: C {} against Rust {}", a.0, b.0);
    }
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn generated_c_statuses_agree_with_the_rust() {
    if !gcc_available() {
        eprintln!("gcc not found: the C status test is skipped");
        return;
    }
    // A model with states, from generated/c.
    let read = |ext: &str| {
        std::fs::read_to_string(root().join(format!("generated/c/sc_two_arrays.{ext}"))).unwrap()
    };
    let c = c_sweep(
        "sc_two_arrays",
        &read("h"),
        &read("c"),
        &sc_two_arrays::PARAMS,
        6,
        8,
    );
    same_statuses(
        "sc_two_arrays",
        &c,
        &rust_sweep::<16, 8, 6, sc_two_arrays::ScTwoArrays>(),
    );
    // The guide's four-bar (no states), generated here from its model file.
    let (h, src) = sdt::codegen::c(&four_bar_model()).unwrap();
    let c = c_sweep("four_bar", &h, &src, &four_bar::PARAMS, 9, 1);
    same_statuses("four_bar", &c, &rust_sweep::<0, 1, 9, FourBar>());
}

#[test]
fn guide_four_bar_in_c_is_singular_at_the_ends_of_its_range() {
    if !gcc_available() {
        eprintln!("gcc not found: the C four-bar test is skipped");
        return;
    }
    let model = four_bar_model();
    let (h, src) = sdt::codegen::c(&model).unwrap();
    let name = "four_bar";
    let dir = c_dir("guide_values");
    std::fs::write(dir.join(format!("{name}.h")), h).unwrap();
    std::fs::write(dir.join(format!("{name}.c")), src).unwrap();
    let thetas: Vec<f64> = WELL.iter().chain(&SINGULAR_POINTS).copied().collect();
    let main = format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\nint main(void)\n{{\n    \
         static const double theta[{n}] = {{{list}}};\n    {name}_params_t p;\n    {name}_ss_t ss;\n    int k, i;\n    \
         for (k = 0; k < {n}; ++k) {{\n        p.theta = theta[k];\n        printf(\"%d\\n\", {name}_eval(&p, &ss));\n        \
         for (i = 0; i < 9; ++i) {{\n            printf(\"%.17g\\n\", ss.d[i][0]);\n        }}\n    }}\n    return 0;\n}}\n",
        n = thetas.len(),
        list = c_list(&thetas),
    );
    let numbers = run_harness(&dir, name, &main);
    let _ = std::fs::remove_dir_all(&dir);
    for (k, &theta) in thetas.iter().enumerate() {
        let out = &numbers[10 * k..10 * k + 10];
        let status = Status::from_bits(out[0] as u32);
        let d: [[f64; 1]; 9] = core::array::from_fn(|i| [out[1 + i]]);
        let cond = cond1(&loop_matrix(&model, &[("theta", theta)]));
        if SINGULAR_POINTS.contains(&theta) {
            assert_eq!(status, Status::SINGULAR, "theta {theta}: cond {cond:e}");
            assert!(d[3][0].abs() > 1e12, "theta {theta}: {}", d[3][0]);
        } else {
            assert_eq!(status, Status::OK, "theta {theta}: cond {cond:e}");
            let sys = model.lft.eval(&[("theta", theta)]).unwrap();
            let e = common::rel_err(&DMatrix::from_fn(9, 1, |i, _| d[i][0]), sys.d());
            let tol = 1e-12f64.max(10.0 * cond * f64::EPSILON);
            assert!(e <= tol, "theta {theta}: {e:e} (tolerance {tol:e})");
            if cond < 100.0 {
                check_guide_values(&d, theta);
            }
        }
    }
}
