//! Pole-zero maps: poles as crosses, zeros as circles, in the complex
//! plane (real part 1/s, imaginary part rad/s), one model or many overlaid.

use num_complex::Complex64;

use super::figure::{Axis, Figure, Panel, Series, Style};

fn plane(title: &str) -> Panel {
    let mut p = Panel::new(
        title,
        Axis::linear("real part (1/s)"),
        Axis::linear("imaginary part (rad/s)"),
    );
    // The imaginary axis: the stability boundary.
    p.x_marks.push(0.0);
    p.y_marks.push(0.0);
    p
}

fn points(z: &[Complex64]) -> Vec<(f64, f64)> {
    z.iter().map(|s| (s.re, s.im)).collect()
}

/// The pole-zero map of one model.
pub fn pole_zero_map(title: &str, poles: &[Complex64], zeros: &[Complex64]) -> Figure {
    let mut p = plane("poles (x) and zeros (o)");
    p.series.push(Series {
        label: format!("poles ({})", poles.len()),
        color: 0,
        style: Style::Cross,
        points: points(poles),
    });
    p.series.push(Series {
        label: format!("zeros ({})", zeros.len()),
        color: 1,
        style: Style::Circle,
        points: points(zeros),
    });
    Figure {
        title: format!("{title}: pole-zero map"),
        panels: vec![p],
    }
}

/// Poles of several models overlaid (one series per model, its label the
/// model's, e.g. the parameter values of a sample).
pub fn pole_overlay(title: &str, samples: &[(String, Vec<Complex64>)]) -> Figure {
    let mut p = plane("poles");
    for (k, (label, poles)) in samples.iter().enumerate() {
        p.series.push(Series {
            label: label.clone(),
            color: k,
            style: Style::Cross,
            points: points(poles),
        });
    }
    Figure {
        title: format!("{title}: poles over {} samples", samples.len()),
        panels: vec![p],
    }
}
