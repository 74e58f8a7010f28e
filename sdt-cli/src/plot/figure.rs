//! A figure of stacked panels drawn with plotters' SVG backend: axes with
//! ticks and labels, series as lines or markers, a legend to the right of
//! each panel in its own drawing area (outside the data area, one entry per
//! series, any number of them: the panel grows to fit its legend).
//!
//! The canvas is sized from an estimate of the width of every text that
//! sits in a margin (tick labels, legend entries): 0.6 em per character,
//! generous for sans-serif, plus 20 %, so that nothing is clipped.
//!
//! The SVG plotters writes has no classes. Each kind of text has its own
//! font size ([`TICK_FONT`], [`LEGEND_FONT`], [`LABEL_FONT`],
//! [`PANEL_TITLE_FONT`], [`TITLE_FONT`]; the y-axis label is the rotated
//! text), each panel starts with its frame (the one unfilled `<rect>`), and
//! each series has its own colour, that of its legend sample.

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Width of the data area of every panel, px.
pub const PLOT_WIDTH: f64 = 560.0;
/// Smallest height of the data area of a panel, px.
pub const PLOT_HEIGHT: f64 = 220.0;
/// Font size of tick labels, px.
pub const TICK_FONT: f64 = 11.0;
/// Font size of legend entries, px.
pub const LEGEND_FONT: f64 = 12.0;
/// Font size of axis labels, px (the y label is set smaller when it is
/// longer than its panel is high).
pub const LABEL_FONT: f64 = 13.0;
/// Font size of panel titles, px.
pub const PANEL_TITLE_FONT: f64 = 14.0;
/// Font size of the figure title, px.
pub const TITLE_FONT: f64 = 16.0;
/// Height of one legend entry, px.
const LEGEND_ROW: f64 = 16.0;
const MARGIN: f64 = 10.0;
/// Length of plotters' tick marks, px.
const TICK_MARK: f64 = 5.0;
/// Tick labels asked of plotters per axis (at most).
const LABELS: usize = 8;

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

/// A text style of SVG font size `px`: plotters writes `size / 1.24`.
fn font(px: f64) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", px * 1.24).into_font())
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

/// The first ten colours; past ten, hues a golden angle apart (plotters'
/// palettes repeat after 21 colours and hold black and grey), so that every
/// series of a panel has its own colour.
const PALETTE: [(u8, u8, u8); 10] = [
    (0x1f, 0x77, 0xb4),
    (0xd6, 0x27, 0x28),
    (0x2c, 0xa0, 0x2c),
    (0xff, 0x7f, 0x0e),
    (0x94, 0x67, 0xbd),
    (0x8c, 0x56, 0x4b),
    (0xe3, 0x77, 0xc2),
    (0x17, 0xbe, 0xcf),
    (0x7f, 0x7f, 0x7f),
    (0xbc, 0xbd, 0x22),
];

fn color(k: usize) -> RGBColor {
    match PALETTE.get(k) {
        Some(&(r, g, b)) => RGBColor(r, g, b),
        None => {
            let k = k - PALETTE.len();
            let hue = (k as f64 * 0.618_033_988_75).fract();
            let lightness = [0.35, 0.5, 0.42][k % 3];
            let c = HSLColor(hue, 0.75, lightness).to_rgba();
            RGBColor(c.0, c.1, c.2)
        }
    }
}

/// The drawn range of an axis: the fixed one, or that of the finite data
/// (positive data on a log axis) with 5 % padding on a linear axis; at
/// most `max_span` below the top.
fn range(axis: &Axis, values: &mut dyn Iterator<Item = f64>) -> (f64, f64) {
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
    // A linear span that overflows leaves plotters no ticks to find; its
    // log ticks over 1e-300 .. 1e300 do not finish (measured), over
    // 1e-100 .. 1e100 they do.
    let edge = if axis.log {
        (1e-100, 1e100)
    } else {
        (-1e300, 1e300)
    };
    (lo, hi) = (lo.clamp(edge.0, edge.1), hi.clamp(edge.0, edge.1));
    if let Some(span) = axis.max_span {
        lo = lo.max(hi - span);
    }
    if axis.log {
        if hi <= lo {
            (lo, hi) = (lo / 2.0, hi * 2.0);
        }
        return (lo, hi);
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let pad = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        (lo, hi) = (lo - pad, hi + pad);
    } else if axis.range.is_none() {
        let pad = 0.05 * (hi - lo);
        (lo, hi) = (lo - pad, hi + pad);
    }
    (lo, hi)
}

/// An axis as plotters draws it: its range, tick values and their labels.
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
    /// Spacing of the linear ticks (sets the digits of the labels).
    step: f64,
    /// Tick labels asked of plotters.
    hint: usize,
    /// Log axis: labels at 1, 2 and 5 times a decade only.
    dense: bool,
    labels: Vec<String>,
}

impl Scale {
    fn new(axis: &Axis, values: &mut dyn Iterator<Item = f64>) -> Scale {
        let (mut lo, hi) = range(axis, values);
        // Plotters gives a log axis its decades, and every multiple 2 .. 9
        // of them when asked for ten points per decade: asked so when it
        // spans two decades or less, with labels at 1, 2 and 5 only. Its
        // ticks start at a decade: a range from the data starts at one.
        let dense = axis.log && (hi / lo).log10() <= 2.0;
        if dense && axis.range.is_none() {
            lo = 10f64.powf(lo.log10().floor());
        }
        let decades = (hi / lo).log10().ceil().max(1.0) as usize;
        let hint = if dense { 10 * decades } else { LABELS };
        let ticks: Vec<f64> = if axis.log {
            let coord: LogCoord<f64> = (lo * (1.0 - 1e-9)..hi * (1.0 + 1e-9)).log_scale().into();
            coord.key_points(hint)
        } else {
            let coord: RangedCoordf64 = (lo..hi).into();
            coord.key_points(hint)
        };
        let step = ticks
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let step = if step.is_finite() && step > 0.0 {
            step
        } else {
            (hi - lo).abs().max(1e-300)
        };
        let mut s = Scale {
            lo,
            hi,
            log: axis.log,
            step,
            hint,
            dense,
            labels: Vec::new(),
        };
        let last = std::cell::Cell::new(None);
        s.labels = ticks.iter().map(|v| s.label_once(*v, &last)).collect();
        s
    }

    /// The label of `v`, empty when it repeats the tick before (`last`):
    /// plotters' dense log ticks hold each decade twice.
    fn label_once(&self, v: f64, last: &std::cell::Cell<Option<f64>>) -> String {
        let again = last
            .replace(Some(v))
            .is_some_and(|u| (u - v).abs() <= 1e-9 * v.abs());
        if again {
            String::new()
        } else {
            self.label(v)
        }
    }

    /// The tick label of `v`: on a log axis `0.01 .. 1000`, then `2e4`; on
    /// a linear axis with the digits of the tick spacing.
    fn label(&self, v: f64) -> String {
        if self.log {
            let k = v.log10().floor() as i32;
            let m = (v / 10f64.powi(k) * 1e6).round() / 1e6;
            if self.dense && ![1.0, 2.0, 5.0].contains(&m) {
                return String::new();
            }
            return if (-2..=3).contains(&k) {
                let digits = (-k).max(0) as usize;
                format!("{v:.digits$}")
            } else {
                format!("{m}e{k}")
            };
        }
        let step = self.step;
        // -0 prints as 0.
        let v = if v.abs() < 1e-9 * step { 0.0 } else { v };
        if step >= 1e5 || (step < 1e-3 && v != 0.0) {
            format!("{v:.1e}")
        } else {
            let digits = (-step.log10().floor()).max(0.0) as usize;
            format!("{v:.digits$}")
        }
    }

    /// The range given to plotters (a log range widened by rounding, as
    /// for the ticks).
    fn coord(&self) -> std::ops::Range<f64> {
        if self.log {
            self.lo * (1.0 - 1e-9)..self.hi * (1.0 + 1e-9)
        } else {
            self.lo..self.hi
        }
    }

    fn widest(&self) -> f64 {
        self.labels
            .iter()
            .map(|l| room(l, TICK_FONT))
            .fold(0.0, f64::max)
    }

    /// `v` clamped into the range (plotters does not clip to the data
    /// area: a deep notch is drawn along its bottom edge).
    fn clamp(&self, v: f64) -> f64 {
        v.max(self.lo).min(self.hi)
    }

    fn contains(&self, v: f64) -> bool {
        v.is_finite() && v >= self.lo && v <= self.hi
    }

    /// Whether `v` can be placed on the axis at all.
    fn placeable(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }
}

type Failure = DrawingAreaErrorKind<std::io::Error>;

/// The sizes shared by all panels, px.
struct Layout {
    /// Width of the area left of the data (y label and tick labels).
    left: f64,
    /// Width of the area right of the data (the last x tick label).
    right: f64,
    /// Width of the legend area.
    legend: f64,
    above: f64,
    /// Below the data: x tick labels and the x label.
    below: f64,
    /// Blank space below a panel.
    gap: f64,
}

/// The figure as an SVG document.
pub fn render(fig: &Figure) -> Result<String, String> {
    let scales: Vec<(Scale, Scale)> = fig
        .panels
        .iter()
        .map(|p| {
            let mut xs = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0));
            let mut ys = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1));
            (Scale::new(&p.x, &mut xs), Scale::new(&p.y, &mut ys))
        })
        .collect();
    let widest_y = scales.iter().map(|s| s.1.widest()).fold(0.0, f64::max);
    let widest_x = scales.iter().map(|s| s.0.widest()).fold(0.0, f64::max);
    let widest_legend = fig
        .panels
        .iter()
        .filter(|p| p.legend)
        .flat_map(|p| p.series.iter().map(|s| room(&s.label, LEGEND_FONT)))
        .fold(0.0f64, f64::max);
    let layout = Layout {
        left: LABEL_FONT * 1.6 + widest_y + TICK_MARK + 8.0,
        right: (widest_x / 2.0).max(8.0),
        legend: 38.0 + widest_legend + MARGIN,
        above: PANEL_TITLE_FONT + 12.0,
        below: TICK_MARK + TICK_FONT + 8.0 + LABEL_FONT + 4.0,
        gap: 14.0,
    };
    let heights: Vec<f64> = fig
        .panels
        .iter()
        .map(|p| {
            let rows = if p.legend { p.series.len() } else { 0 };
            PLOT_HEIGHT.max(rows as f64 * LEGEND_ROW + 8.0)
        })
        .collect();
    let chart_width = (MARGIN + layout.left + PLOT_WIDTH + layout.right).ceil();
    let width = chart_width + layout.legend.ceil();
    let top = (MARGIN + TITLE_FONT + 8.0).ceil();
    let panel_heights: Vec<f64> = heights
        .iter()
        .map(|h| (h + layout.above + layout.below + layout.gap).ceil())
        .collect();
    let height = top + panel_heights.iter().sum::<f64>() + MARGIN;

    let mut out = String::new();
    {
        let root =
            SVGBackend::with_string(&mut out, (width as u32, height as u32)).into_drawing_area();
        let e = |x: Failure| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        root.draw(&Text::new(
            fig.title.clone(),
            ((width / 2.0) as i32, MARGIN as i32),
            font(TITLE_FONT).pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(e)?;
        let mut y0 = top;
        for (((panel, (xs, ys)), h), ph) in fig
            .panels
            .iter()
            .zip(&scales)
            .zip(&heights)
            .zip(&panel_heights)
        {
            let area = root
                .clone()
                .shrink((0, y0 as i32), (width as u32, *ph as u32));
            let (chart, legend) = area.split_horizontally(chart_width as u32);
            // One plotters coordinate type per kind of axes.
            let (x, y) = (xs.coord(), ys.coord());
            match (xs.log, ys.log) {
                (false, false) => {
                    draw_panel(&root, &chart, &legend, panel, xs, ys, *h, &layout, x, y)
                }
                (true, false) => draw_panel(
                    &root,
                    &chart,
                    &legend,
                    panel,
                    xs,
                    ys,
                    *h,
                    &layout,
                    x.log_scale(),
                    y,
                ),
                (false, true) => draw_panel(
                    &root,
                    &chart,
                    &legend,
                    panel,
                    xs,
                    ys,
                    *h,
                    &layout,
                    x,
                    y.log_scale(),
                ),
                (true, true) => draw_panel(
                    &root,
                    &chart,
                    &legend,
                    panel,
                    xs,
                    ys,
                    *h,
                    &layout,
                    x.log_scale(),
                    y.log_scale(),
                ),
            }
            .map_err(e)?;
            y0 += ph;
        }
        root.present().map_err(e)?;
    }
    Ok(out)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// One panel: its frame, title, mesh and axis labels, series and marks in
/// `chart`, its legend in `legend` (the area right of `chart`).
#[allow(clippy::too_many_arguments)]
fn draw_panel<'a, X, Y>(
    root: &Area<'a>,
    chart: &Area<'a>,
    legend: &Area<'a>,
    panel: &Panel,
    xs: &Scale,
    ys: &Scale,
    h: f64,
    layout: &Layout,
    x: X,
    y: Y,
) -> Result<(), Failure>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut ctx = ChartBuilder::on(chart)
        .margin_top(layout.above as u32)
        .margin_left(MARGIN as u32)
        .margin_right(layout.right as u32)
        .margin_bottom(layout.gap as u32)
        .x_label_area_size(layout.below as u32)
        .y_label_area_size(layout.left as u32)
        .build_cartesian_2d(x, y)?;
    // The frame first: it opens the panel in the SVG text.
    let (px, py) = ctx.plotting_area().get_pixel_range();
    root.draw(&Rectangle::new(
        [(px.start, py.start), (px.end, py.end)],
        BLACK.stroke_width(1),
    ))?;
    let (cx0, cy0) = chart.get_base_pixel();
    let title_at = ((px.start + px.end) / 2 - cx0, py.start - cy0 - 6);
    chart.draw(&Text::new(
        panel.title.clone(),
        title_at,
        font(PANEL_TITLE_FONT).pos(Pos::new(HPos::Center, VPos::Bottom)),
    ))?;
    let (lx, ly) = (std::cell::Cell::new(None), std::cell::Cell::new(None));
    let fx = |v: &f64| xs.label_once(*v, &lx);
    let fy = |v: &f64| ys.label_once(*v, &ly);
    ctx.configure_mesh()
        .x_labels(xs.hint)
        .y_labels(ys.hint)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(font(TICK_FONT))
        .set_all_tick_mark_size(TICK_MARK as u32)
        .bold_line_style(RGBColor(0xe0, 0xe0, 0xe0))
        .light_line_style(TRANSPARENT)
        .x_desc(panel.x.label.clone())
        .axis_desc_style(font(LABEL_FONT))
        .draw()?;
    // The y label, rotated, at the left edge; a long label (a compound
    // unit) is set smaller to fit the panel's height.
    let size = LABEL_FONT.min(h / (0.6 * panel.y.label.chars().count().max(1) as f64));
    chart.draw(&Text::new(
        panel.y.label.clone(),
        (MARGIN as i32, (py.start + py.end) / 2 - cy0),
        font(size)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    let mark = ShapeStyle::from(RGBColor(0x80, 0x80, 0x80)).stroke_width(1);
    for &m in panel.x_marks.iter().filter(|m| xs.contains(**m)) {
        ctx.draw_series(DashedLineSeries::new([(m, ys.lo), (m, ys.hi)], 3, 3, mark))?;
    }
    for &m in panel.y_marks.iter().filter(|m| ys.contains(**m)) {
        ctx.draw_series(DashedLineSeries::new([(xs.lo, m), (xs.hi, m)], 3, 3, mark))?;
    }
    let inside = |p: &&(f64, f64)| xs.contains(p.0) && ys.contains(p.1);
    for s in &panel.series {
        let style = ShapeStyle::from(color(s.color)).stroke_width(2);
        match s.style {
            Style::Line => {
                // A non-finite point (or one off a log axis) breaks the line.
                let placeable = |p: &(f64, f64)| xs.placeable(p.0) && ys.placeable(p.1);
                for run in s.points.split(|p| !placeable(p)).filter(|r| !r.is_empty()) {
                    let pts = run.iter().map(|&(a, b)| (xs.clamp(a), ys.clamp(b)));
                    ctx.draw_series(LineSeries::new(pts, style))?;
                }
            }
            Style::Cross => {
                ctx.draw_series(
                    s.points
                        .iter()
                        .filter(inside)
                        .map(|&p| Cross::new(p, 4, style.stroke_width(1))),
                )?;
            }
            Style::Circle => {
                ctx.draw_series(
                    s.points
                        .iter()
                        .filter(inside)
                        .map(|&p| Circle::new(p, 4, style.stroke_width(1))),
                )?;
            }
        }
    }
    if panel.legend {
        let top = py.start - cy0;
        for (i, s) in panel.series.iter().enumerate() {
            let y = top + 4 + (LEGEND_ROW * (i as f64 + 0.5)) as i32;
            let style = ShapeStyle::from(color(s.color)).stroke_width(2);
            match s.style {
                Style::Line => legend.draw(&PathElement::new(vec![(10, y), (32, y)], style))?,
                Style::Cross => legend.draw(&Cross::new((21, y), 4, style.stroke_width(1)))?,
                Style::Circle => legend.draw(&Circle::new((21, y), 4, style.stroke_width(1)))?,
            }
            legend.draw(&Text::new(
                s.label.clone(),
                (38, y),
                font(LEGEND_FONT).pos(Pos::new(HPos::Left, VPos::Center)),
            ))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_round() {
        let s = Scale::new(&Axis::linear("y"), &mut [-93.2, 17.5].into_iter());
        assert!(
            s.labels.len() >= 4 && s.labels.len() <= LABELS,
            "{:?}",
            s.labels
        );
        assert!(s.labels.iter().any(|l| l == "0"), "{:?}", s.labels);
        assert!(s.labels.iter().all(|l| !l.contains('.')), "{:?}", s.labels);
        let s = Scale::new(&Axis::log("w"), &mut [0.01, 1000.0].into_iter());
        assert_eq!(s.label(0.01), "0.01");
        assert_eq!(s.label(1000.0), "1000");
        assert_eq!(s.label(2e-5), "2e-5");
        assert_eq!(s.label(1e5), "1e5");
        let s = Scale::new(&Axis::log("w"), &mut [3.0, 40.0].into_iter());
        let labels: Vec<&str> = s
            .labels
            .iter()
            .filter(|l| !l.is_empty())
            .map(|l| l.as_str())
            .collect();
        assert_eq!(labels, ["1", "2", "5", "10", "20"]);
    }

    /// Data at the edges of f64 (a mutated model's response) or none at
    /// all still makes a figure.
    #[test]
    fn extreme_data_is_drawn() {
        let sets: [&[(f64, f64)]; 6] = [
            &[(1.0, 1e308), (2.0, -1e308)],
            &[(1e-300, 1e-300), (1e300, 1e300)],
            &[(f64::NAN, f64::INFINITY), (1.0, f64::NAN)],
            &[(1.0, 1.0)],
            &[],
            &[(0.0, 0.0), (-1.0, 0.0)],
        ];
        for (k, points) in sets.into_iter().enumerate() {
            for (xlog, ylog) in [(false, false), (true, true), (true, false)] {
                let axis = |log| {
                    if log {
                        Axis::log("a")
                    } else {
                        Axis::linear("a")
                    }
                };
                let mut panel = Panel::new("p", axis(xlog), axis(ylog));
                for style in [Style::Line, Style::Cross, Style::Circle] {
                    panel.series.push(Series {
                        label: format!("{k}"),
                        color: k,
                        style,
                        points: points.to_vec(),
                    });
                }
                let fig = Figure {
                    title: "t".into(),
                    panels: vec![panel],
                };
                let svg = render(&fig).unwrap();
                assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
            }
        }
    }
}
