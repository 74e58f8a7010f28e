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

/// Relative size (to the 2-norm of `A`) below which an eigenvalue is the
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
        crate::linalg::eigenvalues(&self.a).ok_or_else(|| {
            Error::numerical(
                "poles",
                format!(
                    "the eigenvalue iteration did not converge on the {}-state A matrix",
                    self.nx()
                ),
            )
        })
    }

    /// Damping table: poles sorted by natural frequency, then imaginary
    /// part. A pole of modulus at most [`ZERO_POLE_TOLERANCE`] times the
    /// 2-norm of `A` is reported as exactly 0, with no damping ratio.
    pub fn damp(&self) -> Result<Vec<Pole>> {
        let zero = ZERO_POLE_TOLERANCE * crate::linalg::norm2(&self.a);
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
        poles.sort_by(|a, b| a.wn.total_cmp(&b.wn).then(a.im.total_cmp(&b.im)));
        Ok(poles)
    }
}
