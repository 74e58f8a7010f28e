//! `sdt export MODEL --to matlab|python|julia|json --out FILE` (CLI.md):
//! the LFT after `--set` (fixed parameters leave it) and `--invert`,
//! written for another tool.

use std::path::Path;

use sdt_core::io::export::{ExportModel, Target};

use crate::commands::{load, Outcome};
use crate::json::Json;
use crate::{Common, Failure};

/// Writes the export of the model to `out`.
pub fn run(c: &Common, to: &str, out: &Path, warnings: &mut Vec<String>) -> Outcome {
    // The target first: a typo in it is reported before the model is built.
    let target = Target::from_name(to).map_err(|_| {
        Failure::input(format!("--to {to}: expected matlab, python, julia or json"))
    })?;
    let l = load(c, warnings)?;
    // The parameters fixed by --set are no longer parameters of the export.
    let free: Vec<_> = l
        .model
        .parameters
        .iter()
        .filter(|p| !l.values.iter().any(|(n, _)| n == p.name()))
        .cloned()
        .collect();
    let text = ExportModel::new(&l.model.name, &l.lft, &free)?.write(target);
    std::fs::write(out, text)
        .map_err(|e| Failure::input(format!("--out {}: {e}", out.display())))?;
    if c.json {
        return Ok(Json::object([("file", Json::Str(out.display().to_string()))]).render());
    }
    Ok(format!(
        "wrote {} ({} export: {} states, {} inputs, {} outputs, Delta size {})",
        out.display(),
        target.name(),
        l.lft.nx(),
        l.lft.nu(),
        l.lft.ny(),
        l.lft.delta_size()
    ))
}
