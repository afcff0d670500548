//! Contracts of the step (sub-steps and the wind's time), the external wrench's limits, the mixer's priorities and the random draws.

use super::*;
use test_support::edited;

/// Sub-steps see the wind at their own times: one 20 ms step through the start of a gust
/// equals twenty 1 ms steps (each one sub-step) to rounding, and differs from the calm flight.
#[test]
fn sub_steps_advance_the_wind_time() {
    let quad =
        Quadrotor::<f64>::new(edited(QuadParams::paper_drone(), |p| p.max_step = 1e-3)).unwrap();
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
/// force too), and for a moment of its force about the centre of mass beyond the torque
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
    // A finite lever whose squared norm overflows carries no moment without a force.
    assert!(!refused(no_force.at_point(Vector3::new(1e300, 0.0, 0.0))));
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
    assert!(Quadrotor::<f64>::new(edited(p, |p| p.motor_efficiency = 1.0)).is_ok());
    assert_eq!(
        Quadrotor::<f64>::new(edited(p, |p| p.motor_efficiency = 1.01)).err(),
        Some(Error::OutOfRange("motor_efficiency"))
    );
    for inertia in [[0.1, 0.03, 0.04], [0.03, 0.1, 0.04], [0.03, 0.04, 0.1]] {
        assert_eq!(
            Quadrotor::<f64>::new(QuadParams { inertia, ..p }).err(),
            Some(Error::OutOfRange("inertia")),
            "{inertia:?}"
        );
    }
    assert!(Quadrotor::<f64>::new(edited(p, |p| p.inertia = [0.03, 0.04, 0.07])).is_ok());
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
