//! The tuning protocol's one derivative-free search, the same for every family: a quarter of
//! the budget explores the box (its centre, then a Halton sequence), the rest refines the best
//! point found with Nelder–Mead; everything in the logarithm of the parameters (they are
//! ratios and gain multiples, positive, meaningful by factors), every point projected into the
//! box. Deterministic: the same cost gives the same points in the same order.
//!
//! ```
//! use perching_mission::study::search::{Bounds, minimise};
//! let bounds = [Bounds { lo: 0.1, hi: 10.0 }; 2];
//! // (x − 2)² + (y − 0.5)² in the logarithm: least at (2, 0.5).
//! let cost = |p: &[f64]| (p[0] / 2.0).ln().powi(2) + (p[1] / 0.5).ln().powi(2);
//! let found = minimise(&bounds, 60, |points| points.iter().map(|p| cost(p)).collect());
//! assert!((found.best[0] - 2.0).abs() < 0.05 && (found.best[1] - 0.5).abs() < 0.02);
//! assert!(found.evaluations <= 60);
//! ```

/// The range one parameter is searched over, `0 < lo ≤ hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest value.
    pub lo: f64,
    /// Largest value.
    pub hi: f64,
}

/// What a search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// The point of least cost (the first such point when several tie).
    pub best: Vec<f64>,
    /// Its cost.
    pub cost: f64,
    /// Points evaluated (the budget, unless the simplex collapsed first).
    pub evaluations: usize,
    /// Every point evaluated with its cost, in order.
    pub trail: Vec<(Vec<f64>, f64)>,
}

/// The first `n` primes, the Halton bases of `n` dimensions.
fn primes(n: usize) -> Vec<u64> {
    let mut out = Vec::new();
    let mut k = 2u64;
    while out.len() < n {
        if out.iter().all(|p| !k.is_multiple_of(*p)) {
            out.push(k);
        }
        k += 1;
    }
    out
}

/// The radical inverse of `i` in `base`, in [0, 1).
fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let (mut value, mut scale) = (0.0, 1.0 / base as f64);
    while i > 0 {
        value += (i % base) as f64 * scale;
        i /= base;
        scale /= base as f64;
    }
    value
}

struct Search<F> {
    lo: Vec<f64>,
    hi: Vec<f64>,
    cost: F,
    budget: usize,
    trail: Vec<(Vec<f64>, f64)>,
}

impl<F: FnMut(&[Vec<f64>]) -> Vec<f64>> Search<F> {
    fn project(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .zip(self.lo.iter().zip(&self.hi))
            .map(|(x, (lo, hi))| x.clamp(*lo, *hi))
            .collect()
    }

    fn left(&self) -> usize {
        self.budget - self.trail.len()
    }

    /// Costs of points given in log space (projected first), as many as the budget allows.
    fn evaluate(&mut self, points: Vec<Vec<f64>>) -> Vec<(Vec<f64>, f64)> {
        let points: Vec<Vec<f64>> = points
            .into_iter()
            .take(self.left())
            .map(|u| self.project(&u))
            .collect();
        if points.is_empty() {
            return Vec::new();
        }
        let values: Vec<Vec<f64>> = points
            .iter()
            .map(|u| u.iter().map(|x| x.exp()).collect())
            .collect();
        let costs = (self.cost)(&values);
        let out: Vec<(Vec<f64>, f64)> = points
            .into_iter()
            .zip(costs.into_iter().chain(std::iter::repeat(f64::INFINITY)))
            .map(|(u, c)| (u, if c.is_nan() { f64::INFINITY } else { c }))
            .collect();
        self.trail.extend(out.iter().cloned());
        out
    }
}

fn by_cost(a: &(Vec<f64>, f64), b: &(Vec<f64>, f64)) -> std::cmp::Ordering {
    a.1.total_cmp(&b.1)
}

/// Minimises `cost` over the box `bounds` with `budget` evaluations. `cost` is handed a batch
/// of points (each a parameter vector in the parameters' own units) and returns one cost per
/// point (NaN and infinity mean infeasible); batches let the caller evaluate in parallel.
///
/// The exploration evaluates `max(budget / 4, 1)` points in one batch: the box's geometric
/// centre, then the Halton sequence (bases 2, 3, 5, …, from index 1) mapped onto the log box.
/// Nelder–Mead (reflection 1, expansion 2, contraction ½, shrink ½) then starts from the best
/// of them with a simplex of one eighth of each log range per axis.
///
/// # Panics
/// Never for `bounds` with `0 < lo ≤ hi`; other bounds are clamped into that shape.
pub fn minimise<F>(bounds: &[Bounds], budget: usize, cost: F) -> Found
where
    F: FnMut(&[Vec<f64>]) -> Vec<f64>,
{
    let lo: Vec<f64> = bounds
        .iter()
        .map(|b| b.lo.max(f64::MIN_POSITIVE).ln())
        .collect();
    let hi: Vec<f64> = bounds
        .iter()
        .zip(&lo)
        .map(|(b, l)| b.hi.ln().max(*l))
        .collect();
    let d = bounds.len();
    let mut search = Search {
        lo: lo.clone(),
        hi: hi.clone(),
        cost,
        budget: budget.max(1),
        trail: Vec::new(),
    };
    let explore = (search.budget / 4).max(1);
    let bases = primes(d);
    let start: Vec<Vec<f64>> = (0..explore as u64)
        .map(|i| {
            (0..d)
                .map(|k| {
                    let t = if i == 0 {
                        0.5
                    } else {
                        radical_inverse(i, bases[k])
                    };
                    lo[k] + t * (hi[k] - lo[k])
                })
                .collect()
        })
        .collect();
    let explored = search.evaluate(start);
    let mut best = explored
        .iter()
        .min_by(|a, b| by_cost(a, b))
        .cloned()
        .unwrap_or((lo.clone(), f64::INFINITY));
    // The simplex: the best point and one step along each axis (backwards at the upper bound).
    let mut simplex = vec![best.clone()];
    let steps: Vec<Vec<f64>> = (0..d)
        .map(|k| {
            let mut u = best.0.clone();
            let step = (hi[k] - lo[k]) / 8.0;
            u[k] = if u[k] + step <= hi[k] {
                u[k] + step
            } else {
                u[k] - step
            };
            u
        })
        .collect();
    simplex.extend(search.evaluate(steps));
    while search.left() > 0 && simplex.len() == d + 1 && d > 0 {
        simplex.sort_by(by_cost);
        let n = d as f64;
        let centroid: Vec<f64> = (0..d)
            .map(|k| simplex[..d].iter().map(|v| v.0[k]).sum::<f64>() / n)
            .collect();
        let worst = simplex[d].clone();
        let toward = |t: f64| -> Vec<f64> {
            centroid
                .iter()
                .zip(&worst.0)
                .map(|(c, w)| c + t * (c - w))
                .collect()
        };
        let Some(reflected) = search.evaluate(vec![toward(1.0)]).pop() else {
            break;
        };
        if reflected.1 < simplex[0].1 {
            let expanded = search.evaluate(vec![toward(2.0)]).pop();
            simplex[d] = match expanded {
                Some(e) if e.1 < reflected.1 => e,
                _ => reflected,
            };
        } else if reflected.1 < simplex[d - 1].1 {
            simplex[d] = reflected;
        } else {
            let t = if reflected.1 < worst.1 { 0.5 } else { -0.5 };
            let Some(contracted) = search.evaluate(vec![toward(t)]).pop() else {
                break;
            };
            if contracted.1 < worst.1.min(reflected.1) {
                simplex[d] = contracted;
            } else {
                let keep = simplex[0].0.clone();
                let shrunk: Vec<Vec<f64>> = simplex[1..]
                    .iter()
                    .map(|v| {
                        v.0.iter()
                            .zip(&keep)
                            .map(|(x, b)| b + 0.5 * (x - b))
                            .collect()
                    })
                    .collect();
                let evaluated = search.evaluate(shrunk);
                if evaluated.len() < d {
                    break;
                }
                simplex.truncate(1);
                simplex.extend(evaluated);
            }
        }
        // A collapsed simplex has nothing left to learn.
        let spread = (0..d)
            .map(|k| {
                let (a, b) = simplex
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |m, v| {
                        (m.0.min(v.0[k]), m.1.max(v.0[k]))
                    });
                b - a
            })
            .fold(0.0, f64::max);
        if spread < 1e-6 {
            break;
        }
    }
    for entry in &search.trail {
        if entry.1 < best.1 {
            best = entry.clone();
        }
    }
    let trail: Vec<(Vec<f64>, f64)> = search
        .trail
        .iter()
        .map(|(u, c)| (u.iter().map(|x| x.exp()).collect(), *c))
        .collect();
    Found {
        best: best.0.iter().map(|x| x.exp()).collect(),
        cost: best.1,
        evaluations: trail.len(),
        trail,
    }
}
