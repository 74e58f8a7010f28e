//! Time per call of the generated `eval_into` (A, B, C, D at a parameter
//! point) on the bundled `sc_ten_mode_arrays` and on the random dense
//! spacecraft of seeds 1 and 2 (`sdt_bench::dense_spacecraft`, generated
//! by the build script), at theta = 0 and theta = 0.7 rad (m_hub = 1100 kg):
//! the minimum over 30 repeats of the mean of 2000 calls (the machine may
//! be loaded by other work; the minimum is the least disturbed figure).
//!
//!     cargo run --release -p sdt-bench --features dense --bin eval_timing

use std::hint::black_box;
use std::time::Instant;

use sdt_runtime::{FixedStateSpace, GeneratedModel, Status};

#[allow(clippy::all, unused)]
mod sc_ten_mode_arrays {
    include!("../../../generated/rust/sc_ten_mode_arrays.rs");
}
#[allow(clippy::all, unused)]
mod dense_spacecraft_1 {
    include!(concat!(env!("OUT_DIR"), "/dense_spacecraft_1.rs"));
}
#[allow(clippy::all, unused)]
mod dense_spacecraft_2 {
    include!(concat!(env!("OUT_DIR"), "/dense_spacecraft_2.rs"));
}

/// Microseconds per `eval_into` at `(theta, m_hub)`.
fn time<M, const NX: usize, const NU: usize, const NY: usize>(theta: f64, m_hub: f64) -> f64
where
    M: GeneratedModel<NX, NU, NY>,
{
    let p = M::params_from_slice(&[theta, m_hub]);
    let mut out = Box::new(FixedStateSpace::<NX, NU, NY>::default());
    assert_eq!(M::eval_into(&p, &mut out), Status::OK, "{}", M::NAME);
    let calls = 2000;
    let mut best = f64::INFINITY;
    // The status of every call is kept: no call is dead.
    let mut all = Status::OK;
    for _ in 0..30 {
        let start = Instant::now();
        for _ in 0..calls {
            all |= M::eval_into(black_box(&p), &mut out);
            black_box(&out);
        }
        best = best.min(start.elapsed().as_secs_f64() / calls as f64);
    }
    assert_eq!(all, Status::OK, "{}", M::NAME);
    best * 1e6
}

fn report<M, const NX: usize, const NU: usize, const NY: usize>()
where
    M: GeneratedModel<NX, NU, NY>,
{
    for theta in [0.0, 0.7] {
        println!(
            "{:<22} theta = {theta:<4} eval {:8.2} us",
            M::NAME,
            time::<M, NX, NU, NY>(theta, 1100.0)
        );
    }
}

fn main() {
    report::<sc_ten_mode_arrays::ScTenModeArrays, 44, 8, 6>();
    report::<dense_spacecraft_1::DenseSpacecraft1, 44, 8, 6>();
    report::<dense_spacecraft_2::DenseSpacecraft2, 44, 8, 6>();
}
