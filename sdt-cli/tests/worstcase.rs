//! `sdt worstcase` (CLI.md): the gain returned is that of `sdt hinf` at the
//! parameters returned, at least every sampled gain and the nominal; no
//! progress bar when stderr is not a terminal; the errors.

mod common;

use common::{json, model, sdt, text};

#[test]
fn the_worst_case_is_the_norm_at_its_parameters() {
    let m = model("sc_two_arrays.toml");
    let args = ["--io", "Xdd_B(4):W_B(4)", "--band", "1:10"];
    let mut all = vec![
        "worstcase",
        m.as_str(),
        "--samples",
        "48",
        "--seed",
        "5",
        "--json",
    ];
    all.extend(args);
    let out = sdt(&all);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        out.stderr.is_empty(),
        "no progress bar into a pipe: {}",
        text(&out.stderr)
    );
    let w: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let gain = w["gain"].as_f64().unwrap();
    assert_eq!(w["samples"], 48);
    assert_eq!(w["refused"], 0);
    let (lo, med, hi) = (
        w["spread"]["min"].as_f64().unwrap(),
        w["spread"]["median"].as_f64().unwrap(),
        w["spread"]["max"].as_f64().unwrap(),
    );
    assert!(lo <= med && med <= hi && hi <= gain, "{w}");
    assert!(w["nominal_gain"].as_f64().unwrap() <= gain);
    let theta = w["params"]["theta"].as_f64().unwrap();
    let m_hub = w["params"]["m_hub"].as_f64().unwrap();
    let (t, h) = (format!("theta={theta:e}"), format!("m_hub={m_hub:e}"));
    let mut at = vec!["hinf", m.as_str(), "--set", &t, "--set", &h, "--json"];
    at.extend(args);
    let there = json(&at);
    let g = there["gain"].as_f64().unwrap();
    assert!((g - gain).abs() <= 1e-12 * gain, "{g} vs {gain}");
    let mut nominal = vec!["hinf", m.as_str(), "--json"];
    nominal.extend(args);
    let n = json(&nominal)["gain"].as_f64().unwrap();
    assert!((n - w["nominal_gain"].as_f64().unwrap()).abs() <= 1e-12 * n);
    // The same seed, the same answer.
    let again: serde_json::Value = serde_json::from_slice(&sdt(&all).stdout).unwrap();
    assert_eq!(again, w);
}

#[test]
fn errors() {
    let free = model("wheel_platform.toml");
    let out = sdt(&["worstcase", &free, "--samples", "4"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("integrator") && err.contains("--band W1:W2 with W1 > 0"),
        "{err}"
    );
    let m = model("sc_two_arrays.toml");
    for (args, needle) in [
        (vec!["--samples", "0"], "--samples 0"),
        (vec!["--io", "Xdd_B(4):nope"], "--io nope"),
        (
            vec!["--weights", "nope=2"],
            "--weights: unknown output channel",
        ),
    ] {
        let mut all = vec!["worstcase", m.as_str()];
        all.extend(args.iter());
        let out = sdt(&all);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        let err = text(&out.stderr);
        assert!(err.contains(needle), "{all:?}: {err}");
    }
}
