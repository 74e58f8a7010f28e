//! Frequency response (`StateSpace::freqresp`, `FrequencyEvaluator`) against
//! a dense reference: `(jw I - A) X = B` solved by a complex LU with partial
//! pivoting at each frequency, `G = C X + D`.

mod common;

use common::*;
use nalgebra::DMatrix;
use num_complex::Complex64;
use sdt::linsys::{logspace, FrequencyEvaluator, StateSpace};
use sdt::Error;

/// Dense reference at one frequency: Gaussian elimination with partial
/// pivoting on the full complex matrix `jw I - A` (real and imaginary parts
/// kept in separate row-major arrays), then back substitution and
/// `G = C X + D`. Written out here rather than calling nalgebra's complex LU
/// because the tests run unoptimised and nalgebra's generic LU costs about
/// 0.2 s per 200-state factorisation there, 6x this loop; the loop is
/// checked against nalgebra's LU in `reference_solver_agrees_with_nalgebra_lu`.
fn dense_lu_response(sys: &StateSpace, w: f64) -> DMatrix<Complex64> {
    let (n, nu, ny) = (sys.nx(), sys.nu(), sys.ny());
    let (a, b) = (sys.a(), sys.b());
    let mut re = vec![0.0; n * n];
    let mut im = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            re[i * n + j] = -a[(i, j)];
        }
        im[i * n + i] = w;
    }
    let mut xr = vec![0.0; n * nu];
    let mut xi = vec![0.0; n * nu];
    for i in 0..n {
        for j in 0..nu {
            xr[i * nu + j] = b[(i, j)];
        }
    }
    for k in 0..n {
        // Partial pivoting on the largest modulus in column k.
        let mut p = k;
        let mut best = re[k * n + k].hypot(im[k * n + k]);
        for i in k + 1..n {
            let v = re[i * n + k].hypot(im[i * n + k]);
            if v > best {
                best = v;
                p = i;
            }
        }
        assert!(best > 0.0, "reference: jw I - A is singular at w = {w}");
        if p != k {
            for j in 0..n {
                re.swap(k * n + j, p * n + j);
                im.swap(k * n + j, p * n + j);
            }
            for j in 0..nu {
                xr.swap(k * nu + j, p * nu + j);
                xi.swap(k * nu + j, p * nu + j);
            }
        }
        let (pr, pi) = (re[k * n + k], im[k * n + k]);
        let den = pr * pr + pi * pi;
        let (ir, ii) = (pr / den, -pi / den);
        for i in k + 1..n {
            let (ar, ai) = (re[i * n + k], im[i * n + k]);
            let (lr, li) = (ar * ir - ai * ii, ar * ii + ai * ir);
            if lr == 0.0 && li == 0.0 {
                continue;
            }
            let (top_r, bot_r) = re.split_at_mut(i * n);
            let (top_i, bot_i) = im.split_at_mut(i * n);
            let (rk_r, rk_i) = (&top_r[k * n..k * n + n], &top_i[k * n..k * n + n]);
            let (ri_r, ri_i) = (&mut bot_r[..n], &mut bot_i[..n]);
            for j in k + 1..n {
                let (ur, ui) = (rk_r[j], rk_i[j]);
                ri_r[j] -= lr * ur - li * ui;
                ri_i[j] -= lr * ui + li * ur;
            }
            for j in 0..nu {
                let (ur, ui) = (xr[k * nu + j], xi[k * nu + j]);
                xr[i * nu + j] -= lr * ur - li * ui;
                xi[i * nu + j] -= lr * ui + li * ur;
            }
        }
    }
    for i in (0..n).rev() {
        for j in i + 1..n {
            let (ur, ui) = (re[i * n + j], im[i * n + j]);
            for c in 0..nu {
                let (vr, vi) = (xr[j * nu + c], xi[j * nu + c]);
                xr[i * nu + c] -= ur * vr - ui * vi;
                xi[i * nu + c] -= ur * vi + ui * vr;
            }
        }
        let pivot = Complex64::new(re[i * n + i], im[i * n + i]);
        for c in 0..nu {
            let v = Complex64::new(xr[i * nu + c], xi[i * nu + c]) / pivot;
            xr[i * nu + c] = v.re;
            xi[i * nu + c] = v.im;
        }
    }
    let (cm, d) = (sys.c(), sys.d());
    DMatrix::from_fn(ny, nu, |r, c| {
        let mut acc = Complex64::new(d[(r, c)], 0.0);
        for k in 0..n {
            acc += cm[(r, k)] * Complex64::new(xr[k * nu + c], xi[k * nu + c]);
        }
        acc
    })
}

#[test]
fn reference_solver_agrees_with_nalgebra_lu() {
    let mut r = rng(30);
    for n in [1, 7, 44] {
        let sys = random_stable(&mut r, n, 8, 6);
        for &w in &[0.0, 0.37, 5.0, 300.0] {
            let e = rel_err_c(&dense_lu_response(&sys, w), &dense_response(&sys, w));
            assert!(e < 1e-13, "n = {n}, w = {w}: {e:e}");
        }
    }
}

/// 50 frequencies log-spaced over `[1e-2, 1e3]` rad/s, plus `w = 0`.
fn frequencies() -> Vec<f64> {
    let mut w = vec![0.0];
    w.extend(log_frequencies(1e-2, 1e3, 50));
    w
}

/// Hessenberg response of a random stable model (`n` states, 8 inputs,
/// 6 outputs) against the dense reference: max relative error below `1e-9`
/// at every frequency; the reusable evaluator gives the very same numbers in
/// any order of evaluation.
fn check_against_dense(n: usize) {
    let mut r = rng(1000 + n as u64);
    let sys = random_stable(&mut r, n, 8, 6);
    let w = frequencies();
    // w = 0 is in the set: A must be nonsingular, which the construction
    // guarantees (every eigenvalue has real part <= -0.1); checked on the
    // small cases (the eigenvalues of 200 states cost seconds unoptimised).
    if n <= 44 {
        assert!(sys.poles().unwrap().iter().all(|p| p.re < -0.099));
    }
    let fr = sys.freqresp(&w).unwrap();
    assert_eq!(fr.w, w);
    assert_eq!(fr.response.len(), w.len());
    assert_eq!(fr.inputs, sys.inputs());
    assert_eq!(fr.outputs, sys.outputs());
    let mut worst = 0.0f64;
    for (k, &wk) in w.iter().enumerate() {
        assert_eq!(fr.response[k].shape(), (6, 8));
        let e = rel_err_c(&fr.response[k], &dense_lu_response(&sys, wk));
        worst = worst.max(e);
    }
    assert!(worst < 1e-9, "n = {n}: max relative error {worst:e}");
    // One evaluator reused backwards (work arrays carry nothing over), and
    // eval_into on a dirty output matrix.
    let mut ev = FrequencyEvaluator::new(&sys);
    let mut g = DMatrix::from_element(6, 8, Complex64::new(f64::NAN, 1.0));
    for (k, &wk) in w.iter().enumerate().rev() {
        ev.eval_into(wk, &mut g).unwrap();
        assert_eq!(g, fr.response[k], "n = {n}, w = {wk}");
    }
    assert_eq!(ev.eval(w[7]).unwrap(), fr.response[7]);
}

#[test]
fn dense_reference_1_state() {
    check_against_dense(1);
}

#[test]
fn dense_reference_5_states() {
    check_against_dense(5);
}

#[test]
fn dense_reference_44_states() {
    check_against_dense(44);
}

#[test]
fn dense_reference_120_states() {
    check_against_dense(120);
}

#[test]
fn dense_reference_200_states() {
    check_against_dense(200);
}

#[test]
fn lightly_damped_modes_at_and_around_resonance() {
    // 15 modes, zeta = 1e-3, hidden by an orthogonal change of coordinates;
    // frequencies at each wn and 0.1 % either side, where |G| peaks.
    let mut r = rng(31);
    let modes = 15;
    let n = 2 * modes;
    let mut a = DMatrix::zeros(n, n);
    let mut wn = Vec::new();
    for j in 0..modes {
        let w = 0.5 * 1.4f64.powi(j as i32);
        wn.push(w);
        a[(2 * j, 2 * j + 1)] = 1.0;
        a[(2 * j + 1, 2 * j)] = -w * w;
        a[(2 * j + 1, 2 * j + 1)] = -2.0 * 1e-3 * w;
    }
    let q = orthogonal(&mut r, n);
    let sys = StateSpace::new(
        q.transpose() * &a * &q,
        q.transpose() * uniform(&mut r, n, 8),
        uniform(&mut r, 6, n) * &q,
        uniform(&mut r, 6, 8),
    )
    .unwrap();
    let w: Vec<f64> = wn.iter().flat_map(|&x| [x * 0.999, x, x * 1.001]).collect();
    let fr = sys.freqresp(&w).unwrap();
    for (k, &wk) in w.iter().enumerate() {
        let e = rel_err_c(&fr.response[k], &dense_lu_response(&sys, wk));
        assert!(e < 1e-9, "w = {wk}: relative error {e:e}");
    }
}

/// `[[0, 1], [-w0^2, 0]]` (an undamped oscillator at `w0`) beside a random
/// stable block, not mixed: the pole `j w0` is exact in floating point.
fn oscillator_beside(r: &mut rand::rngs::StdRng, w0: f64, n: usize) -> StateSpace {
    let mut a = DMatrix::zeros(n + 2, n + 2);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -w0 * w0;
    a.view_mut((2, 2), (n, n)).copy_from(&stable_a(r, n, 0.1));
    StateSpace::new(
        a,
        uniform(r, n + 2, 3),
        uniform(r, 2, n + 2),
        DMatrix::zeros(2, 3),
    )
    .unwrap()
}

#[test]
fn frequency_at_an_undamped_pole_is_an_error() {
    let mut r = rng(32);
    for (w0, n) in [(2.0, 0), (2.0, 10), (0.5, 40), (3.0, 7)] {
        let sys = oscillator_beside(&mut r, w0, n);
        let mut ev = FrequencyEvaluator::new(&sys);
        assert_eq!(ev.eval(w0).unwrap_err(), Error::PoleAtFrequency { w: w0 });
        // A negative frequency is refused (G(-jw) is the conjugate of G(jw)).
        assert!(matches!(ev.eval(-w0), Err(Error::Argument { .. })));
        // The evaluator is still usable after the error, with correct numbers.
        let e = rel_err_c(
            &ev.eval(1.3 * w0).unwrap(),
            &dense_lu_response(&sys, 1.3 * w0),
        );
        assert!(e < 1e-10, "after the error: {e:e}");
        // freqresp stops at the pole.
        assert_eq!(
            sys.freqresp(&[0.1, w0, 10.0]).unwrap_err(),
            Error::PoleAtFrequency { w: w0 }
        );
    }
    // An integrator at w = 0.
    let int = StateSpace::new(
        DMatrix::zeros(1, 1),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    assert_eq!(
        int.freqresp(&[0.0]).unwrap_err(),
        Error::PoleAtFrequency { w: 0.0 }
    );
    // 1/s at w = 2: -j/2 exactly.
    let g = int.freqresp(&[2.0]).unwrap().response[0][(0, 0)];
    assert!((g - Complex64::new(0.0, -0.5)).norm() < 1e-16, "{g}");
}

#[test]
fn pole_mixed_by_a_rotation_gives_an_error_or_a_huge_response() {
    // After an orthogonal change of coordinates the pole of the stored A is
    // j w0 only to within rounding, so w0 is no longer exactly a pole: the
    // evaluator may return PoleAtFrequency or a response of the size
    // 1 / (rounding error); both say "resonance", neither may be moderate.
    let mut r = rng(33);
    let sys = oscillator_beside(&mut r, 2.0, 20);
    let q = orthogonal(&mut r, 22);
    let mixed = StateSpace::new(
        q.transpose() * sys.a() * &q,
        q.transpose() * sys.b(),
        sys.c() * &q,
        sys.d().clone(),
    )
    .unwrap();
    match mixed.freqresp(&[2.0]) {
        Err(e) => assert_eq!(e, Error::PoleAtFrequency { w: 2.0 }),
        Ok(fr) => assert!(fro(&fr.response[0]) > 1e12, "{}", fro(&fr.response[0])),
    }
}

#[test]
fn static_model_returns_d() {
    let mut r = rng(34);
    let d = uniform(&mut r, 6, 8);
    let sys = StateSpace::gain(d.clone()).unwrap();
    assert_eq!(sys.nx(), 0);
    let w = [0.0, 1e-3, 1.0, 1e6];
    let fr = sys.freqresp(&w).unwrap();
    for g in &fr.response {
        assert_eq!(*g, to_complex(&d));
    }
    let mut ev = FrequencyEvaluator::new(&sys);
    assert_eq!(ev.eval(3.0).unwrap(), to_complex(&d));
}

#[test]
fn non_finite_or_negative_frequency_is_an_error() {
    let mut r = rng(35);
    let sys = random_stable(&mut r, 3, 2, 2);
    for w in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0] {
        assert!(matches!(
            sys.freqresp(&[1.0, w]),
            Err(Error::Argument { .. })
        ));
    }
    // An empty frequency list is an empty response.
    assert!(sys.freqresp(&[]).unwrap().response.is_empty());
}

#[test]
fn magnitude_phase_and_singular_values() {
    // G = 1 / (s + 1) at w = 1: |G| = 1/sqrt(2) (-3.0103 dB), phase -pi/4;
    // at w = sqrt(3): |G| = 1/2, phase -pi/3.
    let g = StateSpace::new(
        DMatrix::from_element(1, 1, -1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    let fr = g.freqresp(&[1.0, 3f64.sqrt()]).unwrap();
    let mag = fr.magnitude_db(0, 0);
    let ph = fr.phase(0, 0);
    assert!((mag[0] + 10.0 * 2f64.log10()).abs() < 1e-13, "{}", mag[0]);
    assert!((mag[1] + 20.0 * 2f64.log10()).abs() < 1e-13, "{}", mag[1]);
    assert!((ph[0] + std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    assert!((ph[1] + std::f64::consts::FRAC_PI_3).abs() < 1e-15);
    // Singular values of a diagonal static gain, largest first.
    let s = StateSpace::gain(DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        0.5, -3.0, 2.0,
    ])))
    .unwrap();
    let sv = s.freqresp(&[1.0]).unwrap().singular_values().unwrap();
    assert_eq!(sv.len(), 1);
    let want = [3.0, 2.0, 0.5];
    for (x, y) in sv[0].iter().zip(want) {
        assert!((x - y).abs() < 1e-14, "{:?}", sv[0]);
    }
}

#[test]
fn logspace_endpoints_and_errors() {
    let w = logspace(1e-2, 1e2, 5).unwrap();
    for (x, y) in w.iter().zip([1e-2, 1e-1, 1.0, 1e1, 1e2]) {
        assert!((x - y).abs() <= 1e-15 * y, "{w:?}");
    }
    assert_eq!(logspace(3.0, 3.0, 1).unwrap(), vec![3.0]);
    assert!(logspace(0.0, 1.0, 5).is_err());
    assert!(logspace(2.0, 1.0, 5).is_err());
    assert!(logspace(1.0, 2.0, 0).is_err());
    assert!(logspace(1.0, f64::INFINITY, 3).is_err());
}
