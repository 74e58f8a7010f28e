//! Bode magnitude plot (SVG): one curve per channel pair, magnitude in dB
//! over log frequency in rad/s.

use std::path::Path;

use plotters::prelude::*;
use sdt_core::FrequencyResponse;

/// Writes the plot of the channel pairs `(output, input)`.
pub fn plot(
    file: &Path,
    title: &str,
    r: &FrequencyResponse,
    pairs: &[(usize, usize)],
) -> Result<(), String> {
    let curves: Vec<(String, Vec<(f64, f64)>)> = pairs
        .iter()
        .map(|&(o, i)| {
            let db = r.magnitude_db(o, i);
            let points =
                r.w.iter()
                    .zip(db)
                    .filter(|(_, m)| m.is_finite())
                    .map(|(w, m)| (*w, m))
                    .collect();
            (format!("{} / {}", r.outputs[o], r.inputs[i]), points)
        })
        .collect();
    let all = curves.iter().flat_map(|(_, p)| p.iter().map(|(_, m)| *m));
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
        (a.min(m), b.max(m))
    });
    let (lo, hi) = if lo.is_finite() {
        (lo - 5.0, hi + 5.0)
    } else {
        (-100.0, 0.0)
    };
    let (w0, w1) = (r.w[0], r.w[r.w.len() - 1].max(r.w[0] * 1.0001));
    let root = SVGBackend::new(file, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{title}: Bode magnitude"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((w0..w1).log_scale(), lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("frequency (rad/s)")
        .y_desc("magnitude (dB, channel units)")
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, (label, points)) in curves.into_iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if pairs.len() <= 12 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}
