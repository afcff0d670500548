//! The mechanism's laws alone, against hand-derived test vectors and closed forms.

use nalgebra::{UnitQuaternion, Vector3};
use perch_model::laws::{
    GripPoint, JointGains, closure_step, contact_force, joint_wrench, release_pulse,
    surface_normal, wraps,
};
use perch_model::{Perch, RelativeKinematics};
use test_support::edited;

fn bar() -> Perch<f64> {
    Perch::horizontal_y(0.050).expect("a 50 mm bar")
}

fn at(position: Vector3<f64>, velocity: Vector3<f64>) -> RelativeKinematics<f64> {
    RelativeKinematics {
        perch: bar(),
        position,
        velocity,
        attitude: UnitQuaternion::identity(),
        angular_velocity: Vector3::zeros(),
    }
}

const GAINS: JointGains<f64> = JointGains {
    stiffness: 5.0e3,
    damping: 40.0,
    torsion_stiffness: 2.0,
    torsion_damping: 0.1,
    clamp_stiffness: 30.0,
    clamp_damping: 1.0,
};

/// The grip captured with the mount point on the bottom of the bar, level.
fn bottom_grip() -> GripPoint<f64> {
    GripPoint {
        anchor: Vector3::new(0.0, 0.0, -0.025),
        normal: -Vector3::z_axis(),
        axis: Vector3::y_axis(),
        attitude: UnitQuaternion::identity(),
    }
}

#[test]
fn the_closure_step_follows_the_closed_forms() {
    let wn = 120.0;
    for zeta in [1.0, 0.4] {
        let h = 0.05 / wn;
        let (mut s, mut rate) = (0.0, 0.0);
        let mut worst: f64 = 0.0;
        for k in 1..=400 {
            (s, rate) = closure_step(s, rate, h, wn, zeta).expect("inside the ranges");
            let t = f64::from(k) * h;
            // From rest at 0 towards 1: critically damped 1 − (1 + ωt)e^{−ωt}; underdamped
            // 1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t).
            let exact = if zeta == 1.0 {
                1.0 - (1.0 + wn * t) * (-wn * t).exp()
            } else {
                let wd = wn * (1.0 - zeta * zeta).sqrt();
                1.0 - (-zeta * wn * t).exp()
                    * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
            };
            worst = worst.max((s - exact).abs());
        }
        // RK4 at ω h = 0.05: local error ~ (ωh)⁵/120 ≈ 3e-9, 400 steps.
        assert!(worst < 2e-7, "ζ = {zeta}: worst {worst:e}");
    }
    // At rest at the fixed point nothing moves.
    assert_eq!(
        closure_step(1.0, 0.0, 1e-3, 120.0, 0.7).expect("inside the ranges"),
        (1.0, 0.0)
    );
}

#[test]
fn the_contact_pushes_out_in_proportion_and_never_pulls() {
    let (k, c) = (2.0e4, 100.0);
    let force = |position: [f64; 3], velocity: [f64; 3]| {
        contact_force(&bar(), &position.into(), &velocity.into(), k, c).expect("inside the ranges")
    };
    let near = |f: Vector3<f64>, expected: [f64; 3]| (f - Vector3::from(expected)).norm() < 1e-9;
    // Outside the surface: nothing.
    assert_eq!(force([0.0, 0.0, -0.026], [0.0, 0.0, 1.0]), Vector3::zeros());
    // 1 mm in, at rest: k·depth along the outward normal (−z below the bar).
    let resting = force([0.0, 0.0, -0.024], [0.0; 3]);
    assert!(near(resting, [0.0, 0.0, -20.0]), "{resting}");
    // Moving in at 0.3 m/s adds c·0.3; moving out at 0.3 m/s takes it away: 20 − 30 < 0 → 0.
    let into = force([0.0, 0.0, -0.024], [0.0, 0.0, 0.3]);
    assert!(near(into, [0.0, 0.0, -50.0]), "{into}");
    assert_eq!(
        force([0.0, 0.0, -0.024], [0.0, 0.0, -0.3]),
        Vector3::zeros()
    );
    // Sideways contact: the normal is radial (+x on the +x side), sliding along y is ignored.
    let side = force([0.024, 5.0, 0.0], [0.0, 1.0, 0.0]);
    assert!(near(side, [20.0, 0.0, 0.0]), "{side}");
}

#[test]
fn on_the_axis_the_normal_points_down() {
    let axis = Vector3::y_axis();
    let n = surface_normal(&axis, &Vector3::new(0.0, 3.0, 0.0)).expect("inside the ranges");
    assert!((n.into_inner() + Vector3::z()).norm() < 1e-12);
    // A vertical perch has no downward normal: +x is taken.
    let n =
        surface_normal(&Vector3::<f64>::z_axis(), &Vector3::zeros()).expect("inside the ranges");
    assert!((n.into_inner() - Vector3::x()).norm() < 1e-12);
    // Off the axis the normal is the radial direction.
    let n = surface_normal(&axis, &Vector3::new(0.03, 1.0, 0.04)).expect("inside the ranges");
    assert!((n.into_inner() - Vector3::new(0.6, 0.0, 0.8)).norm() < 1e-12);
}

#[test]
fn the_release_pulse_is_a_parabola_on_its_window() {
    assert_eq!(release_pulse(0.0_f64).expect("inside the ranges"), 0.0);
    assert_eq!(release_pulse(1.0).expect("inside the ranges"), 0.0);
    assert_eq!(release_pulse(0.5).expect("inside the ranges"), 1.0);
    assert!((release_pulse(0.25_f64).expect("inside the ranges") - 0.75).abs() < 1e-15);
    assert!(
        (release_pulse(0.1_f64).expect("inside the ranges")
            - release_pulse(0.9).expect("inside the ranges"))
        .abs()
            < 1e-15
    );
}

#[test]
fn strips_wrap_only_a_bar_in_reach_above_them_and_aligned() {
    let hinge = Vector3::y_axis();
    let (reach, cos) = (0.03, 20_f64.to_radians().cos());
    let wraps_at = |position: Vector3<f64>| {
        wraps(&at(position, Vector3::zeros()), &hinge, reach, cos).expect("inside the ranges")
    };
    // 10 mm below the surface, level: wraps.
    assert!(wraps_at(Vector3::new(0.0, 0.0, -0.035)));
    // 40 mm below: out of reach.
    assert!(!wraps_at(Vector3::new(0.0, 0.0, -0.065)));
    // Level with the bar's axis, beside it (10 mm from its surface): not on the strips' side.
    assert!(!wraps_at(Vector3::new(0.035, 0.0, 0.0)));
    // Above the bar: the bar is on the strips' back side.
    assert!(!wraps_at(Vector3::new(0.0, 0.0, 0.035)));
    // Yawed 30° (hinge 30° off the bar's axis, allowed 20°): no wrap; 10°: wraps.
    for (yaw, expected) in [(30_f64, false), (10.0, true)] {
        let mut kin = at(Vector3::new(0.0, 0.0, -0.035), Vector3::zeros());
        kin.attitude = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw.to_radians());
        assert_eq!(
            wraps(&kin, &hinge, reach, cos).expect("inside the ranges"),
            expected,
            "yaw {yaw}°"
        );
    }
}

#[test]
fn the_joint_pulls_to_the_anchor_but_never_pushes_into_the_bar() {
    let grip = bottom_grip();
    let wrench = |position: [f64; 3], velocity: [f64; 3], build_up: f64| {
        joint_wrench(
            &at(position.into(), velocity.into()),
            &grip,
            &GAINS,
            build_up,
        )
        .expect("inside the ranges")
    };
    let near = |f: Vector3<f64>, expected: [f64; 3]| (f - Vector3::from(expected)).norm() < 1e-9;
    // 2 mm below the anchor (away from the bar): pulled up with k·0.002 = 10 N.
    let away = wrench([0.0, 0.0, -0.027], [0.0; 3], 1.0);
    assert!(near(away.force, [0.0, 0.0, 10.0]), "{}", away.force);
    assert!(away.torque.norm() < 1e-12);
    // 2 mm into the bar and 1 mm along +x: the joint would push down (out of the bar) — that
    // is the contact's job, so only the tangential −k·0.001 = −5 N along x remains.
    let inside = wrench([0.001, 0.0, -0.023], [0.0; 3], 1.0);
    assert!(near(inside.force, [-5.0, 0.0, 0.0]), "{}", inside.force);
    // Damping: moving down at 0.1 m/s at the anchor adds c·0.1 = 4 N upwards.
    let moving = wrench([0.0, 0.0, -0.025], [0.0, 0.0, -0.1], 1.0);
    assert!(near(moving.force, [0.0, 0.0, 4.0]));
    // The pinch build-up scales the whole wrench.
    let half = wrench([0.0, 0.0, -0.027], [0.0; 3], 0.5);
    assert!((half.force - away.force * 0.5).norm() < 1e-12);
}

#[test]
fn the_joint_resists_rotation_softly_about_the_bar_and_stiffly_across_it() {
    let grip = bottom_grip();
    let angle: f64 = 0.01;
    let anchor = Vector3::new(0.0, 0.0, -0.025);
    // Swinging about the bar's axis (y): torsion −k_t·θ about y (θ = 2 sin(θ/2) to first order).
    let mut kin = at(anchor, Vector3::zeros());
    kin.attitude = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle);
    let theta = 2.0 * (angle / 2.0).sin();
    let w = joint_wrench(&kin, &grip, &GAINS, 1.0).expect("inside the ranges");
    assert!(
        (w.torque - Vector3::new(0.0, -2.0 * theta, 0.0)).norm() < 1e-12,
        "{}",
        w.torque
    );
    // Yawing (about z, normal to the bar): the clamp, −k_c·θ about z.
    kin.attitude = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
    let w = joint_wrench(&kin, &grip, &GAINS, 1.0).expect("inside the ranges");
    assert!(
        (w.torque - Vector3::new(0.0, 0.0, -30.0 * theta)).norm() < 1e-12,
        "{}",
        w.torque
    );
    // Rates, level: −c_t·ω about the axis and −c_c·ω across it (body = world here).
    kin.attitude = UnitQuaternion::identity();
    kin.angular_velocity = Vector3::new(0.5, 2.0, 0.0);
    let w = joint_wrench(&kin, &grip, &GAINS, 1.0).expect("inside the ranges");
    assert!(
        (w.torque - Vector3::new(-0.5, -0.2, 0.0)).norm() < 1e-12,
        "{}",
        w.torque
    );
    // The short way round: a rotation by 2π − θ is the same as −θ.
    kin.angular_velocity = Vector3::zeros();
    kin.attitude = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle);
    let plus = joint_wrench(&kin, &grip, &GAINS, 1.0).expect("inside the ranges");
    let q = kin.attitude;
    kin.attitude = UnitQuaternion::new_unchecked(-q.into_inner());
    let minus = joint_wrench(&kin, &grip, &GAINS, 1.0).expect("inside the ranges");
    assert!((plus.torque - minus.torque).norm() < 1e-12);
    // Exactly a half turn about the bar (w = 0) is taken the way a turn just short of it
    // (w → 0⁺) goes, so the torque is continuous from that side: θ = 2, torsion −k_t·2.
    kin.attitude = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(0.0, 0.0, 1.0, 0.0));
    let half_turn = joint_wrench(&kin, &grip, &GAINS, 1.0).expect("inside the ranges");
    assert!(
        (half_turn.torque - Vector3::new(0.0, -4.0, 0.0)).norm() < 1e-12,
        "{}",
        half_turn.torque
    );
    kin.attitude =
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), core::f64::consts::PI - 1e-6);
    let just_short = joint_wrench(&kin, &grip, &GAINS, 1.0).expect("inside the ranges");
    assert!((just_short.torque - half_turn.torque).norm() < 1e-5);
}

/// A wrench is finite only when all six components are.
#[test]
fn a_wrench_is_finite_only_when_every_component_is() {
    let good = perch_model::MechanismWrench {
        force: Vector3::new(1.0, 2.0, 3.0),
        torque: Vector3::new(0.1, 0.2, 0.3),
    };
    assert!(good.is_finite());
    for i in 0..6 {
        let mut w = good;
        if i < 3 {
            w.force[i] = f64::NAN;
        } else {
            w.torque[i - 3] = f64::INFINITY;
        }
        assert!(!w.is_finite(), "component {i}");
    }
}

/// The joint's wrench in a general pose, against the formulas worked by hand: a grip taken at a
/// tilted attitude, the airframe turned since by 0.1 rad about the bar, moving along the bar's
/// normal plane and spinning both about and across the bar, at half build-up.
#[test]
fn the_joint_wrench_in_a_general_pose_is_the_formula() {
    use nalgebra::{UnitQuaternion, Vector3};
    let gains = edited(GAINS, |p| p.clamp_damping = 2.0);
    let at_contact = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.3);
    let grip = edited(bottom_grip(), |p| p.attitude = at_contact);
    let turned = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.1) * at_contact;
    let world_rate = Vector3::new(0.4, 0.2, 0.0);
    let kin = RelativeKinematics {
        perch: bar(),
        position: grip.anchor,
        velocity: Vector3::new(0.1, 0.0, 0.0),
        attitude: turned,
        angular_velocity: turned.inverse_transform_vector(&world_rate),
    };
    let w = joint_wrench(&kin, &grip, &gains, 0.5).expect("inside the ranges");
    // Rotation since contact: 0.1 rad about y, θ = 2 sin(0.05); rate about y 0.2, across 0.4 x̂.
    let theta = 2.0 * (0.05f64).sin();
    let torsion = -(gains.torsion_stiffness * theta + gains.torsion_damping * 0.2);
    let expected_torque =
        0.5 * (Vector3::y() * torsion - Vector3::new(0.4, 0.0, 0.0) * gains.clamp_damping);
    let expected_force = 0.5 * Vector3::new(-gains.damping * 0.1, 0.0, 0.0);
    assert!(
        (w.torque - expected_torque).norm() < 1e-12,
        "{:?} vs {expected_torque:?}",
        w.torque
    );
    assert!(
        (w.force - expected_force).norm() < 1e-12,
        "{:?} vs {expected_force:?}",
        w.force
    );
}
