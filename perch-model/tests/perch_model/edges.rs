//! Edges and derived values that no other test pins down: each assertion here is one that a
//! plausible slip in the code (a sign, an operator, a boundary) would break.

use perch_model::{
    Error, MAX_CLOSURE_FREQUENCY, MechanismCommand, MechanismParams, PinchCapstan, State,
};
use test_support::edited;

/// Every error says what went wrong and names its input.
#[test]
fn errors_display_their_input() {
    let cases = [
        (Error::NonFinite("a"), "`a` is not finite"),
        (Error::NonPositive("b"), "`b`"),
        (Error::Negative("c"), "`c`"),
        (Error::OutOfRange("d"), "`d`"),
        (Error::ZeroVector("e"), "`e`"),
        (Error::NoSolution("f"), "`f`"),
        (Error::Mismatch("g"), "`g`"),
    ];
    for (error, expected) in cases {
        let text = error.to_string();
        assert!(text.contains(expected), "{error:?}: {text}");
        assert!(text.len() >= 12, "{error:?}: {text}");
    }
    let illegal = Error::IllegalCommand {
        command: MechanismCommand::Trigger,
        state: State::Gripped,
    };
    let text = illegal.to_string();
    assert!(
        text.contains("Trigger") && text.contains("Gripped"),
        "{text}"
    );
}

/// The weight is `m·g`, exactly.
#[test]
fn the_weight_is_mass_times_gravity() {
    let p = MechanismParams::paper_mechanism();
    assert_eq!(p.weight(), p.drone_mass * p.gravity);
    let other = edited(p, |p| {
        p.drone_mass = 3.0;
        p.gravity = 4.0;
    });
    assert_eq!(other.weight(), 12.0);
}

/// The closure frequency's upper edge is inclusive.
#[test]
fn the_closure_frequency_limit_is_inclusive() {
    let p = MechanismParams::paper_mechanism();
    let at = edited(p, |p| p.closure_natural_frequency = MAX_CLOSURE_FREQUENCY);
    assert_eq!(at.validate(), Ok(()));
    let beyond = edited(p, |p| {
        p.closure_natural_frequency = MAX_CLOSURE_FREQUENCY * (1.0 + 1e-15)
    });
    assert_eq!(
        beyond.validate(),
        Err(Error::OutOfRange("closure_natural_frequency"))
    );
}

/// A shape that underflows to zero (β the smallest subnormal: `e^{βx} − 1 = 0`) has no
/// solution: it is refused as such, not as a non-finite stall force.
#[test]
fn a_degenerate_capstan_shape_has_no_solution() {
    assert_eq!(
        PinchCapstan::<f64>::calibrated(5e-324, 0.035, 0.085, 26.5).err(),
        Some(Error::NoSolution("pinch_capstan"))
    );
    assert!(PinchCapstan::<f64>::calibrated(3.0, 0.035, 0.085, 26.5).is_ok());
}

/// A mount point beyond the kinematic range cannot be represented in the stepping (its
/// rotation feeds every position): refused in either float type, naming it.
#[test]
fn a_mount_point_beyond_the_kinematic_range_is_refused() {
    let params = edited(MechanismParams::paper_mechanism(), |p| {
        p.mount_point = [0.0, 0.0, 2.0e6]
    });
    assert_eq!(
        perch_model::Mechanism::<f64>::new(&params, PinchCapstan::paper()).err(),
        Some(Error::OutOfRange("mount_point"))
    );
    assert_eq!(
        perch_model::Mechanism::<f32>::new(&params, PinchCapstan::paper()).err(),
        Some(Error::OutOfRange("mount_point"))
    );
}

/// The strips' hinge axis is a direction: the reaction pulse is about the unit vector of the
/// given axis, with the same magnitude as about the paper's `y` axis, also for a finite axis
/// whose squared norm overflows (`1e300`), which must not become a zero axis.
#[test]
fn the_hinge_axis_is_a_direction() {
    let paper = MechanismParams::paper_mechanism();
    let far = perch_model::RelativeKinematics {
        perch: perch_model::Perch::horizontal_y(0.05).unwrap(),
        position: nalgebra::Vector3::new(0.0, 0.0, -1.0),
        velocity: nalgebra::Vector3::zeros(),
        attitude: nalgebra::UnitQuaternion::identity(),
        angular_velocity: nalgebra::Vector3::zeros(),
    };
    let pulse = |axis: [f64; 3]| {
        let params = edited(paper, |p| p.strip_hinge_axis = axis);
        let mut m = perch_model::Mechanism::<f64>::new(&params, PinchCapstan::paper()).unwrap();
        m.trigger().unwrap();
        (0..40)
            .map(|_| m.step(1e-3, &far).unwrap().torque)
            .collect::<Vec<_>>()
    };
    let about_y = pulse([0.0, 1.0, 0.0]);
    assert!(
        about_y.iter().any(|t| t.norm() > 0.01),
        "the pulse was felt"
    );
    // Each axis with its unit vector (3-4-5 triangles, so that the unit is exact), every
    // component of some axis neither 0 nor the largest.
    let cases = [
        ([0.0, 0.6, 0.8], [0.0, 0.6, 0.8]),
        ([0.0, 4.0, 3.0], [0.0, 0.8, 0.6]),
        ([3.0, 4.0, 0.0], [0.6, 0.8, 0.0]),
        ([0.0, 3e300, 4e300], [0.0, 0.6, 0.8]),
        ([0.0, 1e300, 0.0], [0.0, 1.0, 0.0]),
    ];
    for (axis, unit) in cases {
        let unit = nalgebra::Vector3::from(unit);
        for (t, reference) in pulse(axis).iter().zip(&about_y) {
            let want = unit * reference.y;
            assert!(
                (t - want).norm() <= 1e-12,
                "{axis:?}: {t:?} against {want:?}"
            );
        }
    }
}

/// The kinematics' check names the first refused field in the order position, velocity,
/// attitude, angular velocity, whatever comes after it, and tells a non-finite value from a
/// finite one beyond the range; the edge of the range itself is accepted.
#[test]
fn kinematics_name_the_first_refused_field() {
    use nalgebra::{Quaternion, UnitQuaternion, Vector3};
    let good = perch_model::RelativeKinematics {
        perch: perch_model::Perch::horizontal_y(0.05).unwrap(),
        position: Vector3::new(0.01, 0.0, -0.05),
        velocity: Vector3::new(0.0, 0.1, 0.2),
        attitude: UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
        angular_velocity: Vector3::new(0.5, 0.0, -0.5),
    };
    assert_eq!(good.validate(), Ok(()));
    let edge = perch_model::MAX_KINEMATIC;
    let mut at_edge = good;
    at_edge.position.x = -edge;
    at_edge.velocity.y = edge;
    at_edge.angular_velocity.z = edge;
    assert_eq!(at_edge.validate(), Ok(()));

    let beyond = 2.0 * edge;
    let not_unit = UnitQuaternion::new_unchecked(Quaternion::new(1.0, 1.0, 0.0, 0.0));
    let nan_attitude = UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
    type Edit = fn(
        &mut perch_model::RelativeKinematics<f64>,
        f64,
        UnitQuaternion<f64>,
        UnitQuaternion<f64>,
    );
    let edits: [(Edit, Error, Error); 4] = [
        (
            |k, v, _, _| k.position.z = v,
            Error::NonFinite("position"),
            Error::OutOfRange("position"),
        ),
        (
            |k, v, _, _| k.velocity.x = v,
            Error::NonFinite("velocity"),
            Error::OutOfRange("velocity"),
        ),
        (
            |k, v, nan, unit| k.attitude = if v.is_finite() { unit } else { nan },
            Error::NonFinite("attitude"),
            Error::OutOfRange("attitude"),
        ),
        (
            |k, v, _, _| k.angular_velocity.y = v,
            Error::NonFinite("angular_velocity"),
            Error::OutOfRange("angular_velocity"),
        ),
    ];
    for (i, (edit, non_finite, out_of_range)) in edits.iter().enumerate() {
        for (value, expected) in [
            (f64::NAN, non_finite),
            (f64::NEG_INFINITY, non_finite),
            (beyond, out_of_range),
            (-f64::MAX, out_of_range),
        ] {
            let mut k = good;
            edit(&mut k, value, nan_attitude, not_unit);
            assert_eq!(k.validate(), Err(*expected), "field {i}, {value}");
            // Every later field refused too (the other kind of refusal): still this field.
            for (later, _, _) in &edits[i + 1..] {
                let other = if value.is_finite() { f64::NAN } else { beyond };
                later(&mut k, other, nan_attitude, not_unit);
            }
            assert_eq!(k.validate(), Err(*expected), "field {i} first, {value}");
        }
    }
}

/// A closure that misses says why: the mount point above the bar (wrong side) or the hinge
/// across it (misaligned), each within reach; beyond the 30 mm reach below it.
#[test]
fn a_miss_reports_its_reason() {
    use nalgebra::{UnitQuaternion, Vector3};
    use perch_model::{CaptureOutcome, Mechanism, MissReason, Perch, RelativeKinematics};
    let d = 0.05;
    let at = |z: f64, yaw: f64| RelativeKinematics {
        perch: Perch::horizontal_y(d).unwrap(),
        position: Vector3::new(0.0, 0.0, z),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        angular_velocity: Vector3::zeros(),
    };
    let cases = [
        (at(0.5 * d + 0.002, 0.0), MissReason::WrongSide),
        (
            at(-(0.5 * d + 0.002), core::f64::consts::FRAC_PI_2),
            MissReason::Misaligned,
        ),
        (at(-(0.5 * d + 0.04), 0.0), MissReason::OutOfReach),
    ];
    for (kin, reason) in cases {
        let mut m = Mechanism::<f64>::paper();
        m.trigger().unwrap();
        for _ in 0..500 {
            m.step(1e-3, &kin).unwrap();
        }
        assert_eq!(m.state(), State::FreeClosed, "{reason:?}");
        match m.capture_outcome() {
            Some(CaptureOutcome::Missed { reason: r, gap }) => {
                assert_eq!(r, reason);
                assert!((gap - ((kin.position.z.abs()) - 0.5 * d)).abs() < 1e-12);
            }
            other => panic!("{reason:?}: {other:?}"),
        }
        assert!(m.missed_perch());
    }
}

/// `PerchPhysics::validate` refuses each part by name, and so does `Mechanism::with_physics`.
#[test]
fn perch_physics_refuses_each_part_by_name() {
    use perch_model::{
        CaptureRule, ContactLaw, GripJoint, HuntCrossley, Material, Mechanism, PerchPhysics,
        SlippingGrip,
    };
    let good = PerchPhysics::physical(Material::Wood);
    assert_eq!(good.validate(), Ok(()));
    assert_eq!(PerchPhysics::idealised().validate(), Ok(()));
    for reach in [0.002, 0.010] {
        let edge = edited(good, |p| p.capture = CaptureRule::OnSurface { reach });
        assert_eq!(edge.validate(), Ok(()), "reach {reach}");
    }
    let bad_reach = |reach: f64| edited(good, |p| p.capture = CaptureRule::OnSurface { reach });
    let cases = [
        (bad_reach(0.0019), Error::OutOfRange("capture_reach")),
        (bad_reach(0.0101), Error::OutOfRange("capture_reach")),
        (bad_reach(f64::NAN), Error::NonFinite("capture_reach")),
        (
            PerchPhysics {
                contact: ContactLaw::HuntCrossley(edited(HuntCrossley::paper(), |p| {
                    p.stiffness = -1.0
                })),
                ..good
            },
            Error::NonPositive("contact_stiffness"),
        ),
        (
            PerchPhysics {
                grip: GripJoint::Slipping(edited(SlippingGrip::paper(), |p| {
                    p.torsion_stiffness = -1.0
                })),
                ..good
            },
            Error::OutOfRange("grip_torsion_stiffness"),
        ),
        (
            edited(good, |p| p.material = Material::Custom(3.0)),
            Error::OutOfRange("friction"),
        ),
    ];
    for (physics, error) in cases {
        assert_eq!(physics.validate(), Err(error), "{physics:?}");
        assert_eq!(
            Mechanism::<f64>::with_physics(
                &MechanismParams::paper_mechanism(),
                PinchCapstan::paper(),
                &physics
            )
            .err(),
            Some(error)
        );
    }
}

/// `capture_gap` is the gap at the strips' arrival, as the outcome reports it.
#[test]
fn the_capture_gap_is_the_gap_at_arrival() {
    use nalgebra::{UnitQuaternion, Vector3};
    use perch_model::{CaptureOutcome, Mechanism, Perch, RelativeKinematics};
    let d = 0.05;
    for gap in [0.002, 0.01] {
        let kin = RelativeKinematics {
            perch: Perch::horizontal_y(d).unwrap(),
            position: Vector3::new(0.0, 0.0, -(0.5 * d + gap)),
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            angular_velocity: Vector3::zeros(),
        };
        let mut m = Mechanism::<f64>::paper();
        assert_eq!(m.capture_gap(), None);
        m.trigger().unwrap();
        for _ in 0..300 {
            m.step(1e-3, &kin).unwrap();
        }
        let g = m.capture_gap().unwrap();
        assert!((g - gap).abs() < 1e-12, "{g} against {gap}");
        assert_eq!(
            m.capture_outcome(),
            Some(CaptureOutcome::Captured { gap: g })
        );
    }
}
