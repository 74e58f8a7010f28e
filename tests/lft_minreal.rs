//! The minimal realisation of a parameter-varying model
//! (`Lft::minreal_states`):
//! at random parameter points its frequency response is the original's
//! (1e-9 relative), on random LFTs with hidden uncontrollable and
//! unobservable states and on the bundled models that lose states; and what
//! it removes from a rigid body carrying a wheel of zero nominal spin (the
//! guide's tutorial 10.2).

mod common;

use common::{rng, uniform, well_conditioned};
use nalgebra::DMatrix;
use rand::Rng;
use sdt::assembly;
use sdt::lft::{DeltaBlock, Lft, Parameter, Range};
use sdt::spec::ModelSpec;
use sdt::StateSpace;

const W: [f64; 5] = [0.05, 0.7, 3.1, 17.0, 90.0];

/// Largest normwise relative difference of the frequency responses of the
/// two LFTs at `points` random parameter points, over [`W`].
fn worst_difference(full: &Lft, reduced: &Lft, points: usize, seed: u64) -> f64 {
    let mut r = rng(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..points {
        let (values, g) = full.sample(&mut r).unwrap();
        // Parameters the reduced model no longer depends on are left out.
        let kept: Vec<(&str, f64)> = values
            .iter()
            .filter(|(n, _)| reduced.blocks().iter().any(|b| b.parameter.name() == n))
            .map(|(n, v)| (n.as_str(), *v))
            .collect();
        let h = reduced.eval(&kept).unwrap();
        let (a, b) = (g.freqresp(&W).unwrap(), h.freqresp(&W).unwrap());
        for (x, y) in a.response.iter().zip(&b.response) {
            worst = worst.max((x - y).norm() / x.norm());
        }
    }
    worst
}

/// A random LFT: a minimal augmented part of `n` states (inputs `[u; w]`,
/// outputs `[y; z]`, two parameters with 2 and 1 occurrences) plus one
/// state that no input or Delta channel reaches and two that no output or
/// Delta channel sees, hidden by a random change of state coordinates.
fn hidden_lft(seed: u64, n: usize) -> Lft {
    let mut r = rng(seed);
    let (nu, ny, nw) = (2, 2, 3);
    let (ni, no) = (nu + nw, ny + nw);
    let nt = n + 3;
    let mut a = DMatrix::<f64>::zeros(nt, nt);
    let core = common::stable_a(&mut r, n, 0.2);
    a.view_mut((0, 0), (n, n)).copy_from(&core);
    // Uncontrollable state n: it drives the others but nothing drives it.
    a[(n, n)] = -r.gen_range(0.5..2.0);
    for i in (0..n).chain(n + 1..nt) {
        a[(i, n)] = r.gen_range(-1.0..1.0);
    }
    // Unobservable states n+1, n+2: driven by the others, driving nothing.
    let tail = common::stable_a(&mut r, 2, 0.3);
    a.view_mut((n + 1, n + 1), (2, 2)).copy_from(&tail);
    for i in n + 1..nt {
        for j in 0..n {
            a[(i, j)] = r.gen_range(-1.0..1.0);
        }
    }
    let mut b = uniform(&mut r, nt, ni);
    b.row_mut(n).fill(0.0);
    let mut c = uniform(&mut r, no, nt);
    c.column_mut(n + 1).fill(0.0);
    c.column_mut(n + 2).fill(0.0);
    let mut d = uniform(&mut r, no, ni);
    // A small D22 keeps I - D22 Delta invertible over the box.
    let d22 = d.view((ny, nu), (nw, nw)) * 0.2;
    d.view_mut((ny, nu), (nw, nw)).copy_from(&d22);
    let t = well_conditioned(&mut r, nt);
    let t_inv = t.clone().try_inverse().unwrap();
    let sys = StateSpace::new(&t_inv * a * &t, t_inv * b, c * t, d).unwrap();
    let blocks = vec![
        DeltaBlock {
            parameter: Parameter::new("k", 2.0, Range::Percent(30.0)).unwrap(),
            occurrences: 2,
        },
        DeltaBlock {
            parameter: Parameter::new("c", -0.5, Range::PlusMinus(0.4)).unwrap(),
            occurrences: 1,
        },
    ];
    Lft::from_augmented(sys, nu, ny, blocks).unwrap()
}

#[test]
fn hidden_states_of_random_lfts_are_removed_exactly() {
    for (seed, n) in [(1, 6), (2, 10), (3, 15)] {
        let lft = hidden_lft(seed, n);
        let r = lft.minreal_states(None).unwrap();
        assert_eq!((r.removed, r.model.nx()), (3, n), "seed {seed}");
        let worst = worst_difference(&lft, &r.model, 5, seed + 10);
        assert!(worst < 1e-9, "seed {seed}: {worst:e}");
    }
}

#[test]
fn bundled_models_that_lose_states_keep_their_response() {
    let root = env!("CARGO_MANIFEST_DIR");
    // (model, states removed): the two identical arrays, the NASTRAN rod
    // (minimal: nothing removed), the three panels' redundant rigid
    // states, the wheel pyramid whose momenta cancel at every spin.
    for (name, removed) in [
        ("sc_two_arrays", 2),
        ("sc_nastran_rod", 0),
        ("three_panel_array", 12),
        ("wheel_platform", 8),
    ] {
        let path = format!("{root}/examples/models/{name}.toml");
        let model = assembly::load(std::path::Path::new(&path)).unwrap();
        let r = model.lft.minreal_states(None).unwrap();
        assert_eq!(r.removed, removed, "{name}");
        let worst = worst_difference(&model.lft, &r.model, 4, 7);
        assert!(worst < 1e-9, "{name}: {worst:e}");
    }
}

/// The guide's tutorial 10.2: a rigid body with one wheel on its z axis,
/// the spin a parameter of nominal 0 (so the nominal model has no
/// gyroscopic coupling), torques in, the rate at O out.
const SINGLE_WHEEL: &str = r#"
name = "single_wheel"

[params.spin]
nominal = 0.0
plus_minus = 1047.2

[bodies.body]
kind = "rigid"
mass = 100
inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]]
com = [0, 0, 0]
points = { O = [0, 0, 0] }

[bodies.rw]
kind = "wheel"
axis = [0, 0, 1]
mass = 1
axial_inertia = 0.0955
radial_inertia = 0.05
spin = "spin"
com = [0, 0, 0]
points = { P = [0, 0, 0] }

[joints.m]
kind = "clamped"
parent = "body.O"
child = "rw.P"

[base]
body = "body"
point = "O"
free = true

[[inputs]]
name = "T"
force = "body.O"
dofs = ["rx", "ry", "rz"]

[[outputs]]
name = "w"
rate = "body.O"
"#;

#[test]
fn a_wheel_at_zero_nominal_spin_keeps_its_gyroscopic_mode() {
    let spec = ModelSpec::from_toml(SINGLE_WHEEL, "single_wheel.toml").unwrap();
    let model = assembly::build(&spec, "single_wheel.toml", std::path::Path::new(".")).unwrap();
    let lft = &model.lft;
    // 6 rate integrators (3 translations the torques do not reach) and the
    // wheel's 2 transverse rate states.
    assert_eq!(lft.nx(), 8);
    let r = lft.minreal_states(None).unwrap();
    // Removed: the 3 translation integrators and 2 states that duplicate
    // the body's x and y rate integrators; left: the 3 angular rates, which
    // carry the gyroscopic mode at every spin. The 2 spin occurrences stay.
    assert_eq!(r.model.nx(), 3);
    assert_eq!(r.model.blocks()[0].occurrences, 2);
    let worst = worst_difference(lft, &r.model, 6, 3);
    assert!(worst < 1e-9, "{worst:e}");
    // At spin = 104.72 rad/s (h = 10 N m s): the nutation frequency
    // h / sqrt(Jx Jy) of the body with the wheel's radial inertia added.
    let spin = 104.72;
    let g = r.model.eval(&[("spin", spin)]).unwrap();
    let poles = g.poles().unwrap();
    let h = 0.0955 * spin;
    let (jx, jy): (f64, f64) = (75.0 + 0.05, 40.0 + 0.05);
    let nutation = h / (jx * jy).sqrt();
    let found = poles.iter().map(|z| z.im.abs()).fold(0.0, f64::max);
    assert!(
        (found - nutation).abs() < 1e-9 * nutation,
        "{found} vs {nutation}"
    );
    // At the nominal spin (0) the reduced model is three integrators.
    let g0 = r.model.nominal().unwrap();
    assert!(g0.poles().unwrap().iter().all(|z| z.norm() < 1e-12));
}
