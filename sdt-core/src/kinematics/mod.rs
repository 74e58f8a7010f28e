//! Rigid-body kinematics and mass properties (BLOCKS.md section 1).
//!
//! Twists are `[a_P; wd]` (linear acceleration of `P`, m/s^2; angular
//! acceleration, rad/s^2), wrenches `[F; T_P]` (N; N m about `P`).
//! `tau_AB` maps twists from `B` to `A` (`Xdd_A = tau_AB Xdd_B`) and
//! wrenches from `A` to `B` (`W_B = tau_AB^T W_A`).

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3};

use crate::error::{Error, Result};
use crate::lft::{matrix, Lft, Value};

/// Skew matrix `[x]x`, with `[x]x y = x × y`.
pub fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// Unit vectors `(a, b)` completing the unit vector `v` to a right-handed
/// orthonormal basis `(a, b, v)`: `a x b = v`, `b x v = a`, `v x a = b`.
///
/// The one convention of the crate: `a` is the projection on the plane
/// normal to `v` of the coordinate axis least aligned with `v` (the first
/// such axis on a tie; well conditioned), normalised, and `b = v x a`. For
/// `v = z` this gives `(x, y)`. Callers that need another basis of the same
/// plane derive it from this pair (the wheel's rows are `[b; -a]`).
pub(crate) fn plane_basis(v: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let i = v.iamin();
    let mut e = Vector3::zeros();
    e[i] = 1.0;
    let a = (e - v * v[i]).normalize();
    let b = v.cross(&a);
    (a, b)
}

/// `e = [0; v]` (6x1): the direction in twist space of a rotation rate
/// about the unit axis `v` (rad/s per rad/s of joint rate), and, transposed,
/// the selection of the torque about `v` from a wrench.
pub(crate) fn axis_twist(v: &Vector3<f64>) -> DMatrix<f64> {
    let mut e = DMatrix::zeros(6, 1);
    e.view_mut((3, 0), (3, 1)).copy_from(v);
    e
}

/// A `rows x cols` zero matrix with the `n x n` identity placed with its
/// top-left corner at `(row, col)`: the selection and injection matrices of
/// the block library (`[I; 0]`, `[0, I]`, `[I, 0]` and the like).
/// The block must fit: `row + n <= rows`, `col + n <= cols`.
pub(crate) fn placed_identity(
    rows: usize,
    cols: usize,
    row: usize,
    col: usize,
    n: usize,
) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |r, c| {
        f64::from(u8::from(
            r >= row && c >= col && r - row == c - col && r - row < n,
        ))
    })
}

/// Kinematic model `tau_AB = [[I3, [AB]x], [0, I3]]`, `ab` the vector from `A` to `B` (m).
pub fn tau(ab: &Vector3<f64>) -> Matrix6<f64> {
    let mut t = Matrix6::identity();
    t.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(ab));
    t
}

/// Direct dynamic model `D_G = diag(m I3, J_G)` at the centre of mass (kg, kg m^2).
pub fn rigid_model_at_com(mass: f64, inertia_g: &Matrix3<f64>) -> Matrix6<f64> {
    let mut d = Matrix6::zeros();
    d.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * mass));
    d.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia_g);
    d
}

/// Transport of a direct dynamic model from `A` to `B`: `D_B = tau_AB^T D_A tau_AB`,
/// `ab` the vector from `A` to `B` (m).
pub fn transport(d_a: &Matrix6<f64>, ab: &Vector3<f64>) -> Matrix6<f64> {
    let t = tau(ab);
    t.transpose() * d_a * t
}

/// Rigid direct dynamic model at `P`: `D_P = tau_GP^T D_G tau_GP`, from the
/// mass (kg), the inertia at the centre of mass (kg m^2) and `gp`, the vector
/// from the centre of mass `G` to `P` (m).
pub fn rigid_model(mass: f64, inertia_g: &Matrix3<f64>, gp: &Vector3<f64>) -> Matrix6<f64> {
    transport(&rigid_model_at_com(mass, inertia_g), gp)
}

/// Mass properties recovered from a direct dynamic model at a point `O`.
#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass: f64,
    /// Vector from `O` to the centre of mass `G`, m.
    pub com: Vector3<f64>,
    /// Inertia at `G`, kg m^2.
    pub inertia_g: Matrix3<f64>,
}

/// Recovers `m`, `OG` and `J_G` from a 6x6 direct model `D_O` (BLOCKS.md
/// section 1): `m = D_O[0][0]`, `OG = [D_O[1][5], -D_O[0][5], D_O[0][4]] / m`,
/// `J_G = D_O[3..6][3..6] + m [OG]x^2`. The model must be symmetric, with a
/// positive mass, a translational block `m I3` and the coupling block of a
/// rigid body. `J_G` is returned as computed: the blocks that use it check it
/// with [`check_inertia`] (the example of BLOCKS.md section 1 gives
/// `diag(17, 62, 80)`, which misses the triangle inequality by 1 kg m^2).
pub fn mass_properties(d_o: &Matrix6<f64>) -> Result<MassProperties> {
    let err = |reason: String| Error::numerical("mass properties from a 6x6 model", reason);
    if d_o.iter().any(|x| !x.is_finite()) {
        return Err(err("the model has non-finite entries".into()));
    }
    let scale = d_o.norm();
    let tol = 1e-9 * scale;
    if (d_o - d_o.transpose()).norm() > tol {
        return Err(err("the model is not symmetric".into()));
    }
    let mass = d_o[(0, 0)];
    if mass <= 0.0 {
        return Err(err(format!("the mass D_O[0][0] = {mass} is not positive")));
    }
    if (d_o.fixed_view::<3, 3>(0, 0) - Matrix3::identity() * mass).norm() > tol {
        return Err(err("the translational block is not m I3".into()));
    }
    let com = Vector3::new(d_o[(1, 5)], -d_o[(0, 5)], d_o[(0, 4)]) / mass;
    let s = skew(&com);
    // The coupling block must be the one a rigid body gives: -m [OG]x.
    if (d_o.fixed_view::<3, 3>(0, 3) + s * mass).norm() > tol {
        return Err(err(
            "the coupling block is not -m [OG]x of a rigid body".into()
        ));
    }
    let inertia_g = d_o.fixed_view::<3, 3>(3, 3) + s * s * mass;
    Ok(MassProperties {
        mass,
        com,
        inertia_g,
    })
}

/// Checks that a 3x3 inertia (kg m^2) is symmetric, positive definite and
/// satisfies the triangle inequalities of its principal moments
/// (`I1 + I2 >= I3` for every ordering); returns the reason otherwise.
pub fn check_inertia(j: &Matrix3<f64>) -> std::result::Result<(), String> {
    if j.iter().any(|x| !x.is_finite()) {
        return Err("the inertia has non-finite entries".into());
    }
    let scale = j.norm().max(f64::MIN_POSITIVE);
    if (j - j.transpose()).norm() > 1e-9 * scale {
        return Err(format!("the inertia is not symmetric: {j:?}"));
    }
    let m = crate::linalg::symmetric_eigenvalues(
        &DMatrix::from_column_slice(3, 3, j.as_slice()),
        "the inertia",
    )
    .map_err(|e| e.to_string())?;
    if m[0] <= 0.0 {
        return Err(format!(
            "the inertia is not positive definite (principal moments {m:?})"
        ));
    }
    if m[0] + m[1] < m[2] * (1.0 - 1e-9) {
        return Err(format!(
            "the principal moments {m:?} violate the triangle inequality I1 + I2 >= I3"
        ));
    }
    Ok(())
}

/// Checks that a 3x3 inertia (kg m^2) is symmetric and positive
/// semi-definite up to the relative tolerance `tol`: its principal moments
/// `I1 <= I2 <= I3` satisfy `I3 > 0`, `I1 >= -tol I3` and
/// `I1 + I2 >= I3 (1 - tol)`. A body whose masses lie on a line has
/// `I1 = 0` (SUPERELEMENTS.md 4.6 step 3); returns the reason otherwise.
pub fn check_semidefinite_inertia(j: &Matrix3<f64>, tol: f64) -> std::result::Result<(), String> {
    if j.iter().any(|x| !x.is_finite()) {
        return Err("the inertia has non-finite entries".into());
    }
    let scale = j.norm().max(f64::MIN_POSITIVE);
    if (j - j.transpose()).norm() > 1e-9 * scale {
        return Err(format!("the inertia is not symmetric: {j:?}"));
    }
    let m = crate::linalg::symmetric_eigenvalues(
        &DMatrix::from_column_slice(3, 3, j.as_slice()),
        "the inertia",
    )
    .map_err(|e| e.to_string())?;
    if m[2] <= 0.0 || m[0] < -tol * m[2] {
        return Err(format!(
            "the inertia is not positive semi-definite (principal moments {m:?})"
        ));
    }
    if m[0] + m[1] < m[2] * (1.0 - tol) {
        return Err(format!(
            "the principal moments {m:?} violate the triangle inequality I1 + I2 >= I3"
        ));
    }
    Ok(())
}

/// `[x]x` as a 3x3 static LFT of parameter-dependent coordinates.
pub fn skew_lft(x: &[Value; 3]) -> Result<Lft> {
    matrix(&skew_entries(x)?)
}

fn skew_entries(x: &[Value; 3]) -> Result<Vec<Vec<Value>>> {
    let z = Value::Number(0.0);
    Ok(vec![
        vec![z.clone(), x[2].negated()?, x[1].clone()],
        vec![x[2].clone(), z.clone(), x[0].negated()?],
        vec![x[1].negated()?, x[0].clone(), z],
    ])
}

/// `tau_AB` as a 6x6 static LFT; `ab` the vector from `A` to `B` (m).
pub fn tau_lft(ab: &[Value; 3]) -> Result<Lft> {
    let s = skew_entries(ab)?;
    let entries: Vec<Vec<Value>> = (0..6)
        .map(|i| {
            (0..6)
                .map(|j| match (i < 3, j < 3) {
                    (true, false) => s[i][j - 3].clone(),
                    _ => Value::Number(if i == j { 1.0 } else { 0.0 }),
                })
                .collect()
        })
        .collect();
    matrix(&entries)
}

/// Difference `b - a` of two points given by parameter-dependent coordinates.
pub fn difference(b: &[Value; 3], a: &[Value; 3]) -> Result<[Value; 3]> {
    let d = |i: usize| -> Result<Value> {
        match (&b[i], &a[i]) {
            (Value::Number(x), Value::Number(y)) => Ok(Value::Number(x - y)),
            (x, y) => Value::from_lft((x.to_lft()? - y.to_lft()?).build()?),
        }
    };
    Ok([d(0)?, d(1)?, d(2)?])
}

/// A 3-vector of numbers as values.
pub fn numbers(v: &Vector3<f64>) -> [Value; 3] {
    [Value::Number(v.x), Value::Number(v.y), Value::Number(v.z)]
}

/// A dense copy of a fixed-size matrix.
pub fn dense<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_basis_is_right_handed_orthonormal() {
        for v in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.3, 0.2).normalize(),
        ] {
            let (a, b) = plane_basis(&v);
            assert!((a.cross(&b) - v).norm() < 1e-15);
            assert!((b.cross(&v) - a).norm() < 1e-15);
            assert!(a.dot(&v).abs() < 1e-15 && b.dot(&v).abs() < 1e-15);
            assert!((a.norm() - 1.0).abs() < 1e-15 && (b.norm() - 1.0).abs() < 1e-15);
        }
        // The documented case: z completes (x, y), exactly.
        assert_eq!(plane_basis(&Vector3::z()), (Vector3::x(), Vector3::y()));
    }

    #[test]
    fn axis_twist_and_placed_identity() {
        let e = axis_twist(&Vector3::new(0.0, 0.6, 0.8));
        assert_eq!(e.as_slice(), &[0.0, 0.0, 0.0, 0.0, 0.6, 0.8]);
        let m = placed_identity(4, 5, 1, 2, 2);
        let mut expected = DMatrix::zeros(4, 5);
        expected[(1, 2)] = 1.0;
        expected[(2, 3)] = 1.0;
        assert_eq!(m, expected);
        assert_eq!(placed_identity(3, 4, 0, 0, 3), DMatrix::identity(3, 4));
    }
    use crate::lft::{Parameter, Range};

    #[test]
    fn mass_properties_of_the_section_1_example() {
        let d = Matrix6::from_row_slice(&[
            50.0, 0.0, 0.0, 0.0, 50.0, 0.0, //
            0.0, 50.0, 0.0, -50.0, 0.0, 100.0, //
            0.0, 0.0, 50.0, 0.0, -100.0, 0.0, //
            0.0, -50.0, 0.0, 67.0, 0.0, -100.0, //
            50.0, 0.0, -100.0, 0.0, 312.0, 0.0, //
            0.0, 100.0, 0.0, -100.0, 0.0, 280.0,
        ]);
        let p = mass_properties(&d).unwrap();
        assert_eq!(p.mass, 50.0);
        assert!((p.com - Vector3::new(2.0, 0.0, 1.0)).norm() < 1e-14);
        assert!(
            (p.inertia_g - Matrix3::from_diagonal(&Vector3::new(17.0, 62.0, 80.0))).norm() < 1e-12
        );
        // 17 + 62 < 80: the spec's example is not a physical inertia.
        assert!(check_inertia(&p.inertia_g).is_err());
        // And back: D_O = tau_GO^T D_G tau_GO with GO = -OG.
        let back = rigid_model(p.mass, &p.inertia_g, &(-p.com));
        assert!((back - d).norm() < 1e-12);
    }

    #[test]
    fn semidefinite_inertia_accepts_masses_on_a_line() {
        let d = |a: f64, b: f64, c: f64| Matrix3::from_diagonal(&Vector3::new(a, b, c));
        // Masses on the x axis: I1 = 0, I2 = I3 (the NASTRAN rod).
        assert!(check_semidefinite_inertia(&d(0.0, 2.65, 2.65), 1e-5).is_ok());
        assert!(check_inertia(&d(0.0, 2.65, 2.65)).is_err());
        // Rounding within the tolerance: I1 = -0.9e-5 I3, I1 + I2 = I3 (1 - 0.9e-5).
        assert!(check_semidefinite_inertia(&d(-0.9e-5, 1.0, 1.0), 1e-5).is_ok());
        assert!(check_semidefinite_inertia(&d(-1.1e-5, 1.0, 1.0), 1e-5).is_err());
        assert!(check_semidefinite_inertia(&d(0.0, 1.0 - 1.1e-5, 1.0), 1e-5).is_err());
        assert!(check_semidefinite_inertia(&d(0.0, 0.0, 0.0), 1e-5).is_err());
        assert!(check_semidefinite_inertia(&d(f64::NAN, 1.0, 1.0), 1e-5).is_err());
    }

    #[test]
    fn transport_is_the_parallel_axis_theorem() {
        // A point mass m at distance r along x: inertia about the point is m r^2 on y and z.
        let (m, r) = (3.0, 0.7);
        let d = rigid_model(m, &Matrix3::zeros(), &Vector3::new(-r, 0.0, 0.0)); // G -> P = -r x
        assert!(
            (d[(4, 4)] - m * r * r).abs() < 1e-14
                && (d[(5, 5)] - m * r * r).abs() < 1e-14
                && d[(3, 3)].abs() < 1e-14
        );
        // Transport composes: A -> B -> C equals A -> C.
        let da = rigid_model(
            2.0,
            &Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 2.5)),
            &Vector3::new(0.1, -0.2, 0.3),
        );
        let (ab, bc) = (Vector3::new(0.5, 1.0, -0.3), Vector3::new(-0.2, 0.4, 0.9));
        assert!((transport(&transport(&da, &ab), &bc) - transport(&da, &(ab + bc))).norm() < 1e-13);
        // tau_AB^-1 = tau_BA.
        assert!((tau(&ab) * tau(&(-ab)) - Matrix6::identity()).norm() < 1e-15);
    }

    #[test]
    fn inadmissible_mass_data_is_refused() {
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0))).is_err());
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0))).is_err());
        assert!(check_inertia(&Matrix3::new(1.0, 0.2, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)).is_err());
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 2.0))).is_ok());
        let mut d = rigid_model(1.0, &Matrix3::identity(), &Vector3::zeros());
        d[(0, 0)] = -1.0;
        assert!(mass_properties(&d).is_err());
    }

    #[test]
    fn parametric_tau_matches_numbers() {
        let x = Parameter::new("x", 0.5, Range::PlusMinus(0.1)).unwrap();
        let ab = [Value::from(&x), Value::Number(-1.0), Value::Number(2.0)];
        let t = tau_lft(&ab).unwrap();
        assert_eq!(t.delta_size(), 2); // x enters [AB]x twice (rank 2)
        let at = t.eval(&[("x", 0.55)]).unwrap();
        assert!((at.d() - dense(&tau(&Vector3::new(0.55, -1.0, 2.0)))).norm() < 1e-15);
    }
}
