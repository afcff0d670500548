//! The parameters as the mechanism uses them: the hinge axis normalised, and the refusal of
//! coefficients the float type cannot carry.

use nalgebra::{UnitQuaternion, Vector3};
use perch_model::{Error, Mechanism, MechanismParams, Perch, PinchCapstan, RelativeKinematics};
use test_support::edited;

/// Level, at rest, a metre below a 50 mm bar: out of reach.
fn far_below_the_bar() -> RelativeKinematics<f64> {
    RelativeKinematics {
        perch: Perch::horizontal_y(0.05).expect("a bar"),
        position: Vector3::new(0.0, 0.0, -1.025),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
        angular_velocity: Vector3::zeros(),
    }
}

/// The largest release torque seen while the strips snap shut on nothing, stepping at 0.1 ms.
fn peak_release_torque(params: &MechanismParams) -> Vector3<f64> {
    let mut m = Mechanism::<f64>::new(params, PinchCapstan::paper()).expect("valid");
    let far = far_below_the_bar();
    m.trigger().expect("armed");
    let mut peak = Vector3::zeros();
    for _ in 0..2000 {
        let w = m.step(1e-4, &far).expect("steps");
        if w.torque.norm() > peak.norm() {
            peak = w.torque;
        }
    }
    peak
}

#[test]
fn the_hinge_axis_is_normalised_before_use() {
    // The release reaction is asymmetry × strip torque about the *unit* hinge axis, however
    // long the axis given: [1, 3, 0.5] has length √10.25, and no component is 0 or 2 (where
    // x·x = x + x would hide a wrong norm).
    let mut params = MechanismParams::paper_mechanism();
    params.strip_hinge_axis = [1.0, 3.0, 0.5];
    params.strip_asymmetry = 0.2;
    let peak = peak_release_torque(&params);
    let expected_magnitude = 0.2 * params.strip_torque;
    let unit = Vector3::new(1.0, 3.0, 0.5) / 10.25_f64.sqrt();
    // The 4u(1−u) pulse peaks at 1 mid-way; 0.1 ms steps sample it within 1e-4 of the peak.
    assert!(
        (peak.norm() - expected_magnitude).abs() < 1e-4 * expected_magnitude,
        "{} vs {expected_magnitude}",
        peak.norm()
    );
    assert!((peak.normalize() - unit).norm() < 1e-9, "{peak}");
}

#[test]
fn a_stiffness_whose_forces_overflow_f32_is_refused_in_f32_only() {
    // 1e30 N/m over the stated kinematic range (4e6 m of deflection) is 4e36 N: finite in f32
    // but beyond its margin T::MAX/1e3 = 3.4e35, so refused for f32; fine for f64.
    let mut params = MechanismParams::paper_mechanism();
    params.contact_stiffness = 1e30;
    params.restitution = 0.5;
    refused_in_f32(&params, "contact_stiffness");
    assert!(refusal::<f64>(&params).is_none());
    // The same for a joint stiffness, and a value just inside the margin is accepted.
    let mut params = MechanismParams::paper_mechanism();
    params.joint_stiffness = 1e30;
    refused_in_f32(&params, "joint_stiffness");
    // The margin counts the whole range, four times MAX_KINEMATIC: 1e29 × 4e6 = 4e35 is
    // beyond 3.4e35 (refused) although 1e29 × 1e6 would not be; 5e28 × 4e6 = 2e35 is inside.
    f32_margin_edge("joint_stiffness", |p, v| p.joint_stiffness = v, 1e29, 5e28);
}

#[test]
fn a_time_constant_below_the_smallest_normal_float_is_refused() {
    // 5e-39 s is positive in f64 but a subnormal in f32 (its smallest normal is 1.18e-38):
    // refused for f32, accepted for f64. 1e-37 is a normal f32 and accepted.
    for (value, f32_ok) in [(5e-39, false), (1e-37, true)] {
        let mut params = MechanismParams::paper_mechanism();
        params.pinch_time = value;
        assert_eq!(
            refusal::<f32>(&params).is_none(),
            f32_ok,
            "pinch_time {value:e}"
        );
        if !f32_ok {
            refused_in_f32(&params, "pinch_time");
        }
        assert!(refusal::<f64>(&params).is_none());
    }
}

#[test]
fn a_capture_reach_beyond_the_margin_is_refused() {
    // |v| ≤ T::MAX/1e3: 1e36 is finite in f32 but beyond 3.4e35.
    f32_margin_edge("capture_reach", |p, v| p.capture_reach = v, 1e36, 1e35);
}

/// The paper's mechanism with `name` set to `refused` is refused naming it in `f32` and
/// accepted in `f64`; set to `accepted`, both accept it.
fn f32_margin_edge(
    name: &'static str,
    set: fn(&mut MechanismParams, f64),
    refused: f64,
    accepted: f64,
) {
    let mut params = MechanismParams::paper_mechanism();
    set(&mut params, refused);
    refused_in_f32(&params, name);
    assert!(
        refusal::<f64>(&params).is_none(),
        "{name} = {refused:e} in f64"
    );
    set(&mut params, accepted);
    assert!(
        refusal::<f32>(&params).is_none(),
        "{name} = {accepted:e} in f32"
    );
    assert!(
        refusal::<f64>(&params).is_none(),
        "{name} = {accepted:e} in f64"
    );
}

/// The parameter checks at their edges: a misalignment of exactly π/2 and an asymmetry of
/// exactly ±1 are allowed; the hinge axis is refused only when its length (all three
/// components) is below 1e-9.
#[test]
fn parameter_checks_hold_at_their_edges() {
    let p = MechanismParams::paper_mechanism();
    let ok = |q: MechanismParams| refusal::<f64>(&q);
    assert_eq!(
        ok(edited(p, |p| p.max_misalignment = core::f64::consts::FRAC_PI_2)),
        None
    );
    assert_eq!(ok(edited(p, |p| p.strip_asymmetry = 1.0)), None);
    assert_eq!(ok(edited(p, |p| p.strip_asymmetry = -1.0)), None);
    assert_eq!(
        ok(edited(p, |p| p.strip_hinge_axis = [1.0, 0.0, 1.0])),
        None
    );
    assert_eq!(
        ok(edited(p, |p| p.strip_hinge_axis = [0.0, 1.0, 1.0])),
        None
    );
    for tiny in [[1e-10, 0.0, 0.0], [0.0, 1e-10, 0.0], [0.0, 0.0, 1e-10]] {
        assert_eq!(
            ok(edited(p, |p| p.strip_hinge_axis = tiny)),
            Some(Error::ZeroVector("strip_hinge_axis")),
            "{tiny:?}"
        );
    }
}

/// What building a mechanism in `T` from `params` (with the paper's capacity) refuses.
fn refusal<T: nalgebra::RealField + Copy>(params: &MechanismParams) -> Option<Error> {
    Mechanism::<T>::new(params, PinchCapstan::paper()).err()
}

/// Building `params` in `f32` is refused as out of range, naming `field`.
#[track_caller]
fn refused_in_f32(params: &MechanismParams, field: &'static str) {
    assert_eq!(refusal::<f32>(params), Some(Error::OutOfRange(field)));
}
