//! What a user expects at the command line (CLI.md): a closed pipe, a full
//! disk, `sdt` alone, labelled tables, suggestions, 1-based channel
//! indices, errors that name the file.

mod common;

use std::io::Read;
use std::process::{Command, Stdio};

use common::{model, sdt, text};

#[test]
fn a_closed_stdout_ends_quietly() {
    // The reader goes away before sdt writes (assembly takes milliseconds):
    // the write fails with EPIPE, which must not panic (exit 101) or kill
    // the process by a signal.
    let mut child = Command::new(env!("CARGO_BIN_EXE_sdt"))
        .args(["eval", &model("chaser_arm.toml")])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "quiet: {stderr}");

    // Reading one line of a long output (`| head -1`) is the same case.
    let mut child = Command::new(env!("CARGO_BIN_EXE_sdt"))
        .args(["eval", &model("chaser_arm.toml")])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take());
    assert_eq!(child.wait().unwrap().code(), Some(0));
}

#[test]
fn a_write_error_is_exit_1_with_a_message() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // not Linux
    };
    let out = Command::new(env!("CARGO_BIN_EXE_sdt"))
        .args(["poles", &model("sc_two_arrays.toml")])
        .stdout(full)
        .output()
        .unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.starts_with("error: cannot write the output:") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn sdt_alone_prints_the_help_on_stderr_with_exit_2() {
    let out = sdt(&[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let help = text(&out.stderr);
    assert!(help.contains("Usage: sdt <COMMAND>"), "{help}");
    assert!(help.contains("Exit status:"), "{help}");
    // --help itself is a success, on stdout, and lists the exit codes.
    let out = sdt(&["--help"]);
    assert_eq!(out.status.code(), Some(0));
    let help = text(&out.stdout);
    for line in ["0  success", "1  numerical failure", "2  bad input"] {
        assert!(help.contains(line), "{line}: {help}");
    }
}

#[test]
fn every_command_help_has_an_example() {
    for command in [
        "check",
        "info",
        "eval",
        "dcgain",
        "poles",
        "freqresp",
        "bode",
        "pzmap",
        "lft",
        "codegen",
        "simulate",
        "export",
        "reduce",
        "zeros",
        "hinf",
        "worstcase",
        "sample",
    ] {
        let out = sdt(&[command, "--help"]);
        assert_eq!(out.status.code(), Some(0), "{command}");
        let help = text(&out.stdout);
        let example = help
            .split("Example:\n")
            .nth(1)
            .or_else(|| help.split("Examples:\n").nth(1))
            .unwrap_or_else(|| panic!("{command}: no example in {help}"));
        assert!(
            example.trim_start().starts_with(&format!("sdt {command} ")),
            "{command}: {example}"
        );
    }
}

#[test]
fn eval_labels_rows_and_columns_and_prints_rounding_as_zero() {
    let m = model("sc_two_arrays.toml");
    let out = sdt(&["eval", &m]);
    assert_eq!(out.status.code(), Some(0));
    let table = text(&out.stdout);
    let json: serde_json::Value =
        serde_json::from_slice(&sdt(&["eval", &m, "--json"]).stdout).unwrap();
    let inputs: Vec<&str> = json["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let states: Vec<&str> = json["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    // MODEL_FORMAT.md's state names: modes of each array, then its mechanism.
    assert_eq!(states.len(), 16);
    for name in [
        "sa1.eta1",
        "sa1.eta3_dot",
        "sadm1.theta",
        "sadm1.theta_dot",
        "sa2.eta2",
        "sadm2.theta",
    ] {
        assert!(states.contains(&name), "{name}: {states:?}");
    }
    // D (6x8): the header is the input names, each row starts with its output.
    let d_table = table.split("D (6x8):\n").nth(1).unwrap();
    let mut lines = d_table.lines();
    let header: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
    assert_eq!(header, inputs);
    let d = json["d"].as_array().unwrap();
    let norm: f64 = d
        .iter()
        .flat_map(|r| r.as_array().unwrap())
        .map(|x| x.as_f64().unwrap().powi(2))
        .sum::<f64>()
        .sqrt();
    for (i, line) in lines.take(6).enumerate() {
        let cells: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(cells[0], json["outputs"][i].as_str().unwrap());
        for (j, cell) in cells[1..].iter().enumerate() {
            let x = d[i][j].as_f64().unwrap();
            if x.abs() <= 1e-14 * norm {
                assert_eq!(*cell, "0", "D[{i}][{j}] = {x:e}");
            } else {
                let printed: f64 = cell.parse().unwrap();
                assert!((printed - x).abs() <= 5e-5 * x.abs(), "{cell} vs {x:e}");
            }
        }
    }
    // A's columns are the states.
    let a_header: Vec<&str> = table
        .split("A (16x16):\n")
        .nth(1)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .split_whitespace()
        .collect();
    assert_eq!(a_header, states);
}

#[test]
fn dcgain_and_freqresp_tables_have_headers_and_phase() {
    let m = model("sc_two_arrays.toml");
    let out = text(&sdt(&["dcgain", &m]).stdout);
    let header: Vec<&str> = out.lines().nth(1).unwrap().split_whitespace().collect();
    assert_eq!(
        header,
        ["W_B(1)", "W_B(2)", "W_B(3)", "W_B(4)", "W_B(5)", "W_B(6)", "Cm1", "Cm2"]
    );
    let out = text(&sdt(&["freqresp", &m, "--w", "2"]).stdout);
    assert!(out.contains("w = 2.000000e0 rad/s: magnitude |G|"), "{out}");
    assert!(
        out.contains("w = 2.000000e0 rad/s: phase of G (deg)"),
        "{out}"
    );
    // The phase of Xdd_B(5) / Cm1 against the JSON's re and im.
    let json: serde_json::Value =
        serde_json::from_slice(&sdt(&["freqresp", &m, "--w", "2", "--json"]).stdout).unwrap();
    let (re, im) = (
        json["re"][0][4][6].as_f64().unwrap(),
        json["im"][0][4][6].as_f64().unwrap(),
    );
    let phase = out
        .split("phase of G (deg)\n")
        .nth(1)
        .unwrap()
        .lines()
        .find(|l| l.trim_start().starts_with("Xdd_B(5)"))
        .unwrap()
        .split_whitespace()
        .nth(7)
        .unwrap()
        .parse::<f64>()
        .unwrap();
    assert!((phase - im.atan2(re).to_degrees()).abs() < 0.006, "{phase}");
}

#[test]
fn poles_at_the_origin_have_no_damping() {
    // The wheel platform's attitude outputs integrate twice: poles at 0.
    let m = model("wheel_platform.toml");
    let json: serde_json::Value =
        serde_json::from_slice(&sdt(&["poles", &m, "--json"]).stdout).unwrap();
    let poles = json["poles"].as_array().unwrap();
    let origin: Vec<&serde_json::Value> = poles.iter().filter(|p| p["wn"] == 0.0).collect();
    assert!(!origin.is_empty());
    for p in &origin {
        assert_eq!((p["re"].as_f64(), p["im"].as_f64()), (Some(0.0), Some(0.0)));
        assert!(p["zeta"].is_null(), "{p}");
    }
    for p in poles.iter().filter(|p| p["wn"] != 0.0) {
        assert!(p["zeta"].is_number(), "{p}");
    }
    let table = text(&sdt(&["poles", &m]).stdout);
    let zero_rows = table
        .lines()
        .filter(|l| l.split_whitespace().collect::<Vec<_>>() == ["0", "0", "0", "-"])
        .count();
    assert_eq!(zero_rows, origin.len(), "{table}");
}

#[test]
fn option_errors() {
    let m = model("sc_two_arrays.toml");
    let cases: [(&[&str], &str); 6] = [
        (
            &["poles", &m, "--tol", "1e-6"],
            "--tol is the tolerance of the minimal realisation",
        ),
        (&["eval", &m, "--set", "thetta=1"], "did you mean `theta`?"),
        (&["eval", &m, "--invert", "Cm3"], "did you mean `Cm1`?"),
        (
            &["bode", &m, "--svg", "/tmp/x.svg", "--io", "Xdd_B(4):Cm"],
            "did you mean `Cm1`?",
        ),
        // Channel 7 exists (Cm1) but has no output to swap with: 1-based.
        (&["eval", &m, "--invert", "Cm1"], "channel 7 has no partner"),
        (
            &["eval", &m, "--invert", "1,W_B(1)"],
            "the same channel (1)",
        ),
    ];
    for (args, want) in cases {
        let out = sdt(args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty());
        assert!(
            stderr.starts_with(&format!("error: {m}: ")) && stderr.contains(want),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn numerical_failures_name_the_file() {
    // jw = 0 is a pole of the wheel platform (its attitude integrators).
    let m = model("wheel_platform.toml");
    let out = sdt(&["freqresp", &m, "--w", "0"]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.starts_with(&format!("error: {m}: frequency response")),
        "{stderr}"
    );
}

#[test]
fn an_upper_case_json_extension_is_json() {
    let spec = sdt_core::spec::ModelSpec::load(std::path::Path::new(&model("sc_two_arrays.toml")))
        .unwrap();
    let dir = std::env::temp_dir().join(format!("sdt-cli-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sc.JSON");
    std::fs::write(&path, serde_json::to_string(&spec).unwrap()).unwrap();
    let out = sdt(&["info", path.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["states"], 16);
}

#[test]
fn box_corners_and_set_points_that_break_the_triangle_inequality_warn() {
    // Tutorial 3's box: each hub inertia 20 % around a nominal that keeps
    // the triangle inequality (50 + 40 >= 80); the corner (60, 32, 96) does
    // not (60 + 32 < 96).
    let source = std::fs::read_to_string(model("sc_two_arrays.toml"))
        .unwrap()
        .replace(
            "inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]]",
            "inertia = [[\"IBx\", 0, 0], [0, \"IBy\", 0], [0, 0, \"IBz\"]]",
        )
        .replace(
            "[params.m_hub]",
            "[params.IBx]\nnominal = 50\npercent = 20\n\n[params.IBy]\nnominal = 40\npercent = 20\n\n\
             [params.IBz]\nnominal = 80\npercent = 20\n\n[params.m_hub]",
        );
    let dir = std::env::temp_dir().join(format!("sdt-cli-box-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("box.toml");
    std::fs::write(&path, source).unwrap();
    let m = path.display().to_string();
    let out = sdt(&["check", &m, "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings = json["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0]
            .as_str()
            .unwrap()
            .contains("triangle inequality"),
        "{warnings:?}"
    );
    assert!(text(&out.stderr).starts_with(&format!("warning: {m}: bodies.hub.inertia")));
    // Evaluated at that corner: a warning naming the point; inside: none
    // beyond the box warning.
    let at_corner = text(
        &sdt(&[
            "eval", &m, "--set", "IBx=60", "--set", "IBy=32", "--set", "IBz=96",
        ])
        .stderr,
    );
    assert!(
        at_corner.contains("at IBx = 60, IBy = 32, IBz = 96: the principal moments [32, 60, 96]"),
        "{at_corner}"
    );
    let inside = text(&sdt(&["eval", &m, "--set", "IBx=55"]).stderr);
    assert_eq!(inside.lines().count(), 1, "{inside}");
}

#[test]
fn every_error_found_is_its_own_line() {
    let source = std::fs::read_to_string(model("sc_two_arrays.toml"))
        .unwrap()
        .replace("parent = \"hub.A2\"", "parent = \"hub.A9\"")
        .replace("mass = 18", "mass = -18")
        .replace("mass = \"m_hub\"", "mass = \"m_hubb\"");
    let dir = std::env::temp_dir().join(format!("sdt-cli-many-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("three.toml");
    std::fs::write(&path, source).unwrap();
    let m = path.display().to_string();
    let out = sdt(&["info", &m]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let stderr = text(&out.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    for key in ["joints.sadm2.parent", "bodies.sa1", "bodies.hub.mass"] {
        assert!(
            lines
                .iter()
                .any(|l| l.starts_with(&format!("error: {m}: {key}"))),
            "{key}: {stderr}"
        );
    }
    assert!(
        lines
            .iter()
            .all(|l| l.starts_with(&format!("error: {m}: "))),
        "{stderr}"
    );
    assert!(
        lines.iter().any(|l| l.contains("did you mean `m_hub`?")),
        "{stderr}"
    );
}
