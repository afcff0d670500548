//! Behaviour tests of the mission harness, one module per behaviour: the scenario's ranges,
//! the reference legs, the sequence's phases and the flight computer driven by synthetic
//! readings, the world behind its sensors, tuning, controllers and actuation, the recorder's
//! statistics, the studies on small grids, the configuration file, the reports, the typed
//! errors and the command line's refusals. Few of them fly a whole mission: most drive one
//! part of the harness through its public API with made-up inputs.

mod actuation;
mod cli;
mod config;
mod controllers;
mod errors;
mod figures_render;
mod flight_computer;
mod mechanism_helpers;
mod mission_loop;
#[path = "../common/png.rs"]
mod png;
mod record;
mod report;
#[path = "../common/run.rs"]
mod run;
mod scenario;
mod search;
mod seed_sets;
mod sensors;
mod sequence;
mod shard_records;
mod studies;
mod sweep_records;
mod trajectory;
mod tuning;
mod world;

use nalgebra::Vector3;
use perching_mission::flight::Plan;
use perching_mission::mission::{MissionResult, Outcome};
use perching_mission::record::{Metrics, Stat, TraceRow};
use perching_mission::{Family, Scenario};

/// The perch approach of the nominal mission (a 50 mm bar at 1.8 m, the mount 9 cm above the
/// centre of mass, the planned point 2 cm off the bar).
pub fn plan() -> Plan {
    Plan {
        contact_height: 1.685,
        planned_x: 7.02,
        contact_offset: 0.0,
        approach_speed: 0.25,
        perch_radius: 0.025,
        mount_height: 0.09,
    }
}

/// The bar of the nominal mission \[m\].
pub fn bar() -> Vector3<f64> {
    Vector3::new(7.0, 0.0, 1.8)
}

/// `|a − b| ≤ tol`, with a message naming `what`.
pub fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} is not within {tol} of {b}"
    );
}

/// A statistic of `mean_abs` and `std` over `count` samples, the rest derived loosely.
pub fn stat(mean_abs: f64, std: f64, count: usize) -> Stat {
    Stat {
        mean_abs,
        mean: mean_abs,
        std,
        std_abs: std,
        rms: (mean_abs * mean_abs + std * std).sqrt(),
        max_abs: mean_abs + 3.0 * std,
        count,
        window_s: count as f64 * 0.01,
    }
}

/// A made-up mission result of `family`: every statistic `scale` times a base value, a short
/// trace, the outcome given.
pub fn synthetic_result(family: Family, scale: f64, outcome: Outcome) -> MissionResult {
    let s = stat(scale, 0.5 * scale, 400);
    let trace = (0..2000)
        .map(|k| {
            let t = f64::from(k) * 0.01;
            TraceRow {
                t,
                phase: perching_mission::flight::Phase::WindHold,
                position: Vector3::new(0.2 * t, 0.01 * scale * t.sin(), 1.0),
                reference: Vector3::new(0.2 * t, 0.0, 1.0),
                euler_deg: Vector3::new(scale * t.cos(), 0.5 * t.sin(), 0.0),
                euler_setpoint_deg: Vector3::zeros(),
                rotor_command: nalgebra::SVector::repeat(500.0),
                wind: Vector3::new(0.0, 3.0, 0.0),
                grip: perch_model::State::Armed,
                closure: 0.0,
            }
        })
        .collect();
    MissionResult {
        family,
        scenario: Scenario::nominal(1),
        outcome,
        metrics: Metrics {
            position_error_cm: [s; 3],
            attitude_error_deg: [s; 3],
            impact_rejection_deg: Some([s; 3]),
            grip_rejection_deg: Some([s; 3]),
            quiet_rejection_deg: Some([s; 3]),
            impact: Some(perching_mission::record::Impact {
                first_touch: 17.5,
                peak_force: 12.0 * scale,
                force_integral: 0.1,
                net_impulse: 0.05,
                contact_point: [0.001, -0.02],
                touch_speed: 0.25,
            }),
            first_attempt_gripped: true,
            tilt_setpoint_noise_deg: 0.01,
            command_noise: 0.02,
            contact_time: Some(17.5),
            capture_gap: Some(0.002),
            misses: 0,
            slips: 0,
            closure_time_ms: Some(60.0),
            peak_grip_force: 30.0,
            position_saturated_s: 0.5,
            attitude_saturated_s: 0.25,
            mixer_clipped_s: 0.0,
            held_s: 0.0,
            energy_j: 25_000.0,
            perched_s: 6.0,
            perched_energy_j: 10.0,
            energy_saved_j: 2_000.0,
            hover_power_w: 335.0,
            duration_s: 45.0,
        },
        trace,
        // 1 kHz from 1 s before the contact at 17.5 s to 1.5 s after, with a decaying swing
        // in roll after it.
        contact_window: (0..2500)
            .map(|k| {
                let t = 16.5 + f64::from(k) * 0.001;
                let after = t - 17.5;
                let swing = if after >= 0.0 {
                    2.0 * scale * (-after / 0.05).exp() * (80.0 * after).sin()
                } else {
                    0.0
                };
                perching_mission::record::AttitudeSample {
                    t,
                    euler_deg: Vector3::new(scale * t.cos() + swing, 0.5 * t.sin(), 0.0),
                    setpoint_deg: Vector3::zeros(),
                }
            })
            .collect(),
        frozen_setpoint_deg: Some(Vector3::zeros()),
    }
}

/// The outcome of a mission that perched, escaped and landed.
pub fn success() -> Outcome {
    Outcome {
        success: true,
        landed: true,
        crashed: false,
        abort: None,
        attempts: 1,
        refusals: 0,
    }
}
