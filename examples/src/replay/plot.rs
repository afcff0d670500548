//! The replay's PNG figure with `plotters`: the altitude, the climb rate of each observer
//! against the references and the baseline, and each `σ̂` against `ÿ − ν`.

use std::path::Path;

use plotters::prelude::*;

use super::Replay;
use crate::report::figures::{COLORS, Plot, err, font};

const REFERENCE: RGBColor = RGBColor(0, 0, 0);
const EKF: RGBColor = RGBColor(140, 140, 140);
const BASELINE: RGBColor = RGBColor(200, 200, 200);

/// One line of a panel.
struct Line<'a> {
    label: String,
    values: &'a [f64],
    color: RGBColor,
    width: u32,
}

/// Three stacked panels over the whole grid: altitude, climb rate, disturbance.
///
/// # Errors
/// No font, or the file could not be written.
pub fn replay(path: &Path, replay: &Replay) -> Result<(), Plot> {
    font()?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Plot(format!("{}: {e}", dir.display())))?;
    }
    let root = BitMapBackend::new(path, (1100, 950)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let title = format!(
        "Replay of {} (signal {}): the three EHGOs on the vertical channel",
        replay
            .path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        match replay.settings.signal {
            super::Signal::Z => "z",
            super::Signal::Baro => "baro",
        }
    );
    let root = root.titled(&title, ("sans-serif", 22)).map_err(err)?;
    let areas = root.split_evenly((3, 1));
    let observers = |values: fn(&super::Track) -> &[f64]| -> Vec<Line<'_>> {
        replay
            .tracks
            .iter()
            .enumerate()
            .map(|(i, t)| Line {
                label: t.kind.name().into(),
                values: values(t),
                color: COLORS[i % COLORS.len()],
                width: 2,
            })
            .collect()
    };
    let mut rate = vec![
        Line {
            label: "finite difference (causal)".into(),
            values: &replay.finite_difference,
            color: BASELINE,
            width: 1,
        },
        Line {
            label: "the EKF's vz".into(),
            values: &replay.ekf_rate,
            color: EKF,
            width: 2,
        },
    ];
    rate.extend(observers(|t| &t.rate));
    rate.push(Line {
        label: "smoothed derivative (zero phase)".into(),
        values: &replay.smoothed_rate,
        color: REFERENCE,
        width: 2,
    });
    let mut disturbance = observers(|t| &t.disturbance);
    disturbance.push(Line {
        label: "ÿ − ν (smoothed)".into(),
        values: &replay.gap,
        color: REFERENCE,
        width: 2,
    });
    let altitude = vec![Line {
        label: "measurement (held)".into(),
        values: &replay.measurement,
        color: REFERENCE,
        width: 2,
    }];
    let panels = [
        ("altitude, up [m]", altitude),
        ("climb rate [m/s]", rate),
        ("estimated disturbance [m/s²]", disturbance),
    ];
    for (area, (label, lines)) in areas.iter().zip(panels) {
        panel(area, replay, label, &lines)?;
    }
    root.present().map_err(err)
}

fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    replay: &Replay,
    label: &str,
    lines: &[Line<'_>],
) -> Result<(), Plot> {
    let t = &replay.t;
    let (t0, t1) = (t[0], t[t.len() - 1]);
    // The range over the settled part, so that the start-up transient does not flatten it.
    let (lo, hi) = lines
        .iter()
        .flat_map(|l| l.values[replay.first..].iter())
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (-1.0, 1.0)
    };
    let pad = 0.08 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("log time [s]")
        .y_desc(label)
        .draw()
        .map_err(err)?;
    for line in lines {
        let color = line.color;
        let width = line.width;
        let points: Vec<(f64, f64)> = t
            .iter()
            .zip(line.values)
            .filter(|(_, v)| v.is_finite())
            .map(|(&t, &v)| (t, v.clamp(lo, hi)))
            .collect();
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(width)))
            .map_err(err)?
            .label(line.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}
