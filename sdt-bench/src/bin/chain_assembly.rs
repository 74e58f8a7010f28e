//! Assembly time of the rigid chain (`sdt_bench::rigid_chain`): a free hub
//! carrying `n` rigid links on revolute joints with mechanisms, one angle
//! parameter per joint, and the variant where every joint shares one angle.
//! For each `n` of [`SIZES`] (or those given as arguments) it parses and
//! assembles the model `repeat` times (default 3; `--repeat K`) and prints the
//! minimum wall time, the ratio to the time at `n = 4`, the states, the
//! Delta size and the blocks. The machine may be loaded by other work: the
//! minimum over the repetitions is the figure to quote.
//!
//!     cargo run --release -p sdt-bench --bin chain_assembly
//!     cargo run --release -p sdt-bench --bin chain_assembly -- --repeat 5 4 32
//!
//! `--per-joint` or `--shared` runs only that variant. `--flexible` runs
//! instead the flexible benchmark models, with the same ratios: the chain
//! of flexible panels (`sdt_bench::chain`, ratio to `n = 4`), the star of
//! the same panels each hung from the hub (`chain::star_toml`, ratio to
//! `n = 4`), and the flexible body with 10 child ports clamped on a free
//! hub of `benches/flexible.rs` (ratio to 50 modes).

use std::path::Path;
use std::time::{Duration, Instant};

use sdt_bench::chain;
use sdt_bench::rigid_chain::{self, SIZES};
use sdt_core::assembly;
use sdt_core::spec::ModelSpec;

/// Minimum time of `repeat` assemblies of the chain, and the assembled model's
/// `(nx, Delta size, blocks)`; the error of the assembly if it fails.
fn measure(n: usize, shared: bool, repeat: usize) -> Result<(Duration, [usize; 3]), String> {
    let file = format!("{}.toml", rigid_chain::name(n, shared));
    measure_text(&rigid_chain::toml(n, shared), &file, repeat)
}

/// [`measure`] of the model description `text` (named `file` in errors).
fn measure_text(text: &str, file: &str, repeat: usize) -> Result<(Duration, [usize; 3]), String> {
    let mut best = Duration::MAX;
    let mut sizes = [0; 3];
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        let spec = ModelSpec::from_toml(text, file).map_err(|e| e.to_string())?;
        let model = assembly::build(&spec, file, Path::new(".")).map_err(|e| e.to_string())?;
        best = best.min(t.elapsed());
        sizes = [
            model.lft.nx(),
            model.lft.delta_size(),
            model.lft.blocks().len(),
        ];
    }
    Ok((best, sizes))
}

fn main() {
    let mut repeat = 3;
    let mut sizes = Vec::new();
    let mut variants = vec![false, true];
    let mut flexible = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let parsed = if a == "--per-joint" || a == "--shared" {
            variants = vec![a == "--shared"];
            Some(())
        } else if a == "--flexible" {
            flexible = true;
            Some(())
        } else if a == "--repeat" {
            args.next().and_then(|k| k.parse().ok()).map(|k| repeat = k)
        } else {
            a.parse().ok().map(|n| sizes.push(n))
        };
        if parsed.is_none() {
            eprintln!(
                "usage: chain_assembly [--per-joint | --shared | --flexible] [--repeat K] [N ...]"
            );
            std::process::exit(2);
        }
    }
    if flexible {
        flexible_models(&sizes, repeat);
        return;
    }
    if sizes.is_empty() {
        sizes = SIZES.iter().copied().filter(|&n| n >= 4).collect();
    }
    for shared in variants {
        println!(
            "{} (minimum of {repeat} runs)",
            if shared {
                "chain, one angle shared by every joint"
            } else {
                "chain, one angle per joint"
            }
        );
        println!(
            "{:>5} {:>10} {:>9} {:>5} {:>7} {:>6}",
            "N", "time (s)", "t/t(4)", "nx", "Delta", "blocks"
        );
        // The reference time at n = 4, measured once more with the row of
        // n = 4 if there is one (the minimum of both).
        let mut t4 = measure(4, shared, repeat)
            .ok()
            .map(|(t, _)| t.as_secs_f64());
        for &n in &sizes {
            match measure(n, shared, repeat) {
                Ok((t, [nx, nw, nb])) => {
                    let t = t.as_secs_f64();
                    if n == 4 {
                        t4 = Some(t4.map_or(t, |t4| t4.min(t)));
                    }
                    let ratio = t4.map_or("-".to_string(), |t4| format!("{:.1}", t / t4));
                    println!("{n:>5} {t:>10.4} {ratio:>9} {nx:>5} {nw:>7} {nb:>6}");
                }
                Err(e) => println!("{n:>5} refused: {e}"),
            }
        }
    }
}

/// One table of `(label, model text)` rows: the minimum time of `repeat`
/// assemblies and its ratio to the row labelled `reference`.
fn table(title: &str, rows: &[(usize, String, String)], reference: usize, repeat: usize) {
    println!("{title} (minimum of {repeat} runs)");
    println!(
        "{:>5} {:>10} {:>9} {:>5} {:>7} {:>6}",
        "N", "time (s)", "ratio", "nx", "Delta", "blocks"
    );
    let mut t_ref = None;
    for (n, file, text) in rows {
        match measure_text(text, file, repeat) {
            Ok((t, [nx, nw, nb])) => {
                let t = t.as_secs_f64();
                if *n == reference {
                    t_ref = Some(t);
                }
                let ratio = t_ref.map_or("-".to_string(), |r| format!("{:.1}", t / r));
                println!("{n:>5} {t:>10.4} {ratio:>9} {nx:>5} {nw:>7} {nb:>6}");
            }
            Err(e) => println!("{n:>5} refused: {e}"),
        }
    }
}

/// The flexible benchmark models (see the module documentation); `sizes`
/// replaces the panel counts if given.
fn flexible_models(sizes: &[usize], repeat: usize) {
    let panels: Vec<usize> = if sizes.is_empty() {
        chain::SIZES.to_vec()
    } else {
        sizes.iter().copied().filter(|&n| n >= 2).collect()
    };
    // The reference row comes first, so that every ratio is known.
    let ordered: Vec<usize> = std::iter::once(4)
        .chain(panels.iter().copied().filter(|&n| n != 4))
        .collect();
    let rows = |star: bool| -> Vec<(usize, String, String)> {
        ordered
            .iter()
            .map(|&n| {
                let (name, text) = if star {
                    (format!("star_{n}"), chain::star_toml(n))
                } else {
                    (chain::name(n), chain::toml(n))
                };
                (n, format!("{name}.toml"), text)
            })
            .collect()
    };
    table(
        "chain of flexible panels, t / t(4)",
        &rows(false),
        4,
        repeat,
    );
    table(
        "star of flexible panels on the hub, t / t(4)",
        &rows(true),
        4,
        repeat,
    );
    let body_rows: Vec<(usize, String, String)> = [50, 300, 1000]
        .iter()
        .map(|&n| {
            let body = random_flexible::random_body(n, 10, 1);
            (
                n,
                "flex_hub.toml".to_string(),
                random_flexible::hub_model_toml(&body),
            )
        })
        .collect();
    table(
        "flexible body with 10 child ports on a free hub, N modes, t / t(50)",
        &body_rows,
        50,
        repeat,
    );
}

#[path = "../../../tests/common/random_flexible.rs"]
mod random_flexible;
