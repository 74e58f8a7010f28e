//! Evaluation of an LFT at parameter values: the full closure (a plain
//! state-space model), a partial one (substitution), the nominal, and random
//! samples.

use rand::Rng;

use super::model::Lft;
use crate::error::{Error, Result};
use crate::linalg::checked_inverse;
use crate::linsys::interconnect::{close, Connection};
use crate::linsys::StateSpace;

impl Lft {
    /// Normalised value per block for physical values `values` (unlisted
    /// parameters at their nominal). Unknown names and values out of range are errors.
    pub fn normalised(&self, values: &[(&str, f64)]) -> Result<Vec<f64>> {
        for (name, _) in values {
            if !self.blocks.iter().any(|b| b.parameter.name() == *name) {
                return Err(Error::Parameter {
                    name: name.to_string(),
                    reason: format!(
                        "not a parameter of this model (parameters: {})",
                        self.blocks
                            .iter()
                            .map(|b| b.parameter.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                });
            }
        }
        self.blocks
            .iter()
            .map(
                |b| match values.iter().rev().find(|(n, _)| *n == b.parameter.name()) {
                    Some(&(_, v)) => b.parameter.normalise(v),
                    None => Ok(b.parameter.nominal_delta()),
                },
            )
            .collect()
    }

    /// The plain model at physical parameter values (SI, radians for
    /// angles); parameters not listed take their nominal value.
    pub fn eval(&self, values: &[(&str, f64)]) -> Result<StateSpace> {
        let deltas = self.normalised(values)?;
        self.eval_normalised(&deltas)
    }

    /// The plain model at normalised values (one per block, each in `[-1, 1]`).
    pub fn eval_normalised(&self, deltas: &[f64]) -> Result<StateSpace> {
        if deltas.len() != self.blocks.len() {
            return Err(Error::dimension(
                "LFT evaluation",
                format!(
                    "{} values for {} parameters",
                    deltas.len(),
                    self.blocks.len()
                ),
            ));
        }
        check_normalised(self, deltas)?;
        // F_u = [A B1; C1 D11] + [B2; D12] Delta (I - D22 Delta)^-1 [C2 D21]
        let (nu, ny, nw) = (self.nu, self.ny, self.delta_size());
        let s = &self.sys;
        let delta = self.expand(deltas);
        let loop_matrix = self.loop_matrix(deltas);
        let inv = checked_inverse(&loop_matrix)
            .map_err(|cond| self.ill_posed(deltas, "evaluation", cond))?;
        // w = Delta (I - D22 Delta)^-1 (C2 x + D21 u)
        let mut dinv = inv;
        for (i, &di) in delta.iter().enumerate() {
            dinv.row_mut(i).scale_mut(di);
        }
        let c2 = s.c.rows(ny, nw);
        let d21 = s.d.view((ny, 0), (nw, nu));
        let (x_c, x_d) = (&dinv * c2, &dinv * d21);
        let b2 = s.b.columns(nu, nw);
        let d12 = s.d.view((0, nu), (ny, nw));
        let a = &s.a + b2 * &x_c;
        let b = s.b.columns(0, nu) + b2 * &x_d;
        let c = s.c.rows(0, ny) + d12 * &x_c;
        let d = s.d.view((0, 0), (ny, nu)) + d12 * &x_d;
        // Closing the Delta loop keeps the state coordinates, and their names.
        // Finite data can still overflow in Delta (I - D22 Delta)^-1.
        StateSpace::from_parts(a, b, c, d, self.inputs().to_vec(), self.outputs().to_vec())
            .states_named(s.states.clone())
            .units_set(self.input_units().to_vec(), self.output_units().to_vec())
            .finite_result("LFT evaluation")
    }

    /// The nominal model.
    pub fn nominal(&self) -> Result<StateSpace> {
        self.eval_normalised(&self.nominal_deltas())
    }

    /// A random model: each `delta` uniform in `[-1, 1]`. Returns the
    /// physical parameter values drawn and the model.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Result<(Vec<(String, f64)>, StateSpace)> {
        let deltas: Vec<f64> = self
            .blocks
            .iter()
            .map(|_| rng.gen_range(-1.0..=1.0))
            .collect();
        let values = self
            .blocks
            .iter()
            .zip(&deltas)
            .map(|(b, &d)| (b.parameter.name().to_string(), b.parameter.physical(d)))
            .collect();
        Ok((values, self.eval_normalised(&deltas)?))
    }

    /// Fixes the listed parameters at physical values; the others stay in
    /// the Delta block of the smaller LFT returned.
    pub fn substitute(&self, values: &[(&str, f64)]) -> Result<Lft> {
        let deltas = self.normalised(values)?;
        let fixed: Vec<usize> = (0..self.blocks.len())
            .filter(|&i| {
                values
                    .iter()
                    .any(|(n, _)| *n == self.blocks[i].parameter.name())
            })
            .collect();
        let fixed_deltas: Vec<f64> = fixed.iter().map(|&i| deltas[i]).collect();
        self.close_blocks(&fixed, &fixed_deltas)
    }

    /// Closes `w_i = delta_i z_i` for the blocks `which` (normalised values
    /// `deltas`, same order), keeping the other blocks.
    pub(crate) fn close_blocks(&self, which: &[usize], deltas: &[f64]) -> Result<Lft> {
        if deltas.len() != which.len() {
            return Err(Error::dimension(
                "LFT evaluation",
                format!("{} values for {} parameters", deltas.len(), which.len()),
            ));
        }
        if let Some((k, d)) = deltas
            .iter()
            .enumerate()
            .find(|(_, d)| !d.is_finite() || d.abs() > 1.0 + 1e-12)
        {
            let name = self.blocks[which[k]].parameter.name().to_string();
            return Err(Error::Parameter {
                name,
                reason: format!("normalised value {d} is outside [-1, 1]"),
            });
        }
        let mut offsets = Vec::with_capacity(self.blocks.len());
        let mut off = 0;
        for b in &self.blocks {
            offsets.push(off);
            off += b.occurrences;
        }
        let mut conns = Vec::new();
        for (&i, &delta) in which.iter().zip(deltas) {
            for k in offsets[i]..offsets[i] + self.blocks[i].occurrences {
                conns.push(Connection {
                    input: self.nu + k,
                    output: self.ny + k,
                    gain: delta,
                });
            }
        }
        let closed = close(&self.sys, &conns, "LFT evaluation").map_err(|e| match e {
            // The loop closed is I - D22 Delta with the other blocks at 0.
            Error::Singular { cond, .. } => {
                let mut per_block = vec![0.0; self.blocks.len()];
                for (&i, &d) in which.iter().zip(deltas) {
                    per_block[i] = d;
                }
                self.ill_posed(&per_block, "evaluation", cond)
            }
            other => other,
        })?;
        let kept: Vec<usize> = (0..self.blocks.len())
            .filter(|i| !which.contains(i))
            .collect();
        let ins: Vec<usize> = (0..self.nu)
            .chain(kept.iter().flat_map(|&i| {
                self.nu + offsets[i]..self.nu + offsets[i] + self.blocks[i].occurrences
            }))
            .collect();
        let outs: Vec<usize> = (0..self.ny)
            .chain(kept.iter().flat_map(|&i| {
                self.ny + offsets[i]..self.ny + offsets[i] + self.blocks[i].occurrences
            }))
            .collect();
        let blocks = kept.iter().map(|&i| self.blocks[i].clone()).collect();
        let sys = closed
            .select_unchecked(&ins, &outs)
            .finite_result("LFT evaluation")?;
        Ok(Lft {
            sys,
            nu: self.nu,
            ny: self.ny,
            blocks,
            nominal_d: None,
        })
    }
}

fn check_normalised(lft: &Lft, deltas: &[f64]) -> Result<()> {
    match deltas
        .iter()
        .enumerate()
        .find(|(_, d)| !d.is_finite() || d.abs() > 1.0 + 1e-12)
    {
        Some((k, d)) => Err(Error::Parameter {
            name: lft.blocks[k].parameter.name().to_string(),
            reason: format!("normalised value {d} is outside [-1, 1]"),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use crate::lft::{DeltaBlock, Lft, Parameter, Range};
    use crate::{Error, StateSpace};

    /// `y = 1e300 w`, `z = 1e300 u`, `w = delta z`: `y = 1e600 delta u`
    /// overflows wherever `delta != 0` (finite data, an infinite model), and
    /// was returned before with an entry `inf`; at the nominal (`delta = 0`)
    /// the model is `y = 0`.
    #[test]
    fn an_evaluation_that_overflows_is_an_error_naming_the_entry() {
        let p = Parameter::new("p", 1.0, Range::Interval(0.5, 1.5)).unwrap();
        let sys = StateSpace::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 2),
            DMatrix::zeros(2, 0),
            DMatrix::from_row_slice(2, 2, &[0.0, 1e300, 1e300, 0.0]),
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
        assert_eq!(lft.nominal().unwrap().d()[(0, 0)], 0.0);
        for e in [
            lft.eval(&[("p", 1.5)]).unwrap_err(),
            lft.substitute(&[("p", 0.5)]).unwrap_err(),
        ] {
            assert!(matches!(e, Error::Numerical { .. }), "{e}");
            let text = e.to_string();
            assert!(
                text.starts_with("LFT evaluation: the computed model's D[0][0] is ")
                    && text.ends_with("inf: the computation overflowed the range of f64"),
                "{text}"
            );
        }
    }
}
