//! `sdt`: command-line front end over sdt-core (CLI.md).

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("--version") | Some("-V") => {
            println!("sdt {}", env!("CARGO_PKG_VERSION"));
            ExitCode::SUCCESS
        }
        Some(cmd) => {
            eprintln!("error: command `{cmd}` is not available yet (only `sdt --version` is)");
            ExitCode::from(2)
        }
        None => {
            eprintln!("usage: sdt --version");
            ExitCode::from(2)
        }
    }
}
