//! LFT models: evaluation against the direct rational expressions,
//! occurrence counts, reduction, substitution, well-posedness.

use nalgebra::DMatrix;
use rand::{rngs::StdRng, Rng, SeedableRng};
use sdt::lft::{Lft, Parameter, Range};
use sdt::{Error, FeedbackSign, StateSpace};

const PI: f64 = std::f64::consts::PI;

fn params() -> (Parameter, Parameter, Parameter) {
    (
        Parameter::new("m", 2.0, Range::Percent(30.0)).unwrap(),
        Parameter::new("k", 5.0, Range::Interval(1.0, 6.0)).unwrap(),
        Parameter::new("c", 0.1, Range::PlusMinus(0.05)).unwrap(),
    )
}

fn scalar_of(sys: &StateSpace) -> f64 {
    assert_eq!(sys.nx(), 0);
    sys.d()[(0, 0)]
}

fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

/// Random physical point inside every range.
fn draw(rng: &mut StdRng, ps: &[&Parameter]) -> Vec<f64> {
    ps.iter().map(|p| rng.gen_range(p.lo()..=p.hi())).collect()
}

#[test]
fn rational_scalar_expression_matches_direct_evaluation() {
    let (m, k, c) = params();
    let (lm, lk, lc) = (Lft::parameter(&m), Lft::parameter(&k), Lft::parameter(&c));
    // f = (m k + 3) / (k - 2 c + 10) - m^2 / k
    let num = ((&lm * &lk) + 3.0).build().unwrap();
    let den = (&lk - &lc * 2.0 + 10.0).build().unwrap();
    let f = (num / den - &lm * &lm / &lk).build().unwrap();
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..200 {
        let v = draw(&mut rng, &[&m, &k, &c]);
        let direct = (v[0] * v[1] + 3.0) / (v[1] - 2.0 * v[2] + 10.0) - v[0] * v[0] / v[1];
        let lft = scalar_of(&f.eval(&[("m", v[0]), ("k", v[1]), ("c", v[2])]).unwrap());
        assert!(
            (lft - direct).abs() <= 1e-12 * direct.abs().max(1.0),
            "{lft} vs {direct}"
        );
    }
}

#[test]
fn matrix_expression_matches_direct_evaluation() {
    let (m, k, _) = params();
    let (lm, lk) = (Lft::parameter(&m), Lft::parameter(&k));
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, -0.5, 3.0]);
    let b = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 4.0, -1.0]);
    // E = m A + (k B) / m + A B, then inverse of (E + 10 I)
    let e = (&lm * Lft::constant(a.clone()).unwrap()
        + &lk * Lft::constant(b.clone()).unwrap() / &lm)
        .build()
        .unwrap();
    let e = (e + Lft::constant(&a * &b + DMatrix::identity(2, 2) * 10.0).unwrap())
        .build()
        .unwrap();
    let inv = e.try_inv().unwrap();
    let mut rng = StdRng::seed_from_u64(2);
    for _ in 0..100 {
        let v = draw(&mut rng, &[&m, &k]);
        let direct = &a * v[0] + &b * (v[1] / v[0]) + &a * &b + DMatrix::identity(2, 2) * 10.0;
        let got = e.eval(&[("m", v[0]), ("k", v[1])]).unwrap();
        assert!(rel_err(got.d(), &direct) < 1e-12);
        let got_inv = inv.eval(&[("m", v[0]), ("k", v[1])]).unwrap();
        assert!(rel_err(got_inv.d(), &direct.clone().try_inverse().unwrap()) < 1e-12);
    }
}

/// `m xdd + c xd + k x = F` built by feedback around two integrators.
fn oscillator(m: &Parameter, k: &Parameter, c: &Parameter) -> Lft {
    let integrators = StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::identity(2, 2),
        DMatrix::zeros(2, 1),
    )
    .unwrap();
    let (lm, lk, lc) = (Lft::parameter(m), Lft::parameter(k), Lft::parameter(c));
    let stiffness = Lft::constant(DMatrix::from_row_slice(1, 2, &[1.0, 0.0])).unwrap();
    let damping = Lft::constant(DMatrix::from_row_slice(1, 2, &[0.0, 1.0])).unwrap();
    let spring = (&lk * stiffness + &lc * damping).build().unwrap(); // [k c] (1x2)
    let plant = Lft::scalar(1.0)
        .unwrap()
        .try_div(&lm)
        .unwrap()
        .series(&Lft::from(integrators))
        .unwrap(); // F -> [x; xd]
    plant.feedback(&spring, FeedbackSign::Negative).unwrap()
}

#[test]
fn dynamic_lft_matches_closed_form_matrices() {
    let (m, k, c) = params();
    let osc = oscillator(&m, &k, &c);
    assert_eq!((osc.nx(), osc.nu(), osc.ny()), (2, 1, 2));
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..100 {
        let v = draw(&mut rng, &[&m, &k, &c]);
        let sys = osc.eval(&[("m", v[0]), ("k", v[1]), ("c", v[2])]).unwrap();
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -v[1] / v[0], -v[2] / v[0]]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / v[0]]);
        assert!(rel_err(sys.a(), &a) < 1e-12);
        assert!(rel_err(sys.b(), &b) < 1e-12);
        assert!(rel_err(sys.c(), &DMatrix::identity(2, 2)) < 1e-12);
        assert!(sys.d().norm() < 1e-14);
    }
    // Before reduction: 1/m (1), k (1), c (1): already minimal.
    let red = osc.reduce(None).unwrap();
    for b in &red.blocks {
        assert_eq!((b.before, b.after), (1, 1), "{}", b.name);
    }
}

#[test]
fn occurrences_and_reduction() {
    let (m, _, _) = params();
    let lm = Lft::parameter(&m);
    // m + m: two occurrences, exactly one needed (2 m).
    let twice = (&lm + &lm).build().unwrap();
    assert_eq!(twice.occurrences(), vec![("m".to_string(), 2)]);
    let red = twice.reduce(None).unwrap();
    assert_eq!((red.blocks[0].before, red.blocks[0].after), (2, 1));
    // m^2 needs two.
    let sq = (&lm * &lm).build().unwrap().reduce(None).unwrap();
    assert_eq!(sq.blocks[0].after, 2);
    // m times a rank-1 3x3 matrix: 3 occurrences before, 1 after.
    let u = DMatrix::from_column_slice(3, 1, &[1.0, -2.0, 0.5]);
    let r1 = Lft::constant(&u * u.transpose()).unwrap();
    let scaled = (&lm * &r1).build().unwrap();
    assert_eq!(scaled.delta_size(), 3);
    let red = scaled.reduce(None).unwrap();
    assert_eq!(red.blocks[0].after, 1);
    // The reduced model is the same function of m.
    for v in [1.4, 2.0, 2.6] {
        let a = scaled.eval(&[("m", v)]).unwrap();
        let b = red.model.eval(&[("m", v)]).unwrap();
        assert!(rel_err(b.d(), a.d()) < 1e-12);
    }
    // m - m: the parameter disappears.
    let zero = (&lm - &lm).build().unwrap().reduce(None).unwrap();
    assert_eq!(zero.blocks[0].after, 0);
    assert!(zero.model.blocks().is_empty());
}

/// The reduction keeps a parameter whose coupling is small only next to
/// the states of an unrelated stiff part: a state coordinate change (here
/// the scale of the oscillator's matrices) does not make `m u` constant.
/// The stiffness of a flexible body (omega^2 = 1e12 s^-2 here) used to set
/// the rank tolerance of every block and drop such parameters.
#[test]
fn reduction_keeps_a_parameter_beside_stiff_states() {
    let (m, _, _) = params();
    let w2 = 1e12;
    let stiff = StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w2, -2e-3 * w2.sqrt()]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(1, 2, &[-w2, 0.0]),
        DMatrix::from_row_slice(1, 1, &[1.0]),
    )
    .unwrap();
    let joined = Lft::parameter(&m).append(&Lft::from(stiff)).unwrap();
    let red = joined.reduce(None).unwrap();
    assert_eq!((red.blocks[0].before, red.blocks[0].after), (1, 1));
    for v in [1.4, 2.0, 2.6] {
        let a = joined.eval(&[("m", v)]).unwrap();
        let b = red.model.eval(&[("m", v)]).unwrap();
        assert!((b.d()[(0, 0)] - v).abs() < 1e-12, "{}", b.d());
        assert!(rel_err(b.d(), a.d()) < 1e-12);
    }
}

#[test]
fn substitution_equals_full_evaluation() {
    let (m, k, c) = params();
    let osc = oscillator(&m, &k, &c);
    let partial = osc.substitute(&[("k", 3.0)]).unwrap();
    assert_eq!(
        partial.occurrences(),
        vec![("m".to_string(), 1), ("c".to_string(), 1)]
    );
    let full = osc.eval(&[("k", 3.0), ("m", 1.7), ("c", 0.12)]).unwrap();
    let rest = partial.eval(&[("m", 1.7), ("c", 0.12)]).unwrap();
    assert!(rel_err(rest.a(), full.a()) < 1e-13);
    assert!(rel_err(rest.b(), full.b()) < 1e-13);
}

#[test]
fn one_parameter_substituted_for_two_equals_the_model_at_equal_values() {
    // Two stiffnesses with the same nominal but different ranges, in two
    // oscillators side by side; then one shared stiffness with a wider range.
    let k1 = Parameter::new("k1", 5.0, Range::Percent(10.0)).unwrap();
    let k2 = Parameter::new("k2", 5.0, Range::PlusMinus(0.25)).unwrap();
    let (m, _, c) = params();
    let two = oscillator(&m, &k1, &c)
        .append(&oscillator(&m, &k2, &c))
        .unwrap();
    let shared = Parameter::new("k", 5.0, Range::Percent(20.0)).unwrap();
    let one = two.substitute_parameter(&["k1", "k2"], &shared).unwrap();
    let count = |l: &Lft, name: &str| {
        l.occurrences()
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0, |(_, r)| *r)
    };
    assert_eq!(count(&one, "k"), count(&two, "k1") + count(&two, "k2"));
    assert_eq!(count(&one, "k1") + count(&one, "k2"), 0);
    assert_eq!(
        (one.nx(), one.nu(), one.ny()),
        (two.nx(), two.nu(), two.ny())
    );
    // Inside both old ranges, and out to the new range's ends.
    for v in [4.76, 5.0, 5.2] {
        let a = two.eval(&[("k1", v), ("k2", v), ("m", 1.7)]).unwrap();
        let b = one.eval(&[("k", v), ("m", 1.7)]).unwrap();
        assert!(rel_err(b.a(), a.a()) < 1e-13, "{v}");
        assert!(rel_err(b.c(), a.c()) < 1e-13, "{v}");
    }
    let wide = one.eval(&[("k", 6.0)]).unwrap();
    let direct = oscillator(
        &m,
        &Parameter::new("kk", 6.0, Range::Percent(1.0)).unwrap(),
        &c,
    )
    .nominal()
    .unwrap();
    let p = direct.poles().unwrap();
    let q = wide.poles().unwrap();
    for z in &p {
        assert!(q.iter().any(|w| (w - z).norm() < 1e-12), "{z} not in {q:?}");
    }
    assert!(one.nominal_feedthrough().is_ok());
    // Errors: unknown name, angle, other centre.
    let e = two.substitute_parameter(&["kx"], &shared).unwrap_err();
    assert!(e.to_string().contains("kx"), "{e}");
    let theta = Parameter::angle("theta", 0.0, Range::Interval(-PI, PI)).unwrap();
    assert!(two.substitute_parameter(&["k1"], &theta).is_err());
    let off = Parameter::new("k", 5.5, Range::Percent(20.0)).unwrap();
    let e = two.substitute_parameter(&["k1", "k2"], &off).unwrap_err();
    assert!(e.to_string().contains("centred"), "{e}");
}

#[test]
fn nominal_of_asymmetric_range_and_samples() {
    let (m, k, c) = params();
    let osc = oscillator(&m, &k, &c);
    // k nominal 5 in [1, 6]: delta_nominal = (5 - 3.5) / 2.5 = 0.6.
    assert!((k.nominal_delta() - 0.6).abs() < 1e-15);
    let nom = osc.nominal().unwrap();
    assert!((nom.a()[(1, 0)] + 5.0 / 2.0).abs() < 1e-13);
    let mut rng = StdRng::seed_from_u64(4);
    for _ in 0..20 {
        let (values, sys) = osc.sample(&mut rng).unwrap();
        let named: Vec<(&str, f64)> = values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        for (p, (_, v)) in [&m, &k, &c].iter().zip(&named) {
            assert!(*v >= p.lo() && *v <= p.hi());
        }
        let again = osc.eval(&named).unwrap();
        assert!(rel_err(again.a(), sys.a()) < 1e-12);
    }
}

#[test]
fn lft_interconnections_commute_with_evaluation() {
    let (m, k, c) = params();
    let osc = oscillator(&m, &k, &c);
    let pos = osc.select(&[0], &[0]).unwrap();
    let gain = (Lft::parameter(&c) * 3.0).build().unwrap();
    let cl = pos.feedback(&gain, FeedbackSign::Negative).unwrap();
    let point = [("m", 2.3), ("k", 4.0), ("c", 0.07)];
    let direct = osc
        .eval(&point)
        .unwrap()
        .select(&[0], &[0])
        .unwrap()
        .feedback(
            &StateSpace::gain(DMatrix::from_element(1, 1, 0.21)).unwrap(),
            FeedbackSign::Negative,
        )
        .unwrap();
    let via_lft = cl.eval(&point).unwrap();
    assert!(rel_err(via_lft.a(), direct.a()) < 1e-12);
    // invio of a square LFT equals invio of its evaluation (1/m gain inverted: m).
    let inv_m = Lft::scalar(1.0)
        .unwrap()
        .try_div(&Lft::parameter(&m))
        .unwrap();
    let back = inv_m.invio(&[0]).unwrap();
    assert!((scalar_of(&back.eval(&[("m", 2.2)]).unwrap()) - 2.2).abs() < 1e-12);
    // Star product: evaluating after the product equals the product of the evaluations.
    let upper = osc.append(&Lft::scalar(0.5).unwrap()).unwrap(); // inputs [F, v], outputs [x, xd, v]
    let star = upper.star(&gain, 1, 1).unwrap();
    assert_eq!((star.nu(), star.ny()), (1, 2));
    let lower = StateSpace::gain(DMatrix::from_element(1, 1, 0.21)).unwrap();
    let direct = upper.eval(&point).unwrap().star(&lower, 1, 1).unwrap();
    let via_lft = star.eval(&point).unwrap();
    assert!(rel_err(via_lft.a(), direct.a()) < 1e-12);
    assert!(rel_err(via_lft.b(), direct.b()) < 1e-12);
}

#[test]
fn angle_parameter_gives_exact_trigonometry() {
    let t = Parameter::angle("theta", 0.0, Range::Interval(-PI, PI)).unwrap();
    let s = Lft::parameter(&t);
    let s2 = (&s * &s).build().unwrap();
    let one_plus = (&s2 + 1.0).build().unwrap();
    let den = (&one_plus * &one_plus).build().unwrap();
    let cos = ((&s2 * &s2 - &s2 * 6.0 + 1.0) / &den).build().unwrap();
    let sin = (&s * 4.0 * (1.0 - &s2) / &den).build().unwrap();
    let cos = cos.reduce(None).unwrap().model;
    let sin = sin.reduce(None).unwrap().model;
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..1000 {
        let th = rng.gen_range(-PI..=PI);
        assert!((scalar_of(&cos.eval(&[("theta", th)]).unwrap()) - th.cos()).abs() < 1e-12);
        assert!((scalar_of(&sin.eval(&[("theta", th)]).unwrap()) - th.sin()).abs() < 1e-12);
    }
    // A rational function of degree 4 in sigma needs at most 4 occurrences.
    assert!(cos.delta_size() <= 4, "{}", cos.delta_size());
}

#[test]
fn errors_name_the_parameter() {
    let (m, _, _) = params();
    let lm = Lft::parameter(&m);
    assert!(matches!(
        lm.eval(&[("m", 10.0)]),
        Err(Error::OutOfRange { .. })
    ));
    assert!(matches!(
        lm.eval(&[("mass", 1.0)]),
        Err(Error::Parameter { .. })
    ));
    // A second `m` with other data cannot join the first.
    let other = Parameter::new("m", 2.0, Range::Percent(10.0)).unwrap();
    assert!(matches!(
        (&lm + Lft::parameter(&other)).build(),
        Err(Error::Parameter { .. })
    ));
    // 1/(p - 1) with p in [0, 4], nominal 1: well posed at delta = 0 (p = 2), singular at the nominal.
    let p = Parameter::new("p", 1.0, Range::Interval(0.0, 4.0)).unwrap();
    match (1.0 / (Lft::parameter(&p) - 1.0)).build() {
        Err(Error::IllPosed { params, .. }) => assert_eq!(params, vec!["p".to_string()]),
        other => panic!("expected an ill-posed error, got {other:?}"),
    }
    // 1/(q - 1) with q symmetric about 1: singular already at delta = 0.
    let q = Parameter::new("q", 1.0, Range::PlusMinus(0.5)).unwrap();
    assert!(matches!(
        (1.0 / (Lft::parameter(&q) - 1.0)).build(),
        Err(Error::Singular { .. })
    ));
    // Mismatched sizes.
    let m2 = Lft::constant(DMatrix::identity(2, 2)).unwrap();
    let m3 = Lft::constant(DMatrix::identity(3, 3)).unwrap();
    assert!(matches!((&m2 + &m3).build(), Err(Error::Dimension { .. })));
}

/// `append_all` (by halves) is the one-after-the-other append: the same
/// channels and, at random points, the same A, B, C, D; with no others it
/// is the model itself.
#[test]
fn append_all_is_repeated_append() {
    let (m, k, c) = params();
    let (lm, lk, lc) = (Lft::parameter(&m), Lft::parameter(&k), Lft::parameter(&c));
    let osc = Lft::from(
        StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.2]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
        )
        .unwrap(),
    );
    let parts = [
        (&lm * &lk + 1.0).build().unwrap(),
        (&lk / &lm).build().unwrap(),
        osc,
        (&lc * &lm - &lk).build().unwrap(),
        (&lm * &lm).build().unwrap(),
    ];
    let sequential = parts[1..]
        .iter()
        .fold(parts[0].clone(), |acc, p| acc.append(p).unwrap());
    let halves = parts[0].append_all(&parts[1..]).unwrap();
    assert_eq!(
        (halves.nu(), halves.ny(), halves.nx()),
        (sequential.nu(), sequential.ny(), sequential.nx())
    );
    assert_eq!(halves.delta_size(), sequential.delta_size());
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..20 {
        let v = draw(&mut rng, &[&m, &k, &c]);
        let point = [("m", v[0]), ("k", v[1]), ("c", v[2])];
        let (a, b) = (
            halves.eval(&point).unwrap(),
            sequential.eval(&point).unwrap(),
        );
        for (x, y) in [
            (a.a(), b.a()),
            (a.b(), b.b()),
            (a.c(), b.c()),
            (a.d(), b.d()),
        ] {
            assert!(rel_err(x, y) < 1e-14, "{}", rel_err(x, y));
        }
    }
    let alone = parts[2].append_all(&[]).unwrap();
    assert_eq!(alone.m(), parts[2].m());
}

/// A loop ill-posed at the nominal but not at `delta = 0` is refused by
/// every interconnection that closes it, the error naming the parameter:
/// the loop decided on the nominal feed-throughs alone fails, and the full
/// check at the nominal then names what makes it singular. `p` in [0, 4],
/// nominal 1 (centre 2): `u = v + p y` on `y = u` is `1 - p`, singular at
/// the nominal, `-1` at `delta = 0`.
#[test]
fn a_loop_singular_at_the_nominal_is_refused_by_every_closure() {
    let p = Parameter::new("p", 1.0, Range::Interval(0.0, 4.0)).unwrap();
    let one = Lft::constant(DMatrix::identity(1, 1)).unwrap();
    let lp = Lft::parameter(&p);
    let names_p = |r: Result<Lft, Error>, how: &str| match r {
        Err(Error::IllPosed { params, .. }) => assert_eq!(params, vec!["p".to_string()], "{how}"),
        other => panic!("{how}: expected an ill-posed error, got {other:?}"),
    };
    names_p(one.feedback(&lp, FeedbackSign::Positive), "feedback");
    // [y0; y1] = [u0; p u1] with u0 = v + y1, u1 = y0: the loop is 1 - p.
    let plant = one.append(&lp).unwrap();
    names_p(plant.connect(&[(0, 1), (1, 0)], &[0], &[0]), "connection");
    // The identity's second channel closed through p: u1 = p y1 = p u1.
    let two = Lft::constant(DMatrix::identity(2, 2)).unwrap();
    names_p(two.star(&lp, 1, 1), "star");
    // Away from the singular point the same loops close.
    let q = Parameter::new("q", 3.0, Range::Interval(0.0, 4.0)).unwrap();
    let lq = Lft::parameter(&q);
    let closed = one.feedback(&lq, FeedbackSign::Negative).unwrap();
    let g = scalar_of(&closed.eval(&[("q", 3.5)]).unwrap());
    assert!((g - 1.0 / 4.5).abs() < 1e-14, "{g}");
}
