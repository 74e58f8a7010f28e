//! Analysis of linear models: poles and damping, static gain, the
//! H-infinity norm, model reduction, zeros, samples and grids of the
//! parameter box, pole migration, frequency grids.

pub mod channel_paths;
pub mod dcgain;
pub mod frequency_grid;
pub mod hinf;
pub mod lyapunov;
pub mod migration;
pub mod poles;
pub mod reduction;
pub mod sample;
pub mod sampling;
#[cfg(test)]
mod test_util;
pub mod zeros;

pub use channel_paths::structurally_zero;
pub use dcgain::StaticGain;
pub use frequency_grid::{adaptive_grid, default_band};
pub use hinf::{HinfNorm, AXIS_DAMPING, HINF_TOLERANCE};
pub use lyapunov::{lyapunov, sylvester};
pub use migration::{track_poles, ModeTrack, PoleMigration};
pub use poles::Pole;
pub use reduction::{BalancedTruncation, SlowModeRemoval, UnstableKeptTruncation};
pub use sample::{evaluate_point, sample_models, PointModel, SamplePoint};
pub use sampling::{grid, latin_hypercube, GridAxis, ParameterPoints};
pub use zeros::DEFAULT_ZERO_TOL;
