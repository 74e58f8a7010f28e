//! The plots of `sdt sample` (`--svg-poles`, `--svg-bode`,
//! `--svg-migration`): the models of the points that have one, overlaid.

use std::path::Path;

use num_complex::Complex64;
use sdt_core::analysis::{structurally_zero, track_poles, Pole, SamplePoint};

use crate::commands::io_pair;
use crate::plot::frequency::{block_singular_values, gain_unit, groups, Channels};
use crate::plot::poles::pole_overlay;
use crate::plot::samples::{frequency_overlay, migration, CurvePanel, TrackedMode};
use crate::Failure;

/// `theta=0.3, m_hub=900`.
fn point_label(p: &SamplePoint) -> String {
    p.params
        .iter()
        .map(|(n, v)| format!("{n}={v:.4}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn write(file: &Path, option: &str, fig: &crate::plot::Figure) -> Result<(), Failure> {
    crate::plot::write_svg(file, fig)
        .map_err(|e| Failure::input(format!("{option} {}: {e}", file.display())))
}

fn numerical(e: impl ToString) -> Failure {
    Failure {
        status: 1,
        messages: vec![e.to_string()],
    }
}

fn complex(poles: &[Pole]) -> Vec<Complex64> {
    poles.iter().map(|p| Complex64::new(p.re, p.im)).collect()
}

/// The poles of every point that has a model, one series per point.
pub fn poles(file: &Path, title: &str, run: &[SamplePoint]) -> Result<(), Failure> {
    let samples: Vec<(String, Vec<Complex64>)> = run
        .iter()
        .filter_map(|p| {
            p.result
                .as_ref()
                .ok()
                .map(|m| (point_label(p), complex(&m.poles)))
        })
        .collect();
    write(file, "--svg-poles", &pole_overlay(title, &samples))
}

/// Per unit pair of the channels (`io`, default all), the largest
/// singular value of the block of that unit pair at every point that has
/// a model (the Bode magnitude when the block is one pair), each over its
/// own adaptive grid on a band common to all points. Pairs that are
/// structurally zero at every point are left out (returned, for a
/// warning).
pub fn bode(
    file: &Path,
    title: &str,
    run: &[SamplePoint],
    io: &[String],
) -> Result<Vec<(String, String)>, Failure> {
    let models: Vec<(&SamplePoint, &sdt_core::StateSpace)> = run
        .iter()
        .filter_map(|p| p.result.as_ref().ok().map(|m| (p, &m.system)))
        .collect();
    let Some((_, first)) = models.first() else {
        return Err(numerical("--svg-bode: no point has a model to plot"));
    };
    let pairs: Vec<(usize, usize)> = if io.is_empty() {
        (0..first.ny())
            .flat_map(|o| (0..first.nu()).map(move |i| (o, i)))
            .collect()
    } else {
        io.iter()
            .map(|p| io_pair(first, p))
            .collect::<Result<_, Failure>>()?
    };
    // The band that covers every point's default band.
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for (_, s) in &models {
        let ((a, b), _) = s.bode_band()?;
        (lo, hi) = (lo.min(a), hi.max(b));
    }
    let mut responses = Vec::with_capacity(models.len());
    let mut nonzero = vec![false; pairs.len()];
    for (_, s) in &models {
        let w = s.frequency_grid(Some((lo, hi)))?;
        let r = s.freqresp(&w)?;
        let zero = structurally_zero(s, &r, &pairs)?;
        for (k, p) in pairs.iter().enumerate() {
            nonzero[k] |= !zero.contains(p);
        }
        responses.push(r);
    }
    let kept: Vec<(usize, usize)> = pairs
        .iter()
        .zip(&nonzero)
        .filter(|(_, nz)| **nz)
        .map(|(p, _)| *p)
        .collect();
    let omitted: Vec<(String, String)> = pairs
        .iter()
        .zip(&nonzero)
        .filter(|(_, nz)| !**nz)
        .map(|(&(o, i), _)| (first.outputs()[o].clone(), first.inputs()[i].clone()))
        .collect();
    if kept.is_empty() {
        return Err(numerical(
            "--svg-bode: every channel pair asked for is structurally zero at every point",
        ));
    }
    let ch = Channels {
        inputs: first.inputs(),
        outputs: first.outputs(),
        input_units: first.input_units(),
        output_units: first.output_units(),
    };
    let mut panels = Vec::new();
    for ((ou, iu), list) in groups(&ch, &kept) {
        let unit = gain_unit(ou, iu);
        let (what, heading) = if list.len() == 1 {
            let (o, i) = list[0];
            ("magnitude", format!("{} / {}", ch.outputs[o], ch.inputs[i]))
        } else {
            (
                "largest singular value",
                format!("{} channel pairs", list.len()),
            )
        };
        let y_label = if unit.is_empty() {
            format!("{what} (dB)")
        } else {
            format!("{what} (dB, {unit})")
        };
        let mut curves = Vec::new();
        for ((p, _), r) in models.iter().zip(&responses) {
            let sv = block_singular_values(r, &list).map_err(numerical)?;
            curves.push((
                point_label(p),
                r.w.iter()
                    .zip(&sv)
                    .map(|(w, s)| (*w, 20.0 * s[0].log10()))
                    .collect(),
            ));
        }
        panels.push(CurvePanel {
            title: if unit.is_empty() {
                heading
            } else {
                format!("{unit}: {heading}")
            },
            y_label,
            curves,
        });
    }
    let fig = frequency_overlay(
        &format!("{title}: {} over {} points", "gain", models.len()),
        panels,
    );
    write(file, "--svg-bode", &fig)?;
    Ok(omitted)
}

/// Natural frequency and damping of each mode against the one grid
/// parameter `name` (`angle`: in rad), modes tracked continuously
/// (`analysis::migration`); points without a model are skipped.
pub fn migration_plot(
    file: &Path,
    title: &str,
    run: &[SamplePoint],
    name: &str,
    angle: bool,
) -> Result<(), Failure> {
    let (values, sets): (Vec<f64>, Vec<Vec<Complex64>>) = run
        .iter()
        .filter_map(|p| {
            let m = p.result.as_ref().ok()?;
            let v = p.params.iter().find(|(n, _)| n == name)?.1;
            Some((v, complex(&m.poles)))
        })
        .unzip();
    if values.len() < 2 {
        return Err(numerical(
            "--svg-migration: fewer than two grid points have a model",
        ));
    }
    // `damp` has already set the origin's poles to exactly 0.
    let tracks = track_poles(&values, &sets, 0.0)?;
    let modes: Vec<TrackedMode> = tracks
        .iter()
        .filter(|t| t.wn.iter().flatten().any(|w| *w > 0.0))
        .map(|t| {
            let first =
                t.wn.iter()
                    .flatten()
                    .find(|w| **w > 0.0)
                    .copied()
                    .unwrap_or(0.0);
            TrackedMode {
                label: format!("mode at {first:.4} rad/s"),
                points: t
                    .wn
                    .iter()
                    .zip(&t.zeta)
                    .map(|(w, z)| match (w, z) {
                        (Some(w), Some(z)) => Some((*w, *z)),
                        _ => None,
                    })
                    .collect(),
            }
        })
        .collect();
    let axis = if angle {
        format!("{name} (rad)")
    } else {
        name.to_string()
    };
    write(
        file,
        "--svg-migration",
        &migration(title, &axis, &values, &modes),
    )
}
