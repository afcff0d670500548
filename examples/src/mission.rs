//! One perching mission: the [`World`] and the [`FlightComputer`] in one loop, one way per
//! physics step (readings → tick → step), and a [`Recorder`] that only watches.
//! [`Mission::new`] builds them from a scenario, [`Mission::step`] advances one physics step,
//! [`Mission::finish`] closes the books; [`run`] does all three.

use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{SVector, Vector3};
use perch_model::Mechanism;
use quad_dynamics::{QuadParams, Quadrotor, RigidBodyState};

use crate::error::{Error, Result};
use crate::flight::{AbortReason, Family, FlightComputer, FlightSetup, Phase, Plan, Tuning};
use crate::record::{AttitudeSample, Metrics, Recorder, Tick, TraceRow};
use crate::scenario::{Scenario, layout};
use crate::world::{World, truth_params};

/// How a mission ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The mechanism gripped, the drone hung with the propellers off, escaped and landed.
    pub success: bool,
    /// The drone reached the ground under control (after a success or an abort).
    pub landed: bool,
    /// The drone hit the ground hard or ended upside down.
    pub crashed: bool,
    /// The first abort, if any.
    pub abort: Option<AbortReason>,
    /// Perch attempts made.
    pub attempts: u32,
    /// Inputs a library refused (a non-finite report to a loop, a mechanism step on
    /// non-finite kinematics); each was handled (the previous value kept, no wrench applied)
    /// and is counted here.
    pub refusals: u32,
}

/// Every word [`Outcome::cause`] says.
pub const CAUSES: [&str; 7] = [
    "perched",
    "missed",
    "slipped",
    "lost-tracking",
    "tilt",
    "crashed",
    "incomplete",
];

impl Outcome {
    /// One word for tables: perched, missed, slipped, lost-tracking, tilt, crashed,
    /// incomplete.
    #[must_use]
    pub fn cause(&self) -> &'static str {
        match (self.crashed, self.abort, self.success) {
            (true, _, _) => "crashed",
            (_, Some(AbortReason::PerchMissed), _) => "missed",
            (_, Some(AbortReason::Slipped), _) => "slipped",
            (_, Some(AbortReason::LostTracking), _) => "lost-tracking",
            (_, Some(AbortReason::ExcessiveTilt), _) => "tilt",
            (_, None, true) => "perched",
            (_, None, false) => "incomplete",
        }
    }
}

/// Everything one mission produced.
#[derive(Debug, Clone)]
pub struct MissionResult {
    /// The family that flew.
    pub family: Family,
    /// The scenario flown.
    pub scenario: Scenario,
    /// How it ended.
    pub outcome: Outcome,
    /// Table I statistics, timing, energy.
    pub metrics: Metrics,
    /// The 100 Hz trace.
    pub trace: Vec<TraceRow>,
    /// The attitude and its set-point at every physics step around the first contact
    /// ([`record::CONTACT_WINDOW`](crate::record::CONTACT_WINDOW)); empty without a contact.
    pub contact_window: Vec<AttitudeSample>,
    /// The attitude set-point frozen at the first contact, the one the impact metrics measure
    /// against (its mean over [`record::FREEZE_AVERAGE`](crate::record::FREEZE_AVERAGE)
    /// before, yaw's the circular mean) \[deg\]; `None` without a contact.
    pub frozen_setpoint_deg: Option<nalgebra::Vector3<f64>>,
}

/// One mission in flight.
pub struct Mission {
    family: Family,
    scenario: Scenario,
    world: World,
    flight: FlightComputer,
    recorder: Recorder,
    dt: f64,
    steps: u64,
    k: u64,
    t: f64,
    crashed: bool,
    done: bool,
}

impl std::fmt::Debug for Mission {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mission")
            .field("family", &self.family)
            .field("t", &self.t)
            .field("phase", &self.flight.sequence().phase())
            .finish_non_exhaustive()
    }
}

impl Mission {
    /// Builds a mission of `family` flying `scenario` with `tuning`.
    ///
    /// The truth is the paper's drone with the scenario's *truth* errors (`mass_error`,
    /// `inertia_error`); the controllers know the nominal model `tuning.nominal_*` times the
    /// scenario's *nominal ratios* relative to the truth (`m0 = ratio · m`).
    ///
    /// # Errors
    /// An invalid scenario or a parameter the libraries refused.
    pub fn new(family: Family, scenario: &Scenario, tuning: &Tuning) -> Result<Self> {
        scenario.validate()?;
        let world = World::new(scenario)?;
        let rates = scenario.rates;
        let dt = 1.0 / f64::from(rates.physics);
        let position_period = f64::from(rates.physics / rates.position) * dt;
        let attitude_period = f64::from(rates.physics / rates.attitude) * dt;
        // The nominal model relative to the truth: m0/m and M0/M as the scenario states.
        let truth = truth_params(scenario);
        let true_mass_ratio = truth.mass / tuning.nominal_mass;
        let true_inertia_ratio = truth.inertia[0] / tuning.nominal_inertia[0];
        let flight_tuning = tuning.with_nominal_ratios(
            scenario.nominal_mass_ratio * true_mass_ratio,
            scenario.nominal_inertia_ratio * true_inertia_ratio,
        );
        let mount = world.mechanism().mount_point();
        let bar = layout::v(layout::PERCH);
        let plan = Plan {
            contact_height: bar.z - scenario.perch_diameter / 2.0 - mount.z,
            planned_x: bar.x + scenario.approach_offset,
            contact_offset: scenario.contact_offset,
            approach_speed: scenario.approach_speed,
            perch_radius: scenario.perch_diameter / 2.0,
            mount_height: mount.z,
        };
        let flight = FlightComputer::new(FlightSetup {
            family,
            tuning: flight_tuning,
            position_period,
            attitude_period,
            plan,
            observer_input: scenario.observer_input,
        })?;
        let nominal = Quadrotor::<f64>::new(QuadParams::paper_drone())
            .map_err(|e| Error::model("nominal vehicle", e))?;
        let recorder = Recorder::new(
            nominal.total_power(&SVector::repeat(nominal.hover_rotor_speed())),
            position_period,
            attitude_period,
            flight_tuning.nominal_mass,
        );
        Ok(Mission {
            family,
            scenario: scenario.clone(),
            world,
            flight,
            recorder,
            dt,
            steps: (layout::END / dt).round() as u64,
            k: 0,
            t: 0.0,
            crashed: false,
            done: false,
        })
    }

    /// Simulated time \[s\].
    #[must_use]
    pub fn time(&self) -> f64 {
        self.t
    }
    /// The sequence's phase.
    #[must_use]
    pub fn phase(&self) -> Phase {
        self.flight.sequence().phase()
    }
    /// The true state.
    #[must_use]
    pub fn state(&self) -> &RigidBodyState<f64> {
        self.world.state()
    }
    /// The mechanism.
    #[must_use]
    pub fn mechanism(&self) -> &Mechanism<f64> {
        self.world.mechanism()
    }
    /// The world (the truth).
    #[must_use]
    pub fn world(&self) -> &World {
        &self.world
    }
    /// The flight computer.
    #[must_use]
    pub fn flight(&self) -> &FlightComputer {
        &self.flight
    }
    /// The mission is over (landed and still for a second, crashed, or out of time).
    #[must_use]
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Advances one physics step: the sensors read the world, the flight computer ticks on
    /// what they read, the world steps on its commands, the recorder watches.
    ///
    /// # Errors
    /// A command the mechanism refused in a state where the sequence believed it legal, or
    /// a controller that could not be restarted: both are harness bugs, not flight events.
    pub fn step(&mut self) -> Result<()> {
        if self.done {
            return Ok(());
        }
        let k = self.k;
        self.t = k as f64 * self.dt;
        let readings = self.world.sense(k);
        let flight = self.flight.tick(&readings)?;
        let step = self.world.step(k, &flight.commands)?;
        self.recorder.record(&Tick {
            k,
            t: self.t,
            dt: self.dt,
            flight: &flight,
            step: &step,
            computer: &self.flight,
            world: &self.world,
        });
        let sequence = self.flight.sequence();
        if step.crashed {
            // A crash ends the mission: the drone is not flown on (or perched) after it.
            self.crashed = true;
            self.done = true;
        }
        if sequence.phase() == Phase::Landed && self.t - sequence.phase_start() > 1.0 {
            self.done = true;
        }
        self.k += 1;
        if self.k >= self.steps {
            self.done = true;
        }
        Ok(())
    }

    /// Flies until done.
    ///
    /// # Errors
    /// See [`Mission::step`].
    pub fn fly(&mut self) -> Result<()> {
        while !self.done {
            self.step()?;
        }
        Ok(())
    }

    /// Closes the books (and counts the mission's steps in [`steps_flown`]).
    #[must_use]
    pub fn finish(self) -> MissionResult {
        STEPS_FLOWN.fetch_add(self.k, Ordering::Relaxed);
        let state = self.world.state();
        let upright = (state.attitude * Vector3::z()).z > 0.5;
        let crashed = self.crashed || (!upright && state.position.z < 0.2);
        let seq = self.flight.sequence();
        let mut outcome = Outcome {
            success: false,
            landed: seq.landed(),
            crashed,
            abort: seq.abort(),
            attempts: seq.attempts(),
            refusals: self.flight.refusals() + self.world.refusals(),
        };
        outcome.success = seq.reached_perched()
            && seq.released()
            && outcome.landed
            && outcome.abort.is_none()
            && !outcome.crashed;
        let contact_window = self.recorder.contact_window();
        let frozen_setpoint_deg = self.recorder.frozen_setpoint_at_contact();
        let (metrics, trace) = self.recorder.finish(self.t);
        MissionResult {
            family: self.family,
            scenario: self.scenario,
            outcome,
            metrics,
            trace,
            contact_window,
            frozen_setpoint_deg,
        }
    }
}

/// Closed-loop vehicle steps (1 kHz truth steps, each with the sensors, the flight computer,
/// the mechanism and the perch) of every mission this process has finished.
static STEPS_FLOWN: AtomicU64 = AtomicU64::new(0);

/// The closed-loop vehicle steps of every mission this process has finished: a study reads it
/// before and after to state its throughput.
#[must_use]
pub fn steps_flown() -> u64 {
    STEPS_FLOWN.load(Ordering::Relaxed)
}

/// Runs one mission.
///
/// # Errors
/// An invalid scenario, a parameter the libraries refused, or a harness bug (see
/// [`Mission::step`]).
pub fn run(family: Family, scenario: &Scenario, tuning: &Tuning) -> Result<MissionResult> {
    let mut mission = Mission::new(family, scenario, tuning)?;
    mission.fly()?;
    Ok(mission.finish())
}

/// Runs one mission up to the spin-down after its grip (the second after contact is then
/// recorded) or to its end: what an impact study needs, in about half a mission's time. The
/// outcome is that of an unfinished mission (not landed).
///
/// # Errors
/// As [`run`].
pub fn run_through_impact(
    family: Family,
    scenario: &Scenario,
    tuning: &Tuning,
) -> Result<MissionResult> {
    let mut mission = Mission::new(family, scenario, tuning)?;
    while !mission.is_done() && mission.flight().sequence().phase() != Phase::SpinDown {
        mission.step()?;
    }
    Ok(mission.finish())
}
