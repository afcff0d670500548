//! PNG figures of the mechanism experiments with `plotters`: the pull test (the paper's
//! Fig. 4a) and the closure-time distribution.

use std::path::Path;

use perch_model::GripCapacity;
use plotters::prelude::*;

use super::closure::ClosureStudy;
use super::pull_test::{PullStudy, TrialOutcome};
use crate::report::figures::{Plot, err, font};

const TRIAL: RGBColor = RGBColor(150, 150, 150);
const MEAN: RGBColor = RGBColor(40, 110, 200);
const FIT: RGBColor = RGBColor(200, 60, 40);
const WEIGHT: RGBColor = RGBColor(30, 150, 60);

/// Fig. 4(a): every trial's peak force (grey), the per-diameter mean with ±1σ error bars (blue),
/// the fitted curve (red), the model's static capacity at the reference friction (black, thin),
/// the drone's weight (green) and the operational range it cuts from the fit.
///
/// # Errors
/// No font, or the file could not be written.
pub fn pull_test(path: &Path, study: &PullStudy) -> Result<(), Plot> {
    font()?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Plot(format!("{}: {e}", dir.display())))?;
    }
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let d_lo = 25.0;
    let d_hi = 95.0;
    let f_hi = study
        .trials
        .iter()
        .map(|t| t.peak_force)
        .fold(study.weight, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Static pull test (Fig. 4a, simulated): peak-hold force vs perch diameter",
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(d_lo..d_hi, 0.0..f_hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("perch diameter [mm]")
        .y_desc("pull-out force [N]")
        .draw()
        .map_err(err)?;
    let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        (0..=700)
            .map(|i| d_lo + (d_hi - d_lo) * f64::from(i) / 700.0)
            .map(|d| (d, f(d / 1e3)))
            .collect()
    };
    if let Some(model) = super::pull_test::nominal_model(&study.config) {
        chart
            .draw_series(LineSeries::new(
                curve(&|d| model.capacity(d)),
                BLACK.stroke_width(1),
            ))
            .map_err(err)?
            .label("model F(d), reference friction")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    }
    chart
        .draw_series(study.trials.iter().map(|t| {
            let style = if t.outcome == TrialOutcome::NotGripped {
                TRIAL.stroke_width(1)
            } else {
                TRIAL.filled()
            };
            Circle::new((t.setup.nominal_diameter * 1e3, t.peak_force), 3, style)
        }))
        .map_err(err)?
        .label("trials (hollow: strips did not grip)")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, TRIAL.filled()));
    for s in &study.summaries {
        let x = s.diameter * 1e3;
        let (lo, hi) = (s.mean - s.std, s.mean + s.std);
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
        .map_err(err)?
        .label("mean ± 1σ")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, MEAN.filled()));
    if let Some(fit) = &study.fit {
        chart
            .draw_series(LineSeries::new(
                curve(&|d| fit.capacity(d)),
                FIT.stroke_width(3),
            ))
            .map_err(err)?
            .label("fit (split log-normal)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], FIT.stroke_width(3)));
    }
    chart
        .draw_series(LineSeries::new(
            vec![(d_lo, study.weight), (d_hi, study.weight)],
            WEIGHT.stroke_width(2),
        ))
        .map_err(err)?
        .label(format!("drone weight {:.2} N (2.7 kg)", study.weight))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], WEIGHT.stroke_width(2)));
    if let Some((a, b)) = study.operational_range {
        for d in [a, b] {
            chart
                .draw_series(LineSeries::new(
                    vec![(d * 1e3, 0.0), (d * 1e3, study.weight)],
                    WEIGHT.stroke_width(1),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series([Text::new(
                format!("range {:.1}–{:.1} mm (paper 35–85)", a * 1e3, b * 1e3),
                (a * 1e3 + 1.0, study.weight * 0.5),
                ("sans-serif", 16),
            )])
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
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
                "Closure timing, {} simulated triggers (from the estimated ω_n, ζ and latency: \
                 not a validation)",
                study.samples.len()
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
