//! `sdt sample` (CLI.md): each point's poles, static gain and matrices are
//! those `sdt poles`, `sdt dcgain` and `sdt eval` give with `--set` at that
//! point (a different path: the LFT substituted, not evaluated whole);
//! samples fill each parameter's range one per interval.

mod common;

use common::{json, model, sdt, text};

fn close(a: &serde_json::Value, b: &serde_json::Value, tol: f64) -> bool {
    match (a, b) {
        (serde_json::Value::Array(x), serde_json::Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| close(p, q, tol))
        }
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| close(v, w, tol)))
        }
        (serde_json::Value::Number(p), serde_json::Value::Number(q)) => {
            let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
            (p - q).abs() <= tol * (1.0 + p.abs().max(q.abs()))
        }
        _ => a == b,
    }
}

#[test]
fn grid_points_match_the_commands_at_their_parameters() {
    let m = model("sc_two_arrays.toml");
    let out = json(&[
        "sample",
        &m,
        "--grid",
        "theta=-pi/2:pi/3:3",
        "--set",
        "m_hub=900",
        "--ss",
        "--json",
    ]);
    let points = out["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    let pi = std::f64::consts::PI;
    for (k, theta) in [-pi / 2.0, -pi / 12.0, pi / 3.0].iter().enumerate() {
        let p = &points[k];
        let t = p["params"]["theta"].as_f64().unwrap();
        assert!((t - theta).abs() < 1e-15, "{t} vs {theta}");
        // m_hub is fixed by --set: no longer a parameter of the points.
        assert!(p["params"].get("m_hub").is_none());
        let set = format!("theta={t:e}");
        let args = |cmd: &'static str| {
            vec![
                cmd,
                m.as_str(),
                "--set",
                "m_hub=900",
                "--set",
                set.as_str(),
                "--json",
            ]
        };
        let poles = json(&args("poles"));
        assert!(
            close(&p["poles"], &poles["poles"], 1e-9),
            "point {k}: poles"
        );
        let dc = json(&args("dcgain"));
        assert!(
            close(&p["dcgain"], &dc["dcgain"], 1e-9),
            "point {k}: dcgain"
        );
        let ev = json(&args("eval"));
        for key in ["a", "b", "c", "d"] {
            assert!(close(&p[key], &ev[key], 1e-12), "point {k}: {key}");
        }
    }
    // Without --ss no matrices.
    let out = json(&["sample", &m, "--grid", "theta=0:1:2", "--json"]);
    assert!(out["points"][0].get("a").is_none());
}

#[test]
fn samples_fill_each_range_one_per_interval() {
    let m = model("sc_two_arrays.toml");
    let n = 16;
    let out = json(&["sample", &m, "--n", &n.to_string(), "--seed", "7", "--json"]);
    let points = out["points"].as_array().unwrap();
    assert_eq!(points.len(), n);
    let pi = std::f64::consts::PI;
    for (name, lo, hi) in [("theta", -pi, pi), ("m_hub", 800.0, 1200.0)] {
        let mut seen = vec![0; n];
        for p in points {
            let x = p["params"][name].as_f64().unwrap();
            assert!((lo..=hi).contains(&x), "{name} = {x}");
            seen[(((x - lo) / (hi - lo) * n as f64) as usize).min(n - 1)] += 1;
        }
        assert!(seen.iter().all(|&c| c == 1), "{name}: {seen:?}");
        assert_eq!(points[0]["poles"].as_array().unwrap().len(), 16);
    }
    // The same seed, the same points; the table has one line per point.
    let again = json(&["sample", &m, "--n", &n.to_string(), "--seed", "7", "--json"]);
    assert_eq!(again, out);
    let table = sdt(&["sample", &m, "--n", "5"]);
    assert!(table.status.success());
    assert_eq!(text(&table.stdout).lines().count(), 2 + 5);
}

#[test]
fn bad_options_are_input_errors() {
    let m = model("sc_two_arrays.toml");
    for (args, needle) in [
        (
            vec!["--n", "3", "--grid", "theta=0:1:2"],
            "exclude each other",
        ),
        (vec![], "give --n N"),
        (
            vec!["--grid", "theta=0:1"],
            "--grid theta=0:1: expected NAME=LO:HI:COUNT",
        ),
        (vec!["--grid", "theta=1:0:3"], "LO must be below HI"),
        (vec!["--grid", "spin=0:1:3"], "`spin` is not a parameter"),
        (vec!["--grid", "theta=0:4:3"], "outside its range"),
    ] {
        let mut all = vec!["sample", m.as_str()];
        all.extend(args.iter());
        let out = sdt(&all);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        let err = text(&out.stderr);
        assert!(err.contains(needle), "{all:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}
