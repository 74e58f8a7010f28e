//! The one error type of sdt-core: every failure names the place and the reason.
//!
//! [`Error`] has one variant per thing that can go wrong; [`Error::kind`]
//! groups them into what the caller must do about it ([`ErrorKind`]): fix
//! the input (a model file's key path, a parameter, a channel name, an
//! argument, a NASTRAN line, dimensions), or accept that a well-formed
//! input has no answer (a singular loop with its condition number, an
//! ill-posed LFT, a pole at the frequency asked, an iteration that did not
//! converge), or that the code generator cannot print the model. The
//! command-line tool's exit status follows the kind.

use std::sync::Arc;

use thiserror::Error;

/// Result alias used throughout sdt-core.
pub type Result<T> = std::result::Result<T, Error>;

/// What the caller must do about an [`Error`]: the kind of each variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Bad input: a model file, a parameter value, a channel name, an
    /// argument, a NASTRAN file or matrix sizes the user must fix.
    Input,
    /// A numerical failure at a well-formed input: the quantity asked for
    /// does not exist there (a singular loop, a pole at the frequency) or
    /// an algorithm did not reach it.
    Numerical,
    /// The code generator cannot print this model.
    Codegen,
}

/// The underlying error of an [`Error`] (an I/O error, a parser's error):
/// shared, so that [`Error`] stays `Clone`. Two causes are equal when their
/// messages are.
#[derive(Clone)]
pub struct Cause(Arc<dyn std::error::Error + Send + Sync + 'static>);

impl Cause {
    /// Wraps an error.
    pub fn new(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        Cause(Arc::new(e))
    }

    /// The wrapped error.
    pub fn get(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        &*self.0
    }
}

impl std::fmt::Debug for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(&*self.0, f)
    }
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(&*self.0, f)
    }
}

impl std::error::Error for Cause {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

impl PartialEq for Cause {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0) || self.0.to_string() == other.0.to_string()
    }
}

/// What went wrong, and where. Match on [`Error::kind`] for what to do
/// about it; the variants say what happened. New variants may be added.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    // ----- Bad input ([`ErrorKind::Input`]) -----
    /// Matrix or channel-list sizes do not agree.
    #[error("dimension mismatch in {context}: {detail}")]
    Dimension {
        /// The operation that got the sizes.
        context: String,
        /// Which sizes, and what they should be.
        detail: String,
    },

    /// An operation that needs channels or states got none.
    #[error("empty system in {context}: {detail}")]
    Empty {
        /// The operation.
        context: String,
        /// What is missing.
        detail: String,
    },

    /// A channel name that the system does not have.
    #[error("unknown {side} channel `{name}` (available: {available}){hint}")]
    UnknownChannel {
        /// `"input"` or `"output"`.
        side: &'static str,
        /// The name asked for.
        name: String,
        /// The channel names the system has, comma-separated.
        available: String,
        /// `"; did you mean `x`?"` when a channel name is close, else empty.
        hint: String,
    },

    /// A channel name that several channels carry.
    #[error("{side} channel name `{name}` is ambiguous: it names channels {indices:?}")]
    AmbiguousChannel {
        /// `"input"` or `"output"`.
        side: &'static str,
        /// The name asked for.
        name: String,
        /// The 0-based indices of the channels that carry it.
        indices: Vec<usize>,
    },

    /// A channel index past the end.
    #[error("{side} channel index {index} is out of range (the system has {count})")]
    ChannelIndex {
        /// `"input"` or `"output"`.
        side: &'static str,
        /// The 0-based index asked for.
        index: usize,
        /// How many channels of that side the system has.
        count: usize,
    },

    /// A parameter definition that is not admissible.
    #[error("parameter `{name}`: {reason}")]
    Parameter {
        /// The parameter.
        name: String,
        /// What is wrong with its definition.
        reason: String,
    },

    /// A parameter value outside its declared range.
    #[error("parameter `{name}` = {value} is outside its range [{lo}, {hi}]")]
    OutOfRange {
        /// The parameter.
        name: String,
        /// The value asked for, in the parameter's unit.
        value: f64,
        /// The lower end of the range.
        lo: f64,
        /// The upper end of the range.
        hi: f64,
    },

    /// Block data that is not physically admissible, or a block that cannot be built.
    #[error("block `{block}`: {reason}")]
    Block {
        /// The block's name.
        block: String,
        /// What is wrong with its data.
        reason: String,
    },

    /// A model description that is malformed or inadmissible: the file, the
    /// key path and the reason; displayed `file: key: reason` (`file:
    /// reason` at the root).
    #[error("{}", spec_message(.file, .key, .reason))]
    Spec {
        /// The model file (or `sdt_model!` for an inline model).
        file: String,
        /// The key path of the entry, as shown (`joints.sadm2.axis`,
        /// `bodies.hub`, `inputs[1].name`); empty for the whole file.
        key: String,
        /// The entry of the table at `key` that the error is about, when
        /// the message names it rather than the key does (`bodies.hub` with
        /// field `mass`): [`Error::key_path`] joins the two.
        field: Option<Box<str>>,
        /// A name written in the value at the key path that the error is
        /// about (the unknown parameter `thetta` in `angle = thetta`).
        name: Option<Box<str>>,
        /// What is wrong.
        reason: String,
        /// The underlying error (the I/O error of reading the file, the
        /// parser's error), when there is one.
        source: Option<Cause>,
    },

    /// An argument of a computation that is out of its domain (a frequency
    /// that is not finite or negative, ...): bad input, not a numerical failure.
    #[error("{context}: {reason}")]
    Argument {
        /// The computation.
        context: String,
        /// What is wrong with the argument.
        reason: String,
    },

    /// A NASTRAN file (`.bdf` or `.f06`) that cannot be read: the file, the
    /// 1-based line (0 when the fault is not on one line) and the reason;
    /// displayed `file:line: reason`, or `file: reason` for line 0.
    #[error("{}", nastran_message(.file, *.line, .reason))]
    Nastran {
        /// The file.
        file: String,
        /// The 1-based line, 0 when the fault is not on one line.
        line: usize,
        /// What is wrong.
        reason: String,
        /// The underlying error (the I/O error of reading the file), when
        /// there is one.
        source: Option<Cause>,
    },

    // ----- Numerical failure ([`ErrorKind::Numerical`]) -----
    /// A matrix entry is NaN or infinite.
    #[error("{matrix}[{row}][{col}] is not finite ({value}) in {context}")]
    NonFinite {
        /// The operation.
        context: String,
        /// The matrix (`"A"`, `"B"`, ...).
        matrix: &'static str,
        /// The 0-based row of the entry.
        row: usize,
        /// The 0-based column of the entry.
        col: usize,
        /// The entry.
        value: f64,
    },

    /// A matrix that must be inverted is singular or ill-conditioned.
    #[error("{context}: the block on channels [{}] is singular or ill-conditioned (condition number {cond:e})", channels.join(", "))]
    Singular {
        /// The operation (the loop closed, the channels inverted).
        context: String,
        /// The channels of the block.
        channels: Vec<String>,
        /// Its condition number (infinite when exactly singular).
        cond: f64,
    },

    /// The frequency response is asked at a frequency that is a pole.
    #[error("frequency response at w = {w:e} rad/s: jw is (numerically) a pole of the system")]
    PoleAtFrequency {
        /// The frequency (rad/s).
        w: f64,
    },

    /// An LFT interconnection `I - M11 Delta` is singular at the nominal (or at the requested point).
    #[error("ill-posed LFT {context}: I - M11 Delta is singular (condition number {cond:e}); parameters involved: {}", params.join(", "))]
    IllPosed {
        /// Where (at the nominal, or at the point asked).
        context: String,
        /// The parameters whose channels make it singular.
        params: Vec<String>,
        /// The condition number of `I - M11 Delta`.
        cond: f64,
    },

    /// An iteration that stopped at its bound before it converged.
    #[error("{context}: the {algorithm} did not converge {detail}")]
    NoConvergence {
        /// The computation.
        context: String,
        /// The iteration (`"Schur iteration"`, `"sign-function iteration"`).
        algorithm: String,
        /// On what, or in how many steps (`"in 100 steps"`).
        detail: String,
    },

    /// A numerical algorithm failed otherwise (unstable system where a
    /// stable one is needed, eigenvalues that cannot be computed, ...).
    #[error("{context}: {reason}")]
    Numerical {
        /// The computation.
        context: String,
        /// What failed.
        reason: String,
    },

    // ----- Code generation ([`ErrorKind::Codegen`]) -----
    /// The code generator cannot print the model (a name that is no
    /// identifier of the target languages, data that is not finite, a
    /// structure it does not support).
    #[error("code generation: {reason}")]
    Codegen {
        /// Why.
        reason: String,
    },

    // ----- Several -----
    /// Several errors found at once (validation collects every error it
    /// finds); displayed one per line. Never empty, never nested. Its kind
    /// is the first of input, numerical, codegen that one of them has.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Many(Vec<Error>),
}

/// `file:line: reason`, or `file: reason` for line 0.
fn nastran_message(file: &str, line: usize, reason: &str) -> String {
    if line == 0 {
        format!("{file}: {reason}")
    } else {
        format!("{file}:{line}: {reason}")
    }
}

/// `file: key: reason` on one line; a key path holds the user's names,
/// which may be long or hold control characters: it is shown with
/// [`crate::names::echo`].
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
    /// What the caller must do about this error. For [`Error::Many`]: input
    /// when one of them is bad input (the user must fix that first), else
    /// numerical when one is, else code generation.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Dimension { .. }
            | Error::Empty { .. }
            | Error::UnknownChannel { .. }
            | Error::AmbiguousChannel { .. }
            | Error::ChannelIndex { .. }
            | Error::Parameter { .. }
            | Error::OutOfRange { .. }
            | Error::Block { .. }
            | Error::Spec { .. }
            | Error::Argument { .. }
            | Error::Nastran { .. } => ErrorKind::Input,
            Error::NonFinite { .. }
            | Error::Singular { .. }
            | Error::PoleAtFrequency { .. }
            | Error::IllPosed { .. }
            | Error::NoConvergence { .. }
            | Error::Numerical { .. } => ErrorKind::Numerical,
            Error::Codegen { .. } => ErrorKind::Codegen,
            Error::Many(all) => {
                let kinds: Vec<ErrorKind> = all.iter().map(Error::kind).collect();
                [ErrorKind::Input, ErrorKind::Numerical, ErrorKind::Codegen]
                    .into_iter()
                    .find(|k| kinds.contains(k))
                    .unwrap_or(ErrorKind::Input)
            }
        }
    }

    /// The full key path a [`Error::Spec`] is about: its key joined with
    /// its field (`bodies.hub.mass`); `None` for the other variants.
    pub fn key_path(&self) -> Option<String> {
        let Error::Spec { key, field, .. } = self else {
            return None;
        };
        Some(match field {
            None => key.clone(),
            Some(f) if key.is_empty() || key == "." => f.to_string(),
            Some(f) => format!("{key}.{f}"),
        })
    }

    /// A [`Error::Spec`] at `key` of `file`, with no field, name or source
    /// (add them with [`Error::with_field`], [`Error::with_name`],
    /// [`Error::with_source`]).
    pub fn spec(
        file: impl Into<String>,
        key: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Error::Spec {
            file: file.into(),
            key: key.into(),
            field: None,
            name: None,
            reason: reason.into(),
            source: None,
        }
    }

    /// The same error about the entry `f` of the table at its key (a
    /// [`Error::Spec`]; other variants are returned unchanged).
    pub fn with_field(mut self, f: impl Into<String>) -> Self {
        if let Error::Spec { field, .. } = &mut self {
            *field = Some(f.into().into_boxed_str());
        }
        self
    }

    /// The same error about the name `n` written in the value at its key
    /// (a [`Error::Spec`]; other variants are returned unchanged).
    pub fn with_name(mut self, n: impl Into<String>) -> Self {
        if let Error::Spec { name, .. } = &mut self {
            *name = Some(n.into().into_boxed_str());
        }
        self
    }

    /// The same error with its underlying error `e` (a [`Error::Spec`] or
    /// [`Error::Nastran`]; other variants are returned unchanged).
    pub fn with_source(mut self, e: impl std::error::Error + Send + Sync + 'static) -> Self {
        match &mut self {
            Error::Spec { source, .. } | Error::Nastran { source, .. } => {
                *source = Some(Cause::new(e));
            }
            _ => {}
        }
        self
    }

    /// The [`Error::Spec`] at `key` that a block's refusal becomes: a
    /// block names the datum it refuses first (`mass must be positive`,
    /// `poisson = 0.7: must lie in (-1, 0.5]`), which is the entry of the
    /// body's (or joint's) table the error is about.
    pub(crate) fn from_block_reason(file: &str, key: &str, reason: String) -> Self {
        let first = reason.split(' ').next().unwrap_or("");
        let is_key = reason.len() > first.len()
            && !first.is_empty()
            && first
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        let field = is_key.then(|| first.to_string());
        let e = Error::spec(file, key, reason);
        match field {
            Some(f) => e.with_field(f),
            None => e,
        }
    }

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

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    fn s(x: &str) -> String {
        x.to_string()
    }

    /// Every variant and its kind (a variant added must be added here).
    #[test]
    fn each_variant_has_its_kind() {
        use ErrorKind::*;
        let cases = [
            (Error::dimension("series", "2 vs 3"), Input),
            (
                Error::Empty {
                    context: s("dcgain"),
                    detail: s("no inputs"),
                },
                Input,
            ),
            (
                Error::UnknownChannel {
                    side: "input",
                    name: s("u9"),
                    available: s("u1"),
                    hint: String::new(),
                },
                Input,
            ),
            (
                Error::AmbiguousChannel {
                    side: "output",
                    name: s("y"),
                    indices: vec![0, 1],
                },
                Input,
            ),
            (
                Error::ChannelIndex {
                    side: "input",
                    index: 4,
                    count: 2,
                },
                Input,
            ),
            (
                Error::Parameter {
                    name: s("k"),
                    reason: s("nominal NaN is not finite"),
                },
                Input,
            ),
            (
                Error::OutOfRange {
                    name: s("k"),
                    value: 3.0,
                    lo: 0.0,
                    hi: 1.0,
                },
                Input,
            ),
            (
                Error::Block {
                    block: s("hub"),
                    reason: s("mass must be positive"),
                },
                Input,
            ),
            (Error::spec("m.toml", "bodies.hub", "x"), Input),
            (
                Error::Argument {
                    context: s("freqresp"),
                    reason: s("w = -1 is negative"),
                },
                Input,
            ),
            (
                Error::Nastran {
                    file: s("a.f06"),
                    line: 3,
                    reason: s("bad"),
                    source: None,
                },
                Input,
            ),
            (
                Error::NonFinite {
                    context: s("eval"),
                    matrix: "A",
                    row: 0,
                    col: 1,
                    value: f64::NAN,
                },
                Numerical,
            ),
            (
                Error::Singular {
                    context: s("feedback"),
                    channels: vec![s("u")],
                    cond: 1e17,
                },
                Numerical,
            ),
            (Error::PoleAtFrequency { w: 0.0 }, Numerical),
            (
                Error::IllPosed {
                    context: s("at the nominal"),
                    params: vec![s("k")],
                    cond: f64::INFINITY,
                },
                Numerical,
            ),
            (
                Error::NoConvergence {
                    context: s("H-infinity norm"),
                    algorithm: s("Bruinsma-Steinbuch iteration"),
                    detail: s("in 50 steps"),
                },
                Numerical,
            ),
            (Error::numerical("lyapunov", "unstable"), Numerical),
            (Error::Codegen { reason: s("x") }, Codegen),
        ];
        for (e, kind) in &cases {
            assert_eq!(e.kind(), *kind, "{e}");
        }
        // The messages are those of before the kinds.
        assert_eq!(
            cases[15].0.to_string(),
            "H-infinity norm: the Bruinsma-Steinbuch iteration did not converge in 50 steps"
        );
        assert_eq!(cases[17].0.to_string(), "code generation: x");
    }

    #[test]
    fn a_list_takes_the_kind_the_user_must_fix_first() {
        let pole = Error::PoleAtFrequency { w: 1.0 };
        let input = Error::spec("m.toml", "", "bad");
        let code = Error::Codegen { reason: s("x") };
        let all = |v: Vec<Error>| Error::collect(v).unwrap();
        assert_eq!(
            all(vec![pole.clone(), code.clone(), input]).kind(),
            ErrorKind::Input
        );
        assert_eq!(all(vec![code.clone(), pole]).kind(), ErrorKind::Numerical);
        assert_eq!(all(vec![code.clone(), code]).kind(), ErrorKind::Codegen);
    }

    #[test]
    fn the_key_path_joins_key_and_field() {
        let e = Error::spec("m.toml", "bodies.hub", "mass must be positive");
        assert_eq!(e.key_path().as_deref(), Some("bodies.hub"));
        let e = e.with_field("mass").with_name("m_hubb");
        assert_eq!(e.key_path().as_deref(), Some("bodies.hub.mass"));
        let Error::Spec { name, .. } = &e else {
            unreachable!()
        };
        assert_eq!(name.as_deref(), Some("m_hubb"));
        // The field and name do not change the message.
        assert_eq!(e.to_string(), "m.toml: bodies.hub: mass must be positive");
        assert_eq!(Error::PoleAtFrequency { w: 1.0 }.key_path(), None);
    }

    /// A model file that cannot be read keeps the io error as its source.
    #[test]
    fn an_io_error_is_the_source() {
        let path = std::path::Path::new("/nonexistent/sdt/model.toml");
        let e = crate::spec::ModelSpec::load(path).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Input);
        let source = e.source().expect("the io error");
        // The source is the shared Cause that holds the io::Error.
        let io = source
            .downcast_ref::<Cause>()
            .and_then(|c| c.get().downcast_ref::<std::io::Error>())
            .expect("an io::Error");
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
        assert!(e
            .to_string()
            .starts_with("/nonexistent/sdt/model.toml: cannot read the file: "));
        // Clone keeps it (shared), and equality compares the messages.
        assert_eq!(e.clone(), e);
        assert!(e.clone().source().is_some());

        let e = crate::io::nastran::f06::read(std::path::Path::new("/nonexistent/a.f06"), None)
            .unwrap_err();
        assert!(e.source().is_some(), "{e}");

        // A parser's error too.
        let e = crate::spec::ModelSpec::from_toml("name = [", "m.toml").unwrap_err();
        assert!(e.source().is_some(), "{e}");
    }

    /// serde's unknown key becomes the field.
    #[test]
    fn an_unknown_key_is_the_field() {
        let e = crate::spec::serde_error(
            "m.toml",
            "params.k",
            "unknown field `nominall`, expected one of `nominal`",
        );
        let Error::Spec { field, .. } = &e else {
            unreachable!()
        };
        assert_eq!(field.as_deref(), Some("nominall"));
        assert_eq!(
            e.to_string(),
            "m.toml: params.k: unknown field `nominall`, expected one of `nominal`"
        );
    }
}

#[cfg(test)]
mod size {
    /// Every `Result` of the crate carries an `Error`: it stays within
    /// clippy's `result_large_err` threshold (128 bytes), so that an `Ok`
    /// is not moved around inside a large error's space.
    #[test]
    fn the_error_is_at_most_128_bytes() {
        assert!(std::mem::size_of::<super::Error>() <= 128);
    }
}
