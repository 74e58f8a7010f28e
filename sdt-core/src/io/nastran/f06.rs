//! The `.f06` reader (SUPERELEMENTS.md sections 4.1 to 4.3): the tables of
//! a SOL 103 normal-modes run that a flexible body is built from, in the
//! run's own units (section 4.5 converts them).

mod lex;

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};
use lex::{at, parse_int, Line};

/// The grid point weight generator output (`PARAM,GRDPNT`).
#[derive(Debug, Clone, PartialEq)]
pub struct WeightGenerator {
    /// `REFERENCE POINT =`: 0 is the basic origin, otherwise a GRID id.
    pub reference_point: u32,
    /// `MO`: the 6x6 rigid-body mass about the reference point, basic axes,
    /// rows and columns `T1 T2 T3 R1 R2 R3`, in model units (mass,
    /// mass x length, mass x length^2).
    pub mo: [[f64; 6]; 6],
}

/// One row of the REAL EIGENVALUES table.
#[derive(Debug, Clone, PartialEq)]
pub struct RealMode {
    /// `MODE NO.` (1-based).
    pub number: u32,
    /// `EIGENVALUE`, omega^2 in (rad/s)^2.
    pub eigenvalue: f64,
    /// `RADIANS`: the natural frequency omega in rad/s.
    pub radians: f64,
    /// `CYCLES`: omega / 2 pi in Hz.
    pub cycles: f64,
    /// `GENERALIZED MASS` (1 for mass-normalised modes), model units.
    pub generalized_mass: f64,
    /// `GENERALIZED STIFFNESS`, model units.
    pub generalized_stiffness: f64,
}

/// What a SOL 103 `.f06` holds for a flexible body, as printed (model units).
#[derive(Debug, Clone, PartialEq)]
pub struct F06 {
    /// The file name the messages quote.
    pub file: String,
    /// The grid point weight generator output.
    pub weight: WeightGenerator,
    /// The real modes in mode-number order: `modes[j].number == j + 1`.
    pub modes: Vec<RealMode>,
    /// The MEFFMASS reference point `Q` (`AT REFERENCE POINT n`): 0 is the
    /// basic origin, otherwise a GRID id.
    pub meffmass_point: u32,
    /// Modal participation factors `L_Q = Phi^T M T_Q`: row `j` is mode
    /// `j + 1`, columns `T1 T2 T3` in sqrt(mass), `R1 R2 R3` in
    /// sqrt(mass) x length; a component the table does not print is 0.
    pub participation: Vec<[f64; 6]>,
    /// Real eigenvectors: mode number -> GRID id -> `T1 T2 T3 R1 R2 R3` in
    /// the grid's displacement system, per sqrt(mass) (translations) and
    /// per sqrt(mass) x length (rotations). Only `TYPE G` rows are kept.
    pub eigenvectors: BTreeMap<u32, BTreeMap<u32, [f64; 6]>>,
}

const GPWG_TITLE: &str =
    "O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R";
const EIGENVALUES_TITLE: &str = "R E A L   E I G E N V A L U E S";
const MPF_TITLE: &str = "MODAL PARTICIPATION FACTORS";
const EIGENVECTOR_TITLE: &str = "R E A L   E I G E N V E C T O R   N O .";
const MEFFMASS_POINT: &str = "AT REFERENCE POINT";
const COMPONENTS: [&str; 6] = ["T1", "T2", "T3", "R1", "R2", "R3"];
/// Lines after the weight generator's title that hold `REFERENCE POINT`
/// and `M O`.
const GPWG_SPAN: usize = 12;
/// `abs(g - 1)` allowed for a mass-normalised generalized mass.
const MASS_NORM_TOL: f64 = 1e-4;
/// A clamped grid's components relative to the largest of the mode.
const CLAMP_TOL: f64 = 1e-6;

/// Reads a `.f06` file (see [`parse`]).
pub fn read(path: &Path, parent_grid: Option<u32>) -> Result<F06> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| at(&file, 0, format!("cannot read: {e}")).with_source(e))?;
    parse(&file, &bytes, parent_grid)
}

/// Parses the bytes of a `.f06`; `file` names it in the messages. Every
/// required table that is missing is reported (with the request that
/// produces it) in one [`Error::Many`]; a `FATAL MESSAGE` line is an error
/// quoting it. `parent_grid` is the grid the body is clamped at, which
/// the requests in the messages name (`P` when it is not known).
pub fn parse(file: &str, bytes: &[u8], parent_grid: Option<u32>) -> Result<F06> {
    let lines = lex::lines(file, bytes)?;
    let fatal: Vec<Error> = lines
        .iter()
        .filter(|l| has(l.raw, b'F', "FATAL MESSAGE"))
        .map(|l| {
            at(
                file,
                l.no,
                format!(
                    "the run failed: `{}`",
                    crate::names::echo(l.raw.trim(), 200)
                ),
            )
        })
        .collect();
    if let Some(e) = Error::collect(fatal) {
        return Err(e);
    }
    let mut reader = Reader {
        file,
        lines: &lines,
        weight: None,
        eigen: BTreeMap::new(),
        mpf: None,
        vectors: BTreeMap::new(),
    };
    reader.scan()?;
    reader.finish(parent_grid.map_or("P".to_string(), |g| g.to_string()))
}

/// The blocks found so far, with the line each came from.
struct Reader<'a, 'b> {
    file: &'b str,
    lines: &'b [Line<'a>],
    weight: Option<WeightGenerator>,
    eigen: BTreeMap<u32, (usize, RealMode)>,
    mpf: Option<(usize, BTreeMap<u32, [f64; 6]>)>,
    vectors: BTreeMap<u32, BTreeMap<u32, [f64; 6]>>,
}

/// A line that opens one of the tables read.
fn is_title(l: &Line) -> bool {
    let t = l.trimmed();
    t == GPWG_TITLE || t == EIGENVALUES_TITLE || t == MPF_TITLE || is_eigenvector_title(t)
}

/// `text` contains `needle`, whose byte `key` most lines lack: a byte scan
/// rules those lines out before the substring search, whose set-up costs
/// more than the scan on the short lines of an `.f06`.
fn has(text: &str, key: u8, needle: &str) -> bool {
    text.as_bytes().contains(&key) && text.contains(needle)
}

/// A line that opens or continues an eigenvector table (no number row
/// holds a `V`).
fn is_eigenvector_title(t: &str) -> bool {
    has(t, b'V', EIGENVECTOR_TITLE)
}

impl<'a> Reader<'a, '_> {
    fn err(&self, i: usize, reason: String) -> Error {
        at(self.file, self.lines[i].no, reason)
    }

    /// One pass over the lines; each table's lines are consumed by it.
    fn scan(&mut self) -> Result<()> {
        let mut i = 0;
        while i < self.lines.len() {
            let t = self.lines[i].trimmed();
            let next = if t == GPWG_TITLE {
                self.weight_generator(i)?
            } else if t == EIGENVALUES_TITLE {
                self.eigenvalues(i)?
            } else if t == MPF_TITLE {
                self.participation(i)?
            } else if is_eigenvector_title(t) {
                self.eigenvector(i)?
            } else {
                i + 1
            };
            i = next.max(i + 1);
        }
        Ok(())
    }

    /// Section 4.3 item 1: `REFERENCE POINT = n` and the 6 lines after `M O`.
    fn weight_generator(&mut self, title: usize) -> Result<usize> {
        let end = (title + 1 + GPWG_SPAN).min(self.lines.len());
        let mut point = None;
        let mut mo = None;
        for i in title + 1..end {
            let text = self.lines[i].trimmed();
            if let Some(rest) = text.strip_prefix("REFERENCE POINT =") {
                let n = parse_int(rest.trim_matches(' ')).ok_or_else(|| {
                    self.err(i, format!("`{text}`: the reference point is not a grid id"))
                })?;
                point = Some(n);
            } else if text == "M O" && mo.is_none() {
                let mut m = [[0.0; 6]; 6];
                for (r, row) in m.iter_mut().enumerate() {
                    let k = i + 1 + r;
                    let vals = self.lines.get(k).map(|l| {
                        l.text
                            .split([' ', '*'])
                            .filter(|t| !t.is_empty())
                            .map(lex::parse_number)
                            .collect::<Option<Vec<f64>>>()
                    });
                    match vals {
                        Some(Some(v)) if v.len() == 6 => row.copy_from_slice(&v),
                        _ => {
                            return Err(self.err(
                                k.min(self.lines.len() - 1),
                                format!(
                                    "row {} of the weight generator's M O is not 6 numbers",
                                    r + 1
                                ),
                            ))
                        }
                    }
                }
                mo = Some(m);
            }
        }
        let (Some(reference_point), Some(mo)) = (point, mo) else {
            return Err(self.err(
                title,
                format!(
                    "the grid point weight generator output has no {} within {GPWG_SPAN} lines of its title",
                    if point.is_none() { "`REFERENCE POINT =` line" } else { "`M O` matrix" }
                ),
            ));
        };
        let w = WeightGenerator {
            reference_point,
            mo,
        };
        match &self.weight {
            Some(prev) if *prev != w => Err(self.err(
                title,
                "a second grid point weight generator output differs from the first: \
                 superelements are not supported"
                    .into(),
            )),
            _ => {
                self.weight = Some(w);
                // The block's lines hold no other title: scanning goes on
                // after the title, so a damaged block cannot hide a table.
                Ok(title + 1)
            }
        }
    }

    /// Section 4.3 item 2: rows of 7 tokens.
    fn eigenvalues(&mut self, title: usize) -> Result<usize> {
        let is_row = |t: &[&str]| {
            t.len() == 7
                && parse_int(t[0]).is_some()
                && parse_int(t[1]).is_some()
                && t[2..].iter().all(|x| lex::parse_number(x).is_some())
        };
        let (rows, end) = lex::table(self.lines, title, is_row, is_title);
        for (i, t) in rows {
            let v: Vec<f64> = t[2..].iter().filter_map(|x| lex::parse_number(x)).collect();
            let mode = RealMode {
                number: parse_int(t[0]).unwrap_or(0),
                eigenvalue: v[0],
                radians: v[1],
                cycles: v[2],
                generalized_mass: v[3],
                generalized_stiffness: v[4],
            };
            match self.eigen.get(&mode.number) {
                Some((first, prev)) if *prev != mode => {
                    return Err(self.err(
                        i,
                        format!(
                            "mode {} is printed again with other values (first at line {}): \
                             several subcases are not supported",
                            mode.number, self.lines[*first].no
                        ),
                    ))
                }
                Some(_) => {}
                None => {
                    self.eigen.insert(mode.number, (i, mode));
                }
            }
        }
        Ok(end)
    }

    /// Section 4.3 item 4: the component labels after `FREQUENCY`, then
    /// rows of mode, frequency and one value per label, up to `TOTAL`.
    fn participation(&mut self, title: usize) -> Result<usize> {
        if let Some((first, _)) = &self.mpf {
            return Err(self.err(
                title,
                format!(
                    "a second MODAL PARTICIPATION FACTORS table (the first is at line {}): \
                     several subcases are not supported",
                    self.lines[*first].no
                ),
            ));
        }
        let span = (title + 1 + lex::MAX_HEADING).min(self.lines.len());
        let heading = (title + 1..span).find(|&i| {
            let t = self.lines[i].tokens();
            t.contains(&"MODE") && t.contains(&"FREQUENCY")
        });
        let Some(h) = heading else {
            return Err(self.err(
                title,
                "the MODAL PARTICIPATION FACTORS table has no `MODE ... FREQUENCY` heading".into(),
            ));
        };
        let toks = self.lines[h].tokens();
        let labels = &toks[toks.iter().position(|t| *t == "FREQUENCY").unwrap_or(0) + 1..];
        let mut columns = Vec::with_capacity(labels.len());
        let mut last = None;
        for l in labels {
            match COMPONENTS.iter().position(|c| c == l) {
                Some(c) if last.is_none_or(|p| c > p) => {
                    columns.push(c);
                    last = Some(c);
                }
                _ => {
                    return Err(self.err(
                        h,
                        format!(
                            "MODAL PARTICIPATION FACTORS column `{l}`: the columns must be a \
                             subset of T1 T2 T3 R1 R2 R3, in that order"
                        ),
                    ))
                }
            }
        }
        let n = columns.len();
        let is_row = |t: &[&str]| {
            t.len() == 2 + n
                && parse_int(t[0]).is_some()
                && t[1..].iter().all(|x| lex::parse_number(x).is_some())
        };
        let (rows, end) = lex::table(self.lines, title, is_row, is_title);
        let mut table = BTreeMap::new();
        for (i, t) in rows {
            let mode = parse_int(t[0]).unwrap_or(0);
            let mut row = [0.0; 6];
            for (c, x) in columns.iter().zip(&t[2..]) {
                row[*c] = lex::parse_number(x).unwrap_or(0.0);
            }
            if table.insert(mode, row).is_some() {
                return Err(self.err(
                    i,
                    format!("MODAL PARTICIPATION FACTORS prints mode {mode} twice"),
                ));
            }
        }
        self.mpf = Some((title, table));
        Ok(end)
    }

    /// Section 4.3 item 5: the table of the mode whose number ends the
    /// title line; segments of one mode are merged.
    fn eigenvector(&mut self, title: usize) -> Result<usize> {
        let t = self.lines[title].tokens();
        let mode = t.last().and_then(|x| parse_int(x)).ok_or_else(|| {
            self.err(
                title,
                "the REAL EIGENVECTOR title does not end with a mode number".into(),
            )
        })?;
        let is_row = |t: &[&str]| {
            t.len() >= 3
                && parse_int(t[0]).is_some()
                && t[1].bytes().all(|b| b.is_ascii_uppercase())
                && t.len() == if t[1] == "G" { 8 } else { 3 }
                && t[2..].iter().all(|x| lex::parse_number(x).is_some())
        };
        let (rows, end) = lex::table(self.lines, title, is_row, is_title);
        let table = self.vectors.entry(mode).or_default();
        for (i, t) in rows.into_iter().filter(|(_, t)| t[1] == "G") {
            let grid = parse_int(t[0]).unwrap_or(0);
            let mut row = [0.0; 6];
            for (r, x) in row.iter_mut().zip(&t[2..]) {
                *r = lex::parse_number(x).unwrap_or(0.0);
            }
            if table.insert(grid, row).is_some() {
                return Err(at(
                    self.file,
                    self.lines[i].no,
                    format!("REAL EIGENVECTOR {mode} prints GRID {grid} twice"),
                ));
            }
        }
        Ok(end)
    }

    /// The required blocks (4.1), the mode numbering (4.3 item 2) and the
    /// MEFFMASS reference point (4.3 item 3).
    /// `p` names the parent grid in the requests.
    fn finish(self, p: String) -> Result<F06> {
        let file = self.file;
        let mut errors = Vec::new();
        if self.eigen.is_empty() {
            errors.push(at(
                file,
                0,
                "no REAL EIGENVALUES table in the .f06: not a SOL 103 normal-modes result".into(),
            ));
        }
        if self.weight.is_none() {
            errors.push(at(
                file,
                0,
                format!(
                    "no OUTPUT FROM GRID POINT WEIGHT GENERATOR in the .f06: add PARAM,GRDPNT,{p} \
                     to the bulk data"
                ),
            ));
        }
        if self.mpf.is_none() {
            errors.push(at(
                file,
                0,
                format!(
                    "no MODAL PARTICIPATION FACTORS table in the .f06: add \
                     MEFFMASS(GRID={p},PARTFAC,SUMMARY)=YES (or MEFFMASS(GRID={p},ALL)=YES) to \
                     the case control"
                ),
            ));
        }
        let point = self.lines.iter().find_map(|l| {
            if !has(l.text, b'A', MEFFMASS_POINT) {
                return None;
            }
            let pos = l.text.find(MEFFMASS_POINT)?;
            let rest = &l.text[pos + MEFFMASS_POINT.len()..];
            Some((
                l.no,
                rest.split(' ').find(|t| !t.is_empty()).and_then(parse_int),
            ))
        });
        let meffmass_point = match point {
            None => {
                errors.push(at(
                    file,
                    0,
                    format!(
                        "the MEFFMASS summary (AT REFERENCE POINT ...) is missing: add \
                         MEFFMASS(GRID={p},ALL)=YES to the case control"
                    ),
                ));
                0
            }
            Some((no, None)) => {
                errors.push(at(
                    file,
                    no,
                    "`AT REFERENCE POINT` is not followed by a grid id".into(),
                ));
                0
            }
            Some((_, Some(n))) => n,
        };
        // Mode numbers are exactly 1..N.
        for (k, (&number, (i, _))) in self.eigen.iter().enumerate() {
            if number as usize != k + 1 {
                errors.push(at(
                    file,
                    self.lines[*i].no,
                    format!(
                        "REAL EIGENVALUES: mode {number} where mode {} is expected (mode \
                         numbers must be 1 to N)",
                        k + 1
                    ),
                ));
                break;
            }
        }
        let modes: Vec<RealMode> = self.eigen.into_values().map(|(_, m)| m).collect();
        let mut participation = Vec::new();
        // Without modes the participation rows have nothing to match.
        if let (Some((title, table)), false) = (&self.mpf, modes.is_empty()) {
            let no = self.lines[*title].no;
            for m in &modes {
                match table.get(&m.number) {
                    Some(row) => participation.push(*row),
                    None => errors.push(at(
                        file,
                        no,
                        format!(
                            "MODAL PARTICIPATION FACTORS has no row for mode {}",
                            m.number
                        ),
                    )),
                }
            }
            if let Some(extra) = table.keys().find(|&&k| k == 0 || k as usize > modes.len()) {
                errors.push(at(
                    file,
                    no,
                    format!(
                        "MODAL PARTICIPATION FACTORS prints mode {extra}, which REAL \
                         EIGENVALUES does not have"
                    ),
                ));
            }
        }
        if let Some(e) = Error::collect(errors) {
            return Err(e);
        }
        Ok(F06 {
            file: file.to_string(),
            weight: self.weight.unwrap_or(WeightGenerator {
                reference_point: 0,
                mo: [[0.0; 6]; 6],
            }),
            modes,
            meffmass_point,
            participation,
            eigenvectors: self.vectors,
        })
    }
}

impl F06 {
    /// The same data in SI units (section 4.5), for a run in consistent
    /// units with `length_scale` metres and `mass_scale` kilograms per
    /// model unit, time in seconds. With `s = [sqrt(ms); 3] ++
    /// [sqrt(ms) ls; 3]`: `MO[i][j] x s_i s_j` (translation block x ms,
    /// coupling x ms ls, rotation x ms ls^2), participation columns x `s`,
    /// eigenvector components / `s` (mass normalisation gives the modal
    /// coordinate the unit sqrt(mass) x length). Frequencies, eigenvalues
    /// and the (unit) generalized masses are unchanged; reference points
    /// are ids. Both scales must be finite and positive.
    pub fn to_si(&self, length_scale: f64, mass_scale: f64) -> Result<F06> {
        for (name, v) in [("length_scale", length_scale), ("mass_scale", mass_scale)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Argument {
                    context: format!("{}: units", self.file),
                    reason: format!("{name} = {v} must be finite and positive"),
                });
            }
        }
        let t = mass_scale.sqrt();
        let s = [
            t,
            t,
            t,
            t * length_scale,
            t * length_scale,
            t * length_scale,
        ];
        let mut out = self.clone();
        for (i, row) in out.weight.mo.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v *= s[i] * s[j];
            }
        }
        for row in &mut out.participation {
            row.iter_mut().zip(&s).for_each(|(v, s)| *v *= s);
        }
        for row in out.eigenvectors.values_mut().flat_map(|m| m.values_mut()) {
            row.iter_mut().zip(&s).for_each(|(v, s)| *v /= s);
        }
        Ok(out)
    }

    /// The printed row of `grid` in `mode` (`T1 T2 T3 R1 R2 R3`, model
    /// units), or the error that names the missing table or row and the
    /// case-control request that prints it.
    pub fn shape(&self, mode: u32, grid: u32) -> Result<[f64; 6]> {
        let table = self.eigenvectors.get(&mode).ok_or_else(|| {
            at(
                &self.file,
                0,
                format!(
                    "no REAL EIGENVECTOR table for mode {mode}: add DISPLACEMENT(PRINT)=ALL \
                     (or a SET with the port grids) to the case control"
                ),
            )
        })?;
        table.get(&grid).copied().ok_or_else(|| {
            at(
                &self.file,
                0,
                format!(
                    "REAL EIGENVECTOR {mode} has no row for GRID {grid}: add it to the \
                     DISPLACEMENT output set"
                ),
            )
        })
    }

    /// Checks the first `n` modes for a body clamped at `parent_grid`
    /// (sections 4.1 and 4.6 step 9): there are that many modes, each is
    /// mass normalised (`abs(g - 1) <= 1e-4`), has `RADIANS > 0`, has an
    /// eigenvector table, and, where the table prints the parent grid,
    /// does not move it (components at most `1e-6` times the mode's
    /// largest). Every failure is reported.
    pub fn check_kept(&self, n: usize, parent_grid: u32) -> Result<()> {
        if n > self.modes.len() {
            return Err(at(
                &self.file,
                0,
                format!("modes = {n} but the .f06 has {} modes", self.modes.len()),
            ));
        }
        let clamp = "the model must be clamped at the parent grid (SPC1 123456 on it)";
        let mut errors = Vec::new();
        for m in &self.modes[..n] {
            let k = m.number;
            let g = m.generalized_mass;
            if (g - 1.0).abs() > MASS_NORM_TOL {
                errors.push(at(
                    &self.file,
                    0,
                    format!(
                        "mode {k} has generalized mass {g}: the modes must be mass normalised \
                         (NORM = MASS on EIGRL/EIGR)"
                    ),
                ));
            }
            if m.radians <= 0.0 {
                errors.push(at(
                    &self.file,
                    0,
                    format!("mode {k} has RADIANS = {} <= 0: {clamp}", m.radians),
                ));
            }
            let Some(table) = self.eigenvectors.get(&k) else {
                errors.extend(self.shape(k, parent_grid).err());
                continue;
            };
            let largest = table.values().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
            if let Some(row) = table.get(&parent_grid) {
                if row.iter().any(|v| v.abs() > CLAMP_TOL * largest) {
                    errors.push(at(
                        &self.file,
                        0,
                        format!("mode {k} moves GRID {parent_grid}: {clamp}"),
                    ));
                }
            }
        }
        Error::collect(errors).map_or(Ok(()), Err)
    }
}
