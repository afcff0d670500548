//! The output-feedback loop has one known acceleration, the law's; a refused observer
//! propagation is reported; the law's coefficients are checked in the loop's scalar; the
//! loop's limit is the smaller of its law's and its observer's.

use crate::common;
use test_support::edited;

use common::{Scalar, step, to};
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, ChannelObserver, InputGain, Observer, StandardEhgo,
    StandardEhgoParams,
};
use nalgebra::Vector3;
use sat_control::{
    Controller, Error, HardClamp, LawParams, NominalGain, OutputFeedbackLoop, Reference,
    SaturatedLaw, SmoothSat, Status,
};

const G: f64 = 9.81;
const M: f64 = 1.5;
const H: f64 = 1e-3;

fn hover_law<T: Scalar>() -> SaturatedLaw<T, 3> {
    let mut p = LawParams::<3>::uniform(9.0, 6.0, 10.0, M).with_known_acceleration([0.0, 0.0, -G]);
    p.bound = [10.0, 10.0, 1.3 * M * G + 10.0];
    SaturatedLaw::new(&p, SmoothSat::new(0.5).unwrap()).unwrap()
}

/// Hovers a point mass under gravity (`ẍ = u/m − g ẑ`) from an offset; returns the final
/// position.
fn hover<T: Scalar, O: ehgo::ChannelObserver<T, 3>>(
    mut control: OutputFeedbackLoop<O, T, 3>,
) -> [f64; 3] {
    let mut x = [[0.2, 0.0], [-0.1, 0.0], [0.3, 0.0]];
    for _ in 0..(8.0 / H) as usize {
        let y = Vector3::new(to::<T>(x[0][0]), to(x[1][0]), to(x[2][0]));
        let cmd = control.tick(&y, &Reference::zero());
        assert!(cmd.status.is_fresh());
        for (axis, state) in x.iter_mut().enumerate() {
            let u: f64 = cmd.u[axis].into();
            let gravity = if axis == 2 { -G } else { 0.0 };
            step(state, u / M + gravity, H);
        }
    }
    [x[0][0], x[1][0], x[2][0]]
}

/// An observer built **without** κ inside a loop whose law has κ = −g on z hovers with zero
/// steady error: `new` hands the law's κ to the observer. (Otherwise the observer's `x̂3`
/// would absorb −g as well and the law would cancel gravity twice: a steady offset g/kp ≈
/// 1.1 m.)
fn loop_has_one_known_acceleration<T: Scalar>() {
    let gain = InputGain::NominalMass([M; 3]);
    let cascaded = CascadedEhgo::<T, 3>::new(
        &CascadedEhgoParams::uniform(4.0, 1.0, 0.02, H).with_input_gain(gain),
    )
    .unwrap();
    let standard =
        StandardEhgo::<T, 3>::new(&StandardEhgoParams::binomial(0.02, H).with_input_gain(gain))
            .unwrap();
    let law = hover_law::<T>();
    assert_eq!(
        law.known_acceleration(),
        Vector3::new(T::zero(), T::zero(), to(-G))
    );
    let a = hover(OutputFeedbackLoop::new(cascaded, law));
    let b = hover(OutputFeedbackLoop::try_new(standard, law).unwrap());
    for x in [a, b] {
        assert!(x.iter().all(|v| v.abs() < 1e-3), "steady error {x:?}");
    }
    // The observer's own κ is replaced, not added to: one built with the wrong κ also hovers.
    let mut wrong = cascaded;
    wrong
        .set_known_acceleration(&Vector3::new(to(1.0), to(2.0), to(3.0)))
        .unwrap();
    let c = hover(OutputFeedbackLoop::new(wrong, law));
    assert!(c.iter().all(|v| v.abs() < 1e-3), "steady error {c:?}");
}
for_f32_f64!(loop_has_one_known_acceleration);

/// A finite applied input so large that the observer's state would overflow is refused by
/// the observer at the next tick; the loop reports it instead of dropping it silently, and
/// the following tick is normal again.
#[test]
fn refused_propagation_is_reported() {
    // f32, m0 = 0.1: ν = u/m0 overflows for u = 3e38.
    let law = SaturatedLaw::<f32, 3>::new(
        &LawParams::uniform(6.0, 5.0, 2.0, 0.1),
        SmoothSat::new(0.5).unwrap(),
    )
    .unwrap();
    let observer = CascadedEhgo::<f32, 3>::new(
        &CascadedEhgoParams::uniform(4.0, 1.0, 0.02, H)
            .with_input_gain(InputGain::NominalMass([0.1; 3])),
    )
    .unwrap();
    let mut control = OutputFeedbackLoop::new(observer, law);
    let y = Vector3::new(0.1_f32, 0.0, -0.1);
    for _ in 0..10 {
        assert!(control.tick(&y, &Reference::zero()).status.is_fresh());
    }
    // A report beyond 10·B is refused at the door (not passed on to the observer, whose
    // refusal to propagate it would be `Status::ObserverRejectedInput`).
    assert_eq!(control.applied_limit(), Vector3::repeat(20.0_f32));
    assert_eq!(
        Controller::report_applied(&mut control, &Vector3::new(3e38_f32, 0.0, 0.0)),
        Err(Error::InputOutOfRange("applied"))
    );
    assert_eq!(
        Controller::report_applied(&mut control, &Vector3::new(20.5_f32, 0.0, 0.0)),
        Err(Error::InputOutOfRange("applied"))
    );
    // The refused report left the command as the applied input: the loop goes on fresh.
    let cmd = control.tick(&y, &Reference::zero());
    assert!(matches!(cmd.status, Status::Ok | Status::Saturated));
    assert!(cmd.u.iter().all(|u| u.is_finite() && u.abs() <= 3.0));
    // A report at the limit is accepted.
    Controller::report_applied(&mut control, &Vector3::new(20.0_f32, 0.0, 0.0)).unwrap();
    let next = control.tick(&y, &Reference::zero());
    assert!(next.status.is_fresh());
}

/// Law coefficients valid in `f64` but not representable in `f32` are typed errors.
#[test]
fn law_coefficients_are_checked_after_conversion() {
    let ok = LawParams::<3>::uniform(6.0, 5.0, 6.0, 1.0);
    let f32_only = |p: LawParams<3>, e: Error| {
        assert!(
            SaturatedLaw::<f64, 3, HardClamp>::new(&p, HardClamp).is_ok(),
            "{p:?}"
        );
        assert_eq!(
            SaturatedLaw::<f32, 3, HardClamp>::new(&p, HardClamp).err(),
            Some(e)
        );
    };
    // m0/B = 1e-40 is subnormal in f32: every command would be ~0.
    f32_only(
        ok.with_nominal_gain(NominalGain::Mass([1.0, 1e-40, 1.0])),
        Error::OutOfRange("m0/bound"),
    );
    // B = 1e-40: m0/B overflows f32 (and B itself is subnormal).
    f32_only(
        edited(ok, |p| p.bound = [6.0, 6.0, 1e-40]),
        Error::OutOfRange("bound"),
    );
    f32_only(
        edited(ok.with_nominal_gain(NominalGain::Mass([1e35; 3])), |p| {
            p.bound = [1e-5; 3]
        }),
        Error::OutOfRange("m0/bound"),
    );
    f32_only(
        edited(ok, |p| p.bound = [1e39, 6.0, 6.0]),
        Error::OutOfRange("bound"),
    );
    f32_only(edited(ok, |p| p.kp = [1e39; 3]), Error::OutOfRange("kp"));
    f32_only(edited(ok, |p| p.kd = [1e-50; 3]), Error::OutOfRange("kd"));
    f32_only(
        ok.with_known_acceleration([0.0, 0.0, -1e39]),
        Error::OutOfRange("known_acceleration"),
    );
    let tiny = [[1e-41, 0.0, 0.0], [0.0, 1e-41, 0.0], [0.0, 0.0, 1e-41]];
    f32_only(
        ok.with_nominal_gain(NominalGain::Inertia(tiny)),
        Error::OutOfRange("M0/bound"),
    );
    let huge = [[1e40, 0.0, 0.0], [0.0, 1e40, 0.0], [0.0, 0.0, 1e40]];
    f32_only(
        ok.with_nominal_gain(NominalGain::Inertia(huge)),
        Error::OutOfRange("M0/bound"),
    );
}

/// An observer that restarts itself once (as `ehgo`'s observers do when their state becomes
/// unusable: the call succeeds at rest on the measurement and the restart count goes up) is
/// carried on by the loop in the same tick, observed once, and reported as `ObserverReset`.
#[test]
fn an_observer_that_restarts_itself_is_carried_on_in_the_same_tick() {
    use super::Scripted;
    use nalgebra::SVector;
    use sat_control::{LawParams, OutputFeedbackLoop, Reference, SaturatedLaw, SmoothSat, Status};

    let law = SaturatedLaw::new(
        &LawParams::<1>::uniform(4.0, 4.0, 10.0, 1.0),
        SmoothSat::new(0.5).expect("h_s"),
    )
    .expect("law");
    let mut control = OutputFeedbackLoop::new(Scripted::default(), law);
    let reference = Reference::hold(SVector::repeat(0.0));
    let first = control.tick(&SVector::repeat(0.1), &reference);
    assert!(first.status.is_fresh(), "{first:?}");
    control.observer_mut().restarts_next = true;
    let observed = control.observer().observed;
    let restarted = control.tick(&SVector::repeat(0.2), &reference);
    assert_eq!(restarted.status, Status::ObserverReset, "{restarted:?}");
    assert_eq!(control.observer().observed, observed + 1, "observed once");
    assert!(restarted.u[0] < 0.0 && restarted.u.iter().all(|u| u.is_finite()));
    let next = control.tick(&SVector::repeat(0.2), &reference);
    assert!(
        next.status.is_fresh() && next.status != Status::ObserverReset,
        "{next:?}"
    );
}

/// The loop states the smaller of its law's and its observer's limits: with the cascaded
/// EHGO in `f64` the observer's range (≈ 1.2·10²⁹⁵) is far below the law's (≈ 3.9·10³⁰⁴), so
/// a measurement between the two is held by the loop and refused by `reset` with the loop's
/// own error, and the observer never sees it.
#[test]
fn the_loop_limit_is_the_smaller_of_law_and_observer() {
    let observer = CascadedEhgo::<f64, 3>::new(
        &CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3)
            .with_input_gain(InputGain::NominalMass([M; 3])),
    )
    .unwrap();
    let range = observer.input_range().measurement;
    let law = hover_law::<f64>();
    let law_limit = law.input_limit();
    assert!(range < law_limit * 1e-6, "{range} vs {law_limit}");
    let mut control = OutputFeedbackLoop::new(observer, law);
    assert_eq!(control.input_limit(), range);
    let between = Vector3::repeat(range.sqrt() * law_limit.sqrt());
    assert_eq!(
        control.reset(&between),
        Err(Error::InputOutOfRange("measurement"))
    );
    let first = control.tick(&Vector3::repeat(0.1), &Reference::zero());
    assert!(first.status.is_fresh(), "{first:?}");
    let estimate = control.estimate();
    let held = control.tick(&between, &Reference::zero());
    assert_eq!(held.status, Status::HeldMeasurementRejected);
    assert_eq!(held.u, first.u);
    // The observer coasted over the held sample; it never observed the absurd one.
    assert!(
        control.estimate().rate.iter().all(|v| v.abs() < 1e3),
        "{estimate:?}"
    );
    assert_eq!(control.observer().restarts(), 0);
}
