//! Time responses: outputs against time, one panel per output unit, so
//! that a panel never mixes m/s^2 with rad/s^2.

use sdt_core::linsys::Unit;

use super::figure::{Axis, Figure, Panel, Series, Style};

/// One output channel over time: its name, unit and one value per time.
pub struct TimeSeries<'a> {
    pub name: &'a str,
    pub unit: Unit,
    pub values: Vec<f64>,
}

/// The outputs against time `t` (s), grouped into panels by unit in order
/// of first appearance; the colour of an output is its index, the same
/// in every panel.
pub fn time_response(title: &str, t: &[f64], outputs: &[TimeSeries<'_>]) -> Figure {
    let mut panels: Vec<(Unit, Panel)> = Vec::new();
    for (k, out) in outputs.iter().enumerate() {
        let at = match panels.iter().position(|(u, _)| *u == out.unit) {
            Some(at) => at,
            None => {
                let label = if out.unit.is_known() {
                    format!("output ({})", out.unit.symbol())
                } else {
                    "output (channel units)".to_string()
                };
                panels.push((
                    out.unit,
                    Panel::new("", Axis::linear("time (s)"), Axis::linear(label)),
                ));
                panels.len() - 1
            }
        };
        panels[at].1.series.push(Series {
            label: out.name.to_string(),
            color: k,
            style: Style::Line,
            points: t.iter().copied().zip(out.values.iter().copied()).collect(),
        });
    }
    Figure {
        title: format!("{title}: time response"),
        panels: panels.into_iter().map(|(_, p)| p).collect(),
    }
}
