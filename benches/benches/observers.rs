//! Host time of the observer updates, with `ladrc-no-std` on the same tables (criterion).
//!
//! `cargo bench -p benches --bench observers -- --warm-up-time 1 --measurement-time 2`

mod common;

use benches::control::CascadedLoop;
use benches::observers::{
    CascadedHover, CascadedUpdate, FilteredUpdate, HandWrittenCascaded, LadrcUpdate,
    LowPowerUpdate, StageUpdate, StandardUpdate,
};
use common::{SEED, bench};
use criterion::{Criterion, criterion_group, criterion_main};

/// One first-order high-gain stage: observe + propagate.
fn stage(c: &mut Criterion) {
    let mut g = c.benchmark_group("stage");
    bench(&mut g, "f32", 1, StageUpdate::<f32, 1>::new(SEED));
    bench(&mut g, "f32", 3, StageUpdate::<f32, 3>::new(SEED));
    bench(&mut g, "f64", 1, StageUpdate::<f64, 1>::new(SEED));
    bench(&mut g, "f64", 3, StageUpdate::<f64, 3>::new(SEED));
    g.finish();
}

/// One observer update (observe + propagate): cascaded, standard, filtered and low-power EHGO;
/// `ladrc-no-std`'s `update` (its ESO, plus its PD law and clamp: it has no observer-only
/// update), f32 only.
fn observer_update(c: &mut Criterion) {
    let mut g = c.benchmark_group("observer_update");
    bench(
        &mut g,
        "cascaded_f32",
        1,
        CascadedUpdate::<f32, 1>::new(SEED),
    );
    bench(
        &mut g,
        "cascaded_f32",
        3,
        CascadedUpdate::<f32, 3>::new(SEED),
    );
    bench(
        &mut g,
        "cascaded_f64",
        1,
        CascadedUpdate::<f64, 1>::new(SEED),
    );
    bench(
        &mut g,
        "cascaded_f64",
        3,
        CascadedUpdate::<f64, 3>::new(SEED),
    );
    bench(
        &mut g,
        "cascaded_hover_f32",
        1,
        CascadedHover::<f32, 1>::new(SEED),
    );
    bench(
        &mut g,
        "cascaded_hover_f64",
        1,
        CascadedHover::<f64, 1>::new(SEED),
    );
    bench(
        &mut g,
        "hand_written_f32",
        1,
        HandWrittenCascaded::<f32, 1>::new(SEED),
    );
    bench(
        &mut g,
        "hand_written_f32",
        3,
        HandWrittenCascaded::<f32, 3>::new(SEED),
    );
    bench(
        &mut g,
        "standard_f32",
        1,
        StandardUpdate::<f32, 1>::new(SEED),
    );
    bench(
        &mut g,
        "standard_f32",
        3,
        StandardUpdate::<f32, 3>::new(SEED),
    );
    bench(
        &mut g,
        "standard_f64",
        1,
        StandardUpdate::<f64, 1>::new(SEED),
    );
    bench(
        &mut g,
        "standard_f64",
        3,
        StandardUpdate::<f64, 3>::new(SEED),
    );
    bench(
        &mut g,
        "filtered_f32",
        1,
        FilteredUpdate::<f32, 1>::new(SEED),
    );
    bench(
        &mut g,
        "filtered_f32",
        3,
        FilteredUpdate::<f32, 3>::new(SEED),
    );
    bench(
        &mut g,
        "filtered_f64",
        3,
        FilteredUpdate::<f64, 3>::new(SEED),
    );
    bench(
        &mut g,
        "low_power_f32",
        1,
        LowPowerUpdate::<f32, 1>::new(SEED),
    );
    bench(
        &mut g,
        "low_power_f32",
        3,
        LowPowerUpdate::<f32, 3>::new(SEED),
    );
    bench(
        &mut g,
        "low_power_f64",
        3,
        LowPowerUpdate::<f64, 3>::new(SEED),
    );
    bench(&mut g, "ladrc_f32", 1, LadrcUpdate::<1>::new(SEED));
    bench(&mut g, "ladrc_f32", 3, LadrcUpdate::<3>::new(SEED));
    g.finish();
}

/// Observer plus law, like for like with `ladrc-no-std`'s `update`: the cascaded-EHGO
/// output-feedback loop of `sat-control`.
fn observer_loop(c: &mut Criterion) {
    let mut g = c.benchmark_group("observer_loop");
    bench(&mut g, "cascaded_f32", 1, CascadedLoop::<f32, 1>::new(SEED));
    bench(&mut g, "cascaded_f32", 3, CascadedLoop::<f32, 3>::new(SEED));
    bench(&mut g, "cascaded_f64", 1, CascadedLoop::<f64, 1>::new(SEED));
    bench(&mut g, "cascaded_f64", 3, CascadedLoop::<f64, 3>::new(SEED));
    bench(&mut g, "ladrc_f32", 1, LadrcUpdate::<1>::new(SEED));
    bench(&mut g, "ladrc_f32", 3, LadrcUpdate::<3>::new(SEED));
    g.finish();
}

criterion_group!(observers, stage, observer_update, observer_loop);
criterion_main!(observers);
