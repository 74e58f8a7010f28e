//! The commands of CLI.md, each returning the text to print.

use std::fmt::Write;

use sdt_core::assembly::{self, Model};
use sdt_core::lft::Lft;
use sdt_core::linsys::logspace;
use sdt_core::spec::expr;
use sdt_core::StateSpace;

use crate::json::Json;
use crate::{Common, Failure};

type Outcome = Result<String, Failure>;

/// The model, with `--set` values substituted into the LFT and `--invert` applied.
struct Loaded {
    model: Model,
    /// The LFT after `--set` and `--invert`.
    lft: Lft,
    /// `--set` values.
    values: Vec<(String, f64)>,
}

fn parse_set(items: &[String]) -> Result<Vec<(String, f64)>, Failure> {
    items
        .iter()
        .map(|item| {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| Failure::input(format!("--set {item}: expected NAME=VALUE")))?;
            let x = constant(value).map_err(|e| Failure::input(format!("--set {item}: {e}")))?;
            Ok((name.trim().to_string(), x))
        })
        .collect()
}

/// A number or a constant expression (`pi / 4`).
fn constant(text: &str) -> Result<f64, String> {
    let e = expr::parse(text).map_err(|e| e.to_string())?;
    fn eval(e: &expr::Expr) -> Result<f64, String> {
        use expr::{Expr, Op};
        Ok(match e {
            Expr::Number(x) => *x,
            Expr::Name(n) if n == "pi" => std::f64::consts::PI,
            Expr::Name(n) => return Err(format!("`{n}` is not a number")),
            Expr::Neg(a) => -eval(a)?,
            Expr::Binary(op, a, b) => {
                let (a, b) = (eval(a)?, eval(b)?);
                match op {
                    Op::Add => a + b,
                    Op::Sub => a - b,
                    Op::Mul => a * b,
                    Op::Div => a / b,
                }
            }
            Expr::Pow(a, k) => eval(a)?.powi(*k),
            Expr::Call(f, a) => f.apply(eval(a)?),
        })
    }
    let x = eval(&e)?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("`{text}` is not finite"))
    }
}

/// Channel indices (0-based) from `--invert` (1-based indices or names).
fn channels(lft: &Lft, list: &str, what: &str) -> Result<Vec<usize>, Failure> {
    list.split(',')
        .map(|item| {
            let item = item.trim();
            if let Ok(k) = item.parse::<usize>() {
                let n = lft.nu().min(lft.ny());
                if k == 0 || k > n {
                    return Err(Failure::input(format!(
                        "{what} {item}: channel indices run from 1 to {n}"
                    )));
                }
                return Ok(k - 1);
            }
            lft.input_index(item)
                .or_else(|_| lft.output_index(item))
                .map_err(|_| {
                    Failure::input(format!(
                        "{what} {item}: no channel of that name (inputs: {}; outputs: {})",
                        lft.inputs().join(", "),
                        lft.outputs().join(", ")
                    ))
                })
        })
        .collect()
}

fn load(c: &Common) -> Result<Loaded, Failure> {
    let values = parse_set(&c.set)?;
    let model = assembly::load(&c.model)?;
    let pairs: Vec<(&str, f64)> = values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let mut lft = model.substitute(&pairs)?;
    if let Some(list) = &c.invert {
        let idx = channels(&lft, list, "--invert")?;
        lft = lft.invio(&idx)?;
    }
    Ok(Loaded { model, lft, values })
}

impl Loaded {
    /// The plain model at the parameter point (unset parameters nominal).
    fn system(&self) -> Result<StateSpace, Failure> {
        Ok(self.lft.nominal()?)
    }
}

fn warnings_json(w: &[String]) -> Json {
    Json::strings(w)
}

pub fn check(c: &Common) -> Outcome {
    let l = load(c)?;
    if c.json {
        return Ok(Json::object([
            ("ok", Json::Bool(true)),
            ("warnings", warnings_json(&l.model.warnings)),
        ])
        .render());
    }
    let mut out = format!("{}: ok", c.model.display());
    for w in &l.model.warnings {
        let _ = write!(out, "\nwarning: {w}");
    }
    Ok(out)
}

pub fn info(c: &Common) -> Outcome {
    let l = load(c)?;
    let lft = &l.lft;
    // Declared parameters; one fixed by --set shows its value and no occurrence.
    let rows: Vec<(String, f64, f64, f64, usize)> = l
        .model
        .parameters
        .iter()
        .map(|p| {
            let set = l
                .values
                .iter()
                .find(|(n, _)| n == p.name())
                .map(|(_, v)| *v);
            let occurrences = lft
                .blocks()
                .iter()
                .find(|x| x.parameter.name() == p.name())
                .map_or(0, |x| x.occurrences);
            (
                p.name().to_string(),
                set.unwrap_or(p.nominal()),
                p.lo(),
                p.hi(),
                occurrences,
            )
        })
        .collect();
    let params: Vec<Json> = rows
        .iter()
        .map(|(name, nominal, lo, hi, occ)| {
            Json::object([
                ("name", Json::Str(name.clone())),
                ("nominal", Json::Number(*nominal)),
                ("lo", Json::Number(*lo)),
                ("hi", Json::Number(*hi)),
                ("occurrences", Json::Int(*occ as i64)),
            ])
        })
        .collect();
    if c.json {
        return Ok(Json::object([
            ("name", Json::Str(l.model.name.clone())),
            ("states", Json::Int(lft.nx() as i64)),
            ("inputs", Json::strings(lft.inputs())),
            ("outputs", Json::strings(lft.outputs())),
            ("params", Json::Array(params)),
            ("delta_size", Json::Int(lft.delta_size() as i64)),
        ])
        .render());
    }
    let mut out = format!(
        "model {}: {} states, {} inputs, {} outputs, Delta size {}\n",
        l.model.name,
        lft.nx(),
        lft.nu(),
        lft.ny(),
        lft.delta_size()
    );
    let _ = writeln!(out, "inputs:  {}", lft.inputs().join(", "));
    let _ = writeln!(out, "outputs: {}", lft.outputs().join(", "));
    let _ = writeln!(
        out,
        "{:<16} {:>14} {:>14} {:>14} {:>11}",
        "parameter", "nominal", "lo", "hi", "occurrences"
    );
    for (name, nominal, lo, hi, occ) in &rows {
        let _ = writeln!(
            out,
            "{name:<16} {nominal:>14.6e} {lo:>14.6e} {hi:>14.6e} {occ:>11}"
        );
    }
    Ok(out.trim_end().to_string())
}

fn table(out: &mut String, title: &str, m: &nalgebra::DMatrix<f64>) {
    if m.is_empty() {
        let _ = writeln!(out, "{title} ({}x{}): empty", m.nrows(), m.ncols());
        return;
    }
    let _ = writeln!(out, "{title} ({}x{}):", m.nrows(), m.ncols());
    for i in 0..m.nrows() {
        let row: Vec<String> = (0..m.ncols())
            .map(|j| format!("{:>12.4e}", m[(i, j)]))
            .collect();
        let _ = writeln!(out, "  {}", row.join(" "));
    }
}

pub fn eval(c: &Common) -> Outcome {
    let l = load(c)?;
    let s = l.system()?;
    if c.json {
        return Ok(Json::object([
            ("a", Json::matrix(s.a())),
            ("b", Json::matrix(s.b())),
            ("c", Json::matrix(s.c())),
            ("d", Json::matrix(s.d())),
            ("inputs", Json::strings(s.inputs())),
            ("outputs", Json::strings(s.outputs())),
        ])
        .render());
    }
    let mut out = String::new();
    for (t, m) in [("A", s.a()), ("B", s.b()), ("C", s.c()), ("D", s.d())] {
        table(&mut out, t, m);
    }
    let _ = write!(
        out,
        "inputs:  {}\noutputs: {}",
        s.inputs().join(", "),
        s.outputs().join(", ")
    );
    Ok(out)
}

pub fn dcgain(c: &Common) -> Outcome {
    let l = load(c)?;
    let s = l.system()?;
    let g = s.dcgain()?;
    let warnings: Vec<String> = g
        .integrators()
        .iter()
        .map(|&(i, j)| {
            format!(
                "channel {} -> {} integrates: no static gain",
                s.inputs()[j],
                s.outputs()[i]
            )
        })
        .collect();
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    if c.json {
        let rows = Json::Array(
            g.gain
                .iter()
                .map(|r| {
                    Json::Array(
                        r.iter()
                            .map(|x| x.map_or(Json::Null, Json::Number))
                            .collect(),
                    )
                })
                .collect(),
        );
        return Ok(Json::object([
            ("dcgain", rows),
            ("inputs", Json::strings(s.inputs())),
            ("outputs", Json::strings(s.outputs())),
            ("warnings", Json::strings(&warnings)),
        ])
        .render());
    }
    let mut out = format!(
        "static gain ({} outputs x {} inputs; `inf` = integrator):\n",
        s.ny(),
        s.nu()
    );
    for (name, row) in s.outputs().iter().zip(&g.gain) {
        let cells: Vec<String> = row
            .iter()
            .map(|x| x.map_or(format!("{:>12}", "inf"), |x| format!("{x:>12.4e}")))
            .collect();
        let _ = writeln!(out, "  {name:<12} {}", cells.join(" "));
    }
    Ok(out.trim_end().to_string())
}

pub fn poles(c: &Common, minreal: bool, tol: Option<f64>) -> Outcome {
    let l = load(c)?;
    let mut s = l.system()?;
    let mut removed = 0;
    if minreal {
        if tol.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
            return Err(Failure::input("--tol must be a positive number"));
        }
        let m = s.minreal(tol)?;
        removed = m.removed;
        s = m.system;
    }
    let poles = s.damp()?;
    if c.json {
        let list = poles
            .iter()
            .map(|p| {
                Json::object([
                    ("re", Json::Number(p.re)),
                    ("im", Json::Number(p.im)),
                    ("wn", Json::Number(p.wn)),
                    ("zeta", Json::Number(p.zeta)),
                ])
            })
            .collect();
        return Ok(Json::object([
            ("poles", Json::Array(list)),
            ("removed", Json::Int(removed as i64)),
        ])
        .render());
    }
    let mut out = format!(
        "{} poles{}\n",
        poles.len(),
        if minreal {
            format!(" ({removed} states removed by the minimal realisation)")
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        out,
        "{:>14} {:>14} {:>14} {:>10}",
        "re (1/s)", "im (rad/s)", "wn (rad/s)", "zeta"
    );
    for p in &poles {
        let _ = writeln!(
            out,
            "{:>14.6e} {:>14.6e} {:>14.6e} {:>10.4e}",
            p.re, p.im, p.wn, p.zeta
        );
    }
    Ok(out.trim_end().to_string())
}

/// Frequencies from `--w` or `--wrange` (default 1e-2..1e3, 200 points).
fn frequencies(w: Option<&str>, wrange: Option<&str>) -> Result<Vec<f64>, Failure> {
    match (w, wrange) {
        (Some(_), Some(_)) => Err(Failure::input("give --w or --wrange, not both")),
        (Some(list), None) => list
            .split(',')
            .map(|x| constant(x.trim()).map_err(|e| Failure::input(format!("--w: {e}"))))
            .collect(),
        (None, Some(r)) => {
            let parts: Vec<&str> = r.split(':').collect();
            let [lo, hi, n] = parts.as_slice() else {
                return Err(Failure::input(format!("--wrange {r}: expected LO:HI:N")));
            };
            let lo = constant(lo).map_err(|e| Failure::input(format!("--wrange: {e}")))?;
            let hi = constant(hi).map_err(|e| Failure::input(format!("--wrange: {e}")))?;
            let n: usize = n.trim().parse().map_err(|_| {
                Failure::input(format!("--wrange: `{n}` is not a number of points"))
            })?;
            logspace(lo, hi, n).map_err(|e| Failure::input(format!("--wrange {r}: {e}")))
        }
        (None, None) => Ok(logspace(1e-2, 1e3, 200).expect("valid range")),
    }
}

pub fn freqresp(c: &Common, w: Option<&str>, wrange: Option<&str>) -> Outcome {
    let w = frequencies(w, wrange)?;
    if w.is_empty() || w.iter().any(|x| *x < 0.0) {
        return Err(Failure::input("frequencies must be non-negative"));
    }
    let l = load(c)?;
    let s = l.system()?;
    let r = s.freqresp(&w)?;
    if c.json {
        let part = |f: fn(&num_complex::Complex64) -> f64| {
            Json::Array(
                r.response
                    .iter()
                    .map(|g| {
                        Json::Array(
                            (0..g.nrows())
                                .map(|i| {
                                    Json::Array(
                                        (0..g.ncols())
                                            .map(|j| Json::Number(f(&g[(i, j)])))
                                            .collect(),
                                    )
                                })
                                .collect(),
                        )
                    })
                    .collect(),
            )
        };
        return Ok(Json::object([
            (
                "w",
                Json::Array(w.iter().map(|x| Json::Number(*x)).collect()),
            ),
            ("re", part(|z| z.re)),
            ("im", part(|z| z.im)),
            ("inputs", Json::strings(s.inputs())),
            ("outputs", Json::strings(s.outputs())),
        ])
        .render());
    }
    let mut out = String::new();
    for (wk, g) in w.iter().zip(&r.response) {
        let _ = writeln!(
            out,
            "w = {wk:.6e} rad/s: |G| (rows: outputs, columns: inputs)"
        );
        for i in 0..g.nrows() {
            let row: Vec<String> = (0..g.ncols())
                .map(|j| format!("{:>11.4e}", g[(i, j)].norm()))
                .collect();
            let _ = writeln!(out, "  {}", row.join(" "));
        }
    }
    Ok(out.trim_end().to_string())
}

/// A channel reference: 1-based index or name.
fn channel(names: &[String], item: &str, what: &str) -> Result<usize, Failure> {
    if let Ok(k) = item.parse::<usize>() {
        return if (1..=names.len()).contains(&k) {
            Ok(k - 1)
        } else {
            Err(Failure::input(format!(
                "{what} {item}: indices run from 1 to {}",
                names.len()
            )))
        };
    }
    names.iter().position(|n| n == item).ok_or_else(|| {
        Failure::input(format!(
            "{what} {item}: no channel of that name ({})",
            names.join(", ")
        ))
    })
}

pub fn bode(c: &Common, svg: &std::path::Path, wrange: Option<&str>, io: &[String]) -> Outcome {
    let w = frequencies(None, wrange)?;
    if w.iter().any(|x| *x <= 0.0) {
        return Err(Failure::input("a Bode plot needs positive frequencies"));
    }
    let l = load(c)?;
    let s = l.system()?;
    let pairs: Vec<(usize, usize)> = if io.is_empty() {
        (0..s.ny())
            .flat_map(|o| (0..s.nu()).map(move |i| (o, i)))
            .collect()
    } else {
        io.iter()
            .map(|p| {
                let (o, i) = p
                    .split_once(':')
                    .ok_or_else(|| Failure::input(format!("--io {p}: expected OUT:IN")))?;
                Ok((
                    channel(s.outputs(), o.trim(), "--io")?,
                    channel(s.inputs(), i.trim(), "--io")?,
                ))
            })
            .collect::<Result<_, Failure>>()?
    };
    let r = s.freqresp(&w)?;
    crate::bode::plot(svg, &l.model.name, &r, &pairs)
        .map_err(|e| Failure::input(format!("{}: {e}", svg.display())))?;
    if c.json {
        return Ok(Json::object([("file", Json::Str(svg.display().to_string()))]).render());
    }
    Ok(format!("wrote {} ({} curves)", svg.display(), pairs.len()))
}

pub fn lft(c: &Common) -> Outcome {
    let l = load(c)?;
    let lft = &l.lft;
    let blocks = lft
        .blocks()
        .iter()
        .map(|b| {
            Json::object([
                ("name", Json::Str(b.parameter.name().into())),
                ("occurrences", Json::Int(b.occurrences as i64)),
                ("nominal", Json::Number(b.parameter.nominal())),
                ("half_width", Json::Number(b.parameter.half_width())),
                // delta = (v - center) / half_width, v the LFT variable:
                // the value, or tan(value / 4) for an angle.
                ("center", Json::Number(b.parameter.center())),
                ("angle", Json::Bool(b.parameter.is_angle())),
            ])
        })
        .collect();
    let json = Json::object([
        ("m", Json::matrix(&lft.m())),
        ("blocks", Json::Array(blocks)),
        ("nx", Json::Int(lft.nx() as i64)),
        ("nu", Json::Int(lft.nu() as i64)),
        ("ny", Json::Int(lft.ny() as i64)),
        ("nz", Json::Int(lft.delta_size() as i64)),
    ]);
    if c.json {
        return Ok(json.render());
    }
    let mut out = format!(
        "LFT of {}: nx = {}, nu = {}, ny = {}, nz = {}\n",
        l.model.name,
        lft.nx(),
        lft.nu(),
        lft.ny(),
        lft.delta_size()
    );
    for b in lft.blocks() {
        let _ = writeln!(
            out,
            "  {:<16} {:>3} occurrences, nominal {:.6e}, centre {:.6e}, half-width {:.6e} (LFT variable{})",
            b.parameter.name(),
            b.occurrences,
            b.parameter.nominal(),
            b.parameter.center(),
            b.parameter.half_width(),
            if b.parameter.is_angle() {
                ": tan(angle / 4)"
            } else {
                ""
            }
        );
    }
    Ok(out.trim_end().to_string())
}

pub fn not_yet(c: &Common, command: &str, what: &str) -> Outcome {
    // Still validate the model so that bad input is reported as such.
    load(c)?;
    Err(Failure {
        status: 2,
        message: format!("`sdt {command}`: {what} is not available yet in this version"),
    })
}

/// `sdt codegen`: writes `NAME.rs` (`--lang rust`) or `NAME.h` and `NAME.c`
/// (`--lang c`) into `out`; `--set` parameters are fixed in the generated code.
pub fn codegen(c: &Common, lang: &str, out: &std::path::Path) -> Outcome {
    let l = load(c)?;
    let mut model = l.model.clone();
    model.lft = l.lft.clone();
    model
        .parameters
        .retain(|p| !l.values.iter().any(|(n, _)| n == p.name()));
    let files: Vec<(String, String)> = match lang {
        "rust" => vec![(
            format!("{}.rs", model.name),
            sdt_core::codegen::rust(&model)?,
        )],
        "c" => {
            let (h, src) = sdt_core::codegen::c(&model)?;
            vec![
                (format!("{}.h", model.name), h),
                (format!("{}.c", model.name), src),
            ]
        }
        other => {
            return Err(Failure::input(format!(
                "--lang {other}: expected rust or c"
            )))
        }
    };
    std::fs::create_dir_all(out)
        .map_err(|e| Failure::input(format!("--out {}: {e}", out.display())))?;
    let mut paths = Vec::new();
    for (name, text) in &files {
        let path = out.join(name);
        std::fs::write(&path, text)
            .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
        paths.push(path.display().to_string());
    }
    if c.json {
        return Ok(Json::object([("files", Json::strings(&paths))]).render());
    }
    Ok(paths.join("\n"))
}
