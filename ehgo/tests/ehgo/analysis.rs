//! `ehgo::analysis` against brute-force simulation of the real observers (impulse and step
//! responses, long white-noise runs, ramps), against the closed forms of `observer-math`
//! §5–§6, and against the continuous-time formulas as `h/ε → 0`.

#![allow(clippy::needless_range_loop)]

use crate::common;

use common::*;
use ehgo::analysis::{ChannelModel, Noise, Quantity, TransferFunction, optimal_epsilon};
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, Discretization, Estimate, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, LowPowerEhgo, LowPowerEhgoParams, Observer, StandardEhgo,
    StandardEhgoParams,
};
use nalgebra::Vector1;
use proptest::prelude::*;

// The noise runs draw from the seeded generator (`SplitMix64::normal`, Box–Muller), so that
// they are reproducible.
use test_support::SplitMix64;

/// The observers under test, as one kind of value.
#[derive(Debug, Clone, Copy)]
enum Design {
    Cascaded {
        l1: f64,
        l2: f64,
        eps: f64,
        h: f64,
        d: Discretization,
    },
    Standard {
        eps: f64,
        h: f64,
        filtered: bool,
        d: Discretization,
    },
    Filtered {
        l1: f64,
        l2: f64,
        eps: f64,
        h: f64,
        tau: f64,
        d: Discretization,
    },
    LowPower {
        eps: f64,
        h: f64,
    },
}

impl Design {
    fn cascaded_params(
        l1: f64,
        l2: f64,
        eps: f64,
        h: f64,
        d: Discretization,
    ) -> CascadedEhgoParams<1> {
        CascadedEhgoParams::<1>::uniform(l1, l2, eps, h).with_discretization(d)
    }
    fn standard_params(
        eps: f64,
        h: f64,
        filtered: bool,
        d: Discretization,
    ) -> StandardEhgoParams<1> {
        let mut p = StandardEhgoParams::<1>::binomial(eps, h).with_discretization(d);
        p.filtered = filtered;
        p
    }
    fn model(self) -> ChannelModel {
        match self {
            Design::Cascaded { l1, l2, eps, h, d } => {
                ChannelModel::cascaded(&Self::cascaded_params(l1, l2, eps, h, d), 0).unwrap()
            }
            Design::Standard {
                eps,
                h,
                filtered,
                d,
            } => ChannelModel::standard(&Self::standard_params(eps, h, filtered, d), 0).unwrap(),
            Design::Filtered {
                l1,
                l2,
                eps,
                h,
                tau,
                d,
            } => ChannelModel::filtered_cascaded(
                &FilteredCascadedEhgoParams::new(Self::cascaded_params(l1, l2, eps, h, d), tau),
                0,
            )
            .unwrap(),
            Design::LowPower { eps, h } => {
                ChannelModel::low_power(&LowPowerEhgoParams::<1>::binomial(eps, h), 0).unwrap()
            }
        }
    }
    fn h(self) -> f64 {
        match self {
            Design::Cascaded { h, .. }
            | Design::Standard { h, .. }
            | Design::Filtered { h, .. }
            | Design::LowPower { h, .. } => h,
        }
    }
    /// Runs the real observer in `T` on `y` and `ν` (observe y_k, propagate ν_k), from rest
    /// on `y = 0`; returns `(x̂2_k, x̂3_k)`.
    fn simulate<T: Scalar>(self, y: &[f64], nu: &[f64]) -> Vec<(f64, f64)> {
        match self {
            Design::Cascaded { l1, l2, eps, h, d } => run_observer(
                CascadedEhgo::<T, 1>::new(&Self::cascaded_params(l1, l2, eps, h, d)).unwrap(),
                y,
                nu,
            ),
            Design::Standard {
                eps,
                h,
                filtered,
                d,
            } => run_observer(
                StandardEhgo::<T, 1>::new(&Self::standard_params(eps, h, filtered, d)).unwrap(),
                y,
                nu,
            ),
            Design::Filtered {
                l1,
                l2,
                eps,
                h,
                tau,
                d,
            } => run_observer(
                FilteredCascadedEhgo::<T, 1>::new(&FilteredCascadedEhgoParams::new(
                    Self::cascaded_params(l1, l2, eps, h, d),
                    tau,
                ))
                .unwrap(),
                y,
                nu,
            ),
            Design::LowPower { eps, h } => run_observer(
                LowPowerEhgo::<T, 1>::new(&LowPowerEhgoParams::binomial(eps, h)).unwrap(),
                y,
                nu,
            ),
        }
    }
}

fn run_observer<T: Scalar, O>(mut observer: O, y: &[f64], nu: &[f64]) -> Vec<(f64, f64)>
where
    O: Observer<
            Measurement = Vector1<T>,
            Input = Vector1<T>,
            Estimate = Estimate<T, 1>,
            Error = ehgo::Error,
        >,
{
    observer.reset_at_rest(&Vector1::new(to::<T>(0.0))).unwrap();
    let mut out = Vec::with_capacity(y.len());
    for k in 0..y.len() {
        let e = observer.observe(&Vector1::new(to::<T>(y[k]))).unwrap();
        observer.propagate(&Vector1::new(to::<T>(nu[k]))).unwrap();
        out.push((e.rate[0].into(), e.disturbance[0].into()));
    }
    out
}

fn designs() -> Vec<Design> {
    let mut out = Vec::new();
    for &(eps, h) in &[
        (1.0 / 6.0, 1e-2),
        (1.0 / 36.0, 2e-3),
        (0.01, 4e-3),
        (0.02, 1e-3),
    ] {
        for d in [Discretization::MatchedPole, Discretization::ForwardEuler] {
            if d == Discretization::ForwardEuler && h * 4.0 / eps >= 1.0 {
                continue;
            }
            out.push(Design::Cascaded {
                l1: 2.0,
                l2: 1.0,
                eps,
                h,
                d,
            });
            out.push(Design::Cascaded {
                l1: 4.0,
                l2: 1.0,
                eps,
                h,
                d,
            });
            out.push(Design::Cascaded {
                l1: 1.0,
                l2: 1.0,
                eps,
                h,
                d,
            });
            out.push(Design::Standard {
                eps,
                h,
                filtered: false,
                d,
            });
            out.push(Design::Standard {
                eps,
                h,
                filtered: true,
                d,
            });
            out.push(Design::Filtered {
                l1: 2.0,
                l2: 1.0,
                eps,
                h,
                tau: eps / 2.0,
                d,
            });
            out.push(Design::Filtered {
                l1: 4.0,
                l2: 1.0,
                eps,
                h,
                tau: eps / 8.0,
                d,
            });
        }
        out.push(Design::LowPower { eps, h });
    }
    out
}

fn impulse(tf: &TransferFunction, n: usize) -> Vec<f64> {
    let mut g = vec![0.0; n];
    tf.impulse_response(&mut g);
    g
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

test_support::for_f32_f64! {
    /// Impulse responses from y and from ν of the real observer equal the analysis's.
    #[test]
    fn impulse_responses_match_the_real_observers() {
        let n = 400;
        for design in designs() {
            let model = design.model();
            let mut delta = vec![0.0; n];
            delta[0] = 1.0;
            let zero = vec![0.0; n];
            for (input_is_y, sim) in [
                (true, design.simulate::<T>(&delta, &zero)),
                (false, design.simulate::<T>(&zero, &delta)),
            ] {
                for q in [Quantity::Rate, Quantity::Disturbance] {
                    let tf = if input_is_y {
                        model.from_measurement(q)
                    } else {
                        model.from_known_input(q)
                    };
                    let g = impulse(&tf, n);
                    let s: Vec<f64> = sim
                        .iter()
                        .map(|&(r, d)| if q == Quantity::Rate { r } else { d })
                        .collect();
                    let scale = max_abs(&g).max(1e-300);
                    let tol = scale * (1e3 * T::UNIT.max(1e-12));
                    for k in 0..n {
                        assert!(
                            (g[k] - s[k]).abs() <= tol,
                            "{design:?} {q:?} from {}: k={k} analysis {} sim {}",
                            if input_is_y { "y" } else { "nu" },
                            g[k],
                            s[k]
                        );
                    }
                }
            }
        }
    }

    /// The response of the real observer to a disturbance step on the exact sampled plant
    /// equals the analysis's tracking transfer function's step response.
    #[test]
    fn disturbance_step_matches_the_real_observers() {
        for design in designs() {
            let model = design.model();
            let h = design.h();
            let n = 3000;
            let mut plant = ExactPlant { x1: 0.0, x2: 0.0 };
            let mut y = Vec::with_capacity(n);
            for _ in 0..n {
                y.push(plant.x1);
                plant.step(1.0, h);
            }
            let sim = design.simulate::<T>(&y, &vec![0.0; n]);
            let step = vec![1.0; n];
            let mut predicted = [vec![0.0; n], vec![0.0; n]];
            model.tracking(Quantity::Disturbance).unwrap().filter(&step, &mut predicted[1]);
            // x2_k = k h for a unit acceleration.
            let x2: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
            model.tracking(Quantity::Rate).unwrap().filter(&x2, &mut predicted[0]);
            let max_y = max_abs(&y);
            for k in 0..n {
                let tol3 = 1e-9 + 64.0 * T::UNIT * (1.0 + max_y / (h * h));
                let tol2 = 1e-9 + 64.0 * T::UNIT * (x2[k] + max_y / h);
                assert!((predicted[1][k] - sim[k].1).abs() <= tol3, "{design:?} x3 k={k}: {} vs {}", predicted[1][k], sim[k].1);
                assert!((predicted[0][k] - sim[k].0).abs() <= tol2, "{design:?} x2 k={k}: {} vs {}", predicted[0][k], sim[k].0);
            }
            // The summary agrees with the sequence.
            let summary = model.disturbance_step().unwrap();
            let rise = predicted[1].iter().position(|&v| v >= 1.0 - (-1.0f64).exp()).unwrap();
            assert!((summary.rise_time - rise as f64 * h).abs() < 1e-12, "{design:?}");
            assert!((summary.final_value - 1.0).abs() < 1e-9, "{design:?}: {summary:?}");
            // The peak is that of the sequence (which has settled by n; the two filter forms
            // differ by rounding), and so is its time where there is an overshoot to find.
            let (peak_k, peak) = predicted[1]
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |(bk, b), (k, &v)| if v > b { (k, v) } else { (bk, b) });
            assert!((summary.peak - peak).abs() < 1e-9, "{design:?}: {summary:?} against {peak}");
            if peak > 1.0 + 1e-6 {
                assert!((summary.peak_time - peak_k as f64 * h).abs() < 1e-12, "{design:?}: {summary:?} against k = {peak_k}");
            }
        }
    }
}

/// The cascade's closed forms: `x̂2 = (β1/h)(1−z⁻¹)/(1−q1z⁻¹)·y`,
/// `x̂3 = (β1β2/h²)(1−z⁻¹)²/((1−q1z⁻¹)(1−q2z⁻¹))·y − β2 z⁻¹/(1 − q2 z⁻¹)·ν`.
#[test]
fn cascade_transfer_functions_have_the_closed_form() {
    for &(l1, l2, eps, h) in &[
        (2.0, 1.0, 1.0 / 36.0, 2e-3),
        (4.0, 1.0, 0.05, 1e-3),
        (1.0, 1.0, 0.01, 4e-3),
    ] {
        let c = Constants::new(h, l1, l2, eps, Discretization::MatchedPole);
        let (b1, b2, q1, q2) = (c.beta1, c.beta2, c.q1(), c.q2());
        let model =
            ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(l1, l2, eps, h), 0).unwrap();
        let x3 = model.from_measurement(Quantity::Disturbance);
        let g = b1 * b2 / (h * h);
        let expect_num = [g, -2.0 * g, g];
        let expect_den = [1.0, -(q1 + q2), q1 * q2];
        for k in 0..3 {
            assert!(
                (x3.numerator()[k] - expect_num[k]).abs() <= 1e-10 * g,
                "num {k}"
            );
            assert!(
                (x3.denominator()[k] - expect_den[k]).abs() <= 1e-12,
                "den {k}"
            );
        }
        assert!(x3.numerator()[3..].iter().all(|v| v.abs() < 1e-9 * g));
        // Magnitude at a few frequencies, against the product of the two first-order factors.
        for &omega in &[0.3, 3.0, 30.0, 300.0, 0.9 * core::f64::consts::PI / h] {
            let th = omega * h;
            let one_minus = |q: f64| ((1.0 - q * th.cos()).powi(2) + (q * th.sin()).powi(2)).sqrt();
            let diff = 2.0 * (th / 2.0).sin(); // |1 − e^{−jθ}|
            let closed = g * diff * diff / (one_minus(q1) * one_minus(q2));
            let m = x3.magnitude(omega);
            // The expanded numerator cancels like (ωh)² at low frequency.
            let tol = 1e-10 + 1e-15 / (th * th);
            assert!(
                (m - closed).abs() <= tol * closed,
                "omega {omega}: {m} vs {closed}"
            );
        }
        let x2 = model.from_measurement(Quantity::Rate);
        // Its impulse response g1·[1, −β1, −β1 q1, −β1 q1², …] (the model is not minimal for
        // x̂2: the second stage's pole cancels).
        let g_y2 = impulse(&x2, 50);
        for k in 0..50 {
            let expect = if k == 0 {
                b1 / h
            } else {
                -b1 / h * b1 * q1.powi(k as i32 - 1)
            };
            assert!(
                (g_y2[k] - expect).abs() < 1e-10 * b1 / h,
                "x2 impulse k={k}"
            );
        }
        let nu3 = model.from_known_input(Quantity::Disturbance);
        let g_nu = impulse(&nu3, 50);
        for k in 0..50 {
            let expect = if k == 0 {
                0.0
            } else {
                -b2 * q2.powi(k as i32 - 1)
            };
            assert!((g_nu[k] - expect).abs() < 1e-12, "nu impulse k={k}");
        }
        // The x̂2 white-noise gain (β1/h)√(2/(2−β1)) of observer-math §5.1.
        let closed = b1 / h * (2.0 / (2.0 - b1)).sqrt();
        let gain = model.noise_gain(Quantity::Rate).unwrap();
        assert!((gain - closed).abs() < 1e-9 * closed, "{gain} vs {closed}");
        // Steady errors: C2 per unit acceleration, C3x + C2 per unit disturbance slope.
        let e2 = model.ramp_error(Quantity::Rate).unwrap();
        let e3 = model.ramp_error(Quantity::Disturbance).unwrap();
        assert!((e2 - c.c2()).abs() < 1e-9 * c.c2(), "{e2} vs {}", c.c2());
        assert!(
            (e3 - (c.c3x() + c.c2())).abs() < 1e-9 * e3,
            "{e3} vs {}",
            c.c3x() + c.c2()
        );
    }
}

/// White-noise RMS gains against 400 000-sample runs of the real observers (f64). The
/// run is ≥ 1000 correlation times long, so the sample standard deviation is within 1 % of
/// the true one at about one standard error; 4 % is a > 4σ bound. Every matched-pole design
/// optimised; every fifth unoptimised (each of the eight kinds but one, over the four
/// sampling periods).
#[test]
fn noise_gains_match_long_noise_runs() {
    let n = 400_000;
    let mut rng = SplitMix64::new(11);
    let noise: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let zero = vec![0.0; n];
    for design in designs()
        .into_iter()
        .filter(|d| {
            !matches!(
                d,
                Design::Cascaded {
                    d: Discretization::ForwardEuler,
                    ..
                } | Design::Standard {
                    d: Discretization::ForwardEuler,
                    ..
                } | Design::Filtered {
                    d: Discretization::ForwardEuler,
                    ..
                }
            )
        })
        .step_by(test_support::by_profile(1, 5))
    {
        let model = design.model();
        let sim = design.simulate::<f64>(&noise, &zero);
        let skip = 5000;
        for q in [Quantity::Rate, Quantity::Disturbance] {
            let values: Vec<f64> = sim[skip..]
                .iter()
                .map(|&(r, d)| if q == Quantity::Rate { r } else { d })
                .collect();
            let rms = (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt();
            let predicted = model.noise_gain(q).unwrap();
            assert!(
                (rms / predicted - 1.0).abs() < 0.04,
                "{design:?} {q:?}: simulated {rms}, predicted {predicted}"
            );
        }
    }
}

/// The exact noise gain equals the impulse response's energy, `√Σ g_k²`, summed until
/// the tail bound is below 1e-14.
#[test]
fn noise_gain_is_the_impulse_energy() {
    for design in designs() {
        let model = design.model();
        for q in [Quantity::Rate, Quantity::Disturbance] {
            let g = impulse(&model.from_measurement(q), 200_000);
            let energy: f64 = g.iter().map(|v| v * v).sum();
            let gain = model.noise_gain(q).unwrap();
            assert!(
                (energy.sqrt() / gain - 1.0).abs() < 1e-7,
                "{design:?} {q:?}: {} vs {gain}",
                energy.sqrt()
            );
        }
    }
}

/// Ramp errors against the simulated observers on the exact plant.
#[test]
fn ramp_errors_match_simulation() {
    for design in designs() {
        let model = design.model();
        let h = design.h();
        let slope = 0.7;
        let n = (40.0 / h) as usize;
        let n = n.min(20_000);
        let mut plant = ExactPlant { x1: 0.0, x2: 0.0 };
        let mut y = Vec::with_capacity(n);
        let mut x3 = Vec::with_capacity(n);
        for k in 0..n {
            y.push(plant.x1);
            let d = slope * k as f64 * h;
            x3.push(d);
            plant.step(d, h);
        }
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
            let (mut lo, mut hi) = (0.0, 20.0 * eps);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if step(mid) < 1.0 - (-1.0f64).exp() {
                    lo = mid
                } else {
                    hi = mid
                }
            }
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
        let (mut lo, mut hi) = (0.0, 20.0 * eps);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if cdf(mid) < 1.0 - (-1.0f64).exp() {
                lo = mid
            } else {
                hi = mid
            }
        }
        let rise = model.disturbance_step().unwrap().rise_time;
        assert!(
            (rise - lo).abs() < 3.0 * h + tol * lo,
            "standard rise {rise} vs {lo}"
        );
    }
}

/// An unstable model is refused, not given a finite noise gain.
#[test]
fn garbage_is_refused() {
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
    assert!(optimal_epsilon(design, Noise::Rms(0.01), 1.0, 1.0, 1e-3).is_err());
    assert!(optimal_epsilon(design, Noise::Rms(0.01), f64::INFINITY, 1e-3, 1.0).is_err());
}

/// The measured x̂3 error (|mean| + standard deviation, after the transient) of the real
/// observer on a disturbance ramp at rate `rate` with white noise `sigma`.
fn simulated_error(design: Design, sigma: f64, rate: f64, seed: u64) -> f64 {
    let h = design.h();
    let n = 60_000;
    let mut rng = SplitMix64::new(seed);
    let mut plant = ExactPlant { x1: 0.0, x2: 0.0 };
    let (mut y, mut x3) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..n {
        y.push(plant.x1 + sigma * rng.normal());
        let d = rate * k as f64 * h;
        x3.push(d);
        plant.step(d, h);
    }
    let sim = design.simulate::<f64>(&y, &vec![0.0; n]);
    let skip = n / 4;
    let errors: Vec<f64> = (skip..n).map(|k| x3[k] - sim[k].1).collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let var = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / errors.len() as f64;
    mean.abs() + var.sqrt()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: test_support::by_profile(16, 2), .. ProptestConfig::default() })]

    /// For every observer family, the ε the analysis picks gives a simulated error within 10 % of the best one a
    /// brute-force search over 25 ε on the simulated observer finds, and its predicted error
    /// is within 10 % of its simulated one. 16 cases optimised, 2 unoptimised (each case runs
    /// 26 simulations of 60 000 samples).
    #[test]
    fn optimal_epsilon_is_near_the_brute_force_optimum(
        log_sigma in -4.0f64..-2.0,
        log_rate in -1.0f64..1.0,
        family in 0usize..4,
        attitude in any::<bool>(),
    ) {
        let (sigma, rate) = (10f64.powf(log_sigma), 10f64.powf(log_rate));
        let h = if attitude { 2e-3 } else { 1e-2 };
        let d = Discretization::MatchedPole;
        let make = |eps: f64| match family {
            0 => Design::Cascaded { l1: 2.0, l2: 1.0, eps, h, d },
            1 => Design::Standard { eps, h, filtered: true, d },
            2 => Design::Filtered { l1: 2.0, l2: 1.0, eps, h, tau: eps / 2.0, d },
            _ => Design::LowPower { eps, h },
        };
        let (lo, hi) = (4.0 * h, 400.0 * h);
        let choice = optimal_epsilon(|eps| Ok(make(eps).model()), Noise::Rms(sigma), rate, lo, hi).unwrap();
        let at_choice = simulated_error(make(choice.epsilon), sigma, rate, 7);
        prop_assert!((choice.predicted_error / at_choice - 1.0).abs() < 0.1,
            "predicted {} simulated {}", choice.predicted_error, at_choice);
        let best = (0..25)
            .map(|i| lo * (hi / lo).powf(i as f64 / 24.0))
            .map(|eps| simulated_error(make(eps), sigma, rate, 7))
            .fold(f64::INFINITY, f64::min);
        prop_assert!(at_choice <= 1.1 * best, "choice {} (eps {}) vs brute force {}", at_choice, choice.epsilon, best);
    }
}

/// `response` and `dc_gain` are the transforms of the impulse response (`Σ g_k e^{−jkωh}` and
/// `Σ g_k`), for every transfer function of every design; the sampling periods are the
/// design's.
#[test]
fn frequency_response_and_dc_gain_transform_the_impulse_response() {
    for design in designs() {
        let model = design.model();
        let h = design.h();
        assert_eq!(model.sample_period(), h);
        let mut tfs = Vec::new();
        for q in [Quantity::Rate, Quantity::Disturbance] {
            tfs.push(model.from_measurement(q));
            tfs.push(model.from_known_input(q));
            tfs.push(model.tracking(q).unwrap());
        }
        for tf in tfs {
            assert_eq!(tf.sample_period(), h);
            let g = impulse(&tf, 40_000);
            let scale = g.iter().map(|v| v.abs()).sum::<f64>().max(1e-300);
            assert!(
                g[g.len() - 1].abs() < 1e-12 * scale,
                "{design:?}: impulse not decayed"
            );
            let dc: f64 = g.iter().sum();
            assert!(
                (tf.dc_gain() - dc).abs() <= 1e-9 * scale,
                "{design:?}: dc {} against {dc}",
                tf.dc_gain()
            );
            for omega_h in [0.05, 0.7, 2.5] {
                let omega = omega_h / h;
                let (mut re, mut im) = (0.0, 0.0);
                for (k, gk) in g.iter().enumerate() {
                    let angle = -(k as f64) * omega_h;
                    re += gk * angle.cos();
                    im += gk * angle.sin();
                }
                let (r, i) = tf.response(omega);
                assert!(
                    (r - re).abs() <= 1e-9 * scale && (i - im).abs() <= 1e-9 * scale,
                    "{design:?} at ωh = {omega_h}: ({r}, {i}) against ({re}, {im})"
                );
                assert!((tf.magnitude(omega) - re.hypot(im)).abs() <= 1e-9 * scale);
            }
        }
    }
}

/// A noise density `n_d` is `σ = n_d·√(1/(2h))` per sample; an RMS is itself.
#[test]
fn noise_density_converts_to_an_rms_per_sample() {
    assert_eq!(Noise::Rms(0.3).rms(1e-3), 0.3);
    let sigma = Noise::Density(0.01).rms(2e-3);
    assert!(
        (sigma - 0.01 * (1.0f64 / 4e-3).sqrt()).abs() < 1e-15,
        "{sigma}"
    );
}

/// The chosen ε is at least as good, on the analysis's own prediction, as the best of a fine
/// scan of the same prediction over the range (the objective is unimodal for these designs),
/// and lies in the range.
#[test]
fn optimal_epsilon_minimises_its_own_prediction() {
    let h = 2e-3;
    let (sigma, rate) = (1e-3, 2.0);
    let predict = |eps: f64| {
        let m =
            ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0).unwrap();
        rate * m.ramp_error(Quantity::Disturbance).unwrap().abs()
            + sigma * m.noise_gain(Quantity::Disturbance).unwrap()
    };
    // The ranges are shifted by quarter grid cells (the scan's 97 points are 4.9 % apart), so
    // that the optimum lies above the best grid point in some and below it in others: the
    // refinement must search both neighbouring cells.
    for shift in [1.0, 1.012, 1.024, 1.036] {
        let (lo, hi) = (4.0 * h * shift, 400.0 * h * shift);
        let choice = optimal_epsilon(
            |eps| ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0),
            Noise::Rms(sigma),
            rate,
            lo,
            hi,
        )
        .unwrap();
        assert!(choice.epsilon >= lo && choice.epsilon <= hi, "{choice:?}");
        assert!(
            (choice.predicted_error - predict(choice.epsilon)).abs()
                < 1e-12 * choice.predicted_error
        );
        assert!((choice.bias + choice.noise - choice.predicted_error).abs() < 1e-15);
        let best = (0..=2000)
            .map(|i| lo * (hi / lo).powf(f64::from(i) / 2000.0))
            .map(predict)
            .fold(f64::INFINITY, f64::min);
        assert!(
            choice.predicted_error <= best * (1.0 + 1e-9),
            "{choice:?} against a scan's {best}"
        );
        // The optimum is inside, not at an end of the range.
        assert!(
            choice.epsilon > lo * 1.01 && choice.epsilon < hi / 1.01,
            "{choice:?}"
        );
    }
}

/// When the best ε lies outside the range, the choice is the nearer end of the range, never a
/// value beyond it: the scan covers exactly `[min, max]`, and the refinement stays inside it.
#[test]
fn optimal_epsilon_stays_in_its_range() {
    let h = 2e-3;
    let design =
        |eps| ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0);
    let (sigma, rate) = (Noise::Rms(1e-3), 2.0);
    let free = optimal_epsilon(design, sigma, rate, 4.0 * h, 400.0 * h).unwrap();
    let best = free.epsilon;
    // The whole range below the optimum: the answer is its top.
    let (lo, hi) = (0.2 * best, 0.5 * best);
    let below = optimal_epsilon(design, sigma, rate, lo, hi).unwrap();
    assert!(
        below.epsilon <= hi && below.epsilon >= hi / 1.001,
        "{below:?} in [{lo}, {hi}]"
    );
    // The whole range above it: the answer is its bottom.
    let (lo, hi) = (2.0 * best, 5.0 * best);
    let above = optimal_epsilon(design, sigma, rate, lo, hi).unwrap();
    assert!(
        above.epsilon >= lo && above.epsilon <= lo * 1.001,
        "{above:?} in [{lo}, {hi}]"
    );
}

/// Each model has the state count of its observer: the cascade's two stages (ξ1, ξ2), the
/// standard EHGO's three error states, the filtered cascade's two more (the low-pass's
/// `w_f,k−1` and `ν_f,k−1`), the low-power EHGO's two blocks of two.
#[test]
fn every_model_counts_its_observers_states() {
    let (eps, h) = (0.05, 0.002);
    let cascaded = ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0);
    assert_eq!(cascaded.unwrap().states(), 2);
    for filtered in [false, true] {
        let params = Design::standard_params(eps, h, filtered, Discretization::MatchedPole);
        assert_eq!(ChannelModel::standard(&params, 0).unwrap().states(), 3);
    }
    let low_pass =
        FilteredCascadedEhgoParams::new(CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0.01);
    assert_eq!(
        ChannelModel::filtered_cascaded(&low_pass, 0)
            .unwrap()
            .states(),
        4
    );
    let low_power = LowPowerEhgoParams::<1>::binomial(eps, h);
    assert_eq!(ChannelModel::low_power(&low_power, 0).unwrap().states(), 4);
}

/// The bandwidth is the first −3 dB crossing of the tracking response: below the Nyquist
/// frequency, where the magnitude is `1/√2` of the DC gain to rounding, and at or above that
/// level at every lower frequency of a fine grid (so a later crossing is not taken). `None`
/// means the level is kept up to Nyquist.
#[test]
fn bandwidth_is_the_first_crossing() {
    for design in designs() {
        let model = design.model();
        let nyquist = core::f64::consts::PI / design.h();
        for quantity in [Quantity::Rate, Quantity::Disturbance] {
            let tf = model.tracking(quantity).unwrap();
            let target = tf.dc_gain().abs() * core::f64::consts::FRAC_1_SQRT_2;
            let below = match model.bandwidth(quantity).unwrap() {
                Some(bw) => {
                    assert!(bw <= nyquist, "{design:?} {quantity:?}: {bw} above Nyquist");
                    let at = tf.magnitude(bw);
                    assert!(
                        (at - target).abs() <= 1e-9 * target,
                        "{design:?} {quantity:?}: |T({bw})| = {at}, want {target}"
                    );
                    bw
                }
                None => nyquist,
            };
            let floor = nyquist * 1e-6;
            for i in 0..4000 {
                let w = floor * (below / floor).powf(f64::from(i) / 4000.0);
                assert!(
                    tf.magnitude(w) >= target * (1.0 - 1e-9),
                    "{design:?} {quantity:?}: |T({w})| below the level before {below}"
                );
            }
        }
    }
}

/// A crossing below the scan's floor (`10⁻⁶` of the Nyquist frequency) is reported as the
/// floor: a very slow observer.
#[test]
fn a_bandwidth_below_the_scan_is_its_floor() {
    let h = 0.002;
    let model =
        ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, 1e4, h), 0).unwrap();
    let floor = core::f64::consts::PI / h * 1e-6;
    assert_eq!(model.bandwidth(Quantity::Disturbance).unwrap(), Some(floor));
}

/// The limited-gain-power observer's discrete gains put its poles at `e^{hλ}` of the
/// continuous error polynomial's roots. With the gains (5, 10, 5, 2.4) that polynomial is
/// `s⁴ + 10s³ + 35s² + 50s + 24 = (s+1)(s+2)(s+3)(s+4)` (in units of 1/ε; `c0 = k12·k22`,
/// `c1 = k12·k21`, `c2 = k11·k21 + k12`, `c3 = k11 + k21`), so the discrete denominator is
/// `∏ (1 − e^{−i·h/ε} z⁻¹)`, i = 1…4.
#[test]
fn low_power_poles_are_the_sampled_continuous_poles() {
    let (eps, h) = (0.05, 0.002);
    let params = LowPowerEhgoParams::<1>::per_channel([5.0, 10.0, 5.0, 2.4], [eps], h);
    let model = ChannelModel::low_power(&params, 0).unwrap();
    let tf = model.from_measurement(Quantity::Rate);
    let den = tf.denominator();
    let mut want = vec![1.0];
    for i in 1..=4 {
        let pole = (-f64::from(i) * h / eps).exp();
        let mut next = vec![0.0; want.len() + 1];
        for (k, &c) in want.iter().enumerate() {
            next[k] += c;
            next[k + 1] -= pole * c;
        }
        want = next;
    }
    for (k, &d) in den.iter().enumerate() {
        let w = want.get(k).copied().unwrap_or(0.0);
        assert!(
            (d / den[0] - w).abs() < 1e-12,
            "z^-{k}: {} against {w}",
            d / den[0]
        );
    }
}

/// An underdamped standard EHGO (error polynomial `s³ + 2s² + 2s + 1.5`, a lightly damped
/// complex pair) overshoots a disturbance step: the summary's peak and its time are those of
/// the step response run through the tracking transfer function.
#[test]
fn an_overshooting_step_reports_its_peak_and_its_time() {
    let (eps, h) = (0.02, 1e-3);
    let params = StandardEhgoParams::<1>::per_channel([2.0, 2.0, 1.5], [eps], h);
    let model = ChannelModel::standard(&params, 0).unwrap();
    let n = 20_000;
    let mut response = vec![0.0; n];
    model
        .tracking(Quantity::Disturbance)
        .unwrap()
        .filter(&vec![1.0; n], &mut response);
    let (peak_k, peak) =
        response
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |(bk, b), (k, &v)| if v > b { (k, v) } else { (bk, b) },
            );
    assert!(peak > 1.05, "the design overshoots: {peak}");
    let summary = model.disturbance_step().unwrap();
    assert!(
        (summary.peak - peak).abs() < 1e-9,
        "{summary:?} against {peak}"
    );
    assert!(
        (summary.peak_time - peak_k as f64 * h).abs() < 1e-12,
        "{summary:?} against k = {peak_k}"
    );
    assert!(summary.peak_time > summary.rise_time);
}
