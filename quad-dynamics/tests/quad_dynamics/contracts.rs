//! Small contracts of the public types: what `is_finite` and `is_clean` say, the gust window's
//! ramp times, and the refusal of parameters the float type can only hold as a subnormal.

use nalgebra::Vector3;
use quad_dynamics::{
    Error, GustWindow, QuadParams, Quadrotor, RigidBodyState, SplitMix64, StepReport, TimeGated,
    Turbulence, WindField,
};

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
    StepReport {
        energy: 0.0,
        substeps: 1,
        command_nonfinite: [false; 4],
        command_clamped: [false; 4],
        wrench_rejected: false,
        wind_rejected: false,
        dt_rejected: false,
        state_rejected: false,
    }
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
        if (a.achieved.torque.z - yaw).abs() < 1e-9 {
            achieved_in_full += 1;
            assert!(!a.clipped.yaw, "{yaw}: {:?} {:?}", a.clipped, a.achieved);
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

/// Sub-steps see the wind at their own times: one 20 ms step through the start of a gust
/// equals twenty 1 ms steps (each one sub-step) to rounding, and differs from the calm flight.
#[test]
fn sub_steps_advance_the_wind_time() {
    let quad = Quadrotor::<f64>::new(QuadParams {
        max_step: 1e-3,
        ..QuadParams::paper_drone()
    })
    .unwrap();
    let gust = TimeGated {
        inner: Vector3::new(8.0, 0.0, 0.0),
        window: GustWindow::new(0.005, 0.004, 1.0, 0.004).unwrap(),
    };
    let start = quad.hover_state(Vector3::zeros(), 0.0);
    let inputs = quad.hover_inputs();
    let (once, _) = quad.step(&start, &inputs, &gust, 0.0, 0.02);
    let mut many = start;
    for k in 0..20 {
        many = quad
            .step(&many, &inputs, &gust, f64::from(k) * 1e-3, 1e-3)
            .0;
    }
    assert!(
        (once.velocity - many.velocity).norm() < 1e-9,
        "{:?} vs {:?}",
        once.velocity,
        many.velocity
    );
    let (calm, _) = quad.step(&start, &inputs, &quad_dynamics::Calm, 0.0, 0.02);
    assert!((once.velocity - calm.velocity).norm() > 1e-4);
}

/// An external wrench is refused when its force or its torque alone exceeds its limit.
#[test]
fn an_external_wrench_beyond_either_limit_is_refused() {
    use quad_dynamics::{Inputs, Wrench};
    let params = QuadParams::paper_drone();
    let quad = Quadrotor::<f64>::new(params).unwrap();
    let start = quad.hover_state(Vector3::zeros(), 0.0);
    let with = |external: Wrench<f64>| Inputs {
        external,
        ..quad.hover_inputs()
    };
    let (mf, mt) = (params.max_external_force, params.max_external_torque);
    for (wrench, refused) in [
        (
            Wrench::body(Vector3::new(0.5 * mf, 0.0, 0.0), Vector3::zeros()),
            false,
        ),
        (
            Wrench::body(Vector3::zeros(), Vector3::new(0.0, 0.5 * mt, 0.0)),
            false,
        ),
        (
            Wrench::body(Vector3::new(1.01 * mf, 0.0, 0.0), Vector3::zeros()),
            true,
        ),
        (
            Wrench::body(Vector3::zeros(), Vector3::new(0.0, 1.01 * mt, 0.0)),
            true,
        ),
        (
            Wrench::body(
                Vector3::new(1.5, 0.0, 0.0),
                Vector3::new(0.0, 0.0, 1.5 * mt),
            ),
            true,
        ),
    ] {
        let (_, report) = quad.step(&start, &with(wrench), &quad_dynamics::Calm, 0.0, 1e-3);
        assert_eq!(report.wrench_rejected, refused, "{wrench:?}");
    }
}

/// A wrench is refused for a NaN or ±∞ in any of its nine numbers (an infinite lever with no
/// force too, and a lever whose norm overflows), and for a moment of its force about the centre of mass beyond the torque
/// limit; the limits themselves are accepted.
#[test]
fn a_wrench_with_a_non_finite_number_or_too_large_a_moment_is_refused() {
    use quad_dynamics::{Inputs, Wrench};
    let params = QuadParams::paper_drone();
    let quad = Quadrotor::<f64>::new(params).unwrap();
    let start = quad.hover_state(Vector3::zeros(), 0.0);
    let refused = |external: Wrench<f64>| {
        let inputs = Inputs {
            external,
            ..quad.hover_inputs()
        };
        quad.step(&start, &inputs, &quad_dynamics::Calm, 0.0, 1e-3)
            .1
            .wrench_rejected
    };
    let (mf, mt) = (params.max_external_force, params.max_external_torque);
    let base = Wrench::body(Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.1, 0.0, -0.2))
        .at_point(Vector3::new(0.0, 0.01, 0.09));
    assert!(!refused(base));
    for k in 0..9 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut w = base;
            match k {
                0..3 => w.force[k] = bad,
                3..6 => w.torque[k - 3] = bad,
                _ => w.point[k - 6] = bad,
            }
            assert!(refused(w), "number {k} = {bad}");
        }
    }
    let no_force = Wrench::body(Vector3::zeros(), Vector3::zeros());
    assert!(refused(no_force.at_point(Vector3::new(
        f64::INFINITY,
        0.0,
        0.0
    ))));
    // A finite lever whose norm overflows is as unusable (∞·0 again).
    assert!(refused(no_force.at_point(Vector3::new(1e300, 0.0, 0.0))));
    // The force's moment: |r|·|F| against the torque limit.
    let unit_force = Wrench::body(Vector3::new(0.0, 1.0, 0.0), Vector3::zeros());
    assert!(!refused(unit_force.at_point(Vector3::new(
        0.0,
        0.0,
        0.99 * mt
    ))));
    assert!(refused(unit_force.at_point(Vector3::new(
        0.0,
        0.0,
        1.01 * mt
    ))));
    // The limits themselves (powers of two, so that the squares are exact).
    let at_force_limit = Wrench::body(Vector3::new(0.0, 0.0, mf), Vector3::zeros());
    let at_torque_limit = Wrench::body(Vector3::zeros(), Vector3::new(mt, 0.0, 0.0));
    assert!(
        !refused(at_force_limit) && !refused(at_torque_limit),
        "{mf} {mt}"
    );
}

/// A motor efficiency of exactly one is allowed; an inertia that breaks the triangle
/// inequality on any axis is refused.
#[test]
fn efficiency_one_is_allowed_and_each_triangle_inequality_is_checked() {
    let p = QuadParams::paper_drone();
    assert!(
        Quadrotor::<f64>::new(QuadParams {
            motor_efficiency: 1.0,
            ..p
        })
        .is_ok()
    );
    assert_eq!(
        Quadrotor::<f64>::new(QuadParams {
            motor_efficiency: 1.01,
            ..p
        })
        .err(),
        Some(Error::OutOfRange("motor_efficiency"))
    );
    for inertia in [[0.1, 0.03, 0.04], [0.03, 0.1, 0.04], [0.03, 0.04, 0.1]] {
        assert_eq!(
            Quadrotor::<f64>::new(QuadParams { inertia, ..p }).err(),
            Some(Error::OutOfRange("inertia")),
            "{inertia:?}"
        );
    }
    assert!(
        Quadrotor::<f64>::new(QuadParams {
            inertia: [0.03, 0.04, 0.07],
            ..p
        })
        .is_ok()
    );
    // The limit itself (a flat body: one moment the sum of the other two) is allowed on every
    // axis; dyadic values, so that the sum is exact.
    for inertia in [
        [0.0625, 0.03125, 0.03125],
        [0.03125, 0.0625, 0.03125],
        [0.03125, 0.03125, 0.0625],
    ] {
        assert!(
            Quadrotor::<f64>::new(QuadParams { inertia, ..p }).is_ok(),
            "{inertia:?}"
        );
    }
}

/// With thrust first, a yaw the rotors cannot give is scaled and flagged, while a small
/// roll/pitch that still fits is achieved in full and not flagged.
#[test]
fn thrust_first_flags_only_the_yaw_it_gives_up() {
    use quad_dynamics::{Priority, ThrustTorque};
    let m = mixer(Priority::ThrustOverRollPitch);
    let (lo, hi) = m.thrust_limits();
    let a = m.allocate(&ThrustTorque::new(
        2.0 * (lo + hi),
        Vector3::new(0.02, -0.01, 50.0),
    ));
    assert!(a.clipped.yaw, "{:?}", a.clipped);
    assert!(
        !a.clipped.roll_pitch && !a.clipped.thrust,
        "{:?}",
        a.clipped
    );
    assert!(
        (a.achieved.torque.x - 0.02).abs() < 1e-9 && (a.achieved.torque.y + 0.01).abs() < 1e-9,
        "{:?}",
        a.achieved
    );
}

/// `SplitMix64` as a `rand_core` generator gives the same bits as its own `next_u64`: the
/// high half for `next_u32`, little-endian words for `fill_bytes` (a partial last word too).
#[test]
fn splitmix64_is_a_rand_core_generator() {
    use rand_core::Rng;
    let mut reference = quad_dynamics::SplitMix64::new(42);
    let mut rng = quad_dynamics::SplitMix64::new(42);
    assert_eq!(rng.next_u64(), reference.next_u64());
    assert_eq!(
        u64::from(Rng::next_u32(&mut rng)),
        reference.next_u64() >> 32
    );
    let mut bytes = [0_u8; 13];
    rng.fill_bytes(&mut bytes);
    let first = reference.next_u64().to_le_bytes();
    let second = reference.next_u64().to_le_bytes();
    assert_eq!(&bytes[..8], &first);
    assert_eq!(&bytes[8..], &second[..5]);
    assert_eq!(Rng::next_u64(&mut rng), reference.next_u64());
}

/// `BoxMuller` uses both halves of each pair: the second sample is the sine half of the
/// uniforms the first one drew, and a third starts a new pair.
#[test]
fn box_muller_returns_both_halves_of_each_pair() {
    use quad_dynamics::{BoxMuller, NormalSource, SplitMix64};
    let mut bits = SplitMix64::new(3);
    use num_traits::Float;
    // The same functions as the library (num-traits, so libm where it is the backend).
    let unit = |b: u64| ((b >> 11) + 1) as f64 / 9_007_199_254_740_992.0;
    let (u1, u2) = (unit(bits.next_u64()), unit(bits.next_u64()));
    let r = Float::sqrt(-2.0 * Float::ln(u1));
    let (sin, cos) = Float::sin_cos(core::f64::consts::TAU * u2);
    let mut normals = BoxMuller::new(SplitMix64::new(3));
    let a: f64 = normals.standard_normal();
    let b: f64 = normals.standard_normal();
    assert_eq!(a, r * cos);
    assert_eq!(b, r * sin);
    let (u3, u4) = (unit(bits.next_u64()), unit(bits.next_u64()));
    let c: f32 = normals.standard_normal();
    let expected =
        Float::sqrt(-2.0 * Float::ln(u3)) * Float::sin_cos(core::f64::consts::TAU * u4).1;
    assert_eq!(c, expected as f32);
    // The generator comes back where the samples left it.
    let mut rest = normals.into_inner();
    assert_eq!(rest.next_u64(), bits.next_u64());
}

/// The fan jet's stated profile, value for value: the exit speed in the potential core, the
/// `x_core/x_a` decay beyond it, the radial Gaussian `exp(−(r/(0.1·x_a))²)`, zero behind the
/// fan and far off the axis, and the exit speed on the axis even at a subnormal distance
/// (where `r/(0.1·x_a)` would be 0/0).
#[test]
fn the_fan_jet_speed_is_its_stated_profile() {
    use quad_dynamics::FanJet;
    let jet = FanJet::<f64>::new(Vector3::zeros(), Vector3::x(), 10.0, 0.5).expect("valid");
    assert_eq!(jet.speed(0.25, 0.0), 10.0);
    assert_eq!(jet.speed(5e-324, 0.0), 10.0);
    assert_eq!(jet.speed(1.0, 0.0), 10.0 * (0.5 / 1.0));
    let w: f64 = 0.05 / (0.1 * 1.0);
    assert_eq!(jet.speed(1.0, 0.05), 10.0 * (0.5 / 1.0) * (-(w * w)).exp());
    let w: f64 = 0.02 / (0.1 * 0.25);
    assert_eq!(jet.speed(0.25, 0.02), 10.0 * (-(w * w)).exp());
    assert_eq!(jet.speed(0.0, 0.0), 0.0);
    assert_eq!(jet.speed(-1.0, 0.0), 0.0);
    assert_eq!(jet.speed(1.0, 100.0), 0.0);
    assert_eq!(jet.speed(1.0, f64::NAN), 0.0);
    assert_eq!(jet.speed(1.0, f64::INFINITY), 0.0);
    // A radial distance's sign does not matter.
    assert_eq!(jet.speed(1.0, -0.05), jet.speed(1.0, 0.05));
}

/// `SplitMix64::uniform` is `(top 32 bits + ½)/2³²`: inside the open interval (0, 1), the
/// same number from every platform.
#[test]
fn the_uniform_draw_is_the_stated_formula() {
    let mut draws = SplitMix64::new(5);
    let mut bits = draws;
    for _ in 0..200 {
        let top = (bits.next_u64() >> 32) as f64;
        let u: f64 = draws.uniform();
        assert_eq!(u, (top + 0.5) * (1.0 / 4_294_967_296.0));
        assert!(u > 0.0 && u < 1.0);
    }
}
