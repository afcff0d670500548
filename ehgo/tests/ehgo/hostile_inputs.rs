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
    Cascade, CascadedEhgo, CascadedEhgoParams, Discretization, Error, Estimate,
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
    Observer<
        Measurement = SVector<T, N>,
        Input = SVector<T, N>,
        Estimate = Estimate<T, N>,
        Error = Error,
    > + Copy
    + PartialEq
    + core::fmt::Debug
{
    fn accel(&mut self, nu: &SVector<T, N>) -> Result<(), Error>;
    fn range(&self) -> InputRange<T>;
    fn finite(&self) -> bool;
}

macro_rules! subject {
    ($($ty:ident),*) => {$(
        impl<T: Scalar, const N: usize> Subject<T, N> for $ty<T, N> {
            fn accel(&mut self, nu: &SVector<T, N>) -> Result<(), Error> {
                self.propagate_acceleration(nu)
            }
            fn range(&self) -> InputRange<T> {
                self.input_range()
            }
            fn finite(&self) -> bool {
                self.is_finite()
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
        (None, Err(Error::Restarted)) => tally.restarted += 1,
        (None, Err(e)) => panic!("in-range {argument:?} refused with {e:?}"),
        (None, Ok(())) => {}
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
                match subject.observe(&y) {
                    Ok(e) => assert!(e.all_finite_test()),
                    Err(Error::Restarted) => tally.restarted += 1,
                    Err(e) => panic!("good sample refused: {e:?}"),
                }
            }
            twin.observe(&y).unwrap();
            // Propagate, or one of the other entry points in its place.
            let before = subject;
            match (entry, bad) {
                (Entry::Propagate, true) => {
                    let arg = hostile_vec::<T, N>(&mut rng, range.input);
                    let result = subject.propagate(&arg);
                    check(
                        &before,
                        &subject,
                        result,
                        &arg,
                        range.input,
                        Error::NonFiniteInput,
                        Error::InputOutOfRange,
                        &mut tally,
                    );
                    tally.hostile += 1;
                }
                (Entry::PropagateAcceleration, true) => {
                    let arg = hostile_vec::<T, N>(&mut rng, range.acceleration);
                    let result = subject.accel(&arg);
                    check(
                        &before,
                        &subject,
                        result,
                        &arg,
                        range.acceleration,
                        Error::NonFiniteInput,
                        Error::InputOutOfRange,
                        &mut tally,
                    );
                    tally.hostile += 1;
                }
                (Entry::SetKnownAcceleration, true) => {
                    let arg = hostile_vec::<T, N>(&mut rng, range.acceleration);
                    let result = subject.set_known_acceleration(&arg);
                    check(
                        &before,
                        &subject,
                        result,
                        &arg,
                        range.acceleration,
                        Error::NonFiniteInput,
                        Error::InputOutOfRange,
                        &mut tally,
                    );
                    tally.hostile += 1;
                    let _ = subject.propagate(&u);
                }
                (Entry::ResetAtRest, true) => {
                    let arg = hostile_vec::<T, N>(&mut rng, range.measurement);
                    let result = subject.reset_at_rest(&arg);
                    check(
                        &before,
                        &subject,
                        result,
                        &arg,
                        range.measurement,
                        Error::NonFiniteMeasurement,
                        Error::MeasurementOutOfRange,
                        &mut tally,
                    );
                    tally.hostile += 1;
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
                _ => match subject.propagate(&u) {
                    Ok(()) => {}
                    Err(Error::Restarted) => tally.restarted += 1,
                    Err(e) => panic!("good input refused: {e:?}"),
                },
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

fn report(name: &str, entry: Entry, t: &Tally, tau_over_h: f64) {
    println!(
        "{name:<28} {entry:<22?} hostile {:>8} refused {:>8} restarted {:>4} worst recovery {:>6} samples = {:.0} τ",
        t.hostile,
        t.refused,
        t.restarted,
        t.worst_recovery,
        t.worst_recovery as f64 / tau_over_h
    );
}

fn subjects_campaign<T: Scalar>(hostile_per_entry: usize, seed: u64) {
    let cascaded = CascadedEhgoParams::<3>::uniform(4.0, 1.0, EPS, H)
        .with_input_gain(InputGain::NominalMass([2.0, 2.0, 0.5]));
    let standard =
        StandardEhgoParams::<3>::binomial(EPS, H).with_input_gain(InputGain::InverseOf([
            [0.02, 0.001, 0.0],
            [0.001, 0.03, 0.0],
            [0.0, 0.0, 0.05],
        ]));
    let tau_cascade = EPS / 1.0 / H;
    let tau_standard = EPS / H;
    for entry in ENTRIES {
        let t = campaign::<T, 3, _>(
            CascadedEhgo::<T, 3>::new(&cascaded).unwrap(),
            entry,
            hostile_per_entry,
            tau_cascade,
            seed,
        );
        report("CascadedEhgo", entry, &t, tau_cascade);
        let t = campaign::<T, 3, _>(
            StandardEhgo::<T, 3>::new(&standard).unwrap(),
            entry,
            hostile_per_entry,
            tau_standard,
            seed,
        );
        report("StandardEhgo (predictor)", entry, &t, tau_standard);
        let t = campaign::<T, 3, _>(
            StandardEhgo::<T, 3>::new(&standard.with_filtered_estimate()).unwrap(),
            entry,
            hostile_per_entry,
            tau_standard,
            seed,
        );
        report("StandardEhgo (filtered)", entry, &t, tau_standard);
        let filtered = FilteredCascadedEhgoParams::new(cascaded, 0.002);
        let t = campaign::<T, 3, _>(
            FilteredCascadedEhgo::<T, 3>::new(&filtered).unwrap(),
            entry,
            hostile_per_entry,
            tau_cascade,
            seed,
        );
        report("FilteredCascadedEhgo", entry, &t, tau_cascade);
        let t = campaign::<T, 3, _>(
            LowPowerEhgo::<T, 3>::new(&LowPowerEhgoParams::binomial(EPS, H)).unwrap(),
            entry,
            hostile_per_entry,
            tau_standard,
            seed,
        );
        report("LowPowerEhgo", entry, &t, tau_standard);
    }
}

test_support::for_f32_f64! {

    /// ≥ 10⁵ hostile inputs per entry point, per observer (500 unoptimised).
    #[test]
    fn hostile_campaign() {
        subjects_campaign::<T>(campaign_size(), 0x16);
    }

    /// ≥ 10⁶ hostile inputs per entry point, per observer (`-- --ignored`).
    #[test]
    #[ignore = "the 10⁶ campaign: cargo test --profile ci-test -p ehgo --test ehgo hostile_inputs -- --ignored"]
    fn hostile_campaign_million() {
        subjects_campaign::<T>(1_000_000, 0x1616);
    }

    /// The filtered standard EHGO never returns `Ok` with a non-finite estimate, near
    /// `observe(&[1e307])` (f32: `1e37`) included.
    #[test]
    fn filtered_standard_never_returns_a_non_finite_ok() {
        let mut s = StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3).with_filtered_estimate()).unwrap();
        let huge = if T::UNIT > 1e-10 { 1e37 } else { 1e307 };
        let mut rng = SplitMix64::new(1);
        let mut non_finite_ok = 0;
        for _ in 0..100_000 {
            let v = to::<T>(huge * (2.0 * rng.unit() - 1.0) * 10f64.powf(-3.0 * rng.unit()));
            if let Ok(e) = s.observe(&Vector1::new(v)) {
                non_finite_ok += usize::from(!e.all_finite_test());
            }
            let _ = s.propagate(&Vector1::new(to::<T>(0.0)));
        }
        assert_eq!(non_finite_ok, 0);
        assert_eq!(s.observe(&Vector1::new(to::<T>(huge))), Err(Error::MeasurementOutOfRange));
    }

    /// After `reset_at_rest`/`reset_to` with near-maximum values, or a
    /// run of huge samples, every observer accepts good samples again at once.
    #[test]
    fn no_observer_is_trapped() {
        let max: T = <T as RealField>::max_value().unwrap();
        let near_max = max * to::<T>(0.1);
        fn probe<O: Subject<T, 1>>(mut o: O, name: &str, near_max: T) {
            let r = o.range();
            let limit = Vector1::new(r.measurement);
            // Beyond the range: refused, nothing changes.
            assert_eq!(o.reset_at_rest(&Vector1::new(near_max)), Err(Error::MeasurementOutOfRange), "{name}");
            let est = Estimate { rate: Vector1::new(near_max), disturbance: Vector1::new(near_max) };
            assert_eq!(o.reset_to(&Vector1::new(to(0.0)), &est), Err(Error::EstimateOutOfRange), "{name}");
            // At the edge of the range, then a run of the largest in-range samples of
            // alternating sign, then good samples: never refused, never trapped.
            let edge = Estimate { rate: Vector1::new(r.rate), disturbance: Vector1::new(-r.acceleration) };
            o.reset_to(&limit, &edge).unwrap();
            for k in 0..1000 {
                let s = if k % 2 == 0 { <T as nalgebra::ComplexField>::from_real(to(1.0)) } else { -<T as nalgebra::ComplexField>::from_real(to(1.0)) };
                let result = o.observe(&Vector1::new(r.measurement * s));
                assert!(matches!(result, Ok(e) if e.all_finite_test()) || result == Err(Error::Restarted), "{name}: {result:?}");
                let result = o.propagate(&Vector1::new(r.input * s));
                assert!(result.is_ok() || result == Err(Error::Restarted), "{name}: {result:?}");
            }
            let mut refused = 0;
            for _ in 0..10_000 {
                refused += usize::from(o.observe(&Vector1::new(to(0.5))).is_err());
                refused += usize::from(o.propagate(&Vector1::new(to(0.0))).is_err());
            }
            assert!(refused <= 2, "{name}: {refused} good calls refused");
            assert!(o.finite());
        }
        let c = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
        probe(CascadedEhgo::<T, 1>::new(&c).unwrap(), "cascaded", near_max);
        probe(CascadedEhgo::<T, 1>::new(&c.with_discretization(Discretization::ForwardEuler)).unwrap(), "cascaded Euler", near_max);
        probe(StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3)).unwrap(), "standard", near_max);
        probe(StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3).with_filtered_estimate()).unwrap(), "standard filtered", near_max);
        probe(FilteredCascadedEhgo::<T, 1>::new(&FilteredCascadedEhgoParams::new(c, 0.005)).unwrap(), "filtered cascade", near_max);
        probe(LowPowerEhgo::<T, 1>::new(&LowPowerEhgoParams::binomial(0.02, 1e-3)).unwrap(), "low power", near_max);
    }

    /// The same for bare stages and cascades of every depth, nested either way:
    /// they have no stated range, so a near-maximum state restarts (and says so)
    /// instead of trapping.
    #[test]
    fn cascades_of_every_depth_restart_instead_of_trapping() {
        let stage = || HighGainStage::<T, 1>::new([2.0], [0.02], 1e-3, Discretization::MatchedPole).unwrap();
        let huge = <T as RealField>::max_value().unwrap() * to::<T>(0.5);
        fn run<S: Stage<Signal = Vector1<T>> + Copy>(mut s: S, huge: T, name: &str)
        where
            S::Known: Default,
        {
            s.reset_at_rest(&Vector1::new(huge)).unwrap();
            assert_eq!(s.observe(&Vector1::new(to(0.0))).err(), Some(Error::Restarted), "{name}");
            let mut refused = 0;
            for k in 0..10_000 {
                refused += usize::from(s.observe(&Vector1::new(to(0.001 * (k % 7) as f64))).is_err());
                refused += usize::from(s.propagate(&S::Known::default()).is_err());
            }
            assert_eq!(refused, 0, "{name}");
            assert!(s.state_is_finite());
            // A run of huge samples: at most restarts, then good samples are taken.
            for k in 0..20 {
                let v = if k % 2 == 0 { huge } else { -huge };
                let r = s.observe(&Vector1::new(v));
                assert!(matches!(r, Ok(_) | Err(Error::Restarted)), "{name}: {:?}", r.err());
                assert!(s.state_is_finite());
                let _ = s.propagate(&S::Known::default());
            }
            let mut refused = 0;
            for _ in 0..1000 {
                refused += usize::from(s.observe(&Vector1::new(to(0.0))).is_err());
                let _ = s.propagate(&S::Known::default());
            }
            assert!(refused <= 1, "{name}: {refused}");
        }
        run(stage(), huge, "depth 1");
        run(Cascade::new(stage(), stage()), huge, "depth 2");
        run(Cascade::new(stage(), Cascade::new(stage(), stage())), huge, "depth 3, right");
        run(Cascade::new(Cascade::new(stage(), stage()), stage()), huge, "depth 3, left");
        run(Cascade::new(stage(), Cascade::new(stage(), Cascade::new(stage(), stage()))), huge, "depth 4");
        run(Cascade::new(Cascade::new(stage(), stage()), Cascade::new(stage(), stage())), huge, "depth 4, balanced");
        let filter = LowPassStage::<T, 1>::new([0.005], 1e-3, Discretization::MatchedPole).unwrap();
        let _ = Cascade::new(filter, Cascade::new(stage(), stage()));
    }

    /// A propagation that overflows a bare stage: an absurd known input is refused
    /// (nothing changes), an unusable state restarts on the last signal.
    #[test]
    fn stage_propagate_tells_an_absurd_input_from_an_unusable_state() {
        let max: T = <T as RealField>::max_value().unwrap();
        // h = 10 s: h·ν overflows even from rest for ν = ±MAX.
        let mut slow = HighGainStage::<T, 1>::new([2.0], [0.02], 10.0, Discretization::MatchedPole).unwrap();
        slow.observe(&Vector1::new(to(1.0))).unwrap();
        let before = slow;
        assert_eq!(slow.propagate(&Vector1::new(max)), Err(Error::Overflow));
        assert_eq!(slow, before);
        assert_eq!(slow.propagate(&Vector1::new(-max)), Err(Error::Overflow));
        assert_eq!(slow.propagate(&Vector1::new(to(f64::NAN))), Err(Error::NonFiniteInput));
        assert_eq!(slow, before);
        let fresh = HighGainStage::<T, 1>::new([2.0], [0.02], 1e-3, Discretization::MatchedPole).unwrap();
        let mut s = fresh;
        // A signal large enough that restarting on any other one would show.
        let signal = Vector1::new(max * to::<T>(1e-3));
        s.observe(&signal).unwrap();
        // A state at the edge of the scalar: rate + ν overflows, ν from rest fits.
        s.reset_to(&signal, &Vector1::new(max * to::<T>(0.9))).unwrap();
        let known = Vector1::new(max * to::<T>(0.2));
        assert_eq!(s.propagate(&known), Err(Error::Restarted));
        assert!(s.is_finite());
        assert_eq!(s.last_rate(), Vector1::new(to(0.0)));
        // Exactly a twin restarted at rest on the last signal and advanced with ν.
        let mut twin = fresh;
        twin.reset_at_rest(&signal).unwrap();
        twin.propagate(&known).unwrap();
        assert_eq!(s, twin);
        s.observe(&signal).unwrap();
        assert!(s.propagate(&Vector1::new(to(0.0))).is_ok());
    }
}
