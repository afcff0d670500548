//! The studies: the cost and the summary they share, the conditions they fly, each study's
//! report from made-up outcomes, and each study's outcome on a grid of one point (a study
//! point must be the mission flown directly) or of missions that fail at once.

use std::sync::OnceLock;

use perching_mission::flight::{LoopRatios, Tuning};
use perching_mission::mission;
use perching_mission::scenario::{RotorLoss, Scenario};
use perching_mission::stats::Interval;
use perching_mission::study::{
    self, Cell, Conditions, Evaluated, FAULTS, FaultCell, ParetoPoint, Sample, Seeds, Settle,
    Summary, Tuned, cost, mean,
};
use perching_mission::{Error, Family};

fn sample(seed: u64, success: bool, cause: &'static str, position: f64) -> Sample {
    Sample {
        seed,
        success,
        cause,
        gust_error_cm: position,
        position_error_cm: position,
        impact_error_deg: 0.5,
        quiet_error_deg: 0.25,
        contact_error_deg: 1.5,
        rejection_error_deg: 1.0,
        first_attempt: success,
        tilt_noise_deg: 0.1,
        command_noise: 0.2,
        saturated_s: 0.0,
    }
}

#[test]
fn the_cost_adds_the_weighted_noise_and_impact_response_and_a_failure_is_infinite() {
    let s = sample(1, true, "perched", 3.0);
    let expected = 3.0 + study::NOISE_WEIGHT * 0.1 + study::IMPACT_WEIGHT * 1.0;
    crate::close(cost(&s), expected, 1e-12, "cost");
    assert_eq!(cost(&sample(1, false, "missed", 3.0)), f64::INFINITY);
    let no_contact = Sample {
        rejection_error_deg: f64::NAN,
        ..s
    };
    assert_eq!(
        cost(&no_contact),
        f64::INFINITY,
        "a success without a contact is not a success"
    );
}

#[test]
fn the_mean_skips_what_is_not_finite() {
    crate::close(
        mean([1.0, f64::NAN, 3.0, f64::INFINITY].into_iter()),
        2.0,
        0.0,
        "mean",
    );
    assert!(mean(std::iter::empty()).is_nan());
    assert!(mean([f64::NAN].into_iter()).is_nan());
}

#[test]
fn a_summary_counts_successes_and_names_the_most_frequent_failure() {
    let samples = [
        sample(1, true, "perched", 2.0),
        sample(2, false, "slipped", 4.0),
        sample(3, false, "missed", 6.0),
        sample(4, false, "slipped", 8.0),
    ];
    let s = Summary::of(&samples);
    assert_eq!(s.missions, 4);
    crate::close(s.success.estimate, 0.25, 0.0, "success rate");
    assert!(s.success.lo > 0.0 && s.success.hi < 1.0, "{}", s.success);
    crate::close(s.first_attempt.estimate, 0.25, 0.0, "first attempt");
    assert_eq!(s.main_failure, Some("slipped"));
    assert_eq!(s.cost, f64::INFINITY);
    crate::close(s.gust_error_cm.estimate, 5.0, 1e-12, "gust");
    assert!(s.gust_error_cm.lo < 5.0 && s.gust_error_cm.hi > 5.0);
    assert_eq!(s.gust_error_cm.n, 4);
    // A tie goes to the cause first in the alphabet.
    let tie = Summary::of(&[
        sample(1, false, "tilt", 1.0),
        sample(2, false, "crashed", 1.0),
    ]);
    assert_eq!(tie.main_failure, Some("crashed"));
    let all_good = Summary::of(&[
        sample(1, true, "perched", 2.0),
        sample(2, true, "perched", 4.0),
    ]);
    assert_eq!(all_good.main_failure, None);
    crate::close(all_good.cost, 3.0 + 2.0 * 0.1 + 2.0, 1e-12, "mean cost");
}

#[test]
fn conditions_replace_the_seed_only() {
    let mut base = Scenario::nominal(0);
    base.fan_speed = 3.0;
    base.perch_diameter = 0.07;
    let c = Conditions { base: base.clone() };
    let s = c.scenario(205);
    assert_eq!(s.seed, 205);
    assert_eq!(Scenario { seed: 0, ..s }, base);
    assert_eq!(Conditions::default().scenario(9), Scenario::nominal(9));
}

#[test]
fn the_pareto_ratios_are_geometric_from_one_to_twelve() {
    for n in [2, 5, 12] {
        let r = study::pareto_ratios(n);
        assert_eq!(r.len(), n);
        assert_eq!(r[0], 1.0);
        assert_eq!(r[n - 1], 12.0);
        assert!(r.windows(2).all(|w| w[0] < w[1]), "{r:?}");
    }
    // Fewer than two points is two.
    assert_eq!(study::pareto_ratios(0), vec![1.0, 12.0]);
    let r = study::pareto_ratios(3);
    crate::close(r[1], 3.46, 0.0, "√12, rounded to hundredths");
}

#[test]
fn the_predicted_limits_follow_the_cascaded_ratios() {
    let tuning = Tuning::default().with_ratios(Family::CascadedEhgo, LoopRatios::both(3.0));
    let text = study::limits(&tuning);
    // ρ = 3: ε_p = 1/6 s, β2 = 1 − e^(−0.06) → m0/m < 34.3; ε_a = 1/36 s, β2 = 1 − e^(−0.072).
    let bp = 1.0 - (-0.06_f64).exp();
    let ba = 1.0 - (-0.072_f64).exp();
    assert!(
        text.contains(&format!("β2 = {bp:.4} → m0/m < {:.1}", 2.0 / bp)),
        "{text}"
    );
    assert!(
        text.contains(&format!("β2 = {ba:.4} → M0/M < {:.1}", 2.0 / ba)),
        "{text}"
    );
    let faster = Tuning::default().with_ratios(Family::CascadedEhgo, LoopRatios::both(6.0));
    assert_ne!(study::limits(&faster), text);
}

fn exactly(x: f64) -> Interval {
    Interval {
        estimate: x,
        lo: x,
        hi: x,
        n: 4,
    }
}

fn summary_of(rate: f64, gust: f64, noise: f64) -> Summary {
    Summary {
        tilt_noise_deg: exactly(noise),
        gust_error_cm: exactly(gust),
        success: exactly(rate),
        ..Summary::of(&[sample(1, true, "perched", gust)])
    }
}

/// A Pareto point flown on seeds 201–204: gust error `gust + wobble[k]` and tilt noise
/// `noise` on seed `201 + k`, every mission a success when `rate` is 1 (else the first fails).
fn pareto_point(
    family: Family,
    rho: f64,
    rate: f64,
    gust: f64,
    noise: f64,
    wobble: [f64; 4],
) -> ParetoPoint {
    let samples: Vec<Sample> = (0..4)
        .map(|k| Sample {
            tilt_noise_deg: noise,
            ..sample(
                201 + k as u64,
                rate >= 1.0 || k > 0,
                "perched",
                gust + wobble[k],
            )
        })
        .collect();
    ParetoPoint {
        family,
        rho,
        summary: Summary {
            success: exactly(rate),
            ..Summary::of(&samples)
        },
        samples,
    }
}

#[test]
fn the_pareto_report_marks_the_points_no_other_beats_on_both_axes_with_paired_intervals() {
    let still = [0.0; 4];
    let shaky = [2.0, -2.0, 2.0, -2.0];
    let point =
        |family, rho, rate, gust, noise| pareto_point(family, rho, rate, gust, noise, still);
    let points = [
        point(Family::Pid, 1.0, 1.0, 10.0, 0.01),
        point(Family::Pid, 3.0, 1.0, 5.0, 0.05),
        // Dominated by the cascaded point below, on every seed.
        point(Family::Pid, 12.0, 1.0, 6.0, 0.2),
        point(Family::CascadedEhgo, 3.0, 1.0, 4.0, 0.1),
        // Best on both, but it failed a seed: never on the front, and it dominates nothing.
        point(Family::CascadedEhgo, 12.0, 0.5, 1.0, 0.001),
        // Beaten by the means of the point at ρ = 3 (4.0 cm, 0.1°) but not on every seed:
        // the paired interval of the gust difference includes zero.
        pareto_point(Family::CascadedEhgo, 6.0, 1.0, 4.2, 0.15, shaky),
    ];
    let seeds: Seeds = "201-204".parse().expect("seeds");
    let text = study::pareto_report(&points, &seeds);
    assert!(text.starts_with("Pareto scan"), "{text}");
    assert!(text.contains("4 seeds per point (201-204)"), "{text}");
    // The header, the column names, a row per point, then the legend.
    let lines: Vec<&str> = text
        .lines()
        .skip(2)
        .take_while(|l| !l.starts_with("Columns"))
        .collect();
    assert_eq!(lines.len(), 6);
    assert!(text.contains("front: * no other point beats it"), "{text}");
    let marks: Vec<&str> = lines
        .iter()
        .map(|l| l.rsplit('|').next().unwrap_or("").trim())
        .collect();
    assert_eq!(marks, ["*", "*", "", "*", "", "(*)"], "{text}");
    assert!(study::dominates(&points[3], &points[2]));
    assert!(!study::dominates(&points[3], &points[5]));
    assert!(
        !study::dominates(&points[4], &points[1]),
        "a failed point dominates nothing"
    );
    let csv = study::pareto_csv(&points, &seeds);
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 7);
    assert!(rows[0].starts_with(
        "family,rho,missions,seeds,success_rate,success_rate_lo,success_rate_hi,gust_error_cm,"
    ));
    assert!(
        rows[4].starts_with("cascaded-ehgo,3,4,\"201-204\",1,1,1,4,"),
        "{}",
        rows[4]
    );
    assert!(rows.iter().all(|r| r.split(',').count() == 4 + 3 * 7));
}

fn cell(family: Family, m: f64, i: f64, rate: f64) -> Cell {
    Cell {
        family,
        mass_ratio: m,
        inertia_ratio: i,
        summary: Summary {
            main_failure: (rate < 1.0).then_some("lost-tracking"),
            ..summary_of(rate, 3.0, 0.1)
        },
        samples: vec![sample(7, rate >= 1.0, "perched", 3.0)],
    }
}

#[test]
fn the_robustness_report_finds_the_first_failure_walking_away_from_one() {
    let mut cells = Vec::new();
    for m in [0.2, 0.5, 1.0, 2.0, 5.0] {
        for i in [0.5, 1.0, 2.0] {
            // Fails for m0/m ≤ 0.2 and ≥ 5, and at M0/M = 2 with the mass right.
            let rate = if m <= 0.2 || m >= 5.0 || (m == 1.0 && i == 2.0) {
                0.5
            } else {
                1.0
            };
            cells.push(cell(Family::StandardEhgo, m, i, rate));
        }
    }
    let text = study::robustness_report(&cells, &[Family::StandardEhgo], &Tuning::default());
    assert!(
        text.contains(
            "first failure below 1 along m0/m: 0.20 (0/1 = 50 [50, 50] % success; lost-tracking)"
        ),
        "{text}"
    );
    assert!(
        text.contains(
            "first failure above 1 along m0/m: 5.00 (0/1 = 50 [50, 50] % success; lost-tracking)"
        ),
        "{text}"
    );
    assert!(
        text.contains("first failure below 1 along M0/M: none on the grid"),
        "{text}"
    );
    assert!(
        text.contains("first failure above 1 along M0/M: 2.00 (0/1 = 50 [50, 50] % success"),
        "{text}"
    );
    // The grid: one row per mass ratio, one column per inertia ratio.
    let row = text
        .lines()
        .find(|l| l.trim_start().starts_with("5 |"))
        .expect("the m0/m = 5 row");
    // Each cell: successes/missions and the rate's interval (the made-up summaries say 50 %).
    assert_eq!(row.matches("0/1 [50,50]").count(), 3, "{row}");
    assert!(text.contains("The axes through the nominal cell"), "{text}");
    assert!(text.contains("predicted limits"));
    // A family without cells shows dashes.
    let text = study::robustness_report(&cells, &[Family::Pid], &Tuning::default());
    assert!(text.contains('—'));
    let csv = study::robustness_csv(&cells);
    assert_eq!(csv.lines().count(), 1 + cells.len());
    assert!(
        csv.lines()
            .nth(1)
            .expect("a row")
            .starts_with("standard-ehgo,0.2,0.5,7,0,perched,")
    );
}

#[test]
fn the_fault_report_counts_outcomes_and_flags_unsafe_and_nan_cells() {
    let cells = vec![
        FaultCell {
            fault: "none",
            family: Family::Pid,
            seeds: vec![201, 202, 203],
            causes: vec!["perched", "perched", "missed"],
            safe_each: vec![true; 3],
            safe: true,
            finite: true,
        },
        FaultCell {
            fault: "rotor 0 at 50 %",
            family: Family::Pid,
            seeds: vec![201],
            causes: vec!["crashed"],
            safe_each: vec![false],
            safe: false,
            finite: false,
        },
    ];
    let text = study::faults_report(&cells, &[Family::Pid], &[201, 202, 203]);
    assert!(
        text.starts_with("Fault matrix: 3 seeds per fault and family (201-203)"),
        "{text}"
    );
    let none = text.lines().find(|l| l.starts_with("none")).expect("a row");
    // 2 of 3: Wilson 20.8–93.9 %.
    assert!(
        none.contains("perched 2, missed 1; 67 [21, 94]; safe"),
        "{none}"
    );
    let rotor = text
        .lines()
        .find(|l| l.starts_with("rotor 0"))
        .expect("a row");
    assert!(
        rotor.contains("crashed 1; 0 [0, 79]; UNSAFE; NaN"),
        "{rotor}"
    );
    // The header, the column names, a row per fault, the legend.
    assert_eq!(text.lines().count(), 3 + FAULTS.len());
    assert!(
        text.lines().last().is_some_and(|l| l.starts_with("Cells:")),
        "{text}"
    );
    let csv = study::faults_csv(&cells);
    assert_eq!(
        csv,
        "fault,family,seed,cause,safe\n\"none\",pid,201,perched,1\n\"none\",pid,202,perched,1\n\"none\",pid,203,missed,1\n\"rotor 0 at 50 %\",pid,201,crashed,0\n"
    );
}

#[test]
fn every_fault_but_none_changes_the_nominal_scenario_and_stays_valid() {
    let mut names: Vec<&str> = FAULTS.iter().map(|f| f.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), FAULTS.len(), "fault names are unique");
    for fault in &FAULTS {
        let mut s = Scenario::nominal(1);
        (fault.apply)(&mut s);
        assert_eq!(
            s == Scenario::nominal(1),
            fault.name == "none",
            "{}",
            fault.name
        );
        s.validate()
            .unwrap_or_else(|e| panic!("{}: {e}", fault.name));
    }
}

#[test]
fn the_tune_report_shows_the_parameters_the_budget_and_paired_held_out_differences() {
    let on = summary_of(1.0, 3.0, 0.1);
    let tuned = [Tuned {
        family: Family::CascadedEhgo,
        values: vec![3.0, 4.0],
        on_tuning: on,
        on_tuning_samples: vec![sample(101, true, "perched", 3.0)],
        evaluations: 48,
        missions: 288,
        trail: vec![(vec![3.0, 4.0], 5.0)],
    }];
    let evaluated = |family, success: [bool; 4], gust: f64| {
        let samples: Vec<Sample> = success
            .iter()
            .enumerate()
            .map(|(k, ok)| sample(201 + k as u64, *ok, "perched", gust + k as f64))
            .collect();
        Evaluated {
            family,
            summary: Summary::of(&samples),
            samples,
        }
    };
    let held_out = [
        evaluated(Family::CascadedEhgo, [true; 4], 2.0),
        evaluated(Family::Pid, [true, true, true, false], 8.0),
    ];
    let tuning_seeds: Seeds = "101-106".parse().expect("seeds");
    let text = study::tune_report(&tuned, &held_out, &tuning_seeds, &[201, 202, 203, 204, 205]);
    assert!(text.contains("× 6 tuning seeds 101-106"), "{text}");
    assert!(
        text.contains(
            "cascaded EHGO  ρ_p = 3.000, ρ_a = 4.000 | evaluated 48 vectors, 288 missions"
        ),
        "{text}"
    );
    assert!(
        text.contains("Held-out seeds (4 flown of 5: 201-204)"),
        "{text}"
    );
    // The pair: the cascaded EHGO minus the PID, 6 cm less gust error on every seed both flew.
    let pair = text
        .lines()
        .find(|l| l.contains("cascaded-ehgo − pid:"))
        .expect("a paired line");
    assert!(
        pair.contains("gust [cm] -6.00 [-6.00, -6.00] (ordered)"),
        "{pair}"
    );
    // Three successes against four: 25 pp, Newcombe [−28, 70], not settled at N = 4.
    assert!(
        pair.contains("success 25 [-28, 70] pp (not settled)"),
        "{pair}"
    );
    assert!(
        text.contains("PID gust-axis error on the held-out seeds: 9.50"),
        "{text}"
    );
}

/// A rotor dead from the start: the drone never leaves the ground and the mission ends
/// within seconds (lost tracking at the end of the take-off, then "landed").
fn dead_rotor() -> Conditions {
    let mut base = Scenario::nominal(0);
    base.faults.rotor_loss = Some(RotorLoss {
        start: 0.0,
        rotor: 0,
        fraction: 0.0,
    });
    Conditions { base }
}

#[test]
fn tune_refuses_a_family_that_no_parameter_vector_flies() {
    let e = study::tune(
        &[Family::Pid],
        &[1],
        4,
        &dead_rotor(),
        &Tuning::default(),
        false,
    )
    .expect_err("nothing succeeds");
    match e {
        Error::Study(message) => {
            assert!(
                message.starts_with("PID: no parameter vector in the budget of 4"),
                "{message}"
            );
        }
        other => panic!("{other}"),
    }
}

#[test]
fn evaluate_summarises_each_family_over_its_seeds() {
    let out = study::evaluate(
        &[Family::Pid, Family::CascadedEhgo],
        &Tuning::default(),
        &[1, 2],
        0,
        &dead_rotor(),
        false,
    )
    .expect("flies");
    assert_eq!(out.len(), 2);
    assert_eq!(out[0].family, Family::Pid);
    assert_eq!(out[1].family, Family::CascadedEhgo);
    for e in &out {
        let s = &e.summary;
        assert_eq!(s.missions, 2, "{}", e.family);
        assert_eq!(s.success.estimate, 0.0, "{}", e.family);
        assert!(s.main_failure.is_some(), "{}", e.family);
        assert_eq!(s.cost, f64::INFINITY);
        let seeds: Vec<u64> = e.samples.iter().map(|x| x.seed).collect();
        assert_eq!(seeds, [1, 2]);
    }
}

/// Both families fail every mission: their success is equal on every seed, which one seed
/// cannot settle but which the next batches do (the interval of the difference narrows into
/// the margin); the evaluation stops there, before the seeds run out.
#[test]
fn evaluate_adds_batches_until_every_comparison_is_settled() {
    let seeds: Vec<u64> = (1..=60).collect();
    let out = study::evaluate(
        &[Family::Pid, Family::CascadedEhgo],
        &Tuning::default(),
        &seeds,
        8,
        &dead_rotor(),
        false,
    )
    .expect("flies");
    let n = out[0].samples.len();
    assert_eq!(n % 8, 0, "whole batches: {n}");
    assert!(n > 8 && n < 60, "stopped at {n}");
    assert_eq!(out[1].samples.len(), n, "every family flies the same seeds");
}

/// The tuned cascaded EHGO's nominal mission of seed 3, flown directly (shared).
fn direct() -> &'static Sample {
    static SAMPLE: OnceLock<Sample> = OnceLock::new();
    SAMPLE.get_or_init(|| {
        let r = mission::run(
            Family::CascadedEhgo,
            &Scenario::nominal(3),
            &Tuning::default(),
        )
        .expect("flies");
        Sample::of(&r)
    })
}

#[test]
fn a_one_point_pareto_scan_is_the_mission_flown_directly() {
    let rho = 3.0;
    let tuning = Tuning::default().with_ratios(Family::CascadedEhgo, LoopRatios::both(rho));
    let points = study::pareto(
        &[Family::CascadedEhgo],
        &[rho],
        &[3],
        &Conditions::default(),
        &Tuning::default(),
        false,
    )
    .expect("flies");
    assert_eq!(points.len(), 1);
    let p = &points[0];
    assert_eq!((p.family, p.rho), (Family::CascadedEhgo, 3.0));
    let flown = mission::run(Family::CascadedEhgo, &Scenario::nominal(3), &tuning).expect("flies");
    // Debug form: a one-mission interval is undefined (NaN), which `==` never matches.
    assert_eq!(
        format!("{:?}", p.summary),
        format!("{:?}", Summary::of(&[Sample::of(&flown)]))
    );
    assert!(flown.outcome.success);
}

#[test]
fn a_one_cell_robustness_grid_at_the_truth_is_the_mission_flown_directly() {
    let cells = study::robustness(
        &[Family::CascadedEhgo],
        &[1.0],
        &[1.0],
        &[3],
        0,
        Settle::Axes,
        &Conditions::default(),
        &Tuning::default(),
        false,
    )
    .expect("flies");
    assert_eq!(cells.len(), 1);
    assert_eq!(cells[0].samples, vec![*direct()]);
    assert_eq!(cells[0].summary.success.estimate, 1.0);
}

#[test]
fn fly_keeps_the_job_order() {
    let jobs: Vec<study::Job> = [Family::CascadedEhgo, Family::Pid, Family::LowPowerEhgo]
        .into_iter()
        .enumerate()
        .map(|(point, family)| study::Job {
            point,
            family,
            tuning: Tuning::default(),
            scenario: dead_rotor().scenario(point as u64 + 10),
        })
        .collect();
    let samples = study::fly(&jobs, false, "test").expect("flies");
    let seeds: Vec<u64> = samples.iter().map(|s| s.seed).collect();
    assert_eq!(seeds, [10, 11, 12]);
    assert!(samples.iter().all(|s| !s.success));
}

#[test]
fn a_study_refuses_an_invalid_scenario_instead_of_flying_it() {
    let mut base = Scenario::nominal(0);
    base.fan_speed = -1.0;
    let e = study::evaluate(
        &[Family::Pid],
        &Tuning::default(),
        &[1],
        0,
        &Conditions { base },
        false,
    )
    .expect_err("refused");
    assert!(
        matches!(
            e,
            Error::Field {
                field: "scenario.fan_speed",
                ..
            }
        ),
        "{e}"
    );
}

/// `Error::Study`'s documentation lists "an empty seed list" among the studies that cannot
/// answer: `tune` with no seeds must not pick a point (every point would cost 0).
#[test]
fn tune_refuses_an_empty_seed_list_and_a_zero_budget() {
    let zero = study::tune(
        &[Family::Pid],
        &[1],
        0,
        &Conditions::default(),
        &Tuning::default(),
        false,
    );
    assert!(matches!(zero, Err(Error::Study(_))));
    let r = study::tune(
        &[Family::Pid],
        &[],
        4,
        &Conditions::default(),
        &Tuning::default(),
        false,
    );
    let answered = r
        .as_ref()
        .map(|t| t.iter().map(|x| x.values.clone()).collect::<Vec<_>>());
    assert!(
        matches!(r, Err(Error::Study(_))),
        "tune answered {answered:?}"
    );
}

#[test]
fn pareto_points_come_family_by_family_in_ratio_order() {
    let points = study::pareto(
        &[Family::CascadedEhgo, Family::Pid],
        &[2.0, 5.0],
        &[4],
        &dead_rotor(),
        &Tuning::default(),
        false,
    )
    .expect("flies");
    let order: Vec<(Family, f64)> = points.iter().map(|p| (p.family, p.rho)).collect();
    assert_eq!(
        order,
        [
            (Family::CascadedEhgo, 2.0),
            (Family::CascadedEhgo, 5.0),
            (Family::Pid, 2.0),
            (Family::Pid, 5.0)
        ]
    );
    assert!(
        points
            .iter()
            .all(|p| p.summary.missions == 1 && p.summary.success.estimate == 0.0)
    );
}

#[test]
fn robustness_cells_cover_the_grid_and_fly_each_seed_once() {
    let cells = study::robustness(
        &[Family::LowPowerEhgo],
        &[0.5, 2.0],
        &[1.0, 3.0],
        &[5, 6],
        0,
        Settle::All,
        &dead_rotor(),
        &Tuning::default(),
        false,
    )
    .expect("flies");
    let grid: Vec<(f64, f64)> = cells
        .iter()
        .map(|c| (c.mass_ratio, c.inertia_ratio))
        .collect();
    assert_eq!(grid, [(0.5, 1.0), (0.5, 3.0), (2.0, 1.0), (2.0, 3.0)]);
    for c in &cells {
        let seeds: Vec<u64> = c.samples.iter().map(|s| s.seed).collect();
        assert_eq!(seeds, [5, 6]);
        assert_eq!(c.summary.missions, 2);
    }
    let csv = study::robustness_csv(&cells);
    assert_eq!(csv.lines().count(), 1 + 8);
    assert!(csv.contains("low-power-ehgo,2,3,6,0,"), "{csv}");
}

/// A batch larger than the seed list, up to `usize::MAX`, is one round of every seed.
#[test]
fn an_absurd_batch_is_one_round() {
    let out = study::evaluate(
        &[Family::Pid, Family::CascadedEhgo],
        &Tuning::default(),
        &[1, 2],
        usize::MAX,
        &dead_rotor(),
        false,
    )
    .expect("flies");
    assert!(out.iter().all(|e| e.samples.len() == 2));
    let cells = study::robustness(
        &[Family::Pid],
        &[1.0],
        &[1.0, 2.0],
        &[5, 6],
        usize::MAX,
        Settle::All,
        &dead_rotor(),
        &Tuning::default(),
        false,
    )
    .expect("flies");
    assert!(cells.iter().all(|c| c.samples.len() == 2));
}
