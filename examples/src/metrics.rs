//! What a mission is judged by: the paper's Table I statistics, closure time, time spent
//! saturated, energy; and the 100 Hz trace.

use nalgebra::{SVector, UnitQuaternion, Vector3};
use perch_model::{Mechanism, State as Grip};
use quad_dynamics::RigidBodyState;

use crate::mission::Phase;
use crate::scenario::{Reference, layout};

/// Mean, standard deviation and maximum of |error| samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stat {
    /// Mean of |error|.
    pub mean: f64,
    /// Standard deviation of |error|.
    pub std: f64,
    /// Largest |error|.
    pub max: f64,
    /// How many samples.
    pub count: usize,
}

impl Stat {
    /// Statistics of the absolute values of `samples`.
    #[must_use]
    pub fn of(samples: impl Iterator<Item = f64> + Clone) -> Self {
        let count = samples.clone().count();
        if count == 0 {
            return Stat {
                mean: f64::NAN,
                std: f64::NAN,
                max: f64::NAN,
                count,
            };
        }
        let n = count as f64;
        let mean = samples.clone().map(f64::abs).sum::<f64>() / n;
        let var = samples
            .clone()
            .map(|x| (x.abs() - mean).powi(2))
            .sum::<f64>()
            / n;
        let max = samples.map(f64::abs).fold(0.0, f64::max);
        Stat {
            mean,
            std: var.sqrt(),
            max,
            count,
        }
    }
}

/// The numbers of one mission.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// |position − reference| per world axis over the gust window \[cm\] (Table I, lower half).
    pub position_error_cm: [Stat; 3],
    /// |attitude − set-point| per Euler axis around the impact \[deg\] (Table I, upper half).
    pub attitude_error_deg: [Stat; 3],
    /// When the strips closed on the bar \[s\].
    pub contact_time: Option<f64>,
    /// Trigger command to contact, servo latency included \[ms\].
    pub closure_time_ms: Option<f64>,
    /// Largest force the mechanism put on the airframe \[N\].
    pub peak_grip_force: f64,
    /// Time the position law was saturated (or the tilt limit active) \[s\].
    pub position_saturated_s: f64,
    /// Time the attitude law was saturated \[s\].
    pub attitude_saturated_s: f64,
    /// Time the mixer clipped a request \[s\].
    pub mixer_clipped_s: f64,
    /// Time a loop held its command because a sample was rejected \[s\].
    pub held_s: f64,
    /// Electrical energy drawn over the mission \[J\].
    pub energy_j: f64,
    /// Time hanging with the propellers off \[s\].
    pub perched_s: f64,
    /// Energy drawn while hanging \[J\].
    pub perched_energy_j: f64,
    /// Hovering for the same time would have drawn this much more \[J\].
    pub energy_saved_j: f64,
    /// Electrical power at hover \[W\].
    pub hover_power_w: f64,
    /// Simulated time \[s\].
    pub duration_s: f64,
}

/// One row of the 100 Hz trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRow {
    /// Time \[s\].
    pub t: f64,
    /// Mission phase.
    pub phase: Phase,
    /// True position \[m\].
    pub position: Vector3<f64>,
    /// Reference position \[m\].
    pub reference: Vector3<f64>,
    /// True ZYX Euler angles \[deg\].
    pub euler_deg: Vector3<f64>,
    /// Attitude set-point \[deg\].
    pub euler_setpoint_deg: Vector3<f64>,
    /// Rotor speed commands \[rad/s\].
    pub rotor_command: SVector<f64, 4>,
    /// Wind at the drone \[m/s\].
    pub wind: Vector3<f64>,
    /// Mechanism state.
    pub grip: Grip,
    /// Closure fraction of the strips.
    pub closure: f64,
}

/// Collects a mission's metrics as it runs.
#[derive(Debug, Clone)]
pub struct Recorder {
    hover_power: f64,
    wind_errors: Vec<[f64; 3]>,
    attitude_errors: Vec<(f64, [f64; 3])>,
    contact: Option<(f64, Option<f64>)>,
    perched_since: Option<f64>,
    perched_s: f64,
    perched_energy: f64,
    energy: f64,
    peak_grip_force: f64,
    position_saturated: f64,
    attitude_saturated: f64,
    mixer_clipped: f64,
    held: f64,
    trace: Vec<TraceRow>,
}

impl Recorder {
    /// A recorder that compares perching with hovering at `hover_power` \[W\].
    #[must_use]
    pub fn new(hover_power: f64) -> Self {
        Recorder {
            hover_power,
            wind_errors: Vec::new(),
            attitude_errors: Vec::new(),
            contact: None,
            perched_since: None,
            perched_s: 0.0,
            perched_energy: 0.0,
            energy: 0.0,
            peak_grip_force: 0.0,
            position_saturated: 0.0,
            attitude_saturated: 0.0,
            mixer_clipped: 0.0,
            held: 0.0,
            trace: Vec::with_capacity(4600),
        }
    }

    /// The strips closed on the bar.
    pub fn mark_contact(&mut self, t: f64, closure_time: Option<f64>) {
        self.contact.get_or_insert((t, closure_time));
    }

    /// The propellers stopped (`true`) or are about to restart (`false`).
    pub fn mark_perched(&mut self, t: f64, perched: bool) {
        match (perched, self.perched_since) {
            (true, None) => self.perched_since = Some(t),
            (false, Some(since)) => {
                self.perched_s += t - since;
                self.perched_since = None;
            }
            _ => {}
        }
    }

    /// A position-loop tick.
    pub fn position_tick(
        &mut self,
        t: f64,
        period: f64,
        truth: &Vector3<f64>,
        reference: &Reference,
        saturated: bool,
        held: bool,
    ) {
        let (lo, hi) = layout::WIND_WINDOW;
        if t >= lo && t < hi {
            let e = (truth - reference.position) * 100.0;
            self.wind_errors.push([e.x, e.y, e.z]);
        }
        if saturated {
            self.position_saturated += period;
        }
        if held {
            self.held += period;
        }
    }

    /// An attitude-loop tick.
    pub fn attitude_tick(
        &mut self,
        t: f64,
        period: f64,
        truth: &UnitQuaternion<f64>,
        setpoint: &Vector3<f64>,
        saturated: bool,
        clipped: bool,
    ) {
        let e = quad_dynamics::quaternion_to_euler(truth) - setpoint;
        self.attitude_errors.push((
            t,
            [e.x.to_degrees(), e.y.to_degrees(), wrap(e.z).to_degrees()],
        ));
        if saturated {
            self.attitude_saturated += period;
        }
        if clipped {
            self.mixer_clipped += period;
        }
    }

    /// A physics step.
    #[allow(clippy::too_many_arguments)]
    pub fn physics_step(
        &mut self,
        _t: f64,
        _dt: f64,
        energy: f64,
        _state: &RigidBodyState<f64>,
        grip_force: &Vector3<f64>,
        _grip: Grip,
        phase: Phase,
    ) {
        self.energy += energy;
        if phase == Phase::Perched {
            self.perched_energy += energy;
        }
        self.peak_grip_force = self.peak_grip_force.max(grip_force.norm());
    }

    /// A trace row.
    #[allow(clippy::too_many_arguments)]
    pub fn trace(
        &mut self,
        t: f64,
        phase: Phase,
        state: &RigidBodyState<f64>,
        reference: &Reference,
        euler_setpoint: &Vector3<f64>,
        rotor_command: &SVector<f64, 4>,
        wind: &Vector3<f64>,
        mechanism: &Mechanism<f64>,
    ) {
        self.trace.push(TraceRow {
            t,
            phase,
            position: state.position,
            reference: reference.position,
            euler_deg: quad_dynamics::quaternion_to_euler(&state.attitude).map(f64::to_degrees),
            euler_setpoint_deg: euler_setpoint.map(f64::to_degrees),
            rotor_command: *rotor_command,
            wind: *wind,
            grip: mechanism.state(),
            closure: mechanism.closure_fraction(),
        });
    }

    /// Closes the books at time `t`.
    #[must_use]
    pub fn finish(mut self, t: f64) -> (Metrics, Vec<TraceRow>) {
        self.mark_perched(t, false);
        let axis = |samples: &[[f64; 3]], i: usize| Stat::of(samples.iter().map(move |s| s[i]));
        let impact: Vec<[f64; 3]> = match self.contact {
            Some((tc, _)) => {
                let (before, after) = layout::IMPACT_WINDOW;
                self.attitude_errors
                    .iter()
                    .filter(|(t, _)| *t >= tc - before && *t < tc + after)
                    .map(|(_, e)| *e)
                    .collect()
            }
            None => Vec::new(),
        };
        let metrics = Metrics {
            position_error_cm: [
                axis(&self.wind_errors, 0),
                axis(&self.wind_errors, 1),
                axis(&self.wind_errors, 2),
            ],
            attitude_error_deg: [axis(&impact, 0), axis(&impact, 1), axis(&impact, 2)],
            contact_time: self.contact.map(|c| c.0),
            closure_time_ms: self.contact.and_then(|c| c.1).map(|s| s * 1e3),
            peak_grip_force: self.peak_grip_force,
            position_saturated_s: self.position_saturated,
            attitude_saturated_s: self.attitude_saturated,
            mixer_clipped_s: self.mixer_clipped,
            held_s: self.held,
            energy_j: self.energy,
            perched_s: self.perched_s,
            perched_energy_j: self.perched_energy,
            energy_saved_j: self.hover_power * self.perched_s - self.perched_energy,
            hover_power_w: self.hover_power,
            duration_s: t,
        };
        (metrics, self.trace)
    }
}

fn wrap(angle: f64) -> f64 {
    (angle + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}
