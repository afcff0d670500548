//! The flight computer: what the paper's drone runs. It knows the nominal model and what the
//! sensors report ([`Readings`]), never the truth; each [`FlightComputer::tick`] runs the
//! sequence and the position loop on position ticks, the attitude loop (or the rotor ramps)
//! on attitude ticks, and answers with [`Commands`] for the world.

pub mod actuation;
pub mod controllers;
pub mod sequence;
pub mod tuning;

use nalgebra::{SVector, Vector3};
use quad_dynamics::{Mixer, QuadParams, Quadrotor};

pub use controllers::{FlightController, Loop, split};
pub use sequence::{AbortReason, Observation, Phase, Plan, Requests, Sequencer};
pub use tuning::{
    Family, LoopGains, LoopRatios, PidScale, PidScales, TUNED_PID, TUNED_RATIOS, Tuning,
};

use crate::error::{Error, Result};
use crate::scenario::{ObserverInput, Reference, layout};
use crate::signals::{Commands, MechanismRequests, Readings};
use actuation::{RotorModel, actuate, attitude_from_force, thrust_force};

/// The largest tilt the position loop may ask for \[deg\].
const MAX_TILT_DEG: f64 = 35.0;

/// What the flight computer is built from: the family, its tuned (nominal) model, the loop
/// periods, the perch approach's plan and what the observers are told.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightSetup {
    /// The family that flies.
    pub family: Family,
    /// Its tuning, with the nominal model the controllers believe in.
    pub tuning: Tuning,
    /// Position-loop period \[s\].
    pub position_period: f64,
    /// Attitude-loop period \[s\].
    pub attitude_period: f64,
    /// The perch approach.
    pub plan: Plan,
    /// What the observers are told the applied input was.
    pub observer_input: ObserverInput,
}

/// What one tick decided, for the world (the commands) and for the recorder (the rest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightTick {
    /// For the world.
    pub commands: Commands,
    /// The strips closed on the bar at this tick (the sequence's contact).
    pub contact: bool,
    /// The propellers stopped (`Some(true)`) or are about to restart (`Some(false)`).
    pub perched: Option<bool>,
    /// The position loop ran.
    pub position: Option<PositionLoopTick>,
    /// The attitude loop ran.
    pub attitude: Option<AttitudeLoopTick>,
}

/// What the position loop did at a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionLoopTick {
    /// The world force it asked for \[N\].
    pub force: Vector3<f64>,
    /// The attitude set-point that force became \[rad\].
    pub euler_setpoint: Vector3<f64>,
    /// The law saturated or the tilt limit changed the direction.
    pub saturated: bool,
    /// The loop held its last command (a measurement it refused).
    pub held: bool,
}

/// What the attitude loop did at a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeLoopTick {
    /// The law saturated.
    pub saturated: bool,
    /// The mixer clipped a rotor.
    pub clipped: bool,
}

/// The flight computer of one mission.
pub struct FlightComputer {
    setup: FlightSetup,
    controller: FlightController,
    sequence: Sequencer,
    mixer: Mixer<f64>,
    thrust_range: (f64, f64),
    hover_rotor_speed: f64,
    measured_euler: Vector3<f64>,
    measured_position: Vector3<f64>,
    bar_estimate: Option<Vector3<f64>>,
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
    refusals: u32,
}

impl std::fmt::Debug for FlightComputer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FlightComputer")
            .field("family", &self.setup.family)
            .field("phase", &self.sequence.phase())
            .finish_non_exhaustive()
    }
}

impl FlightComputer {
    /// Builds the family's loops and the sequence, on the ground with the rotors off.
    ///
    /// # Errors
    /// A parameter a library refused.
    pub fn new(setup: FlightSetup) -> Result<Self> {
        // The mixer is built from the nominal airframe: geometry and rotor coefficients are
        // known, and mass and inertia do not enter it.
        let nominal = Quadrotor::<f64>::new(QuadParams::paper_drone())
            .map_err(|e| Error::model("nominal vehicle", e))?;
        let mixer = *nominal.mixer();
        let (lo, hi) = mixer.thrust_limits();
        let tuning = &setup.tuning;
        let controller = FlightController::new(
            setup.family,
            tuning,
            setup.position_period,
            setup.attitude_period,
        )?;
        Ok(FlightComputer {
            controller,
            sequence: Sequencer::new(setup.plan),
            mixer,
            thrust_range: (4.0 * lo, 4.0 * hi),
            hover_rotor_speed: nominal.hover_rotor_speed(),
            measured_euler: Vector3::zeros(),
            measured_position: Vector3::repeat(f64::NAN),
            bar_estimate: None,
            euler_setpoint: Vector3::zeros(),
            thrust_setpoint: 0.0,
            rotor_command: SVector::zeros(),
            ramp_from: SVector::zeros(),
            applied_force_sum: Vector3::zeros(),
            applied_force_count: 0,
            rotors: RotorModel::new(
                tuning.motor_time_constant_up,
                tuning.motor_time_constant_down,
                setup.attitude_period,
            ),
            allocated_torque: Vector3::zeros(),
            refusals: 0,
            setup,
        })
    }

    /// The sequence.
    #[must_use]
    pub fn sequence(&self) -> &Sequencer {
        &self.sequence
    }
    /// The family's loops.
    #[must_use]
    pub fn controller(&self) -> &FlightController {
        &self.controller
    }
    /// The attitude set-point of the last position tick \[rad\].
    #[must_use]
    pub fn euler_setpoint(&self) -> &Vector3<f64> {
        &self.euler_setpoint
    }
    /// The rotor commands in force \[rad/s\].
    #[must_use]
    pub fn rotor_command(&self) -> &SVector<f64, 4> {
        &self.rotor_command
    }
    /// The reference of the last position tick.
    #[must_use]
    pub fn reference(&self) -> &Reference {
        self.sequence.reference()
    }
    /// Reports a loop refused (a non-finite applied input), each handled by keeping the
    /// previous value.
    #[must_use]
    pub fn refusals(&self) -> u32 {
        self.refusals
    }

    /// One physics step's worth of flight software: reads `readings`, runs what is due.
    ///
    /// # Errors
    /// A loop that could not be restarted: a harness bug, not a flight event.
    pub fn tick(&mut self, readings: &Readings) -> Result<FlightTick> {
        let t = readings.t;
        if let Some(euler) = readings.euler {
            self.measured_euler = euler;
        }
        let mut tick = FlightTick {
            commands: Commands::default(),
            contact: false,
            perched: None,
            position: None,
            attitude: None,
        };
        if let Some(position) = readings.position {
            self.measured_position = position.position;
            // During a position dropout the bar's world position cannot be formed: keep the
            // last estimate rather than a NaN.
            if let (Some(camera), true) = (position.camera, all_finite(&self.measured_position)) {
                self.bar_estimate =
                    Some(self.measured_position + camera.lever + camera.bar_from_camera);
            }
            let req = self.sequence.advance(&Observation {
                t,
                measured: self.measured_position,
                bar: self.bar_estimate,
                grip: position.grip,
                holding: position.holding,
                tilt: position.tilt,
            });
            tick.commands.mechanism = Some(MechanismRequests {
                trigger: req.trigger,
                tension: req.tension,
                escape: req.escape,
            });
            tick.contact = req.contact;
            tick.perched = req.perched;
            if req.release_rotors {
                self.ramp_from = self.rotor_command;
            }
            if req.engage {
                self.engage_loops(t)?;
            }
            if self.sequence.flying() {
                tick.position = Some(self.position_tick());
            }
        }
        if readings.euler.is_some() {
            if self.sequence.flying() {
                tick.attitude = Some(self.attitude_tick(&readings.rotor_speed));
            } else {
                self.ramp_rotors(t);
            }
        }
        tick.commands.rotor_command = self.rotor_command;
        Ok(tick)
    }

    /// Restarts both loops at rest on what the flight computer knows: the measurement, or the
    /// reference and the set-point where a measurement is missing.
    fn engage_loops(&mut self, t: f64) -> Result<()> {
        let here = if all_finite(&self.measured_position) {
            self.measured_position
        } else {
            self.sequence.reference().position
        };
        let euler = if all_finite(&self.measured_euler) {
            self.measured_euler
        } else {
            self.euler_setpoint
        };
        let restart = |what: &str, e: sat_control::Error| {
            Error::harness(t, format!("{what} loop reset"), Some(e.into()))
        };
        self.controller
            .position
            .reset(&here)
            .map_err(|e| restart("position", e))?;
        self.controller
            .attitude
            .reset(&euler)
            .map_err(|e| restart("attitude", e))?;
        self.applied_force_sum = Vector3::zeros();
        self.applied_force_count = 0;
        // The motor model restarts from what the rotors were last asked for.
        self.rotors.speed = self.rotor_command;
        Ok(())
    }

    fn position_tick(&mut self) -> PositionLoopTick {
        if self.applied_force_count > 0 {
            let applied = self.applied_force_sum / f64::from(self.applied_force_count);
            if self.controller.position.report_applied(&applied).is_err() {
                self.refusals += 1;
            }
        }
        self.applied_force_sum = Vector3::zeros();
        self.applied_force_count = 0;
        let reference = *self.sequence.reference();
        let command = self
            .controller
            .position
            .tick(&self.measured_position, &reference);
        let (force, saturated) = split(&command);
        let (min_thrust, max_thrust) = self.thrust_range;
        let setpoint = attitude_from_force(
            &force,
            0.0,
            MAX_TILT_DEG.to_radians(),
            min_thrust,
            max_thrust,
        );
        self.thrust_setpoint = setpoint.thrust;
        self.euler_setpoint = setpoint.euler;
        PositionLoopTick {
            force,
            euler_setpoint: setpoint.euler,
            saturated: saturated || setpoint.tilt_limited,
            held: !command.status.is_fresh(),
        }
    }

    fn attitude_tick(&mut self, rotor_speed: &SVector<f64, 4>) -> AttitudeLoopTick {
        let euler_for_mixing = if all_finite(&self.measured_euler) {
            self.measured_euler
        } else {
            self.euler_setpoint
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
        let telemetry = self.mixer.from_speeds(rotor_speed);
        let modelled = self.mixer.from_speeds(&self.rotors.speed);
        let applied_torque = match (self.setup.observer_input, self.setup.family) {
            (ObserverInput::Achieved, _) => w.transpose() * telemetry.torque,
            (ObserverInput::Commanded, Family::Pid) => self.allocated_torque,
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
        let attitude_reference = sat_control::Reference::hold(self.euler_setpoint);
        let command = self
            .controller
            .attitude
            .tick(&self.measured_euler, &attitude_reference);
        let (torque, saturated) = split(&command);
        let actuation = actuate(
            &self.mixer,
            self.thrust_setpoint,
            &torque,
            &euler_for_mixing,
        );
        self.rotor_command = actuation.rotor_command;
        self.rotors.update(&self.rotor_command);
        self.allocated_torque = actuation.achieved_generalized_torque;
        self.applied_force_sum += match self.setup.observer_input {
            ObserverInput::Commanded => thrust_force(actuation.achieved_thrust, &euler_for_mixing),
            ObserverInput::Achieved => thrust_force(telemetry.thrust, &euler_for_mixing),
        };
        self.applied_force_count += 1;
        AttitudeLoopTick {
            saturated,
            clipped: actuation.clipped,
        }
    }

    /// With the loops off the rotors follow the spin-down / spin-up ramps, or stay off.
    fn ramp_rotors(&mut self, t: f64) {
        let elapsed = t - self.sequence.phase_start();
        self.rotor_command = match self.sequence.phase() {
            Phase::SpinDown => {
                self.ramp_from * (1.0 - (elapsed / layout::SPIN_DOWN).clamp(0.0, 1.0))
            }
            Phase::SpinUp => {
                let up = (elapsed / layout::SPIN_UP).clamp(0.0, 1.0);
                let hover = SVector::repeat(self.hover_rotor_speed);
                self.ramp_from + (hover - self.ramp_from) * up
            }
            _ => SVector::zeros(),
        };
    }
}

fn all_finite(v: &Vector3<f64>) -> bool {
    v.iter().all(|c| c.is_finite())
}
