//! Frequency grids that resolve resonance peaks.
//!
//! A log-spaced grid of `n` points over a band misses the peak of a lightly
//! damped mode: with 200 points over five decades the spacing is 6 % of
//! the frequency, while the peak of a mode with damping `zeta` is
//! `2 zeta` wide at -3 dB (0.6 % for `zeta = 0.003`). Near a pole
//! `p = -zeta wn + j wd` the response is dominated by `R / (j w - p)`,
//! whose magnitude falls by `10 log10(1 + x^2)` dB at `w = wd + x zeta wn`:
//! within 0.1 dB of the peak only for `|x| < 0.15`. [`adaptive_grid`]
//! adds points at `wd + x zeta wn` for offsets `x` spaced 0.1 near the
//! peak (so that a peak shifted from `wd` by the rest of the response
//! still has a point within `0.05 zeta wn` of it: 0.011 dB), widening to
//! 5 half-bandwidths on each side to draw the flanks.

use crate::analysis::Pole;
use crate::error::{Error, Result};
use crate::linsys::{logspace, StateSpace};

/// Damping ratio below which a pole gets its own points: above it the peak
/// is at least `2 zeta = 1` wide relative to the frequency and a log grid of
/// a few dozen points per decade resolves it.
pub const RESONANCE_DAMPING: f64 = 0.5;

/// Offsets `x` (in half-bandwidths `zeta wn`) from the damped frequency at
/// which points are placed around a lightly damped pole.
const OFFSETS: [f64; 21] = [
    -5.0, -3.0, -2.0, -1.5, -1.0, -0.7, -0.5, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0,
    1.5, 2.0, 3.0, 5.0,
];

/// Points of the default band per decade (the log part of the grid).
pub const POINTS_PER_DECADE: usize = 40;

/// A frequency grid (rad/s, increasing, no duplicates) over `[lo, hi]`:
/// `n` log-spaced points plus, around each pole of `poles` with positive
/// imaginary part, damping below [`RESONANCE_DAMPING`] and damped
/// frequency inside the band, points at `wd + x zeta wn` for offsets `x`
/// from -5 to 5 (spaced 0.1 within 0.2 of the peak), so that the peak of
/// each resonance is resolved to within 0.1 dB.
///
/// Errors if the band is not `0 < lo <= hi` finite or `n` is 0.
pub fn adaptive_grid(poles: &[Pole], lo: f64, hi: f64, n: usize) -> Result<Vec<f64>> {
    let mut w = logspace(lo, hi, n)?;
    // The ends exactly (10^log10(hi) may round above hi and be cut below).
    w[0] = lo;
    if n > 1 {
        w[n - 1] = hi;
    }
    for p in poles {
        let Some(zeta) = p.zeta else { continue };
        // One point set per conjugate pair; a real pole has no peak.
        // (A NaN damping is no resonance either.)
        if p.im <= 0.0 || zeta.is_nan() || zeta >= RESONANCE_DAMPING || p.im < lo || p.im > hi {
            continue;
        }
        let half = -p.re; // zeta wn, 1/s
        if half <= 0.0 || half.is_nan() {
            // An undamped mode (a pole on the axis): the response is
            // infinite at wd; the points around it show the rise.
            let step = p.im * 1e-3;
            w.extend(
                OFFSETS
                    .iter()
                    .filter(|x| **x != 0.0)
                    .map(|x| p.im + x * step),
            );
            continue;
        }
        w.extend(OFFSETS.iter().map(|x| p.im + x * half));
    }
    w.retain(|x| *x >= lo && *x <= hi && x.is_finite());
    w.sort_by(f64::total_cmp);
    // Points closer than a relative 1e-12 are one point.
    w.dedup_by(|b, a| (*b - *a).abs() <= 1e-12 * a.abs());
    Ok(w)
}

/// The default band of a model's Bode plot (rad/s): 1e-2 to 1e3, widened
/// to a decade below and above the natural frequencies of its poles above
/// `floor` (rad/s): a flexible mode at 3e3 rad/s is drawn, while an
/// integrator, or the rounding-level poles that a multiple eigenvalue at
/// the origin splits into, is not a reason to go below 1e-2.
pub fn default_band(poles: &[Pole], floor: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (1e-2f64, 1e3f64);
    for p in poles.iter().filter(|p| p.wn > floor && p.wn.is_finite()) {
        lo = lo.min(p.wn / 10.0);
        hi = hi.max(p.wn * 10.0);
    }
    (lo, hi)
}

impl StateSpace {
    /// The default band of this model's Bode plot ([`default_band`]) and
    /// its poles: the poles below `sqrt(eps |A|_max)` do not widen it (a
    /// `k`-fold eigenvalue at the origin is computed as `k` poles of modulus
    /// up to `(eps |A|)^(1/k)`: 3e-9 rad/s for the 4 rigid-body pairs of a
    /// free model with `|A|` about 1).
    ///
    /// Errors as [`damp`](Self::damp).
    pub fn bode_band(&self) -> Result<((f64, f64), Vec<Pole>)> {
        let poles = self.damp()?;
        let floor = (f64::EPSILON * self.a.amax()).sqrt();
        Ok((default_band(&poles, floor), poles))
    }

    /// The adaptive frequency grid of this model (rad/s): over `band`
    /// (default [`bode_band`](Self::bode_band)) with [`POINTS_PER_DECADE`] log-spaced
    /// points per decade, plus points around each lightly damped pole
    /// ([`adaptive_grid`]).
    ///
    /// Errors if the band is not `0 < lo <= hi` finite, or as
    /// [`damp`](Self::damp).
    pub fn frequency_grid(&self, band: Option<(f64, f64)>) -> Result<Vec<f64>> {
        let (default, poles) = self.bode_band()?;
        let (lo, hi) = band.unwrap_or(default);
        if !(lo > 0.0 && hi >= lo && hi.is_finite()) {
            return Err(Error::Argument {
                context: "frequency grid".into(),
                reason: format!("the band must be 0 < lo <= hi, got {lo} to {hi} rad/s"),
            });
        }
        let decades = (hi / lo).log10();
        let n = ((decades * POINTS_PER_DECADE as f64).ceil() as usize + 1).max(2);
        adaptive_grid(&poles, lo, hi, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::test_util::{random_orthogonal, rng, uniform};
    use nalgebra::DMatrix;

    /// `wn^2 / (s^2 + 2 zeta wn s + wn^2)`, controllable form.
    fn mode(wn: f64, zeta: f64) -> StateSpace {
        StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -wn * wn, -2.0 * zeta * wn]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(1, 2, &[wn * wn, 0.0]),
            DMatrix::zeros(1, 1),
        )
        .unwrap()
    }

    fn peak_db(s: &StateSpace, w: &[f64], o: usize, i: usize) -> f64 {
        s.freqresp(w)
            .unwrap()
            .magnitude_db(o, i)
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The closed-form peak of the second-order mode, `1 / (2 zeta
    /// sqrt(1 - zeta^2))` at `wn sqrt(1 - 2 zeta^2)`: the adaptive grid
    /// finds it within 0.02 dB, the 200-point log grid of 1e-2..1e3 does
    /// not (it is 10 dB or more below at these frequencies).
    #[test]
    fn a_lightly_damped_peak_is_resolved() {
        let zeta: f64 = 0.003;
        let exact = 20.0 * (1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt())).log10();
        for wn in [0.0713, 1.37, 5.37, 23.9, 611.0] {
            let s = mode(wn, zeta);
            let w = s.frequency_grid(None).unwrap();
            let got = peak_db(&s, &w, 0, 0);
            assert!(got <= exact + 1e-9, "wn = {wn}: {got} above {exact}");
            assert!(exact - got < 0.02, "wn = {wn}: {got} dB for {exact} dB");
            if wn == 5.37 {
                // Between two points of the 200-point log grid of 1e-2..1e3.
                let log = logspace(1e-2, 1e3, 200).unwrap();
                let coarse = peak_db(&s, &log, 0, 0);
                assert!(exact - coarse > 10.0, "the log grid gives {coarse}");
            }
            // Increasing, over the default band: 1e-2 to 1e3, or a decade
            // below and above the mode.
            assert!(w.windows(2).all(|p| p[0] < p[1]));
            let (bottom, top) = (1e-2f64.min(wn / 10.0), 1e3f64.max(10.0 * wn));
            assert!((w[0] / bottom - 1.0).abs() < 1e-12, "{}", w[0]);
            assert!(
                (w.last().unwrap() / top - 1.0).abs() < 1e-12,
                "{} {top}",
                w.last().unwrap()
            );
        }
    }

    /// Random lightly damped MIMO models (modal form, then a random change
    /// of coordinates): for each mode, the grid's largest gain of every
    /// channel pair near the mode agrees within 0.1 dB with the peak of a
    /// dense sweep of 1001 points over +-3 half-bandwidths refined by
    /// golden-section search.
    #[test]
    fn peaks_of_random_flexible_models_are_resolved() {
        for seed in 0..4u64 {
            let mut r = rng(seed);
            let modes = 5;
            let n = 2 * modes;
            let mut a = DMatrix::zeros(n, n);
            let mut wns = Vec::new();
            for k in 0..modes {
                // Separated frequencies from 0.5 to 300 rad/s, damping 1e-3 to 2e-2.
                let wn = 0.5
                    * 600f64.powf((k as f64 + 0.5 * uniform(&mut r, 1, 1)[0].abs()) / modes as f64);
                let zeta = 1e-3 * 20f64.powf(uniform(&mut r, 1, 1)[0].abs());
                let (i, j) = (2 * k, 2 * k + 1);
                a[(i, j)] = 1.0;
                a[(j, i)] = -wn * wn;
                a[(j, j)] = -2.0 * zeta * wn;
                wns.push((wn, zeta));
            }
            let t = random_orthogonal(&mut r, n);
            let a = t.transpose() * a * &t;
            let b = uniform(&mut r, n, 2);
            let c = uniform(&mut r, 2, n);
            let s = StateSpace::new(a, b, c, DMatrix::zeros(2, 2)).unwrap();
            let w = s.frequency_grid(None).unwrap();
            let g = s.freqresp(&w).unwrap();
            for &(wn, zeta) in &wns {
                let wd = wn * (1.0 - zeta * zeta).sqrt();
                let half = zeta * wn;
                let dense = logspace(wd - 3.0 * half, wd + 3.0 * half, 1001).unwrap();
                let sweep = s.freqresp(&dense).unwrap();
                let mut eval = crate::linsys::FrequencyEvaluator::new(&s);
                for (o, i) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    let mut mag = |x: f64| eval.eval(x).unwrap()[(o, i)].norm();
                    let (mut best, mut at) = (0.0, wd);
                    for (x, g) in dense.iter().zip(&sweep.response) {
                        let m = g[(o, i)].norm();
                        if m > best {
                            (best, at) = (m, *x);
                        }
                    }
                    // Golden-section refinement around the best dense point.
                    let step = dense[1] - dense[0];
                    let (mut lo, mut hi) = (at - step, at + step);
                    let phi = 0.5 * (5f64.sqrt() - 1.0);
                    for _ in 0..60 {
                        let (x1, x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
                        if mag(x1) > mag(x2) {
                            hi = x2;
                        } else {
                            lo = x1;
                        }
                    }
                    let exact = 20.0 * mag(0.5 * (lo + hi)).max(best).log10();
                    // Only a peak that stands out of the rest of the response
                    // is a peak of this mode (at the edge of the window the
                    // maximum is the flank of a neighbour).
                    if at - dense[0] < half || dense[1000] - at < half {
                        continue;
                    }
                    let near = w
                        .iter()
                        .zip(g.magnitude_db(o, i))
                        .filter(|(x, _)| (**x - wd).abs() <= 3.0 * half)
                        .map(|(_, m)| m)
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!(
                        exact - near < 0.1 && near <= exact + 1e-9,
                        "seed {seed}, mode {wn} (zeta {zeta}), pair {o}:{i}: {near} dB for {exact} dB"
                    );
                }
            }
        }
    }

    /// Four rigid-body pairs (a 8-fold eigenvalue at 0, split by a
    /// rounding-level perturbation into poles of modulus about 1e-9) and a
    /// mode at 3 rad/s: the band stays 1e-2 to 1e3.
    #[test]
    fn rounding_level_poles_do_not_widen_the_band() {
        let mut r = rng(11);
        let n = 10;
        let mut a = DMatrix::zeros(n, n);
        for k in 0..4 {
            a[(2 * k, 2 * k + 1)] = 1.0;
        }
        a[(8, 9)] = 1.0;
        a[(9, 8)] = -9.0;
        a[(9, 9)] = -0.03;
        let a = a + uniform(&mut r, n, n) * 1e-17;
        let s = StateSpace::new(
            a,
            uniform(&mut r, n, 1),
            uniform(&mut r, 1, n),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let w = s.frequency_grid(None).unwrap();
        assert_eq!(w[0], 1e-2);
        assert_eq!(*w.last().unwrap(), 1e3);
        // Points around the mode at 3 rad/s (damping 0.005): 21 of them.
        let near = w.iter().filter(|x| (**x - 3.0).abs() < 0.1).count();
        assert!(near >= 21, "{near}");
    }

    #[test]
    fn the_band_covers_the_modes_and_bad_bands_are_errors() {
        let s = mode(5000.0, 0.01);
        let w = s.frequency_grid(None).unwrap();
        assert!((w.last().unwrap() / 5e4 - 1.0).abs() < 1e-12);
        assert_eq!(w[0], 1e-2);
        assert!(s.frequency_grid(Some((0.0, 1.0))).is_err());
        assert!(s.frequency_grid(Some((2.0, 1.0))).is_err());
        // A band that leaves the mode out has no points for it.
        let w = s.frequency_grid(Some((1.0, 10.0))).unwrap();
        assert_eq!(w.len(), 41);
    }
}
