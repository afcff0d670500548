//! Fitting the pull-test data: a split log-normal F(d) (the spec's phenomenological shape for
//! bench data, [`perch_model::SplitLogNormal`]) by least squares, and the diameters where a
//! curve crosses a force level.

use perch_model::{GripCapacity, SplitLogNormal};

use crate::error::{Error, Result};

/// Least-squares fit of the split log-normal F_p·exp(−ln²(d/d*)/(2σ²)) to `points` (diameter
/// \[m\], force \[N\]): Nelder–Mead on (ln F_p, ln d*, ln σ_L, ln σ_R), started from the largest
/// point. Zero forces (a specimen the strips did not grip) count as data. Deterministic.
///
/// # Errors
/// Fewer than four points with a positive force, or a fit that does not give a valid curve.
pub fn split_log_normal(points: &[(f64, f64)]) -> Result<SplitLogNormal<f64>> {
    let usable: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|&(d, f)| d > 0.0 && f >= 0.0 && d.is_finite() && f.is_finite())
        .collect();
    let gripped = usable.iter().filter(|p| p.1 > 0.0).count();
    if gripped < 4 {
        return Err(Error::Study(format!(
            "a split log-normal needs at least 4 points with a positive force, got {gripped}"
        )));
    }
    let &(d_peak, f_peak) = usable
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| Error::Study("no points to fit".into()))?;
    let cost = |x: &[f64; 4]| -> f64 {
        let (fp, dp, sl, sr) = (x[0].exp(), x[1].exp(), x[2].exp(), x[3].exp());
        usable
            .iter()
            .map(|&(d, f)| {
                let l = (d / dp).ln();
                let s = if d < dp { sl } else { sr };
                let model = fp * (-(l * l) / (2.0 * s * s)).exp();
                (model - f).powi(2)
            })
            .sum()
    };
    let start = [f_peak.ln(), d_peak.ln(), 0.3_f64.ln(), 0.6_f64.ln()];
    let best = nelder_mead(&cost, start, 0.2, 4000);
    let [fp, dp, sl, sr] = best.map(f64::exp);
    SplitLogNormal::new(fp, dp, sl, sr).map_err(|e| Error::model("split log-normal fit", e))
}

/// Root-mean-square residual of `curve` over `points` (diameter \[m\], force \[N\]) \[N\]:
/// √(Σ (F(d) − f)² / n); 0 for no points.
#[must_use]
pub fn rms_residual(curve: &dyn GripCapacity<f64>, points: &[(f64, f64)]) -> f64 {
    if points.is_empty() {
        return 0.0;
    }
    let sum: f64 = points
        .iter()
        .map(|&(d, f)| (curve.capacity(d) - f).powi(2))
        .sum();
    (sum / points.len() as f64).sqrt()
}

/// Nelder–Mead minimisation of `f` from `start` with an initial simplex of edge `step`.
fn nelder_mead(
    f: &dyn Fn(&[f64; 4]) -> f64,
    start: [f64; 4],
    step: f64,
    iterations: usize,
) -> [f64; 4] {
    let mut simplex: Vec<([f64; 4], f64)> = (0..5)
        .map(|i| {
            let mut x = start;
            if i > 0 {
                x[i - 1] += step;
            }
            (x, f(&x))
        })
        .collect();
    let combine = |a: &[f64; 4], b: &[f64; 4], t: f64| -> [f64; 4] {
        let mut out = [0.0; 4];
        for k in 0..4 {
            out[k] = a[k] + t * (b[k] - a[k]);
        }
        out
    };
    for _ in 0..iterations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if (simplex[4].1 - simplex[0].1).abs() <= 1e-12 * (1.0 + simplex[0].1.abs()) {
            break;
        }
        let mut centroid = [0.0; 4];
        for (x, _) in &simplex[..4] {
            for k in 0..4 {
                centroid[k] += x[k] / 4.0;
            }
        }
        let worst = simplex[4];
        let reflected = combine(&centroid, &worst.0, -1.0);
        let fr = f(&reflected);
        if fr < simplex[0].1 {
            let expanded = combine(&centroid, &worst.0, -2.0);
            let fe = f(&expanded);
            simplex[4] = if fe < fr {
                (expanded, fe)
            } else {
                (reflected, fr)
            };
        } else if fr < simplex[3].1 {
            simplex[4] = (reflected, fr);
        } else {
            let contracted = combine(&centroid, &worst.0, 0.5);
            let fc = f(&contracted);
            if fc < worst.1 {
                simplex[4] = (contracted, fc);
            } else {
                let best = simplex[0].0;
                for entry in simplex.iter_mut().skip(1) {
                    let x = combine(&best, &entry.0, 0.5);
                    *entry = (x, f(&x));
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0].0
}

/// The diameters \[m\] where `curve` crosses `level` below and above its peak at `peak_diameter`,
/// searched within `[lo, hi]` by bisection: `None` when the peak is not above the level or a
/// side does not cross inside the interval.
#[must_use]
pub fn crossings(
    curve: &dyn GripCapacity<f64>,
    peak_diameter: f64,
    level: f64,
    lo: f64,
    hi: f64,
) -> Option<(f64, f64)> {
    if curve.capacity(peak_diameter) <= level {
        return None;
    }
    let bisect = |mut below: f64, mut above: f64| -> f64 {
        // `below` has F < level, `above` F > level.
        for _ in 0..100 {
            let mid = 0.5 * (below + above);
            if curve.capacity(mid) > level {
                above = mid;
            } else {
                below = mid;
            }
        }
        0.5 * (below + above)
    };
    let left = (curve.capacity(lo) < level).then(|| bisect(lo, peak_diameter))?;
    let right = (curve.capacity(hi) < level).then(|| bisect(hi, peak_diameter))?;
    Some((left, right))
}

/// Where the piecewise-linear curve through `points` (sorted by diameter) crosses `level`:
/// the first upward and the last downward crossing, linearly interpolated.
#[must_use]
pub fn crossings_piecewise(points: &[(f64, f64)], level: f64) -> Option<(f64, f64)> {
    let cross = |a: (f64, f64), b: (f64, f64)| a.0 + (b.0 - a.0) * (level - a.1) / (b.1 - a.1);
    let left = points
        .windows(2)
        .find(|w| w[0].1 < level && w[1].1 >= level)
        .map(|w| cross(w[0], w[1]))?;
    let right = points
        .windows(2)
        .rev()
        .find(|w| w[0].1 >= level && w[1].1 < level)
        .map(|w| cross(w[0], w[1]))?;
    Some((left, right))
}

/// Number of interior local maxima of `values`: a rise followed by a fall (a plateau between them
/// counts once); a monotonic sequence has none.
#[must_use]
pub fn local_maxima(values: &[f64]) -> usize {
    let mut count = 0;
    let mut rising = false;
    for w in values.windows(2) {
        if w[1] > w[0] {
            rising = true;
        } else if w[1] < w[0] {
            if rising {
                count += 1;
            }
            rising = false;
        }
    }
    count
}
