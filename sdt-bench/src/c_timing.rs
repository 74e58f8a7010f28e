//! Timing of the generated C: the driver `c/timing.c` is compiled with a
//! model's generated `.c` / `.h` by the system C compiler (`$CC`, else
//! `cc`) once per flag set of [`FLAG_SETS`], and run on a parameter point
//! and a list of frequencies. It times `NAME_freqresp_many` (the
//! evaluation at the point and every per-point setup included, best of
//! `repeat` calls) and `NAME_eval` (best of `repeat` batches of
//! `eval_repeat` calls) with `clock_gettime`, and prints the times, the
//! response and `A, B, C, D` as JSON, parsed into [`CTiming`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

/// The driver's source.
pub const DRIVER: &str = include_str!("../c/timing.c");

/// The flag sets the generated C is timed with: a plain `-O2` (the x86-64
/// baseline: SSE2, no FMA) and `-O2 -march=native` (the build machine's
/// vector units). `-std=c99`: the C is plain C99.
pub const FLAG_SETS: [(&str, &[&str]); 2] = [
    ("C -O2", &["-std=c99", "-O2"]),
    ("C -O2 -march=native", &["-std=c99", "-O2", "-march=native"]),
];

/// The results of one run of the driver.
#[derive(Debug, Clone)]
pub struct CTiming {
    /// `NAME_freqresp_many`, us per frequency (setup included).
    pub us_per_frequency: f64,
    /// `NAME_eval`, us per call.
    pub eval_us: f64,
    /// Status of the last `NAME_freqresp_many` and the OR of the `NAME_eval` ones.
    pub freqresp_status: i64,
    /// See `freqresp_status`.
    pub eval_status: i64,
    /// The response, real and imaginary parts, `[k][output * NU + input]`.
    pub re: Vec<Vec<f64>>,
    /// See `re`.
    pub im: Vec<Vec<f64>>,
    /// `A, B, C, D` at the point, row-major rows.
    pub abcd: [Vec<Vec<f64>>; 4],
}

/// The C compiler: `$CC`, else `cc`.
pub fn compiler() -> String {
    std::env::var("CC").unwrap_or_else(|_| "cc".to_string())
}

/// Compiles the driver with the generated model `name` (`c_file`, its
/// header in the same directory) and `flags` into `dir`; the executable's
/// path, or the compiler's message.
pub fn build(dir: &Path, name: &str, c_file: &Path, flags: &[&str]) -> Result<PathBuf, String> {
    let driver = dir.join("sdt_timing_driver.c");
    std::fs::write(&driver, DRIVER).map_err(|e| format!("{}: {e}", driver.display()))?;
    let tag: String = flags
        .iter()
        .flat_map(|f| f.chars())
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    let exe = dir.join(format!("{name}_timing_{tag}"));
    let include = c_file.parent().unwrap_or(Path::new("."));
    let out = Command::new(compiler())
        .args(flags)
        .arg(format!("-DSDT_MODEL={name}"))
        .arg(format!("-DSDT_HEADER=\"{name}.h\""))
        .arg("-I")
        .arg(include)
        .arg(&driver)
        .arg(c_file)
        .arg("-lm")
        .arg("-o")
        .arg(&exe)
        .output()
        .map_err(|e| format!("{}: {e}", compiler()))?;
    if !out.status.success() {
        return Err(format!(
            "{} {}: {}",
            compiler(),
            flags.join(" "),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(exe)
}

/// Runs a driver built by [`build`] at the parameter values `values`
/// (declaration order, SI, radians) and frequencies `w` (rad/s).
pub fn run(
    exe: &Path,
    values: &[f64],
    w: &[f64],
    repeat: u64,
    eval_repeat: u64,
) -> Result<CTiming, String> {
    let mut input = format!("{} {} {}\n", repeat.max(1), eval_repeat.max(1), w.len());
    for v in values.iter().chain(w) {
        input.push_str(&format!("{v:e}\n"));
    }
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    child
        .stdin
        .take()
        .ok_or("no standard input")?
        .write_all(input.as_bytes())
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    let out = child
        .wait_with_output()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    if !out.status.success() {
        return Err(format!(
            "{}: {}",
            exe.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let v: Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("driver output: {e}"))?;
    let num = |k: &str| v[k].as_f64().ok_or(format!("driver output: no `{k}`"));
    let rows = |k: &str| -> Result<Vec<Vec<f64>>, String> {
        v[k].as_array()
            .ok_or(format!("driver output: no `{k}`"))?
            .iter()
            .map(|r| {
                r.as_array()
                    .ok_or(format!("driver output: `{k}` is not a matrix"))?
                    .iter()
                    .map(|x| x.as_f64().ok_or(format!("driver output: `{k}` entry")))
                    .collect()
            })
            .collect()
    };
    Ok(CTiming {
        us_per_frequency: num("us_per_frequency")?,
        eval_us: num("eval_us")?,
        freqresp_status: v["freqresp_status"].as_i64().unwrap_or(-1),
        eval_status: v["eval_status"].as_i64().unwrap_or(-1),
        re: rows("re")?,
        im: rows("im")?,
        abcd: [rows("a")?, rows("b")?, rows("c")?, rows("d")?],
    })
}
