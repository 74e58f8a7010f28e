//! The worst case over the parameter box: the largest peak gain (as a
//! function of the parameters, e.g. the H-infinity norm of chosen channels
//! over a band) and where it is reached.
//!
//! Global sampling first (a seeded Latin hypercube in physical values,
//! [`latin_hypercube`]), then a local refinement from the best few samples:
//! Nelder-Mead in the normalised box `[-1, 1]^k` (each parameter's
//! `delta`), every trial point projected back onto the box. Points where the
//! model cannot be evaluated (an ill-posed LFT) or its gain cannot be
//! computed (a pole on the imaginary axis in the band) are skipped and
//! counted. The result is a lower bound on the true worst case: the gain of
//! the model evaluated at the parameters returned.

use crate::error::{Error, Result};
use crate::lft::Lft;
use crate::linsys::StateSpace;

use super::hinf::HinfNorm;
use super::sampling::latin_hypercube;

/// Settings of a worst-case search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorstCaseOptions {
    /// Number of global samples (at least 1 when the model has parameters).
    pub samples: usize,
    /// Seed of the samples.
    pub seed: u64,
    /// Number of best samples the local refinement starts from.
    pub starts: usize,
    /// Most gain evaluations of one local refinement, per parameter.
    pub evaluations_per_parameter: usize,
}

impl Default for WorstCaseOptions {
    /// 256 samples, seed 0, 3 starts, 100 evaluations per parameter and start.
    fn default() -> Self {
        WorstCaseOptions {
            samples: 256,
            seed: 0,
            starts: 3,
            evaluations_per_parameter: 100,
        }
    }
}

/// Smallest, median and largest of the sampled gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// Smallest sampled gain.
    pub min: f64,
    /// Median (the mean of the middle two for an even count).
    pub median: f64,
    /// Largest sampled gain (before the local refinement).
    pub max: f64,
}

/// The result of a worst-case search.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstCase {
    /// The largest gain found (a lower bound on the worst case: the gain of
    /// the model at [`params`](Self::params)), channel units.
    pub gain: f64,
    /// The frequency of that peak, rad/s (as [`HinfNorm::frequency`]).
    pub frequency: f64,
    /// Where it is reached: `(name, physical value)` per parameter.
    pub params: Vec<(String, f64)>,
    /// The gain at the nominal parameters.
    pub nominal_gain: f64,
    /// Global samples evaluated (those refused included).
    pub samples: usize,
    /// Samples skipped: the model is singular there or its gain fails.
    pub refused: usize,
    /// Spread of the gains of the samples not refused (all equal to the
    /// nominal gain when the model has no parameters or every sample was
    /// refused).
    pub spread: Spread,
    /// Gain evaluations in all, refinement included.
    pub evaluations: usize,
}

/// Simplex size (normalised units) at which a refinement stops.
const SIMPLEX_TOLERANCE: f64 = 1e-10;

/// Relative spread of the gains over the simplex at which a refinement
/// stops: far below the 1e-10 accuracy of each gain.
const FLAT_TOLERANCE: f64 = 1e-13;

/// The worst case of `gain_of` (a peak gain of a plain model, e.g.
/// `|s| s.hinf_norm(band)` on chosen channels) over the box of `lft`'s
/// parameters. `progress(done, total)` is called after each evaluation
/// (`total` is an upper bound: a refinement may stop early; the last call
/// has `done == total`).
///
/// Errors: the nominal model or its gain fails (a model that cannot be
/// analysed where it is defined: e.g. an integrator and no band above 0);
/// no parameters and `samples == 0` is fine (the nominal is the answer).
pub fn worst_case(
    lft: &Lft,
    gain_of: &dyn Fn(&StateSpace) -> Result<HinfNorm>,
    options: &WorstCaseOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<WorstCase> {
    let params = lft.parameters();
    let k = params.len();
    let nominal = gain_of(&lft.nominal()?)?;
    let starts = if k == 0 { 0 } else { options.starts };
    let samples = if k == 0 { 0 } else { options.samples };
    let budget = options.evaluations_per_parameter.max(1) * k.max(1);
    let total = samples + starts * budget;
    let mut done = 0usize;
    let mut evaluations = 1usize;
    let names: Vec<String> = params.iter().map(|p| p.name().to_string()).collect();
    // Gain at normalised values (None where refused).
    let eval_delta = |deltas: &[f64]| -> Option<HinfNorm> {
        let sys = lft.eval_normalised(deltas).ok()?;
        gain_of(&sys).ok().filter(|g| g.gain.is_finite())
    };
    let mut best = (
        nominal,
        params
            .iter()
            .map(|p| p.nominal_delta())
            .collect::<Vec<f64>>(),
    );
    let points = latin_hypercube(&params, samples, options.seed);
    let mut scored: Vec<(f64, Vec<f64>)> = Vec::with_capacity(samples);
    let mut refused = 0;
    for row in &points.values {
        let deltas: Vec<f64> = params
            .iter()
            .zip(row)
            .map(|(p, &x)| p.normalise(x))
            .collect::<Result<_>>()?;
        evaluations += 1;
        match eval_delta(&deltas) {
            Some(g) => {
                if g.gain > best.0.gain {
                    best = (g, deltas.clone());
                }
                scored.push((g.gain, deltas));
            }
            None => refused += 1,
        }
        done += 1;
        progress(done, total);
    }
    let mut gains: Vec<f64> = scored.iter().map(|(g, _)| *g).collect();
    gains.sort_by(f64::total_cmp);
    let spread = if gains.is_empty() {
        Spread {
            min: nominal.gain,
            median: nominal.gain,
            max: nominal.gain,
        }
    } else {
        let n = gains.len();
        Spread {
            min: gains[0],
            median: 0.5 * (gains[(n - 1) / 2] + gains[n / 2]),
            max: gains[n - 1],
        }
    };
    // Starts: the best samples (the nominal when none is usable).
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut start_points: Vec<Vec<f64>> =
        scored.iter().take(starts).map(|(_, d)| d.clone()).collect();
    if start_points.is_empty() && k > 0 {
        start_points.push(best.1.clone());
    }
    // The initial simplex spans about one sample spacing.
    let step = (2.0 / (samples.max(1) as f64).powf(1.0 / k.max(1) as f64)).clamp(0.01, 0.5);
    for x0 in &start_points {
        let mut count = 0;
        let mut f = |x: &[f64]| -> f64 {
            count += 1;
            done += 1;
            progress(done.min(total), total);
            match eval_delta(x) {
                Some(g) => {
                    if g.gain > best.0.gain {
                        best = (g, x.to_vec());
                    }
                    g.gain
                }
                None => f64::NEG_INFINITY,
            }
        };
        nelder_mead_max(&mut f, x0, step, budget);
        evaluations += count;
    }
    progress(total, total);
    let (g, deltas) = best;
    let values: Vec<(String, f64)> = names
        .into_iter()
        .zip(params.iter().zip(&deltas).map(|(p, &d)| p.physical(d)))
        .collect();
    if !g.gain.is_finite() {
        return Err(Error::numerical(
            "worst case",
            format!("the gain {} is not finite", g.gain),
        ));
    }
    Ok(WorstCase {
        gain: g.gain,
        frequency: g.frequency,
        params: values,
        nominal_gain: nominal.gain,
        samples,
        refused,
        spread,
        evaluations,
    })
}

/// Nelder-Mead maximisation of `f` on `[-1, 1]^n` from `x0` (standard
/// coefficients: reflection 1, expansion 2, contraction 1/2, shrink 1/2),
/// each trial point projected onto the box; at most `budget` evaluations.
/// The caller keeps the best point through `f`.
fn nelder_mead_max(f: &mut dyn FnMut(&[f64]) -> f64, x0: &[f64], step: f64, budget: usize) {
    let n = x0.len();
    let project = |x: Vec<f64>| -> Vec<f64> { x.into_iter().map(|v| v.clamp(-1.0, 1.0)).collect() };
    let mut used = 0;
    let mut eval = |x: &[f64], used: &mut usize| -> f64 {
        *used += 1;
        f(x)
    };
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    let v0 = eval(x0, &mut used);
    simplex.push((x0.to_vec(), v0));
    for i in 0..n {
        let mut x = x0.to_vec();
        // Step into the box.
        x[i] += if x[i] + step <= 1.0 { step } else { -step };
        let x = project(x);
        let v = eval(&x, &mut used);
        simplex.push((x, v));
    }
    while used < budget {
        // Descending: best first.
        simplex.sort_by(|a, b| b.1.total_cmp(&a.1));
        let size = simplex[1..]
            .iter()
            .map(|(x, _)| {
                x.iter()
                    .zip(&simplex[0].0)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        // Converged: the simplex has shrunk, or the gain is flat across it
        // (a channel the parameters do not move).
        let (top, bottom) = (simplex[0].1, simplex[n].1);
        if size < SIMPLEX_TOLERANCE || (top - bottom).abs() <= FLAT_TOLERANCE * top.abs() {
            break;
        }
        let worst = simplex[n].clone();
        let centroid: Vec<f64> = (0..n)
            .map(|j| simplex[..n].iter().map(|(x, _)| x[j]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            project(
                centroid
                    .iter()
                    .zip(&worst.0)
                    .map(|(c, w)| c + t * (c - w))
                    .collect(),
            )
        };
        let xr = along(1.0);
        let vr = eval(&xr, &mut used);
        if vr > simplex[0].1 {
            let xe = along(2.0);
            let ve = eval(&xe, &mut used);
            simplex[n] = if ve > vr { (xe, ve) } else { (xr, vr) };
        } else if vr > simplex[n - 1].1 {
            simplex[n] = (xr, vr);
        } else {
            let (xc, vc) = if vr > worst.1 {
                let x = along(0.5);
                let v = eval(&x, &mut used);
                (x, v)
            } else {
                let x = along(-0.5);
                let v = eval(&x, &mut used);
                (x, v)
            };
            if vc > worst.1.max(vr) {
                simplex[n] = (xc, vc);
            } else {
                // Shrink towards the best point.
                let best = simplex[0].0.clone();
                for entry in simplex.iter_mut().skip(1) {
                    let x: Vec<f64> = entry
                        .0
                        .iter()
                        .zip(&best)
                        .map(|(x, b)| b + 0.5 * (x - b))
                        .collect();
                    let v = eval(&x, &mut used);
                    *entry = (x, v);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use super::*;
    use crate::lft::{Parameter, Range};

    fn e(rows: usize, cols: usize, entries: &[f64]) -> Lft {
        Lft::constant(DMatrix::from_row_slice(rows, cols, entries)).unwrap()
    }

    /// Two modes in parallel, output the sum: `r wn1^2 / (s^2 + 2 z1 wn1 s
    /// + wn1^2) + wn2^2 / (s^2 + 2 z2 wn2 s + wn2^2)`, `wn1 = p`, `wn2 = q`
    /// (a plain number where the parameter is `None`).
    fn two_modes(p: &Parameter, q: Option<&Parameter>, r: Option<&Parameter>) -> Lft {
        let (z1, z2) = (0.02, 0.01);
        // [x1; v1; x2; v2; u] -> [x1'; v1'; x2'; v2'; y]
        let mut fixed = DMatrix::zeros(5, 5);
        fixed[(0, 1)] = 1.0;
        fixed[(2, 3)] = 1.0;
        fixed[(4, 0)] = 1.0;
        fixed[(4, 2)] = 1.0;
        let wn = |x: Option<&Parameter>, value: f64| -> Lft {
            x.map_or_else(|| Lft::scalar(value).unwrap(), Lft::parameter)
        };
        let (w1, w2, gain) = (wn(Some(p), 0.0), wn(q, 2.0), wn(r, 1.0));
        // v1' = -w1^2 x1 - 2 z1 w1 v1 + r w1^2 u, likewise v2' with r = 1.
        let mode = |w: &Lft, z: f64, row: usize, g: &Lft| -> Lft {
            let mut at = [0.0; 5];
            at[row] = 1.0;
            let out = e(5, 1, &at);
            let (mut x, mut v, mut u) = ([0.0; 5], [0.0; 5], [0.0; 5]);
            x[row - 1] = -1.0;
            v[row] = -2.0 * z;
            u[4] = 1.0;
            let w2 = (w.clone() * w.clone()).build().unwrap();
            (out.clone() * w2.clone() * e(1, 5, &x)
                + out.clone() * w.clone() * e(1, 5, &v)
                + out * g.clone() * w2 * e(1, 5, &u))
            .build()
            .unwrap()
        };
        let abcd = (Lft::constant(fixed).unwrap()
            + mode(&w1, z1, 1, &gain)
            + mode(&w2, z2, 3, &Lft::scalar(1.0).unwrap()))
        .build()
        .unwrap();
        Lft::with_states(&abcd, 4).unwrap()
    }

    fn norm(s: &StateSpace) -> Result<HinfNorm> {
        s.hinf_norm(None)
    }

    /// One parameter (wn1 in [1, 3] against wn2 = 2): the worst case agrees
    /// with the best of a 10^4-point sweep of wn1 refined by golden section
    /// to 1e-6 relative, and lies inside the box.
    #[test]
    fn one_parameter_agrees_with_a_refined_sweep() {
        let p = Parameter::new("p", 1.5, Range::Interval(1.0, 3.0)).unwrap();
        let lft = two_modes(&p, None, None);
        let at = |x: f64| norm(&lft.eval(&[("p", x)]).unwrap()).unwrap().gain;
        let n = 10_000;
        let grid: Vec<f64> = (0..n)
            .map(|k| 1.0 + 2.0 * k as f64 / (n - 1) as f64)
            .collect();
        let (kbest, _) = grid
            .iter()
            .enumerate()
            .map(|(k, &x)| (k, at(x)))
            .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        let (mut a, mut b) = (grid[kbest.saturating_sub(1)], grid[(kbest + 1).min(n - 1)]);
        let r = (5f64.sqrt() - 1.0) / 2.0;
        while b - a > 1e-12 {
            let (x1, x2) = (b - r * (b - a), a + r * (b - a));
            if at(x1) < at(x2) {
                a = x1;
            } else {
                b = x2;
            }
        }
        let reference = at(0.5 * (a + b));
        let mut calls = 0;
        let w = worst_case(&lft, &norm, &WorstCaseOptions::default(), &mut |_, _| {
            calls += 1
        })
        .unwrap();
        assert!(
            (w.gain - reference).abs() <= 1e-6 * reference,
            "{} vs {reference} at {}",
            w.gain,
            0.5 * (a + b)
        );
        assert!(w.gain <= reference * (1.0 + 1e-10), "a lower bound");
        assert_eq!(w.samples, 256);
        assert_eq!(w.refused, 0);
        assert!(
            w.spread.min <= w.spread.median
                && w.spread.median <= w.spread.max
                && w.spread.max <= w.gain
        );
        assert!(w.nominal_gain <= w.gain && calls > 256);
        // The gain is that of the model at the parameters returned.
        let again = at(w.params[0].1);
        assert_eq!(again, w.gain);
    }

    /// Three parameters (wn1, wn2, the first mode's gain): the worst case
    /// is at least the best of 10^4 random samples (uniform in the
    /// normalised box, another generator than the search's).
    #[test]
    fn three_parameters_beat_ten_thousand_random_samples() {
        use rand::Rng;
        let p = Parameter::new("p", 1.5, Range::Interval(1.0, 3.0)).unwrap();
        let q = Parameter::new("q", 2.0, Range::Interval(1.5, 2.5)).unwrap();
        let r = Parameter::new("r", 1.0, Range::Interval(0.5, 1.5)).unwrap();
        let lft = two_modes(&p, Some(&q), Some(&r));
        assert_eq!(lft.parameters().len(), 3);
        let mut rng = crate::analysis::test_util::rng(99);
        let mut best = 0.0f64;
        for _ in 0..10_000 {
            let d: Vec<f64> = (0..3).map(|_| rng.gen_range(-1.0..=1.0)).collect();
            best = best.max(norm(&lft.eval_normalised(&d).unwrap()).unwrap().gain);
        }
        let w = worst_case(&lft, &norm, &WorstCaseOptions::default(), &mut |_, _| ()).unwrap();
        assert!(w.gain >= best, "{} < {best}", w.gain);
    }

    /// Points whose gain fails are skipped and counted: a gain that refuses
    /// wn1 > 2 refuses about half of the samples, and the worst case lies
    /// in the other half.
    #[test]
    fn refused_points_are_counted_and_skipped() {
        let p = Parameter::new("p", 1.5, Range::Interval(1.0, 3.0)).unwrap();
        let lft = two_modes(&p, None, None);
        let picky = |s: &StateSpace| -> Result<HinfNorm> {
            // wn1^2 is -A[1][0] in these coordinates.
            if -s.a()[(1, 0)] > 4.0 {
                return Err(Error::numerical("test", "refused"));
            }
            s.hinf_norm(None)
        };
        let options = WorstCaseOptions {
            samples: 100,
            ..Default::default()
        };
        let w = worst_case(&lft, &picky, &options, &mut |_, _| ()).unwrap();
        assert_eq!(w.samples, 100);
        assert_eq!(
            w.refused, 50,
            "Latin hypercube: exactly half the strata lie above 2"
        );
        assert!(w.params[0].1 <= 2.0);
    }
}
