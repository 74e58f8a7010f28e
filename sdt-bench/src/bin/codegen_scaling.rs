//! Code size and compile time of the generated code, for every bundled
//! model and for the benchmark chain at every N of `chain::SIZES`.
//!
//!     cargo run --release -p sdt-bench --bin codegen_scaling [-- OPTIONS]
//!
//! Options: `--out DIR` (default `TARGET/codegen-scaling`, `TARGET` being
//! `$CARGO_TARGET_DIR` or the workspace's `target/`), `--sizes 2,4,8`
//! (chain lengths; default all), `--no-bundled`, `--no-compile`.
//!
//! Per model it times the assembly (`assembly::build` of the parsed
//! description) and the generation (`codegen::rust`, `codegen::c`), best of
//! three; writes `DIR/src/NAME.rs`, `NAME.h`, `NAME.c`; counts their lines
//! and bytes; and times compiling each alone (wall clock, one run):
//!
//! * the Rust as a library crate, `rustc --edition 2021 -O --crate-type lib`,
//!   against the `no_std` runtime `sdt-runtime` passed as
//!   `--extern sdt_runtime=...` (the generated code names the runtime
//!   as `sdt_runtime`, the default of `sdt codegen`); the runtime is built first with
//!   `cargo build --release -p sdt-runtime`;
//! * the C with `gcc -std=c99 -O2 -c NAME.c`.
//!
//! It prints one markdown table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use sdt_bench::{assemble, bundled_file, chain, chain_spec, workspace_dir, BUNDLED};
use sdt_core::spec::ModelSpec;

struct Options {
    out: PathBuf,
    sizes: Vec<usize>,
    bundled: bool,
    compile: bool,
}

fn options() -> Result<Options, String> {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_dir().join("target"));
    let mut o = Options {
        out: target.join("codegen-scaling"),
        sizes: chain::SIZES.to_vec(),
        bundled: true,
        compile: true,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => o.out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            "--sizes" => {
                let list = args.next().ok_or("--sizes needs a list such as 2,4,8")?;
                o.sizes = list
                    .split(',')
                    .map(|s| match s.trim().parse::<usize>() {
                        Ok(n) if n >= 2 => Ok(n),
                        _ => Err(format!("--sizes: `{s}` is not a chain length >= 2")),
                    })
                    .collect::<Result<_, _>>()?;
            }
            "--no-bundled" => o.bundled = false,
            "--no-compile" => o.compile = false,
            "-h" | "--help" => {
                println!(
                    "codegen_scaling [--out DIR] [--sizes 2,4,8,16,32] [--no-bundled] [--no-compile]"
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument `{other}` (try --help)")),
        }
    }
    Ok(o)
}

/// The runtime rlib and its dependency directory, from cargo's artifact messages.
fn runtime_rlib() -> Result<(PathBuf, PathBuf), String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(workspace_dir())
        .args([
            "build",
            "--release",
            "-p",
            "sdt-runtime",
            "--message-format=json",
        ])
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cargo build -p sdt-runtime: {e}"))?;
    if !out.status.success() {
        return Err("cargo build -p sdt-runtime failed".into());
    }
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if msg["reason"] != "compiler-artifact" || msg["target"]["name"] != "sdt_runtime" {
            continue;
        }
        let files = msg["filenames"].as_array().cloned().unwrap_or_default();
        if let Some(rlib) = files
            .iter()
            .filter_map(|f| f.as_str())
            .find(|f| f.ends_with(".rlib"))
        {
            // The reported rlib is the copy in the profile directory; its
            // dependencies (num-complex, libm) are in `deps/` next to it.
            let rlib = PathBuf::from(rlib);
            let dir = rlib.parent().expect("a file in a directory");
            let deps = if dir.ends_with("deps") {
                dir.to_path_buf()
            } else {
                dir.join("deps")
            };
            return Ok((rlib, deps));
        }
    }
    Err("cargo did not report the sdt_runtime rlib".into())
}

/// Best of three runs.
fn best_of_3<T>(mut f: impl FnMut() -> T) -> (T, Duration) {
    let mut best = Duration::MAX;
    let mut value = None;
    for _ in 0..3 {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed());
        value = Some(v);
    }
    (value.expect("ran"), best)
}

/// CPU time (user + system) of the waited-for children so far.
#[cfg(unix)]
fn children_cpu() -> Option<Duration> {
    // SAFETY: getrusage writes one `rusage` into the zeroed struct given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut u) } != 0 {
        return None;
    }
    let t = |v: libc::timeval| Duration::new(v.tv_sec as u64, 1000 * v.tv_usec as u32);
    Some(t(u.ru_utime) + t(u.ru_stime))
}

#[cfg(not(unix))]
fn children_cpu() -> Option<Duration> {
    None
}

/// Wall-clock and CPU time of one run of a command that must succeed.
#[derive(Clone, Copy)]
struct Timing {
    wall: Duration,
    cpu: Option<Duration>,
}

fn timed(cmd: &mut Command) -> Result<Timing, String> {
    let cpu0 = children_cpu();
    let t = Instant::now();
    let out = cmd
        .output()
        .map_err(|e| format!("{:?}: {e}", cmd.get_program()))?;
    let wall = t.elapsed();
    let cpu = match (cpu0, children_cpu()) {
        (Some(a), Some(b)) => Some(b.saturating_sub(a)),
        _ => None,
    };
    if !out.status.success() {
        return Err(format!(
            "{cmd:?} failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(Timing { wall, cpu })
}

struct Row {
    model: String,
    n: Option<usize>,
    nx: usize,
    nu: usize,
    ny: usize,
    occurrences: usize,
    assembly: Duration,
    gen_rust: Duration,
    gen_c: Duration,
    rust_lines: usize,
    rust_bytes: usize,
    rust_compile: Option<Timing>,
    c_lines: usize,
    c_bytes: usize,
    c_compile: Option<Timing>,
}

fn measure(
    spec: &ModelSpec,
    file: &str,
    dir: &Path,
    n: Option<usize>,
    o: &Options,
    runtime: Option<&(PathBuf, PathBuf)>,
) -> Result<Row, String> {
    let (model, assembly) = best_of_3(|| assemble(spec, file, dir));
    let (rust, gen_rust) = best_of_3(|| sdt_core::codegen::rust(&model));
    let rust = rust.map_err(|e| format!("{file}: {e}"))?;
    let (c, gen_c) = best_of_3(|| sdt_core::codegen::c(&model));
    let (h, c) = c.map_err(|e| format!("{file}: {e}"))?;
    let name = model.name.clone();
    let src = o.out.join("src");
    let obj = o.out.join("obj");
    for d in [&src, &obj] {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    let write = |file: &str, text: &str| {
        let p = src.join(file);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    write(&format!("{name}.rs"), &rust)?;
    write(&format!("{name}.h"), &h)?;
    write(&format!("{name}.c"), &c)?;
    let (rust_compile, c_compile) = match runtime {
        Some((rlib, deps)) => {
            let mut extern_arg = std::ffi::OsString::from("sdt_runtime=");
            extern_arg.push(rlib);
            let mut dep_arg = std::ffi::OsString::from("dependency=");
            dep_arg.push(deps);
            let r = timed(
                Command::new("rustc")
                    .args(["--edition", "2021", "-O", "--crate-type", "lib"])
                    .args(["--crate-name", &name])
                    .arg("--extern")
                    .arg(extern_arg)
                    .arg("-L")
                    .arg(dep_arg)
                    .arg("-o")
                    .arg(obj.join(format!("lib{name}.rlib")))
                    .arg(src.join(format!("{name}.rs"))),
            )?;
            let c = timed(
                Command::new("gcc")
                    .args(["-std=c99", "-O2", "-c"])
                    .arg(src.join(format!("{name}.c")))
                    .arg("-o")
                    .arg(obj.join(format!("{name}.o"))),
            )?;
            (Some(r), Some(c))
        }
        None => (None, None),
    };
    Ok(Row {
        model: name,
        n,
        nx: model.lft.nx(),
        nu: model.lft.nu(),
        ny: model.lft.ny(),
        occurrences: model.lft.blocks().iter().map(|b| b.occurrences).sum(),
        assembly,
        gen_rust,
        gen_c,
        rust_lines: rust.lines().count(),
        rust_bytes: rust.len(),
        rust_compile,
        c_lines: h.lines().count() + c.lines().count(),
        c_bytes: h.len() + c.len(),
        c_compile,
    })
}

fn ms(d: Duration) -> String {
    let ms = d.as_secs_f64() * 1e3;
    if ms < 10.0 {
        format!("{ms:.2}")
    } else {
        format!("{ms:.0}")
    }
}

/// `wall (cpu)` in seconds.
fn secs(t: Option<Timing>) -> String {
    match t {
        None => "-".into(),
        Some(Timing { wall, cpu: None }) => format!("{:.2}", wall.as_secs_f64()),
        Some(Timing {
            wall,
            cpu: Some(cpu),
        }) => format!("{:.2} ({:.2})", wall.as_secs_f64(), cpu.as_secs_f64()),
    }
}

fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| model | N | nx | nu | ny | occurrences | assembly (ms) | generation Rust (ms) | generation C (ms) \
         | Rust lines | Rust bytes | Rust compile, wall (CPU) s | C lines (.h + .c) | C bytes | C compile, wall (CPU) s |\n\
         | --- | --: | --: | --: | --: | --: | --: | --: | --: | --: | --: | --: | --: | --: | --: |\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.model,
            r.n.map_or("-".into(), |n| n.to_string()),
            r.nx,
            r.nu,
            r.ny,
            r.occurrences,
            ms(r.assembly),
            ms(r.gen_rust),
            ms(r.gen_c),
            r.rust_lines,
            r.rust_bytes,
            secs(r.rust_compile),
            r.c_lines,
            r.c_bytes,
            secs(r.c_compile),
        );
    }
    s
}

fn run() -> Result<(), String> {
    let o = options()?;
    let runtime = if o.compile {
        Some(runtime_rlib()?)
    } else {
        None
    };
    let mut rows = Vec::new();
    if o.bundled {
        for name in BUNDLED {
            let path = bundled_file(name);
            let spec = ModelSpec::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let dir = path.parent().expect("a file in a directory");
            let row = measure(
                &spec,
                &path.display().to_string(),
                dir,
                None,
                &o,
                runtime.as_ref(),
            )?;
            eprintln!("{name}: done");
            rows.push(row);
        }
    }
    for &n in &o.sizes {
        let file = format!("{}.toml", chain::name(n));
        let row = measure(
            &chain_spec(n),
            &file,
            Path::new("."),
            Some(n),
            &o,
            runtime.as_ref(),
        )?;
        eprintln!("chain N = {n}: done");
        rows.push(row);
    }
    println!("{}", table(&rows));
    println!("Generated files and objects: {}", o.out.display());
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("codegen_scaling: {e}");
        std::process::exit(1);
    }
}
