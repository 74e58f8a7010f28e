//! Tutorial 12 of the SDTlib guide (SimulationModel): simulating a model
//! whose array angle changes during an orbit.
//!
//! The guide samples tutorial 3's closed loop over the array angle (361
//! points from -pi to pi), interpolates the gridded LPV model during a
//! one-orbit simulation (orbital period 5000 s) with orbital and SADM
//! disturbances, and plots torques and pointing errors. Its signal data are
//! lost; only the sizes can be reproduced.
//!
//! sdt simulates the parameter-varying model itself, without a grid: the
//! free-floating tutorial-2 spacecraft (`examples/tutorials/tut12_simulation.toml`:
//! tutorial 2's data, a thruster force at the composite centre of mass G
//! and the velocity twist of G as outputs; gravity is not modelled) with
//! both arrays turning at orbital rate, `theta = w_orb t` wrapped into
//! `(-pi, pi]`, `w_orb = 2 pi / 5000 rad/s`, over one orbit
//! (`sdt::analysis::simulate_scheduled`: the LFT evaluated along the
//! schedule, with error control). The input is a thruster pulse of 10 N
//! along x_B for 2 s from t = 10 s. The response is plotted to an SVG with
//! the command-line tool's figures (`sdt_cli::plot`). Checks: after the
//! pulse the momentum is the impulse, so G's velocity is 20 N s / 1086 kg
//! once the arrays' vibrations have decayed, and the angular rate returns
//! to zero (the force passes through the centre of mass); the run crosses
//! theta = pi at t = 2500 s, where the wrapped schedule jumps to -pi.
//!
//! Run: `cargo run --release --example tutorial12_simulation`

#[path = "tutorials/report.rs"]
mod report;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use report::Report;
use sdt::analysis::{simulate_scheduled, Options, Schedule, Signal};
use sdt::prelude::*;
use sdt_cli::plot::time::{time_response, TimeSeries};

fn main() {
    report::main_with(run)
}

/// Orbital period, s.
pub const PERIOD: f64 = 5000.0;
/// Thruster force, N, its start and duration, s.
pub const THRUST: (f64, f64, f64) = (10.0, 10.0, 2.0);
/// Total mass, kg (tutorial 2's data: 1000 + 2 x 43).
pub const MASS: f64 = 1086.0;

/// Where the plot is written: `target/tutorial12_simulation.svg`.
pub fn svg_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/tutorial12_simulation.svg")
}

/// Runs the tutorial and returns what it prints.
pub fn run() -> Result<Report> {
    let mut r =
        Report::new("Tutorial 12: simulating the spacecraft over one orbit (SimulationModel)");
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials/tut12_simulation.toml");
    let model = load(&file)?;
    let lft = &model.lft;
    r.text(format!(
        "model `{}`: {} states, {} inputs ({}), {} outputs",
        model.name,
        lft.nx(),
        lft.nu(),
        lft.inputs().join(", "),
        lft.ny()
    ));
    r.count(
        "states",
        lft.nx(),
        22,
        "tutorial 2's 16 and 6 integrators of the velocity output",
    );
    let w_orb = 2.0 * PI / PERIOD;
    let (amp, t0, width) = THRUST;
    r.text(format!(
        "schedule theta = w_orb t wrapped into (-pi, pi], w_orb = 2 pi / {PERIOD} = {w_orb:.6e} rad/s"
    ));
    r.text(format!(
        "input: thruster F_G(x) = {amp} N along x_B at the centre of mass G from t = {t0} s for \
         {width} s (impulse {} N s); gravity is not modelled",
        amp * width
    ));
    r.guide("orbital rate 2 pi / T (rad/s)", w_orb, "1.2566e-3");
    let schedule = Schedule::parse(&format!("theta = 2 * pi / {PERIOD} * t"))?;
    let inputs = vec![("F_G(x)".to_string(), Signal::Pulse { t0, width, amp })];
    let mut options = Options::new(PERIOD, 1.0);
    options.record_states = true;
    r.text(format!(
        "error control tol = {} (the run's state error is at most tol max |x|)",
        options.tol
    ));
    let sim = simulate_scheduled(lft, &[schedule], &inputs, &options, &mut |_| {})?;
    let last = sim.y.len() - 1;
    let out = |name: &str| -> Result<usize> {
        sim.outputs
            .iter()
            .position(|o| o == name)
            .ok_or_else(|| Error::Argument {
                context: "tutorial 12".into(),
                reason: format!("no output `{name}`"),
            })
    };
    let vx = out("V_G(1)")?;
    r.text(format!(
        "one orbit, output step 1 s: {} samples, {} substeps, error estimate {:.2e}",
        sim.t.len(),
        sim.substeps,
        sim.error_estimate
    ));
    let after_pi = sim.t.iter().filter(|&&t| w_orb * t > PI).count();
    r.count(
        "samples past t = 2500 s, where w_orb t > pi and the schedule wraps",
        after_pi,
        2500,
        "t = 2501..5000 s: the wrapped angle stays in the range [-pi, pi]",
    );
    let v = amp * width / MASS;
    let largest_state = sim.x.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let bound = options.tol * largest_state;
    r.text(format!(
        "largest state {largest_state:.6e}: the run's error bound tol max |x| = {bound:.3e}"
    ));
    r.exact(
        "V_G(1) at the end of the orbit (m/s)",
        sim.y[last][vx],
        v,
        bound,
        "impulse / total mass 20 / 1086, vibrations decayed (e^-84); tolerance tol max |x|",
    );
    for k in 2..=6 {
        let i = out(&format!("V_G({k})"))?;
        r.exact(
            format!("V_G({k}) at the end of the orbit"),
            sim.y[last][i],
            0.0,
            bound,
            "the force through the centre of mass: no rotation, no other translation",
        );
    }
    let peak = sim
        .y
        .iter()
        .map(|y| y[vx])
        .fold(f64::NEG_INFINITY, f64::max);
    r.text(format!(
        "V_G(1): {:.9e} m/s at the end ({:+.2e} from 20 / 1086), largest {peak:.9e} m/s (the hub's share of the arrays' \
         vibration after the pulse)",
        sim.y[last][vx],
        sim.y[last][vx] - v
    ));

    // The plot: the velocity of G over the first 60 s and the whole orbit.
    let units = lft.output_units();
    let mut series = Vec::new();
    for (k, name) in sim.outputs.iter().enumerate() {
        if name.starts_with("V_G(1)") || name.starts_with("V_G(5)") || name.starts_with("Xdd_B(1)")
        {
            series.push(TimeSeries {
                name,
                unit: units.get(k).copied().unwrap_or_default(),
                values: sim.y.iter().map(|y| y[k]).collect(),
            });
        }
    }
    let fig = time_response(
        "tutorial 12: thruster pulse over one orbit",
        &sim.t,
        &series,
    );
    let path = svg_path();
    sdt_cli::plot::write_svg(&path, &fig).map_err(|e| Error::Argument {
        context: format!("writing {}", path.display()),
        reason: e,
    })?;
    let svg = std::fs::read_to_string(&path).map_err(|e| Error::Argument {
        context: format!("reading {}", path.display()),
        reason: e.to_string(),
    })?;
    r.text(format!("plot: {} ({} bytes)", path.display(), svg.len()));
    let named = series.iter().filter(|s| svg.contains(s.name)).count();
    r.count(
        "curves named in the SVG's legend",
        named,
        3,
        "V_G(1), V_G(5), Xdd_B(1)",
    );
    Ok(r)
}
