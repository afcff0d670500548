//! The pull test's published forms: the per-trial and per-diameter CSV files and the text
//! report (with the rate check against gauge speed).

use std::fmt::Write as _;

use nalgebra::Vector3;
use perch_model::GripCapacity;

use super::{PullStudy, TrialResult};

/// Every trial as CSV (fixed formatting: the same seed gives the same bytes). `fit_residual_n`
/// is the trial's reading minus the fit at its nominal diameter, for the readings the fit is
/// made on ([`PullStudy::fit_points`], which include the zeros of the trials that did not
/// grip); empty for a `no_detachment` trial, or without a fit.
#[must_use]
pub fn trials_csv(study: &PullStudy) -> String {
    let mut out = String::from(
        "diameter_mm,trial,friction,actual_diameter_mm,misalignment_deg,pull_angle_deg,effective_diameter_mm,gauge_speed_mm_s,peak_n,static_capacity_n,peak_over_capacity,travel_at_detach_mm,outcome,fit_residual_n\n",
    );
    for t in &study.trials {
        let s = &t.setup;
        let pull_angle = s.pull_direction.dot(&-Vector3::z()).clamp(-1.0, 1.0).acos();
        let residual = study
            .fit
            .as_ref()
            .filter(|_| super::in_the_fit(t))
            .map_or_else(String::new, |f| {
                format!("{:.4}", t.peak_force - f.capacity(s.nominal_diameter))
            });
        let _ = writeln!(
            out,
            "{:.1},{},{:.5},{:.4},{:.4},{:.4},{:.4},{:.3},{:.4},{:.4},{},{},{},{}",
            s.nominal_diameter * 1e3,
            s.trial,
            s.friction,
            s.diameter * 1e3,
            s.misalignment.to_degrees(),
            pull_angle.to_degrees(),
            s.effective_diameter() * 1e3,
            t.gauge_speed * 1e3,
            t.peak_force,
            t.static_capacity,
            t.peak_over_capacity()
                .map_or_else(String::new, |r| format!("{r:.5}")),
            t.travel_at_detach
                .map_or_else(String::new, |x| format!("{:.4}", x * 1e3)),
            t.outcome.slug(),
            residual
        );
    }
    out
}

/// Per-diameter statistics and the fit as CSV: the fit's value at the diameter and its RMS
/// residual over that diameter's readings (`fit_rms_residual_n`; the readings the fit is made
/// on, zeros of the trials that did not grip included), empty without a fit.
#[must_use]
pub fn summary_csv(study: &PullStudy) -> String {
    let mut out = String::from(
        "diameter_mm,mean_n,std_n,min_n,max_n,gripped,fit_n,fit_rms_residual_n,model_capacity_n,mean_peak_over_capacity\n",
    );
    let points = study.fit_points();
    for s in &study.summaries {
        let (fit, residual) = study.fit.as_ref().map_or_else(
            || (String::new(), String::new()),
            |f| {
                let here: Vec<(f64, f64)> = points
                    .iter()
                    .copied()
                    .filter(|&(d, _)| d == s.diameter)
                    .collect();
                (
                    format!("{:.4}", f.capacity(s.diameter)),
                    format!("{:.4}", crate::mechanism_lab::fit::rms_residual(f, &here)),
                )
            },
        );
        let _ = writeln!(
            out,
            "{:.1},{:.4},{:.4},{:.4},{:.4},{},{},{},{:.4},{}",
            s.diameter * 1e3,
            s.mean,
            s.std,
            s.min,
            s.max,
            s.gripped,
            fit,
            residual,
            s.nominal_capacity,
            s.mean_peak_over_capacity
                .map_or_else(String::new, |r| format!("{r:.5}"))
        );
    }
    out
}

fn mm(range: Option<(f64, f64)>) -> String {
    range.map_or_else(
        || "not bracketed (no crossing of the weight on one side within the data)".to_string(),
        |(a, b)| format!("{:.1}–{:.1} mm", a * 1e3, b * 1e3),
    )
}

/// The printed report.
#[must_use]
pub fn report(study: &PullStudy, sweep: &[TrialResult]) -> String {
    let c = &study.config;
    let v = &c.variation;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Static pull test (Fig. 4a): {} diameters × {} trials, gauge {:.1} mm/s, gauge stiffness {:.0} N/m [est], seed {}",
        c.diameters.len(),
        c.trials,
        c.gauge_speed * 1e3,
        c.gauge_stiffness,
        c.seed
    );
    let _ = writeln!(
        out,
        "Variation [est]: friction ±{:.0} % (1σ) about μ = {:.2}, diameter ±{:.1} mm, alignment ±{:.1}°, pull direction ±{:.1}°",
        v.friction_rel_std * 100.0,
        c.friction,
        v.diameter_std * 1e3,
        v.misalignment_std.to_degrees(),
        v.pull_angle_std.to_degrees()
    );
    let _ = writeln!(
        out,
        "\n  d [mm]  mean [N]  sd [N]  min–max [N]    gripped  fit [N]  F(d) model [N]  peak/F(d)"
    );
    for s in &study.summaries {
        let fit = study.fit.as_ref().map_or_else(
            || "   —".to_string(),
            |f| format!("{:6.2}", f.capacity(s.diameter)),
        );
        let ratio = s
            .mean_peak_over_capacity
            .map_or_else(|| "   —".to_string(), |r| format!("{r:.4}"));
        let _ = writeln!(
            out,
            "  {:5.1}  {:8.2}  {:6.2}  {:5.2}–{:5.2}  {:>4}/{}  {}  {:14.2}  {}",
            s.diameter * 1e3,
            s.mean,
            s.std,
            s.min,
            s.max,
            s.gripped,
            c.trials,
            fit,
            s.nominal_capacity,
            ratio
        );
    }
    for line in [
        "  mean, sd, min–max: the gauge's peak hold over the trials (0 N where the strips did not grip);",
        "  fit: the split log-normal below, at d; F(d) model: the mechanism's static capacity at the",
        "  reference friction; peak/F(d): over the gripping trials, the mean of each one's peak hold",
        "  over its own static capacity (1 when the gauge reads the static capacity; by speed below)",
    ] {
        let _ = writeln!(out, "{line}");
    }
    if let Some(f) = &study.fit {
        let points = study.fit_points();
        let _ = writeln!(
            out,
            "\nFit (split log-normal, least squares on all {} readings, zeros included): peak {:.2} N at {:.1} mm, σ_L {:.3}, σ_R {:.3}; RMS residual {:.2} N",
            points.len(),
            f.peak_force(),
            f.peak_diameter() * 1e3,
            f.sigma_left(),
            f.sigma_right(),
            crate::mechanism_lab::fit::rms_residual(f, &points)
        );
    }
    let _ = writeln!(
        out,
        "Operational range at the weight {:.2} N: fit {}, means {} (paper 35–85 mm: calibrated, not a result; F(d) equals the weight at 35 and 85 mm by construction)",
        study.weight,
        mm(study.operational_range),
        mm(study.range_from_means)
    );
    if !sweep.is_empty() {
        let _ = writeln!(
            out,
            "\nPeak hold vs static capacity, nominal trial at {:.0} mm, by gauge speed:",
            sweep[0].setup.nominal_diameter * 1e3
        );
        for t in sweep {
            let _ = writeln!(
                out,
                "  {:8.1} mm/s  peak {:7.3} N  F(d) {:7.3} N  ratio {}",
                t.gauge_speed * 1e3,
                t.peak_force,
                t.static_capacity,
                t.peak_over_capacity()
                    .map_or_else(|| "—".to_string(), |r| format!("{r:.4}"))
            );
        }
    }
    out
}
