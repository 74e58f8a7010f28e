//! Readers of the data files that models refer to.

pub mod nastran;
pub mod state_space;
