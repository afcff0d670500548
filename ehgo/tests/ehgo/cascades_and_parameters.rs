//! Cascades of any depth, and the validation of every parameter.

#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use crate::common;

use common::*;
use ehgo::{
    Cascade, CascadedEhgo, CascadedEhgoParams, Discretization, Error, HighGainStage, InputGain,
    Observer, Stage,
};
use nalgebra::{Vector1, Vector2, Vector3};

/// Least-squares slope of log(err) against log(ε).
fn slope(eps: &[f64], err: &[f64]) -> f64 {
    let n = eps.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = eps.iter().zip(err).map(|(e, r)| (e.ln(), r.ln())).unzip();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

mod depth_three {
    use super::*;
    type T = f64;

    /// A depth-3 cascade on a triple integrator `x1''' = x4` estimates x2, x3 and the
    /// extended state x4 with O(ε) error: the fitted log–log slope of each is ≈ 1.
    /// In f64: a third derivative amplifies f32 rounding by (l/ε)³, which would swamp the
    /// O(ε) error being measured (`observer-math` §6.6, scaling tests).
    #[test]
    fn depth_three_cascade_estimates_a_triple_integrator_with_order_epsilon() {
        let h = 2e-4;
        let epsilons = [0.04, 0.02, 0.01, 0.005];
        let w = 2.0;
        let mut errors = [[0.0; 4]; 3];
        for (n, &eps) in epsilons.iter().enumerate() {
            let stage = || {
                HighGainStage::<T, 2>::new([1.0, 2.0], [eps, eps], h, Discretization::MatchedPole)
                    .unwrap()
            };
            let mut chain = Cascade::new(stage(), Cascade::new(stage(), stage()));
            // Two channels: x1 = sin(wt) and x1 = 0.5 cos(wt) + t.
            let truth = |t: f64| {
                let (s, c) = (w * t).sin_cos();
                [
                    [s, w * c, -w * w * s, -w * w * w * c],
                    [
                        0.5 * c + t,
                        -0.5 * w * s + 1.0,
                        -0.5 * w * w * c,
                        0.5 * w * w * w * s,
                    ],
                ]
            };
            let x0 = truth(0.0);
            chain
                .reset_to(
                    &Vector2::new(to::<T>(x0[0][0]), to(x0[1][0])),
                    &(
                        Vector2::new(to::<T>(x0[0][1]), to(x0[1][1])),
                        (
                            Vector2::new(to::<T>(x0[0][2]), to(x0[1][2])),
                            Vector2::new(to::<T>(x0[0][3]), to(x0[1][3])),
                        ),
                    ),
                )
                .unwrap();
            for k in 0..(3.0 / h) as usize {
                let t = k as f64 * h;
                let x = truth(t);
                let (x2, (x3, x4)) = chain
                    .observe(&Vector2::new(to::<T>(x[0][0]), to(x[1][0])))
                    .unwrap();
                chain.propagate(&Vector2::zeros()).unwrap();
                if t > 1.0 {
                    for ch in 0..2 {
                        errors[0][n] =
                            f64::max(errors[0][n], (x[ch][1] - Into::<f64>::into(x2[ch])).abs());
                        errors[1][n] =
                            f64::max(errors[1][n], (x[ch][2] - Into::<f64>::into(x3[ch])).abs());
                        errors[2][n] =
                            f64::max(errors[2][n], (x[ch][3] - Into::<f64>::into(x4[ch])).abs());
                    }
                }
            }
        }
        for (name, e) in ["x2", "x3", "x4"].iter().zip(&errors) {
            let s = slope(&epsilons, e);
            assert!(
                (0.85..=1.15).contains(&s),
                "{name}: slope {s}, errors {e:?}"
            );
        }
    }
}

test_support::for_f32_f64! {
    #[test]
    fn every_parameter_is_validated_with_its_name() {
        let ok = CascadedEhgoParams::<3>::uniform(4.0, 1.0, 0.02, 1e-3);
        let build = |p: CascadedEhgoParams<3>| CascadedEhgo::<T, 3>::new(&p).map(|_| ());
        assert_eq!(build(ok), Ok(()));
        let mut p = ok; p.l1[1] = 0.0; assert_eq!(build(p), Err(Error::NonPositive("l1")));
        let mut p = ok; p.l2[2] = -1.0; assert_eq!(build(p), Err(Error::NonPositive("l2")));
        let mut p = ok; p.l2[2] = f64::NAN; assert_eq!(build(p), Err(Error::NonFinite("l2")));
        let mut p = ok; p.epsilon[0] = 0.0; assert_eq!(build(p), Err(Error::NonPositive("epsilon")));
        let mut p = ok; p.epsilon[0] = f64::INFINITY; assert_eq!(build(p), Err(Error::NonFinite("epsilon")));
        let mut p = ok; p.sample_period = -1e-3; assert_eq!(build(p), Err(Error::NonPositive("sample_period")));
        let mut p = ok; p.epsilon[0] = 1e-320; assert_eq!(build(p), Err(Error::NonFinite("h*l/epsilon")));
        // Forward Euler: refused at h·l/ε ≥ 2, flagged above 1.
        let euler = ok.with_discretization(Discretization::ForwardEuler);
        // The refusal names the gain, the first refused channel and its step h·l/ε.
        let mut p = euler; p.epsilon = [0.002; 3]; assert_eq!(build(p), Err(Error::UnstableStage { gain: "l1", channel: 0, step: 1e-3 * 4.0 / 0.002 }));
        let mut p = euler; p.epsilon = [0.02, 0.02, 0.002]; assert_eq!(build(p), Err(Error::UnstableStage { gain: "l1", channel: 2, step: 1e-3 * 4.0 / 0.002 }));
        let mut p = euler; p.l2 = [1.0, 50.0, 1.0]; assert_eq!(build(p), Err(Error::UnstableStage { gain: "l2", channel: 1, step: 1e-3 * 50.0 / 0.02 }));
        let mut p = euler; p.epsilon = [0.0025; 3];
        let flagged = CascadedEhgo::<T, 3>::new(&p).unwrap().advisories();
        assert!(flagged.oscillatory && flagged.finite_differencing);
        assert!(CascadedEhgo::<T, 3>::new(&ok).unwrap().advisories().is_clear());
        // The matched-pole form accepts any sampling period, and says when it is finite differencing.
        let mut p = ok; p.epsilon = [1e-6; 3];
        assert!(CascadedEhgo::<T, 3>::new(&p).unwrap().advisories().finite_differencing);
        // Input gains.
        assert_eq!(build(ok.with_input_gain(InputGain::NominalMass([2.7, 0.0, 2.7]))), Err(Error::NonPositive("m0")));
        assert_eq!(build(ok.with_input_gain(InputGain::PerChannel([1.0, 0.0, 1.0]))), Err(Error::Zero("b0")));
        assert_eq!(build(ok.with_input_gain(InputGain::PerChannel([-0.37, 1.0, 1.0]))), Ok(()));
        let singular = [[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(build(ok.with_input_gain(InputGain::InverseOf(singular))), Err(Error::Singular("M0")));
        assert_eq!(build(ok.with_input_gain(InputGain::Matrix([[f64::NAN; 3]; 3]))), Err(Error::NonFinite("input_gain")));
        // The sampled loop tolerates m0/m < 2/β2 only.
        let beta2 = Discretization::MatchedPole.beta(1e-3 * 1.0 / 0.02);
        assert_eq!(build(ok.with_max_gain_ratio(1.9 / beta2)), Ok(()));
        assert_eq!(build(ok.with_max_gain_ratio(2.0 / beta2)), Err(Error::GainRatioTooLarge { channel: 0, product: 2.0 / beta2 * beta2 }));
        assert_eq!(build(ok.with_max_gain_ratio(0.0)), Err(Error::NonPositive("max_gain_ratio")));
    }

    /// Coefficients valid in f64 but not representable in the observer's scalar are refused
    /// with the parameter's name (f32 cannot hold 1/1e-40, and 1e-50 is zero in f32).
    #[test]
    fn coefficients_are_checked_in_the_observer_scalar() {
        let ok = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
        let tiny_mass = CascadedEhgo::<T, 1>::new(&ok.with_input_gain(InputGain::NominalMass([1e-40])));
        let tiny_gain = CascadedEhgo::<T, 1>::new(&ok.with_input_gain(InputGain::PerChannel([1e-50])));
        if T::UNIT > 1e-10 {
            assert_eq!(tiny_mass.unwrap_err(), Error::NonFinite("m0"));
            assert_eq!(tiny_gain.unwrap_err(), Error::Zero("b0"));
        } else {
            assert!(tiny_mass.is_ok() && tiny_gain.is_ok());
        }
        // A numerically singular M0 is refused in every scalar.
        let nearly = [[1.0, 1.0, 0.0], [1.0, 1.0 + 1e-14, 0.0], [0.0, 0.0, 1.0]];
        let p3 = CascadedEhgoParams::<3>::uniform(4.0, 1.0, 0.02, 1e-3).with_input_gain(InputGain::InverseOf(nearly));
        assert_eq!(CascadedEhgo::<T, 3>::new(&p3).unwrap_err(), Error::Singular("M0"));
    }

    /// The public stage API is checked too: a NaN never enters a stage through a reset.
    #[test]
    fn stage_resets_refuse_non_finite_values() {
        let stage = HighGainStage::<T, 2>::new([1.0; 2], [0.02; 2], 1e-3, Discretization::MatchedPole).unwrap();
        let mut chain = Cascade::new(stage, stage);
        let before = chain;
        let nan = Vector2::new(to::<T>(f64::NAN), to(0.0));
        let zero = Vector2::<T>::zeros();
        assert_eq!(chain.reset_at_rest(&nan), Err(Error::NonFiniteMeasurement));
        assert_eq!(chain.reset_to(&zero, &(nan, zero)), Err(Error::NonFiniteInput));
        assert_eq!(chain.reset_to(&nan, &(zero, zero)), Err(Error::NonFiniteMeasurement));
        assert_eq!(chain, before);
        assert_eq!(chain.observe(&nan), Err(Error::NonFiniteMeasurement));
        assert_eq!(chain, before);
        let huge = Vector2::new(to::<T>(1e30), to(0.0));
        assert!(chain.reset_to(&zero, &(huge, huge)).is_ok() || chain == before);
        assert!(chain.is_finite());
    }

    /// The attitude loop's input: ν = M0⁻¹u across channels, computed once from M0.
    #[test]
    fn inertia_input_gain_is_the_inverse_matrix() {
        let inertia = [[0.0125, 0.001, 0.0], [0.001, 0.0155, 0.0], [0.0, 0.0, 0.021]];
        let p = CascadedEhgoParams::<3>::uniform(4.0, 1.0, 0.02, 1e-3).with_input_gain(InputGain::InverseOf(inertia));
        let obs = CascadedEhgo::<T, 3>::new(&p).unwrap();
        let u = Vector3::new(to::<T>(0.1), to(-0.2), to(0.05));
        let nu = obs.known_acceleration_for(&u);
        let m = nalgebra::Matrix3::new(0.0125, 0.001, 0.0, 0.001, 0.0155, 0.0, 0.0, 0.0, 0.021);
        let back = m * Vector3::new(Into::<f64>::into(nu[0]), Into::<f64>::into(nu[1]), Into::<f64>::into(nu[2]));
        for (b, want) in back.iter().zip([0.1, -0.2, 0.05]) {
            assert!((b - want).abs() < 1e-5, "{b} vs {want}");
        }
    }

    /// Gravity as a known acceleration: a hovering vehicle (thrust = m0·g) gives x̂3 = 0
    /// from the first sample, instead of peaking toward −g.
    #[test]
    fn known_acceleration_removes_the_gravity_transient() {
        let (m0, g, h) = (2.7, 9.81, 1e-3);
        let p = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, h).with_input_gain(InputGain::NominalMass([m0]));
        let mut obs = CascadedEhgo::<T, 1>::new(&p).unwrap();
        obs.set_known_acceleration(&Vector1::new(to::<T>(-g))).unwrap();
        assert_eq!(obs.set_known_acceleration(&Vector1::new(to::<T>(f64::NAN))), Err(Error::NonFiniteInput));
        obs.reset_at_rest(&Vector1::new(to::<T>(1.0))).unwrap();
        for _ in 0..500 {
            let est = obs.observe(&Vector1::new(to::<T>(1.0))).unwrap();
            assert!(Into::<f64>::into(est.disturbance[0]).abs() < 1e-3);
            obs.propagate(&Vector1::new(to::<T>(m0 * g))).unwrap();
        }
    }
}
