//! Tutorial 4 of the SDTlib guide: arrays from a NASTRAN model
//! (SCwith2SAs_bis).
//!
//! The guide replaces tutorial 2's arrays by a one-port NASTRAN body read
//! from a `.f06` file (an aluminium square plate, analysed at its connection
//! point), keeps 10 modes and makes the first three frequencies uncertain
//! (20 %, 10 %, 10 %): `w_SA1_j`, `w_SA2_j`, 2 occurrences each; the model
//! has 44 states, 8 inputs, 6 outputs and 32 occurrences of
//! `tan(Theta/4)`. It then shares the frequencies of both arrays with
//! `usubs`.
//!
//! sdt reads the run with a `nastran` body (`modes = 10`,
//! `freq_uncertainty_percent = [20, 10, 10]`), model file
//! `examples/tutorials/tut04_nastran_arrays.toml`. The guide's
//! `ff06_plate.f06` is lost; the run read here is the point-clamped plate
//! of tutorial 7 computed by sdt's plate block and printed as NASTRAN
//! prints it (`examples/tutorials/plate_run.rs`): the example checks the
//! checked-in files against that computation line by line, reads the
//! eigenvalue table of the `.f06` itself, and checks the frequency
//! parameters against it, and the static gain against the rigid composite
//! of the main body and the two 1 m x 1 m x 4 mm plates computed by hand.
//! The guide's `usubs` (one frequency parameter for both arrays) is
//! `Lft::substitute_parameter`, checked against the model with both
//! arrays' parameters at the same value.
//!
//! Data the guide lost (stated in the model file): the `.f06` content, the
//! damping, shaft inertia, joint axes and the main body.
//!
//! Run: `cargo run --release --example tutorial04_nastran_arrays`
//! (with `SDT_WRITE_PLATE_RUN=1` it first rewrites the `.f06` and `.bdf`).

use std::path::Path;

#[path = "tutorials/plate_arrays.rs"]
mod plate_arrays;
#[path = "tutorials/report.rs"]
mod report;
use report::Report;

#[path = "tutorials/plate_run.rs"]
mod plate_run;

use sdt::assembly;
use sdt::lft::{Parameter, Range};

fn main() {
    if std::env::var_os("SDT_WRITE_PLATE_RUN").is_some() {
        if let Err(e) = write_plate_run() {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
    report::main_with(run)
}

/// The directory of the tutorials' model files.
fn dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials")
}

/// Writes the plate run (`tut04_plate_sol103.f06`, `.bdf`).
fn write_plate_run() -> sdt::Result<()> {
    let (f06, bdf) = plate_run::write_run()?;
    let io = |e: std::io::Error| sdt::Error::Numerical {
        context: "writing the plate run".to_string(),
        reason: e.to_string(),
    };
    std::fs::write(dir().join("tut04_plate_sol103.f06"), f06).map_err(io)?;
    std::fs::write(dir().join("tut04_plate_sol103.bdf"), bdf).map_err(io)?;
    Ok(())
}

/// A failure of this tutorial.
fn failure(reason: String) -> sdt::Error {
    sdt::Error::Numerical {
        context: "tutorial 4".to_string(),
        reason,
    }
}

/// The checked-in file `name` (LF or CRLF).
fn read(name: &str) -> sdt::Result<String> {
    std::fs::read_to_string(dir().join(name))
        .map_err(|e| failure(format!("{name}: {e}")))
        .map(|t| t.replace("\r\n", "\n"))
}

/// Whether two printed lines agree: the same tokens, numbers within one
/// unit of their 7th significant digit (a rounding flip on another machine).
fn same_line(x: &str, y: &str) -> bool {
    let (tx, ty): (Vec<&str>, Vec<&str>) = (
        x.split_whitespace().collect(),
        y.split_whitespace().collect(),
    );
    tx.len() == ty.len()
        && tx.iter().zip(&ty).all(|(a, b)| {
            a == b
                || match (a.parse::<f64>(), b.parse::<f64>()) {
                    (Ok(u), Ok(v)) => (u - v).abs() <= 1.01e-6 * u.abs().max(v.abs()),
                    _ => false,
                }
        })
}

/// Lines of `a` and `b` that differ (and the difference in line count).
fn differing_lines(a: &str, b: &str) -> usize {
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    la.iter().zip(&lb).filter(|(x, y)| !same_line(x, y)).count() + la.len().abs_diff(lb.len())
}

/// The RADIANS column of the `.f06`'s REAL EIGENVALUES table, read here
/// independently of sdt's reader: rows of 7 numbers after the title.
fn eigenvalue_table(f06: &str) -> Vec<f64> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in f06.lines() {
        if line.contains("R E A L   E I G E N V A L U E S") {
            inside = true;
            continue;
        }
        if !inside {
            continue;
        }
        let tokens: Vec<&str> = line.split_whitespace().collect();
        if tokens.len() == 7 && tokens[0].parse::<usize>().is_ok() {
            if let Ok(w) = tokens[3].parse::<f64>() {
                out.push(w);
            }
        } else if line.starts_with('1') && !out.is_empty() {
            break;
        }
    }
    out
}

/// Tutorial 4: the NASTRAN arrays' model, its size, its frequency
/// parameters and its static gain.
pub fn run() -> sdt::Result<Report> {
    let mut r = Report::new("Tutorial 4: arrays from a NASTRAN model (SCwith2SAs_bis)");

    // The run: what sdt's plate block gives for the guide's plate.
    let (f06_text, bdf_text) = plate_run::write_run()?;
    let (f06, bdf) = (
        read("tut04_plate_sol103.f06")?,
        read("tut04_plate_sol103.bdf")?,
    );
    r.text("run tut04_plate_sol103.f06/.bdf: the point-clamped aluminium plate of tutorial 7,");
    r.text("  1 m x 1 m x 4 mm, 10 x 10 elements (121 grids), clamped at GRID 56 = (0, 0.5), 20 modes,");
    r.text("  computed by sdt's plate block (Bogner-Fox-Schmit mesh), printed as NASTRAN does");
    r.count(
        "lines of the .f06 that differ from the plate block's run",
        differing_lines(&f06, &f06_text),
        0,
        "examples/tutorials/plate_run.rs",
    );
    r.count(
        "lines of the .bdf that differ",
        differing_lines(&bdf, &bdf_text),
        0,
        "examples/tutorials/plate_run.rs",
    );
    let table = eigenvalue_table(&f06);
    r.count(
        "modes printed in the .f06",
        table.len(),
        20,
        "EIGRL ND = 20",
    );

    let model = assembly::load(&dir().join("tut04_nastran_arrays.toml"))?;
    let lft = &model.lft;
    r.text(
        "model tut04_nastran_arrays.toml: tutorial 3's main body, two plates on drives about +-y",
    );
    r.count(
        "states (2 arrays x (10 modes + 1 drive mode) x 2)",
        lft.nx(),
        44,
        "guide: 44",
    );
    r.count("inputs (W_B, Cd1, Cd2)", lft.nu(), 8, "guide: 8");
    r.count("outputs (Xdd_B)", lft.ny(), 6, "guide: 6");
    r.count(
        "occurrences of tan(theta/4)",
        model.occurrences("theta"),
        32,
        "guide: 32",
    );

    // The frequency parameters against the .f06's eigenvalue table.
    let percent = [20.0, 10.0, 10.0];
    let guide = ["10.2", "17.3", "67.4"];
    for body in ["sa1", "sa2"] {
        for (j, p) in percent.iter().enumerate() {
            let name = format!("w_{body}_{}", j + 1);
            let par = model
                .parameters
                .iter()
                .find(|q| q.name() == name)
                .ok_or_else(|| failure(format!("no parameter {name}")))?;
            let w = table
                .get(j)
                .copied()
                .ok_or_else(|| failure(format!("no mode {} in the .f06", j + 1)))?;
            r.exact(
                format!("{name}: nominal [rad/s]"),
                par.nominal(),
                w,
                1e-12 * w,
                "the .f06's RADIANS column",
            );
            r.exact(
                format!("{name}: half range / nominal [%]"),
                100.0 * (par.hi() - par.lo()) / (2.0 * par.nominal()),
                *p,
                1e-9,
                "freq_uncertainty_percent",
            );
            r.count(
                format!("{name}: occurrences"),
                model.occurrences(&name),
                2,
                "guide: 2 each",
            );
        }
    }
    r.text(format!(
        "  the plate's first three frequencies {:.4}, {:.4}, {:.4} rad/s; the guide's lost plate: {}, {}, {}",
        table[0], table[1], table[2], guide[0], guide[1], guide[2]
    ));
    r.text(format!(
        "  frequency ratios w2/w1, w3/w1: sdt's plate {:.3}, {:.3}; the guide's {:.3}, {:.3} (a point-clamped",
        table[1] / table[0],
        table[2] / table[0],
        17.3 / 10.2,
        67.4 / 10.2
    ));
    r.text("  square plate's pattern; its thickness or mesh, lost, set the scale)");
    r.text(format!(
        "  modes 4 to 10: {} rad/s",
        table[3..10]
            .iter()
            .map(|w| format!("{w:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let fixed = model
        .parameters
        .iter()
        .filter(|q| q.name().starts_with("w_"))
        .count();
    r.count(
        "frequency parameters (3 per array; modes 4-10 fixed)",
        fixed,
        6,
        "guide: 6",
    );

    // Static gain: the inverse of the rigid composite (the drives lock).
    let nominal = lft.nominal()?;
    let w_b = nominal.select(&[0, 1, 2, 3, 4, 5], &[0, 1, 2, 3, 4, 5])?;
    let gain = w_b
        .dcgain()?
        .matrix()
        .ok_or_else(|| failure("an integrator from W_B to Xdd_B".to_string()))?;
    let mass_matrix = gain
        .try_inverse()
        .ok_or_else(|| failure("singular static gain".to_string()))?;
    let composite = plate_arrays::rigid_composite(1.0, plate_run::THICKNESS, plate_run::DENSITY);
    let dev = (&mass_matrix - &composite).amax() / composite.amax();
    r.exact(
        "|inv(dcgain(W_B -> Xdd_B)) - rigid composite| / max entry",
        dev,
        0.0,
        2e-6,
        "main body + two 10.8 kg plates by hand; 7 printed digits",
    );
    r.text(format!(
        "  total mass {:.4} kg (1000 + 2 x 10.8), inertia at B diag({:.4}, {:.4}, {:.4}) kg m^2",
        mass_matrix[(0, 0)],
        mass_matrix[(3, 3)],
        mass_matrix[(4, 4)],
        mass_matrix[(5, 5)]
    ));

    // The guide's usubs: one frequency w_SA_j shared by both arrays, +-20 %.
    let mut shared = lft.clone();
    let mut at_shared = Vec::new();
    let mut at_both = Vec::new();
    for (j, w) in table.iter().take(3).enumerate() {
        let name = format!("w_SA_{}", j + 1);
        let q = Parameter::new(&name, *w, Range::Percent(20.0))?;
        let (a, b) = (format!("w_sa1_{}", j + 1), format!("w_sa2_{}", j + 1));
        shared = shared.substitute_parameter(&[a.as_str(), b.as_str()], &q)?;
        // A value inside every range: +5 % (the 10 % ranges included).
        at_shared.push((name, 1.05 * w));
        at_both.push((a, 1.05 * w));
        at_both.push((b, 1.05 * w));
    }
    r.text("shared frequencies (usubs): Lft::substitute_parameter(&[\"w_sa1_j\", \"w_sa2_j\"], w_SA_j +-20 %)");
    let occurrences = shared.occurrences();
    for (name, _) in &at_shared {
        let count = occurrences
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0, |(_, c)| *c);
        r.count(format!("{name}: occurrences"), count, 4, "guide: 4 each");
    }
    r.count("states after usubs", shared.nx(), 44, "guide: 44");
    let theta = occurrences
        .iter()
        .find(|(n, _)| n == "theta")
        .map_or(0, |(_, c)| *c);
    r.count(
        "occurrences of tan(theta/4) after usubs",
        theta,
        32,
        "guide: 32",
    );
    fn pairs(v: &[(String, f64)]) -> Vec<(&str, f64)> {
        v.iter()
            .map(|(n, x)| (n.as_str(), *x))
            .chain([("theta", 0.7)])
            .collect()
    }
    let a = shared.eval(&pairs(&at_shared))?;
    let b = lft.eval(&pairs(&at_both))?;
    let grid = [0.5, 5.0, 12.0, 30.0, 80.0];
    let (fa, fb) = (a.freqresp(&grid)?, b.freqresp(&grid)?);
    let dev = fa
        .response
        .iter()
        .zip(&fb.response)
        .map(|(x, y)| (x - y).norm() / y.norm())
        .fold(0.0, f64::max);
    r.exact(
        "shared model at w_SA_j = 1.05 w_j vs both arrays at 1.05 w_j (rel.)",
        dev,
        0.0,
        1e-9,
        "the same model: usubs is exact",
    );
    Ok(r)
}
