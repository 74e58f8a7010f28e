//! The `sdt` binary on every bundled model, and its errors (CLI.md).

mod common;

use common::{json, models, models_dir, sdt};

fn matrix(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

#[test]
fn every_command_on_every_model() {
    let tmp = std::env::temp_dir().join(format!("sdt-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for model in models() {
        let m = model.to_str().unwrap();
        let check = json(&["check", m, "--json"]);
        assert_eq!(check["ok"], true);
        let info = json(&["info", m, "--json"]);
        let (nx, nu, ny) = (
            info["states"].as_u64().unwrap() as usize,
            info["inputs"].as_array().unwrap().len(),
            info["outputs"].as_array().unwrap().len(),
        );
        let eval = json(&["eval", m, "--json"]);
        assert_eq!(matrix(&eval["a"]).len(), nx);
        assert_eq!(matrix(&eval["d"]).len(), ny);
        assert!(matrix(&eval["d"]).iter().all(|r| r.len() == nu));
        let lft = json(&["lft", m, "--json"]);
        let nz = lft["nz"].as_u64().unwrap() as usize;
        assert_eq!(matrix(&lft["m"]).len(), nx + ny + nz);
        assert_eq!(
            lft["blocks"]
                .as_array()
                .unwrap()
                .iter()
                .map(|b| b["occurrences"].as_u64().unwrap() as usize)
                .sum::<usize>(),
            nz
        );
        assert_eq!(info["delta_size"].as_u64().unwrap() as usize, nz);
        let dc = json(&["dcgain", m, "--json"]);
        assert_eq!(dc["dcgain"].as_array().unwrap().len(), ny);
        let poles = json(&["poles", m, "--json"]);
        let list = poles["poles"].as_array().unwrap();
        assert_eq!(list.len(), nx);
        let wn: Vec<f64> = list.iter().map(|p| p["wn"].as_f64().unwrap()).collect();
        assert!(wn.windows(2).all(|w| w[0] <= w[1]), "poles sorted by wn");
        let minreal = json(&["poles", m, "--minreal", "--json"]);
        assert_eq!(
            minreal["poles"].as_array().unwrap().len()
                + minreal["removed"].as_u64().unwrap() as usize,
            nx
        );
        let fr = json(&["freqresp", m, "--wrange", "0.1:100:7", "--json"]);
        assert_eq!(fr["w"].as_array().unwrap().len(), 7);
        assert_eq!(
            fr["re"].as_array().unwrap()[0].as_array().unwrap().len(),
            ny
        );
        let svg = tmp.join(format!(
            "{}.svg",
            model.file_stem().unwrap().to_str().unwrap()
        ));
        let bode = json(&[
            "bode",
            m,
            "--svg",
            svg.to_str().unwrap(),
            "--wrange",
            "0.1:100:50",
            "--io",
            "1:1",
            "--json",
        ]);
        assert_eq!(bode["file"], svg.to_str().unwrap());
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.starts_with("<svg")
                && text.contains("frequency (rad/s)")
                && text.contains("magnitude (dB")
        );
        // Generated code: the files written are the generator's output.
        let out_dir = tmp.join(format!(
            "gen-{}",
            model.file_stem().unwrap().to_str().unwrap()
        ));
        let gen = json(&[
            "codegen",
            m,
            "--lang",
            "rust",
            "--out",
            out_dir.to_str().unwrap(),
            "--json",
        ]);
        let files = gen["files"].as_array().unwrap();
        assert_eq!(files.len(), 1);
        let loaded = sdt::assembly::load(&model).unwrap();
        assert_eq!(
            std::fs::read_to_string(files[0].as_str().unwrap()).unwrap(),
            sdt::codegen::rust(&loaded).unwrap()
        );
        let gen = json(&[
            "codegen",
            m,
            "--lang",
            "c",
            "--out",
            out_dir.to_str().unwrap(),
            "--json",
        ]);
        let files: Vec<&str> = gen["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        assert!(
            files.len() == 2 && files[0].ends_with(".h") && files[1].ends_with(".c"),
            "{files:?}"
        );
        // Human-readable forms work too.
        for cmd in ["check", "info", "eval", "dcgain", "poles", "lft"] {
            let out = sdt(&[cmd, m]);
            assert!(
                out.status.success() && !out.stdout.is_empty(),
                "sdt {cmd} {m}"
            );
        }
    }
}

#[test]
fn json_numbers_round_trip_and_match_the_library() {
    let m = models_dir().join("sc_two_arrays.toml");
    let m = m.to_str().unwrap();
    let eval = json(&["eval", m, "--set", "theta=0.4", "--json"]);
    let model = sdt::assembly::load(std::path::Path::new(m)).unwrap();
    // The CLI's path: substitute the set values, evaluate the rest at their nominal.
    let sys = model
        .substitute(&[("theta", 0.4)])
        .unwrap()
        .nominal()
        .unwrap();
    let a = matrix(&eval["a"]);
    for (i, row) in a.iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            assert_eq!(*x, sys.a()[(i, j)], "A[{i}][{j}] must round-trip exactly");
        }
    }
    // The free base: static gain from the base wrench is the inverse rigid mass, 1/1036 kg^-1 on x.
    let dc = json(&["dcgain", m, "--json"]);
    assert!((dc["dcgain"][0][0].as_f64().unwrap() - 1.0 / 1036.0).abs() < 1e-12);
    // --invert by name and by index give the same model.
    let arm = models_dir().join("chaser_arm.toml");
    let arm = arm.to_str().unwrap();
    let by_name = json(&["eval", arm, "--invert", "Cm1", "--json"]);
    let by_index = json(&["eval", arm, "--invert", "7", "--json"]);
    assert_eq!(by_name["d"], by_index["d"]);
    // The inverted pair swaps its names: the joint acceleration becomes the input.
    assert_eq!(by_name["inputs"][6], "qdd1");
    assert_eq!(by_name["outputs"][6], "Cm1");
}

/// A consumer of `sdt lft --json` can evaluate the model: the upper LFT
/// `M11 + M12 Delta (I - M22 Delta)^-1 M21`, `delta = (v - center) / half_width`
/// with `v` the value or `tan(value / 4)` for an angle, equals `sdt eval`.
#[test]
fn lft_json_evaluates_to_the_model_of_eval() {
    use nalgebra::DMatrix;
    let dense = |v: &serde_json::Value| {
        let rows = matrix(v);
        let cols = rows.first().map_or(0, Vec::len);
        DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j])
    };
    for model in models() {
        let m = model.to_str().unwrap();
        let info = json(&["info", m, "--json"]);
        // A point inside every range, away from the nominal.
        let point: Vec<(String, f64)> = info["params"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let (lo, hi) = (p["lo"].as_f64().unwrap(), p["hi"].as_f64().unwrap());
                (
                    p["name"].as_str().unwrap().to_string(),
                    lo + 0.37 * (hi - lo),
                )
            })
            .collect();
        let sets: Vec<String> = point.iter().map(|(n, v)| format!("{n}={v:e}")).collect();
        let mut args = vec!["eval", m, "--json"];
        for s in &sets {
            args.extend(["--set", s.as_str()]);
        }
        let eval = json(&args);
        let lft = json(&["lft", m, "--json"]);
        let size = |k: &str| lft[k].as_u64().unwrap() as usize;
        let (nx, nu, ny, nz) = (size("nx"), size("nu"), size("ny"), size("nz"));
        let mut deltas = Vec::new();
        for b in lft["blocks"].as_array().unwrap() {
            let name = b["name"].as_str().unwrap();
            let value = point.iter().find(|(n, _)| n == name).unwrap().1;
            let v = if b["angle"].as_bool().unwrap() {
                (value / 4.0).tan()
            } else {
                value
            };
            let delta = (v - b["center"].as_f64().unwrap()) / b["half_width"].as_f64().unwrap();
            deltas.extend(std::iter::repeat_n(
                delta,
                b["occurrences"].as_u64().unwrap() as usize,
            ));
        }
        assert_eq!(deltas.len(), nz);
        let full = dense(&lft["m"]);
        let (n, k) = (nx + ny, nx + nu);
        let delta = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(deltas));
        let m22 = full.view((n, k), (nz, nz)).clone_owned();
        let loop_inv = (DMatrix::identity(nz, nz) - &m22 * &delta)
            .try_inverse()
            .unwrap();
        let abcd = full.view((0, 0), (n, k)).clone_owned()
            + full.view((0, k), (n, nz)) * &delta * loop_inv * full.view((n, 0), (nz, k));
        let parts = [
            ("a", abcd.view((0, 0), (nx, nx)).clone_owned()),
            ("b", abcd.view((0, nx), (nx, nu)).clone_owned()),
            ("c", abcd.view((nx, 0), (ny, nx)).clone_owned()),
            ("d", abcd.view((nx, nx), (ny, nu)).clone_owned()),
        ];
        for (key, got) in parts {
            if got.is_empty() {
                continue;
            }
            let expected = dense(&eval[key]);
            let err = (&got - &expected).norm() / expected.norm().max(f64::MIN_POSITIVE);
            assert!(err < 1e-10, "{m}: {key} from the LFT data: {err:e}");
        }
    }
}

#[test]
fn errors_are_one_line_with_the_place_and_the_status() {
    let dir = std::env::temp_dir().join(format!("sdt-cli-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let example = std::fs::read_to_string(models_dir().join("sc_two_arrays.toml")).unwrap();
    let cases = [
        (example.replace("parent = \"hub.A2\"", "parent = \"hub.A9\""), "joints.sadm2.parent"),
        (example.replace("axis = [0, -1, 0]", "axis = [0, -1.5, 0]"), "joints.sadm2.axis"),
        (example.replace("mass = 18", "mass = -18"), "bodies.sa1"),
        (example.replace("angle = \"theta\"", "angle = \"theta * 2\""), "joints.sadm1.angle"),
        (example.replace("[base]\nbody = \"hub\"", "[base]\nbody = \"nobody\""), "base"),
        (example.replace("orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]", "orientation = [[1, 0, 0], [0, -1, 0], [0, 0, 1]]"), "joints.sadm2.orientation"),
        (example.replace("omega = 19.3", "omega = \"19.3 +\""), "bodies.sa1.modes[1].omega"),
        (example.replace("torque = \"sadm2\"", "torque = \"sadm9\""), "inputs[2].torque"),
        (example.replace("mass = \"m_hub\"", "mass = \"m_hubb\""), "bodies.hub.mass"),
        (example.replace("child = \"sa2.P\"", "child = \"sa1.P\""), "joints.sadm2.child"),
        (example.replace("[joints.sadm2]", "[joints.sadm2x]\nkind = \"clamped\"\nparent = \"sa2.P\"\nchild = \"hub.B\"\n\n[joints.sadm2]"), "joints.sadm2x.child"),
        (example.replace("com = [0, 0, 0]\npoints", "com = [0, 0]\npoints"), "bodies.hub.com"),
        (example.replace("inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]]", "inertia = [[75, 0, 0], [0, 40, 0]]"), "bodies.hub.inertia"),
        (example.replace("inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]]", "inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 200]]"), "bodies.hub"),
        (example.replace("inertia = [[6, 0, 0], [0, 1, 0], [0, 0, 6]]\ncom = [0, 1.75, 0]\npoints = { P = [0, 0, 0] }\ndamping = 0.003\nmodes = [\n  { omega = 5.6,  participation = [0, 0, 2.5, 4.0, 0, 0] }", "inertia = [[6, 0, 0], [0, 1, 0], [0, 0, 6]]\ncom = [0, 1.75, 0]\npoints = { P = [0, 0, 0] }\ndamping = 0.003\nmodes = [\n  { omega = 5.6,  participation = [0, 0, 25, 40, 0, 0] }"), "bodies.sa1"),
    ];
    for (k, (text, key)) in cases.iter().enumerate() {
        assert_ne!(*text, example, "case {k} ({key}) does not change the model");
        let path = dir.join(format!("bad{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = sdt(&["check", path.to_str().unwrap(), "--json"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {key}: {stderr}");
        assert!(out.stdout.is_empty(), "nothing on stdout on error");
        // The first error is the one the case makes; a change that hits
        // both arrays (`mass = -18`) gives one line per array.
        assert!(
            stderr.starts_with(&format!("error: {}: {key}", path.display())),
            "case {key}: {stderr}"
        );
        for line in stderr.lines() {
            assert!(
                line.starts_with(&format!("error: {}: ", path.display())),
                "case {key}: {stderr}"
            );
        }
    }
    let m = models_dir().join("sc_two_arrays.toml");
    let m = m.to_str().unwrap();
    for (args, status) in [
        (vec!["eval", m, "--set", "theta=5"], 2),
        (vec!["eval", m, "--set", "nope=1"], 2),
        (vec!["eval", m, "--set", "theta"], 2),
        (vec!["eval", m, "--invert", "99"], 2),
        (vec!["eval", m, "--invert", "Cm1,7"], 2),
        (vec!["eval", m, "--invert", "Cm1"], 2),
        (vec!["freqresp", m, "--wrange", "1:0.1:3"], 2),
        (vec!["freqresp", m, "--w", "abc"], 2),
        (vec!["bode", m, "--svg", "/nonexistent-dir/x.svg"], 2),
        (vec!["codegen", m, "--lang", "fortran", "--out", "/tmp"], 2),
        (vec!["codegen", m, "--lang", "c", "--out", "/dev/null/x"], 2),
        (vec!["frobnicate", m], 2),
        (vec!["info", "/no/such/file.toml"], 2),
    ] {
        let out = sdt(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(status), "{args:?}: {stderr}");
        assert!(
            out.stdout.is_empty() && stderr.starts_with("error: ") && stderr.lines().count() == 1,
            "{args:?}: {stderr}"
        );
    }
}

/// `sdt codegen` on a state-space JSON file writes the generator's output
/// for that system, given as a `codegen::Source` without parameters.
#[test]
fn codegen_of_a_state_space_file() {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/codegen/random_state_space.json");
    let text = std::fs::read_to_string(&file).unwrap();
    let (name, sys) = sdt::io::state_space::read_json(&text, "f.json", "f").unwrap();
    let lft = sdt::lft::Lft::from(sys);
    let source = sdt::codegen::Source::new(&name, &lft, &[]);
    let out = std::env::temp_dir().join(format!("sdt-cli-ss-codegen-{}", std::process::id()));
    let run = |lang: &str| -> Vec<String> {
        let gen = json(&[
            "codegen",
            file.to_str().unwrap(),
            "--lang",
            lang,
            "--out",
            out.to_str().unwrap(),
            "--json",
        ]);
        gen["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| std::fs::read_to_string(f.as_str().unwrap()).unwrap())
            .collect()
    };
    assert_eq!(run("rust"), vec![sdt::codegen::rust(source).unwrap()]);
    let (h, c) = sdt::codegen::c(source).unwrap();
    assert_eq!(run("c"), vec![h, c]);
    let _ = std::fs::remove_dir_all(&out);
}
