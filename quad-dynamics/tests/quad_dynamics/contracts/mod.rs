//! Small contracts of the public types: what `is_finite` and `is_clean` say, the gust window's
//! ramp times, and the refusal of parameters the float type can only hold as a subnormal.

use nalgebra::Vector3;
use quad_dynamics::{
    Error, GustWindow, QuadParams, Quadrotor, RigidBodyState, SplitMix64, StepReport, TimeGated,
    Turbulence, WindField,
};
use test_support::edited;

mod steps_wrenches_and_draws;

/// The seventeen numbers of a state, in the order position, velocity, attitude (i, j, k, w),
/// body rate, rotor speeds.
fn component(s: &RigidBodyState<f64>, k: usize) -> f64 {
    match k {
        0..3 => s.position[k],
        3..6 => s.velocity[k - 3],
        6..10 => s.attitude.coords[k - 6],
        10..13 => s.body_rate[k - 10],
        _ => s.rotor_speed[k - 13],
    }
}

/// `s` with component `k` (as in [`component`]) set to `v`.
fn with(s: &RigidBodyState<f64>, k: usize, v: f64) -> RigidBodyState<f64> {
    let mut s = *s;
    match k {
        0..3 => s.position[k] = v,
        3..6 => s.velocity[k - 3] = v,
        6..10 => {
            let mut coords = s.attitude.coords;
            coords[k - 6] = v;
            s.attitude =
                nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::from(coords));
        }
        10..13 => s.body_rate[k - 10] = v,
        _ => s.rotor_speed[k - 13] = v,
    }
    s
}

/// Every component and every pair of components (a check folded over a vector must not
/// let two bad entries cancel).
fn spoilt(
    good: &RigidBodyState<f64>,
    bad: impl Fn(usize) -> f64,
) -> Vec<(String, RigidBodyState<f64>)> {
    let mut out = Vec::new();
    for a in 0..17 {
        out.push((format!("{a}"), with(good, a, bad(a))));
        for b in a + 1..17 {
            out.push((format!("{a}, {b}"), with(&with(good, a, bad(a)), b, bad(b))));
        }
    }
    out
}

#[test]
fn a_state_is_finite_only_when_every_component_is() {
    let good = RigidBodyState::<f64>::at_rest(Vector3::new(1.0, 2.0, 3.0));
    assert!(good.is_finite());
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (which, s) in spoilt(&good, |_| bad) {
            assert!(!s.is_finite(), "components {which} = {bad}");
        }
    }
}

/// `accepts` takes a state exactly when each of its seventeen numbers is in its stated range,
/// the edges included, and refuses it when any one or any two are not (NaN, or just beyond).
#[test]
fn a_state_is_accepted_only_when_every_component_is_in_range() {
    let p = QuadParams::paper_drone();
    let q = Quadrotor::<f64>::new(p).unwrap();
    let mut good = q.hover_state(Vector3::new(1.0, -2.0, 3.0), 0.4);
    good.velocity = Vector3::new(0.5, -0.25, 0.125);
    good.body_rate = Vector3::new(0.1, -0.2, 0.3);
    assert!(q.accepts(&good));
    // Each component's bound (the attitude's coordinates are judged by the norm, [0.5, 2]).
    let bound = |k: usize| match k {
        0..3 => 1e6,
        3..6 => q.velocity_limit(),
        6..10 => 2.0,
        10..13 => q.rate_limit(),
        _ => p.rotor_speed_max,
    };
    // An attitude whose only non-zero coordinate is `k`: its norm is that coordinate.
    let mut unit = good;
    unit.attitude =
        nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(0.0, 0.0, 0.0, 0.0));
    for k in 0..17 {
        // At the edge: accepted (for the attitude, a quaternion of norm exactly 2 or ½).
        let edge = if (6..10).contains(&k) {
            with(&unit, k, bound(k))
        } else {
            with(&good, k, bound(k))
        };
        assert!(q.accepts(&edge), "component {k} at its bound");
        if (6..10).contains(&k) {
            assert!(q.accepts(&with(&unit, k, 0.5)), "component {k} at ½");
            assert!(!q.accepts(&with(&unit, k, 0.49)), "component {k} below ½");
        } else if k >= 13 {
            assert!(
                q.accepts(&with(&good, k, p.rotor_speed_min)),
                "rotor {k} at its minimum"
            );
            assert!(
                !q.accepts(&with(&good, k, p.rotor_speed_min - 1.0)),
                "rotor {k} below"
            );
        } else {
            assert!(
                q.accepts(&with(&good, k, -bound(k))),
                "component {k} at minus its bound"
            );
        }
        assert!(component(&edge, k) == bound(k));
    }
    let beyond = |k: usize| {
        if (6..10).contains(&k) {
            3.0
        } else {
            bound(k) * (1.0 + 1e-9)
        }
    };
    for (which, s) in spoilt(&good, beyond)
        .into_iter()
        .chain(spoilt(&good, |_| f64::NAN))
    {
        assert!(!q.accepts(&s), "components {which}: {s:?}");
    }
}

fn clean_report() -> StepReport<f64> {
    edited(StepReport::default(), |p| p.substeps = 1)
}

#[test]
fn a_report_is_clean_only_when_nothing_was_clamped_or_rejected() {
    assert!(clean_report().is_clean());
    let flags: [fn(&mut StepReport<f64>); 6] = [
        |r| r.command_nonfinite[2] = true,
        |r| r.command_clamped[0] = true,
        |r| r.wrench_rejected = true,
        |r| r.wind_rejected = true,
        |r| r.dt_rejected = true,
        |r| r.state_rejected = true,
    ];
    for (k, raise) in flags.iter().enumerate() {
        let mut r = clean_report();
        raise(&mut r);
        assert!(!r.is_clean(), "flag {k}");
    }
}

#[test]
fn the_gust_window_ramps_over_its_own_durations() {
    // Start 1 s, ramp up 2 s, hold 3 s, ramp down 4 s: the 1 − cos ramps are at one half
    // mid-way through each ramp, whatever its length.
    let w = GustWindow::<f64>::new(1.0, 2.0, 3.0, 4.0).expect("valid");
    assert_eq!(w.factor(0.5), 0.0);
    assert!((w.factor(2.0) - 0.5).abs() < 1e-12);
    assert_eq!(w.factor(4.5), 1.0);
    assert!((w.factor(8.0) - 0.5).abs() < 1e-12);
    // A quarter into the ramp down: ½(1 + cos(π/4)).
    let quarter = 0.5 * (1.0 + core::f64::consts::FRAC_PI_4.cos());
    assert!((w.factor(7.0) - quarter).abs() < 1e-12);
    assert_eq!(w.factor(10.5), 0.0);
}

#[test]
fn a_coefficient_that_is_subnormal_in_the_float_type_is_refused() {
    // 5e-39 is a normal f64 but a subnormal f32 (smallest normal 1.18e-38): refused in f32
    // only; the smallest normal f32 itself is accepted; zero stays allowed.
    for (value, f32_ok) in [
        (5e-39, false),
        (f64::from(f32::MIN_POSITIVE), true),
        (0.0, true),
    ] {
        let mut params = QuadParams::paper_drone();
        params.rotor_drag = value;
        let f32_model = Quadrotor::<f32>::new(params);
        assert_eq!(f32_model.is_ok(), f32_ok, "rotor_drag {value:e}");
        if !f32_ok {
            assert_eq!(f32_model.err(), Some(Error::OutOfRange("rotor_drag")));
        }
        assert!(
            Quadrotor::<f64>::new(params).is_ok(),
            "rotor_drag {value:e}"
        );
    }
}

#[test]
fn a_gated_field_is_scaled_by_the_window_factor() {
    // Half-way up a 2 s ramp the factor is ½: a 4 m/s constant wind blows at 2 m/s.
    let gated = TimeGated {
        inner: Vector3::new(4.0, 0.0, -2.0),
        window: GustWindow::<f64>::new(1.0, 2.0, 3.0, 4.0).expect("valid"),
    };
    let v = gated.velocity(&Vector3::zeros(), 2.0);
    assert!((v - Vector3::new(2.0, 0.0, -1.0)).norm() < 1e-12, "{v}");
    assert_eq!(gated.velocity(&Vector3::zeros(), 0.0), Vector3::zeros());
}

#[test]
fn turbulence_is_the_documented_first_order_recursion_on_its_normal_stream() {
    // u_{k+1} = a·u_k + √(1 − a²)·σ⊙n_k, a = e^{−Δt/τ}, n_k three normals per step from
    // SplitMix64(seed), from u_0 = 0; the wind is mean + u.
    let (sigma, tau, dt, seed) = (Vector3::new(0.5, 1.0, 2.0), 0.8, 0.01, 7);
    let mean = Vector3::new(3.0, 0.0, 0.0);
    let mut turbulence = Turbulence::<f64>::new(mean, sigma, tau, dt, seed).expect("valid");
    let mut normals = SplitMix64::new(seed);
    let a = (-dt / tau).exp();
    let gain = (1.0 - a * a).sqrt();
    let mut expected = Vector3::zeros();
    for _ in 0..3 {
        let n = Vector3::new(
            normals.normal::<f64>(),
            normals.normal::<f64>(),
            normals.normal::<f64>(),
        );
        expected = expected * a + sigma.component_mul(&n) * gain;
        turbulence.advance();
        assert!((turbulence.deviation() - expected).norm() < 1e-12);
        let wind = turbulence.velocity(&Vector3::zeros(), 0.0);
        assert!((wind - (mean + expected)).norm() < 1e-12);
    }
}

/// Turbulence draws its normals from any `NormalSource`: the seeded constructor is the
/// workspace's `SplitMix64` through `with_source`, sample for sample, and a user's own source
/// (here a replayed recording) drives the same recursion.
#[test]
fn turbulence_runs_on_a_source_of_the_users_choosing() {
    use quad_dynamics::{BoxMuller, NormalSource};
    let (mean, sigma, tau, dt) = (
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.5, 1.0, 2.0),
        0.8,
        0.01,
    );
    let mut seeded = Turbulence::<f64>::new(mean, sigma, tau, dt, 11).expect("valid");
    let mut sourced = Turbulence::<f64, _>::with_source(mean, sigma, tau, dt, SplitMix64::new(11))
        .expect("valid");
    for _ in 0..50 {
        seeded.advance();
        sourced.advance();
        assert_eq!(seeded.deviation(), sourced.deviation());
    }

    /// A recording of normals, replayed in order.
    struct Replay(core::array::IntoIter<f64, 6>);
    impl NormalSource<f64> for Replay {
        fn standard_normal(&mut self) -> f64 {
            self.0.next().unwrap_or(0.0)
        }
    }
    let recorded = [1.0, -1.0, 0.5, 2.0, 0.0, -0.5];
    let mut replayed =
        Turbulence::<f64, _>::with_source(mean, sigma, tau, dt, Replay(recorded.into_iter()))
            .expect("valid");
    let (a, gain) = ((-dt / tau).exp(), (1.0 - (-dt / tau).exp().powi(2)).sqrt());
    replayed.advance();
    let first = sigma.component_mul(&Vector3::new(1.0, -1.0, 0.5)) * gain;
    assert!((replayed.deviation() - first).norm() < 1e-15);
    replayed.advance();
    let second = first * a + sigma.component_mul(&Vector3::new(2.0, 0.0, -0.5)) * gain;
    assert!((replayed.deviation() - second).norm() < 1e-15);

    // A `rand_core` generator through Box–Muller works as well, and stays finite.
    let mut boxed =
        Turbulence::<f32, _>::with_source(mean, sigma, tau, dt, BoxMuller::new(SplitMix64::new(3)))
            .expect("valid");
    for _ in 0..1000 {
        boxed.advance();
    }
    assert!(
        boxed
            .deviation()
            .iter()
            .all(|v| v.is_finite() && v.abs() < 20.0)
    );
}

/// A step that leaves the rate range is refused even when the angles stay in theirs (and the
/// reverse case is covered by the angle range's own test).
#[test]
fn an_euler_step_that_leaves_the_rate_range_is_refused() {
    use quad_dynamics::{EulerModel, EulerState, EulerTorque};
    let model = EulerModel::<f64>::new(nalgebra::Matrix3::from_diagonal(&Vector3::new(
        0.02, 0.02, 0.04,
    )))
    .unwrap();
    let state = EulerState {
        angles: Vector3::zeros(),
        rates: Vector3::new(9.9e3, 0.0, 0.0),
    };
    // 1e6 N·m on 0.02 kg·m²: 5e7 rad/s² for 1 ms takes the rate to ~6e4 rad/s, beyond 1e4,
    // while the angle moves by ~35 rad, well inside 1e4.
    let torque = EulerTorque::Generalized(Vector3::new(1e6, 0.0, 0.0));
    assert_eq!(
        model.step(&state, &torque, 1e-3),
        Err(Error::OutOfRange("dt"))
    );
    // The same step with a small torque is fine.
    let gentle = EulerTorque::Generalized(Vector3::new(1.0, 0.0, 0.0));
    assert!(model.step(&state, &gentle, 1e-3).is_ok());
}

/// `Clipping::any` is true when any one flag is.
#[test]
fn clipping_is_any_of_its_flags() {
    use quad_dynamics::Clipping;
    let none = Clipping::default();
    assert!(!none.any());
    let flags: [fn(&mut Clipping); 5] = [
        |c| c.thrust = true,
        |c| c.roll_pitch = true,
        |c| c.yaw = true,
        |c| c.nonfinite = true,
        |c| c.out_of_range = true,
    ];
    for (k, set) in flags.iter().enumerate() {
        let mut c = none;
        set(&mut c);
        assert!(c.any(), "flag {k}");
    }
}

fn mixer(priority: quad_dynamics::Priority) -> quad_dynamics::Mixer<f64> {
    quad_dynamics::Mixer::new(&QuadParams::paper_drone())
        .unwrap()
        .with_priority(priority)
}

/// Each clipping flag is set for what was given up, and only for that.
#[test]
fn the_mixer_flags_exactly_what_it_gives_up() {
    use quad_dynamics::{Priority, ThrustTorque};
    for priority in [Priority::RollPitchOverThrust, Priority::ThrustOverRollPitch] {
        let m = mixer(priority);
        let (lo, hi) = m.thrust_limits();
        let hover = 2.0 * (lo + hi);
        // Feasible: nothing flagged.
        let a = m.allocate(&ThrustTorque::new(hover, Vector3::new(0.05, -0.03, 0.01)));
        assert!(!a.clipped.any(), "{priority:?}: {:?}", a.clipped);
    }
    // Thrust beyond the rotors' total with a diagonal roll/pitch: the collective moves down
    // to make room, which leaves one rotor pair room for a yaw of one sign. That yaw is
    // achieved in full and not flagged; the thrust is flagged.
    let m = mixer(Priority::RollPitchOverThrust);
    let (_, hi) = m.thrust_limits();
    let mut achieved_in_full = 0;
    for yaw in [0.02, -0.02] {
        let a = m.allocate(&ThrustTorque::new(4.2 * hi, Vector3::new(0.3, 0.3, yaw)));
        assert!(a.clipped.thrust, "{yaw}: {:?}", a.clipped);
        // Roll/pitch comes first: it is met and never flagged.
        assert!(
            !a.clipped.roll_pitch,
            "{yaw}: {:?} {:?}",
            a.clipped, a.achieved
        );
        if (a.achieved.torque.z - yaw).abs() < 1e-9 {
            achieved_in_full += 1;
            assert!(!a.clipped.yaw, "{yaw}: {:?} {:?}", a.clipped, a.achieved);
        } else {
            assert!(a.clipped.yaw, "{yaw}: {:?} {:?}", a.clipped, a.achieved);
        }
    }
    assert_eq!(achieved_in_full, 1);
}

/// With thrust first, a roll/pitch demand that does not fit is scaled, keeping its direction,
/// and flagged; a diagonal demand (which leaves two rotors without a roll/pitch share) keeps a
/// non-zero share too.
#[test]
fn thrust_first_scales_roll_and_pitch_keeping_their_direction() {
    use quad_dynamics::{Priority, ThrustTorque};
    let m = mixer(Priority::ThrustOverRollPitch);
    let (lo, hi) = m.thrust_limits();
    let collective = 4.0 * (lo + 0.9 * (hi - lo));
    for (roll, pitch) in [(3.0, 0.0), (2.0, 2.0), (-1.5, 1.5)] {
        let a = m.allocate(&ThrustTorque::new(
            collective,
            Vector3::new(roll, pitch, 0.0),
        ));
        assert!(a.clipped.roll_pitch, "({roll}, {pitch}): {:?}", a.clipped);
        assert!(!a.clipped.thrust, "({roll}, {pitch}): {:?}", a.clipped);
        assert!((a.achieved.thrust - collective).abs() < 1e-9 * collective);
        let got = Vector3::new(a.achieved.torque.x, a.achieved.torque.y, 0.0);
        let asked = Vector3::new(roll, pitch, 0.0);
        assert!(
            got.norm() > 0.05 * asked.norm(),
            "({roll}, {pitch}): {got:?}"
        );
        assert!(got.norm() < asked.norm());
        assert!(
            got.cross(&asked).norm() < 1e-9 * asked.norm() * got.norm() + 1e-12,
            "direction kept: {got:?}"
        );
    }
}
