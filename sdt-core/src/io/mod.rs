//! Readers of the data files that models refer to.

pub mod nastran;
