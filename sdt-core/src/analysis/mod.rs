//! Analysis of linear models: poles and damping, static gain, model reduction.

pub mod dcgain;
pub mod poles;

pub use dcgain::StaticGain;
pub use poles::Pole;
