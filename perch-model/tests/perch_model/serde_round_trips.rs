//! With the `serde` feature: every serialisable type survives a JSON round trip value for
//! value, and the validated types (`Perch`, `PinchCapstan`, `SplitLogNormal`) deserialise
//! through their constructors, so invalid JSON is refused with the constructor's message.
#![cfg(feature = "serde")]

use nalgebra::{Quaternion, UnitQuaternion, Vector2, Vector3};
use perch_model::{
    Branch, CaptureOutcome, HuntCrossley, Material, MechanismCommand, MechanismParams,
    MechanismWrench, MissReason, Perch, PerchKind, PerchPhysics, PinchCapstan, RelativeKinematics,
    SlippingGrip, SplitLogNormal, State, TipState, VehicleState,
};
use proptest::prelude::*;
use test_support::edited;
use test_support::{
    assert_serialises_as, assert_written_as, config_number as number, config_vector as vector,
    round_trip,
};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn parameters_survive_a_round_trip(v in prop::collection::vec(number(), 12), mu in 0.01..2.0f64) {
        // Plain data: deserialised as written, validated by the constructors that take it.
        let p = edited(MechanismParams::paper_mechanism(), |p| { p.drone_mass = v[0]; p.trigger_latency = v[1]; p.closure_natural_frequency = v[2]; p.mount_point = [v[3], v[4], v[5]]; p.strip_hinge_axis = [v[6], v[7], v[8]]; p.contact_stiffness = v[9]; p.joint_clamp_damping = v[10]; p.take_up = v[11]; });
        prop_assert_eq!(round_trip(&p), p);
        let branch = Branch { diameter: v[0], length: v[1], damping_ratio: v[2], ..Branch::wooden(0.035, 1.2) };
        prop_assert_eq!(round_trip(&branch), branch);
        for kind in [PerchKind::Rigid { diameter: v[3] }, PerchKind::Branch(branch)] {
            prop_assert_eq!(round_trip(&kind), kind);
        }
        let contact = HuntCrossley { stiffness: v[4], damping_factor: v[5], ..HuntCrossley::paper() };
        prop_assert_eq!(round_trip(&contact), contact);
        let grip = SlippingGrip { torsion_stiffness: v[6], bending_damping: v[7], ..SlippingGrip::paper() };
        prop_assert_eq!(round_trip(&grip), grip);
        for material in Material::TABLE.into_iter().chain([Material::Custom(mu)]) {
            prop_assert_eq!(round_trip(&material), material);
            for physics in [PerchPhysics::idealised(), PerchPhysics::physical(material)] {
                prop_assert_eq!(round_trip(&physics), physics);
            }
        }
    }

    #[test]
    fn capacity_models_deserialise_through_their_constructors(
        beta in 0.5..6.0f64, d_lo in 0.02..0.05f64, span in 0.01..0.1f64, weight in 1.0..100.0f64,
        peak in 1.05..3.0f64,
    ) {
        let d_hi = d_lo + span;
        if let Ok(m) = PinchCapstan::<f64>::calibrated(beta, d_lo, d_hi, weight) {
            prop_assert_eq!(round_trip(&m), m);
        }
        if let Ok(m) = PinchCapstan::<f32>::calibrated(beta, d_lo, d_hi, weight) {
            prop_assert_eq!(round_trip(&m), m);
        }
        let d_peak = 0.5 * (d_lo + d_hi);
        let m = SplitLogNormal::<f64>::through(d_lo, d_hi, weight, d_peak, peak * weight).unwrap();
        prop_assert_eq!(round_trip(&m), m);
        let m = SplitLogNormal::<f32>::through(d_lo, d_hi, weight, d_peak, peak * weight).unwrap();
        prop_assert_eq!(round_trip(&m), m);
    }

    #[test]
    fn kinematics_states_and_outcomes_survive_a_round_trip(
        p in vector(), v in vector(), w in vector(), q in [number(), number(), number(), number()],
        d in 0.001..1.0f64, axis in vector(), k in 0..9usize, gap in number(), flags in any::<[bool; 2]>(),
    ) {
        let attitude = UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3]));
        if let Ok(perch) = Perch::<f64>::new(d, Vector3::from(axis)) {
            let back = round_trip(&perch);
            // The axis is normalised again: equal to rounding.
            prop_assert_eq!(back.diameter(), perch.diameter());
            prop_assert!((back.axis().into_inner() - perch.axis().into_inner()).amax() < 1e-15);
            let kin = RelativeKinematics {
                perch: back,
                position: Vector3::from(p),
                velocity: Vector3::from(v),
                attitude,
                angular_velocity: Vector3::from(w),
            };
            let again = round_trip(&kin);
            prop_assert_eq!(again.position, kin.position);
            prop_assert_eq!(again.velocity, kin.velocity);
            prop_assert_eq!(again.attitude, kin.attitude);
            prop_assert_eq!(again.angular_velocity, kin.angular_velocity);
            // The perch's axis is normalised once more on the way back: equal to rounding.
            prop_assert_eq!(again.perch.diameter(), kin.perch.diameter());
            prop_assert!((again.perch.axis().into_inner() - kin.perch.axis().into_inner()).amax() < 1e-15);
        }
        let vehicle = VehicleState {
            position: Vector3::from(p),
            velocity: Vector3::from(v),
            attitude,
            angular_velocity: Vector3::from(w),
        };
        prop_assert_eq!(round_trip(&vehicle), vehicle);
        let wrench = MechanismWrench { force: Vector3::from(p), torque: Vector3::from(w) };
        prop_assert_eq!(round_trip(&wrench), wrench);
        let tip = TipState {
            deflection: Vector2::new(p[0], p[1]),
            twist: p[2],
            deflection_rate: Vector2::new(v[0], v[1]),
            twist_rate: v[2],
        };
        prop_assert_eq!(round_trip(&tip), tip);
        let tip32 = TipState::<f32> {
            deflection: tip.deflection.map(|x| x as f32),
            twist: tip.twist as f32,
            deflection_rate: tip.deflection_rate.map(|x| x as f32),
            twist_rate: tip.twist_rate as f32,
        };
        prop_assert_eq!(round_trip(&tip32), tip32);
        prop_assert_eq!(round_trip(&State::ALL[k]), State::ALL[k]);
        let command = [MechanismCommand::Trigger, MechanismCommand::Escape, MechanismCommand::Tension, MechanismCommand::Arm][k % 4];
        prop_assert_eq!(round_trip(&command), command);
        let reason = [MissReason::OutOfReach, MissReason::WrongSide, MissReason::Misaligned, MissReason::TooThin][k % 4];
        let outcome = if flags[0] {
            CaptureOutcome::Captured { gap }
        } else {
            CaptureOutcome::Missed { gap, reason }
        };
        prop_assert_eq!(round_trip(&outcome), outcome);
    }
}

/// JSON that the constructors refuse is refused on deserialisation, with their message.
#[test]
fn invalid_validated_types_are_refused_on_deserialisation() {
    let thin = r#"{"diameter":-0.05,"axis":[0.0,1.0,0.0]}"#;
    let e = serde_json::from_str::<Perch<f64>>(thin).unwrap_err();
    assert!(
        e.to_string()
            .contains("`diameter` must be strictly positive"),
        "{e}"
    );
    let huge = r#"{"stall_force":1e305,"coil_diameter":0.031,"beta":2.5}"#;
    let e = serde_json::from_str::<PinchCapstan<f64>>(huge).unwrap_err();
    assert!(e.to_string().contains("`stall_force` is outside"), "{e}");
    let overflows_f32 = r#"{"stall_force":27.8,"coil_diameter":0.031,"beta":1e30}"#;
    let e = serde_json::from_str::<PinchCapstan<f32>>(overflows_f32).unwrap_err();
    assert!(e.to_string().contains("`beta` is outside"), "{e}");
    let flat = r#"{"peak_force":40.0,"peak_diameter":0.047,"sigma_left":0.0,"sigma_right":0.6}"#;
    let e = serde_json::from_str::<SplitLogNormal<f64>>(flat).unwrap_err();
    assert!(e.to_string().contains("`sigma_left`"), "{e}");
    let unknown = r#"{"stall_force":27.8,"coil_diameter":0.031,"beta":2.5,"mu":0.5}"#;
    assert!(serde_json::from_str::<PinchCapstan<f64>>(unknown).is_err());
    assert_eq!(
        round_trip(&PinchCapstan::<f64>::paper()),
        PinchCapstan::<f64>::paper()
    );
}

/// The validated types are written as their constructors' arguments, by name (the perch's
/// axis normalised), in f64 and in f32, and read back from that JSON.
#[test]
fn the_validated_types_are_written_as_their_constructors_arguments() {
    let perch = Perch::<f64>::new(0.05, Vector3::new(0.0, 2.0, 0.0)).unwrap();
    assert_written_as(&perch, r#"{"diameter":0.05,"axis":[0.0,1.0,0.0]}"#);
    let json = r#"{"stall_force":27.5,"coil_diameter":0.03125,"beta":2.5}"#;
    assert_written_as(&PinchCapstan::<f64>::new(27.5, 0.03125, 2.5).unwrap(), json);
    assert_written_as(&PinchCapstan::<f32>::new(27.5, 0.03125, 2.5).unwrap(), json);
    let shape = SplitLogNormal::<f64>::new(40.0, 0.046875, 0.25, 0.5).unwrap();
    let json =
        r#"{"peak_force":40.0,"peak_diameter":0.046875,"sigma_left":0.25,"sigma_right":0.5}"#;
    assert_written_as(&shape, json);
}

/// The error serialises (for a log or a report), with the field it names or the refused
/// command and the state that refused it.
#[test]
fn errors_serialise_with_what_they_name() {
    let out_of_range = perch_model::Error::OutOfRange("diameter");
    assert_serialises_as(&out_of_range, r#"{"OutOfRange":"diameter"}"#);
    let illegal = perch_model::Error::IllegalCommand {
        command: perch_model::MechanismCommand::Trigger,
        state: State::Released,
    };
    let json = r#"{"IllegalCommand":{"command":"Trigger","state":"Released"}}"#;
    assert_serialises_as(&illegal, json);
}
