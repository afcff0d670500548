//! Non-generic instantiations of every workload, for the firmware.
//!
//! Generic code is compiled in the crate that names the concrete type, with **that** crate's
//! optimisation level: a firmware at `opt-level = "s"` that calls `CascadedEhgo::<f32, 3>`
//! directly gets the observer at "s" whatever the profile says for `ehgo` and `nalgebra`
//! (measured: 3–4× more instructions). These functions name the types here, so that the
//! firmware's `[profile.release.package.benches] opt-level = 3` applies to them: the pattern
//! for any firmware (put the concrete control tick in a crate built at opt-level 3).
//!
//! Each function builds its workload on `seed`, warms it up over two passes of its table and
//! returns the counter difference (`now()` after minus before) over `iterations` steps.

use core::hint::black_box;

use crate::control::{CascadedLoop, LawStep, PidCrateStep, SatPidStep, Saturate};
use crate::observers::{
    CascadedHover, CascadedUpdate, FilteredUpdate, HandWrittenCascaded, HandWrittenStandard,
    LadrcUpdate, LowPowerUpdate, StageUpdate, StandardUpdate,
};
use crate::plant::{MechanismStep, RigidBodyStep};
use crate::tick::Tick6;
use crate::{Baseline, SAMPLES, Workload};

/// What every function here is: `(seed, iterations, now) -> counts`.
pub type Counter = fn(u64, u32, fn() -> u64) -> u64;

#[inline(always)]
fn counts<W: Workload>(mut workload: W, iterations: u32, now: fn() -> u64) -> u64 {
    for _ in 0..2 * SAMPLES {
        black_box(workload.step());
    }
    let start = now();
    for _ in 0..iterations {
        black_box(workload.step());
    }
    now().wrapping_sub(start)
}

macro_rules! concrete {
    ($($name:ident = $ty:ty;)+) => {
        $(
            #[doc = concat!("Counts `iterations` steps of `", stringify!($ty), "`.")]
            #[inline(never)]
            pub fn $name(seed: u64, iterations: u32, now: fn() -> u64) -> u64 {
                counts(<$ty>::new(seed), iterations, now)
            }
        )+
    };
}

concrete! {
    baseline_f32_3 = Baseline<f32, 3>;
    stage_f32_1 = StageUpdate<f32, 1>;
    stage_f32_3 = StageUpdate<f32, 3>;
    cascaded_f32_1 = CascadedUpdate<f32, 1>;
    cascaded_f32_3 = CascadedUpdate<f32, 3>;
    cascaded_f64_3 = CascadedUpdate<f64, 3>;
    cascaded_hover_f32_1 = CascadedHover<f32, 1>;
    hand_written_f32_1 = HandWrittenCascaded<f32, 1>;
    hand_written_f32_3 = HandWrittenCascaded<f32, 3>;
    standard_f32_1 = StandardUpdate<f32, 1>;
    standard_f32_3 = StandardUpdate<f32, 3>;
    hand_written_standard_f32_1 = HandWrittenStandard<f32, 1>;
    hand_written_standard_f32_3 = HandWrittenStandard<f32, 3>;
    filtered_f32_1 = FilteredUpdate<f32, 1>;
    filtered_f32_3 = FilteredUpdate<f32, 3>;
    low_power_f32_1 = LowPowerUpdate<f32, 1>;
    low_power_f32_3 = LowPowerUpdate<f32, 3>;
    ladrc_f32_1 = LadrcUpdate<1>;
    ladrc_f32_3 = LadrcUpdate<3>;
    cascaded_loop_f32_1 = CascadedLoop<f32, 1>;
    cascaded_loop_f32_3 = CascadedLoop<f32, 3>;
    saturation_f32_3 = Saturate<f32, 3>;
    saturated_law_f32_3 = LawStep<f32, 3>;
    sat_control_pid_f32_3 = SatPidStep<f32, 3>;
    pid_crate_f32_3 = PidCrateStep<f32, 3>;
    tick6_f32 = Tick6<f32>;
    tick6_f64 = Tick6<f64>;
    rigid_body_step_f32 = RigidBodyStep<f32>;
    mechanism_step_f32 = MechanismStep<f32>;
}
