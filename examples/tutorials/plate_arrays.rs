//! The rigid reference of tutorials 4 and 8: tutorial 3's main body
//! (1000 kg, inertia diag(75, 40, 80) kg m^2 at B) with two square plates
//! hinged at (0, +-1, 0), each along the hinge's outward y at theta = 0,
//! computed by hand (parallel axis), independently of the assembly.

use nalgebra::{DMatrix, Matrix3, Vector3};

/// The rigid direct model (6x6, at B, main-body frame) of the main body and
/// both plates of side `side` (m), thickness `thickness` (m) and density
/// `density` (kg/m^3).
pub fn rigid_composite(side: f64, thickness: f64, density: f64) -> DMatrix<f64> {
    let (a, t) = (side, thickness);
    let m = density * a * a * t;
    let j_plate = Matrix3::from_diagonal(&Vector3::new(
        m * (a * a + t * t) / 12.0,
        m * (a * a + t * t) / 12.0,
        m * (a * a + a * a) / 12.0,
    ));
    // Child x along parent +y (SA1) or -y (SA2); the plate's centre of mass
    // is a/2 from its hinge along child x, the hinges at (0, +-1, 0).
    let r1 = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let r2 = Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let mut total_mass = 1000.0;
    let mut first = Vector3::zeros();
    let mut j_b = Matrix3::from_diagonal(&Vector3::new(75.0, 40.0, 80.0));
    for (rot, side) in [(r1, 1.0), (r2, -1.0)] {
        let c = Vector3::new(0.0, side * (1.0 + a / 2.0), 0.0);
        total_mass += m;
        first += m * c;
        j_b += rot * j_plate * rot.transpose()
            + m * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
    }
    let s = Matrix3::new(
        0.0, -first.z, first.y, first.z, 0.0, -first.x, -first.y, first.x, 0.0,
    );
    let mut d = DMatrix::zeros(6, 6);
    for i in 0..3 {
        d[(i, i)] = total_mass;
        for k in 0..3 {
            d[(i, 3 + k)] = -s[(i, k)];
            d[(3 + i, k)] = s[(i, k)];
            d[(3 + i, 3 + k)] = j_b[(i, k)];
        }
    }
    d
}
