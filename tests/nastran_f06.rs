//! The `.f06` reader on the real SOL 103 fixture (SUPERELEMENTS.md 4.8):
//! the printed tables read exactly, page breaks inside a table, each
//! required error with its table and request, and a mutation sweep that
//! must never panic or hang.

use sdt_core::io::nastran::f06::{self, F06};

const FIXTURE: &[u8] = include_bytes!("fixtures/nastran/rod_2cbar_sol103.f06");
const NAME: &str = "rod.f06";

fn fixture() -> F06 {
    f06::parse(NAME, FIXTURE, Some(1)).expect("the fixture reads")
}

/// The fixture's lines (CRLF removed) and a rebuilt file from them.
fn lines() -> Vec<String> {
    std::str::from_utf8(FIXTURE)
        .unwrap()
        .split('\n')
        .map(|l| l.trim_end_matches('\r').to_string())
        .collect()
}

fn join(lines: &[String]) -> Vec<u8> {
    lines.join("\r\n").into_bytes()
}

/// The error message of a parse of `lines`.
fn error_of(lines: &[String]) -> String {
    f06::parse(NAME, &join(lines), Some(1))
        .unwrap_err()
        .to_string()
}

/// The fixture without the lines `from..to` (1-based, inclusive).
fn without(from: usize, to: usize) -> Vec<String> {
    let mut l = lines();
    l.drain(from - 1..to);
    l
}

fn find(lines: &[String], text: &str) -> usize {
    lines.iter().position(|l| l.contains(text)).unwrap()
}

/// Check 1: the weight generator, read exactly.
#[test]
fn weight_generator() {
    let f = fixture();
    assert_eq!(f.weight.reference_point, 0);
    let mo = f.weight.mo;
    assert_eq!([mo[0][0], mo[1][1], mo[2][2]], [21.20575; 3]);
    assert_eq!(mo[1][5], 10.60287);
    assert_eq!(mo[2][4], -10.60287);
    assert_eq!(mo[5][1], 10.60287);
    assert_eq!(mo[4][4], 7.952155);
    assert_eq!(mo[5][5], 7.952155);
    assert_eq!(mo[3], [0.0; 6]);
    assert!(mo.iter().all(|row| row[3] == 0.0));
    // pyNastran's mass of the deck, to 7 digits.
    assert!((mo[0][0] - 21.2057504).abs() / 21.2057504 < 5e-7);
}

/// Half a unit in the 7th significant digit of a printed value.
fn half_ulp(x: f64) -> f64 {
    0.5 * 10f64.powf(x.abs().log10().floor() - 6.0)
}

/// Check 2: the RADIANS column and EIGENVALUE = RADIANS^2 to print
/// precision: within half a unit of the printed EIGENVALUE plus the
/// rounding of RADIANS carried through the square (the largest relative
/// gap, mode 4, is 5.02e-7).
#[test]
fn eigenvalues() {
    let f = fixture();
    let radians: Vec<f64> = f.modes.iter().map(|m| m.radians).collect();
    assert_eq!(radians, [400.2596, 400.2596, 2010.296, 2010.297, 7794.115]);
    for (j, m) in f.modes.iter().enumerate() {
        assert_eq!(m.number as usize, j + 1);
        assert_eq!(m.generalized_mass, 1.0);
        let gap = (m.eigenvalue - m.radians * m.radians).abs();
        let bound = half_ulp(m.eigenvalue) + 2.0 * m.radians * half_ulp(m.radians);
        assert!(gap <= bound, "mode {}: {gap:e} > {bound:e}", m.number);
        assert!(gap / m.eigenvalue <= 5.1e-7, "mode {}", m.number);
    }
    assert_eq!(f.modes[4].cycles, 1240.472);
    assert_eq!(f.modes[4].generalized_stiffness, 6.074822e7);
}

/// Check 3: the MEFFMASS point, the participation factors and an eigenvector.
#[test]
fn participation_and_eigenvectors() {
    let f = fixture();
    assert_eq!(f.meffmass_point, 1);
    assert_eq!(f.participation.len(), 5);
    assert_eq!(
        f.participation[0],
        [
            -1.934759E-17,
            -3.462030,
            1.732009E-10,
            0.0,
            -1.388099E-10,
            -2.774607
        ]
    );
    assert_eq!(f.participation[4][0], 3.930588);
    assert_eq!(
        f.shape(3, 3).unwrap(),
        [
            -1.887152E-17,
            0.1833773,
            5.774564E-11,
            0.0,
            -4.337550E-10,
            1.377434
        ]
    );
    assert_eq!(f.eigenvectors.len(), 5);
    for (mode, rows) in &f.eigenvectors {
        assert_eq!(
            rows.keys().copied().collect::<Vec<_>>(),
            [1, 2, 3],
            "mode {mode}"
        );
        assert_eq!(rows[&1], [0.0; 6]);
    }
    assert_eq!(f.shape(1, 3).unwrap()[5], -5.667002e-1);
    f.check_kept(5, 1).unwrap();
}

/// Check 9: a page header and the repeated heading inside an eigenvector
/// table (and inside the eigenvalue and participation tables) change nothing.
#[test]
fn page_break_inside_tables() {
    let page = [
        "1    MSC.NASTRAN JOB CREATED ON 08-JUL-14 AT 18:03:02                          JULY   8, 2014  MD NASTRAN   4/27/11   PAGE    99",
        "     DEFAULT",
        "0                                                                                                            SUBCASE 1",
    ];
    let mut l = lines();
    // Between GRID 2 and GRID 3 of mode 1.
    let title = find(&l, "R E A L   E I G E N V E C T O R   N O .          1");
    let mut insert: Vec<String> = page.iter().map(|s| s.to_string()).collect();
    insert.extend(l[title - 1..title + 3].iter().cloned());
    let at = title + 5;
    assert!(l[at - 1].trim_start().starts_with("2      G"));
    l.splice(at..at, insert);
    // Between modes 2 and 3 of the eigenvalue table, with its headings.
    let ev = find(&l, "R E A L   E I G E N V A L U E S");
    let mut insert: Vec<String> = page.iter().map(|s| s.to_string()).collect();
    insert.push(" ".into());
    insert.extend(l[ev..ev + 3].iter().cloned());
    l.splice(ev + 5..ev + 5, insert);
    // Between modes 4 and 5 of the participation factors.
    let mpf = find(&l, "MODAL PARTICIPATION FACTORS");
    let mut insert: Vec<String> = page.iter().map(|s| s.to_string()).collect();
    insert.extend(l[mpf..mpf + 5].iter().cloned());
    l.splice(mpf + 9..mpf + 9, insert);
    let moved = f06::parse(NAME, &join(&l), Some(1)).unwrap();
    assert_eq!(moved.eigenvectors, fixture().eigenvectors);
    assert_eq!(moved.modes, fixture().modes);
    assert_eq!(moved.participation, fixture().participation);
    assert_eq!(moved.weight, fixture().weight);
    // LF line endings read alike.
    assert_eq!(
        f06::parse(NAME, l.join("\n").as_bytes(), Some(1)).unwrap(),
        moved
    );
}

/// Check 10: each required table removed gives its error, naming the
/// table and the request that prints it.
#[test]
fn missing_tables() {
    let l = lines();
    let ev = find(&l, "R E A L   E I G E N V A L U E S") + 1;
    assert_eq!(
        error_of(&without(ev, ev + 7)),
        "rod.f06: no REAL EIGENVALUES table in the .f06: not a SOL 103 normal-modes result"
    );
    let gp = find(&l, "W E I G H T   G E N E R A T O R") + 1;
    assert_eq!(
        error_of(&without(gp, gp + 29)),
        "rod.f06: no OUTPUT FROM GRID POINT WEIGHT GENERATOR in the .f06: add PARAM,GRDPNT,1 \
         to the bulk data"
    );
    let mpf = find(&l, "MODAL PARTICIPATION FACTORS") + 1;
    assert_eq!(
        error_of(&without(mpf, mpf + 11)),
        "rod.f06: no MODAL PARTICIPATION FACTORS table in the .f06: add \
         MEFFMASS(GRID=1,PARTFAC,SUMMARY)=YES (or MEFFMASS(GRID=1,ALL)=YES) to the case control"
    );
    let rp = find(&l, "AT REFERENCE POINT") + 1;
    assert_eq!(
        error_of(&without(rp, rp)),
        "rod.f06: the MEFFMASS summary (AT REFERENCE POINT ...) is missing: add \
         MEFFMASS(GRID=1,ALL)=YES to the case control"
    );
    // All at once: every one reported.
    let mut all = l.clone();
    for title in [
        "R E A L   E I G E N V A L U E S",
        "W E I G H T   G E N E R A T O R",
        "MODAL PARTICIPATION FACTORS",
        "AT REFERENCE POINT",
    ] {
        let i = find(&all, title);
        all[i] = String::new();
    }
    assert_eq!(error_of(&all).lines().count(), 4);
    // Without a parent grid the requests say `P`.
    let e = f06::parse(NAME, &join(&all), None).unwrap_err().to_string();
    assert!(e.contains("add PARAM,GRDPNT,P to the bulk data"), "{e}");
    assert!(
        e.contains("add MEFFMASS(GRID=P,ALL)=YES to the case control"),
        "{e}"
    );

    // The eigenvector table of mode 3 removed.
    let v3 = find(&l, "R E A L   E I G E N V E C T O R   N O .          3") + 1;
    let f = f06::parse(NAME, &join(&without(v3, v3 + 5)), Some(1)).unwrap();
    assert_eq!(
        f.check_kept(5, 1).unwrap_err().to_string(),
        "rod.f06: no REAL EIGENVECTOR table for mode 3: add DISPLACEMENT(PRINT)=ALL (or a SET \
         with the port grids) to the case control"
    );
    f.check_kept(2, 1).unwrap();
    assert_eq!(
        f.shape(3, 2).unwrap_err().to_string(),
        "rod.f06: no REAL EIGENVECTOR table for mode 3: add DISPLACEMENT(PRINT)=ALL (or a SET \
         with the port grids) to the case control"
    );
    // GRID 3's row of mode 2 removed.
    let v2 = find(&l, "R E A L   E I G E N V E C T O R   N O .          2") + 1;
    let f = f06::parse(NAME, &join(&without(v2 + 5, v2 + 5)), None).unwrap();
    assert_eq!(
        f.shape(2, 3).unwrap_err().to_string(),
        "rod.f06: REAL EIGENVECTOR 2 has no row for GRID 3: add it to the DISPLACEMENT output set"
    );
    assert!(f.shape(1, 3).is_ok());
}

/// Check 10: too many modes, a non-clamped parent, an unnormalised mode,
/// a FATAL MESSAGE line.
#[test]
fn kept_mode_errors() {
    let f = fixture();
    assert_eq!(
        f.check_kept(6, 1).unwrap_err().to_string(),
        "rod.f06: modes = 6 but the .f06 has 5 modes"
    );
    // GRID 2 moves in every mode; mode 1's largest is 0.5667002.
    let e = f.check_kept(2, 2).unwrap_err().to_string();
    assert_eq!(
        e,
        "rod.f06: mode 1 moves GRID 2: the model must be clamped at the parent grid (SPC1 123456 on it)\n\
         rod.f06: mode 2 moves GRID 2: the model must be clamped at the parent grid (SPC1 123456 on it)"
    );
    // A parent grid that the tables do not print is not checked here.
    f.check_kept(5, 7).unwrap();
    // GRID 1 of mode 4 given a component just above 1e-6 of the largest (1.377434).
    let mut l = lines();
    let v4 = find(&l, "R E A L   E I G E N V E C T O R   N O .          4");
    l[v4 + 3] = l[v4 + 3].replacen("0.0          ", "1.4E-06      ", 1);
    let e = f06::parse(NAME, &join(&l), Some(1))
        .unwrap()
        .check_kept(5, 1)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "rod.f06: mode 4 moves GRID 1: the model must be clamped at the parent grid (SPC1 123456 on it)"
    );
    l[v4 + 3] = l[v4 + 3].replacen("1.4E-06", "1.3E-06", 1);
    f06::parse(NAME, &join(&l), Some(1))
        .unwrap()
        .check_kept(5, 1)
        .unwrap();

    // Generalized mass 1.0002 on mode 2; RADIANS <= 0 on mode 5.
    let mut l = lines();
    let ev = find(&l, "R E A L   E I G E N V A L U E S");
    l[ev + 4] = l[ev + 4].replacen("1.000000E+00", "1.000200E+00", 1);
    l[ev + 7] = l[ev + 7].replacen("7.794115E+03", "0.000000E+00", 1);
    let f = f06::parse(NAME, &join(&l), Some(1)).unwrap();
    assert_eq!(
        f.check_kept(5, 1).unwrap_err().to_string(),
        "rod.f06: mode 2 has generalized mass 1.0002: the modes must be mass normalised (NORM = MASS on EIGRL/EIGR)\n\
         rod.f06: mode 5 has RADIANS = 0 <= 0: the model must be clamped at the parent grid (SPC1 123456 on it)"
    );
    f.check_kept(1, 1).unwrap();
    // 1 + 1e-4 passes.
    l[ev + 4] = l[ev + 4].replacen("1.000200E+00", "1.000100E+00", 1);
    f06::parse(NAME, &join(&l), Some(1))
        .unwrap()
        .check_kept(4, 1)
        .unwrap();

    let mut l = lines();
    l.insert(300, " *** USER FATAL MESSAGE 9050 (SEKRRS)".into());
    assert_eq!(
        error_of(&l),
        "rod.f06:301: the run failed: `*** USER FATAL MESSAGE 9050 (SEKRRS)`"
    );
}

/// Section 4.3: repeated and inconsistent blocks.
#[test]
fn inconsistent_blocks() {
    let l = lines();
    // A second, different weight generator output.
    let gp = find(&l, "W E I G H T   G E N E R A T O R");
    let mut twice = l.clone();
    let mut copy: Vec<String> = l[gp..gp + 9].to_vec();
    copy[3] = copy[3].replacen("2.120575E+01", "2.120576E+01", 1);
    twice.splice(gp + 30..gp + 30, copy.clone());
    assert_eq!(
        error_of(&twice),
        format!(
            "rod.f06:{}: a second grid point weight generator output differs from the \
             first: superelements are not supported",
            gp + 31
        )
    );
    // An identical copy is accepted.
    copy[3] = l[gp + 3].clone();
    let mut same = l.clone();
    same.splice(gp + 30..gp + 30, copy);
    assert_eq!(f06::parse(NAME, &join(&same), Some(1)).unwrap(), fixture());

    // A mode repeated with other values.
    let ev = find(&l, "R E A L   E I G E N V A L U E S");
    let mut rep = l.clone();
    rep.insert(
        ev + 8,
        rep[ev + 7].replacen("7.794115E+03", "7.794116E+03", 1),
    );
    assert_eq!(
        error_of(&rep),
        format!(
            "rod.f06:{}: mode 5 is printed again with other values (first at line {}): \
             several subcases are not supported",
            ev + 9,
            ev + 8
        )
    );
    // Mode numbers not 1..N.
    let mut gap = l.clone();
    gap.remove(ev + 5);
    assert!(error_of(&gap).contains("REAL EIGENVALUES: mode 4 where mode 3 is expected"));

    // A second participation factor table.
    let mpf = find(&l, "MODAL PARTICIPATION FACTORS");
    let mut two = l.clone();
    let copy: Vec<String> = l[mpf..mpf + 12].to_vec();
    two.splice(mpf + 12..mpf + 12, copy);
    assert_eq!(
        error_of(&two),
        format!(
            "rod.f06:{}: a second MODAL PARTICIPATION FACTORS table (the first is at \
             line {}): several subcases are not supported",
            mpf + 13,
            mpf + 1
        )
    );
    // A grid printed twice in one mode.
    let v5 = find(&l, "R E A L   E I G E N V E C T O R   N O .          5");
    let mut dup = l.clone();
    dup.insert(v5 + 5, l[v5 + 4].clone());
    assert_eq!(
        error_of(&dup),
        format!("rod.f06:{}: REAL EIGENVECTOR 5 prints GRID 2 twice", v5 + 6)
    );
}

/// Section 4.3 item 4: fewer participation columns (R1 dropped) read as zero.
#[test]
fn participation_subset_of_columns() {
    let mut l = lines();
    let mpf = find(&l, "MODAL PARTICIPATION FACTORS");
    for line in &mut l[mpf + 2..mpf + 10] {
        let mut t: Vec<&str> = line.split(' ').filter(|t| !t.is_empty()).collect();
        if t.len() == 8 {
            t.remove(5);
            *line = format!("   {}", t.join("   "));
        } else if t.first() == Some(&"MODE") {
            t.retain(|x| *x != "R1");
            *line = format!("    {}", t.join("   "));
        }
    }
    let f = f06::parse(NAME, &join(&l), Some(1)).unwrap();
    assert_eq!(f.participation, fixture().participation);
    // Out of order: an error naming the heading line.
    let mut bad = l.clone();
    bad[mpf + 2] = bad[mpf + 2].replacen("T1", "R3", 1);
    assert!(error_of(&bad).starts_with(&format!(
        "rod.f06:{}: MODAL PARTICIPATION FACTORS column `T2`: the columns must be a subset",
        mpf + 3
    )));
}

/// A tiny deterministic generator (xorshift64*), so that the sweep is the
/// same on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Bytes allocated and not yet freed on this thread, and their peak: a
/// reader that allocates in proportion to a number it read (a mode count,
/// a grid id) rather than to its input shows here.
struct Counting;

thread_local! {
    static LIVE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    static PEAK: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn account(add: usize, sub: usize) {
    let _ = LIVE.try_with(|l| {
        let v = l.get().saturating_add(add).saturating_sub(sub);
        l.set(v);
        let _ = PEAK.try_with(|p| p.set(p.get().max(v)));
    });
}

unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        account(layout.size(), 0);
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        account(0, layout.size());
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        account(new_size, layout.size());
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The peak of live bytes allocated by `f` on this thread, above what was
/// live when it started.
fn peak_bytes<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let base = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(base));
    let r = f();
    (PEAK.with(|p| p.get()) - base, r)
}

/// One line of a mutant: a line of the fixture, or an edited copy.
#[derive(Clone, Copy)]
enum Piece {
    Base(usize),
    Own(usize),
}

/// Mutations of the real fixture, 10^5 of them: truncations, flipped
/// bytes, deleted and duplicated lines and blocks of lines, tokens made
/// huge or odd, changed characters, and removed table titles (missing
/// tables). Each input must give `Ok` or `Err` (never a panic), and an
/// `Ok` must hold finite, consistent data that the body can be built from
/// or refused; a parse may not allocate more than 8 bytes per input byte
/// plus 64 KiB (no allocation sized by a number read), and the sweep
/// must end within 120 s (no hang; about 19 s of CPU with the optimised
/// `sdt-core` of the dev profile).
#[test]
fn mutations_never_panic_hang_or_allocate_without_bound() {
    use sdt_core::blocks::superelement::ModalDamping;
    use sdt_core::io::nastran::bdf::Bdf;
    use sdt_core::io::nastran::body::{nastran_body_data, NastranOptions};
    let base: Vec<&[u8]> = FIXTURE.split(|&b| b == b'\n').collect();
    let titles: Vec<usize> = base
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            let t = String::from_utf8_lossy(l);
            [
                "G R I D   P O I N T   W E I G H T",
                "R E A L   E I G E N V A L U E S",
                "MODAL PARTICIPATION FACTORS",
                "R E A L   E I G E N V E C T O R",
                "AT REFERENCE POINT",
                "M O\r",
            ]
            .iter()
            .any(|k| t.contains(k))
        })
        .map(|(i, _)| i)
        .collect();
    assert!(titles.len() >= 10, "{titles:?}");
    let huge: [&[u8]; 14] = [
        b"9.999999E+99999",
        b"1.0-999",
        b"-9.9+999",
        b"4294967296",
        b"4294967295",
        b"2147483647",
        b"99999999999999999999",
        b"1.0E+308",
        b"1.7976931348623157E+308",
        b"NaN",
        b"inf",
        b"0.0",
        b"-0",
        b"999999",
    ];
    let bdf = Bdf::parse(
        "rod.bdf",
        include_bytes!("fixtures/nastran/rod_2cbar_sol103.bdf"),
    )
    .unwrap();
    let options = NastranOptions {
        parent_grid: 1,
        children: vec![("TIP".into(), 3)],
        modes: None,
        damping: ModalDamping::Common(sdt_core::lft::Value::Number(0.01)),
        length_scale: 1.0,
        mass_scale: 1.0,
    };
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let start = std::time::Instant::now();
    let count = 100_000;
    let (mut ok, mut err, mut bodies) = (0usize, 0usize, 0usize);
    let (mut worst, mut largest) = (0.0f64, 0usize);
    let mut own: Vec<Vec<u8>> = Vec::new();
    let mut bytes: Vec<u8> = Vec::with_capacity(2 * FIXTURE.len());
    let everything: Vec<Piece> = (0..base.len()).map(Piece::Base).collect();
    for n in 0..count {
        own.clear();
        let mut l = everything.clone();
        let text = |p: Piece, own: &[Vec<u8>]| -> Vec<u8> {
            match p {
                Piece::Base(i) => base[i].to_vec(),
                Piece::Own(i) => own[i].clone(),
            }
        };
        for _ in 0..1 + rng.below(3) {
            if l.is_empty() {
                break;
            }
            let i = rng.below(l.len());
            match rng.below(9) {
                0 => {
                    l.remove(i);
                }
                1 => l.insert(i, l[i]),
                2 => {
                    // A token replaced by a huge or odd number.
                    let line = text(l[i], &own);
                    let mut toks: Vec<&[u8]> = line.split(|&b| b == b' ').collect();
                    let k = rng.below(toks.len());
                    if !toks[k].is_empty() {
                        toks[k] = huge[rng.below(huge.len())];
                    }
                    own.push(toks.join(&b' '));
                    l[i] = Piece::Own(own.len() - 1);
                }
                3 => {
                    let j = (i + rng.below(40)).min(l.len());
                    l.drain(i..j);
                }
                4 => {
                    let j = (i + rng.below(40)).min(l.len());
                    let block: Vec<Piece> = l[i..j].to_vec();
                    let at = rng.below(l.len());
                    l.splice(at..at, block);
                }
                5 => {
                    let mut line = text(l[i], &own);
                    if !line.is_empty() {
                        let k = rng.below(line.len());
                        line[k] = b" 01-+.E*GT"[rng.below(10)];
                    }
                    own.push(line);
                    l[i] = Piece::Own(own.len() - 1);
                }
                6 | 7 => {
                    // A table (or its reference line) goes missing.
                    let t = titles[rng.below(titles.len())];
                    l.retain(|p| !matches!(p, Piece::Base(b) if *b == t));
                }
                _ => {}
            }
        }
        bytes.clear();
        if n % 8 == 7 {
            bytes.extend_from_slice(FIXTURE);
        } else {
            for (k, p) in l.iter().enumerate() {
                if k > 0 {
                    bytes.push(b'\n');
                }
                match *p {
                    Piece::Base(i) => bytes.extend_from_slice(base[i]),
                    Piece::Own(i) => bytes.extend_from_slice(&own[i]),
                }
            }
        }
        match rng.below(4) {
            0 => {
                let cut = rng.below(bytes.len());
                bytes.truncate(cut);
            }
            1 if !bytes.is_empty() => {
                let k = rng.below(bytes.len());
                bytes[k] ^= 1 << rng.below(8);
            }
            _ => {}
        }
        let (peak, parsed) = peak_bytes(|| f06::parse(NAME, &bytes, Some(1)));
        let bound = 8 * bytes.len() + (64 << 10);
        assert!(
            peak <= bound,
            "input {n}: {peak} bytes allocated for {}",
            bytes.len()
        );
        if bytes.len() >= 1024 {
            worst = worst.max(peak as f64 / bytes.len() as f64);
        }
        largest = largest.max(peak);
        match parsed {
            Ok(f) => {
                ok += 1;
                // What the reader returns is finite and consistent.
                assert_eq!(f.participation.len(), f.modes.len());
                for m in &f.modes {
                    assert!(m.radians.is_finite() && m.generalized_mass.is_finite());
                    let _ = f.shape(m.number, 3);
                }
                let _ = f.check_kept(f.modes.len(), 1);
                assert!(f.weight.mo.iter().flatten().all(|v| v.is_finite()));
                if let Ok(data) = nastran_body_data("rod", &f, Some(&bdf), &options) {
                    bodies += 1;
                    for m in &data.modes {
                        let row = m.participation.iter().chain(m.shapes.iter().flatten());
                        assert!(row.map(|v| v.nominal().unwrap()).all(f64::is_finite));
                    }
                }
            }
            Err(e) => {
                err += 1;
                let msg = e.to_string();
                assert!(msg.starts_with("rod.f06:"), "{msg}");
            }
        }
    }
    let elapsed = start.elapsed();
    eprintln!(
        "{count} mutated .f06 inputs: {ok} read ({bodies} built a body), {err} refused, in \
         {elapsed:?} ({:.0} inputs/s); peak allocation {largest} bytes, at most {worst:.1} bytes per input byte (inputs of 1 KiB \
         or more)",
        count as f64 / elapsed.as_secs_f64()
    );
    assert!(
        ok > 1000 && err > 1000 && bodies > 1000,
        "{ok} {err} {bodies}"
    );
    assert!(elapsed.as_secs() < 120, "{elapsed:?}");
}

/// Section 4.5: the fixture read as an mm-tonne-s run. Each conversion
/// is checked on a printed value, and the residual `MO - L^T L` must
/// scale as `MO` does (`S (MO - L^T L) S`), to 1e-15 relative.
#[test]
fn units_to_si() {
    let f = fixture();
    assert_eq!(f.to_si(1.0, 1.0).unwrap(), f);
    let (ls, ms) = (1e-3, 1e3);
    let si = f.to_si(ls, ms).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs();
    assert!(close(si.weight.mo[0][0], 21205.75));
    assert!(close(si.weight.mo[1][5], 10.60287));
    assert!(close(si.weight.mo[4][4], 7.952155e-3));
    assert!(close(si.participation[0][1], -3.462030 * ms.sqrt()));
    assert!(close(si.participation[0][5], -2.774607 * ms.sqrt() * ls));
    let row = si.shape(3, 3).unwrap();
    assert!(close(row[1], 0.1833773 / ms.sqrt()));
    assert!(close(row[5], 1.377434 / (ms.sqrt() * ls)));
    assert_eq!(si.modes, f.modes);
    let s = [
        ms.sqrt(),
        ms.sqrt(),
        ms.sqrt(),
        ms.sqrt() * ls,
        ms.sqrt() * ls,
        ms.sqrt() * ls,
    ];
    let residual = |g: &F06, i: usize, j: usize| {
        g.weight.mo[i][j] - g.participation.iter().map(|l| l[i] * l[j]).sum::<f64>()
    };
    for i in 0..6 {
        for j in 0..6 {
            let want = residual(&f, i, j) * s[i] * s[j];
            let got = residual(&si, i, j);
            assert!((got - want).abs() <= 1e-15 * si.weight.mo[i][i].max(si.weight.mo[j][j]));
        }
    }
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            f.to_si(bad, 1.0).unwrap_err().to_string(),
            format!("rod.f06: units: length_scale = {bad} must be finite and positive")
        );
    }
}

/// Section 4.3 item 5 and 4.2: grid ids are not row numbers (five digits,
/// not consecutive), scalar-point rows are ignored, and three-digit
/// exponents without `E` read inside a table.
#[test]
fn grid_ids_scalar_points_and_fortran_exponents() {
    let mut l = lines();
    for line in &mut l {
        if line.trim_start().starts_with("3      G") {
            *line = line.replacen("             3      G", "         10003      G", 1);
        }
    }
    let v2 = find(&l, "R E A L   E I G E N V E C T O R   N O .          2");
    l.insert(v2 + 4, "           501      S      1.000000E-01".into());
    l[v2 + 5] = l[v2 + 5].replacen("4.566527E-29", "4.566527-129", 1);
    let f = f06::parse(NAME, &join(&l), Some(1)).unwrap();
    let grids: Vec<u32> = f.eigenvectors[&2].keys().copied().collect();
    assert_eq!(grids, [1, 2, 10003]);
    assert_eq!(f.shape(2, 2).unwrap()[0], 4.566527e-129);
    assert_eq!(f.shape(3, 10003).unwrap(), fixture().shape(3, 3).unwrap());
    assert_eq!(
        f.shape(3, 3).unwrap_err().to_string(),
        "rod.f06: REAL EIGENVECTOR 3 has no row for GRID 3: add it to the DISPLACEMENT output set"
    );
}
