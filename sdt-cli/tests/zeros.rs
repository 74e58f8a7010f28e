//! `sdt zeros` against independent facts: the zeros of the hub wrench to hub
//! acceleration channels of a free hub carrying a flexible appendage are the
//! modes of the appendage clamped at its parent point (the hub held fixed),
//! i.e. the roots of `s^2 + 2 xi omega s + omega^2` of its modes.

mod common;

use common::{json, model, sdt, text};
use rand::{Rng, SeedableRng};

/// A free hub with one flexible appendage clamped at an offset point, with
/// random modes (seeded); returns the model text and the modes `(omega, xi)`.
fn hub_with_appendage(seed: u64) -> (String, Vec<(f64, f64)>) {
    let mut r = rand::rngs::StdRng::seed_from_u64(seed);
    let xi: f64 = r.gen_range(0.002..0.05);
    let mut omega: Vec<f64> = (0..4).map(|_| r.gen_range(1.0..60.0)).collect();
    omega.sort_by(f64::total_cmp);
    let mut modes = String::new();
    for w in &omega {
        // Small participations keep the residual mass positive definite
        // (the appendage's rigid mass at P is diag(12, 12, 12, 7, 4, 7) plus couplings).
        let l: Vec<String> = (0..6)
            .map(|_| format!("{:.4}", r.gen_range(-0.4..0.4)))
            .collect();
        modes.push_str(&format!(
            "  {{ omega = {w:.6}, participation = [{}] }},\n",
            l.join(", ")
        ));
    }
    let text = format!(
        r#"name = "hub_appendage"
[bodies.hub]
kind = "rigid"
mass = 500
inertia = [[60, 0, 0], [0, 45, 0], [0, 0, 70]]
com = [0.05, 0, 0]
points = {{ A = [0.3, 1, -0.2], B = [0, 0, 0] }}

[bodies.app]
kind = "flexible"
mass = 12
inertia = [[4, 0, 0], [0, 1, 0], [0, 0, 4]]
com = [0, 0.5, 0]
points = {{ P = [0, 0, 0] }}
damping = {xi:.6}
modes = [
{modes}]

[joints.j]
kind = "clamped"
parent = "hub.A"
child = "app.P"
orientation = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]

[base]
body = "hub"
point = "B"
free = true

[[inputs]]
name = "W"
wrench = "hub.B"

[[outputs]]
name = "A"
accel = "hub.B"
"#
    );
    // The file holds the rounded values.
    let omega = omega
        .iter()
        .map(|w| (w * 1e6).round() / 1e6)
        .collect::<Vec<_>>();
    let xi = (xi * 1e6).round() / 1e6;
    (text, omega.into_iter().map(|w| (w, xi)).collect())
}

fn zeros_of(v: &serde_json::Value) -> Vec<(f64, f64)> {
    v["zeros"]
        .as_array()
        .unwrap()
        .iter()
        .map(|z| (z["re"].as_f64().unwrap(), z["im"].as_f64().unwrap()))
        .collect()
}

#[test]
fn hub_wrench_to_hub_acceleration_zeros_are_the_clamped_appendage_modes() {
    let dir = std::env::temp_dir().join(format!("sdt-zeros-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for seed in [1, 2, 3] {
        let (toml, modes) = hub_with_appendage(seed);
        let path = dir.join(format!("hub{seed}.toml"));
        std::fs::write(&path, toml).unwrap();
        let z = zeros_of(&json(&["zeros", path.to_str().unwrap(), "--json"]));
        // s = -xi w +- j w sqrt(1 - xi^2) for each mode.
        let mut expected: Vec<(f64, f64)> = modes
            .iter()
            .flat_map(|&(w, xi)| {
                let im = w * (1.0 - xi * xi).sqrt();
                [(-xi * w, -im), (-xi * w, im)]
            })
            .collect();
        expected.sort_by(|a, b| a.1.abs().total_cmp(&b.1.abs()).then(a.1.total_cmp(&b.1)));
        assert_eq!(z.len(), expected.len(), "seed {seed}: {z:?}");
        for (got, want) in z.iter().zip(&expected) {
            let err = ((got.0 - want.0).powi(2) + (got.1 - want.1).powi(2)).sqrt();
            let size = (want.0 * want.0 + want.1 * want.1).sqrt();
            assert!(err < 1e-9 * size, "seed {seed}: {got:?} vs {want:?}");
        }
    }
}

#[test]
fn zeros_of_one_channel_pair_and_errors() {
    let m = model("sc_two_arrays.toml");
    // The pair Xdd_B(4) <- W_B(4): a SISO zero set, conjugate pairs.
    let z = zeros_of(&json(&["zeros", &m, "--io", "4:4", "--json"]));
    assert!(!z.is_empty() && z.len() % 2 == 0, "{z:?}");
    for pair in z.chunks(2) {
        assert!((pair[0].0 - pair[1].0).abs() <= 1e-12 * pair[0].0.abs().max(1.0));
        assert!((pair[0].1 + pair[1].1).abs() <= 1e-9 * pair[0].1.abs().max(1.0));
    }
    let table = text(&sdt(&["zeros", &m, "--io", "4:4"]).stdout);
    assert!(
        table.contains("transmission zeros (1 outputs x 1 inputs)"),
        "{table}"
    );
    let bad = sdt(&["zeros", &m, "--io", "99:1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        text(&bad.stderr).contains("--io 99"),
        "{}",
        text(&bad.stderr)
    );
}
