//! What the replayed observers are measured against, and how: an acausal (zero-phase)
//! smoothed derivative, a causal finite difference, resampling onto the observers' grid, and
//! RMS, correlation and lag by cross-correlation.
//!
//! The smoothed derivative is a Savitzky–Golay fit on the log's own (not quite uniform)
//! sample times: at each grid time `t`, a quadratic in `s − t` fitted by least squares to
//! the samples `s` within `|s − t| ≤ W/2`, whose slope is the derivative and whose
//! curvature ×2 the second derivative. The window is symmetric about `t`, so the reference
//! has no phase lag (it uses the future: it is a reference, not an estimator).

/// A local quadratic fit: the value, the first and the second derivative at its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFit {
    /// The fitted value.
    pub value: f64,
    /// The fitted first derivative.
    pub rate: f64,
    /// The fitted second derivative.
    pub curvature: f64,
}

/// The least-squares quadratic through the samples `(t, y)` within `half_window` of `at`,
/// evaluated at `at`; `None` with fewer than four samples in the window or when they do
/// not span both sides of `at` (near the ends of the log, where no zero-phase fit exists).
#[must_use]
pub fn local_fit(t: &[f64], y: &[f64], at: f64, half_window: f64) -> Option<LocalFit> {
    let lo = t.partition_point(|&s| s < at - half_window);
    let hi = t.partition_point(|&s| s <= at + half_window);
    if hi < lo + 4 || t[lo] > at - 0.5 * half_window || t[hi - 1] < at + 0.5 * half_window {
        return None;
    }
    // Normal equations in the scaled time u = (s − at)/W (well conditioned): Σ u^(i+j) c_j = Σ u^i y.
    let mut m = [[0.0_f64; 3]; 3];
    let mut b = [0.0_f64; 3];
    for (&s, &v) in t[lo..hi].iter().zip(&y[lo..hi]) {
        let u = (s - at) / half_window;
        let powers = [1.0, u, u * u];
        for i in 0..3 {
            b[i] += powers[i] * v;
            for j in 0..3 {
                m[i][j] += powers[i] * powers[j];
            }
        }
    }
    let c = solve3(m, b)?;
    Some(LocalFit {
        value: c[0],
        rate: c[1] / half_window,
        curvature: 2.0 * c[2] / (half_window * half_window),
    })
}

/// The −3 dB frequency \[Hz\] of [`local_fit`]'s derivative over `±half_window`: on a dense
/// uniform grid its gain is `3(sin x − x cos x)/x³` with `x = ω·half_window`, `1/√2` at
/// `x ≈ 1.80`.
#[must_use]
pub fn cutoff(half_window: f64) -> f64 {
    1.80 / (2.0 * std::f64::consts::PI * half_window)
}

/// `m·x = b` by LU with partial pivoting; `None` when singular.
fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let m = nalgebra::Matrix3::from_fn(|i, j| m[i][j]);
    let x = m.lu().solve(&nalgebra::Vector3::from(b))?;
    x.iter().all(|v| v.is_finite()).then(|| [x[0], x[1], x[2]])
}

/// [`local_fit`] at every grid time (`NaN` where there is none).
#[must_use]
pub fn smoothed(t: &[f64], y: &[f64], grid: &[f64], half_window: f64) -> Vec<LocalFit> {
    let none = LocalFit {
        value: f64::NAN,
        rate: f64::NAN,
        curvature: f64::NAN,
    };
    grid.iter()
        .map(|&at| local_fit(t, y, at, half_window).unwrap_or(none))
        .collect()
}

/// The causal finite difference `(y_k − y_{k−1})/(t_k − t_{k−1})` at the measurement's own
/// samples, held on the grid until the next sample (`NaN` before the second sample).
#[must_use]
pub fn causal_difference(t: &[f64], y: &[f64], grid: &[f64]) -> Vec<f64> {
    grid.iter()
        .map(|&at| {
            let k = t.partition_point(|&s| s <= at);
            if k < 2 {
                f64::NAN
            } else {
                (y[k - 1] - y[k - 2]) / (t[k - 1] - t[k - 2])
            }
        })
        .collect()
}

/// The samples held on the grid: the latest sample at or before each grid time (`NaN`
/// before the first).
#[must_use]
pub fn hold<T: Copy>(t: &[f64], y: &[T], grid: &[f64]) -> Vec<Option<T>> {
    grid.iter()
        .map(|&at| {
            let k = t.partition_point(|&s| s <= at);
            (k > 0).then(|| y[k - 1])
        })
        .collect()
}

/// Linear interpolation onto the grid (`NaN` outside the samples).
#[must_use]
pub fn interpolate(t: &[f64], y: &[f64], grid: &[f64]) -> Vec<f64> {
    grid.iter()
        .map(|&at| {
            let k = t.partition_point(|&s| s <= at);
            if k == 0 || k == t.len() {
                return if k > 0 && t[k - 1] == at {
                    y[k - 1]
                } else {
                    f64::NAN
                };
            }
            let (t0, t1) = (t[k - 1], t[k]);
            y[k - 1] + (y[k] - y[k - 1]) * (at - t0) / (t1 - t0)
        })
        .collect()
}

/// The double integral of `y` over the samples `t` (trapezoidal, zero value and slope at the
/// first sample).
#[must_use]
pub fn double_integral(t: &[f64], y: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(t.len());
    let (mut rate, mut value) = (0.0, 0.0);
    for k in 0..t.len() {
        if k > 0 {
            let dt = t[k] - t[k - 1];
            let next = rate + 0.5 * (y[k] + y[k - 1]) * dt;
            value += 0.5 * (rate + next) * dt;
            rate = next;
        }
        out.push(value);
    }
    out
}

/// The pairs where both are finite.
fn pairs<'a>(a: &'a [f64], b: &'a [f64]) -> impl Iterator<Item = (f64, f64)> + 'a {
    a.iter()
        .zip(b)
        .map(|(&x, &y)| (x, y))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
}

/// The RMS of `a − b` over the indices where both are finite (`NaN` if none).
#[must_use]
pub fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    let (sum, n) = pairs(a, b).fold((0.0, 0usize), |(s, n), (x, y)| (s + (x - y).powi(2), n + 1));
    if n == 0 {
        f64::NAN
    } else {
        (sum / n as f64).sqrt()
    }
}

/// The RMS of the finite values (`NaN` if none).
#[must_use]
pub fn rms(a: &[f64]) -> f64 {
    let zeros = vec![0.0; a.len()];
    rms_difference(a, &zeros)
}

/// The mean of the finite values (`NaN` if none).
#[must_use]
pub fn mean(a: &[f64]) -> f64 {
    let (sum, n) = a
        .iter()
        .filter(|v| v.is_finite())
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

/// Pearson's correlation over the indices where both are finite (`NaN` with fewer than two
/// or a constant signal).
#[must_use]
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (mut n, mut sa, mut sb) = (0.0, 0.0, 0.0);
    for (x, y) in pairs(a, b) {
        n += 1.0;
        sa += x;
        sb += y;
    }
    if n < 2.0 {
        return f64::NAN;
    }
    let (ma, mb) = (sa / n, sb / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in pairs(a, b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa <= 0.0 || sbb <= 0.0 {
        return f64::NAN;
    }
    sab / (saa * sbb).sqrt()
}

/// The lag of a signal behind a reference, by cross-correlation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lag {
    /// The delay \[s\] that maximises the correlation of the delayed reference with the
    /// signal: positive when the signal lags (comes later than) the reference. Refined
    /// between grid steps by a parabola through the peak and its neighbours.
    pub seconds: f64,
    /// The correlation at the best whole-step delay.
    pub correlation: f64,
    /// The best delay is at the edge of the searched range (the lag is at least that).
    pub at_bound: bool,
}

/// The lag of `signal` behind `reference`, both on a uniform grid of step `step`, searched
/// over delays `|d| ≤ max_lag`. `None` when no delay leaves two finite pairs.
#[must_use]
pub fn lag(signal: &[f64], reference: &[f64], step: f64, max_lag: f64) -> Option<Lag> {
    let n = signal.len().min(reference.len());
    let max_shift = ((max_lag / step).round() as usize).min(n.saturating_sub(2));
    let corr_at = |shift: isize| -> f64 {
        // signal[k] against reference[k − shift].
        let (s, r) = if shift >= 0 {
            let d = shift.unsigned_abs();
            (&signal[d..n], &reference[..n - d])
        } else {
            let d = shift.unsigned_abs();
            (&signal[..n - d], &reference[d..n])
        };
        correlation(s, r)
    };
    let limit = max_shift as isize;
    let shifts: Vec<(isize, f64)> = (-limit..=limit)
        .map(|d| (d, corr_at(d)))
        .filter(|(_, c)| c.is_finite())
        .collect();
    let &(best, peak) = shifts.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    let at = |d: isize| shifts.iter().find(|(s, _)| *s == d).map(|p| p.1);
    let refine = match (at(best - 1), at(best + 1)) {
        (Some(left), Some(right)) => {
            let curvature = left - 2.0 * peak + right;
            if curvature < 0.0 {
                (0.5 * (left - right) / curvature).clamp(-0.5, 0.5)
            } else {
                0.0
            }
        }
        _ => 0.0,
    };
    Some(Lag {
        seconds: (best as f64 + refine) * step,
        correlation: peak,
        at_bound: best.abs() == limit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const OMEGA: f64 = 2.0 * std::f64::consts::PI * 0.8;

    /// A sinusoid sampled every `period` over 6 s, slightly irregularly.
    fn sampled(period: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..)
            .map(|k| k as f64 * period + 0.1 * period * (k as f64 * 1.7).sin())
            .take_while(|&t| t <= 6.0)
            .collect();
        let y = t.iter().map(|&s| (OMEGA * s).sin()).collect();
        (t, y)
    }

    fn grid(step: f64) -> Vec<f64> {
        (0..)
            .map(|k| k as f64 * step)
            .take_while(|&t| t <= 6.0)
            .collect()
    }

    #[test]
    fn the_smoothed_derivative_of_a_sinusoid_is_exact_to_the_window_and_has_no_lag() {
        let (t, y) = sampled(0.01);
        let g = grid(0.005);
        let fits = smoothed(&t, &y, &g, 0.06);
        let rate: Vec<f64> = fits.iter().map(|f| f.rate).collect();
        let truth: Vec<f64> = g.iter().map(|&s| OMEGA * (OMEGA * s).cos()).collect();
        let err = rms_difference(&rate, &truth);
        // A quadratic fit over ±W/2 attenuates by ≈ 1 − (ωW/2)²/10: 0.1 % here.
        assert!(err < 0.01 * OMEGA, "rms error {err}");
        let l = lag(&rate, &truth, 0.005, 0.1).expect("a lag");
        assert!(l.seconds.abs() < 0.5e-3, "lag {l:?}");
        let curvature: Vec<f64> = fits.iter().map(|f| f.curvature).collect();
        let truth2: Vec<f64> = g
            .iter()
            .map(|&s| -OMEGA * OMEGA * (OMEGA * s).sin())
            .collect();
        assert!(rms_difference(&curvature, &truth2) < 0.02 * OMEGA * OMEGA);
        // No fit near the ends, where the window is one-sided.
        assert!(fits[0].rate.is_nan() && fits[g.len() - 1].rate.is_nan());
    }

    #[test]
    fn the_stated_cutoff_halves_the_power_of_the_smoothed_derivative() {
        let half_window = 0.2;
        let omega = 2.0 * std::f64::consts::PI * cutoff(half_window);
        let t: Vec<f64> = grid(0.001);
        let y: Vec<f64> = t.iter().map(|&s| (omega * s).sin()).collect();
        let g: Vec<f64> = grid(0.005);
        let rate: Vec<f64> = smoothed(&t, &y, &g, half_window)
            .iter()
            .map(|f| f.rate)
            .collect();
        // The truth where the fit exists (not near the ends).
        let truth: Vec<f64> = g
            .iter()
            .zip(&rate)
            .map(|(&s, r)| {
                if r.is_finite() {
                    omega * (omega * s).cos()
                } else {
                    f64::NAN
                }
            })
            .collect();
        let gain = rms(&rate) / rms(&truth);
        assert!(
            (gain - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.02,
            "gain {gain}"
        );
    }

    #[test]
    fn a_causal_finite_difference_lags_by_half_a_sample() {
        let period = 0.02;
        let t: Vec<f64> = grid(period);
        let y: Vec<f64> = t.iter().map(|&s| (OMEGA * s).sin()).collect();
        // Evaluated at the samples themselves (no hold): the backward difference is the
        // derivative at the midpoint, half a sample earlier.
        let fd = causal_difference(&t, &y, &t);
        let truth: Vec<f64> = t.iter().map(|&s| OMEGA * (OMEGA * s).cos()).collect();
        let l = lag(&fd, &truth, period, 0.1).expect("a lag");
        assert!(
            (l.seconds - 0.5 * period).abs() < 0.1 * period,
            "lag {:?}, expected {}",
            l,
            0.5 * period
        );
        assert!(!l.at_bound && l.correlation > 0.99);
    }

    #[test]
    fn lag_finds_a_known_delay_and_its_sign() {
        let g = grid(0.005);
        let reference: Vec<f64> = g.iter().map(|&s| (OMEGA * s).sin()).collect();
        let delayed: Vec<f64> = g.iter().map(|&s| (OMEGA * (s - 0.0125)).sin()).collect();
        let l = lag(&delayed, &reference, 0.005, 0.1).expect("a lag");
        assert!((l.seconds - 0.0125).abs() < 0.5e-3, "{l:?}");
        let l = lag(&reference, &delayed, 0.005, 0.1).expect("a lag");
        assert!((l.seconds + 0.0125).abs() < 0.5e-3, "{l:?}");
        let l = lag(&delayed, &reference, 0.005, 0.005).expect("a lag");
        assert!(l.at_bound);
    }

    #[test]
    fn the_double_integral_of_a_constant_is_a_parabola() {
        let t: Vec<f64> = grid(0.01);
        let p = double_integral(&t, &vec![2.0; t.len()]);
        for (s, v) in t.iter().zip(&p) {
            assert!((v - s * s).abs() < 1e-9, "{s}: {v}");
        }
    }

    #[test]
    fn statistics_skip_missing_values() {
        let a = [1.0, f64::NAN, 3.0, 5.0];
        let b = [1.0, 2.0, f64::NAN, 7.0];
        assert!((rms_difference(&a, &b) - 2.0_f64.sqrt()).abs() < 1e-12);
        assert!((mean(&a) - 3.0).abs() < 1e-12);
        assert!((correlation(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.5]) - 1.0).abs() < 1e-2);
        assert!(correlation(&[1.0, 1.0], &[1.0, 2.0]).is_nan());
        let held = hold(&[1.0, 2.0], &[10.0, 20.0], &[0.5, 1.0, 1.5, 2.5]);
        assert_eq!(held, vec![None, Some(10.0), Some(10.0), Some(20.0)]);
        let lin = interpolate(&[1.0, 2.0], &[10.0, 20.0], &[0.5, 1.5, 2.0, 2.5]);
        assert!(lin[0].is_nan() && (lin[1] - 15.0).abs() < 1e-12 && lin[3].is_nan());
        assert!((lin[2] - 20.0).abs() < 1e-12);
    }
}
