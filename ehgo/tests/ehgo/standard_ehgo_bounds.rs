//! The standard EHGO (P8 of `observer-math` §6.2) and its discrete design.

#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use crate::common;

use common::*;
use ehgo::{
    Discretization, Error, Estimate, InputGain, Observer, StandardEhgo, StandardEhgoParams,
    discrete_gains,
};
use nalgebra::{Matrix3, Vector1, Vector3};
use proptest::prelude::*;

/// `Σ_k |((A_d − LC)^k e3)_i|` for i = 2, 3: the exact peak-to-peak gains from `Δx3` to the
/// velocity and disturbance errors.
fn error_gains(l: [f64; 3], h: f64) -> (f64, f64) {
    impulse_sums(l, h, Vector3::new(0.0, 0.0, 1.0))
}

/// `Σ_k |((A_d − LC)^k v)_i|` for i = 2, 3.
fn impulse_sums(l: [f64; 3], h: f64, start: Vector3<f64>) -> (f64, f64) {
    let m = Matrix3::new(1.0 - l[0], h, h * h / 2.0, -l[1], 1.0, h, -l[2], 0.0, 1.0);
    common::last_two_impulse_sums(&m, start, 200_000, 1e-16)
}

/// Errors per sample, and the largest |y| the observer saw.
fn run<T: Scalar>(eps: f64, h: f64, x3: &[f64], nu: &[f64]) -> (Vec<(f64, f64)>, f64) {
    let params = StandardEhgoParams::<1>::binomial(eps, h);
    let mut observer = StandardEhgo::<T, 1>::new(&params).unwrap();
    let plant = ExactPlant { x1: 0.3, x2: 0.0 };
    // Zero initial error: x̂ = (y, 0, x3(0)).
    observer
        .reset_to(
            &Vector1::new(to::<T>(plant.x1)),
            &Estimate {
                rate: Vector1::new(to::<T>(0.0)),
                disturbance: Vector1::new(to::<T>(x3[0])),
            },
        )
        .unwrap();
    errors_on_the_exact_plant(&mut observer, plant, h, x3, nu)
}

#[test]
fn binomial_matched_poles_match_the_closed_form() {
    for &x in &[1e-4, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 10.0, 100.0, 1000.0] {
        let h = 1e-3;
        let eps = h / x;
        let l = discrete_gains([3.0, 3.0, 1.0], eps, h, Discretization::MatchedPole).unwrap();
        let rho = (-x).exp();
        let one_minus = -(-x).exp_m1();
        let closed = [
            3.0 * one_minus,
            one_minus * one_minus * (5.0 + rho) / (2.0 * h),
            one_minus.powi(3) / (h * h),
        ];
        for i in 0..3 {
            assert!(
                (l[i] / closed[i] - 1.0).abs() < 1e-9,
                "h/eps {x}: L{} = {} vs {}",
                i + 1,
                l[i],
                closed[i]
            );
        }
    }
}

#[test]
fn general_alpha_places_the_poles_at_the_matched_points() {
    // (s+1)(s+2)(s+3) = s³ + 6s² + 11s + 6: discrete poles e^{-x}, e^{-2x}, e^{-3x}.
    let (h, eps) = (1e-3, 0.01);
    let x = h / eps;
    let l = discrete_gains([6.0, 11.0, 6.0], eps, h, Discretization::MatchedPole).unwrap();
    let m = Matrix3::new(1.0 - l[0], h, h * h / 2.0, -l[1], 1.0, h, -l[2], 0.0, 1.0);
    let mut poles: Vec<f64> = m.complex_eigenvalues().iter().map(|z| z.re).collect();
    poles.sort_by(f64::total_cmp);
    let mut expected = vec![(-x).exp(), (-2.0 * x).exp(), (-3.0 * x).exp()];
    expected.sort_by(f64::total_cmp);
    for (p, e) in poles.iter().zip(&expected) {
        assert!((p - e).abs() < 1e-7, "pole {p} vs {e}");
    }
}

#[test]
fn invalid_designs_are_refused_with_the_parameter_named() {
    let h = 1e-3;
    assert_eq!(
        discrete_gains([3.0, 3.0, 10.0], 0.01, h, Discretization::MatchedPole),
        Err(Error::NotHurwitz("alpha"))
    );
    assert_eq!(
        discrete_gains([-3.0, 3.0, 1.0], 0.01, h, Discretization::MatchedPole),
        Err(Error::NotHurwitz("alpha"))
    );
    assert_eq!(
        discrete_gains([3.0, 3.0, 1.0], 0.0, h, Discretization::MatchedPole),
        Err(Error::NonPositive("epsilon"))
    );
    assert_eq!(
        discrete_gains([3.0, 3.0, 1.0], 0.01, f64::NAN, Discretization::MatchedPole),
        Err(Error::NonFinite("sample_period"))
    );
    assert_eq!(
        discrete_gains(
            [3.0, f64::INFINITY, 1.0],
            0.01,
            h,
            Discretization::MatchedPole
        ),
        Err(Error::NonFinite("alpha"))
    );
    // Forward Euler of (s+1)³ is stable iff h/ε < 2.
    assert!(discrete_gains([3.0, 3.0, 1.0], h / 1.9, h, Discretization::ForwardEuler).is_ok());
    assert_eq!(
        discrete_gains([3.0, 3.0, 1.0], h / 2.1, h, Discretization::ForwardEuler),
        Err(Error::UnstableDiscretization("epsilon"))
    );
    // Valid designs outside the continuous-time regime are flagged, not refused.
    let flags = |p: StandardEhgoParams<1>| StandardEhgo::<f64, 1>::new(&p).unwrap().advisories();
    assert!(flags(StandardEhgoParams::binomial(0.01, h)).is_clear());
    let coarse = flags(StandardEhgoParams::binomial(h / 1.5, h));
    assert!(coarse.finite_differencing && !coarse.oscillatory);
    let ringing = flags(
        StandardEhgoParams::binomial(h / 1.5, h).with_discretization(Discretization::ForwardEuler),
    );
    assert!(ringing.finite_differencing && ringing.oscillatory);
    let params =
        StandardEhgoParams::<1>::binomial(0.01, h).with_input_gain(InputGain::PerChannel([0.0]));
    assert_eq!(
        StandardEhgo::<f64, 1>::new(&params).unwrap_err(),
        Error::Zero("b0")
    );
}

test_support::for_f32_f64! {
    proptest! {
        #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

        /// P8: from zero initial error, |e2| ≤ G2·h·D3 and |e3| ≤ G3·h·D3 at every sample,
        /// and the error does not depend on the known input at all.
        #[test]
        fn error_is_bounded_by_the_disturbance_rate_and_blind_to_the_input(
            eps in 0.005f64..0.05, h in prop::sample::select(vec![1e-3, 4e-3]),
            x3 in piecewise(3.0), nu in piecewise(3.0),
        ) {
            let steps = (1.0 / h) as usize;
            let x3 = x3.sample(steps);
            let nu = nu.sample(steps);
            let (without_input, max_y0) = run::<T>(eps, h, &x3, &vec![0.0; steps]);
            let (with_input, max_y1) = run::<T>(eps, h, &x3, &nu);
            let max_y = max_y0.max(max_y1);
            let l = discrete_gains([3.0, 3.0, 1.0], eps, h, Discretization::MatchedPole).unwrap();
            let (g2, g3) = error_gains(l, h);
            let d3 = x3.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max) / h;
            // The input must cancel exactly; what remains is rounding of the input itself
            // (ulp(ν)·h per sample) and of the estimates.
            let max_e = with_input.iter().chain(&without_input).map(|e| e.0.abs().max(e.1.abs())).fold(0.0, f64::max);
            let max_nu = nu.iter().map(|v| v.abs()).fold(0.0, f64::max);
            // Rounding of y (and of the states formed from it) is measurement noise of size
            // ulp(|y|) through the y → x̂ gains.
            // (max|y| measured from the run, each estimate with its own gain: §6.6).
            let (gy2, gy3) = impulse_sums(l, h, Vector3::new(l[0], l[1], l[2]));
            let rounding = 64.0 * T::UNIT;
            let scale2 = rounding * (max_y * gy2 + max_e + max_nu);
            let scale3 = rounding * (max_y * gy3 + max_e + max_nu);
            for k in 0..steps {
                let (e2, e3) = with_input[k];
                prop_assert!(e2.abs() <= g2 * h * d3 * (1.0 + T::RELATIVE) + scale2, "k {}: |e2| {} > {}", k, e2.abs(), g2 * h * d3);
                prop_assert!(e3.abs() <= g3 * h * d3 * (1.0 + T::RELATIVE) + scale3, "k {}: |e3| {} > {}", k, e3.abs(), g3 * h * d3);
                let (f2, f3) = without_input[k];
                prop_assert!((e2 - f2).abs() <= scale2 && (e3 - f3).abs() <= scale3,
                    "k {}: the input changed the error by {} / {}", k, (e2 - f2).abs(), (e3 - f3).abs());
            }
        }
    }

    /// The discrete error gains at h/ε = 0.1 (pinned), and their approach to the continuous
    /// constants 3ε², 3ε as h/ε → 0 (`observer-math` §6.2 P8).
    #[test]
    fn error_gains_approach_the_continuous_ones() {
        let (h, eps) = (1e-3, 0.01);
        let l = discrete_gains([3.0, 3.0, 1.0], eps, h, Discretization::MatchedPole).unwrap();
        let (g2, g3) = error_gains(l, h);
        assert!((g2 * h / 3.158e-4 - 1.0).abs() < 2e-3, "G2·h = {}", g2 * h);
        assert!((g3 * h / 3.10e-2 - 1.0).abs() < 2e-3, "G3·h = {}", g3 * h);
        // The relative gaps to 3ε² and 3ε shrink with h (first order: tenfold per decade).
        let mut last = (f64::INFINITY, f64::INFINITY);
        for h in [1e-3, 1e-4, 1e-5] {
            let l = discrete_gains([3.0, 3.0, 1.0], eps, h, Discretization::MatchedPole).unwrap();
            let (g2, g3) = error_gains(l, h);
            let gaps = ((g2 * h / (3.0 * eps * eps) - 1.0).abs(), (g3 * h / (3.0 * eps) - 1.0).abs());
            assert!(gaps.0 < last.0 / 5.0 && gaps.1 < last.1 / 5.0, "h = {h}: gaps {gaps:?} after {last:?}");
            last = gaps;
        }
        assert!(last.0 < 1e-2 && last.1 < 1e-2, "{last:?}");
        // And the observer itself is built from them.
        let obs = StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(eps, h)).unwrap();
        let g = obs.gains();
        assert!((Into::<f64>::into(g[0][0]) / l[0] - 1.0).abs() < 1e-6);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// The filtered estimate is the predictor's own correction: x̂_k+1|k = A_d x̂_k|k + B_d ν_k,
    /// row by row (x̂2' = x̂2 + h(x̂3 + ν), x̂3' = x̂3), at every sample; and it is blind to the
    /// known input like the prediction.
    #[test]
    fn filtered_estimate_is_consistent_with_the_prediction(
        eps in 0.005f64..0.05, x3 in piecewise(3.0), nu in piecewise(3.0),
    ) {
        let h = 1e-3;
        let steps = 600;
        let x3 = x3.sample(steps);
        let nu = nu.sample(steps);
        let params = StandardEhgoParams::<1>::binomial(eps, h);
        let mut filtered = StandardEhgo::<f64, 1>::new(&params.with_filtered_estimate()).unwrap();
        let mut predicted = StandardEhgo::<f64, 1>::new(&params).unwrap();
        let mut plant = ExactPlant { x1: 0.3, x2: 0.0 };
        for o in [&mut filtered, &mut predicted] {
            o.reset_at_rest(&Vector1::new(plant.x1)).unwrap();
        }
        let mut previous: Option<(Estimate<f64, 1>, f64)> = None;
        for k in 0..steps {
            let y = Vector1::new(plant.x1);
            let f = filtered.observe(&y).unwrap();
            let p = predicted.observe(&y).unwrap();
            if let Some((f_prev, nu_prev)) = previous {
                let scale = 1e-12 * (1.0 + f_prev.rate[0].abs() + f_prev.disturbance[0].abs() / eps);
                prop_assert!((p.rate[0] - (f_prev.rate[0] + h * (f_prev.disturbance[0] + nu_prev))).abs() <= scale * 10.0);
                prop_assert!((p.disturbance[0] - f_prev.disturbance[0]).abs() <= scale * 1e3);
            }
            filtered.propagate(&Vector1::new(nu[k])).unwrap();
            predicted.propagate(&Vector1::new(nu[k])).unwrap();
            previous = Some((f, nu[k]));
            plant.step(x3[k] + nu[k], h);
        }
    }
}
