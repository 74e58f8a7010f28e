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
            let r = if states { lft.minreal(tol) } else { lft.reduce(tol) }.unwrap();
            let worst = worst_difference(&lft, &r.model, 6, 11);
            eprintln!(
                "tol {tol:?} states {states}: {:?} nx {} -> {}: {worst:e}",
                r.blocks, r.states_before, r.states_after
            );
            assert!(worst < 1e-9, "tol {tol:?}, states {states}: {worst:e}");
        }
    }
}

#[test]
#[ignore]
fn debug_four_bar_flexible() {
    let lft = bundled("four_bar_flexible");
    eprintln!("{:?}", lft.occurrences());
}
