//! Time simulation of the bundled 44-state sc_ten_mode_arrays model:
//!
//! * `simulate/lti_1e5_steps`: 10^5 zero-order-hold steps (dt = 1 ms,
//!   100 s) of the nominal model under a torque pulse and a sine on a
//!   drive (target: under 1 s);
//! * `simulate/scheduled_100_steps`: the same model with the arrays turning,
//!   `theta = 0.2 + 0.01 t`, 1 s at dt = 10 ms (100 output steps, the
//!   model evaluated along the schedule with the default tolerance 1e-6):
//!   the time per output step is the time reported divided by 100.
//!
//!     cargo bench -p sdt-core --bench simulate

use criterion::{criterion_group, criterion_main, Criterion};
use sdt_core::analysis::signal::{Schedule, Signal};
use sdt_core::analysis::simulate::{simulate, simulate_scheduled, Options};
use sdt_core::assembly;
use sdt_core::spec::ModelSpec;

fn bench(c: &mut Criterion) {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/models/sc_ten_mode_arrays.toml"
    );
    let spec = ModelSpec::load(std::path::Path::new(file)).unwrap();
    let model = assembly::build(&spec, file, std::path::Path::new(".")).unwrap();
    let sys = model.lft.nominal().unwrap();
    let inputs = vec![
        (
            sys.inputs()[3].clone(),
            Signal::Pulse {
                t0: 0.5,
                width: 0.2505,
                amp: 10.0,
            },
        ),
        (
            sys.inputs()[6].clone(),
            Signal::Sine {
                amp: 1.0,
                w: 3.0,
                phase: 0.0,
            },
        ),
    ];
    eprintln!(
        "sc_ten_mode_arrays: {} states, {} inputs, {} outputs",
        sys.nx(),
        sys.nu(),
        sys.ny()
    );
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    group.warm_up_time(std::time::Duration::from_millis(500));
    group.measurement_time(std::time::Duration::from_secs(5));
    let lti = Options::new(100.0, 1e-3);
    group.bench_function("lti_1e5_steps", |b| {
        b.iter(|| {
            let sim = simulate(&sys, &inputs, &lti, &mut |_| {}).unwrap();
            assert_eq!(sim.t.len(), 100_001);
            sim
        })
    });
    let theta = [Schedule::parse("theta = 0.2 + 0.01 * t").unwrap()];
    let lpv = Options::new(1.0, 1e-2);
    let sim = simulate_scheduled(&model.lft, &theta, &inputs, &lpv, &mut |_| {}).unwrap();
    eprintln!(
        "scheduled: {} substeps for {} output steps",
        sim.substeps,
        sim.t.len() - 1
    );
    group.bench_function("scheduled_100_steps", |b| {
        b.iter(|| simulate_scheduled(&model.lft, &theta, &inputs, &lpv, &mut |_| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
