//! Tutorial 10 of the SDTlib guide: on-board angular momentum (SingleWheel,
//! SCwith1SA_RWs).
//!
//! 10.2: the guide puts one balanced wheel on a rigid body, spinning about
//! z, and prints the gyroscopic (nutation) mode at 0.183 rad/s of the model
//! from the three torques to the angular rate; minimal realisation removes
//! the wheel's two states. 10.3: four reaction wheels in a pyramid on
//! tutorial 2's main body with one rotating array; the spin rates RW1..RW4
//! are parameters (2 occurrences each), minimal realisation of the
//! parameter-varying model removes the wheel states, and the model is
//! plotted at (RW1..RW4) = (-1000, -1000, 1000, 1000) rad/s. With all
//! wheels at one spin rate the guide's `simplify` keeps 2 occurrences of RW1.
//!
//! sdt builds the models from `examples/tutorials/tut10_*.toml` (wheel
//! bodies, a `force` input on the three rotations, a `rate` output); its
//! rate output is the 6-vector twist (6 integrators), of which the example
//! selects the angular part. The LFT minimal realisation (`Lft::minreal`:
//! states and occurrences) removes the wheel states and the linear-rate
//! integrators for every parameter value (checked against the full model
//! at the guide's extreme spins); the total momentum is recovered from the
//! model's low-frequency response and checked against the guide's wheel
//! data. With one spin rate for all wheels the momentum cancels exactly:
//! the model does not depend on RW1 (checked); the guide's `simplify`
//! keeps 2 occurrences of it, sdt's `Lft::minreal` removes the parameter
//! (the staircase alone keeps 3: the cancellation is in the sum of the
//! four wheels' loops, which `minreal`'s test of each parameter sees).
//!
//! Data the guide lost (stated in the model files): 10.2's body and wheel
//! (a total inertia diag(75, 40, 80) kg m^2 and h = 10 N m s on z, the data
//! the guide's print is consistent with); 10.3's main body and array
//! (tutorial 3's main body, the array of `examples/models/sc_two_arrays.toml`).
//!
//! Run: `cargo run --release --example tutorial10_wheels`

use std::path::Path;

#[path = "tutorials/report.rs"]
mod report;
use report::Report;

use nalgebra::{Complex, DMatrix, Vector3};
use sdt::assembly;
use sdt::lft::Lft;
use sdt::linsys::StateSpace;

fn main() {
    report::main_with(run)
}

/// A numerical failure of this tutorial.
fn failure(reason: &str) -> sdt::Error {
    sdt::Error::Numerical {
        context: "tutorial 10".to_string(),
        reason: reason.to_string(),
    }
}

/// The frequency response of `sys` at `w` (rad/s), as a complex matrix.
fn response(sys: &StateSpace, w: f64) -> sdt::Result<DMatrix<Complex<f64>>> {
    let fr = sys.freqresp(&[w])?;
    fr.response
        .into_iter()
        .next()
        .ok_or_else(|| failure("empty frequency response"))
}

/// The angular part (outputs 4..6 of the rate twist) of a model.
fn angular(lft: &Lft) -> sdt::Result<Lft> {
    lft.select(&[0, 1, 2], &[3, 4, 5])
}

/// Tutorial 10: the single wheel's gyroscopic mode and the wheel pyramid.
pub fn run() -> sdt::Result<Report> {
    let mut r = Report::new("Tutorial 10: on-board angular momentum (SingleWheel, SCwith1SA_RWs)");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials");
    single_wheel(&mut r, &dir)?;
    pyramid(&mut r, &dir)?;
    Ok(r)
}

/// 10.2: one wheel on a rigid body.
fn single_wheel(r: &mut Report, dir: &Path) -> sdt::Result<()> {
    r.text("10.2 single wheel (tut10_single_wheel.toml): body and wheel together diag(75, 40, 80) kg m^2,");
    r.text("  wheel axial inertia 0.1 kg m^2 at 100 rad/s about z: h = 10 N m s (the guide lost its data)");
    let model = assembly::load(&dir.join("tut10_single_wheel.toml"))?;
    let (ix, iy, iz, h): (f64, f64, f64, f64) = (75.0, 40.0, 80.0, 10.0);
    let full = model.lft.nominal()?;
    r.count(
        "states (6 rate integrators + 2 wheel states)",
        full.nx(),
        8,
        "sdt's rate output is the 6-vector twist",
    );
    let g = angular(&model.lft)?.nominal()?;
    let m = g.minreal(None)?;
    r.text(format!(
        "  torques -> angular rate: minimal realisation removes {} states (the 3 linear-rate integrators",
        m.removed
    ));
    r.text("  and the wheel's 2 states; the guide's 5-state model loses 2)");
    r.count(
        "states of the minimal model",
        m.system.nx(),
        3,
        "guide: 5 - 2 = 3",
    );
    let poles = m.system.damp()?;
    let nutation = poles
        .iter()
        .find(|p| p.im > 0.0)
        .ok_or_else(|| failure("no oscillating pole"))?;
    let at_zero = poles.iter().filter(|p| p.wn < 1e-9).count();
    r.count("poles at 0 of the minimal model", at_zero, 1, "guide: 1");
    r.guide("nutation frequency [rad/s]", nutation.wn, "0.183");
    r.exact(
        "nutation frequency [rad/s]",
        nutation.wn,
        h / (ix * iy).sqrt(),
        1e-9 * nutation.wn,
        "h / sqrt(Ix Iy) = 0.182574",
    );
    r.exact(
        "nutation damping, real part [1/s]",
        nutation.re,
        0.0,
        1e-9,
        "undamped",
    );
    // [Ix s, h; -h, Iy s] w_xy = T_xy and Iz s w_z = T_z.
    let w = 0.1;
    let gw = response(&m.system, w)?;
    let s = Complex::new(0.0, w);
    let den = s * s * ix * iy + h * h;
    let g11 = s * iy / den;
    let g12 = Complex::new(-h, 0.0) / den;
    let g33 = Complex::new(1.0, 0.0) / (s * iz);
    r.exact(
        "|G(1,1)(0.1 j) - Iy s / (Ix Iy s^2 + h^2)| [rad/s per N m]",
        (gw[(0, 0)] - g11).norm(),
        0.0,
        1e-9 * g11.norm(),
        "the rigid gyroscopic body",
    );
    r.exact(
        "|G(1,2)(0.1 j) + h / (Ix Iy s^2 + h^2)|",
        (gw[(0, 1)] - g12).norm(),
        0.0,
        1e-9 * g12.norm(),
        "the rigid gyroscopic body",
    );
    r.exact(
        "|G(3,3)(0.1 j) - 1 / (Iz s)|",
        (gw[(2, 2)] - g33).norm(),
        0.0,
        1e-9 * g33.norm(),
        "1/80 = 0.0125 (the guide: 0.012497)",
    );
    r.text(
        "  sdt's z axis is exactly 1/(Iz s): the guide's zpk(Gm(3,3)) = 0.012497 (s^2 + 0.03334) /",
    );
    r.text(
        "  (s (s^2 + 0.03338)) has a near pole-zero pair from some coupling in its lost body data",
    );
    Ok(())
}

/// 10.3: the reaction-wheel pyramid on the spacecraft with one array.
fn pyramid(r: &mut Report, dir: &Path) -> sdt::Result<()> {
    r.text("10.3 wheel pyramid (tut10_wheel_pyramid.toml): wRW = 1047.198 rad/s, IwRW = 100/wRW,");
    r.text("  wheel mass and radial inertia 0, axes (cos e cos a, cos e sin a, sin e), a/e = 0/45, 90/-45,");
    r.text("  180/45, -90/-45 deg; main body 1000 kg diag(75, 40, 80); one array of sc_two_arrays.toml");
    let w_rw = 20000.0 * std::f64::consts::PI / 60.0;
    let iw = 100.0 / w_rw;
    let model = assembly::load(&dir.join("tut10_wheel_pyramid.toml"))?;
    let lft = angular(&model.lft)?;
    r.count(
        "states (3 array modes x 2 + drive 2 + wheels 4 x 2 + 6 integrators)",
        lft.nx(),
        22,
        "guide: 19 with 3 integrators",
    );
    r.count("inputs (torques at B)", lft.nu(), 3, "guide: 3");
    r.count("outputs (angular rate at B)", lft.ny(), 3, "guide: 3");
    for name in ["RW1", "RW2", "RW3", "RW4"] {
        r.count(
            format!("occurrences of {name}"),
            model.occurrences(name),
            2,
            "guide: 2 each ([h]x has rank 2)",
        );
    }
    r.text(format!(
        "  occurrences of tan(theta/4): {} (the guide: 16, from the same three torques; with the whole",
        model.occurrences("theta")
    ));
    r.text("  wrench at B as input sdt has 16 too: the occurrences that only the forces excite are removed)");
    let nominal = lft.nominal()?;
    let pairs: Vec<String> = nominal
        .damp()?
        .iter()
        .filter(|p| p.im > 0.0)
        .filter_map(|p| Some(format!("{:.3} ({:.2e})", p.wn, p.zeta?)))
        .collect();
    r.text(format!(
        "  nominal pairs wn (zeta): {} (the guide's lost array: 8.24, 19.9, 37.1, 159)",
        pairs.join(", ")
    ));

    // Minimal realisation of the parameter-varying model (states and
    // occurrences, checked by the library at three parameter points).
    let reduced = lft.minreal(None)?;
    if let Some(why) = &reduced.refused {
        return Err(failure(&format!("LFT minimal realisation refused: {why}")));
    }
    r.count(
        "LFT minimal realisation: states left",
        reduced.model.nx(),
        11,
        "guide: 11 (sdt: 22 - 8 wheel states - 3 linear-rate integrators)",
    );
    for name in ["RW1", "RW2", "RW3", "RW4"] {
        let count = reduced
            .model
            .occurrences()
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0, |(_, c)| *c);
        r.count(
            format!("occurrences of {name} after it"),
            count,
            2,
            "guide: 2 each",
        );
    }
    let theta_after = reduced
        .model
        .occurrences()
        .iter()
        .find(|(n, _)| n == "theta")
        .map_or(0, |(_, c)| *c);
    r.text(format!(
        "  occurrences of tan(theta/4) after it: {theta_after}"
    ));
    let spins = [
        ("theta", 1.0),
        ("RW1", -1000.0),
        ("RW2", -1000.0),
        ("RW3", 1000.0),
        ("RW4", 1000.0),
    ];
    let full_at = lft.eval(&spins)?;
    let reduced_at = reduced.model.eval(&spins)?;
    let mut worst: f64 = 0.0;
    for w in [0.01, 0.3, 5.6, 40.0] {
        let a = response(&full_at, w)?;
        let b = response(&reduced_at, w)?;
        worst = worst.max((&a - &b).norm() / a.norm());
    }
    r.exact(
        "reduced vs full at theta = 1, RW = (-1000, -1000, 1000, 1000) (rel.)",
        worst,
        0.0,
        1e-8,
        "the removed states are uncontrollable or unobservable at every value",
    );

    // The total momentum at (-1000, -1000, 1000, 1000): G^-1(s) = J s - [H]x + O(s^2).
    let g0 = response(&full_at, 1e-4)?;
    let inv = g0
        .try_inverse()
        .ok_or_else(|| failure("singular low-frequency response"))?;
    let s_mat = inv.map(|z| z.re);
    let h_model = Vector3::new(s_mat[(1, 2)], s_mat[(2, 0)], s_mat[(0, 1)]);
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let axes = [
        Vector3::new(c, 0.0, c),
        Vector3::new(0.0, c, -c),
        Vector3::new(-c, 0.0, c),
        Vector3::new(0.0, -c, -c),
    ];
    let h_hand: Vector3<f64> = axes
        .iter()
        .zip([-1000.0, -1000.0, 1000.0, 1000.0])
        .map(|(u, o)| u * (iw * o))
        .sum();
    r.text(format!(
        "  total momentum from the model (real part of G^-1 at 1e-4 rad/s): ({:.4}, {:.4}, {:.4}) N m s",
        h_model.x, h_model.y, h_model.z
    ));
    r.guide("|total momentum| [N m s]", h_model.norm(), "190.99");
    r.exact(
        "|H_model - IwRW sum(Omega_i u_i)| [N m s]",
        (h_model - h_hand).norm(),
        0.0,
        1e-6 * h_hand.norm(),
        "the wheel data by hand: IwRW 1000 (-sqrt 2, -sqrt 2, 0)",
    );
    let stiffest = reduced_at
        .damp()?
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| format!("{:.3}", p.wn))
        .collect::<Vec<_>>()
        .join(", ");
    r.text(format!(
        "  pairs at (-1000, -1000, 1000, 1000), theta = 1: {stiffest} rad/s (the guide lost them)"
    ));

    // All wheels at RW1: the momentum cancels exactly.
    let one = assembly::load(&dir.join("tut10_wheel_pyramid_one_spin.toml"))?;
    let one_lft = angular(&one.lft)?;
    let one_min = one_lft.minreal(None)?;
    if let Some(why) = &one_min.refused {
        return Err(failure(&format!("LFT minimal realisation refused: {why}")));
    }
    r.count(
        "all wheels at RW1: states after LFT minimal realisation",
        one_min.model.nx(),
        11,
        "guide: 11",
    );
    let rw1_left = one_min
        .model
        .occurrences()
        .iter()
        .find(|(n, _)| n == "RW1")
        .map_or(0, |(_, c)| *c);
    let mut spread: f64 = 0.0;
    let at = |v: f64| one_lft.eval(&[("theta", 1.0), ("RW1", v)]);
    let (rest, plus, minus) = (at(0.0)?, at(w_rw)?, at(-w_rw)?);
    for w in [0.01, 0.3, 5.6, 40.0] {
        let g0 = response(&rest, w)?;
        for g in [response(&plus, w)?, response(&minus, w)?] {
            spread = spread.max((&g - &g0).norm() / g0.norm());
        }
    }
    r.exact(
        "all wheels at RW1: model at RW1 = +-wRW vs at rest (rel.)",
        spread,
        0.0,
        1e-9,
        "the four axes sum to 0: no momentum at any RW1",
    );
    r.count(
        "all wheels at RW1: occurrences of RW1 after LFT minimal realisation",
        rw1_left,
        0,
        "exact: the model does not depend on RW1; the guide's simplify keeps 2",
    );
    Ok(())
}
