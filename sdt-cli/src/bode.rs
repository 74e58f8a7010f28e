//! `sdt bode`: Bode (magnitude and phase), singular-value and Nichols
//! plots (SVG) over the adaptive frequency grid, with structurally zero
//! channel pairs left out.

use std::path::Path;

use sdt_core::analysis::structurally_zero;
use sdt_core::linsys::logspace;

use crate::commands::{constant, io_pair, load, Outcome};
use crate::json::Json;
use crate::plot::frequency::{figure, Channels, Kind};
use crate::{Common, Failure};

/// Band and log-point count from `--wrange LO:HI:N`.
fn band(wrange: &str) -> Result<(f64, f64, usize), Failure> {
    let parts: Vec<&str> = wrange.split(':').collect();
    let [lo, hi, n] = parts.as_slice() else {
        return Err(Failure::input(format!(
            "--wrange {wrange}: expected LO:HI:N"
        )));
    };
    let lo = constant(lo).map_err(|e| Failure::input(format!("--wrange: {e}")))?;
    let hi = constant(hi).map_err(|e| Failure::input(format!("--wrange: {e}")))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| Failure::input(format!("--wrange: `{n}` is not a number of points")))?;
    if !(lo > 0.0 && hi > lo) || n < 2 {
        return Err(Failure::input(format!(
            "--wrange {wrange}: a Bode plot needs 0 < LO < HI and N >= 2"
        )));
    }
    Ok((lo, hi, n))
}

pub fn bode(
    c: &Common,
    svg: &Path,
    kind: &str,
    wrange: Option<&str>,
    log_only: bool,
    io: &[String],
    warnings: &mut Vec<String>,
) -> Outcome {
    let kind = Kind::parse(kind)
        .ok_or_else(|| Failure::input(format!("--kind {kind}: expected bode, sigma or nichols")))?;
    if log_only && wrange.is_none() {
        return Err(Failure::input(
            "--log-grid uses the grid of --wrange LO:HI:N: give it",
        ));
    }
    let l = load(c, warnings)?;
    let s = l.system()?;
    let w = match wrange {
        Some(r) => {
            let (lo, hi, n) = band(r)?;
            if log_only {
                logspace(lo, hi, n).map_err(|e| Failure::input(format!("--wrange {r}: {e}")))?
            } else {
                sdt_core::analysis::adaptive_grid(&s.damp()?, lo, hi, n)?
            }
        }
        None => s.frequency_grid(None)?,
    };
    let pairs: Vec<(usize, usize)> = if io.is_empty() {
        (0..s.ny())
            .flat_map(|o| (0..s.nu()).map(move |i| (o, i)))
            .collect()
    } else {
        io.iter()
            .map(|p| io_pair(&s, p))
            .collect::<Result<_, Failure>>()?
    };
    let r = s.freqresp(&w)?;
    let zero = structurally_zero(&s, &r, &pairs)?;
    let kept: Vec<(usize, usize)> = pairs
        .iter()
        .copied()
        .filter(|p| !zero.contains(p))
        .collect();
    let name = |&(o, i): &(usize, usize)| format!("{} / {}", s.outputs()[o], s.inputs()[i]);
    if kept.is_empty() {
        return Err(Failure {
            status: 1,
            messages: vec![format!(
                "every channel pair asked for is structurally zero (no path from the input to the output): {}",
                zero.iter().map(name).collect::<Vec<_>>().join(", ")
            )],
        });
    }
    let channels = Channels {
        inputs: s.inputs(),
        outputs: s.outputs(),
        input_units: s.input_units(),
        output_units: s.output_units(),
    };
    let fig = figure(kind, &l.model.name, &r, &channels, &kept).map_err(|e| Failure {
        status: 1,
        messages: vec![e],
    })?;
    crate::plot::write_svg(svg, &fig)
        .map_err(|e| Failure::input(format!("--svg {}: {e}", svg.display())))?;
    // Said once the plot is written: it is about what the plot shows.
    if !zero.is_empty() {
        warnings.push(format!(
            "{} channel pair(s) left out of the plot as structurally zero (no path from the input to the output): {}",
            zero.len(),
            zero.iter().map(name).collect::<Vec<_>>().join(", ")
        ));
    }
    if c.json {
        return Ok(Json::object([
            ("file", Json::Str(svg.display().to_string())),
            (
                "w",
                Json::Array(w.iter().map(|x| Json::Number(*x)).collect()),
            ),
            (
                "omitted",
                Json::Array(
                    zero.iter()
                        .map(|&(o, i)| {
                            Json::object([
                                ("output", Json::Str(s.outputs()[o].clone())),
                                ("input", Json::Str(s.inputs()[i].clone())),
                            ])
                        })
                        .collect(),
                ),
            ),
        ])
        .render());
    }
    Ok(format!(
        "wrote {} ({} curves in {} panels over {} frequencies; {} pairs left out as structurally zero)",
        svg.display(),
        fig.panels.iter().filter(|p| p.legend).map(|p| p.series.len()).sum::<usize>(),
        fig.panels.len(),
        w.len(),
        zero.len()
    ))
}
