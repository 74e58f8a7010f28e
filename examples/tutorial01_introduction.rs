//! Tutorial 1 of the SDTlib guide, the introduction: a rigid base carrying
//! one flexible appendage, its one-port (effective-mass) model, the direct
//! and inverse models of the assembly, its poles and Bode plot.
//!
//! The guide sets out the concepts without numbers; here the appendage is
//! tutorial 5's spring-mass element (k = 1 N/m, m_P = 2 kg, m_C = 3 kg) on a
//! 10 kg base. The model is built twice: from the model file
//! `examples/tutorials/tut01_introduction.toml` at run time, and from the
//! same description written with `sdt_model!`, checked and assembled at
//! compile time into specialised code; the two agree to rounding. Checked
//! against the closed forms of the guide's concepts: the appendage's
//! one-port model `D(s) = m_P + m_C w_C^2 / (s^2 + w_C^2)`, the inverse
//! model `1 / (m_B + D(s))` along x, and the free mode
//! `w^2 = k (1 / (m_B + m_P) + 1 / m_C)`. The Bode plot of the x channel is
//! written to `target/tutorials/tutorial01_bode.svg`.
//!
//! Run: `cargo run --release --example tutorial01_introduction`

#[path = "tutorials/report.rs"]
mod report;

use std::ffi::OsStr;
use std::path::Path;

use report::Report;
use sdt::assembly;
use sdt::runtime::GeneratedModel;
use sdt::{Error, Result};

/// Spring stiffness (N/m), appendage masses at P and C, base mass (kg).
const K: f64 = 1.0;
const M_P: f64 = 2.0;
const M_C: f64 = 3.0;
const M_B: f64 = 10.0;

// The same model as tut01_introduction.toml, checked and assembled at
// compile time: a mistake in it is a compile error at its tokens.
sdt::sdt_model! {
    name = "tut01_introduction",
    constants: { k = 1.0, m_P = 2.0, m_C = 3.0, m_B = 10.0 },
    bodies: {
        base: {
            kind = rigid,
            mass = m_B,
            inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            com = [0, 0, 0],
            points: { O = [0, 0, 0], A = [0.5, 0, 0] },
        },
        z: {
            kind = flexible,
            mass = m_P + m_C,
            inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            com = [m_C / (m_P + m_C), 0, 0],
            points: { P = [0, 0, 0] },
            damping = 0,
            modes = [{ omega = "sqrt(k / m_C)", participation = ["sqrt(m_C)", 0, 0, 0, 0, 0] }],
        },
    },
    joints: { root: { kind = clamped, parent = base.A, child = z.P } },
    base: { body = base, point = O, free = true },
    inputs: [{ name = "W_O", wrench = base.O }],
    outputs: [{ name = "Xdd_O", accel = base.O }],
}

fn main() {
    report::main_with(run)
}

/// The appendage's one-port model along x at `s = j w`.
fn one_port(w: f64) -> f64 {
    let wc2 = K / M_C;
    M_P + M_C * wc2 / (wc2 - w * w)
}

/// Tutorial 1: the model from a file and from the macro, its one-port and
/// inverse models, poles and Bode plot.
pub fn run() -> Result<Report> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials");
    let mut r = Report::new("Tutorial 1 - introduction: a rigid base with one flexible appendage");
    r.text(format!(
        "data (the guide gives none): base m_B = {M_B} kg, appendage k = {K} N/m, m_P = {M_P} kg, m_C = {M_C} kg along x"
    ));

    // The appendage alone: inverting the six channels of its free model
    // gives the direct model at P (acceleration in, wrench out).
    let appendage = assembly::load(&dir.join("tut01_appendage.toml"))?
        .lft
        .nominal()?;
    let direct = appendage.invio(&[0, 1, 2, 3, 4, 5])?;
    let w = [0.0, 0.3, 2.0];
    let fr = direct.freqresp(&w)?;
    for (wk, g) in w.iter().zip(&fr.response) {
        r.exact(
            format!("one-port D(j {wk}) along x (kg)"),
            g[(0, 0)].re,
            one_port(*wk),
            1e-12,
            "m_P + m_C w_C^2 / (w_C^2 - w^2)",
        );
    }
    r.exact(
        "one-port at high frequency, D(j 1e4) (kg)",
        direct.freqresp(&[1e4])?.response[0][(0, 0)].re,
        M_P,
        1e-6,
        "m_P: the mode no longer follows",
    );

    // The assembly from the file.
    let model = assembly::load(&dir.join("tut01_introduction.toml"))?;
    let sys = model.lft.nominal()?;
    r.count(
        "states of the base with the appendage",
        sys.nx(),
        2,
        "one mode",
    );
    let poles = sys.poles()?;
    let w_free = poles.iter().map(|p| p.im.abs()).fold(0.0, f64::max);
    r.exact(
        "free mode (rad/s)",
        w_free,
        (K * (1.0 / (M_B + M_P) + 1.0 / M_C)).sqrt(),
        1e-12,
        "two masses m_B + m_P and m_C on the spring",
    );
    r.exact(
        "damping of the free mode (real part, 1/s)",
        poles.iter().map(|p| p.re.abs()).fold(0.0, f64::max),
        0.0,
        1e-12,
        "undamped appendage",
    );
    let w = [0.1, 0.5, 1.5];
    let inverse = sys.freqresp(&w)?;
    for (wk, g) in w.iter().zip(&inverse.response) {
        r.exact(
            format!("inverse model Xdd_O(1)/W_O(1) at j {wk} (1/kg)"),
            g[(0, 0)].re,
            1.0 / (M_B + one_port(*wk)),
            1e-12,
            "1 / (m_B + D(s))",
        );
    }

    // The same model from sdt_model!: the generated code against the file.
    let p = tut01_introduction::Tut01Introduction::nominal();
    let mut worst = 0.0f64;
    for (wk, g) in w.iter().zip(&inverse.response) {
        let (generated, status) = tut01_introduction::Tut01Introduction::freq_response(&p, *wk);
        if !status.is_ok() {
            return Err(Error::Numerical {
                context: "sdt_model! frequency response".into(),
                reason: format!("status {status:?}"),
            });
        }
        for (i, row) in generated.iter().enumerate() {
            for (j, z) in row.iter().enumerate() {
                worst = worst.max((z - g[(i, j)]).norm() / g[(i, j)].norm().max(1e-300).max(1e-3));
            }
        }
    }
    r.exact(
        "sdt_model! against the file: largest relative difference of G(j w)",
        worst,
        0.0,
        1e-12,
        "one description, compiled or loaded",
    );

    // The Bode plot of the x channel.
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/tutorials");
    std::fs::create_dir_all(&out).map_err(|e| Error::Numerical {
        context: format!("creating {}", out.display()),
        reason: e.to_string(),
    })?;
    let svg = out.join("tutorial01_bode.svg");
    let file = dir.join("tut01_introduction.toml");
    let cli = sdt_cli::run([
        OsStr::new("sdt"),
        OsStr::new("bode"),
        file.as_os_str(),
        OsStr::new("--svg"),
        svg.as_os_str(),
        OsStr::new("--io"),
        OsStr::new("1:1"),
    ]);
    if cli.status != 0 {
        return Err(Error::Numerical {
            context: "sdt bode".into(),
            reason: cli.stderr.join("; "),
        });
    }
    r.text(format!("Bode plot of Xdd_O(1) / W_O(1): {}", svg.display()));
    Ok(r)
}
