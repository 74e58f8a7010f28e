//! Assembly cost against the number of bodies: N flexible panels on
//! revolute joints (each with a mechanism and an angle parameter shared by
//! all joints) on a rigid hub with a free base, either in a chain (each
//! panel hung from the previous one's tip: the deepest tree) or in a star
//! (every panel on the hub: the widest).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sdt_core::assembly;
use sdt_core::spec::ModelSpec;

fn model(n: usize, star: bool) -> String {
    let mut s = String::from(
        "name = \"chain\"\n[params.theta]\nnominal = 0.1\nrange = [-1, 1]\nangle = true\n",
    );
    s += "[bodies.hub]\nkind = \"rigid\"\nmass = 100\ninertia = [[10, 0, 0], [0, 12, 0], [0, 0, 9]]\ncom = [0, 0, 0]\npoints = { B = [0, 0, 0], A = [0, 0.5, 0] }\n";
    for k in 0..n {
        s += &format!(
            "[bodies.p{k}]\nkind = \"flexible\"\nmass = 5\ninertia = [[0.5, 0, 0], [0, 0.1, 0], [0, 0, 0.5]]\ncom = [0, 0.5, 0]\npoints = {{ P = [0, 0, 0], C = [0, 1, 0] }}\ndamping = 0.005\nmodes = [{{ omega = {w}, participation = [0, 0, 1.0, 0.8, 0, 0], shapes = {{ C = [0, 0, 0.3, 0.2, 0, 0] }} }}]\n",
            w = 3.0 + k as f64
        );
        let parent = if k == 0 || star {
            "hub.A".to_string()
        } else {
            format!("p{}.C", k - 1)
        };
        s += &format!("[joints.j{k}]\nkind = \"revolute\"\nparent = \"{parent}\"\nchild = \"p{k}.P\"\naxis = [0, 1, 0]\nangle = \"theta\"\nmechanism = {{ stiffness = 100, damping = 2 }}\n");
    }
    s += "[base]\nbody = \"hub\"\npoint = \"B\"\nfree = true\n[[inputs]]\nname = \"W\"\nwrench = \"hub.B\"\n[[outputs]]\nname = \"A\"\naccel = \"hub.B\"\n";
    s
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("assembly");
    group.sample_size(10);
    group.warm_up_time(std::time::Duration::from_millis(200));
    group.measurement_time(std::time::Duration::from_secs(2));
    for (name, star) in [("flexible_chain", false), ("flexible_star", true)] {
        for n in [2usize, 4, 8, 16, 32] {
            let spec = ModelSpec::from_toml(&model(n, star), "model.toml").unwrap();
            let dir = std::path::Path::new(".");
            let built = assembly::build(&spec, "model.toml", dir).unwrap();
            eprintln!(
                "{name} N = {n}: {} states, theta occurs {} times",
                built.lft.nx(),
                built.occurrences("theta")
            );
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| assembly::build(&spec, "model.toml", dir).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
