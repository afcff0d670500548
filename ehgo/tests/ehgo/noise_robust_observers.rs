//! The noise-robust observers: the low-pass-filtered cascaded EHGO and the Astolfi–Marconi
//! limited-gain-power EHGO. Exact error bounds at every sample, their tightness, the
//! matched-pole design, stability for every `h/ε`, and garbage handling, in `f32` and `f64`.

#![allow(clippy::needless_range_loop)]

use crate::common;

use common::*;
use ehgo::analysis::{ChannelModel, Quantity};
use ehgo::{
    CascadedEhgoParams, ChannelObserver, Discretization, Error, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, LowPassStage, LowPowerEhgo, LowPowerEhgoParams, Stage,
    low_power_gains,
};
use nalgebra::{Matrix4, Vector1, Vector4};
use proptest::prelude::*;

/// Errors `(x2 − x̂2, x3 − x̂3)` per sample of an observer on the exact plant from rest
/// (`x2 = 0`, `x3_0 = 0`, `ν_0 = 0`), and the largest |y| seen.
fn errors<T: Scalar, O>(mut observer: O, h: f64, x3: &[f64], nu: &[f64]) -> (Vec<(f64, f64)>, f64)
where
    O: ChannelObserver<T, 1>,
{
    let plant = ExactPlant { x1: 0.4, x2: 0.0 };
    observer
        .reset_at_rest(&Vector1::new(to::<T>(plant.x1)))
        .unwrap();
    errors_on_the_exact_plant(&mut observer, plant, h, x3, nu)
}

/// Zero the first sample of a piecewise signal (the zero-initial-condition corollary).
fn from_rest(mut v: Vec<f64>) -> Vec<f64> {
    if let Some(first) = v.first_mut() {
        *first = 0.0;
    }
    v
}

fn max_rate(v: &[f64], h: f64) -> f64 {
    v.windows(2)
        .map(|w| (w[1] - w[0]).abs() / h)
        .fold(0.0, f64::max)
}

/// The error matrix `F` of the low-power observer in `(ε11, ε12, ε21, ε22)`.
fn low_power_error_matrix(l: [f64; 4], h: f64) -> Matrix4<f64> {
    #[rustfmt::skip]
    let m = Matrix4::new(
        1.0 - l[0], h, 0.0, 0.5 * h * h,
        -l[1], 1.0, 0.0, h,
        0.0, l[2], 1.0 - l[2], h,
        0.0, l[3], -l[3], 1.0,
    );
    m
}

/// `Σ_k |(F^k e4)_i|` for the velocity (ε21) and disturbance (ε22) errors: the exact
/// peak-to-peak gains from `Δx3`.
fn low_power_error_gains(l: [f64; 4], h: f64) -> (f64, f64) {
    let start = Vector4::new(0.0, 0.0, 0.0, 1.0);
    common::last_two_impulse_sums(&low_power_error_matrix(l, h), start, 2_000_000, 1e-18)
}

test_support::for_f32_f64! {
    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Filtered cascade, zero initial error: `|e2| ≤ (C2 + h(1/γ − 1))·max|a|` and
        /// `|e3| ≤ (C3x + h(1/γ − 1))·max|Δx3|/h + C2·max|Δa|/h` at every sample (the filter
        /// commutes with the cascade and has a non-negative kernel of unit sum).
        #[test]
        fn filtered_cascade_error_bounds(
            eps in 0.01f64..0.2, l1 in 0.5f64..4.0, l2 in 0.5f64..4.0, tau_ratio in 0.05f64..2.0,
            x3 in piecewise(3.0), nu in piecewise(3.0),
        ) {
            let h = 2e-3;
            let tau = tau_ratio * eps;
            let mut cascaded = CascadedEhgoParams::<1>::uniform(l1, l2, eps, h);
            cascaded.l1 = [l1];
            let params = FilteredCascadedEhgoParams::new(cascaded, tau);
            let steps = 1500;
            let (x3, nu) = (from_rest(x3.sample(steps)), from_rest(nu.sample(steps)));
            let a: Vec<f64> = x3.iter().zip(&nu).map(|(x, n)| x + n).collect();
            let (errs, max_y) = errors::<T, _>(FilteredCascadedEhgo::<T, 1>::new(&params).unwrap(), h, &x3, &nu);
            let c = Constants::new(h, l1, l2, eps, Discretization::MatchedPole);
            let gamma = Discretization::MatchedPole.beta(h / tau);
            let lag = h * (1.0 / gamma - 1.0);
            let max_a = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let bound2 = (c.c2() + lag) * max_a;
            let bound3 = (c.c3x() + lag) * max_rate(&x3, h) + c.c2() * max_rate(&a, h);
            let max_nu = nu.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, &(e2, e3)) in errs.iter().enumerate() {
                let tol2 = tolerance::<T>(bound2, max_y, c.g2(), bound2, max_nu * h * c.g2());
                let tol3 = tolerance::<T>(bound3, max_y, c.g3(), bound3, max_nu * c.g2());
                prop_assert!(e2.abs() <= bound2 + tol2, "k={} |e2| = {} > {}", k, e2.abs(), bound2);
                prop_assert!(e3.abs() <= bound3 + tol3, "k={} |e3| = {} > {}", k, e3.abs(), bound3);
            }
        }

        /// Low-power EHGO, zero initial error: the error does not depend on the known input,
        /// and `|e_i| ≤ G_i·h·max|Δx3|/h` with `G_i` the exact impulse-response sums.
        #[test]
        fn low_power_error_bounds_and_input_blindness(
            eps in 0.01f64..0.2, x3 in piecewise(3.0), nu in piecewise(3.0), attitude in any::<bool>(),
        ) {
            let h = if attitude { 2e-3 } else { 1e-2 };
            let params = LowPowerEhgoParams::<1>::binomial(eps, h);
            let steps = 1500;
            let (x3, nu) = (from_rest(x3.sample(steps)), nu.sample(steps));
            let zero = vec![0.0; steps];
            let (with_input, max_y) = errors::<T, _>(LowPowerEhgo::<T, 1>::new(&params).unwrap(), h, &x3, &nu);
            let (without, _) = errors::<T, _>(LowPowerEhgo::<T, 1>::new(&params).unwrap(), h, &x3, &zero);
            let l = low_power_gains(params.gains, eps, h).unwrap();
            let (g2, g3) = low_power_error_gains(l, h);
            let d3 = max_rate(&x3, h);
            let (b2, b3) = (g2 * h * d3, g3 * h * d3);
            // ν moves the plant, so y grows: rounding scales with the largest |y|.
            let gain = l[1] + l[3] * h;
            for k in 0..steps {
                let tol2 = tolerance::<T>(b2, max_y, gain * 4.0 / h, b2, 0.0) + 1e-12;
                let tol3 = tolerance::<T>(b3, max_y, gain * 4.0 / (h * h) * h, b3, 0.0) + 1e-12;
                prop_assert!(with_input[k].0.abs() <= b2 + tol2, "k={} |e2| {} > {}", k, with_input[k].0.abs(), b2);
                prop_assert!(with_input[k].1.abs() <= b3 + tol3, "k={} |e3| {} > {}", k, with_input[k].1.abs(), b3);
                prop_assert!((with_input[k].0 - without[k].0).abs() <= 2.0 * tol2, "k={} the known input leaked into e2", k);
                prop_assert!((with_input[k].1 - without[k].1).abs() <= 2.0 * tol3, "k={} the known input leaked into e3", k);
            }
        }
    }

    /// Refused garbage leaves both observers exactly as they were, and absurd finite values
    /// never give a non-finite Ok estimate.
    #[test]
    fn garbage_is_refused_and_changes_nothing() {
        let big: f64 = if core::mem::size_of::<T>() == 4 { f32::MAX as f64 } else { 1e300 };
        let filtered = FilteredCascadedEhgo::<T, 1>::new(&FilteredCascadedEhgoParams::new(
            CascadedEhgoParams::<1>::uniform(2.0, 1.0, 0.05, 1e-3), 0.01)).unwrap();
        let low_power = LowPowerEhgo::<T, 1>::new(&LowPowerEhgoParams::<1>::binomial(0.05, 1e-3)).unwrap();
        fn exercise<T: Scalar, O>(mut o: O, big: f64)
        where O: ChannelObserver<T, 1> + Copy + PartialEq + core::fmt::Debug {
            o.observe(&Vector1::new(to::<T>(0.1))).unwrap();
            o.propagate(&Vector1::new(to::<T>(0.5))).unwrap();
            let before = o;
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert_eq!(o.observe(&Vector1::new(to::<T>(bad))), Err(Error::NonFiniteMeasurement));
                assert_eq!(o.propagate(&Vector1::new(to::<T>(bad))), Err(Error::NonFiniteInput));
                assert_eq!(o.set_known_acceleration(&Vector1::new(to::<T>(bad))), Err(Error::NonFiniteInput));
                assert_eq!(o.reset_at_rest(&Vector1::new(to::<T>(bad))), Err(Error::NonFiniteMeasurement));
                assert_eq!(o, before);
            }
            for absurd in [big, -big] {
                let mut trial = o;
                for _ in 0..4 {
                    if let Ok(e) = trial.observe(&Vector1::new(to::<T>(absurd))) {
                        assert!(e.rate[0].is_finite() && e.disturbance[0].is_finite());
                    }
                    let _ = trial.propagate(&Vector1::new(to::<T>(absurd)));
                    let e = trial.estimate();
                    assert!(e.rate[0].is_finite() && e.disturbance[0].is_finite(), "{trial:?}");
                }
            }
        }
        exercise::<T, _>(filtered, big);
        exercise::<T, _>(low_power, big);
    }
}

/// Constructors refuse invalid parameters with a typed error naming them.
#[test]
fn invalid_parameters_are_refused() {
    let base = CascadedEhgoParams::<1>::uniform(2.0, 1.0, 0.05, 1e-3);
    for tau in [0.0, -1.0] {
        assert_eq!(
            FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(base, tau)).err(),
            Some(Error::NonPositive("filter_time_constant"))
        );
    }
    assert_eq!(
        FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(base, f64::NAN)).err(),
        Some(Error::NonFinite("filter_time_constant"))
    );
    let euler = base.with_discretization(Discretization::ForwardEuler);
    assert_eq!(
        FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(euler, 4e-4)).err(),
        Some(Error::UnstableStage {
            gain: "filter_time_constant",
            channel: 0,
            step: 1e-3 * 1.0 / 4e-4,
        })
    );
    assert_eq!(
        FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(
            CascadedEhgoParams::<1>::uniform(-2.0, 1.0, 0.05, 1e-3),
            0.01
        ))
        .err(),
        Some(Error::NonPositive("l1"))
    );
    assert!(
        LowPassStage::<f32, 2>::new([0.01, f64::INFINITY], 1e-3, Discretization::MatchedPole)
            .is_err()
    );

    let mut p = LowPowerEhgoParams::<1>::binomial(0.05, 1e-3);
    assert!(LowPowerEhgo::<f64, 1>::new(&p).is_ok());
    p.gains = [2.0, 2.0, 2.0, 50.0]; // s⁴ + 4s³ + 6s² + 4s + 100: not Hurwitz
    assert_eq!(
        LowPowerEhgo::<f64, 1>::new(&p).err(),
        Some(Error::NotHurwitz("gains"))
    );
    p.gains = [2.0, -2.0, 2.0, 0.5];
    assert_eq!(
        LowPowerEhgo::<f64, 1>::new(&p).err(),
        Some(Error::NotHurwitz("gains"))
    );
    p.gains = [2.0, f64::NAN, 2.0, 0.5];
    assert_eq!(
        LowPowerEhgo::<f64, 1>::new(&p).err(),
        Some(Error::NonFinite("gains"))
    );
    for eps in [0.0, -0.1] {
        assert_eq!(
            LowPowerEhgo::<f64, 1>::new(&LowPowerEhgoParams::binomial(eps, 1e-3)).err(),
            Some(Error::NonPositive("epsilon"))
        );
    }
    assert_eq!(
        LowPowerEhgo::<f64, 1>::new(&LowPowerEhgoParams::binomial(0.05, f64::NAN)).err(),
        Some(Error::NonFinite("sample_period"))
    );
    assert_eq!(
        LowPowerEhgo::<f64, 1>::new(
            &LowPowerEhgoParams::binomial(0.05, 1e-3)
                .with_input_gain(ehgo::InputGain::PerChannel([0.0]))
        )
        .err(),
        Some(Error::Zero("b0"))
    );
}

/// The matched-pole design: the sampled error matrix has the quadruple pole `e^(−h/ε)` for
/// every `h/ε` from 1e-4 to 1e3, and its gains tend to the Euler gains
/// `h·[k11/ε, k12/ε², k21/ε, k22/ε²]` as `h/ε → 0`.
#[test]
fn low_power_poles_are_matched_for_every_sampling_period() {
    let eps = 0.05;
    for exp in -4..=3 {
        let x = 10f64.powi(exp);
        let h = x * eps;
        let l = low_power_gains([2.0, 2.0, 2.0, 0.5], eps, h).unwrap();
        let f = low_power_error_matrix(l, h);
        let rho = (-x).exp();
        // Characteristic polynomial of F in w = z − 1 must be (w + (1 − ρ))⁴.
        let r = -(-x).exp_m1();
        let expect = [4.0 * r, 6.0 * r * r, 4.0 * r.powi(3), r.powi(4)];
        let g = f - Matrix4::identity();
        let mut m = Matrix4::identity();
        for k in 0..4 {
            let gm = g * m;
            let ck = -gm.trace() / (k + 1) as f64;
            assert!(
                (ck - expect[k]).abs() <= 1e-8 * expect[k].max(1e-300) + 1e-13,
                "x={x} coefficient {k}: {ck} vs {}",
                expect[k]
            );
            m = gm + Matrix4::identity() * ck;
        }
        let model = ChannelModel::low_power(&LowPowerEhgoParams::<1>::binomial(eps, h), 0).unwrap();
        assert!(
            model.noise_gain(Quantity::Disturbance).unwrap().is_finite(),
            "x={x} (rho {rho})"
        );
        if x <= 1e-3 {
            let euler = [2.0 * x, 2.0 * x * x / h, 2.0 * x, 0.5 * x * x / h];
            for i in 0..4 {
                assert!(
                    (l[i] / euler[i] - 1.0).abs() < 5.0 * x,
                    "x={x} gain {i}: {} vs {}",
                    l[i],
                    euler[i]
                );
            }
        }
    }
}

/// Tightness: on a disturbance ramp the filtered cascade's `e3` settles at exactly
/// `c·(C3x + C2 + h(1/γ − 1))`, and the low-power EHGO's at `c·h·Σ_k (F^k e4)_4`.
#[test]
fn ramp_errors_are_the_stated_constants() {
    let (h, eps, tau, l1, l2) = (2e-3, 1.0 / 36.0, 0.01, 2.0, 1.0);
    let params =
        FilteredCascadedEhgoParams::new(CascadedEhgoParams::<1>::uniform(l1, l2, eps, h), tau);
    let model = ChannelModel::filtered_cascaded(&params, 0).unwrap();
    let c = Constants::new(h, l1, l2, eps, Discretization::MatchedPole);
    let gamma = Discretization::MatchedPole.beta(h / tau);
    let expect = c.c3x() + c.c2() + h * (1.0 / gamma - 1.0);
    let got = model.ramp_error(Quantity::Disturbance).unwrap();
    assert!((got / expect - 1.0).abs() < 1e-9, "{got} vs {expect}");

    let l = low_power_gains([2.0, 2.0, 2.0, 0.5], eps, h).unwrap();
    let f = low_power_error_matrix(l, h);
    let mut v = Vector4::<f64>::new(0.0, 0.0, 0.0, 1.0);
    let mut dc = 0.0;
    for _ in 0..1_000_000 {
        dc += v[3];
        v = f * v;
    }
    let model = ChannelModel::low_power(&LowPowerEhgoParams::<1>::binomial(eps, h), 0).unwrap();
    let got = model.ramp_error(Quantity::Disturbance).unwrap();
    assert!((got / (h * dc) - 1.0).abs() < 1e-8, "{got} vs {}", h * dc);
    // The continuous limit of the binomial design: e3 → (c1/c0)·ε·c = 4ε·c.
    // (Measured: relative excess 1.4e-2, 4.1e-3, 1.4e-3, 3.9e-4 at h = 1e-3, 3e-4, 1e-4, 3e-5,
    // i.e. first order in h/ε.)
    for h in [1e-3, 1e-4, 3e-5] {
        let fine = ChannelModel::low_power(&LowPowerEhgoParams::<1>::binomial(eps, h), 0).unwrap();
        let got = fine.ramp_error(Quantity::Disturbance).unwrap();
        let x = h / eps;
        assert!(
            got > 4.0 * eps && got / (4.0 * eps) - 1.0 < x,
            "h {h}: {got} vs {}",
            4.0 * eps
        );
    }
}

/// A lone low-pass stage steps once per instant: a second observation replaces the first,
/// and each propagation closes the instant, so the output is the first-order recursion of
/// the last observation of each instant.
#[test]
fn a_lone_low_pass_steps_once_per_instant() {
    let h = 1e-3;
    let d = Discretization::MatchedPole;
    let mut filter = LowPassStage::<f64, 1>::new([0.005], h, d).unwrap();
    filter.reset_at_rest(&Vector1::new(0.0)).unwrap();
    let gamma = d.beta(h / 0.005);
    let mut expected = 0.0;
    for k in 0..50 {
        let y = if k % 2 == 0 { 1.0 } else { -0.5 };
        filter.observe(&Vector1::new(7.0 * y)).unwrap();
        let filtered = filter.observe(&Vector1::new(y)).unwrap();
        expected += gamma * (y - expected);
        assert!(
            (filtered[0] - expected).abs() < 1e-12,
            "k {k}: {} against {expected}",
            filtered[0]
        );
        filter.propagate(&()).unwrap();
    }
}

/// The filter composes with any cascade: a low-pass in front of a depth-3 cascade on a
/// triple integrator still returns every rate, and the filter's estimate is `y` filtered.
#[test]
fn low_pass_composes_with_cascade() {
    use ehgo::{Cascade, HighGainStage};
    let h = 1e-3;
    let d = Discretization::MatchedPole;
    let filter = LowPassStage::<f64, 1>::new([0.005], h, d).unwrap();
    let s1 = HighGainStage::<f64, 1>::new([3.0], [0.05], h, d).unwrap();
    let s2 = HighGainStage::<f64, 1>::new([2.0], [0.05], h, d).unwrap();
    let s3 = HighGainStage::<f64, 1>::new([1.0], [0.05], h, d).unwrap();
    let mut chain = Cascade::new(filter, Cascade::new(s1, Cascade::new(s2, s3)));
    chain.reset_at_rest(&Vector1::new(0.0)).unwrap();
    let gamma = d.beta(h / 0.005);
    let mut expected_filtered = 0.0;
    let mut last = (
        Vector1::new(0.0),
        (Vector1::new(0.0), (Vector1::new(0.0), Vector1::new(0.0))),
    );
    for k in 0..20_000 {
        let t = k as f64 * h;
        let y = 0.5 * t * t; // unit acceleration: rates t, 1, 0
        expected_filtered += gamma * (y - expected_filtered);
        last = chain.observe(&Vector1::new(y)).unwrap();
        chain.propagate(&Vector1::new(0.0)).unwrap();
        assert!((last.0[0] - expected_filtered).abs() < 1e-9 * (1.0 + y));
    }
    let (_, (v, (a, j))) = last;
    let t = 19_999.0 * h;
    assert!((v[0] - t).abs() < 0.1, "velocity {}", v[0]);
    assert!((a[0] - 1.0).abs() < 1e-6, "acceleration {}", a[0]);
    assert!(j[0].abs() < 1e-6, "jerk {}", j[0]);
}
