//! Minimal realisation of a parameter-varying model: the states that are
//! uncontrollable or unobservable from every channel, the Delta channels
//! included, are removed.
//!
//! The LFT `F_u(M, Delta)` closes `w = Delta z` around the augmented model
//! `G_aug` (inputs `[u; w]`, outputs `[y; z]`). A state that no input of
//! `G_aug` reaches, or that no output of `G_aug` sees, stays so when the
//! constant loop `w = Delta z` is closed (the loop only mixes inputs and
//! outputs), so a minimal realisation of `G_aug` gives the same LFT for
//! every `Delta`: exact over the whole parameter box, with the Delta
//! structure unchanged.

use num_complex::Complex64;

use crate::error::Result;
use crate::lft::Lft;
use crate::linalg::balancing_scales;
use crate::linsys::StateSpace;

/// Result of [`Lft::minreal_states`].
#[derive(Debug, Clone)]
pub struct LftStateReduction {
    /// The reduced model (the same blocks and channels; the kept states mix
    /// the original ones when some are removed, and are then named `x1..`).
    pub model: Lft,
    /// Number of states removed.
    pub removed: usize,
    /// Eigenvalues (1/s) of the removed part: poles of the model at every
    /// parameter value that no channel excites or sees.
    pub removed_poles: Vec<Complex64>,
}

/// `(sys with balanced states and channels scaled to |A|, input scales,
/// output scales)`: the same controllable and observable subspaces up to
/// the diagonal change of coordinates, with one scale for all rank
/// decisions. Channel scales are powers of two.
fn equilibrated(sys: &StateSpace) -> (StateSpace, Vec<f64>, Vec<f64>) {
    let t = balancing_scales(&sys.a);
    let mut a = sys.a.clone();
    let mut b = sys.b.clone();
    let mut c = sys.c.clone();
    for (k, &tk) in t.iter().enumerate() {
        a.column_mut(k).scale_mut(tk);
        a.row_mut(k).scale_mut(1.0 / tk);
        b.row_mut(k).scale_mut(1.0 / tk);
        c.column_mut(k).scale_mut(tk);
    }
    let target = a.norm();
    let target = if target > 0.0 { target } else { 1.0 };
    let pow2 = |x: f64| 2f64.powi(x.log2().round() as i32);
    let mut s_in = vec![1.0; sys.nu()];
    for (j, s) in s_in.iter_mut().enumerate() {
        let size = b.column(j).norm();
        if size > 0.0 && size.is_finite() {
            *s = pow2(target / size);
            b.column_mut(j).scale_mut(*s);
        }
    }
    let mut s_out = vec![1.0; sys.ny()];
    for (i, s) in s_out.iter_mut().enumerate() {
        let size = c.row(i).norm();
        if size > 0.0 && size.is_finite() {
            *s = pow2(target / size);
            c.row_mut(i).scale_mut(*s);
        }
    }
    let scaled = StateSpace::from_parts(
        a,
        b,
        c,
        sys.d.clone(),
        sys.inputs.clone(),
        sys.outputs.clone(),
    )
    .states_named(sys.states.clone());
    (scaled, s_in, s_out)
}

impl Lft {
    /// Minimal realisation of the augmented model (module documentation):
    /// removes the states that are uncontrollable from `[u; w]` or
    /// unobservable from `[y; z]`, which is exact for every parameter
    /// value; the Delta blocks are kept as they are. `tol` is the relative
    /// rank tolerance of [`StateSpace::minreal`] (its default if `None`),
    /// applied after a diagonal balancing of `A` and a scaling of each
    /// channel to the norm of `A` (powers of two: exact), so that the
    /// `omega^2` of stiff modes do not set the scale of the couplings of
    /// the slow states. With nothing removed the model is returned as it is.
    ///
    /// Unlike [`minreal`](Self::minreal), the Delta occurrences are not
    /// reduced. Errors as [`StateSpace::minreal`].
    pub fn minreal_states(&self, tol: Option<f64>) -> Result<LftStateReduction> {
        let aug = self.augmented();
        if aug.nx() == 0 {
            return Ok(LftStateReduction {
                model: self.clone(),
                removed: 0,
                removed_poles: Vec::new(),
            });
        }
        let (scaled, s_in, s_out) = equilibrated(aug);
        let m = scaled.minreal(tol)?;
        if m.removed == 0 {
            return Ok(LftStateReduction {
                model: self.clone(),
                removed: 0,
                removed_poles: Vec::new(),
            });
        }
        // Undo the channel scales (the kept states are new coordinates anyway).
        let mut r = m.system;
        for (j, s) in s_in.iter().enumerate() {
            r.b.column_mut(j).scale_mut(1.0 / s);
        }
        for (i, s) in s_out.iter().enumerate() {
            r.c.row_mut(i).scale_mut(1.0 / s);
        }
        r.d = aug.d.clone();
        let mut model = self.clone();
        model.sys = r.finite_result("minimal realisation of the LFT")?;
        Ok(LftStateReduction {
            model,
            removed: m.removed,
            removed_poles: m.removed_poles,
        })
    }
}
