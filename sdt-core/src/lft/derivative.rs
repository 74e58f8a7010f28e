//! Exact derivatives of an LFT's closed model with respect to its
//! parameters: the sensitivities of `A`, `B`, `C`, `D` that on-board
//! parameter estimation (an extended Kalman filter on a joint angle or a
//! mass) linearises with.
//!
//! With `M = [[M11, M12], [M21, M22]]` the constant matrix of the LFT
//! (rows `[xd; y | z]`, columns `[x; u | w]`, so `M11 = [A0 B0; C0 D0]`,
//! `M12 = [B2; D12]`, `M21 = [C2 D21]`, `M22 = D22`) and
//! `F(Delta) = M11 + M12 Delta (I - M22 Delta)^-1 M21 = [A B; C D]`,
//!
//! `dF / d delta_k = L E_k R`, with `R = (I - M22 Delta)^-1 M21`,
//! `L = M12 (I - Delta M22)^-1 = M12 + M12 Delta (I - M22 Delta)^-1 M22`
//!
//! and `E_k` the indicator of block `k`'s occurrences (a sum of outer
//! products, one per occurrence). One LU of `P = I - M22 Delta` gives `R`
//! (one solve) and `Z = M12 Delta P^-1` (one transposed solve,
//! `Z^T = P^-T Delta M12^T`), and `L = M12 + Z M22`. The chain rule
//! through the normalisation gives the derivative per physical unit:
//! `d delta_k / d p_k = 1 / half_width` for an ordinary parameter and
//! `(1 + tan^2(theta / 4)) / (4 half_width)` per radian for an angle (its
//! LFT variable is `tan(theta / 4)`, see [`Parameter`]).

use nalgebra::DMatrix;

use super::model::Lft;
use super::param::Parameter;
use crate::error::Result;
use crate::linsys::StateSpace;
use crate::runtime::lu;

/// `d delta / d value` of parameter `p` at the physical `value` (SI, rad
/// for an angle), the value clamped to the range as
/// [`Parameter::normalise`] does: `v'(value) / half_width` with `v` the
/// LFT variable (`v' = 1`, or `(1 + tan^2(value / 4)) / 4` for an angle).
pub(crate) fn delta_rate(p: &Parameter, value: f64) -> f64 {
    let value = value.clamp(p.lo(), p.hi());
    let slope = if p.is_angle() {
        let t = (value / 4.0).tan();
        0.25 * (1.0 + t * t)
    } else {
        1.0
    };
    slope / p.half_width()
}

impl Lft {
    /// The plain model at physical parameter values (SI, radians for
    /// angles; unlisted parameters at their nominal), as [`eval`](Self::eval),
    /// and its exact derivatives with respect to each parameter, one per
    /// block in block order ([`blocks`](Self::blocks)): `A`, `B`, `C`, `D`
    /// of each are `dA / dp`, ... in the model's units per unit of the
    /// parameter (per radian for an angle). The derivatives keep the
    /// channel and state names; their channel units are left unknown (a
    /// derivative is not a model in the channels' units). Errors as
    /// [`eval`](Self::eval): unknown names, values out of range, an
    /// ill-posed point.
    pub fn eval_with_sensitivities(
        &self,
        values: &[(&str, f64)],
    ) -> Result<(StateSpace, Vec<StateSpace>)> {
        let deltas = self.normalised(values)?;
        let rates: Vec<f64> = self
            .blocks
            .iter()
            .map(|b| {
                let name = b.parameter.name();
                let value = values
                    .iter()
                    .rev()
                    .find(|(n, _)| *n == name)
                    .map_or(b.parameter.nominal(), |&(_, v)| v);
                delta_rate(&b.parameter, value)
            })
            .collect();
        let (sys, per_delta) = self.eval_normalised_with_sensitivities(&deltas)?;
        let scaled = per_delta
            .into_iter()
            .zip(&rates)
            .map(|(d, &rate)| scale(d, rate))
            .collect::<Result<Vec<_>>>()?;
        Ok((sys, scaled))
    }

    /// The plain model at normalised values (one per block, each in
    /// `[-1, 1]`), as [`eval_normalised`](Self::eval_normalised), and its
    /// derivatives with respect to each normalised `delta_k` (block
    /// order): `dF / d delta_k = L E_k R` (see the module documentation).
    pub fn eval_normalised_with_sensitivities(
        &self,
        deltas: &[f64],
    ) -> Result<(StateSpace, Vec<StateSpace>)> {
        // The model itself, and every check of an evaluation (count, range,
        // ill-posedness, overflow), exactly as `eval`.
        let sys = self.eval_normalised(deltas)?;
        let (nx, nu, ny, nw) = (self.nx(), self.nu, self.ny, self.delta_size());
        let (n1, n2) = (nx + ny, nx + nu);
        if nw == 0 {
            let zeros = self.blocks.iter().map(|_| zero_derivative(&sys)).collect();
            return Ok((sys, zeros));
        }
        let m = self.m();
        let delta = self.expand(deltas);
        // P = I - M22 Delta, row-major for the runtime's LU.
        let mut factors: Vec<f64> = (0..nw * nw)
            .map(|e| {
                let (i, j) = (e / nw, e % nw);
                f64::from(u8::from(i == j)) - m[(n1 + i, n2 + j)] * delta[j]
            })
            .collect();
        let mut piv = vec![0usize; nw];
        if !lu::lu_factor(&mut factors, nw, &mut piv).is_ok() {
            // `eval` inverted P; a zero pivot now is the same singularity.
            return Err(self.ill_posed(deltas, "sensitivity", f64::INFINITY));
        }
        // R = P^-1 M21 (nw x n2).
        let mut r: Vec<f64> = (0..nw * n2).map(|e| m[(n1 + e / n2, e % n2)]).collect();
        lu::lu_solve_factored(&factors, nw, &piv, &mut r, n2);
        // Z^T = P^-T Delta M12^T (nw x n1).
        let mut zt: Vec<f64> = (0..nw * n1)
            .map(|e| {
                let (j, row) = (e / n1, e % n1);
                delta[j] * m[(row, n2 + j)]
            })
            .collect();
        lu::lu_solve_transposed_factored(&factors, nw, &piv, &mut zt, n1);
        let r = DMatrix::from_row_slice(nw, n2, &r);
        let zt = DMatrix::from_row_slice(nw, n1, &zt);
        // L = M12 + Z M22 (n1 x nw).
        let m12 = m.view((0, n2), (n1, nw));
        let m22 = m.view((n1, n2), (nw, nw));
        let l = m12 + zt.transpose() * m22;
        let mut out = Vec::with_capacity(self.blocks.len());
        let mut off = 0;
        for b in &self.blocks {
            // A block of no occurrence (possible in a hand-built LFT) has
            // a zero product here, as it should.
            let k = b.occurrences;
            let df = l.columns(off, k) * r.rows(off, k);
            off += k;
            out.push(derivative_model(&sys, df, nx).finite_result("LFT sensitivity")?);
        }
        Ok((sys, out))
    }
}

/// The derivative `[dA dB; dC dD] = df` as a state space with the names of `sys`.
fn derivative_model(sys: &StateSpace, df: DMatrix<f64>, nx: usize) -> StateSpace {
    let (n1, n2) = df.shape();
    let (ny, nu) = (n1 - nx, n2 - nx);
    StateSpace::from_parts(
        df.view((0, 0), (nx, nx)).clone_owned(),
        df.view((0, nx), (nx, nu)).clone_owned(),
        df.view((nx, 0), (ny, nx)).clone_owned(),
        df.view((nx, nx), (ny, nu)).clone_owned(),
        sys.inputs().to_vec(),
        sys.outputs().to_vec(),
    )
    .states_named(sys.state_names().to_vec())
}

/// `d` times `factor` (the chain rule through the normalisation).
fn scale(d: StateSpace, factor: f64) -> Result<StateSpace> {
    let names = d.state_names().to_vec();
    StateSpace::from_parts(
        d.a() * factor,
        d.b() * factor,
        d.c() * factor,
        d.d() * factor,
        d.inputs().to_vec(),
        d.outputs().to_vec(),
    )
    .states_named(names)
    .finite_result("LFT sensitivity")
}

/// A zero derivative of the shape of `sys`: a parameter the model does not
/// depend on.
pub(crate) fn zero_derivative(sys: &StateSpace) -> StateSpace {
    derivative_model(
        sys,
        DMatrix::zeros(sys.nx() + sys.ny(), sys.nx() + sys.nu()),
        sys.nx(),
    )
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    use super::*;
    use crate::lft::{DeltaBlock, Range};

    fn random(rng: &mut StdRng, rows: usize, cols: usize, scale: f64) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| scale * rng.gen_range(-1.0..1.0))
    }

    /// 3 states, 2 inputs, 2 outputs; a mass-like parameter (2
    /// occurrences) and an angle (3 occurrences), `D22` dense and of norm
    /// about 0.6, so that the loop couples every occurrence.
    fn lft(seed: u64) -> Lft {
        let mut rng = StdRng::seed_from_u64(seed);
        let (nx, nu, ny, nw) = (3, 2, 2, 5);
        let mut d = random(&mut rng, ny + nw, nu + nw, 1.0);
        let d22 = random(&mut rng, nw, nw, 0.25);
        d.view_mut((ny, nu), (nw, nw)).copy_from(&d22);
        let sys = StateSpace::new(
            random(&mut rng, nx, nx, 1.0),
            random(&mut rng, nx, nu + nw, 1.0),
            random(&mut rng, ny + nw, nx, 1.0),
            d,
        )
        .unwrap();
        let m = Parameter::new("m", 900.0, Range::Interval(700.0, 1200.0)).unwrap();
        let pi = std::f64::consts::PI;
        let theta = Parameter::angle("theta", 0.2, Range::Interval(-pi, pi)).unwrap();
        Lft::from_augmented(
            sys,
            nu,
            ny,
            vec![
                DeltaBlock {
                    parameter: m,
                    occurrences: 2,
                },
                DeltaBlock {
                    parameter: theta,
                    occurrences: 3,
                },
            ],
        )
        .unwrap()
    }

    fn stacked(s: &StateSpace) -> DMatrix<f64> {
        let (nx, nu, ny) = (s.nx(), s.nu(), s.ny());
        let mut m = DMatrix::zeros(nx + ny, nx + nu);
        m.view_mut((0, 0), (nx, nx)).copy_from(s.a());
        m.view_mut((0, nx), (nx, nu)).copy_from(s.b());
        m.view_mut((nx, 0), (ny, nx)).copy_from(s.c());
        m.view_mut((nx, nx), (ny, nu)).copy_from(s.d());
        m
    }

    /// Against central differences of `eval` with steps of 1e-5 of the
    /// range (kg) and 1e-5 rad: truncation error about `h^2 |F'''|`, far
    /// below the 1e-6 relative asked.
    #[test]
    fn derivatives_match_central_differences() {
        for seed in 0..6 {
            let lft = lft(seed);
            for &(m, theta) in &[(900.0, 0.2), (750.0, -2.5), (1150.0, 3.0)] {
                let values = [("m", m), ("theta", theta)];
                let (sys, ds) = lft.eval_with_sensitivities(&values).unwrap();
                assert_eq!(sys, lft.eval(&values).unwrap());
                assert_eq!(ds.len(), 2);
                for (k, (name, h)) in [("m", 5e-3), ("theta", 1e-5)].into_iter().enumerate() {
                    let at = |x: f64| {
                        let v: Vec<(&str, f64)> = values
                            .iter()
                            .map(|&(n, v)| (n, if n == name { v + x } else { v }))
                            .collect();
                        stacked(&lft.eval(&v).unwrap())
                    };
                    let fd = (at(h) - at(-h)) / (2.0 * h);
                    let exact = stacked(&ds[k]);
                    let err = (&exact - &fd).norm() / exact.norm();
                    assert!(err < 1e-6, "seed {seed} {name} at ({m}, {theta}): {err:e}");
                }
            }
        }
    }

    /// The chain rule: per physical unit is per normalised unit times
    /// `d delta / d p`; for the angle `(1 + tan^2(theta / 4)) / (4 hw)`.
    #[test]
    fn physical_derivatives_are_normalised_ones_times_the_rate() {
        let lft = lft(3);
        let values = [("m", 1000.0), ("theta", 1.1)];
        let deltas = lft.normalised(&values).unwrap();
        let (_, per_delta) = lft.eval_normalised_with_sensitivities(&deltas).unwrap();
        let (_, per_unit) = lft.eval_with_sensitivities(&values).unwrap();
        let theta = lft.blocks()[1].parameter.clone();
        let t = (1.1f64 / 4.0).tan();
        let rate = (1.0 + t * t) / (4.0 * theta.half_width());
        assert!((delta_rate(&theta, 1.1) - rate).abs() < 1e-15 * rate);
        let m = &lft.blocks()[0].parameter;
        assert_eq!(delta_rate(m, 1000.0), 1.0 / 250.0);
        let diff = stacked(&per_unit[1]) - stacked(&per_delta[1]) * rate;
        assert!(diff.norm() <= 1e-14 * stacked(&per_unit[1]).norm());
        assert_eq!(per_unit[0].inputs(), lft.inputs());
    }

    /// A static LFT `y = (1 / (1 - delta)) u` (D22 = 1): singular at
    /// `delta = 1`; the sensitivity gives eval's error there, and
    /// `d/d delta (1 / (1 - delta)) = 1 / (1 - delta)^2` elsewhere.
    #[test]
    fn ill_posed_points_give_the_error_of_eval() {
        let p = Parameter::new("k", 0.0, Range::Interval(-1.0, 1.0)).unwrap();
        let sys = StateSpace::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 2),
            DMatrix::zeros(2, 0),
            DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]),
        )
        .unwrap();
        let lft = Lft::from_augmented(
            sys,
            1,
            1,
            vec![DeltaBlock {
                parameter: p,
                occurrences: 1,
            }],
        )
        .unwrap();
        let (sys, ds) = lft.eval_with_sensitivities(&[("k", 0.5)]).unwrap();
        assert!((sys.d()[(0, 0)] - 2.0).abs() < 1e-15);
        assert!((ds[0].d()[(0, 0)] - 4.0).abs() < 1e-14);
        let e = lft.eval_with_sensitivities(&[("k", 1.0)]).unwrap_err();
        assert_eq!(
            e.to_string(),
            lft.eval(&[("k", 1.0)]).unwrap_err().to_string()
        );
        assert!(lft.eval_with_sensitivities(&[("q", 0.0)]).is_err());
        assert!(lft.eval_with_sensitivities(&[("k", 2.0)]).is_err());
    }

    /// No parameters: the model and no derivative.
    #[test]
    fn a_constant_model_has_no_derivative() {
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, -1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let lft = Lft::from(sys.clone());
        let (got, ds) = lft.eval_with_sensitivities(&[]).unwrap();
        assert_eq!((got.a(), ds.len()), (sys.a(), 0));
    }
}
