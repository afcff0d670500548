//! Noise (§5.3), stability for every sampling period (§4.2), garbage samples, and the
//! call-order semantics of a real loop.

#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use crate::common;

use common::*;
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, Discretization, Error, Estimate, Observer, StandardEhgo,
    StandardEhgoParams,
};
use nalgebra::{Vector1, Vector3};
use proptest::prelude::*;

/// Feeds `y` and `nu` to a 1-channel cascaded EHGO at rest on `y[0]`; returns (x̂2, x̂3).
fn respond<T: Scalar>(params: &CascadedEhgoParams<1>, y: &[f64], nu: &[f64]) -> Vec<(f64, f64)> {
    let mut observer = CascadedEhgo::<T, 1>::new(params).unwrap();
    observer
        .reset_at_rest(&Vector1::new(to::<T>(y[0])))
        .unwrap();
    y.iter()
        .zip(nu)
        .map(|(&y, &nu)| {
            let est = observer.observe(&Vector1::new(to::<T>(y))).unwrap();
            observer.propagate(&Vector1::new(to::<T>(nu))).unwrap();
            (
                Into::<f64>::into(est.rate[0]),
                Into::<f64>::into(est.disturbance[0]),
            )
        })
        .collect()
}

/// A deterministic stream of numbers in [−1, 1].
fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

test_support::for_f32_f64! {
    proptest! {
        #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

        /// §5.3.1: with and without bounded noise |n| ≤ N the estimates differ by at most
        /// (2β1/h)·N (x̂2) and 4β1β2/h²·N (x̂3) at every sample.
        #[test]
        fn noise_moves_the_estimates_by_at_most_the_stated_gains(
            eps in 0.005f64..0.08, l1 in 0.5f64..4.0, l2 in 0.5f64..4.0, seed in any::<u64>(),
            noise in 1e-4f64..1e-2, x3 in piecewise(2.0),
        ) {
            let h = 1e-3;
            let steps = 800;
            let params = {
                let mut p = CascadedEhgoParams::<1>::uniform(l1, l2, eps, h);
                p.l1 = [l1]; p.l2 = [l2];
                p
            };
            let x3 = x3.sample(steps);
            let mut plant = ExactPlant { x1: 0.5, x2: 0.2 };
            let clean: Vec<f64> = x3.iter().map(|&a| { let y = plant.x1; plant.step(a, h); y }).collect();
            let mut next = lcg(seed);
            let noisy: Vec<f64> = clean.iter().map(|y| y + noise * next()).collect();
            let zero = vec![0.0; steps];
            let a = respond::<T>(&params, &clean, &zero);
            let b = respond::<T>(&params, &noisy, &zero);
            let c = Constants::new(h, l1, l2, eps, Discretization::MatchedPole);
            let max_y = clean.iter().map(|y| y.abs()).fold(1.0, f64::max);
            // The two runs start at rest on different y[0]: that offset is noise too.
            for k in 0..steps {
                let tol2 = tolerance::<T>(c.g2() * noise, max_y, c.g2(), 0.0, 0.0) * 2.0;
                let tol3 = tolerance::<T>(c.g3() * noise, max_y, c.g3(), 0.0, 0.0) * 2.0;
                prop_assert!((a[k].0 - b[k].0).abs() <= c.g2() * noise + tol2, "x̂2 moved {} > {}", (a[k].0 - b[k].0).abs(), c.g2() * noise);
                prop_assert!((a[k].1 - b[k].1).abs() <= c.g3() * noise + tol3, "x̂3 moved {} > {}", (a[k].1 - b[k].1).abs(), c.g3() * noise);
            }
        }

        /// §4.2: the matched-pole form is stable for any h/ε from 1e-4 to 1e3. Bounded inputs
        /// give estimates within the exact peak-to-peak gains at every sample.
        #[test]
        fn matched_pole_is_stable_for_every_sampling_period(
            log_ratio in -4.0f64..3.0, l1 in 0.5f64..4.0, seed in any::<u64>(), amplitude in 0.1f64..5.0,
        ) {
            let h = 1e-3;
            let eps = h * l1 / 10f64.powf(log_ratio);
            let mut params = CascadedEhgoParams::<1>::uniform(l1, 1.0, eps, h);
            params.l1 = [l1];
            let c = Constants::new(h, l1, 1.0, eps, Discretization::MatchedPole);
            let mut next = lcg(seed);
            let y: Vec<f64> = (0..500).map(|_| amplitude * next()).collect();
            let nu: Vec<f64> = (0..500).map(|_| amplitude * next()).collect();
            let out = respond::<T>(&params, &y, &nu);
            let swing = 2.0 * amplitude;
            for (k, (x2, x3)) in out.iter().enumerate() {
                let b2 = c.g2() * swing;
                let b3 = c.g3() * swing + amplitude;
                prop_assert!(x2.abs() <= b2 * (1.0 + 1e-4) + 1e-9, "k {}: |x̂2| {} > {}", k, x2, b2);
                prop_assert!(x3.abs() <= b3 * (1.0 + 1e-4) + 1e-9, "k {}: |x̂3| {} > {}", k, x3, b3);
            }
        }

        /// §4.2: the standard EHGO's discrete matched-pole design is stable for any h/ε from
        /// 1e-4 to 1e3: the poles of A_d − LC sit at e^(−h/ε), and bounded inputs give
        /// estimates within the exact finite-horizon peak-to-peak gains at every sample.
        #[test]
        fn standard_matched_pole_is_stable_for_every_sampling_period(
            log_ratio in -4.0f64..3.0, seed in any::<u64>(), amplitude in 0.1f64..5.0,
        ) {
            let h = 1e-3;
            let eps = h / 10f64.powf(log_ratio);
            let l = ehgo::discrete_gains([3.0, 3.0, 1.0], eps, h, Discretization::MatchedPole).unwrap();
            let m = nalgebra::Matrix3::new(1.0 - l[0], h, h * h / 2.0, -l[1], 1.0, h, -l[2], 0.0, 1.0);
            let rho = (-h / eps).exp();
            // A triple pole: its computed copies scatter by ~(ulp·‖M‖)^(1/3) around ρ.
            let scatter = 10.0 * (1e-16 * m.abs().row_sum().max()).cbrt() + 1e-6;
            for z in m.complex_eigenvalues().iter() {
                let modulus = (z.re * z.re + z.im * z.im).sqrt();
                prop_assert!(modulus < 1.0, "pole {} outside the unit circle", z);
                prop_assert!((modulus - rho).abs() <= scatter, "pole {} vs e^(-h/eps) = {}", modulus, rho);
            }
            // Finite-horizon gains from the deviation of y and from ν to (x̂2, x̂3).
            let steps = 400;
            let mut from_y = Vector3::new(l[0], l[1], l[2]);
            let mut from_nu = Vector3::new(h * h / 2.0, h, 0.0);
            let mut gains = Vec::with_capacity(steps);
            let (mut gy, mut gn) = ([0.0f64; 3], [0.0f64; 3]);
            for _ in 0..steps {
                gains.push((gy, gn));
                for i in 0..3 { gy[i] += from_y[i].abs(); gn[i] += from_nu[i].abs(); }
                from_y = m * from_y;
                from_nu = m * from_nu;
            }
            let mut observer = StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(eps, h)).unwrap();
            let mut next = lcg(seed);
            let y0 = amplitude * next();
            observer.reset_at_rest(&Vector1::new(to::<T>(y0))).unwrap();
            for (k, (gy, gn)) in gains.iter().enumerate() {
                let y = amplitude * next();
                let nu = amplitude * next();
                let est = observer.observe(&Vector1::new(to::<T>(y))).unwrap();
                let swing = 2.0 * amplitude;
                for (i, value) in [(1, est.rate[0]), (2, est.disturbance[0])] {
                    let bound = gy[i] * swing + gn[i] * amplitude;
                    let got = Into::<f64>::into(value).abs();
                    prop_assert!(got <= bound * (1.0 + 1e-6) + 64.0 * T::UNIT * (1.0 + bound), "k {}: |x̂{}| {} > {}", k, i + 1, got, bound);
                }
                observer.propagate(&Vector1::new(to::<T>(nu))).unwrap();
            }
        }

        /// Garbage: NaN, ±∞ and 1e30 at random places of long random sequences, into both
        /// observers, as measurements and as inputs. Nothing panics, the state stays finite,
        /// and after the garbage stops the estimates converge to those of an observer that
        /// never saw it.
        #[test]
        fn garbage_never_enters_the_state_and_estimates_recover(
            seed in any::<u64>(), garbage_rate in 0.01f64..0.3,
        ) {
            let h = 1e-3;
            let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e30, -1e30];
            let mut next = lcg(seed);
            let mut cascaded = CascadedEhgo::<T, 3>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.01, h)).unwrap();
            let mut standard = StandardEhgo::<T, 3>::new(&StandardEhgoParams::binomial(0.01, h)).unwrap();
            // Twins that see the same sequence without the garbage.
            let (mut cascaded_clean, mut standard_clean) = (cascaded, standard);
            let mut plant = [ExactPlant { x1: 0.1, x2: 0.0 }; 3];
            let signal = |k: usize| 0.5 * (k as f64 * h * 3.0).sin();
            for k in 0..3000 {
                let mut y: [f64; 3] = core::array::from_fn(|i| plant[i].x1);
                let mut u: [f64; 3] = core::array::from_fn(|i| signal(k + i));
                let y_clean = Vector3::new(to::<T>(y[0]), to::<T>(y[1]), to::<T>(y[2]));
                let u_clean = Vector3::new(to::<T>(u[0]), to::<T>(u[1]), to::<T>(u[2]));
                cascaded_clean.observe(&y_clean).unwrap();
                cascaded_clean.propagate(&u_clean).unwrap();
                standard_clean.observe(&y_clean).unwrap();
                standard_clean.propagate(&u_clean).unwrap();
                if k < 1500 {
                    for i in 0..3 {
                        if (next() + 1.0) / 2.0 < garbage_rate { y[i] = bad[((next() + 1.0) * 2.5) as usize % bad.len()]; }
                        if (next() + 1.0) / 2.0 < garbage_rate { u[i] = bad[((next() + 1.0) * 2.5) as usize % bad.len()]; }
                    }
                }
                let y_t = Vector3::new(to::<T>(y[0]), to::<T>(y[1]), to::<T>(y[2]));
                let u_t = Vector3::new(to::<T>(u[0]), to::<T>(u[1]), to::<T>(u[2]));
                let _ = cascaded.observe(&y_t);
                let _ = cascaded.propagate(&u_t);
                let _ = standard.observe(&y_t);
                let _ = standard.propagate(&u_t);
                prop_assert!(cascaded.is_finite() && standard.is_finite(), "state went non-finite at k {}", k);
                for i in 0..3 { plant[i].step(signal(k + i), h); }
            }
            // The estimates of the twins that never saw the garbage (1.5 s = 150 ε after it),
            // which are the true velocity and zero disturbance up to the O(ε) error of a
            // moving plant.
            let pairs = [
                (cascaded.estimate(), cascaded_clean.estimate(), "cascaded"),
                (standard.estimate(), standard_clean.estimate(), "standard"),
            ];
            for (est, clean, name) in pairs {
                for i in 0..3 {
                    let d2 = Into::<f64>::into(est.rate[i] - clean.rate[i]).abs();
                    let d3 = Into::<f64>::into(est.disturbance[i] - clean.disturbance[i]).abs();
                    prop_assert!(d2 <= T::tol(1e-6, 1e-3) && d3 <= T::tol(1e-4, 5e-2), "{} channel {}: twin differences {} {}", name, i, d2, d3);
                    let e2 = (plant[i].x2 - Into::<f64>::into(clean.rate[i])).abs();
                    let e3 = Into::<f64>::into(clean.disturbance[i]).abs();
                    prop_assert!(e2 < 0.05 && e3 < 0.5, "{} channel {}: e2 {} e3 {}", name, i, e2, e3);
                }
            }
        }
    }

    /// The extremes of the scalar (its largest finite values) are refused as overflow or
    /// absorbed; the state stays finite either way.
    #[test]
    fn extreme_finite_values_never_make_the_state_non_finite() {
        let extremes = [T::MAX, -T::MAX, T::MIN_POSITIVE, to(1e30)];
        let mut c = CascadedEhgo::<T, 1>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.001, 1e-3)).unwrap();
        let mut s = StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(0.001, 1e-3)).unwrap();
        for (k, &x) in extremes.iter().cycle().take(64).enumerate() {
            let v = Vector1::new(x);
            let _ = c.observe(&v);
            let _ = s.observe(&v);
            let input = if k % 3 == 0 { v } else { Vector1::new(to::<T>(0.0)) };
            let _ = c.propagate(&input);
            let _ = s.propagate(&input);
            assert!(c.is_finite() && s.is_finite(), "k {k}");
        }
    }

    /// §5.3.2: the sign pattern n_{K−j} = N·sgn(g_j) attains x̂2_K = (β1/h)(2 − q1^K)·N,
    /// i.e. the peak-to-peak gain 2β1/h, to rounding.
    #[test]
    fn the_noise_gain_is_attained() {
        let (h, eps, n) = (1e-3, 0.02, 1e-3);
        let params = CascadedEhgoParams::<1>::uniform(1.0, 1.0, eps, h);
        let c = Constants::new(h, 1.0, 1.0, eps, Discretization::MatchedPole);
        let k = 400;
        let mut y = vec![-n; k + 1];
        y[k] = n;
        y[0] = 0.0; // at rest on zero, then the pattern
        let out = respond::<T>(&params, &y, &vec![0.0; k + 1]);
        let expected = (c.beta1 / h) * (2.0 - c.q1().powi(k as i32 - 1)) * n - (c.beta1 / h) * 0.0;
        let got = out[k].0;
        let tol = if T::UNIT > 1e-10 { 1e-4 } else { 1e-9 };
        assert!((got / expected - 1.0).abs() < tol, "x̂2 = {got}, expected {expected}");
        assert!(got <= c.g2() * n * (1.0 + tol));
    }

    /// §4.4: in f32 at |y| ≈ 100 the residual form keeps the accuracy of the difference form,
    /// far better than the textbook ξ-form (which adds h·x̂2 to a state of size |y|).
    #[test]
    fn large_offsets_keep_their_digits() {
        let (h, eps) = (1e-3, 0.02);
        let params = CascadedEhgoParams::<1>::uniform(1.0, 1.0, eps, h);
        let steps = 3000;
        let y: Vec<f64> = (0..steps).map(|k| 100.0 + 0.5 * (k as f64 * h * 2.0).sin() + 0.2 * k as f64 * h).collect();
        let nu: Vec<f64> = (0..steps).map(|k| (k as f64 * h * 5.0).cos()).collect();
        let reference = respond::<f64>(&params, &y, &nu);
        let ours = respond::<T>(&params, &y, &nu);
        // The ξ-form in the same scalar, for comparison.
        let c = Constants::new(h, 1.0, 1.0, eps, Discretization::MatchedPole);
        let (g1, g2, hh): (T, T, T) = (to(c.beta1 / h), to(c.beta2 / h), to(h));
        let (mut xi1, mut xi2): (T, T) = (to(y[0]), to(0.0));
        let mut xi_form = Vec::new();
        for k in 0..steps {
            let x2 = g1 * (to::<T>(y[k]) - xi1);
            let x3 = g2 * (x2 - xi2);
            xi1 += hh * x2;
            xi2 += hh * (x3 + to::<T>(nu[k]));
            xi_form.push((Into::<f64>::into(x2), Into::<f64>::into(x3)));
        }
        let worst = |v: &[(f64, f64)]| v.iter().zip(&reference).fold((0.0f64, 0.0f64), |m, (a, r)| (m.0.max((a.0 - r.0).abs()), m.1.max((a.1 - r.1).abs())));
        let (ours2, ours3) = worst(&ours);
        let (xi2_err, xi3_err) = worst(&xi_form);
        // §6.6 rounding model with κ = 8 for the difference form.
        let bound2 = 8.0 * T::UNIT * 101.0 * c.g2() + 1e-12;
        let bound3 = 8.0 * T::UNIT * 101.0 * c.g3() + 1e-10;
        assert!(ours2 <= bound2, "x̂2 rounding {ours2} > {bound2}");
        assert!(ours3 <= bound3, "x̂3 rounding {ours3} > {bound3}");
        if T::UNIT > 1e-10 {
            assert!(ours2 * 3.0 < xi2_err, "residual form {ours2} vs ξ-form {xi2_err}");
            assert!(ours3 * 3.0 < xi3_err, "residual form {ours3} vs ξ-form {xi3_err}");
        }
    }

    /// A real loop's irregularities: observing twice replaces the sample; propagating
    /// without observing coasts; failed calls change nothing.
    #[test]
    fn call_order_irregularities_have_defined_meanings() {
        let params = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
        let mut a = CascadedEhgo::<T, 1>::new(&params).unwrap();
        let mut b = a;
        let y = |k: usize| to::<T>(0.01 * k as f64);
        for k in 0..50 {
            // b first sees a wrong measurement of the same instant, then the right one.
            let _ = b.observe(&Vector1::new(y(k) + to::<T>(0.3))).unwrap();
            let ea = a.observe(&Vector1::new(y(k))).unwrap();
            let eb = b.observe(&Vector1::new(y(k))).unwrap();
            // Same value, up to the rounding of one extra addition.
            let close = |p: T, q: T| (Into::<f64>::into(p - q)).abs() <= 1e3 * T::UNIT * (1.0 + Into::<f64>::into(q).abs());
            assert!(close(ea.rate[0], eb.rate[0]) && close(ea.disturbance[0], eb.disturbance[0]), "{ea:?} vs {eb:?}");
            a.propagate(&Vector1::new(to::<T>(0.5))).unwrap();
            b.propagate(&Vector1::new(to::<T>(0.5))).unwrap();
        }
        // A refused sample leaves the state exactly as it was.
        let before = a;
        assert_eq!(a.observe(&Vector1::new(to::<T>(f64::NAN))), Err(Error::NonFiniteMeasurement));
        assert_eq!(a.propagate(&Vector1::new(to::<T>(f64::NAN))), Err(Error::NonFiniteInput));
        assert_eq!(a, before);
        // Coasting over a missed sample then observing matches the ξ-form's meaning:
        // rates held, ξ integrated.
        let held = a.estimate();
        a.propagate(&Vector1::new(to::<T>(0.5))).unwrap();
        assert_eq!(a.estimate(), held);
        assert!(a.observe(&Vector1::new(y(51))).is_ok());
    }

    /// reset_to gives back exactly the requested estimate at the next observation.
    #[test]
    fn reset_to_returns_the_given_estimate() {
        let mut c = CascadedEhgo::<T, 3>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3)).unwrap();
        let mut s = StandardEhgo::<T, 3>::new(&StandardEhgoParams::binomial(0.02, 1e-3)).unwrap();
        let y = Vector3::new(to::<T>(1.0), to(-2.0), to(0.5));
        let est = Estimate { rate: Vector3::new(to::<T>(0.5), to(-0.25), to(2.0)), disturbance: Vector3::new(to::<T>(-9.75), to(1.5), to(0.125)) };
        c.reset_to(&y, &est).unwrap();
        s.reset_to(&y, &est).unwrap();
        let back_c = c.observe(&y).unwrap();
        let back_s = s.observe(&y).unwrap();
        for i in 0..3 {
            let tol = 64.0 * T::UNIT;
            assert!((Into::<f64>::into(back_c.rate[i] - est.rate[i])).abs() <= tol * 10.0);
            assert!((Into::<f64>::into(back_c.disturbance[i] - est.disturbance[i])).abs() <= tol * 1e3);
            assert_eq!(back_s, est);
        }
        assert_eq!(c.reset_to(&Vector3::new(to::<T>(f64::NAN), to(0.0), to(0.0)), &est), Err(Error::NonFiniteMeasurement));
    }
}
