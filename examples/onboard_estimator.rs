//! The generated spacecraft model used the way an on-board estimator would:
//! at every step the model is evaluated at the current solar array angle,
//! discretised by zero-order hold with a fixed step, and the state is
//! propagated, without allocating and with every size fixed at generation.
//!
//! Run: `cargo run --release --example onboard_estimator`

#[allow(clippy::all, unused)]
mod sc_two_arrays {
    include!("../generated/rust/sc_two_arrays.rs");
}

use sc_two_arrays::{Params, ScTwoArrays};
use sdt::generated::Model;

const NX: usize = 16;
const NU: usize = 8;
const NY: usize = 6;
const DT: f64 = 0.05; // s
const STEPS: usize = 2000; // 100 s

fn main() {
    let mut x = [0.0f64; NX];
    let mut p = Params::nominal();
    let started = std::time::Instant::now();
    let mut peak_roll = 0.0f64;
    for k in 0..STEPS {
        let t = k as f64 * DT;
        // The arrays turn at 0.01 rad/s (one revolution per orbit would be ~1e-3).
        let pi = std::f64::consts::PI;
        p.theta = (0.2 + 0.01 * t + pi).rem_euclid(2.0 * pi) - pi;
        let (model, status) = ScTwoArrays::discretize(&p, DT);
        // Inside the range of theta, finite and well-conditioned: nothing set.
        assert!(status.is_ok(), "theta = {}: {status}", p.theta);
        // A 10 N m thruster torque about x on the hub during the first second.
        let mut u = [0.0f64; NU];
        u[3] = if t < 1.0 { 10.0 } else { 0.0 };
        let mut y = [0.0f64; NY];
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = (0..NX).map(|j| model.c[i][j] * x[j]).sum::<f64>()
                + (0..NU).map(|j| model.d[i][j] * u[j]).sum::<f64>();
        }
        let mut next = [0.0f64; NX];
        for (i, xi) in next.iter_mut().enumerate() {
            *xi = (0..NX).map(|j| model.a[i][j] * x[j]).sum::<f64>()
                + (0..NU).map(|j| model.b[i][j] * u[j]).sum::<f64>();
        }
        x = next;
        peak_roll = peak_roll.max(y[3].abs());
        if k % 400 == 0 {
            println!("t = {t:6.2} s  theta = {:+.4} rad  hub roll acceleration = {:+.4e} rad/s^2 (array vibration)", p.theta, y[3]);
        }
    }
    let per_step = started.elapsed().as_secs_f64() / STEPS as f64 * 1e6;
    println!("{STEPS} steps: eval + zero-order hold + propagation {per_step:.1} us per step; peak |Xdd_B(4)| = {peak_roll:.4e} rad/s^2");
}
