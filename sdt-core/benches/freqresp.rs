//! Frequency response of random stable models (8 inputs, 6 outputs, 1000
//! frequencies) at 16, 44, 76 and 200 states: the Hessenberg path
//! (`StateSpace::freqresp`, and a reused `FrequencyEvaluator` writing into
//! one output matrix) against a dense complex LU solve of `(jw I - A) X = B`
//! at each frequency (the dense solve is shared with the generated-code
//! benchmarks: `sdt-bench/src/dense.rs`).

#[path = "../../sdt-bench/src/dense.rs"]
mod dense;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};
use dense::{dense_response, rel_err};
use nalgebra::DMatrix;
use rand::{rngs::StdRng, Rng, SeedableRng};
use sdt_core::linsys::{logspace, FrequencyEvaluator};
use sdt_core::StateSpace;

const NU: usize = 8;
const NY: usize = 6;
const NW: usize = 1000;

/// `A = -(M M^T / n + 0.1 I) + (S - S^T)`: every eigenvalue has real part <= -0.1.
fn random_stable(n: usize, rng: &mut StdRng) -> StateSpace {
    let mut u = |r, c, s: f64| DMatrix::from_fn(r, c, |_, _| s * rng.gen_range(-1.0..1.0));
    let m = u(n, n, 1.0);
    let s = u(n, n, 3.0 / (n as f64).sqrt());
    let a = -(&m * m.transpose() / n as f64 + DMatrix::identity(n, n) * 0.1) + (&s - s.transpose());
    StateSpace::new(a, u(n, NU, 1.0), u(NY, n, 1.0), u(NY, NU, 1.0)).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("freqresp_1000");
    group.sample_size(10);
    group.sampling_mode(SamplingMode::Flat);
    group.warm_up_time(std::time::Duration::from_millis(200));
    group.measurement_time(std::time::Duration::from_secs(2));
    let w = logspace(1e-2, 1e3, NW).unwrap();
    let mut rng = StdRng::seed_from_u64(2024);
    for n in [16usize, 44, 76, 200] {
        let sys = random_stable(n, &mut rng);
        // The paths agree before they are timed.
        let fast = sys.freqresp(&w).unwrap();
        let dense = dense_response(&sys, &w);
        let worst = fast
            .response
            .iter()
            .zip(&dense)
            .map(|(g, r)| rel_err(g, r))
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "n = {n}: relative error {worst:e}");

        group.bench_with_input(BenchmarkId::new("hessenberg_freqresp", n), &n, |b, _| {
            b.iter(|| sys.freqresp(&w).unwrap())
        });
        let mut ev = FrequencyEvaluator::new(&sys);
        let mut g = DMatrix::zeros(NY, NU);
        group.bench_with_input(
            BenchmarkId::new("hessenberg_evaluator_reuse", n),
            &n,
            |b, _| {
                b.iter(|| {
                    for &wk in &w {
                        ev.eval_into(wk, &mut g).unwrap();
                    }
                    g[(0, 0)]
                })
            },
        );
        group.bench_with_input(BenchmarkId::new("dense_complex_lu", n), &n, |b, _| {
            b.iter(|| dense_response(&sys, &w))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
