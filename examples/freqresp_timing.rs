//! Timing harness for `scripts/python_control_compare.py`: reads a JSON
//! request, times sdt on it and prints the responses and the times as JSON.
//!
//! Two kinds of request:
//!
//! - a bundled model at parameter points,
//!   `{"model": NAME, "points": [[v1, v2, ...], ...], "w": [...], "repeat": R, "eval_repeat": E}`
//!   (values in declaration order, physical units): per point, the
//!   generated code's `freq_response_many` (which evaluates the model at the
//!   point, then reduces it to Hessenberg form once: the whole per-point
//!   cost), the runtime path `Lft::eval` + `StateSpace::freqresp`, and the
//!   generated `eval_into` alone (best of `repeat` batches of `eval_repeat`
//!   calls), with the generated `A, B, C, D` and both responses. Only models
//!   whose generated Rust is included below can be timed: `sc_ten_mode_arrays`
//!   (44 states), `sc_two_arrays` (16), `wheel_platform` (14).
//! - a plain model, `{"a": .., "b": .., "c": .., "d": .., "w": [...], "repeat": R}`:
//!   the runtime frequency response, setup included and with a reused evaluator.
//!
//! Every time is the best of `repeat` runs. Run through the script; by
//! hand: `cargo run --release --example freqresp_timing -- request.json`.

#[allow(clippy::all, unused)]
mod sc_ten_mode_arrays {
    include!("../generated/rust/sc_ten_mode_arrays.rs");
}
#[allow(clippy::all, unused)]
mod sc_two_arrays {
    include!("../generated/rust/sc_two_arrays.rs");
}
#[allow(clippy::all, unused)]
mod wheel_platform {
    include!("../generated/rust/wheel_platform.rs");
}

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt::generated::{Model, StateSpace as Fixed};
use sdt::linsys::FrequencyEvaluator;
use sdt::StateSpace;
use serde_json::{json, Value};

type Res<T> = Result<T, String>;

fn matrix(v: &Value) -> Res<DMatrix<f64>> {
    let rows = v.as_array().ok_or("a matrix must be an array of rows")?;
    let cols = rows.first().and_then(|r| r.as_array()).map_or(0, Vec::len);
    let mut m = DMatrix::zeros(rows.len(), cols);
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array().ok_or("a row must be an array")?;
        if r.len() != cols {
            return Err(format!("row {i} has {} entries, not {cols}", r.len()));
        }
        for (j, x) in r.iter().enumerate() {
            m[(i, j)] = x.as_f64().ok_or("entries must be numbers")?;
        }
    }
    Ok(m)
}

fn numbers(v: &Value, what: &str) -> Res<Vec<f64>> {
    v.as_array()
        .ok_or(format!("{what} must be an array of numbers"))?
        .iter()
        .map(|x| {
            x.as_f64()
                .ok_or(format!("{what} must be an array of numbers"))
        })
        .collect()
}

/// Best time (s) of `repeat` runs of `f`.
fn best_of(repeat: u64, mut f: impl FnMut() -> Res<()>) -> Res<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        let t0 = Instant::now();
        f()?;
        best = best.min(t0.elapsed().as_secs_f64());
    }
    Ok(best)
}

/// Real and imaginary parts, indexed `[k][output][input]`.
fn parts<'a>(rows: impl Iterator<Item = Vec<Vec<Complex64>>> + 'a) -> (Value, Value) {
    let (mut re, mut im) = (Vec::new(), Vec::new());
    for g in rows {
        re.push(json!(g
            .iter()
            .map(|r| r.iter().map(|z| z.re).collect::<Vec<_>>())
            .collect::<Vec<_>>()));
        im.push(json!(g
            .iter()
            .map(|r| r.iter().map(|z| z.im).collect::<Vec<_>>())
            .collect::<Vec<_>>()));
    }
    (Value::Array(re), Value::Array(im))
}

fn dense_rows(m: &DMatrix<Complex64>) -> Vec<Vec<Complex64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn fixed_rows<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> Value {
    json!(m.iter().map(|r| r.to_vec()).collect::<Vec<_>>())
}

/// The generated model `M` and the runtime on the model file of the same name.
fn time_model<const NX: usize, const NU: usize, const NY: usize, M: Model<NX, NU, NY>>(
    request: &Value,
) -> Res<Value> {
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/models/{}.toml", M::NAME));
    let model = sdt::assembly::load(&file).map_err(|e| e.to_string())?;
    let w = numbers(&request["w"], "w")?;
    let repeat = request["repeat"].as_u64().unwrap_or(5).max(1);
    let eval_repeat = request["eval_repeat"].as_u64().unwrap_or(10_000).max(1);
    let points = request["points"]
        .as_array()
        .ok_or("points must be an array of value lists")?;
    let mut out_points = Vec::new();
    for values in points {
        let values = numbers(values, "a point")?;
        if values.len() != M::PARAMS.len() {
            return Err(format!(
                "{}: a point has {} values for the parameters {:?}",
                M::NAME,
                values.len(),
                M::PARAMS.iter().map(|p| p.name).collect::<Vec<_>>()
            ));
        }
        let p = M::params_from_slice(&values);
        if !M::status(&p).is_ok() {
            return Err(format!(
                "{}: {values:?} is outside the parameter ranges",
                M::NAME
            ));
        }

        // Generated: evaluation at the point, Hessenberg reduction and every frequency.
        let mut generated = vec![[[Complex64::new(0.0, 0.0); NU]; NY]; w.len()];
        let t_generated = best_of(repeat, || {
            let status = M::freq_response_many(black_box(&p), &w, &mut generated);
            black_box(&generated);
            status
                .is_ok()
                .then_some(())
                .ok_or(format!("freq_response_many: status {status}"))
        })?;

        // Generated evaluation alone, in batches (one call is below the clock's resolution).
        let mut ss = Fixed::<NX, NU, NY>::zeroed();
        let t_eval = best_of(repeat, || {
            for _ in 0..eval_repeat {
                let status = M::eval_into(black_box(&p), &mut ss);
                if !status.is_ok() {
                    return Err(format!("eval_into: status {status}"));
                }
                black_box(&ss);
            }
            Ok(())
        })? / eval_repeat as f64;

        // Runtime: LFT evaluation, then the frequency response (setup included).
        let pairs: Vec<(&str, f64)> = M::PARAMS
            .iter()
            .zip(&values)
            .filter(|(q, _)| model.occurrences(q.name) > 0)
            .map(|(q, &v)| (q.name, v))
            .collect();
        let mut runtime = None;
        let t_runtime = best_of(repeat, || {
            let sys = model
                .lft
                .eval(black_box(&pairs))
                .map_err(|e| e.to_string())?;
            runtime = Some(sys.freqresp(&w).map_err(|e| e.to_string())?);
            Ok(())
        })?;
        let runtime = runtime.ok_or("no run")?;
        let runtime_eval = best_of(repeat, || {
            for _ in 0..(eval_repeat / 100).max(1) {
                black_box(
                    model
                        .lft
                        .eval(black_box(&pairs))
                        .map_err(|e| e.to_string())?,
                );
            }
            Ok(())
        })? / (eval_repeat / 100).max(1) as f64;

        let status = M::eval_into(&p, &mut ss);
        if !status.is_ok() {
            return Err(format!("eval_into: status {status}"));
        }
        let (g_re, g_im) = parts(
            generated
                .iter()
                .map(|g| g.iter().map(|r| r.to_vec()).collect()),
        );
        let (r_re, r_im) = parts(runtime.response.iter().map(dense_rows));
        let per = |t: f64| t / w.len() as f64 * 1e6;
        out_points.push(json!({
            "values": values,
            "us_per_frequency": {
                "generated": per(t_generated),
                "runtime": per(t_runtime),
            },
            "eval_us": {
                "generated": t_eval * 1e6,
                "runtime": runtime_eval * 1e6,
            },
            "generated": { "re": g_re, "im": g_im },
            "runtime": { "re": r_re, "im": r_im },
            "abcd": {
                "a": fixed_rows(&ss.a),
                "b": fixed_rows(&ss.b),
                "c": fixed_rows(&ss.c),
                "d": fixed_rows(&ss.d),
            },
        }));
    }
    Ok(json!({
        "model": M::NAME,
        "nx": NX,
        "nu": NU,
        "ny": NY,
        "params": M::PARAMS.iter().map(|p| p.name).collect::<Vec<_>>(),
        "points": out_points,
    }))
}

/// A plain state-space model: the runtime frequency response.
fn time_plain(request: &Value) -> Res<Value> {
    let sys = StateSpace::new(
        matrix(&request["a"])?,
        matrix(&request["b"])?,
        matrix(&request["c"])?,
        matrix(&request["d"])?,
    )
    .map_err(|e| e.to_string())?;
    let w = numbers(&request["w"], "w")?;
    let repeat = request["repeat"].as_u64().unwrap_or(5).max(1);

    // Setup (Hessenberg reduction) included in every run.
    let mut response = None;
    let best = best_of(repeat, || {
        response = Some(sys.freqresp(&w).map_err(|e| e.to_string())?);
        Ok(())
    })?;
    // Evaluator reused across calls (setup done once, outside the timing).
    let mut evaluator = FrequencyEvaluator::new(&sys);
    let mut g = DMatrix::zeros(sys.ny(), sys.nu());
    let best_reused = best_of(repeat, || {
        for &wk in &w {
            evaluator.eval_into(wk, &mut g).map_err(|e| e.to_string())?;
        }
        Ok(())
    })?;
    let response = response.ok_or("no run")?;
    let (re, im) = parts(response.response.iter().map(dense_rows));
    Ok(json!({
        "us_per_frequency": {
            "runtime freqresp (Hessenberg, setup included)": best / w.len() as f64 * 1e6,
            "runtime FrequencyEvaluator (setup excluded)": best_reused / w.len() as f64 * 1e6,
        },
        "re": re,
        "im": im,
    }))
}

fn run() -> Res<()> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: freqresp_timing REQUEST.json")?;
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    let request: Value = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let out = match request["model"].as_str() {
        None => time_plain(&request)?,
        Some("sc_ten_mode_arrays") => {
            time_model::<44, 8, 6, sc_ten_mode_arrays::ScTenModeArrays>(&request)?
        }
        Some("sc_two_arrays") => time_model::<16, 8, 6, sc_two_arrays::ScTwoArrays>(&request)?,
        Some("wheel_platform") => {
            time_model::<14, 6, 12, wheel_platform::WheelPlatform>(&request)?
        }
        Some(other) => {
            return Err(format!(
                "no generated code of `{other}` in this harness (sc_ten_mode_arrays, sc_two_arrays, wheel_platform)"
            ))
        }
    };
    println!("{out}");
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}
