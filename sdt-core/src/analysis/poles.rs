//! Poles with natural frequency and damping ratio.

use num_complex::Complex64;

use crate::error::Result;
use crate::linsys::StateSpace;

/// One pole `s = re + j im` (1/s) with its natural frequency `wn = |s|`
/// (rad/s) and damping ratio `zeta = -re / wn`. A pole at the origin has
/// `wn = 0` and, by the convention of MATLAB's `damp`, `zeta = -1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pole {
    /// Real part, 1/s.
    pub re: f64,
    /// Imaginary part, rad/s.
    pub im: f64,
    /// Natural frequency, rad/s.
    pub wn: f64,
    /// Damping ratio (dimensionless).
    pub zeta: f64,
}

impl From<Complex64> for Pole {
    fn from(s: Complex64) -> Self {
        let wn = s.norm();
        let zeta = if wn == 0.0 { -1.0 } else { -s.re / wn };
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

    /// Damping table: poles sorted by natural frequency, then imaginary part.
    pub fn damp(&self) -> Result<Vec<Pole>> {
        let mut poles: Vec<Pole> = self.poles()?.into_iter().map(Pole::from).collect();
        poles.sort_by(|a, b| a.wn.total_cmp(&b.wn).then(a.im.total_cmp(&b.im)));
        Ok(poles)
    }
}
