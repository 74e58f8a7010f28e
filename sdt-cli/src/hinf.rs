//! `sdt hinf`: the peak gain (H-infinity norm) of the model at the parameter
//! point, over all frequencies or a band, optionally on one channel pair and
//! with channel weights; and the option parsers `sdt worstcase` shares.

use sdt_core::analysis::HinfNorm;
use sdt_core::StateSpace;

use crate::commands::{constant, io_pair, load, Outcome};
use crate::json::Json;
use crate::{Common, Failure};

/// `--band W1:W2` (rad/s; W2 may be `inf`).
pub(crate) fn parse_band(text: Option<&str>) -> Result<Option<(f64, f64)>, Failure> {
    let Some(text) = text else { return Ok(None) };
    let bad = |why: String| Failure::input(format!("--band {text}: {why}"));
    let (lo, hi) = text
        .split_once(':')
        .ok_or_else(|| bad("expected W1:W2 (rad/s)".into()))?;
    let lo = constant(lo).map_err(|e| bad(format!("W1: {e}")))?;
    let hi = if hi.trim() == "inf" {
        f64::INFINITY
    } else {
        constant(hi).map_err(|e| bad(format!("W2: {e}")))?
    };
    if !(lo >= 0.0 && hi > lo) {
        return Err(bad("the band needs 0 <= W1 < W2".into()));
    }
    Ok(Some((lo, hi)))
}

/// Output and input weights `(name, weight)`.
pub(crate) type Weights = (Vec<(String, f64)>, Vec<(String, f64)>);

/// `--weights OUT=W,...;IN=W,...` (either list may be empty).
pub(crate) fn parse_weights(text: Option<&str>) -> Result<Weights, Failure> {
    let Some(text) = text else {
        return Ok((Vec::new(), Vec::new()));
    };
    let bad = |why: String| Failure::input(format!("--weights {text}: {why}"));
    let (outs, ins) = text.split_once(';').unwrap_or((text, ""));
    let list = |part: &str| -> Result<Vec<(String, f64)>, Failure> {
        part.split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|item| {
                let (name, w) = item
                    .split_once('=')
                    .ok_or_else(|| bad(format!("`{item}`: expected NAME=W")))?;
                let w = constant(w).map_err(|e| bad(format!("`{item}`: {e}")))?;
                if w <= 0.0 {
                    return Err(bad(format!("`{item}`: a weight must be positive")));
                }
                Ok((name.trim().to_string(), w))
            })
            .collect()
    };
    Ok((list(outs)?, list(ins)?))
}

/// The weighted model, restricted to `--io OUT:IN` when given. Weights name
/// channels of the whole model, before the selection.
pub(crate) fn channels_of(
    s: &StateSpace,
    io: Option<&str>,
    weights: &Weights,
) -> Result<StateSpace, Failure> {
    fn as_ref(v: &[(String, f64)]) -> Vec<(&str, f64)> {
        v.iter().map(|(n, w)| (n.as_str(), *w)).collect()
    }
    let w = s
        .weighted(&as_ref(&weights.0), &as_ref(&weights.1))
        .map_err(|e| with_option("--weights", e))?;
    match io {
        None => Ok(w),
        Some(item) => {
            let (o, i) = io_pair(&w, item)?;
            Ok(w.select(&[i], &[o])?)
        }
    }
}

fn with_option(option: &str, e: sdt_core::Error) -> Failure {
    let mut f = Failure::from(e);
    for m in &mut f.messages {
        *m = format!("{option}: {m}");
    }
    f
}

/// A norm error with the option that avoids an axis pole.
pub(crate) fn norm_failure(e: sdt_core::Error, band: Option<(f64, f64)>) -> Failure {
    let axis = e.to_string().contains("imaginary axis");
    let mut f = Failure::from(e);
    if axis {
        let hint = if band.is_none() {
            " (give --band W1:W2 with W1 > 0 to leave out an integrator of a free-floating model, or a band without the undamped mode)"
        } else {
            " (give a --band W1:W2 that leaves the pole out)"
        };
        for m in &mut f.messages {
            m.push_str(hint);
        }
    }
    f
}

/// The norm's JSON pairs: `gain`, `frequency` (`null` for a peak reached
/// as w -> inf), `db`.
pub(crate) fn norm_pairs(n: &HinfNorm) -> Vec<(String, Json)> {
    vec![
        ("gain".into(), Json::Number(n.gain)),
        ("frequency".into(), Json::Number(n.frequency)),
        ("db".into(), Json::Number(20.0 * n.gain.log10())),
    ]
}

/// "1.2e0 (1.6 dB) at 3.4e0 rad/s".
pub(crate) fn norm_text(n: &HinfNorm) -> String {
    let at = if n.frequency.is_infinite() {
        "as w -> inf (the feedthrough D)".to_string()
    } else if n.frequency == 0.0 {
        "at w = 0 (static)".to_string()
    } else {
        format!("at {:.6e} rad/s", n.frequency)
    };
    format!("{:.10e} ({:.3} dB) {at}", n.gain, 20.0 * n.gain.log10())
}

pub fn hinf(
    c: &Common,
    io: Option<&str>,
    band: Option<&str>,
    weights: Option<&str>,
    warnings: &mut Vec<String>,
) -> Outcome {
    let band = parse_band(band)?;
    let weights = parse_weights(weights)?;
    let l = load(c, warnings)?;
    let s = channels_of(&l.system()?, io, &weights)?;
    let n = s.hinf_norm(band).map_err(|e| norm_failure(e, band))?;
    if c.json {
        return Ok(Json::Object(norm_pairs(&n)).render());
    }
    let what = match io {
        Some(p) => format!("channel {p}"),
        None => format!("{} outputs x {} inputs", s.ny(), s.nu()),
    };
    let band = band.map_or(String::new(), |(a, b)| {
        format!(" over [{a:e}, {b:e}] rad/s")
    });
    Ok(format!("peak gain of {what}{band}: {}", norm_text(&n)))
}
