//! Bad input never panics: random sizes (often inconsistent), NaN and
//! infinite entries, out-of-range indices, names and parameter values go
//! through every public operation, which must return `Ok` or `Err`.

use nalgebra::DMatrix;
use rand::{rngs::StdRng, Rng, SeedableRng};
use sdt::lft::{Lft, Parameter, Range};
use sdt::{FeedbackSign, StateSpace};

fn entry(rng: &mut StdRng) -> f64 {
    match rng.gen_range(0..300) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => 0.0,
        _ => rng.gen_range(-3.0..3.0),
    }
}

fn matrix(rng: &mut StdRng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| entry(rng))
}

/// A model with sizes that agree most of the time.
fn model(rng: &mut StdRng) -> Option<StateSpace> {
    let (n, m, p) = (
        rng.gen_range(0..5),
        rng.gen_range(0..4).max(rng.gen_range(0..4)),
        rng.gen_range(0..4).max(rng.gen_range(0..4)),
    );
    let bump = |rng: &mut StdRng, k: usize| if rng.gen_range(0..10) == 0 { k + 1 } else { k };
    let (na, mb) = (bump(rng, n), bump(rng, m));
    let (a, b) = (matrix(rng, n, na), matrix(rng, n, mb));
    let (c, d) = (matrix(rng, p, n), matrix(rng, p, m));
    StateSpace::new(a, b, c, d).ok()
}

fn indices(rng: &mut StdRng) -> Vec<usize> {
    (0..rng.gen_range(0..4))
        .map(|_| rng.gen_range(0..5))
        .collect()
}

#[test]
fn state_space_operations_never_panic() {
    let mut rng = StdRng::seed_from_u64(11);
    let mut built = 0;
    for _ in 0..3000 {
        let (Some(g), Some(h)) = (model(&mut rng), model(&mut rng)) else {
            continue;
        };
        built += 1;
        let (i, o) = (indices(&mut rng), indices(&mut rng));
        let w = [entry(&mut rng), rng.gen_range(0.0..10.0), -1.0];
        let outcome = std::panic::catch_unwind(|| {
            let _ = g.select(&i, &o);
            let _ = g.select_named(&["u(1)", "nope"], &["y(1)"]);
            let _ = g.invio(&i);
            let _ = g.series(&h);
            let _ = g.parallel(&h);
            let _ = g.append(&h);
            let _ = g.stack_inputs(&h);
            let _ = g.stack_outputs(&h);
            let _ = g.feedback(&h, FeedbackSign::Negative);
            let _ = g.star(&h, i.len(), o.len());
            let _ = g.freqresp(&w);
            let _ = g.dcgain();
            let _ = g.damp();
            let _ = g.minreal(None);
            let _ = g.scaled(entry(&mut StdRng::seed_from_u64(1)));
        });
        assert!(
            outcome.is_ok(),
            "a state-space operation panicked on {g:?} / {h:?}"
        );
    }
    assert!(
        built > 800,
        "only {built} models were valid: the generator is too harsh"
    );
}

#[test]
fn lft_operations_never_panic() {
    let mut rng = StdRng::seed_from_u64(12);
    let p = Parameter::new("p", 1.0, Range::Interval(0.5, 3.0)).unwrap();
    let q = Parameter::angle("q", 0.0, Range::Interval(-3.0, 3.0)).unwrap();
    for _ in 0..1500 {
        let Some(g) = model(&mut rng) else { continue };
        let lg = Lft::from(g);
        let (lp, lq) = (Lft::parameter(&p), Lft::parameter(&q));
        let (i, o) = (indices(&mut rng), indices(&mut rng));
        let values = [
            ("p", entry(&mut rng) + 1.0),
            ("q", entry(&mut rng)),
            ("zz", 1.0),
        ];
        let k = rng.gen_range(0..values.len() + 1);
        let outcome = std::panic::catch_unwind(|| {
            let e = ((&lg * &lp) + &lg).build();
            let f = (&lg / (&lp - 1.0)).build();
            let r = (&lq * &lq / (1.0 + &lq)).build();
            for x in [e, f, r].into_iter().flatten() {
                let _ = x.eval(&values[..k]);
                let _ = x.substitute(&values[..k]);
                let _ = x.select(&i, &o);
                let _ = x.invio(&i);
                let _ = x.reduce(None);
                let _ = x.minreal(None);
                let _ = x.feedback(&lg, FeedbackSign::Positive);
                let _ = x.eval_normalised(&[2.0, f64::NAN]);
                let _ = Lft::with_states(&x, i.len());
            }
        });
        assert!(outcome.is_ok(), "an LFT operation panicked");
    }
}
