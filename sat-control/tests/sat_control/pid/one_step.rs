//! The PID law one update at a time, with exact expected values: the request
//! `kp·e + I + kd·(ṙ − ẏ_f) + bias + ff·r̈`, its status, and one step of each anti-windup
//! scheme on either side of the limits.
//!
//! Every number is a small binary fraction, so `f32` and `f64` compute them exactly.

use crate::common;

use common::{Scalar, to};
use nalgebra::{SVector, Vector1};
use sat_control::{AntiWindup, ControlOutput, Pid, PidParams, Reference, Status};

fn v1<T: Scalar>(v: f64) -> SVector<T, 1> {
    Vector1::new(to(v))
}

/// `kp = 4`, `ki = 1`, no derivative, limits `±1`, `h = 0.5 s`.
fn params(anti_windup: AntiWindup) -> PidParams<1> {
    PidParams::uniform(4.0, 1.0, 0.0, 1.0, 0.5).with_anti_windup(anti_windup)
}

/// Two updates at `y = 0` with the set-point `error` (the first has no integration), the
/// second with `second_error`; returns both commands and the integral after the second.
fn two_steps<T: Scalar>(
    p: &PidParams<1>,
    error: f64,
    second_error: f64,
    report: Option<f64>,
) -> (ControlOutput<T, 1>, ControlOutput<T, 1>, f64) {
    let mut pid = Pid::<T, 1>::new(p).unwrap();
    let y = v1::<T>(0.0);
    let first = pid.update(&y, &Reference::hold(v1(error)), to(0.5));
    assert_eq!(
        pid.integral(),
        v1(0.0),
        "the first update does not integrate"
    );
    if let Some(applied) = report {
        pid.report_applied(&v1(applied)).unwrap();
    }
    let second = pid.update(&y, &Reference::hold(v1(second_error)), to(0.5));
    (first, second, pid.integral()[0].into())
}

/// The integral after [`two_steps`].
fn integral_after<T: Scalar>(
    p: &PidParams<1>,
    error: f64,
    second_error: f64,
    report: Option<f64>,
) -> f64 {
    two_steps::<T>(p, error, second_error, report).2
}

/// Conditional integration blocks only the increments that push a limited output further:
/// - `e = 0.5`: request `kp·e = 2`, output 1 (limited high); the next increment
///   `ki·e·h = 0.25 > 0` is blocked, the integral stays 0;
/// - `e = −0.5`: request −2, output −1 (limited low); the increment −0.25 is blocked;
/// - limited high, then `e = −0.5`: the increment −0.25 unwinds and is taken;
/// - limited low, then `e = 0.5`: the increment 0.25 is taken;
/// - `e = 0.125`: request 0.5 (not limited), the increment 0.0625 is taken.
fn conditional_integration_blocks_only_the_limited_direction<T: Scalar>() {
    let p = params(AntiWindup::ConditionalIntegration);
    let (first, second, i) = two_steps::<T>(&p, 0.5, 0.5, None);
    assert_eq!((first.u, first.status), (v1(1.0), Status::Saturated));
    assert_eq!((second.u, second.status), (v1(1.0), Status::Saturated));
    assert_eq!(i, 0.0, "pushes up while limited high");

    let (first, second, i) = two_steps::<T>(&p, -0.5, -0.5, None);
    assert_eq!((first.u, first.status), (v1(-1.0), Status::Saturated));
    assert_eq!((second.u, second.status), (v1(-1.0), Status::Saturated));
    assert_eq!(i, 0.0, "pushes down while limited low");

    let (_, second, i) = two_steps::<T>(&p, 0.5, -0.5, None);
    assert_eq!(i, -0.25, "pushes down while limited high");
    // Request 4·(−0.5) − 0.25 = −2.25: limited low.
    assert_eq!((second.u, second.status), (v1(-1.0), Status::Saturated));

    assert_eq!(
        integral_after::<T>(&p, -0.5, 0.5, None),
        0.25,
        "pushes up while limited low"
    );

    let (first, second, i) = two_steps::<T>(&p, 0.125, 0.125, None);
    assert_eq!((first.u, first.status), (v1(0.5), Status::Ok));
    assert_eq!(i, 0.0625);
    // Request 4·0.125 + 0.0625.
    assert_eq!((second.u, second.status), (v1(0.5625), Status::Ok));
}
for_f32_f64!(conditional_integration_blocks_only_the_limited_direction);

/// Conditional integration judges the reported applied output: with limits `±10` the
/// request 2 is delivered by the PID, but the actuator reports 1 (clipped high), so the
/// increment 0.25 is blocked; a report of 3 (above the request: limited low for the PID's
/// purpose) lets the same increment through.
fn conditional_integration_follows_the_report<T: Scalar>() {
    let p = params(AntiWindup::ConditionalIntegration).with_limits([-10.0], [10.0]);
    let (first, _, i) = two_steps::<T>(&p, 0.5, 0.5, Some(1.0));
    assert_eq!((first.u, first.status), (v1(2.0), Status::Ok));
    assert_eq!(i, 0.0);
    assert_eq!(integral_after::<T>(&p, 0.5, 0.5, Some(3.0)), 0.25);
    // And on the low side: request −2 reported as −1 (clipped low) blocks −0.25.
    assert_eq!(integral_after::<T>(&p, -0.5, -0.5, Some(-1.0)), 0.0);
}
for_f32_f64!(conditional_integration_follows_the_report);

/// One back-calculation step, `I ← I + ki·e·h + (u_applied − u_requested)·h/(T_t + h)`, with
/// `T_t = h = 0.5` (gain 1/2):
/// - `e = 0.5`: requested 2, applied 1: `0 + 0.25 + (1 − 2)/2 = −0.25`, next request
///   `2 − 0.25 = 1.75`, still limited;
/// - `e = −0.5`: requested −2, applied −1: `−0.25 + (−1 + 2)/2 = 0.25`;
/// - the same with limits `±10` and a report of 1 after the request 2: −0.25 again;
/// - not limited (`e = 0.125`): no correction, `ki·e·h = 0.0625`.
fn back_calculation_step_is_exact<T: Scalar>() {
    let p = params(AntiWindup::BackCalculation { tracking_time: 0.5 });
    let (_, second, i) = two_steps::<T>(&p, 0.5, 0.5, None);
    assert_eq!(i, -0.25);
    assert_eq!((second.u, second.status), (v1(1.0), Status::Saturated));
    let (_, second, i) = two_steps::<T>(&p, -0.5, -0.5, None);
    assert_eq!(i, 0.25);
    assert_eq!((second.u, second.status), (v1(-1.0), Status::Saturated));
    let wide = p.with_limits([-10.0], [10.0]);
    let (_, second, i) = two_steps::<T>(&wide, 0.5, 0.5, Some(1.0));
    assert_eq!(i, -0.25);
    assert_eq!((second.u, second.status), (v1(1.75), Status::Ok));
    assert_eq!(integral_after::<T>(&p, 0.125, 0.125, None), 0.0625);
    // T_t = 1.5, h = 0.5: gain h/(T_t + h) = 1/4: 0.25 + (1 − 2)/4 = 0.
    let slow = params(AntiWindup::BackCalculation { tracking_time: 1.5 });
    assert_eq!(integral_after::<T>(&slow, 0.5, 0.5, None), 0.0);
}
for_f32_f64!(back_calculation_step_is_exact);

/// Both schemes: the conditional block removes `ki·e·h`, the back-calculation term remains:
/// `0 + (1 − 2)/2 = −0.5` high, `+0.5` low.
fn both_schemes_step_is_exact<T: Scalar>() {
    let p = params(AntiWindup::Both { tracking_time: 0.5 });
    assert_eq!(integral_after::<T>(&p, 0.5, 0.5, None), -0.5);
    assert_eq!(integral_after::<T>(&p, -0.5, -0.5, None), 0.5);
}
for_f32_f64!(both_schemes_step_is_exact);

/// The request is the documented sum, each term with its own sign: `kp = 4`, `e = 0.0625`
/// (0.25), `kd = 0.5` with `ṙ = 0.25` and no measured rate on the first update (0.125),
/// `bias = 0.25`, `ff = 2` with `r̈ = 0.0625` (0.125): `u = 0.25 + 0.125 + 0.25 + 0.125 =
/// 0.75`, inside the limits (`Ok`). Then `y` moves by 0.0625 in `h = 0.5` (`ẏ = 0.125`,
/// unfiltered) with the same reference: `e = 0`, so `I = 0 + ki·0·h = 0`, the rate term is
/// `kd·(0.25 − 0.125) = 0.0625`, and `u = 0 + 0 + 0.0625 + 0.25 + 0.125 = 0.4375`.
fn request_is_the_documented_sum<T: Scalar>() {
    let p = PidParams::uniform(4.0, 1.0, 0.5, 1.0, 0.5)
        .with_bias([0.25])
        .with_feed_forward([2.0]);
    let mut pid = Pid::<T, 1>::new(&p).unwrap();
    let r = Reference::new(v1(0.0625), v1(0.25), v1(0.0625));
    let cmd = pid.update(&v1(0.0), &r, to(0.5));
    assert_eq!((cmd.u, cmd.status), (v1(0.75), Status::Ok));
    let cmd = pid.update(&v1(0.0625), &r, to(0.5));
    assert_eq!(pid.measurement_rate(), v1(0.125));
    assert_eq!(pid.integral(), v1(0.0));
    assert_eq!((cmd.u, cmd.status), (v1(0.4375), Status::Ok));
    // A negative reference velocity and acceleration: kd·(−0.25 − 0) + ff·(−0.0625) + bias
    // with e = 0 on a fresh PID: −0.125 − 0.125 + 0.25 = 0.
    let mut pid = Pid::<T, 1>::new(&p).unwrap();
    let r = Reference::new(v1(0.0), v1(-0.25), v1(-0.0625));
    let cmd = pid.update(&v1(0.0), &r, to(0.5));
    assert_eq!((cmd.u, cmd.status), (v1(0.0), Status::Ok));
}
for_f32_f64!(request_is_the_documented_sum);

/// A request exactly at a limit is delivered as it is (`Ok`); just beyond it is `Saturated`.
/// `kp = 4`: `e = 0.25` requests 1.0 = `output_max`, `e = −0.25` requests −1.0, `e = 0.375`
/// requests 1.5.
fn request_at_the_limit_is_ok<T: Scalar>() {
    let p = params(AntiWindup::ConditionalIntegration);
    for (error, u, status) in [
        (0.25, 1.0, Status::Ok),
        (-0.25, -1.0, Status::Ok),
        (0.375, 1.0, Status::Saturated),
        (-0.375, -1.0, Status::Saturated),
    ] {
        let mut pid = Pid::<T, 1>::new(&p).unwrap();
        let cmd = pid.update(&v1(0.0), &Reference::hold(v1(error)), to(0.5));
        assert_eq!((cmd.u, cmd.status), (v1(u), status), "e = {error}");
        assert_eq!(pid.output(), v1(u));
    }
}
for_f32_f64!(request_at_the_limit_is_ok);
