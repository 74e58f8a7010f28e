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

impl Op {
    /// `+` for `-` and back, `*` for `/` and back.
    fn inverse(self) -> Op {
        match self {
            Op::Add => Op::Sub,
            Op::Sub => Op::Add,
            Op::Mul => Op::Div,
            Op::Div => Op::Mul,
        }
    }

    /// Whether it is `-` or `/`.
    fn is_inverse(self) -> bool {
        matches!(self, Op::Sub | Op::Div)
    }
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

/// Deepest nesting accepted (parentheses, function calls, unary signs):
/// with the operator chains built as balanced trees (see [`chain`]) this
/// bounds the height of every parsed tree, hence the recursion of the
/// parser and of every walk over the tree (evaluation, names, drop).
pub const MAX_DEPTH: usize = 64;

/// Longest expression accepted, in characters. With [`MAX_DEPTH`] it bounds
/// the tree: a chain has at most about 2048 terms, a balanced height of 11.
pub const MAX_LENGTH: usize = 4096;

/// The left-to-right chain `t0 op1 t1 op2 t2 ...` of one precedence level
/// (`+ -` or `* /`) as a balanced tree, of height `log2(n)` instead of `n`:
/// a chain of thousands of terms must not make the tree walks recurse once
/// per term. `a op (b op' c)` equals `(a op b) op'' c` when `op'` is `op''`
/// after a `+` or `*` and its inverse after a `-` or `/`; the split keeps
/// chains of up to three terms exactly left to right (longer ones may round
/// differently in the last bit).
fn chain(mut terms: Vec<Expr>, ops: &[Op]) -> Expr {
    debug_assert_eq!(terms.len(), ops.len() + 1);
    fn build(terms: &mut std::vec::Drain<'_, Expr>, ops: &[Op], flip: bool) -> Expr {
        let n = ops.len() + 1;
        if n == 1 {
            return terms.next().expect("one term per operator plus one");
        }
        let m = n.div_ceil(2);
        let join = if flip {
            ops[m - 1].inverse()
        } else {
            ops[m - 1]
        };
        let left = build(terms, &ops[..m - 1], flip);
        let right = build(terms, &ops[m..], flip ^ join.is_inverse());
        Expr::Binary(join, Box::new(left), Box::new(right))
    }
    build(&mut terms.drain(..), ops, false)
}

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

    // sum := product (('+' | '-') product)*, a loop (no recursion per term).
    fn sum(&mut self, depth: usize) -> Result<Expr, ParseError> {
        let mut terms = vec![self.product(depth)?];
        let mut ops = Vec::new();
        loop {
            if self.eat('+') {
                ops.push(Op::Add);
            } else if self.eat('-') {
                ops.push(Op::Sub);
            } else {
                return Ok(chain(terms, &ops));
            }
            terms.push(self.product(depth)?);
        }
    }

    // product := unary (('*' | '/') unary)*, a loop.
    fn product(&mut self, depth: usize) -> Result<Expr, ParseError> {
        let mut factors = vec![self.unary(depth)?];
        let mut ops = Vec::new();
        loop {
            if self.eat('*') {
                ops.push(Op::Mul);
            } else if self.eat('/') {
                ops.push(Op::Div);
            } else {
                return Ok(chain(factors, &ops));
            }
            factors.push(self.unary(depth)?);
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

/// Parses an expression of at most [`MAX_LENGTH`] characters and
/// [`MAX_DEPTH`] levels of nesting.
pub fn parse(text: &str) -> Result<Expr, ParseError> {
    let length = text.chars().count();
    if length > MAX_LENGTH {
        return Err(ParseError {
            offset: text
                .char_indices()
                .nth(MAX_LENGTH)
                .map_or(text.len(), |(i, _)| i),
            reason: format!(
                "the expression is {length} characters long, more than the limit of {MAX_LENGTH}"
            ),
        });
    }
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

    /// Runs `f` on a thread with a 256 KiB stack (a debug build's frames
    /// included): a stack overflow would abort the test process.
    fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
        on_small_stack_of(256 * 1024, f)
    }

    fn on_small_stack_of<T: Send + 'static>(
        bytes: usize,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> T {
        std::thread::Builder::new()
            .stack_size(bytes)
            .spawn(f)
            .unwrap()
            .join()
            .unwrap()
    }

    /// Height of the tree (a leaf is 1), without recursion.
    fn height(e: &Expr) -> usize {
        let mut stack = vec![(e, 1)];
        let mut max = 0;
        while let Some((e, h)) = stack.pop() {
            max = max.max(h);
            match e {
                Expr::Number(_) | Expr::Name(_) => {}
                Expr::Neg(a) | Expr::Pow(a, _) | Expr::Call(_, a) => stack.push((a, h + 1)),
                Expr::Binary(_, a, b) => {
                    stack.push((a, h + 1));
                    stack.push((b, h + 1));
                }
            }
        }
        max
    }

    /// The 4000-term chain of the report (13 KB, which aborted the process)
    /// is refused by its length; the longest accepted chain (2048 terms,
    /// 4095 characters) parses to a tree of height 12 and evaluates to 2048;
    /// 100 000 nested parentheses and long unary-minus chains are refused by
    /// length or depth; all on a 256 KiB stack.
    #[test]
    fn long_and_deep_expressions_are_values_or_errors_never_crashes() {
        on_small_stack(|| {
            let report = vec!["1"; 4000].join(" + ");
            assert_eq!(report.len(), 15_997);
            let e = parse(&report).unwrap_err();
            assert_eq!(
                e.to_string(),
                "the expression is 15997 characters long, more than the limit of 4096 \
                 (at character 4097)"
            );

            let longest = vec!["1"; 2048].join("+");
            assert_eq!(longest.len(), 4095);
            let tree = parse(&longest).unwrap();
            assert_eq!(height(&tree), 12);
            assert_eq!(num(&tree), 2048.0);
            assert_eq!(tree.names(), Vec::<&str>::new());
            drop(tree);

            let minus = format!("{}{}", "1-".repeat(2047), "1");
            assert_eq!(num(&parse(&minus).unwrap()), -2046.0);
            let quotient = format!("{}{}", "2/".repeat(1023), "2");
            assert_eq!(num(&parse(&quotient).unwrap()), 2f64.powi(-1022));

            for deep in [
                format!("{}1{}", "(".repeat(100_000), ")".repeat(100_000)),
                format!("{}1", "-".repeat(100_000)),
            ] {
                let e = parse(&deep).unwrap_err();
                assert!(e.reason.contains("more than the limit of 4096"), "{e}");
            }
            // The error is raised at the 66th level: byte 65, or 65 calls of 5 bytes.
            for (deep, offset) in [
                (format!("{}1{}", "(".repeat(2000), ")".repeat(2000)), 65),
                (format!("{}1", "-".repeat(4000)), 65),
                (format!("{}1", "+-".repeat(2000)), 65),
                (format!("{}1{}", "sqrt(".repeat(600), ")".repeat(600)), 325),
            ] {
                let e = parse(&deep).unwrap_err();
                assert_eq!(e.reason, "expression nested more than 64 levels deep");
                assert_eq!(e.offset, offset, "{e}");
            }
            // The deepest accepted nesting, with a long chain at each level.
            let inner = vec!["2"; 30].join("*");
            let mut deepest = inner.clone();
            for _ in 0..60 {
                deepest = format!("({deepest}-{inner}+1)");
            }
            assert!(deepest.len() < MAX_LENGTH);
            let tree = parse(&deepest).unwrap();
            assert!(height(&tree) < 64 * 8, "{}", height(&tree));
            assert_eq!(num(&tree), 2f64.powi(30) - 60.0 * (2f64.powi(30) - 1.0));
        });
    }

    /// Balanced chains keep the left-to-right meaning of `-` and `/`, and
    /// chains of up to three terms their left-to-right evaluation order.
    #[test]
    fn balanced_chains_mean_what_they_say() {
        assert_eq!(num(&parse("1 - 2 - 3 - 4 + 5 - 6").unwrap()), -9.0);
        assert_eq!(num(&parse("64 / 2 / 4 * 8 / 16 / 2").unwrap()), 2.0);
        assert_eq!(num(&parse("2 * 3 / 4 / 8 * 16 - 1 - 2 + 3").unwrap()), 3.0);
        // Three terms: exactly ((0.1 + 0.2) + 0.3), not 0.1 + (0.2 + 0.3).
        assert_eq!(num(&parse("0.1 + 0.2 + 0.3").unwrap()), (0.1 + 0.2) + 0.3);
        assert_eq!(num(&parse("0.1 * 3 / 7").unwrap()), (0.1 * 3.0) / 7.0);
        let e = parse("a - b - c").unwrap();
        assert_eq!(e.names(), vec!["a", "b", "c"]);
    }

    /// The longest and the deepest accepted expressions through a model
    /// file (validation, evaluation into numbers and into LFTs of a
    /// parameter), on a 1 MiB stack: values, and the same values as written
    /// out by hand.
    #[test]
    fn the_longest_accepted_expressions_evaluate_in_a_model() {
        on_small_stack_of(1024 * 1024, || {
            let chain = vec!["1"; 2048].join("+");
            let with_param = format!("{}+m", vec!["0.001"; 600].join("+"));
            // 30 times `(-`: 60 levels of nesting, 30 negations.
            let mut deep = "m".to_string();
            for _ in 0..30 {
                deep = format!("(-{deep})");
            }
            let text = format!(
                r#"
name = "long_expressions"
[constants]
c = "{chain}"
[params.m]
nominal = 2
range = [1, 3]
[bodies.hub]
kind = "rigid"
mass = "{with_param}"
inertia = [["c / 1024", 0, 0], [0, "{deep}", 0], [0, 0, 2]]
com = [0, 0, 0]
points = {{ B = [0, 0, 0] }}
[base]
body = "hub"
point = "B"
free = true
[[inputs]]
name = "W"
wrench = "hub.B"
[[outputs]]
name = "A"
accel = "hub.B"
"#
            );
            let spec = crate::spec::ModelSpec::from_toml(&text, "long.toml").unwrap();
            let model = crate::assembly::build(&spec, "long.toml", std::path::Path::new("."))
                .unwrap_or_else(|e| panic!("{e}"));
            // Xdd = D^-1 W: mass 0.6 + 2 = 2.6 kg, inertia diag(2, 2, 2) kg m^2.
            let d = model.lft.nominal().unwrap().d().clone();
            for (k, want) in [1.0 / 2.6, 1.0 / 2.6, 1.0 / 2.6, 0.5, 0.5, 0.5]
                .iter()
                .enumerate()
            {
                assert!((d[(k, k)] - want).abs() < 1e-12, "{k}: {}", d[(k, k)]);
            }
        });
    }
}
