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

/// One element: `A = [[0,1],[-k/m_C,0]]`, `B = [[0,0],[1/m_C,-1]]`,
/// `C = [[-k/m_C,0],[k,0]]`, `D = [[1/m_C,0],[0,-m_P]]`; states named
/// locally `delta`, `delta_dot`.
pub fn spring_mass(block: &str, data: &SpringMassData) -> Result<Lft> {
    check_positive(block, "stiffness", &data.stiffness)?;
    check_positive(block, "parent mass", &data.mass_parent)?;
    check_positive(block, "child mass", &data.mass_child)?;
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
