//! DCM blocks (BLOCKS.md sections 2 and 3): the LFT rotations in
//! `sigma = tan(theta / 4)` against the exact rotation, the exact rotation
//! against independent formulas (the explicit matrix about `z`, nalgebra's
//! axis-angle rotation), occurrence counts, and DCM admissibility.

mod common;

use nalgebra::{DMatrix, Matrix3, Rotation3, Unit, Vector3};
use rand::Rng;
use sdt::blocks::rotation::{dcm, rotation3, rotation6, rotation6_from_dcm};
use sdt::blocks::{Angle, UnitAxis};
use sdt::lft::{Lft, Parameter, Range};
use std::f64::consts::PI;

/// `diag(P, P)`, written here so that the 6x6 check does not use the library's.
fn diag6(p: &Matrix3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |i, j| {
        if (i < 3) == (j < 3) {
            p[(i % 3, j % 3)]
        } else {
            0.0
        }
    })
}

fn to_dense(p: &Matrix3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, 3, |i, j| p[(i, j)])
}

fn axes() -> Vec<UnitAxis> {
    vec![
        UnitAxis::z(),
        UnitAxis::x(),
        UnitAxis::new(Vector3::new(0.3, -0.8, 0.52).normalize(), "axis")
            .unwrap()
            .0,
    ]
}

/// The four angle forms of MODEL_FORMAT.md: `p`, `-p`, `p + c`, `-p + c`.
fn forms(p: &Parameter) -> Vec<(Angle, f64, f64)> {
    [(false, 0.0), (true, 0.0), (false, 0.7), (true, -2.1)]
        .iter()
        .map(|&(negated, offset)| {
            let sign = if negated { -1.0 } else { 1.0 };
            (
                Angle::Param {
                    parameter: p.clone(),
                    negated,
                    offset,
                },
                sign,
                offset,
            )
        })
        .collect()
}

fn full_turn() -> Parameter {
    Parameter::angle("theta", 0.0, Range::Interval(-PI, PI)).unwrap()
}

/// Asymmetric range: the LFT variable is normalised about the centre of
/// `[tan(lo/4), tan(hi/4)]`, not about the nominal.
fn lopsided() -> Parameter {
    Parameter::angle("phi", 1.0, Range::Interval(-0.5, 2.8)).unwrap()
}

/// The exact rotation about `z`, written out.
fn about_z(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

#[test]
fn exact_rotation_matches_independent_formulas() {
    let mut rng = common::rng(1);
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        let theta = rng.gen_range(-PI..PI);
        worst = worst.max((dcm(&UnitAxis::z(), theta) - about_z(theta)).norm());
        for axis in axes() {
            let reference =
                Rotation3::from_axis_angle(&Unit::new_normalize(axis.vector()), theta).into_inner();
            worst = worst.max((dcm(&axis, theta) - reference).norm());
        }
    }
    eprintln!("exact rotation vs independent formulas: max error {worst:e}");
    assert!(worst < 1e-14, "exact rotation error {worst:e}");
    // Columns of P_ab are R_b's unit vectors in R_a: a quarter turn about z
    // takes x_b to y_a.
    let q = dcm(&UnitAxis::z(), PI / 2.0);
    assert!((q.column(0) - Vector3::y()).norm() < 1e-15);
}

/// One rotation under test: `P_v(sign p + offset)` or its transpose, 3x3 or 6x6.
struct Case<'a> {
    p: &'a Parameter,
    axis: &'a UnitAxis,
    sign: f64,
    offset: f64,
    transposed: bool,
    six: bool,
}

impl Case<'_> {
    /// The exact rotation at parameter value `value`.
    fn exact(&self, value: f64) -> DMatrix<f64> {
        let mut p = dcm(self.axis, self.sign * value + self.offset);
        if self.transposed {
            p = p.transpose();
        }
        if self.six {
            diag6(&p)
        } else {
            to_dense(&p)
        }
    }

    /// Max error over `n` random parameter values between `lft` and the exact rotation.
    fn error(&self, lft: &Lft, n: usize, rng: &mut impl Rng) -> f64 {
        let mut worst = 0.0f64;
        for _ in 0..n {
            let value = rng.gen_range(self.p.lo()..=self.p.hi());
            let got = lft.eval(&[(self.p.name(), value)]).unwrap();
            worst = worst.max((got.d() - self.exact(value)).abs().max());
        }
        worst
    }
}

#[test]
fn parametric_rotations_equal_the_exact_rotation() {
    let mut rng = common::rng(2);
    let mut worst = 0.0f64;
    let mut cases = 0;
    for p in [full_turn(), lopsided()] {
        for axis in axes() {
            for (k, (angle, sign, offset)) in forms(&p).into_iter().enumerate() {
                for transposed in [false, true] {
                    let r3 = rotation3(&axis, &angle, transposed).unwrap();
                    let r6 = rotation6(&axis, &angle, transposed).unwrap();
                    assert_eq!(r3.occurrences(), vec![(p.name().to_string(), 4)]);
                    assert_eq!(r6.occurrences(), vec![(p.name().to_string(), 8)]);
                    assert_eq!((r3.nu(), r3.ny(), r6.nu(), r6.ny()), (3, 3, 6, 6));
                    // 1000 angles for the plain direct form, 100 for the variants.
                    let n = if k == 0 && !transposed { 1000 } else { 100 };
                    for (lft, six) in [(&r3, false), (&r6, true)] {
                        let case = Case {
                            p: &p,
                            axis: &axis,
                            sign,
                            offset,
                            transposed,
                            six,
                        };
                        worst = worst.max(case.error(lft, n, &mut rng));
                        cases += 1;
                    }
                }
            }
        }
    }
    assert_eq!(cases, 96);
    eprintln!("parametric rotations: max error {worst:e} over {cases} cases");
    assert!(worst < 1e-12, "LFT rotation error {worst:e}");
}

#[test]
fn direct_times_transposed_is_identity() {
    let mut rng = common::rng(3);
    let mut worst = 0.0f64;
    for p in [full_turn(), lopsided()] {
        for axis in axes() {
            for (angle, ..) in forms(&p) {
                let direct = rotation6(&axis, &angle, false).unwrap();
                let back = rotation6(&axis, &angle, true).unwrap();
                let product = (&back * &direct).build().unwrap();
                for _ in 0..30 {
                    let value = rng.gen_range(p.lo()..=p.hi());
                    let at = product.eval(&[(p.name(), value)]).unwrap();
                    worst = worst.max((at.d() - DMatrix::identity(6, 6)).abs().max());
                }
            }
        }
    }
    eprintln!("direct times transposed: max |P^T P - I| {worst:e}");
    assert!(worst < 1e-12, "P^T P - I error {worst:e}");
}

#[test]
fn fixed_angles_are_constants() {
    let axis = axes()[2];
    let theta = -2.345;
    let r3 = rotation3(&axis, &Angle::Fixed(theta), false).unwrap();
    let r6t = rotation6(&axis, &Angle::Fixed(theta), true).unwrap();
    assert_eq!((r3.delta_size(), r6t.delta_size()), (0, 0));
    let want = Rotation3::from_axis_angle(&Unit::new_normalize(axis.vector()), theta).into_inner();
    let e3 = (r3.nominal().unwrap().d() - to_dense(&want)).abs().max();
    let e6 = (r6t.nominal().unwrap().d() - diag6(&want.transpose()))
        .abs()
        .max();
    assert!(e3 < 1e-15 && e6 < 1e-15, "{e3:e} {e6:e}");
    assert!(rotation3(&axis, &Angle::Fixed(f64::NAN), false).is_err());
}

#[test]
fn dcms_are_checked() {
    let good = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.4).into_inner();
    let r = rotation6_from_dcm(&good).unwrap();
    assert_eq!(r.delta_size(), 0);
    assert!((r.nominal().unwrap().d() - diag6(&good)).abs().max() < 1e-16);
    // Scaled (not orthonormal), a reflection (det -1), a shear, a NaN.
    let mut reflection = good;
    reflection.set_column(2, &(-good.column(2)));
    let mut shear = Matrix3::identity();
    shear[(0, 1)] = 1e-6;
    let mut nan = good;
    nan[(1, 1)] = f64::NAN;
    for (bad, what) in [
        (good * 1.001, "orthonormal"),
        (reflection, "determinant"),
        (shear, "orthonormal"),
        (nan, "finite"),
    ] {
        let err = rotation6_from_dcm(&bad).unwrap_err().to_string();
        assert!(err.contains(what), "{err}");
    }
    // Within the 1e-9 tolerance: accepted.
    let mut nearly = good;
    nearly[(0, 0)] += 1e-11;
    assert!(rotation6_from_dcm(&nearly).is_ok());
}
