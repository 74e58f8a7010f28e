//! The NASTRAN `.bdf` reader (SUPERELEMENTS.md 4.4): the real fixture, a
//! CORD2R chain against positions worked out by hand, the three card
//! formats agreeing, each error with its message, and a mutation sweep
//! (never a panic, a hang or a non-finite result).

use sdt_core::io::nastran::bdf::{Axes, Bdf};
use std::time::Instant;

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/nastran/rod_2cbar_sol103.bdf"
);

const IDENTITY: Axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

fn flat(t: &Axes) -> Vec<f64> {
    t.iter().flatten().copied().collect()
}

#[test]
fn the_fixture_reads_exactly() {
    let bdf = Bdf::read(std::path::Path::new(FIXTURE)).unwrap();
    assert!(bdf.systems.is_empty());
    let ids: Vec<u64> = bdf.grids.keys().copied().collect();
    assert_eq!(ids, [1, 2, 3]);
    for (id, x, line) in [(1, 0.0, 37), (2, 0.5, 38), (3, 1.0, 39)] {
        let g = bdf.grid(id).unwrap();
        assert_eq!(g.position, [x, 0.0, 0.0], "GRID {id}");
        assert_eq!((g.cp, g.cd, g.line), (0, 0, line));
        assert_eq!(g.axes, IDENTITY);
    }
    let e = bdf.grid(7).unwrap_err();
    assert!(
        e.to_string().ends_with(".bdf: GRID 7 is not in the .bdf"),
        "{e}"
    );
}

/// The cards of the chain deck, as (name, data fields 2, 3, ...).
fn chain_cards() -> Vec<(&'static str, Vec<&'static str>)> {
    vec![
        // CORD2R 2 is defined in CORD2R 1, before it in the file.
        (
            "CORD2R",
            vec![
                "2", "1", "1.", "0.", "0.", "1.", "-1.", "0.", "2.", "0.", "0.",
            ],
        ),
        // Rotated +90 deg about basic Z, origin (1, 2, 3).
        (
            "CORD2R",
            vec![
                "1", "", "1.", "2.", "3.", "1.", "2.", "4.", "1.", "3.", "3.",
            ],
        ),
        // Tilted about Z: e_x = (0.6, 0.8, 0); |B - A| = 2 is normalised.
        (
            "CORD2R",
            vec![
                "3", "0", "0.", "0.", "0.", "0.", "0.", "2.", "3.", "4.", "5.",
            ],
        ),
        ("GRID", vec!["10", "2", "1.", "2.", "3.", "2"]),
        ("GRID", vec!["11", "1", ".5", "0.", "-1.", "1"]),
        ("GRID", vec!["12", "", "7.+0", "-1.-1", "1.5-1", "2"]),
        ("GRID", vec!["14", "3", "5.", "0.", "1.", "3", "", "0"]),
        ("PARAM", vec!["WTMASS", "1."]),
    ]
}

fn pad(text: &str, width: usize) -> String {
    format!("{text:<width$}")
}

/// Writes a card in small field: 8 data fields a line, `+` continuations.
fn small(name: &str, fields: &[&str]) -> String {
    let mut out = pad(name, 8);
    for (k, chunk) in fields.chunks(8).enumerate() {
        if k > 0 {
            out.push_str(" $ a trailing comment\n+       ");
        }
        for f in chunk {
            out.push_str(&pad(f, 8));
        }
    }
    out + "\n"
}

/// Writes a card in large field: 4 data fields a line, `*` continuations.
fn large(name: &str, fields: &[&str]) -> String {
    let mut out = pad(&format!("{name}*"), 8);
    for (k, chunk) in fields.chunks(4).enumerate() {
        if k > 0 {
            out.push_str("*\n*       ");
        }
        for f in chunk {
            out.push_str(&pad(f, 16));
        }
    }
    out + "\n"
}

/// Writes a card in free field: 8 data fields a line, `+` continuations.
fn free(name: &str, fields: &[&str]) -> String {
    let mut out = name.to_lowercase();
    for (k, chunk) in fields.chunks(8).enumerate() {
        if k > 0 {
            out.push_str(",+\n+");
        }
        for f in chunk {
            out.push_str(", ");
            out.push_str(f);
        }
    }
    out + "$ comment, with a comma\n"
}

/// Writes a card in large free field: 4 data fields a line, `*` continuations.
fn free_large(name: &str, fields: &[&str]) -> String {
    let mut out = format!("{name}*");
    for (k, chunk) in fields.chunks(4).enumerate() {
        if k > 0 {
            out.push_str(",*\n*");
        }
        for f in chunk {
            out.push(',');
            out.push_str(f);
        }
    }
    out + "\n"
}

fn deck(write: fn(&str, &[&str]) -> String) -> String {
    let mut s = String::from("SOL 103\r\nCEND\r\nMEFFMASS(GRID=1,ALL)=YES\r\nBEGIN BULK\r\n");
    for (name, fields) in chain_cards() {
        s.push_str(&write(name, &fields).replace('\n', "\r\n"));
    }
    s + "ENDDATA\r\nGRID 99 0 oops\r\n"
}

#[test]
fn a_cord2r_chain_gives_the_hand_computed_positions_and_axes() {
    let bdf = Bdf::parse("chain.bdf", deck(small).as_bytes()).unwrap();
    // System 1: origin (1, 2, 3), e_x = Y, e_y = -X, e_z = Z.
    let t1 = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    // System 2 in 1: origin A = (1,0,0)_1 = (1,3,3); e_z = -e_y1 = X,
    // e_x = e_x1 = Y, e_y = e_z1 = Z.
    let t2 = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let t3 = [[0.6, -0.8, 0.0], [0.8, 0.6, 0.0], [0.0, 0.0, 1.0]];
    let s = &bdf.systems;
    assert!(close(&s[&1].origin, &[1.0, 2.0, 3.0], 1e-12));
    assert!(close(&flat(&s[&1].axes), &flat(&t1), 1e-12));
    assert!(close(&s[&2].origin, &[1.0, 3.0, 3.0], 1e-12));
    assert!(close(&flat(&s[&2].axes), &flat(&t2), 1e-12));
    assert!(close(&flat(&s[&3].axes), &flat(&t3), 1e-12));
    let want: [(u64, [f64; 3], Axes); 4] = [
        // (1,3,3) + 1 Y + 2 Z + 3 X
        (10, [4.0, 4.0, 5.0], t2),
        // (1,2,3) + 0.5 Y - 1 Z
        (11, [1.0, 2.5, 2.0], t1),
        (12, [7.0, -0.1, 0.15], t2),
        // 5 (0.6, 0.8, 0) + 1 Z
        (14, [3.0, 4.0, 1.0], t3),
    ];
    assert_eq!(bdf.grids.len(), 4, "GRID 99 after ENDDATA is not read");
    for (id, x, t) in want {
        let g = bdf.grid(id).unwrap();
        assert!(close(&g.position, &x, 1e-12), "GRID {id}: {:?}", g.position);
        assert!(close(&flat(&g.axes), &flat(&t), 1e-12), "GRID {id} axes");
    }
}

#[test]
fn small_large_and_free_field_read_alike() {
    let s = Bdf::parse("s.bdf", deck(small).as_bytes()).unwrap();
    let l = Bdf::parse("l.bdf", deck(large).as_bytes()).unwrap();
    let f = Bdf::parse("f.bdf", deck(free).as_bytes()).unwrap();
    // Line numbers differ with the format; the geometry does not, bit for bit.
    let geometry = |b: &Bdf| {
        let g: Vec<_> = b
            .grids
            .values()
            .map(|g| (g.id, g.cp, g.cd, g.position, g.axes))
            .collect();
        let s: Vec<_> = b
            .systems
            .values()
            .map(|s| (s.id, s.reference, s.origin, s.axes))
            .collect();
        (g, s)
    };
    assert_eq!(geometry(&s), geometry(&l));
    assert_eq!(geometry(&s), geometry(&f));
    let fl = Bdf::parse("fl.bdf", deck(free_large).as_bytes()).unwrap();
    assert_eq!(geometry(&s), geometry(&fl));
    assert_eq!(s.grids.len(), 4);
    assert_eq!(s.systems.len(), 3);
    // Large-field numbers may touch: only the columns separate them.
    let touching = "GRID*   5               0               8.7600000000E-015.2000000000E-01\n\
                    *       -.856           0\n";
    let g = &Bdf::parse("t.bdf", touching.as_bytes()).unwrap().grids[&5];
    assert_eq!(g.position, [0.876, 0.52, -0.856]);
}

fn error_of(text: &str) -> String {
    Bdf::parse("e.bdf", text.as_bytes())
        .unwrap_err()
        .to_string()
}

#[test]
fn each_error_names_the_file_the_line_and_the_card() {
    let cases: &[(&str, &str)] = &[
        ("GRID,1\n\tGRID,2\n", "e.bdf:2: a tab character: use blanks (fixed columns cannot be read with tabs)"),
        ("GRID,1,,0.,\u{e9}\n", "e.bdf:1: byte 0xc3 is not ASCII"),
        ("SOL 103\nCEND\nGRID,1\n", "e.bdf:2: CEND without BEGIN BULK: the file has no bulk data section"),
        ("GRID,1\nINCLUDE 'more.bdf'\n", "e.bdf:2: INCLUDE is not supported: merge the included files into this one"),
        ("$ x\n        1.\n", "e.bdf:2: a continuation line with no card before it"),
        ("GRID,1,,1. 5,0.,0.\n", "e.bdf:1: GRID field 4 (X1): `1. 5` is not a real number"),
        ("GRID    1               0.      1.x     0.\n", "e.bdf:1: GRID field 5 (X2): `1.x` is not a real number"),
        ("GRID,1,,0.,0.,1.+400\n", "e.bdf:1: GRID field 6 (X3): `1.+400` overflows a double"),
        ("GRID,1.\n", "e.bdf:1: GRID field 2 (ID): `1.` is not an integer"),
        ("GRID,0\n", "e.bdf:1: GRID field 2 (ID): 0 must be positive"),
        ("GRID,,\n", "e.bdf:1: GRID field 2 (ID): is blank; an id is required"),
        ("GRID,1,-2\n", "e.bdf:1: GRID field 3 (CP): -2 must not be negative"),
        ("GRID,1\n$\nGRID,1\n", "e.bdf:3: GRID 1 is defined twice (first at line 1)"),
        ("CORD2R,4,,0.,0.,0.,0.,0.,1.\n+,1.\nCORD2C,4\n", "e.bdf:3: coordinate system 4 is defined twice (first by CORD2R at line 1)"),
        ("CORD2R,4,,1.,2.,3.,1.,2.,3.\n+,1.\n", "e.bdf:1: CORD2R 4: A = B: the z axis has no direction"),
        ("CORD2R,4,,0.,0.,0.,0.,0.,1.\n+,0.,0.,5.\n", "e.bdf:1: CORD2R 4: C is on the z axis (line A-B): it does not fix the x-z plane"),
        ("GRID,1,9\n", "e.bdf:1: GRID 1 CP = 9: coordinate system 9 is not in the .bdf"),
        ("CORD2C,5,,0.,0.,0.,0.,0.,1.\n+,1.\nGRID,1,,0.,0.,0.,5\n", "e.bdf:3: GRID 1 CD = 5 is a CORD2C (line 1): only CORD2R systems are supported"),
        ("CORD1R,5,1,2,3,6,1,2,4\nCORD2R,4,6,0.,0.,0.,0.,0.,1.\n+,1.\n", "e.bdf:2: CORD2R 4 RID = 6 is a CORD1R (line 1): only CORD2R systems are supported"),
        (
            "CORD2R,1,2,0.,0.,0.,0.,0.,1.\n+,1.\nCORD2R,2,3,0.,0.,0.,0.,0.,1.\n+,1.\nCORD2R,3,1,0.,0.,0.,0.,0.,1.\n+,1.\n",
            "e.bdf:1: CORD2R 1: its reference systems form a cycle (1 -> 2 -> 3 -> 1)",
        ),
        ("CORD2R,1,1,0.,0.,0.,0.,0.,1.\n+,1.\n", "e.bdf:1: CORD2R 1: its reference systems form a cycle (1 -> 1)"),
        ("PARAM,WTMASS,0.00259\n", "e.bdf:1: PARAM WTMASS = 0.00259 is not supported: remove it and set the body's mass_scale (kg per mass unit) instead"),
        ("CORD2R,1,,-1.+308,0.,0.,1.+308,0.,0.\n+,0.,1.\n", "e.bdf:1: CORD2R 1: its points overflow a double once in basic"),
        ("CORD2R,1,,1.+308,0.,0.,1.+308,0.,1.\n+,0.,1.\nGRID,1,1,-1.+308\n", "e.bdf:3: GRID 1: its basic position overflows a double"),
    ];
    let mut failed = Vec::new();
    for (text, want) in cases {
        let got = error_of(text);
        if got != *want {
            failed.push(format!("{text:?}\n  got:  {got}\n  want: {want}"));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
    let missing = Bdf::read(std::path::Path::new("/nonexistent/x.bdf")).unwrap_err();
    assert!(missing
        .to_string()
        .starts_with("/nonexistent/x.bdf: cannot read the file"));
}

/// A small deterministic generator (no dependence on a crate's stream).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self, n: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) as usize) % n.max(1)
    }
}

/// One mutant of `base`: truncated, bytes flipped, lines deleted or
/// duplicated, a field made huge, or a system made to refer to itself.
fn mutate(base: &[u8], rng: &mut Lcg) -> Vec<u8> {
    let mut b = base.to_vec();
    if b.is_empty() {
        return b;
    }
    let lines =
        |b: &[u8]| -> Vec<Vec<u8>> { b.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect() };
    match rng.next(7) {
        0 => b.truncate(rng.next(b.len() + 1)),
        1 => {
            for _ in 0..1 + rng.next(4) {
                let i = rng.next(b.len());
                b[i] ^= 1 << rng.next(8);
            }
        }
        2 => {
            let i = rng.next(b.len());
            b[i] = b" ,*+$\t.-E0123456789"[rng.next(19)];
        }
        3 | 4 => {
            let mut l = lines(&b);
            let i = rng.next(l.len());
            if rng.next(2) == 0 {
                l.remove(i);
            } else {
                let copy = l[i].clone();
                l.insert(rng.next(l.len()), copy);
            }
            b = l.join(&b'\n');
        }
        5 => {
            let huge: &[&[u8]] = &[
                b"1.+308",
                b"9.9+99999999",
                b"-1.7E308",
                b"99999999999999999999",
                b"1.-400",
                b"1.D+308",
            ];
            let h = huge[rng.next(huge.len())];
            let i = rng.next(b.len().saturating_sub(8));
            let n = h.len().min(b.len() - i);
            b[i..i + n].copy_from_slice(&h[..n]);
        }
        _ => {
            // Point a system's RID (or a grid's CP) at another system.
            let text = String::from_utf8_lossy(&b).into_owned();
            let from = ["2, 1, 1.", "1, , 1.", "3, 0, 0."][rng.next(3)];
            let to = ["2, 2, 1.", "1, 2, 1.", "3, 1, 0.", "1, 3, 1."][rng.next(4)];
            b = text.replacen(from, to, 1).into_bytes();
        }
    }
    b
}

#[test]
fn mutated_decks_never_panic_hang_or_give_non_finite_values() {
    let bases = [
        std::fs::read(FIXTURE).unwrap(),
        deck(small).into_bytes(),
        deck(large).into_bytes(),
        deck(free).into_bytes(),
        deck(free_large).into_bytes(),
    ];
    let mut rng = Lcg(0x5eed);
    let started = Instant::now();
    let (mut ok, mut refused, mut cycles) = (0, 0, 0);
    let count = 100_000;
    for round in 0..count {
        let mut input = bases[round % bases.len()].clone();
        for _ in 0..1 + rng.next(3) {
            input = mutate(&input, &mut rng);
        }
        let result = std::panic::catch_unwind(|| Bdf::parse("m.bdf", &input));
        let Ok(result) = result else {
            panic!("panic on {:?}", String::from_utf8_lossy(&input));
        };
        match result {
            Ok(bdf) => {
                ok += 1;
                for g in bdf.grids.values() {
                    assert!(g
                        .position
                        .iter()
                        .chain(g.axes.iter().flatten())
                        .all(|v| v.is_finite()));
                }
            }
            Err(e) => {
                refused += 1;
                let msg = e.to_string();
                assert!(msg.starts_with("m.bdf:"), "{msg}");
                assert!(msg.len() < 400, "a bounded message: {msg}");
                cycles += usize::from(msg.contains("form a cycle"));
            }
        }
    }
    let elapsed = started.elapsed();
    eprintln!(
        "{count} mutants: {ok} read, {refused} refused ({cycles} cycles), in {elapsed:?} \
         ({:.0} inputs/s)",
        count as f64 / elapsed.as_secs_f64()
    );
    assert!(ok > 1000 && refused > 1000, "{ok} read, {refused} refused");
    assert!(cycles > 50, "{cycles} cyclic CORD2R chains");
    assert!(elapsed.as_secs() < 30, "{elapsed:?}");
}

#[test]
fn a_long_cord2r_chain_resolves_without_recursion() {
    // 20 000 systems each defined in the previous one, each shifted 1 along its
    // reference's x axis: the last origin is at x = 20 000.
    let n = 20_000;
    let mut s = String::new();
    for k in 1..=n {
        s.push_str(&format!(
            "CORD2R,{k},{},1.,0.,0.,1.,0.,1.\n+,2.,0.,0.\n",
            k - 1
        ));
    }
    s.push_str(&format!("GRID,1,{n},0.5\n"));
    let bdf = Bdf::parse("long.bdf", s.as_bytes()).unwrap();
    assert_eq!(bdf.grids[&1].position, [n as f64 + 0.5, 0.0, 0.0]);
}

/// Two oblique systems (6 in 5 in 3) in the three formats mixed; the
/// expected values are pyNastran 1.4.1's `get_position()` and
/// `coords[cd].beta().T` for the same deck.
#[test]
fn an_oblique_chain_agrees_with_pynastran() {
    let deck = r"BEGIN BULK
CORD2R,3,0,0.,0.,0.,0.,0.,2.,+
+,3.,4.,5.
CORD2R*,5,3,.3,-1.2,*
*,2.7,1.9,.4,-.8,*
*,-2.2,1.1,.6
CORD2R   6       5       1.5     .25     -.75    -.6     2.2     1.3
+       .9      -1.7    2.4
GRID,20,6,.123,4.56,-7.89,5
GRID,21,5,-3.3,2.2,1.1,6
ENDDATA
";
    let t5 = [
        [
            -0.8868615393120733,
            -0.4556110056204777,
            -0.07678034674652744,
        ],
        [-0.4216990344208952, 0.7302767035098083, 0.5374624272256919],
        [-0.1888028984351262, 0.5090329536172925, -0.8397850425401436],
    ];
    let t6 = [
        [0.2569775793910454, -0.938218864786001, 0.23174961801475807],
        [-0.1544824756899686, 0.19683980298925244, 0.9681886472500338],
        [
            -0.9539904026744803,
            -0.28460402969532883,
            -0.09435495687118498,
        ],
    ];
    let want = [
        (
            20,
            [-6.32178406760884, -8.093496465854802, 2.5032180874307306],
            t5,
        ),
        (
            21,
            [2.9798404859436105, 3.1094242312587936, 3.519158515999802],
            t6,
        ),
    ];
    let bdf = Bdf::parse("oblique.bdf", deck.as_bytes()).unwrap();
    for (id, x, t) in want {
        let g = bdf.grid(id).unwrap();
        assert!(close(&g.position, &x, 1e-12), "GRID {id}: {:?}", g.position);
        assert!(
            close(&flat(&g.axes), &flat(&t), 1e-12),
            "GRID {id}: {:?}",
            g.axes
        );
    }
}
