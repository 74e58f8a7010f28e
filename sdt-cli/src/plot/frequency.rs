//! Frequency-response plots of a model: Bode magnitude and phase,
//! singular values, Nichols. Channel pairs are grouped by their unit pair
//! (output unit, input unit): one group per set of panels, so that a panel
//! never mixes m/s^2 per N with rad/s^2 per N m.

use sdt_core::linsys::Unit;
use sdt_core::FrequencyResponse;

use super::figure::{Axis, Figure, Panel, Series, Style};

/// The kind of frequency plot (`sdt bode --kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Magnitude (dB) and phase (deg) against frequency, two panels per unit pair.
    Bode,
    /// Singular values (dB) of the block of each unit pair against frequency.
    Sigma,
    /// Gain (dB) against phase (deg).
    Nichols,
}

impl Kind {
    /// `bode`, `sigma` or `nichols`.
    pub fn parse(text: &str) -> Option<Kind> {
        match text {
            "bode" => Some(Kind::Bode),
            "sigma" => Some(Kind::Sigma),
            "nichols" => Some(Kind::Nichols),
            _ => None,
        }
    }
}

/// The channels of the response plotted: names and units.
pub struct Channels<'a> {
    pub inputs: &'a [String],
    pub outputs: &'a [String],
    pub input_units: &'a [Unit],
    pub output_units: &'a [Unit],
}

/// The unit of a gain from `input` to `output`: `(m/s^2)/N`; empty when
/// both are unknown.
pub fn gain_unit(output: Unit, input: Unit) -> String {
    let wrap = |u: Unit| {
        let s = u.symbol();
        if s.contains(' ') || s.contains('/') {
            format!("({s})")
        } else {
            s.to_string()
        }
    };
    match (output.is_known(), input.is_known()) {
        (false, false) => String::new(),
        _ => format!("{}/{}", wrap(output), wrap(input)),
    }
}

/// `magnitude (dB, (m/s^2)/N)` or `magnitude (dB)`.
fn db_label(what: &str, unit: &str) -> String {
    if unit.is_empty() {
        format!("{what} (dB)")
    } else {
        format!("{what} (dB, {unit})")
    }
}

/// The channel pairs `(output, input)` of one unit pair `(output unit,
/// input unit)`.
pub type UnitGroup = ((Unit, Unit), Vec<(usize, usize)>);

/// The pairs grouped by unit pair, in order of first appearance.
pub fn groups(ch: &Channels, pairs: &[(usize, usize)]) -> Vec<UnitGroup> {
    let mut out: Vec<UnitGroup> = Vec::new();
    for &(o, i) in pairs {
        let key = (ch.output_units[o], ch.input_units[i]);
        match out.iter_mut().find(|(k, _)| *k == key) {
            Some((_, list)) => list.push((o, i)),
            None => out.push((key, vec![(o, i)])),
        }
    }
    out
}

/// Phase of one pair in degrees, unwrapped along frequency (no jumps of
/// more than 180 deg between neighbours).
pub fn unwrapped_phase_deg(r: &FrequencyResponse, o: usize, i: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(r.w.len());
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for p in r.phase(o, i) {
        let mut d = p.to_degrees();
        if let Some(q) = prev {
            let jump = d + offset - q;
            offset -= 360.0 * (jump / 360.0).round();
        }
        d += offset;
        prev = Some(d);
        out.push(d);
    }
    out
}

/// Deepest range shown on a dB axis below its top: antiresonance notches
/// do not squash the peaks.
const DB_SPAN: f64 = 200.0;

fn db_axis(label: String) -> Axis {
    Axis {
        max_span: Some(DB_SPAN),
        ..Axis::linear(label)
    }
}

/// The figure of `kind` for the pairs `(output, input)` of `r`.
/// Errors if the SVD of a singular-value plot fails.
pub fn figure(
    kind: Kind,
    title: &str,
    r: &FrequencyResponse,
    ch: &Channels,
    pairs: &[(usize, usize)],
) -> Result<Figure, String> {
    let mut panels = Vec::new();
    let freq = || Axis::log("frequency (rad/s)");
    let label = |o: usize, i: usize| format!("{} / {}", ch.outputs[o], ch.inputs[i]);
    let mut color = 0;
    for ((ou, iu), list) in groups(ch, pairs) {
        let unit = gain_unit(ou, iu);
        let heading = if unit.is_empty() {
            String::new()
        } else {
            format!("{unit}: ")
        };
        match kind {
            Kind::Bode => {
                let mut mag = Panel::new(
                    format!("{heading}magnitude"),
                    freq(),
                    db_axis(db_label("magnitude", &unit)),
                );
                let mut phase = Panel::new(
                    format!("{heading}phase"),
                    freq(),
                    Axis::linear("phase (deg)"),
                );
                phase.legend = false;
                for &(o, i) in &list {
                    let db = r.magnitude_db(o, i);
                    mag.series.push(Series {
                        label: label(o, i),
                        color,
                        style: Style::Line,
                        points: r.w.iter().copied().zip(db).collect(),
                    });
                    phase.series.push(Series {
                        label: label(o, i),
                        color,
                        style: Style::Line,
                        points: r
                            .w
                            .iter()
                            .copied()
                            .zip(unwrapped_phase_deg(r, o, i))
                            .collect(),
                    });
                    color += 1;
                }
                panels.push(mag);
                panels.push(phase);
            }
            Kind::Nichols => {
                let mut p = Panel::new(
                    format!("{heading}Nichols"),
                    Axis::linear("phase (deg)"),
                    db_axis(db_label("gain", &unit)),
                );
                for &(o, i) in &list {
                    p.series.push(Series {
                        label: label(o, i),
                        color,
                        style: Style::Line,
                        points: unwrapped_phase_deg(r, o, i)
                            .into_iter()
                            .zip(r.magnitude_db(o, i))
                            .collect(),
                    });
                    color += 1;
                }
                panels.push(p);
            }
            Kind::Sigma => {
                let sv = block_singular_values(r, &list)?;
                let mut p = Panel::new(
                    format!("{heading}singular values"),
                    freq(),
                    db_axis(db_label("singular value", &unit)),
                );
                let count = sv.first().map_or(0, Vec::len);
                for k in 0..count {
                    p.series.push(Series {
                        label: format!(
                            "sigma {} ({} outputs x {} inputs)",
                            k + 1,
                            rows(&list).len(),
                            cols(&list).len()
                        ),
                        color,
                        style: Style::Line,
                        points: r
                            .w
                            .iter()
                            .zip(&sv)
                            .map(|(w, s)| (*w, 20.0 * s[k].log10()))
                            .collect(),
                    });
                    color += 1;
                }
                panels.push(p);
            }
        }
    }
    Ok(Figure {
        title: format!(
            "{title}: {}",
            match kind {
                Kind::Bode => "Bode",
                Kind::Sigma => "singular values",
                Kind::Nichols => "Nichols",
            }
        ),
        panels,
    })
}

fn rows(list: &[(usize, usize)]) -> Vec<usize> {
    let mut v: Vec<usize> = list.iter().map(|p| p.0).collect();
    v.sort_unstable();
    v.dedup();
    v
}
fn cols(list: &[(usize, usize)]) -> Vec<usize> {
    let mut v: Vec<usize> = list.iter().map(|p| p.1).collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Singular values (largest first) at each frequency of the block of `r`
/// with the outputs and inputs of `list`.
pub fn block_singular_values(
    r: &FrequencyResponse,
    list: &[(usize, usize)],
) -> Result<Vec<Vec<f64>>, String> {
    let (rs, cs) = (rows(list), cols(list));
    r.response
        .iter()
        .zip(&r.w)
        .map(|(g, w)| {
            let block = nalgebra::DMatrix::from_fn(rs.len(), cs.len(), |a, b| g[(rs[a], cs[b])]);
            sdt_core::linalg::complex_singular_values(
                &block,
                &format!("singular values at w = {w:e} rad/s"),
            )
            .map_err(|e| e.to_string())
        })
        .collect()
}
