//! `sdt export`: the JSON and Julia numbers read back, and the Python and
//! MATLAB exports run in python-control and Octave against the runtime's
//! frequency response and `A, B, C, D` (`sdt freqresp`, `sdt eval`).
//!
//! The external tools come from the environment: `SDT_PYTHON` (a Python
//! with numpy and python-control) and `SDT_OCTAVE` (`octave-cli`). A test
//! whose tool is not set prints a note and passes, unless
//! `SDT_REQUIRE_EXTERNAL=1` (set by `.ci/run`, which installs both).

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::{json, model, sdt, text};
use serde_json::Value;

#[path = "../../tests/common/random_flexible.rs"]
mod random_flexible;

/// Bundled models: an angle parameter (32 occurrences), and per-mode
/// frequency parameters of a NASTRAN body with an angle.
const BUNDLED: [&str; 2] = ["sc_two_arrays.toml", "sc_nastran_rod.toml"];

/// The models of the checks, `(label, file)`: the bundled ones, and a
/// random flexible body (4 modes, one child port) on a free hub, without
/// parameters (no Delta block at all) and with the hub mass and the first
/// modal frequency as parameters.
///
/// The random models' files are written once per test process: the tests
/// run in parallel threads, and a second write truncating the file while
/// another test reads it gave that test an empty model.
fn models() -> Vec<(String, String)> {
    static MODELS: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();
    MODELS.get_or_init(write_models).clone()
}

fn write_models() -> Vec<(String, String)> {
    let mut list: Vec<(String, String)> = BUNDLED
        .iter()
        .map(|n| (n.trim_end_matches(".toml").to_string(), model(n)))
        .collect();
    let body = random_flexible::random_body(4, 1, 1107);
    let plain = random_flexible::hub_model_toml(&body);
    // `omega = <first frequency>` becomes the parameter w_1.
    let start = plain.find("omega = ").unwrap() + "omega = ".len();
    let end = start + plain[start..].find(',').unwrap();
    let omega: f64 = plain[start..end].parse().unwrap();
    let varied = format!(
        "[params.m_hub]\nnominal = 200.0\npercent = 25\n\n[params.w_1]\nnominal = {omega:e}\npercent = 10\n\n{}",
        format!("{}\"w_1\"{}", &plain[..start], &plain[end..]).replacen("mass = 200\n", "mass = \"m_hub\"\n", 1)
    );
    // The name line must come first in the file? No: TOML tables follow keys.
    let varied = varied.replacen("name = \"flex_hub\"\n", "", 1);
    let varied = format!("name = \"flex_hub_params\"\n{varied}");
    for (label, text) in [("random_plain", plain), ("random_params", varied)] {
        let file = scratch(&format!("{label}.toml"));
        std::fs::write(&file, text).unwrap();
        list.push((label.to_string(), file.display().to_string()));
    }
    list
}

/// Frequencies of the response checks (rad/s): between and off the modes.
const W: [f64; 3] = [0.37, 3.1, 27.0];

/// Relative agreement required of the external tools: both close the LFT
/// with their own LU, so they agree with the runtime to rounding times the
/// conditioning of `I - M22 Delta` and of `jw I - A`.
const TOL: f64 = 1e-10;

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("export");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Three parameter points inside the box, in physical values: each
/// parameter at its own fraction of its range (different per parameter, so
/// that the points are not on the diagonal of the box).
fn samples(model_file: &str) -> Vec<Vec<(String, f64)>> {
    let info = json(&["info", model_file, "--json"]);
    let params = info["params"].as_array().unwrap();
    let fractions = [0.13, 0.71, 0.94, 0.37, 0.58, 0.05];
    (0..3)
        .map(|k| {
            params
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let (lo, hi) = (p["lo"].as_f64().unwrap(), p["hi"].as_f64().unwrap());
                    let f = fractions[(i + 2 * k) % fractions.len()];
                    (p["name"].as_str().unwrap().to_string(), lo + f * (hi - lo))
                })
                .collect()
        })
        .collect()
}

fn set_args(point: &[(String, f64)]) -> Vec<String> {
    point
        .iter()
        .flat_map(|(n, v)| ["--set".to_string(), format!("{n}={v:.17e}")])
        .collect()
}

fn export(model_file: &str, to: &str, extra: &[&str], out: &Path) {
    let out_s = out.display().to_string();
    let mut args = vec!["export", model_file, "--to", to, "--out", &out_s, "--json"];
    args.extend_from_slice(extra);
    let v = json(&args);
    assert_eq!(v["file"], out_s.as_str());
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// `|a - b|_F <= tol |b|_F` (or `tol` absolute for a zero `b`); returns
/// the relative difference.
fn assert_close(a: &[Vec<f64>], b: &[Vec<f64>], tol: f64, what: &str) -> f64 {
    assert_eq!(a.len(), b.len(), "{what}: rows");
    let (mut diff, mut norm) = (0.0f64, 0.0f64);
    for (ra, rb) in a.iter().zip(b) {
        assert_eq!(ra.len(), rb.len(), "{what}: columns");
        for (x, y) in ra.iter().zip(rb) {
            diff += (x - y).powi(2);
            norm += y * y;
        }
    }
    let (diff, norm) = (diff.sqrt(), norm.sqrt());
    assert!(
        diff <= tol * norm.max(1.0),
        "{what}: |difference| = {diff:e} > {tol:e} x |reference| = {norm:e}"
    );
    diff / norm.max(1.0)
}

/// The tool named by `var`, or `None` (with a note) when it is not set;
/// a panic when `SDT_REQUIRE_EXTERNAL=1` and it is missing.
fn tool(var: &str, what: &str) -> Option<String> {
    match std::env::var(var) {
        Ok(p) if !p.is_empty() && Path::new(&p).exists() => Some(p),
        other => {
            let required = std::env::var("SDT_REQUIRE_EXTERNAL").is_ok_and(|v| v == "1");
            assert!(
                !required,
                "SDT_REQUIRE_EXTERNAL=1 but {var} ({what}) is {other:?}: .ci/run installs it"
            );
            // Straight to stderr: the test harness captures eprintln! of a
            // passing test, and the note must be seen.
            let _ = writeln!(
                std::io::stderr(),
                "note: {var} is not set: the {what} check is skipped"
            );
            None
        }
    }
}

#[test]
fn json_export_is_the_lft_json_plus_the_names() {
    for (name, file) in models() {
        let out = scratch(&format!("{name}.json"));
        export(&file, "json", &[], &out);
        let e: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let lft = json(&["lft", &file, "--json"]);
        for key in ["m", "blocks", "nx", "nu", "ny", "nz"] {
            assert_eq!(e[key], lft[key], "{name}: key {key}");
        }
        let eval = json(&["eval", &file, "--json"]);
        for key in ["inputs", "outputs", "states"] {
            assert_eq!(e[key], eval[key], "{name}: key {key}");
        }
        // The parameters: those of the blocks first, as `sdt info` gives them.
        let info = json(&["info", &file, "--json"]);
        let blocks = e["blocks"].as_array().unwrap();
        for (k, b) in blocks.iter().enumerate() {
            assert_eq!(e["params"][k]["name"], b["name"]);
            let p = info["params"]
                .as_array()
                .unwrap()
                .iter()
                .find(|p| p["name"] == b["name"])
                .unwrap();
            for key in ["nominal", "lo", "hi"] {
                assert_eq!(e["params"][k][key], p[key], "{name}: {key}");
            }
        }
    }
}

#[test]
fn set_fixes_parameters_out_of_the_export_and_invert_is_applied() {
    let file = model("sc_two_arrays.toml");
    let out = scratch("set_invert.json");
    export(
        &file,
        "json",
        &["--set", "theta=0.4", "--invert", "4"],
        &out,
    );
    let e: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let lft = json(&[
        "lft",
        &file,
        "--set",
        "theta=0.4",
        "--invert",
        "4",
        "--json",
    ]);
    assert_eq!(e["m"], lft["m"]);
    let names: Vec<&str> = e["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["m_hub"]);
    assert_eq!(e["nz"], 3, "m_hub occurs 3 times once theta is fixed");
    // The inverted channel pair (torque W_B(4) in, angular acceleration
    // out) keeps its place.
    let eval = json(&["eval", &file, "--invert", "4", "--json"]);
    assert_eq!(e["inputs"], eval["inputs"]);
    assert_eq!(e["outputs"], eval["outputs"]);
}

#[test]
fn a_bad_target_or_output_is_bad_input() {
    let file = model("sc_two_arrays.toml");
    let out = sdt(&["export", &file, "--to", "fortran", "--out", "x.f"]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("--to fortran") && err.contains("python"),
        "{err}"
    );
    let out = sdt(&[
        "export",
        &file,
        "--to",
        "json",
        "--out",
        "/nonexistent/dir/x.json",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--out /nonexistent/dir/x.json"));
}

/// The numbers of the Julia literal `const M = permutedims(reshape(Float64[...], C, R))`.
fn julia_m(script: &str) -> Vec<Vec<f64>> {
    let start = script
        .find("const M = permutedims(reshape(Float64[")
        .unwrap();
    let rest = &script[start..];
    let open = rest.find('[').unwrap();
    let close = rest.find(']').unwrap();
    let numbers: Vec<f64> = rest[open + 1..close]
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    let dims: Vec<usize> = rest[close + 1..]
        .trim_start_matches([',', ' '])
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let (cols, rows) = (dims[0], dims[1]);
    assert_eq!(numbers.len(), rows * cols);
    numbers.chunks(cols).map(|r| r.to_vec()).collect()
}

#[test]
fn julia_export_reads_back_m_and_the_blocks() {
    for (name, file) in models() {
        let out = scratch(&format!("{name}.jl"));
        export(&file, "julia", &[], &out);
        let script = std::fs::read_to_string(&out).unwrap();
        let lft = json(&["lft", &file, "--json"]);
        let m = matrix(&lft["m"]);
        let back = julia_m(&script);
        // 17 significant digits: the same f64, so 1e-15 relative holds entrywise.
        for (ra, rb) in back.iter().zip(&m) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - y).abs() <= 1e-15 * y.abs(), "{name}: {x:e} vs {y:e}");
            }
        }
        assert_eq!(back.len(), m.len());
        // One δr per block, repeated as many times as the block occurs.
        let blocks = lft["blocks"].as_array().unwrap();
        let fills: Vec<String> = blocks
            .iter()
            .map(|b| {
                let v = format!("{}_delta", b["name"].as_str().unwrap());
                assert!(
                    script.contains(&format!("{v} = δr(0.0, 1.0, :{v})\n")),
                    "{name}: {v}"
                );
                format!("fill({v}, {})", b["occurrences"])
            })
            .collect();
        let delta = if fills.is_empty() {
            "Δ = δ{Float64, Float64}[]\n".to_string()
        } else {
            format!("Δ = vcat({})\n", fills.join(", "))
        };
        assert!(script.contains(&delta), "{name}: {delta}");
        assert!(script.contains("sys = UncertainSS(H, Δ)"));
    }
}

/// The Python check: the module's `model(**values)` frequency response.
const PY_CHECK: &str = r#"
import importlib.util, json, sys
import numpy as np
spec = importlib.util.spec_from_file_location("exported", sys.argv[1])
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
req = json.loads(sys.argv[2])
out = []
for point in req["points"]:
    g = mod.model(**point)
    resp = []
    for w in req["w"]:
        h = np.atleast_2d(g(1j * w))
        resp.append({"re": h.real.tolist(), "im": h.imag.tolist()})
    out.append(resp)
errors = {}
for name, value in req["bad"].items():
    try:
        mod.model(**{name: value})
        errors[name] = "accepted"
    except ValueError as e:
        errors[name] = str(e)
print(json.dumps({"responses": out, "errors": errors, "nstates": g.nstates}))
"#;

#[test]
fn python_export_gives_the_runtime_frequency_response() {
    let Some(python) = tool("SDT_PYTHON", "Python export (numpy, python-control)") else {
        return;
    };
    let check = scratch("check_python.py");
    std::fs::write(&check, PY_CHECK).unwrap();
    for (name, file) in models() {
        let out = scratch(&format!("{name}.py"));
        export(&file, "python", &[], &out);
        let points = samples(&file);
        let info = json(&["info", &file, "--json"]);
        // A value past the range of the first parameter, if there is one.
        let first = &info["params"][0];
        let bad = match first["name"].as_str() {
            Some(n) => {
                let hi = first["hi"].as_f64().unwrap();
                serde_json::json!({ n: hi + 0.01 * (1.0 + hi.abs()) })
            }
            None => serde_json::json!({}),
        };
        let req = fix_points(serde_json::json!({ "w": W, "bad": bad }), &points);
        let run = Command::new(&python)
            .arg(&check)
            .arg(&out)
            .arg(req.to_string())
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{name}: python: {}",
            text(&run.stderr)
        );
        let got: Value = serde_json::from_slice(&run.stdout).unwrap();
        if let Some(bad_name) = first["name"].as_str() {
            let err = got["errors"][bad_name].as_str().unwrap();
            assert!(
                err.contains(&format!("`{bad_name}`")) && err.contains("outside its range"),
                "{name}: out-of-range value: {err}"
            );
        }
        let eval = json(&["eval", &file, "--json"]);
        assert_eq!(got["nstates"], eval["states"].as_array().unwrap().len());
        let w_list = W.map(|w| format!("{w}")).join(",");
        let mut worst = 0.0f64;
        for (k, point) in points.iter().enumerate() {
            let mut args = vec![
                "freqresp".to_string(),
                file.clone(),
                "--w".into(),
                w_list.clone(),
            ];
            args.extend(set_args(point));
            args.push("--json".into());
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let runtime = json(&args);
            for (j, _) in W.iter().enumerate() {
                let what = format!("{name}, point {k}, w = {}", W[j]);
                // Compare the complex matrix as [re, im] stacked.
                let mut a = matrix(&got["responses"][k][j]["re"]);
                a.extend(matrix(&got["responses"][k][j]["im"]));
                let mut b = matrix(&runtime["re"][j]);
                b.extend(matrix(&runtime["im"][j]));
                worst = worst.max(assert_close(&a, &b, TOL, &what));
            }
        }
        eprintln!(
            "{name}: python-control against the runtime: largest relative difference {worst:.1e}"
        );
    }
}

/// The request's points as JSON objects `{name: value}`.
fn fix_points(mut req: Value, points: &[Vec<(String, f64)>]) -> Value {
    req["points"] = Value::Array(
        points
            .iter()
            .map(|p| {
                Value::Object(
                    p.iter()
                        .map(|(n, v)| (n.clone(), serde_json::json!(v)))
                        .collect(),
                )
            })
            .collect(),
    );
    req
}

/// Octave statements printing the matrices `T.A` .. `T.D` of struct `var`
/// under the label `label` (a line `label PART rows cols`, then the rows
/// with 17 digits).
fn octave_print(label: &str, var: &str) -> String {
    ["A", "B", "C", "D"]
        .iter()
        .map(|part| {
            format!(
                "printf('{label} {part} %d %d\\n', rows({var}.{part}), columns({var}.{part})); \
                 printf([repmat('%.17g ', 1, columns({var}.{part})) '\\n'], {var}.{part}.');\n"
            )
        })
        .collect()
}

/// The matrices printed by [`octave_print`], by `(label, part)`.
fn octave_matrices(stdout: &str) -> std::collections::HashMap<(String, String), Vec<Vec<f64>>> {
    let mut found = std::collections::HashMap::new();
    let mut lines = stdout.lines();
    while let Some(head) = lines.next() {
        let words: Vec<&str> = head.split_whitespace().collect();
        if words.len() != 4 || !["A", "B", "C", "D"].contains(&words[1]) {
            continue;
        }
        let rows: usize = words[2].parse().unwrap();
        let m: Vec<Vec<f64>> = (0..rows)
            .map(|_| {
                lines
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|s| s.parse().unwrap())
                    .collect()
            })
            .collect();
        found.insert((words[0].to_string(), words[1].to_string()), m);
    }
    found
}

#[test]
fn matlab_numeric_part_gives_the_runtime_abcd_in_octave() {
    let Some(octave) = tool("SDT_OCTAVE", "MATLAB export in Octave") else {
        return;
    };
    let required = std::env::var("SDT_REQUIRE_EXTERNAL").is_ok_and(|v| v == "1");
    for (name, file) in models() {
        let stem = &name;
        let out = scratch(&format!("{stem}.m"));
        export(&file, "matlab", &[], &out);
        let points = samples(&file);
        let lft = json(&["lft", &file, "--json"]);
        let blocks: Vec<String> = lft["blocks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["name"].as_str().unwrap().to_string())
            .collect();
        // Per point: the closed formula `evaluate`, and, where Octave's
        // control package is there, its `lft(Delta, H)`: an implementation
        // of MATLAB's upper-LFT convention that checks the partition of H.
        let mut program = format!(
            "run('{}');\nhas_control = ~isempty(pkg('list', 'control'));\n\
             if has_control\n  pkg load control\nelse\n  disp('no control package')\nend\n",
            out.display()
        );
        for (k, point) in points.iter().enumerate() {
            let values: Vec<String> = blocks
                .iter()
                .map(|b| format!("{:.17e}", point.iter().find(|(n, _)| n == b).unwrap().1))
                .collect();
            let p = format!("[{}]", values.join(", "));
            program.push_str(&format!("T = evaluate({p});\n"));
            program.push_str(&octave_print(&format!("evaluate{k}"), "T"));
            program.push_str(&format!(
                "if has_control && nz > 0\n  S = lft(ss(diag(repelem(to_delta({p}), occurrences))), ss(H_A, H_B, H_C, H_D));\n  \
                 [a, b, c, d] = ssdata(S);\n  L = struct('A', a, 'B', b, 'C', c, 'D', d);\n{}end\n",
                octave_print(&format!("lft{k}"), "L")
            ));
        }
        // A value past the range is refused, naming the parameter.
        let info = json(&["info", &file, "--json"]);
        let over: Vec<String> = blocks
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let p = info["params"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|p| p["name"] == b.as_str())
                    .unwrap();
                let (lo, hi) = (p["lo"].as_f64().unwrap(), p["hi"].as_f64().unwrap());
                let v = if k == blocks.len() - 1 {
                    hi + 0.5 * (hi - lo)
                } else {
                    p["nominal"].as_f64().unwrap()
                };
                format!("{v:.17e}")
            })
            .collect();
        program.push_str(&format!(
            "try\n  evaluate([{}]);\n  disp('accepted');\ncatch e\n  printf('refused: %s\\n', e.message);\nend\n",
            over.join(", ")
        ));
        let script = scratch(&format!("check_{stem}.m"));
        std::fs::write(&script, &program).unwrap();
        let run = Command::new(&octave)
            .args(["--no-gui", "--quiet", "--no-window-system", "--norc"])
            .arg(&script)
            .output()
            .unwrap();
        let stdout = text(&run.stdout);
        assert!(
            run.status.success(),
            "{name}: octave: {}\n{stdout}",
            text(&run.stderr)
        );
        let found = octave_matrices(&stdout);
        let has_control = !stdout.contains("no control package");
        assert!(
            has_control || !required,
            "SDT_REQUIRE_EXTERNAL=1 but Octave's control package is missing (.ci/run installs octave-control)"
        );
        if !has_control {
            let _ = writeln!(
                std::io::stderr(),
                "note: Octave has no control package: the check of lft(Delta, H) is skipped"
            );
        }
        let sources: &[&str] = if has_control && !blocks.is_empty() {
            &["evaluate", "lft"]
        } else {
            &["evaluate"]
        };
        for (k, point) in points.iter().enumerate() {
            let mut args = vec!["eval".to_string(), file.clone()];
            args.extend(set_args(point));
            args.push("--json".into());
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let runtime = json(&args);
            for source in sources {
                let mut worst = 0.0f64;
                for part in ["A", "B", "C", "D"] {
                    let got = found
                        .get(&(format!("{source}{k}"), part.to_string()))
                        .unwrap_or_else(|| panic!("{name}: no {source}{k} {part} in\n{stdout}"));
                    let reference = matrix(&runtime[part.to_lowercase().as_str()]);
                    let what = format!("{name}, point {k}, {source}, {part}");
                    worst = worst.max(assert_close(got, &reference, TOL, &what));
                }
                eprintln!(
                    "{name}, point {k}: Octave {source} against the runtime: largest relative difference {worst:.1e}"
                );
            }
        }
        let last = stdout.lines().last().unwrap_or("");
        match blocks.last() {
            Some(bad) => assert!(
                last.starts_with("refused") && last.contains(bad.as_str()),
                "{name}: {last}"
            ),
            // Without parameters only the empty list is a point.
            None => assert_eq!(last, "accepted", "{name}"),
        }
    }
}
