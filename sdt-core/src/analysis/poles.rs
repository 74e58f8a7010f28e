//! Poles with natural frequency and damping ratio.

use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::linsys::StateSpace;

/// One pole `s = re + j im` (1/s) with its natural frequency `wn = |s|`
/// (rad/s) and damping ratio `zeta = -re / wn`. A pole at the origin has
/// `wn = 0` and no damping ratio (`zeta = None`): it is an integrator, and
/// `-re / wn` of a rounding-level eigenvalue is noise (+-0.5 for `1e-9 j`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pole {
    /// Real part, 1/s.
    pub re: f64,
    /// Imaginary part, rad/s.
    pub im: f64,
    /// Natural frequency, rad/s.
    pub wn: f64,
    /// Damping ratio (dimensionless); `None` for a pole at the origin.
    pub zeta: Option<f64>,
}

/// Relative size (to the largest entry of `A`) below which an eigenvalue is the
/// origin: an exact zero comes out of the eigenvalue iteration as
/// `O(eps ||A||)`, a million times below this cut, while the slowest
/// physical pole of a structural model sits well above it.
pub const ZERO_POLE_TOLERANCE: f64 = 1e-10;

impl From<Complex64> for Pole {
    fn from(s: Complex64) -> Self {
        let wn = s.norm();
        let zeta = (wn != 0.0).then(|| -s.re / wn);
        Pole {
            re: s.re,
            im: s.im,
            wn,
            zeta,
        }
    }
}

impl StateSpace {
    /// Eigenvalues of `A` (1/s), from faer's implicit QR iteration
    /// (nalgebra's Schur iteration fails on some undamped structural models).
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        if self.nx() == 0 {
            return Ok(Vec::new());
        }
        crate::linalg::eigenvalues(&self.a, "poles (eigenvalues of A)")
    }

    /// Damping table: poles sorted by natural frequency, then imaginary
    /// part. A pole of modulus at most [`ZERO_POLE_TOLERANCE`] times the
    /// largest entry of `A` is reported as exactly 0, with no damping ratio.
    /// Errors as [`poles`](Self::poles), and if a natural frequency `|s|`
    /// exceeds the range of f64 (both parts of a pole near 1e308).
    pub fn damp(&self) -> Result<Vec<Pole>> {
        // The largest entry is a norm of A within a factor nx of its 2-norm
        // and, unlike the 2-norm, cannot overflow.
        let zero = ZERO_POLE_TOLERANCE * self.a.amax();
        let mut poles: Vec<Pole> = self
            .poles()?
            .into_iter()
            .map(|s| {
                if s.norm() <= zero {
                    Pole::from(Complex64::new(0.0, 0.0))
                } else {
                    Pole::from(s)
                }
            })
            .collect();
        if let Some(p) = poles.iter().find(|p| !p.wn.is_finite()) {
            return Err(Error::numerical(
                "damping table",
                format!(
                    "the natural frequency |s| of the pole {:e}{:+e}j overflows the range of f64",
                    p.re, p.im
                ),
            ));
        }
        poles.sort_by(|a, b| a.wn.total_cmp(&b.wn).then(a.im.total_cmp(&b.im)));
        Ok(poles)
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use crate::StateSpace;

    /// Poles of matrices at the top of the range (an eigenvalue of 3e308
    /// exceeds f64, so does the modulus of 1.5e308 (1 + j)) and spanning
    /// 1e-300..1e200: finite values or an error naming the poles, never
    /// `inf` or NaN, within the iteration bound.
    #[test]
    fn poles_of_hostile_matrices_are_finite_or_errors() {
        let top = DMatrix::from_row_slice(2, 2, &[1.5e308, 1.5e308, 1.5e308, 1.5e308]);
        let wide = DMatrix::from_fn(5, 5, |i, j| {
            10f64.powi(-300 + 100 * ((i + 2 * j) % 6) as i32)
        });
        // Poles 1.5e308 (1 +- j): finite parts, |s| = 2.1e308 is not.
        let rotation = DMatrix::from_row_slice(2, 2, &[1.5e308, 1.5e308, -1.5e308, 1.5e308]);
        let e = StateSpace::new(
            rotation,
            DMatrix::zeros(2, 1),
            DMatrix::zeros(1, 2),
            DMatrix::zeros(1, 1),
        )
        .unwrap()
        .damp()
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("damping table: the natural frequency"),
            "{e}"
        );
        for a in [top, wide] {
            let n = a.nrows();
            let s = StateSpace::new(
                a,
                DMatrix::zeros(n, 1),
                DMatrix::zeros(1, n),
                DMatrix::zeros(1, 1),
            )
            .unwrap();
            let r =
                crate::linalg::tests::within(std::time::Duration::from_secs(10), move || s.damp());
            match r {
                Ok(poles) => assert!(
                    poles
                        .iter()
                        .all(|p| [p.re, p.im, p.wn, p.zeta.unwrap_or(0.0)]
                            .iter()
                            .all(|x| x.is_finite())),
                    "{poles:?}"
                ),
                Err(e) => assert!(
                    e.kind() == crate::ErrorKind::Numerical
                        && e.to_string().starts_with("poles (eigenvalues of A): "),
                    "{e}"
                ),
            }
        }
    }
}
