//! `sdt worstcase`: the largest peak gain of the chosen channels over the
//! band, over the parameter box, and where it is reached.

use std::io::{IsTerminal, Write as _};
use std::time::{Duration, Instant};

use sdt_core::analysis::{worst_case, HinfNorm, WorstCaseOptions};
use sdt_core::StateSpace;

use crate::commands::{load, Outcome};
use crate::hinf::{channels_of, norm_failure, norm_pairs, norm_text, parse_band, parse_weights};
use crate::json::Json;
use crate::{Common, Failure};

/// A progress bar on stderr, drawn only when stderr is a terminal and the
/// run has lasted more than a second (never in tests or pipes).
struct Progress {
    start: Instant,
    terminal: bool,
    drawn: bool,
    last: Option<Instant>,
}

impl Progress {
    fn new() -> Self {
        Progress {
            start: Instant::now(),
            terminal: std::io::stderr().is_terminal(),
            drawn: false,
            last: None,
        }
    }

    fn update(&mut self, done: usize, total: usize) {
        if !self.terminal || self.start.elapsed() < Duration::from_secs(1) {
            return;
        }
        // At most ten redraws a second.
        if self
            .last
            .is_some_and(|t| t.elapsed() < Duration::from_millis(100))
            && done < total
        {
            return;
        }
        self.last = Some(Instant::now());
        let width = 40;
        let filled = (done * width).checked_div(total).unwrap_or(width);
        let _ = write!(
            std::io::stderr(),
            "\rworst case [{}{}] {done}/{total} evaluations",
            "#".repeat(filled),
            " ".repeat(width - filled)
        );
        self.drawn = true;
    }

    fn clear(&self) {
        if self.drawn {
            let _ = write!(std::io::stderr(), "\r\x1b[K");
        }
    }
}

/// Most samples: beyond it a run takes hours.
const MAX_SAMPLES: usize = 10_000_000;

#[allow(clippy::too_many_arguments)]
pub fn worstcase(
    c: &Common,
    io: Option<&str>,
    band: Option<&str>,
    weights: Option<&str>,
    samples: usize,
    seed: u64,
    warnings: &mut Vec<String>,
) -> Outcome {
    let band = parse_band(band)?;
    let weights = parse_weights(weights)?;
    if samples == 0 || samples > MAX_SAMPLES {
        return Err(Failure::input(format!(
            "--samples {samples}: give 1 to {MAX_SAMPLES}"
        )));
    }
    let l = load(c, warnings)?;
    let nominal = l.system()?;
    // Channel names and weights are checked once, at the nominal, so that
    // a bad option is an input error and not a refusal at every sample.
    let picked = channels_of(&nominal, io, &weights)?;
    picked.hinf_norm(band).map_err(|e| norm_failure(e, band))?;
    let gain_of = |s: &StateSpace| -> sdt_core::Result<HinfNorm> {
        let picked = channels_of(s, io, &weights).map_err(|f| sdt_core::Error::Numerical {
            context: "worst case".into(),
            reason: f.messages.join("; "),
        })?;
        picked.hinf_norm(band)
    };
    let options = WorstCaseOptions {
        samples,
        seed,
        ..Default::default()
    };
    let mut bar = Progress::new();
    let result = worst_case(&l.lft, &gain_of, &options, &mut |d, t| bar.update(d, t));
    bar.clear();
    let w = result.map_err(|e| norm_failure(e, band))?;
    if w.refused > 0 {
        warnings.push(format!(
            "{} of {} samples refused (the model is singular there or its gain is infinite): skipped",
            w.refused, w.samples
        ));
    }
    let peak = HinfNorm {
        gain: w.gain,
        frequency: w.frequency,
    };
    if c.json {
        let mut pairs = norm_pairs(&peak);
        pairs.retain(|(k, _)| k != "db");
        pairs.extend([
            (
                "params".to_string(),
                Json::Object(
                    w.params
                        .iter()
                        .map(|(n, v)| (n.clone(), Json::Number(*v)))
                        .collect(),
                ),
            ),
            ("nominal_gain".to_string(), Json::Number(w.nominal_gain)),
            ("samples".to_string(), Json::Int(w.samples as i64)),
            ("refused".to_string(), Json::Int(w.refused as i64)),
            (
                "spread".to_string(),
                Json::object([
                    ("min", Json::Number(w.spread.min)),
                    ("median", Json::Number(w.spread.median)),
                    ("max", Json::Number(w.spread.max)),
                ]),
            ),
            ("evaluations".to_string(), Json::Int(w.evaluations as i64)),
        ]);
        return Ok(Json::Object(pairs).render());
    }
    let mut out = format!(
        "worst-case peak gain: {} (a lower bound: the model evaluated there)\n",
        norm_text(&peak)
    );
    out.push_str("at\n");
    for (n, v) in &w.params {
        out.push_str(&format!("  {n:<16} {v:>14.6e}\n"));
    }
    out.push_str(&format!(
        "nominal gain {:.6e}; {} samples ({} refused), gains from {:.6e} (median {:.6e}) to {:.6e}; {} evaluations",
        w.nominal_gain, w.samples, w.refused, w.spread.min, w.spread.median, w.spread.max, w.evaluations
    ));
    Ok(out)
}
