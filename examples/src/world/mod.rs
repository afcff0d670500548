//! The simulated world: the truth the flight computer never sees. The vehicle's rigid body
//! (`quad-dynamics`), the perch and its mechanism (`perch-model`), the ground, the weather and
//! the injected faults, with the sensors as the only way out: [`World::sense`] gives
//! [`Readings`], [`World::step`] takes [`Commands`] and advances the truth by one physics
//! step.

mod ground;
pub mod sensors;
mod weather;

use nalgebra::Vector3;
use perch_model::{
    Mechanism, MechanismParams, MechanismWrench, Perch, PinchCapstan, State as Grip,
};
use quad_dynamics::{Inputs, QuadParams, Quadrotor, RigidBodyState, WindField, Wrench};

pub use ground::HARD_TOUCHDOWN_SPEED;

pub use crate::signals::{CameraReading, Commands, MechanismRequests, PositionReadings, Readings};

use crate::error::{Error, LibraryError, Result};
use crate::scenario::{Faults, PositionSensor, Scenario, layout, layout::v};
use ground::ground_wrench;
use sensors::{LioSpec, SensorSpec, Sensors};
use weather::Weather;

/// What one physics step did, for the recorder (the truth before the step, the forces).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The truth state at the start of the step.
    pub before: RigidBodyState<f64>,
    /// The mechanism's force on the airframe (world) \[N\].
    pub grip_force: Vector3<f64>,
    /// The mount point relative to the bar's axis (world) \[m\].
    pub mount_from_bar: Vector3<f64>,
    /// The mechanism's contact time, as it stood before the step \[s\].
    pub closure_time: Option<f64>,
    /// The mechanism's state after the step.
    pub grip: Grip,
    /// The strips' closure fraction after the step.
    pub closure: f64,
    /// Electrical energy the rotors drew over the step \[J\].
    pub energy: f64,
    /// The vehicle struck the ground too fast, or its state became non-finite.
    pub crashed: bool,
}

/// The truth, the mechanism, the weather and the sensors of one mission.
pub struct World {
    dt: f64,
    attitude_every: u64,
    position_every: u64,
    position_period: f64,
    quad: Quadrotor<f64>,
    perch: Perch<f64>,
    bar: Vector3<f64>,
    mount: Vector3<f64>,
    faults: Faults,
    mechanism: Mechanism<f64>,
    weather: Weather,
    sensors: Sensors,
    state: RigidBodyState<f64>,
    pending_trigger: Option<f64>,
    refusals: u32,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("state", &self.state)
            .field("grip", &self.mechanism.state())
            .finish_non_exhaustive()
    }
}

impl World {
    /// The world of `scenario` (validated by the caller): the paper's drone with the scenario's
    /// truth errors, at rest on the ground at the origin.
    ///
    /// # Errors
    /// A parameter a library refused.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        let rates = scenario.rates;
        let dt = 1.0 / f64::from(rates.physics);
        let attitude_every = u64::from(rates.physics / rates.attitude);
        let position_every = u64::from(rates.physics / rates.position);
        let position_period = position_every as f64 * dt;
        let quad = Quadrotor::<f64>::new(truth_params(scenario))
            .map_err(|e| Error::model("vehicle", e))?;
        let mut mechanism_params = MechanismParams::paper_mechanism();
        mechanism_params.strip_asymmetry = scenario.strip_asymmetry;
        let mechanism = Mechanism::<f64>::new(&mechanism_params, PinchCapstan::paper())
            .map_err(|e| Error::model("mechanism", e))?;
        let perch =
            Perch::horizontal_y(scenario.perch_diameter).map_err(|e| Error::model("perch", e))?;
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
        // At rest on the ground (sunk by its weight into the ground spring).
        let state = RigidBodyState::at_rest(Vector3::new(
            0.0,
            0.0,
            -quad.mass() * quad.gravity() / ground::STIFFNESS,
        ));
        Ok(World {
            dt,
            attitude_every,
            position_every,
            position_period,
            quad,
            perch,
            bar: v(layout::PERCH),
            mount,
            faults: scenario.faults,
            mechanism,
            weather,
            sensors,
            state,
            pending_trigger: None,
            refusals: 0,
        })
    }

    /// The true state.
    #[must_use]
    pub fn state(&self) -> &RigidBodyState<f64> {
        &self.state
    }
    /// The true vehicle (the scenario's mass and inertia).
    #[must_use]
    pub fn vehicle(&self) -> &Quadrotor<f64> {
        &self.quad
    }
    /// The mechanism.
    #[must_use]
    pub fn mechanism(&self) -> &Mechanism<f64> {
        &self.mechanism
    }
    /// The wind velocity at `position` and time `t` \[m/s\].
    #[must_use]
    pub fn wind(&self, position: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.weather.velocity(position, t)
    }
    /// Inputs a library refused (a mechanism step on non-finite kinematics), each handled.
    #[must_use]
    pub fn refusals(&self) -> u32 {
        self.refusals
    }

    /// Samples the sensors due at step `k`: the attitude estimate on attitude ticks; on
    /// position ticks the turbulence's next draw, the position fix, the camera and the
    /// mechanism's switches.
    pub fn sense(&mut self, k: u64) -> Readings {
        let t = k as f64 * self.dt;
        let state = self.state;
        let euler = k
            .is_multiple_of(self.attitude_every)
            .then(|| self.sensors.attitude(t, &state.attitude));
        let position = k.is_multiple_of(self.position_every).then(|| {
            self.weather.advance();
            let position =
                self.sensors
                    .position(t, self.position_period, &state.position, &state.velocity);
            let lever = state.attitude * self.mount;
            let camera_at = state.position + lever;
            let camera = self
                .sensors
                .camera(t, &camera_at, &state.attitude, &self.bar)
                .map(|bar_from_camera| CameraReading {
                    lever,
                    bar_from_camera,
                });
            PositionReadings {
                position,
                camera,
                grip: self.mechanism.state(),
                holding: self.mechanism.is_holding(),
                tilt: (state.attitude * Vector3::z()).z.clamp(-1.0, 1.0).acos(),
            }
        });
        Readings {
            k,
            t,
            euler,
            position,
            rotor_speed: state.rotor_speed,
        }
    }

    /// Applies `commands` and advances the truth from step `k` by one physics step: the
    /// mechanism's commands (a late trigger, a fault, fires when due), the mechanism, the
    /// ground, the rotors (with a rotor-loss fault) and the rigid body under the weather.
    ///
    /// # Errors
    /// A mechanism command refused in a state where the sequence believed it legal: a harness
    /// bug, not a flight event.
    pub fn step(&mut self, k: u64, commands: &Commands) -> Result<StepReport> {
        let (t, dt) = (k as f64 * self.dt, self.dt);
        if let Some(requests) = commands.mechanism {
            self.command_mechanism(t, requests)?;
        }
        let closure_time = self.mechanism.closure_time();
        let state = self.state;
        let kinematics = self.mechanism.kinematics(
            self.perch,
            state.position - self.bar,
            state.velocity,
            state.attitude,
            state.body_rate,
        );
        let grip = if let Ok(wrench) = self.mechanism.step(dt, &kinematics) {
            wrench
        } else {
            // Non-finite kinematics: the vehicle state is already lost; no wrench.
            self.refusals += 1;
            MechanismWrench::zero()
        };
        let ground = ground_wrench(&state);
        // The mechanism's force acts at its mount point; its couple and the ground's add.
        let body_force = state.attitude.inverse() * grip.force;
        let body_couple = state.attitude.inverse() * (grip.torque + ground.torque);
        let mut rotor_command = commands.rotor_command;
        if let Some(loss) = self.faults.rotor_loss
            && t >= loss.start
        {
            rotor_command[loss.rotor] *= loss.fraction.sqrt();
        }
        let mut inputs = Inputs {
            rotor_command,
            external: Wrench::body(
                body_force + state.attitude.inverse() * ground.force,
                body_couple,
            )
            .at_point(self.mount),
        };
        // The ground force then also acts at the mount point: subtract its spurious moment.
        let ground_body = state.attitude.inverse() * ground.force;
        inputs.external.torque -= self.mount.cross(&ground_body);
        let (next_state, report) = self.quad.step(&state, &inputs, &self.weather, t, dt);
        // The ground is stiff (it stops the drone within about a centimetre), so a strike is
        // told by its speed in contact, not by its depth.
        let strike = state.position.z < 0.0 && -state.velocity.z > HARD_TOUCHDOWN_SPEED;
        self.state = next_state;
        Ok(StepReport {
            before: state,
            grip_force: grip.force,
            mount_from_bar: kinematics.position,
            closure_time,
            grip: self.mechanism.state(),
            closure: self.mechanism.closure_fraction(),
            energy: report.energy,
            crashed: strike || !self.state.is_finite(),
        })
    }

    fn command_mechanism(&mut self, t: f64, requests: MechanismRequests) -> Result<()> {
        let grip = self.mechanism.state();
        let refused = |what: &str, e: perch_model::Error| {
            Error::harness(
                t,
                format!("the mechanism refused {what} in {grip:?}"),
                Some(LibraryError::from(e)),
            )
        };
        if requests.trigger && self.pending_trigger.is_none() {
            self.pending_trigger = Some(t + self.faults.trigger_delay);
        }
        // A late trigger (a fault) fires when due, if the strips are still armed.
        if let Some(due) = self.pending_trigger
            && t + 1e-9 >= due
        {
            self.pending_trigger = None;
            if self.mechanism.state() == Grip::Armed {
                self.mechanism
                    .trigger()
                    .map_err(|e| refused("trigger", e))?;
            }
        }
        if requests.tension {
            self.mechanism
                .tension()
                .map_err(|e| refused("tension", e))?;
        }
        if requests.escape {
            self.mechanism.escape().map_err(|e| refused("escape", e))?;
        }
        Ok(())
    }
}

/// The true airframe: the paper's drone with the scenario's mass and inertia errors.
#[must_use]
pub fn truth_params(scenario: &Scenario) -> QuadParams {
    let mut params = QuadParams::paper_drone();
    params.mass *= 1.0 + scenario.mass_error;
    params.inertia = params.inertia.map(|j| j * (1.0 + scenario.inertia_error));
    params
}
