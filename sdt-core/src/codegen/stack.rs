//! Stack bounds of generated C, worked out from the C text itself (the
//! model's `.c` and the runtime kernels, `sdt-runtime/c/`), and the
//! rewriting of a function's local `double` arrays into a caller-provided
//! work space.
//!
//! The generated code never recurses and has no variable-length arrays:
//! every local array has a size fixed at generation (an integer, or a
//! work-space macro of `sdt_runtime.h` on integers), so each function's
//! frame is bounded by the sum of its locals (no sharing of slots between
//! the blocks of a function is assumed), 8 bytes per parameter (spilled at
//! `-O0`) and [`FRAME_MARGIN`]. A function's bound is its frame plus the
//! larger of two cases: no call inlined (the largest bound among the
//! functions it calls), and every function that has one call site only
//! inlined, down the call graph (an optimising compiler does so,
//! `-finline-functions-called-once` at `-O1` and above: the locals of the
//! inlined bodies join the caller's frame, which keeps that size during
//! its other calls, distinct bodies sharing their slots as with gcc's
//! default `-fstack-reuse=all`): the largest frame among those bodies plus
//! the largest bound among the functions called out of line from any of
//! them. The call graph is the text's. The C math library's own frames (`tan`,
//! `sqrt`, ...) are not counted.

use std::collections::HashMap;

/// Bytes added to every frame: the return address, the saved frame
/// pointer, the alignment of the frame to 16 bytes and the compiler's
/// spill slots and temporaries. gcc 12 at `-O0` and `-O2` on x86-64 stays
/// within it on every bundled model (tests/codegen_stack.rs).
pub(crate) const FRAME_MARGIN: usize = 96;

/// What sizes a declaration: the macros of the texts seen (object-like
/// and function-like, on integers) and the sizes of their types.
#[derive(Debug, Clone)]
pub(crate) struct Defs {
    macros: HashMap<String, (Option<Vec<String>>, String)>,
    types: HashMap<String, usize>,
}

/// One function definition of a C text.
#[derive(Debug, Clone)]
pub(crate) struct Function {
    pub name: String,
    /// Bytes of its own frame ([`Defs::frame`]); `None` if a local's size
    /// is not known.
    pub frame: Option<usize>,
    /// Identifiers followed by `(` in its body, once per occurrence (the
    /// functions among them are its callees, an occurrence a call site).
    pub calls: Vec<String>,
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(i64),
    Id(String),
    Op(char),
}

fn tokens(expr: &str) -> Option<Vec<Tok>> {
    let b = expr.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() || c == b'\\' {
            i += 1;
        } else if c.is_ascii_digit() {
            let start = i;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            out.push(Tok::Num(expr[start..i].parse().ok()?));
            // integer suffixes (u, l)
            while i < b.len() && matches!(b[i], b'u' | b'U' | b'l' | b'L') {
                i += 1;
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Tok::Id(expr[start..i].to_string()));
        } else if b"+-*/(),".contains(&c) {
            out.push(Tok::Op(c as char));
            i += 1;
        } else {
            return None;
        }
    }
    Some(out)
}

/// Split at the commas outside parentheses, brackets and braces.
fn split_top(s: &str, sep: char) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, c) in s.char_indices() {
        match c {
            '(' | '[' | '{' => depth += 1,
            ')' | ']' | '}' => depth -= 1,
            c if c == sep && depth == 0 => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

fn is_ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

impl Defs {
    /// The C scalar types (LP64: 8-byte pointers and `size_t`).
    pub(crate) fn new() -> Defs {
        let types = [
            ("double", 8),
            ("float", 4),
            ("int", 4),
            ("char", 1),
            ("size_t", 8),
            ("int32_t", 4),
            ("int64_t", 8),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        Defs {
            macros: HashMap::new(),
            types,
        }
    }

    /// A type of `bytes` bytes (the generator's own structs).
    pub(crate) fn set_type(&mut self, name: &str, bytes: usize) {
        self.types.insert(name.to_string(), bytes);
    }

    /// The `#define`s of `text` (with their continuation lines) and its
    /// flat `typedef struct { ... } NAME;` (each member rounded up to 8
    /// bytes).
    pub(crate) fn add(&mut self, text: &str) {
        let mut lines = text.lines();
        while let Some(line) = lines.next() {
            if let Some(rest) = line.strip_prefix("#define ") {
                let mut def = rest.to_string();
                while def.ends_with('\\') {
                    def.pop();
                    match lines.next() {
                        Some(l) => def.push_str(l),
                        None => break,
                    }
                }
                let name_end = def
                    .bytes()
                    .position(|b| !is_ident_byte(b))
                    .unwrap_or(def.len());
                let name = def[..name_end].to_string();
                let after = &def[name_end..];
                if let Some(args) = after.strip_prefix('(') {
                    if let Some(close) = args.find(')') {
                        let params = args[..close]
                            .split(',')
                            .map(|a| a.trim().to_string())
                            .collect();
                        self.macros
                            .insert(name, (Some(params), args[close + 1..].trim().to_string()));
                    }
                } else {
                    self.macros.insert(name, (None, after.trim().to_string()));
                }
            } else if line.trim_end() == "typedef struct {" {
                let mut body = String::new();
                for l in lines.by_ref() {
                    if let Some(name) = l.strip_prefix("} ") {
                        let name = name.trim_end_matches(';').trim();
                        let mut bytes = Some(0usize);
                        for stmt in strip_comments(&body).split(';') {
                            bytes = match (bytes, self.declaration(stmt)) {
                                (Some(b), Some(Some(d))) => Some(b + d),
                                (b, None) => b,
                                _ => None,
                            };
                        }
                        if let Some(b) = bytes {
                            self.types.insert(name.to_string(), b);
                        }
                        break;
                    }
                    body.push_str(l);
                    body.push('\n');
                }
            }
        }
    }

    /// The integer value of a C constant expression of the macros seen.
    pub(crate) fn eval(&self, expr: &str) -> Option<i64> {
        let toks = tokens(expr)?;
        let mut pos = 0;
        let v = self.expr(&toks, &mut pos, &HashMap::new(), 0)?;
        (pos == toks.len()).then_some(v)
    }

    fn expr(
        &self,
        t: &[Tok],
        pos: &mut usize,
        env: &HashMap<String, i64>,
        depth: usize,
    ) -> Option<i64> {
        let mut v = self.term(t, pos, env, depth)?;
        while let Some(Tok::Op(op @ ('+' | '-'))) = t.get(*pos) {
            *pos += 1;
            let r = self.term(t, pos, env, depth)?;
            v = if *op == '+' {
                v.checked_add(r)?
            } else {
                v.checked_sub(r)?
            };
        }
        Some(v)
    }

    fn term(
        &self,
        t: &[Tok],
        pos: &mut usize,
        env: &HashMap<String, i64>,
        depth: usize,
    ) -> Option<i64> {
        let mut v = self.factor(t, pos, env, depth)?;
        while let Some(Tok::Op(op @ ('*' | '/'))) = t.get(*pos) {
            *pos += 1;
            let r = self.factor(t, pos, env, depth)?;
            v = if *op == '*' {
                v.checked_mul(r)?
            } else {
                v.checked_div(r)?
            };
        }
        Some(v)
    }

    fn factor(
        &self,
        t: &[Tok],
        pos: &mut usize,
        env: &HashMap<String, i64>,
        depth: usize,
    ) -> Option<i64> {
        // Macros expand into macros a few levels deep, never recursively.
        if depth > 32 {
            return None;
        }
        let tok = t.get(*pos)?.clone();
        *pos += 1;
        match tok {
            Tok::Num(n) => Some(n),
            Tok::Op('-') => self.factor(t, pos, env, depth).map(|v| -v),
            Tok::Op('(') => {
                let v = self.expr(t, pos, env, depth)?;
                (t.get(*pos) == Some(&Tok::Op(')'))).then(|| *pos += 1)?;
                Some(v)
            }
            Tok::Id(name) => {
                if let Some(v) = env.get(&name) {
                    return Some(*v);
                }
                let (params, body) = self.macros.get(&name)?;
                let inner = |values: HashMap<String, i64>| {
                    let toks = tokens(body)?;
                    let mut p = 0;
                    let v = self.expr(&toks, &mut p, &values, depth + 1)?;
                    (p == toks.len()).then_some(v)
                };
                match params {
                    None => inner(HashMap::new()),
                    Some(params) => {
                        (t.get(*pos) == Some(&Tok::Op('('))).then(|| *pos += 1)?;
                        let mut values = HashMap::new();
                        for (k, param) in params.iter().enumerate() {
                            let v = self.expr(t, pos, env, depth)?;
                            values.insert(param.clone(), v);
                            let want = if k + 1 == params.len() { ')' } else { ',' };
                            (t.get(*pos) == Some(&Tok::Op(want))).then(|| *pos += 1)?;
                        }
                        inner(values)
                    }
                }
            }
            Tok::Op(_) => None,
        }
    }

    /// `Some(bytes)` if `stmt` (without or with its `;`) declares
    /// automatic variables (each rounded up to 8 bytes), `Some(None)` if it
    /// does but a size is not known, `None` if it is not a declaration of
    /// automatic storage (`static` tables live in the data segment).
    pub(crate) fn declaration(&self, stmt: &str) -> Option<Option<usize>> {
        let mut s = stmt.trim().trim_end_matches(';').trim();
        if s.starts_with("static ") || s.starts_with("typedef ") || s.starts_with("extern ") {
            return None;
        }
        while let Some(rest) = s
            .strip_prefix("const ")
            .or_else(|| s.strip_prefix("register "))
        {
            s = rest.trim_start();
        }
        let end = s.bytes().position(|b| !is_ident_byte(b)).unwrap_or(s.len());
        let elem = self.types.get(&s[..end]).copied()?;
        let rest = &s[end..];
        if !(rest.starts_with(' ') || rest.starts_with('*')) {
            return None;
        }
        let mut total = 0usize;
        for d in split_top(rest, ',') {
            let d = split_top(d, '=')[0].trim();
            let d = d.strip_prefix("const ").unwrap_or(d);
            let bytes = if d.starts_with('*') || d.starts_with("(*") {
                Some(8)
            } else {
                let mut n = Some(elem);
                let mut dims = d;
                while let Some(open) = dims.find('[') {
                    let close = match dims[open..].find(']') {
                        Some(c) => open + c,
                        None => return Some(None),
                    };
                    n = match (n, self.eval(&dims[open + 1..close])) {
                        (Some(n), Some(k)) if k >= 0 => n.checked_mul(k as usize),
                        _ => None,
                    };
                    dims = &dims[close + 1..];
                }
                n
            };
            match bytes {
                Some(b) => total += b.div_ceil(8) * 8,
                None => return Some(None),
            }
        }
        Some(Some(total))
    }

    /// The function definitions of `text`: a line at the left margin with
    /// `(` that is not a declaration, continued up to a line `{`; the body
    /// ends at the next line `}`.
    pub(crate) fn functions(&self, text: &str) -> Vec<Function> {
        let text = strip_comments(text);
        let lines: Vec<&str> = text.lines().collect();
        let mut out = Vec::new();
        let mut i = 0;
        while i < lines.len() {
            let l = lines[i];
            let starts = !l.is_empty()
                && !l.starts_with(|c: char| c.is_whitespace() || "#/*}{".contains(c))
                && !l.starts_with("typedef")
                && l.contains('(')
                && !l.trim_end().ends_with(';');
            if !starts {
                i += 1;
                continue;
            }
            let mut sig = String::new();
            let mut j = i;
            while j < lines.len() && lines[j] != "{" && !lines[j].trim_end().ends_with(';') {
                sig.push_str(lines[j]);
                sig.push(' ');
                j += 1;
            }
            if j >= lines.len() || lines[j] != "{" {
                i = j + 1;
                continue;
            }
            let head = sig.split('(').next().unwrap_or("");
            let name = head.rsplit([' ', '*']).next().unwrap_or("").to_string();
            let args = sig
                .find('(')
                .and_then(|o| sig.rfind(')').map(|c| &sig[o + 1..c]))
                .unwrap_or("")
                .trim();
            let nparams = if args.is_empty() || args == "void" {
                0
            } else {
                split_top(args, ',').len()
            };
            let mut k = j + 1;
            let mut frame = Some(8 * nparams + FRAME_MARGIN);
            let mut calls: Vec<String> = Vec::new();
            while k < lines.len() && lines[k] != "}" {
                let t = lines[k].trim();
                // A declaration may continue over lines up to its `;`.
                if self.declaration(t).is_some() {
                    let mut stmt = t.to_string();
                    while !stmt.trim_end().ends_with(';')
                        && k + 1 < lines.len()
                        && lines[k + 1] != "}"
                    {
                        k += 1;
                        stmt.push(' ');
                        stmt.push_str(lines[k].trim());
                    }
                    frame = match (frame, self.declaration(&stmt)) {
                        (Some(f), Some(Some(b))) => Some(f + b),
                        (f, None) => f,
                        _ => None,
                    };
                    collect_calls(&stmt, &mut calls);
                } else {
                    collect_calls(t, &mut calls);
                }
                k += 1;
            }
            calls.retain(|c| *c != name);
            out.push(Function { name, frame, calls });
            i = k + 1;
        }
        out
    }
}

/// The identifiers of `text` followed by `(` (outside comments), once per
/// occurrence.
fn collect_calls(text: &str, calls: &mut Vec<String>) {
    let code = strip_comments(text);
    let b = code.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if is_ident_byte(b[i]) && (i == 0 || !is_ident_byte(b[i - 1])) {
            let start = i;
            while i < b.len() && is_ident_byte(b[i]) {
                i += 1;
            }
            let mut j = i;
            while j < b.len() && b[j] == b' ' {
                j += 1;
            }
            let id = &code[start..i];
            if j < b.len() && b[j] == b'(' && !b[start].is_ascii_digit() {
                calls.push(id.to_string());
            }
        } else {
            i += 1;
        }
    }
}

fn strip_comments(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find("/*") {
        out.push_str(&rest[..open]);
        match rest[open..].find("*/") {
            Some(close) => rest = &rest[open + close + 2..],
            None => return out,
        }
    }
    out.push_str(rest);
    out
}

/// The stack bound (bytes) of every function of `functions` whose frames
/// are all known (the two cases of the module's documentation; callees
/// that are not functions of the list, such as the math library's, count
/// nothing). A call cycle (the generated code has none) leaves its
/// functions out.
pub(crate) fn bounds(functions: &[Function]) -> HashMap<String, usize> {
    let by_name: HashMap<&str, &Function> =
        functions.iter().map(|f| (f.name.as_str(), f)).collect();
    let mut sites: HashMap<&str, usize> = HashMap::new();
    for f in functions {
        for c in &f.calls {
            *sites.entry(c.as_str()).or_default() += 1;
        }
    }
    struct Graph<'a> {
        by_name: HashMap<&'a str, &'a Function>,
        sites: HashMap<&'a str, usize>,
    }
    impl<'a> Graph<'a> {
        /// The distinct callees of `f` that are functions of the list.
        fn callees(&self, f: &'a Function) -> Vec<&'a str> {
            let mut out: Vec<&str> = Vec::new();
            for c in &f.calls {
                if self.by_name.contains_key(c.as_str()) && !out.contains(&c.as_str()) {
                    out.push(c.as_str());
                }
            }
            out
        }
        /// The frame of `name` with the largest of those of the callees it
        /// would absorb by inlining (called from one site only; distinct
        /// inlined bodies share their slots).
        fn inlined(&self, name: &'a str, depth: usize) -> Option<usize> {
            // The text has no recursion; a cycle fails the bound.
            if depth > 64 {
                return None;
            }
            let f = self.by_name.get(name)?;
            let mut largest = 0;
            for c in self.callees(f) {
                if self.sites.get(c) == Some(&1) {
                    largest = largest.max(self.inlined(c, depth + 1)?);
                }
            }
            Some(f.frame? + largest)
        }
        /// The largest bound among the functions called out of line from
        /// `name` when every function of one call site is inlined.
        fn out_of_line(
            &self,
            name: &'a str,
            done: &mut HashMap<String, Option<usize>>,
            active: &mut Vec<&'a str>,
            depth: usize,
        ) -> Option<usize> {
            if depth > 64 {
                return None;
            }
            let f = self.by_name.get(name)?;
            let mut deepest = 0;
            for c in self.callees(f) {
                let b = if self.sites.get(c) == Some(&1) {
                    self.out_of_line(c, done, active, depth + 1)?
                } else {
                    self.bound(c, done, active)?
                };
                deepest = deepest.max(b);
            }
            Some(deepest)
        }
        fn bound(
            &self,
            name: &'a str,
            done: &mut HashMap<String, Option<usize>>,
            active: &mut Vec<&'a str>,
        ) -> Option<usize> {
            if let Some(v) = done.get(name) {
                return *v;
            }
            if active.contains(&name) {
                return None;
            }
            let f = self.by_name.get(name)?;
            active.push(name);
            let mut deepest = Some(0usize);
            for c in self.callees(f) {
                deepest = match (deepest, self.bound(c, done, active)) {
                    (Some(d), Some(b)) => Some(d.max(b)),
                    _ => None,
                };
            }
            let out_of_line = self.out_of_line(name, done, active, 0);
            active.pop();
            let v = (|| {
                let frame = f.frame?;
                let inlined = self.inlined(name, 0)? - frame + out_of_line?;
                Some(frame + deepest?.max(inlined))
            })();
            done.insert(name.to_string(), v);
            v
        }
    }
    let graph = Graph { by_name, sites };
    let mut done = HashMap::new();
    let mut out = HashMap::new();
    for f in functions {
        if let Some(b) = graph.bound(&f.name, &mut done, &mut Vec::new()) {
            out.insert(f.name.clone(), b);
        }
    }
    out
}

/// `text` (one function definition) with every local array of doubles
/// declared alone on its line (`double NAME[N]...;`) turned into a
/// pointer into `work` (a `double *` in scope), and the number of doubles
/// of `work` used. Arrays of sibling blocks share the same place (one
/// block's are dead when the next one's are live); an array whose size is
/// not known stays on the stack.
pub(crate) fn into_workspace(text: &str, defs: &Defs) -> (String, usize) {
    let mut out = String::new();
    let mut next: Vec<usize> = vec![0];
    let mut used = 0usize;
    for line in text.lines() {
        let t = line.trim();
        let indent = &line[..line.len() - line.trim_start().len()];
        if let Some((name, dims)) = double_array(t, defs) {
            let n: usize = dims.iter().product();
            let at = next.last().copied().unwrap_or(0);
            if let Some(top) = next.last_mut() {
                *top += n;
                used = used.max(*top);
            }
            if dims.len() == 1 {
                out.push_str(&format!("{indent}double *restrict {name} = work + {at};\n"));
            } else {
                let tail: String = dims[1..].iter().map(|d| format!("[{d}]")).collect();
                out.push_str(&format!(
                    "{indent}double (*restrict {name}){tail} = (double (*){tail})(work + {at});\n"
                ));
            }
            continue;
        }
        for c in strip_comments(line).chars() {
            match c {
                '{' => next.push(next.last().copied().unwrap_or(0)),
                '}' => {
                    next.pop();
                }
                _ => {}
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    (out, used)
}

/// `double NAME[D1][D2]...;` with every dimension known: the name and the
/// dimensions.
fn double_array(t: &str, defs: &Defs) -> Option<(String, Vec<usize>)> {
    let rest = t.strip_prefix("double ")?.strip_suffix(';')?;
    let open = rest.find('[')?;
    let name = &rest[..open];
    if name.is_empty() || !name.bytes().all(is_ident_byte) {
        return None;
    }
    let mut dims = Vec::new();
    let mut d = &rest[open..];
    while !d.is_empty() {
        let inner = d.strip_prefix('[')?;
        let close = inner.find(']')?;
        let v = defs.eval(&inner[..close])?;
        dims.push(usize::try_from(v).ok().filter(|&v| v > 0)?);
        d = &inner[close + 1..];
    }
    Some((name.to_string(), dims))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn macros_and_declarations() {
        let mut defs = Defs::new();
        defs.add(
            "#define W(n) (3 * (n))\n#define Z(a, b) \\\n    ((a) + (b) + W(a))\n#define K 4\n",
        );
        assert_eq!(defs.eval("Z(2, K)"), Some(12));
        assert_eq!(defs.declaration("double w[K][W(2)];"), Some(Some(192)));
        assert_eq!(defs.declaration("int i, j, k;"), Some(Some(24)));
        assert_eq!(
            defs.declaration("const double a = x[1], *b = &y[2];"),
            Some(Some(16))
        );
        assert_eq!(
            defs.declaration("static const double t[4] = {1, 2, 3, 4};"),
            None
        );
        assert_eq!(defs.declaration("double q[UNKNOWN];"), Some(None));
        assert_eq!(defs.declaration("status = f(x);"), None);
    }

    #[test]
    fn bounds_follow_the_call_graph() {
        let defs = Defs::new();
        let text = "static int leaf(double *x)\n{\n    double t[10];\n    return 0;\n}\n\n\
                    static int once(void)\n{\n    int k;\n    return 1;\n}\n\n\
                    int top(void)\n{\n    double a[100];\n    int s = leaf(a) + once();\n    return s + leaf(a) + (int)tan(1.0);\n}\n";
        let fns = defs.functions(text);
        let b = bounds(&fns);
        let leaf = 8 + 80 + FRAME_MARGIN;
        let once = 8 + FRAME_MARGIN;
        assert_eq!(b["leaf"], leaf);
        assert_eq!(b["once"], once);
        // `once` is called from one site: inlined, its frame stays in
        // top's during the calls of leaf (called twice: not inlined).
        assert_eq!(b["top"], 800 + 8 + FRAME_MARGIN + once + leaf);
        // Inlined or not, `once`'s frame and `deep`'s bound count once.
        let text = "static int deep(void)\n{\n    double t[100];\n    return 0;\n}\n\n\
                    static int once(void)\n{\n    return deep() + deep();\n}\n\n\
                    static int top(void)\n{\n    return once() + deep();\n}\n";
        let b = bounds(&defs.functions(text));
        let deep = 800 + FRAME_MARGIN;
        assert_eq!(b["once"], FRAME_MARGIN + deep);
        assert_eq!(b["top"], 2 * FRAME_MARGIN + deep);
    }

    #[test]
    fn arrays_move_into_the_work_space() {
        let defs = Defs::new();
        let text = "{\n    double d[2];\n    {\n        double l[3][3];\n        double t[4];\n    }\n    {\n        double u[5];\n    }\n    double e[1];\n}\n";
        let (out, used) = into_workspace(text, &defs);
        assert_eq!(used, 2 + 9 + 4);
        assert!(out.contains("double *restrict d = work + 0;"));
        assert!(out.contains("double (*restrict l)[3] = (double (*)[3])(work + 2);"));
        assert!(out.contains("double *restrict t = work + 11;"));
        assert!(out.contains("double *restrict u = work + 2;"));
        assert!(out.contains("double *restrict e = work + 2;"));
    }
}
