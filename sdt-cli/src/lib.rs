//! `sdt`: command-line front end over sdt-core (CLI.md), as a library so
//! that every command can be run in-process ([`run`]) by tests.
//!
//! Every command prints a table, or one JSON object with `--json`. Errors go
//! to stderr as `error: ...` lines, one per error found, each naming the
//! model file; the exit status is 2 for bad input and 1 for a numerical
//! failure, and nothing is printed on stdout then. Warnings go to stderr as
//! `warning: ...` lines.

mod bode;
mod commands;
mod export;
mod hinf;
mod json;
pub mod plot;
mod pzmap;
mod reduce;
mod sample;
mod sample_plots;
mod simulate;
mod worstcase;
mod zeros;

use std::ffi::OsString;
use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

const BODE_HELP: &str = "\
Example:
  sdt bode examples/models/sc_two_arrays.toml --svg bode.svg --kind sigma

Channel pairs are grouped by their unit pair (output unit, input unit, from
the channel kinds): each group has its own panels (Bode: magnitude and phase;
sigma: the singular values of the group's block; Nichols: gain against
phase), with the unit on the axis and a legend to the right. Pairs with no
path from the input to the output are left out, listed in a warning and in
the JSON key `omitted`. JSON: file, w (the frequency grid used), omitted
(list of {output, input}).";

/// Exit statuses, listed in the top-level help.
const EXIT_CODES: &str = "\
Exit status:
  0  success
  1  numerical failure: a singular or ill-conditioned model at the parameter
     point, a frequency at a pole, a non-finite result, no convergence
  2  bad input: the model file, an option or a parameter value
     (each error on its own `error:` line, naming the file and the key)

Example:
  sdt info examples/models/sc_two_arrays.toml";

#[derive(Parser)]
#[command(
    name = "sdt",
    version,
    about = "Linear models of flexible multibody spacecraft",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Options every model command takes.
#[derive(Args, Clone)]
pub struct Common {
    /// Model file (TOML, or JSON by extension).
    pub model: PathBuf,
    /// Fix a parameter at a physical value (SI, rad for angles); repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Invert channels (invio) before the command: indices from 1 or names, comma-separated.
    #[arg(long, value_name = "CH,CH,...")]
    pub invert: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a model.
    #[command(after_help = "Example:\n  sdt check examples/models/sc_two_arrays.toml --json")]
    Check(Common),
    /// Sizes, channels and parameters.
    #[command(after_help = "Example:\n  sdt info examples/models/sc_two_arrays.toml")]
    Info(Common),
    /// A, B, C, D at the parameter point.
    #[command(
        after_help = "With --sensitivities, also dA/dp, dB/dp, dC/dp, dD/dp for every declared parameter p\n\
                      (exact derivatives of the LFT, per unit of p: SI, per radian for angles; zero for a\n\
                      parameter the model does not depend on); in the JSON under `sensitivities`, one object\n\
                      per parameter with `parameter`, `a`, `b`, `c`, `d`. Not with --invert.\n\n\
                      Examples:\n  sdt eval examples/models/sc_two_arrays.toml --set theta=0.5 --set m_hub=900\n  \
                      sdt eval examples/models/sc_two_arrays.toml --set theta=0.5 --sensitivities --json"
    )]
    Eval {
        #[command(flatten)]
        common: Common,
        /// Also the derivatives of A, B, C, D with respect to every parameter.
        #[arg(long)]
        sensitivities: bool,
    },
    /// Static gain (integrators reported).
    #[command(
        after_help = "Example:\n  sdt dcgain examples/models/sc_two_arrays.toml --set theta=pi/4"
    )]
    Dcgain(Common),
    /// Poles with natural frequency and damping.
    #[command(
        after_help = "Example:\n  sdt poles examples/models/sc_two_arrays.toml --minreal --tol 1e-9"
    )]
    Poles {
        #[command(flatten)]
        common: Common,
        /// Minimal realisation first.
        #[arg(long)]
        minreal: bool,
        /// Relative rank tolerance of the minimal realisation (with --minreal).
        #[arg(long, value_name = "T")]
        tol: Option<f64>,
    },
    /// Frequency response: magnitude and phase per channel pair.
    #[command(
        after_help = "Example:\n  sdt freqresp examples/models/sc_two_arrays.toml --w 1,5.6,20"
    )]
    Freqresp {
        #[command(flatten)]
        common: Common,
        /// Frequencies (rad/s), comma-separated.
        #[arg(long, value_name = "W1,W2,...")]
        w: Option<String>,
        /// Log-spaced frequencies LO:HI:N (rad/s).
        #[arg(long, value_name = "LO:HI:N")]
        wrange: Option<String>,
    },
    /// Bode (magnitude and phase), singular-value or Nichols plot (SVG).
    #[command(after_help = BODE_HELP)]
    Bode {
        #[command(flatten)]
        common: Common,
        /// Output SVG file.
        #[arg(long, value_name = "FILE")]
        svg: PathBuf,
        /// bode (magnitude and phase), sigma (singular values) or nichols.
        #[arg(long, value_name = "KIND", default_value = "bode")]
        kind: String,
        /// Band LO:HI (rad/s) with N log-spaced points; the points around
        /// lightly damped poles are added (default: 1e-2 to 1e3 rad/s widened
        /// to a decade around the poles, 40 points per decade).
        #[arg(long, value_name = "LO:HI:N")]
        wrange: Option<String>,
        /// Only the N log-spaced points of --wrange, no points added around the poles.
        #[arg(long = "log-grid")]
        log_grid: bool,
        /// Channel pair OUT:IN (indices from 1 or names); repeatable; default all.
        #[arg(long, value_name = "OUT:IN")]
        io: Vec<String>,
    },
    /// Pole-zero map (SVG).
    #[command(
        after_help = "Example:\n  sdt pzmap examples/models/sc_two_arrays.toml --svg pz.svg --set theta=0.5\n\n\
                      Poles as crosses, transmission zeros as circles, in the complex plane\n\
                      (real part 1/s, imaginary part rad/s). JSON: file, poles (as sdt poles),\n\
                      zeros ({re, im})."
    )]
    Pzmap {
        #[command(flatten)]
        common: Common,
        /// Output SVG file.
        #[arg(long, value_name = "FILE")]
        svg: PathBuf,
    },
    /// The LFT data: constant matrix and Delta blocks.
    #[command(
        after_help = "Example:\n  sdt lft examples/models/sc_two_arrays.toml --json\n  \
                      sdt lft examples/models/wheel_platform.toml --minreal\n\n\
                      --minreal removes the states that are uncontrollable or unobservable from every\n\
                      channel, the Delta channels included (a minimal realisation of the augmented model\n\
                      with inputs [u; w] and outputs [y; z]); the Delta blocks are kept. The result has\n\
                      the same frequency response for every parameter value."
    )]
    Lft {
        #[command(flatten)]
        common: Common,
        /// Minimal realisation of the parameter-varying model (exact for every parameter value).
        #[arg(long)]
        minreal: bool,
    },
    /// Generated Rust or C code.
    #[command(
        after_help = "Example:\n  sdt codegen examples/models/sc_two_arrays.toml --lang c --out out/\n  \
                      sdt codegen examples/models/sc_two_arrays.toml --lang c --runtime shared --out out/\n  \
                      sdt codegen examples/models/sc_two_arrays.toml --lang c --precision f32 --out out/\n\n\
                      --precision f32 writes NAME_f32.h / NAME_f32.c (symbols NAME_f32_..., kernels sdt_f32_...,\n\
                      shared: sdt_f32_runtime.h / .c) or NAME_f32.rs (naming RUNTIME::f32), for processors\n\
                      without a double-precision unit; both precisions of a model link into one program.\n\n\
                      The C header states each function's status bits and stack bound (NAME_..._STACK_BYTES),\n\
                      the units of every channel and parameter, the checks and thread safety; NAME_eval_ws,\n\
                      NAME_freqresp_ws, NAME_freqresp_many_ws, NAME_discretize_ws and NAME_eval_sens_ws take a\n\
                      caller's work space (NAME_..._work_t, or NAME_work_t for all; under 4 KB of stack).\n\
                      NAME_eval_sens (Rust: eval_with_sensitivities) adds the exact derivatives of A, B, C, D\n\
                      with respect to every parameter, reusing eval's factors of its loop solve."
    )]
    Codegen {
        #[command(flatten)]
        common: Common,
        /// rust or c
        #[arg(long)]
        lang: String,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Rust: the path through which the generated module names the
        /// runtime (`use PATH as rt;`), default `sdt_runtime` for a crate
        /// depending on `sdt-runtime` (no_std); `::sdt::runtime` for one
        /// depending on the facade `sdt` alone. C: `model` (default) puts
        /// the kernels the model uses into NAME.c; `shared` writes them once
        /// into sdt_runtime.h and sdt_runtime.c next to it (one runtime for
        /// any number of models).
        #[arg(long)]
        runtime: Option<String>,
        /// f64 (default) or f32: the generated code in double or single
        /// precision (`float`; C symbols NAME_f32_..., its own file names),
        /// with the thresholds restated for f32 in its header.
        #[arg(long, default_value = "f64")]
        precision: String,
    },
    /// Export the parameterised model to MATLAB, Python, Julia or JSON.
    #[command(
        after_help = "Example:\n  sdt export examples/models/sc_two_arrays.toml --to python --out sc_two_arrays.py\n\n\
                      Every target carries M (rows [xd; y; z], columns [x; u; w]), the Delta blocks\n\
                      with their normalisation delta = (v - center) / half_width (v the value, or\n\
                      tan(value / 4) for an angle), the parameters and the channel and state names.\n\
                      python: a module with PARAMS, INPUTS, OUTPUTS, M, BLOCKS and model(**values),\n\
                      a control.StateSpace at physical values. matlab: a script with one ureal\n\
                      <name>_delta per block and sys = lft(Delta, H) (Robust Control Toolbox); its\n\
                      numeric part (to_delta, evaluate) runs in Octave. julia: sys, a uss with one δr\n\
                      per block (RobustAndOptimalControl.jl). json: what `sdt lft --json` gives plus\n\
                      the names and parameters. Parameters fixed by --set leave the LFT."
    )]
    Export {
        #[command(flatten)]
        common: Common,
        /// Target: matlab, python, julia or json.
        #[arg(long, value_name = "TARGET")]
        to: String,
        /// Output file (overwritten).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
    /// Modal effective masses of a NASTRAN SOL 103 run, to choose the modes to keep.
    #[command(
        after_help = "Example:\n  sdt modes tests/fixtures/nastran/rod_2cbar_sol103.f06 --bdf tests/fixtures/nastran/rod_2cbar_sol103.bdf\n\n\
                      Per mode: the frequency (rad/s and Hz), the effective mass in each direction\n\
                      x y z rx ry rz at the reference grid, its share of the rigid mass there and the\n\
                      cumulative share, in the run's units. The reference grid is the MEFFMASS point\n\
                      unless --grid says otherwise; a grid the .f06 tables are not printed about needs\n\
                      --bdf for its position."
    )]
    Modes {
        /// The SOL 103 results file (.f06).
        f06: PathBuf,
        /// The bulk data file (.bdf), for grid positions.
        #[arg(long, value_name = "FILE")]
        bdf: Option<PathBuf>,
        /// The reference grid (default: the MEFFMASS reference point; 0 is the basic origin).
        #[arg(long, value_name = "G")]
        grid: Option<u32>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Peak gain (H-infinity norm) over frequency, or over a band.
    #[command(
        after_help = "Examples:\n  sdt hinf examples/models/sc_two_arrays.toml --io 4:4 --json\n  \
                      sdt hinf examples/models/wheel_platform.toml --band 0.1:100\n\n\
                      The peak of the largest singular value of G(jw) (of the chosen channels) by the\n\
                      Bruinsma-Steinbuch iteration, to 1e-10 relative; `frequency` is where it is\n\
                      reached (0 for a static peak, null in JSON for a peak as w -> inf). A pole on\n\
                      the imaginary axis inside the band (an integrator, an undamped mode) makes it\n\
                      infinite: exit 1 naming the pole; a free-floating model needs --band W1:W2 with\n\
                      W1 > 0."
    )]
    Hinf {
        #[command(flatten)]
        common: Common,
        /// One channel pair OUT:IN (indices from 1 or names); default all channels.
        #[arg(long, value_name = "OUT:IN")]
        io: Option<String>,
        /// Frequency band W1:W2 in rad/s (W2 may be `inf`); default [0, inf).
        #[arg(long, value_name = "W1:W2")]
        band: Option<String>,
        /// Channel weights OUT=W,...;IN=W,... (by name) applied before the norm.
        #[arg(long, value_name = "OUT=W,...;IN=W,...")]
        weights: Option<String>,
    },
    /// Worst-case peak gain over the parameter box, and where it is reached.
    #[command(
        after_help = "Example:\n  sdt worstcase examples/models/sc_two_arrays.toml --io 'Xdd_B(5):Cm1' --band 0.5:100 --samples 500 --seed 1\n\n\
                      The gain at a point is the peak over the band of the largest singular value of the\n\
                      chosen (weighted) channels, as `sdt hinf`. A seeded Latin hypercube of --samples\n\
                      points in physical values, then Nelder-Mead from the best three in the\n\
                      normalised box. Points where the model is singular or its gain infinite are\n\
                      skipped and counted (`refused`). The gain returned is a lower bound: the model\n\
                      evaluated at `params`. A progress bar is drawn on stderr when the run takes\n\
                      more than a second and stderr is a terminal."
    )]
    Worstcase {
        #[command(flatten)]
        common: Common,
        /// One channel pair OUT:IN (indices from 1 or names); default all channels.
        #[arg(long, value_name = "OUT:IN")]
        io: Option<String>,
        /// Frequency band W1:W2 in rad/s (W2 may be `inf`); default [0, inf).
        #[arg(long, value_name = "W1:W2")]
        band: Option<String>,
        /// Channel weights OUT=W,...;IN=W,... (by name) applied before the norm.
        #[arg(long, value_name = "OUT=W,...;IN=W,...")]
        weights: Option<String>,
        /// Number of global samples.
        #[arg(long, value_name = "N", default_value_t = 256)]
        samples: usize,
        /// Seed of the samples.
        #[arg(long, value_name = "S", default_value_t = 0)]
        seed: u64,
    },
    /// The model at random samples or on a grid of the parameter box: poles, static gain, state space.
    #[command(
        after_help = "Examples:\n  sdt sample examples/models/sc_two_arrays.toml --n 20 --seed 3 --json\n  \
                      sdt sample examples/models/sc_two_arrays.toml --grid theta=-pi/2:pi/2:7 --ss --json\n\n\
                      Samples are a Latin hypercube in physical values (radians for angles): each\n\
                      parameter's range is cut into N equal intervals, each holding one sample. A grid\n\
                      is the cartesian product of its axes (the first varies slowest), the other\n\
                      parameters at their nominal (or --set) values. A point where the model is\n\
                      singular is listed with its error; the run goes on."
    )]
    Sample {
        #[command(flatten)]
        common: Common,
        /// Number of Latin hypercube samples.
        #[arg(long, value_name = "N")]
        n: Option<usize>,
        /// Seed of the samples (the same seed gives the same points).
        #[arg(long, value_name = "S", default_value_t = 0)]
        seed: u64,
        /// Grid axis: COUNT values from LO to HI (both included) of one parameter; repeatable.
        #[arg(long, value_name = "NAME=LO:HI:COUNT")]
        grid: Vec<String>,
        /// Also give A, B, C, D at each point (JSON).
        #[arg(long)]
        ss: bool,
        /// Pole map of every point, overlaid (SVG).
        #[arg(long = "svg-poles", value_name = "FILE")]
        svg_poles: Option<PathBuf>,
        /// Gain of every point overlaid (SVG): per unit pair, the largest
        /// singular value of the channels (the Bode magnitude for one pair).
        #[arg(long = "svg-bode", value_name = "FILE")]
        svg_bode: Option<PathBuf>,
        /// Natural frequency and damping of each mode against the grid
        /// parameter (SVG; needs exactly one --grid).
        #[arg(long = "svg-migration", value_name = "FILE")]
        svg_migration: Option<PathBuf>,
        /// Channel pair OUT:IN of --svg-bode (indices from 1 or names); repeatable; default all.
        #[arg(long, value_name = "OUT:IN")]
        io: Vec<String>,
    },
    /// Reduced state space: minimal realisation, slow modes removed, or balanced truncation.
    #[command(
        after_help = "Example:\n  sdt reduce examples/models/sc_ten_mode_arrays.toml --balanced 20 --out reduced.json\n  \
                      sdt codegen reduced.json --lang c --out gen/\n\n\
                      --balanced N keeps N states in all: the integrators and unstable poles (Re >= -1e-9 |A|_F, A balanced)\n\
                      as they are, and the balanced truncation of the stable part (its Hankel singular\n\
                      values are reported, with the error bound 2 x the sum of the discarded ones).\n\
                      The file written by --out (top-level a, b, c, d, inputs, outputs, states, name)\n\
                      is a model for the other commands (eval, poles, freqresp, codegen, ...)."
    )]
    Reduce {
        #[command(flatten)]
        common: Common,
        /// Minimal realisation: remove the uncontrollable and unobservable states.
        #[arg(long)]
        minreal: bool,
        /// Remove the slow modes, |s| < WC (rad/s), e.g. the zero eigenvalues of loop closures.
        #[arg(long, value_name = "WC")]
        slow: Option<f64>,
        /// Balanced truncation to N states in all (integrators and unstable poles kept).
        #[arg(long, value_name = "N")]
        balanced: Option<usize>,
        /// Write the reduced state space to this JSON file (a model for the other commands).
        #[arg(long, value_name = "FILE.json")]
        out: Option<PathBuf>,
    },
    /// Transmission zeros (of a minimal realisation), of all channels or one pair.
    #[command(
        after_help = "Example:\n  sdt zeros examples/models/sc_two_arrays.toml --io 4:4 --json\n\n\
                      The zeros are the invariant zeros of the Rosenbrock pencil of a minimal\n\
                      realisation (Emami-Naeini/Van Dooren reduction; any number of channels): the\n\
                      uncontrollable or unobservable states (e.g. the rigid-body states of a free\n\
                      base seen from accelerations) are removed first. Sorted by modulus."
    )]
    Zeros {
        #[command(flatten)]
        common: Common,
        /// One channel pair OUT:IN (1-based indices or names); default all channels.
        #[arg(long, value_name = "OUT:IN")]
        io: Option<String>,
    },
    /// Time response under input signals; parameters may follow schedules of time.
    #[command(after_help = SIMULATE_HELP)]
    Simulate {
        #[command(flatten)]
        common: Common,
        /// Final time, s (at least --dt).
        #[arg(long = "t-end", value_name = "T")]
        t_end: f64,
        /// Output and hold step, s: outputs at t = 0, dt, 2 dt, ... up to T.
        #[arg(long, value_name = "DT")]
        dt: f64,
        /// An input signal NAME=SIGNAL (NAME an input channel; repeatable, a
        /// channel named twice gets the sum; inputs not named are zero).
        #[arg(long, value_name = "NAME=SIGNAL")]
        input: Vec<String>,
        /// A parameter as an expression of the time t, s (repeatable):
        /// theta=0.2+0.01*t; an angle is wrapped into (-pi, pi].
        #[arg(long, value_name = "PARAM=EXPR")]
        schedule: Vec<String>,
        /// Initial state, one value per state (model order, see `sdt eval`); default 0.
        #[arg(long, value_name = "V,...")]
        x0: Option<String>,
        /// Relative tolerance of the scheduled (LPV) run: state error below
        /// TOL times the largest state magnitude.
        #[arg(long, value_name = "TOL", default_value_t = 1e-6)]
        tol: f64,
        /// Write the outputs as CSV (header t,<output names>).
        #[arg(long, value_name = "FILE.csv")]
        out: Option<PathBuf>,
        /// Plot the outputs against time (SVG).
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
}

/// The signals and the integration method of `sdt simulate`.
const SIMULATE_HELP: &str = "\
Example:
  sdt simulate examples/models/sc_two_arrays.toml --t-end 20 --dt 0.01 --input 'W_B(4)=pulse(1, 0.5, 10)' --schedule 'theta=0.2+0.01*t' --svg sim.svg

Signals (time in s, amplitudes in the channel's units):
  step(T0, AMP)            AMP for t >= T0
  pulse(T0, WIDTH, AMP)    AMP on [T0, T0 + WIDTH)
  sine(AMP, W[, PHASE])    AMP sin(W t + PHASE), W in rad/s
  chirp(AMP, W0, W1, T)    frequency linear from W0 to W1 over [0, T], zero after
  csv(FILE, COLUMN)        a table (first column time, COLUMN a header name or a
                           1-based index), linear interpolation, end values held

Without --schedule the model is propagated exactly by its zero-order hold: each
step holds the inputs at their value at its start and is split at the jumps of
steps and pulses. With --schedule the model is evaluated along the schedule,
frozen at the midpoint of each substep; substeps are halved until the
step-doubling error estimate is under --tol (relative to the largest state,
per unit of the run's time), so the state error stays below TOL times the
largest state magnitude. JSON: t, y ([k][output]), outputs.";

/// A failure: exit status and the errors found.
pub struct Failure {
    /// 2 for bad input, 1 for a numerical failure or a model the code
    /// generator cannot print ([`status_of`]).
    pub status: u8,
    /// One message per error (without `error: `), each on one line.
    pub messages: Vec<String>,
}

/// Exit status of a library error (CLI.md), from its kind: 2 for bad input,
/// 1 for a numerical failure at a well-formed input, and 1 for a model the
/// code generator cannot print (the model file was valid; the tool could
/// not produce its code). Several errors ([`sdt_core::Error::Many`]) take
/// 2 when one of them is bad input: that is what the user must fix first.
pub fn status_of(e: &sdt_core::Error) -> u8 {
    match e.kind() {
        sdt_core::ErrorKind::Input => 2,
        sdt_core::ErrorKind::Numerical | sdt_core::ErrorKind::Codegen => 1,
        // A kind added later: not bad input unless it says so.
        _ => 1,
    }
}

impl From<sdt_core::Error> for Failure {
    fn from(e: sdt_core::Error) -> Self {
        Failure {
            status: status_of(&e),
            messages: e.each().iter().map(|e| e.to_string()).collect(),
        }
    }
}

impl Failure {
    /// Bad input.
    pub fn input(message: impl Into<String>) -> Self {
        Failure {
            status: 2,
            messages: vec![message.into()],
        }
    }
}

/// What a command run produced: the text for stdout (empty on failure),
/// the lines for stderr (`error: ...`, `warning: ...`, or the help when no
/// command is given) and the exit status.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Text for stdout, without the final newline; empty on failure.
    pub stdout: String,
    /// Lines for stderr, in order.
    pub stderr: Vec<String>,
    /// Exit status: 0, 1 or 2.
    pub status: u8,
}

/// Runs `sdt` with `args` (the program name first, as `std::env::args_os`
/// gives them) and returns what to print; prints nothing itself.
pub fn run<I, T>(args: I) -> Report
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => return usage(e),
    };
    let mut warnings = Vec::new();
    let result = match &cli.command {
        Command::Check(c) => commands::check(c, &mut warnings),
        Command::Info(c) => commands::info(c, &mut warnings),
        Command::Eval {
            common,
            sensitivities,
        } => commands::eval(common, *sensitivities, &mut warnings),
        Command::Dcgain(c) => commands::dcgain(c, &mut warnings),
        Command::Poles {
            common,
            minreal,
            tol,
        } => commands::poles(common, *minreal, *tol, &mut warnings),
        Command::Freqresp { common, w, wrange } => {
            commands::freqresp(common, w.as_deref(), wrange.as_deref(), &mut warnings)
        }
        Command::Bode {
            common,
            svg,
            kind,
            wrange,
            log_grid,
            io,
        } => bode::bode(
            common,
            svg,
            kind,
            wrange.as_deref(),
            *log_grid,
            io,
            &mut warnings,
        ),
        Command::Pzmap { common, svg } => pzmap::pzmap(common, svg, &mut warnings),
        Command::Lft { common, minreal } => commands::lft(common, *minreal, &mut warnings),
        Command::Codegen {
            common,
            lang,
            out,
            runtime,
            precision,
        } => commands::codegen(
            common,
            lang,
            out,
            runtime.as_deref(),
            precision,
            &mut warnings,
        ),
        Command::Export { common, to, out } => export::run(common, to, out, &mut warnings),
        Command::Simulate {
            common,
            t_end,
            dt,
            input,
            schedule,
            x0,
            tol,
            out,
            svg,
        } => simulate::run(
            common,
            &simulate::Request {
                t_end: *t_end,
                dt: *dt,
                inputs: input,
                schedules: schedule,
                x0: x0.as_deref(),
                tol: *tol,
                out: out.as_deref(),
                svg: svg.as_deref(),
            },
            &mut warnings,
        ),
        Command::Reduce {
            common,
            minreal,
            slow,
            balanced,
            out,
        } => reduce::Method::from_options(*minreal, *slow, *balanced)
            .and_then(|m| reduce::reduce(common, &m, out.as_deref(), &mut warnings)),
        Command::Zeros { common, io } => zeros::zeros(common, io.as_deref(), &mut warnings),
        Command::Hinf {
            common,
            io,
            band,
            weights,
        } => hinf::hinf(
            common,
            io.as_deref(),
            band.as_deref(),
            weights.as_deref(),
            &mut warnings,
        ),
        Command::Worstcase {
            common,
            io,
            band,
            weights,
            samples,
            seed,
        } => worstcase::worstcase(
            common,
            io.as_deref(),
            band.as_deref(),
            weights.as_deref(),
            *samples,
            *seed,
            &mut warnings,
        ),
        Command::Sample {
            common,
            n,
            seed,
            grid,
            ss,
            svg_poles,
            svg_bode,
            svg_migration,
            io,
        } => sample::sample(
            common,
            *n,
            *seed,
            grid,
            *ss,
            &sample::Plots {
                poles: svg_poles.as_deref(),
                bode: svg_bode.as_deref(),
                migration: svg_migration.as_deref(),
                io,
            },
            &mut warnings,
        ),
        Command::Modes {
            f06,
            bdf,
            grid,
            json,
        } => commands::modes(f06, bdf.as_deref(), *grid, *json),
    };
    let model = cli.command.file().display().to_string();
    match result {
        Ok(text) => Report {
            stdout: text,
            stderr: warnings
                .iter()
                .map(|w| format!("warning: {}", naming_the_file(&model, w)))
                .collect(),
            status: 0,
        },
        // Warnings found before the failure are kept: they may explain it.
        Err(f) => Report {
            stdout: String::new(),
            stderr: warnings
                .iter()
                .map(|w| format!("warning: {}", naming_the_file(&model, w)))
                .chain(
                    f.messages
                        .iter()
                        .map(|m| format!("error: {}", naming_the_file(&model, m))),
                )
                .collect(),
            status: f.status,
        },
    }
}

/// `message` on one line, starting with the model file (CLI.md: every
/// error names the file).
fn naming_the_file(model: &str, message: &str) -> String {
    let line = message.replace(['\n', '\r'], " ");
    if line.starts_with(model) {
        line
    } else {
        format!("{model}: {line}")
    }
}

impl Command {
    /// The file the command reads (errors name it).
    fn file(&self) -> &std::path::Path {
        match self {
            Command::Check(c) | Command::Info(c) | Command::Dcgain(c) => &c.model,
            Command::Eval { common, .. }
            | Command::Poles { common, .. }
            | Command::Freqresp { common, .. }
            | Command::Bode { common, .. }
            | Command::Pzmap { common, .. }
            | Command::Codegen { common, .. }
            | Command::Export { common, .. }
            | Command::Zeros { common, .. }
            | Command::Reduce { common, .. }
            | Command::Lft { common, .. }
            | Command::Sample { common, .. }
            | Command::Hinf { common, .. }
            | Command::Worstcase { common, .. }
            | Command::Simulate { common, .. } => &common.model,
            Command::Modes { f06, .. } => f06,
        }
    }
}

/// The report of a command line clap refuses, or of `--help`/`--version`.
fn usage(e: clap::Error) -> Report {
    use clap::error::ErrorKind;
    let text = e.to_string();
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => Report {
            stdout: text.trim_end().to_string(),
            stderr: Vec::new(),
            status: 0,
        },
        // `sdt` alone: the help, on stderr, as a usage error (CLI.md).
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand | ErrorKind::MissingSubcommand => {
            Report {
                stdout: String::new(),
                stderr: text.trim_end().lines().map(str::to_string).collect(),
                status: 2,
            }
        }
        _ => {
            // clap's message can span lines ("...not provided:\n  <MODEL>"): one line here.
            let lines: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| {
                    !l.is_empty()
                        && !l.starts_with("Usage:")
                        && !l.starts_with("For more information")
                })
                .collect();
            let message = lines.join(" ");
            Report {
                stdout: String::new(),
                stderr: vec![format!(
                    "error: {} (see sdt --help)",
                    message.trim_start_matches("error: ")
                )],
                status: 2,
            }
        }
    }
}
