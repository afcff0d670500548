//! One perching mission: the truth model and the mechanism stepped together at the physics
//! rate, the sensors, the two loops at their own rates, and the mission sequence with its
//! failure paths.

use nalgebra::{SVector, Vector3};
use perch_model::{Mechanism, Perch, State as Grip};
use quad_dynamics::{
    FanJet, GustWindow, Inputs, QuadParams, Quadrotor, RigidBodyState, TimeGated, Turbulence,
    WindField, Wrench,
};

use crate::controllers::{Family, FlightController, Tuning, reference3, split};
use crate::flight::{actuate, attitude_from_force, thrust_force};
use crate::metrics::{Metrics, Recorder};
use crate::scenario::{Leg, Reference, Scenario, layout, layout::v};
use crate::sensors::{SensorSpec, Sensors};

/// Where the mission is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Phase {
    /// On the ground, rotors off, before the controllers engage.
    Grounded,
    /// Climbing to the cruise altitude.
    Takeoff,
    /// Flying to the wind station.
    ToWindStation,
    /// Holding position in the fan's gust.
    WindHold,
    /// Flying to the point below the perch.
    ToPerch,
    /// Holding below the perch while the camera measures it.
    Align,
    /// Rising to the bar; the mechanism is triggered on the camera's range.
    Approach,
    /// Strips closed on the bar; holding while the grip settles.
    Settle,
    /// Rotors winding down; the grip takes the weight.
    SpinDown,
    /// Hanging, propellers off.
    Perched,
    /// Rotors spinning up to hover before the escape.
    SpinUp,
    /// The reel re-tensions the strips; the drone is let go.
    Escape,
    /// Backing away below the perch.
    Descend,
    /// Flying to the landing point.
    ToLanding,
    /// Descending to the ground.
    Landing,
    /// Down, rotors off.
    Landed,
    /// A missed or failed perch: backing off and re-arming before another try.
    Retry,
    /// Something went wrong: descending to land where it is.
    Abort,
}

impl Phase {
    /// A stable small number for traces.
    #[must_use]
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// Why a mission aborted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AbortReason {
    /// The strips missed (or could not grip) too many times.
    PerchMissed,
    /// The grip slipped under the drone's weight.
    Slipped,
    /// Position error beyond what the vehicle can recover (a gust beyond authority).
    LostTracking,
    /// The attitude went past the safe tilt.
    ExcessiveTilt,
}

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

/// Gust + turbulence: the fan jet gated in time (strongest over 6–10 s), plus Gauss–Markov
/// turbulence scaled by the same gate.
struct Weather {
    fan: TimeGated<FanJet<f64>, f64>,
    turbulence: Turbulence<f64>,
    window: GustWindow<f64>,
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
        let sigma = Vector3::repeat(scenario.turbulence);
        let turbulence = Turbulence::new(Vector3::zeros(), sigma, 0.3, dt, scenario.seed ^ 0x7ab1e)
            .map_err(|e| format!("turbulence: {e}"))?;
        Ok(Weather {
            fan: TimeGated { inner: jet, window },
            turbulence,
            window,
        })
    }
}

impl WindField<f64> for Weather {
    fn velocity(&self, position: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.fan.velocity(position, t)
            + self.turbulence.velocity(position, t) * self.window.factor(t)
    }
}

/// Runs one mission.
///
/// # Errors
/// An invalid scenario or a parameter the libraries refused.
pub fn run(family: Family, scenario: &Scenario, tuning: &Tuning) -> Result<MissionResult, String> {
    scenario.validate()?;
    let rates = scenario.rates;
    let dt = 1.0 / f64::from(rates.physics);
    let attitude_every = rates.physics / rates.attitude;
    let position_every = rates.physics / rates.position;
    let position_period = f64::from(position_every) * dt;
    let attitude_period = f64::from(attitude_every) * dt;

    // The true vehicle differs from the nominal one the controllers know.
    let mut params = QuadParams::paper_drone();
    params.mass *= 1.0 + scenario.mass_error;
    params.inertia = params.inertia.map(|j| j * (1.0 + scenario.inertia_error));
    let quad = Quadrotor::<f64>::new(params).map_err(|e| format!("vehicle: {e}"))?;
    let nominal =
        Quadrotor::<f64>::new(QuadParams::paper_drone()).map_err(|e| format!("vehicle: {e}"))?;
    let mixer = *nominal.mixer();
    let (min_thrust_total, max_thrust_total) = {
        let (lo, hi) = mixer.thrust_limits();
        (4.0 * lo, 4.0 * hi)
    };

    let mut controller = FlightController::new(family, tuning, position_period, attitude_period)?;
    let mut mechanism = Mechanism::<f64>::paper();
    let perch = Perch::horizontal_y(scenario.perch_diameter).map_err(|e| format!("perch: {e}"))?;
    let bar = v(layout::PERCH);
    let mount = mechanism.mount_point();
    // Turbulence (correlation time 0.3 s) is sampled at the position-loop rate and held.
    let mut weather = Weather::new(scenario, position_period)?;
    let mut sensors = Sensors::new(
        SensorSpec::scaled(scenario.noise_scale),
        scenario.seed,
        scenario.position_dropout,
    );

    // At rest on the ground (sunk by its weight into the ground spring).
    let mut state = RigidBodyState::at_rest(Vector3::new(
        0.0,
        0.0,
        -quad.mass() * quad.gravity() / 2.0e4,
    ));
    let mut phase = Phase::Grounded;
    let mut phase_start = 0.0;
    let mut leg = Leg::Hold(Vector3::new(0.0, 0.0, 0.0));
    let mut reference = Reference::hold(Vector3::zeros());
    let mut euler_setpoint = Vector3::zeros();
    let mut thrust_setpoint = 0.0;
    let mut rotor_command = SVector::<f64, 4>::zeros();
    let mut ramp_from = SVector::<f64, 4>::zeros();
    let mut flying = false;
    let mut applied_force_sum = Vector3::zeros();
    let mut applied_force_count = 0u32;
    let mut bar_estimate: Option<Vector3<f64>> = None;
    let mut outcome = Outcome {
        success: false,
        landed: false,
        crashed: false,
        abort: None,
        attempts: 0,
    };
    let mut recorder =
        Recorder::new(nominal.total_power(&SVector::repeat(nominal.hover_rotor_speed())));
    let contact_height = bar.z - scenario.perch_diameter / 2.0 - mount.z;
    let planned_x = bar.x + scenario.approach_offset;
    let mut measured_euler = Vector3::zeros();
    let mut measured_position;
    let mut reached_perched = false;
    let mut released = false;
    let mut t = 0.0;
    let steps = (layout::END / dt).round() as u64;

    for k in 0..steps {
        t = k as f64 * dt;
        let attitude_tick = k % u64::from(attitude_every) == 0;
        let position_tick = k % u64::from(position_every) == 0;

        if attitude_tick {
            measured_euler = sensors.attitude(t, &state.attitude);
        }
        if position_tick {
            weather.turbulence.advance();
            measured_position = sensors.position(t, &state.position);
            let camera_at = state.position + state.attitude * mount;
            let detection = sensors.camera(t, &camera_at, &state.attitude, &bar);
            // During a position dropout the bar's world position cannot be formed: keep the
            // last estimate rather than a NaN.
            if let (Some(rel), true) = (detection, measured_position.iter().all(|c| c.is_finite()))
            {
                bar_estimate = Some(measured_position + state.attitude * mount + rel);
            }

            // ---------------------------------------------------------------- the sequence
            let elapsed = t - phase_start;
            let mut next = phase;
            let mut engage = false;
            let here = if measured_position.iter().all(|c| c.is_finite()) {
                measured_position
            } else {
                reference.position
            };
            match phase {
                Phase::Grounded if t >= layout::ENGAGE => {
                    engage = true;
                    let cruise = Vector3::new(0.0, 0.0, layout::ALTITUDE);
                    leg = Leg::min_jerk(t, layout::TAKEOFF_DONE, here, cruise);
                    next = Phase::Takeoff;
                }
                Phase::Takeoff if t >= layout::TAKEOFF_DONE => {
                    leg = Leg::min_jerk(
                        t,
                        layout::AT_WIND_STATION,
                        reference.position,
                        v(layout::WIND_STATION),
                    );
                    next = Phase::ToWindStation;
                }
                Phase::ToWindStation if t >= layout::AT_WIND_STATION => {
                    leg = Leg::Hold(v(layout::WIND_STATION));
                    next = Phase::WindHold;
                }
                Phase::WindHold if t >= layout::LEAVE_WIND_STATION => {
                    let below =
                        Vector3::new(planned_x, 0.0, contact_height - layout::APPROACH_DEPTH);
                    leg = Leg::min_jerk(t, layout::BELOW_PERCH, reference.position, below);
                    next = Phase::ToPerch;
                }
                Phase::ToPerch if t >= layout::BELOW_PERCH => {
                    leg = Leg::Hold(reference.position);
                    next = Phase::Align;
                }
                Phase::Align => {
                    // Centre under the bar as the camera sees it.
                    if let Some(b) = bar_estimate {
                        let target =
                            Vector3::new(b.x, 0.0, contact_height - layout::APPROACH_DEPTH);
                        let goal = match leg {
                            Leg::MinJerk(segment) => segment.p1,
                            Leg::Hold(p) => p,
                            Leg::Climb { .. } => reference.position,
                        };
                        // Re-plan only when the camera moves the goal by more than a centimetre.
                        if (target - goal).norm() > 0.01 {
                            leg = Leg::min_jerk(t, t + 0.8, reference.position, target);
                        }
                    }
                    let ready = mechanism.state() == Grip::Armed;
                    if elapsed >= (layout::START_APPROACH - layout::BELOW_PERCH) && ready {
                        outcome.attempts += 1;
                        leg = Leg::Climb {
                            t0: t,
                            p0: reference.position,
                            speed: layout::APPROACH_SPEED,
                            blend: 0.4,
                        };
                        next = Phase::Approach;
                    }
                }
                Phase::Approach => {
                    // Trigger when the camera puts the bar within a closure's travel: the strips
                    // need the servo latency plus about 20 ms to reach a perch.
                    let gap = bar_estimate.map(|b| {
                        b.z - scenario.perch_diameter / 2.0 - (measured_position.z + mount.z)
                    });
                    if mechanism.state() == Grip::Armed && gap.is_some_and(|g| g <= 0.03) {
                        let _ = mechanism.trigger();
                    }
                    let overshoot = reference.position.z > contact_height + 0.15;
                    match mechanism.state() {
                        Grip::Gripped => {
                            recorder.mark_contact(t, mechanism.closure_time());
                            leg = Leg::Hold(here);
                            next = Phase::Settle;
                        }
                        Grip::FreeClosed => {
                            next = begin_retry(&mut leg, &mut mechanism, reference.position, t)
                        }
                        _ if overshoot => {
                            // Never triggered (no detection): back off and try again.
                            next = begin_retry(&mut leg, &mut mechanism, reference.position, t);
                        }
                        _ => {}
                    }
                }
                Phase::Retry => {
                    if outcome.attempts >= 3 {
                        outcome.abort.get_or_insert(AbortReason::PerchMissed);
                        next = begin_abort(&mut leg, reference.position, t);
                    } else if elapsed >= 1.5 && mechanism.state() == Grip::Armed {
                        next = Phase::Align;
                    }
                }
                Phase::Settle if elapsed >= 0.5 && mechanism.is_holding() => {
                    ramp_from = rotor_command;
                    flying = false;
                    next = Phase::SpinDown;
                }
                Phase::Settle | Phase::SpinDown | Phase::Perched
                    if mechanism.state() == Grip::Slipped =>
                {
                    // Fell off: catch it and land (in `Settle` the loops are still flying).
                    outcome.abort.get_or_insert(AbortReason::Slipped);
                    engage = !flying;
                    next = begin_abort(&mut leg, here, t);
                }
                Phase::SpinDown if elapsed >= layout::SPIN_DOWN => {
                    reached_perched = true;
                    recorder.mark_perched(t, true);
                    next = Phase::Perched;
                }
                Phase::Perched if elapsed >= layout::HANG => {
                    recorder.mark_perched(t, false);
                    ramp_from = rotor_command;
                    next = Phase::SpinUp;
                }
                Phase::SpinUp if elapsed >= layout::SPIN_UP => {
                    engage = true;
                    leg = Leg::Hold(here);
                    let _ = mechanism.escape();
                    next = Phase::Escape;
                }
                Phase::Escape if matches!(mechanism.state(), Grip::Released | Grip::Slipped) => {
                    released = true;
                    let below = here - Vector3::new(0.0, 0.0, 0.5);
                    leg = Leg::min_jerk(t, t + 2.0, reference.position, below);
                    next = Phase::Descend;
                }
                Phase::Descend if elapsed >= 2.0 => {
                    let over = Vector3::new(layout::LANDING[0], layout::LANDING[1], 0.6);
                    leg = Leg::min_jerk(t, t + 4.0, reference.position, over);
                    next = Phase::ToLanding;
                }
                Phase::ToLanding if elapsed >= 4.0 => {
                    leg = Leg::Climb {
                        t0: t,
                        p0: reference.position,
                        speed: -0.3,
                        blend: 0.5,
                    };
                    next = Phase::Landing;
                }
                Phase::Landing | Phase::Abort if leg_is_descent(&leg) && here.z < 0.03 => {
                    flying = false;
                    outcome.landed = true;
                    next = Phase::Landed;
                }
                Phase::Abort if !leg_is_descent(&leg) && elapsed >= 2.0 => {
                    leg = Leg::Climb {
                        t0: t,
                        p0: reference.position,
                        speed: -0.4,
                        blend: 0.5,
                    };
                }
                _ => {}
            }
            // A gust beyond authority or a tumble: abort to a safe landing where it is.
            if flying && !matches!(next, Phase::Abort | Phase::Landed | Phase::Landing) {
                let tilt = (state.attitude * Vector3::z()).z.clamp(-1.0, 1.0).acos();
                let lost = (here - reference.position).norm() > 1.5;
                if lost || tilt > 70_f64.to_radians() {
                    outcome.abort.get_or_insert(if lost {
                        AbortReason::LostTracking
                    } else {
                        AbortReason::ExcessiveTilt
                    });
                    next = begin_abort(&mut leg, here, t);
                }
            }
            if engage {
                flying = true;
                reset_loops(&mut controller, &here, &measured_euler);
                applied_force_sum = Vector3::zeros();
                applied_force_count = 0;
            }
            if next != phase {
                phase = next;
                phase_start = t;
            }
            reference = leg.at(t);

            // ------------------------------------------------------------- position loop
            if flying {
                if applied_force_count > 0 {
                    let _ = controller
                        .position
                        .report_applied(&(applied_force_sum / f64::from(applied_force_count)));
                }
                applied_force_sum = Vector3::zeros();
                applied_force_count = 0;
                let command = controller
                    .position
                    .tick(&measured_position, &reference3(&reference));
                let (force, saturated) = split(&command);
                let setpoint = attitude_from_force(
                    &force,
                    0.0,
                    35_f64.to_radians(),
                    min_thrust_total,
                    max_thrust_total,
                );
                thrust_setpoint = setpoint.thrust;
                euler_setpoint = setpoint.euler;
                recorder.position_tick(
                    t,
                    position_period,
                    &state.position,
                    &reference,
                    saturated || setpoint.tilt_limited,
                    !command.status.is_fresh(),
                );
            }
        }

        // ------------------------------------------------------------------ attitude loop
        if attitude_tick {
            if flying {
                // Each loop is told what its downstream actually delivered. The attitude loop:
                // the torque the rotors produced over the last period, from the ESCs' speed
                // telemetry (motor lag and mixer clipping included; told the command instead,
                // its disturbance estimate fights the 40–70 ms motor lag and the loop rings).
                let euler_for_mixing = if measured_euler.iter().all(|c| c.is_finite()) {
                    measured_euler
                } else {
                    euler_setpoint
                };
                let produced = mixer.from_speeds(&state.rotor_speed);
                let w = quad_dynamics::euler::euler_rate_matrix(&euler_for_mixing);
                let _ = controller
                    .attitude
                    .report_applied(&(w.transpose() * produced.torque));
                let attitude_reference = sat_control::Reference::hold(euler_setpoint);
                let command = controller
                    .attitude
                    .tick(&measured_euler, &attitude_reference);
                let (torque, saturated) = split(&command);
                let actuation = actuate(&mixer, thrust_setpoint, &torque, &euler_for_mixing);
                rotor_command = actuation.rotor_command;
                // The position loop: the thrust the mixer allocated (after the tilt limit and
                // its clipping) along the measured thrust axis. Motor effects stay in its
                // disturbance estimate, where the law cancels them (the asymmetric spin-up /
                // spin-down lag turns command noise into a mean thrust excess).
                applied_force_sum += thrust_force(actuation.achieved_thrust, &euler_for_mixing);
                applied_force_count += 1;
                recorder.attitude_tick(
                    t,
                    attitude_period,
                    &state.attitude,
                    &euler_setpoint,
                    saturated,
                    actuation.clipped,
                );
            } else {
                // Rotors follow the spin-down / spin-up ramps, or stay off.
                let s = ((t - phase_start) / layout::SPIN_DOWN).clamp(0.0, 1.0);
                rotor_command = match phase {
                    Phase::SpinDown => ramp_from * (1.0 - s),
                    Phase::SpinUp => {
                        let up = ((t - phase_start) / layout::SPIN_UP).clamp(0.0, 1.0);
                        let hover = SVector::repeat(nominal.hover_rotor_speed());
                        ramp_from + (hover - ramp_from) * up
                    }
                    _ => SVector::zeros(),
                };
            }
        }

        // ------------------------------------------------------------------ physics
        let kinematics = mechanism.kinematics(
            perch,
            state.position - bar,
            state.velocity,
            state.attitude,
            state.body_rate,
        );
        let grip = mechanism
            .step(dt, &kinematics)
            .unwrap_or_else(|_| perch_model::Wrench::zero());
        let arm = state.attitude * mount;
        let ground = ground_wrench(&state);
        let external = Wrench::world(
            grip.force + ground.force,
            grip.torque + arm.cross(&grip.force) + ground.torque,
        );
        let inputs = Inputs {
            rotor_command,
            external,
        };
        let (next_state, report) = quad.step(&state, &inputs, &weather, t, dt);
        recorder.physics_step(
            t,
            dt,
            report.energy,
            &next_state,
            &grip.force,
            mechanism.state(),
            phase,
        );
        if k % 10 == 0 {
            recorder.trace(
                t,
                phase,
                &state,
                &reference,
                &euler_setpoint,
                &rotor_command,
                &weather.velocity(&state.position, t),
                &mechanism,
            );
        }
        state = next_state;

        if !state.is_finite() {
            outcome.crashed = true;
            break;
        }
        if state.position.z < -0.05 && state.velocity.norm() > 2.0 {
            outcome.crashed = true;
        }
        if phase == Phase::Landed && t - phase_start > 1.0 {
            break;
        }
    }
    let upright = (state.attitude * Vector3::z()).z > 0.5;
    if !upright && state.position.z < 0.2 {
        outcome.crashed = true;
    }
    outcome.success = reached_perched
        && released
        && outcome.landed
        && outcome.abort.is_none()
        && !outcome.crashed;
    let (metrics, trace) = recorder.finish(t);
    Ok(MissionResult {
        family,
        scenario: scenario.clone(),
        outcome,
        metrics,
        trace,
    })
}

fn leg_is_descent(leg: &Leg) -> bool {
    matches!(leg, Leg::Climb { speed, .. } if *speed < 0.0)
}

fn reset_loops(controller: &mut FlightController, position: &Vector3<f64>, euler: &Vector3<f64>) {
    let _ = controller.position.reset(position);
    let _ = controller.attitude.reset(euler);
}

/// Backs off 0.3 m and re-tensions the strips before another try.
fn begin_retry(leg: &mut Leg, mechanism: &mut Mechanism<f64>, from: Vector3<f64>, t: f64) -> Phase {
    let _ = mechanism.tension();
    *leg = Leg::min_jerk(t, t + 1.5, from, from - Vector3::new(0.0, 0.0, 0.3));
    Phase::Retry
}

/// Stops where it is, then descends to the ground.
fn begin_abort(leg: &mut Leg, here: Vector3<f64>, t: f64) -> Phase {
    *leg = Leg::min_jerk(t, t + 2.0, here, here);
    Phase::Abort
}
