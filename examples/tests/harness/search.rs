//! The tuning protocol's search: it spends the budget it is given, stays in the box, finds
//! the minimum of smooth costs in two and eight dimensions, treats infeasible points as
//! worst, and is deterministic.

use perching_mission::study::search::{Bounds, minimise};

fn bowl(centre: &[f64]) -> impl Fn(&[f64]) -> f64 + '_ {
    move |p: &[f64]| {
        p.iter()
            .zip(centre)
            .map(|(x, c)| (x / c).ln().powi(2))
            .sum()
    }
}

fn batch(f: impl Fn(&[f64]) -> f64) -> impl FnMut(&[Vec<f64>]) -> Vec<f64> {
    move |points: &[Vec<f64>]| points.iter().map(|p| f(p)).collect()
}

#[test]
fn the_minimum_of_a_bowl_is_found_in_two_and_eight_dimensions() {
    let b2 = [Bounds { lo: 0.5, hi: 24.0 }; 2];
    let found = minimise(&b2, 48, batch(bowl(&[6.0, 1.2])));
    assert!(found.cost < 1e-3, "{found:?}");
    let centre = [2.0, 4.0, 1.5, 0.7, 1.0, 3.0, 0.3, 5.0];
    let b8 = [Bounds { lo: 0.125, hi: 8.0 }; 8];
    let start = bowl(&centre)(&[1.0; 8]);
    let found = minimise(&b8, 400, batch(bowl(&centre)));
    assert!(found.cost < 0.05 * start, "{} of {start}", found.cost);
}

#[test]
fn the_budget_is_spent_and_every_point_stays_in_the_box() {
    let bounds = [Bounds { lo: 0.5, hi: 24.0 }, Bounds { lo: 1.0, hi: 2.0 }];
    // The minimum lies outside the box: the search presses against the bounds.
    let found = minimise(&bounds, 40, batch(bowl(&[100.0, 0.01])));
    assert!(found.evaluations <= 40);
    assert_eq!(found.trail.len(), found.evaluations);
    for (p, _) in &found.trail {
        assert!(
            p[0] >= 0.5 * (1.0 - 1e-12) && p[0] <= 24.0 * (1.0 + 1e-12),
            "{p:?}"
        );
        assert!(
            p[1] >= 1.0 * (1.0 - 1e-12) && p[1] <= 2.0 * (1.0 + 1e-12),
            "{p:?}"
        );
    }
    assert!(
        (found.best[0] / 24.0 - 1.0).abs() < 1e-9,
        "{:?}",
        found.best
    );
    assert!((found.best[1] - 1.0).abs() < 1e-9, "{:?}", found.best);
    // The first point is the box's geometric centre.
    assert!((found.trail[0].0[0] - (0.5f64 * 24.0).sqrt()).abs() < 1e-9);
}

#[test]
fn infeasible_points_are_worst_and_a_feasible_region_is_found() {
    let bounds = [Bounds { lo: 0.5, hi: 24.0 }; 2];
    // Feasible only where ρ_p > 4; NaN counts as infeasible too.
    let cost = |p: &[f64]| {
        if p[0] > 4.0 {
            bowl(&[8.0, 2.0])(p)
        } else if p[1] > 10.0 {
            f64::NAN
        } else {
            f64::INFINITY
        }
    };
    let found = minimise(&bounds, 48, batch(cost));
    assert!(found.cost.is_finite() && found.best[0] > 4.0, "{found:?}");
    // Nothing feasible: the cost says so.
    let none = minimise(&bounds, 12, batch(|_: &[f64]| f64::INFINITY));
    assert_eq!(none.cost, f64::INFINITY);
    assert!(none.evaluations <= 12);
}

#[test]
fn the_same_cost_gives_the_same_points_in_the_same_order() {
    let bounds = [Bounds { lo: 0.5, hi: 24.0 }; 3];
    let f = bowl(&[3.0, 5.0, 1.0]);
    let a = minimise(&bounds, 30, batch(&f));
    let b = minimise(&bounds, 30, batch(&f));
    assert_eq!(a, b);
    // A budget of one evaluates the centre only; zero is taken as one.
    assert_eq!(minimise(&bounds, 1, batch(&f)).evaluations, 1);
    assert_eq!(minimise(&bounds, 0, batch(&f)).evaluations, 1);
    // No parameters: the empty point, evaluated once.
    let empty = minimise(&[], 10, batch(|_: &[f64]| 2.5));
    assert_eq!((empty.cost, empty.best.len()), (2.5, 0));
}
