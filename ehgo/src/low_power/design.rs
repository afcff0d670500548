//! The matched-pole gain design of one channel of the [`LowPowerEhgo`](super::LowPowerEhgo).

use nalgebra::Matrix4;
use num_traits::Float;

use crate::Error;
use crate::discretization::{expm1, period_and_step};

/// The discrete gains `[L11, L12, L21, L22]` of one channel of the
/// [`LowPowerEhgo`](super::LowPowerEhgo): the poles of the sampled error system sit at
/// `e^(hσ_i/ε)`, `σ_i` the roots of the continuous error polynomial (the matched-pole rule of
/// the standard EHGO's discrete design).
///
/// In `w = z − 1` the error matrix has the polynomial
/// `w⁴ + (L11+L21)w³ + (L11L21 + hL12)w² + hL12(L21 + hL22/2)·w + h²L12L22`; matching it to
/// `e^(hΛ/ε) − I`'s leaves one cubic in `L11`, solved by Newton from the continuous value
/// `h·k11/ε` (for the binomial gains the cubic is monotone, so the root is unique). Where
/// Newton does not reach a root with `hL12 > 0` (it can cycle on a flat stretch of the
/// cubic), the cubic's real roots are taken in closed form and the one with `hL12 > 0`
/// nearest `h·k11/ε` is used. Every such root places the poles alike; with three to choose
/// from, they differ in how the gain is shared between the two blocks. As
/// `h → 0`, `L → h·[k11/ε, k12/ε², k21/ε, k22/ε²]`, the Euler gains.
///
/// # Errors
/// [`Error::NotHurwitz`] for `gains`, [`Error::NonPositive`] / [`Error::NonFinite`] for
/// `epsilon` or `sample_period`, [`Error::NonFinite`] when no real design exists.
pub fn low_power_gains(
    gains: [f64; 4],
    epsilon: f64,
    sample_period: f64,
) -> Result<[f64; 4], Error> {
    if !gains.iter().all(|g| g.is_finite()) {
        return Err(Error::NonFinite("gains"));
    }
    let [k11, k12, k21, k22] = gains;
    if !gains.iter().all(|&g| g > 0.0) {
        return Err(Error::NotHurwitz("gains"));
    }
    let (c3, c2, c1, c0) = (k11 + k21, k11 * k21 + k12, k12 * k21, k12 * k22);
    if !(c3 * c2 > c1 && c3 * c2 * c1 > c1 * c1 + c3 * c3 * c0) {
        return Err(Error::NotHurwitz("gains"));
    }
    let (h, x) = period_and_step(epsilon, sample_period)?;
    let e = companion_expm1([c3, c2, c1, c0], x);
    let [d3, d2, d1, d0] = characteristic_4(&e);
    let target = d1 - d0 / 2.0;
    let continuous = x * k11;
    // Newton first: every design it solves keeps its gains to the last bit. Where it does
    // not reach an admissible root (it can cycle on a flat stretch of the cubic), the
    // cubic's real roots in closed form, the admissible one nearest the continuous value.
    let u = newton_root(d3, d2, target, continuous)
        .filter(|&u| admissible(d3, d2, u))
        .or_else(|| nearest_root(d3, d2, target, continuous))
        .ok_or(Error::NonFinite("discrete gains"))?;
    let l21 = d3 - u;
    let hl12 = d2 - u * l21;
    let out = [u, hl12 / h, l21, d0 / (h * hl12)];
    if out.iter().all(|g| g.is_finite()) {
        Ok(out)
    } else {
        Err(Error::NonFinite("discrete gains"))
    }
}

/// The cubic in `L11` that the matching leaves: `(d2 − d3·u + u²)(d3 − u) − target`, whose
/// first factor is `h·L12` and second `L21`.
fn matching_cubic(d3: f64, d2: f64, target: f64, u: f64) -> f64 {
    (d2 - d3 * u + u * u) * (d3 - u) - target
}

/// Whether a root gives a design: `h·L12 = d2 − u(d3 − u) > 0`.
fn admissible(d3: f64, d2: f64, u: f64) -> bool {
    d2 - u * (d3 - u) > 0.0
}

/// Newton's iteration on [`matching_cubic`] from `start`; the root if it converges to one
/// that leaves a residual below `10⁻⁹` of the cubic's scale, else `None`.
fn newton_root(d3: f64, d2: f64, target: f64, start: f64) -> Option<f64> {
    let f = |u: f64| matching_cubic(d3, d2, target, u);
    let df = |u: f64| (2.0 * u - d3) * (d3 - u) - (d2 - d3 * u + u * u);
    let mut u = start;
    for _ in 0..200 {
        let step = f(u) / df(u);
        if !step.is_finite() {
            break;
        }
        u -= step;
        if step.abs() <= 1e-15 * u.abs().max(1e-300) {
            break;
        }
    }
    is_root(d3, d2, target, u).then_some(u)
}

/// `u` is finite and leaves a residual of [`matching_cubic`] below `10⁻⁹` of the cubic's scale.
fn is_root(d3: f64, d2: f64, target: f64, u: f64) -> bool {
    let scale = (d3.abs() * d3.abs() * d3.abs())
        .max(target.abs())
        .max(1e-300);
    u.is_finite() && matching_cubic(d3, d2, target, u).abs() <= 1e-9 * scale
}

/// The admissible real root of [`matching_cubic`] nearest `guess`, or `None`: the roots in
/// closed form, of `u³ + a·u² + b·u + c` with `a = −2d3`, `b = d3² + d2`,
/// `c = target − d2·d3`, through `u = t − a/3` and `t³ + p·t + q = 0` (three real roots by
/// Viète's cosines where `4p³ + 27q² < 0`, else the one real root by Cardano, and the double
/// root `−∛(−q/2)` where the discriminant is zero; a candidate that leaves a residual is no root).
fn nearest_root(d3: f64, d2: f64, target: f64, guess: f64) -> Option<f64> {
    let (a, b, c) = (-2.0 * d3, d3 * d3 + d2, target - d2 * d3);
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let shift = -a / 3.0;
    let mut roots = [f64::NAN; 3];
    if 4.0 * p * p * p + 27.0 * q * q < 0.0 {
        // p < 0 here.
        let radius = 2.0 * Float::sqrt(-p / 3.0);
        let cosine = (3.0 * q / (p * radius)).clamp(-1.0, 1.0);
        let angle = Float::acos(cosine) / 3.0;
        for (k, root) in roots.iter_mut().enumerate() {
            let turn = 2.0 * core::f64::consts::PI * k as f64 / 3.0;
            *root = shift + radius * Float::cos(angle - turn);
        }
    } else {
        let centre = -q / 2.0;
        let spread = Float::sqrt(q * q / 4.0 + p * p * p / 27.0);
        roots[0] = shift + Float::cbrt(centre + spread) + Float::cbrt(centre - spread);
        // Where the discriminant is zero the other two roots meet at −∛(−q/2). Rounding
        // leaves such a cubic's discriminant a few ulps either side of zero, so the double
        // root is a candidate on this side too; where the discriminant really is positive it
        // is no root, and the residual test drops it.
        roots[1] = shift - Float::cbrt(centre);
    }
    roots
        .into_iter()
        .filter(|&r| is_root(d3, d2, target, r) && admissible(d3, d2, r))
        .min_by(|x, y| (x - guess).abs().total_cmp(&(y - guess).abs()))
}

/// `det(wI − E) = w⁴ + d3 w³ + d2 w² + d1 w + d0` by Faddeev–LeVerrier.
fn characteristic_4(e: &Matrix4<f64>) -> [f64; 4] {
    let mut m = Matrix4::identity();
    let mut c = [0.0; 4];
    for (k, ck) in c.iter_mut().enumerate() {
        let em = e * m;
        *ck = -em.trace() / (k + 1) as f64;
        m = em + Matrix4::identity() * *ck;
    }
    c
}

/// `e^(xΛ) − I` for the companion matrix `Λ` of `s⁴ + c3 s³ + c2 s² + c1 s + c0`
/// (`c = [c3, c2, c1, c0]`).
fn companion_expm1(c: [f64; 4], x: f64) -> Matrix4<f64> {
    let [c3, c2, c1, c0] = c;
    #[rustfmt::skip]
    let companion = Matrix4::new(
        -c3, -c2, -c1, -c0,
        1.0, 0.0, 0.0, 0.0,
        0.0, 1.0, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.0,
    );
    expm1(&(companion * x), 16)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn near(found: Option<f64>, want: f64) -> bool {
        found.is_some_and(|r| (r - want).abs() <= 1e-12 * want.abs().max(1.0))
    }

    /// Cubics with known roots `r`: `d3 = Σr/2`, `d2 = Σrᵢrⱼ − d3²`, `target = d2·d3 − Πr`
    /// (dyadic, so exact). `(1, 1.5, 2)` has `h·L12 = 0.1875, 0.3125, 0.9375` at its roots,
    /// all admissible; `(1, 2, 5)` has −2, −3 and 6, so only 5 is.
    #[test]
    fn the_nearest_admissible_root_in_closed_form() {
        for (guess, want) in [
            (-5.0, 1.0),
            (1.2, 1.0),
            (1.3, 1.5),
            (1.7, 1.5),
            (1.8, 2.0),
            (9.0, 2.0),
        ] {
            assert!(
                near(nearest_root(2.25, 1.4375, 0.234_375, guess), want),
                "guess {guess}"
            );
        }
        for guess in [-3.0, 1.0, 2.0, 4.0, 9.0] {
            assert!(
                near(nearest_root(4.0, 1.0, -6.0, guess), 5.0),
                "guess {guess}"
            );
        }
        // One real root (Cardano): (u² − u + 1)(1 − u) = 0 at u = 1, where h·L12 = 1.
        assert!(near(nearest_root(1.0, 1.0, 0.0, 7.0), 1.0));
        assert!(near(nearest_root(1.0, 1.0, 0.0, -7.0), 1.0));
        // A triple root, −(u − 2)³ (`p = q = 0` exactly): Cardano's branch, where Viète's
        // would divide 0 by 0. h·L12 = 1 there.
        assert_eq!(nearest_root(3.0, 3.0, 1.0, 0.0), Some(2.0));
        // Double roots: roots 1 and 2 (twice), and 0.25 and 1.5 (twice), all admissible. The
        // rounded discriminants are 5·10⁻¹⁶ and 4·10⁻¹⁶, not 0, so this is Cardano's branch,
        // whose formula gives only the simple root.
        let double = [
            (2.5, 1.75, 0.375, 2.0, 1.0),
            (1.625, 0.359_375, 0.021_484_375, 1.5, 0.25),
        ];
        for (d3, d2, target, twice, once) in double {
            let (a, b) = (-2.0 * d3, d3 * d3 + d2);
            let p = b - a * a / 3.0;
            let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + target - d2 * d3;
            assert!(4.0 * p * p * p + 27.0 * q * q > 0.0);
            for guess in [twice + 0.2, twice * 10.0] {
                assert!(near(nearest_root(d3, d2, target, guess), twice), "{guess}");
            }
            assert!(near(nearest_root(d3, d2, target, once - 0.1), once));
        }
        // Where the discriminant is clearly positive the double-root formula is no root (it
        // leaves a residual), and Cardano's one real root is the answer from any side.
        assert!(near(nearest_root(1.0, 1.0, 0.0, 0.3), 1.0));
    }

    /// `d3, d2, target` of a design: the polynomial of `e^(hΛ/ε) − I`.
    fn matching(gains: [f64; 4], x: f64) -> (f64, f64, f64, f64) {
        let [k11, k12, k21, k22] = gains;
        let (c3, c2, c1, c0) = (k11 + k21, k11 * k21 + k12, k12 * k21, k12 * k22);
        let [d3, d2, d1, d0] = characteristic_4(&companion_expm1([c3, c2, c1, c0], x));
        (d3, d2, d1, d0)
    }

    /// The gains solve the matching: in `w = z − 1`, `L11 + L21 = d3`,
    /// `L11·L21 + hL12 = d2`, `hL12(L21 + hL22/2) = d1` and `h²L12L22 = d0`.
    fn assert_matches(gains: [f64; 4], epsilon: f64, h: f64) {
        let (d3, d2, d1, d0) = matching(gains, h / epsilon);
        let [l11, l12, l21, l22] = low_power_gains(gains, epsilon, h).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-12);
        assert!(close(l11 + l21, d3), "{gains:?}");
        assert!(close(l11 * l21 + h * l12, d2), "{gains:?}");
        assert!(close(h * l12 * (l21 + h * l22 / 2.0), d1), "{gains:?}");
        assert!(close(h * h * l12 * l22, d0), "{gains:?}");
        assert!(l12 > 0.0 && l22 > 0.0, "{gains:?}");
    }

    /// Two designs whose cubic has a flat stretch where Newton from the continuous value
    /// cycles (found by a scan in Python; each has one real root). Both have a real design,
    /// which the closed form finds where Newton would stall.
    const CYCLING: [([f64; 4], f64); 2] = [
        (
            [
                2.675_573_027_318_917_8,
                0.605_783_204_521_440_9,
                7.244_184_811_887_791,
                11.390_966_295_853_449,
            ],
            0.449_089_789_842_838_54,
        ),
        (
            [
                10.718_419_508_293_456,
                13.537_945_858_054_478,
                1.523_855_624_907_471_7,
                0.087_530_555_524_063_89,
            ],
            0.017_817_219_415_854_776,
        ),
    ];

    #[test]
    fn designs_newton_cycles_on_are_found_in_closed_form() {
        for (gains, x) in CYCLING {
            let (d3, d2, d1, d0) = matching(gains, x);
            assert_eq!(
                newton_root(d3, d2, d1 - d0 / 2.0, x * gains[0]),
                None,
                "{gains:?}"
            );
            assert_matches(gains, 1.0, x);
        }
    }

    /// Where Newton converges, to the root the closed form finds, its root is the design's
    /// to the last bit (the closed form is not used).
    #[test]
    fn newton_solves_the_usual_designs() {
        for gains in [[2.0, 2.0, 2.0, 0.5], [5.0, 10.0, 5.0, 2.4]] {
            for x in [1e-3, 0.04, 0.5] {
                let (d3, d2, d1, d0) = matching(gains, x);
                let target = d1 - d0 / 2.0;
                let newton = newton_root(d3, d2, target, x * gains[0]);
                assert!(newton.is_some(), "{gains:?} at {x}");
                let closed = nearest_root(d3, d2, target, x * gains[0]);
                let (n, c) = (newton.unwrap(), closed.unwrap());
                assert!(
                    (n - c).abs() <= 1e-9 * n.abs(),
                    "{gains:?} at {x}: {n} against {c}"
                );
                assert_eq!(
                    low_power_gains(gains, 1.0, x).unwrap()[0].to_bits(),
                    n.to_bits()
                );
                assert_matches(gains, 1.0, x);
            }
        }
    }

    /// The residual test is relative to the cubic's scale `max(|d3|³, |target|)`: at `d3 = 4`
    /// (scale 64) a residual of `10⁻⁸` is a root, where a scale of `|d3|` would refuse it.
    #[test]
    fn a_root_is_judged_against_the_cube_of_d3() {
        let (d3, d2, target, u) = (4.0, 0.0, 1e-8, 0.0);
        assert_eq!(matching_cubic(d3, d2, target, u), -1e-8);
        assert!(is_root(d3, d2, target, u));
        // Beyond 10⁻⁹ of the scale it is not.
        assert!(!is_root(d3, d2, 1e-7, u));
    }
}
