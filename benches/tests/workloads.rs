//! The workloads run, stay finite and stay in the state they are meant to measure.

use benches::control::{CascadedLoop, LawStep, PidCrateStep, SatPidStep, Saturate};
use benches::observers::{
    CascadedUpdate, FilteredUpdate, LadrcUpdate, LowPowerUpdate, StageUpdate, StandardUpdate,
};
use benches::plant::{MechanismStep, RigidBodyStep};
use benches::tick::Tick6;
use benches::{SAMPLES, SplitMix64, Workload, table};
use ehgo::Estimate;
use nalgebra::RealField;
use perch_model::State;

const SEED: u64 = 0x5EED_2024;

fn run<W: Workload>(mut w: W, finite: impl Fn(&W::Output) -> bool) {
    for k in 0..3 * SAMPLES {
        let out = w.step();
        assert!(finite(&out), "non-finite output at step {k}");
    }
}

/// Whether every component of an observer's estimate is finite.
fn estimate_finite<T: RealField + Copy, const N: usize>(e: &Estimate<T, N>) -> bool {
    e.rate
        .iter()
        .chain(e.disturbance.iter())
        .all(|v| v.is_finite())
}

/// The tests `f32_1`, `f32_3`, `f64_1` and `f64_3` of a check generic over the scalar and the
/// channel count, `$check::<T, N>()`.
macro_rules! for_scalars_and_channels {
    ($check:ident) => {
        #[test]
        fn f32_1() {
            $check::<f32, 1>();
        }
        #[test]
        fn f32_3() {
            $check::<f32, 3>();
        }
        #[test]
        fn f64_1() {
            $check::<f64, 1>();
        }
        #[test]
        fn f64_3() {
            $check::<f64, 3>();
        }
    };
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
    run(CascadedUpdate::<T, 3>::new(SEED), estimate_finite);
    run(StandardUpdate::<T, 1>::new(SEED), estimate_finite);
    run(FilteredUpdate::<T, 3>::new(SEED), estimate_finite);
    run(LowPowerUpdate::<T, 3>::new(SEED), estimate_finite);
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

/// The checked hand-written reference keeps the crate's promises, so that the ratio
/// crate / checked compares like with like: on the workload's tables it computes what
/// `ehgo::CascadedEhgo` computes, bit for bit (the same stored form, the same operations in
/// the same order), and it refuses exactly what the crate refuses (NaN, ±∞, beyond the
/// range, in the measurement or the input, in one channel or all) with its state unchanged;
/// it starts at rest on its first measurement as the crate does, replaces a sample observed
/// twice and coasts over a missed one.
mod checked_reference {
    use benches::observers::{CheckedCascaded, Refused, cascaded_params, inputs, measurements};
    use ehgo::{CascadedEhgo, Error, Observer};
    use nalgebra::{RealField, SVector};

    fn agrees<T: RealField + Copy + core::fmt::Debug, const N: usize>() {
        let mut crate_observer = CascadedEhgo::<T, N>::new(&cascaded_params()).unwrap();
        let mut reference = CheckedCascaded::<T, N>::new();
        let range = crate_observer.input_range();
        let (y, u) = (
            measurements::<T, N>(super::SEED),
            inputs::<T, N>(super::SEED),
        );
        let nan = SVector::<T, N>::repeat(nalgebra::convert(f64::NAN));
        let mut one_nan = y[0];
        one_nan[N - 1] = nalgebra::convert(f64::NAN);
        let mut one_inf = y[0];
        one_inf[0] = nalgebra::convert(f64::INFINITY);
        let beyond = |limit: T| {
            let mut v = SVector::<T, N>::repeat(T::one());
            v[N / 2] = limit * nalgebra::convert::<f64, T>(1.5);
            v
        };
        // Neither is started: the first measurement starts both at rest (no reset).
        for k in 0..6 * benches::SAMPLES {
            let (yk, uk) = (y[k % benches::SAMPLES], u[k % benches::SAMPLES]);
            // Hostile measurements at some steps, before the good one.
            let bad_y = match k % 11 {
                3 => Some(nan),
                5 => Some(one_nan),
                7 => Some(one_inf),
                9 => Some(beyond(range.measurement)),
                _ => None,
            };
            if let Some(bad) = bad_y {
                let (before_c, before_r) = (crate_observer, reference);
                let c = crate_observer.observe(&bad);
                let r = reference.observe(&bad);
                assert!(
                    matches!(
                        c,
                        Err(Error::NonFiniteMeasurement | Error::MeasurementOutOfRange)
                    ),
                    "crate, step {k}: {c:?}"
                );
                assert_eq!(r, Err(Refused::Measurement), "reference, step {k}");
                assert_eq!(crate_observer, before_c, "crate state changed, step {k}");
                assert_eq!(reference, before_r, "reference state changed, step {k}");
            }
            // Every 13th step misses its sample (both coast); every 7th observes twice.
            if k % 13 != 12 {
                if k % 7 == 4 {
                    let other = yk * nalgebra::convert::<f64, T>(1.01);
                    assert_eq!(
                        crate_observer.observe(&other).ok(),
                        reference.observe(&other).ok()
                    );
                }
                let (c, r) = (crate_observer.observe(&yk), reference.observe(&yk));
                assert_eq!(c.ok(), r.ok(), "estimate, step {k}");
                assert!(r.is_ok(), "step {k}");
            }
            let bad_u = match k % 17 {
                2 => Some(nan),
                6 => Some(one_nan),
                10 => Some(one_inf),
                14 => Some(beyond(range.input)),
                _ => None,
            };
            if let Some(bad) = bad_u {
                let (before_c, before_r) = (crate_observer, reference);
                let c = crate_observer.propagate(&bad);
                let r = reference.propagate(&bad);
                assert!(
                    matches!(c, Err(Error::NonFiniteInput | Error::InputOutOfRange)),
                    "crate, step {k}: {c:?}"
                );
                assert_eq!(r, Err(Refused::Input), "reference, step {k}");
                assert_eq!(crate_observer, before_c, "crate state changed, step {k}");
                assert_eq!(reference, before_r, "reference state changed, step {k}");
            }
            assert_eq!(crate_observer.propagate(&uk), Ok(()), "step {k}");
            assert_eq!(reference.propagate(&uk), Ok(()), "step {k}");
            assert_eq!(crate_observer.estimate(), reference.estimate(), "step {k}");
        }
        // A refused reset changes nothing either; an accepted one agrees.
        let (before_c, before_r) = (crate_observer, reference);
        assert!(crate_observer.reset_at_rest(&nan).is_err());
        assert_eq!(reference.reset_at_rest(&nan), Err(Refused::Measurement));
        assert_eq!((crate_observer, reference), (before_c, before_r));
        crate_observer.reset_at_rest(&y[3]).unwrap();
        reference.reset_at_rest(&y[3]).unwrap();
        assert_eq!(
            crate_observer.observe(&y[4]).ok(),
            reference.observe(&y[4]).ok()
        );
    }

    for_scalars_and_channels!(agrees);

    /// The flush keeps a constant measurement's residuals out of the subnormal range, as the
    /// crate's does (`ehgo/src/range.rs::constant_measurement`).
    #[test]
    fn constant_measurement_stays_normal() {
        let mut reference = CheckedCascaded::<f32, 3>::new();
        reference.reset_at_rest(&SVector::repeat(0.4)).unwrap();
        let y = SVector::<f32, 3>::repeat(0.5);
        for _ in 0..40_000 {
            let e = reference.observe(&y).unwrap();
            reference.propagate(&SVector::zeros()).unwrap();
            for v in e.rate.iter().chain(e.disturbance.iter()) {
                assert!(*v == 0.0 || v.is_normal(), "{v:e}");
            }
        }
    }
}

/// The checked hand-written loop returns what `sat-control`'s `OutputFeedbackLoop` around
/// the cascaded EHGO returns, command and status, bit for bit, on the workload's tables and
/// with refused measurements and references among them (both hold the previous command).
mod checked_loop {
    use benches::control::{CheckedLoop, LAW_GAINS};
    use benches::observers::{INPUT_BOUND, MASS, cascaded_params, measurements};
    use ehgo::CascadedEhgo;
    use nalgebra::{RealField, SVector};
    use sat_control::{LawParams, OutputFeedbackLoop, Reference, SaturatedLaw, SmoothSat};

    fn agrees<T: RealField + Copy + core::fmt::Debug, const N: usize>() {
        let (kp, kd) = LAW_GAINS;
        let law = SaturatedLaw::new(
            &LawParams::uniform(kp, kd, INPUT_BOUND, MASS),
            SmoothSat::closed_loop_test(),
        )
        .unwrap();
        let observer = CascadedEhgo::<T, N>::new(&cascaded_params()).unwrap();
        let mut crate_loop = OutputFeedbackLoop::new(observer, law);
        let mut reference_loop = CheckedLoop::<T, N>::new();
        let y = measurements::<T, N>(super::SEED);
        let hold = Reference::hold(SVector::repeat(nalgebra::convert(0.5)));
        let nan = SVector::<T, N>::repeat(nalgebra::convert(f64::NAN));
        let mut bad_reference = hold;
        bad_reference.velocity[0] = nalgebra::convert(f64::INFINITY);
        let mut saturated = 0;
        for k in 0..6 * benches::SAMPLES {
            // Steps of 0.4 m in the reference now and then, so that the law saturates.
            let mut r = hold;
            if (k / 40) % 2 == 1 {
                r.position = SVector::repeat(nalgebra::convert(0.1));
            }
            let (yk, rk) = match k % 23 {
                5 => (nan, r),
                11 => (y[k % benches::SAMPLES], bad_reference),
                _ => (y[k % benches::SAMPLES], r),
            };
            let a = crate_loop.tick(&yk, &rk);
            let b = reference_loop.tick(&yk, &rk);
            assert_eq!(a, b, "step {k}");
            saturated += usize::from(a.status == sat_control::Status::Saturated);
        }
        assert!(saturated > 0, "the saturation was never reached");
    }

    for_scalars_and_channels!(agrees);
}
