//! The exact sampled error bounds P1–P7 of `observer-math` §6.2 for the cascaded EHGO,
//! asserted at every sample, for f32 and f64.

#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use crate::common;

use common::*;
use ehgo::{CascadedEhgo, CascadedEhgoParams, Discretization, Estimate, Observer};
use proptest::prelude::*;

const N: usize = 3;

/// One random experiment: per-channel gains, a random initial condition and estimate,
/// random piecewise-constant disturbance and known input.
#[derive(Debug, Clone)]
struct Experiment {
    h: f64,
    l1: [f64; N],
    l2: [f64; N],
    eps: [f64; N],
    discretization: Discretization,
    x1_0: [f64; N],
    x2_0: [f64; N],
    estimate_0: Option<([f64; N], [f64; N])>,
    x3: [Piecewise; N],
    nu: [Piecewise; N],
    steps: usize,
}

fn experiment(zero_initial_error: bool) -> impl Strategy<Value = Experiment> {
    let channel = (0.5f64..4.0, 0.5f64..4.0, 0.004f64..0.1);
    (
        prop::sample::select(vec![1e-3, 4e-3]),
        [channel.clone(), channel.clone(), channel],
        prop::bool::ANY,
        [-2.0f64..2.0, -2.0..2.0, -2.0..2.0],
        [-1.0f64..1.0, -1.0..1.0, -1.0..1.0],
        prop::option::of((
            [-3.0f64..3.0, -3.0..3.0, -3.0..3.0],
            [-5.0f64..5.0, -5.0..5.0, -5.0..5.0],
        )),
        [piecewise(3.0), piecewise(3.0), piecewise(3.0)],
        [piecewise(3.0), piecewise(3.0), piecewise(3.0)],
    )
        .prop_map(move |(h, ch, euler, x1_0, x2_0, est, x3, nu)| {
            let l1 = ch.map(|c| c.0);
            let l2 = ch.map(|c| c.1);
            let eps = ch.map(|c| c.2);
            // Forward Euler only where its β ≤ 1 (the bounds' precondition).
            let euler_ok = (0..N).all(|i| h * l1[i].max(l2[i]) / eps[i] <= 1.0);
            let discretization = if euler && euler_ok {
                Discretization::ForwardEuler
            } else {
                Discretization::MatchedPole
            };
            let mut e = Experiment {
                h,
                l1,
                l2,
                eps,
                discretization,
                x1_0,
                x2_0,
                estimate_0: est,
                x3,
                nu,
                steps: (1.2 / h) as usize,
            };
            if zero_initial_error {
                // P3: x2(0) = 0, x3(0) = 0, ν(0) = 0, observer at rest on y(0).
                e.x2_0 = [0.0; N];
                e.estimate_0 = None;
                for i in 0..N {
                    e.x3[i].0.insert(0, (1, 0.0));
                    e.nu[i].0.insert(0, (1, 0.0));
                }
            }
            e
        })
}

/// Per channel and per sample: the true states and the estimate (in f64).
struct Trace {
    x2: Vec<[f64; N]>,
    x3: Vec<[f64; N]>,
    a: Vec<[f64; N]>,
    y: Vec<[f64; N]>,
    nu: Vec<[f64; N]>,
    est: Vec<([f64; N], [f64; N])>,
}

fn run<T: Scalar>(e: &Experiment) -> Trace {
    let mut params =
        CascadedEhgoParams::<N>::uniform(1.0, 1.0, 0.02, e.h).with_discretization(e.discretization);
    params.l1 = e.l1;
    params.l2 = e.l2;
    params.epsilon = e.eps;
    let mut observer = CascadedEhgo::<T, N>::new(&params).unwrap();
    let x3: Vec<Vec<f64>> = e.x3.iter().map(|p| p.sample(e.steps)).collect();
    let nu: Vec<Vec<f64>> = e.nu.iter().map(|p| p.sample(e.steps)).collect();
    let mut plants: Vec<ExactPlant> = (0..N)
        .map(|i| ExactPlant {
            x1: e.x1_0[i],
            x2: e.x2_0[i],
        })
        .collect();
    let y0 = vec_to::<T, N>(&e.x1_0);
    match e.estimate_0 {
        None => observer.reset_at_rest(&y0).unwrap(),
        Some((r, d)) => observer
            .reset_to(
                &y0,
                &Estimate {
                    rate: vec_to(&r),
                    disturbance: vec_to(&d),
                },
            )
            .unwrap(),
    }
    let mut trace = Trace {
        x2: vec![],
        x3: vec![],
        a: vec![],
        y: vec![],
        nu: vec![],
        est: vec![],
    };
    for k in 0..e.steps {
        let y: [f64; N] = core::array::from_fn(|i| plants[i].x1);
        let estimate = observer.observe(&vec_to::<T, N>(&y)).unwrap();
        let nu_k: [f64; N] = core::array::from_fn(|i| nu[i][k]);
        let nu_t = vec_to::<T, N>(&nu_k);
        observer.propagate(&nu_t).unwrap();
        // The plant sees exactly the ν the observer was told about.
        let nu_seen = vec_from(&nu_t);
        let a: [f64; N] = core::array::from_fn(|i| x3[i][k] + nu_seen[i]);
        trace.x2.push(core::array::from_fn(|i| plants[i].x2));
        trace.x3.push(core::array::from_fn(|i| x3[i][k]));
        trace.a.push(a);
        trace.y.push(y);
        trace.nu.push(nu_seen);
        trace
            .est
            .push((vec_from(&estimate.rate), vec_from(&estimate.disturbance)));
        for i in 0..N {
            plants[i].step(a[i], e.h);
        }
    }
    trace
}

/// The largest `|x_k|` of channel `i` over a trace.
fn peak(series: &[[f64; N]], i: usize) -> f64 {
    series.iter().map(|x| x[i].abs()).fold(0.0, f64::max)
}

/// The largest `|x_{k+1} − x_k|/h` of channel `i` over a trace: the bound on its rate that the
/// error bounds take (`D3` for `x3`, `J` for the acceleration).
fn peak_rate(series: &[[f64; N]], i: usize, h: f64) -> f64 {
    series
        .windows(2)
        .map(|w| (w[1][i] - w[0][i]).abs())
        .fold(0.0, f64::max)
        / h
}

fn check_bounds<T: Scalar>(e: &Experiment) -> Result<(), TestCaseError> {
    let t = run::<T>(e);
    for i in 0..N {
        let c = Constants::new(e.h, e.l1[i], e.l2[i], e.eps[i], e.discretization);
        let (max_y, max_nu) = (peak(&t.y, i), peak(&t.nu, i));
        let max_x2 = t.est.iter().map(|s| s.0[i].abs()).fold(0.0, f64::max);
        let max_x3 = t.est.iter().map(|s| s.1[i].abs()).fold(0.0, f64::max);
        let (d3, j) = (peak_rate(&t.x3, i, e.h), peak_rate(&t.a, i, e.h));
        let e2_0 = t.x2[0][i] - t.est[0].0[i];
        let e3_0 = t.x3[0][i] - t.est[0].1[i];
        let delta0 = -c.beta1 * e2_0 + e.h * (1.0 - c.beta1 / 2.0) * t.a[0][i];
        let mut max_a: f64 = 0.0;
        for k in 0..e.steps {
            // P1: |e2_k| ≤ q1^k |e2_0| + C2·max_{j<k}|a_j|
            let e2 = (t.x2[k][i] - t.est[k].0[i]).abs();
            let bound2 = c.q1().powi(k as i32) * e2_0.abs() + c.c2() * max_a;
            let tol2 = tolerance::<T>(bound2, max_y, c.g2(), max_x2, max_nu);
            prop_assert!(
                e2 <= bound2 + tol2,
                "P1 channel {i} k {k}: |e2| = {e2} > {bound2} + {tol2}"
            );
            // P2: |e3_k| ≤ q2^k|e3_0| + (β2/h)|δ0| S_k + C3x·D3 + C2·J
            let e3 = (t.x3[k][i] - t.est[k].1[i]).abs();
            let bound3 = c.q2().powi(k as i32) * e3_0.abs()
                + c.beta2 / e.h * delta0.abs() * c.s(k)
                + c.c3x() * d3
                + c.c2() * j;
            let tol3 = tolerance::<T>(bound3, max_y, c.g3(), max_x3, max_nu);
            prop_assert!(
                e3 <= bound3 + tol3,
                "P2 channel {i} k {k}: |e3| = {e3} > {bound3} + {tol3}"
            );
            max_a = max_a.max(t.a[k][i].abs());
        }
    }
    Ok(())
}

fn check_zero_initial_error<T: Scalar>(e: &Experiment) -> Result<(), TestCaseError> {
    let t = run::<T>(e);
    for i in 0..N {
        let c = Constants::new(e.h, e.l1[i], e.l2[i], e.eps[i], e.discretization);
        let (max_y, max_nu, max_a) = (peak(&t.y, i), peak(&t.nu, i), peak(&t.a, i));
        let (d3, j) = (peak_rate(&t.x3, i, e.h), peak_rate(&t.a, i, e.h));
        // P3: no transient term, so no settling time is needed.
        let bound2 = c.c2() * max_a;
        let bound3 = c.c3x() * d3 + c.c2() * j;
        for k in 0..e.steps {
            let e2 = (t.x2[k][i] - t.est[k].0[i]).abs();
            let e3 = (t.x3[k][i] - t.est[k].1[i]).abs();
            let tol2 = tolerance::<T>(bound2, max_y, c.g2(), max_a, max_nu);
            let tol3 = tolerance::<T>(bound3, max_y, c.g3(), d3 * e.h, max_nu);
            prop_assert!(
                e2 <= bound2 + tol2,
                "P3 e2 channel {i} k {k}: {e2} > {bound2}"
            );
            prop_assert!(
                e3 <= bound3 + tol3,
                "P3 e3 channel {i} k {k}: {e3} > {bound3}"
            );
        }
    }
    Ok(())
}

/// A single-channel run with constant plant signals, returning the final errors.
fn steady_state<T: Scalar>(
    h: f64,
    l1: f64,
    l2: f64,
    eps: f64,
    d: Discretization,
    x3: impl Fn(usize) -> f64,
    nu: impl Fn(usize) -> f64,
    steps: usize,
) -> (f64, f64) {
    let params = CascadedEhgoParams::<1>::uniform(l1, l2, eps, h).with_discretization(d);
    let mut observer = CascadedEhgo::<T, 1>::new(&params).unwrap();
    let mut plant = ExactPlant { x1: 0.0, x2: 0.0 };
    observer
        .reset_at_rest(&nalgebra::Vector1::new(to::<T>(0.0)))
        .unwrap();
    let mut errors = (0.0, 0.0);
    for k in 0..steps {
        let est = observer
            .observe(&nalgebra::Vector1::new(to::<T>(plant.x1)))
            .unwrap();
        observer
            .propagate(&nalgebra::Vector1::new(to::<T>(nu(k))))
            .unwrap();
        errors = (
            plant.x2 - Into::<f64>::into(est.rate[0]),
            x3(k) - Into::<f64>::into(est.disturbance[0]),
        );
        plant.step(x3(k) + nu(k), h);
    }
    errors
}

test_support::for_f32_f64! {
    proptest! {
        #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

        /// P1 and P2 with random initial conditions, estimates, disturbances and inputs.
        #[test]
        fn velocity_and_disturbance_envelopes_hold_at_every_sample(e in experiment(false)) {
            check_bounds::<T>(&e)?;
        }

        /// P3: from zero initial error the forced bounds hold from the first sample on.
        #[test]
        fn zero_initial_error_bounds_hold_at_every_sample(e in experiment(true)) {
            check_zero_initial_error::<T>(&e)?;
        }

        /// P5: a ramp in y gives the exact velocity and no disturbance, for any design.
        #[test]
        fn ramps_give_the_velocity_without_bias(
            v in -3.0f64..3.0, eps in 0.005f64..0.1, l1 in 0.5f64..4.0, l2 in 0.5f64..4.0, euler in prop::bool::ANY,
        ) {
            let h = 1e-3;
            let d = if euler { Discretization::ForwardEuler } else { Discretization::MatchedPole };
            let c = Constants::new(h, l1, l2, eps, d);
            // Long enough for q^k to vanish below f64 rounding.
            let steps = (80.0 / c.beta1.min(c.beta2)) as usize;
            let params = CascadedEhgoParams::<1>::uniform(l1, l2, eps, h).with_discretization(d);
            // A clean ramp from rest, long enough to settle.
            let mut observer = CascadedEhgo::<T, 1>::new(&params).unwrap();
            let mut est = observer.estimate();
            for k in 0..steps.max(20) {
                let y = v * k as f64 * h * 0.25;
                est = observer.observe(&nalgebra::Vector1::new(to::<T>(y))).unwrap();
                observer.propagate(&nalgebra::Vector1::new(to::<T>(0.0))).unwrap();
            }
            let y_max = (v * steps as f64 * h * 0.25).abs();
            // Rounding acts as measurement noise of size ulp(y_max) through the noise gains
            // (§6.6); nothing else may remain.
            let slack2 = 64.0 * T::UNIT * (1.0 + y_max * c.g2());
            let slack3 = 64.0 * T::UNIT * (1.0 + y_max * c.g3());
            prop_assert!((Into::<f64>::into(est.rate[0]) - 0.25 * v).abs() <= slack2, "x̂2 {} vs {}", Into::<f64>::into(est.rate[0]), 0.25 * v);
            prop_assert!(Into::<f64>::into(est.disturbance[0]).abs() <= slack3, "x̂3 {} > {}", Into::<f64>::into(est.disturbance[0]), slack3);
        }
    }

    /// P4: the bounds are attained: e2 → C2·a for constant acceleration, e3 → C3x·c on a
    /// ramp disturbance with a ≡ 0, for both discretisations.
    #[test]
    fn bounds_are_tight_in_steady_state() {
        let rel = if T::UNIT > 1e-10 { 2e-3 } else { 1e-9 };
        for &(h, l1, l2, eps) in &[(1e-3, 1.0, 1.0, 0.02), (1e-3, 4.0, 1.0, 0.01), (4e-3, 1.0, 2.0, 0.02), (1e-3, 1.0, 1.0, 0.004)] {
            for d in [Discretization::MatchedPole, Discretization::ForwardEuler] {
                let c = Constants::new(h, l1, l2, eps, d);
                let steps = (60.0 / c.beta1.min(c.beta2)) as usize + 50;
                let a = 2.0;
                let (e2, e3) = steady_state::<T>(h, l1, l2, eps, d, |_| a, |_| 0.0, steps);
                assert!((e2 - c.c2() * a).abs() <= rel * c.c2() * a, "{d:?} h {h} eps {eps}: e2 {e2} vs {}", c.c2() * a);
                assert!(e3.abs() <= rel * c.c2() * a / h, "constant a leaves no x̂3 error: {e3}");
                let slope = 1.5;
                let (_, e3) = steady_state::<T>(h, l1, l2, eps, d, |k| slope * k as f64 * h, |k| -slope * k as f64 * h, steps);
                assert!((e3 - c.c3x() * slope).abs() <= rel.max(1e-6) * 10.0 * c.c3x() * slope, "{d:?}: e3 {e3} vs {}", c.c3x() * slope);
            }
        }
    }

    /// P7: unlike the standard EHGO, the cascaded error follows the known input:
    /// x3 ≡ 0 and ν = B sin ωt give |e2| ≈ B·C2 and |e3| ≈ Bω·C2.
    #[test]
    fn the_known_input_drives_the_cascaded_error() {
        let (h, l1, l2, eps, b, w) = (1e-3, 1.0, 1.0, 0.02, 2.0, 2.0);
        let c = Constants::new(h, l1, l2, eps, Discretization::MatchedPole);
        let params = CascadedEhgoParams::<1>::uniform(l1, l2, eps, h);
        let mut observer = CascadedEhgo::<T, 1>::new(&params).unwrap();
        // Start on the periodic solution's velocity so no large transient remains.
        let mut plant = ExactPlant { x1: 0.0, x2: -b / w };
        observer.reset_to(&nalgebra::Vector1::new(to::<T>(0.0)), &Estimate {
            rate: nalgebra::Vector1::new(to::<T>(-b / w)), disturbance: nalgebra::Vector1::new(to::<T>(0.0)),
        }).unwrap();
        let (mut max_e2, mut max_e3) = (0.0f64, 0.0f64);
        let steps = (4.0 * core::f64::consts::PI / w / h) as usize;
        for k in 0..steps {
            let nu = b * (w * k as f64 * h).sin();
            let est = observer.observe(&nalgebra::Vector1::new(to::<T>(plant.x1))).unwrap();
            observer.propagate(&nalgebra::Vector1::new(to::<T>(nu))).unwrap();
            if k as f64 * h > 1.0 {
                max_e2 = max_e2.max((plant.x2 - Into::<f64>::into(est.rate[0])).abs());
                max_e3 = max_e3.max(Into::<f64>::into(est.disturbance[0]).abs());
            }
            plant.step(nu, h);
        }
        assert!((max_e2 / (b * c.c2()) - 1.0).abs() < 0.03, "e2 amplitude {max_e2} vs {}", b * c.c2());
        assert!((max_e3 / (b * w * c.c2()) - 1.0).abs() < 0.05, "e3 amplitude {max_e3} vs {}", b * w * c.c2());
    }
}

/// P6 (f64): halving ε scales the tight constants by exactly β(ε)/β(ε/2) (e3) and
/// (1/β1(ε/2) − ½)/(1/β1(ε) − ½) (e2), i.e. ≈ ½ while h·l/ε is small.
#[test]
fn halving_epsilon_halves_the_error() {
    let h = 1e-3;
    for &eps in &[0.08, 0.04, 0.02, 0.01, 0.005] {
        let d = Discretization::MatchedPole;
        let run = |eps: f64| {
            let c = Constants::new(h, 1.0, 1.0, eps, d);
            let steps = (60.0 / c.beta1) as usize + 50;
            let (e2, _) = steady_state::<f64>(h, 1.0, 1.0, eps, d, |_| 2.0, |_| 0.0, steps);
            let (_, e3) = steady_state::<f64>(
                h,
                1.0,
                1.0,
                eps,
                d,
                |k| 1.5 * k as f64 * h,
                |k| -1.5 * k as f64 * h,
                steps,
            );
            (e2, e3, c)
        };
        let (e2, e3, c) = run(eps);
        let (e2_half, e3_half, c_half) = run(eps / 2.0);
        let exact3 = c.beta2 / c_half.beta2;
        let exact2 = (1.0 / c_half.beta1 - 0.5) / (1.0 / c.beta1 - 0.5);
        assert!(
            ((e3_half / e3) / exact3 - 1.0).abs() < 1e-8,
            "eps {eps}: e3 ratio {} vs {exact3}",
            e3_half / e3
        );
        assert!(
            ((e2_half / e2) / exact2 - 1.0).abs() < 1e-8,
            "eps {eps}: e2 ratio {} vs {exact2}",
            e2_half / e2
        );
        let x = h / (eps / 2.0);
        assert!(
            (exact3 - 0.5).abs() <= 0.02 + x / 4.0,
            "matched pole: ratio ≈ ½ + x/8"
        );
        assert!((exact2 - 0.5).abs() <= 0.02 + x / 4.0);
    }
}
