//! The world behind its sensors: `World::sense` gives readings on the loops' schedule and
//! nothing else, `World::step` takes commands and advances the truth; the same seed gives the
//! same world; the mechanism fires a late trigger when due; a damaged rotor and the truth's
//! model errors act on the truth only.

use nalgebra::{SVector, Vector3};
use perch_model::State as Grip;
use perching_mission::Error;
use perching_mission::scenario::{RotorLoss, Scenario};
use perching_mission::signals::{Commands, MechanismRequests, Readings};
use perching_mission::world::{World, truth_params};

fn world(scenario: &Scenario) -> World {
    World::new(scenario).expect("a world")
}

fn idle(k: u64) -> Commands {
    Commands {
        rotor_command: SVector::zeros(),
        mechanism: k.is_multiple_of(10).then(MechanismRequests::default),
    }
}

/// Rotors off and the trigger pulled (the mechanism's requests of a position tick).
fn fire() -> Commands {
    Commands {
        rotor_command: SVector::zeros(),
        mechanism: Some(MechanismRequests {
            trigger: true,
            ..MechanismRequests::default()
        }),
    }
}

fn hover(world: &World, k: u64, factor: f64) -> Commands {
    Commands {
        rotor_command: SVector::repeat(factor * world.vehicle().hover_rotor_speed()),
        mechanism: k.is_multiple_of(10).then(MechanismRequests::default),
    }
}

#[test]
fn the_world_starts_at_rest_on_the_ground_with_the_strips_armed() {
    let w = world(&Scenario::nominal(1));
    let s = w.state();
    assert!(
        s.position.z <= 0.0 && s.position.z > -0.01,
        "{}",
        s.position
    );
    assert_eq!(s.velocity, Vector3::zeros());
    assert_eq!(s.rotor_speed, SVector::<f64, 4>::zeros());
    assert_eq!(w.mechanism().state(), Grip::Armed);
    assert_eq!(w.refusals(), 0);
}

#[test]
fn sense_reports_attitude_and_position_on_their_own_schedules() {
    let mut w = world(&Scenario::nominal(1));
    for k in 0..100 {
        let r = w.sense(k);
        assert_eq!(r.k, k);
        assert!((r.t - k as f64 * 0.001).abs() < 1e-15);
        assert_eq!(r.euler.is_some(), k % 2 == 0, "k = {k}");
        assert_eq!(r.position.is_some(), k % 10 == 0, "k = {k}");
        w.step(k, &idle(k)).expect("a step");
    }
    // Other rates, other schedules: 2 kHz physics, 500 Hz attitude, 100 Hz position.
    let mut s = Scenario::nominal(1);
    s.rates.physics = 2000;
    let mut w = world(&s);
    for k in 0..80 {
        let r = w.sense(k);
        assert!((r.t - k as f64 * 0.0005).abs() < 1e-15);
        assert_eq!(r.euler.is_some(), k % 4 == 0, "k = {k}");
        assert_eq!(r.position.is_some(), k % 20 == 0, "k = {k}");
        w.step(k, &idle(k)).expect("a step");
    }
}

#[test]
fn the_first_position_fix_arrives_after_the_sensor_latency() {
    let mut w = world(&Scenario::nominal(1));
    let first = w.sense(0).position.expect("a position tick");
    assert!(
        first.position.iter().all(|p| p.is_nan()),
        "{}",
        first.position
    );
    w.step(0, &idle(0)).expect("a step");
    for k in 1..10 {
        w.sense(k);
        w.step(k, &idle(k)).expect("a step");
    }
    let fix = w.sense(10).position.expect("a position tick").position;
    assert!(fix.norm() < 0.02, "on the ground at the origin: {fix}");
}

#[test]
fn on_the_ground_the_readings_show_the_armed_strips_no_bar_and_no_tilt() {
    let mut w = world(&Scenario::nominal(1));
    let p = w.sense(0).position.expect("a position tick");
    assert_eq!(p.grip, Grip::Armed);
    assert!(!p.holding);
    assert!(p.camera.is_none(), "the bar is 7 m away");
    assert!(p.tilt.abs() < 1e-9);
    let r = w.sense(2);
    let euler = r.euler.expect("an attitude tick");
    assert!(euler.iter().all(|a| a.is_nan() || a.abs() < 0.01));
}

#[test]
fn with_the_rotors_off_the_drone_stays_on_the_ground() {
    let mut w = world(&Scenario::nominal(1));
    for k in 0..2000 {
        w.sense(k);
        let report = w.step(k, &idle(k)).expect("a step");
        assert!(!report.crashed);
        assert_eq!(report.grip_force, Vector3::zeros());
    }
    let s = w.state();
    assert!(
        s.position.z.abs() < 0.01 && s.velocity.norm() < 1e-3,
        "{s:?}"
    );
}

#[test]
fn above_hover_speed_it_climbs_and_the_rotors_draw_energy() {
    let mut w = world(&Scenario::nominal(1));
    let mut energy = 0.0;
    for k in 0..1500 {
        w.sense(k);
        let commands = hover(&w, k, 1.1);
        energy += w.step(k, &commands).expect("a step").energy;
    }
    let s = w.state();
    assert!(s.position.z > 0.1, "climbed to {} m", s.position.z);
    assert!(s.velocity.z > 0.0);
    assert!(energy > 0.0);
    let r = w.sense(1500);
    assert!(r.rotor_speed.min() > 0.9 * w.vehicle().hover_rotor_speed());
}

fn readings_of(scenario: &Scenario, steps: u64) -> Vec<Readings> {
    let mut w = world(scenario);
    let mut out = Vec::new();
    for k in 0..steps {
        out.push(w.sense(k));
        let commands = hover(&w, k, 1.05);
        w.step(k, &commands).expect("a step");
    }
    out
}

fn bits(readings: &[Readings]) -> Vec<u64> {
    readings
        .iter()
        .flat_map(|r| {
            let p = r.position.map_or([0.0; 3], |p| p.position.into());
            let e = r.euler.map_or([0.0; 3], Into::into);
            p.into_iter().chain(e)
        })
        .map(f64::to_bits)
        .collect()
}

#[test]
fn the_same_seed_gives_the_same_readings_bit_for_bit_and_another_seed_others() {
    let a = readings_of(&Scenario::nominal(7), 600);
    let b = readings_of(&Scenario::nominal(7), 600);
    let c = readings_of(&Scenario::nominal(8), 600);
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn a_trigger_fires_at_once_without_a_delay() {
    let mut w = world(&Scenario::nominal(1));
    for k in 0..100 {
        w.sense(k);
        w.step(k, &idle(k)).expect("a step");
    }
    w.step(100, &fire()).expect("a step");
    assert_ne!(w.mechanism().state(), Grip::Armed);
}

#[test]
fn a_delayed_trigger_fires_when_due_and_not_before() {
    let mut s = Scenario::nominal(1);
    s.faults.trigger_delay = 0.1;
    let mut w = world(&s);
    w.step(100, &fire()).expect("a step");
    for k in 101..200 {
        w.step(k, &idle(k)).expect("a step");
        assert_eq!(w.mechanism().state(), Grip::Armed, "fired early at k = {k}");
    }
    w.step(200, &idle(200)).expect("a step");
    assert_ne!(w.mechanism().state(), Grip::Armed, "not fired when due");
}

#[test]
fn a_command_the_mechanism_cannot_take_is_a_harness_error_with_the_time() {
    let mut w = world(&Scenario::nominal(1));
    for (what, requests) in [
        (
            "tension",
            MechanismRequests {
                tension: true,
                ..MechanismRequests::default()
            },
        ),
        (
            "escape",
            MechanismRequests {
                escape: true,
                ..MechanismRequests::default()
            },
        ),
    ] {
        let e = w
            .step(
                250,
                &Commands {
                    rotor_command: SVector::zeros(),
                    mechanism: Some(requests),
                },
            )
            .expect_err("refused in Armed");
        match &e {
            Error::Harness {
                t,
                what: text,
                source,
            } => {
                assert!((t - 0.25).abs() < 1e-12);
                assert!(text.contains(what) && text.contains("Armed"), "{text}");
                assert!(source.is_some());
            }
            other => panic!("{other}"),
        }
        assert!(e.to_string().starts_with("t = 0.250 s: "), "{e}");
    }
}

#[test]
fn a_damaged_rotor_turns_at_the_root_of_its_thrust_fraction() {
    let mut s = Scenario::nominal(1);
    s.faults.rotor_loss = Some(RotorLoss {
        start: 0.2,
        rotor: 2,
        fraction: 0.25,
    });
    let mut w = world(&s);
    let mut before = SVector::<f64, 4>::zeros();
    for k in 0..600 {
        if k == 200 {
            before = w.state().rotor_speed;
        }
        let c = hover(&w, k, 1.0);
        w.step(k, &c).expect("a step");
    }
    let speed = w.state().rotor_speed;
    assert!((before[2] / before[0] - 1.0).abs() < 1e-9, "{before}");
    assert!((speed[2] / speed[0] - 0.5).abs() < 0.02, "{speed}");
    assert!((speed[1] / speed[0] - 1.0).abs() < 1e-9);
}

#[test]
fn the_truth_carries_the_scenarios_model_errors() {
    let mut s = Scenario::nominal(1);
    s.mass_error = 0.2;
    s.inertia_error = -0.3;
    let nominal = quad_dynamics::QuadParams::paper_drone();
    let truth = truth_params(&s);
    assert!((truth.mass - 1.2 * nominal.mass).abs() < 1e-12);
    for i in 0..3 {
        assert!((truth.inertia[i] - 0.7 * nominal.inertia[i]).abs() < 1e-15);
    }
    let w = world(&s);
    assert!((w.vehicle().mass() - 1.2 * nominal.mass).abs() < 1e-12);
    // The nominal ratios are the controllers' business: the truth ignores them.
    let mut s2 = Scenario::nominal(1);
    s2.nominal_mass_ratio = 3.0;
    assert_eq!(truth_params(&s2).mass, nominal.mass);
}

#[test]
fn the_fan_blows_across_the_path_at_the_wind_station_only_in_its_window() {
    let w = world(&Scenario::nominal(1));
    let station = Vector3::new(3.0, 0.0, 1.0);
    assert!(
        w.wind(&station, 0.0).norm() < 1e-9,
        "no wind before the fan starts"
    );
    let gust = w.wind(&station, 8.0);
    assert!(gust.y > 5.0, "the fan blows +y at the station: {gust}");
    let still = world(&Scenario {
        fan_speed: 0.0,
        turbulence: 0.0,
        ..Scenario::nominal(1)
    });
    assert!(still.wind(&station, 8.0).norm() < 1e-12);
    // Far from the fan's axis (at the perch) the jet has spread out.
    let at_perch = w.wind(&Vector3::new(7.0, 0.0, 1.8), 8.0);
    assert!(at_perch.norm() < 0.5 * gust.norm(), "{at_perch}");
}

#[test]
fn a_world_can_be_built_for_every_turbulence_model_and_position_sensor() {
    use perching_mission::scenario::{PositionSensor, TurbulenceModel};
    for model in [TurbulenceModel::GaussMarkov, TurbulenceModel::Dryden] {
        for sensor in [PositionSensor::White, PositionSensor::Lio] {
            let s = Scenario {
                turbulence_model: model,
                position_sensor: sensor,
                ..Scenario::nominal(3)
            };
            let mut w = world(&s);
            for k in 0..200 {
                w.sense(k);
                w.step(k, &idle(k)).expect("a step");
            }
            let fix = w.sense(200).position.expect("a position tick").position;
            assert!(fix.norm() < 0.1, "{model:?} {sensor:?}: {fix}");
            let text = format!("{w:?}");
            assert!(text.contains("Armed"), "{text}");
        }
    }
}

/// The trigger-delay fault promises that the mechanism fires "this long after the sequence
/// asks"; the pending trigger is only looked at when mechanism requests arrive (position
/// ticks, 100 Hz), so a delay that is not a multiple of 10 ms fires up to 10 ms late.
#[test]
fn a_delayed_trigger_fires_at_its_own_step() {
    let mut s = Scenario::nominal(1);
    s.faults.trigger_delay = 0.105;
    let mut w = world(&s);
    w.step(100, &fire()).expect("a step");
    for k in 101..=205 {
        w.step(k, &idle(k)).expect("a step");
    }
    assert_ne!(
        w.mechanism().state(),
        Grip::Armed,
        "not fired 105 ms after the request"
    );
}
