//! Interval statistics for the Monte Carlo study harness: Wilson intervals, seeded percentile
//! bootstraps of the mean and median, exact `McNemar` with Newcombe's paired-difference interval,
//! and a paired bootstrap with the Wilcoxon signed-rank test.
//!
//! Every function is total: empty slices, NaN, infinities and n = 0 or 1 give a defined result
//! (NaN bounds for an undefined interval), never a panic. Non-finite inputs are skipped.
//! Bootstraps are bit-reproducible for a given seed and data (private `SplitMix64` generator).

use core::f64::consts::{FRAC_1_SQRT_2, FRAC_2_SQRT_PI, LN_2};
use core::fmt;

/// z of a two-sided 95 % normal interval.
pub const Z95: f64 = 1.959_963_984_540_054;
/// Bootstrap resamples per interval.
pub const RESAMPLES: usize = 2000;

/// Magnitude above which means are computed on values scaled by `SHRINK` (exact, a power of 2).
const BIG: f64 = 1e150;
/// 2^-600: scaled values are at most ~4.5e127, so sums of any realistic length cannot overflow.
const SHRINK: f64 = f64::from_bits((1023 - 600) << 52);
/// 2^600, the exact inverse of `SHRINK`.
const GROW: f64 = f64::from_bits((1023 + 600) << 52);

/// A point estimate with its 95 % interval over `n` observations. `lo`/`hi` are NaN when the
/// interval is undefined (n < 2 for a bootstrap; n = 0 for Wilson).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Point estimate (NaN when there are no observations).
    pub estimate: f64,
    /// Lower 95 % bound (NaN when undefined).
    pub lo: f64,
    /// Upper 95 % bound (NaN when undefined).
    pub hi: f64,
    /// Number of observations (or pairs) the interval is based on.
    pub n: usize,
}

impl Interval {
    const fn new(estimate: f64, lo: f64, hi: f64, n: usize) -> Self {
        Self {
            estimate,
            lo,
            hi,
            n,
        }
    }
    const fn undefined(estimate: f64, n: usize) -> Self {
        Self::new(estimate, f64::NAN, f64::NAN, n)
    }
    /// True when both bounds are finite.
    #[must_use]
    pub fn defined(&self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }
    /// True when the interval is defined and lies strictly on one side of zero.
    #[must_use]
    pub fn excludes_zero(&self) -> bool {
        self.defined() && (self.lo > 0.0 || self.hi < 0.0)
    }
    /// True when the interval is defined and inside `[-margin, margin]` (equivalence check).
    #[must_use]
    pub fn within(&self, margin: f64) -> bool {
        self.defined() && -margin <= self.lo && self.hi <= margin
    }
    /// Multiplies estimate and bounds by `k` (e.g. 100 for % display); `k < 0` swaps `lo`/`hi`.
    #[must_use]
    pub fn scaled(self, k: f64) -> Self {
        let (lo, hi) = (self.lo * k, self.hi * k);
        let (lo, hi) = if k < 0.0 { (hi, lo) } else { (lo, hi) };
        Self::new(self.estimate * k, lo, hi, self.n)
    }
}

/// `"{estimate} [{lo}, {hi}]"` with the formatter's precision applied to each number
/// (`format!("{:.2}", i)` gives `"4.46 [4.10, 4.91]"`); an undefined interval prints as
/// `"4.46 [—]"` and a NaN estimate as `"—"`.
impl fmt::Display for Interval {
    /// `estimate [lo, hi]`, each number with the formatter's precision; the whole padded to
    /// the formatter's width (so intervals line up in tables).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let num = |x: f64| match f.precision() {
            Some(p) => format!("{x:.p$}"),
            None => format!("{x}"),
        };
        let text = if self.estimate.is_nan() {
            "—".to_string()
        } else if !self.defined() {
            format!("{} [—]", num(self.estimate))
        } else {
            format!(
                "{} [{}, {}]",
                num(self.estimate),
                num(self.lo),
                num(self.hi)
            )
        };
        match f.width() {
            Some(w) => write!(f, "{text:>w$}"),
            None => f.write_str(&text),
        }
    }
}

/// Counts as `f64` (exact below 2^53, which any count in this harness is).
#[allow(clippy::cast_precision_loss)]
fn to_f64(n: usize) -> f64 {
    n as f64
}

/// Wilson score interval of `successes` out of `n` (estimate = successes/n):
/// `(p + z²/2n ± z·sqrt(p(1−p)/n + z²/4n²)) / (1 + z²/n)` with z = [`Z95`], clamped to [0, 1]
/// (exactly 0 / 1 when successes = 0 / n). `successes > n` is treated as `n`.
/// `n = 0` gives NaN estimate and bounds.
#[must_use]
pub fn wilson(successes: usize, n: usize) -> Interval {
    if n == 0 {
        return Interval::undefined(f64::NAN, 0);
    }
    let s = successes.min(n);
    let (nf, z2) = (to_f64(n), Z95 * Z95);
    let p = to_f64(s) / nf;
    let denom = 1.0 + z2 / nf;
    let centre = (p + z2 / (2.0 * nf)) / denom;
    let half = Z95 / denom * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    let lo = if s == 0 { 0.0 } else { centre - half };
    let hi = if s == n { 1.0 } else { centre + half };
    Interval::new(p, lo.max(0.0), hi.min(1.0), n)
}

/// `SplitMix64` (Steele, Lea & Flood 2014): small, fast, fully deterministic.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Index in `0..n` by multiply-high (bias ≤ n/2^64, negligible); 0 when n = 0.
    fn below(&mut self, n: usize) -> usize {
        usize::try_from((u128::from(self.next_u64()) * n as u128) >> 64).unwrap_or(0)
    }
}

/// Plain mean (sum / n); NaN for an empty slice.
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / to_f64(v.len())
}

/// Sample median (mean of the middle two for even n, as `a/2 + b/2` so it cannot overflow);
/// reorders `v`; NaN for an empty slice.
fn median_in_place(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let odd = v.len() % 2 == 1;
    let (lower, upper, _) = v.select_nth_unstable_by(v.len() / 2, f64::total_cmp);
    let upper = *upper;
    if odd {
        upper
    } else {
        let below = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        below * 0.5 + upper * 0.5
    }
}

/// Hyndman–Fan type 7 quantile of sorted data: `h = q(N−1)`, linear interpolation between
/// order statistics ⌊h⌋ and ⌊h⌋+1 (0-based). NaN for empty input.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn quantile7(sorted: &[f64], prob: f64) -> f64 {
    let h = prob * to_f64(sorted.len().saturating_sub(1));
    let i = h.floor() as usize; // h ∈ [0, N−1], so the cast is exact
    match (sorted.get(i), sorted.get(i + 1)) {
        (Some(&below), Some(&above)) => below + (h - h.floor()) * (above - below),
        (Some(&below), None) => below,
        _ => f64::NAN,
    }
}

/// Percentile bootstrap: [`RESAMPLES`] resamples with replacement of `values` (indices from
/// `SplitMix64(seed)`), `stat` of each, sorted, then the 2.5 % and 97.5 % type-7 quantiles.
fn bootstrap(values: &[f64], seed: u64, stat: fn(&mut [f64]) -> f64) -> (f64, f64) {
    let mut rng = SplitMix64(seed);
    let mut buf = vec![0.0; values.len()];
    let mut stats = Vec::with_capacity(RESAMPLES);
    for _ in 0..RESAMPLES {
        for slot in &mut buf {
            let i = rng.below(values.len());
            *slot = values.get(i).copied().unwrap_or(f64::NAN);
        }
        stats.push(stat(&mut buf));
    }
    stats.sort_by(f64::total_cmp);
    (quantile7(&stats, 0.025), quantile7(&stats, 0.975))
}

/// (scale, inverse scale) for the mean: (2^-600, 2^600) when some |value| > `BIG`, else (1, 1).
fn scaling(big: bool) -> (f64, f64) {
    if big { (SHRINK, GROW) } else { (1.0, 1.0) }
}

/// Mean and bootstrap interval of already-scaled values; `back` undoes the scaling.
fn mean_interval(scaled: &[f64], back: f64, seed: u64) -> Interval {
    let estimate = mean(scaled) * back;
    if scaled.len() < 2 {
        return Interval::undefined(estimate, scaled.len());
    }
    let (lo, hi) = bootstrap(scaled, seed, |v| mean(v));
    Interval::new(estimate, lo * back, hi * back, scaled.len())
}

/// Percentile bootstrap ([`RESAMPLES`] resamples, deterministic generator seeded by `seed`) of
/// the mean of the finite values; estimate = the plain mean of the finite values; n = number of
/// finite values. Bounds are the 2.5 % / 97.5 % type-7 quantiles of the resampled means.
/// If some |value| > 1e150 every value is first multiplied by 2^-600 (exact for |x| ≥ 2^-422;
/// smaller values then underflow, which is invisible next to a 1e150) and the results by 2^600,
/// so finite inputs (even ±1.7e308) give finite results. n < 2: NaN bounds.
#[must_use]
pub fn bootstrap_mean(values: &[f64], seed: u64) -> Interval {
    let finite: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let (s, back) = scaling(finite.iter().any(|x| x.abs() > BIG));
    let scaled: Vec<f64> = finite.iter().map(|x| x * s).collect();
    mean_interval(&scaled, back, seed)
}

/// The same as [`bootstrap_mean`] for the median (estimate = sample median of the finite values,
/// mean of the middle two for even n). Cannot overflow. n < 2: NaN bounds.
#[must_use]
pub fn bootstrap_median(values: &[f64], seed: u64) -> Interval {
    let mut finite: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = finite.len();
    if n < 2 {
        return Interval::undefined(median_in_place(&mut finite), n);
    }
    let (lo, hi) = bootstrap(&finite, seed, median_in_place);
    Interval::new(median_in_place(&mut finite), lo, hi, n)
}

/// Paired success of two families flown on the same seeds (`a[i]` and `b[i]` are the same seed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedSuccess {
    /// Pairs where both families succeeded.
    pub both: usize,
    /// Pairs where only family `a` succeeded (`McNemar`'s b).
    pub a_only: usize,
    /// Pairs where only family `b` succeeded (`McNemar`'s c).
    pub b_only: usize,
    /// Pairs where neither succeeded.
    pub neither: usize,
    /// `rate_a − rate_b` with Newcombe's (1998) method-10 interval; n = number of pairs.
    pub difference: Interval,
    /// Exact two-sided `McNemar` p-value.
    pub p_value: f64,
}

/// Paired success table of `a` and `b` (pairs up to the shorter slice; element i of both must
/// come from the same seed). p-value: exact `McNemar`, `min(1, 2·P[X ≤ min(b, c)])` with
/// X ~ Bin(b + c, ½), p = 1 when b + c = 0. Difference: `rate_a − rate_b` with Newcombe's (1998,
/// Stat. Med. 17:2635) method 10: with Wilson limits (l₁,u₁) for `rate_a` = p₁ and (l₂,u₂) for
/// `rate_b` = p₂, `lo = d − sqrt((p₁−l₁)² − 2φ(p₁−l₁)(u₂−p₂) + (u₂−p₂)²)` and
/// `hi = d + sqrt((p₂−l₂)² − 2φ(p₂−l₂)(u₁−p₁) + (u₁−p₁)²)`, where φ = C/√((e+f)(g+h)(e+g)(f+h)),
/// C = B − n/2 if B > n/2, 0 if 0 ≤ B ≤ n/2, B if B < 0, B = eh − fg (e = both, f = `a_only`,
/// g = `b_only`, h = neither), and φ = 0 when any margin is zero. No pairs: NaN interval, p = 1.
#[must_use]
pub fn mcnemar(a: &[bool], b: &[bool]) -> PairedSuccess {
    let (mut both, mut a_only, mut b_only, mut neither) = (0, 0, 0, 0);
    for pair in a.iter().zip(b) {
        match pair {
            (true, true) => both += 1,
            (true, false) => a_only += 1,
            (false, true) => b_only += 1,
            (false, false) => neither += 1,
        }
    }
    PairedSuccess {
        both,
        a_only,
        b_only,
        neither,
        difference: newcombe_paired(both, a_only, b_only, neither),
        p_value: binomial_half_two_sided(a_only, b_only),
    }
}

#[allow(clippy::many_single_char_names)] // Newcombe's notation
fn newcombe_paired(e: usize, f: usize, g: usize, h: usize) -> Interval {
    let n = e + f + g + h;
    if n == 0 {
        return Interval::undefined(f64::NAN, 0);
    }
    let (wa, wb) = (wilson(e + f, n), wilson(e + g, n));
    let (p1, p2) = (wa.estimate, wb.estimate);
    let d = p1 - p2;
    let margins = (to_f64(e + f) * to_f64(g + h)).sqrt() * (to_f64(e + g) * to_f64(f + h)).sqrt();
    let b = to_f64(e) * to_f64(h) - to_f64(f) * to_f64(g);
    let half_n = to_f64(n) / 2.0;
    let c = if b > half_n { b - half_n } else { b.min(0.0) };
    let phi = if margins > 0.0 { c / margins } else { 0.0 };
    let (dl1, du1, dl2, du2) = (p1 - wa.lo, wa.hi - p1, p2 - wb.lo, wb.hi - p2);
    let lo = d - hybrid(dl1, du2, phi);
    let hi = d + hybrid(dl2, du1, phi);
    Interval::new(d, lo.max(-1.0), hi.min(1.0), n)
}

/// `sqrt(x² − 2φxy + y²)`, the square-and-add distance with correlation φ.
fn hybrid(x: f64, y: f64, phi: f64) -> f64 {
    (x * x - 2.0 * phi * x * y + y * y).max(0.0).sqrt()
}

/// `min(1, 2·P[X ≤ min(b,c)])`, X ~ Bin(b+c, ½): the largest term C(m,k)/2^m in log space, the
/// smaller ones by the ratio C(m,i−1)/C(m,i) = i/(m−i+1), so large m neither overflows nor
/// underflows prematurely.
fn binomial_half_two_sided(b: usize, c: usize) -> f64 {
    let (m, k) = (b.saturating_add(c), b.min(c));
    if 2 * k >= m {
        return 1.0; // also m = 0
    }
    let mut ln_top = -to_f64(m) * LN_2;
    for j in 1..=k {
        ln_top += (to_f64(m - k + j) / to_f64(j)).ln();
    }
    let (mut term, mut sum) = (1.0, 1.0);
    for i in (1..=k).rev() {
        term *= to_f64(i) / to_f64(m - i + 1);
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    (2.0 * ln_top.exp() * sum).min(1.0)
}

/// Paired comparison of a continuous figure (`a[i]`, `b[i]` from the same seed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedDifference {
    /// Mean of a − b with a paired percentile bootstrap interval; n = number of usable pairs.
    pub difference: Interval,
    /// Two-sided Wilcoxon signed-rank p-value (1 when no non-zero differences).
    pub p_value: f64,
}

/// Over the pairs (up to the shorter slice; `a[i]` and `b[i]` must come from the same seed) where
/// both values are finite: the mean of a − b with a percentile bootstrap that resamples whole
/// pairs (as [`bootstrap_mean`]: same seeding, type-7 percentiles, 2^-600 scaling when some
/// |value| > 1e150; the estimate or a bound is infinite only if that mean difference itself
/// exceeds `f64::MAX`), and the two-sided Wilcoxon signed-rank p-value of the differences: zeros
/// dropped, average ranks of |d| for ties; with n ≤ 25 and no ties the exact null distribution,
/// `min(1, 2·P[T ≤ min(T⁺, T⁻)])`; otherwise the normal approximation with
/// var = n(n+1)(2n+1)/24 − Σ(t³−t)/48 and continuity correction (as R / scipy `correction=True`).
#[must_use]
pub fn paired_difference(a: &[f64], b: &[f64], seed: u64) -> PairedDifference {
    let pairs: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(&x, &y)| (x, y))
        .collect();
    let big = pairs.iter().any(|(x, y)| x.abs() > BIG || y.abs() > BIG);
    let (s, back) = scaling(big);
    let d: Vec<f64> = pairs.iter().map(|(x, y)| x * s - y * s).collect();
    PairedDifference {
        difference: mean_interval(&d, back, seed),
        p_value: signed_rank_p(&d),
    }
}

/// Two-sided Wilcoxon signed-rank p-value of differences `d` (see [`paired_difference`]).
fn signed_rank_p(d: &[f64]) -> f64 {
    let mut nz: Vec<f64> = d
        .iter()
        .copied()
        .filter(|x| *x != 0.0 && !x.is_nan())
        .collect();
    nz.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
    let n = nz.len();
    if n == 0 {
        return 1.0;
    }
    // Rank sum of the positive differences, with average ranks over runs of equal |d|.
    let (mut w_plus, mut tie_term, mut i) = (0.0, 0.0, 0usize);
    while let Some(first) = nz.get(i).map(|x| x.abs()) {
        let run = nz.get(i..).map_or(1, |r| {
            r.iter()
                .take_while(|x| x.abs().total_cmp(&first).is_eq())
                .count()
        });
        let run = run.max(1);
        let positives = nz
            .get(i..i + run)
            .map_or(0, |r| r.iter().filter(|x| **x > 0.0).count());
        w_plus += to_f64(positives) * (to_f64(i + 1) + to_f64(i + run)) / 2.0; // ranks i+1..=i+run
        let t = to_f64(run);
        tie_term += t * t * t - t;
        i += run;
    }
    if tie_term == 0.0 && n <= 25 {
        // No ties: ranks are the integers 1..=n.
        let ranks = nz.iter().enumerate().filter(|(_, x)| **x > 0.0);
        let w: usize = ranks.map(|(r, _)| r + 1).sum();
        return signed_rank_exact(n, w.min(n * (n + 1) / 2 - w));
    }
    let nf = to_f64(n);
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_term / 48.0;
    let diff = w_plus - nf * (nf + 1.0) / 4.0;
    if diff == 0.0 {
        return 1.0;
    }
    let z = (diff.abs() - 0.5).abs() / var.sqrt();
    erfc(z * FRAC_1_SQRT_2).min(1.0)
}

/// Exact `min(1, 2·P[T ≤ t])` for the signed-rank statistic of n untied ranks (subset-sum counts).
fn signed_rank_exact(n: usize, t: usize) -> f64 {
    let max = n * (n + 1) / 2;
    let mut counts = vec![0.0_f64; max + 1];
    if let Some(c) = counts.first_mut() {
        *c = 1.0;
    }
    for k in 1..=n {
        for s in (k..=max).rev() {
            let add = counts.get(s - k).copied().unwrap_or(0.0);
            if let Some(c) = counts.get_mut(s) {
                *c += add;
            }
        }
    }
    let total: f64 = counts.iter().sum();
    (2.0 * counts.iter().take(t + 1).sum::<f64>() / total).min(1.0)
}

/// Complementary error function, relative error ~1e-15: the positive series
/// erf x = (2/√π)e^{−x²}Σ 2ⁿx^{2n+1}/(2n+1)!! below 1, else Laplace's continued fraction
/// (300 terms).
fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    let x2 = x * x;
    if x < 1.0 {
        let (mut term, mut sum) = (x, x);
        for k in 1..300_u32 {
            term *= 2.0 * x2 / f64::from(2 * k + 1);
            sum += term;
            if term < sum * 1e-17 {
                break;
            }
        }
        1.0 - FRAC_2_SQRT_PI * (-x2).exp() * sum
    } else {
        let mut t = x;
        for k in (1..=300_u32).rev() {
            t = x + f64::from(k) * 0.5 / t;
        }
        FRAC_2_SQRT_PI * 0.5 * (-x2).exp() / t
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // bit-exact results are part of the contract
mod tests {
    // Reference values: `tests/data/stats_reference.py` (Python stdlib; scipy/statsmodels are not installed)
    // unless a published source is named.
    use super::*;

    fn close(got: f64, want: f64, tol: f64) {
        assert!((got - want).abs() <= tol, "got {got}, want {want}");
    }

    fn bounds(i: Interval, lo: f64, hi: f64, tol: f64) {
        close(i.lo, lo, tol);
        close(i.hi, hi, tol);
    }

    /// `mcnemar` on slices realising the table (both, a only, b only, neither).
    #[allow(clippy::many_single_char_names)]
    fn table(e: usize, f: usize, g: usize, h: usize) -> PairedSuccess {
        let a: Vec<bool> = (0..e + f + g + h).map(|i| i < e + f).collect();
        let b: Vec<bool> = (0..e + f + g + h)
            .map(|i| i < e || (e + f..e + f + g).contains(&i))
            .collect();
        mcnemar(&a, &b)
    }

    #[test]
    fn wilson_reference_values() {
        // Published: Newcombe (1998a, Stat. Med. 17:857, method 3), 4 dp.
        bounds(wilson(81, 263), 0.2553, 0.3662, 5e-5);
        bounds(wilson(15, 148), 0.0624, 0.1605, 5e-5);
        bounds(wilson(0, 20), 0.0, 0.1611, 5e-5);
        bounds(wilson(1, 29), 0.0061, 0.1718, 5e-5);
        bounds(
            wilson(29, 40),
            0.571_650_441_937_894_3,
            0.838_919_837_523_326_7,
            1e-13,
        );
        bounds(wilson(0, 10), 0.0, 0.277_532_799_862_889_2, 1e-13);
        bounds(wilson(10, 10), 0.722_467_200_137_110_9, 1.0, 1e-13);
        bounds(wilson(1, 1), 0.206_549_314_377_237_45, 1.0, 1e-13);
        assert!(!wilson(0, 0).defined() && wilson(0, 0).estimate.is_nan());
        assert_eq!(wilson(7, 5).estimate, 1.0);
    }

    #[test]
    fn mcnemar_and_newcombe_reference_tables() {
        // Cavo et al. 2012 (59, 6, 16, 80): -0.0621 (-0.1186 to -0.0046) as printed in
        // ocbe-uio/contingencytables tests/testthat/test-ch8.R (Fagerland, Lydersen & Laake
        // 2017, ch. 8); exact McNemar p = 2·110056/2^22 (book: 0.052).
        let cavo = table(59, 6, 16, 80);
        assert_eq!(
            (cavo.both, cavo.a_only, cavo.b_only, cavo.neither),
            (59, 6, 16, 80)
        );
        close(cavo.difference.estimate, -0.0621, 5e-5);
        bounds(cavo.difference, -0.1186, -0.0046, 5e-5);
        bounds(
            cavo.difference,
            -0.118_621_195_638_71,
            -0.004_625_113_933_050_054,
            1e-13,
        );
        close(cavo.p_value, 0.052_478_790_283_203_125, 1e-14);
        // Bentur et al. 2009 (1, 1, 7, 12).
        let bentur = table(1, 1, 7, 12);
        bounds(
            bentur.difference,
            -0.506_920_226_686_141,
            -0.025_559_124_164_86,
            1e-13,
        );
        close(bentur.p_value, 0.070_312_5, 1e-15); // 2·(1 + 8)/2^8
        for (b, c, p) in [
            (6, 1, 0.125),
            (0, 5, 0.0625),
            (3, 3, 1.0),
            (120, 80, 0.005_685_155_996_750_305_5),
        ] {
            close(table(0, b, c, 0).p_value, p, 1e-12 * p);
        }
        assert_eq!(table(0, 0, 5000, 0).p_value, 0.0); // 2^-4999 underflows
    }

    #[test]
    fn mcnemar_identical_and_degenerate() {
        let a: Vec<bool> = (0..10).map(|i| i % 2 == 0).collect();
        let same = mcnemar(&a, &a);
        assert_eq!((same.difference.estimate, same.p_value), (0.0, 1.0));
        assert!(same.difference.defined() && !same.difference.excludes_zero());
        bounds(
            same.difference,
            -0.166_593_157_081_222_63,
            0.166_593_157_081_222_63,
            1e-13,
        );
        let all = mcnemar(&[true; 10], &[true; 12]); // zero margins: phi = 0
        assert_eq!((all.both, all.difference.n), (10, 10));
        bounds(
            all.difference,
            -0.277_532_799_862_889_15,
            0.277_532_799_862_889_15,
            1e-13,
        );
        let empty = mcnemar(&[], &[true]);
        assert!(!empty.difference.defined() && empty.difference.estimate.is_nan());
        assert_eq!(empty.p_value, 1.0);
    }

    #[test]
    fn wilcoxon_reference_values() {
        // Darwin's Zea mays differences: exact p = 0.041259765625 (scipy.stats.wilcoxon docs
        // example; stats_reference.py brute force over all 2^15 sign patterns).
        let d = [
            6.0, 8.0, 14.0, 16.0, 23.0, 24.0, 28.0, 29.0, 41.0, -48.0, 49.0, 56.0, 60.0, -67.0,
            75.0,
        ];
        let r = paired_difference(&d, &[0.0; 15], 1);
        assert_eq!(r.p_value, 0.041_259_765_625);
        close(r.difference.estimate, 314.0 / 15.0, 1e-12);
        // Ties and a zero: normal approximation with tie and continuity corrections.
        let t = [
            1.5, -0.5, 2.0, 2.0, -2.0, 3.0, 0.0, 0.5, 4.0, 1.5, -1.0, 2.5,
        ];
        close(
            paired_difference(&t, &[0.0; 12], 1).p_value,
            0.061_111_558_675_362_82,
            1e-12,
        );
        let big: Vec<f64> = (0..40)
            .map(|i| f64::from((i * 37) % 29 - 9) * 0.25 + 0.1 * f64::from(i % 3))
            .collect();
        close(
            paired_difference(&big, &[0.0; 40], 1).p_value,
            0.000_918_424_255_425_214_4,
            1e-14,
        );
        assert_eq!(paired_difference(&[1.0, 2.0], &[1.0, 2.0], 1).p_value, 1.0);
        // erfc against Python's math.erfc.
        for (x, want) in [
            (0.5, 0.479_500_122_186_953_5),
            (1.9, 0.007_209_570_764_742_532_5),
            (4.0, 1.541_725_790_028_002e-8),
            (8.0, 1.122_429_717_298_292_8e-29),
        ] {
            close(erfc(x), want, 1e-14 * want);
        }
    }

    #[test]
    fn generator_and_bootstrap_match_independent_port() {
        // SplitMix64 reference outputs for seed 1234567 (Vigna's splitmix64.c).
        let mut rng = SplitMix64(1_234_567);
        let want = [
            6_457_827_717_110_365_317,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
        ];
        assert!(want.iter().all(|w| rng.next_u64() == *w));
        // stats_reference.py re-implements generator, resampling and type-7 percentiles.
        let v = [3.1, 4.1, 5.9, 2.6, 5.3, 5.8, 9.7, 9.3, 2.3, 8.4, 6.2, 6.4];
        bounds(
            bootstrap_mean(&v, 42),
            4.433_125_000_000_001,
            7.091_666_666_666_668,
            1e-12,
        );
        bounds(bootstrap_median(&v, 42), 3.6, 7.4, 1e-12);
        assert_eq!(bootstrap_median(&v, 42).estimate, 5.85);
    }

    #[test]
    fn bootstrap_properties() {
        let data: Vec<f64> = (0..200_u32)
            .map(|i| f64::from((i * 7919) % 101) / 10.0)
            .collect();
        let small = bootstrap_mean(data.get(..20).unwrap_or(&[]), 3);
        let large = bootstrap_mean(&data, 3);
        for i in [small, large, bootstrap_median(&data, 3)] {
            assert!(i.defined() && i.lo <= i.estimate && i.estimate <= i.hi);
        }
        assert!(large.hi - large.lo < small.hi - small.lo);
        assert_eq!(bootstrap_mean(&data, 9), bootstrap_mean(&data, 9));
        assert_eq!(bootstrap_median(&data, 9), bootstrap_median(&data, 9));
        assert_ne!(bootstrap_mean(&data, 9), bootstrap_mean(&data, 10));
        let p = paired_difference(&data, &[1.0; 200], 4);
        assert_eq!(p, paired_difference(&data, &[1.0; 200], 4));
        // Resampling pairs is resampling a − b.
        close(p.difference.lo, bootstrap_mean(&data, 4).lo - 1.0, 1e-12);
    }

    #[test]
    fn non_finite_empty_and_single() {
        let m = bootstrap_mean(&[f64::NAN, 2.0, f64::INFINITY, 4.0, f64::NEG_INFINITY], 1);
        assert_eq!((m.n, m.estimate, m.defined()), (2, 3.0, true));
        for i in [bootstrap_mean(&[], 1), bootstrap_median(&[f64::NAN], 1)] {
            assert!(!i.defined() && i.estimate.is_nan() && i.n == 0);
        }
        let one = bootstrap_median(&[7.0, f64::NAN], 1);
        assert_eq!((one.estimate, one.n, one.defined()), (7.0, 1, false));
        let huge = bootstrap_mean(&[1e300, 1.7e308, -1e300, 1.7e308], 1);
        assert!(huge.defined());
        close(huge.estimate, 0.85e308, 1e293);
        let hp = paired_difference(&[1.7e308, 1e308, f64::NAN], &[-1e306, 1.0], 1);
        assert!(hp.difference.defined() && hp.difference.n == 2);
        let e = paired_difference(&[], &[1.0], 1);
        assert!(!e.difference.defined() && e.p_value == 1.0);
        assert_eq!(
            paired_difference(&[3.0], &[1.0], 1).difference.estimate,
            2.0
        );
    }

    #[test]
    fn interval_helpers_and_display() {
        let i = Interval::new(4.4567, 4.1, 4.912, 9);
        assert_eq!(format!("{i:.2}"), "4.46 [4.10, 4.91]");
        assert_eq!(format!("{}", Interval::new(1.5, 1.0, 2.0, 3)), "1.5 [1, 2]");
        assert_eq!(format!("{:.2}", Interval::undefined(4.4567, 1)), "4.46 [—]");
        assert_eq!(format!("{:.2}", wilson(0, 0)), "—");
        let s = Interval::new(0.5, 0.25, 0.75, 5).scaled(-4.0);
        assert_eq!((s.lo, s.hi, s.estimate), (-3.0, -1.0, -2.0));
        assert!(s.excludes_zero() && s.within(3.0) && !s.within(2.9));
        assert!(!Interval::undefined(0.0, 0).within(f64::INFINITY));
        assert!(!Interval::undefined(1.0, 1).excludes_zero());
    }
}
