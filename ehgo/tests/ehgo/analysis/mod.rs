//! `ehgo::analysis` against brute-force simulation of the real observers (impulse and step
//! responses, long white-noise runs, ramps), against the closed forms of `observer-math`
//! §5–§6, and against the continuous-time formulas as `h/ε → 0`.

#![allow(clippy::needless_range_loop)]

use crate::common;

use common::*;
use ehgo::analysis::{ChannelModel, Noise, Quantity, TransferFunction, optimal_epsilon};
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, ChannelObserver, Discretization, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, LowPowerEhgo, LowPowerEhgoParams, StandardEhgo, StandardEhgoParams,
};
use nalgebra::Vector1;
use proptest::prelude::*;

// The noise runs draw from the seeded generator (`SplitMix64::normal`, Box–Muller), so that
// they are reproducible.
use test_support::SplitMix64;

mod epsilon_and_bandwidth;
mod precision;
mod ramps_limits_and_refusals;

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
    O: ChannelObserver<T, 1>,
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
            let y = ExactPlant::measurements_from_rest(h, vec![1.0; n]);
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
        // (Solved on the state space: to rounding; the polynomials would be 1e-9 off.)
        assert!((e2 - c.c2()).abs() < 1e-12 * c.c2(), "{e2} vs {}", c.c2());
        assert!(
            (e3 - (c.c3x() + c.c2())).abs() < 1e-12 * e3,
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
