//! Host instruction counts (valgrind callgrind `Ir`, through iai-callgrind 0.16.1) of one
//! [`Workload::step`] of every hot path, each with a hard budget that fails the run when
//! exceeded. Deterministic: the same count in every run, also with the other core busy.
//!
//! `cargo bench -p benches --bench instructions` (needs valgrind and
//! `cargo install --locked iai-callgrind-runner --version 0.16.1`).
//!
//! Each workload is built and warmed up (two passes over its input table) in the benchmark's
//! argument expression, which callgrind does not count; the count is the call of `step` on the
//! next sample, plus `black_box`. Budgets: the measured count (x86-64, release profile, rustc
//! 1.95) plus about 20 % headroom, rounded up.

// The macros of iai-callgrind generate undocumented modules and constants.
#![allow(missing_docs)]

use benches::control::{CascadedLoop, LawStep, PidCrateStep, SatPidStep, Saturate};
use benches::observers::{
    CascadedUpdate, FilteredUpdate, HandWrittenCascaded, LadrcUpdate, LowPowerUpdate, StageUpdate,
    StandardUpdate,
};
use benches::plant::{MechanismStep, RigidBodyStep};
use benches::tick::Tick6;
use benches::{SAMPLES, Workload};
use iai_callgrind::{
    Callgrind, EventKind, LibraryBenchmarkConfig, library_benchmark, library_benchmark_group, main,
};
use std::hint::black_box;

const SEED: u64 = 0x5EED_2024;

/// Two passes over the input table, so the counted step is a steady one.
fn warmed<W: Workload>(mut workload: W) -> W {
    for _ in 0..2 * SAMPLES + 5 {
        black_box(workload.step());
    }
    workload
}

/// A hard budget on the instructions of one step.
fn budget(instructions: u64) -> LibraryBenchmarkConfig {
    let mut config = LibraryBenchmarkConfig::default();
    config.tool(Callgrind::default().hard_limits([(EventKind::Ir, instructions)]));
    config
}

/// One benchmark function per workload, one `#[bench]` per instantiation with its budget.
macro_rules! steps {
    ($($fn_name:ident: $($id:ident = $ty:ty => $budget:expr),+ ;)+) => {
        $(
            #[library_benchmark]
            $(#[bench::$id(args = (warmed(<$ty>::new(SEED))), config = budget($budget))])+
            fn $fn_name<W: Workload>(mut workload: W) -> W::Output {
                black_box(workload.step())
            }
        )+
    };
}

steps! {
    stage:
        f32_1 = StageUpdate<f32, 1> => 60, // measured 43 (was 40 before issue 16's range checks)
        f32_3 = StageUpdate<f32, 3> => 130, // measured 102 (was 93 before issue 16's range checks)
        f64_1 = StageUpdate<f64, 1> => 60, // measured 46 (was 43 before issue 16's range checks)
        f64_3 = StageUpdate<f64, 3> => 130; // measured 101 (was 94 before issue 16's range checks)
    cascaded_update:
        f32_1 = CascadedUpdate<f32, 1> => 100, // measured 80 (was 70 before issue 16's range checks)
        f32_3 = CascadedUpdate<f32, 3> => 270, // measured 220 (was 191 before issue 16's range checks)
        f64_1 = CascadedUpdate<f64, 1> => 100, // measured 79 (was 68 before issue 16's range checks)
        f64_3 = CascadedUpdate<f64, 3> => 280; // measured 228 (was 197 before issue 16's range checks)
    hand_written_cascaded:
        f32_1 = HandWrittenCascaded<f32, 1> => 100,
        f32_3 = HandWrittenCascaded<f32, 3> => 200,
        f64_1 = HandWrittenCascaded<f64, 1> => 100,
        f64_3 = HandWrittenCascaded<f64, 3> => 200;
    standard_update:
        f32_1 = StandardUpdate<f32, 1> => 130, // measured 108 (was 94 before issue 16's range checks)
        f32_3 = StandardUpdate<f32, 3> => 320, // measured 266 (was 221 before issue 16's range checks)
        f64_1 = StandardUpdate<f64, 1> => 130, // measured 107 (was 91 before issue 16's range checks)
        f64_3 = StandardUpdate<f64, 3> => 320; // measured 264 (was 227 before issue 16's range checks)
    filtered_update:
        f32_1 = FilteredUpdate<f32, 1> => 120, // measured 95 (was 88 before issue 16's range checks)
        f32_3 = FilteredUpdate<f32, 3> => 320, // measured 263 (was 209 before issue 16's range checks)
        f64_1 = FilteredUpdate<f64, 1> => 120, // measured 97 (was 86 before issue 16's range checks)
        f64_3 = FilteredUpdate<f64, 3> => 330; // measured 268 (was 213 before issue 16's range checks)
    low_power_update:
        f32_1 = LowPowerUpdate<f32, 1> => 130, // measured 102 (was 87 before issue 16's range checks)
        f32_3 = LowPowerUpdate<f32, 3> => 360, // measured 293 (was 259 before issue 16's range checks)
        f64_1 = LowPowerUpdate<f64, 1> => 130, // measured 103 (was 86 before issue 16's range checks)
        f64_3 = LowPowerUpdate<f64, 3> => 370; // measured 308 (was 264 before issue 16's range checks)
    ladrc_update:
        f32_1 = LadrcUpdate<1> => 120, // measured 96 (was 96 before issue 16's range checks)
        f32_3 = LadrcUpdate<3> => 330; // measured 274 (was 274 before issue 16's range checks)
    cascaded_loop:
        f32_1 = CascadedLoop<f32, 1> => 190, // measured 152 (was 96 before issue 16's range checks)
        f32_3 = CascadedLoop<f32, 3> => 650, // measured 534 (was 353 before issue 16's range checks)
        f64_1 = CascadedLoop<f64, 1> => 220, // measured 183 (was 119 before issue 16's range checks)
        f64_3 = CascadedLoop<f64, 3> => 640; // measured 529 (was 347 before issue 16's range checks)
    saturation:
        f32_1 = Saturate<f32, 1> => 40, // measured 33 (was 33 before issue 16's range checks)
        f32_3 = Saturate<f32, 3> => 70, // measured 52 (was 52 before issue 16's range checks)
        f64_1 = Saturate<f64, 1> => 40, // measured 33 (was 33 before issue 16's range checks)
        f64_3 = Saturate<f64, 3> => 70; // measured 51 (was 51 before issue 16's range checks)
    saturated_law:
        f32_1 = LawStep<f32, 1> => 50, // measured 41 (was 41 before issue 16's range checks)
        f32_3 = LawStep<f32, 3> => 130, // measured 102 (was 102 before issue 16's range checks)
        f64_1 = LawStep<f64, 1> => 50, // measured 39 (was 39 before issue 16's range checks)
        f64_3 = LawStep<f64, 3> => 120; // measured 96 (was 96 before issue 16's range checks)
    sat_control_pid:
        f32_1 = SatPidStep<f32, 1> => 200, // measured 154 (was 164 before issue 16's range checks)
        f32_3 = SatPidStep<f32, 3> => 580, // measured 419 (was 482 before issue 16's range checks)
        f64_1 = SatPidStep<f64, 1> => 210, // measured 154 (was 168 before issue 16's range checks)
        f64_3 = SatPidStep<f64, 3> => 600; // measured 419 (was 494 before issue 16's range checks)
    pid_crate:
        f32_1 = PidCrateStep<f32, 1> => 120, // measured 99 (was 99 before issue 16's range checks)
        f32_3 = PidCrateStep<f32, 3> => 280, // measured 232 (was 232 before issue 16's range checks)
        f64_1 = PidCrateStep<f64, 1> => 120, // measured 95 (was 95 before issue 16's range checks)
        f64_3 = PidCrateStep<f64, 3> => 270; // measured 223 (was 223 before issue 16's range checks)
    tick6:
        f32 = Tick6<f32> => 1_310, // measured 1089 (was 731 before issue 16's range checks)
        f64 = Tick6<f64> => 1_320; // measured 1092 (was 710 before issue 16's range checks)
    rigid_body_step:
        f32 = RigidBodyStep<f32> => 4_290, // measured 3568 (was 2555 before issue 16's range checks)
        f64 = RigidBodyStep<f64> => 4_410; // measured 3675 (was 2694 before issue 16's range checks)
    mechanism_step:
        f32 = MechanismStep<f32> => 1_380, // measured 1142 (was 992 before issue 16's range checks)
        f64 = MechanismStep<f64> => 1_340; // measured 1114 (was 1022 before issue 16's range checks)
}

library_benchmark_group!(
    name = observers;
    benchmarks = stage, cascaded_update, hand_written_cascaded, standard_update, filtered_update, low_power_update, ladrc_update, cascaded_loop
);
library_benchmark_group!(
    name = control;
    benchmarks = saturation, saturated_law, sat_control_pid, pid_crate, tick6
);
library_benchmark_group!(name = plant; benchmarks = rigid_body_step, mechanism_step);

main!(library_benchmark_groups = observers, control, plant);
