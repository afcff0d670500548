//! PNG figures with `plotters`: the attitude comparison around the impact (the paper's
//! Fig. 7), position under the wind (Fig. 8) and the trajectories (Fig. 9).

use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;

use crate::mission::MissionResult;
use crate::scenario::layout;
use crate::study::{Cell, ImpactCell, ParetoPoint};

pub(crate) const COLORS: [RGBColor; 5] = [
    RGBColor(200, 60, 40),
    RGBColor(40, 110, 200),
    RGBColor(30, 150, 60),
    RGBColor(150, 60, 180),
    RGBColor(220, 150, 20),
];

/// Registers a system TrueType font for the figures' text (DejaVu Sans on Debian).
pub(crate) fn font() -> Result<(), Plot> {
    static READY: OnceLock<Result<(), Plot>> = OnceLock::new();
    READY
        .get_or_init(|| {
            let candidates = [
                "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                "/usr/share/fonts/dejavu/DejaVuSans.ttf",
                "/usr/share/fonts/TTF/DejaVuSans.ttf",
                "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
            ];
            let bytes = candidates
                .iter()
                .find_map(|p| std::fs::read(p).ok())
                .ok_or_else(|| Plot("no TrueType font found (install fonts-dejavu-core)".into()))?;
            let leaked: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, leaked)
                .map_err(|_| Plot("the font file could not be parsed".into()))
        })
        .clone()
}

/// A plotting failure, in the plotting library's words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plot(pub String);

impl std::fmt::Display for Plot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Plot {}

pub(crate) fn err(e: impl std::fmt::Display) -> Plot {
    Plot(e.to_string())
}

/// What a time-series figure marks: a shaded span (a statistics window) or a vertical line
/// (an event), with its label.
enum Mark {
    Span(f64, f64, &'static str),
    Line(f64, &'static str),
    Dashed(f64, &'static str),
}

/// The light colour of a shaded span and the one of an event line (readable in grey scale).
const SPAN: RGBColor = RGBColor(225, 225, 225);
const EVENT: RGBColor = RGBColor(90, 90, 90);

/// What [`panels`] draws: the panels' labels, the window and its axis, the smallest half-span of a panel's y-axis (so that a panel of noise is not drawn
/// as a swing), and the marks.
struct Panels<'a> {
    title: String,
    window: (f64, f64),
    x_label: &'a str,
    labels: &'a [&'a str],
    min_half_span: f64,
    marks: &'a [Mark],
}

/// A figure of stacked panels, one line per result over the window, the y-axis scaled to the
/// data inside it, the marks behind the lines, and one legend (families and marks) in a
/// column to the right of the data.
fn panels(
    path: &Path,
    spec: &Panels<'_>,
    results: &[MissionResult],
    points: &dyn Fn(usize, usize) -> Vec<(f64, f64)>,
) -> Result<(), Plot> {
    font()?;
    let rows = spec.labels.len() as u32;
    let root = BitMapBackend::new(path, (1200, panel_height(rows) * rows + 60)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&spec.title, ("sans-serif", 20)).map_err(err)?;
    let (plots, legend) = root.split_horizontally(1000);
    let (w0, w1) = spec.window;
    for (panel, (area, label)) in plots
        .split_evenly((spec.labels.len(), 1))
        .iter()
        .zip(spec.labels)
        .enumerate()
    {
        let series: Vec<Vec<(f64, f64)>> = (0..results.len())
            .map(|i| {
                points(i, panel)
                    .into_iter()
                    .filter(|&(t, v)| t >= w0 && t <= w1 && v.is_finite())
                    .collect()
            })
            .collect();
        let (lo, hi) = series
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
        let (mid, half) = if lo.is_finite() && hi >= lo {
            (0.5 * (lo + hi), (0.5 * (hi - lo)).max(spec.min_half_span))
        } else {
            (0.0, spec.min_half_span)
        };
        let (lo, hi) = (mid - 1.08 * half, mid + 1.08 * half);
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(38)
            .y_label_area_size(70)
            .build_cartesian_2d(w0..w1, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(spec.x_label)
            .y_desc(*label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        for mark in spec.marks {
            match *mark {
                Mark::Span(from, to, _) => {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(from.max(w0), lo), (to.min(w1), hi)],
                            SPAN.filled(),
                        )))
                        .map_err(err)?;
                }
                Mark::Line(at, _) => {
                    chart
                        .draw_series(LineSeries::new(
                            vec![(at, lo), (at, hi)],
                            EVENT.stroke_width(2),
                        ))
                        .map_err(err)?;
                }
                Mark::Dashed(at, _) => {
                    chart
                        .draw_series(DashedLineSeries::new(
                            vec![(at, lo), (at, hi)],
                            8,
                            6,
                            EVENT.stroke_width(2),
                        ))
                        .map_err(err)?;
                }
            }
        }
        for (i, points) in series.into_iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))
                .map_err(err)?;
        }
    }
    // The legend column: one entry per family, then one per mark.
    let style = ("sans-serif", 16).into_font();
    let mut y = family_lines(&legend, &result_colors(results))?;
    for mark in spec.marks {
        match *mark {
            Mark::Span(_, _, label) => {
                legend
                    .draw(&Rectangle::new([(10, y - 8), (40, y + 8)], SPAN.filled()))
                    .map_err(err)?;
                legend
                    .draw(&Text::new(label, (48, y - 9), style.clone()))
                    .map_err(err)?;
            }
            Mark::Line(_, label) => {
                legend
                    .draw(&PathElement::new(
                        vec![(25, y - 10), (25, y + 10)],
                        EVENT.stroke_width(2),
                    ))
                    .map_err(err)?;
                legend
                    .draw(&Text::new(label, (48, y - 9), style.clone()))
                    .map_err(err)?;
            }
            Mark::Dashed(_, label) => {
                for (a, b) in [(y - 10, y - 4), (y + 2, y + 8)] {
                    legend
                        .draw(&PathElement::new(
                            vec![(25, a), (25, b)],
                            EVENT.stroke_width(2),
                        ))
                        .map_err(err)?;
                }
                legend
                    .draw(&Text::new(label, (48, y - 9), style.clone()))
                    .map_err(err)?;
            }
        }
        y += 26;
    }
    root.present().map_err(err)
}

/// The height of one of `rows` stacked panels \[px\]: lower when there are more than four.
fn panel_height(rows: u32) -> u32 {
    if rows > 4 { 200 } else { 260 }
}

/// A result's trace as (t − `offset`, `value` of the row) points.
fn trace_points(
    r: &MissionResult,
    offset: f64,
    value: impl Fn(&crate::record::TraceRow) -> f64,
) -> Vec<(f64, f64)> {
    r.trace
        .iter()
        .map(|row| (row.t - offset, value(row)))
        .collect()
}

/// "seed S, one mission per family" for a caption (the seed of the first result).
fn seed_caption(results: &[MissionResult]) -> String {
    results.first().map_or_else(String::new, |r| {
        format!("; seed {}, one mission per family", r.scenario.seed)
    })
}

/// Fig. 7: attitude around the perch impact, the attitude itself (roll, pitch, yaw) and its
/// error against the set-point frozen at contact (the impact table's measure and its own
/// frozen set-point, [`MissionResult::frozen_setpoint_deg`]), each
/// family on its own contact time, at every physics step
/// ([`MissionResult::contact_window`]); a result without that window (no contact) is drawn
/// from its 100 Hz trace.
///
/// # Errors
/// No font, or the file could not be written.
pub fn attitude_around_impact(dir: &Path, results: &[MissionResult]) -> Result<(), Plot> {
    // Each controller on its own contact time (a retry shifts it).
    let offsets: Vec<f64> = results
        .iter()
        .map(|r| {
            r.metrics
                .contact_time
                .unwrap_or(layout::START_APPROACH + 2.0)
        })
        .collect();
    // The set-point frozen at contact, the impact metrics' own (the trace row nearest the
    // contact without one).
    let frozen: Vec<nalgebra::Vector3<f64>> = results
        .iter()
        .zip(&offsets)
        .map(|(r, &t0)| {
            r.frozen_setpoint_deg.unwrap_or_else(|| {
                r.trace
                    .iter()
                    .min_by(|a, b| (a.t - t0).abs().total_cmp(&(b.t - t0).abs()))
                    .map_or_else(nalgebra::Vector3::zeros, |row| row.euler_setpoint_deg)
            })
        })
        .collect();
    let marks = [
        Mark::Span(
            -layout::IMPACT_WINDOW.0,
            layout::IMPACT_WINDOW.1,
            "Table I window",
        ),
        Mark::Line(0.0, "contact"),
        Mark::Dashed(layout::SETTLE, "loops off, spin-down"),
    ];
    let rate = results
        .iter()
        .find(|r| !r.contact_window.is_empty())
        .map_or_else(
            || "the 100 Hz trace".to_string(),
            |r| format!("every {} Hz physics step", r.scenario.rates.physics),
        );
    let spec = Panels {
        title: format!(
            "Attitude, and attitude − set-point frozen at contact (Fig. 7), {rate}{}",
            seed_caption(results)
        ),
        window: (-1.0, 1.5),
        x_label: "t − t_contact [s]",
        labels: &[
            "roll [deg]",
            "pitch [deg]",
            "yaw [deg]",
            "roll − frozen [deg]",
            "pitch − frozen [deg]",
            "yaw − frozen [deg]",
        ],
        min_half_span: 0.5,
        marks: &marks,
    };
    panels(
        &dir.join("fig7_attitude_impact.png"),
        &spec,
        results,
        &|i, panel| {
            // The attitude itself, or its error against the frozen set-point (yaw's wrapped
            // into [−180°, 180°] as the impact table measures it: 180° itself only by rounding).
            let (axis, value): (usize, &dyn Fn(f64) -> f64) = match panel {
                0..3 => (panel, &|deg| deg),
                5 => (2, &|deg| {
                    (deg - frozen[i][2] + 180.0).rem_euclid(360.0) - 180.0
                }),
                3 | 4 => (panel - 3, &|deg| deg - frozen[i][panel - 3]),
                _ => unreachable!("Fig. 7 has six panels"),
            };
            let r = &results[i];
            if r.contact_window.is_empty() {
                trace_points(r, offsets[i], |row| value(row.euler_deg[axis]))
            } else {
                r.contact_window
                    .iter()
                    .map(|s| (s.t - offsets[i], value(s.euler_deg[axis])))
                    .collect()
            }
        },
    )
}

/// Fig. 8: position error under the fan's gust over the Table I window, and the wind at the
/// drone.
///
/// # Errors
/// No font, or the file could not be written.
pub fn position_under_wind(dir: &Path, results: &[MissionResult]) -> Result<(), Plot> {
    let (w0, w1) = layout::WIND_WINDOW;
    let marks = [Mark::Span(w0, w1, "Table I window")];
    let spec = Panels {
        title: format!(
            "Position error under the fan gust (Fig. 8){}",
            seed_caption(results)
        ),
        // From the start of the statistics window (the arrival at the station before it would
        // set the scale) to half a second after its end.
        window: (w0, w1 + 0.5),
        x_label: "t [s]",
        labels: &[
            "x error [cm]",
            "y error [cm] (gust axis)",
            "z error [cm]",
            "wind at the drone [m/s]",
        ],
        min_half_span: 1.0,
        marks: &marks,
    };
    panels(
        &dir.join("fig8_position_wind.png"),
        &spec,
        results,
        &|i, axis| {
            trace_points(&results[i], 0.0, |row| match axis {
                3 => row.wind.norm(),
                _ => 100.0 * (row.position[axis] - row.reference[axis]),
            })
        },
    )
}

/// Fig. 9: the trajectories in two views at one scale (side: x forward, z up; top: x
/// forward, y across), with the perch, the fan, the wind station, take-off and landing.
///
/// # Errors
/// No font, or the file could not be written.
pub fn trajectory(dir: &Path, results: &[MissionResult]) -> Result<(), Plot> {
    font()?;
    let path = dir.join("fig9_trajectory.png");
    let root = BitMapBackend::new(&path, (1200, 1060)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(
            &format!(
                "Perching mission trajectories (Fig. 9), one scale in both views{}",
                seed_caption(results)
            ),
            ("sans-serif", 20),
        )
        .map_err(err)?;
    let (views, legend) = root.split_horizontally(1000);
    let (side, top) = views.split_vertically(330);
    // Equal scale: both views plot 8.5 m of x across the same width, and their heights are
    // cut to the same metres per pixel (about 108 px/m).
    let x = -0.5..8.0;
    let style = ("sans-serif", 14);
    let bar = layout::PERCH;
    let fan = layout::FAN_ORIGIN;
    let station = layout::WIND_STATION;
    let landing = layout::LANDING;
    let radius = 0.025;
    {
        let mut chart = ChartBuilder::on(&side)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x.clone(), -0.1..2.4)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x [m] (forward)")
            .y_desc("z [m] (up)")
            .label_style(style)
            .draw()
            .map_err(err)?;
        // The bar seen end-on: a circle of the perch's radius.
        chart
            .draw_series(std::iter::once(Circle::new(
                (bar[0], bar[2]),
                ((radius * 108.0) as i32).max(3),
                BLACK.filled(),
            )))
            .map_err(err)?;
        for (i, r) in results.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    r.trace.iter().map(|row| (row.position.x, row.position.z)),
                    color.stroke_width(2),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (station[0], station[2]),
                8,
                EVENT.filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Cross::new(
                (landing[0], landing[2].max(0.0)),
                7,
                EVENT.stroke_width(3),
            )))
            .map_err(err)?;
    }
    {
        let mut chart = ChartBuilder::on(&top)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x, -4.6..1.05)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x [m] (forward)")
            .y_desc("y [m] (across)")
            .label_style(style)
            .draw()
            .map_err(err)?;
        // The bar from above, and the fan blowing along +y from its exit.
        chart
            .draw_series(LineSeries::new(
                vec![(bar[0], -0.4), (bar[0], 0.4)],
                BLACK.stroke_width(4),
            ))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                vec![(fan[0], fan[1]), (fan[0], fan[1] + 1.0)],
                EVENT.stroke_width(3),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(fan[0] - 0.3, fan[1] - 0.15), (fan[0] + 0.3, fan[1])],
                EVENT.filled(),
            )))
            .map_err(err)?;
        for (i, r) in results.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    r.trace.iter().map(|row| (row.position.x, row.position.y)),
                    color.stroke_width(2),
                ))
                .map_err(err)?;
            if let Some(first) = r.trace.first() {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (first.position.x, first.position.y),
                        5,
                        color.filled(),
                    )))
                    .map_err(err)?;
            }
        }
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (station[0], station[1]),
                8,
                EVENT.filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Cross::new(
                (landing[0], landing[1]),
                7,
                EVENT.stroke_width(3),
            )))
            .map_err(err)?;
    }
    let font = ("sans-serif", 16).into_font();
    let mut y = family_lines(&legend, &result_colors(results))?;
    for label in [
        "● take-off (top view)",
        "▲ wind station",
        "× landing pad",
        "■ fan, blowing +y",
        "black: the perch bar",
    ] {
        legend
            .draw(&Text::new(label, (10, y - 9), font.clone()))
            .map_err(err)?;
        y += 26;
    }
    root.present().map_err(err)
}

/// All three figures.
///
/// # Errors
/// The first figure that failed.
pub fn all(dir: &Path, results: &[MissionResult]) -> Result<(), Plot> {
    std::fs::create_dir_all(dir).map_err(|e| Plot(format!("{}: {e}", dir.display())))?;
    attitude_around_impact(dir, results)?;
    position_under_wind(dir, results)?;
    trajectory(dir, results)
}

/// Each result's family with the colour its lines are drawn in (by position).
fn result_colors(results: &[MissionResult]) -> Vec<(String, RGBColor)> {
    results
        .iter()
        .enumerate()
        .map(|(i, r)| (r.family.to_string(), COLORS[i % COLORS.len()]))
        .collect()
}

/// The top of a legend column: a coloured line and a name per entry; returns the height
/// below them (after a gap) where the column's notes start.
fn family_lines(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    entries: &[(String, RGBColor)],
) -> Result<i32, Plot> {
    let font = ("sans-serif", 16).into_font();
    let mut y = 40;
    for (name, color) in entries {
        area.draw(&PathElement::new(
            vec![(10, y), (40, y)],
            color.stroke_width(3),
        ))
        .map_err(err)?;
        area.draw(&Text::new(name.as_str(), (48, y - 9), font.clone()))
            .map_err(err)?;
        y += 26;
    }
    Ok(y + 14)
}

/// The legend column of the study figures: a line per family (in the family's colour), then
/// text lines.
fn legend_column(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    families: &[crate::Family],
    notes: &[&str],
) -> Result<(), Plot> {
    let entries: Vec<(String, RGBColor)> = families
        .iter()
        .map(|f| (f.to_string(), COLORS[f.index() % COLORS.len()]))
        .collect();
    let font = ("sans-serif", 15).into_font();
    let mut y = family_lines(area, &entries)?;
    for note in notes {
        area.draw(&Text::new(*note, (10, y - 8), font.clone()))
            .map_err(err)?;
        y += 22;
    }
    Ok(())
}

/// The Pareto figure: per family, gust-axis error against tilt set-point noise, one point per
/// ratio (labelled with ρ beside it; hollow where a mission failed), the front of the
/// non-dominated points drawn, and the attitude error after contact against the ratio; the
/// legend in a column of its own.
///
/// # Errors
/// A missing font or a drawing error.
pub fn pareto(path: &Path, points: &[ParetoPoint]) -> Result<(), Plot> {
    font()?;
    let root = BitMapBackend::new(path, (1500, 620)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let seeds = points.first().map_or(0, |p| p.samples.len());
    let root = root
        .titled(
            &format!("Pareto scan: the same ρ in both loops, {seeds} seeds per point"),
            ("sans-serif", 20),
        )
        .map_err(err)?;
    let (plots, legend) = root.split_horizontally(1220);
    let (left, right) = plots.split_horizontally(680);
    let finite = |v: f64| v.is_finite();
    let max_of = |f: &dyn Fn(&ParetoPoint) -> f64| {
        points
            .iter()
            .map(f)
            .filter(|v| finite(*v))
            .fold(0.0_f64, f64::max)
            * 1.1
            + 1e-3
    };
    let x_hi = max_of(&|p| p.summary.tilt_noise_deg.estimate);
    let x_lo = points
        .iter()
        .map(|p| p.summary.tilt_noise_deg.estimate)
        .filter(|v| finite(*v) && *v > 0.0)
        .fold(f64::INFINITY, f64::min)
        .min(x_hi / 10.0)
        * 0.8;
    // The slowest designs' gust errors dwarf the rest: the axis stops at 30 cm.
    let y_hi = max_of(&|p| p.summary.gust_error_cm.estimate).min(30.0);
    let mut chart = ChartBuilder::on(&left)
        .caption(
            "gust-axis error against tilt set-point noise",
            ("sans-serif", 17),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x_lo..x_hi).log_scale(), 0.0..y_hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("tilt set-point noise [deg], log scale")
        .y_desc("mean |e| on the gust axis [cm]")
        .draw()
        .map_err(err)?;
    let families: Vec<crate::Family> = {
        let mut f: Vec<_> = points.iter().map(|p| p.family).collect();
        f.dedup();
        f
    };
    let inside = |x: f64, y: f64| finite(x) && finite(y) && y <= y_hi && x > 0.0;
    // The front (the report's `*` and `(*)`): every mission succeeded and no point beats it
    // on both axes with paired intervals; drawn first, as a grey band under the points.
    let mut front: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.summary.all_succeeded())
        .filter(|p| !points.iter().any(|q| crate::study::dominates(q, p)))
        .map(|p| {
            (
                p.summary.tilt_noise_deg.estimate,
                p.summary.gust_error_cm.estimate,
            )
        })
        .filter(|&(x, y)| inside(x, y))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(front, SPAN.stroke_width(12)))
        .map_err(err)?;
    for family in &families {
        let color = COLORS[family.index() % COLORS.len()];
        let series: Vec<&ParetoPoint> = points.iter().filter(|p| p.family == *family).collect();
        let line: Vec<(f64, f64)> = series
            .iter()
            .map(|p| {
                (
                    p.summary.tilt_noise_deg.estimate,
                    p.summary.gust_error_cm.estimate,
                )
            })
            .filter(|&(x, y)| inside(x, y))
            .collect();
        chart
            .draw_series(LineSeries::new(line, color.stroke_width(2)))
            .map_err(err)?;
        for p in &series {
            let (x, y) = (
                p.summary.tilt_noise_deg.estimate,
                p.summary.gust_error_cm.estimate,
            );
            if !inside(x, y) {
                continue;
            }
            let style = if p.summary.all_succeeded() {
                color.filled()
            } else {
                WHITE.filled()
            };
            let label = format!("{:.1}", p.rho);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((x, y))
                        + Circle::new((0, 0), 5, style)
                        + Circle::new((0, 0), 5, color.stroke_width(2))
                        + Text::new(
                            label,
                            (7, -16),
                            ("sans-serif", 12).into_font().color(&color),
                        ),
                ))
                .map_err(err)?;
        }
    }
    let r_hi = points.iter().map(|p| p.rho).fold(1.0_f64, f64::max) * 1.05;
    let i_hi = max_of(&|p| {
        p.summary
            .impact_error_deg
            .estimate
            .max(p.summary.quiet_error_deg.estimate)
    });
    let mut chart = ChartBuilder::on(&right)
        .caption(
            "attitude error after contact and before it",
            ("sans-serif", 17),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..r_hi, 0.0..i_hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("bandwidth ratio ρ (both loops)")
        .y_desc("roll/pitch − set-point frozen at contact, mean |e| [deg]")
        .draw()
        .map_err(err)?;
    for family in &families {
        let color = COLORS[family.index() % COLORS.len()];
        let impact: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.family == *family)
            .map(|p| (p.rho, p.summary.impact_error_deg.estimate))
            .filter(|(_, y)| finite(*y))
            .collect();
        let quiet: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.family == *family)
            .map(|p| (p.rho, p.summary.quiet_error_deg.estimate))
            .filter(|(_, y)| finite(*y))
            .collect();
        chart
            .draw_series(LineSeries::new(impact, color.stroke_width(2)))
            .map_err(err)?;
        chart
            .draw_series(DashedLineSeries::new(quiet, 6, 4, color.stroke_width(1)))
            .map_err(err)?;
    }
    legend_column(
        &legend,
        &families,
        &[
            "left: a point per ρ (labelled)",
            "  filled: every mission flew",
            "  hollow: some mission failed",
            "  grey band: the front (no",
            "  point beats it on both axes,",
            "  paired 95 % intervals)",
            "right: solid, the 1 s after",
            "  contact; dashed, a quiet 1 s",
            "  ending 0.25 s before it",
        ],
    )?;
    root.present().map_err(err)
}

/// Viridis (colour-blind safe, readable in grey scale) at `s` in \[0, 1\], from five anchors.
fn viridis(s: f64) -> RGBColor {
    const ANCHORS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let at = s * 4.0;
    let i = (at.floor() as usize).min(3);
    let f = at - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Heat maps of the success rate over the nominal/true mass and inertia ratios, one panel
/// per family (percent and seeds in every cell), with a colour bar.
///
/// # Errors
/// A missing font or a drawing error.
pub fn robustness(path: &Path, cells: &[Cell], families: &[crate::Family]) -> Result<(), Plot> {
    font()?;
    let mut mass: Vec<f64> = cells.iter().map(|c| c.mass_ratio).collect();
    mass.sort_by(f64::total_cmp);
    mass.dedup();
    let mut inertia: Vec<f64> = cells.iter().map(|c| c.inertia_ratio).collect();
    inertia.sort_by(f64::total_cmp);
    inertia.dedup();
    // Three panels a row; the colour bar takes the slot after the last family.
    let columns = 3_usize;
    let rows = (families.len() + 1).div_ceil(columns).max(1);
    let root = BitMapBackend::new(path, (1560, 520 * rows as u32 + 50)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(
            "Success [%] over the nominal/true ratios (truth fixed); seeds per cell in each cell",
            ("sans-serif", 20),
        )
        .map_err(err)?;
    let panels = root.split_evenly((rows, columns));
    for (area, family) in panels.iter().zip(families) {
        let mut chart = ChartBuilder::on(area)
            .caption(family.to_string(), ("sans-serif", 18))
            .margin(18)
            .x_label_area_size(50)
            .y_label_area_size(60)
            // A segmented `0..k` has k + 1 segments: one per ratio is `0..len − 1`.
            .build_cartesian_2d(
                (0..inertia.len().saturating_sub(1)).into_segmented(),
                (0..mass.len().saturating_sub(1)).into_segmented(),
            )
            .map_err(err)?;
        let (mass_labels, inertia_labels) = (mass.clone(), inertia.clone());
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("nominal/true inertia M0/M")
            .y_desc("nominal/true mass m0/m")
            .x_labels(inertia.len())
            .y_labels(mass.len())
            .x_label_formatter(&move |i| segment_label(i, &inertia_labels))
            .y_label_formatter(&move |i| segment_label(i, &mass_labels))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        for c in cells.iter().filter(|c| c.family == *family) {
            let (Some(xi), Some(yi)) = (
                inertia.iter().position(|v| *v == c.inertia_ratio),
                mass.iter().position(|v| *v == c.mass_ratio),
            ) else {
                continue;
            };
            let s = c.summary.success.estimate;
            chart
                .draw_series([Rectangle::new(
                    [
                        (SegmentValue::Exact(xi), SegmentValue::Exact(yi)),
                        (SegmentValue::Exact(xi + 1), SegmentValue::Exact(yi + 1)),
                    ],
                    viridis(s).filled(),
                )])
                .map_err(err)?;
            let ink = if s < 0.6 { WHITE } else { BLACK };
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((SegmentValue::CenterOf(xi), SegmentValue::CenterOf(yi)))
                        + Text::new(
                            format!("{:.0}%", 100.0 * s),
                            (-14, -12),
                            ("sans-serif", 13).into_font().color(&ink),
                        )
                        + Text::new(
                            format!("n={}", c.samples.len()),
                            (-14, 2),
                            ("sans-serif", 11).into_font().color(&ink),
                        ),
                ))
                .map_err(err)?;
        }
    }
    // The colour bar in the next free panel.
    if let Some(area) = panels.get(families.len()) {
        let mut chart = ChartBuilder::on(area)
            .caption("success [%]", ("sans-serif", 16))
            .margin(60)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..1.0, 0.0..100.0)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(6)
            .draw()
            .map_err(err)?;
        chart
            .draw_series((0..100).map(|k| {
                let v = f64::from(k);
                Rectangle::new([(0.0, v), (0.35, v + 1.0)], viridis(v / 100.0).filled())
            }))
            .map_err(err)?;
    }
    root.present().map_err(err)
}

/// The ratio a heat-map segment stands for.
fn segment_label(value: &SegmentValue<usize>, labels: &[f64]) -> String {
    match value {
        SegmentValue::CenterOf(i) => labels.get(*i).map_or(String::new(), |v| format!("{v}")),
        _ => String::new(),
    }
}

/// A legend entry's marker, drawn at the height it is given \[px\].
type Marker<'a> = dyn Fn(i32) -> Result<(), Plot> + 'a;

/// The impact figure's line and marker styles in `color`: a thick line and filled dots for the
/// rigid perch, a thin line and open dots for the branches (the plot and its legend alike).
fn perch_marks(color: RGBColor, rigid: bool) -> (ShapeStyle, ShapeStyle) {
    if rigid {
        (color.stroke_width(3), color.filled())
    } else {
        (color.stroke_width(1), color.stroke_width(2))
    }
}

/// `mission impact`'s figure: the tilt excursion in the second after contact (attitude − the
/// set-point frozen at contact, max of roll and pitch, mean over offsets and seeds of the
/// first-attempt grips) against the approach speed, per family: thick with filled markers on
/// the rigid perch, thin with hollow markers for the mean over the branches; the quiet second
/// before as crosses. The caption names the seeds and offsets, the legend is in a column of its
/// own.
///
/// # Errors
/// No font, or the file could not be written.
pub fn impact(path: &Path, cells: &[ImpactCell], families: &[crate::Family]) -> Result<(), Plot> {
    font()?;
    let root = BitMapBackend::new(path, (1200, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let distinct = |values: Vec<f64>| -> Vec<f64> {
        let mut v = values;
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let speeds = distinct(cells.iter().map(|c| c.speed).collect());
    let offsets = distinct(cells.iter().map(|c| c.offset * 1e3).collect());
    let mut seeds: Vec<u64> = cells.iter().map(|c| c.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let offsets_mm: Vec<String> = offsets.iter().map(|o| format!("{o:.0}")).collect();
    let root = root
        .titled(
            &format!(
                "Perch impact: tilt excursion in the 1 s after contact; {} seed{} ({}), offsets {} mm",
                seeds.len(),
                if seeds.len() == 1 { "" } else { "s" },
                crate::study::seeds::written(&seeds, "none"),
                offsets_mm.join(", ")
            ),
            ("sans-serif", 18),
        )
        .map_err(err)?;
    let (plot, legend) = root.split_horizontally(900);
    let mean_of = |family: crate::Family, rigid: bool, speed: f64, after: bool| {
        let v: Vec<f64> = cells
            .iter()
            .filter(|c| {
                c.family == family
                    && c.speed == speed
                    && c.first_attempt
                    && (c.perch.kind == crate::scenario::PerchKind::Rigid) == rigid
            })
            .map(|c| {
                let (a, b) = c.tilt_excursion();
                if after { a } else { b }
            })
            .filter(|v| v.is_finite())
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    // The axis to the largest point drawn (a mean), not to the largest single cell.
    let y_hi = families
        .iter()
        .flat_map(|&f| {
            speeds.iter().flat_map(move |&s| {
                [(true, true), (true, false), (false, true), (false, false)]
                    .map(|(rigid, after)| mean_of(f, rigid, s, after))
            })
        })
        .flatten()
        .fold(0.0_f64, f64::max)
        * 1.15
        + 1e-3;
    let x_hi = speeds.last().copied().unwrap_or(0.5) * 1.1;
    let mut chart = ChartBuilder::on(&plot)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x_hi, 0.0..y_hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("approach speed asked [m/s]")
        .y_desc("max(roll, pitch) mean |e| vs frozen set-point [deg]")
        .draw()
        .map_err(err)?;
    for &family in families {
        let color = COLORS[family.index() % COLORS.len()];
        for rigid in [true, false] {
            let line: Vec<(f64, f64)> = speeds
                .iter()
                .filter_map(|&s| mean_of(family, rigid, s, true).map(|y| (s, y)))
                .collect();
            let (line_style, dot) = perch_marks(color, rigid);
            chart
                .draw_series(LineSeries::new(line.clone(), line_style))
                .map_err(err)?;
            // Markers, so that a single speed (a line of one point) still shows.
            chart
                .draw_series(line.into_iter().map(|p| Circle::new(p, 5, dot)))
                .map_err(err)?;
            let quiet: Vec<(f64, f64)> = speeds
                .iter()
                .filter_map(|&s| mean_of(family, rigid, s, false).map(|y| (s, y)))
                .collect();
            chart
                .draw_series(
                    quiet
                        .into_iter()
                        .map(|p| Cross::new(p, 5, color.stroke_width(2))),
                )
                .map_err(err)?;
        }
    }
    let entries: Vec<(String, RGBColor)> = families
        .iter()
        .map(|f| (f.to_string(), COLORS[f.index() % COLORS.len()]))
        .collect();
    let mut y = family_lines(&legend, &entries)?;
    let font = ("sans-serif", 15).into_font();
    let line_and_dot = |rigid: bool, y: i32| -> Result<(), Plot> {
        let (line_style, dot) = perch_marks(BLACK, rigid);
        legend
            .draw(&PathElement::new(vec![(10, y), (40, y)], line_style))
            .map_err(err)?;
        legend.draw(&Circle::new((25, y), 5, dot)).map_err(err)
    };
    let key: [(&Marker<'_>, &str); 3] = [
        (&|y| line_and_dot(true, y), "rigid perch, 1 s after contact"),
        (&|y| line_and_dot(false, y), "branches (mean), 1 s after"),
        (
            &|y| {
                legend
                    .draw(&Cross::new((25, y), 5, BLACK.stroke_width(2)))
                    .map_err(err)
            },
            "quiet 1 s, ending 0.25 s before",
        ),
    ];
    for (marker, text) in key {
        marker(y)?;
        legend
            .draw(&Text::new(text, (48, y - 9), font.clone()))
            .map_err(err)?;
        y += 26;
    }
    for note in [
        "Each point: mean over the offsets",
        "and seeds of the first-attempt grips.",
    ] {
        legend
            .draw(&Text::new(note, (10, y), font.clone()))
            .map_err(err)?;
        y += 22;
    }
    root.present().map_err(err)
}
