//! `sdt`: the command-line tool (CLI.md); the commands are in the library
//! ([`sdt_cli::run`]), this binary only prints what they return.

use std::io::{ErrorKind, Write};
use std::process::ExitCode;

fn main() -> ExitCode {
    let report = sdt_cli::run(std::env::args_os());
    // Diagnostics first, so that they are out even if stdout is closed; a
    // stderr that cannot be written to has no one to tell.
    {
        let mut err = std::io::stderr().lock();
        for line in &report.stderr {
            let _ = writeln!(err, "{line}");
        }
    }
    if report.status == 0 {
        let mut out = std::io::stdout().lock();
        let written = writeln!(out, "{}", report.stdout).and_then(|()| out.flush());
        match written {
            Ok(()) => {}
            // A reader that stopped reading (`sdt poles M | head -1`): end
            // quietly, as Unix tools do.
            Err(e) if e.kind() == ErrorKind::BrokenPipe => {}
            Err(e) => {
                let _ = writeln!(std::io::stderr(), "error: cannot write the output: {e}");
                return ExitCode::from(1);
            }
        }
    }
    ExitCode::from(report.status)
}
