//! The reference legs: a minimum-jerk segment is rest to rest and held at its ends, its
//! velocity and acceleration are the derivatives of its position; a climb blends to its speed
//! and then rises at it; a hold stands still.

use nalgebra::Vector3;
use perching_mission::scenario::{Leg, Segment};
use proptest::prelude::*;

fn segment() -> Segment {
    Segment {
        t0: 2.0,
        t1: 6.0,
        p0: Vector3::new(0.0, 0.0, 1.0),
        p1: Vector3::new(3.0, -1.0, 1.5),
    }
}

#[test]
fn a_min_jerk_segment_starts_and_ends_at_rest_on_its_points() {
    let s = segment();
    for t in [0.0, 1.0, 2.0] {
        let r = s.at(t);
        assert_eq!(r.position, s.p0, "t = {t}");
        assert_eq!(r.velocity, Vector3::zeros());
        assert_eq!(r.acceleration, Vector3::zeros());
    }
    for t in [6.0, 7.0, 100.0] {
        let r = s.at(t);
        assert!((r.position - s.p1).norm() < 1e-12, "t = {t}");
        assert_eq!(r.velocity, Vector3::zeros());
    }
}

#[test]
fn a_min_jerk_segment_is_halfway_at_half_time_at_its_peak_speed() {
    let s = segment();
    let mid = s.at(4.0);
    assert!((mid.position - (s.p0 + s.p1) * 0.5).norm() < 1e-12);
    // The peak speed of the quintic is 15/8 of the mean speed, with no acceleration.
    let mean_speed = (s.p1 - s.p0) / 4.0;
    assert!((mid.velocity - mean_speed * 1.875).norm() < 1e-12);
    assert!(mid.acceleration.norm() < 1e-12);
    // Speeding up in the first half, slowing in the second.
    let d = s.p1 - s.p0;
    assert!(s.at(3.0).acceleration.dot(&d) > 0.0);
    assert!(s.at(5.0).acceleration.dot(&d) < 0.0);
}

#[test]
fn a_degenerate_segment_jumps_without_dividing_by_zero() {
    let s = Segment {
        t0: 1.0,
        t1: 1.0,
        ..segment()
    };
    let before = s.at(0.5);
    let after = s.at(1.5);
    assert_eq!(before.position, s.p0);
    assert!((after.position - s.p1).norm() < 1e-12);
    assert!(after.velocity.iter().all(|v| v.is_finite()));
}

#[test]
fn a_climb_blends_to_its_speed_then_rises_at_it() {
    let p0 = Vector3::new(7.0, 0.0, 1.2);
    let leg = Leg::Climb {
        t0: 10.0,
        p0,
        speed: 0.25,
        blend: 0.4,
    };
    // Before its start it stands at p0.
    let r = leg.at(9.0);
    assert_eq!(r.position, p0);
    assert_eq!(r.velocity, Vector3::zeros());
    // In the blend the speed grows linearly, at a constant acceleration.
    let r = leg.at(10.2);
    assert!((r.velocity.z - 0.125).abs() < 1e-12);
    assert!((r.acceleration.z - 0.25 / 0.4).abs() < 1e-12);
    assert!((r.position.z - (1.2 + 0.25 * 0.04 / 0.8)).abs() < 1e-12);
    // After it, a constant speed and no acceleration, continuous across the blend's end.
    let end_blend = leg.at(10.4 - 1e-9);
    let after = leg.at(10.4 + 1e-9);
    assert!((end_blend.position - after.position).norm() < 1e-8);
    let r = leg.at(12.4);
    assert!((r.velocity.z - 0.25).abs() < 1e-12);
    assert_eq!(r.acceleration, Vector3::zeros());
    assert!((r.position.z - (1.2 + 0.25 * (0.2 + 2.0))).abs() < 1e-12);
    // Horizontal components never move.
    assert_eq!(r.position.x, 7.0);
    assert_eq!(r.position.y, 0.0);
}

#[test]
fn a_negative_climb_descends() {
    let leg = Leg::Climb {
        t0: 0.0,
        p0: Vector3::new(1.0, 2.0, 0.6),
        speed: -0.3,
        blend: 0.5,
    };
    let r = leg.at(2.0);
    assert!((r.velocity.z + 0.3).abs() < 1e-12);
    assert!(r.position.z < 0.6 - 0.5);
}

#[test]
fn a_hold_stands_still_at_any_time() {
    let p = Vector3::new(3.0, 0.0, 1.0);
    for t in [0.0, 5.0, 1e4] {
        let r = Leg::Hold(p).at(t);
        assert_eq!(r.position, p);
        assert_eq!(r.velocity, Vector3::zeros());
        assert_eq!(r.acceleration, Vector3::zeros());
    }
}

#[test]
fn leg_min_jerk_is_the_segment() {
    let s = segment();
    let leg = Leg::min_jerk(s.t0, s.t1, s.p0, s.p1);
    assert_eq!(leg, Leg::MinJerk(s));
    for t in [2.5, 3.3, 5.9] {
        assert_eq!(leg.at(t), s.at(t));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn min_jerk_velocity_and_acceleration_are_the_derivatives(
        t0 in -5.0f64..5.0,
        span in 0.5f64..10.0,
        s in 0.02f64..0.98,
        dx in -5.0f64..5.0,
        dz in -2.0f64..2.0,
    ) {
        let seg = Segment {
            t0,
            t1: t0 + span,
            p0: Vector3::new(1.0, 0.0, 1.0),
            p1: Vector3::new(1.0 + dx, 0.5, 1.0 + dz),
        };
        let t = t0 + s * span;
        let h = 1e-5 * span;
        let (a, b) = (seg.at(t - h), seg.at(t + h));
        let here = seg.at(t);
        let velocity = (b.position - a.position) / (2.0 * h);
        let acceleration = (b.velocity - a.velocity) / (2.0 * h);
        let scale = 1.0 + dx.abs() + dz.abs();
        prop_assert!((velocity - here.velocity).norm() < 1e-5 * scale / span);
        prop_assert!((acceleration - here.acceleration).norm() < 1e-4 * scale / (span * span));
    }

    #[test]
    fn min_jerk_never_overshoots_its_end_points(
        span in 0.1f64..10.0,
        s in 0.0f64..=1.0,
        dx in -5.0f64..5.0,
    ) {
        let seg = Segment {
            t0: 0.0,
            t1: span,
            p0: Vector3::zeros(),
            p1: Vector3::new(dx, 0.0, 0.0),
        };
        let x = seg.at(s * span).position.x;
        prop_assert!(x >= dx.min(0.0) - 1e-12 && x <= dx.max(0.0) + 1e-12);
        // Progress is monotonic in time.
        let later = seg.at((s * span + 0.01).min(span)).position.x;
        prop_assert!((later - x) * dx >= -1e-12);
    }

    #[test]
    fn a_climb_position_is_the_integral_of_its_speed(
        speed in -0.5f64..1.0,
        blend in 0.1f64..1.0,
        tau in 0.0f64..5.0,
    ) {
        let leg = Leg::Climb { t0: 1.0, p0: Vector3::zeros(), speed, blend };
        let h = 1e-6;
        let r = leg.at(1.0 + tau + h);
        let l = leg.at((1.0 + tau - h).max(1.0));
        let dt = (1.0 + tau + h) - (1.0 + tau - h).max(1.0);
        let v = (r.position.z - l.position.z) / dt;
        prop_assert!((v - leg.at(1.0 + tau).velocity.z).abs() < 1e-5 * (1.0 + speed.abs() / blend));
        prop_assert!(leg.at(1.0 + tau).velocity.z.abs() <= speed.abs() + 1e-12);
    }
}
