//! Every PNG the study and mechanism-lab commands write renders from a small or synthetic
//! input at the size its code states, and is not blank: the pull test (Fig. 4a), the closure
//! times, the Pareto scan, the robustness heat maps and the impact figure. (The mission
//! figures fig7–fig9 are checked in `report.rs`, the replay figure in `tests/replay.rs`.)
//!
//! "Not blank": the backend's PNGs compress a blank white image poorly (measured: 9.5 kB at
//! 1000×550, 15.5 kB at 1300×680, 16 kB at 1500×620, 28 kB at 1560×1090), and the small inputs
//! here render to 252 kB (pull test), 131 kB (closure), 245 kB (Pareto), 85 kB (robustness:
//! flat colour cells compress well) and 127 kB (impact) with DejaVu Sans. Each threshold is
//! about a quarter of its render (robustness: 60 %) and at least 1.5 times the blank of its
//! size, which the test renders and checks too.

use std::path::Path;

use perching_mission::Family;
use perching_mission::mechanism_lab::closure::{self, ClosureRanges};
use perching_mission::mechanism_lab::plot;
use perching_mission::mechanism_lab::pull_test::{self, PullTestConfig};
use perching_mission::report::figures;
use perching_mission::scenario::PerchKind;
use perching_mission::study::{Cell, ImpactCell, PerchCase};
use plotters::prelude::{BitMapBackend, IntoDrawingArea, WHITE};

use crate::png::png_shape;
use crate::report::{drawn_or_no_font, pareto_points, summary, temp};

/// Draws with `draw` into `name` in a fresh folder of its own and checks the PNG's size and
/// that it is not blank (nothing to check where the machine has no font: the figure says so
/// in a typed error); the folder is removed afterwards.
fn renders(
    name: &str,
    draw: impl FnOnce(&Path) -> Result<(), figures::Plot>,
    size: (u32, u32),
    min_bytes: usize,
) {
    // The study figures write into a folder their command made.
    let dir = &temp(name.trim_end_matches(".png"));
    std::fs::create_dir_all(dir).expect("a folder");
    let path = dir.join(name);
    let outcome = draw(&path);
    drawn_or_no_font(outcome.clone(), &path);
    if outcome.is_ok() {
        let (w, h, bytes) = png_shape(&path);
        assert_eq!((w, h), size, "{name}");
        assert!(bytes > min_bytes, "{name} looks blank: {bytes} bytes");
        let blank = blank_png_bytes(&dir.join(format!("blank-{name}")), size);
        assert!(
            2 * min_bytes > 3 * blank,
            "{name}: the threshold {min_bytes} is too close to a blank PNG's {blank} bytes"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// The size in bytes of a blank white PNG of `size`, written to `path` by the figures' backend.
pub(crate) fn blank_png_bytes(path: &Path, size: (u32, u32)) -> usize {
    {
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE).expect("a blank fill");
        root.present().expect("a blank PNG");
    }
    let bytes = std::fs::metadata(path).expect("the blank PNG").len();
    usize::try_from(bytes).expect("a small file")
}

#[test]
fn the_pull_test_figure_renders_at_its_size_and_is_not_blank() {
    // Four diameters × two trials: one that cannot grip (30 mm), three that do.
    let config = PullTestConfig {
        diameters: vec![0.030, 0.040, 0.060, 0.085],
        trials: 2,
        ..PullTestConfig::default()
    };
    let study = pull_test::run_study(&config, false).expect("the small pull test runs");
    assert!(
        study.fit.is_some(),
        "six gripped readings are enough to fit"
    );
    assert!(
        study
            .trials
            .iter()
            .any(|t| t.outcome == pull_test::TrialOutcome::NotGripped),
        "the 30 mm specimen does not grip: the figure draws its hollow markers"
    );
    renders(
        "fig4a_pull_test.png",
        |p| plot::pull_test(p, &study),
        (1300, 680),
        60_000,
    );
}

#[test]
fn the_closure_times_figure_renders_at_its_size_and_is_not_blank() {
    let study =
        closure::run_study(200, 7, &ClosureRanges::default(), false).expect("200 closures run");
    renders(
        "closure_times.png",
        |p| plot::closure_times(p, &study),
        (1000, 550),
        35_000,
    );
}

#[test]
fn the_pareto_figure_renders_at_its_size_and_is_not_blank() {
    let points = pareto_points();
    renders(
        "pareto.png",
        |p| figures::pareto(p, &points),
        (1500, 620),
        60_000,
    );
}

#[test]
fn the_robustness_figure_renders_at_its_size_and_is_not_blank() {
    let families = [Family::Pid, Family::StandardEhgo, Family::CascadedEhgo];
    let cells: Vec<Cell> = families
        .iter()
        .flat_map(|&family| {
            [1.0, 2.5].into_iter().flat_map(move |m| {
                [1.0, 0.4].map(|i| Cell {
                    family,
                    mass_ratio: m,
                    inertia_ratio: i,
                    summary: summary(if m > 1.5 { 0.5 } else { 1.0 }, 3.0, 0.1),
                    samples: Vec::new(),
                })
            })
        })
        .collect();
    // Three families and the colour bar: two rows of three panels, 520 px each, and the title.
    renders(
        "robustness.png",
        |p| figures::robustness(p, &cells, &families),
        (1560, 1090),
        50_000,
    );
}

/// An impact cell of `family` into `perch` at `speed`, its tilt excursion `after` (the quiet
/// second before a third of it).
fn impact_cell(family: Family, perch: PerchCase, speed: f64, after: f64) -> ImpactCell {
    ImpactCell {
        seed: 201,
        family,
        perch,
        offset: 0.0,
        speed,
        perched: true,
        first_attempt: true,
        peak_force: 40.0,
        net_impulse: 0.3,
        force_integral: 1.2,
        touch_speed: speed,
        capture_gap: 0.001,
        after_frozen: [after, 0.8 * after, 0.1],
        before_frozen: [after / 3.0, after / 4.0, 0.05],
        live: [1.0, 1.0, 0.2],
        misses: 0,
        slips: 0,
    }
}

#[test]
fn the_impact_figure_renders_at_its_size_and_is_not_blank() {
    let families = [Family::Pid, Family::CascadedEhgo];
    let rigid = PerchCase {
        kind: PerchKind::Rigid,
        diameter: 0.05,
        length: 0.8,
    };
    let branch = PerchCase {
        kind: PerchKind::Branch,
        diameter: 0.035,
        length: 1.2,
    };
    let cells: Vec<ImpactCell> = families
        .iter()
        .enumerate()
        .flat_map(|(k, &family)| {
            [0.1, 0.25, 0.5].into_iter().flat_map(move |speed| {
                let after = (1.0 + k as f64) * (0.2 + speed);
                [
                    impact_cell(family, rigid, speed, after),
                    impact_cell(family, branch, speed, 1.5 * after),
                ]
            })
        })
        .collect();
    renders(
        "impact.png",
        |p| figures::impact(p, &cells, &families),
        (1200, 560),
        30_000,
    );
}
