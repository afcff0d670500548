//! Hostile values at every public entry point: NaN, ±∞ and absurd magnitudes in measurements,
//! references, applied inputs, time steps, estimates and parameters. The command stays
//! finite and within its bound, state is never poisoned, and the loops recover.

use crate::common;
use test_support::edited;

use common::{Scalar, step, to};
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, Estimate, InputGain, Observer, StandardEhgo,
    StandardEhgoParams,
};
use nalgebra::{SVector, Vector3};
use proptest::prelude::*;
use sat_control::{
    AntiWindup, Controller, Error, HardClamp, LawParams, NominalGain, NormBall, OutputFeedbackLoop,
    Pid, PidParams, Reference, SaturatedLaw, SmoothSat, Status, tuning,
};

const B: [f64; 3] = [8.0, 8.0, 20.0];
const M: f64 = 1.3;
const H: f64 = 2e-3;

fn garbage<T: Scalar>(kind: u8) -> T {
    match kind % 5 {
        0 => T::zero() / T::zero(),
        1 => T::one() / T::zero(),
        2 => -T::one() / T::zero(),
        3 => to(1e30),
        _ => to(-1e30),
    }
}

fn law<T: Scalar>() -> SaturatedLaw<T, 3> {
    let mut p = LawParams::<3>::uniform(6.0, 5.0, 1.0, M);
    p.bound = B;
    SaturatedLaw::new(&p, SmoothSat::new(0.5).unwrap()).unwrap()
}

/// One corrupted sample: tick index, what to corrupt (0 measurement, 1 reference,
/// 2 applied input, 3 reset), which component, which garbage.
type Corruption = (usize, u8, usize, u8);

/// Drives a loop over a disturbed 3-axis double integrator for 6 s with corruptions in the
/// first 2 s; checks every command and that the loop recovers.
///
/// With `wild`, the garbage includes finite absurd values (±1e30): they are legal samples,
/// so the state takes them (finite); without, only NaN and ±∞, which must be rejected
/// without leaving a trace. Recovery is always checked without `wild`, and with it when
/// `recovers_from_wild` (over 20 s instead of 6 s). A wild sample is a legal sample: it
/// drives the vehicle at full authority for a while (the PID's derivative filter or the
/// observer's `x̂3` forgets it only at their own rate), so after several of them no
/// controller with saturated inputs can promise to return within a fixed time; what the PID
/// can promise, and `pid_recovers_from_one_wild_sample` checks, is recovery after one, and
/// at any rate an integral that stays within its clamping range (no windup for good).
fn drive<T: Scalar, C: Controller<T, 3>>(
    mut control: C,
    corruptions: &[Corruption],
    bound: [f64; 3],
    wild: bool,
    recovers_from_wild: bool,
) -> C {
    let pick = |g: u8| if wild { g } else { g % 3 };
    let mut x = [[0.3, 0.0], [-0.2, 0.1], [0.5, -0.4]];
    let seconds = if wild && recovers_from_wild {
        20.0
    } else {
        6.0
    };
    let steps = (seconds / H) as usize;
    let mut last_u = [0.0_f64; 3];
    let mut applied_override: Option<SVector<T, 3>> = None;
    for k in 0..steps {
        let mut y = Vector3::new(to::<T>(x[0][0]), to(x[1][0]), to(x[2][0]));
        let mut r = Reference::<T, 3>::zero();
        for &(at, what, i, g) in corruptions.iter().filter(|c| c.0 == k) {
            let _ = at;
            match what % 4 {
                0 => {
                    y[i % 3] = garbage(pick(g));
                }
                1 => r.position[i % 3] = garbage(pick(g)),
                2 => {
                    let mut a = Vector3::<T>::zeros();
                    a[i % 3] = garbage(pick(g));
                    if a.iter().all(|v| v.is_finite()) {
                        applied_override = Some(a);
                    } else {
                        assert_eq!(control.report_applied(&a), Err(Error::NonFiniteInput));
                    }
                }
                _ => {
                    let mut m = y;
                    m[i % 3] = garbage(pick(g));
                    if !m.iter().all(|v| v.is_finite()) {
                        assert!(control.reset(&m).is_err());
                    }
                }
            }
        }
        // Judged on the measurement as sent: a later corruption of the same component may
        // have replaced a NaN with a finite value.
        let bad_measurement = !y.iter().all(|v| v.is_finite());
        let cmd = control.tick(&y, &r);
        for (i, u) in cmd.u.iter().enumerate() {
            let u: f64 = (*u).into();
            assert!(
                u.is_finite() && u.abs() <= bound[i] * (1.0 + 1e-6),
                "tick {k}: u = {u}"
            );
            last_u[i] = u;
        }
        if bad_measurement {
            assert_eq!(cmd.status, Status::HeldMeasurementRejected);
        }
        let mut u = cmd.u;
        if let Some(a) = applied_override.take() {
            // A finite but wild applied input (1e30) is legal to report; the actuator clips it.
            let clipped = a.map(|v| {
                let v: f64 = v.into();
                to::<T>(v.clamp(-20.0, 20.0))
            });
            control.report_applied(&clipped).unwrap();
            u = clipped;
        }
        let t = k as f64 * H;
        for (axis, state) in x.iter_mut().enumerate() {
            let f: f64 = u[axis].into();
            step(state, (f + 1.0 + 0.5 * (t + axis as f64).sin()) / M, H);
        }
    }
    if wild && !recovers_from_wild {
        return control;
    }
    for (axis, state) in x.iter().enumerate() {
        assert!(
            state[0].abs() < 0.05 && state[1].abs() < 0.1,
            "axis {axis} did not recover: {state:?}"
        );
        // The output has left its limit: it balances the ~1 N disturbance.
        assert!(
            last_u[axis].abs() < 0.8 * bound[axis],
            "axis {axis} still at its limit: {last_u:?}"
        );
    }
    control
}

fn corruptions() -> impl Strategy<Value = Vec<Corruption>> {
    prop::collection::vec((0usize..1000, any::<u8>(), 0usize..3, any::<u8>()), 0..40)
}

/// [`drive`] of the output-feedback loop of `observer` and the test law, not required to
/// recover from wild corruptions.
fn drive_loop<T: Scalar, O: ehgo::ChannelObserver<T, 3>>(
    observer: O,
    corruptions: &[Corruption],
    bound: [f64; 3],
    wild: bool,
) {
    drive::<T, _>(
        OutputFeedbackLoop::new(observer, law::<T>()),
        corruptions,
        bound,
        wild,
        false,
    );
}

fn loops_survive_garbage<T: Scalar>() {
    let bound = B.map(|b| b * 1.5);
    common::runner(12)
        .run(
            &(corruptions(), any::<bool>(), any::<bool>()),
            |(c, use_standard, wild)| {
                let gain = InputGain::NominalMass([M; 3]);
                if use_standard {
                    let params = StandardEhgoParams::binomial(0.03, H).with_input_gain(gain);
                    drive_loop::<T, _>(StandardEhgo::new(&params).unwrap(), &c, bound, wild);
                } else {
                    let params =
                        CascadedEhgoParams::uniform(4.0, 1.0, 0.03, H).with_input_gain(gain);
                    drive_loop::<T, _>(CascadedEhgo::new(&params).unwrap(), &c, bound, wild);
                }
                Ok(())
            },
        )
        .unwrap();
}
for_f32_f64!(output_feedback_loops_survive_garbage, loops_survive_garbage);

fn pid_survives_garbage<T: Scalar>() {
    common::runner(12)
        .run(
            &(
                corruptions(),
                prop::collection::vec((0usize..1000, any::<u8>()), 0..20),
                any::<bool>(),
            ),
            |(c, bad_dt, wild)| {
                let g = tuning::pid_from_bandwidth(M, 4.0, 1.0, 3.0).unwrap();
                let p = PidParams::uniform(g.kp, g.ki, g.kd, 12.0, H)
                    .with_derivative_filter(0.02)
                    .with_anti_windup(AntiWindup::Both { tracking_time: 0.5 });
                let mut pid = Pid::<T, 3>::new(&p).unwrap();
                // Invalid time steps first, on a fresh controller and between ticks.
                for &(_, g) in &bad_dt {
                    let dt = garbage::<T>(g);
                    let dt = if dt.is_finite() { -dt.abs() } else { dt };
                    let cmd = pid.update(&Vector3::zeros(), &Reference::zero(), dt);
                    assert_eq!(cmd.status, Status::HeldInvalidTimeStep);
                    assert!(cmd.u.iter().all(|u| u.is_finite()));
                }
                let pid = drive::<T, _>(pid, &c, [12.0; 3], wild, false);
                // Wild or not, the integral never leaves [output_min − bias, output_max − bias].
                for i in pid.integral().iter() {
                    let i: f64 = (*i).into();
                    prop_assert!(i.abs() <= 12.0 * (1.0 + 1e-6), "integral {i}");
                }
                Ok(())
            },
        )
        .unwrap();
}
for_f32_f64!(pid_survives_garbage);

/// The law itself, fed NaN/∞ estimates and measurements, gives finite bounded commands.
fn law_is_total<T: Scalar>() {
    let law = law::<T>();
    common::runner(256)
        .run(
            &(
                prop::array::uniform3(any::<u8>()),
                prop::array::uniform3(0u8..4),
                -5.0_f64..5.0,
            ),
            |(kinds, slots, v)| {
                let mut y = Vector3::repeat(to::<T>(v));
                let mut e = Estimate::<T, 3>::zero();
                let mut r = Reference::<T, 3>::hold(Vector3::repeat(to(-v)));
                for (i, (&k, &s)) in kinds.iter().zip(slots.iter()).enumerate() {
                    match s {
                        0 => y[i] = garbage(k),
                        1 => e.rate[i] = garbage(k),
                        2 => e.disturbance[i] = garbage(k),
                        _ => r.velocity[i] = garbage(k),
                    }
                }
                let cmd = law.command(&y, &e, &r);
                for (i, u) in cmd.u.iter().enumerate() {
                    let u: f64 = (*u).into();
                    prop_assert!(u.is_finite() && u.abs() <= B[i] * 1.5);
                }
                Ok(())
            },
        )
        .unwrap();
}
for_f32_f64!(
    law_command_is_finite_and_bounded_for_any_input,
    law_is_total
);

/// The position loop of these tests: the paper's cascaded observer (ε = 0.02, h = 1 ms) on
/// three channels of mass `M`, with [`law`].
fn position_loop() -> OutputFeedbackLoop<CascadedEhgo<f64, 3>, f64, 3> {
    let o = CascadedEhgo::<f64, 3>::new(
        &CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3)
            .with_input_gain(InputGain::NominalMass([M; 3])),
    )
    .unwrap();
    OutputFeedbackLoop::new(o, law::<f64>())
}

/// Reset with garbage changes nothing; reset at rest gives no kick (x̂ = 0 on the next tick).
#[test]
fn loop_reset_is_checked_and_kick_free() {
    let mut l = position_loop();
    for k in 0..100 {
        l.tick(&Vector3::repeat(f64::from(k) * 1e-3), &Reference::zero());
    }
    let snapshot = l;
    assert_eq!(
        l.reset(&Vector3::new(0.0, f64::NAN, 0.0)),
        Err(Error::NonFiniteInput)
    );
    assert_eq!(l, snapshot);
    l.reset(&Vector3::new(2.0, 0.0, -1.0)).unwrap();
    let cmd = l.tick(
        &Vector3::new(2.0, 0.0, -1.0),
        &Reference::hold(Vector3::new(2.0, 0.0, -1.0)),
    );
    assert_eq!(cmd.u, Vector3::zeros());
    assert_eq!(l.estimate(), Estimate::zero());
    // A reference step does not kick the observer: it observes the measurement.
    let before = l.estimate();
    l.tick(
        &Vector3::new(2.0, 0.0, -1.0),
        &Reference::hold(Vector3::new(3.0, 0.0, -1.0)),
    );
    assert_eq!(l.estimate(), before);
}

/// A rejected reference holds the command; a rejected measurement coasts the observer.
#[test]
fn rejected_samples_hold_the_command() {
    let mut l = position_loop();
    // Before any good sample: zero.
    let cmd = l.tick(&Vector3::repeat(f64::NAN), &Reference::zero());
    assert_eq!(
        (cmd.u, cmd.status),
        (Vector3::zeros(), Status::HeldMeasurementRejected)
    );
    let good = l.tick(&Vector3::repeat(0.1), &Reference::zero());
    assert!(good.status.is_fresh());
    let held = l.tick(
        &Vector3::repeat(0.1),
        &Reference::hold(Vector3::repeat(f64::INFINITY)),
    );
    assert_eq!(
        (held.u, held.status),
        (good.u, Status::HeldReferenceRejected)
    );
    let mut reference_observer = *l.observer();
    let coasted = l.tick(&Vector3::new(0.1, f64::NAN, 0.1), &Reference::zero());
    assert_eq!(
        (coasted.u, coasted.status),
        (good.u, Status::HeldMeasurementRejected)
    );
    // The observer coasted: propagated with the applied input, no observation.
    reference_observer.propagate(&good.u).unwrap();
    assert_eq!(l.observer(), &reference_observer);
}

#[test]
fn invalid_law_parameters_are_typed_errors() {
    let sat = SmoothSat::<f64>::new(0.5).unwrap();
    let ok = LawParams::<3>::uniform(6.0, 5.0, 6.0, 1.0);
    let check = |p: LawParams<3>, e: Error| {
        assert_eq!(SaturatedLaw::<f64, 3>::new(&p, sat).err(), Some(e));
        assert_eq!(
            SaturatedLaw::<f32, 3, HardClamp>::new(&p, HardClamp).err(),
            Some(e)
        );
    };
    assert!(SaturatedLaw::<f64, 3>::new(&ok, sat).is_ok());
    check(
        edited(ok, |p| p.kp = [6.0, -1.0, 6.0]),
        Error::NonPositive("kp"),
    );
    check(
        LawParams::from_paper_gains(6.0, -5.0, 6.0, 1.0),
        Error::NonPositive("kp"),
    );
    check(
        LawParams::from_paper_gains(-6.0, 5.0, 6.0, 1.0),
        Error::NonPositive("kd"),
    );
    check(LawParams { kd: [0.0; 3], ..ok }, Error::NonPositive("kd"));
    check(edited(ok, |p| p.kd = [f64::NAN; 3]), Error::NonFinite("kd"));
    check(
        edited(ok, |p| p.bound = [6.0, 0.0, 6.0]),
        Error::NonPositive("bound"),
    );
    check(
        edited(ok, |p| p.bound = [f64::INFINITY; 3]),
        Error::NonFinite("bound"),
    );
    check(
        ok.with_nominal_gain(NominalGain::Mass([1.0, 0.0, 1.0])),
        Error::NonPositive("m0"),
    );
    check(
        ok.with_nominal_gain(NominalGain::Mass([-1.0; 3])),
        Error::NonPositive("m0"),
    );
    check(
        ok.with_known_acceleration([0.0, 0.0, f64::NAN]),
        Error::NonFinite("known_acceleration"),
    );
    let singular = [[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]];
    check(
        ok.with_nominal_gain(NominalGain::Inertia(singular)),
        Error::Singular("M0"),
    );
    let nearly = [[1.0, 0.0, 0.0], [0.0, 1e-15, 0.0], [0.0, 0.0, 1.0]];
    check(
        ok.with_nominal_gain(NominalGain::Inertia(nearly)),
        Error::Singular("M0"),
    );
    let nan = [[1.0, 0.0, 0.0], [0.0, f64::NAN, 0.0], [0.0, 0.0, 1.0]];
    check(
        ok.with_nominal_gain(NominalGain::Inertia(nan)),
        Error::NonFinite("M0"),
    );
    assert_eq!(ok.paper_gains(), ([-6.0; 3], [-5.0; 3]));
}

#[test]
fn invalid_pid_parameters_are_typed_errors() {
    let ok = PidParams::<2>::uniform(1.0, 0.5, 0.2, 3.0, 1e-3);
    let check = |p: PidParams<2>, e: Error| {
        assert_eq!(Pid::<f64, 2>::new(&p).err(), Some(e));
        assert_eq!(Pid::<f32, 2>::new(&p).err(), Some(e));
    };
    assert!(Pid::<f32, 2>::new(&ok).is_ok());
    check(edited(ok, |p| p.kp = [-1.0, 1.0]), Error::Negative("kp"));
    check(edited(ok, |p| p.ki = [0.0, -0.1]), Error::Negative("ki"));
    check(
        edited(ok, |p| p.kd = [f64::NAN, 0.0]),
        Error::NonFinite("kd"),
    );
    check(
        ok.with_derivative_filter(-0.1),
        Error::Negative("derivative_filter"),
    );
    check(
        ok.with_anti_windup(AntiWindup::BackCalculation { tracking_time: 0.0 }),
        Error::NonPositive("tracking_time"),
    );
    check(
        ok.with_anti_windup(AntiWindup::Both {
            tracking_time: f64::INFINITY,
        }),
        Error::NonFinite("tracking_time"),
    );
    check(
        ok.with_limits([1.0, -1.0], [1.0, 1.0]),
        Error::EmptyRange("output"),
    );
    check(
        ok.with_limits([f64::NEG_INFINITY, -1.0], [1.0, 1.0]),
        Error::NonFinite("output_min"),
    );
    check(ok.with_bias([f64::NAN, 0.0]), Error::NonFinite("bias"));
    check(
        ok.with_feed_forward([0.0, f64::INFINITY]),
        Error::NonFinite("feed_forward"),
    );
    check(
        edited(ok, |p| p.sample_period = 0.0),
        Error::NonPositive("sample_period"),
    );
}

#[test]
fn invalid_tuning_inputs_are_typed_errors() {
    assert_eq!(
        tuning::pd_from_bandwidth(0.0, 1.0),
        Err(Error::NonPositive("omega"))
    );
    assert_eq!(
        tuning::pd_from_bandwidth(1.0, f64::NAN),
        Err(Error::NonFinite("zeta"))
    );
    assert_eq!(
        tuning::pd_from_poles(-1.0, 0.5),
        Err(Error::NotHurwitz("pole"))
    );
    assert_eq!(
        tuning::pid_from_bandwidth(-1.0, 1.0, 1.0, 1.0),
        Err(Error::NonPositive("m0"))
    );
    assert_eq!(
        tuning::epsilon_from_bandwidth(1.0, 0.0, 1.0),
        Err(Error::NonPositive("ratio"))
    );
    assert_eq!(
        tuning::check_sampled_loop(1.0, 1.0, 0.0, 1e-3),
        Err(Error::NonPositive("epsilon"))
    );
    assert_eq!(
        tuning::epsilon_star_velocity(1.0, -1.0, 1.0),
        Err(Error::NonPositive("noise"))
    );
    assert!(
        tuning::min_bound(
            1.0,
            tuning::PdGains { kp: 1.0, kd: 1.0 },
            f64::NAN,
            0.0,
            0.0,
            0.0
        )
        .is_err()
    );
    assert!(NormBall::<f64, 3>::new(0.0).is_err());
}

/// One finite outlier (a measurement of ±1e30, then a reference of 1e30) does not wind the
/// PID's integral up for good: the integrator clamping holds it within
/// `[output_min − bias, output_max − bias]`, and once good samples return the output leaves
/// its limit and the loop converges.
fn pid_recovers_from_one_wild_sample<T: Scalar>() {
    let g = tuning::pid_from_bandwidth(M, 4.0, 1.0, 3.0).unwrap();
    for scheme in [
        AntiWindup::ConditionalIntegration,
        AntiWindup::BackCalculation { tracking_time: 0.5 },
        AntiWindup::Both { tracking_time: 0.5 },
    ] {
        for corruption in [(100, 0, 2, 3), (100, 0, 0, 4), (300, 1, 1, 3)] {
            let p = PidParams::uniform(g.kp, g.ki, g.kd, 12.0, H)
                .with_derivative_filter(0.02)
                .with_anti_windup(scheme);
            let pid = Pid::<T, 3>::new(&p).unwrap();
            // The integral right after the outlier stays within the limits.
            let mut probe = pid;
            for k in 0..=corruption.0 {
                let mut y = Vector3::<T>::zeros();
                let mut r = Reference::<T, 3>::zero();
                if k == corruption.0 {
                    if corruption.1 == 0 {
                        y[corruption.2] = garbage(corruption.3);
                    } else {
                        r.position[corruption.2] = garbage(corruption.3);
                    }
                }
                probe.tick(&y, &r);
            }
            let i: f64 = probe.integral().amax().into();
            assert!(i <= 12.0 * (1.0 + 1e-6), "{scheme:?}: integral {i}");
            drive::<T, _>(pid, &[corruption], [12.0; 3], true, true);
        }
    }
}
for_f32_f64!(pid_recovers_from_one_wild_sample);
