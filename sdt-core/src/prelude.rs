//! The types and entry points of the common work flow, for one glob import:
//! `use sdt_core::prelude::*;` (or `use sdt::prelude::*;` through the facade).
//!
//! - load: [`ModelSpec`] (the description, from TOML or JSON) and [`load`]
//!   (read, validate and assemble a model file) or [`build`] (assemble a
//!   description held in memory), both giving an assembled [`Model`];
//! - substitute: [`Model::substitute`] and the LFT algebra ([`Lft`],
//!   [`Parameter`], [`Range`], [`Value`]);
//! - analyse: [`StateSpace`] (its methods `freqresp`, `poles`, `damp`,
//!   `dcgain`, `zeros`, `hinf_norm`, `minreal`, `balanced_truncation`, ...),
//!   [`FrequencyResponse`], [`logspace`], and the analysis entry points
//!   [`simulate`], [`worst_case`], [`grid`], [`latin_hypercube`] and
//!   [`sample_models`] with their inputs and results (the options of a
//!   simulation are [`crate::analysis::Options`]);
//! - generate: the [`codegen`] module (`codegen::rust`, `codegen::c`);
//! - errors: [`Error`] and [`Result`].
//!
//! Units are SI throughout, angles in radians, frequencies in rad/s.

pub use crate::analysis::{
    grid, latin_hypercube, sample_models, simulate, worst_case, GridAxis, HinfNorm,
    ParameterPoints, Pole, SamplePoint, Signal, Simulation, StaticGain, WorstCase,
    WorstCaseOptions,
};
pub use crate::assembly::{build, load, Model};
pub use crate::codegen;
pub use crate::error::{Error, Result};
pub use crate::lft::{Lft, Parameter, Range, Value};
pub use crate::linsys::{logspace, FeedbackSign, FrequencyResponse, StateSpace};
pub use crate::spec::ModelSpec;
