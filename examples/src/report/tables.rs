//! The printed comparison: the paper's Table I from the simulation, next to the paper's own
//! numbers, with the relative improvements; closure, saturation and energy.

use std::fmt::Write as _;

use crate::flight::{Family, Tuning};
use crate::mission::MissionResult;
use crate::record::Stat;

/// The paper's Table I: mean / std of |error| per axis for PID, standard EHGO, cascaded EHGO.
/// Attitude in degrees (around the perch impact), position in centimetres (under the wind).
pub const PAPER_TABLE: [(&str, [(f64, f64); 3]); 6] = [
    (
        "X_b angle (deg)",
        [(4.84, 1.60), (3.31, 1.09), (2.36, 0.24)],
    ),
    (
        "Y_b angle (deg)",
        [(4.14, 1.10), (1.79, 0.87), (1.34, 0.18)],
    ),
    (
        "Z_b angle (deg)",
        [(2.19, 0.89), (1.37, 0.25), (1.11, 0.18)],
    ),
    (
        "X_w position (cm)",
        [(7.44, 10.22), (7.28, 8.74), (5.67, 6.38)],
    ),
    (
        "Y_w position (cm)",
        [(9.16, 12.22), (8.75, 10.49), (7.20, 8.15)],
    ),
    (
        "Z_w position (cm)",
        [(8.35, 9.64), (7.61, 8.31), (3.33, 3.99)],
    ),
];

fn stat_for(result: &MissionResult, row: usize) -> Stat {
    if row < 3 {
        result.metrics.attitude_error_deg[row]
    } else {
        result.metrics.position_error_cm[row - 3]
    }
}

fn improvement(baseline: f64, value: f64) -> String {
    // Relative changes of errors below the sensors' resolution say nothing.
    if baseline.is_finite() && value.is_finite() && baseline >= 0.05 {
        format!("{:+.0}%", 100.0 * (baseline - value) / baseline)
    } else {
        "—".into()
    }
}

fn cell(s: &Stat) -> String {
    if s.count == 0 {
        "     —      ".into()
    } else {
        format!("{:5.2} / {:5.2}", s.mean_abs, s.std)
    }
}

/// The simulated Table I (mean / std) for every family flown, the paper's numbers in
/// brackets for its three, and the cascaded EHGO's improvement over PID and the standard EHGO
/// (positive = smaller error), with a legend line.
#[must_use]
pub fn table_one(results: &[MissionResult]) -> String {
    let mut out = String::new();
    let find = |f: Family| results.iter().find(|r| r.family == f);
    // The paper's three always (its numbers are the reference), then any other family flown.
    let columns: Vec<Family> = Family::EVERY
        .into_iter()
        .filter(|f| Family::ALL.contains(f) || find(*f).is_some())
        .collect();
    let _ = writeln!(
        out,
        "Table I — mean |e| / signed std of e (simulation; paper in brackets)"
    );
    let _ = write!(out, "{:<18}", "");
    for f in &columns {
        let width = if Family::ALL.contains(f) { 26 } else { 13 };
        let _ = write!(out, " | {:^width$}", f.to_string());
    }
    let _ = writeln!(out, " | casc. vs PID | casc. vs std");
    for (row, (label, paper)) in PAPER_TABLE.iter().enumerate() {
        let _ = write!(out, "{label:<18}");
        for f in &columns {
            let sim = find(*f)
                .map(|r| cell(&stat_for(r, row)))
                .unwrap_or_else(|| "     —      ".into());
            match Family::ALL.iter().position(|p| p == f) {
                Some(i) => {
                    let _ = write!(out, " | {sim} [{:4.2}/{:5.2}]", paper[i].0, paper[i].1);
                }
                None => {
                    let _ = write!(out, " | {sim:>13}");
                }
            }
        }
        let mean = |f: Family| find(f).map_or(f64::NAN, |r| stat_for(r, row).mean_abs);
        let c = mean(Family::CascadedEhgo);
        let paper_pid = improvement(paper[0].0, paper[2].0);
        let paper_std = improvement(paper[1].0, paper[2].0);
        let _ = writeln!(
            out,
            " | {:>5} [{:>4}] | {:>5} [{:>4}]",
            improvement(mean(Family::Pid), c),
            paper_pid,
            improvement(mean(Family::StandardEhgo), c),
            paper_std
        );
    }
    let _ = writeln!(
        out,
        "casc. vs X: (X's mean |e| − the cascaded EHGO's) / X's, from this one seed's run; + = the cascaded EHGO's error is smaller, − = larger; — where X's error is below 0.05 (the sensors' resolution) or a family was not flown. The studies give N seeds and 95 % intervals."
    );
    out
}

/// The impact itself, per family: the mechanism's force and impulse, where the strips met
/// the bar, and the attitude error against the set-point frozen at contact over the second
/// after it, next to the same measure over a quiet second before it (what noise and
/// tracking alone give). A family whose first attempt missed is reported as a miss.
#[must_use]
pub fn impact_table(results: &[MissionResult]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Impact (first attempt): attitude − set-point frozen at contact, mean |e| / signed std [deg], 1 s after contact vs a quiet 1 s ending 0.25 s before"
    );
    let _ = writeln!(
        out,
        "{:<14} | {:>8} | {:>8} | {:>8} | {:>8} | {:>7} | {:>10} | {:>19} | {:>19} | {:>19} | {:>19}",
        "controller",
        "peak [N]",
        "J [N·s]",
        "∫|F|dt",
        "v [m/s]",
        "gap[mm]",
        "at x [mm]",
        "roll after",
        "roll before",
        "pitch after",
        "pitch before"
    );
    for r in results {
        let m = &r.metrics;
        match (m.impact, m.impact_rejection_deg, m.quiet_rejection_deg) {
            (Some(i), Some(after), Some(before)) if m.first_attempt_gripped => {
                let c = |s: &Stat| format!("{:6.3} / {:6.3}", s.mean_abs, s.std);
                let _ = writeln!(
                    out,
                    "{:<14} | {:>8.1} | {:>8.3} | {:>8.3} | {:>8.3} | {:>7.1} | {:>10.1} | {:>19} | {:>19} | {:>19} | {:>19}",
                    r.family.to_string(),
                    i.peak_force,
                    i.net_impulse,
                    i.force_integral,
                    i.touch_speed,
                    m.capture_gap.map_or(f64::NAN, |g| g * 1e3),
                    i.contact_point[0] * 1e3,
                    c(&after[0]),
                    c(&before[0]),
                    c(&after[1]),
                    c(&before[1])
                );
            }
            _ => {
                let _ = writeln!(
                    out,
                    "{:<14} | missed on its first attempt (attempts: {}); not compared on another impact",
                    r.family.to_string(),
                    r.outcome.attempts
                );
            }
        }
    }
    let _ = writeln!(
        out,
        "J: the net impulse |∫F dt| and ∫|F|dt over the {:.0} ms after the first touch; v: the climb speed at touch; gap: mount to perch surface when the strips arrived.",
        crate::record::IMPACT_PULSE * 1e3
    );
    let _ = writeln!(
        out,
        "Table I's columns: the paper's \"mean\" is mean |e|; its \"STD\" exceeds its mean in every position row, so it is read as the signed std of e (printed). Windows: attitude {:.2} s before to {:.2} s after contact ({} samples at 500 Hz), position over {:.0}–{:.0} s (400 samples at 100 Hz).",
        crate::scenario::layout::IMPACT_WINDOW.0,
        crate::scenario::layout::IMPACT_WINDOW.1,
        ((crate::scenario::layout::IMPACT_WINDOW.0 + crate::scenario::layout::IMPACT_WINDOW.1)
            * 500.0) as usize,
        crate::scenario::layout::WIND_WINDOW.0,
        crate::scenario::layout::WIND_WINDOW.1
    );
    out
}

/// Closure, saturation, energy and outcome per family.
#[must_use]
#[allow(clippy::write_literal)] // the header's cells share the rows' widths
pub fn mission_summary(results: &[MissionResult]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<14} | {:>7} | {:>8} | {:>7} | {:>9} | {:>9} | {:>9} | {:>8} | {:>8} | {:>9} | {}",
        "controller",
        "success",
        "attempts",
        "contact",
        "closure",
        "pos. sat.",
        "att. sat.",
        "mixer",
        "energy",
        "saved",
        "outcome"
    );
    for r in results {
        let m = &r.metrics;
        let o = &r.outcome;
        let _ = writeln!(
            out,
            "{:<14} | {:>7} | {:>8} | {:>7} | {:>9} | {:>8.2}s | {:>8.2}s | {:>7.2}s | {:>7.1}kJ | {:>8.1}kJ | {}",
            r.family.to_string(),
            if o.success { "yes" } else { "no" },
            o.attempts,
            m.contact_time.map_or("—".into(), |t| format!("{t:.2}s")),
            m.closure_time_ms
                .map_or("—".into(), |c| format!("{c:.1}ms")),
            m.position_saturated_s,
            m.attitude_saturated_s,
            m.mixer_clipped_s,
            m.energy_j / 1e3,
            m.energy_saved_j / 1e3,
            match (o.abort, o.crashed) {
                (_, true) => "crashed".to_string(),
                (Some(reason), _) => format!("aborted: {reason}; {}", landing(o.landed)),
                (None, _) if o.success => "perched, escaped, landed".to_string(),
                (None, _) => format!("incomplete; {}", landing(o.landed)),
            }
        );
    }
    let _ = writeln!(
        out,
        "contact: when the strips closed on the bar; closure: trigger to contact, servo latency included; pos./att. sat.: time the position law was saturated (or its tilt limit active) / the attitude law saturated; mixer: time the mixer clipped; energy: electrical energy over the mission; saved: what hovering for the perched time would have drawn more."
    );
    match results.iter().find(|r| r.metrics.perched_s > 0.0) {
        Some(r) => {
            let m = &r.metrics;
            let _ = writeln!(
                out,
                "hover draws {:.0} W; perched {:.1} s with the propellers off ({}), drawing {:.0} J instead of {:.0} J",
                m.hover_power_w,
                m.perched_s,
                r.family,
                m.perched_energy_j,
                m.hover_power_w * m.perched_s
            );
        }
        None if !results.is_empty() => {
            let _ = writeln!(out, "no controller perched: nothing saved");
        }
        None => {}
    }
    out
}

fn landing(landed: bool) -> &'static str {
    if landed { "landed" } else { "did not land" }
}

/// The gains every family got from the one procedure.
#[must_use]
pub fn gains(tuning: &Tuning) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Tuning: every loop has a double pole at −ω (ζ = 1); observers at ε = l2/(ρω); cascaded l1 = {}, l2 = {}; standard α = (3, 3, 1), filtered estimate; PID from (s + ω)²(s + {}ω) times its tuned gain multiples, derivative filter ε/l1; smooth sat h_s = {}",
        tuning.l1, tuning.l2, tuning.integral_ratio, tuning.overshoot
    );
    for family in Family::EVERY {
        let r = tuning.ratios_of(family);
        let _ = writeln!(
            out,
            "  {:<14} ρ_p = {:5.2}, ρ_a = {:5.2} → ε_p = {:.4} s, ε_a = {:.4} s",
            family.to_string(),
            r.position,
            r.attitude,
            tuning.l2 / (r.position * tuning.position_bandwidth),
            tuning.l2 / (r.attitude * tuning.attitude_bandwidth)
        );
    }
    for (name, omega, bound, unit, pid) in [
        (
            "position",
            tuning.position_bandwidth,
            tuning.force_bound,
            "N",
            tuning.pid.position,
        ),
        (
            "attitude",
            tuning.attitude_bandwidth,
            tuning.torque_bound,
            "N·m",
            tuning.pid.attitude,
        ),
    ] {
        if let Ok(g) = tuning.gains(omega, 1.0) {
            let _ = writeln!(
                out,
                "  {name:<8} ω = {omega:5.2} rad/s: law kp = {:.2}, kd = {:.2}; PID (per unit mass/inertia) kp = {:.2}, ki = {:.2}, kd = {:.2} (×{:.3}, ×{:.3}, ×{:.3} the design); B = [{:.2}, {:.2}, {:.2}] {unit}",
                g.kp,
                g.kd,
                g.pid_kp * pid.kp,
                g.pid_ki * pid.ki,
                g.pid_kd * pid.kd,
                pid.kp,
                pid.ki,
                pid.kd,
                bound[0],
                bound[1],
                bound[2]
            );
        }
    }
    out
}
