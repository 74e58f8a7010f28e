//! Tutorial 9 of the SDTlib guide: a solar array of three panels (SA_3pannels).
//!
//! The guide builds three identical 1 m x 1 m x 0.01 m plates (density
//! 474 kg/m^3, 4.74 kg each) in a row: panel 1 hangs from the spacecraft at
//! P1 = (0, 0.5, 0), panels 2 and 3 each from two hinge points of the panel
//! before, so the array holds two closed kinematic chains. It prints the
//! direct model's static gain `-dcgain(M_SA)` against the rigid 3 m x 1 m
//! plate `D_SA_P1`, the 108 poles (12 of them near zero, 48 flexible pairs),
//! and removes the 12 slow ones with `red_slow(M_SA, 0.9)`, leaving 96
//! states.
//!
//! sdt loads the bundled model `examples/models/three_panel_array.toml`
//! (the plate superelement of SUPERELEMENTS.md section 3, 18 modes per
//! panel; hinges at y = 0.25 and 0.75, a clamped joint at the first and a
//! rigid closure on z, rx, ry at the second). The model is the inverse
//! model at P1 (wrench in, acceleration out); `remove_slow_modes(0.9)` is
//! `red_slow`; the inverse of its static gain is `D_SA_P1`, checked against
//! the exact rigid values including the plate thickness (the guide's
//! reference omits it: 1.1851185 and 42.6601185 instead of 1.185 and 42.66).
//! The direct model (all six channels inverted with `invio`) has the
//! clamped-at-P1 frequencies as poles.
//!
//! Data the guide lost: the plates' Young's modulus, Poisson ratio and
//! damping, and the hinge positions. The bundled model uses E = 70 GPa,
//! nu = 0.35, damping 0.001 and hinges at y = 0.25, 0.75; the copy
//! `examples/tutorials/tut09_three_panels_fitted.toml` has E = 44.03 GPa,
//! the modulus that reproduces the guide's first printed frequencies.
//!
//! Run: `cargo run --release --example tutorial09_three_panels`

use std::path::Path;

#[path = "tutorials/report.rs"]
mod report;
use report::Report;

use nalgebra::DMatrix;
use sdt::assembly;
use sdt::linsys::StateSpace;

fn main() {
    report::main_with(run)
}

/// The guide's 48 printed flexible frequencies of `damp(M_SA)`, rad/s.
const GUIDE_FREQUENCIES: [&str; 48] = [
    "10.4", "57.6", "66.5", "184", "186", "335", "355", "520", "526", "658", "721", "761", "796",
    "999", "1.02e3", "1.04e3", "1.36e3", "1.37e3", "1.41e3", "1.79e3", "1.87e3", "1.89e3",
    "2.11e3", "2.29e3", "2.38e3", "2.49e3", "2.65e3", "2.92e3", "3.00e3", "3.31e3", "3.69e3",
    "3.80e3", "4.19e3", "4.38e3", "4.68e3", "4.94e3", "5.21e3", "5.83e3", "6.45e3", "6.57e3",
    "6.62e3", "6.77e3", "6.99e3", "7.61e3", "9.73e3", "1.06e4", "1.08e4", "1.29e4",
];

/// A numerical failure of this tutorial.
fn failure(reason: &str) -> sdt::Error {
    sdt::Error::Numerical {
        context: "tutorial 9".to_string(),
        reason: reason.to_string(),
    }
}

/// The first clause of an error message (up to the pole list).
fn first_clause(message: &str) -> String {
    message.split(':').take(2).collect::<Vec<_>>().join(":")
}

/// The flexible frequencies (rad/s, ascending) of the direct model of
/// `sys`: its poles once all six channels at P1 are inverted.
fn clamped_frequencies(sys: &StateSpace) -> sdt::Result<Vec<f64>> {
    let direct = sys.invio(&[0, 1, 2, 3, 4, 5])?;
    let mut w: Vec<f64> = direct
        .damp()?
        .iter()
        .filter(|p| p.im > 0.0 && p.wn > 1.0)
        .map(|p| p.wn)
        .collect();
    w.sort_by(f64::total_cmp);
    Ok(w)
}

/// Tutorial 9: the three-panel array's size, slow eigenvalues, static gain
/// and flexible frequencies, against the guide and the exact rigid plate.
pub fn run() -> sdt::Result<Report> {
    let mut r = Report::new("Tutorial 9: solar array of three panels (SA_3pannels)");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = assembly::load(&root.join("examples/models/three_panel_array.toml"))?;
    r.text("model examples/models/three_panel_array.toml: three 1 m x 1 m x 0.01 m plates, density 474 kg/m^3,");
    r.text("  E = 70 GPa, nu = 0.35, damping 0.001 (lost in the guide), hinges at y = 0.25 (clamped joint)");
    r.text("  and y = 0.75 (rigid closure on z, rx, ry); free at P1 (inverse model: wrench in, acceleration out)");
    let sys = model.lft.nominal()?;
    r.count(
        "states (3 panels x 18 modes x 2)",
        sys.nx(),
        108,
        "guide: 108 poles",
    );
    r.count("inputs (wrench at P1)", sys.nu(), 6, "6");
    r.count("outputs (acceleration at P1)", sys.ny(), 6, "6");

    // The slow eigenvalues: two per closed direction and closing panel.
    let poles = sys.poles()?;
    let slow: Vec<f64> = poles
        .iter()
        .map(|p| p.norm())
        .filter(|&m| m < 0.9)
        .collect();
    r.count(
        "eigenvalues with |lambda| < 0.9 rad/s",
        slow.len(),
        12,
        "2 closures x 3 directions (z, rx, ry) x 2",
    );
    let largest_slow = slow.iter().copied().fold(0.0, f64::max);
    r.text(format!(
        "  their largest modulus: {largest_slow:.3e} rad/s (the guide's MATLAB model: up to 1.24e-3 rad/s;"
    ));
    r.text("  exact constraint modes are at 0, sdt's are rounding away from it)");
    let minimal = sys.minreal(None)?;
    r.count(
        "minimal realisation: states removed",
        minimal.removed,
        12,
        "the constraint-drift modes, unobservable and uncontrollable from P1",
    );
    r.text("  (the guide's minreal removes 1 of them: its drift modes are rounded away from 0 to 1e-3;");
    r.text("  sdt's minimal realisation already removes all 12)");

    // red_slow(M_SA, 0.9).
    let fast = sys.remove_slow_modes(0.9)?;
    r.count("red_slow: states removed", fast.removed, 12, "guide: 12");
    r.count("red_slow: states left", fast.system.nx(), 96, "guide: 96");

    // The static gain of the fast part is inv(D_SA_P1).
    let gain = fast
        .system
        .dcgain()?
        .matrix()
        .ok_or_else(|| failure("the fast part has an integrator"))?;
    let d = gain
        .try_inverse()
        .ok_or_else(|| failure("singular static gain"))?;
    // The rigid 3 m x 1 m x 0.01 m plate at P1, by hand.
    let (m, big_l, l, h): (f64, f64, f64, f64) = (3.0 * 474.0 * 0.01, 3.0, 1.0, 0.01);
    let jxx = m / 12.0 * (l * l + h * h);
    let jyy = m / 12.0 * (big_l * big_l + h * h) + m * (big_l / 2.0).powi(2);
    let jzz = m / 12.0 * (big_l * big_l + l * l) + m * (big_l / 2.0).powi(2);
    let first = m * big_l / 2.0;
    r.text("-dcgain(M_SA) = D_SA_P1 = inv(dcgain of the inverse model without its slow modes):");
    for i in 0..6 {
        r.text(format!(
            "  {}",
            (0..6)
                .map(|k| format!("{:10.4}", d[(i, k)]))
                .collect::<Vec<_>>()
                .join(" ")
        ));
    }
    let entries: [(usize, usize, f64, &'static str, &'static str); 6] = [
        (0, 0, m, "14.22", "M = 3 x 474 x 0.01"),
        (3, 3, jxx, "1.1851", "(M/12)(l^2 + h^2)"),
        (4, 4, jyy, "42.6601", "(M/12)(L^2 + h^2) + M (L/2)^2"),
        (5, 5, jzz, "43.845", "(M/12)(L^2 + l^2) + M (L/2)^2"),
        (1, 5, first, "21.33", "M L / 2"),
        (2, 4, -first, "-21.33", "-M L / 2"),
    ];
    for (i, k, exact, printed, how) in entries {
        let q = format!("D_SA_P1({},{}) [kg, kg m, kg m^2]", i + 1, k + 1);
        r.guide(q.clone(), d[(i, k)], printed);
        // 1e-8 relative: the static gain of the fast part inverts a state
        // matrix with modes from 10 to 1.3e4 rad/s next to the removed
        // constraint-drift modes at 1e-4 rad/s; its rounding is a few 1e-9.
        r.exact(q, d[(i, k)], exact, 1e-8 * exact.abs(), how);
    }
    // Every other entry is zero; the matrix is symmetric.
    let mut pattern = DMatrix::zeros(6, 6);
    for (i, k, exact, _, _) in entries {
        pattern[(i, k)] = exact;
        pattern[(k, i)] = exact;
    }
    pattern[(1, 1)] = m;
    pattern[(2, 2)] = m;
    let other = (&d - &pattern).amax();
    r.exact(
        "largest deviation from the rigid plate's D_SA_P1",
        other,
        0.0,
        2e-9 * jzz,
        "the rigid plate by hand; 2e-9 of the largest entry",
    );
    r.text(
        "  (the guide's reference omits the thickness: 1.185 and 42.66; sdt's plate includes it,",
    );
    r.text("  as the guide's own -dcgain(M_SA) does: 1.1851 and 42.6601)");

    // The flexible frequencies: the clamped-at-P1 modes.
    let w70 = clamped_frequencies(&sys)?;
    r.count(
        "flexible pairs of the direct model",
        w70.len(),
        48,
        "guide: 48",
    );
    r.text(format!(
        "E = 70 GPa: first frequencies {} rad/s",
        w70.iter()
            .take(8)
            .map(|w| format!("{w:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    r.guide(
        "first flexible frequency, E = 70 GPa [rad/s]",
        w70[0],
        "13.1404",
    );

    let fitted = assembly::load(&root.join("examples/tutorials/tut09_three_panels_fitted.toml"))?;
    let w44 = clamped_frequencies(&fitted.lft.nominal()?)?;
    r.count("flexible pairs, E = 44.03 GPa", w44.len(), 48, "guide: 48");
    let scale = (44.03f64 / 70.0).sqrt();
    let worst_scaling = w70
        .iter()
        .zip(&w44)
        .map(|(a, b)| (b / (a * scale) - 1.0).abs())
        .fold(0.0, f64::max);
    r.exact(
        "largest |w(44.03 GPa) / (w(70 GPa) sqrt(44.03/70)) - 1|",
        worst_scaling,
        0.0,
        1e-8,
        "plate frequencies scale as sqrt(E)",
    );
    let first16 = w44
        .iter()
        .zip(GUIDE_FREQUENCIES)
        .take(16)
        .map(|(w, printed)| (w / report::printed_value(printed).0 - 1.0).abs())
        .fold(0.0, f64::max);
    r.exact(
        "first 16 frequencies, E = 44.03 GPa: largest |w / w_guide - 1|",
        first16,
        0.0,
        2.5e-3,
        "the guide's 3-digit print, E fitted (SUPERELEMENTS.md 3.8 check 7)",
    );
    // The guide's balanced truncation to 20 states (10 modes).
    match fast.system.balanced_truncation_keeping_unstable(20) {
        Ok(bt) => r.text(format!(
            "balanced truncation to 20 states: error bound {:.3e}",
            bt.error_bound
        )),
        Err(e) => {
            r.text("balanced truncation to 20 states (the guide's, plotted): not reproduced; sdt refuses");
            r.text(format!(
                "  it with this damping (0.001): {}",
                first_clause(&e.to_string())
            ));
        }
    }
    r.text(
        "E = 44.03 GPa (fitted) against the guide's damp(M_SA), rad/s (the fit is on the first 16;",
    );
    r.text(
        "  the higher modes depart by up to 9 %: the guide's hinge layout is lost, and its damping",
    );
    r.text("  ratios vary where this model has 0.001 for all modes):");
    for (k, (w, printed)) in w44.iter().zip(GUIDE_FREQUENCIES).enumerate() {
        let (reference, _) = report::printed_value(printed);
        r.text(format!(
            "  mode {:2}: sdt {:10.4}   guide {:>7}   ({:+.2} %)",
            k + 1,
            w,
            printed,
            100.0 * (w / reference - 1.0)
        ));
    }
    Ok(r)
}
