//! Time simulation (issue 11, section 3) on random and bundled models:
//! the zero-order hold against the static gain, the scheduled (LPV) run of
//! the rotating arrays against a run with a 100 times finer step.

mod common;

use sdt::analysis::signal::{Schedule, Signal};
use sdt::analysis::simulate::{simulate, simulate_scheduled, Options, Simulation};
use sdt::assembly::Model;

fn load(name: &str) -> Model {
    let file = format!("{}/examples/models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&file).unwrap();
    common::build_model(&text, &file).unwrap()
}

fn quiet() -> impl FnMut(f64) {
    |_| {}
}

/// Random stable models (numerical range in Re s <= -0.1, so |exp(A t)| <=
/// exp(-0.1 t)) under a step that switches on inside a step of the hold:
/// after 300 s the transient is below exp(-30) = 1e-13 and the outputs are
/// the static gain (a linear solve, not an exponential) times the step.
#[test]
fn random_step_responses_settle_on_the_static_gain() {
    let mut rng = common::rng(41);
    for n in [3, 8, 17] {
        let sys = common::random_stable(&mut rng, n, 2, 3);
        let g = sys.dcgain().unwrap().matrix().unwrap();
        let (t0, amp) = (0.537, 1.7);
        let inputs = vec![(sys.inputs()[1].clone(), Signal::Step { t0, amp })];
        let sim = simulate(&sys, &inputs, &Options::new(300.0, 0.1), &mut quiet()).unwrap();
        let last = sim.y.last().unwrap();
        let scale = g.column(1).amax() * amp;
        for i in 0..3 {
            let want = g[(i, 1)] * amp;
            assert!(
                (last[i] - want).abs() < 1e-9 * scale,
                "n = {n}, output {i}: {} vs {want}",
                last[i]
            );
        }
    }
}

/// The scheduled run: sc_two_arrays with the arrays turning at 0.05 rad/s
/// from 0.2 rad, a torque pulse on the hub (about x) and a step on the
/// first drive, 10 s. The reference has a 100 times finer output step and a
/// 25 times tighter tolerance (its error is at most 4 % of the bound checked).
fn rotating(dt: f64, tol: f64) -> Simulation {
    let model = load("sc_two_arrays");
    let theta = Schedule::parse("theta = 0.2 + 0.05 * t").unwrap();
    let inputs = vec![
        (
            "W_B(4)".to_string(),
            Signal::Pulse {
                t0: 0.5,
                width: 0.75,
                amp: 20.0,
            },
        ),
        ("Cm1".to_string(), Signal::Step { t0: 2.0, amp: 3.0 }),
    ];
    let mut o = Options::new(10.0, dt);
    o.tol = tol;
    o.record_states = true;
    simulate_scheduled(&model.lft, &[theta], &inputs, &o, &mut quiet()).unwrap()
}

fn state_error(run: &Simulation, reference: &Simulation, every: usize) -> (f64, f64) {
    let mut err = 0.0f64;
    let mut largest = 0.0f64;
    for (k, x) in run.x.iter().enumerate() {
        let r = &reference.x[k * every];
        assert!((run.t[k] - reference.t[k * every]).abs() < 1e-9);
        for (a, b) in x.iter().zip(r) {
            err = err.max((a - b).abs());
            largest = largest.max(b.abs());
        }
    }
    (err, largest)
}

#[test]
fn the_scheduled_run_meets_its_stated_error_bound() {
    let tol = 1e-6;
    let run = rotating(0.05, tol);
    let reference = rotating(0.0005, tol / 25.0);
    let (err, largest) = state_error(&run, &reference, 100);
    // The stated bound: state error <= tol * max |x|.
    assert!(
        err <= tol * largest,
        "error {err:e} > tol {tol:e} x max |x| {largest:e}"
    );
    // The run's own estimate is of the same order as the error it bounds.
    assert!(run.error_estimate <= tol * largest);
    // The control does the work: one step per output step (a tolerance so
    // loose that nothing is refined) misses the bound.
    let loose = rotating(0.05, 1e3);
    let (loose_err, _) = state_error(&loose, &reference, 100);
    assert!(
        loose_err > 3.0 * tol * largest,
        "unrefined error {loose_err:e}: the check would not see a missing control"
    );
    eprintln!(
        "substeps {} (reference {}), error {err:e}, bound {:e}, unrefined error {loose_err:e}",
        run.substeps,
        reference.substeps,
        tol * largest
    );
}

/// A constant schedule is the LTI model at that value: the frozen model is
/// exact, and the error control accepts the first substep.
#[test]
fn a_constant_schedule_is_the_lti_run() {
    let model = load("sc_two_arrays");
    let inputs = vec![(
        "Cm2".to_string(),
        Signal::Sine {
            amp: 2.0,
            w: 5.0,
            phase: 0.3,
        },
    )];
    let o = Options::new(5.0, 0.01);
    // 7 rad wraps to 7 - 2 pi.
    let theta = Schedule::parse("theta = 7").unwrap();
    let lpv = simulate_scheduled(&model.lft, &[theta], &inputs, &o, &mut quiet()).unwrap();
    let sys = model
        .lft
        .eval(&[("theta", 7.0 - 2.0 * std::f64::consts::PI)])
        .unwrap();
    let lti = simulate(&sys, &inputs, &o, &mut quiet()).unwrap();
    let scale = lti.y.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in lpv.y.iter().zip(&lti.y) {
        for (p, q) in a.iter().zip(b) {
            assert!((p - q).abs() < 1e-11 * scale, "{p} vs {q}");
        }
    }
    let e = simulate_scheduled(
        &model.lft,
        &[Schedule::parse("thetta = t").unwrap()],
        &inputs,
        &o,
        &mut quiet(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("did you mean `theta`"), "{e}");
}

/// A long run at the default tolerance from rest, the input arriving late
/// (the arrays at orbital rate over one 5000 s orbit, a torque pulse at
/// 10 s): the error budget per substep, `tol h / t_end` of the largest
/// state, falls below the rounding of a substep right after the pulse's
/// edge, and the run was refused (substeps below 1e-12 t_end). With the
/// rounding floor it completes, and agrees with the same run at a 100
/// times tighter tolerance within the stated bound.
#[test]
fn a_long_run_from_rest_with_a_late_pulse_completes() {
    let model = load("sc_two_arrays");
    let run = |tol: f64| {
        let theta = Schedule::parse("theta = 2 * pi / 5000 * t").unwrap();
        let inputs = vec![(
            "W_B(4)".to_string(),
            Signal::Pulse {
                t0: 10.0,
                width: 2.0,
                amp: 5.0,
            },
        )];
        let mut o = Options::new(5000.0, 10.0);
        o.tol = tol;
        o.record_states = true;
        simulate_scheduled(&model.lft, &[theta], &inputs, &o, &mut quiet()).unwrap()
    };
    let (run, reference) = (run(1e-6), run(1e-8));
    let (err, largest) = state_error(&run, &reference, 1);
    assert!(largest > 0.0);
    assert!(err <= 1e-6 * largest, "{err:e} of {largest:e}");
}
