//! Randomised robustness of the model readers: mutated model files and
//! random expression strings give `Ok` or `Err`, never a panic.

use std::path::Path;

use rand::{rngs::StdRng, Rng, SeedableRng};
use sdt::spec::{expr, ModelSpec};

const PIECES: [&str; 24] = [
    "0",
    "-1",
    "1e400",
    "nan",
    "\"theta\"",
    "\"p +\"",
    "[",
    "]",
    "{",
    "}",
    ",",
    "=",
    "\"hub.Z\"",
    "[1, 2]",
    "[[1, 0], [0, 1]]",
    "true",
    "\"x\"",
    "\n",
    "\"pi/0\"",
    "1e-300",
    "\"sqrt(-1)\"",
    "\"-theta + 2\"",
    "\"m_hub^-3\"",
    "kind",
];

#[test]
fn mutated_model_files_never_panic() {
    let text = std::fs::read_to_string(format!(
        "{}/examples/models/sc_two_arrays.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let mut rng = StdRng::seed_from_u64(21);
    let mut built = 0;
    for _ in 0..400 {
        let mut t = text.clone();
        for _ in 0..rng.gen_range(1..4) {
            let at = rng.gen_range(0..t.len());
            let at = (0..=at).rev().find(|&i| t.is_char_boundary(i)).unwrap_or(0);
            let end = (at + rng.gen_range(0..6)).min(t.len());
            let end = (end..=t.len())
                .find(|&i| t.is_char_boundary(i))
                .unwrap_or(t.len());
            let piece = PIECES[rng.gen_range(0..PIECES.len())];
            t.replace_range(at..end, piece);
        }
        let outcome = std::panic::catch_unwind(|| {
            ModelSpec::from_toml(&t, "m.toml")
                .and_then(|spec| sdt::assembly::build(&spec, "m.toml", Path::new(".")))
                .is_ok()
        });
        match outcome {
            Ok(ok) => built += usize::from(ok),
            Err(_) => panic!("panicked on:\n{t}"),
        }
    }
    // Some mutations leave a valid model (a changed number): those assemble.
    assert!(built > 0);
}

#[test]
fn random_expressions_never_panic() {
    let alphabet: Vec<char> = "0123456789.eE+-*/^() pisqrtcoan_xyzé".chars().collect();
    let mut rng = StdRng::seed_from_u64(22);
    for _ in 0..20000 {
        let len = rng.gen_range(0..24);
        let s: String = (0..len)
            .map(|_| alphabet[rng.gen_range(0..alphabet.len())])
            .collect();
        let r = std::panic::catch_unwind(|| expr::parse(&s).map(|e| e.names().len()));
        assert!(r.is_ok(), "panicked on {s:?}");
    }
}
