//! `sdt hinf` (CLI.md): the peak gain against the largest singular value of
//! `sdt freqresp` on a fine grid (never above the norm, and within the
//! grid's resolution of it), the errors of a free-floating model and the
//! weights.

mod common;

use common::{json, model, sdt, text};

/// Largest singular value of an `ny x nu` complex
/// matrix, by the power iteration on `G^H G` (independent of the library).
fn sigma_max(re: &[Vec<f64>], im: &[Vec<f64>]) -> f64 {
    let (ny, nu) = (re.len(), re[0].len());
    let mut v = vec![(1.0, 0.0); nu];
    let mut s = 0.0;
    for _ in 0..500 {
        // u = G v
        let u: Vec<(f64, f64)> = (0..ny)
            .map(|i| {
                (0..nu).fold((0.0, 0.0), |(a, b), j| {
                    (
                        a + re[i][j] * v[j].0 - im[i][j] * v[j].1,
                        b + re[i][j] * v[j].1 + im[i][j] * v[j].0,
                    )
                })
            })
            .collect();
        // w = G^H u
        let w: Vec<(f64, f64)> = (0..nu)
            .map(|j| {
                (0..ny).fold((0.0, 0.0), |(a, b), i| {
                    (
                        a + re[i][j] * u[i].0 + im[i][j] * u[i].1,
                        b + re[i][j] * u[i].1 - im[i][j] * u[i].0,
                    )
                })
            })
            .collect();
        let norm = w.iter().map(|(a, b)| a * a + b * b).sum::<f64>().sqrt();
        if norm == 0.0 {
            return 0.0;
        }
        let next = norm.sqrt();
        let done = (next - s).abs() <= 1e-15 * next;
        s = next;
        v = w.iter().map(|(a, b)| (a / norm, b / norm)).collect();
        if done {
            break;
        }
    }
    s
}

fn sweep_peak(args: &[&str], lo: f64, hi: f64, n: usize) -> f64 {
    let range = format!("{lo}:{hi}:{n}");
    let mut all = vec!["freqresp"];
    all.extend(args);
    all.extend(["--wrange", &range, "--json"]);
    let r = json(&all);
    let part = |key: &str, k: usize| -> Vec<Vec<f64>> {
        r[key][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|row| {
                row.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect()
    };
    (0..n)
        .map(|k| sigma_max(&part("re", k), &part("im", k)))
        .fold(0.0, f64::max)
}

#[test]
fn the_norm_bounds_a_fine_sweep() {
    let m = model("sc_two_arrays.toml");
    // All channels over [1, 10] rad/s (modes near 5.6 and 6.4, damping 3e-3).
    let h = json(&["hinf", &m, "--band", "1:10", "--json"]);
    let g = h["gain"].as_f64().unwrap();
    let w = h["frequency"].as_f64().unwrap();
    assert!((h["db"].as_f64().unwrap() - 20.0 * g.log10()).abs() < 1e-12);
    assert!((1.0..=10.0).contains(&w));
    let s = sweep_peak(&[&m], 1.0, 10.0, 2000);
    assert!(
        s <= g * (1.0 + 1e-9) && s >= g * (1.0 - 1e-3),
        "sweep {s} vs norm {g}"
    );
    // A sweep around the frequency found reaches the norm closely.
    let s = sweep_peak(&[&m], w * (1.0 - 1e-4), w * (1.0 + 1e-4), 201);
    assert!(
        s <= g * (1.0 + 1e-9) && s >= g * (1.0 - 1e-7),
        "local sweep {s} vs norm {g}"
    );
    // One channel, with weights: the gain scales by their product.
    let one = json(&[
        "hinf",
        &m,
        "--io",
        "Xdd_B(5):Cm1",
        "--band",
        "0.5:100",
        "--json",
    ]);
    let weighted = json(&[
        "hinf",
        &m,
        "--io",
        "Xdd_B(5):Cm1",
        "--band",
        "0.5:100",
        "--weights",
        "Xdd_B(5)=2;Cm1=3,W_B(1)=7",
        "--json",
    ]);
    let (a, b) = (
        one["gain"].as_f64().unwrap(),
        weighted["gain"].as_f64().unwrap(),
    );
    assert!((b - 6.0 * a).abs() <= 1e-12 * b, "{a} {b}");
}

#[test]
fn a_free_floating_model_needs_a_band_above_zero() {
    let m = model("wheel_platform.toml");
    let out = sdt(&["hinf", &m]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("integrator") && err.contains("--band W1:W2 with W1 > 0"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    let h = json(&["hinf", &m, "--band", "0.1:100", "--json"]);
    let g = h["gain"].as_f64().unwrap();
    let s = sweep_peak(&[&m], 0.1, 100.0, 1000);
    assert!(
        s <= g * (1.0 + 1e-9) && s >= g * (1.0 - 1e-3),
        "sweep {s} vs norm {g}"
    );
}

#[test]
fn bad_options_are_input_errors() {
    let m = model("sc_two_arrays.toml");
    for (args, needle) in [
        (
            vec!["--band", "2:1"],
            "--band 2:1: the band needs 0 <= W1 < W2",
        ),
        (vec!["--band", "1"], "expected W1:W2"),
        (
            vec!["--weights", "Xdd_B(9)=2"],
            "--weights: unknown output channel",
        ),
        (
            vec!["--weights", "Xdd_B(1)=-2"],
            "a weight must be positive",
        ),
        (vec!["--io", "9:1"], "--io 9"),
    ] {
        let mut all = vec!["hinf", m.as_str()];
        all.extend(args.iter());
        let out = sdt(&all);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        let err = text(&out.stderr);
        assert!(err.contains(needle), "{all:?}: {err}");
    }
}
