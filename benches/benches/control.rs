//! Host time of the control paths and of the full 6-channel tick, with the `pid` crate on the
//! same gains (criterion).
//!
//! `cargo bench -p benches --bench control -- --warm-up-time 1 --measurement-time 2`

mod common;

use benches::control::{LawStep, PidCrateStep, SatPidStep, Saturate};
use benches::tick::Tick6;
use common::{SEED, bench};
use criterion::{Criterion, criterion_group, criterion_main};

/// The paper's smooth saturation on `N` arguments.
fn saturation(c: &mut Criterion) {
    let mut g = c.benchmark_group("saturation");
    bench(&mut g, "f32", 1, Saturate::<f32, 1>::new(SEED));
    bench(&mut g, "f32", 3, Saturate::<f32, 3>::new(SEED));
    bench(&mut g, "f64", 1, Saturate::<f64, 1>::new(SEED));
    bench(&mut g, "f64", 3, Saturate::<f64, 3>::new(SEED));
    g.finish();
}

/// The saturated law on a given estimate.
fn saturated_law(c: &mut Criterion) {
    let mut g = c.benchmark_group("saturated_law");
    bench(&mut g, "f32", 1, LawStep::<f32, 1>::new(SEED));
    bench(&mut g, "f32", 3, LawStep::<f32, 3>::new(SEED));
    bench(&mut g, "f64", 1, LawStep::<f64, 1>::new(SEED));
    bench(&mut g, "f64", 3, LawStep::<f64, 3>::new(SEED));
    g.finish();
}

/// `sat-control`'s PID and the `pid` crate, same gains and limits.
fn pid(c: &mut Criterion) {
    let mut g = c.benchmark_group("pid");
    bench(
        &mut g,
        "sat_control_f32",
        1,
        SatPidStep::<f32, 1>::new(SEED),
    );
    bench(
        &mut g,
        "sat_control_f32",
        3,
        SatPidStep::<f32, 3>::new(SEED),
    );
    bench(
        &mut g,
        "sat_control_f64",
        1,
        SatPidStep::<f64, 1>::new(SEED),
    );
    bench(
        &mut g,
        "sat_control_f64",
        3,
        SatPidStep::<f64, 3>::new(SEED),
    );
    bench(
        &mut g,
        "pid_crate_f32",
        1,
        PidCrateStep::<f32, 1>::new(SEED),
    );
    bench(
        &mut g,
        "pid_crate_f32",
        3,
        PidCrateStep::<f32, 3>::new(SEED),
    );
    bench(
        &mut g,
        "pid_crate_f64",
        1,
        PidCrateStep::<f64, 1>::new(SEED),
    );
    bench(
        &mut g,
        "pid_crate_f64",
        3,
        PidCrateStep::<f64, 3>::new(SEED),
    );
    g.finish();
}

/// Position + attitude cascaded-EHGO loops, one tick.
fn tick6(c: &mut Criterion) {
    let mut g = c.benchmark_group("tick6");
    bench(&mut g, "f32", 6, Tick6::<f32>::new(SEED));
    bench(&mut g, "f64", 6, Tick6::<f64>::new(SEED));
    g.finish();
}

criterion_group!(control, saturation, saturated_law, pid, tick6);
criterion_main!(control);
