//! Building one flexible body with many modes (BLOCKS.md section 3, N-port
//! body): `blocks::flexible::flexible_body` on a seeded random body with
//! 10 child ports and n = 50, 300, 1000 modes (`tests/common/random_flexible.rs`,
//! shared with the tests), and the assembly of that body clamped on a free
//! rigid hub (`assembly::build`, the model file parsed once beforehand).
//! The cost grows as the square of n (the size of the matrices filled), not
//! its cube.
//!
//!     cargo bench -p sdt-bench --bench flexible

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};
use sdt_core::assembly;
use sdt_core::blocks::flexible::flexible_body;
use sdt_core::spec::ModelSpec;

#[path = "../../tests/common/random_flexible.rs"]
mod random_flexible;

const PORTS: usize = 10;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("flexible_body");
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for n in [50, 300, 1000] {
        let body = random_flexible::random_body(n, PORTS, 1);
        let lft = flexible_body("flex", &body.data).expect("admissible random body");
        assert_eq!(lft.nx(), 2 * n);
        group.bench_with_input(BenchmarkId::new("block", n), &body, |b, body| {
            b.iter(|| flexible_body("flex", black_box(&body.data)).expect("admissible random body"))
        });
        let text = random_flexible::hub_model_toml(&body);
        let spec = ModelSpec::from_toml(&text, "flex_hub.toml").expect("model file");
        group.bench_with_input(BenchmarkId::new("hub_assembly", n), &spec, |b, spec| {
            b.iter(|| {
                assembly::build(black_box(spec), "flex_hub.toml", Path::new("."))
                    .expect("assembled")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
