//! Runtime evaluation of an LFT at a parameter point (the full closure
//! `F_u(M, Delta)`), for Delta sizes of 32, 50 and 100 occurrences on a
//! 44-state, 8-input, 6-output model, against a straightforward dense
//! evaluation of the same formula.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::DMatrix;
use rand::{rngs::StdRng, Rng, SeedableRng};
use sdt_core::lft::{DeltaBlock, Lft, Parameter, Range};
use sdt_core::StateSpace;

const NX: usize = 44;
const NU: usize = 8;
const NY: usize = 6;

/// A random LFT with `nw` occurrences spread over four parameters; D22 is
/// scaled so that `I - D22 Delta` stays well conditioned on the whole box.
fn random_lft(nw: usize, rng: &mut StdRng) -> Lft {
    let (ni, no) = (NU + nw, NY + nw);
    let mut m = |r, c, s: f64| DMatrix::from_fn(r, c, |_, _| s * rng.gen_range(-1.0..1.0));
    let mut d = m(no, ni, 1.0);
    let d22 = d.view_mut((NY, NU), (nw, nw)).scale(0.3 / nw as f64);
    d.view_mut((NY, NU), (nw, nw)).copy_from(&d22);
    let sys = StateSpace::new(
        m(NX, NX, 1.0) - DMatrix::identity(NX, NX) * 8.0,
        m(NX, ni, 1.0),
        m(no, NX, 1.0),
        d,
    )
    .unwrap();
    let mut blocks = Vec::new();
    let sizes = [nw / 4, nw / 4, nw / 4, nw - 3 * (nw / 4)];
    for (k, &r) in sizes.iter().enumerate() {
        let p = Parameter::new(&format!("p{k}"), 1.0, Range::Percent(20.0)).unwrap();
        blocks.push(DeltaBlock {
            parameter: p,
            occurrences: r,
        });
    }
    Lft::from_augmented(sys, NU, NY, blocks).unwrap()
}

/// Dense `F_u`: `[A B; C D] + [B2; D12] Delta (I - D22 Delta)^-1 [C2 D21]`.
fn dense_fu(lft: &Lft, deltas: &[f64]) -> DMatrix<f64> {
    let m = lft.m();
    let (n, nw) = (lft.nx(), lft.delta_size());
    let (rows, cols) = (n + lft.ny(), n + lft.nu());
    let m11 = m.view((0, 0), (rows, cols));
    let m12 = m.view((0, cols), (rows, nw));
    let m21 = m.view((rows, 0), (nw, cols));
    let m22 = m.view((rows, cols), (nw, nw));
    let delta = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(
        lft.blocks()
            .iter()
            .zip(deltas)
            .flat_map(|(b, &d)| std::iter::repeat_n(d, b.occurrences))
            .collect(),
    ));
    let loop_inv = (DMatrix::identity(nw, nw) - m22 * &delta)
        .try_inverse()
        .unwrap();
    m11 + m12 * delta * loop_inv * m21
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("lft_eval");
    group.sample_size(20);
    group.warm_up_time(std::time::Duration::from_millis(300));
    group.measurement_time(std::time::Duration::from_secs(2));
    let mut rng = StdRng::seed_from_u64(7);
    for nw in [32usize, 50, 100] {
        let lft = random_lft(nw, &mut rng);
        let deltas = [0.3, -0.7, 0.9, -0.1];
        let a = lft.eval_normalised(&deltas).unwrap();
        let dense = dense_fu(&lft, &deltas);
        assert!((dense.view((0, 0), (NX, NX)) - a.a()).norm() < 1e-9 * a.a().norm());
        group.bench_with_input(BenchmarkId::new("runtime", nw), &nw, |b, _| {
            b.iter(|| lft.eval_normalised(&deltas).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("dense_fu", nw), &nw, |b, _| {
            b.iter(|| dense_fu(&lft, &deltas))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
