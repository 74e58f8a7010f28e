//! The value-expression language of model descriptions (MODEL_FORMAT.md,
//! "Values"): numbers, names of constants and parameters, `+ - * /`, `^`
//! with an integer exponent, parentheses, `pi`, and `sqrt`, `sin`, `cos`,
//! `tan` of constant sub-expressions.

use std::fmt;

/// A parsed expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Number(f64),
    /// A constant or parameter name (or `pi`).
    Name(String),
    /// `-e`.
    Neg(Box<Expr>),
    /// `a op b`.
    Binary(Op, Box<Expr>, Box<Expr>),
    /// `e ^ k`, integer `k`.
    Pow(Box<Expr>, i32),
    /// `f(e)` for a function of a constant argument.
    Call(Func, Box<Expr>),
}

/// A binary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// A function of a constant argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    /// Square root.
    Sqrt,
    /// Sine (rad).
    Sin,
    /// Cosine (rad).
    Cos,
    /// Tangent (rad).
    Tan,
}

impl Func {
    fn from_name(name: &str) -> Option<Func> {
        match name {
            "sqrt" => Some(Func::Sqrt),
            "sin" => Some(Func::Sin),
            "cos" => Some(Func::Cos),
            "tan" => Some(Func::Tan),
            _ => None,
        }
    }

    /// The function applied to a number.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sqrt => x.sqrt(),
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sqrt => "sqrt",
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
        }
    }
}

/// A parse error with the byte offset where it was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// Byte offset in the expression.
    pub offset: usize,
    /// What is wrong.
    pub reason: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (at character {})", self.reason, self.offset + 1)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Number(f64),
    Ident(String),
    Sym(char),
}

fn tokenize(text: &str) -> Result<Vec<(usize, Token)>, ParseError> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i] as char;
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            // Exponent: e or E, optional sign, digits.
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    while j < bytes.len() && bytes[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            let s = &text[start..i];
            let x: f64 = s.parse().map_err(|_| ParseError {
                offset: start,
                reason: format!("`{s}` is not a number"),
            })?;
            out.push((start, Token::Number(x)));
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            out.push((start, Token::Ident(text[start..i].to_string())));
        } else if "+-*/^()".contains(c) {
            out.push((i, Token::Sym(c)));
            i += 1;
        } else {
            // Report the whole (possibly multi-byte) character.
            let ch = text[i..].chars().next().unwrap_or(c);
            return Err(ParseError {
                offset: i,
                reason: format!("unexpected character `{ch}`"),
            });
        }
    }
    Ok(out)
}

struct Parser {
    tokens: Vec<(usize, Token)>,
    pos: usize,
    end: usize,
}

/// Deepest nesting accepted (parentheses, unary minus): keeps recursion bounded.
const MAX_DEPTH: usize = 64;

impl Parser {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos).map(|(_, t)| t)
    }
    fn offset(&self) -> usize {
        self.tokens.get(self.pos).map_or(self.end, |(o, _)| *o)
    }
    fn error<T>(&self, reason: impl Into<String>) -> Result<T, ParseError> {
        Err(ParseError {
            offset: self.offset(),
            reason: reason.into(),
        })
    }
    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Token::Sym(c)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    // sum := product (('+' | '-') product)*
    fn sum(&mut self, depth: usize) -> Result<Expr, ParseError> {
        let mut left = self.product(depth)?;
        loop {
            let op = if self.eat('+') {
                Op::Add
            } else if self.eat('-') {
                Op::Sub
            } else {
                return Ok(left);
            };
            let right = self.product(depth)?;
            left = Expr::Binary(op, Box::new(left), Box::new(right));
        }
    }

    // product := unary (('*' | '/') unary)*
    fn product(&mut self, depth: usize) -> Result<Expr, ParseError> {
        let mut left = self.unary(depth)?;
        loop {
            let op = if self.eat('*') {
                Op::Mul
            } else if self.eat('/') {
                Op::Div
            } else {
                return Ok(left);
            };
            let right = self.unary(depth)?;
            left = Expr::Binary(op, Box::new(left), Box::new(right));
        }
    }

    // unary := '-' unary | '+' unary | power
    fn unary(&mut self, depth: usize) -> Result<Expr, ParseError> {
        if depth > MAX_DEPTH {
            return self.error(format!(
                "expression nested more than {MAX_DEPTH} levels deep"
            ));
        }
        if self.eat('-') {
            return Ok(Expr::Neg(Box::new(self.unary(depth + 1)?)));
        }
        if self.eat('+') {
            return self.unary(depth + 1);
        }
        self.power(depth)
    }

    // power := atom ('^' '-'? integer)?
    fn power(&mut self, depth: usize) -> Result<Expr, ParseError> {
        let base = self.atom(depth)?;
        if !self.eat('^') {
            return Ok(base);
        }
        let negative = self.eat('-');
        match self.peek() {
            Some(Token::Number(x)) if x.fract() == 0.0 && x.abs() <= 64.0 => {
                let k = *x as i32;
                self.pos += 1;
                Ok(Expr::Pow(Box::new(base), if negative { -k } else { k }))
            }
            _ => self.error("`^` needs an integer exponent between -64 and 64"),
        }
    }

    fn atom(&mut self, depth: usize) -> Result<Expr, ParseError> {
        match self.peek().cloned() {
            Some(Token::Number(x)) => {
                self.pos += 1;
                Ok(Expr::Number(x))
            }
            Some(Token::Ident(name)) => {
                self.pos += 1;
                if let Some(f) = Func::from_name(&name) {
                    if !self.eat('(') {
                        return self.error(format!("`{name}` must be followed by `(`"));
                    }
                    let arg = self.sum(depth + 1)?;
                    if !self.eat(')') {
                        return self.error("missing `)`");
                    }
                    return Ok(Expr::Call(f, Box::new(arg)));
                }
                Ok(Expr::Name(name))
            }
            Some(Token::Sym('(')) => {
                self.pos += 1;
                let e = self.sum(depth + 1)?;
                if !self.eat(')') {
                    return self.error("missing `)`");
                }
                Ok(e)
            }
            Some(Token::Sym(c)) => self.error(format!("unexpected `{c}`")),
            None => self.error("unexpected end of expression"),
        }
    }
}

/// Parses an expression.
pub fn parse(text: &str) -> Result<Expr, ParseError> {
    let tokens = tokenize(text)?;
    if tokens.is_empty() {
        return Err(ParseError {
            offset: 0,
            reason: "empty expression".into(),
        });
    }
    let mut p = Parser {
        tokens,
        pos: 0,
        end: text.len(),
    };
    let e = p.sum(0)?;
    if p.pos != p.tokens.len() {
        return p.error("unexpected text after the expression");
    }
    Ok(e)
}

impl Expr {
    /// Names used (constants and parameters, not `pi`), in order of appearance.
    pub fn names(&self) -> Vec<&str> {
        let mut out = Vec::new();
        self.collect_names(&mut out);
        out
    }

    fn collect_names<'a>(&'a self, out: &mut Vec<&'a str>) {
        match self {
            Expr::Number(_) => {}
            Expr::Name(n) if n == "pi" => {}
            Expr::Name(n) => out.push(n),
            Expr::Neg(e) | Expr::Pow(e, _) | Expr::Call(_, e) => e.collect_names(out),
            Expr::Binary(_, a, b) => {
                a.collect_names(out);
                b.collect_names(out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(e: &Expr) -> f64 {
        match e {
            Expr::Number(x) => *x,
            Expr::Name(n) if n == "pi" => std::f64::consts::PI,
            Expr::Name(_) => f64::NAN,
            Expr::Neg(e) => -num(e),
            Expr::Binary(op, a, b) => {
                let (a, b) = (num(a), num(b));
                match op {
                    Op::Add => a + b,
                    Op::Sub => a - b,
                    Op::Mul => a * b,
                    Op::Div => a / b,
                }
            }
            Expr::Pow(e, k) => num(e).powi(*k),
            Expr::Call(f, e) => f.apply(num(e)),
        }
    }

    #[test]
    fn precedence_and_functions() {
        assert_eq!(num(&parse("1 + 2 * 3").unwrap()), 7.0);
        assert_eq!(num(&parse("(1 + 2) * 3").unwrap()), 9.0);
        assert_eq!(num(&parse("-2^2").unwrap()), -4.0);
        assert_eq!(num(&parse("2^-1").unwrap()), 0.5);
        assert_eq!(num(&parse("8 / 2 / 2").unwrap()), 2.0);
        assert_eq!(num(&parse("1 - 2 - 3").unwrap()), -4.0);
        assert!((num(&parse("sqrt(2) * cos(pi / 3)").unwrap()) - 2f64.sqrt() * 0.5).abs() < 1e-15);
        assert_eq!(num(&parse("1.5e3 + .5").unwrap()), 1500.5);
        assert_eq!(
            parse("m_hub * 2 + theta").unwrap().names(),
            vec!["m_hub", "theta"]
        );
    }

    #[test]
    fn errors_point_at_the_place() {
        for (text, offset) in [
            ("1 +", 3),
            ("(1 + 2", 6),
            ("2 ^ x", 4),
            ("3 $ 4", 2),
            ("", 0),
            ("1 2", 2),
            ("sin 2", 4),
            ("2^1.5", 2),
        ] {
            let e = parse(text).unwrap_err();
            assert_eq!(e.offset, offset, "{text}: {e}");
        }
        assert!(parse(&"(".repeat(200)).is_err());
        assert!(parse(&"-".repeat(200)).is_err());
    }
}
