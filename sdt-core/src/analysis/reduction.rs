//! Model reduction: balanced truncation of stable models and removal of the
//! slow modes (eigenvalues near 0 left by loop-closure constraints).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::lyapunov::{fmt_complex, lyapunov, sylvester};
use crate::error::{Error, Result};
use crate::linalg::{eigenvalues, svd, symmetric_eigen};
use crate::linsys::StateSpace;

/// Stability margin required by balanced truncation: every pole must have
/// `Re(lambda) < -HURWITZ_TOL * |A|_F`.
pub const HURWITZ_TOL: f64 = 1e-10;

/// A Hankel singular value at or below `MIN_HSV_RATIO` times the largest one
/// belongs to a state that is numerically uncontrollable or unobservable:
/// it cannot be kept (its balancing scale `sigma^-1/2` would be meaningless).
pub const MIN_HSV_RATIO: f64 = 1e-12;

/// Eigenvalues within this relative distance of the circle `|s| = w_c`
/// (`| |lambda| - w_c | <= CIRCLE_MARGIN * w_c`) make the split into slow and
/// fast modes ill-determined: [`StateSpace::remove_slow_modes`] refuses them.
pub const CIRCLE_MARGIN: f64 = 1e-3;

/// Largest coupling `|U_rest^T A U_fast|_F / |A|_F` accepted from the
/// refined fast invariant subspace (it is normally at rounding level).
const COUPLING_TOL: f64 = 1e-10;

/// Largest accepted `|A|_F |(z I - A)^-1|_F` on the circle `|z| = w_c`:
/// beyond it, a perturbation of `A` of relative size `1e-14` (about 45
/// rounding units) could move an eigenvalue onto the circle, so which modes
/// are slow is not determined by the data. For a double integrator with
/// `|A|_F ~ 1e4` this requires `w_c >~ 1e-5 rad/s`.
pub const MAX_CIRCLE_CONDITION: f64 = 1e14;

/// Largest accepted Frobenius norm of the Sylvester decoupling matrix `X`
/// (the condition number of the decoupling transformation is about `|X|`).
const MAX_DECOUPLING: f64 = 1e8;

/// Result of [`StateSpace::balanced_truncation`].
#[derive(Debug, Clone)]
pub struct BalancedTruncation {
    /// The reduced model, in balanced coordinates: its controllability and
    /// observability Gramians both equal `diag(hankel_singular_values[..order])`.
    /// Channels and `D` are those of the original model.
    pub system: StateSpace,
    /// All `nx` Hankel singular values of the original model, descending
    /// (units of the gain: output unit per input unit).
    pub hankel_singular_values: Vec<f64>,
    /// `2 * sum` of the discarded Hankel singular values: an upper bound on
    /// `||G - G_r||_inf`, the peak over frequency of the largest singular
    /// value of the error (units of the gain). The largest discarded value is
    /// a lower bound.
    pub error_bound: f64,
}

/// Result of [`StateSpace::remove_slow_modes`].
#[derive(Debug, Clone)]
pub struct SlowModeRemoval {
    /// The model restricted to the fast modes (`|lambda| > w_c`), with the
    /// same channels and `D`: its transfer is that of the full model minus
    /// the additive slow part `C_s (sI - A_s)^-1 B_s`.
    pub system: StateSpace,
    /// Number of states removed.
    pub removed: usize,
    /// Eigenvalues (1/s) of the removed slow part.
    pub removed_poles: Vec<Complex64>,
}

/// Comma-separated list of the first poles of `poles`.
fn list_poles(poles: &[Complex64]) -> String {
    const SHOWN: usize = 8;
    let mut s: Vec<String> = poles.iter().take(SHOWN).map(|&z| fmt_complex(z)).collect();
    if poles.len() > SHOWN {
        s.push(format!("... ({} more)", poles.len() - SHOWN));
    }
    s.join(", ")
}

/// Errors unless every eigenvalue of `a` has `Re < -HURWITZ_TOL |A|_F`.
fn require_hurwitz(a: &DMatrix<f64>, context: &str) -> Result<()> {
    let margin = HURWITZ_TOL * a.norm();
    let bad: Vec<Complex64> = eigenvalues(a, context)?
        .into_iter()
        .filter(|z| z.re >= -margin)
        .collect();
    if bad.is_empty() {
        return Ok(());
    }
    Err(Error::numerical(
        context,
        format!(
            "the model must be stable (A Hurwitz), but {} pole(s) have Re >= -{margin:.3e} 1/s \
             (unstable or marginal): {}; remove them first (e.g. remove_slow_modes for poles near 0)",
            bad.len(),
            list_poles(&bad)
        ),
    ))
}

/// Factor `L` with `L L^T = W` for a symmetric positive semidefinite `W`,
/// from its eigendecomposition `W = V diag(w) V^T`: `L = V diag(sqrt(max(w, 0)))`.
/// Unlike Cholesky it accepts singular Gramians; negative eigenvalues are
/// rounding noise and clipped. `what` names `W` in errors.
fn psd_factor(w: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    let (values, mut l) = symmetric_eigen(w, what)?;
    for (j, &wj) in values.iter().enumerate() {
        l.column_mut(j).scale_mut(wj.max(0.0).sqrt());
    }
    Ok(l)
}

/// Square-root balancing data: `Lo^T Lc = U diag(hsv) V^T`, with
/// `lo_u = Lo U` and `lc_v = Lc V`, so that the balancing projections are
/// `T_l = S^-1/2 lo_u^T`, `T_r = lc_v S^-1/2`.
struct Balancing {
    hsv: Vec<f64>,
    lo_u: DMatrix<f64>,
    lc_v: DMatrix<f64>,
}

impl Balancing {
    /// `2 * sum(hsv[order..])`.
    fn error_bound(&self, order: usize) -> f64 {
        2.0 * self.hsv[order..].iter().sum::<f64>()
    }

    /// The balanced truncation of `sys` (the model `self` was computed from).
    fn truncate(&self, sys: &StateSpace, order: usize) -> Result<BalancedTruncation> {
        let largest = self.hsv.first().copied().unwrap_or(0.0);
        if order > 0 && self.hsv[order - 1] <= MIN_HSV_RATIO * largest {
            let kept = self
                .hsv
                .iter()
                .filter(|&&s| s > MIN_HSV_RATIO * largest)
                .count();
            return Err(Error::numerical(
                "balanced truncation",
                format!(
                    "order {order} requested but only {kept} Hankel singular value(s) exceed \
                     {MIN_HSV_RATIO:e} times the largest ({largest:.3e}); the other states are \
                     numerically uncontrollable or unobservable: ask for at most {kept} states"
                ),
            ));
        }
        // T_r = Lc V_r S_r^-1/2 (n x r), T_l = S_r^-1/2 U_r^T Lo^T (r x n), T_l T_r = I.
        let scale = DVector::from_iterator(order, self.hsv[..order].iter().map(|s| s.powf(-0.5)));
        let t_r = self.lc_v.columns(0, order) * DMatrix::from_diagonal(&scale);
        let t_l = (self.lo_u.columns(0, order) * DMatrix::from_diagonal(&scale)).transpose();
        let system = StateSpace::from_parts(
            &t_l * &sys.a * &t_r,
            &t_l * &sys.b,
            &sys.c * &t_r,
            sys.d.clone(),
            sys.inputs.clone(),
            sys.outputs.clone(),
        )
        .units_from(sys);
        Ok(BalancedTruncation {
            system,
            hankel_singular_values: self.hsv.clone(),
            error_bound: self.error_bound(order),
        })
    }
}

impl StateSpace {
    /// Gramians, their factors and the SVD of `Lo^T Lc` (stable models only).
    fn balancing(&self, context: &str) -> Result<Balancing> {
        let n = self.nx();
        if n == 0 {
            // nalgebra's decompositions refuse empty matrices.
            let empty = DMatrix::zeros(0, 0);
            return Ok(Balancing {
                hsv: Vec::new(),
                lo_u: empty.clone(),
                lc_v: empty,
            });
        }
        require_hurwitz(&self.a, context)?;
        // A Wc + Wc A^T + B B^T = 0 and A^T Wo + Wo A + C^T C = 0.
        let wc = lyapunov(&self.a, &(&self.b * self.b.transpose()))?;
        let wo = lyapunov(&self.a.transpose(), &(self.c.transpose() * &self.c))?;
        let lc = psd_factor(&wc, &format!("{context}: the controllability Gramian"))?;
        let lo = psd_factor(&wo, &format!("{context}: the observability Gramian"))?;
        // The Hankel singular values are those of Lo^T Lc (sqrt of eig(Wc Wo)).
        let d = svd(
            &(lo.transpose() * &lc),
            &format!("{context}: the SVD of the Gramian factors"),
        )?;
        Ok(Balancing {
            hsv: d.singular_values,
            lo_u: lo * d.u,
            lc_v: lc * d.v,
        })
    }

    /// Balanced truncation to `order` states (square-root method).
    ///
    /// The Gramians `Wc`, `Wo` come from [`lyapunov`]; their factors
    /// `Wc = Lc Lc^T`, `Wo = Lo Lo^T` from symmetric eigendecompositions
    /// (clipped at 0, so semidefinite Gramians are accepted); the SVD
    /// `Lo^T Lc = U S V^T` gives the Hankel singular values `S` and the
    /// projections `T_r = Lc V_r S_r^-1/2`, `T_l = S_r^-1/2 U_r^T Lo^T`, and
    /// the reduced model is `(T_l A T_r, T_l B, C T_r, D)`.
    ///
    /// Errors: `order > nx`; a pole with `Re >= -`[`HURWITZ_TOL`]` |A|_F`
    /// (the error lists them); a kept Hankel singular value at or below
    /// [`MIN_HSV_RATIO`] times the largest (non-minimal model: use
    /// [`minreal`](StateSpace::minreal) or a lower order). `order == nx`
    /// gives a balanced realisation of a minimal model; `order == 0` the
    /// static gain `D`.
    pub fn balanced_truncation(&self, order: usize) -> Result<BalancedTruncation> {
        const CTX: &str = "balanced truncation";
        if order > self.nx() {
            return Err(Error::dimension(
                CTX,
                format!(
                    "order {order} requested for a model with {} states",
                    self.nx()
                ),
            ));
        }
        self.balancing(CTX)?.truncate(self, order)
    }

    /// Balanced truncation to the smallest order whose error bound
    /// `2 * sum(discarded Hankel singular values)` is strictly below `bound`
    /// (units of the gain, output unit per input unit; finite, > 0).
    pub fn balanced_truncation_tol(&self, bound: f64) -> Result<BalancedTruncation> {
        const CTX: &str = "balanced truncation";
        if !(bound > 0.0 && bound.is_finite()) {
            return Err(Error::numerical(
                CTX,
                format!("the error bound must be finite and > 0, got {bound}"),
            ));
        }
        let balancing = self.balancing(CTX)?;
        let order = (0..=self.nx())
            .find(|&r| balancing.error_bound(r) < bound)
            .unwrap_or(self.nx());
        balancing.truncate(self, order)
    }
}

/// Separation of the spectrum by the circle `|s| = r`: the largest of
/// `|lambda| / r` (inside) and `r / |lambda|` (outside), in `[0, 1)`.
fn circle_ratio(poles: &[Complex64], r: f64) -> f64 {
    poles
        .iter()
        .map(|z| {
            let m = z.norm();
            if m < r {
                m / r
            } else {
                r / m
            }
        })
        .fold(0.0, f64::max)
}

/// Number of squarings `k` of the disk-function iteration: the quadrature
/// error of the `N = 2^k` point rule behaves like `ratio^N`, made `<= 1e-20`
/// (margin for the polynomial factors of defective eigenvalues), plus two
/// more squarings.
fn doubling_steps(ratio: f64) -> usize {
    const TARGET_LN: f64 = -46.0; // ln(1e-20)
    let n_points = if ratio > 0.0 {
        TARGET_LN / ratio.ln()
    } else {
        1.0
    };
    (n_points.max(1.0).log2().ceil() as usize + 2).clamp(3, 60)
}

/// Orthonormal bases `(U_fast, U_rest)` of the invariant subspace of `A` for
/// its `n_fast` eigenvalues outside the circle `|s| = r`, and of its
/// orthogonal complement.
///
/// Spectral projector by the trapezoidal rule on the circle with `N`
/// midpoint nodes, which is exactly `P_in = (I + (A/r)^N)^-1` (the disk
/// function). It is evaluated without inverses or powers by the
/// inverse-free iteration of Bai, Demmel and Gu (1997): from `A_0 = A`,
/// `B_0 = r I`, the QR factorisation `[B_k; -A_k] = Q [R; 0]` gives
/// `W21 B_k = W22 A_k` for the last block row `[W21 W22]` of `Q^T`, and
/// `A_{k+1} = W21 A_k`, `B_{k+1} = W22 B_k` satisfy
/// `B_{k+1}^-1 A_{k+1} = (B_k^-1 A_k)^2`, so `N = 2^k`. All iterates stay
/// bounded; `B_k^-1 A_k = (A/r)^N` vanishes on the slow subspace and blows up
/// on the fast one, whence `null(B_k) -> ` fast invariant subspace, read off
/// the SVD of `B_k` (no eigenvectors, so defective eigenvalues are fine).
fn fast_subspace(
    a: &DMatrix<f64>,
    r: f64,
    n_fast: usize,
    ratio: f64,
    context: &str,
) -> Result<Split> {
    let n = a.nrows();
    let mut ak = a.clone();
    let mut bk = DMatrix::<f64>::identity(n, n) * r;
    let mut stacked = DMatrix::<f64>::zeros(2 * n, n);
    for _ in 0..doubling_steps(ratio) {
        stacked.rows_mut(0, n).copy_from(&bk);
        stacked.rows_mut(n, n).copy_from(&(-&ak));
        let qr = stacked.clone().qr();
        let mut qt = DMatrix::<f64>::identity(2 * n, 2 * n);
        qr.q_tr_mul(&mut qt);
        ak = qt.view((n, 0), (n, n)) * &ak;
        bk = qt.view((n, n), (n, n)) * &bk;
    }
    let d = svd(
        &bk,
        &format!("{context}: the SVD of the spectral splitting"),
    )?;
    let (s, v) = (&d.singular_values, d.v);
    let n_rest = n - n_fast;
    // The n_fast smallest singular values must be negligible next to the others.
    let (null_top, rest_bottom) = (s[n_rest], s[n_rest - 1]);
    if null_top.is_nan() || null_top > 1e-6 * rest_bottom {
        return Err(Error::numerical(
            context,
            format!(
                "the spectral split at |s| = {r:e} rad/s did not converge (singular value gap \
                 {null_top:.3e} vs {rest_bottom:.3e}): eigenvalues too close to the circle?"
            ),
        ));
    }
    Ok(Split {
        u_fast: v.columns(n_rest, n_fast).clone_owned(),
        u_rest: v.columns(0, n_rest).clone_owned(),
    })
}

/// Orthogonal `U = [U_fast U_rest]` whose first columns span (approximately)
/// the fast invariant subspace of a matrix `A`.
struct Split {
    u_fast: DMatrix<f64>,
    u_rest: DMatrix<f64>,
}

impl Split {
    /// Blocks `[A11, A12, A21, A22]` of `U^T A U`.
    fn blocks(&self, a: &DMatrix<f64>) -> [DMatrix<f64>; 4] {
        let (f, r) = (&self.u_fast, &self.u_rest);
        [
            f.transpose() * a * f,
            f.transpose() * a * r,
            r.transpose() * a * f,
            r.transpose() * a * r,
        ]
    }

    /// `|A21|_F / |A|_F`: 0 for an exactly invariant fast subspace.
    fn coupling(&self, a: &DMatrix<f64>) -> f64 {
        (self.u_rest.transpose() * a * &self.u_fast).norm() / a.norm()
    }

    /// Newton refinement of the invariant subspace, while it improves (at
    /// most 3 steps). In the basis `U`, the fast subspace is `range [I; Y]`
    /// with `A21 + A22 Y - Y A11 - Y A12 Y = 0`; from `Y = 0` one Newton
    /// step solves the Sylvester equation `A22 Y - Y A11 = -A21`, and the
    /// coupling goes from `|A21|` to `O(|A21|^2 / sep)`. This repairs the
    /// accuracy the disk function loses when the resolvent is large on the
    /// circle (defective slow eigenvalues, e.g. a Jordan block at 0, make it
    /// grow like `w_c^-k`), although the split itself is well conditioned.
    fn refined(self, a: &DMatrix<f64>) -> Result<Split> {
        let mut best = self;
        let mut coupling = best.coupling(a);
        for _ in 0..3 {
            if coupling <= 4.0 * f64::EPSILON {
                break;
            }
            let [a11, _, a21, a22] = best.blocks(a);
            let y = sylvester(&a22, &(-&a11), &(-&a21))?;
            let candidate = Split::orthonormal(&(&best.u_fast + &best.u_rest * y));
            let c = candidate.coupling(a);
            if c.is_nan() || c >= coupling {
                break;
            }
            (best, coupling) = (candidate, c);
        }
        Ok(best)
    }

    /// The split whose fast basis spans `range(basis)` (full column rank),
    /// from the complete QR factorisation of `basis`.
    fn orthonormal(basis: &DMatrix<f64>) -> Split {
        let (n, k) = basis.shape();
        let mut qt = DMatrix::<f64>::identity(n, n);
        basis.clone().qr().q_tr_mul(&mut qt);
        let q = qt.transpose();
        Split {
            u_fast: q.columns(0, k).clone_owned(),
            u_rest: q.columns(k, n - k).clone_owned(),
        }
    }
}

/// Conditioning of the split at the circle `|s| = r`: the largest of
/// `|A|_F |(z I - A)^-1|_F` over the nodes `z = r exp(j pi (2k+1)/8)`,
/// `k = 0..3` (the lower half follows by conjugation). It is the inverse of
/// the relative distance from `A` to a matrix with an eigenvalue at `z`.
fn circle_conditioning(a: &DMatrix<f64>, r: f64) -> f64 {
    let n = a.nrows();
    let a_norm = a.norm();
    (0..4)
        .map(|k| {
            let z = Complex64::from_polar(r, std::f64::consts::PI * (2 * k + 1) as f64 / 8.0);
            let m = DMatrix::from_fn(n, n, |i, j| {
                let diag = if i == j { z } else { Complex64::new(0.0, 0.0) };
                diag - a[(i, j)]
            });
            match m.lu().try_inverse() {
                Some(inv) if inv.iter().all(|x| x.is_finite()) => a_norm * inv.norm(),
                _ => f64::INFINITY,
            }
        })
        .fold(0.0, f64::max)
}

impl StateSpace {
    /// Removes (truncates) the slow modes, those with `|lambda| < w_c`
    /// (`w_c` in rad/s, finite and > 0), e.g. the zero eigenvalues that
    /// loop-closure constraints leave, defective (Jordan blocks) or not.
    ///
    /// In coordinates adapted to the fast and slow invariant subspaces,
    /// `A = diag(A_f, A_s)` and the transfer is the sum of a fast and a slow
    /// part; the fast part (with `D`) is kept. No eigenvectors are used:
    ///
    /// 1. an orthonormal basis `U_f` of the fast invariant subspace comes
    ///    from the spectral projector of the circle `|s| = w_c` (contour
    ///    integral, trapezoidal rule with `2^k` nodes, `k` from the
    ///    eigenvalue separation ratio, evaluated by an inverse-free doubling
    ///    iteration), completed by `U_r` to an orthogonal `U`;
    /// 2. a few Newton steps (Sylvester equations) make `U_f` invariant to
    ///    rounding level: `U^T A U = [[A11, A12], [A21 ~ 0, A22]]`;
    /// 3. the Sylvester equation `A11 X - X A22 = -A12` decouples the two
    ///    parts, and the result is `(A11, U_f^T B - X U_r^T B, C U_f, D)`.
    ///
    /// Errors: `w_c` not finite or `<= 0`; an eigenvalue within
    /// [`CIRCLE_MARGIN`] (relative) of the circle (the list is given);
    /// `|A|_F |(zI - A)^-1|_F >` [`MAX_CIRCLE_CONDITION`] on the circle (the
    /// circle is not numerically separated from the spectrum, e.g. `w_c`
    /// below the radius `~(eps |A|)^(1/k)` at which a Jordan block of order
    /// `k` at 0 is computed); the split failing its checks (coupling left,
    /// eigenvalues on the wrong side, decoupling too ill-conditioned).
    /// With no slow mode the model is returned unchanged; with only slow
    /// modes the result is the static gain `D`.
    pub fn remove_slow_modes(&self, w_c: f64) -> Result<SlowModeRemoval> {
        const CTX: &str = "removal of slow modes";
        if !(w_c > 0.0 && w_c.is_finite()) {
            return Err(Error::numerical(
                CTX,
                format!("the cut-off frequency w_c must be finite and > 0 rad/s, got {w_c}"),
            ));
        }
        let n = self.nx();
        if n == 0 {
            return Ok(SlowModeRemoval {
                system: self.clone(),
                removed: 0,
                removed_poles: Vec::new(),
            });
        }
        let poles = eigenvalues(&self.a, CTX)?;
        let near: Vec<Complex64> = poles
            .iter()
            .copied()
            .filter(|z| (z.norm() - w_c).abs() <= CIRCLE_MARGIN * w_c)
            .collect();
        if !near.is_empty() {
            return Err(Error::numerical(
                CTX,
                format!(
                    "{} pole(s) lie within {CIRCLE_MARGIN:e} (relative) of the circle |s| = w_c = \
                     {w_c:e} rad/s, so slow and fast modes are not separated: {}; choose another w_c",
                    near.len(),
                    list_poles(&near)
                ),
            ));
        }
        let kappa = circle_conditioning(&self.a, w_c);
        if kappa.is_nan() || kappa > MAX_CIRCLE_CONDITION {
            return Err(Error::numerical(
                CTX,
                format!(
                    "the circle |s| = w_c = {w_c:e} rad/s is numerically not separated from the \
                     spectrum: |A| |(zI - A)^-1| reaches {kappa:.3e} on it, so a relative \
                     perturbation of A of {:.1e} puts an eigenvalue on the circle (typically a \
                     defective eigenvalue at 0, a Jordan block of order k, computed as a cluster \
                     of radius about (eps |A|)^(1/k)); choose a larger w_c",
                    1.0 / kappa
                ),
            ));
        }
        let (slow, fast): (Vec<Complex64>, Vec<Complex64>) =
            poles.iter().partition(|z| z.norm() < w_c);
        if slow.is_empty() {
            return Ok(SlowModeRemoval {
                system: self.clone(),
                removed: 0,
                removed_poles: Vec::new(),
            });
        }
        if fast.is_empty() {
            return Ok(SlowModeRemoval {
                system: self.keep_states(&[]),
                removed: n,
                removed_poles: slow,
            });
        }
        let ratio = circle_ratio(&poles, w_c);
        let split = fast_subspace(&self.a, w_c, fast.len(), ratio, CTX)?.refined(&self.a)?;
        self.decoupled_fast_part(&split, w_c, CTX)
    }

    /// The fast part after Sylvester decoupling of the split `split`.
    fn decoupled_fast_part(
        &self,
        split: &Split,
        w_c: f64,
        context: &str,
    ) -> Result<SlowModeRemoval> {
        let coupling = split.coupling(&self.a);
        if coupling.is_nan() || coupling > COUPLING_TOL {
            return Err(Error::numerical(
                context,
                format!(
                    "the computed fast subspace is not invariant (relative coupling {coupling:.3e})"
                ),
            ));
        }
        let [a11, a12, _, a22] = split.blocks(&self.a);
        let fast_poles = eigenvalues(&a11, context)?;
        let slow_poles = eigenvalues(&a22, context)?;
        if fast_poles.iter().any(|z| z.norm() < w_c) || slow_poles.iter().any(|z| z.norm() > w_c) {
            return Err(Error::numerical(
                context,
                format!(
                    "the split at |s| = {w_c:e} rad/s put eigenvalues on the wrong side \
                     (kept: {}; removed: {})",
                    list_poles(&fast_poles),
                    list_poles(&slow_poles)
                ),
            ));
        }
        let (fast, _) = self.decoupled_parts(split, a11, a12, a22, context)?;
        Ok(SlowModeRemoval {
            removed: split.u_rest.ncols(),
            system: fast,
            removed_poles: slow_poles,
        })
    }

    /// The two parts `(G_1, G_2)` of the additive decomposition
    /// `G = G_1 + G_2` along the split `split` (whose first subspace is
    /// invariant: `U^T A U = [[A11, A12], [~0, A22]]`). `G_1` has `D`, `G_2`
    /// has `D = 0`.
    ///
    /// `[[I, -X], [0, I]] U^T A U [[I, X], [0, I]] = diag(A11, A22)` when
    /// `A11 X - X A22 + A12 = 0` (unique: the spectra are disjoint), so
    /// `G_1 = (A11, U_1^T B - X U_2^T B, C U_1, D)` and
    /// `G_2 = (A22, U_2^T B, C U_1 X + C U_2, 0)`.
    fn decoupled_parts(
        &self,
        split: &Split,
        a11: DMatrix<f64>,
        a12: DMatrix<f64>,
        a22: DMatrix<f64>,
        context: &str,
    ) -> Result<(StateSpace, StateSpace)> {
        let x = sylvester(&a11, &(-&a22), &(-&a12))?;
        let x_norm = x.norm();
        if x_norm.is_nan() || x_norm > MAX_DECOUPLING {
            return Err(Error::numerical(
                context,
                format!(
                    "the two parts are too strongly coupled to separate (decoupling matrix of \
                     norm {x_norm:.3e}): their eigenvalues are too close"
                ),
            ));
        }
        let (u_1, u_2) = (&split.u_fast, &split.u_rest);
        let b_2 = u_2.transpose() * &self.b;
        let b_1 = u_1.transpose() * &self.b - &x * &b_2;
        let c_1 = &self.c * u_1;
        let c_2 = &c_1 * &x + &self.c * u_2;
        let first = StateSpace::from_parts(
            a11,
            b_1,
            c_1,
            self.d.clone(),
            self.inputs.clone(),
            self.outputs.clone(),
        )
        .units_from(self);
        let second = StateSpace::from_parts(
            a22,
            b_2,
            c_2,
            DMatrix::zeros(self.ny(), self.nu()),
            self.inputs.clone(),
            self.outputs.clone(),
        )
        .units_from(self);
        Ok((first, second))
    }
}

/// Poles with `Re >= -KEEP_TOL |A_b|_F` are kept by
/// [`StateSpace::balanced_truncation_keeping_unstable`] (integrators, rigid
/// body modes, unstable poles), `A_b` the state matrix balanced by a
/// diagonal scaling ([`crate::linalg::balancing_scales`]; for a structural
/// model `|A_b|_F` is of the order of the largest frequencies, not of their
/// squares). This is above the radius `(eps |A_b|)^(1/2)` at which a double
/// integrator (a 2x2 Jordan block at 0) is computed (20 times above for
/// `|A_b|_F = 1e5`) and below the real part `-zeta omega` of a structural
/// mode of damping `1e-4` at 10 rad/s for `|A_b|_F` up to `1e6`.
pub const KEEP_TOL: f64 = 1e-9;

/// Result of [`StateSpace::balanced_truncation_keeping_unstable`].
#[derive(Debug, Clone)]
pub struct UnstableKeptTruncation {
    /// The reduced model: the balanced truncation of the stable part (its
    /// states first, balanced coordinates) plus the kept part (its states
    /// last); channels and `D` of the original model.
    pub system: StateSpace,
    /// The Hankel singular values of the stable part, descending (units of
    /// the gain).
    pub hankel_singular_values: Vec<f64>,
    /// `2 * sum` of the discarded Hankel singular values of the stable
    /// part: an upper bound on `||G - G_r||_inf` (the kept part is exact).
    pub error_bound: f64,
    /// Eigenvalues (1/s) of the kept part: the poles with
    /// `Re >= -`[`KEEP_TOL`]` |A_b|_F` (`A_b` the balanced `A`).
    pub kept_poles: Vec<Complex64>,
}

/// The matrix sign function of `m` (no eigenvalue on or near the imaginary
/// axis) by the Newton iteration `X <- (c X + (c X)^-1) / 2` with the
/// determinant scaling `c = |det X|^(-1/n)` while far from convergence
/// (Byers 1987): quadratic convergence, in about `log2(|m| / dist)` steps
/// for eigenvalues at distance `dist` from the axis.
fn matrix_sign(m: &DMatrix<f64>, context: &str) -> Result<DMatrix<f64>> {
    const MAX_STEPS: usize = 100;
    let n = m.nrows();
    let mut x = m.clone();
    let mut last_change = f64::INFINITY;
    for _ in 0..MAX_STEPS {
        let lu = x.clone().lu();
        let log_det: f64 = lu.u().diagonal().iter().map(|u| u.abs().ln()).sum();
        let inv = lu.try_inverse().filter(|i| i.iter().all(|v| v.is_finite()));
        let Some(inv) = inv else {
            return Err(Error::numerical(
                context,
                "the sign-function iteration met a singular matrix (an eigenvalue on the \
                 separating line)",
            ));
        };
        let c = if last_change > 1e-2 && log_det.is_finite() {
            (-log_det / n as f64).exp()
        } else {
            1.0
        };
        let next = (&x * c + inv / c) * 0.5;
        let change = (&next - &x).norm() / next.norm();
        x = next;
        if change <= 1e-13 || (change >= last_change && last_change < 1e-8) {
            return Ok(x);
        }
        last_change = change;
    }
    Err(Error::NoConvergence {
        context: context.into(),
        algorithm: "sign-function iteration".into(),
        detail: format!("in {MAX_STEPS} steps"),
    })
}

impl StateSpace {
    /// Balanced truncation that keeps the integrators and the unstable
    /// poles: `order` is the number of states of the result (at least the
    /// number of kept poles, at most `nx`).
    ///
    /// The model is split additively, `G = G_s + G_k`, into a stable part
    /// (poles with `Re < -`[`KEEP_TOL`]` |A_b|_F`, `A_b` the balanced `A`)
    /// and a kept part (the others): the invariant subspaces come from the spectral projector
    /// `(I - sign(A - alpha I)) / 2` (`alpha` midway between the two sets
    /// of real parts; Newton iteration for the sign), refined by Newton
    /// steps on the Sylvester equation of invariance, and the parts are
    /// decoupled by a Sylvester solve ([`sylvester`]). The stable part is
    /// reduced by [`balanced_truncation`](Self::balanced_truncation) to
    /// `order - (kept states)`, and the result is that plus the exact kept
    /// part, so the error bound is that of the stable part.
    ///
    /// Errors: `order > nx` or below the number of kept poles (listed);
    /// the split failing its checks (coupling left, eigenvalues on the
    /// wrong side, decoupling too ill-conditioned); the errors of
    /// [`balanced_truncation`](Self::balanced_truncation) on the stable part.
    pub fn balanced_truncation_keeping_unstable(
        &self,
        order: usize,
    ) -> Result<UnstableKeptTruncation> {
        const CTX: &str = "balanced truncation keeping the unstable part";
        let n = self.nx();
        if order > n {
            return Err(Error::dimension(
                CTX,
                format!("order {order} requested for a model with {n} states"),
            ));
        }
        // A diagonal similarity by powers of two (exact) that balances A:
        // the margins below are relative to |A_b|, which the omega^2 of stiff
        // modes no longer inflate. The result is in new coordinates anyway.
        let t = crate::linalg::balancing_scales(&self.a);
        let t_inv = DVector::from_iterator(n, t.iter().map(|x| 1.0 / x));
        let balanced = self.transformed(
            &DMatrix::from_diagonal(&DVector::from_vec(t)),
            &DMatrix::from_diagonal(&t_inv),
        );
        let (stable_part, kept_part) = balanced.stable_and_kept_parts(CTX)?;
        let kept_poles = eigenvalues(&kept_part.a, CTX)?;
        let n_kept = kept_part.nx();
        if order < n_kept {
            return Err(Error::numerical(
                CTX,
                format!(
                    "order {order} requested, but {n_kept} pole(s) are integrators or unstable \
                     (Re >= -{:.3e} 1/s) and are all kept: {}; ask for at least {n_kept} states",
                    KEEP_TOL * balanced.a.norm(),
                    list_poles(&kept_poles)
                ),
            ));
        }
        let bt = stable_part.balanced_truncation(order - n_kept)?;
        let system = if n_kept == 0 {
            bt.system
        } else {
            bt.system
                .parallel(&kept_part)?
                .states_named(crate::linsys::state_space::default_state_names(order))
        };
        Ok(UnstableKeptTruncation {
            system: system.finite_result(CTX)?,
            hankel_singular_values: bt.hankel_singular_values,
            error_bound: bt.error_bound,
            kept_poles,
        })
    }

    /// The additive decomposition `G = G_s + G_k` into the stable part
    /// (with `D`) and the kept part (`D = 0`; poles with
    /// `Re >= -KEEP_TOL |A|_F` for this model's `A`). Either may have no state.
    fn stable_and_kept_parts(&self, context: &str) -> Result<(StateSpace, StateSpace)> {
        let n = self.nx();
        let margin = KEEP_TOL * self.a.norm();
        let poles = if n == 0 {
            Vec::new()
        } else {
            eigenvalues(&self.a, context)?
        };
        let (kept, stable): (Vec<Complex64>, Vec<Complex64>) =
            poles.iter().partition(|z| z.re >= -margin);
        let empty_part = |sys: &StateSpace| {
            StateSpace::from_parts(
                DMatrix::zeros(0, 0),
                DMatrix::zeros(0, sys.nu()),
                DMatrix::zeros(sys.ny(), 0),
                DMatrix::zeros(sys.ny(), sys.nu()),
                sys.inputs.clone(),
                sys.outputs.clone(),
            )
            .units_from(sys)
        };
        if kept.is_empty() {
            return Ok((self.clone(), empty_part(self)));
        }
        if stable.is_empty() {
            let mut kept_part = self.clone();
            kept_part.d.fill(0.0);
            let mut static_part = empty_part(self);
            static_part.d = self.d.clone();
            return Ok((static_part, kept_part));
        }
        // The separating line Re s = alpha, midway between the two sets.
        let right_stable = stable
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        let left_kept = kept.iter().map(|z| z.re).fold(f64::INFINITY, f64::min);
        let alpha = 0.5 * (right_stable + left_kept.min(0.0));
        let shifted = &self.a - DMatrix::<f64>::identity(n, n) * alpha;
        let sign = matrix_sign(&shifted, context)?;
        // Projector on the stable invariant subspace (eigenvalues left of alpha).
        let projector = (DMatrix::<f64>::identity(n, n) - sign) * 0.5;
        let d = svd(
            &projector,
            &format!("{context}: the SVD of the spectral projector"),
        )?;
        let n_s = stable.len();
        let (s_last, s_next) = (d.singular_values[n_s - 1], d.singular_values[n_s]);
        if s_next.is_nan() || s_next > 1e-6 * s_last {
            return Err(Error::numerical(
                context,
                format!(
                    "the spectral projector of the stable part has no rank gap at {n_s} (singular \
                     values {s_last:.3e}, {s_next:.3e}): stable and kept poles too close"
                ),
            ));
        }
        let split = Split {
            u_fast: d.u.columns(0, n_s).clone_owned(),
            u_rest: d.u.columns(n_s, n - n_s).clone_owned(),
        }
        .refined(&self.a)?;
        let coupling = split.coupling(&self.a);
        if coupling.is_nan() || coupling > COUPLING_TOL {
            return Err(Error::numerical(
                context,
                format!(
                    "the computed stable subspace is not invariant (relative coupling {coupling:.3e})"
                ),
            ));
        }
        let [a11, a12, _, a22] = split.blocks(&self.a);
        let stable_poles = eigenvalues(&a11, context)?;
        let kept_poles = eigenvalues(&a22, context)?;
        if stable_poles.iter().any(|z| z.re >= -margin) || kept_poles.iter().any(|z| z.re < -margin)
        {
            return Err(Error::numerical(
                context,
                format!(
                    "the split at Re s = {alpha:e} 1/s put eigenvalues on the wrong side (stable: \
                     {}; kept: {})",
                    list_poles(&stable_poles),
                    list_poles(&kept_poles)
                ),
            ));
        }
        self.decoupled_parts(&split, a11, a12, a22, context)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::test_util::{random_stable, random_transform, rng, uniform};
    use crate::linalg::block_diag;
    use crate::linsys::logspace;

    fn random_model(seed: u64, n: usize, nu: usize, ny: usize, abscissa: f64) -> StateSpace {
        let mut r = rng(seed);
        let a = random_stable(&mut r, n, abscissa);
        let (b, c, d) = (
            uniform(&mut r, n, nu),
            uniform(&mut r, ny, n),
            uniform(&mut r, ny, nu),
        );
        StateSpace::new(a, b, c, d).unwrap()
    }

    /// Largest over `w` of the largest singular value of `G1(jw) - G2(jw)`.
    fn peak_error(g1: &StateSpace, g2: &StateSpace, w: &[f64]) -> f64 {
        let (r1, r2) = (g1.freqresp(w).unwrap(), g2.freqresp(w).unwrap());
        r1.response
            .iter()
            .zip(&r2.response)
            .map(|(x, y)| crate::linalg::complex_singular_values(&(x - y), "test").unwrap()[0])
            .fold(0.0, f64::max)
    }

    fn dense_grid() -> Vec<f64> {
        let mut w = vec![0.0];
        w.extend(logspace(1e-3, 1e3, 2000).unwrap());
        w
    }

    #[test]
    fn truncation_error_between_hankel_bounds() {
        let g = random_model(21, 20, 3, 2, -0.1);
        let w = dense_grid();
        for order in [4, 8] {
            let bt = g.balanced_truncation(order).unwrap();
            assert_eq!(bt.system.nx(), order);
            assert_eq!(bt.hankel_singular_values.len(), 20);
            let err = peak_error(&g, &bt.system, &w);
            let lower = bt.hankel_singular_values[order];
            assert!(
                err <= bt.error_bound,
                "order {order}: {err:e} > {:e}",
                bt.error_bound
            );
            assert!(
                err > lower,
                "order {order}: {err:e} <= sigma_(r+1) = {lower:e}"
            );
        }
    }

    #[test]
    fn reduced_model_is_balanced() {
        // Both Gramians of the truncation equal diag(sigma_1..sigma_r).
        let g = random_model(22, 20, 3, 2, -0.1);
        let bt = g.balanced_truncation(8).unwrap();
        let s = &bt.system;
        let wc = lyapunov(&s.a, &(&s.b * s.b.transpose())).unwrap();
        let wo = lyapunov(&s.a.transpose(), &(s.c.transpose() * &s.c)).unwrap();
        let sigma =
            DMatrix::from_diagonal(&DVector::from_column_slice(&bt.hankel_singular_values[..8]));
        let scale = bt.hankel_singular_values[0];
        let (ec, eo) = ((&wc - &sigma).norm() / scale, (&wo - &sigma).norm() / scale);
        assert!(ec < 1e-10 && eo < 1e-10, "{ec:e} {eo:e}");
    }

    #[test]
    fn full_order_is_a_balanced_realisation() {
        let g = random_model(23, 10, 2, 2, -0.2);
        let bt = g.balanced_truncation(10).unwrap();
        assert_eq!(bt.error_bound, 0.0);
        let w = [0.0, 0.01, 0.3, 1.0, 10.0, 1e3];
        let peak = peak_error(&g, &bt.system, &w);
        let size = g
            .freqresp(&w)
            .unwrap()
            .response
            .iter()
            .map(|x| x.norm())
            .fold(0.0, f64::max);
        assert!(peak <= 1e-10 * size, "{:e}", peak / size);
    }

    #[test]
    fn hankel_singular_values_are_invariant_under_state_transformation() {
        // The HSVs span 4.6 .. 4.2e-8 here. Being input-output invariants
        // they are determined to about eps * sigma_1 in absolute terms, so
        // the check is 1e-9 relative for sigma_i >= 1e-5 sigma_1 and
        // 1e-12 sigma_1 absolute for all.
        let g = random_model(24, 20, 3, 2, -0.1);
        let mut r = rng(25);
        let (t, t_inv) = random_transform(&mut r, 20);
        let h = g.transformed(&t, &t_inv);
        let s1 = g.balanced_truncation(20).unwrap().hankel_singular_values;
        let s2 = h.balanced_truncation(20).unwrap().hankel_singular_values;
        let largest = s1[0];
        for (i, (a, b)) in s1.iter().zip(&s2).enumerate() {
            let diff = (a - b).abs();
            assert!(diff <= 1e-12 * largest, "sigma_{i} = {a:e}: {diff:e}");
            if *a >= 1e-5 * largest {
                assert!(
                    diff <= 1e-9 * a,
                    "sigma_{i} = {a:e}: relative {:e}",
                    diff / a
                );
            }
        }
    }

    #[test]
    fn first_order_hankel_singular_value() {
        // b c / (s + a): Wc = b^2 / 2a, Wo = c^2 / 2a, sigma = |b c| / 2a.
        let (a, b, c) = (3.0, 2.0, -5.0);
        let m = |x: f64| DMatrix::from_element(1, 1, x);
        let g = StateSpace::new(m(-a), m(b), m(c), m(0.5)).unwrap();
        let bt = g.balanced_truncation(1).unwrap();
        let expected = (b * c).abs() / (2.0 * a);
        assert!((bt.hankel_singular_values[0] - expected).abs() <= 1e-15 * expected);
        let bt0 = g.balanced_truncation(0).unwrap();
        assert_eq!(bt0.system.nx(), 0);
        assert_eq!(bt0.system.d()[(0, 0)], 0.5);
        assert!((bt0.error_bound - 2.0 * expected).abs() <= 1e-15);
    }

    #[test]
    fn static_gain_truncates_to_itself() {
        let gain = StateSpace::gain(DMatrix::from_element(2, 1, 3.0)).unwrap();
        let bt = gain.balanced_truncation(0).unwrap();
        assert_eq!(bt.system, gain);
        assert!(bt.hankel_singular_values.is_empty() && bt.error_bound == 0.0);
        assert!(gain.balanced_truncation(1).is_err());
        assert_eq!(gain.balanced_truncation_tol(1e-3).unwrap().system, gain);
    }

    #[test]
    fn tolerance_picks_the_smallest_order() {
        let g = random_model(26, 20, 3, 2, -0.1);
        let all = g.balanced_truncation(20).unwrap().hankel_singular_values;
        let bound = 0.05 * all[0];
        let bt = g.balanced_truncation_tol(bound).unwrap();
        let r = bt.system.nx();
        assert!(r > 0 && bt.error_bound < bound);
        assert!(
            2.0 * all[r - 1..].iter().sum::<f64>() >= bound,
            "order {r} is not the smallest"
        );
        assert!(g.balanced_truncation_tol(0.0).is_err());
        assert!(g.balanced_truncation_tol(f64::NAN).is_err());
    }

    #[test]
    fn truncation_errors() {
        let g = random_model(27, 6, 1, 1, -0.5);
        assert!(g.balanced_truncation(7).is_err());
        // Unstable pole at +0.5 and a marginal one at 0: both are listed.
        let mut a = g.a.clone();
        a[(0, 0)] = 0.5;
        let unstable = StateSpace::new(
            block_diag(&DMatrix::from_element(1, 1, 0.5), &DMatrix::zeros(1, 1)),
            DMatrix::from_element(2, 1, 1.0),
            DMatrix::from_element(1, 2, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let msg = unstable.balanced_truncation(1).unwrap_err().to_string();
        assert!(
            msg.contains("2 pole(s)") && msg.contains("5.000e-1"),
            "{msg}"
        );
        // Non-minimal: a state that B does not reach cannot be kept.
        let nonminimal = StateSpace::new(
            DMatrix::from_diagonal(&DVector::from_vec(vec![-1.0, -2.0])),
            DMatrix::from_column_slice(2, 1, &[1.0, 0.0]),
            DMatrix::from_element(1, 2, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let msg = nonminimal.balanced_truncation(2).unwrap_err().to_string();
        assert!(msg.contains("at most 1 states"), "{msg}");
        assert_eq!(nonminimal.balanced_truncation(1).unwrap().system.nx(), 1);
    }

    /// Fast part: modes at 1.3 and 4 rad/s and real poles at -2 and -7 1/s.
    fn fast_part(seed: u64) -> StateSpace {
        let mode =
            |w: f64, z: f64| DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
        let real = |p: f64| DMatrix::from_element(1, 1, p);
        let a = block_diag(
            &block_diag(&mode(1.3, 0.02), &mode(4.0, 0.05)),
            &block_diag(&real(-2.0), &real(-7.0)),
        );
        let mut r = rng(seed);
        StateSpace::new(
            a,
            uniform(&mut r, 6, 2),
            uniform(&mut r, 3, 6),
            uniform(&mut r, 3, 2),
        )
        .unwrap()
    }

    /// `diag(slow, fast)` with random B and C rows for the slow part, hidden
    /// by a random state transformation.
    fn hide_slow_part(fast: &StateSpace, slow_a: &DMatrix<f64>, seed: u64) -> StateSpace {
        let mut r = rng(seed);
        let ns = slow_a.nrows();
        let n = ns + fast.nx();
        let mut b = uniform(&mut r, n, fast.nu());
        b.rows_mut(ns, fast.nx()).copy_from(&fast.b);
        let mut c = uniform(&mut r, fast.ny(), n);
        c.columns_mut(ns, fast.nx()).copy_from(&fast.c);
        let full = StateSpace::new(block_diag(slow_a, &fast.a), b, c, fast.d.clone()).unwrap();
        let (t, t_inv) = random_transform(&mut r, n);
        full.transformed(&t, &t_inv)
    }

    fn sorted(mut p: Vec<Complex64>) -> Vec<Complex64> {
        p.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        p
    }

    /// Worst pole distance and worst normwise relative frequency-response
    /// difference between `reduced` and `fast` at a few frequencies.
    fn compare_with_fast(reduced: &StateSpace, fast: &StateSpace) -> (f64, f64) {
        let (p1, p2) = (
            sorted(reduced.poles().unwrap()),
            sorted(fast.poles().unwrap()),
        );
        assert_eq!(p1.len(), p2.len());
        let pole_err = p1
            .iter()
            .zip(&p2)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        let w = [0.0, 0.1, 1.0, 1.3, 4.0, 50.0];
        let (r1, r2) = (reduced.freqresp(&w).unwrap(), fast.freqresp(&w).unwrap());
        let resp_err = r1
            .response
            .iter()
            .zip(&r2.response)
            .map(|(x, y)| (x - y).norm() / y.norm())
            .fold(0.0, f64::max);
        (pole_err, resp_err)
    }

    #[test]
    fn removes_hidden_double_integrator() {
        let fast = fast_part(31);
        let jordan = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let g = hide_slow_part(&fast, &jordan, 32);
        let out = g.remove_slow_modes(1e-3).unwrap();
        assert_eq!((out.removed, out.system.nx()), (2, 6));
        assert!(
            out.removed_poles.iter().all(|z| z.norm() < 1e-6),
            "{:?}",
            out.removed_poles
        );
        let (pole_err, resp_err) = compare_with_fast(&out.system, &fast);
        assert!(
            pole_err < 1e-9 && resp_err < 1e-9,
            "{pole_err:e} {resp_err:e}"
        );
        assert_eq!(out.system.inputs(), g.inputs());
    }

    #[test]
    fn removes_jordan_triple_and_slow_real_pole_of_large_model() {
        // 40 random fast states (Re <= -1) and slow part: a 3x3 Jordan block
        // at 0 plus a real pole at -1e-5, w_c = 1e-3.
        let mut r = rng(41);
        let a = random_stable(&mut r, 40, -1.0);
        let fast = StateSpace::new(
            a,
            uniform(&mut r, 40, 3),
            uniform(&mut r, 2, 40),
            uniform(&mut r, 2, 3),
        )
        .unwrap();
        let mut slow = DMatrix::<f64>::zeros(4, 4);
        slow[(0, 1)] = 1.0;
        slow[(1, 2)] = 1.0;
        slow[(3, 3)] = -1e-5;
        let g = hide_slow_part(&fast, &slow, 42);
        let out = g.remove_slow_modes(1e-3).unwrap();
        assert_eq!((out.removed, out.system.nx()), (4, 40));
        let (pole_err, resp_err) = compare_with_fast(&out.system, &fast);
        assert!(
            pole_err < 1e-9 && resp_err < 1e-9,
            "{pole_err:e} {resp_err:e}"
        );
    }

    /// `k x k` Jordan block at 0 hidden together with a 30-state random
    /// fast part (Re <= -1).
    fn hidden_jordan(k: usize, seed: u64) -> (StateSpace, StateSpace) {
        let mut r = rng(seed);
        let a = random_stable(&mut r, 30, -1.0);
        let (b, c, d) = (
            uniform(&mut r, 30, 3),
            uniform(&mut r, 2, 30),
            uniform(&mut r, 2, 3),
        );
        let fast = StateSpace::new(a, b, c, d).unwrap();
        let mut slow = DMatrix::<f64>::zeros(k, k);
        for i in 0..k - 1 {
            slow[(i, i + 1)] = 1.0;
        }
        (hide_slow_part(&fast, &slow, seed + 100), fast)
    }

    #[test]
    fn unresolvable_defective_eigenvalues_are_refused() {
        // A Jordan block of order k at 0 is computed as a cluster of radius
        // about (eps |A|)^(1/k): 1e-8 for k = 2, 1e-3 for k = 5, so these
        // cut-offs cannot be resolved (|A| |(zI - A)^-1| = 6e17, 1e18, 4e16
        // on the circle; without the check the first two would silently
        // remove nothing).
        for (k, w_c) in [(2, 1e-8), (3, 1e-6), (5, 1e-3)] {
            let (g, _) = hidden_jordan(k, 70 + k as u64);
            let msg = g.remove_slow_modes(w_c).unwrap_err().to_string();
            assert!(msg.contains("numerically not separated"), "k = {k}: {msg}");
        }
        // The same blocks are removed at larger cut-offs.
        for (k, w_c) in [(2, 1e-6), (3, 1e-4), (5, 1e-1)] {
            let (g, fast) = hidden_jordan(k, 70 + k as u64);
            let out = g.remove_slow_modes(w_c).unwrap();
            assert_eq!(out.removed, k);
            let (pole_err, resp_err) = compare_with_fast(&out.system, &fast);
            assert!(
                pole_err < 1e-9 && resp_err < 1e-9,
                "k = {k}: {pole_err:e} {resp_err:e}"
            );
        }
    }

    #[test]
    fn slow_mode_edge_cases() {
        let fast = fast_part(51);
        // No slow mode: unchanged.
        let same = fast.remove_slow_modes(1e-3).unwrap();
        assert_eq!((same.removed, &same.system), (0, &fast));
        // Only slow modes: the static gain D.
        let all = fast.remove_slow_modes(100.0).unwrap();
        assert_eq!((all.removed, all.system.nx()), (6, 0));
        assert_eq!(all.system.d(), fast.d());
        // A static gain has nothing to remove.
        let gain = StateSpace::gain(fast.d.clone()).unwrap();
        assert_eq!(gain.remove_slow_modes(1.0).unwrap().system, gain);
        // Bad cut-offs.
        for w_c in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(fast.remove_slow_modes(w_c).is_err(), "w_c = {w_c}");
        }
        // A pole on the circle: |-2| = 2 = w_c (1e-4 relative).
        let msg = fast.remove_slow_modes(2.0002).unwrap_err().to_string();
        assert!(msg.contains("-2.000e0"), "{msg}");
    }

    #[test]
    fn poles_close_to_the_circle_still_split() {
        // Slow pole 0.2% inside the circle |s| = 1e-3, and a fast pole 0.3%
        // outside it kept with the fast part (2^17-point quadrature).
        let base = fast_part(61);
        let extra = StateSpace::new(
            DMatrix::from_element(1, 1, -1.003e-3),
            DMatrix::from_row_slice(1, 2, &[0.7, -0.4]),
            DMatrix::from_column_slice(3, 1, &[0.2, 0.5, -0.3]),
            DMatrix::zeros(3, 2),
        )
        .unwrap();
        let fast = StateSpace::new(
            block_diag(&base.a, &extra.a),
            DMatrix::from_fn(7, 2, |i, j| {
                if i < 6 {
                    base.b[(i, j)]
                } else {
                    extra.b[(0, j)]
                }
            }),
            DMatrix::from_fn(3, 7, |i, j| {
                if j < 6 {
                    base.c[(i, j)]
                } else {
                    extra.c[(i, 0)]
                }
            }),
            base.d.clone(),
        )
        .unwrap();
        let g = hide_slow_part(&fast, &DMatrix::from_element(1, 1, -0.998e-3), 62);
        let out = g.remove_slow_modes(1e-3).unwrap();
        assert_eq!((out.removed, out.system.nx()), (1, 7));
        assert!((out.removed_poles[0].re + 0.998e-3).abs() < 1e-14);
        let (pole_err, resp_err) = compare_with_fast(&out.system, &fast);
        assert!(
            pole_err < 1e-9 && resp_err < 1e-9,
            "{pole_err:e} {resp_err:e}"
        );
    }

    #[test]
    fn keeps_hidden_integrators_and_unstable_pole_and_truncates_the_stable_part() {
        // Stable part: 20 random states (abscissa -0.1); kept part: a double
        // integrator (Jordan block at 0), a single integrator and an unstable
        // pole at +0.3, hidden by a random transformation.
        let stable = random_model(81, 20, 3, 2, -0.1);
        let mut kept = DMatrix::<f64>::zeros(4, 4);
        kept[(0, 1)] = 1.0;
        kept[(3, 3)] = 0.3;
        let g = hide_slow_part(&stable, &kept, 82);
        // Independent: the Hankel singular values of the stable part itself.
        let reference = stable
            .balanced_truncation(20)
            .unwrap()
            .hankel_singular_values;
        for order in [4 + 6, 4 + 10] {
            let bt = g.balanced_truncation_keeping_unstable(order).unwrap();
            assert_eq!(bt.system.nx(), order);
            assert_eq!(bt.kept_poles.len(), 4);
            let mut kept_poles = sorted(bt.kept_poles.clone());
            assert!((kept_poles.pop().unwrap() - Complex64::new(0.3, 0.0)).norm() < 1e-9);
            assert!(kept_poles.iter().all(|z| z.norm() < 1e-6), "{kept_poles:?}");
            assert_eq!(bt.hankel_singular_values.len(), 20);
            for (a, b) in bt.hankel_singular_values.iter().zip(&reference) {
                assert!((a - b).abs() <= 1e-9 * reference[0], "{a:e} vs {b:e}");
            }
            // The error is that of the stable part: between sigma_(r+1) and
            // the bound, on a grid away from the integrators at 0.
            let w = logspace(1e-2, 1e3, 2000).unwrap();
            let err = peak_error(&g, &bt.system, &w);
            let r = order - 4;
            assert!(
                err <= bt.error_bound,
                "order {order}: {err:e} > {:e}",
                bt.error_bound
            );
            assert!(
                err > 0.5 * reference[r],
                "order {order}: {err:e} vs {:e}",
                reference[r]
            );
            let poles = bt.system.poles().unwrap();
            assert_eq!(poles.iter().filter(|z| z.re > 0.29).count(), 1);
        }
        let msg = g
            .balanced_truncation_keeping_unstable(3)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("at least 4 states"), "{msg}");
        assert!(g.balanced_truncation_keeping_unstable(25).is_err());
    }

    #[test]
    fn keeping_unstable_on_stable_and_on_unstable_only_models() {
        // A stable model: the plain balanced truncation.
        let g = random_model(91, 10, 2, 2, -0.3);
        let a = g.balanced_truncation(4).unwrap();
        let b = g.balanced_truncation_keeping_unstable(4).unwrap();
        assert!(b.kept_poles.is_empty());
        assert_eq!(a.system, b.system);
        // Only integrators: nothing to truncate, the model is kept.
        let mut r = rng(92);
        let ints = StateSpace::new(
            DMatrix::zeros(3, 3),
            uniform(&mut r, 3, 2),
            uniform(&mut r, 2, 3),
            uniform(&mut r, 2, 2),
        )
        .unwrap();
        let kept = ints.balanced_truncation_keeping_unstable(3).unwrap();
        assert_eq!(kept.system.nx(), 3);
        let w = [0.1, 1.0, 10.0];
        assert!(peak_error(&ints, &kept.system, &w) < 1e-14);
    }
}
