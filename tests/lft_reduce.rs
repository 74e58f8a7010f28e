//! The Delta reduction of an assembled model (`Lft::reduce`,
//! `Lft::minreal`) changes nothing beyond rounding: at random parameter
//! points and frequencies the reduced model's response is the original's
//! (1e-9 normwise relative), on every bundled model and on random flexible
//! bodies on a revolute drive.

mod common;

use common::rng;
use sdt::assembly;
use sdt::lft::Lft;

/// Frequencies, rad/s: below, among and above the modes of the bundled models.
const W: [f64; 6] = [0.03, 0.9, 7.0, 45.0, 300.0, 4000.0];

/// Largest normwise relative difference of the frequency responses of the
/// two LFTs at `points` random parameter points, over [`W`].
fn worst_difference(full: &Lft, reduced: &Lft, points: usize, seed: u64) -> f64 {
    let mut r = rng(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..points {
        let (values, g) = full.sample(&mut r).unwrap();
        let kept: Vec<(&str, f64)> = values
            .iter()
            .filter(|(n, _)| reduced.blocks().iter().any(|b| b.parameter.name() == n))
            .map(|(n, v)| (n.as_str(), *v))
            .collect();
        let h = reduced.eval(&kept).unwrap();
        let (a, b) = (g.freqresp(&W).unwrap(), h.freqresp(&W).unwrap());
        for (x, y) in a.response.iter().zip(&b.response) {
            worst = worst.max((x - y).norm() / x.norm());
        }
    }
    worst
}

fn bundled(name: &str) -> Lft {
    let root = env!("CARGO_MANIFEST_DIR");
    let path = format!("{root}/examples/models/{name}.toml");
    assembly::load(std::path::Path::new(&path)).unwrap().lft
}

#[test]
fn the_nastran_rod_keeps_its_response_through_the_reduction() {
    let lft = bundled("sc_nastran_rod");
    for tol in [None, Some(1e-12), Some(1e-14)] {
        for states in [false, true] {
            let r = if states {
                lft.minreal(tol)
            } else {
                lft.reduce(tol)
            }
            .unwrap();
            let worst = worst_difference(&lft, &r.model, 6, 11);
            eprintln!(
                "tol {tol:?} states {states}: {:?} nx {} -> {}: {worst:e}",
                r.blocks, r.states_before, r.states_after
            );
            assert!(worst < 1e-9, "tol {tol:?}, states {states}: {worst:e}");
        }
    }
}

/// Every bundled model, reduced again after its assembly (Delta channels
/// and, for `minreal`, states): the occurrences do not grow and the
/// response is the original's at random parameter points.
#[test]
fn bundled_models_keep_their_response_through_the_reduction() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut names: Vec<String> = std::fs::read_dir(format!("{root}/examples/models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() >= 10);
    for name in &names {
        let lft = bundled(name);
        for states in [false, true] {
            let r = if states {
                lft.minreal(None)
            } else {
                lft.reduce(None)
            }
            .unwrap();
            assert_eq!(r.refused, None, "{name}");
            for b in &r.blocks {
                assert!(b.after <= b.before, "{name}: {b:?}");
            }
            let worst = worst_difference(&lft, &r.model, 4, 5);
            // Removing states that are unobservable only to rounding (the
            // antisymmetric modes of two identical arrays) costs digits in
            // any kernel: the tolerance is 3e-9 or four times the error of
            // the independent state reduction `Lft::minreal_states` (on
            // sc_ten_mode_arrays, which both reduce from 44 to 32 states,
            // this staircase is 1.4e-9 off; the modal stage of
            // `minreal_states` is more accurate than its former staircase,
            // 5.6e-10, so its error no longer sets the bound).
            let tol = if states && r.states_after < r.states_before {
                let other = lft.minreal_states(None).unwrap();
                assert_eq!(other.model.nx(), r.states_after, "{name}");
                let other_worst = worst_difference(&lft, &other.model, 4, 5);
                eprintln!("{name}: minreal_states {other_worst:e}");
                3e-9f64.max(4.0 * other_worst)
            } else {
                1e-9
            };
            eprintln!(
                "{name} states {states}: nx {} -> {}, {:?} -> {:?}: {worst:e} (tolerance {tol:e})",
                r.states_before,
                r.states_after,
                lft.occurrences(),
                r.model.occurrences()
            );
            assert!(worst < tol, "{name}, states {states}: {worst:e}");
        }
    }
}

/// A random flexible body (tests/common/random_flexible.rs) on a revolute
/// drive of angle `theta` at a free hub, its frequencies as drawn (1 to 30
/// rad/s) and raised a thousandfold (omega^2 up to 1e9 s^-2 next to the
/// drive's order-1 entries).
fn random_drive_model(modes: usize, seed: u64, stiffen: f64) -> Lft {
    let mut body = common::random_flexible::random_body(modes, 2, seed);
    for w in body.omega.iter_mut() {
        *w *= stiffen;
    }
    let text = common::random_flexible::hub_model_toml(&body)
        .replace(
            "[bodies.hub]",
            "[params.theta]\nnominal = 0.3\nrange = [-1, 1]\nangle = true\n\n[bodies.hub]",
        )
        .replace(
            "kind = \"clamped\"",
            "kind = \"revolute\"\naxis = [0, 0, 1]\nangle = \"theta\"\nmechanism = { stiffness = 20, damping = 0.5 }",
        );
    let spec = sdt::spec::ModelSpec::from_toml(&text, "flex_hub.toml").unwrap();
    assembly::build(&spec, "flex_hub.toml", std::path::Path::new("."))
        .unwrap()
        .lft
}

#[test]
fn random_flexible_drives_keep_their_response_through_the_reduction() {
    for (modes, seed) in [(3, 41), (6, 42), (10, 43)] {
        for stiffen in [1.0, 1e3] {
            let lft = random_drive_model(modes, seed, stiffen);
            for states in [false, true] {
                let r = if states {
                    lft.minreal(None)
                } else {
                    lft.reduce(None)
                }
                .unwrap();
                let worst = worst_difference(&lft, &r.model, 4, seed);
                eprintln!(
                    "modes {modes} seed {seed} x{stiffen} states {states}: nx {} -> {}, {:?} -> {:?}: {worst:e}",
                    r.states_before,
                    r.states_after,
                    lft.occurrences(),
                    r.model.occurrences()
                );
                assert!(
                    worst < 1e-9,
                    "modes {modes}, seed {seed}, x{stiffen}, states {states}: {worst:e}"
                );
            }
        }
    }
}

/// A rank tolerance far above rounding (1e-3, 1e-2) makes the staircase
/// cut genuine couplings of the NASTRAN rod; the guard sees the response
/// change and returns the model unreduced, saying why.
#[test]
fn a_reduction_that_changes_the_response_is_refused() {
    let lft = bundled("sc_nastran_rod");
    for tol in [1e-3, 1e-2] {
        let r = lft.minreal(Some(tol)).unwrap();
        eprintln!("tol {tol:e}: {:?} {:?}", r.refused, r.model.occurrences());
        let reason = r.refused.expect("the cut is refused");
        assert!(reason.contains("differs"), "{reason}");
        assert_eq!(r.model.occurrences(), lft.occurrences());
        assert_eq!(r.states_after, lft.nx());
        assert!(worst_difference(&lft, &r.model, 2, 3) < 1e-13);
    }
}
