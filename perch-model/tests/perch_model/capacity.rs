//! Grip capacity F(d): the checks every model must pass, for both shapes and both scalars.

use crate::common::{W, c, f};
use perch_model::{
    Error, GripCapacity, MechanismParams, PAPER_D_MAX, PAPER_D_MIN, PinchCapstan, SplitLogNormal,
};
use proptest::prelude::*;
use test_support::SplitMix64;

/// F in newtons at `d_mm` millimetres.
fn cap<T: nalgebra::RealField + Copy>(m: &impl GripCapacity<T>, d_mm: f64) -> f64 {
    f(m.capacity(c(d_mm * 1e-3)))
}

/// The checks of `vehicle-perch-mission.md` §2 for one model.
fn shape_checks<T: nalgebra::RealField + Copy>(m: &impl GripCapacity<T>, rel: f64) {
    // F(35) = F(85) = m g.
    approx::assert_relative_eq!(cap(m, 35.0), W, max_relative = rel.max(1e-9) * 10.0);
    approx::assert_relative_eq!(cap(m, 85.0), W, max_relative = rel.max(1e-9) * 10.0);
    // Exactly one local maximum over [25, 120] mm, and it lies inside (35, 85).
    let grid: Vec<f64> = (0..=9500).map(|i| 25.0 + 0.01 * f64::from(i)).collect();
    let vals: Vec<f64> = grid.iter().map(|&d| cap(m, d)).collect();
    let maxima: Vec<f64> = (1..vals.len() - 1)
        .filter(|&i| vals[i] > vals[i - 1] && vals[i] >= vals[i + 1])
        .map(|i| grid[i])
        .collect();
    assert_eq!(maxima.len(), 1, "maxima at {maxima:?}");
    let peak = maxima[0];
    assert!(peak > 35.0 && peak < 85.0);
    // Above the weight strictly inside, below outside within [25, 120] mm (grid, 0.05 mm off the
    // edges for f32).
    for (&d, &v) in grid.iter().zip(&vals) {
        if (35.05..84.95).contains(&d) {
            assert!(v > W, "F({d} mm) = {v} N not above m g");
        }
        if !(34.95..=85.05).contains(&d) {
            assert!(v < W, "F({d} mm) = {v} N not below m g");
        }
    }
    // Skewed toward large diameters: the peak is nearer the small edge, the flank below it
    // steeper than the tail above it.
    assert!(peak - 35.0 < 85.0 - peak);
    let slope_lo = (cap(m, 36.0) - cap(m, 34.0)) / 2.0;
    let slope_hi = (cap(m, 84.0) - cap(m, 86.0)) / 2.0;
    assert!(slope_lo > 0.0 && slope_hi > 0.0);
    assert!(slope_lo > slope_hi, "{slope_lo} vs {slope_hi}");
}

for_f32_f64! {
    use num_traits::{One, Zero};
    const REL: f64 = crate::common::rel(IS_F32);
    #[test]
    fn pinch_capstan_passes_the_shape_checks() {
        shape_checks(&PinchCapstan::<T>::paper(), REL);
    }

    #[test]
    fn split_log_normal_passes_the_shape_checks() {
        shape_checks(&SplitLogNormal::<T>::paper_fit(), REL);
    }

    #[test]
    fn pinch_capstan_paper_values() {
        let m = PinchCapstan::<T>::paper();
        // The spec's rounded numbers: d0 = 31.0 mm, F_s = 27.8 N, peak 40.3 N at 45.8 mm.
        assert!((f(m.coil_diameter()) - 0.031).abs() < 1e-4);
        assert!((f(m.stall_force()) - 27.8).abs() < 0.05);
        approx::assert_relative_eq!(f(m.beta()), 0.8 * std::f64::consts::PI, max_relative = 1e-6);
        let (peak_d, peak_f) = (0..=5000)
            .map(|i| {
                let d = 40.0 + 0.002 * f64::from(i);
                (d, cap(&m, d))
            })
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        assert!((peak_d - 45.8).abs() < 0.1, "{peak_d}");
        assert!((peak_f - 40.3).abs() < 0.05, "{peak_f}");
        // Closed form at 50 mm.
        let (fs, d0, b) = (f(m.stall_force()), f(m.coil_diameter()), f(m.beta()));
        let x = d0 / 0.05;
        let expect = fs * (1.0 - x) * ((b * x).exp() - 1.0);
        approx::assert_relative_eq!(cap(&m, 50.0), expect, max_relative = REL * 10.0);
        // The spec's rounded coefficients are within 1 % of m g at the edges.
        let rounded = PinchCapstan::<T>::new(27.8, 0.031, 0.8 * std::f64::consts::PI).unwrap();
        assert!((cap(&rounded, 35.0) / W - 1.0).abs() < 0.01);
        assert!((cap(&rounded, 85.0) / W - 1.0).abs() < 0.01);
        // The mechanism's default coil diameter is the calibrated one.
        let p = MechanismParams::paper_mechanism();
        assert!((p.coil_diameter - f(m.coil_diameter())).abs() < 1e-6);
    }

    #[test]
    fn split_log_normal_paper_values() {
        let m = SplitLogNormal::<T>::paper_fit();
        assert!((f(m.sigma_left()) - 0.325).abs() < 5e-4);
        assert!((f(m.sigma_right()) - 0.653).abs() < 6e-4);
        approx::assert_relative_eq!(cap(&m, 47.0), 40.0, max_relative = REL * 10.0);
        // Closed form on each side.
        let l: f64 = (60.0f64 / 47.0).ln();
        let s = f(m.sigma_right());
        approx::assert_relative_eq!(
            cap(&m, 60.0),
            40.0 * (-l * l / (2.0 * s * s)).exp(),
            max_relative = REL * 10.0
        );
    }

    #[test]
    fn capacity_of_ungrippable_diameters_is_zero() {
        let pc = PinchCapstan::<T>::paper();
        let sl = SplitLogNormal::<T>::paper_fit();
        for d in [-0.05, 0.0, 0.01, 0.03, f64::NAN] {
            assert_eq!(f(pc.capacity(c(d))), 0.0, "pinch-capstan at {d}");
        }
        for d in [-0.05, 0.0, f64::NAN, f64::INFINITY] {
            assert_eq!(f(sl.capacity(c(d))), 0.0, "log-normal at {d}");
        }
    }

    #[test]
    fn bad_capacity_arguments_are_refused() {
        assert_eq!(PinchCapstan::<T>::new(-1.0, 0.03, 2.0), Err(Error::NonPositive("stall_force")));
        assert_eq!(PinchCapstan::<T>::new(27.8, f64::NAN, 2.0), Err(Error::NonFinite("coil_diameter")));
        assert_eq!(PinchCapstan::<T>::calibrated(2.5, 0.085, 0.035, W), Err(Error::OutOfRange("d_hi")));
        assert_eq!(PinchCapstan::<T>::calibrated(0.0, 0.035, 0.085, W), Err(Error::NonPositive("beta")));
        assert_eq!(SplitLogNormal::<T>::new(40.0, 0.047, 0.0, 0.6), Err(Error::NonPositive("sigma_left")));
        assert_eq!(
            SplitLogNormal::<T>::through(0.035, 0.085, W, 0.03, 40.0),
            Err(Error::OutOfRange("peak_diameter"))
        );
        assert_eq!(
            SplitLogNormal::<T>::through(0.035, 0.085, W, 0.047, 20.0),
            Err(Error::OutOfRange("peak_force"))
        );
        // The peak strictly inside the range: at either end the curve cannot cross the weight
        // there (its width on that side would be zero).
        for peak in [0.035, 0.085] {
            assert_eq!(
                SplitLogNormal::<T>::through(0.035, 0.085, W, peak, 40.0),
                Err(Error::OutOfRange("peak_diameter")),
                "peak at {peak}"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        #[test]
        fn both_paper_shapes_bracket_the_weight(d_in in 35.1f64..84.9, d_lo in 25.0f64..34.9, d_hi in 85.1f64..120.0) {
            for m in [&PinchCapstan::<T>::paper() as &dyn GripCapacity<T>, &SplitLogNormal::<T>::paper_fit()] {
                prop_assert!(f(m.capacity(c(d_in * 1e-3))) > W);
                prop_assert!(f(m.capacity(c(d_lo * 1e-3))) < W);
                prop_assert!(f(m.capacity(c(d_hi * 1e-3))) < W);
            }
        }

        #[test]
        fn pinch_capstan_calibration_hits_the_weight(
            beta_pi in 0.6f64..1.0,
            d_lo in 0.025f64..0.045,
            d_hi in 0.06f64..0.10,
            weight in 10.0f64..40.0,
        ) {
            let m = PinchCapstan::<T>::calibrated(beta_pi * std::f64::consts::PI, d_lo, d_hi, weight).unwrap();
            let tol = weight * REL.max(1e-9) * 20.0;
            prop_assert!((f(m.capacity(c(d_lo))) - weight).abs() < tol);
            prop_assert!((f(m.capacity(c(d_hi))) - weight).abs() < tol);
            prop_assert!(f(m.capacity(c(0.5 * (d_lo + d_hi)))) > weight);
            prop_assert!(f(m.capacity(c(0.9 * d_lo))) < weight);
            prop_assert!(f(m.capacity(c(1.1 * d_hi))) < weight);
        }

        #[test]
        fn split_log_normal_through_hits_the_weight(
            d_lo in 0.025f64..0.045,
            d_hi in 0.07f64..0.10,
            frac in 0.1f64..0.9,
            excess in 1.05f64..3.0,
            weight in 10.0f64..40.0,
        ) {
            let d_peak = d_lo + frac * (d_hi - d_lo);
            let m = SplitLogNormal::<T>::through(d_lo, d_hi, weight, d_peak, excess * weight).unwrap();
            let tol = weight * REL.max(1e-9) * 20.0;
            prop_assert!((f(m.capacity(c(d_lo))) - weight).abs() < tol);
            prop_assert!((f(m.capacity(c(d_hi))) - weight).abs() < tol);
            prop_assert!((f(m.capacity(c(d_peak))) - excess * weight).abs() < tol * excess);
        }
    }
}

#[test]
fn paper_range_constants() {
    assert_eq!(PAPER_D_MIN, 0.035);
    assert_eq!(PAPER_D_MAX, 0.085);
}

/// `with_coil_diameter` sets the stall force so that the capacity at `d_lo` is the weight.
#[test]
fn with_coil_diameter_carries_the_weight_at_d_lo() {
    let model = PinchCapstan::<f64>::with_coil_diameter(2.5, 0.031, 0.035, 26.5).unwrap();
    assert!(
        (model.capacity(0.035) - 26.5).abs() < 1e-9,
        "{}",
        model.capacity(0.035)
    );
    let other = PinchCapstan::<f64>::with_coil_diameter(1.2, 0.020, 0.050, 10.0).unwrap();
    assert!(
        (other.capacity(0.050) - 10.0).abs() < 1e-9,
        "{}",
        other.capacity(0.050)
    );
}

/// A calibration whose shape overflows (β so large that `e^{βx}` is infinite) is refused, not
/// turned into a zero stall force.
#[test]
fn a_calibration_that_overflows_is_refused() {
    for beta in [800.0, 1e4, 1e300] {
        let result = PinchCapstan::<f64>::calibrated(beta, 0.035, 0.085, 26.5);
        assert!(
            matches!(
                result,
                Err(Error::NoSolution("pinch_capstan") | Error::OutOfRange("beta"))
            ),
            "β = {beta}: {result:?}"
        );
    }
}

/// A pinch × capstan model whose capacity bound F_s · e^β the scalar cannot carry (stall force
/// `MAX`, β ≥ 1e30; both give an infinite capacity bound) is refused naming the parameter at
/// fault, every capacity the accepted models give is finite, and the largest β accepted with
/// the paper's stall force is the bound `ln(T::MAX / CAPACITY_MARGIN) − ln F_s`.
fn capacity_bound_refusals<T: nalgebra::RealField + Copy>() {
    let t_max: f64 = crate::common::f(T::max_value().unwrap());
    let paper = PinchCapstan::<f64>::paper();
    let (fs, d0, beta) = (paper.stall_force(), paper.coil_diameter(), paper.beta());
    for stall in [f64::MAX, t_max, t_max / 2.0] {
        assert_eq!(
            PinchCapstan::<T>::new(stall, d0, beta),
            Err(Error::OutOfRange("stall_force")),
            "F_s = {stall:e}"
        );
    }
    for b in [1e30, 1e300, f64::MAX, 1e3] {
        assert_eq!(
            PinchCapstan::<T>::new(fs, d0, b),
            Err(Error::OutOfRange("beta")),
            "β = {b:e}"
        );
        assert_eq!(
            PinchCapstan::<T>::with_coil_diameter(b, d0, PAPER_D_MIN, W).err(),
            Some(Error::OutOfRange("beta")),
            "β = {b:e}"
        );
    }
    // A β the paper's stall force would carry, with a stall force that breaks the bound: the
    // stall force is named (ln F_s + β, not ln F_s · β, decides which).
    let ln_bound = (t_max / perch_model::CAPACITY_MARGIN).ln();
    let moderate = 0.5 * ln_bound;
    assert!(fs.ln() + moderate < ln_bound && fs.ln() * moderate > ln_bound);
    assert_eq!(
        PinchCapstan::<T>::new((0.75 * ln_bound).exp(), d0, moderate),
        Err(Error::OutOfRange("stall_force"))
    );
    let largest = (t_max / perch_model::CAPACITY_MARGIN).ln() - fs.ln();
    assert!(PinchCapstan::<T>::new(fs, d0, largest * (1.0 + 1e-9)).is_err());
    let edge = PinchCapstan::<T>::new(fs, d0, largest * (1.0 - 1e-9)).unwrap();
    // Values the scalar cannot hold at all.
    if t_max < 1e39 {
        assert_eq!(
            PinchCapstan::<T>::new(1e39, d0, 1e-3),
            Err(Error::OutOfRange("stall_force"))
        );
        assert_eq!(
            PinchCapstan::<T>::new(fs, 1e-46, beta),
            Err(Error::OutOfRange("coil_diameter"))
        );
        assert_eq!(
            PinchCapstan::<T>::new(fs, d0, 1e-46),
            Err(Error::OutOfRange("beta"))
        );
        assert_eq!(
            SplitLogNormal::<T>::new(1e39, 0.047, 0.3, 0.6),
            Err(Error::OutOfRange("peak_force"))
        );
    }
    assert_eq!(
        SplitLogNormal::<T>::new(t_max, 0.047, 0.3, 0.6),
        Err(Error::OutOfRange("peak_force"))
    );
    // Hostile arguments: every accepted model's capacity is finite at every diameter.
    let mut rng = SplitMix64::new(34);
    for _ in 0..20_000 {
        let (s, d, b) = (rng.mixed(30.0), rng.mixed(0.03), rng.mixed(2.5));
        let diameter: T = crate::common::c(rng.mixed(0.05));
        if let Ok(m) = PinchCapstan::<T>::new(s, d, b) {
            let at = |x: f64| crate::common::f(m.capacity(crate::common::c(x)));
            for x in [
                d * (1.0 + 1e-7),
                d * 1.5,
                d * 2.0,
                d * 1e6,
                crate::common::f(diameter),
            ] {
                assert!(at(x).is_finite(), "F_s {s:e}, d₀ {d:e}, β {b:e} at {x:e}");
            }
        }
    }
    let capacity = |x: f64| crate::common::f(edge.capacity(crate::common::c(x)));
    for k in 1..=1000 {
        assert!(capacity(d0 * (1.0 + f64::from(k) / 100.0)).is_finite());
    }
}

#[test]
fn a_capacity_bound_beyond_the_scalar_is_refused_f32() {
    capacity_bound_refusals::<f32>();
}

#[test]
fn a_capacity_bound_beyond_the_scalar_is_refused_f64() {
    capacity_bound_refusals::<f64>();
}
