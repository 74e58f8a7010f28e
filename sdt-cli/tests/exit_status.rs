//! The exit status follows the kind of the library's error (CLI.md): 2 for
//! bad input, 1 for a numerical failure at a well-formed input, 1 for a
//! model the code generator cannot print; several errors take 2 when one
//! of them is bad input.

mod common;

use common::model;
use sdt_core::{Error, ErrorKind};

/// Commands run in-process, and the status each must end with.
#[test]
fn exit_status_of_commands() {
    let chaser = model("chaser_arm.toml");
    let wheel = model("wheel_platform.toml");
    let missing = model("no_such_model.toml");
    let cases: Vec<(Vec<&str>, u8)> = vec![
        (vec!["check", &chaser], 0),
        // A model file that cannot be read: bad input (Spec with an io source).
        (vec!["check", &missing], 2),
        // A parameter the model does not have.
        (vec!["eval", &chaser, "--set", "nope=1"], 2),
        // A frequency out of the domain: an argument.
        (vec!["freqresp", &wheel, "--w", "-1"], 2),
        // jw = 0 is a pole of the wheel platform (its attitude integrators).
        (vec!["freqresp", &wheel, "--w", "0"], 1),
    ];
    for (args, want) in cases {
        let report = sdt_cli::run(std::iter::once("sdt").chain(args.iter().copied()));
        assert_eq!(report.status, want, "sdt {args:?}: {:?}", report.stderr);
        if want != 0 {
            assert!(report.stdout.is_empty(), "sdt {args:?}");
            assert!(
                report.stderr.iter().any(|l| l.starts_with("error: ")),
                "sdt {args:?}: {:?}",
                report.stderr
            );
        }
    }
}

/// One error of each kind, and lists of them.
#[test]
fn exit_status_of_each_kind() {
    let input = Error::spec("m.toml", "bodies.hub", "mass must be positive").with_field("mass");
    let numerical = Error::PoleAtFrequency { w: 0.0 };
    let codegen = Error::Codegen {
        reason: "the LFT data is not finite".into(),
    };
    let cases = [
        (input.clone(), ErrorKind::Input, 2),
        (numerical.clone(), ErrorKind::Numerical, 1),
        (codegen.clone(), ErrorKind::Codegen, 1),
        (
            Error::Many(vec![numerical.clone(), input.clone()]),
            ErrorKind::Input,
            2,
        ),
        (
            Error::Many(vec![codegen.clone(), numerical.clone()]),
            ErrorKind::Numerical,
            1,
        ),
        (
            Error::Many(vec![codegen.clone(), codegen.clone()]),
            ErrorKind::Codegen,
            1,
        ),
    ];
    for (e, kind, status) in cases {
        assert_eq!(e.kind(), kind, "{e}");
        assert_eq!(sdt_cli::status_of(&e), status, "{e}");
    }
}
