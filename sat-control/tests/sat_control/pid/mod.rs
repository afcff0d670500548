//! The PID baseline: anti-windup driven by the applied output, no derivative kick, explicit
//! and changing `dt`, bumpless gain changes, reset.
//!
//! Its one-step values are in `one_step`, its stated ranges in `ranges`.

mod one_step;
mod ranges;

use crate::common;
use test_support::edited;

use common::{Scalar, step, to};
use nalgebra::{SVector, Vector1};
use proptest::prelude::*;
use sat_control::{AntiWindup, Controller, Error, Pid, PidParams, Reference, Status, tuning};

fn v1<T: Scalar>(v: f64) -> SVector<T, 1> {
    Vector1::new(to(v))
}

fn params(anti_windup: AntiWindup) -> PidParams<1> {
    // Triple pole at ω = 2 on a 1 kg double integrator: kp = 12, ki = 8, kd = 6.
    let g = tuning::pid_triple_pole(1.0, 2.0).unwrap();
    PidParams::uniform(g.kp, g.ki, g.kd, 1.0, 1e-3)
        .with_derivative_filter(0.01)
        .with_anti_windup(anti_windup)
}

/// Runs the PID against a stuck actuator (the measurement never moves) with a set-point
/// far away, for `steps` ticks; returns the integral.
fn integral_against_stuck_actuator<T: Scalar>(anti_windup: AntiWindup, steps: usize) -> f64 {
    let mut pid = Pid::<T, 1>::new(&params(anti_windup)).unwrap();
    let r = Reference::hold(v1::<T>(10.0));
    for _ in 0..steps {
        let cmd = pid.tick(&v1::<T>(0.0), &r);
        assert!(cmd.u[0].abs() <= T::one());
    }
    pid.integral()[0].into()
}

/// Windup is bounded under a saturated actuator for every anti-windup scheme (the integral
/// does not grow with the duration of the saturation), and unbounded without one.
fn windup_is_bounded<T: Scalar>() {
    let tt = AntiWindup::BackCalculation { tracking_time: 0.5 };
    for scheme in [
        tt,
        AntiWindup::ConditionalIntegration,
        AntiWindup::Both { tracking_time: 0.5 },
    ] {
        let short = integral_against_stuck_actuator::<T>(scheme, 5_000);
        let long = integral_against_stuck_actuator::<T>(scheme, 20_000);
        // Back-calculation settles where applied − requested = −Tt·ki·e: |I| ≤ 1 + kp·e + Tt·ki·e.
        let bound = 1.0 + 12.0 * 10.0 + 0.5 * 8.0 * 10.0;
        assert!(
            short.abs() <= bound && long.abs() <= bound,
            "{scheme:?}: {short}, {long}"
        );
        assert!(
            (long - short).abs() <= 1e-3 * bound,
            "{scheme:?} still winding: {short} → {long}"
        );
    }
    let short = integral_against_stuck_actuator::<T>(AntiWindup::None, 5_000);
    let long = integral_against_stuck_actuator::<T>(AntiWindup::None, 20_000);
    assert!(
        long > 3.5 * short && short > 300.0,
        "no anti-windup: {short} → {long}"
    );
}
for_f32_f64!(
    integral_windup_is_bounded_under_saturation,
    windup_is_bounded
);

/// Anti-windup follows the **applied** output: the PID's own limits are wide, the actuator
/// clips at ±1 downstream and says so through `report_applied`.
#[test]
fn anti_windup_uses_the_reported_applied_output() {
    for scheme in [
        AntiWindup::BackCalculation { tracking_time: 0.5 },
        AntiWindup::ConditionalIntegration,
    ] {
        let run = |steps: usize, report: bool| {
            let p = params(scheme).with_limits([-1e6], [1e6]);
            let mut pid = Pid::<f64, 1>::new(&p).unwrap();
            let r = Reference::hold(Vector1::new(10.0));
            for _ in 0..steps {
                let cmd = Controller::tick(&mut pid, &Vector1::new(0.0), &r);
                if report {
                    let applied = cmd.u.map(|u| u.clamp(-1.0, 1.0));
                    Controller::report_applied(&mut pid, &applied).unwrap();
                }
            }
            pid.integral()[0]
        };
        let (short, long) = (run(5_000, true), run(20_000, true));
        assert!(
            (long - short).abs() < 1e-3 * short.abs().max(1.0),
            "{scheme:?}: {short} → {long}"
        );
        // Without the report the PID cannot know and winds up.
        assert!(run(20_000, false) > 3.0 * run(5_000, false));
    }
}

/// After a long saturated approach, anti-windup avoids the large overshoot of a wound-up
/// integral on a real double integrator.
#[test]
fn anti_windup_limits_overshoot() {
    let overshoot = |scheme| {
        let mut pid = Pid::<f64, 1>::new(&params(scheme)).unwrap();
        let mut x = [0.0, 0.0];
        let r = Reference::hold(Vector1::new(5.0));
        let mut peak: f64 = 0.0;
        for _ in 0..40_000 {
            let u = pid.tick(&Vector1::new(x[0]), &r).u[0];
            step(&mut x, u, 1e-3);
            peak = peak.max(x[0] - 5.0);
        }
        peak
    };
    let with = overshoot(AntiWindup::BackCalculation { tracking_time: 0.5 });
    let clamp = overshoot(AntiWindup::ConditionalIntegration);
    let without = overshoot(AntiWindup::None);
    assert!(
        without > 3.0 * with.max(clamp) && without > 1.0,
        "{with} {clamp} {without}"
    );
}

/// No derivative kick: a set-point step moves the output by exactly kp·Δr.
fn no_derivative_kick<T: Scalar>() {
    let p = PidParams::uniform(2.0, 0.5, 3.0, 100.0, 1e-3).with_derivative_filter(0.0);
    let mut pid = Pid::<T, 1>::new(&p).unwrap();
    let y = v1::<T>(0.0);
    let before = pid.tick(&y, &Reference::hold(v1(0.0))).u[0];
    let after = pid.tick(&y, &Reference::hold(v1(1.0))).u[0];
    let jump: f64 = (after - before).into();
    // kp·1 plus one step of the integral, 0.5·1e-3; a derivative on the error would add kd/dt = 3000.
    assert!((jump - 2.0 - 0.5e-3).abs() < 1e-5, "jump {jump}");
}
for_f32_f64!(setpoint_step_gives_no_derivative_kick, no_derivative_kick);

/// `dt` changes are handled: on a ramp the unfiltered derivative is exact for any sequence
/// of time steps, and with the filter it converges to the ramp's slope.
#[test]
fn derivative_is_exact_for_any_dt_sequence() {
    proptest!(|(dts in prop::collection::vec(1e-4_f64..0.05, 10..200), slope in -5.0_f64..5.0)| {
        let p = PidParams::uniform(0.0, 0.0, 1.0, 1e6, 1e-3);
        let mut pid = Pid::<f64, 1>::new(&p).unwrap();
        let mut t = 0.0;
        pid.update(&Vector1::new(0.0), &Reference::zero(), 1e-3);
        for dt in &dts {
            t += dt;
            let cmd = pid.update(&Vector1::new(slope * t), &Reference::zero(), *dt);
            // u = kd·(ṙ − ẏ) = −slope
            prop_assert!((cmd.u[0] + slope).abs() < 1e-9 * (1.0 + slope.abs()) / dt.min(1.0));
        }
        let filtered = PidParams::uniform(0.0, 0.0, 1.0, 1e6, 1e-3).with_derivative_filter(0.02);
        let mut pid = Pid::<f64, 1>::new(&filtered).unwrap();
        let mut t = 0.0;
        pid.update(&Vector1::new(0.0), &Reference::zero(), 1e-3);
        for k in 0..2000 {
            let dt = dts[k % dts.len()].min(0.01);
            t += dt;
            pid.update(&Vector1::new(slope * t), &Reference::zero(), dt);
        }
        prop_assert!((pid.measurement_rate()[0] - slope).abs() < 1e-6 * (1.0 + slope.abs()));
    });
}

/// The closed loop with a jittery `dt` (0.5–2 ms) converges like the fixed-rate one.
#[test]
fn closed_loop_with_jittery_dt_converges() {
    let g = tuning::pid_from_bandwidth(1.0, 3.0, 0.8, 3.0).unwrap();
    let p = PidParams::uniform(g.kp, g.ki, g.kd, 50.0, 1e-3).with_derivative_filter(0.005);
    let mut pid = Pid::<f64, 1>::new(&p).unwrap();
    let mut x = [1.0, 0.0];
    let mut state = 12345_u64;
    let mut t = 0.0;
    while t < 15.0 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let dt = 5e-4 + 1.5e-3 * ((state >> 11) as f64 / (1u64 << 53) as f64);
        let u = pid.update(&Vector1::new(x[0]), &Reference::zero(), dt).u[0];
        step(&mut x, u + 2.0, dt); // a constant 2 N disturbance: the integral removes it
        t += dt;
    }
    assert!(x[0].abs() < 1e-3 && x[1].abs() < 1e-3, "{x:?}");
    assert!((pid.integral()[0] + 2.0).abs() < 1e-2);
}

/// Invalid `dt` (0, negative, NaN, ±∞) holds the output and changes nothing.
fn invalid_dt_changes_nothing<T: Scalar>() {
    let mut pid = Pid::<T, 1>::new(&params(AntiWindup::ConditionalIntegration)).unwrap();
    pid.tick(&v1(0.2), &Reference::zero());
    let u = pid.tick(&v1(0.3), &Reference::zero()).u;
    let snapshot = pid;
    let nan = T::zero() / T::zero();
    let inf = T::one() / T::zero();
    for dt in [T::zero(), to(-1e-3), nan, inf, -inf] {
        let cmd = pid.update(&v1(0.5), &Reference::zero(), dt);
        assert_eq!(cmd.status, Status::HeldInvalidTimeStep);
        assert_eq!(cmd.u, u);
        assert_eq!(pid, snapshot);
    }
}
for_f32_f64!(invalid_dt_holds_output, invalid_dt_changes_nothing);

/// Bumpless gain changes: the output does not jump when kp, ki, kd change.
#[test]
fn gain_changes_are_bumpless() {
    let p = PidParams::uniform(4.0, 2.0, 1.0, 100.0, 1e-3).with_derivative_filter(0.01);
    let mut pid = Pid::<f64, 1>::new(&p).unwrap();
    let mut x = [1.0, 0.0];
    let mut u = 0.0;
    let mut y = Vector1::new(x[0]);
    for _ in 0..500 {
        y = Vector1::new(x[0]);
        u = pid.tick(&y, &Reference::zero()).u[0];
        step(&mut x, u, 1e-3);
    }
    pid.set_gains([10.0], [6.0], [3.0]).unwrap();
    // The same sample again, an instant later: only the new gains differ.
    let next = pid.update(&y, &Reference::zero(), 1e-9).u[0];
    // Without rescaling the jump would be (10 − 4)·e + (3 − 1)·ẏ ≈ several newtons.
    assert!((next - u).abs() < 1e-6, "bump {} (u = {u})", next - u);
    assert_eq!(pid.gains().0[0], 10.0);
    assert_eq!(
        pid.set_gains([-1.0], [0.0], [0.0]),
        Err(Error::Negative("kp"))
    );
    assert_eq!(
        pid.set_gains([1.0], [f64::NAN], [0.0]),
        Err(Error::NonFinite("ki"))
    );
    assert_eq!(pid.gains().0[0], 10.0);
}

/// Reset: no kick after restarting on a new measurement.
#[test]
fn reset_has_no_kick() {
    let p = PidParams::uniform(4.0, 2.0, 3.0, 100.0, 1e-3).with_bias([1.5]);
    let mut pid = Pid::<f64, 1>::new(&p).unwrap();
    for k in 0..100 {
        pid.tick(&Vector1::new(f64::from(k) * 0.01), &Reference::zero());
    }
    Controller::reset(&mut pid, &Vector1::new(7.0)).unwrap();
    assert_eq!(pid.output()[0], 1.5);
    let cmd = pid.tick(&Vector1::new(7.0), &Reference::hold(Vector1::new(7.0)));
    assert_eq!(cmd.u[0], 1.5);
    assert_eq!(
        Controller::reset(&mut pid, &Vector1::new(f64::NAN)),
        Err(Error::NonFiniteInput)
    );
}

/// The tuning helper's PID really places the poles: m0 s³ + kd s² + kp s + ki equals
/// m0 (s² + 2ζωs + ω²)(s + ω/α), and it is Hurwitz.
#[test]
fn pid_tuning_places_the_poles() {
    let (m0, w, z, a) = (1.7, 4.0, 0.7, 2.5);
    let g = tuning::pid_from_bandwidth(m0, w, z, a).unwrap();
    let p3 = w / a;
    let expected = [
        m0,
        m0 * (2.0 * z * w + p3),
        m0 * (w * w + 2.0 * z * w * p3),
        m0 * w * w * p3,
    ];
    let got = [m0, g.kd, g.kp, g.ki];
    for (e, g) in expected.iter().zip(got) {
        assert!((e - g).abs() < 1e-12 * e);
    }
    assert!(tuning::is_hurwitz(&got));
    let t = tuning::pid_triple_pole(2.0, 3.0).unwrap();
    assert_eq!((t.kp, t.ki, t.kd), (54.0, 54.0, 18.0));
}

/// A rejected sample's time still passes: with a NaN in the middle of a ramp, the next
/// accepted update differentiates over both periods (the derivative stays the ramp's slope,
/// not twice it) and integrates over both (the same state as a PID that simply missed the
/// sample and was told `dt = 2h`). An invalid `dt` passes no time.
fn rejected_samples_keep_their_time<T: Scalar>() {
    let h = 1e-3;
    let slope = 2.0;
    let tol = if core::mem::size_of::<T>() == 4 {
        1e-3
    } else {
        1e-9
    };
    for filter in [0.0, 0.01] {
        let p = PidParams::uniform(3.0, 5.0, 1.0, 1e6, h).with_derivative_filter(filter);
        let mut with_nan = Pid::<T, 1>::new(&p).unwrap();
        let mut skipping = Pid::<T, 1>::new(&p).unwrap();
        let r = Reference::hold(v1::<T>(1.0));
        let y = |k: usize| v1::<T>(slope * k as f64 * h);
        for k in 0..40 {
            let a = match k {
                // A rejected measurement, then a rejected reference.
                10 => with_nan.update(&v1(f64::NAN), &r, to(h)),
                20 => with_nan.update(&y(k), &Reference::hold(v1(f64::INFINITY)), to(h)),
                // An invalid time step: no time passes, nothing changes.
                30 => with_nan.update(&y(k), &r, to(-h)),
                _ => with_nan.update(&y(k), &r, to(h)),
            };
            match k {
                10 | 20 | 30 => {
                    assert!(!a.status.is_fresh());
                    continue;
                }
                11 | 21 => {
                    skipping.update(&y(k), &r, to(2.0 * h));
                }
                31 => {
                    // After the invalid step the sample of tick 30 was never taken: the
                    // update at 31 spans one period, from tick 29.
                    skipping.update(&y(k), &r, to(h));
                }
                _ => {
                    skipping.update(&y(k), &r, to(h));
                }
            }
            let (i_a, i_b): (f64, f64) =
                (with_nan.integral()[0].into(), skipping.integral()[0].into());
            let (d_a, d_b): (f64, f64) = (
                with_nan.measurement_rate()[0].into(),
                skipping.measurement_rate()[0].into(),
            );
            assert!((i_a - i_b).abs() < tol, "k {k}: integral {i_a} vs {i_b}");
            assert!((d_a - d_b).abs() < tol * 10.0, "k {k}: rate {d_a} vs {d_b}");
            if filter == 0.0 && k > 0 && k != 31 {
                // The plain backward difference is the slope exactly, also across the NaN.
                assert!((d_a - slope).abs() < tol * 10.0, "k {k}: rate {d_a}");
            }
        }
        // The integral accounts for every accepted period: ki·Σ e·Δt with e = 1 − y.
        let mut expected = 0.0;
        let mut last = 0usize;
        for k in 1..40 {
            if k == 10 || k == 20 || k == 30 {
                continue;
            }
            let span = if k == 31 { 1 } else { k - last };
            expected += 5.0 * (1.0 - slope * k as f64 * h) * span as f64 * h;
            last = k;
        }
        let i: f64 = with_nan.integral()[0].into();
        assert!(
            (i - expected).abs() < tol,
            "integral {i}, expected {expected}"
        );
    }
}
for_f32_f64!(rejected_samples_keep_their_time);

/// Coefficients valid in `f64` are checked again in `T`: what overflows or underflows `f32`
/// is a typed error naming the field, not a dead (or infinite) controller.
#[test]
fn pid_coefficients_are_checked_after_conversion() {
    let ok = PidParams::<1>::uniform(1.0, 0.5, 0.2, 3.0, 1e-3);
    let f32_only = |p: PidParams<1>, e: Error| {
        assert!(Pid::<f64, 1>::new(&p).is_ok(), "{p:?}");
        assert_eq!(Pid::<f32, 1>::new(&p).err(), Some(e));
    };
    // Gains this large need an output span to match (below that `f64` refuses them too:
    // `pid_gain_detour_recovers`).
    let wide = ok.with_limits([-1e30], [1e30]);
    f32_only(PidParams { kp: [1e39], ..wide }, Error::OutOfRange("kp"));
    f32_only(PidParams { ki: [1e39], ..wide }, Error::OutOfRange("ki"));
    f32_only(PidParams { kd: [1e39], ..wide }, Error::OutOfRange("kd"));
    f32_only(
        ok.with_derivative_filter(1e39),
        Error::OutOfRange("derivative_filter"),
    );
    f32_only(
        ok.with_anti_windup(AntiWindup::Both {
            tracking_time: 1e39,
        }),
        Error::OutOfRange("tracking_time"),
    );
    f32_only(
        ok.with_limits([-1e39], [1.0]),
        Error::OutOfRange("output_min"),
    );
    f32_only(
        ok.with_limits([-1.0], [1e39]),
        Error::OutOfRange("output_max"),
    );
    // A bias outside the output limits is refused in every type, one that
    // overflows f32 as out of range for the type.
    assert_eq!(
        Pid::<f64, 1>::new(&ok.with_bias([1e39])).err(),
        Some(Error::OutOfRange("bias"))
    );
    assert_eq!(
        Pid::<f32, 1>::new(&ok.with_bias([1e39])).err(),
        Some(Error::OutOfRange("bias"))
    );
    f32_only(
        ok.with_feed_forward([1e39]),
        Error::OutOfRange("feed_forward"),
    );
    // Distinct in f64, equal in f32.
    f32_only(
        ok.with_limits([1.0], [1.0 + 1e-12]).with_bias([1.0]),
        Error::EmptyRange("output"),
    );
    // Underflows to zero: every tick would be an invalid time step.
    f32_only(
        edited(ok, |p| p.sample_period = 1e-50),
        Error::OutOfRange("sample_period"),
    );
    f32_only(
        edited(ok, |p| p.sample_period = 1e39),
        Error::OutOfRange("sample_period"),
    );
    assert_eq!(
        Pid::<f32, 1>::new(&ok)
            .unwrap()
            .set_gains([1e39], [0.0], [0.0]),
        Err(Error::OutOfRange("kp"))
    );
}
