//! Tutorial 3 of the SDTlib guide (SCwith2SAs2, SC_CL_model): robust
//! attitude control of the tutorial-2 spacecraft.
//!
//! The guide makes seven mechanical parameters uncertain (+-20 %: the main
//! body's mass `mB` and inertia diagonal `IBx`, `IBy`, `IBz`, the array
//! mode frequencies `w1`, `w2`, `w3` shared by both arrays), prints their
//! occurrences in `Gu` (theta 32, mB 3, each inertia 1, each frequency 4),
//! closes the plant with three PD + low-pass controllers and avionics
//! models, tunes them with `systune` and prints the worst case found by
//! `wcgain`. Its optimiser logs are not reproducible targets.
//!
//! sdt loads the uncertain plant from `examples/tutorials/tut03_robust.toml`
//! (tutorial 2's data, see that file), prints the occurrences, closes a
//! decentralised PD attitude law per axis on the LFT with the library's
//! feedback (`Lft::feedback`, the double integrator from angular
//! acceleration to attitude and rate in series with the plant), so that the
//! closed loop keeps the parameters, and searches the worst case over the
//! whole box (`sdt::analysis::worst_case`) of the channel from a
//! disturbance torque about x to the attitude error about x. Checks: the
//! closed loop's static gain `1 / Kp` at any parameter point (exact: no net
//! torque at rest), the closed loop's stability, and the worst case against
//! independent random sampling (the worst case found is at least every
//! sample).
//!
//! Controller: per axis `T = -Kp att - Kv rate`, `Kp = J wc^2`,
//! `Kv = 2 zeta J wc` on the nominal composite inertia at theta = 0 (the
//! diagonal of tutorial 2's total inertia, 767.9, 766.2, 115.1 kg m^2), with
//! bandwidth `wc = 0.5 rad/s` (a decade below the 5.6 rad/s first array
//! mode) and `zeta = 0.7`. The guide's avionics and low-pass filters are left
//! out (the plant of this example has 16 + 6 states).
//!
//! Run: `cargo run --release --example tutorial03_robust`

#[path = "tutorials/report.rs"]
mod report;

use std::path::Path;

use nalgebra::DMatrix;
use rand::{rngs::StdRng, SeedableRng};
use report::Report;
use sdt::prelude::*;

fn main() {
    report::main_with(run)
}

/// Closed-loop bandwidth of the attitude law, rad/s.
pub const BANDWIDTH: f64 = 0.5;
/// Closed-loop damping ratio of the attitude law.
pub const ZETA: f64 = 0.7;
/// Nominal composite inertia diagonal at theta = 0 (tutorial 2's print), kg m^2.
pub const INERTIA: [f64; 3] = [767.9, 766.2, 115.1];

/// The PD gains per axis: (Kp in N m/rad, Kv in N m s/rad).
pub fn gains() -> [(f64, f64); 3] {
    INERTIA.map(|j| (j * BANDWIDTH * BANDWIDTH, 2.0 * ZETA * j * BANDWIDTH))
}

/// The attitude loop closed on the LFT: inputs `Torb(1..3)` (a torque
/// added to the control torque at B, N m), outputs `att(1..3)` (rad) and
/// `rate(1..3)` (rad/s); the plant's parameters kept.
pub fn closed_loop(plant: &Lft) -> Result<Lft> {
    // The angular channels: torque W_B(4..6) -> angular acceleration Xdd_B(4..6).
    let angular = plant.select(&[3, 4, 5], &[3, 4, 5])?;
    // Double integrator: x = [att; rate], xdot = [rate; acc], y = x.
    let mut a = DMatrix::zeros(6, 6);
    let mut b = DMatrix::zeros(6, 3);
    for k in 0..3 {
        a[(k, k + 3)] = 1.0;
        b[(k + 3, k)] = 1.0;
    }
    let names = |p: &str, n: usize| (1..=n).map(|k| format!("{p}({k})")).collect::<Vec<_>>();
    let integrator = StateSpace::with_names(
        a,
        b,
        DMatrix::identity(6, 6),
        DMatrix::zeros(6, 3),
        names("acc", 3),
        [names("att", 3), names("rate", 3)].concat(),
    )?;
    let open = angular.series(&Lft::from(integrator))?;
    let mut k = DMatrix::zeros(3, 6);
    for (axis, (kp, kv)) in gains().into_iter().enumerate() {
        k[(axis, axis)] = kp;
        k[(axis, axis + 3)] = kv;
    }
    let controller = Lft::from(StateSpace::gain(k)?);
    open.feedback(&controller, FeedbackSign::Negative)?.renamed(
        names("Torb", 3),
        [names("att", 3), names("rate", 3)].concat(),
    )
}

/// The peak gain from `Torb(1)` to `att(1)` over all frequencies, rad/(N m).
fn roll_gain(sys: &StateSpace) -> Result<HinfNorm> {
    sys.select(&[0], &[0])?.hinf_norm(None)
}

/// Runs the tutorial and returns what it prints.
pub fn run() -> Result<Report> {
    let mut r = Report::new("Tutorial 3: robust attitude control (SCwith2SAs2, SC_CL_model)");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials/tut03_robust.toml");
    let model = load(&file)?;
    let lft = &model.lft;
    r.text("Plant: tutorial 2's spacecraft (data in tut02_two_arrays.toml), +-20 % on mB,");
    r.text("IBx, IBy, IBz (main-body inertia diagonal) and w1, w2, w3 (array modes, both arrays).");
    r.guide("states of Gu", lft.nx() as f64, "16");
    r.guide("inputs of Gu", lft.nu() as f64, "8");
    r.guide("outputs of Gu", lft.ny() as f64, "6");
    let theta = model.occurrences("theta");
    r.text(format!("occurrences: theta {theta} (the guide: 32)"));
    r.count(
        "occurrences of theta",
        theta,
        32,
        "the guide's tan_Theta_div4: 32",
    );
    for (name, guide) in [
        ("mB", 3),
        ("IBx", 1),
        ("IBy", 1),
        ("IBz", 1),
        ("w1", 4),
        ("w2", 4),
        ("w3", 4),
    ] {
        r.count(
            format!("occurrences of {name}"),
            model.occurrences(name),
            guide,
            "the guide's table (mB 3, each inertia 1, each frequency 2 per array)",
        );
    }
    for w in &model.warnings {
        r.text(format!("  model warning: {w}"));
    }
    r.text("The +-20 % inertia box holds corners that are no rigid body (60 + 32 < 96 kg m^2);");
    r.text("the LFT is valid there and the search covers the whole box.");

    r.text("");
    r.text(format!(
        "Attitude law per axis T = -Kp att - Kv rate, Kp = J wc^2, Kv = 2 zeta J wc, \
         wc = {BANDWIDTH} rad/s, zeta = {ZETA}, J = {INERTIA:?} kg m^2:"
    ));
    for (axis, (kp, kv)) in ["x", "y", "z"].iter().zip(gains()) {
        r.text(format!(
            "  {axis}: Kp = {kp:.4} N m/rad, Kv = {kv:.4} N m s/rad"
        ));
    }
    let cl = closed_loop(lft)?;
    r.text(format!(
        "closed loop on the LFT (Lft::feedback): {} states, {} inputs, {} outputs",
        cl.nx(),
        cl.nu(),
        cl.ny()
    ));
    r.count(
        "closed-loop states",
        cl.nx(),
        22,
        "16 plant + 6 integrator states",
    );
    for p in model.parameters.iter() {
        let in_cl = cl
            .blocks()
            .iter()
            .find(|b| b.parameter.name() == p.name())
            .map_or(0, |b| b.occurrences);
        r.count(
            format!("occurrences of {} in the closed loop", p.name()),
            in_cl,
            model.occurrences(p.name()),
            "those of the plant: a constant controller adds none",
        );
    }
    let nominal = cl.nominal()?;
    let unstable = nominal.poles()?.iter().filter(|p| p.re >= 0.0).count();
    r.count(
        "closed-loop poles in the closed right half-plane (nominal)",
        unstable,
        0,
        "a stable loop",
    );
    let kp_x = gains()[0].0;
    let corner = [
        ("mB", 800.0),
        ("IBx", 60.0),
        ("IBy", 48.0),
        ("IBz", 96.0),
        ("w1", 4.48),
        ("w2", 23.16),
        ("w3", 28.32),
        ("theta", 2.0),
    ];
    for (label, point) in [("nominal", &[][..]), ("a corner, theta = 2", &corner[..])] {
        let sys = cl.eval(point)?;
        let g = sys.select(&[0], &[0])?.dcgain()?.gain[0][0].unwrap_or(f64::NAN);
        r.exact(
            format!("static gain Torb(1) -> att(1), {label} (rad/(N m))"),
            g,
            1.0 / kp_x,
            1e-9 / kp_x,
            "1 / Kp_x: at rest the net torque is zero, tolerance 1e-9 relative",
        );
    }

    r.text("");
    r.text("Worst case over the box (8 parameters, theta in [-pi, pi]) of the peak gain");
    r.text("|Torb(1) -> att(1)| over all frequencies (the attitude error about x per N m");
    r.text("of disturbance torque about x):");
    let options = WorstCaseOptions {
        samples: 256,
        seed: 1,
        starts: 3,
        evaluations_per_parameter: 60,
    };
    let wc = worst_case(&cl, &roll_gain, &options, &mut |_, _| {})?;
    r.text(format!(
        "  nominal {:.6e} rad/(N m); worst {:.6e} rad/(N m) at {:.4} rad/s ({} evaluations)",
        wc.nominal_gain, wc.gain, wc.frequency, wc.evaluations
    ));
    let point: Vec<String> = wc
        .params
        .iter()
        .map(|(n, v)| format!("{n} = {v:.4}"))
        .collect();
    r.text(format!("  worst point: {}", point.join(", ")));
    let at: Vec<(&str, f64)> = wc.params.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let again = roll_gain(&cl.eval(&at)?)?.gain;
    r.exact(
        "worst-case gain re-evaluated at the point returned",
        again,
        wc.gain,
        1e-9 * wc.gain,
        "the model evaluated at the worst point, tolerance 1e-9 relative",
    );
    let mut rng = StdRng::seed_from_u64(2021);
    let mut largest: f64 = 0.0;
    let n = 300;
    for _ in 0..n {
        let (_, sys) = cl.sample(&mut rng)?;
        largest = largest.max(roll_gain(&sys)?.gain);
    }
    r.text(format!(
        "  {n} random samples (uniform in the box, seed 2021): largest {largest:.6e} rad/(N m)"
    ));
    r.exact(
        "worst case minus the largest random sample, when negative",
        (wc.gain - largest).min(0.0),
        0.0,
        0.0,
        "the worst case found is at least every sample",
    );
    r.exact(
        "worst case minus the nominal gain, when negative",
        (wc.gain - wc.nominal_gain).min(0.0),
        0.0,
        0.0,
        "the search starts from the nominal",
    );
    Ok(r)
}
