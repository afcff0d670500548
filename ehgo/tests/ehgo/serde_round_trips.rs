//! With `--features serde`: every parameter type, the estimate and the range survive a
//! JSON round trip bit for bit, and a parameter file with the wrong number of channels is
//! refused by the deserialiser (before any constructor sees it).
#![cfg(feature = "serde")]

use crate::common::gains;
use ehgo::analysis::Noise;
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, Discretization, Estimate, FilteredCascadedEhgoParams,
    InputGain, InputRange, LowPowerEhgoParams, StandardEhgoParams,
};
use nalgebra::SVector;
use proptest::prelude::*;
use test_support::assert_round_trip;

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e300..1e300_f64,
        -1.0..1.0_f64,
        Just(0.0),
        Just(f64::MIN_POSITIVE)
    ]
}

/// Three channels of [`finite`] values.
fn triple() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(finite())
}

fn input_gain() -> impl Strategy<Value = InputGain<3>> {
    prop_oneof![
        Just(InputGain::Acceleration),
        triple().prop_map(InputGain::NominalMass),
        triple().prop_map(InputGain::PerChannel),
        prop::array::uniform3(triple()).prop_map(InputGain::InverseOf),
        prop::array::uniform3(triple()).prop_map(InputGain::Matrix),
    ]
}

fn discretization() -> impl Strategy<Value = Discretization> {
    prop_oneof![
        Just(Discretization::MatchedPole),
        Just(Discretization::ForwardEuler)
    ]
}

proptest! {
    #[test]
    fn cascaded_and_filtered_params_round_trip(
        [l1, l2, epsilon, tau] in prop::array::uniform4(triple()),
        h in finite(),
        d in discretization(),
        gain in input_gain(),
        r_max in prop::option::of(finite()),
    ) {
        let params = CascadedEhgoParams::<3> {
            l1, l2, epsilon, sample_period: h, discretization: d, input_gain: gain,
            max_gain_ratio: r_max,
        };
        assert_round_trip(&params);
        assert_round_trip(&FilteredCascadedEhgoParams::per_channel(params, tau));
        assert_round_trip(&params.channel(1).unwrap());
    }

    #[test]
    fn standard_and_low_power_params_round_trip(
        [alpha, epsilon] in prop::array::uniform2(triple()),
        gains in prop::array::uniform4(finite()),
        (h, filtered) in (finite(), any::<bool>()),
        gain in input_gain(),
    ) {
        let mut standard = StandardEhgoParams::<3>::per_channel(alpha, epsilon, h)
            .with_input_gain(gain);
        standard.filtered = filtered;
        assert_round_trip(&standard);
        assert_round_trip(&LowPowerEhgoParams::<3>::per_channel(gains, epsilon, h).with_input_gain(gain));
    }

    #[test]
    fn estimates_ranges_and_noise_round_trip(
        [rate, disturbance] in prop::array::uniform2(triple()),
        sigma in finite(),
    ) {
        assert_round_trip(&Estimate::<f64, 3> {
            rate: SVector::from(rate),
            disturbance: SVector::from(disturbance),
        });
        assert_round_trip(&InputRange { measurement: rate[0], input: rate[1], acceleration: rate[2], rate: sigma });
        assert_round_trip(&Noise::Rms(sigma));
        assert_round_trip(&Noise::Density(sigma));
    }
}

/// A parameter file written by hand is read the way the fields are named, and builds the
/// same observer; a channel too many or too few is refused by the deserialiser.
#[test]
fn a_parameter_file_builds_the_observer_it_names() {
    let text = r#"{"l1":[4.0,2.0],"l2":[1.0,1.0],"epsilon":[0.02,0.05],"sample_period":0.001,
        "discretization":"MatchedPole","input_gain":{"NominalMass":[2.7,2.7]},"max_gain_ratio":null}"#;
    let params: CascadedEhgoParams<2> = serde_json::from_str(text).unwrap();
    let expected =
        CascadedEhgoParams::per_channel([gains(4.0, 1.0, 0.02), gains(2.0, 1.0, 0.05)], 1e-3)
            .with_input_gain(InputGain::NominalMass([2.7, 2.7]));
    assert_eq!(params, expected);
    assert_eq!(
        CascadedEhgo::<f32, 2>::new(&params).unwrap(),
        CascadedEhgo::<f32, 2>::new(&expected).unwrap()
    );
    for (epsilon, length) in [("[0.02,0.05,0.1]", 3), ("[0.02]", 1)] {
        let wrong = text.replace("[0.02,0.05]", epsilon);
        let error = serde_json::from_str::<CascadedEhgoParams<2>>(&wrong).unwrap_err();
        let expected = format!("invalid length {length}, expected a sequence of 2 elements");
        assert!(error.to_string().contains(&expected), "{error}");
    }
    // A matrix row too long or too short is refused the same way.
    let matrix = r#"{"InverseOf":[[2.0,0.0],[0.0,2.0]]}"#;
    let gain: InputGain<2> = serde_json::from_str(matrix).unwrap();
    assert_eq!(gain, InputGain::InverseOf([[2.0, 0.0], [0.0, 2.0]]));
    let ragged = r#"{"InverseOf":[[2.0,0.0],[0.0]]}"#;
    assert!(serde_json::from_str::<InputGain<2>>(ragged).is_err());
}
