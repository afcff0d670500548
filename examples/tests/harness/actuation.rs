//! From force to attitude and thrust, from torque through the mixer to rotor commands, and
//! the flight computer's motor model.

use nalgebra::{SVector, Vector3};
use perching_mission::flight::actuation::{RotorModel, actuate, attitude_from_force, thrust_force};
use proptest::prelude::*;
use quad_dynamics::{Mixer, QuadParams, Quadrotor};

const TILT: f64 = 35.0 * std::f64::consts::PI / 180.0;

fn mixer() -> (Mixer<f64>, f64) {
    let quad = Quadrotor::<f64>::new(QuadParams::paper_drone()).expect("the paper drone");
    let weight = quad.mass() * quad.gravity();
    (*quad.mixer(), weight)
}

#[test]
fn a_vertical_force_is_an_upright_attitude_with_its_magnitude_as_thrust() {
    let s = attitude_from_force(&Vector3::new(0.0, 0.0, 26.0), 0.0, TILT, 1.0, 100.0);
    assert_eq!(s.euler, Vector3::zeros());
    assert_eq!(s.thrust, 26.0);
    assert!(!s.tilt_limited);
}

#[test]
fn a_forward_force_pitches_and_a_sideways_force_rolls_the_right_way() {
    let forward = attitude_from_force(&Vector3::new(5.0, 0.0, 26.0), 0.0, TILT, 1.0, 100.0);
    crate::close(forward.euler.y, (5.0_f64 / 26.0).atan(), 1e-12, "pitch");
    crate::close(forward.euler.x, 0.0, 1e-12, "roll");
    crate::close(forward.thrust, (25.0_f64 + 676.0).sqrt(), 1e-12, "thrust");
    // FLU body axes: a push to +y is a negative roll.
    let left = attitude_from_force(&Vector3::new(0.0, 5.0, 26.0), 0.0, TILT, 1.0, 100.0);
    assert!(left.euler.x < 0.0, "{}", left.euler);
    crate::close(left.euler.y, 0.0, 1e-12, "pitch");
}

#[test]
fn the_tilt_limit_keeps_the_direction_and_caps_the_angle() {
    let s = attitude_from_force(&Vector3::new(30.0, 30.0, 10.0), 0.0, TILT, 1.0, 100.0);
    assert!(s.tilt_limited);
    let f = thrust_force(1.0, &s.euler);
    let tilt = f.z.acos();
    crate::close(tilt, TILT, 1e-9, "tilt");
    // Still towards +x +y, equally.
    crate::close(f.x, f.y, 1e-9, "direction");
    assert!(f.x > 0.0);
}

#[test]
fn a_downward_or_non_finite_force_asks_for_the_minimum_thrust_upright() {
    for force in [
        Vector3::new(0.0, 0.0, -5.0),
        Vector3::new(f64::NAN, 0.0, 10.0),
        Vector3::new(0.0, f64::INFINITY, 10.0),
    ] {
        let s = attitude_from_force(&force, 0.0, TILT, 2.0, 100.0);
        assert!(s.tilt_limited, "{force}");
        assert_eq!(s.thrust, 2.0, "{force}");
        assert!(s.euler.iter().all(|a| a.is_finite()));
        assert!(thrust_force(1.0, &s.euler).z > TILT.cos() - 1e-9, "{force}");
    }
}

#[test]
fn the_thrust_is_clamped_to_the_rotors_range() {
    let s = attitude_from_force(&Vector3::new(0.0, 0.0, 500.0), 0.0, TILT, 1.0, 160.0);
    assert_eq!(s.thrust, 160.0);
    assert!(
        !s.tilt_limited,
        "a clamp of the magnitude is not a change of direction"
    );
}

#[test]
fn the_set_point_is_taken_in_the_yaw_frame() {
    let yaw = 0.7_f64;
    let heading = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
    let s = attitude_from_force(
        &(heading * 4.0 + Vector3::new(0.0, 0.0, 26.0)),
        yaw,
        TILT,
        1.0,
        100.0,
    );
    crate::close(s.euler.x, 0.0, 1e-12, "roll");
    crate::close(s.euler.y, (4.0_f64 / 26.0).atan(), 1e-12, "pitch");
    assert_eq!(s.euler.z, yaw);
}

#[test]
fn hover_thrust_without_torque_turns_four_equal_rotors_and_is_achieved() {
    let (mixer, weight) = mixer();
    let a = actuate(&mixer, weight, &Vector3::zeros(), &Vector3::zeros());
    assert!(!a.clipped);
    crate::close(a.achieved_thrust, weight, 1e-6 * weight, "thrust");
    assert!(a.achieved_generalized_torque.norm() < 1e-9);
    let w = a.rotor_command;
    assert!(w.max() - w.min() < 1e-9 * w.max(), "{w}");
}

#[test]
fn a_moderate_torque_is_achieved_through_the_euler_rate_matrix() {
    let (mixer, weight) = mixer();
    for euler in [Vector3::zeros(), Vector3::new(0.2, -0.1, 1.0)] {
        let torque = Vector3::new(0.3, -0.2, 0.05);
        let a = actuate(&mixer, weight, &torque, &euler);
        assert!(!a.clipped, "{euler}");
        assert!(
            (a.achieved_generalized_torque - torque).norm() < 1e-6,
            "{euler}: {}",
            a.achieved_generalized_torque
        );
    }
}

#[test]
fn an_impossible_request_is_clipped_and_reported_smaller() {
    let (mixer, weight) = mixer();
    let torque = Vector3::new(50.0, 0.0, 0.0);
    let a = actuate(&mixer, weight, &torque, &Vector3::zeros());
    assert!(a.clipped);
    assert!(a.achieved_generalized_torque.x < torque.x);
    assert!(
        a.achieved_generalized_torque.x > 0.0,
        "still the requested sign"
    );
    let (_, hi) = mixer.thrust_limits();
    let a = actuate(
        &mixer,
        10.0 * 4.0 * hi,
        &Vector3::zeros(),
        &Vector3::zeros(),
    );
    assert!(a.clipped);
    assert!(a.achieved_thrust <= 4.0 * hi + 1e-9);
}

#[test]
fn the_motor_model_is_a_first_order_lag_with_its_own_constants_up_and_down() {
    let (up, down, h) = (0.04, 0.07, 0.002);
    let mut m = RotorModel::new(up, down, h);
    assert_eq!(m.speed, SVector::<f64, 4>::zeros());
    let command = SVector::<f64, 4>::repeat(600.0);
    let steps = (up / h).round() as usize;
    for _ in 0..steps {
        m.update(&command);
    }
    // One time constant up: 1 − 1/e of the step.
    crate::close(
        m.speed[0],
        600.0 * (1.0 - (-1.0_f64).exp()),
        1e-9,
        "spin-up",
    );
    for _ in 0..5000 {
        m.update(&command);
    }
    crate::close(m.speed[3], 600.0, 1e-6, "settled");
    let steps = (down / h).round() as usize;
    for _ in 0..steps {
        m.update(&SVector::zeros());
    }
    crate::close(m.speed[1], 600.0 * (-1.0_f64).exp(), 1e-9, "spin-down");
    // Each rotor follows its own command.
    let mut m = RotorModel::new(up, down, h);
    m.update(&SVector::<f64, 4>::new(100.0, 0.0, 200.0, 0.0));
    assert!(m.speed[0] > 0.0 && m.speed[1] == 0.0 && m.speed[2] > m.speed[0]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn a_force_within_the_tilt_limit_comes_back_from_its_set_point(
        fx in -10.0f64..10.0,
        fy in -10.0f64..10.0,
        fz in 15.0f64..40.0,
        yaw in -3.0f64..3.0,
    ) {
        let force = Vector3::new(fx, fy, fz);
        prop_assume!((fx * fx + fy * fy).sqrt() < fz * TILT.tan());
        let s = attitude_from_force(&force, yaw, TILT, 1.0, 100.0);
        prop_assert!(!s.tilt_limited);
        let back = thrust_force(s.thrust, &s.euler);
        prop_assert!((back - force).norm() < 1e-9 * force.norm(), "{} vs {}", back, force);
    }

    #[test]
    fn the_set_point_never_exceeds_the_tilt_limit(
        fx in -1e3f64..1e3,
        fy in -1e3f64..1e3,
        fz in -1e3f64..1e3,
    ) {
        let s = attitude_from_force(&Vector3::new(fx, fy, fz), 0.0, TILT, 1.0, 100.0);
        let up = thrust_force(1.0, &s.euler);
        prop_assert!(up.z >= TILT.cos() - 1e-9);
        prop_assert!((1.0..=100.0).contains(&s.thrust));
    }
}
