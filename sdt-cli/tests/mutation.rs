//! Mutation test of the command line: at least 500 mutated model files
//! (deleted keys, wrong types, NaN, inf, 1e308, huge arrays, deep nesting,
//! duplicate keys, cycles, bad ranges, misspelt names, long expressions,
//! binary garbage, truncated and empty files), each through every command.
//!
//! Most runs are in-process ([`sdt_cli::run`], the library behind the
//! binary) on worker threads under `catch_unwind` and a watchdog; a sample
//! goes through the binary with a time limit. Every run must end with exit
//! 0, 1 or 2, no panic, no signal, no hang; an exit-2 run prints only
//! `error:` (and `warning:`) lines, and every error names the file.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use toml::Value;

use common::models_dir;

/// Mutated files in all (at least 500, CLI acceptance).
const FILES: usize = 520;
/// Binary runs (a sample of files and commands).
const BINARY_RUNS: usize = 40;
/// A run longer than this is a hang. Generous: the test profile builds
/// sdt-core unoptimised and CI has two cores.
const TIME_LIMIT: Duration = Duration::from_secs(20);

/// One step along a path into a TOML document.
#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

/// Paths of every value in `v` (not the root), parents before children.
fn paths(v: &Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                prefix.push(Step::Key(k.clone()));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Step::Index(i));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match (s, cur) {
            (Step::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn remove(v: &mut Value, path: &[Step]) {
    let Some((last, parent)) = path.split_last() else {
        return;
    };
    match (last, at(v, parent)) {
        (Step::Key(k), Some(Value::Table(t))) => {
            t.remove(k);
        }
        (Step::Index(i), Some(Value::Array(a))) if *i < a.len() => {
            a.remove(*i);
        }
        _ => {}
    }
}

/// Names defined in the model (bodies, joints, parameters, points) to
/// misspell or to point references at.
fn names(v: &Value) -> Vec<String> {
    let mut out = Vec::new();
    if let Value::Table(t) = v {
        for section in ["bodies", "joints", "params", "constants"] {
            if let Some(Value::Table(s)) = t.get(section) {
                out.extend(s.keys().cloned());
            }
        }
        if let Some(Value::Table(bodies)) = t.get("bodies") {
            for (b, body) in bodies {
                if let Some(Value::Table(points)) = body.get("points") {
                    out.extend(points.keys().map(|p| format!("{b}.{p}")));
                }
            }
        }
    }
    out
}

const BAD_NUMBERS: [f64; 10] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e308,
    -1e308,
    1e200,
    1e-300,
    0.0,
    -1.0,
    -0.0,
];

const BAD_STRINGS: [&str; 12] = [
    "",
    "theta * 2",
    "1 / 0",
    "sqrt(-1)",
    "pi +",
    "((((",
    "nosuch",
    "hub.nowhere",
    "x.y.z",
    "\u{0}",
    "??=",
    "W_B(1)",
];

/// One structural mutation of the document.
fn mutate_tree(doc: &mut Value, rng: &mut StdRng) {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return;
    }
    let path = all[rng.gen_range(0..all.len())].clone();
    let names = names(doc);
    let Some(target) = at(doc, &path) else {
        return;
    };
    match rng.gen_range(0..12) {
        0 | 1 => {
            remove(doc, &path);
        }
        2 => {
            *target = match rng.gen_range(0..5) {
                0 => Value::String("abc".into()),
                1 => Value::Boolean(true),
                2 => Value::Table(Default::default()),
                3 => Value::Array(Vec::new()),
                _ => Value::Integer(rng.gen_range(-3..4)),
            }
        }
        3 | 4 => *target = Value::Float(BAD_NUMBERS[rng.gen_range(0..BAD_NUMBERS.len())]),
        5 => {
            let n = [7, 1000, 100_000][rng.gen_range(0..3)];
            *target = Value::Array(vec![Value::Float(1.0); n]);
        }
        6 => *target = Value::String(BAD_STRINGS[rng.gen_range(0..BAD_STRINGS.len())].into()),
        7 if !names.is_empty() => {
            // A reference to another name, or a misspelt one: cycles,
            // self-references, unknown names.
            let name = &names[rng.gen_range(0..names.len())];
            *target = Value::String(if rng.gen_bool(0.5) {
                name.clone()
            } else {
                format!("{name}x")
            });
        }
        8 => {
            // Scale a number: moves points off the closure, masses negative,
            // ranges reversed.
            if let Value::Float(x) = target {
                *x *= [-1.0, 0.5, 2.0, 1e6, -1e-6][rng.gen_range(0..5)];
            } else if let Value::Integer(k) = target {
                *k = -*k;
            }
        }
        9 => {
            // A long expression.
            let terms = [10, 4000][rng.gen_range(0..2)];
            *target = Value::String(vec!["1"; terms].join(" + "));
        }
        10 => {
            // A range reversed or empty, a percent out of bounds.
            *target = Value::Array(vec![Value::Float(1.0), Value::Float(-1.0)]);
        }
        _ => {
            // The value of another key.
            let other = all[rng.gen_range(0..all.len())].clone();
            let mut copy = doc.clone();
            if let Some(v) = at(&mut copy, &other) {
                let v = v.clone();
                if let Some(t) = at(doc, &path) {
                    *t = v;
                }
            }
        }
    }
}

/// A mild mutation: one number scaled by a factor in [0.5, 2], so that
/// most such models stay valid and the runs reach the assembly and the
/// analyses, not only the validation.
fn mutate_mildly(doc: &mut Value, rng: &mut StdRng) {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    let numbers: Vec<&Vec<Step>> = all
        .iter()
        .filter(|p| {
            let mut copy = doc.clone();
            matches!(at(&mut copy, p), Some(Value::Float(_) | Value::Integer(_)))
        })
        .collect();
    if numbers.is_empty() {
        return;
    }
    let path = numbers[rng.gen_range(0..numbers.len())].clone();
    let factor = rng.gen_range(0.5..2.0);
    match at(doc, &path) {
        Some(Value::Float(x)) => *x *= factor,
        Some(v @ Value::Integer(_)) => {
            if let Value::Integer(k) = *v {
                *v = Value::Float(k as f64 * factor);
            }
        }
        _ => {}
    }
}

/// One textual mutation (what a tree cannot express).
fn mutate_text(text: &str, rng: &mut StdRng) -> Vec<u8> {
    let lines: Vec<&str> = text.lines().collect();
    match rng.gen_range(0..7) {
        0 => Vec::new(),
        1 => (0..rng.gen_range(1..4000))
            .map(|_| rng.gen::<u8>())
            .collect(),
        2 => {
            // Truncated anywhere (possibly inside a UTF-8 sequence).
            let cut = rng.gen_range(0..text.len().max(1));
            text.as_bytes()[..cut].to_vec()
        }
        3 => {
            // A duplicated key line.
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            if let Some(k) = (0..out.len()).find(|&k| out[k].contains(" = ") && rng.gen_bool(0.2)) {
                let line = out[k].clone();
                out.insert(k + 1, line);
            }
            out.join("\n").into_bytes()
        }
        4 => {
            // Deep nesting in place of a value.
            let depth = [100, 10_000][rng.gen_range(0..2)];
            let deep = format!("{}1{}", "[".repeat(depth), "]".repeat(depth));
            let mut out = String::new();
            let mut done = false;
            for l in &lines {
                if !done && l.contains(" = ") && rng.gen_bool(0.3) {
                    let key = l.split(" = ").next().unwrap_or("x");
                    out.push_str(&format!("{key} = {deep}\n"));
                    done = true;
                } else {
                    out.push_str(l);
                    out.push('\n');
                }
            }
            out.into_bytes()
        }
        5 => {
            // Random bytes spliced in.
            let mut bytes = text.as_bytes().to_vec();
            for _ in 0..rng.gen_range(1..8) {
                let k = rng.gen_range(0..bytes.len().max(1));
                if k < bytes.len() {
                    bytes[k] = rng.gen();
                }
            }
            bytes
        }
        _ => {
            // Lines swapped.
            let mut out: Vec<&str> = lines.clone();
            if out.len() > 2 {
                let (a, b) = (rng.gen_range(0..out.len()), rng.gen_range(0..out.len()));
                out.swap(a, b);
            }
            out.join("\n").into_bytes()
        }
    }
}

/// The mutated files, written to `dir`; a few as JSON.
fn mutated_files(dir: &Path) -> Vec<PathBuf> {
    let mut sources: Vec<PathBuf> = std::fs::read_dir(models_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    sources.sort();
    let mut rng = StdRng::seed_from_u64(9);
    let mut files = Vec::new();
    for k in 0..FILES {
        let source = &sources[k % sources.len()];
        let text = std::fs::read_to_string(source).unwrap();
        let doc: Value = toml::from_str(&text).unwrap();
        let stem = source.file_stem().unwrap().to_string_lossy();
        let (bytes, ext) = if rng.gen_bool(0.25) {
            (mutate_text(&text, &mut rng), "toml")
        } else if rng.gen_bool(0.3) && !["chaser_arm", "sc_ten_mode_arrays"].contains(&&*stem) {
            // (The two largest models, valid, cost seconds per command in
            // the unoptimised test build: they get the fatal mutations only.)
            let mut doc = doc.clone();
            mutate_mildly(&mut doc, &mut rng);
            (toml::to_string(&doc).unwrap().into_bytes(), "toml")
        } else {
            let mut doc = doc.clone();
            for _ in 0..rng.gen_range(1..4) {
                mutate_tree(&mut doc, &mut rng);
            }
            if rng.gen_bool(0.1) {
                // serde_json writes NaN and inf as null.
                (serde_json::to_vec(&doc).unwrap(), "json")
            } else {
                match toml::to_string(&doc) {
                    Ok(t) => (t.into_bytes(), "toml"),
                    Err(_) => (mutate_text(&text, &mut rng), "toml"),
                }
            }
        };
        let path = dir.join(format!("m{k:03}_{stem}.{ext}"));
        std::fs::write(&path, bytes).unwrap();
        files.push(path);
    }
    files
}

/// The argument lists of every command on `model` (outputs under `out`).
fn commands(model: &Path, out: &Path, rng: &mut StdRng) -> Vec<Vec<String>> {
    let m = model.display().to_string();
    let svg = out.join("bode.svg").display().to_string();
    let dir = out.join("code").display().to_string();
    let set = format!(
        "{}={}",
        ["theta", "m_hub", "nosuch"][rng.gen_range(0..3)],
        [0.3, -1e9, 1e300, 0.0][rng.gen_range(0..4)]
    );
    let lists: Vec<Vec<&str>> = vec![
        vec!["check", &m, "--json"],
        vec!["info", &m],
        vec!["eval", &m, "--json"],
        vec!["dcgain", &m],
        vec!["poles", &m, "--minreal"],
        vec!["freqresp", &m, "--w", "0.5,3"],
        vec!["bode", &m, "--svg", &svg, "--wrange", "0.1:10:20"],
        vec!["lft", &m, "--json"],
        vec!["codegen", &m, "--lang", "c", "--out", &dir],
        vec!["codegen", &m, "--lang", "rust", "--out", &dir],
        vec!["eval", &m, "--set", &set, "--invert", "1"],
    ];
    lists
        .into_iter()
        .map(|l| l.into_iter().map(str::to_string).collect())
        .collect()
}

/// What is wrong with a run's report, if anything.
fn judge(model: &Path, status: Option<i32>, stderr: &str) -> Option<String> {
    let m = model.display().to_string();
    match status {
        Some(0..=2) => {}
        other => return Some(format!("exit {other:?}")),
    }
    if stderr.contains("panicked") || stderr.contains("internal") {
        return Some(format!("panic or internal error: {stderr}"));
    }
    if status == Some(2) {
        let errors: Vec<&str> = stderr
            .lines()
            .filter(|l| !l.starts_with("warning: "))
            .collect();
        if errors.is_empty() {
            return Some("exit 2 with no error line".into());
        }
        for line in errors {
            if !line.starts_with(&format!("error: {m}")) {
                return Some(format!(
                    "error line does not start with `error: {m}`: {line}"
                ));
            }
        }
    }
    None
}

struct Job {
    args: Vec<String>,
    model: PathBuf,
}

/// What a worker runs: the job's index and when it started.
type Slot = Option<(usize, Instant)>;

/// Worker threads over a shared list of jobs.
struct Pool {
    jobs: Arc<Vec<Job>>,
    next: Arc<AtomicUsize>,
    /// Per worker: the job it runs and since when (`None` when idle,
    /// finished or abandoned).
    slots: Arc<Mutex<Vec<Slot>>>,
    failures: Arc<Mutex<Vec<String>>>,
    done: Arc<AtomicUsize>,
    /// Runs that ended with exit 0, 1 and 2.
    statuses: Arc<[AtomicUsize; 3]>,
    /// The slowest runs: seconds and the command line.
    slowest: Arc<Mutex<Vec<(f64, String)>>>,
}

impl Pool {
    fn spawn_worker(&self) {
        let w = {
            let mut slots = self.slots.lock().unwrap();
            slots.push(None);
            slots.len() - 1
        };
        let (jobs, next, slots, failures, done, statuses, slowest) = (
            self.jobs.clone(),
            self.next.clone(),
            self.slots.clone(),
            self.failures.clone(),
            self.done.clone(),
            self.statuses.clone(),
            self.slowest.clone(),
        );
        // The binary's main thread has 8 MiB of stack; so do the workers.
        std::thread::Builder::new()
            .stack_size(8 << 20)
            .spawn(move || loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(job) = jobs.get(k) else {
                    break;
                };
                slots.lock().unwrap()[w] = Some((k, Instant::now()));
                let args: Vec<String> = std::iter::once("sdt".to_string())
                    .chain(job.args.clone())
                    .collect();
                let t0 = Instant::now();
                let outcome = std::panic::catch_unwind(|| sdt_cli::run(args));
                {
                    let mut slowest = slowest.lock().unwrap();
                    slowest.push((t0.elapsed().as_secs_f64(), job.args.join(" ")));
                    slowest.sort_by(|a, b| b.0.total_cmp(&a.0));
                    slowest.truncate(5);
                }
                if let Ok(r) = &outcome {
                    if let Some(n) = statuses.get(usize::from(r.status)) {
                        n.fetch_add(1, Ordering::SeqCst);
                    }
                }
                let verdict = match outcome {
                    Err(_) => Some("panicked".to_string()),
                    Ok(r) => judge(&job.model, Some(i32::from(r.status)), &r.stderr.join("\n"))
                        .or_else(|| {
                            (r.status != 0 && !r.stdout.is_empty())
                                .then(|| "stdout not empty on failure".to_string())
                        }),
                };
                // An abandoned run that ends after all is not counted twice.
                let mut slots = slots.lock().unwrap();
                if slots[w].is_none() {
                    break;
                }
                slots[w] = None;
                if let Some(v) = verdict {
                    failures
                        .lock()
                        .unwrap()
                        .push(format!("sdt {}: {v}", job.args.join(" ")));
                }
                done.fetch_add(1, Ordering::SeqCst);
            })
            .unwrap();
    }
}

#[test]
fn mutated_models_through_every_command() {
    let dir = std::env::temp_dir().join(format!("sdt-mutation-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let files = mutated_files(&dir);
    assert!(files.len() >= 500);
    let mut rng = StdRng::seed_from_u64(10);
    let mut jobs = Vec::new();
    for (k, f) in files.iter().enumerate() {
        let out = dir.join(format!("out{k:03}"));
        for args in commands(f, &out, &mut rng) {
            jobs.push(Job {
                args,
                model: f.clone(),
            });
        }
    }
    let jobs = Arc::new(jobs);
    let pool = Pool {
        jobs: jobs.clone(),
        next: Arc::new(AtomicUsize::new(0)),
        slots: Arc::new(Mutex::new(Vec::new())),
        failures: Arc::new(Mutex::new(Vec::new())),
        done: Arc::new(AtomicUsize::new(0)),
        statuses: Arc::new(std::array::from_fn(|_| AtomicUsize::new(0))),
        slowest: Arc::new(Mutex::new(Vec::new())),
    };
    let workers = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(4);
    for _ in 0..workers {
        pool.spawn_worker();
    }
    // Watchdog: a run past the time limit is a failure; its worker is
    // abandoned (it cannot be killed) and replaced, so that the other runs
    // are still judged.
    let start = Instant::now();
    while pool.done.load(Ordering::SeqCst) < jobs.len() {
        std::thread::sleep(Duration::from_millis(50));
        let hung: Vec<usize> = {
            let mut slots = pool.slots.lock().unwrap();
            let mut hung = Vec::new();
            for slot in slots.iter_mut() {
                if let Some((k, since)) = *slot {
                    if since.elapsed() > TIME_LIMIT {
                        hung.push(k);
                        *slot = None;
                    }
                }
            }
            hung
        };
        for k in hung {
            pool.failures.lock().unwrap().push(format!(
                "sdt {}: hang (more than {TIME_LIMIT:?})",
                jobs[k].args.join(" ")
            ));
            pool.done.fetch_add(1, Ordering::SeqCst);
            pool.spawn_worker();
        }
    }
    let failures = pool.failures.lock().unwrap();
    assert!(
        failures.is_empty(),
        "{} of {} runs failed ({:.0} s in all):\n{}",
        failures.len(),
        jobs.len(),
        start.elapsed().as_secs_f64(),
        failures.join("\n")
    );
    let [ok, numerical, input] = &*pool.statuses;
    eprintln!(
        "{} in-process runs on {} files in {:.1} s: exit 0 {}, exit 1 {}, exit 2 {}",
        jobs.len(),
        files.len(),
        start.elapsed().as_secs_f64(),
        ok.load(Ordering::SeqCst),
        numerical.load(Ordering::SeqCst),
        input.load(Ordering::SeqCst)
    );
    for (t, run) in pool.slowest.lock().unwrap().iter() {
        eprintln!("  {t:.2} s: sdt {run}");
    }

    // A sample through the binary, killed after the time limit.
    for _ in 0..BINARY_RUNS {
        let job = &jobs[rng.gen_range(0..jobs.len())];
        let mut child = Command::new(env!("CARGO_BIN_EXE_sdt"))
            .args(&job.args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if t0.elapsed() > TIME_LIMIT {
                let _ = child.kill();
                panic!("hang: sdt {}", job.args.join(" "));
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        let mut stderr = String::new();
        use std::io::Read;
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut stderr)
            .unwrap();
        if let Some(v) = judge(&job.model, status.code(), &stderr) {
            panic!("sdt {}: {v}", job.args.join(" "));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
