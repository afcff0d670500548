//! Randomised scenarios of the sweep: whatever happens, never a non-finite trace, never a
//! crash, always on the ground at the end (perched-then-landed, or aborted-then-landed).

use perching_mission::study::sweep::scenario_for;
use perching_mission::{Family, Scenario};

use crate::{assert_finite, assert_landed_safely, fly};

fn check(seed: u64, scenario: &Scenario) {
    for family in Family::ALL {
        let label = format!("sweep seed {seed}");
        let r = fly(family, scenario);
        assert_finite(&r, &label);
        assert_landed_safely(&r, &label);
        // Either the whole sequence, or an abort with its reason.
        assert!(
            r.outcome.success != r.outcome.abort.is_some(),
            "{label} {family}: {:?}",
            r.outcome
        );
        if r.outcome.success {
            assert!(r.metrics.perched_s > 0.0, "{label} {family}");
        }
    }
}

#[test]
fn random_scenarios_end_on_the_ground_with_finite_traces() {
    for seed in 1..=3 {
        check(seed, &scenario_for(seed));
    }
}

/// Seeds that exercise the sequence's hard paths: seed 40 (the PID needs three attempts and
/// still has time to land within the 70 s horizon), seeds 44 and 82 (the grip slips within
/// milliseconds of contact, in `Settle`: the sequence aborts and lands instead of hovering
/// under the bar), seed 8 (+15 % mass on a 77 mm
/// perch: the weight exceeds F(d) and the grip slips as the rotors wind down).
#[test]
fn regression_seeds_end_on_the_ground() {
    for seed in [8, 40, 44, 82] {
        check(seed, &scenario_for(seed));
    }
}
