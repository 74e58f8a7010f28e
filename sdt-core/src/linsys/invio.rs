//! Channel inversion `invio` (BLOCKS.md section 4): swaps the roles of the
//! input and the output of chosen channel pairs, e.g. turns a child port
//! (wrench in, acceleration out) into a parent port.

use nalgebra::DMatrix;

use super::state_space::{check_indices, StateSpace};
use crate::error::{Error, Result};
use crate::linalg::{checked_inverse, select_cols, select_rows, submatrix};

impl StateSpace {
    /// Inverts the channel pairs `channels` (input `i` and output `i` for
    /// each listed `i`, indices from 0): the output becomes an input and the
    /// input an output, kept at the same position; the states and their
    /// names are unchanged. The feed-through block
    /// `D22 = D[channels, channels]` must be invertible; otherwise the error
    /// names the channels and gives the condition number.
    pub fn invio(&self, channels: &[usize]) -> Result<StateSpace> {
        check_indices("input", channels, self.nu())?;
        check_indices("output", channels, self.ny())?;
        let mut sorted = channels.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != channels.len() {
            return Err(Error::dimension(
                "invio",
                format!("channel list {channels:?} repeats a channel"),
            ));
        }
        if channels.is_empty() {
            return Ok(self.clone());
        }
        let i2 = sorted;
        let i1: Vec<usize> = (0..self.nu())
            .filter(|i| i2.binary_search(i).is_err())
            .collect();
        let o1: Vec<usize> = (0..self.ny())
            .filter(|i| i2.binary_search(i).is_err())
            .collect();

        let d22 = submatrix(&self.d, &i2, &i2);
        let d22_inv = checked_inverse(&d22).map_err(|cond| Error::Singular {
            context: "invio".into(),
            channels: i2
                .iter()
                .map(|&i| format!("{} -> {}", self.inputs[i], self.outputs[i]))
                .collect(),
            cond,
        })?;
        let b1 = select_cols(&self.b, &i1);
        let b2 = select_cols(&self.b, &i2);
        let c1 = select_rows(&self.c, &o1);
        let c2 = select_rows(&self.c, &i2);
        let d11 = submatrix(&self.d, &o1, &i1);
        let d12 = submatrix(&self.d, &o1, &i2);
        let d21 = submatrix(&self.d, &i2, &i1);

        let b2_inv = &b2 * &d22_inv; // B2 D22^-1
        let d12_inv = &d12 * &d22_inv; // D12 D22^-1
        let inv_c2 = &d22_inv * &c2; // D22^-1 C2
        let inv_d21 = &d22_inv * &d21; // D22^-1 D21

        let a = &self.a - &b2_inv * &c2;
        let mut b = DMatrix::zeros(self.nx(), self.nu());
        let mut c = DMatrix::zeros(self.ny(), self.nx());
        let mut d = DMatrix::zeros(self.ny(), self.nu());
        let b1_new = &b1 - &b2_inv * &d21;
        let c1_new = &c1 - &d12_inv * &c2;
        let d11_new = &d11 - &d12_inv * &d21;
        for (k, &j) in i1.iter().enumerate() {
            b.set_column(j, &b1_new.column(k));
        }
        for (k, &j) in i2.iter().enumerate() {
            b.set_column(j, &b2_inv.column(k));
        }
        for (k, &i) in o1.iter().enumerate() {
            c.set_row(i, &c1_new.row(k));
        }
        for (k, &i) in i2.iter().enumerate() {
            c.set_row(i, &(-inv_c2.row(k)));
        }
        for (r, &i) in o1.iter().enumerate() {
            for (s, &j) in i1.iter().enumerate() {
                d[(i, j)] = d11_new[(r, s)];
            }
            for (s, &j) in i2.iter().enumerate() {
                d[(i, j)] = d12_inv[(r, s)];
            }
        }
        for (r, &i) in i2.iter().enumerate() {
            for (s, &j) in i1.iter().enumerate() {
                d[(i, j)] = -inv_d21[(r, s)];
            }
            for (s, &j) in i2.iter().enumerate() {
                d[(i, j)] = d22_inv[(r, s)];
            }
        }
        // An inverted channel's input is what its output was, in the
        // output's unit, and back: names and units swap together.
        let mut inputs = self.inputs.clone();
        let mut outputs = self.outputs.clone();
        let mut input_units = self.input_units.clone();
        let mut output_units = self.output_units.clone();
        for &i in &i2 {
            std::mem::swap(&mut inputs[i], &mut outputs[i]);
            std::mem::swap(&mut input_units[i], &mut output_units[i]);
        }
        Ok(StateSpace::from_parts(a, b, c, d, inputs, outputs)
            .states_named(self.states.clone())
            .units_set(input_units, output_units))
    }
}
