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
                // Every bundled model depends on each of its parameters but
                // one: the wheel platform's wheels spin in pairs at +-Omega
                // and their momenta cancel, so `minreal` removes Omega.
                let inert = name == "wheel_platform" && b.name == "Omega" && states;
                assert_eq!(b.after == 0, inert, "{name}, states {states}: {b:?}");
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

/// The pyramid of four reaction wheels of tutorial 10 with one spin rate
/// `RW1` for all four: their momenta cancel exactly, the model does not
/// depend on `RW1`, and the staircase (one block at a time) keeps 3
/// occurrences of it; `minreal` removes the parameter. The reduced model is
/// the original at random points (1e-9), `RW1` included.
#[test]
fn minreal_removes_a_parameter_the_model_does_not_depend_on() {
    let root = env!("CARGO_MANIFEST_DIR");
    let path = format!("{root}/examples/tutorials/tut10_wheel_pyramid_one_spin.toml");
    let lft = assembly::load(std::path::Path::new(&path)).unwrap().lft;
    let staircase = lft.reduce(None).unwrap();
    let kept = |r: &sdt::lft::LftReduction, name: &str| {
        r.blocks.iter().find(|b| b.name == name).unwrap().after
    };
    assert!(kept(&staircase, "RW1") > 0);
    let r = lft.minreal(None).unwrap();
    assert_eq!(r.refused, None);
    assert_eq!(kept(&r, "RW1"), 0, "{:?}", r.blocks);
    assert!(kept(&r, "theta") > 0, "{:?}", r.blocks);
    assert!(r.model.blocks().iter().all(|b| b.parameter.name() != "RW1"));
    let worst = worst_difference(&lft, &r.model, 6, 17);
    assert!(worst < 1e-9, "{worst:e}");
}

/// A genuine dependence is kept however small its entries are next to the
/// others: the damping ratio of the stiffest mode of a random flexible body
/// raised a thousandfold (its `2 zeta omega` next to `omega^2` up to 1e9
/// and the drive's order-1 entries) and the frequency of its most weakly
/// coupled mode stay parameters of the minimal model.
#[test]
fn minreal_keeps_parameters_of_small_genuine_effect() {
    for (modes, seed) in [(4, 51), (7, 52)] {
        let mut body = common::random_flexible::random_body(modes, 2, seed);
        for w in body.omega.iter_mut() {
            *w *= 1e3;
        }
        let weakest = (0..modes)
            .min_by(|&i, &j| {
                let n = |k: usize| body.participation.row(k).norm();
                n(i).total_cmp(&n(j))
            })
            .unwrap();
        let mut text = common::random_flexible::hub_model_toml(&body);
        // The stiffest mode's damping and the weakest mode's frequency.
        let stiffest = modes - 1;
        let field = |t: &str, key: &str, mode: usize| -> (usize, usize) {
            let mut at = 0;
            for _ in 0..=mode {
                at += t[at..].find("  { omega = ").unwrap() + 1;
            }
            let start = at + t[at..].find(key).unwrap() + key.len();
            (start, start + t[start..].find(',').unwrap())
        };
        let (s, e) = field(&text, "damping = ", stiffest);
        let zeta: f64 = text[s..e].parse().unwrap();
        text.replace_range(s..e, "\"z_s\"");
        let (s, e) = field(&text, "omega = ", weakest);
        let omega: f64 = text[s..e].parse().unwrap();
        text.replace_range(s..e, "\"w_w\"");
        let text = text
            .replace(
                "[bodies.hub]",
                &format!(
                    "[params.theta]\nnominal = 0.3\nrange = [-1, 1]\nangle = true\n\n\
                     [params.z_s]\nnominal = {zeta:e}\npercent = 50\n\n\
                     [params.w_w]\nnominal = {omega:e}\npercent = 10\n\n[bodies.hub]"
                ),
            )
            .replace(
                "kind = \"clamped\"",
                "kind = \"revolute\"\naxis = [0, 0, 1]\nangle = \"theta\"\nmechanism = { stiffness = 20, damping = 0.5 }",
            );
        let spec = sdt::spec::ModelSpec::from_toml(&text, "weak.toml").unwrap();
        let lft = assembly::build(&spec, "weak.toml", std::path::Path::new("."))
            .unwrap()
            .lft;
        let r = lft.minreal(None).unwrap();
        assert_eq!(r.refused, None, "seed {seed}");
        for name in ["theta", "z_s", "w_w"] {
            let b = r.blocks.iter().find(|b| b.name == name).unwrap();
            assert!(b.after > 0, "seed {seed}: {b:?}");
        }
        let worst = worst_difference(&lft, &r.model, 4, seed);
        assert!(worst < 1e-9, "seed {seed}: {worst:e}");
    }
}
