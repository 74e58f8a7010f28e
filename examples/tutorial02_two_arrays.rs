//! Tutorial 2 of the SDTlib guide (SCwith2SAs): a spacecraft with two
//! rotating flexible solar arrays.
//!
//! The guide assembles a rigid main body and two one-port flexible arrays on
//! revolute joints with a driving mechanism, both driven by one angle
//! `Theta`, linearises the model with `ulinearize` (6 outputs, 8 inputs,
//! 16 states, `tan_Theta_div4` with 32 occurrences) and prints the total
//! mass and inertia at B, `inv(dcgain(Gu(1:6,1:6)))`, at `Theta = 0`. Its
//! remarks section recovers the mass, centre of mass and inertia of a body
//! from a 6x6 direct model `D_CatO`.
//!
//! sdt loads the same assembly from `examples/tutorials/tut02_two_arrays.toml`
//! and prints the sizes, the occurrences of `theta`, and the inverse static
//! gain of the wrench-to-acceleration channels against the guide's printed
//! 6x6 and against the rigid composite computed here by hand from the
//! bodies' masses, centres of mass and inertias (parallel axis theorem), at
//! `theta = 0` and at `theta = pi/3`. It then applies the guide's recovery
//! formulas to `D_CatO` and shows that sdt refuses the recovered inertia as
//! a rigid body (it breaks the triangle inequality).
//!
//! Data: the guide lost the arrays' data and the main body's geometry; the
//! model file states the data used, chosen to reproduce the printed 6x6
//! (the composite differs from the print by at most 0.01 per entry).
//!
//! Run: `cargo run --release --example tutorial02_two_arrays`

#[path = "tutorials/report.rs"]
mod report;

use std::path::Path;

use nalgebra::{Matrix3, Matrix6, Vector3};
use report::Report;
use sdt::prelude::*;

fn main() {
    report::main_with(run)
}

/// The model file of the tutorial.
pub fn model_file() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials/tut02_two_arrays.toml")
}

/// The guide's printed total mass and inertia at B (`1e3 x` a 4-decimal
/// matrix, so each entry is +-0.05).
const GUIDE_MASS: [[&str; 6]; 6] = [
    ["1086.0", "0.0", "0.0", "0.0", "-0.0", "8.6"],
    ["-0.0", "1086.0", "0.0", "-0.0", "-0.0", "4.3"],
    ["0.0", "-0.0", "1086.0", "-8.6", "-4.3", "0.0"],
    ["0.0", "0.0", "-8.6", "767.9", "1.4", "2.0"],
    ["-0.0", "-0.0", "-4.3", "1.4", "766.2", "-1.0"],
    ["8.6", "4.3", "0.0", "2.0", "-1.0", "115.1"],
];

/// `[v]x`, the cross-product matrix.
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation by `angle` about the unit `axis` (Rodrigues).
fn rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let k = skew(axis);
    Matrix3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}

/// A rigid body's 6x6 mass matrix at the point `p` (all in one frame): mass
/// `m`, centre of mass `g`, inertia `j_g` at the centre of mass;
/// `[[m I, -m [PG]x], [m [PG]x, J_G - m [PG]x^2]]`.
pub fn rigid_mass_at(
    m: f64,
    g: &Vector3<f64>,
    j_g: &Matrix3<f64>,
    p: &Vector3<f64>,
) -> Matrix6<f64> {
    let s = skew(&(g - p));
    let mut d = Matrix6::zeros();
    d.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    d.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s * m));
    d.fixed_view_mut::<3, 3>(3, 0).copy_from(&(s * m));
    d.fixed_view_mut::<3, 3>(3, 3).copy_from(&(j_g - s * s * m));
    d
}

/// The rigid composite of the model file's bodies at B (B's frame), the
/// arrays at angle `theta`: hub 1000 kg with its inertia at B; each array
/// 43 kg, centre of mass 1.8 m along its axis from its hinge, inertia
/// diag(55.34, 72.31, 17.01) at its centre of mass, turned by `theta` about
/// its joint axis (+z for SA1; SA2 mounted by diag(1, -1, -1), axis -z).
pub fn composite_at_b(theta: f64) -> Matrix6<f64> {
    let hub_j = Matrix3::new(75.0, 0.97, 2.0, 0.97, 40.0, -1.0, 2.0, -1.0, 80.0);
    let origin = Vector3::zeros();
    let mut d = rigid_mass_at(1000.0, &origin, &hub_j, &origin);
    let j_array = Matrix3::from_diagonal(&Vector3::new(55.34, 72.31, 17.01));
    let c_array = Vector3::new(0.0, 0.0, 1.8);
    let flip = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    let mounts = [
        (
            Vector3::new(0.05, -0.1, 0.8),
            Vector3::z(),
            Matrix3::identity(),
        ),
        (Vector3::new(0.05, -0.1, -0.8), -Vector3::z(), flip),
    ];
    for (hinge, axis, orientation) in mounts {
        // The array's frame in B's frame: columns are its axes.
        let r = rotation(&axis, theta) * orientation;
        let g = hinge + r * c_array;
        d += rigid_mass_at(43.0, &g, &(r * j_array * r.transpose()), &origin);
    }
    d
}

/// The total mass and inertia at B: the inverse of the static gain of the
/// channels `W_B -> Xdd_B` at `theta`.
fn inverse_static_gain(lft: &Lft, theta: f64) -> Result<Matrix6<f64>> {
    let sys = lft
        .eval(&[("theta", theta)])?
        .select(&[0, 1, 2, 3, 4, 5], &[0, 1, 2, 3, 4, 5])?;
    let gain = sys.dcgain()?.matrix().ok_or_else(|| Error::Argument {
        context: "tutorial 2".into(),
        reason: "the channels W_B -> Xdd_B integrate".into(),
    })?;
    let gain = Matrix6::from_iterator(gain.iter().copied());
    gain.try_inverse().ok_or_else(|| Error::Argument {
        context: "tutorial 2".into(),
        reason: "the static gain W_B -> Xdd_B is singular".into(),
    })
}

/// The guide's `D_CatO` of the remarks section.
fn d_cat_o() -> Matrix6<f64> {
    Matrix6::from_row_slice(&[
        50.0, 0.0, 0.0, 0.0, 50.0, 0.0, //
        0.0, 50.0, 0.0, -50.0, 0.0, 100.0, //
        0.0, 0.0, 50.0, 0.0, -100.0, 0.0, //
        0.0, -50.0, 0.0, 67.0, 0.0, -100.0, //
        50.0, 0.0, -100.0, 0.0, 312.0, 0.0, //
        0.0, 100.0, 0.0, -100.0, 0.0, 280.0,
    ])
}

/// Runs the tutorial and returns what it prints.
pub fn run() -> Result<Report> {
    let mut r = Report::new("Tutorial 2: spacecraft with two rotating solar arrays (SCwith2SAs)");
    let model = load(&model_file())?;
    let lft = &model.lft;
    r.text("Data (lost in the guide, chosen to reproduce its printed 6x6; see the model file):");
    r.text("  hub 1000 kg, inertia at B [[75, 0.97, 2], [0.97, 40, -1], [2, -1, 80]] kg m^2;");
    r.text("  arrays 43 kg each, centre of mass 1.8 m along the rotation axis from the hinge,");
    r.text("  inertia diag(55.34, 72.31, 17.01) kg m^2, hinges (0.05, -0.1, +-0.8) m from B,");
    r.text("  axes +z (SA1) and -z (SA2), modes 5.6, 19.3, 35.4 rad/s, damping ratio 0.003,");
    r.text("  mechanism k = 1000 N m/rad, c = 50 N m s/rad.");
    r.text("");
    r.text(format!(
        "model `{}`: {} states, {} inputs, {} outputs",
        model.name,
        lft.nx(),
        lft.nu(),
        lft.ny()
    ));
    r.guide("states", lft.nx() as f64, "16");
    r.guide("inputs (W_B, Cd1, Cd2)", lft.nu() as f64, "8");
    r.guide("outputs (Xdd_B)", lft.ny() as f64, "6");
    let theta_occ = model.occurrences("theta");
    r.text(format!(
        "theta enters through tan(theta/4) in [-1, 1]: {theta_occ} occurrences (the guide's \
         tan_Theta_div4: 32)"
    ));
    r.count(
        "occurrences of theta",
        theta_occ,
        32,
        "the guide's tan_Theta_div4: 32",
    );

    r.text("");
    r.text("Total mass and inertia at B, theta = 0: inv(dcgain(Gu(1:6,1:6)))");
    let m0 = inverse_static_gain(lft, 0.0)?;
    let c0 = composite_at_b(0.0);
    for i in 0..6 {
        let row: Vec<String> = (0..6).map(|j| format!("{:9.3}", m0[(i, j)])).collect();
        r.text(format!("  {}", row.join(" ")));
    }
    for i in 0..6 {
        for j in 0..6 {
            r.guide(
                format!("M({}, {}) at theta = 0 against the guide", i + 1, j + 1),
                m0[(i, j)],
                GUIDE_MASS[i][j],
            );
        }
    }
    let scale = c0.abs().max();
    for i in 0..6 {
        for j in i..6 {
            r.exact(
                format!("M({}, {}) at theta = 0 against the composite", i + 1, j + 1),
                m0[(i, j)],
                c0[(i, j)],
                1e-9 * scale,
                "parallel axis sum of the bodies' data, tolerance 1e-9 |M|",
            );
        }
    }
    let theta = std::f64::consts::FRAC_PI_3;
    let m1 = inverse_static_gain(lft, theta)?;
    let c1 = composite_at_b(theta);
    r.text("At theta = pi/3 the arrays' own inertias turn about their axes: the x and y");
    r.text("inertias change, the mass and first moment do not.");
    for (i, j) in [
        (0, 0),
        (0, 5),
        (1, 5),
        (3, 3),
        (4, 4),
        (5, 5),
        (3, 4),
        (3, 5),
        (4, 5),
    ] {
        r.exact(
            format!(
                "M({}, {}) at theta = pi/3 against the composite",
                i + 1,
                j + 1
            ),
            m1[(i, j)],
            c1[(i, j)],
            1e-9 * scale,
            "parallel axis sum, arrays turned, tolerance 1e-9 |M|",
        );
    }

    r.text("");
    r.text("Remarks section: a body from its 6x6 direct model D_CatO at O");
    let d = d_cat_o();
    let m = d[(0, 0)];
    let og = Vector3::new(d[(1, 5)], -d[(0, 5)], d[(0, 4)]) / m;
    let s = skew(&og);
    let j_g = d.fixed_view::<3, 3>(3, 3).into_owned() + s * s * m;
    r.text("  m = D(1,1), OG = [D(2,6); -D(1,6); D(1,5)] / m, J_G = D(4:6,4:6) + m [OG]x^2");
    r.guide("m_C (kg)", m, "50");
    for (k, printed) in ["2", "0", "1"].into_iter().enumerate() {
        r.guide(format!("OG({}) (m)", k + 1), og[k], printed);
    }
    let printed_j = [["17", "0", "0"], ["0", "62", "0"], ["0", "0", "80"]];
    for i in 0..3 {
        for j in 0..3 {
            r.guide(
                format!("J_CatG({}, {}) (kg m^2)", i + 1, j + 1),
                j_g[(i, j)],
                printed_j[i][j],
            );
        }
    }
    let rebuilt = rigid_mass_at(m, &og, &j_g, &Vector3::zeros());
    r.exact(
        "D_CatO rebuilt from (m, OG, J_G): largest entry error",
        (rebuilt - d).abs().max(),
        0.0,
        1e-12,
        "the recovery inverted by the parallel axis theorem",
    );
    let mut principal: Vec<f64> = j_g.symmetric_eigenvalues().iter().copied().collect();
    principal.sort_by(f64::total_cmp);
    r.exact(
        "triangle margin I1 + I2 - I3 of J_CatG (kg m^2)",
        principal[0] + principal[1] - principal[2],
        -1.0,
        1e-9,
        "17 + 62 - 80: no rigid body has this inertia",
    );
    let positive_definite = d.cholesky().is_some();
    r.count(
        "D_CatO positive definite (1 yes)",
        usize::from(positive_definite),
        1,
        "Cholesky factorisation of the guide's D_CatO",
    );
    let body = format!(
        "name = \"cat\"\n[bodies.c]\nkind = \"rigid\"\nmass = {m}\n\
         inertia = [[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]]\ncom = [{}, {}, {}]\n\
         points = {{ O = [0, 0, 0] }}\n[base]\nbody = \"c\"\npoint = \"O\"\nfree = true\n\
         [[inputs]]\nname = \"W\"\nwrench = \"c.O\"\n[[outputs]]\nname = \"A\"\naccel = \"c.O\"\n",
        j_g[(0, 0)],
        j_g[(0, 1)],
        j_g[(0, 2)],
        j_g[(1, 0)],
        j_g[(1, 1)],
        j_g[(1, 2)],
        j_g[(2, 0)],
        j_g[(2, 1)],
        j_g[(2, 2)],
        og[0],
        og[1],
        og[2]
    );
    let refused = match ModelSpec::from_toml(&body, "cat.toml")
        .and_then(|spec| build(&spec, "cat.toml", Path::new(".")))
    {
        Ok(_) => None,
        Err(e) => Some(e.to_string()),
    };
    r.text(format!(
        "  sdt on a rigid body with these data: {}",
        refused.as_deref().unwrap_or("accepted")
    ));
    r.count(
        "the recovered body refused by sdt's admissibility check (1 yes)",
        usize::from(refused.is_some()),
        1,
        "J_CatG breaks the triangle inequality, D_CatO is positive definite",
    );
    Ok(r)
}
