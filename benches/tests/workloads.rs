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

/// The hand-written comparison rows compute what the crate's observers compute (the same
/// algebra in another form: the ξ-form for the cascaded EHGO, the absolute `x̂1` for the
/// standard one), so the ratios compare like with like. `f64`, over several passes of the
/// tables.
#[test]
fn the_hand_written_observers_agree_with_the_crates() {
    use benches::observers::{HandWrittenCascaded, HandWrittenStandard};
    let close = |a: &ehgo::Estimate<f64, 3>, b: &ehgo::Estimate<f64, 3>, tol: f64| {
        (a.rate - b.rate).amax() <= tol * (1.0 + b.rate.amax())
            && (a.disturbance - b.disturbance).amax() <= tol * (1.0 + b.disturbance.amax())
    };
    let mut crate_cascaded = CascadedUpdate::<f64, 3>::new(SEED);
    let mut hand_cascaded = HandWrittenCascaded::<f64, 3>::new(SEED);
    let mut crate_standard = StandardUpdate::<f64, 3>::new(SEED);
    let mut hand_standard = HandWrittenStandard::<f64, 3>::new(SEED);
    for k in 0..4 * SAMPLES {
        let (a, b) = (crate_cascaded.step(), hand_cascaded.step());
        assert!(close(&a, &b, 1e-9), "cascaded, step {k}: {a:?} vs {b:?}");
        let (a, b) = (crate_standard.step(), hand_standard.step());
        assert!(close(&a, &b, 1e-9), "standard, step {k}: {a:?} vs {b:?}");
    }
}
