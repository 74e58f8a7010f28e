//! The one error type of sdt-core: every failure names the place and the reason.

use thiserror::Error;

/// Result alias used throughout sdt-core.
pub type Result<T> = std::result::Result<T, Error>;

/// What went wrong, and where.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// Matrix or channel-list sizes do not agree.
    #[error("dimension mismatch in {context}: {detail}")]
    Dimension { context: String, detail: String },

    /// A matrix entry is NaN or infinite.
    #[error("{matrix}[{row}][{col}] is not finite ({value}) in {context}")]
    NonFinite {
        context: String,
        matrix: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },

    /// A channel name that the system does not have.
    #[error("unknown {side} channel `{name}` (available: {available}){hint}")]
    UnknownChannel {
        side: &'static str,
        name: String,
        available: String,
        /// `"; did you mean `x`?"` when a channel name is close, else empty.
        hint: String,
    },

    /// A channel name that several channels carry.
    #[error("{side} channel name `{name}` is ambiguous: it names channels {indices:?}")]
    AmbiguousChannel {
        side: &'static str,
        name: String,
        indices: Vec<usize>,
    },

    /// A channel index past the end.
    #[error("{side} channel index {index} is out of range (the system has {count})")]
    ChannelIndex {
        side: &'static str,
        index: usize,
        count: usize,
    },

    /// An operation that needs channels or states got none.
    #[error("empty system in {context}: {detail}")]
    Empty { context: String, detail: String },

    /// A matrix that must be inverted is singular or ill-conditioned.
    #[error("{context}: the block on channels [{}] is singular or ill-conditioned (condition number {cond:e})", channels.join(", "))]
    Singular {
        context: String,
        channels: Vec<String>,
        cond: f64,
    },

    /// The frequency response is asked at a frequency that is a pole.
    #[error("frequency response at w = {w:e} rad/s: jw is (numerically) a pole of the system")]
    PoleAtFrequency { w: f64 },

    /// An LFT interconnection `I - M11 Delta` is singular at the nominal (or at the requested point).
    #[error("ill-posed LFT {context}: I - M11 Delta is singular (condition number {cond:e}); parameters involved: {}", params.join(", "))]
    IllPosed {
        context: String,
        params: Vec<String>,
        cond: f64,
    },

    /// A parameter definition that is not admissible.
    #[error("parameter `{name}`: {reason}")]
    Parameter { name: String, reason: String },

    /// A parameter value outside its declared range.
    #[error("parameter `{name}` = {value} is outside its range [{lo}, {hi}]")]
    OutOfRange {
        name: String,
        value: f64,
        lo: f64,
        hi: f64,
    },

    /// Block data that is not physically admissible, or a block that cannot be built.
    #[error("block `{block}`: {reason}")]
    Block { block: String, reason: String },

    /// A model description that is malformed or inadmissible: the file, the
    /// key path (e.g. `joints.sadm2.axis`) and the reason.
    #[error("{}", spec_message(.file, .key, .reason))]
    Spec {
        file: String,
        key: String,
        reason: String,
    },

    /// An argument of a computation that is out of its domain (a frequency
    /// that is not finite or negative, ...): bad input, not a numerical failure.
    #[error("{context}: {reason}")]
    Argument { context: String, reason: String },

    /// A numerical algorithm failed (no convergence, unstable system where a stable one is needed, ...).
    #[error("{context}: {reason}")]
    Numerical { context: String, reason: String },

    /// A NASTRAN file (`.bdf` or `.f06`) that cannot be read: the file, the
    /// 1-based line (0 when the fault is not on one line) and the reason;
    /// displayed `file:line: reason`, or `file: reason` for line 0.
    #[error("{}", nastran_message(.file, *.line, .reason))]
    Nastran {
        file: String,
        line: usize,
        reason: String,
    },

    /// Several errors found at once (validation collects every error it
    /// finds); displayed one per line. Never empty, never nested.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Many(Vec<Error>),
}

/// `file: key: reason` on one line; a key path holds the user's names,
/// which may be long or hold control characters: it is shown with
/// [`crate::names::echo`].
fn nastran_message(file: &str, line: usize, reason: &str) -> String {
    if line == 0 {
        format!("{file}: {reason}")
    } else {
        format!("{file}:{line}: {reason}")
    }
}

fn spec_message(file: &str, key: &str, reason: &str) -> String {
    if key.is_empty() {
        format!("{file}: {reason}")
    } else {
        format!(
            "{file}: {}: {reason}",
            crate::names::echo(key, KEY_ECHO_LEN)
        )
    }
}

/// Key paths are shown up to this many characters.
const KEY_ECHO_LEN: usize = 200;

impl Error {
    /// One error from a list of them: the error itself when there is one,
    /// [`Error::Many`] (flattened) when there are several, `None` when the
    /// list is empty.
    pub fn collect(errors: Vec<Error>) -> Option<Error> {
        let mut flat = Vec::with_capacity(errors.len());
        for e in errors {
            match e {
                Error::Many(inner) => flat.extend(inner),
                e => flat.push(e),
            }
        }
        match flat.len() {
            0 => None,
            1 => flat.pop(),
            _ => Some(Error::Many(flat)),
        }
    }

    /// The errors this one stands for: itself, or each of [`Error::Many`].
    pub fn each(&self) -> Vec<&Error> {
        match self {
            Error::Many(inner) => inner.iter().collect(),
            e => vec![e],
        }
    }

    pub(crate) fn dimension(context: impl Into<String>, detail: impl Into<String>) -> Self {
        Error::Dimension {
            context: context.into(),
            detail: detail.into(),
        }
    }

    pub(crate) fn numerical(context: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Numerical {
            context: context.into(),
            reason: reason.into(),
        }
    }
}
