//! Assembly from model descriptions, checked against mass and stiffness
//! matrices computed independently in the test.

use std::path::Path;

use nalgebra::{DMatrix, Matrix3, Vector3};
use rand::{rngs::StdRng, Rng, SeedableRng};
use sdt::assembly::{self, Model};
use sdt::kinematics::{rigid_model, tau};

const PI: f64 = std::f64::consts::PI;

fn load(name: &str) -> Model {
    assembly::load(Path::new(&format!(
        "{}/examples/models/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    )))
    .unwrap()
}

fn load_text(text: &str) -> Model {
    let spec = sdt::spec::ModelSpec::from_toml(text, "test.toml").unwrap();
    assembly::build(&spec, "test.toml", Path::new(".")).unwrap()
}

/// Rotation by `theta` about the unit axis `v` (Rodrigues), independent of the library.
fn rot(v: Vector3<f64>, theta: f64) -> Matrix3<f64> {
    let k = Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0);
    Matrix3::identity() + k * theta.sin() + k * k * (1.0 - theta.cos())
}

fn diag6(p: &Matrix3<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(6, 6);
    m.view_mut((0, 0), (3, 3)).copy_from(p);
    m.view_mut((3, 3), (3, 3)).copy_from(p);
    m
}

fn dm<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

// ---------------------------------------------------------------------------
// The spacecraft: the MODEL_FORMAT.md example (3 modes per array, 16 states)
// and the same spacecraft with ten modes per array (44 states).

/// The two spacecraft models: name, modes per array.
const SPACECRAFT: [(&str, usize); 2] = [("sc_two_arrays", 3), ("sc_ten_mode_arrays", 10)];

fn number(v: &sdt::spec::ValueSpec) -> f64 {
    match v {
        sdt::spec::ValueSpec::Number(x) => *x,
        other => panic!("a number is expected here, not {other:?}"),
    }
}

/// The data of a flexible panel as written in the model file.
struct Panel {
    mass: f64,
    inertia: Matrix3<f64>,
    com: Vector3<f64>,
    damping: f64,
    omega: Vec<f64>,
    /// Participation factors at P, one row per mode.
    l: DMatrix<f64>,
}

impl Panel {
    fn read(model: &str, body: &str) -> Panel {
        let spec = sdt::spec::ModelSpec::load(Path::new(&format!(
            "{}/examples/models/{model}.toml",
            env!("CARGO_MANIFEST_DIR")
        )))
        .unwrap();
        let b = &spec.bodies[body];
        let Some(sdt::spec::ModesSpec::List(modes)) = &b.modes else {
            panic!("{body} has no list of modes")
        };
        let j = b.inertia.as_ref().unwrap();
        let c = b.com.as_ref().unwrap();
        assert_eq!(
            b.points["P"].iter().map(number).collect::<Vec<_>>(),
            [0.0; 3]
        );
        Panel {
            mass: number(b.mass.as_ref().unwrap()),
            inertia: Matrix3::from_fn(|r, k| number(&j[r][k])),
            com: Vector3::new(number(&c[0]), number(&c[1]), number(&c[2])),
            damping: match b.damping.as_ref().unwrap() {
                sdt::spec::ValuesSpec::One(v) => number(v),
                other => panic!("one damping ratio expected, got {other:?}"),
            },
            omega: modes.iter().map(|m| number(&m.omega)).collect(),
            l: DMatrix::from_fn(modes.len(), 6, |r, k| number(&modes[r].participation[k])),
        }
    }

    fn n(&self) -> usize {
        self.omega.len()
    }

    /// The rigid direct model at P (the panel's origin).
    fn d_p(&self) -> DMatrix<f64> {
        dm(&rigid_model(self.mass, &self.inertia, &(-self.com)))
    }
}

/// Hub at B plus the two panels of `model`, each rotated by `theta` about
/// its axis. Returns the generalised mass and stiffness matrices of
/// `q = [X_B (6); theta1; theta2; eta1 (n); eta2 (n)]` and the composite rigid mass at B.
fn spacecraft_matrices(
    model: &str,
    theta: f64,
    m_hub: f64,
    joint_k: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let panels = [Panel::read(model, "sa1"), Panel::read(model, "sa2")];
    let nm = panels[0].n();
    assert_eq!(panels[1].n(), nm);
    let n = 8 + 2 * nm;
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let hub = rigid_model(
        m_hub,
        &Matrix3::from_diagonal(&Vector3::new(75.0, 40.0, 80.0)),
        &Vector3::zeros(),
    );
    m.view_mut((0, 0), (6, 6)).copy_from(&dm(&hub));
    let mut composite = dm(&hub);
    let arrays = [
        (
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Matrix3::identity(),
        ),
        (
            Vector3::new(0.0, -1.0, 0.0),
            Vector3::new(0.0, -1.0, 0.0),
            Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0),
        ),
    ];
    for (i, ((a, axis, r0), panel)) in arrays.iter().zip(&panels).enumerate() {
        let d_p = panel.d_p();
        let p = rot(*axis, theta) * r0;
        // Twist of the panel at its point P (= A_i), panel frame: T X_B + e thetadd.
        let t = diag6(&p.transpose()) * dm(&tau(&(-a)));
        let mut e = DMatrix::zeros(6, 1);
        e.view_mut((3, 0), (3, 1))
            .copy_from(&(p.transpose() * axis));
        let mut g = DMatrix::zeros(6 + nm, n);
        g.view_mut((0, 0), (6, 6)).copy_from(&t);
        g.view_mut((0, 6 + i), (6, 1)).copy_from(&e);
        g.view_mut((6, 8 + nm * i), (nm, nm))
            .copy_from(&DMatrix::identity(nm, nm));
        let mut local = DMatrix::zeros(6 + nm, 6 + nm);
        local.view_mut((0, 0), (6, 6)).copy_from(&d_p);
        local
            .view_mut((0, 6), (6, nm))
            .copy_from(&panel.l.transpose());
        local.view_mut((6, 0), (nm, 6)).copy_from(&panel.l);
        local
            .view_mut((6, 6), (nm, nm))
            .copy_from(&DMatrix::identity(nm, nm));
        m += g.transpose() * local * &g;
        composite += t.transpose() * &d_p * &t;
        k[(6 + i, 6 + i)] = joint_k;
        for (j, w) in panel.omega.iter().enumerate() {
            k[(8 + nm * i + j, 8 + nm * i + j)] = w * w;
        }
    }
    (m, k, composite)
}

#[test]
fn spacecraft_sizes_and_occurrences() {
    for (name, modes) in SPACECRAFT {
        let model = load(name);
        let lft = &model.lft;
        assert_eq!((lft.nu(), lft.ny(), lft.nx()), (8, 6, 2 * (2 * modes + 2)));
        assert!(
            model.occurrences("theta") <= 32,
            "{name}: theta occurs {} times",
            model.occurrences("theta")
        );
        assert!(
            model.occurrences("m_hub") <= 3,
            "{name}: m_hub occurs {} times",
            model.occurrences("m_hub")
        );
    }
    assert_eq!(load("sc_ten_mode_arrays").lft.nx(), 44);
}

/// At random `theta` and `m_hub` the static gain from the base wrench is
/// the inverse of the composite rigid mass at B (relative error 1e-9,
/// Frobenius norm), for both spacecraft.
#[test]
fn spacecraft_static_gain_is_the_inverse_composite_rigid_mass() {
    for (name, _) in SPACECRAFT {
        let model = load(name);
        let mut rng = StdRng::seed_from_u64(1);
        for _ in 0..10 {
            let (theta, m_hub) = (rng.gen_range(-PI..PI), rng.gen_range(800.0..1200.0));
            let sys = model
                .lft
                .eval(&[("theta", theta), ("m_hub", m_hub)])
                .unwrap();
            let gain = sys.dcgain().unwrap().matrix().unwrap();
            let (_, _, composite) = spacecraft_matrices(name, theta, m_hub, 1000.0);
            let expected = composite.try_inverse().unwrap();
            let got = gain.view((0, 0), (6, 6)).clone_owned();
            assert!(
                rel(&got, &expected) < 1e-9,
                "{name}, theta = {theta}: {:e}",
                rel(&got, &expected)
            );
        }
    }
}

#[test]
fn spacecraft_free_free_modes_are_the_generalised_eigenvalues() {
    for (name, modes) in SPACECRAFT {
        // The model without damping: the poles are then +-j w exactly.
        let text = std::fs::read_to_string(format!(
            "{}/examples/models/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        let undamped = text
            .replace("damping = 0.003", "damping = 0.0")
            .replace("damping = 50", "damping = 0");
        assert_eq!(undamped.matches("damping = 0.0\n").count(), 2);
        let model = load_text(&undamped);
        let n = 8 + 2 * modes;
        for theta in [0.0, 0.7, -2.1] {
            let sys = model.lft.eval(&[("theta", theta)]).unwrap();
            let mut w: Vec<f64> = sys
                .poles()
                .unwrap()
                .iter()
                .filter(|p| p.im > 0.0)
                .map(|p| p.im)
                .collect();
            w.sort_by(f64::total_cmp);
            let (m, k, _) = spacecraft_matrices(name, theta, 1000.0, 1000.0);
            // K v = lambda M v through the Cholesky factor of M.
            let chol = m.clone().cholesky().unwrap();
            let l_inv = chol.l().try_inverse().unwrap();
            let sym = &l_inv * k * l_inv.transpose();
            let mut lambda: Vec<f64> =
                nalgebra::SymmetricEigen::new(0.5 * (&sym + sym.transpose()))
                    .eigenvalues
                    .iter()
                    .copied()
                    .collect();
            lambda.sort_by(f64::total_cmp);
            // Six rigid-body zeros (not states in TITOP form), then the flexible modes.
            assert!(lambda[..6].iter().all(|l| l.abs() < 1e-9 * lambda[n - 1]));
            let reference: Vec<f64> = lambda[6..].iter().map(|l| l.sqrt()).collect();
            assert_eq!(w.len(), reference.len());
            for (a, b) in w.iter().zip(&reference) {
                assert!(
                    (a - b).abs() < 1e-9 * b,
                    "{name}, theta = {theta}: {a} vs {b}"
                );
            }
        }
    }
}

/// The panel of `sc_ten_mode_arrays` on its own, clamped at P (its parent
/// port, acceleration input zero): its poles are those of the modes given,
/// `|p| = omega_j` and damping ratio `xi` (1e-9); the modes' effective
/// masses stay below the panel's rigid mass in every direction; and the
/// first out-of-plane bending mode has the effective mass fraction and the
/// lever arm of the closed-form uniform Euler-Bernoulli cantilever
/// (0.6131 of the mass, 0.7265 of the length from the root; 1e-3 relative:
/// the finite-element discretisation and the section's rotary inertia).
#[test]
fn ten_mode_panel_clamped_at_its_root() {
    use sdt::blocks::flexible::{flexible_body, FlexibleBodyData, Mode};
    use sdt::blocks::vec3;
    use sdt::lft::Value;
    for body in ["sa1", "sa2"] {
        let panel = Panel::read("sc_ten_mode_arrays", body);
        assert_eq!(panel.n(), 10);
        let data = FlexibleBodyData {
            mass: Value::Number(panel.mass),
            inertia: [0, 1, 2].map(|r| [0, 1, 2].map(|k| Value::Number(panel.inertia[(r, k)]))),
            com: vec3(panel.com.x, panel.com.y, panel.com.z),
            parent: vec3(0.0, 0.0, 0.0),
            damping: Value::Number(panel.damping),
            modes: (0..panel.n())
                .map(|j| Mode {
                    omega: Value::Number(panel.omega[j]),
                    damping: None,
                    participation: [0, 1, 2, 3, 4, 5].map(|k| Value::Number(panel.l[(j, k)])),
                    shapes: Vec::new(),
                })
                .collect(),
            children: Vec::new(),
        };
        let sys = flexible_body(body, &data).unwrap().nominal().unwrap();
        assert_eq!((sys.nx(), sys.nu(), sys.ny()), (20, 6, 6));
        let mut poles: Vec<_> = sys
            .poles()
            .unwrap()
            .into_iter()
            .filter(|p| p.im > 0.0)
            .collect();
        poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        assert_eq!(poles.len(), 10);
        for (p, &w) in poles.iter().zip(&panel.omega) {
            assert!((p.norm() - w).abs() < 1e-9 * w, "{body}: |{p}| vs {w}");
            assert!(
                (-p.re / p.norm() - panel.damping).abs() < 1e-9,
                "{body}: damping of {p}"
            );
        }
        // Effective masses: the diagonal of sum_j l_j^T l_j below that of D_P.
        let effective = panel.l.transpose() * &panel.l;
        let d_p = panel.d_p();
        for k in 0..6 {
            assert!(
                effective[(k, k)] < d_p[(k, k)],
                "{body}, component {k}: {} of {}",
                effective[(k, k)],
                d_p[(k, k)]
            );
        }
        let translation: f64 = (0..3).map(|k| effective[(k, k)]).sum();
        assert!(translation < 3.0 * panel.mass);
    }

    // First out-of-plane mode (z, rx) of a uniform cantilever of length L:
    // phi = cosh bx - cos bx - s (sinh bx - sin bx), bL = 1.8751040687;
    // effective mass (int phi)^2 / int phi^2 (unit mass per length), lever
    // arm int x phi / int phi, by Simpson's rule.
    let panel = Panel::read("sc_ten_mode_arrays", "sa1");
    let length = 2.0 * panel.com.y;
    let bl: f64 = 1.875_104_068_711_961;
    let s = (bl.cosh() + bl.cos()) / (bl.sinh() + bl.sin());
    let phi = |x: f64| {
        let b = bl * x;
        b.cosh() - b.cos() - s * (b.sinh() - b.sin())
    };
    let simpson = |f: &dyn Fn(f64) -> f64| {
        let n = 2000;
        let h = 1.0 / n as f64;
        (0..=n)
            .map(|i| {
                let c = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                c * f(i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0
    };
    let (i0, i1, i2) = (
        simpson(&phi),
        simpson(&|x| x * phi(x)),
        simpson(&|x| phi(x) * phi(x)),
    );
    let fraction = i0 * i0 / i2;
    let lever = i1 / i0 * length;
    // Mode 1 is that mode: z and rx only.
    let row: Vec<f64> = panel.l.row(0).iter().copied().collect();
    assert!(row[2] != 0.0 && row[3] != 0.0 && [0, 1, 4, 5].iter().all(|&k| row[k] == 0.0));
    let (lz, lrx) = (row[2], row[3]);
    assert!(
        (lz * lz / panel.mass - fraction).abs() < 1e-3 * fraction,
        "effective mass fraction {} vs {fraction}",
        lz * lz / panel.mass
    );
    assert!(
        (lrx / lz - lever).abs() < 1e-3 * lever,
        "lever arm {} vs {lever}",
        lrx / lz
    );
}

// ---------------------------------------------------------------------------
// The chaser and its arm: a rigid tree.

struct Link {
    mass: f64,
    inertia: Matrix3<f64>,
    com: Vector3<f64>,
    /// Joint point on the parent, in the parent's frame (relative to the parent's reference point).
    parent_point: Vector3<f64>,
    axis: Vector3<f64>,
}

/// The arm of `chaser_arm.toml`, written out again: reference point of each
/// link at its own joint point, so the coordinates are relative to it.
fn arm() -> (f64, Matrix3<f64>, Vector3<f64>, Vec<Link>) {
    let chaser_j = Matrix3::new(520.0, 12.0, -8.0, 12.0, 610.0, 5.0, -8.0, 5.0, 480.0);
    let link = |mass: f64, i: [f64; 3], com: [f64; 3], pp: [f64; 3], axis: [f64; 3]| Link {
        mass,
        inertia: Matrix3::from_diagonal(&Vector3::from(i)),
        com: Vector3::from(com),
        parent_point: Vector3::from(pp),
        axis: Vector3::from(axis),
    };
    let links = vec![
        link(
            12.0,
            [0.08, 0.08, 0.06],
            [0.0, 0.0, 0.1],
            [0.9, 0.2, 0.6],
            [0.0, 0.0, 1.0],
        ),
        link(
            9.0,
            [0.02, 0.78, 0.78],
            [0.5, 0.0, 0.0],
            [0.0, 0.0, 0.2],
            [0.0, 1.0, 0.0],
        ),
        link(
            7.0,
            [0.015, 0.6, 0.6],
            [0.45, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ),
        link(
            2.5,
            [0.004, 0.006, 0.006],
            [0.06, 0.0, 0.0],
            [0.9, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ),
        link(
            2.0,
            [0.003, 0.004, 0.004],
            [0.05, 0.0, 0.0],
            [0.12, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ),
        link(
            3.0,
            [0.01, 0.012, 0.016],
            [0.08, 0.015, 0.0],
            [0.1, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ),
    ];
    (800.0, chaser_j, Vector3::new(0.02, -0.01, 0.0), links)
}

/// Generalised mass matrix of `[X_B (6); q (6)]` by Jacobians: each link's
/// acceleration twist at its joint point, in its frame, is `J_k qdd`, and
/// `M = sum J_k^T D_k J_k`.
fn arm_mass_matrix(q: &[f64; 6]) -> DMatrix<f64> {
    let (mc, jc, gc, links) = arm();
    let n = 12;
    let mut jac = DMatrix::zeros(6, n);
    jac.view_mut((0, 0), (6, 6))
        .copy_from(&DMatrix::identity(6, 6));
    let mut m = dm(&rigid_model(mc, &jc, &(-gc))); // chaser at B (reference point B = origin)
    let mut m_full = DMatrix::zeros(n, n);
    m_full.view_mut((0, 0), (6, 6)).copy_from(&m);
    let mut parent_ref = Vector3::zeros(); // the chaser's reference point B
    let mut prev_jac = jac;
    for (k, l) in links.iter().enumerate() {
        // Twist at the joint point on the parent (parent frame), then in the link frame.
        let at_joint = dm(&tau(&(parent_ref - l.parent_point))) * &prev_jac;
        let p = rot(l.axis, q[k]);
        let mut jk = diag6(&p.transpose()) * at_joint;
        let e = p.transpose() * l.axis;
        for r in 0..3 {
            jk[(3 + r, 6 + k)] += e[r];
        }
        m = dm(&rigid_model(l.mass, &l.inertia, &(-l.com)));
        m_full += jk.transpose() * &m * &jk;
        prev_jac = jk;
        parent_ref = Vector3::zeros(); // each link's coordinates start at its own joint point
    }
    m_full
}

#[test]
fn rigid_arm_static_model_is_the_inverse_mass_matrix() {
    let model = load("chaser_arm");
    let mut rng = StdRng::seed_from_u64(2);
    for _ in 0..8 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.gen_range(-PI..PI));
        let names = ["q1", "q2", "q3", "q4", "q5", "q6"];
        let values: Vec<(&str, f64)> = names.iter().copied().zip(q).collect();
        let sys = model.substitute(&values).unwrap().nominal().unwrap();
        assert_eq!(sys.nx(), 0);
        let expected = arm_mass_matrix(&q).try_inverse().unwrap();
        assert!(
            rel(sys.d(), &expected) < 1e-9,
            "q = {q:?}: {:e}",
            rel(sys.d(), &expected)
        );
    }
}

#[test]
fn rigid_arm_with_clamped_base() {
    let text = std::fs::read_to_string(format!(
        "{}/examples/models/chaser_arm.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let clamped = text.replace("free = true", "free = false");
    // Keep the joint channels only: the base does not move.
    let start = clamped.find("[[inputs]]\nname = \"W_B\"").unwrap();
    let mut clamped = clamped[..start].to_string()
        + &clamped[start..].replacen("[[inputs]]\nname = \"W_B\"\nwrench = \"chaser.B\"\n", "", 1);
    clamped = clamped.replacen(
        "[[outputs]]\nname = \"Xdd_B\"\naccel = \"chaser.B\"\n",
        "",
        1,
    );
    let model = load_text(&clamped);
    assert_eq!((model.lft.nu(), model.lft.ny()), (6, 6));
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..5 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.gen_range(-PI..PI));
        let values: Vec<(&str, f64)> = ["q1", "q2", "q3", "q4", "q5", "q6"]
            .iter()
            .copied()
            .zip(q)
            .collect();
        let sys = model.substitute(&values).unwrap().nominal().unwrap();
        let m = arm_mass_matrix(&q);
        let expected = m.view((6, 6), (6, 6)).clone_owned().try_inverse().unwrap();
        assert!(
            rel(sys.d(), &expected) < 1e-9,
            "{:e}",
            rel(sys.d(), &expected)
        );
    }
}

// ---------------------------------------------------------------------------
// The four-bar: a loop of rigid bodies closed by a rigid pin, with the data
// of the SDTlib guide (TUTORIALS.md, tutorial 11).

/// Parallelogram: bars 1 and 3 rotate about their ground pivots, bar 2
/// translates, so the inertia seen by the crank is constant:
/// `I = 2 m1 (l1^2 / 3 + h^2 / 12) + m2 l1^2` (bars of square section `h`).
fn crank_inertia() -> f64 {
    let (h, l1) = (0.01, 0.75);
    let (m1, m2) = (2700.0 * h * h * l1, 2700.0 * h * h * 1.0);
    2.0 * m1 * (l1 * l1 / 3.0 + h * h / 12.0) + m2 * l1 * l1
}

#[test]
fn four_bar_gives_the_exact_values_of_the_guide() {
    let model = load("four_bar");
    assert_eq!((model.lft.nu(), model.lft.ny(), model.lft.nx()), (1, 9, 0));
    // The guide's exact column: 1 / I = 4.389510 for the three joints,
    // Fy3 = -m1 (l1 / 6 - h^2 / (12 l1)) / I = -0.111100.
    assert!((1.0 / crank_inertia() - 4.389510).abs() < 5e-7);
    let fy = -2700.0 * 1e-4 * 0.75 * (0.75 / 6.0 - 1e-4 / 9.0) / crank_inertia();
    assert!((fy + 0.111100).abs() < 5e-7, "{fy}");
    for degrees in [10.0, 45.0, 90.0, 135.0, 170.0] {
        let theta = f64::to_radians(degrees);
        let d = model.lft.eval(&[("theta", theta)]).unwrap().d().clone();
        for k in 0..3 {
            assert!(
                (d[(k, 0)] - 1.0 / crank_inertia()).abs() < 1e-12,
                "{degrees} deg: thdd{} = {}",
                k + 1,
                d[(k, 0)]
            );
        }
        // The pin's force on link 3 at its tip, link 3's frame:
        // along x -cot(theta) / (2 l1) = -(2/3) cot(theta), along y Fy3.
        let fx = -2.0 / 3.0 / theta.tan();
        assert!(
            (d[(3, 0)] - fx).abs() < 1e-12,
            "{degrees} deg: Fx3 = {}",
            d[(3, 0)]
        );
        assert!(
            (d[(4, 0)] - fy).abs() < 1e-12,
            "{degrees} deg: Fy3 = {}",
            d[(4, 0)]
        );
        // A pin: no moment, nothing out of the plane.
        for k in 5..9 {
            assert!(d[(k, 0)].abs() < 1e-12, "W_pin({}) = {}", k - 2, d[(k, 0)]);
        }
    }
    // The guide's table at 10 degrees: Fx3 = -3.780855.
    let d = model.lft.eval(&[("theta", f64::to_radians(10.0))]).unwrap();
    assert!((d.d()[(3, 0)] + 3.780855).abs() < 5e-7, "{}", d.d()[(3, 0)]);
}

/// `m` with the entries of the guide's printed upper triangle (1-based).
fn symmetric(entries: &[(usize, usize, f64)]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(6, 6);
    for &(i, j, v) in entries {
        m[(i - 1, j - 1)] = v;
        m[(j - 1, i - 1)] = v;
    }
    m
}

#[test]
fn four_bar_free_in_space_gives_the_apparent_masses_of_the_guide() {
    let model = load("four_bar_free");
    assert_eq!((model.lft.nu(), model.lft.ny(), model.lft.nx()), (7, 15, 0));
    let d = model.lft.eval(&[("theta", PI / 4.0)]).unwrap().d().clone();
    // Mass of the four bars at P1, joint 1 free: the inverse of W -> Xdd.
    let free = d.view((0, 0), (6, 6)).clone_owned().try_inverse().unwrap();
    let out_of_plane = [
        (3, 3, 0.945),
        (3, 4, -0.250581),
        (3, 5, 0.723081),
        (4, 4, 0.113920),
        (4, 5, -0.239195),
        (5, 5, 0.746997),
    ];
    let mut expected: Vec<(usize, usize, f64)> = vec![
        (1, 1, 0.669379),
        (2, 2, 0.669379),
        (1, 2, 0.275621),
        (1, 6, -0.137810),
        (2, 6, -0.334690),
        (6, 6, 0.313599),
    ];
    expected.extend(out_of_plane);
    let err = (&free - symmetric(&expected)).amax();
    assert!(err < 1e-6, "{err:e}\n{free}");
    // Joint 1 locked: the inverse of [W; u] -> [Xdd; thdd1], the rigid total.
    let locked = d.view((0, 0), (7, 7)).clone_owned().try_inverse().unwrap();
    let mut expected: Vec<(usize, usize, f64)> = vec![
        (1, 1, 0.945),
        (2, 2, 0.945),
        (1, 6, 0.250581),
        (2, 6, -0.723081),
        (6, 6, 0.860901),
    ];
    expected.extend(out_of_plane);
    let err = (locked.view((0, 0), (6, 6)) - symmetric(&expected)).amax();
    assert!(err < 1e-6, "{err:e}\n{locked}");
    // Link 0 held (Xdd = 0): the grounded four-bar's column.
    let held = sdt::linsys::StateSpace::new(
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 7),
        DMatrix::zeros(15, 0),
        d.clone(),
    )
    .unwrap()
    .invio(&[0, 1, 2, 3, 4, 5])
    .unwrap();
    let column: Vec<f64> = (6..11).map(|k| held.d()[(k, 6)]).collect();
    let fy = -2700.0 * 1e-4 * 0.75 * (0.75 / 6.0 - 1e-4 / 9.0) / crank_inertia();
    let exact = [
        1.0 / crank_inertia(),
        1.0 / crank_inertia(),
        1.0 / crank_inertia(),
        -2.0 / 3.0,
        fy,
    ];
    for (got, want) in column.iter().zip(exact) {
        assert!((got - want).abs() < 1e-9, "{column:?} vs {exact:?}");
    }
}

#[test]
fn redundant_closure_components_are_named() {
    let text = std::fs::read_to_string(format!(
        "{}/examples/models/four_bar.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let all_six = text.replace("dofs = [\"x\", \"y\"]\n", "");
    let spec = sdt::spec::ModelSpec::from_toml(&all_six, "fb.toml").unwrap();
    let e = assembly::build(&spec, "fb.toml", Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("fb.toml: closures[0]: ")
            && e.contains("z, rx, ry")
            && e.contains("redundant")
            && e.contains("j1"),
        "{e}"
    );
    // Locking the rotation too makes the loop a structure: no joint moves.
    let locked = load_text(&text.replace("dofs = [\"x\", \"y\"]", "dofs = [\"x\", \"y\", \"rz\"]"));
    let d = locked.lft.nominal().unwrap().d().clone();
    assert!(d.rows(0, 3).norm() < 1e-12, "{d}");
}

// ---------------------------------------------------------------------------
// Reaction wheels.

#[test]
fn wheel_pyramid_with_zero_momentum_has_no_gyroscopic_coupling() {
    let model = load("wheel_platform");
    let spinning = model.lft.nominal().unwrap();
    let still = model.lft.eval(&[("Omega", 100.0)]).unwrap();
    // Total momentum zero at any Omega: the accelerations are those of the
    // rigid composite (platform plus four wheel masses and inertias at O).
    let el = (1.0f64 / 2.0f64.sqrt()).atan();
    let mut d_o = dm(&rigid_model(
        150.0,
        &Matrix3::from_diagonal(&Vector3::new(22.0, 25.0, 18.0)),
        &Vector3::zeros(),
    ));
    for (k, (x, y)) in [(0.2, 0.2), (-0.2, 0.2), (-0.2, -0.2), (0.2, -0.2)]
        .iter()
        .enumerate()
    {
        let az = PI / 4.0 + k as f64 * PI / 2.0;
        let u = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
        let j_w = (Matrix3::identity() - u * u.transpose()) * 0.011 + u * u.transpose() * 0.02;
        d_o += dm(&rigid_model(1.8, &j_w, &(-Vector3::new(*x, *y, -0.1))));
    }
    let inverse_mass = d_o.try_inverse().unwrap();
    let g = spinning.freqresp(&[0.3, 3.0, 30.0]).unwrap();
    let g2 = still.freqresp(&[0.3, 3.0, 30.0]).unwrap();
    for (a, b) in g.response.iter().zip(&g2.response) {
        assert!((a - b).norm() < 1e-9 * b.norm());
        let accel = DMatrix::from_fn(6, 6, |i, j| a[(i, j)].re);
        assert!(
            rel(&accel, &inverse_mass) < 1e-9,
            "{:e}",
            rel(&accel, &inverse_mass)
        );
    }
    // With the rate outputs, the wheels' 8 states are not minimal: only the 6 rate integrators remain.
    let minimal = spinning.minreal(None).unwrap();
    assert_eq!(minimal.system.nx(), 6, "removed {}", minimal.removed);
}

#[test]
fn a_stiff_spring_closure_approaches_the_rigid_pin() {
    let text = std::fs::read_to_string(format!(
        "{}/examples/models/four_bar.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let spring = text
        .replace(
            "kind = \"rigid\"\na = \"bar3.B\"",
            "kind = \"spring\"\na = \"bar3.B\"",
        )
        .replace(
            "dofs = [\"x\", \"y\"]",
            "stiffness = [1e6, 1e6, 0, 0, 0, 0]\ndamping = [10, 10, 0, 0, 0, 0]",
        );
    let rigid = load("four_bar").lft.nominal().unwrap().d().clone();
    let sys = load_text(&spring).lft.nominal().unwrap();
    assert!(sys.nx() > 0);
    // Far below the spring's modes (about 1.8e3 rad/s) the loop is rigid to
    // (w / w_spring)^2 ~ 3e-7. (Much stiffer springs make A ill-conditioned
    // next to the loop's free rotation: 1e8 N/m already costs 5e-4.)
    let g = &sys.freqresp(&[1.0]).unwrap().response[0];
    for k in 0..5 {
        assert!(
            (g[(k, 0)].re - rigid[(k, 0)]).abs() < 1e-5 * rigid.norm()
                && g[(k, 0)].im.abs() < 1e-5 * rigid.norm(),
            "channel {k}: {} vs {}",
            g[(k, 0)],
            rigid[(k, 0)]
        );
    }
}

#[test]
fn joint_wrench_output_is_the_wrench_on_the_child() {
    let text = std::fs::read_to_string(format!(
        "{}/examples/models/sc_two_arrays.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let model = load_text(&format!(
        "{text}\n[[outputs]]\nname = \"W1\"\nwrench = \"sadm1\"\n"
    ));
    assert_eq!(model.lft.ny(), 12);
    let theta = 0.3;
    let gain = model
        .lft
        .eval(&[("theta", theta)])
        .unwrap()
        .dcgain()
        .unwrap()
        .matrix()
        .unwrap();
    // Quasi-static rigid motion: the panel at A1 accelerates with the hub,
    // Xdd_P = R^T tau_{A1 B} Xdd_B, and needs the wrench D_P Xdd_P from the hub.
    let (_, _, composite) = spacecraft_matrices("sc_two_arrays", theta, 1000.0, 1000.0);
    let p = rot(Vector3::new(0.0, 1.0, 0.0), theta);
    let t = diag6(&p.transpose()) * dm(&tau(&Vector3::new(0.0, -1.0, 0.0)));
    let d_p = dm(&rigid_model(
        18.0,
        &Matrix3::from_diagonal(&Vector3::new(6.0, 1.0, 6.0)),
        &Vector3::new(0.0, -1.75, 0.0),
    ));
    let expected = d_p * t * composite.try_inverse().unwrap();
    let got = gain.view((6, 0), (6, 6)).clone_owned();
    assert!(
        rel(&got, &expected) < 1e-9,
        "{:e}\n{got}\n{expected}",
        rel(&got, &expected)
    );
}
