//! Tokens to a JSON-like tree that keeps the span of every value and key.
//!
//! The parser splits entries on top-level commas before reading them, so one
//! bad entry does not hide the others: every lexical and structural error of
//! an invocation is collected.

use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};

/// A value with the spans of its first and last tokens.
#[derive(Debug, Clone)]
pub struct Node {
    pub kind: Kind,
    pub first: Span,
    pub last: Span,
    /// The names written as bare tokens in the value (`hub.A1`,
    /// `m_hub * 2`), each with its span: an error about one of them points
    /// at it.
    pub names: Vec<(String, Span)>,
}

/// What a value is.
#[derive(Debug, Clone)]
pub enum Kind {
    /// `{ key = value, ... }`, in order.
    Table(Vec<Entry>),
    /// `[ value, ... ]`.
    Array(Vec<Node>),
    /// An integer literal (kept as digits, for `u32` fields), maybe negated.
    Int(String),
    /// A floating-point literal, maybe negated.
    Float(f64),
    /// A string literal, a bare name, a dotted `body.point` or an expression written as tokens.
    Str(String),
    /// `true` or `false`.
    Bool(bool),
}

/// `key = value` or `key: value`.
#[derive(Debug, Clone)]
pub struct Entry {
    pub key: String,
    pub key_span: Span,
    pub value: Node,
}

/// An error at a range of tokens.
#[derive(Debug, Clone)]
pub struct SpanError {
    pub first: Span,
    pub last: Span,
    pub message: String,
}

impl SpanError {
    pub fn at(first: Span, last: Span, message: impl Into<String>) -> Self {
        SpanError {
            first,
            last,
            message: message.into(),
        }
    }

    pub fn to_syn(&self) -> syn::Error {
        // `new_spanned` takes the first and the last token's spans: the
        // compiler then underlines the whole range.
        let a = proc_macro2::Ident::new("a", self.first);
        let b = proc_macro2::Ident::new("b", self.last);
        syn::Error::new_spanned(quote::quote!(#a #b), &self.message)
    }
}

fn span_range(tokens: &[TokenTree]) -> (Span, Span) {
    match (tokens.first(), tokens.last()) {
        (Some(f), Some(l)) => (f.span(), l.span()),
        _ => (Span::call_site(), Span::call_site()),
    }
}

fn is_punct(t: &TokenTree, c: char) -> bool {
    matches!(t, TokenTree::Punct(p) if p.as_char() == c)
}

/// Splits on top-level `,` (groups are single tokens); empty pieces are
/// dropped only at the end (a trailing comma).
fn split_commas(stream: TokenStream) -> Vec<(Vec<TokenTree>, Option<Span>)> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for t in stream {
        if is_punct(&t, ',') {
            out.push((std::mem::take(&mut cur), Some(t.span())));
        } else {
            cur.push(t);
        }
    }
    if !cur.is_empty() {
        out.push((cur, None));
    }
    out
}

/// Parses the entries of a table (the contents of `{ ... }`, or the macro input).
pub fn parse_table(stream: TokenStream, errors: &mut Vec<SpanError>) -> Vec<Entry> {
    let mut entries: Vec<Entry> = Vec::new();
    for (tokens, comma) in split_commas(stream) {
        if tokens.is_empty() {
            let s = comma.unwrap_or_else(Span::call_site);
            errors.push(SpanError::at(
                s,
                s,
                "unexpected `,`: expected `key = value`",
            ));
            continue;
        }
        let Some(entry) = parse_entry(&tokens, errors) else {
            continue;
        };
        if entries.iter().any(|e| e.key == entry.key) {
            errors.push(SpanError::at(
                entry.key_span,
                entry.key_span,
                format!("`{}` is defined twice in this table", entry.key),
            ));
            continue;
        }
        entries.push(entry);
    }
    entries
}

fn parse_entry(tokens: &[TokenTree], errors: &mut Vec<SpanError>) -> Option<Entry> {
    let (first, last) = span_range(tokens);
    let key = match &tokens[0] {
        TokenTree::Ident(i) => {
            let s = i.to_string();
            s.strip_prefix("r#").map(str::to_string).unwrap_or(s)
        }
        TokenTree::Literal(l) => match syn::parse_str::<syn::LitStr>(&l.to_string()) {
            Ok(s) => s.value(),
            Err(_) => {
                errors.push(SpanError::at(
                    first,
                    first,
                    format!("expected a key (a name or a string), found `{l}`"),
                ));
                return None;
            }
        },
        other => {
            errors.push(SpanError::at(
                first,
                first,
                format!("expected a key (a name or a string), found `{other}`"),
            ));
            return None;
        }
    };
    let key_span = tokens[0].span();
    match tokens.get(1) {
        Some(t) if is_punct(t, '=') || is_punct(t, ':') => {}
        Some(t) => {
            errors.push(SpanError::at(
                t.span(),
                last,
                format!(
                    "expected `=` or `:` after `{key}` (entries are `key = value` or `key: {{ ... }}`, separated by commas)"
                ),
            ));
            return None;
        }
        None => {
            errors.push(SpanError::at(
                key_span,
                key_span,
                format!("`{key}` has no value: write `{key} = value`"),
            ));
            return None;
        }
    }
    let rest = &tokens[2..];
    if rest.is_empty() {
        errors.push(SpanError::at(
            tokens[1].span(),
            tokens[1].span(),
            format!("`{key}` has no value after `{}`", tokens[1]),
        ));
        return None;
    }
    let value = parse_value(rest, errors)?;
    Some(Entry {
        key,
        key_span,
        value,
    })
}

/// A number literal: integer digits or a float, refusing suffixes.
fn number(lit: &proc_macro2::Literal, negated: bool) -> Result<Kind, String> {
    let text = lit.to_string();
    let neg = if negated { "-" } else { "" };
    match syn::parse_str::<syn::Lit>(&text) {
        Ok(syn::Lit::Int(i)) => {
            if !i.suffix().is_empty() {
                return Err(format!(
                    "cannot read the number `{text}`: numbers take no suffix (SI units throughout)"
                ));
            }
            let digits = i.base10_digits();
            if digits.parse::<u64>().is_err() {
                return Err(format!("cannot read the number `{text}`: too large"));
            }
            Ok(Kind::Int(format!("{neg}{digits}")))
        }
        Ok(syn::Lit::Float(f)) => {
            if !f.suffix().is_empty() {
                return Err(format!(
                    "cannot read the number `{text}`: numbers take no suffix (SI units throughout)"
                ));
            }
            match f.base10_digits().parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(Kind::Float(if negated { -x } else { x })),
                _ => Err(format!("cannot read the number `{text}`: not a finite number")),
            }
        }
        Ok(syn::Lit::Str(s)) if !negated => Ok(Kind::Str(s.value())),
        _ => Err(format!(
            "cannot read `{neg}{text}`: expected a number, a string, a name, `{{ ... }}` or `[ ... ]`"
        )),
    }
}

/// The identifiers among `tokens` (inside parentheses too), with their spans.
fn bare_names(tokens: &[TokenTree]) -> Vec<(String, Span)> {
    let mut out = Vec::new();
    for t in tokens {
        match t {
            TokenTree::Ident(i) => out.push((i.to_string(), i.span())),
            TokenTree::Group(g) => {
                let inner: Vec<TokenTree> = g.stream().into_iter().collect();
                out.extend(bare_names(&inner));
            }
            _ => {}
        }
    }
    out
}

/// Tokens allowed in an expression written without quotes.
fn expression_text(tokens: &[TokenTree]) -> Option<String> {
    let mut out = String::new();
    for t in tokens {
        let piece = match t {
            TokenTree::Ident(i) => i.to_string(),
            TokenTree::Literal(l) => match number(l, false) {
                Ok(Kind::Int(d)) => d,
                Ok(Kind::Float(x)) => format!("{x:?}"),
                _ => return None,
            },
            TokenTree::Punct(p) if "+-*/^".contains(p.as_char()) => p.as_char().to_string(),
            TokenTree::Group(g) if g.delimiter() == Delimiter::Parenthesis => {
                let inner: Vec<TokenTree> = g.stream().into_iter().collect();
                format!("({})", expression_text(&inner)?)
            }
            _ => return None,
        };
        if !out.is_empty() {
            out.push(' ');
        }
        out.push_str(&piece);
    }
    Some(out)
}

/// `body.point` (or any dotted names).
fn dotted(tokens: &[TokenTree]) -> Option<String> {
    if tokens.len() < 3 || tokens.len().is_multiple_of(2) {
        return None;
    }
    let mut out = String::new();
    for (k, t) in tokens.iter().enumerate() {
        match t {
            TokenTree::Ident(i) if k % 2 == 0 => out.push_str(&i.to_string()),
            TokenTree::Punct(p) if k % 2 == 1 && p.as_char() == '.' => out.push('.'),
            _ => return None,
        }
    }
    Some(out)
}

/// Parses one value (a non-empty token slice).
pub fn parse_value(tokens: &[TokenTree], errors: &mut Vec<SpanError>) -> Option<Node> {
    let (first, last) = span_range(tokens);
    let node = |kind| {
        Some(Node {
            kind,
            first,
            last,
            names: Vec::new(),
        })
    };
    let with_names = |kind| {
        Some(Node {
            kind,
            first,
            last,
            names: bare_names(tokens),
        })
    };
    match tokens {
        [TokenTree::Group(g)] if g.delimiter() == Delimiter::Brace => {
            node(Kind::Table(parse_table(g.stream(), errors)))
        }
        [TokenTree::Group(g)] if g.delimiter() == Delimiter::Bracket => {
            let mut items = Vec::new();
            let mut ok = true;
            for (piece, comma) in split_commas(g.stream()) {
                if piece.is_empty() {
                    let s = comma.unwrap_or_else(Span::call_site);
                    errors.push(SpanError::at(s, s, "unexpected `,`: expected a value"));
                    ok = false;
                    continue;
                }
                match parse_value(&piece, errors) {
                    Some(v) => items.push(v),
                    None => ok = false,
                }
            }
            if ok {
                node(Kind::Array(items))
            } else {
                None
            }
        }
        [TokenTree::Literal(l)] => match number(l, false) {
            Ok(k) => node(k),
            Err(e) => {
                errors.push(SpanError::at(first, last, e));
                None
            }
        },
        [TokenTree::Punct(p), TokenTree::Literal(l)] if p.as_char() == '-' => {
            match number(l, true) {
                Ok(k) => node(k),
                Err(e) => {
                    errors.push(SpanError::at(first, last, e));
                    None
                }
            }
        }
        [TokenTree::Ident(i)] if i == "true" || i == "false" => node(Kind::Bool(i == "true")),
        [TokenTree::Ident(i)] => with_names(Kind::Str(i.to_string())),
        _ => {
            if let Some(s) = dotted(tokens) {
                return with_names(Kind::Str(s));
            }
            if let Some(s) = expression_text(tokens) {
                return with_names(Kind::Str(s));
            }
            // A complete value followed by more tokens: a missing comma.
            let complete = match &tokens[0] {
                TokenTree::Group(g) => g.delimiter() != Delimiter::Parenthesis,
                TokenTree::Literal(l) => l.to_string().starts_with('"'),
                _ => false,
            };
            if complete && tokens.len() > 1 {
                let next = tokens[1].span();
                errors.push(SpanError::at(
                    next,
                    next,
                    format!("expected `,` before `{}`", tokens[1]),
                ));
                return None;
            }
            // `1.2.3`, `1e`, `0x`: digits and dots that make no number.
            if matches!(tokens[0], TokenTree::Literal(_))
                && tokens
                    .iter()
                    .all(|t| matches!(t, TokenTree::Literal(_)) || is_punct(t, '.'))
            {
                let text: String = tokens.iter().map(|t| t.to_string()).collect();
                errors.push(SpanError::at(
                    first,
                    last,
                    format!("cannot read the number `{text}`"),
                ));
                return None;
            }
            // Point at the first token that is not part of a value.
            let bad = tokens
                .iter()
                .find(|t| expression_text(std::slice::from_ref(t)).is_none())
                .map_or(first, TokenTree::span);
            let text: String = tokens
                .iter()
                .map(|t| t.to_string())
                .collect::<Vec<_>>()
                .join(" ");
            errors.push(SpanError::at(
                bad,
                bad,
                format!(
                    "cannot read `{text}`: expected a number, a string, a name, an expression over names (+ - * / ^ and parentheses), `body.point`, `{{ ... }}` or `[ ... ]` (missing comma?)"
                ),
            ));
            None
        }
    }
}
