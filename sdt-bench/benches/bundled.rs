//! Generated code against the runtime on every bundled model
//! (`examples/models/*.toml`, generated code checked in as
//! `generated/rust/*.rs`), at a parameter point off nominal (each parameter
//! 30 % of the way to the upper end of its range):
//!
//! * `eval/generated` (`Model::eval_into`) against `eval/runtime` (`Lft::eval`);
//! * `freq_response_200/generated` (`Model::freq_response_many`, 200
//!   log-spaced frequencies from 1e-2 to 1e3 rad/s) against
//!   `freq_response_200/runtime` (`Lft::eval` + `StateSpace::freqresp`) and
//!   `freq_response_200/dense` (`Lft::eval` + a complex LU of `jw I - A`
//!   per frequency).
//!
//! * `sensitivities/generated` (`eval_with_sensitivities_into`: A, B, C, D
//!   and their derivatives with respect to every parameter) and
//!   `sensitivities/runtime` (`Model::eval_with_sensitivities`), to be read
//!   against `eval/generated` and `eval/runtime`.
//!
//! The results agree (1e-12 / 1e-10 relative) before they are timed.
//!
//!     cargo bench -p sdt-bench --bench bundled
//!     cargo run --release -p sdt-bench --bin bench_report

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use sdt_runtime::{FixedStateSpace, GeneratedModel};

macro_rules! bundled {
    ($c:expr, $name:ident, $ty:ident) => {{
        #[allow(clippy::all, unused)]
        mod $name {
            include!(concat!("../../generated/rust/", stringify!($name), ".rs"));
        }
        let model = sdt_bench::load_bundled(stringify!($name));
        let point = sdt_bench::bundled_point(&model);
        sdt_bench::compare::<$name::$ty, { $name::NX }, { $name::NU }, { $name::NY }>(
            $c,
            stringify!($name),
            &model,
            &point,
        );
        let values: Vec<f64> = point.iter().map(|&(_, v)| v).collect();
        let p = <$name::$ty as GeneratedModel<{ $name::NX }, { $name::NU }, { $name::NY }>>::params_from_slice(&values);
        let mut out = FixedStateSpace::zeroed();
        let mut dout: [FixedStateSpace<{ $name::NX }, { $name::NU }, { $name::NY }>; $name::NP] =
            std::array::from_fn(|_| FixedStateSpace::zeroed());
        let status = $name::$ty::eval_with_sensitivities_into(&p, &mut out, &mut dout);
        assert!(status.is_ok(), "{}: sensitivities status", stringify!($name));
        let pairs: Vec<(&str, f64)> = point.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let mut g = $c.benchmark_group(stringify!($name));
        g.warm_up_time(Duration::from_millis(300));
        g.measurement_time(Duration::from_millis(1500));
        g.bench_function("sensitivities/generated", |b| {
            b.iter(|| $name::$ty::eval_with_sensitivities_into(black_box(&p), &mut out, &mut dout))
        });
        g.bench_function("sensitivities/runtime", |b| {
            b.iter(|| model.eval_with_sensitivities(black_box(&pairs)).unwrap())
        });
        g.finish();
    }};
}

fn bench(c: &mut Criterion) {
    bundled!(c, chaser_arm, ChaserArm);
    bundled!(c, four_bar, FourBar);
    bundled!(c, four_bar_free, FourBarFree);
    bundled!(c, sc_ten_mode_arrays, ScTenModeArrays);
    bundled!(c, sc_two_arrays, ScTwoArrays);
    bundled!(c, wheel_platform, WheelPlatform);
}

criterion_group!(benches, bench);
criterion_main!(benches);
