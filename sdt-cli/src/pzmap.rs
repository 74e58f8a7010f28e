//! `sdt pzmap`: the pole-zero map of the model at the parameter point (SVG).

use std::path::Path;

use num_complex::Complex64;
use sdt_core::StateSpace;

use crate::commands::{load, Outcome};
use crate::json::Json;
use crate::plot::poles::pole_zero_map;
use crate::{Common, Failure};

/// The transmission zeros of `s` drawn on the map (those of `sdt zeros`).
fn transmission_zeros(s: &StateSpace) -> Result<Vec<Complex64>, Failure> {
    Ok(s.zeros()?)
}

pub fn pzmap(c: &Common, svg: &Path, warnings: &mut Vec<String>) -> Outcome {
    let l = load(c, warnings)?;
    let s = l.system()?;
    let poles = s.damp()?;
    let zeros = transmission_zeros(&s)?;
    let p: Vec<Complex64> = poles.iter().map(|p| Complex64::new(p.re, p.im)).collect();
    let fig = pole_zero_map(&l.model.name, &p, &zeros);
    crate::plot::write_svg(svg, &fig)
        .map_err(|e| Failure::input(format!("--svg {}: {e}", svg.display())))?;
    if c.json {
        let poles = poles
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
        let zeros = zeros
            .iter()
            .map(|z| Json::object([("re", Json::Number(z.re)), ("im", Json::Number(z.im))]))
            .collect();
        return Ok(Json::object([
            ("file", Json::Str(svg.display().to_string())),
            ("poles", Json::Array(poles)),
            ("zeros", Json::Array(zeros)),
        ])
        .render());
    }
    Ok(format!(
        "wrote {} ({} poles, {} zeros)",
        svg.display(),
        p.len(),
        zeros.len()
    ))
}
