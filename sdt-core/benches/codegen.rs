//! Generated code against the runtime on the bundled spacecraft
//! (`generated/rust/sc_two_arrays.rs`: 16 states, 8 inputs, 6 outputs,
//! 35 occurrences): `eval` against `Lft::eval`, one-frequency
//! `freq_response` against `Lft::eval` + `StateSpace::freqresp`, and 1000
//! frequencies (`freq_response_many`) against the runtime's reused
//! Hessenberg evaluator. Also the per-frequency kernel of the generated code
//! (`FreqResponse::eval`) at 44 states, 8 inputs, 6 outputs on a random
//! stable model, against the runtime `FrequencyEvaluator` on the same model.

#[allow(clippy::all, unused)]
mod sc_two_arrays {
    include!("../../generated/rust/sc_two_arrays.rs");
}

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use num_complex::Complex64;
use rand::{rngs::StdRng, Rng, SeedableRng};
use sc_two_arrays::{Params, ScTwoArrays};
use sdt_core::generated::{FreqResponse, Model, StateSpace as Fixed};
use sdt_core::linsys::{logspace, FrequencyEvaluator};
use sdt_core::StateSpace;

fn bench(c: &mut Criterion) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/models/sc_two_arrays.toml");
    let model = sdt_core::assembly::load(&file).unwrap();
    let lft = &model.lft;
    let (theta, m_hub) = (0.7, 950.0);
    let p = Params { theta, m_hub };
    let values = [("theta", theta), ("m_hub", m_hub)];
    let w = logspace(1e-2, 1e3, 1000).unwrap();

    let mut g = c.benchmark_group("codegen_sc_two_arrays");
    g.warm_up_time(std::time::Duration::from_millis(300));
    g.measurement_time(std::time::Duration::from_secs(2));
    g.bench_function("eval/generated", |b| {
        let mut out = Fixed::zeroed();
        b.iter(|| ScTwoArrays::eval_into(black_box(&p), &mut out))
    });
    g.bench_function("eval/runtime", |b| {
        b.iter(|| lft.eval(black_box(&values)).unwrap())
    });
    g.bench_function("freq_response_1/generated", |b| {
        b.iter(|| ScTwoArrays::freq_response(black_box(&p), black_box(3.0)))
    });
    g.bench_function("freq_response_1/runtime", |b| {
        b.iter(|| {
            lft.eval(black_box(&values))
                .unwrap()
                .freqresp(&[3.0])
                .unwrap()
        })
    });
    g.bench_function("freq_response_1000/generated", |b| {
        let mut out = vec![[[Complex64::new(0.0, 0.0); 8]; 6]; w.len()];
        b.iter(|| ScTwoArrays::freq_response_many(black_box(&p), &w, &mut out))
    });
    g.bench_function("freq_response_1000/runtime", |b| {
        b.iter(|| lft.eval(black_box(&values)).unwrap().freqresp(&w).unwrap())
    });
    g.bench_function("discretize/generated", |b| {
        b.iter(|| ScTwoArrays::discretize(black_box(&p), black_box(0.01)))
    });
    g.finish();

    // The per-frequency kernels at 44 states: 22 lightly damped modes
    // (1 to 100 rad/s, 0.5 % damping) in a random orthogonal basis, as in
    // scripts/python_control_compare.py.
    const N: usize = 44;
    let mut rng = StdRng::seed_from_u64(2024);
    let mut u = |r, c| DMatrix::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0));
    let mut a = DMatrix::zeros(N, N);
    for k in 0..N / 2 {
        let wk = 100f64.powf(k as f64 / (N / 2 - 1) as f64);
        a[(2 * k, 2 * k + 1)] = 1.0;
        a[(2 * k + 1, 2 * k)] = -wk * wk;
        a[(2 * k + 1, 2 * k + 1)] = -0.01 * wk;
    }
    let q = u(N, N).qr().q();
    let a = &q * a * q.transpose();
    let sys = StateSpace::new(a, u(N, 8), u(6, N), u(6, 8)).unwrap();
    let mut fixed = Fixed::<N, 8, 6>::zeroed();
    for i in 0..N {
        for j in 0..N {
            fixed.a[i][j] = sys.a()[(i, j)];
        }
        for j in 0..8 {
            fixed.b[i][j] = sys.b()[(i, j)];
        }
    }
    for i in 0..6 {
        for j in 0..N {
            fixed.c[i][j] = sys.c()[(i, j)];
        }
        for j in 0..8 {
            fixed.d[i][j] = sys.d()[(i, j)];
        }
    }
    let mut g = c.benchmark_group("codegen_kernel_44x8x6");
    g.warm_up_time(std::time::Duration::from_millis(300));
    g.measurement_time(std::time::Duration::from_secs(2));
    g.bench_function("prepare/block-diagonal", |b| {
        b.iter(|| FreqResponse::new(black_box(&fixed)))
    });
    g.bench_function("prepare/hessenberg", |b| {
        b.iter(|| FreqResponse::hessenberg(black_box(&fixed)))
    });
    type Prepare = fn(&Fixed<N, 8, 6>) -> FreqResponse<N, 8, 6>;
    let kernels: [(&str, Prepare); 2] = [
        ("block-diagonal", FreqResponse::new),
        ("hessenberg", FreqResponse::hessenberg),
    ];
    for (name, prepare) in kernels {
        g.bench_function(format!("1000 frequencies, prepared once/{name}"), |b| {
            let mut out = vec![[[Complex64::new(0.0, 0.0); 8]; 6]; w.len()];
            b.iter(|| {
                let mut f = prepare(black_box(&fixed));
                assert!(f.eval_many(&w, &mut out).is_ok());
                black_box(&out);
            })
        });
    }
    g.bench_function("1000 frequencies, prepared once/runtime evaluator", |b| {
        let mut out = DMatrix::zeros(6, 8);
        b.iter(|| {
            let mut f = FrequencyEvaluator::new(black_box(&sys));
            for &wk in &w {
                f.eval_into(wk, &mut out).unwrap();
                black_box(&out);
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
