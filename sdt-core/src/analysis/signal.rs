//! Input signals and parameter schedules of a time simulation, and the
//! parsing of their text form (CLI.md, "Input signals of `simulate`"):
//! `step(T0, AMP)`, `pulse(T0, WIDTH, AMP)`, `sine(AMP, W[, PHASE])`,
//! `chirp(AMP, W0, W1, T)`, `csv(FILE, COLUMN)`, and schedules
//! `PARAM=EXPR`, an expression of the time `t` (s) in the value syntax of
//! MODEL_FORMAT.md.
//!
//! Every signal is right-continuous and reports the times of its jumps, so
//! that a zero-order hold can split its steps there.

use std::path::Path;

use crate::error::{Error, Result};
use crate::spec::expr::{self, Expr, Op};

/// A scalar input signal of time (s); amplitudes in the units of the input
/// channel it drives.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    /// `amp` for `t >= t0`, 0 before.
    Step {
        /// Switch-on time, s.
        t0: f64,
        /// Amplitude.
        amp: f64,
    },
    /// `amp` on `[t0, t0 + width)`, 0 elsewhere.
    Pulse {
        /// Start, s.
        t0: f64,
        /// Duration, s (positive).
        width: f64,
        /// Amplitude.
        amp: f64,
    },
    /// `amp sin(w t + phase)`.
    Sine {
        /// Amplitude.
        amp: f64,
        /// Frequency, rad/s.
        w: f64,
        /// Phase, rad.
        phase: f64,
    },
    /// `amp sin(w0 t + (w1 - w0) t^2 / (2 T))` on `[0, T]` (instantaneous
    /// frequency linear from `w0` to `w1`), 0 after.
    Chirp {
        /// Amplitude.
        amp: f64,
        /// Start frequency, rad/s.
        w0: f64,
        /// End frequency, rad/s.
        w1: f64,
        /// Duration, s (positive).
        duration: f64,
    },
    /// A table: linear interpolation between the samples, the first value
    /// before the first time and the last after the last.
    Table {
        /// Sample times, s, strictly increasing.
        times: Vec<f64>,
        /// Sample values.
        values: Vec<f64>,
    },
}

impl Signal {
    /// The value at time `t` (s); right-continuous at the jumps.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Step { t0, amp } => {
                if t >= *t0 {
                    *amp
                } else {
                    0.0
                }
            }
            Signal::Pulse { t0, width, amp } => {
                if t >= *t0 && t < t0 + width {
                    *amp
                } else {
                    0.0
                }
            }
            Signal::Sine { amp, w, phase } => amp * (w * t + phase).sin(),
            Signal::Chirp {
                amp,
                w0,
                w1,
                duration,
            } => {
                if (0.0..=*duration).contains(&t) {
                    amp * (w0 * t + (w1 - w0) * t * t / (2.0 * duration)).sin()
                } else {
                    0.0
                }
            }
            Signal::Table { times, values } => interpolate(times, values, t),
        }
    }

    /// The times (s) where the signal jumps, ascending: the edges of steps
    /// and pulses, the end of a chirp.
    pub fn discontinuities(&self) -> Vec<f64> {
        match self {
            Signal::Step { t0, amp } if *amp != 0.0 => vec![*t0],
            Signal::Pulse { t0, width, amp } if *amp != 0.0 => vec![*t0, t0 + width],
            Signal::Chirp {
                amp: _, duration, ..
            } => vec![*duration],
            _ => Vec::new(),
        }
    }

    /// Parses the text form (CLI.md): `step(T0, AMP)`, `pulse(T0, WIDTH,
    /// AMP)`, `sine(AMP, W)`, `sine(AMP, W, PHASE)`, `chirp(AMP, W0, W1,
    /// T)`, `csv(FILE, COLUMN)`. Numbers may be constant expressions
    /// (`pi / 2`). A CSV file is read relative to `dir`; COLUMN is a header
    /// name or a 1-based index, the first column is time. Errors
    /// ([`Error::Argument`]) name the text and the reason.
    pub fn parse(text: &str, dir: &Path) -> Result<Signal> {
        let bad = |reason: String| Error::Argument {
            context: format!("signal `{text}`"),
            reason,
        };
        let trimmed = text.trim();
        let open = trimmed
            .find('(')
            .ok_or_else(|| bad("expected KIND(ARGS): step, pulse, sine, chirp or csv".into()))?;
        if !trimmed.ends_with(')') {
            return Err(bad("missing `)` at the end".into()));
        }
        let kind = trimmed[..open].trim();
        let args = split_args(&trimmed[open + 1..trimmed.len() - 1]);
        if kind == "csv" {
            let [file, column] = args.as_slice() else {
                return Err(bad(format!(
                    "csv takes 2 arguments (FILE, COLUMN), got {}",
                    args.len()
                )));
            };
            let file = file.trim_matches(|c| c == '"' || c == '\'');
            return read_table(&dir.join(file), column.trim()).map_err(bad);
        }
        let numbers: Vec<f64> = args
            .iter()
            .enumerate()
            .map(|(k, a)| constant(a).map_err(|e| bad(format!("argument {}: {e}", k + 1))))
            .collect::<Result<_>>()?;
        let arity = |names: &str, n: &[usize]| {
            if n.contains(&numbers.len()) {
                Ok(())
            } else {
                Err(bad(format!(
                    "{kind} takes {names}, got {} argument{}",
                    numbers.len(),
                    if numbers.len() == 1 { "" } else { "s" }
                )))
            }
        };
        let signal = match kind {
            "step" => {
                arity("2 arguments (T0, AMP)", &[2])?;
                Signal::Step {
                    t0: numbers[0],
                    amp: numbers[1],
                }
            }
            "pulse" => {
                arity("3 arguments (T0, WIDTH, AMP)", &[3])?;
                if numbers[1] <= 0.0 {
                    return Err(bad(format!("WIDTH = {} must be positive", numbers[1])));
                }
                Signal::Pulse {
                    t0: numbers[0],
                    width: numbers[1],
                    amp: numbers[2],
                }
            }
            "sine" => {
                arity("2 or 3 arguments (AMP, W[, PHASE])", &[2, 3])?;
                Signal::Sine {
                    amp: numbers[0],
                    w: numbers[1],
                    phase: numbers.get(2).copied().unwrap_or(0.0),
                }
            }
            "chirp" => {
                arity("4 arguments (AMP, W0, W1, T)", &[4])?;
                if numbers[3] <= 0.0 {
                    return Err(bad(format!("T = {} must be positive", numbers[3])));
                }
                Signal::Chirp {
                    amp: numbers[0],
                    w0: numbers[1],
                    w1: numbers[2],
                    duration: numbers[3],
                }
            }
            other => {
                return Err(bad(format!(
                    "unknown signal `{other}` (step, pulse, sine, chirp, csv){}",
                    crate::names::did_you_mean(other, ["step", "pulse", "sine", "chirp", "csv"])
                )))
            }
        };
        Ok(signal)
    }
}

/// Arguments separated by the commas outside parentheses.
fn split_args(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let (mut depth, mut current) = (0i32, String::new());
    for c in text.chars() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut current).trim().to_string());
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    if !current.trim().is_empty() || !out.is_empty() {
        out.push(current.trim().to_string());
    }
    out
}

/// Linear interpolation in a table with strictly increasing `times`,
/// constant beyond its ends.
fn interpolate(times: &[f64], values: &[f64], t: f64) -> f64 {
    let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
        return 0.0;
    };
    if t <= first {
        return values[0];
    }
    if t >= last {
        return values[values.len() - 1];
    }
    // times[k] <= t < times[k + 1]
    let k = times.partition_point(|&x| x <= t) - 1;
    let s = (t - times[k]) / (times[k + 1] - times[k]);
    values[k] + s * (values[k + 1] - values[k])
}

/// A table signal from column `column` (header name or 1-based index) of a
/// CSV file whose first column is time (s). A first line that does not
/// parse as numbers is the header.
fn read_table(path: &Path, column: &str) -> std::result::Result<Signal, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .peekable();
    let cells = |l: &str| -> Vec<String> { l.split(',').map(|c| c.trim().to_string()).collect() };
    let header: Option<Vec<String>> = match lines.peek() {
        Some((_, l)) if cells(l).iter().any(|c| c.parse::<f64>().is_err()) => {
            let h = cells(l);
            lines.next();
            Some(h)
        }
        _ => None,
    };
    let index = match column.parse::<usize>() {
        Ok(k) if k >= 1 => k - 1,
        Ok(_) => return Err(format!("{}: column indices start at 1", path.display())),
        Err(_) => {
            let h = header.as_ref().ok_or_else(|| {
                format!(
                    "{}: no header line, so column `{column}` must be a 1-based index",
                    path.display()
                )
            })?;
            h.iter().position(|c| c == column).ok_or_else(|| {
                format!(
                    "{}: no column `{column}` (columns: {}){}",
                    path.display(),
                    h.join(", "),
                    crate::names::did_you_mean(column, h.iter().map(String::as_str))
                )
            })?
        }
    };
    if index == 0 {
        return Err(format!(
            "{}: column 1 is time; the signal is another column",
            path.display()
        ));
    }
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (n, line) in lines {
        let row = cells(line);
        let number = |k: usize| -> std::result::Result<f64, String> {
            let cell = row.get(k).ok_or_else(|| {
                format!(
                    "{}:{}: {} columns, column {} asked for",
                    path.display(),
                    n + 1,
                    row.len(),
                    k + 1
                )
            })?;
            match cell.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(format!(
                    "{}:{}: `{cell}` is not a finite number",
                    path.display(),
                    n + 1
                )),
            }
        };
        let (t, v) = (number(0)?, number(index)?);
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(format!(
                    "{}:{}: time {t} does not increase (previous {prev})",
                    path.display(),
                    n + 1
                ));
            }
        }
        times.push(t);
        values.push(v);
    }
    if times.is_empty() {
        return Err(format!("{}: no data rows", path.display()));
    }
    Ok(Signal::Table { times, values })
}

/// `NAME=SIGNAL` as the channel name and the parsed signal (`dir` for a
/// CSV file); errors name the argument.
pub fn parse_input(arg: &str, dir: &Path) -> Result<(String, Signal)> {
    let (name, text) = arg.split_once('=').ok_or_else(|| Error::Argument {
        context: format!("input `{arg}`"),
        reason: "expected NAME=SIGNAL, e.g. Cm1=step(0, 1)".into(),
    })?;
    Ok((name.trim().to_string(), Signal::parse(text, dir)?))
}

/// A parameter scheduled as an expression of time: `theta = 0.2 + 0.01 * t`.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// Parameter name.
    pub name: String,
    /// The expression as given.
    pub text: String,
    expr: Expr,
}

impl Schedule {
    /// Parses `PARAM=EXPR`: EXPR in the value syntax of MODEL_FORMAT.md
    /// (`+ - * / ^`, `pi`, `sqrt`, `sin`, `cos`, `tan`) with the variable
    /// `t` (s). Errors name the argument.
    pub fn parse(arg: &str) -> Result<Schedule> {
        let bad = |reason: String| Error::Argument {
            context: format!("schedule `{arg}`"),
            reason,
        };
        let (name, text) = arg
            .split_once('=')
            .ok_or_else(|| bad("expected PARAM=EXPR, e.g. theta=0.2+0.01*t".into()))?;
        let expr = expr::parse(text).map_err(|e| bad(e.to_string()))?;
        if let Some(other) = expr.names().into_iter().find(|n| *n != "t") {
            return Err(bad(format!(
                "`{other}` is not known: the expression may use the time `t` and `pi` only"
            )));
        }
        let s = Schedule {
            name: name.trim().to_string(),
            text: text.trim().to_string(),
            expr,
        };
        // A syntax that parses can still divide by zero at every t.
        Ok(s)
    }

    /// The value at time `t` (s), physical units; an error if it is not finite.
    pub fn value(&self, t: f64) -> Result<f64> {
        let x = eval(&self.expr, t);
        if x.is_finite() {
            Ok(x)
        } else {
            Err(Error::Argument {
                context: format!("schedule `{}={}`", self.name, self.text),
                reason: format!("the value at t = {t} s is not finite ({x})"),
            })
        }
    }
}

/// The value of an expression whose only name is `t` (`pi` aside).
fn eval(e: &Expr, t: f64) -> f64 {
    match e {
        Expr::Number(x) => *x,
        Expr::Name(n) if n == "pi" => std::f64::consts::PI,
        Expr::Name(n) if n == "t" => t,
        // Refused by `Schedule::parse` and `constant`.
        Expr::Name(_) => f64::NAN,
        Expr::Neg(a) => -eval(a, t),
        Expr::Binary(op, a, b) => {
            let (a, b) = (eval(a, t), eval(b, t));
            match op {
                Op::Add => a + b,
                Op::Sub => a - b,
                Op::Mul => a * b,
                Op::Div => a / b,
            }
        }
        Expr::Pow(a, k) => eval(a, t).powi(*k),
        Expr::Call(f, a) => f.apply(eval(a, t)),
    }
}

/// A number or constant expression (`pi / 4`), finite.
fn constant(text: &str) -> std::result::Result<f64, String> {
    let e = expr::parse(text).map_err(|e| e.to_string())?;
    if let Some(n) = e.names().first() {
        return Err(format!("`{n}` is not a number"));
    }
    let x = eval(&e, 0.0);
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("`{text}` is not finite"))
    }
}

/// `x` wrapped into `(-pi, pi]` (an angle schedule).
pub(crate) fn wrap_angle(x: f64) -> f64 {
    use std::f64::consts::PI;
    x - 2.0 * PI * ((x - PI) / (2.0 * PI)).ceil()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Signal {
        Signal::parse(text, Path::new(".")).unwrap()
    }

    #[test]
    fn signals_take_their_values_and_report_their_jumps() {
        let s = parse("step(0.5, 2)");
        assert_eq!((s.value(0.4999), s.value(0.5)), (0.0, 2.0));
        assert_eq!(s.discontinuities(), vec![0.5]);
        let p = parse("pulse(1, 0.25, -3)");
        assert_eq!(
            (p.value(0.99), p.value(1.0), p.value(1.2499), p.value(1.25)),
            (0.0, -3.0, -3.0, 0.0)
        );
        assert_eq!(p.discontinuities(), vec![1.0, 1.25]);
        let s = parse("sine(2, 3, pi / 2)");
        assert!((s.value(0.7) - 2.0 * (2.1f64 + std::f64::consts::FRAC_PI_2).sin()).abs() < 1e-15);
        assert!(s.discontinuities().is_empty());
        // Instantaneous frequency w0 + (w1 - w0) t / T: the phase's derivative.
        let c = parse("chirp(1, 1, 11, 10)");
        let phase = |t: f64| t + 10.0 * t * t / 20.0;
        assert!((c.value(3.0) - phase(3.0).sin()).abs() < 1e-15);
        assert_eq!((c.value(10.0001), c.discontinuities()), (0.0, vec![10.0]));
    }

    #[test]
    fn csv_tables_interpolate_by_name_or_index() {
        let dir = std::env::temp_dir().join(format!("sdt_signal_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("u.csv"), "time,a,b\n0,0,1\n1,2,1\n3,2,-1\n").unwrap();
        let s = Signal::parse("csv(u.csv, b)", &dir).unwrap();
        assert_eq!(
            (s.value(-1.0), s.value(2.0), s.value(9.0)),
            (1.0, 0.0, -1.0)
        );
        let a = Signal::parse("csv(u.csv, 2)", &dir).unwrap();
        assert_eq!(a.value(0.25), 0.5);
        let e = Signal::parse("csv(u.csv, bb)", &dir)
            .unwrap_err()
            .to_string();
        assert!(e.contains("did you mean `b`"), "{e}");
        std::fs::write(dir.join("v.csv"), "0,1\n0,2\n").unwrap();
        let e = Signal::parse("csv(v.csv, 2)", &dir)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("v.csv:2") && e.contains("does not increase"),
            "{e}"
        );
    }

    #[test]
    fn bad_signals_and_schedules_say_why() {
        for (text, want) in [
            ("step(1)", "step takes 2 arguments"),
            ("stpe(1, 2)", "did you mean `step`"),
            ("pulse(0, -1, 2)", "WIDTH = -1 must be positive"),
            ("sine(1, x)", "argument 2: `x` is not a number"),
            ("step 1", "expected KIND(ARGS)"),
        ] {
            let e = Signal::parse(text, Path::new(".")).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains(text), "{text}: {e}");
        }
        let e = Schedule::parse("theta=0.2+w*t").unwrap_err().to_string();
        assert!(e.contains("`w` is not known"), "{e}");
        let s = Schedule::parse("theta = 0.2 + 0.01 * t + sin(2 * t) / 10").unwrap();
        assert_eq!(s.name, "theta");
        assert!((s.value(3.0).unwrap() - (0.23 + 6f64.sin() / 10.0)).abs() < 1e-15);
        assert!(Schedule::parse("theta=1/t").unwrap().value(0.0).is_err());
    }

    #[test]
    fn angles_wrap_into_the_half_open_interval() {
        use std::f64::consts::PI;
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI + 0.5) - (-PI + 0.5)).abs() < 1e-14);
        assert!((wrap_angle(0.3) - 0.3).abs() == 0.0);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-15);
    }
}
