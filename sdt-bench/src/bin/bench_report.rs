//! Tabulates (markdown) the criterion results of `benches/bundled.rs` and
//! `benches/scaling.rs`: per model, the generated `eval` against the runtime
//! `Lft::eval`, and the generated `freq_response_many` against the runtime
//! frequency response and the dense per-frequency solve, with the ratios.
//!
//!     cargo run --release -p sdt-bench --bin bench_report [-- CRITERION_DIR]
//!
//! `CRITERION_DIR` defaults to `$CARGO_TARGET_DIR/criterion` (or the
//! workspace's `target/criterion`). A time is criterion's estimate of one
//! iteration: the slope of a linear sampling, the mean of a flat one.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use sdt_bench::{chain, load_bundled, load_chain, workspace_dir, BUNDLED, NW};

/// Seconds per iteration of `group/function`, if measured.
fn estimate(dir: &Path, group: &str, function: &str) -> Option<f64> {
    let path = dir
        .join(group)
        .join(function.replace('/', "_"))
        .join("new/estimates.json");
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let ns = v["slope"]["point_estimate"]
        .as_f64()
        .or_else(|| v["mean"]["point_estimate"].as_f64())?;
    Some(ns * 1e-9)
}

/// A time with a unit that keeps three significant digits or so.
fn time(t: Option<f64>) -> String {
    match t {
        None => "-".into(),
        Some(t) if t < 1e-6 => format!("{:.0} ns", t * 1e9),
        Some(t) if t < 1e-3 => format!("{:.1} µs", t * 1e6),
        Some(t) if t < 1.0 => format!("{:.2} ms", t * 1e3),
        Some(t) => format!("{t:.2} s"),
    }
}

fn ratio(num: Option<f64>, den: Option<f64>) -> String {
    match (num, den) {
        (Some(a), Some(b)) => format!("{:.1}x", a / b),
        _ => "-".into(),
    }
}

fn main() {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| workspace_dir().join("target"))
                .join("criterion")
        });
    let mut cases: Vec<(String, usize, usize)> = Vec::new();
    for name in BUNDLED {
        if dir.join(name).is_dir() {
            let m = load_bundled(name);
            let occ = m.lft.blocks().iter().map(|b| b.occurrences).sum();
            cases.push((name.to_string(), m.lft.nx(), occ));
        }
    }
    for n in chain::SIZES {
        let name = chain::name(n);
        if dir.join(&name).is_dir() {
            let m = load_chain(n);
            let occ = m.lft.blocks().iter().map(|b| b.occurrences).sum();
            cases.push((name, m.lft.nx(), occ));
        }
    }
    if cases.is_empty() {
        eprintln!(
            "bench_report: no results under {} (run `cargo bench -p sdt-bench` first)",
            dir.display()
        );
        std::process::exit(1);
    }

    let mut s = String::from(
        "| model | nx | occurrences | eval generated | eval runtime | runtime / generated |\n\
         | --- | --: | --: | --: | --: | --: |\n",
    );
    for (name, nx, occ) in &cases {
        let g = estimate(&dir, name, "eval/generated");
        let r = estimate(&dir, name, "eval/runtime");
        let _ = writeln!(
            s,
            "| {name} | {nx} | {occ} | {} | {} | {} |",
            time(g),
            time(r),
            ratio(r, g)
        );
    }
    s += &format!(
        "\n| model | nx | {NW} frequencies generated | runtime | dense | runtime / generated | dense / generated |\n\
         | --- | --: | --: | --: | --: | --: | --: |\n"
    );
    for (name, nx, _) in &cases {
        let id = format!("freq_response_{NW}");
        let g = estimate(&dir, name, &format!("{id}/generated"));
        let r = estimate(&dir, name, &format!("{id}/runtime"));
        let d = estimate(&dir, name, &format!("{id}/dense"));
        let _ = writeln!(
            s,
            "| {name} | {nx} | {} | {} | {} | {} | {} |",
            time(g),
            time(r),
            time(d),
            ratio(r, g),
            ratio(d, g)
        );
    }
    print!("{s}");
}
