//! Identifier rules, in one place: what a name must be to name an item of
//! the generated Rust and C (MODEL_FORMAT.md, "Names"; CODEGEN.md).
//!
//! Every name of a model description follows the grammar
//! `[A-Za-z_][A-Za-z0-9_]*` of at most [`MAX_NAME_LEN`] characters; the
//! names that become identifiers of the generated code (the model name:
//! module, types and C symbols; the parameters: struct fields) must also be
//! no keyword of either language. Validation of a description, the
//! parameters of a model file and the code generators apply these rules,
//! each with its own message.

use super::codegen_error;
use crate::error::Result;

/// Longest name a model may use, characters (MODEL_FORMAT.md, "Names"):
/// names become identifiers of the generated C, which `-pedantic` limits.
pub const MAX_NAME_LEN: usize = 64;

/// C99 keywords (ISO/IEC 9899:1999, 6.4.1).
pub const C99_KEYWORDS: &[&str] = &[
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
pub const RUST_KEYWORDS: &[&str] = &[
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

/// Why `name` is not a name of a model (`[A-Za-z_][A-Za-z0-9_]*`, at most
/// [`MAX_NAME_LEN`] characters), or `None` when it is one. The reason
/// echoes the name (cut, with control characters escaped).
pub fn grammar_problem(name: &str) -> Option<String> {
    // Quoted with escapes (a NUL or a newline shows), cut when long.
    let n = name.chars().count();
    let head: String = name.chars().take(40).collect();
    let shown = if n > 40 {
        format!("{head:?}... ({n} characters)")
    } else {
        format!("{head:?}")
    };
    if n > MAX_NAME_LEN {
        return Some(format!(
            "the name {shown} has {n} characters (at most {MAX_NAME_LEN})"
        ));
    }
    let mut chars = name.chars();
    let Some(first) = chars.next() else {
        return Some("the name is empty".into());
    };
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
pub fn keyword_of(name: &str) -> Option<&'static str> {
    match (C99_KEYWORDS.contains(&name), RUST_KEYWORDS.contains(&name)) {
        (true, true) => Some("C99 and Rust"),
        (true, false) => Some("C99"),
        (false, true) => Some("Rust"),
        (false, false) => None,
    }
}

/// Why a name cannot name an item of the generated code.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Problem {
    /// Not a name of the grammar ([`grammar_problem`]'s reason).
    Grammar(String),
    /// A keyword of the language(s) named ([`keyword_of`]).
    Keyword(&'static str),
}

/// Why `name` cannot name an item of the generated Rust and C (the grammar
/// first, then the keywords), or `None` when it can.
pub fn problem(name: &str) -> Option<Problem> {
    if let Some(reason) = grammar_problem(name) {
        return Some(Problem::Grammar(reason));
    }
    keyword_of(name).map(Problem::Keyword)
}

/// `name` as the generator checks it, `what` naming it in the message (a
/// model built through the API reaches the generator unvalidated).
pub(crate) fn check(name: &str, what: &str) -> Result<()> {
    match problem(name) {
        None => Ok(()),
        Some(Problem::Grammar(reason)) => Err(codegen_error(format!("{what}: {reason}"))),
        Some(Problem::Keyword(language)) => Err(codegen_error(format!(
            "{what} `{name}` is a {language} keyword: it names generated items"
        ))),
    }
}

/// The model name as the generator checks it: an identifier ([`check`])
/// in lower case (CODEGEN.md: `NAME_eval`, `NAME_NX`; the Rust type is its
/// [`camel_case`]).
pub(crate) fn check_model_name(name: &str) -> Result<()> {
    check(name, "model name")?;
    if name.chars().any(|c| c.is_ascii_uppercase()) {
        return Err(codegen_error(format!(
            "model name `{name}` must be a lower-case identifier"
        )));
    }
    Ok(())
}

/// The Rust type name of a model: `sc_two_arrays` -> `ScTwoArrays`.
pub(crate) fn camel_case(name: &str) -> String {
    name.split('_')
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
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
    fn the_generator_checks_names() {
        assert_eq!(problem("theta"), None);
        assert_eq!(problem("int"), Some(Problem::Keyword("C99")));
        assert!(matches!(problem("a-b"), Some(Problem::Grammar(_))));
        let e = check("fn", "parameter name").unwrap_err().to_string();
        assert!(e.contains("parameter name `fn` is a Rust keyword"), "{e}");
        let e = check_model_name("Upper").unwrap_err().to_string();
        assert!(e.contains("must be a lower-case identifier"), "{e}");
        assert!(check_model_name("sc_two_arrays").is_ok());
        assert_eq!(camel_case("sc_two_arrays"), "ScTwoArrays");
        assert_eq!(camel_case("_x__y"), "XY");
    }
}
