//! The flexible four-bar of the guide (`examples/models/four_bar_flexible.toml`,
//! TUTORIALS.md tutorial 11.3): its size, its angle parameterisation against
//! the same model built at a fixed angle, its static gain against the
//! thin-bar closed form and the rigid four-bar, its in-plane frequencies
//! against the guide's print, and the convergence of its frequencies with
//! the mesh.

use std::path::Path;

use sdt::assembly::{self, Model};
use sdt::linsys::StateSpace;

fn text() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models/four_bar_flexible.toml"),
    )
    .unwrap()
}

fn build(text: &str) -> Model {
    let spec = sdt::spec::ModelSpec::from_toml(text, "m.toml").unwrap();
    assembly::build(&spec, "m.toml", Path::new(".")).unwrap()
}

/// The model with every joint angle fixed at `theta` (no parameter).
fn fixed(theta: f64) -> StateSpace {
    let m = build(&text().replace("angle = \"theta\"", &format!("angle = {theta:e}")));
    assert_eq!(m.lft.delta_size(), 0);
    m.lft.nominal().unwrap()
}

/// Static gain once the slow modes (|lambda| < 1e-3 rad/s) are removed.
fn static_gain(sys: &StateSpace) -> Vec<f64> {
    let fast = sys.remove_slow_modes(1e-3).unwrap().system;
    let g = fast.dcgain().unwrap().matrix().unwrap();
    (0..g.nrows()).map(|i| g[(i, 0)]).collect()
}

/// Natural frequencies (rad/s) of the oscillating poles, ascending.
fn frequencies(sys: &StateSpace) -> Vec<f64> {
    sys.damp()
        .unwrap()
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.wn)
        .collect()
}

const H: f64 = 0.01;
const L1: f64 = 0.75;
const L2: f64 = 1.0;

/// Crank inertia of the parallelogram (bars 1 and 3 turn about their ground
/// pivots, bar 2 translates) with a transverse section inertia `k m h^2 / 12`
/// per bar: `k = 1` for the rigid bars of four_bar.toml, `k = 0` for beams.
fn crank_inertia(k: f64) -> f64 {
    let (m1, m2) = (2700.0 * H * H * L1, 2700.0 * H * H * L2);
    2.0 * m1 * (L1 * L1 / 3.0 + k * H * H / 12.0) + m2 * L1 * L1
}

/// `[thdd1..3, Fx3, Fy3]` per N m of the joint-1 torque, closed form (TUTORIALS.md 11.2).
fn closed_form(theta: f64, k: f64) -> [f64; 5] {
    let i = crank_inertia(k);
    let m3 = 2700.0 * H * H * L1;
    let fy = -m3 * (L1 / 6.0 - k * H * H / (12.0 * L1)) / i;
    [1.0 / i, 1.0 / i, 1.0 / i, -2.0 / (3.0 * theta.tan()), fy]
}

#[test]
fn flexible_four_bar_has_the_guide_size() {
    let m = build(&text());
    // Three beams of 10 clamped modes each: 60 states (the guide's G).
    assert_eq!((m.lft.nx(), m.lft.nu(), m.lft.ny()), (60, 1, 9));
    // The guide's Guxy: tan(theta/4) occurs 32 times; the reduction keeps 24.
    assert_eq!(m.occurrences("theta"), 24);
}

#[test]
fn the_angle_parameter_gives_the_model_built_at_a_fixed_angle() {
    let m = build(&text());
    for degrees in [10.0f64, 45.0, 120.0] {
        let theta = degrees.to_radians();
        let a = m.lft.eval(&[("theta", theta)]).unwrap();
        let b = fixed(theta);
        let w = [1.0, 60.0, 300.0, 3e3];
        let (ga, gb) = (a.freqresp(&w).unwrap(), b.freqresp(&w).unwrap());
        for (x, y) in ga.response.iter().zip(&gb.response) {
            let e = (x - y).norm() / y.norm();
            assert!(e < 1e-10, "{degrees} deg: {e:e}");
        }
    }
}

#[test]
fn static_gain_is_the_thin_bar_one_and_differs_from_the_rigid_by_the_section_inertia() {
    let m = build(&text());
    let rigid = assembly::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models/four_bar.toml"),
    )
    .unwrap();
    // Thin bars: 1 / I = 4.389575 and Fy3 = -1/9 (the guide's 4.3896, -0.1111).
    assert!((1.0 / crank_inertia(0.0) - 4.389575).abs() < 5e-7);
    for degrees in [10.0f64, 45.0, 90.0, 135.0, 170.0] {
        let theta = degrees.to_radians();
        let got = static_gain(&m.lft.eval(&[("theta", theta)]).unwrap());
        let thin = closed_form(theta, 0.0);
        for (k, want) in thin.iter().enumerate() {
            assert!(
                (got[k] - want).abs() <= 1e-9 * want.abs().max(1.0),
                "{degrees} deg, output {k}: {} vs {want}",
                got[k]
            );
        }
        // A pin: no moment, nothing out of the plane.
        for (k, g) in got.iter().enumerate().skip(5) {
            assert!(g.abs() < 1e-9, "{degrees} deg, output {k}: {g}");
        }
        // Against the rigid four-bar, whose bars carry m h^2 / 12 about y
        // and z: the difference is the closed form's, 3.375e-6 kg m^2 of
        // crank inertia (1.48e-5 relative) and 1.1e-5 N per N m on Fy3.
        let d = rigid.lft.eval(&[("theta", theta)]).unwrap().d().clone();
        let rigid_exact = closed_form(theta, 1.0);
        for k in 0..5 {
            let expected = thin[k] - rigid_exact[k];
            let diff = got[k] - d[(k, 0)];
            assert!(
                (diff - expected).abs() < 1e-9,
                "{degrees} deg, output {k}: {diff:e} vs {expected:e}"
            );
        }
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let delta: Vec<f64> = (0..5).map(|k| got[k] - d[(k, 0)]).collect();
        let rel = norm(&delta) / norm(&(0..5).map(|k| d[(k, 0)]).collect::<Vec<_>>());
        let rel_exact = norm(&(0..5).map(|k| thin[k] - rigid_exact[k]).collect::<Vec<_>>())
            / norm(&rigid_exact);
        assert!(
            (rel - rel_exact).abs() < 1e-9,
            "{degrees} deg: {rel:e} vs {rel_exact:e}"
        );
    }
    // The crank inertias differ by the two rotating bars' m1 h^2 / 12.
    let di = crank_inertia(1.0) - crank_inertia(0.0);
    assert!((di - 3.375e-6).abs() < 1e-15, "{di:e}");
}

/// The guide's in-plane pairs at theta = pi/4 (TUTORIALS.md 11.3, Gxy),
/// 3 significant digits.
const GUIDE_IN_PLANE: [f64; 15] = [
    166.0, 258.0, 310.0, 582.0, 1.03e3, 1.09e3, 2.02e3, 3.41e3, 3.57e3, 3.95e3, 6.96e3, 7.29e3,
    1.05e4, 1.08e4, 1.59e4,
];

#[test]
fn in_plane_frequencies_are_the_guide_ones_and_converge_with_the_mesh() {
    let w = frequencies(&fixed(std::f64::consts::FRAC_PI_4));
    assert_eq!(w.len(), 30);
    // Every printed in-plane pair is one of the model's, to the print's
    // 3 digits (the other 15 are out of the plane, where the guide's link 3
    // also holds z, rx, ry at C3 and the pin here does not).
    for g in GUIDE_IN_PLANE {
        let best = w
            .iter()
            .map(|x| (x / g - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 5e-3 / (g / 10f64.powf(g.log10().floor())),
            "{g}: {best:e}"
        );
    }
    // Four quintic elements per bar, 20 modes each: bending converges
    // from above (SUPERELEMENTS.md 2.7 check 5: 5.6e-3 for the second
    // clamped mode at one element), torsion by 10.27 % at one element. The
    // six lowest in-plane pairs move by less than 1 %, the 13 lowest pairs
    // (out-of-plane ones mix torsion) by less than 7 %.
    let theta = format!("angle = {:e}", std::f64::consts::FRAC_PI_4);
    let fine = build(
        &text()
            .replace(
                "damping = 0.001",
                "damping = 0.001\nelements = 4\nmodes = 20",
            )
            .replace("angle = \"theta\"", &theta),
    );
    assert_eq!(fine.lft.nx(), 120);
    let wf = frequencies(&fine.lft.nominal().unwrap());
    for g in &GUIDE_IN_PLANE[..6] {
        let coarse = w
            .iter()
            .copied()
            .min_by(|a, b| (a - g).abs().total_cmp(&(b - g).abs()))
            .unwrap();
        let best = wf
            .iter()
            .map(|x| (x / coarse - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-2, "{coarse}: {best:e}");
    }
    for (a, b) in w.iter().zip(&wf).take(13) {
        assert!((a / b - 1.0).abs() < 0.07, "{a} vs {b}");
    }
}

/// The minimal realisation at theta = pi/4 keeps exactly the 15 in-plane
/// pairs (the guide's `Gxy`, 30 states): the 15 out-of-plane pairs are
/// exactly uncoupled from the in-plane torque and removed, although the
/// model's `|A|` is 2.5e8 (a 16 kHz mode) next to couplings of order 1,
/// which a rank tolerance relative to the unbalanced model drowned.
#[test]
fn minimal_realisation_keeps_the_in_plane_modes() {
    let g = fixed(std::f64::consts::FRAC_PI_4);
    let m = g.minreal(None).unwrap();
    assert_eq!(m.system.nx(), 30);
    let kept = frequencies(&m.system);
    assert_eq!(kept.len(), 15);
    for (w, guide) in kept.iter().zip(GUIDE_IN_PLANE) {
        assert!((w / guide - 1.0).abs() < 5e-3, "{w} vs {guide}");
    }
    // The transfer is unchanged.
    let w = [10.0, 200.0, 3000.0];
    let (full, reduced) = (g.freqresp(&w).unwrap(), m.system.freqresp(&w).unwrap());
    for (a, b) in full.response.iter().zip(&reduced.response) {
        let err = (a - b).iter().map(|z| z.norm()).fold(0.0, f64::max);
        let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(err <= 1e-8 * scale, "{err:e} of {scale:e}");
    }
}
