//! The output-feedback loop's self-reset, driven by a scripted observer: it restarts the
//! observer after exactly `SELF_RESET_AFTER` refused in-range measurements in a row, and as
//! soon as either estimate (rate or disturbance) leaves the law's estimate limit.

use super::Scripted;
use nalgebra::SVector;
use sat_control::{
    Controller, LawParams, OutputFeedbackLoop, Reference, SELF_RESET_AFTER, SaturatedLaw,
    SmoothSat, Status,
};

/// `kp = 4`, `kd = 2`, `B = 8`, `m0 = 1`: the estimate limit is `1e4·B/m0 = 8e4`.
fn control() -> OutputFeedbackLoop<Scripted, f64, 1> {
    let law = SaturatedLaw::new(
        &LawParams::<1>::uniform(4.0, 2.0, 8.0, 1.0),
        SmoothSat::new(0.5).unwrap(),
    )
    .unwrap();
    OutputFeedbackLoop::new(Scripted::default(), law)
}

fn y(v: f64) -> SVector<f64, 1> {
    SVector::repeat(v)
}

/// The first `SELF_RESET_AFTER − 1` refusals hold the command; the next one restarts the
/// observer and computes a fresh command on the healed estimate (`u = −m0·kp·y = −0.5` for
/// `y = 0.125`, unsaturated), reported as `ObserverReset`.
#[test]
fn self_reset_comes_after_exactly_the_stated_number_of_refusals() {
    let mut control = control();
    let r = Reference::zero();
    let first = control.tick(&y(0.125), &r);
    assert_eq!((first.u[0], first.status), (-0.5, Status::Ok));
    assert_eq!(
        control.observer().resets,
        1,
        "the first tick starts at rest"
    );
    control.observer_mut().refuses = true;
    for _ in 1..SELF_RESET_AFTER {
        let held = control.tick(&y(0.25), &r);
        assert_eq!(
            (held.u[0], held.status),
            (-0.5, Status::HeldMeasurementRejected)
        );
        assert_eq!(control.observer().resets, 1);
    }
    let fresh = control.tick(&y(0.125), &r);
    assert_eq!((fresh.u[0], fresh.status), (-0.5, Status::ObserverReset));
    assert_eq!(control.observer().resets, 2);
    // The count starts again: one refusal now only holds.
    control.observer_mut().refuses = true;
    let held = control.tick(&y(0.25), &r);
    assert_eq!(held.status, Status::HeldMeasurementRejected);
}

/// An estimate is implausible when **either** its rate or its disturbance exceeds the
/// limit `8e4`: each alone restarts the observer (fresh command from rest,
/// `u = −kp·y = −0.5`), while both at the limit are used as they are
/// (`a_c = −4·0.125 − 2·8e4 − 8e4`, far beyond `B`: `u = −B(1 + h_s) = −12`, `Saturated`).
#[test]
fn either_estimate_beyond_its_limit_restarts_the_observer() {
    let r = Reference::zero();
    for (rate, disturbance) in [(2e5, 0.0), (0.0, 2e5), (-2e5, 0.0), (0.0, -2e5)] {
        let mut control = control();
        control.tick(&y(0.0), &r);
        control.observer_mut().rate = rate;
        control.observer_mut().disturbance = disturbance;
        let cmd = control.tick(&y(0.125), &r);
        assert_eq!(
            (cmd.u[0], cmd.status),
            (-0.5, Status::ObserverReset),
            "rate {rate}, disturbance {disturbance}"
        );
    }
    let mut control = control();
    Controller::reset(&mut control, &y(0.0)).unwrap();
    control.observer_mut().rate = 8e4;
    control.observer_mut().disturbance = 8e4;
    let cmd = control.tick(&y(0.125), &r);
    assert_eq!((cmd.u[0], cmd.status), (-12.0, Status::Saturated));
}
