//! Export of a parameterised model to the tools control engineers already
//! use: JSON, a Python module (numpy and python-control), a MATLAB script
//! (Robust Control Toolbox `ureal`/`uss`, its numeric part plain MATLAB
//! that Octave runs) and a Julia script (RobustAndOptimalControl.jl).
//!
//! Every target carries the same data, taken from the [`Lft`] once
//! ([`ExportModel::new`]): the constant matrix `M` of the upper LFT
//! `[xd; y; z] = M [x; u; w]`, `w = Delta z`,
//! `Delta = diag(delta_1 I_r1, ..., delta_k I_rk)` (BLOCKS.md section 2),
//! the blocks with their normalisation `delta = (v - center) / half_width`
//! (`v` the physical value, or `tan(value / 4)` for an angle), the
//! parameters with their ranges, and the channel and state names. Each
//! writer only says how its language spells a number, a string, a list, a
//! record and a matrix ([`Syntax`]); [`ExportModel::literals`] walks the
//! data once for all of them. Numbers are written with 17 significant
//! digits, so that every target reads back the same `f64`.

mod json;
mod julia;
mod matlab;
mod python;

use nalgebra::DMatrix;

use crate::error::{Error, Result};
use crate::lft::{Lft, Parameter};

/// An export format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// One JSON object: `sdt lft --json` plus names and parameters.
    Json,
    /// A Python module: numpy arrays and `model(**values)` returning a
    /// `control.StateSpace`.
    Python,
    /// A MATLAB script: `ureal` blocks and `sys = lft(Delta, H)`; its
    /// numeric part runs in Octave.
    Matlab,
    /// A Julia script: `uss` with `δr` blocks (RobustAndOptimalControl.jl).
    Julia,
}

impl Target {
    /// Every target, in the order the CLI lists them.
    pub const ALL: [Target; 4] = [Target::Matlab, Target::Python, Target::Julia, Target::Json];

    /// The target called `name` (`matlab`, `python`, `julia` or `json`).
    pub fn from_name(name: &str) -> Result<Target> {
        Target::ALL
            .into_iter()
            .find(|t| t.name() == name)
            .ok_or_else(|| Error::Argument {
                context: "export".into(),
                reason: format!("unknown target `{name}` (expected matlab, python, julia or json)"),
            })
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Target::Json => "json",
            Target::Python => "python",
            Target::Matlab => "matlab",
            Target::Julia => "julia",
        }
    }

    /// The usual file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Target::Json => "json",
            Target::Python => "py",
            Target::Matlab => "m",
            Target::Julia => "jl",
        }
    }
}

/// One Delta block as exported: the parameter and its normalisation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportBlock {
    /// The parameter (physical nominal and range; SI, rad for an angle).
    pub parameter: Parameter,
    /// Number of occurrences `r` (the block is `delta I_r`).
    pub occurrences: usize,
}

/// The data every export carries, read from an [`Lft`] once.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportModel {
    /// Model name.
    pub name: String,
    /// The parameters the export takes: those of the blocks first, in
    /// block order, then the others given (the model does not depend on
    /// them; their values are range-checked and have no effect).
    pub params: Vec<Parameter>,
    /// The Delta blocks, in the order of the `w`, `z` channels.
    pub blocks: Vec<ExportBlock>,
    /// External input names.
    pub inputs: Vec<String>,
    /// External output names.
    pub outputs: Vec<String>,
    /// State names.
    pub states: Vec<String>,
    /// `M`, rows `[xd; y; z]`, columns `[x; u; w]`.
    pub m: DMatrix<f64>,
    /// Number of states.
    pub nx: usize,
    /// Number of external inputs.
    pub nu: usize,
    /// Number of external outputs.
    pub ny: usize,
    /// Size of Delta (total occurrences).
    pub nz: usize,
}

impl ExportModel {
    /// The export data of `lft`, a model called `name` whose free
    /// parameters are `params` (the model's declared parameters less those
    /// fixed by substitution). Every block's parameter must be among
    /// `params` (it is added if missing), and `M` must be finite.
    pub fn new(name: &str, lft: &Lft, params: &[Parameter]) -> Result<ExportModel> {
        let m = lft.m();
        if let Some((k, x)) = m.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            // nalgebra stores column-major.
            return Err(Error::NonFinite {
                context: format!("export of `{name}`"),
                matrix: "M",
                row: k % m.nrows(),
                col: k / m.nrows(),
                value: *x,
            });
        }
        let blocks: Vec<ExportBlock> = lft
            .blocks()
            .iter()
            .map(|b| ExportBlock {
                parameter: b.parameter.clone(),
                occurrences: b.occurrences,
            })
            .collect();
        for p in params {
            if let Some(b) = blocks.iter().find(|b| b.parameter.name() == p.name()) {
                if b.parameter != *p {
                    return Err(Error::Parameter {
                        name: p.name().to_string(),
                        reason: "the parameter given for the export differs from the model's block (nominal, range or kind)".into(),
                    });
                }
            }
        }
        let mut all: Vec<Parameter> = blocks.iter().map(|b| b.parameter.clone()).collect();
        for p in params {
            if !all.iter().any(|q| q.name() == p.name()) {
                all.push(p.clone());
            }
        }
        Ok(ExportModel {
            name: name.to_string(),
            params: all,
            blocks,
            inputs: lft.inputs().to_vec(),
            outputs: lft.outputs().to_vec(),
            states: lft.state_names().to_vec(),
            m,
            nx: lft.nx(),
            nu: lft.nu(),
            ny: lft.ny(),
            nz: lft.delta_size(),
        })
    }

    /// The text of the export to `target`.
    pub fn write(&self, target: Target) -> String {
        match target {
            Target::Json => json::write(self),
            Target::Python => python::write(self),
            Target::Matlab => matlab::write(self),
            Target::Julia => julia::write(self),
        }
    }

    /// The data as literals of one language: the one walk over the
    /// parameters, blocks, names and `M` that every writer shares.
    pub(crate) fn literals(&self, s: &dyn Syntax) -> Literals {
        const BLOCK_FIELDS: [&str; 6] = [
            "name",
            "occurrences",
            "nominal",
            "center",
            "half_width",
            "angle",
        ];
        const PARAM_FIELDS: [&str; 5] = ["name", "nominal", "lo", "hi", "angle"];
        let blocks: Vec<Vec<String>> = self
            .blocks
            .iter()
            .map(|b| {
                let p = &b.parameter;
                vec![
                    s.string(p.name()),
                    s.int(b.occurrences),
                    s.number(p.nominal()),
                    s.number(p.center()),
                    s.number(p.half_width()),
                    s.boolean(p.is_angle()),
                ]
            })
            .collect();
        let params: Vec<Vec<String>> = self
            .params
            .iter()
            .map(|p| {
                vec![
                    s.string(p.name()),
                    s.number(p.nominal()),
                    s.number(p.lo()),
                    s.number(p.hi()),
                    s.boolean(p.is_angle()),
                ]
            })
            .collect();
        let strings = |v: &[String]| s.list(&v.iter().map(|x| s.string(x)).collect::<Vec<_>>());
        Literals {
            name: s.string(&self.name),
            blocks: s.records(&BLOCK_FIELDS, &blocks),
            params: s.records(&PARAM_FIELDS, &params),
            inputs: strings(&self.inputs),
            outputs: strings(&self.outputs),
            states: strings(&self.states),
            m: s.matrix(&self.m),
            nx: s.int(self.nx),
            nu: s.int(self.nu),
            ny: s.int(self.ny),
            nz: s.int(self.nz),
        }
    }
}

/// [`ExportModel::new`] then [`ExportModel::write`].
pub fn export(name: &str, lft: &Lft, params: &[Parameter], target: Target) -> Result<String> {
    Ok(ExportModel::new(name, lft, params)?.write(target))
}

/// The export data written in one language (see [`ExportModel::literals`]).
pub(crate) struct Literals {
    /// The model name, a string literal.
    pub name: String,
    /// The blocks: records `{name, occurrences, nominal, center, half_width, angle}`.
    pub blocks: String,
    /// The parameters: records `{name, nominal, lo, hi, angle}`.
    pub params: String,
    /// Input names, a list of strings.
    pub inputs: String,
    /// Output names, a list of strings.
    pub outputs: String,
    /// State names, a list of strings.
    pub states: String,
    /// `M`.
    pub m: String,
    pub nx: String,
    pub nu: String,
    pub ny: String,
    pub nz: String,
}

/// How a target language spells the literals of the export.
pub(crate) trait Syntax {
    /// A finite number, 17 significant digits (round-trips an `f64`).
    fn number(&self, x: f64) -> String {
        format!("{x:.16e}")
    }
    /// A count.
    fn int(&self, n: usize) -> String {
        n.to_string()
    }
    /// `true` / `false`.
    fn boolean(&self, b: bool) -> String {
        b.to_string()
    }
    /// A string literal (the text may hold any character).
    fn string(&self, s: &str) -> String;
    /// A list of already written items.
    fn list(&self, items: &[String]) -> String;
    /// A list of records with the fields `fields`, each row the values in
    /// that order.
    fn records(&self, fields: &[&str], rows: &[Vec<String>]) -> String;
    /// A matrix, as a two-dimensional array of the language.
    fn matrix(&self, m: &DMatrix<f64>) -> String;
}

/// A double-quoted string with `\`-escapes for `"`, `\`, control
/// characters and the characters in `also` (JSON, Python and Julia agree
/// on these).
pub(crate) fn quoted(s: &str, also: &[char]) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c if also.contains(&c) => {
                out.push('\\');
                out.push(c);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The rows of `m`, each row's numbers joined by `sep`.
pub(crate) fn rows(s: &dyn Syntax, m: &DMatrix<f64>, sep: &str) -> Vec<String> {
    (0..m.nrows())
        .map(|i| {
            (0..m.ncols())
                .map(|j| s.number(m[(i, j)]))
                .collect::<Vec<_>>()
                .join(sep)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lft::{Lft, Range};

    /// A static LFT with one ordinary and one angle parameter.
    pub(crate) fn small() -> (Lft, Vec<Parameter>) {
        let m = Parameter::new("m", 2.0, Range::Interval(1.0, 4.0)).unwrap();
        let t = Parameter::angle("theta", 0.1, Range::Interval(-1.0, 2.0)).unwrap();
        let lft = Lft::parameter(&m)
            .append(&Lft::parameter(&t))
            .unwrap()
            .renamed(
                vec!["u1".into(), "u\"2".into()],
                vec!["y1".into(), "y2".into()],
            )
            .unwrap();
        let unused = Parameter::new("k", 5.0, Range::PlusMinus(1.0)).unwrap();
        (lft, vec![t, unused, m])
    }

    #[test]
    fn block_parameters_come_first_and_others_follow() {
        let (lft, params) = small();
        let e = ExportModel::new("small", &lft, &params).unwrap();
        let names: Vec<&str> = e.params.iter().map(|p| p.name()).collect();
        assert_eq!(names, ["m", "theta", "k"]);
        assert_eq!((e.nx, e.nu, e.ny, e.nz), (0, 2, 2, 2));
        assert_eq!(e.m, lft.m());
    }

    #[test]
    fn a_parameter_that_differs_from_its_block_is_an_error() {
        let (lft, _) = small();
        let other = Parameter::new("m", 2.0, Range::Interval(1.0, 5.0)).unwrap();
        let e = ExportModel::new("small", &lft, &[other]).unwrap_err();
        assert!(e.to_string().contains("parameter `m`"), "{e}");
        assert_eq!(Target::from_name("python").unwrap(), Target::Python);
        assert!(Target::from_name("fortran").is_err());
    }

    #[test]
    fn every_target_writes_numbers_that_read_back() {
        let m = DMatrix::from_row_slice(
            2,
            3,
            &[-0.0, 5e-324, f64::MAX, 0.1 + 0.2, -1.0 / 3.0, 123456789.0],
        );
        let e = ExportModel::new("c", &Lft::constant(m.clone()).unwrap(), &[]).unwrap();
        for target in Target::ALL {
            let text = e.write(target);
            for x in m.iter() {
                let written = format!("{x:.16e}");
                assert!(text.contains(&written), "{target:?}: {written}");
                assert_eq!(written.parse::<f64>().unwrap().to_bits(), x.to_bits());
            }
        }
        assert!(e
            .write(Target::Python)
            .starts_with("\"\"\"Model `c` exported"));
    }

    #[test]
    fn quoting_escapes_what_each_language_needs() {
        assert_eq!(quoted("a\"b\\c\n", &[]), r#""a\"b\\c\n""#);
        assert_eq!(quoted("$x", &['$']), r#""\$x""#);
    }
}
