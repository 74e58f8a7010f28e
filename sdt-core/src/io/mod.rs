//! Readers of the data files that models refer to, and the writers that
//! export a model to other tools.

pub mod export;
pub mod nastran;
pub mod state_space;
