//! `sdt zeros`: the transmission zeros of the model at the parameter point.

use std::fmt::Write;

use crate::commands::{io_pair, load, Outcome};
use crate::json::Json;
use crate::Common;

/// `sdt zeros MODEL [--io OUT:IN]`: the transmission zeros (the invariant
/// zeros of a minimal realisation) of all channels, or of one pair.
pub fn zeros(c: &Common, io: Option<&str>, warnings: &mut Vec<String>) -> Outcome {
    let l = load(c, warnings)?;
    let mut s = l.system()?;
    if let Some(item) = io {
        let (o, i) = io_pair(&s, item)?;
        s = s.select(&[i], &[o])?;
    }
    let z = s.zeros()?;
    if c.json {
        let list = z
            .iter()
            .map(|z| Json::object([("re", Json::Number(z.re)), ("im", Json::Number(z.im))]))
            .collect();
        return Ok(Json::object([("zeros", Json::Array(list))]).render());
    }
    let mut out = format!(
        "{} transmission zero{} ({} outputs x {} inputs)\n",
        z.len(),
        if z.len() == 1 { "" } else { "s" },
        s.ny(),
        s.nu()
    );
    if z.is_empty() {
        return Ok(out.trim_end().to_string());
    }
    let _ = writeln!(
        out,
        "{:>14} {:>14} {:>14} {:>11}",
        "re (1/s)", "im (rad/s)", "wn (rad/s)", "zeta"
    );
    for z in &z {
        let wn = z.norm();
        let zeta = if wn > 0.0 {
            format!("{:.4e}", -z.re / wn)
        } else {
            "-".to_string()
        };
        let _ = writeln!(
            out,
            "{:>14.6e} {:>14.6e} {wn:>14.6e} {zeta:>11}",
            z.re, z.im
        );
    }
    Ok(out.trim_end().to_string())
}
