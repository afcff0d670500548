//! The flight computer driven by synthetic readings (no world): what it sends the world on
//! each kind of tick, the loops it engages, the trigger it forwards, the spin-down ramp, and
//! what it does with missing or non-finite readings.

use nalgebra::{SVector, Vector3};
use perch_model::State as Grip;
use perching_mission::flight::{FlightComputer, FlightSetup, FlightTick, Phase};
use perching_mission::scenario::{ObserverInput, layout};
use perching_mission::signals::{CameraReading, PositionReadings, Readings};
use perching_mission::{Family, Tuning};

use crate::{bar, plan};

const MOUNT: f64 = 0.09;

fn computer(family: Family) -> FlightComputer {
    FlightComputer::new(FlightSetup {
        family,
        tuning: Tuning::default(),
        position_period: 0.01,
        attitude_period: 0.002,
        plan: plan(),
        observer_input: ObserverInput::Commanded,
    })
    .expect("builds")
}

/// What the sensors would report at physics step `k` (1 kHz; attitude every 2nd step,
/// position every 10th) with the drone at `at`, level, the camera seeing the bar when
/// `camera`.
fn readings(k: u64, at: Vector3<f64>, grip: Grip, camera: bool) -> Readings {
    let lever = Vector3::new(0.0, 0.0, MOUNT);
    Readings {
        k,
        t: k as f64 * 0.001,
        euler: k.is_multiple_of(2).then(Vector3::zeros),
        position: k.is_multiple_of(10).then(|| PositionReadings {
            position: at,
            camera: camera.then(|| CameraReading {
                lever,
                bar_from_camera: bar() - at - lever,
            }),
            grip,
            holding: grip == Grip::Gripped,
            tilt: 0.0,
        }),
        rotor_speed: SVector::<f64, 4>::zeros(),
    }
}

/// Ticks from step `*k` while `until` says go on, the drone exactly on the flight computer's
/// reference; returns every tick.
fn fly(
    fc: &mut FlightComputer,
    k: &mut u64,
    grip: &dyn Fn(&FlightComputer) -> Grip,
    until: &dyn Fn(&FlightComputer, u64) -> bool,
) -> Vec<FlightTick> {
    let mut ticks = Vec::new();
    while until(fc, *k) {
        assert!(
            *k < 80_000,
            "ran out of time in {:?}",
            fc.sequence().phase()
        );
        let at = fc.reference().position;
        let r = readings(*k, at, grip(fc), true);
        ticks.push(fc.tick(&r).expect("a tick"));
        *k += 1;
    }
    ticks
}

#[test]
fn on_the_ground_the_rotors_stay_off_and_only_position_ticks_carry_requests() {
    let mut fc = computer(Family::CascadedEhgo);
    for k in 0..400 {
        let tick = fc
            .tick(&readings(k, Vector3::zeros(), Grip::Armed, false))
            .expect("a tick");
        assert_eq!(
            tick.commands.rotor_command,
            SVector::<f64, 4>::zeros(),
            "k = {k}"
        );
        assert!(tick.position.is_none() && tick.attitude.is_none());
        match tick.commands.mechanism {
            Some(m) => {
                assert_eq!(k % 10, 0, "requests off a position tick");
                assert!(!m.trigger && !m.tension && !m.escape);
            }
            None => assert_ne!(k % 10, 0, "a position tick without requests"),
        }
    }
    assert_eq!(fc.sequence().phase(), Phase::Grounded);
}

#[test]
fn every_family_engages_at_the_engage_time_and_asks_for_about_its_weight() {
    let weight = Tuning::default().nominal_mass * Tuning::default().gravity;
    for family in perching_mission::Family::EVERY {
        let mut fc = computer(family);
        let mut k = 0;
        let engage_step = (layout::ENGAGE * 1000.0).round() as u64;
        let before = fly(&mut fc, &mut k, &|_| Grip::Armed, &|_, k| k < engage_step);
        assert!(before.iter().all(|t| t.position.is_none()));
        let engaged = fc
            .tick(&readings(k, Vector3::zeros(), Grip::Armed, false))
            .expect("a tick");
        let position = engaged.position.expect("the position loop ran");
        assert!(
            (position.force.z - weight).abs() < 0.1 * weight,
            "{family}: asks for {} N against a weight of {weight} N",
            position.force.z
        );
        assert!(position.force.x.abs() < 0.5 && position.force.y.abs() < 0.5);
        assert!(!position.held);
        let attitude = engaged.attitude.expect("the attitude loop ran (k is even)");
        assert!(!attitude.clipped, "{family}");
        let rotors = engaged.commands.rotor_command;
        assert!(
            rotors.iter().all(|w| w.is_finite() && *w > 100.0),
            "{family}: {rotors}"
        );
        // Level and asked for the weight: the four rotors turn alike.
        let spread = rotors.max() - rotors.min();
        assert!(spread < 0.05 * rotors.mean(), "{family}: {rotors}");
    }
}

#[test]
fn the_attitude_loop_runs_only_on_attitude_ticks_and_the_position_loop_on_position_ticks() {
    let mut fc = computer(Family::Pid);
    let mut k = 0;
    let ticks = fly(&mut fc, &mut k, &|_| Grip::Armed, &|_, k| k < 2000);
    for (k, tick) in ticks.iter().enumerate().skip(600) {
        assert_eq!(tick.attitude.is_some(), k % 2 == 0, "k = {k}");
        assert_eq!(tick.position.is_some(), k % 10 == 0, "k = {k}");
        // Between attitude ticks the rotor command is held.
        if k % 2 == 1 {
            assert_eq!(
                tick.commands.rotor_command,
                ticks[k - 1].commands.rotor_command,
                "k = {k}"
            );
        }
    }
}

#[test]
fn a_lost_position_fix_is_held_not_flown() {
    for family in [Family::Pid, Family::CascadedEhgo, Family::LowPowerEhgo] {
        let mut fc = computer(family);
        let mut k = 0;
        fly(&mut fc, &mut k, &|_| Grip::Armed, &|_, k| k < 1500);
        let blind = Vector3::repeat(f64::NAN);
        let mut held = 0;
        for _ in 0..100 {
            let tick = fc
                .tick(&readings(k, blind, Grip::Armed, false))
                .expect("a tick");
            if let Some(p) = tick.position {
                held += usize::from(p.held);
                assert!(p.force.iter().all(|f| f.is_finite()));
            }
            assert!(tick.commands.rotor_command.iter().all(|w| w.is_finite()));
            k += 1;
        }
        assert_eq!(held, 10, "{family}: every blind position tick holds");
        // The fix comes back: fresh commands again.
        let mut fresh = false;
        for _ in 0..20 {
            let at = fc.reference().position;
            if let Some(p) = fc
                .tick(&readings(k, at, Grip::Armed, false))
                .expect("a tick")
                .position
            {
                fresh |= !p.held;
            }
            k += 1;
        }
        assert!(fresh, "{family}");
    }
}

#[test]
fn a_non_finite_attitude_reading_never_reaches_the_rotors() {
    let mut fc = computer(Family::StandardEhgo);
    let mut k = 0;
    fly(&mut fc, &mut k, &|_| Grip::Armed, &|_, k| k < 1200);
    for _ in 0..200 {
        let mut r = readings(k, fc.reference().position, Grip::Armed, false);
        if r.euler.is_some() {
            r.euler = Some(Vector3::new(f64::NAN, 0.0, f64::INFINITY));
        }
        let tick = fc.tick(&r).expect("a tick");
        assert!(tick.commands.rotor_command.iter().all(|w| w.is_finite()));
        k += 1;
    }
    assert!(fc.euler_setpoint().iter().all(|v| v.is_finite()));
}

/// Flies a synthetic perch: the camera sees the bar, the strips grip when the trigger comes.
/// Returns the flight computer, the step and the ticks of the whole flight.
fn synthetic_perch(family: Family) -> (FlightComputer, u64, Vec<FlightTick>) {
    let mut fc = computer(family);
    let mut k = 0;
    let mut ticks = fly(&mut fc, &mut k, &|_| Grip::Armed, &|fc, _| {
        fc.sequence().phase() != Phase::Approach
    });
    // Climb until the flight computer asks for the trigger.
    loop {
        let at = fc.reference().position;
        let tick = fc
            .tick(&readings(k, at, Grip::Armed, true))
            .expect("a tick");
        k += 1;
        let fired = tick.commands.mechanism.is_some_and(|m| m.trigger);
        ticks.push(tick);
        if fired {
            break;
        }
        assert!(k < 40_000, "no trigger");
    }
    (fc, k, ticks)
}

#[test]
fn the_trigger_is_forwarded_to_the_world_when_the_camera_puts_the_bar_in_range() {
    let (fc, k, ticks) = synthetic_perch(Family::CascadedEhgo);
    let last = ticks.last().expect("a tick");
    assert!(last.commands.mechanism.is_some_and(|m| m.trigger));
    assert_eq!(fc.sequence().phase(), Phase::Approach);
    // The gap the camera measured was within the strips' lead (40 ms at 0.25 m/s: 1 cm), and
    // not much less (one 100 Hz tick of the climb is 2.5 mm).
    let z = fc.reference().position.z;
    let gap = bar().z - plan().perch_radius - (z + MOUNT);
    assert!(
        gap <= 0.01 + 1e-9 && gap > 0.01 - 0.003,
        "triggered with {gap} m to go"
    );
    assert_eq!(
        ticks
            .iter()
            .filter(|t| t.commands.mechanism.is_some_and(|m| m.trigger))
            .count(),
        1
    );
    assert!(k > (layout::START_APPROACH * 1000.0) as u64);
}

#[test]
fn after_the_grip_the_rotors_ramp_down_in_a_second_and_stay_off_while_perched() {
    let (mut fc, mut k, _) = synthetic_perch(Family::Pid);
    let ticks = fly(&mut fc, &mut k, &|_| Grip::Gripped, &|fc, _| {
        fc.sequence().phase() != Phase::SpinDown
    });
    let contact = ticks.iter().filter(|t| t.contact).count();
    assert_eq!(contact, 1, "the contact is reported once");
    let from = *fc.rotor_command();
    assert!(from.min() > 100.0, "{from}");
    let start = fc.sequence().phase_start();
    let ramp = fly(&mut fc, &mut k, &|_| Grip::Gripped, &|fc, _| {
        fc.sequence().phase() == Phase::SpinDown
    });
    assert!(
        ramp.iter()
            .all(|t| t.attitude.is_none() && t.position.is_none())
    );
    // Half way down the ramp, half the speed.
    let half = ((start + 0.5 * layout::SPIN_DOWN) * 1000.0).round() as u64;
    let index = ramp.len() - (k - half) as usize;
    let mid = ramp[index].commands.rotor_command;
    for i in 0..4 {
        assert!(
            (mid[i] - 0.5 * from[i]).abs() < 0.02 * from[i],
            "rotor {i}: {} of {}",
            mid[i],
            from[i]
        );
    }
    let perched = fly(&mut fc, &mut k, &|_| Grip::Gripped, &|fc, _| {
        fc.sequence().phase() == Phase::Perched
    });
    assert!(
        perched
            .iter()
            .all(|t| t.commands.rotor_command == SVector::<f64, 4>::zeros())
    );
    // The tick that ended the spin-down reported the propellers stopped.
    assert_eq!(ramp.last().map(|t| t.perched), Some(Some(true)));
    assert!(
        perched.iter().all(|t| t.perched.is_none())
            || perched.last().map(|t| t.perched) == Some(Some(false))
    );
    // The spin-up ramps to hover before the escape re-engages the loops.
    let up = fly(&mut fc, &mut k, &|_| Grip::Gripped, &|fc, _| {
        fc.sequence().phase() == Phase::SpinUp
    });
    let last = up.last().expect("spin-up ticks").commands.rotor_command;
    let first = up[1].commands.rotor_command;
    assert!(first.max() < 0.05 * last.min(), "{first} → {last}");
    assert!(last.min() > 300.0, "spun up to {last}");
    assert_eq!(fc.sequence().phase(), Phase::Escape);
}

#[test]
fn the_achieved_input_variant_builds_and_flies_on_telemetry() {
    let mut fc = FlightComputer::new(FlightSetup {
        family: Family::CascadedEhgo,
        tuning: Tuning::default(),
        position_period: 0.01,
        attitude_period: 0.002,
        plan: plan(),
        observer_input: ObserverInput::Achieved,
    })
    .expect("builds");
    let mut k = 0;
    fly(&mut fc, &mut k, &|_| Grip::Armed, &|_, k| k < 600);
    let mut r = readings(k, fc.reference().position, Grip::Armed, false);
    r.rotor_speed = SVector::repeat(f64::NAN);
    fc.tick(&r).expect("a tick");
    // A non-finite telemetry report is refused and counted, never flown.
    assert!(fc.refusals() > 0);
    assert!(fc.rotor_command().iter().all(|w| w.is_finite()));
}

#[test]
fn the_flight_computer_reports_its_family_and_phase_in_debug() {
    let fc = computer(Family::LowPowerEhgo);
    let text = format!("{fc:?}");
    assert!(
        text.contains("LowPowerEhgo") && text.contains("Grounded"),
        "{text}"
    );
    assert_eq!(fc.controller().family, Family::LowPowerEhgo);
    assert_eq!(fc.refusals(), 0);
}
