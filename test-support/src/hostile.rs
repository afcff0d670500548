//! The hostile-value generator.

use crate::SplitMix64;

/// One hostile `f64`, aimed at an entry point whose stated range is `|v| ≤ limit`, for a
/// scalar whose largest finite value is `max` (`f64::from(f32::MAX)` or `f64::MAX`; convert
/// the result to the scalar under test). Each of the 20 kinds is equally likely:
///
/// NaN, +∞, −∞, ±`max`, ±`max`/2, ±`f64::MAX`, ±1e307, ±1e300, ±1e39 (overflows in `f32`
/// only), ±1e38, ±1e30, ±`limit` (at the range: accepted), ±`limit`·(1 + 10⁻⁶) (just beyond:
/// refused), ±`limit`·u (anywhere inside), an `f64` subnormal (0 in `f32`), ±1e-40 (subnormal
/// in `f32`), −0.0, +0.0, and a log-uniform magnitude in 1e-320 … 1e308.
pub fn hostile(rng: &mut SplitMix64, limit: f64, max: f64) -> f64 {
    let sign = rng.sign();
    match rng.below(20) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => sign * max,
        4 => sign * max * 0.5,
        5 => sign * f64::MAX,
        6 => sign * 1e307,
        7 => sign * 1e300,
        8 => sign * 1e39,
        9 => sign * 1e38,
        10 => sign * 1e30,
        11 => sign * limit,
        12 => sign * limit * (1.0 + 1e-6),
        13 => sign * limit * rng.unit(),
        14 => sign * 5e-324 * (1 + rng.below(1000)) as f64,
        15 => sign * 1e-40,
        16 => -0.0,
        17 => 0.0,
        _ => sign * 10f64.powf(-320.0 + 628.0 * rng.unit()),
    }
}

/// A good value `good·u` (`u` uniform in `[-1, 1)`) or, with probability ½, a [`hostile`]
/// one aimed at the range `good`.
pub fn mixed(rng: &mut SplitMix64, good: f64, max: f64) -> f64 {
    if rng.next_u64() & 1 == 0 {
        good * rng.symmetric()
    } else {
        hostile(rng, good, max)
    }
}
