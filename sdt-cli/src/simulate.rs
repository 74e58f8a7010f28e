//! `sdt simulate`: time response under input signals, with parameters
//! scheduled as functions of time (CLI.md), and its time plot.

use std::fmt::Write;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

use sdt_core::analysis::signal::{self, Schedule};
use sdt_core::analysis::simulate::{simulate, simulate_scheduled, Options, Simulation};
use sdt_core::linsys::Unit;

use crate::commands::{constant, grid, load, Outcome};
use crate::json::Json;
use crate::plot::time::{time_response, TimeSeries};
use crate::{Common, Failure};

/// The options of `sdt simulate` besides the common ones.
pub struct Request<'a> {
    pub t_end: f64,
    pub dt: f64,
    pub inputs: &'a [String],
    pub schedules: &'a [String],
    pub x0: Option<&'a str>,
    pub tol: f64,
    pub out: Option<&'a Path>,
    pub svg: Option<&'a Path>,
}

/// Library errors with the option they came from in front.
fn prefixed(what: &str, e: sdt_core::Error) -> Failure {
    let mut f = Failure::from(e);
    for m in &mut f.messages {
        *m = format!("{what}: {m}");
    }
    f
}

pub fn run(c: &Common, r: &Request<'_>, warnings: &mut Vec<String>) -> Outcome {
    if !(r.dt.is_finite() && r.dt > 0.0) {
        return Err(Failure::input(format!(
            "--dt {}: the time step must be positive and finite (s)",
            r.dt
        )));
    }
    if !r.t_end.is_finite() || r.t_end < r.dt {
        return Err(Failure::input(format!(
            "--t-end {}: must be finite and at least --dt {} (s)",
            r.t_end, r.dt
        )));
    }
    if !(r.tol.is_finite() && r.tol > 0.0) {
        return Err(Failure::input(format!(
            "--tol {}: the relative tolerance must be positive",
            r.tol
        )));
    }
    // Signals and schedules are checked before the model is built: a typo
    // in an argument is reported at once.
    let cwd = Path::new(".");
    let inputs = r
        .inputs
        .iter()
        .map(|a| signal::parse_input(a, cwd).map_err(|e| prefixed(&format!("--input {a}"), e)))
        .collect::<Result<Vec<_>, Failure>>()?;
    let schedules = r
        .schedules
        .iter()
        .map(|a| Schedule::parse(a).map_err(|e| prefixed(&format!("--schedule {a}"), e)))
        .collect::<Result<Vec<_>, Failure>>()?;
    let l = load(c, warnings)?;
    for (arg, (name, _)) in r.inputs.iter().zip(&inputs) {
        l.lft
            .input_index(name)
            .map_err(|e| prefixed(&format!("--input {arg}"), e))?;
    }
    let params: Vec<&str> = l.lft.blocks().iter().map(|b| b.parameter.name()).collect();
    for (arg, s) in r.schedules.iter().zip(&schedules) {
        if l.values.iter().any(|(n, _)| *n == s.name) {
            return Err(Failure::input(format!(
                "--schedule {arg}: `{}` is fixed by --set; give one or the other",
                s.name
            )));
        }
        if !params.contains(&s.name.as_str()) {
            return Err(Failure::input(format!(
                "--schedule {arg}: `{}` is not a parameter of this model (parameters: {}){}",
                s.name,
                if params.is_empty() {
                    "none".to_string()
                } else {
                    params.join(", ")
                },
                sdt_core::names::did_you_mean(&s.name, params.iter().copied())
            )));
        }
    }
    let mut o = Options::new(r.t_end, r.dt);
    o.tol = r.tol;
    if let Some(text) = r.x0 {
        let v = text
            .split(',')
            .map(|x| constant(x.trim()).map_err(|e| Failure::input(format!("--x0: {e}"))))
            .collect::<Result<Vec<f64>, Failure>>()?;
        if v.len() != l.lft.nx() {
            return Err(Failure::input(format!(
                "--x0: {} values for the {} states ({})",
                v.len(),
                l.lft.nx(),
                l.lft.state_names().join(", ")
            )));
        }
        o.x0 = Some(v);
    }
    let mut bar = Bar::new();
    let result = if schedules.is_empty() {
        let s = l.system()?;
        simulate(&s, &inputs, &o, &mut |f| bar.show(f)).map_err(Failure::from)
    } else {
        simulate_scheduled(&l.lft, &schedules, &inputs, &o, &mut |f| bar.show(f))
            .map_err(Failure::from)
    };
    bar.clear();
    let sim = result?;
    let mut wrote = Vec::new();
    if let Some(path) = r.out {
        std::fs::write(path, csv(&sim))
            .map_err(|e| Failure::input(format!("--out {}: {e}", path.display())))?;
        wrote.push(path.to_path_buf());
    }
    if let Some(path) = r.svg {
        plot(path, &l.model.name, &sim, l.lft.output_units())
            .map_err(|e| Failure::input(format!("--svg {}: {e}", path.display())))?;
        wrote.push(path.to_path_buf());
    }
    if c.json {
        let numbers = |v: &[f64]| Json::Array(v.iter().map(|x| Json::Number(*x)).collect());
        return Ok(Json::object([
            ("t", numbers(&sim.t)),
            ("y", Json::Array(sim.y.iter().map(|r| numbers(r)).collect())),
            ("outputs", Json::strings(&sim.outputs)),
        ])
        .render());
    }
    Ok(summary(&sim, &wrote, !schedules.is_empty()))
}

/// The table of the outputs over time, or what was written.
fn summary(sim: &Simulation, wrote: &[PathBuf], scheduled: bool) -> String {
    let mut out = String::new();
    let how = if scheduled {
        format!(
            "{} substeps with the model evaluated along the schedule, local error estimates summing to {:.3e}",
            sim.substeps, sim.error_estimate
        )
    } else {
        "exact zero-order hold".to_string()
    };
    let _ = writeln!(
        out,
        "{} samples from t = 0 to {} s ({how})",
        sim.t.len(),
        sim.t.last().copied().unwrap_or(0.0)
    );
    if !wrote.is_empty() {
        for p in wrote {
            let _ = writeln!(out, "wrote {}", p.display());
        }
        return out.trim_end().to_string();
    }
    let rows: Vec<String> = sim.t.iter().map(|t| format!("{t:.6e}")).collect();
    // Rounding of the assembly prints as 0, as in the other tables.
    let zero =
        crate::commands::TABLE_ZERO * sim.y.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let cells: Vec<Vec<String>> = sim
        .y
        .iter()
        .map(|r| {
            r.iter()
                .map(|x| {
                    if x.abs() <= zero {
                        "0".to_string()
                    } else {
                        format!("{x:.6e}")
                    }
                })
                .collect()
        })
        .collect();
    let _ = writeln!(out, "t (s) and outputs (channel units):");
    grid(&mut out, &rows, &sim.outputs, &cells);
    out.trim_end().to_string()
}

/// CSV: header `t,<output names>`, numbers that round-trip.
pub fn csv(sim: &Simulation) -> String {
    let mut out = String::from("t");
    for name in &sim.outputs {
        out.push(',');
        // A name with a comma or a quote is quoted (RFC 4180).
        if name.contains([',', '"']) {
            let _ = write!(out, "\"{}\"", name.replace('"', "\"\""));
        } else {
            out.push_str(name);
        }
    }
    out.push('\n');
    for (t, y) in sim.t.iter().zip(&sim.y) {
        let _ = write!(out, "{t}");
        for v in y {
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    out
}

/// A progress bar on stderr, shown only when stderr is a terminal and the
/// run has taken more than a second.
struct Bar {
    start: Instant,
    terminal: bool,
    shown: bool,
}

impl Bar {
    fn new() -> Bar {
        Bar {
            start: Instant::now(),
            terminal: std::io::stderr().is_terminal(),
            shown: false,
        }
    }

    fn show(&mut self, fraction: f64) {
        if !self.terminal || self.start.elapsed().as_secs_f64() < 1.0 {
            return;
        }
        let width = 40;
        let done = ((fraction.clamp(0.0, 1.0) * width as f64) as usize).min(width);
        let mut e = std::io::stderr();
        let _ = write!(
            e,
            "\rsimulate [{}{}] {:3.0}%",
            "#".repeat(done),
            " ".repeat(width - done),
            100.0 * fraction
        );
        let _ = e.flush();
        self.shown = true;
    }

    fn clear(&mut self) {
        if self.shown {
            let _ = write!(std::io::stderr(), "\r{}\r", " ".repeat(60));
            self.shown = false;
        }
    }
}

/// The outputs against time (s), one panel per output unit, the legend to
/// the right of the data.
pub fn plot(file: &Path, title: &str, sim: &Simulation, units: &[Unit]) -> Result<(), String> {
    let outputs: Vec<TimeSeries<'_>> = sim
        .outputs
        .iter()
        .enumerate()
        .map(|(k, name)| TimeSeries {
            name,
            unit: units.get(k).copied().unwrap_or_default(),
            values: sim.y.iter().map(|y| y[k]).collect(),
        })
        .collect();
    crate::plot::write_svg(file, &time_response(title, &sim.t, &outputs))
}
