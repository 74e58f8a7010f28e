//! Tutorial 8 of the SDTlib guide: arrays as generic Kirchhoff-Love plates
//! (SCwith2SAs_ter).
//!
//! The guide replaces tutorial 2's arrays by its analytic rectangular plate
//! block on a revolute joint, and prints the model's size: 6 outputs, 8
//! inputs, 76 states (2 arrays x (18 plate modes + 1 joint mode) x 2) and
//! 32 occurrences of `tan(Theta/4)`.
//!
//! sdt uses the plate body with its default 18-mode reference superelement
//! (SUPERELEMENTS.md 3.3), model file
//! `examples/tutorials/tut08_plate_arrays.toml`. The example checks the
//! size and occurrences, the plate's 18 clamped frequencies against an
//! independent Ritz computation written here (the 18 monomials with their
//! mass and stiffness integrals in closed form) and against the first six
//! of SUPERELEMENTS.md 3.8 check 3, the absence of slow eigenvalues (no
//! closed chain: nothing for `red_slow` to remove), and the static gain
//! against the rigid composite of the main body and both plates, by hand.
//!
//! Data the guide lost (stated in the model file): the plate data (this
//! model uses the guide's tutorial-9 panel, 1 m x 1 m x 0.01 m, 474 kg/m^3,
//! with E = 70 GPa, nu = 0.35, damping 0.005, hinged at (0, 0.5)), the main
//! body and the mechanism.
//!
//! Run: `cargo run --release --example tutorial08_plate_arrays`

use std::path::Path;

#[path = "tutorials/plate_arrays.rs"]
mod plate_arrays;
#[path = "tutorials/report.rs"]
mod report;
use report::Report;

use nalgebra::DMatrix;
use sdt::assembly;
use sdt::blocks::plate::{plate_body_data, PlateData};
use sdt::blocks::superelement::ModalDamping;

fn main() {
    report::main_with(run)
}

/// A failure of this tutorial.
fn failure(reason: &str) -> sdt::Error {
    sdt::Error::Numerical {
        context: "tutorial 8".to_string(),
        reason: reason.to_string(),
    }
}

/// The panel: side a = b (m), thickness (m), density, modulus, Poisson, P.
const SIDE: f64 = 1.0;
const THICKNESS: f64 = 0.01;
const DENSITY: f64 = 474.0;
const YOUNG: f64 = 70e9;
const POISSON: f64 = 0.35;
const HINGE: [f64; 2] = [0.0, 0.5];

/// The 18 exponents `(i, j)` of the reference superelement's monomials
/// `u^i v^j`, `2 <= i + j <= 5`.
fn exponents() -> Vec<(i32, i32)> {
    (2..=5)
        .flat_map(|d| (0..=d).rev().map(move |i| (i, d - i)))
        .collect()
}

/// The clamped-at-P frequencies (rad/s, ascending) of the plate's Ritz
/// field `w = sum c_k u^i v^j`, `u = (x - x_P)/a`, `v = (y - y_P)/b`:
/// mass and stiffness from the exact integrals of the monomials.
fn ritz_frequencies() -> sdt::Result<Vec<f64>> {
    let (a, b, t) = (SIDE, SIDE, THICKNESS);
    let (u0, u1) = (-HINGE[0] / a, (a - HINGE[0]) / a);
    let (v0, v1) = (-HINGE[1] / b, (b - HINGE[1]) / b);
    let power = |lo: f64, hi: f64, p: i32| (hi.powi(p + 1) - lo.powi(p + 1)) / (p + 1) as f64;
    // a b * int u^p du * int v^q dv; a zero coefficient guards p, q < 0.
    let int = |c: f64, p: i32, q: i32| {
        if c == 0.0 {
            0.0
        } else {
            c * a * b * power(u0, u1, p) * power(v0, v1, q)
        }
    };
    let rho_t = DENSITY * t;
    let rot = DENSITY * t.powi(3) / 12.0;
    let d = YOUNG * t.powi(3) / (12.0 * (1.0 - POISSON * POISSON));
    let e = exponents();
    let n = e.len();
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    for (r, &(i, j)) in e.iter().enumerate() {
        for (s, &(p, q)) in e.iter().enumerate() {
            let (fi, fj, fp, fq) = (i as f64, j as f64, p as f64, q as f64);
            m[(r, s)] = int(rho_t, i + p, j + q)
                + int(rot * fi * fp / (a * a), i + p - 2, j + q)
                + int(rot * fj * fq / (b * b), i + p, j + q - 2);
            let xx = fi * (fi - 1.0) * fp * (fp - 1.0) / a.powi(4);
            let yy = fj * (fj - 1.0) * fq * (fq - 1.0) / b.powi(4);
            let cross = (fi * (fi - 1.0) * fq * (fq - 1.0) + fp * (fp - 1.0) * fj * (fj - 1.0))
                / (a * a * b * b);
            let twist = fi * fj * fp * fq / (a * a * b * b);
            k[(r, s)] = d
                * (int(xx, i + p - 4, j + q)
                    + int(yy, i + p, j + q - 4)
                    + int(POISSON * cross, i + p - 2, j + q - 2)
                    + int(2.0 * (1.0 - POISSON) * twist, i + p - 2, j + q - 2));
        }
    }
    let chol = m
        .cholesky()
        .ok_or_else(|| failure("the Ritz mass matrix is not positive definite"))?;
    let l_inv = chol
        .l()
        .try_inverse()
        .ok_or_else(|| failure("singular Cholesky factor"))?;
    let a_sym = &l_inv * k * l_inv.transpose();
    let a_sym = (&a_sym + a_sym.transpose()) * 0.5;
    let mut w: Vec<f64> = a_sym
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    Ok(w)
}

/// Tutorial 8: the plate arrays' model, its size, the plate frequencies
/// and the static gain.
pub fn run() -> sdt::Result<Report> {
    let mut r = Report::new("Tutorial 8: arrays as generic Kirchhoff-Love plates (SCwith2SAs_ter)");
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials/tut08_plate_arrays.toml");
    let model = assembly::load(&file)?;
    let lft = &model.lft;
    r.text("model tut08_plate_arrays.toml: tutorial 3's main body, two plate arrays (the guide's");
    r.text("  tutorial-9 panel: 1 m x 1 m x 0.01 m, 474 kg/m^3, E = 70 GPa, nu = 0.35, hinged at (0, 0.5))");
    r.count(
        "states (2 arrays x (18 plate modes + 1 joint mode) x 2)",
        lft.nx(),
        76,
        "guide: 76",
    );
    r.count("inputs (W_B, Cd1, Cd2)", lft.nu(), 8, "guide: 8");
    r.count("outputs (Xdd_B)", lft.ny(), 6, "guide: 6");
    r.count(
        "occurrences of tan(theta/4)",
        model.occurrences("theta"),
        32,
        "guide: 32",
    );
    r.count(
        "parameters (the plate block takes no uncertain data)",
        model.parameters.len(),
        1,
        "theta only",
    );

    // The plate block's clamped frequencies against the Ritz computation.
    let data = PlateData {
        length: SIDE,
        width: SIDE,
        thickness: THICKNESS,
        density: DENSITY,
        young: YOUNG,
        poisson: POISSON,
        damping: ModalDamping::Common(0.005.into()),
        parent: HINGE,
        children: Vec::new(),
        mesh: None,
        clamped_edge: None,
        modes: None,
    };
    let body = plate_body_data("sa1", &data)?;
    let block: Vec<f64> = body
        .modes
        .iter()
        .map(|m| m.omega.nominal())
        .collect::<sdt::Result<_>>()?;
    let ritz = ritz_frequencies()?;
    r.count(
        "plate modes (reference superelement)",
        block.len(),
        18,
        "18 monomials",
    );
    let worst = block
        .iter()
        .zip(&ritz)
        .map(|(x, y)| (x / y - 1.0).abs())
        .fold(0.0, f64::max);
    r.exact(
        "largest |w_block / w_Ritz - 1| over the 18 modes",
        worst,
        0.0,
        1e-8,
        "the Ritz eigenproblem with exact monomial integrals, here",
    );
    let table = [
        114.63374, 205.90565, 533.95315, 769.92262, 1001.54546, 1098.02500,
    ];
    for (j, (w, t)) in block.iter().zip(table).enumerate() {
        r.exact(
            format!("clamped frequency {} [rad/s]", j + 1),
            *w,
            t,
            5e-5,
            "SUPERELEMENTS.md 3.8 check 3",
        );
    }
    r.text(format!(
        "  modes 7-18: {} rad/s",
        block[6..]
            .iter()
            .map(|w| format!("{w:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));

    // No closed chain, so no slow eigenvalue to remove.
    let nominal = lft.nominal()?;
    let slow = nominal.poles()?.iter().filter(|p| p.norm() < 0.9).count();
    r.count(
        "eigenvalues with |lambda| < 0.9 rad/s",
        slow,
        0,
        "no closure: no constraint drift (red_slow removes nothing)",
    );
    let pairs: Vec<String> = nominal
        .damp()?
        .iter()
        .filter(|p| p.im > 0.0)
        .take(6)
        .filter_map(|p| Some(format!("{:.3} ({:.2e})", p.wn, p.zeta?)))
        .collect();
    r.text(format!(
        "  lowest free-spacecraft pairs wn (zeta): {}",
        pairs.join(", ")
    ));

    // The static gain: the inverse of the rigid composite (drives locked).
    let w_b = nominal.select(&[0, 1, 2, 3, 4, 5], &[0, 1, 2, 3, 4, 5])?;
    let gain = w_b
        .dcgain()?
        .matrix()
        .ok_or_else(|| failure("an integrator from W_B to Xdd_B"))?;
    let mass_matrix = gain
        .try_inverse()
        .ok_or_else(|| failure("singular static gain"))?;
    let composite = plate_arrays::rigid_composite(SIDE, THICKNESS, DENSITY);
    r.exact(
        "|inv(dcgain(W_B -> Xdd_B)) - rigid composite| / max entry",
        (&mass_matrix - &composite).amax() / composite.amax(),
        0.0,
        1e-9,
        "main body + two 4.74 kg panels by hand (parallel axis)",
    );
    r.text(format!(
        "  total mass {:.4} kg, inertia at B diag({:.5}, {:.5}, {:.5}) kg m^2",
        mass_matrix[(0, 0)],
        mass_matrix[(3, 3)],
        mass_matrix[(4, 4)],
        mass_matrix[(5, 5)]
    ));
    Ok(r)
}
