//! Channel inversion `invio` (BLOCKS.md section 4): swaps the roles of the
//! input and the output of chosen channel pairs, e.g. turns a child port
//! (wrench in, acceleration out) into a parent port.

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

        let d22 = submatrix(&self.d, &i2, &i2);
        let d22_inv = checked_inverse(&d22).map_err(|cond| Error::Singular {
            context: "invio".into(),
            channels: i2
                .iter()
                .map(|&i| format!("{} -> {}", self.inputs[i], self.outputs[i]))
                .collect(),
            cond,
        })?;
        // Every entry outside the inverted channels takes the same rank-k
        // update, `X - X_2 D22^-1 Y_2`, so the matrices are updated in
        // place on one copy (the rows and columns of the inverted channels
        // are then overwritten): a copy and O(size^2 k), where gathering
        // the four partitions and scattering them back cost several
        // passes over the whole model per inversion.
        let b2_inv = select_cols(&self.b, &i2) * &d22_inv; // B2 D22^-1
        let d_inv = select_cols(&self.d, &i2) * &d22_inv; // [D12; D22] D22^-1
        let c2 = select_rows(&self.c, &i2);
        let d2 = select_rows(&self.d, &i2); // [D21, D22]
        let inv_c2 = &d22_inv * &c2; // D22^-1 C2
        let inv_d2 = &d22_inv * &d2; // D22^-1 [D21, D22]

        let mut a = self.a.clone();
        a.gemm(-1.0, &b2_inv, &c2, 1.0); // A - B2 D22^-1 C2
        let mut b = self.b.clone();
        b.gemm(-1.0, &b2_inv, &d2, 1.0); // B1 - B2 D22^-1 D21 on the columns i1
        let mut c = self.c.clone();
        c.gemm(-1.0, &d_inv, &c2, 1.0); // C1 - D12 D22^-1 C2 on the rows o1
        let mut d = self.d.clone();
        d.gemm(-1.0, &d_inv, &d2, 1.0); // D11 - D12 D22^-1 D21 on (o1, i1)
        for (k, &j) in i2.iter().enumerate() {
            b.set_column(j, &b2_inv.column(k));
            d.set_column(j, &d_inv.column(k)); // D12 D22^-1 on the rows o1
        }
        for (k, &i) in i2.iter().enumerate() {
            c.set_row(i, &(-inv_c2.row(k)));
            d.set_row(i, &(-inv_d2.row(k))); // -D22^-1 D21 on the columns i1
        }
        for (r, &i) in i2.iter().enumerate() {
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
