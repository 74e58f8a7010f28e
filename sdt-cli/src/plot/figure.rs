//! A figure of stacked panels drawn as SVG text: axes with ticks and
//! labels, series as polylines or markers, a legend to the right of each
//! panel (outside the data area, one entry per series, any number of them:
//! the panel grows to fit its legend).
//!
//! Everything that is measured on the canvas (tick labels, legend text) is
//! placed from an estimate of its width (0.6 em per character, generous
//! for sans-serif), so that nothing is clipped. The elements carry classes
//! (`panel`, `frame`, `series`, `tick-x`, `tick-y`, `axis-label`,
//! `legend-entry`) that tests and style sheets can find.

use std::fmt::Write;

/// Width of the data area of every panel, px.
const PLOT_WIDTH: f64 = 560.0;
/// Smallest height of the data area of a panel, px.
const PLOT_HEIGHT: f64 = 220.0;
/// Font sizes, px.
const TICK_FONT: f64 = 11.0;
const LABEL_FONT: f64 = 13.0;
const TITLE_FONT: f64 = 16.0;
/// Height of one legend entry, px.
const LEGEND_ROW: f64 = 16.0;
const MARGIN: f64 = 10.0;

/// Estimated width of `text` at font size `size` (px): 0.6 em per
/// character, the average of sans-serif text.
pub fn text_width(text: &str, size: f64) -> f64 {
    0.6 * size * text.chars().count() as f64
}

/// The room kept for `text` on the canvas: its estimated width and 20 %
/// (wide letters, another font).
fn room(text: &str, size: f64) -> f64 {
    1.2 * text_width(text, size)
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A line through the points (a non-finite point breaks it).
    Line,
    /// A cross at each point (poles).
    Cross,
    /// A circle at each point (zeros).
    Circle,
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Colour index (into a 10-colour palette; past 10 lines are dashed).
    pub color: usize,
    pub style: Style,
    /// `(x, y)` in axis units.
    pub points: Vec<(f64, f64)>,
}

/// One axis: its label (with the unit) and scale.
#[derive(Debug, Clone)]
pub struct Axis {
    pub label: String,
    pub log: bool,
    /// Fixed range; `None`: from the data.
    pub range: Option<(f64, f64)>,
    /// Lower limit as `top - span` at most (dB axes: deep notches do not
    /// squash the peaks).
    pub max_span: Option<f64>,
}

impl Axis {
    pub fn linear(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            log: false,
            range: None,
            max_span: None,
        }
    }
    pub fn log(label: impl Into<String>) -> Self {
        Axis {
            log: true,
            ..Axis::linear(label)
        }
    }
}

/// One panel: axes, series, and whether its legend is drawn.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub legend: bool,
    /// Lines drawn across the data area at these x values (e.g. the
    /// imaginary axis of a pole map), dotted.
    pub x_marks: Vec<f64>,
    pub y_marks: Vec<f64>,
}

impl Panel {
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Panel {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
            legend: true,
            x_marks: Vec::new(),
            y_marks: Vec::new(),
        }
    }
}

/// A figure: a title and panels stacked from top to bottom.
#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
}

const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
    "#7f7f7f", "#bcbd22",
];
const DASHES: [&str; 4] = ["", "6 3", "2 2", "8 3 2 3"];

fn color(k: usize) -> &'static str {
    PALETTE[k % PALETTE.len()]
}
fn dash(k: usize) -> &'static str {
    DASHES[(k / PALETTE.len()) % DASHES.len()]
}

/// Text escaped for SVG content and attributes.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The range of an axis and its ticks `(value, label)`.
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
    ticks: Vec<(f64, String)>,
}

impl Scale {
    fn new(axis: &Axis, values: &mut dyn Iterator<Item = f64>) -> Scale {
        let (mut lo, mut hi) = axis.range.unwrap_or_else(|| {
            values
                .filter(|v| v.is_finite() && (!axis.log || *v > 0.0))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                })
        });
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = if axis.log { (0.1, 10.0) } else { (-1.0, 1.0) };
        }
        if let Some(span) = axis.max_span {
            lo = lo.max(hi - span);
        }
        if axis.log {
            if hi <= lo {
                (lo, hi) = (lo / 2.0, hi * 2.0);
            }
            let ticks = log_ticks(lo, hi);
            return Scale {
                lo,
                hi,
                log: true,
                ticks,
            };
        }
        if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
            let pad = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
            (lo, hi) = (lo - pad, hi + pad);
        } else if axis.range.is_none() {
            let pad = 0.05 * (hi - lo);
            (lo, hi) = (lo - pad, hi + pad);
        }
        let step = nice_step((hi - lo) / 6.0);
        let digits = (-step.log10().floor()).max(0.0) as usize;
        let mut ticks = Vec::new();
        let mut t = (lo / step).ceil() * step;
        while t <= hi + 1e-9 * step {
            // -0 prints as 0.
            let v = if t.abs() < 1e-9 * step { 0.0 } else { t };
            ticks.push((v, linear_label(v, step, digits)));
            t += step;
        }
        Scale {
            lo,
            hi,
            log: false,
            ticks,
        }
    }

    /// Position in [0, 1] of `v` along the axis.
    fn frac(&self, v: f64) -> f64 {
        if self.log {
            (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }
}

/// 1, 2 or 5 times a power of ten, at least `raw`.
fn nice_step(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

fn linear_label(v: f64, step: f64, digits: usize) -> String {
    if step >= 1e5 || (step < 1e-3 && v != 0.0) {
        format!("{v:.1e}")
    } else {
        format!("{v:.digits$}")
    }
}

/// Decades inside `[lo, hi]` (with 2 and 5 when fewer than three decades
/// are visible), labelled `0.01 .. 1000`, then `1e4`.
fn log_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let few = b - a <= 2;
    let mut ticks = Vec::new();
    for k in a..=b {
        for m in if few {
            &[1.0, 2.0, 5.0][..]
        } else {
            &[1.0][..]
        } {
            let v = m * 10f64.powi(k);
            if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                let label = if (-2..=3).contains(&k) {
                    let digits = (-k).max(0) as usize;
                    format!("{v:.digits$}")
                } else {
                    format!("{m}e{k}")
                };
                ticks.push((v, label));
            }
        }
    }
    ticks
}

/// The figure as an SVG document.
pub fn render(fig: &Figure) -> String {
    // Scales first: the left margin must hold the widest y tick label.
    let scales: Vec<(Scale, Scale)> = fig
        .panels
        .iter()
        .map(|p| {
            let mut xs = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0));
            let mut ys = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1));
            (Scale::new(&p.x, &mut xs), Scale::new(&p.y, &mut ys))
        })
        .collect();
    let widest_y = scales
        .iter()
        .flat_map(|(_, y)| y.ticks.iter().map(|t| room(&t.1, TICK_FONT)))
        .fold(0.0f64, f64::max);
    let left = MARGIN + LABEL_FONT * 1.6 + widest_y + 8.0;
    let right_of_plot = left + PLOT_WIDTH;
    let widest_legend = fig
        .panels
        .iter()
        .filter(|p| p.legend)
        .flat_map(|p| p.series.iter().map(|s| room(&s.label, TICK_FONT)))
        .fold(0.0f64, f64::max);
    // The last x tick label may stick out half its width past the frame.
    let widest_x = scales
        .iter()
        .flat_map(|(x, _)| x.ticks.iter().map(|t| room(&t.1, TICK_FONT)))
        .fold(0.0f64, f64::max);
    let legend_x = right_of_plot + 16.0;
    let width = (legend_x + 30.0 + widest_legend + MARGIN)
        .max(right_of_plot + widest_x / 2.0 + MARGIN)
        .ceil();
    let heights: Vec<f64> = fig
        .panels
        .iter()
        .map(|p| {
            let rows = if p.legend { p.series.len() } else { 0 };
            PLOT_HEIGHT.max(rows as f64 * LEGEND_ROW + 8.0)
        })
        .collect();
    // Per panel: its title above, the x tick labels and x label below.
    let above = LABEL_FONT + 10.0;
    let below = TICK_FONT + 8.0 + LABEL_FONT + 12.0;
    let top = MARGIN + TITLE_FONT + 8.0;
    let height = (top + heights.iter().map(|h| h + above + below).sum::<f64>() + MARGIN).ceil();

    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        out,
        r#"<rect width="{width}" height="{height}" fill="white"/>"#
    );
    let _ = writeln!(
        out,
        r#"<text class="title" x="{}" y="{}" font-size="{TITLE_FONT}" text-anchor="middle">{}</text>"#,
        width / 2.0,
        MARGIN + TITLE_FONT,
        escape(&fig.title)
    );
    let mut y0 = top;
    for (k, ((panel, (xs, ys)), h)) in fig.panels.iter().zip(&scales).zip(&heights).enumerate() {
        let y_top = y0 + above;
        draw_panel(
            &mut out, k, panel, xs, ys, left, y_top, *h, legend_x, widest_y,
        );
        y0 = y_top + h + below;
    }
    out.push_str("</svg>\n");
    out
}

#[allow(clippy::too_many_arguments)]
fn draw_panel(
    out: &mut String,
    k: usize,
    panel: &Panel,
    xs: &Scale,
    ys: &Scale,
    left: f64,
    top: f64,
    h: f64,
    legend_x: f64,
    widest_y: f64,
) {
    let w = PLOT_WIDTH;
    let px = |x: f64| left + xs.frac(x) * w;
    let py = |y: f64| top + (1.0 - ys.frac(y)) * h;
    let _ = writeln!(out, r#"<g class="panel" id="panel{k}">"#);
    let _ = writeln!(
        out,
        r#"<clipPath id="clip{k}"><rect x="{left}" y="{top}" width="{w}" height="{h}"/></clipPath>"#
    );
    let _ = writeln!(
        out,
        r#"<text class="panel-title" x="{}" y="{}" font-size="{LABEL_FONT}" text-anchor="middle">{}</text>"#,
        left + w / 2.0,
        top - 6.0,
        escape(&panel.title)
    );
    // Grid and ticks.
    for (v, label) in &xs.ticks {
        let x = px(*v);
        let _ = writeln!(
            out,
            "<line x1=\"{x:.2}\" y1=\"{top}\" x2=\"{x:.2}\" y2=\"{}\" stroke=\"#e0e0e0\"/>",
            top + h
        );
        let _ = writeln!(
            out,
            r#"<text class="tick-x" x="{x:.2}" y="{:.2}" font-size="{TICK_FONT}" text-anchor="middle">{}</text>"#,
            top + h + TICK_FONT + 4.0,
            escape(label)
        );
    }
    for (v, label) in &ys.ticks {
        let y = py(*v);
        let _ = writeln!(
            out,
            "<line x1=\"{left}\" y1=\"{y:.2}\" x2=\"{}\" y2=\"{y:.2}\" stroke=\"#e0e0e0\"/>",
            left + w
        );
        let _ = writeln!(
            out,
            r#"<text class="tick-y" x="{:.2}" y="{:.2}" font-size="{TICK_FONT}" text-anchor="end">{}</text>"#,
            left - 6.0,
            y + TICK_FONT * 0.35,
            escape(label)
        );
    }
    for &m in &panel.x_marks {
        if m >= xs.lo && m <= xs.hi {
            let x = px(m);
            let _ = writeln!(
                out,
                "<line x1=\"{x:.2}\" y1=\"{top}\" x2=\"{x:.2}\" y2=\"{}\" stroke=\"#808080\" stroke-dasharray=\"3 3\"/>",
                top + h
            );
        }
    }
    for &m in &panel.y_marks {
        if m >= ys.lo && m <= ys.hi {
            let y = py(m);
            let _ = writeln!(
                out,
                "<line x1=\"{left}\" y1=\"{y:.2}\" x2=\"{}\" y2=\"{y:.2}\" stroke=\"#808080\" stroke-dasharray=\"3 3\"/>",
                left + w
            );
        }
    }
    // Axis labels: x centred below the tick labels, y rotated left of them.
    let _ = writeln!(
        out,
        r#"<text class="axis-label" x="{:.2}" y="{:.2}" font-size="{LABEL_FONT}" text-anchor="middle">{}</text>"#,
        left + w / 2.0,
        top + h + TICK_FONT + 8.0 + LABEL_FONT,
        escape(&panel.x.label)
    );
    let ylx = left - 6.0 - widest_y - 8.0;
    let yly = top + h / 2.0;
    // A long label (a compound unit) is set smaller to fit the panel's height.
    let size = LABEL_FONT.min(h / (0.6 * panel.y.label.chars().count().max(1) as f64));
    let _ = writeln!(
        out,
        r#"<text class="axis-label" x="{ylx:.2}" y="{yly:.2}" font-size="{size:.2}" text-anchor="middle" transform="rotate(-90 {ylx:.2} {yly:.2})">{}</text>"#,
        escape(&panel.y.label)
    );
    // Series, clipped to the data area.
    let _ = writeln!(out, r#"<g clip-path="url(#clip{k})">"#);
    let inside = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!xs.log || x > 0.0) && (!ys.log || y > 0.0)
    };
    for s in &panel.series {
        let c = color(s.color);
        let _ = writeln!(
            out,
            r#"<g class="series" data-label="{}">"#,
            escape(&s.label)
        );
        match s.style {
            Style::Line => {
                let dashing = match dash(s.color) {
                    "" => String::new(),
                    d => format!(r#" stroke-dasharray="{d}""#),
                };
                // A non-finite point (or one off a log axis) breaks the line.
                for run in s.points.split(|(x, y)| !inside(*x, *y)) {
                    if run.is_empty() {
                        continue;
                    }
                    let pts: Vec<String> = run
                        .iter()
                        .map(|(x, y)| {
                            format!(
                                "{:.2},{:.2}",
                                px(*x),
                                py(y.clamp(ys.lo - (ys.hi - ys.lo), ys.hi + (ys.hi - ys.lo)))
                            )
                        })
                        .collect();
                    let _ = writeln!(
                        out,
                        r#"<polyline fill="none" stroke="{c}" stroke-width="1.5"{dashing} points="{}"/>"#,
                        pts.join(" ")
                    );
                }
            }
            Style::Cross => {
                for &(x, y) in s.points.iter().filter(|(x, y)| inside(*x, *y)) {
                    let (x, y) = (px(x), py(y));
                    let _ = writeln!(
                        out,
                        r#"<path class="marker" d="M{:.2},{:.2}L{:.2},{:.2}M{:.2},{:.2}L{:.2},{:.2}" stroke="{c}" stroke-width="1.5"/>"#,
                        x - 4.0,
                        y - 4.0,
                        x + 4.0,
                        y + 4.0,
                        x - 4.0,
                        y + 4.0,
                        x + 4.0,
                        y - 4.0
                    );
                }
            }
            Style::Circle => {
                for &(x, y) in s.points.iter().filter(|(x, y)| inside(*x, *y)) {
                    let _ = writeln!(
                        out,
                        r#"<circle class="marker" cx="{:.2}" cy="{:.2}" r="4" fill="none" stroke="{c}" stroke-width="1.5"/>"#,
                        px(x),
                        py(y)
                    );
                }
            }
        }
        out.push_str("</g>\n");
    }
    out.push_str("</g>\n");
    let _ = writeln!(
        out,
        r#"<rect class="frame" x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="black"/>"#
    );
    if panel.legend && !panel.series.is_empty() {
        out.push_str("<g class=\"legend\">\n");
        for (i, s) in panel.series.iter().enumerate() {
            let y = top + 4.0 + LEGEND_ROW * (i as f64 + 0.5);
            let c = color(s.color);
            match s.style {
                Style::Line => {
                    let dashing = match dash(s.color) {
                        "" => String::new(),
                        d => format!(r#" stroke-dasharray="{d}""#),
                    };
                    let _ = writeln!(
                        out,
                        r#"<line x1="{legend_x}" y1="{y:.2}" x2="{}" y2="{y:.2}" stroke="{c}" stroke-width="2"{dashing}/>"#,
                        legend_x + 22.0
                    );
                }
                Style::Cross => {
                    let x = legend_x + 11.0;
                    let _ = writeln!(
                        out,
                        r#"<path d="M{:.2},{:.2}L{:.2},{:.2}M{:.2},{:.2}L{:.2},{:.2}" stroke="{c}" stroke-width="1.5"/>"#,
                        x - 4.0,
                        y - 4.0,
                        x + 4.0,
                        y + 4.0,
                        x - 4.0,
                        y + 4.0,
                        x + 4.0,
                        y - 4.0
                    );
                }
                Style::Circle => {
                    let _ = writeln!(
                        out,
                        r#"<circle cx="{}" cy="{y:.2}" r="4" fill="none" stroke="{c}" stroke-width="1.5"/>"#,
                        legend_x + 11.0
                    );
                }
            }
            let _ = writeln!(
                out,
                r#"<text class="legend-entry" x="{}" y="{:.2}" font-size="{TICK_FONT}">{}</text>"#,
                legend_x + 28.0,
                y + TICK_FONT * 0.35,
                escape(&s.label)
            );
        }
        out.push_str("</g>\n");
    }
    out.push_str("</g>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        let axis = Axis::linear("y");
        let s = Scale::new(&axis, &mut [-93.2, 17.5].into_iter());
        assert!(s.ticks.len() >= 4 && s.ticks.len() <= 13, "{:?}", s.ticks);
        assert!(s.ticks.iter().all(|(v, _)| *v >= s.lo && *v <= s.hi));
        assert!(s.ticks.iter().any(|(_, l)| l == "0"));
        let s = Scale::new(&Axis::log("w"), &mut [0.01, 1000.0].into_iter());
        let labels: Vec<&str> = s.ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(labels, ["0.01", "0.1", "1", "10", "100", "1000"]);
        let s = Scale::new(&Axis::log("w"), &mut [2e-5, 3e5].into_iter());
        assert_eq!(s.ticks.first().unwrap().1, "1e-4");
        assert_eq!(s.ticks.last().unwrap().1, "1e5");
        let s = Scale::new(&Axis::log("w"), &mut [3.0, 40.0].into_iter());
        let labels: Vec<&str> = s.ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(labels, ["5", "10", "20"]);
    }
}
