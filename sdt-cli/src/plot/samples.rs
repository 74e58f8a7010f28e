//! Plots across samples or a grid of parameter values, over plain data:
//! frequency curves overlaid (one curve per sample), and pole migration
//! (natural frequency and damping of each tracked mode against one
//! scheduled parameter).

use super::figure::{Axis, Figure, Panel, Series, Style};

/// One panel of curves over frequency (rad/s, log axis): its title, the y
/// axis label (with its unit), and one `(label, [(w, y)])` curve per sample.
pub struct CurvePanel {
    pub title: String,
    pub y_label: String,
    pub curves: Vec<(String, Vec<(f64, f64)>)>,
}

/// Frequency curves of several samples overlaid, one panel per
/// [`CurvePanel`] (e.g. one per unit pair); the colours of a sample are
/// the same in every panel.
pub fn frequency_overlay(title: &str, panels: Vec<CurvePanel>) -> Figure {
    let panels = panels
        .into_iter()
        .map(|cp| {
            let mut p = Panel::new(
                cp.title,
                Axis::log("frequency (rad/s)"),
                Axis {
                    max_span: Some(200.0),
                    ..Axis::linear(cp.y_label)
                },
            );
            for (k, (label, points)) in cp.curves.into_iter().enumerate() {
                p.series.push(Series {
                    label,
                    color: k,
                    style: Style::Line,
                    points,
                });
            }
            p
        })
        .collect();
    Figure {
        title: title.to_string(),
        panels,
    }
}

/// One tracked mode: its label and, per parameter value, its natural
/// frequency (rad/s) and damping ratio (`None` where it is not tracked).
pub struct TrackedMode {
    pub label: String,
    pub points: Vec<Option<(f64, f64)>>,
}

/// Pole migration against the parameter `parameter` (axis label with its
/// unit, e.g. `theta (rad)`) over `values`: natural frequency (log axis)
/// in the first panel, damping ratio in the second, one series per mode.
pub fn migration(title: &str, parameter: &str, values: &[f64], modes: &[TrackedMode]) -> Figure {
    let mut wn = Panel::new(
        "natural frequency",
        Axis::linear(parameter),
        Axis::log("natural frequency (rad/s)"),
    );
    let mut zeta = Panel::new(
        "damping ratio",
        Axis::linear(parameter),
        Axis::linear("damping ratio"),
    );
    zeta.legend = false;
    for (k, m) in modes.iter().enumerate() {
        let pick = |f: fn(&(f64, f64)) -> f64| -> Vec<(f64, f64)> {
            values
                .iter()
                .zip(&m.points)
                .map(|(v, p)| (*v, p.as_ref().map_or(f64::NAN, f)))
                .collect()
        };
        wn.series.push(Series {
            label: m.label.clone(),
            color: k,
            style: Style::Line,
            points: pick(|p| p.0),
        });
        zeta.series.push(Series {
            label: m.label.clone(),
            color: k,
            style: Style::Line,
            points: pick(|p| p.1),
        });
    }
    Figure {
        title: format!("{title}: pole migration"),
        panels: vec![wn, zeta],
    }
}
