//! The H-infinity norm (peak over frequency of the largest singular value of
//! `G(jw)`), optionally over a band, by the Bruinsma-Steinbuch algorithm:
//! the frequencies where a singular value of `G(jw)` equals `gamma` are the
//! imaginary-axis eigenvalues `j w` of a Hamiltonian matrix `H(gamma)`;
//! between two such frequencies the largest singular value is above or
//! below `gamma`, so evaluating it at the midpoints raises the lower bound,
//! and `gamma` slightly above the bound with no crossing left certifies it.
//! The iteration converges quadratically (Bruinsma and Steinbuch, Systems &
//! Control Letters 14, 1990).
//!
//! For a stable model this is the H-infinity norm; for an unstable one the
//! same peak is the L-infinity norm on the imaginary axis. A pole on the
//! imaginary axis inside the band makes the peak infinite: an error naming
//! the pole.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::linalg::{complex_singular_values, eigenvalues, singular_values};
use crate::linsys::{FrequencyEvaluator, StateSpace};

use super::poles::ZERO_POLE_TOLERANCE;

/// The peak gain of a model over a band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// Peak of the largest singular value of `G(jw)` (channel units), within
    /// a relative [`HINF_TOLERANCE`] of the true peak (and never above it: it
    /// is the gain at [`frequency`](Self::frequency)).
    pub gain: f64,
    /// Where the peak is reached, rad/s: 0 for a static peak, infinite for
    /// a peak reached as `w -> inf` (the feedthrough `D`). Accurate to about
    /// the square root of the gain's tolerance times the peak's width.
    pub frequency: f64,
}

/// Relative gap between the returned gain (a lower bound) and the certified
/// upper bound when the iteration stops: `gamma = (1 + 2 HINF_TOLERANCE) gain`
/// has no crossing. The stated accuracy, allowing for the rounding of the
/// Hamiltonian eigenvalues, is 1e-10.
pub const HINF_TOLERANCE: f64 = 1e-12;

/// Damping ratio below which a pole counts as lying on the imaginary axis:
/// the poles of an undamped structural mode come out of the eigenvalue
/// iteration with real parts of `O(eps ||A||)`, and a mode damped at 1e-8
/// would have a peak of 5e7 times its static gain.
pub const AXIS_DAMPING: f64 = 1e-8;

/// Relative size of the real part (to `|lambda|`) below which an eigenvalue
/// of the Hamiltonian is on the imaginary axis. A crossing that is missed
/// stops the iteration early; one that is not a crossing costs one more
/// evaluation. Near a tangency (gamma within `r` of a local peak) the two
/// crossings are `O(sqrt(r))` apart and computed to `O(eps / sqrt(r))`: at
/// `r = 1e-6`, the last step before convergence, the rounding is far below
/// this cut, and a pair off the axis by less than it lies within `1e-12` of
/// a peak already found.
const CROSSING_TOLERANCE: f64 = 1e-6;

/// Most iterations (quadratic convergence takes a handful).
const MAX_ITERATIONS: usize = 100;

/// A pole on the imaginary axis: `(pole, its frequency)`.
/// `zero`: the modulus below which a pole is the origin.
fn axis_poles(sys: &StateSpace, zero: f64, lo: f64, hi: f64) -> Result<Vec<(Complex64, f64)>> {
    Ok(sys
        .poles()?
        .into_iter()
        .filter_map(|s| {
            if s.norm() <= zero {
                Some((Complex64::new(0.0, 0.0), 0.0))
            } else if s.re.abs() <= AXIS_DAMPING * s.norm() {
                Some((s, s.im.abs()))
            } else {
                None
            }
        })
        .filter(|(_, w)| *w >= lo && *w <= hi)
        .collect())
}

/// Largest singular value of `G(jw)`; `w = inf` gives that of `D`.
fn sigma_max(ev: &mut FrequencyEvaluator, d: &DMatrix<f64>, w: f64) -> Result<f64> {
    let what = "H-infinity norm (singular values of G(jw))";
    let s = if w.is_infinite() {
        singular_values(d, what)?
    } else {
        complex_singular_values(&ev.eval(w)?, what)?
    };
    Ok(s.first().copied().unwrap_or(0.0))
}

/// The Hamiltonian whose imaginary eigenvalues `j w` are the frequencies
/// where `G(jw)` has the singular value `gamma`: with `R = D^T D - gamma^2
/// I`, `S = D D^T - gamma^2 I`,
/// `H = [A - B R^-1 D^T C, -gamma B R^-1 B^T; gamma C^T S^-1 C, -A^T + C^T D R^-1 B^T]`,
/// the state matrix of the inverse of `gamma^2 I - G(-s)^T G(s)`, whose
/// poles are the zeros of that spectrum. `R` and `S` need only be
/// invertible (`gamma` not a singular value of `D`): a band can hold a peak
/// below `sigma_max(D)`. `None` if they are singular.
fn hamiltonian(sys: &StateSpace, gamma: f64) -> Option<DMatrix<f64>> {
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    let n = sys.nx();
    let g2 = gamma * gamma;
    let r = d.transpose() * d - DMatrix::identity(sys.nu(), sys.nu()) * g2;
    let s = d * d.transpose() - DMatrix::identity(sys.ny(), sys.ny()) * g2;
    let r_inv = crate::linalg::checked_inverse(&r).ok()?;
    let s_inv = crate::linalg::checked_inverse(&s).ok()?;
    let br = b * &r_inv;
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n))
        .copy_from(&(a - &br * d.transpose() * c));
    h.view_mut((0, n), (n, n))
        .copy_from(&(-gamma * &br * b.transpose()));
    h.view_mut((n, 0), (n, n))
        .copy_from(&(gamma * c.transpose() * s_inv * c));
    h.view_mut((n, n), (n, n))
        .copy_from(&(-a.transpose() + c.transpose() * d * br.transpose()));
    Some(h)
}

impl StateSpace {
    /// The peak over `band = (w1, w2)` (rad/s, `0 <= w1 < w2`, `w2` may be
    /// infinite; `None`: all frequencies `[0, inf)`) of the largest singular
    /// value of `G(jw)`, by the Bruinsma-Steinbuch iteration (module
    /// documentation), to a relative accuracy of 1e-10. `D != 0` is allowed.
    ///
    /// Errors: a band that is not `0 <= w1 < w2` ([`Error::Argument`]); a
    /// pole on the imaginary axis inside the band (damping ratio below
    /// [`AXIS_DAMPING`], or an integrator at `s = 0` when the band starts
    /// at 0) that the channels see, i.e. that stays in the minimal
    /// realisation ([`Error::Numerical`], naming the pole); failures of the
    /// eigenvalue or singular value iterations.
    pub fn hinf_norm(&self, band: Option<(f64, f64)>) -> Result<HinfNorm> {
        let (lo, hi) = band.unwrap_or((0.0, f64::INFINITY));
        if !(lo.is_finite() && lo >= 0.0 && hi > lo) || hi.is_nan() {
            return Err(Error::Argument {
                context: "H-infinity norm".into(),
                reason: format!("the band [{lo}, {hi}] rad/s must satisfy 0 <= W1 < W2"),
            });
        }
        if self.nu() == 0 || self.ny() == 0 {
            return Ok(HinfNorm {
                gain: 0.0,
                frequency: 0.0,
            });
        }
        let mut reduced = None;
        // The origin on the scale of the model as given: a minimal
        // realisation in other coordinates keeps its integrators at
        // rounding level of this scale, not of its own.
        let zero = ZERO_POLE_TOLERANCE * self.a().amax();
        if !axis_poles(self, zero, lo, hi)?.is_empty() {
            // An undamped mode or an integrator the channels do not see
            // leaves the norm finite: judge the minimal realisation.
            let m = self.minreal(None)?.system;
            if let Some((s, w)) = axis_poles(&m, zero, lo, hi)?.first() {
                let what = if *w == 0.0 {
                    "an integrator (pole at s = 0)".to_string()
                } else {
                    format!(
                        "the undamped pole {:e}{:+e}j (|s| = {w:e} rad/s)",
                        s.re, s.im
                    )
                };
                return Err(Error::numerical(
                    "H-infinity norm",
                    format!(
                        "{what} lies on the imaginary axis inside the band [{lo:e}, {hi:e}] rad/s: the gain is infinite there; choose a band that excludes it"
                    ),
                ));
            }
            reduced = Some(m);
        }
        let sys = reduced.as_ref().unwrap_or(self);
        let d = sys.d().clone();
        let mut ev = FrequencyEvaluator::new(sys);
        // Lower bound from the band edges and the poles' frequencies (a
        // lightly damped peak sits near |s| and Im s).
        let mut candidates = vec![lo];
        if hi.is_finite() {
            candidates.push(hi);
        } else {
            candidates.push(f64::INFINITY);
        }
        for s in sys.poles()? {
            if s.im >= 0.0 {
                candidates.extend([s.im, s.norm()].into_iter().filter(|w| *w > lo && *w < hi));
            }
        }
        let (mut gain, mut frequency) = (f64::NEG_INFINITY, lo);
        for w in candidates {
            let g = sigma_max(&mut ev, &d, w)?;
            if g > gain {
                (gain, frequency) = (g, w);
            }
        }
        if sys.nx() == 0 || gain == 0.0 {
            return finish(gain, if sys.nx() == 0 { 0.0 } else { frequency });
        }
        for _ in 0..MAX_ITERATIONS {
            let gamma = gain * (1.0 + 2.0 * HINF_TOLERANCE);
            // gamma at a singular value of D (a band's peak at that level):
            // a slightly larger level is as good a bound.
            let Some(h) = hamiltonian(sys, gamma)
                .or_else(|| hamiltonian(sys, gain * (1.0 + 4.0 * HINF_TOLERANCE)))
            else {
                return Err(Error::numerical(
                    "H-infinity norm",
                    format!("the level {gamma:e} is a singular value of D: the Hamiltonian is not defined"),
                ));
            };
            let mut crossings: Vec<f64> =
                eigenvalues(&h, "H-infinity norm (Hamiltonian eigenvalues)")?
                    .into_iter()
                    .filter(|z| z.im >= 0.0 && z.re.abs() <= CROSSING_TOLERANCE * z.norm())
                    .map(|z| z.im)
                    .filter(|w| *w > lo && *w < hi)
                    .collect();
            if crossings.is_empty() {
                return finish(gain, frequency);
            }
            crossings.sort_by(f64::total_cmp);
            // Intervals between crossings and band edges: sigma_max is above
            // gamma on some of them; their midpoints raise the bound.
            let mut ends = vec![lo];
            ends.extend(crossings);
            if hi.is_finite() {
                ends.push(hi);
            }
            let mut best = (gain, frequency);
            for pair in ends.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let mid = if a > 0.0 { (a * b).sqrt() } else { 0.5 * b };
                let g = sigma_max(&mut ev, &d, mid)?;
                if g > best.0 {
                    best = (g, mid);
                }
            }
            if best.0 <= gain {
                // Crossings from rounding at the tangency of a peak found.
                return finish(gain, frequency);
            }
            (gain, frequency) = best;
        }
        Err(Error::NoConvergence {
            context: "H-infinity norm".into(),
            algorithm: "Bruinsma-Steinbuch iteration".into(),
            detail: format!(
                "in {MAX_ITERATIONS} steps (last gain {gain:e} at {frequency:e} rad/s)"
            ),
        })
    }

    /// The model with output `i` scaled by `outputs`' weight for its name
    /// and input `j` by `inputs`' (`W_y G W_u`; channels not listed keep
    /// weight 1), so that a norm compares channels of mixed units. Errors
    /// for an unknown channel name or a weight that is not finite and
    /// positive.
    pub fn weighted(&self, outputs: &[(&str, f64)], inputs: &[(&str, f64)]) -> Result<StateSpace> {
        let mut wy = vec![1.0; self.ny()];
        let mut wu = vec![1.0; self.nu()];
        for (list, side) in [(outputs, "output"), (inputs, "input")] {
            for &(name, w) in list {
                if !(w.is_finite() && w > 0.0) {
                    return Err(Error::Argument {
                        context: format!("weight of the {side} channel `{name}`"),
                        reason: format!("{w} must be finite and positive"),
                    });
                }
                if side == "output" {
                    wy[self.output_index(name)?] = w;
                } else {
                    wu[self.input_index(name)?] = w;
                }
            }
        }
        let mut s = self.clone();
        for (i, w) in wy.iter().enumerate() {
            s.c.row_mut(i).scale_mut(*w);
            s.d.row_mut(i).scale_mut(*w);
        }
        for (j, w) in wu.iter().enumerate() {
            s.b.column_mut(j).scale_mut(*w);
            s.d.column_mut(j).scale_mut(*w);
        }
        s.finite_result("channel weights")
    }
}

fn finish(gain: f64, frequency: f64) -> Result<HinfNorm> {
    if !gain.is_finite() {
        return Err(Error::numerical(
            "H-infinity norm",
            format!("the gain {gain} is not finite"),
        ));
    }
    Ok(HinfNorm { gain, frequency })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::test_util::{random_transform, rng};
    use rand::Rng;

    fn m(rows: usize, cols: usize, x: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(rows, cols, x)
    }

    /// `k wn^2 / (s^2 + 2 zeta wn s + wn^2)`: the peak is
    /// `k / (2 zeta sqrt(1 - zeta^2))` at `wn sqrt(1 - 2 zeta^2)` for
    /// `zeta < 1/sqrt(2)`, else `k` at 0 (closed forms).
    #[test]
    fn a_single_mode_has_the_closed_form_peak() {
        for (zeta, wn, k) in [
            (1e-3, 3.0, 2.0),
            (0.05, 0.2, 1.0),
            (0.3, 40.0, 0.5),
            (0.9, 5.0, 3.0),
        ] {
            let sys = StateSpace::new(
                m(2, 2, &[0.0, 1.0, -wn * wn, -2.0 * zeta * wn]),
                m(2, 1, &[0.0, k * wn * wn]),
                m(1, 2, &[1.0, 0.0]),
                m(1, 1, &[0.0]),
            )
            .unwrap();
            let n = sys.hinf_norm(None).unwrap();
            if zeta < std::f64::consts::FRAC_1_SQRT_2 {
                let peak = k / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
                let w = wn * (1.0 - 2.0 * zeta * zeta).sqrt();
                assert!(
                    (n.gain - peak).abs() <= 1e-10 * peak,
                    "zeta {zeta}: {} vs {peak}",
                    n.gain
                );
                assert!(
                    (n.frequency - w).abs() <= 1e-4 * zeta * w,
                    "zeta {zeta}: {} vs {w}",
                    n.frequency
                );
            } else {
                assert!((n.gain - k).abs() <= 1e-12 * k, "{}", n.gain);
                assert_eq!(n.frequency, 0.0);
            }
        }
    }

    /// `G = d + 1 / (s + 1)`: for `d = 2` the peak is `G(0) = 3` at 0; for
    /// `d = -2` it is `|G(inf)| = 2` as `w -> inf` (`|G(jw)|^2 = 4 - 3 / (1
    /// + w^2)`); in the band [0, 1] it is `|G(j)| = sqrt(2.5)` at the edge.
    #[test]
    fn feedthrough_peaks_at_zero_infinity_and_band_edges() {
        let sys = |d: f64| {
            StateSpace::new(
                m(1, 1, &[-1.0]),
                m(1, 1, &[1.0]),
                m(1, 1, &[1.0]),
                m(1, 1, &[d]),
            )
            .unwrap()
        };
        let n = sys(2.0).hinf_norm(None).unwrap();
        assert!((n.gain - 3.0).abs() < 1e-14 && n.frequency == 0.0, "{n:?}");
        let n = sys(-2.0).hinf_norm(None).unwrap();
        assert!(
            (n.gain - 2.0).abs() < 1e-14 && n.frequency.is_infinite(),
            "{n:?}"
        );
        let n = sys(-2.0).hinf_norm(Some((0.0, 1.0))).unwrap();
        assert!(
            (n.gain - 2.5f64.sqrt()).abs() < 1e-14 && n.frequency == 1.0,
            "{n:?}"
        );
    }

    /// `sigma_max(G(jw))` from the modal sum `D + Cq diag(1 / (wi^2 - w^2
    /// + 2 j zi wi w)) Bq`, independent of the state-space kernels.
    fn modal_sigma(
        omega: &[f64],
        zeta: f64,
        bq: &DMatrix<f64>,
        cq: &DMatrix<f64>,
        d: &DMatrix<f64>,
        w: f64,
    ) -> f64 {
        let g = DMatrix::from_fn(d.nrows(), d.ncols(), |i, j| {
            let mut z = Complex64::new(d[(i, j)], 0.0);
            for (k, wk) in omega.iter().enumerate() {
                z += cq[(i, k)] * bq[(k, j)] / Complex64::new(wk * wk - w * w, 2.0 * zeta * wk * w);
            }
            z
        });
        complex_singular_values(&g, "test").unwrap()[0]
    }

    /// Golden-section maximum of `f` on `[a, b]` (f unimodal there).
    fn golden(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
        let r = (5f64.sqrt() - 1.0) / 2.0;
        let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
        let (mut f1, mut f2) = (f(x1), f(x2));
        while b - a > 1e-13 * b {
            if f1 < f2 {
                a = x1;
                (x1, f1) = (x2, f2);
                x2 = a + r * (b - a);
                f2 = f(x2);
            } else {
                b = x2;
                (x2, f2) = (x1, f1);
                x1 = b - r * (b - a);
                f1 = f(x1);
            }
        }
        if f1 > f2 {
            (x1, f1)
        } else {
            (x2, f2)
        }
    }

    /// Random lightly damped models (damping 1e-3, frequencies spread over
    /// 0.5..50 rad/s, random participation, a random feedthrough in half
    /// of them, states in random coordinates of condition 10): the norm
    /// agrees with a dense sweep of the modal sum (log grid plus a fine
    /// grid across each resonance) refined by golden section around its
    /// best point, to 1e-8 relative; also over a band that cuts the
    /// largest peak off.
    #[test]
    fn lightly_damped_random_models_agree_with_a_refined_sweep() {
        let mut r = rng(2026);
        let zeta = 1e-3;
        for case in 0..6 {
            let modes = 3 + case % 4;
            let (nu, ny) = [(1, 1), (2, 3), (3, 2)][case % 3];
            let mut omega: Vec<f64> = (0..modes)
                .map(|_| 0.5 * 100f64.powf(r.gen_range(0.0..1.0)))
                .collect();
            omega.sort_by(f64::total_cmp);
            let bq = DMatrix::from_fn(modes, nu, |_, _| r.gen_range(-1.0..1.0));
            let cq = DMatrix::from_fn(ny, modes, |_, _| r.gen_range(-1.0..1.0));
            let d = if case % 2 == 0 {
                DMatrix::from_fn(ny, nu, |_, _| r.gen_range(-0.1..0.1))
            } else {
                DMatrix::zeros(ny, nu)
            };
            let n = 2 * modes;
            let mut a = DMatrix::zeros(n, n);
            let mut b = DMatrix::zeros(n, nu);
            let mut c = DMatrix::zeros(ny, n);
            for (k, wk) in omega.iter().enumerate() {
                a[(k, modes + k)] = 1.0;
                a[(modes + k, k)] = -wk * wk;
                a[(modes + k, modes + k)] = -2.0 * zeta * wk;
                for j in 0..nu {
                    b[(modes + k, j)] = bq[(k, j)];
                }
                for i in 0..ny {
                    c[(i, k)] = cq[(i, k)];
                }
            }
            let (t, t_inv) = random_transform(&mut r, n);
            let sys = StateSpace::new(&t_inv * a * &t, &t_inv * b, c * &t, d.clone()).unwrap();
            let f = |w: f64| modal_sigma(&omega, zeta, &bq, &cq, &d, w);
            let sweep = |lo: f64, hi: f64| -> (f64, f64) {
                let mut grid: Vec<f64> = (0..=4000)
                    .map(|k| lo * (hi / lo).powf(k as f64 / 4000.0))
                    .collect();
                for wk in &omega {
                    grid.extend(
                        (-400..=400)
                            .map(|k| wk * (1.0 + 1e-5 * k as f64))
                            .filter(|w| *w >= lo && *w <= hi),
                    );
                }
                grid.sort_by(f64::total_cmp);
                let (k, _) = grid
                    .iter()
                    .enumerate()
                    .map(|(k, w)| (k, f(*w)))
                    .fold((0, f64::MIN), |acc, x| if x.1 > acc.1 { x } else { acc });
                let (a, b) = (grid[k.saturating_sub(1)], grid[(k + 1).min(grid.len() - 1)]);
                golden(&f, a, b)
            };
            let (w_ref, g_ref) = sweep(1e-3, 1e3);
            let h = sys.hinf_norm(None).unwrap();
            assert!(
                (h.gain - g_ref).abs() <= 1e-8 * g_ref,
                "case {case}: {h:?} vs {g_ref} at {w_ref}"
            );
            assert!(
                (h.frequency - w_ref).abs() <= 1e-3 * w_ref,
                "case {case}: {h:?} vs {w_ref}"
            );
            // A band ending below the peak's frequency.
            let band = (0.1, 0.99 * w_ref);
            let (_, g_band) = sweep(band.0, band.1);
            let hb = sys.hinf_norm(Some(band)).unwrap();
            assert!(
                (hb.gain - g_band).abs() <= 1e-8 * g_band,
                "case {case} band: {hb:?} vs {g_band}"
            );
            assert!(hb.frequency >= band.0 && hb.frequency <= band.1);
        }
    }

    /// An undamped mode inside the band is an error naming it; outside the
    /// band the norm is finite and is the peak of the closed form. An
    /// integrator makes the full-band norm an error, a band above 0 works;
    /// an undamped mode the output does not see is no obstacle.
    #[test]
    fn poles_on_the_axis() {
        // 1 / (s^2 + 4): peak over [0, 1] at 1: 1 / 3.
        let osc = StateSpace::new(
            m(2, 2, &[0.0, 1.0, -4.0, 0.0]),
            m(2, 1, &[0.0, 1.0]),
            m(1, 2, &[1.0, 0.0]),
            m(1, 1, &[0.0]),
        )
        .unwrap();
        let e = osc.hinf_norm(None).unwrap_err().to_string();
        assert!(
            e.contains("undamped pole") && e.contains("|s| = 2e0 rad/s"),
            "{e}"
        );
        let n = osc.hinf_norm(Some((0.0, 1.0))).unwrap();
        assert!(
            (n.gain - 1.0 / 3.0).abs() < 1e-14 && n.frequency == 1.0,
            "{n:?}"
        );
        // 1 / (s (s + 1)): |G(jw)| = 1 / (w sqrt(1 + w^2)), largest at the lower edge.
        let int = StateSpace::new(
            m(2, 2, &[0.0, 1.0, 0.0, -1.0]),
            m(2, 1, &[0.0, 1.0]),
            m(1, 2, &[1.0, 0.0]),
            m(1, 1, &[0.0]),
        )
        .unwrap();
        let e = int.hinf_norm(None).unwrap_err().to_string();
        assert!(e.contains("an integrator"), "{e}");
        let n = int.hinf_norm(Some((0.5, 10.0))).unwrap();
        assert!(
            (n.gain - 1.0 / (0.5 * 1.25f64.sqrt())).abs() < 1e-14,
            "{n:?}"
        );
        // An undamped mode decoupled from the output: 1 / (s + 1) seen.
        let hidden = StateSpace::new(
            m(3, 3, &[-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -4.0, 0.0]),
            m(3, 1, &[1.0, 0.0, 1.0]),
            m(1, 3, &[1.0, 0.0, 0.0]),
            m(1, 1, &[0.0]),
        )
        .unwrap();
        let n = hidden.hinf_norm(None).unwrap();
        assert!((n.gain - 1.0).abs() < 1e-12 && n.frequency == 0.0, "{n:?}");
        for band in [(1.0, 1.0), (-1.0, 2.0), (f64::NAN, 1.0), (0.0, f64::NAN)] {
            assert!(
                matches!(osc.hinf_norm(Some(band)), Err(Error::Argument { .. })),
                "{band:?}"
            );
        }
    }

    /// Weights scale the channels: the norm of a static gain `W_y D W_u`
    /// is its largest singular value.
    #[test]
    fn weights_scale_named_channels() {
        let d = m(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let s = StateSpace::gain(d).unwrap();
        let w = s
            .weighted(&[("y(2)", 3.0)], &[("u(2)", 2.0), ("u(1)", 0.5)])
            .unwrap();
        assert_eq!(w.d(), &m(2, 2, &[0.5, 0.0, 0.0, 6.0]));
        assert_eq!(w.hinf_norm(None).unwrap().gain, 6.0);
        assert!(s.weighted(&[("y(3)", 1.0)], &[]).is_err());
        assert!(s.weighted(&[], &[("u(1)", 0.0)]).is_err());
    }
}
