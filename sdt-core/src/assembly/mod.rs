//! Assembly: a model description becomes one LFT model with named channels.

use std::path::Path;

use crate::error::{Error, Result};
use crate::lft::Lft;
use crate::spec::scope::Scope;
use crate::spec::{validate, ModelSpec};

/// An assembled model.
#[derive(Debug, Clone)]
pub struct Model {
    /// Model name.
    pub name: String,
    /// The parameterised model: inputs and outputs as listed in the description.
    pub lft: Lft,
    /// Non-fatal remarks (e.g. an axis normalised).
    pub warnings: Vec<String>,
}

/// Reads, validates and assembles a model file (TOML, or JSON by extension).
pub fn load(path: &Path) -> Result<Model> {
    let spec = ModelSpec::load(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    build(&spec, &path.display().to_string(), dir)
}

/// Validates and assembles a description; `file` names it in errors and
/// `dir` is where its relative paths (NASTRAN files) start.
pub fn build(spec: &ModelSpec, file: &str, dir: &Path) -> Result<Model> {
    let scope = Scope::new(spec, file)?;
    let _topology = validate::check(spec, &scope)?;
    let _ = dir;
    Err(Error::Spec {
        file: file.to_string(),
        key: ".".into(),
        reason: "assembly is not available yet".into(),
    })
}
