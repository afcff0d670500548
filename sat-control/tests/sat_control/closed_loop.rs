//! The output-feedback loop on a disturbed double integrator (`observer-math` §3.3, §6.5):
//! the command bound through peaking, the O(ε) ultimate bound, mass mismatch, and the
//! sampled-data limit.

use crate::common;
use test_support::edited;

use common::{Scalar, log_slope, reference_disturbance, step, to};
use ehgo::{CascadedEhgo, CascadedEhgoParams, InputGain, StandardEhgo, StandardEhgoParams};
use nalgebra::Vector1;
use proptest::prelude::*;
use sat_control::{
    Controller, Error, LawParams, OutputFeedbackLoop, Reference, SaturatedLaw, SmoothSat, Status,
    tuning,
};

const B: f64 = 6.0;
const H_S: f64 = 0.5;

#[derive(Clone, Copy)]
struct Scenario<'a> {
    eps: f64,
    /// m0/m.
    ratio: f64,
    h: f64,
    t_end: f64,
    x0: [f64; 2],
    /// Disturbance d(t) [m/s²].
    disturbance: &'a dyn Fn(f64) -> f64,
}

#[derive(Debug, Default)]
struct Outcome {
    max_u: f64,
    /// max |x2 − x̂2| over t ≥ 1 s.
    e2: f64,
    /// max |x3 − x̂3| over t ≥ 1 s.
    e3: f64,
    /// max |x| over the last second.
    x_late: f64,
    /// max |x̂3| over t ≤ 0.3 s.
    peak_xh3: f64,
    saturated_steps: usize,
}

fn law<T: Scalar>() -> SaturatedLaw<T, 1> {
    SaturatedLaw::new(&LawParams::closed_loop_test(), SmoothSat::new(H_S).unwrap()).unwrap()
}

fn cascaded<T: Scalar>(eps: f64, h: f64) -> CascadedEhgo<T, 1> {
    CascadedEhgo::new(
        &CascadedEhgoParams::uniform(1.0, 1.0, eps, h)
            .with_input_gain(InputGain::NominalMass([1.0])),
    )
    .unwrap()
}

fn standard<T: Scalar>(eps: f64, h: f64) -> StandardEhgo<T, 1> {
    StandardEhgo::new(
        &StandardEhgoParams::binomial(eps, h).with_input_gain(InputGain::NominalMass([1.0])),
    )
    .unwrap()
}

/// Runs the loop on `x1' = x2, x2' = d(t) + u/m` (m0 = 1, m = 1/ratio), exact ZOH.
fn run<T: Scalar, O: ehgo::ChannelObserver<T, 1>>(observer: O, s: &Scenario) -> Outcome {
    let mut control = OutputFeedbackLoop::new(observer, law::<T>());
    let mut x = s.x0;
    let steps = (s.t_end / s.h).round() as usize;
    let mut out = Outcome::default();
    let inv_m = s.ratio; // 1/m with m0 = 1
    for k in 0..steps {
        let t = k as f64 * s.h;
        let cmd = Controller::tick(
            &mut control,
            &Vector1::new(to::<T>(x[0])),
            &Reference::zero(),
        );
        let u: f64 = cmd.u[0].into();
        assert!(u.is_finite());
        if cmd.status == Status::Saturated {
            out.saturated_steps += 1;
        }
        out.max_u = out.max_u.max(u.abs());
        let est = control.estimate();
        let (xh2, xh3): (f64, f64) = (est.rate[0].into(), est.disturbance[0].into());
        let d = (s.disturbance)(t);
        let x3 = d + (inv_m - 1.0) * u;
        if t <= 0.3 {
            out.peak_xh3 = out.peak_xh3.max(xh3.abs());
        }
        if t >= 1.0 {
            out.e2 = out.e2.max((x[1] - xh2).abs());
            out.e3 = out.e3.max((x3 - xh3).abs());
        }
        if t >= s.t_end - 1.0 {
            out.x_late = out.x_late.max(x[0].hypot(x[1]));
        }
        step(&mut x, d + inv_m * u, s.h);
    }
    out
}

fn reference(eps: f64, ratio: f64) -> Scenario<'static> {
    Scenario {
        eps,
        ratio,
        // h ≪ ε: h·l/ε = 1/40 on every run, so the sampled constants scale exactly with ε.
        h: eps / 40.0,
        t_end: 8.0,
        x0: [0.5, 1.0],
        disturbance: &reference_disturbance,
    }
}

/// |u| ≤ B(1 + h_s) at every step, peaking included, for both observers, random ε, initial
/// errors, disturbances and mass ratios; f32 and f64.
fn command_is_bounded<T: Scalar>() {
    let mut runner = common::runner(24);
    runner
        .run(
            &(
                0.0025_f64..0.05,
                prop::array::uniform2(-3.0_f64..3.0),
                (-4.0_f64..4.0, 0.0_f64..3.0, 0.1_f64..10.0),
                0.5_f64..4.0,
                any::<bool>(),
            ),
            |(eps, x0, (d0, amp, w), ratio, use_standard)| {
                let disturbance = move |t: f64| d0 + amp * (w * t).sin();
                let s = Scenario {
                    eps,
                    ratio,
                    h: 5e-4,
                    t_end: 1.0,
                    x0,
                    disturbance: &disturbance,
                };
                let out = if use_standard {
                    run::<T, _>(standard::<T>(eps, s.h), &s)
                } else {
                    run::<T, _>(cascaded::<T>(eps, s.h), &s)
                };
                let bound = B * (1.0 + H_S) * (1.0 + 1e-6);
                prop_assert!(out.max_u <= bound, "max|u| = {} > {}", out.max_u, bound);
                Ok(())
            },
        )
        .unwrap();
}
for_f32_f64!(command_bounded_through_peaking, command_is_bounded);

/// The peaking really happens and really is clipped: with a 1 m/s velocity mismatch the
/// disturbance estimate peaks far above what the plant sees, the command saturates, and
/// max|u| reaches B(1 + h_s) = 9 (`observer-math` §6.5: 9.00).
#[test]
fn peaking_is_exercised_and_clipped() {
    let s = edited(reference(0.005, 1.0), |p| p.t_end = 1.0);
    let out = run::<f64, _>(cascaded::<f64>(s.eps, s.h), &s);
    assert!(out.peak_xh3 > 50.0, "peak |x̂3| = {}", out.peak_xh3);
    assert!(out.saturated_steps > 0);
    assert!(
        out.max_u > 8.9 && out.max_u <= 9.0,
        "max|u| = {}",
        out.max_u
    );
}

/// The ultimate bound and the estimation errors shrink like O(ε): fitted log–log slopes in
/// [0.85, 1.15] over ε = 0.04 … 0.0025 (`observer-math` §3.3: 0.94, 0.97, 0.99).
#[test]
fn ultimate_bound_is_order_epsilon() {
    let eps = [0.04, 0.02, 0.01, 0.005, 0.0025];
    let mut e2 = Vec::new();
    let mut e3 = Vec::new();
    let mut x = Vec::new();
    for &e in &eps {
        let s = reference(e, 1.0);
        let out = run::<f64, _>(cascaded::<f64>(e, s.h), &s);
        assert!(out.max_u <= B * (1.0 + H_S));
        e2.push(out.e2);
        e3.push(out.e3);
        x.push(out.x_late);
    }
    let slopes = [
        log_slope(&eps, &e2),
        log_slope(&eps, &e3),
        log_slope(&eps, &x),
    ];
    println!("e2 {e2:?}\ne3 {e3:?}\n|x| {x:?}\nslopes (e2, e3, |x|) = {slopes:?}");
    for slope in slopes {
        assert!(
            (0.85..=1.15).contains(&slope),
            "slope {slope} (e2, e3, |x|: {slopes:?})"
        );
    }
    // The constant too: e3 ≈ ε·max|ḋ|/(l2(1+Δ)) ≈ 0.071 predicted, 0.062 simulated at ε = 0.04.
    assert!(e3[0] > 0.04 && e3[0] < 0.09, "e3(0.04) = {}", e3[0]);
}

fn converges(out: &Outcome) -> bool {
    out.x_late < 0.05 && out.e3 < 1.0
}

/// Mass mismatch: the cascaded loop converges for m0/m across [0.5, 5] (and at 12 and 20,
/// beyond the standard observer's limit); the standard loop converges at 2 but fails at 10
/// and 12 (Routh limit α1α2/α3 = 9, `observer-math` §2.3: e3 ≈ 11–12 at 12).
#[test]
fn mass_mismatch_cascaded_converges_standard_fails_past_nine() {
    let (eps, h) = (0.02, 1e-3);
    let scenario = |ratio| Scenario {
        h,
        ..reference(eps, ratio)
    };
    for ratio in [0.5, 1.0, 2.0, 3.5, 5.0, 12.0, 20.0] {
        // The sampled limit (m0/m)·β2 < 2 holds with a wide margin here.
        tuning::check_sampled_loop(ratio, 1.0, eps, h).unwrap();
        let out = run::<f64, _>(cascaded::<f64>(eps, h), &scenario(ratio));
        assert!(converges(&out), "cascaded, m0/m = {ratio}: {out:?}");
    }
    let out = run::<f64, _>(standard::<f64>(eps, h), &scenario(2.0));
    assert!(converges(&out), "standard, m0/m = 2: {out:?}");
    for ratio in [10.0, 12.0] {
        let out = run::<f64, _>(standard::<f64>(eps, h), &scenario(ratio));
        assert!(
            !converges(&out),
            "standard, m0/m = {ratio} should fail: {out:?}"
        );
        assert!(out.e3 > 5.0, "standard, m0/m = {ratio}: e3 = {}", out.e3);
    }
}

/// Proptest over the mass ratio in [0.5, 5] and ε: the cascaded loop converges.
#[test]
fn cascaded_converges_for_random_mass_ratio() {
    let mut runner = common::runner(12);
    runner
        .run(&(0.5_f64..=5.0, 0.01_f64..0.04), |(ratio, eps)| {
            let s = edited(reference(eps, ratio), |p| {
                p.h = 1e-3;
                p.t_end = 6.0;
            });
            let out = run::<f64, _>(cascaded::<f64>(eps, s.h), &s);
            prop_assert!(converges(&out), "m0/m = {}, ε = {}: {:?}", ratio, eps, out);
            Ok(())
        })
        .unwrap();
}

/// The sampled-data limit `(m0/m)·β2 < 2` (`observer-math` §4.2) is real: with `h·l2/ε = 1`
/// (β2 = 0.632, limit 3.16; 3.1 with the plant coupling) the loop converges at m0/m = 2 and
/// not at 4, and both the tuning check and the observer's construction-time check agree.
#[test]
fn sampled_data_limit() {
    let (eps, h) = (0.01, 0.01); // h·l/ε = 1 with l1 = l2 = 1
    let beta2 = 1.0 - (-1.0_f64).exp();
    assert!((tuning::sampled_loop_margin(2.0, 1.0, eps, h).unwrap() - 2.0 * beta2).abs() < 1e-15);
    assert!((tuning::max_mass_ratio(1.0, eps, h).unwrap() - 2.0 / beta2).abs() < 1e-12);
    assert_eq!(tuning::check_sampled_loop(2.0, 1.0, eps, h), Ok(()));
    assert_eq!(
        tuning::check_sampled_loop(4.0, 1.0, eps, h),
        Err(Error::SampledLoopUnstable)
    );
    // ehgo refuses the same design at construction.
    let params = CascadedEhgoParams::<1>::uniform(1.0, 1.0, eps, h)
        .with_input_gain(InputGain::NominalMass([1.0]));
    assert!(CascadedEhgo::<f64, 1>::new(&params.with_max_gain_ratio(2.0)).is_ok());
    assert!(matches!(
        CascadedEhgo::<f64, 1>::new(&params.with_max_gain_ratio(4.0)),
        Err(ehgo::Error::GainRatioTooLarge { channel: 0, product }) if product >= 2.0
    ));
    let scenario = |ratio| Scenario {
        h,
        eps,
        ratio,
        t_end: 20.0,
        x0: [0.1, 0.0],
        disturbance: &|_| 0.5,
    };
    let good = run::<f64, _>(cascaded::<f64>(eps, h), &scenario(2.0));
    assert!(good.x_late < 1e-3 && good.e3 < 0.5, "m0/m = 2: {good:?}");
    let bad = run::<f64, _>(cascaded::<f64>(eps, h), &scenario(4.0));
    assert!(
        bad.e3 > 1.0 && bad.saturated_steps > 100,
        "m0/m = 4 should fail: {bad:?}"
    );
}
