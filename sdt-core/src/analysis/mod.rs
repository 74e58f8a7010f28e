//! Analysis of linear models: poles and damping, static gain, model
//! reduction, time simulation.

pub mod dcgain;
pub mod lyapunov;
pub mod poles;
pub mod reduction;
pub mod signal;
pub mod simulate;
#[cfg(test)]
mod test_util;

pub use dcgain::StaticGain;
pub use lyapunov::{lyapunov, sylvester};
pub use poles::Pole;
pub use reduction::{BalancedTruncation, SlowModeRemoval};
pub use signal::{Schedule, Signal};
pub use simulate::{simulate, simulate_scheduled, Options, Simulation};
