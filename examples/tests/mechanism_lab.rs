//! The mechanism experiments: the pull test against the model's static capacity, the weight not
//! held outside 35–85 mm, the fitted curve, determinism, the objects and the closure timing.

use perch_model::{GripCapacity, MechanismParams, PinchCapstan, SplitLogNormal};
use perching_mission::mechanism_lab::closure::{self, ClosureOutcome, ClosureRanges};
use perching_mission::mechanism_lab::objects::{self, CrossSection, PerchObject, PerchOutcome};
use perching_mission::mechanism_lab::pull_test::{
    self, PullTestConfig, TrialOutcome, TrialSetup, Variation,
};
use perching_mission::mechanism_lab::{WOOD_FRICTION, fit, static_capacity};

fn params() -> MechanismParams {
    MechanismParams::paper_mechanism()
}

fn weight() -> f64 {
    params().weight()
}

/// A nominal trial at `diameter` and gauge `speed`.
fn pull(diameter: f64, speed: f64) -> pull_test::TrialResult {
    pull_test::run_trial(
        &TrialSetup::nominal(diameter, WOOD_FRICTION),
        speed,
        2.0e4,
        &params(),
    )
    .unwrap()
}

/// Stated tolerance: at a gauge speed of 1 mm/s the peak hold is within 0.2 % of the model's
/// static capacity F(d), for diameters inside the operating range.
#[test]
fn slow_pull_reads_the_static_capacity_inside_the_range() {
    for d_mm in [36.0, 40.0, 45.8, 50.0, 60.0, 70.0, 84.0] {
        let d = d_mm / 1e3;
        let r = pull(d, 0.001);
        assert_eq!(r.outcome, TrialOutcome::Detached, "{d_mm} mm");
        let capacity = PinchCapstan::<f64>::paper().capacity(d);
        let ratio = r.peak_force / capacity;
        assert!(
            (ratio - 1.0).abs() < 2e-3,
            "{d_mm} mm: peak {} N vs capacity {capacity} N",
            r.peak_force
        );
        assert!(r.peak_force > weight(), "{d_mm} mm holds the weight");
    }
}

/// With trial variation, each trial still reads its own static capacity at low speed (the
/// variation acts through friction and geometry, not through a fudge on the reading).
#[test]
fn varied_trials_read_their_own_capacity_at_low_speed() {
    let config = PullTestConfig {
        gauge_speed: 0.001,
        ..PullTestConfig::default()
    };
    for (i, _) in config.diameters.iter().enumerate().skip(1).step_by(3) {
        for k in 0..2 {
            let setup = TrialSetup::drawn(&config, i, k);
            let r = pull_test::run_trial(&setup, 0.001, 2.0e4, &config.params).unwrap();
            let expected = static_capacity(setup.effective_diameter(), setup.friction);
            assert!(
                (r.peak_force / expected - 1.0).abs() < 2e-3,
                "{:?}: {} vs {expected}",
                setup,
                r.peak_force
            );
        }
    }
}

/// Outside 35–85 mm the pull-out force is below the drone's weight (30 mm: the strips do not
/// even pinch, d ≤ d₀), and hanging the drone there slips or does not close.
#[test]
fn outside_the_range_the_weight_is_not_held() {
    let r = pull(0.030, 0.005);
    assert_eq!(r.outcome, TrialOutcome::NotGripped);
    assert!(r.peak_force < 1e-9);
    for d_mm in [32.0, 34.0, 86.0, 90.0, 110.0] {
        let r = pull(d_mm / 1e3, 0.005);
        assert_eq!(r.outcome, TrialOutcome::Detached, "{d_mm} mm");
        assert!(
            r.peak_force < weight(),
            "{d_mm} mm: {} N ≥ weight",
            r.peak_force
        );
    }
    let wood = |d: f64| PerchObject {
        name: "test rod",
        group: "test",
        friction: WOOD_FRICTION,
        friction_source: "reference",
        section: CrossSection::Circle(d),
        paper: "",
    };
    for (d, expected) in [
        (0.025, PerchOutcome::NotClosed),
        (0.033, PerchOutcome::Slipped),
        (0.090, PerchOutcome::Slipped),
        (0.040, PerchOutcome::Held),
        (0.080, PerchOutcome::Held),
    ] {
        let r = objects::run_object(&wood(d), &params()).unwrap();
        assert_eq!(r.outcome, expected, "{d} m");
        assert_eq!(
            r.outcome == PerchOutcome::Held,
            r.margin > 1.0,
            "{d} m margin"
        );
    }
}

/// Fast pulls read above the static capacity (the body's inertia), and the result says so.
#[test]
fn fast_pull_overreads_through_inertia() {
    let slow = pull(0.050, 0.001);
    let fast = pull(0.050, 2.0);
    assert!(fast.peak_force > 1.5 * slow.peak_force);
    // Lower speeds converge: 1 and 5 mm/s agree to 0.1 %.
    let medium = pull(0.050, 0.005);
    assert!((medium.peak_force / slow.peak_force - 1.0).abs() < 1e-3);
}

/// The default study: every diameter inside 35–85 mm grips, the fit is unimodal with its peak
/// inside the range, and the range read off its weight line lies near the model's 35–85 mm.
#[test]
fn fitted_curve_is_unimodal_with_its_peak_inside_the_range() {
    let study = pull_test::run_study(&PullTestConfig::default(), false).unwrap();
    assert_eq!(study.trials.len(), 13 * 5);
    let fit = study.fit.expect("a fit");
    let d_star = fit.peak_diameter();
    assert!(d_star > 0.035 && d_star < 0.085, "peak at {d_star}");
    let grid: Vec<f64> = (0..=950)
        .map(|i| fit.capacity(0.025 + 1e-4 * f64::from(i)))
        .collect();
    assert_eq!(fit::local_maxima(&grid), 1);
    let (lo, hi) = study
        .operational_range
        .expect("the fit crosses the weight twice");
    assert!((0.030..0.040).contains(&lo), "lower edge {lo}");
    assert!((0.078..0.095).contains(&hi), "upper edge {hi}");
    // The per-diameter means are unimodal up to the trial noise: one maximum once smoothed
    // over three neighbours.
    let means: Vec<f64> = study.summaries.iter().map(|s| s.mean).collect();
    let smooth: Vec<f64> = means
        .windows(3)
        .map(|w| w.iter().sum::<f64>() / 3.0)
        .collect();
    assert_eq!(fit::local_maxima(&smooth), 1, "{means:?}");
    for s in &study.summaries {
        let expected = if s.diameter > 0.031 { 5 } else { 0 };
        assert_eq!(s.gripped, expected, "{} m", s.diameter);
    }
}

/// A small pull test: three diameters across the range, three trials each, seed 7.
fn small_pull_test() -> PullTestConfig {
    PullTestConfig {
        diameters: vec![0.035, 0.050, 0.085],
        trials: 3,
        seed: 7,
        ..PullTestConfig::default()
    }
}

#[test]
fn same_seed_same_csv_other_seed_other_csv() {
    let config = small_pull_test();
    let a = pull_test::run_study(&config, false).unwrap();
    let b = pull_test::run_study(&config, false).unwrap();
    assert_eq!(pull_test::trials_csv(&a), pull_test::trials_csv(&b));
    assert_eq!(pull_test::summary_csv(&a), pull_test::summary_csv(&b));
    let c = pull_test::run_study(
        &PullTestConfig {
            seed: 8,
            ..config.clone()
        },
        false,
    )
    .unwrap();
    assert_ne!(pull_test::trials_csv(&a), pull_test::trials_csv(&c));
    // The thread count does not matter either.
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| pull_test::run_study(&config, false).unwrap());
    assert_eq!(pull_test::trials_csv(&a), pull_test::trials_csv(&single));

    let ranges = ClosureRanges::default();
    let x = closure::run_study(40, 3, &ranges, false).unwrap();
    let y = closure::run_study(40, 3, &ranges, false).unwrap();
    assert_eq!(closure::samples_csv(&x), closure::samples_csv(&y));
    let z = closure::run_study(40, 4, &ranges, false).unwrap();
    assert_ne!(closure::samples_csv(&x), closure::samples_csv(&z));
}

/// The summary's per-diameter RMS residuals of the fit combine (equal trials per diameter)
/// to the fit's RMS residual over every reading, the figure the report and plot print.
#[test]
fn the_summary_residuals_make_the_fits_rms_residual() {
    let study = pull_test::run_study(&small_pull_test(), false).unwrap();
    let csv = pull_test::summary_csv(&study);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = header
        .iter()
        .position(|&c| c == "fit_rms_residual_n")
        .unwrap();
    let residuals: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|row| row.split(',').nth(column).unwrap().parse().unwrap())
        .collect();
    assert_eq!(residuals.len(), 3);
    let combined = (residuals.iter().map(|r| r * r).sum::<f64>() / 3.0).sqrt();
    let fit = study.fit.as_ref().unwrap();
    // Every trial ended (a detachment or no grip), so each diameter has its 3 readings.
    assert!(
        study
            .trials
            .iter()
            .all(|t| t.outcome != TrialOutcome::NoDetachment)
    );
    let whole = fit::rms_residual(fit, &study.fit_points());
    // The CSV rounds to 1e-4 N.
    assert!(
        (combined - whole).abs() < 1e-4,
        "{residuals:?}: {combined} against {whole}"
    );
    // Each trial's residual (reading − fit at its diameter) makes its diameter's RMS residual.
    let trials = pull_test::trials_csv(&study);
    let header: Vec<&str> = trials.lines().next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|&c| c == name).unwrap();
    let (diameter, peak, residual) = (at("diameter_mm"), at("peak_n"), at("fit_residual_n"));
    let rows: Vec<Vec<f64>> = trials
        .lines()
        .skip(1)
        .map(|row| {
            let cells: Vec<&str> = row.split(',').collect();
            [diameter, peak, residual]
                .map(|c| cells[c].parse().unwrap())
                .to_vec()
        })
        .collect();
    assert_eq!(rows.len(), 9);
    for (summary, rms) in study.summaries.iter().zip(&residuals) {
        let here: Vec<&Vec<f64>> = rows
            .iter()
            .filter(|r| (r[0] - summary.diameter * 1e3).abs() < 1e-9)
            .collect();
        assert_eq!(here.len(), 3);
        for r in &here {
            let fitted = fit.capacity(summary.diameter);
            assert!(
                (r[2] - (r[1] - fitted)).abs() < 2e-4,
                "{r:?} against the fit {fitted}"
            );
        }
        let of_trials = (here.iter().map(|r| r[2] * r[2]).sum::<f64>() / 3.0).sqrt();
        assert!((of_trials - rms).abs() < 2e-4, "{of_trials} against {rms}");
    }
    // A trial whose gauge never detached the strips is not in the fit: no residual. Without a
    // fit, none has one.
    let last_cell = |csv: &str, row: usize| {
        csv.lines()
            .nth(row + 1)
            .unwrap()
            .rsplit(',')
            .next()
            .unwrap()
            .to_string()
    };
    let mut held = study.clone();
    held.trials[4].outcome = TrialOutcome::NoDetachment;
    let csv = pull_test::trials_csv(&held);
    assert_eq!(last_cell(&csv, 4), "");
    assert_ne!(last_cell(&csv, 3), "");
    held.fit = None;
    let csv = pull_test::trials_csv(&held);
    assert!((0..9).all(|row| last_cell(&csv, row).is_empty()), "{csv}");
}

#[test]
fn no_variation_gives_identical_trials() {
    let config = PullTestConfig {
        diameters: vec![0.050],
        trials: 3,
        variation: Variation::none(),
        ..PullTestConfig::default()
    };
    let study = pull_test::run_study(&config, false).unwrap();
    let peaks: Vec<f64> = study.trials.iter().map(|t| t.peak_force).collect();
    assert!(peaks.iter().all(|p| p.to_bits() == peaks[0].to_bits()));
    assert!(study.summaries[0].std.abs() < 1e-12);
}

#[test]
fn bad_configs_are_refused_by_name() {
    let base = PullTestConfig::default();
    let cases: Vec<(PullTestConfig, &str)> = vec![
        (
            PullTestConfig {
                gauge_speed: -1.0,
                ..base.clone()
            },
            "gauge_speed",
        ),
        (
            PullTestConfig {
                gauge_speed: f64::NAN,
                ..base.clone()
            },
            "gauge_speed",
        ),
        (
            PullTestConfig {
                trials: 0,
                ..base.clone()
            },
            "trials",
        ),
        (
            PullTestConfig {
                diameters: vec![0.05, 1e300],
                ..base.clone()
            },
            "diameter",
        ),
        (
            PullTestConfig {
                gauge_stiffness: f64::INFINITY,
                ..base.clone()
            },
            "gauge_stiffness",
        ),
        (
            PullTestConfig {
                friction: 0.0,
                ..base.clone()
            },
            "friction",
        ),
        (
            PullTestConfig {
                variation: Variation {
                    friction_rel_std: f64::NAN,
                    ..Variation::estimated()
                },
                ..base.clone()
            },
            "friction_rel_std",
        ),
    ];
    for (config, name) in cases {
        let e = pull_test::run_study(&config, false).unwrap_err();
        assert!(
            matches!(e, perching_mission::Error::Field { field, .. } if field.starts_with(name)),
            "`{e}` should be a field error naming {name}"
        );
    }
    assert!(closure::run_study(0, 1, &ClosureRanges::default(), false).is_err());
}

#[test]
fn split_log_normal_fit_recovers_a_known_curve() {
    let truth = SplitLogNormal::<f64>::paper_fit();
    let points: Vec<(f64, f64)> = (0..13)
        .map(|i| 0.030 + 0.005 * f64::from(i))
        .map(|d| (d, truth.capacity(d)))
        .collect();
    let fitted = fit::split_log_normal(&points).unwrap();
    assert!((fitted.peak_force() / truth.peak_force() - 1.0).abs() < 1e-3);
    assert!((fitted.peak_diameter() / truth.peak_diameter() - 1.0).abs() < 1e-3);
    assert!((fitted.sigma_left() / truth.sigma_left() - 1.0).abs() < 1e-2);
    assert!((fitted.sigma_right() / truth.sigma_right() - 1.0).abs() < 1e-2);
    let (lo, hi) = fit::crossings(&fitted, fitted.peak_diameter(), weight(), 0.005, 0.5).unwrap();
    assert!(
        (lo - 0.035).abs() < 2e-4 && (hi - 0.085).abs() < 5e-4,
        "{lo} {hi}"
    );
    assert!(fit::split_log_normal(&points[..3]).is_err());
}

#[test]
fn crossings_and_maxima_helpers() {
    let pts = [(1.0, 0.0), (2.0, 2.0), (3.0, 4.0), (4.0, 2.0), (5.0, 0.0)];
    let (a, b) = fit::crossings_piecewise(&pts, 1.0).unwrap();
    assert!((a - 1.5).abs() < 1e-12 && (b - 4.5).abs() < 1e-12);
    assert!(fit::crossings_piecewise(&pts, 5.0).is_none());
    assert_eq!(fit::local_maxima(&[1.0, 2.0, 3.0]), 0);
    assert_eq!(fit::local_maxima(&[1.0, 3.0, 3.0, 1.0]), 1);
    assert_eq!(fit::local_maxima(&[1.0, 3.0, 1.0, 3.0, 1.0]), 2);
}

#[test]
fn objects_table_outcomes_follow_friction_and_diameter() {
    let results = objects::run_all(&objects::catalogue(), &params()).unwrap();
    assert_eq!(results.len(), objects::catalogue().len());
    for r in &results {
        let d = r.object.section.equivalent_diameter();
        match r.outcome {
            PerchOutcome::NotClosed => assert!(d <= params().coil_diameter, "{}", r.object.name),
            PerchOutcome::Held => assert!(r.margin > 1.0, "{}", r.object.name),
            PerchOutcome::Slipped => assert!(r.margin < 1.0, "{}", r.object.name),
        }
        if let Some(mu) = r.friction_to_hold {
            // At the break-even friction the static capacity is the weight.
            assert!((static_capacity(d, mu) / weight() - 1.0).abs() < 1e-6);
            assert_eq!(
                r.object.friction >= mu,
                r.static_capacity >= weight(),
                "{}",
                r.object.name
            );
        } else {
            assert!(d <= params().coil_diameter);
        }
        // The hanging load never exceeded what held.
        if r.outcome == PerchOutcome::Held {
            assert!(r.peak_load <= r.static_capacity * (1.0 + 1e-9));
        }
    }
    let name = |n: &str| results.iter().find(|r| r.object.name == n).unwrap();
    assert_eq!(name("wooden dowel, thin").outcome, PerchOutcome::NotClosed);
    assert_eq!(name("PTFE-sleeved rod").outcome, PerchOutcome::Slipped);
    assert_eq!(name("construction steel pipe").outcome, PerchOutcome::Held);
    // Square sections use the equal-perimeter circle.
    let square = CrossSection::Square(0.040);
    assert!((square.equivalent_diameter() - 0.160 / std::f64::consts::PI).abs() < 1e-15);
    assert!(!square.is_exact());
    let csv = objects::table_csv(&results);
    assert_eq!(csv.lines().count(), results.len() + 1);
}

/// Trigger to contact is the latency plus the closed-form time at which the closure fraction's
/// step response reaches d₀/d; locked follows after the share of the pinch time that builds
/// the weight, pinch · m g / F(d).
#[test]
fn closure_times_match_the_closed_form() {
    let ranges = ClosureRanges {
        approach_speed: (0.0, 0.0),
        ..ClosureRanges::default()
    };
    let study = closure::run_study(60, 11, &ranges, false).unwrap();
    for s in &study.samples {
        let p = &s.setup.params;
        assert_eq!(s.outcome, ClosureOutcome::Locked, "{s:?}");
        let target = p.coil_diameter / s.setup.diameter;
        let (wn, z) = (p.closure_natural_frequency, p.closure_damping);
        let wd = wn * (1.0 - z * z).sqrt();
        let step = |t: f64| {
            1.0 - (-z * wn * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin())
        };
        let (mut lo, mut hi) = (0.0, std::f64::consts::PI / wd);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if step(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let contact = p.trigger_latency + lo;
        let measured = s.trigger_to_contact.unwrap();
        assert!((measured - contact).abs() < 1e-6, "{measured} vs {contact}");
        let f = PinchCapstan::<f64>::paper().capacity(s.setup.diameter);
        let locked = contact + p.pinch_time * weight() / f;
        let measured = s.trigger_to_locked.unwrap();
        // Locked is detected on the rig's 0.2 ms grid.
        assert!(
            measured >= locked - 1e-9 && measured < locked + 2.1e-4,
            "{measured} vs {locked}"
        );
    }
}

#[test]
fn closure_under_100ms_across_the_default_ranges() {
    let study = closure::run_study(300, 1, &ClosureRanges::default(), false).unwrap();
    let contact = closure::stats(&study.samples, |s| s.trigger_to_contact);
    let locked = closure::stats(&study.samples, |s| s.trigger_to_locked);
    assert_eq!(contact.count, 300);
    assert!(contact.max < 0.100 && contact.fraction_under_100ms > 0.999);
    assert!(locked.min > contact.min);
    assert!(locked.fraction_under_100ms <= contact.fraction_under_100ms);
    let text = closure::report(&study);
    assert!(text.contains("under 100 ms"));
}

/// A trigger far out of reach for a body that stays away misses instead of gripping.
#[test]
fn closure_out_of_reach_is_a_miss() {
    let ranges = ClosureRanges {
        trigger_gap: (0.045, 0.050),
        approach_speed: (0.0, 0.0),
        ..ClosureRanges::default()
    };
    let study = closure::run_study(10, 1, &ranges, false).unwrap();
    assert!(
        study
            .samples
            .iter()
            .all(|s| s.outcome == ClosureOutcome::Missed
                && s.trigger_to_contact.is_none()
                && s.trigger_to_locked.is_none())
    );
    let stats = closure::stats(&study.samples, |s| s.trigger_to_contact);
    assert_eq!(stats.count, 0);
    assert!(stats.fraction_under_100ms.abs() < 1e-12);
}

#[path = "common/run.rs"]
mod run;

mod cli {
    use std::path::PathBuf;

    use super::run::mission;

    fn temp_out(name: &str) -> PathBuf {
        super::run::temp_path("lab", name)
    }

    #[test]
    fn pull_test_objects_and_closure_subcommands_write_their_files() {
        let a = temp_out("pull-a");
        let b = temp_out("pull-b");
        for dir in [&a, &b] {
            let out = mission(&[
                "pull-test",
                "--trials",
                "2",
                "--quiet",
                "--no-plots",
                "--out",
                dir.to_str().unwrap(),
            ]);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(text.contains("Operational range") && text.contains("paper 35–85 mm"));
        }
        let read = |d: &PathBuf, f: &str| std::fs::read(d.join(f)).unwrap();
        assert_eq!(
            read(&a, "pull_test_trials.csv"),
            read(&b, "pull_test_trials.csv")
        );
        assert_eq!(
            read(&a, "pull_test_summary.csv"),
            read(&b, "pull_test_summary.csv")
        );

        let objects = temp_out("objects");
        let out = mission(&["objects", "--out", objects.to_str().unwrap()]);
        assert!(out.status.success());
        assert!(
            String::from_utf8_lossy(&read(&objects, "objects.csv")).contains("steel wire rope")
        );

        let closure = temp_out("closure");
        let out = mission(&[
            "closure",
            "--samples",
            "50",
            "--quiet",
            "--no-plots",
            "--out",
            closure.to_str().unwrap(),
        ]);
        assert!(out.status.success());
        assert_eq!(
            String::from_utf8_lossy(&read(&closure, "closure_samples.csv"))
                .lines()
                .count(),
            51
        );
        for dir in [a, b, objects, closure] {
            let _ = std::fs::remove_dir_all(dir);
        }
    }

    #[test]
    fn bad_values_are_refused_with_the_name() {
        let dir = temp_out("refused");
        let out = mission(&[
            "pull-test",
            "--gauge-speed",
            "-1",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("--gauge-speed"));
        let out = mission(&["closure", "--samples", "0", "--out", dir.to_str().unwrap()]);
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("--samples"));
        assert!(!dir.join("pull_test_trials.csv").exists());
    }
}
