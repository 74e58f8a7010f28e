//! The single-precision instantiation of the runtime and of the generated
//! code: a token-level map from the `f64` text to the `f32` text, so that
//! each kernel is written once (in `f64`, in `src/` and `c/`) and its
//! single-precision copy follows it. The build script of this crate
//! applies [`rust_f32`] to the kernel modules (the module [`f32`](crate::f32));
//! [`c_source`](crate::c_source) and the C code generator apply [`c_f32`]
//! to the C kernels and to the generated model code.
//!
//! The map, token by token (comments and string literals are left alone
//! except where said):
//!
//! | `f64` text | `f32` text |
//! |---|---|
//! | C `double`, Rust `f64` (also as a literal suffix), `Complex64` | `float`, `f32`, `Complex32` |
//! | C `sdt_...`, `SDT_...` (kernels, types, macros) | `sdt_f32_...`, `SDT_F32_...` |
//! | C `NAME_...` of the model `NAME`, its include guard `NAME_H`, `"NAME.h"` | `NAME_f32_...`, `NAME_F32_H`, `"NAME_f32.h"` |
//! | C `"sdt_runtime.h"` | `"sdt_f32_runtime.h"` |
//! | C `sqrt`, `fabs`, `fmax`, `fmin`, `exp`, `log`, `tan`, `sin`, `cos`, `hypot`, ... | `sqrtf`, `fabsf`, ... |
//! | C `DBL_EPSILON`, `DBL_MIN`, `DBL_MAX`, `HUGE_VAL` | `FLT_EPSILON`, `FLT_MIN`, `FLT_MAX`, `HUGE_VALF` |
//! | Rust `libm::sqrt`, `libm::tan`, ... | `libm::sqrtf`, `libm::tanf`, ... |
//! | a floating literal (`2.5e-3`, `1.0`, `0.0f64`) | the nearest `f32`, printed to round-trip, C `f`-suffixed (`2.5e-3f`) |
//! | the value of a constant of [`PER_PRECISION`] (`#define SDT_CONDITION_LIMIT 1e12`, `const CONDITION_LIMIT: f64 = 1e12;`) | its `f32` value |
//! | Rust `#[cfg(test)]`, `#[cfg(target_arch = "x86_64")]` lines | `#[cfg(any())]`: the tests and the AVX2 paths (written for four `f64` lanes) are not instantiated; the portable loops serve |
//! | in a C comment: the word `double`, `1e12`, the names above | `float`, the `f32` condition limit, the `float` names |
//!
//! A floating literal whose `f32` value is infinite, or zero when the
//! `f64` value is not, has no `f32` meaning: the map reports it
//! ([`Unrepresentable`]) instead of changing the value silently; such a
//! constant is stated per precision in [`PER_PRECISION`].
//!
//! The functions write into a [`core::fmt::Write`] sink and allocate
//! nothing themselves.

use core::fmt::{self, Write};

/// A constant whose value depends on the precision: its name (the C macro
/// without the `SDT_` prefix is the same name), its `f64` value (for the
/// documentation) and its `f32` value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerPrecision {
    /// Name of the Rust constant; the C macro is `SDT_` + this name.
    pub name: &'static str,
    /// Value in double precision.
    pub f64_value: f64,
    /// Value in single precision.
    pub f32_value: f32,
}

/// The condition limit of a loop solve (and of `|A dt|_1` in the zero-order
/// hold) in single precision: `1e4`, so that a solve reported OK keeps a
/// relative error of about `cond eps = 1e4 * 1.2e-7 = 1.2e-3` (three
/// significant digits; the `f64` limit `1e12` keeps four of sixteen).
pub const CONDITION_LIMIT_F32: f32 = 1e4;

/// The constants stated per precision. The pole test of the frequency
/// response (a pivot below `|T| eps`, `eps` and the smallest normal number
/// of the precision), the Schur deflation test and the block-diagonal
/// pivot test follow the precision through `f64::EPSILON` /
/// `f64::MIN_POSITIVE` (Rust) and `DBL_EPSILON` / `DBL_MIN` (C), which the
/// map turns into those of `f32`.
pub const PER_PRECISION: [PerPrecision; 1] = [PerPrecision {
    name: "CONDITION_LIMIT",
    f64_value: 1e12,
    f32_value: CONDITION_LIMIT_F32,
}];

/// A floating literal of the `f64` text that has no `f32` value: infinite
/// or flushed to zero in single precision.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unrepresentable {
    /// Byte offset of the literal in the text.
    pub offset: usize,
}

/// Why a translation failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Error {
    /// A floating literal outside the range of `f32`.
    Unrepresentable(Unrepresentable),
    /// The sink refused the text.
    Write,
}

impl From<fmt::Error> for Error {
    fn from(_: fmt::Error) -> Error {
        Error::Write
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Unrepresentable(u) => write!(
                f,
                "the floating literal at byte {} has no single-precision value (state it per precision)",
                u.offset
            ),
            Error::Write => f.write_str("the output refused the text"),
        }
    }
}

/// C math functions of `<math.h>` that have a `float` variant named with `f`.
const C_MATH: [&str; 18] = [
    "sqrt", "fabs", "fmax", "fmin", "exp", "log", "log2", "pow", "tan", "sin", "cos", "atan2",
    "hypot", "floor", "ceil", "ldexp", "frexp", "expm1",
];

/// The `libm` functions whose `f32` twin is named with `f`.
const LIBM: [&str; 14] = [
    "sqrt", "fabs", "fmax", "fmin", "exp", "log", "pow", "tan", "sin", "cos", "atan2", "hypot",
    "floor", "ceil",
];

fn is_ident_start(b: u8) -> bool {
    b.is_ascii_alphabetic() || b == b'_'
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// The `f32` value of a floating literal's digits (`_` removed, no
/// suffix), or why it has none; `flush`: a value below the range of `f32`
/// becomes zero instead.
fn to_f32(digits: &str, offset: usize, flush: bool) -> Result<f32, Error> {
    let mut buf = [0u8; 64];
    let mut n = 0;
    for b in digits.bytes().filter(|&b| b != b'_') {
        if n == buf.len() {
            return Err(Error::Unrepresentable(Unrepresentable { offset }));
        }
        buf[n] = b;
        n += 1;
    }
    let text = core::str::from_utf8(&buf[..n]).map_err(|_| Error::Write)?;
    let x: f64 = text
        .parse()
        .map_err(|_| Error::Unrepresentable(Unrepresentable { offset }))?;
    let y = x as f32;
    if !y.is_finite() || (y == 0.0 && x != 0.0 && !flush) {
        return Err(Error::Unrepresentable(Unrepresentable { offset }));
    }
    Ok(y)
}

/// The `f32` value of the constant `name` of [`PER_PRECISION`].
fn per_precision(name: &str) -> Option<f32> {
    PER_PRECISION
        .iter()
        .find(|c| c.name == name)
        .map(|c| c.f32_value)
}

/// A numeric literal at `text[at..]`: its end, and whether it is floating
/// (a fraction, an exponent or a float suffix). Rust: `1..n` is an
/// integer and a range, `x.0` a field (the caller only starts here at a
/// digit that does not follow `.`).
fn number_end(text: &[u8], at: usize, rust: bool) -> (usize, bool) {
    let mut i = at;
    let hex = text[i] == b'0' && matches!(text.get(i + 1), Some(b'x' | b'X' | b'b' | b'o'));
    if hex {
        i += 2;
        while i < text.len() && is_ident(text[i]) {
            i += 1;
        }
        return (i, false);
    }
    let mut float = false;
    while i < text.len() && (text[i].is_ascii_digit() || text[i] == b'_') {
        i += 1;
    }
    if i < text.len() && text[i] == b'.' {
        let next = text.get(i + 1).copied().unwrap_or(b' ');
        let fraction = next.is_ascii_digit() || !(next == b'.' || (rust && is_ident_start(next)));
        if fraction {
            float = true;
            i += 1;
            while i < text.len() && (text[i].is_ascii_digit() || text[i] == b'_') {
                i += 1;
            }
        }
    }
    if i < text.len() && (text[i] == b'e' || text[i] == b'E') {
        let mut j = i + 1;
        if j < text.len() && (text[j] == b'+' || text[j] == b'-') {
            j += 1;
        }
        if j < text.len() && text[j].is_ascii_digit() {
            float = true;
            i = j;
            while i < text.len() && (text[i].is_ascii_digit() || text[i] == b'_') {
                i += 1;
            }
        }
    }
    let digits_end = i;
    while i < text.len() && is_ident(text[i]) {
        i += 1;
    }
    let suffix = &text[digits_end..i];
    if suffix == b"f64" || suffix == b"f32" || (!rust && (suffix == b"f" || suffix == b"F")) {
        float = true;
    }
    (i, float)
}

/// The digits of a literal without its suffix.
fn literal_digits(text: &str) -> &str {
    let end = text
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(text.len());
    // `1e5f64`: the suffix starts at the `f`.
    &text[..end]
}

/// The Rust module `text` (written in `f64`) in `f32` (the map above).
pub fn rust_f32(text: &str, out: &mut impl Write) -> Result<(), Error> {
    rust_map(text, false, out)
}

/// [`rust_f32`] for generated model code: a constant below the range of
/// `f32` (a coupling of `1e-50`) becomes zero; one beyond it is still an
/// error.
pub fn rust_f32_flushing(text: &str, out: &mut impl Write) -> Result<(), Error> {
    rust_map(text, true, out)
}

fn rust_map(text: &str, flush: bool, out: &mut impl Write) -> Result<(), Error> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut line_start = true;
    // The constant being defined (`const NAME: f64 = VALUE;`), until its literal.
    let mut defining: Option<f32> = None;
    let mut after_const = false;
    while i < b.len() {
        if line_start {
            let end = text[i..].find('\n').map_or(b.len(), |e| i + e);
            let line = text[i..end].trim();
            if line == "#[cfg(test)]" || line == "#[cfg(target_arch = \"x86_64\")]" {
                let indent = text[i..end].len() - text[i..end].trim_start().len();
                out.write_str(&text[i..i + indent])?;
                out.write_str("#[cfg(any())]")?;
                i = end;
                continue;
            }
            line_start = false;
        }
        let c = b[i];
        if c == b'\n' {
            out.write_char('\n')?;
            line_start = true;
            i += 1;
        } else if c == b'/' && b.get(i + 1) == Some(&b'/') {
            let end = text[i..].find('\n').map_or(b.len(), |e| i + e);
            out.write_str(&text[i..end])?;
            i = end;
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let end = text[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            out.write_str(&text[i..end])?;
            i = end;
        } else if c == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            let end = (j + 1).min(b.len());
            out.write_str(&text[i..end])?;
            i = end;
        } else if c == b'\'' {
            // A char literal ('a', '\n') or a lifetime ('a).
            let close = if b.get(i + 1) == Some(&b'\\') {
                text[i + 2..].find('\'').map(|e| i + 2 + e + 1)
            } else if b.get(i + 2) == Some(&b'\'') {
                Some(i + 3)
            } else {
                None
            };
            let end = close.unwrap_or(i + 1);
            out.write_str(&text[i..end])?;
            i = end;
        } else if is_ident_start(c) {
            let mut j = i;
            while j < b.len() && is_ident(b[j]) {
                j += 1;
            }
            let word = &text[i..j];
            let libm_call = i >= 6 && &text[i - 6..i] == "libm::";
            match word {
                "f64" => out.write_str("f32")?,
                "Complex64" => out.write_str("Complex32")?,
                w if libm_call && LIBM.contains(&w) => {
                    out.write_str(w)?;
                    out.write_char('f')?;
                }
                w => {
                    if after_const {
                        defining = per_precision(w);
                    }
                    out.write_str(w)?
                }
            }
            after_const = word == "const";
            i = j;
        } else if c.is_ascii_digit() && !(i > 0 && b[i - 1] == b'.') {
            let (end, float) = number_end(b, i, true);
            let lit = &text[i..end];
            if let Some(v) = defining.take() {
                write!(out, "{v:e}")?;
            } else if float {
                let v = to_f32(literal_digits(lit), i, flush)?;
                let suffixed = lit.ends_with("f64") || lit.ends_with("f32");
                write!(out, "{v:e}{}", if suffixed { "f32" } else { "" })?;
            } else {
                out.write_str(lit)?;
            }
            i = end;
        } else {
            if c == b';' {
                defining = None;
            }
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.write_str(&text[i..i + len])?;
            i += len;
        }
    }
    Ok(())
}

/// The C text `text` (kernels, the runtime header, or the code of the model
/// `model`, written in `double`) in `float` (the map above).
pub fn c_f32(text: &str, model: Option<&str>, out: &mut impl Write) -> Result<(), Error> {
    c_map(text, model, false, out)
}

/// [`c_f32`] for generated model code: a constant below the range of
/// `float` becomes zero; one beyond it is still an error.
pub fn c_f32_flushing(text: &str, model: Option<&str>, out: &mut impl Write) -> Result<(), Error> {
    c_map(text, model, true, out)
}

fn c_map(text: &str, model: Option<&str>, flush: bool, out: &mut impl Write) -> Result<(), Error> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut defining: Option<f32> = None;
    let mut after_define = false;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let end = text[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            comment_f32(&text[i..end], model, out)?;
            i = end;
        } else if c == b'/' && b.get(i + 1) == Some(&b'/') {
            let end = text[i..].find('\n').map_or(b.len(), |e| i + e);
            comment_f32(&text[i..end], model, out)?;
            i = end;
        } else if c == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            let end = (j + 1).min(b.len());
            let inner = &text[(i + 1).min(end)..end.saturating_sub(1).max(i + 1)];
            match (inner, model) {
                ("sdt_runtime.h", _) => out.write_str("\"sdt_f32_runtime.h\"")?,
                (h, Some(m)) if h.strip_suffix(".h") == Some(m) => write!(out, "\"{m}_f32.h\"")?,
                _ => out.write_str(&text[i..end])?,
            }
            i = end;
        } else if c == b'\'' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'\'' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            let end = (j + 1).min(b.len());
            out.write_str(&text[i..end])?;
            i = end;
        } else if is_ident_start(c) {
            let mut j = i;
            while j < b.len() && is_ident(b[j]) {
                j += 1;
            }
            let word = &text[i..j];
            if after_define {
                defining = word.strip_prefix("SDT_").and_then(per_precision);
            }
            after_define = word == "define";
            c_identifier(word, model, out)?;
            i = j;
        } else if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            if i > 0 && is_ident(b[i - 1]) {
                out.write_char(c as char)?;
                i += 1;
                continue;
            }
            let (end, float) = number_end(b, i, false);
            let lit = &text[i..end];
            if let Some(v) = defining.take() {
                write!(out, "{v:e}f")?;
            } else if float {
                let v = to_f32(literal_digits(lit), i, flush)?;
                write!(out, "{v:e}f")?;
            } else {
                out.write_str(lit)?;
            }
            i = end;
        } else {
            if c == b'\n' {
                defining = None;
                after_define = false;
            }
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.write_str(&text[i..i + len])?;
            i += len;
        }
    }
    Ok(())
}

/// One C identifier in `float` (the map above).
fn c_identifier(word: &str, model: Option<&str>, out: &mut impl Write) -> fmt::Result {
    if let Some(m) = model {
        if let Some(rest) = word.strip_prefix(m).and_then(|r| r.strip_prefix('_')) {
            return write!(out, "{m}_f32_{rest}");
        }
        let guard_len = m.len() + 2;
        if word.len() == guard_len
            && word.ends_with("_H")
            && word[..m.len()].eq_ignore_ascii_case(m)
            && word[..m.len()].bytes().all(|b| !b.is_ascii_lowercase())
        {
            return write!(out, "{}_F32_H", &word[..m.len()]);
        }
    }
    if word == "double" {
        out.write_str("float")
    } else if let Some(rest) = word.strip_prefix("sdt_") {
        write!(out, "sdt_f32_{rest}")
    } else if let Some(rest) = word.strip_prefix("SDT_") {
        write!(out, "SDT_F32_{rest}")
    } else if let Some(rest) = word.strip_prefix("DBL_") {
        write!(out, "FLT_{rest}")
    } else if word == "HUGE_VAL" {
        out.write_str("HUGE_VALF")
    } else if C_MATH.contains(&word) {
        write!(out, "{word}f")
    } else {
        out.write_str(word)
    }
}

/// A C comment in `float`: `double` becomes `float`, the `f64` condition
/// limit `1e12` the `f32` one, the names `sdt_...`, `SDT_...` and the
/// model's `NAME_...` those of the `float` code; the rest as it is.
fn comment_f32(text: &str, model: Option<&str>, out: &mut impl Write) -> fmt::Result {
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let boundary = i == 0 || !is_ident(b[i - 1]);
        if boundary && is_ident_start(b[i]) {
            let mut j = i;
            while j < b.len() && is_ident(b[j]) {
                j += 1;
            }
            let word = &text[i..j];
            let named = word.starts_with("sdt_")
                || word.starts_with("SDT_")
                || model.is_some_and(|m| word.starts_with(m) && word[m.len()..].starts_with('_'));
            if named {
                c_identifier(word, model, out)?;
            } else if let Some(rest) = word.strip_prefix("double") {
                write!(out, "float{rest}")?;
            } else {
                out.write_str(word)?;
            }
            i = j;
        } else if boundary
            && text[i..].starts_with("1e12")
            && !b.get(i + 4).is_some_and(|&c| is_ident(c))
        {
            write!(out, "{CONDITION_LIMIT_F32:e}")?;
            i += 4;
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.write_str(&text[i..i + len])?;
            i += len;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rust(t: &str) -> String {
        let mut s = String::new();
        rust_f32(t, &mut s).unwrap();
        s
    }

    fn c(t: &str, m: Option<&str>) -> String {
        let mut s = String::new();
        c_f32(t, m, &mut s).unwrap();
        s
    }

    #[test]
    fn rust_map() {
        assert_eq!(
            rust("let x: f64 = 0.1 + 2.0f64 * libm::sqrt(y) + f64::EPSILON; // f64 2.0\n"),
            "let x: f32 = 1e-1 + 2e0f32 * libm::sqrtf(y) + f32::EPSILON; // f64 2.0\n"
        );
        assert_eq!(
            rust("for i in 0..n { a.0 += v[1].abs() as f64; } 1e5 \"1.5\" 'a' x<'a>"),
            "for i in 0..n { a.0 += v[1].abs() as f32; } 1e5 \"1.5\" 'a' x<'a>"
        );
        assert_eq!(
            rust("pub const CONDITION_LIMIT: f64 = 1e12;\nlet z = Complex64::new(1.0, 0.);"),
            "pub const CONDITION_LIMIT: f32 = 1e4;\nlet z = Complex32::new(1e0, 0e0);"
        );
        assert_eq!(
            rust("    #[cfg(test)]\nmod t {}\n"),
            "    #[cfg(any())]\nmod t {}\n"
        );
        let mut s = String::new();
        assert!(matches!(
            rust_f32("const TINY: f64 = 1e-300;", &mut s),
            Err(Error::Unrepresentable(_))
        ));
    }

    #[test]
    fn c_map() {
        assert_eq!(
            c(
                "#include \"sdt_runtime.h\"\n#define SDT_CONDITION_LIMIT 1e12\n/* n doubles, 1e12 */\nSDT_KERNEL double sdt_dot(const double *x) { return fabs(x[0]) * 2.5e-3 + DBL_EPSILON + 3; }\n",
                None
            ),
            "#include \"sdt_f32_runtime.h\"\n#define SDT_F32_CONDITION_LIMIT 1e4f\n/* n floats, 1e4 */\nSDT_F32_KERNEL float sdt_f32_dot(const float *x) { return fabsf(x[0]) * 2.5e-3f + FLT_EPSILON + 3; }\n"
        );
        assert_eq!(
            c(
                "#ifndef SC_H\n#include \"sc.h\"\nint sc_eval(sc_params_t *p) { return tan(p->theta / 4.0) > 1.0; }\nconst char *n = \"sc.h\";\n",
                Some("sc")
            ),
            "#ifndef SC_F32_H\n#include \"sc_f32.h\"\nint sc_f32_eval(sc_f32_params_t *p) { return tanf(p->theta / 4e0f) > 1e0f; }\nconst char *n = \"sc_f32.h\";\n"
        );
        assert_eq!(
            c("x1 = a[2] + 0x1F + .5;", None),
            "x1 = a[2] + 0x1F + 5e-1f;"
        );
        assert_eq!(
            c("/* sdt_lu_solve, sc_eval, sc, 1e123 */", Some("sc")),
            "/* sdt_f32_lu_solve, sc_f32_eval, sc, 1e123 */"
        );
    }
}
