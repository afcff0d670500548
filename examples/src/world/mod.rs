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
    CaptureOutcome, Mechanism, MechanismParams, MechanismWrench, PerchBody, PerchPhysics,
    PerchSystem, State as Grip, TipState, VehicleState,
};
use quad_dynamics::{Inputs, QuadParams, Quadrotor, RigidBodyState, WindField, Wrench};

pub use ground::HARD_TOUCHDOWN_SPEED;

pub use crate::signals::{CameraReading, Commands, MechanismRequests, PositionReadings, Readings};

use crate::error::{Error, LibraryError, Result};
use crate::scenario::{Aim, Faults, PositionSensor, Scenario, layout, layout::v};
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
    /// How a closure that ended in this step ended: captured (with the gap at the strips'
    /// arrival) or missed (closed on air).
    pub capture: Option<CaptureOutcome<f64>>,
    /// The grip broke under overload in this step.
    pub slipped: bool,
    /// The perch tip's deflection (δ₁ nearest world up, δ₂) \[m\] (zero on a rigid perch).
    pub tip_deflection: nalgebra::Vector2<f64>,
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
    /// The perch's tip at rest (on a branch, where the grip holds) \[m\].
    bar: Vector3<f64>,
    mount: Vector3<f64>,
    faults: Faults,
    /// The mechanism and the perch as one body; on a branch the tip's state is integrated
    /// with the vehicle's at `substeps` per physics step.
    system: PerchSystem<f64>,
    substeps: u32,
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
            .field("grip", &self.system.mechanism().state())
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
        let material = scenario.perch.material();
        let capacity = material
            .capacity()
            .map_err(|e| Error::model("grip capacity", e))?;
        let mechanism = Mechanism::<f64>::with_physics(
            &mechanism_params,
            capacity,
            &PerchPhysics::physical(material),
        )
        .map_err(|e| Error::model("mechanism", e))?;
        let body = PerchBody::new(
            scenario.perch.body(scenario.perch_diameter),
            [0.0, 1.0, 0.0],
        )
        .map_err(|e| Error::model("perch", e))?;
        let substeps = if body.is_compliant() {
            BRANCH_SUBSTEPS
        } else {
            1
        };
        let system = PerchSystem::new(mechanism, body);
        let mount = system.mechanism().mount_point();
        // Turbulence (correlation time 0.3 s) is sampled at the position-loop rate and held.
        let weather = Weather::new(scenario, position_period)?;
        let lio = (scenario.position_sensor == PositionSensor::Lio)
            .then(|| LioSpec::scaled(scenario.noise_scale));
        let mut sensors = Sensors::new(
            SensorSpec::scaled(scenario.noise_scale),
            lio,
            scenario.seed,
            scenario.position_dropout,
        )
        .with_faults(scenario.faults);
        if scenario.aim == Aim::Camera {
            sensors = sensors.with_camera_error(scenario.seed, scenario.noise_scale);
        }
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
            bar: v(layout::PERCH),
            mount,
            faults: scenario.faults,
            system,
            substeps,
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
        self.system.mechanism()
    }
    /// The perch's tip state (at rest on a rigid perch).
    #[must_use]
    pub fn tip(&self) -> &TipState<f64> {
        self.system.tip()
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
                .camera(t, &camera_at, &state.attitude, &self.tip_position())
                .map(|bar_from_camera| CameraReading {
                    lever,
                    bar_from_camera,
                });
            PositionReadings {
                position,
                camera,
                grip: self.system.mechanism().state(),
                holding: self.system.mechanism().is_holding(),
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
        // Every step: a pending (late) trigger fires at its own step, not at the next request.
        self.command_mechanism(t, commands.mechanism.unwrap_or_default())?;
        let closure_time = self.system.mechanism().closure_time();
        let before = self.state;
        let h = dt / f64::from(self.substeps);
        let mut energy = 0.0;
        let mut capture = None;
        let mut slipped = false;
        let mut first: Option<(Vector3<f64>, Vector3<f64>)> = None;
        let mut strike = false;
        for i in 0..self.substeps {
            let ts = t + f64::from(i) * h;
            let (force, mount_from_bar, e, event) = self.substep(ts, h, &commands.rotor_command);
            first.get_or_insert((force, mount_from_bar));
            energy += e;
            strike |= event.strike;
            slipped |= event.slipped;
            capture = event.capture.or(capture);
        }
        let (grip_force, mount_from_bar) = first.unwrap_or_default();
        Ok(StepReport {
            before,
            grip_force,
            mount_from_bar,
            closure_time,
            grip: self.system.mechanism().state(),
            closure: self.system.mechanism().closure_fraction(),
            capture,
            slipped,
            tip_deflection: self.system.tip().deflection,
            energy,
            crashed: strike || !self.state.is_finite(),
        })
    }

    /// Where the perch's tip is now (world) \[m\]: the rest point moved by the tip's deflection.
    fn tip_position(&self) -> Vector3<f64> {
        self.system
            .tip_pose()
            .map_or(self.bar, |pose| self.bar + pose.position())
    }

    /// The vehicle as the perch system takes it: from the tip's rest point.
    fn perch_view(&self, state: &RigidBodyState<f64>) -> VehicleState<f64> {
        VehicleState {
            position: state.position - self.bar,
            velocity: state.velocity,
            attitude: state.attitude,
            angular_velocity: state.body_rate,
        }
    }

    /// One integration step of `h`: the coupled wrench at the start (held over the step, as the
    /// ground's), the rigid body under it and the rotors, the perch tip by RK4 with the
    /// vehicle held, then the mechanism's events. Returns the mechanism's force on the
    /// airframe and the mount point from the perch (both at the start), the rotors' energy and
    /// the events.
    fn substep(
        &mut self,
        t: f64,
        h: f64,
        rotor_command: &nalgebra::SVector<f64, 4>,
    ) -> (Vector3<f64>, Vector3<f64>, f64, Events) {
        let state = self.state;
        let vehicle = self.perch_view(&state);
        let tip = *self.system.tip();
        let coupling = self.system.coupling(&tip, &vehicle).ok();
        if coupling.is_none() {
            // Non-finite kinematics: the vehicle state is already lost; no wrench.
            self.refusals += 1;
        }
        let grip = coupling.map_or_else(MechanismWrench::zero, |c| c.on_vehicle);
        let mount_from_bar = coupling.map_or(vehicle.position, |c| c.relative.position);
        let about_com = grip.to_body_about_com(&state.attitude, &self.mount);
        let ground = ground_wrench(&state);
        let mut command = *rotor_command;
        if let Some(loss) = self.faults.rotor_loss
            && t >= loss.start
        {
            command[loss.rotor] *= loss.fraction.sqrt();
        }
        // The ground's force acts at the centre of mass (its couple is its own).
        let inputs = Inputs {
            rotor_command: command,
            external: Wrench::body(
                about_com.force + state.attitude.inverse() * ground.force,
                about_com.torque + state.attitude.inverse() * ground.torque,
            ),
        };
        let (next_state, report) = self.quad.step(&state, &inputs, &self.weather, t, h);
        // The ground is stiff (it stops the drone within about a centimetre), so a strike is
        // told by its speed in contact, not by its depth.
        let strike = state.position.z < 0.0 && -state.velocity.z > HARD_TOUCHDOWN_SPEED;
        self.state = next_state;
        let tip_next = match coupling {
            Some(c) if self.system.body().is_compliant() => self.tip_rk4(&tip, &c, &vehicle, h),
            _ => tip,
        };
        let mut events = Events {
            strike,
            ..Events::default()
        };
        match self
            .system
            .step(h, &tip_next, &self.perch_view(&next_state))
        {
            Ok(r) => {
                events.capture = r.closure;
                events.slipped = r.slipped;
            }
            Err(_) => self.refusals += 1,
        }
        (grip.force, mount_from_bar, report.energy, events)
    }

    /// The tip advanced by `h` with RK4, the vehicle held at `vehicle` (the tip's modes are
    /// far faster than the vehicle's, and `h` is a fraction of a millisecond on a branch).
    fn tip_rk4(
        &self,
        tip: &TipState<f64>,
        first: &perch_model::Coupling<f64>,
        vehicle: &VehicleState<f64>,
        h: f64,
    ) -> TipState<f64> {
        let rate = |x: &TipState<f64>| {
            self.system
                .coupling(x, vehicle)
                .map_or_else(|_| TipState::rest(), |c| c.tip_rate)
        };
        let k1 = first.tip_rate;
        let k2 = rate(&tip.add_scaled(&k1, 0.5 * h));
        let k3 = rate(&tip.add_scaled(&k2, 0.5 * h));
        let k4 = rate(&tip.add_scaled(&k3, h));
        tip.add_scaled(&k1, h / 6.0)
            .add_scaled(&k2, h / 3.0)
            .add_scaled(&k3, h / 3.0)
            .add_scaled(&k4, h / 6.0)
    }

    fn command_mechanism(&mut self, t: f64, requests: MechanismRequests) -> Result<()> {
        let grip = self.system.mechanism().state();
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
            if self.system.mechanism().state() == Grip::Armed {
                self.system
                    .mechanism_mut()
                    .trigger()
                    .map_err(|e| refused("trigger", e))?;
            }
        }
        if requests.tension {
            self.system
                .mechanism_mut()
                .tension()
                .map_err(|e| refused("tension", e))?;
        }
        if requests.escape {
            self.system
                .mechanism_mut()
                .escape()
                .map_err(|e| refused("escape", e))?;
        }
        Ok(())
    }
}

/// What one integration step saw happen.
#[derive(Debug, Clone, Copy, Default)]
struct Events {
    strike: bool,
    capture: Option<CaptureOutcome<f64>>,
    slipped: bool,
}

/// Integration steps per physics step on a branch: 0.2 ms at 1 kHz, the step `perch-model`
/// asks for (the tip's torsion mode and the contact friction on the light tip are stiff).
pub const BRANCH_SUBSTEPS: u32 = 5;

/// The true airframe: the paper's drone with the scenario's mass and inertia errors.
#[must_use]
pub fn truth_params(scenario: &Scenario) -> QuadParams {
    let mut params = QuadParams::paper_drone();
    params.mass *= 1.0 + scenario.mass_error;
    params.inertia = params.inertia.map(|j| j * (1.0 + scenario.inertia_error));
    params
}
