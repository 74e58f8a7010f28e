//! `sdt simulate` (CLI.md): closed-form responses of small model files, the
//! CSV, JSON and SVG outputs, and the errors.

mod common;

use common::{json, model, sdt, text};

/// A rigid arm on a hinge with a torsional spring-damper (`k`, `c`) on a
/// clamped hub, driven by the hinge torque: `J theta'' + c theta' + k theta
/// = tau` with `J = Izz + m |com|^2 = 0.7 + 5 * 0.5^2 = 1.95 kg m^2` about
/// the hinge axis.
const SPRING: &str = r#"
name = "spring_arm"

[bodies.hub]
kind = "rigid"
mass = 100
inertia = [[10, 0, 0], [0, 12, 0], [0, 0, 14]]
com = [0, 0, 0]
points = { O = [0, 0, 0], J = [1, 0, 0] }

[bodies.arm]
kind = "rigid"
mass = 5
inertia = [[0.5, 0, 0], [0, 0.6, 0], [0, 0, 0.7]]
com = [0.5, 0, 0]
points = { P = [0, 0, 0] }

[joints.hinge]
kind = "revolute"
parent = "hub.J"
child = "arm.P"
axis = [0, 0, 1]
mechanism = { stiffness = 7.5, damping = 0.9 }

[base]
body = "hub"
point = "O"
free = false

[[inputs]]
name = "Cm"
torque = "hinge"

[[outputs]]
name = "angle"
joint_angle = "hinge"
"#;

/// One free rigid body: wrench in at its centre of mass, rate and attitude
/// out (integrators: a singular A).
const HUB: &str = r#"
name = "free_hub"

[bodies.hub]
kind = "rigid"
mass = 100
inertia = [[10, 0, 0], [0, 12, 0], [0, 0, 14]]
com = [0, 0, 0]
points = { O = [0, 0, 0] }

[base]
body = "hub"
point = "O"
free = true

[[inputs]]
name = "W"
wrench = "hub.O"

[[outputs]]
name = "w"
rate = "hub.O"

[[outputs]]
name = "q"
attitude = "hub.O"
"#;

fn write(dir: &std::path::Path, name: &str, body: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p.display().to_string()
}

fn tmp() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sdt-simulate-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn the_spring_arm_step_response_is_the_closed_form() {
    let dir = tmp();
    let m = write(&dir, "spring_arm.toml", SPRING);
    let (j, k, c) = (1.95f64, 7.5f64, 0.9f64);
    let (t0, amp) = (0.0371, 2.0);
    let v = json(&[
        "simulate",
        &m,
        "--t-end",
        "10",
        "--dt",
        "0.02",
        "--input",
        &format!("Cm=step({t0}, {amp})"),
        "--json",
    ]);
    let (t, y) = (numbers(&v["t"]), &v["y"]);
    assert_eq!(t.len(), 501);
    assert_eq!(v["outputs"][0], "angle");
    let w = (k / j).sqrt();
    let zeta = c / (2.0 * (k * j).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    for (i, &ti) in t.iter().enumerate() {
        let tau = ti - t0;
        let want = if tau < 0.0 {
            0.0
        } else {
            amp / k
                * (1.0
                    - (-zeta * w * tau).exp()
                        * ((wd * tau).cos() + zeta * w / wd * (wd * tau).sin()))
        };
        let got = y[i][0].as_f64().unwrap();
        assert!(
            (got - want).abs() <= 1e-9 * amp / k,
            "angle({ti}) = {got} vs {want}"
        );
    }
}

#[test]
fn a_free_hub_under_a_torque_pulse_spins_at_impulse_over_inertia() {
    let dir = tmp();
    let m = write(&dir, "free_hub.toml", HUB);
    // Edges at 0.1234 and 0.6234, inside steps of 0.05.
    let (t0, width, amp, izz) = (0.1234, 0.5, 3.0, 14.0);
    let v = json(&[
        "simulate",
        &m,
        "--t-end",
        "2",
        "--dt",
        "0.05",
        "--input",
        &format!("W(6)=pulse({t0}, {width}, {amp})"),
        "--json",
    ]);
    let outputs: Vec<&str> = v["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    let rate = outputs.iter().position(|n| *n == "w(6)").unwrap();
    let angle = outputs.iter().position(|n| *n == "q(6)").unwrap();
    let last = numbers(&v["y"][40]);
    let want = amp * width / izz;
    assert!(
        (last[rate] - want).abs() < 1e-9 * want,
        "rate {} vs {want}",
        last[rate]
    );
    // After the pulse the angle grows at that rate from the impulse's
    // centre of time: q = want (t - t0 - width / 2).
    let q = want * (2.0 - t0 - width / 2.0);
    assert!(
        (last[angle] - q).abs() < 1e-9 * q,
        "angle {} vs {q}",
        last[angle]
    );
    for (i, x) in last.iter().enumerate() {
        if i != rate && i != angle {
            assert!(x.abs() < 1e-12, "{}: {x}", outputs[i]);
        }
    }
}

#[test]
fn csv_svg_and_a_scheduled_run() {
    let dir = tmp();
    let (csv, svg) = (dir.join("run.csv"), dir.join("run.svg"));
    let m = model("sc_two_arrays.toml");
    let out = sdt(&[
        "simulate",
        &m,
        "--t-end",
        "1",
        "--dt",
        "0.01",
        "--input",
        "Cm1=sine(2, 5.6)",
        "--input",
        "W_B(4)=pulse(0.1, 0.2, 10)",
        "--schedule",
        "theta=0.2+0.1*t",
        "--out",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let table = std::fs::read_to_string(&csv).unwrap();
    let mut lines = table.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,Xdd_B(1),Xdd_B(2),Xdd_B(3),Xdd_B(4),Xdd_B(5),Xdd_B(6)"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 101);
    assert!((rows[100][0] - 1.0).abs() < 1e-12);
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.contains("time (s)") && plot.contains("Xdd_B(6)"));
    // One panel per output unit (the hub's linear and angular accelerations).
    assert!(plot.contains("output (m/s^2)") && plot.contains("output (rad/s^2)"));
    // Every legend entry is to the right of the data area of its panel. In
    // plotters' SVG (no classes) the frame of a panel is its unfilled
    // `<rect>`, a legend entry the `<text>` of font size LEGEND_FONT.
    let attribute = |tag: &str, name: &str| -> f64 {
        let start = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        tag[start..].split('"').next().unwrap().parse().unwrap()
    };
    let tags: Vec<&str> = plot
        .split('<')
        .skip(1)
        .map(|t| &t[..t.find('>').unwrap()])
        .collect();
    let frame = tags
        .iter()
        .find(|t| t.starts_with("rect ") && t.contains(" fill=\"none\""))
        .unwrap();
    let right = attribute(frame, "x") + attribute(frame, "width");
    let legend = sdt_cli::plot::figure::LEGEND_FONT;
    let entries: Vec<&&str> = tags
        .iter()
        .filter(|t| t.starts_with("text ") && (attribute(t, "font-size") - legend).abs() < 1e-6)
        .collect();
    assert_eq!(entries.len(), 6);
    for entry in entries {
        let x = attribute(entry, "x");
        assert!(
            x > right,
            "legend entry at x = {x}, data area ends at {right}"
        );
    }
    // The same run as JSON: the CSV's numbers round-trip.
    let v = json(&[
        "simulate",
        &m,
        "--t-end",
        "1",
        "--dt",
        "0.01",
        "--input",
        "Cm1=sine(2, 5.6)",
        "--input",
        "W_B(4)=pulse(0.1, 0.2, 10)",
        "--schedule",
        "theta=0.2+0.1*t",
        "--json",
    ]);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[1..], numbers(&v["y"][k])[..]);
    }
}

#[test]
fn errors_name_the_option_and_the_reason() {
    let dir = tmp();
    let hub = write(&dir, "free_hub_err.toml", HUB);
    let m = model("sc_two_arrays.toml");
    let cases: Vec<(Vec<&str>, u8, &str)> = vec![
        (vec!["--input", "Cm3=step(0, 1)"], 2, "did you mean `Cm1`"),
        (
            vec!["--input", "Cm1=step(0)"],
            2,
            "--input Cm1=step(0): signal `step(0)`: step takes 2 arguments",
        ),
        (vec!["--input", "Cm1"], 2, "expected NAME=SIGNAL"),
        (
            vec!["--schedule", "thetaa=t"],
            2,
            "--schedule thetaa=t: `thetaa` is not a parameter",
        ),
        (vec!["--schedule", "theta=x*t"], 2, "`x` is not known"),
        (vec!["--schedule", "m_hub=t"], 2, "outside its range"),
        (
            vec!["--set", "theta=0.1", "--schedule", "theta=t"],
            2,
            "fixed by --set",
        ),
        (vec!["--x0", "1,2"], 2, "--x0: 2 values for the 16 states"),
    ];
    for (extra, status, want) in cases {
        let mut args = vec!["simulate", m.as_str(), "--t-end", "1", "--dt", "0.1"];
        args.extend(extra.iter().copied());
        let out = sdt(&args);
        let err = text(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(i32::from(status)),
            "{extra:?}: {err}"
        );
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(out.stdout.is_empty());
    }
    for (t_end, dt, want) in [
        ("1", "0", "--dt 0"),
        ("1", "-1", "--dt -1"),
        ("0.01", "0.1", "--t-end 0.01"),
    ] {
        let (t_end, dt) = (format!("--t-end={t_end}"), format!("--dt={dt}"));
        let out = sdt(&["simulate", &m, &t_end, &dt]);
        assert_eq!(out.status.code(), Some(2));
        assert!(text(&out.stderr).contains(want), "{}", text(&out.stderr));
    }
    // States hub.O.1..6 integrate the rate, 7..18 the attitude (angle,
    // then its rate, per component): an attitude rate of 1e308 rad/s
    // makes the angle overflow after 1.8 s, at the step ending at 2 s.
    let mut x0 = vec!["0"; 18];
    x0[17] = "1e308";
    let x0 = x0.join(",");
    let out = sdt(&["simulate", &hub, "--t-end", "3", "--dt", "0.5", "--x0", &x0]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("not finite") && err.contains("at t = 2 s"),
        "{err}"
    );
}
