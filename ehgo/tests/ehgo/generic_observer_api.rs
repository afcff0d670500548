//! What generic code sees of every observer through [`ChannelObserver`]: the stated range
//! and finiteness (the self-restart count: `constructors`, `hostile_inputs`); the named per-channel parameters, `β`, and the errors that
//! name the value and the bound.

use crate::common::gains;
use ehgo::analysis::{ChannelModel, Noise, optimal_epsilon};
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, ChannelObserver, Error, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, InputRange, LowPowerEhgo, LowPowerEhgoParams, Observer,
    StandardEhgo, StandardEhgoParams,
};
use nalgebra::{SVector, Vector1};

/// One generic function serves every observer: it reads the range the observer refuses
/// beyond, and the observer indeed refuses just past it and accepts just inside it.
fn range_is_what_the_observer_refuses<O: ChannelObserver<f32, 1>>(mut o: O, name: &str) {
    let range: InputRange<f32> = o.input_range();
    assert!(o.is_finite(), "{name}");
    let inside = Vector1::new(range.measurement * 0.5);
    let beyond = Vector1::new(range.measurement * 2.0);
    assert_eq!(
        o.observe(&beyond),
        Err(Error::MeasurementOutOfRange),
        "{name}"
    );
    assert!(o.observe(&inside).is_ok(), "{name}");
    assert_eq!(
        o.propagate(&Vector1::new(range.input * 2.0)),
        Err(Error::InputOutOfRange),
        "{name}"
    );
    assert_eq!(o.propagate(&Vector1::new(0.0)), Ok(()), "{name}");
    assert_eq!(o.restarts(), 0, "{name}");
}

#[test]
fn every_observer_states_its_range_and_finiteness_through_the_trait() {
    let c = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
    let cascaded = CascadedEhgo::<f32, 1>::new(&c).unwrap();
    assert_eq!(
        ChannelObserver::input_range(&cascaded),
        cascaded.input_range()
    );
    range_is_what_the_observer_refuses(cascaded, "cascaded");
    let standard = StandardEhgoParams::binomial(0.02, 1e-3);
    range_is_what_the_observer_refuses(StandardEhgo::<f32, 1>::new(&standard).unwrap(), "standard");
    let filtered = FilteredCascadedEhgoParams::new(c, 0.005);
    range_is_what_the_observer_refuses(
        FilteredCascadedEhgo::<f32, 1>::new(&filtered).unwrap(),
        "filtered",
    );
    let low_power = LowPowerEhgoParams::binomial(0.02, 1e-3);
    range_is_what_the_observer_refuses(
        LowPowerEhgo::<f32, 1>::new(&low_power).unwrap(),
        "low power",
    );
}

#[test]
fn betas_are_the_matched_pole_fractions_in_f64() {
    let params =
        CascadedEhgoParams::per_channel([gains(4.0, 1.0, 0.02), gains(2.0, 3.0, 0.05)], 1e-3);
    let o = CascadedEhgo::<f32, 2>::new(&params).unwrap();
    let (beta1, beta2) = o.betas();
    let expected = |l: f64, eps: f64| 1.0 - (-1e-3 * l / eps).exp();
    let close = |got: [f64; 2], want: [f64; 2]| {
        got.iter()
            .zip(want)
            .all(|(g, w)| (g / w - 1.0).abs() < 1e-14)
    };
    assert!(
        close(beta1, [expected(4.0, 0.02), expected(2.0, 0.05)]),
        "{beta1:?}"
    );
    assert!(
        close(beta2, [expected(1.0, 0.02), expected(3.0, 0.05)]),
        "{beta2:?}"
    );
    // The stage's gain is β/h in T.
    let gain = o.stages().head().gain();
    assert!((f64::from(gain[0]) * 1e-3 / beta1[0] - 1.0).abs() < 1e-6);
}

#[test]
fn per_channel_gains_round_trip_by_name() {
    let gains = [gains(4.0, 1.0, 0.02), gains(3.0, 2.0, 0.05)];
    let params = CascadedEhgoParams::per_channel(gains, 1e-3);
    assert_eq!(params.channel(0), Some(gains[0]));
    assert_eq!(params.channel(1), Some(gains[1]));
    assert_eq!(params.channel(2), None);
}

/// The per-channel binomial standard EHGO is, channel by channel, the one-channel binomial
/// observer with that channel's ε.
#[test]
fn binomial_per_channel_is_the_binomial_observer_on_each_channel() {
    let mut both = StandardEhgo::<f64, 2>::new(&StandardEhgoParams::binomial_per_channel(
        [0.02, 0.05],
        1e-3,
    ))
    .unwrap();
    let mut first = StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3)).unwrap();
    let mut second =
        StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(0.05, 1e-3)).unwrap();
    for k in 0..500 {
        let t = f64::from(k) * 1e-3;
        let (a, b) = ((3.0 * t).sin(), (2.0 * t).cos());
        let e = both.observe(&SVector::from([a, b])).unwrap();
        assert_eq!(e.rate[0], first.observe(&Vector1::new(a)).unwrap().rate[0]);
        assert_eq!(e.rate[1], second.observe(&Vector1::new(b)).unwrap().rate[0]);
        both.propagate(&SVector::from([0.1, -0.2])).unwrap();
        first.propagate(&Vector1::new(0.1)).unwrap();
        second.propagate(&Vector1::new(-0.2)).unwrap();
    }
}

/// `τ = 1e39` in `f32`: the retain factor `1 − h/τ` rounds to 1 and the filter would never
/// pass the measurement: refused, naming the value and the bound (`≈ 2h/ε_f32`). A long but
/// representable τ is accepted.
#[test]
fn a_filter_time_constant_the_scalar_cannot_hold_is_refused() {
    let c = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
    let refused = FilteredCascadedEhgo::<f32, 1>::new(&FilteredCascadedEhgoParams::new(c, 1e39));
    match refused {
        Err(Error::Unrepresentable { name, value, bound }) => {
            assert_eq!(name, "filter_time_constant");
            assert_eq!(value, 1e39);
            let expected = 1e-3 / (f64::from(f32::EPSILON) / 2.0);
            assert!((bound / expected - 1.0).abs() < 1e-12, "{bound}");
        }
        other => panic!("{other:?}"),
    }
    assert!(FilteredCascadedEhgo::<f32, 1>::new(&FilteredCascadedEhgoParams::new(c, 1e3)).is_ok());
    // In f64 the same τ is far inside the bound (2h/ε_f64 ≈ 9e12 s).
    assert!(FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(c, 1e6)).is_ok());
}

#[test]
fn analysis_errors_name_the_channel_and_the_interval() {
    let c = CascadedEhgoParams::<2>::uniform(4.0, 1.0, 0.02, 1e-3);
    assert_eq!(
        ChannelModel::cascaded(&c, 2).err(),
        Some(Error::ChannelOutOfRange {
            channel: 2,
            channels: 2
        })
    );
    let s = StandardEhgoParams::<2>::binomial(0.02, 1e-3);
    assert_eq!(
        ChannelModel::standard(&s, 5).err(),
        Some(Error::ChannelOutOfRange {
            channel: 5,
            channels: 2
        })
    );
    let design = |eps: f64| {
        ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(4.0, 1.0, eps, 1e-3), 0)
    };
    assert_eq!(
        optimal_epsilon(design, Noise::Rms(1e-3), 1.0, 0.5, 0.1).err(),
        Some(Error::EmptyRange {
            name: "epsilon",
            min: 0.5,
            max: 0.1
        })
    );
}
