//! `sdt eval --sensitivities`: the derivatives of A, B, C, D with respect
//! to every declared parameter in the JSON (`sensitivities`, one object per
//! parameter), equal to the library's `Model::eval_with_sensitivities`, and
//! in the table; refused with `--invert`.

mod common;

use common::{json, model, sdt};

fn matrix(v: &serde_json::Value) -> Vec<Vec<f64>> {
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

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

#[test]
fn eval_prints_the_sensitivities_of_every_parameter() {
    let m = model("sc_two_arrays.toml");
    let out = json(&[
        "eval",
        &m,
        "--set",
        "theta=0.5",
        "--sensitivities",
        "--json",
    ]);
    let loaded = sdt::assembly::load(std::path::Path::new(&m)).unwrap();
    let (sys, ds) = loaded.eval_with_sensitivities(&[("theta", 0.5)]).unwrap();
    assert_eq!(matrix(&out["a"]), rows(sys.a()));
    let list = out["sensitivities"].as_array().unwrap();
    assert_eq!(list.len(), loaded.parameters.len());
    for ((entry, p), d) in list.iter().zip(&loaded.parameters).zip(&ds) {
        assert_eq!(entry["parameter"], p.name());
        for (key, want) in [("a", d.a()), ("b", d.b()), ("c", d.c()), ("d", d.d())] {
            assert_eq!(matrix(&entry[key]), rows(want), "{} {key}", p.name());
        }
    }
    // Without the flag, no such field.
    let plain = json(&["eval", &m, "--json"]);
    assert!(plain.get("sensitivities").is_none());
    // The table names each derivative.
    let text = sdt(&["eval", &m, "--sensitivities"]);
    assert!(text.status.success());
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(
        text.contains("dA/dtheta") && text.contains("dD/dm_hub"),
        "{text}"
    );
    // Not with --invert.
    let arm = model("chaser_arm.toml");
    let refused = sdt(&["eval", &arm, "--invert", "Cm1", "--sensitivities"]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--sensitivities"));
}
