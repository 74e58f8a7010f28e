//! The NASTRAN SOL 103 run of tutorials 4 and 7: the guide's point-clamped
//! plate (a 1 m square aluminium plate meshed with 10 elements per side,
//! 121 grids, clamped in all six DOF at the grid at (0, 0.5), free
//! elsewhere), as a `.f06` and `.bdf` pair in the layout of the real
//! fixture `tests/fixtures/nastran/rod_2cbar_sol103.f06`.
//!
//! The guide's files (`ff06_plate.f06`, the NINOP `.bdf`) are not
//! available. This run is computed by sdt's own plate superelement on the
//! same mesh (Bogner-Fox-Schmit rectangles, SUPERELEMENTS.md 3.4; bending
//! only, the in-plane motion rigid): the printed tables are its modes
//! clamped at the grid of P, mass normalised, rounded to NASTRAN's 7
//! significant digits. `write_run` gives the text of both files; the
//! checked-in `examples/tutorials/tut04_plate_sol103.{f06,bdf}` are its
//! output, which tutorial 4 checks line by line.

use std::fmt::Write as _;

use sdt::blocks::plate::{plate_body_data, PlateData};
use sdt::blocks::superelement::ModalDamping;

/// Elements per side.
pub const MESH: usize = 10;
/// Side of the square plate, m.
pub const SIDE: f64 = 1.0;
/// Thickness, m.
pub const THICKNESS: f64 = 0.004;
/// Density, kg/m^3 (aluminium).
pub const DENSITY: f64 = 2700.0;
/// Young's modulus, Pa (aluminium).
pub const YOUNG: f64 = 70e9;
/// Poisson's ratio.
pub const POISSON: f64 = 0.33;
/// Modes printed (EIGRL ND).
pub const MODES: usize = 20;
/// The clamped grid's position (m, plate plane).
pub const CLAMP: [f64; 2] = [0.0, 0.5];
/// The guide's eight retained child points (tutorial 7), m.
pub const CHILDREN: [(&str, [f64; 2]); 8] = [
    ("C1", [0.0, 0.0]),
    ("C2", [0.5, 0.0]),
    ("C3", [1.0, 0.0]),
    ("C4", [0.5, 0.5]),
    ("C5", [1.0, 0.5]),
    ("C6", [0.0, 1.0]),
    ("C7", [0.5, 1.0]),
    ("C8", [1.0, 1.0]),
];

/// GRID id of the mesh node at `p` (m): row by row from (0, 0), from 1.
pub fn grid_id(p: [f64; 2]) -> u32 {
    let h = SIDE / MESH as f64;
    let ix = (p[0] / h).round() as u32;
    let iy = (p[1] / h).round() as u32;
    iy * (MESH as u32 + 1) + ix + 1
}

/// The plate's data for sdt's plate block.
pub fn plate_data() -> PlateData {
    PlateData {
        length: SIDE,
        width: SIDE,
        thickness: THICKNESS,
        density: DENSITY,
        young: YOUNG,
        poisson: POISSON,
        damping: ModalDamping::Common(0.0.into()),
        parent: CLAMP,
        children: CHILDREN.iter().map(|(n, p)| (n.to_string(), *p)).collect(),
        mesh: Some([MESH, MESH]),
        clamped_edge: None,
        modes: Some(MODES),
    }
}

/// A number as NASTRAN prints it: 7 significant digits, two-digit signed
/// exponent (`-1.234567E+02`).
fn e(x: f64) -> String {
    // NASTRAN prints no negative zero.
    let x = if x == 0.0 { 0.0 } else { x };
    let s = format!("{x:.6E}");
    match s.split_once('E') {
        Some((mantissa, exp)) => {
            let exp: i32 = exp.parse().unwrap_or(0);
            format!("{mantissa}E{exp:+03}")
        }
        None => s,
    }
}

/// An eigenvector entry: exact zeros print as `0.0`.
fn ev(x: f64) -> String {
    if x == 0.0 {
        "0.0".to_string()
    } else {
        e(x)
    }
}

/// Page header: a `1` line (title, date, page) and the two after it.
fn page(out: &mut String, n: &mut usize) {
    *n += 1;
    let _ = writeln!(
        out,
        "1    POINT-CLAMPED SQUARE PLATE, 10 X 10 ELEMENTS                             \
         DECEMBER 22, 2026  SDT PLATE RUN        PAGE {n:>5}"
    );
    out.push_str("     DEFAULT\n");
    let _ = writeln!(out, "0{:>110}", "SUBCASE 1");
}

/// The text of the `.f06` and of the `.bdf` of the run.
pub fn write_run() -> sdt::Result<(String, String)> {
    let data = plate_data();
    let body = plate_body_data("plate", &data)?;
    let mass = body.mass.nominal()?;
    let com: Vec<f64> = body
        .com
        .iter()
        .map(|v| v.nominal())
        .collect::<sdt::Result<_>>()?;
    let mut inertia = [[0.0; 3]; 3];
    for (i, row) in body.inertia.iter().enumerate() {
        for (k, v) in row.iter().enumerate() {
            inertia[i][k] = v.nominal()?;
        }
    }
    let omega: Vec<f64> = body
        .modes
        .iter()
        .map(|m| m.omega.nominal())
        .collect::<sdt::Result<_>>()?;
    let p_id = grid_id(CLAMP);

    // Weight generator about the basic origin (the plate's corner):
    // MO = [m I, -m [c]x; m [c]x, J_G - m [c]x^2].
    let c = nalgebra::Vector3::new(com[0], com[1], com[2]);
    let cx = nalgebra::Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0);
    let j = nalgebra::Matrix3::from_fn(|i, k| inertia[i][k]);
    let mut mo = nalgebra::DMatrix::zeros(6, 6);
    for i in 0..3 {
        mo[(i, i)] = mass;
        for k in 0..3 {
            mo[(i, 3 + k)] = -mass * cx[(i, k)];
            mo[(3 + i, k)] = mass * cx[(i, k)];
            mo[(3 + i, 3 + k)] = (j - mass * cx * cx)[(i, k)];
        }
    }

    // ---- .bdf
    let mut bdf = String::new();
    bdf.push_str(
        "$ Point-clamped square plate (tutorials 4 and 7), written by sdt's plate block\n",
    );
    bdf.push_str("$ 1 m x 1 m x 4 mm aluminium, 10 x 10 elements, clamped at GRID ");
    let _ = writeln!(bdf, "{p_id} (0, 0.5)");
    bdf.push_str("SOL 103\nCEND\n");
    let _ = writeln!(bdf, "MEFFMASS(GRID={p_id},ALL)=YES");
    bdf.push_str("SUBCASE 1\n   METHOD = 1\n   SPC = 2\n");
    let ports: Vec<String> = std::iter::once(p_id)
        .chain(CHILDREN.iter().map(|(_, p)| grid_id(*p)))
        .map(|g| g.to_string())
        .collect();
    let _ = writeln!(bdf, "   SET 10 = {}", ports.join(","));
    bdf.push_str("   DISPLACEMENT(PRINT) = 10\nBEGIN BULK\nPARAM,GRDPNT,0\n");
    let _ = writeln!(bdf, "EIGRL,1,,,{MODES},0,,,MASS");
    let h = SIDE / MESH as f64;
    for iy in 0..=MESH {
        for ix in 0..=MESH {
            let (x, y) = (ix as f64 * h, iy as f64 * h);
            let _ = writeln!(bdf, "GRID,{},,{x:.3},{y:.3},0.000", grid_id([x, y]));
        }
    }
    let _ = writeln!(bdf, "SPCADD,2,1\nSPC1,1,123456,{p_id}\nENDDATA");

    // ---- .f06
    let mut f = String::new();
    let mut pg = 0;
    page(&mut f, &mut pg);
    let _ = writeln!(
        f,
        "{:>104}",
        "O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R"
    );
    let _ = writeln!(f, "0{:>62}", "REFERENCE POINT =        0");
    let _ = writeln!(f, "{:>67}", "M O");
    for i in 0..6 {
        let row: Vec<String> = (0..6).map(|k| format!("{:>14}", e(mo[(i, k)]))).collect();
        let _ = writeln!(f, "{:>23}{} *", "*", row.join(""));
    }
    f.push('\n');

    page(&mut f, &mut pg);
    f.push_str(" \n");
    let _ = writeln!(f, "{:>79}", "R E A L   E I G E N V A L U E S");
    f.push_str(
        "   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES            \
         GENERALIZED         GENERALIZED\n",
    );
    f.push_str(
        "    NO.       ORDER                                                                       \
         MASS              STIFFNESS\n",
    );
    let two_pi = 2.0 * std::f64::consts::PI;
    for (k, w) in omega.iter().enumerate() {
        let _ = writeln!(
            f,
            "{:>9}{:>10}{:>20}{:>20}{:>20}{:>20}{:>20}",
            k + 1,
            k + 1,
            e(w * w),
            e(*w),
            e(w / two_pi),
            e(1.0),
            e(w * w)
        );
    }

    page(&mut f, &mut pg);
    let _ = writeln!(
        f,
        "\n{:>95}\n\n",
        "M O D A L   E F F E C T I V E   M A S S   S U M M A R Y"
    );
    let _ = writeln!(f, "{:>82}", "TOTAL EFFECTIVE MASS FRACTION");
    let _ = writeln!(
        f,
        "{:>38}AT REFERENCE POINT {p_id:>10}   IN BASIC COORDINATE SYSTEM\n",
        ""
    );

    page(&mut f, &mut pg);
    f.push_str(" \n");
    let _ = writeln!(f, "{:>80}", "MODAL PARTICIPATION FACTORS");
    f.push_str(" \n");
    f.push_str(
        "    MODE     FREQUENCY               T1                T2                T3                \
         R1                R2                R3\n",
    );
    f.push_str("     NO.\n \n");
    let mut totals = [0.0; 6];
    for (k, mode) in body.modes.iter().enumerate() {
        let mut row = format!("{:>8}{:>18}", k + 1, e(omega[k] / two_pi));
        for (c, l) in mode.participation.iter().enumerate() {
            let l = l.nominal()?;
            totals[c] += l;
            let _ = write!(row, "{:>18}", e(l));
        }
        let _ = writeln!(f, "{row}");
    }
    let mut total = format!("{:>23}    ", "TOTAL");
    for t in totals {
        let _ = write!(total, "{:>18}", e(t));
    }
    let _ = writeln!(f, "\n{total}\n");

    for (k, mode) in body.modes.iter().enumerate() {
        page(&mut f, &mut pg);
        let w = omega[k];
        let _ = writeln!(f, "      EIGENVALUE = {:>13}", e(w * w));
        let _ = writeln!(
            f,
            "          CYCLES = {:>13}         R E A L   E I G E N V E C T O R   N O . {:>10}",
            e(w / two_pi),
            k + 1
        );
        f.push_str(" \n");
        f.push_str(
            "      POINT ID.   TYPE          T1             T2             T3             R1       \
             R2             R3\n",
        );
        let mut row = format!("{p_id:>14}      G   ");
        for _ in 0..6 {
            let _ = write!(row, "{:>15}", ev(0.0));
        }
        let _ = writeln!(f, "{row}");
        for ((_, p), shape) in CHILDREN.iter().zip(&mode.shapes) {
            let mut row = format!("{:>14}      G   ", grid_id(*p));
            for v in shape {
                let _ = write!(row, "{:>15}", ev(v.nominal()?));
            }
            let _ = writeln!(f, "{row}");
        }
    }
    page(&mut f, &mut pg);
    let _ = writeln!(f, "{:>72}", "* * * END OF JOB * * *");
    Ok((f, bdf))
}
