//! PNG figures of the mechanism experiments with `plotters`: the pull test (the paper's
//! Fig. 4a) and the closure-time distribution.

use std::path::Path;

use perch_model::GripCapacity;
use plotters::prelude::*;

use super::closure::ClosureStudy;
use super::pull_test::{PullStudy, TrialOutcome};
use crate::report::figures::{Plot, err, font};

/// Okabe–Ito colours (colour-blind safe): the fit (vermillion), the means (blue), the weight
/// (bluish green); trials in greys.
const TRIAL: RGBColor = RGBColor(150, 150, 150);
const FAILED: RGBColor = RGBColor(0, 0, 0);
const MEAN: RGBColor = RGBColor(0, 114, 178);
const FIT: RGBColor = RGBColor(213, 94, 0);
const WEIGHT: RGBColor = RGBColor(0, 158, 115);

/// The trials' column beside their diameter's mean and error bar \[mm\], so that neither
/// hides the other.
const TRIAL_OFFSET_MM: f64 = 1.2;

/// Fig. 4(a): every trial's peak force (filled grey; hollow black where the strips did not grip,
/// each such diameter labelled with its count), drawn 1.2 mm left of its diameter; the
/// per-diameter mean with ±1σ error bars (blue); the least-squares split log-normal (vermillion)
/// over the diameters tested, with its RMS residual; the model's static capacity at the
/// reference friction (black, thin); the drone's weight (green) and the gripping range where the
/// fit is at least the weight (dashed, labelled), marked as the calibration it is. The legend
/// and the notes are in a column to the right of the data.
///
/// # Errors
/// No font, or the file could not be written.
pub fn pull_test(path: &Path, study: &PullStudy) -> Result<(), Plot> {
    font()?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Plot(format!("{}: {e}", dir.display())))?;
    }
    let root = BitMapBackend::new(path, PULL_TEST_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let config = &study.config;
    let title = format!(
        "Static pull test (Fig. 4a, simulated): {} pulls ({} diameters × {} trial{}), seed {}, \
         gauge {:.1} mm/s",
        study.trials.len(),
        config.diameters.len(),
        config.trials,
        if config.trials == 1 { "" } else { "s" },
        config.seed,
        config.gauge_speed * 1e3,
    );
    let root = root.titled(&title, ("sans-serif", 20)).map_err(err)?;
    let (plot_area, legend) = root.split_horizontally(900);
    let (d_data_lo, d_data_hi) = config
        .diameters
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &d| {
            (lo.min(d * 1e3), hi.max(d * 1e3))
        });
    let d_lo = (d_data_lo - 5.0).min(25.0);
    let d_hi = (d_data_hi + 5.0).max(95.0);
    let f_hi = study
        .trials
        .iter()
        .map(|t| t.peak_force)
        .fold(study.weight, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(d_lo..d_hi, 0.0..f_hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("perch diameter [mm]")
        .y_desc("pull-out force (gauge peak hold) [N]")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    // Smooth curves: 0.02 mm steps over [from, to] mm.
    let curve = |f: &dyn Fn(f64) -> f64, from: f64, to: f64| -> Vec<(f64, f64)> {
        let n = (((to - from) / 0.02).ceil() as usize).max(2);
        (0..=n)
            .map(|i| from + (to - from) * i as f64 / n as f64)
            .map(|d| (d, f(d / 1e3)))
            .collect()
    };
    if let Some(model) = super::pull_test::nominal_model(config) {
        chart
            .draw_series(LineSeries::new(
                curve(&|d| model.capacity(d), d_lo, d_hi),
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
    }
    chart
        .draw_series(LineSeries::new(
            vec![(d_lo, study.weight), (d_hi, study.weight)],
            WEIGHT.stroke_width(2),
        ))
        .map_err(err)?;
    // The gripping range: dashed verticals from the axis to the weight, each labelled with its
    // diameter, and a bracket between them.
    if let Some((a, b)) = study.operational_range {
        let (a, b) = (a * 1e3, b * 1e3);
        for d in [a, b] {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(d, 0.0), (d, study.weight)],
                    7,
                    5,
                    FIT.stroke_width(2),
                ))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((d, study.weight * 0.12))
                        + Text::new(
                            format!("{d:.1} mm"),
                            (6, -8),
                            ("sans-serif", 15).into_font().color(&FIT),
                        ),
                ))
                .map_err(err)?;
        }
        let y = study.weight * 0.3;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(a, y), (b, y)],
                FIT.stroke_width(1),
            )))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((0.5 * (a + b), y))
                    + Text::new(
                        format!("gripping range (fit ≥ weight): {a:.1}–{b:.1} mm"),
                        (-150, -22),
                        ("sans-serif", 15).into_font().color(&FIT),
                    ),
            ))
            .map_err(err)?;
    }
    for s in &study.summaries {
        let x = s.diameter * 1e3;
        let (lo, hi) = ((s.mean - s.std).max(0.0), s.mean + s.std);
        chart
            .draw_series([
                PathElement::new(vec![(x, lo), (x, hi)], MEAN.stroke_width(2)),
                PathElement::new(vec![(x - 0.8, lo), (x + 0.8, lo)], MEAN.stroke_width(2)),
                PathElement::new(vec![(x - 0.8, hi), (x + 0.8, hi)], MEAN.stroke_width(2)),
            ])
            .map_err(err)?;
    }
    chart
        .draw_series(
            study
                .summaries
                .iter()
                .map(|s| Circle::new((s.diameter * 1e3, s.mean), 5, MEAN.filled())),
        )
        .map_err(err)?;
    if let Some(fit) = &study.fit {
        chart
            .draw_series(LineSeries::new(
                curve(&|d| fit.capacity(d), d_data_lo, d_data_hi),
                FIT.stroke_width(2),
            ))
            .map_err(err)?;
        // Where the fit peaks (between specimens: the legend column says why).
        let peak = (fit.peak_diameter() * 1e3, fit.peak_force());
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(peak)
                    + Cross::new((0, 0), 5, FIT.stroke_width(2))
                    + Text::new(
                        format!("fit's peak, {:.1} mm", peak.0),
                        (-135, -8),
                        ("sans-serif", 14).into_font().color(&FIT),
                    ),
            ))
            .map_err(err)?;
    }
    // Trials last, so that no marker hides them: gripped filled, not gripped hollow (drawn
    // larger, on top), each diameter with failures labelled with their count.
    chart
        .draw_series(
            study
                .trials
                .iter()
                .filter(|t| t.outcome != TrialOutcome::NotGripped)
                .map(|t| {
                    Circle::new(
                        (
                            t.setup.nominal_diameter * 1e3 - TRIAL_OFFSET_MM,
                            t.peak_force,
                        ),
                        3,
                        TRIAL.filled(),
                    )
                }),
        )
        .map_err(err)?;
    for s in study.summaries.iter() {
        let failed: Vec<&super::pull_test::TrialResult> = study
            .trials
            .iter()
            .filter(|t| {
                t.outcome == TrialOutcome::NotGripped
                    && t.setup.nominal_diameter.to_bits() == s.diameter.to_bits()
            })
            .collect();
        if failed.is_empty() {
            continue;
        }
        let x = s.diameter * 1e3 - TRIAL_OFFSET_MM;
        chart
            .draw_series(
                failed
                    .iter()
                    .map(|t| Circle::new((x, t.peak_force), 5, FAILED.stroke_width(2))),
            )
            .map_err(err)?;
        let total = failed.len() + s.gripped;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((x, 0.0))
                    + Text::new(
                        format!("{}/{total} did not grip", failed.len()),
                        (-10, -28),
                        ("sans-serif", 14),
                    ),
            ))
            .map_err(err)?;
    }
    pull_test_legend(&legend, study)?;
    root.present().map_err(err)
}

/// The size of [`pull_test`]'s figure \[px\].
pub const PULL_TEST_SIZE: (u32, u32) = (1300, 680);

/// `text` in lines of at most `width` characters, broken at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split_whitespace() {
        let line = lines.last_mut().expect("one line at least");
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(word.to_string());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

/// The legend column of [`pull_test`]: one entry per drawn element, then the notes (the fit's
/// residual and where it peaks, and the calibration behind the range).
fn pull_test_legend(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    study: &PullStudy,
) -> Result<(), Plot> {
    let font = ("sans-serif", 15).into_font();
    let small = ("sans-serif", 14).into_font();
    let mut y = 40;
    let mut entry = |marker: &dyn Fn(i32) -> Result<(), Plot>, text: &str| -> Result<(), Plot> {
        marker(y)?;
        area.draw(&Text::new(text.to_string(), (48, y - 9), font.clone()))
            .map_err(err)?;
        y += 24;
        Ok(())
    };
    let line = |color: RGBColor, width: u32| {
        move |y: i32| -> Result<(), Plot> {
            area.draw(&PathElement::new(
                vec![(10, y), (40, y)],
                color.stroke_width(width),
            ))
            .map_err(err)
        }
    };
    entry(
        &|y| {
            area.draw(&Circle::new((25, y), 3, TRIAL.filled()))
                .map_err(err)
        },
        "trial, strips gripped",
    )?;
    entry(
        &|y| {
            area.draw(&Circle::new((25, y), 5, FAILED.stroke_width(2)))
                .map_err(err)
        },
        "trial, strips did not grip (0 N)",
    )?;
    entry(
        &|y| {
            area.draw(&Circle::new((25, y), 5, MEAN.filled()))
                .map_err(err)?;
            area.draw(&PathElement::new(
                vec![(25, y - 10), (25, y + 10)],
                MEAN.stroke_width(2),
            ))
            .map_err(err)
        },
        "mean ± 1σ of the trials",
    )?;
    entry(&line(FIT, 2), "fit: split log-normal")?;
    entry(&line(BLACK, 1), "model F(d), reference friction")?;
    entry(
        &line(WEIGHT, 2),
        &format!("drone weight m g = {:.2} N", study.weight),
    )?;
    entry(
        &|y| {
            for (a, b) in [(10, 20), (27, 37)] {
                area.draw(&PathElement::new(vec![(a, y), (b, y)], FIT.stroke_width(2)))
                    .map_err(err)?;
            }
            Ok(())
        },
        "gripping range: fit ≥ weight",
    )?;
    let mut paragraphs: Vec<String> = vec![format!(
        "Trials are drawn {TRIAL_OFFSET_MM} mm left of their diameter, clear of the mean."
    )];
    if let Some(fit) = &study.fit {
        let points = study.fit_points();
        paragraphs.push(format!(
            "Fit: least squares on all {} readings (zeros included) over the diameters tested; \
             RMS residual {:.2} N.",
            points.len(),
            super::fit::rms_residual(fit, &points)
        ));
        let peak = fit.peak_diameter();
        let mut text = format!(
            "The fit peaks at {:.1} mm ({:.1} N)",
            peak * 1e3,
            fit.peak_force()
        );
        let between = study
            .summaries
            .iter()
            .all(|s| (s.diameter - peak).abs() > 0.5e-3);
        if between {
            text.push_str(", between specimens");
        }
        let largest_mean = study
            .summaries
            .iter()
            .max_by(|a, b| a.mean.total_cmp(&b.mean))
            .map(|s| s.diameter);
        let zeros_below = study
            .trials
            .iter()
            .filter(|t| t.outcome == TrialOutcome::NotGripped && t.setup.nominal_diameter < peak)
            .map(|t| t.setup.nominal_diameter)
            .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
        match (zeros_below, largest_mean) {
            (Some(zero), Some(top)) if peak < top - 2.5e-3 => text.push_str(&format!(
                ": its one left width (σ_L = {:.3}) must fall to the 0 N readings at {:.0} mm, \
                 so its peak lies left of the largest mean (at {:.0} mm). That is the fit's \
                 shape, not a measured peak.",
                fit.sigma_left(),
                zero * 1e3,
                top * 1e3
            )),
            _ => text.push('.'),
        }
        paragraphs.push(text);
    }
    paragraphs.push(
        "Calibrated, not a result: the capacity F(d) is calibrated to equal the drone's weight \
         at 35 and 85 mm (the paper's range), so the range the fit cuts reproduces it by \
         construction."
            .into(),
    );
    let mut notes: Vec<String> = Vec::new();
    for p in &paragraphs {
        notes.extend(wrap(p, 40));
        notes.push(String::new());
    }
    y += 14;
    for note in &notes {
        area.draw(&Text::new(note.as_str(), (10, y - 8), small.clone()))
            .map_err(err)?;
        y += 20;
    }
    Ok(())
}

/// Histograms of trigger-to-contact and trigger-to-locked times (4 ms bins) with the paper's
/// 100 ms line; the caption says that the times follow from the mechanism's estimated
/// `ω_n`, `ζ` and servo latency (a consequence of those estimates, not a validation).
///
/// # Errors
/// No font, or the file could not be written.
pub fn closure_times(path: &Path, study: &ClosureStudy) -> Result<(), Plot> {
    font()?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Plot(format!("{}: {e}", dir.display())))?;
    }
    let root = BitMapBackend::new(path, (1000, 550)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    // 4 ms bins over 0–160 ms: wide enough that a few thousand samples give smooth counts.
    let (bins, width_ms) = (40usize, 4.0);
    let count = |times: &mut dyn Iterator<Item = f64>| -> Vec<u32> {
        let mut h = vec![0u32; bins];
        for t in times {
            let i = (t * 1e3 / width_ms).floor();
            if i >= 0.0 && (i as usize) < bins {
                h[i as usize] += 1;
            }
        }
        h
    };
    let contact = count(&mut study.samples.iter().filter_map(|s| s.trigger_to_contact));
    let locked = count(&mut study.samples.iter().filter_map(|s| s.trigger_to_locked));
    let top = f64::from(
        contact
            .iter()
            .chain(&locked)
            .copied()
            .max()
            .unwrap_or(1)
            .max(1),
    ) * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Closure timing, {} simulated triggers, seed {} (from the estimated ω_n, ζ and \
                 latency: not a validation)",
                study.samples.len(),
                study.seed
            ),
            ("sans-serif", 17),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..bins as f64 * width_ms, 0.0..top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time after trigger [ms]")
        .y_desc(format!("samples per {width_ms} ms"))
        .draw()
        .map_err(err)?;
    let steps = |h: &[u32]| -> Vec<(f64, f64)> {
        h.iter()
            .enumerate()
            .flat_map(|(i, &n)| {
                let x = i as f64 * width_ms;
                [(x, f64::from(n)), (x + width_ms, f64::from(n))]
            })
            .collect()
    };
    chart
        .draw_series(LineSeries::new(steps(&contact), MEAN.stroke_width(2)))
        .map_err(err)?
        .label("trigger → contact")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], MEAN.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(steps(&locked), FIT.stroke_width(2)))
        .map_err(err)?
        .label("trigger → locked (capacity ≥ weight)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], FIT.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            vec![(100.0, 0.0), (100.0, top)],
            WEIGHT.stroke_width(2),
        ))
        .map_err(err)?
        .label("the paper's claim: within 100 ms")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], WEIGHT.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}
