//! Integration tests of the perching mission, one binary (one link) for all of them:
//! the nominal mission, determinism, the failure paths (wrong perch, sensor dropout, a gust
//! beyond authority), randomised scenarios, and the sharded sweep.
//!
//! Every mission here is a full 1 kHz simulation (about 20–40 ms each in release); the
//! workspace runs its tests with `cargo test --workspace --release`.

mod comparison;
mod failures;
mod nominal;
mod random;
mod sweep;

use std::sync::OnceLock;

use perching_mission::flight::Phase;
use perching_mission::mission::{self, MissionResult};
use perching_mission::{Family, Scenario, Tuning};

/// Runs one mission with the default tuning.
pub fn fly(family: Family, scenario: &Scenario) -> MissionResult {
    mission::run(family, scenario, &Tuning::default())
        .unwrap_or_else(|e| panic!("{family}: the mission could not be set up: {e}"))
}

/// The nominal mission (seed 1) of every family, flown once and shared by the tests.
pub fn nominal() -> &'static [MissionResult] {
    static RESULTS: OnceLock<Vec<MissionResult>> = OnceLock::new();
    RESULTS.get_or_init(|| {
        Family::ALL
            .iter()
            .map(|&f| fly(f, &Scenario::nominal(1)))
            .collect()
    })
}

/// Every number of every trace row is finite, time increases, and the metrics that are always
/// defined are finite.
pub fn assert_finite(r: &MissionResult, label: &str) {
    assert!(!r.trace.is_empty(), "{label} {}: empty trace", r.family);
    let mut last_t = f64::NEG_INFINITY;
    for row in &r.trace {
        let scalars = [row.t, row.closure];
        let values = row
            .position
            .iter()
            .chain(row.reference.iter())
            .chain(row.euler_deg.iter())
            .chain(row.euler_setpoint_deg.iter())
            .chain(row.rotor_command.iter())
            .chain(row.wind.iter())
            .chain(scalars.iter());
        for v in values {
            assert!(
                v.is_finite(),
                "{label} {}: non-finite trace value at t = {}: {row:?}",
                r.family,
                row.t
            );
        }
        assert!(row.t > last_t, "{label} {}: time not increasing", r.family);
        last_t = row.t;
    }
    let m = &r.metrics;
    for (name, v) in [
        ("energy", m.energy_j),
        ("peak grip force", m.peak_grip_force),
        ("perched time", m.perched_s),
        ("perched energy", m.perched_energy_j),
        ("energy saved", m.energy_saved_j),
        ("duration", m.duration_s),
        ("position saturated", m.position_saturated_s),
        ("attitude saturated", m.attitude_saturated_s),
        ("mixer clipped", m.mixer_clipped_s),
        ("held", m.held_s),
    ] {
        assert!(v.is_finite(), "{label} {}: {name} = {v}", r.family);
    }
    for s in m.position_error_cm {
        assert!(
            s.mean.is_finite(),
            "{label} {}: position stats {s:?}",
            r.family
        );
    }
}

/// Landed under control, not crashed, down on the ground and upright at the end.
pub fn assert_landed_safely(r: &MissionResult, label: &str) {
    let o = &r.outcome;
    assert!(o.landed, "{label} {}: did not land: {o:?}", r.family);
    assert!(!o.crashed, "{label} {}: crashed: {o:?}", r.family);
    let last = r.trace.last().expect("a trace");
    assert_eq!(
        last.phase,
        Phase::Landed,
        "{label} {}: ends in {:?}",
        r.family,
        last.phase
    );
    assert!(
        last.position.z.abs() < 0.05,
        "{label} {}: ends at height {} m",
        r.family,
        last.position.z
    );
    // The ground model is a point contact at the centre of mass with no restoring torque, so the
    // drone rests at the attitude it touched down with: a landing in the 35 m/s gust ends
    // rolled about 13° into the wind. Upright enough, well short of the 60° crash criterion.
    assert!(
        last.euler_deg.x.abs() < 30.0 && last.euler_deg.y.abs() < 30.0,
        "{label} {}: ends tilted {:?}°",
        r.family,
        last.euler_deg
    );
}

/// The propellers were never off while the mechanism held the drone: no hang at all.
pub fn assert_never_hung(r: &MissionResult, label: &str) {
    assert!(!r.outcome.success, "{label} {}: {:?}", r.family, r.outcome);
    assert_eq!(r.metrics.perched_s, 0.0, "{label} {}: hung", r.family);
    assert!(
        r.trace.iter().all(|row| row.phase != Phase::Perched),
        "{label} {}: reached the Perched phase",
        r.family
    );
}
