//! Analysis of linear models: poles and damping, static gain, model
//! reduction, zeros, time simulation.

pub mod dcgain;
pub mod lft_minreal;
pub mod lyapunov;
pub mod poles;
pub mod reduction;
pub mod signal;
pub mod simulate;
#[cfg(test)]
mod test_util;
pub mod zeros;

pub use dcgain::StaticGain;
pub use lft_minreal::LftStateReduction;
pub use lyapunov::{lyapunov, sylvester};
pub use poles::Pole;
pub use reduction::{BalancedTruncation, SlowModeRemoval, UnstableKeptTruncation};
pub use signal::{Schedule, Signal};
pub use simulate::{simulate, simulate_scheduled, Options, Simulation};
pub use zeros::DEFAULT_ZERO_TOL;
