//! One perching mission as a value: [`Mission::new`] builds the truth model, the mechanism,
//! the weather, the sensors and the family's controllers from a configuration; each
//! [`Mission::step`] advances one physics step, running the sequence and the position loop on
//! their ticks, the attitude loop on its, and the physics every step; [`Mission::finish`]
//! closes the books. [`run`] does all three.

mod sequence;

use nalgebra::{SVector, Vector3};
use perch_model::{Mechanism, MechanismParams, Perch, PinchCapstan};
use quad_dynamics::{
    Dryden, DrydenAxis, FanJet, GustWindow, Inputs, Mixer, QuadParams, Quadrotor, RigidBodyState,
    SplitMix64, TimeGated, Turbulence, WindField, Wrench,
};

pub use sequence::{AbortReason, Observation, Phase, Plan, Requests, Sequencer};

use crate::controllers::{Family, FlightController, Tuning, split};
use crate::flight::{actuate, attitude_from_force, thrust_force};
use crate::metrics::{Metrics, Recorder};
use crate::scenario::{
    ObserverInput, PositionSensor, Scenario, TurbulenceModel, layout, layout::v,
};
use crate::sensors::{LioSpec, SensorSpec, Sensors};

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
    /// Inputs a library refused during the flight (a non-finite report to a loop, a
    /// mechanism step on non-finite kinematics); each was handled (the previous value kept,
    /// no wrench applied) and is counted here.
    pub refusals: u32,
}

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
    pub trace: Vec<crate::metrics::TraceRow>,
}

/// The ground: a stiff, damped contact below z = 0 for the centre of mass, with friction.
/// A touchdown faster than this \[m/s, downwards\] counts as a crash: almost four times the
/// fastest descent the sequence commands (0.4 m/s in an abort), where a 2.7 kg frame on
/// rigid legs takes damage and its propellers strike.
pub const HARD_TOUCHDOWN_SPEED: f64 = 1.5;

fn ground_wrench(state: &RigidBodyState<f64>) -> Wrench<f64> {
    let z = state.position.z;
    if z >= 0.0 {
        return Wrench::zero();
    }
    let normal = (-2.0e4 * z - 600.0 * state.velocity.z).max(0.0);
    let friction = Vector3::new(-40.0 * state.velocity.x, -40.0 * state.velocity.y, 0.0);
    let world_rate = state.attitude * state.body_rate;
    Wrench::world(Vector3::new(0.0, 0.0, normal) + friction, -world_rate * 2.0)
}

/// The turbulence inside the gust, of the scenario's model.
enum Gusts {
    GaussMarkov(Turbulence<f64>),
    /// Dryden filters and their own normal stream.
    Dryden(Box<Dryden<f64>>, SplitMix64),
}

/// Gust + turbulence, both gated by the paper's fan window (strongest over 6–10 s).
struct Weather {
    fan: TimeGated<FanJet<f64>, f64>,
    turbulence: TimeGated<Gusts, f64>,
}

impl WindField<f64> for Gusts {
    fn velocity(&self, position: &Vector3<f64>, t: f64) -> Vector3<f64> {
        match self {
            Gusts::GaussMarkov(field) => field.velocity(position, t),
            Gusts::Dryden(field, _) => field.velocity(position, t),
        }
    }
}

impl Weather {
    fn new(scenario: &Scenario, dt: f64) -> Result<Self, String> {
        let window = GustWindow::paper_fan();
        let jet = FanJet::new(
            v(layout::FAN_ORIGIN),
            Vector3::y(),
            scenario.fan_speed,
            layout::FAN_CORE,
        )
        .map_err(|e| format!("fan: {e}"))?;
        let gusts = match scenario.turbulence_model {
            TurbulenceModel::GaussMarkov => {
                let sigma = Vector3::repeat(scenario.turbulence);
                Gusts::GaussMarkov(
                    Turbulence::new(Vector3::zeros(), sigma, 0.3, dt, scenario.seed ^ 0x7ab1e)
                        .map_err(|e| format!("turbulence: {e}"))?,
                )
            }
            TurbulenceModel::Dryden => {
                // MIL-F-8785C low altitude at the cruise altitude (the 10 ft values below
                // 10 ft), its W20 chosen so that the horizontal intensity σ_u is the
                // scenario's turbulence; the jet sweeps the eddies past at the fan speed.
                let unit = DrydenAxis::low_altitude(layout::ALTITUDE, 1.0)
                    .map_err(|e| format!("dryden: {e}"))?;
                let axes =
                    DrydenAxis::low_altitude(layout::ALTITUDE, scenario.turbulence / unit[0].sigma)
                        .map_err(|e| format!("dryden: {e}"))?;
                let field = Dryden::new(Vector3::zeros(), scenario.fan_speed.max(1.0), axes, dt)
                    .map_err(|e| format!("dryden: {e}"))?;
                Gusts::Dryden(Box::new(field), SplitMix64::new(scenario.seed ^ 0xd17d))
            }
        };
        Ok(Weather {
            fan: TimeGated { inner: jet, window },
            turbulence: TimeGated {
                inner: gusts,
                window,
            },
        })
    }

    /// Draws the next turbulence sample (at the position-loop rate).
    fn advance(&mut self) {
        match &mut self.turbulence.inner {
            Gusts::GaussMarkov(field) => field.advance(),
            Gusts::Dryden(field, normal) => field.advance(normal),
        }
    }
}

impl WindField<f64> for Weather {
    fn velocity(&self, position: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.fan.velocity(position, t) + self.turbulence.velocity(position, t)
    }
}

/// The flight computer's model of its four motors: each rotor speed follows its command
/// through the nominal first-order lag, spinning up and down with their own time constants.
#[derive(Debug, Clone, Copy)]
struct RotorModel {
    pole_up: f64,
    pole_down: f64,
    speed: SVector<f64, 4>,
}

impl RotorModel {
    fn new(up: f64, down: f64, period: f64) -> Self {
        RotorModel {
            pole_up: (-period / up).exp(),
            pole_down: (-period / down).exp(),
            speed: SVector::zeros(),
        }
    }
    /// Holds `command` for one period.
    fn update(&mut self, command: &SVector<f64, 4>) {
        for (w, &c) in self.speed.iter_mut().zip(command.iter()) {
            let pole = if c > *w { self.pole_up } else { self.pole_down };
            *w = c + (*w - c) * pole;
        }
    }
}

/// The fixed part of a mission, computed once by [`Mission::new`].
struct Setup {
    family: Family,
    scenario: Scenario,
    dt: f64,
    attitude_every: u64,
    position_every: u64,
    position_period: f64,
    attitude_period: f64,
    quad: Quadrotor<f64>,
    mixer: Mixer<f64>,
    thrust_range: (f64, f64),
    hover_rotor_speed: f64,
    perch: Perch<f64>,
    bar: Vector3<f64>,
    mount: Vector3<f64>,
    steps: u64,
}

/// What the loops last asked the actuators for, and what the observers are told.
struct Actuators {
    euler_setpoint: Vector3<f64>,
    thrust_setpoint: f64,
    rotor_command: SVector<f64, 4>,
    ramp_from: SVector<f64, 4>,
    applied_force_sum: Vector3<f64>,
    applied_force_count: u32,
    /// The flight computer's motor model, driven by the rotor commands.
    rotors: RotorModel,
    /// The generalised torque the mixer allocated at the last attitude tick.
    allocated_torque: Vector3<f64>,
}

/// One mission in flight.
pub struct Mission {
    setup: Setup,
    controller: FlightController,
    mechanism: Mechanism<f64>,
    weather: Weather,
    sensors: Sensors,
    recorder: Recorder,
    sequence: Sequencer,
    actuators: Actuators,
    state: RigidBodyState<f64>,
    measured_euler: Vector3<f64>,
    measured_position: Vector3<f64>,
    bar_estimate: Option<Vector3<f64>>,
    crashed: bool,
    refusals: u32,
    pending_trigger: Option<f64>,
    k: u64,
    t: f64,
    done: bool,
}

impl std::fmt::Debug for Mission {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mission")
            .field("family", &self.setup.family)
            .field("t", &self.t)
            .field("phase", &self.sequence.phase())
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
    pub fn new(family: Family, scenario: &Scenario, tuning: &Tuning) -> Result<Self, String> {
        scenario.validate()?;
        let rates = scenario.rates;
        let dt = 1.0 / f64::from(rates.physics);
        let attitude_every = u64::from(rates.physics / rates.attitude);
        let position_every = u64::from(rates.physics / rates.position);
        let position_period = position_every as f64 * dt;
        let attitude_period = attitude_every as f64 * dt;

        let mut params = QuadParams::paper_drone();
        params.mass *= 1.0 + scenario.mass_error;
        params.inertia = params.inertia.map(|j| j * (1.0 + scenario.inertia_error));
        let quad = Quadrotor::<f64>::new(params).map_err(|e| format!("vehicle: {e}"))?;
        // The nominal model relative to the truth: m0/m and M0/M as the scenario states.
        let true_mass_ratio = params.mass / tuning.nominal_mass;
        let true_inertia_ratio = params.inertia[0] / tuning.nominal_inertia[0];
        let tuning = tuning.with_nominal_ratios(
            scenario.nominal_mass_ratio * true_mass_ratio,
            scenario.nominal_inertia_ratio * true_inertia_ratio,
        );
        // The flight computer's mixer is built from the nominal airframe (geometry and rotor
        // coefficients are known; mass and inertia do not enter the mixer).
        let nominal = Quadrotor::<f64>::new(QuadParams::paper_drone())
            .map_err(|e| format!("vehicle: {e}"))?;
        let mixer = *nominal.mixer();
        let (lo, hi) = mixer.thrust_limits();
        let controller = FlightController::new(family, &tuning, position_period, attitude_period)?;

        let mut mechanism_params = MechanismParams::paper_mechanism();
        mechanism_params.strip_asymmetry = scenario.strip_asymmetry;
        let mechanism = Mechanism::<f64>::new(&mechanism_params, PinchCapstan::paper())
            .map_err(|e| format!("mechanism: {e}"))?;
        let perch =
            Perch::horizontal_y(scenario.perch_diameter).map_err(|e| format!("perch: {e}"))?;
        let bar = v(layout::PERCH);
        let mount = mechanism.mount_point();
        // Turbulence (correlation time 0.3 s) is sampled at the position-loop rate and held.
        let weather = Weather::new(scenario, position_period)?;
        let lio = (scenario.position_sensor == PositionSensor::Lio)
            .then(|| LioSpec::scaled(scenario.noise_scale));
        let sensors = Sensors::new(
            SensorSpec::scaled(scenario.noise_scale),
            lio,
            scenario.seed,
            scenario.position_dropout,
        )
        .with_faults(scenario.faults);
        let recorder = Recorder::new(
            nominal.total_power(&SVector::repeat(nominal.hover_rotor_speed())),
            position_period,
            attitude_period,
            tuning.nominal_mass,
        );
        let contact_height = bar.z - scenario.perch_diameter / 2.0 - mount.z;
        let sequence = Sequencer::new(Plan {
            contact_height,
            planned_x: bar.x + scenario.approach_offset,
            contact_offset: scenario.contact_offset,
            approach_speed: scenario.approach_speed,
            perch_radius: scenario.perch_diameter / 2.0,
            mount_height: mount.z,
        });
        // At rest on the ground (sunk by its weight into the ground spring).
        let state = RigidBodyState::at_rest(Vector3::new(
            0.0,
            0.0,
            -quad.mass() * quad.gravity() / 2.0e4,
        ));
        let actuators = Actuators {
            euler_setpoint: Vector3::zeros(),
            thrust_setpoint: 0.0,
            rotor_command: SVector::zeros(),
            ramp_from: SVector::zeros(),
            applied_force_sum: Vector3::zeros(),
            applied_force_count: 0,
            rotors: RotorModel::new(
                tuning.motor_time_constant_up,
                tuning.motor_time_constant_down,
                attitude_period,
            ),
            allocated_torque: Vector3::zeros(),
        };
        Ok(Mission {
            setup: Setup {
                family,
                scenario: scenario.clone(),
                dt,
                attitude_every,
                position_every,
                position_period,
                attitude_period,
                hover_rotor_speed: nominal.hover_rotor_speed(),
                quad,
                mixer,
                thrust_range: (4.0 * lo, 4.0 * hi),
                perch,
                bar,
                mount,
                steps: (layout::END / dt).round() as u64,
            },
            controller,
            mechanism,
            weather,
            sensors,
            recorder,
            sequence,
            actuators,
            state,
            measured_euler: Vector3::zeros(),
            measured_position: Vector3::repeat(f64::NAN),
            bar_estimate: None,
            crashed: false,
            refusals: 0,
            pending_trigger: None,
            k: 0,
            t: 0.0,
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
        self.sequence.phase()
    }
    /// The true state.
    #[must_use]
    pub fn state(&self) -> &RigidBodyState<f64> {
        &self.state
    }
    /// The mechanism.
    #[must_use]
    pub fn mechanism(&self) -> &Mechanism<f64> {
        &self.mechanism
    }
    /// The mission is over (landed and still for a second, crashed, or out of time).
    #[must_use]
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Advances one physics step: sensors, sequence and position loop on their ticks, the
    /// attitude loop on its, then the truth model and the mechanism.
    ///
    /// # Errors
    /// A command the mechanism refused in a state where the sequence believed it legal, or
    /// a controller that could not be restarted: both are harness bugs, not flight events.
    pub fn step(&mut self) -> Result<(), String> {
        if self.done {
            return Ok(());
        }
        let k = self.k;
        self.t = k as f64 * self.setup.dt;
        if k.is_multiple_of(self.setup.attitude_every) {
            self.measured_euler = self.sensors.attitude(self.t, &self.state.attitude);
        }
        if k.is_multiple_of(self.setup.position_every) {
            self.sense_position();
            self.sequence_tick()?;
            if self.sequence.flying() {
                self.position_tick();
            }
        }
        if k.is_multiple_of(self.setup.attitude_every) {
            if self.sequence.flying() {
                self.attitude_tick();
            } else {
                self.ramp_rotors();
            }
        }
        self.physics_tick();
        self.k += 1;
        if self.k >= self.setup.steps {
            self.done = true;
        }
        Ok(())
    }

    fn sense_position(&mut self) {
        self.weather.advance();
        self.measured_position = self.sensors.position(
            self.t,
            self.setup.position_period,
            &self.state.position,
            &self.state.velocity,
        );
        let camera_at = self.state.position + self.state.attitude * self.setup.mount;
        let detection =
            self.sensors
                .camera(self.t, &camera_at, &self.state.attitude, &self.setup.bar);
        // During a position dropout the bar's world position cannot be formed: keep the last
        // estimate rather than a NaN.
        if let (Some(rel), true) = (
            detection,
            self.measured_position.iter().all(|c| c.is_finite()),
        ) {
            self.bar_estimate =
                Some(self.measured_position + self.state.attitude * self.setup.mount + rel);
        }
    }

    fn sequence_tick(&mut self) -> Result<(), String> {
        let t = self.t;
        let tilt = (self.state.attitude * Vector3::z())
            .z
            .clamp(-1.0, 1.0)
            .acos();
        let req = self.sequence.advance(&Observation {
            t,
            measured: self.measured_position,
            bar: self.bar_estimate,
            grip: self.mechanism.state(),
            holding: self.mechanism.is_holding(),
            tilt,
        });
        let grip = self.mechanism.state();
        let refused = |what: &str, e: perch_model::Error| {
            format!("t = {t:.3} s: the mechanism refused {what} in {grip:?}: {e}")
        };
        if req.trigger && self.pending_trigger.is_none() {
            self.pending_trigger = Some(t + self.setup.scenario.faults.trigger_delay);
        }
        // A late trigger (a fault) fires when due, if the strips are still armed.
        if let Some(due) = self.pending_trigger
            && t + 1e-9 >= due
        {
            self.pending_trigger = None;
            if self.mechanism.state() == perch_model::State::Armed {
                self.mechanism
                    .trigger()
                    .map_err(|e| refused("trigger", e))?;
            }
        }
        if req.tension {
            self.mechanism
                .tension()
                .map_err(|e| refused("tension", e))?;
        }
        if req.escape {
            self.mechanism.escape().map_err(|e| refused("escape", e))?;
        }
        if req.contact {
            self.recorder
                .mark_contact(t, self.mechanism.closure_time(), self.sequence.attempts());
        }
        if let Some(perched) = req.perched {
            self.recorder.mark_perched(t, perched);
        }
        if req.release_rotors {
            self.actuators.ramp_from = self.actuators.rotor_command;
        }
        if req.engage {
            self.engage_loops()?;
        }
        Ok(())
    }

    /// Restarts both loops at rest on what the flight computer knows: the measurement, or the
    /// reference and the set-point where a measurement is missing.
    fn engage_loops(&mut self) -> Result<(), String> {
        let here = if self.measured_position.iter().all(|c| c.is_finite()) {
            self.measured_position
        } else {
            self.sequence.reference().position
        };
        let euler = if self.measured_euler.iter().all(|c| c.is_finite()) {
            self.measured_euler
        } else {
            self.actuators.euler_setpoint
        };
        self.controller
            .position
            .reset(&here)
            .map_err(|e| format!("t = {:.3} s: position loop reset: {e}", self.t))?;
        self.controller
            .attitude
            .reset(&euler)
            .map_err(|e| format!("t = {:.3} s: attitude loop reset: {e}", self.t))?;
        let a = &mut self.actuators;
        a.applied_force_sum = Vector3::zeros();
        a.applied_force_count = 0;
        // The motor model restarts from what the rotors were last asked for.
        a.rotors.speed = a.rotor_command;
        Ok(())
    }

    fn position_tick(&mut self) {
        let a = &mut self.actuators;
        if a.applied_force_count > 0 {
            let applied = a.applied_force_sum / f64::from(a.applied_force_count);
            if self.controller.position.report_applied(&applied).is_err() {
                self.refusals += 1;
            }
        }
        a.applied_force_sum = Vector3::zeros();
        a.applied_force_count = 0;
        let reference = *self.sequence.reference();
        let command = self
            .controller
            .position
            .tick(&self.measured_position, &reference);
        let (force, saturated) = split(&command);
        let (min_thrust, max_thrust) = self.setup.thrust_range;
        let setpoint =
            attitude_from_force(&force, 0.0, 35_f64.to_radians(), min_thrust, max_thrust);
        a.thrust_setpoint = setpoint.thrust;
        a.euler_setpoint = setpoint.euler;
        self.recorder
            .position_command(self.t, &force, &setpoint.euler);
        self.recorder.position_tick(
            self.t,
            self.setup.position_period,
            &self.state.position,
            &reference,
            saturated || setpoint.tilt_limited,
            !command.status.is_fresh(),
        );
    }

    fn attitude_tick(&mut self) {
        let a = &mut self.actuators;
        let euler_for_mixing = if self.measured_euler.iter().all(|c| c.is_finite()) {
            self.measured_euler
        } else {
            a.euler_setpoint
        };
        let w = quad_dynamics::euler::euler_rate_matrix(&euler_for_mixing);
        // Each loop is told what its downstream delivered over the last period.
        // Commanded (what the flight computer knows, no telemetry): the attitude observers get
        // the rotor commands through the flight computer's motor model (first-order, 40 ms up,
        // 70 ms down) mapped by the mixer, since the motors' lag is as slow as their
        // estimate (a single linear lag on the torque is not enough: the asymmetric constants
        // and thrust ∝ ω² turn command noise into torque the lag does not predict, and the
        // cascaded EHGO's loop rang on it); the position loop, whose observer is 4× slower
        // than the motors, and the PIDs, whose anti-windup needs the clipping only, get the
        // mixer's allocation, so that the motors' effects (the spin-up/down asymmetry turns
        // command noise into a mean thrust excess) stay in the disturbance the law cancels.
        // Achieved: the rotors' output from speed telemetry, for both loops.
        let telemetry = self.setup.mixer.from_speeds(&self.state.rotor_speed);
        let modelled = self.setup.mixer.from_speeds(&a.rotors.speed);
        let applied_torque = match (self.setup.scenario.observer_input, self.setup.family) {
            (ObserverInput::Achieved, _) => w.transpose() * telemetry.torque,
            (ObserverInput::Commanded, Family::Pid) => a.allocated_torque,
            (ObserverInput::Commanded, _) => w.transpose() * modelled.torque,
        };
        if self
            .controller
            .attitude
            .report_applied(&applied_torque)
            .is_err()
        {
            self.refusals += 1;
        }
        let attitude_reference = sat_control::Reference::hold(a.euler_setpoint);
        let command = self
            .controller
            .attitude
            .tick(&self.measured_euler, &attitude_reference);
        let (torque, saturated) = split(&command);
        let actuation = actuate(
            &self.setup.mixer,
            a.thrust_setpoint,
            &torque,
            &euler_for_mixing,
        );
        a.rotor_command = actuation.rotor_command;
        a.rotors.update(&a.rotor_command);
        a.allocated_torque = actuation.achieved_generalized_torque;
        a.applied_force_sum += match self.setup.scenario.observer_input {
            ObserverInput::Commanded => thrust_force(actuation.achieved_thrust, &euler_for_mixing),
            ObserverInput::Achieved => thrust_force(telemetry.thrust, &euler_for_mixing),
        };
        a.applied_force_count += 1;
        self.recorder.attitude_tick(
            self.t,
            self.setup.attitude_period,
            &self.state.attitude,
            &a.euler_setpoint,
            saturated,
            actuation.clipped,
        );
    }

    /// With the loops off the rotors follow the spin-down / spin-up ramps, or stay off.
    fn ramp_rotors(&mut self) {
        let a = &mut self.actuators;
        let elapsed = self.t - self.sequence.phase_start();
        a.rotor_command = match self.sequence.phase() {
            Phase::SpinDown => a.ramp_from * (1.0 - (elapsed / layout::SPIN_DOWN).clamp(0.0, 1.0)),
            Phase::SpinUp => {
                let up = (elapsed / layout::SPIN_UP).clamp(0.0, 1.0);
                let hover = SVector::repeat(self.setup.hover_rotor_speed);
                a.ramp_from + (hover - a.ramp_from) * up
            }
            _ => SVector::zeros(),
        };
    }

    fn physics_tick(&mut self) {
        let (t, dt) = (self.t, self.setup.dt);
        let state = &self.state;
        let kinematics = self.mechanism.kinematics(
            self.setup.perch,
            state.position - self.setup.bar,
            state.velocity,
            state.attitude,
            state.body_rate,
        );
        let grip = match self.mechanism.step(dt, &kinematics) {
            Ok(wrench) => wrench,
            Err(_) => {
                // Non-finite kinematics: the vehicle state is already lost; no wrench.
                self.refusals += 1;
                perch_model::MechanismWrench::zero()
            }
        };
        self.recorder.mechanism_force(
            t,
            dt,
            &grip.force,
            self.sequence.attempts(),
            &(kinematics.position),
        );
        let ground = ground_wrench(state);
        // The mechanism's force acts at its mount point; its couple and the ground's add.
        let body_force = state.attitude.inverse() * grip.force;
        let body_couple = state.attitude.inverse() * (grip.torque + ground.torque);
        let mut rotor_command = self.actuators.rotor_command;
        if let Some((start, index, fraction)) = self.setup.scenario.faults.rotor_loss
            && t >= start
        {
            rotor_command[index] *= fraction.sqrt();
        }
        let inputs = Inputs {
            rotor_command,
            external: Wrench::body(
                body_force + state.attitude.inverse() * ground.force,
                body_couple,
            )
            .at_point(self.setup.mount),
        };
        // The ground force then also acts at the mount point: subtract its spurious moment.
        let mut inputs = inputs;
        let ground_body = state.attitude.inverse() * ground.force;
        inputs.external.torque -= self.setup.mount.cross(&ground_body);
        let (next_state, report) = self.setup.quad.step(state, &inputs, &self.weather, t, dt);
        self.recorder.physics_step(
            t,
            dt,
            report.energy,
            &next_state,
            &grip.force,
            self.mechanism.state(),
            self.sequence.phase(),
        );
        if self.k.is_multiple_of(10) {
            self.recorder.trace(
                t,
                self.sequence.phase(),
                state,
                self.sequence.reference(),
                &self.actuators.euler_setpoint,
                &self.actuators.rotor_command,
                &self.weather.velocity(&state.position, t),
                &self.mechanism,
            );
        }
        // The ground is stiff (it stops the drone within about a centimetre), so a strike is
        // told by its speed in contact, not by its depth.
        let strike = state.position.z < 0.0 && -state.velocity.z > HARD_TOUCHDOWN_SPEED;
        self.state = next_state;
        if !self.state.is_finite() {
            self.crashed = true;
            self.done = true;
        }
        // A crash ends the mission: the drone is not flown on (or perched) after it.
        if strike {
            self.crashed = true;
            self.done = true;
        }
        if self.sequence.phase() == Phase::Landed && t - self.sequence.phase_start() > 1.0 {
            self.done = true;
        }
    }

    /// Flies until done.
    ///
    /// # Errors
    /// See [`Mission::step`].
    pub fn fly(&mut self) -> Result<(), String> {
        while !self.done {
            self.step()?;
        }
        Ok(())
    }

    /// Closes the books.
    #[must_use]
    pub fn finish(self) -> MissionResult {
        let upright = (self.state.attitude * Vector3::z()).z > 0.5;
        let crashed = self.crashed || (!upright && self.state.position.z < 0.2);
        let seq = &self.sequence;
        let mut outcome = Outcome {
            success: false,
            landed: seq.landed(),
            crashed,
            abort: seq.abort(),
            attempts: seq.attempts(),
            refusals: self.refusals,
        };
        outcome.success = seq.reached_perched()
            && seq.released()
            && outcome.landed
            && outcome.abort.is_none()
            && !outcome.crashed;
        let (metrics, trace) = self.recorder.finish(self.t);
        MissionResult {
            family: self.setup.family,
            scenario: self.setup.scenario,
            outcome,
            metrics,
            trace,
        }
    }
}

/// Runs one mission.
///
/// # Errors
/// An invalid scenario, a parameter the libraries refused, or a harness bug (see
/// [`Mission::step`]).
pub fn run(family: Family, scenario: &Scenario, tuning: &Tuning) -> Result<MissionResult, String> {
    let mut mission = Mission::new(family, scenario, tuning)?;
    mission.fly()?;
    Ok(mission.finish())
}
