//! Channel pairs with no path from the input to the output.
//!
//! A pair `(output i, input j)` is structurally zero when `D_ij = 0` and
//! `C_i A^k B_j = 0` for every `k`: its transfer function is identically
//! zero. Numerically the Markov parameters of a large structural model are
//! useless (they grow as `|A|^k`), and a response evaluated through the
//! whole model is not exactly zero but rounding noise (-300 to -450 dB).
//! The test here is the minimal realisation of the pair (a staircase with
//! a rank tolerance, [`StateSpace::minreal`]): no state left and a gain at
//! the noise level of the model.

use crate::error::Result;
use crate::linsys::{FrequencyResponse, StateSpace};

/// Relative level (to the largest gain of any pair over the frequencies)
/// below which a pair's response is rounding noise.
pub const NOISE_LEVEL: f64 = 1e-9;

/// The pairs of `pairs` (`(output, input)`, indices from 0) whose transfer
/// function is structurally zero: the minimal realisation of the pair has
/// no state, and its largest gain over `response` (the response of `sys`
/// at some frequencies) is below [`NOISE_LEVEL`] times the largest gain of
/// any pair of `sys`. The second condition guards the first: a weak path
/// that the rank tolerance of the minimal realisation would remove still
/// shows in the response, and the pair is kept.
///
/// Errors as [`StateSpace::minreal`].
pub fn structurally_zero(
    sys: &StateSpace,
    response: &FrequencyResponse,
    pairs: &[(usize, usize)],
) -> Result<Vec<(usize, usize)>> {
    let peak = |o: usize, i: usize| {
        response
            .response
            .iter()
            .map(|g| g[(o, i)].norm())
            .fold(0.0f64, f64::max)
    };
    let largest = response
        .response
        .iter()
        .flat_map(|g| g.iter().map(|z| z.norm()))
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max);
    let mut zero = Vec::new();
    for &(o, i) in pairs {
        // Cheap test first: a pair with a visible response has a path.
        if peak(o, i) > NOISE_LEVEL * largest {
            continue;
        }
        let pair = sys.select(&[i], &[o])?;
        if pair.minreal(None)?.system.nx() == 0 {
            zero.push((o, i));
        }
    }
    Ok(zero)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::test_util::{random_stable, random_transform, rng, uniform};
    use nalgebra::DMatrix;

    /// Two random subsystems side by side, mixed by a random change of
    /// coordinates (condition number 10): the cross pairs have no path,
    /// although `C_i A^k B_j` of the mixed model is only zero to rounding.
    /// A third input drives both through a weak gain (1e-6): kept.
    #[test]
    fn cross_pairs_of_a_block_diagonal_model_are_zero() {
        for seed in 0..5u64 {
            let mut r = rng(seed);
            let (n1, n2) = (4, 5);
            let n = n1 + n2;
            let mut a = DMatrix::zeros(n, n);
            a.view_mut((0, 0), (n1, n1))
                .copy_from(&random_stable(&mut r, n1, -0.2));
            a.view_mut((n1, n1), (n2, n2))
                .copy_from(&random_stable(&mut r, n2, -0.1));
            let mut b = DMatrix::zeros(n, 3);
            b.view_mut((0, 0), (n1, 1))
                .copy_from(&uniform(&mut r, n1, 1));
            b.view_mut((n1, 1), (n2, 1))
                .copy_from(&uniform(&mut r, n2, 1));
            b.column_mut(2)
                .copy_from(&(uniform(&mut r, n, 1).column(0) * 1e-6));
            let mut c = DMatrix::zeros(2, n);
            c.view_mut((0, 0), (1, n1))
                .copy_from(&uniform(&mut r, 1, n1));
            c.view_mut((1, n1), (1, n2))
                .copy_from(&uniform(&mut r, 1, n2));
            let (t, t_inv) = random_transform(&mut r, n);
            let s =
                StateSpace::new(&t_inv * a * &t, &t_inv * b, c * &t, DMatrix::zeros(2, 3)).unwrap();
            let w = crate::linsys::logspace(1e-2, 1e2, 50).unwrap();
            let g = s.freqresp(&w).unwrap();
            let all: Vec<(usize, usize)> =
                (0..2).flat_map(|o| (0..3).map(move |i| (o, i))).collect();
            let zero = structurally_zero(&s, &g, &all).unwrap();
            assert_eq!(zero, [(0, 1), (1, 0)], "seed {seed}");
            // The rounding noise of the cross pairs is far below the guard.
            let noise = g
                .response
                .iter()
                .map(|m| m[(0, 1)].norm())
                .fold(0.0, f64::max);
            assert!(noise < 1e-12, "seed {seed}: {noise}");
        }
    }
}
