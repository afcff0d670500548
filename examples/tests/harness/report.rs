//! What a reader sees: Table I with the paper's numbers and the improvements, the impact
//! table, the mission summary, the gains, the report files and the PNG figures (or a typed
//! error when a figure cannot be drawn).

use std::path::PathBuf;

use perching_mission::flight::{AbortReason, LoopRatios, Tuning};
use perching_mission::mission::{MissionResult, Outcome};
use perching_mission::report::{self, figures, tables};
use perching_mission::stats::Interval;
use perching_mission::study::{ParetoPoint, Summary};
use perching_mission::{Error, Family};

use crate::png::{is_png, png_shape};
use crate::{success, synthetic_result};

pub(crate) fn temp(name: &str) -> PathBuf {
    crate::run::temp_path("harness-report", name)
}

fn paper_three(scales: [f64; 3]) -> Vec<MissionResult> {
    Family::ALL
        .iter()
        .zip(scales)
        .map(|(&f, s)| synthetic_result(f, s, success()))
        .collect()
}

#[test]
fn table_one_prints_every_row_the_families_and_the_papers_numbers() {
    let text = tables::table_one(&paper_three([4.0, 3.0, 2.0]));
    for (label, _) in tables::PAPER_TABLE {
        assert!(text.contains(label), "{label}");
    }
    for f in Family::ALL {
        assert!(text.contains(&f.to_string()), "{f}");
    }
    // The simulated cell and the paper's bracket.
    assert!(text.contains(" 4.00 /  2.00 [4.84/ 1.60]"), "{text}");
    assert!(text.contains("casc. vs PID | casc. vs std"));
    // Title, header, the rows, and the legend that says what the signs mean.
    assert_eq!(text.lines().count(), 3 + tables::PAPER_TABLE.len());
    let legend = text.lines().last().expect("a legend");
    assert!(
        legend.contains("+ = the cascaded EHGO's error is smaller"),
        "{legend}"
    );
}

/// A family outside the paper's three gets its own column (no paper numbers), so every
/// family flown has its Table I.
#[test]
fn table_one_has_a_column_for_every_family_flown() {
    let text = tables::table_one(&[synthetic_result(Family::LowPowerEhgo, 2.0, success())]);
    let header = text.lines().nth(1).expect("a header");
    assert!(header.contains("low-power EHGO"), "{header}");
    assert!(!header.contains("filtered casc."), "{header}");
    let row = text
        .lines()
        .find(|l| l.starts_with("X_w position"))
        .expect("a row");
    assert!(row.contains("|  2.00 /  1.00 |"), "{row}");
}

#[test]
fn table_one_shows_the_cascaded_improvement_over_each_baseline() {
    let text = tables::table_one(&paper_three([4.0, 3.0, 2.0]));
    // 4 → 2 is −50 % of the PID's error; 3 → 2 is −33 % of the standard EHGO's.
    let row = text
        .lines()
        .find(|l| l.starts_with("X_b angle"))
        .expect("a row");
    assert!(row.contains("+50% [") && row.contains("+33% ["), "{row}");
    // The paper's own: 4.84 → 2.36 is +51 %, 3.31 → 2.36 is +29 %.
    assert!(row.contains("[+51%]") && row.contains("[+29%]"), "{row}");
    // A worse cascaded EHGO shows a negative change.
    let text = tables::table_one(&paper_three([1.0, 1.0, 2.0]));
    let row = text
        .lines()
        .find(|l| l.starts_with("Y_w position"))
        .expect("a row");
    assert!(row.contains("-100% ["), "{row}");
}

#[test]
fn table_one_leaves_missing_families_and_empty_windows_blank() {
    let text = tables::table_one(&[synthetic_result(Family::CascadedEhgo, 2.0, success())]);
    let row = text
        .lines()
        .find(|l| l.starts_with("Z_b angle"))
        .expect("a row");
    assert!(row.matches('—').count() >= 4, "{row}");
    let mut empty = synthetic_result(Family::Pid, 1.0, success());
    empty.metrics.attitude_error_deg =
        [perching_mission::record::Stat::of(std::iter::empty(), 0.002); 3];
    let text = tables::table_one(&[empty]);
    let row = text
        .lines()
        .find(|l| l.starts_with("X_b angle"))
        .expect("a row");
    assert!(row.contains("     —       [4.84/ 1.60]"), "{row}");
    // Below the sensors' resolution no relative change is claimed.
    let text = tables::table_one(&paper_three([0.01, 0.01, 0.005]));
    let row = text
        .lines()
        .find(|l| l.starts_with("X_b angle"))
        .expect("a row");
    assert!(!row.contains("+50% ["), "{row}");
}

#[test]
fn the_impact_table_compares_first_attempt_grips_and_reports_misses() {
    let mut missed = synthetic_result(
        Family::StandardEhgo,
        1.0,
        Outcome {
            attempts: 2,
            ..success()
        },
    );
    missed.metrics.first_attempt_gripped = false;
    let gripped = synthetic_result(Family::CascadedEhgo, 1.0, success());
    let text = tables::impact_table(&[gripped, missed]);
    let cascaded = text
        .lines()
        .find(|l| l.starts_with("cascaded EHGO"))
        .expect("a row");
    assert!(cascaded.contains("12.0"), "peak force: {cascaded}");
    assert!(cascaded.contains("1.0"), "contact at 1 mm: {cascaded}");
    let standard = text
        .lines()
        .find(|l| l.starts_with("standard EHGO"))
        .expect("a row");
    assert!(
        standard.contains("missed on its first attempt (attempts: 2)"),
        "{standard}"
    );
    assert!(
        text.contains("250 samples at 500 Hz") || text.contains("500 samples at 500 Hz"),
        "{text}"
    );
}

#[test]
fn the_mission_summary_says_how_each_mission_ended() {
    let crashed = synthetic_result(
        Family::Pid,
        1.0,
        Outcome {
            success: false,
            crashed: true,
            landed: false,
            ..success()
        },
    );
    let aborted = synthetic_result(
        Family::StandardEhgo,
        1.0,
        Outcome {
            success: false,
            abort: Some(AbortReason::Slipped),
            ..success()
        },
    );
    let incomplete = synthetic_result(
        Family::LowPowerEhgo,
        1.0,
        Outcome {
            success: false,
            landed: false,
            ..success()
        },
    );
    let fine = synthetic_result(Family::CascadedEhgo, 1.0, success());
    let text = tables::mission_summary(&[crashed, aborted, incomplete, fine]);
    let line = |name: &str| {
        text.lines()
            .find(|l| l.starts_with(name))
            .expect(name)
            .to_string()
    };
    assert!(line("PID").ends_with("crashed"));
    assert!(line("standard EHGO").ends_with("aborted: grip slipped; landed"));
    assert!(line("low-power EHGO").ends_with("incomplete; did not land"));
    assert!(line("cascaded EHGO").ends_with("perched, escaped, landed"));
    assert!(line("cascaded EHGO").contains("17.50s") && line("cascaded EHGO").contains("60.0ms"));
    assert!(line("cascaded EHGO").contains("25.0kJ"));
    assert!(text.contains("hover draws 335 W; perched 6.0 s"), "{text}");
    assert!(text.contains("saved: what hovering"), "the legend: {text}");
    // Header and legend only.
    assert_eq!(tables::mission_summary(&[]).lines().count(), 2);
    // When no family perched, the summary says so instead of "perched 0.0 s … 0 J".
    let mut failed = synthetic_result(
        Family::Pid,
        1.0,
        Outcome {
            success: false,
            abort: Some(AbortReason::LostTracking),
            ..success()
        },
    );
    failed.metrics.perched_s = 0.0;
    let text = tables::mission_summary(&[failed]);
    assert!(text.contains("no controller perched"), "{text}");
    assert!(!text.contains("perched 0.0 s"), "{text}");
}

#[test]
fn the_gains_report_each_familys_epsilon_from_its_ratios() {
    let tuning = Tuning::default().with_ratios(
        Family::Pid,
        LoopRatios {
            position: 4.0,
            attitude: 2.0,
        },
    );
    let text = tables::gains(&tuning);
    let pid = text
        .lines()
        .find(|l| l.trim_start().starts_with("PID"))
        .expect("a PID line");
    // ε_p = 1/(4·2) = 0.125 s, ε_a = 1/(2·12) = 0.0417 s.
    assert!(
        pid.contains("ε_p = 0.1250 s") && pid.contains("ε_a = 0.0417 s"),
        "{pid}"
    );
    assert!(text.contains("law kp = 4.00, kd = 4.00"), "{text}");
    assert!(text.contains("law kp = 144.00, kd = 24.00"), "{text}");
}

#[test]
fn write_creates_the_folder_and_refuses_a_file_in_its_way() {
    let dir = temp("write");
    report::write(&dir.join("a/b"), "x.txt", "hello").expect("written");
    assert_eq!(
        std::fs::read_to_string(dir.join("a/b/x.txt")).expect("read"),
        "hello"
    );
    std::fs::write(dir.join("file"), "").expect("a file");
    match report::write(&dir.join("file"), "x.txt", "hello") {
        Err(Error::Io { path, .. }) => assert_eq!(path, dir.join("file")),
        other => panic!("{other:?}"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Where the machine has no font, every figure says so in a typed error instead.
pub(crate) fn drawn_or_no_font(result: Result<(), figures::Plot>, path: &std::path::Path) {
    match result {
        Ok(()) => assert!(is_png(path), "{} is not a PNG", path.display()),
        Err(e) => assert!(e.0.contains("font"), "{e}"),
    }
}

/// Each mission figure renders from a small run at its stated size, and is not blank: a
/// blank PNG of these sizes is 21–25 kB from the figures' backend, the synthetic renders
/// 284 kB (fig7), 174 kB (fig8) and 208 kB (fig9); each threshold is about a quarter of its
/// render and at least 1.5 times the blank of its size (checked too).
#[test]
fn the_mission_figures_render_at_their_size_and_are_not_blank() {
    let dir = temp("figures");
    let results = paper_three([2.0, 1.5, 1.0]);
    let outcome = figures::all(&dir, &results);
    drawn_or_no_font(outcome.clone(), &dir.join("fig7_attitude_impact.png"));
    if outcome.is_ok() {
        for (name, width, height, min_bytes) in [
            ("fig7_attitude_impact.png", 1200, 1260, 70_000),
            ("fig8_position_wind.png", 1200, 1100, 45_000),
            ("fig9_trajectory.png", 1200, 1060, 50_000),
        ] {
            let (w, h, size) = png_shape(&dir.join(name));
            assert_eq!((w, h), (width, height), "{name}");
            assert!(size > min_bytes, "{name} looks blank: {size} bytes");
            let blank = crate::figures_render::blank_png_bytes(
                &dir.join(format!("blank-{name}")),
                (width, height),
            );
            assert!(
                2 * min_bytes > 3 * blank,
                "{name}: {min_bytes} vs blank {blank}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_figure_into_a_missing_folder_is_an_error_not_a_panic() {
    let results = paper_three([2.0, 1.5, 1.0]);
    let missing = PathBuf::from("/nonexistent/harness-figures");
    assert!(figures::position_under_wind(&missing, &results).is_err());
    assert!(figures::trajectory(&missing, &results).is_err());
    assert!(figures::pareto(&missing.join("p.png"), &[]).is_err());
}

/// An interval of width 10 % around `x`.
fn about(x: f64) -> Interval {
    Interval {
        estimate: x,
        lo: 0.95 * x,
        hi: 1.05 * x,
        n: 2,
    }
}

pub(crate) fn summary(success_rate: f64, gust: f64, noise: f64) -> Summary {
    Summary {
        missions: 2,
        success: Interval {
            estimate: success_rate,
            lo: 0.0,
            hi: 1.0,
            n: 2,
        },
        cost: if success_rate >= 1.0 {
            gust
        } else {
            f64::INFINITY
        },
        cost_of_successes: gust,
        gust_error_cm: about(gust),
        position_error_cm: about(gust),
        impact_error_deg: about(0.5),
        quiet_error_deg: about(0.2),
        contact_error_deg: about(0.4),
        rejection_error_deg: about(0.3),
        first_attempt: about(1.0),
        tilt_noise_deg: about(noise),
        command_noise: about(0.1),
        main_failure: (success_rate < 1.0).then_some("missed"),
    }
}

/// A small Pareto scan: PID and cascaded EHGO at ρ = 1, 3, 12, the last point failing half
/// its missions.
pub(crate) fn pareto_points() -> Vec<ParetoPoint> {
    [1.0, 3.0, 12.0]
        .into_iter()
        .flat_map(|rho| {
            [Family::Pid, Family::CascadedEhgo].map(|family| ParetoPoint {
                family,
                rho,
                summary: summary(if rho > 10.0 { 0.5 } else { 1.0 }, 10.0 / rho, 0.01 * rho),
                samples: Vec::new(),
            })
        })
        .collect()
}

#[test]
fn a_plot_error_displays_its_message() {
    let e = figures::Plot("no TrueType font found".into());
    assert_eq!(e.to_string(), "no TrueType font found");
    let as_error: &dyn std::error::Error = &e;
    assert!(as_error.source().is_none());
}
