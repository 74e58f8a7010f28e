//! `sdt reduce`: the written state-space file is a model for `eval` and
//! `codegen` (the generated C evaluates to the reduced model), and the
//! balanced truncation of a free-floating flexible model keeps its rigid-body
//! states with an error below twice the sum of the discarded Hankel values.

#[path = "../../tests/common/cc.rs"]
mod cc;
mod common;

use common::{json, model, sdt, text};
use nalgebra::DMatrix;
use sdt::linalg::complex_singular_values;
use sdt::linsys::logspace;
use sdt::StateSpace;

fn matrix(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    let cols = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j])
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("sdt-reduce-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm().max(f64::MIN_POSITIVE)
}

#[test]
fn reduced_file_is_a_model_for_eval_and_the_generated_c() {
    let dir = temp_dir("codegen");
    let file = dir.join("reduced.json");
    let m = model("sc_ten_mode_arrays.toml");
    let r = json(&[
        "reduce",
        &m,
        "--balanced",
        "20",
        "--set",
        "theta=0.4",
        "--out",
        file.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(r["removed"].as_u64(), Some(24));
    assert_eq!(r["hankel"].as_array().unwrap().len(), 44);
    let [a, b, c, d] = ["a", "b", "c", "d"].map(|k| matrix(&r[k]));
    assert_eq!((a.nrows(), b.ncols(), c.nrows()), (20, 8, 6));
    // The file read back: the same numbers (17 significant digits round-trip).
    let e = json(&["eval", file.to_str().unwrap(), "--json"]);
    for (k, m) in ["a", "b", "c", "d"].iter().zip([&a, &b, &c, &d]) {
        assert_eq!(&matrix(&e[*k]), m, "{k}");
    }
    assert_eq!(e["inputs"], r["inputs"]);
    // A parameter of the original model is not one of the reduced one.
    let bad = sdt(&["eval", file.to_str().unwrap(), "--set", "theta=0.1"]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad.stderr));
    // The generated C evaluates to the reduced model.
    let gen = json(&[
        "codegen",
        file.to_str().unwrap(),
        "--lang",
        "c",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(gen["files"].as_array().unwrap().len(), 2);
    if !cc::gcc_available() {
        eprintln!("gcc not found: the generated C is not run");
        return;
    }
    let name = "sc_ten_mode_arrays_reduced";
    cc::build_everywhere(&dir, name);
    let main = format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\
         static void print(const double *x, int n) {{ int i; for (i = 0; i < n; ++i) printf(\"%.17g\\n\", x[i]); }}\n\
         int main(void) {{\n  {name}_params_t p; {name}_ss_t ss;\n  {name}_params_nominal(&p);\n  \
         printf(\"%d\\n\", {name}_eval(&p, &ss));\n  print(&ss.a[0][0], 400); print(&ss.b[0][0], 160);\n  \
         print(&ss.c[0][0], 120); print(&ss.d[0][0], 48);\n  return 0;\n}}\n"
    );
    let numbers = cc::run_harness(&dir, name, &main);
    assert_eq!(numbers.len(), 1 + 400 + 160 + 120 + 48);
    assert_eq!(numbers[0], 0.0, "status");
    let mut at = 1;
    let mut next = |rows: usize, cols: usize| {
        let m = DMatrix::from_row_slice(rows, cols, &numbers[at..at + rows * cols]);
        at += rows * cols;
        m
    };
    let errs = [
        rel(&next(20, 20), &a),
        rel(&next(20, 8), &b),
        rel(&next(6, 20), &c),
        rel(&next(6, 8), &d),
    ];
    assert!(errs.iter().all(|&x| x <= 1e-14), "{errs:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `sc_two_arrays` with the attitude (position and angles) of the hub at B
/// as outputs: 12 rigid-body states (two integrators per axis) on top of
/// the 16 flexible ones.
fn free_floating_model(dir: &std::path::Path) -> std::path::PathBuf {
    let mut text = std::fs::read_to_string(model("sc_two_arrays.toml")).unwrap();
    text.push_str("\n[[outputs]]\nname = \"Att_B\"\nattitude = \"hub.B\"\n");
    let path = dir.join("free_floating.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn near_zero(p: &[num_complex::Complex64]) -> usize {
    p.iter().filter(|z| z.norm() < 1e-6).count()
}

#[test]
fn balanced_truncation_keeps_the_rigid_body_states_within_the_hankel_bound() {
    let dir = temp_dir("free");
    let path = free_floating_model(&dir);
    let original: StateSpace = sdt::assembly::load(&path).unwrap().lft.nominal().unwrap();
    assert_eq!(original.nx(), 28);
    assert_eq!(near_zero(&original.poles().unwrap()), 12);
    let w = logspace(1e-2, 1e3, 4000).unwrap();
    let g = original.freqresp(&w).unwrap();
    for order in [12 + 6, 12 + 10] {
        let file = dir.join(format!("r{order}.json"));
        let r = json(&[
            "reduce",
            path.to_str().unwrap(),
            "--balanced",
            &order.to_string(),
            "--out",
            file.to_str().unwrap(),
            "--json",
        ]);
        let hankel: Vec<f64> = r["hankel"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(hankel.len(), 16, "the stable part: the flexible states");
        let discarded = &hankel[order - 12..];
        let bound = 2.0 * discarded.iter().sum::<f64>();
        let text = std::fs::read_to_string(&file).unwrap();
        let (_, reduced) = sdt::io::state_space::read_json(&text, "r.json", "r").unwrap();
        assert_eq!(reduced.nx(), order);
        assert_eq!(
            near_zero(&reduced.poles().unwrap()),
            12,
            "rigid states kept"
        );
        let gr = reduced.freqresp(&w).unwrap();
        let err = g
            .response
            .iter()
            .zip(&gr.response)
            .map(|(x, y)| complex_singular_values(&(x - y), "test").unwrap()[0])
            .fold(0.0, f64::max);
        assert!(err <= bound, "order {order}: {err:e} > {bound:e}");
        // The largest discarded value is a lower bound on the peak error:
        // the grid (4000 points) comes within a few percent of the peak.
        assert!(
            err >= 0.9 * discarded[0],
            "order {order}: {err:e} vs {:e}",
            discarded[0]
        );
    }
    let few = sdt(&["reduce", path.to_str().unwrap(), "--balanced", "10"]);
    assert_eq!(few.status.code(), Some(1));
    assert!(
        text(&few.stderr).contains("at least 12 states"),
        "{}",
        text(&few.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn minreal_and_slow_modes_report_the_removed_poles() {
    // wheel_platform: the minimal realisation; four_bar_flexible: its
    // loop-closure zero eigenvalues, removed below 1e-3 rad/s.
    let m = model("four_bar_flexible.toml");
    let p = json(&["poles", &m, "--minreal", "--json"]);
    let r = json(&["reduce", &m, "--minreal", "--json"]);
    assert_eq!(r["removed"], p["removed"]);
    assert_eq!(
        r["removed_poles"].as_array().unwrap().len() as u64,
        r["removed"].as_u64().unwrap()
    );
    assert!(r["hankel"].as_array().unwrap().is_empty());
    let slow = json(&["reduce", &m, "--slow", "1e-3", "--json"]);
    let removed = slow["removed"].as_u64().unwrap() as usize;
    let poles = slow["removed_poles"].as_array().unwrap();
    assert_eq!(poles.len(), removed);
    for z in poles {
        let (re, im) = (z["re"].as_f64().unwrap(), z["im"].as_f64().unwrap());
        assert!(re.hypot(im) < 1e-3);
    }
    // Exactly one method.
    for args in [
        vec!["reduce", &m],
        vec!["reduce", &m, "--minreal", "--slow", "1"],
        vec!["reduce", &m, "--slow", "0"],
    ] {
        let out = sdt(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(text(&out.stderr).contains("--"), "{}", text(&out.stderr));
    }
}

#[test]
fn lft_minreal_reports_the_removed_states() {
    // wheel_platform: the four wheels' transverse rate states (8) duplicate
    // the platform's rate integrators at every spin.
    let m = model("wheel_platform.toml");
    let full = json(&["lft", &m, "--json"]);
    let r = json(&["lft", &m, "--minreal", "--json"]);
    assert_eq!(r["removed"].as_u64(), Some(8));
    assert_eq!(full["nx"].as_u64(), Some(14));
    assert_eq!(r["nx"].as_u64(), Some(6));
    let (ny, nz) = (r["ny"].as_u64().unwrap(), r["nz"].as_u64().unwrap());
    assert_eq!(matrix(&r["m"]).nrows() as u64, 6 + ny + nz);
    assert_eq!(r["blocks"], full["blocks"]);
    assert!(full.get("removed").is_none());
    let table = text(&sdt(&["lft", &m, "--minreal"]).stdout);
    assert!(table.contains("8 states removed (14 -> 6)"), "{table}");
}

#[test]
fn stiff_free_floating_model_reduces_within_the_bound() {
    // three_panel_array: 108 states, omega^2 up to 3e8 s^-2 in A, damping
    // down to 1e-4, 12 rigid-body integrators. Balanced first, the split
    // keeps the integrators only.
    let dir = temp_dir("panels");
    let m = model("three_panel_array.toml");
    let file = dir.join("p.json");
    let r = json(&[
        "reduce",
        &m,
        "--balanced",
        "40",
        "--out",
        file.to_str().unwrap(),
        "--json",
    ]);
    let hankel: Vec<f64> = r["hankel"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(hankel.len(), 96);
    let bound = 2.0 * hankel[40 - 12..].iter().sum::<f64>();
    let original: StateSpace = sdt::assembly::load(std::path::Path::new(&m))
        .unwrap()
        .lft
        .nominal()
        .unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    let (_, reduced) = sdt::io::state_space::read_json(&text, "p.json", "p").unwrap();
    // The 12 integrators (six double ones, Jordan blocks at 0) come out of
    // the split perturbed at about 1e-8, so they are computed as clusters of
    // radius ~1.5e-4 rad/s (sqrt of the perturbation); all other poles are
    // above 80 rad/s.
    let small = reduced
        .poles()
        .unwrap()
        .iter()
        .filter(|z| z.norm() < 1e-3)
        .count();
    assert_eq!(small, 12);
    let w = logspace(1e-1, 1e4, 600).unwrap();
    let (g, gr) = (
        original.freqresp(&w).unwrap(),
        reduced.freqresp(&w).unwrap(),
    );
    let err = g
        .response
        .iter()
        .zip(&gr.response)
        .map(|(x, y)| complex_singular_values(&(x - y), "test").unwrap()[0])
        .fold(0.0, f64::max);
    assert!(err <= bound, "{err:e} > {bound:e}");
    let _ = std::fs::remove_dir_all(&dir);
}
