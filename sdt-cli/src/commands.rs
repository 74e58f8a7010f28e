//! The commands of CLI.md, each returning the text to print.

use std::fmt::Write;

use sdt_core::assembly::{self, Model};
use sdt_core::lft::Lft;
use sdt_core::linsys::logspace;
use sdt_core::spec::{expr, ModelSpec};
use sdt_core::StateSpace;

use crate::json::Json;
use crate::{Common, Failure};

pub(crate) type Outcome = Result<String, Failure>;

/// The model, with `--set` values substituted into the LFT and `--invert` applied.
pub(crate) struct Loaded {
    pub(crate) model: Model,
    /// The LFT after `--set` and `--invert`.
    pub(crate) lft: Lft,
    /// `--set` values.
    pub(crate) values: Vec<(String, f64)>,
}

pub(crate) fn parse_set(items: &[String]) -> Result<Vec<(String, f64)>, Failure> {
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
pub(crate) fn constant(text: &str) -> Result<f64, String> {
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
pub(crate) fn channels(lft: &Lft, list: &str, what: &str) -> Result<Vec<usize>, Failure> {
    let n = lft.nu().min(lft.ny());
    let mut picked: Vec<(usize, &str)> = Vec::new();
    for item in list.split(',').map(str::trim) {
        let k = if let Ok(k) = item.parse::<usize>() {
            if k == 0 || k > n {
                return Err(Failure::input(format!(
                    "{what} {item}: channel indices run from 1 to {n}"
                )));
            }
            k - 1
        } else {
            match lft.input_index(item).or_else(|_| lft.output_index(item)) {
                Ok(k) if k < n => k,
                Ok(k) => {
                    return Err(Failure::input(format!(
                        "{what} {item}: channel {} has no partner to swap with (only channels 1 to {n} pair an input with an output)",
                        k + 1
                    )))
                }
                Err(_) => {
                    let names = lft.inputs().iter().chain(lft.outputs()).map(String::as_str);
                    return Err(Failure::input(format!(
                        "{what} {item}: no channel of that name (inputs: {}; outputs: {}){}",
                        lft.inputs().join(", "),
                        lft.outputs().join(", "),
                        sdt_core::names::did_you_mean(item, names)
                    )));
                }
            }
        };
        if let Some((_, first)) = picked.iter().find(|(j, _)| *j == k) {
            return Err(Failure::input(format!(
                "{what}: `{first}` and `{item}` are the same channel ({})",
                k + 1
            )));
        }
        picked.push((k, item));
    }
    Ok(picked.into_iter().map(|(k, _)| k).collect())
}

/// Channel pair `k` (0-based) as the user counts it: `3 (Cm1 -> thdd1)`.
fn pair_label(lft: &Lft, k: usize) -> String {
    format!("{} ({} -> {})", k + 1, lft.inputs()[k], lft.outputs()[k])
}

pub(crate) fn load(c: &Common, warnings: &mut Vec<String>) -> Result<Loaded, Failure> {
    let values = parse_set(&c.set)?;
    let file = c.model.display().to_string();
    let (model, spec) = match state_space_file(&c.model)? {
        Some(model) => (model, None),
        None => {
            let spec = ModelSpec::load(&c.model)?;
            let dir = c.model.parent().unwrap_or(std::path::Path::new("."));
            (assembly::build(&spec, &file, dir)?, Some(spec))
        }
    };
    warnings.extend(model.warnings.iter().cloned());
    let pairs: Vec<(&str, f64)> = values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let mut lft = model.substitute(&pairs)?;
    if let (false, Some(spec)) = (pairs.is_empty(), &spec) {
        // Body data that is no physical body at this point (the triangle
        // inequality broken at a box corner, say): the model is still
        // evaluated, and the user told.
        warnings.extend(sdt_core::spec::admissible::warnings_at(
            spec, &file, &pairs,
        )?);
    }
    if let Some(list) = &c.invert {
        let idx = channels(&lft, list, "--invert")?;
        lft = lft.invio(&idx).map_err(|e| {
            // The library counts channels from 0; say which ones the user typed.
            let pairs: Vec<String> = idx.iter().map(|&k| pair_label(&lft, k)).collect();
            let mut f = Failure::from(e);
            for m in &mut f.messages {
                *m = format!("--invert {list} (channels {}): {m}", pairs.join(", "));
            }
            f
        })?;
    }
    Ok(Loaded { model, lft, values })
}

/// The model of a state-space JSON file (`sdt reduce --out`: top-level `a`,
/// `b`, `c`, `d`, `inputs`, `outputs`), as a constant model named by its
/// `name` or the file stem; `None` for any other file (a model description).
fn state_space_file(path: &std::path::Path) -> Result<Option<Model>, Failure> {
    use sdt_core::io::state_space;
    if !path
        .extension()
        .is_some_and(|x| x.eq_ignore_ascii_case("json"))
    {
        return Ok(None);
    }
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("{file}: cannot read the file: {e}")))?;
    if !state_space::is_state_space_json(&text) {
        return Ok(None);
    }
    let stem = path
        .file_stem()
        .map_or("model".to_string(), |s| s.to_string_lossy().into_owned());
    let (name, sys) = state_space::read_json(&text, &file, &stem)?;
    Ok(Some(Model::from_state_space(&name, sys)))
}

impl Loaded {
    /// The plain model at the parameter point (unset parameters nominal).
    pub(crate) fn system(&self) -> Result<StateSpace, Failure> {
        Ok(self.lft.nominal()?)
    }
}

fn warnings_json(w: &[String]) -> Json {
    Json::strings(w)
}

pub fn check(c: &Common, warnings: &mut Vec<String>) -> Outcome {
    let l = load(c, warnings)?;
    if c.json {
        return Ok(Json::object([
            ("ok", Json::Bool(true)),
            ("warnings", warnings_json(&l.model.warnings)),
        ])
        .render());
    }
    Ok(match l.model.warnings.len() {
        0 => format!("{}: ok", c.model.display()),
        1 => format!("{}: ok (1 warning)", c.model.display()),
        n => format!("{}: ok ({n} warnings)", c.model.display()),
    })
}

pub fn info(c: &Common, warnings: &mut Vec<String>) -> Outcome {
    let l = load(c, warnings)?;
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

/// Entries below this fraction of a matrix's norm print as 0 in tables:
/// they are rounding left by the assembly (JSON keeps the values).
pub(crate) const TABLE_ZERO: f64 = 1e-14;

/// A matrix as a table with its row and column labels; `cell` formats one
/// entry (already snapped to 0 below [`TABLE_ZERO`] of the matrix's
/// Frobenius norm).
pub(crate) fn labelled_table(
    out: &mut String,
    title: &str,
    m: &nalgebra::DMatrix<f64>,
    rows: &[String],
    cols: &[String],
) {
    if m.is_empty() {
        let _ = writeln!(out, "{title} ({}x{}): empty", m.nrows(), m.ncols());
        return;
    }
    let zero = TABLE_ZERO * m.norm();
    let cells: Vec<Vec<String>> = (0..m.nrows())
        .map(|i| {
            (0..m.ncols())
                .map(|j| {
                    let x = m[(i, j)];
                    if x.abs() <= zero {
                        "0".to_string()
                    } else {
                        format!("{x:.4e}")
                    }
                })
                .collect()
        })
        .collect();
    let _ = writeln!(out, "{title} ({}x{}):", m.nrows(), m.ncols());
    grid(out, rows, cols, &cells);
}

/// Rows of `cells` under the column labels, each after its row label.
pub(crate) fn grid(out: &mut String, rows: &[String], cols: &[String], cells: &[Vec<String>]) {
    let label = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0);
    let width: Vec<usize> = (0..cols.len())
        .map(|j| {
            cells
                .iter()
                .map(|r| r[j].chars().count())
                .chain([cols[j].chars().count(), 11])
                .max()
                .unwrap_or(11)
        })
        .collect();
    let mut head = format!("  {:label$}", "");
    for (c, w) in cols.iter().zip(&width) {
        let _ = write!(head, " {c:>w$}");
    }
    let _ = writeln!(out, "{}", head.trim_end());
    for (r, row) in rows.iter().zip(cells) {
        let mut line = format!("  {r:<label$}");
        for (x, w) in row.iter().zip(&width) {
            let _ = write!(line, " {x:>w$}");
        }
        let _ = writeln!(out, "{line}");
    }
}

pub fn eval(c: &Common, sensitivities: bool, warnings: &mut Vec<String>) -> Outcome {
    let l = load(c, warnings)?;
    let s = l.system()?;
    // The derivatives with respect to every declared parameter, at the
    // point of --set (the others nominal).
    let derivatives = if sensitivities {
        if c.invert.is_some() {
            return Err(Failure::input(
                "--sensitivities: not with --invert (the derivatives are those of the model as described)"
                    .to_string(),
            ));
        }
        let pairs: Vec<(&str, f64)> = l.values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let (_, ds) = l.model.eval_with_sensitivities(&pairs)?;
        l.model
            .parameters
            .iter()
            .map(|p| p.name().to_string())
            .zip(ds)
            .collect()
    } else {
        Vec::new()
    };
    let states = s.state_names();
    if c.json {
        let mut fields = vec![
            ("a", Json::matrix(s.a())),
            ("b", Json::matrix(s.b())),
            ("c", Json::matrix(s.c())),
            ("d", Json::matrix(s.d())),
            ("inputs", Json::strings(s.inputs())),
            ("outputs", Json::strings(s.outputs())),
            ("states", Json::strings(states)),
        ];
        if sensitivities {
            let list = derivatives
                .iter()
                .map(|(name, d): &(String, StateSpace)| {
                    Json::object([
                        ("parameter", Json::Str(name.clone())),
                        ("a", Json::matrix(d.a())),
                        ("b", Json::matrix(d.b())),
                        ("c", Json::matrix(d.c())),
                        ("d", Json::matrix(d.d())),
                    ])
                })
                .collect();
            fields.push(("sensitivities", Json::Array(list)));
        }
        return Ok(Json::Object(
            fields
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
        )
        .render());
    }
    let mut out = String::new();
    let (ins, outs) = (s.inputs(), s.outputs());
    labelled_table(&mut out, "A", s.a(), states, states);
    labelled_table(&mut out, "B", s.b(), states, ins);
    labelled_table(&mut out, "C", s.c(), outs, states);
    labelled_table(&mut out, "D", s.d(), outs, ins);
    for (name, d) in &derivatives {
        labelled_table(&mut out, &format!("dA/d{name}"), d.a(), states, states);
        labelled_table(&mut out, &format!("dB/d{name}"), d.b(), states, ins);
        labelled_table(&mut out, &format!("dC/d{name}"), d.c(), outs, states);
        labelled_table(&mut out, &format!("dD/d{name}"), d.d(), outs, ins);
    }
    Ok(out.trim_end().to_string())
}

pub fn dcgain(c: &Common, warnings: &mut Vec<String>) -> Outcome {
    let l = load(c, warnings)?;
    let s = l.system()?;
    let g = s.dcgain()?;
    let found: Vec<String> = g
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
    warnings.extend(found.iter().cloned());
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
            ("warnings", Json::strings(&found)),
        ])
        .render());
    }
    // Snap rounding to 0 relative to the finite entries, as in `eval`.
    let norm = g
        .gain
        .iter()
        .flatten()
        .flatten()
        .map(|x| x * x)
        .sum::<f64>()
        .sqrt();
    let cells: Vec<Vec<String>> = g
        .gain
        .iter()
        .map(|row| {
            row.iter()
                .map(|x| match x {
                    None => "inf".to_string(),
                    Some(x) if x.abs() <= TABLE_ZERO * norm => "0".to_string(),
                    Some(x) => format!("{x:.4e}"),
                })
                .collect()
        })
        .collect();
    let mut out = format!(
        "static gain ({} outputs x {} inputs; `inf` = integrator):\n",
        s.ny(),
        s.nu()
    );
    grid(&mut out, s.outputs(), s.inputs(), &cells);
    Ok(out.trim_end().to_string())
}

pub fn poles(c: &Common, minreal: bool, tol: Option<f64>, warnings: &mut Vec<String>) -> Outcome {
    let l = load(c, warnings)?;
    let mut s = l.system()?;
    let mut removed = 0;
    if tol.is_some() && !minreal {
        return Err(Failure::input(
            "--tol is the tolerance of the minimal realisation: give it with --minreal",
        ));
    }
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
                    ("zeta", p.zeta.map_or(Json::Null, Json::Number)),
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
        if p.wn == 0.0 {
            // The origin (within rounding of A): an integrator, no damping.
            let _ = writeln!(out, "{:>14} {:>14} {:>14} {:>10}", 0, 0, 0, "-");
            continue;
        }
        let zeta = p.zeta.map_or("-".to_string(), |z| format!("{z:.4e}"));
        let _ = writeln!(
            out,
            "{:>14.6e} {:>14.6e} {:>14.6e} {zeta:>10}",
            p.re, p.im, p.wn
        );
    }
    Ok(out.trim_end().to_string())
}

/// Frequencies from `--w` or `--wrange` (default 1e-2..1e3, 200 points).
pub(crate) fn frequencies(w: Option<&str>, wrange: Option<&str>) -> Result<Vec<f64>, Failure> {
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

pub fn freqresp(
    c: &Common,
    w: Option<&str>,
    wrange: Option<&str>,
    warnings: &mut Vec<String>,
) -> Outcome {
    let w = frequencies(w, wrange)?;
    if w.is_empty() || w.iter().any(|x| *x < 0.0) {
        return Err(Failure::input("frequencies must be non-negative"));
    }
    let l = load(c, warnings)?;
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
        let zero = TABLE_ZERO * g.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let mut magnitude = Vec::with_capacity(g.nrows());
        let mut phase = Vec::with_capacity(g.nrows());
        for i in 0..g.nrows() {
            let (mut m, mut p) = (Vec::new(), Vec::new());
            for j in 0..g.ncols() {
                let z = g[(i, j)];
                if z.norm() <= zero {
                    m.push("0".to_string());
                    p.push("-".to_string());
                } else {
                    m.push(format!("{:.4e}", z.norm()));
                    p.push(format!("{:.2}", z.arg().to_degrees()));
                }
            }
            magnitude.push(m);
            phase.push(p);
        }
        let _ = writeln!(
            out,
            "w = {wk:.6e} rad/s: magnitude |G| (rows: outputs, columns: inputs)"
        );
        grid(&mut out, s.outputs(), s.inputs(), &magnitude);
        let _ = writeln!(out, "w = {wk:.6e} rad/s: phase of G (deg)");
        grid(&mut out, s.outputs(), s.inputs(), &phase);
    }
    Ok(out.trim_end().to_string())
}

/// A channel reference: 1-based index or name.
pub(crate) fn channel(names: &[String], item: &str, what: &str) -> Result<usize, Failure> {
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
            "{what} {item}: no channel of that name ({}){}",
            names.join(", "),
            sdt_core::names::did_you_mean(item, names.iter().map(String::as_str))
        ))
    })
}

/// One `--io OUT:IN` pair (1-based indices or names) as 0-based
/// `(output, input)` indices of `s`.
pub(crate) fn io_pair(s: &StateSpace, item: &str) -> Result<(usize, usize), Failure> {
    let (o, i) = item
        .split_once(':')
        .ok_or_else(|| Failure::input(format!("--io {item}: expected OUT:IN")))?;
    Ok((
        channel(s.outputs(), o.trim(), "--io")?,
        channel(s.inputs(), i.trim(), "--io")?,
    ))
}

pub fn lft(c: &Common, minreal: bool, warnings: &mut Vec<String>) -> Outcome {
    let l = load(c, warnings)?;
    // With --minreal: the minimal realisation of the augmented model, exact
    // for every Delta (states and occurrences that no channel reaches).
    let reduction = if minreal {
        Some(l.lft.minreal_states(None)?)
    } else {
        None
    };
    let lft = reduction.as_ref().map_or(&l.lft, |r| &r.model);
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
    let mut json = Json::object([
        ("m", Json::matrix(&lft.m())),
        ("blocks", Json::Array(blocks)),
        ("nx", Json::Int(lft.nx() as i64)),
        ("nu", Json::Int(lft.nu() as i64)),
        ("ny", Json::Int(lft.ny() as i64)),
        ("nz", Json::Int(lft.delta_size() as i64)),
    ]);
    if let (Some(r), Json::Object(fields)) = (&reduction, &mut json) {
        fields.push(("removed".to_string(), Json::Int(r.removed as i64)));
    }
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
    if let Some(r) = &reduction {
        let _ = writeln!(
            out,
            "minimal realisation: {} states removed ({} -> {}), exact for every parameter value",
            r.removed,
            r.removed + lft.nx(),
            lft.nx()
        );
        for z in &r.removed_poles {
            let _ = writeln!(out, "  removed pole {:>14.6e} {:>+14.6e}j", z.re, z.im);
        }
    }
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

/// `sdt codegen`: writes `NAME.rs` (`--lang rust`) or `NAME.h` and `NAME.c`
/// (`--lang c`) into `out`; `--set` parameters are fixed in the generated
/// code. With `--runtime shared` (C) the kernels go once into
/// `sdt_runtime.h` and `sdt_runtime.c` next to them. With `--precision f32`
/// the files are `NAME_f32.*` (and `sdt_f32_runtime.*`), in single precision.
pub fn codegen(
    c: &Common,
    lang: &str,
    out: &std::path::Path,
    runtime: Option<&str>,
    precision: &str,
    warnings: &mut Vec<String>,
) -> Outcome {
    use sdt_core::codegen::Precision;
    let precision = match precision {
        "f64" => Precision::F64,
        "f32" => Precision::F32,
        other => {
            return Err(Failure::input(format!(
                "--precision {other}: expected f64 or f32"
            )))
        }
    };
    let suffix = precision.suffix();
    let shared = match (lang, runtime) {
        ("c", None | Some("model")) | ("rust", _) => false,
        ("c", Some("shared")) => true,
        ("c", Some(other)) => {
            return Err(Failure::input(format!(
                "--runtime {other}: with --lang c, expected model or shared"
            )))
        }
        _ => false,
    };
    let l = load(c, warnings)?;
    // The generator's input: the LFT at the parameter point and the
    // parameters left free (a state-space file has none).
    let parameters: Vec<_> = l
        .model
        .parameters
        .iter()
        .filter(|p| !l.values.iter().any(|(n, _)| n == p.name()))
        .cloned()
        .collect();
    let name = l.model.name.as_str();
    let source = sdt_core::codegen::Source::new(name, &l.lft, &parameters);
    let files: Vec<(String, String)> = match lang {
        "rust" => vec![(
            format!("{name}{suffix}.rs"),
            sdt_core::codegen::rust_with_precision(
                source,
                runtime.unwrap_or(sdt_core::codegen::DEFAULT_RUNTIME),
                precision,
            )?,
        )],
        "c" => {
            use sdt_core::codegen::CRuntime;
            let mode = if shared {
                CRuntime::Shared
            } else {
                CRuntime::PerModel
            };
            let (h, src) = sdt_core::codegen::c_with_precision(source, mode, precision)?;
            let mut files = vec![
                (format!("{name}{suffix}.h"), h),
                (format!("{name}{suffix}.c"), src),
            ];
            if shared {
                let (rh, rc) = sdt_core::codegen::c_runtime_with_precision(precision);
                let base = precision.c_runtime_name();
                files.push((format!("{base}.h"), rh));
                files.push((format!("{base}.c"), rc));
            }
            files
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

/// `sdt modes`: the modal effective masses of a NASTRAN run (CLI.md).
pub fn modes(
    f06: &std::path::Path,
    bdf: Option<&std::path::Path>,
    grid: Option<u32>,
    json: bool,
) -> Outcome {
    use sdt_core::io::nastran::{bdf::Bdf, effective_mass, f06 as reader};
    let run = reader::read(f06, None)?;
    let deck = bdf.map(Bdf::read).transpose()?;
    let table = effective_mass::effective_masses(&run, deck.as_ref(), grid)?;
    let six = |x: &[f64; 6]| Json::Array(x.iter().map(|v| Json::Number(*v)).collect());
    let shares = |x: &[Option<f64>; 6]| {
        Json::Array(
            x.iter()
                .map(|v| v.map_or(Json::Null, Json::Number))
                .collect(),
        )
    };
    if json {
        let modes = table
            .modes
            .iter()
            .map(|m| {
                Json::object([
                    ("mode", Json::Int(i64::from(m.mode))),
                    ("omega", Json::Number(m.omega)),
                    ("hz", Json::Number(m.hz)),
                    ("effective_mass", six(&m.effective_mass)),
                    ("share", shares(&m.share)),
                    ("cumulative", shares(&m.cumulative)),
                ])
            })
            .collect();
        return Ok(Json::object([
            ("grid", Json::Int(i64::from(table.grid))),
            ("total", six(&table.total)),
            ("total_mass", Json::Number(table.total_mass)),
            ("modes", Json::Array(modes)),
        ])
        .render());
    }
    let percent = |x: &Option<f64>| x.map_or("-".to_string(), |v| format!("{:.2}", 100.0 * v));
    let mut out = format!(
        "{}: {} modes; rigid mass at {} (run's units): {}\n",
        f06.display(),
        table.modes.len(),
        if table.grid == 0 {
            "the basic origin".to_string()
        } else {
            format!("GRID {}", table.grid)
        },
        table
            .total
            .iter()
            .zip(["x", "y", "z", "rx", "ry", "rz"])
            .map(|(v, d)| format!("{d} {v:.6e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let cols: Vec<String> = ["mode", "omega (rad/s)", "f (Hz)"]
        .iter()
        .map(|s| s.to_string())
        .chain(
            ["x", "y", "z", "rx", "ry", "rz"]
                .iter()
                .map(|d| format!("{d} % (cum.)")),
        )
        .collect();
    let rows: Vec<String> = table.modes.iter().map(|m| m.mode.to_string()).collect();
    let cells: Vec<Vec<String>> = table
        .modes
        .iter()
        .map(|m| {
            let mut row = vec![format!("{:.6e}", m.omega), format!("{:.6e}", m.hz)];
            row.extend(
                m.share
                    .iter()
                    .zip(&m.cumulative)
                    .map(|(s, c)| format!("{} ({})", percent(s), percent(c))),
            );
            row
        })
        .collect();
    grid_table(&mut out, &rows, &cols, &cells);
    Ok(out.trim_end().to_string())
}

/// [`grid`] with a header for the row labels too.
pub(crate) fn grid_table(
    out: &mut String,
    rows: &[String],
    cols: &[String],
    cells: &[Vec<String>],
) {
    let mut labelled = Vec::with_capacity(cells.len());
    for (r, row) in rows.iter().zip(cells) {
        let mut line = vec![r.clone()];
        line.extend(row.iter().cloned());
        labelled.push(line);
    }
    let blank: Vec<String> = vec![String::new(); rows.len()];
    grid(out, &blank, cols, &labelled);
}
