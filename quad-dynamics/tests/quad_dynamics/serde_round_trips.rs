//! With the `serde` feature: every serialisable type survives a JSON round trip value for
//! value, and the validated types (`GustWindow`, `FanJet`) deserialise through their
//! constructors, so invalid JSON is refused with the constructor's message.

use nalgebra::{Quaternion, SVector, UnitQuaternion, Vector3};
use proptest::prelude::*;
use quad_dynamics::{
    Allocation, Calm, Clipping, DrydenAxis, EulerState, EulerTorque, FanJet, Frame, GustWindow,
    Inputs, ParasiticDragLaw, Priority, QuadParams, RigidBodyState, SplitMix64, StepReport,
    ThrustTorque, TimeGated, Wrench,
};
use test_support::edited;
use test_support::{
    assert_serialises_as, assert_written_as, config_number as number, config_vector as vector,
    round_trip,
};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn parameters_survive_a_round_trip(
        v in prop::collection::vec(number(), 18),
        per_axis in any::<bool>(),
    ) {
        let p = edited(QuadParams::paper_drone(), |p| { p.mass = v[0]; p.gravity = v[1]; p.inertia = [v[2], v[3], v[4]]; p.arm_length = v[5]; p.thrust_coefficient = v[6]; p.torque_coefficient = v[7]; p.rotor_speed_min = v[8]; p.rotor_speed_max = v[9]; p.motor_time_constant_up = v[10]; p.motor_time_constant_down = v[11]; p.parasitic_drag = [v[12], v[13], v[14]]; p.parasitic_drag_law = if per_axis { ParasiticDragLaw::PerAxis } else { ParasiticDragLaw::SpeedScaled }; p.rotor_drag = v[15]; p.rotor_inflow_drag = v[16]; p.motor_efficiency = v[17]; });
        // Plain data: deserialised as written, validated by the constructors that take it.
        prop_assert_eq!(round_trip(&p), p);
        let axis = DrydenAxis { scale_length: v[0], sigma: v[1] };
        prop_assert_eq!(round_trip(&axis), axis);
        let seed = v[2].to_bits();
        prop_assert_eq!(round_trip(&SplitMix64::new(seed)), SplitMix64::new(seed));
    }

    #[test]
    fn the_validated_wind_fields_deserialise_through_their_constructors(
        start in number(), ramps in [0.0..10.0f64, 0.0..10.0, 0.0..10.0],
        origin in vector(), direction in vector(), u0 in 0.0..50.0f64, x_core in 0.01..10.0f64,
    ) {
        let window = GustWindow::<f64>::new(start, ramps[0], ramps[1], ramps[2]).unwrap();
        prop_assert_eq!(round_trip(&window), window);
        let window32 = GustWindow::<f32>::new(start as f32, ramps[0] as f32, ramps[1] as f32, ramps[2] as f32).unwrap();
        prop_assert_eq!(round_trip(&window32), window32);
        if let Ok(jet) = FanJet::<f64>::new(Vector3::from(origin), Vector3::from(direction), u0, x_core) {
            let back = round_trip(&jet);
            // The axis is normalised again: equal to rounding.
            let probe = Vector3::new(1.0, 0.5, -0.25);
            use quad_dynamics::WindField;
            let (a, b) = (jet.velocity(&probe, 0.0), back.velocity(&probe, 0.0));
            prop_assert!((a - b).norm() <= 1e-12 * (1.0 + a.norm()), "{a} {b}");
            let gated = TimeGated { inner: jet, window };
            let back = round_trip(&gated);
            prop_assert_eq!(back.window, window);
            let (a, b) = (gated.inner.velocity(&probe, 0.0), back.inner.velocity(&probe, 0.0));
            prop_assert!((a - b).norm() <= 1e-12 * (1.0 + a.norm()), "{a} {b}");
        }
    }

    #[test]
    fn states_inputs_and_outcomes_survive_a_round_trip(
        p in vector(), v in vector(), w in vector(), q in [number(), number(), number(), number()],
        r in [number(), number(), number(), number()], flags in any::<[bool; 8]>(), n in any::<u32>(),
    ) {
        let state = RigidBodyState {
            position: Vector3::from(p),
            velocity: Vector3::from(v),
            attitude: UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])),
            body_rate: Vector3::from(w),
            rotor_speed: SVector::from(r),
        };
        prop_assert_eq!(round_trip(&state), state);
        let state32 = RigidBodyState::<f32> {
            position: state.position.map(|x| x as f32),
            velocity: state.velocity.map(|x| x as f32),
            attitude: UnitQuaternion::new_unchecked(Quaternion::from(state.attitude.coords.map(|x| x as f32))),
            body_rate: state.body_rate.map(|x| x as f32),
            rotor_speed: state.rotor_speed.map(|x| x as f32),
        };
        prop_assert_eq!(round_trip(&state32), state32);
        let frame = if flags[0] { Frame::Body } else { Frame::World };
        let wrench = Wrench { force: Vector3::from(p), torque: Vector3::from(v), frame, point: Vector3::from(w) };
        prop_assert_eq!(round_trip(&wrench), wrench);
        let inputs = Inputs { rotor_command: SVector::from(r), external: wrench };
        prop_assert_eq!(round_trip(&inputs), inputs);
        let report = StepReport::<f64> {
            energy: q[0],
            substeps: n,
            command_nonfinite: [flags[0], flags[1], flags[2], flags[3]],
            command_clamped: [flags[4], flags[5], flags[6], flags[7]],
            wrench_rejected: flags[1],
            wind_rejected: flags[2],
            dt_rejected: flags[3],
            state_rejected: flags[4],
        };
        prop_assert_eq!(round_trip(&report), report);
        let clipped = Clipping { thrust: flags[0], roll_pitch: flags[1], yaw: flags[2], nonfinite: flags[3], out_of_range: flags[4] };
        let demand = ThrustTorque::new(q[1], Vector3::from(v));
        let allocation = Allocation { rotor_speed: SVector::from(r), rotor_thrust: SVector::from(q), achieved: demand, clipped };
        prop_assert_eq!(round_trip(&allocation), allocation);
        let priority = if flags[5] { Priority::ThrustOverRollPitch } else { Priority::RollPitchOverThrust };
        prop_assert_eq!(round_trip(&priority), priority);
        let euler = EulerState { angles: Vector3::from(p), rates: Vector3::from(v) };
        prop_assert_eq!(round_trip(&euler), euler);
        for torque in [EulerTorque::Generalized(Vector3::from(w)), EulerTorque::Body(Vector3::from(w))] {
            prop_assert_eq!(round_trip(&torque), torque);
        }
        prop_assert_eq!(round_trip(&Calm), Calm);
    }
}

/// JSON that the constructors refuse is refused on deserialisation, with their message.
#[test]
fn invalid_wind_fields_are_refused_on_deserialisation() {
    let negative = r#"{"start":0.0,"ramp_up":-1.0,"hold":1.0,"ramp_down":1.0}"#;
    let e = serde_json::from_str::<GustWindow<f64>>(negative).unwrap_err();
    assert!(
        e.to_string().contains("`ramp_up` must not be negative"),
        "{e}"
    );
    let zero_axis = r#"{"origin":[0.0,0.0,0.0],"direction":[0.0,0.0,0.0],"u0":10.0,"x_core":3.0}"#;
    let e = serde_json::from_str::<FanJet<f64>>(zero_axis).unwrap_err();
    assert!(
        e.to_string().contains("`direction` must be positive"),
        "{e}"
    );
    let unknown = r#"{"start":0.0,"ramp_up":1.0,"hold":1.0,"ramp_down":1.0,"gain":2.0}"#;
    assert!(serde_json::from_str::<GustWindow<f64>>(unknown).is_err());
}

/// The validated fields are written as their constructors' arguments, by name (the fan's axis
/// as the normalised `direction`), in f64 and in f32, and read back from that JSON.
#[test]
fn the_wind_fields_are_written_as_their_constructors_arguments() {
    let json = r#"{"start":1.0,"ramp_up":0.5,"hold":2.0,"ramp_down":0.25}"#;
    assert_written_as(&GustWindow::<f64>::new(1.0, 0.5, 2.0, 0.25).unwrap(), json);
    assert_written_as(&GustWindow::<f32>::new(1.0, 0.5, 2.0, 0.25).unwrap(), json);
    let (origin, direction) = (Vector3::new(0.0, -3.0, 1.5), Vector3::new(0.0, 2.0, 0.0));
    let jet = FanJet::<f64>::new(origin, direction, 10.0, 0.5).unwrap();
    let json = r#"{"origin":[0.0,-3.0,1.5],"direction":[0.0,1.0,0.0],"u0":10.0,"x_core":0.5}"#;
    assert_written_as(&jet, json);
}

/// The error serialises (for a log or a report), the refused field's name with it.
#[test]
fn errors_serialise_with_the_field_they_name() {
    let non_positive = quad_dynamics::Error::NonPositive("mass");
    assert_serialises_as(&non_positive, r#"{"NonPositive":"mass"}"#);
}
