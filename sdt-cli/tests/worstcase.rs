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

/// The array drive torque `Cm1` to the hub's pitch acceleration over
/// [0.5, 10] rad/s: the channel shows no resonance there (its gain rises
/// with frequency), so the worst case is at the band's upper edge, the
/// same at every parameter point: `|G(10 j)|` of `sdt freqresp` (1e-9).
#[test]
fn an_array_torque_channel_peaks_at_the_band_edge() {
    let m = model("sc_two_arrays.toml");
    let w = json(&[
        "worstcase",
        &m,
        "--io",
        "Xdd_B(5):Cm1",
        "--band",
        "0.5:10",
        "--samples",
        "16",
        "--json",
    ]);
    assert_eq!(w["frequency"].as_f64().unwrap(), 10.0);
    let gain = w["gain"].as_f64().unwrap();
    let r = json(&["freqresp", &m, "--w", "10", "--json"]);
    let o = r["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .position(|x| x == "Xdd_B(5)")
        .unwrap();
    let i = r["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .position(|x| x == "Cm1")
        .unwrap();
    let (re, im) = (
        r["re"][0][o][i].as_f64().unwrap(),
        r["im"][0][o][i].as_f64().unwrap(),
    );
    let edge = re.hypot(im);
    assert!((gain - edge).abs() <= 1e-9 * edge, "{gain} vs {edge}");
    let (lo, hi) = (
        w["spread"]["min"].as_f64().unwrap(),
        w["spread"]["max"].as_f64().unwrap(),
    );
    assert!(hi - lo <= 1e-9 * hi, "{lo} {hi}");
}
