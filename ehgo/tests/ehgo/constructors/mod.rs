//! Constructors and the public paths around them: constructors refuse what they cannot represent (zero channels, singular input gains,
//! values that vanish or overflow in `T`), errors name their input, and
//! `propagate_acceleration`, κ on the standard EHGO, `output_estimate`, left-nested
//! cascades, the Jury test and the Hurwitz/advisory thresholds are pinned down.

#![allow(clippy::needless_range_loop)]

use crate::common;

use common::*;
use ehgo::{
    Cascade, CascadedEhgo, CascadedEhgoParams, ChannelObserver, Discretization, Error, Estimate,
    FilteredCascadedEhgo, FilteredCascadedEhgoParams, HighGainStage, InputGain, LowPassStage,
    LowPowerEhgo, LowPowerEhgoParams, Observer, Stage, StandardEhgo, StandardEhgoParams,
    discrete_gains,
};
use nalgebra::{Matrix3, Vector1, Vector2};

mod cascades_thresholds_and_advisories;

/// An observer of no channels is refused, whatever else is wrong with its parameters
/// (`CascadedEhgo::<f64, 0>` with h = −1 is `NoChannels`).
#[test]
fn zero_channels_are_refused_whatever_the_parameters() {
    for h in [-1.0, 1e-3, f64::NAN] {
        assert_eq!(
            CascadedEhgo::<f64, 0>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, h)).err(),
            Some(Error::NoChannels)
        );
        assert_eq!(
            StandardEhgo::<f32, 0>::new(&StandardEhgoParams::binomial(0.02, h)).err(),
            Some(Error::NoChannels)
        );
        assert_eq!(
            LowPowerEhgo::<f64, 0>::new(&LowPowerEhgoParams::binomial(0.02, h)).err(),
            Some(Error::NoChannels)
        );
        let f = FilteredCascadedEhgoParams::new(
            CascadedEhgoParams::<0>::uniform(4.0, 1.0, 0.02, h),
            0.01,
        );
        assert_eq!(
            FilteredCascadedEhgo::<f64, 0>::new(&f).err(),
            Some(Error::NoChannels)
        );
        assert_eq!(
            HighGainStage::<f64, 0>::new([], [], h, Discretization::MatchedPole).err(),
            Some(Error::NoChannels)
        );
        assert_eq!(
            LowPassStage::<f64, 0>::new([], h, Discretization::MatchedPole).err(),
            Some(Error::NoChannels)
        );
    }
    // With channels, the sampling period is still checked first.
    assert_eq!(
        CascadedEhgo::<f64, 1>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, -1.0)).err(),
        Some(Error::NonPositive("sample_period"))
    );
}

/// A singular input gain is refused in every form in which it can be given, as `PerChannel(0)` is.
#[test]
fn singular_input_gains_are_refused_in_every_form() {
    let base = CascadedEhgoParams::<2>::uniform(4.0, 1.0, 0.02, 1e-3);
    let build = |g| CascadedEhgo::<f64, 2>::new(&base.with_input_gain(g)).err();
    assert_eq!(
        build(InputGain::PerChannel([1.0, 0.0])),
        Some(Error::Zero("b0"))
    );
    assert_eq!(
        build(InputGain::Matrix([[0.0; 2]; 2])),
        Some(Error::Singular("input_gain"))
    );
    assert_eq!(
        build(InputGain::Matrix([[1.0, 2.0], [2.0, 4.0]])),
        Some(Error::Singular("input_gain"))
    );
    assert_eq!(
        build(InputGain::Matrix([[1.0, 0.0], [0.0, 1e-13]])),
        Some(Error::Singular("input_gain"))
    );
    assert_eq!(
        build(InputGain::InverseOf([[1.0, 2.0], [2.0, 4.0]])),
        Some(Error::Singular("M0"))
    );
    assert_eq!(build(InputGain::Matrix([[1.0, 0.5], [0.0, 1.0]])), None);
    // In f32 an entry that underflows is refused (it would silently vanish) rather than
    // giving a different, possibly singular, map.
    let params = base.with_input_gain(InputGain::Matrix([[1e-3, 1e-50], [0.0, 1e-3]]));
    assert_eq!(
        CascadedEhgo::<f32, 2>::new(&params).err(),
        Some(Error::Zero("input_gain"))
    );
    assert!(CascadedEhgo::<f64, 2>::new(&params).is_ok());
}

/// Range checks in `T`: what f32 cannot hold is refused, not rounded to 0 or ∞.
#[test]
fn f32_constructors_refuse_what_f32_cannot_represent() {
    // h = 1e-25: h²/2 underflows in f32 and L3 ≈ 1/h² overflows; refused either way.
    assert_eq!(
        StandardEhgo::<f32, 1>::new(&StandardEhgoParams::binomial(1e-25, 1e-25)).err(),
        Some(Error::NonFinite("discrete gains"))
    );
    assert!(StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(1e-25, 1e-25)).is_ok());
    // A mass whose inverse overflows f32.
    let heavy = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3)
        .with_input_gain(InputGain::NominalMass([1e-40]));
    assert_eq!(
        CascadedEhgo::<f32, 1>::new(&heavy).err(),
        Some(Error::NonFinite("m0"))
    );
    // A gain β/h that overflows f32 (h = 1e-39).
    assert_eq!(
        CascadedEhgo::<f32, 1>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 1e-39, 1e-39)).err(),
        Some(Error::NonFinite("h*l/epsilon"))
    );
}

/// Errors name the input that caused them.
#[test]
fn errors_name_their_input() {
    let mut c =
        CascadedEhgo::<f64, 1>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3)).unwrap();
    let r = c.input_range();
    let beyond = |x: f64| Vector1::new(x * (1.0 + 1e-9));
    assert_eq!(
        c.observe(&beyond(r.measurement)),
        Err(Error::MeasurementOutOfRange)
    );
    assert_eq!(
        c.observe(&Vector1::new(f64::NAN)),
        Err(Error::NonFiniteMeasurement)
    );
    assert_eq!(c.propagate(&beyond(r.input)), Err(Error::InputOutOfRange));
    assert_eq!(
        c.propagate(&Vector1::new(f64::INFINITY)),
        Err(Error::NonFiniteInput)
    );
    assert_eq!(
        c.propagate_acceleration(&beyond(r.acceleration)),
        Err(Error::InputOutOfRange)
    );
    assert_eq!(
        c.set_known_acceleration(&beyond(r.acceleration)),
        Err(Error::InputOutOfRange)
    );
    assert_eq!(
        c.reset_at_rest(&beyond(r.measurement)),
        Err(Error::MeasurementOutOfRange)
    );
    let est = |rate: f64, d: f64| Estimate {
        rate: Vector1::new(rate),
        disturbance: Vector1::new(d),
    };
    assert_eq!(
        c.reset_to(&Vector1::new(0.0), &est(r.rate * 1.001, 0.0)),
        Err(Error::EstimateOutOfRange)
    );
    assert_eq!(
        c.reset_to(&Vector1::new(0.0), &est(0.0, f64::NAN)),
        Err(Error::EstimateOutOfRange)
    );
    // At the edge: accepted.
    assert!(
        c.reset_to(&Vector1::new(r.measurement), &est(r.rate, r.acceleration))
            .is_ok()
    );
    assert!(c.observe(&Vector1::new(-r.measurement)).is_ok());
    assert!(c.propagate(&Vector1::new(r.input)).is_ok());
    // The input range follows the input gain: a 0.5 kg mass halves it.
    let light = CascadedEhgo::<f64, 1>::new(
        &CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3)
            .with_input_gain(InputGain::NominalMass([0.5])),
    )
    .unwrap();
    assert!((light.input_range().input / r.input - 0.5).abs() < 1e-12);
    // A full input gain's range uses ‖G‖∞, the largest row sum of |G| (5 here, where the
    // largest column sum is 6), since |(G·u)_i| ≤ ‖G‖∞·max_j |u_j|.
    let skew = CascadedEhgo::<f64, 2>::new(
        &CascadedEhgoParams::<2>::uniform(4.0, 1.0, 0.02, 1e-3)
            .with_input_gain(InputGain::Matrix([[1.0, 1.0], [0.0, 5.0]])),
    )
    .unwrap();
    let skewed = skew.input_range();
    assert!((skewed.input * 5.0 / skewed.acceleration - 1.0).abs() < 1e-12);
    // The other limits' formulas, H = f64::MAX·2⁻³², a2 = 1 + β2/h: the rate H/(a2(1 + h)),
    // κ and ν H/(1 + h)², the input H/((1 + h)²·max(‖B‖∞, 1)) with B = 1 here.
    let (h, big) = (1e-3, f64::MAX * 2f64.powi(-32));
    let a2 = 1.0 + (1.0 - (-0.05f64).exp()) / h;
    for (got, want) in [
        (r.rate, big / (a2 * (1.0 + h))),
        (r.acceleration, big / ((1.0 + h) * (1.0 + h))),
        (r.input, big / ((1.0 + h) * (1.0 + h))),
    ] {
        assert!((got / want - 1.0).abs() < 1e-12, "{got:e} against {want:e}");
    }
    // f32 ranges are about 2^-32 of f32::MAX over the gains: far beyond physics.
    let f =
        CascadedEhgo::<f32, 1>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3)).unwrap();
    assert!(f.input_range().measurement > 1e20 && f.input_range().measurement < 1e29);
    // The README's figure: H/((1 + β1/h)(1 + β2/h)), H = f32::MAX·2⁻³².
    let expected = f64::from(f32::MAX) * 2f64.powi(-32)
        / ((1.0 + (1.0 - (-0.2f64).exp()) / 1e-3) * (1.0 + (1.0 - (-0.05f64).exp()) / 1e-3));
    assert!((f64::from(f.input_range().measurement) / expected - 1.0).abs() < 1e-5);
    assert!((expected / 8.73e24 - 1.0).abs() < 1e-3, "{expected}");
}

/// Starts `o` on `y = 2` with the largest rate and acceleration it accepts and coasts
/// (propagates without observing) at that acceleration until the prediction no longer fits
/// and it restarts itself (within 10⁶ samples, counted once); returns that acceleration.
fn coast_until_it_restarts<O: ChannelObserver<f32, 1>>(o: &mut O) -> Vector1<f32> {
    let r = o.input_range();
    let nu = Vector1::new(r.acceleration);
    let top = Estimate {
        rate: Vector1::new(r.rate),
        disturbance: nu,
    };
    o.reset_to(&Vector1::new(2.0), &top).unwrap();
    let mut steps = 0;
    while o.restarts() == 0 && steps < 1_000_000 {
        assert_eq!(o.propagate_acceleration(&nu), Ok(()));
        steps += 1;
    }
    assert_eq!(o.restarts(), 1, "after {steps} steps");
    assert!(o.is_finite());
    nu
}

/// `twin` as a restart leaves an observer: at rest on the last measurement (`y = 2`),
/// observed there and advanced with `nu`.
fn restarted_twin<O: ChannelObserver<f32, 1>>(mut twin: O, nu: &Vector1<f32>) -> O {
    twin.reset_at_rest(&Vector1::new(2.0)).unwrap();
    twin.observe(&Vector1::new(2.0)).unwrap();
    twin.propagate_acceleration(nu).unwrap();
    twin
}

/// `reset_to` sets exactly the estimate it is given, and observing that same measurement
/// keeps it.
fn reset_to_sets_what_it_is_given<O: ChannelObserver<f32, 1>>(o: &mut O) {
    let given = Estimate {
        rate: Vector1::new(0.75),
        disturbance: Vector1::new(-0.25),
    };
    o.reset_to(&Vector1::new(1.5), &given).unwrap();
    assert_eq!(o.estimate(), given);
    assert_eq!(o.observe(&Vector1::new(1.5)), Ok(given));
}

/// A self-restart with in-range values: a standard EHGO with a 1000 s sample period coasts
/// until its prediction no longer fits; it restarts at rest on its last measurement, counts
/// the restart, and the next sample is good.
#[test]
fn coasting_until_unusable_restarts_and_counts_it() {
    let params = StandardEhgoParams::binomial(1e3, 1e3);
    let mut s = StandardEhgo::<f32, 1>::new(&params).unwrap();
    let nu = coast_until_it_restarts(&mut s);
    assert_eq!(s.output_estimate(), Vector1::new(2.0 + 0.5 * 1e6 * nu[0]));
    // Exactly the twin; only the restart count tells them apart.
    let twin = restarted_twin(StandardEhgo::<f32, 1>::new(&params).unwrap(), &nu);
    assert_eq!(
        (s.estimate(), s.output_estimate()),
        (twin.estimate(), twin.output_estimate())
    );
    assert_eq!((s.restarts(), twin.restarts()), (1, 0));
    let mut t = twin;
    reset_to_sets_what_it_is_given(&mut t);
    assert_eq!(t.output_estimate(), Vector1::new(1.5));
    assert!(s.observe(&Vector1::new(2.0)).is_ok());
}

/// The same self-restart for the limited-gain-power EHGO: it advances from rest with the
/// same input (so its rate is exactly `ν·h` and its disturbance zero), counts it, and stays
/// identical to the twin afterwards.
#[test]
fn low_power_coasting_until_unusable_restarts_and_counts_it() {
    let params = LowPowerEhgoParams::binomial(1e3, 1e3);
    let mut o = LowPowerEhgo::<f32, 1>::new(&params).unwrap();
    let nu = coast_until_it_restarts(&mut o);
    let e = o.estimate();
    assert_eq!(e.rate, nu * 1e3_f32);
    assert_eq!(e.disturbance, Vector1::new(0.0));
    let mut twin = restarted_twin(LowPowerEhgo::<f32, 1>::new(&params).unwrap(), &nu);
    assert_eq!(o.estimate(), twin.estimate());
    for y in [2.5, 1.0, -3.0] {
        assert_eq!(o.observe(&Vector1::new(y)), twin.observe(&Vector1::new(y)));
        o.propagate_acceleration(&Vector1::new(0.0)).unwrap();
        twin.propagate_acceleration(&Vector1::new(0.0)).unwrap();
        assert_eq!(o.estimate(), twin.estimate());
    }
    assert_eq!((o.restarts(), twin.restarts()), (1, 0));
    reset_to_sets_what_it_is_given(&mut o);
}

/// `propagate_acceleration` (both observers) is `propagate` with ν given directly.
#[test]
fn propagate_acceleration_is_propagate_with_nu() {
    let gain = InputGain::NominalMass([2.0, 0.5]);
    let mut c1 = CascadedEhgo::<f64, 2>::new(
        &CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3).with_input_gain(gain),
    )
    .unwrap();
    let mut c2 = c1;
    let mut s1 = StandardEhgo::<f64, 2>::new(
        &StandardEhgoParams::binomial(0.02, 1e-3).with_input_gain(gain),
    )
    .unwrap();
    let mut s2 = s1;
    let mut l1 = LowPowerEhgo::<f64, 2>::new(
        &LowPowerEhgoParams::binomial(0.02, 1e-3).with_input_gain(gain),
    )
    .unwrap();
    let mut l2 = l1;
    let mut f1 = FilteredCascadedEhgo::<f64, 2>::new(&FilteredCascadedEhgoParams::new(
        CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3).with_input_gain(gain),
        0.005,
    ))
    .unwrap();
    let mut f2 = f1;
    // A known acceleration κ enters `propagate` (`ν = b0·u + κ`), not `propagate_acceleration`.
    let kappa = Vector2::new(0.25, -1.0);
    c1.set_known_acceleration(&kappa).unwrap();
    s1.set_known_acceleration(&kappa).unwrap();
    l1.set_known_acceleration(&kappa).unwrap();
    f1.set_known_acceleration(&kappa).unwrap();
    for k in 0..200 {
        let y = Vector2::new(0.01 * k as f64, -0.02 * k as f64);
        let u = Vector2::new(1.0, -3.0);
        // u/m0 + κ = (0.5, −6) + (0.25, −1), exactly.
        let nu = Vector2::new(0.75, -7.0);
        assert_eq!(c1.observe(&y), c2.observe(&y));
        assert_eq!(s1.observe(&y), s2.observe(&y));
        assert_eq!(l1.observe(&y), l2.observe(&y));
        assert_eq!(f1.observe(&y), f2.observe(&y));
        c1.propagate(&u).unwrap();
        c2.propagate_acceleration(&nu).unwrap();
        s1.propagate(&u).unwrap();
        s2.propagate_acceleration(&nu).unwrap();
        l1.propagate(&u).unwrap();
        l2.propagate_acceleration(&nu).unwrap();
        f1.propagate(&u).unwrap();
        f2.propagate_acceleration(&nu).unwrap();
    }
    assert_eq!(c1.estimate(), c2.estimate());
    assert_eq!(s1.estimate(), s2.estimate());
    assert_eq!(l1.estimate(), l2.estimate());
    assert_eq!(f1.estimate(), f2.estimate());
    // And it moves the estimate: the same measurement observed after it gives another
    // estimate (after a no-op `Ok(())` the second observation would replace the first and
    // give the same one).
    let y = Vector2::new(2.0, -4.0);
    let first = c2.observe(&y).unwrap();
    c2.propagate_acceleration(&Vector2::new(100.0, 100.0))
        .unwrap();
    assert_ne!(c2.observe(&y).unwrap(), first);
}

/// κ on the standard EHGO: a plant accelerating at exactly κ is explained by κ, so x̂3 → 0;
/// without κ it is x̂3 → κ. `set_known_acceleration` as a no-op, or `− κ`, fails this.
#[test]
fn known_acceleration_on_the_standard_ehgo() {
    let kappa = -9.81;
    for filtered in [false, true] {
        let mut params = StandardEhgoParams::<1>::binomial(0.02, 1e-3);
        params.filtered = filtered;
        let mut with = StandardEhgo::<f64, 1>::new(&params).unwrap();
        let mut without = with;
        with.set_known_acceleration(&Vector1::new(kappa)).unwrap();
        let mut plant = ExactPlant { x1: 0.0, x2: 0.0 };
        let (mut a, mut b) = (Estimate::zero(), Estimate::zero());
        let mut velocity = 0.0;
        for _ in 0..3000 {
            a = with.observe(&Vector1::new(plant.x1)).unwrap();
            b = without.observe(&Vector1::new(plant.x1)).unwrap();
            velocity = plant.x2;
            with.propagate(&Vector1::new(0.0)).unwrap();
            without.propagate(&Vector1::new(0.0)).unwrap();
            plant.step(kappa, 1e-3);
        }
        assert!(a.disturbance[0].abs() < 1e-6, "with κ: {a:?}");
        assert!((b.disturbance[0] - kappa).abs() < 1e-6, "without κ: {b:?}");
        assert!(
            (a.rate[0] - velocity).abs() < 1e-6 && (b.rate[0] - velocity).abs() < 1e-6,
            "{a:?} {b:?} {velocity}"
        );
    }
}

/// `output_estimate` is x̂1: the measurement on a ramp, to the prediction's accuracy.
#[test]
fn output_estimate_tracks_the_measurement() {
    let mut s = StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3)).unwrap();
    s.reset_at_rest(&Vector1::new(5.0)).unwrap();
    assert_eq!(s.output_estimate(), Vector1::new(5.0));
    for k in 0..2000 {
        let y = 5.0 + 0.3 * k as f64 * 1e-3;
        s.observe(&Vector1::new(y)).unwrap();
        s.propagate(&Vector1::new(0.0)).unwrap();
    }
    // Predicted at sample 2000: y = 5.6, exact on a ramp once the transient has gone.
    assert!(
        (s.output_estimate()[0] - 5.6).abs() < 1e-9,
        "{}",
        s.output_estimate()[0]
    );
}
