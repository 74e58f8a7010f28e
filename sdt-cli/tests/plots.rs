//! SVG plots (`sdt bode --kind`, `sdt pzmap`, the plots across samples):
//! the SVG text is parsed and checked for axes, series, legend entries
//! outside the data area, tick labels inside the canvas and units on the
//! axes.

mod common;

use common::{json, model, sdt, text};

/// The value of attribute `name` in the tag `tag` (its text up to `>`).
fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(tag[start..end].to_string())
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        .parse()
        .unwrap()
}

// How the elements are found in plotters' SVG, which has no classes or
// groups: the renderer gives each kind of text its own font size (the
// constants of `sdt_cli::plot::figure`), the y-axis label is the rotated
// text, x tick labels are centred and y tick labels end-anchored; each
// panel starts with its frame, the one unfilled `<rect>`; each series has
// its own colour, that of its legend sample, and is drawn inside the frame
// (`<polyline>` per unbroken run of a line, two `<line>` per cross, a
// `<circle>` per circle), while the legend is right of it.

/// Every element `<NAME ...>`, as (name, tag up to `>`, trimmed text up to the next `<`).
fn all_elements(svg: &str) -> Vec<(&str, &str, &str)> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(k) = rest.find('<') {
        let tail = &rest[k + 1..];
        let end = tail.find('>').unwrap();
        let tag = &tail[..end];
        let body = &tail[end + 1..];
        let text = body[..body.find('<').unwrap_or(body.len())].trim();
        if !tag.starts_with('/') {
            let name = tag.split([' ', '/']).next().unwrap();
            out.push((name, tag, text));
        }
        rest = &tail[end..];
    }
    out
}

/// The kind of a `<text>`: `title`, `panel-title`, `axis-label`,
/// `legend-entry`, `tick-x` or `tick-y`.
fn text_kind(tag: &str) -> &'static str {
    use sdt_cli::plot::figure::{LABEL_FONT, LEGEND_FONT, PANEL_TITLE_FONT, TICK_FONT, TITLE_FONT};
    if tag.contains("rotate(270") {
        return "axis-label";
    }
    let size = num(tag, "font-size");
    let is = |s: f64| (size - s).abs() < 1e-6;
    if is(TITLE_FONT) {
        "title"
    } else if is(PANEL_TITLE_FONT) {
        "panel-title"
    } else if is(LABEL_FONT) {
        "axis-label"
    } else if is(LEGEND_FONT) {
        "legend-entry"
    } else if is(TICK_FONT) && attr(tag, "text-anchor").as_deref() == Some("middle") {
        "tick-x"
    } else if is(TICK_FONT) && attr(tag, "text-anchor").as_deref() == Some("end") {
        "tick-y"
    } else {
        panic!("unknown text {tag}")
    }
}

/// Every `<text>` of kind `kind` (see [`text_kind`]), as (tag, text).
fn texts<'a>(svg: &'a str, kind: &str) -> Vec<(&'a str, &'a str)> {
    all_elements(svg)
        .into_iter()
        .filter(|(name, tag, _)| *name == "text" && text_kind(tag) == kind)
        .map(|(_, tag, text)| (tag, text))
        .collect()
}

struct Svg {
    width: f64,
    height: f64,
    text: String,
}

fn read(file: &str) -> Svg {
    let text = std::fs::read_to_string(file).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    let head = &text[..text.find('>').unwrap()];
    Svg {
        width: num(head, "width"),
        height: num(head, "height"),
        text,
    }
}

/// The tag of an unfilled `<rect>` (a frame) starting at `k`, if any.
fn frame_at(svg: &str, k: usize) -> Option<&str> {
    let tag = &svg[k..k + svg[k..].find('>')?];
    (tag.starts_with("<rect ") && attr(tag, "fill").as_deref() == Some("none")).then_some(tag)
}

/// Panels in order: (frame x, y, width, height, the panel's SVG text from
/// its frame to the next).
fn panels(svg: &Svg) -> Vec<(f64, f64, f64, f64, String)> {
    let starts: Vec<usize> = svg
        .text
        .match_indices("<rect ")
        .map(|(k, _)| k)
        .filter(|k| frame_at(&svg.text, *k).is_some())
        .collect();
    starts
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let tag = frame_at(&svg.text, k).unwrap();
            let end = starts.get(i + 1).copied().unwrap_or(svg.text.len());
            (
                num(tag, "x"),
                num(tag, "y"),
                num(tag, "width"),
                num(tag, "height"),
                svg.text[k..end].to_string(),
            )
        })
        .collect()
}

/// Every text is inside the canvas (its width estimated at 0.6 em per
/// character, as the renderer does, plus 10 %; its height from the
/// vertical anchor plotters writes as `dy`).
fn labels_inside(svg: &Svg) {
    for (name, tag, body) in all_elements(&svg.text) {
        if name != "text" {
            continue;
        }
        let kind = text_kind(tag);
        let (x, y, size) = (num(tag, "x"), num(tag, "y"), num(tag, "font-size"));
        let w = 1.1 * 0.6 * size * body.chars().count() as f64;
        let (l, r) = match attr(tag, "text-anchor").as_deref() {
            Some("end") => (x - w, x),
            Some("middle") => (x - w / 2.0, x + w / 2.0),
            _ => (x, x + w),
        };
        let (t, b) = match attr(tag, "dy").as_deref() {
            Some("0.76em") => (y, y + size),
            Some("0.5ex") => (y - size / 2.0, y + size / 2.0),
            _ => (y - size, y),
        };
        if tag.contains("rotate(270") {
            // Rotated about (x, y) with its top to the left: the text runs
            // upwards, centred on y, over [x, x + size].
            assert!(
                x >= 0.0 && x + size <= svg.width,
                "{kind} `{body}` at x = {x}"
            );
            assert!(
                y - w / 2.0 >= 0.0 && y + w / 2.0 <= svg.height,
                "{kind} `{body}`"
            );
            continue;
        }
        assert!(
            l >= 0.0 && r <= svg.width && t >= 0.0 && b <= svg.height,
            "{kind} `{body}` at ({x}, {y}) outside {}x{}",
            svg.width,
            svg.height
        );
    }
}

/// The colours of the mesh, the axes and the dotted marks: no series.
const NOT_SERIES: [&str; 3] = ["#E0E0E0", "#000000", "#808080"];

/// The first point of a drawn element, its colour and its name.
fn drawn<'a>(name: &'a str, tag: &'a str) -> Option<(f64, f64, String, &'a str)> {
    let (x, y) = match name {
        "polyline" => {
            let pts = attr(tag, "points")?;
            let first = pts.split_whitespace().next()?.to_string();
            let (x, y) = first.split_once(',')?;
            (x.parse().ok()?, y.parse().ok()?)
        }
        "line" => (num(tag, "x1"), num(tag, "y1")),
        "circle" => (num(tag, "cx"), num(tag, "cy")),
        _ => return None,
    };
    let c = attr(tag, "stroke")?;
    (!NOT_SERIES.contains(&c.as_str())).then_some((x, y, c, name))
}

/// The series drawn in the data area of a panel: the colour of each, in
/// the order drawn, with the names of its elements.
fn series_of(panel: &(f64, f64, f64, f64, String)) -> Vec<(String, Vec<String>)> {
    let (x0, _, w, _, body) = panel;
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    for (name, tag, _) in all_elements(body) {
        if let Some((x, _, c, name)) = drawn(name, tag) {
            if x > x0 + w + 1.0 {
                continue;
            }
            match out.iter_mut().find(|s| s.0 == c) {
                Some(s) => s.1.push(name.to_string()),
                None => out.push((c, vec![name.to_string()])),
            }
        }
    }
    out
}

/// Series (by colour) and legend entries of one panel; every legend entry
/// is right of the data area, after a sample of its series' colour.
fn series_and_legend(panel: &(f64, f64, f64, f64, String)) -> (Vec<String>, Vec<String>) {
    let (x, _, w, _, body) = panel;
    let series: Vec<String> = series_of(panel).into_iter().map(|s| s.0).collect();
    let mut legend = Vec::new();
    let mut sample: Option<String> = None;
    for (name, tag, text) in all_elements(body) {
        if let Some((sx, _, c, _)) = drawn(name, tag) {
            if sx > x + w {
                sample = Some(c);
            }
        } else if name == "text" && text_kind(tag) == "legend-entry" {
            assert!(
                num(tag, "x") > x + w,
                "legend entry `{text}` inside the data area"
            );
            let c = sample.take().expect("a legend sample before its entry");
            assert_eq!(
                series.get(legend.len()),
                Some(&c),
                "legend entry `{text}` in the colour of its series"
            );
            legend.push(text.to_string());
        }
    }
    (series, legend)
}

fn tmp(name: &str) -> String {
    let dir = std::env::temp_dir().join(format!("sdt-plots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name).display().to_string()
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&")
}

/// All channels of sc_two_arrays at theta = 0.5: the pairs left out are
/// those whose response (through `sdt freqresp`, another path) is rounding
/// noise, the others are drawn once each with a legend entry, grouped by
/// unit pair: each magnitude panel names one unit pair on its axis.
#[test]
fn bode_of_all_channels_groups_by_unit_and_leaves_out_zero_pairs() {
    let m = model("sc_two_arrays.toml");
    let file = tmp("all.svg");
    let out = json(&["bode", &m, "--set", "theta=0.5", "--svg", &file, "--json"]);
    let w: Vec<f64> = out["w"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(w.windows(2).all(|p| p[0] < p[1]) && w[0] == 1e-2);
    let omitted: Vec<(String, String)> = out["omitted"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["output"].as_str().unwrap().to_string(),
                p["input"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    // The independent check: the response of each pair at five frequencies.
    let fr = json(&[
        "freqresp",
        &m,
        "--set",
        "theta=0.5",
        "--w",
        "0.1,1,5.5,20,300",
        "--json",
    ]);
    let (ins, outs) = (
        fr["inputs"].as_array().unwrap(),
        fr["outputs"].as_array().unwrap(),
    );
    let mut largest = 0.0f64;
    let mag = |k: usize, o: usize, i: usize| {
        let re = fr["re"][k][o][i].as_f64().unwrap();
        let im = fr["im"][k][o][i].as_f64().unwrap();
        re.hypot(im)
    };
    for k in 0..5 {
        for o in 0..outs.len() {
            for i in 0..ins.len() {
                largest = largest.max(mag(k, o, i));
            }
        }
    }
    let mut drawn = Vec::new();
    for (o, out_name) in outs.iter().enumerate() {
        for (i, in_name) in ins.iter().enumerate() {
            let pair = (
                out_name.as_str().unwrap().to_string(),
                in_name.as_str().unwrap().to_string(),
            );
            let peak = (0..5).map(|k| mag(k, o, i)).fold(0.0, f64::max);
            if omitted.contains(&pair) {
                assert!(
                    peak < 1e-12 * largest,
                    "{pair:?} left out with gain {peak:e}"
                );
            } else {
                assert!(peak > 1e-6 * largest, "{pair:?} drawn with gain {peak:e}");
                drawn.push(format!("{} / {}", pair.0, pair.1));
            }
        }
    }
    assert!(!omitted.is_empty() && !drawn.is_empty());
    assert_eq!(omitted.len() + drawn.len(), 6 * 8);
    let svg = read(&file);
    labels_inside(&svg);
    let ps = panels(&svg);
    // Magnitude and phase per unit pair.
    assert_eq!(ps.len() % 2, 0);
    let mut legend_all = Vec::new();
    for (k, p) in ps.iter().enumerate() {
        let (series, legend) = series_and_legend(p);
        let axis: Vec<String> = texts(&p.4, "axis-label")
            .iter()
            .map(|(_, t)| unescape(t))
            .collect();
        assert_eq!(axis[0], "frequency (rad/s)");
        if k.is_multiple_of(2) {
            // Magnitude: a legend entry per series, the unit pair on the axis.
            assert_eq!(series.len(), legend.len());
            assert!(axis[1].starts_with("magnitude (dB, "), "{axis:?}");
            let unit = &axis[1]["magnitude (dB, ".len()..axis[1].len() - 1];
            assert!(
                ["m/s^2", "rad/s^2"]
                    .iter()
                    .any(|o| ["N", "N m"].iter().any(|i| {
                        let wrap = |s: &str| {
                            if s.contains(' ') || s.contains('/') {
                                format!("({s})")
                            } else {
                                s.to_string()
                            }
                        };
                        unit == format!("{}/{}", wrap(o), wrap(i))
                    })),
                "{unit}"
            );
            legend_all.extend(legend);
        } else {
            assert_eq!(axis[1], "phase (deg)");
            assert!(legend.is_empty());
            assert_eq!(series, series_and_legend(&ps[k - 1]).0);
        }
        assert!(texts(&p.4, "tick-x").len() >= 5);
        assert!(texts(&p.4, "tick-y").len() >= 3);
    }
    let legend_all: Vec<String> = legend_all.iter().map(|s| unescape(s)).collect();
    assert_eq!(legend_all, {
        // Grouped by unit pair: the same set, in group order.
        let mut d = drawn.clone();
        d.sort_by_key(|p| legend_all.iter().position(|l| l == p).unwrap_or(usize::MAX));
        d
    });
    assert_eq!(legend_all.len(), drawn.len());
}

/// An inverted joint channel plots its torque per imposed acceleration:
/// (N m)/(rad/s^2) on the axis.
#[test]
fn inverted_channels_carry_their_units_onto_the_axes() {
    let m = model("two_link_flexible_arm.toml");
    let file = tmp("inv.svg");
    json(&[
        "bode", &m, "--invert", "7", "--io", "7:7", "--svg", &file, "--json",
    ]);
    let svg = read(&file);
    labels_inside(&svg);
    assert!(svg.text.contains("magnitude (dB, (N m)/(rad/s^2))"));
    let ps = panels(&svg);
    assert_eq!(ps.len(), 2);
    assert_eq!(series_and_legend(&ps[0]).1, ["Cm_shoulder / qdd_shoulder"]);
}

/// Singular values: one panel per unit pair, as many curves as the
/// smaller side of the group's block; Nichols: phase on x.
#[test]
fn sigma_and_nichols() {
    let m = model("sc_two_arrays.toml");
    let file = tmp("sigma.svg");
    let io = ["--io", "1:1", "--io", "2:2", "--io", "3:3", "--io", "1:2"];
    let mut args = vec!["bode", &m, "--svg", &file, "--kind", "sigma", "--json"];
    args.extend(io);
    json(&args);
    let svg = read(&file);
    labels_inside(&svg);
    let ps = panels(&svg);
    assert_eq!(ps.len(), 1);
    let (series, legend) = series_and_legend(&ps[0]);
    assert_eq!(series.len(), 3);
    assert_eq!(legend.len(), 3);
    assert!(svg.text.contains("singular value (dB, (m/s^2)/N)"));
    let file = tmp("nichols.svg");
    json(&[
        "bode", &m, "--svg", &file, "--kind", "nichols", "--io", "1:1", "--io", "5:7", "--json",
    ]);
    let svg = read(&file);
    labels_inside(&svg);
    let ps = panels(&svg);
    assert_eq!(ps.len(), 2);
    let axis: Vec<&str> = texts(&ps[0].4, "axis-label").iter().map(|e| e.1).collect();
    assert_eq!(axis[0], "phase (deg)");
    let out = sdt(&["bode", &m, "--svg", &file, "--kind", "polar"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--kind polar: expected bode, sigma or nichols"));
}

/// A pair with no path is left out with a warning; asking only for such
/// pairs is an error.
#[test]
fn zero_pairs_are_said() {
    let m = model("sc_two_arrays.toml");
    let file = tmp("zero.svg");
    let out = sdt(&[
        "bode", &m, "--svg", &file, "--io", "1:1", "--io", "1:2", "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["omitted"][0]["output"], "Xdd_B(1)");
    assert_eq!(v["omitted"][0]["input"], "W_B(2)");
    let err = text(&out.stderr);
    assert!(
        err.contains("warning:") && err.contains("Xdd_B(1) / W_B(2)"),
        "{err}"
    );
    let out = sdt(&["bode", &m, "--svg", &file, "--io", "1:2"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("structurally zero"));
}

/// The pole map: one cross per pole (the count of `sdt poles`), the JSON
/// poles those of `sdt poles`.
#[test]
fn pzmap_draws_every_pole() {
    let m = model("sc_two_arrays.toml");
    let file = tmp("pz.svg");
    let out = json(&["pzmap", &m, "--svg", &file, "--set", "theta=0.5", "--json"]);
    let poles = json(&["poles", &m, "--set", "theta=0.5", "--json"]);
    assert_eq!(out["poles"], poles["poles"]);
    assert_eq!(out["file"], file.as_str());
    // The zeros are those of `sdt zeros`.
    let zeros = json(&["zeros", &m, "--set", "theta=0.5", "--json"]);
    assert_eq!(out["zeros"], zeros["zeros"]);
    let svg = read(&file);
    labels_inside(&svg);
    let ps = panels(&svg);
    assert_eq!(ps.len(), 1);
    let body = &ps[0].4;
    // The poles in the first colour (two `<line>` per cross), the zeros in
    // the second (a `<circle>` each).
    let series = series_of(&ps[0]);
    assert_eq!(series.len(), 2);
    assert!(series[0].1.iter().all(|n| n == "line"));
    let crosses = series[0].1.len() / 2;
    assert_eq!(crosses, poles["poles"].as_array().unwrap().len());
    assert!(series[1].1.iter().all(|n| n == "circle"));
    let circles = series[1].1.len();
    assert_eq!(circles, zeros["zeros"].as_array().unwrap().len());
    let axis: Vec<&str> = texts(body, "axis-label").iter().map(|e| e.1).collect();
    assert_eq!(axis, ["real part (1/s)", "imaginary part (rad/s)"]);
}

/// Figures of random data through the library: any number of series (up
/// to 60), labels of any length, values over many decades: tick labels
/// inside the canvas, one legend entry per series, right of the data.
#[test]
fn random_figures_keep_labels_inside_and_legends_outside() {
    use rand::{Rng, SeedableRng};
    use sdt_cli::plot::figure::{Axis, Figure, Panel, Series, Style};
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for case in 0..12 {
        let mut list = Vec::new();
        for p in 0..rng.gen_range(1..4) {
            let log = rng.gen_bool(0.5);
            let mut panel = Panel::new(
                format!("panel {p}"),
                if log {
                    Axis::log("frequency (rad/s)")
                } else {
                    Axis::linear("x (m)")
                },
                Axis::linear("gain (dB, (rad/s^2)/(N m))"),
            );
            let scale = 10f64.powi(rng.gen_range(-6..7));
            for s in 0..rng.gen_range(1..60) {
                let n = rng.gen_range(2..50);
                let points = (0..n)
                    .map(|k| {
                        let x = if log {
                            10f64.powf(-2.0 + 5.0 * k as f64 / n as f64)
                        } else {
                            k as f64 * scale
                        };
                        (x, rng.gen_range(-1.0..1.0) * scale)
                    })
                    .collect();
                let len = rng.gen_range(1..40);
                panel.series.push(Series {
                    label: format!("{s}:{}", "q".repeat(len)),
                    color: s,
                    style: Style::Line,
                    points,
                });
            }
            list.push(panel);
        }
        let counts: Vec<usize> = list.iter().map(|p| p.series.len()).collect();
        let fig = Figure {
            title: format!("case {case}"),
            panels: list,
        };
        let file = tmp(&format!("random{case}.svg"));
        sdt_cli::plot::write_svg(std::path::Path::new(&file), &fig).unwrap();
        let svg = read(&file);
        labels_inside(&svg);
        let ps = panels(&svg);
        assert_eq!(ps.len(), counts.len());
        for (p, n) in ps.iter().zip(counts) {
            let (series, legend) = series_and_legend(p);
            assert_eq!((series.len(), legend.len()), (n, n), "case {case}");
            // Every legend entry below the panel's top and above the next one.
            for (tag, _) in texts(&p.4, "legend-entry") {
                let y = num(tag, "y");
                assert!(
                    y > p.1 && y <= p.1 + p.3 + 4.0,
                    "case {case}: legend at {y}"
                );
            }
        }
    }
}

/// `sdt sample` plots on a grid of theta: one pole series per point with
/// that point's poles (as the JSON gives them), one gain curve per point,
/// and the migration: as many tracks as modes (nonzero poles with
/// `im >= 0`), in two panels (natural frequency, damping) against theta
/// in rad.
#[test]
fn sample_plots_over_a_grid() {
    let m = model("sc_two_arrays.toml");
    let (pf, bf, mf) = (tmp("s-poles.svg"), tmp("s-bode.svg"), tmp("s-mig.svg"));
    let out = json(&[
        "sample",
        &m,
        "--grid",
        "theta=-1:1:5",
        "--json",
        "--svg-poles",
        &pf,
        "--svg-bode",
        &bf,
        "--svg-migration",
        &mf,
        "--io",
        "5:7",
        "--io",
        "1:1",
    ]);
    let points = out["points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    let svg = read(&pf);
    labels_inside(&svg);
    let ps = panels(&svg);
    assert_eq!(ps.len(), 1);
    let (series, legend) = series_and_legend(&ps[0]);
    assert_eq!((series.len(), legend.len()), (5, 5));
    for (k, (_, names)) in series_of(&ps[0]).iter().enumerate() {
        assert!(names.iter().all(|n| n == "line"));
        let crosses = names.len() / 2;
        assert_eq!(
            crosses,
            points[k]["poles"].as_array().unwrap().len(),
            "point {k}"
        );
    }
    let svg = read(&bf);
    labels_inside(&svg);
    let ps = panels(&svg);
    // Two unit pairs: (rad/s^2)/(N m) and (m/s^2)/N.
    assert_eq!(ps.len(), 2);
    for p in &ps {
        assert_eq!(series_and_legend(p).0.len(), 5);
    }
    assert!(svg.text.contains("magnitude (dB, (rad/s^2)/(N m))"));
    assert!(svg.text.contains("magnitude (dB, (m/s^2)/N)"));
    let svg = read(&mf);
    labels_inside(&svg);
    let ps = panels(&svg);
    assert_eq!(ps.len(), 2);
    let modes = points[0]["poles"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["im"].as_f64().unwrap() >= 0.0 && p["wn"].as_f64().unwrap() > 0.0)
        .count();
    let (wn, legend) = series_and_legend(&ps[0]);
    assert_eq!((wn.len(), legend.len()), (modes, modes));
    assert_eq!(series_and_legend(&ps[1]).0.len(), modes);
    let axis: Vec<&str> = texts(&ps[0].4, "axis-label").iter().map(|e| e.1).collect();
    assert_eq!(axis, ["theta (rad)", "natural frequency (rad/s)"]);
    // The migration needs exactly one grid axis.
    for args in [
        vec!["sample", &m, "--n", "4", "--svg-migration", &mf],
        vec![
            "sample",
            &m,
            "--grid",
            "theta=-1:1:3",
            "--grid",
            "m_hub=900:1100:2",
            "--svg-migration",
            &mf,
        ],
    ] {
        let out = sdt(&args);
        assert_eq!(out.status.code(), Some(2));
        assert!(
            text(&out.stderr).contains("needs exactly one --grid"),
            "{}",
            text(&out.stderr)
        );
    }
}

/// The migration plot over synthetic tracks: a track that ends inside the
/// grid breaks its lines (two polylines for a gap), damping on the second
/// panel without a legend.
#[test]
fn migration_of_synthetic_tracks() {
    use sdt_cli::plot::samples::{migration, TrackedMode};
    let values: Vec<f64> = (0..9).map(|k| k as f64 * 0.25).collect();
    let modes = vec![
        TrackedMode {
            label: "a".into(),
            points: values.iter().map(|v| Some((1.0 + v, 0.01))).collect(),
        },
        TrackedMode {
            label: "b".into(),
            points: values
                .iter()
                .enumerate()
                .map(|(k, v)| (k != 4).then_some((10.0 - v, 0.02 * v)))
                .collect(),
        },
    ];
    let fig = migration("synthetic", "p (m)", &values, &modes);
    let file = tmp("mig-synthetic.svg");
    sdt_cli::plot::write_svg(std::path::Path::new(&file), &fig).unwrap();
    let svg = read(&file);
    labels_inside(&svg);
    let ps = panels(&svg);
    assert_eq!(ps.len(), 2);
    assert_eq!(series_and_legend(&ps[0]).1, ["a", "b"]);
    assert!(series_and_legend(&ps[1]).1.is_empty());
    // The second series, b, is two polylines.
    let series = series_of(&ps[0]);
    assert_eq!(series.len(), 2);
    assert_eq!(series[0].1, ["polyline"]);
    assert_eq!(series[1].1, ["polyline", "polyline"]);
}
