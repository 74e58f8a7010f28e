//! Linear systems: state-space models, interconnection, channel inversion,
//! realisation and frequency response.

pub mod freqresp;
pub mod interconnect;
pub mod invio;
pub mod realisation;
pub mod state_space;
pub mod units;

pub use freqresp::{logspace, FrequencyEvaluator, FrequencyResponse};
pub use interconnect::FeedbackSign;
pub use realisation::MinimalRealisation;
pub use state_space::StateSpace;
pub use units::Unit;
