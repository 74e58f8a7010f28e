//! Results that are not finite never come out as a success: the frequency
//! response at the top of the range is the finite `G(jw) ~ D`, not `null`.

mod common;

use common::{json, models};

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    match v {
        serde_json::Value::Array(items) => items.iter().flat_map(numbers).collect(),
        serde_json::Value::Number(x) => vec![x.as_f64().unwrap()],
        other => panic!("not a number: {other}"),
    }
}

/// `sdt freqresp MODEL --w 1e308` printed `null` (NaN) for every entry of
/// the two-array spacecraft, with exit 0. At w = 1e308 rad/s,
/// `G(jw) = D + C B / (jw) + ...` is `D` to far below 1e-100 for every
/// bundled model: the real part is `D` of `sdt eval` to 1e-12 (relative to
/// the largest entry of `D`), the imaginary part below 1e-100.
#[test]
fn the_response_at_1e308_rad_s_is_finite_and_is_d() {
    for m in models() {
        let m = m.to_str().unwrap();
        let r = json(&["freqresp", m, "--w", "1e308", "--json"]);
        let d = numbers(&json(&["eval", m, "--json"])["d"]);
        let (re, im) = (numbers(&r["re"][0]), numbers(&r["im"][0]));
        assert_eq!(re.len(), d.len(), "{m}");
        let scale = d.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
        for ((g, d), i) in re.iter().zip(&d).zip(&im) {
            assert!((g - d).abs() <= 1e-12 * scale, "{m}: {g} vs D = {d}");
            assert!(i.abs() <= 1e-100, "{m}: imaginary part {i}");
        }
    }
}
