//! The mission loop one step at a time: a scenario is validated before anything is built,
//! each step advances one physics step, the trace is sampled at 100 Hz, a mission closed
//! early is incomplete, and a finished mission no longer moves.

use perching_mission::flight::Phase;
use perching_mission::mission::Mission;
use perching_mission::scenario::{RotorLoss, Scenario, layout};
use perching_mission::{Error, Family, Tuning};

#[test]
fn an_invalid_scenario_builds_no_mission() {
    let mut s = Scenario::nominal(1);
    s.noise_scale = -1.0;
    let e = Mission::new(Family::Pid, &s, &Tuning::default()).expect_err("refused");
    assert!(
        matches!(
            e,
            Error::Field {
                field: "scenario.noise_scale",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn each_step_is_one_millisecond_and_the_loops_engage_on_schedule() {
    let mut m = Mission::new(
        Family::CascadedEhgo,
        &Scenario::nominal(2),
        &Tuning::default(),
    )
    .expect("a mission");
    assert_eq!(m.phase(), Phase::Grounded);
    let mut engaged_at = None;
    for k in 0..2500u32 {
        m.step().expect("a step");
        crate::close(m.time(), f64::from(k) * 0.001, 1e-12, "time");
        if engaged_at.is_none() && m.phase() == Phase::Takeoff {
            engaged_at = Some(m.time());
        }
    }
    crate::close(
        engaged_at.expect("engaged"),
        layout::ENGAGE,
        1e-9,
        "engage time",
    );
    assert!(!m.is_done());
    // Two seconds into the take-off the drone is off the ground and climbing.
    assert!(m.state().position.z > 0.1, "at {} m", m.state().position.z);
    assert!(m.state().velocity.z > 0.0);
    assert!(m.flight().sequence().flying());
    assert_eq!(m.mechanism().state(), perch_model::State::Armed);
    let text = format!("{m:?}");
    assert!(text.contains("Takeoff"), "{text}");
}

#[test]
fn a_mission_closed_early_is_incomplete_with_a_hundred_hertz_trace() {
    let mut m =
        Mission::new(Family::Pid, &Scenario::nominal(2), &Tuning::default()).expect("a mission");
    for _ in 0..3000 {
        m.step().expect("a step");
    }
    let r = m.finish();
    assert!(!r.outcome.success);
    assert_eq!(r.outcome.cause(), "incomplete");
    assert_eq!(r.outcome.attempts, 0);
    assert_eq!(r.trace.len(), 300);
    for (i, row) in r.trace.iter().enumerate() {
        crate::close(row.t, i as f64 * 0.01, 1e-9, "trace time");
    }
    assert_eq!(r.trace[0].phase, Phase::Grounded);
    assert_eq!(r.trace[299].phase, Phase::Takeoff);
    assert!(r.metrics.contact_time.is_none() && r.metrics.impact.is_none());
    assert!(r.metrics.energy_j > 0.0);
    assert_eq!(r.metrics.perched_s, 0.0);
    // The gust window was never reached: no position statistics.
    assert_eq!(r.metrics.position_error_cm[0].count, 0);
    assert_eq!(r.scenario, Scenario::nominal(2));
    assert_eq!(r.family, Family::Pid);
}

#[test]
fn a_mission_that_cannot_fly_ends_early_and_then_stands_still() {
    let mut s = Scenario::nominal(1);
    s.faults.rotor_loss = Some(RotorLoss {
        start: 0.0,
        rotor: 1,
        fraction: 0.0,
    });
    let mut m = Mission::new(Family::StandardEhgo, &s, &Tuning::default()).expect("a mission");
    m.fly().expect("flies");
    assert!(m.is_done());
    let t = m.time();
    assert!(t < 20.0, "ran until {t} s");
    m.step().expect("a step after the end");
    assert_eq!(m.time(), t, "a finished mission does not move");
    let r = m.finish();
    assert!(!r.outcome.success);
    assert_ne!(r.outcome.cause(), "perched");
    assert!(
        r.outcome.abort.is_some() || r.outcome.crashed,
        "{:?}",
        r.outcome
    );
    crate::close(r.metrics.duration_s, t, 1e-9, "duration");
}
