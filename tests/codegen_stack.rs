//! The stack bounds, work-space variants and header documentation of the
//! generated C (generated/c/, kept current by `codegen_generated`).
//!
//! Every bundled model's `.c` is compiled by gcc with `-fstack-usage
//! -fcallgraph-info=su` at `-O0` and at `-O2`; a function's measured use is
//! its frame plus the largest measured use among the functions it calls
//! (the static call graph gcc writes; the kernels are `static` in the same
//! file, calls to the C library count nothing). For every entry point the
//! header's `NAME_..._STACK_BYTES` is asserted at least the measured use at
//! both levels and at most `2 m + 1024` bytes, `m` the larger of the two
//! (the bound holds for any optimisation level, so it is compared with the
//! worst); every `_ws` variant measures under 4096 bytes at both levels
//! and its bound is under 4096 too. A harness checks that each `_ws`
//! variant (its work space filled with garbage first) gives bitwise the
//! results and status of the stack variant.

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::cc::{compile, gcc_available};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The bundled models: one `generated/c/NAME.c` each.
fn models() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("generated/c"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "c"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() >= 6, "bundled models: {names:?}");
    names
}

const ENTRIES: [&str; 10] = [
    "eval",
    "eval_ws",
    "freqresp",
    "freqresp_ws",
    "freqresp_many",
    "freqresp_many_ws",
    "discretize",
    "discretize_ws",
    "eval_sens",
    "eval_sens_ws",
];

fn scratch(name: &str, what: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "sdt-codegen-stack-{}-{name}-{what}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    for ext in ["c", "h"] {
        let file = format!("{name}.{ext}");
        std::fs::copy(root().join("generated/c").join(&file), dir.join(&file)).unwrap();
    }
    dir
}

/// A quoted field `key: "value"` of a line of gcc's `.ci` (VCG) file.
fn field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    let start = line.find(&format!("{key}: \""))? + key.len() + 3;
    let end = line[start..].find('"')? + start;
    Some(&line[start..end])
}

/// The measured stack use of every function of the `.ci` file `text`
/// (by its plain name, clones such as `.constprop.0` under their own):
/// frame plus the largest use among its callees.
fn measured(text: &str) -> HashMap<String, usize> {
    let mut frame: HashMap<String, usize> = HashMap::new();
    let mut names: HashMap<String, String> = HashMap::new();
    let mut edges: HashMap<String, Vec<String>> = HashMap::new();
    for line in text.lines() {
        if line.starts_with("node:") {
            let title = field(line, "title").unwrap().to_string();
            let label = field(line, "label").unwrap_or("");
            let parts: Vec<&str> = label.split("\\n").collect();
            names.insert(title.clone(), parts[0].to_string());
            let bytes = parts
                .iter()
                .find_map(|p| p.strip_suffix(")").and_then(|p| p.split(" bytes (").next()))
                .and_then(|b| b.trim().parse::<usize>().ok());
            frame.insert(title, bytes.unwrap_or(0));
        } else if line.starts_with("edge:") {
            let from = field(line, "sourcename").unwrap().to_string();
            let to = field(line, "targetname").unwrap().to_string();
            edges.entry(from).or_default().push(to);
        }
    }
    fn deepest(
        f: &str,
        frame: &HashMap<String, usize>,
        edges: &HashMap<String, Vec<String>>,
        memo: &mut HashMap<String, usize>,
        depth: usize,
    ) -> usize {
        assert!(depth < 64, "a call cycle through {f}");
        if let Some(v) = memo.get(f) {
            return *v;
        }
        let below = edges
            .get(f)
            .map(|cs| {
                cs.iter()
                    .map(|c| deepest(c, frame, edges, memo, depth + 1))
                    .max()
                    .unwrap_or(0)
            })
            .unwrap_or(0);
        let v = frame.get(f).copied().unwrap_or(0) + below;
        memo.insert(f.to_string(), v);
        v
    }
    let mut memo = HashMap::new();
    let mut out = HashMap::new();
    for (title, name) in &names {
        out.insert(name.clone(), deepest(title, &frame, &edges, &mut memo, 0));
    }
    out
}

/// `#define NAME_X_STACK_BYTES n` of the header, by `x` (lower case).
fn header_bounds(name: &str, header: &str) -> HashMap<String, usize> {
    let prefix = format!("#define {name}_");
    header
        .lines()
        .filter_map(|l| l.strip_prefix(&prefix))
        .filter_map(|l| {
            let (key, value) = l.split_once(' ')?;
            let key = key.strip_suffix("_STACK_BYTES")?;
            Some((key.to_ascii_lowercase(), value.trim().parse().ok()?))
        })
        .collect()
}

fn stack_use(dir: &Path, name: &str, level: &str) -> HashMap<String, usize> {
    compile(
        "gcc",
        dir,
        &[
            level,
            "-fstack-usage",
            "-fcallgraph-info=su",
            "-c",
            &format!("{name}.c"),
            "-o",
            &format!("{name}.o"),
        ],
    );
    measured(&std::fs::read_to_string(dir.join(format!("{name}.ci"))).unwrap())
}

#[test]
fn header_stack_bounds_hold_and_ws_variants_stay_under_4_kb() {
    if !gcc_available() {
        eprintln!("gcc not found: the stack test is skipped");
        return;
    }
    let mut worst_ratio: f64 = 0.0;
    for name in models() {
        let dir = scratch(&name, "su");
        let header = std::fs::read_to_string(dir.join(format!("{name}.h"))).unwrap();
        let bound = header_bounds(&name, &header);
        let o0 = stack_use(&dir, &name, "-O0");
        let o2 = stack_use(&dir, &name, "-O2");
        for entry in ENTRIES {
            let f = format!("{name}_{entry}");
            let b = *bound
                .get(entry)
                .unwrap_or_else(|| panic!("{name}.h: no {f} stack bound"));
            let (m0, m2) = (o0[&f], o2[&f]);
            let m = m0.max(m2);
            eprintln!("{f}: bound {b}, measured -O0 {m0}, -O2 {m2}");
            assert!(
                b >= m0 && b >= m2,
                "{f}: bound {b} below the measured use (-O0 {m0}, -O2 {m2})"
            );
            assert!(
                b <= 2 * m + 1024,
                "{f}: bound {b} loose (-O0 {m0}, -O2 {m2})"
            );
            worst_ratio = worst_ratio.max(b as f64 / m as f64);
            if entry.ends_with("_ws") {
                assert!(m < 4096, "{f}: {m} bytes of stack");
                assert!(b < 4096, "{f}: bound {b}");
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
    eprintln!("largest bound / measured: {worst_ratio:.2}");
}

/// A harness comparing every `_ws` variant (`eval_sens_ws` too: the model
/// and its derivatives) with its stack variant, bitwise,
/// at the nominal point and off it (every parameter at 0.9 of its upper
/// bound plus 0.1 of its lower), with 3 and 20 frequencies (Hessenberg and
/// block-diagonal preparation); the work space is filled with 0xA5 bytes
/// first. Prints one line per comparison that differs, then `done`.
fn harness(name: &str) -> String {
    let p = name;
    format!(
        r#"#include <stdio.h>
#include <string.h>
#include "{p}.h"

static {p}_work_t work;
static {p}_ss_t a, b;
static {p}_ss_t da[{p}_NP], db[{p}_NP];
static double re1[20 * {p}_NY * {p}_NU], im1[20 * {p}_NY * {p}_NU];
static double re2[20 * {p}_NY * {p}_NU], im2[20 * {p}_NY * {p}_NU];

static void same(const char *what, int s1, int s2, const void *x, const void *y, size_t n)
{{
    if (s1 != s2 || memcmp(x, y, n) != 0) {{
        printf("%s differs (status %d, %d)\n", what, s1, s2);
    }}
}}

int main(void)
{{
    {p}_params_t p;
    double w[20];
    int k, point, s1, s2;
    for (k = 0; k < 20; ++k) {{
        w[k] = 0.01 * (k + 1) * (k + 1);
    }}
    for (point = 0; point < 2; ++point) {{
        {p}_params_nominal(&p);
        if (point == 1) {{
            double *v = (double *)&p;
            for (k = 0; k < {p}_NP; ++k) {{
                v[k] = 0.9 * {p}_param_info[k].hi + 0.1 * {p}_param_info[k].lo;
            }}
        }}
        memset(&work, 0xA5, sizeof work);
        memset(&a, 0, sizeof a);
        memset(&b, 0, sizeof b);
        s1 = {p}_eval(&p, &a);
        s2 = {p}_eval_ws(&p, &b, &work.eval);
        same("eval", s1, s2, &a, &b, sizeof a);
        memset(&work, 0xA5, sizeof work);
        s1 = {p}_freqresp(&p, 0.7, (double (*)[{p}_NU])re1, (double (*)[{p}_NU])im1);
        s2 = {p}_freqresp_ws(&p, 0.7, (double (*)[{p}_NU])re2, (double (*)[{p}_NU])im2, &work.freq);
        same("freqresp re", s1, s2, re1, re2, sizeof(double) * {p}_NY * {p}_NU);
        same("freqresp im", s1, s2, im1, im2, sizeof(double) * {p}_NY * {p}_NU);
        for (k = 3; k <= 20; k += 17) {{
            memset(&work, 0xA5, sizeof work);
            s1 = {p}_freqresp_many(&p, w, k, re1, im1);
            s2 = {p}_freqresp_many_ws(&p, w, k, re2, im2, &work.freq);
            same("freqresp_many re", s1, s2, re1, re2, sizeof(double) * k * {p}_NY * {p}_NU);
            same("freqresp_many im", s1, s2, im1, im2, sizeof(double) * k * {p}_NY * {p}_NU);
        }}
        memset(&work, 0xA5, sizeof work);
        s1 = {p}_discretize(&p, 0.01, &a);
        s2 = {p}_discretize_ws(&p, 0.01, &b, &work.discretize);
        same("discretize", s1, s2, &a, &b, sizeof a);
        memset(&work, 0xA5, sizeof work);
        memset(da, 0, sizeof da);
        memset(db, 0, sizeof db);
        s1 = {p}_eval_sens(&p, &a, da);
        s2 = {p}_eval_sens_ws(&p, &b, db, &work.eval_sens);
        same("eval_sens", s1, s2, &a, &b, sizeof a);
        same("eval_sens dout", s1, s2, da, db, sizeof da);
        s1 = {p}_eval_ws(&p, &b, NULL);
        if (s1 != 8) {{
            printf("eval_ws without work space: status %d\n", s1);
        }}
        s1 = {p}_eval_sens_ws(&p, &b, db, NULL);
        if (s1 != 8) {{
            printf("eval_sens_ws without work space: status %d\n", s1);
        }}
    }}
    printf("done\n");
    return 0;
}}
"#
    )
}

#[test]
fn ws_variants_give_bitwise_the_stack_variants_results() {
    if !gcc_available() {
        eprintln!("gcc not found: the work-space test is skipped");
        return;
    }
    // The harness is written in double; the single-precision files are the
    // same code through the token map (their bounds are checked above).
    for name in models().into_iter().filter(|n| !n.ends_with("_f32")) {
        let header = std::fs::read_to_string(root().join(format!("generated/c/{name}.h"))).unwrap();
        if !header.contains(&format!("{name}_param_info[")) {
            // No parameters: the harness reads the parameter table.
            continue;
        }
        let dir = scratch(&name, "ws");
        std::fs::write(dir.join("main.c"), harness(&name)).unwrap();
        compile(
            "gcc",
            &dir,
            &["-O2", "-o", "main", "main.c", &format!("{name}.c"), "-lm"],
        );
        let out = Command::new(dir.join("main")).output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(text, "done\n", "{name}: the _ws variants differ");
        std::fs::remove_dir_all(&dir).ok();
    }
}
