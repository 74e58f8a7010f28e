//! SVG plots: a figure renderer on plotters ([`figure`]) and the plots built on
//! it: frequency responses ([`frequency`]), pole-zero maps ([`poles`]) and
//! plots across samples ([`samples`]), time responses ([`time`]).

pub mod figure;
pub mod frequency;
pub mod poles;
pub mod samples;
pub mod time;

pub use figure::{render, Figure};

/// Writes `fig` as SVG to `file`.
pub fn write_svg(file: &std::path::Path, fig: &Figure) -> Result<(), String> {
    std::fs::write(file, render(fig)?).map_err(|e| e.to_string())
}
