//! The workloads run, stay finite and stay in the state they are meant to measure.

use benches::control::{CascadedLoop, LawStep, PidCrateStep, SatPidStep, Saturate};
use benches::observers::{
    CascadedUpdate, FilteredUpdate, LadrcUpdate, LowPowerUpdate, StageUpdate, StandardUpdate,
};
use benches::plant::{MechanismStep, RigidBodyStep};
use benches::tick::Tick6;
use benches::{SAMPLES, SplitMix64, Workload, table};
use perch_model::State;

const SEED: u64 = 0x5EED_2024;

fn run<W: Workload>(mut w: W, finite: impl Fn(&W::Output) -> bool) {
    for k in 0..3 * SAMPLES {
        let out = w.step();
        assert!(finite(&out), "non-finite output at step {k}");
    }
}

macro_rules! for_f32_f64 {
    ($name:ident, $t:ident, $body:block) => {
        mod $name {
            use super::*;
            #[test]
            fn f32() {
                type $t = f32;
                $body
            }
            #[test]
            fn f64() {
                type $t = f64;
                $body
            }
        }
    };
}

for_f32_f64!(observers, T, {
    run(StageUpdate::<T, 3>::new(SEED), |o| {
        o.iter().all(|v| v.is_finite())
    });
    run(CascadedUpdate::<T, 3>::new(SEED), |e| {
        e.rate
            .iter()
            .chain(e.disturbance.iter())
            .all(|v| v.is_finite())
    });
    run(StandardUpdate::<T, 1>::new(SEED), |e| {
        e.rate
            .iter()
            .chain(e.disturbance.iter())
            .all(|v| v.is_finite())
    });
    run(FilteredUpdate::<T, 3>::new(SEED), |e| {
        e.rate
            .iter()
            .chain(e.disturbance.iter())
            .all(|v| v.is_finite())
    });
    run(LowPowerUpdate::<T, 3>::new(SEED), |e| {
        e.rate
            .iter()
            .chain(e.disturbance.iter())
            .all(|v| v.is_finite())
    });
});

for_f32_f64!(control, T, {
    run(Saturate::<T, 3>::new(SEED), |o| {
        o.iter().all(|v| v.abs() <= 1.5)
    });
    run(LawStep::<T, 3>::new(SEED), |c| {
        c.u.iter().all(|v| v.abs() <= 30.0)
    });
    run(SatPidStep::<T, 3>::new(SEED), |o| {
        o.iter().all(|v| v.abs() <= 20.0)
    });
    run(PidCrateStep::<T, 3>::new(SEED), |o| {
        o.iter().all(|v| v.abs() <= 20.0)
    });
    run(CascadedLoop::<T, 3>::new(SEED), |o| {
        o.iter().all(|v| v.abs() <= 30.0)
    });
    run(Tick6::<T>::new(SEED), |(f, t)| {
        f.iter().chain(t.iter()).all(|v| v.is_finite())
    });
});

for_f32_f64!(plant, T, {
    run(RigidBodyStep::<T>::new(SEED), |p| (p.z - 1.5).abs() < 0.01);
    let mut m = MechanismStep::<T>::new(SEED);
    for _ in 0..3 * SAMPLES {
        let w = m.step();
        assert!(w.is_finite());
        assert_eq!(m.state(), State::Gripped);
    }
});

#[test]
fn ladrc_is_bounded() {
    run(LadrcUpdate::<3>::new(SEED), |o| {
        o.iter().all(|v| v.abs() <= 20.0)
    });
}

#[test]
fn tables_are_reproducible() {
    let a = table::<f64, 3>(1, 0.0, 0.1, 0.01);
    let b = table::<f64, 3>(1, 0.0, 0.1, 0.01);
    assert_eq!(a, b);
    let mut rng = SplitMix64::new(0);
    // The first SplitMix64 output of seed 0 (the reference implementation's).
    assert_eq!(rng.next_u64(), 0xE220_A839_7B1D_CDAF);
}
