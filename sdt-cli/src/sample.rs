//! `sdt sample`: the model at Latin hypercube samples or on a grid of the
//! parameter box: per point its poles, static gain and (with `--ss`) its
//! state-space matrices, or the error met there.

use std::fmt::Write;

use sdt_core::analysis::{grid, latin_hypercube, sample_models, GridAxis, Pole, SamplePoint};

use crate::commands::{constant, load, Outcome};
use crate::json::Json;
use crate::{Common, Failure};

/// One `--grid NAME=LO:HI:COUNT` (LO and HI numbers or constant
/// expressions such as `-pi/2`).
pub(crate) fn parse_axis(item: &str) -> Result<GridAxis, Failure> {
    let bad = |why: &str| Failure::input(format!("--grid {item}: {why}"));
    let (name, range) = item
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=LO:HI:COUNT"))?;
    let parts: Vec<&str> = range.split(':').collect();
    let [lo, hi, count] = parts[..] else {
        return Err(bad("expected NAME=LO:HI:COUNT"));
    };
    let lo = constant(lo).map_err(|e| bad(&format!("LO: {e}")))?;
    let hi = constant(hi).map_err(|e| bad(&format!("HI: {e}")))?;
    let count: usize = count
        .trim()
        .parse()
        .map_err(|_| bad("COUNT must be a whole number of at least 1"))?;
    if count == 0 {
        return Err(bad("COUNT must be a whole number of at least 1"));
    }
    if count > 1 && lo >= hi {
        return Err(bad("LO must be below HI"));
    }
    Ok(GridAxis {
        name: name.trim().to_string(),
        lo,
        hi,
        count,
    })
}

/// A pole as `sdt poles` writes it.
pub(crate) fn pole_json(p: &Pole) -> Json {
    Json::object([
        ("re", Json::Number(p.re)),
        ("im", Json::Number(p.im)),
        ("wn", Json::Number(p.wn)),
        ("zeta", p.zeta.map_or(Json::Null, Json::Number)),
    ])
}

/// The plots asked for (`--svg-poles`, `--svg-bode`, `--svg-migration`,
/// and the channels of the gain plot).
pub struct Plots<'a> {
    pub poles: Option<&'a std::path::Path>,
    pub bode: Option<&'a std::path::Path>,
    pub migration: Option<&'a std::path::Path>,
    pub io: &'a [String],
}

/// Most points a run evaluates (a grid's product of counts included):
/// beyond it the output is no longer something to read or parse whole.
const MAX_POINTS: usize = 1_000_000;

pub fn sample(
    c: &Common,
    n: Option<usize>,
    seed: u64,
    grids: &[String],
    ss: bool,
    plots: &Plots,
    warnings: &mut Vec<String>,
) -> Outcome {
    let axes: Vec<GridAxis> = grids
        .iter()
        .map(|g| parse_axis(g))
        .collect::<Result<_, _>>()?;
    match (n, axes.is_empty()) {
        (Some(_), false) => {
            return Err(Failure::input(
                "--n and --grid exclude each other: give samples or a grid",
            ))
        }
        (None, true) => {
            return Err(Failure::input(
                "give --n N (random samples) or --grid NAME=LO:HI:COUNT (repeatable)",
            ))
        }
        (Some(0), _) => return Err(Failure::input("--n must be at least 1")),
        (Some(k), _) if k > MAX_POINTS => {
            return Err(Failure::input(format!(
                "--n {k}: at most {MAX_POINTS} points"
            )))
        }
        _ => {}
    }
    let total = axes
        .iter()
        .try_fold(1usize, |acc, a| acc.checked_mul(a.count));
    if total.is_none_or(|t| t > MAX_POINTS) {
        return Err(Failure::input(format!(
            "--grid: the product of the counts exceeds {MAX_POINTS} points"
        )));
    }
    if plots.migration.is_some() && axes.len() != 1 {
        return Err(Failure::input(format!(
            "--svg-migration plots the modes against one parameter: it needs exactly one --grid (got {})",
            axes.len()
        )));
    }
    if !plots.io.is_empty() && plots.bode.is_none() {
        return Err(Failure::input(
            "--io picks the channels of --svg-bode: give it",
        ));
    }
    let l = load(c, warnings)?;
    let lft = &l.lft;
    let points = match n {
        Some(k) => latin_hypercube(&lft.parameters(), k, seed),
        None => grid(lft, &axes)?,
    };
    let run = sample_models(lft, &points, |_, _| ());
    let refused = run.iter().filter(|p| p.result.is_err()).count();
    if refused > 0 {
        warnings.push(format!(
            "{refused} of {} points have no model (singular there): see their `error`",
            run.len()
        ));
    }
    let title = &l.model.name;
    if let Some(file) = plots.poles {
        crate::sample_plots::poles(file, title, &run)?;
    }
    if let Some(file) = plots.bode {
        let omitted = crate::sample_plots::bode(file, title, &run, plots.io)?;
        if !omitted.is_empty() {
            warnings.push(format!(
                "--svg-bode: {} channel pair(s) left out as structurally zero at every point: {}",
                omitted.len(),
                omitted
                    .iter()
                    .map(|(o, i)| format!("{o} / {i}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    if let (Some(file), [axis]) = (plots.migration, axes.as_slice()) {
        let angle = lft
            .parameters()
            .iter()
            .any(|p| p.name() == axis.name && p.is_angle());
        crate::sample_plots::migration_plot(file, title, &run, &axis.name, angle)?;
    }
    if c.json {
        let list = run.iter().map(|p| point_json(p, ss)).collect();
        return Ok(Json::object([
            ("points", Json::Array(list)),
            ("inputs", Json::strings(lft.inputs())),
            ("outputs", Json::strings(lft.outputs())),
        ])
        .render());
    }
    Ok(table(&run, &points.names))
}

fn point_json(p: &SamplePoint, ss: bool) -> Json {
    let params = Json::Object(
        p.params
            .iter()
            .map(|(n, v)| (n.clone(), Json::Number(*v)))
            .collect(),
    );
    let m = match &p.result {
        Err(e) => {
            return Json::object([("params", params), ("error", Json::Str(e.to_string()))]);
        }
        Ok(m) => m,
    };
    let dcgain = Json::Array(
        m.dcgain
            .gain
            .iter()
            .map(|r| {
                Json::Array(
                    r.iter()
                        .map(|x| x.map_or(Json::Null, Json::Number))
                        .collect(),
                )
            })
            .collect(),
    );
    let mut pairs = vec![
        ("params".to_string(), params),
        (
            "poles".to_string(),
            Json::Array(m.poles.iter().map(pole_json).collect()),
        ),
        ("dcgain".to_string(), dcgain),
    ];
    if ss {
        let s = &m.system;
        for (k, x) in [("a", s.a()), ("b", s.b()), ("c", s.c()), ("d", s.d())] {
            pairs.push((k.to_string(), Json::matrix(x)));
        }
    }
    Json::Object(pairs)
}

/// One line per point: the parameter values, the count of poles, the
/// slowest oscillatory pole (wn, zeta) and the integrators; or the error.
fn table(run: &[SamplePoint], names: &[String]) -> String {
    let mut out = format!("{} points\n", run.len());
    let mut head = format!("{:>6}", "point");
    for n in names {
        let _ = write!(head, " {n:>14}");
    }
    let _ = write!(
        head,
        " {:>6} {:>14} {:>11} {:>11}",
        "poles", "slowest wn", "its zeta", "integrators"
    );
    let _ = writeln!(out, "{head}");
    for (k, p) in run.iter().enumerate() {
        let mut line = format!("{:>6}", k + 1);
        for (_, v) in &p.params {
            let _ = write!(line, " {v:>14.6e}");
        }
        match &p.result {
            Err(e) => {
                let _ = write!(line, "  error: {e}");
            }
            Ok(m) => {
                let slowest = m
                    .poles
                    .iter()
                    .filter(|q| q.im > 0.0)
                    .find_map(|q| q.zeta.map(|z| (q.wn, z)));
                let integrators = m.poles.iter().filter(|q| q.wn == 0.0).count();
                let (wn, zeta) = slowest.map_or(("-".to_string(), "-".to_string()), |(w, z)| {
                    (format!("{w:.6e}"), format!("{z:.4e}"))
                });
                let _ = write!(
                    line,
                    " {:>6} {wn:>14} {zeta:>11} {integrators:>11}",
                    m.poles.len()
                );
            }
        }
        let _ = writeln!(out, "{}", line.replace(['\n', '\r'], " "));
    }
    out.trim_end().to_string()
}
