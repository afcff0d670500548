//! With `--features serde`: the law's and the PID's parameters, the gains, references and
//! statuses survive a JSON round trip bit for bit, and a file builds the controller it names.
#![cfg(feature = "serde")]

use nalgebra::SVector;
use proptest::prelude::*;
use sat_control::tuning::{PdGains, PidGains};
use sat_control::{
    AntiWindup, ControlOutput, LawParams, NominalGain, Pid, PidParams, Reference, Status,
};
use test_support::assert_round_trip;

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![-1e300..1e300_f64, -1.0..1.0_f64, Just(0.0)]
}

/// Three channels of [`finite`] values.
fn triple() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(finite())
}

fn anti_windup() -> impl Strategy<Value = AntiWindup> {
    prop_oneof![
        Just(AntiWindup::None),
        Just(AntiWindup::ConditionalIntegration),
        finite().prop_map(|t| AntiWindup::BackCalculation { tracking_time: t }),
    ]
}

proptest! {
    #[test]
    fn law_params_round_trip(
        [kp, kd, bound, m0, kappa] in prop::array::uniform5(triple()),
        inertia in prop::array::uniform3(triple()),
        (feed_forward, mass) in any::<(bool, bool)>(),
    ) {
        let nominal_gain = if mass { NominalGain::Mass(m0) } else { NominalGain::Inertia(inertia) };
        assert_round_trip(&LawParams::<3> { kp, kd, bound, nominal_gain, feed_forward, known_acceleration: kappa });
        assert_round_trip(&PdGains { kp: kp[0], kd: kd[0] });
        assert_round_trip(&PidGains { kp: kp[0], ki: kd[1], kd: kd[2] });
    }

    #[test]
    fn pid_params_round_trip(
        [gains, limits] in prop::array::uniform2(triple()),
        (filter, windup, h) in (finite(), anti_windup(), finite()),
    ) {
        let mut p = PidParams::<3>::uniform(gains[0], gains[1], gains[2], limits[0], h);
        p.derivative_filter = filter;
        p.anti_windup = windup;
        p.bias = limits;
        p.feed_forward = gains;
        assert_round_trip(&p);
    }

    #[test]
    fn references_and_outputs_round_trip(
        [a, b, c] in prop::array::uniform3(triple()),
    ) {
        let r = Reference::<f64, 3>::new(SVector::from(a), SVector::from(b), SVector::from(c));
        assert_round_trip(&r);
        for status in [Status::Ok, Status::Saturated, Status::HeldMeasurementRejected, Status::ObserverReset] {
            assert_round_trip(&status);
        }
        let out = ControlOutput::<f64, 3> { u: SVector::from(a), status: Status::Saturated };
        let text = serde_json::to_string(&out).unwrap();
        assert!(text.contains("Saturated"), "{text}");
        assert_round_trip(&out);
    }
}

/// A PID configured from a file is the PID the same numbers build in code.
#[test]
fn a_pid_file_builds_the_pid_it_names() {
    let code = PidParams::<1>::uniform(6.0, 1.5, 2.0, 20.0, 2e-3);
    let text = serde_json::to_string_pretty(&code).unwrap();
    let file: PidParams<1> = serde_json::from_str(&text).unwrap();
    assert_eq!(
        Pid::<f32, 1>::new(&file).unwrap(),
        Pid::<f32, 1>::new(&code).unwrap()
    );
    assert!(
        serde_json::from_str::<PidParams<2>>(&text).is_err(),
        "one channel read as two"
    );
}
