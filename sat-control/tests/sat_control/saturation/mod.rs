//! The saturations' laws, as properties, for f32 and f64.
//!
//! The norm ball's components are in `norm_ball_components`, the smooth saturation's knee in
//! `smooth_sat_knee`.

mod norm_ball_components;
mod smooth_sat_knee;

use crate::common;

use common::{Scalar, to};
use nalgebra::{SVector, Vector3};
use proptest::prelude::*;
use sat_control::{BoxLimit, Error, HardClamp, NormBall, Saturation, SmoothSat};

fn runner() -> proptest::test_runner::TestRunner {
    common::runner(256)
}

/// Odd, nondecreasing, identity on |v| ≤ 1, bounded by 1 + h, 0 ≤ sat′ ≤ 1.
fn smooth_sat_laws<T: Scalar>() {
    runner()
        .run(
            &(0.01_f64..=1.0, -10.0_f64..10.0, 0.0_f64..5.0),
            |(h, v, dv)| {
                let sat = SmoothSat::<T>::new(h).unwrap();
                let (x, y) = (to::<T>(v), to::<T>(v + dv));
                let (sx, sy) = (sat.apply(x), sat.apply(y));
                // odd
                prop_assert_eq!(sat.apply(-x), -sx);
                // nondecreasing
                prop_assert!(
                    sy >= sx,
                    "sat({}) = {:?} < sat({}) = {:?}",
                    v + dv,
                    sy,
                    v,
                    sx
                );
                // bounded by 1 + h
                prop_assert!(sx.abs() <= sat.ceiling());
                prop_assert!(sx.abs() <= x.abs());
                // identity on the linear region
                if v.abs() <= 1.0 {
                    prop_assert_eq!(sx, x);
                }
                // saturated beyond the knee
                if v.abs() >= 1.0 + 2.0 * h {
                    prop_assert_eq!(sx.abs(), sat.ceiling());
                }
                let d = sat.derivative(x);
                prop_assert!(d >= T::zero() && d <= T::one());
                Ok(())
            },
        )
        .unwrap();
}
for_f32_f64!(smooth_sat_is_odd_monotone_bounded, smooth_sat_laws);

/// C¹: the derivative is continuous at the joins |v| = 1 and |v| = 1 + 2h, and it is the
/// derivative of sat (central differences agree).
fn smooth_sat_is_c1<T: Scalar>() {
    runner()
        .run(&(0.01_f64..=1.0, -4.0_f64..4.0), |(h, v)| {
            let sat = SmoothSat::<T>::new(h).unwrap();
            let delta = if core::mem::size_of::<T>() == 4 {
                1e-3
            } else {
                1e-6
            };
            for join in [1.0, 1.0 + 2.0 * h, -1.0, -1.0 - 2.0 * h] {
                let left = sat.derivative(to::<T>(join - delta)).into();
                let right = sat.derivative(to::<T>(join + delta)).into();
                prop_assert!((left - right).abs() <= 2.0 * delta / (2.0 * h) + 1e-6);
                let value_jump: f64 =
                    (sat.apply(to::<T>(join + delta)) - sat.apply(to::<T>(join - delta))).into();
                prop_assert!(value_jump.abs() <= 2.1 * delta);
            }
            // sat′ is the slope of sat (checked in f64 arithmetic on T values).
            let step = 1e-3;
            let numeric: f64 =
                (sat.apply(to::<T>(v + step)) - sat.apply(to::<T>(v - step))).into() / (2.0 * step);
            let analytic: f64 = sat.derivative(to::<T>(v)).into();
            let tolerance = if core::mem::size_of::<T>() == 4 {
                2e-3
            } else {
                1e-6
            };
            prop_assert!(
                (numeric - analytic).abs() <= step / (2.0 * h) + tolerance,
                "v = {v}, h = {h}: numeric {numeric}, analytic {analytic}"
            );
            Ok(())
        })
        .unwrap();
}
for_f32_f64!(
    smooth_sat_is_c1_with_slope_in_unit_interval,
    smooth_sat_is_c1
);

/// The closed form at a few points (h = 0.5): sat(1.5) = 1.5 − 0.25/2 = 1.375.
#[test]
fn smooth_sat_closed_form() {
    let sat = SmoothSat::<f64>::new(0.5).unwrap();
    assert_eq!(sat.apply(1.5), 1.375);
    assert_eq!(sat.apply(-1.5), -1.375);
    assert_eq!(sat.apply(2.0), 1.5);
    assert_eq!(sat.apply(100.0), 1.5);
    assert_eq!(sat.derivative(1.5), 0.5);
    assert_eq!(sat, SmoothSat::closed_loop_test());
}

fn non_finite_inputs<T: Scalar>() {
    let sat = SmoothSat::<T>::new(0.3).unwrap();
    let nan = T::zero() / T::zero();
    let inf = T::one() / T::zero();
    assert_eq!(sat.apply(nan), T::zero());
    assert_eq!(sat.apply(inf), sat.ceiling());
    assert_eq!(sat.apply(-inf), -sat.ceiling());
    assert_eq!(sat.derivative(nan), T::zero());
    assert_eq!(HardClamp::apply(nan), T::zero());
    assert_eq!(HardClamp::apply(inf), T::one());
    let boxed = BoxLimit::<T, 3>::new([1.0, 2.0, 3.0]).unwrap();
    assert_eq!(
        boxed.saturate(&Vector3::new(nan, -inf, to(1.0))),
        Vector3::new(T::zero(), to(-2.0), to(1.0))
    );
    let ball = NormBall::<T, 3>::new(2.0).unwrap();
    let out = ball.saturate(&Vector3::new(nan, -inf, to(1.0)));
    assert_eq!(out, Vector3::new(T::zero(), to(-2.0), T::zero()));
    let huge: T = to(1e30);
    let out = ball.saturate(&Vector3::new(huge, huge, T::zero()));
    let expected: T = to(2.0_f64.sqrt());
    assert!((out.x - expected).abs() < to(1e-5) && (out.y - expected).abs() < to(1e-5));
    assert!(out.iter().all(|v| v.is_finite()));
}
for_f32_f64!(
    non_finite_inputs_give_finite_bounded_outputs,
    non_finite_inputs
);

fn vec3<T: Scalar>(v: [f64; 3]) -> SVector<T, 3> {
    Vector3::new(to(v[0]), to(v[1]), to(v[2]))
}

/// Norm ball: inside unchanged, outside on the sphere, direction kept, idempotent, odd.
fn norm_ball_laws<T: Scalar>() {
    let tol = if core::mem::size_of::<T>() == 4 {
        1e-5
    } else {
        1e-12
    };
    runner()
        .run(
            &(0.1_f64..10.0, prop::array::uniform3(-50.0_f64..50.0)),
            |(radius, v)| {
                let ball = NormBall::<T, 3>::new(radius).unwrap();
                let x = vec3::<T>(v);
                let s = ball.saturate(&x);
                let (nx, ns): (f64, f64) = (x.norm().into(), s.norm().into());
                prop_assert!(ns <= radius * (1.0 + tol));
                if nx <= radius {
                    prop_assert_eq!(s, x);
                } else {
                    prop_assert!((ns - radius).abs() <= radius * tol * 4.0);
                }
                // direction: s is a non-negative multiple of x
                if nx > 0.0 {
                    let cos: f64 = (x.dot(&s) / (x.norm() * s.norm())).into();
                    prop_assert!((cos - 1.0).abs() <= 4.0 * tol);
                }
                // idempotent
                let twice = ball.saturate(&s);
                prop_assert!(((twice - s).norm().into() as f64) <= radius * tol * 4.0);
                // odd
                prop_assert_eq!(ball.saturate(&(-x)), -s);
                Ok(())
            },
        )
        .unwrap();
}
for_f32_f64!(norm_ball_keeps_direction_and_is_idempotent, norm_ball_laws);

/// Box: per component clamp, identity inside, idempotent.
fn box_laws<T: Scalar>() {
    runner()
        .run(
            &(
                prop::array::uniform3(0.1_f64..5.0),
                prop::array::uniform3(-10.0_f64..10.0),
            ),
            |(limits, v)| {
                let b = BoxLimit::<T, 3>::new(limits).unwrap();
                let x = vec3::<T>(v);
                let s = b.saturate(&x);
                for i in 0..3 {
                    let lim: T = to(limits[i]);
                    prop_assert!(s[i].abs() <= lim);
                    if x[i].abs() <= lim {
                        prop_assert_eq!(s[i], x[i]);
                    }
                }
                prop_assert_eq!(b.saturate(&s), s);
                prop_assert_eq!(b.saturate(&(-x)), -s);
                let c = HardClamp.saturate(&x);
                prop_assert_eq!(HardClamp.saturate(&c), c);
                Ok(())
            },
        )
        .unwrap();
}
for_f32_f64!(box_and_clamp_are_idempotent_clamps, box_laws);

#[test]
fn invalid_saturation_parameters_are_typed_errors() {
    for h in [0.0, -0.1, 1.0001, 5.0] {
        assert_eq!(SmoothSat::<f64>::new(h), Err(Error::OutOfRange("h_s")));
    }
    assert_eq!(
        SmoothSat::<f32>::new(f64::NAN),
        Err(Error::NonFinite("h_s"))
    );
    assert!(SmoothSat::<f32>::new(1.0).is_ok());
    assert_eq!(
        BoxLimit::<f64, 2>::new([1.0, 0.0]),
        Err(Error::NonPositive("limits"))
    );
    assert_eq!(
        BoxLimit::<f64, 2>::new([1.0, f64::INFINITY]),
        Err(Error::NonFinite("limits"))
    );
    assert_eq!(
        NormBall::<f64, 3>::new(-1.0),
        Err(Error::NonPositive("radius"))
    );
    assert_eq!(
        NormBall::<f64, 3>::new(f64::NAN),
        Err(Error::NonFinite("radius"))
    );
}
