//! What the criterion benches share.

use benches::Workload;
use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, BenchmarkId};
use std::hint::black_box;

/// The one seed of every input table.
pub(crate) const SEED: u64 = 0x5EED_2024;

/// Benchmarks one [`Workload::step`] as `<name>/<channels>`.
pub(crate) fn bench<W: Workload>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    channels: usize,
    mut workload: W,
) {
    group.bench_function(BenchmarkId::new(name, channels), |b| {
        b.iter(|| black_box(workload.step()))
    });
}
