//! Tutorial 7 of the SDTlib guide: a point-clamped plate via the NINOP
//! NASTRAN block (clamped_plate_simulation).
//!
//! The guide reads a 1 m square plate meshed with 10 CQUAD4 elements per
//! side (121 grids), clamped in all six DOF at one grid P = (0, 0.5), as a
//! multi-port NASTRAN body keeping P and eight child grids, and animates
//! its response to an impulsive normal force (3 s, a 1 N pulse of 0.06 s,
//! step 0.01 s, zero initial state). It prints nothing numeric.
//!
//! sdt reads the run with a `nastran` body with `child_grids` (model file
//! `examples/tutorials/tut07_clamped_plate.toml`), clamped at P, with the
//! force at C3 and the displacements of the eight points as outputs, and
//! simulates it (`sdt::analysis::simulate`, exact zero-order hold). The
//! example checks the poles against the `.f06`'s eigenvalue table, the
//! simulated deflections against the closed-form modal response built here
//! from the `.f06`'s eigenvalues and eigenvectors (read by the example
//! itself), and the NASTRAN body against sdt's plate block on the same mesh
//! (`tut07_clamped_plate_block.toml`), from which the run was printed.
//!
//! Data the guide lost (stated in the model file): the `.bdf`/`.f06` (the
//! run of tutorial 4 is used: 4 mm aluminium, 20 modes), the grid ids, the
//! damping (0.01), the loaded point (C3, the corner (1, 0), where the
//! guide's animation draws the force).
//!
//! Run: `cargo run --release --example tutorial07_clamped_plate`

use std::collections::HashMap;
use std::path::Path;

#[path = "tutorials/report.rs"]
mod report;
use report::Report;

use sdt::analysis::{simulate, Options, Signal};
use sdt::assembly;
use sdt::linsys::StateSpace;

fn main() {
    report::main_with(run)
}

/// A failure of this tutorial.
fn failure(reason: String) -> sdt::Error {
    sdt::Error::Numerical {
        context: "tutorial 7".to_string(),
        reason,
    }
}

/// The guide's retained points: name, NASTRAN grid id, position (m).
const POINTS: [(&str, u32, [f64; 2]); 8] = [
    ("C1", 1, [0.0, 0.0]),
    ("C2", 6, [0.5, 0.0]),
    ("C3", 11, [1.0, 0.0]),
    ("C4", 61, [0.5, 0.5]),
    ("C5", 66, [1.0, 0.5]),
    ("C6", 111, [0.0, 1.0]),
    ("C7", 116, [0.5, 1.0]),
    ("C8", 121, [1.0, 1.0]),
];
/// Modal damping of the model files.
const DAMPING: f64 = 0.01;
/// The pulse: start, width (2 % of the 3 s run), amplitude.
const PULSE: (f64, f64, f64) = (0.0, 0.06, 1.0);
/// Run length and step, s.
const T_END: f64 = 3.0;
const DT: f64 = 0.01;

/// What the example reads from the `.f06` itself: the RADIANS column and,
/// per mode, the T3 (normal) component of each printed grid.
struct Run {
    omega: Vec<f64>,
    normal: Vec<HashMap<u32, f64>>,
}

fn read_run(text: &str) -> Run {
    let mut omega = Vec::new();
    let mut normal: Vec<HashMap<u32, f64>> = Vec::new();
    let mut in_eigenvalues = false;
    let mut mode: Option<usize> = None;
    for line in text.lines() {
        if line.contains("R E A L   E I G E N V A L U E S") {
            in_eigenvalues = true;
            continue;
        }
        if line.contains("R E A L   E I G E N V E C T O R   N O .") {
            in_eigenvalues = false;
            mode = line
                .split_whitespace()
                .last()
                .and_then(|t| t.parse::<usize>().ok());
            if let Some(k) = mode {
                if normal.len() < k {
                    normal.resize(k, HashMap::new());
                }
            }
            continue;
        }
        let tokens: Vec<&str> = line.split_whitespace().collect();
        if in_eigenvalues && tokens.len() == 7 && tokens[0].parse::<usize>().is_ok() {
            if let Ok(w) = tokens[3].parse() {
                omega.push(w);
            }
        } else if line.starts_with('1') {
            in_eigenvalues = in_eigenvalues && omega.is_empty();
        }
        if let (Some(k), 8) = (mode, tokens.len()) {
            if tokens[1] == "G" {
                if let (Ok(id), Ok(t3)) = (tokens[0].parse::<u32>(), tokens[4].parse::<f64>()) {
                    normal[k - 1].insert(id, t3);
                }
            }
        }
    }
    Run { omega, normal }
}

/// Response `x(t)` of `x'' + 2 zeta w x' + w^2 x = 1` for `t >= 0`, from rest.
fn step(w: f64, zeta: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * w * t).exp();
    (1.0 - decay * ((wd * t).cos() + zeta * w / wd * (wd * t).sin())) / (w * w)
}

/// The simulated normal displacement of each point (rows: points; columns: times).
fn simulated_normals(sys: &StateSpace) -> sdt::Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let (t0, width, amp) = PULSE;
    let sim = simulate(
        sys,
        &[("F_C3(z)".to_string(), Signal::Pulse { t0, width, amp })],
        &Options::new(T_END, DT),
        &mut |_| {},
    )?;
    let mut rows = Vec::new();
    for (name, _, _) in POINTS {
        let channel = format!("X_{name}(3)");
        let k = sim
            .outputs
            .iter()
            .position(|o| *o == channel)
            .ok_or_else(|| failure(format!("no output {channel}")))?;
        rows.push(sim.y.iter().map(|y| y[k]).collect());
    }
    Ok((sim.t, rows))
}

/// Tutorial 7: the point-clamped plate's NASTRAN N-port body and its
/// response to a normal pulse at C3.
pub fn run() -> sdt::Result<Report> {
    let mut r = Report::new("Tutorial 7: point-clamped plate via the NINOP NASTRAN block");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials");
    r.text("run tut04_plate_sol103.f06/.bdf: 1 m x 1 m x 4 mm aluminium plate, 10 x 10 elements, clamped");
    r.text("  at GRID 56 = P (0, 0.5); retained grids C1..C8 = 1, 6, 11, 61, 66, 111, 116, 121 at");
    r.text("  (0,0) (0.5,0) (1,0) (0.5,0.5) (1,0.5) (0,1) (0.5,1) (1,1); 20 modes, damping 0.01");
    r.text(
        "pulse: 1 N normal to the plate at C3 on [0, 0.06) s; 3 s, step 0.01 s, zero initial state",
    );
    let model = assembly::load(&dir.join("tut07_clamped_plate.toml"))?;
    let sys = model.lft.nominal()?;
    r.count(
        "states (20 modes x 2 + 8 points x 6 double integrators)",
        sys.nx(),
        136,
        "40 modal + 96 integrators",
    );
    r.count("inputs (normal force at C3)", sys.nu(), 1, "1");
    r.count("outputs (8 points x 6)", sys.ny(), 48, "48");

    let text = std::fs::read_to_string(dir.join("tut04_plate_sol103.f06"))
        .map_err(|e| failure(format!("tut04_plate_sol103.f06: {e}")))?;
    let f06 = read_run(&text);
    r.count(
        "modes read from the .f06 here",
        f06.omega.len(),
        20,
        "EIGRL ND = 20",
    );
    let mut flexible: Vec<f64> = sys
        .damp()?
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.wn)
        .collect();
    flexible.sort_by(f64::total_cmp);
    r.count("oscillating pole pairs", flexible.len(), 20, "20 modes");
    let worst = flexible
        .iter()
        .zip(&f06.omega)
        .map(|(a, b)| (a / b - 1.0).abs())
        .fold(0.0, f64::max);
    r.exact(
        "largest |wn / RADIANS - 1| over the 20 modes",
        worst,
        0.0,
        1e-8,
        "the .f06's eigenvalue table; eigenvalue rounding",
    );
    r.text(format!(
        "  first frequencies {} rad/s",
        f06.omega[..6]
            .iter()
            .map(|w| format!("{w:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));

    // The simulation against the modal closed form from the .f06 tables.
    let (t, simulated) = simulated_normals(&sys)?;
    r.count("output times", t.len(), 301, "0 to 3 s by 0.01 s");
    let (t0, width, amp) = PULSE;
    let load = 11;
    let mut worst_rel: f64 = 0.0;
    for ((name, id, _), row) in POINTS.iter().zip(&simulated) {
        let closed: Vec<f64> = t
            .iter()
            .map(|&tk| {
                f06.omega
                    .iter()
                    .zip(&f06.normal)
                    .map(|(&w, shape)| {
                        let phi = shape.get(id).copied().unwrap_or(f64::NAN)
                            * shape.get(&load).copied().unwrap_or(f64::NAN);
                        phi * amp * (step(w, DAMPING, tk - t0) - step(w, DAMPING, tk - t0 - width))
                    })
                    .sum()
            })
            .collect();
        let peak = closed.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let dev = row
            .iter()
            .zip(&closed)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        worst_rel = worst_rel.max(dev / peak);
        let (k_max, y_max) = row.iter().enumerate().fold((0, 0.0f64), |best, (k, y)| {
            if y.abs() > best.1.abs() {
                (k, *y)
            } else {
                best
            }
        });
        r.text(format!(
            "  {name}: largest normal displacement {:+.4e} m at t = {:.2} s",
            y_max, t[k_max]
        ));
    }
    r.exact(
        "simulated vs modal closed form, all 8 points (rel. to peak)",
        worst_rel,
        0.0,
        1e-9,
        "sum of phi_j(C) phi_j(C3) x_j(t) from the .f06, by hand",
    );

    // The NASTRAN body against the plate block it was printed from.
    let block = assembly::load(&dir.join("tut07_clamped_plate_block.toml"))?;
    let (_, from_block) = simulated_normals(&block.lft.nominal()?)?;
    let mut worst_block: f64 = 0.0;
    for (a, b) in simulated.iter().zip(&from_block) {
        let peak = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let dev = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        worst_block = worst_block.max(dev / peak);
    }
    r.exact(
        "NASTRAN body vs plate block (mesh 10 x 10), all 8 points (rel.)",
        worst_block,
        0.0,
        1e-5,
        "the same plate; the .f06 prints 7 digits",
    );
    r.text("the guide prints no number (an animation); sdt's response is checked instead");
    Ok(r)
}
