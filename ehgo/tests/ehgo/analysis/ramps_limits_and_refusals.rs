//! Ramp errors against simulation, the continuous-time limits as `h/ε → 0`, and the refusal of garbage.

use super::*;
use ehgo::Error;

/// Ramp errors against the simulated observers on the exact plant.
#[test]
fn ramp_errors_match_simulation() {
    let slope = 0.7;
    for design in designs() {
        let model = design.model();
        let h = design.h();
        let n = ((40.0 / h) as usize).min(20_000);
        let x3: Vec<f64> = (0..n).map(|k| slope * k as f64 * h).collect();
        let y = ExactPlant::measurements_from_rest(h, x3.iter().copied());
        let sim = design.simulate::<f64>(&y, &vec![0.0; n]);
        let last = n - 1;
        let measured = x3[last] - sim[last].1;
        let predicted = slope * model.ramp_error(Quantity::Disturbance).unwrap();
        assert!(
            (measured - predicted).abs() < 1e-6 * predicted.abs().max(1e-3),
            "{design:?}: {measured} vs {predicted}"
        );
    }
}

/// As `h/ε → 0` the discrete figures tend to the continuous ones: cascaded
/// `T3 = 1/((1+τ1 s)(1+τ2 s))`, ramp error `ε(1/l1 + 1/l2)`; standard (3,3,1)
/// `T3 = 1/(1+εs)³`, ramp error `3ε`.
#[test]
fn continuous_limits() {
    let eps = 0.05;
    for &h in &[1e-4, 2.5e-5] {
        let tol = 40.0 * h / eps; // first order in h/ε
        for &(l1, l2) in &[(2.0, 1.0), (1.0, 1.0), (4.0, 1.0)] {
            let model =
                ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(l1, l2, eps, h), 0)
                    .unwrap();
            let (t1, t2) = (eps / l1, eps / l2);
            // Bandwidth: (1 + ω²τ1²)(1 + ω²τ2²) = 2, solved as a quadratic in ω².
            let (a, b, c) = (t1 * t1 * t2 * t2, t1 * t1 + t2 * t2, -1.0);
            let w = ((-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)).sqrt();
            let bw = model.bandwidth(Quantity::Disturbance).unwrap().unwrap();
            assert!((bw / w - 1.0).abs() < tol, "cascaded bandwidth {bw} vs {w}");
            let ramp = model.ramp_error(Quantity::Disturbance).unwrap();
            let cont = eps * (1.0 / l1 + 1.0 / l2);
            assert!(
                (ramp / cont - 1.0).abs() < tol,
                "cascaded ramp {ramp} vs {cont}"
            );
            // Rise time: the step response 1 − (τ1 e^{−t/τ1} − τ2 e^{−t/τ2})/(τ1 − τ2).
            let step = |t: f64| {
                if (t1 - t2).abs() < 1e-15 {
                    1.0 - (1.0 + t / t1) * (-t / t1).exp()
                } else {
                    1.0 - (t1 * (-t / t1).exp() - t2 * (-t / t2).exp()) / (t1 - t2)
                }
            };
            let lo = rise_time(step, eps);
            let rise = model.disturbance_step().unwrap().rise_time;
            assert!(
                (rise - lo).abs() < 2.0 * h + tol * lo,
                "cascaded rise {rise} vs {lo}"
            );
            assert!(model.disturbance_step().unwrap().peak <= 1.0 + 1e-9);
        }
        let model = ChannelModel::standard(&StandardEhgoParams::<1>::binomial(eps, h), 0).unwrap();
        let w = (2f64.powf(1.0 / 3.0) - 1.0).sqrt() / eps;
        let bw = model.bandwidth(Quantity::Disturbance).unwrap().unwrap();
        assert!((bw / w - 1.0).abs() < tol, "standard bandwidth {bw} vs {w}");
        let ramp = model.ramp_error(Quantity::Disturbance).unwrap();
        assert!(
            (ramp / (3.0 * eps) - 1.0).abs() < tol,
            "standard ramp {ramp}"
        );
        let rate = model.ramp_error(Quantity::Rate).unwrap();
        assert!(
            rate.abs() < 1e-6 * eps,
            "standard: no velocity error at constant acceleration, got {rate}"
        );
        // Gamma(3, ε) CDF reaches 63 % at t ≈ 2.5026 ε... solved numerically.
        let cdf = |t: f64| {
            let x = t / eps;
            1.0 - (-x).exp() * (1.0 + x + x * x / 2.0)
        };
        let lo = rise_time(cdf, eps);
        let rise = model.disturbance_step().unwrap().rise_time;
        assert!(
            (rise - lo).abs() < 3.0 * h + tol * lo,
            "standard rise {rise} vs {lo}"
        );
    }
}

/// Invalid designs and searches are refused: a NaN gain, a channel beyond the model, a
/// negative ε, and `optimal_epsilon` with a NaN noise, an empty range of ε or an infinite
/// disturbance rate.
#[test]
fn invalid_designs_and_searches_are_refused() {
    assert!(
        ChannelModel::cascaded(
            &CascadedEhgoParams::<1>::uniform(f64::NAN, 1.0, 0.02, 1e-3),
            0
        )
        .is_err()
    );
    assert!(
        ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(1.0, 1.0, 0.02, 1e-3), 1).is_err()
    );
    assert!(ChannelModel::standard(&StandardEhgoParams::<1>::binomial(-1.0, 1e-3), 0).is_err());
    let design = |eps: f64| {
        ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, 1e-3), 0)
    };
    assert!(optimal_epsilon(design, Noise::Rms(f64::NAN), 1.0, 1e-3, 1.0).is_err());
    assert!(matches!(
        optimal_epsilon(design, Noise::Rms(0.01), 1.0, 1.0, 1e-3),
        Err(Error::EmptyRange {
            name: "epsilon",
            ..
        })
    ));
    assert!(optimal_epsilon(design, Noise::Rms(0.01), f64::INFINITY, 1e-3, 1.0).is_err());
}

/// When a monotone unit step response `step` first reaches 1 − 1/e (63 %), by bisection over
/// `[0, 20ε]`.
fn rise_time(step: impl Fn(f64) -> f64, eps: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 20.0 * eps);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if step(mid) < 1.0 - (-1.0f64).exp() {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}
