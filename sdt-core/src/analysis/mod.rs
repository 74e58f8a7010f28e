//! Analysis of linear models: poles and damping, static gain, model
//! reduction, zeros, frequency grids.

pub mod channel_paths;
pub mod dcgain;
pub mod frequency_grid;
pub mod lyapunov;
pub mod poles;
pub mod reduction;
#[cfg(test)]
mod test_util;
pub mod zeros;

pub use channel_paths::structurally_zero;
pub use dcgain::StaticGain;
pub use frequency_grid::{adaptive_grid, default_band};
pub use lyapunov::{lyapunov, sylvester};
pub use poles::Pole;
pub use reduction::{BalancedTruncation, SlowModeRemoval, UnstableKeptTruncation};
pub use zeros::DEFAULT_ZERO_TOL;
