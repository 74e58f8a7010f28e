//! Pole migration along a one-parameter grid: the poles at each grid value,
//! tracked continuously from one value to the next, and each mode's natural
//! frequency and damping ratio against the parameter.
//!
//! A mode is a complex pair (held by its member of positive imaginary
//! part, so that the pair stays together) or a real pole. From one grid
//! value to the next, each mode's pole is predicted by linear extrapolation
//! of its last two positions, and the predicted poles are matched to the
//! new ones by an optimal assignment (the Hungarian method, total distance
//! minimal, each new pole used once). Two modes whose frequencies cross
//! move along straight-ish lines through each other: the predictor keeps
//! each on its line where the nearest pole alone would swap them. When a
//! pair splits into two real poles (or two merge), the count changes: the
//! unmatched tracks end and the new poles start tracks of their own.

use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::lft::Lft;

use super::poles::ZERO_POLE_TOLERANCE;

/// Relative size of the imaginary part (to `|s|`) below which a pole is
/// taken as real: the two poles of a real double root come out of the
/// eigenvalue iteration as a pair `+- O(sqrt(eps)) |s|` apart.
const REAL_POLE_TOLERANCE: f64 = 1e-7;

/// One mode tracked along the grid; entries are `None` at the grid values
/// where the mode does not exist (a track that starts or ends inside the
/// grid).
#[derive(Debug, Clone, PartialEq)]
pub struct ModeTrack {
    /// The pole (1/s), imaginary part `>= 0`, per grid value.
    pub poles: Vec<Option<Complex64>>,
    /// Natural frequency `|s|` (rad/s) per grid value.
    pub wn: Vec<Option<f64>>,
    /// Damping ratio `-re / |s|` per grid value (`None` too at the origin).
    pub zeta: Vec<Option<f64>>,
}

/// Poles tracked along a grid of one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct PoleMigration {
    /// The parameter.
    pub parameter: String,
    /// Its grid values (physical, rad for an angle).
    pub values: Vec<f64>,
    /// One track per mode, in order of natural frequency at the first grid
    /// value where it exists.
    pub modes: Vec<ModeTrack>,
}

/// The modes of one pole set: the members with `im > 0` of the complex
/// pairs, and the real poles (imaginary part set to 0); a pole within
/// `zero` of the origin is the origin.
fn modes_of(poles: &[Complex64], zero: f64) -> Vec<Complex64> {
    poles
        .iter()
        .filter_map(|&s| {
            if s.norm() <= zero {
                Some(Complex64::new(0.0, 0.0))
            } else if s.im.abs() <= REAL_POLE_TOLERANCE * s.norm() {
                Some(Complex64::new(s.re, 0.0))
            } else if s.im > 0.0 {
                Some(s)
            } else {
                None
            }
        })
        .collect()
}

/// Tracks the poles `poles[k]` (all eigenvalues at grid value `values[k]`,
/// 1/s) along the grid. `zero` is the modulus below which a pole is the
/// origin (as [`StateSpace::damp`](crate::StateSpace::damp) judges it).
/// Errors if the lengths differ or a pole is not finite.
pub fn track_poles(values: &[f64], poles: &[Vec<Complex64>], zero: f64) -> Result<Vec<ModeTrack>> {
    if values.len() != poles.len() {
        return Err(Error::dimension(
            "pole migration",
            format!("{} grid values for {} pole sets", values.len(), poles.len()),
        ));
    }
    if let Some((k, s)) = poles.iter().enumerate().find_map(|(k, set)| {
        set.iter()
            .find(|s| !(s.re.is_finite() && s.im.is_finite()))
            .map(|s| (k, s))
    }) {
        return Err(Error::numerical(
            "pole migration",
            format!("the pole {s} at grid value {} is not finite", values[k]),
        ));
    }
    let n = values.len();
    // Per track: its pole per grid value.
    let mut tracks: Vec<Vec<Option<Complex64>>> = Vec::new();
    for (k, set) in poles.iter().enumerate() {
        let modes = modes_of(set, zero);
        // Live tracks: those with a pole at k - 1, and their prediction.
        let live: Vec<(usize, Complex64)> = if k == 0 {
            Vec::new()
        } else {
            tracks
                .iter()
                .enumerate()
                .filter_map(|(t, track)| {
                    let last = track[k - 1]?;
                    let pred = match (k >= 2).then(|| track[k - 2]).flatten() {
                        Some(before) if values[k - 1] != values[k - 2] => {
                            let r = (values[k] - values[k - 1]) / (values[k - 1] - values[k - 2]);
                            last + (last - before) * r
                        }
                        _ => last,
                    };
                    Some((t, pred))
                })
                .collect()
        };
        let cost: Vec<Vec<f64>> = live
            .iter()
            .map(|(_, p)| modes.iter().map(|q| (p - q).norm()).collect())
            .collect();
        let matched = assignment(&cost, live.len(), modes.len());
        let mut used = vec![false; modes.len()];
        for (row, col) in matched.iter().enumerate() {
            if let Some(j) = *col {
                tracks[live[row].0][k] = Some(modes[j]);
                used[j] = true;
            }
        }
        // New tracks, in order of frequency.
        let mut fresh: Vec<Complex64> = modes
            .iter()
            .zip(&used)
            .filter(|(_, u)| !**u)
            .map(|(s, _)| *s)
            .collect();
        fresh.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
        for s in fresh {
            let mut track = vec![None; n];
            track[k] = Some(s);
            tracks.push(track);
        }
    }
    Ok(tracks
        .into_iter()
        .map(|poles| ModeTrack {
            wn: poles.iter().map(|s| s.map(|s| s.norm())).collect(),
            zeta: poles
                .iter()
                .map(|s| s.filter(|s| s.norm() > 0.0).map(|s| -s.re / s.norm()))
                .collect(),
            poles,
        })
        .collect())
}

/// Minimum-cost assignment of `rows` to `cols` (`cost[r][c]`, finite): each
/// row gets at most one column, each column at most one row, and
/// `min(rows, cols)` pairs are made with the least total cost. Returns the
/// column of each row. The Hungarian method with potentials, `O(n^2 m)`.
fn assignment(cost: &[Vec<f64>], rows: usize, cols: usize) -> Vec<Option<usize>> {
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    if rows > cols {
        // Transpose: assign columns to rows, then invert.
        let t: Vec<Vec<f64>> = (0..cols)
            .map(|c| (0..rows).map(|r| cost[r][c]).collect())
            .collect();
        let by_col = assignment(&t, cols, rows);
        let mut out = vec![None; rows];
        for (c, r) in by_col.iter().enumerate() {
            if let Some(r) = *r {
                out[r] = Some(c);
            }
        }
        return out;
    }
    // rows <= cols. 1-based arrays with a virtual column 0 (e-maxx form).
    let (n, m) = (rows, cols);
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut p = vec![0usize; m + 1]; // p[j]: row matched to column j
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; m + 1];
        let mut done = vec![false; m + 1];
        loop {
            done[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if !done[j] {
                    let cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            if j1 == 0 {
                // Only with non-finite costs, which the caller excludes.
                break;
            }
            for j in 0..=m {
                if done[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![None; n];
    for j in 1..=m {
        if p[j] != 0 {
            out[p[j] - 1] = Some(j - 1);
        }
    }
    out
}

impl Lft {
    /// The poles along a grid of the parameter `name` (physical values,
    /// rad for an angle; the other parameters nominal), tracked mode by
    /// mode ([`track_poles`]). Errors if `name` is not a parameter, a value
    /// is out of its range, or the model cannot be evaluated at a grid
    /// value (the error names the value).
    pub fn pole_migration(&self, name: &str, values: &[f64]) -> Result<PoleMigration> {
        let mut sets = Vec::with_capacity(values.len());
        let mut zero = 0.0f64;
        for &x in values {
            let at = |e: Error| {
                Error::numerical(format!("pole migration at {name} = {x}"), e.to_string())
            };
            let sys = self.eval(&[(name, x)]).map_err(|e| match e {
                Error::Parameter { .. } | Error::OutOfRange { .. } => e,
                e => at(e),
            })?;
            zero = zero.max(ZERO_POLE_TOLERANCE * sys.a().amax());
            sets.push(sys.poles().map_err(at)?);
        }
        Ok(PoleMigration {
            parameter: name.to_string(),
            values: values.to_vec(),
            modes: track_poles(values, &sets, zero)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use super::*;
    use crate::lft::{Parameter, Range};

    /// The Hungarian method against all permutations of random 5x5 and
    /// 4x6 cost matrices.
    #[test]
    fn assignment_is_optimal() {
        let mut rng = crate::analysis::test_util::rng(5);
        for (rows, cols) in [(5, 5), (4, 6), (6, 4)] {
            for _ in 0..20 {
                let c = crate::analysis::test_util::uniform(&mut rng, rows, cols);
                let cost: Vec<Vec<f64>> = (0..rows)
                    .map(|r| (0..cols).map(|j| c[(r, j)].abs()).collect())
                    .collect();
                let a = assignment(&cost, rows, cols);
                let total: f64 = a
                    .iter()
                    .enumerate()
                    .filter_map(|(r, j)| j.map(|j| cost[r][j]))
                    .sum();
                assert_eq!(a.iter().flatten().count(), rows.min(cols));
                let best = best_by_enumeration(&cost, rows, cols);
                assert!((total - best).abs() < 1e-12, "{total} vs {best}");
            }
        }
    }

    fn best_by_enumeration(cost: &[Vec<f64>], rows: usize, cols: usize) -> f64 {
        fn go(cost: &[Vec<f64>], r: usize, used: &mut Vec<bool>, left: usize) -> f64 {
            if r == cost.len() {
                return if left == 0 { 0.0 } else { f64::INFINITY };
            }
            // Row r unmatched (only when rows > cols), or matched to a free column.
            let mut best = if cost.len() - r > left {
                go(cost, r + 1, used, left)
            } else {
                f64::INFINITY
            };
            for j in 0..used.len() {
                if !used[j] && left > 0 {
                    used[j] = true;
                    best = best.min(cost[r][j] + go(cost, r + 1, used, left - 1));
                    used[j] = false;
                }
            }
            best
        }
        go(cost, 0, &mut vec![false; cols], rows.min(cols))
    }

    /// Two oscillators of damping 0.02, one at 1 rad/s, the other at `p`
    /// rad/s with `p` swept through 1 in steps of 0.1: at p = 1 their poles
    /// coincide, and the nearest pole alone cannot tell the tracks apart on
    /// the next step (both are at the same place). Each track keeps its own
    /// oscillator: one stays at wn = 1, the other follows wn = p, both at
    /// zeta = 0.02 (closed forms, 1e-9: a double pole at p = 1).
    #[test]
    fn crossing_modes_do_not_swap() {
        let p = Parameter::new("p", 1.0, Range::Interval(0.4, 1.6)).unwrap();
        let e = |rows: usize, cols: usize, entries: &[f64]| {
            Lft::constant(DMatrix::from_row_slice(rows, cols, entries)).unwrap()
        };
        let (z1, z2) = (0.02, 0.02);
        // [x1; v1; x2; v2; u] -> [xd (4); y]
        let mut fixed = DMatrix::zeros(5, 5);
        fixed[(0, 1)] = 1.0;
        fixed[(1, 0)] = -1.0;
        fixed[(1, 1)] = -2.0 * z1;
        fixed[(1, 4)] = 1.0;
        fixed[(2, 3)] = 1.0;
        fixed[(3, 4)] = 1.0;
        fixed[(4, 0)] = 1.0;
        fixed[(4, 2)] = 1.0;
        let lp = Lft::parameter(&p);
        // v2' = -p^2 x2 - 2 z2 p v2 + u
        let row = e(5, 1, &[0., 0., 0., 1., 0.]);
        let stiff = (row.clone() * lp.clone() * lp.clone() * e(1, 5, &[0., 0., -1., 0., 0.]))
            .build()
            .unwrap();
        let damp = (row * lp * e(1, 5, &[0., 0., 0., -2.0 * z2, 0.]))
            .build()
            .unwrap();
        let abcd = (Lft::constant(fixed).unwrap() + stiff + damp)
            .build()
            .unwrap();
        let lft = Lft::with_states(&abcd, 4).unwrap();
        let values: Vec<f64> = (0..=12).map(|k| 0.4 + 0.1 * k as f64).collect();
        let m = lft.pole_migration("p", &values).unwrap();
        assert_eq!(m.modes.len(), 2);
        // At p = 0.4 the moving oscillator is the slower: track 0.
        let (moving, fixed_mode) = (&m.modes[0], &m.modes[1]);
        for (k, &x) in values.iter().enumerate() {
            let (wn, zeta) = (fixed_mode.wn[k].unwrap(), fixed_mode.zeta[k].unwrap());
            assert!(
                (wn - 1.0).abs() < 1e-9 && (zeta - z1).abs() < 1e-9,
                "{x}: {wn} {zeta}"
            );
            let (wn, zeta) = (moving.wn[k].unwrap(), moving.zeta[k].unwrap());
            assert!(
                (wn - x).abs() < 1e-9 * x && (zeta - z2).abs() < 1e-9,
                "{x}: {wn} {zeta}"
            );
        }
        let e = lft.pole_migration("p", &[0.3]).unwrap_err();
        assert!(matches!(e, Error::OutOfRange { .. }), "{e}");
    }

    /// A real double pole that splits into a complex pair: one real track
    /// carries on as the pair, the other ends; the count of tracks is the
    /// largest count of modes plus the ended ones.
    #[test]
    fn a_pair_that_turns_real_ends_a_track() {
        let values = [0.0, 1.0, 2.0];
        let sets = vec![
            vec![Complex64::new(-2.0, 0.0), Complex64::new(-3.0, 0.0)],
            vec![Complex64::new(-2.5, 0.1), Complex64::new(-2.5, -0.1)],
            vec![Complex64::new(-2.5, 0.5), Complex64::new(-2.5, -0.5)],
        ];
        let t = track_poles(&values, &sets, 0.0).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.iter().filter(|m| m.poles[2].is_some()).count(), 1);
        assert!(t.iter().all(|m| m.poles[0].is_some()));
    }
}
