//! `sdt reduce`: a reduced state space of the model at the parameter point
//! (minimal realisation, removal of slow modes, or balanced truncation that
//! keeps the integrators and unstable poles), optionally written as a
//! state-space JSON file that the model commands read back.

use std::fmt::Write;
use std::path::Path;

use num_complex::Complex64;

use crate::commands::{labelled_table, load, Outcome};
use crate::json::Json;
use crate::{Common, Failure};

/// The reduction asked for (exactly one of the options).
pub enum Method {
    /// `--minreal`: remove uncontrollable and unobservable states.
    Minreal,
    /// `--slow WC`: remove the modes with `|s| < WC` (rad/s).
    Slow(f64),
    /// `--balanced N`: keep `N` states, integrators and unstable poles included.
    Balanced(usize),
}

impl Method {
    /// From the three options; exactly one must be given.
    pub fn from_options(
        minreal: bool,
        slow: Option<f64>,
        balanced: Option<usize>,
    ) -> Result<Method, Failure> {
        match (minreal, slow, balanced) {
            (true, None, None) => Ok(Method::Minreal),
            (false, Some(w), None) => {
                if w.is_finite() && w > 0.0 {
                    Ok(Method::Slow(w))
                } else {
                    Err(Failure::input(format!(
                        "--slow {w}: the cut-off must be a finite frequency > 0 rad/s"
                    )))
                }
            }
            (false, None, Some(n)) => Ok(Method::Balanced(n)),
            (false, None, None) => Err(Failure::input(
                "give one of --minreal, --slow WC or --balanced N",
            )),
            _ => Err(Failure::input(
                "give only one of --minreal, --slow WC and --balanced N",
            )),
        }
    }
}

fn poles_json(p: &[Complex64]) -> Json {
    Json::Array(
        p.iter()
            .map(|z| Json::object([("re", Json::Number(z.re)), ("im", Json::Number(z.im))]))
            .collect(),
    )
}

fn numbers(x: &[f64]) -> Json {
    Json::Array(x.iter().map(|v| Json::Number(*v)).collect())
}

/// `sdt reduce MODEL --minreal | --slow WC | --balanced N [--out FILE.json]`.
pub fn reduce(
    c: &Common,
    method: &Method,
    out: Option<&Path>,
    warnings: &mut Vec<String>,
) -> Outcome {
    let l = load(c, warnings)?;
    let s = l.system()?;
    let (reduced, removed_poles, hankel, bound, kept) = match method {
        Method::Minreal => {
            let m = s.minreal(None)?;
            (m.system, m.removed_poles, Vec::new(), None, Vec::new())
        }
        Method::Slow(w) => {
            let m = s.remove_slow_modes(*w)?;
            (m.system, m.removed_poles, Vec::new(), None, Vec::new())
        }
        Method::Balanced(n) => {
            let b = s.balanced_truncation_keeping_unstable(*n)?;
            (
                b.system,
                Vec::new(),
                b.hankel_singular_values,
                Some(b.error_bound),
                b.kept_poles,
            )
        }
    };
    let removed = s.nx() - reduced.nx();
    if let Some(path) = out {
        let file = Json::object([
            ("name", Json::Str(format!("{}_reduced", l.model.name))),
            ("a", Json::matrix(reduced.a())),
            ("b", Json::matrix(reduced.b())),
            ("c", Json::matrix(reduced.c())),
            ("d", Json::matrix(reduced.d())),
            ("inputs", Json::strings(reduced.inputs())),
            ("outputs", Json::strings(reduced.outputs())),
            ("states", Json::strings(reduced.state_names())),
        ]);
        std::fs::write(path, file.render() + "\n")
            .map_err(|e| Failure::input(format!("--out {}: {e}", path.display())))?;
    }
    if c.json {
        return Ok(Json::object([
            ("a", Json::matrix(reduced.a())),
            ("b", Json::matrix(reduced.b())),
            ("c", Json::matrix(reduced.c())),
            ("d", Json::matrix(reduced.d())),
            ("inputs", Json::strings(reduced.inputs())),
            ("outputs", Json::strings(reduced.outputs())),
            ("removed", Json::Int(removed as i64)),
            ("removed_poles", poles_json(&removed_poles)),
            ("hankel", numbers(&hankel)),
        ])
        .render());
    }
    let mut text = format!(
        "{} states -> {} ({removed} removed)\n",
        s.nx(),
        reduced.nx()
    );
    if !removed_poles.is_empty() {
        let _ = writeln!(text, "removed poles (1/s):");
        for z in &removed_poles {
            let _ = writeln!(text, "  {:>14.6e} {:>+14.6e}j", z.re, z.im);
        }
    }
    if !kept.is_empty() {
        let _ = writeln!(
            text,
            "kept as they are: {} integrator or unstable pole(s)",
            kept.len()
        );
    }
    if !hankel.is_empty() {
        let _ = writeln!(text, "Hankel singular values of the stable part:");
        for (k, h) in hankel.iter().enumerate() {
            let mark = if k < reduced.nx() - kept.len() {
                "kept"
            } else {
                "discarded"
            };
            let _ = writeln!(text, "  {:>4} {h:>14.6e}  {mark}", k + 1);
        }
    }
    if let Some(b) = bound {
        let _ = writeln!(
            text,
            "error bound ||G - G_r||_inf <= {b:.6e} (2 x sum of the discarded values)"
        );
    }
    if let Some(path) = out {
        let _ = writeln!(text, "wrote {}", path.display());
    }
    let states = reduced.state_names();
    let (ins, outs) = (reduced.inputs(), reduced.outputs());
    labelled_table(&mut text, "A", reduced.a(), states, states);
    labelled_table(&mut text, "B", reduced.b(), states, ins);
    labelled_table(&mut text, "C", reduced.c(), outs, states);
    labelled_table(&mut text, "D", reduced.d(), outs, ins);
    Ok(text.trim_end().to_string())
}
