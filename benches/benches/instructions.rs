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
//!
//! **Two profiles, two budgets per row** (`=> [release, downstream]`): the workspace's
//! `release` (`cargo bench -p benches --bench instructions`: one codegen unit, thin LTO) and
//! `downstream`, what a dependent crate's default release build gets (no LTO, 16 codegen
//! units: `cargo bench -p benches --bench instructions --profile downstream`; root
//! `Cargo.toml`). The binary picks the column from the profile directory it was built into
//! (`target/<profile>/deps/`): `downstream` takes the second, every other profile the first.
//! Each comment gives both measured counts.

// The macros of iai-callgrind generate undocumented modules and constants.
#![allow(missing_docs)]

use benches::control::{
    CascadedLoop, CheckedHandWrittenLoop, LawStep, PidCrateStep, SatPidStep, Saturate,
};
use benches::observers::{
    CascadedUpdate, CheckedHandWrittenCascaded, FilteredUpdate, HandWrittenCascaded,
    HandWrittenStandard, LadrcUpdate, LowPowerUpdate, StageUpdate, StandardUpdate,
};
use benches::plant::{MechanismStep, RigidBodyStep};
use benches::tick::Tick6;
use benches::{SAMPLES, Workload};
use iai_callgrind::{
    Callgrind, EventKind, LibraryBenchmarkConfig, library_benchmark, library_benchmark_group, main,
};
use std::hint::black_box;
use std::path::Path;

const SEED: u64 = 0x5EED_2024;

/// Two passes over the input table, so the counted step is a steady one.
fn warmed<W: Workload>(mut workload: W) -> W {
    for _ in 0..2 * SAMPLES + 5 {
        black_box(workload.step());
    }
    workload
}

/// `true` when this binary was built in the `downstream` profile: cargo puts a bench binary in
/// `<target dir>/<profile>/deps/` (`target/release/deps/` for the `bench` and `release`
/// profiles), with `--target` or not, so the profile is the name of the directory above
/// `deps`. Read once, in the driver, which hands the limits to the runner.
fn downstream_profile() -> bool {
    static DOWNSTREAM: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *DOWNSTREAM.get_or_init(|| {
        let exe = std::env::current_exe().unwrap_or_default();
        let profile = exe
            .parent()
            .and_then(Path::parent)
            .and_then(Path::file_name);
        profile.is_some_and(|name| name == "downstream")
    })
}

/// A hard budget on the instructions of one step: `release` in the workspace's release (and
/// bench) profile, `downstream` in the `downstream` profile.
fn budget(release: u64, downstream: u64) -> LibraryBenchmarkConfig {
    let instructions = if downstream_profile() {
        downstream
    } else {
        release
    };
    let mut config = LibraryBenchmarkConfig::default();
    config.tool(Callgrind::default().hard_limits([(EventKind::Ir, instructions)]));
    config
}

/// One benchmark function per workload, one `#[bench]` per instantiation with its budget.
macro_rules! steps {
    ($($fn_name:ident: $($id:ident = $ty:ty => [$release:expr, $downstream:expr]),+ ;)+) => {
        $(
            #[library_benchmark]
            $(#[bench::$id(
                args = (warmed(<$ty>::new(SEED))),
                config = budget($release, $downstream)
            )])+
            fn $fn_name<W: Workload>(mut workload: W) -> W::Output {
                black_box(workload.step())
            }
        )+
    };
}

steps! {
    stage:
        f32_1 = StageUpdate<f32, 1> => [60, 60], // measured 47; downstream 49
        f32_3 = StageUpdate<f32, 3> => [120, 120], // measured 95; downstream 95
        f64_1 = StageUpdate<f64, 1> => [60, 60], // measured 49; downstream 49
        f64_3 = StageUpdate<f64, 3> => [110, 120]; // measured 93; downstream 94
    cascaded_update:
        f32_1 = CascadedUpdate<f32, 1> => [120, 120], // measured 94; downstream 94
        f32_3 = CascadedUpdate<f32, 3> => [250, 250], // measured 194; downstream 192
        f64_1 = CascadedUpdate<f64, 1> => [110, 110], // measured 91; downstream 93
        f64_3 = CascadedUpdate<f64, 3> => [250, 250]; // measured 197; downstream 203
    hand_written_cascaded:
        f32_1 = HandWrittenCascaded<f32, 1> => [50, 50], // measured 37; downstream 37
        f32_3 = HandWrittenCascaded<f32, 3> => [90, 90], // measured 69; downstream 70
        f64_1 = HandWrittenCascaded<f64, 1> => [50, 50], // measured 35; downstream 37
        f64_3 = HandWrittenCascaded<f64, 3> => [80, 80]; // measured 64; downstream 66
    checked_hand_written_cascaded:
        f32_1 = CheckedHandWrittenCascaded<f32, 1> => [90, 90], // measured 70; downstream 70
        f32_3 = CheckedHandWrittenCascaded<f32, 3> => [170, 170], // measured 137; downstream 136
        f64_1 = CheckedHandWrittenCascaded<f64, 1> => [90, 90], // measured 67; downstream 69
        f64_3 = CheckedHandWrittenCascaded<f64, 3> => [170, 170]; // measured 139; downstream 138
    standard_update:
        f32_1 = StandardUpdate<f32, 1> => [140, 150], // measured 111; downstream 119
        f32_3 = StandardUpdate<f32, 3> => [270, 290], // measured 223; downstream 231
        f64_1 = StandardUpdate<f64, 1> => [130, 150], // measured 106; downstream 120
        f64_3 = StandardUpdate<f64, 3> => [270, 300]; // measured 232; downstream 240
    hand_written_standard:
        f32_1 = HandWrittenStandard<f32, 1> => [60, 60], // measured 43; downstream 43
        f32_3 = HandWrittenStandard<f32, 3> => [120, 120], // measured 93; downstream 93
        f64_1 = HandWrittenStandard<f64, 1> => [60, 60], // measured 42; downstream 43
        f64_3 = HandWrittenStandard<f64, 3> => [110, 110]; // measured 86; downstream 87
    filtered_update:
        f32_1 = FilteredUpdate<f32, 1> => [150, 150], // measured 118; downstream 118
        f32_3 = FilteredUpdate<f32, 3> => [300, 300], // measured 256; downstream 257
        f64_1 = FilteredUpdate<f64, 1> => [140, 140], // measured 115; downstream 117
        f64_3 = FilteredUpdate<f64, 3> => [300, 300]; // measured 254; downstream 256
    low_power_update:
        f32_1 = LowPowerUpdate<f32, 1> => [130, 130], // measured 104; downstream 104
        f32_3 = LowPowerUpdate<f32, 3> => [300, 300], // measured 243; downstream 237
        f64_1 = LowPowerUpdate<f64, 1> => [140, 140], // measured 108; downstream 110
        f64_3 = LowPowerUpdate<f64, 3> => [320, 320]; // measured 263; downstream 261
    ladrc_update:
        f32_1 = LadrcUpdate<1> => [120, 130], // measured 96; downstream 105
        f32_3 = LadrcUpdate<3> => [330, 370]; // measured 274; downstream 306
    cascaded_loop:
        f32_1 = CascadedLoop<f32, 1> => [190, 270], // measured 172; downstream 179
        f32_3 = CascadedLoop<f32, 3> => [540, 570], // measured 377; downstream 378
        f64_1 = CascadedLoop<f64, 1> => [220, 270], // measured 167; downstream 179
        f64_3 = CascadedLoop<f64, 3> => [520, 560]; // measured 383; downstream 379
    checked_hand_written_loop:
        f32_1 = CheckedHandWrittenLoop<f32, 1> => [150, 150], // measured 123; downstream 124
        f32_3 = CheckedHandWrittenLoop<f32, 3> => [340, 350], // measured 281; downstream 284
        f64_1 = CheckedHandWrittenLoop<f64, 1> => [150, 150], // measured 118; downstream 119
        f64_3 = CheckedHandWrittenLoop<f64, 3> => [350, 350]; // measured 287; downstream 289
    saturation:
        f32_1 = Saturate<f32, 1> => [40, 40], // measured 33; downstream 33
        f32_3 = Saturate<f32, 3> => [70, 60], // measured 52; downstream 49
        f64_1 = Saturate<f64, 1> => [40, 40], // measured 33; downstream 33
        f64_3 = Saturate<f64, 3> => [70, 60]; // measured 51; downstream 49
    saturated_law:
        f32_1 = LawStep<f32, 1> => [50, 50], // measured 41; downstream 41
        f32_3 = LawStep<f32, 3> => [120, 120], // measured 93; downstream 94
        f64_1 = LawStep<f64, 1> => [50, 50], // measured 39; downstream 41
        f64_3 = LawStep<f64, 3> => [120, 120]; // measured 93; downstream 92
    sat_control_pid:
        f32_1 = SatPidStep<f32, 1> => [160, 170], // measured 130; downstream 137
        f32_3 = SatPidStep<f32, 3> => [370, 420], // measured 306; downstream 342
        f64_1 = SatPidStep<f64, 1> => [170, 180], // measured 133; downstream 148
        f64_3 = SatPidStep<f64, 3> => [380, 420]; // measured 310; downstream 344
    pid_crate:
        f32_1 = PidCrateStep<f32, 1> => [120, 120], // measured 99; downstream 99
        f32_3 = PidCrateStep<f32, 3> => [280, 280], // measured 232; downstream 233
        f64_1 = PidCrateStep<f64, 1> => [120, 120], // measured 95; downstream 95
        f64_3 = PidCrateStep<f64, 3> => [270, 270]; // measured 223; downstream 225
    tick6:
        f32 = Tick6<f32> => [1090, 1150], // measured 779; downstream 765
        f64 = Tick6<f64> => [1050, 1130]; // measured 784; downstream 769
    rigid_body_step:
        f32 = RigidBodyStep<f32> => [3940, 4850], // measured 3285; downstream 4137
        f64 = RigidBodyStep<f64> => [4150, 4680]; // measured 3451; downstream 4027
    mechanism_step:
        f32 = MechanismStep<f32> => [900, 950], // measured 865; downstream 850
        f64 = MechanismStep<f64> => [860, 1010]; // measured 811; downstream 801
}

library_benchmark_group!(
    name = observers;
    benchmarks = stage, cascaded_update, hand_written_cascaded, checked_hand_written_cascaded, standard_update, hand_written_standard, filtered_update, low_power_update, ladrc_update, cascaded_loop, checked_hand_written_loop
);
library_benchmark_group!(
    name = control;
    benchmarks = saturation, saturated_law, sat_control_pid, pid_crate, tick6
);
library_benchmark_group!(name = plant; benchmarks = rigid_body_step, mechanism_step);

main!(library_benchmark_groups = observers, control, plant);
