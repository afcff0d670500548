//! Constructors and the public paths around them: constructors refuse what they cannot represent (zero channels, singular input gains,
//! values that vanish or overflow in `T`), errors name their input, and
//! `propagate_acceleration`, κ on the standard EHGO, `output_estimate`, left-nested
//! cascades, the Jury test and the Hurwitz/advisory thresholds are pinned down.

#![allow(clippy::needless_range_loop)]

use crate::common;

use common::*;
use ehgo::{
    Cascade, CascadedEhgo, CascadedEhgoParams, Discretization, Error, Estimate,
    FilteredCascadedEhgo, FilteredCascadedEhgoParams, HighGainStage, InputGain, LowPassStage,
    LowPowerEhgo, LowPowerEhgoParams, Observer, Stage, StandardEhgo, StandardEhgoParams,
    discrete_gains,
};
use nalgebra::{Matrix3, Vector1, Vector2};

/// `CascadedEhgo::<f64, 0>` with h = −1 was accepted.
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

/// `InputGain::Matrix(0)` was accepted while `PerChannel(0)` was refused.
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

/// A self-restart with in-range values: coasting (propagating without observing) a
/// standard EHGO with a 1000 s sample period grows its prediction until it no longer fits;
/// it restarts at rest on its last measurement and says so, and the next sample is good.
#[test]
fn coasting_until_unusable_restarts_with_a_status() {
    let mut s = StandardEhgo::<f32, 1>::new(&StandardEhgoParams::binomial(1e3, 1e3)).unwrap();
    let r = s.input_range();
    s.reset_to(
        &Vector1::new(2.0),
        &Estimate {
            rate: Vector1::new(r.rate),
            disturbance: Vector1::new(r.acceleration),
        },
    )
    .unwrap();
    let mut outcome = Ok(());
    for _ in 0..1_000_000 {
        outcome = s.propagate_acceleration(&Vector1::new(r.acceleration));
        if outcome.is_err() {
            break;
        }
    }
    assert_eq!(outcome, Err(Error::Restarted));
    assert!(s.is_finite());
    assert_eq!(
        s.output_estimate(),
        Vector1::new(2.0 + 0.5 * 1e6 * r.acceleration)
    );
    // Exactly a twin started at rest on the last measurement, observed there and advanced
    // with the same input.
    let mut twin = StandardEhgo::<f32, 1>::new(&StandardEhgoParams::binomial(1e3, 1e3)).unwrap();
    twin.reset_at_rest(&Vector1::new(2.0)).unwrap();
    twin.observe(&Vector1::new(2.0)).unwrap();
    twin.propagate_acceleration(&Vector1::new(r.acceleration))
        .unwrap();
    assert_eq!(s, twin);
    // `reset_to` sets exactly the estimate it is given.
    let given = Estimate {
        rate: Vector1::new(0.75),
        disturbance: Vector1::new(-0.25),
    };
    let mut t = twin;
    t.reset_to(&Vector1::new(1.5), &given).unwrap();
    assert_eq!(t.estimate(), given);
    assert_eq!(t.output_estimate(), Vector1::new(1.5));
    assert!(s.observe(&Vector1::new(2.0)).is_ok());
}

/// The same self-restart for the limited-gain-power EHGO: its prediction also grows until it
/// no longer fits; it restarts at rest on its last measurement, advances from there with the
/// same input (so its rate is exactly `ν·h` and its disturbance zero), and says so.
#[test]
fn low_power_coasting_until_unusable_restarts_with_a_status() {
    let mut o = LowPowerEhgo::<f32, 1>::new(&LowPowerEhgoParams::binomial(1e3, 1e3)).unwrap();
    let r = o.input_range();
    o.reset_to(
        &Vector1::new(2.0),
        &Estimate {
            rate: Vector1::new(r.rate),
            disturbance: Vector1::new(r.acceleration),
        },
    )
    .unwrap();
    let nu = Vector1::new(r.acceleration);
    let mut outcome = Ok(());
    let mut steps = 0;
    while outcome.is_ok() && steps < 1_000_000 {
        outcome = o.propagate_acceleration(&nu);
        steps += 1;
    }
    assert_eq!(outcome, Err(Error::Restarted), "after {steps} steps");
    assert!(o.is_finite());
    let e = o.estimate();
    assert_eq!(e.rate, nu * 1e3_f32);
    assert_eq!(e.disturbance, Vector1::new(0.0));
    // Exactly a twin started at rest on the last measurement, observed there and advanced
    // with the same input; and the two stay identical.
    let mut twin = LowPowerEhgo::<f32, 1>::new(&LowPowerEhgoParams::binomial(1e3, 1e3)).unwrap();
    twin.reset_at_rest(&Vector1::new(2.0)).unwrap();
    twin.observe(&Vector1::new(2.0)).unwrap();
    twin.propagate_acceleration(&nu).unwrap();
    assert_eq!(o, twin);
    for y in [2.5, 1.0, -3.0] {
        assert_eq!(o.observe(&Vector1::new(y)), twin.observe(&Vector1::new(y)));
        o.propagate_acceleration(&Vector1::new(0.0)).unwrap();
        twin.propagate_acceleration(&Vector1::new(0.0)).unwrap();
        assert_eq!(o, twin);
    }
    // `reset_to` sets exactly the estimate it is given.
    let given = Estimate {
        rate: Vector1::new(0.75),
        disturbance: Vector1::new(-0.25),
    };
    o.reset_to(&Vector1::new(1.5), &given).unwrap();
    assert_eq!(o.estimate(), given);
    assert_eq!(o.observe(&Vector1::new(1.5)), Ok(given));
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
    // And it moves the estimate (a no-op `Ok(())` would not).
    let before = c2.estimate();
    c2.observe(&Vector2::new(2.0, -4.0)).unwrap();
    c2.propagate_acceleration(&Vector2::new(100.0, 100.0))
        .unwrap();
    assert_ne!(c2.observe(&Vector2::new(2.0, -4.0)).unwrap(), before);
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

/// A cascade nested to the left is the same block diagram as one nested to the right.
#[test]
fn left_and_right_nested_cascades_agree() {
    let st = |l: f64| {
        HighGainStage::<f64, 1>::new([l], [0.02], 1e-3, Discretization::MatchedPole).unwrap()
    };
    let mut right = Cascade::new(st(3.0), Cascade::new(st(2.0), st(1.0)));
    let mut left = Cascade::new(Cascade::new(st(3.0), st(2.0)), st(1.0));
    for k in 0..500 {
        let y = Vector1::new((k as f64 * 1e-3 * 4.0).sin());
        let (a2, (a3, a4)) = right.observe(&y).unwrap();
        let ((b2, b3), b4) = left.observe(&y).unwrap();
        assert_eq!((a2, a3, a4), (b2, b3, b4));
        right.propagate(&Vector1::new(0.3)).unwrap();
        left.propagate(&Vector1::new(0.3)).unwrap();
        assert_eq!(right.last_rate(), left.last_rate());
    }
    assert_ne!(left.last_rate(), Vector1::new(0.0));
}

/// The Jury test against the spectral radius of the forward-Euler error matrix, over a grid
/// of α (with α3 ≠ 1, so that `x³·α3` is exercised) and h/ε on both sides of the boundary.
#[test]
fn the_jury_test_agrees_with_the_spectral_radius() {
    let mut checked = (0, 0);
    for alpha in [
        [3.0, 3.0, 1.0],
        [6.0, 11.0, 6.0],
        [2.0, 5.0, 0.5],
        [1.5, 2.0, 2.5],
        [10.0, 3.0, 0.2],
        [1.0, 4.0, 3.9],
    ] {
        for i in 1..200 {
            let x = i as f64 * 0.01;
            let (eps, h) = (1.0, x);
            let [a1, a2, a3] = alpha;
            let l = [x * a1, x * x * a2 / h, x * x * x * a3 / (h * h)];
            // A_d − LC with A_d = [[1,h,0],[0,1,h],[0,0,1]] (Euler: no h²/2).
            let m = Matrix3::new(1.0 - l[0], h, 0.0, -l[1], 1.0, h, -l[2], 0.0, 1.0);
            // Spectral radius from ‖M^k‖^(1/k), k = 2^20, normalised at each squaring (so the
            // polynomial factor of repeated poles is negligible); skip a band around 1.
            let (mut p, mut log) = (m, 0.0_f64);
            for _ in 0..20 {
                p = p * p;
                let n = p.norm();
                log = 2.0 * log + n.ln();
                p /= n;
            }
            let radius = (log / f64::from(1u32 << 20)).exp();
            let result = discrete_gains(alpha, eps, h, Discretization::ForwardEuler);
            if radius < 0.9995 {
                assert!(
                    result.is_ok(),
                    "α {alpha:?} x {x} radius {radius}: {result:?}"
                );
                let g = result.unwrap();
                for j in 0..3 {
                    assert!(
                        (g[j] - l[j]).abs() <= 1e-12 * l[j].abs().max(1.0),
                        "α {alpha:?} x {x}: {g:?} vs {l:?}"
                    );
                }
                checked.0 += 1;
            } else if radius > 1.0005 {
                assert_eq!(
                    result,
                    Err(Error::UnstableDiscretization("epsilon")),
                    "α {alpha:?} x {x} radius {radius}"
                );
                checked.1 += 1;
            }
        }
    }
    assert!(checked.0 > 200 && checked.1 > 200, "{checked:?}");
}

/// The Hurwitz condition of `s³ + α1 s² + α2 s + α3` at its boundary `α1·α2 = α3`.
#[test]
fn hurwitz_threshold_is_exact() {
    let g = |alpha| discrete_gains(alpha, 0.02, 1e-3, Discretization::MatchedPole).err();
    assert_eq!(g([2.0, 2.0, 4.0]), Some(Error::NotHurwitz("alpha")));
    assert_eq!(g([2.0, 2.0, 3.999]), None);
    assert_eq!(g([0.0, 2.0, 0.0]), Some(Error::NotHurwitz("alpha")));
    assert_eq!(g([1.0, 2.0, 0.0]), Some(Error::NotHurwitz("alpha")));
    assert_eq!(g([-1.0, -2.0, 1.0]), Some(Error::NotHurwitz("alpha")));
}

/// Advisories switch exactly above `h·l/ε = 1` (and `oscillatory` only for forward Euler).
#[test]
fn advisory_thresholds() {
    let at = |x: f64, d| {
        HighGainStage::<f64, 1>::new([1.0], [1.0], x, d)
            .unwrap()
            .advisories()
    };
    for d in [Discretization::MatchedPole, Discretization::ForwardEuler] {
        assert!(at(1.0, d).is_clear(), "{d:?}");
        assert!(at(0.5, d).is_clear());
        let above = at(1.0 + 1e-9, d);
        assert!(above.finite_differencing);
        assert_eq!(above.oscillatory, d == Discretization::ForwardEuler);
        assert!(!above.is_clear());
    }
    let s = |h: f64| {
        StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(1.0, h))
            .unwrap()
            .advisories()
    };
    assert!(s(1.0).is_clear() && s(1.0 + 1e-9).finite_differencing && !s(1.0 + 1e-9).oscillatory);
    let l = |h: f64| {
        LowPowerEhgo::<f64, 1>::new(&LowPowerEhgoParams::binomial(1.0, h))
            .unwrap()
            .advisories()
    };
    assert!(l(1.0).is_clear() && l(1.0 + 1e-9).finite_differencing);
    let c = CascadedEhgo::<f64, 1>::new(&CascadedEhgoParams::uniform(1.0, 1.0, 1.0, 1.0 + 1e-9))
        .unwrap();
    assert!(c.advisories().finite_differencing);
}

/// The per-channel constructors set exactly the per-channel fields, and the rest as the
/// uniform constructors do.
#[test]
fn per_channel_constructors_set_each_channel() {
    let c = CascadedEhgoParams::per_channel([4.0, 3.0], [1.0, 2.0], [0.02, 0.05], 1e-3);
    let expected = CascadedEhgoParams {
        l1: [4.0, 3.0],
        l2: [1.0, 2.0],
        epsilon: [0.02, 0.05],
        ..CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3)
    };
    assert_eq!(c, expected);
    // Non-default α and gains, so that each field is seen to be set.
    let s = StandardEhgoParams::per_channel([6.0, 11.0, 6.0], [0.02, 0.05], 2e-3);
    let expected = StandardEhgoParams {
        alpha: [6.0, 11.0, 6.0],
        epsilon: [0.02, 0.05],
        ..StandardEhgoParams::binomial(0.02, 2e-3)
    };
    assert_eq!(s, expected);
    let l = LowPowerEhgoParams::per_channel([3.0, 2.5, 2.0, 0.4], [0.02, 0.04], 1e-3);
    let expected = LowPowerEhgoParams {
        gains: [3.0, 2.5, 2.0, 0.4],
        epsilon: [0.02, 0.04],
        ..LowPowerEhgoParams::binomial(0.02, 1e-3)
    };
    assert_eq!(l, expected);
    let f = FilteredCascadedEhgoParams::per_channel(c, [0.004, 0.008]);
    assert_eq!(f.filter_time_constant, [0.004, 0.008]);
    assert_eq!(f.cascaded, c);
    // Equal channels: the same observer as the uniform constructor.
    let uniform = CascadedEhgoParams::<2>::uniform(4.0, 1.0, 0.02, 1e-3);
    assert_eq!(
        CascadedEhgoParams::per_channel([4.0; 2], [1.0; 2], [0.02; 2], 1e-3),
        uniform
    );
}

/// `h·l/ε` so small that the stage coefficient underflows to zero is refused (the stage would
/// never move), not accepted as a frozen observer.
#[test]
fn a_stage_coefficient_that_underflows_is_refused() {
    let params = CascadedEhgoParams::<1>::uniform(1.0, 1.0, 1e300, 1e-300);
    assert_eq!(
        CascadedEhgo::<f64, 1>::new(&params).err(),
        Some(Error::NonPositive("h*l/epsilon"))
    );
}

/// `NominalInertia` (behind `InputGain::InverseOf` and sat-control's `NominalGain::Inertia`)
/// accepts a symmetric positive-definite, well-conditioned `M0` and refuses the rest by kind.
#[test]
fn a_nominal_inertia_is_symmetric_positive_definite_and_well_conditioned() {
    use ehgo::{MAX_CONDITION, NominalInertia};
    let good = [[0.02, 0.001, 0.0], [0.001, 0.03, 0.0], [0.0, 0.0, 0.04]];
    let m0 = NominalInertia::new(&good).unwrap();
    assert!((m0.matrix() * m0.inverse() - Matrix3::identity()).amax() < 1e-12);
    assert_eq!(m0.matrix()[(0, 1)], 0.001);
    let cases: [([[f64; 2]; 2], Error); 5] = [
        ([[f64::NAN, 0.0], [0.0, 1.0]], Error::NonFinite("M0")),
        ([[1.0, 1.0], [1.0, 1.0]], Error::Singular("M0")),
        // Condition number 2e12 ≥ MAX_CONDITION.
        (
            [[1.0, 0.0], [0.0, 0.5 / MAX_CONDITION]],
            Error::Singular("M0"),
        ),
        ([[1.0, 0.5], [0.0, 1.0]], Error::NotPositiveDefinite("M0")),
        ([[1.0, 0.0], [0.0, -1.0]], Error::NotPositiveDefinite("M0")),
    ];
    for (rows, error) in cases {
        assert_eq!(NominalInertia::new(&rows), Err(error), "{rows:?}");
        let params = CascadedEhgoParams::<2>::uniform(4.0, 1.0, 0.02, 1e-3)
            .with_input_gain(InputGain::InverseOf(rows));
        assert_eq!(
            CascadedEhgo::<f64, 2>::new(&params).err(),
            Some(error),
            "{rows:?}"
        );
    }
    // Just inside the condition limit, and asymmetry within 1e-9 of the largest entry.
    assert!(NominalInertia::new(&[[1.0, 0.0], [0.0, 2.0 / MAX_CONDITION]]).is_ok());
    assert!(NominalInertia::new(&[[1.0, 0.5], [0.5 + 0.5e-9, 1.0]]).is_ok());
    assert!(NominalInertia::new(&[[1.0, 0.5], [0.5 + 2e-9, 1.0]]).is_err());
}

/// The limited-gain-power observer's Hurwitz test uses the error polynomial's own `s²`
/// coefficient `k11·k21 + k12`: `(1, 1, 1, 1)` gives `s⁴ + 2s³ + 2s² + s + 1`, which fails
/// Routh–Hurwitz (`c3·c2·c1 = 4 < c1² + c3²·c0 = 5`), while `(2, 2, 2, ½)` is `(s + 1)⁴`.
#[test]
fn the_low_power_gains_are_checked_on_their_error_polynomial() {
    assert_eq!(
        ehgo::low_power_gains([1.0, 1.0, 1.0, 1.0], 0.02, 1e-3),
        Err(Error::NotHurwitz("gains"))
    );
    assert!(ehgo::low_power_gains([2.0, 2.0, 2.0, 0.5], 0.02, 1e-3).is_ok());
    // Near the boundary, with c1, c3 ≠ 1, 2 (so that no product equals a sum): gains
    // (2, 3, 1, k22) give c3 = 3, c2 = 5, c1 = 3, c0 = 3·k22, and c3·c2·c1 = 45 against
    // c1² + c3²·c0 = 9 + 27·k22: stable below k22 = 4/3, not at it (exactly 45 = 45) or above.
    let gains = |k22: f64| ehgo::low_power_gains([2.0, 3.0, 1.0, k22], 0.02, 1e-3);
    assert!(gains(1.25).is_ok());
    for k22 in [4.0 / 3.0, 1.4] {
        assert_eq!(gains(k22), Err(Error::NotHurwitz("gains")), "k22 = {k22}");
    }
    // Every gain must be positive: a zero one is refused before the polynomial is looked at.
    assert_eq!(
        ehgo::low_power_gains([2.0, 2.0, 2.0, 0.0], 0.02, 1e-3),
        Err(Error::NotHurwitz("gains"))
    );
}

/// The filtered cascade reports its cascade's advisories.
#[test]
fn the_filtered_cascade_reports_its_advisories() {
    // h·l1/ε = 1e-2·4/0.02 = 2 > 1: finite differencing.
    let params = FilteredCascadedEhgoParams::new(
        CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-2),
        0.005,
    );
    let observer = FilteredCascadedEhgo::<f64, 1>::new(&params).unwrap();
    assert!(
        observer.advisories().finite_differencing,
        "{:?}",
        observer.advisories()
    );
    let calm = FilteredCascadedEhgoParams::new(
        CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3),
        0.005,
    );
    assert!(
        FilteredCascadedEhgo::<f64, 1>::new(&calm)
            .unwrap()
            .advisories()
            .is_clear()
    );
}

/// The filter's own discretisation is advised on like a stage's: a time constant shorter
/// than the sample period (`h/τ_f = 2`) makes the filter a finite difference, and forward
/// Euler at `1 < h/τ_f < 2` rings, behind a cascade that is itself clear.
#[test]
fn the_filter_reports_its_own_advisories() {
    let (h, eps) = (1e-3, 0.02);
    let filtered = |tau: f64, d: Discretization| {
        let cascade = CascadedEhgoParams::<1>::uniform(4.0, 1.0, eps, h).with_discretization(d);
        assert!(
            CascadedEhgo::<f64, 1>::new(&cascade)
                .unwrap()
                .advisories()
                .is_clear()
        );
        FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(cascade, tau))
            .unwrap()
            .advisories()
    };
    let fast = filtered(0.5 * h, Discretization::MatchedPole);
    assert!(fast.finite_differencing && !fast.oscillatory, "{fast:?}");
    let ringing = filtered(h / 1.5, Discretization::ForwardEuler);
    assert!(
        ringing.finite_differencing && ringing.oscillatory,
        "{ringing:?}"
    );
    assert!(filtered(5.0 * h, Discretization::ForwardEuler).is_clear());
}

/// The measurement range shrinks with the stages' amplification `(1 + β/h)·c`, where a
/// forward-Euler stage that rings (`1 < β < 2`) has `c = β/(2 − β)`: at `β1 = 1.5` (c = 3)
/// against `β1 = 0.75` (c = 1), with the same stage 2, the ranges are in the ratio
/// `(1 + 1500)·3 / (1 + 750)`.
#[test]
fn a_ringing_stage_narrows_the_measurement_range_by_its_peak_gain() {
    let (h, eps) = (1e-3, 0.02);
    let range = |x1: f64| {
        let p = CascadedEhgoParams::<1>::uniform(x1 * eps / h, 0.5 * eps / h, eps, h)
            .with_discretization(Discretization::ForwardEuler);
        CascadedEhgo::<f64, 1>::new(&p)
            .unwrap()
            .input_range()
            .measurement
    };
    let ratio = range(0.75) / range(1.5);
    let expected = (1.0 + 1.5 / h) * 3.0 / (1.0 + 0.75 / h);
    assert!(
        (ratio / expected - 1.0).abs() < 1e-12,
        "{ratio} against {expected}"
    );
}

/// Every error says what went wrong, naming the parameter where it has one.
#[test]
fn errors_display_what_went_wrong() {
    let cases: [(Error, &str); 17] = [
        (Error::NonPositive("l1"), "`l1` must be strictly positive"),
        (Error::NonFinite("epsilon"), "`epsilon` must be finite"),
        (Error::Zero("b0"), "`b0` must be non-zero"),
        (Error::Singular("M0"), "`M0` is singular"),
        (
            Error::NotPositiveDefinite("M0"),
            "`M0` is not symmetric positive definite",
        ),
        (
            Error::UnstableStage {
                gain: "l2",
                channel: 1,
                step: 2.5,
            },
            "forward Euler is unstable for `l2` on channel 1: its step h·l/ε is 2.5",
        ),
        (
            Error::UnstableDiscretization("epsilon"),
            "`epsilon`: a pole of the discretised observer lies on or outside the unit circle",
        ),
        (Error::NotHurwitz("alpha"), "`alpha` is not Hurwitz"),
        (
            Error::GainRatioTooLarge {
                channel: 2,
                product: 2.25,
            },
            "on channel 2, `max_gain_ratio`·β2 is 2.25",
        ),
        (Error::NonFiniteMeasurement, "measurement is not finite"),
        (Error::NonFiniteInput, "input is not finite"),
        (Error::Overflow, "overflow"),
        (Error::MeasurementOutOfRange, "measurement beyond"),
        (Error::InputOutOfRange, "beyond the observer's stated range"),
        (Error::EstimateOutOfRange, "reset refused"),
        (Error::Restarted, "restarted at rest"),
        (Error::NoChannels, "at least one channel"),
    ];
    for (error, words) in cases {
        let text = error.to_string();
        assert!(text.contains(words), "{error:?}: {text}");
    }
}

/// `NominalInertia`'s two tolerances at their exact edges. Symmetry within `1e-9·max|M0|`,
/// inclusive: with `max|M0| = 4` an asymmetry of exactly `4e-9` (4·fl(1e-9), exact) is
/// accepted, twice that refused. Condition number below `MAX_CONDITION`, exclusive:
/// `diag(1e12, 1)` has ‖M0‖∞·‖M0⁻¹‖∞ = 1e12·1 exactly and is refused, `diag(5e11, 1)` is not.
#[test]
fn the_nominal_inertia_tolerances_hold_at_their_exact_edges() {
    use ehgo::{MAX_CONDITION, NominalInertia};
    assert!(NominalInertia::new(&[[4.0, 4e-9], [0.0, 4.0]]).is_ok());
    assert_eq!(
        NominalInertia::new(&[[4.0, 8e-9], [0.0, 4.0]]),
        Err(Error::NotPositiveDefinite("M0"))
    );
    assert_eq!(
        NominalInertia::new(&[[MAX_CONDITION, 0.0], [0.0, 1.0]]),
        Err(Error::Singular("M0"))
    );
    assert!(NominalInertia::new(&[[0.5 * MAX_CONDITION, 0.0], [0.0, 1.0]]).is_ok());
    // The product of the two norms, not their sum: diag(2e6, 1e-6) has norms 2e6 and 1e6.
    assert_eq!(
        NominalInertia::new(&[[2e6, 0.0], [0.0, 1e-6]]),
        Err(Error::Singular("M0"))
    );
}

/// The first measurement of a new observer starts it at rest there: forgetting
/// `reset_at_rest` used to spike by `(β1/h)·y0` (≈ 3 900 m/s at |y| = 80). Until the first
/// propagation a second measurement replaces the first the same way; an explicit reset is
/// kept as the rest point.
fn first_measurement_starts_at_rest<O>(fresh: O)
where
    O: Observer<
            Measurement = Vector1<f64>,
            Input = Vector1<f64>,
            Estimate = Estimate<f64, 1>,
            Error = Error,
        > + Copy
        + PartialEq
        + core::fmt::Debug,
{
    let y0 = Vector1::new(80.0);
    let mut o = fresh;
    assert_eq!(o.observe(&y0), Ok(Estimate::zero()));
    // A replacement before any propagation primes again, at its own value.
    let y1 = Vector1::new(80.3);
    assert_eq!(o.observe(&y1), Ok(Estimate::zero()));
    // Exactly a twin reset at rest on the measurement by hand, from the first propagation on.
    let mut twin = fresh;
    twin.reset_at_rest(&y1).unwrap();
    assert_eq!(twin.observe(&y1), Ok(Estimate::zero()));
    for k in 1..=20 {
        o.propagate(&Vector1::new(0.5)).unwrap();
        twin.propagate(&Vector1::new(0.5)).unwrap();
        assert_eq!(o, twin, "step {k}");
        let y = Vector1::new(80.3 + 1e-3 * f64::from(k));
        assert_eq!(o.observe(&y), twin.observe(&y));
    }
    // After a propagation, a second observation replaces the sample (no priming).
    let before = o;
    let e1 = o.observe(&Vector1::new(90.0)).unwrap();
    assert_ne!(e1, Estimate::zero());
    let mut again = before;
    assert_eq!(again.observe(&Vector1::new(90.0)), Ok(e1));
    // An explicit reset is the rest point: the first measurement after it is a step.
    let mut reset = fresh;
    reset.reset_at_rest(&Vector1::new(5.0)).unwrap();
    let mut step = Estimate::zero();
    for _ in 0..3 {
        reset.observe(&y0).unwrap();
        reset.propagate(&Vector1::new(0.0)).unwrap();
        step = reset.estimate();
    }
    assert!(step.rate[0] > 10.0, "{step:?}");
    // A refused first measurement primes nothing.
    let mut refused = fresh;
    assert_eq!(
        refused.observe(&Vector1::new(f64::NAN)),
        Err(Error::NonFiniteMeasurement)
    );
    assert_eq!(refused, fresh);
}

#[test]
fn every_observer_starts_on_its_first_measurement() {
    let cascaded = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
    first_measurement_starts_at_rest(CascadedEhgo::<f64, 1>::new(&cascaded).unwrap());
    first_measurement_starts_at_rest(
        FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(cascaded, 0.005))
            .unwrap(),
    );
    first_measurement_starts_at_rest(
        StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3)).unwrap(),
    );
    first_measurement_starts_at_rest(
        LowPowerEhgo::<f64, 1>::new(&LowPowerEhgoParams::binomial(0.02, 1e-3)).unwrap(),
    );
}
