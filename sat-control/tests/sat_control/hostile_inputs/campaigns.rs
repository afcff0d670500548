//! Hostile inputs at every public hot-path entry point: absurd finite cases, one test each,
//! then the seeded campaigns. Optimised (`--profile ci-test`, `--release`) a campaign makes
//! 1e5 hostile calls per scalar, spread over its entry points, unoptimised (debug assertions
//! on) 2e3; `-- --ignored` runs 1e6 (the `_full` tests).

use crate::common;

use common::{Scalar, to};
use ehgo::{CascadedEhgo, CascadedEhgoParams, InputGain, StandardEhgo, StandardEhgoParams};
use nalgebra::{SVector, Vector1, Vector3};
use sat_control::{
    AntiWindup, BoxLimit, Controller, Error, LawParams, NominalGain, NormBall, OutputFeedbackLoop,
    Pid, PidParams, Reference, SaturatedLaw, Saturation, SmoothSat, Status, tuning,
};

use test_support::SplitMix64 as Rng;

fn v3<T: Scalar>(a: [f64; 3]) -> SVector<T, 3> {
    Vector3::new(to(a[0]), to(a[1]), to(a[2]))
}

fn finite<T: Scalar, const N: usize>(v: &SVector<T, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Hostile calls in the default campaigns (spread over their entry points): 1e5 optimised (and in the
/// `mutants` profile, which has no debug assertions), 2e3 with debug assertions (unoptimised);
/// the ignored `full` tests run `test_support::FULL_CAMPAIGN`.
fn quick() -> usize {
    test_support::by_profile(100_000, 2_000)
}

// ------------------------------------------------------------ absurd finite inputs, one each

const M: f64 = 1.3;
const H: f64 = 2e-3;

fn pid_params() -> PidParams<1> {
    let g = tuning::pid_triple_pole(M, 3.0).unwrap();
    PidParams::<1>::uniform(g.kp, g.ki, g.kd, 10.0, H)
        .with_derivative_filter(0.01)
        .with_anti_windup(AntiWindup::BackCalculation { tracking_time: 0.3 })
}

/// Flies a PID on `m ẍ = u` from `x0` for `seconds`; returns (x, v, last output).
fn fly_pid<T: Scalar>(pid: &mut Pid<T, 1>, x0: f64, seconds: f64) -> (f64, f64, f64) {
    let (mut x, mut v, mut u) = (x0, 0.0, 0.0);
    for _ in 0..(seconds / H) as usize {
        let cmd = pid.update(&Vector1::new(to(x)), &Reference::zero(), to(H));
        assert!(finite(&cmd.u));
        u = cmd.u[0].into();
        let a = u / M;
        x += v * H + 0.5 * a * H * H;
        v += a * H;
    }
    (x, v, u)
}

/// `set_gains` with `kp = 1e300` (1e30 in f32) is refused, naming `kp`, and changes nothing: the
/// output a moment later, through 10 s of zero error, is the one a PID that never saw the
/// request gives (a bumpless transfer to such a gain would have loaded the integral to its
/// clamp and pinned the output at a limit). A detour through the largest gains accepted comes
/// back in closed loop like a clean twin.
fn pid_gain_detour_recovers<T: Scalar>() {
    let p = pid_params();
    let mut pid = Pid::<T, 1>::new(&p).unwrap();
    pid.reset(&Vector1::new(to(0.1))).unwrap();
    pid.update(&Vector1::new(to(0.1)), &Reference::zero(), to(H));
    let mut twin = pid;
    let huge: f64 = if core::mem::size_of::<T>() == 4 {
        1e30
    } else {
        1e300
    };
    let before = pid;
    assert_eq!(
        pid.set_gains([huge], p.ki, p.kd),
        Err(Error::OutOfRange("kp"))
    );
    assert_eq!(pid, before);
    for _ in 0..(10.0 / H) as usize {
        let u = pid.update(&Vector1::new(to(0.0)), &Reference::zero(), to(H));
        let ut = twin.update(&Vector1::new(to(0.0)), &Reference::zero(), to(H));
        assert_eq!(u, ut);
    }
    // The largest kp accepted, one update, back: the loop comes back like a clean twin.
    let span = p.output_max[0] - p.output_min[0];
    let eps = if core::mem::size_of::<T>() == 4 {
        f64::from(f32::EPSILON)
    } else {
        f64::EPSILON
    };
    let kp_max = 0.5 * span / eps;
    pid.reset(&Vector1::new(to(0.1))).unwrap();
    pid.set_gains([kp_max], p.ki, p.kd).unwrap();
    pid.update(&Vector1::new(to(0.1)), &Reference::zero(), to(H));
    pid.set_gains(p.kp, p.ki, p.kd).unwrap();
    let i: f64 = pid.integral()[0].into();
    assert!(
        i.abs() <= 10.0,
        "integral {i} outside [min − bias, max − bias]"
    );
    // Closed loop: back within 1 mm and 1e-2 of the output of a clean twin in 15 s.
    let (x, _, u) = fly_pid(&mut pid, 0.1, 15.0);
    let mut twin = Pid::<T, 1>::new(&p).unwrap();
    twin.reset(&Vector1::new(to(0.1))).unwrap();
    let (xt, _, ut) = fly_pid(&mut twin, 0.1, 15.0);
    assert!(
        (x - xt).abs() < 1e-3 && (u - ut).abs() < 1e-2,
        "{x} vs {xt}, {u} vs {ut}"
    );
}
for_f32_f64!(pid_gain_detour_recovers);

/// Repeated accepted outliers (1e30 in f64, 1e20 in f32) drive
/// the derivative filter; recovery within the stated bound `T_f·ln(kd·|Δy|/(h·tol))` plus
/// the loop's settling.
fn pid_recovers_from_outliers<T: Scalar>() {
    let p = pid_params();
    let mut pid = Pid::<T, 1>::new(&p).unwrap();
    pid.reset(&Vector1::new(to(0.2))).unwrap();
    let outlier = if core::mem::size_of::<T>() == 4 {
        1e20
    } else {
        1e30
    };
    for k in 0..50 {
        let y = if k % 2 == 0 { outlier } else { -outlier };
        let cmd = pid.update(&Vector1::new(to(y)), &Reference::zero(), to(H));
        assert!(finite(&cmd.u) && cmd.u[0].abs() <= to(10.0));
        assert!(
            cmd.status.is_fresh(),
            "an in-range outlier is a legal sample"
        );
    }
    // T_f·ln(kd·2·outlier/(h·1e-3)) ≈ 0.01·ln(4e37) ≈ 0.9 s, plus 10 s of settling.
    let (x, v, _) = fly_pid(&mut pid, 0.2, 12.0);
    assert!(x.abs() < 1e-3 && v.abs() < 1e-2, "x {x} v {v}");
}
for_f32_f64!(pid_recovers_from_outliers);

/// A `dt` of 1e-310 is blamed on the time step, not the measurement.
#[test]
fn pid_blames_the_time_step() {
    let mut pid = Pid::<f64, 1>::new(&pid_params()).unwrap();
    pid.reset(&Vector1::new(0.0)).unwrap();
    let cmd = pid.update(&Vector1::new(1.0), &Reference::zero(), 1e-310);
    assert_eq!(cmd.status, Status::HeldInvalidTimeStep);
    let (lo, hi) = pid.time_step_range();
    assert!(lo > 0.0 && lo < 1e-15 && hi > 1e10);
    let cmd = pid.update(&Vector1::new(1.0), &Reference::zero(), lo);
    assert!(cmd.status.is_fresh());
    let cmd = pid.update(&Vector1::new(f64::MAX), &Reference::zero(), H);
    assert_eq!(cmd.status, Status::HeldMeasurementRejected);
    let cmd = pid.update(
        &Vector1::new(0.0),
        &Reference::hold(Vector1::new(-1.7e308)),
        H,
    );
    assert_eq!(cmd.status, Status::HeldReferenceRejected);
}

fn cascaded_loop<T: Scalar>() -> OutputFeedbackLoop<CascadedEhgo<T, 3>, T, 3> {
    let observer = CascadedEhgo::<T, 3>::new(
        &CascadedEhgoParams::uniform(4.0, 1.0, 0.05, H)
            .with_input_gain(InputGain::NominalMass([M; 3])),
    )
    .unwrap();
    OutputFeedbackLoop::new(observer, campaign_law())
}

/// The law of both campaign loops: `kp = 9`, `kd = 6`, bound 15, smooth saturation.
fn campaign_law<T: Scalar>() -> SaturatedLaw<T, 3> {
    let sat = SmoothSat::new(0.5).unwrap();
    SaturatedLaw::new(&LawParams::uniform(9.0, 6.0, 15.0, M), sat).unwrap()
}

fn standard_loop<T: Scalar>() -> OutputFeedbackLoop<StandardEhgo<T, 3>, T, 3> {
    let observer = StandardEhgo::<T, 3>::new(
        &StandardEhgoParams::binomial(0.05, H).with_input_gain(InputGain::NominalMass([M; 3])),
    )
    .unwrap();
    OutputFeedbackLoop::new(observer, campaign_law())
}

/// The loop blames the measurement for a measurement of −1.7e308.
fn loop_blames_the_measurement<T: Scalar>() {
    let mut control = cascaded_loop::<T>();
    control.tick(&Vector3::zeros(), &Reference::zero());
    let big: f64 = if core::mem::size_of::<T>() == 4 {
        -3e38
    } else {
        -1.7e308
    };
    let cmd = control.tick(&v3([big, 0.0, 0.0]), &Reference::zero());
    assert_eq!(cmd.status, Status::HeldMeasurementRejected);
    let cmd = control.tick(&Vector3::zeros(), &Reference::hold(v3([big, 0.0, 0.0])));
    assert_eq!(cmd.status, Status::HeldReferenceRejected);
    // Beyond the stated range but representable: refused like NaN, and reset says why.
    let beyond: f64 = control.input_limit().into();
    let beyond = beyond * 4.0;
    assert_eq!(
        control
            .tick(&v3([beyond, 0.0, 0.0]), &Reference::zero())
            .status,
        Status::HeldMeasurementRejected
    );
    assert_eq!(
        control.reset(&v3([beyond, 0.0, 0.0])),
        Err(Error::InputOutOfRange("measurement"))
    );
}
for_f32_f64!(loop_blames_the_measurement);

/// `reset(&[1e306])` is refused (accepted, it would hold u = 0 for ever), and the loop keeps
/// controlling.
#[test]
fn loop_reset_is_not_a_trap() {
    let mut control = cascaded_loop::<f64>();
    assert_eq!(
        control.reset(&Vector3::new(1e306, 0.0, 0.0)),
        Err(Error::InputOutOfRange("measurement"))
    );
    let (x, _) = fly_loop(&mut control, 0.3, 10.0);
    assert!(x.abs() < 1e-3, "x {x}");
}

/// Flies a loop on three disturbed double integrators from `x0` for `seconds`.
fn fly_loop<T: Scalar, C: Controller<T, 3>>(control: &mut C, x0: f64, seconds: f64) -> (f64, f64) {
    let mut x = [x0, -x0, 0.5 * x0];
    let mut v = [0.0; 3];
    let mut u0 = 0.0;
    for _ in 0..(seconds / H) as usize {
        let cmd = control.tick(&v3(x), &Reference::zero());
        assert!(finite(&cmd.u));
        for i in 0..3 {
            let u: f64 = cmd.u[i].into();
            assert!(u.abs() <= 15.0 * 1.5 + 1e-3);
            let a = (u + 2.0) / M;
            x[i] += v[i] * H + 0.5 * a * H * H;
            v[i] += a * H;
        }
        u0 = cmd.u[0].into();
    }
    (x.iter().fold(0.0_f64, |m, c| m.max(c.abs())), u0)
}

/// `report_applied(1e300)` is refused (accepted, it would take ≈ 23 s of full authority in
/// the wrong direction to forget); a report at the limit is forgotten at the
/// observer's speed.
fn loop_report_applied_is_bounded<T: Scalar>() {
    let mut control = cascaded_loop::<T>();
    let (x, _) = fly_loop(&mut control, 0.3, 6.0);
    assert!(x < 1e-3);
    let huge: f64 = if core::mem::size_of::<T>() == 4 {
        1e30
    } else {
        1e300
    };
    assert_eq!(
        control.report_applied(&v3([huge, 0.0, 0.0])),
        Err(Error::InputOutOfRange("applied"))
    );
    control.report_applied(&v3([150.0, -150.0, 150.0])).unwrap();
    // One 10·B impulse over 2 ms: the vehicle is back within 1 mm in 3 s.
    let (x, _) = fly_loop(&mut control, 0.0, 3.0);
    assert!(x < 1e-3, "x {x}");
}
for_f32_f64!(loop_report_applied_is_bounded);

/// The PID's `report_applied` refuses what is beyond its applied range or not finite.
#[test]
fn pid_report_applied_is_bounded() {
    let mut pid = Pid::<f64, 1>::new(&pid_params()).unwrap();
    pid.reset(&Vector1::new(0.0)).unwrap();
    assert_eq!(
        pid.applied_range(),
        (Vector1::new(-30.0), Vector1::new(30.0))
    );
    assert_eq!(
        pid.report_applied(&Vector1::new(1e300)),
        Err(Error::InputOutOfRange("applied"))
    );
    assert_eq!(
        pid.report_applied(&Vector1::new(f64::NAN)),
        Err(Error::NonFiniteInput)
    );
    pid.report_applied(&Vector1::new(30.0)).unwrap();
}

/// This crate's constructors refuse parameters the chosen float type cannot represent.
#[test]
fn constructors_refuse_what_they_cannot_represent() {
    assert_eq!(SmoothSat::<f32>::new(1e-46), Err(Error::OutOfRange("h_s")));
    assert!(SmoothSat::<f64>::new(1e-46).is_ok());
    assert_eq!(
        BoxLimit::<f32, 3>::new([1e39; 3]),
        Err(Error::OutOfRange("limits"))
    );
    assert_eq!(
        BoxLimit::<f32, 3>::new([1e-46; 3]),
        Err(Error::OutOfRange("limits"))
    );
    assert_eq!(
        NormBall::<f32, 3>::new(1e39),
        Err(Error::OutOfRange("radius"))
    );
    let ball = NormBall::<f32, 3>::new(3e38).unwrap();
    assert!(finite(&ball.saturate(&Vector3::new(
        f32::MAX,
        f32::MAX,
        1.0
    ))));
    // Tuning helpers never return Ok(∞).
    assert_eq!(
        tuning::pd_from_bandwidth(1e300, 1.0),
        Err(Error::NonFinite("kp"))
    );
    assert_eq!(
        tuning::pid_from_bandwidth(1e200, 1e100, 1.0, 1.0),
        Err(Error::NonFinite("kp"))
    );
    assert_eq!(
        tuning::pd_from_poles(-1e200, -1e200),
        Err(Error::NonFinite("kp"))
    );
    assert_eq!(
        tuning::pd_from_bandwidth(1e-200, 1.0),
        Err(Error::OutOfRange("kp"))
    );
    assert_eq!(
        tuning::min_bound(
            1e300,
            tuning::PdGains { kp: 1e300, kd: 1.0 },
            1.0,
            0.0,
            0.0,
            0.0
        ),
        Err(Error::NonFinite("bound"))
    );
    // A PID bias outside the output limits.
    let p = PidParams::<1>::uniform(1.0, 0.0, 0.0, 5.0, H).with_bias([6.0]);
    assert_eq!(
        Pid::<f64, 1>::new(&p).err(),
        Some(Error::OutOfRange("bias"))
    );
    // Limits the request arithmetic cannot carry.
    let p = PidParams::<1>::uniform(1.0, 0.0, 0.0, 1e37, H);
    assert_eq!(
        Pid::<f32, 1>::new(&p).err(),
        Some(Error::OutOfRange("output_min"))
    );
    // Gains so large that not even a unit measurement fits.
    let p = PidParams::<1>::uniform(1e36, 0.0, 0.0, 1.0, H);
    assert_eq!(
        Pid::<f32, 1>::new(&p).err(),
        Some(Error::OutOfRange("input_limit"))
    );
    // Inertia: non-symmetric and indefinite nominal inertias are refused.
    let law = |rows: [[f64; 3]; 3]| {
        SaturatedLaw::<f64, 3>::new(
            &LawParams::uniform(1.0, 1.0, 1.0, 1.0).with_nominal_gain(NominalGain::Inertia(rows)),
            SmoothSat::closed_loop_test(),
        )
        .err()
    };
    assert_eq!(
        law([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        Some(Error::OutOfRange("M0"))
    );
    assert_eq!(
        law([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]),
        Some(Error::OutOfRange("M0"))
    );
    assert_eq!(
        law([[0.02, 0.0, 0.0], [0.0, 0.03, 0.0], [0.0, 0.0, 0.04]]),
        None
    );
    // A known acceleration the law's arithmetic cannot carry.
    assert_eq!(
        SaturatedLaw::<f32, 3>::new(
            &LawParams::uniform(1.0, 1.0, 1.0, 1.0).with_known_acceleration([1e37, 0.0, 0.0]),
            SmoothSat::closed_loop_test(),
        )
        .err(),
        Some(Error::OutOfRange("known_acceleration"))
    );
}

// ------------------------------------------------------------------------ campaigns

/// `Pid::update`, `report_applied`, `reset`, `set_gains` under hostile inputs: no panic, the
/// output always finite and within the limits, the integral within its range, refusals
/// naming the right input; after each episode of 1000 inputs, recovery to a clean twin.
fn pid_campaign<T: Scalar>(inputs: usize, seed: u64) {
    let mut rng = Rng::new(seed);
    let p = pid_params();
    let mut pid = Pid::<T, 1>::new(&p).unwrap();
    pid.reset(&Vector1::new(to(0.0))).unwrap();
    let limit: f64 = pid.input_limit().into();
    let episodes = inputs / 1000;
    let mut recoveries = 0;
    for episode in 0..episodes {
        for _ in 0..1000 {
            let choice = rng.next_u64() % 8;
            match choice {
                0..=4 => {
                    let y = rng.mixed(1.0);
                    let r = rng.mixed(1.0);
                    let dt = if rng.next_u64().is_multiple_of(4) {
                        rng.mixed(1.0)
                    } else {
                        H
                    };
                    let cmd = pid.update(
                        &Vector1::new(to(y)),
                        &Reference::hold(Vector1::new(to(r))),
                        to(dt),
                    );
                    let u: f64 = cmd.u[0].into();
                    assert!(u.is_finite() && u.abs() <= 10.0, "u {u}");
                    let yt: f64 = to::<T>(y).into();
                    if cmd.status.is_fresh() {
                        assert!(yt.abs() <= limit);
                    }
                }
                5 => {
                    let a = rng.mixed(40.0);
                    let res = pid.report_applied(&Vector1::new(to(a)));
                    let at: f64 = to::<T>(a).into();
                    assert_eq!(res.is_ok(), at.abs() <= 30.0, "{a}: {res:?}");
                }
                6 => {
                    let y = rng.mixed(1.0);
                    let res = pid.reset(&Vector1::new(to(y)));
                    let yt: f64 = to::<T>(y).into();
                    assert_eq!(res.is_ok(), yt.abs() <= limit, "{y}: {res:?}");
                    if !yt.is_finite() {
                        assert_eq!(res, Err(Error::NonFiniteInput));
                    }
                }
                _ => {
                    let k = rng.mixed(100.0);
                    if pid.set_gains([k], p.ki, p.kd).is_err() {
                        pid.set_gains(p.kp, p.ki, p.kd).unwrap();
                    }
                }
            }
            let i: f64 = pid.integral()[0].into();
            assert!(i.is_finite() && i.abs() <= 10.0, "integral {i}");
        }
        pid.set_gains(p.kp, p.ki, p.kd).unwrap();
        if episode.is_multiple_of(10) {
            // Recovery bound of the PID's state: T_f·ln(kd·2·input_limit/(h·1e-3)) ≤ 0.01·700 s
            // (an accepted measurement near ±1e229 leaves a derivative near 1e231, which holds
            // the output at a limit until it has decayed). The plant is held at x0 meanwhile:
            // flown, 7 s of full authority would carry it further than the loop can bring it
            // back in the settling time. Then the closed loop settles.
            for _ in 0..(7.0 / H) as usize {
                pid.update(&Vector1::new(to(0.2)), &Reference::zero(), to(H));
            }
            let (x, v, _) = fly_pid(&mut pid, 0.2, 15.0);
            assert!(
                x.abs() < 1e-3 && v.abs() < 1e-2,
                "episode {episode}: x {x} v {v}"
            );
            recoveries += 1;
        }
    }
    assert!(recoveries > 0);
}

test_support::hostile_campaign!(campaign_pid, pid_campaign, quick: quick(),
    seeds: [16, 16, 1616, 1617], run: "1e6 hostile calls: cargo test --profile ci-test -p sat-control --test sat_control -- --ignored hostile_inputs::campaigns");

/// `OutputFeedbackLoop::tick`, `report_applied`, `reset` with both observers: no panic, every
/// command finite and within `B(1 + h_s)`; after each episode, recovery within 10 s.
fn loop_campaign<T: Scalar, O: ehgo::ChannelObserver<T, 3>>(
    mut control: OutputFeedbackLoop<O, T, 3>,
    inputs: usize,
    seed: u64,
) {
    let mut rng = Rng::new(seed);
    let episodes = inputs / 500;
    for episode in 0..episodes {
        for _ in 0..500 {
            match rng.next_u64() % 6 {
                0..=2 => {
                    let y = rng.mixed_array::<3>(1.0);
                    let cmd = control.tick(&v3(y), &Reference::zero());
                    assert!(cmd.u.iter().all(|u| u.is_finite() && u.abs() <= to(22.5)));
                }
                3 => {
                    let r = rng.mixed_array::<3>(1.0);
                    let cmd = control.tick(&Vector3::zeros(), &Reference::hold(v3(r)));
                    assert!(cmd.u.iter().all(|u| u.is_finite() && u.abs() <= to(22.5)));
                }
                4 => {
                    let a = v3::<T>(rng.mixed_array::<3>(200.0));
                    let res = control.report_applied(&a);
                    let limit = control.applied_limit();
                    let within = a.iter().zip(limit.iter()).all(|(x, l)| x.abs() <= *l);
                    assert_eq!(res.is_ok(), within, "{a:?}: {res:?}");
                }
                _ => {
                    let y = v3::<T>(rng.mixed_array::<3>(1.0));
                    let res = control.reset(&y);
                    let within = y.iter().all(|x| x.abs() <= control.input_limit());
                    assert_eq!(res.is_ok(), within, "{y:?}: {res:?}");
                }
            }
        }
        if episode.is_multiple_of(20) {
            let (x, _) = fly_loop(&mut control, 0.3, 10.0);
            assert!(x < 2e-3, "episode {episode}: x {x}");
        }
    }
}

/// [`loop_campaign`] with the cascaded loop on `seed`, then the standard one on `seed + 1`.
fn both_loops_campaign<T: Scalar>(inputs: usize, seed: u64) {
    loop_campaign(cascaded_loop::<T>(), inputs, seed);
    loop_campaign(standard_loop::<T>(), inputs, seed + 1);
}
test_support::hostile_campaign!(campaign_loop, both_loops_campaign, quick: quick(),
    seeds: [26, 26, 2626, 2628], run: "1e6 hostile calls: cargo test --profile ci-test -p sat-control --test sat_control -- --ignored hostile_inputs::campaigns");

/// The saturations and the law's `command` on hostile vectors and estimates: always finite
/// and bounded.
fn pure_campaign<T: Scalar>(inputs: usize, seed: u64) {
    let mut rng = Rng::new(seed);
    let smooth = SmoothSat::<T>::new(0.5).unwrap();
    let boxed = BoxLimit::<T, 3>::new([1.0, 2.0, 3.0]).unwrap();
    let ball = NormBall::<T, 3>::new(2.0).unwrap();
    let law = SaturatedLaw::<T, 3>::new(&LawParams::uniform(9.0, 6.0, 15.0, M), smooth).unwrap();
    for _ in 0..inputs {
        let v = v3::<T>(rng.mixed_array::<3>(3.0));
        assert!(
            smooth
                .saturate(&v)
                .iter()
                .all(|x| x.is_finite() && x.abs() <= to(1.5))
        );
        assert!(
            boxed
                .saturate(&v)
                .iter()
                .all(|x| x.is_finite() && x.abs() <= to(3.0))
        );
        let b = ball.saturate(&v);
        assert!(finite(&b) && b.norm() <= to(2.0 + 1e-5));
        let estimate = ehgo::Estimate {
            rate: v3(rng.mixed_array::<3>(1.0)),
            disturbance: v3(rng.mixed_array::<3>(1.0)),
        };
        let reference = Reference::new(
            v3(rng.mixed_array::<3>(1.0)),
            v3(rng.mixed_array::<3>(1.0)),
            v3(rng.mixed_array::<3>(1.0)),
        );
        let cmd = law.command(&v, &estimate, &reference);
        assert!(cmd.u.iter().all(|u| u.is_finite() && u.abs() <= to(22.5)));
    }
}

test_support::hostile_campaign!(campaign_saturations_and_law, pure_campaign, quick: quick(),
    seeds: [36, 36, 3636, 3637], run: "1e6 hostile inputs per entry point: cargo test --profile ci-test -p sat-control --test sat_control -- --ignored hostile_inputs::campaigns");
