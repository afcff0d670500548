//! `summary.json`: what one `mission run` found, per family, for machines (a CI check, a
//! notebook): the outcome, Table I's statistics, the impact's figures, the capture gap and the
//! touch speed. Units are in the field names; a value that does not exist (no impact, no
//! capture) is `null`.

use serde::Serialize;

use crate::mission::MissionResult;
use crate::record::Stat;

/// Mean |e| and signed std of one Table I row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Row {
    /// Mean of |e|.
    pub mean_abs: f64,
    /// Signed standard deviation of e.
    pub std: f64,
}

impl From<Stat> for Row {
    fn from(s: Stat) -> Self {
        Row {
            mean_abs: s.mean_abs,
            std: s.std,
        }
    }
}

/// The first attempt's impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImpactSummary {
    /// Peak force on the airframe in the 150 ms after the first touch.
    pub peak_force_n: f64,
    /// `|∫F dt|` over those 150 ms.
    pub net_impulse_n_s: f64,
    /// `∫|F| dt` over those 150 ms (not an impulse).
    pub force_integral_n_s: f64,
    /// Climb speed at the first touch.
    pub touch_speed_m_s: f64,
    /// Mount point off the bar's axis at the first touch, world x.
    pub contact_offset_x_m: f64,
    /// Roll, pitch, yaw: mean |attitude − set-point frozen at contact| in the second after a
    /// first-attempt grip (`null` otherwise).
    pub after_frozen_deg: Option<[f64; 3]>,
    /// The same over the quiet second before contact.
    pub before_frozen_deg: Option<[f64; 3]>,
}

/// One family's mission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilySummary {
    /// The family's slug.
    pub family: &'static str,
    /// Perched, escaped and landed.
    pub success: bool,
    /// One word: perched, missed, slipped, lost-tracking, tilt, crashed, incomplete.
    pub outcome: &'static str,
    /// Perch attempts.
    pub attempts: u32,
    /// Table I, position under wind (x, y, z) \[cm\].
    pub position_error_cm: [Row; 3],
    /// Table I, attitude around contact (roll, pitch, yaw) \[deg\].
    pub attitude_error_deg: [Row; 3],
    /// The first attempt's impact (`null`: it never touched).
    pub impact: Option<ImpactSummary>,
    /// The first attempt gripped.
    pub first_attempt_gripped: bool,
    /// Mount to perch surface when the strips arrived, first capture.
    pub capture_gap_m: Option<f64>,
    /// Closures on air.
    pub misses: u32,
    /// Grips that broke.
    pub slips: u32,
    /// When the strips closed on the bar.
    pub contact_time_s: Option<f64>,
    /// Electrical energy drawn.
    pub energy_j: f64,
}

impl FamilySummary {
    /// The summary of one mission.
    #[must_use]
    pub fn of(r: &MissionResult) -> Self {
        let m = &r.metrics;
        let means = |s: Option<[Stat; 3]>| s.map(|a| a.map(|s| s.mean_abs));
        FamilySummary {
            family: r.family.slug(),
            success: r.outcome.success,
            outcome: r.outcome.cause(),
            attempts: r.outcome.attempts,
            position_error_cm: m.position_error_cm.map(Row::from),
            attitude_error_deg: m.attitude_error_deg.map(Row::from),
            impact: m.impact.map(|i| ImpactSummary {
                peak_force_n: i.peak_force,
                net_impulse_n_s: i.net_impulse,
                force_integral_n_s: i.force_integral,
                touch_speed_m_s: i.touch_speed,
                contact_offset_x_m: i.contact_point[0],
                after_frozen_deg: means(m.impact_rejection_deg),
                before_frozen_deg: means(m.quiet_rejection_deg),
            }),
            first_attempt_gripped: m.first_attempt_gripped,
            capture_gap_m: m.capture_gap,
            misses: m.misses,
            slips: m.slips,
            contact_time_s: m.contact_time,
            energy_j: m.energy_j,
        }
    }
}

/// `summary.json` of a run: one object per family, in the order flown. Non-finite numbers
/// (a statistic over an empty window) are written as `null`.
#[must_use]
pub fn summary_json(results: &[MissionResult]) -> String {
    let families: Vec<FamilySummary> = results.iter().map(FamilySummary::of).collect();
    let value = serde_json::to_value(&families).unwrap_or(serde_json::Value::Null);
    let mut text = serde_json::to_string_pretty(&value).unwrap_or_else(|_| "null".into());
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Family;
    use crate::scenario::Scenario;

    #[test]
    fn a_run_summarises_every_family_with_its_impact_and_capture() {
        let mut scenario = Scenario::nominal(1);
        scenario.noise_scale = 0.0;
        scenario.turbulence = 0.0;
        let result =
            crate::mission::run(Family::Pid, &scenario, &crate::Tuning::default()).unwrap();
        let json: serde_json::Value = serde_json::from_str(&summary_json(&[result])).unwrap();
        let pid = &json[0];
        assert_eq!(pid["family"], "pid");
        assert_eq!(pid["success"], true);
        let gap = pid["capture_gap_m"].as_f64().unwrap();
        assert!(gap.abs() <= 0.005, "captured within the 5 mm reach: {gap}");
        let v = pid["impact"]["touch_speed_m_s"].as_f64().unwrap();
        assert!((v - 0.25).abs() < 0.05, "{v}");
        assert!(pid["position_error_cm"][1]["mean_abs"].as_f64().unwrap() > 0.0);
    }
}
