//! Tutorial 11 of the SDTlib guide: the four-bar mechanism, rigid and
//! flexible, grounded and free in space (FourRigidBars, FourFlexibleBars,
//! FourRigidBarsFree, FourFlexibleBarsFree).
//!
//! The guide closes the rigid grounded loop with a "very big mass" at the
//! tip of link 3 and prints joint accelerations that spread around
//! 4.3895 (4.3859 to 4.3931 at 170 degrees); sdt closes it exactly (a rigid
//! closure solved through its constraint wrench), so the three joint
//! accelerations are equal, `1/I = 4.389510` rad/s^2 per N m at every angle,
//! and the closure force is `-(2/3) cot(theta)` N along link 3. The free
//! mechanism's apparent masses at P1 (joint 1 free, and locked) are checked
//! against a rigid-body computation written here (the 7x7 mass matrix of
//! the floating parallelogram from each bar's velocity, and its Schur
//! complement), the spring closure's four poles against the guide's, and
//! the flexible four-bars (beams) against the guide's frequencies and
//! static gains.
//!
//! Model files: `examples/tutorials/tut11_four_bar*.toml` (the guide's data
//! are complete but for the closure constants of 11.4: k = 1e4 N/m and
//! c = 140 N s/m reproduce its printed poles).
//!
//! Run: `cargo run --release --example tutorial11_four_bars`

#[path = "tutorials/report.rs"]
mod report;

use std::f64::consts::{FRAC_PI_4, PI};
use std::path::Path;

use nalgebra::{DMatrix, Matrix3, Vector3};
use report::Report;
use sdt::assembly::{self, Model};
use sdt::linsys::StateSpace;
use sdt::{Error, Result};

/// Bar section side (m), density (kg/m^3), lengths l1 = l3 and l2 = l0 (m).
const H: f64 = 0.01;
const RHO: f64 = 2700.0;
const L1: f64 = 0.75;
const L2: f64 = 1.0;

fn main() {
    report::main_with(run)
}

fn load(name: &str) -> Result<Model> {
    assembly::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/tutorials")
            .join(name),
    )
}

/// Crank inertia of the grounded parallelogram (kg m^2): bars 1 and 3 turn
/// about their ground pivots, bar 2 translates; `k = 1` keeps the bars'
/// section inertia `m h^2 / 12`, `k = 0` drops it (thin bars, as a beam
/// without rotary inertia of its section).
fn crank_inertia(k: f64) -> f64 {
    let (m1, m2) = (RHO * L1 * H * H, RHO * L2 * H * H);
    2.0 * m1 * (L1 * L1 / 3.0 + k * H * H / 12.0) + m2 * L1 * L1
}

/// `[thdd1, thdd2, thdd3, Fx3, Fy3]` per N m of the joint-1 torque of the
/// grounded four-bar, closed form (TUTORIALS.md 11.2).
fn grounded_gain(theta: f64, k: f64) -> [f64; 5] {
    let i = crank_inertia(k);
    let m3 = RHO * L1 * H * H;
    let fy = -m3 * (L1 / 6.0 - k * H * H / (12.0 * L1)) / i;
    [1.0 / i, 1.0 / i, 1.0 / i, -2.0 / (3.0 * theta.tan()), fy]
}

fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The 7x7 mass matrix of the free rigid four-bar at crank angle `theta`,
/// coordinates `[v_P1 (3), w (3), thetad]` in link 0's frame R0 (origin at
/// P1, link 0 along -x0 to P0, the mechanism on the -y0 side), from each
/// bar's centre-of-mass velocity `v - [c]x w + thetad dc/dtheta` and its
/// angular velocity `w + e thetad z` (`e = 1` for the turning bars 1 and 3,
/// 0 for the translating bar 2 and for link 0).
fn free_mass_matrix(theta: f64) -> DMatrix<f64> {
    let (s, c) = theta.sin_cos();
    let bar = |l: f64| {
        let m = RHO * l * H * H;
        let j = Matrix3::from_diagonal(&Vector3::new(
            m * H * H / 6.0,
            m * (H * H + l * l) / 12.0,
            m * (H * H + l * l) / 12.0,
        ));
        (m, j)
    };
    // (mass, inertia at the centre of mass in the bar's frame, bar frame in
    // R0, centre of mass, its derivative in theta, e).
    let bars = [
        (
            bar(L2),
            rot_z(0.0),
            Vector3::new(-L2 / 2.0, 0.0, 0.0),
            Vector3::zeros(),
            0.0,
        ),
        (
            bar(L1),
            rot_z(PI + theta),
            Vector3::new(-c, -s, 0.0) * (L1 / 2.0),
            Vector3::new(s, -c, 0.0) * (L1 / 2.0),
            1.0,
        ),
        (
            bar(L2),
            rot_z(PI),
            Vector3::new(-c * L1 - L2 / 2.0, -s * L1, 0.0),
            Vector3::new(s, -c, 0.0) * L1,
            0.0,
        ),
        (
            bar(L1),
            rot_z(theta),
            Vector3::new(-L2 - c * L1 / 2.0, -s * L1 / 2.0, 0.0),
            Vector3::new(s, -c, 0.0) * (L1 / 2.0),
            1.0,
        ),
    ];
    let mut mass = DMatrix::zeros(7, 7);
    for ((m, j), r, com, dcom, e) in bars {
        let mut jv = DMatrix::zeros(3, 7);
        let mut jw = DMatrix::zeros(3, 7);
        let cx = -skew(&com);
        for i in 0..3 {
            jv[(i, i)] = 1.0;
            jw[(i, 3 + i)] = 1.0;
            for k in 0..3 {
                jv[(i, 3 + k)] = cx[(i, k)];
            }
            jv[(i, 6)] = dcom[i];
        }
        jw[(2, 6)] = e;
        let j0 = r * j * r.transpose();
        let j0 = DMatrix::from_fn(3, 3, |a, b| j0[(a, b)]);
        mass += jv.transpose() * &jv * m + jw.transpose() * j0 * &jw;
    }
    mass
}

/// The 6x6 apparent mass at P1 with joint 1 free (the Schur complement of
/// the crank coordinate) and locked (the rigid composite).
fn apparent_masses(theta: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let m = free_mass_matrix(theta);
    let locked = m.view((0, 0), (6, 6)).clone_owned();
    let coupling = m.view((0, 6), (6, 1)).clone_owned();
    let free = &locked - &coupling * coupling.transpose() / m[(6, 6)];
    (free, locked)
}

/// The static gain of `sys` (an integrating channel is an error).
fn gain(sys: &StateSpace, what: &str) -> Result<DMatrix<f64>> {
    sys.dcgain()?.matrix().ok_or_else(|| Error::Numerical {
        context: what.to_string(),
        reason: "a channel integrates".to_string(),
    })
}

/// Largest entry of `|a - b|`.
fn max_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max()
}

/// The frequencies (rad/s) of the pole pairs, increasing.
fn pair_frequencies(sys: &StateSpace) -> Result<Vec<f64>> {
    let mut w: Vec<f64> = sys
        .damp()?
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.wn)
        .collect();
    w.sort_by(f64::total_cmp);
    Ok(w)
}

/// The guide's 4-digit apparent masses at P1, theta = pi/4 (11.4): row,
/// column (from 1) and the printed value, upper triangle, zeros omitted.
const GUIDE_FREE: [(usize, usize, &str); 11] = [
    (1, 1, "0.6694"),
    (1, 2, "0.2756"),
    (1, 6, "-0.1378"),
    (2, 2, "0.6694"),
    (2, 6, "-0.3347"),
    (3, 3, "0.945"),
    (3, 4, "-0.2506"),
    (3, 5, "0.7231"),
    (4, 4, "0.1139"),
    (4, 5, "-0.2392"),
    (5, 5, "0.747"),
];
const GUIDE_LOCKED: [(usize, usize, &str); 3] =
    [(1, 6, "0.2506"), (2, 6, "-0.7231"), (6, 6, "0.8609")];

/// Tutorial 11: the four four-bars.
pub fn run() -> Result<Report> {
    let mut r = Report::new("Tutorial 11 - the four-bar mechanism");

    // 11.2: rigid, grounded.
    let rigid = load("tut11_four_bar.toml")?;
    r.text("11.2 rigid, grounded: the guide closes the loop with a big mass, sdt exactly");
    r.text(format!(
        "  Gu: {} states, theta {} occurrences (guide: 16, 8 after simplify(Gu.d, 'full'))",
        rigid.lft.nx(),
        rigid.occurrences("theta")
    ));
    r.count("  Gu states", rigid.lft.nx(), 0, "the guide");
    let guide_rows = [
        (10.0, "4.3909 4.3931 4.3903 -3.7801 -0.1111"),
        (45.0, "4.3896 4.3897 4.3896 -0.6666 -0.1111"),
        (90.0, "4.3895 4.3895 4.3895 -0.0000 -0.1111"),
        (135.0, "4.3896 4.3895 4.3894 0.6666 -0.1111"),
        (170.0, "4.3909 4.3888 4.3859 3.7801 -0.1111"),
    ];
    let names = ["thdd1", "thdd2", "thdd3", "Fx3", "Fy3"];
    for (degrees, guide) in guide_rows {
        let theta = f64::to_radians(degrees);
        let d = rigid.lft.eval(&[("theta", theta)])?.d().clone();
        let exact = grounded_gain(theta, 1.0);
        r.text(format!(
            "  theta = {degrees} deg, guide (big mass): {guide}"
        ));
        for (k, name) in names.iter().enumerate() {
            r.exact(
                format!("    {name} per N m"),
                d[(k, 0)],
                exact[k],
                1e-9 * exact[k].abs().max(1.0),
                "planar closed form, TUTORIALS.md 11.2",
            );
        }
    }

    // 11.3: flexible, grounded (beams).
    let flexible = load("tut11_four_bar_flexible.toml")?;
    let g = flexible.lft.eval(&[("theta", FRAC_PI_4)])?;
    r.text("11.3 flexible, grounded (three beams, 10 modes each), theta = pi/4");
    r.count("  G states", g.nx(), 60, "the guide");
    r.text(format!(
        "  theta occurrences: {} (guide: 32)",
        flexible.occurrences("theta")
    ));
    let reduced = g.minreal(None)?;
    r.count(
        "  minreal(G) states",
        reduced.system.nx(),
        30,
        "the guide (Gxy)",
    );
    let in_plane = pair_frequencies(&reduced.system)?;
    let guide_in_plane = [
        "166", "258", "310", "582", "1.03e3", "1.09e3", "2.02e3", "3.41e3", "3.57e3", "3.95e3",
        "6.96e3", "7.29e3", "1.05e4", "1.08e4", "1.59e4",
    ];
    for (k, printed) in guide_in_plane.iter().enumerate() {
        let w = in_plane.get(k).copied().unwrap_or(f64::NAN);
        r.guide(format!("    in-plane pair {} (rad/s)", k + 1), w, printed);
    }
    let dc = gain(&reduced.system, "dcgain(Gxy)")?;
    let thin = grounded_gain(FRAC_PI_4, 0.0);
    for (k, printed) in ["4.3896", "4.3896", "4.3896", "-0.6667", "-0.1111"]
        .iter()
        .enumerate()
    {
        r.guide(format!("  dcgain(Gxy) {}", names[k]), dc[(k, 0)], printed);
        r.exact(
            format!("  dcgain(Gxy) {}", names[k]),
            dc[(k, 0)],
            thin[k],
            1e-9,
            "thin-bar closed form (a beam has no section rotary inertia)",
        );
    }

    // 11.4: rigid, free in space.
    let free = load("tut11_four_bar_free.toml")?;
    let g0 = free.lft.eval(&[("theta", FRAC_PI_4)])?;
    r.text(
        "11.4 rigid, free in space, theta = pi/4; apparent masses at P1 in R0 (kg, kg m, kg m^2)",
    );
    let (free_exact, locked_exact) = apparent_masses(FRAC_PI_4);
    let joint_free = g0
        .invio(&[0, 1, 2, 3, 4, 5])?
        .d()
        .view((0, 0), (6, 6))
        .clone_owned();
    let joint_locked = g0
        .invio(&[0, 1, 2, 3, 4, 5, 6])?
        .d()
        .view((0, 0), (6, 6))
        .clone_owned();
    r.exact(
        "  joint 1 free: largest difference to the rigid-body Schur complement",
        max_diff(&joint_free, &free_exact),
        0.0,
        1e-10,
        "7x7 mass matrix of the floating parallelogram",
    );
    r.exact(
        "  joint 1 locked: largest difference to the rigid composite",
        max_diff(&joint_locked, &locked_exact),
        0.0,
        1e-10,
        "7x7 mass matrix, the 6x6 block",
    );
    for (i, j, printed) in GUIDE_FREE {
        r.guide(
            format!("  free M({i},{j})"),
            joint_free[(i - 1, j - 1)],
            printed,
        );
    }
    for (i, j, printed) in GUIDE_LOCKED {
        r.guide(
            format!("  locked M({i},{j})"),
            joint_locked[(i - 1, j - 1)],
            printed,
        );
    }
    r.guide(
        "  total mass m0 + m1 + m2 + m3",
        joint_locked[(0, 0)],
        "0.9450",
    );
    let clamped = g0.invio(&[0, 1, 2, 3, 4, 5])?;
    let exact = grounded_gain(FRAC_PI_4, 1.0);
    for (k, name) in names.iter().enumerate() {
        r.exact(
            format!("  link 0 clamped: {name} per N m"),
            clamped.d()[(6 + k, 6)],
            exact[k],
            1e-9,
            "the grounded four-bar's closed form",
        );
    }
    let spring = load("tut11_four_bar_free_spring.toml")?
        .lft
        .eval(&[("theta", FRAC_PI_4)])?;
    r.text("  spring closure k = 1e4 N/m, c = 140 N s/m on x, y (the guide's constants are lost):");
    r.count("  G states", spring.nx(), 4, "the guide");
    let mut poles: Vec<f64> = spring.poles()?.iter().map(|p| p.re).collect();
    poles.sort_by(|a, b| b.total_cmp(a));
    for (k, printed) in ["-73.0", "-75.6", "-1.31e3", "-3.36e3"].iter().enumerate() {
        r.guide(
            format!("    pole {} (1/s)", k + 1),
            poles.get(k).copied().unwrap_or(f64::NAN),
            printed,
        );
    }
    let spring_gain = gain(&spring, "dcgain of the spring closure")?;
    r.exact(
        "  static gain: spring closure against the rigid pin, largest difference",
        max_diff(&spring_gain, &gain(&g0, "dcgain of the pin closure")?),
        0.0,
        1e-9,
        "the static gain does not depend on k and c",
    );

    // 11.5: flexible, free in space.
    let flexible_free = load("tut11_four_bar_free_flexible.toml")?;
    let gf = flexible_free.lft.eval(&[("theta", FRAC_PI_4)])?;
    r.text("11.5 flexible, free in space (four beams), theta = pi/4");
    r.count("  G states", gf.nx(), 80, "the guide");
    r.text(format!(
        "  theta occurrences: {} (guide: 64)",
        flexible_free.occurrences("theta")
    ));
    // The beam link 0 runs from P1 to P0, its frame is R0 turned by pi
    // about z: x, y, rx, ry change sign.
    let flip = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        -1.0, -1.0, 1.0, -1.0, -1.0, 1.0,
    ]));
    let static_free = gain(&gf.invio(&[0, 1, 2, 3, 4, 5])?, "dcgain of invio(G, 1:6)")?;
    let static_locked = gain(
        &gf.invio(&[0, 1, 2, 3, 4, 5, 6])?,
        "dcgain of invio(G, 1:7)",
    )?;
    let beam_free = &flip * static_free.view((0, 0), (6, 6)) * &flip;
    let beam_locked = &flip * static_locked.view((0, 0), (6, 6)) * &flip;
    for (i, j, printed) in GUIDE_FREE {
        r.guide(
            format!("  free M({i},{j})"),
            beam_free[(i - 1, j - 1)],
            printed,
        );
    }
    for (i, j, printed) in GUIDE_LOCKED {
        r.guide(
            format!("  locked M({i},{j})"),
            beam_locked[(i - 1, j - 1)],
            printed,
        );
    }
    Ok(r)
}
