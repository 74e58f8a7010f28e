//! The lexical layer of the `.bdf` reader (SUPERELEMENTS.md section 4.4):
//! bytes to lines, the bulk-data section, comments, the small, large and
//! free-field card formats with their continuations, and the integer and
//! real field syntax. What the cards mean is the parent module's concern.

use crate::error::{Error, Result};

/// One bulk-data card: its name (upper case) and its data fields 2, 3, ...
/// in order over all its continuation lines, each trimmed (empty when blank).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Card {
    /// Upper-case card name, without the large-field `*`.
    pub name: String,
    /// 1-based line of the card's first line.
    pub line: usize,
    /// Data fields; `fields[0]` is card field 2.
    pub fields: Vec<Field>,
}

/// One data field and the line it is on.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Field {
    pub text: String,
    pub line: usize,
}

/// Small-field data fields per line (columns 9-72).
const SMALL_FIELDS: usize = 8;
/// Large-field data fields per line (columns 9-72).
const LARGE_FIELDS: usize = 4;
/// Free-field data fields per line (fields 2-9; field 10 is the marker).
const FREE_FIELDS: usize = 8;

/// Splits the file into lines: ASCII only, lines end at LF, one trailing
/// CR is removed (CRLF and LF files read alike), a tab is an error.
pub(crate) fn lines<'a>(file: &str, bytes: &'a [u8]) -> Result<Vec<&'a str>> {
    let mut out = Vec::new();
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = i + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        if let Some(&b) = raw.iter().find(|b| !b.is_ascii()) {
            return Err(err(file, line, format!("byte 0x{b:02x} is not ASCII")));
        }
        if raw.contains(&b'\t') {
            return Err(err(
                file,
                line,
                "a tab character: use blanks (fixed columns cannot be read with tabs)",
            ));
        }
        // ASCII was checked just above.
        out.push(std::str::from_utf8(raw).unwrap_or_default());
    }
    // A final LF does not start one more (empty) line.
    if bytes.ends_with(b"\n") {
        out.pop();
    }
    Ok(out)
}

/// The index range of the bulk-data lines: after the first `BEGIN BULK`
/// line, else the whole file when there is no `CEND`; to `ENDDATA` or the end.
fn bulk_range(file: &str, lines: &[&str]) -> Result<(usize, usize)> {
    let squeezed = |l: &str| -> String {
        l.chars()
            .filter(|c| *c != ' ')
            .collect::<String>()
            .to_ascii_uppercase()
    };
    let begin = lines
        .iter()
        .position(|l| squeezed(l).starts_with("BEGINBULK"));
    let start = match begin {
        Some(i) => i + 1,
        None => {
            if let Some(i) = lines
                .iter()
                .position(|l| strip_comment(l).trim().eq_ignore_ascii_case("CEND"))
            {
                return Err(err(
                    file,
                    i + 1,
                    "CEND without BEGIN BULK: the file has no bulk data section",
                ));
            }
            0
        }
    };
    let end = lines[start..]
        .iter()
        .position(|l| {
            let l = strip_comment(l);
            let name = l.split(',').next().unwrap_or("").trim();
            name.len() >= 7 && name[..7].eq_ignore_ascii_case("ENDDATA")
        })
        .map_or(lines.len(), |i| start + i);
    Ok((start, end))
}

/// The line without its `$` comment.
fn strip_comment(line: &str) -> &str {
    line.split('$').next().unwrap_or("")
}

/// Columns `from..to` (0-based, end exclusive) of a line, clipped to it.
fn columns(line: &str, from: usize, to: usize) -> &str {
    let to = to.min(line.len());
    if from >= to {
        ""
    } else {
        &line[from..to]
    }
}

/// What one line is: the start of a card (its name) or a continuation,
/// with its data fields.
struct LineFields {
    name: Option<String>,
    fields: Vec<String>,
}

/// Reads one non-empty, comment-free bulk line in its own format; `Err`
/// holds the reason a free-field line cannot be read.
fn split_line(line: &str) -> std::result::Result<LineFields, String> {
    if line.contains(',') {
        let parts: Vec<String> = line.split(',').map(|f| f.trim().to_string()).collect();
        let first = &parts[0];
        // A large-field card in free field (`GRID*,...`, continued by
        // `*,...`) carries four data fields a line, as in fixed columns.
        let large = first.ends_with('*') || first.starts_with('*');
        let count = if large { LARGE_FIELDS } else { FREE_FIELDS };
        if parts.len() > count + 2 {
            return Err(format!(
                "a free-field line of {} fields: at most {} (name, {count} data fields, \
                 continuation marker)",
                parts.len(),
                count + 2
            ));
        }
        let mut fields: Vec<String> = parts[1..parts.len().min(count + 1)].to_vec();
        fields.resize(count, String::new());
        let name = if first.is_empty() || first.starts_with('+') || first.starts_with('*') {
            None
        } else {
            Some(first.trim_end_matches('*').trim().to_ascii_uppercase())
        };
        return Ok(LineFields { name, fields });
    }
    let head = columns(line, 0, 8);
    let fixed = |width: usize, count: usize| -> Vec<String> {
        (0..count)
            .map(|k| {
                columns(line, 8 + k * width, 8 + (k + 1) * width)
                    .trim()
                    .to_string()
            })
            .collect()
    };
    if head.starts_with('*') {
        return Ok(LineFields {
            name: None,
            fields: fixed(16, LARGE_FIELDS),
        });
    }
    if head.starts_with('+') || head.trim().is_empty() {
        return Ok(LineFields {
            name: None,
            fields: fixed(8, SMALL_FIELDS),
        });
    }
    let head = head.trim();
    Ok(match head.strip_suffix('*') {
        Some(name) => LineFields {
            name: Some(name.trim().to_ascii_uppercase()),
            fields: fixed(16, LARGE_FIELDS),
        },
        None => LineFields {
            name: Some(head.to_ascii_uppercase()),
            fields: fixed(8, SMALL_FIELDS),
        },
    })
}

/// The bulk-data cards of a `.bdf` held in `bytes`, in file order.
/// `INCLUDE` and a continuation without a card are errors.
pub(crate) fn cards(file: &str, bytes: &[u8]) -> Result<Vec<Card>> {
    let lines = lines(file, bytes)?;
    let (start, end) = bulk_range(file, &lines)?;
    let mut cards: Vec<Card> = Vec::new();
    for (i, raw) in lines.iter().enumerate().take(end).skip(start) {
        let line = i + 1;
        let text = strip_comment(raw);
        if text.trim().is_empty() {
            continue;
        }
        if text
            .trim_start()
            .to_ascii_uppercase()
            .starts_with("INCLUDE")
        {
            return Err(err(
                file,
                line,
                "INCLUDE is not supported: merge the included files into this one",
            ));
        }
        let parsed = split_line(text).map_err(|r| err(file, line, r))?;
        let fields = parsed.fields.into_iter().map(|text| Field { text, line });
        match parsed.name {
            Some(name) => {
                cards.push(Card {
                    name,
                    line,
                    fields: fields.collect(),
                });
            }
            None => match cards.last_mut() {
                Some(card) => card.fields.extend(fields),
                None => {
                    return Err(err(
                        file,
                        line,
                        "a continuation line with no card before it",
                    ))
                }
            },
        }
    }
    Ok(cards)
}

/// A `.bdf` error at a line.
pub(crate) fn err(file: &str, line: usize, reason: impl Into<String>) -> Error {
    Error::Nastran {
        file: file.to_string(),
        line,
        reason: reason.into(),
        source: None,
    }
}

/// An integer field, `[+-]?d+`; `None` when blank.
pub(crate) fn integer(text: &str) -> std::result::Result<Option<i64>, String> {
    if text.is_empty() {
        return Ok(None);
    }
    let digits = text.strip_prefix(['+', '-']).unwrap_or(text);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!("`{}` is not an integer", echo(text)));
    }
    text.parse::<i64>()
        .map(Some)
        .map_err(|_| format!("`{}` is out of the integer range", echo(text)))
}

/// A real field, `[+-]?(d+[.d*]|.d+)([EeDd][+-]?d+|[+-]d+)?`, so `7.+10`,
/// `1.5-1`, `-.856` and `2.D3` read; blank is 0. A value that overflows
/// `f64` is an error (no silent infinity).
pub(crate) fn real(text: &str) -> std::result::Result<f64, String> {
    if text.is_empty() {
        return Ok(0.0);
    }
    let bad = || format!("`{}` is not a real number", echo(text));
    let b = text.as_bytes();
    let mut i = 0;
    if matches!(b.first(), Some(b'+' | b'-')) {
        i += 1;
    }
    let int_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let int_digits = i - int_start;
    let mut frac_digits = 0;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let f = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        frac_digits = i - f;
    }
    if int_digits + frac_digits == 0 {
        return Err(bad());
    }
    let mantissa = &text[..i];
    let mut exponent = "";
    if i < b.len() {
        let e = match b[i] {
            b'E' | b'e' | b'D' | b'd' => i + 1,
            b'+' | b'-' => i,
            _ => return Err(bad()),
        };
        let mut j = e;
        if matches!(b.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        if j == b.len() || !b[j..].iter().all(u8::is_ascii_digit) {
            return Err(bad());
        }
        exponent = &text[e..];
    }
    let normal = if exponent.is_empty() {
        mantissa.to_string()
    } else {
        format!("{mantissa}e{exponent}")
    };
    let value: f64 = normal.parse().map_err(|_| bad())?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("`{}` overflows a double", echo(text)))
    }
}

/// A field's text as shown in a message (bounded, control characters escaped).
pub(crate) fn echo(text: &str) -> String {
    crate::names::echo(text, 40)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_in_every_nastran_form() {
        let cases = [
            ("7.+10", 7.0e10),
            ("1.5-1", 0.15),
            ("-.856", -0.856),
            ("8.76E-01", 0.876),
            ("2.D3", 2000.0),
            ("-1.-1", -0.1),
            ("7.+0", 7.0),
            ("1.234567-100", 1.234567e-100),
            ("-9.876543+101", -9.876543e101),
            ("0.", 0.0),
            ("", 0.0),
            ("5", 5.0),
            ("+.5e+2", 50.0),
        ];
        for (text, want) in cases {
            assert_eq!(real(text), Ok(want), "{text}");
        }
        for text in [
            "1 .5", "abc", ".", "-", "1.5E", "1.5+", "1.5x", "1.0e+-3", "--1", "1.+999",
        ] {
            assert!(real(text).is_err(), "{text} must be refused");
        }
    }

    #[test]
    fn integers() {
        assert_eq!(integer("12"), Ok(Some(12)));
        assert_eq!(integer("-3"), Ok(Some(-3)));
        assert_eq!(integer(""), Ok(None));
        for text in ["1.", "1 2", "x", "+", "99999999999999999999"] {
            assert!(integer(text).is_err(), "{text} must be refused");
        }
    }

    #[test]
    fn lines_strip_one_cr_and_refuse_tabs_and_non_ascii() {
        assert_eq!(lines("f", b"a\r\nb\r\r\nc").unwrap(), ["a", "b\r", "c"]);
        assert_eq!(lines("f", b"a\n").unwrap(), ["a"]);
        let e = lines("f.bdf", b"GRID\n1\t2").unwrap_err();
        assert!(e.to_string().starts_with("f.bdf:2: a tab character"), "{e}");
        let e = lines("f.bdf", b"x\n\xe9").unwrap_err();
        assert_eq!(e.to_string(), "f.bdf:2: byte 0xe9 is not ASCII");
    }

    #[test]
    fn continuations_of_the_three_formats_join_in_order() {
        let deck = b"BEGIN BULK\n\
CORD2R   1       0       1.      2.      3.      4.      5.      6.      +\n\
+       7.      8.      9.\n\
CORD2R*  2               0               1.              2.              *\n\
*        3.              4.              5.              6.              *\n\
*        7.              8.              9.\n\
CORD2R,3,0,1.,2.,3.,4.,5.,6.,+C\n\
+C,7.,8.,9.\n\
ENDDATA\n\
GRID 99\n";
        let cards = cards("f", deck).unwrap();
        assert_eq!(cards.len(), 3);
        for c in &cards {
            let texts: Vec<&str> = c.fields.iter().map(|f| f.text.as_str()).collect();
            assert_eq!(c.name, "CORD2R");
            assert_eq!(
                &texts[1..11],
                ["0", "1.", "2.", "3.", "4.", "5.", "6.", "7.", "8.", "9."]
            );
        }
        assert_eq!(cards[1].line, 4);
        assert_eq!(cards[1].fields[9].line, 6);
    }

    #[test]
    fn free_field_large_cards_carry_four_fields_a_line() {
        let c = cards("f", b"GRID*,7,,1.,2.,+\n*,3.,4\n").unwrap();
        let texts: Vec<&str> = c[0].fields.iter().map(|f| f.text.as_str()).collect();
        assert_eq!(texts, ["7", "", "1.", "2.", "3.", "4", "", ""]);
        let e = cards("f", b"GRID,1,,0.,0.,0.,,,,,9.\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f:1: a free-field line of 11 fields: at most 10 (name, 8 data fields, continuation marker)"
        );
    }

    #[test]
    fn sections() {
        // Case control before BEGIN BULK is never read as cards.
        let c = cards(
            "f",
            b"SOL 103\nCEND\nMEFFMASS(GRID=1,ALL)=YES\nbegin  bulk\nGRID,1\n",
        )
        .unwrap();
        assert_eq!(c.len(), 1);
        // No BEGIN BULK and no CEND: all bulk.
        assert_eq!(
            cards("f", b"GRID,1\nGRID,2\nenddata\nGRID,3")
                .unwrap()
                .len(),
            2
        );
        let e = cards("f", b"SOL 103\nCEND\nGRID,1\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f:2: CEND without BEGIN BULK: the file has no bulk data section"
        );
        let e = cards("f", b"BEGIN BULK\n  include 'a.bdf'\n").unwrap_err();
        assert!(
            e.to_string().starts_with("f:2: INCLUDE is not supported"),
            "{e}"
        );
        let e = cards("f", b"BEGIN BULK\n$ c\n+ 1. 2.\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f:3: a continuation line with no card before it"
        );
    }
}
