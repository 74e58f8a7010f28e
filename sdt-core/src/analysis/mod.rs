//! Analysis of linear models: poles and damping, static gain, model reduction, zeros.

pub mod dcgain;
pub mod lft_minreal;
pub mod lyapunov;
pub mod poles;
pub mod reduction;
#[cfg(test)]
mod test_util;
pub mod zeros;

pub use dcgain::StaticGain;
pub use lft_minreal::LftStateReduction;
pub use lyapunov::{lyapunov, sylvester};
pub use poles::Pole;
pub use reduction::{BalancedTruncation, SlowModeRemoval, UnstableKeptTruncation};
pub use zeros::DEFAULT_ZERO_TOL;
