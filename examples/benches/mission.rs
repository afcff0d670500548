//! Throughput of the mission: one full nominal mission per paper family (PID, standard and
//! cascaded EHGO; 1 kHz physics, about 41–48 s simulated), and a 20-mission sweep over those
//! three families in parallel.
//!
//! `cargo bench -p perching-mission --bench mission -- --warm-up-time 1 --measurement-time 3`
//! Real-time factor = simulated duration (printed once per family below) / time per mission.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use perching_mission::study::sweep::{self, Shard};
use perching_mission::{Family, Scenario, Tuning, mission};

fn one_mission(c: &mut Criterion) {
    let tuning = Tuning::default();
    let scenario = Scenario::nominal(1);
    let mut group = c.benchmark_group("mission");
    for family in Family::ALL {
        let simulated = mission::run(family, &scenario, &tuning)
            .expect("nominal mission")
            .metrics
            .duration_s;
        eprintln!("{family}: nominal mission simulates {simulated:.2} s");
        group.throughput(Throughput::Elements(1));
        group.bench_function(family.slug(), |b| {
            b.iter(|| mission::run(family, black_box(&scenario), &tuning).expect("mission"))
        });
    }
    group.finish();
}

fn sweep_throughput(c: &mut Criterion) {
    const MISSIONS: u64 = 20;
    let tuning = Tuning::default();
    let seeds: Vec<u64> = (1..=MISSIONS).collect();
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.throughput(Throughput::Elements(MISSIONS * Family::ALL.len() as u64));
    group.bench_function("20x3_missions", |b| {
        b.iter(|| {
            sweep::run(
                black_box(&seeds),
                Shard::WHOLE,
                &Family::ALL,
                &tuning,
                false,
            )
            .expect("sweep")
        })
    });
    group.finish();
}

criterion_group!(benches, one_mission, sweep_throughput);
criterion_main!(benches);
