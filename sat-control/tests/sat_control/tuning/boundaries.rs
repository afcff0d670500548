//! The tuning helpers' refusals at their boundaries: a pole at 0 is not Hurwitz, one
//! non-finite pole is non-finite, a zero gain is not Hurwitz, and `is_hurwitz` refuses
//! degrees above `MAX_DEGREE` and non-finite coefficients even where the Routh array would
//! not notice.

use sat_control::{Error, tuning};

/// `s² + kd·s + kp = (s − p1)(s − p2)` is Hurwitz iff both poles are strictly negative; a
/// pole at 0 (`kp = 0`) is on the boundary and refused as not Hurwitz, before any gain is
/// derived. A single NaN or infinite pole is non-finite, whatever the other.
#[test]
fn pd_from_poles_refuses_at_the_boundary() {
    for (p1, p2) in [(0.0, -1.0), (-1.0, 0.0), (0.0, 0.0), (-0.0, -2.0)] {
        assert_eq!(
            tuning::pd_from_poles(p1, p2),
            Err(Error::NotHurwitz("pole")),
            "{p1}, {p2}"
        );
    }
    for (p1, p2) in [
        (-1.0, f64::NAN),
        (f64::NAN, -1.0),
        (-1.0, f64::NEG_INFINITY),
        (f64::NEG_INFINITY, -1.0),
    ] {
        assert_eq!(
            tuning::pd_from_poles(p1, p2),
            Err(Error::NonFinite("pole")),
            "{p1}, {p2}"
        );
    }
    // Just inside: −1e-3 and −1: kp = 1e-3, kd = 1.001.
    let g = tuning::pd_from_poles(-1e-3, -1.0).unwrap();
    assert_eq!((g.kp, g.kd), (1e-3, 1.001));
}

/// `kp > 0` and `kd > 0` strictly: either one zero is not Hurwitz (`s² + kd·s` has a root at
/// 0, `s² + kp` two on the imaginary axis).
#[test]
fn is_hurwitz_pd_needs_both_gains_strictly_positive() {
    assert!(!tuning::is_hurwitz_pd(0.0, 5.0));
    assert!(!tuning::is_hurwitz_pd(6.0, 0.0));
    assert!(!tuning::is_hurwitz_pd(0.0, 0.0));
    assert!(tuning::is_hurwitz_pd(1e-300, 1e-300));
    assert!(!tuning::is_hurwitz_pd(f64::INFINITY, 1.0));
    assert!(!tuning::is_hurwitz_pd(1.0, f64::NAN));
}

/// `(s + 1)⁹` is Hurwitz, but degree 9 is above `MAX_DEGREE = 8`: refused. A coefficient of
/// `+∞` in `s² + s + ∞` is refused as garbage, although its Routh first column
/// (`1, 1, ∞`) has no sign change; likewise `−∞` or NaN anywhere.
#[test]
fn is_hurwitz_refuses_high_degrees_and_non_finite_coefficients() {
    assert_eq!(tuning::MAX_DEGREE, 8);
    let nine = [1.0, 9.0, 36.0, 84.0, 126.0, 126.0, 84.0, 36.0, 9.0, 1.0];
    assert!(!tuning::is_hurwitz(&nine));
    // Its degree-8 sibling (s + 1)⁸ is accepted.
    assert!(tuning::is_hurwitz(&[
        1.0, 8.0, 28.0, 56.0, 70.0, 56.0, 28.0, 8.0, 1.0
    ]));
    assert!(!tuning::is_hurwitz(&[1.0, 1.0, f64::INFINITY]));
    assert!(!tuning::is_hurwitz(&[1.0, 2.0, 1.0, f64::INFINITY]));
    assert!(!tuning::is_hurwitz(&[1.0, f64::NAN, 1.0]));
    assert!(!tuning::is_hurwitz(&[f64::NEG_INFINITY, -1.0, -1.0]));
    assert!(!tuning::is_hurwitz(&[]));
}

/// The Routh test depends only on the roots, not on their scale: `(s + a)³` with
/// `a = 1e-30` (coefficients `1, 3a, 3a², a³`) is Hurwitz like `(s + 1)³`. Its Routh
/// column is `1, 3a, (8/3)a², a³`, all positive; the rows must stay normalised (no product of
/// pivots) or `a⁵` and beyond underflow to 0 and the test fails wrongly.
#[test]
fn is_hurwitz_is_scale_free() {
    for a in [1.0, 1e-30, 1e30] {
        let cubic = [1.0, 3.0 * a, 3.0 * a * a, a * a * a];
        assert!(tuning::is_hurwitz(&cubic), "a = {a}");
    }
    // And (s − a)(s + a)² = s³ + a·s² − a²·s − a³ is not.
    let a = 1e-30;
    assert!(!tuning::is_hurwitz(&[1.0, a, -a * a, -a * a * a]));
}

/// `r·β2` with `β2 = 1 − e^(−h·l2/ε)`: for `h = 0.005`, `l2 = 2`, `ε = 0.01` the exponent is
/// `h·l2/ε = 1`, so the margin at `r = 1` is `1 − e⁻¹` and the largest ratio `2/(1 − e⁻¹)`.
#[test]
fn sampled_loop_margin_uses_h_l2_over_epsilon() {
    let beta = 1.0 - (-1.0_f64).exp();
    let margin = tuning::sampled_loop_margin(1.0, 2.0, 0.01, 0.005).unwrap();
    assert!((margin - beta).abs() < 1e-15, "{margin}");
    let margin = tuning::sampled_loop_margin(3.0, 2.0, 0.01, 0.005).unwrap();
    assert!((margin - 3.0 * beta).abs() < 4e-15, "{margin}");
    let max = tuning::max_mass_ratio(2.0, 0.01, 0.005).unwrap();
    assert!((max - 2.0 / beta).abs() < 1e-14, "{max}");
}

/// Stability needs `r·β2 < 2` strictly. With `h·l2/ε = 40` the matched pole gives
/// `β2 = 1 − e⁻⁴⁰`, which is 1.0 in `f64` (`e⁻⁴⁰ ≈ 4e-18` is below half an ulp of 1), so
/// `r = 2` sits exactly on the boundary: refused; `r = 1.999` is accepted.
#[test]
fn sampled_loop_boundary_is_unstable() {
    let (l2, eps, h) = (1.0, 0.01, 0.4);
    assert_eq!(tuning::sampled_loop_margin(2.0, l2, eps, h), Ok(2.0));
    assert_eq!(
        tuning::check_sampled_loop(2.0, l2, eps, h),
        Err(Error::SampledLoopUnstable)
    );
    assert_eq!(tuning::check_sampled_loop(1.999, l2, eps, h), Ok(()));
    assert_eq!(tuning::max_mass_ratio(l2, eps, h), Ok(2.0));
}

/// `c3` depends on the ratio `l2/l1` only (the noise response of `l1, l2` at time `t` is that
/// of `1, l2/l1` at `l1·t`): `c3(1, 2) = c3(2, 4) = c3(1e6, 2e6)`, and gains equal to 1e-12
/// relative give the equal-gain value `2 + 2e⁻²` at any scale.
#[test]
fn noise_constant_c3_depends_on_the_ratio_only() {
    let c12 = tuning::noise_constant_c3(1.0, 2.0).unwrap();
    for (l1, l2) in [(2.0, 4.0), (1e6, 2e6), (0.5, 1.0)] {
        let c = tuning::noise_constant_c3(l1, l2).unwrap();
        assert!((c - c12).abs() < 1e-12, "c3({l1}, {l2}) = {c} vs {c12}");
    }
    let equal = 2.0 + 2.0 * (-2.0_f64).exp();
    for l1 in [1.0, 1e6, 1e8, 3e-4] {
        let c = tuning::noise_constant_c3(l1, l1 * (1.0 + 1e-12)).unwrap();
        assert!((c - equal).abs() < 1e-12, "c3 at l1 = {l1}: {c}");
    }
}

/// `ε* = (2·c3·l1·l2·N / ((1/l1 + 1/l2)·D))^(1/3)`: with `l1 = l2 = 2` (`c3 = 2 + 2e⁻²`,
/// `1/l1 + 1/l2 = 1`), `N = 1e-3`, `D = 10`: `ε* = (8·c3·1e-4)^(1/3)`. With `l1 = 1`,
/// `l2 = 4` (`1/l1 + 1/l2 = 1.25`): `ε* = (8·c3(1, 4)·1e-4/1.25)^(1/3)`.
#[test]
fn epsilon_star_disturbance_follows_the_formula() {
    let c3 = 2.0 + 2.0 * (-2.0_f64).exp();
    let e = tuning::epsilon_star_disturbance(2.0, 2.0, 1e-3, 10.0).unwrap();
    let expected = (8.0 * c3 * 1e-4_f64).cbrt();
    assert!((e - expected).abs() < 1e-15, "{e} vs {expected}");
    let c14 = tuning::noise_constant_c3(1.0, 4.0).unwrap();
    let e = tuning::epsilon_star_disturbance(1.0, 4.0, 1e-3, 10.0).unwrap();
    let expected = (8.0 * c14 * 1e-4_f64 / 1.25).cbrt();
    assert!((e - expected).abs() < 1e-15, "{e} vs {expected}");
}

/// `B_min = m0·(kp·|e| + kd·|ė| + |r̈| + |x3|)`: `m0 = 2`, `kp = 4`, `kd = 2`, `e = 0.5`,
/// `ė = 0.25`, `r̈ = 1`, `x3 = 3`: `2·(2 + 0.5 + 1 + 3) = 13`, whatever the signs.
#[test]
fn min_bound_adds_every_term() {
    let gains = tuning::PdGains { kp: 4.0, kd: 2.0 };
    assert_eq!(tuning::min_bound(2.0, gains, 0.5, 0.25, 1.0, 3.0), Ok(13.0));
    assert_eq!(
        tuning::min_bound(2.0, gains, -0.5, -0.25, -1.0, -3.0),
        Ok(13.0)
    );
    // Each term alone.
    assert_eq!(tuning::min_bound(2.0, gains, 0.0, 0.0, 1.0, 0.0), Ok(2.0));
    assert_eq!(tuning::min_bound(2.0, gains, 0.0, 0.25, 0.0, 0.0), Ok(1.0));
}
