//! The `.bdf` reader (SUPERELEMENTS.md section 4.4).
//!
//! Reads the bulk data of a NASTRAN input deck far enough to place the
//! grids of a superelement: `GRID` positions and displacement axes, with
//! `CORD2R` systems (defined in other `CORD2R` systems to any depth)
//! resolved to the basic system, and the `PARAM WTMASS` check. Every other
//! card is skipped. Lengths stay in the deck's own unit (`Lu`, 4.5): the
//! body's `length_scale` converts them to metres where the body is built.

mod cards;

use std::collections::BTreeMap;

use crate::error::Result;
use cards::{echo, err, integer, real, Card};

/// A 3x3 direction-cosine matrix, row-major: `t[i][j]` is component `i`
/// (basic X, Y, Z) of axis `j` (local x, y, z), so its columns are the
/// local unit axes in basic and `x_basic = origin + t x_local`.
pub type Axes = [[f64; 3]; 3];

/// The identity axes of the basic system (CID 0).
const BASIC: Axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A rectangular coordinate system (`CORD2R`) resolved to basic.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordSystem {
    /// Coordinate system id (`CID`, > 0).
    pub id: u64,
    /// The system it was defined in (`RID`; 0 is basic).
    pub reference: u64,
    /// Origin in basic, in the deck's length unit.
    pub origin: [f64; 3],
    /// Axes in basic (columns, see [`Axes`]); orthonormal, right-handed.
    pub axes: Axes,
    /// 1-based line of the card.
    pub line: usize,
}

/// A grid point (`GRID`) placed in basic.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Grid id (`ID`, > 0).
    pub id: u64,
    /// The system its coordinates were given in (`CP`; 0 is basic).
    pub cp: u64,
    /// Position in basic, in the deck's length unit (not yet scaled to m).
    pub position: [f64; 3],
    /// The system of its displacements (`CD`; 0 is basic).
    pub cd: u64,
    /// Displacement axes in basic: `T(CD)` (columns, see [`Axes`]). The
    /// `.f06` eigenvector rows of this grid are in these axes.
    pub axes: Axes,
    /// 1-based line of the card.
    pub line: usize,
}

/// What a `.bdf` gives a NASTRAN body: its grids and coordinate systems,
/// in basic, lengths in the deck's unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Bdf {
    /// The file name used in messages.
    pub file: String,
    /// The grids, by id.
    pub grids: BTreeMap<u64, Grid>,
    /// The `CORD2R` systems, by id.
    pub systems: BTreeMap<u64, CoordSystem>,
}

impl Bdf {
    /// Reads the `.bdf` at `path`.
    pub fn read(path: &std::path::Path) -> Result<Bdf> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path)
            .map_err(|e| err(&file, 0, format!("cannot read the file: {e}")).with_source(e))?;
        Bdf::parse(&file, &bytes)
    }

    /// Reads a `.bdf` held in memory; `file` names it in messages.
    pub fn parse(file: &str, bytes: &[u8]) -> Result<Bdf> {
        let cards = cards::cards(file, bytes)?;
        let mut kinds: BTreeMap<u64, (String, usize)> = BTreeMap::new();
        let mut raw_systems: BTreeMap<u64, RawSystem> = BTreeMap::new();
        let mut raw_grids: BTreeMap<u64, RawGrid> = BTreeMap::new();
        for card in &cards {
            let c = CardReader { file, card };
            match card.name.as_str() {
                "GRID" => {
                    let g = RawGrid {
                        id: c.id(0, "ID")?,
                        cp: c.cid(1, "CP")?,
                        x: c.point(2, ["X1", "X2", "X3"])?,
                        cd: c.cid(5, "CD")?,
                        line: card.line,
                    };
                    if let Some(first) = raw_grids.get(&g.id) {
                        return Err(c.error(format!(
                            "GRID {} is defined twice (first at line {})",
                            g.id, first.line
                        )));
                    }
                    raw_grids.insert(g.id, g);
                }
                "CORD2R" => {
                    let s = RawSystem {
                        id: c.id(0, "CID")?,
                        reference: c.cid(1, "RID")?,
                        a: c.point(2, ["A1", "A2", "A3"])?,
                        b: c.point(5, ["B1", "B2", "B3"])?,
                        c: c.point(8, ["C1", "C2", "C3"])?,
                        line: card.line,
                    };
                    c.define(&mut kinds, s.id)?;
                    raw_systems.insert(s.id, s);
                }
                "PARAM" => {
                    let name = c.text(0).to_ascii_uppercase();
                    if name == "WTMASS" {
                        let w = c.real(1, "V1")?;
                        if w != 1.0 {
                            return Err(c.error(format!(
                                "PARAM WTMASS = {} is not supported: remove it and set \
                                 the body's mass_scale (kg per mass unit) instead",
                                echo(c.text(1))
                            )));
                        }
                    }
                }
                name if name.starts_with("CORD") => {
                    // Another kind of system: known so that a reference to it
                    // is refused by name. CORD1x cards define two systems.
                    c.define(&mut kinds, c.id(0, "CID")?)?;
                    if name.starts_with("CORD1") && !c.text(4).is_empty() {
                        c.define(&mut kinds, c.id(4, "CID")?)?;
                    }
                }
                _ => {}
            }
        }
        let systems = resolve_systems(file, &raw_systems, &kinds)?;
        let mut grids = BTreeMap::new();
        for g in raw_grids.values() {
            let place = |cid: u64, what: &str| lookup(file, g.line, &systems, &kinds, cid, what);
            let (origin, t_cp) = place(g.cp, &format!("GRID {} CP", g.id))?;
            let (_, axes) = place(g.cd, &format!("GRID {} CD", g.id))?;
            let position = to_basic(origin, &t_cp, g.x);
            if position.iter().any(|v| !v.is_finite()) {
                return Err(err(
                    file,
                    g.line,
                    format!("GRID {}: its basic position overflows a double", g.id),
                ));
            }
            grids.insert(
                g.id,
                Grid {
                    id: g.id,
                    cp: g.cp,
                    position,
                    cd: g.cd,
                    axes,
                    line: g.line,
                },
            );
        }
        Ok(Bdf {
            file: file.to_string(),
            grids,
            systems,
        })
    }

    /// The grid `id`, or the error `GRID id is not in the .bdf`.
    pub fn grid(&self, id: u64) -> Result<&Grid> {
        self.grids
            .get(&id)
            .ok_or_else(|| err(&self.file, 0, format!("GRID {id} is not in the .bdf")))
    }
}

/// A `GRID` as written.
struct RawGrid {
    id: u64,
    cp: u64,
    x: [f64; 3],
    cd: u64,
    line: usize,
}

/// A `CORD2R` as written: points `A`, `B`, `C` in system `reference`.
struct RawSystem {
    id: u64,
    reference: u64,
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    line: usize,
}

/// Field access for one card, with errors naming the card and the field.
struct CardReader<'a> {
    file: &'a str,
    card: &'a Card,
}

impl CardReader<'_> {
    /// Data field `k` (0 is card field 2), blank past the end.
    fn text(&self, k: usize) -> &str {
        self.card.fields.get(k).map_or("", |f| f.text.as_str())
    }

    fn line_of(&self, k: usize) -> usize {
        self.card.fields.get(k).map_or(self.card.line, |f| f.line)
    }

    fn error(&self, reason: String) -> crate::Error {
        err(self.file, self.card.line, reason)
    }

    fn field_error(&self, k: usize, label: &str, reason: String) -> crate::Error {
        err(
            self.file,
            self.line_of(k),
            format!("{} field {} ({label}): {reason}", self.card.name, k + 2),
        )
    }

    fn integer(&self, k: usize, label: &str) -> Result<Option<i64>> {
        integer(self.text(k)).map_err(|r| self.field_error(k, label, r))
    }

    /// A required positive id.
    fn id(&self, k: usize, label: &str) -> Result<u64> {
        match self.integer(k, label)? {
            Some(v) if v > 0 => Ok(v as u64),
            Some(v) => Err(self.field_error(k, label, format!("{v} must be positive"))),
            None => Err(self.field_error(k, label, "is blank; an id is required".into())),
        }
    }

    /// A coordinate system reference, blank = 0 (basic).
    fn cid(&self, k: usize, label: &str) -> Result<u64> {
        match self.integer(k, label)? {
            None => Ok(0),
            Some(v) if v >= 0 => Ok(v as u64),
            Some(v) => Err(self.field_error(k, label, format!("{v} must not be negative"))),
        }
    }

    fn real(&self, k: usize, label: &str) -> Result<f64> {
        real(self.text(k)).map_err(|r| self.field_error(k, label, r))
    }

    fn point(&self, k: usize, labels: [&str; 3]) -> Result<[f64; 3]> {
        Ok([
            self.real(k, labels[0])?,
            self.real(k + 1, labels[1])?,
            self.real(k + 2, labels[2])?,
        ])
    }

    /// Records system `id` as defined by this card; a second definition is an error.
    fn define(&self, kinds: &mut BTreeMap<u64, (String, usize)>, id: u64) -> Result<()> {
        if let Some((kind, line)) = kinds.get(&id) {
            return Err(self.error(format!(
                "coordinate system {id} is defined twice (first by {kind} at line {line})"
            )));
        }
        kinds.insert(id, (self.card.name.clone(), self.card.line));
        Ok(())
    }
}

/// The origin and axes of system `cid` (0 = basic), or an error naming
/// `what` refers to it: a missing system, or one that is not `CORD2R`.
fn lookup(
    file: &str,
    line: usize,
    systems: &BTreeMap<u64, CoordSystem>,
    kinds: &BTreeMap<u64, (String, usize)>,
    cid: u64,
    what: &str,
) -> Result<([f64; 3], Axes)> {
    if cid == 0 {
        return Ok(([0.0; 3], BASIC));
    }
    if let Some(s) = systems.get(&cid) {
        return Ok((s.origin, s.axes));
    }
    Err(err(
        file,
        line,
        match kinds.get(&cid) {
            Some((kind, at)) => {
                format!("{what} = {cid} is a {kind} (line {at}): only CORD2R systems are supported")
            }
            None => format!("{what} = {cid}: coordinate system {cid} is not in the .bdf"),
        },
    ))
}

/// Resolves every `CORD2R` to basic, each reference chain followed without
/// recursion (a chain may be as long as the file) and a cycle refused.
fn resolve_systems(
    file: &str,
    raw: &BTreeMap<u64, RawSystem>,
    kinds: &BTreeMap<u64, (String, usize)>,
) -> Result<BTreeMap<u64, CoordSystem>> {
    let mut done: BTreeMap<u64, CoordSystem> = BTreeMap::new();
    for &start in raw.keys() {
        // Walk up to a resolved system, basic or a fault; `chain` holds
        // the systems met, the first to resolve last.
        let mut chain: Vec<u64> = Vec::new();
        let mut met = std::collections::BTreeSet::new();
        let mut cid = start;
        while cid != 0 && !done.contains_key(&cid) {
            let Some(s) = raw.get(&cid) else { break };
            if !met.insert(cid) {
                let path: Vec<String> = chain.iter().map(u64::to_string).collect();
                return Err(err(
                    file,
                    s.line,
                    format!(
                        "CORD2R {cid}: its reference systems form a cycle ({} -> {cid})",
                        path.join(" -> ")
                    ),
                ));
            }
            chain.push(cid);
            cid = s.reference;
        }
        for &id in chain.iter().rev() {
            let s = &raw[&id];
            let what = format!("CORD2R {id} RID");
            let (origin, t) = lookup(file, s.line, &done, kinds, s.reference, &what)?;
            let system = frame(
                file,
                s,
                to_basic(origin, &t, s.a),
                to_basic(origin, &t, s.b),
                to_basic(origin, &t, s.c),
            )?;
            done.insert(id, system);
        }
    }
    Ok(done)
}

/// The system of a `CORD2R` from its points in basic: `e_z` along `B - A`,
/// `e_y = e_z x (C - A)` normalised, `e_x = e_y x e_z`, origin `A`.
fn frame(file: &str, s: &RawSystem, a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Result<CoordSystem> {
    let fail = |reason: &str| err(file, s.line, format!("CORD2R {}: {reason}", s.id));
    let ab = sub(b, a);
    let ac = sub(c, a);
    let scale = norm(ab).max(norm(ac));
    if !scale.is_finite() || a.iter().any(|v| !v.is_finite()) {
        return Err(fail("its points overflow a double once in basic"));
    }
    if norm(ab) == 0.0 {
        return Err(fail("A = B: the z axis has no direction"));
    }
    let ez = unit(ab);
    let y = cross(ez, ac);
    // C within 1e-12 of the axis direction (relative to |C - A|) fixes no x-z plane.
    if norm(y) <= 1e-12 * norm(ac) || norm(ac) == 0.0 {
        return Err(fail(
            "C is on the z axis (line A-B): it does not fix the x-z plane",
        ));
    }
    let ey = unit(y);
    let ex = cross(ey, ez);
    let mut axes = [[0.0; 3]; 3];
    for (j, e) in [ex, ey, ez].iter().enumerate() {
        for i in 0..3 {
            axes[i][j] = e[i];
        }
    }
    Ok(CoordSystem {
        id: s.id,
        reference: s.reference,
        origin: a,
        axes,
        line: s.line,
    })
}

/// `origin + t x`.
fn to_basic(origin: [f64; 3], t: &Axes, x: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| origin[i] + t[i][0] * x[0] + t[i][1] * x[1] + t[i][2] * x[2])
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| a[i] - b[i])
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    a[0].hypot(a[1]).hypot(a[2])
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    a.map(|v| v / n)
}
