//! The PID's stated ranges against their documented formula: `input_limit = T::MAX/1024 /
//! max(1/dt_min, kp, ki·dt_max, 1.5·kd/dt_min, |ff|/2)` and `[dt_min, dt_max] = [h·ε, h/ε]`,
//! with each term of the maximum dominating in turn, and the refusals at their boundaries.

use crate::common;

use common::Scalar;
use sat_control::{Error, Pid, PidParams};

/// `T::MAX` and the machine epsilon of `T` (the gap between 1 and the next value), in `f64`.
fn limits<T: Scalar>() -> (f64, f64) {
    let max: f64 = T::max_value().unwrap().into();
    // Halve until 1 + e/2 rounds to 1: e is then the gap above 1.
    let mut e = T::one();
    while T::one() + e / (T::one() + T::one()) > T::one() {
        e /= T::one() + T::one();
    }
    (max, e.into())
}

/// `|got − expected| ≤ 4 ulp of T` relative to `expected`.
fn assert_close<T: Scalar>(got: T, expected: f64, what: &str) {
    let (_, eps) = limits::<T>();
    let got: f64 = got.into();
    assert!(
        (got - expected).abs() <= 4.0 * eps * expected.abs(),
        "{what}: {got:e}, expected {expected:e}"
    );
}

/// The gains with output limits `±T::MAX/2048`, wide enough that the input limit (not the
/// gain bound `kp·ε ≤ span`) is what the largest gains here meet.
fn gains<T: Scalar>(kp: f64, ki: f64, kd: f64, feed_forward: f64, h: f64) -> PidParams<1> {
    let (t_max, _) = limits::<T>();
    PidParams::uniform(kp, ki, kd, t_max / 2048.0, h).with_feed_forward([feed_forward])
}

/// Each term of the maximum in turn, at `h = 1 ms`. In both types `1/dt_min = 1/(h·ε)` is
/// the largest term for unit gains (`4.5e18` in `f64`, `8.4e9` in `f32`); the other terms
/// overtake it at `kp > 1/(h·ε)`, `ki > 1/h²` (`ki·h/ε > 1/(h·ε)`), `kd > 2/3`, `|ff| > 2/(h·ε)`,
/// so `kp = 1e20`, `ki = 1e8`, `kd = 10`, `ff = −1e20` each dominate in both types, by a
/// factor of at least 3.
fn input_limit_follows_the_dominant_term<T: Scalar>() {
    let (t_max, eps) = limits::<T>();
    let h = 1e-3;
    let m = t_max / 1024.0;
    let cases = [
        // (kp, ki, kd, ff, the dominant term of the maximum)
        (1.0, 0.0, 0.0, 0.0, 1.0 / (h * eps)),
        (1e20, 0.0, 0.0, 0.0, 1e20),
        (1.0, 1e8, 0.0, 0.0, 1e8 * h / eps),
        (1.0, 0.0, 10.0, 0.0, 15.0 / (h * eps)),
        (1.0, 0.0, 0.0, -1e20, 5e19),
    ];
    for (kp, ki, kd, ff, worst) in cases {
        let pid = Pid::<T, 1>::new(&gains::<T>(kp, ki, kd, ff, h)).unwrap();
        assert_close(
            pid.input_limit(),
            m / worst,
            &format!("input_limit for kp {kp}, ki {ki}, kd {kd}, ff {ff}"),
        );
        let (lo, hi) = pid.time_step_range();
        assert_close(lo, h * eps, "dt_min");
        assert_close(hi, h / eps, "dt_max");
    }
}
for_f32_f64!(input_limit_follows_the_dominant_term);

/// `set_gains` derives the ranges again from the new gains (the same formula).
fn set_gains_rederives_the_input_limit<T: Scalar>() {
    let (t_max, eps) = limits::<T>();
    let h = 1e-3;
    let mut pid = Pid::<T, 1>::new(&gains::<T>(1.0, 0.0, 0.0, 0.0, h)).unwrap();
    pid.set_gains([1.0], [0.0], [10.0]).unwrap();
    assert_close(pid.input_limit(), t_max / 1024.0 / (15.0 / (h * eps)), "kd");
    pid.set_gains([1.0], [1e8], [0.0]).unwrap();
    assert_close(pid.input_limit(), t_max / 1024.0 / (1e8 * h / eps), "ki");
}
for_f32_f64!(set_gains_rederives_the_input_limit);

/// The refusal `input_limit < 1` at its boundary: `kp = T::MAX/1024` (a power-of-two
/// division, exact) gives `input_limit = 1` exactly and is accepted; 1e-9 more gives
/// `T::MAX/1024/kp = 1/(1 + 1e-9) < 1`, refused, also in `f32` where that quotient rounds
/// to 1.0 (the refusal is on the exact limit, not its rounded value).
fn unit_input_limit_is_the_boundary<T: Scalar>() {
    let (t_max, _) = limits::<T>();
    let h = 1e-3;
    let kp = t_max / 1024.0;
    let pid = Pid::<T, 1>::new(&gains::<T>(kp, 0.0, 0.0, 0.0, h)).unwrap();
    assert_eq!(pid.input_limit(), T::one());
    assert_eq!(
        Pid::<T, 1>::new(&gains::<T>(kp * (1.0 + 1e-9), 0.0, 0.0, 0.0, h)).err(),
        Some(Error::OutOfRange("input_limit"))
    );
    // The same boundary through set_gains, which then changes nothing.
    let mut pid = Pid::<T, 1>::new(&gains::<T>(1.0, 0.0, 0.0, 0.0, h)).unwrap();
    let before = pid;
    assert_eq!(
        pid.set_gains([kp * (1.0 + 1e-9)], [0.0], [0.0]),
        Err(Error::OutOfRange("input_limit"))
    );
    assert_eq!(pid, before);
    pid.set_gains([kp], [0.0], [0.0]).unwrap();
    assert_eq!(pid.input_limit(), T::one());
}
for_f32_f64!(unit_input_limit_is_the_boundary);

/// A sample period whose `dt_max = h/ε` overflows `T` is refused: `h = 4·ε·T::MAX` is finite
/// in `T` and gives `dt_max = 4·T::MAX`. In `f32` (ranges derived in `f64`) the input limit
/// is fine (`1/dt_min = 1/(4·ε²·T::MAX) < 1`, so the maximum is `kp = 1` and
/// `input_limit = T::MAX/1024`): only the time-step range refuses it, naming the sample
/// period. In `f64` `h/ε` is already infinite in the derivation, which refuses it (as an
/// unusable input limit). `h = ε·T::MAX/4` gives `dt_max = T::MAX/4`, accepted.
fn overflowing_dt_max_is_refused<T: Scalar>() {
    let (t_max, eps) = limits::<T>();
    let too_long = 4.0 * eps * t_max;
    let refused = Pid::<T, 1>::new(&gains::<T>(1.0, 0.0, 0.0, 0.0, too_long)).err();
    if core::mem::size_of::<T>() == 4 {
        assert_eq!(refused, Some(Error::OutOfRange("sample_period")));
    } else {
        assert!(matches!(refused, Some(Error::OutOfRange(_))), "{refused:?}");
    }
    let long = eps * t_max / 4.0;
    let pid = Pid::<T, 1>::new(&gains::<T>(1.0, 0.0, 0.0, 0.0, long)).unwrap();
    assert_close(pid.input_limit(), t_max / 1024.0, "input_limit");
    let (lo, hi) = pid.time_step_range();
    assert_close(lo, long * eps, "dt_min");
    assert_close(hi, t_max / 4.0, "dt_max");
}
for_f32_f64!(overflowing_dt_max_is_refused);

/// The span a good update integrates over is the time since the last accepted one, at most
/// `dt_max`: after a refused sample of `dt_max` and a good one of `dt_max` (twice `dt_max` in
/// all) the PID integrates over `dt_max`, as a twin that saw only the good one does.
#[test]
fn the_integrated_span_is_at_most_dt_max() {
    use nalgebra::Vector1;
    use sat_control::Reference;
    let h = 0.01;
    // A tiny ki keeps ki·e·dt_max (dt_max = h/ε ≈ 4.5e13) far inside the integral's limit.
    let mut pid = Pid::<f64, 1>::new(&PidParams::uniform(0.0, 1e-16, 0.0, 10.0, h)).unwrap();
    let mut twin = pid;
    let (_, dt_max) = pid.time_step_range();
    let reference = Reference::hold(Vector1::new(1.0));
    let at = Vector1::new(0.0);
    pid.update(&at, &reference, h);
    twin.update(&at, &reference, h);
    // Refused (its time still counts toward the next span), then a good sample.
    pid.update(&Vector1::new(f64::NAN), &reference, dt_max);
    pid.update(&at, &reference, dt_max);
    twin.update(&at, &reference, dt_max);
    let integrated = 1e-16 * dt_max;
    assert!(
        (pid.integral()[0] - integrated).abs() <= 1e-12 * integrated,
        "{}",
        pid.integral()[0]
    );
    assert_eq!(pid.integral(), twin.integral());
}
