//! Analysis of linear models: poles and damping, static gain, the
//! H-infinity norm, zeros, model reduction, samples and grids of the
//! parameter box, pole migration, the worst case over the box, time
//! simulation, frequency grids, structurally zero channel pairs.

pub mod channel_paths;
pub mod dcgain;
pub mod frequency_grid;
pub mod hinf;
pub mod lft_minreal;
pub mod lyapunov;
pub mod migration;
pub mod poles;
pub mod reduction;
pub mod sample;
pub mod sampling;
pub mod signal;
pub mod simulate;
#[cfg(test)]
mod test_util;
pub mod worstcase;
pub mod zeros;

pub use channel_paths::structurally_zero;
pub use dcgain::StaticGain;
pub use frequency_grid::{adaptive_grid, default_band};
pub use hinf::{HinfNorm, AXIS_DAMPING, HINF_TOLERANCE};
pub use lft_minreal::LftStateReduction;
pub use lyapunov::{lyapunov, sylvester};
pub use migration::{track_poles, ModeTrack, PoleMigration};
pub use poles::Pole;
pub use reduction::{BalancedTruncation, SlowModeRemoval, UnstableKeptTruncation};
pub use sample::{evaluate_point, sample_models, PointModel, SamplePoint};
pub use sampling::{grid, latin_hypercube, GridAxis, ParameterPoints};
pub use signal::{Schedule, Signal};
pub use simulate::{simulate, simulate_scheduled, Options, Simulation};
pub use worstcase::{worst_case, Spread, WorstCase, WorstCaseOptions};
pub use zeros::DEFAULT_ZERO_TOL;
