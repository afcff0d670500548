//! Closure timing: the distribution of trigger-to-contact and trigger-to-locked times over the
//! trigger latency, the perch diameter, the approach speed and the trigger distance, against the
//! paper's "perching within 100 ms".
//!
//! Each sample is a [`RigBody`] (the drone's mass at the mount point, the rotors' thrust
//! cancelling its weight) rising toward a bar at the approach speed; the mechanism is triggered
//! when the mount point is the trigger gap below the bar's surface (the mission triggers 40 ms
//! of travel before contact: 10 mm at 0.25 m/s, seen through the camera). The body coasts on, hits the bar through the mechanism's Kelvin–Voigt
//! contact and is held by the joint once the strips grip. **Contact** is the mechanism's
//! [`perch_model::Mechanism::closure_time`] (the strips reach d₀/d with the bar in reach);
//! **locked** is the first rig step at which the pinch has built enough capacity to hold the
//! drone's weight (`capacity_now() ≥ m g`), i.e. the moment the propellers could be cut. A sample
//! whose strips close out of reach is a **miss**; one whose grip breaks during the impact, a
//! **slip**.

use std::fmt::Write as _;

use perch_model::{MechanismParams, Perch, State};
use rayon::prelude::*;

use super::{
    RIG_STEP, RigBody, WOOD_FRICTION, item_rng, mechanism_for, progress, quantile, uniform_in,
};
use crate::error::{Error, Result};

/// The sampled ranges (uniform), \[est\] unless marked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureRanges {
    /// Trigger latency \[s\]: 10–40 ms (the spec's servo + command range).
    pub latency: (f64, f64),
    /// Perch diameter \[m\]: 35–85 mm \[paper\].
    pub diameter: (f64, f64),
    /// Approach speed toward the bar \[m/s\]: 0–0.5 (the mission rises at 0.25).
    pub approach_speed: (f64, f64),
    /// Gap from the mount point to the bar's surface at the trigger \[m\]: 5–30 mm (the mission
    /// triggers at a camera gap of 10 mm, 40 ms of travel at 0.25 m/s; the camera's 5 mm noise
    /// and 40 ms latency move it).
    pub trigger_gap: (f64, f64),
    /// Also sample the mechanism's own ranges: ω_n 60–120 rad/s, ζ 0.4–0.7, pinch time
    /// 5–30 ms (the spec's plausible ranges); otherwise the defaults 80 rad/s, 0.5, 15 ms.
    pub mechanism_ranges: bool,
}

impl Default for ClosureRanges {
    fn default() -> Self {
        ClosureRanges {
            latency: (0.010, 0.040),
            diameter: (0.035, 0.085),
            approach_speed: (0.0, 0.5),
            trigger_gap: (0.005, 0.030),
            mechanism_ranges: false,
        }
    }
}

/// One sample's draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureSetup {
    /// Sample index.
    pub index: u64,
    /// The mechanism's parameters for this sample.
    pub params: MechanismParams,
    /// Perch diameter \[m\].
    pub diameter: f64,
    /// Approach speed \[m/s\].
    pub approach_speed: f64,
    /// Trigger gap \[m\].
    pub trigger_gap: f64,
}

/// How a sample ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ClosureOutcome {
    /// Gripped and locked.
    Locked,
    /// The strips closed with the bar out of reach (bounced away, or too far).
    Missed,
    /// Gripped, then the impact broke the grip before it locked.
    Slipped,
    /// Gripped but not locked within the simulated window.
    NotLocked,
}

impl ClosureOutcome {
    /// Lower-case name for files.
    #[must_use]
    pub fn slug(self) -> &'static str {
        match self {
            ClosureOutcome::Locked => "locked",
            ClosureOutcome::Missed => "missed",
            ClosureOutcome::Slipped => "slipped",
            ClosureOutcome::NotLocked => "not_locked",
        }
    }
}

/// One sample's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureSample {
    /// The draw.
    pub setup: ClosureSetup,
    /// Trigger to the strips' contact with the bar \[s\].
    pub trigger_to_contact: Option<f64>,
    /// Trigger to capacity ≥ weight \[s\].
    pub trigger_to_locked: Option<f64>,
    /// Trigger to the body's first touch of the bar (impact) \[s\].
    pub trigger_to_impact: Option<f64>,
    /// How it ended.
    pub outcome: ClosureOutcome,
}

/// The simulated window after the trigger \[s\].
pub const WINDOW: f64 = 0.4;

/// Draws sample `index`.
#[must_use]
pub fn draw(seed: u64, index: u64, ranges: &ClosureRanges) -> ClosureSetup {
    let mut rng = item_rng(seed, 0xC105, index);
    let mut params = MechanismParams::paper_mechanism();
    params.trigger_latency = uniform_in(&mut rng, ranges.latency.0, ranges.latency.1);
    let diameter = uniform_in(&mut rng, ranges.diameter.0, ranges.diameter.1);
    let approach_speed = uniform_in(&mut rng, ranges.approach_speed.0, ranges.approach_speed.1);
    let trigger_gap = uniform_in(&mut rng, ranges.trigger_gap.0, ranges.trigger_gap.1);
    // Drawn in every case so that the first four draws do not depend on the flag.
    let wn = uniform_in(&mut rng, 60.0, 120.0);
    let zeta = uniform_in(&mut rng, 0.4, 0.7);
    let pinch = uniform_in(&mut rng, 0.005, 0.030);
    if ranges.mechanism_ranges {
        params.closure_natural_frequency = wn;
        params.closure_damping = zeta;
        params.pinch_time = pinch;
    }
    ClosureSetup {
        index,
        params,
        diameter,
        approach_speed,
        trigger_gap,
    }
}

/// Runs one sample.
///
/// # Errors
/// Invalid parameters (none expected from [`draw`]).
pub fn run_sample(setup: &ClosureSetup) -> Result<ClosureSample> {
    let perch = Perch::horizontal_y(setup.diameter).map_err(|e| Error::model("perch", e))?;
    let mut mech = mechanism_for(&setup.params, WOOD_FRICTION)?;
    let weight = setup.params.weight();
    let mut body = RigBody::below(setup.params.drone_mass, &perch, setup.trigger_gap, 0.0);
    body.velocity.z = setup.approach_speed;
    mech.trigger()
        .map_err(|e| Error::model("mechanism trigger", e))?;
    let dt = RIG_STEP;
    let mut wrench = mech
        .wrench(&body.kinematics(perch))
        .map_err(|e| Error::model("mechanism", e))?;
    let mut t = 0.0;
    let mut impact = None;
    let mut locked = None;
    let mut outcome = ClosureOutcome::NotLocked;
    while t < WINDOW {
        // Thrust cancels gravity: only the mechanism's wrench moves the body.
        body.advance(&wrench.force, dt);
        t += dt;
        wrench = mech
            .step(dt, &body.kinematics(perch))
            .map_err(|e| Error::model("mechanism step", e))?;
        if impact.is_none() && body.gap(&perch) <= 0.0 {
            impact = Some(t);
        }
        match mech.state() {
            State::FreeClosed => {
                outcome = ClosureOutcome::Missed;
                break;
            }
            State::Slipped => {
                outcome = ClosureOutcome::Slipped;
                break;
            }
            State::Gripped if mech.capacity_now() >= weight => {
                locked = Some(t);
                outcome = ClosureOutcome::Locked;
                break;
            }
            _ => {}
        }
    }
    Ok(ClosureSample {
        setup: *setup,
        trigger_to_contact: mech.closure_time(),
        trigger_to_locked: locked,
        trigger_to_impact: impact,
        outcome,
    })
}

/// The whole distribution.
#[derive(Debug, Clone)]
pub struct ClosureStudy {
    /// Seed.
    pub seed: u64,
    /// The ranges.
    pub ranges: ClosureRanges,
    /// Every sample, by index.
    pub samples: Vec<ClosureSample>,
}

/// Runs `count` samples in parallel (the result does not depend on the thread count).
///
/// # Errors
/// `count` 0 or a sample's error.
pub fn run_study(
    count: u64,
    seed: u64,
    ranges: &ClosureRanges,
    show_progress: bool,
) -> Result<ClosureStudy> {
    if count == 0 {
        return Err(Error::field("samples", count, "[1, ∞)"));
    }
    let bar = progress(count, show_progress, "closures");
    let samples: Vec<ClosureSample> = (0..count)
        .into_par_iter()
        .map(|i| {
            let r = run_sample(&draw(seed, i, ranges));
            bar.inc(1);
            r
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    Ok(ClosureStudy {
        seed,
        ranges: *ranges,
        samples,
    })
}

/// Statistics of one time over all samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStats {
    /// Samples that have the time.
    pub count: usize,
    /// Smallest \[s\].
    pub min: f64,
    /// Median \[s\].
    pub median: f64,
    /// 95th percentile \[s\].
    pub p95: f64,
    /// Largest \[s\].
    pub max: f64,
    /// Fraction of **all** samples with the time under 100 ms (a miss counts as over).
    pub fraction_under_100ms: f64,
}

/// Statistics of `time` over `samples`.
#[must_use]
pub fn stats(samples: &[ClosureSample], time: fn(&ClosureSample) -> Option<f64>) -> TimeStats {
    let mut v: Vec<f64> = samples.iter().filter_map(time).collect();
    v.sort_by(f64::total_cmp);
    let under = v.iter().filter(|&&t| t < 0.100).count();
    TimeStats {
        count: v.len(),
        min: v.first().copied().unwrap_or(f64::NAN),
        median: quantile(&v, 0.5),
        p95: quantile(&v, 0.95),
        max: v.last().copied().unwrap_or(f64::NAN),
        fraction_under_100ms: under as f64 / samples.len().max(1) as f64,
    }
}

/// Every sample as CSV (fixed formatting).
#[must_use]
pub fn samples_csv(study: &ClosureStudy) -> String {
    let mut out = String::from(
        "index,latency_ms,wn_rad_s,zeta,pinch_ms,diameter_mm,approach_m_s,trigger_gap_mm,contact_ms,impact_ms,locked_ms,outcome\n",
    );
    let ms = |t: Option<f64>| t.map_or_else(String::new, |t| format!("{:.3}", t * 1e3));
    for s in &study.samples {
        let p = &s.setup.params;
        let _ = writeln!(
            out,
            "{},{:.3},{:.2},{:.4},{:.3},{:.3},{:.4},{:.3},{},{},{},{}",
            s.setup.index,
            p.trigger_latency * 1e3,
            p.closure_natural_frequency,
            p.closure_damping,
            p.pinch_time * 1e3,
            s.setup.diameter * 1e3,
            s.setup.approach_speed,
            s.setup.trigger_gap * 1e3,
            ms(s.trigger_to_contact),
            ms(s.trigger_to_impact),
            ms(s.trigger_to_locked),
            s.outcome.slug()
        );
    }
    out
}

/// The printed report.
#[must_use]
pub fn report(study: &ClosureStudy) -> String {
    let r = &study.ranges;
    let n = study.samples.len();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Closure timing: {n} samples, seed {}; latency {:.0}–{:.0} ms, diameter {:.0}–{:.0} mm, approach {:.2}–{:.2} m/s, trigger gap {:.0}–{:.0} mm{}",
        study.seed,
        r.latency.0 * 1e3,
        r.latency.1 * 1e3,
        r.diameter.0 * 1e3,
        r.diameter.1 * 1e3,
        r.approach_speed.0,
        r.approach_speed.1,
        r.trigger_gap.0 * 1e3,
        r.trigger_gap.1 * 1e3,
        if r.mechanism_ranges {
            "; ω_n 60–120 rad/s, ζ 0.4–0.7, pinch 5–30 ms"
        } else {
            "; ω_n 80 rad/s, ζ 0.5, pinch 15 ms"
        }
    );
    let _ = writeln!(
        out,
        "\n  time after trigger   samples   min [ms]  median [ms]  p95 [ms]  max [ms]  under 100 ms"
    );
    for (name, s) in [
        ("contact", stats(&study.samples, |s| s.trigger_to_contact)),
        (
            "locked (F ≥ m g)",
            stats(&study.samples, |s| s.trigger_to_locked),
        ),
    ] {
        let _ = writeln!(
            out,
            "  {name:<18} {:>9}   {:8.1}  {:11.1}  {:8.1}  {:8.1}  {:10.1} %",
            s.count,
            s.min * 1e3,
            s.median * 1e3,
            s.p95 * 1e3,
            s.max * 1e3,
            100.0 * s.fraction_under_100ms
        );
    }
    let count = |o: ClosureOutcome| study.samples.iter().filter(|s| s.outcome == o).count();
    let _ = writeln!(
        out,
        "\nOutcomes: locked {}, missed {}, slipped {}, not locked in {:.0} ms {} (the fractions under 100 ms count these as over)",
        count(ClosureOutcome::Locked),
        count(ClosureOutcome::Missed),
        count(ClosureOutcome::Slipped),
        WINDOW * 1e3,
        count(ClosureOutcome::NotLocked)
    );
    out
}
