//! Tutorial 6 of the SDTlib guide (SpaceRobot): a six-joint robotic arm on a
//! chaser spacecraft.
//!
//! The guide assembles a rigid chaser and a serial arm of six rigid links on
//! revolute joints (inputs: the wrench at the chaser's point B and the six
//! joint torques; outputs: B's acceleration and the six joint
//! accelerations), inverts every channel to get the 12x12 mass matrix
//! `Mu = inv(Gu)` (0 states, 16 occurrences of each `tan(theta_i/4)`),
//! prints it at the nominal configuration (all angles 0), the arm's matrix
//! with the chaser clamped and free, and searches the worst case of the
//! apparent inertia about y_B, `Mu(5,5)`, over the joint angles: MATLAB's
//! `wcgain` returned 8.1894e3 at a random-looking configuration and missed
//! the obvious worst case, which `wcpeak` found (4.4431e4 at theta2 ~ pi/2).
//!
//! The guide lost the chaser's and the links' data, so sdt uses the bundled
//! arm `examples/models/chaser_arm.toml` (an 800 kg chaser, links of 12, 9,
//! 7, 2.5, 2 and 3 kg; its outputs are those of the guide). sdt inverts all
//! channels of the LFT (`Lft::invio`), prints the 12x12 at all angles 0 and
//! checks every entry against the mass matrix computed here by hand from
//! the link data (forward kinematics and the Jacobians of the links'
//! centres of mass, `M = sum J^T D J`), then its symmetry and positive
//! definiteness, and the Schur-complement relation between the chaser-clamped
//! and chaser-free arm matrices. It searches the worst case of `Mu(5,5)` over
//! the six angles with `sdt::analysis::worst_case` and compares it with the
//! hand formula at the point found and with a grid over the angles.
//!
//! Run: `cargo run --release --example tutorial06_chaser_arm`

#[path = "tutorials/report.rs"]
mod report;

use std::path::Path;

use nalgebra::{DMatrix, Matrix3, Vector3};
use report::Report;
use sdt::prelude::*;

fn main() {
    report::main_with(run)
}

/// `[v]x`, the cross-product matrix.
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation by `angle` about the unit `axis` (Rodrigues).
fn rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let k = skew(axis);
    Matrix3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}

/// One body of the bundled arm's data (examples/models/chaser_arm.toml).
struct Link {
    mass: f64,
    inertia: Matrix3<f64>,
    com: Vector3<f64>,
    /// The parent's joint point, in the parent's frame (the child's joint
    /// point is its origin).
    joint_at: Vector3<f64>,
    /// The joint axis, parent frame.
    axis: Vector3<f64>,
}

fn diag(x: f64, y: f64, z: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(x, y, z))
}

/// The chaser (mass, inertia at its centre of mass, centre of mass from B).
fn chaser() -> (f64, Matrix3<f64>, Vector3<f64>) {
    (
        800.0,
        Matrix3::new(520.0, 12.0, -8.0, 12.0, 610.0, 5.0, -8.0, 5.0, 480.0),
        Vector3::new(0.02, -0.01, 0.0),
    )
}

/// The six links, from the base: base_link on the chaser's point S, then
/// upper_arm, forearm, wrist1, wrist2, tool.
fn links() -> [Link; 6] {
    let v = Vector3::new;
    [
        Link {
            mass: 12.0,
            inertia: diag(0.08, 0.08, 0.06),
            com: v(0.0, 0.0, 0.1),
            joint_at: v(0.9, 0.2, 0.6),
            axis: Vector3::z(),
        },
        Link {
            mass: 9.0,
            inertia: diag(0.02, 0.78, 0.78),
            com: v(0.5, 0.0, 0.0),
            joint_at: v(0.0, 0.0, 0.2),
            axis: Vector3::y(),
        },
        Link {
            mass: 7.0,
            inertia: diag(0.015, 0.6, 0.6),
            com: v(0.45, 0.0, 0.0),
            joint_at: v(1.0, 0.0, 0.0),
            axis: Vector3::y(),
        },
        Link {
            mass: 2.5,
            inertia: diag(0.004, 0.006, 0.006),
            com: v(0.06, 0.0, 0.0),
            joint_at: v(0.9, 0.0, 0.0),
            axis: Vector3::x(),
        },
        Link {
            mass: 2.0,
            inertia: diag(0.003, 0.004, 0.004),
            com: v(0.05, 0.0, 0.0),
            joint_at: v(0.12, 0.0, 0.0),
            axis: Vector3::y(),
        },
        Link {
            mass: 3.0,
            inertia: diag(0.01, 0.012, 0.016),
            com: v(0.08, 0.015, 0.0),
            joint_at: v(0.1, 0.0, 0.0),
            axis: Vector3::x(),
        },
    ]
}

/// The 12x12 mass matrix at the joint angles `q`, by hand: rows and columns
/// `(Xdd_B, qdd)`, `M = sum_k J_k^T diag(m_k I, I_k) J_k` with `J_k` the
/// Jacobian of body k's centre-of-mass velocity and angular velocity in B's
/// frame. The child frame is `R_parent Rot(axis, q)` (MODEL_FORMAT.md).
pub fn mass_matrix(q: &[f64; 6]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(12, 12);
    let mut add = |mass: f64, inertia: &Matrix3<f64>, jv: &DMatrix<f64>, jw: &DMatrix<f64>| {
        let lin = jv.transpose() * jv * mass;
        let ang = jw.transpose() * DMatrix::from_iterator(3, 3, inertia.iter().copied()) * jw;
        m += lin + ang;
    };
    let base_jacobians = |g: &Vector3<f64>| {
        let mut jv = DMatrix::zeros(3, 12);
        let mut jw = DMatrix::zeros(3, 12);
        let s = skew(g);
        for i in 0..3 {
            jv[(i, i)] = 1.0;
            jw[(i, i + 3)] = 1.0;
            for j in 0..3 {
                jv[(i, j + 3)] = -s[(i, j)];
            }
        }
        (jv, jw)
    };
    let (mc, jc, gc) = chaser();
    let (jv, jw) = base_jacobians(&gc);
    add(mc, &jc, &jv, &jw);
    let mut frame = Matrix3::identity();
    let mut origin = Vector3::zeros();
    let mut joints: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
    for (k, link) in links().iter().enumerate() {
        let at = origin + frame * link.joint_at;
        let axis = frame * link.axis;
        joints.push((at, axis));
        frame *= rotation(&link.axis, q[k]);
        origin = at;
        let g = origin + frame * link.com;
        let (mut jv, mut jw) = base_jacobians(&g);
        for (j, (o, a)) in joints.iter().enumerate() {
            let v = a.cross(&(g - o));
            for i in 0..3 {
                jv[(i, 6 + j)] = v[i];
                jw[(i, 6 + j)] = a[i];
            }
        }
        add(
            link.mass,
            &(frame * link.inertia * frame.transpose()),
            &jv,
            &jw,
        );
    }
    m
}

/// The apparent inertia about y_B at B with the joints locked, by hand: the
/// composite inertia `sum_k (R_k I_k R_k^T)_yy + m_k (x_k^2 + z_k^2)`.
pub fn apparent_inertia(q: &[f64; 6]) -> f64 {
    let (mc, jc, gc) = chaser();
    let mut sum = jc[(1, 1)] + mc * (gc.x * gc.x + gc.z * gc.z);
    let mut frame = Matrix3::identity();
    let mut origin = Vector3::zeros();
    for (k, link) in links().iter().enumerate() {
        origin += frame * link.joint_at;
        frame *= rotation(&link.axis, q[k]);
        let g = origin + frame * link.com;
        let row = frame.row(1);
        sum += (row * link.inertia * row.transpose())[(0, 0)] + link.mass * (g.x * g.x + g.z * g.z);
    }
    sum
}

fn arg_error(reason: &str) -> Error {
    Error::Argument {
        context: "tutorial 6".into(),
        reason: reason.into(),
    }
}

/// Runs the tutorial and returns what it prints.
pub fn run() -> Result<Report> {
    let mut r = Report::new("Tutorial 6: six-joint robotic arm on a chaser (SpaceRobot)");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models/chaser_arm.toml");
    let model = load(&file)?;
    let gu = &model.lft;
    r.text("Data (lost in the guide): the bundled examples/models/chaser_arm.toml, an 800 kg");
    r.text("chaser and six links of 12, 9, 7, 2.5, 2 and 3 kg (835.5 kg in all).");
    r.text(format!(
        "Gu: {} states, {} inputs, {} outputs",
        gu.nx(),
        gu.nu(),
        gu.ny()
    ));
    let all: Vec<usize> = (0..12).collect();
    let mu = gu.invio(&all)?;
    r.guide("states of Mu = inv(Gu)", mu.nx() as f64, "0");
    r.guide("outputs of Mu", mu.ny() as f64, "12");
    r.guide("inputs of Mu", mu.nu() as f64, "12");
    let names = ["q1", "q2", "q3", "q4", "q5", "q6"];
    for name in names {
        let in_mu = mu
            .blocks()
            .iter()
            .find(|b| b.parameter.name() == name)
            .map_or(0, |b| b.occurrences);
        r.text(format!(
            "  {name}: {} occurrences in Gu, {in_mu} in Mu",
            model.occurrences(name)
        ));
        r.count(
            format!("occurrences of {name} in Mu"),
            in_mu,
            16,
            "the guide's tan_theta_i_div4: 16 each",
        );
    }

    let zero = [0.0; 6];
    let at_zero: Vec<(&str, f64)> = names.iter().map(|n| (*n, 0.0)).collect();
    let m0 = mu.eval(&at_zero)?.d().clone();
    let h0 = mass_matrix(&zero);
    r.text("");
    r.text(
        "M0 = Mu at all joint angles 0 (rows W_B(1..6), u1..u6; columns Xdd_B(1..6), thdd1..6):",
    );
    for i in 0..12 {
        let row: Vec<String> = (0..12).map(|j| format!("{:10.4}", m0[(i, j)])).collect();
        r.text(format!("  {}", row.join("")));
    }
    let scale = h0.abs().max();
    let worst_entry = (&m0 - &h0).abs().max();
    r.exact(
        "M0 against the hand mass matrix: largest entry error",
        worst_entry,
        0.0,
        1e-9 * scale,
        "sum of J^T D J over the bodies, tolerance 1e-9 |M|",
    );
    let total: f64 = chaser().0 + links().iter().map(|l| l.mass).sum::<f64>();
    r.exact(
        "total mass M0(1,1) (kg)",
        m0[(0, 0)],
        total,
        1e-9 * total,
        "sum of the seven masses",
    );
    for (i, j, label) in [(0, 4, "m z_G"), (1, 5, "m x_G"), (0, 5, "-m y_G")] {
        r.exact(
            format!("first moment M0({}, {}) = {label} (kg m)", i + 1, j + 1),
            m0[(i, j)],
            h0[(i, j)],
            1e-9 * scale,
            "from the links' centres of mass at angles 0",
        );
    }
    let asym = (&m0 - m0.transpose()).abs().max();
    r.exact(
        "M0 symmetry: largest |M0 - M0^T|",
        asym,
        0.0,
        1e-9 * scale,
        "a mass matrix is symmetric",
    );
    let eig = m0.clone().symmetric_eigen().eigenvalues;
    let smallest = eig.iter().copied().fold(f64::INFINITY, f64::min);
    r.text(format!(
        "  eigenvalues of M0 from {smallest:.6} to {:.6}",
        eig.iter().copied().fold(0.0, f64::max)
    ));
    r.count(
        "M0 positive definite (1 yes)",
        usize::from(smallest > 0.0),
        1,
        "every eigenvalue positive",
    );

    // Arm matrices: chaser clamped (the lower-right block) and free (the
    // inverse of the joint channels of Gu with W_B = 0).
    let clamped = m0.view((6, 6), (6, 6)).into_owned();
    let gu0 = gu.eval(&at_zero)?;
    let joints = gu0.select(&[6, 7, 8, 9, 10, 11], &[6, 7, 8, 9, 10, 11])?;
    let free = joints
        .d()
        .clone()
        .try_inverse()
        .ok_or_else(|| arg_error("the joint channels of Gu are singular"))?;
    let mbb = h0.view((0, 0), (6, 6)).into_owned();
    let mbq = h0.view((0, 6), (6, 6)).into_owned();
    let schur = h0.view((6, 6), (6, 6)).into_owned()
        - mbq.transpose()
            * mbb
                .try_inverse()
                .ok_or_else(|| arg_error("the hand M_BB is singular"))?
            * &mbq;
    r.text("Arm with the chaser free, inv(Gu(7:12,7:12)) at angles 0:");
    for i in 0..6 {
        let row: Vec<String> = (0..6).map(|j| format!("{:11.5}", free[(i, j)])).collect();
        r.text(format!("  {}", row.join("")));
    }
    r.exact(
        "free arm against the Schur complement M_qq - M_qB M_BB^-1 M_Bq",
        (&free - &schur).abs().max(),
        0.0,
        1e-9 * clamped.abs().max(),
        "the hand matrix's Schur complement, tolerance 1e-9 |M_qq|",
    );
    let reduced = (0..6).all(|i| free[(i, i)] <= clamped[(i, i)] + 1e-12);
    r.count(
        "free-arm diagonal at most the clamped one (1 yes)",
        usize::from(reduced),
        1,
        "a free chaser recoils: the Schur complement subtracts a positive term",
    );

    // The apparent inertia about y_B and its worst case.
    r.text("");
    let nominal_angles = model
        .parameters
        .iter()
        .map(|p| p.nominal())
        .collect::<Vec<_>>();
    r.text(format!(
        "Apparent inertia about y_B at B, Mu(5,5) (W_B(5) per Xdd_B(5), joints locked); the \
         model's nominal angles {nominal_angles:.2?} rad"
    ));
    let m55 = mu.select(&[4], &[4])?;
    r.exact(
        "Mu(5,5) at angles 0 (kg m^2)",
        m0[(4, 4)],
        apparent_inertia(&zero),
        1e-9 * scale,
        "the hand mass matrix",
    );
    let options = WorstCaseOptions {
        samples: 512,
        seed: 6,
        starts: 4,
        evaluations_per_parameter: 100,
    };
    let gain = |s: &StateSpace| s.hinf_norm(None);
    let wc = worst_case(&m55, &gain, &options, &mut |_, _| {})?;
    let q: Vec<f64> = names
        .iter()
        .map(|n| {
            wc.params
                .iter()
                .find(|(p, _)| p.as_str() == *n)
                .map_or(0.0, |(_, v)| *v)
        })
        .collect();
    let qa = [q[0], q[1], q[2], q[3], q[4], q[5]];
    r.text(format!(
        "  sdt worst_case on channel Mu(5,5) = W_B(5)/Xdd_B(5): {:.6} kg m^2 (nominal {:.6}, \
         samples {:.3}..{:.3})",
        wc.gain, wc.nominal_gain, wc.spread.min, wc.spread.max
    ));
    let deg: Vec<String> = q.iter().map(|v| format!("{:.1}", v.to_degrees())).collect();
    r.text(format!(
        "  at q = ({}) deg; tan(q/4) = ({})",
        deg.join(", "),
        q.iter()
            .map(|v| format!("{:.4}", (v / 4.0).tan()))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    r.exact(
        "worst Mu(5,5) against the hand formula at the point found",
        wc.gain,
        apparent_inertia(&qa),
        1e-9 * wc.gain,
        "the hand mass matrix at sdt's worst configuration",
    );
    // A grid over the angles, by hand: 24 steps for q1..q3, 6 for q4..q6.
    let step = |n: usize, k: usize| {
        -std::f64::consts::PI + 2.0 * std::f64::consts::PI * k as f64 / n as f64
    };
    let mut best = (0.0, [0.0; 6]);
    for a in 0..24 {
        for b in 0..24 {
            for c in 0..24 {
                for d in 0..6 {
                    for e in 0..6 {
                        for f in 0..6 {
                            let q = [
                                step(24, a),
                                step(24, b),
                                step(24, c),
                                step(6, d),
                                step(6, e),
                                step(6, f),
                            ];
                            let v = apparent_inertia(&q);
                            if v > best.0 {
                                best = (v, q);
                            }
                        }
                    }
                }
            }
        }
    }
    let grid_deg: Vec<String> = best
        .1
        .iter()
        .map(|v| format!("{:.0}", v.to_degrees()))
        .collect();
    r.text(format!(
        "  grid by hand (24^3 x 6^3 points): largest {:.6} kg m^2 at q = ({}) deg",
        best.0,
        grid_deg.join(", ")
    ));
    r.exact(
        "worst case minus the grid's largest, when negative",
        (wc.gain - best.0).min(0.0),
        0.0,
        0.0,
        "the worst case found is at least every grid point",
    );
    r.text("  (the guide: wcgain 8.1894e3 at a random-looking point, wcpeak 4.4431e4 at");
    r.text("  theta2 ~ pi/2 for its lost arm data; sdt's search reaches the grid's maximum.)");
    Ok(r)
}
