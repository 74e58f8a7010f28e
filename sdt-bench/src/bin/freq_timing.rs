//! Times the generated Rust and the generated C side by side, for
//! `scripts/python_control_compare.py`: reads a JSON request, prints the
//! times, the responses and `A, B, C, D` as JSON.
//!
//! Request: `{"model": NAME}` (a bundled model with generated Rust here:
//! `sc_ten_mode_arrays`, `sc_two_arrays`, `wheel_platform`) or
//! `{"dense": SEED}` (a dense spacecraft of `timed_seeds::DENSE_SEEDS`),
//! with `"points": [[v1, v2, ...], ...]` (declaration order, SI, radians),
//! `"w": [...]` (rad/s), `"repeat": R`, `"eval_repeat": E`. Per point:
//! the generated Rust's `freq_response_many` (the evaluation at the point
//! and every per-point setup included, best of R calls) and `eval_into`
//! (best of R batches of E calls), and the same for the generated C
//! (`NAME_freqresp_many`, `NAME_eval`; the C generated from the model now,
//! compiled by `$CC` or `cc` with each flag set of `c_timing::FLAG_SETS`).
//!
//!     cargo run --release -p sdt-bench --features dense --bin freq_timing -- request.json

#[allow(clippy::all, unused)]
mod sc_ten_mode_arrays {
    include!("../../../generated/rust/sc_ten_mode_arrays.rs");
}
#[allow(clippy::all, unused)]
mod sc_two_arrays {
    include!("../../../generated/rust/sc_two_arrays.rs");
}
#[allow(clippy::all, unused)]
mod wheel_platform {
    include!("../../../generated/rust/wheel_platform.rs");
}
#[allow(clippy::all, unused)]
mod dense_spacecraft_1 {
    include!(concat!(env!("OUT_DIR"), "/dense_spacecraft_1.rs"));
}
#[allow(clippy::all, unused)]
mod dense_spacecraft_2 {
    include!(concat!(env!("OUT_DIR"), "/dense_spacecraft_2.rs"));
}
#[allow(clippy::all, unused)]
mod dense_spacecraft_3 {
    include!(concat!(env!("OUT_DIR"), "/dense_spacecraft_3.rs"));
}

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use num_complex::Complex64;
use sdt_bench::c_timing;
use sdt_core::assembly::{self, Model as Assembled};
use sdt_core::spec::ModelSpec;
use sdt_runtime::{FixedStateSpace as Fixed, GeneratedModel as Model};
use serde_json::{json, Value};

type Res<T> = Result<T, String>;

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

fn rows<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> Value {
    json!(m.iter().map(|r| r.to_vec()).collect::<Vec<_>>())
}

/// Flat `[k][output * nu + input]` rows as `[k][output][input]`.
fn nested(flat: &[Vec<f64>], nu: usize) -> Value {
    json!(flat
        .iter()
        .map(|g| g.chunks(nu.max(1)).map(<[f64]>::to_vec).collect::<Vec<_>>())
        .collect::<Vec<_>>())
}

/// The generated Rust `M` and the C generated from `model` at every point.
fn time_model<const NX: usize, const NU: usize, const NY: usize, M: Model<NX, NU, NY>>(
    model: &Assembled,
    request: &Value,
) -> Res<Value> {
    let w = numbers(&request["w"], "w")?;
    let repeat = request["repeat"].as_u64().unwrap_or(5).max(1);
    let eval_repeat = request["eval_repeat"].as_u64().unwrap_or(2000).max(1);
    let points = request["points"]
        .as_array()
        .ok_or("points must be an array of value lists")?;

    // The C, generated now and compiled once per flag set.
    let dir = std::env::temp_dir().join(format!("sdt_freq_timing_{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let (h, c) = sdt_core::codegen::c(model).map_err(|e| e.to_string())?;
    let c_file = dir.join(format!("{}.c", M::NAME));
    std::fs::write(dir.join(format!("{}.h", M::NAME)), h).map_err(|e| e.to_string())?;
    std::fs::write(&c_file, c).map_err(|e| e.to_string())?;
    let mut drivers = Vec::new();
    for (label, flags) in c_timing::FLAG_SETS {
        drivers.push((label, c_timing::build(&dir, M::NAME, &c_file, flags)?));
    }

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
        let mut generated = vec![[[Complex64::new(0.0, 0.0); NU]; NY]; w.len()];
        let mut status = M::freq_response_many(&p, &w, &mut generated);
        let t_fr = best_of(repeat, || {
            status = M::freq_response_many(black_box(&p), &w, &mut generated);
            black_box(&generated);
            Ok(())
        })?;
        let mut ss = Fixed::<NX, NU, NY>::zeroed();
        let t_eval = best_of(repeat, || {
            for _ in 0..eval_repeat {
                let _ = black_box(M::eval_into(black_box(&p), &mut ss));
                black_box(&ss);
            }
            Ok(())
        })? / eval_repeat as f64;
        let eval_status = M::eval_into(&p, &mut ss);
        let part = |f: fn(&Complex64) -> f64| {
            json!(generated
                .iter()
                .map(|g| g
                    .iter()
                    .map(|r| r.iter().map(f).collect::<Vec<_>>())
                    .collect::<Vec<_>>())
                .collect::<Vec<_>>())
        };
        let mut c_results = serde_json::Map::new();
        for (label, exe) in &drivers {
            let t = c_timing::run(exe, &values, &w, repeat, eval_repeat)?;
            c_results.insert(
                label.to_string(),
                json!({
                    "us_per_frequency": t.us_per_frequency,
                    "eval_us": t.eval_us,
                    "freqresp_status": t.freqresp_status,
                    "eval_status": t.eval_status,
                    "re": nested(&t.re, NU),
                    "im": nested(&t.im, NU),
                    "abcd": {"a": t.abcd[0], "b": t.abcd[1], "c": t.abcd[2], "d": t.abcd[3]},
                }),
            );
        }
        out_points.push(json!({
            "values": values,
            "rust": {
                "us_per_frequency": t_fr / w.len() as f64 * 1e6,
                "eval_us": t_eval * 1e6,
                "freqresp_status": status.bits(),
                "eval_status": eval_status.bits(),
                "re": part(|z| z.re),
                "im": part(|z| z.im),
            },
            "c": Value::Object(c_results),
            "abcd": {"a": rows(&ss.a), "b": rows(&ss.b), "c": rows(&ss.c), "d": rows(&ss.d)},
        }));
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(json!({
        "model": M::NAME,
        "nx": NX,
        "nu": NU,
        "ny": NY,
        "params": M::PARAMS.iter().map(|p| p.name).collect::<Vec<_>>(),
        "points": out_points,
    }))
}

fn bundled(name: &str) -> Res<Assembled> {
    let file = sdt_bench::bundled_file(name);
    assembly::load(&file).map_err(|e| e.to_string())
}

fn dense(seed: u64) -> Res<Assembled> {
    let file = format!("{}.toml", sdt_bench::dense_spacecraft::name(seed));
    let spec = ModelSpec::from_toml(&sdt_bench::dense_spacecraft::toml(seed), &file)
        .map_err(|e| e.to_string())?;
    assembly::build(&spec, &file, Path::new(".")).map_err(|e| e.to_string())
}

fn run() -> Res<()> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: freq_timing REQUEST.json")?;
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    let request: Value = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let out = if let Some(seed) = request["dense"].as_u64() {
        match seed {
            1 => {
                time_model::<44, 8, 6, dense_spacecraft_1::DenseSpacecraft1>(&dense(1)?, &request)?
            }
            2 => {
                time_model::<44, 8, 6, dense_spacecraft_2::DenseSpacecraft2>(&dense(2)?, &request)?
            }
            3 => {
                time_model::<44, 8, 6, dense_spacecraft_3::DenseSpacecraft3>(&dense(3)?, &request)?
            }
            _ => {
                return Err(format!(
                    "no generated Rust of the dense spacecraft of seed {seed} here (seeds {:?})",
                    sdt_bench::timed_seeds::DENSE_SEEDS
                ))
            }
        }
    } else {
        match request["model"].as_str() {
            Some("sc_ten_mode_arrays") => time_model::<44, 8, 6, sc_ten_mode_arrays::ScTenModeArrays>(
                &bundled("sc_ten_mode_arrays")?,
                &request,
            )?,
            Some("sc_two_arrays") => time_model::<16, 8, 6, sc_two_arrays::ScTwoArrays>(
                &bundled("sc_two_arrays")?,
                &request,
            )?,
            Some("wheel_platform") => time_model::<14, 6, 12, wheel_platform::WheelPlatform>(
                &bundled("wheel_platform")?,
                &request,
            )?,
            other => {
                return Err(format!(
                    "no generated Rust of {other:?} here (sc_ten_mode_arrays, sc_two_arrays, wheel_platform, or \"dense\": SEED)"
                ))
            }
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
