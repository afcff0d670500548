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
//! 1.95) plus about 20 % headroom, rounded up to 10, with the measured count in each comment
//! (earlier counts: the root `CHANGELOG.md`).

// The macros of iai-callgrind generate undocumented modules and constants.
#![allow(missing_docs)]

use benches::control::{CascadedLoop, LawStep, PidCrateStep, SatPidStep, Saturate};
use benches::observers::{
    CascadedUpdate, FilteredUpdate, HandWrittenCascaded, HandWrittenStandard, LadrcUpdate,
    LowPowerUpdate, StageUpdate, StandardUpdate,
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
        f32_1 = StageUpdate<f32, 1> => 60, // measured 47
        f32_3 = StageUpdate<f32, 3> => 120, // measured 93
        f64_1 = StageUpdate<f64, 1> => 60, // measured 49
        f64_3 = StageUpdate<f64, 3> => 110; // measured 91
    cascaded_update:
        f32_1 = CascadedUpdate<f32, 1> => 120, // measured 93
        f32_3 = CascadedUpdate<f32, 3> => 250, // measured 203
        f64_1 = CascadedUpdate<f64, 1> => 110, // measured 89
        f64_3 = CascadedUpdate<f64, 3> => 250; // measured 202
    hand_written_cascaded:
        f32_1 = HandWrittenCascaded<f32, 1> => 50, // measured 37
        f32_3 = HandWrittenCascaded<f32, 3> => 90, // measured 69
        f64_1 = HandWrittenCascaded<f64, 1> => 50, // measured 35
        f64_3 = HandWrittenCascaded<f64, 3> => 80; // measured 64
    standard_update:
        f32_1 = StandardUpdate<f32, 1> => 140, // measured 110
        f32_3 = StandardUpdate<f32, 3> => 270, // measured 222
        f64_1 = StandardUpdate<f64, 1> => 130, // measured 104
        f64_3 = StandardUpdate<f64, 3> => 270; // measured 225
    hand_written_standard:
        f32_1 = HandWrittenStandard<f32, 1> => 60, // measured 43
        f32_3 = HandWrittenStandard<f32, 3> => 120, // measured 93
        f64_1 = HandWrittenStandard<f64, 1> => 60, // measured 42
        f64_3 = HandWrittenStandard<f64, 3> => 110; // measured 86
    filtered_update:
        f32_1 = FilteredUpdate<f32, 1> => 150, // measured 118
        f32_3 = FilteredUpdate<f32, 3> => 300, // measured 248
        f64_1 = FilteredUpdate<f64, 1> => 140, // measured 110
        f64_3 = FilteredUpdate<f64, 3> => 300; // measured 246
    low_power_update:
        f32_1 = LowPowerUpdate<f32, 1> => 130, // measured 107
        f32_3 = LowPowerUpdate<f32, 3> => 300, // measured 246
        f64_1 = LowPowerUpdate<f64, 1> => 140, // measured 109
        f64_3 = LowPowerUpdate<f64, 3> => 320; // measured 259
    ladrc_update:
        f32_1 = LadrcUpdate<1> => 120, // measured 96
        f32_3 = LadrcUpdate<3> => 330; // measured 274
    cascaded_loop:
        f32_1 = CascadedLoop<f32, 1> => 190, // measured 152
        f32_3 = CascadedLoop<f32, 3> => 540, // measured 445
        f64_1 = CascadedLoop<f64, 1> => 220, // measured 177
        f64_3 = CascadedLoop<f64, 3> => 520; // measured 426
    saturation:
        f32_1 = Saturate<f32, 1> => 40, // measured 33
        f32_3 = Saturate<f32, 3> => 70, // measured 52
        f64_1 = Saturate<f64, 1> => 40, // measured 33
        f64_3 = Saturate<f64, 3> => 70; // measured 51
    saturated_law:
        f32_1 = LawStep<f32, 1> => 50, // measured 41
        f32_3 = LawStep<f32, 3> => 120, // measured 93
        f64_1 = LawStep<f64, 1> => 50, // measured 39
        f64_3 = LawStep<f64, 3> => 120; // measured 93
    sat_control_pid:
        f32_1 = SatPidStep<f32, 1> => 160, // measured 131
        f32_3 = SatPidStep<f32, 3> => 370, // measured 306
        f64_1 = SatPidStep<f64, 1> => 170, // measured 134
        f64_3 = SatPidStep<f64, 3> => 380; // measured 310
    pid_crate:
        f32_1 = PidCrateStep<f32, 1> => 120, // measured 99
        f32_3 = PidCrateStep<f32, 3> => 280, // measured 232
        f64_1 = PidCrateStep<f64, 1> => 120, // measured 95
        f64_3 = PidCrateStep<f64, 3> => 270; // measured 223
    tick6:
        f32 = Tick6<f32> => 1090, // measured 907
        f64 = Tick6<f64> => 1050; // measured 875
    rigid_body_step:
        f32 = RigidBodyStep<f32> => 3940, // measured 3276 (3677 before the truth model's pass)
        f64 = RigidBodyStep<f64> => 4150; // measured 3452 (3820 before the truth model's pass)
    mechanism_step:
        f32 = MechanismStep<f32> => 900, // measured 746 (1065 before the truth model's pass)
        f64 = MechanismStep<f64> => 860; // measured 712 (1044 before the truth model's pass)
}

library_benchmark_group!(
    name = observers;
    benchmarks = stage, cascaded_update, hand_written_cascaded, standard_update, hand_written_standard, filtered_update, low_power_update, ladrc_update, cascaded_loop
);
library_benchmark_group!(
    name = control;
    benchmarks = saturation, saturated_law, sat_control_pid, pid_crate, tick6
);
library_benchmark_group!(name = plant; benchmarks = rigid_body_step, mechanism_step);

main!(library_benchmark_groups = observers, control, plant);
