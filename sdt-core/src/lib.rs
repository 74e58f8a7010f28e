//! sdt-core: linear dynamics of flexible multibody spacecraft.
//!
//! A spacecraft is described once (a model file, the `sdt_model!` macro or
//! the builder API), assembled from a library of TITOP blocks into one
//! linear fractional transformation (LFT) of its uncertain and varying
//! parameters, then analysed at parameter values or turned into
//! specialised Rust and C99 code. Units are SI throughout (m, kg, s, N,
//! N m); angles are in radians, frequencies in rad/s.
//!
//! # Work flow
//!
//! - **load**: [`spec::ModelSpec`] reads a description (TOML or JSON) and
//!   reports the file and key path of every error; [`assembly::load`] reads,
//!   validates and assembles a file into an [`assembly::Model`];
//! - **build from blocks**: [`blocks`] (one function per block family,
//!   each an [`lft::Lft`] with named channels) and [`assembly`] (the joint
//!   tree, closures and superelements) are the builder API;
//! - **substitute**: [`assembly::Model::substitute`] and [`lft::Lft`]
//!   (`eval`, `substitute`, `nominal`, interconnection, reduction of the
//!   Delta structure) fix parameters;
//! - **analyse**: [`linsys::StateSpace`] (frequency response, poles,
//!   static gain, zeros, minimal realisation, interconnection) and
//!   [`analysis`] (H-infinity norm, model reduction, samples and grids of
//!   the parameter box, pole migration, worst case, simulation);
//! - **generate**: [`codegen`] prints allocation-free Rust and C99 that
//!   evaluate the model at parameter values, its frequency response and its
//!   zero-order-hold discretisation, on the `no_std` [`runtime`].
//!
//! [`prelude`] gathers the common types for one glob import.
//!
//! # Modules and layers
//!
//! Bottom up; each module uses only those above it (ARCHITECTURE.md):
//!
//! | module | what it holds |
//! |---|---|
//! | [`error`] | [`Error`], one error type for the whole crate, and [`Result`] |
//! | [`names`] | name suggestions (`did you mean`) and the echo of user text in messages |
//! | [`linalg`] | dense kernels: eigenvalues, Schur form, SVD, conditioning (faer, nalgebra) |
//! | [`linsys`] | state-space models with named, unit-carrying channels; interconnection, channel inversion, minimal realisation, frequency response |
//! | [`lft`] | parameters (ranges, angles), LFT models, their algebra, evaluation, substitution and reduction |
//! | [`kinematics`] | skew matrices, twist and wrench transport, rigid-body models, mass properties, their LFT forms |
//! | [`blocks`] | the block library (BLOCKS.md): rigid, flexible, beam, plate, joints, wheels, slosh, springs, superelements |
//! | [`spec`] | the model description (MODEL_FORMAT.md): serde types, expressions, validation, physical admissibility |
//! | [`io`] | NASTRAN `.f06`/`.bdf` readers, state-space JSON, export to MATLAB, Python, Julia and JSON |
//! | [`assembly`] | a description becomes one LFT with named channels (the model stage) |
//! | [`analysis`] | poles and damping, static gain, H-infinity norm, zeros, reduction, Lyapunov equations, sampling, pole migration, worst case, simulation, frequency grids |
//! | [`codegen`] | Rust and C99 text for an assembled model |
//! | [`runtime`] | re-export of the `no_std` runtime crate `sdt-runtime` that generated code runs on |
//!
//! Data flows one way: description ([`spec`]) -> validation -> assembly
//! of blocks ([`blocks`], [`io`] for NASTRAN bodies) -> LFT ([`lft`]) ->
//! reduction -> analysis ([`linsys`], [`analysis`]) or code generation
//! ([`codegen`]).
//!
//! # Example
//!
//! Load the bundled two-array spacecraft, fix its parameters, compute the
//! frequency response and generate C. Far below the first flexible mode
//! (5.6 rad/s) the whole spacecraft accelerates as one rigid body, so the
//! response from the force and torque at the hub's centre of mass `B` to
//! its acceleration tends to the inverse of the composite mass matrix: the
//! hub (`m_hub`, inertia `diag(75, 40, 80)` kg m^2) and two 18 kg arrays
//! with `J_G = diag(6, 1, 6)` kg m^2 whose centres of mass lie 2.75 m from
//! `B` on the `y` axis (the arrays rotate about `y`, which leaves the
//! composite inertia unchanged).
//!
//! ```
//! use sdt_core::prelude::*;
//!
//! # fn main() -> sdt_core::Result<()> {
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/models/sc_two_arrays.toml");
//! let model = load(std::path::Path::new(path))?;
//! assert_eq!(model.lft.inputs().len(), 8); // W_B (6), Cm1, Cm2
//! assert_eq!(model.lft.outputs().len(), 6); // Xdd_B (6)
//!
//! // Fix the hub mass (kg) and the array angle (rad).
//! let m_hub = 1100.0;
//! let sys = model.substitute(&[("m_hub", m_hub), ("theta", 0.3)])?.nominal()?;
//! let w = [1e-3, 1.0, 10.0]; // rad/s
//! let g = sys.freqresp(&w)?;
//! assert_eq!(g.response.len(), w.len());
//! assert_eq!(g.response[0].shape(), (6, 8));
//!
//! // Composite mass and inertia about B (kg, kg m^2).
//! let (m, d) = (18.0, 2.75);
//! let mass = m_hub + 2.0 * m;
//! let jxx = 75.0 + 2.0 * (6.0 + m * d * d);
//! let jyy = 40.0 + 2.0 * 1.0;
//! let jzz = 80.0 + 2.0 * (6.0 + m * d * d);
//! let expected = [1.0 / mass, 1.0 / mass, 1.0 / mass, 1.0 / jxx, 1.0 / jyy, 1.0 / jzz];
//! for (k, e) in expected.iter().enumerate() {
//!     let gk = g.response[0][(k, k)];
//!     assert!((gk.re - e).abs() < 1e-6 * e && gk.im.abs() < 1e-6 * e, "{k}: {gk}");
//! }
//!
//! // At 10 rad/s, between the arrays' modes: the same response from the
//! // LFT evaluated at the point directly, by a dense complex solve of
//! // `C (jw I - A)^-1 B + D`.
//! let direct = model.lft.eval(&[("m_hub", m_hub), ("theta", 0.3)])?;
//! let jw = nalgebra::Complex::new(0.0, w[2]);
//! let n = direct.nx();
//! let a = direct.a().map(|x| nalgebra::Complex::new(x, 0.0));
//! let pencil = nalgebra::DMatrix::<nalgebra::Complex<f64>>::identity(n, n) * jw - a;
//! let b = direct.b().map(|x| nalgebra::Complex::new(x, 0.0));
//! let x = pencil.lu().solve(&b).expect("jw is not a pole");
//! let dense = direct.c().map(|x| nalgebra::Complex::new(x, 0.0)) * x
//!     + direct.d().map(|x| nalgebra::Complex::new(x, 0.0));
//! let scale = dense.norm();
//! assert!(scale.is_finite() && scale > 0.0);
//! assert!((&g.response[2] - &dense).norm() < 1e-9 * scale);
//!
//! // C99 for the model over its whole parameter box.
//! let (header, source) = codegen::c(&model)?;
//! assert!(header.contains("sc_two_arrays"));
//! assert!(source.contains("#include \"sc_two_arrays.h\""));
//! # Ok(())
//! # }
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod analysis;
pub mod assembly;
pub mod blocks;
pub mod codegen;
pub mod error;
pub mod io;
/// The `no_std` runtime of generated models (crate `sdt-runtime`).
pub use sdt_runtime as runtime;
/// The runtime under its former path, for code generated before the
/// runtime crate was renamed `sdt-runtime`.
pub use sdt_runtime::generated;
pub mod kinematics;
pub mod lft;
pub mod linalg;
pub mod linsys;
pub mod names;
pub mod prelude;
pub mod spec;

pub use error::{Error, ErrorKind, Result};
pub use linsys::{FeedbackSign, FrequencyResponse, StateSpace};
