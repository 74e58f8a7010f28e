//! The generator's input: what the model stage produces.

use crate::assembly::Model;
use crate::lft::{Lft, Parameter};

/// What the code generators take (CODEGEN.md): a model name, the LFT (the
/// constant `M`, its Delta blocks and channel names) and the parameters.
///
/// An assembled model converts into one ([`From<&Model>`]); so does any
/// LFT, a plain state space among them (no parameter, no Delta block):
///
/// ```
/// use nalgebra::DMatrix;
/// use sdt_core::codegen::{self, Source};
/// use sdt_core::lft::Lft;
/// use sdt_core::linsys::StateSpace;
///
/// let sys = StateSpace::new(
///     DMatrix::from_element(1, 1, -2.0),
///     DMatrix::from_element(1, 1, 1.0),
///     DMatrix::from_element(1, 1, 3.0),
///     DMatrix::from_element(1, 1, 0.0),
/// )?;
/// let lft = Lft::from(sys);
/// let (header, source) = codegen::c(Source::new("first_order", &lft, &[]))?;
/// assert!(header.contains("int  first_order_eval("));
/// assert!(source.contains("first_order_A0"));
/// # Ok::<(), sdt_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Source<'a> {
    /// Model name: a lower-case identifier, no keyword of C99 or Rust (it
    /// names the generated module, its type and the C symbols).
    pub name: &'a str,
    /// The parameterised model, its inputs and outputs named.
    pub lft: &'a Lft,
    /// The parameters of the generated `Params`, in order (SI values,
    /// radians for angles): every block of `lft` names one of them; one
    /// that the LFT does not depend on is kept, with no occurrence.
    pub parameters: &'a [Parameter],
}

impl<'a> Source<'a> {
    /// The model `name`: `lft` with the parameters `parameters`.
    pub fn new(name: &'a str, lft: &'a Lft, parameters: &'a [Parameter]) -> Source<'a> {
        Source {
            name,
            lft,
            parameters,
        }
    }

    /// Occurrences of parameter `name` in the LFT (0 if it does not depend on it).
    pub fn occurrences(&self, name: &str) -> usize {
        self.lft
            .blocks()
            .iter()
            .find(|b| b.parameter.name() == name)
            .map_or(0, |b| b.occurrences)
    }
}

impl<'a> From<&'a Model> for Source<'a> {
    /// The assembled model's name, LFT and declared parameters.
    fn from(model: &'a Model) -> Source<'a> {
        Source::new(&model.name, &model.lft, &model.parameters)
    }
}

impl<'a> From<&Source<'a>> for Source<'a> {
    fn from(source: &Source<'a>) -> Source<'a> {
        *source
    }
}
