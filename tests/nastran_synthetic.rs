//! A synthetic SOL 103 run with 300 kept modes and 10 child grids
//! (SUPERELEMENTS.md section 4), written here in the layout of the real
//! fixture `rod_2cbar_sol103.f06`, then carried by a free rigid hub in a
//! model file and assembled.
//!
//! The body is a physically consistent lumped-mass model: 61 grids, each
//! with a point mass and a rotary inertia about the grid, clamped at the
//! parent grid. Its 360 clamped modes are `V = Mt_ff^-1/2 Q` with `Q` a
//! random orthogonal matrix (mass normalised by construction), for a
//! stiffness `Kt_ff = Mt_ff V Om^2 V^T Mt_ff` that is never formed. The run
//! prints the 300 lowest: participation factors `L = V^T Mt_fr` about the
//! parent grid (MEFFMASS(GRID=1)), the weight-generator mass `MO` about the
//! basic origin (PARAM,GRDPNT,0) and the eigenvectors on the SET of the 11
//! port grids. The residual mass `D_P - L^T L` is the parent grid's own
//! lumped mass plus the 60 dropped modes' share: positive definite.
//!
//! Timing: `cargo test --release --test nastran_synthetic -- --nocapture`
//! prints the assembly time (no timed assertion).

mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::{DMatrix, Matrix3, Vector3};
use rand::Rng;
use sdt::assembly;
use sdt::linalg;
use sdt::spec::ModelSpec;

/// Grids of the model: the parent, then the others in chain order.
const GRIDS: usize = 61;
/// Modes printed (EIGRL ND): the lowest of the `6 (GRIDS - 1)` clamped modes.
const MODES: usize = 300;
/// Parent grid id.
const PARENT: u32 = 1;
/// Rows per printed page, as NASTRAN breaks long tables.
const PAGE_ROWS: usize = 50;

/// Id of grid `k` (0 is the parent): not consecutive, four digits.
fn grid_id(k: usize) -> u32 {
    if k == 0 {
        PARENT
    } else {
        1000 + 7 * k as u32
    }
}

/// The child grids: every sixth grid along the chain, the last one the tip.
fn child_index(c: usize) -> usize {
    6 * (c + 1)
}

/// `[r]x`, the cross-product matrix: `[r]x v = r x v`.
fn skew(r: Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// The rigid map of a point at `r` from a reference point: a small rigid
/// motion `(u, theta)` of the reference moves the point by
/// `u + theta x r = u - [r]x theta` and rotates it by `theta`.
fn rigid_map(r: Vector3<f64>) -> DMatrix<f64> {
    let mut t = DMatrix::identity(6, 6);
    t.view_mut((0, 3), (3, 3)).copy_from(&(-skew(r)));
    t
}

/// A number as NASTRAN prints it: 7 significant digits, two-digit signed
/// exponent (`-1.234567E+02`).
fn e(x: f64) -> String {
    let s = format!("{x:.6E}");
    let (mantissa, exp) = s.split_once('E').unwrap();
    let exp: i32 = exp.parse().unwrap();
    format!("{mantissa}E{exp:+03}")
}

/// The value the reader gets back from a printed number.
fn printed(x: f64) -> f64 {
    e(x).parse().unwrap()
}

/// An eigenvector entry: exact zeros print as `0.0`.
fn ev(x: f64) -> String {
    if x == 0.0 {
        "0.0".to_string()
    } else {
        e(x)
    }
}

/// The synthetic body: what the run prints, and the data it came from.
struct Synthetic {
    f06: PathBuf,
    bdf: PathBuf,
    /// Basic position of the parent grid (m).
    x_p: Vector3<f64>,
    /// The printed weight-generator mass about the basic origin, as read back.
    mo: DMatrix<f64>,
    /// The printed participation factors about the parent grid, as read
    /// back (`MODES x 6`).
    l: DMatrix<f64>,
    /// The printed clamped frequencies (rad/s), as read back.
    omega: Vec<f64>,
    /// Smallest eigenvalue of `D_P - L^T L` over the printed modes, from the
    /// unrounded data (kg, kg m, kg m^2 mixed: only its sign matters).
    residual_min: f64,
}

/// Page header: a `1` line (title, date, page) and the two after it
/// (subtitle, subcase), as in the real fixture.
fn page(out: &mut String, n: &mut usize) {
    *n += 1;
    let _ = writeln!(
        out,
        "1    SYNTHETIC LUMPED-MASS BODY, 61 GRIDS                                     \
         DECEMBER 22, 2026  MSC NASTRAN  2/ 1/24   PAGE {n:>5}"
    );
    out.push_str("     DEFAULT\n");
    let _ = writeln!(out, "0{:>110}", "SUBCASE 1");
}

/// Writes the `.f06` and `.bdf` of the synthetic run into `dir` and returns
/// their paths with the data the test checks against.
fn write_run(dir: &Path, seed: u64) -> Synthetic {
    let mut rng = common::rng(seed);
    let n_free = 6 * (GRIDS - 1);

    // Geometry: a wavy chain along x from the parent grid, on a 1 mm grid so
    // the `.bdf` prints the positions exactly.
    let mm = |v: f64| (v * 1000.0).round() / 1000.0;
    let x_p = Vector3::new(0.25, -0.1, 0.05);
    let pos: Vec<Vector3<f64>> = (0..GRIDS)
        .map(|k| {
            if k == 0 {
                x_p
            } else {
                let s = k as f64 * 0.05;
                Vector3::new(
                    mm(x_p.x + s),
                    mm(x_p.y + 0.1 * (3.0 * s).sin() + rng.gen_range(-0.01..0.01)),
                    mm(x_p.z + 0.05 * (2.0 * s).cos() + rng.gen_range(-0.01..0.01)),
                )
            }
        })
        .collect();
    // Lumped masses (kg) and rotary inertias about the grid (kg m^2).
    let mass: Vec<f64> = (0..GRIDS).map(|_| rng.gen_range(0.5..1.5)).collect();
    let rot: Vec<Vector3<f64>> = (0..GRIDS)
        .map(|_| {
            Vector3::new(
                rng.gen_range(1e-3..3e-3),
                rng.gen_range(1e-3..3e-3),
                rng.gen_range(1e-3..3e-3),
            )
        })
        .collect();
    let node_mass = |k: usize| {
        DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            mass[k], mass[k], mass[k], rot[k].x, rot[k].y, rot[k].z,
        ]))
    };

    // Weight generator about the basic origin: MO = sum T_k^T M_k T_k.
    let mut mo = DMatrix::zeros(6, 6);
    for (k, x) in pos.iter().enumerate() {
        let t = rigid_map(*x);
        mo += t.transpose() * node_mass(k) * &t;
    }
    // Clamped at the parent grid: the flexible coordinates are the other
    // grids' six components, Mt_ff diagonal, Mt_fr the rows M_k T_k(x_k - x_P).
    let mut sqrt_m = vec![0.0; n_free];
    let mut mt_fr = DMatrix::zeros(n_free, 6);
    for k in 1..GRIDS {
        let mk = node_mass(k);
        for c in 0..6 {
            sqrt_m[6 * (k - 1) + c] = mk[(c, c)].sqrt();
        }
        mt_fr
            .view_mut((6 * (k - 1), 0), (6, 6))
            .copy_from(&(&mk * rigid_map(pos[k] - x_p)));
    }
    // Mass-normalised modes V = Mt_ff^-1/2 Q: V^T Mt_ff V = Q^T Q = I.
    let q = common::orthogonal(&mut rng, n_free);
    let v = DMatrix::from_fn(n_free, MODES, |i, j| q[(i, j)] / sqrt_m[i]);
    let omega: Vec<f64> = (0..MODES).map(|j| 60.0 + 10.0 * j as f64).collect();
    let l = v.transpose() * &mt_fr; // MODES x 6, about the parent grid

    // Residual mass about P from the unrounded data.
    let t_p = rigid_map(-x_p);
    let d_p = t_p.transpose() * &mo * &t_p;
    let residual = &d_p - l.transpose() * &l;
    let residual_min = residual.symmetric_eigen().eigenvalues.min();

    // ---- .bdf: the deck (case control for the record, bulk data read).
    let mut bdf = String::new();
    bdf.push_str("$ Synthetic lumped-mass body clamped at GRID 1\nSOL 103\nCEND\n");
    bdf.push_str("MEFFMASS(GRID=1,ALL)=YES\nSUBCASE 1\n   METHOD = 1\n   SPC = 2\n");
    let ports: Vec<String> = std::iter::once(0)
        .chain((0..10).map(child_index))
        .map(|k| grid_id(k).to_string())
        .collect();
    let _ = writeln!(bdf, "   SET 10 = {}", ports.join(","));
    bdf.push_str("   DISPLACEMENT(PRINT) = 10\nBEGIN BULK\n");
    bdf.push_str("PARAM,GRDPNT,0\n");
    let _ = writeln!(bdf, "EIGRL,1,,,{MODES},0,,,MASS");
    for (k, x) in pos.iter().enumerate() {
        let id = grid_id(k);
        let _ = writeln!(bdf, "GRID,{id},,{:.3},{:.3},{:.3}", x.x, x.y, x.z);
        let _ = writeln!(
            bdf,
            "CONM2,{},{id},,{:.6E},,,,,\n,{:.6E},,{:.6E},,,{:.6E}",
            id + 100000,
            mass[k],
            rot[k].x,
            rot[k].y,
            rot[k].z
        );
    }
    bdf.push_str("SPCADD,2,1\nSPC1,1,123456,1\nENDDATA\n");

    // ---- .f06
    let mut f = String::new();
    let mut pg = 0;
    page(&mut f, &mut pg);
    f.push_str(&format!(
        "{:>104}\n",
        "O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R"
    ));
    let _ = writeln!(f, "0{:>62}", "REFERENCE POINT =        0");
    let _ = writeln!(f, "{:>67}", "M O");
    for i in 0..6 {
        let row: Vec<String> = (0..6).map(|j| format!("{:>14}", e(mo[(i, j)]))).collect();
        let _ = writeln!(f, "{:>23}{} *", "*", row.join(""));
    }
    let _ = writeln!(f, "{:>66}", "S");
    for i in 0..3 {
        let row: Vec<String> = (0..3)
            .map(|j| format!("{:>14}", e(if i == j { 1.0 } else { 0.0 })))
            .collect();
        let _ = writeln!(f, "{:>44}{} *", "*", row.join(""));
    }
    f.push('\n');

    // Real eigenvalues, broken over pages with the title and headings repeated.
    let eig_head = [
        format!("{:>79}", "R E A L   E I G E N V A L U E S"),
        "   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES            \
         GENERALIZED         GENERALIZED"
            .to_string(),
        "    NO.       ORDER                                                                       \
         MASS              STIFFNESS"
            .to_string(),
    ];
    for (j, w) in omega.iter().enumerate() {
        if j % PAGE_ROWS == 0 {
            page(&mut f, &mut pg);
            f.push_str(" \n");
            for h in &eig_head {
                let _ = writeln!(f, "{h}");
            }
        }
        let _ = writeln!(
            f,
            "{:>9}{:>10}{:>20}{:>20}{:>20}{:>20}{:>20}",
            j + 1,
            j + 1,
            e(w * w),
            e(*w),
            e(w / (2.0 * std::f64::consts::PI)),
            e(1.0),
            e(w * w)
        );
    }

    // MEFFMASS summary: the reference point of the participation factors.
    page(&mut f, &mut pg);
    let _ = writeln!(
        f,
        "\n{:>95}\n\n",
        "M O D A L   E F F E C T I V E   M A S S   S U M M A R Y"
    );
    let _ = writeln!(f, "{:>82}", "TOTAL EFFECTIVE MASS FRACTION");
    let _ = writeln!(
        f,
        "{:>38}AT REFERENCE POINT          1   IN BASIC COORDINATE SYSTEM\n",
        ""
    );

    // Modal participation factors, all six components, with page breaks.
    let mpf_head = [
        format!("{:>80}", "MODAL PARTICIPATION FACTORS"),
        " ".to_string(),
        "    MODE     FREQUENCY               T1                T2                T3                \
         R1                R2                R3"
            .to_string(),
        "     NO.".to_string(),
        " ".to_string(),
    ];
    for j in 0..MODES {
        if j % PAGE_ROWS == 0 {
            page(&mut f, &mut pg);
            f.push_str(" \n");
            for h in &mpf_head {
                let _ = writeln!(f, "{h}");
            }
        }
        let mut row = format!(
            "{:>8}{:>18}",
            j + 1,
            e(omega[j] / (2.0 * std::f64::consts::PI))
        );
        for c in 0..6 {
            let _ = write!(row, "{:>18}", e(l[(j, c)]));
        }
        let _ = writeln!(f, "{row}");
    }
    let mut total = format!("{:>23}    ", "TOTAL");
    for c in 0..6 {
        let _ = write!(total, "{:>18}", e(l.column(c).sum()));
    }
    let _ = writeln!(f, "\n{total}\n");

    // Eigenvectors on the SET of port grids, one page per mode.
    for j in 0..MODES {
        page(&mut f, &mut pg);
        let _ = writeln!(f, "      EIGENVALUE = {:>13}", e(omega[j] * omega[j]));
        let _ = writeln!(
            f,
            "          CYCLES = {:>13}         R E A L   E I G E N V E C T O R   N O . {:>10}",
            e(omega[j] / (2.0 * std::f64::consts::PI)),
            j + 1
        );
        f.push_str(" \n");
        f.push_str(
            "      POINT ID.   TYPE          T1             T2             T3             R1       \
             R2             R3\n",
        );
        for k in std::iter::once(0).chain((0..10).map(child_index)) {
            let mut row = format!("{:>14}      G   ", grid_id(k));
            for c in 0..6 {
                let x = if k == 0 { 0.0 } else { v[(6 * (k - 1) + c, j)] };
                let _ = write!(row, "{:>15}", ev(x));
            }
            let _ = writeln!(f, "{row}");
        }
    }
    page(&mut f, &mut pg);
    let _ = writeln!(f, "{:>72}", "* * * END OF JOB * * *");

    let stem = format!("synthetic_sol103_{seed}");
    let f06 = dir.join(format!("{stem}.f06"));
    let bdf_path = dir.join(format!("{stem}.bdf"));
    std::fs::write(&f06, f).unwrap();
    std::fs::write(&bdf_path, bdf).unwrap();
    Synthetic {
        f06,
        bdf: bdf_path,
        x_p,
        mo: mo.map(printed),
        l: l.map(printed),
        omega: omega.iter().map(|w| printed(*w)).collect(),
        residual_min,
    }
}

/// A fresh directory under the system temporary directory.
fn temp_dir() -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    let dir = std::env::temp_dir().join(format!(
        "sdt_nastran_synthetic_{}_{nanos}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The hub's clamp point `A` in the hub frame (m).
const HUB_A: [f64; 3] = [0.6, 0.0, 0.0];

fn model_text(run: &Synthetic) -> String {
    let children: Vec<String> = (0..10)
        .map(|c| format!("C{:02} = {}", c + 1, grid_id(child_index(c))))
        .collect();
    format!(
        r#"name = "synthetic_on_hub"

[bodies.hub]
kind = "rigid"
mass = 100
inertia = [[20, 0, 0], [0, 25, 0], [0, 0, 30]]
com = [0, 0, 0]
points = {{ O = [0, 0, 0], A = [{}, {}, {}] }}

[bodies.body]
kind = "nastran"
f06 = "{}"
bdf = "{}"
parent_grid = {PARENT}
child_grids = {{ {} }}
modes = {MODES}
damping = 0

[joints.root]
kind = "clamped"
parent = "hub.A"
child = "body.P"

[base]
body = "hub"
point = "O"
free = true

[[inputs]]
name = "W"
wrench = "hub.O"

[[outputs]]
name = "A"
accel = "hub.O"
"#,
        HUB_A[0],
        HUB_A[1],
        HUB_A[2],
        run.f06.display(),
        run.bdf.display(),
        children.join(", ")
    )
}

#[test]
fn a_300_mode_10_port_nastran_body_on_a_free_hub_assembles() {
    let dir = temp_dir();
    let run = write_run(&dir, 20261222);
    assert!(
        run.residual_min > 1e-4,
        "the synthetic body's residual mass must be positive definite: {:e}",
        run.residual_min
    );
    println!(
        "smallest eigenvalue of D_P - L^T L (unrounded): {:e}",
        run.residual_min
    );
    let text = model_text(&run);
    let f06_len = std::fs::metadata(&run.f06).unwrap().len();

    let start = Instant::now();
    let spec = ModelSpec::from_toml(&text, "synthetic.toml").unwrap();
    let model = assembly::build(&spec, "synthetic.toml", &dir).unwrap();
    let elapsed = start.elapsed();
    println!(
        "NASTRAN body, {MODES} modes, 10 child grids ({f06_len} byte .f06): read and assembled \
         in {:.3} ms",
        elapsed.as_secs_f64() * 1e3
    );

    // The reader alone, for the share of the .f06 in the time above.
    let start = Instant::now();
    let f06 = sdt::io::nastran::f06::read(&run.f06, Some(PARENT)).unwrap();
    let read = start.elapsed();
    assert_eq!(f06.modes.len(), MODES);
    println!(
        "of which about {:.3} ms reading the .f06",
        read.as_secs_f64() * 1e3
    );

    let sys = model.lft.nominal().unwrap();
    // Two states per kept mode; the free hub adds none.
    assert_eq!(sys.nx(), 2 * MODES);

    // Static gain of the inverse model (wrench at O in, acceleration at O
    // out): inv(D_hub + T^T MO T), T the rigid map from O to the body's
    // basic origin, at a - x_P in the hub frame (the clamp aligns the axes).
    let d_hub = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        100.0, 100.0, 100.0, 20.0, 25.0, 30.0,
    ]));
    let t = rigid_map(Vector3::from(HUB_A) - run.x_p);
    let d_total = d_hub + t.transpose() * &run.mo * &t;
    let expected = d_total.clone().try_inverse().unwrap();
    let gain = sys.dcgain().unwrap().matrix().unwrap();
    let err = (&gain - &expected).norm() / expected.norm();
    println!("static gain of the inverse model: relative error {err:e}");
    assert!(err < 1e-9, "static gain relative error {err:e}");

    // The modes, through the undamped free-free frequencies: they are those
    // of the hybrid eigenproblem in [x_O; eta] (SUPERELEMENTS.md 4.8 check
    // 6), M = [[D_total, T_P^T L^T], [L T_P, I]], K = diag(0, Om^2), with
    // T_P the rigid map from O to the clamp point A. Its non-zero
    // eigenvalues come from the Cholesky factor of M (M > 0: its Schur
    // complement is the hub plus the residual mass).
    let t_p = rigid_map(Vector3::from(HUB_A));
    let n = 6 + MODES;
    let mut m = DMatrix::identity(n, n);
    m.view_mut((0, 0), (6, 6)).copy_from(&d_total);
    let lt = &run.l * &t_p;
    m.view_mut((6, 0), (MODES, 6)).copy_from(&lt);
    m.view_mut((0, 6), (6, MODES)).copy_from(&lt.transpose());
    let mut k = DMatrix::zeros(n, n);
    for (j, w) in run.omega.iter().enumerate() {
        k[(6 + j, 6 + j)] = w * w;
    }
    let linv = m.cholesky().unwrap().l().try_inverse().unwrap();
    let sym = &linv * k * linv.transpose();
    let mut lambda: Vec<f64> = sym.symmetric_eigen().eigenvalues.iter().copied().collect();
    lambda.sort_by(f64::total_cmp);
    let hybrid: Vec<f64> = lambda[6..].iter().map(|x| x.sqrt()).collect();
    let mut w: Vec<f64> = sys
        .damp()
        .unwrap()
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.wn)
        .collect();
    w.sort_by(f64::total_cmp);
    assert_eq!(w.len(), MODES);
    let rel_max = |got: &[f64]| {
        got.iter()
            .zip(&hybrid)
            .map(|(a, b)| (a - b).abs() / b)
            .fold(0.0, f64::max)
    };
    // The poles of the unbalanced 600 x 600 A (entries up to omega_max^2 =
    // 1.6e7) carry the eigensolver's error.
    let e_poles = rel_max(&w);
    // A^2 = [[X, 0], [0, X]] for the undamped model: its eigenvalues are
    // -omega^2, each twice, and the solver is accurate on them.
    let a2 = sys.a() * sys.a();
    let mut w2: Vec<f64> = linalg::eigenvalues(&a2, "A^2")
        .unwrap()
        .iter()
        .map(|z| (-z.re).sqrt())
        .collect();
    w2.sort_by(f64::total_cmp);
    let pairs: Vec<f64> = w2.chunks(2).map(|p| p[0].max(p[1])).collect();
    let lows: Vec<f64> = w2.chunks(2).map(|p| p[0].min(p[1])).collect();
    let e_a2 = rel_max(&pairs).max(rel_max(&lows));
    println!(
        "free-free frequencies {:.6}..{:.6} rad/s vs the hybrid problem: poles {e_poles:e}, \
         A^2 {e_a2:e}",
        hybrid[0],
        hybrid[MODES - 1]
    );
    assert!(e_poles < 1e-8, "poles vs hybrid {e_poles:e}");
    assert!(e_a2 < 1e-12, "frequencies from A^2 vs hybrid {e_a2:e}");

    std::fs::remove_dir_all(&dir).unwrap();
}
