//! Timing harness for `scripts/python_control_compare.py`: reads a model and
//! frequencies from a JSON file, times sdt's frequency response on them and
//! prints the response and the time per frequency as JSON.
//!
//! Run through the script; by hand: `cargo run --release --example freqresp_timing -- model.json`.

use std::time::Instant;

use nalgebra::DMatrix;
use sdt::linsys::FrequencyEvaluator;
use sdt::StateSpace;

fn matrix(v: &serde_json::Value) -> Result<DMatrix<f64>, String> {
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

fn run() -> Result<(), String> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: freqresp_timing MODEL.json")?;
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let sys = StateSpace::new(
        matrix(&json["a"])?,
        matrix(&json["b"])?,
        matrix(&json["c"])?,
        matrix(&json["d"])?,
    )
    .map_err(|e| e.to_string())?;
    let w: Vec<f64> = json["w"]
        .as_array()
        .ok_or("w must be an array")?
        .iter()
        .filter_map(|x| x.as_f64())
        .collect();
    let repeat = json["repeat"].as_u64().unwrap_or(5).max(1);

    // Runtime path, setup (Hessenberg reduction) included in every run.
    let mut best = f64::INFINITY;
    let mut response = None;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let r = sys.freqresp(&w).map_err(|e| e.to_string())?;
        best = best.min(t0.elapsed().as_secs_f64());
        response = Some(r);
    }
    // Evaluator reused across calls (setup done once, outside the timing).
    let mut evaluator = FrequencyEvaluator::new(&sys);
    let mut g = DMatrix::zeros(sys.ny(), sys.nu());
    let mut best_reused = f64::INFINITY;
    for _ in 0..repeat {
        let t0 = Instant::now();
        for &wk in &w {
            evaluator.eval_into(wk, &mut g).map_err(|e| e.to_string())?;
        }
        best_reused = best_reused.min(t0.elapsed().as_secs_f64());
    }
    let response = response.ok_or("no run")?;
    let part = |f: fn(&num_complex::Complex64) -> f64| -> Vec<Vec<Vec<f64>>> {
        response
            .response
            .iter()
            .map(|m| {
                (0..m.nrows())
                    .map(|i| (0..m.ncols()).map(|j| f(&m[(i, j)])).collect())
                    .collect()
            })
            .collect()
    };
    let out = serde_json::json!({
        "us_per_frequency": {
            "runtime freqresp (Hessenberg, setup included)": best / w.len() as f64 * 1e6,
            "runtime FrequencyEvaluator (setup excluded)": best_reused / w.len() as f64 * 1e6,
        },
        "re": part(|z| z.re),
        "im": part(|z| z.im),
    });
    println!("{out}");
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}
