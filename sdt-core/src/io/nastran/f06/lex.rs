//! The `.f06` lexical rules (SUPERELEMENTS.md section 4.2): ASCII lines,
//! Fortran carriage control in column 1, page headers, space-separated
//! tokens and Fortran number tokens, and the table rule that carries a
//! table over page breaks.

use crate::error::{Error, Result};

/// One line of the `.f06`, after its carriage-control character.
#[derive(Debug, Clone, Copy)]
pub(super) struct Line<'a> {
    /// 1-based line number in the file.
    pub no: usize,
    /// The whole line (control character included, trailing CR removed).
    pub raw: &'a str,
    /// The line without its control character.
    pub text: &'a str,
    /// Part of a page header (a `1` line and the two lines after it).
    pub header: bool,
}

impl<'a> Line<'a> {
    /// The text with surrounding blanks removed.
    pub fn trimmed(&self) -> &'a str {
        self.text.trim_matches(' ')
    }

    /// Empty after the control character.
    pub fn blank(&self) -> bool {
        self.trimmed().is_empty()
    }

    /// The space-separated tokens of the text.
    pub fn tokens(&self) -> Vec<&'a str> {
        self.text.split(' ').filter(|t| !t.is_empty()).collect()
    }
}

/// Splits the file into lines (LF, one trailing CR removed), refusing a
/// byte that is not ASCII, and marks the page-header lines.
pub(super) fn lines<'a>(file: &str, bytes: &'a [u8]) -> Result<Vec<Line<'a>>> {
    let mut out = Vec::new();
    let mut header_left = 0usize;
    let body = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    for (i, raw) in body.split(|&b| b == b'\n').enumerate() {
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        if let Some(pos) = (!raw.is_ascii())
            .then(|| raw.iter().position(|b| !b.is_ascii()))
            .flatten()
        {
            return Err(at(
                file,
                i + 1,
                format!(
                    "byte 0x{:02X} at column {} is not ASCII: an .f06 is plain ASCII",
                    raw[pos],
                    pos + 1
                ),
            ));
        }
        // ASCII was checked just above, so this cannot fail.
        let raw = std::str::from_utf8(raw).unwrap_or_default();
        let text = raw.get(1..).unwrap_or("");
        if raw.starts_with('1') {
            header_left = 3;
        }
        out.push(Line {
            no: i + 1,
            raw,
            text,
            header: header_left > 0,
        });
        header_left = header_left.saturating_sub(1);
    }
    Ok(out)
}

/// An error at a line of the `.f06` (line 0: the file as a whole).
pub(super) fn at(file: &str, line: usize, reason: String) -> Error {
    Error::Nastran {
        file: file.to_string(),
        line,
        reason,
        source: None,
    }
}

/// A Fortran number token, `[+-]?(d+[.d*]|.d+)([EeDd][+-]?d+|[+-]d{1,3})?`.
/// Fortran drops the `E` of three-digit exponents, so `1.234567-100` is
/// `1.234567e-100`. `None` when the token is not a number or its value is
/// not a finite float64 (a huge exponent).
pub(crate) fn parse_number(tok: &str) -> Option<f64> {
    let b = tok.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let int_digits = digits(b, i);
    i += int_digits;
    let mut frac_digits = 0;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        frac_digits = digits(b, i);
        i += frac_digits;
    }
    if int_digits + frac_digits == 0 {
        return None;
    }
    let mantissa = &tok[..i];
    let exponent = if i == b.len() {
        ""
    } else if matches!(b[i], b'E' | b'e' | b'D' | b'd') {
        let e = &tok[i + 1..];
        let d = e.strip_prefix(['+', '-']).unwrap_or(e);
        if d.is_empty() || digits(d.as_bytes(), 0) != d.len() {
            return None;
        }
        e
    } else if b[i] == b'+' || b[i] == b'-' {
        let d = &tok[i + 1..];
        if d.is_empty() || d.len() > 3 || digits(d.as_bytes(), 0) != d.len() {
            return None;
        }
        &tok[i..]
    } else {
        return None;
    };
    // Rust's float parser rounds correctly: the float64 nearest to the
    // decimal. It reads `d+[.d*]`, `.d+` and an `E` exponent as they are;
    // a `D` exponent or a dropped `E` is rewritten first.
    let value = if exponent.is_empty() || matches!(b[i], b'E' | b'e') {
        tok.parse::<f64>()
    } else {
        format!("{mantissa}e{exponent}").parse::<f64>()
    };
    value.ok().filter(|v| v.is_finite())
}

/// A non-negative integer token (grid ids, mode numbers, reference points).
pub(super) fn parse_int(tok: &str) -> Option<u32> {
    if tok.is_empty() || digits(tok.as_bytes(), 0) != tok.len() {
        return None;
    }
    tok.parse().ok()
}

/// The number of ASCII digits at `b[from..]`.
fn digits(b: &[u8], from: usize) -> usize {
    b.get(from..)
        .map_or(0, |s| s.iter().take_while(|c| c.is_ascii_digit()).count())
}

/// Heading lines a table may have before its first data row; past these
/// the title is taken for a table without rows.
pub(super) const MAX_HEADING: usize = 8;

/// The rows of the table whose title is `lines[title]` (section 4.2): the
/// data rows (as `is_row` tells them) with the index of their line, and
/// the index of the first line after the table. The table ends at the
/// first line that is neither a data row, a blank line, a page-header
/// line, nor a repetition of a heading line (the title to the line before
/// the first row). A line that `is_title` accepts ends the heading.
pub(super) fn table<'a>(
    lines: &[Line<'a>],
    title: usize,
    is_row: impl Fn(&[&'a str]) -> bool,
    is_title: impl Fn(&Line<'a>) -> bool,
) -> (Vec<(usize, Vec<&'a str>)>, usize) {
    let mut headings: Vec<&str> = vec![lines[title].trimmed()];
    let mut rows = Vec::new();
    let mut i = title + 1;
    while i < lines.len() {
        let line = &lines[i];
        if line.header || line.blank() {
            i += 1;
            continue;
        }
        let toks = line.tokens();
        if is_row(&toks) {
            rows.push((i, toks));
        } else if headings.contains(&line.trimmed()) {
        } else if rows.is_empty() && headings.len() <= MAX_HEADING && !is_title(line) {
            headings.push(line.trimmed());
        } else {
            break;
        }
        i += 1;
    }
    (rows, i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SUPERELEMENTS.md 4.8 check 7, and the token grammar's edges.
    #[test]
    fn number_tokens() {
        assert_eq!(parse_number("1.234567-100"), Some(1.234567e-100));
        assert_eq!(parse_number("-9.876543+101"), Some(-9.876543e101));
        assert_eq!(parse_number("0.0"), Some(0.0));
        assert_eq!(parse_number("4.002596E+02"), Some(400.2596));
        assert_eq!(parse_number("2.120575E+01"), Some(21.20575));
        assert_eq!(parse_number("1.5D-3"), Some(1.5e-3));
        assert_eq!(parse_number("7."), Some(7.0));
        assert_eq!(parse_number(".5"), Some(0.5));
        assert_eq!(parse_number("+3"), Some(3.0));
        assert_eq!(parse_number("-1.-1"), Some(-0.1));
        for bad in [
            "", ".", "+", "E5", "1.0E", "1.0E+", "1.0-1234", "1x", "G", "1..2", "--1",
        ] {
            assert_eq!(parse_number(bad), None, "{bad:?}");
        }
        // A value past the float64 range is refused, never infinite.
        assert_eq!(parse_number("1.0E+400"), None);
        assert_eq!(parse_number("9.9+999"), None);
        assert_eq!(parse_number("1.0E-400"), Some(0.0));
    }

    #[test]
    fn lines_strip_one_cr_and_mark_headers() {
        let f = b"1 PAGE 1\r\n SUB\r\n0 SUBCASE 1\r\n DATA\r\r\n";
        let l = lines("x.f06", f).unwrap();
        assert_eq!(l.len(), 4);
        assert!(l[0].header && l[1].header && l[2].header && !l[3].header);
        assert_eq!(l[3].text, "DATA\r");
        let e = lines("x.f06", b"ok\n\xC3\xA9\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "x.f06:2: byte 0xC3 at column 1 is not ASCII: an .f06 is plain ASCII"
        );
    }
}
