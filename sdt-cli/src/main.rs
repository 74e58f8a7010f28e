//! `sdt`: command-line front end over sdt-core (CLI.md).
//!
//! Every command prints a table, or one JSON object with `--json`. Errors go
//! to stderr as one line `error: ...`; the exit status is 2 for bad input and
//! 1 for a numerical failure, and nothing is printed on stdout then.

mod bode;
mod commands;
mod json;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "sdt",
    version,
    about = "Linear models of flexible multibody spacecraft"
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
    Check(Common),
    /// Sizes, channels and parameters.
    Info(Common),
    /// A, B, C, D at the parameter point.
    Eval(Common),
    /// Static gain (integrators reported).
    Dcgain(Common),
    /// Poles with natural frequency and damping.
    Poles {
        #[command(flatten)]
        common: Common,
        /// Minimal realisation first.
        #[arg(long)]
        minreal: bool,
        /// Relative rank tolerance of the minimal realisation.
        #[arg(long, value_name = "T")]
        tol: Option<f64>,
    },
    /// Frequency response.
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
    /// Bode magnitude plot (SVG).
    Bode {
        #[command(flatten)]
        common: Common,
        /// Output SVG file.
        #[arg(long, value_name = "FILE")]
        svg: PathBuf,
        /// Log-spaced frequencies LO:HI:N (rad/s).
        #[arg(long, value_name = "LO:HI:N")]
        wrange: Option<String>,
        /// Channel pair OUT:IN (indices from 1 or names); repeatable; default all.
        #[arg(long, value_name = "OUT:IN")]
        io: Vec<String>,
    },
    /// The LFT data: constant matrix and Delta blocks.
    Lft(Common),
    /// Generated Rust or C code.
    Codegen {
        #[command(flatten)]
        common: Common,
        /// rust or c
        #[arg(long)]
        lang: String,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Time simulation.
    Simulate {
        #[command(flatten)]
        common: Common,
        /// Final time, s.
        #[arg(long = "t-end")]
        t_end: f64,
        /// Time step, s.
        #[arg(long)]
        dt: f64,
        /// Input signals NAME=EXPR.
        #[arg(long)]
        input: Vec<String>,
    },
}

/// A failure: exit status and one-line message.
pub struct Failure {
    /// 2 for bad input, 1 for a numerical failure.
    pub status: u8,
    /// The message (without `error: `).
    pub message: String,
}

impl From<sdt_core::Error> for Failure {
    fn from(e: sdt_core::Error) -> Self {
        use sdt_core::Error as E;
        let status = match e {
            E::Singular { .. }
            | E::PoleAtFrequency { .. }
            | E::IllPosed { .. }
            | E::Numerical { .. } => 1,
            _ => 2,
        };
        Failure {
            status,
            message: e.to_string(),
        }
    }
}

impl Failure {
    /// Bad input.
    pub fn input(message: impl Into<String>) -> Self {
        Failure {
            status: 2,
            message: message.into(),
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let text = e.to_string();
                print!("{text}");
                if !text.ends_with('\n') {
                    println!();
                }
                return ExitCode::SUCCESS;
            }
            // clap's message can span lines ("...not provided:\n  <MODEL>"): one line here.
            let text = e.to_string();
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
            eprintln!(
                "error: {} (see sdt --help)",
                message.trim_start_matches("error: ")
            );
            return ExitCode::from(2);
        }
    };
    let result = match &cli.command {
        Command::Check(c) => commands::check(c),
        Command::Info(c) => commands::info(c),
        Command::Eval(c) => commands::eval(c),
        Command::Dcgain(c) => commands::dcgain(c),
        Command::Poles {
            common,
            minreal,
            tol,
        } => commands::poles(common, *minreal, *tol),
        Command::Freqresp { common, w, wrange } => {
            commands::freqresp(common, w.as_deref(), wrange.as_deref())
        }
        Command::Bode {
            common,
            svg,
            wrange,
            io,
        } => commands::bode(common, svg, wrange.as_deref(), io),
        Command::Lft(c) => commands::lft(c),
        Command::Codegen { common, lang, out } => commands::codegen(common, lang, out),
        Command::Simulate { common, .. } => commands::not_yet(common, "simulate", "simulation"),
    };
    match result {
        Ok(text) => {
            println!("{text}");
            ExitCode::SUCCESS
        }
        Err(f) => {
            eprintln!("error: {}", f.message.replace('\n', " "));
            ExitCode::from(f.status)
        }
    }
}
