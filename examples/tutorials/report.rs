//! What a tutorial prints: text lines and checked quantities, each compared
//! with its reference (the guide's printed digits, or the exact value where
//! the guide used an approximation or printed nothing). The examples print
//! the report; `tests/tutorials.rs` asserts every check of every report.

use std::fmt;

/// Where a reference value comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The guide's printed value, as printed (compared within half a unit
    /// of the last printed digit, the tolerance of the check).
    Guide(&'static str),
    /// An exact value computed independently (a closed form, a rigid
    /// composite, a count), with how it was obtained.
    Exact(&'static str),
}

/// One quantity sdt computed, against its reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What is compared, with its unit.
    pub quantity: String,
    /// sdt's value.
    pub value: f64,
    /// The reference value.
    pub reference: f64,
    /// Largest accepted `|value - reference|` (absolute, in the unit of the
    /// quantity).
    pub tolerance: f64,
    /// Where the reference comes from.
    pub source: Source,
}

impl Check {
    /// Whether the value is within the tolerance of the reference (a NaN
    /// never is).
    pub fn passes(&self) -> bool {
        (self.value - self.reference).abs() <= self.tolerance
    }
}

/// A line of a report.
#[derive(Debug, Clone, PartialEq)]
pub enum Line {
    /// Free text: a heading, a statement of the data used, a table.
    Text(String),
    /// A checked quantity.
    Check(Check),
}

/// A tutorial's output.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// The tutorial's number and title.
    pub title: String,
    /// What it prints, in order.
    pub lines: Vec<Line>,
}

impl Report {
    /// An empty report titled `title`.
    pub fn new(title: &str) -> Report {
        Report {
            title: title.to_string(),
            lines: Vec::new(),
        }
    }

    /// Adds a line of text.
    pub fn text(&mut self, text: impl Into<String>) {
        self.lines.push(Line::Text(text.into()));
    }

    /// Adds a check against the guide's printed value `printed` (its text,
    /// e.g. "0.577"); the tolerance is half a unit of its last digit.
    pub fn guide(&mut self, quantity: impl Into<String>, value: f64, printed: &'static str) {
        let (reference, tolerance) = printed_value(printed);
        self.lines.push(Line::Check(Check {
            quantity: quantity.into(),
            value,
            reference,
            tolerance,
            source: Source::Guide(printed),
        }));
    }

    /// Adds a check against an exact value, within `tolerance` (absolute).
    pub fn exact(
        &mut self,
        quantity: impl Into<String>,
        value: f64,
        reference: f64,
        tolerance: f64,
        how: &'static str,
    ) {
        self.lines.push(Line::Check(Check {
            quantity: quantity.into(),
            value,
            reference,
            tolerance,
            source: Source::Exact(how),
        }));
    }

    /// Adds an exact check of a count (states, occurrences, removed poles).
    pub fn count(
        &mut self,
        quantity: impl Into<String>,
        value: usize,
        reference: usize,
        how: &'static str,
    ) {
        self.exact(quantity, value as f64, reference as f64, 0.0, how);
    }

    /// The checks of the report.
    pub fn checks(&self) -> impl Iterator<Item = &Check> {
        self.lines.iter().filter_map(|l| match l {
            Line::Check(c) => Some(c),
            Line::Text(_) => None,
        })
    }

    /// The checks that fail.
    pub fn failures(&self) -> Vec<&Check> {
        self.checks().filter(|c| !c.passes()).collect()
    }
}

/// The value of a printed number and half a unit of its last digit:
/// "4.3896" gives (4.3896, 5e-5), "1.2e-3" gives (1.2e-3, 5e-5), "1086.0"
/// gives (1086, 0.05), "32" gives (32, 0.5).
pub fn printed_value(printed: &str) -> (f64, f64) {
    let text = printed.trim().replace('\u{2212}', "-");
    let (mantissa, exponent) = match text.find(['e', 'E']) {
        Some(k) => (&text[..k], text[k + 1..].parse::<i32>().unwrap_or(0)),
        None => (&text[..], 0),
    };
    let decimals = mantissa.find('.').map_or(0, |k| mantissa.len() - k - 1) as i32;
    let value = text.parse::<f64>().unwrap_or(f64::NAN);
    (value, 0.5 * 10f64.powi(exponent - decimals))
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}", self.title)?;
        writeln!(f, "{}", "=".repeat(self.title.chars().count()))?;
        for line in &self.lines {
            match line {
                Line::Text(t) => writeln!(f, "{t}")?,
                Line::Check(c) => {
                    let (label, reference) = match &c.source {
                        Source::Guide(printed) => ("guide", printed.to_string()),
                        Source::Exact(how) => ("exact", format!("{:.9} ({how})", c.reference)),
                    };
                    writeln!(
                        f,
                        "  {:<52} sdt {:>16.9}   {label} {reference}   {}",
                        c.quantity,
                        c.value,
                        if c.passes() {
                            "ok".to_string()
                        } else {
                            format!(
                                "DIFFERS by {:.3e} (tolerance {:.1e})",
                                c.value - c.reference,
                                c.tolerance
                            )
                        }
                    )?;
                }
            }
        }
        let failed = self.failures().len();
        let total = self.checks().count();
        writeln!(f, "{} of {} checks agree", total - failed, total)
    }
}

/// The body of an example's `main`: prints the report, exit status 1 if a
/// check fails or the tutorial returns an error.
pub fn main_with(run: fn() -> sdt::Result<Report>) {
    match run() {
        Ok(report) => {
            print!("{report}");
            if !report.failures().is_empty() {
                std::process::exit(1);
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
