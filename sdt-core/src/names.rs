//! Names as a user types them: the suggestion for a misspelled one
//! ("did you mean `theta`?"), shared by model files, the macro and the CLI.

/// Edit distance between `a` and `b` with adjacent transpositions counted
/// as one edit (optimal string alignment), on Unicode scalar values.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // rows[i][j]: distance between a[..i] and b[..j]; three rows suffice.
    let mut prev2 = vec![0usize; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0usize; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(prev2[j - 2] + 1);
            }
            cur[j] = d;
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate closest to `name`, if it is close enough to be a typo: at
/// most a third of the name's length in edits (at least one), or equal to
/// it ignoring ASCII case. Ties go to the first candidate.
pub(crate) fn suggest<'a, I>(name: &str, candidates: I) -> Option<&'a str>
where
    I: IntoIterator<Item = &'a str>,
{
    let limit = (name.chars().count() / 3).max(1);
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let d = if c.eq_ignore_ascii_case(name) {
            0
        } else {
            edit_distance(name, c)
        };
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// `"; did you mean `x`?"` when a candidate is close to `name`, else `""`:
/// to append to an "unknown name" message.
pub fn did_you_mean<'a, I>(name: &str, candidates: I) -> String
where
    I: IntoIterator<Item = &'a str>,
{
    match suggest(name, candidates) {
        Some(c) => format!("; did you mean `{c}`?"),
        None => String::new(),
    }
}

/// Longest name a model may use, characters (MODEL_FORMAT.md, "Names"):
/// names become identifiers of the generated C, which `-pedantic` limits.
pub(crate) const MAX_NAME_LEN: usize = 64;

/// C99 keywords (ISO/IEC 9899:1999, 6.4.1).
pub(crate) const C99_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Bool",
    "_Complex",
    "_Imaginary",
];

/// Rust keywords of every edition: strict, reserved and weak (the Rust
/// reference, "Keywords"), and `_`, which is not an identifier.
pub(crate) const RUST_KEYWORDS: &[&str] = &[
    "as",
    "break",
    "const",
    "continue",
    "crate",
    "else",
    "enum",
    "extern",
    "false",
    "fn",
    "for",
    "if",
    "impl",
    "in",
    "let",
    "loop",
    "match",
    "mod",
    "move",
    "mut",
    "pub",
    "ref",
    "return",
    "self",
    "Self",
    "static",
    "struct",
    "super",
    "trait",
    "true",
    "type",
    "unsafe",
    "use",
    "where",
    "while",
    "async",
    "await",
    "dyn",
    "abstract",
    "become",
    "box",
    "do",
    "final",
    "macro",
    "override",
    "priv",
    "typeof",
    "unsized",
    "virtual",
    "yield",
    "try",
    "gen",
    "macro_rules",
    "union",
    "raw",
    "safe",
    "_",
];

/// At most `max` characters of a text the user wrote, for an error message
/// of one line: control characters escaped (`\n`, `\0`), longer texts cut,
/// with their length said.
pub(crate) fn echo(text: &str, max: usize) -> String {
    let n = text.chars().count();
    let shown: String = text
        .chars()
        .take(max)
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect();
    if n > max {
        format!("{shown}... ({n} characters)")
    } else {
        shown
    }
}

/// Why `name` is not a name of a model (`[A-Za-z_][A-Za-z0-9_]*`, at most
/// [`MAX_NAME_LEN`] characters), or `None` when it is one. The reason
/// echoes the name (cut, with control characters escaped).
pub(crate) fn grammar_problem(name: &str) -> Option<String> {
    // Quoted with escapes (a NUL or a newline shows), cut when long.
    let n = name.chars().count();
    let head: String = name.chars().take(40).collect();
    let shown = if n > 40 {
        format!("{head:?}... ({n} characters)")
    } else {
        format!("{head:?}")
    };
    if name.is_empty() {
        return Some("the name is empty".into());
    }
    if n > MAX_NAME_LEN {
        return Some(format!(
            "the name {shown} has {n} characters (at most {MAX_NAME_LEN})"
        ));
    }
    let mut chars = name.chars();
    let first = chars.next().expect("non-empty");
    let bad = if first.is_ascii_alphabetic() || first == '_' {
        chars.find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    } else {
        Some(first)
    };
    bad.map(|c| {
        format!(
            "the name {shown} is not an identifier: {c:?} is not allowed (names match [A-Za-z_][A-Za-z0-9_]*)"
        )
    })
}

/// The languages whose keyword `name` is ("C99", "Rust", "C99 and Rust"), or `None`.
pub(crate) fn keyword_of(name: &str) -> Option<&'static str> {
    match (C99_KEYWORDS.contains(&name), RUST_KEYWORDS.contains(&name)) {
        (true, true) => Some("C99 and Rust"),
        (true, false) => Some("C99"),
        (false, true) => Some("Rust"),
        (false, false) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_name_grammar() {
        assert_eq!(grammar_problem("theta_2"), None);
        assert_eq!(grammar_problem("_x"), None);
        assert_eq!(grammar_problem("").as_deref(), Some("the name is empty"));
        let e = grammar_problem("a\0b").unwrap();
        assert!(e.contains(r#""a\0b""#) && e.contains(r"'\0'"), "{e}");
        let e = grammar_problem("W_B(1)").unwrap();
        assert!(e.contains("'('"), "{e}");
        assert!(grammar_problem("??=").unwrap().contains("'?'"));
        assert!(grammar_problem("1a").unwrap().contains("'1'"));
        let long = "x".repeat(5000);
        let e = grammar_problem(&long).unwrap();
        assert!(e.contains("5000 characters") && e.len() < 200, "{e}");
        assert_eq!(grammar_problem(&"x".repeat(64)), None);
        assert!(grammar_problem(&"x".repeat(65)).is_some());
    }

    #[test]
    fn keywords_of_both_languages() {
        assert_eq!(keyword_of("void"), Some("C99"));
        assert_eq!(keyword_of("fn"), Some("Rust"));
        assert_eq!(keyword_of("while"), Some("C99 and Rust"));
        for k in [
            "int", "_Bool", "restrict", "type", "self", "Self", "_", "yield", "union",
        ] {
            assert!(keyword_of(k).is_some(), "{k}");
        }
        assert_eq!(keyword_of("theta"), None);
    }

    #[test]
    fn echoes_are_cut() {
        assert_eq!(echo("abc", 200), "abc");
        assert_eq!(echo("a\nb\0", 200), "a\\nb\\0");
        let e = echo(&"1 + ".repeat(100), 200);
        assert!(
            e.ends_with("... (400 characters)") && e.chars().count() < 230,
            "{e}"
        );
    }

    #[test]
    fn distances() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("theta", "theta"), 0);
        assert_eq!(edit_distance("thetta", "theta"), 1);
        assert_eq!(edit_distance("thtea", "theta"), 1); // transposition
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn suggestions() {
        let names = ["theta", "m_hub", "sadm1", "sadm2"];
        assert_eq!(suggest("thetta", names), Some("theta"));
        assert_eq!(suggest("M_HUB", names), Some("m_hub"));
        assert_eq!(suggest("sadm3", names), Some("sadm1"));
        assert_eq!(suggest("omega", names), None);
        assert_eq!(suggest("x", ["y"]), Some("y"));
        assert_eq!(
            did_you_mean("thetta", names),
            "; did you mean `theta`?".to_string()
        );
        assert_eq!(did_you_mean("zzz", names), "");
    }
}
