//! The failure paths: a perch the mechanism cannot hold, a position-sensor dropout, a gust
//! beyond the vehicle's authority. None of them may end in a crash or a NaN.

use perching_mission::flight::{AbortReason, Phase};
use perching_mission::scenario::{Window, layout};
use perching_mission::{Family, Scenario, Tuning};

use crate::{assert_finite, assert_landed_safely, assert_never_hung, fly};

/// 25 mm is below the strips' natural coil diameter (about 31 mm): the grip capacity is zero,
/// the strips close free, every attempt misses, and after three the mission aborts and lands.
#[test]
fn thin_perch_is_missed_and_the_drone_lands() {
    let mut scenario = Scenario::nominal(1);
    scenario.perch_diameter = 0.025;
    for family in Family::ALL {
        let r = fly(family, &scenario);
        assert_finite(&r, "25 mm");
        assert_never_hung(&r, "25 mm");
        assert_landed_safely(&r, "25 mm");
        assert_eq!(
            r.outcome.abort,
            Some(AbortReason::PerchMissed),
            "{family}: {:?}",
            r.outcome
        );
        assert_eq!(r.outcome.attempts, 3, "{family}");
        assert_eq!(r.metrics.contact_time, None, "{family}");
    }
}

/// 120 mm: the strips close around it, but F(120 mm) ≈ 19 N is less than the 26.5 N weight, so
/// the grip slips as the rotors wind down, and the drone is caught and lands.
#[test]
fn thick_perch_slips_and_the_drone_lands() {
    let mut scenario = Scenario::nominal(1);
    scenario.perch_diameter = 0.120;
    for family in Family::ALL {
        let r = fly(family, &scenario);
        assert_finite(&r, "120 mm");
        assert_never_hung(&r, "120 mm");
        assert_landed_safely(&r, "120 mm");
        assert_eq!(
            r.outcome.abort,
            Some(AbortReason::Slipped),
            "{family}: {:?}",
            r.outcome
        );
        // No row with the rotors off while the mechanism still gripped.
        assert!(
            !r.trace
                .iter()
                .any(|row| row.grip == perch_model::State::Gripped
                    && row.rotor_command.iter().all(|w| *w == 0.0)),
            "{family}: held the weight with the propellers off"
        );
    }
}

/// A 50 ms blank of the position sensor during the wind hold, the final rise, and right at
/// the trigger: the loops hold their command through it (held for exactly the blank), the
/// mission still succeeds and every trace value stays finite.
#[test]
fn position_dropout_does_not_crash_the_run() {
    for start in [7.0, 16.5, 17.6] {
        let mut scenario = Scenario::nominal(1);
        scenario.position_dropout = Some(Window {
            start,
            duration: 0.05,
        });
        for family in Family::ALL {
            let label = format!("dropout at {start} s");
            let r = fly(family, &scenario);
            assert_finite(&r, &label);
            assert_landed_safely(&r, &label);
            assert!(r.outcome.success, "{label} {family}: {:?}", r.outcome);
            assert!(
                (r.metrics.held_s - 0.05).abs() < 1e-9,
                "{label} {family}: held {} s",
                r.metrics.held_s
            );
        }
    }
}

/// A 40 m/s fan (4× the paper's; at 35 m/s the PID, pushed out of the narrow jet, can still
/// recover and perch) pushes the drone off its wind station faster than the
/// tilt-limited thrust can resist: the mission aborts for lost tracking during the wind hold
/// and lands where it is, downwind, upright, with finite traces.
#[test]
fn gust_beyond_authority_aborts_to_a_safe_landing() {
    let mut scenario = Scenario::nominal(1);
    scenario.fan_speed = 40.0;
    for family in Family::ALL {
        let r = fly(family, &scenario);
        assert_finite(&r, "40 m/s fan");
        assert_never_hung(&r, "40 m/s fan");
        assert_landed_safely(&r, "40 m/s fan");
        assert_eq!(
            r.outcome.abort,
            Some(AbortReason::LostTracking),
            "{family}: {:?}",
            r.outcome
        );
        assert_eq!(r.outcome.attempts, 0, "{family}");
        let abort_row = r
            .trace
            .iter()
            .position(|row| row.phase == Phase::Abort)
            .expect("an abort");
        let before = r.trace[abort_row - 1];
        assert_eq!(before.phase, Phase::WindHold, "{family}");
        let (gust_start, gust_end) = layout::WIND_WINDOW;
        assert!(
            before.t > layout::AT_WIND_STATION && before.t < gust_end,
            "{family}: aborted at {} s (gust {gust_start}–{gust_end} s)",
            before.t
        );
        // Blown downwind (+y) before it got down.
        let last = r.trace.last().expect("a trace");
        assert!(
            last.position.y > 0.3,
            "{family}: landed at {:?}",
            last.position
        );
    }
}

/// The fault matrix: every fault, every family, one seed: each mission ends safe
/// (landed, never crashed) with every trace value finite.
#[test]
fn the_fault_matrix_ends_finite_and_safe_but_for_the_pid_under_a_bias_jump() {
    use perching_mission::config::Config;
    use perching_mission::study::{self, Conditions};
    // The seeds `mission faults` flies by default.
    let cells = study::faults(
        &Family::EVERY,
        Config::default().faults.seeds.as_slice(),
        &Conditions::default(),
        &Tuning::default(),
        false,
    )
    .expect("fault matrix runs");
    assert_eq!(cells.len(), study::FAULTS.len() * Family::EVERY.len());
    for c in &cells {
        // Never a NaN, whatever the fault.
        assert!(c.finite, "{} / {}: {:?}", c.fault, c.family, c.causes);
        // Every cell ends safe except the tuned PID after a 0.2 m jump of the position bias:
        // its abort strikes the ground faster than 1.5 m/s on one seed of three (measured;
        // see examples/README.md).
        let known_unsafe = c.fault.starts_with("bias jump") && c.family == Family::Pid;
        let crashes = c.causes.iter().filter(|cause| **cause == "crashed").count();
        if known_unsafe {
            assert!(!c.safe && crashes == 1, "{}: {:?}", c.fault, c.causes);
        } else {
            assert!(c.safe, "{} / {}: {:?}", c.fault, c.family, c.causes);
        }
    }
    let outcome = |fault: &str, family: Family| {
        cells
            .iter()
            .find(|c| c.fault == fault && c.family == family)
            .map(|c| c.causes[0])
    };
    for family in Family::ALL {
        assert_eq!(outcome("none", family), Some("perched"));
        assert_eq!(outcome("perch 25 mm (missed)", family), Some("missed"));
        assert_eq!(outcome("gust 40 m/s", family), Some("lost-tracking"));
    }
}

/// A touchdown faster than `HARD_TOUCHDOWN_SPEED` is a crash and ends the mission there: the
/// tuned PID after a 0.2 m jump of the position bias at 12 s (the fault matrix's unsafe cell;
/// one of its three seeds strikes the ground) is neither flown on nor counted as landed.
#[test]
fn a_hard_touchdown_is_a_crash_that_ends_the_mission() {
    use perching_mission::scenario::BiasJump;
    use perching_mission::world::HARD_TOUCHDOWN_SPEED;
    let crashed: Vec<_> = (201..=203)
        .filter_map(|seed| {
            let mut scenario = Scenario::nominal(seed);
            scenario.faults.position_bias = Some(BiasJump {
                start: 12.0,
                bias: [0.2, -0.2, 0.1],
            });
            let r = perching_mission::mission::run(Family::Pid, &scenario, &Tuning::default())
                .expect("mission");
            r.outcome.crashed.then_some(r)
        })
        .collect();
    assert_eq!(crashed.len(), 1, "one seed of three strikes the ground");
    let r = &crashed[0];
    assert!(
        r.outcome.crashed && !r.outcome.landed && !r.outcome.success,
        "{:?}",
        r.outcome
    );
    // The trace (100 Hz) ends within a sample of the strike, and the strike was fast.
    let last = r.trace.last().expect("a trace");
    let before = &r.trace[r.trace.len() - 2];
    let sink = (before.position.z - last.position.z) / (last.t - before.t);
    assert!(last.position.z < 0.05, "{last:?}");
    assert!(sink > 0.8 * HARD_TOUCHDOWN_SPEED, "{sink}");
}
