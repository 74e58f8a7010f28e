//! The 1-D spring-mass TITOP element of BLOCKS.md section 5 and chains of it.
//!
//! A mass `m_P` at the parent point `P`, a spring `k`, a mass `m_C` at the
//! child point `C`; `delta` is the elongation. Inputs `[F_C; a_P]` (force
//! applied by the child on the element, N; acceleration of `P`, m/s^2),
//! outputs `[a_C; F_P]` (acceleration of `C`; force the element applies on
//! its parent), state `[delta; deltad]`:
//! `deltadd = (F_C - k delta) / m_C - a_P`, `a_C = (F_C - k delta) / m_C`,
//! `F_P = k delta - m_P a_P`.
//!
//! The spring force `s = k delta` and the child's acceleration
//! `r = (F_C - s) / m_C` are computed once each, so `k`, `m_C` and `m_P`
//! occur once per element.
//!
//! Channel names (1-D ports): `block.C.F`, `block.P.a` in; `block.C.a`,
//! `block.P.F` out.

use nalgebra::DMatrix;

use super::{block_error, check_positive, Value};
use crate::error::Result;
use crate::lft::Lft;

/// Data of one spring-mass element.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringMassData {
    /// Spring stiffness `k`, N/m.
    pub stiffness: Value,
    /// Mass `m_P` at the parent point, kg.
    pub mass_parent: Value,
    /// Mass `m_C` at the child point, kg.
    pub mass_child: Value,
}

impl SpringMassData {
    /// Checks the data of block `block`: stiffness and both masses positive
    /// over their ranges.
    pub(crate) fn validate(&self, block: &str) -> Result<()> {
        check_positive(block, "stiffness", &self.stiffness)?;
        check_positive(block, "parent mass", &self.mass_parent)?;
        check_positive(block, "child mass", &self.mass_child)
    }
}

/// One element: `A = [[0,1],[-k/m_C,0]]`, `B = [[0,0],[1/m_C,-1]]`,
/// `C = [[-k/m_C,0],[k,0]]`, `D = [[1/m_C,0],[0,-m_P]]`; states named
/// locally `delta`, `delta_dot`.
pub fn spring_mass(block: &str, data: &SpringMassData) -> Result<Lft> {
    data.validate(block)?;
    let c = |rows: usize, cols: usize, entries: &[f64]| {
        Lft::constant(DMatrix::from_row_slice(rows, cols, entries))
    };
    // [delta, deltad, F_C, a_P] -> [deltad, F_C, a_P, s = k delta]
    let pass = c(3, 4, &[0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.])?;
    let spring = (data.stiffness.to_lft()? * c(1, 4, &[1., 0., 0., 0.])?).build()?;
    let stage1 = pass.stack_outputs(&spring)?;
    // -> [deltad, a_P, s, r = (F_C - s) / m_C]
    let pass = c(3, 4, &[1., 0., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.])?;
    let inv_child = (1.0 / data.mass_child.to_lft()?).build()?;
    let child = (inv_child * c(1, 4, &[0., 1., 0., -1.])?).build()?;
    let stage2 = pass.stack_outputs(&child)?;
    // -> [xd_1 = deltad, xd_2 = r - a_P, a_C = r, F_P = s - m_P a_P]
    let fixed = c(
        4,
        4,
        &[
            1., 0., 0., 0., //
            0., -1., 0., 1., //
            0., 0., 0., 1., //
            0., 0., 1., 0.,
        ],
    )?;
    let inertial =
        (c(4, 1, &[0., 0., 0., 1.])? * data.mass_parent.to_lft()? * c(1, 4, &[0., -1., 0., 0.])?)
            .build()?;
    let stage3 = (fixed + inertial).build()?;
    let abcd = (stage3 * stage2 * stage1).build()?;
    let model = Lft::with_states(&abcd, 2)?
        .renamed(names(block, "C.F", "P.a"), names(block, "C.a", "P.F"))?
        .with_state_names(vec!["delta".into(), "delta_dot".into()])?;
    Ok(model.reduce(None)?.model)
}

/// A chain of elements, element `i`'s child port driving element `i + 1`'s
/// parent port (`a_P^{i+1} = a_C^i`, `F_C^i = F_P^{i+1}`) by star products.
/// Channels `[F_C (last); a_P (first)] -> [a_C (last); F_P (first)]`, named
/// as one element's; `2 N` states, element by element from the last, named
/// locally `delta{i}`, `delta{i}_dot` for element `i`.
/// Element `i` (from 1) is built as block `block.e{i}`.
pub fn spring_mass_chain(block: &str, elements: &[SpringMassData]) -> Result<Lft> {
    if elements.is_empty() {
        return Err(block_error(block, "a chain needs at least one element"));
    }
    let element = |i: usize, data: &SpringMassData| -> Result<Lft> {
        spring_mass(&format!("{block}.e{i}"), data)?
            .with_state_names(vec![format!("delta{i}"), format!("delta{i}_dot")])
    };
    let mut chain = element(1, &elements[0])?;
    for (i, data) in elements.iter().enumerate().skip(1) {
        let next = element(i + 1, data)?;
        // next's F_P (last output) -> chain's F_C (first input);
        // chain's a_C (first output) -> next's a_P (last input).
        chain = next.star(&chain, 1, 1)?;
    }
    let chain = chain.renamed(names(block, "C.F", "P.a"), names(block, "C.a", "P.F"))?;
    Ok(chain.reduce(None)?.model)
}

fn names(block: &str, first: &str, second: &str) -> Vec<String> {
    vec![format!("{block}.{first}"), format!("{block}.{second}")]
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    /// With the base held (`a_P = 0`) the element is a mass `m_C` on a
    /// spring `k` driven by `F_C`: `x = F_C / (k - m_C w^2)`, so
    /// `a_C / F_C = -w^2 / (k - m_C w^2)` and the base feels
    /// `F_P / F_C = k / (k - m_C w^2)`. Shaking the base with `F_C = 0`
    /// gives `F_P / a_P = -m_P - k m_C / (k - m_C w^2)`: the whole mass
    /// `-(m_P + m_C)` at zero frequency. Poles `+-j sqrt(k / m_C)`.
    #[test]
    fn element_is_the_mass_on_a_spring() {
        let (k, m_p, m_c) = (250.0, 1.5, 2.5);
        let data = SpringMassData {
            stiffness: k.into(),
            mass_parent: m_p.into(),
            mass_child: m_c.into(),
        };
        let ss = spring_mass("e", &data).unwrap().nominal().unwrap();
        for w in [0.0, 3.0, 20.0] {
            let g = ss.freqresp(&[w]).unwrap().response[0].clone();
            let den = Complex64::new(k - m_c * w * w, 0.0);
            let cases = [
                (g[(0, 0)], -w * w / den),
                (g[(1, 0)], k / den),
                (g[(1, 1)], -m_p - k * m_c / den),
            ];
            for (got, expected) in cases {
                assert!(
                    (got - expected).norm() < 1e-12 * expected.norm().max(1.0),
                    "w = {w}"
                );
            }
        }
        let wn = (k / m_c).sqrt();
        let mut poles = ss.poles().unwrap();
        poles.sort_by(|a, b| a.im.total_cmp(&b.im));
        assert!((poles[0] - Complex64::new(0.0, -wn)).norm() < 1e-12 * wn);
        assert!((poles[1] - Complex64::new(0.0, wn)).norm() < 1e-12 * wn);
    }
}
