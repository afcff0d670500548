//! Hostile inputs: every public hot-path entry point of every observer, fed hostile values
//! (NaN, ±∞, ±MAX, values at and just beyond the stated range, subnormals, −0.0,
//! log-uniform magnitudes) mixed with good ones, by a seeded campaign:
//!
//! - no panic, no non-finite `Ok` output, the state always finite;
//! - NaN/∞ always refused, finite values beyond [`InputRange`] refused with their own error,
//!   and every refusal leaves the observer exactly as it was;
//! - no trapped state: after the hostile inputs stop, the observer agrees with a clean twin
//!   (which saw only the good values) within the stated recovery bound, in samples,
//!   `RECOVERY_TIME_CONSTANTS × τ/h` (τ the slowest error time constant: `ε/l_min` for the
//!   cascades, `ε` for the standard and limited-gain-power observers with binomial gains).
//!
//! The campaign's size depends on the profile: optimised (the README's test command,
//! `--profile ci-test` or `--release`) it runs ≥ 10⁵ hostile inputs per entry point and
//! observer and scalar; unoptimised (`cargo test -p ehgo`, debug assertions on) 500, so
//! that a developer's loop takes minutes. `GARBAGE_INPUTS=n` sets the size in either (the
//! mutation runs, `.ci/mutants-in-diff`, use 10⁴, which keeps a mutant's test run to
//! seconds); `cargo test --profile ci-test -p ehgo --test ehgo hostile_inputs -- --ignored`
//! runs the 10⁶ campaign (it prints the counts).

#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use crate::common;

/// Hostile inputs per entry point in the default campaign: 10⁵ optimised, 500 unoptimised
/// (each refused input is followed by a recovery of up to 800 τ, which dominates), or
/// `GARBAGE_INPUTS`.
fn campaign_size() -> usize {
    std::env::var("GARBAGE_INPUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(test_support::by_profile(100_000, 500))
}

use common::*;
use ehgo::{
    Cascade, CascadedEhgo, CascadedEhgoParams, ChannelObserver, Discretization, Error, Estimate,
    FilteredCascadedEhgo, FilteredCascadedEhgoParams, HighGainStage, InputGain, InputRange,
    LowPassStage, LowPowerEhgo, LowPowerEhgoParams, Observer, Stage, StandardEhgo,
    StandardEhgoParams,
};
use nalgebra::{RealField, SVector, Vector1};

/// The stated recovery bound in time constants of the slowest error mode (README): from the
/// largest state in-range values can produce, `ln(T::MAX·2⁻³²/tol)` time constants plus the
/// polynomial factor of repeated poles. Measured worst cases are printed by the campaign.
const RECOVERY_TIME_CONSTANTS_F64: f64 = 800.0;
const RECOVERY_TIME_CONSTANTS_F32: f64 = 120.0;

const H: f64 = 1e-3;
const EPS: f64 = 0.01;

use test_support::SplitMix64;

mod subjects;

/// One hostile scalar in `T` (test-support's kinds), aimed at the range `limit`.
fn hostile<T: Scalar>(rng: &mut SplitMix64, limit: T) -> T {
    to::<T>(test_support::hostile(rng, limit.into(), T::MAX))
}

fn hostile_vec<T: Scalar, const N: usize>(rng: &mut SplitMix64, limit: T) -> SVector<T, N> {
    // Mixed: some channels hostile, some good.
    SVector::from_fn(|_, _| {
        if rng.below(3) == 0 {
            to(0.25)
        } else {
            hostile(rng, limit)
        }
    })
}

fn finite_vec<T: Scalar, const N: usize>(v: &SVector<T, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn within<T: Scalar, const N: usize>(v: &SVector<T, N>, limit: T) -> bool {
    v.iter().all(|x| x.abs() <= limit)
}

/// What the campaign needs of an observer beyond [`Observer`].
trait Subject<T: Scalar, const N: usize>:
    ChannelObserver<T, N> + Copy + PartialEq + core::fmt::Debug
{
    fn accel(&mut self, nu: &SVector<T, N>) -> Result<(), Error>;
    fn range(&self) -> InputRange<T> {
        self.input_range()
    }
    fn finite(&self) -> bool {
        ChannelObserver::is_finite(self)
    }
}

macro_rules! subject {
    ($($ty:ident),*) => {$(
        impl<T: Scalar, const N: usize> Subject<T, N> for $ty<T, N> {
            fn accel(&mut self, nu: &SVector<T, N>) -> Result<(), Error> {
                self.propagate_acceleration(nu)
            }
        }
    )*};
}
subject!(
    CascadedEhgo,
    StandardEhgo,
    FilteredCascadedEhgo,
    LowPowerEhgo
);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Entry {
    Observe,
    Propagate,
    PropagateAcceleration,
    SetKnownAcceleration,
    ResetAtRest,
    ResetTo,
}
const ENTRIES: [Entry; 6] = [
    Entry::Observe,
    Entry::Propagate,
    Entry::PropagateAcceleration,
    Entry::SetKnownAcceleration,
    Entry::ResetAtRest,
    Entry::ResetTo,
];

#[derive(Debug, Default)]
struct Tally {
    hostile: usize,
    refused: usize,
    restarted: usize,
    worst_recovery: usize,
}

fn good_y(k: usize, i: usize) -> f64 {
    0.5 * ((k as f64) * H * (2.0 + i as f64)).sin() + 0.1 * i as f64
}
fn good_u(k: usize, i: usize) -> f64 {
    ((k as f64) * H * (3.0 + i as f64)).cos()
}

fn difference<T: Scalar, const N: usize>(a: &Estimate<T, N>, b: &Estimate<T, N>) -> f64 {
    let mut worst = 0.0_f64;
    for i in 0..N {
        for (p, q) in [(a.rate[i], b.rate[i]), (a.disturbance[i], b.disturbance[i])] {
            let (p, q): (f64, f64) = (p.into(), q.into());
            worst = worst.max((p - q).abs() / (1.0 + q.abs()));
        }
    }
    worst
}

/// How many times `after` restarted itself since `before` (a copy taken before the call).
fn restarts_between<T: Scalar, const N: usize, O: Subject<T, N>>(before: &O, after: &O) -> usize {
    after.restarts().wrapping_sub(before.restarts()) as usize
}

/// Checks one call's result against the rules; returns whether it was refused.
fn check<T: Scalar, const N: usize, O: Subject<T, N>>(
    before: &O,
    after: &O,
    result: Result<(), Error>,
    argument: &SVector<T, N>,
    limit: T,
    nonfinite: Error,
    out_of_range: Error,
    tally: &mut Tally,
) {
    assert!(after.finite(), "state went non-finite: {after:?}");
    assert!(
        after.estimate().all_finite_test(),
        "non-finite estimate: {after:?}"
    );
    let expected = if !finite_vec(argument) {
        Some(nonfinite)
    } else if !within(argument, limit) {
        Some(out_of_range)
    } else {
        None
    };
    match (expected, result) {
        (Some(e), Err(got)) => {
            assert_eq!(got, e, "argument {argument:?}");
            assert_eq!(before, after, "a refused call changed the state");
            tally.refused += 1;
        }
        (Some(e), Ok(())) => panic!("accepted {argument:?}, expected {e:?}"),
        (None, Err(e)) => panic!("in-range {argument:?} refused with {e:?}"),
        (None, Ok(())) => tally.restarted += restarts_between(before, after),
    }
}

trait FiniteEstimate {
    fn all_finite_test(&self) -> bool;
}
impl<T: Scalar, const N: usize> FiniteEstimate for Estimate<T, N> {
    fn all_finite_test(&self) -> bool {
        finite_vec(&self.rate) && finite_vec(&self.disturbance)
    }
}

/// One campaign: `episodes` of `ticks` good ticks in which `entry` gets a hostile argument
/// with probability ½, then good ticks until the subject agrees with its clean twin.
fn campaign<T: Scalar, const N: usize, O: Subject<T, N>>(
    fresh: O,
    entry: Entry,
    hostile_target: usize,
    tau_over_h: f64,
    seed: u64,
) -> Tally {
    let mut rng = SplitMix64::new(seed ^ (entry as u64).wrapping_mul(0x1234_5678_9abc));
    let range = fresh.range();
    let time_constants = if T::UNIT > 1e-10 {
        RECOVERY_TIME_CONSTANTS_F32
    } else {
        RECOVERY_TIME_CONSTANTS_F64
    };
    let bound = (time_constants * tau_over_h).ceil() as usize;
    let tolerance = if T::UNIT > 1e-10 { 2e-2 } else { 1e-6 };
    let kappa: SVector<T, N> = SVector::from_fn(|i, _| to(if i == N - 1 { -9.81 } else { 0.0 }));
    let mut tally = Tally::default();
    let mut k = 0usize;
    let mut subject = fresh;
    subject.set_known_acceleration(&kappa).unwrap();
    while tally.hostile < hostile_target {
        let mut twin = subject;
        for _ in 0..500 {
            let y: SVector<T, N> = SVector::from_fn(|i, _| to(good_y(k, i)));
            let u: SVector<T, N> = SVector::from_fn(|i, _| to(good_u(k, i)));
            let bad = rng.below(2) == 0;
            // Observe.
            if entry == Entry::Observe && bad {
                let arg = hostile_vec::<T, N>(&mut rng, range.measurement);
                let before = subject;
                let result = subject.observe(&arg);
                if let Ok(e) = result {
                    assert!(
                        e.all_finite_test(),
                        "non-finite Ok from observe({arg:?}): {e:?}"
                    );
                }
                check(
                    &before,
                    &subject,
                    result.map(|_| ()),
                    &arg,
                    range.measurement,
                    Error::NonFiniteMeasurement,
                    Error::MeasurementOutOfRange,
                    &mut tally,
                );
                tally.hostile += 1;
            } else {
                let before = subject;
                match subject.observe(&y) {
                    Ok(e) => assert!(e.all_finite_test()),
                    Err(e) => panic!("good sample refused: {e:?}"),
                }
                tally.restarted += restarts_between(&before, &subject);
            }
            twin.observe(&y).unwrap();
            // Propagate, or one of the other entry points in its place.
            let before = subject;
            match (entry, bad) {
                (
                    Entry::Propagate
                    | Entry::PropagateAcceleration
                    | Entry::SetKnownAcceleration
                    | Entry::ResetAtRest,
                    true,
                ) => {
                    // One hostile vector against the entry's own limit and errors.
                    let (limit, non_finite, out_of_range) = match entry {
                        Entry::Propagate => {
                            (range.input, Error::NonFiniteInput, Error::InputOutOfRange)
                        }
                        Entry::ResetAtRest => (
                            range.measurement,
                            Error::NonFiniteMeasurement,
                            Error::MeasurementOutOfRange,
                        ),
                        _ => (
                            range.acceleration,
                            Error::NonFiniteInput,
                            Error::InputOutOfRange,
                        ),
                    };
                    let arg = hostile_vec::<T, N>(&mut rng, limit);
                    let result = match entry {
                        Entry::Propagate => subject.propagate(&arg),
                        Entry::PropagateAcceleration => subject.accel(&arg),
                        Entry::SetKnownAcceleration => subject.set_known_acceleration(&arg),
                        _ => subject.reset_at_rest(&arg),
                    };
                    check(
                        &before,
                        &subject,
                        result,
                        &arg,
                        limit,
                        non_finite,
                        out_of_range,
                        &mut tally,
                    );
                    tally.hostile += 1;
                    if entry == Entry::SetKnownAcceleration {
                        let _ = subject.propagate(&u);
                    }
                }
                (Entry::ResetTo, true) => {
                    let y_arg = if rng.below(2) == 0 {
                        hostile_vec::<T, N>(&mut rng, range.measurement)
                    } else {
                        y
                    };
                    let est = Estimate {
                        rate: hostile_vec::<T, N>(&mut rng, range.rate),
                        disturbance: hostile_vec::<T, N>(&mut rng, range.acceleration),
                    };
                    let result = subject.reset_to(&y_arg, &est);
                    let expected = if !within(&y_arg, range.measurement) {
                        Some(if finite_vec(&y_arg) {
                            Error::MeasurementOutOfRange
                        } else {
                            Error::NonFiniteMeasurement
                        })
                    } else if !(within(&est.rate, range.rate)
                        && within(&est.disturbance, range.acceleration))
                    {
                        Some(Error::EstimateOutOfRange)
                    } else {
                        None
                    };
                    assert!(subject.finite());
                    match expected {
                        Some(e) => {
                            assert_eq!(result, Err(e), "reset_to({y_arg:?}, {est:?})");
                            assert_eq!(before, subject);
                            tally.refused += 1;
                        }
                        None => assert_eq!(result, Ok(()), "reset_to({y_arg:?}, {est:?})"),
                    }
                    tally.hostile += 1;
                }
                _ => {
                    if let Err(e) = subject.propagate(&u) {
                        panic!("good input refused: {e:?}");
                    }
                    tally.restarted += restarts_between(&before, &subject);
                }
            }
            twin.propagate(&u).unwrap();
            assert!(subject.estimate().all_finite_test());
            k += 1;
        }
        // The hostile inputs stop: the good κ again, then good samples only.
        subject.set_known_acceleration(&kappa).unwrap();
        let mut last_bad = 0usize;
        let mut n = 0usize;
        while n < last_bad + 4 * (tau_over_h as usize) + 10 {
            let y: SVector<T, N> = SVector::from_fn(|i, _| to(good_y(k, i)));
            let u: SVector<T, N> = SVector::from_fn(|i, _| to(good_u(k, i)));
            let ours = subject.observe(&y);
            let clean = twin.observe(&y).unwrap();
            let agrees = matches!(ours, Ok(e) if difference(&e, &clean) <= tolerance);
            if !agrees {
                last_bad = n + 1;
            }
            let _ = subject.propagate(&u);
            twin.propagate(&u).unwrap();
            n += 1;
            k += 1;
            assert!(
                n <= bound + 10 * tau_over_h as usize,
                "{entry:?}: not recovered after {n} samples (bound {bound}): {subject:?} vs {twin:?}"
            );
        }
        assert!(
            last_bad <= bound,
            "{entry:?}: recovered after {last_bad} samples > bound {bound}"
        );
        tally.worst_recovery = tally.worst_recovery.max(last_bad);
        subject = twin;
    }
    tally
}
